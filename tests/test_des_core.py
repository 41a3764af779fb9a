"""Unit tests of the DES core: construction errors and each operation on known cases."""

from __future__ import annotations

import numpy as np
import pytest
from builders import line_buffer as buffer
from builders import line_machine as machine

from hshc.des import (
    AlphabetError,
    Automaton,
    AutomatonError,
    NoInitialStateError,
    NondeterminismError,
    StateLimitError,
    UnknownEventError,
    UnknownStateError,
    accessible,
    coaccessible,
    condat,
    controllability_counterexample,
    distinguishing_string,
    is_controllable,
    is_nonblocking,
    isomorphic,
    language_equal,
    meet,
    minstate,
    nonconflicting,
    project,
    selfloop,
    supcon,
    supreduce,
    sync,
    trim,
)


# ------------------------------------------------------------------ construction errors
def test_nondeterministic_transition_is_named():
    with pytest.raises(
        NondeterminismError,
        match=r"state 'a' has two transitions on event 'x' "
        r"\(to 'a' and to 'b'\)",
    ):
        Automaton.from_lists("G", ["a", "b"], ["x"], [("a", "x", "a"), ("a", "x", "b")], "a")


def test_unknown_state_is_named():
    with pytest.raises(UnknownStateError, match=r"transition \(a, x, c\) uses unknown state 'c'"):
        Automaton.from_lists("G", ["a"], ["x"], [("a", "x", "c")], "a")


def test_unknown_event_is_named():
    with pytest.raises(UnknownEventError, match=r"uses unknown event 'y'"):
        Automaton.from_lists("G", ["a"], ["x"], [("a", "y", "a")], "a")


def test_no_initial_state():
    with pytest.raises(NoInitialStateError, match=r"automaton 'G' has no initial state"):
        Automaton.from_lists("G", ["a"], ["x"], [], "")


def test_unknown_initial_and_marked_state():
    with pytest.raises(UnknownStateError, match=r"initial state 'z' is not a state"):
        Automaton.from_lists("G", ["a"], ["x"], [], "z")
    with pytest.raises(UnknownStateError, match=r"marking uses unknown state 'q'"):
        Automaton.from_lists("G", ["a"], ["x"], [], "a", marked=["q"])


def test_duplicate_names():
    with pytest.raises(AutomatonError, match=r"duplicate state name 'a'"):
        Automaton.from_lists("G", ["a", "a"], ["x"], [], "a")
    with pytest.raises(AutomatonError, match=r"duplicate event name 'x'"):
        Automaton.from_lists("G", ["a"], ["x", "x"], [], "a")


def test_from_arrays_validates_indices_and_determinism():
    with pytest.raises(UnknownStateError, match=r"unknown state index 5"):
        Automaton.from_arrays("G", ["x"], [True], 2, 0, [True, False], [0], [0], [5])
    with pytest.raises(NondeterminismError, match=r"state '0' has two transitions on event 'x'"):
        Automaton.from_arrays("G", ["x"], [True], 2, 0, [True, False], [0, 0], [0, 0], [0, 1])


def test_automaton_is_immutable():
    G = machine(1)
    with pytest.raises(ValueError):
        G.src[0] = 1
    with pytest.raises(AttributeError):
        G.name = "other"  # type: ignore[misc]


# ------------------------------------------------------------------ composition
def test_sync_of_many_equals_pairwise():
    parts = [machine(1), buffer(1), machine(2), buffer(2, 2), machine(3)]
    one = sync(*parts)
    pair = parts[0]
    for p in parts[1:]:
        pair = sync(pair, p)
    assert (one.n_states, one.n_transitions) == (pair.n_states, pair.n_transitions)
    assert language_equal(one, pair)
    assert isomorphic(one, pair)


def test_sync_rejects_conflicting_controllability():
    a = Automaton.from_lists("A", ["0"], ["e"], [("0", "e", "0")], "0", ["0"], ["e"])
    b = Automaton.from_lists("B", ["0"], ["e"], [("0", "e", "0")], "0", ["0"], [])
    with pytest.raises(
        AlphabetError,
        match=r"event 'e' is controllable in 'A' but "
        r"uncontrollable in 'B'",
    ):
        sync(a, b)


