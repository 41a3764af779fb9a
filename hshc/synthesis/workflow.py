"""Synthesis workflows: monolithic supcon and the paper's modular Algorithm 1.

:func:`modular` follows Algorithm 1 of Ju & Son: for every specification K_i it builds
the local plant G_sub,i (the components that share events with K_i), computes the
supremal controllable sublanguage S_i, checks K_i itself for controllability and
nonblocking w.r.t. G_sub,i, and uses K_i directly when it passes (after checking that
its closed loop equals S_i, Step 8).  The supervisors are then checked for
nonconflict with the whole plant and compared with the centralized supervisor.
Every step is logged as one TCT-style line.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hshc.des import (
    DEFAULT_MAX_STATES,
    AlphabetError,
    Automaton,
    ControlTable,
    Counterexample,
    blocking_witness,
    condat,
    controllability_counterexample,
    is_nonblocking,
    language_equal,
    supcon,
    supcon_with_data,
    supreduce,
    sync,
)
from hshc.des.control import SUPREDUCE_MAX_STATES
from hshc.errors import HshcError

__all__ = [
    "Check",
    "EXPLICIT",
    "EXPLICIT_UP_TO",
    "THEOREM",
    "SpecInput",
    "SpecResult",
    "SynthesisError",
    "SynthesisResult",
    "modular",
    "monolithic",
    "verified_supervisors",
    "quick",
    "supervisor_name",
    "spec_name",
]

Progress = Callable[[str], None]

#: Method name of checks decided on the explicit product of the team.
EXPLICIT = "explicit product"

#: Why modular = centralized follows from nonconflict (cited in reports).
THEOREM = (
    "theorem: nonconflicting local modular supervisors S_i = supC(K_i, G_sub,i) of a "
    "product system give L(G || S_1 || ... || S_n) = supC(K_1 || ... || K_n, G) "
    "(Wonham & Ramadge 1988; de Queiroz & Cury 2000)"
)

#: ``method='auto'`` decides everything on the explicit product up to this many plant
#: states (the paper's team up to 6 UGVs) and uses the symmetry reduction beyond.
EXPLICIT_UP_TO = 25_000


class SynthesisError(HshcError, ValueError):
    """The inputs of a synthesis run do not fit together (the message says how)."""


@dataclass(frozen=True)
class SpecInput:
    """A specification to synthesize for: its name (``H_A1``), automaton and policies."""

    name: str
    automaton: Automaton
    policies: tuple[str, ...] = ()


@dataclass(frozen=True)
class Check:
    """One verdict of a synthesis run and the method that proved it.

    Attributes
    ----------
    name : str
        What was checked (``controllable``, ``nonblocking``, ``supervisor``,
        ``nonconflicting``, ``modular = centralized``).
    subject : str
        What it was checked for (``K_A1``, ``S_A1``, the team).
    holds : bool or None
        The verdict (None: not decided).
    method : str
        How: :data:`EXPLICIT`, a symmetry reduction, a theorem.
    witness : tuple of str, optional
        A shortest team string showing a failure.
    """

    name: str
    subject: str
    holds: bool | None
    method: str
    witness: tuple[str, ...] | None = None

    def as_json(self) -> dict[str, Any]:
        d: dict[str, Any] = {"check": self.name, "subject": self.subject, "holds": self.holds,
                             "method": self.method}
        if self.witness is not None:
            d["witness"] = list(self.witness)
        return d


@dataclass
class SpecResult:
    """What Algorithm 1 found for one specification."""

    name: str
    policies: tuple[str, ...]
    spec: Automaton
    local_plant: list[str]
    local_size: tuple[int, int]
    controllable_as_given: bool
    nonblocking_as_given: bool
    counterexample: Counterexample | None
    supcon: Automaton
    used: str
    supervisor: Automaton
    control_data: dict[str, frozenset[str]]
    reduced: Automaton | None
    direct_matches_supcon: bool | None
    method: str = EXPLICIT
    supervisor_size: tuple[int, int] | None = None
    on_quotient: bool = False

    @property
    def size(self) -> tuple[int, int]:
        """States and transitions of the supervisor over the team's events."""
        if self.supervisor_size is not None:
            return self.supervisor_size
        return self.supervisor.n_states, self.supervisor.n_transitions

    @property
    def k_name(self) -> str:
        return spec_name(self.name)

    @property
    def s_name(self) -> str:
        return supervisor_name(self.name)


