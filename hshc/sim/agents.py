"""The robots' bodies with their low-level controllers, driven by the active control terms.

:class:`Quadrotor3D` (a ``quadrotor`` body: the scenario's ``uav``) and :class:`UnicycleTeam`
(``unicycle`` bodies: the scenario's ``ugvs``) turn the controller and the control terms
that the runtime selected (:mod:`hshc.control.registry`) into actuation, using the laws of
:mod:`hshc.control`: the VP law :meth:`hshc.control.SwarmController.step_terms_rows`, the
route target :class:`hshc.control.planning.ScalarPathFollower`, the quadrotor position
loop :meth:`hshc.control.QuadrotorController.desired_force_ned` with the attitude loop of
:class:`hshc.control.quadrotor.AttitudeLoop`, and the look-ahead unicycle tracker
:meth:`hshc.control.UnicycleTracker.command_one`.  Nothing here knows a mode or an event:
only controllers, terms, and the quantities (``source`` names) the runtime reads.

Per-tick state is kept in plain tuples: numpy on 2- and 3-vectors costs more than the math.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from hshc.control import (
    DiffDriveParams,
    FormationPotential,
    ObstaclePotential,
    OccupancyGrid,
    PIDGains,
    QuadrotorController,
    QuadrotorParams,
    SwarmController,
    UnicycleTracker,
)
from hshc.control.planning import ScalarPathFollower
from hshc.control.registry import REFERENCE_TERMS

from ._pb import pybullet as p
from .bodies import AttitudeLoop, DiffDrive, Quadrotor
from .planning import reference_path, repair_path, survey_path
from .world import World

__all__ = ["Quadrotor3D", "UnicycleTeam", "SENSING_TERMS", "controller_params"]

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
#: falling flat with its motors off (an A1 breach in the fault campaign).  A nominal
#: descent never tilts this much (the four cases are byte-identical).
LAND_LEVEL_H, LAND_TILT = 0.3, math.radians(4.0)


def controller_params(hybrid, controller: str) -> dict[str, float]:
    """Values of the parameters the modes with ``controller`` give it (they agree: the
    scenario loader checks that)."""
    env = dict(hybrid.parameters)
    for flow in hybrid.flows.values():
        if flow.controller == controller:
            return {k: float(v.evaluate(env) if hasattr(v, "evaluate") else v)
                    for k, v in flow.params.items()}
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


class Quadrotor3D:
    """A quadrotor body (the scenario's ``uav``): its VP, loops, lidar reading, survey route."""

    kind = "quadrotor"

    def __init__(self, scn, world: World, name: str, hybrid):
        f = scn.file
        self.name = name
        prm = controller_params(hybrid, "quadrotor")
        self.params = QuadrotorParams.agricultural() if f.uav.vehicle == "agricultural" \
            else QuadrotorParams()
        x, y, yaw_deg = f.uav.start
        self.home = (float(x), float(y), 0.0)
        self.yaw = math.radians(yaw_deg)
        self.body = Quadrotor(world.client, self.params, (x, y, 0.0), self.yaw)
        self.att = AttitudeLoop(self.params)
        self.pos_ctl = QuadrotorController(self.params)
        self.cruise = prm.get("cruise_height", 3.0)
        speed, land = prm.get("speed_limit", 2.0), prm.get("landing_speed", 0.8)
        obstacle = ObstaclePotential(prm.get("obstacle_range", 1.5), prm.get("obstacle_gain", 0.2))
        pid = PIDGains(kp=prm.get("tracking_gain", 1.5), ki=0.0)
        far = FormationPotential(1.0, 0.5, 2.0)  # a single VP: no formation pairs
        self.laws = {v: SwarmController(far, obstacle, pid, comm_range=2.0, max_speed=v,
                                        max_tracking_speed=v) for v in (speed, land)}
        self.speed, self.land_speed = speed, land
        hover_xy = f.uav.hover if f.uav.hover is not None else (x, y)
        self.survey = survey_path(f.world.bounds, f.uav.survey_spacing, self.cruise, (x, y),
                                  hover_xy)
        self.route = ScalarPathFollower(self.survey, f.uav.speed, max_lead=2.0)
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
        self.obstacle_distance = float(f.sensors.lidar_range)
        self.nearest: tuple | None = None
        self.connected = False
        #: health (injected faults, hshc.sim.faults): lidar and radio work; wind force (N)
        self.lidar_ok = True
        self.link_ok = True
        self.wind: tuple[float, float, float] | None = None
        self.drift = (0.0, 0.0)

    def read(self) -> None:
        pos, _orn = p.getBasePositionAndOrientation(self.body.id)
        ox, oy = self.drift
        self.pos = (pos[0] + ox, pos[1] + oy, pos[2] - self.body.half_height)
        self.vel = p.getBaseVelocity(self.body.id)[0]

    def quantities(self) -> dict[str, object]:
        """The measured sources of this body (``body.*``, ``vp.*``, ``lidar``, ...)."""
        (px, py, h), (vx, vy, vz) = self.pos, self.vel
        d, u = self.vp, self.vp_vel
        return {"body.x": px, "body.y": py, "body.z": h, "body.vx": vx, "body.vy": vy,
                "body.vz": vz, "body.yaw": self.yaw, "body.speed": math.hypot(vx, vy),
                "body.yaw_rate": 0.0, "vp.x": d[0], "vp.y": d[1], "vp.z": d[2],
                "vp.vx": u[0], "vp.vy": u[1], "vp.vz": u[2],
                "lidar.min_range": self.obstacle_distance,
                "network.connected": self.connected,
                "mission.goal_distance": math.dist(self.pos, self.goal),
                "lidar.ok": self.lidar_ok, "radio.ok": self.link_ok}

    def _rest(self) -> None:
        self.vp = (self.pos[0], self.pos[1], 0.0)
        self.vp_vel = (0.0, 0.0, 0.0)
        self.pos_ctl.reset()
        self.idle = True

    def control(self, controller: str | None, terms: Sequence[str], dt: float) -> None:
        """DES->CTS: the controller and its active terms set the VP and the desired force."""
        ref = _reference(terms)
        h = self.pos[2]
        if controller != "quadrotor" or (ref is None and h <= GROUND_H) or (
                ref == "u_descend" and h <= TOUCH_H):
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
        obs = self.nearest if "u_obstacle" in terms else None
        law = self.laws[self.land_speed if ref == "u_descend" else self.speed]
        new, vel = law.step_terms_rows([vp], [tgt], [tv], [ref is not None], [obs], [], [], dt)
        self.vp, self.vp_vel = new[0], vel[0]
        vp, u = self.vp, self.vp_vel
        # ENU -> NED is (x, y, z) -> (y, x, -z), its own inverse
        (px, py, pz), (vx, vy, vz) = self.pos, self.vel
        a = self.pos_ctl.desired_force_ned((py, px, -pz), (vy, vx, -vz), (vp[1], vp[0], -vp[2]),
                                           (u[1], u[0], -u[2]), dt)
        if ref == "u_descend" and h < LAND_LEVEL_H:  # touch down level (a gust drifts it)
            a = level_force(a, LAND_TILT)
        self.force = (a[1], a[0], -a[2])

    def fly(self, subs: int, step: Callable[[], None]) -> None:
        """The tick's ``subs`` physics steps: attitude loop every ``inner_every`` steps
        (rotor speeds held in between), rotor wrench applied before every step."""
        n0 = self.steps
        self.steps += subs
        if self.idle:
            for _ in range(subs):
                step()
            return
        body, att, force, yaw = self.body, self.att, self.force, self.yaw
        bid, cid, every = body.id, body.client, self.inner_every
        pose, velocity, matrix = (p.getBasePositionAndOrientation, p.getBaseVelocity,
                                  p.getMatrixFromQuaternion)
        wind = self.wind
        for k in range(n0, n0 + subs):  # global step count: a regular attitude rate
            if k % every == 0:
                orn = pose(bid, physicsClientId=cid)[1]
                ang = velocity(bid, physicsClientId=cid)[1]
                body.set_rotor_speeds(att.rotor_speeds(matrix(orn), ang, force, yaw))
            body.apply()
            if wind is not None:  # a gust: external force at the centre of mass
                p.applyExternalForce(bid, -1, wind, pose(bid, physicsClientId=cid)[0],
                                     p.WORLD_FRAME, physicsClientId=cid)
            step()


class UnicycleTeam:
    """The unicycle bodies (the scenario's ``ugvs``): VPs, trackers, lidar readings, the
    shared route with column slots ``k D_f`` behind the lead target."""

    kind = "unicycle"

    def __init__(self, scn, world: World, names: list[str], hybrids: Sequence):
        f = scn.file
        self.names = names
        prm = controller_params(hybrids[0], "drive")
        self.D_f = prm.get("spacing", 1.0)
        self.band = (prm.get("spacing_min", 0.9), prm.get("spacing_max", 1.1))
        v_max = prm.get("speed_limit", 0.5)
        self.params = DiffDriveParams(max_linear=v_max)
        starts = {u.instance: u.start for u in f.ugvs}
        self.bodies = [DiffDrive(world.client, self.params,
                                 (starts[n][0], starts[n][1], math.radians(starts[n][2])),
                                 UGV_COLORS[k % len(UGV_COLORS)])
                       for k, n in enumerate(names)]
        self.tracker = UnicycleTracker(self.params, lookahead=prm.get("lookahead", 0.15),
                                       gain=prm.get("heading_gain", 1.5))
        self.formation = FormationPotential(self.D_f, *self.band,
                                            gain=prm.get("formation_gain", 0.01))
        self.swarm = SwarmController(
            self.formation,
            ObstaclePotential(prm.get("obstacle_range", 1.0), prm.get("obstacle_gain", 0.08)),
            PIDGains(kp=prm.get("tracking_gain", 1.5), ki=prm.get("tracking_integral", 0.2)),
            comm_range=f.comm.formation_range, max_speed=v_max, max_tracking_speed=v_max)
        n = len(names)
        self.pose = [tuple(float(v) for v in b.pose()) for b in self.bodies]
        self.vel = [(0.0, 0.0, 0.0)] * n
        ell = self.tracker.lookahead
        self.vp: list[tuple[float, ...]] = [(x + ell * math.cos(psi), y + ell * math.sin(psi))
                                            for x, y, psi in self.pose]
        self.vp_vel: list[tuple[float, ...]] = [(0.0, 0.0)] * n
        self.vw = [(0.0, 0.0)] * n
        self.lidar_range = float(f.sensors.lidar_range)
        self.obstacle_distance = [self.lidar_range] * n
        self.nearest: list[tuple | None] = [None] * n
        self.connected = [False] * n
        #: health (injected faults): lidar and radio work, wheels stuck, odometry offset
        self.lidar_ok = [True] * n
        self.link_ok = [True] * n
        self.stuck = [False] * n
        #: the wheels were stuck during the last physics steps (what the drive reports)
        self.stalled = [False] * n
        self.drift = [(0.0, 0.0)] * n
        self.map: OccupancyGrid | None = None
        self.route: ScalarPathFollower | None = None
        self.planned: np.ndarray | None = None
        self.speed = f.mission.ugv_speed
        self.s_lead = 0.0
        self.slot_goal: list[tuple[float, ...]] = [(0.0, 0.0)] * n
        self.offsets = [self.D_f * k for k in range(n)]
        self._stopped = False
        #: formation graph of the column: UGV k and k+1 (Sec. 2.2's desired distances)
        self.chain = [[abs(i - j) == 1 for j in range(n)] for i in range(n)]
        self._targets = list(self.vp)

    def read(self) -> None:
        for k, b in enumerate(self.bodies):
            pos, orn = p.getBasePositionAndOrientation(b.id)
            lin, ang = p.getBaseVelocity(b.id)
            psi = p.getEulerFromQuaternion(orn)[2]
            ox, oy = self.drift[k]
            self.pose[k] = (pos[0] + ox, pos[1] + oy, psi)
            self.vel[k] = lin
            self.vw[k] = (lin[0] * math.cos(psi) + lin[1] * math.sin(psi), ang[2])

    def plan(self, scn) -> np.ndarray:
        """The team's route: the mission's reference path, its blocked stretches replaced
        by A* detours on the map the UGVs hold (an empty map if they hold none)."""
        f = scn.file
        n = len(self.names)
        ref = reference_path(f.mission.path, f.mission.lead_in, (n - 1) * self.D_f)
        grid = self.map if self.map is not None else OccupancyGrid.empty(
            tuple(f.world.bounds), f.map.resolution)
        path = repair_path(grid, ref, f.map.inflation)
        self.route = ScalarPathFollower(path, self.speed)
        self.planned = path
        self.s_lead = (n - 1) * self.D_f
        self._targets = [self.route.point(self.s_lead - o)[0] for o in self.offsets]
        for k in range(n):
            self.slot_goal[k] = self.route.point(self.route.length - k * self.D_f)[0]
        return path

    def quantities(self, k: int) -> dict[str, object]:
        """The measured sources of UGV ``k``."""
        x, y, psi = self.pose[k]
        goal = 1e9
        if self.route is not None:
            # distance still to go: the slot target's remaining arc plus the robot's gap
            rest = max(self.route.length - self.s_lead, 0.0)
            lx = x + self.tracker.lookahead * math.cos(psi) - self.slot_goal[k][0]
            ly = y + self.tracker.lookahead * math.sin(psi) - self.slot_goal[k][1]
            goal = rest + math.hypot(lx, ly)
        vp, u, vw = self.vp[k], self.vp_vel[k], self.vw[k]
        vx, vy, _ = self.vel[k]
        return {"body.x": x, "body.y": y, "body.vx": vx, "body.vy": vy, "body.yaw": psi,
                "body.speed": vw[0], "body.yaw_rate": vw[1], "vp.x": vp[0], "vp.y": vp[1],
                "vp.vx": u[0], "vp.vy": u[1], "lidar.min_range": self.obstacle_distance[k],
                "network.connected": self.connected[k], "mission.goal_distance": goal,
                "lidar.ok": self.lidar_ok[k], "radio.ok": self.link_ok[k],
                "drive.ok": not self.stalled[k]}

    def _route_targets(self, tracking: list[bool], dt: float) -> tuple[list, list]:
        """Column slot targets and their velocities; the lead target advances only while
        every tracking VP keeps up (gap measured to the previous tick's targets)."""
        n = len(self.names)
        vp = self.vp
        if self.route is None or not any(tracking):
            return list(vp), [(0.0, 0.0)] * n
        old = self._targets
        gap = max(math.dist(old[k], vp[k]) for k in range(n) if tracking[k])
        ok = gap < 1.0
        if ok:
            self.s_lead = min(self.s_lead + self.speed * dt, self.route.length)
        pts = [self.route.point(self.s_lead - o) for o in self.offsets]
        self._targets = [q for q, _ in pts]
        going = ok and self.s_lead < self.route.length
        tvel = [(self.speed * t[0], self.speed * t[1]) if going else (0.0, 0.0) for _, t in pts]
        return self._targets, tvel

    def _edges(self, moving: list[bool], forming: list[bool]) -> tuple[list, list]:
        """u^f pairs: the column pairs of UGVs running u_formation; every other close pair
        of a moving UGV keeps only the repulsive (collision-avoiding) part: d < D_f."""
        n, vp, rng = len(self.names), self.vp, self.swarm.comm_range
        form, edges = [], []
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                d = math.dist(vp[i], vp[j])
                if d > rng:
                    continue
                if forming[i] and self.chain[i][j]:
                    form.append((i, j))
                    edges.append((i, j))
                elif moving[i] and d < self.D_f:
                    edges.append((i, j))
        return edges, form

    def control(self, controllers: Sequence[str | None], terms: Sequence[Sequence[str]],
                dt: float) -> None:
        """DES->CTS for the whole team: one step of the VP law, then wheel speeds."""
        n = len(self.names)
        self.stalled = list(self.stuck)  # the state the wheels have in this tick's physics
        # a UGV whose lidar failed runs no term (each needs the lidar): it stops
        moving = [c == "drive" and self.lidar_ok[k] for k, c in enumerate(controllers)]
        if not any(moving):
            self.vp_vel = [(0.0, 0.0)] * n
            if not self._stopped:
                for b in self.bodies:
                    b.drive(0.0, 0.0)
                self._stopped = True
            return
        self._stopped = False
        tracking = [moving[k] and "u_tracking" in terms[k] for k in range(n)]
        forming = [moving[k] and "u_formation" in terms[k] for k in range(n)]
        targets, tvel = self._route_targets(tracking, dt)
        edges, form = self._edges(moving, forming)
        obs = [self.nearest[k] if moving[k] and "u_obstacle" in terms[k] else None
               for k in range(n)]
        new_vp, new_vel = self.swarm.step_terms_rows(self.vp, targets, tvel, tracking, obs,
                                                     edges, form, dt)
        # a halted UGV's VP stays where it is; so does the VP of one whose drive reports
        # a stall (it would run ahead of the stuck body and pull it across an obstacle)
        free = [moving[k] and not self.stuck[k] for k in range(n)]
        if not all(free):
            new_vp = [v if free[k] else self.vp[k] for k, v in enumerate(new_vp)]
            new_vel = [v if free[k] else (0.0, 0.0) for k, v in enumerate(new_vel)]
        self.vp, self.vp_vel = new_vp, new_vel
        trk, pr = self.tracker, self.params
        half, r = pr.track / 2.0, pr.wheel_radius
        for k, b in enumerate(self.bodies):
            if moving[k] and not self.stuck[k]:
                x, y, psi = self.pose[k]
                v, w = trk.command_one(x, y, psi, new_vp[k][0], new_vp[k][1], new_vel[k][0],
                                       new_vel[k][1])
                b.drive((v - half * w) / r, (v + half * w) / r)
            else:
                b.drive(0.0, 0.0)

