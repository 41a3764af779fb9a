"""Partial observation: observers, normality, observability and their supremal sublanguages.

Events whose ``observable`` flag is False are invisible to the supervisor; ``P`` is the
natural projection that erases them.  Every function takes a plant ``G`` (an automaton or
its components, composed by :func:`~hshc.des.ops.sync`) and a specification ``K`` (one
automaton or several whose conjunction is meant), self-looped with the plant events it
lacks as in :func:`~hshc.des.control.supcon`; ``observable_events`` overrides the plant's
observability flags.

Conventions (TCT's, checked against pitct and libFAUDES in
``tests/test_des_observation.py``, which also lists where libFAUDES differs):

* the *legal language* is ``E = Lm(G) ∩ Lm(K)``; the closed one ``L(G) ∩ L(K)``
  (``pr(E)`` when ``G x K`` is trim);
* closed normality is ``(L(G), P)``-normality, ``L(G) ∩ P⁻¹P(L) = L`` for
  ``L = L(G) ∩ L(K)``; marked normality is ``(Lm(G), P)``-normality,
  ``Lm(G) ∩ P⁻¹P(E) = E`` (:func:`is_normal`, :func:`supnorm`);
* the supremal sublanguages are returned minimal and trim, as marked languages (their
  closed language is the closure of the marked one), states named by index.

References
----------
F. Lin and W. M. Wonham, "On observability of discrete-event systems", Information
Sciences 44(3), 1988.
H. Cho and S. I. Marcus, "On supremal languages of classes of sublanguages that arise in
supervisor synthesis problems with partial observation", Math. Control Signals Systems
2(1), 1989.
R. D. Brandt, V. Garg, R. Kumar, F. Lin, S. I. Marcus and W. M. Wonham, "Formulas for
calculating supremal controllable and normal sublanguages", Systems & Control Letters
15(2), 1990.
K. Cai, R. Zhang and W. M. Wonham, "Relative observability of discrete-event systems and
its supremal sublanguages", IEEE Trans. Automatic Control 60(3), 2015.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .automaton import Automaton, DESError, StateLimitError
from .control import supcon
from .ops import as_components, from_exploration, language_equal, minstate, project, sync, trim
from .product import _check_spec_events, explore

__all__ = [
    "ObservationCounterexample",
    "observer",
    "is_normal",
    "normality_counterexample",
    "supnorm",
    "supconnorm",
    "is_observable",
    "observability_counterexample",
    "supconrobs",
    "SUP_ITERATIONS",
    "OBSERVATION_MAX_STATES",
]

Plant = Automaton | Sequence[Automaton]

#: Bound on the rounds of the iterative syntheses (supconnorm, supconrobs).
SUP_ITERATIONS = 1_000

#: The constructions here are Python loops over dictionaries (subset constructions and
#: twin plants, for models of modest size); beyond this many states they stop.
OBSERVATION_MAX_STATES = 2_000_000


def _grown(n: int, what: str) -> None:
    if n > OBSERVATION_MAX_STATES:
        raise StateLimitError(
            f"{what} grew past {OBSERVATION_MAX_STATES:,} states (OBSERVATION_MAX_STATES)"
        )


@dataclass(frozen=True)
class ObservationCounterexample:
    """Two strings the supervisor cannot tell apart, only one of which is legal.

    ``string`` and ``other`` have the same projection.  For normality ``string`` is in
    the specification and ``other`` (a plant string) is not; for observability
    ``string + (event,)`` stays in the specification while ``other + (event,)`` leaves
    it although the plant allows it (``event`` is None for a marking violation:
    ``string`` is marked in the specification and ``other`` is not).
    """

    string: tuple[str, ...]
    other: tuple[str, ...]
    event: str | None
    reason: str

    def __str__(self) -> str:
        def show(s: tuple[str, ...]) -> str:
            return " ".join(s) if s else "ε"

        return f"{show(self.string)} and {show(self.other)} look alike: {self.reason}"


# --------------------------------------------------------------------------- tracking
@dataclass
class _Track:
    """The plant composed with the completed specification: every string of ``L(G)``.

    ``table[t][e]`` is the successor of state ``t`` under event ``e`` (``-1``: the plant
    does not enable ``e``); ``in_k[t]`` whether the strings reaching ``t`` are in
    ``L(K)``, ``g_mark``/``k_mark`` whether they are in ``Lm(G)`` / in ``Lm(G) ∩ Lm(K)``.
    """

    G: Automaton
    table: list[list[int]]
    in_k: list[bool]
    g_mark: list[bool]
    k_mark: list[bool]
    obs: list[bool]
    spec_states: list[tuple[int, ...] | None] | None = None

    @property
    def n_events(self) -> int:
        return self.G.n_events

    def legal(self) -> list[int]:
        """States inside ``L(G) ∩ L(K)``."""
        return [t for t, k in enumerate(self.in_k) if k]


def _plant(G: Plant) -> Automaton:
    parts = as_components(G)
    return parts[0] if len(parts) == 1 else sync(*parts)


def _observable_mask(G: Automaton, observable_events: Iterable[str] | None) -> list[bool]:
    if observable_events is None:
        return [bool(o) for o in G.observable]
    keep = set(observable_events)
    return [e in keep for e in G.events]


def _track(G: Plant, K: Plant, observable_events: Iterable[str] | None) -> _Track:
    """Breadth-first over ``G`` x (each spec completed with a dump), dumps merged."""
    g = _plant(G)
    specs = as_components(K)
    _check_spec_events([g], specs)
    obs = _observable_mask(g, observable_events)
    if g.is_empty:
        return _Track(g, [], [], [], [], obs)
    gd = g.delta().tolist()
    cols = [[sp.events.index(e) if e in sp.event_set else -1 for e in g.events] for sp in specs]
    sd = [sp.delta().tolist() for sp in specs]
    start = (
        g.initial,
        None if any(sp.is_empty for sp in specs) else tuple(sp.initial for sp in specs),
    )
    index = {start: 0}
    order = [start]
    table: list[list[int]] = []
    i = 0
    while i < len(order):
        x, ks = order[i]
        i += 1
        row = [-1] * g.n_events
        for e in range(g.n_events):
            y = gd[x][e]
            if y < 0:
                continue
            nk = ks if ks is None else _spec_step(ks, e, cols, sd)
            key = (y, nk)
            if key not in index:
                index[key] = len(order)
                order.append(key)
                _grown(len(order), "the plant x specification product")
            row[e] = index[key]
        table.append(row)
    gm = [bool(g.marked[x]) for x, _ in order]
    in_k = [ks is not None for _, ks in order]
    km = [
        gm[t]
        and ks is not None
        and all(bool(sp.marked[k]) for sp, k in zip(specs, ks, strict=True))
        for t, (_, ks) in enumerate(order)
    ]
    return _Track(g, table, in_k, gm, km, obs, [ks for _, ks in order])


def _legal(g: Automaton, specs: list[Automaton], name: str) -> Automaton:
    """Trim automaton for ``Lm(G) ∩ Lm(K)`` with the plant's event attributes."""
    if g.is_empty or any(k.is_empty for k in specs):
        return Automaton.empty(name, g.events, g.controllable, g.observable)
    return trim(from_exploration(explore([g], specs), name))