def test_state_limit_stops_early_with_size():
    parts = [machine(i) for i in range(1, 12)]  # 2^11 = 2048 states
    with pytest.raises(
        StateLimitError,
        match=r"the product of M1, M2, M3, M4, \.\.\. \(11 "
        r"components\) stopped at [\d,]+ states reached "
        r"\(limit max_states=100\); raise it with "
        r"--max-states",
    ):
        sync(*parts, max_states=100)


def test_meet_blocks_events_outside_an_alphabet():
    a = machine(1)
    b = Automaton.from_lists("B", ["0"], ["s1"], [("0", "s1", "0")], "0", ["0"], ["s1"])
    m = meet(a, b)
    assert m.transitions() == [("(idle,0)", "s1", "(busy,0)")]


def test_selfloop_clash_is_an_error():
    with pytest.raises(NondeterminismError, match=r"selfloop on 's1' clashes"):
        selfloop(machine(1), ["s1"])


def test_trim_accessible_coaccessible():
    G = Automaton.from_lists(
        "G",
        ["0", "1", "2", "3"],
        ["a", "b"],
        [("0", "a", "1"), ("1", "b", "0"), ("0", "b", "2"), ("3", "a", "0")],
        "0",
        ["0"],
    )
    assert accessible(G).n_states == 3  # 3 unreachable
    assert coaccessible(G).n_states == 3  # 2 is a deadlock
    assert trim(G).n_states == 2
    assert not is_nonblocking(G)
    assert is_nonblocking(trim(G))


def test_project_and_minstate_of_known_language():
    # (u a)* with u erased is a*, one state
    G = Automaton.from_lists(
        "G", ["0", "1"], ["u", "a"], [("0", "u", "1"), ("1", "a", "0")], "0", ["0"], ["a"]
    )
    P = minstate(project(G, ["a"]))
    assert (P.n_states, P.n_transitions) == (1, 1)
    assert P.marked.all()


def test_minstate_keeps_blocking_states_apart_from_dump():
    # a leads to a blocking state: L = {ε, a}, Lm = {ε}; two states are needed
    G = Automaton.from_lists("G", ["0", "1"], ["a"], [("0", "a", "1")], "0", ["0"])
    M = minstate(G)
    assert M.n_states == 2
    assert language_equal(M, G)


def test_distinguishing_string_is_shortest():
    A = sync(machine(1))
    B = Automaton.from_lists(
        "B",
        ["i", "b", "x"],
        ["s1", "f1"],
        [("i", "s1", "b"), ("b", "f1", "x"), ("x", "s1", "b")],
        "i",
        ["i"],
        ["s1"],
    )
    assert distinguishing_string(A, B) == (["s1", "f1"], "in Lm(A) only")


# ------------------------------------------------------------------ supervisory control
def test_supcon_small_factory_numbers():
    """Wonham's small factory (two machines, buffer of 1): the classic 6-state supervisor."""
    m1, m2 = machine(1), machine(2)
    S = supcon([m1, m2], buffer(1))
    assert (S.n_states, S.n_transitions) == (6, 8)
    assert is_controllable([m1, m2], S)
    assert is_nonblocking(S)


def test_supcon_transfer_line_sizes():
    """TL(4, 2): the sizes libFAUDES and TCT agree on (see benchmarks/)."""
    ms = [machine(i) for i in range(1, 5)]
    bs = [buffer(i, 2) for i in range(1, 4)]
    S = supcon(ms, bs)
    assert (S.n_states, S.n_transitions) == (250, 720)


def test_supcon_rejects_foreign_spec_events():
    K = Automaton.from_lists("K", ["0"], ["zz"], [], "0", ["0"])
    with pytest.raises(AlphabetError, match=r"specification uses event 'zz' that no plant"):
        supcon(machine(1), K)


