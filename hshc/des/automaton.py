"""The deterministic finite automaton every algorithm in :mod:`hshc.des` works on.

States are ``0..n-1`` and events ``0..m-1``; transitions are three parallel numpy
arrays (source, event, target) sorted by (source, event).  Names live only in two
lookup tuples and are used for input and output.  An :class:`Automaton` is immutable:
its arrays are read-only and every operation returns a new automaton.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from hshc.errors import HshcError

__all__ = [
    "Automaton",
    "DESError",
    "AutomatonError",
    "UnknownStateError",
    "UnknownEventError",
    "NondeterminismError",
    "NoInitialStateError",
    "AlphabetError",
    "StateLimitError",
    "DEFAULT_MAX_STATES",
]

#: Default bound on the number of states a product may reach before it is stopped.
DEFAULT_MAX_STATES = 50_000_000

IDX = np.int32  # dtype of state indices
EVT = np.int16  # dtype of event indices
#: Largest alphabet: event indices are ``EVT``.
MAX_EVENTS = int(np.iinfo(EVT).max)


class DESError(HshcError, ValueError):
    """Base class of every error raised by :mod:`hshc.des`."""


class AutomatonError(DESError):
    """An automaton could not be built from the given parts."""


class UnknownStateError(AutomatonError):
    """A transition, the initial or a marked state names a state that does not exist."""


class UnknownEventError(AutomatonError):
    """A transition or an event attribute names an event outside the alphabet."""


class NondeterminismError(AutomatonError):
    """Two transitions leave one state with the same event."""


class NoInitialStateError(AutomatonError):
    """The automaton has no initial state."""


class AlphabetError(DESError):
    """Automata disagree on an event's attributes, or a spec uses an event no plant has."""


class StateLimitError(DESError, MemoryError):
    """A product grew past the ``max_states`` limit; the message says how far it got."""


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _duplicates(names: Sequence[str]) -> list[str]:
    seen: set[str] = set()
    dup: list[str] = []
    for x in names:
        if x in seen and x not in dup:
            dup.append(x)
        seen.add(x)
    return dup