def _spec_step(
    ks: tuple[int, ...], e: int, cols: list[list[int]], sd: list[list[list[int]]]
) -> tuple[int, ...] | None:
    nk = []
    for j, k in enumerate(ks):
        c = cols[j][e]
        if c < 0:
            nk.append(k)
            continue
        z = sd[j][k][c]
        if z < 0:
            return None
        nk.append(z)
    return tuple(nk)


def _automaton(
    tr: _Track,
    states: Sequence[object],
    table: list[list[int]],
    marked: Sequence[bool],
    name: str,
) -> Automaton:
    """An automaton over the plant's alphabet from a state list and a successor table."""
    G = tr.G
    src, evt, dst = [], [], []
    for s, row in enumerate(table):
        for e, d in enumerate(row):
            if d >= 0:
                src.append(s)
                evt.append(e)
                dst.append(d)
    if not states:
        return Automaton.empty(name, G.events, G.controllable, G.observable)
    return Automaton.from_arrays(
        name,
        G.events,
        G.controllable,
        len(states),
        0,
        list(marked),
        src,
        evt,
        dst,
        observable=G.observable,
        check=False,
    )


# --------------------------------------------------------------------------- observer
def observer(
    A: Automaton, observable_events: Iterable[str] | None = None, name: str | None = None
) -> Automaton:
    """The observer of ``A``: a deterministic automaton for ``P(L(A))`` and ``P(Lm(A))``.

    Parameters
    ----------
    A : Automaton
        An automaton.
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those ``A`` flags observable).
    name : str, optional
        Name of the result (default ``Observer(A)``).

    Returns
    -------
    Automaton
        Minimal deterministic automaton over the observable events; a state stands for
        the set of states of ``A`` the observer may be in (the name of the first subset
        of its class).

    Notes
    -----
    Subset construction over the unobservable closures (:func:`~hshc.des.ops.project`,
    which already determinizes), then Moore minimization (:func:`~hshc.des.ops.minstate`).

    References
    ----------
    C. G. Cassandras and S. Lafortune, *Introduction to Discrete Event Systems*, 2nd ed.,
    Springer, 2008, Sect. 2.5.2 (observer automata).

    Examples
    --------
    >>> A = Automaton.from_lists("A", ["0", "1", "2"], ["u", "a"],
    ...     [("0", "u", "1"), ("1", "a", "2"), ("0", "a", "0")], "0", ["2"],
    ...     observable=["a"])
    >>> O = observer(A)
    >>> O.events, O.transitions()
    (('a',), [('{0,1}', 'a', '{0,1,2}'), ('{0,1,2}', 'a', '{0,1,2}')])
    """
    keep = (
        [e for e, o in zip(A.events, A.observable, strict=True) if o]
        if observable_events is None
        else list(observable_events)
    )
    return minstate(project(A, keep), name=name or f"Observer({A.name})")


