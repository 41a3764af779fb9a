"""YAML model files: the file language, safe loading, precise errors, the team builder.

Users write plants (``automaton``, ``hybrid_automaton``), specifications, policies and
teams (``system``) in YAML; this package reads them safely (:mod:`.yamlio`), validates
them against strict pydantic schemas (:mod:`.schema`), runs one check per semantic rule
(:mod:`.checks`), compiles guard/invariant/reset expressions into a safe tree
(:mod:`.expr`) and builds :class:`hshc.des.Automaton` objects.  Every problem of a file
is reported at once in a :class:`ModelError` as ``path:line:column: message``.
The file language is documented in ``docs/model-language.md``.
"""

from .errors import Diagnostic, ModelError
from .expr import EvaluationError, Expression, ExpressionError, parse_expression
from .loader import load_automaton, load_model, validate_path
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
from .schema import json_schemas, schema_text
from .system import Spec, System, load_system

__all__ = [
    "Diagnostic",
    "ModelError",
    "Expression",
    "ExpressionError",
    "EvaluationError",
    "parse_expression",
    "load_model",
    "load_automaton",
    "load_system",
    "validate_path",
    "json_schemas",
    "schema_text",
    "write_schemas",
    "Model",
    "AutomatonModel",
    "HybridAutomatonModel",
    "Flow",
    "Request",
    "SpecificationModel",
    "PoliciesModel",
    "SystemModel",
    "System",
    "Spec",
]


def write_schemas(folder: str = "schemas") -> list[str]:
    """Write ``<folder>/<kind>.schema.json`` for every file kind; returns the paths written.

    Parameters
    ----------
    folder : str
        Target folder (created if missing).
    """
    from pathlib import Path

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for kind in json_schemas():
        p = out / f"{kind}.schema.json"
        p.write_text(schema_text(kind), encoding="utf-8")
        written.append(str(p))
    return written
