"""``hshc synth`` outputs a user can use: verdicts, warnings, --strict, one JSON shape,
--formats, drawings skipped when too large, control data moved out of the report."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest
from builders import machine
from typer.testing import CliRunner

from hshc.cli import app
from hshc.des import Automaton, supcon
from hshc.export import read_gen, write_gen
from hshc.synthesis import report
from hshc.synthesis.schema import synthesis_schema

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()


def run(*args: object):
    r = runner.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(f"hshc raised {r.exception!r}\n{r.output}")
    return r


@pytest.fixture()
def files(tmp_path) -> dict[str, Path]:
    """M1, M2, the one-slot buffer, a spec forbidding M1's finish, one that marks nothing."""
    buf = Automaton.from_lists(
        "Buf", ["e", "f"], ["b1", "a2"], [("e", "b1", "f"), ("f", "a2", "e")], "e", ["e"], ["a2"]
    )
    no_finish = Automaton.from_lists("NoFinish", ["0"], ["b1"], [], "0", ["0"])
    never = Automaton.from_lists("Never", ["0"], ["a1"], [], "0", [], ["a1"])
    out = {}
    for A in (machine(1), machine(2), buf, no_finish, never):
        out[A.name] = tmp_path / f"{A.name}.gen"
        out[A.name].write_text(write_gen(A), encoding="utf-8")
    return out


def quick(files, *specs: str, extra=()):
    return [
        "synth",
        "--plant",
        files["M1"],
        "--plant",
        files["M2"],
        *(x for s in specs for x in ("--spec", files[s])),
        *extra,
    ]


def test_spec_forbidding_an_uncontrollable_event_is_reported_with_a_witness(tmp_path, files):
    out = tmp_path / "o"
    r = run(*quick(files, "NoFinish", extra=["--out", out]))
    assert r.exit_code == 0, r.output
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert "controllable as given : no" in text
    assert "shortest witness: after  a1  the plant can execute uncontrollable 'b1'" in text
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    assert doc["specs"][0]["witness"] == {"string": ["a1"], "event": "b1", "state": "(w,i,0)"}
    # the supervisor must never start M1: it exists, and disables a1 everywhere
    assert doc["supervisors"][0]["empty"] is False


def test_empty_supervisor_warns_and_strict_exits_1(tmp_path, files):
    out = tmp_path / "o"
    r = run(*quick(files, "Never", extra=["--out", out]))
    assert r.exit_code == 0, r.output
    assert "warning: supervisor SUPER is empty" in r.stderr
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert "## Warnings" in text and "WARNING: supervisor SUPER is empty" in text
    assert "(0 states, 0 transitions)  EMPTY" in text
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    assert doc["supervisors"][0]["empty"] is True and doc["warnings"]
    strict = run(*quick(files, "Never", extra=["--out", tmp_path / "s", "--strict"]))
    assert strict.exit_code == 1
    assert (tmp_path / "s" / "report.txt").exists()  # the files are still written
    ok = run(*quick(files, "Buf", extra=["--out", tmp_path / "k", "--strict"]))
    assert ok.exit_code == 0 and "warning" not in ok.stderr


def test_team_and_quick_json_share_one_schema(tmp_path, files, monkeypatch):
    monkeypatch.chdir(REPO)
    validator = jsonschema.Draft202012Validator(synthesis_schema())
    docs = []
    for args in (
        ["models/factory/factory.yaml"],
        ["models/factory/factory.yaml", "--mode", "monolithic"],
        quick(files, "Buf", "NoFinish")[1:],
        quick(files, "Never")[1:],
    ):
        js = tmp_path / f"{len(docs)}.json"
        r = run("synth", *args, "--out", tmp_path / f"o{len(docs)}", "--json", js)
        assert r.exit_code == 0, r.output
        doc = json.loads(js.read_text(encoding="utf-8"))
        validator.validate(doc)
        docs.append(doc)
    assert [d["form"] for d in docs] == ["team", "team", "quick", "quick"]
    assert len({tuple(d) for d in docs}) == 1  # the same keys in the same order


def test_committed_synthesis_schema_is_current():
    from hshc.synthesis.schema import synthesis_schema_text

    assert (REPO / "schemas" / "synthesis.schema.json").read_text(
        encoding="utf-8"
    ) == synthesis_schema_text()


def test_formats_choose_the_files(tmp_path, files):
    out = tmp_path / "o"
    r = run(*quick(files, "Buf", extra=["--out", out, "--formats", "gen,dot"]))
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir() if p.name != ".hshc-manifest.json") == [
        "SUPER.dot",
        "SUPER.gen",
        "report.txt",
        "synthesis.json",
    ]
    bad = run(*quick(files, "Buf", extra=["--out", tmp_path / "b", "--formats", "gen,pdf"]))
    assert bad.exit_code == 2 and "--formats 'gen,pdf'" in bad.stderr
    assert not (tmp_path / "b").exists()


