"""Differential-drive UGV of Sec. 2.1.2: unicycle kinematics, wheel maps, VP tracking.

The kinematics are eq. ``eq:ugv_kine`` (``x' = v cos psi, y' = v sin psi, psi' = w``)
in the planar frame {U} (x east, y north, psi counter-clockwise from x).  The
dynamic layer (eq. ``eq:ugv``) is left to the physics engine: the simulation drives
wheel joints in velocity mode, which SIMULATION.md measured to follow the unicycle
within 0.02 m over 10 s.  Every function is vectorised over robots: a pose is
``(3,)`` or ``(N, 3)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hshc.control.errors import ControlParameterError, ControlShapeError

__all__ = [
    "DiffDriveParams",
    "unicycle_derivatives",
    "unicycle_step",
    "wheel_speeds",
    "body_velocity",
    "saturate_twist",
    "UnicycleTracker",
]


@dataclass(frozen=True)
class DiffDriveParams:
    """Geometry and limits of a two-wheel differential-drive robot (SI units).

    Parameters
    ----------
    wheel_radius : float
        Wheel radius ``r`` (m).
    track : float
        Distance ``b`` between the wheel contact points (m).
    max_wheel_speed : float
        Largest wheel angular speed (rad/s).
    max_linear : float
        Largest forward speed (m/s).
    max_angular : float
        Largest yaw rate (rad/s).

    Examples
    --------
    >>> DiffDriveParams().track
    0.45
    >>> DiffDriveParams(track=0.0)
    Traceback (most recent call last):
    ...
    hshc.control.errors.ControlParameterError: track must be > 0, got 0.0
    """

    wheel_radius: float = 0.1
    track: float = 0.45
    max_wheel_speed: float = 15.0
    max_linear: float = 1.0
    max_angular: float = 2.0

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "track", "max_wheel_speed", "max_linear", "max_angular"):
            if not getattr(self, name) > 0:
                raise ControlParameterError(f"{name} must be > 0, got {getattr(self, name)}")


def _poses(pose: np.ndarray) -> np.ndarray:
    p = np.asarray(pose, dtype=float)
    if p.shape[-1] != 3 or p.ndim > 2:
        raise ControlShapeError(f"pose must have shape (3,) or (N, 3), got {p.shape}")
    return p


def unicycle_derivatives(pose: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Right-hand side of eq. ``eq:ugv_kine`` for poses ``(x, y, psi)``.

    Parameters
    ----------
    pose : np.ndarray
    v : np.ndarray
    w : np.ndarray

    Examples
    --------
    >>> unicycle_derivatives(np.array([0.0, 0.0, np.pi / 2]), 2.0, 0.5).round(12)
    array([0. , 2. , 0.5])
    """
    p = _poses(pose)
    v, w = np.asarray(v, float), np.asarray(w, float)
    return np.stack(np.broadcast_arrays(v * np.cos(p[..., 2]), v * np.sin(p[..., 2]), w), -1)


def unicycle_step(pose: np.ndarray, v: np.ndarray, w: np.ndarray, dt: float) -> np.ndarray:
    """Integrate the unicycle exactly over ``dt`` with constant ``(v, w)`` (arc of a circle).

    Parameters
    ----------
    pose : np.ndarray
    v : np.ndarray
    w : np.ndarray
    dt : float
        Time step (s).

    Examples
    --------
    >>> unicycle_step(np.zeros(3), 1.0, np.pi, 1.0).round(12)  # half circle of radius 1/pi
    array([0.        , 0.63661977, 3.14159265])
    """
    p = _poses(pose)
    v, w = np.asarray(v, float), np.asarray(w, float)
    psi = p[..., 2]
    dpsi = w * dt
    # The chord of the arc is v dt sin(dpsi/2) / (dpsi/2), along the mid heading.
    chord = v * dt * np.sinc(dpsi / (2 * np.pi))
    mid = psi + dpsi / 2
    out = np.stack(
        np.broadcast_arrays(
            p[..., 0] + chord * np.cos(mid), p[..., 1] + chord * np.sin(mid), psi + dpsi
        ),
        -1,
    )
    return out


def wheel_speeds(v: np.ndarray, w: np.ndarray, params: DiffDriveParams) -> np.ndarray:
    """Wheel angular speeds ``(w_L, w_R) = (v -/+ b w / 2) / r`` (last axis).

    Parameters
    ----------
    v : np.ndarray
    w : np.ndarray
    params : DiffDriveParams

    Examples
    --------
    >>> wheel_speeds(1.0, 2.0, DiffDriveParams(wheel_radius=0.5, track=1.0))
    array([0., 4.])
    """
    v, w = np.broadcast_arrays(np.asarray(v, float), np.asarray(w, float))
    half = params.track * w / 2.0
    return np.stack([(v - half) / params.wheel_radius, (v + half) / params.wheel_radius], -1)


