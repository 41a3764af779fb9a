"""The simulation loop: one :meth:`Simulation.tick` at ``control_hz`` calls five phases.

1. :func:`sense` -- every body read (as its odometry sees it), the lidars of the robots
   whose active terms need them, the mapping fan of each flying robot on its mission;
   faults act here as filters on what is perceived (:func:`perceived`);
2. :func:`communicate` -- the connectivity graph C of the tick (radio links, packet loss,
   latency, radio faults as cut links), each robot's ``network.connected``, the maps merged
   over its components, a group's route planned once its mission starts; with local
   controllers (:func:`deliver`) the event messages due now arrive over C;
3. :func:`decide` -- the hierarchical runtime (:class:`~hshc.sim.loop.runtime.Runtime`):
   events from guards, requests, enablement by the supervisors, the executive's choice;
4. :func:`actuate` -- each robot's controller runs the terms its events selected; the
   world steps the physics ``physics_hz / control_hz`` times;
5. :func:`record` -- time in mode, telemetry, collisions, distances, formation samples.

Each phase reads typed values (what was perceived, the network view, the events fired)
and the robots' own methods change the robots: no phase assigns an attribute of another
module's object (``tests/test_architecture.py`` checks it).  Physics is stepped by the
world, never by a robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hshc.control import OccupancyGrid
from hshc.sim.loop.distributed import DistributedBank
from hshc.sim.loop.runtime import Firing, HybridRobot, Runtime
from hshc.sim.result import RunLog, Stats
from hshc.sim.robots.agents import SENSING_TERMS, Quadrotor3D, UnicycleTeam, fly
from hshc.sim.robots.fleet import Fleet
from hshc.sim.world.faults import FaultPlan
from hshc.sim.world.network import CommGraph, RobotMaps, footprint_cells
from hshc.sim.world.scene import World
from hshc.sim.world.sensors import (
    DistancePruner,
    DownwardFan,
    Lidar2D,
    contact_pairs,
    obstacle_clusters,
)

__all__ = ["Simulation", "Reading", "Health", "Perception", "NetView"]


@dataclass(frozen=True)
class Reading:
    """One robot's lidar reading: the nearest range (m) and the obstacle points in range
    (None, one point, or a list of points, nearest first)."""

    distance: float
    nearest: Any = None


@dataclass(frozen=True)
class Health:
    """A robot's health in one tick (injected faults, :mod:`hshc.sim.world.faults`)."""

    lidar_ok: bool = True
    link_ok: bool = True
    stuck: bool = False
    drift: tuple[float, float] = (0.0, 0.0)
    wind: tuple[float, float, float] | None = None
    dropout: bool = False
    noise: float = 0.0


NOMINAL = Health()


@dataclass
class Perception:
    """What the robots perceive: each robot's last lidar reading, and the points this
    tick's scans hit (each robot marks them into its own map)."""

    readings: dict[str, Reading]
    hits: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class NetView:
    """The network of one tick: each robot's ``network.connected``, and each group's
    radio links (``links[g][i][j]``: member ``i`` of group ``g`` hears member ``j``)."""

    connected: dict[str, bool]
    links: list[list[list[bool]]]


@dataclass
class Sensors:
    """The sensors of a run and when they are read."""

    lidar: Lidar2D
    fan: DownwardFan
    sense_every: int
    fan_every: int
    noise: float
    rng: np.random.Generator


