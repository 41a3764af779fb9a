"""The values of a synthesis run: inputs, verdicts, results per mode, and their names.

:mod:`hshc.synthesis.workflow` and :mod:`hshc.synthesis.symmetric` build these;
:mod:`hshc.synthesis.report` and :mod:`hshc.review` read them.  Nothing here runs the
engine, so both workflows import this module and neither imports the other's
internals (no import cycle).

* :class:`SpecInput` -- a specification to synthesize for.
* :class:`SpecVerdict` -- what every mode finds for a specification as given
  (controllable, nonblocking, a shortest witness); the monolithic mode stops there.
* :class:`SpecResult` -- a :class:`SpecVerdict` plus the modular supervisor of that
  specification (Algorithm 1).
* :class:`SynthesisResult` and one subclass per mode: :class:`ModularResult`,
  :class:`SymmetricResult` (modular, decided on a symmetry quotient) and
  :class:`MonolithicResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hshc.des import Automaton, ControlTable, Counterexample
from hshc.des.symmetry import Group, SymmetricSupervisor
from hshc.errors import HshcError

__all__ = [
    "Check",
    "EXPLICIT",
    "EXPLICIT_UP_TO",
    "ModularResult",
    "MonolithicResult",
    "Progress",
    "SpecInput",
    "SpecResult",
    "SpecVerdict",
    "SymmetricResult",
    "SynthesisError",
    "SynthesisResult",
    "THEOREM",
    "not_decided",
    "theorem_condition",
    "spec_name",
    "supervisor_name",
]

Progress = Callable[[str], None]

#: Method name of checks decided on the explicit product of the team.
EXPLICIT = "explicit product"

#: Why modular = centralized follows from nonconflict (cited in reports, and only where
#: :func:`theorem_condition` found its condition to hold).
THEOREM = (
    "theorem: nonconflicting local modular supervisors S_i = supC(K_i, G_sub,i) of a "
    "product system give L(G || S_1 || ... || S_n) = supC(K_1 || ... || K_n, G) "
    "(Wonham & Ramadge 1988; de Queiroz & Cury 2000); its condition checked: no two "
    "components share an event (a product system) and every specification is over "
    "its local plant's events"
)


def theorem_condition(components: Sequence[Automaton], specs: Sequence[SpecInput]) -> str:
    """Why :data:`THEOREM` does not apply to a team, or ``''`` when its condition holds.

    The condition: the components' alphabets are pairwise disjoint (``G`` is a product
    system) and every event of every specification is an event of some component (so
    ``K_i = H_i || G_sub,i`` is a local specification of its local plant).

    Parameters
    ----------
    components : sequence of Automaton
        The team's components (not a quotient).
    specs : sequence of SpecInput
        The bound specifications.

    Examples
    --------
    >>> a = Automaton.from_lists("a", ["0"], ["x", "u"], [], "0")
    >>> b = Automaton.from_lists("b", ["0"], ["y", "u"], [], "0")
    >>> theorem_condition([a, b], [])
    "components 'a' and 'b' share event 'u' (not a product system)"
    """
    owner: dict[str, str] = {}
    for c in components:
        for e in c.events:
            if e in owner:
                return (
                    f"components {owner[e]!r} and {c.name!r} share event {e!r} "
                    "(not a product system)"
                )
            owner[e] = c.name
    for s in specs:
        extra = [e for e in s.automaton.events if e not in owner]
        if extra:
            return f"specification {s.name!r} has an event of no component ({extra[0]!r})"
    return ""


def not_decided(why: str) -> str:
    """The method of a ``modular = centralized`` check left undecided.

    Parameters
    ----------
    why : str
        Why the theorem does not apply (:func:`theorem_condition`).
    """
    return (
        f"not decided: the theorem does not apply ({why}) and the centralized "
        "supervisor was not computed"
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
        """The check as an entry of ``synthesis.json``'s ``checks``."""
        d: dict[str, Any] = {
            "check": self.name,
            "subject": self.subject,
            "holds": self.holds,
            "method": self.method,
        }
        if self.witness is not None:
            d["witness"] = list(self.witness)
        return d