def body_velocity(wheels: np.ndarray, params: DiffDriveParams) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`wheel_speeds`: ``v = r (w_L + w_R) / 2``, ``w = r (w_R - w_L) / b``.

    Parameters
    ----------
    wheels : np.ndarray
    params : DiffDriveParams

    Examples
    --------
    >>> v, w = body_velocity(np.array([0.0, 4.0]), DiffDriveParams(wheel_radius=0.5, track=1.0))
    >>> float(v), float(w)
    (1.0, 2.0)
    """
    wh = np.asarray(wheels, float)
    r = params.wheel_radius
    return r * (wh[..., 0] + wh[..., 1]) / 2.0, r * (wh[..., 1] - wh[..., 0]) / params.track


def saturate_twist(
    v: np.ndarray, w: np.ndarray, params: DiffDriveParams
) -> tuple[np.ndarray, np.ndarray]:
    """Scale ``(v, w)`` by one factor per robot so every limit of ``params`` holds.

    Scaling both by the same factor keeps the path curvature ``w / v``.

    Parameters
    ----------
    v : np.ndarray
    w : np.ndarray
    params : DiffDriveParams

    Examples
    --------
    >>> v, w = saturate_twist(2.0, 1.0, DiffDriveParams())
    >>> float(v), float(w)
    (1.0, 0.5)
    """
    v, w = np.broadcast_arrays(np.asarray(v, float), np.asarray(w, float))
    wheels = np.abs(wheel_speeds(v, w, params)).max(axis=-1)
    ratios = np.stack(
        [
            np.abs(v) / params.max_linear,
            np.abs(w) / params.max_angular,
            wheels / params.max_wheel_speed,
        ],
        -1,
    )
    scale = 1.0 / np.maximum(1.0, ratios.max(axis=-1))
    return v * scale, w * scale


@dataclass(frozen=True)
class UnicycleTracker:
    """Kinematic tracker of a moving virtual point by input-output linearisation.

    The point ``q = (x, y) + l (cos psi, sin psi)`` a look-ahead ``l`` in front of the
    axle obeys ``q' = A(psi) (v, w)`` with ``A = [[cos, -l sin], [sin, l cos]]``,
    invertible for ``l > 0``.  Commanding ``q' = d' + k (d - q)`` makes the error of
    ``q`` decay as ``exp(-k t)`` while no limit is active, for any target motion and
    without a singularity when the target stops; the axle centre then stays within
    ``l`` of the target.  The twist is saturated by :func:`saturate_twist`.

    Parameters
    ----------
    params : DiffDriveParams
        Robot geometry and limits.
    lookahead : float
        ``l`` (m).
    gain : float
        ``k`` (1/s).

    References
    ----------
    Oriolo, De Luca and Vendittelli, "WMR control via dynamic feedback linearization",
    IEEE TCST 10(6), 2002 (the static look-ahead law is their Sec. III).

    Examples
    --------
    >>> trk = UnicycleTracker(DiffDriveParams(), lookahead=0.2, gain=1.0)
    >>> v, w = trk.command(np.zeros(3), np.array([1.2, 0.0]), np.zeros(2))
    >>> float(v), float(w)
    (1.0, 0.0)
    """

    params: DiffDriveParams = DiffDriveParams()
    lookahead: float = 0.15
    gain: float = 1.5

    def __post_init__(self) -> None:
        if not self.lookahead > 0 or not self.gain > 0:
            raise ControlParameterError(
                f"lookahead and gain must be > 0, got {self.lookahead}, {self.gain}"
            )

    def lookahead_point(self, pose: np.ndarray) -> np.ndarray:
        """Return ``q`` for each pose, shape ``(2,)`` or ``(N, 2)``.

        Parameters
        ----------
        pose : np.ndarray

        Examples
        --------
        >>> UnicycleTracker(lookahead=0.5).lookahead_point(np.array([1.0, 1.0, np.pi / 2]))
        array([1. , 1.5])
        """
        p = _poses(pose)
        head = np.stack([np.cos(p[..., 2]), np.sin(p[..., 2])], -1)
        return p[..., :2] + self.lookahead * head

    def command(
        self, pose: np.ndarray, target: np.ndarray, target_vel: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the saturated twist ``(v, w)`` driving ``q`` onto ``target``.

        Parameters
        ----------
        pose : array_like, shape (3,) or (N, 3)
            Robot poses ``(x, y, psi)``.
        target, target_vel : array_like, shape (2,) or (N, 2)
            Virtual-point position (m) and velocity (m/s) in the plane.
        """
        p = _poses(pose)
        qdot = np.asarray(target_vel, float) + self.gain * (
            np.asarray(target, float) - self.lookahead_point(p)
        )
        c, s = np.cos(p[..., 2]), np.sin(p[..., 2])
        v = c * qdot[..., 0] + s * qdot[..., 1]
        w = (-s * qdot[..., 0] + c * qdot[..., 1]) / self.lookahead
        return saturate_twist(v, w, self.params)

    def command_plain(
        self, x: float, y: float, psi: float, tx: float, ty: float, tvx: float, tvy: float
    ) -> tuple[float, float]:
        """:meth:`command` for one robot on plain floats (same law and saturation).

        Parameters
        ----------
        x : float
        y : float
        psi : float
        tx : float
        ty : float
        tvx : float
        tvy : float

        Examples
        --------
        >>> trk = UnicycleTracker(DiffDriveParams(), lookahead=0.2, gain=1.0)
        >>> trk.command_plain(0.0, 0.0, 0.0, 1.2, 0.0, 0.0, 0.0)
        (1.0, 0.0)
        """
        c, s = math.cos(psi), math.sin(psi)
        k, ell = self.gain, self.lookahead
        qx = tvx + k * (tx - (x + ell * c))
        qy = tvy + k * (ty - (y + ell * s))
        v = c * qx + s * qy
        w = (-s * qx + c * qy) / ell
        pr = self.params
        half = pr.track * w / 2.0
        wheels = max(abs((v - half) / pr.wheel_radius), abs((v + half) / pr.wheel_radius))
        ratio = max(abs(v) / pr.max_linear, abs(w) / pr.max_angular, wheels / pr.max_wheel_speed)
        scale = 1.0 / max(1.0, ratio)
        return v * scale, w * scale
