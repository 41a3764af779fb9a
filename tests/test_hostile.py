"""Issue 11: hostile or careless input never costs a file, leaks a secret or shows a traceback.

One section per class of the issue: outputs that would destroy inputs (2), references
outside the project (3), the all-or-nothing output set (6), review of odd trees and
empty revisions (5).  Every command runs in-process through typer's ``CliRunner``;
:func:`run` fails on any escaped exception.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from builders import git
from typer.testing import CliRunner

from hshc import fsio
from hshc.cli import app

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()


def run(*args: object):
    """Invoke ``hshc args``; fail if an exception (a traceback for the user) escaped."""
    r = runner.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(
            f"hshc {' '.join(map(str, args))} raised "
            f"{type(r.exception).__name__}: {r.exception}\n{r.output}"
        )
    assert "Traceback" not in r.output
    return r


def digest(folder: Path) -> dict[str, str]:
    """``{relative path: sha256}`` of every file below ``folder``."""
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def project(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the factory models and specs, the current folder, marked as a project."""
    root = tmp_path / "proj"
    for sub in ("models/factory", "specs/factory"):
        shutil.copytree(REPO / sub, root / sub)
    (root / "pyproject.toml").write_text("", encoding="utf-8")
    monkeypatch.chdir(root)
    return root


FACTORY = "models/factory/factory.yaml"


# ------------------------------------------------------------------ class 2
@pytest.mark.parametrize(
    "json_target",
    [
        FACTORY,  # the system file itself (the example)
        "specs/factory/buffer.yaml",  # a specification it references
        "models/factory/m2.yaml",  # a plant model it references
        "o/report.txt",  # another output of the same run
    ],
)
def test_synth_refuses_json_onto_an_input_or_output(project, json_target):
    before = digest(project)
    r = run("synth", FACTORY, "--out", "o", "--json", json_target)
    assert r.exit_code == 2, r.output
    assert json_target in r.output
    assert "input of this run" in r.output or "written twice" in r.output
    assert digest(project) == before  # nothing written, nothing replaced


def test_synth_refuses_an_out_folder_holding_an_input(project):
    # an output named like an input in the same folder: S_Buffer.yaml as a "spec"
    shutil.copy(project / "specs/factory/buffer.yaml", project / "specs/factory/S_Buffer.yaml")
    text = (
        (project / FACTORY)
        .read_text(encoding="utf-8")
        .replace("specs/factory/buffer.yaml", "specs/factory/S_Buffer.yaml")
    )
    (project / FACTORY).write_text(text, encoding="utf-8")
    before = digest(project)
    r = run("synth", FACTORY, "--out", "specs/factory")
    assert r.exit_code == 2, r.output
    assert "specs/factory/S_Buffer.yaml: is an input of this run" in r.output
    assert digest(project) == before


def test_synth_quick_form_refuses_json_onto_a_plant(project, tmp_path):
    from hshc.export import save_gen
    from hshc.model import load_system

    team = load_system(project / FACTORY)
    for c in team.components:
        save_gen(c, project / f"{c.name}.gen")
    save_gen(team.specs[0].automaton, project / "buf.gen")
    before = digest(project)
    r = run(
        "synth",
        "--plant",
        "m1.gen",
        "--plant",
        "m2_1.gen",
        "--spec",
        "buf.gen",
        "--out",
        "o",
        "--json",
        "m1.gen",
    )
    assert r.exit_code == 2, r.output
    assert "m1.gen: is an input of this run" in r.output
    assert digest(project) == before


def test_diagram_refuses_to_overwrite_its_input(project):
    before = digest(project)
    # (the format follows the extension of --out: with .yaml, name one)
    r = run(
        "diagram", "models/factory/m1.yaml", "--out", "models/factory/m1.yaml", "--format", "dot"
    )
    assert r.exit_code == 2, r.output
    assert "is an input of this run" in r.output
    # the same file under another name (a hard link) is refused too
    os.link(project / "models/factory/m1.yaml", project / "alias.dot")
    r = run("diagram", "models/factory/m1.yaml", "--out", "alias.dot")
    assert r.exit_code == 2, r.output
    assert digest(project) == {**before, "alias.dot": before["models/factory/m1.yaml"]}


