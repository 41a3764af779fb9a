"""The JSON Schema of ``synthesis.json`` (both forms of ``hshc synth``).

``hshc schema`` writes it as ``schemas/synthesis.schema.json``; the tests validate the
documents of the team form and of the quick form against it.
"""

from __future__ import annotations

import json
from typing import Any

__all__ = ["synthesis_schema", "synthesis_schema_text"]

_SIZE: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["name", "states", "transitions"],
    "properties": {
        "name": {"type": "string"},
        "states": {"type": "integer", "minimum": 0},
        "transitions": {"type": "integer", "minimum": 0},
    },
}

_WITNESS = {
    "description": "Shortest string after which the plant can execute an uncontrollable "
    "event the specification forbids (null when controllable as given).",
    "oneOf": [
        {"type": "null"},
        {
            "type": "object",
            "additionalProperties": False,
            "required": ["string", "event", "state"],
            "properties": {
                "string": {"type": "array", "items": {"type": "string"}},
                "event": {"type": "string"},
                "state": {"type": "string", "description": "Product state reached."},
            },
        },
    ],
}


_NAMES: dict[str, Any] = {"type": "array", "items": {"type": "string"}}

_LOCALIZATION: dict[str, Any] = {
    "type": "object",
    "description": "Only with 'hshc synth --localize': every supervisor's local "
    "controllers (one per robot of its local plant; Cai & Wonham 2010, TCT localize) "
    "and, per robot, the other robots' events it must hear.",
    "additionalProperties": False,
    "required": ["supervisors", "robots", "observation"],
    "properties": {
        "supervisors": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["supervisor", "plant", "control_equivalent", "skipped", "local"],
                "properties": {
                    "supervisor": {"type": "string"},
                    "plant": {"type": "string"},
                    "control_equivalent": {
                        "type": ["boolean", "null"],
                        "description": "The plant under the local controllers has the "
                        "supervisor's closed and marked language (null: skipped).",
                    },
                    "skipped": {"type": ["string", "null"], "description": "Why not localized."},
                    "local": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "additionalProperties": False,
                            "required": [
                                "robot",
                                "name",
                                "states",
                                "transitions",
                                "controls",
                                "must_hear",
                            ],
                            "properties": {
                                "robot": {"type": "string"},
                                "name": {"type": "string", "description": "File stem in local/."},
                                "states": {"type": "integer", "minimum": 0},
                                "transitions": {"type": "integer", "minimum": 0},
                                "controls": _NAMES,
                                "must_hear": _NAMES,
                            },
                        },
                    },
                },
            },
        },
        "robots": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["robot", "hears"],
                "properties": {
                    "robot": {"type": "string"},
                    "hears": {
                        "type": "object",
                        "description": "Other robot -> its events this robot's local "
                        "controllers change state on.",
                        "additionalProperties": _NAMES,
                    },
                },
            },
        },
        "observation": {
            "type": "array",
            "description": "Per robot, what it receives (the system's 'observation', else "
            "what it needs over the radio) against what its local controllers need.",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": [
                    "robot",
                    "declared",
                    "hears",
                    "missing",
                    "unobservable",
                    "unused",
                    "ok",
                ],
                "properties": {
                    "robot": {"type": "string"},
                    "declared": {"type": "boolean"},
                    "hears": {
                        "type": "object",
                        "description": "Team event -> link (radio, direct).",
                        "additionalProperties": {"enum": ["radio", "direct"]},
                    },
                    "missing": _NAMES,
                    "unobservable": _NAMES,
                    "unused": _NAMES,
                    "ok": {"type": "boolean"},
                },
            },
        },
    },
}


