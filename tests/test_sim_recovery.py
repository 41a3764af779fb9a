"""Route recovery and random worlds (issue 26): a UGV that makes no progress while
avoiding raises ``stalled`` (models/ugv_route.yaml), replans a detour on its map and
rejoins its route; H_R1 keeps it out of formation control meanwhile; campaigns draw
random cube layouts and skip, as reported, those with no route to the target; summaries
give each UGV's cross-track error."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hshc.campaign.layouts import LayoutsDecl, draw_layout, route_check
from hshc.control import OccupancyGrid
from hshc.control.planning import ScalarPathFollower
from hshc.des import condat
from hshc.model import ModelError, load_system
from hshc.sim.robots.recovery import RouteRecovery, arc_near
from hshc.sim.scenario import load_scenario
from hshc.synthesis import runnable_supervisors, synthesize

ROOT = Path(__file__).resolve().parents[1]
HAS_SIM = importlib.util.find_spec("pybullet") is not None
HAS_CAMPAIGN = HAS_SIM and all(
    importlib.util.find_spec(m) is not None for m in ("distributed", "pyarrow")
)


# ----------------------------------------------------------------------------- models
@pytest.mark.parametrize("n", [1, 3])
def test_route_recovery_pairs_each_ugv_with_its_subplant_at_any_team_size(n):
    system = load_system(ROOT / "models" / "field_team_route.yaml", {"n_ugv": n})
    names = [s.name for s in system.specs if s.name.startswith("H_R1")]
    assert names == [f"H_R1_ugv{i}" for i in range(1, n + 1)]
    for i in range(1, n + 1):
        spec = next(s for s in system.specs if s.name == f"H_R1_ugv{i}")
        ev = set(spec.automaton.events)
        assert ev == {f"ugv{i}_route.stalled", f"ugv{i}_route.rejoined", f"ugv{i}.keep_formation"}
    sups = runnable_supervisors(synthesize(system, reduce=False, centralized=False))
    assert len(sups) == 6 + n  # nonconflicting (runnable_supervisors refuses otherwise)


def test_h_r1_disables_formation_control_on_a_detour_and_nothing_else():
    system = load_system(ROOT / "models" / "ugv_team_route.yaml")
    res = synthesize(system, reduce=False, centralized=False)
    sup = next(s for s in runnable_supervisors(res) if s.name == "S_R1_ugv1")
    plant = [system.component("ugv1"), system.component("ugv1_route")]
    disabled = set().union(*condat(plant, sup).values())
    assert disabled == {"ugv1.keep_formation"}


def test_a_placeholder_binding_needs_for_each(tmp_path):
    for name in ("ugv.yaml", "ugv_route.yaml"):
        (tmp_path / name).write_text((ROOT / "models" / name).read_text())
    (tmp_path / "h_r1.yaml").write_text((ROOT / "specs" / "h_r1.yaml").read_text())
    (tmp_path / ".hshc-project").write_text("")
    p = tmp_path / "s.yaml"
    p.write_text(
        "kind: system\nname: s\ninstances:\n"
        "  - {name: ugv1, model: ugv.yaml, group: ugv}\n"
        "  - {name: ugv1_route, model: ugv_route.yaml, group: ugvr}\n"
        "specifications:\n"
        '  - {name: H, file: h_r1.yaml, bind: {ugv: ugv1, ugvr: "{instance}_route"}}\n'
    )
    with pytest.raises(
        ModelError,
        match=r"s\.yaml:7:\d+: binding '\{instance\}_route' .*"
        r"placeholder but the spec has no 'for_each'",
    ):
        load_system(p)


# ----------------------------------------------------------------------- the body side
def _straight() -> ScalarPathFollower:
    return ScalarPathFollower([(0.0, 0.0), (10.0, 0.0)], 0.4)


def test_progress_age_counts_only_while_avoiding_and_restarts_with_progress():
    rec, route = RouteRecovery(1, 1.0, 1.0), _straight()
    for _ in range(100):  # 2 s not avoiding: no age
        rec.update(route, 3.0, [(3.0, 0.1, 0.0)], [False], 0.02)
    assert rec.age(0) == 0.0
    for _ in range(250):  # 5 s avoiding without moving
        rec.update(route, 3.0, [(3.0, 0.1, 0.0)], [True], 0.02)
    assert rec.age(0) == pytest.approx(4.98, abs=0.03)
    rec.update(route, 3.0, [(3.1, 0.4, 0.0)], [True], 0.02)  # sideways: no progress
    assert rec.age(0) > 4.9
    rec.update(route, 3.0, [(3.3, 0.4, 0.0)], [True], 0.02)  # 0.3 m on: progress
    assert rec.age(0) == 0.0


def test_a_detour_keeps_clear_of_the_obstacle_and_rejoins_beyond_it():
    grid = OccupancyGrid.empty((0.0, -4.0, 12.0, 4.0), 0.1)
    cube = np.array(
        [[x, y] for x in np.arange(4.6, 5.45, 0.05) for y in np.arange(-0.4, 0.45, 0.05)]
    )
    grid = grid.mark_points(cube)
    rec, route = RouteRecovery(1, 1.0, 1.0), _straight()
    assert rec.plan(0, route, 3.5, grid, (3.8, 0.05, 0.0), None, 0.4)
    path = np.array(rec.paths[0].pts)
    assert rec.rejoin[0] > 5.4 + rec.clearance - 0.2  # past the cube and its clearance
    fine = np.vstack(
        [
            a + (b - a) * t
            for a, b in zip(path[:-1], path[1:], strict=True)
            for t in np.linspace(0, 1, 20)
        ]
    )
    d = np.min(np.linalg.norm(fine[:, None, :] - cube[None, :, :], axis=2), axis=1)
    # it keeps the distance the UGV had (0.8 m, less 10 %), within a cell
    assert d.min() >= 0.9 * (4.6 - 3.8) - grid.resolution
    assert math.dist(path[-1], (rec.rejoin[0], 0.0)) < 1e-6


def test_arc_near_finds_the_route_point_beside_the_robot():
    route = ScalarPathFollower([(0.0, 0.0), (4.0, 0.0), (4.0, 4.0)], 1.0)
    assert arc_near(route, (2.0, -0.7), 2.0) == pytest.approx(2.0)
    assert arc_near(route, (4.6, 3.0), 6.0) == pytest.approx(7.0)


@pytest.mark.skipif(not HAS_SIM, reason="needs the sim extra (pybullet)")
def test_a_stall_replans_a_detour_that_rejoins_and_the_mission_completes():
    from hshc.sim.runner import simulate

    scn = load_scenario(ROOT / "scenarios" / "unmapped_cube.yaml")
    # the UGV avoids from 9.5 s; `stalled` is injected there (its guard bypassed)
    res = simulate(scn, inject=[(12.0, "ugv1_route", "stalled")])
    s, tr = res.summary, res.trace
    assert s["mission_complete"] and s["collisions"] == 0
    assert s["spec_violations"] == s["monitor_violations"] == s["invariant_violations"] == 0
    t_stall = next(t for t, r, _m, e in tr if r == "ugv1_route" and e == "stalled")
    t_back = next(t for t, r, _m, e in tr if r == "ugv1_route" and e == "rejoined")
    assert t_stall == 12.0 < t_back
    # on the detour the UGV runs no formation control (S_R1_ugv1 disables it)
    assert not [
        t for t, r, _m, e in tr if r == "ugv1" and e == "keep_formation" and 12 < t < t_back
    ]
    assert s["tracking"]["ugv1"]["samples"] > 0


# ------------------------------------------------------------------------------ worlds
@pytest.mark.parametrize("case", ["case1", "case3", "case4"])
def test_random_layouts_are_seeded_and_keep_out_of_starts_targets_and_stations(case):
    scn = load_scenario(ROOT / "scenarios" / f"{case}.yaml")
    d = LayoutsDecl(count=30)
    starts = [r.start[:2] for r in scn.team.robots]
    target = (17.0, 0.0) if case != "case1" else (9.0, -3.5)
    sizes = []
    for i in range(30):
        cubes = draw_layout(scn, d, i, case)
        assert cubes == draw_layout(scn, d, i, case)
        assert 1 <= len(cubes) <= 4
        for c in cubes:
            half = c["size"] * math.sqrt(0.5)
            assert all(math.dist(c["center"], s) >= d.clear_start + half - 1e-9 for s in starts)
            assert math.dist(c["center"], target) >= d.clear_target + half - 1e-9
            assert math.dist(c["center"], (9.0, 0.0)) >= d.clear_hold + half - 1e-9
            sizes.append(c["size"])
    assert draw_layout(scn, d, 0, case) != draw_layout(scn, d, 1, case)
    assert 0.4 <= min(sizes) and max(sizes) <= 0.8


def test_route_check_reports_a_layout_that_walls_the_target_off():
    scn = load_scenario(ROOT / "scenarios" / "case3.yaml")
    assert route_check(scn) is None
    wall = [{"center": [10.0, y], "size": 1.0} for y in np.arange(-6.5, 7.0, 0.9).tolist()]
    why = route_check(scn, wall)
    assert why is not None and "no route for ugv1, ugv2" in why and "(17.00, 0.00)" in why


@pytest.mark.skipif(not HAS_CAMPAIGN, reason="needs the campaign extra")
def test_a_random_layout_campaign_runs_and_reports_layouts_without_a_route(tmp_path):
    narrow = tmp_path / "narrow.yaml"  # a corridor 2 m wide: a 1.2 m cube closes it
    narrow.write_text(f"""kind: scenario
