"""Route recovery of a ground group: each UGV's progress on the route, and its detours.

A UGV avoiding an obstacle (running ``u_obstacle``) at a minimum of the potential field
stays where it is: the tracking term pulls it towards the route, the obstacle term pushes
it back.  :class:`RouteRecovery` measures, for every UGV that avoids, the seconds since
it last came :data:`RouteRecovery.PROGRESS` closer to the end of the group's route (its
position projected on the route, or the start of the avoidance): the source
``route.progress_age`` a model's guard reads (``models/ugv_route.yaml``: ``stalled``).
The event's effect ``route.replan`` calls :meth:`RouteRecovery.plan`: A* on the map the
UGV holds, with what its lidar sees now, from where it is to the first point of the
route beyond it that keeps :data:`RouteRecovery.CLEARANCE` obstacle ranges from every
obstacle; the UGV follows that detour with its own target (outside the formation) until
it is back on the route (``route.detour`` false), and the group's target moves on to
where it rejoined.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from hshc.control import OccupancyGrid
from hshc.control.planning import ScalarPathFollower
from hshc.sim.robots.planning import plan_route

__all__ = ["RouteRecovery", "arc_near", "arc_near_many"]


def arc_near(route: ScalarPathFollower, point, hint: float, window: float = 6.0) -> float:
    """Arc length of the point of ``route`` nearest ``point`` among the segments within
    ``window`` of the arc ``hint``.

    Parameters
    ----------
    route : ScalarPathFollower
        The route.
    point : sequence of float
        (x, y).
    hint : float
        Arc length near which to look (the group's target).
    window : float
        Half-width of the arc interval searched (m).

    Examples
    --------
    >>> r = ScalarPathFollower([(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)], 1.0)
    >>> arc_near(r, (3.0, 0.5), 2.0), arc_near(r, (4.5, 2.0), 2.0)
    (3.0, 6.0)
    """
    arc, pts = route.arc, route.pts
    if route.length == 0 or len(pts) < 2:
        return 0.0
    i0 = max(bisect.bisect_right(arc, hint - window) - 1, 0)
    i1 = min(bisect.bisect_right(arc, hint + window), len(pts) - 1)
    # the segments' arrays are the route's, built once (1.3 s of case 1 went into
    # converting the window's points on every call); same operations in the same order
    # as before, so the same bits
    X, Y, DX, DY, L2 = route.segments()
    ax, ay, dx, dy, ln2 = X[i0:i1], Y[i0:i1], DX[i0:i1], DY[i0:i1], L2[i0:i1]
    px, py = float(point[0]), float(point[1])
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / ln2, 0.0, 1.0)
    ex, ey = ax + dx * t - px, ay + dy * t - py
    j = int(np.argmin(np.sqrt(ex * ex + ey * ey)))
    return float(arc[i0 + j] + t[j] * math.sqrt(ln2[j]))


def arc_near_many(route: ScalarPathFollower, points, hint: float, window: float = 6.0) -> list:
    """:func:`arc_near` of each of ``points`` (the same window), in one pass over the
    window's segments: the same operations per point, so the same bits as one call each.

    Parameters
    ----------
    route : ScalarPathFollower
        The route.
    points : sequence of (x, y)
        The points.
    hint : float
        Arc length near which to look.
    window : float
        Half-width of the arc interval searched (m).

    Examples
    --------
    >>> r = ScalarPathFollower([(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)], 1.0)
    >>> arc_near_many(r, [(3.0, 0.5), (4.5, 2.0)], 2.0)
    [3.0, 6.0]
    """
    arc, pts = route.arc, route.pts
    if not len(points):
        return []
    if route.length == 0 or len(pts) < 2:
        return [0.0] * len(points)
    i0 = max(bisect.bisect_right(arc, hint - window) - 1, 0)
    i1 = min(bisect.bisect_right(arc, hint + window), len(pts) - 1)
    X, Y, DX, DY, L2 = route.segments()
    ax, ay, dx, dy, ln2 = X[i0:i1], Y[i0:i1], DX[i0:i1], DY[i0:i1], L2[i0:i1]
    pp = np.asarray([(float(q[0]), float(q[1])) for q in points])
    px, py = pp[:, :1], pp[:, 1:]
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / ln2, 0.0, 1.0)
    ex, ey = ax + dx * t - px, ay + dy * t - py
    js = np.argmin(np.sqrt(ex * ex + ey * ey), axis=1).tolist()
    return [float(arc[i0 + j] + t[m, j] * math.sqrt(ln2[j])) for m, j in enumerate(js)]


class RouteRecovery:
    """Progress and detours of the ``n`` UGVs of one group.

    Parameters
    ----------
    n : int
        Members of the group.
    obstacle_range : float
        Range of the obstacle potential ``D_o`` (m).
    max_gap : float
        A detour's target waits while the UGV's VP is farther than this (m).
    """

    #: progress: this much closer to the route's end (m)
    PROGRESS = 0.2
    #: a detour ends when the UGV's VP is this close to its end (m)
    REJOIN = 0.3
    #: a detour's end and path keep this many obstacle ranges from every obstacle
    CLEARANCE = 1.5

    def __init__(self, n: int, obstacle_range: float, max_gap: float):
        self.clock = 0.0
        self.avoiding = [False] * n
        self._best = [math.inf] * n
        self._best_t = [0.0] * n
        self.paths: list[ScalarPathFollower | None] = [None] * n
        self.rejoin = [0.0] * n
        self.clearance = self.CLEARANCE * obstacle_range
        self.max_gap = max_gap
        #: detours planned (reported in the summary)
        self.count = 0

    def age(self, k: int) -> float:
        """Seconds without progress of UGV ``k`` while it avoids (0 when it does not).

        Parameters
        ----------
        k : int
            Member index.
        """
        return self.clock - self._best_t[k] if self.avoiding[k] else 0.0

    def update(self, route: ScalarPathFollower | None, s: float, poses, avoiding, dt: float):
        """After a control step: who avoids, and the progress of those who do.

        Parameters
        ----------
        route : ScalarPathFollower or None
            The group's route.
        s : float
            The group target's arc length on it.
        poses : sequence of (x, y, yaw)
            The members' poses.
        avoiding : sequence of bool
            Per member: it runs ``u_obstacle`` this tick.
        dt : float
            Control period (s).
        """
        self.clock += dt
        ks = [k for k, a in enumerate(avoiding) if a] if route is not None else []
        arcs: dict[int, float] = {}
        if route is not None and ks:
            arcs = dict(zip(ks, arc_near_many(route, [poses[k] for k in ks], s), strict=True))
        for k, a in enumerate(avoiding):
            if not a or route is None:
                self.avoiding[k] = False
                continue
            togo = route.length - arcs[k]
            if not self.avoiding[k] or togo < self._best[k] - self.PROGRESS:
                self._best[k], self._best_t[k] = togo, self.clock
            self.avoiding[k] = True

    def plan(self, k: int, route, s: float, grid: OccupancyGrid, pose, seen, speed: float):
        """Plan UGV ``k``'s detour (``route.replan``); False when none is found.

        Parameters
        ----------
        k : int
            Member index.
        route : ScalarPathFollower or None
            The group's route.
        s : float
            The group target's arc length.
        grid : OccupancyGrid
            The map the UGV holds.
        pose : (x, y, yaw)
            Its pose.
        seen : array (m, 2) or None
            The obstacle points its lidar sees now.
        speed : float
            Speed along the detour (m/s).
        """
        if route is None:
            return False
        if seen is not None and len(seen):
            grid = grid.mark_points(np.asarray(seen, float)[:, :2])
        here = (float(pose[0]), float(pose[1]))
        clear = grid.inflate(self.clearance)
        a = max(arc_near(route, here, s), s) + self.clearance
        goal, at = route.pts[-1], route.length
        while a < route.length:
            p = route.point(a)[0]
            if clear.is_free(np.array([p]))[0]:
                goal, at = p, a
                break
            a += grid.resolution * 2
        # the UGV is closer to the obstacle than the clearance (it avoids it): A* keeps
        # the distance it has (a search from inside an inflated cell would go straight)
        occ = grid.cell_to_world(np.argwhere(grid.occupied))
        d0 = float(np.min(np.linalg.norm(occ - here, axis=1))) if len(occ) else math.inf
        near = max(min(self.clearance, 0.9 * d0), grid.resolution)
        for inflation in (near, near / 1.5):
            r = plan_route(grid, here, np.array([goal], float), inflation)
            if len(r.points) > 1 and np.allclose(r.points[-1], goal):
                self.paths[k] = ScalarPathFollower(r.points, speed, max_lead=self.max_gap)
                self.rejoin[k] = at
                self.count += 1
                self._best_t[k] = self.clock  # a new plan: its progress is measured anew
                return True
        return False

    def step(self, k: int, vp, dt: float):
        """The detour's target and its velocity for UGV ``k``; ends the detour (returns
        None) once its VP is within :data:`REJOIN` of the detour's end.

        Parameters
        ----------
        k : int
            Member index.
        vp : (x, y)
            Its VP.
        dt : float
            Control period (s).
        """
        f = self.paths[k]
        assert f is not None
        if f.done and math.dist(vp, f.pts[-1]) < self.REJOIN:
            self.paths[k] = None
            return None
        return f.step(dt, tracked=vp)

    def route_changed(self) -> None:
        """The group's route was replanned (a new map): detours rejoin at its start."""
        self.rejoin = [0.0] * len(self.rejoin)
