"""The file schema: pydantic models of what users write in each kind of model file.

One model per file kind (:class:`AutomatonFile`, :class:`HybridAutomatonFile`,
:class:`SpecificationFile`, :class:`PoliciesFile`, :class:`SystemFile`), strict
(``extra="forbid"``, no type coercion) and with a ``description`` on every field, which
also documents the JSON Schemas editors use (:func:`json_schemas`).  These models only
check shape and types; cross-reference rules (unknown states, nondeterminism, ...) are
checked afterwards by :mod:`hshc.model.checks`, which has the positions to report them.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, field_validator

__all__ = [
    "IDENT",
    "EVENT",
    "EventDecl",
    "StateDecl",
    "TransitionDecl",
    "DataVarDecl",
    "DataTransitionDecl",
    "DataStateDecl",
    "AutomatonFile",
    "VariableDecl",
    "ParameterDecl",
    "SignalDecl",
    "FlowDecl",
    "HybridStateDecl",
    "HybridEventDecl",
    "RequestDecl",
    "HybridTransitionDecl",
    "HybridAutomatonFile",
    "SpecEventDecl",
    "SpecificationFile",
    "PolicyDecl",
    "PoliciesFile",
    "InstanceDecl",
    "SpecBinding",
    "SynthesisDecl",
    "SystemFile",
    "FILE_MODELS",
    "json_schemas",
    "schema_text",
]

#: Pattern of every name: states, events, variables, parameters, instances, ids.
IDENT = r"^[A-Za-z_][A-Za-z0-9_]*$"
#: Pattern of an event name: an identifier, or dot-qualified identifiers (``m1.start``),
#: as in supervisors over team events; in a specification ``role.event``.
EVENT = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$"
SPEC_EVENT = EVENT
#: Pattern of a name template: an identifier that may contain ``{i}`` or ``{instance}``.
TEMPLATE = r"^([A-Za-z0-9_]|\{i\}|\{instance\})+$"

Ident = Annotated[str, StringConstraints(pattern=IDENT)]
Text = Annotated[str, Field(description="Free text.")]
#: A quantity the simulator provides: ``group.name`` or ``clock``.
Source = Annotated[str, StringConstraints(pattern=r"^(clock|[a-z_]+\.[a-z_]+)$")]


class _Strict(BaseModel):
    # NaN and infinities are no value a model can mean (scenarios reject them too)
    model_config = ConfigDict(
        extra="forbid", strict=True, frozen=True, populate_by_name=True, allow_inf_nan=False
    )


class _FileBase(_Strict):
    name: Ident = Field(description="Name of the model (an identifier), used in reports.")
    description: str = Field("", description="What this model describes.")


# --------------------------------------------------------------------- automaton
class EventDecl(_Strict):
    """One event of a plant."""

    name: Annotated[str, StringConstraints(pattern=EVENT)] = Field(
        description="Event name: an identifier, or qualified like 'm1.start'."
    )
    controllable: bool = Field(description="Whether a supervisor may disable the event.")
    observable: bool = Field(True, description="Whether a supervisor sees the event.")
    label: str | None = Field(None, description="Symbol used in the paper or drawings, e.g. 'α5'.")
    description: str = Field("", description="What the event means.")


class StateDecl(_Strict):
    """One state of an automaton."""

    name: Ident = Field(description="State name (an identifier).")
    initial: bool = Field(False, description="The initial state; exactly one state has it.")
    marked: bool = Field(False, description="A marked (desired, task-complete) state.")
    description: str = Field("", description="What the state means.")


class TransitionDecl(_Strict):
    """One transition ``from --event--> to``."""

    source: str = Field(alias="from", description="Source state name.")
    event: str = Field(description="Event name.")
    target: str = Field(alias="to", description="Target state name.")
    description: str = Field("", description="Notes on this transition.")


class DataVarDecl(_Strict):
    """A bounded discrete variable of a plant or specification (``vars:``)."""

    type: Literal["int", "bool"] = Field(description="Value type: int (bounded) or bool.")
    range: list[int | Ident] | None = Field(
        None,
        min_length=2,
        max_length=2,
        description="int only: [low, high], inclusive; each bound an integer or the name of "
        "a system parameter (e.g. [0, n_ugv]).",
    )
    init: int | bool | None = Field(
        None, description="Initial value (default: the low bound, or false)."
    )
    description: str = Field("", description="What the variable counts or records.")


class DataStateDecl(StateDecl):
    """A location of a plant or specification; with variables its marking may be an
    expression over them (the pairs where it holds are marked)."""

    marked: bool | str = Field(  # type: ignore[assignment]
        False,
        description="A marked location (true), or a boolean expression over the variables: "
        "the location is marked where it holds.",
    )


class DataTransitionDecl(TransitionDecl):
    """A transition of a plant or specification, optionally guarded and updating
    variables; several transitions may leave a state on one event when their guards
    exclude each other."""

    guard: str | bool | None = Field(
        None,
        description="Boolean expression over the variables (and system parameters): the "
        "transition exists only where it holds.",
    )
    updates: dict[Ident, int | bool | str] = Field(
        default_factory=dict,
        description="Variable -> new value (a constant or an expression over the values "
        "before the transition); unmentioned variables keep their value.",
    )


class AutomatonFile(_FileBase):
    """A discrete plant: a deterministic finite automaton (``kind: automaton``)."""

    kind: Literal["automaton"] = Field(description="File kind.")
    vars: dict[Ident, DataVarDecl] = Field(
        default_factory=dict,
        description="Bounded int and bool variables; a state is a location and a valuation.",
    )
    events: list[EventDecl] = Field(description="The alphabet with event attributes.")
    states: list[DataStateDecl] = Field(description="The states; one is initial.")
    transitions: list[DataTransitionDecl] = Field(
        default_factory=list, description="The transitions; deterministic."
    )


# --------------------------------------------------------------------- hybrid automaton
class VariableDecl(_Strict):
    """A continuous state variable."""

    name: Ident = Field(description="Variable name (an identifier).")
    unit: str = Field("", description="Physical unit, e.g. 'm/s' (free text).")
    initial: float = Field(0.0, allow_inf_nan=False, description="Initial value.")
    source: Source | None = Field(
        None,
        description="What the simulator measures for it, e.g. 'body.z' or 'vp.vx'; "
        "'clock' for a clock (d/dt = 1, set by resets). Without a source the simulator "
        "does not provide the variable.",
    )
    description: str = Field("", description="What the variable is.")


class ParameterDecl(_Strict):
    """A named constant; in files either a bare number or this mapping."""

    value: float = Field(description="The constant's value.")
    unit: str = Field("", description="Physical unit (free text).")
    description: str = Field("", description="What the constant means.")
    min: float | None = Field(
        None, description="Smallest admissible value (checked by validate, also for overrides)."
    )
    max: float | None = Field(
        None, description="Largest admissible value (checked by validate, also for overrides)."
    )


class SignalDecl(_Strict):
    """A sensor value the robot provides at run time (read by expressions)."""

    name: Ident = Field(description="Signal name (an identifier).")
    type: Literal["real", "bool"] = Field("real", description="Value type: real or bool.")
    unit: str = Field("", description="Physical unit (free text).")
    source: Source | None = Field(
        None,
        description="Which quantity of the world or of the robot's sensors it is, "
        "e.g. 'lidar.min_range', 'mission.loaded', 'network.connected'.",
    )
    description: str = Field("", description="What the signal measures.")


class FlowDecl(_Strict):
    """The continuous dynamics of a mode: a named controller, the control terms it runs on
    entering the mode, and its parameters."""

    controller: Ident = Field(description="Name of the continuous controller (hshc.control).")
    terms: list[Ident] = Field(
        default_factory=list,
        description="Control terms active when the mode is entered (e.g. u_obstacle); an "
        "executed event with 'control' replaces them.",
    )
    params: dict[Ident, float | bool | str] = Field(
        default_factory=dict,
        description="Controller parameters: numbers, booleans or expression strings.",
    )


class HybridStateDecl(StateDecl):
    """A mode of a hybrid automaton."""

    flow: FlowDecl | None = Field(None, description="Continuous dynamics in this mode.")
    invariant: str | bool | None = Field(
        None, description="Boolean expression that holds while in this mode (or true/false)."
    )


class HybridEventDecl(EventDecl):
    """An event of a hybrid plant, with what executing it does at run time."""

    control: list[Ident] | None = Field(
        None,
        description="Controllable events only: the control terms the robot runs "
        "after this event (Sec. 4.2: controllable events are control inputs); replaces the "
        "active terms. Omitted: the event leaves them (or the new mode's entry terms).",
    )
    effect: (
        Literal[
            "mission.receive", "mission.start", "mission.finish", "mission.clear", "route.replan"
        ]
        | None
    ) = Field(
        None,
        description="Step of the robot's mission life cycle this event performs "
        "(offered -> received -> active -> finished -> cleared), or 'route.replan': the "
        "robot (or the robot a subplant is attached to) plans a detour on the map it holds.",
    )
    priority: int = Field(
        0,
        description="Uncontrollable events: when several guards of one robot hold on the "
        "same tick, the lowest priority is served first (ties: file order).",
    )


class RequestDecl(_Strict):
    """One rule of the robot's event generator (Sec. 5.3): ask for a controllable event."""

    event: str = Field(description="A controllable event of this model.")
    when: str | bool = Field(
        True,
        description="Boolean expression over this robot's own variables, signals and "
        "parameters; the event is requested while it holds.",
    )
    modes: list[str] | None = Field(
        None, alias="in", description="Only in these modes (default: every mode)."
    )
    priority: int = Field(
        0,
        description="Executive choice among requested and enabled events: lowest first "
        "(ties: file order).",
    )
    description: str = Field("", description="Why the robot asks for it.")


