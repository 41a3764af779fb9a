"""``hshc synth --localize`` on the paper's field team (models/field_team.yaml).

One local controller per supervisor and robot of its local plant in ``local/``, in every
default format, each readable back; together with the local plant they are control
equivalent to the supervisor written next to them; the report and synthesis.json say so,
and list what every robot must hear.  The outputs are deterministic.
"""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
from typer.testing import CliRunner

from hshc.cli import app
from hshc.des import is_control_equivalent, language_equal
from hshc.model import load_system
from hshc.synthesis.io import load_automaton_file
from hshc.synthesis.schema import synthesis_schema

REPO = Path(__file__).resolve().parents[1]
TEAM = "models/field_team.yaml"
runner = CliRunner()

#: the local plant of every supervisor of the paper team (n_ugv = 2)
ROBOTS = {
    "S_A1": ["uav"],
    "S_A2": ["uav"],
    "S_A3": ["uav", "ugv1", "ugv2"],
    "S_B1": ["uav", "ugv1", "ugv2"],
    "S_B2": ["ugv1", "ugv2"],
    "S_B3": ["ugv1", "ugv2"],
}


def run(*args: object):
    r = runner.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(f"hshc raised {type(r.exception).__name__}: {r.exception}")
    assert "Traceback" not in r.output
    return r


@pytest.fixture(scope="module")
def team_out(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("loc") / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(REPO)
        r = run("synth", TEAM, "--localize", "--out", out, "--json", out.parent / "s.json")
    assert r.exit_code == 0, r.output
    return out


def test_local_files(team_out):
    names = sorted(p.name for p in (team_out / "local").iterdir())
    want = sorted(
        f"{s}__{robot}.{ext}"
        for s, robots in ROBOTS.items()
        for robot in robots
        for ext in ("yaml", "gen", "ads", "dot")
    )
    assert names == want
    for s, robots in ROBOTS.items():
        for robot in robots:
            stem = team_out / "local" / f"{s}__{robot}"
            y = load_automaton_file(stem.with_suffix(".yaml"))
            g = load_automaton_file(stem.with_suffix(".gen"))
            assert y.name == f"{s}__{robot}"
            assert language_equal(y, g)
            assert "digraph" in stem.with_suffix(".dot").read_text(encoding="utf-8")


def test_control_equivalent_to_the_written_supervisors(team_out):
    team = load_system(REPO / TEAM)
    comps = {c.name: c for c in team.components}
    for s, robots in ROBOTS.items():
        S = load_automaton_file(team_out / f"{s}.yaml")
        plant = [comps[r] for r in robots]
        locs = [load_automaton_file(team_out / "local" / f"{s}__{r}.yaml") for r in robots]
        assert is_control_equivalent(plant, S, locs), s
        if s == "S_B2":  # each UGV's controller disables its own events: both needed
            assert not is_control_equivalent(plant, S, locs[:1])


def test_report_and_json(team_out):
    report = (team_out / "report.txt").read_text(encoding="utf-8")
    assert "## Localization" in report
    assert report.count("control-equivalent : yes") == len(ROBOTS)
    assert "S_B2__ugv1 = Localize(G_SUB_B2,S_B2,ugv1)  (2 states" in report
    doc = json.loads((team_out / "synthesis.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(synthesis_schema()).validate(doc)
    assert doc == json.loads((team_out.parent / "s.json").read_text(encoding="utf-8"))
    loc = doc["localization"]
    assert [x["supervisor"] for x in loc["supervisors"]] == list(ROBOTS)
    for x in loc["supervisors"]:
        assert x["control_equivalent"] is True and x["skipped"] is None
        assert [c["robot"] for c in x["local"]] == ROBOTS[x["supervisor"]]
    robots = {r["robot"]: r["hears"] for r in loc["robots"]}
    assert list(robots) == ["uav", "ugv1", "ugv2"]
    # the UAV must hear when each UGV starts and finishes its mission (S_B1, S_A3)
    assert robots["uav"] == {
        "ugv1": ["ugv1.start_mission", "ugv1.finish_mission"],
        "ugv2": ["ugv2.start_mission", "ugv2.finish_mission"],
    }
    assert set(robots["ugv1"]) == {"uav", "ugv2"}
    for r, hears in robots.items():
        assert r not in hears
        assert all(e.startswith(f"{o}.") for o, evs in hears.items() for e in evs)


def test_deterministic(team_out, tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    again = tmp_path / "again"
    assert run("synth", TEAM, "--localize", "--out", again).exit_code == 0
    for p in sorted((team_out / "local").iterdir()):
        assert (again / "local" / p.name).read_bytes() == p.read_bytes(), p.name
    for n in ("report.txt", "synthesis.json"):
        assert (again / n).read_bytes() == (team_out / n).read_bytes(), n


def test_large_team_localizes_on_bdds_and_skips_the_quotient_supervisor(tmp_path, monkeypatch):
    """n_ugv = 10: plants of 10^6-5·10^6 states are localized on BDDs (control data and
    control equivalence), S_B3 (computed on the symmetry quotient) says why not."""
    monkeypatch.chdir(REPO)
    out = tmp_path / "ten"
    assert run("synth", TEAM, "-p", "n_ugv=10", "--localize", "--out", out).exit_code == 0
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    sups = {x["supervisor"]: x for x in doc["localization"]["supervisors"]}
    assert "symmetry quotient" in sups["S_B3"]["skipped"]
    for s in ("S_A1", "S_A2", "S_A3", "S_B1", "S_B2"):
        assert sups[s]["skipped"] is None and sups[s]["control_equivalent"] is True, s
    sizes = {(x["robot"], x["states"]) for x in sups["S_A3"]["local"]}
    assert sizes == {("uav", 5), *((f"ugv{i}", 3) for i in range(1, 11))}
    [uav] = [x for x in sups["S_A3"]["local"] if x["robot"] == "uav"]
    # POL3: the UAV's local controller of S_A3 listens to every UGV's finish
    assert uav["must_hear"] == [f"ugv{i}.finish_mission" for i in range(1, 11)]
    assert len(list((out / "local").glob("S_B2__ugv*.yaml"))) == 10


def test_bdd_localization_writes_the_explicit_local_controllers(tmp_path, monkeypatch):
    """The same team (n_ugv = 3) localized explicitly and on BDDs: the same files."""
    import hshc.synthesis.localization as loc

    monkeypatch.chdir(REPO)
    a, b = tmp_path / "explicit", tmp_path / "bdd"
    assert run("synth", TEAM, "-p", "n_ugv=3", "--localize", "--out", a).exit_code == 0
    monkeypatch.setattr(loc, "LOCALIZE_MAX_PLANT", 0)
    assert run("synth", TEAM, "-p", "n_ugv=3", "--localize", "--out", b).exit_code == 0
    files = sorted(p.name for p in (a / "local").iterdir())
    assert files and files == sorted(p.name for p in (b / "local").iterdir())
    for name in files:
        assert (a / "local" / name).read_bytes() == (b / "local" / name).read_bytes(), name


def test_not_with_symbolic(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    r = run("synth", TEAM, "--localize", "--method", "symbolic", "--out", tmp_path / "x")
    assert r.exit_code == 2
    assert "--localize needs explicit supervisors" in r.output
    assert not (tmp_path / "x").exists()
