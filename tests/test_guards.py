"""Supervisors as guards (issue 25): the symbolic supervisor, its reduced guards and the
model written back, against the explicit engine and libFAUDES."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import plant_and_spec

from hshc.des import language_equal, supcon, sync
from hshc.model import load_model, load_system

pytest.importorskip("dd.cudd")

from hshc.des.symbolic import BDDBlowUp, symbolic_supcon, symbolic_supervisor  # noqa: E402
from hshc.synthesis.guarded import fields_of, symbolic_synthesis  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from transfer_line import transfer_line  # noqa: E402

EXAMPLES = int(os.environ.get("HSHC_HYPOTHESIS_EXAMPLES", "60"))


def _closed_loop(text: str, tmp_path: Path):
    p = tmp_path / "S_guards.yaml"
    p.write_text(text, encoding="utf-8")
    return load_model(p).to_automaton()


def _explicit(S):
    return supcon(sync(*S.components), sync(*(s.automaton for s in S.specs)))


@pytest.mark.parametrize(
    ("path", "params"),
    [
        ("models/factory/factory.yaml", {}),
        ("models/field_team.yaml", {"n_ugv": 1}),
        ("models/field_team.yaml", {"n_ugv": 2}),
        ("models/field_team_pol3.yaml", {"n_ugv": 2}),
    ],
)
def test_written_guards_close_the_loop(path, params, tmp_path):
    """Load the written model, expand it, compare its language with the explicit
    supervisor's; sizes agree too."""
    S = load_system(ROOT / path, params)
    r = symbolic_synthesis(S)
    E = _explicit(S)
    assert (r.states, r.transitions) == (E.n_states, E.n_transitions)
    A = _closed_loop(r.model_text, tmp_path)
    assert language_equal(A, E)
    assert A.n_states == E.n_states


def test_pol3_land_guard_reads_the_counter():
    r = symbolic_synthesis(load_system(ROOT / "models/field_team_pol3.yaml", {"n_ugv": 2}))
    assert set(r.guards) >= {"uav.land", "ugv1.start_mission"}
    assert all(isinstance(g, str) and g for g in r.guards.values())
    # the counting spec's variable is a field of its own: it is named in the model
    assert "H_A3_finished: {type: int, range: [0, 2], init: 0}" in r.model_text


def test_factory_guard_is_the_classic_one():
    r = symbolic_synthesis(load_system(ROOT / "models/factory/factory.yaml"))
    assert r.guards["m1.start"] == "Buffer_empty"
    assert r.guards["m2_1.start"] == "true"


@pytest.mark.parametrize("n", [2, 3, 4])
def test_transfer_line_guards(n, tmp_path):
    machines, buffers = transfer_line(n, 2)
    from hshc.des.guards import render, supervisor_guards
    from hshc.synthesis.guarded import _Names, guard_model_text

    fields = [fields_of(a, None) for a in machines + buffers]
    sup = symbolic_supervisor(machines, buffers, fields)
    guards = supervisor_guards(sup)
    names = _Names(sup.factors, sup.fields)
    texts = {g.event: render(g, sup.fields, names.location, names.variable) for g in guards}
    assert texts["s1"] == "B1 <= 1"  # buffers are ints: a machine starts unless it would overflow
    A = _closed_loop(guard_model_text("S", sup, texts, names, f"TL({n},2)"), tmp_path)
    assert language_equal(A, supcon(machines, buffers))


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(ps=plant_and_spec(1, 3, max_states=4, spec_max_states=4))
def test_random_guards_give_the_supervisor_language(ps, tmp_path_factory):
    """Property: the written-back guard model has the language of the explicit supcon."""
    from hshc.des.guards import render, supervisor_guards
    from hshc.synthesis.guarded import _Names, guard_model_text

    plants, spec = ps
    S = supcon(plants, spec)
    sup = symbolic_supervisor(plants, [spec], [fields_of(a, None) for a in [*plants, spec]])
    assert sup.counts() == (S.n_states, S.n_transitions)
    if S.is_empty:
        return
    names = _Names(sup.factors, sup.fields)
    texts = {
        g.event: render(g, sup.fields, names.location, names.variable)
        for g in supervisor_guards(sup)
    }
    A = _closed_loop(
        guard_model_text("S", sup, texts, names, "random"), tmp_path_factory.mktemp("g")
    )
    assert language_equal(A, S)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_variables_in_bits_count_like_the_expansion(n):
    """The counting spec encoded as location + variable bits gives the counts of the
    same spec as a plain automaton (one field)."""
    S = load_system(ROOT / "models/field_team_pol3.yaml", {"n_ugv": n})
    plant, specs = list(S.components), [s.automaton for s in S.specs]
    fields = [fields_of(a, S.layouts.get(a.name)) for a in plant + specs]
    a = symbolic_supcon(plant, specs, fields=fields)
    b = symbolic_supcon(plant, specs)
    E = _explicit(S)
    assert (a.states, a.transitions) == (b.states, b.transitions) == (E.n_states, E.n_transitions)


