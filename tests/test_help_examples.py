"""Every example in ``hshc --help`` and ``hshc COMMAND --help`` runs as written.

The examples are read from the help texts themselves (optional ``[...]`` parts left
out) and run in order in a clone of the repository, with the few input files an example
names created first; each must exit 0 (``review``: 0 or 1, its verdict).
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest
from builders import machine
from typer.main import get_command
from typer.testing import CliRunner

from hshc.cli import app
from hshc.des import Automaton
from hshc.export import write_ads, write_gen

REPO = Path(__file__).resolve().parents[1]
HAVE_DOT = shutil.which("dot") is not None
runner = CliRunner()


def help_texts() -> list[str]:
    """The top-level help and every command's help, in the order of ``hshc --help``."""
    group = get_command(app)
    texts = [group.help or ""]
    texts += [cmd.help or "" for cmd in group.commands.values()]  # in definition order
    return texts


def examples() -> list[str]:
    """``hshc ...`` example lines, optional parts removed, duplicates once, in order."""
    out: list[str] = []
    for text in help_texts():
        for line in text.splitlines():
            m = re.match(r"\s*(?:Examples?:|Team form:|Quick form:)?\s*(hshc [a-z]+ .*)$", line)
            if not m or "[OPTIONS]" in line:
                continue
            cmd = re.sub(r"\s*\[[^\]]*\]", "", m.group(1)).strip()
            if cmd not in out:
                out.append(cmd)
    return out


BUFFER = Automaton.from_lists(
    "Buf", ["e", "f"], ["b1", "a2"], [("e", "b1", "f"), ("f", "a2", "e")], "e", ["e"], ["a2"]
)


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory) -> Path:
    """A clone of the repository (for ``review origin/main``) with the example inputs."""
    root = tmp_path_factory.mktemp("examples") / "repo"
    subprocess.run(["git", "clone", "--quiet", str(REPO), str(root)], check=True)
    # origin/main is this checkout itself: the example must not depend on how far the
    # real main has moved (its models may need a newer hshc than the one under test)
    subprocess.run(
        ["git", "-C", str(root), "update-ref", "refs/remotes/origin/main", "HEAD"], check=True
    )
    for name, text in (
        ("m1.gen", write_gen(machine(1))),
        ("m2.gen", write_gen(machine(2))),
        ("buf.ads", write_ads(BUFFER)),
        ("A.gen", write_gen(machine(1))),
        ("B.gen", write_gen(machine(2))),
        ("C.gen", write_gen(BUFFER)),
    ):
        (root / name).write_text(text, encoding="utf-8")
    for side in ("old", "new"):
        for part in ("models", "specs"):
            shutil.copytree(REPO / part, root / side / part)
    return root


def test_every_command_has_examples():
    cmds = {c.split()[1] for c in examples()}
    assert {"validate", "synth", "diagram", "simulate", "review"} <= cmds


@pytest.mark.parametrize("example", examples())
def test_help_example_runs(example, sandbox, monkeypatch):
    args = shlex.split(example)[1:]
    if args[0] == "simulate":
        pytest.importorskip("pybullet")
    needs_dot = any(a.endswith((".svg", ".png", ".pdf")) for a in args) or "svg" in args
    if needs_dot and not HAVE_DOT:
        pytest.skip("Graphviz 'dot' is not installed")
    monkeypatch.chdir(sandbox)
    if args[0] == "diagram" and not Path(args[1]).exists():  # made by the synth example
        assert (
            runner.invoke(app, ["synth", "models/field_team.yaml", "--out", "out/"]).exit_code == 0
        )
    r = runner.invoke(app, args)
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    assert r.exit_code in ((0, 1) if args[0] == "review" else (0,)), r.output
