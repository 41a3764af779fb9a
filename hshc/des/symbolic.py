"""Symbolic (BDD) supcon of a product of automata, with CUDD through ``dd.cudd``.

Beyond explicit memory the supremal controllable nonblocking supervisor can still be
computed and *counted* on binary decision diagrams: every component's state is encoded
in ``ceil(log2 n)`` boolean variables (current and next copies interleaved), every
event's transition relation is the conjunction of its components' local relations (the
others keep their state and are not mentioned), and the supcon fixpoint of
:func:`hshc.des.fixpoint.supcon_fixpoint` is run on state *sets*: remove the states
where the specification blocks an uncontrollable plant event, close backward under
uncontrollable transitions, keep what can reach a marked state, repeat; then keep what is
reachable.  Only sizes come out (:class:`SymbolicSupcon`); the explicit engine remains
the one that builds supervisors.  Needs the ``dd`` package (``pip install dd``; its
wheels ship CUDD).

References
----------
J. R. Burch, E. M. Clarke, K. L. McMillan, D. L. Dill, L. J. Hwang, "Symbolic model
checking: 10^20 states and beyond", LICS 1990.
S. Miremadi, K. Åkesson, B. Lennartson, "Symbolic computation of reduced guards in
supervisory control", IEEE T-ASE 8(4), 2011 (BDD-based supervisor synthesis as in
Supremica).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .automaton import Automaton, DESError
from .product import align

__all__ = ["SymbolicSupcon", "symbolic_supcon"]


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
    """

    states: int
    transitions: int
    iterations: int
    bdd_nodes: int
    seconds: float


def _bits(n: int) -> int:
    return max(1, math.ceil(math.log2(max(n, 1))))


class _Encoding:
    """BDD variables of every component, and its states as cubes."""

    def __init__(self, bdd, factors: Sequence[Automaton], order: Sequence[int]):
        self.bdd = bdd
        self.cur = [[f"x{k}_{i}" for i in range(_bits(f.n_states))] for k, f in enumerate(factors)]
        self.nxt = [[v + "p" for v in c] for c in self.cur]
        for k in order:
            for a, b in zip(self.cur[k], self.nxt[k], strict=True):
                bdd.declare(a, b)  # interleaved: good for relational products

    def state(self, k: int, q: int, primed: bool = False):
        names = self.nxt[k] if primed else self.cur[k]
        u = self.bdd.true
        for i, v in enumerate(names):
            lit = self.bdd.var(v)
            u &= lit if (q >> i) & 1 else ~lit
        return u

    def valid(self, k: int, n: int):
        u = self.bdd.false
        for q in range(n):
            u |= self.state(k, q)
        return u


