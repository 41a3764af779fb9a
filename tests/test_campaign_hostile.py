"""Hostile campaigns (issue 24, round two): run identity, resume that checks inputs and
outputs, located errors instead of tracebacks, Ctrl-C.  Short runs (2-30 s simulated) on
one worker; every campaign runs in a subprocess (a Dask client leaves threads behind)."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

if importlib.util.find_spec("distributed") is None or importlib.util.find_spec("pybullet") is None:
    pytest.skip("needs the campaign and sim extras", allow_module_level=True)
if importlib.util.find_spec("pyarrow") is None:
    pytest.skip("needs pyarrow (the campaign extra)", allow_module_level=True)

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "hshc.cli", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )


def _py(code: str) -> str:
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout.splitlines()[-1]


def _rows(path: Path) -> list[dict]:
    code = (
        "import json, pyarrow.parquet as pq\n"
        f"print(json.dumps(pq.read_table({str(path)!r}).to_pylist()))\n"
    )
    return json.loads(_py(code))


def _scenario_copy(dest: Path) -> Path:
    """case1.yaml at ``dest``, its system named by absolute path."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    text = CASE1.read_text()
    system = next(ln for ln in text.splitlines() if ln.startswith("system:"))
    sys_path = (CASE1.parent / system.split(":", 1)[1].strip()).resolve()
    dest.write_text(text.replace(system, f"system: {sys_path}"))
    return dest


