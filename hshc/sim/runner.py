"""``simulate()``: one run of a scenario under its supervisors.

It builds the runtime (each instance's hybrid robot, the supervisors, the
specification monitors, the executive), the world and the fault plan, ticks the
:class:`~hshc.sim.loop.tick.Simulation` (five phases: sense, communicate, decide, actuate,
record) until the mission completes or the time is up, and returns the typed
:class:`~hshc.sim.result.RunResult`.  Which robot is which body and what each does come
from the scenario (``robots:``, ``missions:``); which mode runs which controller and
terms, what every guard reads and what each robot asks for, from the hybrid models.  The
run is deterministic for a given scenario and seed.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hshc.des import Automaton
from hshc.model.parse import display_path
from hshc.sim._pb import pybullet as p
from hshc.sim.errors import SimError
from hshc.sim.loop.distributed import DistributedBank
from hshc.sim.loop.generator import PriorityExecutive, RandomExecutive
from hshc.sim.loop.runtime import HybridRobot, Runtime, SupervisorBank
from hshc.sim.loop.tick import Simulation, run
from hshc.sim.result import RunInfo, RunResult, summarize
from hshc.sim.scenario import Scenario, attached_hosts
from hshc.sim.world.faults import FaultPlan
from hshc.sim.world.network import network_events
from hshc.sim.world.scene import World, orchard_obstacles

__all__ = [
    "RunResult",
    "simulate",
    "synthesize_supervisors",
    "localized_supervisors",
    "load_supervisors",
]


def synthesize_supervisors(scn: Scenario) -> list:
    """Run the system's synthesis (modular Algorithm 1 or monolithic) in process.

    Only what execution needs: the supervisors, verified nonconflicting
    (:func:`hshc.synthesis.runnable_supervisors`: identical robots are reduced by
    symmetry, so a 1 UAV + 10 UGV team takes seconds), not the report's cross-checks
    (reduced supervisors, centralized comparison), which ``hshc synth`` computes.  A
    supervisor of a large team computed on the symmetry quotient is an on-line
    supervisor (:class:`hshc.des.symmetry.SymmetricSupervisor`), which the runtime's
    :class:`~hshc.sim.loop.supervision.SupervisorBank` executes like an automaton.

    Parameters
    ----------
    scn : Scenario
        The loaded scenario.
    """
    from hshc.synthesis import runnable_supervisors, synthesize

    res = synthesize(scn.system, reduce=False, centralized=False)
    return list(runnable_supervisors(res))


def localized_supervisors(scn: Scenario) -> tuple[list, dict[str, list[Automaton]]]:
    """The system's modular supervisors and, per robot, its local controllers.

    Synthesizes like :func:`synthesize_supervisors`, then splits every supervisor into
    one local controller per robot of its local plant
    (:func:`hshc.synthesis.localization.localize_result`; a robot's events are those of
    its plant component), each checked control equivalent to its supervisor.

    Parameters
    ----------
    scn : Scenario
        The loaded scenario.

    Returns
    -------
    (list, dict)
        The supervisors (for the closed-loop monitor), and robot -> its local
        controllers, robots in instance order, controllers in supervisor order.

    Raises
    ------
    SimError
        A supervisor cannot be localized (computed on a symmetry quotient, too large)
        or its local controllers are not control equivalent to it.
    """
    from hshc.synthesis import runnable_supervisors, synthesize
    from hshc.synthesis.localization import localize_result, observation_plan

    res = synthesize(scn.system, reduce=False, centralized=False)
    sups = list(runnable_supervisors(res))
    out: dict[str, list[Automaton]] = {n: [] for n in scn.system.instances}
    locs = localize_result(res)
    for loc in locs:
        if loc.skipped is not None or not loc.equivalent:
            why = loc.skipped or "its local controllers are not control equivalent to it"
            raise SimError(f"--supervisors local: {loc.supervisor} cannot be localized: {why}")
        for c in loc.controllers:
            out[c.agent].append(c.automaton)
    for ob in observation_plan(res, locs):
        if ob.unobservable:
            raise SimError(
                f"--supervisors local: {ob.robot}'s local controllers need "
                f"{', '.join(ob.unobservable)}, declared observable: false (no robot can "
                "send it): run the supervisors centralized, or synthesize for partial "
                "observation"
            )
        if ob.missing:
            raise SimError(
                f"--supervisors local: {ob.robot}'s local controllers need "
                f"{', '.join(ob.missing)}, which the system's observation does not give it "
                f"({display_path(scn.system.path)}; hshc synth --localize lists what each "
                "robot must hear)"
            )
    return sups, out


def _distributed(scn: Scenario, sups: list, locs: dict, seed: int) -> DistributedBank:
    """The :class:`~hshc.sim.loop.distributed.DistributedBank` of a run."""
    system, f = scn.system, scn.file
    owner = {team: r for r, m in system.event_map.items() for team in m.values()}
    delay = int(round(float(f.comm.latency) * f.rates.control_hz))
    hears = {
        r: {e: link for e, link in heard.items() if e in owner}
        for r, heard in system.observation.items()
    }
    return DistributedBank(
        sups, locs, owner, attached_hosts(system), delay, f.comm.packet_loss, seed, hears
    )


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
    if [a.name for a in sups] in (["SUPER"], ["S_guards"]) or any(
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
    distributed: bool = False,
) -> RunResult:
    """Run a scenario and return its trace, telemetry and summary.

    Parameters
    ----------
    scn : Scenario
        From :func:`hshc.sim.scenario.load_scenario`.
    gui, gif : bool
        Open a PyBullet window (still deterministic); render 5 offscreen frames a second.
    seed : int, optional
        Overrides the scenario's seed (sensor noise, the random executive).
    supervisors : sequence of Automaton, optional
        Default: synthesized in process from the scenario's system.
    max_time : float, optional
        Stop before ``mission.max_time``.
    progress, inject : optional
        ``progress(sim_time, limit)`` every simulated second; ``(time, robot, event)``
        executed bypassing the executive (monitor tests).
    supervision : bool
        False: the plant alone, every controllable event enabled (an ablation).
    executive : {'priority', 'random'}
        The generators' priority choice, or a seeded uniform one (a stress test).
    bus : callable, optional
        ``bus(bank)``: the bank the runtime asks instead (``--bus zenoh``).
    distributed : bool
        One local controller per robot, events as radio messages
        (``--supervisors local``, :mod:`hshc.sim.loop.distributed`).

    Raises
    ------
    SimError
        An empty supervisor, an unknown executive, or ``distributed`` with supervisors
        given, supervision off or a bus.
    """
    wall0 = _time.perf_counter()
    run_seed = scn.file.seed if seed is None else seed
    sups, locs = _checked_supervisors(scn, supervisors, supervision, distributed, bus, executive)
    rt, dbank, hosts, specs = _runtime(scn, sups, locs, executive, run_seed, bus)
    res, sim, faults = _execute(scn, rt, hosts, run_seed, max_time, gui, gif, progress, inject)
    wall = _time.perf_counter() - wall0
    res.supervisors, res.specs = list(sups), specs
    first = sim.fleet.groups[0] if sim.fleet.groups else None
    band = first.band if first is not None else (0.0, 0.0)
    info = RunInfo(res.summary["sim_time_s"], wall, run_seed, supervision, executive, band)
    _summary(res, scn, sim, rt, info, faults, dbank)
    return res


def _execute(scn: Scenario, rt, hosts, run_seed: int, max_time, gui, gif, progress, inject):
    """Build the world and the fault plan, run the loop, close the world: the result
    (before its summary), the simulation and the faults."""
    f = scn.file
    limit = min(f.mission.max_time, max_time if max_time is not None else math.inf)
    bodies = [n for n in scn.system.instances if n not in hosts]
    faults = FaultPlan(f.faults, bodies, run_seed, limit)
    world = World(orchard_obstacles(f), f.rates.physics_hz, gui, f.rates.solver_iterations)
    try:
        sim = Simulation(
            scn, world, rt, faults, hosts, np.random.default_rng(run_seed), run_seed, inject
        )
        hooks = _hooks(sim, f, gif, gui, progress, limit)
        res = _result(scn, sim, run(sim, limit, f.mission.end_hold, f.mission.stall_time, hooks))
    finally:
        world.close()
    return res, sim, faults


def _checked_supervisors(scn: Scenario, given, supervision, distributed, bus, executive):
    """:func:`_supervisors` after checking the executive's name; refuses an empty one."""
    if executive not in EXECUTIVE_NAMES:
        raise SimError(f"unknown executive {executive!r} (choose: {', '.join(EXECUTIVE_NAMES)})")
    sups, locs = _supervisors(scn, given, supervision, distributed, bus)
    empty = [s.name for s in sups if isinstance(s, Automaton) and s.is_empty]
    if empty:
        raise SimError(
            f"supervisor {empty[0]} is empty: no behaviour of the team satisfies its "
            "specification, so there is nothing to run (see hshc synth's report)"
        )
    return sups, locs


