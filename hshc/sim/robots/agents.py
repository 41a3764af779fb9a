"""The robots' bodies with their low-level controllers, driven by the active control terms.

:class:`Quadrotor3D` (a ``quadrotor`` body: the scenario's ``uav``) and :class:`UnicycleTeam`
(``unicycle`` bodies: the scenario's ``ugvs``) turn the controller and the control terms
that the runtime selected (:mod:`hshc.control.registry`) into actuation, using the laws of
:mod:`hshc.control`: the VP law :meth:`hshc.control.SwarmController.step_terms_plain`, the
route target :class:`hshc.control.planning.ScalarPathFollower`, the quadrotor position
loop :meth:`hshc.control.QuadrotorController.desired_force_plain` with the attitude loop of
:class:`hshc.control.quadrotor.AttitudeLoop`, and the look-ahead unicycle tracker
:meth:`hshc.control.UnicycleTracker.command_plain`.  Nothing here knows a mode or an event:
only controllers, terms, and the quantities (``source`` names) the runtime reads.

Per-tick state is kept in plain tuples: numpy on 2- and 3-vectors costs more than the math.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence

import numpy as np

from hshc.control import (
    OccupancyGrid,
    QuadrotorController,
    QuadrotorParams,
)
from hshc.control.laws import drive_laws, quadrotor_laws
from hshc.control.planning import ScalarPathFollower
from hshc.control.registry import REFERENCE_TERMS
from hshc.sim._pb import pybullet as p
from hshc.sim.robots.planning import (
    end_extension,
    mission_waypoints,
    plan_route,
    route_blocked_by,
    stop_keeps_clear,
    survey_path,
)
from hshc.sim.robots.recovery import RouteRecovery, arc_near, arc_near_many
from hshc.sim.world.bodies import AttitudeLoop, DiffDrive, Post, Quadrotor
from hshc.sim.world.scene import World

__all__ = [
    "Quadrotor3D",
    "UnicycleTeam",
    "Station",
    "SENSING_TERMS",
    "controller_params",
    "flight_route",
    "fly",
]

UGV_COLORS = [(0.1, 0.3, 0.9, 1), (0.1, 0.7, 0.8, 1), (0.6, 0.2, 0.8, 1), (0.2, 0.5, 0.2, 1)]

#: A robot's lidar is read while one of these terms runs (it moves, or avoids).
SENSING_TERMS = frozenset({"u_tracking", "u_home", "u_obstacle"})

#: Below this height a quadrotor with no term counts as resting on the ground (rotors idle).
GROUND_H = 0.12
#: A descending quadrotor cuts its rotors at touch-down: below this height.
TOUCH_H = 0.02
#: Below this height a descending quadrotor tilts at most LAND_TILT (rad): a UAV leaning
#: into a gust (11 degrees at 3 N) would touch down on one corner of its frame first, its
#: centre still 4 cm up and briefly at rest -- "on the ground, at rest" for a moment, then
#: falling flat with its motors off (a breach of the idle mode's invariant in the fault
#: campaign).  A nominal descent never tilts this much (the four cases are byte-identical).
LAND_LEVEL_H, LAND_TILT = 0.3, math.radians(4.0)


def controller_params(hybrid, controller: str) -> dict[str, float]:
    """Values of the parameters the modes with ``controller`` give it (they agree: the
    scenario loader checks that).

    Parameters
    ----------
    hybrid
    controller : str
    """
    env = dict(hybrid.parameters)
    for flow in hybrid.flows.values():
        if flow.controller == controller:
            return {
                k: float(v.evaluate(env) if hasattr(v, "evaluate") else v)
                for k, v in flow.params.items()
            }
    return {}


def level_force(f: Sequence[float], tilt: float) -> tuple[float, float, float]:
    """The force ``f`` (NED, thrust up: ``f[2] < 0``) with its horizontal part limited to
    ``tilt`` (rad) from the vertical.

    Parameters
    ----------
    f : sequence of 3 float
        Desired force, N.
    tilt : float
        Largest tilt, rad.

    Examples
    --------
    >>> [round(v, 6) for v in level_force((3.0, 0.0, -10.0), math.radians(45.0))]
    [3.0, 0.0, -10.0]
    >>> [round(v, 6) for v in level_force((3.0, 4.0, -10.0), math.atan(0.1))]
    [0.6, 0.8, -10.0]
    """
    horiz, cap = math.hypot(f[0], f[1]), math.tan(tilt) * -f[2]
    if horiz <= cap:
        return f[0], f[1], f[2]
    return f[0] * cap / horiz, f[1] * cap / horiz, f[2]


def _reference(terms: Sequence[str]) -> str | None:
    for t in REFERENCE_TERMS:
        if t in terms:
            return t
    return None


def flight_route(mission, bounds, cruise: float, home, strip: tuple[int, int]) -> np.ndarray:
    """A flying robot's route (K, 3) at ``cruise`` height: its strip of a ``survey``
    mission's area (strip ``j`` of ``n`` along y), lawn-mower, ending at its hold point
    (default: its home); or straight to a ``hold`` mission's station.

    Parameters
    ----------
    mission : SurveyMission or HoldMission or None
    bounds : sequence of 4 float
        The field (the default survey area).
    cruise : float
        Height (m).
    home : (x, y)
        Where the robot starts.
    strip : (j, n)
        This robot's strip of the survey area, and how many robots share it.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> m = NS(kind="survey", area=None, spacing=2.0, hold=None)
    >>> flight_route(m, (0.0, 0.0, 4.0, 4.0), 3.0, (0.0, 0.0), (1, 2))[:, 1].tolist()
    [0.0, 3.0, 3.0, 0.0]
    """
    j, n = strip
    hx, hy = float(home[0]), float(home[1])
    if mission is None or mission.kind == "hold":
        at = getattr(mission, "at", None) or (hx, hy)
        return np.array([(hx, hy, cruise), (float(at[0]), float(at[1]), cruise)], float)
    x0, y0, x1, y1 = mission.area or bounds
    h = (y1 - y0) / n
    top = y1 if j == n - 1 else y0 + (j + 1) * h  # the last strip ends at the area's edge
    hold = mission.hold[j] if mission.hold is not None else (hx, hy)
    return survey_path((x0, y0 + j * h, x1, top), mission.spacing, cruise, home, hold)


class Quadrotor3D:
    """A quadrotor body (the scenario's ``uav``): its VP, loops, lidar reading, survey route."""

    kind = "quadrotor"

    def __init__(self, scn, world: World, name: str, hybrid, strip: tuple[int, int] = (0, 1)):
        f = scn.file
        robot = next(r for r in scn.team.robots if r.instance == name)
        mission = scn.team.mission_of(name)
        self.name = name
        prm = controller_params(hybrid, "quadrotor")
        self.params = (
            QuadrotorParams.agricultural() if robot.vehicle == "agricultural" else QuadrotorParams()
        )
        x, y, yaw_deg = robot.start
        self.home = (float(x), float(y), 0.0)
        self.yaw = math.radians(yaw_deg)
        self.body = Quadrotor(world.client, self.params, (x, y, 0.0), self.yaw)
        self.att = AttitudeLoop(self.params)
        self.pos_ctl = QuadrotorController(self.params)
        fly = quadrotor_laws(prm)  # the laws hshc validate checks (hshc.control.laws)
        self.cruise, self.laws = fly.cruise_height, fly.laws
        self.speed, self.land_speed = fly.speed, fly.landing_speed
        self.survey = flight_route(mission, f.world.bounds, self.cruise, (x, y), strip)
        self.route = ScalarPathFollower(
            self.survey, mission.speed if mission is not None else 1.5, max_lead=2.0
        )
        self.goal = tuple(float(v) for v in self.survey[-1])
        self.vp: tuple[float, ...] = self.home
        self.vp_vel: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.force = (0.0, 0.0, 0.0)
        #: attitude-loop period in physics steps: about 125 Hz whatever the physics rate
        self.inner_every = max(1, f.rates.physics_hz // 125)
        self.steps = 0
        self.idle = True
        self.pos = self.home
        self.vel = (0.0, 0.0, 0.0)

    def read(self, drift: tuple[float, float] = (0.0, 0.0)) -> None:
        """Read the body's position from PyBullet into :attr:`pos`, as its odometry sees
        it: offset by ``drift`` (an injected odometry fault).

        Parameters
        ----------
        drift : (float, float)
        """
        pos, _orn = p.getBasePositionAndOrientation(self.body.id)
        ox, oy = drift
        self.pos = (pos[0] + ox, pos[1] + oy, pos[2] - self.body.half_height)
        self.vel = p.getBaseVelocity(self.body.id)[0]

    def quantities(self, reading, connected: bool, health) -> dict[str, object]:
        """The measured sources of this body (``body.*``, ``vp.*``, ``lidar``, ...).

        Parameters
        ----------
        reading : Reading
            Its lidar's last reading (after faults).
        connected : bool
            ``network.connected`` of this tick.
        health : Health
            Its health flags this tick.
        """
        (px, py, h), (vx, vy, vz) = self.pos, self.vel
        d, u = self.vp, self.vp_vel
        return {
            "body.x": px,
            "body.y": py,
            "body.z": h,
            "body.vx": vx,
            "body.vy": vy,
            "body.vz": vz,
            "body.yaw": self.yaw,
            "body.speed": math.hypot(vx, vy),
            "body.yaw_rate": 0.0,
            "vp.x": d[0],
            "vp.y": d[1],
            "vp.z": d[2],
            "vp.vx": u[0],
            "vp.vy": u[1],
            "vp.vz": u[2],
            "lidar.min_range": reading.distance,
            "network.connected": connected,
            "mission.goal_distance": math.dist(self.pos, self.goal),
            "lidar.ok": health.lidar_ok,
            "radio.ok": health.link_ok,
        }

    def _rest(self) -> None:
        self.vp = (self.pos[0], self.pos[1], 0.0)
        self.vp_vel = (0.0, 0.0, 0.0)
        self.pos_ctl.reset()
        self.idle = True

    def control(
        self,
        controller: str | None,
        terms: Sequence[str],
        dt: float,
        nearest=None,
        measured: float | None = None,
    ) -> None:
        """DES->CTS: the controller and its active terms set the VP and the desired force.

        Parameters
        ----------
        controller : str | None
        terms : Sequence[str]
        dt : float
            Time step (s).
        nearest : list of points, optional
            The obstacle points the lidar sees in range (for ``u_obstacle``).
        measured : float, optional
            The nearest obstacle distance the lidar measured (the avoidance reflex, when
            ``u_obstacle`` is the only term, acts on it).
        """
        ref = _reference(terms)
        h = self.pos[2]
        if (
            controller != "quadrotor"
            or (ref is None and h <= GROUND_H)
            or (ref == "u_descend" and h <= TOUCH_H)
        ):
            self._rest()
            return
        self.idle = False
        vp = self.vp
        tv: tuple[float, ...] = (0.0, 0.0, 0.0)
        if ref == "u_tracking":
            tgt, tv = self.route.step(dt, vp)
        elif ref == "u_station":
            tgt = self.route.point(self.route.s)[0]
        elif ref == "u_home":
            tgt = (self.home[0], self.home[1], self.cruise)
        elif ref == "u_descend":
            tgt = (vp[0], vp[1], -0.2)
        else:
            tgt = vp
        obs = nearest if "u_obstacle" in terms else None  # every obstacle point in range
        law = self.laws[self.land_speed if ref == "u_descend" else self.speed]
        reflex = [measured] if measured is not None and tuple(terms) == ("u_obstacle",) else None
        new, vel = law.step_terms_plain(
            [vp], [tgt], [tv], [ref is not None], [obs], [], [], dt, None, (), reflex
        )
        self.vp, self.vp_vel = new[0], vel[0]
        vp, u = self.vp, self.vp_vel
        # ENU -> NED is (x, y, z) -> (y, x, -z), its own inverse
        (px, py, pz), (vx, vy, vz) = self.pos, self.vel
        a = self.pos_ctl.desired_force_plain(
            (py, px, -pz), (vy, vx, -vz), (vp[1], vp[0], -vp[2]), (u[1], u[0], -u[2]), dt
        )
        if ref == "u_descend" and h < LAND_LEVEL_H:  # touch down level (a gust drifts it)
            a = level_force(a, LAND_TILT)
        self.force = (a[1], a[0], -a[2])

    def before_step(self, wind: tuple[float, float, float] | None = None) -> None:
        """Before one physics step: the attitude loop every ``inner_every`` steps (rotor
        speeds held in between), then the rotor wrench (and a gust) for the step.

        Parameters
        ----------
        wind : (float, float, float), optional
            A gust's force (N) at the centre of mass (an injected fault).
        """
        k = self.steps
        self.steps = k + 1
        if self.idle:
            return
        body = self.body
        bid, cid = body.id, body.client
        if k % self.inner_every == 0:  # global step count: a regular attitude rate
            orn = p.getBasePositionAndOrientation(bid, physicsClientId=cid)[1]
            ang = p.getBaseVelocity(bid, physicsClientId=cid)[1]
            m = p.getMatrixFromQuaternion(orn)
            body.set_rotor_speeds(self.att.rotor_speeds(m, ang, self.force, self.yaw))
        body.apply()
        if wind is not None:  # a gust: external force at the centre of mass
            at = p.getBasePositionAndOrientation(bid, physicsClientId=cid)[0]
            p.applyExternalForce(bid, -1, wind, at, p.WORLD_FRAME, physicsClientId=cid)


def fly(
    uavs: Sequence[Quadrotor3D],
    subs: int,
    step: Callable[[], None],
    winds: Sequence[tuple[float, float, float] | None] = (),
) -> None:
    """The tick's ``subs`` physics steps of the world, each flying robot's wrench applied
    before every one (Bullet clears external forces after each step).

    Parameters
    ----------
    uavs : sequence of Quadrotor3D
    subs : int
    step : Callable[[], None]
        The world's physics step.
    winds : sequence, optional
        Per flying robot, a gust's force (N) or None.
    """
    gusts = list(winds) or [None] * len(uavs)
    for _ in range(subs):
        for u, w in zip(uavs, gusts, strict=True):
            u.before_step(w)
        step()


class UnicycleTeam:
    """The unicycle bodies (the scenario's ``ugvs``): VPs, trackers, lidar readings, and
    the route A* planned for the team on the map the UGVs hold.

    The UGVs share one target point ``T`` moving along the route; a VP in formation
    tracks ``T`` with the centre of its formation (so ``u^u`` moves the formation, not
    its spacing), and ``u^f`` alone spaces and shapes it (``mission.formation``: a
    column along the route or a line abreast across it); a VP outside the formation
    tracks its own place in it (:meth:`place`).  ``nearest[k]`` holds the
    obstacle points UGV ``k``'s lidar sees in range, one per obstacle (nearest first).
    """

    kind = "unicycle"
    #: the target waits while a tracking VP's reference is this far from its own target (m)
    MAX_GAP = 1.0
    #: ... and while every tracking robot's look-ahead point is this close to its VP (m)
    MAX_LAG = 0.1
    #: control terms whose contribution is dropped (an ablation of the tests: the term
    #: still runs, as the supervisors chose, but adds nothing)
    ablate: frozenset[str] = frozenset()

    def __init__(self, scn, world: World, names: list[str], hybrids: Sequence, color0: int = 0):
        f = scn.file
        self.names = names
        mission = scn.team.mission_of(names[0])
        prm = controller_params(hybrids[0], "drive")
        laws = drive_laws(prm, f.comm.formation_range)
        self.D_f, self.band, self.params = laws.spacing, laws.band, laws.params
        self.tracker, self.formation, self.swarm = laws.tracker, laws.formation, laws.swarm
        starts = {r.instance: r.start for r in scn.team.robots}
        self.bodies = [
            DiffDrive(
                world.client,
                self.params,
                (starts[n][0], starts[n][1], math.radians(starts[n][2])),
                UGV_COLORS[(color0 + k) % len(UGV_COLORS)],
            )
            for k, n in enumerate(names)
        ]
        n = len(names)
        self.pose = [tuple(float(v) for v in b.pose()) for b in self.bodies]
        self.vel = [(0.0, 0.0, 0.0)] * n
        ell = self.tracker.lookahead
        self.vp: list[tuple[float, ...]] = [
            (x + ell * math.cos(psi), y + ell * math.sin(psi)) for x, y, psi in self.pose
        ]
        self.vp_vel: list[tuple[float, ...]] = [(0.0, 0.0)] * n
        self.vw = [(0.0, 0.0)] * n
        #: this tick's inputs (set by :meth:`control` from its arguments): obstacle points
        #: in range, lidars working, wheels stuck, and the radio links between members
        self.nearest: list = [None] * n
        self.lidar_ok = [True] * n
        self.stuck = [False] * n
        #: the wheels were stuck during the last physics steps (what the drive reports)
        self.stalled = [False] * n
        self._init_mission(f, mission, n)
        self._stopped = False
        #: formation graph: UGV k and k+1 (Sec. 2.2's desired distances)
        self.chain = [[abs(i - j) == 1 for j in range(n)] for i in range(n)]
        self.target: tuple[float, ...] = tuple(self.vp[0])
        self._members: list[tuple[int, ...]] = [(k,) for k in range(n)]
        #: per member: it drove in the last control step (a standing UGV, parked or
        #: halted, belongs to no part of the chain that arrives)
        self._driving = [False] * n
        self._centres = self._formation_centres()
        self.tangent: tuple[float, ...] = (1.0, 0.0)
        #: j in N_i of the connectivity graph (hshc.sim.world.network): u^f pulls only over links
        self.links = [[i != j for j in range(n)] for i in range(n)]
        #: progress while avoiding, and detours (``route.*`` sources, ``route.replan``)
        self.recovery = RouteRecovery(n, prm.get("obstacle_range", 1.0), self.MAX_GAP)

    def _init_mission(self, f, mission, n: int) -> None:
        """The group's mission state: its map and route (none yet), speed, shape and
        waypoints, the planner's clearance, and the target's arc on the route."""
        self.map: OccupancyGrid | None = None
        self.route: ScalarPathFollower | None = None
        self.planned: np.ndarray | None = None
        self.speed = mission.speed
        self.shape = mission.formation.shape
        self.waypoints = (
            mission_waypoints(mission.path, mission.waypoint_spacing)
            if mission.kind == "path"
            else np.array(mission.points, float)
        )
        self.reached: tuple[float, ...] = ()
        #: A* keeps this from every mapped cell: the map's inflation, plus half the
        #: width of a line abreast (its outer UGVs are that far beside the route)
        self.inflation = f.map.inflation + (
            (n - 1) * self.D_f / 2 if self.shape == "line_abreast" else 0.0
        )
        self._bounds, self._resolution = tuple(f.world.bounds), f.map.resolution
        #: where the group stops, each place keeps this from every mapped cell (0: off)
        self.stop_clearance = f.map.stop_clearance
        self._stop = 0.0  # the target's arc where it stops (:meth:`_choose_stop`)
        #: False when no stop near the route's end keeps ``stop_clearance``
        self.stop_clear = True
        self.stop_shift = 0.0  # how far (m) the stop moved from the end, on is positive
        self._planned: tuple | None = None  # the route as planned, before any extension
        self.replans = 0
        self.s = 0.0
        self._s0 = 0.0  # arc length driven before the current route (replans)
        #: indices into ``waypoints`` of the current route's waypoints (``reached``'s order)
        self._wp: list[int] = list(range(len(self.waypoints)))

    def read(self, drifts: Sequence[tuple[float, float]] | None = None) -> None:
        """Read every body's pose and velocity from PyBullet, as each odometry sees it
        (offset by its ``drifts[k]``, an injected odometry fault).

        Parameters
        ----------
        drifts : sequence of (float, float), optional
        """
        for k, b in enumerate(self.bodies):
            pos, orn = p.getBasePositionAndOrientation(b.id)
            lin, ang = p.getBaseVelocity(b.id)
            psi = p.getEulerFromQuaternion(orn)[2]
            ox, oy = drifts[k] if drifts is not None else (0.0, 0.0)
            self.pose[k] = (pos[0] + ox, pos[1] + oy, psi)
            self.vel[k] = lin
            self.vw[k] = (lin[0] * math.cos(psi) + lin[1] * math.sin(psi), ang[2])
        if self.route is not None:  # only the mission's goal distance needs them
            self._centres = self._formation_centres()

    def _formation_centres(self) -> list[tuple[float, float]]:
        """Per UGV, the centre of the look-ahead points of the UGVs it is linked to
        through formation neighbours in range (its connected part of the chain)."""
        ell, rng, pose = self.tracker.lookahead, self.swarm.comm_range, self.pose
        q = [(x + ell * math.cos(a), y + ell * math.sin(a)) for x, y, a in pose]
        runs, out = [[0]], []
        for k in range(1, len(pose)):  # the chain's pairs are k - 1, k: parts are runs
            a, b = pose[k - 1], pose[k]
            if math.hypot(a[0] - b[0], a[1] - b[1]) <= rng:
                runs[-1].append(k)
            else:
                runs.append([k])
        self._run_places: list[tuple[float, float]] = []
        self._run_of: list[tuple[int, ...]] = []
        self._ahead = q
        for g in runs:
            c = (sum(q[j][0] for j in g) / len(g), sum(q[j][1] for j in g) / len(g))
            out.extend([c] * len(g))
            ps = [self.place(j) for j in g]
            m = (sum(v[0] for v in ps) / len(g), sum(v[1] for v in ps) / len(g))
            self._run_places.extend([m] * len(g))
            self._run_of.extend([tuple(g)] * len(g))
        return out

    def _arrival(self, k: int, last: float) -> float:
        """How far UGV ``k``'s connected part of the chain is from arriving with the
        target at arc ``last``: its centre's distance to the place of its mean place.  A
        member whose mission finished (parked with a working lidar) counts as arrived:
        the others' offsets from their places, summed over the part and shared by all
        its members.  Measured with the parked UGVs where they stopped, a UGV that
        rejoined its column after the rest had finished could never arrive (nine UGVs
        on case 1 with seed 6: ugv9 in Formation to max_time)."""
        g = self._run_of[k]
        done = [not self._driving[j] and self.lidar_ok[j] for j in g]
        if not any(done) or all(done):
            end = self._at(last, self._run_places[k])
            cx, cy = self._centres[k]
            return math.hypot(cx - end[0], cy - end[1])
        ex = ey = 0.0
        for j, d in zip(g, done, strict=True):
            if not d:
                px, py = self._at(last, self.place(j))
                ex, ey = ex + self._ahead[j][0] - px, ey + self._ahead[j][1] - py
        return math.hypot(ex, ey) / len(g)

    def _grid(self) -> OccupancyGrid:
        return (
            self.map
            if self.map is not None
            else OccupancyGrid.empty(self._bounds, self._resolution)
        )

    def _centre(self) -> tuple[float, float]:
        return (
            sum(v[0] for v in self.vp) / len(self.vp),
            sum(v[1] for v in self.vp) / len(self.vp),
        )

    def _set_route(
        self, start, waypoints: np.ndarray, s0: float, behind: np.ndarray | None = None
    ) -> np.ndarray:
        """Plan from ``start`` through ``waypoints``; the target restarts at the route's
        start, or, with ``behind`` (the driven route's last stretch, ending at
        ``start``), after that stretch, which the new route begins with; ``s0`` is the
        arc length already driven (waypoint bookkeeping)."""
        route = plan_route(self._grid(), start, waypoints, self.inflation)
        pts = route.points
        if behind is not None and len(behind) > 1:
            pts = np.vstack([behind[:-1], route.points])
        self.route = ScalarPathFollower(pts, self.speed)
        self.planned = pts
        self._planned = (self.route, pts)
        self._choose_stop()
        self.reached = tuple(s0 + r for r in route.reached)
        back = self.route.arc[len(pts) - len(route.points)]  # the target's arc on it
        self._s0 = s0 - back
        if s0 == 0.0:  # a new plan from the start: all the mission's waypoints
            self._wp = list(range(len(self.waypoints)))
        self.s = back
        self.target, self.tangent = self.route.point(back)
        self._centres = self._formation_centres()
        self.recovery.route_changed()
        return route.points

    def _choose_stop(self) -> None:
        """Where the group's target stops (:meth:`_last_arc`): where the head's place is
        the route's end (the end itself in a line abreast), unless a member's place there
        lies within ``stop_clearance`` of a mapped cell.  A UGV resting there stays in
        Safety and cannot finish (three UGVs on case 1 with the paper's route: the rear
        place 2 m back, beside a cube, ugv3 in Safety to max_time).  Then the nearest
        stop whose places all keep it: on past the end, the route extended as far as it
        is free (at most the column's length plus the clearance; a closed path again
        from its start, else along the end's tangent), or back along the route by at
        most the clearance (an obstacle at the end); with none, the end (``stop_clear``
        False).  Unbounded, the search stopped three UGVs on case 3 before the first
        cube, 13 m short of the target, and called the mission complete; bounded by the
        column's length, ten UGVs on case 3 (routes 1.5 m clear) stopped 8.7 m short."""
        assert self._planned is not None
        self.route, self.planned = self._planned
        n, route, step = len(self.names), self.route, self._resolution
        head = max(self.place(k)[0] for k in range(n))
        end = self._stop = max(route.length - head, 0.0)
        occ = self._occupied()
        if self.stop_clearance <= 0 or self._keeps_clear(end, occ):
            self.stop_clear, self.stop_shift = True, 0.0
            return
        more = (n - 1) * self.D_f + self.stop_clearance  # the farthest on it moves
        early = np.arange(end, end - self.stop_clearance - 1e-9, -step)[1:]
        back = next((float(a) for a in early if a >= 0 and self._keeps_clear(a, occ)), None)
        ext = end_extension(self._grid().inflate(self.inflation), self._onwards(more), more)
        if len(ext):
            pts = np.vstack([self.planned, ext])
            self.route = ScalarPathFollower(pts, self.speed)
            last = self.route.length - head
            on = (a for a in np.arange(end, last + 1e-9, step)[1:] if self._keeps_clear(a, occ))
            ahead = next(on, None)
            if ahead is not None and (back is None or ahead - end <= end - back):
                self._stop, self.planned, self.stop_clear = float(ahead), pts, True
                self.stop_shift = self._stop - end
                return
            self.route = route
        self._stop, self.stop_clear = (end, False) if back is None else (back, True)
        self.stop_shift = self._stop - end

    def _onwards(self, more: float) -> np.ndarray:
        """Where the route goes on past its end, ``more`` metres: a closed mission path
        (a circle) again from its start, else straight along the end's tangent."""
        route = self.route
        assert route is not None
        end, wp = np.asarray(route.pts[-1], float), self.waypoints
        if len(wp) > 2 and np.allclose(wp[0], wp[-1]) and np.allclose(wp[-1], end):
            return np.vstack([end, wp[1:]])
        tan = np.asarray(route.point(route.length)[1], float)
        return np.vstack([end, end + more * tan])

    def _occupied(self) -> np.ndarray:
        """Centres (M, 2) of the occupied cells of the map the group holds."""
        if self.map is None:
            return np.empty((0, 2))
        return self.map.cell_to_world(np.argwhere(self.map.occupied))

    def _keeps_clear(self, s: float, occ: np.ndarray) -> bool:
        """True when every member's place with the target at arc ``s`` keeps
        ``stop_clearance`` from the cells ``occ``."""
        at = np.array([self._at(s, self.place(k)) for k in range(len(self.names))], float)
        return stop_keeps_clear(at, occ, self.stop_clearance)

    def _behind(self) -> np.ndarray:
        """The route's stretch behind the target that the rearmost place can lie on
        (the column's half length, ``(n - 1) / 2`` steps of ``D_f``), ending at the
        target: a replan keeps it, so that the places behind the target do not all
        fall on the new route's start."""
        route = self.route
        assert route is not None  # called on a replan
        back = (len(self.names) - 1) / 2 * self.D_f
        a = max(self.s - back, 0.0)
        k0 = bisect.bisect_right(route.arc, a)
        k1 = bisect.bisect_left(route.arc, self.s)
        mid = [route.pts[k] for k in range(k0, k1)]
        ends = [route.point(a)[0], *mid, route.point(self.s)[0]]
        kept = [q for i, q in enumerate(ends) if i == 0 or q != ends[i - 1]]
        return np.array(kept, float)

    def plan(self, scn=None) -> np.ndarray:
        """The team's route: A* on the map the UGVs hold (an empty map if they hold
        none) from the team's centre to the mission target through its waypoints.

        Parameters
        ----------
        scn : Scenario, optional
            Unused (the route's inputs are read at construction); kept for callers.
        """
        return self._set_route(self._centre(), self.waypoints, 0.0)

    def set_map(self, grid: OccupancyGrid) -> bool:
        """Hold ``grid`` as the team's map; replan from the current positions when its
        occupancy changed so that the rest of the route is blocked.  True if it
        replanned.

        Occupancy only grows (static scenery), so a route that is still free on the new
        map is still the shortest one on it: replanning only a blocked route is the same
        as replanning on every change.

        Parameters
        ----------
        grid : OccupancyGrid
            The map the UGVs now hold.
        """
        old, self.map = self.map, grid
        if self.route is None:
            return False
        new = grid.occupied if old is None else grid.occupied & ~old.occupied
        if new.any():  # the stop may lie beside what the map now holds
            self._choose_stop()
        here = self._s0 + self.s
        k = max(bisect.bisect_right(self.route.arc, self.s) - 1, 0)
        ahead = np.array([self.target, *self.route.pts[k + 1 :]], float)
        # only new cells can block it (the route was planned free of the old ones)
        if not route_blocked_by(grid, new, ahead, self.inflation):
            return False
        # the current route's waypoints not reached yet, as indices of the mission's
        # (a replan keeps only those, so ``reached`` and ``_wp`` shrink together)
        todo = [self._wp[k] for k, r in enumerate(self.reached) if r > here + 1e-9]
        if not todo:
            return False
        t = np.array([self.target], float)
        if grid.inflate(self.inflation).is_free(t)[0]:  # on from the target: the places
            # behind it stay on the stretch the column is still driving
            self._set_route(self.target, self.waypoints[todo], here, self._behind())
        else:
            self._set_route(self._centre(), self.waypoints[todo], here)
        self._wp = todo
        self.replans += 1
        return True

    def quantities(self, k: int, reading, connected: bool, health) -> dict[str, object]:
        """The measured sources of UGV ``k``.  ``mission.goal_distance`` is the common
        target's remaining arc (to where it stops, :meth:`_last_arc`: the column's head
        place at the mission target) plus the distance from the centre of the look-ahead
        points of UGV ``k`` and the UGVs it is linked to through formation neighbours in
        range to the mean of their places there: the formation, not one UGV, arrives,
        and a part of the group (or one UGV) left behind arrives at its own places; a
        member whose mission finished counts as arrived (:meth:`_arrival`).

        Parameters
        ----------
        k : int
            Index of the UGV in the team.
        reading : Reading
            Its lidar's last reading (after faults).
        connected : bool
            Its ``network.connected`` of this tick.
        health : Health
            Its health flags this tick.
        """
        x, y, psi = self.pose[k]
        goal = 1e9
        if self.route is not None:
            last = self._last_arc()
            rest = max(last - self.s, 0.0)
            goal = rest + self._arrival(k, last)
        vp, u, vw = self.vp[k], self.vp_vel[k], self.vw[k]
        vx, vy, _ = self.vel[k]
        return {
            "body.x": x,
            "body.y": y,
            "body.vx": vx,
            "body.vy": vy,
            "body.yaw": psi,
            "body.speed": vw[0],
            "body.yaw_rate": vw[1],
            "vp.x": vp[0],
            "vp.y": vp[1],
            "vp.vx": u[0],
            "vp.vy": u[1],
            "lidar.min_range": reading.distance,
            "network.connected": connected,
            "mission.goal_distance": goal,
            "lidar.ok": health.lidar_ok,
            "radio.ok": health.link_ok,
            "drive.ok": not self.stalled[k],
            "route.avoiding": self.recovery.avoiding[k],
            "route.progress_age": self.recovery.age(k),
            "route.detour": self.recovery.paths[k] is not None,
        }

    def cross_track(self, k: int) -> float | None:
        """UGV ``k``'s distance (m) from its place across the route: the route itself in
        a column, ``D_f`` steps beside it in a line abreast (the first member on the
        left); None without a route or on a detour.

        Parameters
        ----------
        k : int
            Index of the UGV in the team.
        """
        return self.cross_tracks([k])[0]

    def cross_tracks(self, ks: Sequence[int]) -> list[float | None]:
        """:meth:`cross_track` of each member ``ks`` (one search of the route for all).

        Parameters
        ----------
        ks : sequence of int
            Indices of UGVs in the team.
        """
        route = self.route
        on = [k for k in ks if route is not None and self.recovery.paths[k] is None]
        out: dict[int, float] = {}
        if route is not None and on:
            xy = [(self.pose[k][0], self.pose[k][1]) for k in on]
            for k, (x, y), a in zip(on, xy, arc_near_many(route, xy, self.s), strict=True):
                (qx, qy), (tx, ty) = route.point(a)
                left = tx * (y - qy) - ty * (x - qx)
                out[k] = abs(left - self.place(k)[1])
        return [out.get(k) for k in ks]

    def _route_targets(self, tracking: list[bool], refs: list, dt: float) -> tuple[list, list]:
        """Each VP's target and its velocity: the group's target ``T``, offset to the
        place of what the VP tracks (:meth:`place`; a formation's centre tracks the mean
        place of its members, which is ``T`` itself for a formation of the whole group;
        a VP outside a formation, navigating alone or avoiding, tracks its own place,
        not ``T``: the rear of a long column would otherwise be pulled forward into the
        UGVs ahead of it while ``T`` waits for it).  ``T`` advances only while every tracking VP's
        reference keeps up with its target (within ``MAX_GAP``) and every tracking robot
        keeps up with its VP (look-ahead point within ``MAX_LAG``)."""
        n = len(self.names)
        if self.route is None or not any(tracking):
            return list(self.vp), [(0.0, 0.0)] * n
        offs = [self._offset(k) for k in range(n)]
        s, route = self.s, self.route
        gap = max(math.dist(self._at(s, offs[k]), refs[k]) for k in range(n) if tracking[k])
        ell = self.tracker.lookahead
        lag = max(
            math.hypot(x + ell * math.cos(q) - self.vp[k][0], y + ell * math.sin(q) - self.vp[k][1])
            for k, (x, y, q) in enumerate(self.pose)
            if tracking[k]
        )
        ok = gap < self.MAX_GAP and lag < self.MAX_LAG
        if ok:
            self.s = min(self.s + self.speed * dt, self._last_arc())
        self.target, tan = route.point(self.s)
        if any(tan):
            self.tangent = tan
        going = ok and self.s < self._last_arc()
        targets, tvel = [], []
        for k in range(n):
            if offs[k] == (0.0, 0.0):
                pt, tk = self.target, tan
            else:
                pt, tk = self._at(self.s, offs[k], with_tangent=True)
            targets.append(pt)
            tvel.append((self.speed * tk[0], self.speed * tk[1]) if going else (0.0, 0.0))
        return targets, tvel

    def _last_arc(self) -> float:
        """Where the group's target stops (:meth:`_choose_stop`): ``D_f (n - 1) / 2``
        before the route's end in a column, so that the head's place is the end and
        every other place lies behind it on the route (the end itself in a line abreast),
        unless a place there lies too near a mapped obstacle.  The target used to go on
        to the end: the places ahead of it were clipped there, the front half of a long
        column gathered around one point, and a UGV left behind beside a cube had its
        place taken (ten UGVs on case 1, seeds 3 to 5: max_time, one UGV avoiding a cube)."""
        return self._stop

    def place(self, k: int) -> tuple[float, float]:
        """Member ``k``'s place in the group relative to ``T``: ``(along, left)`` in
        metres, ``D_f`` apart in the group's order (a column along the route, the first
        member ahead; a line abreast across it, the first member on the left); the
        places' mean is ``T``.

        Parameters
        ----------
        k : int
            Index of the UGV in the group.
        """
        rank = (len(self.names) - 1) / 2 - k
        if self.shape == "line_abreast":  # (the offset cross_track measures too)
            return (0.0, rank * self.D_f)
        return (rank * self.D_f, 0.0)

    def _offset(self, k: int) -> tuple[float, float]:
        """The place of VP ``k``'s reference: the mean place of its formation's members
        (its own outside a formation; (0, 0), ``T``, for the whole group)."""
        g = self._members[k]
        if len(g) == len(self.names):
            return (0.0, 0.0)
        ps = [self.place(j) for j in g]
        return (sum(q[0] for q in ps) / len(g), sum(q[1] for q in ps) / len(g))

    def _at(self, s: float, off: tuple[float, float], with_tangent: bool = False):
        """The point ``off`` = (along, left) from arc ``s`` of the route, along it and
        then across its tangent at ``s`` (clipped to the route's ends), and with
        ``with_tangent`` the route's tangent there."""
        route = self.route
        assert route is not None  # called only with a route
        (qx, qy), t = route.point(s + off[0])
        if off[1]:
            (_, _), t0 = route.point(s)
            qx, qy = qx - t0[1] * off[1], qy + t0[0] * off[1]
        return ((qx, qy), t) if with_tangent else (qx, qy)

    def _own_tangents(self, tvel: list, detour: list[bool]) -> None:
        """The target's velocity feeds each VP forward along the route's tangent at the
        VP's own place, not at the target: a column's leader on a bend, ahead of the
        target, would otherwise be pushed off the route to the outside."""
        route = self.route
        if route is None or self.shape != "column":
            return
        ks = [k for k, v in enumerate(tvel) if not detour[k] and any(v)]
        for k, a in zip(ks, arc_near_many(route, [self.vp[k] for k in ks], self.s), strict=True):
            _, t = route.point(a)
            if any(t):
                tvel[k] = (self.speed * t[0], self.speed * t[1])

    def _replan(self, replan: Sequence[bool]) -> None:
        """Plan the detour of every member that executed ``route.replan``."""
        for k, r in enumerate(replan):
            if r:
                self.recovery.plan(
                    k, self.route, self.s, self._grid(), self.pose[k], self.nearest[k], self.speed
                )

    def _detour_targets(self, refs: list, targets: list, tvel: list, dt: float) -> None:
        """A detouring member tracks its detour's own target with its VP; one back on the
        route moves the shared target on to where it rejoined."""
        for k, f in enumerate(self.recovery.paths):
            if f is None:
                continue
            st = self.recovery.step(k, self.vp[k], dt)
            if st is None:  # rejoined: the others follow from there (the target waits)
                if self.route is not None:
                    self.s = min(max(self.s, self.recovery.rejoin[k]), self._last_arc())
                continue
            targets[k], tvel[k] = st
            refs[k] = self.vp[k]

    def _edges(self, moving: list[bool], forming: list[bool]) -> tuple[list, list]:
        """u^f pairs: the chain pairs of UGVs running u_formation with a UGV that drives;
        every other close pair of a moving UGV keeps only the repulsive
        (collision-avoiding) part: d < D_f.  A teammate that stands (parked: its mission
        finished, or halted) is no formation partner: it holds no place and its VP does
        not move, so a formation centre with it could not reach the target (a UGV that
        rejoined its column after the others had finished stayed in Formation)."""
        n, vp, rng = len(self.names), self.vp, self.swarm.comm_range
        form, edges = [], []
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                d = math.dist(vp[i], vp[j])
                if d > rng:
                    continue
                if forming[i] and moving[j] and self.chain[i][j] and self.links[i][j]:
                    form.append((i, j))
                    edges.append((i, j))
                elif moving[i] and d < self.D_f:
                    edges.append((i, j))
        return edges, form

    def _refs(self, form: list) -> list:
        """Each VP's tracked point: the centre of its formation (the VPs its formation
        pairs connect it to), or the VP itself outside a formation.  Deviation from the
        paper's ``e = T - d_i``: with one common target it would set the spacing itself
        (docs/control.md, "Tracking term")."""
        n, vp = len(self.names), self.vp
        linked = {min(i, j) for i, j in form}  # formation pairs are chain pairs k, k + 1
        forming = {i for i, _ in form}
        runs = [[0]]
        for k in range(1, n):  # a formation is a run of the chain
            if k - 1 in linked:
                runs[-1].append(k)
            else:
                runs.append([k])
        members: list[tuple[int, ...]] = [(k,) for k in range(n)]
        out = list(vp)
        for g in runs:
            c = (sum(vp[j][0] for j in g) / len(g), sum(vp[j][1] for j in g) / len(g))
            for j in g:
                if j in forming:
                    members[j], out[j] = tuple(g), c
        if members != self._members:  # a new reference: its PID integral restarts
            self.swarm.reset_integral([i for i in range(n) if members[i] != self._members[i]])
            self._members = members
        return out

    def _bearings(self, form: list) -> list:
        """The shape of the formation: for each formation pair ``(i, j)`` the wanted
        direction of ``d_i - d_j``, the lower index ahead or on the left -- across the
        route's tangent at the target to the left (line abreast), or, in a column, along
        the chord between the pair's two places on the route (``D_f / 2`` before and
        after its midpoint's arc length: the target's, offset by the pair's rank from the
        column's centre times ``D_f``), so that a column bends along the route instead
        of turning as one rigid bar, and its leader stays on the route where the route
        turns ahead of the target (docs/control.md, "Formation shape")."""
        tx, ty = self.tangent
        if self.shape != "column":
            b = (-ty, tx)
            return [(i, j, b if j > i else (-b[0], -b[1])) for i, j in form]
        out = []
        half = self.D_f / 2
        mids: dict[tuple[int, ...], float] = {}  # per formation: its centre's arc
        chords: dict[tuple[tuple[int, ...], int], tuple[float, float]] = {}  # per pair
        for i, j in form:
            g, lo = self._members[i], min(i, j)
            known = chords.get((g, lo))
            if known is not None:
                b = known
            else:
                b = (tx, ty)
                if self.route is not None:  # the chord between the pair's places
                    m = ((len(g) - 1) / 2 - g.index(lo) - 0.5) * self.D_f if lo in g else 0.0
                    if g not in mids:  # where the formation is, not T
                        c = (
                            sum(self.vp[q][0] for q in g) / len(g),
                            sum(self.vp[q][1] for q in g) / len(g),
                        )
                        mids[g] = arc_near(self.route, c, self.s)
                    mid = mids[g] + m
                    (ax, ay), _ = self.route.point(mid + half)
                    (cx, cy), _ = self.route.point(mid - half)
                    n = math.hypot(ax - cx, ay - cy)
                    if n > 1e-6:
                        b = ((ax - cx) / n, (ay - cy) / n)
                chords[(g, lo)] = b
            out.append((i, j, b if j > i else (-b[0], -b[1])))
        return out

    def control(
        self,
        controllers: Sequence[str | None],
        terms: Sequence[Sequence[str]],
        dt: float,
        nearest: Sequence | None = None,
        lidar_ok: Sequence[bool] | None = None,
        stuck: Sequence[bool] | None = None,
        links: list[list[bool]] | None = None,
        replan: Sequence[bool] | None = None,
        measured: Sequence[float] | None = None,
    ) -> None:
        """DES->CTS for the whole team: one step of the VP law, then wheel speeds.

        Parameters
        ----------
        controllers : Sequence[str | None]
        terms : Sequence[Sequence[str]]
        dt : float
            Time step (s).
        nearest : sequence, optional
            Per member, the obstacle points its lidar sees in range (None: none).
        lidar_ok, stuck : sequence of bool, optional
            Per member: its lidar works; its wheels are stuck (injected faults).
        links : list of list of bool, optional
            ``links[i][j]``: member ``i`` hears member ``j`` over the radio (N_i).
        replan : sequence of bool, optional
            Per member: it executed ``route.replan`` this tick (plan its detour).
        measured : sequence of float, optional
            Per member, the nearest obstacle distance its lidar measured (the avoidance
            reflex of a member whose only term is ``u_obstacle`` acts on it).
        """
        n = len(self.names)
        self.nearest = list(nearest) if nearest is not None else [None] * n
        avoiding = [c == "drive" and "u_obstacle" in terms[k] for k, c in enumerate(controllers)]
        self.recovery.update(self.route, self.s, self.pose, avoiding, dt)
        if replan is not None:
            self._replan(replan)
        self.lidar_ok = list(lidar_ok) if lidar_ok is not None else [True] * n
        self.stuck = list(stuck) if stuck is not None else [False] * n
        if links is not None:
            self.links = links
        self.stalled = list(self.stuck)  # the state the wheels have in this tick's physics
        # a UGV whose lidar failed runs no term (each needs the lidar): it stops
        moving = [c == "drive" and self.lidar_ok[k] for k, c in enumerate(controllers)]
        if not any(moving):
            self._halt()
            return
        self._stopped = False
        tracking = [moving[k] and "u_tracking" in terms[k] for k in range(n)]
        forming = [moving[k] and "u_formation" in terms[k] for k in range(n)]
        edges, form, refs, targets, tvel, bearings = self._references(moving, tracking, forming, dt)
        obs = [
            self.nearest[k] if moving[k] and "u_obstacle" in terms[k] else None for k in range(n)
        ]
        new_vp, new_vel = self.swarm.step_terms_plain(
            self.vp, targets, tvel, tracking, obs, edges, form, dt, refs, bearings,
            _reflex(moving, terms, measured), self._hull(obs, measured),
        )  # fmt: skip
        self._drive(moving, new_vp, new_vel)

    def _hull(self, obs: list, measured) -> list | None:
        """Per member whose obstacle term acts, its body's position and measured
        clearance (the hull term of the VP law), else None; None if the law has no hull
        guard."""
        if measured is None or not self.swarm.hull_guard > 0:
            return None
        return [
            None if o is None else ((self.pose[k][0], self.pose[k][1]), float(measured[k]))
            for k, o in enumerate(obs)
        ]

    def _halt(self) -> None:
        """No member drives: every VP rests and the wheels stop (once)."""
        self._driving = [False] * len(self.names)
        self.vp_vel = [(0.0, 0.0)] * len(self.names)
        if not self._stopped:
            for b in self.bodies:
                b.drive(0.0, 0.0)
            self._stopped = True

    def _references(self, moving: list, tracking: list, forming: list, dt: float) -> tuple:
        """The VP law's inputs: potential pairs, formation pairs, each VP's tracked point,
        its target and target velocity (a detouring UGV's its own, outside the formation
        and the shared target), and the formation's bearings."""
        detour = [p is not None for p in self.recovery.paths]
        if any(detour):
            forming = [f and not detour[k] for k, f in enumerate(forming)]
        edges, form = self._edges(moving, forming)
        refs = self._refs(form)
        targets, tvel = self._route_targets(
            [t and not detour[k] for k, t in enumerate(tracking)], refs, dt
        )
        self._own_tangents(tvel, detour)
        if any(detour):
            self._detour_targets(refs, targets, tvel, dt)
        bearings = self._bearings(form)
        if "u_formation" in self.ablate:  # the formation term adds nothing
            edges = [e for e in edges if e not in set(form)]
            bearings = []
        return edges, form, refs, targets, tvel, bearings

    def _drive(self, moving: list[bool], new_vp: list, new_vel: list) -> None:
        """The VPs move to ``new_vp``; each moving body's tracker gives its wheel speeds.
        A halted UGV's VP stays where it is; so does the VP of one whose drive reports a
        stall (it would run ahead of the stuck body and pull it across an obstacle)."""
        self._driving = list(moving)
        free = [m and not self.stuck[k] for k, m in enumerate(moving)]
        if not all(free):
            new_vp = [v if free[k] else self.vp[k] for k, v in enumerate(new_vp)]
            new_vel = [v if free[k] else (0.0, 0.0) for k, v in enumerate(new_vel)]
        self.vp, self.vp_vel = new_vp, new_vel
        trk, pr = self.tracker, self.params
        half, r = pr.track / 2.0, pr.wheel_radius
        for k, b in enumerate(self.bodies):
            if free[k]:
                x, y, psi = self.pose[k]
                v, w = trk.command_plain(
                    x, y, psi, new_vp[k][0], new_vp[k][1], new_vel[k][0], new_vel[k][1]
                )
                b.drive((v - half * w) / r, (v + half * w) / r)
            else:
                b.drive(0.0, 0.0)


def _reflex(moving: list[bool], terms: Sequence[Sequence[str]], measured) -> list | None:
    """Per member, the measured obstacle distance if ``u_obstacle`` is its only term (the
    avoidance reflex acts on it, :meth:`SwarmController.step_terms_plain`), else None."""
    if measured is None:
        return None
    only = [m and tuple(terms[k]) == ("u_obstacle",) for k, m in enumerate(moving)]
    return [float(measured[k]) if o else None for k, o in enumerate(only)] if any(only) else None


class Station:
    """A ``static`` body (a sensor station, a mast): it stands where the scenario puts
    it; its model's events are decided by guards over its clock and mission and by the
    supervisors, like any robot's.  It has a radio (a node of the graph C) and no lidar."""

    kind = "static"

    def __init__(self, scn, world: World, name: str, hybrid):
        robot = next(r for r in scn.team.robots if r.instance == name)
        self.name = name
        x, y, _yaw = robot.start
        self.body = Post(world.client, (float(x), float(y)))
        self.pos = (float(x), float(y), 0.0)
        self.vel = (0.0, 0.0, 0.0)
        self.vp = self.pos
        self.idle = True

    def read(self, drift: tuple[float, float] = (0.0, 0.0)) -> None:
        """Nothing moves: the position stays the one it was put at.

        Parameters
        ----------
        drift : (float, float)
            Unused (a station has no odometry).
        """

    def quantities(self, reading, connected: bool, health) -> dict[str, object]:
        """The measured sources of a station (``body.x``, ``body.y``, the radio).

        Parameters
        ----------
        reading : Reading
            Unused (a station has no lidar).
        connected : bool
        health : Health
        """
        return {
            "body.x": self.pos[0],
            "body.y": self.pos[1],
            "network.connected": connected,
            "radio.ok": health.link_ok,
        }
