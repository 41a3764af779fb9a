"""Semantic checks of model files, one small ``_check_*`` function per rule.

They run after the file validated against its schema (:mod:`hshc.model.schema`), see
the typed file object together with the :class:`~hshc.model.yamlio.Positions` of the
document, and add one positioned diagnostic per problem to a
:class:`~hshc.model.errors.Collector`; none of them stops at the first problem.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .errors import Collector, did_you_mean
from .expr import Expression, ExpressionError, Type, parse_expression
from .schema import (
    AutomatonFile,
    DataTransitionDecl,
    HybridAutomatonFile,
    PoliciesFile,
    SpecificationFile,
    TransitionDecl,
)
from .yamlio import Positions

__all__ = ["check_automaton", "check_hybrid", "check_policies", "CompiledHybrid"]

AnyAutomaton = AutomatonFile | HybridAutomatonFile | SpecificationFile


def _check_unique(
    names: Sequence[str], key: str, what: str, pos: Positions, out: Collector
) -> None:
    """Each name in ``names`` (the ``name`` of the items of list ``key``) occurs once."""
    first: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in first:
            line = pos.value((key, first[n], "name"))[0]
            out.add(
                pos.value((key, i, "name")),
                f"duplicate {what} name {n!r} (first defined at line {line})",
            )
        else:
            first[n] = i


def _check_initial(doc: AnyAutomaton, pos: Positions, out: Collector) -> None:
    """Exactly one state is initial (none for ``states: []``, the empty automaton)."""
    initial = [i for i, s in enumerate(doc.states) if s.initial]
    if not initial and doc.states:
        out.add(pos.key(("states",)), "no initial state: mark one state with 'initial: true'")
    for i in initial[1:]:
        first = doc.states[initial[0]]
        line = pos.value(("states", initial[0], "name"))[0]
        out.add(
            pos.key(("states", i, "initial")),
            f"two initial states: {doc.states[i].name!r} and {first.name!r} (line {line})",
        )


def _check_transition_refs(doc: AnyAutomaton, pos: Positions, out: Collector) -> None:
    """Transitions name declared states and events."""
    states = [s.name for s in doc.states]
    events = [e.name for e in doc.events]
    known_s, known_e = set(states), set(events)
    for i, t in enumerate(doc.transitions):
        for key, value in (("from", t.source), ("to", t.target)):
            if value not in known_s:
                out.add(
                    pos.value(("transitions", i, key)),
                    f"transition uses unknown state {value!r}{did_you_mean(value, states)}",
                )
        if t.event not in known_e:
            out.add(
                pos.value(("transitions", i, "event")),
                f"transition uses unknown event {t.event!r}{did_you_mean(t.event, events)}",
            )


def _check_determinism(
    transitions: Sequence[TransitionDecl], pos: Positions, out: Collector
) -> None:
    """No state has two transitions on one event; no transition is listed twice."""
    seen: dict[tuple[str, str], int] = {}
    for i, t in enumerate(transitions):
        key = (t.source, t.event)
        if key not in seen:
            seen[key] = i
            continue
        j = seen[key]
        if any(
            isinstance(x, DataTransitionDecl) and x.guard is not None for x in (t, transitions[j])
        ):
            continue  # guarded: checked on the reachable valuations (hshc.model.data)
        line = pos.value(("transitions", j))[0]
        if transitions[j].target == t.target:
            msg = (
                f"duplicate transition ({t.source}, {t.event}, {t.target}) "
                f"(first listed at line {line})"
            )
        else:
            msg = (
                f"nondeterministic: state {t.source!r} already has a transition on "
                f"{t.event!r} (to {transitions[j].target!r}, line {line})"
            )
        out.add(pos.value(("transitions", i)), msg)


def check_automaton(doc: AnyAutomaton, pos: Positions, out: Collector) -> None:
    """All discrete checks of an automaton, hybrid automaton or specification file.

    Parameters
    ----------
    doc : AutomatonFile, HybridAutomatonFile or SpecificationFile
        The validated file.
    pos : Positions
        Where its parts are.
    out : Collector
        Receives the diagnostics.
    """
    _check_unique([s.name for s in doc.states], "states", "state", pos, out)
    _check_unique([e.name for e in doc.events], "events", "event", pos, out)
    _check_initial(doc, pos, out)
    _check_transition_refs(doc, pos, out)
    _check_determinism(doc.transitions, pos, out)


# --------------------------------------------------------------------- hybrid
class CompiledHybrid:
    """Checked expressions of a hybrid automaton file (filled by :func:`check_hybrid`)."""

    def __init__(self) -> None:
        self.invariants: dict[str, Expression] = {}
        self.guards: dict[tuple[str, str], Expression] = {}
        self.resets: dict[tuple[str, str], dict[str, Expression]] = {}
        self.flow_params: dict[str, dict[str, float | bool | Expression]] = {}
        self.requests: list[tuple[str, Expression | None, frozenset[str] | None, int]] = []


def _check_name_spaces(doc: HybridAutomatonFile, pos: Positions, out: Collector) -> None:
    """Variables, parameters and signals have distinct names."""
    _check_unique([v.name for v in doc.variables], "variables", "variable", pos, out)
    _check_unique([s.name for s in doc.signals], "signals", "signal", pos, out)
    owner: dict[str, str] = {}
    entries: list[tuple[str, str, tuple[Any, ...]]] = [
        *((v.name, "variable", ("variables", i, "name")) for i, v in enumerate(doc.variables)),
        *((p, "parameter", ("parameters", p)) for p in doc.parameters),
        *((s.name, "signal", ("signals", i, "name")) for i, s in enumerate(doc.signals)),
    ]
    for name, what, path in entries:
        if name in owner and owner[name] != what:
            out.add(pos.key(path), f"{what} {name!r} has the same name as a {owner[name]}")
        owner.setdefault(name, what)


def out_of_range(value: float, lo: float | None, hi: float | None) -> str | None:
    """Why ``value`` is outside ``[lo, hi]`` (either bound may be None), or None.

    >>> out_of_range(-1.0, 0.0, None)
    'must be at least 0 (min), got -1'

    Parameters
    ----------
    value : float
    lo : float | None
    hi : float | None
    """
    if lo is not None and value < lo:
        return f"must be at least {lo:g} (min), got {value:g}"
    if hi is not None and value > hi:
        return f"must be at most {hi:g} (max), got {value:g}"
    return None


def _check_parameter_ranges(doc: HybridAutomatonFile, pos: Positions, out: Collector) -> None:
    """Every parameter lies within its own ``min`` and ``max``."""
    for name, p in doc.parameters.items():
        if p.min is not None and p.max is not None and p.min > p.max:
            out.add(
                pos.value(("parameters", name, "max")),
                f"parameter {name!r}: max {p.max:g} is below min {p.min:g}",
            )
            continue
        why = out_of_range(p.value, p.min, p.max)
        if why:
            where = ("parameters", name, "value")
            out.add(pos.value(where), f"parameter {name!r} {why}")


def name_types(doc: HybridAutomatonFile) -> dict[str, Type]:
    """The names expressions of ``doc`` may read, with their types.

    Parameters
    ----------
    doc : HybridAutomatonFile
    """
    types: dict[str, Type] = {p: "real" for p in doc.parameters}
    types.update({s.name: s.type for s in doc.signals})
    types.update({v.name: "real" for v in doc.variables})
    return types


def _text(value: str | bool | float) -> str:
    """Expression text of a YAML value: strings as written, booleans and numbers literally."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return value if isinstance(value, str) else repr(float(value))


