"""The tutorial runs (issue 29 item 3): docs/tutorial/tutorial.py, executed as a
notebook (jupytext + nbclient) in an empty folder, from the first file to a supervised
run; the notebook and the site's page docs/tutorial.md are its copies, kept in sync."""

from __future__ import annotations

import importlib.util
import json
import os
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HERE = ROOT / "docs" / "tutorial"
_spec = importlib.util.spec_from_file_location("tutorial_make", HERE / "make.py")
assert _spec and _spec.loader
make = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make)
TEXT = make.SCRIPT.read_text(encoding="utf-8")


def test_the_site_page_is_the_script():
    assert make.PAGE.read_text(encoding="utf-8") == make.page(TEXT), (
        "docs/tutorial.md is stale: run python docs/tutorial/make.py"
    )


def test_the_notebook_is_the_script():
    jupytext = pytest.importorskip("jupytext")
    nb = jupytext.read(make.NOTEBOOK)
    script = jupytext.reads(TEXT, fmt="py:percent")
    assert [(c.cell_type, c.source) for c in nb.cells] == [
        (c.cell_type, c.source) for c in script.cells
    ], "docs/tutorial/tutorial.ipynb is stale: run python docs/tutorial/make.py"


def test_the_tutorial_runs_in_an_empty_folder(tmp_path):
    """Every cell, in order, in a new kernel; a failing command or assertion fails."""
    pytest.importorskip("pybullet")
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    nb = jupytext.reads(TEXT, fmt="py:percent")
    env_path = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env_path) if p)
    t0 = time.perf_counter()
    try:
        nbclient.NotebookClient(
            nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": tmp_path}}
        ).execute()
    finally:
        os.environ["PYTHONPATH"] = env_path
    wall = time.perf_counter() - t0
    summary = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert summary["mission_complete"] and summary["spec_violations"] == 0
    assert sorted(p.name for p in tmp_path.glob("*.yaml")) == [
        "gate.yaml",
        "gate_first.yaml",
        "one_at_a_time.yaml",
        "policies.yaml",
        "rover.yaml",
        "run.yaml",
        "team.yaml",
    ]
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert errors == []
    assert wall < 60, f"the tutorial took {wall:.0f} s"


def test_the_tutorial_is_a_team_of_its_own():
    """Not the paper's: no model of the paper's team is read."""
    for name in ('uav.yaml"', 'ugv.yaml"', "field_team"):
        assert name not in TEXT