# --------------------------------------------------------------------------- twin search
def _twin_search(
    tr: _Track,
    second_may_leave: bool,
    violation: Callable[[int, int], tuple[int | None, bool, str] | None],
) -> ObservationCounterexample | None:
    """Breadth-first over pairs (t1, t2) of track states reached by look-alike strings.

    ``t1`` stays in ``L(K)``; ``t2`` too unless ``second_may_leave``.  Unobservable
    events move one side, observable ones both.  ``violation(t1, t2)`` returns
    ``(event, event extends the first string, reason)`` or None; the first pair in BFS
    order with a violation gives the witness (fewest moves).
    """
    if not tr.table or not tr.in_k[0]:
        return None
    tab, ink, obs, m = tr.table, tr.in_k, tr.obs, tr.n_events
    parent: dict[tuple[int, int], tuple[tuple[int, int], int, int] | None] = {(0, 0): None}
    q = deque([(0, 0)])
    while q:
        p = q.popleft()
        v = violation(*p)
        if v is not None:
            return _witness(tr, parent, p, v)
        t1, t2 = p
        for e in range(m):
            a, b = tab[t1][e], tab[t2][e]
            ok_a = a >= 0 and ink[a]
            ok_b = b >= 0 and (second_may_leave or ink[b])
            if obs[e]:
                moves = [((a, b), 2)] if ok_a and ok_b else []
            else:
                moves = ([((a, t2), 0)] if ok_a else []) + ([((t1, b), 1)] if ok_b else [])
            for nxt, side in moves:
                if nxt not in parent:
                    parent[nxt] = (p, e, side)
                    q.append(nxt)
                    _grown(len(parent), "the twin plant")
    return None


def _witness(
    tr: _Track,
    parent: dict[tuple[int, int], tuple[tuple[int, int], int, int] | None],
    p: tuple[int, int],
    v: tuple[int | None, bool, str],
) -> ObservationCounterexample:
    s1: list[str] = []
    s2: list[str] = []
    ev = tr.G.events
    cur = parent[p]
    while cur is not None:
        prev, e, side = cur
        if side in (0, 2):
            s1.append(ev[e])
        if side in (1, 2):
            s2.append(ev[e])
        cur = parent[prev]
    s1.reverse()
    s2.reverse()
    last, extend_first, why = v
    if last is None:
        return ObservationCounterexample(tuple(s1), tuple(s2), None, why)
    if extend_first:
        s1.append(ev[last])
    return ObservationCounterexample(tuple(s1), (*s2, ev[last]), ev[last], why)


