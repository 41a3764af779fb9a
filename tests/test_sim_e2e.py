"""End-to-end runs of the four paper cases (Sec. 5.2) in PyBullet, asserted on the outputs.

Each case runs once per module (whole mission, about 80-110 s simulated, a few seconds
wall each); the expected behaviour of Sec. 5.2 is checked on the trace, the summary and
the written files.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.sim.outputs.files import (  # noqa: E402
    TELEMETRY_COLUMNS,
    summary_json,
    telemetry_csv,
    trace_csv,
    write_outputs,
)
from hshc.sim.runner import simulate, synthesize_supervisors  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = ("case1", "case2", "case3", "case4")
WITH_OBSTACLES = {"case1": True, "case2": False, "case3": True, "case4": False}


@pytest.fixture(scope="module")
def supervisors():
    return synthesize_supervisors(load_scenario(ROOT / "scenarios" / "case1.yaml"))


@pytest.fixture(scope="module")
def runs(supervisors):
    return {
        c: simulate(load_scenario(ROOT / "scenarios" / f"{c}.yaml"), supervisors=supervisors)
        for c in CASES
    }


def _modes(res, robot):
    """Initial mode, then the mode after each event, consecutive repeats merged."""
    seq = [res.initial_modes[robot]]
    for _t, r, s, _e in res.trace:
        if r == robot and s != seq[-1]:
            seq.append(s)
    return seq


@pytest.mark.parametrize("case", CASES)
def test_mission_completes_safely_and_legally(runs, case):
    s = runs[case].summary
    assert s["mission_complete"] is True
    assert s["collisions"] == 0
    assert s["monitor_violations"] == 0
    assert s["spec_violations"] == 0 and s["spec_violation_log"] == []
    # the hybrid model is true of its execution: every sample satisfies its mode's invariant
    assert s["invariant_violations"] == 0 and s["invariant_samples_violated"] == 0
    assert s["final_modes"] == {"uav": "A1", "ugv1": "B1", "ugv2": "B1"}
    assert s["min_robot_robot_distance_m"] > 0.1
    assert s["min_robot_obstacle_distance_m"] > 0.1


@pytest.mark.parametrize("case", CASES)
def test_uav_goes_idle_arming_hovering_flying_and_back(runs, case):
    # Sec. 5.2.1: A1 -> A2 -> A3 -> A4 -> ... -> A3 -> A2 -> A1; it flies over the obstacles
    assert _modes(runs[case], "uav") == ["A1", "A2", "A3", "A4", "A3", "A2", "A1"]


@pytest.mark.parametrize("case", CASES)
def test_ugvs_enter_safety_only_with_obstacles(runs, case):
    res = runs[case]
    for ugv in ("ugv1", "ugv2"):
        seq = _modes(res, ugv)
        if WITH_OBSTACLES[case]:
            assert res.summary["mode_entries"][ugv]["B3"] >= 1
            # every visit to B3 is left again, back to navigation (Sec. 5.2.2)
            for i, m in enumerate(seq):
                if m == "B3":
                    assert seq[i + 1] == "B2"
        else:
            assert "B3" not in seq and "B3" not in res.summary["mode_entries"][ugv]
        assert seq[:3] == ["B1", "B2", "B4"] and seq[-1] == "B1"


@pytest.mark.parametrize("case", CASES)
def test_formation_is_selected_after_the_network_connects(runs, case):
    for ugv in ("ugv1", "ugv2"):
        ev = [e for _t, r, _s, e in runs[case].trace if r == ugv]
        assert ev.index("network_connected") < ev.index("keep_formation")
        assert ev.index("start_mission") > ev.index("receive_mission")
    trace = runs[case].trace
    uav_finish = next(
        k for k, (_t, r, _s, e) in enumerate(trace) if r == "uav" and e == "finish_mission"
    )
    starts = [k for k, (_t, r, _s, e) in enumerate(trace) if r != "uav" and e == "start_mission"]
    assert min(starts) > uav_finish  # the UGVs start on the UAV's finished map


@pytest.mark.parametrize("case", ["case2", "case4"])
def test_the_formation_keeps_the_band(runs, case):
    """Sec. 5.2.3: >= 95 % of the formation time in 0.9-1.1 m, reported over all driving
    time too (the join after network_connected included)."""
    f = runs[case].summary["formation"]
    assert f["band_m"] == [0.9, 1.1]
    assert f["samples"] > 1500 and f["fraction_in_band"] >= 0.95
    assert f["all_driving"]["samples"] >= f["samples"]
    assert f["all_driving"]["fraction_in_band"] >= 0.9


def _pairs(res, t_from: float):
    """(centre velocity direction, ugv1 - ugv2) of the robots at every telemetry time
    after ``t_from`` at which both ran the formation term."""
    rows: dict[float, dict] = {}
    for row in res.telemetry:
        rows.setdefault(row[0], {})[row[1]] = row
    ts = sorted(rows)
    terms1, terms2 = res.terms["ugv1"], res.terms["ugv2"]
    out = []
    for k in range(1, len(ts)):
        a, b, pa, pb = (
            rows[ts[k]]["ugv1"],
            rows[ts[k]]["ugv2"],
            rows[ts[k - 1]]["ugv1"],
            rows[ts[k - 1]]["ugv2"],
        )
        if ts[k] < t_from or "u_formation" not in terms1[k] or "u_formation" not in terms2[k]:
            continue
        move = np.array([a[2] + b[2] - pa[2] - pb[2], a[3] + b[3] - pa[3] - pb[3]])
        if np.linalg.norm(move) > 1e-4:
            out.append((move / np.linalg.norm(move), np.array([a[2] - b[2], a[3] - b[3]])))
    return out


def test_the_shape_is_the_scenarios_column_or_line_abreast(runs):
    """case 2 drives its circle in a column (ugv1 ahead), case 4 its lane in a line
    abreast (ugv1 on the left): the bearing of the pair to the formation's motion."""
    joined = {
        c: next(t for t, r, _s, e in runs[c].trace if r == "ugv2" and e == "keep_formation")
        for c in ("case2", "case4")
    }
    for case, want in (("case2", "column"), ("case4", "line_abreast")):
        assert runs[case].summary["planning"]["formation_shape"] == want
        pairs = _pairs(runs[case], joined[case] + 8.0)
        assert len(pairs) > 500
        along = np.array([float(m @ off) for m, off in pairs])
        left = np.array([float(m[0] * off[1] - m[1] * off[0]) for m, off in pairs])
        # the shape term turns the pair at k_b sin(angle); it lags the turns of the route
        # (the circle, 0.11 rad/s, and its corners between waypoints) by a few degrees
        if want == "column":
            assert np.quantile(along, 0.05) > 0.9 and np.median(np.abs(left)) < 0.1
        else:
            assert np.quantile(left, 0.05) > 0.9 and np.median(np.abs(along)) < 0.1


