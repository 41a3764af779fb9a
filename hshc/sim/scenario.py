"""Scenario files (``kind: scenario``): a strict schema and a loader with exact positions.

A scenario names the team's system file (models, specifications), the orchard, the
mission path of the UGVs, robot start poses, rates, sensors, communication and the
seed.  It is read through the registry of file kinds
(:func:`hshc.model.kinds.read_kind_file`: the model layer's safe reader and schema
validation), so a bad scenario gets the same ``path:line:column: message``
diagnostics, all at once, in one :class:`hshc.model.ModelError`.  Cross-field rules
(rates, names against the system's instances, poses inside the field) are checked
afterwards with the same positions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from hshc.control.registry import CONTROLLERS
from hshc.model import System, load_system
from hshc.model.errors import Collector, did_you_mean
from hshc.model.kinds import read_kind_file
from hshc.model.parse import display_path

from .faults import UAV_ONLY, UGV_ONLY, FaultDecl
from .signals import SOURCES

__all__ = ["ScenarioFile", "Scenario", "load_scenario", "scenario_schema", "attached_hosts"]

Num = Annotated[float, Field(allow_inf_nan=False)]
Pos = Annotated[float, Field(gt=0, allow_inf_nan=False)]
XY = Annotated[list[Num], Field(min_length=2, max_length=2)]
Pose = Annotated[list[Num], Field(min_length=3, max_length=3)]
Box = Annotated[list[Num], Field(min_length=4, max_length=4)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class RowDecl(_Strict):
    """One orchard row: trees every ``spacing`` metres from ``start`` to ``end``."""

    start: XY = Field(description="First tree (x, y), m.")
    end: XY = Field(description="Last tree (x, y), m.")
    spacing: Pos = Field(description="Distance between trees along the row, m.")


class OrchardDecl(_Strict):
    """Rows of trees: a trunk cylinder and a canopy sphere each (static)."""

    rows: list[RowDecl] = Field(description="The rows.")
    trunk_radius: Pos = Field(0.15, description="Trunk radius, m.")
    trunk_height: Pos = Field(1.2, description="Trunk height, m (canopy above it).")
    canopy_radius: Pos = Field(0.7, description="Canopy sphere radius, m.")


class CubeDecl(_Strict):
    """A cube obstacle standing on the ground."""

    center: XY = Field(description="Centre (x, y), m.")
    size: Pos = Field(0.6, description="Edge length, m.")
    height: Pos | None = Field(
        None,
        description="Height, m (default: the edge length); a "
        "tall one is a mast or silo the UAV meets in flight.",
    )
    yaw_deg: Num = Field(0.0, description="Rotation about the vertical, degrees.")


class WorldDecl(_Strict):
    """The field."""

    bounds: Box = Field(
        description="Field rectangle (xmin, ymin, xmax, ymax), m: map extent and UAV survey area."
    )
    orchard: OrchardDecl | None = Field(None, description="Orchard rows (optional).")
    cubes: list[CubeDecl] = Field(default_factory=list, description="Cube obstacles.")


class CirclePath(_Strict):
    """A circular UGV mission path."""

    kind: Literal["circle"] = Field(description="'circle'.")
    center: XY = Field(description="Centre (x, y), m.")
    radius: Pos = Field(description="Radius, m.")
    start_deg: Num = Field(-90.0, description="Polar angle of the start point, degrees.")
    direction: Literal["ccw", "cw"] = Field("ccw", description="Direction of travel.")
    turns: Pos = Field(1.0, description="Number of laps.")


class StraightPath(_Strict):
    """A straight UGV mission path."""

    kind: Literal["straight"] = Field(description="'straight'.")
    start: XY = Field(description="Start point (x, y), m.")
    end: XY = Field(description="End point (x, y), m.")


class MissionDecl(_Strict):
    """The UGVs' mission: goals along a path; A* plans the route to them on the map."""

    path: CirclePath | StraightPath = Field(
        discriminator="kind",
        description="The mission's goals: the path is sampled into "
        "waypoints (the last is the target); A* plans the route through them.",
    )
    waypoint_spacing: Pos = Field(
        1.5, description="Distance along the path between two waypoints, m."
    )
    formation: Literal["column", "line_abreast"] = Field(
        "column",
        description="Shape of the UGVs' formation: 'column' (one behind the other "
        "along the route) or 'line_abreast' (side by side, the first UGV on the left).",
    )
    ugv_speed: Pos = Field(0.35, description="Target speed along the path, m/s.")
    lead_in: Num = Field(
        1.0,
        ge=0,
        description="Ignored (the route starts at the team since "
        "A* plans it from the start); kept so older scenario files load.",
    )
    max_time: Pos = Field(600.0, description="Simulated-time limit, s.")
    end_hold: Num = Field(1.0, ge=0, description="Time simulated after the mission completes, s.")
    stall_time: Pos = Field(
        20.0,
        description="With faults: a run in which no event fires and "
        "no robot moves for this long ends (end_reason 'stalled'), s.",
    )


