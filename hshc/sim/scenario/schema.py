"""The ``kind: scenario`` file schema: strict pydantic models, every field described.

What users write: the world, the robots (``robots:``) and what they do (``missions:``),
or the ``uav:`` / ``ugvs:`` sugar, rates, sensors, the radio, the map and faults.  The
checks that need more than one field are in :mod:`.checks`; :mod:`.loader` reads a file.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from hshc.sim.world.faults import FaultDecl

__all__ = ["ScenarioFile", "scenario_schema"]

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
    """Communication (:mod:`hshc.sim.world.network`): the radio links of the connectivity graph C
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
    stop_clearance: Num = Field(
        1.5,
        ge=0,
        description="Where a group stops, each member's place keeps this far from the "
        "centre of every mapped cell, m (0: off).  A UGV resting closer than its model's "
        "free-space threshold (D_o + D_hyst = 1.3 m from the surface in models/ugv.yaml) "
        "stays in Safety and cannot finish; the default adds the look-ahead and half a "
        "cell's diagonal.  When the route's end does not keep it, the group stops further "
        "on (the route extended along its end's tangent, where free) or up to this far "
        "back, whichever is nearer.",
    )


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
        description="Injected faults (hshc.sim.world.faults): times or rates, seeded by the seed.",
    )


def scenario_schema() -> dict[str, Any]:
    """JSON Schema of scenario files (for editors)."""
    return ScenarioFile.model_json_schema()