def test_libfaudes_agrees_on_the_expanded_counting_spec():
    faudes = pytest.importorskip("faudes")
    from refs import from_faudes, to_faudes

    S = load_system(ROOT / "models/field_team_pol3.yaml", {"n_ugv": 2})
    G = sync(*S.components)
    K = sync(*(s.automaton for s in S.specs))
    k = to_faudes(K)
    missing = faudes.EventSet()
    for e in sorted(G.event_set - K.event_set):
        missing.Insert(e)
    faudes.SelfLoop(k, missing)
    sup = faudes.System()
    faudes.SupCon(to_faudes(G), k, sup)
    faudes.Trim(sup)
    F = from_faudes(sup)
    E = supcon(G, K)
    assert language_equal(F, E)
    r = symbolic_synthesis(S, write_model=False)
    assert (r.states, r.transitions) == (E.n_states, E.n_transitions)


def test_blow_up_names_the_step_and_event():
    machines, buffers = transfer_line(6, 2)
    with pytest.raises(BDDBlowUp, match=r"beyond 50 live nodes at encoding the states \(comp"):
        symbolic_supervisor(machines, buffers, max_nodes=50, check_every=1)
    with pytest.raises(
        BDDBlowUp,
        match=r"beyond 200 live nodes at clustering the transition relation on event 'f1' "
        r"\(components M1, B1\)",
    ):
        symbolic_supervisor(machines, buffers, max_nodes=200, check_every=1)


def test_cli_synth_symbolic_writes_a_model_that_validates(tmp_path):
    from typer.testing import CliRunner

    from hshc.cli import app
    from hshc.model import validate_path

    runner = CliRunner()
    out = tmp_path / "out"
    args = ["synth", str(ROOT / "models/field_team_pol3.yaml"), "--method", "symbolic"]
    r = runner.invoke(app, [*args, "-p", "n_ugv=2", "--out", str(out)])
    assert r.exit_code == 0, r.output
    report = (out / "report.txt").read_text()
    assert "Guards (reduced" in report and "uav.keep_mission:" in report
    assert "fixpoint rounds: " in report and "live BDD nodes" in r.output
    assert validate_path(out / "S_guards.yaml") == []
    bad = runner.invoke(app, [*args, "--mode", "modular", "--out", str(tmp_path / "o2")])
    assert bad.exit_code == 2 and "--method symbolic takes a system file" in bad.output


def test_data_runner_executes_the_guard_model_like_its_expansion(tmp_path):
    """The on-line runner of S_guards.yaml (what a simulator would call) enables, along
    a walk, exactly the events of the explicit supervisor."""
    import random

    from hshc.model.data import DataRunner

    S = load_system(ROOT / "models/field_team.yaml", {"n_ugv": 1})
    p = tmp_path / "S_guards.yaml"
    p.write_text(symbolic_synthesis(S).model_text)
    run = DataRunner(load_model(p))
    E = _explicit(S)
    d = E.delta()
    q, rng = E.initial, random.Random(7)
    for _ in range(300):
        on = [e for j, e in enumerate(E.events) if d[q, j] >= 0]
        assert sorted(e for e in run.events if run.enabled(e)) == sorted(on)
        assert run.marked() == bool(E.marked[q])
        e = rng.choice(on)
        run.execute(e)
        q = int(d[q, E.event_index(e)])


def test_symbolic_outputs_are_the_same_on_every_run():
    """Byte-identical report and model for identical inputs (FORCE order, no dynamic
    reordering, node-count checks by steps)."""
    S = load_system(ROOT / "models/field_team_pol3.yaml", {"n_ugv": 2})
    a, b = symbolic_synthesis(S), symbolic_synthesis(S)
    assert a.report() == b.report() and a.model_text == b.model_text


