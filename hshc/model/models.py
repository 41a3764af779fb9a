"""The loaded models: frozen objects built from validated files, one class per kind.

Each wraps the validated file (``.file``, a pydantic object from
:mod:`hshc.model.schema`) with the path it came from, and offers what algorithms need:
:meth:`AutomatonModel.to_automaton` gives the :class:`hshc.des.Automaton`;
:class:`HybridAutomatonModel` adds the checked expressions of its invariants, guards,
resets and flows.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

from hshc.des import Automaton

from .data import DataCompiled, DataLayout, expand
from .errors import Collector
from .expr import Expression, Value
from .schema import (
    AutomatonFile,
    HybridAutomatonFile,
    PoliciesFile,
    SignalDecl,
    SpecificationFile,
    SystemFile,
    VariableDecl,
)
from .yamlio import Positions

__all__ = [
    "Model",
    "AutomatonModel",
    "HybridAutomatonModel",
    "Flow",
    "Request",
    "SpecificationModel",
    "PoliciesModel",
    "SystemModel",
    "expand_model",
]


def expand_model(
    doc: Any,
    data: DataCompiled,
    pos: Positions,
    out: Collector,
    params: Mapping[str, Any],
    name: str | None = None,
    rename: Mapping[str, Sequence[str]] | None = None,
    attrs: tuple[Sequence[str], Sequence[str]] | None = None,
) -> tuple[Automaton, DataLayout]:
    """Expand a plant or spec file with variables (:func:`hshc.model.data.expand`).

    Parameters
    ----------
    doc : AutomatonFile or SpecificationFile
    data : DataCompiled
    pos : Positions
    out : Collector
    params : Mapping[str, Any]
        System parameters its bounds may name.
    name : str, optional
        Of the result (the file's name by default).
    rename : mapping, optional
        Event as written -> events it stands for (a bound spec: team events).
    attrs : (controllable, observable), optional
        Event attributes (default: as the file declares them).
    """
    rename = rename or {e.name: [e.name] for e in doc.events}
    events = list(dict.fromkeys(g for e in doc.events for g in rename.get(e.name, [])))
    if attrs is None:
        attrs = (
            [e.name for e in doc.events if e.controllable],
            [e.name for e in doc.events if e.observable is not False],
        )
    trans = [
        (t.source, g, t.target, i)
        for i, t in enumerate(doc.transitions)
        for g in rename.get(t.event, [])
    ]
    return expand(name or doc.name, doc, data, trans, events, attrs[0], attrs[1], params, pos, out)


def _automaton(name: str, doc: Any, controllable: list[str], observable: list[str]) -> Automaton:
    if not doc.states:  # ``states: []``: the empty automaton (no supervisor exists)
        events = [e.name for e in doc.events]
        return Automaton.empty(
            name, events, [e in controllable for e in events], [e in observable for e in events]
        )
    initial = next(s.name for s in doc.states if s.initial)
    return Automaton.from_lists(
        name,
        states=[s.name for s in doc.states],
        events=[e.name for e in doc.events],
        transitions=[(t.source, t.event, t.target) for t in doc.transitions],
        initial=initial,
        marked=[s.name for s in doc.states if s.marked],
        controllable=controllable,
        observable=observable,
    )


@dataclass(frozen=True)
class Model:
    """Base of every loaded model: the validated file and where it came from.

    Attributes
    ----------
    path : Path
        The file.
    file : pydantic model
        The validated file content (the same name as ``Scenario.file``).
    positions : Positions
        Where each part of the file is (for later diagnostics).
    """

    kind: ClassVar[str] = ""
    path: Path
    file: Any
    positions: Positions = field(repr=False, compare=False)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, path={str(self.path)!r})"

    @property
    def name(self) -> str:
        """The model's name."""
        return str(self.file.name)

    @property
    def description(self) -> str:
        """The model's description."""
        return str(self.file.description)


@dataclass(frozen=True, repr=False)
class AutomatonModel(Model):
    """A loaded ``kind: automaton`` file."""

    kind: ClassVar[str] = "automaton"
    file: AutomatonFile | HybridAutomatonFile
    data: DataCompiled | None = field(default=None, compare=False, repr=False)

    def expanded(
        self, name: str | None = None, params: Mapping[str, Any] | None = None
    ) -> tuple[Automaton, DataLayout | None]:
        """The plant as an automaton, with the layout of its states when it has variables.

        Parameters
        ----------
        name : str, optional
        params : mapping, optional
            System parameters its variables' bounds may name.

        Raises
        ------
        ModelError
            An update leaves its range, guards overlap, or a bound is unknown.
        """
        return _with_layout(self, name, params)

    def to_automaton(self, name: str | None = None) -> Automaton:
        """The plant as an :class:`~hshc.des.Automaton` (events in file order); with
        variables, its expansion (location x valuation, reachable part).

        Parameters
        ----------
        name : str, optional
            Name of the automaton; the model's name by default.
        """
        if self.data is not None:
            return self.expanded(name)[0]
        return _automaton(
            name or self.name,
            self.file,
            controllable=[e.name for e in self.file.events if e.controllable],
            observable=[e.name for e in self.file.events if e.observable],
        )


@dataclass(frozen=True)
class Flow:
    """Continuous dynamics of one mode: controller name, entry control terms, parameters."""

    controller: str
    params: Mapping[str, float | bool | Expression]
    terms: tuple[str, ...] = ()


@dataclass(frozen=True)
class Request:
    """One rule of a robot's event generator: ask for ``event`` while ``when`` holds.

    Attributes
    ----------
    event : str
        Local controllable event.
    when : Expression or None
        Condition over the robot's own variables, signals and parameters (None: always).
    modes : frozenset of str or None
        Modes the rule applies in (None: all).
    priority : int
        Lower first in the executive's choice.
    """

    event: str
    when: Expression | None
    modes: frozenset[str] | None
    priority: int


@dataclass(frozen=True, repr=False)
class HybridAutomatonModel(AutomatonModel):
    """A loaded ``kind: hybrid_automaton`` file with its checked expressions.

    Attributes
    ----------
    parameters : mapping of str to float
        Values of the named constants (after any instance overrides).
    invariants : mapping of state to Expression
    guards : mapping of (state, event) to Expression
    resets : mapping of (state, event) to mapping of variable to Expression
    flows : mapping of state to Flow
    """

    kind: ClassVar[str] = "hybrid_automaton"
    file: HybridAutomatonFile
    parameters: Mapping[str, float] = field(default_factory=dict)
    invariants: Mapping[str, Expression] = field(default_factory=dict)
    guards: Mapping[tuple[str, str], Expression] = field(default_factory=dict)
    resets: Mapping[tuple[str, str], Mapping[str, Expression]] = field(default_factory=dict)
    flows: Mapping[str, Flow] = field(default_factory=dict)
    requests: tuple[Request, ...] = ()

    @property
    def variables(self) -> tuple[VariableDecl, ...]:
        """The continuous variables."""
        return tuple(self.file.variables)

    @property
    def signals(self) -> tuple[SignalDecl, ...]:
        """The sensor signals expressions may read."""
        return tuple(self.file.signals)

    def initial_values(self) -> dict[str, float]:
        """Initial value of every continuous variable."""
        return {v.name: v.initial for v in self.file.variables}

    def environment(self, values: Mapping[str, Value]) -> dict[str, Value]:
        """Parameters plus ``values`` (variables and signals), ready for ``evaluate``.

        Parameters
        ----------
        values : Mapping[str, Value]
        """
        env: dict[str, Value] = dict(self.parameters)
        env.update(values)
        return env

    def with_parameters(self, overrides: Mapping[str, float]) -> HybridAutomatonModel:
        """The same model with some parameter values replaced (names must exist).

        Parameters
        ----------
        overrides : Mapping[str, float]
        """
        unknown = sorted(set(overrides) - set(self.parameters))
        if unknown:
            raise KeyError(f"{self.name}: unknown parameter {unknown[0]!r}")
        merged = {**self.parameters, **{k: float(v) for k, v in overrides.items()}}
        return replace(self, parameters=MappingProxyType(merged))


@dataclass(frozen=True, repr=False)
class SpecificationModel(Model):
    """A loaded ``kind: specification`` file (events unbound)."""

    kind: ClassVar[str] = "specification"
    file: SpecificationFile
    data: DataCompiled | None = field(default=None, compare=False, repr=False)

    def expanded(
        self, name: str | None = None, params: Mapping[str, Any] | None = None
    ) -> tuple[Automaton, DataLayout | None]:
        """The spec on its own (events as written), with the layout of its states when
        it has variables.

        Parameters
        ----------
        name : str, optional
        params : mapping, optional
            System parameters its variables' bounds may name.

        Raises
        ------
        ModelError
            An update leaves its range, guards overlap, or a bound is unknown.
        """
        return _with_layout(self, name, params)

    @property
    def policies(self) -> tuple[str, ...]:
        """Ids of the policies this spec implements."""
        return tuple(self.file.policies)

    @property
    def roles(self) -> frozenset[str]:
        """Roles its ``role.event`` references use."""
        return frozenset(e.name.split(".")[0] for e in self.file.events if "." in e.name)

    def to_automaton(self, name: str | None = None) -> Automaton:
        """The spec on its own, events as written; unstated events are uncontrollable.

        For the spec bound to plants (controllability from the plants) use
        :func:`hshc.model.load_system`.  With variables, the expansion (a bound that
        names a system parameter is unknown here: ModelError).

        Parameters
        ----------
        name : str | None, optional
        """
        if self.data is not None:
            return self.expanded(name)[0]
        return _automaton(
            name or self.name,
            self.file,
            controllable=[e.name for e in self.file.events if e.controllable],
            observable=[e.name for e in self.file.events if e.observable is not False],
        )


@dataclass(frozen=True, repr=False)
class PoliciesModel(Model):
    """A loaded ``kind: policies`` file."""

    kind: ClassVar[str] = "policies"
    file: PoliciesFile

    @property
    def policies(self) -> dict[str, str]:
        """Policy id -> text, in file order."""
        return {p.id: p.text for p in self.file.policies}


@dataclass(frozen=True, repr=False)
class SystemModel(Model):
    """A loaded ``kind: system`` file (not yet expanded; see :func:`hshc.model.load_system`)."""

    kind: ClassVar[str] = "system"
    file: SystemFile


def _with_layout(m: Any, name: str | None, params: Mapping[str, Any] | None):
    """``m`` as an automaton, with the layout of its states when it has variables (the
    one expansion of a plant and of a specification)."""
    if m.data is None:
        return m.to_automaton(name), None
    out = Collector(str(m.path))
    return expand_model(m.file, m.data, m.positions, out, params or {}, name)
