"""``hshc synth --method symbolic``: the supervisor computed on BDDs, written as guards.

:func:`symbolic_synthesis` runs supcon(plant, K_1 ^ ... ^ K_n) on BDDs
(:func:`hshc.des.symbolic.symbolic_supervisor`, with the components' variables in their
own bits), computes for every controllable event its reduced guard
(:func:`hshc.des.guards.supervisor_guards`) and renders it over the components'
locations and variables.  :func:`guard_model_text` writes the supervised closed loop
back as one ``kind: automaton`` file with variables -- the components' locations as
variables (one ``bool`` per location, or an ``int`` for a component whose states are
``0..n-1`` such as a buffer), their variables as variables, one transition per event and
combination of the components' local transitions, the supervisor's guard conjoined on
every controllable one, and the marking as an expression -- which loads, validates and
expands like any model (:class:`hshc.model.data.DataRunner` executes it on line).
"""

from __future__ import annotations

import itertools
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hshc.des import Automaton
from hshc.des.guards import Guard, render, supervisor_guards
from hshc.des.symbolic import (
    StateFields,
    SymbolicSupervisor,
    modular_check,
    symbolic_supervisor,
)

from .results import Progress, SynthesisError
from .steps import _quiet

if TYPE_CHECKING:
    from hshc.model import System
    from hshc.model.data import DataLayout

__all__ = ["GuardedResult", "symbolic_synthesis", "guard_model_text", "fields_of", "MAX_COMBOS"]

#: Most transitions of one event in the written-back model.
MAX_COMBOS = 100_000


def fields_of(a: Automaton, layout: DataLayout | None) -> StateFields:
    """The BDD fields of a component: its location and variables (from its layout), or
    its state; a plain automaton whose states are ``0..n-1`` (a buffer) is one int.

    Parameters
    ----------
    a : Automaton
    layout : DataLayout or None
    """
    if layout is None:
        labels = tuple(a.state_name(q) for q in range(a.n_states))
        kind = "int" if labels == tuple(str(i) for i in range(a.n_states)) else "loc"
        codes: tuple[tuple[int, ...], ...] = tuple((q,) for q in range(a.n_states))
        return StateFields(("",), (max(a.n_states, 1),), (0,), (kind,), labels, codes)
    names = ("", *(v.name for v in layout.variables))
    sizes = (len(layout.locations), *(v.hi - v.lo + 1 for v in layout.variables))
    offsets = (0, *(v.lo for v in layout.variables))
    kinds = ("loc", *(v.type for v in layout.variables))
    codes = tuple(
        (loc, *(x - v.lo for x, v in zip(vals, layout.variables, strict=True)))
        for loc, vals in layout.states
    )
    return StateFields(names, sizes, offsets, kinds, layout.locations, codes)


def _ident(text: str) -> str:
    s = re.sub(r"\W", "_", text)
    return s if re.match(r"[A-Za-z_]", s) else "_" + s


