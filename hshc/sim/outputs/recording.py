"""Foxglove recordings of a run: ``run.mcap`` built from a :class:`RunResult`.

:func:`run_mcap` is a pure function of the run (no wall-clock time anywhere in the file:
every log and publish time is the simulated time, the header names ``hshc``), so the same
run gives the same bytes.  Channels (frame ``world``; times in ns of simulated time):

``/scene`` (``foxglove.SceneUpdate``, once at t = 0)
    ground, trunks and canopies, cubes, the UAV's planned survey, the UGVs' planned path
    and one body per robot drawn in the robot's own frame (moved by ``/tf``).
``/map`` (``foxglove.Grid``, once at t = 0)
    the shared occupancy map as it was at the end of the run (100 = occupied).
``/tf`` (``foxglove.FrameTransforms``, every control tick)
    ``world -> <robot>``; the heading is that of the velocity (kept while standing).
``/virtual_points`` (``foxglove.SceneUpdate``, every control tick)
    each robot's virtual point (the reference its controller tracks).
``/<robot>/pose`` (``foxglove.PoseInFrame``) and ``/<robot>/velocity``
    (``foxglove.Vector3``, m/s), one per row of ``telemetry.csv``.
``/<robot>/state`` and ``/supervisor/<S>/state`` (JSON ``hshc.DiscreteState``)
    the discrete state at t = 0, then after each event that robot executes or that is in
    the supervisor's alphabet (with the event, the state before and after).
``/events`` (``foxglove.Log``, one per row of ``trace.csv``) and ``/events/detail``
    (JSON ``hshc.Event``): robot, local and team event, controllability, the
    supervisors that enabled it (``Firing.deciders``) and the mode after it.
``/messages`` (JSON ``hshc.EventMessage``, a distributed run only: ``--supervisors local``)
    every event message at its delivery (at its sending if it never arrived): sender,
    receiver, team event, send and delivery time (-1: not delivered), attempts.

Supervisor states are recomputed by replaying the executed team events through
:class:`hshc.sim.loop.supervision.SupervisorBank` (:func:`supervisor_timeline`).
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from hshc.des import Automaton
from hshc.sim.errors import SimDependencyError
from hshc.sim.loop.supervision import SupervisorBank
from hshc.sim.result import RunResult

__all__ = [
    "run_mcap",
    "supervisor_timeline",
    "robot_series",
    "SupervisorStep",
    "RecordingUnavailable",
    "MCAP_HINT",
    "check_available",
]

MCAP_HINT = (
    "install the recording packages: pip install 'hshc[sim]' (mcap, foxglove-schemas-protobuf)"
)

STATE_SCHEMA = {
    "title": "hshc.DiscreteState",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
        },
        "name": {"type": "string"},
        "state": {"type": "string"},
        "previous": {"type": "string"},
        "event": {"type": "string"},
    },
}
EVENT_SCHEMA = {
    "title": "hshc.Event",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
        },
        "robot": {"type": "string"},
        "event": {"type": "string"},
        "team_event": {"type": "string"},
        "mode": {"type": "string"},
        "controllable": {"type": "boolean"},
        "enabled_by": {"type": "array", "items": {"type": "string"}},
    },
}

MESSAGE_SCHEMA = {
    "title": "hshc.EventMessage",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
        },
        "sender": {"type": "string"},
        "receiver": {"type": "string"},
        "event": {"type": "string"},
        "send_time": {"type": "number"},
        "deliver_time": {"type": "number"},
        "attempts": {"type": "integer"},
    },
}


class RecordingUnavailable(SimDependencyError):
    """The optional packages that write MCAP files are not installed."""


@dataclass(frozen=True)
class SupervisorStep:
    """Supervisor states after one executed event (``index`` into ``res.firings``)."""

    time: float
    index: int
    team_event: str
    states: dict[str, str]


def alphabet(sup) -> frozenset[str]:
    """The team events a supervisor of a run knows: an automaton's, a symmetric
    supervisor's (its members' events) or a guard supervisor's.

    Parameters
    ----------
    sup : Automaton, SymmetricSupervisor or DataRunner
    """
    if isinstance(sup, Automaton):
        return sup.event_set
    return frozenset(sup.events)


def drawable(sup) -> Automaton | None:
    """The automaton a page can draw for a supervisor of a run: itself, the quotient of
    a symmetric supervisor (its states are those its state names come from), or None
    for a supervisor held as guards.

    Parameters
    ----------
    sup : Automaton, SymmetricSupervisor or DataRunner
    """
    if isinstance(sup, Automaton):
        return sup
    quotient = getattr(sup, "quotient", None)
    return quotient.renamed(sup.name) if isinstance(quotient, Automaton) else None


def supervisor_timeline(res: RunResult) -> tuple[dict[str, str], list[SupervisorStep]]:
    """Initial supervisor states and the states after every executed event.

    Replays the executed team events of ``res.firings`` through a fresh
    :class:`SupervisorBank` of ``res.supervisors`` (what the runtime did).

    >>> from types import SimpleNamespace
    >>> from hshc.des import Automaton
    >>> S = Automaton.from_lists("S", ["a", "b"], ["x"], [("a", "x", "b")], "a", ["a"],
    ...                          controllable=["x"])
    >>> f = SimpleNamespace(team_event="x")
    >>> init, steps = supervisor_timeline(SimpleNamespace(supervisors=[S], firings=[(0.5, f)]))
    >>> init, steps[0].states
    ({'S': 'a'}, {'S': 'b'})

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    bank = SupervisorBank(res.supervisors)
    initial = bank.state_names()
    steps = []
    for k, (t, fz) in enumerate(res.firings):
        bank.execute(fz.team_event)
        steps.append(SupervisorStep(float(t), k, fz.team_event, bank.state_names()))
    return initial, steps


