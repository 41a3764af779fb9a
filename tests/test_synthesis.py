"""Synthesis workflows (``hshc.synthesis``) on hand-made automata with predictable outcomes.

The plant is a set of two-state machines ``Mn``: ``i --a_n--> w --b_n--> i`` with ``a_n``
controllable (start) and ``b_n`` uncontrollable (finish), ``i`` marked.  Over these:

* ``Alt`` — M1 and M2 start alternately (a1 a2 a1 ...).  It restricts only controllable
  events, and every closed-loop state can finish both machines and return to
  ``(i, i, 0)``: controllable and nonblocking, so Algorithm 1 uses it directly.
* ``Buf`` — a one-slot buffer (b1 fills, a2 empties).  After ``a1 b1 a1`` the buffer is
  full and M1 can execute the uncontrollable ``b1``: not controllable, shortest witness
  ``a1 b1 a1`` / ``b1`` in product state ``(w,i,f)``; Supcon is needed.
* ``AB`` / ``BA`` on a one-component plant that can do ``a b`` or ``b a`` to a marked
  state: each alone is fine, together they disable both first moves at the unmarked
  initial state, so the supervisors conflict and the centralized supervisor is empty.
"""

from __future__ import annotations

import pytest
from builders import machine

from hshc.des import (
    Automaton,
    DESError,
    StateLimitError,
    is_nonblocking,
    language_equal,
    supcon,
    sync,
)
from hshc.export import read_gen
from hshc.synthesis import (
    SpecInput,
    load_automaton_file,
    modular,
    monolithic,
    output_files,
    report_text,
    spec_name,
    supervisor_name,
    synthesis_json,
    write_files,
)
from hshc.synthesis.io import InputError, content_bytes
from hshc.synthesis.steps import local_plant


def buf() -> Automaton:
    return Automaton.from_lists(
        "Buf", ["e", "f"], ["b1", "a2"], [("e", "b1", "f"), ("f", "a2", "e")], "e", ["e"], ["a2"]
    )


def alt() -> Automaton:
    return Automaton.from_lists(
        "Alt",
        ["0", "1"],
        ["a1", "a2"],
        [("0", "a1", "1"), ("1", "a2", "0")],
        "0",
        ["0"],
        ["a1", "a2"],
    )


def two_ways() -> Automaton:
    """0 --a--> 1 --b--> 3 and 0 --b--> 2 --a--> 4; 3 and 4 marked; all controllable."""
    return Automaton.from_lists(
        "G",
        ["0", "1", "2", "3", "4"],
        ["a", "b"],
        [("0", "a", "1"), ("0", "b", "2"), ("1", "b", "3"), ("2", "a", "4")],
        "0",
        ["3", "4"],
        ["a", "b"],
    )


def order(first: str, second: str) -> Automaton:
    return Automaton.from_lists(
        f"{first.upper()}{second.upper()}",
        ["p0", "p1", "p2"],
        ["a", "b"],
        [("p0", first, "p1"), ("p1", second, "p2")],
        "p0",
        ["p2"],
        ["a", "b"],
    )


M1, M2, M3 = machine(1), machine(2), machine(3)


# ---------------------------------------------------------------------- names
def test_spec_and_supervisor_names():
    assert spec_name("H_A1") == "K_A1"
    assert supervisor_name("H_A1") == "S_A1"
    assert spec_name("Buffer") == "K_Buffer"
    assert supervisor_name("Buffer") == "S_Buffer"


# ---------------------------------------------------------------------- local plant
def test_local_plant_is_the_components_sharing_events():
    assert [c.name for c in local_plant([M1, M2, M3], alt())] == ["M1", "M2"]
    only3 = Automaton.from_lists("Only3", ["0"], ["a3"], [("0", "a3", "0")], "0", ["0"], ["a3"])
    assert [c.name for c in local_plant([M1, M2, M3], only3)] == ["M3"]
    r = modular("t", [M1, M2, M3], [SpecInput("H_O", only3)])
    (s,) = r.specs
    assert s.local_plant == ["M3"]
    assert s.local_size == (2, 2)
    assert "G_SUB_O = Sync(M3)  (2,2)" in r.log


# ---------------------------------------------------------------------- direct
def test_controllable_nonblocking_spec_is_used_directly():
    r = modular("t", [M1, M2, M3], [SpecInput("H_Alt", alt(), ("POL1",))])
    (s,) = r.specs
    assert s.used == "direct"
    assert s.controllable_as_given is True
    assert s.nonblocking_as_given is True
    assert s.counterexample is None
    assert s.direct_matches_supcon is True
    assert s.local_plant == ["M1", "M2"]  # M3 shares no event with Alt
    assert s.local_size == (4, 8)
    assert s.spec.name == "K_Alt"
    assert s.supervisor.name == "S_Alt"
    assert (s.supervisor.n_states, s.supervisor.n_transitions) == (2, 2)
    assert language_equal(s.supervisor, alt())
    assert s.reduced is None
    # after a1 the spec waits for a2, after a2 for a1
    assert s.control_data == {"0": frozenset({"a2"}), "1": frozenset({"a1"})}
    assert r.nonconflicting is True
    assert r.modular_equals_centralized is True
    assert "S_Alt = Edit(K_Alt)  (2,2)" in r.log
    assert "true = Langequal(Sync(G_SUB_Alt,K_Alt),S_Alt)" in r.log


