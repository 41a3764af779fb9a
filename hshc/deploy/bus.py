"""The supervisor process on Eclipse Zenoh, and a client the simulator (or a robot) uses.

:class:`SupervisorServer` (``hshc serve``) subscribes to ``P/robot/*/event``, runs a
:class:`~hshc.deploy.protocol.TeamSupervisor`, and after every event publishes
``P/state`` and each robot's ``P/robot/<r>/enabled`` (JSON) and
``P/robot/<r>/enabled/cdr`` (the ROS 2 message of :mod:`hshc.deploy.cdr`); it answers
``P/snapshot`` queries and follows the robots' liveliness tokens ``P/alive/<r>`` (a robot
whose token goes is stale).  :class:`BusClient` reports events and waits for the answer;
:class:`BusBank` wraps it in the interface of
:class:`hshc.sim.loop.supervision.SupervisorBank`, so the simulator's runtime can be the
plant of a supervisor process.

Sessions are Zenoh peers with multicast scouting off that listen and connect only on the
endpoints given (``tcp/127.0.0.1:7447`` by default): nothing leaves the loopback
interface unless asked.  Zenoh is imported only here (``pip install 'hshc[deploy]'``).
"""

from __future__ import annotations

import json
import sys
import threading
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from hshc import __version__
from hshc.des import Automaton
from hshc.errors import HshcError

from .cdr import encode_enabled
from .protocol import Keys, ProtocolError, TeamSupervisor, decode_event, encode

__all__ = [
    "BusError",
    "DEFAULT_ENDPOINT",
    "ANSWER_TIMEOUT",
    "zenoh_config",
    "SupervisorServer",
    "BusClient",
    "BusBank",
]

#: Where ``hshc serve`` listens and ``--bus zenoh`` connects by default.
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
#: Seconds a client waits for the supervisor process's answer before it gives up.
ANSWER_TIMEOUT = 30.0


class BusError(HshcError, RuntimeError):
    """The bus or the supervisor process is missing, or answers what it should not."""


def _zenoh() -> Any:
    try:
        import zenoh
    except ImportError:
        raise BusError(
            "the Zenoh bus needs the eclipse-zenoh package: pip install 'hshc[deploy]'"
        ) from None
    return zenoh


def zenoh_config(listen: Sequence[str] = (), connect: Sequence[str] = ()) -> Any:
    """A Zenoh peer configuration: multicast scouting off, only the given endpoints.

    Parameters
    ----------
    listen : sequence of str
        Endpoints to listen on (default ``tcp/127.0.0.1:0``: loopback, any free port).
    connect : sequence of str
        Endpoints to connect to.

    Raises
    ------
    BusError
        Zenoh is not installed, or an endpoint is malformed.
    """
    zenoh = _zenoh()
    conf = zenoh.Config()
    try:
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("scouting/multicast/enabled", "false")
        conf.insert_json5("listen/endpoints", json.dumps(list(listen) or ["tcp/127.0.0.1:0"]))
        conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    except Exception:  # zenoh raises its own ZError, with Rust source locations
        raise BusError(
            f"bad Zenoh endpoint in {list(listen) + list(connect)}: expected "
            "<protocol>/<address>:<port>, e.g. tcp/127.0.0.1:7447"
        ) from None
    return conf


def _open(conf: Any) -> Any:
    try:
        return _zenoh().open(conf)
    except Exception as e:
        raise BusError(f"cannot open a Zenoh session: {e}") from None


