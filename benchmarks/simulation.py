"""Real-time factor of ``hshc simulate``: the paper's cases, 1 UAV + 10 UGVs, 2 UAVs + 20 UGVs.

Each row runs ``python -m hshc.cli simulate SCENARIO --out DIR`` in a fresh process
(headless, plots included: the *whole process* is timed from outside, interpreter start
to exit, including the two plot helper processes) and reports simulated time, wall time,
real-time factor (simulated / wall), the process's peak resident memory (``wait4``) and,
from summary.json, the loop-only factor, B3
visits, formation statistics, collisions and monitor, specification and invariant
violations.  Every row runs under supervisors synthesized and verified in process
(the 10-UGV team through the symmetry reduction of its identical UGVs, see
docs/performance.md).

The 2 UAV + 20 UGV row is models/two_groups.yaml with ``n_a = n_b = 10`` (two groups
of ten in column on their own lanes, each UAV surveying half of the field).  It runs
with ``--supervision off`` by default: synthesizing its supervisors in process does not
finish (composing the plant quotient uav1 x uav2 x UGVA^10 x UGVB^10 ran for more than
15 minutes), so the row measures the simulation at that size, every controllable event
enabled (``--groups-supervision on`` to try).

``--profile`` runs every process with each PyBullet function wrapped in a timer (a
wrapper module given to ``python -c``; the product code is not changed) and adds, per
row, the main process's CPU, the share of it inside PyBullet (stepSimulation,
rayTestBatch, contact and closest-point queries, getBase*, ...) and the share in Python;
the wrappers add a little time of their own (about 0.3 us per call), counted as Python.

Usage::

    python benchmarks/simulation.py              # all rows
    python benchmarks/simulation.py --cases case1 --physics-hz 250 100
    python benchmarks/simulation.py --no-team --no-groups
    python benchmarks/simulation.py --profile    # with the PyBullet share

The timed processes run with hshc's bytecode written beforehand (``compileall``) and
without ``PYTHONDONTWRITEBYTECODE``, as an installed copy runs; with that variable set
(as in this sandbox) every process compiles hshc's modules again, 0.3-0.5 s of each row.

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


def groups_scenario(n_a: int, n_b: int, physics_hz: int) -> str:
    """2 UAVs + ``n_a`` + ``n_b`` UGVs (models/two_groups.yaml): two lanes, two columns."""
    robots = [
        "  - {instance: uav1, body: quadrotor, start: [1.0, -6.0, 0.0]}",
        "  - {instance: uav2, body: quadrotor, start: [1.0, 6.0, 0.0]}",
    ]
    groups = []
    for g, n, y in (("ugva", n_a, -4.0), ("ugvb", n_b, 4.0)):
        names = [f"{g}{k + 1}" for k in range(n)]
        robots += [
            f"  - {{instance: {x}, body: unicycle, start: [{16.5 - 1.6 * k:.1f}, {y}, 0.0]}}"
            for k, x in enumerate(names)
        ]
        groups.append(
            f"""  - kind: path
    robots: [{", ".join(names)}]
    path: {{kind: straight, start: [18.0, {y}], end: [33.0, {y}]}}
    speed: 0.4
    formation: {{shape: column}}"""
        )
    body = "\n".join(robots)
    missions = "\n".join(groups)
    return f"""kind: scenario
name: groups{n_a}_{n_b}
description: "2 UAVs + {n_a} + {n_b} UGVs in two columns on two lanes (benchmark)."
system: {ROOT / "models" / "two_groups.yaml"}
parameters: {{n_a: {n_a}, n_b: {n_b}}}
seed: 7
rates: {{physics_hz: {physics_hz}, control_hz: 50}}
world:
  bounds: [0.0, -8.0, 36.0, 8.0]
  orchard:
    rows:
      - {{start: [1.0, -7.2], end: [35.0, -7.2], spacing: 5.0}}
      - {{start: [1.0, 7.2], end: [35.0, 7.2], spacing: 5.0}}
comm: {{range: 25.0, formation_range: 1.5}}
robots:
{body}
missions:
  - kind: survey
    robots: [uav1, uav2]
    spacing: 4.0
    speed: 2.0
    hold: [[20.0, -1.5], [20.0, 1.5]]
{missions}
mission: {{max_time: 400.0}}
"""


#: ``python -c`` body of a profiled run: every PyBullet function timed, then the CLI.
PROFILER = """
import atexit, json, os, resource, runpy, sys, time
import hshc.sim._pb as _pb
pb = _pb.pybullet
acc = {}
def wrap(name, f):
    pc, tt = time.perf_counter, time.thread_time
    def timed(*a, **k):
        w0, c0 = pc(), tt()
        try:
            return f(*a, **k)
        finally:
            e = acc.get(name)
            if e is None:
                e = acc[name] = [0, 0.0, 0.0]
            e[0] += 1; e[1] += pc() - w0; e[2] += tt() - c0
    return timed
for n in dir(pb):
    f = getattr(pb, n)
    if callable(f) and type(f).__name__ == "builtin_function_or_method":
        setattr(pb, n, wrap(n, f))
