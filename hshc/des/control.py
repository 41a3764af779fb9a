"""Supervisory control: controllability, nonblocking, supcon, control data, reduction.

References
----------
P. J. Ramadge and W. M. Wonham, "Supervisory control of a class of discrete event
processes", SIAM J. Control Optim. 25(1), 1987.
W. M. Wonham and K. Cai, *Supervisory Control of Discrete-Event Systems*, Springer, 2019.
R. Su and W. M. Wonham, "Supervisor reduction for discrete-event systems", Discrete
Event Dyn. Syst. 14(1), 2004.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .automaton import DEFAULT_MAX_STATES, Automaton, DESError
from .fixpoint import _gather, coreachable, reachable, supcon_fixpoint
from .ops import as_components, from_exploration, trim
from .product import explore

__all__ = [
    "is_controllable",
    "controllability_counterexample",
    "Counterexample",
    "is_nonblocking",
    "blocking_witness",
    "nonconflicting",
    "supcon",
    "condat",
    "condat_table",
    "ControlTable",
    "supcon_with_data",
    "supreduce",
    "SUPREDUCE_MAX_STATES",
]

Plant = Automaton | Sequence[Automaton]

#: supreduce's merging is quadratic in the supervisor size; beyond this it refuses.
SUPREDUCE_MAX_STATES = 5_000


@dataclass(frozen=True)
class Counterexample:
    """Why a specification is not controllable.

    After ``string`` (accepted by plant and spec), the plant can execute the
    uncontrollable ``event`` but the spec forbids it, in product state ``state``.
    """

    string: tuple[str, ...]
    event: str
    state: str

    def __str__(self) -> str:
        s = " ".join(self.string) if self.string else "ε"
        return f"after {s} the plant can do uncontrollable {self.event!r}, the spec forbids it"


@dataclass(frozen=True)
class ControlTable:
    """Control data as arrays: which controllable events each supervisor state disables.

    ``states`` are the supervisor's state indices with at least one disablement, in
    increasing order; ``disabled[i, e]`` says whether ``states[i]`` disables event ``e``
    of the supervisor's alphabet.  :meth:`as_dict` gives :func:`condat`'s mapping.
    """

    supervisor: Automaton
    states: np.ndarray
    disabled: np.ndarray

    def __len__(self) -> int:
        return len(self.states)

    def distinct(self) -> tuple[np.ndarray, np.ndarray]:
        """The distinct rows of ``disabled`` and, per state, the index of its row."""
        d = self.disabled
        if d.shape[1] <= 62:  # rows as bit masks: a fast integer unique
            codes = d.astype(np.int64) @ (np.int64(1) << np.arange(d.shape[1], dtype=np.int64))
            uniq, first, inv = np.unique(codes, return_index=True, return_inverse=True)
            return d[first], inv.ravel()
        masks, inv = np.unique(d, axis=0, return_inverse=True)
        return masks, inv.ravel()

    def as_dict(self) -> dict[str, frozenset[str]]:
        """``{state name: disabled events}`` for the states with a disablement."""
        S = self.supervisor
        masks, inv = self.distinct()
        sets = [frozenset(S.events[e] for e in np.flatnonzero(row)) for row in masks]
        return {
            S.state_name(s): sets[k]
            for s, k in zip(self.states.tolist(), inv.tolist(), strict=True)
        }

    @classmethod
    def from_pairs(cls, S: Automaton, states: np.ndarray, events: np.ndarray) -> ControlTable:
        """The table of (supervisor state, event) disablement pairs (repeats allowed).

        Parameters
        ----------
        S : Automaton
            The supervisor.
        states : np.ndarray
            Supervisor state of every (state, event) pair.
        events : np.ndarray
            Event names.
        """
        full = np.zeros((max(S.n_states, 0), S.n_events), dtype=bool)
        full[states, events] = True  # no sort: one scatter over all pairs
        rows_ = np.flatnonzero(full.any(axis=1))
        return cls(S, rows_.astype(np.int64), full[rows_])


def _spec_list(K: Plant) -> list[Automaton]:
    return as_components(K)


def is_controllable(G: Plant, K: Plant, *, max_states: int = DEFAULT_MAX_STATES) -> bool:
    """Whether ``L(K)`` is controllable with respect to ``L(G)``.

    ``K`` is controllable when no string of ``L(G) ∩ L(K)`` can be extended in the plant
    by an uncontrollable event that ``K`` forbids.  A spec over fewer events than the
    plant is self-looped with the others.

    Parameters
    ----------
    G, K : Automaton or sequence of Automaton
        Plant and specification (sequences are composed implicitly).
    max_states : int, optional
        Limit for the product of plant and specification.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1"], ["c", "u"],
    ...     [("0", "c", "1"), ("1", "u", "0")], "0", ["0"], ["c"])
    >>> K = Automaton.from_lists("K", ["0", "1"], ["c", "u"], [("0", "c", "1")], "0", ["0"])
    >>> is_controllable(G, K)
    False
    """
    return controllability_counterexample(G, K, max_states=max_states) is None


def controllability_counterexample(
    G: Plant, K: Plant, *, max_states: int = DEFAULT_MAX_STATES
) -> Counterexample | None:
    """A shortest string showing that ``K`` is not controllable w.r.t. ``G``, or None.

    Parameters
    ----------
    G : Plant
        The plant (an automaton or a sequence of components).
    K : Plant
        The specification (an automaton or a sequence of components).
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1"], ["c", "u"],
    ...     [("0", "c", "1"), ("1", "u", "0")], "0", ["0"], ["c"])
    >>> K = Automaton.from_lists("K", ["0", "1"], ["c", "u"], [("0", "c", "1")], "0", ["0"])
    >>> print(controllability_counterexample(G, K))
    after c the plant can do uncontrollable 'u', the spec forbids it
    """
    plant, spec = as_components(G), _spec_list(K)
    if any(a.is_empty for a in plant + spec):
        return None
    x = explore(plant, spec, prune_bad=True, max_states=max_states)
    if not x.bad.any():
        return None
    i = int(np.flatnonzero(x.bad)[0])
    unc = ~x.alphabet.controllable[x.blocked_evt]
    hit = np.flatnonzero((x.blocked_src == i) & unc)
    ev = x.alphabet.events[int(x.blocked_evt[hit[0]])]
    names = x.state_names() if x.n_states <= 100_000 else None
    state = names[i] if names else str(i)
    return Counterexample(x.string_to(i), ev, state)


def is_nonblocking(A: Automaton) -> bool:
    """Whether every reachable state of ``A`` can reach a marked state.

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1")], "0", ["0"])
    >>> is_nonblocking(A)
    False
    """
    if A.is_empty:
        return True
    acc = reachable(A.n_states, A.src, A.dst, np.array([A.initial]))
    co = coreachable(A.n_states, A.src, A.dst, np.flatnonzero(A.marked & acc), allowed=acc)
    return bool(np.array_equal(acc, co))


def blocking_witness(A: Automaton) -> tuple[str, ...] | None:
    """A shortest string after which ``A`` can no longer reach a marked state, or None.

    Breadth-first from the initial state over ``A``'s transitions; the first reached
    state that is not co-reachable ends the witness.  None when ``A`` is nonblocking
    (or empty).

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["a", "b"],
    ...     [("0", "a", "1"), ("0", "b", "2"), ("2", "a", "0")], "0", ["0"])
    >>> blocking_witness(A)
    ('a',)
    """
    if A.is_empty:
        return None
    n = A.n_states
    co = coreachable(n, A.src, A.dst, np.flatnonzero(A.marked))
    if co[A.initial]:
        acc = reachable(n, A.src, A.dst, np.array([A.initial]))
        if not (acc & ~co).any():
            return None
    par = np.full(n, -2, dtype=np.int64)
    pev = np.full(n, -1, dtype=np.int64)
    par[A.initial] = -1
    frontier = np.array([A.initial], dtype=np.int64)
    ip = A.indptr()
    edge_ids = np.arange(A.n_transitions, dtype=np.int64)
    while len(frontier):
        hit = frontier[~co[frontier]]
        if len(hit):
            i, out = int(hit.min()), []
            while par[i] >= 0:
                out.append(A.events[int(pev[i])])
                i = int(par[i])
            return tuple(out[::-1])
        rows = _gather(ip, edge_ids, frontier)
        rows = rows[par[A.dst[rows]] == -2]
        d, first = np.unique(A.dst[rows], return_index=True)
        par[d] = A.src[rows[first]]
        pev[d] = A.evt[rows[first]]
        frontier = d
    return None  # pragma: no cover - a non-co-reachable reachable state exists


def nonconflicting(*automata: Automaton, max_states: int = DEFAULT_MAX_STATES) -> bool:
    """Whether the trimmed automata are nonconflicting: their product is nonblocking.

    ``pr(Lm(S1) ∥ ... ∥ Lm(Sn)) = pr(Lm(S1)) ∥ ... ∥ pr(Lm(Sn))``; events outside an
    automaton's alphabet are not constrained by it (synchronous product).

    Parameters
    ----------
    *automata : Automaton
        The automata (e.g. the plant and the supervisors).
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "0")], "0", ["0"], ["a", "b"])
    >>> B = Automaton.from_lists("B", ["0", "1"], ["a", "b"], [("0", "a", "1")], "0", ["1"],
    ...     ["a", "b"])
    >>> nonconflicting(A, B)
    False
    """
    parts = [trim(a) for a in automata]
    if any(p.is_empty for p in parts):
        return True
    x = explore(parts, max_states=max_states)
    acc = np.ones(x.n_states, dtype=bool)
    co = coreachable(x.n_states, x.src, x.dst, np.flatnonzero(x.marked()))
    return bool(np.array_equal(acc, co))


def supcon(
    G: Plant,
    K: Plant,
    name: str | None = None,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    state_names: bool | None = None,
) -> Automaton:
    """Supremal controllable nonblocking sublanguage of ``Lm(K) ∩ Lm(G)`` w.r.t. ``G``.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant, or its components (composed on the fly, never built separately).
    K : Automaton or sequence of Automaton
        The specification, or several whose conjunction is meant.  A specification over
        fewer events than the plant is self-looped with the plant's other events, as in
        TCT; it may not use events the plant lacks.
    name : str, optional
        Name of the supervisor (default ``Supcon(G,K)``).
    max_states : int
        Limit on the explored product.
    state_names : bool, optional
        Name the states after the factors' states (default: for products up to
        :data:`~hshc.des.ops.NAME_STATES_UP_TO` states).

    Returns
    -------
    Automaton
        A trim automaton over the plant's alphabet recognizing the supremal
        sublanguage; empty if none exists.

    Raises
    ------
    AlphabetError
        If the specification uses an event no plant component has.
    StateLimitError
        If the product grows past ``max_states``.

    Notes
    -----
    The plant × spec product is explored breadth-first without expanding states where the
    spec already blocks an uncontrollable plant event (no state behind them can survive),
    then :func:`hshc.des.fixpoint.supcon_fixpoint` alternates the uncontrollable backward
    closure and the co-reachability fixpoint (Wonham & Cai 2019, Thm 3.5.1 construction).

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> K = Automaton.from_lists("K", ["0"], ["f"], [], "0", ["0"])  # forbid f
    >>> supcon(M, K)
    Automaton('Supcon(M,K)', states=1, transitions=0, events=2)
    """
    plant, spec = as_components(G), _spec_list(K)
    nm = name or f"Supcon({','.join(p.name for p in plant)},{','.join(s.name for s in spec)})"
    x = explore(plant, spec, prune_bad=True, max_states=max_states, record_blocked=False)
    if any(a.is_empty for a in plant + spec):
        return from_exploration(x, nm, np.zeros(x.n_states, bool))
    alive = supcon_fixpoint(
        x.n_states, x.src, x.evt, x.dst, ~x.alphabet.controllable, x.bad, x.marked()
    )
    return from_exploration(x, nm, alive, state_names=state_names)


def supcon_with_data(
    G: Plant,
    K: Plant,
    name: str | None = None,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    state_names: bool | None = None,
) -> tuple[Automaton, ControlTable]:
    """:func:`supcon` and its control data (:func:`condat_table`) from one exploration.

    A supervisor state is a plant x spec product state, so the events it disables are
    those the plant enables there and the spec blocks, plus those leading to a state the
    fixpoint removed; no second product with the supervisor is needed.

    Parameters
    ----------
    G : Plant
        The plant (an automaton or a sequence of components).
    K : Plant
        The specification (an automaton or a sequence of components).
    name : str | None, optional
        Name of the result (by default one made from the inputs).
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).
    state_names : bool | None, optional
        Whether to name the result's states after the factors' states.

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> K = Automaton.from_lists("K", ["0"], ["f"], [], "0", ["0"])  # forbid f
    >>> S, data = supcon_with_data(M, K)
    >>> data.as_dict()
    {'(i,0)': frozenset({'s'})}
    """
    plant, spec = as_components(G), _spec_list(K)
    nm = name or f"Supcon({','.join(p.name for p in plant)},{','.join(s.name for s in spec)})"
    x = explore(plant, spec, prune_bad=True, max_states=max_states)
    if any(a.is_empty for a in plant + spec):
        S = from_exploration(x, nm, np.zeros(x.n_states, bool))
        return S, ControlTable.from_pairs(S, np.empty(0, np.int64), np.empty(0, np.int64))
    ctrl = x.alphabet.controllable
    alive = supcon_fixpoint(x.n_states, x.src, x.evt, x.dst, ~ctrl, x.bad, x.marked())
    S = from_exploration(x, nm, alive, state_names=state_names)
    new = np.cumsum(alive) - 1
    cut = alive[x.src] & ~alive[x.dst]
    blk = alive[x.blocked_src] & ctrl[x.blocked_evt]
    states = np.concatenate([new[x.src[cut]], new[x.blocked_src[blk]]])
    events = np.concatenate([x.evt[cut], x.blocked_evt[blk]]).astype(np.int64)
    return S, ControlTable.from_pairs(S, states, events)


def condat_table(G: Plant, S: Automaton) -> ControlTable:
    """:func:`condat` as a :class:`ControlTable` (arrays, no per-state Python).

    Parameters
    ----------
    G : Plant
        The plant (an automaton or a sequence of components).
    S : Automaton
        The supervisor.

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> S = Automaton.from_lists("S", ["x"], ["s", "f"], [], "x", ["x"], ["s"])
    >>> t = condat_table(M, S)
    >>> t.states.tolist(), t.disabled.tolist()
    ([0], [[True, False]])
    """
    plant = as_components(G)
    if S.is_empty:
        return ControlTable.from_pairs(S, np.empty(0, np.int64), np.empty(0, np.int64))
    x = explore(plant, [S])
    ctrl = x.alphabet.controllable[x.blocked_evt]
    xs = x.local_states(len(plant), x.blocked_src[ctrl]).astype(np.int64)
    col = np.array(
        [S.events.index(e) if e in S.event_set else -1 for e in x.alphabet.events], dtype=np.int64
    )
    evs = col[x.blocked_evt[ctrl]]
    keep = evs >= 0
    return ControlTable.from_pairs(S, xs[keep], evs[keep])


def condat(G: Plant, S: Automaton) -> dict[str, frozenset[str]]:
    """Control data: for each state of supervisor ``S``, the controllable events it disables.

    An event is disabled at ``S``-state ``x`` when the plant enables it in some product
    state ``(g, x)`` reachable under supervision but ``S`` does not.  States without
    disablements are omitted.  Uncontrollable disablements (``S`` not controllable) are
    not listed here; see :func:`is_controllable`.

    Parameters
    ----------
    G : Plant
        The plant (an automaton or a sequence of components).
    S : Automaton
        The supervisor.

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> S = Automaton.from_lists("S", ["x"], ["s", "f"], [], "x", ["x"], ["s"])
    >>> condat(M, S)
    {'x': frozenset({'s'})}
    """
    return condat_table(G, S).as_dict()


# ---------------------------------------------------------------------- reduction
def _control_info(plant: list[Automaton], S: Automaton):
    """Per S-state: enabled events E, disabled events D, S-marked M, plant-marked T."""
    x = explore(plant, [S])
    k = len(plant)
    n, m = S.n_states, S.n_events
    col = np.array([x.alphabet.events.index(e) for e in S.events], dtype=np.int64)
    inv = np.full(len(x.alphabet.events), -1, dtype=np.int64)
    inv[col] = np.arange(m)
    E = S.delta() >= 0
    D = np.zeros((n, m), dtype=bool)
    bs = x.local_states(k, x.blocked_src)
    be = inv[x.blocked_evt]
    ok = be >= 0
    D[bs[ok], be[ok]] = True
    pm = np.ones(x.n_states, dtype=bool)
    for j in range(k):
        pm &= x.factors[j].marked[x.local_states(j)]
    T = np.zeros(n, dtype=bool)
    T[x.local_states(k)[pm]] = True
    reached = np.zeros(n, dtype=bool)
    reached[x.local_states(k)] = True
    return E, D, S.marked.copy(), T, reached


def supreduce(G: Plant, S: Automaton, name: str | None = None) -> Automaton:
    """A reduced supervisor with the same control action as ``S`` on plant ``G``.

    The result ``R`` satisfies ``L(G ∥ R) = L(G ∥ S)`` and ``Lm(G ∥ R) = Lm(G ∥ S)``
    for a controllable, nonblocking ``S``, usually with far fewer states.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    S : Automaton
        The supervisor (e.g. from :func:`supcon`).
    name : str, optional
        Name of the reduced supervisor (default ``Supreduce(S)``).

    Raises
    ------
    DESError
        If ``S`` has more than :data:`SUPREDUCE_MAX_STATES` states.

    Notes
    -----
    Su & Wonham (2004): two supervisor states are *control consistent* when neither
    enables an event the other disables and, if the plant can be marked at both, both or
    neither is marked.  States are merged greedily in index order; merging two states
    forces merging their successors under common events (a congruence), and a merge is
    kept only if every forced pair is consistent.  The quotient is the reduced supervisor.

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> supreduce(M, M).n_states
    1
    """
    plant = as_components(G)
    if S.is_empty:
        return S if name is None else S.renamed(name)
    if S.n_states > SUPREDUCE_MAX_STATES:
        raise DESError(
            f"supreduce handles supervisors up to {SUPREDUCE_MAX_STATES:,} states; "
            f"{S.name!r} has {S.n_states:,}"
        )
    E, D, M, T, reached = _control_info(plant, S)
    cells = _Cells(_consistent_pairs(E, D, M, T), E, S.delta())
    cells.merge_greedily(reached)
    return _reduced_quotient(S, cells, E, M, reached, name)


def _consistent_pairs(
    E: np.ndarray,
    D: np.ndarray,
    M: np.ndarray,
    T: np.ndarray,
    events: np.ndarray | None = None,
) -> np.ndarray:
    """``ok[a, b]``: supervisor states a and b are control consistent (all pairs at once).

    Neither enables (``E``) an event the other disables (``D``), and where the plant
    can be marked at both (``T``), both or neither is marked (``M``).  With ``events``
    (a boolean mask over S's events), only those events' enablement is compared: the
    consistency of one agent's local controller (:func:`hshc.des.localize`).
    """
    if events is not None:
        E, D = E[:, events], D[:, events]
    clash = (E.astype(np.int32) @ D.astype(np.int32).T) > 0
    return ~(clash | clash.T | (T[:, None] & T[None, :] & (M[:, None] != M[None, :])))


class _Cells:
    """The partition of supervisor states that :func:`supreduce` builds by merging.

    ``cell[q]`` is the representative (smallest member) of state ``q``'s cell and
    ``members[r]`` the states of the cell represented by ``r``.
    """

    def __init__(self, ok: np.ndarray, E: np.ndarray, delta: np.ndarray) -> None:
        self.ok, self.E, self.delta = ok, E, delta
        n = len(ok)
        self.cell = list(range(n))
        self.members: dict[int, list[int]] = {i: [i] for i in range(n)}

    def merge_greedily(self, reached: np.ndarray) -> None:
        """Try every pair of reached cells in index order; keep the consistent merges."""
        n = len(self.cell)
        for i in range(n):
            if self.cell[i] != i or not reached[i]:
                continue
            for j in range(i + 1, n):
                if self.cell[j] == j and reached[j]:
                    self.try_merge(i, j)

    def try_merge(self, i: int, j: int) -> bool:
        """Merge the cells of ``i`` and ``j`` and every pair the merge forces (their
        successors under a common event), if all of them are consistent."""
        c = self.cell.copy()
        mem = {k: v.copy() for k, v in self.members.items()}
        wait = [(i, j)]
        while wait:
            a, b = wait.pop()
            ca, cb = c[a], c[b]
            if ca == cb:
                continue
            if not self.ok[np.ix_(mem[ca], mem[cb])].all():
                return False
            lo, hi = min(ca, cb), max(ca, cb)
            for q in mem[hi]:
                c[q] = lo
            mem[lo].extend(mem.pop(hi))
            wait.extend(self._forced(c, mem[lo]))
        self.cell[:] = c
        self.members.clear()
        self.members.update(mem)
        return True

    def _forced(self, c: list[int], cell: list[int]) -> list[tuple[int, int]]:
        """Pairs of cells that must merge because ``cell``'s states lead into both
        under one event."""
        out: list[tuple[int, int]] = []
        for e in np.flatnonzero(np.any(self.E[cell], axis=0)):
            ts = {c[int(t)] for t in self.delta[cell, e] if t >= 0}
            if len(ts) > 1:
                ts_l = sorted(ts)
                out.extend((ts_l[0], t) for t in ts_l[1:])
        return out


def _reduced_quotient(
    S: Automaton, cells: _Cells, E: np.ndarray, M: np.ndarray, reached: np.ndarray, name: str | None
) -> Automaton:
    """The quotient of ``S`` by the merged cells: one state per reached cell."""
    cell, members, delta = cells.cell, cells.members, cells.delta
    reps = sorted({cell[i] for i in range(len(cell)) if reached[i]})
    rid = {r: k for k, r in enumerate(reps)}
    src, evt, dst = [], [], []
    for r in reps:
        mem = members[r]
        for e in np.flatnonzero(np.any(E[mem], axis=0)):
            t = next(int(t) for t in delta[mem, e] if t >= 0)
            if cell[t] not in rid:  # a target the plant never lets S reach
                continue
            src.append(rid[r])
            evt.append(int(e))
            dst.append(rid[cell[t]])
    marked = [bool(M[members[r]].any()) for r in reps]
    names = [S.state_name(r) for r in reps]
    return Automaton.from_arrays(
        name or f"Supreduce({S.name})",
        S.events,
        S.controllable,
        len(reps),
        rid[cell[S.initial]],
        marked,
        src,
        evt,
        dst,
        observable=S.observable,
        state_names=names,
    )