# ------------------------------------------------------------------ class 3
SECRET = "hshc-secret-token-8c1f"


def _system_with_spec(project: Path, ref: str) -> None:
    text = (
        (project / FACTORY)
        .read_text(encoding="utf-8")
        .replace("../../specs/factory/buffer.yaml", ref)
    )
    (project / FACTORY).write_text(text, encoding="utf-8")


@pytest.mark.parametrize("how", ["absolute", "dotdot", "symlink"])
def test_references_must_stay_inside_the_project(project, tmp_path, how):
    outside = tmp_path / "outside.yaml"
    outside.write_text(f"kind: {SECRET}\nroot:x:0:0:{SECRET}\n", encoding="utf-8")
    if how == "absolute":
        ref = str(outside)
    elif how == "dotdot":
        ref = "../../../outside.yaml"
    else:
        (project / "specs/factory/link.yaml").symlink_to(outside)
        ref = "../../specs/factory/link.yaml"
    _system_with_spec(project, ref)
    for cmd in (("validate", FACTORY), ("synth", FACTORY, "--out", "o")):
        r = run(*cmd)
        assert r.exit_code == 2, r.output
        assert "leaves the project folder" in r.output
        assert SECRET not in r.output
    assert not (project / "o").exists()


def test_error_messages_quote_only_a_short_excerpt(project):
    long_kind = "x" * 5000
    (project / "models/factory/m1.yaml").write_text(f"kind: {long_kind}\n", encoding="utf-8")
    r = run("validate", "models/factory/m1.yaml")
    assert r.exit_code == 2
    assert long_kind[:100] not in r.output
    assert "'xxxxxxxx" in r.output and len(r.output) < 400
    # a whole file that is one YAML scalar (e.g. a key file) is not echoed either
    (project / "key.yaml").write_text("A" * 3000 + "\n", encoding="utf-8")
    r = run("validate", "key.yaml")
    assert r.exit_code == 2 and "A" * 100 not in r.output
    # control characters are escaped, not sent to the terminal
    (project / "esc.yaml").write_text('kind: "a\\e[31mred"\n', encoding="utf-8")
    r = run("validate", "esc.yaml")
    assert r.exit_code == 2 and "\x1b" not in r.output and "\\x1b" in r.output


# ------------------------------------------------------------------ class 6
def test_folder_in_the_way_leaves_the_previous_set(project):
    assert run("synth", FACTORY, "--out", "o").exit_code == 0
    before = digest(project / "o")
    (project / "o/S_Buffer.yaml").unlink()
    (project / "o/S_Buffer.yaml/x").mkdir(parents=True)
    r = run("synth", FACTORY, "--out", "o", "-p", "n_m2=2", "--json", "j.json")
    assert r.exit_code == 2, r.output
    assert "o/S_Buffer.yaml: is a folder" in r.output
    del before["S_Buffer.yaml"]
    assert digest(project / "o") == before
    assert not (project / "j.json").exists()
    assert not [p for p in (project / "o").iterdir() if p.name.startswith(fsio.STAGE_PREFIX)]


def test_unwritable_json_fails_before_anything_is_replaced(project, monkeypatch):
    assert run("synth", FACTORY, "--out", "o").exit_code == 0
    before = digest(project / "o")
    real = fsio._write_new

    def refuse_json(path: Path, data):
        if path.name == "j.json":
            raise PermissionError(13, "Permission denied", str(path))
        return real(path, data)

    monkeypatch.setattr(fsio, "_write_new", refuse_json)
    r = run("synth", FACTORY, "--out", "o", "-p", "n_m2=2", "--json", "j.json")
    assert r.exit_code == 2, r.output
    # progress lines come first in a pipe; the failure is the last line
    assert r.output.strip().splitlines()[-1] == "j.json: cannot write it (Permission denied)"
    assert digest(project / "o") == before
    assert sorted(p.name for p in project.iterdir()) == ["models", "o", "pyproject.toml", "specs"]


