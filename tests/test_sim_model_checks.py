"""What the simulator needs from a hybrid model is checked with located errors: the
generator's rules, control inputs, controllers and terms of the registry, sources."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from hshc.model import ModelError, load_model
from hshc.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def _bad_model(tmp_path: Path, old: str, new: str) -> Path:
    p = tmp_path / "uav.yaml"
    src = (ROOT / "models" / "uav.yaml").read_text()
    assert old in src
    p.write_text(src.replace(old, new, 1))
    return p


def _messages(exc: ModelError) -> list[str]:
    return [str(d) for d in exc.diagnostics]


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "{event: land, in: [A3]",
            "{event: lnad, in: [A3]",
            "generator requests unknown event 'lnad' (did you mean 'land'?)",
        ),
        (
            "{event: land, in: [A3]",
            "{event: detect_free, in: [A3]",
            "generator requests 'detect_free', which is uncontrollable",
        ),
        ("{event: land, in: [A3]", "{event: land, in: [A9]", "unknown mode 'A9'"),
        (
            'when: "mission_finished", priority: 1',
            'when: "mision_finished", priority: 1',
            "unknown name 'mision_finished' (did you mean 'mission_finished'?)",
        ),
        (
            'label: "α24", priority: 0,',
            'label: "α24", priority: 0, control: [u_obstacle],',
            "event 'detect_obstacle' is uncontrollable: "
            "only controllable events are control inputs",
        ),
    ],
)
def test_generator_and_control_errors_are_located(tmp_path, old, new, message):
    with pytest.raises(ModelError) as e:
        load_model(_bad_model(tmp_path, old, new))
    msgs = _messages(e.value)
    assert any(message in m for m in msgs), msgs
    assert all(m.startswith(str(tmp_path / "uav.yaml") + ":") for m in msgs)


def _scenario_with(tmp_path: Path, old: str, new: str) -> Path:
    for d in ("models", "specs", "scenarios"):
        shutil.copytree(ROOT / d, tmp_path / d)
    (tmp_path / ".hshc-project").write_text("")  # the top of the copied project
    p = tmp_path / "models" / "uav.yaml"
    src = p.read_text()
    assert old in src
    p.write_text(src.replace(old, new, 1))
    return tmp_path / "scenarios" / "case1.yaml"


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "flow: {controller: motors_off}",
            "flow: {controller: park}",
            "mode 'A1': controller 'park' does not drive a quadrotor body (known: motors_off, "
            "quadrotor)",
        ),
        (
            'control: [u_station], description: "Take off',
            'control: [u_formation], description: "Take off',
            "event 'take_off' leads to mode 'A3', whose controller 'quadrotor' has no term "
            "'u_formation'",
        ),
        (
            "source: body.z,",
            "source: body.height,",
            "h: source 'body.height' is not measured on a quadrotor body",
        ),
        (
            "source: lidar.min_range,",
            "",
            "'obstacle_distance' is read by a guard, invariant, reset or generator rule but has "
            "no 'source'",
        ),
        (
            'tracking_gain: "k_u", obstacle_range: "D_o"',
            'tracking_gain: "k_u + h", obstacle_range: "D_o"',
            "flow parameter 'tracking_gain' must be constant",
        ),
    ],
)
def test_what_the_simulator_cannot_run_is_a_located_error(tmp_path, old, new, message):
    with pytest.raises(ModelError) as e:
        load_scenario(_scenario_with(tmp_path, old, new))
    msgs = _messages(e.value)
    assert any(message in m for m in msgs), msgs
    assert any(
        m.startswith(str(tmp_path / "models" / "uav.yaml") + ":")
        and not m.startswith(str(tmp_path / "models" / "uav.yaml") + ":1:1:")
        for m in msgs
        if message in m
    ), msgs


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "bounds: [0.0, -7.0, 18.0, 7.0]",
            "bounds: [-1e300, -1e300, 1e300, 1e300]",
            ":14:11: bounds [-1e+300, -1e+300, 1e+300, 1e+300]: a coordinate beyond 100000 m",
        ),
        (
            "survey_spacing: 5.0",
            "survey_spacing: 0.000001",
            ":24:19: survey_spacing 1e-06 m gives 1.4e+07 survey lines over the field",
        ),
        (
            "rates: {physics_hz: 250, control_hz: 50}",
            "rates: {physics_hz: 250, control_hz: 50}\nmap: {resolution: 0.0001}",
            "the occupancy map would have 2.52e+10 cells (at most 25,000,000)",
        ),
    ],
)
def test_sizes_a_run_derives_from_a_scenario_are_bounded(tmp_path, old, new, message):
    """issue 11, class 1: a scenario that validates must not run out of memory."""
    src = (ROOT / "scenarios" / "case2.yaml").read_text()
    assert old in src
    p = tmp_path / "scenarios" / "big.yaml"
    p.parent.mkdir()
    for d in ("models", "specs"):
        shutil.copytree(ROOT / d, tmp_path / d)
    (tmp_path / ".hshc-project").write_text("")
    p.write_text(src.replace(old, new, 1))
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    msgs = _messages(e.value)
    assert any(m.startswith(str(p)) and message in m for m in msgs), msgs


def test_model_parameters_declare_their_ranges():
    for f in ("uav.yaml", "ugv.yaml"):
        m = load_model(ROOT / "models" / f)
        assert all(p.min == 0 for p in m.file.parameters.values()), f


def test_an_empty_supervisor_synthesized_in_process_is_exit_2(tmp_path):
    """issue 11, class 1: a spec with no marked state gives an empty supervisor; simulate
    says so (exit 2) instead of an IndexError."""
    pytest.importorskip("pybullet")
    from typer.testing import CliRunner

    from hshc.cli import app

    for d in ("models", "specs", "scenarios"):
        shutil.copytree(ROOT / d, tmp_path / d)
    (tmp_path / ".hshc-project").write_text("")
    spec = tmp_path / "specs" / "h_b2.yaml"
    spec.write_text(spec.read_text().replace("marked: true", "marked: false"))
    r = CliRunner().invoke(
        app,
        [
            "simulate",
            str(tmp_path / "scenarios" / "case1.yaml"),
            "--out",
            str(tmp_path / "o"),
            "--no-plots",
        ],
    )
    assert r.exit_code == 2, r.output
    assert "supervisor S_B2 is empty" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "o").exists()
