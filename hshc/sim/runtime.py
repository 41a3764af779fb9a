"""The hierarchical runtime of Sec. 4 without any physics: supervisors, hybrid plants,
the CTS->DES event generator, the mission executive and the runtime monitor.

* :class:`SupervisorBank` keeps the current state of every modular supervisor.  An event
  is *enabled* when every supervisor whose alphabet contains it has a transition on it
  from its current state (events outside a supervisor's alphabet are not its concern).
* :class:`HybridRobot` is one robot's hybrid automaton at run time: current mode, clock
  variables (``tau``), guards and resets from :class:`hshc.model.HybridAutomatonModel`.
* CTS->DES: an uncontrollable event fires when the robot's mode has a transition on it
  and its guard over the continuous state and sensor signals holds, *edge-triggered*:
  the guard must have been false at an earlier evaluation in the same mode, or the
  mode was just entered (otherwise a self-loop such as ``receive_mission`` would fire on
  every tick while its guard stays true).
* Executive: each tick, per robot, the mission logic proposes controllable events
  (``wants``); the executive keeps those the plant can take (transition and guard) and
  every supervisor enables, and fires the first one in :data:`PRIORITY`.
* :class:`Monitor` re-checks every executed event on an independent product-state
  tracker of plant || all supervisors and counts the events outside the supervised
  language.
* Invariants: every tick, before any event, the invariant of each robot's current mode
  is evaluated on the state the mode has flowed to; :attr:`Runtime.invariants` counts
  the samples where it is false (a check of the model against the physics, not an
  enforcement: no event is forced by it).

At most one event per robot per tick (50 Hz); uncontrollable events first.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from hshc.des import Automaton
from hshc.model import HybridAutomatonModel

__all__ = [
    "PRIORITY",
    "UNCONTROLLABLE_ORDER",
    "SupervisorBank",
    "Monitor",
    "HybridRobot",
    "Runtime",
    "Firing",
]

#: Executive priority of controllable events (first = highest), local event names.
#: Safety first (POL8), then the mission steps in the order the mission needs them, then
#: the controller-(re)selection events, then the rest.
PRIORITY: tuple[str, ...] = (
    "keep_avoiding",
    "land",
    "clear_mission",
    "arm",
    "take_off",
    "start_mission",
    "keep_formation",
    "keep_mission",
    "keep_hovering",
    "return_home",
    "break_formation",
    "disarm",
)

#: Order in which simultaneously true uncontrollable guards of one robot are served.
UNCONTROLLABLE_ORDER: tuple[str, ...] = (
    "detect_obstacle",
    "detect_free",
    "network_disconnected",
    "network_connected",
    "time_out",
    "finish_mission",
    "start_mission",
    "receive_mission",
)


class SupervisorBank:
    """Current states of the modular supervisors and the enabling rule.

    Parameters
    ----------
    supervisors : sequence of Automaton
        Over team event names.

    Examples
    --------
    >>> S = Automaton.from_lists("S", ["a", "b"], ["x", "y"], [("a", "x", "b")],
    ...                          "a", ["a"], controllable=["x", "y"])
    >>> bank = SupervisorBank([S])
    >>> bank.enabled("x"), bank.enabled("y"), bank.enabled("z")
    (True, False, True)
    """

    def __init__(self, supervisors: Sequence[Automaton]):
        self.automata = list(supervisors)
        self.state = [a.initial for a in self.automata]
        self.holders: dict[str, list[tuple[int, int]]] = {}
        self._delta = [a.delta() for a in self.automata]
        for k, a in enumerate(self.automata):
            for j, e in enumerate(a.events):
                self.holders.setdefault(e, []).append((k, j))

    def enabled(self, event: str) -> bool:
        """True when no supervisor that knows ``event`` blocks it in its current state."""
        return all(self._delta[k][self.state[k], j] >= 0 for k, j in self.holders.get(event, ()))

    def blockers(self, event: str) -> list[str]:
        """Names of the supervisors disabling ``event`` now."""
        return [self.automata[k].name for k, j in self.holders.get(event, ())
                if self._delta[k][self.state[k], j] < 0]

    def execute(self, event: str) -> None:
        """Advance every supervisor that knows ``event`` (one that blocks it stays put)."""
        for k, j in self.holders.get(event, ()):
            nxt = self._delta[k][self.state[k], j]
            if nxt >= 0:
                self.state[k] = int(nxt)

    def state_names(self) -> dict[str, str]:
        """Supervisor name -> current state name."""
        return {a.name: a.state_name(s) for a, s in zip(self.automata, self.state, strict=True)}


@dataclass
class Violation:
    """An executed event outside the supervised language."""

    time: float
    event: str
    rejected_by: list[str]


class Monitor:
    """Product-state tracker of plant components || supervisors; counts illegal events.

    Parameters
    ----------
    components : sequence of Automaton
        The plant components (one per robot).
    supervisors : sequence of Automaton
        The supervisors.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1"], ["a", "b"], [("0", "a", "1"), ("1", "b", "0")],
    ...                          "0", ["0"], controllable=["a"])
    >>> S = Automaton.from_lists("S", ["s"], ["a", "b"], [("s", "b", "s")], "s", ["s"],
    ...                          controllable=["a"])
    >>> m = Monitor([G], [S])
    >>> m.observe(0.0, "a"), m.violations
    (False, 1)
    """

    def __init__(self, components: Sequence[Automaton], supervisors: Sequence[Automaton]):
        self.automata = [*components, *supervisors]
        self.state = [a.initial for a in self.automata]
        self.index: dict[str, list[tuple[int, int]]] = {}
        for k, a in enumerate(self.automata):
            for j, e in enumerate(a.events):
                self.index.setdefault(e, []).append((k, j))
        self.log: list[Violation] = []
        self.events = 0

    @property
    def violations(self) -> int:
        """Number of executed events that were not in the supervised language."""
        return len(self.log)

    def observe(self, time: float, event: str) -> bool:
        """Check and track one executed event; return whether it was legal."""
        self.events += 1
        holders = self.index.get(event, [])
        bad = [self.automata[k].name for k, j in holders if self.automata[k].succ(
            self.state[k], j) < 0]
        if not holders:
            bad = ["<no component has this event>"]
        for k, j in holders:
            nxt = self.automata[k].succ(self.state[k], j)
            if nxt >= 0:
                self.state[k] = nxt
        if bad:
            self.log.append(Violation(time, event, bad))
        return not bad


@dataclass
class HybridRobot:
    """One robot's hybrid automaton at run time.

    Parameters
    ----------
    name : str
        Instance name (``uav``).
    component : Automaton
        Its plant component over team events.
    hybrid : HybridAutomatonModel
        Guards, resets, flows (local event names).
    event_map : mapping of str to str
        Local event -> team event.
    """

    name: str
    component: Automaton
    hybrid: HybridAutomatonModel
    event_map: Mapping[str, str]
    mode: int = -1
    clocks: dict[str, float] = field(default_factory=dict)
    entered: bool = True
    armed: dict[str, bool] = field(default_factory=dict)
    kept: bool = False

    def __post_init__(self) -> None:
        self.mode = self.component.initial
        init = self.hybrid.initial_values()
        self.clocks = {v.name: float(init.get(v.name, 0.0)) for v in self.hybrid.variables
                       if v.unit == "s"}
        self.local = {team: local for local, team in self.event_map.items()}
        self._delta = self.component.delta()
        self._names = [self.component.state_name(i) for i in range(self.component.n_states)]
        self._eidx = {e: i for i, e in enumerate(self.component.events)}

    @property
    def mode_name(self) -> str:
        """Current mode (paper id, e.g. ``A3``)."""
        return self._names[self.mode]

    def advance_clocks(self, dt: float) -> None:
        """Let every clock variable run (``d tau / dt = 1``)."""
        for k in self.clocks:
            self.clocks[k] += dt

    def possible(self, local: str) -> int:
        """Target mode index of ``local`` from the current mode, or -1."""
        j = self._eidx.get(self.event_map.get(local, ""), -1)
        return -1 if j < 0 else int(self._delta[self.mode, j])

    def guard(self, local: str, env: Mapping[str, object]) -> bool:
        """The guard of ``local`` from the current mode (True when it has none)."""
        g = self.hybrid.guards.get((self.mode_name, local))
        return True if g is None else bool(g.evaluate(env))  # type: ignore[arg-type]

    def fire(self, local: str, env: Mapping[str, object]) -> None:
        """Take the transition on ``local``: resets of clock variables, new mode."""
        src = self.mode_name
        for var, expr in self.hybrid.resets.get((src, local), {}).items():
            if var in self.clocks:
                self.clocks[var] = float(expr.evaluate(env))  # type: ignore[arg-type]
        new = self.possible(local)
        if new != self.mode:
            self.entered, self.kept = True, False
            self.armed = {}
        self.mode = new


@dataclass(frozen=True)
class Firing:
    """An executed event: robot, local and team event, mode after it, controllable."""

    robot: str
    event: str
    team_event: str
    mode: str
    controllable: bool


class Runtime:
    """Supervisors + hybrid robots + executive + monitor, stepped at the control rate.

    Parameters
    ----------
    robots : sequence of HybridRobot
        In a fixed order (the system's instance order); that order is the tie-break
        between robots.
    supervisors : sequence of Automaton
        Modular supervisors (or one centralized supervisor).
    """

    def __init__(self, robots: Sequence[HybridRobot], supervisors: Sequence[Automaton]):
        self.robots = list(robots)
        self.bank = SupervisorBank(supervisors)
        self.monitor = Monitor([r.component for r in self.robots], supervisors)
        self.rank = {e: i for i, e in enumerate(PRIORITY)}
        self.urank = {e: i for i, e in enumerate(UNCONTROLLABLE_ORDER)}
        self._unc = {r.name: self._uncontrollables(r) for r in self.robots}
        self._unc_mode: dict[tuple[str, int], list[str]] = {}
        #: robot -> mode -> [samples checked, samples violated, first violation time]
        self.invariants: dict[str, dict[str, list]] = {r.name: {} for r in self.robots}

    @staticmethod
    def _uncontrollables(r: HybridRobot) -> list[str]:
        unc = [loc for loc, team in r.event_map.items()
               if team in r.component.uncontrollable_events]
        order = {e: i for i, e in enumerate(UNCONTROLLABLE_ORDER)}
        return sorted(unc, key=lambda e: (order.get(e, len(order)), e))

    def environment(self, robot: HybridRobot, values: Mapping[str, object]) -> dict:
        """Parameters, clocks and the measured ``values`` of one robot."""
        env = robot.hybrid.environment(values)  # type: ignore[arg-type]
        env.update(robot.clocks)
        return env

    def step(self, time: float, dt: float, values: Mapping[str, Mapping[str, object]],
             wants: Mapping[str, Sequence[str]]) -> list[Firing]:
        """One control tick: clocks, uncontrollable events, then the executive.

        Parameters
        ----------
        time : float
            Simulated time of the tick (s).
        dt : float
            Control period (s), for the clocks.
        values : mapping
            Robot -> variable and signal values for its guards.
        wants : mapping
            Robot -> controllable local events the mission logic would like now.
        """
        out: list[Firing] = []
        for r in self.robots:
            r.advance_clocks(dt)
            env = self.environment(r, values[r.name])
            self._check_invariant(time, r, env)
            before = r.mode
            fired = self._uncontrollable(r, env)
            if fired is None:
                fired = self._controllable(r, env, wants.get(r.name, ()))
            if fired is not None:
                out.append(self._execute(time, r, fired, env))
            if r.mode == before:
                r.entered = False
        return out

    def _check_invariant(self, time: float, r: HybridRobot, env: Mapping[str, object]) -> None:
        inv = r.hybrid.invariants.get(r.mode_name)
        if inv is None:
            return
        rec = self.invariants[r.name].get(r.mode_name)
        if rec is None:
            rec = self.invariants[r.name][r.mode_name] = [0, 0, None]
        rec[0] += 1
        if not inv.evaluate(env):  # type: ignore[arg-type]
            rec[1] += 1
            if rec[2] is None:
                rec[2] = round(time, 6)

    def _uncontrollable(self, r: HybridRobot, env: Mapping[str, object]) -> str | None:
        chosen = None
        key = (r.name, r.mode)
        cands = self._unc_mode.get(key)
        if cands is None:
            cands = self._unc_mode[key] = [x for x in self._unc[r.name] if r.possible(x) >= 0]
        for loc in cands:
            g = r.guard(loc, env)
            if not g:
                r.armed[loc] = True
            elif chosen is None and (r.armed.get(loc, False) or r.entered):
                chosen = loc
        return chosen

    def _controllable(self, r: HybridRobot, env: Mapping[str, object],
                      wants: Sequence[str]) -> str | None:
        cands = []
        for loc in wants:
            team = r.event_map.get(loc)
            if team is None or team not in r.component.controllable_events:
                continue
            if r.possible(loc) < 0 or not self.bank.enabled(team) or not r.guard(loc, env):
                continue
            cands.append(loc)
        if not cands:
            return None
        return min(cands, key=lambda e: (self.rank.get(e, len(self.rank)), e))

    def _execute(self, time: float, r: HybridRobot, loc: str, env: Mapping[str, object]
                 ) -> Firing:
        team = r.event_map[loc]
        self.monitor.observe(time, team)
        self.bank.execute(team)
        was = r.mode
        r.fire(loc, env)
        if r.mode == was:
            r.armed[loc] = False
        if loc.startswith("keep_"):
            r.kept = True
        return Firing(r.name, loc, team, r.mode_name, team in r.component.controllable_events)

    def inject(self, time: float, robot: str, local: str) -> Firing:
        """Execute ``local`` on ``robot`` bypassing the executive (tests, fault injection)."""
        r = next(x for x in self.robots if x.name == robot)
        env = self.environment(r, {})
        return self._execute(time, r, local, env)
