"""The shortest-string engine: one breadth-first search over the product of two automata.

:func:`search_pairs` explores the reachable pairs ``(a, b)`` of two automata that both
enable an event, level by level, and keeps the BFS tree (the parent pair and event of
every pair found), so the string to any pair is a shortest one.  Two hooks decide, as
the search goes, whether it has found what it looks for:

* ``on_level(codes, ids)`` sees every new level (the initial pair first);
* ``on_expand(ids, ta, tb)`` sees the successor rows of both automata for the frontier
  before it is expanded.

Either hook returns ``None`` to go on, or a value that ends the search.  Its users are
thin wrappers:

* :func:`hshc.des.ops.distinguishing_string` (and ``language_equal``,
  ``is_sublanguage``): stops at the first pair where the languages differ;
* :class:`hshc.review.witness.Product`: the whole reachable product, for the K
  shortest strings of a review.

:func:`hshc.des.product.explore` is the n-ary explorer of composition and synthesis;
the shortest strings it yields (controllability counterexamples) are read from its own
BFS tree with :meth:`hshc.des.product.Exploration.string_to`.

Order: a level is the successors of the frontier taken event by event (event index
order), frontier position within an event, first occurrence kept.  This fixes every
witness: the same inputs give the same strings.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .automaton import IDX, Automaton, StateLimitError
from .memory import check_memory, memory_limit

__all__ = ["PairSearch", "pair_tables", "search_pairs"]

#: Pair spaces up to this many codes are told apart with a dense bitmap (64 MB at most).
DENSE_PAIRS = 1 << 26

LevelHook = Callable[[np.ndarray, np.ndarray], Any]
ExpandHook = Callable[[np.ndarray, np.ndarray, np.ndarray], Any]


@dataclass
class PairSearch:
    """What :func:`search_pairs` found: the pairs in BFS order and their BFS tree.

    Attributes
    ----------
    events : sequence of str
        Event ``i`` of the tables is ``events[i]``.
    n_b : int
        States of the second automaton: pair ``(a, b)`` has code ``a * n_b + b``.
    codes : numpy.ndarray
        The code of every pair found, in BFS order (pair 0 is the initial one).
    parent, parent_event : numpy.ndarray
        The pair each was first reached from and by which event (-1 for pair 0).
    stopped : object
        What the hook that ended the search returned (None: the search ran out).
    """

    events: Sequence[str]
    n_b: int
    codes: np.ndarray
    parent: np.ndarray
    parent_event: np.ndarray
    stopped: Any = None

    def string_to(self, i: int) -> list[str]:
        """A shortest string from the initial pair to pair ``i``.

        Parameters
        ----------
        i : int
            Index of a pair (its position in :attr:`codes`).
        """
        out = []
        while self.parent[i] >= 0:
            out.append(self.events[int(self.parent_event[i])])
            i = int(self.parent[i])
        return out[::-1]


def pair_tables(
    A: Automaton, B: Automaton, events: Sequence[str], dtype: type = IDX
) -> tuple[np.ndarray, np.ndarray]:
    """Dense successor tables of ``A`` and ``B`` over ``events`` (-1: not enabled).

    Parameters
    ----------
    A, B : Automaton
        Their events must all be in ``events``; an event missing from one's alphabet
        is never enabled by it.
    events : sequence of str
        The columns, in order.
    dtype : numpy dtype
        Of the tables (state indices).
    """
    index = {e: i for i, e in enumerate(events)}
    out = []
    for X in (A, B):
        tb: np.ndarray = np.full((X.n_states, len(events)), -1, dtype=dtype)
        col = np.array([index[e] for e in X.events], dtype=np.int64)
        if X.n_events and X.n_states:
            tb[:, col] = X.delta()
        out.append(tb)
    return out[0], out[1]


class _Seen:
    """The pair codes found so far: a bitmap for small pair spaces, else a sorted array."""

    def __init__(self, space: int, first: np.ndarray) -> None:
        self.map = np.zeros(space, dtype=bool) if space <= DENSE_PAIRS else None
        self.sorted = np.empty(0, dtype=np.int64)
        self.add(first)

    def add(self, codes: np.ndarray) -> None:
        if self.map is not None:
            self.map[codes] = True
        else:
            self.sorted = np.sort(np.concatenate([self.sorted, codes]))

    def fresh(self, codes: np.ndarray) -> np.ndarray:
        """Whether each code is new."""
        if self.map is not None:
            return ~self.map[codes]
        s = self.sorted
        if not len(s) or not len(codes):
            return np.ones(len(codes), dtype=bool)
        pos = np.searchsorted(s, codes)
        pos[pos >= len(s)] = 0
        return s[pos] != codes


def _next_level(
    frontier: np.ndarray,
    fidx: np.ndarray,
    ta: np.ndarray,
    tb: np.ndarray,
    n_b: int,
    seen: _Seen,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The new pairs one step from the frontier: (codes, parent ids, events), event-major,
    first occurrence kept."""
    e_idx, f_idx = np.nonzero(((ta >= 0) & (tb >= 0)).T)  # event-major, frontier order
    c = ta[f_idx, e_idx].astype(np.int64) * n_b + tb[f_idx, e_idx]
    new = seen.fresh(c)
    c, parents, e_idx = c[new], fidx[f_idx[new]], e_idx[new]
    _, pos = np.unique(c, return_index=True)
    pos.sort()  # first occurrence of each new pair
    return c[pos], parents[pos], e_idx[pos].astype(np.int64)


