"""The static scenery: trees grouped into small bodies, every tree still in the world."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.sim._pb import pybullet as p  # noqa: E402
from hshc.sim.world.scene import (  # noqa: E402
    CHUNK_SPAN,
    CHUNK_TREES,
    Obstacles,
    World,
    tree_chunks,
)

coords = st.floats(-60.0, 60.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coords, coords), max_size=60))
def test_chunks_cover_every_tree_once_in_order_and_stay_small(pts):
    trunks = np.array(pts, float).reshape(-1, 2)
    chunks = tree_chunks(trunks)
    assert [i for c in chunks for i in c] == list(range(len(trunks)))
    for c in chunks:
        assert 1 <= len(c) <= CHUNK_TREES
        box = trunks[c].max(axis=0) - trunks[c].min(axis=0)
        assert float(box.max()) <= CHUNK_SPAN


def _orchard(n_rows: int, per_row: int, spacing: float) -> Obstacles:
    xy = np.array([[k * spacing, 6.0 * r] for r in range(n_rows) for k in range(per_row)])
    canopies = np.column_stack([xy, np.full(len(xy), 1.42)])
    empty = np.zeros((0, 3))
    return Obstacles(xy, 0.15, 1.0, canopies, 0.7, empty, np.zeros(0), np.zeros(0))


@pytest.fixture
def world():
    w = World(_orchard(3, 12, 4.0), 250)
    yield w
    w.close()


def test_each_body_is_close_to_its_trees(world):
    """No static body's box spans the orchard: a robot between two rows overlaps none."""
    assert len(world.static_ids) == len(tree_chunks(world.obstacles.trunks)) > 3
    for b in world.static_ids:
        lo, hi = (np.array(v) for v in p.getAABB(b, physicsClientId=world.client))
        assert hi[1] - lo[1] < 2 * 0.7 + 0.2  # one row deep
        assert hi[0] - lo[0] <= CHUNK_SPAN + 2 * 0.7 + 0.2


def test_a_ray_at_every_trunk_hits_a_tree(world):
    o, c = world.obstacles, world.client
    starts = [[x - 1.0, y, 0.3] for x, y in o.trunks.tolist()]
    ends = [[x, y, 0.3] for x, y in o.trunks.tolist()]
    hits = p.rayTestBatch(starts, ends, physicsClientId=c)
    assert all(h[0] in world.static_ids for h in hits)
    got = np.array([h[3][0] for h in hits])
    assert np.allclose(got, o.trunks[:, 0] - 0.15, atol=1e-3)  # the trunk's surface
