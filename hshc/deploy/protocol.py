"""The supervisor process's state and its messages, without any bus (pure, testable).

:class:`TeamSupervisor` runs every supervisor of a team by the rule of
:class:`hshc.sim.loop.supervision.SupervisorBank`: an event is enabled when every supervisor
whose alphabet contains it has a transition on it from its current state; a reported
event advances every supervisor that can take it (an event is a fact of the plant: it is
never undone, and ``accepted`` says whether the supervisors had enabled it).  A robot
whose connection is lost is *stale*: its enabled set is empty and says so.

Key layout (``P`` is the prefix, ``hshc/<system name>`` by default) and JSON messages,
UTF-8, one object per sample (docs/deploy.md has the same table):

========================  ============  ==============================================
key                       who writes    message
========================  ============  ==============================================
``P/robot/<r>/event``     robot ``r``   ``{"robot", "event", "id"}``: an event happened
``P/robot/<r>/enabled``   supervisor    ``{"robot", "seq", "stale", "enabled", "after"}``
``P/robot/<r>/enabled/``  supervisor    the same (without ``after``) as the ROS 2 message
``cdr``                                 ``hshc_msgs/msg/EnabledEvents`` in CDR
``P/state``               supervisor    ``{"seq", "after", "states", "marked", "stale",
                                        "enabled"}`` after every event and change
``P/snapshot``            supervisor    (queryable) the ``P/state`` message plus
                                        ``"system"``, ``"version"``, ``"supervisors"``,
                                        ``"robots"``
``P/reset``               anyone        ``{}``: every supervisor back to its initial state
``P/alive/<r>``           robot ``r``   (liveliness token) while ``r`` is connected
========================  ============  ==============================================

``after`` is ``{"robot", "id", "event", "accepted"}`` of the event the message answers
(``null`` for a change of connection or a reset); ``seq`` counts the events processed.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from hshc.des import Automaton
from hshc.errors import HshcError

__all__ = ["ProtocolError", "TeamSupervisor", "Keys", "encode", "decode_event"]


class ProtocolError(HshcError, ValueError):
    """A message that does not follow the schema."""


class Keys:
    """The key expressions under one prefix.

    Parameters
    ----------
    prefix : str
        E.g. ``hshc/field_team``.

    Examples
    --------
    >>> Keys("hshc/t").event("uav")
    'hshc/t/robot/uav/event'
    """

    def __init__(self, prefix: str):
        self.prefix = prefix.strip("/")
        self.state = f"{self.prefix}/state"
        self.snapshot = f"{self.prefix}/snapshot"
        self.reset = f"{self.prefix}/reset"
        self.all_events = f"{self.prefix}/robot/*/event"
        self.all_alive = f"{self.prefix}/alive/*"

    def event(self, robot: str) -> str:
        """Where ``robot`` reports its events.

        Parameters
        ----------
        robot : str
            Instance name.
        """
        return f"{self.prefix}/robot/{robot}/event"

    def enabled(self, robot: str) -> str:
        """Where ``robot``'s enabled events are published.

        Parameters
        ----------
        robot : str
            Instance name.
        """
        return f"{self.prefix}/robot/{robot}/enabled"

    def enabled_cdr(self, robot: str) -> str:
        """Where ``robot``'s enabled events are published as CDR (:mod:`hshc.deploy.cdr`).

        Parameters
        ----------
        robot : str
            Instance name.
        """
        return f"{self.prefix}/robot/{robot}/enabled/cdr"

    def alive(self, robot: str) -> str:
        """``robot``'s liveliness token.

        Parameters
        ----------
        robot : str
            Instance name.
        """
        return f"{self.prefix}/alive/{robot}"


def encode(msg: Mapping[str, Any]) -> str:
    """One message as compact, key-sorted JSON text.

    Parameters
    ----------
    msg : mapping
        The message.
    """
    return json.dumps(msg, sort_keys=True, separators=(",", ":"))


def decode_event(text: str | bytes) -> tuple[str, str, int]:
    """``(robot, event, id)`` of an event message.

    Parameters
    ----------
    text : str or bytes
        The JSON payload.

    Raises
    ------
    ProtocolError
        Not JSON, or not ``{"robot": str, "event": str, "id": int}``.
    """
    try:
        doc = json.loads(text)
    except (ValueError, UnicodeDecodeError) as e:
        raise ProtocolError(f"event message is not JSON: {e}") from None
    if not isinstance(doc, dict):
        raise ProtocolError("event message must be a JSON object")
    robot, event, ident = doc.get("robot"), doc.get("event"), doc.get("id", 0)
    if not isinstance(robot, str) or not isinstance(event, str):
        raise ProtocolError('event message needs "robot" and "event" strings')
    if not isinstance(ident, int) or isinstance(ident, bool):
        raise ProtocolError('event message: "id" must be an integer')
    return robot, event, ident


class TeamSupervisor:
    """Every supervisor of a team, their current states, and each robot's enabled set.

    Parameters
    ----------
    supervisors : sequence of Automaton
        Over team event names.
    robot_events : mapping of str to sequence of str
        Robot -> its team events (every event of the team, supervised or not).

    Examples
    --------
    >>> S = Automaton.from_lists("S", ["a", "b"], ["r.x", "r.y"], [("a", "r.x", "b")],
    ...                          "a", ["a"], controllable=["r.x", "r.y"])
    >>> t = TeamSupervisor([S], {"r": ["r.x", "r.y", "r.z"]})
    >>> t.alive("r"); t.enabled("r")
    ['r.x', 'r.z']
    >>> t.report("r", "r.x", 1)["after"]["accepted"], t.enabled("r")
    (True, ['r.z'])
    """

    def __init__(self, supervisors: Sequence[Automaton], robot_events: Mapping[str, Sequence[str]]):
        for s in supervisors:
            if not isinstance(s, Automaton):
                raise ProtocolError(
                    f"supervisor {getattr(s, 'name', s)!r} is an on-line supervisor of a "
                    "symmetry quotient; hshc serve runs explicit automata only"
                )
        self.automata = list(supervisors)
        self.robot_events = {r: list(evs) for r, evs in robot_events.items()}
        self.owner = {e: r for r, evs in self.robot_events.items() for e in evs}
        self._delta = [a.delta() for a in self.automata]
        self.holders: dict[str, list[tuple[int, int]]] = {}
        for k, a in enumerate(self.automata):
            for j, e in enumerate(a.events):
                self.holders.setdefault(e, []).append((k, j))
        self.connected: set[str] = set()
        self.reset()

    def reset(self) -> None:
        """Every supervisor back to its initial state (``seq`` restarts at 0)."""
        self.state = [a.initial for a in self.automata]
        self.seq = 0

    def alive(self, robot: str, up: bool = True) -> None:
        """Record that ``robot`` connected (``up``) or dropped.

        Parameters
        ----------
        robot : str
            Instance name.
        up : bool
            Connected.
        """
        (self.connected.add if up else self.connected.discard)(robot)

    def stale(self) -> list[str]:
        """Robots not connected now, sorted."""
        return sorted(r for r in self.robot_events if r not in self.connected)

    def allows(self, event: str) -> bool:
        """Whether every supervisor that knows ``event`` has a transition on it now.

        Parameters
        ----------
        event : str
            A team event.
        """
        return all(self._delta[k][self.state[k], j] >= 0 for k, j in self.holders.get(event, ()))

    def enabled(self, robot: str) -> list[str]:
        """``robot``'s enabled events in its declaration order ([] when it is stale).

        Parameters
        ----------
        robot : str
            Instance name.
        """
        if robot not in self.connected:
            return []
        return [e for e in self.robot_events.get(robot, ()) if self.allows(e)]

    def report(self, robot: str, event: str, ident: int) -> dict[str, Any]:
        """Process one reported event; return the ``P/state`` message that answers it.

        Parameters
        ----------
        robot : str
            The reporting robot.
        event : str
            The team event that happened.
        ident : int
            The robot's id of the report, echoed in ``after``.
        """
        known = self.owner.get(event) == robot
        accepted = known and self.allows(event)
        if known:
            for k, j in self.holders.get(event, ()):
                nxt = self._delta[k][self.state[k], j]
                if nxt >= 0:
                    self.state[k] = int(nxt)
        self.seq += 1
        after: dict[str, Any] = {"robot": robot, "id": ident, "event": event}
        after["accepted"] = bool(accepted)
        if not known:
            after["error"] = f"{event!r} is not an event of robot {robot!r}"
        return self.message(after)

    def message(self, after: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The ``P/state`` message of the current state.

        Parameters
        ----------
        after : mapping, optional
            The report it answers.
        """
        return {
            "seq": self.seq,
            "after": dict(after) if after is not None else None,
            "states": {
                a.name: a.state_name(s) for a, s in zip(self.automata, self.state, strict=True)
            },
            "marked": {
                a.name: bool(a.marked[s]) for a, s in zip(self.automata, self.state, strict=True)
            },
            "stale": self.stale(),
            "enabled": {r: self.enabled(r) for r in self.robot_events},
        }

    def robot_message(self, robot: str, state: Mapping[str, Any]) -> dict[str, Any]:
        """The ``P/robot/<r>/enabled`` message of ``robot`` from a ``P/state`` message.

        Parameters
        ----------
        robot : str
            Instance name.
        state : mapping
            From :meth:`message` or :meth:`report`.
        """
        return {
            "robot": robot,
            "seq": state["seq"],
            "stale": robot in state["stale"],
            "enabled": state["enabled"][robot],
            "after": state["after"],
        }