class _Names:
    """Identifiers of the written model: ``comp_loc`` per location, ``comp_var`` per
    variable, ``comp`` for a component that is one int."""

    def __init__(self, factors: Sequence[Automaton], fields: Sequence[StateFields]):
        self.fields = fields
        self.loc: dict[tuple[int, int], str] = {}
        self.var: dict[tuple[int, int], str] = {}
        used: set[str] = set()

        def fresh(base: str) -> str:
            n, k = _ident(base), 2
            while n in used:
                n, k = f"{_ident(base)}_{k}", k + 1
            used.add(n)
            return n

        for k, (a, f) in enumerate(zip(factors, fields, strict=True)):
            for j, kind in enumerate(f.kinds):
                if kind == "loc":
                    for c, label in enumerate(f.labels):
                        self.loc[(k, c)] = fresh(f"{a.name}_{label}")
                else:
                    self.var[(k, j)] = fresh(f"{a.name}_{f.names[j]}" if f.names[j] else a.name)

    def location(self, k: int, c: int) -> str:
        """Name of the test "component k is at location code c"."""
        return self.loc[(k, c)]

    def variable(self, k: int, j: int) -> str:
        """Name of field j of component k."""
        return self.var[(k, j)]

    def state_test(self, k: int, code: Sequence[int]) -> list[str]:
        """Literals that say component k is in the state with field codes ``code``."""
        f = self.fields[k]
        out = []
        for j, c in enumerate(code):
            if f.kinds[j] == "loc":
                out.append(self.loc[(k, c)])
            elif f.kinds[j] == "bool":
                out.append(self.var[(k, j)] if c else f"not {self.var[(k, j)]}")
            else:
                out.append(f"{self.var[(k, j)]} == {f.offsets[j] + c}")
        return out

    def move(self, k: int, old: Sequence[int], new: Sequence[int]) -> dict[str, Any]:
        """Updates that take component k from state ``old`` to ``new``."""
        f = self.fields[k]
        up: dict[str, Any] = {}
        for j, (a, b) in enumerate(zip(old, new, strict=True)):
            if a == b:
                continue
            if f.kinds[j] == "loc":
                up[self.loc[(k, a)]] = False
                up[self.loc[(k, b)]] = True
            elif f.kinds[j] == "bool":
                up[self.var[(k, j)]] = bool(b)
            else:
                up[self.var[(k, j)]] = f.offsets[j] + b
        return up


@dataclass
class GuardedResult:
    """What ``hshc synth --method symbolic`` found.

    Attributes
    ----------
    system : str
    states, transitions : int
        Of the supervised closed loop (the supervisor's reachable part).
    guards : dict of str to str
        Controllable event -> reduced guard (``true``: never disabled).
    forbidden : dict of str to int
        Controllable event -> supervisor states where the supervisor disables it.
    iterations, peak_nodes : int
    seconds : dict of str to float
        Wall time per step.
    order : list of str
        Component order of the BDD variables (FORCE).
    model_text : str
        The closed loop as a ``kind: automaton`` file with the guards.
    modular : list of (str, int)
        Algorithm 1 on BDDs (a modular system with more than one specification): each
        specification's supervisor on its local plant and its reachable states.
    nonconflicting, modular_equals_centralized : bool or None
        The team verdicts of the modular supervisors (None: not computed).
    """

    system: str
    states: int
    transitions: int
    guards: dict[str, str]
    forbidden: dict[str, int]
    iterations: int
    peak_nodes: int
    seconds: dict[str, float]
    order: list[str]
    model_text: str = ""
    log: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    modular: list[tuple[str, int]] = field(default_factory=list)
    nonconflicting: bool | None = None
    modular_equals_centralized: bool | None = None

    def timing(self) -> str:
        """Seconds per step, one line (kept out of the report, which is the same on
        every run; so is the peak of live BDD nodes, which moves with the moments
        CUDD's dead nodes are collected)."""
        return "symbolic: " + ", ".join(f"{k} {v:.2f} s" for k, v in self.seconds.items())

    def report(self) -> str:
        """The plain-text report (report.txt): identical for identical inputs."""
        lines = [
            f"hshc synth --method symbolic: {self.system}",
            "",
            f"supervisor (closed loop): {self.states:,} states, {self.transitions:,} transitions",
            f"fixpoint rounds: {self.iterations}",
            "BDD component order (FORCE): " + " ".join(self.order),
            "",
            "Guards (reduced against what plant and specifications already guarantee; the",
            "supervisor enables a controllable event where the plant can take it and:)",
        ]
        for e, g in self.guards.items():
            lines.append(
                f"  {e}: {g}"
                + ("" if g == "true" else f"   [disabled in {self.forbidden[e]:,} states]")
            )
        if self.nonconflicting is not None:
            yn = {True: "yes", False: "no"}
            lines += [
                "",
                "Modular supervisors (Algorithm 1 on BDDs: supcon of each specification on "
                "its local plant)",
            ]
            lines += [f"  S_{name}: {n:,} states" for name, n in self.modular]
            lines.append(
                f"  nonconflicting (plant with all modular supervisors): {yn[self.nonconflicting]}"
            )
            lines.append(
                "  modular = centralized (same closed and marked language): "
                f"{yn[bool(self.modular_equals_centralized)]}"
            )
        lines += ["", "Written back: S_guards.yaml (kind: automaton with variables)."]
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines) + "\n"


