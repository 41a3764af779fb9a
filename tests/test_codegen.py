"""hshc codegen: generated C99 and Python against the engine (differential), headers, CLI.

The C code is compiled with the system compiler (``cc -std=c99 -Wall -Werror``); a
harness reads commands on stdin.  Seeded random walks drive the generated C, the
generated Python and the engine's own automaton (:class:`SupervisorBank`) side by side:
every enabled set and every step's answer must agree.
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from hshc.cli import app, codegen_files
from hshc.des import Automaton
from hshc.export.codegen import CodegenError, Provenance, component, generate, sanitize
from hshc.sim.loop.supervision import SupervisorBank

REPO = Path(__file__).resolve().parents[1]
TEAM = "models/field_team.yaml"
EXAMPLES = REPO / "examples" / "codegen"
PROV = Provenance([("in.yaml", "0" * 64)], "hshc codegen in.yaml --lang c --out x")
CC = shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler 'cc' on PATH")

HARNESS = r"""
#include <stdio.h>
#include "{p}.h"
int main(void)
{{
    char op;
    int x, i, n;
    int out[{p}_MAX_ROBOT_EVENTS];
    while (scanf(" %c %d", &op, &x) == 2) {{
        if (op == 'r') {{
            {p}_reset();
            printf("r %d\n", {p}_state());
        }} else if (op == 'a') {{
            printf("a %d\n", {p}_allows(x));
        }} else if (op == 's') {{
            n = {p}_step(x);
            printf("s %d %d\n", n, {p}_state());
        }} else {{
            n = {p}_enabled(x, out);
            printf("e");
            for (i = 0; i < n; ++i) {{
                printf(" %d", out[i]);
            }}
            printf("\n");
        }}
    }}
    return 0;
}}
"""


@cache
def _team() -> tuple[list[Automaton], dict[str, str]]:
    from hshc.cli import _team_supervisors

    sups, owners, _ = _team_supervisors(REPO / TEAM, {}, 10**7)
    return sups, owners


def _walk(sup: Automaton, owners: dict[str, str], seed: int, n: int) -> list[str]:
    """Commands of a seeded random walk: enabled sets of every robot, then one event
    (mostly an enabled one, sometimes any event of the alphabet), now and then a reset."""
    c = component(sup, owners)
    rng = np.random.default_rng(seed)
    d = sup.delta()
    state = sup.initial
    cmds = []
    for _ in range(n):
        cmds += [f"e {r}" for r in range(len(c.robots))]
        cmds.append(f"e {len(c.robots)}")  # an unknown robot: nothing enabled
        on = [e for e in range(sup.n_events) if d[state, e] >= 0]
        if rng.random() < 0.03:
            cmds.append("r 0")
            state = sup.initial
            continue
        e = int(rng.choice(on)) if on and rng.random() < 0.8 else int(rng.integers(sup.n_events))
        cmds += [f"a {e}", f"a {sup.n_events}", f"s {e}"]  # and an unknown event
        if d[state, e] >= 0:
            state = int(d[state, e])
    return cmds


def _engine(sup: Automaton, owners: dict[str, str], cmds: list[str]) -> list[str]:
    """The expected answers, from the runtime's own SupervisorBank."""
    c = component(sup, owners)
    bank = SupervisorBank([sup])
    out = []
    for cmd in cmds:
        op, x = cmd.split()
        k = int(x)
        if op == "r":
            bank = SupervisorBank([sup])
            out.append(f"r {bank.state[0]}")
        elif op == "a":
            out.append(f"a {int(k < sup.n_events and bank.enabled(sup.events[k]))}")
        elif op == "s":
            ok = bank.enabled(sup.events[k])
            bank.execute(sup.events[k])
            out.append(f"s {int(ok)} {bank.state[0]}")
        else:
            evs = c.robot_events(k) if k < len(c.robots) else []
            out.append(" ".join(["e", *(str(e) for e in evs if bank.enabled(sup.events[e]))]))
    return out


