"""Campaign throughput on Dask (LocalCluster, 2 workers) against serial loops (issue 16).

The same N runs (case 1, seeds 1..N, ``--max-time`` T; default: the whole mission) three
ways, measured as the user runs them:

* ``serial, in process``: one Python process calling ``hshc.campaign.run_one`` for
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

N defaults to 32 and the serial loop and the 2-worker campaign alternate for ROUNDS
(default 2) rounds: this machine's speed drifts by 10-25 % from one run to the next, so
each round gives its own ratio.  The fixed cost of a campaign (worker processes that
start and import, the table and plots at the end: about 2.5 s) is paid once, and a
campaign a user runs has tens to hundreds of runs (the one in docs/simulation.md has
200).

Usage: python benchmarks/campaign.py [N or -] [T or -] [ROUNDS] [--pair-only] [--campaign FILE]

``--pair-only`` measures only the serial loop and the 2-worker campaign (for long
campaigns: the loop of ``hshc simulate`` processes takes 1.6 times the serial loop).
``--campaign FILE`` measures that campaign file instead of N runs of case 1 (N and T
are then ignored), e.g. ``campaigns/faults200.yaml``: the issue's 200 runs over the four
cases with random faults, the serial loop running the same materialized runs.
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
from hshc.campaign import load_campaign, plan_runs, run_one, _prepare
c, out = Path(sys.argv[1]), Path(sys.argv[2]); f = load_campaign(c)
todo = []
_prepare(plan_runs(f, c.parent), f, c, out, {}, todo, set())  # what the campaign prepares
for _spec, scn, folder, meta in todo:
    run_one(scn, folder, meta)
"""


def run_seconds(folder: Path) -> float:
    """The runs' own wall time, summed: ``wall_time_s`` of every ``summary.json`` under
    ``folder`` (the simulation loop of each run, without the process around it).  The
    same runs in the serial loop and in the campaign: their difference is what two runs
    side by side cost each other; the rest of the campaign's extra time is its own."""
    import json

    return sum(json.loads(p.read_text())["wall_time_s"] for p in folder.rglob("summary.json"))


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
    pair_only = "--pair-only" in sys.argv  # only the serial loop and the 2-worker campaign
    if pair_only:
        sys.argv.remove("--pair-only")
    given = None  # --campaign FILE: that campaign instead of N runs of case 1
    if "--campaign" in sys.argv:
        i = sys.argv.index("--campaign")
        given = Path(sys.argv[i + 1]).resolve()
        del sys.argv[i : i + 2]
    n = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1] != "-" else 32
    t = float(sys.argv[2]) if len(sys.argv) > 2 and sys.argv[2] != "-" else None
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    with tempfile.TemporaryDirectory() as tmp:
        c = Path(tmp) / "c.yaml"
        c.write_text(
            f"kind: campaign\nname: bench\nscenarios: [{ROOT / 'scenarios/case1.yaml'}]"
            f"\nseeds: {{start: 1, count: {n}}}\n" + (f"max_time: {t}\n" if t is not None else "")
        )
        what = f"{t:g} s simulated" if t is not None else "whole mission"
        title = f"{n} runs of case1 ({what})"
        if given is not None:
            from hshc.campaign import load_campaign, plan_runs

            c = given
            title = f"{given.name}: {len(plan_runs(load_campaign(c), c.parent))} runs"
        load0 = os.getloadavg()[0]
        res: dict[str, list[tuple[float, float, float, float]]] = {}

        def run(key: str, cmds: list[list[str]], out: str) -> None:
            wall, cpu, mb = measure(cmds)
            res.setdefault(key, []).append((wall, cpu, mb, run_seconds(Path(out))))

        def serial(i: int) -> None:
            out = f"{tmp}/serial{i}"
            run("serial, in process", [[sys.executable, "-c", SERIAL, str(c), out]], out)

        def campaign(i: int, workers: int) -> None:
            key = f"campaign, {workers} worker{'s' if workers > 1 else ''}"
            out = f"{tmp}/dask{workers}-{i}"
            run(key, [[*HSHC, "campaign", str(c), "--out", out, "--workers", str(workers)]], out)

        # the machine's speed drifts by 10-25 % between runs: the serial loop and the
        # 2-worker campaign alternate, and each round gives its own ratio
        for i in range(rounds):
            serial(i)
            campaign(i, 2)
        if pair_only:
            report(res, title, rounds, load0, os.getloadavg()[0])
            return
        # the CLI loop runs the scenario files the campaign writes (same runs, same seeds)
        from hshc.campaign import load_campaign, materialize, plan_runs

        f = load_campaign(c)
        runs = [
            materialize(s, f, c.parent, Path(tmp) / "plan" / s.run_id)
            for s in plan_runs(f, c.parent)
        ]
        run(
            "serial, CLI",
            [
                [*HSHC, "simulate", str(r), "--no-plots", "--out", f"{tmp}/cli/{r.parent.name}"]
                for r in runs
            ],
            f"{tmp}/cli",
        )
        campaign(0, 1)  # one worker: what Dask itself adds, without two runs side by side
        load1 = os.getloadavg()[0]
    report(res, title, rounds, load0, load1)


def report(res: dict, title: str, rounds: int, load0: float, load1: float) -> None:
    """The table: every measurement, with its speed-up against the serial loop of its
    round (the rows measured once: against the mean serial loop)."""
    base = res["serial, in process"]
    mean_base = sum(v[0] for v in base) / len(base)
    print(f"{title}, {rounds} rounds; load average {load0:.1f} before, {load1:.1f} after (2 cores)")
    print(
        "| how | round | wall (s) | CPU (s) | peak memory (MB) | runs' own wall, summed (s) "
        "| speed-up vs in-process serial |"
    )
    print("|---|---|---|---|---|---|---|")
    ratios = []
    for key, values in res.items():
        for i, (wall, cpu, mb, own) in enumerate(values):
            ref = base[i][0] if len(values) == len(base) else mean_base
            if key == "campaign, 2 workers":
                ratios.append(ref / wall)
            rnd = str(i + 1) if len(values) > 1 else "-"
            print(
                f"| {key} | {rnd} | {wall:.1f} | {cpu:.1f} | {mb:.0f} | {own:.1f} "
                f"| x{ref / wall:.2f} |"
            )
    two = res["campaign, 2 workers"]
    cpu_ratio = sum(v[1] for v in two) / sum(v[1] for v in base)
    print(
        f"2 workers against the serial loop of the same round: "
        f"{', '.join(f'x{r:.2f}' for r in ratios)}; "
        f"campaign CPU / serial CPU: {cpu_ratio:.2f} (work the campaign adds)"
    )


if __name__ == "__main__":
    main()