# --------------------------------------------------------------------------- normality
def normality_counterexample(
    G: Plant,
    K: Plant,
    *,
    marked: bool = False,
    observable_events: Iterable[str] | None = None,
) -> ObservationCounterexample | None:
    """Two look-alike strings showing that ``K`` is not normal w.r.t. ``G``, or None.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant (components are composed).
    K : Automaton or sequence of Automaton
        The specification (self-looped with the plant events it lacks).
    marked : bool, optional
        Check the marked language ``E = Lm(G) ∩ Lm(K)`` (``Lm(G) ∩ P⁻¹P(E) = E``)
        instead of the closed one ``L(G) ∩ L(K)`` (``L(G) ∩ P⁻¹P(L) = L``).
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    ObservationCounterexample or None
        ``string`` is in the specification's language, ``other`` in the plant's
        (closed, resp. marked) language but not in the specification's, and
        ``P(string) = P(other)``; fewest moves of the twin search.

    Notes
    -----
    Breadth-first search of the twin plant: pairs of product states reached by two
    strings with the same projection (unobservable events move one copy, observable
    events both), the first copy inside the specification.

    References
    ----------
    F. Lin and W. M. Wonham, Information Sciences 44(3), 1988 (normality).

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2"], ["u", "a"],
    ...     [("0", "u", "1"), ("0", "a", "2")], "0", ["0", "1", "2"], observable=["a"])
    >>> K = Automaton.from_lists("K", ["0", "1"], ["u", "a"], [("0", "a", "1")], "0",
    ...     ["0", "1"], observable=["a"])
    >>> print(normality_counterexample(G, K))
    ε and u look alike: u is in the plant, not in K
    """
    tr = _track(G, K, observable_events)
    km, gm, ink = tr.k_mark, tr.g_mark, tr.in_k

    if marked:

        def bad(t1: int, t2: int) -> tuple[int | None, bool, str] | None:
            if km[t1] and gm[t2] and not km[t2]:
                return None, False, "the second is marked in the plant, not in K"
            return None

        return _twin_search(tr, True, bad)

    tab, obs = tr.table, tr.obs

    def leaves(t1: int, t2: int) -> tuple[int | None, bool, str] | None:
        for e in range(tr.n_events):
            b = tab[t2][e]
            if b < 0 or ink[b]:
                continue
            if not obs[e]:
                return e, False, f"{tr.G.events[e]} is in the plant, not in K"
            a = tab[t1][e]
            if a >= 0 and ink[a]:
                return e, True, f"{tr.G.events[e]} is in the plant, not in K"
        return None

    return _twin_search(tr, False, leaves)


def is_normal(
    G: Plant,
    K: Plant,
    *,
    marked: bool = False,
    observable_events: Iterable[str] | None = None,
) -> bool:
    """Whether ``K`` is normal: ``M ∩ P⁻¹P(L) = L`` for its language ``L`` in ``M``.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification; ``L = L(G) ∩ L(K)`` in ``M = L(G)`` (closed), or
        ``L = Lm(G) ∩ Lm(K)`` in ``M = Lm(G)`` (marked).
    marked : bool, optional
        Check the marked language instead of the closed one.
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    bool

    Notes
    -----
    :func:`normality_counterexample` is None.

    References
    ----------
    F. Lin and W. M. Wonham, Information Sciences 44(3), 1988.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1"], ["u", "a"],
    ...     [("0", "u", "1"), ("1", "a", "1")], "0", ["1"], observable=["a"])
    >>> is_normal(G, G), is_normal(G, Automaton.from_lists("K", ["0"], ["u"], [], "0", ["0"]))
    (True, False)
    """
    return (
        normality_counterexample(G, K, marked=marked, observable_events=observable_events) is None
    )


# --------------------------------------------------------------------------- estimates
def _estimates(
    tr: _Track,
    first: Callable[[int], bool],
    second: Callable[[int], bool],
) -> tuple[list[tuple[int, frozenset[int]]], list[list[int]]]:
    """States ``(t, S)``: ``t`` the track state of a string ``s`` that stays where
    ``first`` holds, ``S`` the track states of all look-alikes ``s'`` (``P(s') = P(s)``)
    that stay where ``second`` holds; with the successor table."""
    tab, obs, m = tr.table, tr.obs, tr.n_events

    def closure(S: Iterable[int]) -> frozenset[int]:
        out = set(S)
        stack = list(out)
        while stack:
            x = stack.pop()
            for e in range(m):
                y = tab[x][e]
                if y >= 0 and not obs[e] and second(y) and y not in out:
                    out.add(y)
                    stack.append(y)
        return frozenset(out)

    if not tab or not first(0):
        return [], []
    start = (0, closure([0] if second(0) else []))
    index = {start: 0}
    order = [start]
    table: list[list[int]] = []
    i = 0
    while i < len(order):
        t, S = order[i]
        i += 1
        row = [-1] * m
        for e in range(m):
            a = tab[t][e]
            if a < 0 or not first(a):
                continue
            if obs[e]:
                S2 = closure(y for x in S if (y := tab[x][e]) >= 0 and second(y))
            else:
                S2 = S
            key = (a, S2)
            if key not in index:
                index[key] = len(order)
                order.append(key)
                _grown(len(order), "the observer estimate")
            row[e] = index[key]
        table.append(row)
    return order, table


