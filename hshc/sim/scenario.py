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
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from hshc.control.registry import CONTROLLERS
from hshc.model import System, load_system
from hshc.model.errors import Collector, did_you_mean, excerpt
from hshc.model.kinds import FileKind, read_kind_file, register
from hshc.model.parse import display_path
from hshc.model.system import inside, project_root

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


class FormationDecl(_Strict):
    """A group's formation: its shape (the spacing comes from the members' models)."""

    shape: Literal["column", "line_abreast"] = Field(
        "column",
        description="'column' (one behind the other along the route) or 'line_abreast' "
        "(side by side, the first member on the left).",
    )


class _MissionBase(_Strict):
    robots: list[str] = Field(
        min_length=1, description="The robots (instances) that fly or drive it."
    )


class SurveyMission(_MissionBase):
    """Survey an area on a lawn-mower route at cruise height, mapping it with the
    downward fan; several robots split the area into strips (one each, in order), and
    each then holds its ``hold`` point (a relay) or its home."""

    kind: Literal["survey"] = Field(description="'survey'.")
    area: Box | None = Field(None, description="(xmin, ymin, xmax, ymax), m; default: the field.")
    spacing: Pos = Field(5.0, description="Distance between survey lines, m.")
    speed: Pos = Field(1.5, description="Target speed along the route, m/s.")
    hold: list[XY] | None = Field(
        None, description="Where each robot holds after its strip (one point per robot)."
    )


class PathMission(_MissionBase):
    """Follow a path in formation: the path is sampled into waypoints (the last is the
    target) and A* plans the group's route through them on the map it holds."""

    kind: Literal["path"] = Field(description="'path'.")
    path: CirclePath | StraightPath = Field(discriminator="kind", description="The path.")
    waypoint_spacing: Pos = Field(1.5, description="Distance between two waypoints, m.")
    speed: Pos = Field(0.35, description="Target speed along the route, m/s.")
    formation: FormationDecl = Field(
        default_factory=lambda: FormationDecl.model_validate({}), description="The formation."
    )


class WaypointsMission(_MissionBase):
    """Visit waypoints in order in formation (the last is the target); A* plans the route."""

    kind: Literal["waypoints"] = Field(description="'waypoints'.")
    points: list[XY] = Field(min_length=1, description="The waypoints (x, y), m, in order.")
    speed: Pos = Field(0.35, description="Target speed along the route, m/s.")
    formation: FormationDecl = Field(
        default_factory=lambda: FormationDecl.model_validate({}), description="The formation."
    )


class HoldMission(_MissionBase):
    """Hold a station: a flying robot climbs to cruise height over ``at`` and stays (a
    relay); a static one stays where it stands."""

    kind: Literal["hold"] = Field(description="'hold'.")
    at: XY | None = Field(None, description="The station (x, y), m; default: the robot's start.")
    speed: Pos = Field(1.5, description="Target speed on the way there, m/s.")


MissionItem = Annotated[
    SurveyMission | PathMission | WaypointsMission | HoldMission, Field(discriminator="kind")
]