def search_pairs(
    tA: np.ndarray,
    tB: np.ndarray,
    a0: int,
    b0: int,
    events: Sequence[str],
    *,
    on_level: LevelHook | None = None,
    on_expand: ExpandHook | None = None,
    max_states: int | None = None,
    what: Callable[[], str] = lambda: "the pair product",
) -> PairSearch:
    """Breadth-first search of the pairs both tables reach together, with its BFS tree.

    Parameters
    ----------
    tA, tB : numpy.ndarray, shape (n_A, m) and (n_B, m)
        Successor tables over the same ``m`` events (-1: not enabled), e.g. from
        :func:`pair_tables`.
    a0, b0 : int
        The initial states.
    events : sequence of str
        Names of the ``m`` columns (for :meth:`PairSearch.string_to`).
    on_level : callable, optional
        ``on_level(codes, ids)`` for every new level of pairs (codes ``a * n_B + b``
        and their indices); a result other than None ends the search.
    on_expand : callable, optional
        ``on_expand(ids, ta, tb)`` with the frontier's successor rows in both
        automata, before it is expanded; a result other than None ends the search.
    max_states : int, optional
        Raise :class:`StateLimitError` once more pairs than this are found.
    what : callable
        Names the product in memory and limit messages.

    Returns
    -------
    PairSearch
        :attr:`PairSearch.stopped` is the hook's result when one ended the search.
    """
    n_b = int(tB.shape[0])
    first = np.array([a0 * n_b + b0], dtype=np.int64)
    seen = _Seen(int(tA.shape[0]) * n_b, first)
    codes, par, pev = [first], [np.array([-1], dtype=np.int64)], [np.array([-1], np.int64)]

    def result(stop: Any = None) -> PairSearch:
        return PairSearch(
            events, n_b, np.concatenate(codes), np.concatenate(par), np.concatenate(pev), stop
        )

    frontier, fidx, n = first, np.array([0], dtype=np.int64), 1
    stop = on_level(frontier, fidx) if on_level else None
    limit = memory_limit()
    while stop is None and len(frontier) and len(events):
        # a candidate pair costs about 48 bytes of arrays and, once reached (about twice
        # as many pairs as the layer holds), 200 bytes of bookkeeping
        check_memory(limit, len(frontier) * (48 * len(events) + 400), n, len(frontier), what)
        ta, tb = tA[frontier // n_b], tB[frontier % n_b]
        stop = on_expand(fidx, ta, tb) if on_expand else None
        if stop is not None:
            break
        c, parents, evs = _next_level(frontier, fidx, ta, tb, n_b, seen)
        if not len(c):
            break
        ids = np.arange(n, n + len(c), dtype=np.int64)
        n += len(c)
        codes.append(c)
        par.append(parents)
        pev.append(evs)
        seen.add(c)
        if max_states is not None and n > max_states:
            raise StateLimitError(
                f"{what()}: the product passed max_states={max_states} ({n} states reached)"
            )
        stop = on_level(c, ids) if on_level else None
        frontier, fidx = c, ids
    return result(stop)
