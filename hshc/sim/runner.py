"""The simulation loop: physics at ``physics_hz``; sensing, supervision and logging at
``control_hz``.

One control tick (50 Hz by default) runs five steps, one function each:

1. :func:`_sense` -- read every body; every ``control_hz / sensors.rate_hz`` ticks scan
   the lidar of each robot whose active control terms need it, and the UAV's downward
   mapping fan while its own mission is active;
2. :func:`_communicate` -- the connectivity graph C (:class:`hshc.sim.network.CommGraph`:
   radio links within ``comm.range``, packet loss, latency, radio faults) gives every
   robot's ``network.connected`` and neighbour set; each robot's occupancy map (marked
   from its own scans in step 1) is merged over the live links of its component; the
   UGVs' route is planned with A* on the map they hold when their mission starts;
3. :func:`_decide` -- the hierarchical runtime (:class:`hshc.sim.runtime.Runtime`):
   uncontrollable events from guards, the robots' event generators request, the
   supervisors enable, the executive chooses; plant, supervisors and monitors advance;
4. :func:`_actuate` -- each robot's controller runs the control terms its executed
   control events selected (:mod:`hshc.sim.agents`), then ``physics_hz / control_hz``
   physics sub-steps with the UAV's attitude loop;
5. :func:`_record` -- telemetry row per robot, distance and collision bookkeeping.

Which robot is which body comes from the scenario (``uav``, ``ugvs``); which mode runs
which controller and terms, what every guard reads, and what each robot asks for come
from the hybrid models.  The run is deterministic for a given scenario and seed.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hshc.control import OccupancyGrid
from hshc.des import Automaton

from ._pb import pybullet as p
from .agents import SENSING_TERMS, Quadrotor3D, UnicycleTeam
from .errors import SimError
from .faults import FaultPlan
from .generator import PriorityExecutive, RandomExecutive
from .network import CommGraph, RobotMaps, component_count, footprint_cells, network_events
from .runtime import HybridRobot, Runtime, SupervisorBank
from .scenario import Scenario, attached_hosts
from .sensors import DownwardFan, Lidar2D, closest_distance, obstacle_clusters
from .world import Obstacles, World, orchard_obstacles

__all__ = ["RunResult", "simulate", "synthesize_supervisors", "load_supervisors"]


@dataclass
class RunResult:
    """Everything a run produced (outputs are built from it by :mod:`hshc.sim.outputs`)."""

    scenario: str
    robots: list[str]
    kinds: dict[str, str]
    trace: list[tuple[float, str, str, str]]
    telemetry: list[tuple]
    summary: dict
    obstacles: Obstacles
    bounds: tuple[float, float, float, float]
    planned_path: np.ndarray | None
    survey: np.ndarray
    initial_modes: dict[str, str]
    mode_order: dict[str, list[str]]
    frames: list[np.ndarray] = field(default_factory=list)
    map_occupied: np.ndarray | None = None
    firings: list = field(default_factory=list)
    #: robot -> the active control terms at every control tick
    terms: dict[str, list[tuple[str, ...]]] = field(default_factory=dict)
    #: the supervisors the run used (empty with supervision off) and the specifications
    supervisors: list[Automaton] = field(default_factory=list)
    specs: list[Automaton] = field(default_factory=list)
    #: the connectivity graph: (time, edges) at every change of the perceived graph
    comm_log: list = field(default_factory=list)
    #: robot -> its local events that connectivity changes raise (guards on the network)
    network_events: dict[str, list[str]] = field(default_factory=dict)
    #: cells (K, 2) of the cubes' footprints in the map's grid, and the map's geometry
    footprint: np.ndarray | None = None
    map_origin: tuple[float, float] = (0.0, 0.0)
    map_resolution: float = 0.1


def synthesize_supervisors(scn: Scenario) -> list:
    """Run the system's synthesis (modular Algorithm 1 or monolithic) in process.

    Only what execution needs: the supervisors, verified nonconflicting
    (:func:`hshc.synthesis.runnable_supervisors`: identical robots are reduced by
    symmetry, so a 1 UAV + 10 UGV team takes seconds), not the report's cross-checks
    (reduced supervisors, centralized comparison), which ``hshc synth`` computes.  A
    supervisor of a large team computed on the symmetry quotient is an on-line
    supervisor (:class:`hshc.des.symmetry.SymmetricSupervisor`), which the runtime's
    :class:`~hshc.sim.supervision.SupervisorBank` executes like an automaton.

    Parameters
    ----------
    scn : Scenario
        The loaded scenario.
    """
    from hshc.synthesis import runnable_supervisors, synthesize

    res = synthesize(scn.system, reduce=False, centralized=False)
    return list(runnable_supervisors(res))


def load_supervisors(folder: str | Path, scn: Scenario, which: str = "auto") -> list:
    """Load the supervisors ``hshc synth`` wrote into ``folder`` for ``scn``'s team.

    ``which``: ``auto`` (the ``S_*.yaml`` of a modular run, else ``SUPER.yaml``),
    ``full``, ``reduced`` (``S_*.reduced.yaml`` where they exist) or ``monolithic``
    (:func:`hshc.synthesis.io.load_supervisor_folder`).  A modular set must hold the
    supervisor of every specification of the system: a supervisor that ``hshc synth``
    computed on a symmetry quotient (in ``orbits/``) cannot be loaded, and running
    without it would silently drop a specification.

    Parameters
    ----------
    folder : str | Path
        The folder.
    scn : Scenario
        The loaded scenario.
    which : str, optional

    Raises
    ------
    InputError, ModelError
        No supervisor here, one is missing, a file does not load, or it uses events the
        team does not have.
    """
    from hshc.synthesis.io import InputError, load_supervisor_folder

    team = set().union(*(c.event_set for c in scn.system.components))
    sups = load_supervisor_folder(folder, team, which)
    if [a.name for a in sups] == ["SUPER"] or any(
        isinstance(a, Automaton) and a.is_empty for a in sups
    ):
        return sups  # an empty one is the first problem to report (simulate says which)
    want = [
        f"S_{s.name[2:]}" if s.name.startswith("H_") else f"S_{s.name}" for s in scn.system.specs
    ]
    missing = [n for n in want if n not in {a.name for a in sups}]
    if missing:
        where = (
            " (it was computed on the symmetry quotient, in orbits/: run hshc simulate "
            "without --supervisors to synthesize and verify in process)"
            if (Path(folder) / "orbits").is_dir()
            else ""
        )
        raise InputError(
            f"{folder}: no supervisor {', '.join(missing)} of {scn.system.name!r} here{where}"
        )
    return sups


# ----------------------------------------------------------------------------- the run
@dataclass
class _Stats:
    min_rr: float = math.inf
    min_ro: float = math.inf
    collisions: int = 0
    contacts: set = field(default_factory=set)
    bodies: list = field(default_factory=list)
    others: set = field(default_factory=set)
    formation: list = field(default_factory=list)
    driving: list = field(default_factory=list)
    #: (time, body, body) of every new contact (campaigns explain them by their faults)
    contact_log: list = field(default_factory=list)


EXECUTIVE_NAMES = ("priority", "random")


def simulate(
    scn: Scenario,
    *,
    gui: bool = False,
    gif: bool = False,
    seed: int | None = None,
    supervisors: Sequence[Automaton] | None = None,
    max_time: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    inject: Sequence[tuple[float, str, str]] = (),
    supervision: bool = True,
    executive: str = "priority",
    bus: Callable[[SupervisorBank], Any] | None = None,
) -> RunResult:
    """Run a scenario and return its trace, telemetry and summary.

    Parameters
    ----------
    scn : Scenario
        From :func:`hshc.sim.scenario.load_scenario`.
    gui : bool
        Open a PyBullet window (the run stays deterministic).
    gif : bool
        Render offscreen frames (5 per simulated second) for an animation.
    seed : int, optional
        Overrides the scenario's seed (sensor noise, and the random executive).
    supervisors : sequence of Automaton, optional
        Default: synthesized in process from the scenario's system.
    max_time : float, optional
        Stop earlier than ``mission.max_time`` (short test runs).
    progress : callable, optional
        ``progress(sim_time, limit)`` after every simulated second.
    inject : sequence of (time, robot, local event)
        Events executed bypassing the executive (monitor tests).
    supervision : bool
        False runs the plant alone: every controllable event is enabled (an ablation;
        the specification monitor then measures what the supervisors prevent).
    executive : {'priority', 'random'}
        The generator's priority choice, or a seeded uniform choice among every enabled
        controllable event the plant can take (a stress test).
    bus : callable, optional
        ``bus(bank)`` returns the bank the runtime asks instead of its in-process
        :class:`SupervisorBank` (``hshc simulate --bus zenoh``:
        :class:`hshc.deploy.bus.BusBank`); the closed-loop monitor keeps the in-process
        supervisors.

    Raises
    ------
    SimError
        A supervisor is empty (no supervised behaviour exists), or an unknown executive.
    """
    wall0 = _time.perf_counter()
    f = scn.file
    run_seed = f.seed if seed is None else seed
    if executive not in EXECUTIVE_NAMES:
        raise SimError(f"unknown executive {executive!r} (choose: {', '.join(EXECUTIVE_NAMES)})")
    if not supervision:
        sups: list[Automaton] = []
    else:
        sups = list(supervisors) if supervisors is not None else synthesize_supervisors(scn)
    empty = [s.name for s in sups if isinstance(s, Automaton) and s.is_empty]
    if empty:
        raise SimError(
            f"supervisor {empty[0]} is empty: no behaviour of the team satisfies its "
            "specification, so there is nothing to run (see hshc synth's report)"
        )
    system = scn.system
    robots = [
        HybridRobot(n, system.component(n), system.hybrid[n], system.event_map[n])
        for n in system.instances
    ]
    hosts = attached_hosts(system)
    for r in robots:  # a fault subplant has no mission of its own
        if r.name in hosts:
            r.mission.finished_once = True
    specs = [s.automaton.renamed(s.name) for s in system.specs]
    ex = PriorityExecutive() if executive == "priority" else RandomExecutive(run_seed)
    rt = Runtime(robots, sups, specs, ex)
    if bus is not None:  # issue 28: the supervisor process answers over a message bus
        rt.bank = bus(rt.bank)
    bodies = [n for n in system.instances if n not in hosts]
    limit = min(f.mission.max_time, max_time if max_time is not None else math.inf)
    faults = FaultPlan(f.faults, bodies, run_seed, limit)
    obstacles = orchard_obstacles(f)
    world = World(obstacles, f.rates.physics_hz, gui, f.rates.solver_iterations)
    try:
        res = _loop(
            scn,
            world,
            rt,
            obstacles,
            np.random.default_rng(run_seed),
            gif,
            max_time,
            progress,
            inject,
            gui,
            faults,
            hosts,
            run_seed,
        )
    finally:
        world.close()
    wall = _time.perf_counter() - wall0
    res.supervisors, res.specs = list(sups), specs
    res.summary.update(_summary(scn, rt, res, wall, run_seed, supervision, executive))
    res.summary["faults"] = faults.log()
    return res


@dataclass
class _Run:
    """Per-run mutable state of the loop."""

    maps: RobotMaps
    net: CommGraph
    trace: list = field(default_factory=list)
    telemetry: list = field(default_factory=list)
    firings: list = field(default_factory=list)
    terms: dict = field(default_factory=dict)
    mode_time: dict = field(default_factory=dict)
    events_per: dict = field(default_factory=dict)
    stats: _Stats = field(default_factory=_Stats)
    frames: list = field(default_factory=list)
    done_at: float | None = None
    end_reason: str = "max_time"
    last_event: float = 0.0
    #: robot -> the obstacle points its scans of this sensor tick hit
    hits: dict = field(default_factory=dict)
    footprint: np.ndarray | None = None
    #: (time, mapped footprint cells) of the map the UGVs hold when their route is planned
    map_at_start: tuple[float, int] | None = None


def _loop(
    scn,
    world,
    rt: Runtime,
    obstacles,
    rng,
    gif,
    max_time,
    progress,
    inject,
    gui=False,
    faults: FaultPlan | None = None,
    hosts=None,
    run_seed: int = 0,
) -> RunResult:
    f = scn.file
    dt = 1.0 / f.rates.control_hz
    subs = f.rates.physics_hz // f.rates.control_hz
    sense_every = int(round(f.rates.control_hz / f.sensors.rate_hz))
    fan_every = int(round(f.rates.control_hz / f.sensors.fan_rate_hz))
    by_name = {r.name: r for r in rt.robots}
    uav_name = f.uav.instance
    hosts = hosts or {}
    faults = faults if faults is not None else FaultPlan([], [], 0, 0.0)
    ugv_names = [r.name for r in rt.robots if r.name != uav_name and r.name not in hosts]
    attached = [r.name for r in rt.robots if r.name in hosts]
    system = scn.system
    uav = Quadrotor3D(scn, world, uav_name, system.hybrid[uav_name])
    team = UnicycleTeam(scn, world, ugv_names, [system.hybrid[n] for n in ugv_names])
    uav_r, ugv_rs = by_name[uav_name], [by_name[n] for n in ugv_names]
    robot_ids = {uav.body.id, *(b.id for b in team.bodies)}
    lidar = Lidar2D(world.client, f.sensors.lidar_rays, f.sensors.lidar_range, robot_ids)
    fan = DownwardFan(
        world.client, f.sensors.fan_rays, f.sensors.fan_deg, {world.ground}, robot_ids
    )
    names = [uav_name, *ugv_names]
    template = OccupancyGrid.empty(tuple(f.world.bounds), f.map.resolution)
    run = _Run(RobotMaps(names, template), CommGraph(names, uav_name, f.comm, dt, run_seed))
    run.footprint = footprint_cells(
        template,
        obstacles.cubes[:, :3] if len(obstacles.cubes) else np.empty((0, 3)),
        obstacles.cube_sizes,
    )
    everyone = [*names, *attached]
    run.mode_time = {n: {} for n in everyone}
    run.events_per = {n: {} for n in everyone}
    run.terms = {n: [] for n in everyone}
    static = list(world.static_ids)
    limit = min(f.mission.max_time, max_time if max_time is not None else math.inf)
    n_ticks = int(round(limit / dt))
    injections = sorted(inject)
    initial = {r.name: r.mode_name for r in rt.robots}
    offers = {r.name: faults.mission_time(hosts.get(r.name, r.name)) for r in rt.robots}
    for r in rt.robots:  # the ground station sends every robot its mission at t = 0
        if offers[r.name] == 0.0:
            r.mission.offer()
    wall_start = _time.perf_counter()
    tick = 0
    for tick in range(n_ticks):
        t = tick * dt
        if faults:
            _faults_before(t, faults, uav, team, by_name, offers)
        _sense(
            tick % sense_every == 0,
            tick % fan_every == 0,
            uav,
            team,
            lidar,
            fan,
            rng,
            f.lidar_noise,
            uav_r,
            ugv_rs,
            run,
        )
        if faults and tick % sense_every == 0:
            _faults_sensed(t, faults, uav, team, lidar.max_range, ugv_rs)
        if run.hits:
            _map(run, t, faults, uav, team)
        down = _faults_radio(t, faults, uav, team) if faults else [False] * len(names)
        _communicate(t, uav, team, run, down, ugv_rs, scn)
        _decide(t, dt, rt, uav, team, injections, run, attached, by_name)
        _actuate(uav, team, uav_r, ugv_rs, dt, subs, world)
        _record(t, dt, uav, team, uav_r, ugv_rs, run, world, static, tick, sense_every)
        if gif and tick % max(1, f.rates.control_hz // 5) == 0:
            run.frames.append(_frame(world, f.world.bounds))
        if progress is not None and tick % f.rates.control_hz == 0:
            progress(t, limit)
        if gui:  # pace to real time so the window can be watched (results unchanged)
            ahead = (t + dt) - (_time.perf_counter() - wall_start)
            if ahead > 0:
                _time.sleep(ahead)
        if run.done_at is None and rt.complete():
            run.done_at = t
            run.end_reason = "complete"
        if run.done_at is not None and t - run.done_at >= f.mission.end_hold:
            break
        if (
            faults
            and run.done_at is None
            and _stalled(t, run, uav, team, f.mission.stall_time)
            and not faults.pending(t)
        ):
            run.end_reason = "stalled"
            break
    sim_time = (tick + 1) * dt
    return RunResult(
        scenario=f.name,
        robots=everyone,
        kinds={uav_name: "uav", **{n: "ugv" for n in ugv_names}, **{n: "fault" for n in attached}},
        trace=run.trace,
        telemetry=run.telemetry,
        summary={
            "sim_time_s": round(sim_time, 6),
            "_stats": run.stats,
            "_mode_time": run.mode_time,
            "_events_per": run.events_per,
            "_done_at": run.done_at,
            "_band": team.band,
            "_end_reason": run.end_reason,
            "planning": _planning(team),
            "_map": _map_summary(run, names, ugv_names),
        },
        obstacles=obstacles,
        bounds=tuple(f.world.bounds),
        planned_path=team.planned,
        survey=uav.survey,
        initial_modes=initial,
        mode_order={n: list(by_name[n].component.state_names or ()) for n in everyone},
        frames=run.frames,
        map_occupied=run.maps.union(names).occupied.copy(),
        firings=run.firings,
        terms=run.terms,
        comm_log=run.net.log,
        network_events={n: sorted(network_events(system.hybrid[n])) for n in names},
        footprint=run.footprint,
        map_origin=template.origin,
        map_resolution=template.resolution,
    )


def _planning(team: UnicycleTeam) -> dict:
    """summary.json ``planning``: the route A* planned last, how often it replanned."""
    pts = team.planned
    return {
        "formation_shape": team.shape,
        "replans": team.replans,
        "route_points": 0 if pts is None else len(pts),
        "route_length_m": None
        if pts is None
        else round(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()), 4),
    }


def _sense(
    scan: bool,
    scan_fan: bool,
    uav: Quadrotor3D,
    team: UnicycleTeam,
    lidar: Lidar2D,
    fan,
    rng,
    noise: float,
    uav_r: HybridRobot,
    ugv_rs: list[HybridRobot],
    run: _Run,
) -> None:
    """Step 1: bodies; on sensor ticks the lidars of robots running a sensing term; on fan
    ticks the UAV's mapping fan while its own mission is active (hits: ``run.hits``)."""
    uav.read()
    team.read()
    run.hits = {}
    if scan:
        _scan(
            uav,
            team,
            lidar,
            rng,
            noise,
            bool(SENSING_TERMS.intersection(uav_r.terms)),
            [bool(SENSING_TERMS.intersection(r.terms)) for r in ugv_rs],
            run.hits,
        )
    if scan_fan and uav_r.mission.state == "active":
        heading = (
            math.atan2(uav.vel[1], uav.vel[0]) if math.hypot(uav.vel[0], uav.vel[1]) > 0.2 else 0.0
        )
        occ, _free = fan.scan(uav.pos[0], uav.pos[1], uav.pos[2], heading)
        if len(occ):
            lid = run.hits.get(uav.name)
            run.hits[uav.name] = occ if lid is None else np.vstack([lid, occ])


