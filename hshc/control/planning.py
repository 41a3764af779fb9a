"""Planning helpers for the mapping/driving task of Sec. 5.1: grids, A*, path following.

The UAV maps the field with a 2-D lidar into an :class:`OccupancyGrid`, shares it, the
UGVs merge it with their own scans, inflate it by their radius and plan with
:func:`astar` (the paper's "start algorithm", read as A*).  :func:`shortcut` and
:func:`resample` turn the cell path into waypoints, and :class:`PathFollower` moves the
target point ``T_i`` of ``u^u`` along them.  Cells are indexed ``[ix, iy]``; cell
``(ix, iy)`` covers ``[x0 + ix h, x0 + (ix + 1) h) x [y0 + iy h, y0 + (iy + 1) h)``.
"""

from __future__ import annotations

import bisect
import heapq
import math
from dataclasses import dataclass, field, replace

import numpy as np

from hshc.control.errors import ControlParameterError, ControlShapeError, PlanningError

__all__ = [
    "OccupancyGrid",
    "astar_cells",
    "astar",
    "segment_free",
    "shortcut",
    "resample",
    "path_length",
    "PathFollower",
    "ScalarPathFollower",
]

#: :meth:`OccupancyGrid.inflate` shifts the map once per cell of the inflation disc up
#: to this many cells, and uses scipy's distance transform beyond.
INFLATE_SHIFTS_MAX = 400

_SQRT2 = float(np.sqrt(2.0))
# 8-neighbourhood in a fixed order (part of the deterministic tie-breaking).
_MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))


