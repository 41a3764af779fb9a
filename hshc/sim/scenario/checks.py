"""The scenario's cross-field checks, each at the position of the offending value:
rates, sizes a run would derive (bounded), places in the field, physically possible
starts, robots against the system's instances and their models, missions against
bodies, faults, and every hybrid model against what the simulator provides for its body
(:func:`check_model_for_body`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hshc.control.errors import ControlParameterError
from hshc.control.laws import drive_laws, quadrotor_laws
from hshc.control.registry import CONTROLLERS
from hshc.model import System
from hshc.model.errors import Collector, did_you_mean
from hshc.model.parse import display_path
from hshc.sim.robots.signals import SOURCES
from hshc.sim.world.faults import UAV_ONLY, UGV_ONLY

from .schema import (
    CirclePath,
    HoldMission,
    PathMission,
    ScenarioFile,
    StraightPath,
    SurveyMission,
    WaypointsMission,
)
from .team import Team, _team, attached_hosts, model_body

__all__ = ["check_model_for_body", "MISSION_BODIES", "FOOTPRINT"]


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
        if len(vals) == len(c.params):
            _check_laws(
                st.name, st.flow.controller, vals, pos.value(("states", i, "flow", "params")), out
            )
        prev = seen.setdefault(st.flow.controller, vals)
        if prev != vals:
            out.add(
                pos.value(("states", i, "flow", "params")),
                f"mode {st.name!r}: "
                f"parameters of controller {st.flow.controller!r} differ from another "
                "mode's (one controller per body has one set of parameters)",
            )


def _check_laws(mode: str, controller: str, vals: dict[str, float], at, out: Collector) -> None:
    """Build the controller's laws from its parameters as the simulator does
    (:mod:`hshc.control.laws`); a parameter they refuse is an error at ``at``."""
    build = {"drive": lambda v: drive_laws(v, math.inf), "quadrotor": quadrotor_laws}
    if controller not in build:
        return
    try:
        build[controller](vals)  # the scenario's formation range is checked apart
    except ControlParameterError as e:
        out.add(at, f"mode {mode!r}: controller {controller!r}: {e}")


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