def _runtime(scn: Scenario, sups, locs, executive: str, run_seed: int, bus):
    """The run's runtime (robots, supervisors, specification monitor, executive), with
    its bank on the bus or distributed; also the distributed bank, the hosts and the
    specifications."""
    system = scn.system
    hosts = attached_hosts(system)
    specs = [s.automaton.renamed(s.name) for s in system.specs]
    ex = PriorityExecutive() if executive == "priority" else RandomExecutive(run_seed)
    rt = Runtime(_robots(scn, hosts), sups, specs, ex)
    if bus is not None:  # issue 28: the supervisor process answers over a message bus
        rt.bank = bus(rt.bank)
    dbank = _distributed(scn, sups, locs, run_seed) if locs is not None else None
    if dbank is not None:  # issue 27: each robot its local controllers, events as messages
        rt.bank = dbank  # type: ignore[assignment]
    return rt, dbank, hosts, specs


def _robots(scn: Scenario, hosts: dict[str, str]) -> list[HybridRobot]:
    """Every instance's hybrid robot; a fault subplant, or a model with no mission
    effect, has no mission (it counts as finished)."""
    system = scn.system
    robots = [
        HybridRobot(n, system.component(n), system.hybrid[n], system.event_map[n])
        for n in system.instances
    ]
    for r in robots:
        if r.name in hosts or not any(r.effect.values()):
            r.mission.finished_once = True
    return robots


