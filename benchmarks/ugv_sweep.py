"""Team-size sweep (issue 23): 1 .. 10 UGVs on each of the paper's four paths.

Each row runs one scenario of ``tests/ugv_sweep.py`` (the case's world, UAV and
mission, ``n`` UGVs started in two rows near the path's start) in process, under the
supervisors synthesized for ``n_ugv = n`` (once per ``n``), and reports whether the
mission completed, its time, the collisions, the spec/monitor/invariant violations,
the B3 entries, the smallest robot-robot distance and the wall time.

Usage::

    python benchmarks/ugv_sweep.py                     # all 40 runs
    python benchmarks/ugv_sweep.py --n 1 5 10 --cases case2 --json out.json
    python benchmarks/ugv_sweep.py --write-doc          # rewrite the table in docs/simulation.md
    python benchmarks/ugv_sweep.py --n 4 7 9 --seed 2 3 4 5 6   # other seeds (one line each)
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from ugv_sweep import CASES, sweep_scenario  # noqa: E402

from hshc.sim.runner import simulate, synthesize_supervisors  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

BEGIN, END = "<!-- ugv-sweep:begin -->", "<!-- ugv-sweep:end -->"


def run_one(
    case: str, n: int, sup, tmp: Path, max_time: float | None, seed: int | None = None
) -> dict:
    """Run ``case`` with ``n`` UGVs (and ``seed``, default the case's); the row."""
    f = tmp / f"{case}_n{n}.yaml"
    f.write_text(sweep_scenario(case, n, max_time, seed))
    scn = load_scenario(f)
    t0 = time.perf_counter()
    s = simulate(scn, supervisors=sup).summary
    wall = time.perf_counter() - t0
    b3 = sum(m.get("B3", 0) for r, m in s["mode_entries"].items() if r.startswith("ugv"))
    return {
        "case": case,
        "n": n,
        "seed": scn.file.seed,
        "complete": s["mission_complete"],
        "mission_time_s": s["mission_time_s"],
        "collisions": s["collisions"],
        "spec": s["spec_violations"],
        "monitor": s["monitor_violations"],
        "invariant": s["invariant_violations"],
        "b3_entries": b3,
        "min_rr_m": s["min_robot_robot_distance_m"],
        "stop_shift_m": s["planning"]["stop_shift_m"],
        "end_reason": s["end_reason"],
        "final_modes": s["final_modes"],
        "wall_s": round(wall, 1),
    }


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table: one line per ``n``, one cell per case."""
    cases = sorted({r["case"] for r in rows})
    # one line per n, or per (n, seed) when a case was run with several seeds (each case
    # has its own default seed)
    many = any(
        len({r.get("seed") for r in rows if r["case"] == c and r["n"] == n}) > 1
        for c in cases
        for n in {r["n"] for r in rows}
    )
    first = "| n | seed | " if many else "| n | "
    head = first + " | ".join(cases) + " |\n|---|" + "---|" * (len(cases) + many) + "\n"
    lines = []
    keys = sorted({(r["n"], r.get("seed", 0) if many else 0) for r in rows})
    for n, seed in keys:
        cells = []
        for c in cases:
            r = next(
                (
                    r
                    for r in rows
                    if r["n"] == n and r["case"] == c and (not many or r.get("seed", 0) == seed)
                ),
                None,
            )
            if r is None:
                cells.append("")
                continue
            v = r["spec"] + r["monitor"] + r["invariant"]
            t = f"{r['mission_time_s']:.1f} s" if r["complete"] else "**not complete**"
            cells.append(f"{t}, {r['collisions']} coll., {v} viol., min {r['min_rr_m']} m")
        lead = f"| {n} | {seed} | " if many else f"| {n} | "
        lines.append(lead + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


def main() -> None:
    """Run the sweep; print the table (and the rows as JSON with ``--json``)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=list(range(1, 11)))
    ap.add_argument("--cases", nargs="+", default=list(CASES))
    ap.add_argument("--max-time", type=float, default=None)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--seed", type=int, nargs="+", default=[None], help="default: the case's")
    ap.add_argument("--write-doc", action="store_true")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for n in a.n:
            f = tmp / f"sup_n{n}.yaml"
            f.write_text(sweep_scenario(a.cases[0], n))
            sup = synthesize_supervisors(load_scenario(f))
            for c in a.cases:
                for seed in a.seed:
                    r = run_one(c, n, sup, tmp, a.max_time, seed)
                    rows.append(r)
                    print(json.dumps(r), flush=True)
    if a.json is not None:
        a.json.write_text(json.dumps(rows, indent=1) + "\n")
    text = table(rows)
    print(text)
    if a.write_doc:
        doc = ROOT / "docs" / "simulation.md"
        s = doc.read_text()
        i, j = s.index(BEGIN) + len(BEGIN), s.index(END)
        doc.write_text(s[:i] + "\n" + text + s[j:])


if __name__ == "__main__":
    main()
