"""DistancePruner and contact_pairs give what the per-pair / per-body queries give."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from hshc.sim._pb import pybullet as p  # noqa: E402
from hshc.sim.world.sensors import (  # noqa: E402
    DistancePruner,
    bounding_radii,
    closest_distance,
    contact_pairs,
)


@pytest.fixture
def scene():
    c = p.connect(p.DIRECT)
    rng = np.random.default_rng(3)
    box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.2, 0.15], physicsClientId=c)
    ball = p.createCollisionShape(p.GEOM_SPHERE, radius=0.25, physicsClientId=c)
    static = [
        p.createMultiBody(0, box, basePosition=[*rng.uniform(0, 6, 2), 0.15], physicsClientId=c)
        for _ in range(8)
    ]
    robots = [
        p.createMultiBody(1, ball, basePosition=[*rng.uniform(0, 6, 2), 0.25], physicsClientId=c)
        for _ in range(6)
    ]
    yield c, static, robots
    p.disconnect(c)


def test_bounding_radius_holds_the_body(scene):
    c, static, robots = scene
    r = bounding_radii(c, static + robots)
    assert r[robots[0]] == pytest.approx(0.25 * 3**0.5)
    assert r[static[0]] == pytest.approx((0.3**2 + 0.2**2 + 0.15**2) ** 0.5)


def test_pruned_distances_equal_the_full_queries(scene):
    c, static, robots = scene
    pr = DistancePruner(c, static + robots, static=static)
    for limit in (0.2, 1.0, 3.0, 10.0):
        for b in robots:
            assert pr.closest(b, static, limit) == closest_distance(c, b, static, limit)
            for o in robots:
                if o != b:
                    assert pr.closest(b, [o], limit) == closest_distance(c, b, [o], limit)
    assert 0 < pr.queries < 4 * len(robots) * (len(static) + len(robots) - 1)


def test_one_contact_query_finds_the_per_body_contacts(scene):
    c, static, robots = scene
    # push every robot into its nearest obstacle and into one another
    for k, b in enumerate(robots):
        target = static[k] if k < 3 else robots[0]
        q = p.getBasePositionAndOrientation(target, physicsClientId=c)[0]
        p.resetBasePositionAndOrientation(
            b, [q[0] + 0.35, q[1], 0.25], [0, 0, 0, 1], physicsClientId=c
        )
    p.stepSimulation(physicsClientId=c)
    others = set(static) | set(robots)
    want = set()
    for b in robots:
        for cp in p.getContactPoints(b, physicsClientId=c):
            o = cp[2]
            if o in others and o != b:
                want.add((min(b, o), max(b, o)))
    assert want  # the scene has contacts
    assert contact_pairs(c, set(robots), others) == want
    assert contact_pairs(c, set(robots), set(robots)) == {
        x for x in want if x[0] in robots and x[1] in robots
    }
