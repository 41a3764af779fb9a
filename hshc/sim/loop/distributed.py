"""Distributed execution of localized supervisors (issue 27 item 4).

``hshc simulate --supervisors local`` runs a :class:`DistributedBank` in place of the
:class:`~hshc.sim.loop.supervision.SupervisorBank`: every modular supervisor is split
into one local controller per robot (:func:`hshc.synthesis.localization.localize_result`,
Cai & Wonham 2010), and each robot holds its own.

* An event of robot ``r`` is *enabled* when every local controller of ``r`` whose
  alphabet holds it has a transition on it from ``r``'s local state.
* When ``r`` executes an event, ``r``'s local controllers advance at once, and the event
  is sent as a :class:`Message` to every other robot one of whose local controllers has
  it in its alphabet (its ``must_hear``).
* A message is delivered no earlier than ``comm.latency`` after it was sent (whole
  control ticks), on a tick when the receiver is in the sender's component of the
  connectivity graph C the robots perceive (:meth:`hshc.sim.world.network.CommGraph.component`,
  multi-hop).  Each delivery attempt is lost with probability ``comm.packet_loss`` (a
  generator of its own, seeded from the run's seed); a lost message is sent again on
  the next tick, until it arrives.  Messages between two robots arrive in the order they
  were sent (a message waits behind an earlier one of the same sender to the same
  receiver); among senders, in the order the events happened.
* Who hears what, and over which link, is the system's ``observation`` where it names the
  robot (:func:`hshc.synthesis.localization.observation_plan`): a ``direct`` link (wired,
  on board) delivers in the tick it was sent, never lost and whatever the graph; a robot
  the system does not name hears what its local controllers need, over the radio.
* The receiver's local controllers advance when the message arrives.  A local controller
  that cannot take the event in its state then (its view of the team went stale, and its
  robot acted on it) stays where it is: the delivery is counted as *rejected*.
* A robot that executes an event of its local controllers while messages to it are in
  flight decides on a stale local state: a *stale decision*.  The bank checks whether its
  local controllers, told of every event the moment it happened, would have disabled the
  event (the race a latency opens; by control equivalence, what the closed-loop monitor
  counts).

The closed-loop monitor keeps tracking the centralized supervisors
(:class:`~hshc.sim.loop.supervision.Monitor`): it counts every executed event that the
team's supervisors would not have allowed, which is how a stale local state shows.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from hshc.sim.loop.supervision import SupervisorBank
from hshc.sim.world.network import CommGraph

__all__ = ["DistributedBank", "Message"]

#: Salt of the message-loss generator's seed (independent of the links' and the sensors').
_MSG_SALT = 0x6D736773


@dataclass
class Message:
    """One event sent from the robot that executed it to one robot that must hear it.

    Attributes
    ----------
    sender, receiver : str
        Robot instances.
    event : str
        The team event.
    sent : float
        When it was executed and sent (s).
    due : int
        The first control tick at which it may arrive (sent tick + latency).
    delivered : float or None
        When it arrived (s); None if it had not when the run ended.
    attempts : int
        Transmissions (the first and every resend); all but the last delivered one lost.
    rejected : bool
        The receiver's local controller could not take the event when it arrived.
    """

    sender: str
    receiver: str
    event: str
    sent: float
    due: int
    delivered: float | None = None
    attempts: int = 0
    rejected: bool = False


class DistributedBank:
    """Each robot's local controllers, and the event messages between the robots.

    Offers what :class:`~hshc.sim.loop.runtime.Runtime` asks of a bank (``enabled``,
    ``execute``, ``deciders``, ``marked``, ``state_names``, ``automata``) and
    :meth:`deliver`, which the loop calls once per tick after it built the graph C.

    Parameters
    ----------
    supervisors : sequence of Automaton
        The centralized supervisors (their names for the summary).
    controllers : mapping of str to sequence of Automaton
        Robot -> its local controllers (one per supervisor whose plant holds it), in
        instance order.
    owner : mapping of str to str
        Team event -> the robot whose plant component has it.
    hosts : mapping of str to str
        Fault subplant -> the robot it is attached to (its messages use the host's radio).
    delay : int
        ``comm.latency`` in control ticks.
    loss : float
        ``comm.packet_loss``: probability that one delivery attempt is lost.
    seed : int
        The run's seed.
    hears : mapping of str to mapping of str to str, optional
        Robot -> the team events it receives -> their link (``radio``, ``direct``);
        default: every robot receives, over the radio, the events its local controllers
        have in their alphabets.
    """

    def __init__(
        self,
        supervisors: Sequence,
        controllers: Mapping[str, Sequence],
        owner: Mapping[str, str],
        hosts: Mapping[str, str],
        delay: int,
        loss: float,
        seed: int,
        hears: Mapping[str, Mapping[str, str]] | None = None,
    ):
        self.automata = list(supervisors)
        self.robots = list(controllers)
        self.local = {r: SupervisorBank(list(locs)) for r, locs in controllers.items()}
        self.owner, self.hosts = dict(owner), dict(hosts)
        self.delay, self.loss = int(delay), float(loss)
        self.rng = np.random.default_rng([int(seed), _MSG_SALT])
        #: robot -> team event -> link, of what each robot receives
        self.hears = {
            q: dict(hears[q])
            if hears is not None and q in hears
            else {e: "radio" for e in self.local[q].holders}
            for q in self.robots
        }
        #: team event -> the other robots that receive it
        self.listeners = {
            e: [q for q in self.robots if q != r and e in self.hears[q]]
            for e, r in self.owner.items()
        }
        self.log: list[Message] = []
        self.pending: list[Message] = []
        #: robot -> [events it executed while messages to it were in flight, those of
        #: them its local controllers would have disabled had they arrived]
        self.stale = {r: [0, 0] for r in self.robots}
        #: robot -> its local controllers as they would be with perfect links (every
        #: event delivered the moment it happens): the reference of a stale decision
        self.told = {r: SupervisorBank(list(locs)) for r, locs in controllers.items()}
        self.tick, self.now = 0, 0.0
        self._net: CommGraph | None = None
        self._blocked: set[tuple[str, str]] = set()
        self._reach: dict[str, set[str]] = {}

    def enabled(self, event: str) -> bool:
        """Whether every local controller of the event's robot enables it (an event of no
        robot is enabled).

        Parameters
        ----------
        event : str
            A team event.
        """
        r = self.owner.get(event)
        return True if r is None else self.local[r].enabled(event)

    def deciders(self, event: str) -> list[str]:
        """The local controllers of the event's robot whose alphabet holds it.

        Parameters
        ----------
        event : str
            A team event.
        """
        r = self.owner.get(event)
        return [] if r is None else self.local[r].deciders(event)

    def execute(self, event: str) -> None:
        """The event's robot advances its local controllers and sends the event to every
        robot that must hear it (with no latency it is delivered now, if it can be).

        Parameters
        ----------
        event : str
            A team event.
        """
        r = self.owner.get(event)
        if r is None:
            return
        self._check_stale(r, event)
        self.local[r].execute(event)
        for q in self.listeners[event]:
            direct = self.hears[q].get(event) == "direct"
            m = Message(r, q, event, round(self.now, 6), self.tick + (0 if direct else self.delay))
            self.log.append(m)
            self.pending.append(m)
            if (direct or self.delay == 0) and self._try(m):
                self.pending.pop()

    def _check_stale(self, r: str, event: str) -> None:
        """Count a decision ``r`` takes while events it must hear are in flight, and
        whether its local controllers, told of every event at once, would have disabled
        ``event``; then advance those told controllers (:attr:`told`) on ``event``."""
        if event in self.local[r].holders and any(m.receiver == r for m in self.pending):
            self.stale[r][0] += 1
            if not self.told[r].enabled(event):
                self.stale[r][1] += 1
        for b in self.told.values():
            b.advance(event)

    def deliver(self, tick: int, time: float, net: CommGraph) -> None:
        """The tick's deliveries: every message due whose receiver the sender reaches in
        ``net`` now, in the order sent (one lost, or not deliverable, holds back the later
        ones of the same sender to the same receiver until a later tick).

        Parameters
        ----------
        tick : int
            The control tick.
        time : float
            Its simulated time (s).
        net : CommGraph
            The connectivity graph C of the tick (as the robots perceive it).
        """
        self.tick, self.now, self._net = tick, time, net
        self._blocked, self._reach = set(), {}
        if self.pending:
            self.pending = [m for m in self.pending if not self._try(m)]

    def _try(self, m: Message) -> bool:
        """One delivery attempt of ``m`` now; whether it arrived."""
        ch = (m.sender, m.receiver)
        if self.hears[m.receiver].get(m.event) == "direct":
            m.attempts += 1  # a wired or on-board link: now, never lost
        elif ch in self._blocked or m.due > self.tick or not self._reaches(*ch):
            self._blocked.add(ch)
            return False
        else:
            m.attempts += 1
            if self.loss > 0.0 and float(self.rng.random()) < self.loss:
                self._blocked.add(ch)  # resent on the next tick
                return False
        bank = self.local[m.receiver]
        m.rejected = bool(bank.blockers(m.event))
        bank.execute(m.event)
        m.delivered = round(self.now, 6)
        return True

    def _reaches(self, a: str, b: str) -> bool:
        """Whether robot ``a``'s radio reaches robot ``b``'s in this tick's graph."""
        ha, hb = self.hosts.get(a, a), self.hosts.get(b, b)
        if ha == hb:
            return True
        if self._net is None:
            return False
        comp = self._reach.get(ha)
        if comp is None:
            comp = self._reach[ha] = set(self._net.component(ha))
        return hb in comp

    def marked(self) -> bool:
        """No message is in flight and every local controller is in a marked state."""
        return not self.pending and all(b.marked() for b in self.local.values())

    def state_names(self) -> dict[str, str]:
        """Local controller -> its current state."""
        out: dict[str, str] = {}
        for b in self.local.values():
            out.update(b.state_names())
        return out

    def summary(self) -> dict:
        """``summary.json``'s ``distributed``: the local controllers and, per robot, the
        messages it sent, received, lost (attempts), resent and left undelivered, and
        the deliveries its local controllers rejected."""
        return {
            "latency_ticks": self.delay,
            "packet_loss": self.loss,
            "local_controllers": {r: [a.name for a in b.automata] for r, b in self.local.items()},
            "messages": {r: _counts(self.log, r) for r in self.robots},
            "messages_total": _counts(self.log, None),
            "stale_decisions": {r: v[0] for r, v in self.stale.items()},
            "stale_decisions_disabled_if_told": {r: v[1] for r, v in self.stale.items()},
            "max_delay_s": max(
                [
                    0.0,
                    *(round(m.delivered - m.sent, 6) for m in self.log if m.delivered is not None),
                ]
            ),
        }


def _counts(log: Sequence[Message], robot: str | None) -> dict[str, int]:
    """Message counts of one robot (sent, lost, resent, undelivered as the sender;
    received, rejected as the receiver), or of the team (``robot`` None)."""
    out = {m: 0 for m in ("sent", "received", "lost", "resent", "undelivered", "rejected")}
    for m in log:
        if robot is None or m.sender == robot:
            out["sent"] += 1
            ok = m.delivered is not None
            out["lost"] += m.attempts - (1 if ok else 0)
            out["resent"] += max(m.attempts - 1, 0)
            out["undelivered"] += 0 if ok else 1
        if m.delivered is not None and (robot is None or m.receiver == robot):
            out["received"] += 1
            out["rejected"] += int(m.rejected)
    return out