def _assert_clean_error(r: subprocess.CompletedProcess, *needles: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr[-2000:]
    for n in needles:
        assert n in r.stderr, (n, r.stderr[-2000:])


# ------------------------------------------------------------------ class 3: run identity
def test_runs_that_looked_alike_get_their_own_folder_and_row(tmp_path):
    """The same file name in two folders, and names whose parts join to the same text
    (case1 + x-none and case1-x + none), were one folder and one row."""
    a = _scenario_copy(tmp_path / "a" / "case1.yaml")
    b = _scenario_copy(tmp_path / "b" / "case1.yaml")
    x = _scenario_copy(tmp_path / "case1-x.yaml")
    c = tmp_path / "c.yaml"
    c.write_text(
        f"kind: campaign\nname: alike\nscenarios: [{a}, {b}, {x}]\nseeds: [1]\n"
        "max_time: 2.0\nfaults:\n  - {name: none}\n  - {name: x-none}\n"
    )
    out = tmp_path / "o"
    r = _cli("campaign", str(c), "--out", str(out), "--workers", "1")
    assert r.returncode == 0, r.stderr[-3000:]
    rows = _rows(out / "results.parquet")
    ids = [row["run_id"] for row in rows]
    assert len(ids) == 6 and len(set(ids)) == 6, ids
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(ids)
    # stable across resumes: the same ids, nothing run again
    r = _cli("campaign", str(c), "--out", str(out), "--workers", "1")
    assert r.returncode == 0 and "6 already complete, 0 to run" in r.stderr, r.stderr
    assert [row["run_id"] for row in _rows(out / "results.parquet")] == ids


@pytest.mark.parametrize(
    ("body", "where", "message"),
    [
        ("scenarios: [S]\nseeds: [1, 2, 1]\n", "c.yaml:4:15:", "seed 1 is listed twice"),
        ("scenarios: [S, ./S]\nseeds: [1]\n", "c.yaml:3:16:", "is listed twice (also as"),
        (
            "scenarios: [S]\nseeds: [1]\nparameters: {n_ugv: [2, 2]}\n",
            "c.yaml:5:25:",
            "parameter n_ugv value 2 is listed twice",
        ),
    ],
)
def test_the_same_run_twice_is_a_located_error(tmp_path, body, where, message):
    _scenario_copy(tmp_path / "S")
    c = tmp_path / "c.yaml"
    c.write_text("kind: campaign\nname: twice\n" + body)
    for cmd in (["validate", str(c)], ["campaign", str(c), "--out", str(tmp_path / "o")]):
        _assert_clean_error(_cli(*cmd), f"{c}"[: -len("c.yaml")] + where, message)
    assert not (tmp_path / "o" / "runs").exists()


# ------------------------------------------------------------------ class 4: inputs
@pytest.mark.parametrize(
    "scenario", ["SELF", str(ROOT / "models" / "field_team.yaml"), "/etc/passwd"]
)
def test_a_scenario_that_is_not_one_is_a_located_error(tmp_path, scenario):
    c = tmp_path / "c.yaml"
    c.write_text(
        f"kind: campaign\nname: odd\nscenarios: [{c if scenario == 'SELF' else scenario}]\n"
        "seeds: [1]\n"
    )
    for cmd in (["validate", str(c)], ["campaign", str(c), "--out", str(tmp_path / "o")]):
        _assert_clean_error(_cli(*cmd), f"{c}:3:")


@pytest.mark.parametrize(
    ("seeds", "where"),
    [("[18446744073709551616]", ":4:9:"), ("{start: 9223372036854775807, count: 2}", ":4:")],
)
def test_seeds_beyond_64_bits_are_located_errors(tmp_path, seeds, where):
    _scenario_copy(tmp_path / "S")
    c = tmp_path / "c.yaml"
    c.write_text(f"kind: campaign\nname: big\nscenarios: [S]\nseeds: {seeds}\nmax_time: 1.0\n")
    for cmd in (["validate", str(c)], ["campaign", str(c), "--out", str(tmp_path / "o")]):
        _assert_clean_error(_cli(*cmd), f"{c}{where}")


def test_validate_runs_the_checks_campaign_runs(tmp_path):
    """A fault on a robot the scenario does not have was ok to validate and failed in
    campaign; now both say where (the campaign's fault set and the run's scenario)."""
    c = tmp_path / "c.yaml"
    c.write_text(
        f"kind: campaign\nname: v\nscenarios: [{CASE1}]\nseeds: [1]\nfaults:\n"
        "  - name: bad\n    faults: [{kind: motor_stuck, robot: ugv9, at: 1.0}]\n"
    )
    for cmd in (["validate", str(c)], ["campaign", str(c), "--out", str(tmp_path / "o")]):
        _assert_clean_error(_cli(*cmd), f"{c}:6:", "scenario.yaml:", "no robot 'ugv9'")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address", ["nonsense", "tcp://127.0.0.1:notaport", "CLOSED"])
def test_a_bad_scheduler_address_is_a_clear_error(tmp_path, address):
    address = f"tcp://127.0.0.1:{_free_port()}" if address == "CLOSED" else address
    c = tmp_path / "c.yaml"
    c.write_text(f"kind: campaign\nname: s\nscenarios: [{CASE1}]\nseeds: [1]\nmax_time: 1.0\n")
    r = _cli("campaign", str(c), "--out", str(tmp_path / "o"), "--scheduler", address)
    _assert_clean_error(r, f"--scheduler {address}")
    assert "output:" not in r.stderr
    if address.endswith(tuple("0123456789")):
        assert "cannot connect" in r.stderr


def test_a_run_that_fails_is_returned_not_raised_so_dask_does_not_retry_it(tmp_path):
    code = (
        "from hshc.campaign import run_one\n"
        f"r = run_one({str(tmp_path / 'gone.yaml')!r}, {str(tmp_path / 'o')!r}, "
        "('r', 's', 'f', ''))\n"
        "print(sorted(r), 'gone.yaml' in r['error'])\n"
    )
    assert _py(code) == "['error'] True"


def test_resume_reruns_a_run_whose_inputs_or_outputs_changed(tmp_path):
    """A changed campaign, a changed system file, a truncated trace, a missing telemetry
    and a malformed summary.json each make the run run again, and the log says why."""
    (tmp_path / ".hshc-project").touch()  # the copied models' ../specs stay inside it
    system = tmp_path / "models"
    shutil.copytree(ROOT / "models", system)
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    scn = _scenario_copy(tmp_path / "s.yaml")
    scn.write_text(
        "\n".join(
            f"system: {system / 'field_team.yaml'}" if ln.startswith("system:") else ln
            for ln in scn.read_text().splitlines()
        )
        + "\n"
    )
    c = tmp_path / "c.yaml"
    c.write_text(f"kind: campaign\nname: r\nscenarios: [{scn}]\nseeds: [1]\nmax_time: 2.0\n")
    out = tmp_path / "o"
    code = f"""import json, pathlib
from hshc.campaign import run_campaign
c, out = pathlib.Path({str(c)!r}), pathlib.Path({str(out)!r})
system = pathlib.Path({str(system / "field_team.yaml")!r})
times = []
def go():
    rows = run_campaign(c, out, workers=1)
    times.append(rows[0]["sim_time_s"])
    return out / "runs" / rows[0]["run_id"]
run = go()
c.write_text(c.read_text().replace("max_time: 2.0", "max_time: 3.0"))
go()
system.write_text(system.read_text() + "\\n# changed\\n")
go()
trace = run / "trace.csv"
trace.write_bytes(trace.read_bytes()[:100])
go()
(run / "telemetry.csv").unlink()
go()
(run / "summary.json").write_text("[1, 2")
go()
go()
print(json.dumps(times))
"""
    assert json.loads(_py(code)) == [2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]
    log = (out / "campaign.log").read_text()
    for why in (
        "its inputs changed",
        "its trace.csv is truncated or changed",
        "its telemetry.csv is missing",
        "its summary.json is truncated or changed",
    ):
        assert why in log, (why, log)
    assert log.count("its inputs changed") == 2
    assert log.count("running it again") == 5
    assert log.rstrip().endswith(
        "1 runs, 1 already complete, 0 to run on a LocalCluster of 1 workers"
    )


# ------------------------------------------------------------------ class 12: Ctrl-C
def test_ctrl_c_stops_with_one_message_and_keeps_the_completed_rows(tmp_path):
    c = tmp_path / "c.yaml"
    c.write_text(
        f"kind: campaign\nname: int\nscenarios: [{CASE1}]\nseeds: {{start: 1, count: 8}}\n"
        "max_time: 60.0\n"  # long enough that runs are still to do at the interrupt
    )
    out = tmp_path / "o"
    p = subprocess.Popen(
        [sys.executable, "-m", "hshc.cli", "campaign", str(c), "--out", str(out), "--workers", "1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )
    try:
        log = out / "campaign.log"
        while not (log.is_file() and "[1/8]" in log.read_text()):
            assert p.poll() is None, p.communicate()
            time.sleep(0.1)
        os.killpg(p.pid, signal.SIGINT)  # what Ctrl-C sends: to every process of the group
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 128 + signal.SIGINT, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "WARNING" not in err, err
    assert err.count("campaign interrupted") == 1, err
    done = _rows(out / "results.parquet")
    assert 1 <= len(done) < 8
    r = _cli("campaign", str(c), "--out", str(out), "--workers", "1")
    assert r.returncode == 0, r.stderr[-2000:]
    # a run the worker finished after the interrupt (its record written, its row not yet
    # collected) counts as complete too: it is not run again
    k = int(re.search(r"(\d+) already complete, (\d+) to run", r.stderr)[1])
    assert len(done) <= k < 8 and f"{k} already complete, {8 - k} to run" in r.stderr
    assert len(_rows(out / "results.parquet")) == 8


# ------------------------------------------------------------------ class 8: the project
def test_files_outside_the_project_are_refused_unread(tmp_path):
    """A campaign's scenario or fault system outside the project (the campaign's, or the
    one hshc runs in) is refused at its line, and nothing of the file is echoed (the
    first line of /etc/passwd was)."""
    c = tmp_path / "c.yaml"
    c.write_text(
        f"kind: campaign\nname: p\nscenarios: [/etc/passwd, {CASE1}]\nseeds: [1]\nfaults:\n"
        "  - name: f\n    system: /etc/hostname\n"
    )
    for cmd in (["validate", str(c)], ["campaign", str(c), "--out", str(tmp_path / "o")]):
        r = _cli(*cmd)
        _assert_clean_error(r, f"{c}:3:13: scenario '/etc/passwd' leaves the project folder")
        assert f"{c}:7:13: system file '/etc/hostname' leaves the project folder" in r.stderr
        assert "root:" not in r.stderr and "does not load" not in r.stderr
