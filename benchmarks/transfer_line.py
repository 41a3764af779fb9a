"""Benchmark: supcon on the transfer line TL(N, K), hshc against libFAUDES and TCT.

TL(N, K): N machines M_i (idle -s_i-> busy -f_i-> idle, s_i controllable, f_i not;
idle initial and marked) and, between consecutive machines, a buffer of capacity K as
the specification (f_i puts a part in, s_{i+1} takes one out; empty marked).

hshc is timed from the components (composition included); libFAUDES is timed on
Parallel(machines) + Parallel(buffers) + InvProject (self-loops) + SupCon; TCT (pitct)
on sync + sync + selfloop + supcon.
Every run is a fresh subprocess so peak memory (ru_maxrss) is per run.

The *whole-process* columns time what a user runs: ``hshc synth --plant M1.gen ...
--spec B1.gen ... --out DIR --json F`` as its own process (interpreter start, imports,
reading the files, the verdicts, synthesis, every output file written), measured from
outside, under an 8 GB address-space limit (like ``ulimit -v 8000000``).

Run ``python benchmarks/transfer_line.py`` (see benchmarks/README.md).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from docblock import write_block

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def transfer_line(N: int, K: int = 2):
    """The components of TL(N, K) as hshc automata: (machines, buffers)."""
    from hshc.des import Automaton

    machines = [
        Automaton.from_lists(
            f"M{i}",
            ["idle", "busy"],
            [f"s{i}", f"f{i}"],
            [("idle", f"s{i}", "busy"), ("busy", f"f{i}", "idle")],
            "idle",
            ["idle"],
            [f"s{i}"],
        )
        for i in range(1, N + 1)
    ]
    buffers = []
    for i in range(1, N):
        st = [str(k) for k in range(K + 1)]
        tr = [(str(k), f"f{i}", str(k + 1)) for k in range(K)]
        tr += [(str(k + 1), f"s{i + 1}", str(k)) for k in range(K)]
        buffers.append(
            Automaton.from_lists(f"B{i}", st, [f"f{i}", f"s{i + 1}"], tr, "0", ["0"], [f"s{i + 1}"])
        )
    return machines, buffers


def run_hshc(N: int, K: int) -> dict:
    from hshc.des import supcon

    machines, buffers = transfer_line(N, K)
    t = time.perf_counter()
    S = supcon(machines, buffers)
    dt = time.perf_counter() - t
    return {"states": S.n_states, "transitions": S.n_transitions, "seconds": dt}


def run_faudes(N: int, K: int) -> dict:
    import faudes

    machines, buffers = transfer_line(N, K)

    def gen(A, ctrl_events):
        g = faudes.System()
        for e, c in zip(A.events, A.controllable, strict=True):
            g.InsEvent(e)
            if c:
                g.SetControllable(e)
        for i in range(A.n_states):
            g.InsState(f"q{i}")
        g.SetInitState(f"q{A.initial}")
        for i in range(A.n_states):
            if A.marked[i]:
                g.SetMarkedState(f"q{i}")
        for a, e, b in zip(A.src, A.evt, A.dst, strict=True):
            g.SetTransition(f"q{a}", A.events[int(e)], f"q{b}")
        return g

    gm = [gen(m, None) for m in machines]
    gb = [gen(b, None) for b in buffers]
    t = time.perf_counter()
    plant = gm[0]
    for g in gm[1:]:
        r = faudes.System()
        faudes.Parallel(plant, g, r)
        plant = r
    spec = gb[0]
    for g in gb[1:]:
        r = faudes.Generator()
        faudes.Parallel(spec, g, r)
        spec = r
    faudes.InvProject(spec, plant.Alphabet())  # self-loop the plant's other events
    sup = faudes.System()
    faudes.SupCon(plant, spec, sup)
    dt = time.perf_counter() - t
    return {"states": sup.Size(), "transitions": sup.TransRelSize(), "seconds": dt}


def run_tct(N: int, K: int) -> dict:
    import pitct

    machines, buffers = transfer_line(N, K)
    # TCT events are integers: odd controllable, even uncontrollable
    code, odd, even = {}, 1, 0
    for A in machines + buffers:
        for e, c in zip(A.events, A.controllable, strict=True):
            if e in code:
                continue
            if c:
                code[e] = odd
                odd += 2
            else:
                even += 2
                code[e] = even
    with tempfile.TemporaryDirectory() as d:
        pitct.init(d, overwrite=True)
        for A in machines + buffers:
            trans = [
                (int(a), code[A.events[int(e)]], int(b))
                for a, e, b in zip(A.src, A.evt, A.dst, strict=True)
            ]
            pitct.create(A.name, A.n_states, trans, [int(i) for i in A.marked.nonzero()[0]])
        t = time.perf_counter()
        pitct.sync("PLANT", *[m.name for m in machines])
        pitct.sync("SPEC0", *[b.name for b in buffers])
        spec_events = {e for b in buffers for e in b.events}
        free = sorted(code[e] for e in code if e not in spec_events)
        pitct.selfloop("SPEC", "SPEC0", free)  # TCT's supcon meets: self-loop the rest
        pitct.supcon("SUP", "PLANT", "SPEC")
        dt = time.perf_counter() - t
        return {
            "states": pitct.statenum("SUP"),
            "transitions": pitct.transnum("SUP"),
            "seconds": dt,
        }


def run_symbolic(N: int, K: int) -> dict:
    from hshc.des.symbolic import symbolic_supcon

    machines, buffers = transfer_line(N, K)
    r = symbolic_supcon(machines, buffers)
    return {"states": r.states, "transitions": r.transitions, "seconds": r.seconds}


#: Address-space limit of the whole-process runs (bytes), as ``ulimit -v 8000000``.
WHOLE_AS_LIMIT = 8_000_000 * 1024


def read_back(path: str) -> dict:
    """Read a supervisor file the way ``hshc`` reads inputs, then write it again with the
    writer of its format, in this (fresh) process: seconds of each and the bytes."""
    from hshc.export.gen import iter_gen
    from hshc.export.yamlfmt import iter_yaml
    from hshc.ostune import keep_freed_memory
    from hshc.synthesis.io import YAML_HEADER, load_automaton_file

    keep_freed_memory()  # as hshc synth runs
    t = time.perf_counter()
    A = load_automaton_file(path)
    read_s = time.perf_counter() - t
    p = Path(path)
    out = p.with_name("again" + p.suffix)
    anonymous = A.state_names == tuple(f"q{i}" for i in range(A.n_states))
    t = time.perf_counter()
    with open(out, "wb") as f:
        if p.suffix == ".gen":
            chunks = iter_gen(A)
        else:  # states q0, q1, ... in the file were the supervisor's anonymous states
            f.write(YAML_HEADER.encode())
            chunks = iter_yaml(
                A.replace(state_names=None) if anonymous else A, description="monolithic supervisor"
            )
        for c in chunks:
            f.write(c)
    write_s = time.perf_counter() - t
    # a YAML file of named states keeps their identifiers, not the original names
    same = out.read_bytes() == p.read_bytes() if p.suffix == ".gen" or anonymous else None
    out.unlink()
    return {
        "read_s": read_s,
        "write_s": write_s,
        "bytes": p.stat().st_size,
        "transitions": A.n_transitions,
        "identical": same,
    }


def run_whole(N: int, K: int, readback: bool = False) -> dict:
    """``hshc synth`` on TL(N, K) written as .gen files, as a separate process; with
    ``readback``, SUPER.gen and SUPER.yaml are then read back (each in a fresh process)."""
    from hshc.export import save_gen

    machines, buffers = transfer_line(N, K)
    with tempfile.TemporaryDirectory() as d:
        args = [sys.executable, "-m", "hshc.cli", "synth"]
        for kind, group in (("--plant", machines), ("--spec", buffers)):
            for A in group:
                save_gen(A, Path(d) / f"{A.name}.gen")
                args += [kind, str(Path(d) / f"{A.name}.gen")]
        args += ["--out", str(Path(d) / "out"), "--json", str(Path(d) / "out.json")]

        def limit() -> None:
            resource.setrlimit(resource.RLIMIT_AS, (WHOLE_AS_LIMIT, WHOLE_AS_LIMIT))

        t = time.perf_counter()
        p = subprocess.run(args, capture_output=True, text=True, preexec_fn=limit)
        dt = time.perf_counter() - t
        if p.returncode != 0:
            raise RuntimeError(f"hshc synth N={N} failed (exit {p.returncode}):\n{p.stderr}")
        doc = json.loads((Path(d) / "out.json").read_text())
        size = sum(f.stat().st_size for f in (Path(d) / "out").iterdir())
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        back = {}
        if readback:
            for ext in ("gen", "yaml"):
                target = Path(d) / "out" / f"SUPER.{ext}"
                if not target.exists():  # not written by default at this size: make it
                    subprocess.run(
                        [
                            sys.executable,
                            "-m",
                            "hshc.cli",
                            "-q",
                            "synth",
                            *args[4:-4],
                            "--out",
                            str(Path(d) / "more"),
                            "--formats",
                            ext,
                        ],
                        check=True,
                        capture_output=True,
                        preexec_fn=limit,
                    )
                    (Path(d) / "more" / f"SUPER.{ext}").rename(target)
                q = subprocess.run(
                    [
                        sys.executable,
                        __file__,
                        "--child-read",
                        str(Path(d) / "out" / f"SUPER.{ext}"),
                    ],
                    capture_output=True,
                    text=True,
                    preexec_fn=limit,
                )
                if q.returncode != 0:
                    raise RuntimeError(f"reading back SUPER.{ext} failed:\n{q.stderr}")
                back[ext] = json.loads(q.stdout.strip().splitlines()[-1])
    sup = doc["supervisors"][0]
    return {
        "states": sup["states"],
        "transitions": sup["transitions"],
        "seconds": dt,
        "child_peak_mib": peak,
        "written_mib": size / 2**20,
        "readback": back,
    }


TOOLS = {
    "hshc": run_hshc,
    "libfaudes": run_faudes,
    "tct": run_tct,
    "whole": run_whole,
    "whole+readback": lambda N, K: run_whole(N, K, readback=True),
    "symbolic": run_symbolic,
}


def child(tool: str, N: int, K: int) -> None:
    out = TOOLS[tool](N, K)
    out["peak_mib"] = out.pop("child_peak_mib", None) or (
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    )
    print(json.dumps(out))


def measure(tool: str, N: int, K: int, timeout: float) -> dict | None:
    """Run one measurement in a fresh process; None if the tool is missing or times out."""
    cmd = [sys.executable, __file__, "--child", tool, str(N), str(K)]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"timeout": timeout}
    if p.returncode != 0:
        if "ModuleNotFoundError" in p.stderr:
            return None
        raise RuntimeError(f"{tool} N={N} failed:\n{p.stderr}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=3, metavar=("TOOL", "N", "K"), help=argparse.SUPPRESS)
    ap.add_argument("--child-read", metavar="FILE", help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, nargs="+", default=list(range(4, 11)), help="line lengths")
    ap.add_argument("--k", type=int, default=2, help="buffer capacity")
    ap.add_argument(
        "--compare-up-to",
        type=int,
        default=8,
        help="run libFAUDES and TCT for N up to this (they take minutes beyond)",
    )
    ap.add_argument("--repeat", type=int, default=3, help="hshc runs per N (best is kept)")
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument(
        "--no-whole", action="store_true", help="skip the whole-process 'hshc synth' runs"
    )
    ap.add_argument(
        "--write-doc", action="store_true", help="rewrite the table in docs/performance.md"
    )
    ap.add_argument(
        "--symbolic",
        type=int,
        nargs="+",
        metavar="N",
        help="only count supcon on BDDs (hshc.des.symbolic) for these N, next to "
        "the explicit engine up to --compare-up-to, and write that table",
    )
    args = ap.parse_args()
    if args.child_read:
        print(json.dumps(read_back(args.child_read)))
        return
    if args.child:
        tool, N, K = args.child
        child(tool, int(N), int(K))
        return
    if args.symbolic:
        symbolic_table(args)
        return
    rows = []
    print(
        f"{'N':>3} {'tool':>10} {'states':>10} {'transitions':>12} {'seconds':>9} "
        f"{'peak MiB':>9} {'ratio':>7}"
    )
    for N in args.n:
        runs = [measure("hshc", N, args.k, args.timeout) for _ in range(args.repeat)]
        best = min(runs, key=lambda r: r["seconds"])
        best["peak_mib"] = max(r["peak_mib"] for r in runs)
        row = {"N": N, "hshc": best}
        print(
            f"{N:>3} {'hshc':>10} {best['states']:>10,} {best['transitions']:>12,} "
            f"{best['seconds']:>9.3f} {best['peak_mib']:>9.0f}"
        )
        if not args.no_whole:
            wruns = [
                measure("whole+readback" if i == 0 else "whole", N, args.k, args.timeout)
                for i in range(args.repeat)
            ]
            w = min(wruns, key=lambda r: r["seconds"])
            w["peak_mib"] = max(r["peak_mib"] for r in wruns)
            w["readback"] = wruns[0]["readback"]
            row["whole"] = w
            print(
                f"{N:>3} {'synth':>10} {w['states']:>10,} {w['transitions']:>12,} "
                f"{w['seconds']:>9.3f} {w['peak_mib']:>9.0f}   (whole process, "
                f"{w['written_mib']:.0f} MiB written)"
            )
            for ext, b in w["readback"].items():
                print(
                    f"{N:>3} {'read ' + ext:>10} {b['bytes'] / 2**20:>9.0f} MiB  read "
                    f"{b['read_s']:.3f} s, written again {b['write_s']:.3f} s"
                    f"{'  BYTES DIFFER' if b['identical'] is False else ''}"
                )
        if N <= args.compare_up_to:
            for tool in ("libfaudes", "tct"):
                r = measure(tool, N, args.k, args.timeout)
                if r is None:
                    print(f"{N:>3} {tool:>10} (not installed, skipped)")
                    continue
                if "timeout" in r:
                    print(f"{N:>3} {tool:>10} timed out after {r['timeout']:.0f} s")
                    continue
                ratio = r["seconds"] / best["seconds"]
                r["ratio"] = ratio
                if "whole" in row:
                    r["whole_ratio"] = r["seconds"] / row["whole"]["seconds"]
                row[tool] = r
                agree = (r["states"], r["transitions"]) == (best["states"], best["transitions"])
                print(
                    f"{N:>3} {tool:>10} {r['states']:>10,} {r['transitions']:>12,} "
                    f"{r['seconds']:>9.3f} {r['peak_mib']:>9.0f} {ratio:>6.1f}x"
                    f"{'' if agree else '  SIZE DISAGREES'}"
                )
        rows.append(row)
    if args.write_doc:
        write_doc(rows, args.k, args.repeat)


def symbolic_table(args: argparse.Namespace) -> None:
    """BDD counts for large N, checked against the explicit engine where it fits."""
    rows = []
    for N in args.symbolic:
        sym = measure("symbolic", N, args.k, args.timeout)
        if sym is None:
            raise SystemExit("the 'dd' package is not installed: pip install dd")
        ex = measure("hshc", N, args.k, args.timeout) if N <= args.compare_up_to else None
        if ex and (ex["states"], ex["transitions"]) != (sym["states"], sym["transitions"]):
            raise SystemExit(f"N={N}: symbolic and explicit counts disagree: {sym} {ex}")
        print(
            f"{N:>3} symbolic {sym['states']:>16,} {sym['transitions']:>18,} "
            f"{sym['seconds']:>8.3f} s {sym['peak_mib']:>6.0f} MiB"
            + (f"   explicit {ex['seconds']:.3f} s {ex['peak_mib']:.0f} MiB" if ex else "")
        )
        rows.append({"N": N, "symbolic": sym, "explicit": ex})
    if not args.write_doc:
        return
    path = ROOT / "docs" / "performance.md"
    begin, end = "<!-- symbolic:begin -->", "<!-- symbolic:end -->"
    lines = [
        begin,
        "",
        f"supcon on TL(N, {args.k}) counted on BDDs (`hshc.des.symbolic`, CUDD "
        "via `dd`), seconds of the computation, peak = max resident set of the process; "
        "explicit = `hshc.des.supcon` in the same run, where it fits.",
        "",
        "| N | states | transitions | BDD s | BDD peak MiB | explicit s | explicit peak MiB |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        s, e = r["symbolic"], r["explicit"]
        lines.append(
            f"| {r['N']} | {s['states']:,} | {s['transitions']:,} | {s['seconds']:.3f} | "
            f"{s['peak_mib']:.0f} | "
            + (f"{e['seconds']:.3f} | {e['peak_mib']:.0f} |" if e else "– | – |")
        )
    lines += ["", end]
    write_block(
        path,
        lines,
        begin,
        end,
        before="## Synthesis: all of Algorithm 1",
        head="## Synthesis: supcon on BDDs beyond explicit memory\n\n",
    )


def write_doc(rows: list[dict], K: int, repeat: int = 3) -> None:
    path = ROOT / "docs" / "performance.md"
    begin, end = "<!-- transfer-line:begin -->", "<!-- transfer-line:end -->"
    lines = [
        begin,
        "",
        f"supcon on TL(N, {K}), from the components (composition included); best of "
        f"{repeat} runs for hshc; peak = max resident set of the process. *synth* = the "
        "whole `hshc synth --plant ... --spec ... --out DIR --json F` process (start-up, "
        "reading, verdicts, synthesis, every file written: by default above 1,000,000 "
        f"transitions only SUPER.gen and SUPERDAT.txt), best of {repeat}, under an 8 GB "
        "address-space limit; *ratio* = reference time / hshc time in this run; "
        "*read .gen / .yaml* = reading the written SUPER.gen / SUPER.yaml back (as "
        "`hshc` reads inputs, a fresh process each) / writing the same file again "
        "in that process, seconds (a SUPER.yaml not written by default is made for this "
        "by a separate run).",
        "",
        "| N | states | transitions | hshc s | hshc peak MiB | synth s (whole) | "
        "synth peak MiB | written MiB | read .gen / write s | read .yaml / write s | "
        "libFAUDES s | ratio | ratio to synth | TCT s | ratio |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        h = r["hshc"]
        w = r.get("whole")
        f = r.get("libfaudes")
        t = r.get("tct")
        lines.append(
            f"| {r['N']} | {h['states']:,} | {h['transitions']:,} | {h['seconds']:.3f} | "
            f"{h['peak_mib']:.0f} | "
            + (
                f"{w['seconds']:.3f} | {w['peak_mib']:.0f} | {w['written_mib']:.0f} | "
                if w
                else "– | – | – | "
            )
            + "".join(
                f"{b['read_s']:.2f} / {b['write_s']:.2f} | " if b else "– | "
                for b in ((w or {}).get("readback", {}).get(x) for x in ("gen", "yaml"))
            )
            + (f"{f['seconds']:.3f} | {f['ratio']:.1f}x | " if f else "– | – | ")
            + (f"{f['whole_ratio']:.1f}x | " if f and "whole_ratio" in f else "– | ")
            + (f"{t['seconds']:.3f} | {t['ratio']:.1f}x |" if t else "– | – |")
        )
    lines += ["", end]
    write_block(path, lines, begin, end)


if __name__ == "__main__":
    main()