class Simulation:
    """One run's world, fleet, sensors, network, runtime and log.

    Parameters
    ----------
    scn : Scenario
    world : World
    rt : Runtime
    faults : FaultPlan
    hosts : dict
        Fault subplants -> the robot they are attached to.
    rng : numpy.random.Generator
        The run's sensor-noise stream.
    seed : int
    inject : sequence of (time, robot, local event)
        Events executed bypassing the executive (monitor tests).
    """

    def __init__(self, scn, world: World, rt: Runtime, faults: FaultPlan, hosts, rng, seed, inject):
        f = scn.file
        self.world, self.rt, self.faults = world, rt, faults
        self.dt = 1.0 / f.rates.control_hz
        self.subs = f.rates.physics_hz // f.rates.control_hz
        self.fleet = fleet = Fleet.build(scn, world)
        robot_ids = set(fleet.body_ids()) - {s.body.id for s in fleet.stations}
        self.sensors = Sensors(
            Lidar2D(world.client, f.sensors.lidar_rays, f.sensors.lidar_range, robot_ids),
            DownwardFan(
                world.client, f.sensors.fan_rays, f.sensors.fan_deg, {world.ground}, robot_ids
            ),
            int(round(f.rates.control_hz / f.sensors.rate_hz)),
            int(round(f.rates.control_hz / f.sensors.fan_rate_hz)),
            f.lidar_noise,
            rng,
        )
        names = fleet.names
        self.template = OccupancyGrid.empty(tuple(f.world.bounds), f.map.resolution)
        groups = [g.names for g in fleet.groups] + [[s.name] for s in fleet.stations]
        self.net = CommGraph(names, fleet.hubs, f.comm, self.dt, seed, groups)
        self.maps = RobotMaps(names, self.template)
        self.by_name = {r.name: r for r in rt.robots}
        self.hosts = dict(hosts)
        self.attached = [r.name for r in rt.robots if r.name in hosts]
        self.log = RunLog.start(
            [*names, *self.attached],
            Stats(bodies=fleet.body_ids(), others=set(world.static_ids) | set(fleet.body_ids())),
            every=self.sensors.sense_every,
            footprint=_footprint(self.template, world),
        )
        static = list(world.static_ids)
        #: closest-point queries pruned by the bodies' bounding radii (same distances)
        self.pruner = DistancePruner(world.client, [*fleet.body_ids(), *static], static)
        if f.map.known:  # the team is given the map: every robot holds the obstacles
            for n in names:
                self.maps.mark(n, _known_points(self.template, self.log.footprint, world))
        self.seen = Perception({n: Reading(f.sensors.lidar_range) for n in names})
        self.injections = sorted(inject)
        self.initial = {r.name: r.mode_name for r in rt.robots}
        self.offers = {r.name: faults.mission_time(hosts.get(r.name, r.name)) for r in rt.robots}
        for r in rt.robots:  # the ground station sends every robot its mission at t = 0
            if self.offers[r.name] == 0.0:
                r.mission.offer()

    def tick(self, tick: int) -> list[Firing]:
        """Advance the run by one control period: the five phases (module docstring).

        Parameters
        ----------
        tick : int
            The tick's number (its time is ``tick * dt``).
        """
        t, fleet, rt = tick * self.dt, self.fleet, self.rt
        health = fault_health(t, self.faults, fleet.names, self.by_name, self.offers)
        self.seen = sense(tick, t, fleet, self.sensors, self.by_name, health, self.seen)
        if self.faults or len(fleet.groups) > 1:
            self.seen = perceived(
                tick, fleet, self.sensors, self.by_name, health, self.seen, self.faults
            )
        mark_maps(self.maps, self.seen, health)
        view = communicate(t, fleet, self.net, self.maps, self.by_name, self.faults, self.log)
        deliver(tick, t, rt, self.net)
        fired = decide(t, self.dt, rt, quantities(fleet, self.seen, view, health, self.hosts))
        fired += inject_due(t, rt, self.injections)
        replan = body_requests(rt, self.hosts)
        actuate(
            fleet, self.by_name, self.seen, view, health, self.dt, self.subs, self.world, replan
        )
        record(t, self.dt, fleet, self.by_name, self.log, self.world, tick, fired, self.pruner)
        return fired


def _footprint(template: OccupancyGrid, world: World) -> np.ndarray:
    o = world.obstacles
    cubes = o.cubes[:, :3] if len(o.cubes) else np.empty((0, 3))
    return footprint_cells(template, cubes, o.cube_sizes)


def _known_points(template: OccupancyGrid, footprint, world: World) -> np.ndarray:
    """Cell centres of the cubes' footprints and the trees' trunks (a given map)."""
    org, r = template.origin, template.resolution
    pts = [(org[0] + (i + 0.5) * r, org[1] + (j + 0.5) * r) for i, j in footprint]
    pts += [(float(t[0]), float(t[1])) for t in world.obstacles.trunks]
    return np.array(pts, float).reshape(-1, 2)