# ---------------------------------------------------------------------- supcon
def test_uncontrollable_spec_gets_supcon_and_a_witness():
    r = modular("t", [M1, M2, M3], [SpecInput("H_Buf", buf())])
    (s,) = r.specs
    assert s.used == "supcon"
    assert s.controllable_as_given is False
    assert s.nonblocking_as_given is True
    assert s.direct_matches_supcon is None
    c = s.counterexample
    assert c is not None
    assert c.string == ("a1", "b1", "a1")
    assert c.event == "b1"
    assert c.state == "(w,i,f)"
    assert str(c) == "after a1 b1 a1 the plant can do uncontrollable 'b1', the spec forbids it"
    S = supcon([M1, M2], buf())
    assert s.supervisor.name == "S_Buf"
    assert (s.supervisor.n_states, s.supervisor.n_transitions) == (S.n_states, S.n_transitions)
    assert (S.n_states, S.n_transitions) == (6, 8)
    assert language_equal(s.supervisor, S)
    # a2 is disabled while the buffer is empty, a1 while it is full and M1 is idle
    assert s.control_data == {
        "(i,i,e)": frozenset({"a2"}),
        "(w,i,e)": frozenset({"a2"}),
        "(i,i,f)": frozenset({"a1"}),
        "(i,w,f)": frozenset({"a1"}),
    }
    assert s.reduced is not None and s.reduced.n_states < s.supervisor.n_states
    assert language_equal(sync(M1, M2, s.reduced), sync(M1, M2, s.supervisor))
    assert "K_BufDAT = Condat(G_SUB_Buf,K_Buf)  Uncontrollable." in r.log
    assert r.nonconflicting is True and r.modular_equals_centralized is True


def test_report_shows_the_witness_and_verdicts():
    r = modular("t", [M1, M2], [SpecInput("H_Buf", buf(), ("POL1",))])
    text = report_text(r, "x.yaml")
    assert text.startswith("# hshc ")
    assert "# input: x.yaml\n" in text
    assert "== H_Buf (policies POL1) ==" in text
    assert (
        "    shortest witness: after  a1 b1 a1  the plant can execute uncontrollable 'b1', "
        "which K_Buf forbids (state (w,i,f))\n"
    ) in text
    assert "  S_Buf    controllable yes, nonblocking yes, supcon\n" in text
    assert "  nonconflicting (plant with all supervisors): yes\n" in text


def test_two_compatible_specs_are_nonconflicting_and_equal_centralized():
    r = modular("t", [M1, M2, M3], [SpecInput("H_Buf", buf()), SpecInput("H_Alt", alt())])
    assert [s.used for s in r.specs] == ["supcon", "direct"]
    assert r.nonconflicting is True
    assert r.modular_equals_centralized is True
    central = supcon([M1, M2, M3], [buf(), alt()])
    assert language_equal(r.centralized, central)
    loop = sync(M1, M2, M3, *r.supervisors)
    assert language_equal(loop, central)


# ---------------------------------------------------------------------- conflict
def test_conflicting_specs():
    G = two_ways()
    r = modular("c", [G], [SpecInput("H_AB", order("a", "b")), SpecInput("H_BA", order("b", "a"))])
    # each alone is controllable and nonblocking with G ...
    assert [s.used for s in r.specs] == ["direct", "direct"]
    assert all(s.nonblocking_as_given for s in r.specs)
    # ... but together they disable both a and b at the unmarked initial state
    assert r.nonconflicting is False
    assert r.modular_equals_centralized is False
    assert r.centralized.is_empty
    assert "false = Nonconflict(PLANT,S_AB,S_BA)" in r.log
    assert "false = Langequal(Sync(PLANT,S_AB,S_BA),S)" in r.log
    doc = synthesis_json(r)
    assert doc["nonconflicting"] is False and doc["modular_equals_centralized"] is False


# ---------------------------------------------------------------------- monolithic
def test_monolithic():
    r = monolithic("t", [M1, M2, M3], [SpecInput("H_Buf", buf()), SpecInput("H_Alt", alt())])
    assert r.mode == "monolithic"
    assert r.modular_equals_centralized is None
    assert r.centralized.name == "SUPER"
    assert r.supervisors == [r.centralized]
    assert language_equal(r.centralized, supcon([M1, M2, M3], [buf(), alt()]))
    assert all(s.used == "supcon" for s in r.specs)
    assert all(s.local_plant == ["M1", "M2", "M3"] for s in r.specs)
    assert [s.controllable_as_given for s in r.specs] == [False, True]
    assert r.nonconflicting is True
    assert r.log[-2:] == [
        "SUPER = Supcon(PLANT,K_Buf&K_Alt)  (12,28)",
        "SUPERDAT = Condat(PLANT,SUPER)  Controllable.",
    ]
    doc = synthesis_json(r)
    assert [s["supervisor"] for s in doc["specs"]] == [
        {"name": "SUPER", "states": 12, "transitions": 28}
    ] * 2
    assert sorted(output_files(r)) == [
        "SUPER.ads",
        "SUPER.dot",
        "SUPER.gen",
        "SUPER.yaml",
        "report.txt",
        "synthesis.json",
    ]


