"""The result of a run, as a typed value the outputs read (no PyBullet here).

:class:`RunLog` is what the loop (:mod:`hshc.sim.loop.tick`) records tick by tick;
:class:`RunResult` is the finished run: trace, telemetry, routes, maps, the supervisors
used, and ``summary`` (``summary.json``), built by :func:`summarize` from the log and the
runtime's monitors.  Tables, plots, media, MCAP and the replay page
(:mod:`hshc.sim.outputs.files`, :mod:`hshc.sim.outputs.recording`,
:mod:`hshc.sim.outputs.replay`) read only this.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hshc.des import Automaton
from hshc.sim.world.network import component_count

if TYPE_CHECKING:
    from hshc.sim.loop.runtime import Firing, Runtime
    from hshc.sim.world.scene import Obstacles

__all__ = ["RunResult", "RunLog", "RunInfo", "Stats", "summarize", "unfinished_text"]


@dataclass
class Stats:
    """Safety and formation bookkeeping of a run."""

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
    #: robot -> its cross-track errors (m) while it follows its route outside avoidance,
    #: from the time it is within ACQUIRED_M of its place (at the start, after avoiding)
    cross_track: dict = field(default_factory=dict)
    #: robots back in their place since they last avoided (their samples count)
    on_route: set = field(default_factory=set)

    def touching(self, t: float, now: set, names: dict[int, str]) -> None:
        """The pairs of bodies in contact at ``t`` are ``now``: count the new ones.

        Parameters
        ----------
        t : float
        now : set of (int, int)
        names : dict
            Body id -> robot name (other bodies are 'obstacle').
        """
        new = now - self.contacts
        self.collisions += len(new)
        self.contacts = now
        for a, b in sorted(new):
            self.contact_log.append(
                (round(t, 6), names.get(a, "obstacle"), names.get(b, "obstacle"))
            )

    def pair(self, d: float, formation: bool) -> None:
        """A chain pair ``d`` apart, both driving (and both in formation).

        Parameters
        ----------
        d : float
        formation : bool
        """
        self.driving.append(d)
        if formation:
            self.formation.append(d)

    def closer(self, rr: float = math.inf, ro: float = math.inf) -> None:
        """Keep the least robot-robot (``rr``) and robot-obstacle (``ro``) distances.

        Parameters
        ----------
        rr, ro : float
        """
        self.min_rr, self.min_ro = min(self.min_rr, rr), min(self.min_ro, ro)


@dataclass
class RunLog:
    """What the loop records while it runs (one per run)."""

    trace: list = field(default_factory=list)
    telemetry: list = field(default_factory=list)
    firings: list = field(default_factory=list)
    terms: dict = field(default_factory=dict)
    mode_time: dict = field(default_factory=dict)
    events_per: dict = field(default_factory=dict)
    stats: Stats = field(default_factory=Stats)
    frames: list = field(default_factory=list)
    done_at: float | None = None
    end_reason: str = "max_time"
    last_event: float = 0.0
    #: ticks between two distance queries (the sensor period)
    every: int = 1
    #: cells (K, 2) of the cubes' footprints in the map's grid
    footprint: np.ndarray | None = None
    #: (time, mapped footprint cells) of the map the first group held when it planned
    map_at_start: tuple[float, int] | None = None

    @classmethod
    def start(cls, robots: list[str], stats: Stats, every: int, footprint) -> RunLog:
        """An empty log for ``robots``.

        Parameters
        ----------
        robots : list of str
        stats : Stats
            With the robots' body ids and the bodies a contact counts with.
        every : int
            Ticks between two distance queries.
        footprint : numpy.ndarray
            The cubes' footprint cells.
        """
        return cls(
            terms={n: [] for n in robots},
            mode_time={n: {} for n in robots},
            events_per={n: {} for n in robots},
            stats=stats,
            every=every,
            footprint=footprint,
        )

    def end(self, t: float | None, reason: str) -> None:
        """The run ends (``reason``); ``t``: the mission completed then.

        Parameters
        ----------
        t : float or None
        reason : str
        """
        if t is not None:
            self.done_at = t
        self.end_reason = reason

    def events(self, t: float, fired: list[Firing]) -> None:
        """Log the tick's events.

        Parameters
        ----------
        t : float
        fired : list of Firing
        """
        if fired:
            self.last_event = t
        for fz in fired:
            self.trace.append((round(t, 6), fz.robot, fz.mode, fz.event))
            self.firings.append((round(t, 6), fz))
            per = self.events_per[fz.robot]
            per[fz.event] = per.get(fz.event, 0) + 1

    def in_mode(self, robot: str, mode: str, terms: tuple, dt: float) -> None:
        """Count ``dt`` of ``robot`` in ``mode`` with its active ``terms``.

        Parameters
        ----------
        robot, mode : str
        terms : tuple of str
        dt : float
        """
        mt = self.mode_time[robot]
        mt[mode] = mt.get(mode, 0.0) + dt
        self.terms[robot].append(terms)

    def planned(self, t: float, grid: Any) -> None:
        """A group planned its route on ``grid``: the first plan's mapped footprint.

        Parameters
        ----------
        t : float
        grid : OccupancyGrid
        """
        if self.map_at_start is not None:
            return
        fp = self.footprint
        mapped = 0 if fp is None or not len(fp) else int(grid.occupied[fp[:, 0], fp[:, 1]].sum())
        self.map_at_start = (round(t, 6), mapped)


@dataclass
class RunResult:
    """Everything a run produced (outputs are built from it by :mod:`hshc.sim.outputs.files`)."""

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
    #: robot -> the route it flew (its survey strip) or its group drove (A*'s last plan)
    routes: dict[str, np.ndarray] = field(default_factory=dict)
    #: what the loop logged (the summary's sources)
    log: RunLog | None = None
    #: with distributed execution (``--supervisors local``): every event message
    #: (:class:`hshc.sim.loop.distributed.Message`), in the order sent; None otherwise
    messages: list | None = None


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


@dataclass(frozen=True)
class RunInfo:
    """How a run was made, for its summary."""

    sim_time: float
    wall: float
    seed: int
    supervision: bool
    executive: str
    #: the formation band (m) of the first group
    band: tuple[float, float]


def unfinished(rt: Runtime, res: RunResult) -> list[dict]:
    """Why a run did not complete: each robot that ended in a mode its model does not
    mark (a task left undone), with the mode, since when it was in it and where it was.

    Parameters
    ----------
    rt : Runtime
        The run's runtime (the robots' final modes).
    res : RunResult
        Its trace and telemetry.
    """
    since: dict[str, float] = {}
    mode: dict[str, str] = {}
    for t, robot, state, _event in res.trace:
        if mode.get(robot) != state:
            mode[robot], since[robot] = state, t
    where = {row[1]: (row[2], row[3]) for row in res.telemetry}
    out = []
    for r in rt.robots:
        if bool(r.component.marked[r.mode]):
            continue
        x, y = where.get(r.name, (None, None))
        out.append(
            {
                "robot": r.name,
                "mode": r.mode_name,
                "since_s": round(since.get(r.name, 0.0), 6),
                "at": None if x is None else [round(float(x), 3), round(float(y), 3)],
            }
        )
    return out


def _tracking(stats: Stats) -> dict:
    """``summary.json``'s ``tracking``: per ground robot, its cross-track error (RMS, max)."""
    out = {}
    for n, xs in sorted(stats.cross_track.items()):
        a = np.array(xs, float)
        out[n] = {
            "samples": int(len(a)),
            "rms_m": round(float(np.sqrt(np.mean(a * a))), 4) if len(a) else None,
            "max_m": round(float(a.max()), 4) if len(a) else None,
        }
    return out