def _numbered(A: Automaton) -> Automaton:
    """``A`` with its states named by their indices."""
    return A if A.state_names is None else A.replace(state_names=None)


def _kill(table: list[list[int]], dead: Sequence[bool]) -> list[list[int]]:
    """The table without transitions into ``dead`` states."""
    return [[d if d >= 0 and not dead[d] else -1 for d in row] for row in table]


# --------------------------------------------------------------------------- supnorm
def supnorm(
    G: Plant,
    K: Plant,
    name: str | None = None,
    *,
    closed: bool = False,
    observable_events: Iterable[str] | None = None,
) -> Automaton:
    """Supremal ``(Lm(G), P)``-normal sublanguage of ``E = Lm(G) ∩ Lm(K)`` (TCT ``supnorm``).

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification (self-looped with the plant events it lacks).
    name : str, optional
        Name of the result (default ``Supnorm(G,K)``).
    closed : bool, optional
        The supremal normal *closed* sublanguage of ``L(G) ∩ L(K)`` instead (all states
        of the result marked).
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    Automaton
        Minimal trim automaton over the plant's alphabet; ``Lm`` is
        ``E - P⁻¹P(Lm(G) - E)`` (TCT ``supnorm``), or with ``closed`` the closed
        language ``L - P⁻¹P(L(G) - L)Σ*`` for ``L = L(G) ∩ L(K)`` (libFAUDES
        ``SupNormClosed``).  libFAUDES ``SupNorm`` differs: it takes the closed
        language of its candidate, ``L - P⁻¹P(L(G) - L)`` (this function on all-marked
        plant and specification).

    Notes
    -----
    The formula of Lin & Wonham (1988) and Brandt et al. (1990), evaluated on the product
    of ``G x K`` with the observer estimate of the look-alike plant strings: a string is
    unmarked when some look-alike marked plant string is outside ``E`` (with ``closed``:
    removed with all its extensions when a look-alike plant string leaves ``L``).

    References
    ----------
    F. Lin and W. M. Wonham, Information Sciences 44(3), 1988.
    R. D. Brandt et al., Systems & Control Letters 15(2), 1990.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2"], ["u", "a"],
    ...     [("0", "u", "1"), ("0", "a", "2"), ("1", "a", "2")], "0", ["2"],
    ...     observable=["a"])
    >>> K = Automaton.from_lists("K", ["0", "1"], ["u", "a"], [("0", "a", "1")], "0",
    ...     ["1"])
    >>> supnorm(G, K).transitions()
    []
    """
    tr = _track(G, K, observable_events)
    nm = name or f"Supnorm({tr.G.name},{','.join(k.name for k in as_components(K))})"
    legal = tr.in_k
    states, table = _estimates(tr, lambda t: legal[t], lambda t: True)
    if closed:
        dead = [any(not legal[x] for x in S) for _, S in states]
        if not states or dead[0]:
            return _automaton(tr, [], [], [], nm)
        A = _automaton(tr, states, _kill(table, dead), [not d for d in dead], nm)
        return _numbered(minstate(trim(A)))
    km, gm = tr.k_mark, tr.g_mark
    marked = [km[t] and not any(gm[x] and not km[x] for x in S) for t, S in states]
    A = _automaton(tr, states, table, marked, nm)
    return _numbered(minstate(trim(A)))


