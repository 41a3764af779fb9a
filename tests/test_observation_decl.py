"""Observation in the models (issue 27 item 1): what each robot hears from the others and
over which link, declared in the system file, checked at its line, against what the
localized supervisors need (``hshc synth --localize``), used by distributed execution
(``hshc simulate --supervisors local``) and shown by ``hshc review``.

The small factory (M1 feeds M2 through a one-slot buffer) is the worked example: the
buffer's local controllers make M2 hear ``m1.finish`` and M1 hear ``m2.start``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hshc.cli import app
from hshc.model import ModelError, load_system

ROOT = Path(__file__).resolve().parents[1]
HEAD = """\
kind: system
name: factory
parameters: {n_m2: 1}
policies: ../../specs/factory/policies.yaml
instances:
  - {name: m1, model: m1.yaml}
  - {name: "m2_{i}", model: m2.yaml, count: n_m2}
specifications:
  - {name: Buffer, file: ../../specs/factory/buffer.yaml, bind: {m1: m1, m2: all}}
"""


@pytest.fixture
def factory(tmp_path: Path) -> Path:
    """A copy of the factory in a project of its own; returns the system file."""
    shutil.copytree(ROOT / "models" / "factory", tmp_path / "models" / "factory")
    shutil.copytree(ROOT / "specs" / "factory", tmp_path / "specs" / "factory")
    (tmp_path / ".hshc-project").touch()
    return tmp_path / "models" / "factory" / "factory.yaml"


def _write(path: Path, observation: str) -> Path:
    path.write_text(HEAD + observation)
    return path


def _errors(path: Path) -> list[str]:
    with pytest.raises(ModelError) as e:
        load_system(path)
    return [str(d) for d in e.value.diagnostics]


def test_the_paper_team_s_declared_observation_loads_per_robot_with_its_links():
    S = load_system(ROOT / "models" / "field_team_observed.yaml", {"n_ugv": 3})
    assert list(S.observation) == ["uav", "ugv1", "ugv2", "ugv3"]
    assert S.observation["uav"] == {
        f"ugv{i}.{e}": "radio" for e in ("start_mission", "finish_mission") for i in (1, 2, 3)
    }
    heard = S.observation["ugv2"]
    assert heard["uav.land"] == "radio" and heard["ugv3.detect_obstacle"] == "radio"
    # a group's event is each member's; a member does not hear its own
    assert "ugv1.detect_obstacle" in heard and not any(e.startswith("ugv2.") for e in heard)
    assert load_system(ROOT / "models" / "field_team.yaml").observation == {}


def test_observation_mistakes_are_located_errors(factory):
    f = _write(
        factory,
        """observation:
  - {robot: m3, hears: [m1.finish]}
  - {robot: m2_1, hears: [m1.fnish]}
  - {robot: m1, hears: [m1.start]}
  - {robot: m2, hears: [m1.finish], link: radio}
  - {robot: m2_1, hears: [m1.finish], link: direct}
