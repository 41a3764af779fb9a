"""The K shortest strings on which one automaton's language goes beyond another's.

:func:`new_strings` answers "what may ``A`` do that ``B`` may not?" with up to ``k``
witnesses in shortlex order (length first, then lexicographic by event name), so the
answer is deterministic and the first witness is the shortest one.  Two kinds:

* closed (``marked=False``): the strings of ``L(A) \\ L(B)`` whose every proper prefix is
  in ``L(B)`` -- the points where ``A`` first goes beyond ``B`` (every other string of
  the difference extends one of them);
* marked (``marked=True``): the strings of ``Lm(A) ∩ L(B) \\ Lm(B)`` -- strings both
  allow that only ``A`` marks (completes as a task).

Both are empty exactly when ``L(A) ⊆ L(B)`` and ``Lm(A) ⊆ Lm(B)``.
"""

from __future__ import annotations

import numpy as np

from hshc.des import Automaton
from hshc.des.fixpoint import coreachable

__all__ = ["new_strings", "Product"]


class Product:
    """The reachable part of ``A × B`` (both must enable an event), over sorted names.

    Attributes
    ----------
    events : tuple of str
        The union alphabet, sorted by name; event ``i`` is ``events[i]``.
    a, b : numpy.ndarray
        The ``A``- and ``B``-state of each product state; state 0 is the initial pair.
    delta : numpy.ndarray, shape (n, m)
        Product successor, or -1 where ``A`` or ``B`` does not enable the event.
    only_a, only_b : numpy.ndarray of bool, shape (n, m)
        ``A`` enables the event and ``B`` does not (a closed-language departure of
        ``A``), and the reverse.

    Notes
    -----
    Breadth-first over whole frontiers: states are coded ``a * n_B + b`` and every
    frontier is expanded with one table lookup per event.
    """

    def __init__(self, A: Automaton, B: Automaton) -> None:
        self.events = tuple(sorted(set(A.events) | set(B.events)))
        tA, tB = _table(A, self.events), _table(B, self.events)
        nB = B.n_states
        start = np.array([A.initial * nB + B.initial], dtype=np.int64)
        levels = [start]
        seen = start
        frontier = start
        while len(frontier):
            ta, tb = tA[frontier // nB], tB[frontier % nB]
            nxt = (ta * nB + tb)[(ta >= 0) & (tb >= 0)]
            nxt = np.setdiff1d(nxt, seen)  # sorted, unique
            seen = np.union1d(seen, nxt)
            levels.append(nxt)
            frontier = nxt
        codes = np.concatenate(levels)  # BFS order: the initial pair first
        order = np.argsort(codes)
        self.a, self.b = codes // nB, codes % nB
        ta, tb = tA[self.a], tB[self.b]
        both = (ta >= 0) & (tb >= 0)
        succ = np.where(both, ta * nB + tb, 0)
        self.delta = np.where(both, order[np.searchsorted(codes[order], succ)], -1)
        self.only_a = (ta >= 0) & (tb < 0)
        self.only_b = (ta < 0) & (tb >= 0)
        self.marked_a, self.marked_b = A.marked[self.a], B.marked[self.b]

    @property
    def n_states(self) -> int:
        """Number of reachable product states."""
        return len(self.a)

    @property
    def equal(self) -> bool:
        """Whether ``L(A) = L(B)`` and ``Lm(A) = Lm(B)``."""
        return not (self.only_a.any() or self.only_b.any()
                    or (self.marked_a != self.marked_b).any())

    def coreachable(self, targets: np.ndarray) -> np.ndarray:
        """Product states from which a state in ``targets`` (bool mask) is reachable."""
        s, e = np.nonzero(self.delta >= 0)
        return coreachable(self.n_states, s, self.delta[s, e], np.flatnonzero(targets))

    def witnesses(self, k: int, *, marked: bool = False, reverse: bool = False
                  ) -> list[tuple[str, ...]]:
        """:func:`new_strings` of ``(A, B)``, or of ``(B, A)`` when ``reverse``."""
        if k <= 0:
            return []
        departs = self.only_b if reverse else self.only_a
        if marked:
            mine, theirs = ((self.marked_b, self.marked_a) if reverse
                            else (self.marked_a, self.marked_b))
            hit = mine & ~theirs
        else:
            hit = departs.any(axis=1)
        return _enumerate(self, hit, self.coreachable(hit), departs, k, marked)


def _table(A: Automaton, events: tuple[str, ...]) -> np.ndarray:
    """Dense successor table of ``A`` over ``events`` (-1: not enabled)."""
    tb = np.full((A.n_states, len(events)), -1, dtype=np.int64)
    index = {e: i for i, e in enumerate(events)}
    col = np.array([index[e] for e in A.events], dtype=np.int64)
    if A.n_events and A.n_states:
        tb[:, col] = A.delta()
    return tb


def new_strings(
    A: Automaton, B: Automaton, k: int = 5, *, marked: bool = False
) -> list[tuple[str, ...]]:
    """Up to ``k`` shortest strings that ``A`` allows (or marks) and ``B`` does not.

    Parameters
    ----------
    A, B : Automaton
        Languages over the union of their alphabets (an event missing from ``B``'s
        alphabet never occurs in ``L(B)``).
    k : int
        Most witnesses to return (``k >= 0``).
    marked : bool
        ``False``: strings of ``L(A) \\ L(B)`` whose proper prefixes are all in
        ``L(B)``.  ``True``: strings of ``Lm(A) ∩ L(B)`` outside ``Lm(B)``.

    Returns
    -------
    list of tuple of str
        In shortlex order: by length, then lexicographically by event name.

    Raises
    ------
    ValueError
        If ``k`` is negative.

    Notes
    -----
    Breadth-first enumeration over the product ``A × B`` restricted to the states that
    can still reach a witness.  A level keeps, for every product state, only the ``k``
    lexicographically first strings reaching it: strings reaching one state have the same
    continuations, so a later one can never be among the first ``k`` witnesses.  Each
    level therefore has at most ``k * |A × B|`` strings.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "0"), ("1", "a", "1")], "0", ["0"], ["a"])
    >>> B = Automaton.from_lists("B", ["0", "1"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "0")], "0", ["0", "1"], ["a"])
    >>> new_strings(A, B, 3)
    [('a', 'a'), ('a', 'b', 'a', 'a'), ('a', 'b', 'a', 'b', 'a', 'a')]
    >>> new_strings(B, A, 2, marked=True)
    [('a',), ('a', 'b', 'a')]
    >>> new_strings(B, A)
    []
    """
    if k < 0:
        raise ValueError(f"k must be >= 0, got {k}")
    if k == 0 or A.is_empty:
        return []
    if B.is_empty:  # L(B) is empty: the empty string is where A goes beyond it
        return [] if marked else [()]
    return Product(A, B).witnesses(k, marked=marked)


def _enumerate(
    P: Product, hit: np.ndarray, alive: np.ndarray, departs: np.ndarray, k: int, marked: bool
) -> list[tuple[str, ...]]:
    """The shortlex-first ``k`` witnesses, level by level (see :func:`new_strings`)."""
    out: list[tuple[str, ...]] = []
    parents: list[np.ndarray] = []  # per level: index into the previous level
    last: list[np.ndarray] = []  # per level: the last event
    state = np.array([0], dtype=np.int64) if alive[0] else np.empty(0, dtype=np.int64)
    while len(state) and len(out) < k:
        depth = len(parents)
        if marked:
            rows, evs = np.flatnonzero(hit[state]), None
        else:
            rows, evs = np.nonzero(departs[state])
        for j in range(min(k - len(out), len(rows))):
            s = _spell(P.events, parents, last, depth, int(rows[j]))
            out.append(s if evs is None else (*s, P.events[int(evs[j])]))
        rows, evs = np.nonzero(P.delta[state] >= 0)  # row-major: shortlex order
        nxt = P.delta[state[rows], evs]
        keep = alive[nxt]
        rows, evs, nxt = rows[keep], evs[keep], nxt[keep]
        keep = _first_per_state(nxt, k)
        parents.append(rows[keep])
        last.append(evs[keep])
        state = nxt[keep]
    return out


def _first_per_state(states: np.ndarray, k: int) -> np.ndarray:
    """Mask keeping the first ``k`` occurrences of every value, order preserved."""
    order = np.argsort(states, kind="stable")
    s = states[order]
    start = np.flatnonzero(np.r_[True, s[1:] != s[:-1]])
    rank = np.arange(len(s)) - np.repeat(start, np.diff(np.r_[start, len(s)]))
    keep = np.zeros(len(states), dtype=bool)
    keep[order[rank < k]] = True
    return keep


def _spell(
    events: tuple[str, ...], parents: list[np.ndarray], last: list[np.ndarray], depth: int,
    i: int,
) -> tuple[str, ...]:
    """The string of entry ``i`` of level ``depth``."""
    out = []
    for d in range(depth - 1, -1, -1):
        out.append(events[int(last[d][i])])
        i = int(parents[d][i])
    return tuple(out[::-1])
