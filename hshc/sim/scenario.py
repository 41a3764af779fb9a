"""Scenario files (``kind: scenario``): a strict schema and a loader with exact positions.

A scenario names the team's system file (models, specifications), the orchard, the
mission path of the UGVs, robot start poses, rates, sensors, communication and the
seed.  It is read with the model layer's machinery (:func:`hshc.model.yamlio.read_yaml`,
:func:`hshc.model.validation.validate_document`), so a bad scenario gets the same
``path:line:column: message`` diagnostics, all at once, in one
:class:`hshc.model.ModelError`.  Cross-field rules (rates, names against the system's
instances, poses inside the field) are checked afterwards with the same positions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from hshc.model import ModelError, System, load_system
from hshc.model.errors import Collector, Diagnostic
from hshc.model.loader import display_path
from hshc.model.validation import validate_document
from hshc.model.yamlio import read_yaml

__all__ = ["ScenarioFile", "Scenario", "load_scenario", "scenario_schema"]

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
    yaw_deg: Num = Field(0.0, description="Rotation about the vertical, degrees.")


class WorldDecl(_Strict):
    """The field."""

    bounds: Box = Field(
        description="Field rectangle (xmin, ymin, xmax, ymax), m: map extent and UAV survey area.")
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
    """The UGVs' mission: a reference path planned around mapped obstacles with A*."""

    path: CirclePath | StraightPath = Field(discriminator="kind",
                                            description="Reference path of the lead UGV.")
    ugv_speed: Pos = Field(0.35, description="Target speed along the path, m/s.")
    lead_in: Num = Field(1.0, ge=0, description="Straight run-up before the path start, m.")
    max_time: Pos = Field(600.0, description="Simulated-time limit, s.")
    end_hold: Num = Field(1.0, ge=0, description="Time simulated after the mission completes, s.")


class UAVDecl(_Strict):
    """The UAV: instance, vehicle, survey flight."""

    instance: str = Field("uav", description="Its instance name in the system file.")
    vehicle: Literal["agricultural", "crazyflie"] = Field(
        "agricultural", description="QuadrotorParams preset: 1.5 kg agricultural or Crazyflie.")
    start: Pose = Field(description="Start (x, y, yaw_deg) on the ground; also home.")
    speed: Pos = Field(1.5, description="Survey target speed, m/s.")
    survey_spacing: Pos = Field(5.0, description="Distance between lawn-mower survey lines, m.")
    hover: XY | None = Field(None, description="Where the UAV hovers after the survey (relay "
                                               "point); default: its home.")


class UGVDecl(_Strict):
    """One UGV."""

    instance: str = Field(description="Its instance name in the system file (ugv1, ...).")
    start: Pose = Field(description="Start (x, y, yaw_deg), m and degrees.")


class CommDecl(_Strict):
    """Communication: radio range (map sharing, network events) and formation neighbours."""

    range: Pos = Field(12.0, description="Radio range between robots, m.")
    formation_range: Pos = Field(1.5, description="Neighbour range N_i of the formation "
                                                  "potential between UGVs, m (>= d_max).")


class SensorDecl(_Strict):
    """Lidars."""

    lidar_rays: int = Field(72, ge=8, le=2048, description="Beams of each robot's 2-D lidar.")
    lidar_range: Pos = Field(5.0, description="2-D lidar range, m.")
    rate_hz: Pos = Field(10.0, description="Lidar and mapping rate, Hz (divides control_hz).")
    fan_rays: int = Field(41, ge=3, le=2048, description="Beams of the UAV's downward fan.")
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
        description="Scenario name.")
    description: str = Field("", description="What the scenario shows.")
    system: str = Field(description="The team's kind: system file, relative to this file.")
    parameters: dict[str, int | float | bool] = Field(
        default_factory=dict, description="System parameter overrides (e.g. n_ugv).")
    seed: int = Field(0, ge=0, description="Seed of the run's numpy Generator (sensor noise).")
    lidar_noise: Num = Field(0.0, ge=0, description="Std. dev. of lidar range noise, m.")
    rates: RatesDecl = Field(
        default_factory=lambda: RatesDecl.model_validate({}), description="Loop rates.")
    world: WorldDecl = Field(description="Field, orchard, cubes.")
    uav: UAVDecl = Field(description="The UAV.")
    ugvs: list[UGVDecl] = Field(min_length=1, description="The UGVs, one per UGV instance.")
    mission: MissionDecl = Field(description="UGV mission path and limits.")
    comm: CommDecl = Field(
        default_factory=lambda: CommDecl.model_validate({}), description="Communication.")
    sensors: SensorDecl = Field(
        default_factory=lambda: SensorDecl.model_validate({}), description="Lidars.")
    map: MapDecl = Field(
        default_factory=lambda: MapDecl.model_validate({}), description="Occupancy map and A*.")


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
        return self.file.name


def _inside(b: Sequence[float], x: float, y: float) -> bool:
    return b[0] <= x <= b[2] and b[1] <= y <= b[3]