class UAVDecl(_Strict):
    """The UAV: instance, vehicle, survey flight."""

    instance: str = Field("uav", description="Its instance name in the system file.")
    vehicle: Literal["agricultural", "crazyflie"] = Field(
        "agricultural", description="QuadrotorParams preset: 1.5 kg agricultural or Crazyflie."
    )
    start: Pose = Field(description="Start (x, y, yaw_deg) on the ground; also home.")
    speed: Pos = Field(1.5, description="Survey target speed, m/s.")
    survey_spacing: Pos = Field(5.0, description="Distance between lawn-mower survey lines, m.")
    hover: XY | None = Field(
        None, description="Where the UAV hovers after the survey (relay point); default: its home."
    )


class UGVDecl(_Strict):
    """One UGV."""

    instance: str = Field(description="Its instance name in the system file (ugv1, ...).")
    start: Pose = Field(description="Start (x, y, yaw_deg), m and degrees.")


class CommDecl(_Strict):
    """Communication (:mod:`hshc.sim.network`): the radio links of the connectivity graph C
    (map relay, ``network.connected``) and the formation neighbours."""

    range: Pos = Field(12.0, description="Radio range between robots (3-D distance), m.")
    formation_range: Pos = Field(
        1.5,
        description="Neighbour range N_i of the formation potential between UGVs, m (>= d_max).",
    )
    packet_loss: Num = Field(
        0.0,
        ge=0,
        lt=1,
        description="Probability that a link loses "
        "a tick's packet (seeded by the scenario's seed).",
    )
    link_timeout: Pos = Field(
        0.1,
        le=60,
        description="A link in range stays up until no packet has passed for this long, s.",
    )
    latency: Num = Field(
        0.0,
        ge=0,
        le=10,
        description="Delay with which each robot "
        "perceives the graph (its neighbours' messages), s.",
    )


class SensorDecl(_Strict):
    """Lidars."""

    lidar_rays: int = Field(72, ge=8, le=2048, description="Beams of each robot's 2-D lidar.")
    lidar_range: Pos = Field(5.0, description="2-D lidar range, m.")
    rate_hz: Pos = Field(10.0, description="Lidar and mapping rate, Hz (divides control_hz).")
    fan_rays: int = Field(81, ge=3, le=2048, description="Beams of the UAV's downward fan.")
    fan_rate_hz: Pos = Field(
        25.0, description="Rate of the UAV's mapping fan, Hz (divides control_hz)."
    )
    fan_deg: Pos = Field(100.0, lt=170, description="Full angle of the downward fan, degrees.")


class MapDecl(_Strict):
    """Occupancy map and planning."""

    resolution: Pos = Field(0.1, description="Cell size, m.")
    inflation: Num = Field(0.55, ge=0, description="Obstacle inflation for A*, m.")


class RatesDecl(_Strict):
    """Loop rates."""

    physics_hz: int = Field(250, gt=0, description="Physics rate, Hz (a multiple of control_hz).")
    control_hz: int = Field(50, gt=0, description="Supervisor, executive and log rate, Hz.")
    solver_iterations: int = Field(10, ge=1, le=200, description="Bullet solver iterations.")


