"""Parsing one model file: read safely, validate the schema, run the file's checks and
build its model object.  Imported by :mod:`hshc.model.loader` and
:mod:`hshc.model.system` alike, so neither imports the other (issue 14: the two had
been kept apart by imports inside functions).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from types import MappingProxyType
from typing import Any

from .checks import check_automaton, check_hybrid, check_policies
from .data import DataCompiled, check_data
from .errors import Collector, Diagnostic, ModelError, did_you_mean, excerpt
from .models import (
    AutomatonModel,
    Flow,
    HybridAutomatonModel,
    Model,
    PoliciesModel,
    Request,
    SpecificationModel,
    SystemModel,
    expand_model,
)
from .schema import (
    FILE_MODELS,
    AutomatonFile,
    HybridAutomatonFile,
    PoliciesFile,
    SpecificationFile,
    SystemFile,
)
from .validation import validate_document
from .yamlio import Positions, YamlDocument, read_yaml

__all__ = ["parse_model", "display_path", "parse_kind_file"]


def display_path(path: str | Path) -> str:
    """The path as shown in diagnostics: normalised, relative paths kept relative.

    Parameters
    ----------
    path : str | Path
        The file.
    """
    return os.path.normpath(str(path))


def _kind(doc: YamlDocument, out: Collector) -> str | None:
    data = doc.data
    if not isinstance(data, dict):
        what = "a list" if isinstance(data, list) else f"{type(data).__name__} {excerpt(data)}"
        out.add(
            doc.positions.value(()), f"the file must be a mapping with a 'kind' key, got {what}"
        )
        return None
    kinds = ", ".join(FILE_MODELS)
    if "kind" not in data:
        out.add(doc.positions.value(()), f"missing required key 'kind' (one of {kinds})")
        return None
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in FILE_MODELS:
        hint = did_you_mean(kind, FILE_MODELS) if isinstance(kind, str) else ""
        out.add(
            doc.positions.value(("kind",)),
            f"unknown kind {excerpt(kind)}{hint} (expected one of {kinds})",
        )
        return None
    return kind


def _hybrid(doc: YamlDocument, file: HybridAutomatonFile, out: Collector) -> HybridAutomatonModel:
    compiled = check_hybrid(file, doc.positions, out)
    flows = {
        s.name: Flow(
            s.flow.controller,
            MappingProxyType(compiled.flow_params.get(s.name, {})),
            tuple(s.flow.terms),
        )
        for s in file.states
        if s.flow is not None
    }
    return HybridAutomatonModel(
        doc.path,
        file,
        doc.positions,
        parameters=MappingProxyType({k: p.value for k, p in file.parameters.items()}),
        invariants=MappingProxyType(compiled.invariants),
        guards=MappingProxyType(compiled.guards),
        resets=MappingProxyType({k: MappingProxyType(v) for k, v in compiled.resets.items()}),
        flows=MappingProxyType(flows),
        requests=tuple(Request(*r) for r in compiled.requests),
    )


#: Largest location x valuation domain a file is expanded for at validate time (to find
#: overflows there); larger ones (a written-back supervisor of a big team) are checked
#: when a system or a command expands them.
VALIDATE_EXPANSION = 100_000


def _domain(file: AutomatonFile | SpecificationFile) -> float:
    """Size of the location x valuation domain, inf when a bound is a parameter."""
    n = float(max(len(file.states), 1))
    for v in file.vars.values():
        if v.type == "bool":
            n *= 2
            continue
        r = v.range or []
        if len(r) != 2 or not all(isinstance(b, int) for b in r):
            return float("inf")
        n *= max(int(r[1]) - int(r[0]) + 1, 1)
    return n


def _data(
    file: AutomatonFile | SpecificationFile, pos: Positions, out: Collector
) -> DataCompiled | None:
    """The checked variables, guards and updates of a file that has any."""
    if (
        not file.vars
        and not any(t.guard is not None or t.updates for t in file.transitions)
        and not any(isinstance(st.marked, str) for st in file.states)
    ):
        return None
    data = check_data(file, pos, out)
    if not out.diagnostics and _domain(file) <= VALIDATE_EXPANSION:
        try:  # bounds known: expand now, so overflows are found at validate time
            expand_model(file, data, pos, out, {})
        except ModelError:
            pass  # reported in ``out``
    return data


def parse_model(path: str | Path, out: Collector) -> Model | None:
    """Load one model file, adding every problem to ``out`` instead of raising.

    Parameters
    ----------
    path : str or Path
        The file.
    out : Collector
        Receives the diagnostics (its ``path`` is used in them).

    Returns
    -------
    Model or None
        ``None`` when the file could not be read or validated; a model may be returned
        even when ``out`` holds diagnostics, so check ``out`` before trusting it.
    """
    doc = read_yaml(path, out)
    if doc is None:
        return None
    kind = _kind(doc, out)
    if kind is None:
        return None
    file = validate_document(doc, FILE_MODELS[kind], out)
    if file is None:
        return None
    pos = doc.positions
    if isinstance(file, AutomatonFile):
        check_automaton(file, pos, out)
        return AutomatonModel(doc.path, file, pos, data=_data(file, pos, out))
    if isinstance(file, HybridAutomatonFile):
        return _hybrid(doc, file, out)
    if isinstance(file, SpecificationFile):
        check_automaton(file, pos, out)
        return SpecificationModel(doc.path, file, pos, data=_data(file, pos, out))
    if isinstance(file, PoliciesFile):
        check_policies(file, pos, out)
        return PoliciesModel(doc.path, file, pos)
    assert isinstance(file, SystemFile)
    return SystemModel(doc.path, file, pos)


def parse_kind_file(
    path: str | Path, kind: str, schema: type, out: Collector, hint: str | Callable[[str], str] = ""
) -> tuple[Any, YamlDocument]:
    """Read a ``kind: KIND`` file of another layer (a scenario, a campaign) and validate
    it against ``schema``: the same safe reader and located diagnostics as model files.
    (:func:`hshc.model.kinds.read_kind_file` calls it with the registered schema.)

    Parameters
    ----------
    path : str or Path
        The file.
    kind : str
        The kind it must be.
    schema : type
        Its pydantic schema.
    out : Collector
        Receives the diagnostics.
    hint : str or callable
        Said after a wrong ``kind:`` (a callable gets the kind found).

    Returns
    -------
    (validated file, document)
        The document keeps the positions for the caller's own checks.

    Raises
    ------
    ModelError
        The file does not read, names another kind, or fails the schema (every problem).
    """
    path = Path(path)
    doc = read_yaml(path, out)
    if doc is None:
        out.raise_if_any()
        raise ModelError([Diagnostic(display_path(path), 1, 1, f"cannot read the {kind}")])
    data = doc.data
    if isinstance(data, dict) and data.get("kind") not in (None, kind):
        found = data.get("kind")
        why = hint(str(found)) if callable(hint) else hint
        out.add(doc.positions.value(("kind",)), f"kind {found!r}: expected {kind!r}{why}")
        out.raise_if_any()
    f = validate_document(doc, schema, out)
    if f is None:
        out.raise_if_any()
        raise ModelError([Diagnostic(display_path(path), 1, 1, f"invalid {kind}")])
    return f, doc
