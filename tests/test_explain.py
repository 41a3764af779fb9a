"""Explanations where the tool decides (issue 29, item 4), drawings within a budget (item 5).

* Conflicting specifications: the report names a minimal set of them (deletion-based)
  with its blocking witness; an empty centralized supervisor is said plainly, and the
  backwards "modular allow less than the centralized supervisor" warning is not given.
* A role bound to a group: the report says its transitions fire on any member.
* Drawings: an SVG whose layout exceeds its time budget is redrawn with a faster layout
  or skipped with a warning, and never left half-written.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from hshc.cli import app
from hshc.des import Automaton
from hshc.export import DotTimeoutError, has_graphviz, render_within, to_dot
from hshc.model import load_system
from hshc.synthesis import SpecInput, modular, output_files, synthesis_json, synthesize
from hshc.synthesis.report import report_text

ROOT = Path(__file__).resolve().parents[1]


def two_ways() -> Automaton:
    """Two machines' worth of order: ``a b`` or ``b a`` to a marked state; ``c`` free."""
    return Automaton.from_lists(
        "G",
        ["0", "1", "2", "3", "4"],
        ["a", "b", "c"],
        [
            ("0", "a", "1"),
            ("0", "b", "2"),
            ("1", "b", "3"),
            ("2", "a", "4"),
            ("3", "c", "3"),
            ("4", "c", "4"),
        ],
        "0",
        ["3", "4"],
        ["a", "b", "c"],
    )


def order(first: str, second: str, *, idle_marked: bool = False) -> Automaton:
    return Automaton.from_lists(
        f"{first.upper()}{second.upper()}",
        ["p0", "p1", "p2"],
        ["a", "b"],
        [("p0", first, "p1"), ("p1", second, "p2")],
        "p0",
        ["p0", "p2"] if idle_marked else ["p2"],
        ["a", "b"],
    )


def free(name: str, event: str) -> Automaton:
    """A specification that allows everything over ``event`` (never conflicts)."""
    return Automaton.from_lists(name, ["0"], [event], [("0", event, "0")], "0", ["0"], [event])


# ------------------------------------------------------------------ item 4a
@pytest.mark.parametrize("where", [0, 1, 2])
def test_minimal_conflicting_set_names_exactly_the_pair_with_a_witness(where):
    specs = [SpecInput("H_AB", order("a", "b")), SpecInput("H_BA", order("b", "a"))]
    specs.insert(where, SpecInput("H_C", free("C", "c")))
    r = modular("c", [two_ways()], specs)
    assert r.nonconflicting is False
    assert r.conflict_specs == ("H_AB", "H_BA")  # H_C, wherever it is, is dropped
    assert r.conflict_specs_witness == ()  # blocked at the start
    text = report_text(r)
    assert (
        "  conflicting specifications (a minimal set: without any one of them the rest "
        "are nonconflicting): H_AB, H_BA\n"
        "    shortest witness (after it no marked state can be reached): ε\n"
    ) in text
    # the centralized supervisor is empty: said plainly, and not the backwards warning
    assert r.centralized.is_empty
    assert "admit no nonblocking behaviour" in text
    assert not any("allow less" in w for w in r.warnings)
    assert any("H_AB and H_BA conflict" in w for w in r.warnings)
    doc = synthesis_json(r)
    minimal = [c for c in doc["checks"] if c["subject"] == "PLANT,S_AB,S_BA"]
    assert [(c["check"], c["holds"], c["witness"]) for c in minimal] == [
        ("conflicting (a minimal set)", True, [])
    ]
    assert [c["holds"] for c in doc["checks"] if c["check"] == "nonconflicting"] == [False]


def test_minimal_set_with_a_nonempty_witness():
    """A conflict reached after a prefix: the witness of the minimal set is that prefix.

    ``d`` leads straight to the marked state, so the start is not blocking; after ``c``
    AB and BA disable both ``a`` and ``b``."""
    G = Automaton.from_lists(
        "G", ["s", "0", "1", "2", "3"], ["a", "b", "c", "d"],
        [("s", "c", "0"), ("s", "d", "3"), ("0", "a", "1"), ("0", "b", "2"),
         ("1", "b", "3"), ("2", "a", "3")],
        "s", ["3"], ["a", "b", "c", "d"],
    )  # fmt: skip
    specs = [
        SpecInput("H_AB", order("a", "b", idle_marked=True)),
        SpecInput("H_C", free("C", "c")),
        SpecInput("H_BA", order("b", "a", idle_marked=True)),
    ]
    r = modular("m", [G], specs, centralized=False)
    assert r.nonconflicting is False and r.conflict_witness == ("c",)
    assert r.conflict_specs == ("H_AB", "H_BA")
    assert r.conflict_specs_witness == ("c",)
    assert "specifications H_AB and H_BA conflict (a minimal set; after c no" in r.warnings[0]


