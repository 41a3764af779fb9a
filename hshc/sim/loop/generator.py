"""The event generator (Sec. 5.3) and the executives that choose among enabled events.

Each robot's generator is read from its hybrid model (``generator:``): which controllable
events the robot *requests*, in which of its modes, under which condition over its own
variables, signals and parameters, with which priority.  It never reads another robot's
state: whether a request may be granted is the supervisors' decision alone
(docs/runtime.md, "One decision per tick").

Two executives turn the requested-and-enabled set into at most one controllable event per
robot per tick:

* :class:`PriorityExecutive` (the default): the requested events the plant can take now
  (a transition from the current mode whose guard holds), that every supervisor enables,
  and that would change something; the lowest priority wins, ties in file order.
* :class:`RandomExecutive` (``--executive random``): at each *decision point* of a robot
  -- its first turn after any event of the team, when the supervisors' enabled sets may
  have changed -- with a seeded probability ``rate`` (1/2 by default) the generator's
  choice is replaced by a uniform choice among *every* controllable event the plant can
  take now (guard true) and the supervisors enable, requested or not, and "no event": a
  stress test in which only the supervisors stand between the robots and a violation of a
  specification.  On any other tick the same draw happens with probability ``tick_rate``
  (1/100: about once in two seconds at 50 Hz).  Elsewhere the generator's choice stands,
  so runs get deep into the mission (a random choice on every tick would undo every step
  at once: an armed UAV disarms or clears its mission long before it could climb to its
  mission height).  ``robots`` limits the draws to some robots (the others keep their
  generator's choice).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence

import numpy as np

from hshc.model import HybridAutomatonModel

__all__ = ["EventGenerator", "PriorityExecutive", "RandomExecutive", "EXECUTIVES"]


class EventGenerator:
    """The requests of one robot template, indexed by mode.

    Parameters
    ----------
    hybrid : HybridAutomatonModel
        Its ``requests`` are the generator rules.
    """

    def __init__(self, hybrid: HybridAutomatonModel):
        modes = [s.name for s in hybrid.file.states]
        self._by_mode: dict[str, list[tuple[int, int, str, object]]] = {m: [] for m in modes}
        for order, r in enumerate(hybrid.requests):
            for m in modes:
                if r.modes is None or m in r.modes:
                    self._by_mode[m].append((r.priority, order, r.event, r.when))
        for rules in self._by_mode.values():
            rules.sort(key=lambda x: (x[0], x[1]))

    def requests(self, mode: str, env: Mapping[str, object]) -> list[str]:
        """Requested local events in ``mode`` under ``env``, best first.

        Parameters
        ----------
        mode : str
        env : Mapping[str, object]
            The values of the names the expression uses.
        """
        return [
            ev
            for _p, _o, ev, when in self._by_mode[mode]
            if when is None or when.evaluate(env)  # type: ignore[attr-defined]
        ]


class PriorityExecutive:
    """The generator's choice: the first requested event that is possible and enabled."""

    name = "priority"
    explores = False

    def explores_for(self, robot: str) -> bool:
        """Never: the generator's choice always stands.

        Parameters
        ----------
        robot : str
            The robot's name.
        """
        return False

    def choose(
        self, requested: Sequence[str], enabled: Sequence[str] = (), decision: bool = False
    ) -> str | None:
        """``requested`` (possible, enabled, best first): take the first.

        Parameters
        ----------
        requested : Sequence[str]
        enabled : Sequence[str], optional
        decision : bool, optional
        """
        return requested[0] if requested else None


class RandomExecutive:
    """At a decision point, with probability ``rate``, a uniform choice among every
    enabled event the plant can take and "no event"; otherwise the generator's choice.

    Examples
    --------
    >>> ex = RandomExecutive(seed=1, rate=1.0)
    >>> sorted({str(ex.choose([], ["a", "b"], True)) for _ in range(60)})
    ['None', 'a', 'b']
    >>> RandomExecutive(seed=1, rate=1.0).choose(["b"], ["a", "b"], False)
    'b'
    """

    name = "random"
    explores = True

    def __init__(
        self,
        seed: int,
        rate: float = 0.5,
        tick_rate: float = 0.01,
        robots: Collection[str] | None = None,
    ):
        self.rng = np.random.default_rng([int(seed), 0x5EC])
        self.rate, self.tick_rate = float(rate), float(tick_rate)
        #: the robots whose choices are drawn (None: all); the others keep the generator's
        self.robots = None if robots is None else frozenset(robots)

    def explores_for(self, robot: str) -> bool:
        """Whether ``robot``'s choices are drawn at random.

        Parameters
        ----------
        robot : str
            The robot's name.
        """
        return self.robots is None or robot in self.robots

    def choose(
        self, requested: Sequence[str], enabled: Sequence[str] = (), decision: bool = False
    ) -> str | None:
        """At a ``decision`` point a draw from ``enabled`` + none with probability ``rate``
        (on any other tick with probability ``tick_rate``).

        Parameters
        ----------
        requested : Sequence[str]
        enabled : Sequence[str], optional
        decision : bool, optional
        """
        if self.rng.random() < (self.rate if decision else self.tick_rate):
            k = int(self.rng.integers(len(enabled) + 1))
            return enabled[k] if k < len(enabled) else None
        return requested[0] if requested else None


EXECUTIVES = ("priority", "random")
