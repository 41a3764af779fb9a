"""Faults (issue 16): scenario schema, seeded fault plans, fault subplants and safe ends."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from hshc.model import ModelError
from hshc.sim.world.faults import FaultDecl, FaultPlan

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "scenarios" / "faults_case1.yaml"


def _scenario(tmp_path: Path, faults: str, system: str = "field_team_faults.yaml") -> Path:
    text = CASE.read_text().split("faults:")[0]
    text = text.replace(
        "system: ../models/field_team_faults.yaml", f"system: {ROOT / 'models' / system}"
    )
    p = tmp_path / "s.yaml"
    p.write_text(text + faults)
    return p


def test_rate_faults_are_seeded_and_deterministic():
    f = [FaultDecl(kind="lidar_dropout", robot="all", rate=6.0, duration=0.5)]
    a = FaultPlan(f, ["uav", "ugv1"], 3, 300.0).log()
    b = FaultPlan(f, ["uav", "ugv1"], 3, 300.0).log()
    c = FaultPlan(f, ["uav", "ugv1"], 4, 300.0).log()
    assert a == b and a != c
    assert 35 < len(a) < 90  # 6 per minute over 5 minutes on two robots: about 60


def test_bad_fault_is_a_located_error(tmp_path):
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path,
        "faults:\n  - {kind: motor_stuck, robot: ugv7, at: 1.0}\n"
        "  - {kind: lidar_fail, robot: ugv1, at: 1.0}\n",
    )
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    text = str(e.value)
    assert "s.yaml:" in text and "lidar_fail" in text
    p = _scenario(tmp_path, "faults:\n  - {kind: motor_stuck, robot: ugv7, at: 1.0}\n")
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    assert "no robot 'ugv7'" in str(e.value)
    p = _scenario(tmp_path, "faults:\n  - {kind: wind_gust, robot: ugv1, at: 1.0}\n")
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    assert "does not apply" in str(e.value)


def test_fault_subplants_are_attached_and_synthesized():
    from hshc.sim.runner import synthesize_supervisors
    from hshc.sim.scenario import attached_hosts, load_scenario

    scn = load_scenario(CASE)
    assert attached_hosts(scn.system) == {"ugv1_faults": "ugv1", "ugv2_faults": "ugv2"}
    # G_A and G_B are the paper's automata; the faults are a separate component
    assert (scn.system.component("ugv1").n_states, scn.system.component("ugv1").n_transitions) == (
        4,
        13,
    )
    sups = {s.name: s for s in synthesize_supervisors(scn)}
    assert {"S_F1_1", "S_F1_2", "S_F2_1", "S_F2_2"} <= set(sups)
    assert "ugv1_faults.sensor_fault" in sups["S_F1_1"].event_set


def test_lidar_failure_fires_the_uncontrollable_event(tmp_path):
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(tmp_path, "faults:\n  - {kind: lidar_failure, robot: ugv1, at: 2.0}\n")
    res = simulate(load_scenario(p), max_time=6.0)
    fired = [(t, r, e) for t, r, _m, e in res.trace if r == "ugv1_faults"]
    assert fired == [(2.0, "ugv1_faults", "sensor_fault")]
    s = res.summary
    assert s["spec_violations"] == s["monitor_violations"] == s["invariant_violations"] == 0
    assert s["end_reason"] == "max_time" and s["mission_complete"] is False
    assert s["final_modes"]["ugv1_faults"] == "F_lidar"
    # the run's outputs hold the fault subplant's rows and draw without error
    from hshc.sim.outputs.files import write_outputs

    write_outputs(res, tmp_path / "out", plots=True)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["faults"][0]["kind"] == "lidar_failure"


def test_lost_mission_ends_stalled_in_a_safe_state(tmp_path):
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path, "faults:\n  - {kind: mission_lost, robot: all}\n", system="field_team.yaml"
    )
    scn = load_scenario(p)
    res = simulate(scn)
    s = res.summary
    assert s["mission_complete"] is False and s["end_reason"] == "stalled"
    assert s["sim_time_s"] < 30.0  # stall_time 20 s, not max_time 400 s
    assert s["final_modes"] == {"uav": "A1", "ugv1": "B1", "ugv2": "B1"}
    assert s["spec_violations"] == s["invariant_violations"] == 0


def test_permanent_lidar_failure_stops_the_team_safely(tmp_path):
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    res = simulate(load_scenario(CASE))
    s = res.summary
    assert s["mission_complete"] is False and s["end_reason"] == "stalled"
    assert s["sim_time_s"] < 200.0  # stalled (at 143.7 s), long before max_time 400 s
    assert s["spec_violations"] == s["monitor_violations"] == s["invariant_violations"] == 0
    assert s["collisions"] == 0
    assert s["min_robot_robot_distance_m"] > 0.2  # ugv2 keeps off the halted ugv1
    assert s["final_modes"]["ugv1_faults"] == "F_lidar"
    # after the failure ugv1 received no motion command (S_F1_1 disabled them)
    after = [e for t, r, _m, e in res.trace if r == "ugv1" and t > 45.0]
    assert not {"keep_mission", "keep_formation", "keep_avoiding", "start_mission"} & set(after)


def test_a_lidar_failure_that_recovers_lets_the_mission_complete(tmp_path):
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path, "faults:\n  - {kind: lidar_failure, robot: ugv1, at: 45.0, duration: 8.0}\n"
    )
    res = simulate(load_scenario(p))
    s = res.summary
    fired = [(t, e) for t, r, _m, e in res.trace if r == "ugv1_faults"]
    assert fired == [(45.0, "sensor_fault"), (53.0, "sensor_restored")]
    assert s["mission_complete"] is True and s["end_reason"] == "complete"
    assert s["spec_violations"] == s["monitor_violations"] == s["invariant_violations"] == 0


def test_a_ugv_held_at_low_wheel_speed_still_answers_a_later_command():
    """Found by the 200-run campaign: a UGV held still by its VP (tiny wheel commands) fell
    asleep in Bullet and ignored every later command; any non-zero command keeps it awake."""
    pytest.importorskip("pybullet")
    import numpy as np

    from hshc.control import DiffDriveParams
    from hshc.sim.world.bodies import DiffDrive
    from hshc.sim.world.scene import Obstacles, World

    obs = Obstacles(
        np.zeros((0, 2)), 0.15, 1.2, np.zeros((0, 3)), 0.7, np.zeros((0, 3)), np.zeros(0)
    )
    world = World(obs, 250)
    try:
        b = DiffDrive(world.client, DiffDriveParams(), (0.0, 0.0, 0.0))
        for _ in range(250 * 6):  # six seconds at a crawl: long enough to fall asleep
            b.drive(1e-4, 1e-4)
            world.step()
        x0 = b.pose()[0]
        for _ in range(250):
            b.drive(5.0, 5.0)
            world.step()
        assert b.pose()[0] - x0 > 0.1
    finally:
        world.close()


@pytest.mark.parametrize(("newtons", "breaks"), [(4.0, False), (6.0, True)])
def test_hovering_invariant_holds_under_the_documented_gust_bound(tmp_path, newtons, breaks):
    """A3 claims station keeping under a gust up to F_gust = 4 N (models/uav.yaml): within
    D_hold of the VP and slower than v_gust.  A stronger gust breaks it: the bound is real."""
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path,
        "faults:\n  - {kind: wind_gust, robot: uav, at: 60.0, "
        f"duration: 3.0, magnitude: {newtons}}}\n",
        system="field_team.yaml",
    )
    res = simulate(load_scenario(p), max_time=66.0)
    s = res.summary
    hover = [r for r in res.telemetry if r[1] == "uav" and 59.0 <= r[0] <= 66.0]
    assert {r[-1] for r in hover} == {"A3"}  # the gust hits the hovering UAV
    assert max(math.hypot(*r[5:8]) for r in hover) > 0.15  # it does push the UAV
    log = s["invariant_violation_log"]
    assert bool(log) is breaks
    assert all(v["robot"] == "uav" and v["mode"] == "A3" for v in log)


@pytest.mark.parametrize("at", [92.33, 94.28])
def test_the_team_keeps_off_a_ugv_whose_wheels_stuck(tmp_path, at):
    """Found by the 200-run campaign.  At 92.33 s ugv2 drove into ugv1 while and after
    ugv1's wheels were stuck (12 contacts): a halted teammate, and one nearer than
    TEAMMATE_NEAR, is now an obstacle to the lidar, whose nearest point is the edge of its
    disc.  At 94.28 s ugv1's VP ran 1.4 m ahead of the stuck body, which then cut the
    corner of a cube (and B3 counted the stuck body as a breach): a stalled UGV now holds
    its VP, and B3 claims motion of a working drive only."""
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path,
        f"faults:\n  - {{kind: motor_stuck, robot: ugv1, at: {at}, duration: 5.0}}\n",
        system="field_team.yaml",
    )
    s = simulate(load_scenario(p), max_time=at + 14.0).summary
    assert s["collisions"] == 0
    assert s["min_robot_robot_distance_m"] > 0.2
    assert s["invariant_violations"] == 0


def test_a_gust_during_the_landing_does_not_tip_the_uav_onto_a_corner(tmp_path):
    """Found by the 200-run campaign: a UAV leaning into a 3 N gust touched down on one
    corner, 'on the ground at rest' for a sample (clear_mission fired), then fell flat
    with its motors off (an A1 breach).  Below LAND_LEVEL_H the descent stays level."""
    pytest.importorskip("pybullet")
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    p = _scenario(
        tmp_path,
        "faults:\n  - {kind: wind_gust, robot: uav, at: 106.5, duration: 3.0, magnitude: 3.0}\n",
        system="field_team.yaml",
    )
    res = simulate(load_scenario(p), max_time=112.0)
    assert ("uav", "land") in {(r, e) for t, r, _m, e in res.trace if t < 106.5}
    assert res.summary["final_modes"]["uav"] == "A1"
    assert res.summary["invariant_violations"] == 0


def test_a_shorter_run_has_the_same_faults_up_to_its_end():
    """hshc simulate --max-time T reproduces the first T s of a campaign run: each onset
    is drawn with its direction, per fault and robot."""
    f = [
        FaultDecl(kind="wind_gust", robot="uav", rate=2.0, duration=3.0, magnitude=3.0),
        FaultDecl(kind="odometry_drift", robot="all", rate=1.0, duration=5.0, magnitude=0.01),
    ]
    full = FaultPlan(f, ["uav", "ugv1", "ugv2"], 5, 400.0).windows
    short = FaultPlan(f, ["uav", "ugv1", "ugv2"], 5, 120.0).windows
    assert short == [w for w in full if w.start < 120.0] and len(short) < len(full)
