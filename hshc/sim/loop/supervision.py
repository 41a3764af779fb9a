"""Supervisors at run time, and the two monitors.

* :class:`SupervisorBank` keeps the current state of every modular supervisor.  An event
  is *enabled* when every supervisor whose alphabet contains it has a transition on it
  from its current state (events outside a supervisor's alphabet are not its concern).
  An empty bank (``--supervision off``) enables everything: the plant alone.
* :class:`Monitor` re-checks every executed event on an independent product-state
  tracker of plant || all supervisors (the supervised closed loop) and counts the
  events outside the supervised language.
* :class:`SpecMonitor` checks every executed event against each specification of the
  system on its own alphabet, independently of the supervisors: what an ablation
  measures (docs/runtime.md, "Monitors").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hshc.des import Automaton

__all__ = ["SupervisorBank", "Monitor", "SpecMonitor", "Violation", "SpecViolation"]


class _Tracker:
    """Current states of several supervisors or automata and the index event -> holders.

    An :class:`Automaton` is tracked on its transition array; an *on-line* supervisor (an
    object with ``events``, ``enabled(event)``, ``execute(event)``, ``state_name()`` and
    ``quotient``, such as :class:`hshc.des.symmetry.SymmetricSupervisor` of a large team,
    or ``marked()`` instead of ``quotient``: a supervisor as guards, ``S_guards.yaml``)
    through its methods.
    """

    def __init__(self, automata: Sequence):
        self.automata = list(automata)
        self.online = [k for k, a in enumerate(self.automata) if not isinstance(a, Automaton)]
        for k in self.online:
            self.automata[k].reset()
        self.state = [a.initial if isinstance(a, Automaton) else -1 for a in self.automata]
        self.holders: dict[str, list[tuple[int, int]]] = {}
        self._delta = [a.delta() if isinstance(a, Automaton) else None for a in self.automata]
        for k, a in enumerate(self.automata):
            for j, e in enumerate(a.events):
                self.holders.setdefault(e, []).append((k, j))

    def _allows(self, k: int, j: int, event: str) -> bool:
        d = self._delta[k]
        return bool(d[self.state[k], j] >= 0) if d is not None else self.automata[k].enabled(event)

    def blockers(self, event: str) -> list[str]:
        """Names of the automata that know ``event`` and cannot take it now."""
        return [
            self.automata[k].name
            for k, j in self.holders.get(event, ())
            if not self._allows(k, j, event)
        ]

    def advance(self, event: str) -> None:
        """Advance every automaton that knows ``event`` (one that blocks it stays put)."""
        for k, j in self.holders.get(event, ()):
            d = self._delta[k]
            if d is None:
                self.automata[k].execute(event)
                continue
            nxt = d[self.state[k], j]
            if nxt >= 0:
                self.state[k] = int(nxt)

    def marked(self) -> bool:
        """Every automaton is in a marked state."""
        return all(
            bool(a.marked[s]) if isinstance(a, Automaton) else _online_marked(a)
            for a, s in zip(self.automata, self.state, strict=True)
        )

    def state_names(self) -> dict[str, str]:
        """Automaton name -> current state name."""
        return {
            a.name: a.state_name(s) if isinstance(a, Automaton) else a.state_name()
            for a, s in zip(self.automata, self.state, strict=True)
        }


def _online_marked(a) -> bool:
    """Whether an on-line supervisor is in a marked state: its own ``marked()`` (a
    supervisor as guards, :class:`hshc.model.data.DataRunner`), else its quotient's."""
    m = getattr(a, "marked", None)
    return bool(m()) if callable(m) else bool(a.quotient.marked[a.state])


class SupervisorBank(_Tracker):
    """Current states of the modular supervisors and the enabling rule.

    Parameters
    ----------
    supervisors : sequence of Automaton
        Over team event names.

    Examples
    --------
    >>> S = Automaton.from_lists("S", ["a", "b"], ["x", "y"], [("a", "x", "b")],
    ...                          "a", ["a"], controllable=["x", "y"])
    >>> bank = SupervisorBank([S])
    >>> bank.enabled("x"), bank.enabled("y"), bank.enabled("z")
    (True, False, True)
    """

    def enabled(self, event: str) -> bool:
        """True when no supervisor that knows ``event`` blocks it in its current state.

        Parameters
        ----------
        event : str
            An event name.
        """
        if self.online:
            return all(self._allows(k, j, event) for k, j in self.holders.get(event, ()))
        return all(
            self._delta[k][self.state[k], j] >= 0  # type: ignore[index]
            for k, j in self.holders.get(event, ())
        )

    def deciders(self, event: str) -> list[str]:
        """Names of the supervisors whose alphabet contains ``event``.

        Parameters
        ----------
        event : str
            An event name.
        """
        return [self.automata[k].name for k, _ in self.holders.get(event, ())]

    def execute(self, event: str) -> None:
        """Advance every supervisor that knows ``event``.

        Parameters
        ----------
        event : str
            An event name.
        """
        self.advance(event)


@dataclass
class Violation:
    """An executed event outside the supervised language."""

    time: float
    event: str
    rejected_by: list[str]


class Monitor(_Tracker):
    """Product-state tracker of plant components || supervisors; counts illegal events.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1"], ["a", "b"], [("0", "a", "1"), ("1", "b", "0")],
    ...                          "0", ["0"], controllable=["a"])
    >>> S = Automaton.from_lists("S", ["s"], ["a", "b"], [("s", "b", "s")], "s", ["s"],
    ...                          controllable=["a"])
    >>> m = Monitor([G], [S])
    >>> m.observe(0.0, "a"), m.violations
    (False, 1)
    """

    def __init__(self, components: Sequence[Automaton], supervisors: Sequence[Automaton]):
        super().__init__([*components, *supervisors])
        self.log: list[Violation] = []
        self.events = 0

    @property
    def violations(self) -> int:
        """Number of executed events that were not in the supervised language."""
        return len(self.log)

    def observe(self, time: float, event: str) -> bool:
        """Check and track one executed event; return whether it was legal.

        Parameters
        ----------
        time : float
        event : str
            An event name.
        """
        self.events += 1
        bad = self.blockers(event) if event in self.holders else ["<no component has this event>"]
        self.advance(event)
        if bad:
            self.log.append(Violation(time, event, bad))
        return not bad


@dataclass
class SpecViolation:
    """An executed event a specification forbids in its current state."""

    time: float
    spec: str
    robot: str
    event: str


class SpecMonitor(_Tracker):
    """Each specification on its own alphabet; independent of the supervisors.

    Examples
    --------
    >>> H = Automaton.from_lists("H", ["0", "1"], ["a", "b"], [("0", "a", "1"), ("1", "b", "0")],
    ...                          "0", ["0"], controllable=["a", "b"])
    >>> m = SpecMonitor([H])
    >>> m.observe(0.0, "r", "b"), m.log[0].spec, m.observe(0.1, "r", "a")
    (False, 'H', True)
    """

    def __init__(self, specs: Sequence[Automaton]):
        super().__init__(specs)
        self.log: list[SpecViolation] = []

    def observe(self, time: float, robot: str, event: str) -> bool:
        """Check and track one executed event; return whether every spec allows it.

        Parameters
        ----------
        time : float
        robot : str
            The robot's name.
        event : str
            An event name.
        """
        bad = self.blockers(event)
        for name in bad:
            self.log.append(SpecViolation(time, name, robot, event))
        self.advance(event)
        return not bad
