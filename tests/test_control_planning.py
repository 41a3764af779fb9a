"""Occupancy grids, A*, smoothing and path following (hshc.control.planning)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hshc.control import PlanningError
from hshc.control.planning import (
    OccupancyGrid,
    PathFollower,
    astar,
    astar_cells,
    path_length,
    resample,
    segment_free,
    shortcut,
)
from hshc.control.potentials import ObstaclePotential, obstacle_clearance
from hshc.control.swarm import SwarmController

SQRT2 = np.sqrt(2.0)


def dijkstra_cost(free, start, goal):
    """Independent reference: scipy's Dijkstra on the same 8-connected, no-corner-cut graph."""
    nx, ny = free.shape
    rows, cols, costs = [], [], []
    for i in range(nx):
        for j in range(ny):
            if not free[i, j]:
                continue
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    a, b = i + di, j + dj
                    if (di, dj) == (0, 0) or not (0 <= a < nx and 0 <= b < ny) or not free[a, b]:
                        continue
                    if di and dj and not (free[i + di, j] and free[i, j + dj]):
                        continue
                    rows.append(i * ny + j)
                    cols.append(a * ny + b)
                    costs.append(SQRT2 if di and dj else 1.0)
    graph = coo_matrix((costs, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
    return dijkstra(graph, indices=start[0] * ny + start[1])[goal[0] * ny + goal[1]]


@settings(max_examples=120, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    nx=st.integers(2, 14),
    ny=st.integers(2, 14),
    density=st.floats(0.0, 0.45),
)
def test_astar_is_optimal_against_dijkstra(seed, nx, ny, density):
    rng = np.random.default_rng(seed)
    free = rng.random((nx, ny)) >= density
    start, goal = (0, 0), (nx - 1, ny - 1)
    free[start] = free[goal] = True
    found = astar_cells(free, start, goal)
    ref = dijkstra_cost(free, start, goal)
    if not np.isfinite(ref):
        assert found is None
        return
    cells, cost = found
    assert cost == pytest.approx(ref, abs=1e-9)
    assert cells[0] == start and cells[-1] == goal
    steps = np.diff(np.array(cells), axis=0)
    assert np.all(np.abs(steps).max(axis=1) == 1)  # 8-connected moves
    assert all(free[c] for c in cells)
    for (i, j), (di, dj) in zip(cells[:-1], steps, strict=True):
        if di and dj:
            assert free[i + di, j] and free[i, j + dj]  # no corner cutting
    assert np.sum(np.where(np.abs(steps).sum(axis=1) == 2, SQRT2, 1.0)) == pytest.approx(cost)
    assert astar_cells(free, start, goal) == found  # deterministic


def test_astar_through_the_gap_of_a_wall():
    grid = OccupancyGrid.empty((0.0, 0.0, 7.0, 7.0), 1.0)
    grid = grid.mark_points([[3.5, y + 0.5] for y in range(6)])  # wall x = 3, gap at y = 6
    path = astar(grid, np.array([0.5, 0.5]), np.array([6.5, 0.5]))
    assert path_length(path) == pytest.approx(14 + 4 * (SQRT2 - 1))
    assert [3.5, 6.5] in path.tolist()
    assert np.all(grid.is_free(path))


def test_astar_unreachable_and_invalid_queries():
    grid = OccupancyGrid.empty((0.0, 0.0, 5.0, 5.0), 1.0)
    walled = grid.mark_points([[2.5, y + 0.5] for y in range(5)])
    assert astar(walled, np.array([0.5, 0.5]), np.array([4.5, 4.5])) is None
    with pytest.raises(PlanningError, match=r"start \(2.5, 1.5\) is in an obstacle"):
        astar(walled, np.array([2.5, 1.5]), np.array([4.5, 4.5]))
    with pytest.raises(PlanningError, match=r"goal \(9, 0.5\) is outside the map"):
        astar(grid, np.array([0.5, 0.5]), np.array([9.0, 0.5]))
    one = grid.mark_points([[2.5, 2.5]])
    with pytest.raises(PlanningError, match="goal .* inflated map"):  # free before inflation
        astar(one, np.array([0.5, 0.5]), np.array([3.5, 2.5]), inflation=1.0)
    same = astar(grid, np.array([0.2, 0.3]), np.array([0.7, 0.6]))
    np.testing.assert_allclose(same, [[0.2, 0.3], [0.7, 0.6]])


def test_lidar_hits_land_in_the_cells_of_the_beam_end_points():
    grid = OccupancyGrid.empty((0.0, 0.0, 6.0, 6.0), 0.25)
    pose = np.array([2.0, 3.0, np.pi / 4])
    angles = np.array([-np.pi / 4, 0.0, np.pi / 4, np.pi, -np.pi / 2])
    ranges = np.array([1.3, 2.0, 1.0, 1.9, 5.0])  # the last beam sees nothing (max range 4)
    out = grid.mark_lidar(pose, angles, ranges, max_range=4.0)
    ends = [
        (3.3, 3.0),
        (2 + 2 / SQRT2, 3 + 2 / SQRT2),
        (2.0, 4.0),
        (2 - 1.9 / SQRT2, 3 - 1.9 / SQRT2),
    ]
    expected = {(int(x // 0.25), int(y // 0.25)) for x, y in ends}
    assert {tuple(c) for c in np.argwhere(out.occupied)} == expected
    # cells along a beam are known but free; the no-hit beam clears up to its full range
    assert out.known[int(2.5 // 0.25), int(3.0 // 0.25)] and not out.occupied[10, 12]
    far = pose[:2] + 3.9 * np.array([np.cos(-np.pi / 4), np.sin(-np.pi / 4)])
    assert out.known[tuple(out.world_to_cell(far)[0])]
    assert not out.known[0, 0]


def test_lidar_scan_of_a_disc_marks_only_cells_on_its_boundary():
    res, centre, rad = 0.1, np.array([3.0, 2.0]), 0.5
    grid = OccupancyGrid.empty((0.0, 0.0, 5.0, 4.0), res)
    pose = np.array([1.0, 1.5, 0.3])
    angles = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    u = np.stack([np.cos(pose[2] + angles), np.sin(pose[2] + angles)], -1)
    rel = pose[:2] - centre  # ray-circle intersection |rel + t u| = rad
    b = u @ rel
    disc = b**2 - (rel @ rel - rad**2)
    ranges = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    ranges = np.where(ranges > 0, ranges, np.inf)
    out = grid.mark_lidar(pose, angles, ranges, max_range=8.0)
    cells = out.cell_to_world(np.argwhere(out.occupied))
    assert len(cells) >= 8
    dist = np.linalg.norm(cells - centre, axis=1)
    assert np.all(np.abs(dist - rad) <= res / SQRT2 + 1e-9)  # within half a cell diagonal


@pytest.mark.parametrize("radius", [0.0, 0.3, 0.55, 1.0])
def test_inflation_marks_exactly_cells_within_the_radius(radius):
    grid = OccupancyGrid.empty((0.0, 0.0, 3.0, 3.0), 0.1).mark_points([[1.52, 1.47], [0.05, 2.95]])
    inflated = grid.inflate(radius)
    centres = grid.cell_to_world(np.argwhere(np.ones(grid.shape, bool))).reshape(*grid.shape, 2)
    seeds = grid.cell_to_world(np.argwhere(grid.occupied))
    near = np.min(np.linalg.norm(centres[:, :, None, :] - seeds, axis=-1), axis=-1)
    np.testing.assert_array_equal(inflated.occupied, near <= radius + 1e-9)
    assert not grid.occupied[0, 0]  # the original is unchanged (frozen arrays)
    with pytest.raises(ValueError):
        grid.occupied[0, 0] = True


def test_merge_is_a_union_and_rejects_other_geometry():
    a = OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.5)
    a = a.mark_lidar(np.array([0.2, 0.2, 0.0]), np.array([0.0]), np.array([3.0]), 3.5)
    b = OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.5).mark_points([[1.0, 3.0]])
    m = a.merge(b)
    np.testing.assert_array_equal(m.occupied, a.occupied | b.occupied)
    np.testing.assert_array_equal(m.known, a.known | b.known)
    assert m.occupied.sum() == 2
    with pytest.raises(PlanningError, match="cannot merge maps"):
        a.merge(OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.25))


def orchard(res=0.1):
    """Rows of round trunks (radius 0.2 m) on a 10 m x 6 m field."""
    grid = OccupancyGrid.empty((0.0, 0.0, 10.0, 6.0), res)
    trees = np.array([[x, y] for x in (2.5, 5.0, 7.5) for y in (1.0, 2.5, 4.0)])
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    rim = (trees[:, None, :] + 0.2 * np.stack([np.cos(ang), np.sin(ang)], -1)).reshape(-1, 2)
    return grid.mark_points(rim), trees


def test_shortcut_and_resample_keep_the_path_free_and_no_longer():
    grid, _ = orchard()
    inflated = grid.inflate(0.35)
    raw = astar(inflated, np.array([0.5, 0.5]), np.array([9.5, 5.5]))
    smooth = shortcut(inflated, raw)
    assert len(smooth) < len(raw) and path_length(smooth) <= path_length(raw) + 1e-12
    assert all(segment_free(inflated, a, b) for a, b in zip(smooth[:-1], smooth[1:], strict=True))
    way = resample(smooth, 0.25)
    gaps = np.linalg.norm(np.diff(way, axis=0), axis=1)
    assert gaps.max() <= 0.25 + 1e-12 and np.ptp(gaps) < 0.25
    np.testing.assert_allclose(way[[0, -1]], smooth[[0, -1]])
    seg_a, seg_b = smooth[:-1], smooth[1:]
    t = np.clip(
        np.einsum("kij,ij->ki", way[:, None] - seg_a, seg_b - seg_a)
        / np.sum((seg_b - seg_a) ** 2, axis=1),
        0,
        1,
    )
    foot = seg_a + t[..., None] * (seg_b - seg_a)
    assert np.linalg.norm(way[:, None] - foot, axis=-1).min(axis=1).max() < 1e-9  # on the path
    assert np.all(inflated.is_free(way))


def test_path_follower_moves_at_constant_speed_and_waits_for_a_lagging_robot():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    f = PathFollower(path, speed=0.5)
    pts, vels = zip(*(f.step(0.1) for _ in range(70)), strict=True)
    pts, vels = np.array(pts), np.array(vels)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts[:59], axis=0), axis=1), 0.05)
    np.testing.assert_allclose(pts[-1], [2.0, 1.0])
    assert f.done and np.all(vels[60:] == 0)  # 3 m at 0.5 m/s: done after 60 steps
    np.testing.assert_allclose(vels[10], [0.5, 0.0])
    lead = PathFollower(path, speed=0.5, max_lead=0.3)
    for _ in range(20):
        target, vel = lead.step(0.1, tracked=np.zeros(2))  # robot stuck at the start
    assert np.linalg.norm(target) <= 0.3 + 0.05 and np.all(vel == 0)


def test_plan_then_drive_a_vp_through_the_orchard():
    """A* on the inflated map -> waypoints -> moving target -> swarm VP with tree repulsion."""
    grid, trees = orchard()
    start, goal = np.array([0.5, 0.5]), np.array([9.5, 5.5])
    way = resample(shortcut(grid.inflate(0.45), astar(grid, start, goal, inflation=0.45)), 0.2)
    follower = PathFollower(way, speed=0.5, max_lead=0.5)
    ctl = SwarmController(obstacle=ObstaclePotential(0.4, 0.005), comm_range=2.0)
    vp, low = start[None, :].copy(), np.inf
    for _ in range(700):
        target, tvel = follower.step(0.04, tracked=vp[0])
        vp = ctl.step(vp, target[None], trees, 0.04, target_velocities=tvel[None], radii=0.2)
        low = min(low, obstacle_clearance(vp, trees, 0.2)[0].min())
    assert follower.done and np.linalg.norm(vp[0] - goal) < 0.02
    assert low > 0.2


@settings(max_examples=150, deadline=None)
@given(data=st.data(), res=st.sampled_from([0.05, 0.1, 0.2, 0.25, 0.5]), radius=st.floats(0.0, 1.2))
def test_inflate_by_shifts_matches_the_distance_transform(data, res, radius):
    """The shifted-copy inflation equals scipy's Euclidean distance transform."""
    from scipy.ndimage import distance_transform_edt

    rows, cols = data.draw(st.integers(1, 30)), data.draw(st.integers(1, 30))
    g = OccupancyGrid.empty((0.0, 0.0, cols * res, rows * res), res)
    n = g.occupied.size
    occ = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n)), bool).reshape(
        g.occupied.shape
    )
    g = replace(g, occupied=occ)
    got = g.inflate(radius).occupied
    want = (distance_transform_edt(~occ) * res <= radius + 1e-9) if occ.any() else occ
    np.testing.assert_array_equal(got, want)