class HybridTransitionDecl(TransitionDecl):
    """A discrete jump of a hybrid automaton."""

    guard: str | bool | None = Field(
        None, description="Boolean expression enabling the jump (or true/false)."
    )
    reset: dict[Ident, float | str] = Field(
        default_factory=dict, description="Variable -> new value (number or expression)."
    )


class HybridAutomatonFile(_FileBase):
    """A hybrid plant (``kind: hybrid_automaton``); its discrete part is an automaton."""

    kind: Literal["hybrid_automaton"] = Field(description="File kind.")
    variables: list[VariableDecl] = Field(default_factory=list, description="Continuous state.")
    parameters: dict[Ident, ParameterDecl] = Field(
        default_factory=dict,
        description="Named constants: name -> number or {value, unit, description}.",
    )
    signals: list[SignalDecl] = Field(
        default_factory=list, description="Sensor values expressions may read."
    )
    events: list[HybridEventDecl] = Field(description="The alphabet with event attributes.")
    states: list[HybridStateDecl] = Field(description="The modes; one is initial.")
    transitions: list[HybridTransitionDecl] = Field(
        default_factory=list, description="The discrete jumps; deterministic."
    )
    generator: list[RequestDecl] = Field(
        default_factory=list,
        description="The event generator: which controllable events the robot requests, "
        "when, and with which priority. Whether it may is the supervisors' decision.",
    )

    @field_validator(
        "parameters", mode="before", json_schema_input_type=dict[Ident, float | ParameterDecl]
    )
    @classmethod
    def _bare_numbers(cls, v: Any) -> Any:
        if isinstance(v, dict):
            return {
                k: {"value": x} if isinstance(x, int | float) and not isinstance(x, bool) else x
                for k, x in v.items()
            }
        return v


