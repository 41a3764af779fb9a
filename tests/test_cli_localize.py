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


def test_large_team_skips_with_reasons(tmp_path, monkeypatch):
    """n_ugv = 10: the UAV-only supervisors are localized, the others say why not."""
    monkeypatch.chdir(REPO)
    out = tmp_path / "ten"
    assert run("synth", TEAM, "-p", "n_ugv=10", "--localize", "--out", out).exit_code == 0
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    sk = {x["supervisor"]: x["skipped"] for x in doc["localization"]["supervisors"]}
    assert sk["S_A1"] is None and sk["S_A2"] is None
    assert "symmetry quotient" in sk["S_B3"]
    assert all("above the explicit localization limit" in sk[s] for s in ("S_A3", "S_B1", "S_B2"))
    assert sorted(p.name for p in (out / "local").iterdir()) == sorted(
        f"S_A{i}__uav.{e}" for i in (1, 2) for e in ("yaml", "gen", "ads", "dot")
    )


def test_not_with_symbolic(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    r = run("synth", TEAM, "--localize", "--method", "symbolic", "--out", tmp_path / "x")
    assert r.exit_code == 2
    assert "--localize needs explicit supervisors" in r.output
    assert not (tmp_path / "x").exists()