class ScenarioFile(_Strict):
    """A ``kind: scenario`` file."""

    kind: Literal["scenario"] = Field(description="'scenario'.")
    name: Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")] = Field(
        description="Scenario name."
    )
    description: str = Field("", description="What the scenario shows.")
    system: str = Field(description="The team's kind: system file, relative to this file.")
    parameters: dict[str, int | float | bool] = Field(
        default_factory=dict, description="System parameter overrides (e.g. n_ugv)."
    )
    seed: int = Field(0, ge=0, description="Seed of the run's numpy Generator (sensor noise).")
    lidar_noise: Num = Field(0.0, ge=0, description="Std. dev. of lidar range noise, m.")
    rates: RatesDecl = Field(
        default_factory=lambda: RatesDecl.model_validate({}), description="Loop rates."
    )
    world: WorldDecl = Field(description="Field, orchard, cubes.")
    uav: UAVDecl = Field(description="The UAV.")
    ugvs: list[UGVDecl] = Field(min_length=1, description="The UGVs, one per UGV instance.")
    mission: MissionDecl = Field(description="UGV mission path and limits.")
    comm: CommDecl = Field(
        default_factory=lambda: CommDecl.model_validate({}), description="Communication."
    )
    sensors: SensorDecl = Field(
        default_factory=lambda: SensorDecl.model_validate({}), description="Lidars."
    )
    map: MapDecl = Field(
        default_factory=lambda: MapDecl.model_validate({}), description="Occupancy map and A*."
    )
    faults: list[FaultDecl] = Field(
        default_factory=list,
        max_length=1000,
        description="Injected faults (hshc.sim.faults): times or rates, seeded by the seed.",
    )


def scenario_schema() -> dict[str, Any]:
    """JSON Schema of scenario files (for editors)."""
    return ScenarioFile.model_json_schema()


@dataclass(frozen=True)
class Scenario:
    """A checked scenario with its loaded team.

    Attributes
    ----------
    file : ScenarioFile
        The validated document.
    system : System
        The team (components, specs, hybrid models).
    path : Path
        The scenario file.
    """

    file: ScenarioFile
    system: System
    path: Path

    @property
    def name(self) -> str:
        """The scenario's name (its ``name:``)."""
        return self.file.name


def _inside(b: Sequence[float], x: float, y: float) -> bool:
    return b[0] <= x <= b[2] and b[1] <= y <= b[3]


#: Largest field coordinate (m), occupancy-map cells, survey lines and path points a
#: scenario may ask for: beyond them a run would not fit in memory or time.
MAX_EXTENT = 1.0e5
MAX_MAP_CELLS = 25_000_000
MAX_SURVEY_LINES = 10_000
MAX_PATH_POINTS = 1_000_000


def _sizes(f: ScenarioFile, pos: Any, out: Collector) -> bool:
    """Sizes the run derives from the scenario are bounded; True when one is not."""
    b = f.world.bounds
    bad = False
    if max(abs(v) for v in b) > MAX_EXTENT:
        out.add(
            pos.value(("world", "bounds")),
            f"bounds {b}: a coordinate beyond "
            f"{MAX_EXTENT:g} m (the simulator covers fields, not continents)",
        )
        return True
    cells = ((b[2] - b[0]) / f.map.resolution) * ((b[3] - b[1]) / f.map.resolution)
    if cells > MAX_MAP_CELLS:
        out.add(
            pos.value(("map", "resolution"))
            if "map" in f.model_fields_set
            else pos.value(("world", "bounds")),
            f"the occupancy map would have {cells:.3g} "
            f"cells (at most {MAX_MAP_CELLS:,}): use a coarser map resolution",
        )
        bad = True
    lines = (b[3] - b[1]) / f.uav.survey_spacing
    if lines > MAX_SURVEY_LINES:
        out.add(
            pos.value(("uav", "survey_spacing")),
            f"survey_spacing {f.uav.survey_spacing:g}"
            f" m gives {lines:.3g} survey lines over the field (at most "
            f"{MAX_SURVEY_LINES:,})",
        )
        bad = True
    p = f.mission.path
    length = (
        2 * math.pi * p.radius * p.turns if isinstance(p, CirclePath) else math.dist(p.start, p.end)
    )
    if length / 0.2 > MAX_PATH_POINTS:
        out.add(
            pos.value(("mission", "path")),
            f"the mission path is {length:.3g} m long (at most {0.2 * MAX_PATH_POINTS:g} m)",
        )
        bad = True
    return bad


