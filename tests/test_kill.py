"""Issue 11, class 8: killing ``synth``, ``review`` or ``simulate`` at any moment leaves nothing.

Each command runs as a real process (``python -m hshc.cli``) with a marker in its
environment, over an output folder that holds the set of an earlier run.  It gets
SIGTERM at moments drawn from a seeded generator over its whole run time; afterwards

* no process with the marker is left (plot helpers, git, anything forked),
* no staging folder or temporary file is left in the output folder, and no
  ``hshc-review-*`` folder in its private temporary folder,
* the output folder holds exactly the earlier set or exactly the new one.

A SIGKILL cannot be handled, but the plot helpers still end (they die with their
parent), which the last test checks.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from builders import git as _git

REPO = Path(__file__).resolve().parents[1]
FACTORY = "models/factory/factory.yaml"
HAVE_SIM = importlib.util.find_spec("pybullet") is not None


def digest(folder: Path) -> dict[str, str]:
    if not folder.exists():
        return {}
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def marked_processes(marker: str) -> list[int]:
    """Pids of live processes whose environment carries ``marker``."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            env = (d / "environ").read_bytes()
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if f"HSHC_KILL_TEST={marker}".encode() in env.split(b"\0") and state != "Z":
            found.append(int(d.name))
    return found


def start(args: list[str], cwd: Path, tmp: Path, marker: str) -> subprocess.Popen:
    env = {**os.environ, "HSHC_KILL_TEST": marker, "TMPDIR": str(tmp)}
    return subprocess.Popen(
        [sys.executable, "-m", "hshc.cli", *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def full_run(args: list[str], cwd: Path, tmp: Path) -> float:
    t0 = time.monotonic()
    p = start(args, cwd, tmp, "full-" + uuid.uuid4().hex)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 0, err.decode()
    return time.monotonic() - t0


def kill_at(
    args: list[str], cwd: Path, tmp: Path, delay: float, sig: int = signal.SIGTERM
) -> tuple[int, str]:
    marker = uuid.uuid4().hex
    p = start(args, cwd, tmp, marker)
    time.sleep(delay)
    p.send_signal(sig)
    try:  # a helper that outlives the run keeps stderr open
        _, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail(
            f"stderr still open 30 s after {signal.Signals(sig).name} at {delay:.2f} s: "
            "a child process outlived the run"
        )
    t0 = time.monotonic()
    deadline = t0 + 10
    while marked_processes(marker) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = marked_processes(marker)
    if os.environ.get("KILL_DEBUG"):
        print(
            f"{args[0]} {signal.Signals(sig).name} at {delay:.2f}: rc={p.returncode} "
            f"gone after {time.monotonic() - t0:.2f} s"
        )
    for pid in left:  # do not leave them to the rest of the suite
        os.kill(pid, signal.SIGKILL)
    assert not left, f"processes left after {signal.Signals(sig).name} at {delay:.2f} s: {left}"
    text = err.decode(errors="replace")
    assert "Traceback" not in text, text
    return p.returncode, text


def no_debris(out: Path, tmp: Path) -> None:
    if out.exists():
        junk = [
            p.name
            for p in out.iterdir()
            if p.name.startswith(".hshc-stage-") or p.name.endswith(".tmp")
        ]
        assert not junk, junk
    assert not list(tmp.iterdir()), sorted(p.name for p in tmp.iterdir())


@pytest.fixture
def project(tmp_path: Path) -> Path:
    root = tmp_path / "proj"
    for sub in ("models/factory", "specs/factory"):
        shutil.copytree(REPO / sub, root / sub)
    (root / "pyproject.toml").write_text("", encoding="utf-8")
    return root


def moments(seed: int, n: int, span: float) -> list[float]:
    """``n`` seeded moments over a run of ``span`` seconds, most after the imports."""
    rng = random.Random(seed)
    return sorted(rng.uniform(0.25 * span, 1.05 * span) for _ in range(n))


def test_killing_synth_leaves_the_old_or_the_new_set(project, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = project / "o"
    old_args = ["synth", FACTORY, "--out", "o", "--mode", "monolithic"]
    new_args = ["synth", FACTORY, "--out", "o", "-p", "n_m2=3", "--svg"]
    full_run(old_args, project, tmp)
    old = digest(out)
    span = full_run(new_args, project, tmp)
    new = digest(out)
    assert old != new
    outcomes = set()
    for delay in moments(11, 5, span):
        shutil.rmtree(out)
        full_run(old_args, project, tmp)
        code, err = kill_at(new_args, project, tmp, delay)
        no_debris(out, tmp)
        now = digest(out)
        assert now in (old, new), f"partial set after SIGTERM at {delay:.2f} s: {sorted(now)}"
        outcomes.add("new" if now == new else "old")
        assert code in (0, 128 + signal.SIGTERM, -signal.SIGTERM), (code, err)
    assert "old" in outcomes  # the kills did land during the run


def test_killing_review_leaves_no_temporary_folder(project, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    _git(project, "init", "-q", "-b", "main")
    _git(project, "add", ".")
    _git(project, "commit", "-q", "-m", "base")
    spec = project / "specs/factory/buffer.yaml"
    spec.write_text(
        spec.read_text(encoding="utf-8").replace(
            "  - {from: full, event: m2.start, to: empty}",
            "  - {from: full, event: m2.start, to: empty}\n  - {from: empty, event: m2.start, "
            "to: empty}",
        ),
        encoding="utf-8",
    )
    _git(project, "commit", "-q", "-am", "head")
    args = ["review", "HEAD~1", "HEAD", FACTORY, "-p", "n_m2=3", "-f", "text"]
    span = full_run(args, project, tmp)
    assert not list(tmp.iterdir())
    for delay in moments(12, 4, span):
        code, err = kill_at(args, project, tmp, delay)
        no_debris(project / "nothing", tmp)
        assert code in (0, 1, 128 + signal.SIGTERM, -signal.SIGTERM), (code, err)


@pytest.mark.skipif(not HAVE_SIM, reason="needs the sim extra (pybullet)")
def test_killing_simulate_stops_the_plot_helpers(project, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "sim"
    args = ["simulate", str(REPO / "scenarios/case1.yaml"), "--out", str(out)]
    span = full_run([*args, "--max-time", "1"], project, tmp)
    first = digest(out)
    full_run([*args, "--max-time", "2"], project, tmp)
    second = digest(out)
    for delay in moments(13, 3, span):
        shutil.rmtree(out)
        full_run([*args, "--max-time", "1"], project, tmp)
        code, err = kill_at([*args, "--max-time", "2"], project, tmp, delay)
        no_debris(out, tmp)
        now = digest(out)
        # summary.json's wall-clock fields differ from run to run, and so does the
        # manifest's SHA-256 of it; the manifest's list of files must not
        changing = {"summary.json", ".hshc-manifest.json"}
        listed = json.loads((out / ".hshc-manifest.json").read_text(encoding="utf-8"))
        assert sorted(listed["commands"]["simulate"]) == sorted(
            k for k in now if k != ".hshc-manifest.json"
        )
        assert {k for k in now if k not in changing} in (
            {k for k in first if k not in changing},
            {k for k in second if k not in changing},
        )
        same = {k: v for k, v in now.items() if k not in changing}
        assert same in (
            {k: v for k, v in first.items() if k not in changing},
            {k: v for k, v in second.items() if k not in changing},
        ), delay
    # SIGKILL cannot be handled; the helpers still go, since they die with their parent
    for delay in moments(14, 2, span):
        kill_at([*args, "--max-time", "2"], project, tmp, delay, signal.SIGKILL)


def test_review_removes_folders_of_killed_reviews(project, tmp_path):
    """SIGKILL cannot be handled; the next review removes what the dead one left."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    _git(project, "init", "-q", "-b", "main")
    _git(project, "add", ".")
    _git(project, "commit", "-q", "-m", "base")
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    (tmp / f"hshc-review-{dead}-abc_123").mkdir()
    (tmp / f"hshc-review-{dead}-abc_123/leak.txt").write_text("x")
    (tmp / f"hshc-review-{os.getpid()}-live").mkdir()  # a live process's: kept
    (tmp / "hshc-review-other").mkdir()  # not ours by name: kept
    full_run(["review", "HEAD", "HEAD", FACTORY, "-f", "text"], project, tmp)
    assert sorted(p.name for p in tmp.iterdir()) == [
        f"hshc-review-{os.getpid()}-live",
        "hshc-review-other",
    ]
