"""Real-time factor of ``hshc simulate``: the four paper cases and a 1 UAV + 10 UGV team.

Each row runs ``python -m hshc.cli simulate SCENARIO --out DIR`` in a fresh process
(headless, plots included: the *whole process* is timed from outside, interpreter start
to exit, including the two plot helper processes) and reports simulated time, wall time,
real-time factor (simulated / wall), the process's peak resident memory (``wait4``) and,
from summary.json, the loop-only factor, B3
visits, formation statistics, collisions and monitor, specification and invariant
violations.  Every row runs under supervisors synthesized and verified in process
(the 10-UGV team through the symmetry reduction of its identical UGVs, see
docs/performance.md).

Usage::

    python benchmarks/simulation.py              # all rows
    python benchmarks/simulation.py --cases case1 --physics-hz 250 100
    python benchmarks/simulation.py --no-team    # skip the 10-UGV team

Wall times vary with machine load; run on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def team_scenario(n_ugv: int, physics_hz: int) -> str:
    """A straight-lane scenario for 1 UAV + ``n_ugv`` UGVs in column formation."""
    lines = []
    for k in range(n_ugv):
        x = 15.0 - 1.6 * k
        y = 0.0 if k % 2 == 0 else -0.8
        lines.append(f"  - {{instance: ugv{k + 1}, start: [{x:.1f}, {y:.1f}, 0.0]}}")
    ugvs = "\n".join(lines)
    return f"""kind: scenario
name: team{n_ugv}
description: "1 UAV + {n_ugv} UGVs, straight lane, column formation (benchmark)."
system: {ROOT / "models" / "field_team.yaml"}
parameters: {{n_ugv: {n_ugv}}}
seed: 5
rates: {{physics_hz: {physics_hz}, control_hz: 50}}
world:
  bounds: [0.0, -7.0, 32.0, 7.0]
  orchard:
    rows:
      - {{start: [1.0, -6.0], end: [31.0, -6.0], spacing: 4.0}}
      - {{start: [1.0, 6.0], end: [31.0, 6.0], spacing: 4.0}}
uav:
  start: [2.0, -3.0, 0.0]
  hover: [22.0, 3.0]   # relay point beside the lane: the UAV lands where it hovers
  speed: 2.0
  survey_spacing: 7.0
ugvs:
{ugvs}
comm: {{range: 25.0, formation_range: 1.5}}
mission:
  path: {{kind: straight, start: [16.0, 0.0], end: [30.0, 0.0]}}
  ugv_speed: 0.4
  lead_in: 0.5
  max_time: 400.0
"""


def run(path: Path, plots: bool) -> dict:
    """Time ``hshc simulate`` as a user runs it: one fresh process, wall clock outside
    (supervisors synthesized and verified in process, as by default)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        cmd = [sys.executable, "-m", "hshc.cli", "simulate", str(path), "--out", str(out)]
        if not plots:
            cmd.append("--no-plots")
        log = Path(tmp) / "stderr.txt"
        with log.open("wb") as err:  # a file, not a pipe: a full pipe would block the run
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
            # wait4: this process's own peak memory (its plot helpers included once reaped)
            _pid, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode:
            raise SystemExit(
                f"{' '.join(cmd)} failed ({proc.returncode}):\n{log.read_text(errors='replace')}"
            )
        s = json.loads((out / "summary.json").read_text())
    s["whole_wall_s"] = wall
    s["peak_rss_mb"] = usage.ru_maxrss / 1024  # Linux: kilobytes
    return s


def row(name: str, hz: int, s: dict) -> str:
    f = s["formation"]
    frac = "-" if f["fraction_in_band"] is None else f"{100 * f['fraction_in_band']:.1f} %"
    b3 = sum(m.get("B3", 0) for m in s["mode_entries"].values())  # the UGVs' Safety mode
    return (
        f"| {name} | {hz} | {s['sim_time_s']:.1f} | {s['whole_wall_s']:.1f} | "
        f"{s['sim_time_s'] / s['whole_wall_s']:.1f} | {s['real_time_factor']:.1f} | "
        f"{s['peak_rss_mb']:.0f} | {b3} | "
        f"{frac} | {s['collisions']} | {s['monitor_violations']} / "
        f"{s['spec_violations']} / {s['invariant_violations']} | "
        f"{s['mission_complete']} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=["case1", "case2", "case3", "case4"])
    ap.add_argument("--physics-hz", nargs="*", type=int, default=[250])
    ap.add_argument("--team", type=int, default=10, help="UGVs of the team row")
    ap.add_argument("--no-team", action="store_true")
    ap.add_argument("--no-plots", action="store_true", help="time without the PNG plots")
    a = ap.parse_args()
    print(
        "| scenario | physics Hz | simulated s | wall s (whole process) | RTF whole | "
        "RTF loop | peak RSS MB | B3 visits | in 0.9-1.1 m (both u^f) | collisions | "
        "monitor / spec / invariant violations | "
        "complete |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    print(f"<!-- load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores -->")
    with tempfile.TemporaryDirectory() as tmp:
        for hz in a.physics_hz:
            for c in a.cases:
                src = (ROOT / "scenarios" / f"{c}.yaml").read_text()
                src = src.replace(
                    "system: ../models/field_team.yaml",
                    f"system: {ROOT / 'models' / 'field_team.yaml'}",
                )
                src = src.replace("physics_hz: 250", f"physics_hz: {hz}")
                p = Path(tmp) / f"{c}_{hz}.yaml"
                p.write_text(src)
                print(row(c, hz, run(p, not a.no_plots)), flush=True)
            if not a.no_team:
                p = Path(tmp) / f"team_{hz}.yaml"
                p.write_text(team_scenario(a.team, hz))
                print(row(f"1 UAV + {a.team} UGV", hz, run(p, not a.no_plots)), flush=True)


if __name__ == "__main__":
    main()
