"""Graphviz DOT drawing: golden text, escaping, determinism, and rendering with dot."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from strategies import automata

from hshc.des.automaton import Automaton, UnknownEventError, UnknownStateError
from hshc.export import DotRenderError, render, to_dot

GOLDEN = Path(__file__).parent / "golden"
HAVE_DOT = shutil.which("dot") is not None


def cell() -> Automaton:
    """Two robots share a charger; parallel and uncontrollable edges, a marked state."""
    return Automaton.from_lists(
        "cell",
        ["idle", "charging", "flying"],
        ["dock", "undock", "take_off", "land", "low_batt"],
        [
            ("idle", "dock", "charging"),
            ("charging", "undock", "idle"),
            ("idle", "take_off", "flying"),
            ("flying", "land", "idle"),
            ("flying", "low_batt", "idle"),
        ],
        "idle",
        ["idle", "charging"],
        controllable=["dock", "undock", "take_off"],
    )


def test_dot_golden():
    text = to_dot(
        cell(), disabled={"idle": {"take_off", "dock"}, "flying": set()}, title="charging cell"
    )
    path = GOLDEN / "cell.dot"
    if os.environ.get("HSHC_REGEN_GOLDEN"):
        path.write_text(text, encoding="utf-8")
    assert text == path.read_text(encoding="utf-8")


def test_dot_structure():
    text = to_dot(cell())
    assert "init [shape=point, style=invis];\n  init -> s0;" in text
    assert 's0 [label="idle", shape=doublecircle];' in text
    assert 's2 [label="flying"];' in text
    # land and low_batt are both uncontrollable flying -> idle: merged into one dashed edge
    assert 's2 -> s0 [label="land, low_batt", style=dashed];' in text
    assert 's0 -> s2 [label="take_off"];' in text
    assert "red" not in text


def test_dot_keeps_controllable_and_uncontrollable_edges_apart():
    A = Automaton.from_lists(
        "m",
        ["a", "b"],
        ["c1", "u1", "c2"],
        [("a", "c1", "b"), ("a", "u1", "b"), ("a", "c2", "b")],
        "a",
        controllable=["c1", "c2"],
    )
    text = to_dot(A)
    assert 's0 -> s1 [label="c1, c2"];' in text
    assert 's0 -> s1 [label="u1", style=dashed];' in text


def test_dot_escapes_names():
    A = Automaton.from_lists(
        'say "hi"',
        ['a"b', "c\\d", "e\nf"],
        ['x"y', "z\\"],
        [('a"b', 'x"y', "c\\d"), ("c\\d", "z\\", "e\nf")],
        'a"b',
    )
    text = to_dot(A, disabled={'a"b': ['x"y']})
    assert text.startswith('digraph "say \\"hi\\"" {')
    assert 's0 [label="a\\"b"];' in text
    assert 's1 [label="c\\\\d"];' in text
    assert 's2 [label="e\\nf"];' in text
    assert 's1 -> s2 [label="z\\\\", style=dashed];' in text
    assert 'label="✕ x\\"y"' in text


def test_dot_empty_automaton():
    text = to_dot(Automaton.empty("E", ["a"], [True]))
    assert "init" not in text and text.endswith("}\n")


def test_dot_disabled_errors():
    with pytest.raises(UnknownStateError, match="has no state 'nowhere'"):
        to_dot(cell(), disabled={"nowhere": {"dock"}})
    with pytest.raises(UnknownEventError, match="has no event 'warp'"):
        to_dot(cell(), disabled={"idle": {"warp"}})


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(automata(max_states=6, max_events=5))
def test_dot_is_deterministic_and_complete(A):
    text = to_dot(A)
    assert text == to_dot(A)
    assert text.count(" -> ") - 1 <= A.n_transitions  # merged edges, plus the init arrow
    labels = "".join(line for line in text.splitlines() if " -> s" in line)
    for e in set(A.events[int(j)] for j in A.evt):
        assert e in labels
    assert text.count("doublecircle") == int(A.marked.sum())


@pytest.mark.skipif(not HAVE_DOT, reason="graphviz not installed")
def test_render_svg(tmp_path):
    out = render(to_dot(cell(), disabled={"idle": {"dock"}}), "svg", tmp_path / "cell.svg")
    svg = out.read_text()
    assert "<svg" in svg and "take_off" in svg and "✕ dock" in svg


@pytest.mark.skipif(not HAVE_DOT, reason="graphviz not installed")
def test_render_reports_dot_errors(tmp_path):
    with pytest.raises(DotRenderError, match=r"dot -Tsvg failed \(exit 1\): .*syntax error"):
        render("digraph { a -> ", "svg", tmp_path / "x.svg")


def test_render_without_graphviz(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # a PATH with no dot on it
    with pytest.raises(DotRenderError, match="install graphviz .*apt-get install graphviz"):
        render(to_dot(cell()), "svg", tmp_path / "x.svg")