def test_monolithic_and_modular_agree_on_the_centralized_supervisor():
    specs = [SpecInput("H_Buf", buf()), SpecInput("H_Alt", alt())]
    assert language_equal(
        modular("t", [M1, M2, M3], specs).centralized,
        monolithic("t", [M1, M2, M3], specs).centralized,
    )


def test_monolithic_empty_supervisor_is_not_nonconflicting():
    r = monolithic(
        "c", [two_ways()], [SpecInput("H_AB", order("a", "b")), SpecInput("H_BA", order("b", "a"))]
    )
    assert r.centralized.is_empty
    assert r.nonconflicting is False


# ---------------------------------------------------------------------- files, limits
def test_output_files_modular():
    r = modular("t", [M1, M2], [SpecInput("H_Buf", buf()), SpecInput("H_Alt", alt())])
    files = output_files(r, "x.yaml")
    assert sorted(files) == sorted(
        ["report.txt", "synthesis.json"]
        + [
            f"{s}.{e}"
            for s in ("S_Buf", "S_Alt", "S_Buf.reduced")
            for e in ("yaml", "dot", "gen", "ads")
        ]
    )
    again = output_files(r, "x.yaml")  # pure, deterministic
    assert {k: content_bytes(v) for k, v in files.items()} == {
        k: content_bytes(v) for k, v in again.items()
    }
    assert files["report.txt"] == report_text(r, "x.yaml")
    # the reduced supervisor is written as S_Buf.reduced.*, and reloads
    R = read_gen(content_bytes(files["S_Buf.reduced.gen"]).decode())
    assert R.n_states == r.specs[0].reduced.n_states < r.specs[0].supervisor.n_states


def test_max_states_limit():
    with pytest.raises(StateLimitError, match="max_states=3"):
        modular("t", [M1, M2], [SpecInput("H_Buf", buf())], max_states=3)


def test_progress_is_reported():
    seen: list[str] = []
    r = modular("t", [M1, M2], [SpecInput("H_Buf", buf())], progress=seen.append)
    steps = [
        "composing the plant",
        "synthesizing S_Buf",
        "checking nonconflict",
        "computing the centralized supervisor",
    ]
    assert [next(s for s in seen if s.startswith(x)) for x in steps] == [
        "composing the plant (2 components, up to 4 states)",
        "synthesizing S_Buf",
        "checking nonconflict: Sync(PLANT (4 states), 1 supervisors)",
        "computing the centralized supervisor over 4 plant states",
    ]
    # every log line is reported too, with the sizes reached
    assert [s for s in seen if not any(s.startswith(x) for x in steps)] == r.log
    assert "PLANT = Sync(M1,M2)  (4,8)" in seen


def test_spec_without_shared_events_names_the_spec():
    stray = Automaton.from_lists("Stray", ["0"], ["zz"], [("0", "zz", "0")], "0", ["0"], ["zz"])
    with pytest.raises(DESError, match="H_Stray"):
        modular("t", [M1], [SpecInput("H_Stray", stray)])


def test_clashing_supervisor_names_do_not_lose_a_supervisor():
    specs = [SpecInput("H_A", buf()), SpecInput("A", alt())]
    try:
        r = modular("t", [M1, M2], specs)
    except ValueError as e:  # rejecting the clash is a fix too
        assert "S_A" in str(e)
        return
    yamls = [f for f in output_files(r) if f.endswith(".yaml")]
    assert len(yamls) == 2, yamls


def test_load_automaton_file_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_automaton_file(tmp_path / "nope.gen")
    odd = tmp_path / "x.txt"
    odd.write_text("x\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"unknown file kind '\.txt'"):
        load_automaton_file(odd)


def test_write_files_leaves_no_temporary_files(tmp_path):
    written = write_files(tmp_path / "o", {"b.txt": "B\n", "sub/a.txt": "A\n"})
    assert written == [tmp_path / "o" / "b.txt", tmp_path / "o" / "sub" / "a.txt"]
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file()) == [
        "o/b.txt",
        "o/sub/a.txt",
    ]
    assert (tmp_path / "o" / "sub" / "a.txt").read_text(encoding="utf-8") == "A\n"


def test_supervisors_are_nonblocking_with_their_local_plant():
    r = modular("t", [M1, M2, M3], [SpecInput("H_Buf", buf()), SpecInput("H_Alt", alt())])
    for s in r.specs:
        sub = [c for c in (M1, M2, M3) if c.name in s.local_plant]
        assert is_nonblocking(sync(*sub, s.supervisor))
