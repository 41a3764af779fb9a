"""Algorithm 1 on BDDs (issue 25 item 5): the modular supervisors' sizes and the team
verdicts (nonconflicting, modular = centralized) of :func:`hshc.des.symbolic.modular_check`
against the explicit engine (:func:`hshc.synthesis.modular`), on random plants with two
specifications (conflicting ones among them) and on the repository's systems."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import EVENT_POOL, automata, plant_and_spec

from hshc.des import supcon
from hshc.des.symbolic import modular_check, symbolic_supervisor
from hshc.model import load_system
from hshc.synthesis import SpecInput, modular

pytest.importorskip("dd.cudd")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = int(os.environ.get("HSHC_DIFF_EXAMPLES", "60"))


def _local(plants, spec) -> list[int]:
    return [k for k, g in enumerate(plants) if g.event_set & spec.event_set]


def _both(plants, specs):
    explicit = modular("x", plants, [SpecInput(f"H{i}", s) for i, s in enumerate(specs)])
    sup = symbolic_supervisor(plants, specs)
    m = modular_check(sup, [_local(plants, s) for s in specs])
    return explicit, m


@st.composite
def two_specs(draw):
    plants, one = draw(plant_and_spec(1, 3, max_states=4, spec_max_states=3))
    pool = sorted({e for g in plants for e in g.events}, key=EVENT_POOL.index)
    evs = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=len(pool), unique=True))
    evs.sort(key=EVENT_POOL.index)
    ctrl = {e: bool(c) for g in plants for e, c in zip(g.events, g.controllable, strict=True)}
    two = draw(
        automata(
            max_states=3,
            alphabet=evs,
            controllable=ctrl,
            name="K2",
            random_initial=False,
            min_marked=1,
        )
    )
    return plants, [one, two]


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=os.environ.get("HSHC_DIFF_RANDOM") != "1",
)
@given(two_specs())
def test_modular_check_agrees_with_the_explicit_engine(ps):
    plants, specs = ps
    explicit, m = _both(plants, specs)
    for spec, n in zip(specs, m.states, strict=True):
        S = supcon([plants[k] for k in _local(plants, spec)], spec)
        assert n == S.n_states
    if any(n == 0 for n in m.states):
        event("an empty supervisor")
        return
    event(f"nonconflicting {explicit.nonconflicting}")
    assert m.nonconflicting == explicit.nonconflicting
    assert m.equals_centralized == bool(explicit.modular_equals_centralized)


def test_the_conflicting_pair_of_the_explain_tests():
    from test_explain import free, order, two_ways

    plants = [two_ways()]
    specs = [order("a", "b"), free("C", "c"), order("b", "a")]
    explicit, m = _both(plants, specs)
    assert explicit.nonconflicting is False and m.nonconflicting is False
    assert m.equals_centralized is False or explicit.modular_equals_centralized is None


@pytest.mark.parametrize(
    ("system", "params"),
    [
        ("models/factory/factory.yaml", {}),
        ("models/factory/factory.yaml", {"n_m2": 2}),
        ("models/field_team.yaml", {"n_ugv": 2}),
        ("models/field_team.yaml", {"n_ugv": 3}),
        ("models/field_team_pol3.yaml", {"n_ugv": 2}),
    ],
)
def test_the_repository_systems_give_the_explicit_verdicts_and_sizes(system, params):
    S = load_system(ROOT / system, params)
    plants = list(S.components)
    specs = [s.automaton for s in S.specs]
    explicit = modular(S.name, plants, [SpecInput(s.name, s.automaton) for s in S.specs])
    sup = symbolic_supervisor(plants, specs)
    m = modular_check(sup, [_local(plants, s) for s in specs])
    assert m.nonconflicting == explicit.nonconflicting is True
    assert m.equals_centralized == explicit.modular_equals_centralized
    for spec, n in zip(specs, m.states, strict=True):
        assert n == supcon([plants[k] for k in _local(plants, spec)], spec).n_states


def test_synth_symbolic_reports_the_modular_supervisors_and_their_verdicts(tmp_path):
    from typer.testing import CliRunner

    from hshc.cli import app

    r = CliRunner().invoke(
        app,
        [
            "synth",
            str(ROOT / "models/field_team.yaml"),
            "--method",
            "symbolic",
            "-o",
            str(tmp_path),
        ],
    )
    assert r.exit_code == 0, r.output
    text = (tmp_path / "report.txt").read_text()
    # the explicit engine's Supcon sizes (report.txt of hshc synth): 5, 6, 192, 125, 29, 30
    for name, n in (("A1", 5), ("A2", 6), ("A3", 192), ("B1", 125), ("B2", 29), ("B3", 30)):
        assert f"  S_{name}: {n} states\n" in text
    assert "  nonconflicting (plant with all modular supervisors): yes\n" in text
    assert "  modular = centralized (same closed and marked language): yes\n" in text
    assert "modular and nonconflict" in r.output