# ------------------------------------------------------------------ 0. faults of the tick
def fault_health(
    t: float, faults: FaultPlan, names: Sequence[str], by_name: dict, offers: dict
) -> dict[str, Health]:
    """Reads the fault plan at ``t``; writes the missions a late offer sends now.

    Returns each robot's :class:`Health` (all nominal in a run without faults).

    Parameters
    ----------
    t : float
        Simulated time (s).
    faults : FaultPlan
        The run's faults.
    names : sequence of str
        The robots, in the graph's node order.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    offers : dict
        Robot -> when its mission is offered (None: never).
    """
    if not faults:
        return dict.fromkeys(names, NOMINAL)
    for n, at in offers.items():
        if at is not None and at > 0.0 and at <= t < at + 1e-9 + 0.02:
            by_name[n].mission.offer()
    out = {}
    for n in names:
        gust, noise = faults.window("wind_gust", n, t), faults.window("lidar_noise", n, t)
        out[n] = Health(
            lidar_ok=not faults.active("lidar_failure", n, t),
            link_ok=not faults.active("link_loss", n, t),
            stuck=faults.active("motor_stuck", n, t),
            drift=faults.drift(n, t),
            wind=None
            if gust is None
            else (
                gust.magnitude * math.cos(gust.direction),
                gust.magnitude * math.sin(gust.direction),
                0.0,
            ),
            dropout=faults.active("lidar_dropout", n, t),
            noise=0.0 if noise is None else noise.magnitude,
        )
    return out


# ------------------------------------------------------------------------------ 1. sense
def sense(
    tick: int,
    t: float,
    fleet: Fleet,
    sensors: Sensors,
    by_name: dict[str, HybridRobot],
    health: dict[str, Health],
    before: Perception,
) -> Perception:
    """Reads the bodies (through each odometry's drift), the lidars of robots running a
    sensing term (sensor ticks) and the fans of flying robots on their mission (fan
    ticks); a failed lidar returns nothing.  Returns the new :class:`Perception` (robots
    not scanned keep their last reading).

    Parameters
    ----------
    tick : int
        The tick's number.
    t : float
        Simulated time (s).
    fleet : Fleet
        The run's bodies.
    sensors : Sensors
        The run's lidar, fan, rates and noise.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    health : dict
        Robot -> its :class:`Health` this tick.
    before : Perception
        Last tick's perception.
    """
    for u in fleet.uavs:
        u.read(health[u.name].drift)
    for g in fleet.groups:
        g.read([health[n].drift for n in g.names])
    readings, hits = dict(before.readings), {}
    rng = sensors.lidar.max_range
    if tick % sensors.sense_every == 0:
        for u in fleet.uavs:
            if SENSING_TERMS.intersection(by_name[u.name].terms):
                readings[u.name], hits[u.name] = _scan_uav(u, sensors)
        for g in fleet.groups:
            for k, n in enumerate(g.names):
                if SENSING_TERMS.intersection(by_name[n].terms):
                    readings[n], hits[n] = _scan_ugv(g, k, sensors)
    for n in fleet.ugv_names:
        if not health[n].lidar_ok:  # a failed lidar returns nothing
            readings[n] = Reading(rng)
    if tick % sensors.fan_every == 0:
        for u in fleet.uavs:
            if by_name[u.name].mission.state == "active":
                _fan(u, sensors.fan, hits)
    return Perception(readings, hits)


def _scan_uav(uav: Quadrotor3D, sensors: Sensors) -> tuple[Reading, np.ndarray]:
    lidar = sensors.lidar
    ranges, pts = lidar.scan(
        uav.pos[0], uav.pos[1], uav.pos[2] + 0.1, 0.0, offset=uav.params.arm_length * 1.5
    )
    if sensors.noise:
        ranges = _noisy(ranges, sensors.rng, sensors.noise, lidar.max_range)
    near = [(x, y, uav.pos[2]) for x, y in obstacle_clusters(ranges, pts, lidar.max_range)]
    return Reading(float(ranges.min()), near or None), pts[ranges < lidar.max_range]