def _check(f: ScenarioFile, pos: Any, out: Collector) -> None:
    r = f.rates
    if r.physics_hz % r.control_hz:
        out.add(
            pos.value(("rates", "physics_hz")),
            f"physics_hz {r.physics_hz} is not a multiple of control_hz {r.control_hz}",
        )
    for key in ("rate_hz", "fan_rate_hz"):
        hz = getattr(f.sensors, key)
        ratio = r.control_hz / hz
        if abs(ratio - round(ratio)) > 1e-9 or ratio < 1:
            out.add(
                pos.value(("sensors", key)), f"{key} {hz:g} must divide control_hz {r.control_hz}"
            )
    b = f.world.bounds
    if not (b[0] < b[2] and b[1] < b[3]):
        out.add(
            pos.value(("world", "bounds")),
            "bounds must be (xmin, ymin, xmax, ymax) with xmin < xmax and ymin < ymax",
        )
        return
    if _sizes(f, pos, out):
        return
        return
    if not _inside(b, f.uav.start[0], f.uav.start[1]):
        out.add(
            pos.value(("uav", "start")),
            f"UAV start {f.uav.start[:2]} is outside the field bounds {b}",
        )
    for i, u in enumerate(f.ugvs):
        if not _inside(b, u.start[0], u.start[1]):
            out.add(
                pos.value(("ugvs", i, "start")),
                f"start of {u.instance!r} {u.start[:2]} is outside the field bounds {b}",
            )
    seen: dict[str, int] = {}
    for i, u in enumerate(f.ugvs):
        if u.instance in seen or u.instance == f.uav.instance:
            out.add(pos.value(("ugvs", i, "instance")), f"instance {u.instance!r} is used twice")
        seen[u.instance] = i
    p = f.mission.path
    pts: list[Sequence[float]]
    if isinstance(p, CirclePath):
        pts = [
            (p.center[0] + s * p.radius, p.center[1] + t * p.radius)
            for s, t in ((1, 0), (-1, 0), (0, 1), (0, -1))
        ]
    else:
        pts = [p.start, p.end]
        if math.dist(p.start, p.end) == 0:
            out.add(pos.value(("mission", "path", "end")), "straight path has zero length")
    if not all(_inside(b, *q) for q in pts):
        out.add(pos.value(("mission", "path")), f"the mission path leaves the field bounds {b}")
    for i, row in enumerate(f.world.orchard.rows if f.world.orchard else []):
        for key in ("start", "end"):
            if not _inside(b, *getattr(row, key)):
                out.add(
                    pos.value(("world", "orchard", "rows", i, key)),
                    f"tree row {key} {getattr(row, key)} is outside the field bounds {b}",
                )


def attached_hosts(system: System) -> dict[str, str]:
    """Instances without a body -> the robot they are attached to.

    A hybrid model none of whose modes declares a flow is a subplant (a fault automaton)
    of the robot whose instance name its own starts with: ``ugv1_faults`` -> ``ugv1``.
    It reads that robot's quantities and drives nothing.

    Parameters
    ----------
    system : System
    """
    out = {}
    for n in system.instances:
        hy = system.hybrid.get(n)
        if hy is not None and hy.file.states and all(st.flow is None for st in hy.file.states):
            out[n] = n.rsplit("_", 1)[0] if "_" in n else ""
    return out


def _check_faults(f: ScenarioFile, bodies: dict[str, str], pos: Any, out: Collector) -> None:
    for i, fd in enumerate(f.faults):
        if fd.robot != "all" and fd.robot not in bodies:
            out.add(
                pos.value(("faults", i, "robot")),
                f"fault {fd.kind!r}: no robot {fd.robot!r} (robots: {', '.join(bodies)}, or 'all')",
            )
            continue
        if fd.at is None and fd.rate is None and fd.kind not in ("mission_lost",):
            out.add(
                pos.key(("faults", i)), f"fault {fd.kind!r}: give 'at' (s) or 'rate' (per minute)"
            )
        if fd.at is not None and fd.rate is not None:
            out.add(
                pos.value(("faults", i, "rate")),
                f"fault {fd.kind!r}: 'at' and 'rate' exclude each other",
            )
        kind = bodies.get(fd.robot)
        if (
            kind == "quadrotor"
            and fd.kind in UGV_ONLY
            or kind == "unicycle"
            and fd.kind in UAV_ONLY
        ):
            out.add(
                pos.value(("faults", i, "kind")),
                f"fault {fd.kind!r} does not apply to {fd.robot!r} (a {kind} body)",
            )
        if fd.kind == "packet_loss" and fd.magnitude > 1:
            out.add(
                pos.value(("faults", i, "magnitude")),
                "packet_loss magnitude is a probability (0..1)",
            )


