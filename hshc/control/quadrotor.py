"""Quadrotor model and cascaded controller of Sec. 2.1.1 (numpy only).

Conventions follow the paper: the inertial frame {O} is north-east-down (NED), the
body frame {B} is front-right-down (FRD), ``e3 = [0, 0, 1]`` points down and the
collective thrust ``lambda`` acts along ``-R e3``::

    m p'' = -lambda R e3 + m g e3,   J w' + w x J w = gamma,   R' = R S(w).

Rotors are numbered 1 front (+x), 2 right (+y), 3 back (-x), 4 left (-y).  The state
vector is ``[p (3), v (3), R (9, row-major), w (3)]`` (length 18).  Helpers at the end
convert to and from the east-north-up / front-left-up frames PyBullet uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from hshc.control.errors import ControlParameterError, ControlShapeError

__all__ = [
    "GRAVITY",
    "E3",
    "RPM_TO_RAD_S",
    "QuadrotorParams",
    "QuadrotorGains",
    "QuadrotorController",
    "AttitudeLoop",
    "mixer_matrix",
    "mix",
    "unmix",
    "hover_rotor_speed",
    "hat",
    "vee",
    "hover_state",
    "quadrotor_derivatives",
    "rk4_step",
    "NED_TO_ENU",
    "FRD_TO_FLU",
    "rotor_positions_frd",
    "state_from_enu",
    "state_to_enu",
    "rotor_loads_flu",
]

#: Standard gravity (m/s^2).
GRAVITY = 9.81
#: Down axis of the NED frame.
E3 = np.array([0.0, 0.0, 1.0])
#: Factor from revolutions per minute to rad/s.
RPM_TO_RAD_S = 2.0 * np.pi / 60.0


@dataclass(frozen=True)
class QuadrotorParams:
    """Physical constants of one quadrotor (SI units, rotor speeds in rad/s).

    The default is the Crazyflie-like vehicle measured in PyBullet (SIMULATION.md):
    its ``kappa = 3.16e-10 N/rpm^2`` and ``beta = 7.94e-12 N m/rpm^2`` are converted here
    to rad/s.  :meth:`agricultural` gives a 1.5 kg vehicle closer to the paper.

    Parameters
    ----------
    mass : float
        Mass ``m`` (kg).
    arm_length : float
        Distance ``L`` from the centre to each rotor (m).
    kappa : float
        Thrust coefficient, rotor thrust ``kappa * omega**2`` (N s^2).
    beta : float
        Yaw-torque coefficient, rotor drag torque ``beta * omega**2`` (N m s^2).
    inertia : tuple of float
        Diagonal of the body inertia ``J`` (kg m^2).
    max_rotor_speed : float
        Upper rotor speed ``omega_max`` (rad/s); the lower bound is 0.
    gravity : float
        Gravitational acceleration ``g`` (m/s^2).

    Raises
    ------
    ControlParameterError
        If a constant is not positive or the rotors cannot lift the vehicle.

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> round(hover_rotor_speed(p) / RPM_TO_RAD_S)
    14476
    >>> QuadrotorParams(mass=-1.0)
    Traceback (most recent call last):
    ...
    hshc.control.errors.ControlParameterError: mass must be > 0, got -1.0
    """

    mass: float = 0.027
    arm_length: float = 0.0397
    kappa: float = 3.16e-10 / RPM_TO_RAD_S**2
    beta: float = 7.94e-12 / RPM_TO_RAD_S**2
    inertia: tuple[float, float, float] = (1.4e-5, 1.4e-5, 2.17e-5)
    max_rotor_speed: float = 22_000 * RPM_TO_RAD_S
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        for name in ("mass", "arm_length", "kappa", "beta", "max_rotor_speed", "gravity"):
            value = getattr(self, name)
            if not value > 0:
                raise ControlParameterError(f"{name} must be > 0, got {value}")
        if len(self.inertia) != 3 or min(self.inertia) <= 0:
            raise ControlParameterError(f"inertia must be 3 positive values, got {self.inertia}")
        if 4 * self.kappa * self.max_rotor_speed**2 <= self.mass * self.gravity:
            raise ControlParameterError("max_rotor_speed cannot lift the vehicle (thrust <= mg)")

    @classmethod
    def agricultural(cls) -> QuadrotorParams:
        """Return a 1.5 kg, 0.225 m-arm vehicle hovering at 500 rad/s (thrust/weight 2.56).

        Examples
        --------
        >>> round(hover_rotor_speed(QuadrotorParams.agricultural()))
        500
        """
        kappa = 1.5 * GRAVITY / (4 * 500.0**2)
        return cls(1.5, 0.225, kappa, 0.016 * kappa, (0.029, 0.029, 0.055), 800.0)

    @property
    def inertia_matrix(self) -> np.ndarray:
        """The diagonal inertia matrix ``J`` (3, 3)."""
        return np.diag(self.inertia)


def mixer_matrix(params: QuadrotorParams) -> np.ndarray:
    """Return the 4x4 map from squared rotor speeds to (thrust, roll, pitch, yaw torque).

    Parameters
    ----------
    params : QuadrotorParams
        Vehicle constants.

    Returns
    -------
    numpy.ndarray
        ``M`` with ``[lambda, gamma1, gamma2, gamma3] = M @ omega**2``.

    Notes
    -----
    Eq. ``eq:aaa`` of the paper prints the roll and pitch rows as ``[0, -L, 0, L]`` and
    ``[L, 0, -L, 0]``; a torque is the arm times the rotor *force* ``kappa omega^2``, so
    those rows are multiplied by ``kappa`` here (the printed rows are dimensionally
    inconsistent).  The rows agree with ``r_k x (-kappa omega_k^2 e3)`` for the FRD
    rotor positions of :func:`rotor_positions_frd`.

    Examples
    --------
    >>> p = QuadrotorParams(kappa=1.0, beta=0.5, arm_length=2.0, max_rotor_speed=10.0)
    >>> mixer_matrix(p)
    array([[ 1. ,  1. ,  1. ,  1. ],
           [ 0. , -2. ,  0. ,  2. ],
           [ 2. ,  0. , -2. ,  0. ],
           [ 0.5, -0.5,  0.5, -0.5]])
    """
    k, b, arm = params.kappa, params.beta, params.arm_length
    return np.array(
        [
            [k, k, k, k],
            [0.0, -arm * k, 0.0, arm * k],
            [arm * k, 0.0, -arm * k, 0.0],
            [b, -b, b, -b],
        ]
    )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (much faster than ``numpy.cross`` for one pair)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@lru_cache(maxsize=64)
def _mixer_inverse(params: QuadrotorParams) -> np.ndarray:
    return np.linalg.inv(mixer_matrix(params))


def mix(rotor_speeds: np.ndarray, params: QuadrotorParams) -> tuple[float, np.ndarray]:
    """Map rotor speeds (rad/s) to collective thrust ``lambda`` (N) and torques ``gamma`` (N m).

    Parameters
    ----------
    rotor_speeds : np.ndarray
    params : QuadrotorParams

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> thrust, torque = mix(np.full(4, hover_rotor_speed(p)), p)
    >>> bool(np.isclose(thrust, p.mass * p.gravity)), np.allclose(torque, 0.0)
    (True, True)
    """
    w = np.asarray(rotor_speeds, dtype=float)
    if w.shape != (4,):
        raise ControlShapeError(f"rotor_speeds must have shape (4,), got {w.shape}")
    w2 = w * w
    k, b, arm = params.kappa, params.beta, params.arm_length
    u = np.array(
        [
            k * w2.sum(),
            arm * k * (w2[3] - w2[1]),
            arm * k * (w2[0] - w2[2]),
            b * (w2[0] - w2[1] + w2[2] - w2[3]),
        ]
    )
    return float(u[0]), u[1:]


def unmix(thrust: float, torque: np.ndarray, params: QuadrotorParams) -> np.ndarray:
    """Invert the mixer with saturation of each rotor speed to ``[0, omega_max]``.

    Parameters
    ----------
    thrust : float
        Desired collective thrust ``lambda`` (N).
    torque : array_like, shape (3,)
        Desired body torques ``gamma`` (N m), FRD.
    params : QuadrotorParams
        Vehicle constants.

    Returns
    -------
    numpy.ndarray, shape (4,)
        Rotor speeds (rad/s).

    Notes
    -----
    When the exact solution leaves ``[0, omega_max^2]``, the yaw torque (the weakest and
    least important axis) is scaled down first, as PX4's mixer does; whatever still lies
    outside is clipped.

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> w = np.array([1500.0, 1400.0, 1600.0, 1450.0])
    >>> bool(np.allclose(unmix(*mix(w, p), p), w))
    True
    >>> bool(np.all(unmix(1e3, np.zeros(3), p) == p.max_rotor_speed))
    True
    """
    minv = _mixer_inverse(params)
    tau = np.asarray(torque, dtype=float)
    base = minv @ np.array([thrust, tau[0], tau[1], 0.0])
    yaw = minv @ np.array([0.0, 0.0, 0.0, tau[2]])
    hi = params.max_rotor_speed**2
    scale = 1.0
    if np.all((base >= 0) & (base <= hi)):
        full = base + yaw
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            limit = np.where(full > hi, (hi - base) / yaw, np.where(full < 0, -base / yaw, 1.0))
        scale = float(np.clip(np.min(limit), 0.0, 1.0))
    w2 = np.clip(base + scale * yaw, 0.0, hi)
    return np.sqrt(w2)


def hover_rotor_speed(params: QuadrotorParams) -> float:
    """Rotor speed (rad/s) at which four rotors carry the weight ``m g``.

    Parameters
    ----------
    params : QuadrotorParams

    Examples
    --------
    >>> round(hover_rotor_speed(QuadrotorParams()), 1)
    1515.9
    """
    return float(np.sqrt(params.mass * params.gravity / (4.0 * params.kappa)))


def hat(w: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix ``S(w)`` with ``S(w) b = w x b``.

    Parameters
    ----------
    w : np.ndarray

    Examples
    --------
    >>> hat(np.array([1.0, 2.0, 3.0])) @ np.array([0.0, 0.0, 1.0])
    array([ 2., -1.,  0.])
    """
    x, y, z = w
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(s: np.ndarray) -> np.ndarray:
    """Inverse of :func:`hat` (reads the three independent entries of a skew matrix).

    Parameters
    ----------
    s : np.ndarray

    Examples
    --------
    >>> vee(hat(np.array([1.0, 2.0, 3.0])))
    array([1., 2., 3.])
    """
    return np.array([s[2, 1], s[0, 2], s[1, 0]])