@st.composite
def _counter_spec(draw, events: list[str], controllable: set[str]) -> str:
    """A random specification with a counter ``n`` in [0, k] and a flag ``b``: random
    guards and (clamped) updates on random transitions over ``events``."""
    k = draw(st.integers(1, 3))
    locs = ["l0", "l1"][: draw(st.integers(1, 2))]
    marks = [draw(st.sampled_from(["true", '"n == 0"', '"not b"'])) for _ in locs]
    guards = ["", "n < {c}", "n >= {c}", "b", "not b", "n == {c} or b"]
    updates = ["", 'n: "min(n + 1, {k})"', 'n: "max(n - 1, 0)"', "n: 0", 'b: "not b"', 'b: "n > 0"']
    lines = [
        "kind: specification",
        "name: K",
        f"vars: {{n: {{type: int, range: [0, {k}]}}, b: {{type: bool}}}}",
        "events:",
        *(
            f"  - {{name: {e}, controllable: {'true' if e in controllable else 'false'}}}"
            for e in events
        ),
        "states:",
        *(
            f"  - {{name: {q}{', initial: true' if q == 'l0' else ''}, marked: {m}}}"
            for q, m in zip(locs, marks, strict=True)
        ),
        "transitions:",
    ]
    seen = set()
    for _ in range(draw(st.integers(1, 8))):
        q, e, r = (
            draw(st.sampled_from(locs)),
            draw(st.sampled_from(events)),
            draw(st.sampled_from(locs)),
        )
        if (q, e) in seen:
            continue  # one transition per location and event: guards may not overlap
        seen.add((q, e))
        c = draw(st.integers(0, k))
        g = draw(st.sampled_from(guards)).format(c=c)
        u = draw(st.sampled_from(updates)).format(k=k)
        t = f"  - {{from: {q}, event: {e}, to: {r}"
        t += f', guard: "{g}"' if g else ""
        t += f", updates: {{{u}}}" if u else ""
        lines.append(t + "}")
    return "\n".join(lines) + "\n"


@settings(
    max_examples=max(10, EXAMPLES // 2),
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(data=st.data())
def test_random_specs_with_variables_explicit_and_symbolic_agree(data, tmp_path_factory):
    """Property (issue 25, item 2): a spec with variables, expanded for the explicit
    engine and encoded in location + variable bits for the symbolic one, gives the same
    supervisor: same sizes, and the written-back guard model has its language."""
    from hshc.des.guards import render, supervisor_guards
    from hshc.synthesis.guarded import _Names, guard_model_text

    plants, spec = data.draw(plant_and_spec(1, 2, max_states=3, spec_max_states=1))
    events = list(spec.events)
    ctrl = {e for g in plants for e, c in zip(g.events, g.controllable, strict=True) if c}
    d = tmp_path_factory.mktemp("efa")
    (d / "k.yaml").write_text(data.draw(_counter_spec(events, ctrl)))
    K, layout = load_model(d / "k.yaml").expanded()
    E = supcon(plants, K)
    sup = symbolic_supervisor(
        plants, [K], [*(fields_of(a, None) for a in plants), fields_of(K, layout)]
    )
    assert sup.counts() == (E.n_states, E.n_transitions)
    event("empty supervisor" if E.is_empty else f"{K.n_states} spec states")
    if E.is_empty:
        return
    names = _Names(sup.factors, sup.fields)
    texts = {
        g.event: render(g, sup.fields, names.location, names.variable)
        for g in supervisor_guards(sup)
    }
    A = _closed_loop(guard_model_text("S", sup, texts, names, "random"), d)
    assert language_equal(A, E)


def test_case1_runs_the_same_under_the_guards_as_under_the_automaton(tmp_path):
    """issue 25, item 4: ``S_guards.yaml`` drives ``hshc simulate`` (evaluated on line,
    never expanded) and gives case 1 the trace of the monolithic supervisor SUPER.yaml."""
    import subprocess

    pytest.importorskip("pybullet")

    def hshc(*args: str) -> None:
        r = subprocess.run(
            [sys.executable, "-m", "hshc.cli", *args],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=600,
        )
        assert r.returncode == 0, r.stderr[-3000:]

    team, case1 = str(ROOT / "models" / "field_team.yaml"), str(ROOT / "scenarios" / "case1.yaml")
    hshc("synth", team, "--method", "symbolic", "--out", str(tmp_path / "g"))
    hshc("synth", team, "--mode", "monolithic", "--out", str(tmp_path / "m"))
    assert not (tmp_path / "g" / "SUPER.yaml").exists()
    traces = []
    for sup in ("g", "m"):
        out = tmp_path / f"run-{sup}"
        hshc(
            "simulate", case1, "--supervisors", str(tmp_path / sup), "--out", str(out), "--no-plots"
        )
        traces.append((out / "trace.csv").read_bytes())
    assert traces[0] == traces[1]
    assert traces[0].count(b"\n") > 20
