"""Distributed swarm control of virtual points (Sec. 2.2, eq. ``eq:pit``).

Each VP obeys ``d_i' = u^f_i + u^o_i + u^u_i``: the formation/connectivity field over
the dynamic communication graph, the obstacle field, and a PID on the tracking error
``e_i = T_i - d_i`` to a moving target point ``T_i``.  The paper calls ``e_i`` a
"velocity error" although it defines it as a position difference; it is treated here
as the position error of the VP with respect to the target (project README).

One :meth:`SwarmController.step` is an explicit Euler step made safe: the VP velocity
is saturated and each VP's displacement is limited so that no pair can leave
``(d_min, d_max)`` and no VP can reach an obstacle surface in one step, whatever
``dt`` is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from hshc.control.errors import ControlParameterError, ControlShapeError
from hshc.control.potentials import (
    FormationPotential,
    ObstaclePotential,
    formation_field,
    obstacle_clearance,
    obstacle_field,
    pairwise,
)

__all__ = [
    "neighbours",
    "PIDGains",
    "SwarmController",
    "saturate_norm",
    "formation_plain",
    "shape_plain",
    "shape_field",
    "obstacle_points",
]


def neighbours(positions: np.ndarray, comm_range: float) -> np.ndarray:
    """Adjacency (N, N, bool) of the undirected graph ``|d_i - d_j| <= comm_range``, i != j.

    Parameters
    ----------
    positions : np.ndarray
    comm_range : float

    Examples
    --------
    >>> neighbours(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]), 1.5).astype(int)
    array([[0, 1, 0],
           [1, 0, 0],
           [0, 0, 0]])
    """
    _, dist = pairwise(positions)
    return (dist <= comm_range) & ~np.eye(len(dist), dtype=bool)


def saturate_norm(vectors: np.ndarray, limit: float) -> np.ndarray:
    """Scale each row so its Euclidean norm is at most ``limit`` (direction kept).

    Parameters
    ----------
    vectors : np.ndarray
    limit : float

    Examples
    --------
    >>> saturate_norm(np.array([[3.0, 4.0], [0.3, 0.4]]), 1.0)
    array([[0.6, 0.8],
           [0.3, 0.4]])
    """
    v = np.asarray(vectors, float)
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v * np.minimum(1.0, limit / np.maximum(norm, 1e-300))


def formation_plain(
    points: Sequence[Sequence[float]],
    edges: Sequence[tuple[int, int]],
    potential: FormationPotential,
    cap: float = math.inf,
) -> list[list[float]]:
    """:func:`~hshc.control.potentials.formation_field` on plain rows and a list of
    directed edges ``(i, j)`` (``j`` acts on ``i``), for small teams per tick.

    Parameters
    ----------
    points : Sequence[Sequence[float]]
    edges : Sequence[tuple[int, int]]
    potential : FormationPotential
    cap : float, optional

    Examples
    --------
    >>> f = FormationPotential(1.0, 0.5, 2.0, gain=1.0)
    >>> u = formation_plain([[0.0, 0.0], [1.5, 0.0]], [(0, 1), (1, 0)], f)
    >>> u[0][0] > 0 > u[1][0], u[0][0] + u[1][0] == 0.0  # attract, balanced
    (True, True)
    """
    dim = len(points[0]) if len(points) else 2
    out = [[0.0] * dim for _ in points]
    if dim == 2 and UNROLL_PLANAR:  # the planar case unrolled: the same operations
        for i, j in edges:
            pi, pj = points[i], points[j]
            o0, o1 = pi[0] - pj[0], pi[1] - pj[1]
            d = math.sqrt(o0 * o0 + o1 * o1)
            if i == j or not d > 0:
                continue
            dphi = min(max(potential.derivative_plain(d), -cap), cap)
            oi = out[i]
            oi[0] -= dphi * (o0 / d)
            oi[1] -= dphi * (o1 / d)
        return out
    for i, j in edges:
        off = [points[i][k] - points[j][k] for k in range(dim)]
        d = math.sqrt(sum(c * c for c in off))
        if i == j or not d > 0:
            continue
        dphi = min(max(potential.derivative_plain(d), -cap), cap)
        for k in range(dim):
            out[i][k] -= dphi * (off[k] / d)
    return out


def _nearest_point(points: list, at: Sequence[float]):
    """The first of ``points`` nearest ``at`` (None if there is none)."""
    best, d2 = None, math.inf
    for o in points:
        e = sum((a - b) * (a - b) for a, b in zip(at, o, strict=True))
        if e < d2:
            best, d2 = o, e
    return best


def obstacle_points(o) -> list:
    """The obstacle points of one VP as a list: ``None`` (none), one point, or a list of
    points (an entry of ``step_terms_plain``'s ``obstacles``).

    Parameters
    ----------
    o : sequence or None
        ``None``, one point, or a sequence of points.

    Examples
    --------
    >>> obstacle_points(None), obstacle_points((1.0, 2.0)), obstacle_points([(1.0, 2.0)])
    ([], [(1.0, 2.0)], [(1.0, 2.0)])
    """
    if o is None or len(o) == 0:
        return []
    if isinstance(o[0], (int, float)):
        return [o]
    return list(o)


#: the plain laws run their planar case through unrolled code (the same floating-point
#: operations in the same order as the general code, several times fewer interpreter
#: steps); False runs the general code (tests compare the two bit for bit)
UNROLL_PLANAR = True


def _shape_push2(o0: float, o1: float, b: Sequence[float]) -> tuple[float, float] | None:
    """:func:`_shape_push` of a planar offset, unrolled (the same operations; ``0.0 +``
    starts each dot product as ``sum`` does)."""
    rho = math.sqrt(o0 * o0 + o1 * o1)
    if not rho > 0:
        return None
    r0, r1 = o0 / rho, o1 / rho
    c = 0.0 + b[0] * r0 + b[1] * r1
    t0, t1 = b[0] - c * r0, b[1] - c * r1
    if c < 0:  # more than 90 degrees off: turn at the full rate
        nt = math.sqrt(t0 * t0 + t1 * t1)
        if nt > 1e-12:
            t0, t1 = t0 / nt, t1 / nt
        else:  # exactly reversed: turn counter-clockwise
            t0, t1 = -r1, r0
    return rho * t0, rho * t1


def _shape_push(off: Sequence[float], b: Sequence[float]) -> list[float] | None:
    """The unit-free tangential correction ``t`` of one pair (see :func:`shape_plain`)."""
    dim = len(off)
    rho = math.sqrt(sum(c * c for c in off))
    if not rho > 0:
        return None
    r = [c / rho for c in off]
    c = sum(b[i] * r[i] for i in range(dim))
    t = [b[i] - c * r[i] for i in range(dim)]
    if c < 0:  # more than 90 degrees off: turn at the full rate
        nt = math.sqrt(sum(x * x for x in t))
        if nt > 1e-12:
            t = [x / nt for x in t]
        elif dim == 2:  # exactly reversed: turn counter-clockwise
            t = [-r[1], r[0]]
        else:
            return None
    return [rho * x for x in t]


def shape_plain(
    points: Sequence[Sequence[float]],
    bearings: Sequence[tuple[int, int, Sequence[float]]],
    gain: float,
    cap: float = math.inf,
) -> list[list[float]]:
    """The formation's shape term: for each ``(i, j, b)`` (``b`` a unit vector, the
    wanted direction of ``d_i - d_j``), VP ``i`` moves by
    ``gain |r| / 2 (b - (b . r^) r^)`` with ``r = d_i - d_j`` (normalised to unit length
    when the pair is more than 90 degrees off ``b``).

    The term is perpendicular to ``r``: it turns the pair towards ``b`` and leaves its
    distance to ``Phi^f`` (to first order); with ``(j, i, -b)`` as well the pair turns
    about its midpoint at ``gain sin(angle)`` rad/s and the team's centre does not move.
    The paper's ``Phi^f`` depends on the distances only, which fix no shape for two
    robots: this is the added part (docs/control.md, "Formation shape").

    Parameters
    ----------
    points : sequence of rows
        The VPs.
    bearings : sequence of (int, int, row)
        ``(i, j, b)``: the wanted unit direction ``b`` of ``d_i - d_j``.
    gain : float
        Turn rate scale (1/s).
    cap : float
        Largest speed (m/s) one pair's term gives a VP (the robots must follow the turn).

    Examples
    --------
    >>> u = shape_plain([[0.0, 0.0], [1.0, 0.0]], [(0, 1, (0.0, -1.0)), (1, 0, (0.0, 1.0))],
    ...                1.0)
    >>> [[round(c, 9) for c in v] for v in u]  # turns the pair, midpoint kept
    [[0.0, -0.5], [0.0, 0.5]]
    """
    dim = len(points[0]) if len(points) else 2
    out = [[0.0] * dim for _ in points]
    if dim == 2 and UNROLL_PLANAR:  # the planar case unrolled: the same operations
        half = 0.5 * gain
        for i, j, b in bearings:
            if i == j:
                continue
            pi, pj = points[i], points[j]
            t2 = _shape_push2(pi[0] - pj[0], pi[1] - pj[1], b)
            if t2 is None:
                continue
            u0, u1 = half * t2[0], half * t2[1]
            n = math.sqrt(u0 * u0 + u1 * u1)
            if n > cap:
                u0, u1 = u0 * (cap / n), u1 * (cap / n)
            oi = out[i]
            oi[0] += u0
            oi[1] += u1
        return out
    for i, j, b in bearings:
        if i == j:
            continue
        t = _shape_push([points[i][k] - points[j][k] for k in range(dim)], b)
        if t is None:
            continue
        u = [0.5 * gain * c for c in t]
        n = math.sqrt(sum(c * c for c in u))
        if n > cap:
            u = [c * (cap / n) for c in u]
        for k in range(dim):
            out[i][k] += u[k]
    return out


def shape_field(
    points: np.ndarray,
    bearings: Sequence[tuple[int, int, Sequence[float]]],
    gain: float,
    cap: float = math.inf,
) -> np.ndarray:
    """:func:`shape_plain` on an (N, dim) array, vectorised over the bearings.

    Parameters
    ----------
    points : numpy.ndarray, shape (N, dim)
        The VPs.
    bearings : sequence of (int, int, row)
        As for :func:`shape_plain`.
    gain : float
        Turn rate scale (1/s).
    cap : float
        Largest speed (m/s) one pair's term gives a VP.

    Examples
    --------
    >>> shape_field(np.array([[0.0, 0.0], [1.0, 0.0]]), [(0, 1, (0.0, -1.0))], 1.0)
    array([[ 0. , -0.5],
           [ 0. ,  0. ]])
    """
    p = np.asarray(points, float)
    out = np.zeros_like(p)
    if not len(bearings):
        return out
    ii = np.array([e[0] for e in bearings], int)
    jj = np.array([e[1] for e in bearings], int)
    b = np.array([tuple(e[2]) for e in bearings], float).reshape(len(ii), -1)
    off = p[ii] - p[jj]
    rho = np.linalg.norm(off, axis=1)
    ok = (rho > 0) & (ii != jj)
    r = off / np.where(ok, rho, 1.0)[:, None]
    c = np.sum(b * r, axis=1)
    t = b - c[:, None] * r
    nt = np.linalg.norm(t, axis=1)
    back = c < 0
    unit = np.where((nt > 1e-12)[:, None], t / np.maximum(nt, 1e-300)[:, None], 0.0)
    if p.shape[1] == 2:
        unit = np.where((nt > 1e-12)[:, None], unit, np.column_stack([-r[:, 1], r[:, 0]]))
    else:
        ok &= ~back | (nt > 1e-12)
    t = np.where(back[:, None], unit, t)
    u = (0.5 * gain * rho)[:, None] * t
    u = saturate_norm(u, cap) if math.isfinite(cap) else u
    np.add.at(out, ii[ok], u[ok])
    return out


@dataclass(frozen=True)
class PIDGains:
    """Gains of ``u^u = K_P e + K_I int e + K_D e'`` (eq. ``eq:un``).

    Parameters
    ----------
    kp : float
        Proportional gain (1/s).
    ki : float
        Integral gain (1/s^2).
    kd : float
        Derivative gain (dimensionless); ``e'`` is a backward difference.
    integral_limit : float
        Bound on each component of ``int e`` (m s), anti-windup.
    kp_ramp : float
        ``T_P`` (s) of the gain schedule ``K_P(t) = kp min(1, t_on / T_P)``, ``t_on`` the
        time the term has been on (counted from the first step, ``dt``): a bumpless
        switch-on of ``u^u``.  0 keeps ``K_P`` constant.  The paper writes ``K_P(t)``
        without its schedule (docs/control.md, "Tracking term").

    Examples
    --------
    >>> g = PIDGains(kp=2.0, kp_ramp=1.0)
    >>> g.kp_plain(0.25), g.kp_plain(3.0), PIDGains(kp=2.0).kp_plain(0.0)
    (0.5, 2.0, 2.0)
    """

    kp: float = 2.0
    ki: float = 0.5
    kd: float = 0.0
    integral_limit: float = 1.0
    kp_ramp: float = 0.0

    def __post_init__(self) -> None:
        if min(self.kp, self.ki, self.kd, self.integral_limit, self.kp_ramp) < 0:
            raise ControlParameterError(f"PID gains must be >= 0, got {self}")

    def kp_plain(self, t_on: float) -> float:
        """``K_P(t)`` after the term has been on for ``t_on`` seconds.

        Parameters
        ----------
        t_on : float
            Time since the term was switched on, this step included (s).
        """
        if self.kp_ramp <= 0 or t_on >= self.kp_ramp:
            return self.kp
        return self.kp * max(t_on, 0.0) / self.kp_ramp


@dataclass
class SwarmController:
    """Stateful integrator of the VP dynamics of ``N`` robots (vectorised).

    Parameters
    ----------
    formation : FormationPotential
        ``Phi^f`` with ``D_f``, ``d_min``, ``d_max``.
    obstacle : ObstaclePotential
        ``Phi^o`` with ``D_o``.
    pid : PIDGains
        Gains of ``u^u``.
    comm_range : float
        Communication range defining the dynamic neighbour sets (m); must be at least
        ``d_max`` so that a connected pair stays connected.
    max_speed : float
        Saturation of ``|d_i'|`` (m/s).
    max_tracking_speed : float
        Saturation of ``|u^u_i|`` (m/s); sets the obstacle clearance bound.
    step_fraction : float
        In ``(0, 1)``: a VP moves at most this fraction of half its smallest margin to a
        distance limit of a neighbour, and of its clearance to any obstacle.
    force_cap : float
        Clip of ``|phi'|`` and ``|psi'|`` per pair (m/s); keeps sums finite.
    shape_gain : float
        Turn rate scale (1/s) of the formation's shape term (:func:`shape_plain`).
    shape_cap : float
        Largest speed (m/s) of the shape term per pair.
    hull_guard : float
        Clearance (m) of a robot's body, as its sensor measures it, below which ``u^o``
        also acts on the body's side (the hull term of :meth:`step_terms_plain`); 0
        turns it off.

    Attributes
    ----------
    velocity : numpy.ndarray or None
        VP velocity ``d'`` (N, dim) actually applied in the last :meth:`step` (after
        saturation and step limiting): the ``vel_ref`` for the robot trackers.

    Notes
    -----
    Step limiting: with ``g_ij`` the margin of pair ``(i, j)`` to the limit it could
    cross, VP ``i`` moves at most ``s g_ij / 2`` (``s = step_fraction``), so the pair
    distance changes by at most ``s g_ij < g_ij``.  Every VP also moves at most
    ``s (comm_range - d_min) / 2``, so two VPs that are not yet neighbours cannot jump
    below ``d_min`` either.  Likewise a VP moves at most ``s rho``
    towards an obstacle at clearance ``rho``.  If ``|u^u| <= v_u`` and no neighbour acts,
    a VP whose clearance is below ``rho* = obstacle.clearance_for_speed(v_u)`` has an
    outward velocity, hence its clearance never falls below
    ``max(rho* - max_speed dt, (1 - s) rho*)`` unless it started lower.

    Examples
    --------
    >>> ctl = SwarmController(comm_range=2.0)
    >>> vps = np.array([[0.0, 0.0], [1.2, 0.0]])
    >>> for _ in range(400):
    ...     vps = ctl.step(vps, vps, np.empty((0, 2)), 0.02)  # targets = current VPs
    >>> round(float(np.linalg.norm(vps[0] - vps[1])), 3)  # a pair outside d_max joins
    1.0
    """

    formation: FormationPotential = field(default_factory=FormationPotential)
    obstacle: ObstaclePotential = field(default_factory=ObstaclePotential)
    pid: PIDGains = field(default_factory=PIDGains)
    comm_range: float = 3.0
    max_speed: float = 1.0
    max_tracking_speed: float = 0.8
    step_fraction: float = 0.5
    force_cap: float = 5.0
    integral: np.ndarray | None = None
    prev_error: np.ndarray | None = None
    velocity: np.ndarray | None = None
    row_integral: list | None = None
    row_prev: list | None = None
    on_time: np.ndarray | None = None
    row_on: list | None = None
    shape_gain: float = 1.0
    shape_cap: float = math.inf
    hull_guard: float = 0.0

    def __post_init__(self) -> None:
        if self.comm_range < self.formation.d_max:
            raise ControlParameterError(
                f"comm_range {self.comm_range} < d_max {self.formation.d_max}: "
                "a pair at the connectivity limit would drop out of the graph"
            )
        if not 0 < self.step_fraction < 1:
            raise ControlParameterError(
                f"step_fraction must be in (0, 1), got {self.step_fraction}"
            )
        for name in ("max_speed", "max_tracking_speed", "force_cap"):
            if not getattr(self, name) > 0:
                raise ControlParameterError(f"{name} must be > 0, got {getattr(self, name)}")
        if not self.hull_guard >= 0:
            raise ControlParameterError(f"hull_guard must be >= 0, got {self.hull_guard}")

    def reset(self) -> None:
        """Forget the PID integral and the previous error."""
        self.integral = None
        self.prev_error = None
        self.velocity = None
        self.row_integral = None
        self.row_prev = None
        self.on_time = None
        self.row_on = None

    def reset_integral(self, rows: Sequence[int]) -> None:
        """Zero the PID integral of ``rows`` (both forms): a VP whose tracked reference
        changes (it joins or leaves a formation) starts the integral of the new error,
        so the VPs of one formation keep equal ``u^u``.

        Parameters
        ----------
        rows : sequence of int
            The VPs whose integral restarts.
        """
        for k in rows:
            if self.integral is not None:
                self.integral[k] = 0.0
            if self.row_integral is not None:
                self.row_integral[k] = [0.0] * len(self.row_integral[k])

    def _kp(self, on_time: np.ndarray) -> np.ndarray:
        """``K_P(t)`` per row of ``on_time`` (see :class:`PIDGains`)."""
        g = self.pid
        if g.kp_ramp <= 0:
            return np.full(on_time.shape, g.kp)
        return g.kp * np.minimum(np.maximum(on_time, 0.0) / g.kp_ramp, 1.0)

    def tracking_input(
        self,
        vps: np.ndarray,
        targets: np.ndarray,
        dt: float,
        target_velocities: np.ndarray | None = None,
    ) -> np.ndarray:
        """``u^u`` (N, dim): PID with ``K_P(t)`` on ``e = T - d`` plus optional
        target-velocity feed-forward (every row on since the last :meth:`reset`).

        Parameters
        ----------
        vps : np.ndarray
            The virtual points (N, dim).
        targets : np.ndarray
            Their targets ``T`` (N, dim).
        dt : float
            Time step (s).
        target_velocities : np.ndarray | None, optional
            Feed-forward velocities of the targets (N, dim).
        """
        err = np.asarray(targets, float) - vps
        g = self.pid
        if self.integral is None or self.integral.shape != err.shape:
            self.integral, self.prev_error = np.zeros_like(err), err
            self.on_time = np.zeros(len(err))
        on = (self.on_time if self.on_time is not None else np.zeros(len(err))) + dt
        self.on_time = on
        self.integral = np.clip(self.integral + err * dt, -g.integral_limit, g.integral_limit)
        deriv = (err - self.prev_error) / dt
        self.prev_error = err
        u = self._kp(on)[:, None] * err + g.ki * self.integral + g.kd * deriv
        if target_velocities is not None:
            u = u + np.asarray(target_velocities, float)
        return saturate_norm(u, self.max_tracking_speed)

    def tracking_plain(
        self,
        vps: Sequence[Sequence[float]],
        targets: Sequence[Sequence[float]],
        dt: float,
        target_velocities: Sequence[Sequence[float]] | None = None,
        active: Sequence[bool] | None = None,
        refs: Sequence[Sequence[float]] | None = None,
    ) -> list[list[float]]:
        """:meth:`tracking_input` on plain rows (lists of any dimension), for small teams.

        Keeps its own PID state (``row_integral``, ``row_prev``, ``row_on``), so do not
        mix the two forms on one controller.  Rows with ``active`` false get ``u^u = 0``
        and their PID state is reset (the term is switched off).  ``refs`` (default: the
        VPs) are the points whose error ``e = T - ref`` is tracked: the formation's
        centre for a VP in formation (its spacing is then left to ``u^f``).

        Parameters
        ----------
        vps : Sequence[Sequence[float]]
        targets : Sequence[Sequence[float]]
        dt : float
            Time step (s).
        target_velocities : Sequence[Sequence[float]] | None, optional
        active : Sequence[bool] | None, optional
        refs : Sequence[Sequence[float]] | None, optional
            The tracked points (default: the VPs).

        Examples
        --------
        >>> ctl = SwarmController(pid=PIDGains(kp=1.0, ki=0.0), max_tracking_speed=10.0)
        >>> ctl.tracking_plain([[0.0, 0.0]], [[1.0, 2.0]], 0.02)
        [[1.0, 2.0]]
        """
        g = self.pid
        lim = g.integral_limit
        dim = len(vps[0]) if len(vps) else 2
        src = vps if refs is None else refs
        err = [[t[i] - v[i] for i in range(dim)] for v, t in zip(src, targets, strict=True)]
        if self.row_integral is None or len(self.row_integral) != len(err):
            self.row_integral = [[0.0] * dim for _ in err]
            self.row_prev = [list(e) for e in err]
            self.row_on = [0.0] * len(err)
        out = []
        vmax = self.max_tracking_speed
        for k, e in enumerate(err):
            if active is not None and not active[k]:
                self.row_integral[k] = [0.0] * dim
                self.row_prev[k] = [0.0] * dim  # type: ignore[index]
                self.row_on[k] = 0.0  # type: ignore[index]
                out.append([0.0] * dim)
                continue
            it, prev = self.row_integral[k], self.row_prev[k]  # type: ignore[index]
            self.row_on[k] += dt  # type: ignore[index]
            kp = g.kp_plain(self.row_on[k])  # type: ignore[index]
            if dim == 2 and UNROLL_PLANAR:  # unrolled: the same operations, same order
                e0, e1 = e
                i0 = it[0] = min(max(it[0] + e0 * dt, -lim), lim)
                i1 = it[1] = min(max(it[1] + e1 * dt, -lim), lim)
                u0 = kp * e0 + g.ki * i0 + g.kd * ((e0 - prev[0]) / dt)
                u1 = kp * e1 + g.ki * i1 + g.kd * ((e1 - prev[1]) / dt)
                if target_velocities is not None:  # deviation: feed-forward
                    tvk = target_velocities[k]
                    u0 += tvk[0]
                    u1 += tvk[1]
                self.row_prev[k] = e  # type: ignore[index]
                n = math.sqrt(u0 * u0 + u1 * u1)
                out.append([u0 * (vmax / n), u1 * (vmax / n)] if n > vmax else [u0, u1])
                continue
            u = [0.0] * dim
            for i in range(dim):
                it[i] = min(max(it[i] + e[i] * dt, -lim), lim)
                u[i] = kp * e[i] + g.ki * it[i] + g.kd * ((e[i] - prev[i]) / dt)
                if target_velocities is not None:  # deviation: feed-forward (docs/control.md)
                    u[i] += target_velocities[k][i]
            self.row_prev[k] = e  # type: ignore[index]
            n = math.sqrt(sum(c * c for c in u))
            if n > vmax:
                u = [c * (vmax / n) for c in u]
            out.append(u)
        return out

    def step_terms(
        self,
        vps: np.ndarray,
        targets: np.ndarray,
        target_velocities: np.ndarray,
        tracking: np.ndarray,
        obstacles: np.ndarray,
        edges: np.ndarray,
        limit_edges: np.ndarray,
        dt: float,
        refs: np.ndarray | None = None,
        bearings: Sequence[tuple[int, int, Sequence[float]]] = (),
    ) -> tuple[np.ndarray, np.ndarray]:
        """One step of ``d' = u^u + u^f + u^o`` with each term switched per VP.

        The law the simulator runs: the control events of the plant select the terms
        (Sec. 4.2), so each VP has its own.  ``tracking[i]`` switches ``u^u`` (PID with
        ``K_P(t)`` on ``T_i - ref_i`` plus the target-velocity feed-forward; off: zero
        and PID reset; ``refs`` default to the VPs); ``obstacles`` is (N, dim) or
        (N, M, dim): the obstacle points acting on each VP (rows of NaN: none), ``u^o``
        is summed over them (eq. ``uo``); ``edges`` are the directed pairs ``(i, j)`` of
        ``u^f`` (``j`` acts on ``i``); ``bearings`` the shape terms
        (:func:`shape_plain`); ``limit_edges`` the pairs whose distance margin limits VP
        ``i``'s step.  The sum is saturated at ``max_speed``; the step is limited by
        ``step_fraction`` of the nearest obstacle's clearance and of half each limiting
        pair's margin (see the class Notes).

        Parameters
        ----------
        vps : np.ndarray
        targets : np.ndarray
        target_velocities : np.ndarray
        tracking : np.ndarray
        obstacles : np.ndarray
        edges : np.ndarray
        limit_edges : np.ndarray
        dt : float
            Time step (s).
        refs : np.ndarray | None, optional
            The tracked points (default: the VPs).
        bearings : sequence of (int, int, direction), optional
            The shape terms (:func:`shape_plain`).

        Returns
        -------
        new_vps, velocities : numpy.ndarray
            Positions after the step and the applied velocity ``step / dt``.
        """
        vps = np.asarray(vps, float)
        n, dim = vps.shape
        on = np.asarray(tracking, bool)
        # deviation: e = T - ref, ref the formation's centre in a formation (docs/control.md)
        ref = vps if refs is None else np.asarray(refs, float)
        err = np.where(on[:, None], np.asarray(targets, float) - ref, 0.0)
        g = self.pid
        if self.integral is None or self.integral.shape != err.shape:
            self.integral, self.prev_error = np.zeros_like(err), err.copy()
            self.on_time = np.zeros(n)
        self.on_time = np.where(on, self.on_time + dt, 0.0)  # type: ignore[operator]
        self.integral = np.where(
            on[:, None], np.clip(self.integral + err * dt, -g.integral_limit, g.integral_limit), 0.0
        )
        prev = np.where(on[:, None], self.prev_error if self.prev_error is not None else err, 0.0)
        uu = self._kp(self.on_time)[:, None] * err + g.ki * self.integral + g.kd * (err - prev) / dt
        uu = saturate_norm(
            uu + np.where(on[:, None], target_velocities, 0.0), self.max_tracking_speed
        )
        self.prev_error = err
        adj = np.zeros((n, n), bool)
        if len(edges):
            adj[np.asarray(edges)[:, 0], np.asarray(edges)[:, 1]] = True
        u = uu + formation_field(vps, adj, self.formation, self.force_cap)
        u = u + shape_field(vps, bearings, self.shape_gain, self.shape_cap)
        obs = np.asarray(obstacles, float).reshape(n, -1, dim)
        have = ~np.isnan(obs).any(axis=2)
        off = np.where(have[..., None], vps[:, None, :] - np.nan_to_num(obs), 0.0)
        rho = np.linalg.norm(off, axis=2)
        near = have & (rho > 0) & (rho < self.obstacle.influence)
        safe = np.where(near, rho, 1.0)
        push = np.minimum(-self.obstacle.derivative(safe), self.force_cap)
        u = u + np.where(near[..., None], push[..., None] * off / safe[..., None], 0.0).sum(axis=1)
        u = saturate_norm(u, self.max_speed)
        allowed = np.where(have & (rho > 0), self.step_fraction * rho, np.inf).min(
            axis=1, initial=np.inf
        )
        for i, j in np.asarray(limit_edges, int).reshape(-1, 2):
            d = float(np.linalg.norm(vps[i] - vps[j]))
            allowed[i] = min(allowed[i], 0.5 * self.step_fraction * self.pair_margin(d))
        step = _limit(u * dt, allowed)
        return vps + step, step / dt

    def step_terms_plain(
        self,
        vps: Sequence[Sequence[float]],
        targets: Sequence[Sequence[float]],
        target_velocities: Sequence[Sequence[float]],
        tracking: Sequence[bool],
        obstacles: Sequence,
        edges: Sequence[tuple[int, int]],
        limit_edges: Sequence[tuple[int, int]],
        dt: float,
        refs: Sequence[Sequence[float]] | None = None,
        bearings: Sequence[tuple[int, int, Sequence[float]]] = (),
        reflex: Sequence[float | None] | None = None,
        hull: Sequence[tuple[Sequence[float], float] | None] | None = None,
    ) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
        """:meth:`step_terms` on plain rows, for a tick of a small team: the same law,
        several times faster than numpy on a few 2- or 3-vectors (pinned to it by
        ``tests/test_control_scalar.py``).  ``obstacles[i]`` is ``None``, one point, or a
        list of points (``u^o`` summed over them).  Keeps the row PID state of
        :meth:`tracking_plain`.

        Parameters
        ----------
        vps : Sequence[Sequence[float]]
        targets : Sequence[Sequence[float]]
        target_velocities : Sequence[Sequence[float]]
        tracking : Sequence[bool]
        obstacles : Sequence[Sequence[float] | None]
        edges : Sequence[tuple[int, int]]
        limit_edges : Sequence[tuple[int, int]]
        dt : float
            Time step (s).
        refs : Sequence[Sequence[float]] | None, optional
            The tracked points (default: the VPs).
        bearings : Sequence[tuple[int, int, Sequence[float]]], optional
            The shape terms (:func:`shape_plain`).
        reflex : Sequence[float | None], optional
            Per member, the obstacle distance its sensor measured when ``u^o`` is its
            only term (the avoidance reflex on detection), else None.  When no obstacle
            point lies within the potential's influence of the VP (the sensor sits on
            the body, which the VP leads, and its range is noisy), the nearest point
            pushes the VP as the potential would at the measured distance: the reflex
            acts on what was detected.
        hull : Sequence[tuple[Sequence[float], float] | None], optional
            Per member whose obstacle term acts, its body's position and the clearance
            its sensor measured, else None.  When that clearance is below
            :attr:`hull_guard`, the VP is also pushed as the potential would push the
            body at that clearance, away from the obstacle point nearest the body: the
            VP keeps its own clearance, but the body that tracks it from behind can
            cut a corner the VP goes round, and meet the obstacle with its hull.

        Examples
        --------
        >>> ctl = SwarmController(pid=PIDGains(kp=1.0, ki=0.0), max_speed=5.0,
        ...                       max_tracking_speed=5.0)
        >>> ctl.step_terms_plain([(0.0, 0.0)], [(1.0, 0.0)], [(0.0, 0.0)], [True], [None],
        ...                     [], [], 0.1)
        ([(0.1, 0.0)], [(1.0, 0.0)])
        """
        n = len(vps)
        dim = len(vps[0]) if n else 2
        u = self.tracking_plain(vps, targets, dt, target_velocities, tracking, refs)
        if edges:
            uf = formation_plain(vps, edges, self.formation, self.force_cap)
            u = [[a[i] + b[i] for i in range(dim)] for a, b in zip(u, uf, strict=True)]
        if bearings:
            us = shape_plain(vps, bearings, self.shape_gain, self.shape_cap)
            u = [[a[i] + b[i] for i in range(dim)] for a, b in zip(u, us, strict=True)]
        if dim == 2 and UNROLL_PLANAR:
            return self._step_plain2(vps, u, obstacles, limit_edges, dt, reflex, hull)
        allowed = [math.inf] * n
        infl, cap, obstacle = self.obstacle.influence, self.force_cap, self.obstacle
        for k in range(n):
            pushed = False
            for o in obstacle_points(obstacles[k]):
                off = [vps[k][i] - o[i] for i in range(dim)]
                rho = math.sqrt(sum(c * c for c in off))
                if 0 < rho < infl:
                    push = min(-obstacle.derivative_plain(rho), cap)
                    for i in range(dim):
                        u[k][i] += push * off[i] / rho
                    pushed = True
                if rho > 0:
                    allowed[k] = min(allowed[k], self.step_fraction * rho)
            meas = reflex[k] if reflex is not None else None
            if meas is not None and not pushed and 0 < meas < infl:
                pts = obstacle_points(obstacles[k])
                if pts:
                    off = [vps[k][i] - pts[0][i] for i in range(dim)]
                    rho = math.sqrt(sum(c * c for c in off))
                    if rho > 0:
                        push = min(-obstacle.derivative_plain(meas), cap)
                        for i in range(dim):
                            u[k][i] += push * off[i] / rho
            body = hull[k] if hull is not None else None
            if body is not None and 0 < body[1] < self.hull_guard:
                near = _nearest_point(obstacle_points(obstacles[k]), body[0])
                if near is not None:
                    off = [body[0][i] - near[i] for i in range(dim)]
                    r = math.sqrt(sum(c * c for c in off))
                    if r > 0:
                        push = min(-obstacle.derivative_plain(body[1]), cap)
                        for i in range(dim):
                            u[k][i] += push * off[i] / r
        for i, j in limit_edges:
            d = math.dist(vps[i], vps[j])
            allowed[i] = min(allowed[i], 0.5 * self.step_fraction * self.pair_margin(d))
        new_vp, new_vel = [], []
        vmax = self.max_speed
        for k in range(n):
            uk = u[k]
            norm = math.sqrt(sum(c * c for c in uk))
            if norm > vmax:
                uk = [c * (vmax / norm) for c in uk]
            st = [c * dt for c in uk]
            sn = math.sqrt(sum(c * c for c in st))
            if sn > allowed[k]:
                st = [c * (allowed[k] / sn) for c in st]
            new_vp.append(tuple(vps[k][i] + st[i] for i in range(dim)))
            new_vel.append(tuple(c / dt for c in st))
        return new_vp, new_vel

    def _step_plain2(
        self,
        vps: Sequence[Sequence[float]],
        u: list[list[float]],
        obstacles: Sequence,
        limit_edges: Sequence[tuple[int, int]],
        dt: float,
        reflex: Sequence[float | None] | None,
        hull: Sequence[tuple[Sequence[float], float] | None] | None = None,
    ) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
        """The rest of :meth:`step_terms_plain` for planar VPs (``u`` holds the tracking,
        formation and shape terms): the obstacle term, the saturation and the step
        limits, unrolled; the same operations in the same order as the general code."""
        n = len(vps)
        allowed = [math.inf] * n
        infl, cap, obstacle = self.obstacle.influence, self.force_cap, self.obstacle
        frac = self.step_fraction
        for k in range(n):
            pushed = False
            vx, vy = vps[k][0], vps[k][1]
            uk = u[k]
            pts = obstacle_points(obstacles[k])
            for o in pts:
                o0, o1 = vx - o[0], vy - o[1]
                rho = math.sqrt(o0 * o0 + o1 * o1)
                if 0 < rho < infl:
                    push = min(-obstacle.derivative_plain(rho), cap)
                    uk[0] += push * o0 / rho
                    uk[1] += push * o1 / rho
                    pushed = True
                if rho > 0:
                    allowed[k] = min(allowed[k], frac * rho)
            meas = reflex[k] if reflex is not None else None
            if meas is not None and not pushed and 0 < meas < infl and pts:
                o0, o1 = vx - pts[0][0], vy - pts[0][1]
                rho = math.sqrt(o0 * o0 + o1 * o1)
                if rho > 0:
                    push = min(-obstacle.derivative_plain(meas), cap)
                    uk[0] += push * o0 / rho
                    uk[1] += push * o1 / rho
            body = hull[k] if hull is not None else None
            if body is not None and 0 < body[1] < self.hull_guard:
                near = _nearest_point(pts, body[0])
                if near is not None:
                    o0, o1 = body[0][0] - near[0], body[0][1] - near[1]
                    r = math.sqrt(o0 * o0 + o1 * o1)
                    if r > 0:
                        push = min(-obstacle.derivative_plain(body[1]), cap)
                        uk[0] += push * o0 / r
                        uk[1] += push * o1 / r
        for i, j in limit_edges:
            d = math.dist(vps[i], vps[j])
            allowed[i] = min(allowed[i], 0.5 * frac * self.pair_margin(d))
        new_vp: list[tuple[float, ...]] = []
        new_vel: list[tuple[float, ...]] = []
        vmax = self.max_speed
        for k in range(n):
            u0, u1 = u[k]
            norm = math.sqrt(u0 * u0 + u1 * u1)
            if norm > vmax:
                u0, u1 = u0 * (vmax / norm), u1 * (vmax / norm)
            s0, s1 = u0 * dt, u1 * dt
            sn = math.sqrt(s0 * s0 + s1 * s1)
            if sn > allowed[k]:
                s0, s1 = s0 * (allowed[k] / sn), s1 * (allowed[k] / sn)
            new_vp.append((vps[k][0] + s0, vps[k][1] + s1))
            new_vel.append((s0 / dt, s1 / dt))
        return new_vp, new_vel

    def pair_margin(self, d: float) -> float:
        """Margin of one pair at distance ``d`` to the limit it could cross (see Notes).

        Parameters
        ----------
        d : float
        """
        f = self.formation
        if f.d_min < d < f.d_max:
            return min(d - f.d_min, f.d_max - d)
        return d - f.d_min if d >= f.d_max else f.d_max - d

    def _pair_margins(self, vps: np.ndarray, adjacency: np.ndarray) -> np.ndarray:
        """Per VP, the smallest margin to a distance limit over its neighbours (inf if none)."""
        _, dist = pairwise(vps)
        f = self.formation
        inside = f.inside(dist)
        margin = np.where(
            inside,
            np.minimum(dist - f.d_min, f.d_max - dist),
            np.where(dist >= f.d_max, dist - f.d_min, f.d_max - dist),
        )
        return np.min(np.where(adjacency, margin, np.inf), axis=1, initial=np.inf)

    def velocities(
        self,
        vps: np.ndarray,
        targets: np.ndarray,
        obstacles: np.ndarray,
        dt: float,
        target_velocities: np.ndarray | None = None,
        radii: np.ndarray | float = 0.0,
        formation_enabled: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Saturated ``d'`` (N, dim) and the adjacency used (updates the PID state).

        Parameters
        ----------
        vps : np.ndarray
        targets : np.ndarray
        obstacles : np.ndarray
        dt : float
            Time step (s).
        target_velocities : np.ndarray | None, optional
        radii : np.ndarray | float, optional
        formation_enabled : bool, optional
        """
        adj = neighbours(vps, self.comm_range)
        u = self.tracking_input(vps, targets, dt, target_velocities)
        if formation_enabled:
            u = u + formation_field(vps, adj, self.formation, self.force_cap)
        u = u + obstacle_field(vps, obstacles, self.obstacle, radii, self.force_cap)
        return saturate_norm(u, self.max_speed), adj

    def step(
        self,
        vps: np.ndarray,
        targets: np.ndarray,
        obstacles: np.ndarray,
        dt: float,
        target_velocities: np.ndarray | None = None,
        radii: np.ndarray | float = 0.0,
        formation_enabled: bool = True,
    ) -> np.ndarray:
        """Advance the VPs by ``dt`` and return the new positions (N, dim).

        Parameters
        ----------
        vps : array_like, shape (N, dim)
            Current virtual points.
        targets : array_like, shape (N, dim)
            Target points ``T_i`` (e.g. from :class:`hshc.control.planning.PathFollower`).
        obstacles : array_like, shape (M, dim)
            Obstacle centres ``d^o``; ``M`` may be 0.
        dt : float
            Step (s), > 0.
        target_velocities : array_like, shape (N, dim), optional
            Feed-forward of the target motion added to ``u^u``.
        radii : float or array_like, shape (M,)
            Obstacle radii; clearance is measured to the surface.
        formation_enabled : bool
            False drops ``u^f`` and the pair step limits (formation event disabled).
        """
        vps = np.asarray(vps, float)
        if vps.ndim != 2 or np.shape(targets) != vps.shape:
            raise ControlShapeError(
                f"vps and targets must have equal shape (N, dim), got {vps.shape}, "
                f"{np.shape(targets)}"
            )
        if not dt > 0:
            raise ControlParameterError(f"dt must be > 0, got {dt}")
        obstacles = _obstacle_array(obstacles, vps.shape[1])
        vel, adj = self.velocities(
            vps, targets, obstacles, dt, target_velocities, radii, formation_enabled
        )
        allowed = np.full(len(vps), np.inf)
        if formation_enabled:
            allowed = 0.5 * self.step_fraction * self._pair_margins(vps, adj)
            # A pair beyond comm_range (not yet neighbours) must not jump below d_min.
            reach = 0.5 * self.step_fraction * (self.comm_range - self.formation.d_min)
            allowed = np.minimum(allowed, reach)
        if len(obstacles):
            rho, _ = obstacle_clearance(vps, obstacles, radii)
            # A VP already inside an obstacle is not held back (it has to get out).
            room = np.where(rho > 0, self.step_fraction * rho, np.inf).min(axis=1)
            allowed = np.minimum(allowed, room)
        step = _limit(vel * dt, allowed)
        self.velocity = step / dt
        return vps + step


def _obstacle_array(obstacles: np.ndarray, dim: int) -> np.ndarray:
    """Obstacles as an (M, dim) array; an empty input gives M = 0."""
    obs = np.asarray(obstacles, float)
    if obs.size == 0:
        return np.empty((0, dim))
    if obs.ndim != 2 or obs.shape[1] != dim:
        raise ControlShapeError(f"obstacles must have shape (M, {dim}), got {obs.shape}")
    return obs


def _limit(steps: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Scale each row of ``steps`` to norm at most ``allowed`` (per row)."""
    norm = np.linalg.norm(steps, axis=1)
    scale = np.minimum(1.0, allowed / np.maximum(norm, 1e-300))
    return steps * scale[:, None]