def dump():
    u = resource.getrusage(resource.RUSAGE_SELF)
    with open(os.environ["HSHC_BENCH_PROFILE"], "w") as fh:
        json.dump({"cpu": u.ru_utime + u.ru_stime, "calls": acc}, fh)
atexit.register(dump)
sys.argv = ["hshc"] + sys.argv[1:]
runpy.run_module("hshc.cli", run_name="__main__")
"""


def child_env() -> dict[str, str]:
    """The environment of the timed processes: this one's, without
    ``PYTHONDONTWRITEBYTECODE`` (a sandbox's setting: with it every run compiles hshc's
    modules again, about 0.3-0.5 s, which no installed copy does)."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def compile_package() -> None:
    """Write hshc's bytecode once before the timed runs (what ``pip install`` and a first
    run of an editable install leave behind)."""
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", str(ROOT / "hshc")],
        check=True,
        env=child_env(),
        stdout=subprocess.DEVNULL,
    )


def run(path: Path, plots: bool, profile: bool = False, extra: tuple[str, ...] = ()) -> dict:
    """Time ``hshc simulate`` as a user runs it: one fresh process, wall clock outside
    (supervisors synthesized and verified in process, as by default)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        prof = Path(tmp) / "profile.json"
        head = [sys.executable, "-c", PROFILER] if profile else [sys.executable, "-m", "hshc.cli"]
        cmd = [*head, "simulate", str(path), "--out", str(out), *extra]
        if not plots:
            cmd.append("--no-plots")
        env = {**child_env(), "HSHC_BENCH_PROFILE": str(prof)}
        log = Path(tmp) / "stderr.txt"
        with log.open("wb") as err:  # a file, not a pipe: a full pipe would block the run
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env)
            # wait4: this process's own peak memory (its plot helpers included once reaped)
            _pid, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode:
            raise SystemExit(
                f"{' '.join(cmd)} failed ({proc.returncode}):\n{log.read_text(errors='replace')}"
            )
        s = json.loads((out / "summary.json").read_text())
        if profile:
            s["profile"] = json.loads(prof.read_text())
    s["whole_wall_s"] = wall
    s["whole_cpu_s"] = usage.ru_utime + usage.ru_stime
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
        f"{s['mission_complete']} |" + profile_cells(s)
    )


def profile_cells(s: dict) -> str:
    """The profile columns of a row: main-process CPU, PyBullet and Python shares."""
    prof = s.get("profile")
    if prof is None:
        return ""
    calls = prof["calls"]
    pb = sum(e[2] for e in calls.values())  # CPU inside PyBullet (calling thread)
    top = sorted(calls.items(), key=lambda kv: -kv[1][2])[:3]
    what = ", ".join(f"{n} {e[2]:.2f}" for n, e in top)
    cpu = prof["cpu"]
    return (
        f" {s['whole_cpu_s']:.1f} | {cpu:.1f} | {100 * pb / cpu:.0f} % | "
        f"{100 * (1 - pb / cpu):.0f} % | {what} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", default=["case1", "case2", "case3", "case4"])
    ap.add_argument("--physics-hz", nargs="*", type=int, default=[250])
    ap.add_argument("--team", type=int, default=10, help="UGVs of the team row")
    ap.add_argument("--no-team", action="store_true")
    ap.add_argument("--groups", nargs=2, type=int, default=[10, 10], metavar=("N_A", "N_B"))
    ap.add_argument("--no-groups", action="store_true", help="skip the 2-UAV row")
    ap.add_argument("--groups-supervision", choices=["on", "off"], default="off")
    ap.add_argument("--no-plots", action="store_true", help="time without the PNG plots")
    ap.add_argument("--profile", action="store_true", help="PyBullet's share of the CPU")
    a = ap.parse_args()
    extra_head = (
        " CPU s (all processes) | CPU s (main) | in PyBullet | in Python | top PyBullet CPU s |"
        if a.profile
        else ""
    )
    print(
        "| scenario | physics Hz | simulated s | wall s (whole process) | RTF whole | "
        "RTF loop | peak RSS MB | B3 visits | in 0.9-1.1 m (both u^f) | collisions | "
        "monitor / spec / invariant violations | "
        "complete |" + extra_head
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|" + "---|" * (5 * a.profile))
    print(f"<!-- load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores -->")
    compile_package()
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
                print(row(c, hz, run(p, not a.no_plots, a.profile)), flush=True)
            if not a.no_team:
                p = Path(tmp) / f"team_{hz}.yaml"
                p.write_text(team_scenario(a.team, hz))
                s = run(p, not a.no_plots, a.profile)
                print(row(f"1 UAV + {a.team} UGV", hz, s), flush=True)
            if not a.no_groups:
                n_a, n_b = a.groups
                p = Path(tmp) / f"groups_{hz}.yaml"
                p.write_text(groups_scenario(n_a, n_b, hz))
                sup = ("--supervision", a.groups_supervision)
                s = run(p, not a.no_plots, a.profile, sup)
                name = f"2 UAV + {n_a + n_b} UGV (supervision {a.groups_supervision})"
                print(row(name, hz, s), flush=True)


if __name__ == "__main__":
    main()
