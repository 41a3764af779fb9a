"""The PyBullet scene: ground, orchard rows (trunk + canopy), cube obstacles.

:class:`World` opens a physics client (``DIRECT`` by default, ``GUI`` on request), fixes
the time step, disables real-time stepping and builds the static scenery of a
:class:`~hshc.sim.scenario.Scenario`: static rigid bodies of a few neighbouring trees
each (:func:`tree_chunks`) and one per cube.  A body's bounding box is then close to its
trees, so Bullet's broad phase drops every robot-tree pair that is not close.  The
scenery used to be one compound per kind, whose box covered the whole orchard: every
robot overlapped it, and Bullet tested each robot's shapes against the compound's
children on every step (about a third of each step's time with 20 UGVs, for the same
contacts).  The geometry is also kept as numpy
arrays (:class:`Obstacles`) for planning, plots and the exact distances of
:mod:`hshc.sim.world.sensors`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hshc.sim._pb import pybullet as p
from hshc.sim.errors import SimError

__all__ = ["Obstacles", "World", "orchard_obstacles", "tree_chunks", "SimError"]

#: Trees of one static body (two shapes each; PyBullet's visual shape arrays take 16).
CHUNK_TREES = 8
#: Largest side (m) of the box of one body's trunks.
CHUNK_SPAN = 8.0


@dataclass(frozen=True)
class Obstacles:
    """Static obstacle geometry (m).

    Attributes
    ----------
    trunks : numpy.ndarray, shape (T, 2)
        Trunk centres; ``trunk_radius``, ``trunk_height``.
    canopies : numpy.ndarray, shape (T, 3)
        Canopy sphere centres; ``canopy_radius``.
    cubes : numpy.ndarray, shape (C, 3)
        ``(x, y, yaw)`` of each cube; ``cube_sizes`` (C,) edge lengths.
    """

    trunks: np.ndarray
    trunk_radius: float
    trunk_height: float
    canopies: np.ndarray
    canopy_radius: float
    cubes: np.ndarray
    cube_sizes: np.ndarray
    cube_heights: np.ndarray | None = None

    def heights(self) -> np.ndarray:
        """Height of each cube (its edge length unless the scenario gave one)."""
        return self.cube_sizes if self.cube_heights is None else self.cube_heights

    def ground_discs(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres (K, 2) and radii (K,) of the ground-level obstacles (trunks, cubes)."""
        c = self.cubes[:, :2] if len(self.cubes) else np.empty((0, 2))
        centres = np.vstack([self.trunks.reshape(-1, 2), c])
        radii = np.concatenate(
            [np.full(len(self.trunks), self.trunk_radius), self.cube_sizes * math.sqrt(0.5)]
        )
        return centres, radii


def orchard_obstacles(scn) -> Obstacles:
    """Build the :class:`Obstacles` of a scenario file model (``scn.world``).

    Parameters
    ----------
    scn
        The loaded scenario.
    """
    w = scn.world
    trunks = []
    o = w.orchard
    if o is not None:
        for row in o.rows:
            a, b = np.asarray(row.start, float), np.asarray(row.end, float)
            length = float(np.linalg.norm(b - a))
            n = int(math.floor(length / row.spacing + 1e-9)) + 1
            for k in range(n):
                trunks.append(a + (b - a) * (k * row.spacing / length if length else 0.0))
    trunks_a = np.array(trunks, float).reshape(-1, 2)
    tr = o.trunk_radius if o else 0.15
    th = o.trunk_height if o else 1.0
    cr = o.canopy_radius if o else 0.7
    canopies = np.column_stack([trunks_a, np.full(len(trunks_a), th + 0.6 * cr)])
    cubes = np.array(
        [[c.center[0], c.center[1], math.radians(c.yaw_deg)] for c in w.cubes], float
    ).reshape(-1, 3)
    sizes = np.array([c.size for c in w.cubes], float)
    heights = np.array([c.height if c.height is not None else c.size for c in w.cubes], float)
    return Obstacles(trunks_a, tr, th, canopies, cr, cubes, sizes, heights)