def _expression(
    text: str,
    path: tuple[Any, ...],
    what: str,
    names: Mapping[str, Type],
    expect: Type | None,
    pos: Positions,
    out: Collector,
) -> Expression | None:
    """Parse one expression; its problems are placed inside the YAML string.

    The expression keeps where its operations are in the file, so an operation that
    has no value at run time (``log(0)``) is reported there too.
    """
    try:
        ex = parse_expression(text, names, expect=expect)
    except ExpressionError as e:
        for _, offset, msg in e.problems:
            out.add(pos.inside(path, offset), f"{what}: {msg}")
        return None
    return ex.located(str(out.path), what, {k: pos.inside(path, k) for k in ex.offsets()})


def _check_invariants(
    doc: HybridAutomatonFile,
    names: Mapping[str, Type],
    pos: Positions,
    out: Collector,
    into: CompiledHybrid,
) -> None:
    """Invariants are boolean expressions over known names."""
    for i, s in enumerate(doc.states):
        if s.invariant is not None:
            ex = _expression(
                _text(s.invariant),
                ("states", i, "invariant"),
                f"invariant of {s.name!r}",
                names,
                "bool",
                pos,
                out,
            )
            if ex is not None:
                into.invariants[s.name] = ex


def _check_flows(
    doc: HybridAutomatonFile,
    names: Mapping[str, Type],
    pos: Positions,
    out: Collector,
    into: CompiledHybrid,
) -> None:
    """Flow parameters given as strings are expressions over known names."""
    for i, s in enumerate(doc.states):
        if s.flow is None:
            continue
        params: dict[str, float | bool | Expression] = {}
        for k, v in s.flow.params.items():
            if isinstance(v, str):
                ex = _expression(
                    v,
                    ("states", i, "flow", "params", k),
                    f"flow parameter {k!r}",
                    names,
                    None,
                    pos,
                    out,
                )
                if ex is not None:
                    params[k] = ex
            else:
                params[k] = v
        into.flow_params[s.name] = params


