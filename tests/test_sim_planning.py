"""Mission geometry: waypoints of the mission path, the team's A* route from its start
to the target on the shared map, replanning when the map blocks it, survey pattern."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.control import OccupancyGrid
from hshc.sim.robots.planning import (
    CORNER_RADIUS,
    mission_waypoints,
    plan_route,
    route_blocked_by,
    route_free,
    survey_path,
)

ROOT = Path(__file__).resolve().parents[1]
#: the cubes of case 3 (centre, edge) on the straight lane y = 0
CUBES = [((6.0, 0.25), 0.6), ((10.0, -0.3), 0.6), ((14.0, 0.25), 0.6)]


def _mapped(cubes, h: float = 0.1) -> OccupancyGrid:
    """Every footprint cell of the cubes occupied (a fully mapped field)."""
    g = OccupancyGrid.empty((0.0, -7.0, 18.0, 7.0), h)
    pts = []
    for (cx, cy), a in cubes:
        s = np.arange(-a / 2 + h / 4, a / 2, h / 2)
        pts += [(cx + dx, cy + dy) for dx in s for dy in s]
    return g.mark_points(np.array(pts))


def _dense(points: np.ndarray, step: float = 0.02) -> np.ndarray:
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        n = max(int(math.ceil(np.linalg.norm(b - a) / step)), 1)
        out.append(a + (b - a) * np.linspace(0.0, 1.0, n + 1)[1:, None])
    return np.vstack(out)


def test_waypoints_sample_the_mission_path_and_end_at_the_target():
    circle = SimpleNamespace(
        kind="circle", center=(9.0, 0.0), radius=3.5, start_deg=-90.0, direction="ccw", turns=1.0
    )
    w = mission_waypoints(circle, 1.5)
    assert np.allclose(np.hypot(w[:, 0] - 9.0, w[:, 1]), 3.5)  # on the circle
    assert np.allclose(w[0], [9.0, -3.5]) and np.allclose(w[-1], w[0])  # one lap
    assert np.max(np.linalg.norm(np.diff(w, axis=0), axis=1)) <= 1.5  # <= spacing apart
    assert w[1, 0] > 9.0  # counter-clockwise
    line = SimpleNamespace(kind="straight", start=(3.0, 0.0), end=(17.0, 0.0))
    w = mission_waypoints(line, 1.5)
    assert np.allclose(w[0], [3.0, 0.0]) and np.allclose(w[-1], [17.0, 0.0])
    assert len(w) == 11 and np.allclose(w[:, 1], 0.0)


@pytest.mark.parametrize("inflation", [0.55, 1.05])
def test_route_avoids_every_mapped_cube_with_the_inflation_margin(inflation):
    grid = _mapped(CUBES)
    line = SimpleNamespace(kind="straight", start=(3.0, 0.0), end=(17.0, 0.0))
    route = plan_route(grid, (1.75, -0.55), mission_waypoints(line, 1.5), inflation)
    pts = _dense(route.points)
    assert np.allclose(pts[0], [1.75, -0.55]) and np.allclose(pts[-1], [17.0, 0.0])
    occ = grid.cell_to_world(np.argwhere(grid.occupied))
    clearance = np.min(np.linalg.norm(pts[:, None, :] - occ[None, :, :], axis=2))
    # A* moves between free cell centres and the shortcuts stay in free cells: the
    # margin holds to within half a cell diagonal
    assert clearance >= inflation - 0.1 * math.sqrt(2) / 2
    assert route_free(grid, route.points, inflation - 0.1 * math.sqrt(2) / 2 - 1e-9)
    assert not route_free(grid, np.array([[3.0, 0.0], [17.0, 0.0]]), inflation)
    # waypoints in an inflated cube are left out; the route passes every other one, at
    # most half the corner radius away where it rounds a corner there (round_corners)
    free = grid.inflate(inflation).is_free(mission_waypoints(line, 1.5))
    on = [
        np.min(np.linalg.norm(_dense(route.points) - w, axis=1)) <= CORNER_RADIUS / 2 + 0.01
        for w in mission_waypoints(line, 1.5)
    ]
    assert on == free.tolist() and not free.all()
    assert list(route.reached) == sorted(route.reached)


def test_planning_is_deterministic():
    grid = _mapped(CUBES)
    circle = SimpleNamespace(
        kind="circle", center=(9.0, 0.0), radius=3.5, start_deg=-90.0, direction="ccw", turns=1.0
    )
    runs = [plan_route(grid, (7.75, -4.55), mission_waypoints(circle, 1.5), 0.55) for _ in range(2)]
    assert runs[0].points.tobytes() == runs[1].points.tobytes()
    assert runs[0].reached == runs[1].reached


@pytest.fixture()
def team():
    pytest.importorskip("pybullet", reason="the sim extra is not installed")
    from hshc.sim.robots.agents import UnicycleTeam
    from hshc.sim.scenario import load_scenario
    from hshc.sim.world.scene import World, orchard_obstacles

    scn = load_scenario(ROOT / "scenarios" / "case3.yaml")
    f = scn.file
    world = World(orchard_obstacles(f), f.rates.physics_hz)
    names = [u.instance for u in f.ugvs]
    yield UnicycleTeam(scn, world, names, [scn.system.hybrid[n] for n in names])
    world.close()


def test_a_map_change_that_blocks_the_route_causes_a_replan(team):
    empty = OccupancyGrid.empty((0.0, -7.0, 18.0, 7.0), 0.1)
    assert team.set_map(empty) is False and team.route is None  # no route yet: held
    first = team.plan().copy()
    on_lane = first[first[:, 0] >= 3.0 + CORNER_RADIUS]  # past the rounded turn onto it
    assert np.allclose(first[-1], [17.0, 0.0]) and np.allclose(on_lane[:, 1], 0.0)  # the lane
    far = _mapped([((9.0, 5.0), 0.6)])  # a new cube away from the lane
    assert team.set_map(far) is False and team.replans == 0
    blocked = _mapped([((9.0, 5.0), 0.6), ((9.0, 0.0), 0.6)])
    assert team.set_map(blocked) is True and team.replans == 1
    assert route_free(blocked, team.planned, team.inflation - 0.08)
    assert np.allclose(team.planned[-1], [17.0, 0.0])
    assert team.set_map(blocked) is False and team.replans == 1  # unchanged: no replan
    # replanning starts from where the team's target is, not from the team's start; the
    # new route begins with the stretch behind it that the column's places lie on (half
    # the column: (n - 1) / 2 spacings), so the target keeps its place on it
    team.s = 6.0
    old = team.route
    here = old.point(6.0)[0]
    team.target = here
    assert team.set_map(_mapped([((9.0, 5.0), 0.6), ((9.0, 0.0), 0.6), ((12.0, 0.0), 0.6)])) is True
    back = (len(team.names) - 1) / 2 * team.D_f
    assert team.replans == 2 and team.s == pytest.approx(back)
    assert np.allclose(team.route.point(team.s)[0], here) and np.allclose(team.target, here)
    assert np.allclose(team.planned[0], old.point(6.0 - back)[0])


def test_survey_is_a_lawn_mower_over_the_field():
    s = survey_path((0.0, -5.0, 10.0, 5.0), 5.0, 3.0, (1.0, -4.0), (5.0, 0.0))
    assert s.shape == (6, 3) and np.all(s[:, 2] == 3.0)
    assert np.allclose(s[0, :2], [1.0, -4.0]) and np.allclose(s[-1, :2], [5.0, 0.0])
    assert np.allclose(s[1:5, 1], [-2.5, -2.5, 2.5, 2.5])
    assert np.allclose(s[1:5, 0], [0.0, 10.0, 10.0, 0.0])


@settings(max_examples=40, deadline=None)
@given(data=st.data(), inflation=st.floats(0.0, 0.8))
def test_the_incremental_block_check_is_route_free_on_the_new_cells(data, inflation):
    """set_map checks only the cells a new map adds: the same answer as inflating a map
    of those cells and testing the route on it."""
    g = OccupancyGrid.empty((0.0, 0.0, 4.0, 3.0), 0.1)
    cells = data.draw(st.lists(st.tuples(st.integers(0, 39), st.integers(0, 29)), max_size=6))
    mask = np.zeros(g.shape, bool)
    for c in cells:
        mask[c] = True
    pts = np.array(
        data.draw(
            st.lists(
                st.tuples(st.floats(0.05, 3.95), st.floats(0.05, 2.95)), min_size=2, max_size=4
            )
        )
    )
    full = replace(g, occupied=mask, known=mask)
    assert route_blocked_by(g, mask, pts, inflation) == (not route_free(full, pts, inflation))


def test_a_standing_teammate_is_no_formation_partner_and_a_parked_one_has_arrived(team):
    """A UGV that stands (its mission finished, or halted) is no u^f partner of a
    neighbour that forms, and one whose mission finished counts as arrived in its part of
    the chain: the part arrives when the others' offsets from their places, summed over
    the part, are small.  Before, a UGV that rejoined its column after the rest had
    finished formed with a parked UGV, whose fixed VP held the formation's centre short
    of its target, and was measured with the parked ones where they stopped: it stayed in
    Formation to max_time (nine UGVs on case 1 with seed 6)."""
    team.plan()
    ell = team.tracker.lookahead
    last = team._last_arc()
    p0, p1 = (team._at(last, team.place(k)) for k in (0, 1))
    team.pose = [(p0[0] - ell, p0[1], 0.0), (p1[0] - ell - 0.4, p1[1], 0.0)]  # ugv2 short
    team.vp = [(x + ell, y) for x, y, _ in team.pose]
    team.links = [[True, True], [True, True]]
    both = [True, True]
    _edges, form = team._edges(both, both)
    assert (1, 0) in form and (0, 1) in form
    _edges, form = team._edges([False, True], [False, True])
    assert form == []  # ugv1 stands: ugv2 keeps only the repulsive part below D_f
    team._driving = both
    team._centres = team._formation_centres()
    driving = team._arrival(1, last)  # both drive: the centre is 0.2 m short
    assert driving == pytest.approx(0.2, abs=1e-6)
    team._driving = [False, True]  # ugv1 finished: only ugv2's 0.4 m, shared by two
    team._centres = team._formation_centres()
    assert team._arrival(1, last) == pytest.approx(0.2, abs=1e-6)
    team.pose[1] = (p1[0] - ell - 0.6, p1[1], 0.0)  # ugv2 0.6 m short, ugv1 0.3 m short
    team.pose[0] = (p0[0] - ell - 0.3, p0[1], 0.0)
    team._centres = team._formation_centres()
    assert team._arrival(1, last) == pytest.approx(0.3, abs=1e-6)  # ugv1's 0.3 not counted
    team._driving = both
    team._centres = team._formation_centres()
    assert team._arrival(1, last) == pytest.approx(0.45, abs=1e-6)  # both: 0.9 / 2
    team.lidar_ok = [False, True]  # ugv1 halted by a fault, not finished: it counts
    team._driving = [False, True]
    assert team._arrival(1, last) == pytest.approx(0.45, abs=1e-6)


def test_the_stop_moves_where_every_place_keeps_clear_of_the_mapped_cubes(team):
    """The group's target stops where the head's place is the route's end unless a
    member's place there lies within ``stop_clearance`` of a mapped cell (a UGV resting
    there stays in Safety and cannot finish).  Then it stops at the nearest stop whose
    places keep it: on past the end (the route extended along its end's tangent) or
    back along the route, at most the column's length plus the clearance away; with
    none, at the end, and ``stop_clear`` says so."""
    c = team.stop_clearance
    n = len(team.names)
    empty = OccupancyGrid.empty((0.0, -7.0, 18.0, 7.0), 0.1)
    team.set_map(empty)
    team.plan()
    end = team.route.length
    head = max(team.place(k)[0] for k in range(n))
    assert team._last_arc() == pytest.approx(end - head) and team.stop_shift == 0.0

    def places(grid):
        at = np.array([team._at(team._last_arc(), team.place(k)) for k in range(n)])
        occ = grid.cell_to_world(np.argwhere(grid.occupied))
        return at, float(np.min(np.linalg.norm(at[:, None] - occ[None], axis=2)))

    behind = _mapped([((15.0, 1.2), 0.6)])  # beside the rear place (16, 0): 1.1 m
    assert places(behind)[1] < c  # (measured with the stop as it was)
    assert team.set_map(behind) is False  # the route is not blocked: no replan
    at, clear = places(behind)
    assert team.stop_clear and clear >= c and 0.3 < team.stop_shift < 1.0  # on
    assert team.planned[-1][0] > 17.0 and at[:, 0].max() > 17.0  # past the end
    assert np.allclose(team.planned[:, 1][team.planned[:, 0] > 16.0], 0.0)  # on the tangent
    team.map = None  # (as a new map would find it)
    at_end = _mapped([((17.0, 1.2), 0.6)])  # beside the end: nothing on, back 1.4 m
    team.set_map(at_end)
    at, clear = places(at_end)
    assert team.stop_clear and clear >= c and -c <= team.stop_shift < -1.0
    assert np.allclose(team.planned[-1], [17.0, 0.0])  # not extended
    team.map = None
    boxed = _mapped([((17.0, 1.2), 0.6), ((14.6, 1.0), 0.6)])  # no stop within reach
    team.set_map(boxed)
    assert not team.stop_clear and team.stop_shift == 0.0
    assert team._last_arc() == pytest.approx(team.route.length - head)
