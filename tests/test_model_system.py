"""Systems: instance expansion, event renaming, spec binding, and their error messages."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from hshc.model import ModelError, load_model, load_system, validate_path

ROOT = Path(__file__).resolve().parents[1]
FACTORY = ROOT / "models" / "factory" / "factory.yaml"

UAV = """\
kind: automaton
name: UAV
events:
  - {name: start_mission, controllable: false}
  - {name: land, controllable: true}
  - {name: network_connected, controllable: false}
states:
  - {name: idle, initial: true, marked: true}
  - {name: busy}
transitions:
  - {from: idle, event: start_mission, to: busy}
  - {from: busy, event: land, to: idle}
  - {from: busy, event: network_connected, to: busy}
"""

UGV = """\
kind: hybrid_automaton
name: UGV
parameters: {D_o: 1.5}
signals: [{name: obstacle_distance}]
events:
  - {name: start_mission, controllable: true}
  - {name: detect_obstacle, controllable: false}
  - {name: network_connected, controllable: false}
states:
  - {name: stationary, initial: true, marked: true}
  - {name: navigation}
transitions:
  - {from: stationary, event: start_mission, to: navigation}
  - {from: navigation, event: detect_obstacle, to: stationary,
     guard: "obstacle_distance < D_o"}
  - {from: navigation, event: network_connected, to: navigation}
"""

SPEC = """\
kind: specification
name: Together
policies: [POL1]
events: [uav.start_mission, ugv.start_mission, network_connected]
states:
  - {name: s0, initial: true, marked: true}
  - {name: s1}
transitions:
  - {from: s0, event: uav.start_mission, to: s1}
  - {from: s1, event: ugv.start_mission, to: s0}
  - {from: s1, event: network_connected, to: s1}
"""

SOLO = """\
kind: specification
name: Solo
events: [start_mission, detect_obstacle]
states:
  - {name: a, initial: true, marked: true}
  - {name: b}
transitions:
  - {from: a, event: start_mission, to: b}
  - {from: b, event: detect_obstacle, to: a}
"""

POLICIES = "kind: policies\nname: P\npolicies:\n  - {id: POL1, text: UAV first.}\n"

TEAM = """\
kind: system
name: team
parameters: {n_ugv: 2}
policies: policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv}
shared_events: [network_connected]
specifications:
  - {name: H_T, file: together.yaml, bind: {uav: uav, ugv: all}}
  - {name: "H_S{i}", file: solo.yaml, bind: {ugv: all}, for_each: ugv}
