"""Composition of many automata in one pass, without pairwise intermediate products.

A product state is a mixed-radix integer: component ``k`` contributes its local state
times the weight ``w_k = n_0 * ... * n_{k-1}``.  Exploration is breadth-first over whole
frontiers at once: for every event the successors of the entire frontier are computed
with numpy from each participating component's dense transition table, so the Python
loop runs once per (level, event), never per state.

The same explorer serves ``sync`` (every component constrains its own events), ``meet``
(every component constrains every event) and supervisor synthesis, where components are
split into a *plant* part and a *specification* part and the explorer records the
(state, event) pairs that the plant enables and the specification forbids.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .automaton import (
    DEFAULT_MAX_STATES,
    EVT,
    IDX,
    AlphabetError,
    Automaton,
    StateLimitError,
)
from .memory import check_memory, memory_limit

__all__ = ["Alphabet", "Exploration", "align", "explore"]

#: Product spaces up to this many codes use a dense code -> index table.
DENSE_CODES = 1 << 26


@dataclass(frozen=True)
class Alphabet:
    """A global alphabet shared by several automata (union, in order of first appearance)."""

    events: tuple[str, ...]
    controllable: np.ndarray
    observable: np.ndarray

    def index(self) -> dict[str, int]:
        """Event name -> its index in :attr:`events`."""
        return {e: i for i, e in enumerate(self.events)}


def align(
    automata: Sequence[Automaton], *, authority: Sequence[Automaton] | None = None
) -> Alphabet:
    """Union alphabet of ``automata``; attributes must agree.

    When ``authority`` is given (the plant components), event attributes are taken from
    it and the other automata may disagree (a specification's own flags are ignored).

    Parameters
    ----------
    automata : Sequence[Automaton]
    authority : Sequence[Automaton] | None, optional
    """
    names: dict[str, int] = {}
    ctrl: list[bool] = []
    obs: list[bool] = []
    owner: list[str] = []
    ruling = list(authority) if authority is not None else list(automata)
    for a in ruling:
        for e, c, o in zip(a.events, a.controllable, a.observable, strict=True):
            if e in names:
                i = names[e]
                if ctrl[i] != bool(c):
                    was = "controllable" if ctrl[i] else "uncontrollable"
                    now = "controllable" if c else "uncontrollable"
                    raise AlphabetError(
                        f"event {e!r} is {was} in {owner[i]!r} but {now} in {a.name!r}"
                    )
                continue
            names[e] = len(ctrl)
            ctrl.append(bool(c))
            obs.append(bool(o))
            owner.append(a.name)
    for a in automata:
        for e, c, o in zip(a.events, a.controllable, a.observable, strict=True):
            if e not in names:
                names[e] = len(ctrl)
                ctrl.append(bool(c))
                obs.append(bool(o))
                owner.append(a.name)
    return Alphabet(tuple(names), np.array(ctrl, dtype=bool), np.array(obs, dtype=bool))


@dataclass
class Exploration:
    """Result of :func:`explore`: the reachable product and what the spec blocked.

    ``codes[i]`` is the mixed-radix code of product state ``i`` (numbered in BFS order,
    each level sorted by code).  ``blocked_src/blocked_evt`` list the pairs where all
    plant components enable the event but a specification component does not.
    ``bad`` marks states where such a blocked event is uncontrollable.
    """

    alphabet: Alphabet
    factors: list[Automaton]
    weights: np.ndarray
    codes: np.ndarray
    src: np.ndarray
    evt: np.ndarray
    dst: np.ndarray
    blocked_src: np.ndarray
    blocked_evt: np.ndarray
    bad: np.ndarray
    marked_states: np.ndarray

    @property
    def n_states(self) -> int:
        """Number of reachable product states."""
        return len(self.codes)

    def local_states(self, k: int, idx: np.ndarray | None = None) -> np.ndarray:
        """Local state of factor ``k`` in product states ``idx`` (all by default).

        Parameters
        ----------
        k : int
        idx : np.ndarray | None, optional
        """
        c = self.codes if idx is None else self.codes[idx]
        return ((c // self.weights[k]) % self.factors[k].n_states).astype(IDX)

    def marked(self) -> np.ndarray:
        """Product states marked in every factor."""
        return self.marked_states

    def state_names(self, idx: np.ndarray | None = None) -> tuple[str, ...]:
        """Names ``(q1,q2,...)`` of states ``idx`` (all by default) from the factors' names.

        Parameters
        ----------
        idx : np.ndarray | None, optional
        """
        cols = [
            np.asarray([f.state_name(i) for i in range(f.n_states)], dtype=object)[
                self.local_states(k, idx)
            ]
            for k, f in enumerate(self.factors)
        ]
        if len(cols) == 1:
            return tuple(str(x) for x in cols[0])
        return tuple("(" + ",".join(t) + ")" for t in zip(*cols, strict=True))

    def parents(self) -> tuple[np.ndarray, np.ndarray]:
        """The BFS tree: parent state and event of every product state (-1 for state 0).

        States are numbered in BFS order and transitions sorted by source, so the first
        transition into a state comes from its earliest parent: paths in this tree are
        shortest strings.
        """
        par = np.full(self.n_states, -1, dtype=np.int64)
        pev = np.full(self.n_states, -1, dtype=np.int64)
        d, first = np.unique(self.dst, return_index=True)  # min src first
        keep = d != 0
        par[d[keep]] = self.src[first[keep]]
        pev[d[keep]] = self.evt[first[keep]]
        return par, pev

    def string_to(self, i: int) -> tuple[str, ...]:
        """A shortest string from the initial state to product state ``i``.

        Parameters
        ----------
        i : int
            A product state (BFS number).
        """
        par, pev = self.parents()
        out = []
        while i > 0:
            out.append(self.alphabet.events[pev[i]])
            i = int(par[i])
        return tuple(out[::-1])


def _global_tables(factors: Sequence[Automaton], alpha: Alphabet) -> list[np.ndarray]:
    """Per factor, a dense (n_k, m_global) table: target or -1 (also -1 off its alphabet)."""
    gidx = alpha.index()
    tables = []
    for f in factors:
        tb = np.full((f.n_states, len(alpha.events)), -1, dtype=np.int64)
        emap = np.array([gidx[e] for e in f.events], dtype=np.int64)
        if f.n_transitions:
            tb[f.src, emap[f.evt]] = f.dst
        tables.append(tb)
    return tables


def _participants(factors: Sequence[Automaton], alpha: Alphabet) -> list[list[int]]:
    owns = [f.event_set for f in factors]
    return [[k for k, s in enumerate(owns) if e in s] for e in alpha.events]


class _Index:
    """Code -> state index: a dense table for small spaces, sorted arrays otherwise."""

    def __init__(self, space: int):
        self.dense = space <= DENSE_CODES
        if self.dense:
            self.table = np.full(space, -1, dtype=np.int64)
        else:
            self.keys = np.empty(0, dtype=np.int64)
            self.vals = np.empty(0, dtype=np.int64)

    def lookup(self, codes: np.ndarray) -> np.ndarray:
        if self.dense:
            return self.table[codes]
        pos = np.searchsorted(self.keys, codes)
        pos[pos >= len(self.keys)] = 0
        hit = len(self.keys) > 0
        out = np.full(len(codes), -1, dtype=np.int64)
        if hit:
            ok = self.keys[pos] == codes
            out[ok] = self.vals[pos[ok]]
        return out

    def fresh(self, codes: np.ndarray) -> np.ndarray:
        """Distinct values of ``codes`` in order of first occurrence."""
        if len(codes) == 0:
            return codes
        if self.dense:
            pos = np.arange(len(codes), dtype=np.int64)
            self.table[codes[::-1]] = pos[::-1]  # the first occurrence writes last and wins
            win = self.table[codes] == pos
            self.table[codes] = -1
            return codes[win]
        _, first = np.unique(codes, return_index=True)
        return codes[np.sort(first)]

    def add(self, codes: np.ndarray, first: int) -> None:
        ids = np.arange(first, first + len(codes), dtype=np.int64)
        if self.dense:
            self.table[codes] = ids
            return
        keys = np.concatenate([self.keys, codes])
        vals = np.concatenate([self.vals, ids])
        order = np.argsort(keys, kind="stable")
        self.keys, self.vals = keys[order], vals[order]


def _digits(codes: np.ndarray, factors: Sequence[Automaton]) -> list[np.ndarray]:
    """Local state of every factor for each code (one divmod pass per factor)."""
    out = []
    q = codes
    for f in factors:
        q, d = np.divmod(q, max(f.n_states, 1))
        out.append(d)
    return out


_OFF = np.int64(-(1 << 62))  # marks "event undefined" in a code-change column


def _change_columns(tables: list[np.ndarray], weights: np.ndarray) -> list[np.ndarray]:
    """Per factor, (n_k, m): the code change an event causes, or ``_OFF`` if undefined."""
    out = []
    for tb, w in zip(tables, weights, strict=True):
        here = np.arange(tb.shape[0], dtype=np.int64)[:, None]
        out.append(np.ascontiguousarray(np.where(tb >= 0, (tb - here) * w, _OFF).T))
    return out


def _step(
    cols: list[np.ndarray], digits: list[np.ndarray], ks: list[int], e: int
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Whether all factors ``ks`` enable event ``e``, and the code change they cause."""
    if not ks:
        return None, None
    delta = cols[ks[0]][e][digits[ks[0]]]
    ok = delta != _OFF
    for k in ks[1:]:
        d = cols[k][e][digits[k]]
        ok &= d != _OFF
        delta = delta + d
    return ok, delta


def _radix(factors: Sequence[Automaton]) -> tuple[np.ndarray, int]:
    weights = np.ones(len(factors), dtype=np.int64)
    space = 1
    for k, f in enumerate(factors):
        weights[k] = space
        space *= max(f.n_states, 1)
        if space >= 1 << 62:
            raise StateLimitError(
                f"the product of {len(factors)} components has more than 2^62 state "
                "combinations; compose in smaller groups"
            )
    return weights, space


#: Layers needing less than this are expanded without asking how much memory is left.
_SMALL_LAYER = 32 << 20


def _product_name(factors: Sequence[Automaton]) -> str:
    names = [f.name for f in factors]
    shown = ", ".join(names[:4]) + (f", ... ({len(names)} components)" if len(names) > 4 else "")
    return f"the product of {shown}"


def _layer_bytes(frontier: int, m: int, k: int, degree: float, n: int) -> int:
    """Bytes the expansion of a layer of ``frontier`` states may need at its peak.

    The successor table (``m`` int64 rows and a mask), the local states of ``k``
    factors, about 40 bytes per transition found (``degree`` per state, as in the
    previous layer, with a margin) and the growth of the state index.
    """
    nnz = min(m * frontier, int(degree * 1.5 * frontier) + frontier)
    return 9 * m * frontier + 8 * k * frontier + 40 * nnz + 32 * (n + nnz)


def _check_memory(
    limit: int | None, need: int, n: int, frontier: int, factors: Sequence[Automaton]
) -> None:
    """Stop before a layer whose expansion would not fit in ``limit`` bytes."""
    check_memory(limit, need, n, frontier, lambda: _product_name(factors))


def explore(
    plant: Sequence[Automaton],
    spec: Sequence[Automaton] = (),
    *,
    meet: bool = False,
    prune_bad: bool = False,
    max_states: int = DEFAULT_MAX_STATES,
    alphabet: Alphabet | None = None,
    record_blocked: bool = True,
) -> Exploration:
    """Breadth-first exploration of the product of ``plant`` and ``spec`` components.

    Parameters
    ----------
    plant, spec : sequence of Automaton
        An event occurs when every plant component that has it enables it (every plant
        component, with ``meet=True``) and every spec component that has it enables it.
        Events only the spec knows are rejected.
    prune_bad : bool
        Do not expand states where an uncontrollable plant event is blocked by the spec
        (they can never belong to a controllable sublanguage).
    max_states : int
        Stop with :class:`StateLimitError` once more states than this are reached.
    record_blocked : bool
        Keep the (state, event) pairs the spec blocks (``blocked_src/blocked_evt``);
        supcon needs only ``bad`` and skips them.
    meet : bool
        Every plant component constrains every event (``meet``), not only its own
        (``sync``).
    alphabet : Alphabet, optional
        The global alphabet, when the caller aligned it already.

    Returns
    -------
    Exploration
    """
    plant, spec = list(plant), list(spec)
    factors = plant + spec
    alpha = alphabet or align(factors, authority=plant if spec else None)
    _check_spec_events(plant, spec)
    part, spart = _event_participants(plant, spec, alpha, meet)
    weights, space = _radix(factors)
    if any(f.n_states == 0 for f in factors):  # an empty factor: the product is empty
        return _empty_exploration(alpha, factors, weights)
    init = int(sum(int(f.initial) * int(w) for f, w in zip(factors, weights, strict=True)))
    index = _Index(space)
    index.add(np.array([init], dtype=np.int64), 0)
    layers = _Layers(np.array([init], dtype=np.int64))
    cols = _change_columns(_global_tables(factors, alpha), weights)
    marks = [f.marked for f in factors]
    uncontrollable = ~alpha.controllable
    frontier, first, n = layers.codes[0], 0, 1
    m = len(alpha.events)
    limit = memory_limit()
    degree = float(m)
    while len(frontier):
        _check_layer(limit, frontier, m, factors, degree, n)
        digits = _digits(frontier, factors)
        layers.mark_parts.append(_marked_in_all(marks, digits, len(frontier)))
        nxt, bad = _successors(
            frontier, digits, cols, part, spart, uncontrollable, record_blocked, first, layers
        )
        layers.bad_parts.append(bad)
        if prune_bad:
            nxt[:, bad] = -1
        s, ev = np.nonzero((nxt >= 0).T)  # (source, event) order: sorted as automata need
        c = nxt[ev, s]
        del nxt
        degree = len(c) / max(len(frontier), 1)
        frontier, idx = _admit(index, c, n, max_states, factors)
        layers.add_edges(s + first, ev, idx)
        first = n
        n += len(frontier)
        if len(frontier):
            layers.codes.append(frontier)
    return layers.exploration(alpha, factors, weights)


def _empty_exploration(alpha: Alphabet, factors: list[Automaton], weights) -> Exploration:
    """The exploration of a product with an empty factor: no state at all."""
    e, no = np.zeros(0, dtype=IDX), np.zeros(0, dtype=bool)
    ev = e.astype(EVT)
    return Exploration(alpha, factors, weights, np.zeros(0, np.int64), e, ev, e, e, ev, no, no)


def _check_layer(
    limit: int | None, frontier: np.ndarray, m: int, factors: list, degree: float, n: int
) -> None:
    """The explosion guard before expanding a layer: its estimated bytes against ``limit``."""
    _check_memory(
        limit, _layer_bytes(len(frontier), m, len(factors), degree, n), n, len(frontier), factors
    )


def _check_spec_events(plant: list[Automaton], spec: list[Automaton]) -> None:
    """A specification may not use an event that no plant component has."""
    plant_events = set().union(*(p.event_set for p in plant))
    foreign = [e for s in spec for e in s.events if e not in plant_events]
    if foreign:
        raise AlphabetError(f"specification uses event {foreign[0]!r} that no plant component has")


def _event_participants(
    plant: list[Automaton], spec: list[Automaton], alpha: Alphabet, meet: bool
) -> tuple[list[list[int]], list[list[int]]]:
    """Per event, the factors (plant, then spec, numbered as in ``plant + spec``) that
    must enable it: every plant component with ``meet``, else those that have it."""
    if meet:
        part = [list(range(len(plant)))] * len(alpha.events)
    else:
        part = _participants(plant, alpha)
    spart = [[len(plant) + k for k in ks] for ks in _participants(spec, alpha)]
    return part, spart


def _marked_in_all(marks: list[np.ndarray], digits: list[np.ndarray], n: int) -> np.ndarray:
    """Whether each frontier state is marked in every factor."""
    mk = np.ones(n, dtype=bool)
    for k in range(len(marks)):
        mk &= marks[k][digits[k]]
    return mk


def _successors(
    frontier: np.ndarray,
    digits: list[np.ndarray],
    cols: list[np.ndarray],
    part: list[list[int]],
    spart: list[list[int]],
    uncontrollable: np.ndarray,
    record_blocked: bool,
    first: int,
    layers: _Layers,
) -> tuple[np.ndarray, np.ndarray]:
    """The successor code of every frontier state under every event (-1: none), and the
    states where the spec blocks an uncontrollable plant event (``bad``).

    Blocked (state, event) pairs are recorded into ``layers`` when asked.
    """
    m = len(part)
    bad = np.zeros(len(frontier), dtype=bool)
    nxt = np.full((m, len(frontier)), -1, dtype=np.int64)  # one contiguous row per event
    for e in range(m):
        ok, delta = _step(cols, digits, part[e], e)
        if ok is None:
            continue
        if spart[e]:
            sok, sdelta = _step(cols, digits, spart[e], e)
            assert sok is not None and sdelta is not None  # spart[e] is not empty
            if record_blocked or uncontrollable[e]:
                blocked = ok & ~sok
                if uncontrollable[e]:
                    bad |= blocked
                if record_blocked and blocked.any():
                    layers.add_blocked(np.flatnonzero(blocked) + first, e)
            ok &= sok
            delta += sdelta
        np.copyto(nxt[e], frontier + delta, where=ok)
    return nxt, bad


def _admit(
    index: _Index, c: np.ndarray, n: int, max_states: int, factors: Sequence[Automaton]
) -> tuple[np.ndarray, np.ndarray]:
    """Number the new codes among the successors ``c`` (``n`` states so far): the next
    frontier, and the state index of every successor."""
    idx = index.lookup(c)
    new = idx < 0
    frontier = index.fresh(c[new])
    if n + len(frontier) > max_states:
        raise StateLimitError(
            f"{_product_name(factors)} stopped at {n + len(frontier):,} states reached "
            f"(limit max_states={max_states:,}); raise it with --max-states or reduce "
            "the model"
        )
    index.add(frontier, n)
    if new.any():
        idx[new] = index.lookup(c[new])
    return frontier, idx


class _Layers:
    """What :func:`explore` collects level by level, joined at the end."""

    def __init__(self, start: np.ndarray) -> None:
        self.codes = [start]
        self.src: list[np.ndarray] = []
        self.evt: list[np.ndarray] = []
        self.dst: list[np.ndarray] = []
        self.blk_s: list[np.ndarray] = []
        self.blk_e: list[np.ndarray] = []
        self.bad_parts: list[np.ndarray] = []
        self.mark_parts: list[np.ndarray] = []

    def add_edges(self, s: np.ndarray, ev: np.ndarray, idx: np.ndarray) -> None:
        self.src.append(s.astype(IDX))
        self.evt.append(ev.astype(EVT))
        self.dst.append(idx.astype(IDX))

    def add_blocked(self, states: np.ndarray, e: int) -> None:
        self.blk_s.append(states)
        self.blk_e.append(np.full(len(states), e, dtype=EVT))

    def exploration(
        self, alpha: Alphabet, factors: list[Automaton], weights: np.ndarray
    ) -> Exploration:
        def cat(parts: list[np.ndarray], dtype: type) -> np.ndarray:
            if not parts:
                return np.empty(0, dtype)
            return np.concatenate(parts).astype(dtype, copy=False)

        return Exploration(
            alphabet=alpha,
            factors=factors,
            weights=weights,
            codes=np.concatenate(self.codes),
            src=cat(self.src, IDX),
            evt=cat(self.evt, EVT),
            dst=cat(self.dst, IDX),
            blocked_src=cat(self.blk_s, IDX),
            blocked_evt=cat(self.blk_e, EVT),
            bad=cat(self.bad_parts, bool),
            marked_states=cat(self.mark_parts, bool),
        )