# --------------------------------------------------------------------- specification
class SpecEventDecl(_Strict):
    """An event a specification refers to; in files either a bare name or this mapping."""

    name: Annotated[str, StringConstraints(pattern=SPEC_EVENT)] = Field(
        description="'event' or 'role.event'."
    )
    controllable: bool | None = Field(
        None, description="Only for standalone use; in a system the plants decide."
    )
    observable: bool | None = Field(None, description="Only for standalone use.")
    description: str = Field("", description="Notes.")


class SpecificationFile(_FileBase):
    """A specification over plant events (``kind: specification``)."""

    kind: Literal["specification"] = Field(description="File kind.")
    policies: list[Ident] = Field(
        default_factory=list, description="Ids of the policies this spec implements."
    )
    vars: dict[Ident, DataVarDecl] = Field(
        default_factory=dict,
        description="Bounded int and bool variables, e.g. a counter of the instances that "
        "finished; updates may happen on any event, controllable or not.",
    )
    events: list[SpecEventDecl] = Field(
        description="The spec's alphabet: 'event' / 'role.event' or mappings."
    )
    states: list[DataStateDecl] = Field(description="The states; one is initial.")
    transitions: list[DataTransitionDecl] = Field(
        default_factory=list, description="The transitions; deterministic."
    )

    @field_validator(
        "events",
        mode="before",
        json_schema_input_type=list[
            Annotated[str, StringConstraints(pattern=SPEC_EVENT)] | SpecEventDecl
        ],
    )
    @classmethod
    def _bare_names(cls, v: Any) -> Any:
        if isinstance(v, list):
            return [{"name": x} if isinstance(x, str) else x for x in v]
        return v


# --------------------------------------------------------------------- policies
class PolicyDecl(_Strict):
    """One textual policy."""

    id: Ident = Field(description="Policy id, e.g. POL1.")
    title: str = Field("", description="Short title.")
    text: str = Field(description="The policy in words.")


class PoliciesFile(_FileBase):
    """The policies specifications implement (``kind: policies``)."""

    kind: Literal["policies"] = Field(description="File kind.")
    policies: list[PolicyDecl] = Field(description="The policies.")