def _scan_ugv(team: UnicycleTeam, k: int, sensors: Sensors) -> tuple[Reading, np.ndarray]:
    lidar = sensors.lidar
    x, y, psi = team.pose[k]
    ranges, pts = lidar.scan(x, y, 0.15, psi, offset=0.32)
    if sensors.noise:
        ranges = _noisy(ranges, sensors.rng, sensors.noise, lidar.max_range)
    # every obstacle in range, one point each: u^o sums over them (eq. uo)
    near = obstacle_clusters(ranges, pts, lidar.max_range) or None
    return Reading(float(ranges.min()), near), pts[ranges < lidar.max_range]


def _fan(uav: Quadrotor3D, fan: DownwardFan, hits: dict) -> None:
    heading = (
        math.atan2(uav.vel[1], uav.vel[0]) if math.hypot(uav.vel[0], uav.vel[1]) > 0.2 else 0.0
    )
    occ, _free = fan.scan(uav.pos[0], uav.pos[1], uav.pos[2], heading)
    if len(occ):
        lid = hits.get(uav.name)
        hits[uav.name] = occ if lid is None else np.vstack([lid, occ])


def _noisy(
    ranges: np.ndarray, rng: np.random.Generator, std: float, max_range: float
) -> np.ndarray:
    """Gaussian range noise on the beams that hit something (one draw per beam)."""
    noise = rng.normal(0.0, std, ranges.shape)
    hit = ranges < max_range
    return np.where(hit, np.clip(ranges + noise, 0.0, max_range), ranges)


#: A robot the lidar sees (of another group, or in a run with faults a halted teammate or
#: one nearer than TEAMMATE_NEAR) is a disc of this radius (m) around its centre: its own
#: half diagonal (0.27) and most of the observer's, so the obstacle term (which stops the
#: VP some 0.3 m short of the disc) leaves a gap between the two hulls.
TEAMMATE_RADIUS = 0.45
#: Centre distance (m) below which a moving teammate is an obstacle (with faults): under
#: the formation band (0.9-1.1 m), so a column in formation is not affected.
TEAMMATE_NEAR = 0.8


def perceived(
    tick: int,
    fleet: Fleet,
    sensors: Sensors,
    by_name: dict[str, HybridRobot],
    health: dict[str, Health],
    seen: Perception,
    faults: FaultPlan,
) -> Perception:
    """Reads the fresh scans (sensor ticks) and the robots' health; returns what the
    robots perceive: other robots as discs, then the lidar faults (no returns after a
    failure or in a dropout, extra noise in a burst; a reading not refreshed this tick
    gets neither teammates nor noise).

    Parameters
    ----------
    tick : int
        The tick's number.
    fleet : Fleet
        The run's bodies.
    sensors : Sensors
        The run's lidar, fan, rates and noise.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    health : dict
        Robot -> its :class:`Health` this tick.
    seen : Perception
        This tick's perception.
    faults : FaultPlan
        The run's faults.
    """
    if tick % sensors.sense_every:
        return seen
    readings, rng = dict(seen.readings), sensors.lidar.max_range
    every = [(g, k) for g in fleet.groups for k in range(len(g.names))]
    noise = faults.noise
    for team in fleet.groups:
        halted = [not health[n].lidar_ok or health[n].stuck for n in team.names]
        for k, n in enumerate(team.names):
            h = health[n]
            if not h.lidar_ok or h.dropout:
                readings[n] = Reading(rng)
            elif SENSING_TERMS & set(by_name[n].terms):  # scanned this tick (as sense decides)
                r = _with_robots(readings[n], team, k, every, halted, bool(faults))
                readings[n] = _noise(r, h, noise, rng)
    for u in fleet.uavs:
        h = health[u.name]
        if not h.lidar_ok or h.dropout:
            readings[u.name] = Reading(rng)
        else:
            readings[u.name] = _noise(readings[u.name], h, noise, rng)
    return Perception(readings, seen.hits)


def _with_robots(r: Reading, team, k: int, every: list, halted: list, faults: bool) -> Reading:
    """UGV ``k`` of ``team``'s reading with the other robots in it as discs: every robot
    of another group; a teammate only in a faulty run, when it is halted or near."""
    x, y, _ = team.pose[k]
    for other, j in every:
        hx, hy, _ = other.pose[j]
        c = math.hypot(hx - x, hy - y)
        mine = other is team
        if mine and (j == k or not faults or not (halted[j] or c < TEAMMATE_NEAR)):
            continue
        r = _disc(r, x, y, hx, hy, c)
    return r