@dataclass
class SpecVerdict:
    """What every mode finds for one specification as given.

    Attributes
    ----------
    name : str
        The specification's name (``H_A1``).
    policies : tuple of str
        The paper's policies it encodes.
    spec : Automaton
        The bound specification, named ``K_...`` (:func:`spec_name`).
    local_plant : list of str
        The components it was checked against (modular: its local plant G_sub;
        monolithic: the whole plant).
    local_size : tuple of int
        States and transitions of that plant.
    controllable_as_given, nonblocking_as_given : bool
        The verdicts of K itself.
    counterexample : Counterexample or None
        A shortest string after which the plant executes an uncontrollable event K
        forbids.
    method : str
        How the verdicts were decided (:data:`EXPLICIT` or a symmetry reduction).
    used : str
        How the specification is enforced; a monolithic run enforces every one through
        its single supcon (``synthesis.json`` ``specs[].used``).
    roles : tuple of (str, tuple of str)
        Roles of the specification bound to several instances (a group, ``all``) and
        their members (:attr:`hshc.model.Spec.roles`); the report explains them.
    """

    name: str
    policies: tuple[str, ...]
    spec: Automaton
    local_plant: list[str]
    local_size: tuple[int, int]
    controllable_as_given: bool
    nonblocking_as_given: bool
    counterexample: Counterexample | None
    method: str = EXPLICIT
    used: str = "supcon"
    roles: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @property
    def k_name(self) -> str:
        """The specification's name as a legal language (``K_A1``)."""
        return spec_name(self.name)

    @property
    def s_name(self) -> str:
        """The name of its modular supervisor (``S_A1``)."""
        return supervisor_name(self.name)


@dataclass(kw_only=True)
class SpecResult(SpecVerdict):
    """What Algorithm 1 found for one specification: its verdicts and its supervisor.

    Attributes
    ----------
    supcon : Automaton
        Supcon(G_sub, K).
    used : {'direct', 'supcon'}
        ``direct``: K itself is the supervisor (Step 8); ``supcon``: :attr:`supcon` is.
    supervisor : Automaton
        The supervisor (over the team's events, or over the quotient's when
        :attr:`on_quotient`).
    control_data : dict
        Disabled controllable events per supervisor state.
    reduced : Automaton or None
        Its reduced supervisor (same closed loop), when computed.
    direct_matches_supcon : bool or None
        Whether K's closed loop equals Supcon (None: K failed a check first).
    supervisor_size : tuple of int, optional
        States and transitions over the team's events, when it differs from
        :attr:`supervisor`'s own (quotient supervisors).
    on_quotient : bool
        Whether :attr:`supervisor` is an automaton of the symmetry quotient.
    """

    supcon: Automaton
    used: str
    supervisor: Automaton
    control_data: dict[str, frozenset[str]]
    reduced: Automaton | None
    direct_matches_supcon: bool | None
    supervisor_size: tuple[int, int] | None = None
    on_quotient: bool = False

    @property
    def size(self) -> tuple[int, int]:
        """States and transitions of the supervisor over the team's events."""
        if self.supervisor_size is not None:
            return self.supervisor_size
        return self.supervisor.n_states, self.supervisor.n_transitions


