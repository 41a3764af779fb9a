"""The simulation loop: physics at ``physics_hz``, supervisors/executive/log at ``control_hz``.

One control tick (50 Hz by default) does, in this order:

1. read every body's state; every ``control_hz / sensors.rate_hz`` ticks, scan the
   lidars (and, while the UAV flies its survey, the downward mapping fan);
2. communication: radio links within ``comm.range``, the UAV's map shared with every
   UGV in range once the survey is finished, the UGVs' path planned with A*;
3. CTS->DES and the executive (:class:`hshc.sim.runtime.Runtime`): uncontrollable events
   from guards, controllable events proposed by the mission logic and enabled by all
   supervisors; every executed event is checked by the monitor and written to the trace;
4. DES->CTS: the robots' modes select the controllers (``flow.controller`` of the
   hybrid model): VP updates by the swarm law ``d' = u^f + u^o + u^u``, the UGVs'
   unicycle tracking -> wheel speeds, the UAV's position loop -> desired force;
5. ``physics_hz / control_hz`` physics sub-steps, each with the UAV's attitude loop,
   mixer inversion and rotor forces;
6. telemetry row per robot, distance and collision bookkeeping.

The run is deterministic for a given scenario and seed: a single
``numpy.random.Generator`` (lidar noise), fixed iteration order, fixed time step.
"""

from __future__ import annotations

import bisect
import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hshc.control import (
    DiffDriveParams,
    FormationPotential,
    ObstaclePotential,
    OccupancyGrid,
    PathFollower,
    PIDGains,
    QuadrotorController,
    QuadrotorParams,
    SwarmController,
    UnicycleTracker,
)
from hshc.control.swarm import formation_rows
from hshc.des import Automaton

from ._pb import pybullet as p
from .bodies import AttitudeLoop, DiffDrive, Quadrotor
from .planning import reference_path, repair_path, survey_path
from .runtime import Firing, HybridRobot, Runtime
from .scenario import Scenario
from .sensors import DownwardFan, Lidar2D, closest_distance
from .world import Obstacles, World, orchard_obstacles

__all__ = ["RunResult", "simulate", "synthesize_supervisors", "load_supervisors",
           "specification_supervisors"]

UGV_COLORS = [(0.1, 0.3, 0.9, 1), (0.1, 0.7, 0.8, 1), (0.6, 0.2, 0.8, 1), (0.2, 0.5, 0.2, 1)]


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


def synthesize_supervisors(scn: Scenario) -> list[Automaton]:
    """Run the system's synthesis (modular Algorithm 1 or monolithic) in process.

    Only what execution needs: the supervisors and Algorithm 1's nonconflict check, not
    the report's cross-checks (reduced supervisors, centralized comparison), which
    ``hshc synth`` computes.
    """
    from hshc.synthesis import SpecInput, modular, monolithic

    s = scn.system
    specs = [SpecInput(x.name, x.automaton, tuple(x.policies)) for x in s.specs]
    if s.mode == "monolithic":
        return list(monolithic(s.name, s.components, specs).supervisors)
    return list(modular(s.name, s.components, specs, reduce=False,
                        centralized=False).supervisors)


def specification_supervisors(scn: Scenario) -> list[Automaton]:
    """The bound specifications H_i themselves, used as supervisors without synthesis.

    For teams too large to synthesize (the 1 UAV + 10 UGV benchmark: S_A3 would range
    over 5 * 4^10 plant states).  Only K_A3, K_B1, K_B2 are controllable as given
    (Sec. 4.4), so the monitor may count uncontrollable events a specification forbids;
    the paper cases always use synthesized supervisors.
    """
    return [s.automaton for s in scn.system.specs]


def load_supervisors(folder: str | Path, scn: Scenario) -> list[Automaton]:
    """Load the ``S_*.yaml`` supervisors ``hshc synth`` wrote into ``folder``.

    Raises
    ------
    ModelError
        A file does not load, or uses events the team does not have.
    """
    from hshc.model import ModelError, load_automaton
    from hshc.model.errors import Diagnostic

    folder = Path(folder)
    files = sorted(folder.glob("S_*.yaml")) if folder.is_dir() else []
    if not files:
        raise ModelError([Diagnostic(str(folder), 1, 1, "no supervisor files S_*.yaml here "
                                     "(write them with: hshc synth SYSTEM --out DIR)")])
    team = set().union(*(c.event_set for c in scn.system.components))
    out = []
    for f in files:
        a = load_automaton(f)
        extra = sorted(a.event_set - team)
        if extra:
            raise ModelError([Diagnostic(str(f), 1, 1, f"supervisor uses event {extra[0]!r}, "
                                         f"which no robot of {scn.system.name!r} has")])
        out.append(a)
    return out


