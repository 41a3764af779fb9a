"""The registry of file kinds: every file hshc reads, its schema, its checks, its loader.

One table, :data:`FILE_KINDS`, that every command asks: ``hshc validate`` (check any
file), ``synth`` / ``diagram`` / ``simulate`` / ``campaign`` (through the loaders named
here) and ``hshc schema`` (the JSON Schemas).  A YAML file says its kind in its
``kind:`` key; the files of other tools are known by their suffix (``.gen``, ``.ads``,
``.des``).

The model files' kinds are registered here.  Kinds of upper layers are registered by
the layers that own them, with :func:`register`, when they are imported (``scenario``
by :mod:`hshc.sim.scenario`, ``campaign`` by :mod:`hshc.campaign`, the automaton files
of other tools by :mod:`hshc.synthesis.io`), so this module names no upper layer, not
even by string (docs/engine.md, "Layers"); the command line imports every owner before
it asks the table.  To add a kind: write its pydantic schema, its loader (raising
:class:`~hshc.model.ModelError` with every problem) and register one :class:`FileKind`.
"""

from __future__ import annotations

import importlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from hshc.errors import HshcError

from .errors import Collector, ModelError
from .loader import validate_path
from .parse import display_path, parse_kind_file
from .yamlio import read_yaml

__all__ = [
    "FILE_KINDS",
    "SUFFIXES",
    "FileKind",
    "register",
    "suffixes",
    "expect_kind",
    "kind_of",
    "read_kind_file",
    "schema_texts",
    "validate_file",
]


def _resolve(ref: Any) -> Any:
    """``'module:attribute'`` -> the attribute (the module is imported now); an object
    is itself (a kind registered by its owner gives its loader and schema directly)."""
    if not isinstance(ref, str):
        return ref
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class FileKind:
    """One kind of input file.

    Attributes
    ----------
    name : str
        The ``kind:`` value (YAML) or the suffix without its dot (``gen``).
    loader : str or callable
        ``function(path)`` (or ``'module:function'`` of this layer) reads, validates and
        checks the file and raises an :class:`~hshc.errors.HshcError` with every problem.
    read_by : str
        The commands that read such a file (for messages).
    schema : type, str or None
        The kind's strict pydantic schema (or ``'module:Class'``; ``None`` for the files
        of other tools).
    checks : callable, str or None
        ``function(path) -> list of Diagnostic`` when validation
        checks more than the loader does (a system file expands its team); else the
        loader is the check.
    suffix : str or None
        For the files of other tools, the suffix that names the kind.
    by_alias : bool
        Whether the JSON Schema uses the fields' aliases (the model files' ``from``).
    """

    name: str
    loader: Any
    read_by: str
    schema: Any = None
    checks: Any = None
    suffix: str | None = None
    by_alias: bool = False

    def load(self, path: str | Path) -> Any:
        """Read a file of this kind with its loader.

        Parameters
        ----------
        path : str or Path
            The file.
        """
        return _resolve(self.loader)(path)

    def schema_class(self) -> type[BaseModel]:
        """The pydantic class that validates files of this kind."""
        if self.schema is None:
            raise ValueError(f"files of kind {self.name!r} have no hshc schema")
        return _resolve(self.schema)

    def validate(self, path: str | Path) -> list[Any]:
        """Every problem of a file of this kind (empty when it is fine).

        Parameters
        ----------
        path : str or Path
            The file.

        Returns
        -------
        list
            :class:`~hshc.model.Diagnostic` objects, or one message string for the
            readers of other tools' formats.
        """
        if self.checks is not None:
            return list(_resolve(self.checks)(path))
        try:
            self.load(path)
        except ModelError as e:
            return list(e.diagnostics)
        except HshcError as e:
            return [str(e)]
        return []

    def schema_text(self) -> str | None:
        """The kind's JSON Schema as written to ``schemas/<kind>.schema.json``."""
        if self.schema is None:
            return None
        doc = {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            **self.schema_class().model_json_schema(by_alias=self.by_alias),
        }
        return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def _model_kind(name: str, cls: str, read_by: str) -> FileKind:
    return FileKind(
        name,
        "hshc.model.loader:load_model",
        read_by,
        schema=f"hshc.model.schema:{cls}",
        checks="hshc.model.loader:validate_path",
        by_alias=True,
    )