def supconnorm(
    G: Plant,
    K: Plant,
    name: str | None = None,
    *,
    marked: bool = False,
    observable_events: Iterable[str] | None = None,
) -> Automaton:
    """Supremal controllable and normal sublanguage of ``E = Lm(G) ∩ Lm(K)``.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification (self-looped with the plant events it lacks).
    name : str, optional
        Name of the result (default ``Supconnorm(G,K)``).
    marked : bool, optional
        Require the marked language ``J`` to be ``(Lm(G), P)``-normal as well as its
        closure ``pr(J)`` to be ``(L(G), P)``-normal (TCT ``supscop``); by default only
        the closure (libFAUDES ``SupConNorm``).
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    Automaton
        Minimal trim automaton for the largest ``J ⊆ E`` that is controllable w.r.t.
        ``L(G)`` and normal as ``marked`` says; empty if there is none.

    Raises
    ------
    DESError
        If the iteration does not settle within :data:`SUP_ITERATIONS` rounds.

    Notes
    -----
    The iteration of Cho & Marcus (1989), as libFAUDES runs it: ``J₀ = E``;
    ``J_{i+1} = supcon(G, Lm(J_i) ∩ N_i)`` with ``N_i`` the supremal normal closed
    sublanguage of ``pr(J_i)`` (with ``marked``, also intersected with the supremal
    normal sublanguage of ``J_i``, :func:`supnorm`), until two rounds give the same
    language.  No round
    removes a string of a controllable normal sublanguage of ``E``, so the fixpoint
    is the supremal one.  libFAUDES trims the plant first: for a blocking plant its
    ``SupConNorm`` is this function applied to ``trim(G)``.

    References
    ----------
    H. Cho and S. I. Marcus, Math. Control Signals Systems 2(1), 1989.
    W. M. Wonham and K. Cai, *Supervisory Control of Discrete-Event Systems*, Springer,
    2019, Sect. 6.5 (TCT ``supscop``).

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2", "3"], ["u", "c", "d"],
    ...     [("0", "u", "1"), ("0", "c", "2"), ("1", "c", "3"), ("0", "d", "0")],
    ...     "0", ["0", "1", "2", "3"], controllable=["c", "d"], observable=["c", "d"])
    >>> K = Automaton.from_lists("K", ["0", "1", "2"], ["u", "c", "d"],
    ...     [("0", "u", "1"), ("0", "c", "2"), ("0", "d", "0")], "0", ["0", "1", "2"],
    ...     controllable=["c", "d"])
    >>> sorted(supconnorm(G, K).transitions())
    [('0', 'd', '0'), ('0', 'u', '1')]
    """
    g = _plant(G)
    specs = as_components(K)
    nm = name or f"Supconnorm({g.name},{','.join(k.name for k in specs)})"
    obs = _observable_mask(g, observable_events)
    keep = [e for e, o in zip(g.events, obs, strict=True) if o]
    _check_spec_events([g], specs)
    J = minstate(_legal(g, specs, nm))
    for _ in range(SUP_ITERATIONS):
        if J.is_empty:
            return _numbered(J)
        N = [supnorm(g, J, closed=True, observable_events=keep)]
        if marked:
            N.append(supnorm(g, J, observable_events=keep))
        if any(n.is_empty for n in N):  # (supcon's product cannot start in an empty spec)
            return _numbered(Automaton.empty(nm, g.events, g.controllable, g.observable))
        nxt = minstate(supcon(g, [J, *N], name=nm))
        if language_equal(nxt, J):
            return _numbered(nxt)
        J = nxt
    raise DESError(f"supconnorm did not settle within {SUP_ITERATIONS} rounds")


