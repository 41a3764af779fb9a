"""Bounded discrete variables of plants and specifications: checking and exact expansion.

A plant or specification may declare ``vars`` (bounded ``int`` with a ``range``, or
``bool``); its transitions may carry a ``guard`` and ``updates`` over them, written in
the safe expression language of :mod:`hshc.model.expr` (never ``eval``).  Such an
extended finite automaton has the same meaning as the plain automaton whose states are
the pairs (location, valuation) reachable from the initial pair: :func:`expand` builds
it, with a :class:`DataLayout` that says which location and valuation each state is (the
symbolic engine encodes both in BDD bits from it).  Problems are reported where they are
in the file: an update leaving its variable's range is an error at that update, found
while expanding (at validate time for files whose bounds are known then, and for every
system file).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hshc.des import Automaton

from .errors import Collector, ModelError, did_you_mean
from .expr import Expression, ExpressionError, Type, parse_expression
from .yamlio import Positions

__all__ = [
    "DataVar",
    "DataLayout",
    "DataCompiled",
    "DataRunner",
    "check_data",
    "expand",
    "resolve_vars",
    "MAX_DATA_STATES",
]

#: Largest expansion (location x valuation pairs) of one automaton with variables.
MAX_DATA_STATES = 1_000_000


@dataclass(frozen=True)
class DataVar:
    """A variable with its bounds resolved (a bool is the range [0, 1])."""

    name: str
    type: str
    lo: int
    hi: int
    init: int


@dataclass(frozen=True)
class DataLayout:
    """Which location and valuation every state of an expanded automaton is.

    Attributes
    ----------
    locations : tuple of str
        Location names in file order.
    variables : tuple of DataVar
        The variables in file order.
    states : tuple of (int, tuple of int)
        Per expanded state (in the automaton's state order): location index and the
        values (bools as 0/1).
    """

    locations: tuple[str, ...]
    variables: tuple[DataVar, ...]
    states: tuple[tuple[int, tuple[int, ...]], ...]


@dataclass(frozen=True)
class DataCompiled:
    """The checked guards and updates of a file, per transition index."""

    guards: Mapping[int, Expression]
    updates: Mapping[int, Mapping[str, Expression]]
    bound_names: tuple[str, ...]
    marked: Mapping[int, Expression] = field(default_factory=dict)


def _names(doc: Any) -> dict[str, Type]:
    names: dict[str, Type] = {}
    for v in doc.vars.values():
        for b in v.range or ():
            if isinstance(b, str):
                names[b] = "real"
    names.update({n: ("bool" if v.type == "bool" else "real") for n, v in doc.vars.items()})
    return names


def _parse(
    text: Any, path: tuple[Any, ...], what: str, names: Mapping[str, Type], expect: Type,
    pos: Positions, out: Collector,
) -> Expression | None:  # fmt: skip
    src = ("true" if text else "false") if isinstance(text, bool) else str(text)
    try:
        ex = parse_expression(src, names, expect=expect)
    except ExpressionError as e:
        for _, offset, msg in e.problems:
            where = pos.inside(path, offset) if isinstance(text, str) else pos.value(path)
            out.add(where, f"{what}: {msg}")
        return None
    return ex


def _check_decls(doc: Any, pos: Positions, out: Collector) -> None:
    for n, v in doc.vars.items():
        at = ("vars", n)
        if v.type == "int" and v.range is None:
            out.add(pos.key(at), f"int variable {n!r} needs a 'range: [low, high]'")
        if v.type == "bool" and v.range is not None:
            out.add(pos.key((*at, "range")), f"bool variable {n!r} takes no 'range'")
        if v.init is not None and isinstance(v.init, bool) != (v.type == "bool"):
            out.add(pos.value((*at, "init")), f"initial value of {v.type} variable {n!r}")
        r = v.range or []
        if len(r) == 2 and all(isinstance(b, int) for b in r):
            lo, hi = r
            if lo > hi:
                out.add(pos.value((*at, "range")), f"empty range [{lo}, {hi}] of {n!r}")
            elif isinstance(v.init, int) and not isinstance(v.init, bool):
                if not lo <= v.init <= hi:
                    out.add(
                        pos.value((*at, "init")),
                        f"initial value {v.init} of {n!r} is outside its range [{lo}, {hi}]",
                    )


def check_data(doc: Any, pos: Positions, out: Collector) -> DataCompiled:
    """Check the ``vars`` of a file and the guards and updates of its transitions.

    Parameters
    ----------
    doc : AutomatonFile or SpecificationFile
        The validated file.
    pos : Positions
        Where its parts are.
    out : Collector
        Receives every problem, placed at the variable, guard or update.

    Returns
    -------
    DataCompiled
        The expressions that parsed (the others are reported).
    """
    _check_decls(doc, pos, out)
    names = _names(doc)
    guards: dict[int, Expression] = {}
    updates: dict[int, dict[str, Expression]] = {}
    for i, t in enumerate(doc.transitions):
        at = ("transitions", i)
        if t.guard is not None:
            g = _parse(t.guard, (*at, "guard"), "guard", names, "bool", pos, out)
            if g is not None:
                guards[i] = g
        for var, value in t.updates.items():
            where = (*at, "updates", var)
            if var not in doc.vars:
                out.add(
                    pos.key(where),
                    f"update of unknown variable {var!r}{did_you_mean(var, doc.vars)}"
                    + ("" if doc.vars else " (declare it under 'vars')"),
                )
                continue
            want: Type = "bool" if doc.vars[var].type == "bool" else "real"
            u = _parse(value, where, f"update of {var!r}", names, want, pos, out)
            if u is not None:
                updates.setdefault(i, {})[var] = u
    marked: dict[int, Expression] = {}
    for i, st in enumerate(doc.states):
        if isinstance(st.marked, str):
            m = _parse(st.marked, ("states", i, "marked"), "marking", names, "bool", pos, out)
            if m is not None:
                marked[i] = m
    bounds = tuple(sorted(n for n in names if n not in doc.vars))
    return DataCompiled(guards, updates, bounds, marked)


def resolve_vars(
    doc: Any, params: Mapping[str, Any], pos: Positions, out: Collector
) -> tuple[DataVar, ...] | None:
    """The variables with their bounds resolved against ``params`` (None on a problem).

    Parameters
    ----------
    doc : AutomatonFile or SpecificationFile
    params : Mapping[str, Any]
        System parameters the bounds may name.
    pos : Positions
    out : Collector
    """
    found: list[DataVar] = []
    ok = True
    for n, v in doc.vars.items():
        if v.type == "bool":
            found.append(DataVar(n, "bool", 0, 1, int(bool(v.init))))
            continue
        bounds: list[int] = []
        for k, b in enumerate(v.range or [0, 0]):
            x = params.get(b) if isinstance(b, str) else b
            if isinstance(x, bool) or not isinstance(x, int | float) or not float(x).is_integer():
                why = "no such system parameter" if x is None else f"= {x!r} is not an integer"
                out.add(pos.value(("vars", n, "range", k)), f"range bound {b!r} of {n!r}: {why}")
                ok = False
                break
            bounds.append(int(x))
        if len(bounds) < 2:
            continue
        lo, hi = bounds
        init = lo if v.init is None else int(v.init)
        if lo > hi or not lo <= init <= hi:
            out.add(
                pos.value(("vars", n)),
                f"variable {n!r}: range [{lo}, {hi}] with initial value {init} is empty or "
                "does not hold the initial value",
            )
            ok = False
        found.append(DataVar(n, "int", lo, hi, init))
    return tuple(found) if ok else None


def _state_name(loc: str, variables: Sequence[DataVar], values: Sequence[int]) -> str:
    if not variables:
        return loc
    parts = [
        f"{v.name}={('true' if x else 'false') if v.type == 'bool' else x}"
        for v, x in zip(variables, values, strict=True)
    ]
    return f"{loc}{{{','.join(parts)}}}"


def _env(
    params: Mapping[str, Any], variables: Sequence[DataVar], values: Sequence[int]
) -> dict[str, Any]:
    env: dict[str, Any] = {k: float(v) for k, v in params.items() if not isinstance(v, bool)}
    for v, x in zip(variables, values, strict=True):
        env[v.name] = bool(x) if v.type == "bool" else float(x)
    return env


class _Expander:
    """Breadth-first expansion of (location, valuation) pairs."""

    def __init__(self, doc: Any, data: DataCompiled, variables: Sequence[DataVar], params,
                 pos: Positions, out: Collector):  # fmt: skip
        self.doc, self.data, self.vars, self.params = doc, data, tuple(variables), params
        self.pos, self.out = pos, out
        self.index = {v.name: k for k, v in enumerate(self.vars)}
        self.reported: set[tuple[int, str]] = set()

    def report(self, i: int, key: str, where: tuple[Any, ...], msg: str) -> None:
        if (i, key) not in self.reported:
            self.reported.add((i, key))
            self.out.add(self.pos.value(where), msg)

    def marked(self, q: int, values: tuple[int, ...]) -> bool:
        m = self.doc.states[q].marked
        if isinstance(m, bool):
            return m
        ex = self.data.marked.get(q)
        return ex is not None and bool(ex.evaluate(_env(self.params, self.vars, values)))

    def successor(self, i: int, loc: str, values: tuple[int, ...]) -> tuple[int, ...] | None:
        env = _env(self.params, self.vars, values)
        g = self.data.guards.get(i)
        if g is not None and not g.evaluate(env):
            return None
        new = list(values)
        for var, u in self.data.updates.get(i, {}).items():
            d = self.vars[self.index[var]]
            x = u.evaluate(env)
            at = ("transitions", i, "updates", var)
            here = _state_name(loc, self.vars, values)
            if d.type == "int" and (
                isinstance(x, bool) or not math.isfinite(x) or not float(x).is_integer()
            ):
                self.report(i, var, at, f"update of {var!r} gives {x!r} in {here}: not an integer")
                return None
            y = int(x)
            if not d.lo <= y <= d.hi:
                self.report(
                    i,
                    var,
                    at,
                    f"update of {var!r} gives {y}, outside its range [{d.lo}, {d.hi}] "
                    f"(reachable: from {here}); add a guard or widen the range",
                )
                return None
            new[self.index[var]] = y
        return tuple(new)


def expand(
    name: str,
    doc: Any,
    data: DataCompiled,
    transitions: Sequence[tuple[str, str, str, int]],
    events: Sequence[str],
    controllable: Sequence[str],
    observable: Sequence[str],
    params: Mapping[str, Any],
    pos: Positions,
    out: Collector,
) -> tuple[Automaton, DataLayout]:
    """The plain automaton of an automaton with variables: its reachable part of
    locations x valuations.

    Parameters
    ----------
    name : str
        Name of the result.
    doc : AutomatonFile or SpecificationFile
        The validated file (its ``vars`` and ``states``).
    data : DataCompiled
        From :func:`check_data`.
    transitions : sequence of (source, event, target, index)
        The transitions with the event names to use (a bound spec: team events), each
        with the index of its declaration in ``doc.transitions``.
    events, controllable, observable : sequence of str
        The alphabet and its attributes.
    params : mapping
        System parameters (bounds named in ``range``).
    pos : Positions
    out : Collector
        Receives overflows, nondeterminism and size problems, at their lines.

    Returns
    -------
    (Automaton, DataLayout)

    Raises
    ------
    ModelError
        When a problem was found (every one of them is in ``out`` too).
    """
    variables = resolve_vars(doc, params, pos, out)
    out.raise_if_any()
    assert variables is not None
    locs = [s.name for s in doc.states]
    li = {n: k for k, n in enumerate(locs)}
    by_src: dict[int, list[tuple[str, int, int]]] = {}
    for src, ev, dst, i in transitions:
        by_src.setdefault(li[src], []).append((ev, li[dst], i))
    ex = _Expander(doc, data, variables, params, pos, out)
    loc0 = li[next(s.name for s in doc.states if s.initial)]
    start = (loc0, tuple(v.init for v in variables))
    seen = {start: 0}
    order = [start]
    trans: list[tuple[int, str, int]] = []
    k = 0
    while k < len(order):
        loc, values = order[k]
        taken: dict[str, int] = {}
        for ev, to, i in by_src.get(loc, []):
            nv = ex.successor(i, locs[loc], values)
            if nv is None:
                continue
            if ev in taken:
                ex.report(
                    i,
                    "nondet",
                    ("transitions", i),
                    f"nondeterministic: in {_state_name(locs[loc], variables, values)} the "
                    f"guards of this transition and of the one at line "
                    f"{pos.value(('transitions', taken[ev]))[0]} both hold on {ev!r}",
                )
                continue
            taken[ev] = i
            nxt = (to, nv)
            if nxt not in seen:
                if len(order) >= MAX_DATA_STATES:
                    out.add(
                        pos.key(("vars",)),
                        f"{name}: more than {MAX_DATA_STATES:,} location x valuation pairs",
                    )
                    raise ModelError(out.diagnostics)
                seen[nxt] = len(order)
                order.append(nxt)
            trans.append((k, ev, seen[nxt]))
        k += 1
    out.raise_if_any()
    names = [_state_name(locs[q], variables, v) for q, v in order]
    a = Automaton.from_lists(
        name,
        names,
        list(events),
        [(names[s], e, names[d]) for s, e, d in trans],
        names[0],
        marked=[names[j] for j, (q, v) in enumerate(order) if ex.marked(q, v)],
        controllable=list(controllable),
        observable=list(observable),
    )
    return a, DataLayout(tuple(locs), variables, tuple(order))


class DataRunner:
    """Executes a model with variables on line, without expanding it: the interface of
    an on-line supervisor of the simulator's supervision (``name``, ``events``,
    ``enabled``, ``execute``, ``state_name``, ``marked``, ``reset``), e.g. for the
    ``S_guards.yaml`` that ``hshc synth --method symbolic`` writes.

    Parameters
    ----------
    model : AutomatonModel or SpecificationModel
        A loaded model with variables (``model.data`` set).
    params : mapping, optional
        System parameters its bounds name.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from hshc.model import load_model
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "c.yaml"
    >>> _ = p.write_text('''
    ... kind: automaton
    ... name: C
    ... vars: {n: {type: int, range: [0, 1]}}
    ... events: [{name: inc, controllable: true}, {name: dec, controllable: false}]
    ... states: [{name: s, initial: true, marked: "n == 0"}]
    ... transitions:
    ...   - {from: s, event: inc, to: s, guard: "n < 1", updates: {n: "n + 1"}}
    ...   - {from: s, event: dec, to: s, guard: "n > 0", updates: {n: "n - 1"}}
    ... ''')
    >>> r = DataRunner(load_model(p))
    >>> r.enabled("inc"), r.enabled("dec")
    (True, False)
    >>> r.execute("inc"); r.state_name(), r.marked(), r.enabled("inc")
    ('s{n=1}', False, False)
    """

    def __init__(self, model: Any, params: Mapping[str, Any] | None = None):
        if model.data is None:
            raise ValueError(f"model {model.name!r} has no variables; use its automaton")
        self.model, self.name = model, model.name
        self.events = tuple(e.name for e in model.file.events)
        out = Collector(str(model.path))
        variables = resolve_vars(model.file, params or {}, model.positions, out)
        out.raise_if_any()
        assert variables is not None
        self._ex = _Expander(model.file, model.data, variables, params or {}, model.positions, out)
        self._locs = {s.name: k for k, s in enumerate(model.file.states)}
        self._by: dict[tuple[int, str], list[tuple[int, int]]] = {}
        for i, t in enumerate(model.file.transitions):
            key = (self._locs[t.source], t.event)
            self._by.setdefault(key, []).append((i, self._locs[t.target]))
        self.reset()

    def reset(self) -> None:
        """Back to the initial location and valuation."""
        loc0 = next(k for k, s in enumerate(self.model.file.states) if s.initial)
        self.state = (loc0, tuple(v.init for v in self._ex.vars))

    def _step(self, event: str) -> tuple[int, tuple[int, ...]] | None:
        loc, values = self.state
        name = self.model.file.states[loc].name
        for i, dst in self._by.get((loc, event), []):
            nv = self._ex.successor(i, name, values)
            if nv is not None:
                return dst, nv
        return None

    def enabled(self, event: str) -> bool:
        """Whether ``event`` can happen now (a transition on it whose guard holds).

        Parameters
        ----------
        event : str
        """
        return self._step(event) is not None

    def execute(self, event: str) -> None:
        """Take ``event``.

        Parameters
        ----------
        event : str

        Raises
        ------
        ValueError
            The event is not enabled.
        """
        nxt = self._step(event)
        if nxt is None:
            raise ValueError(f"{self.name}: {event!r} is not enabled in {self.state_name()}")
        self.state = nxt

    def state_name(self) -> str:
        """The current location and valuation, as the expansion names it."""
        loc, values = self.state
        return _state_name(self.model.file.states[loc].name, self._ex.vars, values)

    def marked(self) -> bool:
        """Whether the current pair is marked."""
        return self._ex.marked(*self.state)