def _python(path: Path, cmds: list[str]) -> list[str]:
    spec = importlib.util.spec_from_file_location(f"gen_{path.stem}", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert not any(m.startswith("hshc") for m in getattr(mod, "__dict__", {}) if m != "__name__")
    sv = mod.Supervisor()
    out = []
    for cmd in cmds:
        op, x = cmd.split()
        k = int(x)
        if op == "r":
            sv.reset()
            out.append(f"r {sv.state()}")
        elif op == "a":
            out.append(f"a {int(sv.allows(k))}")
        elif op == "s":
            out.append(f"s {int(sv.step(k))} {sv.state()}")
        else:
            out.append(" ".join(["e", *(str(e) for e in sv.enabled(k))]))
    return out


def _compile(folder: Path, prefix: str) -> Path:
    (folder / "harness.c").write_text(HARNESS.format(p=prefix))
    exe = folder / f"{prefix}_harness"
    flags = ["-std=c99", "-Wall", "-Werror", "-pedantic", "-O1"]
    src = [str(folder / "harness.c"), str(folder / f"{prefix}.c")]
    r = subprocess.run([CC, *flags, "-o", str(exe), *src], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


def _c(exe: Path, cmds: list[str]) -> list[str]:
    r = subprocess.run(
        [str(exe)], input="\n".join(cmds) + "\n", capture_output=True, text=True, check=True
    )
    return r.stdout.splitlines()


def _differential(tmp: Path, sup: Automaton, owners: dict[str, str], seed: int, n: int) -> int:
    """Run one walk on the three sides; return how many steps were accepted."""
    cfiles = generate([sup], owners, "c", PROV)
    pyfiles = generate([sup], owners, "python", PROV)
    for name, text in {**cfiles, **pyfiles}.items():
        (tmp / name).write_text(text)
    prefix = component(sup, owners).prefix
    cmds = _walk(sup, owners, seed, n)
    want = _engine(sup, owners, cmds)
    assert _python(tmp / f"{prefix}.py", cmds) == want
    if CC is not None:
        assert _c(_compile(tmp, prefix), cmds) == want
    return sum(line.startswith("s 1") for line in want)


def test_paper_supervisors_agree_with_the_engine(tmp_path: Path) -> None:
    sups, owners = _team()
    assert len(sups) == 6
    for k, sup in enumerate(sups):
        d = tmp_path / sup.name
        d.mkdir()
        assert _differential(d, sup, owners, seed=k, n=400) > 100  # the walk does move


def _random_automaton(rng: np.random.Generator, k: int) -> tuple[Automaton, dict[str, str]]:
    n, m = int(rng.integers(1, 25)), int(rng.integers(1, 9))
    weird = ["a.b", "a-b", "a_b", "1x", "é", "x y", "ev", "ev"]  # collide once sanitized
    events = [
        f"{weird[j % len(weird)]}{j // len(weird) if j >= len(weird) else ''}" for j in range(m)
    ]
    events = list(dict.fromkeys(events + [f"e{j}" for j in range(m)]))[:m]
    src, evt, dst = [], [], []
    for s in range(n):
        for e in range(m):
            if rng.random() < 0.4:
                src.append(s), evt.append(e), dst.append(int(rng.integers(n)))
    sup = Automaton.from_arrays(
        f"R{k}.sup",
        events,
        rng.random(m) < 0.6,
        n,
        int(rng.integers(n)),
        rng.random(n) < 0.5,
        src,
        evt,
        dst,
        state_names=[f"q{s}*" if s % 3 == 0 else f"q{s}" for s in range(n)],
    )
    owners = {e: f"r{int(rng.integers(3))}" for e in events if rng.random() < 0.9}
    return sup, owners


def test_random_automata_agree_with_the_engine(tmp_path: Path) -> None:
    rng = np.random.default_rng(28)
    moved = 0
    for k in range(12):
        sup, owners = _random_automaton(rng, k)
        d = tmp_path / f"r{k}"
        d.mkdir()
        moved += _differential(d, sup, owners, seed=100 + k, n=150)
    assert moved > 300


@needs_cc
def test_all_paper_supervisors_link_together(tmp_path: Path) -> None:
    """Six components in one program: no symbol clashes, headers compile as C99."""
    sups, owners = _team()
    for name, text in generate(sups, owners, "c", PROV).items():
        (tmp_path / name).write_text(text)
    prefixes = [component(s, owners).prefix for s in sups]
    main = "".join(f'#include "{p}.h"\n' for p in prefixes)
    main += "int main(void) { int s = 0;\n"
    main += "".join(f"    {p}_reset(); s += {p}_state();\n" for p in prefixes)
    main += "    return s < 0; }\n"
    (tmp_path / "main.c").write_text(main)
    srcs = [str(tmp_path / f"{p}.c") for p in prefixes]
    r = subprocess.run(
        [
            CC,
            "-std=c99",
            "-Wall",
            "-Werror",
            "-pedantic",
            "-o",
            str(tmp_path / "all"),
            str(tmp_path / "main.c"),
            *srcs,
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert subprocess.run([str(tmp_path / "all")]).returncode == 0


def test_header_records_inputs_version_command_and_names() -> None:
    sups, owners = _team()
    prov = Provenance([("models/x.yaml", "ab" * 32)], "hshc codegen models/x.yaml --lang c --out o")
    files = generate(sups[:1], owners, "c", prov)
    h = files[f"{component(sups[0], owners).prefix}.h"]
    assert "Generated by hshc 0.1.0" in h and "abab" in h and "models/x.yaml" in h
    assert "Command: hshc codegen models/x.yaml --lang c --out o" in h
    for e, ident in zip(sups[0].events, sanitize(sups[0].events), strict=True):
        assert f"_EV_{ident} = {e}" in h  # the documented name table
    py = generate(sups[:1], owners, "python", prov)
    text = next(iter(py.values()))
    assert "Generated by hshc 0.1.0" in text and "import" not in text


def test_sanitize_keeps_names_distinct() -> None:
    names = ["a.b", "a-b", "a_b", "a_b_2", "é", "_"]
    out = sanitize(names)
    assert len(set(out)) == len(out) and all(x.isidentifier() or x[0].isdigit() for x in out)
    assert out[:3] == ["a_b", "a_b_2", "a_b_3"] and out[4:] == ["_", "__2"]


def test_online_supervisor_is_refused() -> None:
    class Online:
        name = "S_big"

    with pytest.raises(CodegenError, match="on-line supervisor"):
        component(Online(), {})


def test_examples_are_up_to_date(monkeypatch: pytest.MonkeyPatch) -> None:
    """examples/codegen/ is what ``hshc codegen`` writes today (regenerate: see its README)."""
    monkeypatch.chdir(REPO)
    for lang in ("c", "python"):
        files, _ = codegen_files(Path(TEAM), lang, Path(f"examples/codegen/{lang}"), {})
        folder = EXAMPLES / lang
        on_disk = {p.name for p in folder.iterdir() if p.suffix in (".c", ".h", ".py")}
        assert on_disk == set(files), f"regenerate {folder}"
        for name, text in files.items():
            assert (folder / name).read_text() == text, f"{folder / name} is out of date"


def test_cli_writes_files_and_rejects_bad_input(tmp_path: Path) -> None:
    runner = CliRunner()
    r = runner.invoke(
        app, ["codegen", str(REPO / TEAM), "--lang", "python", "--out", str(tmp_path)]
    )
    assert r.exit_code == 0, r.output
    assert len(list(tmp_path.glob("*.py"))) == 6
    r = runner.invoke(
        app, ["codegen", str(tmp_path / "none.yaml"), "--lang", "c", "--out", str(tmp_path)]
    )
    assert r.exit_code == 2 and "no such file" in r.output
    first = {p.name: p.read_bytes() for p in tmp_path.glob("*.py")}
    r = runner.invoke(
        app, ["codegen", str(REPO / TEAM), "--lang", "python", "--out", str(tmp_path)]
    )
    assert r.exit_code == 0 and first == {p.name: p.read_bytes() for p in tmp_path.glob("*.py")}


@needs_cc
def test_team_example_composes_the_six_supervisors_like_the_engine(tmp_path: Path) -> None:
    """examples/codegen/team.c (the plain-C use of docs/deploy.md) against the engine."""
    from hshc.deploy import TeamSupervisor
    from hshc.model import load_system

    sups, _ = _team()
    sysm = load_system(REPO / TEAM)
    robot_events = {r: list(m.values()) for r, m in sysm.event_map.items()}
    team = TeamSupervisor(sups, robot_events)
    for r in robot_events:
        team.alive(r)
    events = [(r, e) for r, evs in robot_events.items() for e in evs]
    rng = np.random.default_rng(5)
    walk, want = [], []
    for _ in range(1500):
        on = [x for x in events if team.allows(x[1])]
        r, e = (
            on[int(rng.integers(len(on)))]
            if rng.random() < 0.85
            else events[int(rng.integers(len(events)))]
        )
        msg = team.report(r, e, 0)
        walk.append(e)
        verdict = "accepted" if msg["after"]["accepted"] else "refused"
        want.append(" ".join([e, verdict, *(msg["states"][s.name] for s in sups)]))
    exe = tmp_path / "team"
    c = EXAMPLES / "c"
    srcs = [str(c / f"{s.name}.c") for s in sups]
    flags = ["-std=c99", "-Wall", "-Werror", "-pedantic", f"-I{c}"]
    r = subprocess.run(
        [CC, *flags, "-o", str(exe), str(EXAMPLES / "team.c"), *srcs],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert _c(exe, walk) == want
    assert sum("refused" in w for w in want) > 50 and sum("accepted" in w for w in want) > 1000