# ----------------------------------------------------------------------------- agents
class _ArcFollower:
    """:class:`hshc.control.PathFollower` semantics (constant-speed target on a polyline,
    waiting while the tracked point lags more than ``max_lead``) with scalar bisection, for
    a per-tick call."""

    def __init__(self, path: np.ndarray, speed: float, max_lead: float):
        self.path = np.asarray(path, float)
        seg = np.diff(self.path, axis=0)
        ln = np.linalg.norm(seg, axis=1)
        self.arc = [0.0, *np.cumsum(ln).tolist()]
        self.tan = [tuple(v) for v in (seg / np.maximum(ln, 1e-12)[:, None]).tolist()]
        self.pts = [tuple(v) for v in self.path.tolist()]
        self.speed, self.max_lead, self.s = speed, max_lead, 0.0
        self.length = self.arc[-1]

    def point(self, s: float) -> tuple[tuple, tuple]:
        s = min(max(s, 0.0), self.length)
        k = min(max(bisect.bisect_right(self.arc, s) - 1, 0), len(self.tan) - 1)
        t, p0 = self.tan[k], self.pts[k]
        d = s - self.arc[k]
        return tuple(p0[i] + t[i] * d for i in range(len(p0))), t

    def step(self, dt: float, tracked) -> tuple[tuple, tuple]:
        here, _ = self.point(self.s)
        waiting = math.dist(here, tracked) > self.max_lead
        if not waiting:
            self.s = min(self.s + self.speed * dt, self.length)
        pos, tan = self.point(self.s)
        k = self.speed if not waiting and self.s < self.length else 0.0
        return pos, tuple(c * k for c in tan)


