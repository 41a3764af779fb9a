"""One entry point for synthesis (issue 14): ``hshc.synthesis.synthesize`` with one result
type per mode, called by every command (synth, simulate, review)."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from hshc.model import load_system
from hshc.synthesis import (
    ModularResult,
    MonolithicResult,
    SpecResult,
    SpecVerdict,
    SymmetricResult,
    SynthesisError,
    modular,
    monolithic,
    runnable_supervisors,
    synthesize,
)
from hshc.synthesis.report import report_text, synthesis_json

ROOT = Path(__file__).resolve().parents[1]
FACTORY = ROOT / "models" / "factory" / "factory.yaml"
TEAM = ROOT / "models" / "field_team.yaml"


def _specs(system):
    from hshc.synthesis import SpecInput

    return [SpecInput(s.name, s.automaton, tuple(s.policies)) for s in system.specs]


def test_a_modular_run_is_a_modular_result_of_spec_results():
    res = synthesize(load_system(FACTORY))
    assert type(res) is ModularResult and res.mode == "modular"
    assert all(type(r) is SpecResult for r in res.specs)
    assert res.supervisors == [r.supervisor for r in res.specs]


def test_a_monolithic_run_keeps_no_supervisor_per_spec():
    """The old result stored supcon=K, supervisor=K for every spec of a monolithic run."""
    res = synthesize(load_system(FACTORY), mode="monolithic")
    assert type(res) is MonolithicResult and res.mode == "monolithic"
    assert all(type(r) is SpecVerdict for r in res.specs)
    fields = {f.name for f in dataclasses.fields(SpecVerdict)}
    assert not fields & {"supcon", "supervisor", "control_data", "reduced"}
    assert res.supervisors == [res.centralized]
    # synthesis.json keeps its shape: every spec is enforced through the one supcon
    assert {s["used"] for s in synthesis_json(res)["specs"]} == {"supcon"}


def test_a_run_on_the_quotient_is_a_symmetric_result():
    res = synthesize(load_system(TEAM, {"n_ugv": 3}), method="symmetric", centralized=False)
    assert type(res) is SymmetricResult and isinstance(res, ModularResult)
    assert res.groups and res.method.startswith("symmetry reduction")


@pytest.mark.parametrize("mode", ["modular", "monolithic"])
def test_the_entry_point_gives_what_the_workflows_give(mode):
    """Same log and report as calling the workflow by hand (what every caller did)."""
    s = load_system(FACTORY)
    by_hand = (
        modular(s.name, s.components, _specs(s), groups=s.groups)
        if mode == "modular"
        else monolithic(s.name, s.components, _specs(s))
    )
    res = synthesize(s, mode=mode)
    assert list(res.log) == list(by_hand.log)
    assert report_text(res, "x") == report_text(by_hand, "x")
    assert synthesis_json(res) == synthesis_json(by_hand)


def test_an_unknown_mode_is_a_synthesis_error():
    with pytest.raises(SynthesisError, match="mode 'central': expected 'modular' or"):
        synthesize(load_system(FACTORY), mode="central")


def test_runnable_supervisors_refuses_an_empty_supervisor():
    s = load_system(FACTORY)
    res = synthesize(s, reduce=False, centralized=False)
    assert runnable_supervisors(res) == res.supervisors
    from hshc.des import Automaton

    sup = res.specs[0].supervisor
    res.specs[0].supervisor = Automaton.empty(sup.name, sup.events, sup.controllable)
    with pytest.raises(SynthesisError, match=rf"supervisor {res.specs[0].s_name} is empty"):
        runnable_supervisors(res)


def _imported_names(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hshc.synthesis"):
            out |= {a.name for a in node.names}
    return out


@pytest.mark.parametrize("caller", ["cli.py", "sim/runner.py", "review/changes.py"])
def test_every_command_goes_through_the_entry_point(caller):
    """The System -> SpecInput -> modular-or-monolithic glue is written once."""
    names = _imported_names(ROOT / "hshc" / caller)
    assert "synthesize" in names
    assert not names & {"modular", "monolithic", "verified_supervisors", "SpecInput"}


def test_a_large_team_writes_its_quotient_supervisors(tmp_path):
    """-p n_ugv=7 runs on the symmetry quotient; writing its files raised AttributeError
    (control data of a quotient supervisor is not written, and was counted anyway)."""
    from typer.testing import CliRunner

    from hshc.cli import app

    r = CliRunner().invoke(app, ["synth", str(TEAM), "-p", "n_ugv=7", "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "report.txt").is_file()
    assert list((tmp_path / "o" / "orbits").glob("S_*.yaml"))