def _disc(r: Reading, x, y, hx, hy, c: float) -> Reading:
    """A robot at (hx, hy), ``c`` from the observer at (x, y), as a disc in its reading."""
    d = c - TEAMMATE_RADIUS
    if d >= r.distance:
        return r
    f = TEAMMATE_RADIUS / max(c, 1e-9)  # the nearest point: the disc's edge
    return Reading(max(d, 0.0), (hx + f * (x - hx), hy + f * (y - hy)))


def _noise(r: Reading, h: Health, rng, max_range: float) -> Reading:
    if not h.noise or r.distance >= max_range:
        return r
    d = r.distance + float(rng.normal(0.0, h.noise))
    return Reading(min(max(d, 0.0), max_range), r.nearest)


def mark_maps(maps: RobotMaps, seen: Perception, health: dict[str, Health]) -> None:
    """Reads the tick's hits; writes them into each robot's own map (none from a failed
    lidar or during a dropout).

    Parameters
    ----------
    maps : RobotMaps
        Each robot's occupancy map.
    seen : Perception
        This tick's perception.
    health : dict
        Robot -> its :class:`Health` this tick.
    """
    for name, pts in seen.hits.items():
        h = health[name]
        if h.lidar_ok and not h.dropout:
            maps.mark(name, pts)


# ------------------------------------------------------------------------ 2. communicate
def communicate(
    t: float,
    fleet: Fleet,
    net: CommGraph,
    maps: RobotMaps,
    by_name: dict[str, HybridRobot],
    faults: FaultPlan,
    log: RunLog,
) -> NetView:
    """Reads the robots' positions and the radio faults; builds the graph C of the tick,
    merges the maps over its components, gives each group the map it holds (a group
    replans if it blocks its route) and plans a group's route once one of its members'
    missions has started.  Returns the tick's :class:`NetView`.

    Parameters
    ----------
    t : float
        Simulated time (s).
    fleet : Fleet
        The run's bodies.
    net : CommGraph
        The connectivity graph C.
    maps : RobotMaps
        Each robot's occupancy map.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    faults : FaultPlan
        The run's faults.
    log : RunLog
        The run's log.
    """
    down = radio_down(t, faults, fleet.names) if faults else [False] * len(fleet.names)
    net.update(t, fleet.positions(), down)
    maps.relay(net.components)
    links = []
    for team in fleet.groups:
        links.append(net.adjacency(team.names))
        grid = maps.union(team.names)
        if grid is not team.map:  # the ONE place a group's map changes
            team.set_map(grid)
        states = [by_name[n].mission.state for n in team.names]
        if team.route is None and any(s not in ("received", "none", "offered") for s in states):
            team.plan()
            log.planned(t, grid)
    return NetView({n: net.connected(n) for n in fleet.names}, links)


def radio_down(t: float, faults: FaultPlan, names: Sequence[str]) -> list[bool]:
    """Robots whose radio has no link this tick, in the graph's node order: a dead radio
    or a partition cuts every link of the robot; a packet-loss fault cuts them for a tick
    with its probability (drawn from the faults' own stream).

    Parameters
    ----------
    t : float
        Simulated time (s).
    faults : FaultPlan
        The run's faults.
    names : sequence of str
        The robots, in the graph's node order.
    """

    def down(n: str) -> bool:
        if faults.active("link_loss", n, t) or faults.active("partition", n, t):
            return True
        w = faults.window("packet_loss", n, t)
        return w is not None and float(faults.noise.random()) < w.magnitude

    return [down(n) for n in names]


def deliver(tick: int, t: float, rt: Runtime, net: CommGraph) -> None:
    """Reads the graph C of the tick; a distributed bank (``--supervisors local``,
    :class:`~hshc.sim.loop.distributed.DistributedBank`) delivers the event messages due
    now to the robots the senders reach.  Other banks have no messages.

    Parameters
    ----------
    tick : int
        The tick's number.
    t : float
        Simulated time (s).
    rt : Runtime
        The hierarchical runtime.
    net : CommGraph
        The connectivity graph C.
    """
    if isinstance(rt.bank, DistributedBank):
        rt.bank.deliver(tick, t, net)


