"""Sensors: a planar 2-D lidar and a downward mapping fan by ray casts, exact distances.

Both scans use one ``rayTestBatch`` call.  Hits on robot bodies are discarded (team
mates are known through communication, they are not obstacles), so a range equal to
``max_range`` means "nothing seen".  :func:`closest_distance` uses ``getClosestPoints``
for the exact surface distances reported in ``summary.json``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence, Set

import numpy as np

from hshc.ostune import ray_threads
from hshc.sim._pb import pybullet as p

__all__ = [
    "Lidar2D",
    "DownwardFan",
    "closest_distance",
    "bounding_radii",
    "DistancePruner",
    "contact_pairs",
    "obstacle_clusters",
]

#: Slack (m) added to every pruning bound: Bullet's collision margins (0.04 m on convex
#: shapes) can make a reported distance a little smaller than the true gap.
PRUNE_SLACK = 0.1

#: Two neighbouring beams' hits closer than this (m) belong to one obstacle.
CLUSTER_GAP = 0.5


class Lidar2D:
    """A horizontal 360-degree lidar.

    Parameters
    ----------
    client : int
        PyBullet client.
    rays : int
        Number of beams, evenly spaced.
    max_range : float
        Range (m).
    ignore : set of int
        Body ids whose hits are discarded.
    """

    def __init__(self, client: int, rays: int, max_range: float, ignore: set[int]):
        self.client, self.max_range, self.ignore = client, float(max_range), ignore
        #: threads of each cast (:func:`ray_threads`)
        self.threads = ray_threads()
        self.angles = np.linspace(-math.pi, math.pi, rays, endpoint=False)
        self._c, self._s = np.cos(self.angles), np.sin(self.angles)
        self._start = np.empty((rays, 3))
        self._end = np.empty((rays, 3))

    def scan(
        self, x: float, y: float, z: float, yaw: float, offset: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the ranges (K,) and the world hit points (K, 2) of one scan.

        ``offset`` starts every beam that far from the centre (outside the own hull).
        The beams are cast on one thread (``HSHC_RAY_THREADS`` sets more); each
        beam's result does not depend on the others, so scans stay deterministic.

        Parameters
        ----------
        x : float
        y : float
        z : float
        yaw : float
        offset : float, optional
        """
        cy, sy = math.cos(yaw), math.sin(yaw)
        c = self._c * cy - self._s * sy
        s = self._s * cy + self._c * sy
        r = self.max_range
        start, end = self._start, self._end
        start[:, 0], start[:, 1], start[:, 2] = x + offset * c, y + offset * s, z
        end[:, 0], end[:, 1], end[:, 2] = x + r * c, y + r * s, z
        res = p.rayTestBatch(start, end, numThreads=self.threads, physicsClientId=self.client)
        ign = self.ignore
        frac = np.array([h[2] if h[0] >= 0 and h[0] not in ign else 1.0 for h in res])
        ranges = offset + frac * (r - offset)
        return ranges, np.column_stack([x + ranges * c, y + ranges * s])


