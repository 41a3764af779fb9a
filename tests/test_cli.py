"""The ``hshc`` command line: help, validate, synth (team and quick form), diagram, schema.

Every command runs in-process through typer's ``CliRunner``.  Error cases check the
exit code (2), the ``path:line:column`` message, that no exception escaped (a
traceback would be a bug: the CLI promises none), and that nothing was written.

Golden files live in ``tests/golden/cli/``; rewrite them after an intended change with

    HSHC_UPDATE_GOLDEN=1 pytest tests/test_cli.py

and review the diff before committing.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
from pathlib import Path

import numpy as np
import pytest
from builders import machine
from typer.testing import CliRunner

from hshc import __version__
from hshc.cli import app
from hshc.des import Automaton, language_equal, supcon
from hshc.export import read_ads, read_gen, write_ads, write_gen
from hshc.model import json_schemas, load_automaton, load_system, schema_text

REPO = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data" / "cli"
GOLDEN = Path(__file__).parent / "golden" / "cli"
FACTORY = "models/factory/factory.yaml"  # relative to REPO: the report's '# input:' line
HAVE_DOT = shutil.which("dot") is not None
UPDATE_GOLDEN = os.environ.get("HSHC_UPDATE_GOLDEN") == "1"

runner = CliRunner()


def run(*args: object):
    """Invoke ``hshc args``; fail if an exception (a traceback for the user) escaped."""
    r = runner.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(
            f"hshc {' '.join(map(str, args))} raised {type(r.exception).__name__}: "
            f"{r.exception}\n{r.output}"
        )
    assert "Traceback" not in r.output
    return r


def errors(r) -> str:
    """stderr without the progress lines ('hshc: [  0.1 s] ...') a pipe gets."""
    return "".join(ln for ln in r.stderr.splitlines(keepends=True) if not ln.startswith("hshc: ["))


def fails(*args: object, out: Path | None = None):
    """Run ``hshc args``, expect exit 2 and (if given) no ``out`` folder written."""
    r = run(*args)
    assert r.exit_code == 2, r.output
    if out is not None:
        assert not out.exists() or not any(out.iterdir()), sorted(out.iterdir())
    return r


def buffer() -> Automaton:
    """One-slot buffer between M1 and M2: b1 fills it, a2 empties it."""
    return Automaton.from_lists(
        "Buf", ["e", "f"], ["b1", "a2"], [("e", "b1", "f"), ("f", "a2", "e")], "e", ["e"], ["a2"]
    )


@pytest.fixture(scope="module")
def factory_out(tmp_path_factory) -> Path:
    """``hshc synth models/factory/factory.yaml --out DIR --json DIR2/s.json`` from REPO."""
    out = tmp_path_factory.mktemp("factory") / "out"
    js = out.parent / "extra" / "summary.json"
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(REPO)
        r = run("synth", FACTORY, "--out", out, "--json", js)
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote 10 files to {out}\n"
    return out


@pytest.fixture()
def quick_inputs(tmp_path) -> dict[str, Path]:
    """Two machines (.gen and .ads) and the buffer spec (.gen) in ``tmp_path``."""
    paths = {"A": tmp_path / "A.gen", "B": tmp_path / "B.ads", "C": tmp_path / "C.gen"}
    paths["A"].write_text(write_gen(machine(1)), encoding="utf-8")
    paths["B"].write_text(write_ads(machine(2)), encoding="utf-8")
    paths["C"].write_text(write_gen(buffer()), encoding="utf-8")
    return paths


def check_golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if UPDATE_GOLDEN:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8", newline="\n")
    assert text == path.read_text(encoding="utf-8"), f"{name} differs from the golden file"


# ---------------------------------------------------------------------- help, version
def test_version():
    r = run("--version")
    assert r.exit_code == 0
    assert r.stdout == f"hshc {__version__}\n"


def test_help_lists_commands_and_examples():
    r = run("--help")
    assert r.exit_code == 0
    for cmd in ("validate", "synth", "diagram", "schema"):
        assert re.search(rf"^\s+{cmd}\s", r.stdout, re.M), cmd
    assert "Examples:" in r.stdout
    assert "hshc validate models/" in r.stdout
    assert "hshc synth --plant m1.gen" in r.stdout


def test_no_arguments_shows_help():
    r = run()
    assert r.exit_code == 2
    assert "Usage: hshc" in r.output and "Commands:" in r.output


@pytest.mark.parametrize(
    ("cmd", "example"),
    [
        ("validate", "Example: hshc validate models/ specs/"),
        ("synth", "hshc synth models/field_team.yaml --out out/"),
        ("diagram", "hshc diagram out/S_A1.yaml --out s_a1.svg --plant models/field_team.yaml"),
        ("schema", "yaml-language-server"),
    ],
)
def test_subcommand_help_has_example(cmd, example):
    r = run(cmd, "--help")
    assert r.exit_code == 0
    assert r.stdout.startswith(f"Usage: hshc {cmd} ")
    assert example in " ".join(r.stdout.split())


@pytest.mark.parametrize(
    ("cmd", "line_start"),
    [
        ("synth", "Quick form: hshc synth"),
        ("diagram", "SVG, PNG, PDF and every other Graphviz format are rendered"),
        ("schema", "# yaml-language-server: $schema=schemas/automaton.schema.json"),
    ],
)
def test_help_examples_stay_on_their_own_line(cmd, line_start):
    r = run(cmd, "--help")
    assert any(ln.strip().startswith(line_start) for ln in r.stdout.splitlines()), r.stdout


# ---------------------------------------------------------------------- validate
def test_validate_factory_example(monkeypatch):
    monkeypatch.chdir(REPO)
    r = run("validate", "models/factory", "specs/factory")
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [
        "models/factory/factory.yaml: ok",
        "models/factory/m1.yaml: ok",
        "models/factory/m2.yaml: ok",
        "specs/factory/buffer.yaml: ok",
        "specs/factory/policies.yaml: ok",
    ]
    assert r.stderr == ""


def test_validate_folder_with_broken_file(monkeypatch):
    monkeypatch.chdir(REPO)
    r = fails("validate", "tests/data/cli/broken")
    assert r.stdout.splitlines() == [
        "tests/data/cli/broken/bad.yaml: 2 problem(s)",
        "tests/data/cli/broken/good.yaml: ok",
    ]
    assert r.stderr.splitlines() == [
        "tests/data/cli/broken/bad.yaml:11:25: transition uses unknown event 'turn_onn' "
        "(did you mean 'turn_on'?)",
        "tests/data/cli/broken/bad.yaml:12:38: transition uses unknown state 'drak' "
        "(did you mean 'dark'?)",
    ]
    for line in r.stderr.splitlines():
        assert re.match(r"^[^:\s]+:\d+:\d+: \S", line), line


def test_validate_ignores_folders_named_like_yaml(tmp_path):
    (tmp_path / "notes.yaml").mkdir()
    shutil.copy(DATA / "broken" / "good.yaml", tmp_path / "good.yaml")
    r = run("validate", tmp_path)
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{tmp_path / 'good.yaml'}: ok\n"


def test_validate_missing_path(tmp_path):
    missing = tmp_path / "nope.yaml"
    r = fails("validate", missing)
    assert r.stderr == f"{missing}: no such file or folder\n"
    assert r.stdout == ""


def test_validate_missing_path_still_checks_the_others(monkeypatch):
    monkeypatch.chdir(REPO)
    r = fails("validate", "models/factory/m1.yaml", "no/such/dir")
    assert r.stdout == "models/factory/m1.yaml: ok\n"
    assert r.stderr == "no/such/dir: no such file or folder\n"


# ---------------------------------------------------------------------- synth: team form
SUPERVISOR_FILES = [
    "S_Buffer.ads",
    "S_Buffer.dot",
    "S_Buffer.gen",
    "S_Buffer.yaml",
    "S_Buffer.reduced.ads",
    "S_Buffer.reduced.dot",
    "S_Buffer.reduced.gen",
    "S_Buffer.reduced.yaml",
]
JSON_KEYS = [
    "form",
    "system",
    "mode",
    "components",
    "plant",
    "specs",
    "supervisors",
    "nonconflicting",
    "modular_equals_centralized",
    "warnings",
    "method",
    "conflict_witness",
    "checks",
]


def test_synth_factory_writes_every_file(factory_out):
    assert sorted(p.name for p in factory_out.iterdir()) == sorted(
        [".hshc-manifest.json", "report.txt", "synthesis.json", *SUPERVISOR_FILES]
    )


def test_synth_json_has_exactly_the_agreed_keys(factory_out):
    doc = json.loads((factory_out / "synthesis.json").read_text(encoding="utf-8"))
    # the shape of both forms, then (issue 13) the method of every check
    assert list(doc) == JSON_KEYS
    assert (doc["form"], doc["mode"]) == ("team", "modular")
    assert doc["method"] == "explicit product"
    assert {c["method"] for c in doc["checks"]} >= {"explicit product"}
    assert [c["name"] for c in doc["components"]] == ["m1", "m2_1"]
    (spec,) = doc["specs"]
    assert set(spec) == {
        "name",
        "local_plant",
        "controllable_as_given",
        "nonblocking_as_given",
        "witness",
        "used",
        "method",
        "supervisor",
    }
    assert spec["witness"] == {
        "string": ["m1.start", "m1.finish", "m1.start"],
        "event": "m1.finish",
        "state": "(working,idle,full)",
    }
    (sup,) = doc["supervisors"]
    assert sup["name"] == "S_Buffer" and sup["empty"] is False
    assert sup["reduced"]["name"] == "S_Buffer_RED"
    assert doc["warnings"] == []
    assert set(spec["supervisor"]) == {"name", "states", "transitions"}
    assert spec["name"] == "Buffer"
    assert spec["local_plant"] == ["m1", "m2_1"]
    # M1 may finish into the full buffer: the buffer spec is not controllable as given
    assert spec["controllable_as_given"] is False
    assert spec["nonblocking_as_given"] is True
    assert spec["used"] == "supcon"
    assert doc["nonconflicting"] is True
    assert doc["modular_equals_centralized"] is True


def test_synth_supervisor_size_matches_an_independent_supcon(factory_out):
    sysm = load_system(REPO / FACTORY)
    (spec,) = sysm.specs
    S = supcon(sysm.components, spec.automaton)
    doc = json.loads((factory_out / "synthesis.json").read_text(encoding="utf-8"))
    assert doc["specs"][0]["supervisor"] == {
        "name": "S_Buffer",
        "states": S.n_states,
        "transitions": S.n_transitions,
    }
    assert (S.n_states, S.n_transitions) == (8, 13)
    assert language_equal(read_gen(factory_out / "S_Buffer.gen"), S)


def test_synth_json_option_writes_the_same_document(factory_out):
    extra = factory_out.parent / "extra" / "summary.json"
    assert extra.read_bytes() == (factory_out / "synthesis.json").read_bytes()


def test_synth_gen_and_ads_are_language_equal(factory_out):
    g = read_gen(factory_out / "S_Buffer.gen")
    a = read_ads(factory_out / "S_Buffer.ads")
    assert g.name == a.name == "S_Buffer"
    assert g.events == a.events
    assert language_equal(g, a)


def test_synth_supervisor_yaml_reloads(factory_out):
    """Regression: team supervisors have instance-qualified events ('m1.start'), which
    kind: automaton used to reject, so the 'written by hshc synth; re-loadable' file
    did not re-load (found by this test; fixed in hshc/model/schema.py EventDecl)."""
    y = load_automaton(factory_out / "S_Buffer.yaml")
    assert language_equal(y, read_gen(factory_out / "S_Buffer.gen"))
    assert language_equal(y, read_ads(factory_out / "S_Buffer.ads"))


def test_diagram_of_team_supervisor_yaml(factory_out, tmp_path):
    """The --help example 'hshc diagram out/S_A1.yaml ...' on a team supervisor."""
    out = tmp_path / "s.dot"
    r = run("diagram", factory_out / "S_Buffer.yaml", "--out", out)
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    assert 's0 [label="idle_idle_empty", shape=doublecircle];' in text
    assert 'label="m1.finish", style=dashed' in text


def test_synth_report_golden(factory_out):
    check_golden("factory_report.txt", (factory_out / "report.txt").read_text(encoding="utf-8"))


def test_synth_dot_golden(factory_out):
    check_golden("factory_S_Buffer.dot", (factory_out / "S_Buffer.dot").read_text(encoding="utf-8"))


def test_synth_report_content(factory_out):
    text = (factory_out / "report.txt").read_text(encoding="utf-8")
    assert text.startswith(
        f"# hshc {__version__} synthesis report: factory (modular)\n# input: {FACTORY}\n"
    )
    assert "PLANT = Sync(M1,M2_1)  (6,14)" in text
    assert (
        "shortest witness: after  m1.start m1.finish m1.start  the plant can execute "
        "uncontrollable 'm1.finish'"
    ) in text
    assert "(idle,idle,full)     : m1.start" in text


def test_synth_is_deterministic(factory_out, tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    again = tmp_path / "again"
    assert run("synth", FACTORY, "--out", again).exit_code == 0
    names = sorted(p.name for p in factory_out.iterdir())
    assert sorted(p.name for p in again.iterdir()) == names
    for n in names:
        assert (again / n).read_bytes() == (factory_out / n).read_bytes(), n


def test_synth_monolithic(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "mono"
    r = run("synth", FACTORY, "--mode", "monolithic", "--out", out)
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == [
        ".hshc-manifest.json",
        "SUPER.ads",
        "SUPER.dot",
        "SUPER.gen",
        "SUPER.yaml",
        "report.txt",
        "synthesis.json",
    ]
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    assert list(doc) == JSON_KEYS
    assert doc["modular_equals_centralized"] is None
    assert doc["specs"][0]["supervisor"] == {"name": "SUPER", "states": 8, "transitions": 13}
    assert (
        (out / "report.txt")
        .read_text(encoding="utf-8")
        .startswith(f"# hshc {__version__} synthesis report: factory (monolithic)\n")
    )


def test_synth_param_changes_the_instances(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "two"
    r = run("synth", FACTORY, "-p", "n_m2=2", "--out", out)
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    assert [c["name"] for c in doc["components"]] == ["m1", "m2_1", "m2_2"]
    assert doc["specs"][0]["local_plant"] == ["m1", "m2_1", "m2_2"]
    sysm = load_system(REPO / FACTORY, {"n_m2": "2"})
    S = supcon(sysm.components, sysm.specs[0].automaton)
    assert doc["specs"][0]["supervisor"]["states"] == S.n_states
    assert "# input: models/factory/factory.yaml  (n_m2=2)\n" in (out / "report.txt").read_text(
        encoding="utf-8"
    )


def test_synth_max_states_names_the_size_reached(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", FACTORY, "--max-states", "5", "--out", out, out=out)
    # M1 x M2_1 has 6 states; the composition stops when it reaches the 6th
    assert "6 states" in r.stderr and "max_states=5" in r.stderr
    assert not out.exists()


def test_synth_max_states_zero_is_not_unlimited(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    fails("synth", FACTORY, "--max-states", "0", "--out", out, out=out)


def test_synth_files_respect_umask(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    old = os.umask(0o022)
    try:
        assert run("synth", FACTORY, "--out", tmp_path / "o").exit_code == 0
    finally:
        os.umask(old)
    for p in (tmp_path / "o").iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == 0o644, p.name


@pytest.mark.skipif(not HAVE_DOT, reason="Graphviz 'dot' is not installed")
def test_synth_svg(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = run("synth", FACTORY, "--svg", "--out", out)
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote 12 files to {out}\n"
    svg = (out / "S_Buffer.svg").read_text(encoding="utf-8")
    assert "<svg" in svg and "(idle,idle,empty)" in svg


def test_synth_svg_without_graphviz_warns(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    out = tmp_path / "o"
    r = run("synth", FACTORY, "--svg", "--out", out)
    assert r.exit_code == 0, r.output
    assert "Graphviz 'dot' not found, SVG diagrams skipped" in r.stderr
    assert not list(out.glob("*.svg"))
    assert r.stdout == f"wrote 10 files to {out}\n"


# ---------------------------------------------------------------------- synth: errors
def test_synth_yaml_model_error(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", "tests/data/cli/bad_system.yaml", "--out", out, out=out)
    assert "tests/data/cli/bad_system.yaml:7:81: no instance or group 'nobody'" in (
        r.stderr.splitlines()
    )
    assert not out.exists()


def test_synth_non_system_yaml(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", "models/factory/m1.yaml", "--out", out, out=out)
    assert r.stderr.splitlines()[0] == (
        "models/factory/m1.yaml:2:7: kind 'automaton': expected 'system' (automaton files are "
        "read by hshc synth --plant, hshc diagram, systems)"
    )


def test_synth_missing_system_file(tmp_path):
    out = tmp_path / "o"
    r = fails("synth", tmp_path / "nope.yaml", "--out", out, out=out)
    assert r.stderr == f"{tmp_path / 'nope.yaml'}: no such file\n"


def test_synth_system_and_plant_together(tmp_path, quick_inputs, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", FACTORY, "--plant", quick_inputs["A"], "--out", out, out=out)
    assert r.stderr == "give either a system file or --plant/--spec, not both\n"


def test_synth_bogus_mode(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", FACTORY, "--mode", "bogus", "--out", out, out=out)
    assert "'bogus' is not one of 'modular', 'monolithic'" in r.stderr


@pytest.mark.parametrize(
    ("param", "message"),
    [
        ("n_m2", "--param 'n_m2': expected NAME=VALUE, e.g. --param n_ugv=4"),
        (
            "bogus=3",
            "models/factory/factory.yaml:5:1: parameter override 'bogus': the system has "
            "no such parameter",
        ),
        (
            "n_m2=abc",
            "models/factory/factory.yaml:5:14: parameter override n_m2='abc': expected a number",
        ),
    ],
)
def test_synth_bad_param(tmp_path, monkeypatch, param, message):
    monkeypatch.chdir(REPO)
    out = tmp_path / "o"
    r = fails("synth", FACTORY, "-p", param, "--out", out, out=out)
    assert r.stderr == message + "\n"


def test_synth_nothing_to_do(tmp_path):
    r = fails("synth", "--out", tmp_path / "o", out=tmp_path / "o")
    assert r.stderr.startswith("nothing to synthesize")


def test_synth_out_is_a_file(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder\n", encoding="utf-8")
    js = tmp_path / "summary.json"
    r = fails("synth", FACTORY, "--out", blocker, "--json", js)
    assert "blocker" in r.stderr
    assert not js.exists()


# ---------------------------------------------------------------------- synth: quick form
def test_quick_form(tmp_path, quick_inputs):
    out, js = tmp_path / "out", tmp_path / "out.json"
    r = run(
        "synth",
        "--plant",
        quick_inputs["A"],
        "--plant",
        quick_inputs["B"],
        "--spec",
        quick_inputs["C"],
        "--json",
        js,
        "--out",
        out,
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(js.read_text(encoding="utf-8"))
    assert list(doc) == JSON_KEYS  # one shape for the team and the quick form
    assert (doc["form"], doc["mode"]) == ("quick", "monolithic")
    S = supcon([machine(1), machine(2)], buffer())
    assert doc["plant"] == {"states": 4, "transitions": 8}
    (spec,) = doc["specs"]
    # after a1 b1 a1, M1 can finish into the full buffer: not controllable
    assert spec["controllable_as_given"] is False and spec["nonblocking_as_given"] is True
    assert spec["witness"] == {"string": ["a1", "b1", "a1"], "event": "b1", "state": "(w,i,f)"}
    assert doc["supervisors"] == [
        {
            "name": "SUPER",
            "states": S.n_states,
            "transitions": S.n_transitions,
            "quotient": None,
            "empty": False,
            "control_states": 4,
            "reduced": None,
        }
    ]
    assert doc["nonconflicting"] is True and doc["warnings"] == []
    assert (S.n_states, S.n_transitions) == (6, 8)
    assert sorted(p.name for p in out.iterdir()) == [
        ".hshc-manifest.json",
        "SUPER.ads",
        "SUPER.dot",
        "SUPER.gen",
        "SUPER.yaml",
        "report.txt",
        "synthesis.json",
    ]
    assert (out / "synthesis.json").read_text(encoding="utf-8") == js.read_text(encoding="utf-8")
    report = (out / "report.txt").read_text(encoding="utf-8")
    assert "  controllable as given : no\n    shortest witness: after  a1 b1 a1  " in report
    assert "Controllable." not in report.split("## Log")[1].split("SUPERDAT")[0]


def test_quick_form_spec_adopts_plant_attributes(tmp_path, quick_inputs):
    """A spec file whose a2 is (wrongly) uncontrollable gets a2's attributes from B."""
    stale = tmp_path / "stale.gen"
    stale.write_text(write_gen(buffer().replace(controllable=np.zeros(2, bool))), encoding="utf-8")
    assert not read_gen(stale).controllable.any()
    js = tmp_path / "o.json"
    r = run(
        "synth",
        "--plant",
        quick_inputs["A"],
        "--plant",
        quick_inputs["B"],
        "--spec",
        stale,
        "--json",
        js,
        "--out",
        tmp_path / "o",
    )
    assert r.exit_code == 0, r.output
    (sup,) = json.loads(js.read_text(encoding="utf-8"))["supervisors"]
    assert (sup["states"], sup["transitions"]) == (6, 8)


