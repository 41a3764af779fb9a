"""The language reference, generated from the file kinds' JSON Schemas.

One Markdown page per file kind (``docs/reference/<kind>.md``): every object of the
kind's schema with every key, its meaning (the field's ``description``), its type, its
default (or *required*) and an example, taken from the first file of the repository that
uses the key (else built from the type).  The pages are data in, text out: the schemas,
the example files and the simulator's sources are given by the caller (``hshc schema
--reference``, which knows every layer), so this module imports no upper layer.

A key without a description is an error (:class:`UndocumentedKey`): the reference
cannot be complete without it.

Examples
--------
>>> schema = {"title": "T", "description": "A file.", "type": "object",
...     "properties": {"name": {"type": "string", "description": "Its name."},
...                    "n": {"type": "integer", "default": 2, "description": "A count."}},
...     "required": ["name"]}
>>> page = kind_page("t", schema, [])
>>> "| `name` | string | required | Its name. |" in page
True
>>> undocumented({"t": {"properties": {"x": {"type": "string"}}}})
['t: x']
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from hshc.errors import HshcError

__all__ = [
    "UndocumentedKey",
    "undocumented",
    "collect_examples",
    "kind_page",
    "sources_page",
    "controllers_page",
    "reference_pages",
    "read_documents",
]

#: What a ``pattern`` of the schemas means, in words.
PATTERNS = {
    "^[A-Za-z_][A-Za-z0-9_]*$": "identifier",
    "^[A-Za-z_][A-Za-z0-9_]*(\\.[A-Za-z_][A-Za-z0-9_]*)*$": "event name (`a` or `role.a`)",
    "^([A-Za-z0-9_]|\\{i\\}|\\{instance\\})+$": "name template (`{i}`, `{instance}`)",
    "^(clock|[a-z_]+\\.[a-z_]+)$": "source (`group.name` or `clock`)",
}

#: The kinds in the order of the reference's index, with one line on each.
ORDER = {
    "system": "a team: instances of plants, specifications bound to roles, synthesis mode",
    "automaton": "a discrete plant (or a supervisor written by hand)",
    "hybrid_automaton": "a robot: modes, flows, guards, resets, run-time keys",
    "specification": "a requirement over plant events, bound to roles by a system",
    "policies": "the informal policies specifications cite",
    "scenario": "a simulation: the world, the robots' bodies, missions, faults",
    "campaign": "many seeded scenario runs with faults and layouts",
}


class UndocumentedKey(HshcError):
    """A schema key has no description, so the reference would be incomplete."""


def _defs(schema: Mapping[str, Any]) -> Mapping[str, Any]:
    return schema.get("$defs", {})


def _ref_name(node: Mapping[str, Any]) -> str | None:
    ref = node.get("$ref")
    return ref.rsplit("/", 1)[-1] if isinstance(ref, str) else None


def _objects(schema: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    """(name, object schema) of the file and of every object it defines, file first."""
    out: list[tuple[str, Mapping[str, Any]]] = [(schema.get("title", "file"), schema)]
    out += [(n, d) for n, d in _defs(schema).items() if "properties" in d]
    return out


def _description(schema: Mapping[str, Any], prop: Mapping[str, Any]) -> str:
    """A key's description; a key whose type is an object of its own and that says the
    same as that object (pydantic then writes it once, on the object) has the object's."""
    text = str(prop.get("description", "")).strip()
    name = _ref_name(prop)
    if not text and name is not None:
        text = str(_defs(schema).get(name, {}).get("description", "")).strip()
    return text