def _map(
    run: _Run, t: float, faults: FaultPlan | None, uav: Quadrotor3D, team: UnicycleTeam
) -> None:
    """Each robot marks its own map with its scans' hits (none from a failed lidar)."""
    for name, pts in run.hits.items():
        ok = uav.lidar_ok if name == uav.name else team.lidar_ok[team.names.index(name)]
        if ok and not (faults and faults.active("lidar_dropout", name, t)):
            run.maps.mark(name, pts)
    run.hits = {}


def _communicate(
    t: float,
    uav: Quadrotor3D,
    team: UnicycleTeam,
    run: _Run,
    down: list[bool],
    ugv_rs: list[HybridRobot],
    scn,
) -> None:
    """Step 2: the connectivity graph C of this tick; each robot's ``network.connected``
    and the UGVs' neighbour sets from it; the maps merged over its components; the
    UGVs' route planned on the map they hold once one of their missions has started."""
    net, maps = run.net, run.maps
    net.update(t, [uav.pos, *((x, y, 0.0) for x, y, _ in team.pose)], down)
    uav.connected = net.connected(uav.name)
    team.connected = [net.connected(n) for n in team.names]
    team.links = net.adjacency(team.names)
    maps.relay(net.components)
    grid = maps.union(team.names)
    if grid is not team.map:  # the ONE place the team's map changes (same object: no change)
        team.set_map(grid)  # replans if the new map blocks the route
    if team.route is None and any(
        r.mission.state != "received" and r.mission.state not in ("none", "offered") for r in ugv_rs
    ):
        team.plan(scn)
        fp = run.footprint
        mapped = 0 if fp is None or not len(fp) else int(grid.occupied[fp[:, 0], fp[:, 1]].sum())
        run.map_at_start = (round(t, 6), mapped)


