"""The hierarchical runtime without physics: enabling, executive, edge-triggered guards,
monitor (hshc.sim.runtime on a tiny hand-made two-robot team)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hshc.des import Automaton
from hshc.model import load_model
from hshc.sim.runtime import HybridRobot, Monitor, Runtime, SupervisorBank

BOT = """\
kind: hybrid_automaton
name: Bot
variables:
  - {name: x, unit: m}
  - {name: tau, unit: s, initial: 0.0}
parameters:
  T: {value: 1.0, unit: s}
signals:
  - {name: near, type: bool}
events:
  - {name: go, controllable: true}
  - {name: stop, controllable: true}
  - {name: keep_mission, controllable: true}
  - {name: bump, controllable: false}
  - {name: time_out, controllable: false}
states:
  - {name: S0, initial: true, marked: true, flow: {controller: hold}}
  - {name: S1, flow: {controller: track_vp}}
transitions:
  - {from: S0, event: go, to: S1, reset: {tau: 0}}
  - {from: S1, event: stop, to: S0}
  - {from: S1, event: keep_mission, to: S1}
  - {from: S1, event: bump, to: S1, guard: "near"}
  - {from: S1, event: time_out, to: S0, guard: "tau >= T"}
"""

EVENTS = ["go", "stop", "keep_mission", "bump", "time_out"]
CTRL = ["go", "stop", "keep_mission"]
TRANS = [("S0", "go", "S1"), ("S1", "stop", "S0"), ("S1", "keep_mission", "S1"),
         ("S1", "bump", "S1"), ("S1", "time_out", "S0")]


@pytest.fixture(scope="module")
def hybrid(tmp_path_factory):
    p = Path(tmp_path_factory.mktemp("bot")) / "bot.yaml"
    p.write_text(BOT)
    return load_model(p)


def _robot(name, hybrid):
    comp = Automaton.from_lists(
        name, ["S0", "S1"], [f"{name}.{e}" for e in EVENTS],
        [(a, f"{name}.{e}", b) for a, e, b in TRANS], "S0", ["S0"],
        controllable=[f"{name}.{e}" for e in CTRL])
    return HybridRobot(name, comp, hybrid, {e: f"{name}.{e}" for e in EVENTS})


def _mutex():
    """Only one robot may be in S1: r1.go / r2.go exclusive until that robot stops."""
    ev = ["r1.go", "r1.stop", "r2.go", "r2.stop", "r1.time_out", "r2.time_out"]
    return Automaton.from_lists(
        "MUTEX", ["free", "r1", "r2"], ev,
        [("free", "r1.go", "r1"), ("r1", "r1.stop", "free"), ("r1", "r1.time_out", "free"),
         ("free", "r2.go", "r2"), ("r2", "r2.stop", "free"), ("r2", "r2.time_out", "free")],
        "free", ["free"], controllable=["r1.go", "r1.stop", "r2.go", "r2.stop"])


def _values(near=False):
    return {"r1": {"x": 0.0, "near": near}, "r2": {"x": 0.0, "near": near}}


def test_enabled_is_the_intersection_over_supervisors_that_know_the_event():
    a = Automaton.from_lists("A", ["0"], ["e", "f"], [("0", "e", "0")], "0", ["0"],
                             controllable=["e", "f"])
    b = Automaton.from_lists("B", ["0"], ["e"], [], "0", ["0"], controllable=["e"])
    bank = SupervisorBank([a, b])
    assert not bank.enabled("e")          # B knows e and blocks it
    assert bank.blockers("e") == ["B"]
    assert not bank.enabled("f")          # A knows f and has no f-transition
    assert bank.enabled("g")              # nobody knows g: not their concern
    assert SupervisorBank([a]).enabled("e")


def test_executive_fires_only_enabled_events_and_in_priority(hybrid):
    r1, r2 = _robot("r1", hybrid), _robot("r2", hybrid)
    rt = Runtime([r1, r2], [_mutex()])
    fired = rt.step(0.0, 0.02, _values(), {"r1": ["go"], "r2": ["go"]})
    # robot order is the tie-break: r1 takes the resource, r2's go is now disabled
    assert [(f.robot, f.event, f.mode) for f in fired] == [("r1", "go", "S1")]
    assert rt.bank.state_names() == {"MUTEX": "r1"}
    # 'stop' is not in PRIORITY, keep_mission is: the executive picks keep_mission
    fired = rt.step(0.02, 0.02, _values(), {"r1": ["stop", "keep_mission"], "r2": ["go"]})
    assert [(f.robot, f.event) for f in fired] == [("r1", "keep_mission")]
    # r1 releases the resource; r2 (served after r1 in the same tick) may take it
    fired = rt.step(0.04, 0.02, _values(), {"r1": ["stop"], "r2": ["go"]})
    assert [(f.robot, f.event) for f in fired] == [("r1", "stop"), ("r2", "go")]
    assert rt.step(0.06, 0.02, _values(), {"r1": ["go"]}) == []
    assert rt.monitor.violations == 0


def test_uncontrollable_events_are_edge_triggered_and_clock_guards_work(hybrid):
    r1 = _robot("r1", hybrid)
    rt = Runtime([r1], [])
    vals = {"r1": {"x": 0.0, "near": False}}
    assert rt.step(0.0, 0.02, vals, {"r1": ["go"]})[0].event == "go"
    assert r1.clocks["tau"] == pytest.approx(0.0)   # reset by go
    near = {"r1": {"x": 0.0, "near": True}}
    assert [f.event for f in rt.step(0.02, 0.02, near, {})] == ["bump"]
    # the guard stays true: the self-loop does not fire again on every tick
    assert rt.step(0.04, 0.02, near, {}) == []
    rt.step(0.06, 0.02, vals, {})              # guard false again: re-armed
    assert [f.event for f in rt.step(0.08, 0.02, near, {})] == ["bump"]
    fired = []
    t = 0.1
    while not fired and t < 2.0:
        fired = rt.step(t, 0.02, vals, {})
        t += 0.02
    assert [(f.event, f.mode, f.controllable) for f in fired] == [("time_out", "S0", False)]
    assert 1.0 <= t <= 1.2


def test_monitor_counts_an_injected_illegal_event(hybrid):
    r1, r2 = _robot("r1", hybrid), _robot("r2", hybrid)
    rt = Runtime([r1, r2], [_mutex()])
    rt.step(0.0, 0.02, _values(), {"r1": ["go"]})
    assert rt.monitor.violations == 0
    rt.inject(0.02, "r2", "go")                 # MUTEX is in state r1: r2.go is illegal
    assert rt.monitor.violations == 1
    v = rt.monitor.log[0]
    assert (v.event, v.rejected_by) == ("r2.go", ["MUTEX"])


def test_monitor_rejects_events_the_plant_cannot_execute():
    g = Automaton.from_lists("G", ["0", "1"], ["a", "b"], [("0", "a", "1"), ("1", "b", "0")],
                             "0", ["0"], controllable=["a", "b"])
    m = Monitor([g], [])
    assert m.observe(0.0, "a") and m.observe(0.1, "b")
    assert not m.observe(0.2, "b")              # plant is back in 0: b undefined
    assert not m.observe(0.3, "zzz")            # no component has it
    assert m.violations == 2 and m.events == 4


def test_invariants_are_checked_on_every_sample_of_the_mode(tmp_path):
    """Runtime.invariants counts samples of the current mode whose invariant is false
    (before that tick's events), and the time of the first."""
    src = BOT.replace("{name: S1, flow: {controller: track_vp}}",
                      '{name: S1, flow: {controller: track_vp}, invariant: "x <= 1"}')
    p = tmp_path / "bot.yaml"
    p.write_text(src)
    r1 = _robot("r1", load_model(p))
    rt = Runtime([r1], [])
    rt.step(0.0, 0.02, {"r1": {"x": 5.0, "near": False}}, {"r1": ["go"]})  # S0: no inv.
    assert rt.invariants["r1"] == {}
    for k, x in enumerate([0.5, 2.0, 3.0, 0.0]):
        rt.step(0.02 * (k + 1), 0.02, {"r1": {"x": x, "near": False}}, {})
    assert rt.invariants["r1"] == {"S1": [4, 2, 0.04]}