class DownwardFan:
    """A line-scanning lidar looking down across the flight direction (UAV mapping).

    Parameters
    ----------
    client : int
        PyBullet client.
    rays : int
        Beams in the fan.
    fov_deg : float
        Full fan angle (degrees).
    ground_ids : set of int
        Bodies that count as ground (a hit there is free space).
    ignore : set of int
        Bodies whose hits are discarded.
    """

    def __init__(
        self, client: int, rays: int, fov_deg: float, ground_ids: set[int], ignore: set[int]
    ):
        self.client, self.ground, self.ignore = client, ground_ids, ignore
        half = math.radians(fov_deg) / 2
        self.tilt = np.linspace(-half, half, rays)
        self.threads = ray_threads()
        self._t = np.tan(self.tilt)
        self._start = np.empty((rays, 3))
        self._end = np.empty((rays, 3))

    def scan(
        self, x: float, y: float, z: float, heading: float, reach: float = 20.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(obstacle points (K, 2), free ground points (F, 2))`` of one fan.

        Parameters
        ----------
        x : float
        y : float
        z : float
        heading : float
        reach : float, optional
        """
        # the fan is perpendicular to the heading: lateral unit vector
        lx, ly = -math.sin(heading), math.cos(heading)
        t = self._t
        start, end = self._start, self._end
        start[:, 0], start[:, 1], start[:, 2] = x, y, z - 0.1
        end[:, 0], end[:, 1], end[:, 2] = x + lx * t * reach, y + ly * t * reach, z - reach
        res = p.rayTestBatch(start, end, numThreads=self.threads, physicsClientId=self.client)
        skip, ground = self.ignore, self.ground
        occ = [h[3][:2] for h in res if h[0] >= 0 and h[0] not in skip and h[0] not in ground]
        free = [h[3][:2] for h in res if h[0] in ground and h[0] not in skip]
        return (
            np.array(occ, dtype=float).reshape(-1, 2),
            np.array(free, dtype=float).reshape(-1, 2),
        )


def closest_distance(client: int, body: int, others: list[int], max_distance: float) -> float:
    """Smallest surface distance from ``body`` to any of ``others`` (``max_distance`` if none
    is closer); negative when they interpenetrate.

    Parameters
    ----------
    client : int
    body : int
    others : list[int]
    max_distance : float
    """
    best = max_distance
    for o in others:
        for pt in p.getClosestPoints(body, o, max_distance, physicsClientId=client):
            if pt[8] < best:
                best = pt[8]
    return float(best)


def bounding_radii(client: int, bodies: Sequence[int]) -> dict[int, float]:
    """Radius of a ball about each body's base position that holds the whole body.

    One ``getAABB`` per link, at the bodies' current poses: the farthest corner of the
    union of the links' boxes from the base position.  A ball about the base holds the
    body in every pose of a rigid body; a body with moving links (wheels, rotors) keeps
    them within it while they turn about axes inside it.

    Parameters
    ----------
    client : int
        PyBullet client.
    bodies : sequence of int
        Body ids.
    """
    out = {}
    for b in bodies:
        base = np.asarray(p.getBasePositionAndOrientation(b, physicsClientId=client)[0])
        links = range(-1, p.getNumJoints(b, physicsClientId=client))
        boxes = [p.getAABB(b, k, physicsClientId=client) for k in links]
        lo = np.min([bx[0] for bx in boxes], axis=0)
        hi = np.max([bx[1] for bx in boxes], axis=0)
        corners = np.array(
            [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        out[b] = float(np.max(np.linalg.norm(corners - base, axis=1)))
    return out


class DistancePruner:
    """:func:`closest_distance` that skips the bodies too far to matter.

    A body ``o`` whose base lies farther from ``body``'s base than ``max_distance`` plus
    both bounding radii (:func:`bounding_radii`, measured once) plus
    :data:`PRUNE_SLACK` cannot have a surface point within ``max_distance``, so
    ``getClosestPoints`` is not called for it; the result is that of
    :func:`closest_distance` over all of ``others``.

    Parameters
    ----------
    client : int
        PyBullet client.
    bodies : sequence of int
        Every body that may be queried (robots and static obstacles); their radii are
        measured here.
    static : sequence of int, optional
        Bodies that never move: their base positions are read once.

    Examples
    --------
    >>> c = p.connect(p.DIRECT)
    >>> box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.5] * 3, physicsClientId=c)
    >>> a, b, far = (p.createMultiBody(0, box, basePosition=[x, 0, 0], physicsClientId=c)
    ...              for x in (0.0, 1.5, 40.0))
    >>> d = DistancePruner(c, [a, b, far], static=[b, far])
    >>> round(d.closest(a, [b, far], 3.0), 3), d.queries
    (0.5, 1)
    >>> p.disconnect(c)
    """

    def __init__(self, client: int, bodies: Sequence[int], static: Sequence[int] = ()):
        self.client = client
        self.radius = bounding_radii(client, bodies)
        self._fixed = {b: self._base(b) for b in static}
        #: getClosestPoints calls made (for benchmarks and tests)
        self.queries = 0

    def _base(self, b: int) -> tuple[float, float, float]:
        x, y, z = p.getBasePositionAndOrientation(b, physicsClientId=self.client)[0]
        return (x, y, z)

    def positions(self, bodies: Sequence[int]) -> dict[int, tuple[float, float, float]]:
        """Base positions of ``bodies`` now (the ``where`` of :meth:`closest`, read once
        for many queries in one tick).

        Parameters
        ----------
        bodies : sequence of int
        """
        return {b: self._base(b) for b in bodies}

    def closest(
        self,
        body: int,
        others: Sequence[int],
        max_distance: float,
        where: Mapping[int, Sequence[float]] | None = None,
    ) -> float:
        """Smallest surface distance from ``body`` to ``others`` (as :func:`closest_distance`).

        Parameters
        ----------
        body : int
        others : sequence of int
        max_distance : float
        where : mapping of int to (x, y, z), optional
            Base positions of moving bodies this tick, if the caller has them already
            (otherwise read with ``getBasePositionAndOrientation``).
        """
        c, fixed, rad = self.client, self._fixed, self.radius
        where = where or {}

        def at(b: int) -> Sequence[float]:
            q: Sequence[float] | None = fixed.get(b)
            if q is None:
                q = where.get(b)
            return self._base(b) if q is None else q

        a, ra = at(body), rad[body]
        best = max_distance
        for o in others:
            q = at(o)
            bound = best + ra + rad[o] + PRUNE_SLACK
            if (a[0] - q[0]) ** 2 + (a[1] - q[1]) ** 2 + (a[2] - q[2]) ** 2 > bound * bound:
                continue
            self.queries += 1
            for pt in p.getClosestPoints(body, o, max_distance, physicsClientId=c):
                if pt[8] < best:
                    best = pt[8]
        return float(best)


def contact_pairs(client: int, robots: Set[int], others: Set[int]) -> set[tuple[int, int]]:
    """The pairs ``(min, max)`` of bodies in contact this tick with at least one robot.

    One ``getContactPoints`` call for the whole world, filtered to the pairs of a body of
    ``robots`` and a different body of ``others`` (what a loop of one call per robot,
    keeping the contacts with ``others``, finds).

    Parameters
    ----------
    client : int
        PyBullet client.
    robots : set of int
        The robots' bodies.
    others : set of int
        The bodies a contact with counts (obstacles and robots; not the ground).

    Examples
    --------
    >>> c = p.connect(p.DIRECT)
    >>> box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.5] * 3, physicsClientId=c)
    >>> a, b = (p.createMultiBody(1, box, basePosition=[x, 0, 0], physicsClientId=c)
    ...         for x in (0.0, 0.99))
    >>> _ = p.stepSimulation(physicsClientId=c)
    >>> contact_pairs(c, {a}, {a, b}) == {(a, b)}
    True
    >>> p.disconnect(c)
    """
    now = set()
    for cp in p.getContactPoints(physicsClientId=client):
        a, b = cp[1], cp[2]
        if a != b and ((a in robots and b in others) or (b in robots and a in others)):
            now.add((min(a, b), max(a, b)))
    return now


_PREVIOUS: dict[int, np.ndarray] = {}


def _previous(k: int) -> np.ndarray:
    """Index of each beam's neighbour before it in a 360-degree scan of ``k`` beams."""
    prev = _PREVIOUS.get(k)
    if prev is None:
        prev = _PREVIOUS[k] = np.roll(np.arange(k), 1)
    return prev