def test_large_supervisor_skips_the_drawing_and_moves_control_data(tmp_path, files, monkeypatch):
    monkeypatch.setattr(report, "DRAW_MAX_STATES", 3)
    monkeypatch.setattr(report, "CONTROL_ROWS_IN_REPORT", 2)
    out = tmp_path / "o"
    r = run(*quick(files, "Buf", extra=["--out", out]))
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in out.iterdir() if p.name != ".hshc-manifest.json")
    assert "SUPER.dot" not in names and "SUPERDAT.txt" in names
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert "SUPER.dot not written: 6 states is above the drawing limit of 3" in text
    assert (
        "4 of 6 states disable a controllable event; the full control data is in "
        "SUPERDAT.txt" in text
    )
    dat = (out / "SUPERDAT.txt").read_text(encoding="utf-8").splitlines()
    assert dat[0].startswith("# SUPERDAT: control data of SUPER")
    assert "    (i,i,f) : a1" in dat
    assert len(dat) == 5
    # asked for, the drawing is written whatever the size
    asked = tmp_path / "a"
    assert run(*quick(files, "Buf", extra=["--out", asked, "--formats", "dot"])).exit_code == 0
    assert (asked / "SUPER.dot").exists()


def test_ads_beyond_tcts_limit_is_skipped_unless_asked(tmp_path, files, monkeypatch):
    monkeypatch.setattr(report, "ADS_MAX_STATES", 5)
    out = tmp_path / "o"
    assert run(*quick(files, "Buf", extra=["--out", out])).exit_code == 0
    assert not (out / "SUPER.ads").exists() and (out / "SUPER.gen").exists()
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert "SUPER.ads not written: 6 states is above TCT's limit of 5 states" in text
    asked = tmp_path / "a"
    assert run(*quick(files, "Buf", extra=["--out", asked, "--formats", "ads"])).exit_code == 0
    assert (asked / "SUPER.ads").exists()


def test_large_supervisor_gets_one_file_unless_asked(tmp_path, files, monkeypatch):
    monkeypatch.setattr(report, "ONE_FILE_TRANSITIONS", 3)
    out = tmp_path / "o"
    assert run(*quick(files, "Buf", extra=["--out", out])).exit_code == 0
    names = sorted(p.name for p in out.iterdir() if p.name.startswith("SUPER."))
    assert names == ["SUPER.dot", "SUPER.gen"]  # 6 states: still small enough to draw
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert (
        "SUPER.yaml and SUPER.ads not written: 8 transitions is above 3, where a "
        "default run writes one supervisor file, SUPER.gen" in text
    )
    asked = tmp_path / "a"
    assert run(*quick(files, "Buf", extra=["--out", asked, "--formats", "yaml,ads"])).exit_code == 0
    assert (asked / "SUPER.yaml").exists() and (asked / "SUPER.ads").exists()


def test_streamed_supervisor_matches_supcon(tmp_path, files):
    out = tmp_path / "o"
    assert run(*quick(files, "Buf", extra=["--out", out])).exit_code == 0
    S = supcon([machine(1), machine(2)], read_gen(files["Buf"]))
    assert read_gen(out / "SUPER.gen").transitions() == S.transitions()


def test_load_supervisor_folder_full_reduced_monolithic(tmp_path, monkeypatch):
    """simulate --supervisors can take S_X.yaml, S_X.reduced.yaml or SUPER.yaml."""
    from hshc.des import language_equal, sync
    from hshc.model import ModelError, load_system
    from hshc.synthesis.io import InputError, load_supervisor_folder

    monkeypatch.chdir(REPO)
    sysm = load_system("models/factory/factory.yaml")
    team = set().union(*(c.event_set for c in sysm.components))
    mod, mono = tmp_path / "mod", tmp_path / "mono"
    assert run("synth", "models/factory/factory.yaml", "--out", mod).exit_code == 0
    assert (
        run("synth", "models/factory/factory.yaml", "--mode", "monolithic", "--out", mono).exit_code
        == 0
    )
    (full,) = load_supervisor_folder(mod, team, "full")
    (red,) = load_supervisor_folder(mod, team, "reduced")
    (auto,) = load_supervisor_folder(mod, team)
    (sup,) = load_supervisor_folder(mono, team)
    assert full.name == red.name == auto.name == "S_Buffer" and sup.name == "SUPER"
    assert red.n_states < full.n_states == auto.n_states
    closed = sync(*sysm.components, full)
    for other in (red, sup):
        assert language_equal(sync(*sysm.components, other), closed)
    with pytest.raises(InputError, match="no SUPER.yaml"):
        load_supervisor_folder(mod, team, "monolithic")
    with pytest.raises(InputError, match="no supervisor files S_"):
        load_supervisor_folder(mono, team, "reduced")
    with pytest.raises(ModelError, match="no robot of the team"):
        load_supervisor_folder(mod, team - {"m1.start"})


