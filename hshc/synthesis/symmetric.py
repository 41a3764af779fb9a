"""Algorithm 1 on the symmetry quotient of a team of identical robots.

:func:`modular_symmetric` replaces every reducible group of identical instances by its
counter automaton (:mod:`hshc.des.symmetry`) and every specification by its lifted
form, then runs the same steps as the explicit workflow: local plants, supcon,
controllability and nonblocking of each K_i, the direct-use test of Step 8, the
nonconflict check of all supervisors (composed step by step, each step reported with
its size), and -- when asked -- the centralized supervisor on the quotient for the
modular = centralized comparison, which for nonconflicting supervisors also follows
from :data:`~hshc.synthesis.results.THEOREM`.  Witness strings are lifted back to team
events and sizes are given for the team (the sum of the orbits).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from hshc.des import (
    Automaton,
    Counterexample,
    blocking_witness,
    is_nonblocking,
    language_equal,
    supcon,
    sync,
)
from hshc.des.symmetry import (
    Group,
    SymmetryError,
    concretize,
    explicit_size,
    find_groups,
    lift_spec,
)

from .results import (
    EXPLICIT,
    THEOREM,
    Check,
    Progress,
    SpecInput,
    SpecResult,
    SymmetricResult,
    not_decided,
    spec_name,
    supervisor_name,
    theorem_condition,
)
from .steps import _minimal_conflict, _one_spec, _spec_checks, _upper

__all__ = ["modular_symmetric", "reducible_groups", "symmetry_method"]


def _sz(n: tuple[int, int]) -> str:
    return f"({n[0]},{n[1]})"


def reducible_groups(
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    candidates: Mapping[str, Sequence[str]] | None = None,
) -> tuple[list[Group], str]:
    """The groups every specification treats alike, and why others were dropped.

    Parameters
    ----------
    components : Sequence[Automaton]
        The plant components (robot instances).
    specs : Sequence[SpecInput]
        The bound specifications.
    candidates : Mapping[str, Sequence[str]] | None, optional

    Returns
    -------
    (groups, reason)
        ``reason`` explains an empty or partial result ('' when nothing was dropped).
    """
    groups = find_groups(components, candidates)
    if not groups:
        return [], "no two instances have the same automaton"
    why = ""
    while groups:
        try:
            for s in specs:
                lift_spec(s.automaton, groups)
            return groups, why
        except SymmetryError as err:
            bad = next(g for g in groups if f"group {g.name!r}" in str(err))
            groups = [g for g in groups if g is not bad]
            why = str(err)
    return [], why


def symmetry_method(groups: Sequence[Group]) -> str:
    """The method name recorded for checks decided on the quotient.

    Parameters
    ----------
    groups : Sequence[Group]
        Groups of identical instances (the system's groups).
    """
    parts = []
    for g in groups:
        C = g.counter()[0]
        parts.append(
            f"{g.size} x {g.name} as {C.name}, {C.n_states:,} count states for "
            f"{g.template.n_states}^{g.size}"
        )
    return "symmetry reduction (" + "; ".join(parts) + ")"


def _lift_cex(c: Counterexample | None, groups: Sequence[Group]) -> Counterexample | None:
    if c is None:
        return None
    full = concretize((*c.string, c.event), groups)
    return Counterexample(full[:-1], full[-1], f"orbit {c.state}")


def _quotient_spec(
    qcomps: list[Automaton],
    s: SpecInput,
    groups: Sequence[Group],
    log: list[str],
    max_states: int,
    method: str,
    members: dict[str, tuple[str, ...]],
) -> SpecResult:
    lifted = SpecInput(s.name, lift_spec(s.automaton, groups), s.policies)
    ev = s.automaton.event_set
    touched = {
        g.counter()[0].name
        for g in groups
        if any(g.team_event(0, x) in ev for x in g.template.events)
    }
    sub = [c for c in qcomps if c.name in touched or c.event_set & lifted.automaton.event_set]
    r = _one_spec(qcomps, lifted, log, max_states, reduce=False, sub=sub)
    local = explicit_size(sync(*sub, state_names=False), groups)
    names = [m for c in r.local_plant for m in members.get(c, (c,))]
    on_quotient = r.used == "supcon" and any(
        c.name in {g.counter()[0].name for g in groups} for c in sub
    )
    if r.used == "direct":
        sup = s.automaton.renamed(supervisor_name(s.name))
        size = (sup.n_states, sup.n_transitions)
    else:
        sup = r.supervisor
        size = explicit_size(sup, groups) if on_quotient else (sup.n_states, sup.n_transitions)
    r.spec = s.automaton.renamed(spec_name(s.name))
    r.local_plant, r.local_size = names, local
    r.counterexample = _lift_cex(r.counterexample, groups)
    r.controllable_as_given = r.counterexample is None
    r.supervisor, r.supervisor_size, r.on_quotient = sup, size, on_quotient
    counted = {g.counter()[0].name for g in groups}
    r.method = method if any(c.name in counted for c in sub) else EXPLICIT
    return r


def _stepwise(
    parts: Sequence[Automaton],
    groups: Sequence[Group],
    max_states: int,
    progress: Progress,
    log: list[str],
) -> Automaton:
    """Synchronous composition one factor at a time, each step reported with its size."""
    A = parts[0]
    for P in parts[1:]:
        progress(f"nonconflict: Sync(<{A.n_states:,} orbit states>, {P.name} <{P.n_states:,}>)")
        A = sync(A, P, name="MODULAR", max_states=max_states, state_names=False)
        log.append(f"  step Sync(...,{P.name})  {_sz((A.n_states, A.n_transitions))} orbits")
    log.append(f"  closed loop  {_sz(explicit_size(A, groups))} team")
    return A


def modular_symmetric(
    system: str,
    components: Sequence[Automaton],
    specs: Sequence[SpecInput],
    groups: Sequence[Group],
    *,
    max_states: int,
    progress: Progress,
    centralized: bool = True,
) -> SymmetricResult:
    """Algorithm 1 for a team with reducible groups, decided exactly on the quotient.

    Parameters
    ----------
    system : str
        Name for reports.
    components : sequence of Automaton
        The team's components.
    specs : sequence of SpecInput
        Bound specifications; each must treat the members of every group alike.
    groups : sequence of Group
        From :func:`reducible_groups`.
    max_states : int
        Limit for every quotient product.
    progress : callable
        Receives one line per step, naming the product and its size.
    centralized : bool
        Also compute the centralized supervisor on the quotient and compare.

    Returns
    -------
    SymmetricResult
        Sizes and witnesses are the team's; supervisors that range over a group are
        quotient automata (``on_quotient``), run through
        :class:`~hshc.des.symmetry.SymmetricSupervisor`.
    """
    method = symmetry_method(groups)
    grouped = {m for g in groups for m in g.members}
    counters = [g.counter()[0] for g in groups]
    members = {g.counter()[0].name: g.members for g in groups}
    base = [c for c in components if c.name not in grouped]
    qcomps = base + counters
    log = [
        f"{_upper(c.name)} = Create({c.name})  {_sz((c.n_states, c.n_transitions))}"
        for c in components
    ]
    for g, C in zip(groups, counters, strict=True):
        progress(
            f"symmetry: {g.size} identical instances {g.members[0]}..{g.members[-1]} "
            f"-> {C.name} ({C.n_states:,} count states for "
            f"{g.template.n_states**g.size:,} combinations)"
        )
        log.append(
            f"{C.name} = Counter({','.join(_upper(m) for m in g.members)})  "
            f"{_sz((C.n_states, C.n_transitions))}  [symmetry quotient]"
        )
    progress(f"composing the plant quotient ({', '.join(c.name for c in qcomps)})")
    qplant = sync(*qcomps, name="PLANT", max_states=max_states, state_names=False)
    plant_size = explicit_size(qplant, groups)
    log.append(
        f"PLANT = Sync({','.join(_upper(c.name) for c in qcomps)})  "
        f"{_sz((qplant.n_states, qplant.n_transitions))} orbits, {_sz(plant_size)} team"
    )
    results = []
    for s in specs:
        progress(f"synthesizing {supervisor_name(s.name)} on the quotient")
        results.append(_quotient_spec(qcomps, s, groups, log, max_states, method, members))
    checks = [c for r in results for c in _spec_checks(r, r.method)]  # no group: explicit
    qsups = [
        lift_spec(r.supervisor, groups)
        if not r.on_quotient and r.used == "direct"
        else r.supervisor
        for r in results
    ]
    loop = _stepwise([qplant, *qsups], groups, max_states, progress, log)
    progress(f"nonconflict: nonblocking of the closed loop ({loop.n_states:,} orbit states)")
    nonconf = not loop.is_empty and is_nonblocking(loop)
    raw = None if nonconf or loop.is_empty else blocking_witness(loop)
    witness = None if raw is None else concretize(raw, groups)
    sups = ",".join(r.s_name for r in results)
    log.append(
        f"{'true' if nonconf else 'false'} = Nonconflict(PLANT,{sups})  "
        f"{_sz((loop.n_states, loop.n_transitions))} orbits"
    )
    checks.append(
        Check(
            "nonconflicting", f"PLANT,{sups}", nonconf, f"{method}, composed step by step", witness
        )
    )
    culprits: tuple[str, ...] = ()
    culprit_witness = None
    if raw is not None and len(qsups) > 1:
        progress("finding a minimal set of conflicting specifications")
        keep, qw = _minimal_conflict([qplant], qsups, max_states)
        culprits = tuple(results[j].name for j in keep)
        culprit_witness = None if qw is None else concretize(qw, groups)
        kept = ",".join(results[j].s_name for j in keep)
        log.append(
            f"false = Nonconflict(PLANT,{kept})  minimal: without any one of them the "
            "rest are nonconflicting"
        )
        if len(keep) < len(qsups):
            checks.append(
                Check(
                    "conflicting (a minimal set)",
                    f"PLANT,{kept}",
                    True,
                    f"{method}; without any one of them the rest are nonconflicting",
                    culprit_witness,
                )
            )
    central, equal, csize = None, None, None
    why_not = theorem_condition(components, specs)
    if nonconf and not why_not:
        equal = True
        checks.append(Check("modular = centralized", "Sync(PLANT,S_*) vs S", True, THEOREM))
    elif nonconf and not centralized:
        checks.append(
            Check("modular = centralized", "Sync(PLANT,S_*) vs S", None, not_decided(why_not))
        )
    if centralized:
        progress(f"centralized supervisor on the quotient ({qplant.n_states:,} plant orbits)")
        ks = [lift_spec(r.spec, groups) for r in results]
        central = supcon(qcomps, ks, name="S", max_states=max_states, state_names=False)
        csize = explicit_size(central, groups)
        log.append(
            f"S = Supcon(PLANT,{'&'.join(r.k_name for r in results)})  "
            f"{_sz((central.n_states, central.n_transitions))} orbits, {_sz(csize)} team"
        )
        same = language_equal(loop, central)
        log.append(
            f"{'true' if same else 'false'} = Langequal(Sync(PLANT,{sups}),S)  [on the quotient]"
        )
        checks.append(
            Check(
                "modular = centralized",
                "Sync(PLANT,S_*) vs S",
                same,
                f"{method}: Langequal(Sync(PLANT,S_*),Supcon(PLANT,K_*))",
            )
        )
        equal = same
    return SymmetricResult(
        system=system,
        mode="modular",
        components=list(components),
        specs=results,
        plant_size=plant_size,
        nonconflicting=nonconf,
        modular_equals_centralized=equal,
        centralized=central,
        log=log,
        checks=checks,
        method=method,
        groups=list(groups),
        central_size=csize,
        conflict_witness=witness,
        conflict_specs=culprits,
        conflict_specs_witness=culprit_witness,
    )
