"""The hierarchical runtime without physics: generator, enabling, executive, edge-triggered
guards, monitors, control terms (hshc.sim.loop.runtime on a tiny hand-made two-robot team)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hshc.des import Automaton
from hshc.model import load_model
from hshc.sim.loop.runtime import HybridRobot, Monitor, Runtime, SupervisorBank

BOT = """\
kind: hybrid_automaton
name: Bot
variables:
  - {name: x, unit: m, source: body.x}
  - {name: tau, unit: s, initial: 0.0, source: clock}
parameters:
  T: {value: 1.0, unit: s}
signals:
  - {name: near, type: bool, source: lidar.near}
  - {name: want_go, type: bool, source: ask.go}
  - {name: want_stop, type: bool, source: ask.stop}
  - {name: want_keep, type: bool, source: ask.keep}
events:
  - {name: go, controllable: true}
  - {name: stop, controllable: true}
  - {name: keep_mission, controllable: true, control: [u_tracking]}
  - {name: bump, controllable: false}
  - {name: time_out, controllable: false}
states:
  - {name: S0, initial: true, marked: true, flow: {controller: park}}
  - {name: S1, flow: {controller: drive, terms: [u_obstacle]}}
transitions:
  - {from: S0, event: go, to: S1, reset: {tau: 0}}
  - {from: S1, event: stop, to: S0}
  - {from: S1, event: keep_mission, to: S1}
  - {from: S1, event: bump, to: S1, guard: "near"}
  - {from: S1, event: time_out, to: S0, guard: "tau >= T"}
generator:
  - {event: keep_mission, in: [S1], when: want_keep, priority: 0}
  - {event: go, when: want_go, priority: 1}
  - {event: stop, when: want_stop, priority: 2}