def test_without_the_formation_term_the_band_is_lost(runs, supervisors, monkeypatch):
    """The ablation: the supervisors still select u_formation, the term adds nothing.
    The UGVs share one target and track it with their formation's centre, so nothing
    else spaces them: the pair stays where it joined, outside the band."""
    from hshc.sim.robots.agents import UnicycleTeam

    monkeypatch.setattr(UnicycleTeam, "ablate", frozenset({"u_formation"}))
    off = simulate(load_scenario(ROOT / "scenarios" / "case4.yaml"), supervisors=supervisors)
    f_on, f_off = runs["case4"].summary["formation"], off.summary["formation"]
    assert off.summary["mission_complete"] is True and f_off["samples"] > 1500
    assert f_off["fraction_in_band"] < 0.2 < 0.95 <= f_on["fraction_in_band"]
    assert f_off["all_driving"]["fraction_in_band"] < 0.2


def test_outputs_have_the_documented_columns(runs, tmp_path):
    res = runs["case4"]
    written = write_outputs(res, tmp_path / "out")
    names = sorted(p.name for p in written)
    assert names == [
        "comm.png",
        "events.png",
        "map.png",
        "relative_distance.png",
        "states.png",
        "summary.json",
        "telemetry.csv",
        "trace.csv",
        "trajectories.png",
        "uav.png",
        "ugv.png",
    ]
    rows = list(csv.reader(io.StringIO((tmp_path / "out" / "trace.csv").read_text())))
    assert rows[0] == ["time", "robot", "state", "event"]
    assert len(rows) - 1 == len(res.trace) == res.summary["events_total"]
    assert rows[1] == ["0.00", "uav", "A2", "arm"]
    tel = list(csv.reader(io.StringIO((tmp_path / "out" / "telemetry.csv").read_text())))
    assert tuple(tel[0]) == TELEMETRY_COLUMNS
    times = sorted({float(r[0]) for r in tel[1:]})
    assert times[1] - times[0] == pytest.approx(0.02)  # 50 Hz
    assert len(tel) - 1 == 3 * len(times)
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    for key in (
        "sim_time_s",
        "wall_time_s",
        "collisions",
        "monitor_violations",
        "mission_complete",
        "events",
        "time_in_mode_s",
        "min_robot_robot_distance_m",
        "min_robot_obstacle_distance_m",
        "formation",
        "map",
        "network",
    ):
        assert key in s
    assert isinstance(s["collisions"], int) and isinstance(s["monitor_violations"], int)
    assert sum(s["time_in_mode_s"]["uav"].values()) == pytest.approx(s["sim_time_s"])


