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

from hshc.des import DEFAULT_MAX_STATES, Automaton
from hshc.des.fixpoint import coreachable
from hshc.des.search import pair_tables, search_pairs

__all__ = ["new_strings", "Product"]


class Product:
    """The reachable part of ``A × B`` (both must enable an event), over sorted names.

    Raises :class:`~hshc.des.StateLimitError` once it passes ``max_states`` states.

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
    The reachable pairs come from the shortest-string engine
    (:func:`hshc.des.search.search_pairs`: breadth-first over whole frontiers, states
    coded ``a * n_B + b``); this class adds the full successor table the K-shortest
    search (:func:`_shortlex`) walks.
    """

    def __init__(self, A: Automaton, B: Automaton, max_states: int = DEFAULT_MAX_STATES) -> None:
        self.events = tuple(sorted(set(A.events) | set(B.events)))
        tA, tB = pair_tables(A, B, self.events, dtype=np.int32)
        codes = search_pairs(
            tA,
            tB,
            A.initial,
            B.initial,
            self.events,
            max_states=max_states,
            what=lambda: f"comparing {A.name!r} with {B.name!r}",
        ).codes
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
        """:func:`new_strings` of ``(A, B)``, or of ``(B, A)`` when ``reverse``.

        Parameters
        ----------
        k : int
        marked : bool, optional
        reverse : bool, optional
        """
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
    On the reachable product ``A × B`` (closed case: with a sink state that every
    departure event of ``A`` leads to), length by length: a backward sweep marks the
    states that reach a witness end in exactly ``j`` steps, and a depth-first walk in
    event-name order that only enters such states lists the strings of one length in
    lexicographic order without dead ends.  Time ``O(T * |A × B| * m + k * T * m)`` for
    the length ``T`` of the last witness; no set of strings is ever stored.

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


def _shortlex(
    delta: np.ndarray, hit: np.ndarray, events: tuple[str, ...], k: int
) -> list[tuple[str, ...]]:
    """The shortlex-first ``k`` strings leading from state 0 of ``delta`` into ``hit``.

    Length by length: ``exact[j]`` holds the states that reach ``hit`` in exactly ``j``
    steps (bit-packed), so a depth-first walk in event order that only enters states
    able to finish in the remaining steps never backtracks in vain and lists the strings
    of one length in lexicographic order.  ``front`` (the states reachable in exactly
    ``L`` steps that can still reach ``hit``) ends the search when no longer string can
    exist.
    """
    n = len(hit)
    s, e = np.nonzero(delta >= 0)
    alive = coreachable(n, s, delta[s, e], np.flatnonzero(hit))
    out: list[tuple[str, ...]] = []
    last = hit
    exact = [np.packbits(hit)]
    front = np.zeros(n, dtype=bool)
    front[0] = alive[0]
    length = 0
    while front.any() and len(out) < k:
        if last[0]:
            out += _walk(delta, exact, events, length, k - len(out))
        nxt = np.zeros(n, dtype=bool)
        d = delta[front]
        nxt[d[d >= 0]] = True
        front = nxt & alive
        pad = np.append(last, False)  # index -1 (no transition) reads False
        last = pad[delta].any(axis=1)
        exact.append(np.packbits(last))
        length += 1
    return out


def _bits(packed: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Entries ``idx`` of a :func:`numpy.packbits` array, as bool."""
    return ((packed[idx >> 3] >> (7 - (idx & 7))) & 1).astype(bool)


def _walk(
    delta: np.ndarray, exact: list[np.ndarray], events: tuple[str, ...], length: int, k: int
) -> list[tuple[str, ...]]:
    """The lexicographically first ``k`` strings of exactly ``length`` events into hit."""

    def options(q: int, remaining: int) -> list[int]:
        row = delta[q]
        ok = (row >= 0) & _bits(exact[remaining - 1], np.maximum(row, 0))
        return np.flatnonzero(ok).tolist()[::-1]  # a stack: smallest event on top

    if length == 0:
        return [()]
    out: list[tuple[str, ...]] = []
    path: list[int] = []
    stack = [(0, options(0, length))]
    while stack and len(out) < k:
        q, opts = stack[-1]
        if not opts:
            stack.pop()
            if path:
                path.pop()
            continue
        ev = opts.pop()
        path.append(ev)
        nxt = int(delta[q, ev])
        if len(path) == length:
            out.append(tuple(events[i] for i in path))
            path.pop()
        else:
            stack.append((nxt, options(nxt, length - len(path))))
    return out
