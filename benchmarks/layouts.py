"""Random worlds (issue 26): the 200-layout campaign, as the user runs it.

Runs ``hshc campaign campaigns/layouts200.yaml --out DIR`` (the paper's four cases, 50
seeded random cube layouts each, the team with route recovery) as one CLI process tree,
timed (wall clock) with its peak resident memory sampled every 0.2 s, then reads the
results: missions complete (of the runs that have a route), layouts without a route
(found before the run), collisions and violations, and how often route recovery acted
(``stalled`` / ``rejoined`` events in the runs' traces).  The completion target is
>= 99 % with 0 collisions and 0 spec, monitor and invariant violations.

Usage: python benchmarks/layouts.py [OUT] [--campaign FILE]
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tree_rss(pid: int) -> int:
    """Resident memory (bytes) of a process and its descendants (Linux /proc)."""
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/statm") as f:
                total += int(f.read().split()[1]) * 4096
            with open(f"/proc/{p}/task/{p}/children") as f:
                todo += [int(c) for c in f.read().split()]
        except OSError:
            continue
    return total


def main(argv: list[str]) -> int:
    camp = ROOT / "campaigns" / "layouts200.yaml"
    if "--campaign" in argv:
        camp = Path(argv[argv.index("--campaign") + 1])
        argv = [a for a in argv if a not in ("--campaign", str(camp))]
    out = Path(argv[0]) if argv else ROOT / "out" / "layouts200"
    cmd = [sys.executable, "-c", "from hshc.cli import main; main()", "campaign", str(camp)]
    t0, peak = time.perf_counter(), 0
    proc = subprocess.Popen([*cmd, "--out", str(out)], cwd=ROOT)
    while proc.poll() is None:
        peak = max(peak, _tree_rss(proc.pid))
        time.sleep(0.2)
    wall = time.perf_counter() - t0
    runs = sorted((out / "runs").iterdir())
    ran = [
        json.loads((r / "summary.json").read_text()) for r in runs if (r / "summary.json").is_file()
    ]
    stalls = rejoins = detoured = 0
    for r in runs:
        tr = r / "trace.csv"
        if tr.is_file():
            with tr.open() as f:
                ev = [row["event"] for row in csv.DictReader(f)]
            stalls += ev.count("stalled")
            rejoins += ev.count("rejoined")
            detoured += "stalled" in ev
    done = sum(s["mission_complete"] for s in ran)
    print(
        f"{camp.name}: {len(runs)} runs, {len(ran)} simulated, {len(runs) - len(ran)} layouts "
        f"without a route (not run)"
    )
    print(
        f"complete {done} of {len(ran)} ({100 * done / max(len(ran), 1):.1f} %), collisions "
        f"{sum(s['collisions'] for s in ran)}, spec {sum(s['spec_violations'] for s in ran)}, "
        f"monitor {sum(s['monitor_violations'] for s in ran)}, invariant "
        f"{sum(s['invariant_violations'] for s in ran)}"
    )
    print(f"route recovery: {stalls} stalls, {rejoins} rejoins, in {detoured} runs")
    print(
        f"wall {wall:.0f} s, peak memory {peak / 2**20:.0f} MiB (process tree), "
        f"exit {proc.returncode}"
    )
    return proc.returncode


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
