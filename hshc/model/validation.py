"""Turn pydantic validation errors into positioned, readable diagnostics.

Pydantic reports an error at a ``loc`` such as ``('transitions', 3, 'from')``; the
:class:`~hshc.model.yamlio.Positions` of the document say where that is in the file.
Union branches add extra ``loc`` parts (``'int'``, ``'str'``) that are not in the data;
they are dropped, and the several errors one bad value raises in a union are merged into
one ``expected A or B`` message.
"""

from __future__ import annotations

import copy
import types
import typing
from typing import Any, TypeVar, Union

from pydantic import BaseModel, ValidationError

from .errors import Collector, did_you_mean, excerpt
from .schema import EVENT, IDENT, TEMPLATE
from .yamlio import YamlDocument

__all__ = ["validate_document", "label"]

M = TypeVar("M", bound=BaseModel)

_EXPECTED = {
    "bool_type": "a boolean (true or false)",
    "bool_parsing": "a boolean (true or false)",
    "float_type": "a number",
    "float_parsing": "a number",
    "finite_number": "a finite number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "list_type": "a list",
    "dict_type": "a mapping",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
}
_PATTERN_HINT = {
    IDENT: "a name (letters, digits and '_', not starting with a digit)",
    EVENT: "an event name ('event', 'role.event'; letters, digits, '_' and dots)",
    TEMPLATE: "a name (letters, digits, '_'; '{i}' and '{instance}' allowed)",
}


def label(path: tuple[str | int, ...]) -> str:
    """A readable path such as ``transitions[3].from``.

    Parameters
    ----------
    path : tuple[str | int, ...]
        The file.

    Examples
    --------
    >>> label(("transitions", 3, "from"))
    'transitions[3].from'
    >>> label(())
    'the file'
    """
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "the file"