def _map_summary(run: _Run, names: list[str], ugv_names: list[str]) -> dict:
    """``summary.json``'s ``map``: footprint cells of the cubes mapped when the UGVs'
    route was planned, and at the end by the UGVs and by the whole team."""
    fp = run.footprint if run.footprint is not None else np.empty((0, 2), int)
    n = len(fp)

    def frac(k: int | None) -> float | None:
        return None if k is None or not n else round(k / n, 4)

    def held(who: list[str]) -> int:
        occ = run.maps.union(who).occupied
        return int(occ[fp[:, 0], fp[:, 1]].sum()) if n else 0

    start = run.map_at_start
    return {
        "footprint_cells": n,
        "ugv_start_s": None if start is None else start[0],
        "mapped_cells_at_ugv_start": None if start is None else start[1],
        "mapped_fraction_at_ugv_start": frac(None if start is None else start[1]),
        "mapped_fraction_end_ugvs": frac(held(ugv_names)),
        "mapped_fraction_end_team": frac(held(names)),
        "occupied_cells_end_team": int(run.maps.union(names).occupied.sum()),
    }


def _decide(
    t: float,
    dt: float,
    rt: Runtime,
    uav: Quadrotor3D,
    team: UnicycleTeam,
    injections: list,
    run: _Run,
    attached=(),
    by_name=None,
) -> None:
    """Step 3: the runtime's tick (events from guards, requests, enablement, choice).
    A fault subplant reads the quantities of the robot it is attached to."""
    q = {uav.name: uav.quantities()}
    for k, n in enumerate(team.names):
        q[n] = team.quantities(k)
    for n in attached:
        q[n] = q[n.rsplit("_", 1)[0]]
    fired = rt.step(t, dt, q)
    while injections and injections[0][0] <= t + 1e-12:
        _, rob, ev = injections.pop(0)
        fired.append(rt.inject(t, rob, ev))
    if fired:
        run.last_event = t
    for fz in fired:
        run.trace.append((round(t, 6), fz.robot, fz.mode, fz.event))
        run.firings.append((round(t, 6), fz))
        per = run.events_per[fz.robot]
        per[fz.event] = per.get(fz.event, 0) + 1


