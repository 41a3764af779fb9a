"""Robot bodies built in PyBullet: a quadrotor driven by rotor forces, a differential drive.

:class:`Quadrotor` is a single rigid body with the explicit inertia of a
:class:`~hshc.control.QuadrotorParams`; every physics sub-step it receives the collective
thrust and the body torques that four rotor speeds produce through the paper's mixer
(eq. ``eq:aaa``, :func:`hshc.control.mix`), applied in ``LINK_FRAME`` (Bullet clears
external forces after each step).  :class:`DiffDrive` is a chassis with two driven wheels
(``VELOCITY_CONTROL``) and a frictionless caster, so the wheel speeds
``w_{L,R} = (v -/+ b w / 2) / r`` reproduce the unicycle of eq. ``eq:ugv_kine``
(docs/simulation.md; SIMULATION.md measured 0.02 m over 10 s).
"""

from __future__ import annotations

import math

import numpy as np

from hshc.control import DiffDriveParams, QuadrotorParams
from hshc.control.quadrotor import AttitudeLoop
from hshc.sim._pb import pybullet as p

__all__ = ["Quadrotor", "DiffDrive", "Post", "AttitudeLoop"]


def _quat_z(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


class Quadrotor:
    """A quadrotor multibody (box hull, explicit inertia) in a PyBullet client.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    params : QuadrotorParams
        Mass, arm length, kappa, beta, inertia, rotor limit.
    position : sequence of float
        Initial position (m, ENU); the hull rests on the ground at ``z = 0``.
    yaw : float
        Initial heading (rad).
    """

    def __init__(self, client: int, params: QuadrotorParams, position, yaw: float = 0.0):
        self.client, self.params = client, params
        arm = params.arm_length
        self.half_height = 0.25 * arm
        col = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[arm, arm, self.half_height], physicsClientId=client
        )
        vis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[arm, arm, self.half_height],
            rgbaColor=[0.85, 0.1, 0.1, 1],
            physicsClientId=client,
        )
        pos = [float(position[0]), float(position[1]), float(position[2]) + self.half_height]
        self.id = p.createMultiBody(
            params.mass, col, vis, pos, _quat_z(yaw), physicsClientId=client
        )
        p.changeDynamics(
            self.id,
            -1,
            localInertiaDiagonal=list(params.inertia),
            linearDamping=0.0,
            angularDamping=0.0,
            physicsClientId=client,
        )
        self._force = self._torque = (0.0, 0.0, 0.0)

    def apply_rotor_speeds(self, w: tuple[float, float, float, float]) -> None:
        """Apply the wrench of rotor speeds ``w`` (rad/s) for the next physics step.

        The thrust ``kappa sum w^2`` acts along body +z; roll, pitch and yaw torques are
        the mixer rows ``L kappa (w4^2 - w2^2)``, ``L kappa (w1^2 - w3^2)`` and
        ``beta (w1^2 - w2^2 + w3^2 - w4^2)`` (FRD), converted to the FLU body frame.
        This is the resultant of the four rotor forces at their arm positions plus the
        rotor drag torque, i.e. the same rigid-body load as applying them one by one.

        Parameters
        ----------
        w : tuple[float, float, float, float]
        """
        self.set_rotor_speeds(w)
        self.apply()

    def set_rotor_speeds(self, w: tuple[float, float, float, float]) -> None:
        """Compute and hold the wrench of rotor speeds ``w`` (see :meth:`apply_rotor_speeds`).

        Parameters
        ----------
        w : tuple[float, float, float, float]
        """
        pr = self.params
        a, b, c, d = w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]
        k, arm = pr.kappa, pr.arm_length
        thrust = k * (a + b + c + d)
        roll, pitch, yaw = arm * k * (d - b), arm * k * (a - c), pr.beta * (a - b + c - d)
        # FRD -> FLU: (x, y, z) -> (x, -y, -z)
        self._force = (0.0, 0.0, thrust)
        self._torque = (roll, -pitch, -yaw)

    def apply(self) -> None:
        """Apply the held wrench for the next physics step (Bullet clears it after each)."""
        p.applyExternalForce(
            self.id, -1, self._force, (0.0, 0.0, 0.0), p.LINK_FRAME, physicsClientId=self.client
        )
        p.applyExternalTorque(self.id, -1, self._torque, p.LINK_FRAME, physicsClientId=self.client)


def _diffdrive_shapes(client: int, r: float, b: float, color) -> tuple[int, ...]:
    """Collision and visual shapes of a :class:`DiffDrive`: the chassis box, the wheel
    cylinders (radius ``r``, track ``b``) and the caster sphere (radius ``r / 2``)."""
    half = [0.2, 0.5 * b - 0.04, 0.06]
    body_col = p.createCollisionShape(
        p.GEOM_BOX,
        halfExtents=half,
        collisionFramePosition=[0.0, 0, 0.04],
        physicsClientId=client,
    )
    body_vis = p.createVisualShape(
        p.GEOM_BOX,
        halfExtents=half,
        rgbaColor=list(color),
        visualFramePosition=[0.0, 0, 0.04],
        physicsClientId=client,
    )
    wq = p.getQuaternionFromEuler([math.pi / 2, 0, 0])
    wheel_col = p.createCollisionShape(
        p.GEOM_CYLINDER,
        radius=r,
        height=0.04,
        collisionFrameOrientation=wq,
        physicsClientId=client,
    )
    wheel_vis = p.createVisualShape(
        p.GEOM_CYLINDER,
        radius=r,
        length=0.04,
        rgbaColor=[0.1, 0.1, 0.1, 1],
        visualFrameOrientation=wq,
        physicsClientId=client,
    )
    caster_col = p.createCollisionShape(p.GEOM_SPHERE, radius=0.5 * r, physicsClientId=client)
    return body_col, body_vis, wheel_col, wheel_vis, caster_col


