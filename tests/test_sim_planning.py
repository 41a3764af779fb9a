"""Mission geometry: reference paths, A* repair around mapped obstacles, survey pattern."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from hshc.control import OccupancyGrid, path_length
from hshc.sim.planning import reference_path, repair_path, survey_path


def test_circle_reference_starts_with_a_tangent_run_up():
    path = SimpleNamespace(kind="circle", center=(0.0, 0.0), radius=2.0, start_deg=-90.0,
                           direction="ccw", turns=1.0)
    pts = reference_path(path, lead_in=1.0, slots=1.0)
    assert np.allclose(pts[0], [-2.0, -2.0])                 # 2 m behind (0, -2), facing +x
    assert math.isclose(path_length(pts), 2.0 + 2 * math.pi * 2.0, rel_tol=2e-3)
    n = math.ceil(2 * math.pi * 2.0 / 0.2) + 1               # circle samples, every 0.2 m
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert np.allclose(r[-n:], 2.0)                          # then exactly on the circle
    assert np.allclose(pts[:-n, 1], -2.0)                    # run-up on the tangent line


def test_repair_detours_around_a_mapped_obstacle_and_keeps_free_stretches():
    line = SimpleNamespace(kind="straight", start=(0.5, 2.0), end=(7.5, 2.0))
    pts = reference_path(line, lead_in=0.0, slots=0.0)
    grid = OccupancyGrid.empty((0.0, 0.0, 8.0, 4.0), 0.1).mark_points(
        np.array([[4.0 + dx, 2.0 + dy] for dx in (-0.2, 0.0, 0.2) for dy in (-0.2, 0.0, 0.2)]))
    out = repair_path(grid, pts, inflation=0.5)
    assert np.allclose(out[0], pts[0]) and np.allclose(out[-1], pts[-1])
    inflated = grid.inflate(0.5)
    assert inflated.is_free(out).all()                      # every waypoint is clear
    d = np.min(np.hypot(out[:, 0] - 4.0, out[:, 1] - 2.0))
    assert d > 0.5                                           # passes the obstacle at a margin
    assert path_length(out) < path_length(pts) + 2.0         # a short detour, not a tour
    assert np.array_equal(repair_path(OccupancyGrid.empty((0.0, 0.0, 8.0, 4.0), 0.1), pts,
                                      0.5), pts)             # nothing mapped: unchanged


def test_survey_is_a_lawn_mower_over_the_field():
    s = survey_path((0.0, -5.0, 10.0, 5.0), 5.0, 3.0, (1.0, -4.0), (5.0, 0.0))
    assert s.shape == (6, 3) and np.all(s[:, 2] == 3.0)
    assert np.allclose(s[0, :2], [1.0, -4.0]) and np.allclose(s[-1, :2], [5.0, 0.0])
    assert np.allclose(s[1:5, 1], [-2.5, -2.5, 2.5, 2.5])
    assert np.allclose(s[1:5, 0], [0.0, 10.0, 10.0, 0.0])