@dataclass(frozen=True)
class OccupancyGrid:
    """Binary occupancy map of a rectangle, with a separate "observed" layer.

    Parameters
    ----------
    origin : tuple of float
        World coordinates ``(x0, y0)`` of the lower-left corner (m).
    resolution : float
        Cell side ``h`` (m).
    occupied : numpy.ndarray of bool, shape (nx, ny)
        True where an obstacle was seen.
    known : numpy.ndarray of bool, shape (nx, ny)
        True where the cell was observed (free or occupied).

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 2.0, 1.0), 0.5)
    >>> g.shape, g.world_to_cell(np.array([[1.9, 0.1]]))
    ((4, 2), array([[3, 0]]))
    """

    origin: tuple[float, float]
    resolution: float
    occupied: np.ndarray = field(repr=False)
    known: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        if not self.resolution > 0:
            raise ControlParameterError(f"resolution must be > 0, got {self.resolution}")
        if self.occupied.ndim != 2 or self.occupied.shape != self.known.shape:
            raise ControlShapeError(
                f"occupied {self.occupied.shape} and known {self.known.shape} must be equal 2-D"
            )
        for arr in (self.occupied, self.known):
            arr.setflags(write=False)

    @classmethod
    def empty(cls, bounds: tuple[float, float, float, float], resolution: float) -> OccupancyGrid:
        """An all-free, all-unknown grid covering ``(xmin, ymin, xmax, ymax)``.

        Parameters
        ----------
        bounds : tuple[float, float, float, float]
        resolution : float
        """
        xmin, ymin, xmax, ymax = bounds
        if not (xmax > xmin and ymax > ymin):
            raise ControlParameterError(f"empty bounds {bounds}")
        if not resolution > 0:
            raise ControlParameterError(f"resolution must be > 0, got {resolution}")
        shape = (
            int(np.ceil((xmax - xmin) / resolution - 1e-9)),
            int(np.ceil((ymax - ymin) / resolution - 1e-9)),
        )
        return cls(
            (float(xmin), float(ymin)),
            float(resolution),
            np.zeros(shape, bool),
            np.zeros(shape, bool),
        )

    @property
    def shape(self) -> tuple[int, int]:
        """``(nx, ny)``."""
        return self.occupied.shape

    def world_to_cell(self, points: np.ndarray) -> np.ndarray:
        """Integer cells (K, 2) of world points (K, 2); may lie outside the grid.

        Parameters
        ----------
        points : np.ndarray
        """
        p = np.atleast_2d(np.asarray(points, float))
        return np.floor((p[:, :2] - np.asarray(self.origin)) / self.resolution).astype(int)

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Centres (K, 2) of cells (K, 2).

        Parameters
        ----------
        cells : np.ndarray
        """
        c = np.atleast_2d(np.asarray(cells, float))
        return np.asarray(self.origin) + (c + 0.5) * self.resolution

    def in_bounds(self, cells: np.ndarray) -> np.ndarray:
        """True for cells inside the grid.

        Parameters
        ----------
        cells : np.ndarray
        """
        c = np.atleast_2d(cells)
        return (
            (c[:, 0] >= 0) & (c[:, 1] >= 0) & (c[:, 0] < self.shape[0]) & (c[:, 1] < self.shape[1])
        )

    def is_free(self, points: np.ndarray) -> np.ndarray:
        """True for world points inside the grid and not in an occupied cell.

        Parameters
        ----------
        points : np.ndarray

        Examples
        --------
        >>> g = OccupancyGrid.empty((0.0, 0.0, 1.0, 1.0), 0.5).mark_points([[0.2, 0.2]])
        >>> g.is_free(np.array([[0.1, 0.1], [0.7, 0.7], [5.0, 0.0]]))
        array([False,  True, False])
        """
        cells = self.world_to_cell(points)
        ok = self.in_bounds(cells)
        out = np.zeros(len(cells), bool)
        out[ok] = ~self.occupied[cells[ok, 0], cells[ok, 1]]
        return out

    def mark_lidar(
        self,
        pose: np.ndarray,
        angles: np.ndarray,
        ranges: np.ndarray,
        max_range: float,
    ) -> OccupancyGrid:
        """Return a grid updated with one 2-D scan.

        Parameters
        ----------
        pose : array_like
            Sensor pose ``(x, y, psi)`` in the world (m, rad).
        angles : array_like, shape (K,)
            Beam angles in the sensor frame (rad, counter-clockwise).
        ranges : array_like, shape (K,)
            Measured ranges (m); a beam with ``range >= max_range`` saw nothing.
        max_range : float
            Sensor range (m).

        Notes
        -----
        Cells the beams cross (sampled every ``h / 2``) become known; the end cells of
        beams shorter than ``max_range`` become occupied.  Occupancy is never cleared
        (static scenery).  Points outside the grid are ignored.

        Examples
        --------
        >>> g = OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.5)
        >>> g = g.mark_lidar(np.array([1.0, 1.0, np.pi / 2]), np.array([0.0]),
        ...                  np.array([2.2]), 3.0)
        >>> np.argwhere(g.occupied).tolist(), int(g.known.sum())
        ([[2, 6]], 5)
        """
        x, y, psi = np.asarray(pose, float)[:3]
        theta = psi + np.asarray(angles, float)
        r = np.minimum(np.asarray(ranges, float), max_range)
        steps = np.arange(0.0, max_range + self.resolution, self.resolution / 2)
        t = np.minimum(steps[None, :], r[:, None])
        pts = np.stack([x + t * np.cos(theta)[:, None], y + t * np.sin(theta)[:, None]], -1)
        known = self.known.copy()
        cells = self.world_to_cell(pts.reshape(-1, 2))
        cells = cells[self.in_bounds(cells)]
        known[cells[:, 0], cells[:, 1]] = True
        occ = self.occupied.copy()
        hit = r < max_range
        ends = np.stack([x + r * np.cos(theta), y + r * np.sin(theta)], -1)[hit]
        cells = self.world_to_cell(ends)
        cells = cells[self.in_bounds(cells)]
        occ[cells[:, 0], cells[:, 1]] = True
        known[cells[:, 0], cells[:, 1]] = True
        return replace(self, occupied=occ, known=known)

    def mark_points(self, points: np.ndarray) -> OccupancyGrid:
        """Return a grid with the cells of world points (K, 2) marked occupied.

        Parameters
        ----------
        points : np.ndarray

        Examples
        --------
        >>> g = OccupancyGrid.empty((0.0, 0.0, 1.0, 1.0), 0.5).mark_points([[0.7, 0.2]])
        >>> g.occupied.astype(int)
        array([[0, 0],
               [1, 0]])
        """
        cells = self.world_to_cell(points)
        cells = cells[self.in_bounds(cells)]
        occ, known = self.occupied.copy(), self.known.copy()
        occ[cells[:, 0], cells[:, 1]] = True
        known[cells[:, 0], cells[:, 1]] = True
        return replace(self, occupied=occ, known=known)

    def inflate(self, radius: float) -> OccupancyGrid:
        """Return a grid whose occupied cells grow by ``radius`` (m, centre distance).

        A cell becomes occupied when its centre is within ``radius`` of the centre of an
        occupied cell (Euclidean distance transform).

        Parameters
        ----------
        radius : float

        Examples
        --------
        >>> g = OccupancyGrid.empty((0.0, 0.0, 2.5, 2.5), 0.5).mark_points([[1.2, 1.2]])
        >>> g.inflate(0.5).occupied.astype(int)
        array([[0, 0, 0, 0, 0],
               [0, 0, 1, 0, 0],
               [0, 1, 1, 1, 0],
               [0, 0, 1, 0, 0],
               [0, 0, 0, 0, 0]])
        """
        if radius < 0:
            raise ControlParameterError(f"radius must be >= 0, got {radius}")
        if not self.occupied.any():
            return self
        reach = int(radius / self.resolution + 1e-9) + 1
        di, dj = np.mgrid[-reach : reach + 1, -reach : reach + 1]
        disc = np.sqrt(di * di + dj * dj) * self.resolution <= radius + 1e-9
        if disc.sum() > INFLATE_SHIFTS_MAX:  # a large disc: the distance transform
            from scipy.ndimage import distance_transform_edt  # heavy: imported when used

            dist = distance_transform_edt(~self.occupied) * self.resolution
            return replace(self, occupied=dist <= radius + 1e-9, known=self.known.copy())
        # a small disc: OR of shifted copies (no scipy import: 0.2 s, more than the work)
        occ, (h, w) = self.occupied, self.occupied.shape
        out = np.zeros_like(occ)
        for a, b in zip(di[disc].tolist(), dj[disc].tolist(), strict=True):
            if abs(a) >= h or abs(b) >= w:
                continue
            out[max(a, 0) : h + min(a, 0), max(b, 0) : w + min(b, 0)] |= occ[
                max(-a, 0) : h + min(-a, 0), max(-b, 0) : w + min(-b, 0)
            ]
        return replace(self, occupied=out, known=self.known.copy())

    def merge(self, other: OccupancyGrid) -> OccupancyGrid:
        """Union of two maps of the same geometry (occupied if either saw an obstacle).

        Parameters
        ----------
        other : OccupancyGrid

        Raises
        ------
        PlanningError
            If origin, resolution or shape differ.

        Examples
        --------
        >>> a = OccupancyGrid.empty((0.0, 0.0, 1.0, 1.0), 0.5).mark_points([[0.2, 0.2]])
        >>> b = OccupancyGrid.empty((0.0, 0.0, 1.0, 1.0), 0.5).mark_points([[0.7, 0.7]])
        >>> int(a.merge(b).occupied.sum())
        2
        """
        same = (
            np.allclose(self.origin, other.origin)
            and self.shape == other.shape
            and np.isclose(self.resolution, other.resolution)
        )
        if not same:
            raise PlanningError(
                f"cannot merge maps: origin {self.origin} vs {other.origin}, resolution "
                f"{self.resolution} vs {other.resolution}, shape {self.shape} vs {other.shape}"
            )
        return replace(
            self, occupied=self.occupied | other.occupied, known=self.known | other.known
        )


def _octile(a: tuple[int, int], b: tuple[int, int]) -> float:
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dx, dy) + (_SQRT2 - 1.0) * min(dx, dy)


def astar_cells(
    free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> tuple[list[tuple[int, int]], float] | None:
    """Shortest 8-connected path between cells of a boolean free-space mask.

    Moves cost 1 (straight) and sqrt(2) (diagonal); a diagonal move needs both cells it
    touches at its corner to be free (no corner cutting).

    Parameters
    ----------
    free : numpy.ndarray of bool, shape (nx, ny)
        True where the robot may be.
    start, goal : tuple of int
        Free cells.

    Returns
    -------
    tuple of (list of cells, float) or None
        The cells from ``start`` to ``goal`` and the cost in cells, or None when the
        goal is unreachable.

    Notes
    -----
    A* (Hart, Nilsson and Raphael 1968) with the octile heuristic, which is consistent
    for these costs, so the first expansion of the goal is optimal.  Ties on ``f`` go to
    the smaller heuristic, then to the smaller flat cell index, then to insertion
    order: the result is deterministic.

    Examples
    --------
    >>> free = np.ones((3, 3), bool); free[1, 1] = False
    >>> cells, cost = astar_cells(free, (0, 0), (2, 2))
    >>> cells, round(cost, 3)  # no diagonal past the blocked corner (1, 1)
    ([(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)], 4.0)
    >>> astar_cells(free, (0, 0), (1, 1)) is None  # goal not free: never expanded
    True
    """
    nx, ny = free.shape
    start, goal = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
    best = {start: 0.0}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(_octile(start, goal), _octile(start, goal), start[0] * ny + start[1], 0, start)]
    count, closed = 1, set()
    while heap:
        _, _, _, _, cell = heapq.heappop(heap)
        if cell in closed:
            continue
        if cell == goal:
            return _walk_back(parent, goal), best[goal]
        closed.add(cell)
        for dx, dy in _MOVES:
            nb = (cell[0] + dx, cell[1] + dy)
            if not (0 <= nb[0] < nx and 0 <= nb[1] < ny) or not free[nb] or nb in closed:
                continue
            if dx and dy and not (free[cell[0] + dx, cell[1]] and free[cell[0], cell[1] + dy]):
                continue
            cost = best[cell] + (_SQRT2 if dx and dy else 1.0)
            if cost < best.get(nb, np.inf) - 1e-12:
                best[nb], parent[nb] = cost, cell
                h = _octile(nb, goal)
                heapq.heappush(heap, (cost + h, h, nb[0] * ny + nb[1], count, nb))
                count += 1
    return None


def _walk_back(parent: dict, goal: tuple[int, int]) -> list[tuple[int, int]]:
    path = [goal]
    while path[-1] in parent:
        path.append(parent[path[-1]])
    return path[::-1]


def astar(
    grid: OccupancyGrid, start: np.ndarray, goal: np.ndarray, inflation: float = 0.0
) -> np.ndarray | None:
    """Plan from world point ``start`` to ``goal`` on ``grid`` inflated by ``inflation``.

    Parameters
    ----------
    grid : OccupancyGrid
    start : np.ndarray
    goal : np.ndarray
    inflation : float, optional

    Returns
    -------
    numpy.ndarray, shape (K, 2), or None
        ``start``, the centres of the intermediate cells, ``goal``; None if unreachable.

    Raises
    ------
    PlanningError
        If ``start`` or ``goal`` is outside the grid or in an (inflated) obstacle.

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 3.0, 3.0), 1.0).mark_points([[1.5, 1.5]])
    >>> astar(g, np.array([0.5, 0.5]), np.array([2.5, 2.5]))
    array([[0.5, 0.5],
           [0.5, 1.5],
           [0.5, 2.5],
           [1.5, 2.5],
           [2.5, 2.5]])
    >>> astar(g, np.array([0.5, 0.5]), np.array([1.5, 1.5]))
    Traceback (most recent call last):
    ...
    hshc.control.errors.PlanningError: goal (1.5, 1.5) is in an obstacle of the inflated map
    """
    inflated = grid.inflate(inflation) if inflation > 0 else grid
    ends = []
    for name, point in (("start", start), ("goal", goal)):
        p = np.asarray(point, float)[:2]
        cell = inflated.world_to_cell(p)
        where = f"({p[0]:g}, {p[1]:g})"
        if not inflated.in_bounds(cell)[0]:
            raise PlanningError(f"{name} {where} is outside the map")
        if inflated.occupied[cell[0, 0], cell[0, 1]]:
            raise PlanningError(f"{name} {where} is in an obstacle of the inflated map")
        ends.append((p, (int(cell[0, 0]), int(cell[0, 1]))))
    found = astar_cells(~inflated.occupied, ends[0][1], ends[1][1])
    if found is None:
        return None
    centres = inflated.cell_to_world(np.array(found[0]))
    if len(centres) == 1:
        return np.stack([ends[0][0], ends[1][0]])
    return np.vstack([ends[0][0], centres[1:-1], ends[1][0]])


def segment_free(grid: OccupancyGrid, a: np.ndarray, b: np.ndarray) -> bool:
    """True when the segment ``a -> b`` (sampled every ``h / 4``) avoids occupied cells.

    Parameters
    ----------
    grid : OccupancyGrid
    a : np.ndarray
    b : np.ndarray

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 3.0, 3.0), 1.0).mark_points([[1.5, 1.5]])
    >>> segment_free(g, np.array([0.5, 0.5]), np.array([2.5, 0.5]))
    True
    >>> segment_free(g, np.array([0.5, 0.5]), np.array([2.5, 2.5]))
    False
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = int(np.ceil(np.linalg.norm(b - a) / (grid.resolution / 4))) + 1
    t = np.linspace(0.0, 1.0, n)[:, None]
    return bool(np.all(grid.is_free(a + t * (b - a))))