"""

EVENTS = ["go", "stop", "keep_mission", "bump", "time_out"]
CTRL = ["go", "stop", "keep_mission"]
TRANS = [
    ("S0", "go", "S1"),
    ("S1", "stop", "S0"),
    ("S1", "keep_mission", "S1"),
    ("S1", "bump", "S1"),
    ("S1", "time_out", "S0"),
]


@pytest.fixture(scope="module")
def hybrid(tmp_path_factory):
    p = Path(tmp_path_factory.mktemp("bot")) / "bot.yaml"
    p.write_text(BOT)
    return load_model(p)


def _robot(name, hybrid):
    comp = Automaton.from_lists(
        name,
        ["S0", "S1"],
        [f"{name}.{e}" for e in EVENTS],
        [(a, f"{name}.{e}", b) for a, e, b in TRANS],
        "S0",
        ["S0"],
        controllable=[f"{name}.{e}" for e in CTRL],
    )
    return HybridRobot(name, comp, hybrid, {e: f"{name}.{e}" for e in EVENTS})


def _mutex():
    """Only one robot may be in S1: r1.go / r2.go exclusive until that robot stops."""
    ev = ["r1.go", "r1.stop", "r2.go", "r2.stop", "r1.time_out", "r2.time_out"]
    return Automaton.from_lists(
        "MUTEX",
        ["free", "r1", "r2"],
        ev,
        [
            ("free", "r1.go", "r1"),
            ("r1", "r1.stop", "free"),
            ("r1", "r1.time_out", "free"),
            ("free", "r2.go", "r2"),
            ("r2", "r2.stop", "free"),
            ("r2", "r2.time_out", "free"),
        ],
        "free",
        ["free"],
        controllable=["r1.go", "r1.stop", "r2.go", "r2.stop"],
    )


def _q(near=False, x=0.0, **asks):
    """Measured quantities of one robot (by source): lidar, position and what it asks for."""
    return {
        "body.x": x,
        "lidar.near": near,
        "ask.go": "go" in asks.get("a", ()),
        "ask.stop": "stop" in asks.get("a", ()),
        "ask.keep": "keep" in asks.get("a", ()),
    }


def _values(near=False, **wants):
    return {r: _q(near, a=wants.get(r, ())) for r in ("r1", "r2")}


def test_enabled_is_the_intersection_over_supervisors_that_know_the_event():
    a = Automaton.from_lists(
        "A", ["0"], ["e", "f"], [("0", "e", "0")], "0", ["0"], controllable=["e", "f"]
    )
    b = Automaton.from_lists("B", ["0"], ["e"], [], "0", ["0"], controllable=["e"])
    bank = SupervisorBank([a, b])
    assert not bank.enabled("e")  # B knows e and blocks it
    assert bank.blockers("e") == ["B"]
    assert not bank.enabled("f")  # A knows f and has no f-transition
    assert bank.enabled("g")  # nobody knows g: not their concern
    assert SupervisorBank([a]).enabled("e")


def test_executive_fires_only_enabled_events_and_in_priority(hybrid):
    r1, r2 = _robot("r1", hybrid), _robot("r2", hybrid)
    rt = Runtime([r1, r2], [_mutex()])
    fired = rt.step(0.0, 0.02, _values(r1=["go"], r2=["go"]))
    # robot order is the tie-break: r1 takes the resource, r2's go is now disabled
    assert [(f.robot, f.event, f.mode) for f in fired] == [("r1", "go", "S1")]
    assert rt.bank.state_names() == {"MUTEX": "r1"}
    assert r1.terms == ("u_obstacle",)  # S1's entry terms (go has no control)
    # the generator's priorities come from the model: keep_mission (0) before stop (2)
    fired = rt.step(0.02, 0.02, _values(r1=["stop", "keep"], r2=["go"]))
    assert [(f.robot, f.event) for f in fired] == [("r1", "keep_mission")]
    assert r1.terms == ("u_tracking",)  # the control event switched the terms
    # asked again while its terms are active: a no-op, not requested again
    assert rt.step(0.03, 0.02, _values(r1=["keep"])) == []
    # r1 releases the resource; r2 (served after r1 in the same tick) may take it
    fired = rt.step(0.04, 0.02, _values(r1=["stop"], r2=["go"]))
    assert [(f.robot, f.event) for f in fired] == [("r1", "stop"), ("r2", "go")]
    assert rt.step(0.06, 0.02, _values(r1=["go"])) == []
    assert rt.monitor.violations == 0


def test_without_supervisors_every_request_is_granted_and_the_spec_monitor_sees_it(hybrid):
    """--supervision off: the plant alone; the specification monitor counts what the
    supervisor would have prevented (the mutual exclusion, here as a specification)."""
    r1, r2 = _robot("r1", hybrid), _robot("r2", hybrid)
    rt = Runtime([r1, r2], [], specs=[_mutex()])
    fired = rt.step(0.0, 0.02, _values(r1=["go"], r2=["go"]))
    assert [(f.robot, f.event) for f in fired] == [("r1", "go"), ("r2", "go")]
    assert [(v.spec, v.robot, v.event) for v in rt.specs.log] == [("MUTEX", "r2", "r2.go")]
    assert rt.monitor.violations == 0  # the plant itself allows it


def test_one_uncontrollable_then_one_controllable_event_per_robot_and_tick(hybrid):
    r1 = _robot("r1", hybrid)
    rt = Runtime([r1], [])
    rt.step(0.0, 0.02, {"r1": _q(a=["go"])})
    fired = rt.step(0.02, 0.02, {"r1": _q(near=True, a=["keep"])})
    assert [(f.event, f.controllable) for f in fired] == [("bump", False), ("keep_mission", True)]


def test_uncontrollable_events_are_edge_triggered_and_clock_guards_work(hybrid):
    r1 = _robot("r1", hybrid)
    rt = Runtime([r1], [])
    assert rt.step(0.0, 0.02, {"r1": _q(a=["go"])})[0].event == "go"
    assert r1.clocks["tau"] == pytest.approx(0.0)  # reset by go
    vals, near = {"r1": _q()}, {"r1": _q(near=True)}
    assert [f.event for f in rt.step(0.02, 0.02, near)] == ["bump"]
    # the guard stays true: the self-loop does not fire again on every tick
    assert rt.step(0.04, 0.02, near) == []
    rt.step(0.06, 0.02, vals)  # guard false again: re-armed
    assert [f.event for f in rt.step(0.08, 0.02, near)] == ["bump"]
    fired = []
    t = 0.1
    while not fired and t < 2.0:
        fired = rt.step(t, 0.02, vals)
        t += 0.02
    assert [(f.event, f.mode, f.controllable) for f in fired] == [("time_out", "S0", False)]
    assert 1.0 <= t <= 1.2


def test_monitor_counts_an_injected_illegal_event(hybrid):
    r1, r2 = _robot("r1", hybrid), _robot("r2", hybrid)
    rt = Runtime([r1, r2], [_mutex()])
    rt.step(0.0, 0.02, _values(r1=["go"]))
    assert rt.monitor.violations == 0
    rt.inject(0.02, "r2", "go")  # MUTEX is in state r1: r2.go is illegal
    assert rt.monitor.violations == 1
    v = rt.monitor.log[0]
    assert (v.event, v.rejected_by) == ("r2.go", ["MUTEX"])


def test_monitor_rejects_events_the_plant_cannot_execute():
    g = Automaton.from_lists(
        "G",
        ["0", "1"],
        ["a", "b"],
        [("0", "a", "1"), ("1", "b", "0")],
        "0",
        ["0"],
        controllable=["a", "b"],
    )
    m = Monitor([g], [])
    assert m.observe(0.0, "a") and m.observe(0.1, "b")
    assert not m.observe(0.2, "b")  # plant is back in 0: b undefined
    assert not m.observe(0.3, "zzz")  # no component has it
    assert m.violations == 2 and m.events == 4


def test_invariants_are_checked_on_every_sample_of_the_mode(tmp_path):
    """Runtime.invariants counts samples of the current mode whose invariant is false
    (after that tick's events: the state at a jump belongs to the new mode), the time of
    the first, and names each episode (robot, mode, time)."""
    src = BOT.replace(
        "{name: S1, flow: {controller: drive, terms: [u_obstacle]}}",
        '{name: S1, flow: {controller: drive}, invariant: "x <= 1"}',
    )
    p = tmp_path / "bot.yaml"
    p.write_text(src)
    r1 = _robot("r1", load_model(p))
    rt = Runtime([r1], [])
    rt.step(0.0, 0.02, {"r1": _q(x=0.5)})  # S0: no invariant
    assert rt.invariants["r1"] == {}
    rt.step(0.02, 0.02, {"r1": _q(x=5.0, a=["go"])})  # the jump's state is S1's
    for k, x in enumerate([0.5, 2.0, 3.0, 0.0]):
        rt.step(0.04 + 0.02 * k, 0.02, {"r1": _q(x=x)})
    assert rt.invariants["r1"] == {"S1": [5, 3, 0.02]}
    assert [(b.robot, b.mode, b.time) for b in rt.breaches] == [
        ("r1", "S1", 0.02),
        ("r1", "S1", 0.06),
    ]
