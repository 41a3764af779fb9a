"""Converters between hshc automata and the reference tools (test-only).

* libFAUDES (``pip install faudes``): :func:`to_faudes` / :func:`from_faudes` build and
  read ``faudes.System`` objects through the libFAUDES API (not through .gen text, so
  the differential tests do not depend on :mod:`hshc.export.gen`).
* TCT (``pip install pitct``): :class:`TctWorkspace` owns a pitct working directory and
  the event-name <-> TCT-number table; :func:`to_pitct` / :func:`from_pitct` use the
  workspace opened last by :func:`open_pitct`.  TCT numbers events (odd controllable,
  even uncontrollable) and always starts in state 0, so :func:`to_pitct` puts the
  initial state first.

The modules import ``faudes`` and ``pitct`` lazily so that importing this file never
fails; tests call ``pytest.importorskip`` first.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hshc.des.automaton import Automaton

__all__ = [
    "to_faudes",
    "from_faudes",
    "TctWorkspace",
    "open_pitct",
    "to_pitct",
    "from_pitct",
]


# --------------------------------------------------------------------------- libFAUDES
def to_faudes(A: Automaton) -> Any:
    """A ``faudes.System`` with the same events, attributes, states and transitions.

    State ``i`` becomes libFAUDES state ``i+1``; states are named when ``A`` has names.
    The empty automaton becomes a system without states.
    """
    import faudes

    g = faudes.System()
    g.Name(A.name)
    for e, c, o in zip(A.events, A.controllable, A.observable, strict=True):
        g.InsEvent(e)
        if c:
            g.SetControllable(e)
        else:
            g.ClrControllable(e)
        if o:
            g.SetObservable(e)
        else:
            g.ClrObservable(e)
    for i in range(A.n_states):
        k = g.InsState(A.state_names[i]) if A.state_names else g.InsState()
        assert k == i + 1, "libFAUDES numbers fresh states 1..n"
    if not A.is_empty:
        g.SetInitState(A.initial + 1)
    for x in np.flatnonzero(A.marked):
        g.SetMarkedState(int(x) + 1)
    ev = [g.EventIndex(e) for e in A.events]
    for a, e, b in zip(A.src, A.evt, A.dst, strict=True):
        g.SetTransition(int(a) + 1, ev[int(e)], int(b) + 1)
    return g


def _faudes_transitions(g: Any) -> list[tuple[int, int, int]]:
    out = []
    it, end = g.TransRelBegin(), g.TransRelEnd()
    while it != end:
        out.append((it.X1(), it.Ev(), it.X2()))
        it.Inc()
    return out


def from_faudes(g: Any, name: str | None = None) -> Automaton:
    """An :class:`Automaton` from a deterministic libFAUDES generator or system.

    States keep libFAUDES's order; a named state keeps its name, an anonymous one is
    named by its libFAUDES index.  A plain ``Generator`` has only uncontrollable,
    observable events.  No initial state gives :meth:`Automaton.empty`.
    """
    events = [g.EventName(e) for e in g.Alphabet()]
    is_system = hasattr(g, "Controllable")
    ctrl = [bool(g.Controllable(e)) for e in events] if is_system else [False] * len(events)
    obs = [bool(g.Observable(e)) for e in events] if is_system else [True] * len(events)
    nm = g.Name() if name is None else name
    init = list(g.InitStates())
    if not init:
        return Automaton.empty(nm, events, ctrl, obs)
    if len(init) > 1:
        raise ValueError(f"libFAUDES generator {nm!r} has {len(init)} initial states")
    states = list(g.States())
    pos = {x: i for i, x in enumerate(states)}
    names = [g.StateName(x) or str(x) for x in states]
    eidx = {g.EventIndex(e): j for j, e in enumerate(events)}
    trans = _faudes_transitions(g)
    marked = np.zeros(len(states), dtype=bool)
    for x in g.MarkedStates():
        marked[pos[x]] = True
    return Automaton.from_arrays(
        nm,
        events,
        ctrl,
        len(states),
        pos[init[0]],
        marked,
        [pos[a] for a, _, _ in trans],
        [eidx[e] for _, e, _ in trans],
        [pos[b] for _, _, b in trans],
        observable=obs,
        state_names=names,
    )


# --------------------------------------------------------------------------- TCT (pitct)
class TctWorkspace:
    """A pitct working directory plus the event-name <-> TCT-number table.

    Event numbers are handed out on first use: the k-th controllable event name gets
    ``2k+1``, the k-th uncontrollable one ``2k``.  One workspace per test keeps the
    numbering consistent across every automaton of the test.
    """

    def __init__(self, folder: str | Path) -> None:
        import pitct

        self.folder = Path(folder)
        pitct.init(str(self.folder), overwrite=True)
        self.number: dict[str, int] = {}
        self.name_of: dict[int, str] = {}
        self._next = [0, 1]  # next even, next odd

    def event_number(self, event: str, controllable: bool) -> int:
        """The TCT number of ``event`` (assigned on first use)."""
        if event in self.number:
            k = self.number[event]
            if (k % 2 == 1) != bool(controllable):
                raise ValueError(f"event {event!r} changed controllability")
            return k
        k = self._next[int(bool(controllable))]
        self._next[int(bool(controllable))] += 2
        self.number[event] = k
        self.name_of[k] = event
        return k

    def put(self, A: Automaton, name: str) -> str:
        """Create DES ``name`` in the workspace from ``A`` (initial state becomes 0)."""
        import pitct

        nums = [self.event_number(e, c) for e, c in zip(A.events, A.controllable, strict=True)]
        if A.is_empty:
            pitct.create(name, 0, [], [])
            return name
        order = [A.initial] + [i for i in range(A.n_states) if i != A.initial]
        tct = {s: k for k, s in enumerate(order)}
        trans = [
            (tct[int(a)], nums[int(e)], tct[int(b)])
            for a, e, b in zip(A.src, A.evt, A.dst, strict=True)
        ]
        marked = sorted(tct[int(i)] for i in np.flatnonzero(A.marked))
        with warnings.catch_warnings():  # pitct warns when the last states are isolated
            warnings.simplefilter("ignore", UserWarning)
            pitct.create(name, A.n_states, trans, marked)
        return name

    def get(
        self, name: str, events: Iterable[str] = (), result_name: str | None = None
    ) -> Automaton:
        """Read DES ``name`` back; ``events`` adds alphabet events TCT does not store.

        TCT keeps no alphabet, only the events used on transitions, so pass the
        expected alphabet to compare automata with unused events.
        """
        import pitct

        n = pitct.statenum(name)
        used = {int(e) for _, e, _ in pitct.trans(name, convert=False)}
        evs = list(dict.fromkeys([*events, *(self.name_of.get(k, str(k)) for k in sorted(used))]))
        num = {e: self.number[e] if e in self.number else int(e) for e in evs}
        ctrl = [num[e] % 2 == 1 for e in evs]
        nm = result_name or name
        if n == 0:
            return Automaton.empty(nm, evs, ctrl)
        eidx = {num[e]: j for j, e in enumerate(evs)}
        tr = [(int(a), int(e), int(b)) for a, e, b in pitct.trans(name, convert=False)]
        marked = np.zeros(n, dtype=bool)
        for x in pitct.marker(name, convert=False):
            marked[int(x)] = True
        return Automaton.from_arrays(
            nm,
            evs,
            ctrl,
            n,
            0,
            marked,
            [a for a, _, _ in tr],
            [eidx[e] for _, e, _ in tr],
            [b for _, _, b in tr],
        )

    def numbers(self, events: Sequence[str]) -> list[int]:
        """TCT numbers of already-known event names (e.g. for ``pitct.project``)."""
        return [self.number[e] for e in events]


_CURRENT: list[TctWorkspace] = []


def open_pitct(folder: str | Path) -> TctWorkspace:
    """Open a fresh pitct workspace in ``folder``; later :func:`to_pitct` calls use it."""
    ws = TctWorkspace(folder)
    _CURRENT[:] = [ws]
    return ws


def _ws() -> TctWorkspace:
    if not _CURRENT:
        raise RuntimeError("call refs.open_pitct(tmp_path) first")
    return _CURRENT[0]


def to_pitct(A: Automaton, name: str) -> str:
    """Create TCT DES ``name`` from ``A`` in the current workspace."""
    return _ws().put(A, name)


def from_pitct(name: str, events: Iterable[str] = ()) -> Automaton:
    """Read TCT DES ``name`` from the current workspace (see :meth:`TctWorkspace.get`)."""
    return _ws().get(name, events)
