"""Any team, any mission (issue 23): robots and missions are data of the scenario.

The scenarios here are teams the code has no name for: two UAVs splitting the survey
and two UGV groups with their own lanes, one UAV with one UGV, one UGV alone on a given
map, and the paper's team with two sensor stations (a third body kind) whose events the
supervisors decide on.  Each runs its whole mission; the checks read the trace and the
summary.  The ``uav:`` / ``ugvs:`` sugar is checked against the same scenario written
with ``robots:`` / ``missions:`` (identical traces).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.model import ModelError  # noqa: E402
from hshc.sim.runner import simulate  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NEW = ("two_groups", "uav_ugv", "ugv_alone", "sensors")


@pytest.fixture(scope="module")
def runs():
    return {n: simulate(load_scenario(ROOT / "scenarios" / f"{n}.yaml")) for n in NEW}


@pytest.mark.parametrize("name", NEW)
def test_a_new_team_completes_its_mission_safely(runs, name):
    s = runs[name].summary
    assert s["mission_complete"], s["end_reason"]
    assert s["collisions"] == 0, s["collision_log"]
    assert s["spec_violations"] == 0, s["spec_violation_log"]
    assert s["monitor_violations"] == 0, s["monitor_log"]
    assert s["invariant_violations"] == 0, s["invariant_violation_log"]


def _last_pose(res, robot):
    rows = [r for r in res.telemetry if r[1] == robot]
    return rows[-1][2], rows[-1][3]


def test_two_groups_drive_their_own_lanes_to_their_own_targets(runs):
    res = runs["two_groups"]
    groups = res.summary["groups"]
    assert [g["robots"] for g in groups] == [["ugva1", "ugva2"], ["ugvb1", "ugvb2", "ugvb3"]]
    scn = load_scenario(ROOT / "scenarios" / "two_groups.yaml")
    for g, m in zip(groups, scn.team.missions[1:], strict=True):
        end = m.path.end
        # the group's formation centre ends at its own lane's target
        cx = sum(_last_pose(res, n)[0] for n in g["robots"]) / len(g["robots"])
        cy = sum(_last_pose(res, n)[1] for n in g["robots"]) / len(g["robots"])
        assert math.hypot(cx - end[0], cy - end[1]) < 1.5, (g["robots"], cx, cy)


def test_two_uavs_survey_their_own_halves(runs):
    res = runs["two_groups"]
    for name, south in (("uav1", True), ("uav2", False)):
        route = res.routes[name]
        ys = route[1:-1, 1]  # the survey lines, without home and hold point
        assert (ys < 0).all() if south else (ys > 0).all(), (name, ys)
        # and it flew them: its track reaches both ends of its strip in x
        xs = [r[2] for r in res.telemetry if r[1] == name]
        assert min(xs) < 1.0 and max(xs) > 21.0


def test_a_station_takes_part_in_the_supervisors_decisions(runs):
    res = runs["sensors"]
    ev = [(t, r, e) for t, r, _s, e in res.trace]
    upload = min(t for t, r, e in ev if r.startswith("sensor") and e == "upload")
    starts = [t for t, r, e in ev if r.startswith("ugv") and e == "start_mission"]
    finish = min(t for t, r, e in ev if r.startswith("ugv") and e == "finish_mission")
    assert starts and min(starts) >= upload  # S_C1: the UGVs wait for fresh data
    sampling = [t for t, r, e in ev if r.startswith("sensor") and e == "start_sampling"]
    # S_C2: no sampling while a UGV is on the road, though the stations ask at 64 s
    assert not [t for t in sampling if min(starts) <= t < finish]
    assert len(sampling) >= 4  # they sampled before and after the UGVs' mission
    assert res.kinds["sensor1"] == "station"


def test_without_supervisors_the_stations_break_their_specifications():
    """The ablation: the same team with every controllable event enabled."""
    scn = load_scenario(ROOT / "scenarios" / "sensors.yaml")
    res = simulate(scn, supervision=False, max_time=80.0)
    broken = {d["spec"] for d in res.summary["spec_violation_log"]}
    assert {"H_C1", "H_C2"} & broken, broken


def test_a_ugv_alone_plans_on_the_given_map_from_the_start(runs):
    s = runs["ugv_alone"].summary
    assert s["map"]["mapped_fraction_at_ugv_start"] == 1.0
    assert runs["ugv_alone"].kinds == {"ugv1": "ugv"}


def _robots_form(tmp_path: Path) -> Path:
    """case1.yaml written with robots: and missions: instead of uav: and ugvs:."""
    text = (ROOT / "scenarios" / "case1.yaml").read_text()
    head = text[: text.index("uav:\n")].replace("system: ../", f"system: {ROOT}/")
    body = """robots:
  - {instance: uav, start: [4.0, -4.0, 0.0]}
  - {instance: ugv1, start: [8.6, -4.0, 0.0]}
  - {instance: ugv2, start: [6.9, -5.1, 0.0]}