def hover_state(position: np.ndarray, yaw: float = 0.0) -> np.ndarray:
    """Return the 18-vector of a vehicle at rest at ``position`` (NED) with heading ``yaw``.

    Parameters
    ----------
    position : np.ndarray
    yaw : float, optional

    Examples
    --------
    >>> hover_state(np.array([0.0, 0.0, -1.0]))[:6]
    array([ 0.,  0., -1.,  0.,  0.,  0.])
    """
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.concatenate([np.asarray(position, float), np.zeros(3), rot.ravel(), np.zeros(3)])


def _split(state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    s = np.asarray(state, dtype=float)
    if s.shape != (18,):
        raise ControlShapeError(f"state must have shape (18,), got {s.shape}")
    return s[0:3], s[3:6], s[6:15].reshape(3, 3), s[15:18]


def quadrotor_derivatives(
    state: np.ndarray, rotor_speeds: np.ndarray, params: QuadrotorParams
) -> np.ndarray:
    """Newton-Euler right-hand side of eqs. ``eq:mi``, ``eq:ji``, ``eq:ri`` (no disturbances).

    Parameters
    ----------
    state : array_like, shape (18,)
        ``[p, v, R.ravel(), w]`` in NED / FRD.
    rotor_speeds : array_like, shape (4,)
        Rotor speeds (rad/s).
    params : QuadrotorParams
        Vehicle constants.

    Returns
    -------
    numpy.ndarray, shape (18,)
        Time derivative of the state.

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> x = hover_state(np.zeros(3))
    >>> bool(np.allclose(quadrotor_derivatives(x, np.full(4, hover_rotor_speed(p)), p), 0))
    True
    >>> quadrotor_derivatives(x, np.zeros(4), p)[3:6]  # free fall, down is +z
    array([0.  , 0.  , 9.81])
    """
    _split(state)
    thrust, torque = mix(rotor_speeds, params)
    return _rhs(np.asarray(state, float), thrust, torque, params)


def _rhs(x: np.ndarray, thrust: float, torque: np.ndarray, params: QuadrotorParams) -> np.ndarray:
    rot, w = x[6:15].reshape(3, 3), x[15:18]
    inertia = np.asarray(params.inertia)
    out = np.empty(18)
    out[0:3] = x[3:6]
    out[3:6] = params.gravity * E3 - (thrust / params.mass) * rot[:, 2]
    out[6:15] = (rot @ hat(w)).ravel()
    out[15:18] = (torque - _cross(w, inertia * w)) / inertia
    return out


def rk4_step(
    state: np.ndarray, rotor_speeds: np.ndarray, params: QuadrotorParams, dt: float
) -> np.ndarray:
    """Advance the state by ``dt`` with classical Runge-Kutta (rotor speeds held constant).

    The rotation block is projected back onto SO(3) (polar decomposition) after the step.

    Parameters
    ----------
    state : np.ndarray
    rotor_speeds : np.ndarray
    params : QuadrotorParams
    dt : float
        Time step (s).

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> x = rk4_step(hover_state(np.zeros(3)), np.zeros(4), p, 0.1)
    >>> round(float(x[2]), 6)  # falls g t^2 / 2
    0.04905
    """

    _split(state)
    thrust, torque = mix(rotor_speeds, params)

    def f(x: np.ndarray) -> np.ndarray:
        return _rhs(x, thrust, torque, params)

    x = np.asarray(state, dtype=float)
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    out = x + (dt / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    u, _, vt = np.linalg.svd(out[6:15].reshape(3, 3))
    out[6:15] = (u @ vt).ravel()
    return out


@dataclass(frozen=True)
class QuadrotorGains:
    """Gains of :class:`QuadrotorController`, as natural frequencies so they scale with size.

    The position loop shapes ``a = a_ref - wp^2 e_p - 2 zp wp e_v - ki int e_p``; the
    attitude loop is ``gamma = -J (wa^2 e_R + 2 za wa e_w) + w x J w``.  The defaults
    put the three position-error poles at -2 rad/s (``(s + 2)^3``: ``wp^2 = 12``,
    ``2 zp wp = 6``, ``ki = 8``) and the attitude poles near -22.5 +/- 11i rad/s.

    Parameters
    ----------
    pos_freq, pos_damping : float
        ``wp`` (rad/s) and ``zp`` of the position loop.
    pos_integral : float
        ``ki`` (1/s^3) of the position integral; 0 disables it.
    integral_limit : float
        Bound on each component of the integral action ``ki int e_p`` (m/s^2).
    integral_zone : float
        An error component is integrated only while its magnitude is below this (m)
        (conditional integration), so a large step does not wind the integral up.
    att_freq, att_damping : float
        ``wa`` (rad/s) and ``za`` of the attitude loop.
    yaw_freq_ratio : float
        Yaw natural frequency as a fraction of ``wa`` (yaw authority is small).
    max_tilt : float
        Largest commanded tilt from the vertical (rad).
    """

    pos_freq: float = 2.0 * np.sqrt(3.0)
    pos_damping: float = np.sqrt(3.0) / 2.0
    pos_integral: float = 8.0
    integral_limit: float = 2.0
    integral_zone: float = 0.1
    att_freq: float = 25.0
    att_damping: float = 0.9
    yaw_freq_ratio: float = 0.4
    max_tilt: float = np.deg2rad(35.0)

    def __post_init__(self) -> None:
        for name in ("pos_freq", "pos_damping", "att_freq", "att_damping", "max_tilt"):
            if not getattr(self, name) > 0:
                raise ControlParameterError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("pos_integral", "integral_limit", "integral_zone", "yaw_freq_ratio"):
            if getattr(self, name) < 0:
                raise ControlParameterError(f"{name} must be >= 0, got {getattr(self, name)}")


@dataclass
class QuadrotorController:
    """Cascaded tracker of a moving virtual point: position PID -> attitude PD on SO(3).

    Parameters
    ----------
    params : QuadrotorParams
        Vehicle constants.
    gains : QuadrotorGains
        Loop gains.

    Notes
    -----
    Outer loop: the desired force ``A = m (a_ref - Kp e_p - Kd e_v - Ki int e_p - g e3)``
    equals ``-lambda R e3``; its horizontal part is limited to ``max_tilt``.  The desired
    attitude has ``b3 = -A/|A|`` and heading ``yaw_ref``; thrust is ``lambda = -A . R e3``.
    Inner loop: the geometric attitude error ``e_R = vee(R_d^T R - R^T R_d) / 2`` with a PD
    law (Lee, Leok and McClamroch, "Geometric tracking control of a quadrotor UAV on
    SE(3)", CDC 2010), whose model is exactly eqs. ``eq:mi``-``eq:ri``.  Torques and
    thrust go through :func:`unmix`.

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> ctl = QuadrotorController(p)
    >>> x = hover_state(np.array([0.0, 0.0, -1.0]))
    >>> w = ctl.update(x, np.array([0.0, 0.0, -1.0]), np.zeros(3), dt=0.004)
    >>> bool(np.allclose(w, hover_rotor_speed(p)))
    True
    """

    params: QuadrotorParams
    gains: QuadrotorGains = field(default_factory=QuadrotorGains)
    integral: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def reset(self) -> None:
        """Clear the position-error integral."""
        self.integral = np.zeros(3)

    def desired_force(
        self,
        state: np.ndarray,
        pos_ref: np.ndarray,
        vel_ref: np.ndarray,
        acc_ref: np.ndarray | None,
        dt: float,
    ) -> np.ndarray:
        """Return ``A = -lambda_d b3_d`` (N, NED) from the position loop, tilt-limited.

        Parameters
        ----------
        state : np.ndarray
        pos_ref : np.ndarray
        vel_ref : np.ndarray
        acc_ref : np.ndarray | None
        dt : float
            Time step (s).
        """
        p, v, _, _ = _split(state)
        acc = (0.0, 0.0, 0.0) if acc_ref is None else tuple(np.asarray(acc_ref, float))
        return np.array(
            self.desired_force_plain(
                tuple(p.tolist()),
                tuple(v.tolist()),
                tuple(np.asarray(pos_ref, float).tolist()),
                tuple(np.asarray(vel_ref, float).tolist()),
                dt,
                acc,
            )
        )

    def desired_force_plain(
        self,
        pos: tuple[float, float, float],
        vel: tuple[float, float, float],
        pos_ref: tuple[float, float, float],
        vel_ref: tuple[float, float, float],
        dt: float,
        acc_ref: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> tuple[float, float, float]:
        """:meth:`desired_force` on plain NED 3-tuples, for a 50 Hz loop without numpy.

        Same law and integral state as :meth:`desired_force` (which calls it).

        Parameters
        ----------
        pos : tuple[float, float, float]
        vel : tuple[float, float, float]
        pos_ref : tuple[float, float, float]
        vel_ref : tuple[float, float, float]
        dt : float
            Time step (s).
        acc_ref : tuple[float, float, float], optional

        Examples
        --------
        >>> ctl = QuadrotorController(QuadrotorParams())
        >>> fz = ctl.desired_force_plain((0.0, 0.0, -1.0), (0.0, 0.0, 0.0), (0.0, 0.0, -1.0),
        ...                            (0.0, 0.0, 0.0), 0.02)[2]
        >>> round(fz / (ctl.params.mass * ctl.params.gravity), 12)  # hover: weight, upwards
        -1.0
        """
        g, m, grav = self.gains, float(self.params.mass), float(self.params.gravity)
        e_p = [pos[i] - pos_ref[i] for i in range(3)]
        e_v = [vel[i] - vel_ref[i] for i in range(3)]
        if g.pos_integral > 0:
            lim = g.integral_limit / g.pos_integral
            zone = g.integral_zone
            it = self.integral
            self.integral = np.array(
                [
                    min(max(it[i] + (e_p[i] if abs(e_p[i]) < zone else 0.0) * dt, -lim), lim)
                    for i in range(3)
                ]
            )
        it = self.integral
        kp = float(g.pos_freq) ** 2
        kd, ki = 2 * float(g.pos_damping) * float(g.pos_freq), float(g.pos_integral)
        a = [acc_ref[i] - kp * e_p[i] - kd * e_v[i] - ki * float(it[i]) for i in range(3)]
        f = [m * a[0], m * a[1], min(m * (a[2] - grav), -0.2 * m * grav)]
        horiz = math.hypot(f[0], f[1])
        max_h = math.tan(float(g.max_tilt)) * -f[2]
        if horiz > max_h:
            f[0] *= max_h / horiz
            f[1] *= max_h / horiz
        return f[0], f[1], f[2]

    def wrench(
        self,
        state: np.ndarray,
        pos_ref: np.ndarray,
        vel_ref: np.ndarray,
        dt: float,
        acc_ref: np.ndarray | None = None,
        yaw_ref: float = 0.0,
    ) -> tuple[float, np.ndarray]:
        """Return the commanded thrust ``lambda`` (N) and torque ``gamma`` (N m, FRD).

        Parameters
        ----------
        state : np.ndarray
        pos_ref : np.ndarray
        vel_ref : np.ndarray
        dt : float
            Time step (s).
        acc_ref : np.ndarray | None, optional
        yaw_ref : float, optional
        """
        _, _, rot, w = _split(state)
        force = self.desired_force(state, pos_ref, vel_ref, acc_ref, dt)
        b3 = -force / np.linalg.norm(force)
        b1c = np.array([np.cos(yaw_ref), np.sin(yaw_ref), 0.0])
        b2 = _cross(b3, b1c)
        b2 /= np.linalg.norm(b2)
        rot_d = np.column_stack([_cross(b2, b3), b2, b3])
        e_r = 0.5 * vee(rot_d.T @ rot - rot.T @ rot_d)
        g = self.gains
        freq = g.att_freq * np.array([1.0, 1.0, g.yaw_freq_ratio])
        inertia = np.asarray(self.params.inertia)
        torque = -inertia * (freq**2 * e_r + 2 * g.att_damping * freq * w)
        torque = torque + _cross(w, inertia * w)
        thrust = float(-force @ (rot @ E3))
        return max(thrust, 0.0), torque

    def update(
        self,
        state: np.ndarray,
        pos_ref: np.ndarray,
        vel_ref: np.ndarray,
        dt: float,
        acc_ref: np.ndarray | None = None,
        yaw_ref: float = 0.0,
    ) -> np.ndarray:
        """Return rotor speeds (rad/s, shape (4,)) that steer ``state`` to the reference.

        Parameters
        ----------
        state : array_like, shape (18,)
            Current state, NED / FRD (see :func:`state_from_enu`).
        pos_ref, vel_ref : array_like, shape (3,)
            Virtual-point position (m) and velocity (m/s), NED.
        dt : float
            Control period (s), used by the integral.
        acc_ref : array_like, shape (3,), optional
            Feed-forward acceleration (m/s^2); zero if omitted.
        yaw_ref : float
            Desired heading (rad, from north towards east).
        """
        thrust, torque = self.wrench(state, pos_ref, vel_ref, dt, acc_ref, yaw_ref)
        return unmix(thrust, torque, self.params)


#: Vector map from NED (north, east, down) to ENU (east, north, up) coordinates.
NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: Vector map from body FRD to body FLU (its own inverse).
FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])


def rotor_positions_frd(params: QuadrotorParams) -> np.ndarray:
    """Rotor positions (4, 3) in the FRD body frame: front, right, back, left.

    Parameters
    ----------
    params : QuadrotorParams

    Examples
    --------
    >>> rotor_positions_frd(QuadrotorParams(arm_length=1.0, max_rotor_speed=1e4))
    array([[ 1.,  0.,  0.],
           [ 0.,  1.,  0.],
           [-1.,  0.,  0.],
           [ 0., -1.,  0.]])
    """
    arm = params.arm_length
    return np.array([[arm, 0, 0], [0, arm, 0], [-arm, 0, 0], [0, -arm, 0]], dtype=float)


def state_from_enu(
    pos: np.ndarray, vel: np.ndarray, rot_enu_flu: np.ndarray, omega_flu: np.ndarray
) -> np.ndarray:
    """Build the NED/FRD 18-vector from ENU world / FLU body measurements (e.g. PyBullet).

    ``rot_enu_flu`` maps FLU body vectors to ENU world vectors; ``omega_flu`` is the body
    angular velocity in FLU (PyBullet reports it in the world frame: rotate it first by
    ``rot_enu_flu.T``).

    Parameters
    ----------
    pos : np.ndarray
    vel : np.ndarray
    rot_enu_flu : np.ndarray
    omega_flu : np.ndarray

    Examples
    --------
    >>> x = state_from_enu(np.array([1.0, 2.0, 3.0]), np.zeros(3), np.eye(3), np.zeros(3))
    >>> x[:3], bool(np.allclose(x[6:15].reshape(3, 3), hover_state(np.zeros(3), np.pi / 2)[6:15]
    ...     .reshape(3, 3)))
    (array([ 2.,  1., -3.]), True)
    """
    rot = NED_TO_ENU @ np.asarray(rot_enu_flu, float) @ FRD_TO_FLU
    return np.concatenate(
        [NED_TO_ENU @ pos, NED_TO_ENU @ vel, rot.ravel(), FRD_TO_FLU @ np.asarray(omega_flu)]
    )


def state_to_enu(state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`state_from_enu`: ``(pos, vel, rot_enu_flu, omega_flu)``.

    Parameters
    ----------
    state : np.ndarray

    Examples
    --------
    >>> x = hover_state(np.array([1.0, 2.0, -3.0]), 0.3)
    >>> bool(np.allclose(state_from_enu(*state_to_enu(x)), x))
    True
    """
    p, v, rot, w = _split(state)
    return NED_TO_ENU @ p, NED_TO_ENU @ v, NED_TO_ENU @ rot @ FRD_TO_FLU, FRD_TO_FLU @ w


def rotor_loads_flu(
    rotor_speeds: np.ndarray, params: QuadrotorParams
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-rotor loads for a physics engine with an FLU body frame (PyBullet LINK_FRAME).

    Parameters
    ----------
    rotor_speeds : np.ndarray
    params : QuadrotorParams

    Returns
    -------
    positions : numpy.ndarray, shape (4, 3)
        Rotor positions, FLU (m).
    forces : numpy.ndarray, shape (4, 3)
        Rotor thrusts ``kappa omega^2`` along body +z (FLU up), N.
    torque : numpy.ndarray, shape (3,)
        Total rotor drag torque about body z, FLU (N m); roll and pitch torques come
        from applying the forces at the rotor positions.

    Examples
    --------
    >>> p = QuadrotorParams()
    >>> pos, f, tq = rotor_loads_flu(np.array([1.0, 1.1, 1.2, 1.3]) * 1500, p)
    >>> _, gamma = mix(np.array([1.0, 1.1, 1.2, 1.3]) * 1500, p)
    >>> bool(np.allclose(FRD_TO_FLU @ gamma, np.cross(pos, f).sum(0) + tq))
    True
    """
    w2 = np.asarray(rotor_speeds, float) ** 2
    positions = rotor_positions_frd(params) @ FRD_TO_FLU
    forces = np.zeros((4, 3))
    forces[:, 2] = params.kappa * w2
    yaw_frd = params.beta * (w2[0] - w2[1] + w2[2] - w2[3])
    return positions, forces, np.array([0.0, 0.0, -yaw_frd])


class AttitudeLoop:
    """Inner loop at the physics rate: geometric attitude PD, thrust, mixer inversion.

    The scalar fast path of the inner part of :class:`QuadrotorController` (same law,
    same gains; pinned to it and :func:`unmix` by ``tests/test_sim_bodies.py``) working
    directly in the simulator's ENU world / FLU body frames, so that it can run every
    4 ms without numpy overhead.  The position loop
    (``QuadrotorController.desired_force``) runs at the 50 Hz control rate and hands over
    the desired force.

    Parameters
    ----------
    params : QuadrotorParams
        Vehicle constants.
    att_freq, att_damping, yaw_ratio : float
        ``omega_a``, ``zeta_a`` and the yaw fraction of ``omega_a`` (as in
        :class:`hshc.control.QuadrotorGains`).
    """

    def __init__(
        self,
        params: QuadrotorParams,
        att_freq: float = 25.0,
        att_damping: float = 0.9,
        yaw_ratio: float = 0.4,
    ):
        self.params = params
        j = params.inertia
        fr = (att_freq, att_freq, att_freq * yaw_ratio)
        self.kr = tuple(j[i] * fr[i] ** 2 for i in range(3))
        self.kw = tuple(j[i] * 2 * att_damping * fr[i] for i in range(3))
        self.j = tuple(j)
        self.minv = tuple(tuple(float(x) for x in row) for row in _mixer_inverse(params))
        self.hi = params.max_rotor_speed**2

    def rotor_speeds(
        self, rot: tuple, omega_world: tuple, force: tuple, yaw_ref: float
    ) -> tuple[float, float, float, float]:
        """Rotor speeds for the desired force ``force`` (N, ENU) and heading ``yaw_ref``.

        ``rot`` is PyBullet's row-major 3x3 matrix (body FLU -> world ENU) and
        ``omega_world`` the angular velocity in the world frame.

        Parameters
        ----------
        rot : tuple
        omega_world : tuple
        force : tuple
        yaw_ref : float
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
        return (
            sqrt(0.0 if w0 < 0.0 else (hi if w0 > hi else w0)),
            sqrt(0.0 if w1 < 0.0 else (hi if w1 > hi else w1)),
            sqrt(0.0 if w2 < 0.0 else (hi if w2 > hi else w2)),
            sqrt(0.0 if w3 < 0.0 else (hi if w3 > hi else w3)),
        )
