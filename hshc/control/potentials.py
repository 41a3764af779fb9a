"""Artificial potentials of Sec. 2.2 and the vector fields they induce on virtual points.

The paper states properties, not formulas; the choices here are:

* formation / connectivity, pair distance ``d`` with ``d_min < D_f < d_max``::

      phi(d) = k (d - D_f)^2 / ((d - d_min) (d_max - d))

  zero with zero slope at ``D_f``, ``phi' < 0`` (repulsive) on ``(d_min, D_f)``,
  ``phi' > 0`` (attractive) on ``(D_f, d_max)``, and ``phi -> inf`` at both limits
  (the two vertical asymptotes);
* obstacle, clearance ``rho`` to an obstacle surface with influence distance ``D_o``
  (Khatib 1986)::

      psi(rho) = eta / 2 (1 / rho - 1 / D_o)^2  for rho < D_o,   0 otherwise

  unbounded as ``rho -> 0``, zero with zero slope at ``D_o`` (C1), repulsive inside.

Fields are ``u = -grad``: ``u^f_i = -sum_j phi'(d_ij) (d_i - d_j) / d_ij`` and
``u^o_i = -sum_k psi'(rho_ik) (d_i - o_k) / |d_i - o_k|``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hshc.control.errors import ControlParameterError, ControlShapeError

__all__ = [
    "FormationPotential",
    "ObstaclePotential",
    "pairwise",
    "obstacle_clearance",
    "formation_field",
    "obstacle_field",
]


@dataclass(frozen=True)
class FormationPotential:
    """Pair potential with asymptotes at ``d_min`` and ``d_max`` and its minimum at ``desired``.

    Parameters
    ----------
    desired : float
        ``D_f``, the distance of zero force (m).
    d_min, d_max : float
        Permitted distance range (m); ``0 <= d_min < desired < d_max``.
    gain : float
        ``k`` (m/s; ``phi'`` is a speed because the VP dynamics are first order).

    Notes
    -----
    ``phi'(d) = k (d - D_f) g(d) / M(d)^2`` with ``M = (d - d_min)(d_max - d)`` and
    ``g(d) = d (d_min + d_max - 2 D_f) + D_f (d_min + d_max) - 2 d_min d_max``.  ``g`` is
    affine with ``g(d_min) = (D_f - d_min)(d_max - d_min) > 0`` and
    ``g(d_max) = (d_max - D_f)(d_max - d_min) > 0``, so ``g > 0`` on the whole range and
    ``phi'`` has the sign of ``d - D_f``: repulsive below, attractive above, null at
    ``D_f`` -- exactly the three behaviours the paper requires.

    Examples
    --------
    >>> f = FormationPotential(desired=1.0, d_min=0.9, d_max=1.1)
    >>> float(f.value(1.0)), float(f.derivative(1.0))
    (0.0, 0.0)
    >>> bool(f.derivative(0.95) < 0 < f.derivative(1.05))
    True
    >>> float(f.value(1.1))
    inf
    """

    desired: float = 1.0
    d_min: float = 0.9
    d_max: float = 1.1
    gain: float = 0.01

    def __post_init__(self) -> None:
        if not 0 <= self.d_min < self.desired < self.d_max:
            raise ControlParameterError(
                f"need 0 <= d_min < desired < d_max, got {self.d_min}, {self.desired}, {self.d_max}"
            )
        if not self.gain > 0:
            raise ControlParameterError(f"gain must be > 0, got {self.gain}")

    def inside(self, d: np.ndarray) -> np.ndarray:
        """True where ``d_min < d < d_max``.

        Parameters
        ----------
        d : np.ndarray
        """
        d = np.asarray(d, float)
        return (d > self.d_min) & (d < self.d_max)

    def value(self, d: np.ndarray) -> np.ndarray:
        """``phi(d)``; ``inf`` outside the open range.

        Parameters
        ----------
        d : np.ndarray
        """
        d = np.asarray(d, float)
        m = (d - self.d_min) * (self.d_max - d)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.gain * (d - self.desired) ** 2 / m
        return np.where(self.inside(d), out, np.inf)

    def derivative(self, d: np.ndarray) -> np.ndarray:
        """``phi'(d)``; ``-inf`` below ``d_min`` and ``+inf`` above ``d_max``.

        Parameters
        ----------
        d : np.ndarray
        """
        d = np.asarray(d, float)
        a, b, df = self.d_min, self.d_max, self.desired
        m = (d - a) * (b - d)
        g = d * (a + b - 2 * df) + df * (a + b) - 2 * a * b
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.gain * (d - df) * g / m**2
        return np.where(self.inside(d), out, np.where(d <= a, -np.inf, np.inf))

    def derivative_plain(self, d: float) -> float:
        """:meth:`derivative` of one float, without numpy (per-tick use on small teams).

        Parameters
        ----------
        d : float

        Examples
        --------
        >>> f = FormationPotential(desired=1.0, d_min=0.9, d_max=1.1)
        >>> f.derivative_plain(0.95) == float(f.derivative(0.95)), f.derivative_plain(2.0)
        (True, inf)
        """
        a, b, df = self.d_min, self.d_max, self.desired
        if d <= a:
            return -math.inf
        if d >= b:
            return math.inf
        m = (d - a) * (b - d)
        g = d * (a + b - 2 * df) + df * (a + b) - 2 * a * b
        m2 = m * m
        if m2 == 0.0:  # underflow right at a limit
            return math.copysign(math.inf, d - df)
        return self.gain * (d - df) * g / m2


@dataclass(frozen=True)
class ObstaclePotential:
    """Khatib's FIRAS potential on the clearance ``rho`` to an obstacle surface.

    Parameters
    ----------
    influence : float
        ``D_o`` (m): no force at or beyond this clearance.
    gain : float
        ``eta`` (m^3/s).

    Examples
    --------
    >>> o = ObstaclePotential(influence=1.0, gain=0.1)
    >>> float(o.value(1.0)), float(o.derivative(1.0)), float(o.value(2.0))
    (0.0, 0.0, 0.0)
    >>> float(o.derivative(0.5))  # -eta (1/rho - 1/D_o) / rho^2
    -0.4
    """

    influence: float = 1.0
    gain: float = 0.1

    def __post_init__(self) -> None:
        if not self.influence > 0 or not self.gain > 0:
            raise ControlParameterError(
                f"influence and gain must be > 0, got {self.influence}, {self.gain}"
            )

    def value(self, rho: np.ndarray) -> np.ndarray:
        """``psi(rho)``; ``inf`` for ``rho <= 0``.

        Parameters
        ----------
        rho : np.ndarray
        """
        rho = np.asarray(rho, float)
        with np.errstate(divide="ignore"):
            inv = 1.0 / np.maximum(rho, 0.0) - 1.0 / self.influence
        return np.where(rho < self.influence, 0.5 * self.gain * inv**2, 0.0)

    def derivative(self, rho: np.ndarray) -> np.ndarray:
        """``psi'(rho) <= 0``; ``-inf`` for ``rho <= 0``.

        Parameters
        ----------
        rho : np.ndarray
        """
        rho = np.asarray(rho, float)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            r = np.maximum(rho, 0.0)
            out = -self.gain * (1.0 / r - 1.0 / self.influence) / r**2
        return np.where(rho <= 0, -np.inf, np.where(rho < self.influence, out, 0.0))

    def derivative_plain(self, rho: float) -> float:
        """:meth:`derivative` of one float, without numpy.

        Parameters
        ----------
        rho : float

        Examples
        --------
        >>> o = ObstaclePotential(influence=1.0, gain=0.1)
        >>> o.derivative_plain(0.5), o.derivative_plain(1.5), o.derivative_plain(0.0)
        (-0.4, 0.0, -inf)
        """
        if rho <= 0:
            return -math.inf
        if rho >= self.influence:
            return 0.0
        r2 = rho * rho
        if r2 == 0.0:  # underflow
            return -math.inf
        return -self.gain * (1.0 / rho - 1.0 / self.influence) / r2

    def clearance_for_speed(self, speed: float) -> float:
        """Clearance ``rho*`` at which the repulsive speed ``-psi'(rho*)`` equals ``speed``.

        A VP whose other inputs are bounded by ``speed`` moves away from the obstacle
        whenever ``rho < rho*`` (see :class:`hshc.control.swarm.SwarmController`).

        Parameters
        ----------
        speed : float

        Examples
        --------
        >>> o = ObstaclePotential(influence=1.0, gain=0.1)
        >>> rho = o.clearance_for_speed(0.4)
        >>> round(rho, 6), round(float(-o.derivative(rho)), 6)
        (0.5, 0.4)
        """
        if not speed > 0:
            raise ControlParameterError(f"speed must be > 0, got {speed}")
        from scipy.optimize import brentq  # heavy: imported when used

        return float(brentq(lambda r: -self.derivative(r) - speed, 1e-12, self.influence))


def pairwise(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Differences ``diff[i, j] = p_i - p_j`` (N, N, dim) and distances (N, N).

    Parameters
    ----------
    points : np.ndarray

    Examples
    --------
    >>> _, dist = pairwise(np.array([[0.0, 0.0], [3.0, 4.0]]))
    >>> dist
    array([[0., 5.],
           [5., 0.]])
    """
    p = np.asarray(points, float)
    if p.ndim != 2:
        raise ControlShapeError(f"points must have shape (N, dim), got {p.shape}")
    diff = p[:, None, :] - p[None, :, :]
    return diff, np.linalg.norm(diff, axis=-1)


def formation_field(
    points: np.ndarray,
    adjacency: np.ndarray,
    potential: FormationPotential,
    cap: float = np.inf,
) -> np.ndarray:
    """``u^f`` (N, dim) over the edges of ``adjacency``, with ``|phi'|`` clipped to ``cap``.

    Pairs outside ``(d_min, d_max)`` (a new neighbour still too far) get the capped force
    towards the range, so ``cap`` must be finite if such pairs can occur.

    Parameters
    ----------
    points : np.ndarray
    adjacency : np.ndarray
    potential : FormationPotential
    cap : float, optional

    Examples
    --------
    >>> f = FormationPotential(1.0, 0.5, 2.0, gain=1.0)
    >>> u = formation_field(np.array([[0.0, 0.0], [1.5, 0.0]]), np.ones((2, 2), bool), f)
    >>> bool(u[0, 0] > 0 > u[1, 0]), bool(np.allclose(u.sum(0), 0))  # attract, balanced
    (True, True)
    """
    diff, dist = pairwise(points)
    adj = np.asarray(adjacency, bool) & ~np.eye(len(dist), dtype=bool) & (dist > 0)
    dphi = np.clip(potential.derivative(np.where(adj, dist, potential.desired)), -cap, cap)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = np.where(dist[..., None] > 0, diff / dist[..., None], 0.0)
    return -np.sum(np.where(adj[..., None], dphi[..., None] * unit, 0.0), axis=1)


def obstacle_clearance(
    points: np.ndarray, obstacles: np.ndarray, radii: np.ndarray | float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Clearances ``rho`` (N, M) to spheres/discs and unit vectors away from them (N, M, dim).

    Parameters
    ----------
    points : np.ndarray
    obstacles : np.ndarray
    radii : np.ndarray | float, optional

    Examples
    --------
    >>> rho, _ = obstacle_clearance(np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]]), 1.0)
    >>> rho
    array([[4.]])
    """
    p, o = np.asarray(points, float), np.asarray(obstacles, float).reshape(-1, points.shape[-1])
    diff = p[:, None, :] - o[None, :, :]
    dist = np.linalg.norm(diff, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = np.where(dist[..., None] > 0, diff / dist[..., None], 0.0)
    return dist - np.asarray(radii, float), unit


def obstacle_field(
    points: np.ndarray,
    obstacles: np.ndarray,
    potential: ObstaclePotential,
    radii: np.ndarray | float = 0.0,
    cap: float = np.inf,
) -> np.ndarray:
    """``u^o`` (N, dim): sum of repulsions from obstacles within ``D_o``, each ``<= cap``.

    Parameters
    ----------
    points : np.ndarray
    obstacles : np.ndarray
    potential : ObstaclePotential
    radii : np.ndarray | float, optional
    cap : float, optional

    Examples
    --------
    >>> o = ObstaclePotential(influence=1.0, gain=0.1)
    >>> obstacle_field(np.array([[0.5, 0.0]]), np.array([[0.0, 0.0]]), o)
    array([[0.4, 0. ]])
    """
    p = np.asarray(points, float)
    if np.asarray(obstacles).size == 0:
        return np.zeros_like(p)
    rho, unit = obstacle_clearance(p, obstacles, radii)
    speed = np.minimum(-potential.derivative(rho), cap)
    return np.sum(speed[..., None] * unit, axis=1)
