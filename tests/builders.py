"""Small automata and helpers the tests build again and again: one definition each."""

import subprocess
from pathlib import Path

from hshc.des import Automaton


def machine(n: int) -> Automaton:
    """Machine n: idle --a_n (controllable)--> working --b_n (uncontrollable)--> idle."""
    return Automaton.from_lists(
        f"M{n}",
        ["i", "w"],
        [f"a{n}", f"b{n}"],
        [("i", f"a{n}", "w"), ("w", f"b{n}", "i")],
        "i",
        ["i"],
        [f"a{n}"],
    )


def line_machine(i: int) -> Automaton:
    """Machine i of a transfer line: idle --s_i (controllable)--> busy --f_i--> idle."""
    return Automaton.from_lists(
        f"M{i}",
        ["idle", "busy"],
        [f"s{i}", f"f{i}"],
        [("idle", f"s{i}", "busy"), ("busy", f"f{i}", "idle")],
        "idle",
        ["idle"],
        [f"s{i}"],
    )


def line_buffer(i: int, cap: int = 1) -> Automaton:
    """Buffer i of a transfer line (capacity ``cap``): filled by f_i, emptied by s_(i+1)."""
    st = [str(k) for k in range(cap + 1)]
    tr = [(str(k), f"f{i}", str(k + 1)) for k in range(cap)]
    tr += [(str(k + 1), f"s{i + 1}", str(k)) for k in range(cap)]
    return Automaton.from_lists(f"B{i}", st, [f"f{i}", f"s{i + 1}"], tr, "0", ["0"], [f"s{i + 1}"])


def git(repo: Path, *args: str) -> None:
    """Run ``git -C repo *args`` with a throw-away identity and no signing."""
    ident = ["-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run(["git", "-C", str(repo), *ident, *args], check=True, capture_output=True)