def undocumented(schemas: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Every key of the schemas that has no description, as ``kind: Object.key``.

    Parameters
    ----------
    schemas : mapping
        Kind -> JSON Schema (as :func:`hshc.model.kinds.schema_texts` writes them).

    Returns
    -------
    list of str
        Empty when every key of every object is described.
    """
    bad = []
    for kind, schema in schemas.items():
        for name, obj in _objects(schema):
            for key, prop in obj.get("properties", {}).items():
                if not _description(schema, prop):
                    where = key if obj is schema else f"{name}.{key}"
                    bad.append(f"{kind}: {where}")
    return bad


# ------------------------------------------------------------------ examples
def _branches(node: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    return list(node.get("anyOf", node.get("oneOf", [node])))


def _fits(schema: Mapping[str, Any], node: Mapping[str, Any], value: Any) -> bool:
    """Whether ``value`` could be of the (resolved) schema ``node``."""
    name = _ref_name(node)
    if name is not None:
        node = _defs(schema).get(name, {})
    if "const" in node:
        return bool(node["const"] == value)
    t = node.get("type")
    if isinstance(value, dict):
        props = node.get("properties")
        if props is None:
            return t == "object"
        if not set(value) <= set(props):
            return False
        return all("const" not in props[k] or props[k]["const"] == v for k, v in value.items())
    if isinstance(value, list):
        return t == "array"
    if isinstance(value, bool):
        return t == "boolean"
    if isinstance(value, int | float):
        return t in ("number", "integer")
    if isinstance(value, str):
        return t == "string"
    return value is None and t == "null"


def _walk(
    schema: Mapping[str, Any],
    node: Mapping[str, Any],
    owner: str,
    value: Any,
    out: dict[tuple[str, str], Any],
) -> None:
    name = _ref_name(node)
    if name is not None:
        owner, node = name, _defs(schema).get(name, {})
    if "anyOf" in node or "oneOf" in node:
        for b in _branches(node):
            if _fits(schema, b, value):
                _walk(schema, b, owner, value, out)
                return
        return
    if isinstance(value, list) and "items" in node:
        for v in value:
            _walk(schema, node["items"], owner, v, out)
    elif isinstance(value, dict) and "properties" in node:
        for k, v in value.items():
            if k in node["properties"]:
                out.setdefault((owner, k), v)
                _walk(schema, node["properties"][k], owner, v, out)
    elif isinstance(value, dict):
        sub = node.get("additionalProperties")
        if not isinstance(sub, dict):
            sub = next(iter(node.get("patternProperties", {}).values()), None)
        if isinstance(sub, dict):
            for v in value.values():
                _walk(schema, sub, owner, v, out)


def collect_examples(
    schema: Mapping[str, Any], documents: Iterable[tuple[str, Any]]
) -> dict[tuple[str, str], tuple[Any, str]]:
    """The first value each key of ``schema`` has in ``documents``.

    Parameters
    ----------
    schema : mapping
        One kind's JSON Schema.
    documents : iterable of (str, object)
        (file name, parsed YAML) of files of that kind, in the order to look.

    Returns
    -------
    dict
        (object name, key) -> (value, file name); the file's own keys are under the
        schema's ``title``.
    """
    found: dict[tuple[str, str], tuple[Any, str]] = {}
    for fname, data in documents:
        seen: dict[tuple[str, str], Any] = {}
        _walk_root(schema, data, seen)
        for k, v in seen.items():
            found.setdefault(k, (v, fname))
    return found


def _walk_root(schema: Mapping[str, Any], data: Any, out: dict[tuple[str, str], Any]) -> None:
    title = schema.get("title", "file")
    if isinstance(data, dict):
        for k, v in data.items():
            if k in schema.get("properties", {}):
                out.setdefault((title, k), v)
                _walk(schema, schema["properties"][k], title, v, out)


# ------------------------------------------------------------------ rendering
def _type(schema: Mapping[str, Any], node: Mapping[str, Any]) -> str:
    name = _ref_name(node)
    if name is not None:
        target = _defs(schema).get(name, {})
        if "properties" in target:
            return f"[{name}](#{name.lower()})"
        return _type(schema, target)
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    if "enum" in node:
        return "one of " + ", ".join(f"`{v}`" for v in node["enum"])
    if "anyOf" in node or "oneOf" in node:
        parts = [_type(schema, b) for b in _branches(node) if b.get("type") != "null"]
        s = " or ".join(dict.fromkeys(parts))
        return s + (" or null" if any(b.get("type") == "null" for b in _branches(node)) else "")
    t = node.get("type")
    if t == "array":
        s = f"list of {_type(schema, node.get('items', {}))}"
        if "minItems" in node and node.get("minItems") == node.get("maxItems"):
            s += f" ({node['minItems']} items)"
        elif "minItems" in node:
            s += f" (at least {node['minItems']})"
        return s
    if t == "object":
        sub = node.get("additionalProperties")
        pats = node.get("patternProperties", {})
        if pats:
            (pat, sub), *_ = pats.items()
            return f"map {PATTERNS.get(pat, 'name')} → {_type(schema, sub)}"
        if isinstance(sub, dict):
            return f"map name → {_type(schema, sub)}"
        return "mapping"
    if t == "string" and "pattern" in node:
        return f"string ({PATTERNS.get(node['pattern'], 'pattern `' + node['pattern'] + '`')})"
    if isinstance(t, str):
        return t + _bounds(node)
    return "any"


def _bounds(node: Mapping[str, Any]) -> str:
    b = []
    for key, op in (
        ("minimum", "≥"),
        ("exclusiveMinimum", ">"),
        ("maximum", "≤"),
        ("exclusiveMaximum", "<"),
    ):
        if key in node:
            b.append(f"{op} {node[key]}")
    return f" ({', '.join(b)})" if b else ""


#: Characters that make a YAML string need quotes (in a flow mapping).
_QUOTED = ":#{}[],&*!|>'\"%@`"


def _yaml(value: Any, limit: int = 70) -> str:
    """One-line YAML flow text of ``value``, shortened to about ``limit`` characters."""
    if isinstance(value, str):
        plain = (
            value and value.strip() == value and not any(c in value for c in ":#{}[],&*!|>'\"%@`")
        )
        s = value if plain and value not in ("true", "false", "null") else json.dumps(value)
    elif isinstance(value, bool) or value is None:
        s = json.dumps(value)
    elif isinstance(value, int | float):
        s = repr(value)
    elif isinstance(value, list):
        s = "[" + ", ".join(_yaml(v, limit) for v in value) + "]"
    elif isinstance(value, dict):
        s = "{" + ", ".join(f"{k}: {_yaml(v, limit)}" for k, v in value.items()) + "}"
    else:
        s = str(value)
    return s if len(s) <= limit else s[: limit - 4].rstrip() + " ..."


def _placeholder(schema: Mapping[str, Any], node: Mapping[str, Any], key: str) -> Any:
    """An example value built from the type, for a key no file uses."""
    name = _ref_name(node)
    if name is not None:
        node = _defs(schema).get(name, {})
    if "const" in node:
        return node["const"]
    if "enum" in node:
        return node["enum"][0]
    if "anyOf" in node or "oneOf" in node:
        b = [x for x in _branches(node) if x.get("type") != "null"]
        return _placeholder(schema, b[0], key) if b else None
    t = node.get("type")
    if "default" in node and node["default"] not in (None, [], {}, ""):
        return node["default"]
    if t == "boolean":
        return True
    if t in ("integer", "number"):
        lo = node.get("minimum", node.get("exclusiveMinimum", 0))
        v = lo + 1 if "exclusiveMinimum" in node or lo == 0 else lo
        return int(v) if t == "integer" else float(v)
    if t == "string":
        return key if "pattern" in node else "..."
    if t == "array":
        return [_placeholder(schema, node.get("items", {}), key)] * max(1, node.get("minItems", 1))
    if "properties" in node:
        req = node.get("required", list(node["properties"])[:1])
        return {k: _placeholder(schema, node["properties"][k], k) for k in req}
    return {}


def _cell(s: str) -> str:
    return " ".join(s.split()).replace("|", "\\|")


def _default(obj: Mapping[str, Any], key: str, prop: Mapping[str, Any]) -> str:
    if key in obj.get("required", []):
        return "required"
    if "default" in prop:
        return f"`{_yaml(prop['default'], 40)}`"
    return "optional"


def kind_page(
    kind: str,
    schema: Mapping[str, Any],
    documents: Iterable[tuple[str, Any]],
    example_file: str | None = None,
) -> str:
    """The reference page of one file kind.

    Parameters
    ----------
    kind : str
        The ``kind:`` value.
    schema : mapping
        Its JSON Schema.
    documents : iterable of (str, object)
        (file name, parsed YAML) of files of that kind, where the examples are taken.
    example_file : str, optional
        A complete file of that kind to point the reader to.

    Returns
    -------
    str
        Markdown: a section per object, a table with key, type, default, meaning, example.

    Raises
    ------
    UndocumentedKey
        A key of the schema has no description.
    """
    bad = undocumented({kind: schema})
    if bad:
        raise UndocumentedKey("keys without a description: " + ", ".join(bad))
    examples = collect_examples(schema, documents)
    lines = [
        f"# `kind: {kind}`",
        "",
        "<!-- generated by `hshc schema --reference docs/reference` from the JSON Schema "
        f"schemas/{kind}.schema.json; do not edit -->",
        "",
        _cell(schema.get("description", ORDER.get(kind, ""))),
        "",
    ]
    if example_file:
        lines += [f"A complete example: `{example_file}`.", ""]
    lines += [
        "Keys marked *required* must be given; the others take the default shown "
        "(*optional*: empty, or the defaults of the object's own keys).  An "
        "example in *italics* is built from the type (no file of the repository uses the "
        "key); the others are quoted from the file named in the last column.",
        "",
    ]
    for name, obj in _objects(schema):
        lines += [f"## {name}", ""]
        if obj is not schema and obj.get("description"):
            lines += [_cell(obj["description"]), ""]
        lines += ["| key | type | default | meaning | example |", "|---|---|---|---|---|"]
        for key, prop in obj["properties"].items():
            if (name, key) in examples:
                value, fname = examples[(name, key)]
                ex = f"`{key}: {_yaml(value)}` ({fname})"
            else:
                ex = f"*`{key}: {_yaml(_placeholder(schema, prop, key))}`*"
            lines.append(
                "| "
                + " | ".join(
                    _cell(x)
                    for x in (
                        f"`{key}`",
                        _type(schema, prop),
                        _default(obj, key, prop),
                        _description(schema, prop),
                        ex,
                    )
                )
                + " |"
            )
        lines.append("")
    return "\n".join(lines)


def sources_page(sources: Mapping[str, Iterable[str]], effects: Iterable[str]) -> str:
    """The page of the simulator's sources: which body kind provides which quantity.

    Parameters
    ----------
    sources : mapping
        Body kind -> the sources it provides (``hshc.sim.robots.signals.SOURCES``).
    effects : iterable of str
        The values an event's ``effect`` may take.

    Returns
    -------
    str
        Markdown: one row per source, one column per body kind.
    """
    kinds = list(sources)
    every = sorted({s for v in sources.values() for s in v})
    lines = [
        "# Sources: what the simulator measures",
        "",
        "<!-- generated by `hshc schema --reference docs/reference` from "
        "hshc/sim/robots/signals.py SOURCES; do not edit -->",
        "",
        "A variable's or signal's `source:` (kind `hybrid_automaton`) names the quantity "
        "the simulator writes into it on every tick.  A scenario gives each instance a body "
        "(`quadrotor`, `unicycle`, `static`; a fault subplant is `attached` to its host), and "
        "`hshc validate` rejects a source that body does not provide.  See "
        "[the model language](../model-language.md#run-time-keys) for the other run-time "
        "keys.",
        "",
        "| source | " + " | ".join(f"`{k}`" for k in kinds) + " |",
        "|---|" + "---|" * len(kinds),
    ]
    for s in every:
        marks = " | ".join("✓" if s in sources[k] else "" for k in kinds)
        lines.append(f"| `{s}` | {marks} |")
    lines += [
        "",
        "An event's `effect:` is one of: " + ", ".join(f"`{e}`" for e in effects) + ".",
        "",
    ]
    return "\n".join(lines)


def controllers_page(
    controllers: Mapping[str, Mapping[str, Any]],
    terms: Mapping[str, str],
    bodies: Mapping[str, str],
) -> str:
    """The page of the controllers a mode's ``flow`` may name, their terms and parameters.

    Parameters
    ----------
    controllers : mapping
        Name -> ``{body, terms, params, description}`` (``hshc.control.CONTROLLERS``).
    terms : mapping
        Control term -> what it is (``hshc.control.registry.TERMS``).
    bodies : mapping
        Body kind -> what it is (``hshc.control.registry.BODIES``).

    Returns
    -------
    str
        Markdown.
    """
    lines = [
        "# Controllers and control terms",
        "",
        "<!-- generated by `hshc schema --reference docs/reference` from "
        "hshc/control/registry.py; do not edit -->",
        "",
        "A mode's `flow: {controller, terms, params}` (kind `hybrid_automaton`) names one "
        "of these controllers; `terms` (and an event's `control`) name the terms of the "
        "virtual-point law d' = u^u + u^f + u^o it runs; `params` give the parameters "
        "(numbers or expressions over the model's parameters): every parameter listed "
        "for the controller must be given (`hshc validate` names the missing ones), and "
        "the gains must be positive.  The scenario's body of the instance must be the "
        "controller's body.",
        "",
        "## Bodies",
        "",
        "| body | what it is |",
        "|---|---|",
        *(f"| `{b}` | {_cell(t)} |" for b, t in bodies.items()),
        "",
        "## Control terms",
        "",
        "| term | what it is |",
        "|---|---|",
        *(f"| `{t}` | {_cell(d)} |" for t, d in terms.items()),
        "",
        "## Controllers",
        "",
        "| controller | body | terms | params | what it does |",
        "|---|---|---|---|---|",
    ]
    for name, c in controllers.items():
        ts = ", ".join(f"`{t}`" for t in sorted(c["terms"])) or "none"
        ps = ", ".join(f"`{p}`" for p in c["params"]) or "none"
        lines.append(f"| `{name}` | `{c['body']}` | {ts} | {ps} | {_cell(c['description'])} |")
    return "\n".join(lines) + "\n"


def reference_pages(
    schemas: Mapping[str, Mapping[str, Any]],
    documents: Mapping[str, list[tuple[str, Any]]],
    sources: Mapping[str, Iterable[str]] | None = None,
    effects: Iterable[str] = (),
    controllers: str | None = None,
) -> dict[str, str]:
    """Every page of ``docs/reference``: an index, one page per kind, the sources.

    Parameters
    ----------
    schemas : mapping
        Kind -> JSON Schema.
    documents : mapping
        Kind -> (file name, parsed YAML) of the repository's files of that kind.
    sources : mapping, optional
        Body kind -> sources (the sources page is written when given).
    effects : iterable of str
        The values of an event's ``effect``.
    controllers : str, optional
        The controllers page (:func:`controllers_page`), written when given.

    Returns
    -------
    dict
        File name -> Markdown text.
    """
    kinds = [k for k in ORDER if k in schemas] + sorted(set(schemas) - set(ORDER))
    pages = {}
    index = [
        "# Language reference",
        "",
        "<!-- generated by `hshc schema --reference docs/reference`; do not edit -->",
        "",
        "Every key of every file kind, generated from the JSON Schemas in `schemas/` "
        "(`hshc schema`): its type, default, meaning and an example.  The guide to the "
        "language is [the model language](../model-language.md).",
        "",
        "| kind | what it is |",
        "|---|---|",
    ]
    for k in kinds:
        docs = documents.get(k, [])
        pages[f"{k}.md"] = kind_page(k, schemas[k], docs, docs[0][0] if docs else None)
        index.append(f"| [`{k}`]({k}.md) | {ORDER.get(k, '')} |")
    if sources is not None:
        pages["sources.md"] = sources_page(sources, effects)
        index.append("| [sources](sources.md) | what the simulator measures, per body kind |")
    if controllers is not None:
        pages["controllers.md"] = controllers
        index.append("| [controllers](controllers.md) | what a mode's `flow` may name |")
    pages["index.md"] = "\n".join(index) + "\n"
    return pages


def read_documents(root: Path, folders: Iterable[str]) -> dict[str, list[tuple[str, Any]]]:
    """Kind -> (path relative to ``root``, parsed YAML) of the YAML files in ``folders``.

    Parameters
    ----------
    root : Path
        The repository.
    folders : iterable of str
        Folders of ``root`` to read, in order (a folder's own files before its
        sub-folders', each sorted by name).
    """
    import yaml

    out: dict[str, list[tuple[str, Any]]] = {}
    for folder in folders:
        for p in sorted((root / folder).rglob("*.yaml"), key=lambda p: (len(p.parts), p)):
            try:
                data = yaml.safe_load(p.read_text(encoding="utf-8"))
            except yaml.YAMLError:
                continue
            if isinstance(data, dict) and isinstance(data.get("kind"), str):
                out.setdefault(data["kind"], []).append((p.relative_to(root).as_posix(), data))
    return out
