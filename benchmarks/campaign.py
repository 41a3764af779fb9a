"""Campaign throughput on Dask (LocalCluster, 2 workers) against a serial loop (issue 16).

Both do the same runs (case 1, seeds 1..N, ``--max-time`` T) through the same
``hshc.sim.campaign.run_one``; the ratio is serial time / campaign time (target >= 1.8 on
2 free cores).  Usage: python benchmarks/campaign.py [N] [T]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    from hshc.sim.campaign import load_campaign, materialize, plan_runs, run_campaign, run_one

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    t = float(sys.argv[2]) if len(sys.argv) > 2 else 40.0
    with tempfile.TemporaryDirectory() as tmp:
        c = Path(tmp) / "c.yaml"
        c.write_text(f"kind: campaign\nname: bench\nscenarios: [{ROOT / 'scenarios/case1.yaml'}]"
                     f"\nseeds: {{start: 1, count: {n}}}\nmax_time: {t}\n")
        f = load_campaign(c)
        runs = plan_runs(f, c.parent)
        t0 = time.perf_counter()
        for s in runs:
            folder = Path(tmp) / "serial" / s.run_id
            run_one(str(materialize(s, f, c.parent, folder)), str(folder),
                    (s.run_id, "case1", "none", ""))
        serial = time.perf_counter() - t0
        t0 = time.perf_counter()
        rows = run_campaign(c, Path(tmp) / "dask", workers=2)
        dask = time.perf_counter() - t0
    inside = sum(r["wall_time_s"] for r in rows)
    print(f"{n} runs of case1, {t:g} s simulated each: serial {serial:.1f} s, "
          f"Dask LocalCluster(2) {dask:.1f} s (the runs' own wall times add up to "
          f"{inside:.1f} s), speed-up x{serial / dask:.2f}")


if __name__ == "__main__":
    main()