class SupervisorServer:
    """The supervisors as a process on the bus.

    Parameters
    ----------
    team : TeamSupervisor
        The supervisors.
    system : str
        The system's name (in snapshots).
    prefix : str
        Key prefix.
    listen : sequence of str
        Endpoints to listen on.
    log : callable, optional
        Receives one line per problem (a malformed message) and per robot that
        connects or goes stale (default: stderr).
    """

    def __init__(
        self,
        team: TeamSupervisor,
        system: str,
        prefix: str,
        listen: Sequence[str] = (DEFAULT_ENDPOINT,),
        log: Callable[[str], None] | None = None,
    ):
        self.team, self.system, self.keys = team, system, Keys(prefix)
        self.log = log or (lambda m: print(m, file=sys.stderr, flush=True))
        self._lock = threading.Lock()
        self.session = _open(zenoh_config(listen=listen))
        k = self.keys
        self._pubs = {r: self.session.declare_publisher(k.enabled(r)) for r in team.robot_events}
        self._cdr = {r: self.session.declare_publisher(k.enabled_cdr(r)) for r in team.robot_events}
        self._state_pub = self.session.declare_publisher(k.state)
        self._subs = [
            self.session.declare_subscriber(k.all_events, self._on_event),
            self.session.declare_subscriber(k.reset, self._on_reset),
            self.session.declare_queryable(k.snapshot, self._on_query),
            self.session.liveliness().declare_subscriber(k.all_alive, self._on_alive, history=True),
        ]
        with self._lock:
            self._publish(team.message())

    def _publish(self, msg: Mapping[str, Any]) -> None:
        self._state_pub.put(encode(msg))
        for r, pub in self._pubs.items():
            one = self.team.robot_message(r, msg)
            pub.put(encode(one))
            self._cdr[r].put(encode_enabled(r, one["seq"], one["stale"], one["enabled"]))

    def _on_event(self, sample: Any) -> None:
        try:
            robot, event, ident = decode_event(sample.payload.to_bytes())
        except ProtocolError as e:
            self.log(f"{sample.key_expr}: {e}")
            return
        if str(sample.key_expr) != self.keys.event(robot):
            self.log(f"{sample.key_expr}: a report of robot {robot!r} on another robot's key")
            return
        with self._lock:
            self._publish(self.team.report(robot, event, ident))

    def _on_reset(self, _sample: Any) -> None:
        with self._lock:
            self.team.reset()
            self._publish(self.team.message())

    def _on_alive(self, sample: Any) -> None:
        robot = str(sample.key_expr).rsplit("/", 1)[-1]
        if robot not in self.team.robot_events:
            return
        up = sample.kind == _zenoh().SampleKind.PUT
        with self._lock:
            self.team.alive(robot, up)
            self._publish(self.team.message())
        self.log(f"robot {robot}: {'connected' if up else 'stale (connection lost)'}")

    def snapshot(self) -> dict[str, Any]:
        """The ``P/snapshot`` answer: the state message and what the process runs."""
        with self._lock:
            msg = self.team.message()
        msg.update(
            system=self.system,
            version=__version__,
            supervisors=[a.name for a in self.team.automata],
            robots=list(self.team.robot_events),
        )
        return msg

    def _on_query(self, query: Any) -> None:
        query.reply(self.keys.snapshot, encode(self.snapshot()))

    def close(self) -> None:
        """Leave the bus."""
        for s in self._subs:
            s.undeclare()
        self.session.close()


class BusClient:
    """Report events to a supervisor process and wait for its answers.

    Parameters
    ----------
    prefix : str
        Key prefix of the supervisor process.
    robots : sequence of str
        The robots this client speaks for: it holds their liveliness tokens.
    connect : sequence of str
        Endpoints of the supervisor process.
    timeout : float
        Seconds to wait for an answer.
    """

    def __init__(
        self,
        prefix: str,
        robots: Sequence[str],
        connect: Sequence[str] = (DEFAULT_ENDPOINT,),
        timeout: float = ANSWER_TIMEOUT,
    ):
        self.keys, self.robots, self.timeout = Keys(prefix), list(robots), timeout
        self.session = _open(zenoh_config(connect=connect))
        self._cond = threading.Condition()
        self.last: dict[str, Any] | None = None
        self._next_id = 0
        self._sub = self.session.declare_subscriber(self.keys.state, self._on_state)
        self._pubs = {r: self.session.declare_publisher(self.keys.event(r)) for r in self.robots}
        self._tokens = [self.session.liveliness().declare_token(self.keys.alive(r)) for r in robots]

    def _on_state(self, sample: Any) -> None:
        msg = json.loads(sample.payload.to_bytes())
        with self._cond:
            self.last = msg
            self._cond.notify_all()

    def _wait(self, done: Callable[[dict[str, Any]], bool], what: str) -> dict[str, Any]:
        with self._cond:
            ok = self._cond.wait_for(
                lambda: self.last is not None and done(self.last), self.timeout
            )
            if not ok or self.last is None:
                raise BusError(
                    f"no answer from the supervisor process at {self.keys.prefix!r} within "
                    f"{self.timeout:g} s ({what}); is 'hshc serve' running on this endpoint?"
                )
            return self.last

    def snapshot(self) -> dict[str, Any]:
        """Ask the supervisor process for its snapshot (system, supervisors, state)."""
        deadline = self.timeout
        for reply in self.session.get(self.keys.snapshot, timeout=deadline):
            if reply.ok is not None:
                return dict(json.loads(reply.ok.payload.to_bytes()))
        raise BusError(
            f"no supervisor process answers {self.keys.snapshot!r}; start 'hshc serve' first"
        )

    def wait_connected(self) -> dict[str, Any]:
        """Wait until the supervisor process sees every robot of this client connected."""
        import time

        end = time.monotonic() + self.timeout
        while True:
            snap = self.snapshot()
            if not set(self.robots) & set(snap["stale"]):
                return snap
            if time.monotonic() > end:
                raise BusError(f"the supervisor process still sees {snap['stale']} as stale")
            with self._cond:
                self._cond.wait(0.05)

    def reset(self) -> dict[str, Any]:
        """Reset the supervisor process and wait for its answer."""
        with self._cond:
            self.last = None
        self.session.put(self.keys.reset, "{}")
        return self._wait(lambda m: m["seq"] == 0 and m["after"] is None, "reset")

    def report(self, robot: str, event: str) -> dict[str, Any]:
        """Report that ``robot``'s ``event`` happened; return the state message answering it.

        Parameters
        ----------
        robot : str
            One of this client's robots.
        event : str
            A team event.
        """
        self._next_id += 1
        ident = self._next_id
        self._pubs[robot].put(encode({"robot": robot, "event": event, "id": ident}))

        def answered(m: dict[str, Any]) -> bool:
            a = m.get("after") or {}
            return bool(a.get("robot") == robot and a.get("id") == ident)

        return self._wait(answered, f"event {event!r}")

    def close(self) -> None:
        """Drop the tokens (the robots become stale) and leave the bus."""
        for t in self._tokens:
            t.undeclare()
        self._sub.undeclare()
        self.session.close()


