"""Scenario files: the shipped cases load; bad files get exact path:line:column errors."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hshc.model import ModelError
from hshc.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted((ROOT / "scenarios").glob("case*.yaml"))


def test_the_four_paper_cases_ship_and_load():
    assert [c.name for c in CASES] == ["case1.yaml", "case2.yaml", "case3.yaml", "case4.yaml"]
    for c in CASES:
        scn = load_scenario(c)
        assert scn.system.instances == ["uav", "ugv1", "ugv2"]
        assert scn.file.rates.physics_hz % 50 == 0 and scn.file.rates.control_hz == 50
    kinds = [load_scenario(c).file.mission.path.kind for c in CASES]
    assert kinds == ["circle", "circle", "straight", "straight"]
    cubes = [len(load_scenario(c).file.world.cubes) for c in CASES]
    assert cubes[0] > 0 and cubes[1] == 0 and cubes[2] > 0 and cubes[3] == 0


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    return p


def _errors(path: Path) -> list[str]:
    with pytest.raises(ModelError) as e:
        load_scenario(path)
    rel = os.path.normpath(str(path))
    return [str(d).replace(rel, "bad.yaml") for d in e.value.diagnostics]


def _case1(tmp_path: Path) -> str:
    """case1.yaml with its system path made absolute (so it loads from tmp_path)."""
    text = (ROOT / "scenarios" / "case1.yaml").read_text()
    return text.replace(
        "system: ../models/field_team.yaml", f"system: {ROOT / 'models' / 'field_team.yaml'}"
    )


def test_unknown_key_and_wrong_type_are_placed_exactly(tmp_path):
    text = _case1(tmp_path).replace("  ugv_speed: 0.4", "  ugv_speed: fast\n  colour: red")
    lines = text.splitlines()
    speed = next(i for i, x in enumerate(lines) if "ugv_speed" in x) + 1
    errs = _errors(_write(tmp_path, text))
    assert errs == [
        f"bad.yaml:{speed}:14: mission.ugv_speed: expected a number, got 'fast'",
        f"bad.yaml:{speed + 1}:3: unknown key 'colour'",
    ]


def test_rates_and_names_are_checked_against_the_team(tmp_path):
    text = (
        _case1(tmp_path)
        .replace(
            "rates: {physics_hz: 250, control_hz: 50}", "rates: {physics_hz: 240, control_hz: 50}"
        )
        .replace(
            "{instance: ugv2, start: [6.9, -5.1, 0.0]}", "{instance: ugv9, start: [6.9, -5.1, 0.0]}"
        )
    )
    lines = text.splitlines()
    rates = next(i for i, x in enumerate(lines) if x.startswith("rates:")) + 1
    ugv9 = next(i for i, x in enumerate(lines) if "ugv9" in x) + 1
    ugvs = next(i for i, x in enumerate(lines) if x.startswith("ugvs:")) + 1
    errs = _errors(_write(tmp_path, text))
    assert errs == [f"bad.yaml:{rates}:21: physics_hz 240 is not a multiple of control_hz 50"]
    text = text.replace("physics_hz: 240", "physics_hz: 250")
    errs = _errors(_write(tmp_path, text))
    assert errs == [
        f"bad.yaml:{ugvs}:1: no start pose for instance(s) ugv2 of the system",
        f"bad.yaml:{ugv9}:16: the system has no instance 'ugv9' (instances: uav, ugv1, ugv2)",
    ]


def test_start_outside_the_field_and_missing_system(tmp_path):
    text = _case1(tmp_path).replace("start: [4.0, -4.0, 0.0]", "start: [40.0, -4.0, 0.0]")
    lines = text.splitlines()
    row = next(i for i, x in enumerate(lines) if "start: [40.0" in x) + 1
    errs = _errors(_write(tmp_path, text))
    assert errs == [
        f"bad.yaml:{row}:10: UAV start [40.0, -4.0] is outside the field bounds "
        "[0.0, -7.0, 18.0, 7.0]"
    ]
    text = _case1(tmp_path).replace(str(ROOT / "models" / "field_team.yaml"), "nowhere.yaml")
    row = next(i for i, x in enumerate(text.splitlines()) if x.startswith("system:")) + 1
    errs = _errors(_write(tmp_path, text))
    assert len(errs) == 1 and errs[0].startswith(
        f"bad.yaml:{row}:9: system file 'nowhere.yaml' not found"
    )


def test_not_a_scenario(tmp_path):
    errs = _errors(_write(tmp_path, "kind: automaton\nname: x\n"))
    assert errs == [
        "bad.yaml:1:7: kind 'automaton': expected 'scenario' (use hshc "
        "synth/validate for model files)"
    ]
    errs = _errors(_write(tmp_path, "kind: scenario\nname: x\n"))
    assert errs == [f"bad.yaml:1:1: missing required key '{k}'" for k in ("system", "world")]


def test_formation_shape_is_a_scenario_choice_with_a_located_error(tmp_path):
    shapes = [load_scenario(c).file.mission.formation for c in CASES]
    assert shapes == ["column", "column", "column", "line_abreast"]  # default: column
    text = _case1(tmp_path).replace("  ugv_speed: 0.4", "  formation: wedge\n  ugv_speed: 0.4")
    row = next(i for i, x in enumerate(text.splitlines()) if "formation:" in x) + 1
    errs = _errors(_write(tmp_path, text))
    assert len(errs) == 1 and errs[0].startswith(f"bad.yaml:{row}:14: mission.formation")
    assert "wedge" in errs[0] and "line_abreast" in errs[0]