#: Every kind of file hshc reads, by name.
FILE_KINDS: dict[str, FileKind] = {
    k.name: k
    for k in (
        _model_kind("automaton", "AutomatonFile", "hshc synth --plant, hshc diagram, systems"),
        _model_kind("hybrid_automaton", "HybridAutomatonFile", "systems, hshc diagram"),
        _model_kind("specification", "SpecificationFile", "hshc synth --spec, systems"),
        _model_kind("policies", "PoliciesFile", "systems"),
        _model_kind("system", "SystemFile", "hshc synth, hshc review, scenarios"),
    )
}


def register(kind: FileKind) -> FileKind:
    """Add ``kind`` to :data:`FILE_KINDS` (its owner's layer calls this on import).

    Parameters
    ----------
    kind : FileKind

    Returns
    -------
    FileKind
        ``kind``, so an owner can keep it.
    """
    FILE_KINDS[kind.name] = kind
    return kind


#: Suffixes of the YAML files ``hshc validate`` looks at in a folder.
SUFFIXES: tuple[str, ...] = (".yaml", ".yml")


def suffixes() -> tuple[str, ...]:
    """Suffixes of the files ``hshc validate`` looks at in a folder: YAML, and those of
    every registered kind of another tool's files."""
    return (*SUFFIXES, *(k.suffix for k in FILE_KINDS.values() if k.suffix))


def kind_of(path: str | Path) -> FileKind | None:
    """The kind of a file: by suffix for other tools' formats, else its ``kind:`` key.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    FileKind or None
        None when the file does not read as YAML or names no registered kind (the
        model loader then reports why, with the file's position).
    """
    p = Path(path)
    for k in FILE_KINDS.values():
        if k.suffix is not None and p.suffix.lower() == k.suffix:
            return k
    doc = read_yaml(p, Collector(display_path(p)))
    data = None if doc is None else doc.data
    name = data.get("kind") if isinstance(data, dict) else None
    return FILE_KINDS.get(name) if isinstance(name, str) else None


def validate_file(path: str | Path) -> list[Any]:
    """Every problem of one file of any kind (``hshc validate``).

    Parameters
    ----------
    path : str or Path
        A YAML file of any registered kind, or a ``.gen`` / ``.ads`` / ``.des`` file.

    Returns
    -------
    list
        Diagnostics (``path:line:column: message``); empty when the file is fine.
    """
    kind = kind_of(path)
    if kind is None:  # unreadable, or an unknown kind: the model parser says where
        return list(validate_path(path))
    return kind.validate(path)


def expect_kind(path: str | Path, expected: str) -> None:
    """Refuse a file of another registered kind before a command reads it as ``expected``.

    Parameters
    ----------
    path : str or Path
        The file.
    expected : str
        The kind the command reads.

    Raises
    ------
    ModelError
        At the file's ``kind:`` key, saying which commands read the kind it has.  Files
        that do not read, or name no registered kind, pass: the loader reports them.
    """
    p = Path(path)
    out = Collector(display_path(p))
    doc = read_yaml(p, out)  # a file that does not read is the loader's to report
    data = None if doc is None else doc.data
    found = data.get("kind") if isinstance(data, dict) else None
    if doc is None or not isinstance(found, str) or found == expected or found not in FILE_KINDS:
        return
    out.add(
        doc.positions.value(("kind",)),
        f"kind {found!r}: expected {expected!r}{_read_by_hint(found)}",
    )
    out.raise_if_any()


def schema_texts() -> dict[str, str]:
    """``<kind>.schema.json`` -> text, for every kind that has a JSON Schema."""
    out = {}
    for k in FILE_KINDS.values():
        text = k.schema_text()
        if text is not None:
            out[f"{k.name}.schema.json"] = text
    return out


def read_kind_file(
    path: str | Path, kind: str, out: Collector, hint: str | None = None
) -> tuple[Any, Any]:
    """Read and validate a ``kind: KIND`` file against its registered schema.

    The same safe reader and located diagnostics as model files; the loaders of the
    upper layers' kinds (scenario, campaign) start with it.

    Parameters
    ----------
    path : str or Path
        The file.
    kind : str
        Its expected kind (a key of :data:`FILE_KINDS`).
    out : Collector
        Receives the diagnostics.
    hint : str, optional
        Said after a wrong ``kind:``; by default which commands read the kind found.

    Returns
    -------
    (validated file, document)
        The document keeps the positions for the caller's own checks.

    Raises
    ------
    ModelError
        The file does not read, names another kind, or fails the schema.
    """
    return parse_kind_file(
        path,
        kind,
        FILE_KINDS[kind].schema_class(),
        out,
        hint if hint is not None else _read_by_hint,
    )


def _read_by_hint(found: str) -> str:
    other = FILE_KINDS.get(found)
    return f" ({found} files are read by {other.read_by})" if other else ""
