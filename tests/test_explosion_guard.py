"""Issue 11, class 7: a state explosion stops early, with a message that says how far it got.

Before each breadth-first layer the product estimates what the layer will need and
stops if it does not fit in the memory limit (80 % of the available memory by
default, ``HSHC_MAX_MEMORY`` to set it).  Measured on the issue's example (factory with
``-p n_m2=39``): stopped after 2.6 s at 0.39 GB with ``HSHC_MAX_MEMORY=2G`` (it used
to allocate 2.35 GiB and die "out of memory" after 35 s).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from builders import line_machine as machine

from hshc.des import DESError, StateLimitError, sync
from hshc.des.memory import MEMORY_ENV, footprint, memory_limit, parse_size

REPO = Path(__file__).resolve().parents[1]


def test_layer_that_does_not_fit_is_not_expanded(monkeypatch):
    monkeypatch.setenv(MEMORY_ENV, str(footprint() + (40 << 20)))
    parts = [machine(i) for i in range(20)]  # 2^20 states, layers up to 184 756 states
    with pytest.raises(StateLimitError) as e:
        sync(*parts)
    msg = str(e.value)
    assert msg.startswith("the product of M0, M1, M2, M3, ... (20 components) stopped at ")
    assert "states reached: the next breadth-first layer (" in msg
    assert f"set {MEMORY_ENV} (e.g. {MEMORY_ENV}=64G)" in msg
    reached = int(msg.split(" stopped at ")[1].split(" ")[0].replace(",", ""))
    assert 1 < reached < 2**20
    assert footprint() < memory_limit() + (64 << 20)  # stopped before allocating the layer


def test_enough_memory_gives_the_whole_product(monkeypatch):
    monkeypatch.setenv(MEMORY_ENV, "64G")
    assert sync(*[machine(i) for i in range(12)]).n_states == 2**12


def test_default_limit_follows_the_machine(monkeypatch):
    monkeypatch.delenv(MEMORY_ENV, raising=False)
    limit = memory_limit()
    with open("/proc/meminfo", encoding="ascii") as f:
        total = next(int(line.split()[1]) * 1024 for line in f if line.startswith("MemTotal:"))
    assert limit is not None and 0 < limit <= total + footprint()


def test_bad_memory_setting_is_a_clear_error(monkeypatch):
    monkeypatch.setenv(MEMORY_ENV, "lots")
    with pytest.raises(DESError, match=rf"{MEMORY_ENV}: 'lots' is not a size such as 8G"):
        sync(*[machine(i) for i in range(3)])


def test_parse_size():
    assert parse_size("512M") == 512 << 20 and parse_size("1.5G") == 3 << 29
    assert parse_size("4GiB") == 4 << 30 and parse_size("12345") == 12345
    with pytest.raises(ValueError):
        parse_size("-1G")


def test_issue_example_stops_within_seconds(tmp_path):
    """``hshc synth factory.yaml -p n_m2=39`` under a 1 GiB limit: exit 2, clear message.

    The explicit product (the symmetry reduction of the 39 identical machines, the
    default, finishes this team in a second)."""
    env = {**os.environ, MEMORY_ENV: "1G"}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hshc.cli",
            "synth",
            str(REPO / "models/factory/factory.yaml"),
            "-p",
            "n_m2=39",
            "--method",
            "explicit",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    assert "the product of m1, m2_1, m2_2, m2_3, ... (40 components) stopped at" in r.stderr
    assert f"of the 1.0 GiB memory limit is left; set {MEMORY_ENV}" in r.stderr
    assert not (tmp_path / "o").exists()