def _combos(sup: SymbolicSupervisor, e: str) -> list[list[tuple[int, int, int]]]:
    ks = sup.trans[e][1]
    per = []
    total = 1
    for k in ks:
        f = sup.factors[k]
        j = f.event_index(e)
        loc = [
            (k, a, b)
            for a, ev, b in zip(f.src.tolist(), f.evt.tolist(), f.dst.tolist(), strict=True)
            if ev == j
        ]
        per.append(loc)
        total *= len(loc)
    if total > MAX_COMBOS:
        names = ", ".join(sup.factors[k].name for k in ks)
        raise SynthesisError(
            f"event {e!r}: {total:,} combinations of local transitions ({names}); too many "
            f"to write as one model (limit {MAX_COMBOS:,})"
        )
    return [list(c) for c in itertools.product(*per)]


def _yaml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _value(v: Any) -> str:
    return ("true" if v else "false") if isinstance(v, bool) else str(v)


def guard_model_text(
    name: str, sup: SymbolicSupervisor, guards: dict[str, str], names: _Names, source: str
) -> str:
    """The supervised closed loop as a ``kind: automaton`` file with variables.

    Parameters
    ----------
    name : str
        Model name.
    sup : SymbolicSupervisor
    guards : dict of str to str
        Rendered guard per controllable event (with ``names``).
    names : _Names
    source : str
        What it was computed from (a comment).
    """
    F = sup.factors
    out = [
        "# yaml-language-server: $schema=../schemas/automaton.schema.json",
        f"# The supervised closed loop of {source}, computed on BDDs (hshc synth --method",
        "# symbolic): every component's location and variables are variables here; every",
        "# controllable transition carries the supervisor's reduced guard after the",
        "# components' own conditions.  Load, validate or expand it like any model.",
        "kind: automaton",
        f"name: {name}",
        f"description: {_yaml_str('Supervisor as guards of ' + source)}",
        "vars:",
    ]
    for k, (a, f) in enumerate(zip(F, sup.fields, strict=True)):
        init = f.codes[a.initial]
        for j, kind in enumerate(f.kinds):
            if kind == "loc":
                for c in range(f.sizes[j]):
                    v = "true" if c == init[j] else "false"
                    out.append(f"  {names.location(k, c)}: {{type: bool, init: {v}}}")
            elif kind == "bool":
                out.append(
                    f"  {names.variable(k, j)}: {{type: bool, init: {_value(bool(init[j]))}}}"
                )
            else:
                lo, hi = f.offsets[j], f.offsets[j] + f.sizes[j] - 1
                out.append(
                    f"  {names.variable(k, j)}: {{type: int, range: [{lo}, {hi}], "
                    f"init: {lo + init[j]}}}"
                )
    out.append("events:")
    for e, c in zip(sup.events, sup.controllable, strict=True):
        out.append(f"  - {{name: {e}, controllable: {_value(bool(c))}}}")
    marks = []
    for k, a in enumerate(F):
        tests = [
            " and ".join(names.state_test(k, sup.fields[k].codes[q]))
            for q in range(a.n_states)
            if a.marked[q]
        ]
        if not tests:
            marks = ["false"]
            break
        if len(tests) < a.n_states:
            marks.append(
                tests[0] if len(tests) == 1 else "(" + " or ".join(f"({t})" for t in tests) + ")"
            )
    marked = " and ".join(marks) if marks else "true"
    out += [
        "states:",
        f"  - {{name: s, initial: true, marked: {_yaml_str(marked)}}}",
        "transitions:",
    ]
    n_before = len(out)
    for e in sup.events:
        g = guards.get(e, "true")
        if g == "false":
            continue
        for combo in _combos(sup, e):
            lits: list[str] = []
            ups: dict[str, Any] = {}
            for k, q0, q1 in combo:
                lits += names.state_test(k, sup.fields[k].codes[q0])
                ups.update(names.move(k, sup.fields[k].codes[q0], sup.fields[k].codes[q1]))
            cond = " and ".join(lits) if lits else "true"
            if g != "true":
                cond = f"({cond}) and ({g})"
            upd = ", ".join(f"{k}: {_value(v)}" for k, v in ups.items())
            out.append(
                f"  - {{from: s, event: {e}, to: s, guard: {_yaml_str(cond)}"
                + (f", updates: {{{upd}}}" if ups else "")
                + "}"
            )
    if len(out) == n_before:
        out[-1] = "transitions: []"
    return "\n".join(out) + "\n"