class MissionDecl(_Strict):
    """The run's limits, and (with ``uav:`` / ``ugvs:``) the UGVs' path mission."""

    path: CirclePath | StraightPath | None = Field(
        None,
        discriminator="kind",
        description="With ``ugvs:``: the UGVs' path (sampled into waypoints, the last "
        "the target; A* plans the route through them).  With ``robots:`` use ``missions:``.",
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


BodyKind = Literal["quadrotor", "unicycle", "static"]


class RobotDecl(_Strict):
    """One robot: the system instance it executes, its body, where it starts."""

    instance: str = Field(description="Its instance name in the system file.")
    body: BodyKind | None = Field(
        None,
        description="Body kind: 'quadrotor', 'unicycle' or 'static' (a sensor station, a "
        "mast); default: the body the controllers of its model drive.",
    )
    start: Pose = Field(description="Start (x, y, yaw_deg), m and degrees; a UAV's home.")
    vehicle: Literal["agricultural", "crazyflie"] = Field(
        "agricultural", description="Quadrotor preset (quadrotor bodies only)."
    )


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

    known: bool = Field(
        False,
        description="Every robot starts with the obstacles' footprints in its map (a map "
        "given to the team, e.g. a UGV team without a UAV to survey).",
    )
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
    robots: list[RobotDecl] | None = Field(
        None, min_length=1, max_length=500, description="The robots, any number of each kind."
    )
    missions: list[MissionItem] | None = Field(
        None, min_length=1, max_length=500, description="What each robot or group does."
    )
    uav: UAVDecl | None = Field(None, description="Sugar: the one UAV (with ``ugvs:``).")
    ugvs: list[UGVDecl] | None = Field(
        None, min_length=1, description="Sugar: the UGVs, one per UGV instance."
    )
    mission: MissionDecl = Field(
        default_factory=lambda: MissionDecl.model_validate({}),
        description="Run limits (and with ``ugvs:`` the UGVs' path).",
    )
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


Mission = SurveyMission | PathMission | WaypointsMission | HoldMission


@dataclass(frozen=True)
class Team:
    """The robots of a scenario and their missions, as declared (``robots:`` /
    ``missions:``) or desugared from ``uav:`` / ``ugvs:``.

    Attributes
    ----------
    robots : tuple of RobotDecl
        Every robot with a body, in the file's order.
    missions : tuple
        The missions (survey, path, waypoints, hold).
    where : dict
        Robot instance or ``("mission", k)`` -> the key path of its declaration in the
        file (for located errors).
    """

    robots: tuple[RobotDecl, ...]
    missions: tuple[Mission, ...]
    where: dict[Any, tuple]

    def body(self, name: str) -> str:
        """The body kind of robot ``name``.

        Parameters
        ----------
        name : str
        """
        for r in self.robots:
            if r.instance == name:
                return r.body or ""
        raise KeyError(name)

    def mission_of(self, name: str) -> Mission | None:
        """The mission robot ``name`` takes part in (None: it has none).

        Parameters
        ----------
        name : str
        """
        for m in self.missions:
            if name in m.robots:
                return m
        return None

    def names(self, body: str | None = None) -> list[str]:
        """The robots (of one body kind), in the file's order.

        Parameters
        ----------
        body : str, optional
        """
        return [r.instance for r in self.robots if body is None or r.body == body]


def _sugar(f: ScenarioFile) -> Team:
    """``uav:`` / ``ugvs:`` / ``mission.path`` as robots and missions."""
    u, ugvs, path = f.uav, f.ugvs or [], f.mission.path
    if u is None or path is None:  # _check_style refuses such a file first
        raise ValueError("the uav:/ugvs: sugar needs uav:, ugvs: and mission.path")
    robots = [
        RobotDecl(instance=u.instance, body="quadrotor", start=u.start, vehicle=u.vehicle),
        *(RobotDecl(instance=g.instance, body="unicycle", start=g.start) for g in ugvs),
    ]
    where: dict[Any, tuple] = {u.instance: ("uav",)}
    where.update({g.instance: ("ugvs", i) for i, g in enumerate(ugvs)})
    survey = SurveyMission(
        kind="survey",
        robots=[u.instance],
        spacing=u.survey_spacing,
        speed=u.speed,
        hold=None if u.hover is None else [u.hover],
    )
    m = f.mission
    route = PathMission(
        kind="path",
        robots=[g.instance for g in ugvs],
        path=path,
        waypoint_spacing=m.waypoint_spacing,
        speed=m.ugv_speed,
        formation=FormationDecl(shape=m.formation),
    )
    where[("mission", 0)], where[("mission", 1)] = ("uav",), ("mission", "path")
    return Team(tuple(robots), (survey, route), where)


def _team(f: ScenarioFile, system: System | None) -> Team:
    """The scenario's robots and missions; bodies not given are the models' (the body the
    controllers of the instance's hybrid model drive)."""
    if f.robots is None:
        team = _sugar(f)
    else:
        where: dict[Any, tuple] = {r.instance: ("robots", i) for i, r in enumerate(f.robots)}
        where.update({("mission", k): ("missions", k) for k in range(len(f.missions or ()))})
        team = Team(tuple(f.robots), tuple(f.missions or ()), where)
    if system is None:
        return team
    robots = tuple(
        r if r.body is not None else r.model_copy(update={"body": model_body(system, r.instance)})
        for r in team.robots
    )
    return Team(robots, team.missions, team.where)


def model_body(system: System, instance: str) -> str | None:
    """The body kind the controllers of ``instance``'s hybrid model drive (None: no
    model, its modes name no known controller, or controllers of different bodies).

    Parameters
    ----------
    system : System
    instance : str
    """
    hy = system.hybrid.get(instance)
    if hy is None:
        return None
    bodies = {
        CONTROLLERS[st.flow.controller].body
        for st in hy.file.states
        if st.flow is not None and st.flow.controller in CONTROLLERS
    }
    # controllers of different bodies: no body follows (the model check says which mode)
    return bodies.pop() if len(bodies) == 1 else None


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
    team : Team
        The robots and their missions (``robots:`` / ``missions:``, or the ``uav:`` /
        ``ugvs:`` sugar), with the body of every robot resolved.
    """

    file: ScenarioFile
    system: System
    path: Path
    team: Team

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
#: Trees of the orchard and cubes of the world (static bodies; each costs every step).
MAX_TREES, MAX_CUBES = 5_000, 1_000
#: Telemetry rows a run may log (robots x ticks; about 200 bytes each in memory).
MAX_ROWS = 5_000_000
#: Fault onsets a run may draw (every robot a rate fault targets, over max_time).
MAX_ONSETS = 100_000
#: Control rates (Hz) the runtime is sound at: below 20 Hz a robot moves too far between
#: two decisions for the guards' hysteresis (the paper logs at 50 Hz); physics rates up
#: to PHYSICS_MAX, at most PHYSICS_PER_TICK steps per control tick.
CONTROL_HZ = (20, 1000)
PHYSICS_MAX, PHYSICS_PER_TICK = 10_000, 100
#: Radius (m) of each body kind's footprint on the ground: a robot may not start closer
#: than this to an obstacle or than the sum of two to another robot.
FOOTPRINT = {"quadrotor": 0.32, "unicycle": 0.37, "static": 0.15}


def _path_length(p: CirclePath | StraightPath) -> float:
    return (
        2 * math.pi * p.radius * p.turns if isinstance(p, CirclePath) else math.dist(p.start, p.end)
    )


def _sizes(f: ScenarioFile, team: Team, pos: Any, out: Collector) -> bool:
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
    bad |= _counts(f, team, pos, out)
    for k, m in enumerate(team.missions):
        at = team.where[("mission", k)]
        if isinstance(m, SurveyMission):
            area = m.area or b
            lines = (area[3] - area[1]) / m.spacing
            if lines > MAX_SURVEY_LINES:
                key = ("uav", "survey_spacing") if at == ("uav",) else (*at, "spacing")
                out.add(
                    pos.value(key),
                    f"survey_spacing {m.spacing:g} m gives {lines:.3g} survey lines over "
                    f"the field (at most {MAX_SURVEY_LINES:,})",
                )
                bad = True
        elif isinstance(m, PathMission) and _path_length(m.path) / 0.2 > MAX_PATH_POINTS:
            out.add(
                pos.value(at if at == ("mission", "path") else (*at, "path")),
                f"the mission path is {_path_length(m.path):.3g} m long "
                f"(at most {0.2 * MAX_PATH_POINTS:g} m)",
            )
            bad = True
    return bad


def _trees(f: ScenarioFile) -> int:
    o = f.world.orchard
    if o is None:
        return 0
    return sum(int(math.dist(r.start, r.end) / r.spacing + 1e-9) + 1 for r in o.rows)


def _counts(f: ScenarioFile, team: Team, pos: Any, out: Collector) -> bool:
    """Trees, cubes, telemetry rows and fault onsets are bounded; True when one is not."""
    bad = False
    if _trees(f) > MAX_TREES:
        out.add(
            pos.key(("world", "orchard")),
            f"the orchard has {_trees(f):,} trees (at most {MAX_TREES:,}): use a larger spacing",
        )
        bad = True
    if len(f.world.cubes) > MAX_CUBES:
        out.add(
            pos.key(("world", "cubes")), f"{len(f.world.cubes):,} cubes (at most {MAX_CUBES:,})"
        )
        bad = True
    rows = len(team.robots) * f.mission.max_time * f.rates.control_hz
    if rows > MAX_ROWS:
        out.add(
            pos.value(("mission", "max_time"))
            if "max_time" in f.mission.model_fields_set
            else pos.key(("rates",))
            if "rates" in f.model_fields_set
            else (1, 1),
            f"max_time {f.mission.max_time:g} s x {f.rates.control_hz} Hz x "
            f"{len(team.robots)} robots is {rows:.3g} telemetry rows (at most {MAX_ROWS:,})",
        )
        bad = True
    n = len(team.robots)
    for i, fd in enumerate(f.faults):
        hits = n if fd.robot == "all" else 1
        if fd.rate is not None and fd.rate * f.mission.max_time / 60.0 * hits > MAX_ONSETS:
            out.add(
                pos.value(("faults", i, "rate")),
                f"fault {fd.kind!r}: rate {fd.rate:g} per minute over {f.mission.max_time:g} s "
                f"draws about {fd.rate * f.mission.max_time / 60.0 * hits:.3g} onsets "
                f"(at most {MAX_ONSETS:,})",
            )
            bad = True
    return bad


def _check_style(f: ScenarioFile, pos: Any, out: Collector) -> bool:
    """``robots:`` + ``missions:``, or the ``uav:`` + ``ugvs:`` sugar; True when fine."""
    sugar = [k for k in ("uav", "ugvs") if getattr(f, k) is not None]
    if f.robots is not None:
        for k in sugar:
            out.add(pos.key((k,)), f"{k!r} is sugar for 'robots:'; give one or the other")
        if f.missions is None:
            out.add(pos.key(("robots",)), "'robots:' needs 'missions:' (what each robot does)")
        if f.mission.path is not None:
            out.add(
                pos.key(("mission", "path")),
                "with 'robots:' a path is a mission of 'missions:' (kind: path)",
            )
        return not sugar and f.missions is not None and f.mission.path is None
    if f.missions is not None:
        out.add(pos.key(("missions",)), "'missions:' needs 'robots:'")
        return False
    missing = [k for k in ("uav", "ugvs") if getattr(f, k) is None]
    if missing or f.mission.path is None:
        what = ", ".join([*missing, *([] if f.mission.path is not None else ["mission.path"])])
        out.add((1, 1), f"no robots: give 'robots:' and 'missions:' (or {what})")
        return False
    return True


def _check_places(f: ScenarioFile, team: Team, pos: Any, out: Collector) -> None:
    """Starts, paths, waypoints, stations, survey areas and tree rows lie in the field."""
    b = f.world.bounds
    for r in team.robots:
        if not _inside(b, r.start[0], r.start[1]):
            who = "UAV start" if team.where[r.instance] == ("uav",) else f"start of {r.instance!r}"
            out.add(
                pos.value((*team.where[r.instance], "start")),
                f"{who} {r.start[:2]} is outside the field bounds {b}",
            )
    for k, m in enumerate(team.missions):
        at = team.where[("mission", k)]
        pts: list[Sequence[float]] = []
        if isinstance(m, PathMission):
            p = m.path
            if isinstance(p, CirclePath):
                pts = [
                    (p.center[0] + s * p.radius, p.center[1] + t * p.radius)
                    for s, t in ((1, 0), (-1, 0), (0, 1), (0, -1))
                ]
            else:
                pts = [p.start, p.end]
                if math.dist(p.start, p.end) == 0:
                    key = at if at == ("mission", "path") else (*at, "path")
                    out.add(pos.value((*key, "end")), "straight path has zero length")
            if not all(_inside(b, *q) for q in pts):
                key = at if at == ("mission", "path") else (*at, "path")
                out.add(pos.value(key), f"the mission path leaves the field bounds {b}")
        elif isinstance(m, WaypointsMission):
            for j, q in enumerate(m.points):
                if not _inside(b, *q):
                    out.add(pos.value((*at, "points", j)), f"waypoint {q} is outside {b}")
        elif isinstance(m, HoldMission) and m.at is not None and not _inside(b, *m.at):
            out.add(pos.value((*at, "at")), f"station {m.at} is outside the field bounds {b}")
        elif isinstance(m, SurveyMission):
            _check_survey(m, at, b, pos, out)
    for i, row in enumerate(f.world.orchard.rows if f.world.orchard else []):
        for end in ("start", "end"):
            if not _inside(b, *getattr(row, end)):
                out.add(
                    pos.value(("world", "orchard", "rows", i, end)),
                    f"tree row {end} {getattr(row, end)} is outside the field bounds {b}",
                )


def _check_survey(m: SurveyMission, at: tuple, b: Sequence[float], pos: Any, out) -> None:
    a = m.area
    if a is not None and not (a[0] < a[2] and a[1] < a[3] and _inside(b, a[0], a[1])):
        out.add(pos.value((*at, "area")), f"survey area {a} is not a rectangle inside {b}")
    if at == ("uav",):
        key: tuple = ("uav", "hover")
    else:
        key = (*at, "hold")
    if m.hold is not None and len(m.hold) != len(m.robots):
        out.add(
            pos.value(key), f"{len(m.hold)} hold point(s) for {len(m.robots)} surveying robot(s)"
        )
    for j, q in enumerate(m.hold or ()):
        if not _inside(b, *q):
            where = pos.value(key) if at == ("uav",) else pos.value((*key, j))
            out.add(where, f"hold point {q} is outside the field bounds {b}")


def _square_distance(x: float, y: float, cx: float, cy: float, half: float, yaw: float) -> float:
    """Distance from (x, y) to a square of half side ``half`` centred at (cx, cy)."""
    c, s = math.cos(yaw), math.sin(yaw)
    u, v = c * (x - cx) + s * (y - cy), -s * (x - cx) + c * (y - cy)
    return math.hypot(max(abs(u) - half, 0.0), max(abs(v) - half, 0.0))


def _check_clear(f: ScenarioFile, team: Team, pos: Any, out: Collector) -> None:
    """Every cube stands in the field; no robot starts inside a cube, a trunk or another
    robot (its footprint, :data:`FOOTPRINT`, overlapping)."""
    b = f.world.bounds
    for i, c in enumerate(f.world.cubes):
        if not _inside(b, *c.center):
            out.add(pos.value(("world", "cubes", i, "center")), f"cube {c.center} is outside {b}")
    o = f.world.orchard
    trunks = [
        (r.start[0] + (r.end[0] - r.start[0]) * t, r.start[1] + (r.end[1] - r.start[1]) * t)
        for r in (o.rows if o else [])
        for k in range(int(math.dist(r.start, r.end) / r.spacing + 1e-9) + 1)
        for t in [k * r.spacing / math.dist(r.start, r.end) if math.dist(r.start, r.end) else 0.0]
    ]
    tr = o.trunk_radius if o else 0.0
    placed: list[tuple[str, float, float, float]] = []
    for r in team.robots:
        rad, (x, y) = FOOTPRINT.get(r.body or "unicycle", 0.37), r.start[:2]
        at = pos.value((*team.where[r.instance], "start"))
        for c in f.world.cubes:
            yaw = math.radians(c.yaw_deg)
            if _square_distance(x, y, c.center[0], c.center[1], c.size / 2, yaw) < rad:
                out.add(at, f"robot {r.instance!r} starts inside the cube at {c.center}")
        for tx, ty in trunks:
            if math.hypot(x - tx, y - ty) < rad + tr:
                out.add(
                    at, f"robot {r.instance!r} starts inside the tree trunk at ({tx:g}, {ty:g})"
                )
                break
        for name, ox, oy, orad in placed:
            if math.hypot(x - ox, y - oy) < rad + orad:
                out.add(at, f"robot {r.instance!r} starts inside robot {name!r}")
        placed.append((r.instance, x, y, rad))


def _check(f: ScenarioFile, pos: Any, out: Collector) -> Team | None:
    """The checks that need no system: rates, style, sizes, places; the team, or None
    when the file cannot describe one."""
    r = f.rates
    if not CONTROL_HZ[0] <= r.control_hz <= CONTROL_HZ[1]:
        out.add(
            pos.value(("rates", "control_hz")),
            f"control_hz {r.control_hz} is outside {CONTROL_HZ[0]}..{CONTROL_HZ[1]} Hz: below "
            f"{CONTROL_HZ[0]} Hz a robot moves too far between two decisions for its guards",
        )
    if r.physics_hz > PHYSICS_MAX or r.physics_hz > PHYSICS_PER_TICK * r.control_hz:
        out.add(
            pos.value(("rates", "physics_hz")),
            f"physics_hz {r.physics_hz}: at most {PHYSICS_MAX:,} Hz and "
            f"{PHYSICS_PER_TICK} physics steps per control tick",
        )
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
    if not _check_style(f, pos, out):
        return None
    team = _team(f, None)
    b = f.world.bounds
    if not (b[0] < b[2] and b[1] < b[3]):
        out.add(
            pos.value(("world", "bounds")),
            "bounds must be (xmin, ymin, xmax, ymax) with xmin < xmax and ymin < ymax",
        )
        return None
    if _sizes(f, team, pos, out):
        return None
    _check_places(f, team, pos, out)
    seen: set[str] = set()
    for x in team.robots:
        if x.instance in seen:
            out.add(
                pos.value((*team.where[x.instance], "instance")),
                f"instance {x.instance!r} is used twice",
            )
        seen.add(x.instance)
    return team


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


def _check_faults(f: ScenarioFile, bodies: Mapping[str, str], pos: Any, out: Collector) -> None:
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


#: Body kinds each mission kind can be flown or driven by.
MISSION_BODIES: dict[str, frozenset[str]] = {
    "survey": frozenset({"quadrotor"}),
    "path": frozenset({"unicycle"}),
    "waypoints": frozenset({"unicycle"}),
    "hold": frozenset({"quadrotor", "static"}),
}


def _check_robots(team: Team, system: System, names: list[str], pos: Any, out: Collector) -> None:
    """Every robot is an instance with a body its model can drive; every instance has one."""
    given = set(team.names())
    for r in team.robots:
        at = team.where[r.instance]
        if r.instance not in names:
            out.add(
                pos.value((*at, "instance")),
                f"the system has no instance {r.instance!r} (instances: {', '.join(names)})",
            )
            continue
        want = model_body(system, r.instance)
        if r.body is None:
            out.add(
                pos.key(at),
                f"robot {r.instance!r}: its model names no controller of a known body; "
                "give 'body:'",
            )
        elif want is not None and want != r.body:
            out.add(
                pos.value((*at, "body")) if at[0] == "robots" else pos.value((*at, "instance")),
                f"robot {r.instance!r} has a {r.body} body, but its model's controllers "
                f"drive a {want} body",
            )
    missing = [n for n in names if n not in given]
    if missing:
        key = ("ugvs",) if team.where.get(("mission", 1)) == ("mission", "path") else ("robots",)
        out.add(pos.key(key), f"no start pose for instance(s) {', '.join(missing)} of the system")


def _check_missions(team: Team, pos: Any, out: Collector) -> None:
    """Each robot takes part in at most one mission, of a kind its body can do; robots
    that move take part in one."""
    bodies = {r.instance: r.body for r in team.robots}
    taken: dict[str, int] = {}
    for k, m in enumerate(team.missions):
        at = team.where[("mission", k)]
        for j, n in enumerate(m.robots):
            key = (*at, "robots", j) if at[0] == "missions" else at
            if n not in bodies:
                out.add(pos.value(key), f"{m.kind} mission: no robot {n!r}")
                continue
            if n in taken:
                out.add(pos.value(key), f"robot {n!r} already takes part in mission {taken[n]}")
            taken[n] = k
            b = bodies[n]
            if b is not None and b not in MISSION_BODIES[m.kind]:
                out.add(
                    pos.value(key),
                    f"robot {n!r} (a {b} body) cannot fly or drive a {m.kind!r} mission "
                    f"(it needs a {' or '.join(sorted(MISSION_BODIES[m.kind]))} body)",
                )
    for r in team.robots:
        if r.instance not in taken and r.body in ("quadrotor", "unicycle"):
            out.add(pos.key(team.where[r.instance]), f"robot {r.instance!r} has no mission")


def _check_team(f: ScenarioFile, team: Team, system: System, pos: Any, out: Collector) -> None:
    attached = attached_hosts(system)
    names = [n for n in system.instances if n not in attached]
    for n, host in attached.items():
        if host not in names:
            out.add(
                pos.value(("system",)),
                f"instance {n!r} has no flows (a subplant) but "
                f"no robot {host!r} its name starts with to attach to",
            )
    _check_robots(team, system, names, pos, out)
    _check_missions(team, pos, out)
    bodies = {
        r.instance: r.body or ""
        for r in team.robots
        if r.instance in names and model_body(system, r.instance) in (None, r.body)
    }
    _check_faults(f, bodies, pos, out)
    checked: set[Path] = set()
    for inst, body in {**bodies, **{n: "attached" for n in attached}}.items():
        hy = system.hybrid.get(inst)
        if hy is not None and body and hy.path not in checked:
            checked.add(hy.path)
            model_out = Collector(display_path(hy.path))
            check_model_for_body(hy, body, model_out)
            out.diagnostics.extend(model_out.diagnostics)
    for n in (n for n, b in bodies.items() if b == "unicycle"):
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


def load_scenario(
    path: str | Path, parameters: dict[str, Any] | None = None, project: str | Path | None = None
) -> Scenario:
    """Read, validate and check a scenario file and load its team.

    Parameters
    ----------
    path : str or Path
        The scenario file.
    parameters : dict, optional
        Extra system-parameter overrides (win over the file's ``parameters``).
    project : str or Path, optional
        A further project folder the system file may lie in: a campaign's run scenario
        is written into the run's folder, and its system belongs to the project of the
        scenario the campaign named.

    Raises
    ------
    ModelError
        Every problem of the scenario (or of the team files it names) as
        ``path:line:column: message``.
    """
    path = Path(path)
    out = Collector(display_path(path))
    f, doc = read_kind_file(path, "scenario", out, " (use hshc synth/validate for model files)")
    plain = _check(f, doc.positions, out)
    out.raise_if_any()
    sys_path = path.parent / f.system
    # the scenario's project, or the one hshc runs in (a campaign's run folders may lie
    # outside the project whose models they name)
    roots = [project_root(path), project_root(Path.cwd() / "scenario.yaml")]
    if project is not None:
        roots.append(Path(os.path.abspath(project)))
    if not any(inside(sys_path, r) for r in roots):
        out.add(
            doc.positions.value(("system",)),
            f"system file {excerpt(f.system)} leaves the project folder "
            f"{display_path(roots[0])}; it must be inside it or inside the project hshc runs "
            "in (a folder holding .git, pyproject.toml or .hshc-project marks the top of a "
            "project)",
        )
        out.raise_if_any()
    if not sys_path.is_file():
        out.add(
            doc.positions.value(("system",)),
            f"system file {f.system!r} not found (looked for {display_path(sys_path)})",
        )
        out.raise_if_any()
    params = {**f.parameters, **(parameters or {})}
    system = load_system(sys_path, params or None)
    if plain is None:  # _check said why (raise_if_any above)
        out.raise_if_any()
    team = _team(f, system)
    _check_clear(f, team, doc.positions, out)
    _check_team(f, team, system, doc.positions, out)
    out.raise_if_any()
    return Scenario(f, system, path, team)


register(FileKind("scenario", load_scenario, "hshc simulate, campaigns", schema=ScenarioFile))
