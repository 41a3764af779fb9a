"""Campaigns on Dask distributed (issue 16): a LocalCluster of 2 workers, and a scheduler
with workers started as separate processes on localhost; both check the results table."""

from __future__ import annotations

import importlib.util
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

if (
    importlib.util.find_spec("distributed") is None or importlib.util.find_spec("pybullet") is None
):  # find_spec: importing distributed here would start threads
    pytest.skip("needs the campaign and sim extras", allow_module_level=True)
if importlib.util.find_spec("pyarrow") is None:
    pytest.skip("needs pyarrow (the campaign extra)", allow_module_level=True)

ROOT = Path(__file__).resolve().parents[1]


def _campaign(tmp_path: Path, seeds: str = "{start: 1, count: 2}") -> Path:
    p = tmp_path / "c.yaml"
    p.write_text(f"""kind: campaign
name: tiny
scenarios: [{ROOT / "scenarios" / "case1.yaml"}]
seeds: {seeds}
max_time: 8.0
faults:
  - {{name: none}}
  - name: lidar
    system: {ROOT / "models" / "field_team_faults.yaml"}
    faults: [{{kind: lidar_failure, robot: ugv1, at: 3.0}}]
""")
    return p


def _run_in_subprocess(code: str) -> str:
    """Run campaign code in a fresh interpreter: a Dask client leaves threads behind in
    its process, which would change how later tests' signals are delivered."""
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def _read_parquet(path: Path) -> list[dict]:
    """The rows of a Parquet table, read in a subprocess (pyarrow starts threads that do
    not block signals, which the SIGTERM test of test_hostile.py depends on)."""
    import json

    code = (
        "import json, pyarrow.parquet as pq\n"
        f"print(json.dumps(pq.read_table({str(path)!r}).to_pylist()))\n"
    )
    return json.loads(_run_in_subprocess(code).splitlines()[-1])


def _check_table(out: Path, n: int) -> list[dict]:
    t = _read_parquet(out / "results.parquet")
    assert len(t) == n
    assert {r["fault"] for r in t} == {"none", "lidar"}
    for r in t:
        assert r["spec_violations"] == r["monitor_violations"] == r["invariant_violations"] == 0
        assert r["end_reason"] == "max_time" and r["sim_time_s"] == pytest.approx(8.0)
        assert r["fault_events"] == (1 if r["fault"] == "lidar" else 0)
    md = (out / "campaign.md").read_text()
    assert "| case1 | lidar | " in md and (out / "clearance.png").is_file()
    return t