def tree_chunks(trunks: np.ndarray) -> list[list[int]]:
    """Split the trees, in their order, into runs of neighbours for one body each.

    A run takes the next tree while it keeps at most :data:`CHUNK_TREES` trees and its
    trunks' bounding box at most :data:`CHUNK_SPAN` m on each side.  Bullet tests a robot
    against a body's shapes whenever the robot is inside the body's bounding box, so a
    body must be small; and every body costs a little on each step, so a body holds
    several trees.

    Parameters
    ----------
    trunks : numpy.ndarray, shape (T, 2)
        The trees' trunk centres, in the scenario's order (row by row).

    Examples
    --------
    >>> tree_chunks(np.array([[0.0, 0.0], [4.0, 0.0], [8.0, 0.0], [12.0, 0.0], [0.0, 9.0]]))
    [[0, 1, 2], [3], [4]]
    """
    chunks: list[list[int]] = []
    lo = hi = np.zeros(2)
    for i, xy in enumerate(np.asarray(trunks, float).reshape(-1, 2)):
        if chunks and len(chunks[-1]) < CHUNK_TREES:
            nlo, nhi = np.minimum(lo, xy), np.maximum(hi, xy)
            if float(np.max(nhi - nlo)) <= CHUNK_SPAN:
                chunks[-1].append(i)
                lo, hi = nlo, nhi
                continue
        chunks.append([i])
        lo = hi = xy
    return chunks


class World:
    """A PyBullet client with the static scene built.

    Parameters
    ----------
    obstacles : Obstacles
        Scenery.
    physics_hz : int
        Fixed physics rate (Hz).
    gui : bool
        Open a window instead of ``DIRECT``.
    solver_iterations : int
        Bullet constraint-solver iterations per step.
    """

    def __init__(
        self, obstacles: Obstacles, physics_hz: int, gui: bool = False, solver_iterations: int = 10
    ):
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        if self.client < 0:
            raise SimError(
                "cannot open a PyBullet "
                + ("GUI window (is there a display?)" if gui else "physics client")
            )
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setRealTimeSimulation(0, physicsClientId=c)
        p.setTimeStep(1.0 / physics_hz, physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(
            numSolverIterations=solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        if gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=c)
        self.obstacles = obstacles
        ground = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        gvis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[60, 60, 0.001],
            rgbaColor=[0.55, 0.75, 0.45, 1],
            physicsClientId=c,
        )
        self.ground = p.createMultiBody(0, ground, gvis, physicsClientId=c)
        self.static_ids: list[int] = []
        o = obstacles
        for trees in tree_chunks(o.trunks):
            self._trees(trees)
        for (x, y, yaw), s, z in zip(o.cubes, o.cube_sizes, o.heights(), strict=True):
            h, hz = 0.5 * float(s), 0.5 * float(z)
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[h, h, hz], physicsClientId=c)
            vis = p.createVisualShape(
                p.GEOM_BOX, halfExtents=[h, h, hz], rgbaColor=[0.8, 0.6, 0.1, 1], physicsClientId=c
            )
            q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
            self.static_ids.append(
                p.createMultiBody(
                    0, col, vis, [x, y, hz], q, useMaximalCoordinates=True, physicsClientId=c
                )
            )

    def _trees(self, trees: list[int]) -> None:
        """Trees ``trees`` (indices into the obstacles) as one static rigid body: each
        tree's trunk cylinder and canopy sphere."""
        c, o = self.client, self.obstacles
        geoms, pos, radii, lengths, colors = [], [], [], [], []
        for i in trees:
            x, y = o.trunks[i].tolist()
            geoms += [p.GEOM_CYLINDER, p.GEOM_SPHERE]
            pos += [[x, y, 0.5 * o.trunk_height], o.canopies[i].tolist()]
            radii += [o.trunk_radius, o.canopy_radius]
            lengths += [o.trunk_height, 0.0]
            colors += [[0.45, 0.3, 0.15, 1], [0.15, 0.55, 0.15, 1]]
        col = p.createCollisionShapeArray(
            geoms, radii=radii, lengths=lengths, collisionFramePositions=pos, physicsClientId=c
        )
        vis = p.createVisualShapeArray(
            geoms,
            radii=radii,
            lengths=lengths,
            visualFramePositions=pos,
            rgbaColors=colors,
            physicsClientId=c,
        )
        # maximal coordinates: a static rigid body, which Bullet leaves out of each step's
        # integration and bounding-box updates (a fixed multibody costs about 2 us a step)
        self.static_ids.append(
            p.createMultiBody(0, col, vis, useMaximalCoordinates=True, physicsClientId=c)
        )

    def step(self) -> None:
        """Advance the physics by one fixed step."""
        p.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.client is not None:
            try:
                p.disconnect(physicsClientId=self.client)
            finally:
                self.client = None
