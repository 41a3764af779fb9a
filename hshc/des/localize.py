"""Supervisor localization: one local controller per agent (Cai & Wonham, TCT ``localize``).

A supervisor ``S`` for plant ``G`` is split into local controllers ``LOC_k``, one per
agent ``k`` (a robot, a plant component), each disabling only that agent's own
controllable events.  Together with the plant they have the closed loop of ``S``:
``L(G ∥ LOC_1 ∥ ... ∥ LOC_n) = L(G ∥ S)`` and the same for the marked languages
(*control equivalence*, checked by :func:`is_control_equivalent`).

References
----------
K. Cai and W. M. Wonham, "Supervisor localization: a top-down approach to distributed
control of discrete-event systems", IEEE Trans. Autom. Control 55(3), 605-618, 2010.
R. Su and W. M. Wonham, "Supervisor reduction for discrete-event systems", Discrete
Event Dyn. Syst. 14(1), 31-53, 2004.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .automaton import Automaton, DESError
from .control import (
    SUPREDUCE_MAX_STATES,
    Plant,
    _Cells,
    _consistent_pairs,
    _control_info,
    _reduced_quotient,
)
from .ops import as_components, language_equal, sync

__all__ = ["LocalController", "localize", "is_control_equivalent"]


@dataclass(frozen=True)
class LocalController:
    """One agent's local controller, as :func:`localize` returns it.

    Attributes
    ----------
    agent : str
        The agent's name.
    automaton : Automaton
        The local controller; its alphabet is :attr:`controls` plus :attr:`must_hear`
        plus the agent's own events that change its state.
    controls : tuple of str
        The agent's controllable events that ``S`` disables somewhere or that change
        the local controller's state, in the supervisor's event order (an event ``S``
        never disables and that only labels selfloops is left to the plant and out of
        the alphabet, as in TCT).
    must_hear : tuple of str
        Events of other agents (or of nobody's listed events) on which the local
        controller changes state: it must be told of them.  In the supervisor's order.
    """

    agent: str
    automaton: Automaton
    controls: tuple[str, ...]
    must_hear: tuple[str, ...]

    @property
    def size(self) -> tuple[int, int]:
        """States and transitions of :attr:`automaton`."""
        return self.automaton.n_states, self.automaton.n_transitions


def localize(
    G: Plant,
    S: Automaton,
    agents: Mapping[str, Iterable[str]],
    *,
    name: str = "{supervisor}_LOC_{agent}",
    symbolic: bool = False,
) -> dict[str, LocalController]:
    """Local controllers of supervisor ``S``, one per agent (TCT ``localize``).

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant (or its components).
    S : Automaton
        A controllable, nonblocking supervisor for ``G`` (e.g. from
        :func:`~hshc.des.supcon`).
    agents : mapping of str to iterable of str
        Agent name -> the agent's events.  The ones controllable in ``S`` are the
        events its local controller controls; the others (e.g. its own uncontrollable
        events) are only counted as its own, not as events it must hear.  Events not
        in ``S``'s alphabet are ignored.  Every controllable event ``S`` disables
        should belong to some agent, or the local controllers cannot be control
        equivalent to ``S``.
    name : str, optional
        Name pattern of the local controllers, with ``{supervisor}`` and ``{agent}``.
    symbolic : bool
        Find what the plant allows at each supervisor state (the control data) on BDDs
        (:func:`~hshc.des.symbolic.symbolic_reachable`) instead of exploring ``G ∥ S``
        state by state: for plants of millions of states under a small supervisor.
        The local controllers are the same.

    Returns
    -------
    dict of str to LocalController
        Per agent (in ``agents``' order) its local controller.

    Raises
    ------
    DESError
        If ``S`` has more than :data:`~hshc.des.control.SUPREDUCE_MAX_STATES` states.

    Notes
    -----
    Cai & Wonham (2010) build, for agent ``k``, a *control cover* of ``S`` with respect
    to ``k``'s controllable events ``Σ_k`` alone.  Two states ``x, x'`` of ``S`` are
    *control consistent for k* when (i) no event of ``Σ_k`` enabled at one is disabled
    at the other (``E(x) ∩ D_k(x') = ∅ = E(x') ∩ D_k(x)``, where ``D_k(x)`` are the
    events of ``Σ_k`` the plant allows at some reachable ``(g, x)`` but ``S`` does not)
    and (ii) where the plant can be marked at both, both or neither is marked.  The
    cells are then merged exactly as in :func:`~hshc.des.supreduce` (greedily in state
    index order, a merge kept only if every pair it forces through common events is
    consistent), so the quotient is a congruence: this is supervisor reduction with an
    event mask.  An event of another agent that only labels selfloops of the quotient
    is dropped from the local controller's alphabet (it never needs to hear it); the
    remaining foreign events are :attr:`LocalController.must_hear`; an event of the
    agent itself is dropped too when it only labels selfloops, and one of its
    controllable events only when, besides, ``S`` never disables it.

    The merging is greedy, so the local controllers are small but not minimal (finding
    minimal ones is NP-hard); TCT's ``localize`` uses another order and can differ in
    size.  :func:`is_control_equivalent` checks the result.

    References
    ----------
    K. Cai and W. M. Wonham, "Supervisor localization: a top-down approach to
    distributed control of discrete-event systems", IEEE TAC 55(3), 2010.

    Examples
    --------
    Two machines that must not work at the same time; each one's controller only needs
    to hear the other's start and finish:

    >>> M1 = Automaton.from_lists("M1", ["i", "w"], ["a1", "b1"],
    ...     [("i", "a1", "w"), ("w", "b1", "i")], "i", ["i"], ["a1"])
    >>> M2 = Automaton.from_lists("M2", ["i", "w"], ["a2", "b2"],
    ...     [("i", "a2", "w"), ("w", "b2", "i")], "i", ["i"], ["a2"])
    >>> S = Automaton.from_lists("S", ["0", "1", "2"], ["a1", "b1", "a2", "b2"],
    ...     [("0", "a1", "1"), ("1", "b1", "0"), ("0", "a2", "2"), ("2", "b2", "0")],
    ...     "0", ["0"], ["a1", "a2"])
    >>> loc = localize([M1, M2], S, {"m1": ["a1", "b1"], "m2": ["a2", "b2"]})
    >>> loc["m1"].controls, loc["m1"].must_hear, loc["m1"].size
    (('a1',), ('a2', 'b2'), (2, 3))
    >>> is_control_equivalent([M1, M2], S, loc.values())
    True
    """
    plant = as_components(G)
    out: dict[str, LocalController] = {}
    if S.n_states > SUPREDUCE_MAX_STATES:
        raise DESError(
            f"localize handles supervisors up to {SUPREDUCE_MAX_STATES:,} states; "
            f"{S.name!r} has {S.n_states:,}"
        )
    own = {a: frozenset(evs) for a, evs in agents.items()}
    if S.is_empty:
        for a, evs in own.items():
            ctl = tuple(e for e, c in zip(S.events, S.controllable, strict=True) if c and e in evs)
            loc = _restricted(S.renamed(name.format(supervisor=S.name, agent=a)), ctl)
            out[a] = LocalController(a, loc, ctl, ())
        return out
    E, D, M, T, reached = (_symbolic_control_info if symbolic else _control_info)(plant, S)
    delta = S.delta()
    disabled = D[reached].any(axis=0)
    for a, evs in own.items():
        mine = np.array([e in evs for e in S.events], dtype=bool)
        mask = mine & S.controllable
        cells = _Cells(_consistent_pairs(E, D, M, T, mask), E, delta)
        cells.merge_greedily(reached)
        full = _reduced_quotient(S, cells, E, M, reached, name.format(supervisor=S.name, agent=a))
        moves = np.zeros(S.n_events, dtype=bool)
        moves[full.evt[full.src != full.dst]] = True
        free = ~moves & ~disabled  # never disabled, never a move: the plant alone decides
        ctl = tuple(e for j, e in enumerate(S.events) if mask[j] and not free[j])
        keep = tuple(e for j, e in enumerate(S.events) if (mask[j] and not free[j]) or moves[j])
        hear = tuple(e for j, e in enumerate(S.events) if moves[j] and not mine[j])
        out[a] = LocalController(a, _restricted(full, keep), ctl, hear)
    return out


def _symbolic_control_info(plant: list[Automaton], S: Automaton):
    """:func:`hshc.des.control._control_info` on BDDs: per state of ``S``, its enabled
    events E, the events the plant allows at a reachable ``(g, x)`` and ``S`` does not
    (D), S-marked M, plant-marked at some reachable ``(g, x)`` (T), and reached."""
    from .symbolic import symbolic_reachable

    R = symbolic_reachable(plant, [S])
    bdd, enc, k = R.bdd, R.enc, len(plant)
    n, m = S.n_states, S.n_events
    pm = bdd.true
    for j in range(k):
        u = bdd.false
        for q in np.flatnonzero(plant[j].marked).tolist():
            u |= enc.state(j, q)
        pm &= u
    at = [R.reach & enc.state(k, x) for x in range(n)]
    reached = np.array([a != bdd.false for a in at], dtype=bool)
    T = np.array([(a & pm) != bdd.false for a in at], dtype=bool)
    E = S.delta() >= 0
    D = np.zeros((n, m), dtype=bool)
    for j, e in enumerate(S.events):
        allowed = R.enabled_by(e, range(k))
        for x in np.flatnonzero(reached & ~E[:, j]).tolist():
            D[x, j] = (at[x] & allowed) != bdd.false
    return E, D, S.marked.copy(), T, reached


def _restricted(A: Automaton, keep: Iterable[str]) -> Automaton:
    """``A`` over the events ``keep`` only (the dropped events label selfloops only)."""
    keep_set = set(keep)
    idx = [j for j, e in enumerate(A.events) if e in keep_set]
    new = np.full(A.n_events, -1, dtype=np.int64)
    new[idx] = np.arange(len(idx))
    t = new[A.evt] >= 0
    events = [A.events[j] for j in idx]
    if A.is_empty:
        return Automaton.empty(A.name, events, A.controllable[idx], A.observable[idx])
    return Automaton.from_arrays(
        A.name,
        events,
        A.controllable[idx],
        A.n_states,
        A.initial,
        A.marked,
        A.src[t],
        new[A.evt[t]],
        A.dst[t],
        observable=A.observable[idx],
        state_names=A.state_names,
    )


def is_control_equivalent(
    G: Plant,
    S: Automaton,
    local: Iterable[Automaton | LocalController],
    *,
    symbolic: bool = False,
) -> bool:
    """Whether the plant under the local controllers has the closed loop of ``S``.

    Parameters
    ----------
    G : Automaton or sequence of Automaton
        The plant (or its components).
    S : Automaton
        The supervisor the local controllers stand for.
    local : iterable of Automaton or LocalController
        The local controllers (e.g. ``localize(G, S, agents).values()``).
    symbolic : bool
        Decide it on BDDs: in every reachable state of ``G ∥ S ∥ LOC_1 ∥ ... ∥ LOC_n``
        and for every event the plant allows there, ``S`` allows it exactly when all
        local controllers having it do, and where the plant is marked ``S`` is marked
        exactly when they all are (the two closed loops are deterministic and start
        together, so this is the equality of both languages).

    Returns
    -------
    bool
        ``L(G ∥ LOC_1 ∥ ... ∥ LOC_n) = L(G ∥ S)`` and the same for the marked
        languages.

    Notes
    -----
    Both products are built with :func:`~hshc.des.sync` (the local controllers have
    smaller alphabets than ``S``: an event outside a controller's alphabet is never
    constrained by it) and compared with :func:`~hshc.des.language_equal`.

    References
    ----------
    K. Cai and W. M. Wonham, IEEE TAC 55(3), 2010, Definition 1 (control equivalence).

    Examples
    --------
    >>> M = Automaton.from_lists("M", ["i", "b"], ["s", "f"],
    ...     [("i", "s", "b"), ("b", "f", "i")], "i", ["i"], ["s"])
    >>> S = Automaton.from_lists("S", ["x"], ["s", "f"], [], "x", ["x"], ["s"])
    >>> is_control_equivalent(M, S, [])
    False
    >>> is_control_equivalent(M, S, localize(M, S, {"m": ["s"]}).values())
    True
    """
    plant = as_components(G)
    locs = [x.automaton if isinstance(x, LocalController) else x for x in local]
    if symbolic:
        return _symbolic_equivalent(plant, S, locs)
    return language_equal(sync(*plant, *locs), sync(*plant, S))


def _symbolic_equivalent(plant: list[Automaton], S: Automaton, locs: list[Automaton]) -> bool:
    """:func:`is_control_equivalent` on BDDs (see there)."""
    from .symbolic import symbolic_reachable

    R = symbolic_reachable(plant, [S, *locs])
    bdd, enc, k = R.bdd, R.enc, len(plant)
    ls = list(range(k + 1, k + 1 + len(locs)))
    for e in R.events:
        by_s = R.enabled_by(e, [k])
        by_l = R.enabled_by(e, ls)
        if (R.reach & R.enabled_by(e, range(k)) & ((by_s & ~by_l) | (~by_s & by_l))) != bdd.false:
            return False

    def marked(ks) -> Any:
        u = bdd.true
        for j in ks:
            v = bdd.false
            for q in np.flatnonzero(R.factors[j].marked).tolist():
                v |= enc.state(j, q)
            u &= v
        return u

    pm, sm, lm = marked(range(k)), marked([k]), marked(ls)
    return (R.reach & pm & ((sm & ~lm) | (~sm & lm))) == bdd.false
