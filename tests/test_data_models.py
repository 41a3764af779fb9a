"""Variables in plants and specifications (issue 25): located errors, exact expansion,
and POL3 counted in the field team (models/field_team_pol3.yaml)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hshc.des import supcon, sync
from hshc.model import load_model, load_system, validate_path
from hshc.model.errors import ModelError
from hshc.synthesis import synthesize

ROOT = Path(__file__).resolve().parents[1]

COUNTER = """\
kind: automaton
name: C
vars:
  n: {type: int, range: [0, 2], init: 0}
  full: {type: bool}
events:
  - {name: inc, controllable: true}
  - {name: reset, controllable: false}
states:
  - {name: s, initial: true, marked: true}
transitions:
  - {from: s, event: inc, to: s, guard: "n < 2", updates: {n: "n + 1", full: "n + 1 == 2"}}
  - {from: s, event: reset, to: s, guard: full, updates: {n: 0, full: false}}
"""


def _write(tmp_path: Path, text: str, name: str = "m.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_counter_expands_to_location_times_valuation(tmp_path):
    m = load_model(_write(tmp_path, COUNTER))
    a, layout = m.expanded()
    assert a.n_states == 3 and a.n_transitions == 3
    assert list(a.state_names or ()) == [
        "s{n=0,full=false}",
        "s{n=1,full=false}",
        "s{n=2,full=true}",
    ]
    assert layout is not None and layout.states == ((0, (0, 0)), (0, (1, 0)), (0, (2, 1)))
    assert sorted(a.transitions()) == sorted(
        [
            ("s{n=0,full=false}", "inc", "s{n=1,full=false}"),
            ("s{n=1,full=false}", "inc", "s{n=2,full=true}"),
            ("s{n=2,full=true}", "reset", "s{n=0,full=false}"),
        ]
    )


def _messages(path: Path) -> list[str]:
    return [str(d) for d in validate_path(path)]


def test_overflow_is_an_error_at_the_update(tmp_path):
    text = COUNTER.replace('guard: "n < 2", ', "")
    p = _write(tmp_path, text)
    (msg,) = _messages(p)
    line = text.splitlines().index(next(x for x in text.splitlines() if "event: inc" in x)) + 1
    assert msg.startswith(f"{p}:{line}:")
    assert "update of 'n' gives 3, outside its range [0, 2]" in msg


@pytest.mark.parametrize(
    ("old", "new", "want"),
    [
        ("updates: {n: 0, full: false}", "updates: {m: 0}", "update of unknown variable 'm'"),
        ('"n + 1 == 2"', '"n + 1"', "update of 'full': expression must be a boolean"),
        ("guard: full,", 'guard: "n",', "guard: expression must be a boolean"),
        ("range: [0, 2], init: 0", "range: [0, 2], init: 5", "outside its range [0, 2]"),
        ("range: [0, 2], init: 0", "init: 0", "needs a 'range: [low, high]'"),
        ('guard: "n < 2"', 'guard: "n < 2 + __x"', "guard: name '__x' is not allowed"),
        ("guard: full,", 'guard: "n >= 0",', "nondeterministic"),
    ],
)
def test_located_errors(tmp_path, old, new, want):
    text = COUNTER.replace(old, new)
    if want == "nondeterministic":  # two reset transitions whose guards overlap
        text += '  - {from: s, event: reset, to: s, guard: "n == 2", updates: {n: 1}}\n'
    assert text != COUNTER
    msgs = _messages(_write(tmp_path, text))
    assert any(want in m for m in msgs), msgs
    assert all(m.startswith(str(tmp_path)) and m.split(":")[1].isdigit() for m in msgs)


def test_expression_language_is_not_eval(tmp_path):
    text = COUNTER.replace('"n < 2"', "\"__import__('os').system('true')\"")
    msgs = _messages(_write(tmp_path, text))
    assert msgs and all("not allowed" in m or "function" in m for m in msgs), msgs


def test_qualified_names_only_when_allowed():
    from hshc.model.expr import ExpressionError, parse_expression

    g = parse_expression(
        "uav.A3 and H_A3.finished >= 2", {"uav.A3": "bool", "H_A3.finished": "real"}
    )
    assert g.evaluate({"uav.A3": True, "H_A3.finished": 2.0}) is True
    with pytest.raises(ExpressionError, match="attribute access"):
        parse_expression("uav.A4", {"uav.A3": "bool"})


# ------------------------------------------------------------------ POL3 counted
def _pol3(n: int):
    return load_system(ROOT / "models/field_team_pol3.yaml", {"n_ugv": n})


@pytest.mark.parametrize("n", [1, 2, 3])
def test_pol3_findings(n):
    S = _pol3(n)
    h = next(s for s in S.specs if s.name == "H_A3")
    assert h.layout is not None and h.layout.variables[0].hi == n
    assert h.automaton.n_states == 2 * n + 3  # m1, m2, m5 once; m3, m4 per count 0..n-1
    r = synthesize(S)
    used = {s.name: s.used for s in r.specs}
    assert used["H_A3"] == "direct" and used["H_B2"] == "direct"
    assert all(used[f"H_B1_ugv{k}"] == "direct" for k in range(1, n + 1))
    assert used["H_A1"] == used["H_A2"] == "supcon"
    assert used["H_B3"] == ("direct" if n == 1 else "supcon")
    assert r.nonconflicting is True and r.modular_equals_centralized is True


def test_team_wide_h_b1_conflicts_with_counting(tmp_path):
    """Why field_team_pol3 replicates H_B1: with the team-wide H_B1 the first completion
    stops every UGV, and the counting H_A3 then waits for ever."""
    text = (ROOT / "models/field_team_pol3.yaml").read_text()
    text = text.replace(
        '{name: "H_B1_{instance}", file: ../specs/h_b1.yaml, bind: {uav: uav}, for_each: ugv}',
        "{name: H_B1, file: ../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}",
    )
    p = ROOT / "models" / ".tmp_team_wide_b1.yaml"
    try:
        p.write_text(text)
        r = synthesize(load_system(p, {"n_ugv": 2}))
    finally:
        p.unlink()
    assert r.nonconflicting is False


def _lands_after(S, finishes: int) -> bool:
    """Whether the supervised team can land after exactly ``finishes`` UGV completions
    of one mission (the centralized supervisor's language)."""
    plant = sync(*S.components)
    K = sync(*(s.automaton for s in S.specs))
    sup = supcon(plant, K)
    # breadth-first over supervisor states with the number of completions so far
    start = (sup.initial, 0)
    seen, todo = {start}, [start]
    land = next(i for i, e in enumerate(sup.events) if e == "uav.land")
    while todo:
        q, k = todo.pop()
        for src, ev, dst in zip(sup.src.tolist(), sup.evt.tolist(), sup.dst.tolist(), strict=True):
            if src != q:
                continue
            name = sup.events[ev]
            if ev == land and 0 < k:
                if k == finishes:
                    return True
                continue
            nk = k + name.endswith(".finish_mission") * name.startswith("ugv")
            if nk <= S.parameters["n_ugv"] and (dst, nk) not in seen:
                seen.add((dst, nk))
                todo.append((dst, nk))
    return False


def test_uav_lands_only_after_all_ugvs_completed():
    S = _pol3(2)
    assert _lands_after(S, 2)
    assert not _lands_after(S, 1)


def test_standalone_spec_with_a_parameter_bound_needs_the_system():
    m = load_model(ROOT / "specs/h_a3_count.yaml")
    with pytest.raises(ModelError, match="range bound 'n_ugv'.*no such system parameter"):
        m.to_automaton()


def test_paper_team_unchanged():
    """field_team.yaml keeps the paper's H_A3 (first completion): its findings stand."""
    r = synthesize(load_system(ROOT / "models/field_team.yaml"))
    assert r.nonconflicting and r.modular_equals_centralized


def test_plant_with_variables_in_a_system(tmp_path):
    _write(tmp_path, COUNTER, "c.yaml")
    _write(
        tmp_path,
        """\
kind: specification
name: K
events: [c.inc]
states: [{name: k, initial: true, marked: true}]
transitions: [{from: k, event: c.inc, to: k}]
""",
        "k.yaml",
    )
    sysf = _write(
        tmp_path,
        """\
kind: system
name: T
instances: [{name: c, model: c.yaml}]
specifications: [{name: K, file: k.yaml, bind: {c: c}}]
""",
        "t.yaml",
    )
    S = load_system(sysf, root=tmp_path)
    assert S.components[0].n_states == 3 and "c" in S.layouts
    assert S.components[0].events == ("c.inc", "c.reset")