@pytest.mark.parametrize("case", CASES)
def test_the_paper_cases_keep_their_golden_traces(runs, case):
    """Issue 23: the loop's redesign (robots and missions as data) left every event of
    the four cases where it was (trace.csv of ad69c82, before the redesign); rewritten
    since when a VP outside the formation began to track its own place in it instead of
    the group's target (docs/control.md, "Tracking term"), when the UGV's chassis was
    shortened to lie within d_min / 2 of its VP (docs/simulation.md, "UGV"), when (case 1)
    a replan began to keep the stretch of route behind the target, and when a column's
    target began to stop with the head's place at the route's end (cases 1 to 3 finish
    1.2 s earlier): the same events, at slightly different times (the sequence of each
    case unchanged)."""
    golden = (ROOT / "tests" / "golden" / "sim" / f"{case}.trace.csv").read_text()
    assert trace_csv(runs[case]) == golden


def test_a_run_is_deterministic(runs, supervisors):
    again = simulate(load_scenario(ROOT / "scenarios" / "case4.yaml"), supervisors=supervisors)
    first = runs["case4"]
    assert trace_csv(again) == trace_csv(first)
    assert telemetry_csv(again) == telemetry_csv(first)
    a, b = json.loads(summary_json(again)), json.loads(summary_json(first))
    for k in ("wall_time_s", "real_time_factor"):
        a.pop(k), b.pop(k)
    assert a == b


def test_monitor_counts_an_injected_illegal_event(supervisors):
    scn = load_scenario(ROOT / "scenarios" / "case4.yaml")
    # a UGV starting before the UAV's map exists violates S_B1 (and S_B3, no mission yet)
    res = simulate(
        scn, supervisors=supervisors, max_time=2.0, inject=[(1.0, "ugv1", "start_mission")]
    )
    assert res.summary["monitor_violations"] == 1
    assert res.summary["monitor_log"][0]["event"] == "ugv1.start_mission"
    assert "S_B1" in res.summary["monitor_log"][0]["rejected_by"]


def _app():
    from hshc.cli import app

    return app


def test_cli_bad_scenario_exits_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: scenario\nname: x\nsystem: 3\n")
    out = tmp_path / "out"
    r = CliRunner().invoke(_app(), ["simulate", str(bad), "--out", str(out)])
    assert r.exit_code == 2
    assert "bad.yaml:3:9: system: expected a string, got 3" in r.output
    assert "Traceback" not in r.output
    assert not out.exists()