def _show(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _resolve(
    data: Any, loc: tuple[Any, ...]
) -> tuple[tuple[str | int, ...], tuple[Any, ...], tuple[str | int, ...]]:
    """Split ``loc`` into the part that exists in ``data`` and the rest.

    Also returns the anchor: the path of the value where a union branch tag was
    skipped (errors of one union share it), else the path itself.
    """
    path: list[str | int] = []
    anchor: tuple[str | int, ...] | None = None
    cur = data
    for i, el in enumerate(loc):
        if isinstance(cur, dict) and isinstance(el, str) and el in cur:
            cur = cur[el]
        elif isinstance(cur, list) and isinstance(el, int) and 0 <= el < len(cur):
            cur = cur[el]
        elif isinstance(el, str) and (
            isinstance(cur, list) or (i + 1 < len(loc) and not isinstance(cur, dict))
        ):
            anchor = tuple(path) if anchor is None else anchor  # a union branch tag
            continue
        else:
            return tuple(path), tuple(loc[i:]), tuple(path) if anchor is None else anchor
        path.append(el)
    return tuple(path), (), tuple(path) if anchor is None else anchor


def _unwrap(t: Any) -> Any:
    while typing.get_origin(t) is typing.Annotated:
        t = typing.get_args(t)[0]
    return t


def _step(t: Any, el: Any) -> Any:
    t = _unwrap(t)
    if isinstance(t, type) and issubclass(t, BaseModel):
        for name, f in t.model_fields.items():
            if el in (name, f.alias):
                return f.annotation
        return None
    origin = typing.get_origin(t)
    if origin in (Union, types.UnionType):
        members = [_unwrap(a) for a in typing.get_args(t)]
        for m in members:
            if isinstance(m, type) and issubclass(m, BaseModel) and _step(m, el) is not None:
                return _step(m, el)
        for m in members:
            if typing.get_origin(m) in (list, dict):
                return _step(m, el)
        return None
    if origin is list:
        return typing.get_args(t)[0]
    if origin is dict:
        return typing.get_args(t)[1]
    return None


def _keys_at(model: type[BaseModel], path: tuple[Any, ...]) -> list[str]:
    t: Any = model
    for el in path:
        t = _step(t, el)
        if t is None:
            return []
    t = _unwrap(t)
    if typing.get_origin(t) in (Union, types.UnionType):
        t = next(
            (
                m
                for m in map(_unwrap, typing.get_args(t))
                if isinstance(m, type) and issubclass(m, BaseModel)
            ),
            None,
        )
    if isinstance(t, type) and issubclass(t, BaseModel):
        return [f.alias or n for n, f in t.model_fields.items()]
    return []


def _expected(err: dict[str, Any]) -> str:
    kind = err["type"]
    if kind == "literal_error":
        return "one of " + err["ctx"]["expected"]
    if kind == "string_pattern_mismatch":
        return _PATTERN_HINT.get(err["ctx"]["pattern"], f"text matching {err['ctx']['pattern']}")
    return _EXPECTED.get(kind, err["msg"][0].lower() + err["msg"][1:])


def _one_of(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def _report(
    group: list[dict[str, Any]], doc: YamlDocument, model: type[BaseModel], out: Collector
) -> None:
    err = group[0]
    path, rest, _ = _resolve(doc.data, tuple(err["loc"]))
    pos = doc.positions
    kind = err["type"]
    if kind == "extra_forbidden":
        key = str(path[-1])
        allowed = _keys_at(model, path[:-1])
        out.add(pos.key(path), f"unknown key {excerpt(key)}{did_you_mean(key, allowed)}")
    elif kind == "missing" and len(rest) == 1:
        where = "" if not path else f"{label(path)}: "
        out.add(pos.value(path), f"{where}missing required key {rest[0]!r}")
    elif rest and rest[-1] == "[key]":
        out.add(
            pos.key(path),
            f"{label(path[:-1])}: key {excerpt(str(path[-1]))} is not {_expected(err)}",
        )
    else:
        wants = _one_of(list(dict.fromkeys(_expected(e) for e in group)))
        # an empty value (`states:`) has no position of its own: point at its key
        at = pos.key(path) if err["input"] is None else pos.value(path)
        out.add(at, f"{label(path)}: expected {wants}, got {_show(err['input'])}")


def validate_document(doc: YamlDocument, model: type[M], out: Collector) -> M | None:
    """Validate ``doc.data`` against ``model``; errors go to ``out`` with their positions.

    Parameters
    ----------
    doc : YamlDocument
        Data and positions of one file.
    model : type of pydantic.BaseModel
        The file model (see :data:`hshc.model.schema.FILE_MODELS`).
    out : Collector
        Receives one diagnostic per problem.

    Returns
    -------
    model instance or None
        ``None`` when the data does not validate.  When the only problems are unknown
        keys, the data validated without them, so that semantic checks can still report
        the file's other problems (the unknown keys are already in ``out``).
    """
    try:
        return model.model_validate(doc.data)
    except ValidationError as exc:
        errors: list[Any] = list(exc.errors(include_url=False))
    groups: dict[tuple[Any, ...], list[tuple[int, dict[str, Any]]]] = {}
    for err in errors:
        path, rest, anchor = _resolve(doc.data, tuple(err["loc"]))
        # the errors one bad value raises in several union branches share an anchor
        key = (anchor, err["type"] == "missing" and rest, err["type"] == "extra_forbidden")
        groups.setdefault(key, []).append((len(path), err))
    for group in groups.values():
        deepest = max(n for n, _ in group)
        by_path: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
        for n, err in group:
            if n == deepest:
                by_path.setdefault(_resolve(doc.data, tuple(err["loc"]))[0], []).append(err)
        for errs in by_path.values():
            _report(errs, doc, model, out)
    if all(e["type"] == "extra_forbidden" for e in errors):
        return _without_unknown_keys(doc, model, errors)
    return None


def _without_unknown_keys(
    doc: YamlDocument, model: type[M], errors: list[dict[str, Any]]
) -> M | None:
    """The file validated with its unknown keys dropped, so later checks still run."""
    data = copy.deepcopy(doc.data)
    for err in errors:
        path, _, _ = _resolve(doc.data, tuple(err["loc"]))
        parent = data
        for el in path[:-1]:
            parent = parent[el]
        if isinstance(parent, dict):
            parent.pop(path[-1], None)
    try:
        return model.model_validate(data)
    except ValidationError:
        return None