def shortcut(grid: OccupancyGrid, path: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight smoothing: from each kept point jump to the farthest visible one.

    Parameters
    ----------
    grid : OccupancyGrid
    path : np.ndarray
        The file.

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 3.0, 3.0), 1.0)
    >>> shortcut(g, np.array([[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [2.5, 2.5]]))
    array([[0.5, 0.5],
           [2.5, 2.5]])
    """
    pts = np.asarray(path, float)
    keep, i = [0], 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not segment_free(grid, pts[i], pts[j]):
            j -= 1
        keep.append(j)
        i = j
    return pts[keep]


def path_length(path: np.ndarray) -> float:
    """Total length of a polyline (K, dim).

    Parameters
    ----------
    path : np.ndarray
        The file.

    Examples
    --------
    >>> path_length(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]]))
    6.0
    """
    return float(np.linalg.norm(np.diff(np.asarray(path, float), axis=0), axis=1).sum())


def resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points at (nearly) equal arc-length ``<= spacing`` along a polyline, ends included.

    Parameters
    ----------
    path : np.ndarray
        The file.
    spacing : float

    Examples
    --------
    >>> resample(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.4)
    array([[0.        , 0.        ],
           [0.33333333, 0.        ],
           [0.66666667, 0.        ],
           [1.        , 0.        ]])
    """
    if not spacing > 0:
        raise ControlParameterError(f"spacing must be > 0, got {spacing}")
    pts = np.asarray(path, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    n = max(int(np.ceil(s[-1] / spacing - 1e-9)), 1) + 1
    q = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(q, s, pts[:, k]) for k in range(pts.shape[1])])


