"""Sensors: a planar 2-D lidar and a downward mapping fan by ray casts, exact distances.

Both scans use one ``rayTestBatch`` call.  Hits on robot bodies are discarded (team
mates are known through communication, they are not obstacles), so a range equal to
``max_range`` means "nothing seen".  :func:`closest_distance` uses ``getClosestPoints``
for the exact surface distances reported in ``summary.json``.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ._pb import pybullet as p

__all__ = ["Lidar2D", "DownwardFan", "closest_distance", "obstacle_clusters"]

#: Two neighbouring beams' hits closer than this (m) belong to one obstacle.
CLUSTER_GAP = 0.5


def ray_threads() -> int:
    """Threads for a lidar's ray casts: ``HSHC_RAY_THREADS`` (default 1; 0: all cores).

    One thread by default: a scan of a few hundred beams is done in well under a
    millisecond, and with ``numThreads=0`` PyBullet hands it to worker threads that, on
    a loaded machine, the calling thread waits for while they are descheduled (case 1:
    1.45-2.16 s of wall against 0.22 s of CPU in the casts).
    """
    try:
        return max(int(os.environ.get("HSHC_RAY_THREADS", "1")), 0)
    except ValueError:
        return 1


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
    prev = np.roll(np.arange(k), 1)
    xy = np.asarray(points, float)[:, :2]
    joined = hit & hit[prev] & (np.linalg.norm(xy - xy[prev], axis=1) < gap)
    if joined.all():
        groups = [list(range(k))]
    else:
        first = int(np.argmin(joined))  # a beam that starts a cluster or sees nothing
        groups = []
        for i in np.roll(np.arange(k), -first).tolist():
            if not hit[i]:
                continue
            if not joined[i]:
                groups.append([])
            groups[-1].append(i)
    best = [min(g, key=lambda i: (r[i], i)) for g in groups]
    best.sort(key=lambda i: (r[i], i))
    return [(float(xy[i, 0]), float(xy[i, 1])) for i in best]