def symbolic_synthesis(
    system: System,
    *,
    progress: Progress = _quiet,
    max_nodes: int | None = None,
    write_model: bool = True,
) -> GuardedResult:
    """Supervisor of a loaded system on BDDs, as a guard per controllable event.

    Parameters
    ----------
    system : hshc.model.System
        Components and specs; those with variables are encoded with them.
    progress : callable, optional
        One line per step.
    max_nodes : int, optional
        Live-node limit of the BDD manager (a named error beyond it).
    write_model : bool
        Also write the closed loop back as a model (:func:`guard_model_text`).

    Returns
    -------
    GuardedResult

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> root = Path(__file__).resolve().parents[2]
    >>> r = symbolic_synthesis(load_system(root / "models/factory/factory.yaml"))
    >>> r.states > 0, sorted(r.guards)[:2]
    (True, ['m1.repair', 'm1.start'])
    """
    from hshc.des.symbolic import DEFAULT_MAX_NODES

    t0 = time.perf_counter()
    plant = list(system.components)
    specs = [s.automaton for s in system.specs]
    fields = [fields_of(a, system.layouts.get(a.name)) for a in plant + specs]
    sup = symbolic_supervisor(
        plant, specs, fields, max_nodes=max_nodes or DEFAULT_MAX_NODES, progress=progress
    )
    t1 = time.perf_counter()
    states, transitions = sup.counts()
    progress(f"symbolic supervisor: {states:,} states, {transitions:,} transitions")
    t2 = time.perf_counter()
    found: list[Guard] = supervisor_guards(sup)
    names = _Names(sup.factors, sup.fields)
    texts = {g.event: render(g, sup.fields, names.location, names.variable) for g in found}
    t3 = time.perf_counter()
    text = guard_model_text("S_guards", sup, texts, names, system.name) if write_model else ""
    t4 = time.perf_counter()
    mod = None
    if system.mode == "modular" and len(specs) > 1:
        local = [[k for k, g in enumerate(plant) if g.event_set & h.event_set] for h in specs]
        mod = modular_check(sup, local, progress)
    t5 = time.perf_counter()
    order = [sup.factors[k].name for k in _order_of(sup)]
    res = GuardedResult(
        system.name,
        states,
        transitions,
        texts,
        {g.event: g.forbidden_states for g in found},
        sup.iterations,
        sup.peak_nodes,
        {
            "fixpoint": t1 - t0,
            "counting": t2 - t1,
            "guards": t3 - t2,
            "written model": t4 - t3,
            **({"modular and nonconflict": t5 - t4} if mod is not None else {}),
        },
        order,
        text,
    )
    if mod is not None:
        short = [s.name[2:] if s.name.startswith("H_") else s.name for s in system.specs]
        res.modular = list(zip(short, mod.states, strict=True))
        res.nonconflicting = mod.nonconflicting
        res.modular_equals_centralized = mod.equals_centralized
        if not mod.nonconflicting:
            res.warnings.append("the modular supervisors conflict (the supervised plant blocks)")
        elif not mod.equals_centralized:
            res.warnings.append("the modular supervisors allow less than the centralized one")
    if states == 0:
        res.warnings.append("the supervisor is empty: no controllable, nonblocking behaviour")
    return res


def _order_of(sup: SymbolicSupervisor) -> list[int]:
    first = {k: min(sup.bdd.level_of_var(v) for v in c) for k, c in enumerate(sup.enc.cur) if c}
    return sorted(first, key=first.__getitem__)
