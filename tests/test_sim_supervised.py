"""The supervisors drive the robots (issue 10): the runtime is the YAML hybrid model under
its supervisors and nothing else.

* no name of the paper's modes or events in ``hshc/sim`` or ``hshc/control``, and a team
  whose modes and events are all renamed runs the same trace up to the renaming;
* ablations: without supervisors the specification monitor reports violations on case 1,
  with them none; for each of the six supervisors a seeded random-executive run violates
  its specification when that supervisor alone is dropped, and the same run with all six
  does not;
* controllable events are control inputs: a spec that disables keep_formation leaves the
  formation term off, and Navigation and Safety run different terms.
"""

from __future__ import annotations

import ast
import json
import re
import shutil
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

from hshc.model import load_model  # noqa: E402
from hshc.sim import runner as sim_runner  # noqa: E402
from hshc.sim.loop.generator import RandomExecutive  # noqa: E402
from hshc.sim.runner import simulate, synthesize_supervisors  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _paper_names() -> set[str]:
    names: set[str] = set()
    for f in ("uav.yaml", "ugv.yaml"):
        m = load_model(ROOT / "models" / f)
        names |= {s.name for s in m.file.states} | {e.name for e in m.file.events}
    return names


def _code_strings(folder: Path):
    """Every string constant of the code in ``folder`` that is not a docstring."""
    for path in sorted(folder.glob("*.py")):
        tree = ast.parse(path.read_text())
        docs = {
            id(n.body[0].value)
            for n in ast.walk(tree)
            if isinstance(n, ast.Module | ast.ClassDef | ast.FunctionDef)
            and n.body
            and isinstance(n.body[0], ast.Expr)
            and isinstance(n.body[0].value, ast.Constant)
        }
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and id(node) not in docs
            ):
                yield path, node.lineno, node.value


@pytest.mark.parametrize("layer", ["sim", "control"])
def test_no_mode_or_event_of_the_paper_is_named_in_the_runtime_code(layer):
    paper = _paper_names()
    assert {"A4", "B3", "keep_formation", "take_off", "clear_mission"} <= paper
    words = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
    bad = [
        (p.name, line, s)
        for p, line, s in _code_strings(ROOT / "hshc" / layer)
        if paper & set(words.findall(s))
    ]
    assert bad == []


# ----------------------------------------------------------------------------- renaming
MODES = {
    "A1": "Grounded",
    "A2": "Ready",
    "A3": "Station",
    "A4": "Cruise",
    "A5": "Evade",
    "B1": "Parked",
    "B2": "Roam",
    "B3": "Guard",
    "B4": "Convoy",
}
EVENTS = {
    "take_off": "lift_off",
    "keep_formation": "hold_shape",
    "detect_obstacle": "see_obstacle",
    "finish_mission": "mission_done",
    "keep_mission": "follow_route",
    "network_connected": "link_up",
}


def _renamed_tree(tmp: Path) -> Path:
    for d in ("models", "specs", "scenarios"):
        shutil.copytree(ROOT / d, tmp / d)
    (tmp / ".hshc-project").write_text("")  # the top of the copied project
    table = {**MODES, **EVENTS}
    pat = re.compile(r"\b(" + "|".join(map(re.escape, table)) + r")\b")
    for f in tmp.rglob("*.yaml"):
        f.write_text(pat.sub(lambda m: table[m.group(1)], f.read_text()))
    return tmp / "scenarios" / "case1.yaml"


def test_a_renamed_team_runs_the_same_trace_up_to_the_renaming(tmp_path):
    back = {v: k for k, v in {**MODES, **EVENTS}.items()}
    renamed = load_scenario(_renamed_tree(tmp_path))
    assert "Convoy" in renamed.system.hybrid["ugv1"].flows  # the models really changed
    a = simulate(load_scenario(ROOT / "scenarios" / "case1.yaml"), max_time=60.0)
    b = simulate(renamed, max_time=60.0)
    events = {e for _t, _r, _s, e in a.trace}
    assert {"take_off", "keep_formation", "detect_obstacle", "finish_mission"} <= events
    assert [(t, r, back.get(s, s), back.get(e, e)) for t, r, s, e in b.trace] == a.trace
    assert a.summary["spec_violations"] == b.summary["spec_violations"] == 0