def _check_guards_resets(
    doc: HybridAutomatonFile,
    names: Mapping[str, Type],
    pos: Positions,
    out: Collector,
    into: CompiledHybrid,
) -> None:
    """Guards are boolean; resets assign numeric expressions to declared variables."""
    variables = [v.name for v in doc.variables]
    for i, t in enumerate(doc.transitions):
        key = (t.source, t.event)
        if t.guard is not None:
            ex = _expression(
                _text(t.guard), ("transitions", i, "guard"), "guard", names, "bool", pos, out
            )
            if ex is not None:
                into.guards[key] = ex
        resets: dict[str, Expression] = {}
        for var, value in t.reset.items():
            if var not in variables:
                out.add(
                    pos.key(("transitions", i, "reset", var)),
                    f"reset of unknown variable {var!r}{did_you_mean(var, variables)}",
                )
                continue
            ex = _expression(
                _text(value),
                ("transitions", i, "reset", var),
                f"reset of {var!r}",
                names,
                "real",
                pos,
                out,
            )
            if ex is not None:
                resets[var] = ex
        if resets:
            into.resets[key] = resets


def _check_events_runtime(doc: HybridAutomatonFile, pos: Positions, out: Collector) -> None:
    """Only controllable events carry a control input; clocks are not measured."""
    for i, e in enumerate(doc.events):
        if e.control is not None and not e.controllable:
            out.add(
                pos.key(("events", i, "control")),
                f"event {e.name!r} is uncontrollable: "
                "only controllable events are control inputs (Sec. 4.2)",
            )


def _check_generator(
    doc: HybridAutomatonFile,
    names: Mapping[str, Type],
    pos: Positions,
    out: Collector,
    into: CompiledHybrid,
) -> None:
    """Generator rules name controllable events and existing modes of this model."""
    events = {e.name: e for e in doc.events}
    modes = [s.name for s in doc.states]
    for i, r in enumerate(doc.generator):
        ev = events.get(r.event)
        if ev is None:
            out.add(
                pos.value(("generator", i, "event")),
                f"generator requests unknown event "
                f"{r.event!r}{did_you_mean(r.event, list(events))}",
            )
        elif not ev.controllable:
            out.add(
                pos.value(("generator", i, "event")),
                f"generator requests {r.event!r}, "
                "which is uncontrollable: the plant produces it, nobody requests it",
            )
        for j, m in enumerate(r.modes or ()):
            if m not in modes:
                out.add(
                    pos.value(("generator", i, "in", j)),
                    f"unknown mode {m!r}{did_you_mean(m, modes)}",
                )
        when = None
        if r.when is not True:
            when = _expression(
                _text(r.when),
                ("generator", i, "when"),
                "generator condition",
                names,
                "bool",
                pos,
                out,
            )
        into.requests.append(
            (r.event, when, None if r.modes is None else frozenset(r.modes), r.priority)
        )


def check_hybrid(doc: HybridAutomatonFile, pos: Positions, out: Collector) -> CompiledHybrid:
    """All checks of a hybrid automaton file; returns its compiled expressions.

    Parameters
    ----------
    doc : HybridAutomatonFile
        The validated file.
    pos : Positions
        Where its parts are.
    out : Collector
        Receives the diagnostics.

    Returns
    -------
    CompiledHybrid
        The expressions that parsed (complete when ``out`` got no new diagnostics).
    """
    check_automaton(doc, pos, out)
    _check_name_spaces(doc, pos, out)
    _check_parameter_ranges(doc, pos, out)
    names = name_types(doc)
    compiled = CompiledHybrid()
    _check_invariants(doc, names, pos, out, compiled)
    _check_flows(doc, names, pos, out, compiled)
    _check_guards_resets(doc, names, pos, out, compiled)
    _check_events_runtime(doc, pos, out)
    _check_generator(doc, names, pos, out, compiled)
    return compiled


def check_policies(doc: PoliciesFile, pos: Positions, out: Collector) -> None:
    """Policy ids are unique.

    Parameters
    ----------
    doc : PoliciesFile
    pos : Positions
    out : Collector
    """
    first: dict[str, int] = {}
    for i, p in enumerate(doc.policies):
        if p.id in first:
            line = pos.value(("policies", first[p.id], "id"))[0]
            out.add(
                pos.value(("policies", i, "id")),
                f"duplicate policy id {p.id!r} (first defined at line {line})",
            )
        first.setdefault(p.id, i)