def test_quick_form_outputs_reload_language_equal(tmp_path, quick_inputs):
    out = tmp_path / "out"
    assert (
        run(
            "synth",
            "--plant",
            quick_inputs["A"],
            "--plant",
            quick_inputs["B"],
            "--spec",
            quick_inputs["C"],
            "--out",
            out,
        ).exit_code
        == 0
    )
    S = supcon([machine(1), machine(2)], buffer())
    y = load_automaton(out / "SUPER.yaml")
    g = read_gen(out / "SUPER.gen")
    a = read_ads(out / "SUPER.ads")
    assert (y.n_states, y.n_transitions) == (S.n_states, S.n_transitions)
    for other in (g, a, S):
        assert language_equal(y, other)
    report = (out / "report.txt").read_text(encoding="utf-8")
    assert "SUPER = Supcon(PLANT,K_Buf)  (6,8)" in report
    assert "    (i,i,f) : a1" in report


def test_quick_form_empty_supervisor_reloads(tmp_path, quick_inputs):
    never = tmp_path / "never.gen"  # no marked state: no nonblocking supervisor exists
    never.write_text(
        write_gen(Automaton.from_lists("Never", ["0"], ["a1"], [], "0", [], ["a1"])),
        encoding="utf-8",
    )
    out = tmp_path / "o"
    r = run("synth", "--plant", quick_inputs["A"], "--spec", never, "--out", out)
    assert r.exit_code == 0, r.output
    g = read_gen(out / "SUPER.gen")
    assert g.is_empty and read_ads(out / "SUPER.ads").is_empty
    assert language_equal(load_automaton(out / "SUPER.yaml"), g)


