"""Byte-identical outputs across processes with different hash seeds (issue 14: comparing
two calls in one process cannot catch iteration over a set or dict of strings whose
order depends on PYTHONHASHSEED)."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(args: list[str], cwd: Path, seed: str) -> None:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run(
        [sys.executable, "-m", "hshc.cli", *args],
        cwd=cwd,
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=600,
    )


def _files(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_synth_outputs_do_not_depend_on_the_hash_seed(tmp_path):
    for seed in ("1", "2"):
        _run(
            ["synth", str(ROOT / "models" / "field_team.yaml"), "--out", str(tmp_path / seed)],
            ROOT,
            seed,
        )
    a, b = _files(tmp_path / "1"), _files(tmp_path / "2")
    assert a.keys() == b.keys() and "report.txt" in a
    assert [k for k in a if a[k] != b[k]] == []


@pytest.mark.skipif(importlib.util.find_spec("pybullet") is None, reason="needs pybullet")
def test_simulate_outputs_do_not_depend_on_the_hash_seed(tmp_path):
    for seed in ("1", "3"):
        _run(
            [
                "simulate",
                str(ROOT / "scenarios" / "case1.yaml"),
                "--out",
                str(tmp_path / seed),
                "--max-time",
                "60",
                "--no-plots",
            ],
            ROOT,
            seed,
        )
    a, b = _files(tmp_path / "1"), _files(tmp_path / "3")
    for name in ("trace.csv", "telemetry.csv"):
        assert a[name] == b[name], name
    sa, sb = (json.loads(x["summary.json"]) for x in (a, b))
    for k in ("wall_time_s", "real_time_factor"):
        sa.pop(k), sb.pop(k)
    assert sa == sb
