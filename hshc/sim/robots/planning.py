"""The UGVs' route planned with A* from the team's start to the mission target.

The scenario's ``mission.path`` (a straight line or a circle) is a *goal*, not a route:
:func:`mission_waypoints` samples it into waypoints about ``mission.waypoint_spacing``
apart, ending at the mission target.  :func:`plan_route` plans with A*
(:func:`hshc.control.astar`, the paper's "start algorithm") on the inflated map the UGVs
hold, from the team's start to the first waypoint and from each waypoint to the next,
each leg shortened by line-of-sight shortcuts on the same inflated map; a waypoint in an
inflated obstacle or unreachable is left out (the route goes around it to the next).
The UAV's survey is a lawn-mower pattern over the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hshc.control import OccupancyGrid, PlanningError, astar, shortcut

__all__ = [
    "Route",
    "mission_waypoints",
    "plan_route",
    "route_free",
    "route_blocked_by",
    "round_corners",
    "stop_keeps_clear",
    "end_extension",
    "survey_path",
]


def mission_waypoints(path, spacing: float) -> np.ndarray:
    """Waypoints (K, 2) of a scenario path about ``spacing`` apart, the target last.

    Parameters
    ----------
    path : CirclePath or StraightPath
        The scenario's ``mission.path``.
    spacing : float
        Largest distance along the path between two waypoints (m).

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> mission_waypoints(NS(kind="straight", start=(0.0, 0.0), end=(3.0, 0.0)), 1.5)
    array([[0. , 0. ],
           [1.5, 0. ],
           [3. , 0. ]])
    """
    if path.kind == "circle":
        sign = 1.0 if path.direction == "ccw" else -1.0
        a0 = math.radians(path.start_deg)
        arc = 2 * math.pi * path.turns
        n = max(int(math.ceil(path.radius * arc / spacing - 1e-9)), 3)
        ang = a0 + sign * np.linspace(0.0, arc, n + 1)
        return np.column_stack(
            [path.center[0] + path.radius * np.cos(ang), path.center[1] + path.radius * np.sin(ang)]
        )
    a, b = np.asarray(path.start, float), np.asarray(path.end, float)
    n = max(int(math.ceil(np.linalg.norm(b - a) / spacing - 1e-9)), 1)
    return a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]


@dataclass(frozen=True)
class Route:
    """A planned route and where on it each mission waypoint is reached.

    Attributes
    ----------
    points : numpy.ndarray, shape (K, 2)
        The route, from its start to the last reachable waypoint.
    reached : tuple of float
        Arc length (m) along ``points`` at which each waypoint is reached; a waypoint
        left out gets the arc length of the next one reached (the route passes it).
    """

    points: np.ndarray
    reached: tuple[float, ...]


def _leg(inflated: OccupancyGrid, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """A* from ``a`` to ``b`` shortened by shortcuts; a start inside an inflated
    obstacle (a robot already close to one) goes straight; None if ``b`` is
    unreachable."""
    try:
        cells = astar(inflated, a, b)
    except PlanningError:  # a start in an inflated obstacle: leave it straight
        return np.stack([a, b])
    return None if cells is None else shortcut(inflated, cells)


#: a route's corners are rounded within this distance of the corner (m), where the
#: rounded corner stays as free as the corner (:func:`round_corners`)
CORNER_RADIUS = 0.6


def round_corners(
    points: np.ndarray,
    inflated: OccupancyGrid,
    radius: float = CORNER_RADIUS,
    index: bool = False,
):
    """The polyline ``points`` with each interior corner replaced by a quadratic Bezier
    arc from ``c`` before to ``c`` after it (``c`` at most ``radius`` and 45 % of either
    segment), halved until the arc is free on ``inflated`` (kept sharp otherwise).

    A* with shortcuts gives straight legs joined at corners; a unicycle cannot turn on
    the spot and its place in a column jumps with the route's direction at a corner,
    so it swings off the route there (issue 26: the cross-track error).

    Parameters
    ----------
    points : numpy.ndarray, shape (K, 2)
        The polyline; its end points are kept.
    inflated : OccupancyGrid
        The planner's inflated map (the arcs must be free on it; inflate it one cell
        more than the planner's map, as :func:`plan_route` does: a point in a free cell
        may be up to a cell closer to an obstacle than the cell's centre).
    radius : float
        Largest distance of an arc's ends from its corner (m).
    index : bool
        Also return, per input point, the index of the output point that stands for it
        (an arc's middle: where the route passes its corner).

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.1)
    >>> r = round_corners(np.array([[0.5, 0.5], [3.0, 0.5], [3.0, 3.0]]), g)
    >>> len(r), bool(np.allclose(r[0], [0.5, 0.5]) and np.allclose(r[-1], [3.0, 3.0]))
    (9, True)
    """
    pts = np.asarray(points, float)
    if len(pts) < 3:
        return (pts, list(range(len(pts)))) if index else pts
    out = [pts[0]]
    where = [0]
    t = np.linspace(0.0, 1.0, 7)[:, None]
    for a, p, b in zip(pts[:-2], pts[1:-1], pts[2:], strict=True):
        la, lb = float(np.linalg.norm(p - a)), float(np.linalg.norm(b - p))
        c = min(radius, 0.45 * la, 0.45 * lb)
        arc = None
        for _ in range(4):
            if c < 1e-3:
                break
            u, v = p - (p - a) / la * c, p + (b - p) / lb * c
            cand = (1 - t) ** 2 * u + 2 * (1 - t) * t * p + t**2 * v
            if inflated.is_free(cand).all():
                arc = cand
                break
            c /= 2
        where.append(len(out) + (3 if arc is not None else 0))
        out.extend(arc if arc is not None else [p])
    where.append(len(out))
    out.append(pts[-1])
    return (np.array(out), where) if index else np.array(out)


def plan_route(grid: OccupancyGrid, start, waypoints: np.ndarray, inflation: float) -> Route:
    """Plan from ``start`` through every reachable waypoint on ``grid`` inflated.

    Parameters
    ----------
    grid : OccupancyGrid
        The map the UGVs hold.
    start : sequence of float
        Where the route begins (the team's formation centre), (x, y).
    waypoints : numpy.ndarray, shape (K, 2)
        The mission goals in order (:func:`mission_waypoints`).
    inflation : float
        Clearance (m) the route keeps from every occupied cell's centre.

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, -2.0, 6.0, 2.0), 0.1).mark_points([[3.0, 0.0]])
    >>> r = plan_route(g, (0.5, 0.0), np.array([[5.5, 0.0]]), 0.5)
    >>> bool(np.min(np.linalg.norm(r.points - [3.0, 0.0], axis=1)) >= 0.5), r.reached[-1] > 5
    (True, True)
    """
    inflated = grid.inflate(inflation) if inflation > 0 else grid
    here = np.asarray(start, float)[:2]
    pts = [here]
    at: list[int] = []  # per waypoint: the index in pts of the vertex where it is reached
    free = inflated.is_free(np.asarray(waypoints, float))
    pending = 0
    for w, ok in zip(np.asarray(waypoints, float), free, strict=True):
        leg = None if not ok or np.allclose(w, here) else _leg(inflated, here, w)
        if leg is None:
            pending += 1
            continue
        pts.extend(leg[1:])
        at.extend([len(pts) - 1] * (pending + 1))
        pending, here = 0, w
    at.extend([len(pts) - 1] * pending)  # the last waypoints could not be reached
    # every corner rounded (within legs and at waypoints), a cell clearer than A* keeps
    margin = grid.inflate(inflation + grid.resolution) if len(pts) > 2 else inflated
    rounded, where = round_corners(np.array(pts), margin, index=True)
    arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(rounded, axis=0), axis=1))])
    return Route(rounded, tuple(float(arcs[where[i]]) for i in at))


def route_free(
    grid: OccupancyGrid, points: np.ndarray, inflation: float, step: float | None = None
) -> bool:
    """True when the polyline ``points`` (sampled every ``step``, default half a cell)
    keeps ``inflation`` from every occupied cell of ``grid``.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    points : numpy.ndarray, shape (K, 2)
        The polyline.
    inflation : float
        Clearance (m) kept from every occupied cell's centre.
    step : float, optional
        Sampling step along the polyline (m); default half a cell.

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 4.0, 2.0), 0.1).mark_points([[2.0, 1.0]])
    >>> route_free(g, np.array([[0.5, 1.0], [3.5, 1.0]]), 0.3)
    False
    >>> route_free(g, np.array([[0.5, 0.2], [3.5, 0.2]]), 0.3)
    True
    """
    inflated = grid.inflate(inflation) if inflation > 0 else grid
    h = step if step is not None else grid.resolution / 2
    return bool(inflated.is_free(_samples(points, h)).all())


def _samples(points: np.ndarray, h: float) -> np.ndarray:
    pts = np.asarray(points, float)
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(int(math.ceil(np.linalg.norm(b - a) / h)), 1)
        out.append(a + (b - a) * np.linspace(0.0, 1.0, n + 1)[1:, None])
    return np.vstack(out)


def route_blocked_by(
    grid: OccupancyGrid, cells: np.ndarray, points: np.ndarray, inflation: float
) -> bool:
    """True when occupying ``cells`` (a boolean mask on ``grid``'s geometry: the cells a
    new map adds) blocks the polyline ``points`` inflated as :func:`route_free` does.

    Equal to ``not route_free`` on a map holding only ``cells`` (``tests``), but costs
    only the new cells near the route: a map that grows elsewhere is checked in
    microseconds.

    Parameters
    ----------
    grid : OccupancyGrid
        The geometry (origin, resolution, shape).
    cells : numpy.ndarray of bool
        The newly occupied cells.
    points : numpy.ndarray, shape (K, 2)
        The route still ahead.
    inflation : float
        The planner's clearance (m).

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 4.0, 2.0), 0.1)
    >>> new = g.mark_points([[2.0, 1.0]]).occupied
    >>> route_blocked_by(g, new, np.array([[0.5, 1.0], [3.5, 1.0]]), 0.3)
    True
    >>> route_blocked_by(g, new, np.array([[0.5, 0.2], [3.5, 0.2]]), 0.3)
    False
    """
    if not cells.any():
        return False
    cen = np.unique(grid.world_to_cell(_samples(points, grid.resolution / 2)), axis=0)
    centres = grid.cell_to_world(cen)
    occ = grid.cell_to_world(np.argwhere(cells))
    r = inflation + 1e-9
    lo, hi = centres.min(axis=0) - r, centres.max(axis=0) + r
    occ = occ[np.all((occ >= lo) & (occ <= hi), axis=1)]
    for k in range(0, len(occ), 1024):  # bounded memory on a large first map
        d2 = ((centres[:, None, :] - occ[None, k : k + 1024, :]) ** 2).sum(axis=2)
        if (d2 <= r * r).any():
            return True
    return False


def stop_keeps_clear(places: np.ndarray, occupied: np.ndarray, clearance: float) -> bool:
    """True when every point of ``places`` (K, 2) is at least ``clearance`` from every
    point of ``occupied`` (M, 2, the mapped cells' centres).

    Parameters
    ----------
    places : numpy.ndarray, shape (K, 2)
        Where the group's members rest.
    occupied : numpy.ndarray, shape (M, 2)
        Centres of the occupied cells of the map the group holds.
    clearance : float
        The least distance (m).

    Examples
    --------
    >>> occ = np.array([[0.0, 0.0]])
    >>> stop_keeps_clear(np.array([[2.0, 0.0], [0.0, 1.5]]), occ, 1.5)
    True
    >>> stop_keeps_clear(np.array([[2.0, 0.0], [0.0, 1.4]]), occ, 1.5)
    False
    """
    lo, hi = places.min(axis=0) - clearance, places.max(axis=0) + clearance
    near = occupied[np.all((occupied >= lo) & (occupied <= hi), axis=1)]
    if not len(near):
        return True
    d2 = ((places[:, None, :] - near[None, :, :]) ** 2).sum(axis=2)
    return bool(d2.min() >= clearance * clearance)


def end_extension(free: OccupancyGrid, way: np.ndarray, length: float) -> np.ndarray:
    """Points (K, 2) along the polyline ``way`` from its first point (left out),
    ``free.resolution`` apart and at most ``length`` along it, up to the first that is
    not free on ``free`` (the map inflated by the planner's clearance; outside the map is
    not free).  Empty when the first is not.

    Parameters
    ----------
    free : OccupancyGrid
        The inflated map.
    way : numpy.ndarray, shape (M, 2)
        Where to go on from the route's end (its first point): the end's tangent, or a
        closed path's first stretch again.
    length : float
        How far on at most (m).

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 4.0, 1.0), 0.5)
    >>> end_extension(g, np.array([[1.0, 0.5], [11.0, 0.5]]), 10.0)[:, 0].tolist()
    [1.5, 2.0, 2.5, 3.0, 3.5]
    """
    way = np.asarray(way, float)
    seg = np.linalg.norm(np.diff(way, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    d = np.arange(1, int(min(length, arc[-1]) / free.resolution + 1e-9) + 1) * free.resolution
    if not len(d):
        return np.empty((0, 2))
    pts = np.column_stack([np.interp(d, arc, way[:, 0]), np.interp(d, arc, way[:, 1])])
    ok = free.is_free(pts)
    return pts[: len(ok) if ok.all() else int(ok.argmin())]


def survey_path(bounds, spacing: float, altitude: float, start, end) -> np.ndarray:
    """Lawn-mower waypoints (K, 3) over ``bounds`` at ``altitude`` from ``start`` to ``end``.

    Parameters
    ----------
    bounds
    spacing : float
    altitude : float
    start
    end
    """
    x0, y0, x1, y1 = bounds
    ny = max(int(math.ceil((y1 - y0) / spacing)), 1)
    ys = y0 + spacing * (np.arange(ny) + 0.5)
    ys = np.clip(ys, y0, y1)
    pts = []
    for k, y in enumerate(ys):
        xs = (x0, x1) if k % 2 == 0 else (x1, x0)
        pts += [(xs[0], y), (xs[1], y)]
    pts = [(float(start[0]), float(start[1]))] + pts + [(float(end[0]), float(end[1]))]
    return np.array([(x, y, altitude) for x, y in pts], float)