def _faults_before(
    t: float, faults: FaultPlan, uav: Quadrotor3D, team: UnicycleTeam, by_name: dict, offers: dict
) -> None:
    """Faults that act before sensing: late missions, stuck wheels, odometry drift, wind,
    and the health flags (lidar.ok, radio.ok) the fault subplants' guards read."""
    for n, at in offers.items():
        if at is not None and at > 0.0 and at <= t < at + 1e-9 + 0.02:
            by_name[n].mission.offer()
    for k, n in enumerate(team.names):
        team.stuck[k] = faults.active("motor_stuck", n, t)
        team.drift[k] = faults.drift(n, t)
        team.lidar_ok[k] = not faults.active("lidar_failure", n, t)
        if not team.lidar_ok[k]:  # a failed lidar returns nothing from its failure on
            team.obstacle_distance[k], team.nearest[k] = team.lidar_range, None
        team.link_ok[k] = not faults.active("link_loss", n, t)
    w = faults.window("wind_gust", uav.name, t)
    uav.wind = (
        None
        if w is None
        else (w.magnitude * math.cos(w.direction), w.magnitude * math.sin(w.direction), 0.0)
    )
    uav.drift = faults.drift(uav.name, t)
    uav.lidar_ok = not faults.active("lidar_failure", uav.name, t)
    uav.link_ok = not faults.active("link_loss", uav.name, t)