@dataclass(frozen=True, eq=False)
class Automaton:
    """A deterministic finite automaton with controllable and observable events.

    Build one from names with :meth:`from_lists`; algorithms use
    :meth:`from_arrays`, which takes integer arrays directly.

    Attributes
    ----------
    name : str
        Name used in reports and files.
    events : tuple of str
        Event names; event ``i`` is ``events[i]``.
    controllable, observable : numpy.ndarray of bool, shape (m,)
        Event attributes.
    n_states : int
        Number of states.
    initial : int
        Index of the initial state.
    marked : numpy.ndarray of bool, shape (n,)
        Marked (desired) states.
    src, evt, dst : numpy.ndarray
        Transitions sorted by ``(src, evt)``.
    state_names : tuple of str or None
        State names; ``None`` means the states are named by their index.

    Examples
    --------
    >>> G = Automaton.from_lists(
    ...     "M", states=["idle", "busy"], events=["s", "f"],
    ...     transitions=[("idle", "s", "busy"), ("busy", "f", "idle")],
    ...     initial="idle", marked=["idle"], controllable=["s"])
    >>> G
    Automaton('M', states=2, transitions=2, events=2)
    >>> G.succ(G.state_index("idle"), G.event_index("s")) == G.state_index("busy")
    True
    """

    name: str
    events: tuple[str, ...]
    controllable: np.ndarray
    observable: np.ndarray
    n_states: int
    initial: int
    marked: np.ndarray
    src: np.ndarray
    evt: np.ndarray
    dst: np.ndarray
    state_names: tuple[str, ...] | None = None

    # ------------------------------------------------------------------ building
    @classmethod
    def from_arrays(
        cls,
        name: str,
        events: Sequence[str],
        controllable: np.ndarray | Sequence[bool],
        n_states: int,
        initial: int,
        marked: np.ndarray | Sequence[bool],
        src: np.ndarray | Sequence[int],
        evt: np.ndarray | Sequence[int],
        dst: np.ndarray | Sequence[int],
        *,
        observable: np.ndarray | Sequence[bool] | None = None,
        state_names: Sequence[str] | None = None,
        check: bool = True,
        presorted: bool = False,
    ) -> Automaton:
        """Build an automaton from integer arrays (the fast path used by algorithms).

        Transitions are sorted by (source, event); ``check`` validates indices and
        determinism with vectorized tests.

        Parameters
        ----------
        name : str
            Name of the result (by default one made from the inputs).
        events : Sequence[str]
            Event names.
        controllable : np.ndarray | Sequence[bool]
            Per event, whether it is controllable.
        n_states : int
            Number of states (``0..n_states-1``).
        initial : int
            The initial state (-1 only for the empty automaton).
        marked : np.ndarray | Sequence[bool]
            Per state, whether it is marked.
        src : np.ndarray | Sequence[int]
            Source state of every transition.
        evt : np.ndarray | Sequence[int]
            Event of every transition.
        dst : np.ndarray | Sequence[int]
            Target state of every transition.
        observable : np.ndarray | Sequence[bool] | None, optional
            Per event, whether it is observable (all by default).
        state_names : Sequence[str] | None, optional
            Whether to name the result's states after the factors' states.
        check : bool, optional
            Validate every rule (off only for arrays built by hshc itself).
        presorted : bool, optional
            The transitions are sorted by (source, event) already.
        """
        m = len(events)
        if m > MAX_EVENTS:
            raise AlphabetError(
                f"automaton {name!r}: {m} events; at most {MAX_EVENTS} (event indices are 16-bit)"
            )
        ctrl = np.asarray(controllable, dtype=bool).copy()
        obs = np.ones(m, dtype=bool) if observable is None else np.asarray(observable, bool).copy()
        mk = np.asarray(marked, dtype=bool).copy()
        s = np.asarray(src, dtype=IDX)
        e = np.asarray(evt, dtype=EVT)
        d = np.asarray(dst, dtype=IDX)
        if not presorted and len(s) > 1:
            order = np.lexsort((e, s))
            s, e, d = s[order], e[order], d[order]
        names = None if state_names is None else tuple(state_names)
        a = cls(
            name=str(name),
            events=tuple(events),
            controllable=_readonly(ctrl),
            observable=_readonly(obs),
            n_states=int(n_states),
            initial=int(initial),
            marked=_readonly(mk),
            src=_readonly(np.ascontiguousarray(s)),
            evt=_readonly(np.ascontiguousarray(e)),
            dst=_readonly(np.ascontiguousarray(d)),
            state_names=names,
        )
        if check:
            a._validate()
        return a

    @classmethod
    def from_lists(
        cls,
        name: str,
        states: Sequence[str],
        events: Sequence[str],
        transitions: Iterable[tuple[str, str, str]],
        initial: str,
        marked: Iterable[str] = (),
        controllable: Iterable[str] = (),
        observable: Iterable[str] | None = None,
    ) -> Automaton:
        """Build an automaton from names.

        Parameters
        ----------
        name : str
            Automaton name.
        states, events : sequence of str
            State and event names, in the order that fixes their indices.
        transitions : iterable of (source, event, target)
            Transitions by name.
        initial : str
            Initial state.
        marked : iterable of str
            Marked states.
        controllable : iterable of str
            Controllable events; the others are uncontrollable.
        observable : iterable of str, optional
            Observable events; all events by default.

        Raises
        ------
        UnknownStateError, UnknownEventError, NondeterminismError, NoInitialStateError
            The message names the offending state, event or transition.
        """
        names = _Names(name, list(states), list(events), initial)
        src, evt, dst = names.transition_arrays(transitions)
        mk = names.flags(marked, "state", "marking")
        ctrl = names.flags(controllable, "event", "controllability")
        obs = None if observable is None else names.flags(observable, "event", "observability")
        return cls.from_arrays(
            name,
            names.events,
            ctrl,
            len(names.states),
            names.sidx[initial],
            mk,
            src,
            evt,
            dst,
            observable=obs,
            state_names=names.states,
            check=False,
        )

    def _validate(self, arrays: bool = True, state_names: bool = True) -> None:
        """Every rule, one method each; ``arrays`` the per-transition rules, ``state_names``
        the uniqueness of state names (both linear in the automaton's size)."""
        self._validate_names(state_names)
        if self.n_states == 0 and self.initial == -1 and self.n_transitions == 0:
            return  # the empty automaton (empty language), e.g. an empty supervisor
        self._validate_initial()
        self._validate_attributes()
        if arrays:
            self._validate_indices()
            self._validate_determinism()

    def _validate_names(self, state_names: bool = True) -> None:
        """Event and state names are unique; one state name per state."""
        nm = f"automaton {self.name!r}"
        dup = _duplicates(self.events)
        if dup:
            raise AutomatonError(f"{nm}: duplicate event name {dup[0]!r}")
        if len(self.events) > MAX_EVENTS:
            raise AlphabetError(
                f"{nm}: {len(self.events)} events; at most {MAX_EVENTS} (event indices are 16-bit)"
            )
        if self.state_names is not None and state_names:
            if len(self.state_names) != self.n_states:
                raise AutomatonError(
                    f"{nm}: {len(self.state_names)} state names for {self.n_states} states"
                )
            dup = _duplicates(self.state_names)
            if dup:
                raise AutomatonError(f"{nm}: duplicate state name {dup[0]!r}")

    def _validate_initial(self) -> None:
        """There are states, and the initial state is one of them."""
        n, nm = self.n_states, f"automaton {self.name!r}"
        if n <= 0:
            raise NoInitialStateError(f"{nm} has no states, so no initial state")
        if not 0 <= self.initial < n:
            raise UnknownStateError(
                f"{nm}: initial state {self.initial} is not a state (0..{n - 1})"
            )

    def _validate_attributes(self) -> None:
        """One marking flag per state, one controllability and observability per event."""
        n, m = self.n_states, len(self.events)
        if len(self.marked) != n or len(self.controllable) != m or len(self.observable) != m:
            raise AutomatonError(
                f"automaton {self.name!r}: attribute arrays do not match {n} states, {m} events"
            )

    def _validate_indices(self) -> None:
        """Transitions name existing states and events."""
        n, m, nm = self.n_states, len(self.events), f"automaton {self.name!r}"
        checks = ((self.src, n, "state"), (self.dst, n, "state"), (self.evt, m, "event"))
        for arr, hi, what in checks:
            if len(arr) and (arr.min() < 0 or arr.max() >= hi):
                bad = int(arr[(arr < 0) | (arr >= hi)][0])
                cls = UnknownStateError if what == "state" else UnknownEventError
                raise cls(f"{nm}: transition uses unknown {what} index {bad}")

    def _validate_determinism(self) -> None:
        """At most one transition per (state, event) (the arrays are sorted by both)."""
        if len(self.src) > 1:
            same = (self.src[1:] == self.src[:-1]) & (self.evt[1:] == self.evt[:-1])
            if same.any():
                i = int(np.flatnonzero(same)[0])
                s, e = int(self.src[i]), int(self.evt[i])
                raise NondeterminismError(
                    f"automaton {self.name!r}: nondeterministic: state "
                    f"{self.state_name(s)!r} has two transitions on event {self.events[e]!r}"
                )

    @classmethod
    def empty(
        cls,
        name: str,
        events: Sequence[str],
        controllable: Sequence[bool] | np.ndarray,
        observable: Sequence[bool] | np.ndarray | None = None,
    ) -> Automaton:
        """The automaton with no states (empty language) over the given alphabet.

        Parameters
        ----------
        name : str
            Name of the result (by default one made from the inputs).
        events : Sequence[str]
            Event names.
        controllable : Sequence[bool] | np.ndarray
            Per event, whether it is controllable.
        observable : Sequence[bool] | np.ndarray | None, optional
            Per event, whether it is observable (all by default).
        """
        z = np.empty(0, dtype=np.int64)
        return cls.from_arrays(
            name,
            events,
            controllable,
            0,
            -1,
            np.empty(0, bool),
            z,
            z,
            z,
            observable=observable,
            state_names=(),
        )

    @property
    def is_empty(self) -> bool:
        """True for the automaton with no states."""
        return self.n_states == 0

    # ------------------------------------------------------------------ queries
    def __repr__(self) -> str:
        return (
            f"Automaton({self.name!r}, states={self.n_states}, "
            f"transitions={self.n_transitions}, events={len(self.events)})"
        )

    @property
    def n_transitions(self) -> int:
        """Number of transitions."""
        return len(self.src)

    @property
    def n_events(self) -> int:
        """Size of the alphabet."""
        return len(self.events)

    def state_name(self, i: int) -> str:
        """Name of state ``i`` (its index when the automaton has no state names).

        Parameters
        ----------
        i : int
            A state index.
        """
        return str(i) if self.state_names is None else self.state_names[i]

    def state_index(self, name: str) -> int:
        """Index of the state called ``name``.

        Parameters
        ----------
        name : str
            Name of the result (by default one made from the inputs).
        """
        if self.state_names is None:
            try:
                i = int(name)
            except ValueError:
                i = -1
            if 0 <= i < self.n_states:
                return i
        elif name in self.state_names:
            return self.state_names.index(name)
        raise UnknownStateError(f"automaton {self.name!r} has no state {name!r}")

    def event_index(self, name: str) -> int:
        """Index of the event called ``name``.

        Parameters
        ----------
        name : str
            Name of the result (by default one made from the inputs).
        """
        try:
            return self.events.index(name)
        except ValueError:
            raise UnknownEventError(f"automaton {self.name!r} has no event {name!r}") from None

    @property
    def event_set(self) -> frozenset[str]:
        """The alphabet as a set of names."""
        return frozenset(self.events)

    @property
    def controllable_events(self) -> frozenset[str]:
        """Names of the controllable events."""
        return frozenset(e for e, c in zip(self.events, self.controllable, strict=True) if c)

    @property
    def uncontrollable_events(self) -> frozenset[str]:
        """Names of the uncontrollable events."""
        return frozenset(e for e, c in zip(self.events, self.controllable, strict=True) if not c)

    def indptr(self) -> np.ndarray:
        """CSR row pointer of the transitions by source state (cached)."""
        ip = self.__dict__.get("_indptr")
        if ip is None:
            ip = np.zeros(self.n_states + 1, dtype=np.int64)
            np.cumsum(np.bincount(self.src, minlength=self.n_states), out=ip[1:])
            object.__setattr__(self, "_indptr", _readonly(ip))
        return ip

    def delta(self) -> np.ndarray:
        """Dense transition table of shape (n, m): target state, or -1 where undefined (cached)."""
        tb = self.__dict__.get("_delta")
        if tb is None:
            tb = np.full((self.n_states, self.n_events), -1, dtype=IDX)
            tb[self.src, self.evt] = self.dst
            object.__setattr__(self, "_delta", _readonly(tb))
        return tb

    def succ(self, state: int, event: int) -> int:
        """Target of ``state`` under ``event``, or -1 if the event is not enabled there.

        Parameters
        ----------
        state : int
            A state index.
        event : int
            An event name.
        """
        ip = self.indptr()
        lo, hi = ip[state], ip[state + 1]
        k = lo + int(np.searchsorted(self.evt[lo:hi], event))
        if k < hi and self.evt[k] == event:
            return int(self.dst[k])
        return -1

    def transitions(self) -> list[tuple[str, str, str]]:
        """All transitions by name, sorted by (source index, event index)."""
        return [
            (self.state_name(int(a)), self.events[int(e)], self.state_name(int(b)))
            for a, e, b in zip(self.src, self.evt, self.dst, strict=True)
        ]

    def event_attributes(self) -> Mapping[str, tuple[bool, bool]]:
        """Map event name -> (controllable, observable)."""
        return {
            e: (bool(c), bool(o))
            for e, c, o in zip(self.events, self.controllable, self.observable, strict=True)
        }

    def renamed(self, name: str) -> Automaton:
        """The same automaton under another name.

        Parameters
        ----------
        name : str
            Name of the result (by default one made from the inputs).
        """
        return self.replace(name=name)

    def replace(self, **kw: object) -> Automaton:
        """A copy with some fields replaced, validated (the per-transition rules only when
        the transition arrays change: they hold for the unchanged ones).

        Parameters
        ----------
        **kw : object
            Fields to change (``name``, ``initial``, ``marked``, ``src``, ...).

        Examples
        --------
        >>> A = Automaton.from_lists("A", ["s"], ["a"], [("s", "a", "s")], "s", ["s"])
        >>> A.replace(initial=5)
        Traceback (most recent call last):
        ...
        hshc.des.automaton.UnknownStateError: automaton 'A': initial state 5 is not a state (0..0)
        """
        fields = dict(
            name=self.name,
            events=self.events,
            controllable=self.controllable,
            n_states=self.n_states,
            initial=self.initial,
            marked=self.marked,
            src=self.src,
            evt=self.evt,
            dst=self.dst,
            observable=self.observable,
            state_names=self.state_names,
        )
        fields.update(kw)
        arrays = any(k in kw for k in ("src", "evt", "dst", "n_states", "events"))
        # fields is a dict of mixed values (mypy sees object); _validate checks them below
        a = Automaton.from_arrays(**fields, presorted=not arrays, check=False)  # type: ignore[arg-type]
        a._validate(arrays=arrays, state_names="state_names" in kw or "n_states" in kw)
        return a


