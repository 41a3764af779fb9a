"""``hshc synth`` outputs a user can use: verdicts, warnings, --strict, one JSON shape,
--formats, drawings skipped when too large, control data moved out of the report."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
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


def machine(n: int) -> Automaton:
    return Automaton.from_lists(
        f"M{n}", ["i", "w"], [f"a{n}", f"b{n}"],
        [("i", f"a{n}", "w"), ("w", f"b{n}", "i")], "i", ["i"], [f"a{n}"])


@pytest.fixture()
def files(tmp_path) -> dict[str, Path]:
    """M1, M2, the one-slot buffer, a spec forbidding M1's finish, one that marks nothing."""
    buf = Automaton.from_lists("Buf", ["e", "f"], ["b1", "a2"],
                               [("e", "b1", "f"), ("f", "a2", "e")], "e", ["e"], ["a2"])
    no_finish = Automaton.from_lists("NoFinish", ["0"], ["b1"], [], "0", ["0"])
    never = Automaton.from_lists("Never", ["0"], ["a1"], [], "0", [], ["a1"])
    out = {}
    for A in (machine(1), machine(2), buf, no_finish, never):
        out[A.name] = tmp_path / f"{A.name}.gen"
        out[A.name].write_text(write_gen(A), encoding="utf-8")
    return out


def quick(files, *specs: str, extra=()):
    return ["synth", "--plant", files["M1"], "--plant", files["M2"],
            *(x for s in specs for x in ("--spec", files[s])), *extra]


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
    for args in (["models/factory/factory.yaml"],
                 ["models/factory/factory.yaml", "--mode", "monolithic"],
                 quick(files, "Buf", "NoFinish")[1:], quick(files, "Never")[1:]):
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
        encoding="utf-8") == synthesis_schema_text()


def test_formats_choose_the_files(tmp_path, files):
    out = tmp_path / "o"
    r = run(*quick(files, "Buf", extra=["--out", out, "--formats", "gen,dot"]))
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == [
        "SUPER.dot", "SUPER.gen", "report.txt", "synthesis.json"]
    bad = run(*quick(files, "Buf", extra=["--out", tmp_path / "b", "--formats", "gen,pdf"]))
    assert bad.exit_code == 2 and "--formats 'gen,pdf'" in bad.stderr
    assert not (tmp_path / "b").exists()


def test_large_supervisor_skips_the_drawing_and_moves_control_data(tmp_path, files,
                                                                   monkeypatch):
    monkeypatch.setattr(report, "DRAW_MAX_STATES", 3)
    monkeypatch.setattr(report, "CONTROL_ROWS_IN_REPORT", 2)
    out = tmp_path / "o"
    r = run(*quick(files, "Buf", extra=["--out", out]))
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in out.iterdir())
    assert "SUPER.dot" not in names and "SUPERDAT.txt" in names
    text = (out / "report.txt").read_text(encoding="utf-8")
    assert "SUPER.dot not written: 6 states is above the drawing limit of 3" in text
    assert "4 of 6 states disable a controllable event; the full control data is in " \
           "SUPERDAT.txt" in text
    dat = (out / "SUPERDAT.txt").read_text(encoding="utf-8").splitlines()
    assert dat[0].startswith("# SUPERDAT: control data of SUPER")
    assert "    (i,i,f) : a1" in dat
    assert len(dat) == 5
    # asked for, the drawing is written whatever the size
    asked = tmp_path / "a"
    assert run(*quick(files, "Buf", extra=["--out", asked, "--formats", "dot"])).exit_code == 0
    assert (asked / "SUPER.dot").exists()


def test_streamed_supervisor_matches_supcon(tmp_path, files):
    out = tmp_path / "o"
    assert run(*quick(files, "Buf", extra=["--out", out])).exit_code == 0
    S = supcon([machine(1), machine(2)], read_gen(files["Buf"]))
    assert read_gen(out / "SUPER.gen").transitions() == S.transitions()