#: A teammate the lidar sees (halted, or nearer than TEAMMATE_NEAR) is a disc of this
#: radius (m) around its centre: its own half diagonal (0.32) and most of the observer's,
#: so the obstacle term (which stops the VP some 0.3 m short of the disc) leaves a gap
#: between the two hulls whatever their headings.
TEAMMATE_RADIUS = 0.45
#: Centre distance (m) below which a moving teammate is an obstacle too: under the
#: formation band (0.9-1.1 m; the four cases never come closer than 0.89 m), so a column
#: in formation is not affected.
TEAMMATE_NEAR = 0.8


def _faults_sensed(
    t: float,
    faults: FaultPlan,
    uav: Quadrotor3D,
    team: UnicycleTeam,
    max_range: float,
    ugv_rs: Sequence[HybridRobot] = (),
) -> None:
    """Lidar faults on the fresh scan: no returns (failure, dropout), extra noise (burst).
    A UGV whose lidar is not read this tick (no sensing term runs) keeps its last
    reading: no teammate and no noise is added to a stale value."""
    # team members are left out of the scans (the formation spaces them), except a robot
    # halted by a fault (no lidar, stuck wheels) and one nearer than TEAMMATE_NEAR: these
    # are obstacles to the others' lidars (a stuck UGV, or one catching up after the fault)
    halted = [not team.lidar_ok[k] or team.stuck[k] for k in range(len(team.names))]
    for k, n in enumerate(team.names):
        if not team.lidar_ok[k] or faults.active("lidar_dropout", n, t):
            team.obstacle_distance[k], team.nearest[k] = max_range, None
            continue
        if ugv_rs and not SENSING_TERMS & set(ugv_rs[k].terms):
            continue  # not scanned this tick (as _sense decides)
        x, y, _ = team.pose[k]
        for j, (hx, hy, _) in enumerate(team.pose):
            c = math.hypot(hx - x, hy - y)
            if j == k or not (halted[j] or c < TEAMMATE_NEAR):
                continue
            d = c - TEAMMATE_RADIUS
            if d < team.obstacle_distance[k]:  # the nearest point: the disc's edge
                f = TEAMMATE_RADIUS / max(c, 1e-9)
                team.obstacle_distance[k] = max(d, 0.0)
                team.nearest[k] = (hx + f * (x - hx), hy + f * (y - hy))
        w = faults.window("lidar_noise", n, t)
        if w is not None and team.obstacle_distance[k] < max_range:
            d = team.obstacle_distance[k] + float(faults.noise.normal(0.0, w.magnitude))
            team.obstacle_distance[k] = min(max(d, 0.0), max_range)
    if not uav.lidar_ok or faults.active("lidar_dropout", uav.name, t):
        uav.obstacle_distance, uav.nearest = max_range, None
    else:
        w = faults.window("lidar_noise", uav.name, t)
        if w is not None and uav.obstacle_distance < max_range:
            d = uav.obstacle_distance + float(faults.noise.normal(0.0, w.magnitude))
            uav.obstacle_distance = min(max(d, 0.0), max_range)