@pytest.mark.parametrize("mode,flag", [("monolithic", []), ("modular", ["--reduced"])])
def test_simulate_runs_monolithic_and_reduced_supervisors(tmp_path, monkeypatch, mode, flag):
    """SUPER.yaml of --mode monolithic, and S_X.reduced.yaml, run in simulate (5 s)."""
    pytest.importorskip("pybullet")
    monkeypatch.chdir(REPO)
    sup = tmp_path / "sup"
    assert run("synth", "models/field_team.yaml", "--mode", mode, "--out", sup).exit_code == 0
    r = run(
        "simulate",
        "scenarios/case1.yaml",
        "--out",
        tmp_path / "run",
        "--no-plots",
        "--max-time",
        "5",
        "--supervisors",
        sup,
        *flag,
    )
    assert r.exit_code == 0, r.output
    assert "monitor_violations=0" in r.stdout


def test_validate_reads_gen_ads_and_des(tmp_path, files):
    """validate checks every format the other commands read, with positioned errors."""
    out = tmp_path / "o"
    assert run(*quick(files, "Buf", extra=["--out", out])).exit_code == 0
    r = run("validate", out / "SUPER.gen", out / "SUPER.ads")
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [f"{out / 'SUPER.gen'}: ok", f"{out / 'SUPER.ads'}: ok"]
    folder = run("validate", out)  # a folder: its .gen, .ads and .yaml files
    assert folder.exit_code == 0 and folder.stdout.count(": ok") == 3
    bad = tmp_path / "bad.gen"
    bad.write_text(
        '<Generator name="x">\n<Alphabet> a </Alphabet>\n<States> 1 </State>\n', encoding="utf-8"
    )
    r = run("validate", bad)
    assert r.exit_code == 2
    assert r.stdout == f"{bad}: 1 problem(s)\n"
    assert r.stderr.startswith(f"{bad}:3:12: expected </States>, found </State>")
    assert "YAML" not in r.stderr
    ads = tmp_path / "bad.ads"
    ads.write_text(
        "G\nState size (State set will be (0,1....,size-1)):\n2\nMarker states:\n"
        "0\nVocal states:\nTransitions:\n0 1 7\n",
        encoding="utf-8",
    )
    r = run("validate", ads)
    assert r.exit_code == 2 and f"{ads}:8:5: state 7 is out of range 0..1" in r.stderr


# ---------------------------------------------------------------------- CLI ergonomics
def test_short_help_choices_completion_and_readable_metavars():
    top = run("-h")
    assert top.exit_code == 0 and "--install-completion" in top.stdout
    for cmd in ("validate", "synth", "diagram", "schema", "simulate", "review"):
        r = run(cmd, "-h")
        assert r.exit_code == 0, cmd
        options = r.stdout.split("Options:")[1]
        assert "<list[" not in options and "<str>" not in options, (cmd, r.stdout)
    assert "--mode <modular|monolithic>" in run("synth", "-h").stdout
    assert "--format <markdown|text>" in run("review", "-h").stdout


def test_progress_lines_in_a_pipe_quiet_and_verbose(tmp_path, files):
    args = quick(files, "Buf", extra=["--out", tmp_path / "o"])
    r = run(*args)  # stderr is not a terminal here: plain lines with elapsed time
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("hshc: [")]
    assert any("SUPER = Supcon(PLANT,K_Buf)  (6,8)" in ln for ln in lines), r.stderr
    assert any(ln.endswith("writing files") for ln in lines)
    assert all(re.match(r"hshc: \[ *\d+\.\d s\] ", ln) for ln in lines)
    assert not any("wrote SUPER.gen" in ln for ln in lines)
    v = run("-v", *args)
    assert re.search(r"wrote SUPER\.gen \(\d+(\.\d)? (B|KiB)\)", v.stderr), v.stderr
    q = run("-q", *args)
    assert q.exit_code == 0 and q.stderr == ""


def test_validate_reads_pitct_des(tmp_path):
    pitct = pytest.importorskip("pitct")
    pitct.init(str(tmp_path / "ws"), overwrite=True)
    pitct.create("M", 2, [(0, 1, 1), (1, 0, 0)], [0])
    des = tmp_path / "ws" / "M.DES"
    r = run("validate", des)
    assert r.exit_code == 0 and r.stdout == f"{des}: ok\n"
    broken = tmp_path / "broken.des"
    broken.write_bytes(b"\x81\xa4name\xa3xyz")
    r = run("validate", broken)
    assert r.exit_code == 2 and "expected a libtct 2.0 DES" in r.stderr


def test_readme_commands_check_python_first_and_work_without_root():
    """The README's two commands (CI runs the second) stop at once on Python < 3.11 and
    call apt-get only as root."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    block = text.split("```bash\n", 1)[1].split("```", 1)[0].splitlines()
    assert len(block) == 2
    for line in block:
        assert line.startswith(
            "python3 -c 'import sys; sys.version_info >= (3, 11) or "
            'sys.exit("hshc needs Python >= 3.11'
        )
        assert '[ "$(id -u)" -ne 0 ] || (apt-get update' in line
    assert "Python ≥ 3.11" in text
    import subprocess

    check = block[0].split(" && ", 1)[0]
    old = subprocess.run(
        ["bash", "-c", check.replace("(3, 11)", "(99, 0)")], capture_output=True, text=True
    )
    assert old.returncode == 1 and "hshc needs Python >= 3.11" in old.stderr
