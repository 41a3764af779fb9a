"""Language operations on automata: composition, reachability, projection, minimization.

Every operation is a free function that returns a new :class:`~hshc.des.Automaton`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from .automaton import DEFAULT_MAX_STATES, IDX, Automaton, AutomatonError, NondeterminismError
from .fixpoint import coreachable, forward, reachable
from .product import Exploration, align, explore
from .search import pair_tables, search_pairs

__all__ = [
    "sync",
    "meet",
    "selfloop",
    "accessible",
    "coaccessible",
    "trim",
    "project",
    "minstate",
    "isomorphic",
    "language_equal",
    "is_sublanguage",
    "distinguishing_string",
    "restrict",
    "from_exploration",
    "as_components",
]

#: Products up to this many states get composite state names like ``(idle,busy)``.
NAME_STATES_UP_TO = 20_000


def as_components(G: Automaton | Sequence[Automaton]) -> list[Automaton]:
    """A single automaton or a sequence of them, as a list.

    Parameters
    ----------
    G : Automaton | Sequence[Automaton]
        The plant (an automaton or a sequence of components).
    """
    return [G] if isinstance(G, Automaton) else list(G)


def restrict(
    A: Automaton, keep: np.ndarray, name: str | None = None, *, initial: int | None = None
) -> Automaton:
    """Sub-automaton on the states where ``keep`` is True (order preserved).

    Returns the empty automaton when the initial state is not kept.

    Parameters
    ----------
    A : Automaton
        An automaton.
    keep : np.ndarray
    name : str | None, optional
        Name of the result (by default one made from the inputs).
    initial : int | None, optional
    """
    init = A.initial if initial is None else initial
    nm = A.name if name is None else name
    if A.n_states == 0 or not keep[init]:
        return Automaton.empty(nm, A.events, A.controllable, A.observable)
    new = np.cumsum(keep) - 1
    t = keep[A.src] & keep[A.dst]
    names = None
    if A.state_names is not None:
        names = [A.state_names[i] for i in np.flatnonzero(keep)]
    return Automaton.from_arrays(
        nm,
        A.events,
        A.controllable,
        int(keep.sum()),
        int(new[init]),
        A.marked[keep],
        new[A.src[t]],
        A.evt[t],
        new[A.dst[t]],
        observable=A.observable,
        state_names=names,
        check=False,
        presorted=True,
    )


def from_exploration(
    x: Exploration, name: str, keep: np.ndarray | None = None, state_names: bool | None = None
) -> Automaton:
    """Turn an :class:`Exploration` (optionally restricted to ``keep``) into an Automaton.

    Parameters
    ----------
    x : Exploration
    name : str
        Name of the result (by default one made from the inputs).
    keep : np.ndarray | None, optional
    state_names : bool | None, optional
        Whether to name the result's states after the factors' states.
    """
    n = x.n_states
    if state_names is None:
        state_names = (n if keep is None else int(keep.sum())) <= NAME_STATES_UP_TO
    if keep is None:
        keep = np.ones(n, dtype=bool)
    if n == 0 or not keep[0]:  # nothing reachable (an empty factor), or the initial cut
        return Automaton.empty(
            name, x.alphabet.events, x.alphabet.controllable, x.alphabet.observable
        )
    new = np.cumsum(keep) - 1
    t = keep[x.src] & keep[x.dst]
    names = None
    if state_names:
        names = x.state_names(np.flatnonzero(keep))
        if len(set(names)) != len(names):  # factors with clashing names: fall back to indices
            names = None
    return Automaton.from_arrays(
        name,
        x.alphabet.events,
        x.alphabet.controllable,
        int(keep.sum()),
        0,
        x.marked()[keep],
        new[x.src[t]].astype(IDX),
        x.evt[t],
        new[x.dst[t]].astype(IDX),
        observable=x.alphabet.observable,
        state_names=names,
        check=False,
        presorted=True,
    )


def sync(
    *automata: Automaton,
    name: str | None = None,
    max_states: int = DEFAULT_MAX_STATES,
    state_names: bool | None = None,
) -> Automaton:
    """Synchronous (parallel) product of any number of automata, built in one pass.

    Shared events occur jointly; an event occurs in the product when every component
    whose alphabet contains it enables it.  Only the reachable part is built.

    Parameters
    ----------
    *automata : Automaton
        Components; an event must have the same controllability in all of them.
    name : str, optional
        Name of the result (default ``Sync(A,B,...)``).
    max_states : int
        Stop with :class:`~hshc.des.StateLimitError` once the product exceeds this size.
    state_names : bool, optional
        Name product states ``(a,b,...)``; by default only for small products.

    Returns
    -------
    Automaton

    Raises
    ------
    AlphabetError
        If components disagree on an event's controllability.
    StateLimitError
        If the product grows past ``max_states``.

    Notes
    -----
    Breadth-first over whole frontiers with mixed-radix state codes
    (:func:`hshc.des.product.explore`); no pairwise intermediate products.

    Examples
    --------
    >>> M1 = Automaton.from_lists("M1", ["i", "b"], ["s1", "f1"],
    ...     [("i", "s1", "b"), ("b", "f1", "i")], "i", ["i"], ["s1"])
    >>> M2 = Automaton.from_lists("M2", ["i", "b"], ["s2", "f2"],
    ...     [("i", "s2", "b"), ("b", "f2", "i")], "i", ["i"], ["s2"])
    >>> sync(M1, M2)
    Automaton('Sync(M1,M2)', states=4, transitions=8, events=4)
    """
    if not automata:
        raise AutomatonError("sync needs at least one automaton")
    nm = name or f"Sync({','.join(a.name for a in automata)})"
    if any(a.is_empty for a in automata):
        al = align(automata)
        return Automaton.empty(nm, al.events, al.controllable, al.observable)
    x = explore(automata, max_states=max_states)
    return from_exploration(x, nm, state_names=state_names)


def meet(
    *automata: Automaton,
    name: str | None = None,
    max_states: int = DEFAULT_MAX_STATES,
    state_names: bool | None = None,
) -> Automaton:
    """Meet (product): an event occurs only when every automaton enables it.

    The alphabet is the union; an event missing from one automaton's alphabet never
    occurs.  ``L(meet(A, B)) = L(A) ∩ L(B)`` and likewise for marked languages.

    Parameters
    ----------
    *automata : Automaton
        The automata to intersect.
    name : str | None, optional
        Name of the result (by default one made from the inputs).
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).
    state_names : bool | None, optional
        Whether to name the result's states after the factors' states.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "0")], "0", ["0"], ["a"])
    >>> B = Automaton.from_lists("B", ["0"], ["a"], [("0", "a", "0")], "0", ["0"], ["a"])
    >>> meet(A, B).transitions()
    [('(0,0)', 'a', '(1,0)')]
    """
    if not automata:
        raise AutomatonError("meet needs at least one automaton")
    nm = name or f"Meet({','.join(a.name for a in automata)})"
    if any(a.is_empty for a in automata):
        al = align(automata)
        return Automaton.empty(nm, al.events, al.controllable, al.observable)
    x = explore(automata, meet=True, max_states=max_states)
    return from_exploration(x, nm, state_names=state_names)


def selfloop(
    A: Automaton,
    events: Iterable[str],
    controllable: Iterable[str] = (),
    observable: Iterable[str] | None = None,
) -> Automaton:
    """Add a self-loop on every state for each of ``events``.

    Events new to ``A`` join its alphabet; ``controllable`` (and ``observable``, all by
    default) give their attributes.  An event that already leaves a state to another
    state would make the result nondeterministic and is rejected.

    Parameters
    ----------
    A : Automaton
        An automaton.
    events : Iterable[str]
        Event names.
    controllable : Iterable[str], optional
        Which of the new events are controllable.
    observable : Iterable[str] | None, optional
        Which of the new events are observable (all by default).

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1")], "0", ["1"], ["a"])
    >>> selfloop(A, ["u"]).transitions()
    [('0', 'a', '1'), ('0', 'u', '0'), ('1', 'u', '1')]
    """
    events = list(dict.fromkeys(events))
    ctrl_new = set(controllable)
    obs_new = None if observable is None else set(observable)
    evs = list(A.events)
    ctrl = list(A.controllable)
    obs = list(A.observable)
    for e in events:
        if e not in evs:
            evs.append(e)
            ctrl.append(e in ctrl_new)
            obs.append(True if obs_new is None else e in obs_new)
    if A.is_empty:
        return Automaton.empty(A.name, evs, ctrl, obs)
    idx = {e: i for i, e in enumerate(evs)}
    loops = np.array([idx[e] for e in events], dtype=np.int64)
    n = A.n_states
    ls = np.repeat(np.arange(n), len(loops))
    le = np.tile(loops, n)
    src = np.concatenate([A.src, ls])
    evt = np.concatenate([A.evt, le])
    dst = np.concatenate([A.dst, ls])
    key = src.astype(np.int64) * len(evs) + evt
    order = np.lexsort((dst, key))
    key, src, evt, dst = key[order], src[order], evt[order], dst[order]
    dup = np.zeros(len(key), dtype=bool)
    dup[1:] = key[1:] == key[:-1]
    clash = dup & (dst != np.roll(dst, 1))
    if clash.any():
        i = int(np.flatnonzero(clash)[0])
        raise NondeterminismError(
            f"selfloop on {evs[evt[i]]!r} clashes with a transition of {A.name!r} from state "
            f"{A.state_name(int(src[i]))!r}"
        )
    keep = ~dup
    return Automaton.from_arrays(
        A.name,
        evs,
        ctrl,
        n,
        A.initial,
        A.marked,
        src[keep],
        evt[keep],
        dst[keep],
        observable=obs,
        state_names=A.state_names,
        check=False,
        presorted=True,
    )


def _acc_mask(A: Automaton) -> np.ndarray:
    return reachable(A.n_states, A.src, A.dst, np.array([A.initial]))


def _coacc_mask(A: Automaton) -> np.ndarray:
    return coreachable(A.n_states, A.src, A.dst, np.flatnonzero(A.marked))


def accessible(A: Automaton) -> Automaton:
    """The reachable part of ``A``.

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["a"], [("2", "a", "1")], "0", ["0"])
    >>> accessible(A).n_states
    1
    """
    if A.is_empty:
        return A
    return restrict(A, _acc_mask(A))


def coaccessible(A: Automaton) -> Automaton:
    """The states of ``A`` from which a marked state can be reached.

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1")], "0", ["0"])
    >>> coaccessible(A).n_states
    1
    """
    if A.is_empty:
        return A
    return restrict(A, _coacc_mask(A))


def trim(A: Automaton) -> Automaton:
    """The reachable and coreachable part of ``A`` (empty if that excludes the initial state).

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["a", "b"],
    ...     [("0", "a", "1"), ("0", "b", "2"), ("2", "a", "0")], "0", ["0"])
    >>> trim(A).transitions()
    [('0', 'b', '2'), ('2', 'a', '0')]
    """
    if A.is_empty:
        return A
    acc = _acc_mask(A)
    co = coreachable(A.n_states, A.src, A.dst, np.flatnonzero(A.marked & acc), allowed=acc)
    return restrict(A, co)


def project(A: Automaton, keep_events: Iterable[str], name: str | None = None) -> Automaton:
    """Natural projection onto ``keep_events`` (a deterministic automaton).

    Parameters
    ----------
    A : Automaton
        An automaton.
    keep_events : iterable of str
        Events that remain; every other event of ``A`` is erased.
    name : str, optional
        Name of the result (default ``Project(A)``).

    Returns
    -------
    Automaton
        Deterministic automaton for ``P(L(A))`` and ``P(Lm(A))`` (not minimized; apply
        :func:`minstate`).  States are named by the sets of ``A``-states they stand for.

    Notes
    -----
    Subset construction over the epsilon-closures of the erased events.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["a", "u"],
    ...     [("0", "u", "1"), ("1", "a", "2"), ("0", "a", "0")], "0", ["2"], ["a"])
    >>> project(A, ["a"]).transitions()
    [('{0,1}', 'a', '{0,1,2}'), ('{0,1,2}', 'a', '{0,1,2}')]
    """
    keep = set(keep_events)
    kept = [i for i, e in enumerate(A.events) if e in keep]
    nm = name or f"Project({A.name})"
    evs = [A.events[i] for i in kept]
    ctrl = A.controllable[kept]
    obs = A.observable[kept]
    if A.is_empty:
        return Automaton.empty(nm, evs, ctrl, obs)
    eps = ~np.isin(A.evt, kept)
    e_src, e_dst = A.src[eps], A.dst[eps]
    eps_fwd = forward(A.n_states, e_src, e_dst)

    def closure(states: np.ndarray) -> frozenset[int]:
        r = reachable(A.n_states, e_src, e_dst, states, fwd=eps_fwd)
        return frozenset(np.flatnonzero(r).tolist())

    delta = A.delta()
    start = closure(np.array([A.initial]))
    index = {start: 0}
    order = [start]
    src, evt, dst = [], [], []
    q = deque([start])
    while q:
        S = q.popleft()
        members = np.fromiter(S, dtype=np.int64)
        for j, e in enumerate(kept):
            t = delta[members, e]
            t = t[t >= 0]
            if len(t) == 0:
                continue
            T = closure(np.unique(t))
            if T not in index:
                index[T] = len(order)
                order.append(T)
                q.append(T)
            src.append(index[S])
            evt.append(j)
            dst.append(index[T])
    marked = [bool(A.marked[list(S)].any()) for S in order]
    names = ["{" + ",".join(A.state_name(i) for i in sorted(S)) + "}" for S in order]
    return Automaton.from_arrays(
        nm,
        evs,
        ctrl,
        len(order),
        0,
        marked,
        src,
        evt,
        dst,
        observable=obs,
        state_names=names,
        check=False,
    )


def minstate(A: Automaton, name: str | None = None) -> Automaton:
    """Language-preserving minimization (both ``L(A)`` and ``Lm(A)`` are kept).

    Parameters
    ----------
    A : Automaton
        An automaton.
    name : str, optional
        Name of the result (default: ``A``'s).

    Returns
    -------
    Automaton
        The minimal accessible automaton with the same closed and marked language.
        States are numbered by first occurrence in ``A``; a state is named after the
        first state of its class.

    Notes
    -----
    Moore's partition refinement, vectorized: every round refines all classes at once by
    the signature (class, class of each successor), with a distinguished dump state for
    undefined transitions so that blocking states stay apart from the dump.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["a"],
    ...     [("0", "a", "1"), ("1", "a", "2"), ("2", "a", "1")], "0", ["0", "1", "2"])
    >>> minstate(A).n_states
    1
    """
    A = accessible(A)
    if A.is_empty:
        return A if name is None else A.renamed(name)
    n, m = A.n_states, A.n_events
    D = A.delta().astype(np.int64)
    D = np.where(D < 0, n, D)
    D = np.vstack([D, np.full((1, m), n, dtype=np.int64)])
    kind = np.append(A.marked.astype(np.int64), 2)
    _, block = np.unique(kind, return_inverse=True)
    count = block.max() + 1
    while True:
        sig = np.column_stack([block, block[D]]) if m else block[:, None]
        _, nb = np.unique(sig, axis=0, return_inverse=True)
        nb = nb.ravel()
        if nb.max() + 1 == count:
            break
        block, count = nb, nb.max() + 1
    dump = block[n]
    first_seen = {}
    for s in range(n):  # number classes by first occurrence (deterministic)
        b = int(block[s])
        if b not in first_seen:
            first_seen[b] = s
    reps = np.array(sorted(first_seen.values()), dtype=np.int64)
    renum = np.full(count, -1, dtype=np.int64)
    renum[block[reps]] = np.arange(len(reps))
    sub = D[reps]
    r, e = np.nonzero(block[sub] != dump)
    return Automaton.from_arrays(
        name or A.name,
        A.events,
        A.controllable,
        len(reps),
        int(renum[block[A.initial]]),
        A.marked[reps],
        r,
        e,
        renum[block[sub[r, e]]],
        observable=A.observable,
        state_names=[A.state_name(int(s)) for s in reps],
        check=False,
    )


def _union_tables(A: Automaton, B: Automaton) -> tuple[list[str], np.ndarray, np.ndarray]:
    evs = list(dict.fromkeys(A.events + B.events))
    tA, tB = pair_tables(A, B, evs)
    return evs, tA, tB


def distinguishing_string(
    A: Automaton, B: Automaton, *, marked: bool = True, inclusion: bool = False
) -> tuple[list[str], str] | None:
    """A shortest string on which the languages of ``A`` and ``B`` differ, or None.

    Parameters
    ----------
    A, B : Automaton
        The two automata.
    marked : bool
        Also compare marked languages (otherwise closed languages only).
    inclusion : bool
        Only look for strings of ``A`` missing from ``B`` (tests ``L(A) ⊆ L(B)``).

    Returns
    -------
    (events, reason) or None
        ``reason`` says which language has the string, e.g. ``"in L(A) only"``.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1")], "0", ["1"])
    >>> B = Automaton.from_lists("B", ["0"], ["a"], [], "0", [])
    >>> distinguishing_string(A, B)
    (['a'], 'in L(A) only')
    """
    if A.is_empty or B.is_empty:
        if A.is_empty and B.is_empty:
            return None
        if A.is_empty:
            return None if inclusion else ([], "in L(B) only")
        return [], "in L(A) only"
    evs, tA, tB = _union_tables(A, B)
    found = search_pairs(
        tA,
        tB,
        A.initial,
        B.initial,
        evs,
        on_level=_marking_difference(A.marked, B.marked, B.n_states, marked, inclusion),
        on_expand=_closed_difference(inclusion),
        what=lambda: f"the comparison of {A.name} and {B.name}",
    )
    if found.stopped is None:
        return None
    i, tail, why = found.stopped
    return found.string_to(i) + [evs[e] for e in tail], why


def _marking_difference(
    mA: np.ndarray, mB: np.ndarray, nB: int, marked: bool, inclusion: bool
) -> Callable[[np.ndarray, np.ndarray], tuple[int, list[int], str] | None]:
    """The search hook that stops at the first new pair marked by one side only."""

    def check(codes: np.ndarray, ids: np.ndarray) -> tuple[int, list[int], str] | None:
        if not marked:
            return None
        a, b = codes // nB, codes % nB
        only_a = mA[a] & ~mB[b]
        only_b = np.zeros_like(only_a) if inclusion else mB[b] & ~mA[a]
        bad = only_a | only_b
        if not bad.any():
            return None
        i = int(np.flatnonzero(bad)[0])
        return int(ids[i]), [], ("in Lm(A) only" if only_a[i] else "in Lm(B) only")

    return check


def _closed_difference(
    inclusion: bool,
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[int, list[int], str] | None]:
    """The search hook that stops at the first frontier pair where one side alone
    enables an event (smallest event first, then frontier position)."""

    def check(ids: np.ndarray, ta: np.ndarray, tb: np.ndarray) -> tuple[int, list[int], str] | None:
        da, db = ta >= 0, tb >= 0
        viol = (da & ~db) if inclusion else (da != db)
        if not viol.any():
            return None
        e, i = (int(x[0]) for x in np.nonzero(viol.T))  # smallest event, then state
        return int(ids[i]), [e], "in L(A) only" if da[i, e] else "in L(B) only"

    return check


def language_equal(A: Automaton, B: Automaton, *, marked: bool = True) -> bool:
    """Whether ``L(A) = L(B)`` and (if ``marked``) ``Lm(A) = Lm(B)``.

    Parameters
    ----------
    A : Automaton
        An automaton.
    B : Automaton
        The other automaton.
    marked : bool, optional
        Also compare the marked languages.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1"), ("1", "a", "0")],
    ...     "0", ["0", "1"])
    >>> B = Automaton.from_lists("B", ["x"], ["a"], [("x", "a", "x")], "x", ["x"])
    >>> language_equal(A, B)
    True
    """
    return distinguishing_string(A, B, marked=marked) is None


def is_sublanguage(A: Automaton, B: Automaton, *, marked: bool = True) -> bool:
    """Whether ``L(A) ⊆ L(B)`` and (if ``marked``) ``Lm(A) ⊆ Lm(B)``.

    Parameters
    ----------
    A : Automaton
        An automaton.
    B : Automaton
        The other automaton.
    marked : bool, optional
        Also compare the marked languages.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0"], ["a"], [], "0", ["0"])
    >>> B = Automaton.from_lists("B", ["x"], ["a"], [("x", "a", "x")], "x", ["x"])
    >>> is_sublanguage(A, B), is_sublanguage(B, A)
    (True, False)
    """
    return distinguishing_string(A, B, marked=marked, inclusion=True) is None


def isomorphic(A: Automaton, B: Automaton) -> bool:
    """Whether ``A`` and ``B`` are equal up to a renumbering of states.

    Events are matched by name (with their controllability); initial state, marking and
    transitions must correspond.  State names are ignored.

    Parameters
    ----------
    A : Automaton
        An automaton.
    B : Automaton
        The other automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["p", "q"], ["a"], [("p", "a", "q")], "p", ["q"])
    >>> B = Automaton.from_lists("B", ["y", "x"], ["a"], [("x", "a", "y")], "x", ["y"])
    >>> isomorphic(A, B)
    True
    """
    if A.event_attributes() != B.event_attributes():
        return False
    if (A.n_states, A.n_transitions) != (B.n_states, B.n_transitions):
        return False
    if A.is_empty:
        return True
    col = np.array([B.events.index(e) for e in A.events], dtype=np.int64)
    dA, dB = A.delta(), B.delta()[:, col]
    phi = np.full(A.n_states, -1, dtype=np.int64)
    used = np.zeros(B.n_states, dtype=bool)

    def extend(a0: int, b0: int, phi: np.ndarray, used: np.ndarray) -> bool:
        stack = [(a0, b0)]
        while stack:
            a, b = stack.pop()
            if phi[a] >= 0:
                if phi[a] != b:
                    return False
                continue
            if used[b] or A.marked[a] != B.marked[b]:
                return False
            if not np.array_equal(dA[a] >= 0, dB[b] >= 0):
                return False
            phi[a] = b
            used[b] = True
            for e in np.flatnonzero(dA[a] >= 0):
                stack.append((int(dA[a, e]), int(dB[b, e])))
        return True

    if not extend(A.initial, B.initial, phi, used):
        return False
    return _match_rest(A, B, extend, phi, used)


def _match_rest(A, B, extend, phi, used) -> bool:
    """Backtracking over states unreachable from the initial state (rare, small)."""
    rest = np.flatnonzero(phi < 0)
    if len(rest) == 0:
        return True
    a = int(rest[0])
    for b in np.flatnonzero(~used):
        p2, u2 = phi.copy(), used.copy()
        if extend(a, int(b), p2, u2) and _match_rest(A, B, extend, p2, u2):
            return True
    return False
