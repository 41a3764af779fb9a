"""hshc.api names the public Python API in one place (issue 29 item 2): every name
resolves, the docstring's table lists each, and importing it loads no simulator."""

from __future__ import annotations

import subprocess
import sys

import hshc.api as api


def test_every_public_name_resolves():
    for name in api.__all__:
        assert callable(getattr(api, name)), name


def test_the_docstring_names_every_export():
    doc = api.__doc__ or ""
    missing = [n for n in api.__all__ if f"`{n}`" not in doc]
    assert missing == []


def test_importing_the_api_loads_no_pybullet():
    code = (
        "import sys, hshc.api; "
        "print(any(m == 'pybullet' or m.startswith('hshc.sim') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_lazy_names_are_the_owners_functions():
    from hshc.sim.scenario import load_scenario

    assert api.load_scenario is load_scenario
    assert "simulate" in dir(api)