missions:
  - {kind: survey, robots: [uav], spacing: 5.0, speed: 2.0, hold: [[9.0, 0.0]]}
  - kind: path
    robots: [ugv1, ugv2]
    path: {kind: circle, center: [9.0, 0.0], radius: 3.5, start_deg: -90.0, direction: ccw}
    speed: 0.4
mission: {max_time: 400.0}
"""
    p = tmp_path / "case1_robots.yaml"
    p.write_text(head + body)
    return p


def test_the_uav_ugvs_sugar_is_the_robots_and_missions_it_stands_for(tmp_path):
    sugar = load_scenario(ROOT / "scenarios" / "case1.yaml")
    plain = load_scenario(_robots_form(tmp_path))
    assert sugar.team.robots == plain.team.robots
    assert sugar.team.missions == plain.team.missions
    a, b = simulate(sugar, max_time=50.0), simulate(plain, max_time=50.0)
    assert a.trace == b.trace and a.telemetry == b.telemetry


def _bad(tmp_path: Path, robots: str, missions: str) -> list[str]:
    text = (ROOT / "scenarios" / "case1.yaml").read_text()
    head = text[: text.index("uav:\n")].replace("system: ../", f"system: {ROOT}/")
    p = tmp_path / "bad.yaml"
    p.write_text(head + robots + missions)
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    return [str(d) for d in e.value.diagnostics]


ROBOTS = """robots:
  - {instance: uav, start: [4.0, -4.0, 0.0]}
  - {instance: ugv1, start: [8.6, -4.0, 0.0]}
  - {instance: ugv2, start: [6.9, -5.1, 0.0]}