def test_quick_form_is_deterministic(tmp_path, quick_inputs):
    args = ["--plant", quick_inputs["A"], "--plant", quick_inputs["B"], "--spec", quick_inputs["C"]]
    for d in ("x", "y"):
        assert run("synth", *args, "--out", tmp_path / d).exit_code == 0
    for p in (tmp_path / "x").iterdir():
        assert p.read_bytes() == (tmp_path / "y" / p.name).read_bytes(), p.name


def test_quick_form_malformed_gen(tmp_path, quick_inputs):
    bad = tmp_path / "bad.gen"
    bad.write_text(
        '<Generator name="X">\n<Alphabet>\na b\n</Alphabet>\n<States>\n1 2\n</Stat>\n',
        encoding="utf-8",
    )
    out, js = tmp_path / "o", tmp_path / "o.json"
    r = fails(
        "synth", "--plant", bad, "--spec", quick_inputs["C"], "--json", js, "--out", out, out=out
    )
    assert errors(r) == f"{bad}:7:1: expected </States>, found </Stat>\n"
    assert not out.exists() and not js.exists()


def test_quick_form_unknown_extension(tmp_path, quick_inputs):
    odd = tmp_path / "A.txt"
    odd.write_text("whatever\n", encoding="utf-8")
    out = tmp_path / "o"
    r = fails("synth", "--plant", odd, "--spec", quick_inputs["C"], "--out", out, out=out)
    assert errors(r) == (
        f"{odd}: unknown file kind '.txt'; expected .gen, .ads, .des, .yaml or .yml\n"
    )