def test_local_cluster_campaign_resumes_and_matches_simulate(tmp_path):
    out = tmp_path / "out"
    c = _campaign(tmp_path)
    code = (
        "import json\nfrom hshc.campaign import run_campaign\n"
        f"rows = run_campaign({str(c)!r}, {str(out)!r}, workers=2)\n"
        "print(json.dumps([r['run_id'] for r in rows]))\n"
    )
    first = _run_in_subprocess(code).splitlines()[-1]
    _check_table(out, 4)
    log = (out / "campaign.log").read_text()
    assert "4 to run" in log and "[4/4]" in log
    # resume: nothing is run again
    again = _run_in_subprocess(code).splitlines()[-1]
    assert "4 already complete, 0 to run" in (out / "campaign.log").read_text()
    assert again == first
    # a run's outputs are byte-identical to hshc simulate's on its scenario file
    (run,) = (out / "runs").glob("case1-lidar-s2-*")
    direct = tmp_path / "direct"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hshc.cli",
            "simulate",
            str(run / "scenario.yaml"),
            "--out",
            str(direct),
            "--no-plots",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    for name in ("trace.csv", "telemetry.csv"):
        assert (direct / name).read_bytes() == (run / name).read_bytes(), name


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_campaign_on_a_scheduler_and_workers_in_separate_processes(tmp_path):
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    bindir = Path(sys.executable).parent
    dask = (
        [str(bindir / "dask")]
        if (bindir / "dask").exists()
        else [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    )
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        time.sleep(2.0)
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        *dask,
                        "worker",
                        addr,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--no-dashboard",
                        "--host",
                        "127.0.0.1",
                    ],
                    env=env,
                    cwd=ROOT,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        out = tmp_path / "out"
        c = _campaign(tmp_path, "[5, 6, 7]")
        # a worker dies while runs are in flight: only its run is lost, and retried
        code = f"""import os, signal
from dask.distributed import Client
from hshc.campaign import run_campaign
with Client({addr!r}, timeout="30s") as c:
    c.wait_for_workers(2, timeout=60)
killed = []
def kill_a_worker(done, total):
    if not killed:
        os.kill({procs[1].pid}, signal.SIGKILL)
        killed.append(done)
rows = run_campaign({str(c)!r}, {str(out)!r}, scheduler={addr!r}, progress=kill_a_worker)
print(len(killed), len(rows))
"""
        assert _run_in_subprocess(code).splitlines()[-1] == "1 6"
        assert procs[1].wait(timeout=20) == -9
        _check_table(out, 6)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_bad_campaign_is_a_located_error(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hshc.cli",
            "campaign",
            str(tmp_path / "c.yaml"),
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2
    p = tmp_path / "c.yaml"
    p.write_text("kind: campaign\nname: x\nscenarios: [nowhere.yaml]\nseeds: [1]\nfoo: 1\n")
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "campaign", str(p), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "c.yaml:5:1:" in r.stderr, r.stderr


def test_a_run_with_a_violation_makes_the_campaign_exit_1(tmp_path):
    """Resume reads a completed run's summary.json; one violating run gates the campaign.

    The run is made violating after the fact, record included (what a run that really
    violated writes): a summary edited without its record would be run again."""
    import json

    c = _campaign(tmp_path, "[3]").read_text().split("faults:")[0]
    p = tmp_path / "one.yaml"
    p.write_text(c.replace("max_time: 8.0", "max_time: 1.0"))

    def campaign():
        return subprocess.run(
            [sys.executable, "-m", "hshc.cli", "campaign", str(p), "--out", str(tmp_path / "o")],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )

    assert campaign().returncode == 0
    (run,) = (tmp_path / "o" / "runs").glob("case1-none-s3-*")
    summary = json.loads((run / "summary.json").read_text())
    summary["spec_violations"] = 1
    (run / "summary.json").write_text(json.dumps(summary))
    code = (
        "import json\nfrom hshc.campaign import RECORD, write_record\n"
        f"rec = json.load(open({str(run)!r} + '/' + RECORD))\n"
        f"write_record({str(run)!r}, rec['inputs'])\n"
    )
    _run_in_subprocess(code)
    r = campaign()
    assert r.returncode == 1, r.stderr
    assert "1 already complete, 0 to run" in r.stderr
    assert f"violation: {run.name} (spec=1" in r.stdout
    t = _read_parquet(tmp_path / "o" / "results.parquet")
    assert [x["spec_violations"] for x in t] == [1]


def test_validate_checks_campaign_files(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "validate", "campaigns"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == [
        "campaigns/faults200.yaml: ok",
        "campaigns/layouts200.yaml: ok",
        "campaigns/radio_local.yaml: ok",
        "campaigns/random_exec.yaml: ok",
        "campaigns/smoke.yaml: ok",
        "campaigns/team_sizes.yaml: ok",
    ]
    p = tmp_path / "bad.yaml"
    p.write_text("kind: campaign\nname: x\nscenarios: [nowhere.yaml]\nseeds: [1]\n")
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "validate", str(p)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2 and f"{p}:3:13: scenario 'nowhere.yaml' not found" in r.stderr


def test_a_bad_fault_in_a_campaign_is_exit_2_before_any_run(tmp_path):
    p = _campaign(tmp_path).with_name("c.yaml")
    p.write_text(p.read_text().replace("robot: ugv1", "robot: ugv9"))
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "campaign", str(p), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 2, r.stderr
    assert "scenario.yaml:" in r.stderr and "no robot 'ugv9'" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "o" / "results.parquet").exists()


def test_team_size_axis_materializes_loadable_scenarios(tmp_path):
    from hshc.campaign import load_campaign, materialize, plan_runs

    p = tmp_path / "c.yaml"
    p.write_text(
        f"kind: campaign\nname: n\nscenarios: [{ROOT / 'scenarios' / 'case4.yaml'}]\n"
        "seeds: {start: 4, count: 2}\nparameters: {n_ugv: [2, 3]}\n"
    )
    f = load_campaign(p)
    runs = plan_runs(f, tmp_path)
    assert [r.run_id.rsplit("-", 1)[0] for r in runs] == [
        "case4-none-n_ugv=2-s4",
        "case4-none-n_ugv=2-s5",
        "case4-none-n_ugv=3-s4",
        "case4-none-n_ugv=3-s5",
    ]
    assert all(re.fullmatch(r"[0-9a-f]{8}", r.run_id.rsplit("-", 1)[1]) for r in runs)
    path = materialize(runs[3], f, tmp_path, tmp_path / "r")
    # loaded in a subprocess: importing the simulator starts threads that do not block
    # signals, which the SIGTERM test of test_hostile.py (run later) depends on
    out = _run_in_subprocess(
        "from hshc.sim.scenario import load_scenario\n"
        f"s = load_scenario({str(path)!r})\n"
        "print(s.system.instances, s.file.seed)\n"
    )
    assert out.splitlines()[-1] == "['uav', 'ugv1', 'ugv2', 'ugv3'] 5"


def test_embedded_workers_keep_the_allocator_of_a_plain_process():
    # Dask spawns its workers with MALLOC_TRIM_THRESHOLD_=65536, which doubles the page
    # faults of a run (and turns off glibc's adaptive mmap threshold); the embedded
    # cluster's workers see the environment of the command that started them
    code = (
        "import os\nfrom hshc.campaign import _Cluster\n"
        "c = _Cluster(None, 1)\n"
        "try:\n"
        "    got = c.client().submit(os.environ.get, 'MALLOC_TRIM_THRESHOLD_', 'unset').result()\n"
        "finally:\n"
        "    c.close()\n"
        "print('WORKER', got)\n"
    )
    out = _run_in_subprocess(code)
    expected = os.environ.get("MALLOC_TRIM_THRESHOLD_", "unset")
    assert f"WORKER {expected}" in out
