"""Ablation table: what the supervisors prevent, per scenario, as ``hshc simulate`` runs it.

For each scenario (the paper's cases 1-4 and ``scenarios/mast.yaml``) this runs, each in
a fresh ``python -m hshc.cli simulate`` process without plots:

* the default run (supervisors on, the event generator's priority choice);
* ``--supervision off``: the plant alone, every controllable event enabled;
* ``--executive random`` with supervision on, for ``--seeds`` seeds (default 20);

and prints a Markdown table of specification violations (which specs), monitor and
invariant violations, collisions and mission completion, read from each run's
``summary.json``.  With supervision on every row must show 0 spec and 0 monitor
violations; without, the specification monitor shows what the supervisors prevent.

Usage::

    python benchmarks/ablation.py                 # all scenarios, 20 random seeds each
    python benchmarks/ablation.py --cases case1 --seeds 5 --max-time 120
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ["case1", "case2", "case3", "case4", "mast"]


def run(case: str, out: Path, *extra: str) -> dict:
    """summary.json of one run; a run that does not exit 0 is a crash, shown as such."""
    cmd = [
        sys.executable,
        "-m",
        "hshc.cli",
        "simulate",
        str(ROOT / "scenarios" / f"{case}.yaml"),
        "--out",
        str(out),
        "--no-plots",
        *extra,
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr[-2000:]}\n")
        return {"crash": True}
    return json.loads((out / "summary.json").read_text())


def specs(s: dict) -> str:
    c = Counter(v["spec"] for v in s["spec_violation_log"])
    return ", ".join(f"{k} {n}" for k, n in sorted(c.items())) or "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", nargs="+", default=CASES)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument(
        "--max-time",
        type=float,
        default=None,
        help="limit of each random-executive run (default: the scenario's)",
    )
    a = ap.parse_args()
    print(
        "| scenario | supervision off: spec violations | on: spec / monitor / invariant "
        f"| random executive, on, {a.seeds} seeds: spec / monitor / invariant violations, "
        "collisions, missions completed, crashes |"
    )
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        for case in a.cases:
            off = run(case, t / f"{case}-off", "--supervision", "off")
            on = run(case, t / f"{case}-on")
            lim = ["--max-time", str(a.max_time)] if a.max_time else []
            rnd = [
                run(case, t / f"{case}-r{k}", "--executive", "random", "--seed", str(k), *lim)
                for k in range(a.seeds)
            ]
            crashes = sum(bool(s.get("crash")) for s in rnd)
            rnd = [s for s in rnd if not s.get("crash")]
            tot = {
                k: sum(s[k] for s in rnd)
                for k in (
                    "spec_violations",
                    "monitor_violations",
                    "invariant_violations",
                    "collisions",
                )
            }
            done = sum(bool(s["mission_complete"]) for s in rnd)
            print(
                f"| {case} | {off['spec_violations']} ({specs(off)}) | "
                f"{on['spec_violations']} / {on['monitor_violations']} / "
                f"{on['invariant_violations']} | {tot['spec_violations']} / "
                f"{tot['monitor_violations']} / {tot['invariant_violations']}, "
                f"{tot['collisions']}, {done}/{a.seeds}, crashes {crashes} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