def test_quick_form_missing_file(tmp_path, quick_inputs):
    out = tmp_path / "o"
    r = fails(
        "synth",
        "--plant",
        tmp_path / "nope.gen",
        "--spec",
        quick_inputs["C"],
        "--out",
        out,
        out=out,
    )
    assert errors(r) == f"{tmp_path / 'nope.gen'}: no such file\n"


def test_quick_form_needs_a_spec(tmp_path, quick_inputs):
    out = tmp_path / "o"
    r = fails("synth", "--plant", quick_inputs["A"], "--out", out, out=out)
    assert r.stderr == "the quick form needs at least one --spec\n"


def test_quick_form_duplicate_names(tmp_path, quick_inputs):
    twin = tmp_path / "twin.gen"
    shutil.copy(quick_inputs["A"], twin)
    out = tmp_path / "o"
    r = fails(
        "synth",
        "--plant",
        quick_inputs["A"],
        "--plant",
        twin,
        "--spec",
        quick_inputs["C"],
        "--out",
        out,
        out=out,
    )
    assert errors(r) == "two inputs are both named 'M1'; names must be distinct\n"


def test_quick_form_max_states(tmp_path, quick_inputs):
    out = tmp_path / "o"
    r = fails(
        "synth",
        "--plant",
        quick_inputs["A"],
        "--plant",
        quick_inputs["B"],
        "--spec",
        quick_inputs["C"],
        "--max-states",
        "3",
        "--out",
        out,
        out=out,
    )
    assert "4 states" in r.stderr and "max_states=3" in r.stderr