def obstacle_clusters(
    ranges: np.ndarray, points: np.ndarray, max_range: float, gap: float = CLUSTER_GAP
) -> list[tuple[float, float]]:
    """The obstacles one 360-degree scan sees: the nearest hit of each cluster, nearest
    first (the set ``O_i`` of eq. ``uo``).

    Neighbouring beams (the first and the last are neighbours) whose hits lie less than
    ``gap`` apart belong to one obstacle.

    Parameters
    ----------
    ranges : numpy.ndarray, shape (K,)
        Ranges of the beams in angular order; ``max_range`` means nothing seen.
    points : numpy.ndarray, shape (K, >= 2)
        The beams' hit points (x, y, ...).
    max_range : float
        The lidar's range (m).
    gap : float
        Largest distance (m) between the hits of two neighbouring beams on one obstacle.

    Examples
    --------
    >>> pts = np.array([[1.0, 0.0], [1.0, 0.2], [5.0, 5.0], [0.0, -2.0]])
    >>> obstacle_clusters(np.array([1.0, 1.02, 9.0, 2.0]), pts, 9.0)
    [(1.0, 0.0), (0.0, -2.0)]
    """
    r = np.asarray(ranges, float)
    hit = r < max_range
    if not hit.any():
        return []
    k = len(r)
    prev = _previous(k)
    xy = np.asarray(points, float)[:, :2]
    joined = hit & hit[prev] & (np.linalg.norm(xy - xy[prev], axis=1) < gap)
    if joined.all():
        best = [int(np.argmin(r))]  # one cluster: its nearest hit (the first of equals)
    else:
        first = int(np.argmin(joined))  # a beam that starts a cluster or sees nothing
        order = np.concatenate((np.arange(first, k), np.arange(first)))
        h = order[hit[order]]  # the hits from there on, in angular order
        group = np.cumsum(~joined[h])  # the first hit starts a cluster (its previous
        # beam is ``first``, which starts one or sees nothing)
        rh = r[h]
        by = np.lexsort((h, rh, group))  # per cluster: nearest first, then lowest beam
        lead = np.ones(len(by), bool)
        lead[1:] = group[by][1:] != group[by][:-1]
        cand = h[by][lead]
        best = cand[np.lexsort((cand, r[cand]))].tolist()  # nearest first, then beam
    return [(float(xy[i, 0]), float(xy[i, 1])) for i in best]