def _check_team(f: ScenarioFile, system: System, pos: Any, out: Collector) -> None:
    attached = attached_hosts(system)
    names = [n for n in system.instances if n not in attached]
    for n, host in attached.items():
        if host not in names:
            out.add(
                pos.value(("system",)),
                f"instance {n!r} has no flows (a subplant) but "
                f"no robot {host!r} its name starts with to attach to",
            )
    if f.uav.instance not in names:
        out.add(
            pos.value(("uav", "instance")),
            f"the system has no instance {f.uav.instance!r} (instances: {', '.join(names)})",
        )
    ugvs = [n for n in names if n != f.uav.instance]
    given = [u.instance for u in f.ugvs]
    for i, u in enumerate(f.ugvs):
        if u.instance not in names:
            out.add(
                pos.value(("ugvs", i, "instance")),
                f"the system has no instance {u.instance!r} (instances: {', '.join(names)})",
            )
    missing = [n for n in ugvs if n not in given]
    if missing:
        out.add(
            pos.key(("ugvs",)), f"no start pose for instance(s) {', '.join(missing)} of the system"
        )
    bodies = {f.uav.instance: "quadrotor", **{n: "unicycle" for n in ugvs}}
    _check_faults(f, bodies, pos, out)
    checked: set[Path] = set()
    for inst, body in {**bodies, **{n: "attached" for n in attached}}.items():
        hy = system.hybrid.get(inst)
        if hy is not None and hy.path not in checked:
            checked.add(hy.path)
            model_out = Collector(display_path(hy.path))
            check_model_for_body(hy, body, model_out)
            out.diagnostics.extend(model_out.diagnostics)
    for n in ugvs:
        uh = system.hybrid.get(n)
        if uh is not None and f.comm.formation_range < float(uh.parameters.get("d_max", 0.0)):
            out.add(
                pos.value(("comm", "formation_range")),
                f"formation_range {f.comm.formation_range:g} is below d_max "
                f"{uh.parameters['d_max']:g} of {n}",
            )
            break
    for inst in system.instances:
        if inst not in system.hybrid:
            out.add(
                pos.value(("system",)),
                f"instance {inst!r} has no hybrid automaton "
                "(kind: hybrid_automaton); the simulator needs its flows and guards",
            )


def _check_flows(hy: Any, ctl_of: dict[str, str], body: str, out: Collector) -> None:
    """Controllers exist for the body, terms are theirs, parameters complete and constant."""
    pos = hy.positions
    seen: dict[str, dict[str, float]] = {}
    consts = dict(hy.parameters)
    for i, st in enumerate(hy.file.states):
        if st.flow is None:
            out.add(
                pos.key(("states", i)),
                f"mode {st.name!r} has no flow: the simulator needs its controller",
            )
            continue
        c = CONTROLLERS.get(st.flow.controller)
        if c is None or c.body != body:
            known = sorted(k for k, v in CONTROLLERS.items() if v.body == body)
            out.add(
                pos.value(("states", i, "flow", "controller")),
                f"mode {st.name!r}: "
                f"controller {st.flow.controller!r} does not drive a {body} body "
                f"(known: {', '.join(known)})",
            )
            continue
        for j, term in enumerate(st.flow.terms):
            if term not in c.terms:
                out.add(
                    pos.value(("states", i, "flow", "terms", j)),
                    f"mode {st.name!r}: "
                    f"controller {st.flow.controller!r} has no term {term!r} "
                    f"(its terms: {', '.join(sorted(c.terms)) or 'none'})",
                )
        vals: dict[str, float] = {}
        for k in c.params:
            v = hy.flows[st.name].params.get(k)
            if v is None:
                out.add(
                    pos.key(("states", i, "flow")),
                    f"mode {st.name!r}: controller {st.flow.controller!r} needs parameter {k!r}",
                )
                continue
            if hasattr(v, "names") and not set(v.names) <= set(consts):
                out.add(
                    pos.value(("states", i, "flow", "params", k)),
                    f"flow parameter {k!r} must be constant (read only parameters)",
                )
                continue
            vals[k] = float(v.evaluate(consts) if hasattr(v, "evaluate") else v)
        prev = seen.setdefault(st.flow.controller, vals)
        if prev != vals:
            out.add(
                pos.value(("states", i, "flow", "params")),
                f"mode {st.name!r}: "
                f"parameters of controller {st.flow.controller!r} differ from another "
                "mode's (one controller per body has one set of parameters)",
            )