# ---------------------------------------------------------------------- diagram
@pytest.fixture()
def supervisor_gen(tmp_path) -> Path:
    p = tmp_path / "S.gen"
    p.write_text(write_gen(supcon([machine(1), machine(2)], buffer(), name="S")), encoding="utf-8")
    return p


def test_diagram_dot(tmp_path, supervisor_gen):
    out = tmp_path / "sub" / "s.dot"
    r = run("diagram", supervisor_gen, "--out", out)
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote {out}\n"
    text = out.read_text(encoding="utf-8")
    assert text.startswith('digraph "S" {\n')
    assert "init -> s0;" in text
    assert 's0 [label="(i,i,e)", shape=doublecircle];' in text
    assert 'label="b1", style=dashed' in text  # uncontrollable
    assert "red" not in text


def test_diagram_plant_highlights_disabled_events(tmp_path, supervisor_gen, quick_inputs):
    out = tmp_path / "s.dot"
    r = run(
        "diagram",
        supervisor_gen,
        "--out",
        out,
        "--plant",
        quick_inputs["A"],
        "--plant",
        quick_inputs["B"],
    )
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    # S disables a2 while the buffer is empty and a1 while it is full (see condat)
    assert 'd0 [shape=plaintext, fontcolor=red, label="✕ a2"];' in text
    assert "s0 -> d0 [color=red, style=dotted, arrowhead=none];" in text
    assert 'label="✕ a1"' in text
    assert text.count("fontcolor=red") == 4


