"""Benchmark: the whole ``hshc synth --method symbolic`` process, guards written (issue 25).

Cases, each a fresh process timed from outside under an 8 GB address-space limit (like
``ulimit -v 8000000``; 12 GB for the 100-UGV team):

* TL(N, 2) as a system file: N machine instances of ``machine.yaml`` and N-1 buffer
  specifications, each a counter variable ``n`` in ``[0, 2]`` (``guard: n < 2``,
  ``updates: {n: n + 1}`` on the upstream ``f``; the reverse on the downstream ``s``;
  marked where ``n == 0``).  The same system through the explicit engine
  (``--mode monolithic --method explicit``) for the small N, in the same run; the
  supervisor sizes of both must agree (else the benchmark stops).
* The field team ``models/field_team.yaml`` with ``-p n_ugv=N``.

The peak BDD nodes (CUDD's peak of live nodes) and the step times are read from the
process's output (the report leaves them out: it is the same on every run).  Run
``python benchmarks/symbolic.py [--write-doc]`` (see benchmarks/README.md); ``--write-doc``
rewrites the table in docs/performance.md.
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from docblock import write_block

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

MACHINE = """\
kind: automaton
name: Machine
events: [{name: s, controllable: true}, {name: f, controllable: false}]
states: [{name: idle, initial: true, marked: true}, {name: busy}]
transitions: [{from: idle, event: s, to: busy}, {from: busy, event: f, to: idle}]
"""

BUFFER = """\
kind: specification
name: Buffer
vars: {{n: {{type: int, range: [0, {K}], init: 0, description: "parts in the buffer"}}}}
events: [up.f, down.s]
states: [{{name: b, initial: true, marked: "n == 0"}}]
transitions:
  - {{from: b, event: up.f, to: b, guard: "n < {K}", updates: {{n: "n + 1"}}}}
  - {{from: b, event: down.s, to: b, guard: "n > 0", updates: {{n: "n - 1"}}}}