@dataclass
class SynthesisResult:
    """The outcome of a synthesis run, ready for reports and files."""

    system: str
    mode: str
    components: list[Automaton]
    specs: list[SpecResult]
    plant_size: tuple[int, int] | None
    nonconflicting: bool
    modular_equals_centralized: bool | None
    centralized: Automaton | None
    log: list[str] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    method: str = EXPLICIT
    groups: list = field(default_factory=list)
    central_size: tuple[int, int] | None = None
    conflict_witness: tuple[str, ...] | None = None
    form: str = "team"
    central_data: ControlTable | None = None

    @property
    def empty_supervisors(self) -> list[str]:
        """Names of the supervisors that are empty (no behaviour satisfies the spec)."""
        if self.mode == "monolithic":
            return [self.centralized.name] if self.centralized.is_empty else []
        return [r.s_name for r in self.specs if r.supervisor.is_empty]

    @property
    def warnings(self) -> list[str]:
        """The bad verdicts, one sentence each (``hshc synth --strict`` exits 1 on any)."""
        out = [f"supervisor {s} is empty: no controllable, nonblocking behaviour satisfies "
               "its specification (the robots may do nothing)" for s in self.empty_supervisors]
        if not self.nonconflicting and not self.empty_supervisors:
            out.append("the supervised plant is blocking (the supervisors conflict)"
                       if self.mode == "modular" else "the supervised plant is blocking")
        if self.modular_equals_centralized is False:
            out.append("the modular supervisors allow less than the centralized supervisor")
        return out

    @property
    def supervisors(self) -> list:
        """The supervisors to run: one per spec (modular) or the centralized one.

        Supervisors computed on a symmetry quotient (:attr:`SpecResult.on_quotient`) come
        as :class:`hshc.des.symmetry.SymmetricSupervisor` (``enabled(event)``,
        ``execute(event)`` over team events); all others as :class:`Automaton`.
        """
        if self.mode == "monolithic":
            return [self.centralized]
        from hshc.des.symmetry import SymmetricSupervisor

        return [SymmetricSupervisor(r.supervisor, self.groups) if r.on_quotient
                else r.supervisor for r in self.specs]


def spec_name(name: str) -> str:
    """``H_A1`` -> ``K_A1`` (the legal language); other names get a ``K_`` prefix."""
    return "K_" + name[2:] if name.startswith("H_") else f"K_{name}"


def supervisor_name(name: str) -> str:
    """``H_A1`` -> ``S_A1``; other names get an ``S_`` prefix."""
    return "S_" + name[2:] if name.startswith("H_") else f"S_{name}"


def _size(a: Automaton) -> str:
    return f"({a.n_states},{a.n_transitions})"


def _upper(name: str) -> str:
    return name.upper().replace(".", "_")


def local_plant(components: Sequence[Automaton], spec: Automaton) -> list[Automaton]:
    """The components that share at least one event with ``spec`` (Algorithm 1, Step 1)."""
    ev = spec.event_set
    return [c for c in components if c.event_set & ev]


def _quiet(_: str) -> None:
    return None


class _Log(list):
    """The run's log; every line is also reported to ``progress`` (sizes as they come)."""

    def __init__(self, progress: Progress) -> None:
        super().__init__()
        self.progress = progress

    def append(self, line: str) -> None:
        super().append(line)
        self.progress(line)