def test_no_minimal_set_when_nonconflicting():
    r = modular("ok", [two_ways()], [SpecInput("H_AB", order("a", "b"))])
    assert r.nonconflicting and r.conflict_specs == () and r.conflict_specs_witness is None
    assert "conflicting specifications" not in report_text(r)


# ------------------------------------------------------------------ item 4b
def test_role_bound_to_a_group_fires_on_any_member():
    sysm = load_system(ROOT / "models/factory/factory.yaml", {"n_m2": "2"})
    assert [s.roles for s in sysm.specs] == [(("m2", ("m2_1", "m2_2")),)]
    for mode in ("modular", "monolithic"):
        text = report_text(synthesize(sysm, mode=mode))
        assert (
            "  role m2 -> any of m2_1, m2_2: a transition on m2.start fires on whichever "
            "member's event comes first (m2_1.start or m2_2.start), and so for every m2.* "
            "event\n"
        ) in text, mode
    # a role bound to one instance (m1, and m2 -> all with n_m2 = 1) gets no such line
    one = load_system(ROOT / "models/factory/factory.yaml")
    assert [s.roles for s in one.specs] == [()]
    assert "  role " not in report_text(synthesize(one))


# ------------------------------------------------------------------ item 5: drawings
needs_dot = pytest.mark.skipif(not has_graphviz(), reason="Graphviz is not installed")
FACTORY = ROOT / "models/factory/factory.yaml"


@needs_dot
def test_render_within_a_tiny_budget_times_out():
    text = to_dot(two_ways())
    with pytest.raises(DotTimeoutError, match="ran longer than"):
        render_within(text, "svg", 1e-6)
    data, layout = render_within(text, "svg", 60.0)
    assert layout == "dot" and b"<svg" in data


@needs_dot
def test_large_drawings_go_straight_to_the_fast_layout(monkeypatch):
    import hshc.export.dot as dot

    monkeypatch.setattr(dot, "FAST_LAYOUT_EDGES", 0)
    data, layout = dot.render_within(to_dot(two_ways()), "svg", 60.0)
    assert layout == "sfdp" and b"<svg" in data
    res = synthesize(load_system(FACTORY))
    files = output_files(res, svg=True, svg_budget=60.0)
    assert "S_Buffer.svg: laid out with sfdp (straight edges)" in files["report.txt"]
    assert "<svg" in files["S_Buffer.svg"]  # type: ignore[operator]


@needs_dot
def test_a_drawing_over_budget_is_skipped_with_a_warning_and_no_file(tmp_path):
    res = synthesize(load_system(FACTORY))
    said: list[str] = []
    warned: list[str] = []
    files = output_files(res, svg=True, svg_budget=1e-6, progress=said.append, warnings=warned)
    assert not any(k.endswith(".svg") for k in files)
    assert "S_Buffer.dot" in files  # the DOT text is still written
    assert said[0].startswith("drawing 1/") and "(8 states, 13 transitions)" in " ".join(said)
    assert (
        "S_Buffer.svg not written: its layout ran over the drawing budget of 1e-06 s "
        "(8 states, 13 transitions)"
    ) in warned[0]
    assert warned[0] in files["report.txt"]  # type: ignore[operator]
    # the command: a warning on stderr, no .svg (nor a partial one) in the folder
    out = tmp_path / "out"
    r = CliRunner().invoke(
        app, ["synth", str(FACTORY), "--out", str(out), "--svg", "--svg-budget", "0.000001"]
    )
    assert r.exit_code == 0, r.output
    assert "warning: S_Buffer.svg not written: its layout ran over" in r.output
    left = sorted(p.name for p in out.rglob("*"))
    assert not any(".svg" in n or "stage" in n for n in left), left
    assert "S_Buffer.dot" in left
    r = CliRunner().invoke(app, ["synth", str(FACTORY), "--out", str(out), "--svg-budget", "0"])
    assert r.exit_code == 2 and "--svg-budget 0: must be more than 0 seconds" in r.output