# --------------------------------------------------------------------------- 3. decide
def quantities(
    fleet: Fleet,
    seen: Perception,
    view: NetView,
    health: dict[str, Health],
    hosts: dict[str, str] | None = None,
) -> dict[str, dict]:
    """Every robot's measured sources (a fault subplant reads its host's: ``hosts``, from
    :func:`hshc.sim.scenario.attached_hosts`).

    Parameters
    ----------
    fleet : Fleet
        The run's bodies.
    seen : Perception
        This tick's perception.
    view : NetView
        This tick's network.
    health : dict
        Robot -> its :class:`Health` this tick.
    hosts : dict, optional
        Fault subplant -> the robot it is attached to.
    """
    q: dict[str, dict] = {}
    for u in fleet.uavs:
        q[u.name] = u.quantities(seen.readings[u.name], view.connected[u.name], health[u.name])
    for team in fleet.groups:
        for k, n in enumerate(team.names):
            q[n] = team.quantities(k, seen.readings[n], view.connected[n], health[n])
    for s in fleet.stations:
        q[s.name] = s.quantities(None, view.connected[s.name], health[s.name])
    for n, host in (hosts or {}).items():
        q[n] = q[host]
    return q


def decide(t: float, dt: float, rt: Runtime, q: dict[str, dict]) -> list[Firing]:
    """Reads the quantities; the runtime's tick (events from guards, requests,
    enablement, choice) advances plant, supervisors and monitors.  Returns the events.

    Parameters
    ----------
    t : float
        Simulated time (s).
    dt : float
        Control period (s).
    rt : Runtime
        The hierarchical runtime.
    q : dict
        Robot -> its measured quantities.
    """
    return rt.step(t, dt, q)


def inject_due(t: float, rt: Runtime, injections: list) -> list[Firing]:
    """Events due now that bypass the executive (monitor tests); pops them.

    Parameters
    ----------
    t : float
        Simulated time (s).
    rt : Runtime
        The hierarchical runtime.
    injections : list
        (time, robot, event) still to inject, sorted.
    """
    out = []
    while injections and injections[0][0] <= t + 1e-12:
        _, rob, ev = injections.pop(0)
        out.append(rt.inject(t, rob, ev))
    return out


# -------------------------------------------------------------------------- 4. actuate
def body_requests(rt: Runtime, hosts: dict[str, str]) -> set[str]:
    """Reads and clears the body effects the tick's events executed (``route.replan``);
    returns the robots whose body performs one (a subplant's goes to its host).

    Parameters
    ----------
    rt : Runtime
        The hierarchical runtime.
    hosts : dict
        Subplant -> the robot it is attached to.
    """
    out = set()
    for r in rt.robots:
        if r.requests:
            out.add(hosts.get(r.name, r.name))
            r.requests.clear()
    return out


def actuate(
    fleet: Fleet,
    by_name: dict[str, HybridRobot],
    seen: Perception,
    view: NetView,
    health: dict[str, Health],
    dt: float,
    subs: int,
    world: World,
    replan: set[str] | frozenset[str] = frozenset(),
) -> None:
    """Reads each robot's controller and active terms, its reading, links and health;
    each robot's controller runs (a robot in ``replan`` first plans a detour); then the
    world's ``subs`` physics steps.

    Parameters
    ----------
    fleet : Fleet
        The run's bodies.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    seen : Perception
        This tick's perception.
    view : NetView
        This tick's network.
    health : dict
        Robot -> its :class:`Health` this tick.
    dt : float
        Control period (s).
    subs : int
        Physics steps per control tick.
    world : World
        The PyBullet scene.
    replan : set of str, optional
        Robots whose body performs ``route.replan`` this tick (:func:`body_requests`).
    """
    for u in fleet.uavs:
        r = by_name[u.name]
        seen_u = seen.readings[u.name]
        u.control(r.controller, r.terms, dt, seen_u.nearest, seen_u.distance)
    for g, links in zip(fleet.groups, view.links, strict=True):
        rs = [by_name[n] for n in g.names]
        g.control(
            [r.controller for r in rs],
            [r.terms for r in rs],
            dt,
            nearest=[seen.readings[n].nearest for n in g.names],
            lidar_ok=[health[n].lidar_ok for n in g.names],
            stuck=[health[n].stuck for n in g.names],
            links=links,
            replan=[n in replan for n in g.names] if replan else None,
            measured=[seen.readings[n].distance for n in g.names],
        )
    fly(fleet.uavs, subs, world.step, [health[u.name].wind for u in fleet.uavs])


