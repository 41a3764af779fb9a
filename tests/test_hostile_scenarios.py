"""Hostile scenarios (issue 24, classes 5-8): unbounded work, impossible starts, files
outside the project, and an orchard that crashed PyBullet.  Each is refused by
``hshc validate`` at its line (exit code 2) or runs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hshc.cli import app

ROOT = Path(__file__).resolve().parents[1]


def _case(tmp_path: Path, old: str = "", new: str = "", extra: str = "") -> Path:
    text = (ROOT / "scenarios" / "case1.yaml").read_text()
    text = text.replace("system: ../models/", f"system: {ROOT}/models/")
    if old:
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path / "bad.yaml"
    p.write_text(text + extra)
    return p


def _refused(path: Path) -> list[str]:
    r = CliRunner().invoke(app, ["validate", str(path)])
    assert r.exit_code == 2, r.output
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert lines and all(re.match(r".*bad\.yaml:\d+:\d+: ", x) for x in lines), lines
    return lines


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("control_hz: 50}", "control_hz: 10000000}", "control_hz 10000000 is outside"),
        ("physics_hz: 250", "physics_hz: 10000000", "physics_hz 10000000: at most"),
        ("control_hz: 50}", "control_hz: 5}", "below 20 Hz a robot moves too far"),
        ("max_time: 400.0", "max_time: 1000000000.0", "telemetry rows"),
    ],
)
def test_unbounded_rates_and_times_are_refused_at_their_line(tmp_path, old, new, message):
    assert any(message in x for x in _refused(_case(tmp_path, old, new)))


def test_a_fault_rate_that_would_never_end_is_refused(tmp_path):
    extra = "faults:\n  - {kind: lidar_noise, robot: all, rate: 1000000000.0, duration: 1.0}\n"
    assert any("onsets" in x for x in _refused(_case(tmp_path, extra=extra)))


def test_ten_thousand_cubes_and_a_dense_orchard_are_refused(tmp_path):
    cubes = "".join(
        f"    - {{center: [{1 + i % 16}.5, {-6 + i // 1000}.1]}}\n" for i in range(10_000)
    )
    p = _case(tmp_path, "  cubes:\n", "  cubes:\n" + cubes)
    assert any("10,003 cubes (at most 1,000)" in x for x in _refused(p))
    p = _case(
        tmp_path,
        "spacing: 4.0}\n      - {start: [1.0, 6.0]",
        "spacing: 0.001}\n      - {start: [1.0, 6.0]",
    )
    assert any("trees (at most" in x for x in _refused(p))


@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            "{instance: ugv1, start: [8.6, -4.0, 0.0]}",
            "{instance: ugv1, start: [12.75, -0.65, 0.0]}",
            "robot 'ugv1' starts inside the cube",
        ),
        (
            "{instance: ugv1, start: [8.6, -4.0, 0.0]}",
            "{instance: ugv1, start: [5.05, -6.0, 0.0]}",
            "robot 'ugv1' starts inside the tree trunk",
        ),
        (
            "{instance: ugv2, start: [6.9, -5.1, 0.0]}",
            "{instance: ugv2, start: [8.7, -4.1, 0.0]}",
            "robot 'ugv2' starts inside robot 'ugv1'",
        ),
        ("hover: [9.0, 0.0]", "hover: [90.0, 0.0]", "hold point [90.0, 0.0] is outside"),
        (
            "{center: [7.9, 3.0], size: 0.6}",
            "{center: [79.0, 3.0], size: 0.6}",
            "cube [79.0, 3.0] is outside",
        ),
    ],
)
def test_physically_impossible_scenarios_are_refused(tmp_path, old, new, message):
    assert any(message in x for x in _refused(_case(tmp_path, old, new))), message


def test_a_system_outside_the_project_is_refused_without_reading_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # neither the scenario's project nor the one hshc runs in
    host = Path("/etc/passwd")
    if not host.is_file():
        pytest.skip("no /etc/passwd here")
    p = _case(tmp_path, f"system: {ROOT}/models/field_team.yaml", f"system: {host}")
    lines = _refused(p)
    assert any("leaves the project folder" in x for x in lines), lines
    assert not any("root:" in x for x in lines)  # the host file's first line is not echoed


def test_an_orchard_of_more_than_16_trees_runs(tmp_path):
    """More than 16 trees crashed PyBullet (createVisualShapeArray) with a segfault."""
    p = _case(
        tmp_path,
        "spacing: 4.0}\n      - {start: [1.0, 6.0]",
        "spacing: 0.8}\n      - {start: [1.0, 6.0]",
    )
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hshc.cli",
            "simulate",
            str(p),
            "--out",
            str(out),
            "--max-time",
            "0.5",
            "--no-plots",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    assert (out / "trace.csv").is_file()