""",
    )
    errs = _errors(f)
    rel = "models/factory/factory.yaml"
    assert any(f"{rel}:11:13: observation of unknown robot 'm3'" in e for e in errs), errs
    assert any(":12:27: unknown team event 'm1.fnish'" in e and "m1.finish" in e for e in errs)
    assert any(":13:25:" in e and "'m1.start' is an event of 'm1' itself" in e for e in errs)
    assert any(
        ":15:45: 'm2_1' hears 'm1.finish' over 'direct' here and over 'radio' at line 14" in e
        for e in errs
    ), errs
    assert len(errs) == 4


def test_an_unobservable_event_cannot_be_heard(factory):
    m1 = factory.parent / "m1.yaml"
    m1.write_text(
        m1.read_text().replace(
            "{name: finish, controllable: false,",
            "{name: finish, controllable: false, observable: false,",
        )
    )
    f = _write(factory, "observation:\n  - {robot: m2, hears: [m1.finish]}\n")
    [err] = _errors(f)
    assert ":11:25: event 'm1.finish' is declared observable: false" in err
    assert "no robot can hear it" in err


def _synth(system: Path, out: Path, *extra: str) -> str:
    r = CliRunner().invoke(app, ["synth", str(system), "-o", str(out), *extra])
    assert r.exit_code == 0, r.output
    return (out / "report.txt").read_text()


def test_localize_checks_the_declared_observation_against_what_each_robot_needs(factory, tmp_path):
    _write(factory, "observation:\n  - {robot: m2, hears: [m1.finish], link: direct}\n")
    text = _synth(factory, tmp_path / "ok", "--localize")
    assert "    m1       default : hears 1 over radio: ok" in text
    assert "    m2_1     declared: hears 1 over direct: ok" in text
    # without --localize the report lists what is declared
    plain = _synth(factory, tmp_path / "plain")
    assert "## Observation" in plain and "m2_1     hears    : over direct: m1.finish" in plain
    # m1 declared to hear a finish it needs not, and not the start it needs
    _write(factory, "observation:\n  - {robot: m1, hears: [m2_1.finish]}\n")
    text = _synth(factory, tmp_path / "bad", "--localize")
    assert "    m1       declared: hears 1 over radio: FAILS" in text
    assert "      does not hear    : m2_1.start" in text
    assert "      hears, not needed: m2_1.finish" in text
    js = json.loads((tmp_path / "bad" / "synthesis.json").read_text())
    [m1] = [o for o in js["localization"]["observation"] if o["robot"] == "m1"]
    assert m1["missing"] == ["m2_1.start"] and m1["ok"] is False


def test_the_paper_team_hears_what_its_local_controllers_need(tmp_path):
    text = _synth(ROOT / "models" / "field_team_observed.yaml", tmp_path / "o", "--localize")
    for robot in ("uav", "ugv1", "ugv2"):
        assert f"    {robot:<8} declared: hears " in text
    assert "FAILS" not in text
    assert "hears, not needed: ugv1.network_connected, ugv1.network_disconnected" in text


def test_local_supervision_refuses_an_observation_that_misses_a_needed_event(tmp_path):
    shutil.copytree(ROOT / "models", tmp_path / "models")
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    (tmp_path / ".hshc-project").touch()
    sysf = tmp_path / "models" / "field_team_observed.yaml"
    sysf.write_text(sysf.read_text().replace("hears: [uav.land, ", "hears: ["))
    scn = tmp_path / "case1.yaml"
    scn.write_text(
        (ROOT / "scenarios" / "case1.yaml")
        .read_text()
        .replace("../models/field_team.yaml", "models/field_team_observed.yaml")
    )
    r = CliRunner().invoke(
        app, ["simulate", str(scn), "--supervisors", "local", "-o", str(tmp_path / "run")]
    )
    assert r.exit_code == 2, r.output
    assert "ugv1's local controllers need uav.land" in r.output
    assert "models/field_team_observed.yaml" in r.output
    assert not (tmp_path / "run" / "trace.csv").exists()


def _review(tmp_path: Path, fmt: str):
    args = [str(tmp_path / "base"), str(tmp_path / "head"), "models/factory/factory.yaml"]
    return CliRunner().invoke(app, ["review", *args, "--format", fmt])


def test_review_shows_what_a_robot_hears_and_an_event_made_unobservable(tmp_path):
    sides = {}
    for side in ("base", "head"):
        shutil.copytree(ROOT / "models" / "factory", tmp_path / side / "models" / "factory")
        shutil.copytree(ROOT / "specs" / "factory", tmp_path / side / "specs" / "factory")
        (tmp_path / side / ".hshc-project").touch()
        sides[side] = tmp_path / side / "models" / "factory" / "factory.yaml"
    _write(sides["base"], "observation:\n  - {robot: m2, hears: [m1.finish]}\n")
    _write(
        sides["head"],
        "observation:\n  - {robot: m2, hears: [m1.finish], link: direct}\n"
        "  - {robot: m1, hears: [m2_1.start]}\n",
    )
    m2 = sides["head"].parent / "m2.yaml"
    m2.write_text(
        m2.read_text().replace(
            "{name: finish, controllable: false,",
            "{name: finish, controllable: false, observable: false,",
        )
    )
    r = _review(tmp_path, "text")
    assert r.exit_code == 0, r.output
    assert "observation: 2 robots hear otherwise" in r.output
    assert "  m1: observation: what it needs (not declared) -> declared" in r.output
    assert "  m1: now hears: m2_1.start (radio)" in r.output
    assert "  m2_1: m1.finish: over radio -> over direct" in r.output
    assert "  finish: observable -> unobservable" in r.output or (
        "m2_1.finish: observable -> unobservable" in r.output
    ), r.output
    md = _review(tmp_path, "markdown")
    assert "### Observation (what each robot hears from the others)" in md.output
    assert "- `m2_1`: m1.finish: over radio → over direct" in md.output
