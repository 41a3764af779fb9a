"""The hierarchical runtime of Sec. 4 without any physics: hybrid plants under supervisors.

One :meth:`Runtime.step` per control tick does, for each robot in instance order
(docs/runtime.md, "One decision per tick"):

1. clocks advance (``source: clock`` variables, ``d tau/dt = 1``);
2. CTS->DES: at most one *uncontrollable* event of the plant -- a transition from the
   current mode whose guard holds, edge-triggered (the guard was false at an earlier
   evaluation in this mode, or the mode was just entered), lowest ``priority`` first.
   Uncontrollable events are never requested and never refused;
3. the robot's event generator requests controllable events from its own mode and
   signals (:class:`hshc.sim.loop.generator.EventGenerator`);
4. the supervisors' current states give the enabled set;
5. the executive picks at most one event among requested and enabled (guards re-evaluated
   after step 2's event);
6. every executed event advances the plant, the supervisors, the closed-loop monitor and
   the specification monitor in one atomic step, performs its mission ``effect`` and,
   for a control event, switches the robot's control terms;
7. the invariant of the mode the robot is now in is evaluated on the sampled state (the
   state at the instant of the jump belongs to the new mode): a violation is counted and
   named (robot, mode, time), never enforced.

The runtime knows modes, events, guards, resets, invariants, terms and effects only from
the hybrid models; it holds no name of the paper's.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from hshc.des import Automaton
from hshc.model import HybridAutomatonModel
from hshc.sim.loop.generator import EventGenerator, PriorityExecutive
from hshc.sim.loop.supervision import Monitor, SpecMonitor, SupervisorBank
from hshc.sim.robots.signals import BODY_EFFECTS, Mission

__all__ = ["HybridRobot", "Runtime", "Firing", "SupervisorBank", "Monitor", "SpecMonitor"]

#: Sources a robot's own runtime state provides (not measured by the world).
_OWN = frozenset(
    {"mission.uploaded", "mission.loaded", "mission.active", "mission.finished", "control.active"}
)


@dataclass
class HybridRobot:
    """One robot's hybrid automaton at run time.

    Parameters
    ----------
    name : str
        Instance name.
    component : Automaton
        Its plant component over team events.
    hybrid : HybridAutomatonModel
        Guards, resets, flows, invariants, events' control and effects, generator.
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
    terms: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        hy = self.hybrid
        self.mode = self.component.initial
        self.mission = Mission()
        #: body effects (``route.replan``) executed and not yet performed by the body
        self.requests: list[str] = []
        init = hy.initial_values()
        self.clocks = {
            v.name: float(init.get(v.name, 0.0)) for v in hy.variables if v.source == "clock"
        }
        bound = [
            (v.name, v.source) for v in hy.variables if v.source is not None and v.source != "clock"
        ]
        bound += [(s.name, s.source) for s in hy.signals if s.source is not None]
        #: names read from the measured quantities, and from this robot's own state
        self.bindings = [(n, src) for n, src in bound if src not in _OWN]
        self.own = [(n, src) for n, src in bound if src in _OWN]
        self._params = dict(hy.parameters)
        self._env: dict[str, object] = dict(self._params)
        self.local = {team: local for local, team in self.event_map.items()}
        self._delta = self.component.delta()
        self._names = [self.component.state_name(i) for i in range(self.component.n_states)]
        self._eidx = {e: i for i, e in enumerate(self.component.events)}
        decl = {e.name: e for e in hy.file.events}
        self.control = {
            n: (tuple(e.control) if e.control is not None else None) for n, e in decl.items()
        }
        self.effect = {n: e.effect for n, e in decl.items()}
        self.controllable = {n: e.controllable for n, e in decl.items()}
        order = {n: (e.priority, k) for k, (n, e) in enumerate(decl.items())}
        local_of_state = {}
        for mode in range(self.component.n_states):
            mn = self._names[mode]
            outs = [n for n in decl if self.possible_from(mode, n) >= 0]
            local_of_state[mn] = (
                sorted((n for n in outs if not decl[n].controllable), key=order.__getitem__),
                [n for n in outs if decl[n].controllable],
            )
        self._by_mode = local_of_state
        self._guards = {
            (self._names.index(m), e): g for (m, e), g in hy.guards.items() if m in self._names
        }
        #: mode -> local event -> target mode; (mode, event) of self-loops without reset
        self._succ = [
            {n: t for n in decl if (t := self.possible_from(m, n)) >= 0}
            for m in range(self.component.n_states)
        ]
        self._quiet_loops = {
            (m, n)
            for m, succ in enumerate(self._succ)
            for n, t in succ.items()
            if t == m and (self._names[m], n) not in hy.resets
        }
        self.generator = EventGenerator(hy)
        flow = hy.flows.get(self.mode_name)
        self.terms = flow.terms if flow is not None else ()

    @property
    def mode_name(self) -> str:
        """Current mode."""
        return self._names[self.mode]

    @property
    def controller(self) -> str | None:
        """The current mode's controller (None: the mode declares no flow)."""
        flow = self.hybrid.flows.get(self.mode_name)
        return flow.controller if flow is not None else None

    def uncontrollable_here(self) -> list[str]:
        """Uncontrollable local events with a transition from the current mode, by priority."""
        return self._by_mode[self.mode_name][0]

    def controllable_here(self) -> list[str]:
        """Controllable local events with a transition from the current mode (file order)."""
        return self._by_mode[self.mode_name][1]

    def advance_clocks(self, dt: float) -> None:
        """Let every clock run.

        Parameters
        ----------
        dt : float
            Time step (s).
        """
        for k in self.clocks:
            self.clocks[k] += dt

    def possible_from(self, mode: int, local: str) -> int:
        """Target mode of ``local`` from ``mode``, or -1.

        Parameters
        ----------
        mode : int
        local : str
        """
        j = self._eidx.get(self.event_map.get(local, ""), -1)
        return -1 if j < 0 else int(self._delta[mode, j])

    def possible(self, local: str) -> int:
        """Target mode index of ``local`` from the current mode, or -1.

        Parameters
        ----------
        local : str
        """
        return self._succ[self.mode].get(local, -1)

    def environment(self, quantities: Mapping[str, object]) -> dict[str, object]:
        """Parameters, measured variables and signals (by their ``source``) and clocks.

        One dictionary per robot, updated in place every tick (expressions only read it).

        Parameters
        ----------
        quantities : Mapping[str, object]
        """
        env = self._env
        for name, src in self.bindings:
            if src in quantities:
                env[name] = quantities[src]
        self.refresh(env)
        return env

    def refresh(self, env: dict[str, object]) -> None:
        """Update the names of ``env`` that this robot's own state gives (mission life
        cycle, active terms, clocks): after an event, the rest is unchanged.

        Parameters
        ----------
        env : dict[str, object]
            The values of the names the expression uses.
        """
        if self.own:
            flags = self.mission.flags()
            flags["control.active"] = bool(self.terms)
            for name, src in self.own:
                env[name] = flags[src]
        env.update(self.clocks)

    def guard(self, local: str, env: Mapping[str, object]) -> bool:
        """The guard of ``local`` from the current mode (True when it has none).

        Parameters
        ----------
        local : str
        env : Mapping[str, object]
            The values of the names the expression uses.
        """
        g = self._guards.get((self.mode, local))
        return True if g is None else bool(g.evaluate(env))  # type: ignore[arg-type]

    def is_noop(self, local: str) -> bool:
        """Executing ``local`` now would change nothing: a self-loop without reset whose
        control terms are already active and whose mission effect does not act.

        Parameters
        ----------
        local : str
        """
        if (self.mode, local) not in self._quiet_loops:
            return False
        ctl = self.control.get(local)
        if ctl is not None and frozenset(ctl) != frozenset(self.terms):
            return False
        effect = self.effect.get(local)
        if effect in BODY_EFFECTS:
            return False
        return self.mission.after(effect) == self.mission.state

    def fire(self, local: str, env: Mapping[str, object]) -> None:
        """Take the transition on ``local``: resets, new mode, control terms, effect.

        Parameters
        ----------
        local : str
        env : Mapping[str, object]
            The values of the names the expression uses.
        """
        src = self.mode_name
        for var, expr in self.hybrid.resets.get((src, local), {}).items():
            if var in self.clocks:
                self.clocks[var] = float(expr.evaluate(env))  # type: ignore[arg-type]
        new = self.possible(local)
        ctl = self.control.get(local)
        if new != self.mode:
            self.entered = True
            self.armed = {}
            self.mode = new
            if ctl is None:
                flow = self.hybrid.flows.get(self.mode_name)
                ctl = flow.terms if flow is not None else ()
        if ctl is not None:
            self.terms = ctl
        effect = self.effect.get(local)
        if effect in BODY_EFFECTS:
            self.requests.append(effect)  # the body's controller performs it (actuate)
        self.mission.apply(effect)