@dataclass
class SynthesisResult:
    """The outcome of a synthesis run, ready for reports and files.

    Every run returns one of the subclasses, one per mode: :class:`ModularResult`,
    :class:`SymmetricResult`, :class:`MonolithicResult`; :attr:`mode` (``modular`` or
    ``monolithic``) is what the reports print.
    """

    system: str
    mode: str
    components: list[Automaton]
    specs: list[Any]
    plant_size: tuple[int, int] | None
    nonconflicting: bool
    modular_equals_centralized: bool | None
    centralized: Automaton | None
    log: list[str] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    method: str = EXPLICIT
    groups: list[Group] = field(default_factory=list)
    central_size: tuple[int, int] | None = None
    conflict_witness: tuple[str, ...] | None = None
    form: str = "team"
    central_data: ControlTable | None = None
    conflict_specs: tuple[str, ...] = ()
    conflict_specs_witness: tuple[str, ...] | None = None
    #: the system's declared ``observation`` (robot -> heard team event -> link)
    observation: dict[str, dict[str, str]] = field(default_factory=dict)

    @property
    def central_empty(self) -> bool:
        """Whether the centralized supervisor was computed and is empty ``(0,0)``."""
        return self.central_size is not None and self.central_size[0] == 0

    @property
    def empty_supervisors(self) -> list[str]:
        """Names of the supervisors that are empty (no behaviour satisfies the spec)."""
        return [r.s_name for r in self.specs if r.supervisor.is_empty]

    @property
    def warnings(self) -> list[str]:
        """The bad verdicts, one sentence each (``hshc synth --strict`` exits 1 on any)."""
        out = [
            f"supervisor {s} is empty: no controllable, nonblocking behaviour satisfies "
            "its specification (the robots may do nothing)"
            for s in self.empty_supervisors
        ]
        if not self.nonconflicting and not self.empty_supervisors:
            if self.mode != "modular":
                out.append("the supervised plant is blocking")
            elif self.conflict_specs:
                w = " ".join(self.conflict_specs_witness or ()) or "ε"
                out.append(
                    "the supervised plant is blocking: specifications "
                    f"{_and(self.conflict_specs)} conflict (a minimal set; after {w} no "
                    "marked state can be reached)"
                )
            else:
                out.append("the supervised plant is blocking (the supervisors conflict)")
        if self.central_empty:
            # the modular closed loop then allows *more* (blocking strings): the
            # comparison's usual warning would say the opposite of what happened
            out.append(
                "the specifications together admit no nonblocking behaviour: the "
                "centralized supervisor S = Supcon(PLANT, "
                + "&".join(spec_name(r.name) for r in self.specs)
                + ") is empty (0,0)"
            )
        elif self.modular_equals_centralized is False:
            out.append("the modular supervisors allow less than the centralized supervisor")
        return out

    @property
    def supervisors(self) -> list[Any]:
        """The supervisors to run, in order (see the subclasses)."""
        return [r.supervisor for r in self.specs]


@dataclass
class ModularResult(SynthesisResult):
    """Algorithm 1 on the explicit product: one :class:`SpecResult` per specification.

    :attr:`supervisors` are the modular supervisors (:class:`Automaton`), one per
    specification; :attr:`centralized` is the centralized supervisor when it was
    computed for the comparison.
    """

    specs: list[SpecResult]


@dataclass
class SymmetricResult(ModularResult):
    """Algorithm 1 decided on the symmetry quotient of identical robots (:attr:`groups`).

    Sizes and witnesses are the team's; a supervisor that ranges over a group is a
    quotient automaton (:attr:`SpecResult.on_quotient`).
    """

    @property
    def supervisors(self) -> list[Any]:
        """The supervisors to run, one per specification.

        Supervisors computed on the quotient come as
        :class:`hshc.des.symmetry.SymmetricSupervisor` (``enabled(event)``,
        ``execute(event)`` over team events); all others as :class:`Automaton`.
        """
        return [
            SymmetricSupervisor(r.supervisor, self.groups) if r.on_quotient else r.supervisor
            for r in self.specs
        ]


@dataclass
class MonolithicResult(SynthesisResult):
    """One supervisor, :attr:`centralized`, for the whole plant and every specification.

    :attr:`specs` hold the verdicts of each specification as given
    (:class:`SpecVerdict`: no supervisor of its own); :attr:`central_data` is the
    supervisor's control data.
    """

    specs: list[SpecVerdict]
    plant_size: tuple[int, int]
    centralized: Automaton

    @property
    def empty_supervisors(self) -> list[str]:
        """``[name]`` when the one supervisor is empty, else ``[]``."""
        return [self.centralized.name] if self.centralized.is_empty else []

    @property
    def supervisors(self) -> list[Any]:
        """The one supervisor, as a list."""
        return [self.centralized]


def _and(names: Sequence[str]) -> str:
    """``A``, ``A and B``, ``A, B and C``."""
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def spec_name(name: str) -> str:
    """``H_A1`` -> ``K_A1`` (the legal language); other names get a ``K_`` prefix.

    Parameters
    ----------
    name : str
    """
    return "K_" + name[2:] if name.startswith("H_") else f"K_{name}"


def supervisor_name(name: str) -> str:
    """``H_A1`` -> ``S_A1``; other names get an ``S_`` prefix.

    Parameters
    ----------
    name : str
    """
    return "S_" + name[2:] if name.startswith("H_") else f"S_{name}"