def _one_spec(
    components: Sequence[Automaton], s: SpecInput, log: list[str], max_states: int,
    reduce: bool = True, sub: list[Automaton] | None = None,
) -> SpecResult:
    K = s.automaton.renamed(spec_name(s.name))
    sub = local_plant(components, K) if sub is None else sub
    if not sub:
        raise AlphabetError(
            f"specification {s.name!r} shares no event with any plant component "
            f"(its events: {', '.join(K.events) or 'none'})"
        )
    gname = "G_SUB_" + spec_name(s.name)[2:]
    G = sync(*sub, name=gname, max_states=max_states)
    log.append(f"{K.name} = Create({s.name})  {_size(K)}")
    log.append(f"{gname} = Sync({','.join(_upper(c.name) for c in sub)})  {_size(G)}")
    sname = supervisor_name(s.name)
    S = supcon(sub, K, name=sname, max_states=max_states)
    log.append(f"{sname} = Supcon({gname},{K.name})  {_size(S)}")
    cex = controllability_counterexample(sub, K, max_states=max_states)
    closed = sync(*sub, K, name=f"{gname}_{K.name}", max_states=max_states)
    nonblocking = is_nonblocking(closed)
    log.append(f"{K.name}DAT = Condat({gname},{K.name})  "
               f"{'Controllable.' if cex is None else 'Uncontrollable.'}")
    log.append(f"{'true' if nonblocking else 'false'} = Nonblocking(Sync({gname},{K.name}))")
    direct_ok = None
    if cex is None and nonblocking:
        direct_ok = language_equal(closed, S)
        log.append(f"{'true' if direct_ok else 'false'} = Langequal(Sync({gname},{K.name}),"
                   f"{sname})")
    if direct_ok:
        used, sup = "direct", K.renamed(sname)
        log.append(f"{sname} = Edit({K.name})  {_size(sup)}")
    else:
        used, sup = "supcon", S
    data = condat(sub, sup) if not sup.is_empty else {}
    log.append(f"{sname}DAT = Condat({gname},{sname})  Controllable.")
    reduced = None
    if reduce and used == "supcon" and not sup.is_empty and sup.n_states <= SUPREDUCE_MAX_STATES:
        reduced = supreduce(sub, sup, name=f"{sname}_RED")
        log.append(f"{sname}_RED = Supreduce({gname},{sname},{sname}DAT)  {_size(reduced)}")
    return SpecResult(
        name=s.name, policies=tuple(s.policies), spec=K, local_plant=[c.name for c in sub],
        local_size=(G.n_states, G.n_transitions), controllable_as_given=cex is None,
        nonblocking_as_given=nonblocking, counterexample=cex, supcon=S, used=used,
        supervisor=sup, control_data=data, reduced=reduced, direct_matches_supcon=direct_ok,
    )


def _check_names(specs: Sequence[SpecInput]) -> None:
    """Two specs must not share a supervisor name: their output files would collide."""
    owner: dict[str, str] = {}
    for s in specs:
        sup = supervisor_name(s.name)
        if sup in owner:
            if owner[sup] == s.name:
                raise SynthesisError(f"two specifications are named {s.name!r}")
            raise SynthesisError(f"specifications {owner[sup]!r} and {s.name!r} both give "
                                 f"supervisor {sup!r}; rename one")
        owner[sup] = s.name


def _plant_lines(components: Sequence[Automaton], log: list[str], max_states: int):
    for c in components:
        log.append(f"{_upper(c.name)} = Create({c.name})  {_size(c)}")
    names = ",".join(_upper(c.name) for c in components)
    plant = sync(*components, name="PLANT", max_states=max_states, state_names=False)
    log.append(f"PLANT = Sync({names})  {_size(plant)}")
    return plant


def _spec_checks(r: SpecResult, method: str) -> list[Check]:
    """The three verdicts of Algorithm 1 for one specification."""
    cex = r.counterexample
    out = [Check("controllable", r.k_name, r.controllable_as_given, method,
                 None if cex is None else (*cex.string, cex.event)),
           Check("nonblocking", r.k_name, r.nonblocking_as_given, method)]
    how = (f"{method}: Langequal(Sync(G_sub,{r.k_name}),Supcon)" if r.used == "direct"
           else f"{method}: Supcon (controllable and nonblocking by construction)")
    out.append(Check("supervisor controllable and nonblocking", r.s_name, True, how))
    return out


