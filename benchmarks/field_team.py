"""Benchmark: all of Algorithm 1 for 1 UAV + N UGVs (issue 13), whole `hshc synth` process.

For each N, in fresh processes timed from outside (wall seconds, peak resident memory of
that process from ``os.wait4``):

* ``hshc synth models/field_team.yaml -p n_ugv=N`` with the default ``--method auto``
  (explicit product up to 25,000 plant states, i.e. N <= 6, symmetry reduction beyond):
  every local supervisor, controllability and nonblocking of every K_i, nonconflict of
  the six supervisors, and the centralized comparison;
* for N <= ``--explicit-up-to`` also ``--method explicit`` and ``--method symmetric``
  (the ratio explicit / symmetric);
* the same team with a deliberately broken seventh spec
  (``tests/data/synth/field_team_conflict.yaml``): the conflict is found, with a
  shortest witness;
* libFAUDES (``faudes``), for N <= ``--faudes-up-to``: the nonconflict check alone --
  Parallel of the plant components and the six explicit supervisors, then
  IsNonblocking (the supervisors are built by hshc first, not timed).  The ratio is
  libFAUDES's nonconflict check over hshc's whole run (auto).

Run ``python benchmarks/field_team.py --write-doc`` (see benchmarks/README.md).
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

from docblock import write_block

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TEAM = ROOT / "models" / "field_team.yaml"
BROKEN = ROOT / "tests" / "data" / "synth" / "field_team_conflict.yaml"


def timed(cmd: list[str], timeout: float) -> tuple[float, float, str, int]:
    """(wall s, peak MiB, stdout, exit code) of one process; peak from ``os.wait4``."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out:
        p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.DEVNULL, env=env, cwd=ROOT)
        deadline = t + timeout
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                p.kill()
                os.wait4(p.pid, 0)
                return float("inf"), float("nan"), "", -9
            time.sleep(0.02)
        dt = time.perf_counter() - t
        out.seek(0)
        return dt, usage.ru_maxrss / 1024, out.read(), os.waitstatus_to_exitcode(status)


def synth(system: Path, n: int, method: str, timeout: float) -> dict:
    """One ``hshc synth`` process; its verdicts come from synthesis.json."""
    with tempfile.TemporaryDirectory() as d:
        cmd = [
            sys.executable,
            "-m",
            "hshc.cli",
            "synth",
            str(system),
            "-p",
            f"n_ugv={n}",
            "--method",
            method,
            "--out",
            d,
        ]
        dt, peak, _, rc = timed(cmd, timeout)
        if rc != 0:
            return {"seconds": dt, "failed": rc}
        doc = json.loads((Path(d) / "synthesis.json").read_text())
    return {
        "seconds": dt,
        "peak_mib": peak,
        "method": doc["method"],
        "nonconflicting": doc["nonconflicting"],
        "equal": doc["modular_equals_centralized"],
        "plant_states": doc["plant"]["states"],
        "witness": doc.get("conflict_witness"),
        "supervisor_states": {s["name"]: s["supervisor"]["states"] for s in doc["specs"]},
    }


def faudes_child(n: int) -> None:
    """Time libFAUDES's nonconflict check of the plant with the six explicit supervisors."""
    import resource

    import faudes

    from hshc.model import load_system
    from hshc.synthesis import SpecInput, modular

    s = load_system(TEAM, {"n_ugv": n})
    specs = [SpecInput(x.name, x.automaton) for x in s.specs]
    res = modular(s.name, s.components, specs, method="explicit", reduce=False, centralized=False)
    parts = [to_faudes(a) for a in [*s.components, *(r.supervisor for r in res.specs)]]
    t = time.perf_counter()
    loop = parts[0]
    for g in parts[1:]:
        r = faudes.Generator()
        faudes.Parallel(loop, g, r)
        loop = r
    ok = bool(faudes.IsNonblocking(loop))
    dt = time.perf_counter() - t
    print(
        json.dumps(
            {
                "seconds": dt,
                "nonconflicting": ok,
                "states": loop.Size(),
                "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            }
        )
    )


def to_faudes(A):  # type: ignore[no-untyped-def]
    import faudes

    g = faudes.Generator()
    for e in A.events:
        g.InsEvent(e)
    for _ in range(A.n_states):
        g.InsState()  # numbered 1..n
    g.SetInitState(A.initial + 1)
    for i in A.marked.nonzero()[0]:
        g.SetMarkedState(int(i) + 1)
    ev = [g.EventIndex(e) for e in A.events]
    for a, e, b in zip(A.src.tolist(), A.evt.tolist(), A.dst.tolist(), strict=True):
        g.SetTransition(a + 1, ev[e], b + 1)
    return g


def faudes_run(n: int, timeout: float) -> dict | None:
    dt, peak, out, rc = timed([sys.executable, __file__, "--faudes-child", str(n)], timeout)
    if rc == -9:
        return {"timeout": timeout}
    if rc != 0 or not out.strip():
        return None  # faudes not installed
    r = json.loads(out.strip().splitlines()[-1])
    r["peak_mib"] = peak
    return r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--faudes-child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, nargs="+", default=[2, 4, 6, 8, 10, 15, 20])
    ap.add_argument("--explicit-up-to", type=int, default=6)
    ap.add_argument("--faudes-up-to", type=int, default=6)
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument(
        "--write-doc",
        action="store_true",
        help="rewrite the field-team table in docs/performance.md",
    )
    args = ap.parse_args()
    if args.faudes_child is not None:
        faudes_child(args.faudes_child)
        return
    rows = []
    for n in args.n:
        row = {
            "N": n,
            "auto": synth(TEAM, n, "auto", args.timeout),
            "broken": synth(BROKEN, n, "auto", args.timeout),
        }
        if n <= args.explicit_up_to:
            row["explicit"] = synth(TEAM, n, "explicit", args.timeout)
            row["symmetric"] = synth(TEAM, n, "symmetric", args.timeout)
        if n <= args.faudes_up_to:
            row["faudes"] = faudes_run(n, args.timeout)
        print(json.dumps(row), flush=True)
        rows.append(row)
    check(rows)
    if args.write_doc:
        write_doc(rows)