def _faults_radio(t: float, faults: FaultPlan, uav: Quadrotor3D, team: UnicycleTeam) -> list[bool]:
    """Radio faults before the graph is built: a dead radio or a partition cuts every
    link of the robot; packet loss cuts them for a tick with the given probability.
    Returns the robots whose radio is down, in the graph's node order (UAV first)."""

    def down(n: str) -> bool:
        if faults.active("link_loss", n, t) or faults.active("partition", n, t):
            return True
        w = faults.window("packet_loss", n, t)
        return w is not None and float(faults.noise.random()) < w.magnitude

    cut = [down(n) for n in team.names]
    return [down(uav.name), *cut]


def _stalled(t: float, run: _Run, uav: Quadrotor3D, team: UnicycleTeam, limit: float) -> bool:
    """No event for ``limit`` s and no robot moving (and, checked by the caller, no fault
    still to start or end): the run cannot progress."""
    if t - run.last_event < limit:
        return False
    moving = math.hypot(*uav.vel) > 0.05 or any(math.hypot(v[0], v[1]) > 0.05 for v in team.vel)
    return not moving


def _actuate(
    uav: Quadrotor3D,
    team: UnicycleTeam,
    uav_r: HybridRobot,
    ugv_rs: list[HybridRobot],
    dt: float,
    subs: int,
    world: World,
) -> None:
    """Step 4: each robot's controller runs its active control terms; physics."""
    uav.control(uav_r.controller, uav_r.terms, dt)
    team.control([r.controller for r in ugv_rs], [r.terms for r in ugv_rs], dt)
    uav.fly(subs, world.step)


def _record(t, dt, uav, team, uav_r, ugv_rs, run: _Run, world, static, tick, every) -> None:
    """Step 5: time in mode, telemetry, collisions, distances, formation samples."""
    for r in (uav_r, *ugv_rs):
        mt = run.mode_time[r.name]
        mt[r.mode_name] = mt.get(r.mode_name, 0.0) + dt
        run.terms[r.name].append(r.terms)
    rows = run.telemetry
    rows.append((t, uav.name, *uav.pos, *uav.vel, *uav.vp, uav_r.mode_name))
    for k, n in enumerate(team.names):
        x, y, _ = team.pose[k]
        vx, vy = team.vp[k]
        rows.append((t, n, x, y, 0.0, *team.vel[k], vx, vy, 0.0, ugv_rs[k].mode_name))
    before = run.stats.contacts
    _bookkeep(run.stats, world, uav, team, ugv_rs, static, tick, every)
    if run.stats.contacts is not before and run.stats.contacts - before:
        _log_contacts(t, run.stats, before, uav, team)