class DiffDrive:
    """A two-wheel differential-drive body with a frictionless rear caster.

    Parameters
    ----------
    client : int
        PyBullet client id.
    params : DiffDriveParams
        Wheel radius ``r`` and track ``b``; limits.
    pose : sequence of float
        Initial ``(x, y, psi)``.
    color : sequence of float
        RGBA of the chassis.
    """

    def __init__(self, client: int, params: DiffDriveParams, pose, color=(0.1, 0.3, 0.9, 1)):
        self.client, self.params = client, params
        r, b = params.wheel_radius, params.track
        body_col, body_vis, wheel_col, wheel_vis, caster_col = _diffdrive_shapes(
            client, r, b, color
        )
        cr = 0.5 * r
        x, y, psi = (float(v) for v in pose)
        self.id = p.createMultiBody(
            baseMass=4.0,
            baseCollisionShapeIndex=body_col,
            baseVisualShapeIndex=body_vis,
            basePosition=[x, y, r + 0.002],
            baseOrientation=_quat_z(psi),
            linkMasses=[0.3, 0.3, 0.1],
            linkCollisionShapeIndices=[wheel_col, wheel_col, caster_col],
            linkVisualShapeIndices=[wheel_vis, wheel_vis, -1],
            linkPositions=[[0, 0.5 * b, 0], [0, -0.5 * b, 0], [-0.15, 0, cr - r]],
            linkOrientations=[[0, 0, 0, 1]] * 3,
            linkInertialFramePositions=[[0, 0, 0]] * 3,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
            linkParentIndices=[0, 0, 0],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_REVOLUTE, p.JOINT_FIXED],
            linkJointAxis=[[0, 1, 0], [0, 1, 0], [0, 0, 1]],
            physicsClientId=client,
        )
        for link in (0, 1):
            p.changeDynamics(
                self.id,
                link,
                lateralFriction=1.0,
                rollingFriction=0.0,
                spinningFriction=0.0,
                physicsClientId=client,
            )
        p.changeDynamics(
            self.id,
            2,
            lateralFriction=0.0,
            rollingFriction=0.0,
            spinningFriction=0.0,
            physicsClientId=client,
        )
        # A parked robot may sleep (Bullet stops integrating it until something touches
        # it or it is woken): the UGVs wait through the UAV's whole survey.
        p.changeDynamics(
            self.id, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client
        )
        self._parked = False  # read by the runner's bookkeeping
        # left wheel is link 0 (+y side), right wheel link 1
        self.drive(0.0, 0.0)

    def drive(self, w_left: float, w_right: float, force: float = 20.0) -> None:
        """Set the wheel speed targets (rad/s); they hold until the next call.

        A non-zero command wakes a sleeping body; ``(0, 0)`` lets it fall asleep.

        Parameters
        ----------
        w_left : float
        w_right : float
        force : float, optional
        """
        parked = w_left == 0.0 and w_right == 0.0
        # a body driven at low speed can fall asleep too (a UGV held still by its VP): any
        # non-zero command keeps it awake
        if not parked:
            p.changeDynamics(
                self.id, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.client
            )
        self._parked = parked
        p.setJointMotorControlArray(
            self.id,
            [0, 1],
            p.VELOCITY_CONTROL,
            targetVelocities=[w_left, w_right],
            forces=[force, force],
            physicsClientId=self.client,
        )

    def pose(self) -> np.ndarray:
        """Current ``(x, y, psi)``."""
        pos, orn = p.getBasePositionAndOrientation(self.id, physicsClientId=self.client)
        return np.array([pos[0], pos[1], p.getEulerFromQuaternion(orn)[2]])


class Post:
    """A static body: a post of radius 0.15 m and height 1 m standing on the ground
    (mass 0, so Bullet never moves it), e.g. a soil-sensor station or a radio mast.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    xy : (x, y)
        Where it stands.
    """

    RADIUS, HEIGHT = 0.15, 1.0

    def __init__(self, client: int, xy):
        self.client = client
        col = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=self.RADIUS, height=self.HEIGHT, physicsClientId=client
        )
        vis = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=self.RADIUS,
            length=self.HEIGHT,
            rgbaColor=(0.9, 0.6, 0.1, 1),
            physicsClientId=client,
        )
        self.id = p.createMultiBody(
            0.0, col, vis, (float(xy[0]), float(xy[1]), self.HEIGHT / 2), physicsClientId=client
        )
