"""Team size is a parameter of every path (issue 23): n UGVs on the paper's four paths.

The scenarios are those of ``tests/ugv_sweep.py`` (the case's world, UAV and mission,
``n`` UGVs started in two rows near the path's start; on the cube paths a route that
keeps out of the obstacle range).  The suite runs a few sizes per path, small and large
(the whole 1 .. 10 sweep is ``benchmarks/ugv_sweep.py``, its table in
docs/simulation.md); each run must complete with no collision and no specification,
monitor or invariant violation.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

pytest.importorskip("pybullet", reason="the sim extra is not installed")

from ugv_sweep import ROUTE_CLEARANCE, SPACING, sweep_scenario, ugv_starts  # noqa: E402

from hshc.sim.robots.planning import mission_waypoints  # noqa: E402
from hshc.sim.runner import simulate, synthesize_supervisors  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

#: (case, n) run in the suite; max_time 250 s (the longest, 10 UGVs on case 1, completes
#: at 208 s)
RUNS = [
    ("case1", 3),
    ("case1", 10),
    ("case2", 3),
    ("case2", 10),
    ("case3", 3),
    ("case3", 10),
    ("case4", 3),
    ("case4", 10),
]


@pytest.fixture(scope="module")
def supervisors(tmp_path_factory):
    d = tmp_path_factory.mktemp("sup")
    out = {}
    for n in sorted({n for _c, n in RUNS}):
        f = d / f"n{n}.yaml"
        f.write_text(sweep_scenario("case2", n))
        out[n] = synthesize_supervisors(load_scenario(f))
    return out


def _load(tmp: Path, case: str, n: int, max_time: float | None = None):
    f = tmp / f"{case}_n{n}.yaml"
    f.write_text(sweep_scenario(case, n, max_time))
    return load_scenario(f)


@pytest.mark.parametrize("case", ["case1", "case2", "case3", "case4"])
def test_the_starts_are_spaced_for_every_size(case):
    for n in range(1, 11):
        pts = ugv_starts(case, n)
        assert len(pts) == n
        gaps = [math.dist(a, b) for i, a in enumerate(pts) for b in pts[i + 1 :]]
        assert min(gaps, default=SPACING) >= SPACING - 1e-9, (case, n)


def test_the_cube_paths_plan_routes_out_of_the_obstacle_range(tmp_path):
    for case, want in (("case1", ROUTE_CLEARANCE), ("case2", 0.55), ("case3", ROUTE_CLEARANCE)):
        assert _load(tmp_path, case, 5).file.map.inflation == want, case


@pytest.mark.parametrize("case", ["case1", "case4"])
def test_a_sweep_scenario_loads_with_its_team(tmp_path, case):
    scn = _load(tmp_path, case, 10)
    ugvs = [r.instance for r in scn.team.robots if r.instance.startswith("ugv")]
    assert ugvs == [f"ugv{k + 1}" for k in range(10)]


#: the formation spacing D_f of models/ugv.yaml (m)
SPACING_D_F = 1.0


def _final_xy(res) -> dict[str, tuple[float, float]]:
    return {row[1]: (row[2], row[3]) for row in res.telemetry}


@pytest.mark.parametrize(("case", "n"), RUNS)
def test_every_size_completes_without_collision(tmp_path, supervisors, case, n):
    scn = _load(tmp_path, case, n, 250.0)
    res = simulate(scn, supervisors=supervisors[n])
    s = res.summary
    assert s["mission_complete"], (s["end_reason"], s["final_modes"])
    m = scn.file.mission
    end = mission_waypoints(m.path, m.waypoint_spacing)[-1]
    xy = _final_xy(res)
    ugvs = [xy[f"ugv{k + 1}"] for k in range(n)]
    head = (n - 1) / 2 * SPACING_D_F  # the head's place, ahead of the group's target
    if s["planning"]["formation_shape"] == "column" and n >= 3:
        # the target stops where the head's place is the end, so the team's centre ends
        # about ``head`` back (its finish is the centre's: within goal_tol of the target)
        # and not at the end, where the front half of the column used to gather
        centre = (sum(p[0] for p in ugvs) / n, sum(p[1] for p in ugvs) / n)
        assert math.dist(centre, end) > 0.6 * head, (case, n, centre, end)
    assert s["collisions"] == 0, s["collision_log"][:10]
    assert s["spec_violations"] == 0, s["spec_violation_log"][:10]
    assert s["monitor_violations"] == 0, s["monitor_log"][:10]
    assert s["invariant_violations"] == 0, s["invariant_violation_log"][:10]
    assert set(s["final_modes"].values()) <= {"A1", "B1"}


def test_a_replan_keeps_the_places_behind_the_target(tmp_path):
    """Seven UGVs on case 1 with seed 5: the map the UAV keeps sending blocks the route
    while the column drives, and the team replans from its target.  The new route must
    begin with the stretch the column is still on: when it began at the target, every
    place behind the target fell on the route's start (the target itself), the rear UGV
    could not reach it past the column, the target waited for it, and the run ended at
    max_time with ugv7 in B3 beside the first cube (400 s; 113 s with the stretch and the
    column's head arriving at the target)."""
    f = tmp_path / "case1_n7_s5.yaml"
    f.write_text(sweep_scenario("case1", 7, 250.0, seed=5))
    with_sup = synthesize_supervisors(load_scenario(f))
    res = simulate(load_scenario(f), supervisors=with_sup)
    s = res.summary
    assert s["planning"]["replans"] >= 3, s["planning"]  # it replanned while driving
    assert s["mission_complete"], (s["end_reason"], s["final_modes"])
    # the column ends with its head at the target and the rest on the route behind it
    # (its centre about three spacings back), not gathered around the target
    m = load_scenario(f).file.mission
    end = mission_waypoints(m.path, m.waypoint_spacing)[-1]
    xy = [p for name, p in _final_xy(res).items() if name.startswith("ugv")]
    centre = (sum(p[0] for p in xy) / len(xy), sum(p[1] for p in xy) / len(xy))
    assert math.dist(centre, end) > 2.0, (centre, end)
    assert s["collisions"] == 0, s["collision_log"][:10]
    assert s["spec_violations"] + s["monitor_violations"] + s["invariant_violations"] == 0


def _without_hull_guard(tmp: Path) -> Path:
    """A copy of the project's models and specifications (a project folder of its own)
    whose field_team.yaml turns every UGV's hull guard off (``D_h = 0``)."""
    root = Path(__file__).resolve().parents[1]
    proj = tmp / "no_hull"
    for d in ("models", "specs"):
        shutil.copytree(root / d, proj / d)
    (proj / ".hshc-project").write_text("")
    f = proj / "models" / "field_team.yaml"
    old = "model: ugv.yaml, count: n_ugv}"
    text = f.read_text()
    assert old in text
    f.write_text(text.replace(old, "model: ugv.yaml, count: n_ugv, parameters: {D_h: 0.0}}"))
    return f


def test_the_hull_term_keeps_the_leader_off_the_first_cube(tmp_path):
    """Eight UGVs on case 3 (its seed): the leader, started beside the lane, drives at
    its place beyond the first cube and goes round the cube's corner in B3, its VP held
    0.45 m from the cube, where the tracking pull and u^o balance.  The body follows
    the VP from behind and cut the corner: without the hull term its hull met the cube
    at about 49 s, and the run ended at max_time with the leader wedged there (7
    contacts).  With the term (``D_h``) no body touches anything."""
    text = sweep_scenario("case3", 8, 70.0)
    on = tmp_path / "on.yaml"
    on.write_text(text)
    system = Path(__file__).resolve().parents[1] / "models" / "field_team.yaml"
    changed = _without_hull_guard(tmp_path)
    off = changed.parents[1] / "off.yaml"
    off.write_text(text.replace(str(system), str(changed)))
    sup = synthesize_supervisors(load_scenario(on))
    hit = simulate(load_scenario(off), supervisors=sup).summary
    assert hit["collisions"] > 0  # the ablation: the leader's hull meets the cube
    assert any("ugv1" in str(c) for c in hit["collision_log"]), hit["collision_log"][:5]
    res = simulate(load_scenario(on), supervisors=sup)
    s = res.summary
    assert s["collisions"] == 0, s["collision_log"][:10]
    assert s["spec_violations"] + s["monitor_violations"] + s["invariant_violations"] == 0
    assert _final_xy(res)["ugv1"][0] > 7.0  # past the first cube (x 5.7 .. 6.3)


def _case1_three(tmp: Path, extra: str = "") -> Path:
    """Case 1 as shipped (the paper's 0.55 m route) with a third UGV 1.2 m behind the
    second (as hshc.campaign adds UGVs), to 130 s; ``extra`` appended (top-level keys)."""
    root = Path(__file__).resolve().parents[1]
    text = (root / "scenarios" / "case1.yaml").read_text()
    text = text.replace("../models/field_team.yaml", str(root / "models" / "field_team.yaml"))
    text = text.replace("n_ugv: 2", "n_ugv: 3").replace("max_time: 400.0", "max_time: 130.0")
    two = "  - {instance: ugv2, start: [6.9, -5.1, 0.0]}\n"
    assert two in text
    text = text.replace(two, two + "  - {instance: ugv3, start: [5.7, -5.1, 0.0]}\n")
    f = tmp / f"case1_three{'_' + str(len(extra)) if extra else ''}.yaml"
    f.write_text(text + extra)
    return f


def test_three_ugvs_on_case1_stop_where_the_rear_keeps_clear_of_the_cube(tmp_path):
    """Three UGVs on case 1 with the paper's route: with the head's place at the route's
    end, the rear place lies 2 m back, beside the cube at (6.1, -2.45); ugv3 rested
    there in Safety, which has no exit but free space, and the run ended at max_time.
    The ablation (``map: {stop_clearance: 0}``) shows it.  With the stop moved on past
    the end (the route extended along its end's tangent) until every place keeps
    ``stop_clearance``, the three finish."""
    on = load_scenario(_case1_three(tmp_path))
    sup = synthesize_supervisors(on)
    off = simulate(
        load_scenario(_case1_three(tmp_path, "map: {stop_clearance: 0}\n")), supervisors=sup
    )
    s = off.summary
    assert not s["mission_complete"] and s["final_modes"]["ugv3"] == "B3", s["final_modes"]
    assert s["planning"]["stop_shift_m"] == 0.0
    res = simulate(on, supervisors=sup)
    s = res.summary
    assert s["mission_complete"], (s["end_reason"], s["final_modes"])
    assert s["planning"]["stop_keeps_clearance"] and 0.0 < s["planning"]["stop_shift_m"] < 3.6
    assert s["collisions"] == 0, s["collision_log"][:10]
    assert s["spec_violations"] + s["monitor_violations"] + s["invariant_violations"] == 0
    cube = (6.1, -2.45)
    assert min(math.dist(p, cube) for p in _final_xy(res).values()) > 1.3 + 0.3