def robot_series(res: RunResult) -> dict[str, dict[str, Any]]:
    """Per robot: ``t`` (T,), ``xyz``, ``vel``, ``vp`` (T, 3), ``yaw`` (T,), ``mode``.

    The yaw is the heading of the horizontal velocity; it is held while the robot moves
    slower than 5 cm/s (the telemetry has no attitude).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    rows: dict[str, list] = {n: [] for n in res.robots}
    for r in res.telemetry:
        rows[r[1]].append(r)
    out: dict[str, dict[str, Any]] = {}  # per robot: arrays, and the list of modes
    for name, rs in rows.items():
        a = np.array([r[2:11] for r in rs], float).reshape(-1, 9)
        yaw = np.zeros(len(a))
        last = 0.0
        for i, (vx, vy) in enumerate(a[:, 3:5]):
            if math.hypot(vx, vy) > 0.05:
                last = math.atan2(vy, vx)
            yaw[i] = last
        out[name] = {
            "t": np.array([r[0] for r in rs], float),
            "xyz": a[:, 0:3],
            "vel": a[:, 3:6],
            "vp": a[:, 6:9],
            "yaw": yaw,
            "mode": [r[-1] for r in rs],
        }
    return out


# ------------------------------------------------------------------ protobuf helpers
def check_available() -> None:
    """Raise :class:`RecordingUnavailable` now (before a run) if ``run_mcap`` cannot work."""
    _modules()


def _modules():
    try:
        from foxglove_schemas_protobuf import (
            Color_pb2,
            FrameTransforms_pb2,
            Grid_pb2,
            Log_pb2,
            PackedElementField_pb2,
            PoseInFrame_pb2,
            SceneUpdate_pb2,
            Vector3_pb2,
        )
        from mcap.writer import CompressionType, Writer
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise RecordingUnavailable(f"{e}; {MCAP_HINT}") from e
    return {
        "Color": Color_pb2.Color,
        "FrameTransforms": FrameTransforms_pb2.FrameTransforms,
        "Grid": Grid_pb2.Grid,
        "Log": Log_pb2.Log,
        "PackedElementField": PackedElementField_pb2.PackedElementField,
        "PoseInFrame": PoseInFrame_pb2.PoseInFrame,
        "SceneUpdate": SceneUpdate_pb2.SceneUpdate,
        "Vector3": Vector3_pb2.Vector3,
        "Writer": Writer,
        "Compression": CompressionType,
    }


def _descriptor_set(cls) -> bytes:
    """Serialized ``FileDescriptorSet`` of a message class and its dependencies."""
    from google.protobuf.descriptor_pb2 import FileDescriptorSet

    fds = FileDescriptorSet()
    seen: set[str] = set()

    def add(fd) -> None:
        if fd.name in seen:
            return
        seen.add(fd.name)
        for dep in fd.dependencies:
            add(dep)
        fd.CopyToProto(fds.file.add())

    add(cls.DESCRIPTOR.file)
    return fds.SerializeToString(deterministic=True)


def _ns(t: float) -> int:
    return int(round(float(t) * 1e9))


def _stamp(msg_ts, t: float) -> None:
    msg_ts.FromNanoseconds(_ns(t))


def _quat_z(msg, yaw: float) -> None:
    msg.x, msg.y, msg.z, msg.w = 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def _rgba(msg, r: float, g: float, b: float, a: float = 1.0) -> None:
    msg.r, msg.g, msg.b, msg.a = r, g, b, a


ROBOT_RGB = {"uav": (0.84, 0.15, 0.16), "ugv": (0.12, 0.47, 0.71)}


# ------------------------------------------------------------------ scene content
def _trees(up, o) -> None:
    """The orchard's trunks (cylinders) and canopies (spheres) as one scene entity."""
    trees = up.entities.add(frame_id="world", id="trees")
    for (x, y), (cx, cy, cz) in zip(o.trunks, o.canopies, strict=True):
        cy_ = trees.cylinders.add()
        cy_.pose.position.x, cy_.pose.position.y = float(x), float(y)
        cy_.pose.position.z = o.trunk_height / 2
        cy_.pose.orientation.w = 1.0
        cy_.size.x = cy_.size.y = 2 * o.trunk_radius
        cy_.size.z = o.trunk_height
        cy_.bottom_scale = cy_.top_scale = 1.0
        _rgba(cy_.color, 0.55, 0.27, 0.07)
        s = trees.spheres.add()
        s.pose.position.x, s.pose.position.y, s.pose.position.z = float(cx), float(cy), float(cz)
        s.pose.orientation.w = 1.0
        s.size.x = s.size.y = s.size.z = 2 * o.canopy_radius
        _rgba(s.color, 0.17, 0.63, 0.17, 0.5)