def modular(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    *,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
    reduce: bool = True,
    centralized: bool = True,
    method: str = "auto",
    groups: Mapping[str, Sequence[str]] | None = None,
) -> SynthesisResult:
    """Modular synthesis (Algorithm 1) with nonconflict and centralized comparison.

    Parameters
    ----------
    system : str
        Name for reports.
    components : sequence of Automaton
        Plant components (robot instances).
    specs : sequence of SpecInput
        Specifications over the components' events.
    max_states : int
        Limit for every product.
    progress : callable, optional
        Called with a short message before each step.
    reduce : bool
        Also compute the reduced supervisor (:func:`~hshc.des.supreduce`) of each
        supcon result, for the report.
    centralized : bool
        Also compute the centralized supervisor and compare it with the modular
        closed loop (a cross-check for the report; the simulator skips it).  Without
        it, ``centralized`` and ``modular_equals_centralized`` of the result are
        ``None`` -- unless the supervisors are nonconflicting and the symmetry method
        runs, where the equality follows from :data:`THEOREM`.
    method : {'auto', 'explicit', 'symmetric'}
        ``explicit``: every product over the team's own states.  ``symmetric``: groups
        of identical instances that every specification treats alike are replaced by
        counter automata (:mod:`hshc.des.symmetry`; exact).  ``auto``: explicit up to
        :data:`EXPLICIT_UP_TO` plant states, symmetric beyond when possible.
    groups : mapping, optional
        Candidate groups of instances (a system's ``groups``); by default every set of
        identical components.

    Raises
    ------
    SynthesisError
        ``method='symmetric'`` but no group can be reduced (the message says why).
    """
    _check_names(specs)
    if method not in ("auto", "explicit", "symmetric"):
        raise SynthesisError(f"method {method!r}: expected 'auto', 'explicit' or 'symmetric'")
    space = math.prod(max(c.n_states, 1) for c in components)
    if method == "symmetric" or (method == "auto" and space > EXPLICIT_UP_TO):
        from .symmetric import modular_symmetric, reducible_groups

        found, why = reducible_groups(components, specs, groups)
        if found:
            return modular_symmetric(system, components, specs, found, max_states=max_states,
                                     progress=progress, centralized=centralized)
        if method == "symmetric":
            raise SynthesisError(f"method 'symmetric': {why}")
        progress(f"no symmetry reduction ({why}); exploring the explicit product")
    return _modular_explicit(system, components, specs, max_states=max_states,
                             progress=progress, reduce=reduce, centralized=centralized)


def _modular_explicit(
    system: str, components: Sequence[Automaton], specs: Sequence[SpecInput], *,
    max_states: int, progress: Progress, reduce: bool, centralized: bool,
) -> SynthesisResult:
    log: list[str] = _Log(progress)
    progress(f"composing the plant ({len(components)} components, "
             f"up to {math.prod(max(c.n_states, 1) for c in components):,} states)")
    plant = _plant_lines(components, log, max_states)
    results = []
    for s in specs:
        progress(f"synthesizing {supervisor_name(s.name)}")
        results.append(_one_spec(components, s, log, max_states, reduce))
    checks = [c for r in results for c in _spec_checks(r, EXPLICIT)]
    sups = [r.supervisor for r in results]
    progress(f"checking nonconflict: Sync(PLANT ({plant.n_states:,} states), "
             f"{len(sups)} supervisors)")
    loop = sync(*components, *sups, name="MODULAR", max_states=max_states, state_names=False)
    nonconf = not loop.is_empty and is_nonblocking(loop)
    witness = None if nonconf or loop.is_empty else blocking_witness(loop)
    log.append(f"{'true' if nonconf else 'false'} = Nonconflict(PLANT,"
               f"{','.join(r.s_name for r in results)})")
    checks.append(Check("nonconflicting", "PLANT," + ",".join(r.s_name for r in results),
                        nonconf, EXPLICIT, witness))
    central, equal = None, None
    if centralized:
        progress(f"computing the centralized supervisor over {plant.n_states:,} plant states")
        ks = [r.spec for r in results]
        central = supcon(list(components), ks, name="S", max_states=max_states,
                         state_names=False)
        log.append(f"S = Supcon(PLANT,{'&'.join(k.name for k in ks)})  {_size(central)}")
        equal = language_equal(loop, central)
        log.append(f"{'true' if equal else 'false'} = Langequal(Sync(PLANT,"
                   f"{','.join(r.s_name for r in results)}),S)")
        checks.append(Check("modular = centralized", "Sync(PLANT,S_*) vs S", equal,
                            f"{EXPLICIT}: Langequal(Sync(PLANT,S_*),Supcon(PLANT,K_*))"))
        if nonconf:
            checks.append(Check("modular = centralized", "Sync(PLANT,S_*) vs S", True, THEOREM))
    return SynthesisResult(
        system=system, mode="modular", components=list(components), specs=results,
        plant_size=(plant.n_states, plant.n_transitions), nonconflicting=nonconf,
        modular_equals_centralized=equal, centralized=central, log=log, checks=checks,
        central_size=None if central is None else (central.n_states, central.n_transitions),
        conflict_witness=witness,
    )


