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
from hshc.control.quadrotor import _mixer_inverse

from ._pb import pybullet as p

__all__ = ["Quadrotor", "DiffDrive", "AttitudeLoop"]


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
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[arm, arm, self.half_height],
                                     physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[arm, arm, self.half_height],
                                  rgbaColor=[0.85, 0.1, 0.1, 1], physicsClientId=client)
        pos = [float(position[0]), float(position[1]), float(position[2]) + self.half_height]
        self.id = p.createMultiBody(params.mass, col, vis, pos, _quat_z(yaw),
                                    physicsClientId=client)
        p.changeDynamics(self.id, -1, localInertiaDiagonal=list(params.inertia),
                         linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
        self._force = self._torque = (0.0, 0.0, 0.0)

    def apply_rotor_speeds(self, w: tuple[float, float, float, float]) -> None:
        """Apply the wrench of rotor speeds ``w`` (rad/s) for the next physics step.

        The thrust ``kappa sum w^2`` acts along body +z; roll, pitch and yaw torques are
        the mixer rows ``L kappa (w4^2 - w2^2)``, ``L kappa (w1^2 - w3^2)`` and
        ``beta (w1^2 - w2^2 + w3^2 - w4^2)`` (FRD), converted to the FLU body frame.
        This is the resultant of the four rotor forces at their arm positions plus the
        rotor drag torque, i.e. the same rigid-body load as applying them one by one.
        """
        self.set_rotor_speeds(w)
        self.apply()

    def set_rotor_speeds(self, w: tuple[float, float, float, float]) -> None:
        """Compute and hold the wrench of rotor speeds ``w`` (see :meth:`apply_rotor_speeds`)."""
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
        p.applyExternalForce(self.id, -1, self._force, (0.0, 0.0, 0.0), p.LINK_FRAME,
                             physicsClientId=self.client)
        p.applyExternalTorque(self.id, -1, self._torque, p.LINK_FRAME,
                              physicsClientId=self.client)


class AttitudeLoop:
    """Inner loop at the physics rate: geometric attitude PD, thrust, mixer inversion.

    A lean scalar re-implementation of the inner part of
    :class:`hshc.control.QuadrotorController` (same law, same gains) working directly in
    PyBullet's ENU world / FLU body frames, so that it can run every 4 ms without numpy
    overhead.  The position loop (``QuadrotorController.desired_force``) runs at the
    50 Hz control rate and hands over the desired force.

    Parameters
    ----------
    params : QuadrotorParams
        Vehicle constants.
    att_freq, att_damping, yaw_ratio : float
        ``omega_a``, ``zeta_a`` and the yaw fraction of ``omega_a`` (as in
        :class:`hshc.control.QuadrotorGains`).
    """

    def __init__(self, params: QuadrotorParams, att_freq: float = 25.0,
                 att_damping: float = 0.9, yaw_ratio: float = 0.4):
        self.params = params
        j = params.inertia
        fr = (att_freq, att_freq, att_freq * yaw_ratio)
        self.kr = tuple(j[i] * fr[i] ** 2 for i in range(3))
        self.kw = tuple(j[i] * 2 * att_damping * fr[i] for i in range(3))
        self.j = tuple(j)
        self.minv = tuple(tuple(float(x) for x in row) for row in _mixer_inverse(params))
        self.hi = params.max_rotor_speed ** 2

    def rotor_speeds(self, rot: tuple, omega_world: tuple, force: tuple,
                     yaw_ref: float) -> tuple[float, float, float, float]:
        """Rotor speeds for the desired force ``force`` (N, ENU) and heading ``yaw_ref``.

        ``rot`` is PyBullet's row-major 3x3 matrix (body FLU -> world ENU) and
        ``omega_world`` the angular velocity in the world frame.
        """
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
        fx, fy, fz = force
        n = math.sqrt(fx * fx + fy * fy + fz * fz) or 1.0
        b3x, b3y, b3z = fx / n, fy / n, fz / n
        c1x, c1y = math.cos(yaw_ref), math.sin(yaw_ref)
        # b2 = b3 x c1 normalised (c1 is horizontal), b1 = b2 x b3
        b2x, b2y, b2z = -b3z * c1y, b3z * c1x, b3x * c1y - b3y * c1x
        m2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z) or 1.0
        b2x, b2y, b2z = b2x / m2, b2y / m2, b2z / m2
        b1x, b1y, b1z = b2y * b3z - b2z * b3y, b2z * b3x - b2x * b3z, b2x * b3y - b2y * b3x
        # M = Rd^T R (columns of Rd are b1, b2, b3; column c of R is (r0c, r1c, r2c));
        # e_R = vee(M - M^T) / 2 needs M[2][1], M[1][2], M[0][2], M[2][0], M[1][0], M[0][1]
        ex = 0.5 * ((b3x * r01 + b3y * r11 + b3z * r21) - (b2x * r02 + b2y * r12 + b2z * r22))
        ey = 0.5 * ((b1x * r02 + b1y * r12 + b1z * r22) - (b3x * r00 + b3y * r10 + b3z * r20))
        ez = 0.5 * ((b2x * r00 + b2y * r10 + b2z * r20) - (b1x * r01 + b1y * r11 + b1z * r21))
        ox, oy, oz = omega_world
        wx = r00 * ox + r10 * oy + r20 * oz
        wy = r01 * ox + r11 * oy + r21 * oz
        wz = r02 * ox + r12 * oy + r22 * oz
        (jx, jy, jz), (krx, kry, krz), (kwx, kwy, kwz) = self.j, self.kr, self.kw
        jwx, jwy, jwz = jx * wx, jy * wy, jz * wz
        tx = -krx * ex - kwx * wx + (wy * jwz - wz * jwy)
        ty = -kry * ey - kwy * wy + (wz * jwx - wx * jwz)
        tz = -krz * ez - kwz * wz + (wx * jwy - wy * jwx)
        thrust = max(fx * r02 + fy * r12 + fz * r22, 0.0)
        # FLU torques -> FRD for the paper's mixer (u = thrust, tx, -ty, -tz); invert it,
        # yaw scaled first so that saturation never sacrifices thrust or roll/pitch.
        (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = self.minv
        ty, tz = -ty, -tz
        x0, x1 = a0 * thrust + a1 * tx + a2 * ty, b0 * thrust + b1 * tx + b2 * ty
        x2, x3 = c0 * thrust + c1 * tx + c2 * ty, d0 * thrust + d1 * tx + d2 * ty
        y0, y1, y2, y3 = a3 * tz, b3 * tz, c3 * tz, d3 * tz
        hi = self.hi
        s = 1.0
        if 0.0 <= x0 <= hi and 0.0 <= x1 <= hi and 0.0 <= x2 <= hi and 0.0 <= x3 <= hi:
            for x, y in ((x0, y0), (x1, y1), (x2, y2), (x3, y3)):
                if x + y > hi and y > 0:
                    s = min(s, (hi - x) / y)
                elif x + y < 0 and y < 0:
                    s = min(s, -x / y)
            if s < 0.0:
                s = 0.0
        sqrt = math.sqrt
        w0, w1, w2, w3 = x0 + s * y0, x1 + s * y1, x2 + s * y2, x3 + s * y3
        return (sqrt(0.0 if w0 < 0.0 else (hi if w0 > hi else w0)),
                sqrt(0.0 if w1 < 0.0 else (hi if w1 > hi else w1)),
                sqrt(0.0 if w2 < 0.0 else (hi if w2 > hi else w2)),
                sqrt(0.0 if w3 < 0.0 else (hi if w3 > hi else w3)))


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
        half = [0.25, 0.5 * b - 0.04, 0.06]
        body_col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half,
                                          collisionFramePosition=[-0.05, 0, 0.04],
                                          physicsClientId=client)
        body_vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(color),
                                       visualFramePosition=[-0.05, 0, 0.04],
                                       physicsClientId=client)
        wq = p.getQuaternionFromEuler([math.pi / 2, 0, 0])
        wheel_col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=0.04,
                                           collisionFrameOrientation=wq, physicsClientId=client)
        wheel_vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=0.04,
                                        rgbaColor=[0.1, 0.1, 0.1, 1], visualFrameOrientation=wq,
                                        physicsClientId=client)
        cr = 0.5 * r
        caster_col = p.createCollisionShape(p.GEOM_SPHERE, radius=cr, physicsClientId=client)
        x, y, psi = (float(v) for v in pose)
        self.id = p.createMultiBody(
            baseMass=4.0, baseCollisionShapeIndex=body_col, baseVisualShapeIndex=body_vis,
            basePosition=[x, y, r + 0.002], baseOrientation=_quat_z(psi),
            linkMasses=[0.3, 0.3, 0.1],
            linkCollisionShapeIndices=[wheel_col, wheel_col, caster_col],
            linkVisualShapeIndices=[wheel_vis, wheel_vis, -1],
            linkPositions=[[0, 0.5 * b, 0], [0, -0.5 * b, 0], [-0.22, 0, cr - r]],
            linkOrientations=[[0, 0, 0, 1]] * 3,
            linkInertialFramePositions=[[0, 0, 0]] * 3,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
            linkParentIndices=[0, 0, 0],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_REVOLUTE, p.JOINT_FIXED],
            linkJointAxis=[[0, 1, 0], [0, 1, 0], [0, 0, 1]],
            physicsClientId=client,
        )
        for link in (0, 1):
            p.changeDynamics(self.id, link, lateralFriction=1.0, rollingFriction=0.0,
                             spinningFriction=0.0, physicsClientId=client)
        p.changeDynamics(self.id, 2, lateralFriction=0.0, rollingFriction=0.0,
                         spinningFriction=0.0, physicsClientId=client)
        # A parked robot may sleep (Bullet stops integrating it until something touches
        # it or it is woken): the UGVs wait through the UAV's whole survey.
        p.changeDynamics(self.id, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                         physicsClientId=client)
        self._parked = False  # read by the runner's bookkeeping
        # left wheel is link 0 (+y side), right wheel link 1
        self.drive(0.0, 0.0)

    def drive(self, w_left: float, w_right: float, force: float = 20.0) -> None:
        """Set the wheel speed targets (rad/s); they hold until the next call.

        A non-zero command wakes a sleeping body; ``(0, 0)`` lets it fall asleep.
        """
        parked = w_left == 0.0 and w_right == 0.0
        # a body driven at low speed can fall asleep too (a UGV held still by its VP): any
        # non-zero command keeps it awake
        if not parked:
            p.changeDynamics(self.id, -1, activationState=p.ACTIVATION_STATE_WAKE_UP,
                             physicsClientId=self.client)
        self._parked = parked
        p.setJointMotorControlArray(self.id, [0, 1], p.VELOCITY_CONTROL,
                                    targetVelocities=[w_left, w_right], forces=[force, force],
                                    physicsClientId=self.client)

    def pose(self) -> np.ndarray:
        """Current ``(x, y, psi)``."""
        pos, orn = p.getBasePositionAndOrientation(self.id, physicsClientId=self.client)
        return np.array([pos[0], pos[1], p.getEulerFromQuaternion(orn)[2]])