def _check(f: ScenarioFile, pos: Any, out: Collector) -> None:
    r = f.rates
    if r.physics_hz % r.control_hz:
        out.add(pos.value(("rates", "physics_hz")),
                f"physics_hz {r.physics_hz} is not a multiple of control_hz {r.control_hz}")
    ratio = r.control_hz / f.sensors.rate_hz
    if abs(ratio - round(ratio)) > 1e-9 or ratio < 1:
        out.add(pos.value(("sensors", "rate_hz")),
                f"rate_hz {f.sensors.rate_hz:g} must divide control_hz {r.control_hz}")
    b = f.world.bounds
    if not (b[0] < b[2] and b[1] < b[3]):
        out.add(pos.value(("world", "bounds")),
                "bounds must be (xmin, ymin, xmax, ymax) with xmin < xmax and ymin < ymax")
        return
    if not _inside(b, f.uav.start[0], f.uav.start[1]):
        out.add(pos.value(("uav", "start")), f"UAV start {f.uav.start[:2]} is outside the "
                f"field bounds {b}")
    for i, u in enumerate(f.ugvs):
        if not _inside(b, u.start[0], u.start[1]):
            out.add(pos.value(("ugvs", i, "start")), f"start of {u.instance!r} "
                    f"{u.start[:2]} is outside the field bounds {b}")
    seen: dict[str, int] = {}
    for i, u in enumerate(f.ugvs):
        if u.instance in seen or u.instance == f.uav.instance:
            out.add(pos.value(("ugvs", i, "instance")), f"instance {u.instance!r} is used twice")
        seen[u.instance] = i
    p = f.mission.path
    pts: list[Sequence[float]]
    if isinstance(p, CirclePath):
        pts = [(p.center[0] + s * p.radius, p.center[1] + t * p.radius)
               for s, t in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    else:
        pts = [p.start, p.end]
        if math.dist(p.start, p.end) == 0:
            out.add(pos.value(("mission", "path", "end")), "straight path has zero length")
    if not all(_inside(b, *q) for q in pts):
        out.add(pos.value(("mission", "path")), f"the mission path leaves the field bounds {b}")
    for i, row in enumerate(f.world.orchard.rows if f.world.orchard else []):
        for key in ("start", "end"):
            if not _inside(b, *getattr(row, key)):
                out.add(pos.value(("world", "orchard", "rows", i, key)),
                        f"tree row {key} {getattr(row, key)} is outside the field bounds {b}")


def _check_team(f: ScenarioFile, system: System, pos: Any, out: Collector) -> None:
    names = system.instances
    if f.uav.instance not in names:
        out.add(pos.value(("uav", "instance")), f"the system has no instance "
                f"{f.uav.instance!r} (instances: {', '.join(names)})")
    ugvs = [n for n in names if n != f.uav.instance]
    given = [u.instance for u in f.ugvs]
    for i, u in enumerate(f.ugvs):
        if u.instance not in names:
            out.add(pos.value(("ugvs", i, "instance")), f"the system has no instance "
                    f"{u.instance!r} (instances: {', '.join(names)})")
    missing = [n for n in ugvs if n not in given]
    if missing:
        out.add(pos.key(("ugvs",)), f"no start pose for instance(s) {', '.join(missing)} of "
                f"the system")
    need = {
        f.uav.instance: {"motors_off", "armed_idle", "hover", "track_vp", "avoid_obstacle"},
    }
    ugv_ctl = {"hold", "track_vp", "avoid_obstacle", "formation"}
    for inst, hy in system.hybrid.items():
        known = need.get(inst, ugv_ctl)
        for state, flow in hy.flows.items():
            if flow.controller not in known:
                out.add(pos.value(("system",)), f"{inst} mode {state} uses controller "
                        f"{flow.controller!r}, which the simulator does not provide "
                        f"(known: {', '.join(sorted(known))})")
    for n in ugvs:
        uh = system.hybrid.get(n)
        if uh is not None and f.comm.formation_range < float(uh.parameters.get("d_max", 0.0)):
            out.add(pos.value(("comm", "formation_range")),
                    f"formation_range {f.comm.formation_range:g} is below d_max "
                    f"{uh.parameters['d_max']:g} of {n}")
            break
    for inst in names:
        if inst not in system.hybrid:
            out.add(pos.value(("system",)), f"instance {inst!r} has no hybrid automaton "
                    "(kind: hybrid_automaton); the simulator needs its flows and guards")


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
    doc = read_yaml(path, out)
    if doc is None:
        out.raise_if_any()
        raise ModelError([Diagnostic(display_path(path), 1, 1, "cannot read the scenario")])
    data = doc.data
    if isinstance(data, dict) and data.get("kind") not in (None, "scenario"):
        out.add(doc.positions.value(("kind",)), f"kind {data.get('kind')!r}: expected "
                "'scenario' (use hshc synth/validate for model files)")
        out.raise_if_any()
    f = validate_document(doc, ScenarioFile, out)
    if f is None:
        out.raise_if_any()
        raise ModelError([Diagnostic(display_path(path), 1, 1, "invalid scenario")])
    _check(f, doc.positions, out)
    out.raise_if_any()
    sys_path = (path.parent / f.system)
    if not sys_path.is_file():
        out.add(doc.positions.value(("system",)), f"system file {f.system!r} not found "
                f"(looked for {display_path(sys_path)})")
        out.raise_if_any()
    params = {**f.parameters, **(parameters or {})}
    system = load_system(sys_path, params or None)
    _check_team(f, system, doc.positions, out)
    out.raise_if_any()
    return Scenario(f, system, path)