def synthesis_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the ``synthesis.json`` document.

    Examples
    --------
    >>> s = synthesis_schema()
    >>> s["required"][:3]
    ['form', 'system', 'mode']
    """
    spec = {
        "type": "object",
        "additionalProperties": False,
        "required": [
            "name",
            "local_plant",
            "controllable_as_given",
            "nonblocking_as_given",
            "witness",
            "used",
            "supervisor",
        ],
        "properties": {
            "name": {"type": "string", "description": "Specification as named in the input."},
            "local_plant": {
                "type": "array",
                "items": {"type": "string"},
                "description": "Components the specification is checked on.",
            },
            "controllable_as_given": {"type": "boolean"},
            "nonblocking_as_given": {"type": "boolean"},
            "witness": _WITNESS,
            "used": {
                "enum": ["direct", "supcon"],
                "description": "direct: the specification itself is the supervisor.",
            },
            "method": {
                "type": "string",
                "description": "How this specification's checks were decided "
                "(explicit product, symmetry reduction, ...).",
            },
            "supervisor": _SIZE,
        },
    }
    supervisor = {
        "type": "object",
        "additionalProperties": False,
        "required": [
            "name",
            "states",
            "transitions",
            "quotient",
            "empty",
            "control_states",
            "reduced",
        ],
        "properties": {
            **_SIZE["properties"],
            "states": {
                "type": "integer",
                "minimum": 0,
                "description": "States of the supervisor for the team (also when it was "
                "computed on a symmetry quotient).",
            },
            "transitions": {
                "type": "integer",
                "minimum": 0,
                "description": "Transitions for the team (as 'states').",
            },
            "quotient": {
                "oneOf": [
                    {"type": "null"},
                    {
                        "type": "object",
                        "additionalProperties": False,
                        "required": ["states", "transitions"],
                        "properties": {
                            "states": {"type": "integer", "minimum": 0},
                            "transitions": {"type": "integer", "minimum": 0},
                        },
                    },
                ],
                "description": "Sizes of the automaton computed and written (S_X.*) when "
                "it ranges over a symmetry quotient (orbits of the team's states); null "
                "when it is the team's own automaton. control_states counts its states.",
            },
            "empty": {
                "type": "boolean",
                "description": "No controllable, nonblocking behaviour exists.",
            },
            "control_states": {
                "type": "integer",
                "minimum": 0,
                "description": "States that disable a controllable event.",
            },
            "reduced": {
                "oneOf": [{"type": "null"}, _SIZE],
                "description": "The reduced supervisor (S_X.reduced.* files).",
            },
        },
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "synthesis.schema.json",
        "title": "hshc synth summary (synthesis.json)",
        "description": "What 'hshc synth' found, the same shape for the team form "
        "(a system file) and the quick form (--plant/--spec).",
        "type": "object",
        "additionalProperties": False,
        "required": [
            "form",
            "system",
            "mode",
            "components",
            "plant",
            "specs",
            "supervisors",
            "method",
            "conflict_witness",
            "checks",
            "nonconflicting",
            "modular_equals_centralized",
            "warnings",
        ],
        "properties": {
            "form": {"enum": ["team", "quick"]},
            "system": {"type": "string"},
            "mode": {"enum": ["modular", "monolithic"]},
            "components": {
                "type": "array",
                "items": {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["name", "states", "transitions", "events"],
                    "properties": {
                        **_SIZE["properties"],
                        "events": {"type": "integer", "minimum": 0},
                    },
                },
            },
            "plant": {
                "description": "The composed plant.",
                "oneOf": [
                    {"type": "null"},
                    {
                        "type": "object",
                        "additionalProperties": False,
                        "required": ["states", "transitions"],
                        "properties": {
                            "states": {"type": "integer", "minimum": 0},
                            "transitions": {"type": "integer", "minimum": 0},
                        },
                    },
                ],
            },
            "specs": {"type": "array", "items": spec},
            "supervisors": {"type": "array", "items": supervisor},
            "nonconflicting": {
                "type": "boolean",
                "description": "The supervised plant is nonblocking.",
            },
            "modular_equals_centralized": {
                "type": ["boolean", "null"],
                "description": "null in monolithic mode.",
            },
            "warnings": {
                "type": "array",
                "items": {"type": "string"},
                "description": "Bad verdicts; 'hshc synth --strict' exits 1.",
            },
            "method": {
                "type": "string",
                "description": "Modular mode: how the products "
                "were explored (explicit product or symmetry reduction).",
            },
            "conflict_witness": {
                "oneOf": [{"type": "null"}, {"type": "array", "items": {"type": "string"}}],
                "description": "Conflicting supervisors: a shortest event "
                "string after which no marked state can be reached.",
            },
            "checks": {
                "type": "array",
                "description": "Modular mode: every check of "
                "Algorithm 1 and the method (or theorem) that decided it.",
                "items": {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["check", "subject", "holds", "method"],
                    "properties": {
                        "check": {"type": "string"},
                        "subject": {"type": "string"},
                        "holds": {"type": ["boolean", "null"]},
                        "method": {"type": "string"},
                        "witness": {"type": "array", "items": {"type": "string"}},
                    },
                },
            },
            "localization": _LOCALIZATION,
        },
    }


def synthesis_schema_text() -> str:
    """The schema as written to ``schemas/synthesis.schema.json``."""
    return json.dumps(synthesis_schema(), indent=2, ensure_ascii=False) + "\n"