def _log_contacts(t: float, stats: _Stats, before: set, uav, team) -> None:
    """Name the bodies of the tick's new contacts (robots by name, the rest 'obstacle')."""
    names = {
        uav.body.id: uav.name,
        **{b.id: n for b, n in zip(team.bodies, team.names, strict=True)},
    }
    for a, b in sorted(stats.contacts - before):
        stats.contact_log.append((round(t, 6), names.get(a, "obstacle"), names.get(b, "obstacle")))


def _bookkeep(stats: _Stats, world: World, uav, team, ugv_rs, static, tick, every) -> None:
    c = world.client
    if not stats.bodies:
        stats.bodies = [uav.body.id, *(b.id for b in team.bodies)]
        stats.others = set(static) | set(stats.bodies)
    bodies, others = stats.bodies, stats.others
    now = set()
    for b in bodies:
        for cp in p.getContactPoints(b, physicsClientId=c):
            o = cp[2]
            if o in others and o != b:
                now.add((min(b, o), max(b, o)))
    if now != stats.contacts:
        stats.collisions += len(now - stats.contacts)
        stats.contacts = now
    # formation: column pairs while both run the formation term; driving: both drive
    for k in range(len(team.names) - 1):
        a, b = team.pose[k], team.pose[k + 1]
        ta, tb = ugv_rs[k].terms, ugv_rs[k + 1].terms
        if "u_tracking" in ta and "u_tracking" in tb:
            d = math.hypot(a[0] - b[0], a[1] - b[1])
            stats.driving.append(d)
            if "u_formation" in ta and "u_formation" in tb:
                stats.formation.append(d)
    if tick % every:
        return
    # distances only change for bodies that move (parked UGVs, the UAV on the ground)
    moving = [tick == 0 or not uav.idle, *(tick == 0 or not b._parked for b in team.bodies)]
    # only a distance below the minimum so far matters: querying up to it lets Bullet's
    # broadphase discard every farther pair (same result, a fraction of the cost)
    for i, b in enumerate(bodies):
        if moving[i]:
            stats.min_ro = min(stats.min_ro, closest_distance(c, b, static, min(3.0, stats.min_ro)))
        for j in range(i + 1, len(bodies)):
            if moving[i] or moving[j]:
                stats.min_rr = min(
                    stats.min_rr, closest_distance(c, b, [bodies[j]], min(5.0, stats.min_rr))
                )


def _noisy(
    ranges: np.ndarray, rng: np.random.Generator, std: float, max_range: float
) -> np.ndarray:
    """Gaussian range noise on the beams that hit something (one draw per beam)."""
    noise = rng.normal(0.0, std, ranges.shape)
    hit = ranges < max_range
    return np.where(hit, np.clip(ranges + noise, 0.0, max_range), ranges)


def _scan(
    uav: Quadrotor3D,
    team: UnicycleTeam,
    lidar: Lidar2D,
    rng,
    noise: float,
    uav_on: bool,
    ugv_on: list[bool],
    hits: dict,
) -> None:
    if uav_on:
        ranges, pts = lidar.scan(
            uav.pos[0], uav.pos[1], uav.pos[2] + 0.1, 0.0, offset=uav.params.arm_length * 1.5
        )
        if noise:
            ranges = _noisy(ranges, rng, noise, lidar.max_range)
        hits[uav.name] = pts[ranges < lidar.max_range]
        uav.obstacle_distance = float(ranges.min())
        uav.nearest = [
            (x, y, uav.pos[2]) for x, y in obstacle_clusters(ranges, pts, lidar.max_range)
        ] or None
    for i in range(len(team.names)):
        if not ugv_on[i]:
            continue
        x, y, psi = team.pose[i]
        ranges, pts = lidar.scan(x, y, 0.15, psi, offset=0.32)
        if noise:
            ranges = _noisy(ranges, rng, noise, lidar.max_range)
        hits[team.names[i]] = pts[ranges < lidar.max_range]
        team.obstacle_distance[i] = float(ranges.min())
        # every obstacle in range, one point each: u^o sums over them (eq. uo)
        team.nearest[i] = obstacle_clusters(ranges, pts, lidar.max_range) or None


#: animation frame size (pixels); ER_TINY_RENDERER's cost grows with the pixel count
FRAME_W, FRAME_H = 640, 480


def _frame(world: World, bounds) -> np.ndarray:
    x0, y0, x1, y1 = bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    span = max(x1 - x0, y1 - y0)
    # steeper and closer than a bird's-eye oblique: the field fills the frame
    view = p.computeViewMatrix([cx, cy - 0.5 * span, 0.8 * span], [cx, cy, 0], [0, 0, 1])
    proj = p.computeProjectionMatrixFOV(50, 4 / 3, 0.1, 4 * span)
    _w, _h, rgb, _d, _s = p.getCameraImage(
        FRAME_W, FRAME_H, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=world.client
    )
    return np.asarray(rgb, np.uint8).reshape(FRAME_H, FRAME_W, 4)[:, :, :3].copy()