@dataclass
class PathFollower:
    """A target point ``T_i`` moving along a polyline at constant speed.

    Parameters
    ----------
    path : numpy.ndarray, shape (K, dim)
        Waypoints, K >= 1.
    speed : float
        Target speed along the path (m/s).
    max_lead : float or None
        If set, the target waits while it is farther than this from the tracked point
        passed to :meth:`step` (so a blocked robot does not lose its target).

    Examples
    --------
    >>> f = PathFollower(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), speed=0.5)
    >>> for _ in range(3):
    ...     target, vel = f.step(1.0)
    >>> target, vel
    (array([1. , 0.5]), array([0. , 0.5]))
    >>> f.step(10.0)[1], f.done
    (array([0., 0.]), True)
    """

    path: np.ndarray
    speed: float
    max_lead: float | None = None
    s: float = 0.0

    def __post_init__(self) -> None:
        self.path = np.atleast_2d(np.asarray(self.path, float))
        if not self.speed > 0:
            raise ControlParameterError(f"speed must be > 0, got {self.speed}")
        seg = np.linalg.norm(np.diff(self.path, axis=0), axis=1)
        self._arc = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        """Path length (m)."""
        return float(self._arc[-1])

    @property
    def done(self) -> bool:
        """True once the target has reached the end of the path."""
        return self.s >= self.length

    def point(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """Position and unit tangent at arc length ``s`` (clipped to the path).

        Parameters
        ----------
        s : float

        Examples
        --------
        >>> PathFollower(np.array([[0.0, 0.0], [0.0, 2.0]]), speed=1.0).point(0.5)
        (array([0. , 0.5]), array([0., 1.]))
        """
        s = float(np.clip(s, 0.0, self.length))
        if len(self.path) == 1 or self.length == 0:
            return self.path[0].copy(), np.zeros(self.path.shape[1])
        k = int(np.clip(np.searchsorted(self._arc, s, side="right") - 1, 0, len(self.path) - 2))
        while k < len(self.path) - 2 and self._arc[k + 1] - self._arc[k] == 0:
            k += 1
        seg = self.path[k + 1] - self.path[k]
        ln = np.linalg.norm(seg)
        tangent = seg / ln if ln > 0 else np.zeros_like(seg)
        return self.path[k] + tangent * (s - self._arc[k]), tangent

    def step(self, dt: float, tracked: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance by ``dt`` and return the target position and velocity.

        Parameters
        ----------
        dt : float
            Time step (s).
        tracked : np.ndarray | None, optional
        """
        here, _ = self.point(self.s)
        waiting = (
            self.max_lead is not None
            and tracked is not None
            and np.linalg.norm(np.asarray(tracked, float) - here) > self.max_lead
        )
        if not waiting:
            self.s = min(self.s + self.speed * dt, self.length)
        pos, tangent = self.point(self.s)
        moving = not waiting and not self.done
        return pos, (self.speed * tangent if moving else np.zeros_like(pos))


class ScalarPathFollower:
    """:class:`PathFollower` for one call per control tick: the same target semantics
    (constant speed, waiting while the tracked point lags more than ``max_lead``) on plain
    tuples with a bisection on the arc-length table (pinned to :class:`PathFollower` by
    ``tests/test_control_scalar.py``).

    Examples
    --------
    >>> f = ScalarPathFollower([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], speed=0.5)
    >>> for _ in range(3):
    ...     target, vel = f.step(1.0)
    >>> target, vel
    ((1.0, 0.5), (0.0, 0.5))
    """

    def __init__(self, path, speed: float, max_lead: float | None = None):
        pts = np.atleast_2d(np.asarray(path, float))
        if not speed > 0:
            raise ControlParameterError(f"speed must be > 0, got {speed}")
        seg = np.diff(pts, axis=0)
        ln = np.linalg.norm(seg, axis=1)
        self.arc = [0.0, *np.cumsum(ln).tolist()]
        self.tan = [
            tuple(v) for v in (seg / np.maximum(ln, 1e-300)[:, None] * (ln > 0)[:, None]).tolist()
        ] or [tuple(0.0 for _ in pts[0])]
        self.pts = [tuple(v) for v in pts.tolist()]
        self.speed, self.max_lead, self.s = float(speed), max_lead, 0.0
        self.length = self.arc[-1]
        self._segments: tuple[np.ndarray, ...] | None = None

    def segments(self) -> tuple[np.ndarray, ...]:
        """The path's segments as arrays ``x, y, dx, dy, length^2`` (the last floored at
        1e-18), built on the first call (for nearest-point searches over many segments).
        """
        if self._segments is None:
            a = np.asarray(self.pts, float)
            d = a[1:] - a[:-1]
            ln2 = np.maximum(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1], 1e-18)
            self._segments = (a[:-1, 0], a[:-1, 1], d[:, 0], d[:, 1], ln2)
        return self._segments

    @property
    def done(self) -> bool:
        """True once the target has reached the end of the path."""
        return self.s >= self.length

    def point(self, s: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Position and unit tangent at arc length ``s`` (clipped to the path).

        Parameters
        ----------
        s : float
        """
        s = min(max(s, 0.0), self.length)
        pts, tan, arc = self.pts, self.tan, self.arc
        if len(pts) == 1 or self.length == 0:
            return pts[0], tuple(0.0 for _ in pts[0])
        last = len(tan) - 1
        k = min(max(bisect.bisect_right(arc, s) - 1, 0), last)
        while k < last and arc[k + 1] - arc[k] == 0:
            k += 1
        t, p0 = tan[k], pts[k]
        d = s - arc[k]
        if len(p0) == 2:  # the planar case, without the generator (same operations)
            return (p0[0] + t[0] * d, p0[1] + t[1] * d), t
        return tuple(p0[i] + t[i] * d for i in range(len(p0))), t

    def step(self, dt: float, tracked=None) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Advance by ``dt`` and return the target position and velocity.

        Parameters
        ----------
        dt : float
            Time step (s).
        tracked : optional
        """
        here, _ = self.point(self.s)
        waiting = (
            self.max_lead is not None
            and tracked is not None
            and math.dist(here, tracked) > self.max_lead
        )
        if not waiting:
            self.s = min(self.s + self.speed * dt, self.length)
        pos, tan = self.point(self.s)
        k = self.speed if not waiting and not self.done else 0.0
        return pos, tuple(c * k for c in tan)
