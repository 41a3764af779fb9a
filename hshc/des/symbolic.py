"""Symbolic (BDD) supcon of a product of automata, with CUDD through ``dd.cudd``.

Beyond explicit memory the supremal controllable nonblocking supervisor can still be
computed and *counted* on binary decision diagrams: every component's state is encoded
in ``ceil(log2 n)`` boolean variables (current and next copies interleaved), every
event's transition relation is the conjunction of its components' local relations (the
others keep their state and are not mentioned), and the supcon fixpoint of
:func:`hshc.des.fixpoint.supcon_fixpoint` is run on state *sets*: remove the states
where the specification blocks an uncontrollable plant event, close backward under
uncontrollable transitions, keep what can reach a marked state, repeat; then keep what is
reachable.  :func:`symbolic_supcon` only counts (:class:`SymbolicSupcon`);
:func:`symbolic_supervisor` keeps the supervisor's state set on BDDs
(:class:`SymbolicSupervisor`) for the guards of :mod:`hshc.des.guards`.

A component's state may be split into *fields* (:class:`StateFields`: its location and
the values of its variables, issue 25), each encoded in its own bits, so that a guard
can speak of ``H_A3.finished >= 2``; a plain automaton has one field, its state.  The
components are ordered by the FORCE heuristic (Aloul, Markov, Sakallah, GLSVLSI 2003; as
Eclipse ESCET CIF does): components that share events are pulled together.  A BDD
manager that grows past ``max_nodes`` stops the run with the step, event and components
at which it did (:class:`BDDBlowUp`).  Needs the ``dd`` package (``pip install dd``;
its wheels ship CUDD).

References
----------
J. R. Burch, E. M. Clarke, K. L. McMillan, D. L. Dill, L. J. Hwang, "Symbolic model
checking: 10^20 states and beyond", LICS 1990.
S. Miremadi, K. Åkesson, B. Lennartson, "Symbolic computation of reduced guards in
supervisory control", IEEE T-ASE 8(4), 2011 (BDD-based supervisor synthesis as in
Supremica).
F. A. Aloul, I. L. Markov, K. A. Sakallah, "FORCE: a fast and easy-to-implement
variable-ordering heuristic", GLSVLSI 2003.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .automaton import Automaton, DESError
from .product import align

__all__ = [
    "BDDBlowUp",
    "StateFields",
    "SymbolicSupcon",
    "SymbolicSupervisor",
    "exact_count",
    "force_order",
    "symbolic_supcon",
    "ModularCheck",
    "modular_check",
    "symbolic_reachable",
    "symbolic_supervisor",
]

#: Default limit of live BDD nodes (about 1.5 GB in CUDD) before a run stops.
DEFAULT_MAX_NODES = 40_000_000


@dataclass(frozen=True)
class SymbolicSupcon:
    """Size of supcon(plant, spec) computed on BDDs.

    Attributes
    ----------
    states, transitions : int
        Of the trim supervisor (equal to :func:`hshc.des.supcon`'s).
    iterations : int
        Rounds of the controllability / co-reachability fixpoint.
    bdd_nodes : int
        Nodes of the supervisor's state-set BDD.
    seconds : float
        Wall time of the computation.
    peak_nodes : int
        Largest number of live nodes in the BDD manager during the run.
    """

    states: int
    transitions: int
    iterations: int
    bdd_nodes: int
    seconds: float
    peak_nodes: int = 0


class BDDBlowUp(DESError):
    """A BDD step grew past the node limit; the message names the step and the event."""


@dataclass(frozen=True)
class StateFields:
    """How the states of one component split into fields, each encoded in its own bits.

    Attributes
    ----------
    names : tuple of str
        Field names; the first is the location (``""`` for a plain automaton).
    sizes : tuple of int
        Number of values of each field.
    offsets : tuple of int
        Value of code 0 of each field (an int variable's low bound; 0 otherwise).
    kinds : tuple of str
        ``'loc'``, ``'int'`` or ``'bool'`` per field.
    labels : tuple of str
        Location names (codes of the first field).
    codes : tuple of tuple of int
        Per state of the automaton, the code (0-based) of each field.
    """

    names: tuple[str, ...]
    sizes: tuple[int, ...]
    offsets: tuple[int, ...]
    kinds: tuple[str, ...]
    labels: tuple[str, ...]
    codes: tuple[tuple[int, ...], ...]

    @staticmethod
    def plain(a: Automaton) -> StateFields:
        """One field: the automaton's state (named by its state names).

        Parameters
        ----------
        a : Automaton
        """
        labels = tuple(a.state_name(q) for q in range(a.n_states))
        return StateFields(
            ("",),
            (max(a.n_states, 1),),
            (0,),
            ("loc",),
            labels,
            tuple((q,) for q in range(a.n_states)),
        )


def exact_count(bdd, u, names: Sequence[str], memo: dict[int, int] | None = None) -> int:
    """Number of assignments of the variables ``names`` that satisfy ``u``, exactly.

    CUDD counts in a double, which is exact only up to 2^53 (TL(30, 2) has 3.7·10^20
    states); this walks the BDD with Python integers, once per node and level.

    Parameters
    ----------
    bdd : dd.cudd.BDD
    u : BDD node
        Its support must lie in ``names``.
    names : sequence of str
        The variables counted over.
    memo : dict, optional
        Counts of nodes already seen, shared between calls over the same ``names``
        while their roots are alive (the supervisor's transitions per event share most
        of their nodes).

    Examples
    --------
    >>> from dd import cudd
    >>> b = cudd.BDD(); b.declare("x", "y", "z")
    >>> exact_count(b, b.var("x") | b.var("z"), ["x", "y", "z"])
    6
    """
    vs = sorted(names, key=bdd.level_of_var)
    pos = {bdd.level_of_var(v): i for i, v in enumerate(vs)}
    n = len(vs)
    memo = {} if memo is None else memo

    def at(v) -> int:  # position in vs of v's top variable (n for a constant)
        return n if v == bdd.true or v == bdd.false else pos[bdd.level_of_var(v.var)]

    def f(v) -> int:  # assignments of vs[at(v):] satisfying v
        if v == bdd.false:
            return 0
        if v == bdd.true:
            return 1
        key = int(v)
        r = memo.get(key)
        if r is None:
            i = at(v)
            lo, hi = (~v.low, ~v.high) if v.negated else (v.low, v.high)
            r = (f(lo) << (at(lo) - i - 1)) + (f(hi) << (at(hi) - i - 1))
            memo[key] = r
        return r

    return f(u) << at(u)


def _bits(n: int) -> int:
    return max(1, math.ceil(math.log2(max(n, 1))))


class _Encoding:
    """BDD variables of every component's fields, and its states as cubes."""

    def __init__(self, bdd, fields: Sequence[StateFields], order: Sequence[int]):
        self.bdd, self.fields = bdd, list(fields)
        # per component, per field, the variable names of its bits (low bit first)
        self.field_vars = [
            [[f"x{k}_{j}_{i}" for i in range(_bits(n))] for j, n in enumerate(f.sizes)]
            for k, f in enumerate(fields)
        ]
        self.cur = [[v for fv in c for v in fv] for c in self.field_vars]
        self.nxt = [[v + "p" for v in c] for c in self.cur]
        for k in order:
            for a, b in zip(self.cur[k], self.nxt[k], strict=True):
                bdd.declare(a, b)  # interleaved: good for relational products
        self._cubes: dict[tuple[int, int, bool], object] = {}

    def value(self, k: int, j: int, code: int, primed: bool = False):
        u = self.bdd.true
        for i, v in enumerate(self.field_vars[k][j]):
            lit = self.bdd.var(v + ("p" if primed else ""))
            u &= lit if (code >> i) & 1 else ~lit
        return u

    def state(self, k: int, q: int, primed: bool = False):
        key = (k, q, primed)
        if key not in self._cubes:
            u = self.bdd.true
            for j, c in enumerate(self.fields[k].codes[q]):
                u &= self.value(k, j, c, primed)
            self._cubes[key] = u
        return self._cubes[key]

    def valid(self, k: int, n: int):
        u = self.bdd.false
        for q in range(n):
            u |= self.state(k, q)
        return u


def force_order(factors: Sequence[Automaton], start: Sequence[int], rounds: int = 20) -> list[int]:
    """Component order by FORCE: each event pulls the components that have it towards
    their centre of gravity; repeated while the total span of the events shrinks.

    Parameters
    ----------
    factors : sequence of Automaton
        The components (plant and specifications).
    start : sequence of int
        Initial order (indices into ``factors``).
    rounds : int
        At most this many rounds.

    Returns
    -------
    list of int
        The order, a permutation of ``start``.

    Examples
    --------
    >>> A = [Automaton.from_lists(f"A{i}", ["0"], [f"e{i}", f"e{i+1}"], [], "0")
    ...      for i in range(4)]
    >>> force_order(A, [0, 2, 1, 3])
    [0, 1, 2, 3]
    """
    edges: dict[str, list[int]] = {}
    for k, f in enumerate(factors):
        for e in f.events:
            edges.setdefault(e, []).append(k)
    hyper = [ks for ks in edges.values() if len(ks) > 1]
    order = list(start)

    def span(o: list[int]) -> int:
        at = {k: i for i, k in enumerate(o)}
        return sum(max(at[k] for k in ks) - min(at[k] for k in ks) for ks in hyper)

    best = span(order)
    for _ in range(rounds):
        at = {k: float(i) for i, k in enumerate(order)}
        cog = [sum(at[k] for k in ks) / len(ks) for ks in hyper]
        pull: dict[int, list[float]] = {}
        for c, ks in zip(cog, hyper, strict=True):
            for k in ks:
                pull.setdefault(k, []).append(c)
        new = sorted(
            order, key=lambda k: (sum(pull.get(k, [at[k]])) / len(pull.get(k, [at[k]])), at[k])
        )
        s = span(new)
        if s >= best:
            break
        order, best = new, s
    return order


class _Watch:
    """Live-node limit of the BDD manager, looked at every ``every`` steps (reading the
    node count clears CUDD's dead nodes, which slows a run that reads it at every
    image; counting steps rather than seconds keeps runs identical), and the peak CUDD
    records."""

    def __init__(self, bdd, max_nodes: int, every: int = 64):
        self.bdd, self.max_nodes, self.every = bdd, max_nodes, max(1, every)
        self.calls = 0

    def live(self) -> int:
        """Live nodes of the manager, read in constant time (CUDD's node keys less its
        dead ones; ``len(bdd)`` walks the whole unique table, 40 ms at 10^6 nodes)."""
        with warnings.catch_warnings():  # dd warns about a changed unit of 'mem'
            warnings.simplefilter("ignore")
            return int(self.bdd.statistics(exact_node_count=False)["n_nodes"])

    @property
    def peak(self) -> int:
        """Most live nodes the manager held so far (CUDD's own record)."""
        with warnings.catch_warnings():  # dd warns about a changed unit of 'mem'
            warnings.simplefilter("ignore")
            return int(self.bdd.statistics()["peak_live_nodes"])

    def check(
        self,
        step: str,
        event: str | None = None,
        components: Sequence[str] = (),
        owner: str | None = None,
    ) -> None:
        self.calls += 1
        if self.calls % self.every:
            return
        n = self.live()
        if n > self.max_nodes:
            where = f" on event {event!r}" if event else ""
            if owner is not None:
                where = f", image by the events of {owner!r}"
            comps = f" (components {', '.join(components)})" if components else ""
            raise BDDBlowUp(
                f"symbolic synthesis: the BDDs grew beyond {self.max_nodes:,} live nodes "
                f"at {step}{where}{comps}; try another component order or fewer components"
            )


@dataclass
class SymbolicSupervisor:
    """supcon(plant, spec) on BDDs: the supervisor's reachable state set and what it is
    made of, for guards (:mod:`hshc.des.guards`) and counts.

    Attributes
    ----------
    bdd : dd.cudd.BDD
        The manager.
    factors : list of Automaton
        Plant components, then specifications.
    n_plant : int
        How many of ``factors`` are plant components.
    fields : list of StateFields
        Per factor.
    events, controllable : tuple
        The alphabet and its controllability (the plant's).
    reach : BDD node
        The supervisor's reachable states (false: empty supervisor).
    good : BDD node
        The controllable, nonblocking fixpoint (before reachability).
    iterations : int
    peak_nodes : int
    seconds : float
        Wall time so far.
    """

    bdd: Any
    factors: list[Automaton]
    n_plant: int
    fields: list[StateFields]
    enc: _Encoding
    events: tuple[str, ...]
    controllable: tuple[bool, ...]
    trans: dict
    reach: Any
    good: Any
    iterations: int
    watch: _Watch
    seconds: float
    _ops: Any = None
    _allowed: dict = field(default_factory=dict)
    #: (component, event) -> (local relation, enabling predicate)
    rel: dict = field(default_factory=dict)

    @property
    def peak_nodes(self) -> int:
        """Largest number of live BDD nodes seen."""
        return self.watch.peak

    @property
    def nvars(self) -> int:
        """Number of current-state BDD variables."""
        return sum(len(c) for c in self.enc.cur)

    def counts(self) -> tuple[int, int]:
        """States and transitions of the supervisor, exactly.

        Every component is deterministic, so the transitions on ``e`` are as many as
        the supervisor states from which ``e`` stays in the supervisor
        (:meth:`allowed`): one count over the current-state bits per event.
        """
        bdd, R = self.bdd, self.reach
        if R == bdd.false:
            return 0, 0
        cur = [v for c in self.enc.cur for v in c]
        memo: dict[int, int] = {}  # the roots stay alive in self._allowed meanwhile
        states = exact_count(bdd, R, cur, memo)
        transitions = 0
        for e in self.trans:
            transitions += exact_count(bdd, self.allowed(e), cur, memo)
            self.watch.check("counting transitions", e)
        return states, transitions

    def allowed(self, e: str):
        """States of the supervisor from which ``e`` leads to a supervisor state.

        Parameters
        ----------
        e : str
        """
        if e not in self._allowed:
            if self._ops is None:
                self._ops = _Ops(self.bdd, self.enc, self.factors, self.trans)
            self._allowed[e] = self.reach & self._ops.pre(self.reach, e)
        return self._allowed[e]

    def enabled_by(self, e: str, ks: Sequence[int]):
        """States where all factors ``ks`` having ``e`` can take it.

        Parameters
        ----------
        e : str
        ks : sequence of int
        """
        T, tks = self.trans[e]
        sub = self.bdd.true
        for k in ks:
            if k in tks:
                sub &= self.local_enabled(k, e)
        return sub

    def local_enabled(self, k: int, e: str):
        """States where factor ``k`` has a transition on ``e``.

        Parameters
        ----------
        k : int
        e : str
        """
        f = self.factors[k]
        u = self.bdd.false
        j = f.event_index(e)
        for a, ev in zip(f.src.tolist(), f.evt.tolist(), strict=True):
            if ev == j:
                u |= self.enc.state(k, a)
        return u


def _check_alphabet(plant: list[Automaton], spec: list[Automaton]):
    factors = plant + spec
    alpha = align(factors, authority=plant)
    plant_events = set().union(*(p.event_set for p in plant))
    for s in spec:
        extra = [e for e in s.events if e not in plant_events]
        if extra:
            raise DESError(f"specification uses event {extra[0]!r} that no plant component has")
    return factors, alpha


def _setup(plant, spec, fields, order, max_nodes, progress, check_every, reorder):
    """The manager, encoding and transition relations of plant and spec components."""
    try:
        from dd import cudd
    except ImportError as err:  # pragma: no cover - depends on the installation
        raise DESError(
            "symbolic synthesis needs the 'dd' package with CUDD: pip install dd"
        ) from err
    factors, alpha = _check_alphabet(plant, spec)
    flds = [
        (f if f is not None else StateFields.plain(a))
        for a, f in zip(factors, fields or [None] * len(factors), strict=True)
    ]
    start = _order(plant, spec)
    comp_order = force_order(factors, start) if order == "force" else start
    bdd = cudd.BDD()
    bdd.configure(reordering=reorder)
    watch = _Watch(bdd, max_nodes, check_every)
    say = progress or (lambda _: None)
    say("symbolic: component order " + " ".join(factors[k].name for k in comp_order))
    enc = _Encoding(bdd, flds, comp_order)
    valid, marked, init = bdd.true, bdd.true, bdd.true
    for k, f in enumerate(factors):
        valid &= enc.valid(k, f.n_states)
        mk = bdd.false
        for q in range(f.n_states):
            if f.marked[q]:
                mk |= enc.state(k, q)
        marked &= mk
        init &= enc.state(k, f.initial)
        watch.check("encoding the states", components=[f.name])
    rel = _relations(enc, factors, watch)
    trans = {}
    for e in alpha.events:
        trans[e] = _event_relation(enc, factors, rel, e)
        watch.check("the transition relation", e, [factors[k].name for k in trans[e][1]])
    return bdd, factors, alpha, flds, enc, watch, valid, marked, init, rel, trans


def symbolic_reachable(
    plant: Sequence[Automaton],
    others: Sequence[Automaton],
    *,
    max_nodes: int = DEFAULT_MAX_NODES,
    progress: Callable[[str], None] | None = None,
) -> SymbolicSupervisor:
    """The reachable states of the synchronous product of ``plant`` and ``others`` on
    BDDs (no fixpoint: ``good`` is every valid state), with what a
    :class:`SymbolicSupervisor` offers (:meth:`~SymbolicSupervisor.local_enabled`,
    the encoding) to ask questions of it state set by state set.

    Parameters
    ----------
    plant : sequence of Automaton
        The plant components.
    others : sequence of Automaton
        Automata over plant events (a supervisor, local controllers).
    max_nodes : int
        Stop with :class:`BDDBlowUp` when the manager holds more live nodes.
    progress : callable, optional

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> R = symbolic_reachable([M, M.renamed("N")], [])
    >>> R.counts()
    (2, 2)
    """
    t0 = time.perf_counter()
    plant, others = list(plant), list(others)
    bdd, factors, alpha, flds, enc, watch, valid, _, init, _, trans = _setup(
        plant, others, None, "force", max_nodes, progress, 64, False
    )
    ops = _Ops(bdd, enc, factors, trans, watch, len(plant))
    R = ops.forward(init, alpha.events, within=valid)
    return SymbolicSupervisor(
        bdd, factors, len(plant), flds, enc, alpha.events,
        tuple(bool(c) for c in alpha.controllable), trans, R, valid, 0, watch,
        time.perf_counter() - t0,
    )  # fmt: skip


def symbolic_supervisor(
    plant: Sequence[Automaton],
    spec: Sequence[Automaton],
    fields: Sequence[StateFields | None] | None = None,
    *,
    order: str = "force",
    max_nodes: int = DEFAULT_MAX_NODES,
    progress: Callable[[str], None] | None = None,
    check_every: int = 64,
    reorder: bool = False,
) -> SymbolicSupervisor:
    """supcon(plant, spec) on BDDs, kept as a state set (see :class:`SymbolicSupervisor`).

    Parameters
    ----------
    plant, spec : sequence of Automaton
        As for :func:`hshc.des.supcon` (specifications use only plant events).
    fields : sequence of StateFields or None, optional
        Per component (plant then spec), how its states split into location and
        variables (None: one field, the state).
    order : {'force', 'given'}
        Component order of the BDD variables: FORCE (:func:`force_order`) starting from
        each spec next to the last plant component it shares events with, or that
        starting order itself.
    max_nodes : int
        Stop with :class:`BDDBlowUp` when the manager holds more live nodes.
    progress : callable, optional
        Receives one line per step.
    check_every : int
        Steps (images, relations) between two looks at the manager's size.
    reorder : bool
        Let CUDD reorder variables dynamically (off by default: the FORCE order is
        kept, so guards and reports are the same on every run).

    Returns
    -------
    SymbolicSupervisor

    Raises
    ------
    DESError
        ``dd.cudd`` missing, a spec event no plant has, or a blow-up (:class:`BDDBlowUp`).
    """
    t0 = time.perf_counter()
    plant, spec = list(plant), list(spec)
    bdd, factors, alpha, flds, enc, watch, valid, marked, init, rel, trans = _setup(
        plant, spec, fields, order, max_nodes, progress, check_every, reorder
    )
    say = progress or (lambda _: None)
    unc = [e for e, c in zip(alpha.events, alpha.controllable, strict=True) if not c]
    nplant = len(plant)
    bad = bdd.false
    for e in unc:
        pk = [k for k in range(nplant) if e in factors[k].event_set]
        sk = [k for k in range(nplant, len(factors)) if e in factors[k].event_set]
        if sk:
            pe, se = bdd.true, bdd.true
            for k in pk:
                pe &= rel[(k, e)][1]
            for k in sk:
                se &= rel[(k, e)][1]
            bad |= pe & ~se
    ops = _Ops(bdd, enc, factors, trans, watch, nplant)
    Z, rounds = _fixpoint(ops, valid, marked, valid & ~bad, unc, alpha.events, "", say)
    if (init & ~Z) != bdd.false:
        R = bdd.false
    else:
        R = ops.forward(init, alpha.events, within=Z)
    return SymbolicSupervisor(
        bdd, factors, nplant, flds, enc, alpha.events, tuple(bool(c) for c in alpha.controllable),
        trans, R, Z, rounds, watch, time.perf_counter() - t0, rel=rel,
    )  # fmt: skip


@dataclass(frozen=True)
class ModularCheck:
    """Algorithm 1 on BDDs: one supervisor per specification on its local plant, and the
    team verdicts of their conjunction (:func:`modular_check`).

    Attributes
    ----------
    states : tuple of int
        Reachable states of each modular supervisor (``supcon(G_sub,i, K_i)``), in spec
        order.
    nonconflicting : bool
        The plant under all modular supervisors is nonblocking.
    equals_centralized : bool
        Its closed and marked languages are the monolithic supervisor's.
    seconds : float
    """

    states: tuple[int, ...]
    nonconflicting: bool
    equals_centralized: bool
    seconds: float


def _fixpoint(ops: _Ops, valid, marked, Z, unc, events, name: str, say) -> tuple[Any, int]:
    """The supcon fixpoint from ``Z`` (valid states without a bad one): per round, drop
    what reaches outside by uncontrollable events, keep what reaches a marked state.

    A round after which no uncontrollable event leaves ``Z`` would give ``Z`` again (a
    coreach result is coreachable within itself), so it is decided by one pre-image
    instead of two fixpoints; it still counts as a round.
    """
    rounds = 0
    tag = f"{name}: " if name else ""
    while True:
        rounds += 1
        prev = Z
        Z &= ~ops.backward(valid & ~Z, unc, step=f"{tag}round {rounds}: uncontrollable backward")
        Z = ops.backward(marked & Z, events, within=Z, step=f"{tag}round {rounds}: coreach")
        say(f"symbolic supcon: {tag}round {rounds}, {len(Z):,} BDD nodes")
        if Z == prev:
            return Z, rounds
        if (Z & ops.pre_once(valid & ~Z, unc)) == ops.bdd.false:
            return Z, rounds + 1


def _conj(bdd, items) -> Any:
    u = bdd.true
    for x in items:
        u &= x
    return u


def modular_check(
    sup: SymbolicSupervisor,
    local_plants: Sequence[Sequence[int]],
    progress: Callable[[str], None] | None = None,
) -> ModularCheck:
    """The modular supervisors of ``sup``'s specifications and their nonconflict, in
    ``sup``'s manager.

    For specification ``i`` (factor ``n_plant + i`` of ``sup``) and its local plant
    (``local_plants[i]``: indices of the plant components sharing events with it,
    Algorithm 1's ``G_sub,i``) the supcon fixpoint runs over the relations of those
    factors alone, so the supervisor's reachable set ``R_i`` depends on their bits only.
    The plant under all supervisors moves by the full transition relation and stays
    inside ``R_1 ∧ ... ∧ R_n`` (an event of ``G_sub,i`` must lead to a state of
    ``R_i``; one outside it leaves its bits unchanged): its reachable set ``Reach`` is a
    forward fixpoint, it is nonconflicting iff every state of ``Reach`` reaches a
    marked one inside ``Reach``, and it has the monolithic supervisor's languages iff
    ``Reach`` equals ``sup.reach`` (both are deterministic products of the same
    factors, with the same marking).

    Parameters
    ----------
    sup : SymbolicSupervisor
        The monolithic supervisor of all specifications (:func:`symbolic_supervisor`).
    local_plants : sequence of sequence of int
        Per specification, its local plant components.
    progress : callable, optional

    Examples
    --------
    >>> M1 = Automaton.from_lists("M1", ["i", "w"], ["a1", "b1"],
    ...     [("i", "a1", "w"), ("w", "b1", "i")], "i", ["i"], ["a1"])
    >>> M2 = Automaton.from_lists("M2", ["i", "w"], ["a2", "b2"],
    ...     [("i", "a2", "w"), ("w", "b2", "i")], "i", ["i"], ["a2"])
    >>> B = Automaton.from_lists("B", ["0", "1"], ["b1", "a2"],
    ...     [("0", "b1", "1"), ("1", "a2", "0")], "0", ["0"], ["a2"])
    >>> m = modular_check(symbolic_supervisor([M1, M2], [B]), [[0, 1]])
    >>> m.states, m.nonconflicting, m.equals_centralized
    ((6,), True, True)
    """
    t0 = time.perf_counter()
    bdd, enc, F, n = sup.bdd, sup.enc, sup.factors, sup.n_plant
    say = progress or (lambda _: None)
    unc = {e for e, c in zip(sup.events, sup.controllable, strict=True) if not c}
    C, sizes = bdd.true, []
    for j, P in enumerate(local_plants):
        s = n + j
        ks_all = sorted({*P, s})
        evs = [e for e in sup.events if any(e in F[k].event_set for k in P)]
        trans = {}
        for e in evs:
            ks = [k for k in ks_all if e in F[k].event_set]
            trans[e] = (_conj(bdd, (sup.rel[(k, e)][0] for k in ks)), ks)
        ops = _Ops(bdd, enc, F, trans, sup.watch, n)
        valid = _conj(bdd, (enc.valid(k, F[k].n_states) for k in ks_all))
        marked = _conj(
            bdd,
            (
                _conj_or(bdd, (enc.state(k, q) for q in range(F[k].n_states) if F[k].marked[q]))
                for k in ks_all
            ),
        )
        init = _conj(bdd, (enc.state(k, F[k].initial) for k in ks_all))
        bad = bdd.false
        for e in evs:
            if e in unc and e in F[s].event_set:
                pe = _conj(bdd, (sup.rel[(k, e)][1] for k in P if e in F[k].event_set))
                bad |= pe & ~sup.rel[(s, e)][1]
        uev = [e for e in evs if e in unc]
        Z, _ = _fixpoint(ops, valid, marked, valid & ~bad, uev, evs, F[s].name, lambda _: None)
        R = bdd.false if (init & ~Z) != bdd.false else ops.forward(init, evs, within=Z)
        C &= R
        sizes.append(exact_count(bdd, R, [v for k in ks_all for v in enc.cur[k]]))
        say(f"symbolic modular: supervisor of {F[s].name}: {sizes[-1]:,} states")
    full = sup._ops or _Ops(bdd, enc, F, sup.trans, sup.watch, n)
    sup._ops = full
    init = _conj(bdd, (enc.state(k, f.initial) for k, f in enumerate(F)))
    if (init & ~C) != bdd.false:
        reach = bdd.false
    else:
        reach = full.forward(init, sup.events, within=C)
    marked_all = _conj(
        bdd,
        (_conj_or(bdd, (enc.state(k, q) for q in range(f.n_states) if f.marked[q])) for k, f in
         enumerate(F)),
    )  # fmt: skip
    same = reach == sup.reach
    if same:  # the monolithic supervisor's reachable set: nonblocking by construction
        nonconf = reach != bdd.false
    else:
        co = full.backward(marked_all & reach, sup.events, within=reach, step="modular: coreach")
        nonconf = reach != bdd.false and (reach & ~co) == bdd.false
    say(f"symbolic modular: nonconflicting {'yes' if nonconf else 'no'}")
    return ModularCheck(tuple(sizes), nonconf, same, time.perf_counter() - t0)


def _conj_or(bdd, items) -> Any:
    u = bdd.false
    for x in items:
        u |= x
    return u


def symbolic_supcon(
    plant: Sequence[Automaton],
    spec: Sequence[Automaton],
    progress: Callable[[str], None] | None = None,
    *,
    fields: Sequence[StateFields | None] | None = None,
    order: str = "force",
    max_nodes: int = DEFAULT_MAX_NODES,
) -> SymbolicSupcon:
    """Count the states and transitions of supcon(plant, spec) on BDDs.

    Parameters
    ----------
    plant, spec : sequence of Automaton
        As for :func:`hshc.des.supcon` (specifications use only plant events; an
        event is uncontrollable as the plant says).
    progress : callable, optional
        Receives one line per fixpoint round with the size of the current set.
    fields, order, max_nodes
        As for :func:`symbolic_supervisor`.

    Returns
    -------
    SymbolicSupcon

    Raises
    ------
    DESError
        If ``dd.cudd`` is not installed, or a spec uses an event no plant has.

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> K = Automaton.from_lists("K", ["0"], ["f"], [], "0", ["0"])  # forbid f
    >>> r = symbolic_supcon([M], [K])
    >>> r.states, r.transitions
    (1, 0)
    """
    t0 = time.perf_counter()
    sup = symbolic_supervisor(
        plant, spec, fields, order=order, max_nodes=max_nodes, progress=progress
    )
    states, transitions = sup.counts()
    seconds = time.perf_counter() - t0
    nodes = len(sup.reach) if states else 0
    return SymbolicSupcon(states, transitions, sup.iterations, nodes, seconds, sup.peak_nodes)


def _order(plant: Sequence[Automaton], spec: Sequence[Automaton]) -> list[int]:
    """Variable order: each spec right after the last plant component it shares events
    with (a buffer between its two machines), so that related bits are close."""
    slots: list[list[int]] = [[k] for k in range(len(plant))]
    for j, s in enumerate(spec):
        last = max((k for k, p in enumerate(plant) if p.event_set & s.event_set), default=0)
        slots[last].append(len(plant) + j)
    return [k for slot in slots for k in slot]


def _relations(enc: _Encoding, factors: Sequence[Automaton], watch: _Watch):
    """Per (component, event): local relation R(x, x') and enabling predicate."""
    bdd = enc.bdd
    rel = {}
    for k, f in enumerate(factors):
        loc: dict[str, list] = {e: [bdd.false, bdd.false] for e in f.events}
        for a, ev, b in zip(f.src.tolist(), f.evt.tolist(), f.dst.tolist(), strict=True):
            e = f.events[ev]
            here = enc.state(k, a)
            loc[e][0] |= here & enc.state(k, b, primed=True)
            loc[e][1] |= here
        for e, (r, en) in loc.items():
            rel[(k, e)] = (r, en)
        watch.check("the local transition relations", components=[f.name])
    return rel


def _event_relation(enc: _Encoding, factors: Sequence[Automaton], rel: dict, e: str):
    ks = [k for k, f in enumerate(factors) if e in f.event_set]
    T = enc.bdd.true
    for k in ks:
        T &= rel[(k, e)][0]
    return T, ks


class _Ops:
    """Pre- and post-images over the partitioned transition relation.

    Fixpoints iterate over *clusters*: the events of one plant component (a robot, a
    machine) are joined in one relation over the union of their components, with the
    components an event does not move kept as they are, so a sweep over a team of 100
    robots takes 100 relational products instead of 1,200 (the clustering of Burch,
    Clarke and Long, "Symbolic model checking with partitioned transition relations",
    1991).  Each product is one ``and_exists`` of CUDD.
    """

    def __init__(self, bdd, enc: _Encoding, factors: Sequence[Automaton], trans: dict,
                 watch: _Watch | None = None, n_plant: int | None = None):  # fmt: skip
        from dd import cudd

        self._and_exists = cudd.and_exists
        self.bdd, self.enc, self.trans, self.watch = bdd, enc, trans, watch
        self.factors = factors
        self.n_plant = len(factors) if n_plant is None else n_plant
        self.to_next = {}
        self.to_cur = {}
        self.names = {e: [factors[k].name for k in ks] for e, (_, ks) in trans.items()}
        for e, (_, ks) in trans.items():
            self.to_next[e] = {
                a: b for k in ks for a, b in zip(enc.cur[k], enc.nxt[k], strict=True)
            }
            self.to_cur[e] = {b: a for a, b in self.to_next[e].items()}
        self._clusters: dict[tuple[str, ...], list] = {}

    def _identity(self, k: int):
        u = self.bdd.true
        for a, b in zip(self.enc.cur[k], self.enc.nxt[k], strict=True):
            u &= self.bdd.var(a).equiv(self.bdd.var(b))
        return u

    def clusters(self, events: Sequence[str]) -> list:
        """The events grouped by the first plant component that has them: per group
        (name, relation, components, current->next, next->current, current vars, next vars)."""
        key = tuple(events)
        if key in self._clusters:
            return self._clusters[key]
        groups: dict[int, list[str]] = {}
        for e in events:
            ks = self.trans[e][1]
            owner = min((k for k in ks if k < self.n_plant), default=ks[0] if ks else -1)
            groups.setdefault(owner, []).append(e)
        out = []
        for owner, evs in groups.items():
            ks = sorted({k for e in evs for k in self.trans[e][1]})
            T = self.bdd.false
            for e in evs:
                Te, kse = self.trans[e]
                for k in ks:
                    if k not in kse:
                        Te &= self._identity(k)
                T |= Te
            to_next = {
                a: b for k in ks for a, b in zip(self.enc.cur[k], self.enc.nxt[k], strict=True)
            }
            to_cur = {b: a for a, b in to_next.items()}
            name = self.factors[owner].name if owner >= 0 else evs[0]
            out.append((name, T, ks, to_next, to_cur, list(to_next), list(to_cur)))
            if self.watch is not None:
                self.watch.check(
                    "clustering the transition relation", evs[0], [self.factors[k].name for k in ks]
                )
        self._clusters[key] = out
        return out

    def pre(self, Z, e: str):
        T, _ = self.trans[e]
        Zp = self.bdd.let(self.to_next[e], Z)
        return self._and_exists(T, Zp, list(self.to_cur[e]))

    def post(self, Z, e: str):
        T, _ = self.trans[e]
        img = self._and_exists(T, Z, list(self.to_next[e]))
        return self.bdd.let(self.to_cur[e], img)

    def _check(self, step: str, name: str, ks: Sequence[int]) -> None:
        if self.watch is not None:
            self.watch.check(step, None, [self.factors[k].name for k in ks], owner=name)

    def backward(self, target, events: Sequence[str], within=None, step: str = "backward"):
        """States reaching ``target`` by ``events`` (staying ``within``, if given).

        Chaining with local saturation: each cluster's image is applied until it adds
        nothing before the next cluster's (3-4 times fewer products than one image per
        cluster and sweep on the field team).
        """
        Y = target
        cl = self.clusters(events)
        while True:
            start = Y
            for name, T, ks, to_next, _, _, nxt in cl:
                while True:
                    before = Y
                    p = self._and_exists(T, self.bdd.let(to_next, Y), nxt)
                    Y |= p if within is None else (p & within)
                    self._check(step, name, ks)
                    if Y == before:
                        break
            if Y == start:
                return Y

    def pre_once(self, Y, events: Sequence[str]):
        """States with a transition on one of ``events`` into ``Y`` (one pre-image)."""
        out = self.bdd.false
        for name, T, ks, to_next, _, _, nxt in self.clusters(events):
            out |= self._and_exists(T, self.bdd.let(to_next, Y), nxt)
            self._check("one pre-image", name, ks)
        return out

    def forward(self, source, events: Sequence[str], within):
        """States reached from ``source`` by ``events`` inside ``within`` (chaining
        with local saturation, as :meth:`backward`)."""
        Y = source
        cl = self.clusters(events)
        while True:
            start = Y
            for name, T, ks, _, to_cur, cur, _ in cl:
                while True:
                    before = Y
                    Y |= self.bdd.let(to_cur, self._and_exists(T, Y, cur)) & within
                    self._check("reachability", name, ks)
                    if Y == before:
                        break
            if Y == start:
                return Y