@dataclass(frozen=True)
class Firing:
    """An executed event: robot, local and team event, mode after it, controllable, the
    supervisors whose alphabet holds it (they enabled it), the control terms after it."""

    robot: str
    event: str
    team_event: str
    mode: str
    controllable: bool
    deciders: tuple[str, ...] = ()
    terms: tuple[str, ...] = ()


@dataclass
class InvariantBreach:
    """The first sample of an episode in which a mode's invariant is false."""

    time: float
    robot: str
    mode: str


class Runtime:
    """Hybrid robots + supervisors + generator/executive + monitors, at the control rate.

    Parameters
    ----------
    robots : sequence of HybridRobot
        In a fixed order (the system's instance order); that order is the tie-break
        between robots.
    supervisors : sequence of Automaton
        Modular supervisors, one centralized supervisor, or none (the plant alone).
    specs : sequence of Automaton
        The system's specifications, for :class:`SpecMonitor`.
    executive : PriorityExecutive or RandomExecutive
        Chooses among the candidate controllable events.
    """

    def __init__(
        self,
        robots: Sequence[HybridRobot],
        supervisors: Sequence[Automaton],
        specs: Sequence[Automaton] = (),
        executive=None,
    ):
        self.robots = list(robots)
        self.bank = SupervisorBank(supervisors)
        # the monitor tracks its own copy of an on-line supervisor (it holds its state)
        own = [s if isinstance(s, Automaton) else copy.deepcopy(s) for s in supervisors]
        self.monitor = Monitor([r.component for r in self.robots], own)
        self.specs = SpecMonitor(specs)
        self.executive = executive if executive is not None else PriorityExecutive()
        #: robot -> mode -> [samples checked, samples violated, first violation time]
        self.invariants: dict[str, dict[str, list]] = {r.name: {} for r in self.robots}
        self.breaches: list[InvariantBreach] = []
        self._breaching: dict[str, bool] = {r.name: False for r in self.robots}
        #: events executed so far, and the count each robot saw at the end of its turn
        #: (a robot's decision point: an event happened since its last turn)
        self._events = 0
        self._seen: dict[str, int] = {}

    def step(
        self, time: float, dt: float, quantities: Mapping[str, Mapping[str, object]]
    ) -> list[Firing]:
        """One control tick (steps 1-7 of the module docstring) for every robot.

        Parameters
        ----------
        time : float
            Simulated time of the tick (s).
        dt : float
            Control period (s), for the clocks.
        quantities : mapping
            Robot -> source -> measured value (``body.x``, ``lidar.min_range``, ...).
        """
        out: list[Firing] = []
        for r in self.robots:
            q = quantities[r.name]
            r.advance_clocks(dt)
            before = r.mode
            env = r.environment(q)
            local = self._uncontrollable(r, env)
            if local is not None:
                out.append(self._execute(time, r, local, env))
                r.refresh(env)
            local = self._controllable(r, env)
            if local is not None:
                out.append(self._execute(time, r, local, env))
                r.refresh(env)
            self._check_invariant(time, r, env)
            self._seen[r.name] = self._events
            if r.mode == before:
                r.entered = False
        return out

    def _uncontrollable(self, r: HybridRobot, env: Mapping[str, object]) -> str | None:
        chosen = None
        for loc in r.uncontrollable_here():
            g = r.guard(loc, env)
            if not g:
                r.armed[loc] = True
            elif chosen is None and (r.armed.get(loc, False) or r.entered):
                chosen = loc
        return chosen

    def _controllable(self, r: HybridRobot, env: Mapping[str, object]) -> str | None:
        ex, bank, emap = self.executive, self.bank, r.event_map
        asked = [
            loc
            for loc in r.generator.requests(r.mode_name, env)
            if r.possible(loc) >= 0
            and not r.is_noop(loc)
            and bank.enabled(emap[loc])
            and r.guard(loc, env)
        ]
        if not ex.explores_for(r.name):
            return ex.choose(asked)
        decision = self._events != self._seen.get(r.name, -1)
        every = [
            loc for loc in r.controllable_here() if bank.enabled(emap[loc]) and r.guard(loc, env)
        ]
        return ex.choose(asked, every, decision)

    def _check_invariant(self, time: float, r: HybridRobot, env: Mapping[str, object]) -> None:
        inv = r.hybrid.invariants.get(r.mode_name)
        if inv is None:
            self._breaching[r.name] = False
            return
        rec = self.invariants[r.name].get(r.mode_name)
        if rec is None:
            rec = self.invariants[r.name][r.mode_name] = [0, 0, None]
        rec[0] += 1
        ok = bool(inv.evaluate(env))  # type: ignore[arg-type]
        if not ok:
            rec[1] += 1
            if rec[2] is None:
                rec[2] = round(time, 6)
            if not self._breaching[r.name]:
                self.breaches.append(InvariantBreach(round(time, 6), r.name, r.mode_name))
        self._breaching[r.name] = not ok

    def _execute(self, time: float, r: HybridRobot, loc: str, env: Mapping[str, object]) -> Firing:
        team = r.event_map[loc]
        self._events += 1
        self.monitor.observe(time, team)
        self.specs.observe(time, r.name, team)
        self.bank.execute(team)
        was = r.mode
        r.fire(loc, env)
        if r.mode == was:
            r.armed[loc] = False
        return Firing(
            r.name,
            loc,
            team,
            r.mode_name,
            r.controllable[loc],
            tuple(self.bank.deciders(team)),
            r.terms,
        )

    def inject(self, time: float, robot: str, local: str) -> Firing:
        """Execute ``local`` on ``robot`` bypassing the executive (tests, fault injection).

        Parameters
        ----------
        time : float
        robot : str
            The robot's name.
        local : str
        """
        r = next(x for x in self.robots if x.name == robot)
        return self._execute(time, r, local, r.environment({}))

    def complete(self) -> bool:
        """Every robot finished its mission and the closed loop rests in a marked state
        (every robot's mode and every supervisor's state marked)."""
        return (
            all(r.mission.finished_once for r in self.robots)
            and all(bool(r.component.marked[r.mode]) for r in self.robots)
            and self.bank.marked()
        )