# ----------------------------------------------------------------------------- control
@pytest.fixture(scope="module")
def case1():
    return simulate(load_scenario(ROOT / "scenarios" / "case1.yaml"), max_time=70.0)


def test_navigation_and_safety_run_different_control_terms(case1):
    after = {}
    for _t, fz in case1.firings:
        if fz.robot == "ugv1" and fz.controllable:
            after.setdefault((fz.mode, fz.event), fz.terms)
    assert after[("B2", "keep_mission")] == ("u_tracking",)
    assert after[("B3", "keep_avoiding")] == ("u_tracking", "u_obstacle")
    assert after[("B4", "keep_formation")] == ("u_tracking", "u_formation")
    # entering B3 by the uncontrollable detection runs B3's entry terms until avoidance
    ticks = case1.terms["ugv1"]
    assert ("u_tracking", "u_obstacle") in ticks and ("u_tracking",) in ticks


def test_a_spec_disabling_keep_formation_leaves_the_formation_term_off(tmp_path):
    for d in ("models", "specs", "scenarios"):
        shutil.copytree(ROOT / d, tmp_path / d)
    (tmp_path / ".hshc-project").write_text("")  # the top of the copied project
    (tmp_path / "specs" / "no_formation.yaml").write_text(
        "kind: specification\nname: H_NOFORM\ndescription: never keep the formation\n"
        "events: [ugv.keep_formation]\n"
        "states:\n  - {name: q, initial: true, marked: true}\ntransitions: []\n"
    )
    team = tmp_path / "models" / "field_team.yaml"
    team.write_text(
        team.read_text().replace(
            "synthesis: {mode: modular}",
            "  - {name: H_NOFORM, file: ../specs/no_formation.yaml, bind: {ugv: all}}\n"
            "synthesis: {mode: modular}",
        )
    )
    scn = load_scenario(tmp_path / "scenarios" / "case4.yaml")
    res = simulate(scn, max_time=60.0)
    assert "S_NOFORM" in res.summary["supervisors"] or any(
        "NOFORM" in s for s in res.summary["supervisors"]
    )
    assert not any(e == "keep_formation" for _t, _r, _s, e in res.trace)
    assert any(m == "B4" for _t, _r, m, _e in res.trace)  # the UGVs do reach B4
    assert all("u_formation" not in t for n in ("ugv1", "ugv2") for t in res.terms[n])
    assert res.summary["formation"]["samples"] == 0
    assert res.summary["spec_violations"] == 0


# ----------------------------------------------------------------------------- ablations
def test_cli_supervision_off_reports_the_violations_the_supervisors_prevent(tmp_path):
    from typer.testing import CliRunner

    from hshc.cli import app

    r = CliRunner().invoke(
        app,
        [
            "simulate",
            str(ROOT / "scenarios" / "case1.yaml"),
            "--out",
            str(tmp_path / "off"),
            "--supervision",
            "off",
            "--no-plots",
        ],
    )
    assert r.exit_code == 0, r.output
    assert "spec_violations=" in r.output
    off = json.loads((tmp_path / "off" / "summary.json").read_text())
    assert off["supervision"] == "off" and off["supervisors"] == []
    specs = {(v["spec"], v["event"]) for v in off["spec_violation_log"]}
    # the UGVs start before the UAV's map exists (POL5), the UAV lands before the UGVs
    # have finished (POL3)
    assert ("H_B1", "ugv1.start_mission") in specs and ("H_A3", "uav.land") in specs
    assert off["spec_violations"] == len(off["spec_violation_log"]) >= 3
    first = off["spec_violation_log"][0]
    assert set(first) == {"time", "spec", "robot", "event"}


#: (supervisor dropped, scenario, robots whose choices are drawn, rate, seed): seeds found
#: by search (docs/simulation.md, "Ablation"); the assertions hold for them, not the search.
DROPS = [
    ("S_A1", "mast", ("uav",), 0.5, 0),
    ("S_A2", "mast", ("uav",), 0.5, 1),
    ("S_A3", "mast", ("uav",), 0.5, 0),
    ("S_B1", "mast", ("ugv1", "ugv2"), 1.0, 0),
    ("S_B2", "mast", ("ugv1", "ugv2"), 1.0, 7),
    ("S_B3", "mast", ("ugv1", "ugv2"), 1.0, 2),
]


@pytest.fixture(scope="module")
def mast_supervisors():
    return synthesize_supervisors(load_scenario(ROOT / "scenarios" / "mast.yaml"))