def test_cli_short_run_with_supervisors_from_hshc_synth(tmp_path):
    from hshc.synthesis import write_files

    scn = load_scenario(ROOT / "scenarios" / "case2.yaml")
    from hshc.synthesis import SpecInput, modular, output_files

    s = scn.system
    res = modular(s.name, s.components, [SpecInput(x.name, x.automaton) for x in s.specs])
    write_files(tmp_path / "sup", output_files(res, "field_team"))
    out = tmp_path / "out"
    r = CliRunner().invoke(
        _app(),
        [
            "simulate",
            str(ROOT / "scenarios" / "case2.yaml"),
            "--out",
            str(out),
            "--supervisors",
            str(tmp_path / "sup"),
            "--max-time",
            "4",
            "--no-plots",
            "--seed",
            "7",
        ],
    )
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == [
        ".hshc-manifest.json",
        "summary.json",
        "telemetry.csv",
        "trace.csv",
    ]
    s = json.loads((out / "summary.json").read_text())
    assert s["sim_time_s"] == pytest.approx(4.0) and s["monitor_violations"] == 0
    assert s["seed"] == 7


def test_missing_pybullet_gives_the_install_hint(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['pybullet'] = None\n"
        "from hshc.cli import app\n"
        f"app(['simulate', {str(ROOT / 'scenarios' / 'case1.yaml')!r}, '--out', "
        f"{str(tmp_path / 'out')!r}])\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 2
    assert "pip install 'hshc[sim]'" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_the_seed_drives_the_sensor_noise_not_the_behaviour(supervisors):
    scn = load_scenario(ROOT / "scenarios" / "case3.yaml")
    # the noise shifts event times by a tick or so: the run ends where no event is near
    a = simulate(scn, supervisors=supervisors, max_time=65.0, seed=3)
    b = simulate(scn, supervisors=supervisors, max_time=65.0, seed=11)
    assert telemetry_csv(a) != telemetry_csv(b)
    assert [(r, e) for _t, r, _s, e in a.trace] == [(r, e) for _t, r, _s, e in b.trace]
    assert a.summary["seed"] == 3 and b.summary["seed"] == 11


def test_cli_gif_and_bad_supervisor_folder(tmp_path):
    case = str(ROOT / "scenarios" / "case4.yaml")
    r = CliRunner().invoke(
        _app(),
        ["simulate", case, "--out", str(tmp_path / "bad"), "--supervisors", str(tmp_path / "none")],
    )
    assert r.exit_code == 2 and "no supervisor files S_*.yaml here" in r.output
    assert not (tmp_path / "bad").exists()
    r = CliRunner().invoke(
        _app(),
        [
            "simulate",
            case,
            "--out",
            str(tmp_path / "gif"),
            "--gif",
            "--max-time",
            "2",
            "--no-plots",
        ],
    )
    assert r.exit_code == 0, r.output
    import imageio.v3 as iio

    frames = iio.imread(tmp_path / "gif" / "animation.gif", index=None)
    assert frames.shape == (10, 480, 640, 3)  # 5 frames per simulated second


def test_plot_helpers_draw_the_same_bytes_and_survive_a_dead_helper(runs, tmp_path):
    """PlotWorkers' PNGs equal in-process drawing; a helper that died is replaced by
    drawing in process, so no plot is lost."""
    from hshc.sim.outputs.files import PlotWorkers

    res = runs["case2"]
    here = write_outputs(res, tmp_path / "here")
    with PlotWorkers() as pool:
        assert pool.alive() == 2
        there = write_outputs(res, tmp_path / "there", workers=pool)
        pool._helpers[1][0].kill()
        pool._helpers[1][0].join()
        again = write_outputs(res, tmp_path / "again", workers=pool)
    assert [p.name for p in here] == [p.name for p in there] == [p.name for p in again]
    for a, b, c in zip(here, there, again, strict=True):
        assert a.read_bytes() == b.read_bytes() == c.read_bytes(), a.name


@pytest.mark.skipif(
    __import__("shutil").which("xvfb-run") is None,
    reason="needs xvfb-run (apt install xvfb) for a virtual display",
)
def test_gui_run_on_a_virtual_display_matches_headless(tmp_path):
    """--gui opens PyBullet's window (here on Xvfb) and changes nothing in the results."""
    import subprocess
    import sys

    scn = str(ROOT / "scenarios" / "case4.yaml")
    base = [sys.executable, "-m", "hshc.cli", "simulate", scn, "--max-time", "3", "--no-plots"]
    subprocess.run(
        [
            "xvfb-run",
            "-a",
            "-s",
            "-screen 0 1024x768x24",
            *base,
            "--out",
            str(tmp_path / "gui"),
            "--gui",
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    subprocess.run(
        [*base, "--out", str(tmp_path / "headless")], check=True, capture_output=True, timeout=120
    )
    for name in ("trace.csv", "telemetry.csv"):
        assert (tmp_path / "gui" / name).read_bytes() == (tmp_path / "headless" / name).read_bytes()
    gui = json.loads((tmp_path / "gui" / "summary.json").read_text())
    assert gui["sim_time_s"] == 3.0
    assert gui["wall_time_s"] >= 3.0  # paced to real time so the window can be watched


@pytest.mark.parametrize("case", CASES)
def test_summary_reports_invariant_checks(runs, case):
    """Only modes the robot was in are sampled; the survey (A4) and
    navigation (B2) invariants hold throughout; the total is the sum."""
    s = runs[case].summary
    inv = s["invariants"]
    assert set(inv) == {"uav", "ugv1", "ugv2"}
    for robot, modes in inv.items():
        assert set(modes) <= set(s["time_in_mode_s"][robot])
        for rec in modes.values():
            assert 0 <= rec["violated"] <= rec["samples"]
            assert (rec["first_violation_s"] is None) == (rec["violated"] == 0)
    assert inv["uav"]["A4"]["violated"] == 0
    assert all(inv[u]["B2"]["violated"] == 0 for u in ("ugv1", "ugv2"))
    assert s["invariant_samples_violated"] == sum(
        r["violated"] for m in inv.values() for r in m.values()
    )


@pytest.mark.parametrize("case", CASES)
def test_the_map_the_ugvs_start_with_covers_the_cubes(runs, case):
    """Point 2 of issue 15: >= 90 % of the cubes' footprint cells are in the map the UGVs
    hold when their route is planned (the UAV's fan); with their own lidars it only grows.
    Every occupied cell is near a real obstacle: teammates' bodies are never mapped."""
    res = runs[case]
    m = res.summary["map"]
    if not WITH_OBSTACLES[case]:
        assert m["footprint_cells"] == 0 and m["mapped_fraction_at_ugv_start"] is None
        return
    assert m["footprint_cells"] == len(res.footprint) > 100
    assert m["mapped_fraction_at_ugv_start"] >= 0.9
    assert m["mapped_fraction_end_ugvs"] >= m["mapped_fraction_at_ugv_start"]
    o = res.obstacles
    centres, radii = o.ground_discs()
    centres = np.vstack([centres, o.canopies[:, :2]])
    radii = np.concatenate([radii, np.full(len(o.canopies), o.canopy_radius)])
    cells = np.argwhere(res.map_occupied)
    xy = np.asarray(res.map_origin) + (cells + 0.5) * res.map_resolution
    gap = np.min(np.linalg.norm(xy[:, None, :] - centres[None], axis=2) - radii[None], axis=1)
    assert gap.max() < 0.2  # within a cell diagonal (plus noise) of an obstacle's surface


@pytest.mark.parametrize("case", CASES)
def test_the_radio_never_binds_in_the_paper_cases(runs, case):
    """At 12 m the team stays one network while the UGVs drive: beta12 never fires."""
    ev = runs[case].summary["network"]["events"]
    assert all(
        ev[u]["network_disconnected"] == 0 and ev[u]["network_connected"] >= 1
        for u in ("ugv1", "ugv2")
    )
