"""What ``hshc simulate`` would refuse about a scenario's content, ``hshc validate`` finds
first, at the line (issue 29, item 6): each case through both commands."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "from hshc.cli import main; main()"]


def _project(tmp_path: Path, ugv_edit) -> Path:
    """A copy of the one-UGV team with its model edited; returns its scenario."""
    (tmp_path / ".hshc-project").write_text("")
    for d, names in (
        ("models", ["ugv.yaml", "ugv_team.yaml"]),
        ("specs", ["h_b2.yaml", "h_b3.yaml", "policies.yaml"]),
        ("scenarios", ["ugv_alone.yaml"]),
    ):
        (tmp_path / d).mkdir()
        for n in names:
            shutil.copy(ROOT / d / n, tmp_path / d / n)
    ugv = tmp_path / "models" / "ugv.yaml"
    ugv.write_text(ugv_edit(ugv.read_text()))
    return tmp_path / "scenarios" / "ugv_alone.yaml"


def _both(scn: Path, tmp_path: Path) -> tuple[subprocess.CompletedProcess, ...]:
    run = [
        [*CLI, "validate", str(scn)],
        [*CLI, "simulate", str(scn), "-o", str(tmp_path / "out"), "--no-plots", "--max-time", "2"],
    ]
    return tuple(subprocess.run(c, capture_output=True, text=True, cwd=tmp_path) for c in run)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (  # a gain the formation potential refuses (found by the docs tutorial's author)
            lambda t: t.replace('formation_gain: "k_f"', 'formation_gain: "0.0"', 1),
            r"ugv\.yaml:\d+:\d+: mode 'B2': controller 'drive': gain must be > 0, got 0\.0",
        ),
        (  # a band that does not hold the spacing
            lambda t: t.replace('spacing_max: "d_max"', 'spacing_max: "0.95"', 1),
            r"ugv\.yaml:\d+:\d+: mode 'B2': controller 'drive': .*",
        ),
    ],
)
def test_a_bad_controller_parameter_is_found_by_validate_and_simulate_alike(
    tmp_path, edit, message
):
    import re

    val, sim = _both(_project(tmp_path, edit), tmp_path)
    assert val.returncode == 2 and sim.returncode == 2, (val.stderr, sim.stderr)
    assert re.search(message, val.stdout + val.stderr), val.stdout + val.stderr
    assert re.search(message, sim.stderr), sim.stderr
    assert "Traceback" not in val.stderr + sim.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def _uav_project(tmp_path: Path, uav_edit) -> Path:
    """A copy of the paper's team with its UAV model edited; returns case 1."""
    (tmp_path / ".hshc-project").write_text("")
    for d in ("models", "specs", "scenarios"):
        shutil.copytree(ROOT / d, tmp_path / d)
    uav = tmp_path / "models" / "uav.yaml"
    uav.write_text(uav_edit(uav.read_text()))
    return tmp_path / "scenarios" / "case1.yaml"


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (  # the cruise speed limit: simulate's swarm law refused it, validate said ok
            lambda t: t.replace("v_max: {value: 2.0", "v_max: {value: 0.0", 1),
            r"uav\.yaml:\d+:\d+: mode 'A\d': controller 'quadrotor': max_speed must be > 0",
        ),
        (  # the landing speed
            lambda t: t.replace("v_land: {value: 0.8", "v_land: {value: 0.0", 1),
            r"uav\.yaml:\d+:\d+: mode 'A\d': controller 'quadrotor': max_speed must be > 0",
        ),
        (  # the obstacle potential's gain
            lambda t: t.replace("k_o: {value: 0.2", "k_o: {value: 0.0", 1),
            r"uav\.yaml:\d+:\d+: mode 'A\d': controller 'quadrotor': influence and gain",
        ),
    ],
)
def test_a_bad_quadrotor_parameter_is_found_by_validate_and_simulate_alike(tmp_path, edit, message):
    import re

    val, sim = _both(_uav_project(tmp_path, edit), tmp_path)
    assert val.returncode == 2 and sim.returncode == 2, (val.stderr, sim.stderr)
    assert re.search(message, val.stdout + val.stderr), val.stdout + val.stderr
    assert re.search(message, sim.stderr), sim.stderr
    assert "Traceback" not in val.stderr + sim.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