class BusBank:
    """The supervisor bank of the simulator, answered by a supervisor process on the bus.

    Offers what :class:`hshc.sim.loop.runtime.Runtime` asks of a
    :class:`~hshc.sim.loop.supervision.SupervisorBank`: ``enabled``, ``execute``,
    ``deciders``, ``marked``, ``state_names`` and ``automata``.  The local bank it wraps
    gives only the static facts (which supervisors decide an event, their names); every
    answer about the current state comes from the process.  A stale robot's events are
    not enabled.

    Parameters
    ----------
    local : object
        The in-process bank over the same supervisors (``automata``, ``deciders``).
    client : BusClient
        Connected to the supervisor process.
    owner : mapping of str to str
        Team event -> robot.
    """

    def __init__(self, local: Any, client: BusClient, owner: Mapping[str, str]):
        self.local, self.client, self.owner = local, client, dict(owner)
        self.automata = local.automata
        snap = client.snapshot()
        names = [a.name for a in self.automata]
        if snap.get("supervisors") != names:
            raise BusError(
                f"the supervisor process runs {snap.get('supervisors')}, this run has {names}; "
                "serve the same system"
            )
        client.wait_connected()
        self.msg = client.reset()
        self._enabled = {r: set(evs) for r, evs in self.msg["enabled"].items()}

    def enabled(self, event: str) -> bool:
        """Whether the supervisor process enables ``event`` now.

        Parameters
        ----------
        event : str
            A team event.
        """
        robot = self.owner.get(event)
        if robot is None:  # no robot's event: no supervisor can know it either
            return bool(self.local.enabled(event))
        return event in self._enabled.get(robot, ())

    def execute(self, event: str) -> None:
        """Report ``event`` and take the new enabled sets from the answer.

        Parameters
        ----------
        event : str
            A team event.
        """
        robot = self.owner.get(event)
        if robot is None:
            return
        self.msg = self.client.report(robot, event)
        self._enabled = {r: set(evs) for r, evs in self.msg["enabled"].items()}

    def deciders(self, event: str) -> list[str]:
        """Names of the supervisors whose alphabet contains ``event``.

        Parameters
        ----------
        event : str
            A team event.
        """
        return list(self.local.deciders(event))

    def marked(self) -> bool:
        """Every supervisor of the process is in a marked state."""
        return all(self.msg["marked"].values())

    def state_names(self) -> dict[str, str]:
        """Supervisor -> its current state, as the process reports it."""
        return dict(self.msg["states"])


def serve_team(
    supervisors: Sequence[Automaton],
    robot_events: Mapping[str, Sequence[str]],
    system: str,
    prefix: str,
    listen: Sequence[str],
) -> SupervisorServer:
    """Start a supervisor process's server (the caller keeps it running).

    Parameters
    ----------
    supervisors : sequence of Automaton
        The supervisors.
    robot_events : mapping of str to sequence of str
        Robot -> its team events.
    system : str
        The system's name.
    prefix : str
        Key prefix.
    listen : sequence of str
        Endpoints.
    """
    return SupervisorServer(TeamSupervisor(supervisors, robot_events), system, prefix, listen)