# --------------------------------------------------------------------------- observability
def observability_counterexample(
    G: Plant,
    K: Plant,
    *,
    all_events: bool = True,
    observable_events: Iterable[str] | None = None,
) -> ObservationCounterexample | None:
    """Two look-alike strings showing that ``K`` is not observable w.r.t. ``G``, or None.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification: closed language ``L(G) ∩ L(K)``, marked ``Lm(G) ∩ Lm(K)``.
    all_events : bool, optional
        Check every event ``σ`` (TCT ``observable``; the default), or only the
        controllable ones (Lin & Wonham's original definition, enough for a
        controllable ``K``).
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    ObservationCounterexample or None
        Strings ``s``, ``s'`` in ``L(G) ∩ L(K)`` with ``P(s) = P(s')`` such that
        ``s σ`` stays in the specification while ``s' σ`` is a plant string outside it
        (``string = s σ``, ``other = s' σ``), or ``s`` is marked in the specification
        and ``s'`` is marked in the plant only (``event`` None).  Fewest moves of the
        twin search.

    Notes
    -----
    Breadth-first search of the twin plant (both copies inside the specification,
    unobservable events move one copy, observable events both); the definition of Lin &
    Wonham (1988) with the marking condition of Wonham & Cai (2019, Sect. 6.2).

    References
    ----------
    F. Lin and W. M. Wonham, Information Sciences 44(3), 1988.
    W. M. Wonham and K. Cai, *Supervisory Control of Discrete-Event Systems*, Springer,
    2019, Sect. 6.2.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2", "3"], ["u", "c"],
    ...     [("0", "u", "1"), ("0", "c", "2"), ("1", "c", "3")], "0", ["0", "1", "2", "3"],
    ...     controllable=["c"], observable=["c"])
    >>> K = Automaton.from_lists("K", ["0", "1", "2"], ["u", "c"],
    ...     [("0", "u", "1"), ("0", "c", "2")], "0", ["0", "1", "2"])
    >>> print(observability_counterexample(G, K))
    c and u c look alike: c extends the first inside K, the second outside
    """
    tr = _track(G, K, observable_events)
    tab, ink, km, gm = tr.table, tr.in_k, tr.k_mark, tr.g_mark
    ctrl = tr.G.controllable
    events = [e for e in range(tr.n_events) if all_events or ctrl[e]]

    def bad(t1: int, t2: int) -> tuple[int | None, bool, str] | None:
        for e in events:
            a, b = tab[t1][e], tab[t2][e]
            if a >= 0 and ink[a] and b >= 0 and not ink[b]:
                return e, True, f"{tr.G.events[e]} extends the first inside K, the second outside"
        if km[t1] and gm[t2] and not km[t2]:
            return None, False, "the first is marked in K, the second only in the plant"
        return None

    return _twin_search(tr, False, bad)


def is_observable(
    G: Plant,
    K: Plant,
    *,
    all_events: bool = True,
    observable_events: Iterable[str] | None = None,
) -> bool:
    """Whether ``K`` is ``(G, P)``-observable (TCT ``observable``).

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification: closed language ``L(G) ∩ L(K)``, marked ``Lm(G) ∩ Lm(K)``.
    all_events : bool, optional
        Check every event (default), or only the controllable ones.
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    bool

    Notes
    -----
    :func:`observability_counterexample` is None.

    References
    ----------
    F. Lin and W. M. Wonham, Information Sciences 44(3), 1988.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2"], ["u", "c"],
    ...     [("0", "u", "1"), ("1", "c", "2")], "0", ["0", "1", "2"],
    ...     controllable=["c"], observable=["c"])
    >>> is_observable(G, G)
    True
    """
    return (
        observability_counterexample(
            G, K, all_events=all_events, observable_events=observable_events
        )
        is None
    )


# --------------------------------------------------------------------------- supconrobs
def _completed(A: Automaton) -> Automaton:
    """``A`` with an unmarked dump state (the last) that takes every missing transition."""
    n, m = A.n_states, A.n_events
    D = A.delta()
    s, e = np.nonzero(D < 0)
    src = np.concatenate([A.src, s, np.full(m, n)])
    evt = np.concatenate([A.evt, e, np.arange(m)])
    dst = np.concatenate([A.dst, np.full(len(s), n), np.full(m, n)])
    return Automaton.from_arrays(
        A.name,
        A.events,
        A.controllable,
        n + 1,
        A.initial,
        np.append(A.marked, False),
        src,
        evt,
        dst,
        observable=A.observable,
    )


def _robs_round(g: Automaton, C: Automaton, J: Automaton, obs: list[str], name: str) -> Automaton:
    """``J`` without the strings that break relative observability w.r.t. ``C``.

    A string ``s σ`` of ``pr(J)`` goes when a look-alike ``s'`` of ``s`` in ``pr(C)``
    has ``s' σ ∈ L(G) - pr(J)``; a marked ``s`` of ``J`` is unmarked when a look-alike
    ``s'`` in ``pr(C) ∩ Lm(G)`` is not in ``J``.
    """
    Jc = _completed(J)
    dump = J.n_states
    tr = _track(g, [C, Jc], obs)
    assert tr.spec_states is not None
    jst = [-1 if ks is None else ks[1] for ks in tr.spec_states]
    in_j = [tr.in_k[t] and jst[t] != dump for t in range(len(jst))]
    j_mark = [in_j[t] and tr.g_mark[t] and bool(Jc.marked[jst[t]]) for t in range(len(jst))]
    states, table = _estimates(tr, lambda t: in_j[t], lambda t: tr.in_k[t])
    tab, gm, ink = tr.table, tr.g_mark, tr.in_k
    for i, (_, S) in enumerate(states):
        for e, d in enumerate(table[i]):
            if d < 0:
                continue
            if any((b := tab[x][e]) >= 0 and not in_j[b] for x in S):
                table[i][e] = -1
    marked = [
        j_mark[t] and not any(gm[x] and ink[x] and not j_mark[x] for x in S) for t, S in states
    ]
    return trim(_automaton(tr, states, table, marked, name))