# --------------------------------------------------------------------- system
class InstanceDecl(_Strict):
    """A plant instance (or a counted family of instances) of a model file."""

    name: Annotated[str, StringConstraints(pattern=TEMPLATE)] = Field(
        description="Instance name; with 'count' it must contain '{i}' (1..count)."
    )
    model: str = Field(description="Path of an automaton or hybrid_automaton file.")
    count: int | Ident | None = Field(
        None, description="Number of instances: an integer or a system parameter name."
    )
    group: Ident | None = Field(
        None, description="Group name of a counted family (default: name without '{i}')."
    )
    parameters: dict[Ident, float] = Field(
        default_factory=dict, description="Overrides of the hybrid model's parameters."
    )


class SpecBinding(_Strict):
    """A specification used in the system and how its roles bind to instances."""

    name: Annotated[str, StringConstraints(pattern=TEMPLATE)] = Field(
        description="Spec name in reports, e.g. H_A1 (with for_each: may use {i}, {instance})."
    )
    file: str = Field(description="Path of the specification file.")
    bind: dict[Ident, Annotated[str, StringConstraints(pattern=TEMPLATE)] | list[Ident]] = Field(
        default_factory=dict,
        description="Role -> instance, list of instances, group name, or 'all'; with "
        "for_each, an instance name may use {i} and {instance} of the copy (e.g. "
        "ugvr: '{instance}_route' pairs each UGV with its own subplant).",
    )
    for_each: Ident | None = Field(
        None, description="Replicate the spec once per instance of this group (or role)."
    )


class SynthesisDecl(_Strict):
    """How supervisors are computed."""

    mode: Literal["modular", "monolithic"] = Field(
        "modular", description="modular: one supervisor per spec; monolithic: one overall."
    )


class ObservationDecl(_Strict):
    """Which other robots' events one robot (or every member of a group) hears, and over
    which link.  A robot always observes its own events; a robot the system's
    ``observation`` does not name hears what its local controllers need, over the radio."""

    robot: Annotated[str, StringConstraints(pattern=IDENT)] = Field(
        description="The hearing robot: an instance, a group (each member), or 'all'."
    )
    hears: list[Annotated[str, StringConstraints(pattern=EVENT)]] = Field(
        min_length=1,
        description="Team events it receives: 'instance.event', 'group.event' (each "
        "member's), or a shared event.",
    )
    link: Literal["radio", "direct"] = Field(
        "radio",
        description="radio: over the connectivity graph C, with comm.latency and "
        "comm.packet_loss; direct: a wired or on-board link, delivered in the tick.",
    )


class SystemFile(_FileBase):
    """A team of plants with its specifications (``kind: system``)."""

    kind: Literal["system"] = Field(description="File kind.")
    parameters: dict[Ident, bool | int | float] = Field(
        default_factory=dict, description="Team parameters, e.g. n_ugv; overridable."
    )
    policies: str | None = Field(None, description="Path of the policies file.")
    instances: list[InstanceDecl] = Field(description="The plant instances.")
    shared_events: list[Ident] = Field(
        default_factory=list, description="Event names synchronised across instances."
    )
    specifications: list[SpecBinding] = Field(
        default_factory=list, description="The specifications and their bindings."
    )
    synthesis: SynthesisDecl = Field(
        default=SynthesisDecl(mode="modular"), description="Synthesis settings."
    )
    observation: list[ObservationDecl] = Field(
        default_factory=list,
        description="Per robot, the other robots' events it hears and their link "
        "(distributed execution, --localize); default: what its local controllers need.",
    )


#: File model by ``kind``.
FILE_MODELS: dict[str, type[_FileBase]] = {
    "automaton": AutomatonFile,
    "hybrid_automaton": HybridAutomatonFile,
    "specification": SpecificationFile,
    "policies": PoliciesFile,
    "system": SystemFile,
}


def json_schemas() -> dict[str, dict[str, Any]]:
    """The JSON Schema of every file kind, for editors and documentation.

    Returns
    -------
    dict
        ``kind -> schema`` (JSON Schema draft 2020-12), deterministic.

    Examples
    --------
    >>> s = json_schemas()
    >>> sorted(s)
    ['automaton', 'hybrid_automaton', 'policies', 'specification', 'system']
    >>> s["automaton"]["properties"]["kind"]["const"]
    'automaton'
    """
    out: dict[str, dict[str, Any]] = {}
    for kind, model in FILE_MODELS.items():
        schema = model.model_json_schema(by_alias=True)
        out[kind] = {"$schema": "https://json-schema.org/draft/2020-12/schema", **schema}
    return out


def schema_text(kind: str) -> str:
    """The JSON Schema of ``kind`` as the text written to ``schemas/<kind>.schema.json``.

    Parameters
    ----------
    kind : str
    """
    return json.dumps(json_schemas()[kind], indent=2, ensure_ascii=False) + "\n"