def _check_controls(hy: Any, ctl_of: dict[str, str], out: Collector) -> None:
    """Each control event's terms are terms of the controller of every mode it leads to."""
    pos = hy.positions
    idx = {e.name: i for i, e in enumerate(hy.file.events)}
    for t in hy.file.transitions:
        ev = hy.file.events[idx[t.event]] if t.event in idx else None
        c = CONTROLLERS.get(ctl_of.get(t.target, ""))
        if ev is None or ev.control is None or c is None:
            continue
        for j, term in enumerate(ev.control):
            if term not in c.terms:
                out.add(
                    pos.value(("events", idx[t.event], "control", j)),
                    f"event {t.event!r} "
                    f"leads to mode {t.target!r}, whose controller {ctl_of[t.target]!r} "
                    f"has no term {term!r}",
                )


def _check_sources(hy: Any, body: str, out: Collector) -> None:
    """Sources are the body's, and every name an expression reads is measured."""
    pos = hy.positions
    have = SOURCES[body]
    measured = set(hy.parameters)
    for key, items in (("variables", hy.file.variables), ("signals", hy.file.signals)):
        for i, d in enumerate(items):
            if d.source is None:
                continue
            measured.add(d.name)
            if d.source not in have:
                out.add(
                    pos.value((key, i, "source")),
                    f"{d.name}: source {d.source!r} is "
                    f"not measured on a {body} body{did_you_mean(d.source, have)}",
                )
    read: set[str] = set()
    for ex in (
        *hy.invariants.values(),
        *hy.guards.values(),
        *(r.when for r in hy.requests if r.when is not None),
        *(e for rs in hy.resets.values() for e in rs.values()),
    ):
        read |= set(ex.names)
    where = {
        d.name: (key, i)
        for key, items in (("variables", hy.file.variables), ("signals", hy.file.signals))
        for i, d in enumerate(items)
    }
    for name in sorted(read - measured):
        at = pos.key(where[name]) if name in where else (1, 1)
        out.add(
            at,
            f"{name!r} is read by a guard, invariant, reset or generator rule but "
            "has no 'source': the simulator does not know what to measure for it",
        )


def check_model_for_body(hy: Any, body: str, out: Collector) -> None:
    """Check a hybrid model against what the simulator provides for a ``body`` kind:
    controllers and terms (:mod:`hshc.control.registry`), parameters, measured sources.

    Parameters
    ----------
    hy : Any
    body : str
    out : Collector
    """
    ctl_of = {st.name: st.flow.controller for st in hy.file.states if st.flow is not None}
    if body != "attached":
        _check_flows(hy, ctl_of, body, out)
        _check_controls(hy, ctl_of, out)
    _check_sources(hy, body, out)


def load_scenario(path: str | Path, parameters: dict[str, Any] | None = None) -> Scenario:
    """Read, validate and check a scenario file and load its team.

    Parameters
    ----------
    path : str or Path
        The scenario file.
    parameters : dict, optional
        Extra system-parameter overrides (win over the file's ``parameters``).

    Raises
    ------
    ModelError
        Every problem of the scenario (or of the team files it names) as
        ``path:line:column: message``.
    """
    path = Path(path)
    out = Collector(display_path(path))
    f, doc = read_kind_file(path, "scenario", out, " (use hshc synth/validate for model files)")
    _check(f, doc.positions, out)
    out.raise_if_any()
    sys_path = path.parent / f.system
    if not sys_path.is_file():
        out.add(
            doc.positions.value(("system",)),
            f"system file {f.system!r} not found (looked for {display_path(sys_path)})",
        )
        out.raise_if_any()
    params = {**f.parameters, **(parameters or {})}
    system = load_system(sys_path, params or None)
    _check_team(f, system, doc.positions, out)
    out.raise_if_any()
    return Scenario(f, system, path)
