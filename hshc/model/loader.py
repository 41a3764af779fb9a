"""Loading model files: read safely, validate, check, and build the model objects.

:func:`load_model` dispatches on the file's ``kind``; :func:`load_automaton` gives the
:class:`~hshc.des.Automaton` of a plant or spec file; :func:`validate_path` checks a
file or a whole folder and returns every diagnostic instead of raising.
"""

from __future__ import annotations

import os
from pathlib import Path

from hshc.des import Automaton

from .errors import Collector, Diagnostic, ModelError
from .models import (
    AutomatonModel,
    Model,
    SpecificationModel,
    SystemModel,
)
from .parse import display_path, parse_model
from .system import build_system

__all__ = ["load_model", "load_automaton", "validate_path", "parse_model", "display_path"]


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
        raise ModelError(
            [
                Diagnostic(
                    display_path(path),
                    1,
                    1,
                    f"a {model.kind!r} file has no "
                    "automaton; expected an automaton, hybrid_automaton or "
                    "specification file",
                )
            ]
        )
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
