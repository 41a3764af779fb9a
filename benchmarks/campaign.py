"""Campaign throughput on Dask (LocalCluster, 2 workers) against serial loops (issue 16).

The same N runs (case 1, seeds 1..N, ``--max-time`` T; default: the whole mission) three
ways, measured as the user runs them:

* ``serial, in process``: one Python process calling ``hshc.sim.campaign.run_one`` for
  each run in turn (the strictest serial baseline: imports and synthesis paid once);
* ``serial, CLI``: ``hshc simulate RUN/scenario.yaml --no-plots`` once per run, one after
  the other (what a user without campaigns does);
* ``campaign``: ``hshc campaign FILE --out DIR --workers 1`` (what Dask adds) and
  ``--workers 2``, each a whole CLI process.

Each is timed as a whole process tree (wall clock, CPU seconds of the process and its
children, peak resident memory of the tree sampled every 0.1 s).  The speed-up is serial
time / campaign time; the target (>= 1.8) is against the in-process loop.  The load
average is printed: on a machine shared with other jobs the two workers do not get two
cores, and the CPU-time ratio tells how much work the campaign adds.

Usage: python benchmarks/campaign.py [N] [T]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HSHC = [sys.executable, "-m", "hshc.cli"]

SERIAL = """
import sys
from pathlib import Path
from hshc.sim.campaign import load_campaign, materialize, plan_runs, run_one
c = Path(sys.argv[1]); f = load_campaign(c)
for s in plan_runs(f, c.parent):
    folder = Path(sys.argv[2]) / s.run_id
    run_one(str(materialize(s, f, c.parent, folder)), str(folder), (s.run_id, "case1", "none", ""))
"""


def measure(cmds: list[list[str]]) -> tuple[float, float, float]:
    """Run the commands one after the other; (wall s, CPU s of the trees, peak MB)."""
    import psutil

    t0, peak = time.perf_counter(), 0
    c0 = os.times()
    for cmd in cmds:
        proc = psutil.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        while proc.poll() is None:
            rss = 0
            try:
                for q in [proc, *proc.children(recursive=True)]:
                    rss += q.memory_info().rss
            except psutil.Error:
                pass
            peak = max(peak, rss)
            time.sleep(0.1)
        if proc.returncode not in (0,):
            raise SystemExit(f"{cmd} failed: {proc.stderr.read().decode()[-2000:]}")
    c1 = os.times()
    cpu = (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)
    return time.perf_counter() - t0, cpu, peak / 2**20


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    t = float(sys.argv[2]) if len(sys.argv) > 2 else None
    with tempfile.TemporaryDirectory() as tmp:
        c = Path(tmp) / "c.yaml"
        c.write_text(
            f"kind: campaign\nname: bench\nscenarios: [{ROOT / 'scenarios/case1.yaml'}]"
            f"\nseeds: {{start: 1, count: {n}}}\n" + (f"max_time: {t}\n" if t is not None else "")
        )
        load0 = os.getloadavg()[0]
        res = {
            "serial, in process": measure(
                [[sys.executable, "-c", SERIAL, str(c), str(Path(tmp) / "serial")]]
            )
        }
        # the CLI loop runs the scenario files the campaign writes (same runs, same seeds)
        from hshc.sim.campaign import load_campaign, materialize, plan_runs

        f = load_campaign(c)
        runs = [
            materialize(s, f, c.parent, Path(tmp) / "plan" / s.run_id)
            for s in plan_runs(f, c.parent)
        ]
        res["serial, CLI"] = measure(
            [
                [
                    *HSHC,
                    "simulate",
                    str(r),
                    "--no-plots",
                    "--out",
                    str(Path(tmp) / "cli" / r.parent.name),
                ]
                for r in runs
            ]
        )
        # one worker: what Dask itself adds, without two runs sharing the machine
        res["campaign, 1 worker"] = measure(
            [[*HSHC, "campaign", str(c), "--out", str(Path(tmp) / "dask1"), "--workers", "1"]]
        )
        res["campaign, 2 workers"] = measure(
            [[*HSHC, "campaign", str(c), "--out", str(Path(tmp) / "dask"), "--workers", "2"]]
        )
        load1 = os.getloadavg()[0]
    base = res["serial, in process"]
    what = f"{t:g} s simulated" if t is not None else "whole mission"
    print(
        f"{n} runs of case1 ({what}); load average {load0:.1f} before, {load1:.1f} after (2 cores)"
    )
    print("| how | wall (s) | CPU (s) | peak memory (MB) | speed-up vs in-process serial |")
    print("|---|---|---|---|---|")
    for k, (wall, cpu, mb) in res.items():
        print(f"| {k} | {wall:.1f} | {cpu:.1f} | {mb:.0f} | x{base[0] / wall:.2f} |")
    d = res["campaign, 2 workers"]
    print(
        f"campaign CPU / serial CPU: {d[1] / base[1]:.2f} (work the campaign adds); "
        f"CPU-bound bound on 2 free cores: x{2 * base[1] / d[1]:.2f}"
    )


if __name__ == "__main__":
    main()