class _Names:
    """The names of :meth:`Automaton.from_lists` and their indices, checked once.

    Raises the errors of :meth:`Automaton.from_lists` (duplicate names, no or an unknown
    initial state) on construction, and for an unknown state or event on lookup.
    """

    def __init__(self, name: str, states: list[str], events: list[str], initial: str) -> None:
        self.name, self.states, self.events = name, states, events
        for kind, seq in (("state", states), ("event", events)):
            dup = _duplicates(seq)
            if dup:
                raise AutomatonError(f"automaton {name!r}: duplicate {kind} name {dup[0]!r}")
        self.sidx = {s: i for i, s in enumerate(states)}
        self.eidx = {e: i for i, e in enumerate(events)}
        if initial is None or initial == "":
            raise NoInitialStateError(f"automaton {name!r} has no initial state")
        if initial not in self.sidx:
            raise UnknownStateError(f"automaton {name!r}: initial state {initial!r} is not a state")

    def state(self, x: str, where: str) -> int:
        """Index of state ``x``, used by ``where`` (for the message)."""
        if x not in self.sidx:
            raise UnknownStateError(f"automaton {self.name!r}: {where} uses unknown state {x!r}")
        return self.sidx[x]

    def event(self, x: str, where: str) -> int:
        """Index of event ``x``, used by ``where`` (for the message)."""
        if x not in self.eidx:
            raise UnknownEventError(f"automaton {self.name!r}: {where} uses unknown event {x!r}")
        return self.eidx[x]

    def transition_arrays(
        self, transitions: Iterable[tuple[str, str, str]]
    ) -> tuple[list[int], list[int], list[int]]:
        """Source, event and target indices; a transition listed twice is kept once, two
        targets for one (state, event) are a :class:`NondeterminismError`."""
        src, evt, dst = [], [], []
        seen: dict[tuple[int, int], int] = {}
        for t in transitions:
            a, ev, b = t
            where = f"transition ({a}, {ev}, {b})"
            i, j, k = self.state(a, where), self.event(ev, where), self.state(b, where)
            if (i, j) in seen:
                if seen[(i, j)] == k:
                    continue  # the same transition listed twice
                raise NondeterminismError(
                    f"automaton {self.name!r}: nondeterministic: state {a!r} has two "
                    f"transitions on event {ev!r} (to {self.states[seen[(i, j)]]!r} and "
                    f"to {b!r})"
                )
            seen[(i, j)] = k
            src.append(i)
            evt.append(j)
            dst.append(k)
        return src, evt, dst

    def flags(self, items: Iterable[str], kind: str, where: str) -> np.ndarray:
        """A boolean per state (``kind='state'``) or event, True for ``items``."""
        look = self.state if kind == "state" else self.event
        out = np.zeros(len(self.states if kind == "state" else self.events), dtype=bool)
        for x in items:
            out[look(x, where)] = True
        return out