"""
SURVEY = "  - {kind: survey, robots: [uav]}\n"
PATH = (
    "  - {kind: path, robots: [ugv1, ugv2], path: {kind: straight, start: [3, 0], end: [9, 0]}}\n"
)


def test_a_body_the_model_cannot_drive_is_a_located_error(tmp_path):
    robots = ROBOTS.replace("{instance: ugv1,", "{instance: ugv1, body: quadrotor,")
    errs = _bad(tmp_path, robots, "missions:\n" + SURVEY + PATH)
    assert any(
        "bad.yaml:" in e
        and "robot 'ugv1' has a quadrotor body, but its model's controllers drive a unicycle body"
        in e
        for e in errs
    ), errs
    assert not any("ugv.yaml" in e for e in errs), errs  # said once, not per mode


def test_a_mission_its_body_cannot_do_and_a_robot_in_two_missions(tmp_path):
    errs = _bad(
        tmp_path,
        ROBOTS,
        "missions:\n" + SURVEY + PATH + "  - {kind: survey, robots: [ugv1]}\n",
    )
    assert any("robot 'ugv1' already takes part in mission 1" in e for e in errs), errs
    assert any("robot 'ugv1' (a unicycle body) cannot fly or drive a 'survey'" in e for e in errs)


def test_a_robot_without_a_mission_or_an_instance_without_a_robot(tmp_path):
    errs = _bad(tmp_path, ROBOTS, "missions:\n" + SURVEY)
    assert any("robot 'ugv1' has no mission" in e for e in errs), errs
    few = "\n".join(ROBOTS.splitlines()[:3]) + "\n"
    errs = _bad(tmp_path, few, "missions:\n" + SURVEY + PATH)
    assert any("no start pose for instance(s) ugv2" in e for e in errs), errs
    assert any("path mission: no robot 'ugv2'" in e for e in errs), errs


def test_robots_and_the_sugar_exclude_each_other(tmp_path):
    errs = _bad(
        tmp_path,
        ROBOTS + "uav: {start: [4.0, -4.0, 0.0]}\n",
        "missions:\n" + SURVEY + PATH,
    )
    assert any("'uav' is sugar for 'robots:'; give one or the other" in e for e in errs), errs
    errs = _bad(tmp_path, ROBOTS, "")
    assert any("'robots:' needs 'missions:'" in e for e in errs), errs


def _held_up(system: str | None):
    """scenarios/pol3_held_up.yaml, under its own system or under ``system``."""
    f = ROOT / "scenarios" / "pol3_held_up.yaml"
    if system is None:
        return simulate(load_scenario(f))
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        g = Path(d) / "held_up.yaml"
        g.write_text(
            f.read_text().replace(
                "system: ../models/field_team_pol3.yaml", f"system: {ROOT / 'models' / system}"
            )
        )
        return simulate(load_scenario(g, project=ROOT))


def _times(res, robot: str, event: str) -> list[float]:
    return [t for t, r, _s, e in res.trace if r == robot and e == event]


def test_the_uav_hovers_until_the_last_ugv_has_finished():
    """issue 25, item 3: POL3 counted.  ugv2 is held up (a lane three times as long, a
    cube on it); the UAV lands only after ugv2's finish_mission and hovers until then."""
    res = _held_up(None)
    s = res.summary
    assert s["mission_complete"] and s["spec_violations"] == s["monitor_violations"] == 0
    f1, f2 = _times(res, "ugv1", "finish_mission"), _times(res, "ugv2", "finish_mission")
    (land,) = _times(res, "uav", "land")
    assert len(f1) == len(f2) == 1 and f1[0] + 10.0 < f2[0] < land
    assert s["mode_entries"]["ugv2"].get("B3", 0) >= 1  # held up in avoidance
    # between the first finish and the landing the UAV fires nothing: it hovers
    assert not [e for t, r, _s, e in res.trace if r == "uav" and f1[0] < t < land]
    up = [r for r in res.telemetry if r[1] == "uav" and f1[0] < r[0] < land]
    assert up and all(r[4] > 0.5 for r in up)  # z: in the air all the while


def test_without_the_count_the_uav_lands_after_the_first_ugv():
    """The same run under models/field_team.yaml (H_A3 cannot count): the UAV lands
    right after ugv1 finishes, while ugv2 still drives: the bug the count fixes."""
    res = _held_up("field_team.yaml")
    f1, f2 = _times(res, "ugv1", "finish_mission"), _times(res, "ugv2", "finish_mission")
    (land,) = _times(res, "uav", "land")
    assert f1[0] < land < (f2[0] if f2 else math.inf)


def test_a_run_that_does_not_complete_says_who_is_left_where(tmp_path):
    """issue 26, item 4 (in part): summary.json's ``unfinished`` names each robot that
    ended in a mode its model does not mark, since when and where; the command's one-line
    summary says it too.  A complete run has none."""
    import subprocess
    import sys

    case1 = ROOT / "scenarios" / "case1.yaml"
    res = simulate(load_scenario(case1), max_time=30.0)
    s = res.summary
    assert not s["mission_complete"] and s["end_reason"] == "max_time"
    # at 30 s the UAV surveys; the UGVs wait in B1, which their model marks
    (u,) = s["unfinished"]
    entered = [t for t, r, st, _e in res.trace if r == "uav" and st == u["mode"]][0]
    last = [row for row in res.telemetry if row[1] == "uav"][-1]
    assert (u["robot"], u["since_s"]) == ("uav", entered)
    assert u["at"] == [round(last[2], 3), round(last[3], 3)]
    out = tmp_path / "o"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hshc.cli",
            "simulate",
            str(case1),
            "--out",
            str(out),
            "--no-plots",
            "--max-time",
            "30",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert f"; not complete (max_time): uav in {u['mode']} since {entered:.2f} s at (" in r.stdout


def test_a_complete_run_leaves_no_one_unfinished(runs):
    assert all(runs[n].summary["unfinished"] == [] for n in NEW)