def _scene(m, res: RunResult):
    """The static world (t = 0) as one ``SceneUpdate``."""
    up = m["SceneUpdate"]()
    x0, y0, x1, y1 = res.bounds
    o = res.obstacles
    ground = up.entities.add(frame_id="world", id="ground")
    c = ground.cubes.add()
    c.pose.position.x, c.pose.position.y, c.pose.position.z = (x0 + x1) / 2, (y0 + y1) / 2, -0.01
    c.pose.orientation.w = 1.0
    c.size.x, c.size.y, c.size.z = x1 - x0, y1 - y0, 0.02
    _rgba(c.color, 0.55, 0.62, 0.45)
    _trees(up, o)
    cubes = up.entities.add(frame_id="world", id="cubes")
    for (x, y, yaw), size, h in zip(o.cubes, o.cube_sizes, o.heights(), strict=True):
        k = cubes.cubes.add()
        k.pose.position.x, k.pose.position.y, k.pose.position.z = float(x), float(y), h / 2
        _quat_z(k.pose.orientation, float(yaw))
        k.size.x = k.size.y = float(size)
        k.size.z = float(h)
        _rgba(k.color, 0.85, 0.65, 0.13)
    for ident, pts, rgb, z in (
        ("uav_survey", res.survey, (0.84, 0.15, 0.16), 0.05),
        ("planned_path", res.planned_path, (0.3, 0.3, 0.3), 0.03),
    ):
        if pts is None or not len(pts):
            continue
        ent = up.entities.add(frame_id="world", id=ident)
        ln = ent.lines.add(type=0, thickness=0.05)  # LINE_STRIP
        ln.pose.orientation.w = 1.0
        for p in np.asarray(pts, float):
            ln.points.add(x=float(p[0]), y=float(p[1]), z=z)
        _rgba(ln.color, *rgb)
    for name in res.robots:
        ent = up.entities.add(frame_id=name, id=f"robot/{name}", frame_locked=True)
        k = ent.cubes.add()
        k.pose.orientation.w = 1.0
        if res.kinds[name] == "uav":
            k.size.x, k.size.y, k.size.z = 0.5, 0.5, 0.1
        else:
            k.size.x, k.size.y, k.size.z = 0.6, 0.4, 0.3
            k.pose.position.z = 0.15
        _rgba(k.color, *ROBOT_RGB[res.kinds[name]])
        tx = ent.texts.add(billboard=True, font_size=14, scale_invariant=True, text=name)
        tx.pose.position.z = 0.6
        tx.pose.orientation.w = 1.0
        _rgba(tx.color, 0, 0, 0)
    return up


