"""docs/reference is the language reference generated from the schemas (issue 29 item 1):
every key of every file kind is documented, and the committed pages are not stale."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hshc.cli import reference_pages
from hshc.model.docgen import UndocumentedKey, kind_page, undocumented
from hshc.model.kinds import FILE_KINDS

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "docs" / "reference"
PAGES = reference_pages(ROOT)


def _schemas() -> dict[str, dict]:
    # reference_pages (PAGES, above) registered the upper layers' kinds
    return {name: json.loads(text) for name, k in FILE_KINDS.items() if (text := k.schema_text())}


def test_every_key_of_every_kind_has_a_description():
    schemas = _schemas()
    assert {"system", "automaton", "hybrid_automaton", "specification", "policies"} <= set(schemas)
    assert {"scenario", "campaign"} <= set(schemas)
    assert undocumented(schemas) == []


@pytest.mark.parametrize("name", sorted(PAGES))
def test_the_committed_page_is_the_generated_one(name):
    path = REF / name
    assert path.is_file(), f"run: hshc schema --reference docs/reference ({name} missing)"
    assert path.read_text(encoding="utf-8") == PAGES[name], (
        f"docs/reference/{name} is stale: run hshc schema --reference docs/reference"
    )


def test_no_stale_page_is_left():
    assert sorted(p.name for p in REF.glob("*.md")) == sorted(PAGES)


def test_every_key_is_on_its_kind_page():
    for kind, schema in _schemas().items():
        page = PAGES[f"{kind}.md"]
        objects = [schema, *(d for d in schema.get("$defs", {}).values() if "properties" in d)]
        for obj in objects:
            for key in obj.get("properties", {}):
                assert f"| `{key}` |" in page, (kind, key)


def test_a_key_without_a_description_fails_the_generator():
    schema = {"title": "F", "properties": {"a": {"type": "string"}}}
    assert undocumented({"k": schema}) == ["k: a"]
    with pytest.raises(UndocumentedKey, match="k: a"):
        kind_page("k", schema, [])


def test_the_sources_page_lists_what_the_scenario_checks_accept():
    from hshc.sim.robots.signals import SOURCES

    page = PAGES["sources.md"]
    for body, sources in SOURCES.items():
        assert f"`{body}`" in page
        for s in sources:
            assert f"| `{s}` |" in page


def test_examples_are_quoted_from_the_repository():
    page = PAGES["hybrid_automaton.md"]
    assert "`source: body.x` (models/" in page
    assert "(models/ugv.yaml)" in page or "(models/uav.yaml)" in page
