"""One registry of file kinds (hshc.model.kinds, issue 14): schema, checks and loader of
every file hshc reads, asked by validate, schema, simulate and campaign."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from hshc.cli import _file_kinds
from hshc.model import ModelError
from hshc.model.errors import Diagnostic
from hshc.model.kinds import FILE_KINDS, FileKind, kind_of, schema_texts, validate_file
from hshc.model.schema import FILE_MODELS

_file_kinds()  # the upper layers register their kinds as the command line does

ROOT = Path(__file__).resolve().parents[1]


def _load_widget(path):
    """The loader of the test's own kind: a widget needs a 'size'."""
    import yaml

    data = yaml.safe_load(Path(path).read_text())
    if "size" not in data:
        raise ModelError([Diagnostic(str(path), 1, 1, "a widget needs a size")])
    return data


def test_every_model_kind_and_the_simulation_kinds_are_registered():
    assert set(FILE_MODELS) | {"scenario", "campaign", "gen", "ads", "des"} == set(FILE_KINDS)


def test_the_model_layer_names_no_upper_layer_not_even_by_string():
    """Issue 23: the owners register their kinds; hshc/model mentions none of them."""
    import re

    ref = re.compile(r"hshc\.(sim|campaign|synthesis|export|review|control|cli)\b[\w.]*(:\w+)?")
    for f in (ROOT / "hshc" / "model").glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                # a module path as a value (importlib, 'module:attr'), not prose naming one
                assert not ref.fullmatch(node.value.strip()), (f.name, node.value)


def test_the_schemas_come_from_the_registry_and_match_the_checked_in_files():
    texts = schema_texts()
    assert sorted(texts) == sorted(
        p.name
        for p in (ROOT / "schemas").glob("*.schema.json")
        if p.name != "synthesis.schema.json"
    )
    for name, text in texts.items():
        assert (ROOT / "schemas" / name).read_text(encoding="utf-8") == text, name


@pytest.mark.parametrize(
    "path, kind",
    [
        ("models/uav.yaml", "hybrid_automaton"),
        ("models/field_team.yaml", "system"),
        ("scenarios/case1.yaml", "scenario"),
        ("tests/golden/tiny.gen", "gen"),
        ("tests/golden/tiny.ads", "ads"),
    ],
)
def test_a_file_is_known_by_its_kind_key_or_its_suffix(path, kind):
    assert kind_of(ROOT / path).name == kind


def test_validate_knows_a_scenario_by_its_kind_not_by_an_error_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: scenario\nname: x\nsystem: 3\n", encoding="utf-8")
    found = [str(d) for d in validate_file(bad)]
    assert f"{bad}:3:9: system: expected a string, got 3" in found
    assert f"{bad}:1:1: missing required key 'world'" in found  # the scenario schema's
    bad.write_text("kind: scenari\n", encoding="utf-8")  # unknown: the model parser says so
    (d,) = validate_file(bad)
    assert "unknown kind 'scenari'" in d.message


def test_no_command_recognizes_a_kind_by_matching_error_text():
    tree = ast.parse((ROOT / "hshc" / "cli.py").read_text())
    texts = [
        n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
    ]
    assert not [t for t in texts if "unknown kind" in t]


@pytest.mark.parametrize("module", ["sim/scenario/loader.py", "campaign/__init__.py"])
def test_the_simulation_kinds_read_through_the_registry(module):
    names = set()
    for n in ast.walk(ast.parse((ROOT / "hshc" / module).read_text())):
        if isinstance(n, ast.ImportFrom):
            names |= {f"{n.module}.{a.name}" for a in n.names}
    assert "hshc.model.kinds.read_kind_file" in names
    assert not names & {
        "hshc.model.parse.parse_kind_file",
        "hshc.model.yamlio.read_yaml",
        "hshc.model.validation.validate_document",
    }


def test_a_new_kind_is_one_registry_entry(tmp_path, monkeypatch):
    """Extensible: register a kind, and validate checks its files with its loader."""
    monkeypatch.setitem(
        FILE_KINDS, "widget", FileKind("widget", "test_file_kinds:_load_widget", "nothing")
    )
    f = tmp_path / "w.yaml"
    f.write_text("kind: widget\n", encoding="utf-8")
    assert [d.message for d in validate_file(f)] == ["a widget needs a size"]
    f.write_text("kind: widget\nsize: 3\n", encoding="utf-8")
    assert validate_file(f) == []


def test_a_wrong_kind_says_which_command_reads_it(tmp_path):
    from hshc.model.errors import Collector
    from hshc.model.kinds import read_kind_file

    f = tmp_path / "c.yaml"
    f.write_text("kind: system\n", encoding="utf-8")
    with pytest.raises(
        ModelError,
        match=r"c\.yaml:1:7: kind 'system': expected 'campaign' "
        r"\(system files are read by hshc synth, hshc review, scenarios\)",
    ):
        read_kind_file(f, "campaign", Collector(str(f)))


def test_synth_given_a_scenario_says_which_command_reads_it(tmp_path):
    from typer.testing import CliRunner

    from hshc.cli import app

    r = CliRunner().invoke(
        app, ["synth", str(ROOT / "scenarios" / "case1.yaml"), "--out", str(tmp_path / "o")]
    )
    assert r.exit_code == 2
    assert (
        "case1.yaml:5:7: kind 'scenario': expected 'system' (scenario files are read by "
        "hshc simulate, campaigns)" in r.output
    )