def _grid(m, res: RunResult):
    """The shared occupancy map (end of run) as a ``foxglove.Grid`` (uint8, 100 = occupied)."""
    occ = res.map_occupied
    if occ is None:
        return None
    x0, y0, x1, y1 = res.bounds
    nx, ny = occ.shape
    g = m["Grid"](frame_id="world", column_count=nx, row_stride=nx, cell_stride=1)
    _stamp(g.timestamp, 0.0)
    g.pose.position.x, g.pose.position.y = float(x0), float(y0)
    g.pose.orientation.w = 1.0
    g.cell_size.x, g.cell_size.y = (x1 - x0) / nx, (y1 - y0) / ny
    g.fields.add(name="occupied", offset=0, type=1)  # UINT8
    # rows are along y: data[row * nx + col] = occupied[col, row]
    g.data = (np.ascontiguousarray(occ.T).astype(np.uint8) * 100).tobytes()
    return g


def _tick_messages(m, res: RunResult, series) -> Iterator[tuple[float, str, bytes]]:
    """``/tf``, ``/virtual_points`` per tick; pose and velocity per telemetry row."""
    times = sorted({float(t) for s in series.values() for t in s["t"]})
    index = {n: {float(t): i for i, t in enumerate(s["t"])} for n, s in series.items()}
    for t in times:
        tf = m["FrameTransforms"]()
        vps = m["SceneUpdate"]()
        ent = vps.entities.add(frame_id="world", id="virtual_points")
        _stamp(ent.timestamp, t)
        for name in res.robots:
            i = index[name].get(t)
            if i is None:
                continue
            s = series[name]
            x, y, z = s["xyz"][i]
            tr = tf.transforms.add(parent_frame_id="world", child_frame_id=name)
            _stamp(tr.timestamp, t)
            tr.translation.x, tr.translation.y, tr.translation.z = x, y, z
            _quat_z(tr.rotation, float(s["yaw"][i]))
            sp = ent.spheres.add()
            sp.pose.position.x, sp.pose.position.y, sp.pose.position.z = s["vp"][i]
            sp.pose.orientation.w = 1.0
            sp.size.x = sp.size.y = sp.size.z = 0.15
            _rgba(sp.color, *ROBOT_RGB[res.kinds[name]], 0.8)
            pose = m["PoseInFrame"](frame_id="world")
            _stamp(pose.timestamp, t)
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
            _quat_z(pose.pose.orientation, float(s["yaw"][i]))
            yield t, f"/{name}/pose", pose.SerializeToString()
            vx, vy, vz = s["vel"][i]
            yield t, f"/{name}/velocity", m["Vector3"](x=vx, y=vy, z=vz).SerializeToString()
        yield t, "/tf", tf.SerializeToString()
        yield t, "/virtual_points", vps.SerializeToString()