@pytest.mark.skipif(not HAVE_DOT, reason="Graphviz 'dot' is not installed")
def test_diagram_svg(tmp_path, supervisor_gen):
    out = tmp_path / "s.svg"
    r = run("diagram", supervisor_gen, "--out", out, "--format", "svg")
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    assert "<svg" in text and "</svg>" in text
    assert "(i,i,e)" in text


@pytest.mark.skipif(not HAVE_DOT, reason="Graphviz 'dot' is not installed")
def test_diagram_svg_creates_the_folder(tmp_path, supervisor_gen):
    out = tmp_path / "new" / "s.svg"
    r = run("diagram", supervisor_gen, "--out", out, "--format", "svg")
    assert r.exit_code == 0, r.output
    assert out.is_file()


def test_diagram_bad_format(tmp_path, supervisor_gen):
    out = tmp_path / "s.pdf"
    r = fails("diagram", supervisor_gen, "--out", out, "--format", "nope")
    assert (
        r.stderr == "--format 'nope': expected dot or a Graphviz format such as svg, png or pdf\n"
    )
    assert not out.exists()
    r = fails("diagram", supervisor_gen, "--out", tmp_path / "s.xyz")
    assert "(from the extension of" in r.stderr


@pytest.mark.skipif(not HAVE_DOT, reason="Graphviz 'dot' is not installed")
@pytest.mark.parametrize(
    ("ext", "magic"), [("svg", b"<svg"), ("png", b"\x89PNG"), ("pdf", b"%PDF")]
)
def test_diagram_format_follows_the_extension(tmp_path, supervisor_gen, ext, magic):
    out = tmp_path / f"s.{ext}"
    r = run("diagram", supervisor_gen, "--out", out)
    assert r.exit_code == 0, r.output
    assert magic in out.read_bytes()[:1000]
    forced = tmp_path / "s.txt"
    assert run("diagram", supervisor_gen, "--out", forced, "--format", "svg").exit_code == 0
    assert b"<svg" in forced.read_bytes()[:1000]