name: narrow
system: {ROOT / "models" / "ugv_team.yaml"}
world: {{bounds: [0.0, -1.0, 14.0, 1.0]}}
map: {{known: true}}
robots: [{{instance: ugv1, start: [1.0, 0.0, 0.0]}}]
missions:
  - {{kind: path, robots: [ugv1], path: {{kind: straight, start: [2.0, 0.0], end: [12.0, 0.0]}}}}
""")
    camp = tmp_path / "c.yaml"
    camp.write_text(f"""kind: campaign
name: lay
scenarios: [{ROOT / "scenarios" / "ugv_alone.yaml"}, {narrow}]
seeds: [1]
max_time: 70.0
layouts: {{count: 2, seed: 3, obstacles: [1, 2], size: [1.2, 1.3], near_route: 0.3}}
faults:
  - {{name: recovery, system: {ROOT / "models" / "ugv_team_route.yaml"}}}
""")
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            "from hshc.cli import main; main()",
            "campaign",
            str(camp),
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    md = (out / "campaign.md").read_text()
    assert "2 random layouts leave a target unreachable" in md
    assert "## Layouts without a route (not run)" in md and "no route for ugv1" in md
    assert "| ugv\\_alone | recovery | 2 | 2 | 0 | 0 | 0 | 0 |" in md
    runs = sorted((out / "runs").iterdir())
    ran = [p for p in runs if (p / "summary.json").is_file()]
    assert len(runs) == 4 and len(ran) == 2 and all("ugv_alone" in p.name for p in ran)
    src = load_scenario(ROOT / "scenarios" / "ugv_alone.yaml")
    d = LayoutsDecl(count=2, seed=3, obstacles=[1, 2], size=[1.2, 1.3], near_route=0.3)
    for p in ran:
        k = int(p.name.split("-l")[1].split("-")[0])
        cubes = load_scenario(p / "scenario.yaml").file.world.cubes
        assert [list(c.center) for c in cubes] == [
            c["center"] for c in draw_layout(src, d, k, "ugv_alone")
        ]
        assert json.loads((p / "summary.json").read_text())["mission_complete"]