def _summary(res: RunResult, scn: Scenario, sim, rt, info, faults, dbank) -> None:
    """The run's ``summary.json``, into ``res.summary``."""
    res.summary.update(summarize(scn, rt, res, sim.log, info))
    res.summary["faults"] = faults.log()
    if dbank is not None:
        res.messages = dbank.log
        res.summary["distributed"] = dbank.summary()


def _supervisors(scn: Scenario, given, supervision: bool, distributed: bool, bus):
    """The run's supervisors, and with ``distributed`` each robot's local controllers."""
    if distributed and (given is not None or not supervision or bus is not None):
        raise SimError(
            "distributed execution synthesizes and localizes the supervisors in process; "
            "it takes no supervisors, no bus, and needs supervision on"
        )
    if distributed:
        return localized_supervisors(scn)
    if not supervision:
        return [], None
    return (list(given) if given is not None else synthesize_supervisors(scn)), None


def _hooks(sim: Simulation, f, gif: bool, gui: bool, progress, limit: float):
    """After every tick: an animation frame, a progress call, GUI pacing."""
    every = max(1, f.rates.control_hz // 5)
    start = _time.perf_counter()

    def hook(tick: int, t: float) -> None:
        if gif and tick % every == 0:
            sim.log.frames.append(_frame(sim.world, f.world.bounds))
        if progress is not None and tick % f.rates.control_hz == 0:
            progress(t, limit)
        if gui:  # pace to real time so the window can be watched (results unchanged)
            ahead = (t + sim.dt) - (_time.perf_counter() - start)
            if ahead > 0:
                _time.sleep(ahead)

    return hook


def _result(scn, sim: Simulation, ticks: int) -> RunResult:
    """The run's :class:`RunResult` from the finished simulation."""
    fleet, log = sim.fleet, sim.log
    names = fleet.names
    everyone = [*names, *sim.attached]
    first = fleet.groups[0] if fleet.groups else None
    return RunResult(
        scenario=scn.file.name,
        robots=everyone,
        kinds={**fleet.kinds(), **{n: "fault" for n in sim.attached}},
        trace=log.trace,
        telemetry=log.telemetry,
        summary={
            "sim_time_s": round(ticks * sim.dt, 6),
            "planning": _planning(first),
            "groups": [{"robots": g.names, **_planning(g)} for g in fleet.groups],
            "map": _map_summary(sim, names, fleet.ugv_names),
        },
        obstacles=sim.world.obstacles,
        bounds=tuple(scn.file.world.bounds),
        planned_path=first.planned if first is not None else None,
        survey=fleet.uavs[0].survey if fleet.uavs else np.empty((0, 3)),
        initial_modes=sim.initial,
        mode_order={n: list(sim.by_name[n].component.state_names or ()) for n in everyone},
        frames=log.frames,
        map_occupied=sim.maps.union(names).occupied.copy(),
        firings=log.firings,
        terms=log.terms,
        comm_log=sim.net.log,
        network_events={n: sorted(network_events(scn.system.hybrid[n])) for n in names},
        footprint=log.footprint,
        map_origin=sim.template.origin,
        map_resolution=sim.template.resolution,
        routes={
            **{u.name: u.survey for u in fleet.uavs},
            **{n: g.planned for g in fleet.groups for n in g.names if g.planned is not None},
        },
        log=log,
    )


def _planning(team) -> dict:
    """summary.json ``planning``: the route A* planned last, how often it replanned."""
    pts = None if team is None else team.planned
    return {
        "formation_shape": None if team is None else team.shape,
        "replans": 0 if team is None else team.replans,
        "route_points": 0 if pts is None else len(pts),
        "route_length_m": None
        if pts is None
        else round(float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()), 4),
        "stop_clearance_m": None if team is None else team.stop_clearance,
        "stop_keeps_clearance": None if team is None else team.stop_clear,
        "stop_shift_m": 0.0 if team is None else round(team.stop_shift, 4),
    }


def _map_summary(sim: Simulation, names: list[str], ugv_names: list[str]) -> dict:
    """``summary.json``'s ``map``: footprint cells of the cubes mapped when the first
    group planned its route, and at the end by the ground robots and by the whole team."""
    fp = sim.log.footprint if sim.log.footprint is not None else np.empty((0, 2), int)
    n = len(fp)

    def frac(k: int | None) -> float | None:
        return None if k is None or not n else round(k / n, 4)

    def held(who: list[str]) -> int:
        occ = sim.maps.union(who).occupied
        return int(occ[fp[:, 0], fp[:, 1]].sum()) if n and who else 0

    start = sim.log.map_at_start
    return {
        "footprint_cells": n,
        "ugv_start_s": None if start is None else start[0],
        "mapped_cells_at_ugv_start": None if start is None else start[1],
        "mapped_fraction_at_ugv_start": frac(None if start is None else start[1]),
        "mapped_fraction_end_ugvs": frac(held(ugv_names)),
        "mapped_fraction_end_team": frac(held(names)),
        "occupied_cells_end_team": int(sim.maps.union(names).occupied.sum()),
    }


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
