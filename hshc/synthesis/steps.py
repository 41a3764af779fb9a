"""The steps of Algorithm 1 and their results: the per-specification step (local plant,
supcon, the verdicts of K_i as given), the result types and the names of supervisors
and legal languages.  :mod:`hshc.synthesis.workflow` (explicit products) and
:mod:`hshc.synthesis.symmetric` (symmetry quotients) both build on it, so neither
imports the other.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hshc.des import (
    AlphabetError,
    Automaton,
    Counterexample,
    condat,
    controllability_counterexample,
    is_nonblocking,
    language_equal,
    supcon,
    supreduce,
    sync,
)
from hshc.des.control import SUPREDUCE_MAX_STATES
from hshc.errors import HshcError

__all__ = ["Check", "EXPLICIT", "EXPLICIT_UP_TO", "THEOREM", "Progress", "SpecInput",
           "SpecResult", "SynthesisError", "SynthesisResult", "local_plant", "spec_name",
           "supervisor_name"]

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
    log.append(f"{K.name} = Condat({gname},{K.name})  "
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