# --------------------------------------------------------------------------- 5. record
def record(
    t: float,
    dt: float,
    fleet: Fleet,
    by_name: dict[str, HybridRobot],
    log: RunLog,
    world: World,
    tick: int,
    fired: list[Firing],
    pruner: DistancePruner,
) -> None:
    """Reads the robots and the events fired; writes the run's log: events, time in
    mode, active terms, telemetry, contacts and distances, formation samples.

    Parameters
    ----------
    t : float
        Simulated time (s).
    dt : float
        Control period (s).
    fleet : Fleet
        The run's bodies.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    log : RunLog
        The run's log.
    world : World
        The PyBullet scene.
    tick : int
        The tick's number.
    fired : list of Firing
        The tick's events.
    pruner : DistancePruner
        The run's pruned closest-point queries.
    """
    log.events(t, fired)
    for n in log.mode_time:
        r = by_name[n]
        log.in_mode(n, r.mode_name, r.terms, dt)
    rows = log.telemetry
    for u in fleet.uavs:
        rows.append((t, u.name, *u.pos, *u.vel, *u.vp, by_name[u.name].mode_name))
    for team in fleet.groups:
        for k, n in enumerate(team.names):
            x, y, _ = team.pose[k]
            vx, vy = team.vp[k]
            rows.append((t, n, x, y, 0.0, *team.vel[k], vx, vy, 0.0, by_name[n].mode_name))
    for s in fleet.stations:
        rows.append((t, s.name, *s.pos, 0.0, 0.0, 0.0, *s.pos, by_name[s.name].mode_name))
    contacts(log.stats, world, fleet, t)
    formation_samples(log.stats, fleet, by_name)
    if tick % log.every == 0:
        distances(log.stats, world, fleet, tick, pruner)
        cross_track(log.stats, fleet, by_name)


def contacts(stats: Stats, world: World, fleet: Fleet, t: float) -> None:
    """Reads the robots' contact points; writes new contacts (collisions) to ``stats``.

    Parameters
    ----------
    stats : Stats
        The run's safety bookkeeping.
    world : World
        The PyBullet scene.
    fleet : Fleet
        The run's bodies.
    t : float
        Simulated time (s).
    """
    now = contact_pairs(world.client, set(stats.bodies), stats.others)
    if now != stats.contacts:
        stats.touching(t, now, dict(zip(fleet.body_ids(), fleet.names, strict=True)))


#: a robot's cross-track error counts from the first time it is this close to its place (m)
ACQUIRED_M = 0.2


def cross_track(stats: Stats, fleet: Fleet, by_name: dict[str, HybridRobot]) -> None:
    """Reads each ground robot's distance from its place across the route; writes it to
    ``stats`` while the robot follows the route outside avoidance (``u_tracking`` without
    ``u_obstacle``, no detour): from the first time it is within :data:`ACQUIRED_M` of
    its place, at the start and again after each avoidance (its way back is part of it).

    Parameters
    ----------
    stats : Stats
        The run's bookkeeping.
    fleet : Fleet
        The run's bodies.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    """
    for team in fleet.groups:
        tracking = [k for k, n in enumerate(team.names) if "u_tracking" in by_name[n].terms]
        errs = dict(zip(tracking, team.cross_tracks(tracking), strict=True))
        for k, n in enumerate(team.names):
            terms = by_name[n].terms
            e = errs.get(k)
            if e is None or "u_obstacle" in terms:  # avoiding (or on a detour): it left
                stats.on_route.discard(n)  # its place, and counts again once back in it
                continue
            if n not in stats.on_route:
                if e > ACQUIRED_M:
                    continue
                stats.on_route.add(n)
            stats.cross_track.setdefault(n, []).append(e)