class _UAV:
    """The UAV: body, loops, VP, sensors, survey mission.

    Per-tick state is kept in plain tuples: numpy on 3-vectors costs more than the math.
    """

    def __init__(self, scn: Scenario, world: World, name: str, dt: float):
        f = scn.file
        self.name = name
        self.hy = scn.system.hybrid[name]
        prm = self.hy.parameters
        self.params = QuadrotorParams.agricultural() if f.uav.vehicle == "agricultural" \
            else QuadrotorParams()
        x, y, yaw_deg = f.uav.start
        self.home = (float(x), float(y), 0.0)
        self.yaw = math.radians(yaw_deg)
        self.body = Quadrotor(world.client, self.params, (x, y, 0.0), self.yaw)
        self.att = AttitudeLoop(self.params)
        self.pos_ctl = QuadrotorController(self.params)
        self.h_hover = float(prm.get("h_hover", 3.0))
        self.h_eps = float(prm.get("h_eps", 0.05))
        self.v_max = float(prm.get("v_max", 2.0))
        self.vp = self.home
        self.vp_vel = (0.0, 0.0, 0.0)
        self.obstacle = ObstaclePotential(float(prm.get("D_o", 1.5)), 0.2)
        self.force_cap = SwarmController().force_cap
        hover_xy = f.uav.hover if f.uav.hover is not None else (x, y)
        self.survey = survey_path(f.world.bounds, f.uav.survey_spacing, self.h_hover,
                                  (x, y), hover_xy)
        self.follower = _ArcFollower(self.survey, f.uav.speed, max_lead=2.0)
        self.goal = tuple(float(v) for v in self.survey[-1])
        self.hover_point = (float(x), float(y), self.h_hover)
        self.force = (0.0, 0.0, 0.0)
        #: attitude-loop period in physics steps: about 125 Hz whatever the physics rate
        #: (every 2nd step at 250 Hz), counted over the whole run so the period is even
        self.inner_every = max(1, f.rates.physics_hz // 125)
        self.steps = 0
        self.idle = True
        self.pos = self.home
        self.vel = (0.0, 0.0, 0.0)
        self.obstacle_distance = f.sensors.lidar_range
        self.nearest: tuple | None = None
        self.mission_uploaded = True
        self.mission_loaded = False
        self.survey_done = False

    def read(self) -> None:
        pos, _orn = p.getBasePositionAndOrientation(self.body.id)
        self.pos = (pos[0], pos[1], pos[2] - self.body.half_height)
        self.vel = p.getBaseVelocity(self.body.id)[0]

    @property
    def height(self) -> float:
        return self.pos[2]

    def values(self) -> dict:
        (px, py, h), (vx, vy, vz) = self.pos, self.vel
        d, u = self.vp, self.vp_vel
        return {"px": px, "py": py, "h": h, "vx": vx, "vy": vy, "vz": vz,
                "dx": d[0], "dy": d[1], "dz": d[2], "ux": u[0], "uy": u[1], "uz": u[2],
                "obstacle_distance": self.obstacle_distance,
                "mission_uploaded": self.mission_uploaded,
                "mission_loaded": self.mission_loaded,
                "goal_distance": math.dist(self.pos, self.goal)}

    def control(self, controller: str, dt: float) -> None:
        """DES->CTS: the mode's controller sets the VP and the desired force."""
        airborne = self.pos[2] > 0.12
        if controller in ("motors_off", "armed_idle"):
            if airborne:  # an autopilot returns to its take-off point and lands first
                hx, hy = self.home[0], self.home[1]
                if math.hypot(self.vp[0] - hx, self.vp[1] - hy) > 0.05:
                    self._track((hx, hy, max(self.vp[2], 0.5)), None, dt, speed=self.v_max)
                else:
                    self._track((hx, hy, -0.2), None, dt, speed=0.8)
                self.idle = False
            else:
                self.vp = (self.pos[0], self.pos[1], 0.0)
                self.vp_vel = (0.0, 0.0, 0.0)
                self.pos_ctl.reset()
                self.idle = True
            return
        self.idle = False
        if controller == "hover":
            self._track(self.hover_point, None, dt)
        else:  # track_vp / avoid_obstacle: follow the survey (u^o active near obstacles)
            tgt, vel = self.follower.step(dt, self.vp)
            self._track(tgt, vel, dt, obstacles=True)

    def _track(self, target, target_vel, dt: float, speed: float | None = None,
               obstacles: bool = False) -> None:
        """VP update ``d' = u^u + u^o`` (scalar form of the swarm law for one VP), then the
        50 Hz position loop."""
        vp = self.vp
        kp = 1.5
        u = [kp * (target[0] - vp[0]), kp * (target[1] - vp[1]), kp * (target[2] - vp[2])]
        if target_vel is not None and speed is None:
            u = [u[0] + target_vel[0], u[1] + target_vel[1], u[2] + target_vel[2]]
        vmax = speed if speed is not None else self.v_max
        if obstacles and self.nearest is not None:
            o = self.nearest
            dx, dy, dz = vp[0] - o[0], vp[1] - o[1], vp[2] - o[2]
            rho = math.sqrt(dx * dx + dy * dy + dz * dz)
            if 0 < rho < self.obstacle.influence:
                push = min(-self.obstacle.derivative_at(rho), self.force_cap)
                u = [u[0] + push * dx / rho, u[1] + push * dy / rho, u[2] + push * dz / rho]
        n = math.sqrt(u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
        if n > vmax:
            u = [c * vmax / n for c in u]
        self.vp_vel = (u[0], u[1], u[2])
        vp = self.vp = (vp[0] + u[0] * dt, vp[1] + u[1] * dt, vp[2] + u[2] * dt)
        # ENU -> NED is (x, y, z) -> (y, x, -z), its own inverse
        (px, py, pz), (vx, vy, vz) = self.pos, self.vel
        a = self.pos_ctl.desired_force_ned((py, px, -pz), (vy, vx, -vz), (vp[1], vp[0], -vp[2]),
                                           (u[1], u[0], -u[2]), dt)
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
        for k in range(n0, n0 + subs):  # global step count: a regular attitude rate
            if k % every == 0:
                orn = pose(bid, physicsClientId=cid)[1]
                ang = velocity(bid, physicsClientId=cid)[1]
                body.set_rotor_speeds(att.rotor_speeds(matrix(orn), ang, force, yaw))
            body.apply()
            step()


class _UGVs:
    """The UGV team: bodies, VPs, trackers, lidars and the shared column mission.

    Per-tick state is kept in Python lists (one entry per UGV): for teams of a few robots
    the scalar math is several times faster than numpy on (N, 2) arrays.
    """

    def __init__(self, scn: Scenario, world: World, names: list[str]):
        f = scn.file
        self.names = names
        self.hy = [scn.system.hybrid[n] for n in names]
        prm = self.hy[0].parameters
        self.D_f = float(prm.get("D_f", 1.0))
        self.v_max = float(prm.get("v_max", 0.5))
        self.params = DiffDriveParams(max_linear=self.v_max)
        starts = {u.instance: u.start for u in f.ugvs}
        self.bodies = [DiffDrive(world.client, self.params,
                                 (starts[n][0], starts[n][1], math.radians(starts[n][2])),
                                 UGV_COLORS[k % len(UGV_COLORS)])
                       for k, n in enumerate(names)]
        self.tracker = UnicycleTracker(self.params, lookahead=0.15, gain=1.5)
        self.formation = FormationPotential(self.D_f, float(prm.get("d_min", 0.9)),
                                            float(prm.get("d_max", 1.1)), gain=0.01)
        self.obstacle = ObstaclePotential(float(prm.get("D_o", 1.0)), 0.08)
        self.swarm = SwarmController(self.formation, self.obstacle,
                                     PIDGains(kp=1.5, ki=0.2), comm_range=f.comm.formation_range,
                                     max_speed=self.v_max, max_tracking_speed=self.v_max)
        n = len(names)
        self.pose = [tuple(float(v) for v in b.pose()) for b in self.bodies]
        self.vel = [(0.0, 0.0, 0.0)] * n
        ell = self.tracker.lookahead
        self.vp = [(x + ell * math.cos(psi), y + ell * math.sin(psi)) for x, y, psi in self.pose]
        self.vp_vel = [(0.0, 0.0)] * n
        self.vw = [(0.0, 0.0)] * n
        self.obstacle_distance = [float(f.sensors.lidar_range)] * n
        self.nearest: list[tuple | None] = [None] * n
        self.has_map = [False] * n
        self.mission_uploaded = [False] * n
        self.received = [False] * n
        self.finished = [False] * n
        self.connected = [False] * n
        self.path: PathFollower | None = None
        self.speed = f.mission.ugv_speed
        self.s_lead = 0.0
        self.slot_goal = [(0.0, 0.0)] * n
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
            self.pose[k] = (pos[0], pos[1], psi)
            self.vel[k] = lin
            self.vw[k] = (lin[0] * math.cos(psi) + lin[1] * math.sin(psi), ang[2])

    def plan(self, grid: OccupancyGrid, scn: Scenario) -> np.ndarray:
        f = scn.file
        n = len(self.names)
        ref = reference_path(f.mission.path, f.mission.lead_in, (n - 1) * self.D_f)
        path = repair_path(grid, ref, f.map.inflation)
        self.path = PathFollower(path, self.speed)
        seg = np.diff(path, axis=0)
        ln = np.hypot(seg[:, 0], seg[:, 1])
        self._arc = [0.0, *np.cumsum(ln).tolist()]
        self._pts = [tuple(v) for v in np.asarray(path, float).tolist()]
        self._tan = [tuple(v) for v in (seg / np.maximum(ln, 1e-12)[:, None]).tolist()]
        self.s_lead = (n - 1) * self.D_f
        self._targets = self._points([self.s_lead - o for o in self.offsets])[0]
        for k in range(n):
            self.slot_goal[k] = tuple(float(v) for v in
                                      self.path.point(self.path.length - k * self.D_f)[0])
        return path

    def values(self, k: int) -> dict:
        x, y, psi = self.pose[k]
        goal = 1e9
        if self.received[k] and self.path is not None:
            # distance still to go: the slot target's remaining arc plus the robot's gap
            rest = max(self.path.length - self.s_lead, 0.0)
            lx = x + self.tracker.lookahead * math.cos(psi) - self.slot_goal[k][0]
            ly = y + self.tracker.lookahead * math.sin(psi) - self.slot_goal[k][1]
            goal = rest + math.hypot(lx, ly)
        vp, u, vw = self.vp[k], self.vp_vel[k], self.vw[k]
        return {"x": x, "y": y, "psi": psi, "v": vw[0], "w": vw[1], "dx": vp[0],
                "dy": vp[1], "ux": u[0], "uy": u[1],
                "obstacle_distance": self.obstacle_distance[k],
                "network_connected": self.connected[k],
                "mission_uploaded": self.mission_uploaded[k],
                "goal_distance": goal}

    def _points(self, s: list[float]) -> tuple[list[tuple], list[tuple]]:
        """Path points and unit tangents at arc lengths ``s`` (what ``np.interp`` on the
        arc-length table gives, one scalar at a time)."""
        arc, pts, tan = self._arc, self._pts, self._tan
        last = len(arc) - 2
        out_p, out_t = [], []
        for si in s:
            si = min(max(si, 0.0), arc[-1])
            k = min(max(bisect.bisect_right(arc, si) - 1, 0), last)
            a0, a1 = arc[k], arc[k + 1]
            (x0, y0), (x1, y1) = pts[k], pts[k + 1]
            r = (si - a0) / (a1 - a0) if a1 > a0 else 0.0
            out_p.append((x0 + r * (x1 - x0), y0 + r * (y1 - y0)))
            out_t.append(tan[k])
        return out_p, out_t

    def control(self, controllers: list[str], dt: float) -> None:
        """DES->CTS for the whole team (one swarm step, then wheel speeds)."""
        n = len(self.names)
        moving = [c != "hold" for c in controllers]
        if not any(moving):
            self.vp_vel = [(0.0, 0.0)] * n
            if not self._stopped:
                for b in self.bodies:
                    b.drive(0.0, 0.0)
                self._stopped = True
            return
        self._stopped = False
        form = [c == "formation" for c in controllers]
        vp = self.vp
        targets = list(vp)
        tvel = [(0.0, 0.0)] * n
        if self.path is not None:
            # the column's lead target advances only while every moving VP keeps up
            # (gap measured to the previous tick's targets)
            old = self._targets
            gap = max(math.hypot(old[k][0] - vp[k][0], old[k][1] - vp[k][1])
                      for k in range(n) if moving[k])
            ok = gap < 1.0
            if ok:
                self.s_lead = min(self.s_lead + self.speed * dt, self.path.length)
            pts, tan = self._points([self.s_lead - o for o in self.offsets])
            self._targets = pts
            going = ok and self.s_lead < self.path.length
            for k in range(n):
                if moving[k]:
                    targets[k] = pts[k]
                    if going:
                        tvel[k] = (self.speed * tan[k][0], self.speed * tan[k][1])
        sw = self.swarm
        u = sw.tracking_rows(vp, targets, dt, tvel)
        # the desired formation is the column: D_f between consecutive UGVs only; every
        # other close pair (and every pair outside B4) keeps only the repulsive,
        # collision-avoiding part of u^f: pairs closer than D_f
        dist = [[math.dist(a, b) for b in vp] for a in vp]
        form_edges, edges = [], []
        for i in range(n):
            for j in range(n):
                if i == j or dist[i][j] > sw.comm_range:
                    continue
                if form[i] and self.chain[i][j]:
                    form_edges.append((i, j))
                    edges.append((i, j))
                elif moving[i] and dist[i][j] < self.D_f:
                    edges.append((i, j))
        if edges:
            uf = formation_rows(vp, edges, self.formation, sw.force_cap)
            u = [[a[0] + b[0], a[1] + b[1]] for a, b in zip(u, uf, strict=True)]
        allowed = [math.inf] * n
        infl, cap = self.obstacle.influence, sw.force_cap
        for k in range(n):
            o = self.nearest[k]
            if o is None:
                continue
            dx, dy = vp[k][0] - o[0], vp[k][1] - o[1]
            rho = math.hypot(dx, dy)
            if 0 < rho < infl:
                push = min(-self.obstacle.derivative_at(rho), cap)
                u[k][0] += push * dx / rho
                u[k][1] += push * dy / rho
            if rho > 0:
                allowed[k] = sw.step_fraction * rho
        for i, j in form_edges:
            allowed[i] = min(allowed[i], 0.5 * sw.step_fraction * sw.pair_margin(dist[i][j]))
        trk, pr = self.tracker, self.params
        new_vp, new_vel = [], []
        for k in range(n):
            if not moving[k]:
                new_vp.append(vp[k])
                new_vel.append((0.0, 0.0))
                continue
            ux, uy = u[k]
            norm = math.hypot(ux, uy)
            if norm > sw.max_speed:
                ux, uy = ux * (sw.max_speed / norm), uy * (sw.max_speed / norm)
            sx, sy = ux * dt, uy * dt
            sn = math.hypot(sx, sy)
            if sn > allowed[k]:
                sx, sy = sx * (allowed[k] / sn), sy * (allowed[k] / sn)
            new_vp.append((vp[k][0] + sx, vp[k][1] + sy))
            new_vel.append((sx / dt, sy / dt))
        self.vp, self.vp_vel = new_vp, new_vel
        half, r = pr.track / 2.0, pr.wheel_radius
        for k, b in enumerate(self.bodies):
            if moving[k]:
                x, y, psi = self.pose[k]
                v, w = trk.command_one(x, y, psi, new_vp[k][0], new_vp[k][1], new_vel[k][0],
                                       new_vel[k][1])
                b.drive((v - half * w) / r, (v + half * w) / r)
            else:
                b.drive(0.0, 0.0)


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


def _controller(robot: HybridRobot) -> str:
    flow = robot.hybrid.flows.get(robot.mode_name)
    return flow.controller if flow is not None else "hold"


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
        Overrides the scenario's seed.
    supervisors : sequence of Automaton, optional
        Default: synthesized in process from the scenario's system.
    max_time : float, optional
        Stop earlier than ``mission.max_time`` (short test runs).
    progress : callable, optional
        ``progress(sim_time, limit)`` after every simulated second.
    inject : sequence of (time, robot, local event)
        Events executed bypassing the executive (monitor tests).
    """
    wall0 = _time.perf_counter()
    f = scn.file
    run_seed = f.seed if seed is None else seed
    rng = np.random.default_rng(run_seed)
    sups = list(supervisors) if supervisors is not None else synthesize_supervisors(scn)
    system = scn.system
    uav_name = f.uav.instance
    ugv_names = [n for n in system.instances if n != uav_name]
    robots = [HybridRobot(n, system.component(n), system.hybrid[n], system.event_map[n])
              for n in system.instances]
    rt = Runtime(robots, sups)
    by_name = {r.name: r for r in robots}

    obstacles = orchard_obstacles(f)
    world = World(obstacles, f.rates.physics_hz, gui, f.rates.solver_iterations)
    try:
        return _loop(scn, world, rt, by_name, uav_name, ugv_names, obstacles, rng, gif,
                     max_time, progress, inject, wall0, run_seed, gui)
    finally:
        world.close()


def _loop(scn, world, rt, by_name, uav_name, ugv_names, obstacles, rng, gif, max_time,
          progress, inject, wall0, seed, gui=False) -> RunResult:
    f = scn.file
    dt = 1.0 / f.rates.control_hz
    subs = f.rates.physics_hz // f.rates.control_hz
    sense_every = int(round(f.rates.control_hz / f.sensors.rate_hz))
    uav = _UAV(scn, world, uav_name, dt)
    team = _UGVs(scn, world, ugv_names)
    robot_ids = {uav.body.id, *(b.id for b in team.bodies)}
    lidar = Lidar2D(world.client, f.sensors.lidar_rays, f.sensors.lidar_range, robot_ids)
    fan = DownwardFan(world.client, f.sensors.fan_rays, f.sensors.fan_deg, {world.ground},
                      robot_ids)
    grid = OccupancyGrid.empty(tuple(f.world.bounds), f.map.resolution)
    static = list(world.static_ids)
    limit = min(f.mission.max_time, max_time if max_time is not None else math.inf)
    n_ticks = int(round(limit / dt))
    names = [uav_name, *ugv_names]
    n_ugv = len(ugv_names)
    trace: list[tuple[float, str, str, str]] = []
    telemetry: list[tuple] = []
    mode_time: dict[str, dict[str, float]] = {n: {} for n in names}
    events_per: dict[str, dict[str, int]] = {n: {} for n in names}
    stats = _Stats()
    frames: list[np.ndarray] = []
    planned = None
    done_at = None
    cleared = False
    injections = sorted(inject)
    noise = f.lidar_noise
    comm_range = f.comm.range
    form_range = f.comm.formation_range
    initial = {n: by_name[n].mode_name for n in names}
    uav_r = by_name[uav_name]
    ugv_rs = [by_name[n] for n in ugv_names]
    t = 0.0
    tick = 0
    wall_start = _time.perf_counter()
    for tick in range(n_ticks):
        t = tick * dt
        # 1. state and sensors
        uav.read()
        team.read()
        if tick % sense_every == 0:
            # a lidar is read while its robot's controller uses it (parked robots and the
            # hovering relay UAV have no guard or controller that needs it)
            _sense(uav, team, lidar, rng, noise,
                   _controller(uav_r) in ("track_vp", "avoid_obstacle"),
                   [_controller(r) != "hold" for r in ugv_rs])
            if uav_r.mode_name in ("A4", "A5") and not uav.survey_done:
                occ, _free = fan.scan(uav.pos[0], uav.pos[1], uav.pos[2],
                                      math.atan2(uav.vel[1], uav.vel[0])
                                      if math.hypot(uav.vel[0], uav.vel[1]) > 0.2 else 0.0)
                if len(occ):
                    grid = grid.mark_points(occ)
        # 2. communication, map sharing, planning
        ux, uy, uz = uav.pos
        radio = [(x - ux) ** 2 + (y - uy) ** 2 + uz ** 2 <= comm_range ** 2
                 for x, y, _ in team.pose]
        if n_ugv > 1:  # a column neighbour within the formation range
            near = [math.dist(a[:2], b[:2]) <= form_range
                    for a, b in zip(team.pose, team.pose[1:], strict=False)]
            linked = [(k > 0 and near[k - 1]) or (k < n_ugv - 1 and near[k])
                      for k in range(n_ugv)]
            team.connected = [a and b for a, b in zip(radio, linked, strict=True)]
        else:
            team.connected = radio
        if uav.survey_done:
            team.has_map = [a or b for a, b in zip(team.has_map, radio, strict=True)]
            if planned is None and any(team.has_map):
                planned = team.plan(grid, scn)
            if planned is not None:
                for k in range(n_ugv):
                    if team.has_map[k] and not team.received[k]:
                        team.mission_uploaded[k] = True
        # 3. CTS -> DES, executive
        values = {uav_name: uav.values()}
        for k, n in enumerate(ugv_names):
            values[n] = team.values(k)
        all_finished = all(team.finished)
        wants = {uav_name: _uav_wants(uav_r, uav, all_finished, cleared)}
        for k, r in enumerate(ugv_rs):
            wants[r.name] = _ugv_wants(r, team.received[k], team.finished[k])
        fired = rt.step(t, dt, values, wants)
        while injections and injections[0][0] <= t + 1e-12:
            _, rob, ev = injections.pop(0)
            fired.append(rt.inject(t, rob, ev))
        for fz in fired:
            _effects(fz, uav, team, ugv_names)
            if fz.robot == uav_name and fz.event == "clear_mission":
                cleared = True
            trace.append((round(t, 6), fz.robot, fz.mode, fz.event))
            events_per[fz.robot][fz.event] = events_per[fz.robot].get(fz.event, 0) + 1
        # 4. DES -> CTS
        uav.control(_controller(uav_r), dt)
        team.control([_controller(r) for r in ugv_rs], dt)
        # 5. physics
        uav.fly(subs, world.step)
        # 6. bookkeeping (state after the tick's physics is read at the next tick)
        for n in names:
            m = by_name[n].mode_name
            mode_time[n][m] = mode_time[n].get(m, 0.0) + dt
        _log(telemetry, t, uav, team, uav_name, ugv_names, uav_r, ugv_rs)
        _bookkeep(stats, world, uav, team, ugv_rs, static, tick, sense_every)
        if gif and tick % max(1, f.rates.control_hz // 5) == 0:
            frames.append(_frame(world, f.world.bounds))
        if progress is not None and tick % f.rates.control_hz == 0:
            progress(t, limit)
        if gui:  # pace to real time so the window can be watched (results unchanged)
            ahead = (t + dt) - (_time.perf_counter() - wall_start)
            if ahead > 0:
                _time.sleep(ahead)
        complete = cleared and all(team.finished) and uav.pos[2] < 0.15
        if complete and done_at is None:
            done_at = t
        if done_at is not None and t - done_at >= f.mission.end_hold:
            break
    sim_time = (tick + 1) * dt
    wall = _time.perf_counter() - wall0
    summary = _summary(scn, rt, names, sim_time, wall, stats, events_per, mode_time,
                       done_at is not None, done_at, trace, uav_name, seed)
    return RunResult(
        scenario=f.name, robots=names,
        kinds={uav_name: "uav", **{n: "ugv" for n in ugv_names}},
        trace=trace, telemetry=telemetry, summary=summary, obstacles=obstacles,
        bounds=tuple(f.world.bounds), planned_path=planned, survey=uav.survey,
        initial_modes=initial,
        mode_order={n: list(by_name[n].component.state_names or ()) for n in names},
        frames=frames, map_occupied=grid.occupied.copy())


def _noisy(ranges: np.ndarray, rng: np.random.Generator, std: float, max_range: float
           ) -> np.ndarray:
    """Gaussian range noise on the beams that hit something (one draw per beam)."""
    noise = rng.normal(0.0, std, ranges.shape)
    hit = ranges < max_range
    return np.where(hit, np.clip(ranges + noise, 0.0, max_range), ranges)


def _sense(uav: _UAV, team: _UGVs, lidar: Lidar2D, rng, noise: float, uav_on: bool,
           ugv_on: list[bool]) -> None:
    if uav_on:
        ranges, pts = lidar.scan(uav.pos[0], uav.pos[1], uav.pos[2] + 0.1, 0.0,
                                 offset=uav.params.arm_length * 1.5)
        if noise:
            ranges = _noisy(ranges, rng, noise, lidar.max_range)
        k = int(np.argmin(ranges))
        uav.obstacle_distance = float(ranges[k])
        uav.nearest = ((float(pts[k, 0]), float(pts[k, 1]), uav.pos[2])
                       if ranges[k] < lidar.max_range else None)
    for i in range(len(team.names)):
        if not ugv_on[i]:
            continue
        x, y, psi = team.pose[i]
        ranges, pts = lidar.scan(x, y, 0.15, psi, offset=0.32)
        if noise:
            ranges = _noisy(ranges, rng, noise, lidar.max_range)
        k = int(np.argmin(ranges))
        team.obstacle_distance[i] = float(ranges[k])
        team.nearest[i] = ((float(pts[k, 0]), float(pts[k, 1]))
                           if ranges[k] < lidar.max_range else None)


def _uav_wants(r: HybridRobot, uav: _UAV, all_finished: bool, cleared: bool) -> list[str]:
    m = r.mode_name
    w: list[str] = []
    if m == "A1":
        if all_finished and not cleared and uav.height < 0.15:
            w.append("clear_mission")
        elif not uav.survey_done and not all_finished:
            w.append("arm")
    elif m == "A2":
        if uav.mission_loaded and not all_finished:
            w.append("take_off")
        if all_finished and not cleared and uav.height < 0.15:
            w.append("clear_mission")
    elif m == "A3":
        if all_finished:
            w.append("land")
        if not r.kept:
            w.append("keep_hovering")
    elif m == "A4" and not r.kept:
        w.append("keep_mission")
    elif m == "A5" and not r.kept:
        w.append("keep_avoiding")
    return w


def _ugv_wants(r: HybridRobot, received: bool, finished: bool) -> list[str]:
    m = r.mode_name
    if m == "B1":
        return ["start_mission"] if received and not finished else []
    keep = {"B2": "keep_mission", "B3": "keep_avoiding", "B4": "keep_formation"}.get(m)
    return [keep] if keep and not r.kept else []


def _effects(fz: Firing, uav: _UAV, team: _UGVs, ugv_names: list[str]) -> None:
    """Discrete effects of events on the mission bookkeeping (not on the physics)."""
    if fz.robot == uav.name:
        if fz.event == "receive_mission":
            uav.mission_uploaded, uav.mission_loaded = False, True
        elif fz.event == "start_mission":
            uav.mission_loaded = False
        elif fz.event == "finish_mission":
            uav.survey_done = True
            uav.hover_point = uav.goal
        elif fz.event == "take_off":
            uav.hover_point = (uav.pos[0], uav.pos[1], uav.h_hover)
        return
    k = ugv_names.index(fz.robot)
    if fz.event == "receive_mission":
        team.mission_uploaded[k], team.received[k] = False, True
    elif fz.event == "finish_mission":
        team.finished[k] = True


def _log(rows, t, uav, team, uav_name, ugv_names, uav_r, ugv_rs) -> None:
    rows.append((t, uav_name, *uav.pos, *uav.vel, *uav.vp, uav_r.mode_name))
    for k, n in enumerate(ugv_names):
        x, y, _ = team.pose[k]
        vx, vy = team.vp[k]
        rows.append((t, n, x, y, 0.0, *team.vel[k], vx, vy, 0.0, ugv_rs[k].mode_name))


def _bookkeep(stats: _Stats, world: World, uav: _UAV, team: _UGVs, ugv_rs, static, tick,
              every) -> None:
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
    # formation: adjacent pairs of the column while both are in B4
    n = len(team.names)
    for k in range(n - 1):
        if ugv_rs[k].mode_name == "B4" and ugv_rs[k + 1].mode_name == "B4":
            a, b = team.pose[k], team.pose[k + 1]
            stats.formation.append(math.hypot(a[0] - b[0], a[1] - b[1]))
    if tick % every:
        return
    # distances only change for bodies that move (parked UGVs, the UAV on the ground)
    moving = [tick == 0 or not uav.idle, *(tick == 0 or not b._parked for b in team.bodies)]
    # only a distance below the minimum so far matters: querying up to it lets Bullet's
    # broadphase discard every farther pair (same result, a fraction of the cost)
    for i, b in enumerate(bodies):
        if moving[i]:
            stats.min_ro = min(stats.min_ro,
                               closest_distance(c, b, static, min(3.0, stats.min_ro)))
        for j in range(i + 1, len(bodies)):
            if moving[i] or moving[j]:
                stats.min_rr = min(stats.min_rr,
                                   closest_distance(c, b, [bodies[j]], min(5.0, stats.min_rr)))


def _frame(world: World, bounds) -> np.ndarray:
    x0, y0, x1, y1 = bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    span = max(x1 - x0, y1 - y0)
    view = p.computeViewMatrix([cx, cy - 0.9 * span, 0.75 * span], [cx, cy, 0], [0, 0, 1])
    proj = p.computeProjectionMatrixFOV(55, 4 / 3, 0.1, 4 * span)
    _w, _h, rgb, _d, _s = p.getCameraImage(320, 240, view, proj, renderer=p.ER_TINY_RENDERER,
                                           physicsClientId=world.client)
    return np.asarray(rgb, np.uint8).reshape(240, 320, 4)[:, :, :3].copy()


def _summary(scn, rt: Runtime, names, sim_time, wall, stats: _Stats, events_per, mode_time,
             complete, done_at, trace, uav_name, seed) -> dict:
    form = np.array(stats.formation)
    band = (0.9, 1.1)
    hy = scn.system.hybrid.get(names[1]) if len(names) > 1 else None
    if hy is not None:
        band = (float(hy.parameters.get("d_min", 0.9)), float(hy.parameters.get("d_max", 1.1)))
    b3 = {n: 0 for n in names[1:]}
    last = dict(rt_initial := {n: "" for n in names})
    for _, r, s, _e in trace:
        if s == "B3" and last.get(r) != "B3" and r in b3:
            b3[r] += 1
        last[r] = s
    del rt_initial
    fstats = {
        "samples": int(len(form)),
        "band_m": list(band),
        "fraction_in_band": float(np.mean((form >= band[0]) & (form <= band[1])))
        if len(form) else None,
        "mean_m": float(form.mean()) if len(form) else None,
        "std_m": float(form.std()) if len(form) else None,
        "min_m": float(form.min()) if len(form) else None,
        "max_m": float(form.max()) if len(form) else None,
    }
    return {
        "scenario": scn.name,
        "seed": seed,
        "sim_time_s": round(sim_time, 6),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(sim_time / wall, 2) if wall > 0 else None,
        "physics_hz": scn.file.rates.physics_hz,
        "control_hz": scn.file.rates.control_hz,
        "mission_complete": bool(complete),
        "mission_time_s": None if done_at is None else round(done_at, 6),
        "collisions": int(stats.collisions),
        "monitor_violations": int(rt.monitor.violations),
        "invariant_samples_violated": sum(v[1] for m in rt.invariants.values()
                                          for v in m.values()),
        "invariants": {n: {m: {"samples": v[0], "violated": v[1], "first_violation_s": v[2]}
                           for m, v in sorted(rt.invariants[n].items())} for n in names},
        "monitor_log": [{"time": v.time, "event": v.event, "rejected_by": v.rejected_by}
                        for v in rt.monitor.log[:20]],
        "events_total": len(trace),
        "events": {n: dict(sorted(events_per[n].items())) for n in names},
        "b3_visits": b3,
        "time_in_mode_s": {n: {m: round(v, 6) for m, v in sorted(mode_time[n].items())}
                           for n in names},
        "final_modes": {r.name: r.mode_name for r in rt.robots},
        "supervisor_states": rt.bank.state_names(),
        "min_robot_robot_distance_m": None if math.isinf(stats.min_rr)
        else round(stats.min_rr, 4),
        "min_robot_obstacle_distance_m": None if math.isinf(stats.min_ro)
        else round(stats.min_ro, 4),
        "formation": fstats,
    }