@pytest.mark.parametrize(("drop", "case", "robots", "rate", "seed"), DROPS)
def test_dropping_one_supervisor_violates_its_specification(
    monkeypatch, mast_supervisors, drop, case, robots, rate, seed
):
    scn = load_scenario(ROOT / "scenarios" / f"{case}.yaml")
    monkeypatch.setattr(
        sim_runner, "RandomExecutive", lambda s: RandomExecutive(s, rate=rate, robots=robots)
    )
    sups = mast_supervisors
    assert drop in [s.name for s in sups]
    spec = "H_" + drop[2:]
    without = simulate(
        scn,
        supervisors=[s for s in sups if s.name != drop],
        executive="random",
        seed=seed,
        max_time=60.0,
    )
    hits = [v for v in without.summary["spec_violation_log"] if v["spec"] == spec]
    assert hits, f"dropping {drop} left {spec} intact"
    assert without.summary["monitor_violations"] == 0  # the plant allowed every event
    full = simulate(scn, supervisors=sups, executive="random", seed=seed, max_time=60.0)
    assert full.summary["spec_violations"] == 0
    assert full.summary["monitor_violations"] == 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_executive_under_supervision_never_violates_a_spec(seed):
    res = simulate(
        load_scenario(ROOT / "scenarios" / "mast.yaml"),
        executive="random",
        seed=seed,
        max_time=90.0,
    )
    s = res.summary
    assert s["executive"] == "random"
    assert s["spec_violations"] == 0 and s["monitor_violations"] == 0
    assert s["events_total"] > 20


def test_the_avoidance_reflex_acts_on_the_measured_distance():
    """u^o alone (B3 or A5 just entered): an obstacle the lidar measured within D_o but
    lying beyond the potential's influence of the VP still pushes it away."""
    from hshc.control.potentials import FormationPotential, ObstaclePotential
    from hshc.control.swarm import PIDGains, SwarmController

    ctl = SwarmController(
        FormationPotential(1.0, 0.9, 1.1), ObstaclePotential(1.0, 0.08), PIDGains(1.0, 0.0)
    )
    args = ([(0.0, 0.0)], [(0.0, 0.0)], [(0.0, 0.0)], [False], [[(1.1, 0.0)]], [], [], 0.02)
    _, still = ctl.step_terms_plain(*args)
    _, pushed = ctl.step_terms_plain(*args, None, (), [0.97])
    assert still == [(0.0, 0.0)]
    assert pushed[0][0] < 0 and pushed[0][1] == 0.0  # away from the obstacle
    # within the influence the potential acts as before, the reflex adds nothing
    near = (args[0], *args[1:4], [[(0.9, 0.0)]], *args[5:])
    assert ctl.step_terms_plain(*near) == ctl.step_terms_plain(*near, None, (), [0.5])


def test_random_executive_keeps_the_safety_invariant_with_three_ugvs(tmp_path):
    """campaigns/random_exec.yaml found it (case 2, 3 UGVs, seed 10): the third UGV starts
    0.9 m from the orchard row; the random executive drives it in formation, the lidar
    detects a trunk (noisy range below D_o) while the VP, 0.17 m ahead, is beyond Phi^o's
    influence, and keep_avoiding is not chosen in that tick: u^o alone was zero, the VP
    stood still, and B3's invariant (the VP moves) failed.  The reflex acts on the
    measured distance."""
    import yaml

    from hshc.campaign import _ugvs

    d = yaml.safe_load((ROOT / "scenarios" / "case2.yaml").read_text())
    d["system"] = str(ROOT / "models" / "field_team.yaml")
    d["parameters"] = {"n_ugv": 3}
    d["ugvs"] = _ugvs(d["ugvs"], 3, d["world"]["bounds"])
    p = tmp_path / "case2_3.yaml"
    p.write_text(yaml.safe_dump(d))
    res = simulate(load_scenario(p, project=ROOT), executive="random", seed=10, max_time=45.0)
    entered = [(round(t, 2), f.robot) for t, f in res.firings if f.event == "detect_obstacle"]
    assert (42.1, "ugv3") in entered  # the situation arises
    assert res.summary["invariant_violations"] == 0, res.summary["invariant_violation_log"]
    assert res.summary["spec_violations"] == res.summary["monitor_violations"] == 0