def test_failure_while_publishing_rolls_back(tmp_path, monkeypatch):
    out = tmp_path / "o"
    fsio.publish_set([fsio.OutputGroup(out, {"a": "old a", "b": "old b"})])
    before = digest(out)
    real = os.replace
    calls = []

    def flaky(src, dst):
        calls.append(dst)
        if str(dst).endswith("/b") and ".hshc-stage-" in str(src) and len(calls) < 5:
            raise OSError(28, "No space left on device", str(src))
        return real(src, dst)

    monkeypatch.setattr(fsio.os, "replace", flaky)
    with pytest.raises(fsio.OutputError) as e:
        fsio.publish_set([fsio.OutputGroup(out, {"a": "new a", "b": "new b", "c": "new c"})])
    assert fsio.STAGE_PREFIX not in str(e.value)
    assert str(e.value) == f"{out / 'b'}: cannot write it (No space left on device)"
    assert digest(out) == before
    assert sorted(p.name for p in out.iterdir()) == [".hshc-manifest.json", "a", "b"]


def test_stale_outputs_of_an_earlier_run_are_removed(project):
    assert run("synth", FACTORY, "--out", "o", "--mode", "monolithic").exit_code == 0
    assert (project / "o/SUPER.yaml").is_file()
    (project / "o/notes.txt").write_text("mine", encoding="utf-8")
    assert run("synth", FACTORY, "--out", "o").exit_code == 0
    names = sorted(p.name for p in (project / "o").iterdir())
    assert "SUPER.yaml" not in names  # the monolithic run's supervisor is gone
    assert "S_Buffer.yaml" in names and "notes.txt" in names  # the user's own file stays
    doc = json.loads((project / "o/.hshc-manifest.json").read_text(encoding="utf-8"))
    assert doc["commands"]["synth"] == sorted(
        n for n in names if n not in ("notes.txt", fsio.MANIFEST)
    )


def test_a_hostile_manifest_removes_nothing_outside(tmp_path):
    out, victim = tmp_path / "o", tmp_path / "victim.txt"
    victim.write_text("keep", encoding="utf-8")
    out.mkdir()
    (out / fsio.MANIFEST).write_text(
        json.dumps({"commands": {"synth": ["../victim.txt", str(victim), "/etc/passwd", 7]}})
    )
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1"}, command="synth")])
    assert victim.read_text(encoding="utf-8") == "keep"


def test_outputs_honour_the_umask(tmp_path):
    from hshc.export import save_ads, save_gen
    from hshc.model import load_automaton

    A = load_automaton(REPO / "models/factory/m1.yaml")
    old = os.umask(0o027)
    try:
        save_gen(A, tmp_path / "a.gen")
        save_ads(A, tmp_path / "a.ads")
        fsio.write_atomic(tmp_path / "w.txt", "x")
        fsio.publish_set([fsio.OutputGroup(tmp_path / "o", {"s.txt": "x"})])
    finally:
        os.umask(old)
    for p in ("a.gen", "a.ads", "w.txt", "o/s.txt", "o/.hshc-manifest.json"):
        assert (tmp_path / p).stat().st_mode & 0o777 == 0o640, p


# ------------------------------------------------------------------ class 5
@pytest.mark.parametrize("target", ["/etc/passwd", "../../../outside"])
def test_review_refuses_links_out_of_the_tree(project, target):
    git(project, "init", "-q", "-b", "main")
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "base")
    (project / "specs/factory/leak.yaml").symlink_to(target)
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "link")
    r = run("review", "HEAD~1", "HEAD", FACTORY, "-f", "text")
    assert r.exit_code == 2, r.output
    assert "HEAD:specs/factory/leak.yaml: a link that points outside the tree" in r.output


def test_review_of_a_folder_with_a_link_out_is_refused(project, tmp_path):
    (tmp_path / "outside.yaml").write_text(f"kind: {SECRET}\n", encoding="utf-8")
    (project / "specs/factory/leak.yaml").symlink_to(tmp_path / "outside.yaml")
    _system_with_spec(project, "../../specs/factory/leak.yaml")
    r = run("review", str(project), str(project), FACTORY, "-f", "text")
    assert r.exit_code == 2, r.output
    assert SECRET not in r.output and "leaves the project folder" in r.output


