"""Supervisor process latency on loopback, and the generated code's step time (issue 28).

Round trip: ``hshc serve models/field_team.yaml`` runs as its own process (Zenoh peer,
multicast scouting off, 127.0.0.1 only); one client reports 10,000 events of a seeded
random walk among the enabled events (reset when none is enabled) and times each report
from the publication of the event to the reception of the ``P/state`` message that
answers it (which carries every robot's enabled set).  Median and 99th percentile.

Step time: the six supervisors of the paper's team as generated C (``cc -O2``) and
generated Python drive the same kind of walk; one "step" is ``step(event)`` plus
``enabled(robot, out)`` of the event's robot; mean nanoseconds per step over the walk,
best of 5 repetitions.

Usage::

    python benchmarks/bus_latency.py [--events 10000] [--write-doc]
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
TEAM = REPO / "models" / "field_team.yaml"
DOC = REPO / "docs" / "performance.md"
BEGIN, END = "<!-- bus_latency:begin -->", "<!-- bus_latency:end -->"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def round_trips(n: int, seed: int = 0) -> list[float]:
    """Seconds from each event published to its answer received, ``n`` events."""
    from hshc.deploy.bus import BusClient

    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "hshc.cli", "serve", str(TEAM), "--listen", endpoint],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().startswith("serving")
        client = BusClient("hshc/field_team", ["uav", "ugv1", "ugv2"], [endpoint])
        try:
            client.wait_connected()
            msg = client.reset()
            rng = np.random.default_rng(seed)
            out = []
            for _ in range(n):
                on = [(r, e) for r, evs in msg["enabled"].items() for e in evs]
                if not on:
                    msg = client.reset()
                    continue
                r, e = on[int(rng.integers(len(on)))]
                t0 = time.perf_counter()
                msg = client.report(r, e)
                out.append(time.perf_counter() - t0)
            return out
        finally:
            client.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait()


def _walk(sups: list, owners: dict[str, str], n: int, seed: int) -> list[tuple[int, int, int]]:
    """(supervisor, event, robot) triples of a random walk on each supervisor alone."""
    from hshc.export.codegen import component

    rng = np.random.default_rng(seed)
    comps = [component(s, owners) for s in sups]
    deltas = [s.delta() for s in sups]
    state = [s.initial for s in sups]
    out = []
    for _ in range(n):
        k = int(rng.integers(len(sups)))
        on = np.flatnonzero(deltas[k][state[k]] >= 0)
        e = int(rng.choice(on)) if len(on) else 0
        if len(on):
            state[k] = int(deltas[k][state[k], e])
        out.append((k, e, comps[k].owner[e]))
    return out


C_BENCH = r"""
#include <stdio.h>
#include <time.h>
{includes}
static const int walk[][3] = {{ {walk} }};
int main(void)
{{
    int out[64];
    long rep, i, n = (long)(sizeof walk / sizeof walk[0]);
    double best = 1e30;
    volatile int sink = 0;
    for (rep = 0; rep < 5; ++rep) {{
        struct timespec a, b;
        double ns;
        {resets}
        clock_gettime(CLOCK_MONOTONIC, &a);
        for (i = 0; i < n; ++i) {{
            switch (walk[i][0]) {{
{cases}
            }}
        }}
        clock_gettime(CLOCK_MONOTONIC, &b);
        ns = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)n;
        if (ns < best) best = ns;
    }}
    printf("%.1f\n", best + 0.0 * sink);
    return 0;
}}
"""


def step_times(n: int = 50_000, seed: int = 1) -> dict[str, float]:
    """Mean ns per step (step + enabled of the event's robot), C and Python."""
    from hshc.cli import _team_supervisors
    from hshc.export.codegen import Provenance, component, generate

    sups, owners, _ = _team_supervisors(TEAM, {}, 10**7)
    walk = _walk(sups, owners, n, seed)
    prov = Provenance([], "benchmarks/bus_latency.py")
    prefixes = [component(s, owners).prefix for s in sups]
    res: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for lang in ("c", "python"):
            for name, text in generate(sups, owners, lang, prov).items():
                (d / name).write_text(text)
        mods = []
        for p in prefixes:
            spec = importlib.util.spec_from_file_location(p, d / f"{p}.py")
            assert spec is not None and spec.loader is not None
            m = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(m)
            mods.append(m.Supervisor())
        best = float("inf")
        for _ in range(5):
            for m in mods:
                m.reset()
            t0 = time.perf_counter()
            for k, e, r in walk:
                m = mods[k]
                m.step(e)
                m.enabled(r)
            best = min(best, (time.perf_counter() - t0) / len(walk) * 1e9)
        res["python"] = best
        cc = shutil.which("cc")
        if cc is not None:
            src = C_BENCH.format(
                includes="\n".join(f'#include "{p}.h"' for p in prefixes),
                walk=", ".join(f"{{{k},{e},{r}}}" for k, e, r in walk),
                resets=" ".join(f"{p}_reset();" for p in prefixes),
                cases="\n".join(
                    f"            case {k}: sink += {p}_step(walk[i][1]); "
                    f"sink += {p}_enabled(walk[i][2], out); break;"
                    for k, p in enumerate(prefixes)
                ),
            )
            (d / "bench.c").write_text(src)
            exe = d / "bench"
            cmd = [
                cc,
                "-std=c99",
                "-O2",
                "-D_POSIX_C_SOURCE=199309L",
                "-o",
                str(exe),
                str(d / "bench.c"),
            ]
            subprocess.run(cmd + [str(d / f"{p}.c") for p in prefixes], check=True)
            res["c"] = float(subprocess.run([str(exe)], capture_output=True, text=True).stdout)
    return res


def _table(rt: list[float], steps: dict[str, float]) -> str:
    ms = sorted(x * 1e3 for x in rt)
    p99 = ms[min(len(ms) - 1, int(round(0.99 * (len(ms) - 1))))]
    lines = [
        BEGIN,
        f"Measured with `python benchmarks/bus_latency.py --write-doc` on {platform.machine()}, "
        f"Python {platform.python_version()} ({len(rt)} round trips; 2 shared vCPUs).",
        "",
        "| quantity | median | p99 |",
        "| --- | ---: | ---: |",
        f"| round trip event -> enabled sets, `hshc serve` on loopback (ms) | "
        f"{statistics.median(ms):.3f} | {p99:.3f} |",
        "",
        "| generated supervisor code | ns per step (`step` + `enabled`), best of 5 |",
        "| --- | ---: |",
    ]
    lines += [f"| {lang} | {v:,.1f} |" for lang, v in sorted(steps.items())]
    return "\n".join([*lines, END])


def main() -> None:
    """Run both measurements, print the table, optionally write it into the doc."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--events", type=int, default=10_000)
    ap.add_argument("--write-doc", action="store_true")
    args = ap.parse_args()
    rt = round_trips(args.events)
    steps = step_times()
    table = _table(rt, steps)
    print(table)
    if args.write_doc:
        text = DOC.read_text()
        if BEGIN in text:
            head, rest = text.split(BEGIN, 1)
            text = head + table + rest.split(END, 1)[1]
        else:
            text = text.rstrip("\n") + "\n\n## Supervisor process and generated code (issue 28)\n\n"
            text += table + "\n"
        DOC.write_text(text)


if __name__ == "__main__":
    main()