synthesis: {mode: monolithic}
"""


@pytest.fixture
def team(tmp_path: Path) -> Path:
    for name, text in [
        ("uav.yaml", UAV),
        ("ugv.yaml", UGV),
        ("together.yaml", SPEC),
        ("solo.yaml", SOLO),
        ("policies.yaml", POLICIES),
        ("team.yaml", TEAM),
    ]:
        (tmp_path / name).write_text(text)
    return tmp_path


def edit(folder: Path, name: str, old: str, new: str) -> None:
    p = folder / name
    text = p.read_text()
    assert old in text, old
    p.write_text(text.replace(old, new, 1))


# ----------------------------------------------------------------- the factory example
def test_factory_example_loads():
    S = load_system(FACTORY)
    assert S.name == "factory" and S.mode == "modular"
    assert S.instances == ["m1", "m2_1"]
    assert S.component("m1").events == ("m1.start", "m1.finish", "m1.breakdown", "m1.repair")
    assert S.component("m1").controllable_events == {"m1.start", "m1.repair"}
    (buffer,) = S.specs
    assert buffer.name == "Buffer" and buffer.policies == ("POL1", "POL2")
    assert buffer.automaton.transitions() == [
        ("empty", "m1.finish", "full"),
        ("full", "m2_1.start", "empty"),
    ]
    assert buffer.automaton.controllable_events == {"m2_1.start"}
    assert set(S.policies) == {"POL1", "POL2"}
    assert set(S.hybrid) == {"m2_1"}
    assert S.hybrid["m2_1"].parameters["work_time"] == 4.0


def test_factory_files_validate():
    assert validate_path(ROOT / "models" / "factory") == []
    assert validate_path(ROOT / "specs" / "factory") == []


def test_factory_hybrid_expressions_evaluate():
    m2 = load_model(ROOT / "models" / "factory" / "m2.yaml")
    env = m2.environment({"progress": 1.0, "part_present": True})
    assert m2.guards[("working", "finish")].evaluate(env) is True
    assert m2.flows["working"].params["rate"].evaluate(env) == 0.25
    assert m2.resets[("working", "finish")]["progress"].evaluate(env) == 0.0
    assert m2.to_automaton().events == ("start", "finish")


# ----------------------------------------------------------------- expansion
def test_count_parameter_and_override_give_instance_and_event_names(team):
    S = load_system(team / "team.yaml")
    assert S.instances == ["uav", "ugv1", "ugv2"]
    S3 = load_system(team / "team.yaml", {"n_ugv": 3})
    assert S3.instances == ["uav", "ugv1", "ugv2", "ugv3"]
    assert S3.parameters == {"n_ugv": 3}
    assert S3.groups == {"ugv": ("ugv1", "ugv2", "ugv3")}
    assert S3.component("ugv3").events == (
        "ugv3.start_mission",
        "ugv3.detect_obstacle",
        "network_connected",
    )
    assert S3.event_map["ugv2"]["start_mission"] == "ugv2.start_mission"
    assert load_system(team / "team.yaml", {"n_ugv": "1"}).instances == ["uav", "ugv1"]


def test_role_bound_to_group_expands_transitions(team):
    S = load_system(team / "team.yaml", {"n_ugv": 3})
    h = S.specs[0]
    assert h.name == "H_T" and h.policies == ("POL1",)
    assert h.automaton.events == (
        "uav.start_mission",
        "ugv1.start_mission",
        "ugv2.start_mission",
        "ugv3.start_mission",
        "network_connected",
    )
    assert sorted(h.automaton.transitions()) == [
        ("s0", "uav.start_mission", "s1"),
        ("s1", "network_connected", "s1"),
        ("s1", "ugv1.start_mission", "s0"),
        ("s1", "ugv2.start_mission", "s0"),
        ("s1", "ugv3.start_mission", "s0"),
    ]
    # controllability comes from the plants: UAV start is uncontrollable, UGV start is not
    assert h.automaton.controllable_events == {f"ugv{i}.start_mission" for i in (1, 2, 3)}


def test_for_each_replicates_a_spec_per_instance(team):
    S = load_system(team / "team.yaml", {"n_ugv": 2})
    assert [s.name for s in S.specs] == ["H_T", "H_S1", "H_S2"]
    assert S.specs[2].automaton.events == ("ugv2.start_mission", "ugv2.detect_obstacle")


def test_mode_hybrid_and_shared_events(team):
    S = load_system(team / "team.yaml")
    assert S.mode == "monolithic"
    assert S.shared_events == ("network_connected",)
    assert set(S.hybrid) == {"ugv1", "ugv2"}
    assert all("network_connected" in c.events for c in S.components)


def test_instance_parameter_override(team):
    edit(team, "team.yaml", "count: n_ugv}", "count: n_ugv, parameters: {D_o: 3.0}}")
    S = load_system(team / "team.yaml")
    assert S.hybrid["ugv1"].parameters["D_o"] == 3.0
    assert load_model(team / "ugv.yaml").parameters["D_o"] == 1.5


def test_explicit_list_binding(team):
    edit(team, "team.yaml", "ugv: all}}", "ugv: [ugv2]}}")
    S = load_system(team / "team.yaml")
    assert "ugv1.start_mission" not in S.specs[0].automaton.events
    assert "ugv2.start_mission" in S.specs[0].automaton.events


# ----------------------------------------------------------------- errors
def errors(folder: Path, parameters: dict | None = None) -> str:
    with pytest.raises(ModelError) as err:
        load_system(folder / "team.yaml", parameters)
    return "\n".join(
        f"{Path(d.path).name}:{d.line}:{d.column}: {d.message}" for d in err.value.diagnostics
    )


def test_spec_over_event_no_plant_has(team):
    edit(team, "together.yaml", "ugv.start_mission,", "ugv.start_mision,")
    edit(team, "together.yaml", "event: ugv.start_mission", "event: ugv.start_mision")
    assert errors(team) == (
        "together.yaml:4:29: event 'ugv.start_mision': instance 'ugv1' (model 'UGV') has no "
        "event 'start_mision' (did you mean 'start_mission'?)"
    )


def test_unknown_event_in_replicated_spec_is_reported_once(team):
    edit(team, "solo.yaml", "[start_mission, detect_obstacle]", "[start_mision, detect_obstacle]")
    edit(team, "solo.yaml", "event: start_mission", "event: start_mision")
    assert errors(team, {"n_ugv": 3}) == (
        "solo.yaml:3:10: event 'start_mision': instance 'ugv1' (model 'UGV') has no event "
        "'start_mision' (did you mean 'start_mission'?)"
    )


def test_unknown_policy_id(team):
    edit(team, "together.yaml", "[POL1]", "[POL7]")
    assert errors(team) == "together.yaml:3:12: unknown policy id 'POL7' (did you mean 'POL1'?)"


def test_unbound_role_and_bound_unknown_role(team):
    edit(team, "team.yaml", "{uav: uav, ugv: all}", "{uav: uav, ugb: all}")
    assert errors(team) == (
        "team.yaml:10:5: role 'ugv' of spec 'Together' is not bound; add 'ugv: <instance>' "
        "to 'bind'\n"
        "team.yaml:10:55: role 'ugb' is bound but spec 'Together' has no ugb.* events "
        "(did you mean 'ugv'?)"
    )


def test_binding_to_unknown_instance(team):
    edit(team, "team.yaml", "{uav: uav, ugv: all}", "{uav: uav, ugv: [ugv1, ugv7]}")
    assert errors(team) == "team.yaml:10:67: no instance or group 'ugv7' (did you mean 'ugv'?)"


def test_count_with_unknown_parameter_reports_once(team):
    edit(team, "team.yaml", "count: n_ugv", "count: n_ugvs")
    assert errors(team) == (
        "team.yaml:7:46: count uses unknown parameter 'n_ugvs' (did you mean 'n_ugv'?)"
    )


def test_count_must_be_a_non_negative_integer(team):
    assert errors(team, {"n_ugv": -1}) == (
        "team.yaml:7:46: count 'n_ugv' = -1 is not a non-negative integer"
    )


def test_count_has_a_limit(team):
    assert errors(team, {"n_ugv": 10**9}) == (
        "team.yaml:7:46: count 'n_ugv' = 1000000000 is more than 10000 instances"
    )


def test_unknown_parameter_override(team):
    assert errors(team, {"n_ugvs": 3}) == (
        "team.yaml:3:1: parameter override 'n_ugvs': the system has no such parameter "
        "(did you mean 'n_ugv'?)"
    )


def test_missing_model_file(team):
    edit(team, "team.yaml", "model: uav.yaml", "model: uav2.yaml")
    msg = errors(team)
    assert msg.startswith("team.yaml:6:24: file not found: ") and msg.endswith("uav2.yaml")


def test_errors_inside_a_referenced_model_are_reported_in_that_file(team):
    edit(team, "ugv.yaml", "event: detect_obstacle,", "event: detect_obstacles,")
    assert errors(team) == (
        "ugv.yaml:14:31: transition uses unknown event 'detect_obstacles' "
        "(did you mean 'detect_obstacle'?)"
    )


def test_wrong_kind_of_referenced_file(team):
    edit(team, "team.yaml", "model: uav.yaml", "model: solo.yaml")
    msg = errors(team)
    assert msg.startswith("team.yaml:6:24: ") and msg.endswith(
        "solo.yaml is a 'specification' file, expected 'automaton' or 'hybrid_automaton'"
    )


def test_spec_declares_other_controllability_than_plant(team):
    edit(
        team,
        "solo.yaml",
        "[start_mission, detect_obstacle]",
        "[{name: start_mission, controllable: false}, detect_obstacle]",
    )
    assert errors(team) == (
        "solo.yaml:3:46: event 'start_mission' is declared controllable: false but the plant "
        "event 'ugv1.start_mission' is controllable"
    )


def test_shared_event_controllability_must_agree(team):
    edit(
        team,
        "uav.yaml",
        "{name: network_connected, controllable: false}",
        "{name: network_connected, controllable: true}",
    )
    assert errors(team) == (
        "team.yaml:8:17: shared event 'network_connected' is controllable in 'uav' but "
        "uncontrollable in 'ugv1'"
    )


def test_unused_shared_event(team):
    edit(team, "team.yaml", "[network_connected]", "[network_connected, netwrk]")
    assert errors(team) == "team.yaml:8:36: shared event 'netwrk' is not an event of any instance"


def test_bare_event_needs_a_single_role(team):
    edit(team, "team.yaml", "bind: {ugv: all}, for_each: ugv", "bind: {ugv: all, uav: uav}")
    edit(team, "team.yaml", '"H_S{i}"', "H_S")
    assert errors(team) == (
        "solo.yaml:3:10: event 'start_mission' names no role and is not a shared event; "
        "write 'role.event' or bind exactly one role"
    )


def test_counted_name_needs_placeholder(team):
    edit(team, "team.yaml", '"ugv{i}"', "ugv")
    assert errors(team) == (
        "team.yaml:7:12: counted instance name 'ugv' must contain '{i}' (replaced by 1..count)"
    )


def test_not_a_system_file(team):
    with pytest.raises(ModelError, match=r"uav\.yaml:1:1: a 'automaton' file is not a system"):
        load_system(team / "uav.yaml")


def test_validate_path_expands_systems(team):
    edit(team, "together.yaml", "[POL1]", "[POL7]")
    found = validate_path(team)
    assert [(Path(d.path).name, d.line, d.column) for d in found] == [("together.yaml", 3, 12)]


def test_factory_copy_with_two_m2(tmp_path):
    shutil.copytree(ROOT / "models" / "factory", tmp_path / "models" / "factory")
    shutil.copytree(ROOT / "specs" / "factory", tmp_path / "specs" / "factory")
    (tmp_path / ".hshc-project").touch()  # the copy is a project: ../../specs is inside it
    S = load_system(tmp_path / "models" / "factory" / "factory.yaml", {"n_m2": 2})
    assert S.specs[0].automaton.n_transitions == 3