def summarize(scn, rt: Runtime, res: RunResult, log: RunLog, info: RunInfo) -> dict:
    """``summary.json`` of a finished run (without ``planning``, ``groups``, ``map``
    and ``faults``, which the run adds from its fleet and fault plan).

    Parameters
    ----------
    scn : Scenario
    rt : Runtime
        The run's runtime (monitors, invariants, supervisors' states).
    res : RunResult
    log : RunLog
    info : RunInfo
    """
    stats, mode_time, events_per, done_at = log.stats, log.mode_time, log.events_per, log.done_at
    sim_time, wall, names = info.sim_time, info.wall, res.robots
    return {
        "scenario": scn.name,
        "seed": info.seed,
        "supervision": "on" if info.supervision else "off",
        "supervisors": [a.name for a in rt.bank.automata],
        "executive": info.executive,
        "sim_time_s": sim_time,
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(sim_time / wall, 2) if wall > 0 else None,
        "physics_hz": scn.file.rates.physics_hz,
        "control_hz": scn.file.rates.control_hz,
        "mission_complete": done_at is not None,
        "end_reason": log.end_reason,
        "mission_time_s": None if done_at is None else round(done_at, 6),
        "unfinished": [] if done_at is not None else unfinished(rt, res),
        **_safety(rt, stats, names),
        "events_total": len(res.trace),
        # events of the fault subplants (the kind "fault": hshc.sim.scenario.attached_hosts)
        "fault_events": sum(1 for _t, r, _s, _e in res.trace if res.kinds.get(r) == "fault"),
        "events": {n: dict(sorted(events_per[n].items())) for n in names},
        "mode_entries": _mode_entries(res.trace, res.initial_modes),
        "time_in_mode_s": {
            n: {m: round(v, 6) for m, v in sorted(mode_time[n].items())} for n in names
        },
        "final_modes": {r.name: r.mode_name for r in rt.robots},
        "supervisor_states": rt.bank.state_names(),
        "formation": _formation(stats, info.band),
        "tracking": _tracking(stats),
        "network": _network_summary(scn, res, events_per),
    }