def _stat(xs: list[float], band: tuple[float, float]) -> dict:
    a = np.array(xs)
    if not len(a):
        return {
            "samples": 0,
            "fraction_in_band": None,
            "mean_m": None,
            "std_m": None,
            "min_m": None,
            "max_m": None,
        }
    return {
        "samples": int(len(a)),
        "fraction_in_band": float(np.mean((a >= band[0]) & (a <= band[1]))),
        "mean_m": float(a.mean()),
        "std_m": float(a.std()),
        "min_m": float(a.min()),
        "max_m": float(a.max()),
    }


def _mode_entries(trace, initial: dict[str, str]) -> dict[str, dict[str, int]]:
    """Robot -> mode -> how often the robot entered it (from the trace)."""
    last = dict(initial)
    out: dict[str, dict[str, int]] = {r: {} for r in initial}
    for _, r, s, _e in trace:
        if s != last[r]:
            out[r][s] = out[r].get(s, 0) + 1
        last[r] = s
    return {r: dict(sorted(m.items())) for r, m in out.items()}


def _summary(
    scn, rt: Runtime, res: RunResult, wall: float, seed: int, supervision: bool, executive: str
) -> dict:
    s = res.summary
    stats: _Stats = s.pop("_stats")
    mode_time, events_per = s.pop("_mode_time"), s.pop("_events_per")
    done_at, band = s.pop("_done_at"), s.pop("_band")
    end_reason = s.pop("_end_reason")
    map_summary = s.pop("_map")
    sim_time = s.pop("sim_time_s")
    names = res.robots
    form = _stat(stats.formation, band)
    form["band_m"] = list(band)
    form["all_driving"] = _stat(stats.driving, band)
    spec_log = rt.specs.log
    return {
        "scenario": scn.name,
        "seed": seed,
        "supervision": "on" if supervision else "off",
        "supervisors": [a.name for a in rt.bank.automata],
        "executive": executive,
        "sim_time_s": sim_time,
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(sim_time / wall, 2) if wall > 0 else None,
        "physics_hz": scn.file.rates.physics_hz,
        "control_hz": scn.file.rates.control_hz,
        "mission_complete": done_at is not None,
        "end_reason": end_reason,
        "mission_time_s": None if done_at is None else round(done_at, 6),
        "collisions": int(stats.collisions),
        "collision_log": [{"time": t, "bodies": [a, b]} for t, a, b in stats.contact_log[:200]],
        "monitor_violations": int(rt.monitor.violations),
        "monitor_log": [
            {"time": v.time, "event": v.event, "rejected_by": v.rejected_by}
            for v in rt.monitor.log[:20]
        ],
        "spec_violations": len(spec_log),
        "spec_violation_log": [
            {"time": round(v.time, 6), "spec": v.spec, "robot": v.robot, "event": v.event}
            for v in spec_log[:200]
        ],
        "invariant_violations": len(rt.breaches),
        "invariant_violation_log": [
            {"time": b.time, "robot": b.robot, "mode": b.mode} for b in rt.breaches[:200]
        ],
        "invariant_samples_violated": sum(v[1] for m in rt.invariants.values() for v in m.values()),
        "invariants": {
            n: {
                m: {"samples": v[0], "violated": v[1], "first_violation_s": v[2]}
                for m, v in sorted(rt.invariants[n].items())
            }
            for n in names
        },
        "events_total": len(res.trace),
        "events": {n: dict(sorted(events_per[n].items())) for n in names},
        "mode_entries": _mode_entries(res.trace, res.initial_modes),
        "time_in_mode_s": {
            n: {m: round(v, 6) for m, v in sorted(mode_time[n].items())} for n in names
        },
        "final_modes": {r.name: r.mode_name for r in rt.robots},
        "supervisor_states": rt.bank.state_names(),
        "min_robot_robot_distance_m": None if math.isinf(stats.min_rr) else round(stats.min_rr, 4),
        "min_robot_obstacle_distance_m": None
        if math.isinf(stats.min_ro)
        else round(stats.min_ro, 4),
        "formation": form,
        "map": map_summary,
        "network": _network_summary(scn, res, events_per),
    }


def _network_summary(scn, res: RunResult, events_per: dict) -> dict:
    """``summary.json``'s ``network``: the radio's parameters, how often the graph
    changed, the most components it had, and the events connectivity raised per robot."""
    c = scn.file.comm
    nodes = [n for n in res.robots if res.kinds[n] != "fault"]
    most = max([1, *(component_count(nodes, edges) for _t, edges in res.comm_log)])
    return {
        "range_m": c.range,
        "packet_loss": c.packet_loss,
        "latency_s": c.latency,
        "link_timeout_s": c.link_timeout,
        "graph_changes": len(res.comm_log),
        "max_components": most,
        "events": {
            n: {e: events_per[n].get(e, 0) for e in res.network_events.get(n, [])} for n in nodes
        },
    }