def test_supcon_empty_when_uncontrollable_cannot_be_stopped():
    m = machine(1)
    K = Automaton.from_lists(
        "K", ["0", "1"], ["s1", "f1"], [("0", "s1", "1")], "0", ["0"], ["s1"]
    )  # forbids f1 after s1, and f1 is uncontrollable
    S = supcon(m, K)
    assert (S.n_states, S.n_transitions) == (1, 0)  # only idle: s1 is disabled
    assert condat(m, S) == {"(idle,0)": frozenset({"s1"})}


def test_counterexample_names_event_and_string():
    m1, m2 = machine(1), machine(2)
    cex = controllability_counterexample([m1, m2], buffer(1))
    assert cex is not None
    assert cex.event == "f1"
    assert cex.string == ("s1", "f1", "s1")
    assert not is_controllable([m1, m2], buffer(1))


def test_nonconflicting_detects_conflict():
    a = Automaton.from_lists(
        "A", ["0", "1"], ["x", "y"], [("0", "x", "1"), ("1", "y", "0")], "0", ["0"], ["x", "y"]
    )
    b = Automaton.from_lists("B", ["0", "1"], ["x", "y"], [("0", "x", "1")], "0", ["1"], ["x", "y"])
    assert not nonconflicting(a, b)
    assert nonconflicting(a, a)


def test_supreduce_small_factory_is_two_states_and_exact():
    m1, m2 = machine(1), machine(2)
    S = supcon([m1, m2], buffer(1))
    R = supreduce([m1, m2], S)
    assert R.n_states == 2  # the buffer itself is a reduced supervisor
    assert language_equal(sync(m1, m2, R), sync(m1, m2, S))


def test_empty_automaton_everywhere():
    E = Automaton.empty("E", ["a"], [True])
    assert E.is_empty and is_nonblocking(E)
    assert trim(E).is_empty and minstate(E).is_empty
    assert language_equal(E, Automaton.empty("F", ["a"], [True]))
    assert sync(E, machine(1)).is_empty
    assert np.array_equal(E.marked, np.empty(0, bool))


# ----------------------------------------------------------------------------- issue 14
def _one():
    return Automaton.from_lists(
        "A", ["s", "t"], ["a", "b"], [("s", "a", "t")], "s", ["s"], controllable=["a"]
    )


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"initial": 5}, UnknownStateError, "initial state 5 is not a state"),
        ({"events": ("x", "x")}, AutomatonError, "duplicate event name 'x'"),
        ({"controllable": np.array([True])}, AutomatonError, "attribute arrays do not match"),
        (
            {"marked": np.array([True, False, True])},
            AutomatonError,
            "attribute arrays do not match",
        ),
        ({"state_names": ("p", "p")}, AutomatonError, "duplicate state name 'p'"),
        ({"dst": np.array([7])}, UnknownStateError, "unknown state index 7"),
    ],
)
def test_replace_validates_every_rule(change, error, message):
    with pytest.raises(error, match=message):
        _one().replace(**change)


def test_replace_keeps_a_valid_automaton_valid():
    A = _one()
    assert A.replace(name="B").name == "B" and A.replace(initial=1).initial == 1


def test_alphabet_beyond_the_event_dtype_is_a_clear_error():
    from hshc.des.automaton import MAX_EVENTS, AlphabetError

    events = [f"e{i}" for i in range(MAX_EVENTS + 1)]
    with pytest.raises(AlphabetError, match=rf"{MAX_EVENTS + 1} events; at most {MAX_EVENTS}"):
        Automaton.from_arrays("big", events, [True] * len(events), 1, 0, [True], [0], [0], [0])


def test_an_empty_factor_gives_an_empty_product_not_an_index_error():
    """Regression (found by the partial-observation tests): supcon with an empty
    specification raised IndexError in the product's marking."""
    from hshc.des import meet, supcon, sync

    G = Automaton.from_lists("G", ["a"], ["x"], [("a", "x", "a")], "a", ["a"], controllable=["x"])
    E = Automaton.empty("E", ["x"], [True])
    for A in (supcon(G, E), sync(G, E), sync(E, G), meet(G, E)):
        assert A.is_empty and A.events == ("x",)