def test_diagram_plant_may_be_a_system_file(tmp_path, monkeypatch, factory_out):
    """A team supervisor's events are instance events: the system file is the plant."""
    monkeypatch.chdir(REPO)
    out = tmp_path / "s.dot"
    r = run("diagram", factory_out / "S_Buffer.yaml", "--out", out, "--plant", FACTORY)
    assert r.exit_code == 0, r.output
    assert "fontcolor=red" in out.read_text(encoding="utf-8")


def test_diagram_missing_file(tmp_path):
    out = tmp_path / "s.dot"
    r = fails("diagram", tmp_path / "nope.ads", "--out", out)
    assert r.stderr == f"{tmp_path / 'nope.ads'}: no such file\n"
    assert not out.exists()


def test_diagram_of_yaml_model(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "m1.dot"
    assert run("diagram", "models/factory/m1.yaml", "--out", out).exit_code == 0
    assert 's0 [label="idle", shape=doublecircle];' in out.read_text(encoding="utf-8")


def test_validate_checks_scenario_files(tmp_path, monkeypatch):
    """Scenario files are validated by the simulation layer with positioned errors."""
    monkeypatch.chdir(REPO)
    r = run("validate", "scenarios")
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [f"scenarios/case{i}.yaml: ok" for i in range(1, 5)] + [
        "scenarios/faults_case1.yaml: ok",
        "scenarios/mast.yaml: ok",
        "scenarios/pol3_held_up.yaml: ok",
        "scenarios/radio.yaml: ok",
        "scenarios/sensors.yaml: ok",
        "scenarios/two_groups.yaml: ok",
        "scenarios/uav_ugv.yaml: ok",
        "scenarios/ugv_alone.yaml: ok",
        "scenarios/unmapped_cube.yaml: ok",
    ]
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: scenario\nname: x\nsystem: 3\n", encoding="utf-8")
    r = run("validate", bad)
    assert r.exit_code == 2
    assert f"{bad}:3:9: system: expected a string, got 3" in r.stderr


# ---------------------------------------------------------------------- schema
def test_schema_writes_one_file_per_kind(tmp_path):
    out = tmp_path / "schemas"
    r = run("schema", "--out", out)
    assert r.exit_code == 0, r.output
    kinds = sorted(json_schemas())
    assert {"automaton", "hybrid_automaton", "specification", "policies", "system"} <= set(kinds)
    # scenario and campaign files belong to the simulation layer; synthesis.json is what
    # synth writes
    every = sorted([*kinds, "scenario", "campaign", "synthesis"])
    assert sorted(p.name for p in out.iterdir()) == [f"{k}.schema.json" for k in every]
    assert r.stdout.splitlines() == [f"wrote {out / f'{k}.schema.json'}" for k in every]
    scenario = json.loads((out / "scenario.schema.json").read_text(encoding="utf-8"))
    assert scenario["properties"]["kind"]["const"] == "scenario"
    for k in kinds:
        text = (out / f"{k}.schema.json").read_text(encoding="utf-8")
        assert text == schema_text(k)
        doc = json.loads(text)
        assert isinstance(doc, dict) and "properties" in doc


def test_committed_schemas_are_up_to_date(tmp_path):
    """schemas/ in the repo is what 'hshc schema' writes (rerun it after a schema change)."""
    out = tmp_path / "schemas"
    assert run("schema", "--out", out).exit_code == 0
    for p in out.iterdir():
        assert p.read_text(encoding="utf-8") == (REPO / "schemas" / p.name).read_text(
            encoding="utf-8"
        ), p.name


def test_quick_form_reads_pitct_des_files(tmp_path):
    """A plant kept by pitct (TCT's .DES working file) is accepted by the quick form."""
    pitct = pytest.importorskip("pitct")
    from hshc.des import supcon
    from hshc.export import write_gen

    pitct.init(str(tmp_path / "ws"), overwrite=True)
    pitct.create("M", 2, [(0, 1, 1), (1, 0, 0)], [0])  # 1 controllable, 0 uncontrollable
    K = Automaton.from_lists("K", ["0"], ["1"], [("0", "1", "0")], "0", ["0"])
    (tmp_path / "K.gen").write_text(write_gen(K), encoding="utf-8")
    out = tmp_path / "o"
    r = run(
        "synth", "--plant", tmp_path / "ws" / "M.DES", "--spec", tmp_path / "K.gen", "--out", out
    )
    assert r.exit_code == 0, r.output
    from hshc.export import read_gen, read_pitct_des

    S = read_gen(out / "SUPER.gen")
    assert S.n_states == supcon(read_pitct_des(tmp_path / "ws" / "M.DES"), K).n_states