def check(rows: list[dict]) -> None:
    """Every method agrees on the verdicts and supervisor sizes; say so or fail loudly."""
    for r in rows:
        runs = [r[k] for k in ("auto", "explicit", "symmetric") if k in r]
        keys = {(x["nonconflicting"], x["equal"], json.dumps(x["supervisor_states"])) for x in runs}
        if len(keys) != 1:
            raise SystemExit(f"N={r['N']}: methods disagree: {runs}")
        f = r.get("faudes")
        if f and "nonconflicting" in f and f["nonconflicting"] != r["auto"]["nonconflicting"]:
            raise SystemExit(f"N={r['N']}: libFAUDES disagrees on nonconflict")
        if r["broken"]["nonconflicting"] is not False:
            raise SystemExit(f"N={r['N']}: the broken team was not found conflicting")


def _s(x: dict | None, key: str = "seconds") -> str:
    if not x:
        return "–"
    if "timeout" in x:
        return f"> {x['timeout']:.0f}"
    return f"{x[key]:.2f}" if key == "seconds" else f"{x[key]:.0f}"


def write_doc(rows: list[dict]) -> None:
    path = ROOT / "docs" / "performance.md"
    begin, end = "<!-- field-team:begin -->", "<!-- field-team:end -->"
    lines = [
        begin,
        "",
        "Whole `hshc synth models/field_team.yaml -p n_ugv=N` process (all of Algorithm 1 "
        "and the centralized comparison), timed from outside; peak = maximum resident "
        "set of that process.  auto = the default method.  libFAUDES: its nonconflict "
        "check alone (Parallel of plant and six explicit supervisors + IsNonblocking); "
        "ratio = libFAUDES nonconflict s / hshc auto s.  Broken team: the same with "
        "`tests/data/synth/field_team_conflict.yaml`.",
        "",
        "| N | plant states | method (auto) | hshc auto s | peak MiB | nonconflicting | "
        "explicit s | symmetric s | explicit/symmetric | libFAUDES s | ratio | "
        "broken team s | conflict found, witness length |",
        "|---:|---:|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        a, ex, sy, f, b = (
            r["auto"],
            r.get("explicit"),
            r.get("symmetric"),
            r.get("faudes"),
            r["broken"],
        )
        method = "explicit" if a["method"].startswith("explicit") else "symmetry"
        speed = f"{ex['seconds'] / sy['seconds']:.1f}x" if ex and sy else "–"
        ratio = f"{f['seconds'] / a['seconds']:.2f}x" if f and "seconds" in f else "–"
        found = f"yes, {len(b['witness'])} events" if b.get("nonconflicting") is False else "NO"
        lines.append(
            f"| {r['N']} | {a['plant_states']:,} | {method} | {a['seconds']:.2f} | "
            f"{a['peak_mib']:.0f} | {'yes' if a['nonconflicting'] else 'no'} | {_s(ex)} | "
            f"{_s(sy)} | {speed} | {_s(f)} | {ratio} | {b['seconds']:.2f} | {found} |"
        )
    lines += ["", end]
    write_block(path, lines, begin, end)


if __name__ == "__main__":
    main()
