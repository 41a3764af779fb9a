"""The file schemas: committed JSON Schemas are current, strict and documented."""

from __future__ import annotations

import json
import re
import typing
from pathlib import Path

import pytest
from pydantic import BaseModel

from hshc.model import json_schemas, schema_text
from hshc.model.errors import Collector
from hshc.model.schema import FILE_MODELS
from hshc.model.yamlio import read_yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted(
    [
        *(ROOT / "models" / "factory").glob("*.yaml"),
        *(ROOT / "specs" / "factory").glob("*.yaml"),
        *(ROOT / "tests" / "data" / "model").glob("uav_hybrid.yaml"),
    ]
)


def _models(model: type[BaseModel], seen: set[type[BaseModel]]) -> None:
    if model in seen:
        return
    seen.add(model)
    for f in model.model_fields.values():
        stack = [f.annotation]
        while stack:
            t = stack.pop()
            if isinstance(t, type) and issubclass(t, BaseModel):
                _models(t, seen)
            stack.extend(typing.get_args(t))


def all_models() -> list[type[BaseModel]]:
    seen: set[type[BaseModel]] = set()
    for m in FILE_MODELS.values():
        _models(m, seen)
    return sorted(seen, key=lambda m: m.__name__)


@pytest.mark.parametrize("kind", sorted(FILE_MODELS))
def test_committed_schema_is_current(kind):
    committed = (ROOT / "schemas" / f"{kind}.schema.json").read_text(encoding="utf-8")
    assert committed == schema_text(kind), (
        "schemas/ is stale: run python -c 'import hshc.model as m; m.write_schemas()'"
    )


def test_schemas_are_deterministic():
    assert json.dumps(json_schemas()) == json.dumps(json_schemas())


@pytest.mark.parametrize("model", all_models(), ids=lambda m: m.__name__)
def test_every_model_is_strict_and_every_field_described(model):
    assert model.model_config.get("extra") == "forbid"
    for name, f in model.model_fields.items():
        assert f.description, f"{model.__name__}.{name} has no description"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_satisfy_their_json_schema(path):
    jsonschema = pytest.importorskip("jsonschema")
    doc = read_yaml(path, Collector(path))
    assert doc is not None
    jsonschema.validate(doc.data, json_schemas()[doc.data["kind"]])


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_point_editors_at_existing_schemas(path):
    first = path.read_text(encoding="utf-8").splitlines()[0]
    m = re.fullmatch(r"# yaml-language-server: \$schema=(\S+)", first)
    assert m, f"{path.name} lacks the yaml-language-server header"
    target = (path.parent / m.group(1)).resolve()
    assert target.is_file()
    assert target.name == f"{read_yaml(path, Collector(path)).data['kind']}.schema.json"


def test_json_schema_rejects_unknown_keys():
    jsonschema = pytest.importorskip("jsonschema")
    bad = {"kind": "automaton", "name": "M", "events": [], "states": [], "tranistions": []}
    with pytest.raises(jsonschema.ValidationError, match="tranistions"):
        jsonschema.validate(bad, json_schemas()["automaton"])
