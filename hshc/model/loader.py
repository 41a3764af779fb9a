"""Loading model files: read safely, validate, check, and build the model objects.

:func:`load_model` dispatches on the file's ``kind``; :func:`load_automaton` gives the
:class:`~hshc.des.Automaton` of a plant or spec file; :func:`validate_path` checks a
file or a whole folder and returns every diagnostic instead of raising.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import MappingProxyType

from hshc.des import Automaton

from .checks import check_automaton, check_hybrid, check_policies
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
from .yamlio import YamlDocument, read_yaml

__all__ = ["load_model", "load_automaton", "validate_path", "parse_model", "display_path"]


def display_path(path: str | Path) -> str:
    """The path as shown in diagnostics: normalised, relative paths kept relative."""
    return os.path.normpath(str(path))


def _kind(doc: YamlDocument, out: Collector) -> str | None:
    data = doc.data
    if not isinstance(data, dict):
        what = "a list" if isinstance(data, list) else f"{type(data).__name__} {excerpt(data)}"
        out.add(doc.positions.value(()), f"the file must be a mapping with a 'kind' key, "
                f"got {what}")
        return None
    kinds = ", ".join(FILE_MODELS)
    if "kind" not in data:
        out.add(doc.positions.value(()), f"missing required key 'kind' (one of {kinds})")
        return None
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in FILE_MODELS:
        hint = did_you_mean(kind, FILE_MODELS) if isinstance(kind, str) else ""
        out.add(doc.positions.value(("kind",)), f"unknown kind {excerpt(kind)}{hint} "
                f"(expected one of {kinds})")
        return None
    return kind


def _hybrid(doc: YamlDocument, file: HybridAutomatonFile, out: Collector) -> HybridAutomatonModel:
    compiled = check_hybrid(file, doc.positions, out)
    flows = {
        s.name: Flow(s.flow.controller, MappingProxyType(compiled.flow_params.get(s.name, {})),
                     tuple(s.flow.terms))
        for s in file.states if s.flow is not None
    }
    return HybridAutomatonModel(
        doc.path, file, doc.positions,
        parameters=MappingProxyType({k: p.value for k, p in file.parameters.items()}),
        invariants=MappingProxyType(compiled.invariants),
        guards=MappingProxyType(compiled.guards),
        resets=MappingProxyType({k: MappingProxyType(v) for k, v in compiled.resets.items()}),
        flows=MappingProxyType(flows),
        requests=tuple(Request(*r) for r in compiled.requests),
    )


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
        return AutomatonModel(doc.path, file, pos)
    if isinstance(file, HybridAutomatonFile):
        return _hybrid(doc, file, out)
    if isinstance(file, SpecificationFile):
        check_automaton(file, pos, out)
        return SpecificationModel(doc.path, file, pos)
    if isinstance(file, PoliciesFile):
        check_policies(file, pos, out)
        return PoliciesModel(doc.path, file, pos)
    assert isinstance(file, SystemFile)
    return SystemModel(doc.path, file, pos)


def load_model(path: str | Path) -> Model:
    """Load, validate and check one model file of any kind.

    Parameters
    ----------
    path : str or Path
        A YAML model file.

    Returns
    -------
    AutomatonModel, HybridAutomatonModel, SpecificationModel, PoliciesModel or SystemModel
        Chosen by the file's ``kind``.

    Raises
    ------
    ModelError
        With every problem of the file, each as ``path:line:column: message``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "m.yaml"
    >>> _ = p.write_text('''
    ... kind: automaton
    ... name: M
    ... events: [{name: start, controllable: true}, {name: finish, controllable: false}]
    ... states: [{name: idle, initial: true, marked: true}, {name: busy}]
    ... transitions:
    ...   - {from: idle, event: start, to: busy}
    ...   - {from: busy, event: finsh, to: idle}
    ... ''')
    >>> load_model(p)
    Traceback (most recent call last):
    ...
    hshc.model.errors.ModelError: ...m.yaml:8:25: transition uses unknown event 'finsh' ...
    """
    out = Collector(display_path(path))
    model = parse_model(path, out)
    out.raise_if_any()
    assert model is not None  # no diagnostics means the model was built
    return model


def load_automaton(path: str | Path) -> Automaton:
    """The :class:`~hshc.des.Automaton` of an automaton, hybrid automaton or spec file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    Automaton
        Named like the model; for a spec, events as written and uncontrollable unless
        the file says ``controllable: true``.

    Raises
    ------
    ModelError
        The file has problems, or is a ``policies`` or ``system`` file.
    """
    model = load_model(path)
    if not isinstance(model, AutomatonModel | SpecificationModel):
        raise ModelError([Diagnostic(display_path(path), 1, 1, f"a {model.kind!r} file has no "
                                     "automaton; expected an automaton, hybrid_automaton or "
                                     "specification file")])
    return model.to_automaton()


def _yaml_files(folder: Path) -> list[Path]:
    files = []
    for root, dirs, names in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        files += [Path(root) / n for n in sorted(names) if n.endswith((".yaml", ".yml"))]
    return files


def validate_path(path: str | Path) -> list[Diagnostic]:
    """Check a model file, or every ``*.yaml``/``*.yml`` file under a folder.

    System files are expanded too (with their default parameters), so bindings between
    specs and plants are checked.  Hidden folders (``.git``) are skipped.

    Parameters
    ----------
    path : str or Path
        File or folder.

    Returns
    -------
    list of Diagnostic
        Every problem found, sorted by file and position; empty when all is well.
    """
    from .system import build_system

    p = Path(path)
    files = _yaml_files(p) if p.is_dir() else [p]
    found: set[Diagnostic] = set()
    for f in files:
        out = Collector(display_path(f))
        model = parse_model(f, out)
        found.update(out.diagnostics)
        if isinstance(model, SystemModel) and not out.diagnostics:
            try:
                build_system(model)
            except ModelError as e:
                found.update(e.diagnostics)
    return sorted(found)