@pytest.mark.parametrize("base,head", [("", "HEAD"), ("HEAD", ""), ("  ", "HEAD")])
def test_review_refuses_an_empty_revision(project, base, head):
    git(project, "init", "-q", "-b", "main")
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "base")
    r = run("review", base, head, FACTORY)
    assert r.exit_code == 2, r.output
    assert "empty revision" in r.output


# ------------------------------------------------------------------ class 8
def test_gui_without_a_display_is_exit_2(project, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    r = run("simulate", REPO / "scenarios/case1.yaml", "--gui", "--out", "sim")
    assert r.exit_code == 2, r.output
    assert "--gui needs a display, and DISPLAY is not set" in r.output
    assert not (project / "sim").exists()


# ------------------------------------------------------------------ class 1
@pytest.fixture
def team(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the field team, its specs and scenarios: a project of its own."""
    root = tmp_path / "team"
    for sub in ("models", "specs", "scenarios"):
        shutil.copytree(REPO / sub, root / sub)
    (root / ".hshc-project").touch()
    monkeypatch.chdir(root)
    return root


def _edit(path: Path, old: str, new: str) -> tuple[int, int]:
    """Replace ``old`` once; the 1-based (line, column) where ``new`` starts."""
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    i = text.index(old)
    path.write_text(text.replace(old, new), encoding="utf-8")
    return text.count("\n", 0, i) + 1, i - text.rfind("\n", 0, i)


A1_INVARIANT = '"h <= h_eps and norm(vx, vy, vz) <= v_eps and norm(ux, uy, uz) == 0"'


@pytest.mark.parametrize(
    "text, col, message",
    [
        ('"1/0 > 0"', 3, "'/': division by zero, whatever the values"),
        ('"9**9**9 > 1"', 3, "'**': the result is too large, whatever the values"),
        ('"h <= h_eps and sqrt(-1) < 1"', 17, "sqrt(-1): math domain error, whatever the values"),
        ('"h < (-8) ** 0.5"', 11, "'**': a negative number to a fractional power"),
    ],
)
def test_constant_arithmetic_without_a_value_is_a_validate_error(team, text, col, message):
    line, start = _edit(team / "models/uav.yaml", A1_INVARIANT, text)
    r = run("validate", "models/uav.yaml")
    assert r.exit_code == 2, r.output
    assert f"models/uav.yaml:{line}:{start + col - 1}: invariant of 'A1': {message}" in r.output


def test_run_time_arithmetic_error_is_located():
    from hshc.model import load_model
    from hshc.model.expr import EvaluationError

    m = load_model(REPO / "models/uav.yaml")
    assert m.invariants["A1"].origin is not None  # the loader locates every expression
    guard = located_text("log(v) <= v_eps")
    with pytest.raises(
        EvaluationError,
        match=r"^models/uav\.yaml:7:3: invariant of 'A1': "
        r"log\(0\): math domain error \(with v=0, "
        r"v_eps=0\.15\)$",
    ):
        guard.evaluate({"v": 0.0, "v_eps": 0.15})


def located_text(text):
    """``text`` parsed and located as if it stood at line 7, column 3 of models/uav.yaml."""
    from hshc.model import parse_expression

    new = parse_expression(text, {"v": "real", "v_eps": "real"}, expect="bool")
    return new.located(
        "models/uav.yaml", "invariant of 'A1'", {k: (7, 3 + k) for k in new.offsets()}
    )


@pytest.mark.skipif(importlib.util.find_spec("pybullet") is None, reason="needs pybullet")
def test_simulate_run_time_error_is_exit_2_with_position(team):
    # A3 (hovering) is sampled from the take-off on; log(h - h) has no value there
    a3 = (
        '"control_active and (tau < T_settle or (h > h_eps and (norm(vx, vy, vz) <= v_eps '
        'or (norm(px - dx, py - dy, h - dz) <= D_hold and norm(vx, vy, vz) <= v_gust))))"'
    )
    line, start = _edit(team / "models/uav.yaml", a3, '"log(h - h) <= h_eps"')
    assert run("validate", "models/uav.yaml").exit_code == 0  # h is only known at run time
    r = run("simulate", "scenarios/case1.yaml", "--max-time", "1", "--no-plots", "--out", "s")
    assert r.exit_code == 2, r.output
    assert (
        f"models/uav.yaml:{line}:{start + 1}: invariant of 'A3': log(0): math domain "
        "error (with h=" in r.output
    )
    assert not (team / "s").exists()


def test_parameter_ranges_are_checked_by_validate(team):
    # the repository's models declare their ranges (min: 0 on every UAV parameter)
    _edit(team / "models/uav.yaml", "D_o: {value: 1.5, min: 0,", "D_o: {value: -1.0, min: 0,")
    r = run("validate", "models/uav.yaml")
    assert r.exit_code == 2, r.output
    assert "parameter 'D_o' must be at least 0 (min), got -1" in r.output
    _edit(team / "models/uav.yaml", "D_o: {value: -1.0, min: 0,", "D_o: {value: 1.5, min: 0,")
    assert run("validate", "models/uav.yaml").exit_code == 0
    # an instance override is held to the same range
    _edit(
        team / "models/field_team.yaml",
        "model: uav.yaml",
        "model: uav.yaml, parameters: {D_o: -2.0}",
    )
    r = run("validate", "models/field_team.yaml")
    assert r.exit_code == 2, r.output
    assert "parameter 'D_o' of 'UAV' must be at least 0 (min), got -2" in r.output


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_models_reject_nan_and_infinity(team, value):
    _edit(team / "models/uav.yaml", "D_o: {value: 1.5,", f"D_o: {{value: {value},")
    r = run("validate", "models/uav.yaml")
    assert r.exit_code == 2, r.output
    assert "finite number" in r.output


def test_simulate_refuses_an_empty_supervisor(team):
    from hshc.des import Automaton
    from hshc.export.yamlfmt import write_yaml

    (team / "sups").mkdir()
    empty = Automaton.empty("S_H_A1", ["uav.take_off"], [True])
    (team / "sups/S_H_A1.yaml").write_text(write_yaml(empty), encoding="utf-8")
    r = run("simulate", "scenarios/case1.yaml", "--supervisors", "sups", "--out", "s")
    assert r.exit_code == 2, r.output
    assert "sups/S_H_A1.yaml:1:1: supervisor 'S_H_A1' is empty" in r.output


# ------------------------------------------------------------------ class 9
def test_yaml_1_1_directive_is_refused(project):
    (project / "y.yaml").write_text(
        "%YAML 1.1\n---\nkind: automaton\nname: M\n"
        "events: [{name: a, controllable: yes}]\n"
        "states: [{name: s, initial: on}]\n",
        encoding="utf-8",
    )
    r = run("validate", "y.yaml")
    assert r.exit_code == 2, r.output
    assert "y.yaml:1:7: %YAML '1.1' directive: model files are YAML 1.2" in r.output


def test_validate_of_a_fifo_does_not_block(project):
    os.mkfifo(project / "f.yaml")
    os.mkfifo(project / "f.gen")
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "validate", "f.yaml"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 2 and "f.yaml:1:1: not a regular file" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "diagram", "f.gen", "--out", "d.dot"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 2 and "f.gen: not a regular file" in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["validate", ""],
        ["synth", FACTORY, "--out", ""],
        ["review", "", "HEAD"],
        ["synth", FACTORY, "--json", " "],
    ],
)
def test_an_empty_argument_is_exit_2(project, args):
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("an empty argument was given")
    assert sorted(p.name for p in project.iterdir()) == ["models", "pyproject.toml", "specs"]


def test_a_staging_folder_left_by_sigkill_goes_with_the_next_run(tmp_path):
    out = tmp_path / "o"
    (out / f"{fsio.STAGE_PREFIX}abc123/new").mkdir(parents=True)
    (out / f"{fsio.STAGE_PREFIX}abc123/new/report.txt").write_text("half", encoding="utf-8")
    fsio.publish_set([fsio.OutputGroup(out, {"report.txt": "whole"})])
    assert sorted(p.name for p in out.iterdir()) == [".hshc-manifest.json", "report.txt"]
    assert (out / "report.txt").read_text(encoding="utf-8") == "whole"


def test_review_of_a_revision_reads_nothing_outside_its_tree(project, tmp_path):
    outside = tmp_path / "outside.yaml"
    outside.write_text(f"kind: {SECRET}\n", encoding="utf-8")
    git(project, "init", "-q", "-b", "main")
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "base")
    _system_with_spec(project, str(outside))  # a pull request naming a file of the runner
    git(project, "commit", "-q", "-am", "leak")
    r = run("review", "HEAD~1", "HEAD", FACTORY, "-f", "text")
    assert r.exit_code == 2, r.output
    assert f"HEAD:{FACTORY}:" in r.output
    assert "leaves the project folder the tree of HEAD" in r.output
    assert SECRET not in r.output and "hshc-review-" not in r.output


@pytest.mark.skipif(importlib.util.find_spec("pybullet") is None, reason="needs pybullet")
def test_simulate_controller_parameter_out_of_range_is_exit_2(team):
    # outside the declared range: the loader places it at the parameter
    line, col = _edit(team / "models/uav.yaml", "D_o: {value: 1.5,", "D_o: {value: -1.0,")
    r = run("simulate", "scenarios/case1.yaml", "--max-time", "1", "--no-plots", "--out", "s")
    assert r.exit_code == 2, r.output
    assert f"models/uav.yaml:{line}:" in r.output
    assert "parameter 'D_o' must be at least 0 (min), got -1" in r.output
    _edit(team / "models/uav.yaml", "D_o: {value: -1.0,", "D_o: {value: 1.5,")
    # inside it, but not a value the controller accepts (a gain of 0): the laws are built
    # as the simulator builds them and the error is at the mode's flow (issue 29 item 6)
    _edit(team / "models/uav.yaml", "k_o: {value: 0.2,", "k_o: {value: 0.0,")
    r = run("simulate", "scenarios/case1.yaml", "--max-time", "1", "--no-plots", "--out", "s")
    assert r.exit_code == 2, r.output
    assert re.search(
        r"models/uav\.yaml:\d+:\d+: mode 'A\d': controller 'quadrotor': influence and gain",
        r.output,
    ), r.output
    assert "Traceback" not in r.output and not (team / "s").exists()


def test_sigterm_while_publishing_is_held_until_the_set_is_complete(tmp_path, monkeypatch):
    import signal

    from hshc import cli

    out = tmp_path / "o"
    fsio.publish_set([fsio.OutputGroup(out, {"a": "old", "b": "old"})])
    real, sent = os.replace, []

    def replace(src, dst):
        if not sent:  # SIGTERM arrives as the first file is moved into place
            sent.append(True)
            os.kill(os.getpid(), signal.SIGTERM)
        return real(src, dst)

    monkeypatch.setattr(fsio.os, "replace", replace)
    old = signal.signal(signal.SIGTERM, cli._exit_on_signal)
    try:
        with pytest.raises(SystemExit) as e:
            fsio.publish_set([fsio.OutputGroup(out, {"a": "new", "b": "new", "c": "new"})])
    finally:
        signal.signal(signal.SIGTERM, old)
        cli._STOP["signal"] = 0
    assert e.value.code == 128 + signal.SIGTERM
    assert sent and {p.name: p.read_text() for p in out.iterdir() if p.name != fsio.MANIFEST} == {
        "a": "new",
        "b": "new",
        "c": "new",
    }
    assert not [p for p in out.iterdir() if p.name.startswith(fsio.STAGE_PREFIX)]


def test_sigterm_while_publishing_is_held_with_other_threads_running(tmp_path, monkeypatch):
    """A signal sent to the process goes to any thread that does not block it (a Dask
    client, a writer pool): deferring must not rely on the main thread's mask alone."""
    import threading

    stop = threading.Event()
    t = threading.Thread(target=stop.wait, args=(30,), daemon=True)
    t.start()
    try:
        test_sigterm_while_publishing_is_held_until_the_set_is_complete(tmp_path, monkeypatch)
    finally:
        stop.set()
        t.join()