def _safety(rt: Runtime, stats, names: list[str]) -> dict:
    """The summary's contacts, monitor, specification and invariant violations, and
    least distances."""
    spec_log = rt.specs.log
    return {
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
        "min_robot_robot_distance_m": None if math.isinf(stats.min_rr) else round(stats.min_rr, 4),
        "min_robot_obstacle_distance_m": None
        if math.isinf(stats.min_ro)
        else round(stats.min_ro, 4),
    }


def _formation(stats, band: tuple[float, float]) -> dict:
    """The summary's formation statistics: chain-pair distances in formation, their
    error about the band's middle, and of every pair while both drive."""
    form = _stat(stats.formation, band)
    form["band_m"] = list(band)
    d = np.array(stats.formation, float)
    mid = (band[0] + band[1]) / 2
    form["error_rms_m"] = round(float(np.sqrt(np.mean((d - mid) ** 2))), 4) if len(d) else None
    form["all_driving"] = _stat(stats.driving, band)
    return form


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


def unfinished_text(s: dict) -> str:
    """Why a run did not complete, from its summary: the end reason and every robot left
    in an unmarked mode, with since when and where.

    Parameters
    ----------
    s : dict
        The run's ``summary.json``.

    Examples
    --------
    >>> unfinished_text({"end_reason": "max_time", "unfinished": [{"robot": "ugv1",
    ...     "mode": "Avoiding", "since_s": 44.7, "at": [5.5, 0.01]}]})
    'not complete (max_time): ugv1 in Avoiding since 44.70 s at (5.50, 0.01)'
    >>> print(unfinished_text({"end_reason": "max_time", "unfinished": [{"robot": "ugv3",
    ...     "mode": "Avoiding", "since_s": 73.6, "at": None}], "planning": {
    ...     "stop_keeps_clearance": False, "stop_clearance_m": 1.5}}))
    not complete (max_time): ugv3 in Avoiding since 73.60 s, no stop near the route's end
    keeps stop_clearance (1.5 m) from the mapped obstacles
    """
    parts = [
        f"{u['robot']} in {u['mode']} since {u['since_s']:.2f} s"
        + ("" if u["at"] is None else f" at ({u['at'][0]:.2f}, {u['at'][1]:.2f})")
        for u in s.get("unfinished", [])
    ]
    for g in s.get("groups") or [{"robots": None, **s.get("planning", {})}]:
        if parts and g.get("stop_keeps_clearance") is False:
            who = "" if g.get("robots") is None else f" of {', '.join(g['robots'])}"
            parts.append(
                f"no stop near the route's end{who} keeps stop_clearance "
                f"({g.get('stop_clearance_m')} m) from the mapped obstacles"
            )
    return f"not complete ({s.get('end_reason', '')})" + (": " + ", ".join(parts) if parts else "")