"""


def transfer_line_system(folder: Path, N: int, K: int = 2) -> Path:
    """Write TL(N, K) as a system with counter buffers into ``folder``; its path.

    Parameters
    ----------
    folder : Path
    N, K : int
    """
    (folder / ".hshc-project").write_text("")
    (folder / "machine.yaml").write_text(MACHINE)
    (folder / "buffer.yaml").write_text(BUFFER.format(K=K))
    specs = "\n".join(
        f"  - {{name: B{i}, file: buffer.yaml, bind: {{up: M{i}, down: M{i + 1}}}}}"
        for i in range(1, N)
    )
    text = (
        f"kind: system\nname: TL_{N}_{K}\nparameters: {{n: {N}}}\n"
        "instances:\n  - {name: 'M{i}', model: machine.yaml, count: n}\n"
        f"specifications:\n{specs}\n"
    )
    p = folder / "tl.yaml"
    p.write_text(text)
    return p


def _limit(gb: float):
    def pre() -> None:
        b = int(gb * 1e9)
        resource.setrlimit(resource.RLIMIT_AS, (b, b))

    return pre


def run_synth(args: list[str], out: Path, gb: float, timeout: float) -> dict:
    """One ``hshc synth`` process: wall seconds, exit code, peak RSS and its report.

    Parameters
    ----------
    args : list of str
    out : Path
    gb : float
        Address-space limit.
    timeout : float
    """
    hshc = str(Path(sys.executable).with_name("hshc"))
    cmd = ["/usr/bin/time", "-f", "MAXRSS %M", hshc, "-q", "synth"]
    cmd += [*args, "--out", str(out)]
    t0 = time.perf_counter()
    try:
        p = subprocess.run(
            cmd, capture_output=True, text=True, timeout=timeout, preexec_fn=_limit(gb)
        )
    except subprocess.TimeoutExpired:
        return {"seconds": None, "rc": "timeout"}
    wall = time.perf_counter() - t0
    m = re.search(r"MAXRSS (\d+)", p.stderr)
    peak = int(m.group(1)) / 1024 if m else 0.0
    r: dict = {"seconds": wall, "rc": p.returncode, "peak_mib": peak, "stderr": p.stderr[-400:]}
    rep = out / "report.txt"
    if rep.is_file():
        text = rep.read_text()
        m = re.search(r"supervisor \(closed loop\): ([\d,]+) states, ([\d,]+) transitions", text)
        if m:
            r["states"], r["transitions"] = (int(x.replace(",", "")) for x in m.groups())
        m = re.search(r"peak ([\d,]+) live BDD nodes", p.stdout)  # not in the report
        if m:
            r["peak_nodes"] = int(m.group(1).replace(",", ""))
        block = text.split("Guards (", 1)[-1].split("\n\n", 1)[0]
        r["guards"] = len(re.findall(r"^  \S+: ", block, re.M))
        m = re.search(r"nonconflicting \(plant with all modular supervisors\): (\w+)", text)
        r["nonconflicting"] = m.group(1) if m else "–"
    sj = out / "synthesis.json"
    if sj.is_file():  # the explicit engine's monolithic supervisor
        sup = json.loads(sj.read_text())["supervisors"][0]
        r["states"], r["transitions"] = sup["states"], sup["transitions"]
        r.pop("guards", None)
    return r


def main() -> None:
    """Run the cases and print (or write) the table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tl", type=int, nargs="*", default=[8, 10, 20, 30])
    ap.add_argument("--explicit", type=int, nargs="*", default=[8, 10])
    ap.add_argument("--team", type=int, nargs="*", default=[20, 50, 100])
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--write-doc", action="store_true")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        for N in a.tl:
            d = base / f"tl{N}"
            d.mkdir()
            sysf = transfer_line_system(d, N)
            sym = run_synth([str(sysf), "--method", "symbolic"], d / "sym", 8, a.timeout)
            ex = None
            if N in a.explicit:
                ex = run_synth(
                    [str(sysf), "--mode", "monolithic", "--method", "explicit"],
                    d / "ex",
                    8,
                    a.timeout,
                )
                if (ex.get("states"), ex.get("transitions")) != (
                    sym.get("states"),
                    sym.get("transitions"),
                ):
                    raise SystemExit(f"TL({N},2): engines disagree: {sym} {ex}")
            rows.append((f"TL({N}, 2)", sym, ex))
            print(rows[-1][0], sym, ex, flush=True)
        for N in a.team:
            d = base / f"team{N}"
            sym = run_synth(
                [str(ROOT / "models/field_team.yaml"), "-p", f"n_ugv={N}", "--method", "symbolic"],
                d,
                12,
                a.timeout,
            )
            rows.append((f"field team, {N} UGVs", sym, None))
            print(rows[-1][0], sym, flush=True)
    lines = table(rows)
    print("\n".join(lines))
    if a.write_doc:
        write_block(ROOT / "docs/performance.md", lines, lines[0], lines[-1])


def _s(x: float | None) -> str:
    return "–" if x is None else f"{x:.1f}"


def table(rows: list) -> list[str]:
    """The markdown block.

    Parameters
    ----------
    rows : list of (case, symbolic run, explicit run or None)
    """
    out = [
        "<!-- symbolic-guards:begin -->",
        "",
        "| case | supervisor states | transitions | symbolic s | peak BDD nodes | peak MiB "
        "| guards | modular nonconflicting | explicit s | explicit MiB |",
        "|---|---:|---:|---:|---:|---:|---:|---|---:|---:|",
    ]
    for name, s, e in rows:
        st = f"{s['states']:,}" if "states" in s else str(s.get("rc"))
        tr = f"{s['transitions']:,}" if "transitions" in s else ""
        out.append(
            f"| {name} | {st} | {tr} | {_s(s.get('seconds'))} | "
            f"{s.get('peak_nodes', 0):,} | {s.get('peak_mib', 0):.0f} | {s.get('guards', '')} | "
            f"{s.get('nonconflicting', '–')} | "
            + (f"{_s(e.get('seconds'))} | {e.get('peak_mib', 0):.0f} |" if e else "– | – |")
        )
    out += ["", "<!-- symbolic-guards:end -->"]
    return out


if __name__ == "__main__":
    main()
