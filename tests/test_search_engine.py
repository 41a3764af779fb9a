"""One shortest-string engine (hshc.des.search, issue 14): distinguishing_string and
review.witness.Product are thin wrappers of search_pairs, and give the same witnesses as
the separate searches they replace (tests/legacy_search.py, copied from before)."""

from __future__ import annotations

import legacy_search as old
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import automata

from hshc.des import Automaton, StateLimitError, distinguishing_string, language_equal
from hshc.des.search import pair_tables, search_pairs
from hshc.review.witness import Product, new_strings

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# over a shared alphabet (most pairs agree on a prefix) and over overlapping ones
SHARED = st.lists(st.sampled_from("abc"), min_size=1, max_size=3, unique=True)
pairs = st.one_of(
    SHARED.flatmap(
        lambda ev: st.tuples(
            automata(max_states=5, alphabet=ev, name="A"),
            automata(max_states=5, alphabet=ev, name="B"),
        )
    ),
    st.tuples(
        automata(max_states=5, max_events=3, name="A"),
        automata(max_states=5, max_events=3, name="B"),
    ),
)


@SETTINGS
@given(pairs, st.booleans(), st.booleans())
def test_distinguishing_string_is_the_old_one(ab, marked, inclusion):
    A, B = ab
    assert distinguishing_string(
        A, B, marked=marked, inclusion=inclusion
    ) == old.distinguishing_string(A, B, marked=marked, inclusion=inclusion)


@SETTINGS
@given(pairs, st.booleans(), st.booleans())
def test_review_witnesses_are_the_old_ones(ab, marked, reverse):
    A, B = ab
    if A.is_empty or B.is_empty:
        return
    new, was = Product(A, B), old.Product(A, B)
    assert new.n_states == was.n_states and new.equal == was.equal
    assert new.witnesses(4, marked=marked, reverse=reverse) == was.witnesses(
        4, marked=marked, reverse=reverse
    )


def test_a_witness_is_a_shortest_string_where_the_languages_differ():
    """Not only "as before": the string is in exactly one language, and no shorter one."""
    A = Automaton.from_lists(
        "A",
        ["0", "1", "2"],
        ["a", "b"],
        [("0", "a", "1"), ("1", "a", "2"), ("2", "b", "2")],
        "0",
        ["2"],
    )
    B = Automaton.from_lists(
        "B", ["0", "1"], ["a", "b"], [("0", "a", "1"), ("1", "a", "1")], "0", ["1"]
    )
    assert distinguishing_string(A, B) == (["a"], "in Lm(B) only")
    assert distinguishing_string(A, B, marked=False) == (["a", "a", "a"], "in L(B) only")
    assert distinguishing_string(A, B, marked=False, inclusion=True) == (
        ["a", "a", "b"],
        "in L(A) only",
    )
    assert not language_equal(A, B, marked=False)
    assert new_strings(A, B, 2) == [("a", "a", "b")]


def test_the_search_keeps_its_bfs_tree():
    A = Automaton.from_lists(
        "A",
        ["0", "1", "2"],
        ["a", "b"],
        [("0", "a", "1"), ("1", "b", "2"), ("0", "b", "2")],
        "0",
        [],
    )
    tA, tB = pair_tables(A, A, A.events)
    found = search_pairs(tA, tB, 0, 0, A.events)
    assert [found.string_to(i) for i in range(len(found.codes))] == [[], ["a"], ["b"]]
    assert found.stopped is None
    stop = search_pairs(
        tA, tB, 0, 0, A.events, on_level=lambda codes, ids: int(ids[-1]) if len(codes) > 1 else None
    )
    assert stop.stopped == 2 and len(stop.codes) == 3


def test_the_limit_message_is_the_old_one():
    ring = Automaton.from_lists(
        "R",
        [str(i) for i in range(30)],
        ["a"],
        [(str(i), "a", str((i + 1) % 30)) for i in range(30)],
        "0",
        [],
    )
    msgs = []
    for make in (Product, old.Product):
        with pytest.raises(StateLimitError) as err:
            make(ring, ring.renamed("S"), 10)
        msgs.append(str(err.value))
    assert msgs[0] == msgs[1]
    assert "comparing 'R' with 'S': the product passed max_states=10" in msgs[0]


def test_a_large_pair_space_uses_the_sorted_set():
    """Pair spaces beyond the bitmap's size take the sorted-array path: same witness."""
    import hshc.des.search as search

    A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1"), ("1", "a", "0")], "0", ["0"])
    B = Automaton.from_lists(
        "B", ["0", "1", "2"], ["a"], [("0", "a", "1"), ("1", "a", "2"), ("2", "a", "0")], "0", ["0"]
    )
    want = distinguishing_string(A, B)
    small, search.DENSE_PAIRS = search.DENSE_PAIRS, 0
    try:
        assert distinguishing_string(A, B) == want == (["a", "a"], "in Lm(A) only")
    finally:
        search.DENSE_PAIRS = small
    assert np.array_equal(Product(A, B).a, old.Product(A, B).a)