def supconrobs(
    G: Plant,
    K: Plant,
    name: str | None = None,
    *,
    observable_events: Iterable[str] | None = None,
) -> Automaton:
    """Supremal controllable and relatively observable sublanguage of ``Lm(G) ∩ Lm(K)``.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant.
    K : Automaton or sequence of Automaton
        The specification (self-looped with the plant events it lacks).
    name : str, optional
        Name of the result (default ``Supconrobs(G,K)``).
    observable_events : iterable of str, optional
        The events ``P`` keeps (default: those the plant flags observable).

    Returns
    -------
    Automaton
        Minimal trim automaton for the largest ``J ⊆ C`` that is controllable w.r.t.
        ``L(G)`` and ``C``-observable, with the ambient language
        ``C = Lm(supcon(G, K))`` (TCT ``supconrobs``); empty if there is none.

    Raises
    ------
    DESError
        If the iteration does not settle within :data:`SUP_ITERATIONS` rounds.

    Notes
    -----
    ``J`` is *relatively observable* w.r.t. the ambient ``C`` (Cai, Zhang & Wonham 2015)
    when for all look-alikes ``P(s) = P(s')``: ``s σ ∈ pr(J)``, ``s' ∈ pr(C)`` and
    ``s' σ ∈ L(G)`` imply ``s' σ ∈ pr(J)``; and ``s ∈ J``, ``s' ∈ pr(C) ∩ Lm(G)``
    imply ``s' ∈ J``.  The ambient is the supremal controllable sublanguage of
    ``Lm(G) ∩ Lm(K)``, not ``Lm(G) ∩ Lm(K)`` itself: that is what TCT computes (with
    the larger ambient, look-alikes the supervisor never lets happen would count).
    Starting from ``J = C``, every round removes the strings ``s σ`` (and unmarks the
    strings ``s``) that break the definition, on the product of ``J`` with the observer
    estimate of the look-alikes in ``pr(C) x J``, then applies
    :func:`~hshc.des.control.supcon` (which also trims); the rounds stop when the
    language no longer changes.  A round removes nothing that a controllable
    ``C``-observable sublanguage contains, so the fixpoint is the supremal one.

    References
    ----------
    K. Cai, R. Zhang and W. M. Wonham, "Relative observability of discrete-event systems
    and its supremal sublanguages", IEEE Trans. Automatic Control 60(3), 2015.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2", "3"], ["u", "c"],
    ...     [("0", "u", "1"), ("0", "c", "2"), ("1", "c", "3")], "0", ["0", "1", "2", "3"],
    ...     controllable=["c"], observable=["c"])
    >>> K = Automaton.from_lists("K", ["0", "1", "2"], ["u", "c"],
    ...     [("0", "u", "1"), ("0", "c", "2")], "0", ["0", "1", "2"])
    >>> supconrobs(G, K).transitions()
    [('0', 'u', '1')]
    """
    g = _plant(G)
    specs = as_components(K)
    _check_spec_events([g], specs)
    nm = name or f"Supconrobs({g.name},{','.join(k.name for k in specs)})"
    obs = [e for e, o in zip(g.events, _observable_mask(g, observable_events), strict=True) if o]
    E = _legal(g, specs, nm)
    if E.is_empty:
        return _numbered(E)
    C = J = minstate(supcon(g, E, name=nm))  # the ambient language, as in TCT
    for _ in range(SUP_ITERATIONS):
        if J.is_empty:
            return _numbered(J)
        R = _robs_round(g, C, J, obs, nm)
        if R.is_empty:
            return _numbered(R)
        nxt = minstate(supcon(g, R, name=nm))
        if language_equal(nxt, J):
            return _numbered(nxt)
        J = nxt
    raise DESError(f"supconrobs did not settle within {SUP_ITERATIONS} rounds")