def symbolic_supcon(
    plant: Sequence[Automaton],
    spec: Sequence[Automaton],
    progress: Callable[[str], None] | None = None,
) -> SymbolicSupcon:
    """Count the states and transitions of supcon(plant, spec) on BDDs.

    Parameters
    ----------
    plant, spec : sequence of Automaton
        As for :func:`hshc.des.supcon` (specifications use only plant events; an
        event is uncontrollable as the plant says).  List components so that those
        sharing events are adjacent: that is the BDD variable order.
    progress : callable, optional
        Receives one line per fixpoint round with the size of the current set.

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
    try:
        from dd import cudd
    except ImportError as err:  # pragma: no cover - depends on the installation
        raise DESError("symbolic_supcon needs the 'dd' package with CUDD: pip install dd") from err
    t0 = time.perf_counter()
    plant, spec = list(plant), list(spec)
    factors = plant + spec
    alpha = align(factors, authority=plant)
    plant_events = set().union(*(p.event_set for p in plant))
    for s in spec:
        extra = [e for e in s.events if e not in plant_events]
        if extra:
            raise DESError(f"specification uses event {extra[0]!r} that no plant component has")
    bdd = cudd.BDD()
    enc = _Encoding(bdd, factors, _order(plant, spec))
    rel, enabled = _relations(enc, factors, alpha.events)
    valid = bdd.true
    for k, f in enumerate(factors):
        valid &= enc.valid(k, f.n_states)
    marked, init = bdd.true, bdd.true
    for k, f in enumerate(factors):
        mk = bdd.false
        for q in range(f.n_states):
            if f.marked[q]:
                mk |= enc.state(k, q)
        marked &= mk
        init &= enc.state(k, f.initial)
    nplant = len(plant)
    bad = bdd.false
    unc = [e for e, c in zip(alpha.events, alpha.controllable, strict=True) if not c]
    for e in unc:
        pk = [k for k in range(nplant) if e in factors[k].event_set]
        sk = [k for k in range(nplant, len(factors)) if e in factors[k].event_set]
        if sk:
            pe = bdd.true
            for k in pk:
                pe &= enabled[(k, e)]
            se = bdd.true
            for k in sk:
                se &= enabled[(k, e)]
            bad |= pe & ~se
    trans = {e: _event_relation(enc, factors, rel, e) for e in alpha.events}
    ops = _Ops(bdd, enc, factors, trans)
    Z = valid & ~bad
    rounds = 0
    while True:
        rounds += 1
        prev = Z
        Z &= ~ops.backward(valid & ~Z, unc)
        Z = ops.backward(marked & Z, alpha.events, within=Z)
        if progress is not None:
            progress(f"symbolic supcon: round {rounds}, {len(Z):,} BDD nodes")
        if Z == prev:
            break
    if (init & ~Z) != bdd.false:
        return SymbolicSupcon(0, 0, rounds, 0, time.perf_counter() - t0)
    R = ops.forward(init, alpha.events, within=Z)
    nvars = sum(len(c) for c in enc.cur)
    states = int(bdd.count(R, nvars=nvars))
    transitions = 0
    for T, ks in trans.values():
        Rp = bdd.let({a: b for k in ks for a, b in zip(enc.cur[k], enc.nxt[k], strict=True)}, R)
        u = T & R & Rp
        transitions += int(bdd.count(u, nvars=nvars + sum(len(enc.nxt[k]) for k in ks)))
    return SymbolicSupcon(states, transitions, rounds, len(R), time.perf_counter() - t0)


def _order(plant: Sequence[Automaton], spec: Sequence[Automaton]) -> list[int]:
    """Variable order: each spec right after the last plant component it shares events
    with (a buffer between its two machines), so that related bits are close."""
    slots: list[list[int]] = [[k] for k in range(len(plant))]
    for j, s in enumerate(spec):
        last = max((k for k, p in enumerate(plant) if p.event_set & s.event_set), default=0)
        slots[last].append(len(plant) + j)
    return [k for slot in slots for k in slot]


def _relations(enc: _Encoding, factors: Sequence[Automaton], events: Sequence[str]):
    """Per (component, event): local relation R(x, x') and enabling predicate."""
    bdd = enc.bdd
    rel, enabled = {}, {}
    for k, f in enumerate(factors):
        for e in f.events:
            rel[(k, e)] = bdd.false
            enabled[(k, e)] = bdd.false
        for a, ev, b in zip(f.src.tolist(), f.evt.tolist(), f.dst.tolist(), strict=True):
            e = f.events[ev]
            here = enc.state(k, a)
            rel[(k, e)] |= here & enc.state(k, b, primed=True)
            enabled[(k, e)] |= here
    return rel, enabled


def _event_relation(enc: _Encoding, factors: Sequence[Automaton], rel: dict, e: str):
    ks = [k for k, f in enumerate(factors) if e in f.event_set]
    T = enc.bdd.true
    for k in ks:
        T &= rel[(k, e)]
    return T, ks


class _Ops:
    """Pre- and post-images over the partitioned transition relation."""

    def __init__(self, bdd, enc: _Encoding, factors: Sequence[Automaton], trans: dict):
        self.bdd, self.enc, self.trans = bdd, enc, trans
        self.to_next = {}
        self.to_cur = {}
        for e, (_, ks) in trans.items():
            self.to_next[e] = {
                a: b for k in ks for a, b in zip(enc.cur[k], enc.nxt[k], strict=True)
            }
            self.to_cur[e] = {b: a for a, b in self.to_next[e].items()}

    def pre(self, Z, e: str):
        T, _ = self.trans[e]
        Zp = self.bdd.let(self.to_next[e], Z)
        return self.bdd.exist(list(self.to_cur[e]), T & Zp)

    def post(self, Z, e: str):
        T, _ = self.trans[e]
        img = self.bdd.exist(list(self.to_next[e]), T & Z)
        return self.bdd.let(self.to_cur[e], img)

    def backward(self, target, events: Sequence[str], within=None):
        """States reaching ``target`` by ``events`` (staying ``within``, if given)."""
        Y = target
        while True:
            start = Y
            for e in events:  # chaining: each event's image feeds the next one
                p = self.pre(Y, e)
                Y |= p if within is None else (p & within)
            if Y == start:
                return Y

    def forward(self, source, events: Sequence[str], within):
        Y = source
        while True:
            start = Y
            for e in events:
                Y |= self.post(Y, e) & within
            if Y == start:
                return Y
