"""The three product searches as they were before the one shortest-string engine
(hshc.des.search): the reference of tests/test_search_engine.py, which checks that
distinguishing_string and review.witness.Product give the same witnesses.  Copied
verbatim from hshc/des/ops.py and hshc/review/witness.py (docstrings cut); do not
"improve" them.
"""

# ruff: noqa
from __future__ import annotations

import numpy as np

from hshc.des import DEFAULT_MAX_STATES, Automaton, StateLimitError
from hshc.des.automaton import IDX
from hshc.des.memory import check_memory, memory_limit
from hshc.review.witness import _shortlex


def _union_tables(A: Automaton, B: Automaton) -> tuple[list[str], np.ndarray, np.ndarray]:
    evs = list(dict.fromkeys(A.events + B.events))
    tabs = []
    for X in (A, B):
        tb = np.full((X.n_states, len(evs)), -1, dtype=IDX)
        col = np.array([evs.index(e) for e in X.events], dtype=np.int64)
        tb[:, col] = X.delta()
        tabs.append(tb)
    return evs, tabs[0], tabs[1]


def distinguishing_string(
    A: Automaton, B: Automaton, *, marked: bool = True, inclusion: bool = False
) -> tuple[list[str], str] | None:
    if A.is_empty or B.is_empty:
        if A.is_empty and B.is_empty:
            return None
        if A.is_empty:
            return None if inclusion else ([], "in L(B) only")
        return [], "in L(A) only"
    evs, tA, tB = _union_tables(A, B)
    nB = B.n_states
    mA, mB = A.marked, B.marked
    par_state = [np.array([-1], dtype=np.int64)]
    par_evt = [np.array([-1], dtype=np.int64)]
    n_found = 1

    def path(i: int) -> list[str]:
        ps, pe = np.concatenate(par_state), np.concatenate(par_evt)
        out = []
        while ps[i] >= 0:
            out.append(evs[int(pe[i])])
            i = int(ps[i])
        return out[::-1]

    def mark_diff(a: np.ndarray, b: np.ndarray) -> tuple[int, str] | None:
        """First position where the marking differs (in the sense asked), and why."""
        if not marked:
            return None
        only_a = mA[a] & ~mB[b]
        only_b = np.zeros_like(only_a) if inclusion else mB[b] & ~mA[a]
        bad = only_a | only_b
        if not bad.any():
            return None
        i = int(np.flatnonzero(bad)[0])
        return i, ("in Lm(A) only" if only_a[i] else "in Lm(B) only")

    first = np.array([A.initial * nB + B.initial], dtype=np.int64)
    why = mark_diff(first // nB, first % nB)
    if why:
        return [], why[1]
    seen = first.copy()  # sorted codes of every pair found so far
    frontier, fidx = first, np.array([0], dtype=np.int64)
    limit = memory_limit()
    while len(frontier) and evs:
        # a candidate pair costs about 48 bytes of arrays and, once reached (about twice
        # as many pairs as the layer holds), 200 bytes of dict and list entries
        check_memory(
            limit,
            len(frontier) * (48 * len(evs) + 400),
            len(seen),
            len(frontier),
            lambda: f"the comparison of {A.name} and {B.name}",
        )
        a, b = frontier // nB, frontier % nB
        ta, tb = tA[a], tB[b]  # (frontier, events)
        da, db = ta >= 0, tb >= 0
        viol = (da & ~db) if inclusion else (da != db)
        if viol.any():
            e, i = (int(x[0]) for x in np.nonzero(viol.T))  # smallest event, then state
            return path(int(fidx[i])) + [evs[e]], ("in L(A) only" if da[i, e] else "in L(B) only")
        e_idx, f_idx = np.nonzero((da & db).T)  # event-major, frontier order within
        c = ta[f_idx, e_idx].astype(np.int64) * nB + tb[f_idx, e_idx]
        fresh = ~_member(c, seen)
        c, parents, e_idx = c[fresh], fidx[f_idx[fresh]], e_idx[fresh]
        _, pos = np.unique(c, return_index=True)
        pos.sort()  # first occurrence of each new pair
        c, parents, e_idx = c[pos], parents[pos], e_idx[pos]
        if not len(c):
            break
        ids = np.arange(n_found, n_found + len(c), dtype=np.int64)
        n_found += len(c)
        par_state.append(parents)
        par_evt.append(e_idx.astype(np.int64))
        why = mark_diff(c // nB, c % nB)
        if why:
            return path(int(ids[why[0]])), why[1]
        frontier, fidx = c, ids
        seen = np.sort(np.concatenate([seen, c]))
    return None


def _member(codes: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """Whether each code is in ``sorted_set`` (a sorted array)."""
    if not len(sorted_set) or not len(codes):
        return np.zeros(len(codes), dtype=bool)
    pos = np.searchsorted(sorted_set, codes)
    pos[pos >= len(sorted_set)] = 0
    return sorted_set[pos] == codes


class Product:
    def __init__(self, A: Automaton, B: Automaton, max_states: int = DEFAULT_MAX_STATES) -> None:
        self.events = tuple(sorted(set(A.events) | set(B.events)))
        tA, tB = _table(A, self.events), _table(B, self.events)
        codes = _reachable_codes(tA, tB, A.initial, B.initial, max_states)
        if len(codes) > max_states:
            raise StateLimitError(
                f"comparing {A.name!r} with {B.name!r}: the product passed "
                f"max_states={max_states} ({len(codes)} states reached)"
            )
        nB = np.int64(B.n_states)
        order = np.argsort(codes)
        ranked = codes[order]
        self.a, self.b = codes // nB, codes % nB
        n, m = len(codes), len(self.events)
        self.delta = np.full((n, m), -1, dtype=np.int32)
        self.only_a = np.zeros((n, m), dtype=bool)
        self.only_b = np.zeros((n, m), dtype=bool)
        for e in range(m):  # column by column: O(n) temporaries
            ta, tb = tA[self.a, e], tB[self.b, e]
            da, db = ta >= 0, tb >= 0
            both = da & db
            succ = ta[both].astype(np.int64) * nB + tb[both]
            self.delta[both, e] = order[np.searchsorted(ranked, succ)]
            self.only_a[:, e] = da & ~db
            self.only_b[:, e] = db & ~da
        self.marked_a, self.marked_b = A.marked[self.a], B.marked[self.b]

    @property
    def n_states(self) -> int:
        """Number of reachable product states."""
        return len(self.a)

    @property
    def equal(self) -> bool:
        """Whether ``L(A) = L(B)`` and ``Lm(A) = Lm(B)``."""
        return not (
            self.only_a.any() or self.only_b.any() or (self.marked_a != self.marked_b).any()
        )

    def witnesses(
        self, k: int, *, marked: bool = False, reverse: bool = False
    ) -> list[tuple[str, ...]]:
        """:func:`new_strings` of ``(A, B)``, or of ``(B, A)`` when ``reverse``."""
        if k <= 0:
            return []
        if marked:
            mine, theirs = (
                (self.marked_b, self.marked_a) if reverse else (self.marked_a, self.marked_b)
            )
            return _shortlex(self.delta, mine & ~theirs, self.events, k)
        # closed: a departure event leads to an extra sink state n, the only target
        departs = self.only_b if reverse else self.only_a
        n = self.n_states
        delta = np.vstack(
            [
                np.where(departs, n, self.delta).astype(np.int32),
                np.full((1, len(self.events)), -1, dtype=np.int32),
            ]
        )
        hit = np.zeros(n + 1, dtype=bool)
        hit[n] = True
        return _shortlex(delta, hit, self.events, k)


#: Pair spaces up to this many codes are deduplicated with a dense bitmap.
DENSE_CODES = 1 << 26


def _reachable_codes(
    tA: np.ndarray, tB: np.ndarray, a0: int, b0: int, max_states: int = DEFAULT_MAX_STATES
) -> np.ndarray:
    """Codes ``a * n_B + b`` of the reachable pairs, in breadth-first order (initial first).

    New codes are told apart with a dense bitmap when the pair space is small enough,
    else with a set (the reachable part of two similar automata is small).
    """
    nB = np.int64(tB.shape[0])
    start = np.array([a0 * nB + b0], dtype=np.int64)
    space = tA.shape[0] * tB.shape[0]
    seen_map = np.zeros(space, dtype=bool) if space <= DENSE_CODES else None
    seen_set: set[int] = set()
    levels, frontier, total = [start], start, 1
    while len(frontier) and total <= max_states:
        if seen_map is not None:
            seen_map[frontier] = True
        else:
            seen_set.update(frontier.tolist())
        ta, tb = tA[frontier // nB], tB[frontier % nB]
        nxt = np.unique((ta.astype(np.int64) * nB + tb)[(ta >= 0) & (tb >= 0)])
        if seen_map is not None:
            nxt = nxt[~seen_map[nxt]]
        else:
            nxt = np.array([c for c in nxt.tolist() if c not in seen_set], dtype=np.int64)
        levels.append(nxt)
        frontier = nxt
        total += len(nxt)
    return np.concatenate(levels)


def _table(A: Automaton, events: tuple[str, ...]) -> np.ndarray:
    """Dense successor table of ``A`` over ``events`` (-1: not enabled)."""
    tb = np.full((A.n_states, len(events)), -1, dtype=np.int32)
    index = {e: i for i, e in enumerate(events)}
    col = np.array([index[e] for e in A.events], dtype=np.int64)
    if A.n_events and A.n_states:
        tb[:, col] = A.delta()
    return tb