def formation_samples(stats: Stats, fleet: Fleet, by_name: dict[str, HybridRobot]) -> None:
    """Reads each group's chain pairs; writes their distance while both drive (and while
    both run the formation term) to ``stats``.

    Parameters
    ----------
    stats : Stats
        The run's safety bookkeeping.
    fleet : Fleet
        The run's bodies.
    by_name : dict
        Robot -> its hybrid robot (mode, terms, mission).
    """
    for team in fleet.groups:
        for k in range(len(team.names) - 1):
            a, b = team.pose[k], team.pose[k + 1]
            ta, tb = by_name[team.names[k]].terms, by_name[team.names[k + 1]].terms
            if "u_tracking" in ta and "u_tracking" in tb:
                both = "u_formation" in ta and "u_formation" in tb
                stats.pair(math.hypot(a[0] - b[0], a[1] - b[1]), both)


def distances(stats: Stats, world: World, fleet: Fleet, tick: int, pruner: DistancePruner) -> None:
    """Reads the bodies' closest points; writes the least robot-robot and robot-obstacle
    distances so far to ``stats`` (only bodies that moved can have come closer).

    Parameters
    ----------
    stats : Stats
        The run's safety bookkeeping.
    world : World
        The PyBullet scene.
    fleet : Fleet
        The run's bodies.
    tick : int
        The tick's number.
    pruner : DistancePruner
        Closest-point queries that skip the bodies too far to matter.
    """
    bodies, static = stats.bodies, list(world.static_ids)
    moving = [
        *(tick == 0 or not u.idle for u in fleet.uavs),
        *(tick == 0 or not b._parked for g in fleet.groups for b in g.bodies),
        *(tick == 0 for _s in fleet.stations),
    ]
    # only a distance below the minimum so far matters: querying up to it lets Bullet's
    # broadphase discard every farther pair (same result, a fraction of the cost)
    where = pruner.positions(bodies)  # every query of this tick reads them once
    for i, b in enumerate(bodies):
        if moving[i]:
            stats.closer(ro=pruner.closest(b, static, min(3.0, stats.min_ro), where))
        for j in range(i + 1, len(bodies)):
            if moving[i] or moving[j]:
                stats.closer(rr=pruner.closest(b, [bodies[j]], min(5.0, stats.min_rr), where))


def stalled(t: float, log: RunLog, fleet: Fleet, limit: float) -> bool:
    """No event for ``limit`` s and no robot moving (and, checked by the caller, no fault
    still to start or end): the run cannot progress.

    Parameters
    ----------
    t : float
        Simulated time (s).
    log : RunLog
        The run's log.
    fleet : Fleet
        The run's bodies.
    limit : float
        Seconds.
    """
    if t - log.last_event < limit:
        return False
    if any(math.hypot(*u.vel) > 0.05 for u in fleet.uavs):
        return False
    return not any(math.hypot(v[0], v[1]) > 0.05 for g in fleet.groups for v in g.vel)


def run(sim: Simulation, limit: float, end_hold: float, stall_time: float, hooks) -> int:
    """Tick until the mission completes (plus ``end_hold``), the time ``limit``, or a
    stall with no fault still to come.  Returns the number of ticks run.

    Parameters
    ----------
    sim : Simulation
    limit, end_hold, stall_time : float
        Seconds.
    hooks : callable
        ``hooks(tick, t)`` after every tick (frames, progress, GUI pacing).
    """
    log, tick = sim.log, 0
    for tick in range(int(round(limit / sim.dt))):
        t = tick * sim.dt
        sim.tick(tick)
        hooks(tick, t)
        if log.done_at is None and sim.rt.complete():
            log.end(t, "complete")
        if log.done_at is not None and t - log.done_at >= end_hold:
            break
        if sim.faults and log.done_at is None and not sim.faults.pending(t):
            if stalled(t, log, sim.fleet, stall_time):
                log.end(None, "stalled")
                break
    return tick + 1


Hook = Callable[[int, float], None]
