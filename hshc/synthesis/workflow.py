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
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from hshc.des import (
    DEFAULT_MAX_STATES,
    Automaton,
    blocking_witness,
    controllability_counterexample,
    is_nonblocking,
    language_equal,
    supcon,
    supcon_with_data,
    sync,
)

from .results import (
    EXPLICIT,
    EXPLICIT_UP_TO,
    THEOREM,
    Check,
    ModularResult,
    MonolithicResult,
    Progress,
    SpecInput,
    SpecResult,
    SpecVerdict,
    SymmetricResult,
    SynthesisError,
    SynthesisResult,
    spec_name,
    supervisor_name,
    theorem_condition,
)
from .steps import (
    _check_names,
    _Log,
    _minimal_conflict,
    _one_spec,
    _plant_lines,
    _quiet,
    _size,
    _spec_checks,
)
from .symmetric import modular_symmetric, reducible_groups

if TYPE_CHECKING:
    from hshc.model import System

__all__ = [
    "Check",
    "EXPLICIT",
    "EXPLICIT_UP_TO",
    "THEOREM",
    "ModularResult",
    "MonolithicResult",
    "SpecInput",
    "SpecResult",
    "SpecVerdict",
    "SymmetricResult",
    "SynthesisError",
    "SynthesisResult",
    "modular",
    "monolithic",
    "runnable_supervisors",
    "synthesize",
    "verified_supervisors",
    "quick",
    "supervisor_name",
    "spec_name",
]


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
) -> ModularResult:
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
        ``None`` -- unless the supervisors are nonconflicting, the symmetry method
        runs and :func:`theorem_condition` holds, where the equality follows from
        :data:`THEOREM`.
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
        found, why = reducible_groups(components, specs, groups)
        if found:
            return modular_symmetric(
                system,
                components,
                specs,
                found,
                max_states=max_states,
                progress=progress,
                centralized=centralized,
            )
        if method == "symmetric":
            raise SynthesisError(f"method 'symmetric': {why}")
        progress(f"no symmetry reduction ({why}); exploring the explicit product")
    return _modular_explicit(
        system,
        components,
        specs,
        max_states=max_states,
        progress=progress,
        reduce=reduce,
        centralized=centralized,
    )