def _json(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()


def _jstamp(t: float) -> dict:
    ns = _ns(t)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _discrete_messages(m, res: RunResult) -> Iterator[tuple[float, str, bytes]]:
    """Robot and supervisor states, and every event as a Log and a detail record."""
    init, steps = supervisor_timeline(res)
    mode = dict(res.initial_modes)
    for name in res.robots:
        yield 0.0, f"/{name}/state", _state(0.0, name, mode[name], "", "")
    for s, q in init.items():
        yield 0.0, f"/supervisor/{s}/state", _state(0.0, s, q, "", "")
    alphabets = {a.name: alphabet(a) for a in res.supervisors}
    before = dict(init)
    for (t, fz), step in zip(res.firings, steps, strict=True):
        t = float(t)
        yield t, f"/{fz.robot}/state", _state(t, fz.robot, fz.mode, mode[fz.robot], fz.event)
        mode[fz.robot] = fz.mode
        for s, q in step.states.items():
            if fz.team_event in alphabets[s]:
                msg = _state(t, s, q, before[s], fz.team_event)
                yield t, f"/supervisor/{s}/state", msg
        before = dict(step.states)
        yield t, "/events", _event_log(m, t, fz)
        yield (
            t,
            "/events/detail",
            _json(
                {
                    "timestamp": _jstamp(t),
                    "robot": fz.robot,
                    "event": fz.event,
                    "team_event": fz.team_event,
                    "mode": fz.mode,
                    "controllable": bool(fz.controllable),
                    "enabled_by": list(fz.deciders),
                }
            ),
        )


def _state(t: float, name: str, state: str, previous: str, event: str) -> bytes:
    """A robot's or a supervisor's state message at ``t``."""
    msg = {"timestamp": _jstamp(t), "name": name, "state": state}
    msg["previous"], msg["event"] = previous, event
    return _json(msg)


def _event_log(m, t: float, fz) -> bytes:
    """The foxglove Log record of one firing: who, what, and which supervisors decided."""
    kind = "controllable" if fz.controllable else "uncontrollable"
    by = ", ".join(fz.deciders) if fz.deciders else "no supervisor"
    verb = "enabled by" if fz.controllable else "tracked by"
    log = m["Log"](
        level=2,
        name=fz.robot,
        file=kind,
        message=(f"{fz.robot}.{fz.event} [{fz.team_event}] -> {fz.mode} ({kind}; {verb} {by})"),
    )
    _stamp(log.timestamp, t)
    return log.SerializeToString()


def _channels(m, res: RunResult) -> list[tuple[str, str, Any]]:
    """(topic, schema kind, schema) in a fixed order: protobuf class or JSON schema."""
    ch: list[tuple[str, str, Any]] = [
        ("/scene", "pb", m["SceneUpdate"]),
        ("/map", "pb", m["Grid"]),
        ("/tf", "pb", m["FrameTransforms"]),
        ("/virtual_points", "pb", m["SceneUpdate"]),
    ]
    for n in res.robots:
        ch += [
            (f"/{n}/pose", "pb", m["PoseInFrame"]),
            (f"/{n}/velocity", "pb", m["Vector3"]),
            (f"/{n}/state", "json", STATE_SCHEMA),
        ]
    ch += [(f"/supervisor/{a.name}/state", "json", STATE_SCHEMA) for a in res.supervisors]
    ch += [("/events", "pb", m["Log"]), ("/events/detail", "json", EVENT_SCHEMA)]
    if res.messages is not None:
        ch.append(("/messages", "json", MESSAGE_SCHEMA))
    return ch


def _message_records(res: RunResult) -> Iterator[tuple[float, str, bytes]]:
    """A distributed run's event messages, each at its delivery (or its sending)."""
    for msg in res.messages or ():
        t = msg.sent if msg.delivered is None else msg.delivered
        rec = {
            "timestamp": _jstamp(t),
            "sender": msg.sender,
            "receiver": msg.receiver,
            "event": msg.event,
            "send_time": msg.sent,
            "deliver_time": -1.0 if msg.delivered is None else msg.delivered,
            "attempts": msg.attempts,
        }
        yield t, "/messages", _json(rec)


def run_mcap(res: RunResult) -> bytes:
    """The bytes of ``run.mcap`` (see the module docstring for the channels).

    Parameters
    ----------
    res : RunResult
        The run's result.

    Raises
    ------
    RecordingUnavailable
        ``mcap`` or ``foxglove-schemas-protobuf`` is not installed.
    """
    m = _modules()
    buf = io.BytesIO()
    w = m["Writer"](buf, chunk_size=1 << 20, compression=m["Compression"].ZSTD)
    w.start(profile="", library="hshc")
    schemas: dict[str, int] = {}
    topics: dict[str, int] = {}
    for topic, kind, schema in _channels(m, res):
        if kind == "pb":
            key = schema.DESCRIPTOR.full_name
            if key not in schemas:
                schemas[key] = w.register_schema(key, "protobuf", _descriptor_set(schema))
            topics[topic] = w.register_channel(topic, "protobuf", schemas[key])
        else:
            key = schema["title"]
            if key not in schemas:
                schemas[key] = w.register_schema(key, "jsonschema", _json(schema))
            topics[topic] = w.register_channel(topic, "json", schemas[key])
    msgs: list[tuple[float, str, bytes]] = [(0.0, "/scene", _scene(m, res).SerializeToString())]
    grid = _grid(m, res)
    if grid is not None:
        msgs.append((0.0, "/map", grid.SerializeToString()))
    msgs += _tick_messages(m, res, robot_series(res))
    msgs += _discrete_messages(m, res)
    msgs += _message_records(res)
    msgs.sort(key=lambda x: _ns(x[0]))  # stable: same-time messages keep their order
    seq: dict[str, int] = {}
    for t, topic, data in msgs:
        seq[topic] = seq.get(topic, 0) + 1
        w.add_message(
            topics[topic], log_time=_ns(t), data=data, publish_time=_ns(t), sequence=seq[topic]
        )
    w.finish()
    return buf.getvalue()
