"""Explanations where the tool decides (issue 29, item 4), drawings within a budget (item 5).

* Conflicting specifications: the report names a minimal set of them (deletion-based)
  with its blocking witness; an empty centralized supervisor is said plainly, and the
  backwards "modular allow less than the centralized supervisor" warning is not given.
* A role bound to a group: the report says its transitions fire on any member.
* Drawings: an SVG whose layout exceeds its time budget is redrawn with a faster layout
  or skipped with a warning, and never left half-written.
"""

from __future__ import annotations

import pytest

from hshc.des import Automaton
from hshc.synthesis import SpecInput, modular, synthesis_json
from hshc.synthesis.report import report_text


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
    assert len(minimal) == 1 and minimal[0]["holds"] is False and minimal[0]["witness"] == []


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