def _modular_explicit(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    *,
    max_states: int,
    progress: Progress,
    reduce: bool,
    centralized: bool,
) -> ModularResult:
    log: list[str] = _Log(progress)
    progress(
        f"composing the plant ({len(components)} components, "
        f"up to {math.prod(max(c.n_states, 1) for c in components):,} states)"
    )
    plant = _plant_lines(components, log, max_states)
    results = []
    for s in specs:
        progress(f"synthesizing {supervisor_name(s.name)}")
        results.append(_one_spec(components, s, log, max_states, reduce))
    checks = [c for r in results for c in _spec_checks(r, EXPLICIT)]
    sups = [r.supervisor for r in results]
    progress(
        f"checking nonconflict: Sync(PLANT ({plant.n_states:,} states), {len(sups)} supervisors)"
    )
    loop = sync(*components, *sups, name="MODULAR", max_states=max_states, state_names=False)
    nonconf = not loop.is_empty and is_nonblocking(loop)
    witness = None if nonconf or loop.is_empty else blocking_witness(loop)
    log.append(
        f"{'true' if nonconf else 'false'} = Nonconflict(PLANT,"
        f"{','.join(r.s_name for r in results)})"
    )
    checks.append(
        Check(
            "nonconflicting",
            "PLANT," + ",".join(r.s_name for r in results),
            nonconf,
            EXPLICIT,
            witness,
        )
    )
    culprits: tuple[str, ...] = ()
    culprit_witness = None
    if witness is not None and len(sups) > 1:
        progress("finding a minimal set of conflicting specifications")
        keep, culprit_witness = _minimal_conflict(components, sups, max_states)
        culprits = tuple(results[j].name for j in keep)
        log.append(
            f"false = Nonconflict(PLANT,{','.join(results[j].s_name for j in keep)})  "
            "minimal: without any one of them the rest are nonconflicting"
        )
        if len(keep) < len(sups):
            checks.append(
                Check(
                    "conflicting (a minimal set)",
                    "PLANT," + ",".join(results[j].s_name for j in keep),
                    True,
                    f"{EXPLICIT}; without any one of them the rest are nonconflicting",
                    culprit_witness,
                )
            )
    central, equal = None, None
    if centralized:
        progress(f"computing the centralized supervisor over {plant.n_states:,} plant states")
        ks = [r.spec for r in results]
        central = supcon(list(components), ks, name="S", max_states=max_states, state_names=False)
        log.append(f"S = Supcon(PLANT,{'&'.join(k.name for k in ks)})  {_size(central)}")
        equal = language_equal(loop, central)
        log.append(
            f"{'true' if equal else 'false'} = Langequal(Sync(PLANT,"
            f"{','.join(r.s_name for r in results)}),S)"
        )
        checks.append(
            Check(
                "modular = centralized",
                "Sync(PLANT,S_*) vs S",
                equal,
                f"{EXPLICIT}: Langequal(Sync(PLANT,S_*),Supcon(PLANT,K_*))",
            )
        )
        if nonconf and not theorem_condition(components, specs):
            checks.append(Check("modular = centralized", "Sync(PLANT,S_*) vs S", True, THEOREM))
    return ModularResult(
        system=system,
        mode="modular",
        components=list(components),
        specs=results,
        plant_size=(plant.n_states, plant.n_transitions),
        nonconflicting=nonconf,
        modular_equals_centralized=equal,
        centralized=central,
        log=log,
        checks=checks,
        central_size=None if central is None else (central.n_states, central.n_transitions),
        conflict_witness=witness,
        conflict_specs=culprits,
        conflict_specs_witness=culprit_witness,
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
    max_states : int
        Limit for every product.
    progress : callable, optional
        Receives one line per step.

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
    res = modular(
        system,
        components,
        specs,
        max_states=max_states,
        progress=progress,
        reduce=False,
        centralized=False,
        method="auto",
        groups=groups,
    )
    return runnable_supervisors(res)


def runnable_supervisors(res: SynthesisResult) -> list[Any]:
    """The supervisors of a run, for execution, once they are known to be runnable.

    Parameters
    ----------
    res : SynthesisResult
        From :func:`synthesize` (any mode).

    Returns
    -------
    list
        :attr:`SynthesisResult.supervisors`: an :class:`Automaton` per specification
        (modular), a :class:`hshc.des.symmetry.SymmetricSupervisor` for one computed on
        a symmetry quotient, or the one monolithic supervisor.

    Raises
    ------
    SynthesisError
        If a supervisor is empty, or the modular supervisors conflict (the message
        gives a shortest witness string).
    """
    empty = res.empty_supervisors
    if empty:
        raise SynthesisError(
            f"{res.system}: supervisor {empty[0]} is empty (no controllable "
            "nonblocking behaviour satisfies its specification)"
        )
    if not res.nonconflicting:
        w = " ".join(res.conflict_witness or ()) or "ε"
        raise SynthesisError(
            f"{res.system}: the modular supervisors conflict; after {w} no "
            "marked state can be reached"
        )
    return res.supervisors


def monolithic(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    *,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
    name: str = "SUPER",
) -> MonolithicResult:
    """One supervisor for the whole plant under the conjunction of all specifications.

    Parameters
    ----------
    system : str
    components : Sequence[Automaton]
        The plant components (robot instances).
    specs : Sequence[SpecInput]
        The bound specifications.
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).
    progress : Progress, optional
        Receives one line per step.
    name : str, optional
    """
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
        results.append(
            SpecVerdict(
                name=s.name,
                policies=tuple(s.policies),
                spec=K,
                local_plant=[c.name for c in components],
                local_size=(plant.n_states, plant.n_transitions),
                controllable_as_given=cex is None,
                nonblocking_as_given=is_nonblocking(closed),
                counterexample=cex,
            )
        )
    progress("synthesizing the monolithic supervisor")
    ks = [r.spec for r in results]
    S, data = supcon_with_data(list(components), ks, name=name, max_states=max_states)
    log.append(f"{name} = Supcon(PLANT,{'&'.join(k.name for k in ks)})  {_size(S)}")
    log.append(f"{name}DAT = Condat(PLANT,{name})  Controllable.")
    return MonolithicResult(
        system=system,
        mode="monolithic",
        components=list(components),
        specs=results,
        plant_size=(plant.n_states, plant.n_transitions),
        nonconflicting=not S.is_empty,  # supcon's result is trim: nonblocking unless empty
        modular_equals_centralized=None,
        centralized=S,
        log=log,
        central_data=data,
    )


def quick(
    plants: Sequence[Automaton],
    specs: Sequence[Automaton],
    *,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
) -> MonolithicResult:
    """The quick form (``hshc synth --plant ... --spec ...``): monolithic synthesis.

    Every specification is checked against the whole plant as the team form checks it
    (controllable and nonblocking as given, with a shortest witness), then one
    supervisor ``SUPER`` is computed for their conjunction.

    Parameters
    ----------
    plants : Sequence[Automaton]
    specs : Sequence[Automaton]
        The bound specifications.
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).
    progress : Progress, optional
        Receives one line per step.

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
    res = monolithic(
        "quick form",
        plants,
        [SpecInput(k.name, k) for k in specs],
        max_states=max_states,
        progress=progress,
    )
    res.form = "quick"
    return res


def synthesize(
    system: System,
    *,
    mode: str | None = None,
    method: str = "auto",
    reduce: bool = True,
    centralized: bool = True,
    max_states: int = DEFAULT_MAX_STATES,
    progress: Progress = _quiet,
) -> ModularResult | MonolithicResult:
    """Synthesize supervisors for a loaded system: the one entry point of every command.

    ``hshc synth`` (the report), ``hshc simulate`` (execution, with
    :func:`runnable_supervisors`) and ``hshc review`` call this; it binds the system's
    specifications as :class:`SpecInput` and runs :func:`modular` or
    :func:`monolithic`.

    Parameters
    ----------
    system : hshc.model.System
        From :func:`hshc.model.load_system`.
    mode : {'modular', 'monolithic'}, optional
        Overrides the system file's ``synthesis.mode``.
    method : {'auto', 'explicit', 'symmetric'}
        How the modular run decides its checks (see :func:`modular`); ignored in
        monolithic mode.
    reduce : bool
        Modular: also compute each supervisor's reduced form (for the report).
    centralized : bool
        Modular: also compute the centralized supervisor and compare.
    max_states : int
        Limit for every product.
    progress : callable, optional
        Receives one line per step.

    Returns
    -------
    ModularResult or MonolithicResult
        A :class:`SymmetricResult` (a :class:`ModularResult`) when the run was decided
        on a symmetry quotient.

    Raises
    ------
    SynthesisError
        For an unknown mode or method, or specifications whose supervisors would share
        a name.

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> root = Path(__file__).resolve().parents[2]
    >>> res = synthesize(load_system(root / "models/factory/factory.yaml"))
    >>> type(res).__name__, res.nonconflicting
    ('ModularResult', True)
    """
    specs = [SpecInput(s.name, s.automaton, tuple(s.policies)) for s in system.specs]
    chosen = mode or system.mode
    res: ModularResult | MonolithicResult
    if chosen == "monolithic":
        res = monolithic(
            system.name, system.components, specs, max_states=max_states, progress=progress
        )
    elif chosen != "modular":
        raise SynthesisError(f"mode {chosen!r}: expected 'modular' or 'monolithic'")
    else:
        res = _modular_of(system, specs, max_states, progress, reduce, centralized, method)
    roles = {s.name: s.roles for s in system.specs}
    for r in res.specs:
        r.roles = roles.get(r.name, ())
    res.observation = {r: dict(v) for r, v in system.observation.items()}
    return res


def _modular_of(
    system: System,
    specs: list[SpecInput],
    max_states: int,
    progress: Progress,
    reduce: bool,
    centralized: bool,
    method: str,
) -> ModularResult:
    return modular(
        system.name,
        system.components,
        specs,
        max_states=max_states,
        progress=progress,
        reduce=reduce,
        centralized=centralized,
        method=method,
        groups=system.groups,
    )