def verified_supervisors(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    *,
    groups: Mapping[str, Sequence[str]] | None = None,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
) -> list:
    """The modular supervisors of Algorithm 1, verified nonconflicting, for execution.

    Only what running the team needs (no reduced supervisors, no centralized
    comparison -- for nonconflicting supervisors it follows from :data:`THEOREM`), with
    ``method='auto'``: 1 UAV + 10 UGVs takes about 1.5 s.

    Parameters
    ----------
    system : str
        Name for messages.
    components, specs
        As for :func:`modular` (a :class:`hshc.model.System`'s ``components`` and its
        ``specs`` as :class:`SpecInput`).
    groups : mapping, optional
        The system's groups (``System.groups``), so that identical robots are reduced.

    Returns
    -------
    list
        One per specification, in order: an :class:`Automaton` over team events, or --
        for a supervisor computed on a symmetry quotient -- a
        :class:`hshc.des.symmetry.SymmetricSupervisor` (``enabled(event)``,
        ``execute(event)``, ``reset()``, ``state_name()``).

    Raises
    ------
    SynthesisError
        If the supervisors conflict (the message gives a shortest witness string) or a
        supervisor is empty.
    """
    res = modular(system, components, specs, max_states=max_states, progress=progress,
                  reduce=False, centralized=False, method="auto", groups=groups)
    empty = [r.s_name for r in res.specs if r.supervisor.is_empty]
    if empty:
        raise SynthesisError(f"{system}: supervisor {empty[0]} is empty (no controllable "
                             "nonblocking behaviour satisfies its specification)")
    if not res.nonconflicting:
        w = " ".join(res.conflict_witness or ()) or "ε"
        raise SynthesisError(f"{system}: the modular supervisors conflict; after {w} no "
                             "marked state can be reached")
    return res.supervisors


def monolithic(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    *,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
    name: str = "SUPER",
) -> SynthesisResult:
    """One supervisor for the whole plant under the conjunction of all specifications."""
    _check_names(specs)
    log: list[str] = _Log(progress)
    progress("composing the plant")
    plant = _plant_lines(components, log, max_states)
    results = []
    for s in specs:
        K = s.automaton.renamed(spec_name(s.name))
        log.append(f"{K.name} = Create({s.name})  {_size(K)}")
        cex = controllability_counterexample(list(components), K, max_states=max_states)
        closed = sync(*components, K, max_states=max_states, state_names=False)
        results.append(SpecResult(
            name=s.name, policies=tuple(s.policies), spec=K,
            local_plant=[c.name for c in components], local_size=(plant.n_states,
                                                                  plant.n_transitions),
            controllable_as_given=cex is None, nonblocking_as_given=is_nonblocking(closed),
            counterexample=cex, supcon=K, used="supcon", supervisor=K, control_data={},
            reduced=None, direct_matches_supcon=None,
        ))
    progress("synthesizing the monolithic supervisor")
    ks = [r.spec for r in results]
    S, data = supcon_with_data(list(components), ks, name=name, max_states=max_states)
    log.append(f"{name} = Supcon(PLANT,{'&'.join(k.name for k in ks)})  {_size(S)}")
    log.append(f"{name}DAT = Condat(PLANT,{name})  Controllable.")
    return SynthesisResult(
        system=system, mode="monolithic", components=list(components), specs=results,
        plant_size=(plant.n_states, plant.n_transitions),
        nonconflicting=not S.is_empty,  # supcon's result is trim: nonblocking unless empty
        modular_equals_centralized=None, centralized=S, log=log, central_data=data,
    )


def quick(
    plants: Sequence[Automaton],
    specs: Sequence[Automaton],
    *,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
) -> SynthesisResult:
    """The quick form (``hshc synth --plant ... --spec ...``): monolithic synthesis.

    Every specification is checked against the whole plant as the team form checks it
    (controllable and nonblocking as given, with a shortest witness), then one
    supervisor ``SUPER`` is computed for their conjunction.

    Raises
    ------
    SynthesisError
        Two inputs have the same name, or no specification is given.
    """
    if not specs:
        raise SynthesisError("the quick form needs at least one --spec")
    names = [a.name for a in [*plants, *specs]]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SynthesisError(f"two inputs are both named {dup[0]!r}; names must be distinct")
    res = monolithic("quick form", plants, [SpecInput(k.name, k) for k in specs],
                     max_states=max_states, progress=progress)
    res.form = "quick"
    return res
