"""Checks of issue 14's finished points that no other test pins down: the simulation tests
skip (not fail) without PyBullet, and the CLI turns any HshcError into exit code 2."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]

#: Runs pytest's collection with ``import pybullet`` failing, as on a machine without it.
_NO_PYBULLET = textwrap.dedent("""
    import sys

    # what a machine without the sim extra looks like to import and to find_spec
    sys.modules["pybullet"] = None
    sys.modules["pybullet_data"] = None
    import pytest
    sys.exit(pytest.main(["--collect-only", "-q", "-p", "no:cacheprovider", *sys.argv[1:]]))
""")


def test_the_simulation_tests_are_skipped_without_pybullet():
    """Collection must not error (importorskip), so a machine without the sim extra runs
    the rest of the suite."""
    files = sorted(str(p) for p in (ROOT / "tests").glob("test_sim_*.py"))
    files += [str(ROOT / "tests" / "test_campaign.py"), str(ROOT / "tests" / "test_determinism.py")]
    r = subprocess.run(
        [sys.executable, "-c", _NO_PYBULLET, *files],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode in (0, 5), r.stdout[-3000:] + r.stderr[-2000:]  # 5: none collected


def test_any_hshc_error_is_exit_2_without_a_traceback(monkeypatch, tmp_path):
    """One except clause for every user error: even a class the CLI has never heard of."""
    import hshc.synthesis
    from hshc.cli import app
    from hshc.errors import HshcError

    class FreshError(HshcError):
        pass

    def fail(path):
        raise FreshError(f"{path}:3:4: something the user can fix")

    monkeypatch.setattr(hshc.synthesis, "load_automaton_file", fail)
    f = tmp_path / "a.gen"
    f.write_text("<Generator>\n</Generator>\n")
    r = CliRunner().invoke(app, ["diagram", str(f), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert f"{f}:3:4: something the user can fix" in r.output
    assert "Traceback" not in r.output


def test_write_atomic_streams_chunked_content(tmp_path):
    """Found by mypy (issue 14): a function yielding chunks raised TypeError."""
    from hshc.fsio import write_atomic

    f = tmp_path / "x.txt"
    write_atomic(f, lambda: iter([b"ab", b"c\n"]))
    assert f.read_bytes() == b"abc\n"
    write_atomic(f, "text\n")
    assert f.read_text() == "text\n"
