"""Comparing two synthesized versions of a team by behaviour, not by text.

A :class:`Version` is a loaded system with its synthesis result and its supervised
system (the plant components synchronized with every supervisor).  :func:`compare`
matches specifications by name and reports, for the whole team and for every spec:
sizes before and after, verdict changes, and the language difference as witness strings
(:func:`hshc.review.witness.new_strings`) both ways.  Edits that keep the languages --
renamed states, reordered transitions, reformatted YAML -- report no behaviour change.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from hshc.des import DEFAULT_MAX_STATES, Automaton, is_nonblocking, language_equal, sync
from hshc.model import System
from hshc.synthesis import SpecResult, SynthesisResult, synthesize

from .witness import Product, new_strings

__all__ = [
    "Version",
    "version",
    "Difference",
    "difference",
    "VerdictChange",
    "SpecSide",
    "SpecReview",
    "SpecMove",
    "ComponentReview",
    "ObservationChange",
    "observation_changes",
    "Review",
    "compare",
    "SPEC_VERDICTS",
    "SYSTEM_VERDICTS",
]

Witness = tuple[str, ...]

#: Per-spec verdicts, in display order: (key, label, a change true -> false regresses).
SPEC_VERDICTS: tuple[tuple[str, str, bool], ...] = (
    ("controllable", "controllable", False),
    ("nonblocking", "nonblocking", False),
    ("supervisor_nonblocking", "supervisor nonblocking", True),
    ("supervisor_nonempty", "supervisor non-empty", True),
)

#: Team verdicts, in display order: (key, label, a change true -> false regresses).
SYSTEM_VERDICTS: tuple[tuple[str, str, bool], ...] = (
    ("nonconflicting", "nonconflicting", True),
    ("modular_equals_centralized", "modular = centralized", True),
    ("nonempty", "supervised system non-empty", True),
)


@dataclass(frozen=True)
class Version:
    """One synthesized version of a team.

    Attributes
    ----------
    label : str
        Where it comes from, as the user wrote it (``origin/main``).
    source : str
        The system file, as shown in reports (``origin/main:models/field_team.yaml``).
    system : System
    result : SynthesisResult
    supervised : Automaton
        ``sync(*components, *supervisors)``: the behaviour of the controlled team.
    """

    label: str
    source: str
    system: System
    result: SynthesisResult
    supervised: Automaton


def version(
    system: System, label: str, source: str, *, max_states: int = DEFAULT_MAX_STATES
) -> Version:
    """Run the system's synthesis mode and build its supervised system.

    Parameters
    ----------
    system : System
        From :func:`hshc.model.load_system`.
    label, source : str
        Names for reports (see :class:`Version`).
    max_states : int
        Limit for every product.

    Returns
    -------
    Version

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> root = Path(__file__).resolve().parents[2]
    >>> v = version(load_system(root / "models/factory/factory.yaml"), "HEAD", "factory")
    >>> v.result.nonconflicting, v.supervised.n_states
    (True, 8)
    """
    # reduced supervisors play no part in a behaviour review; the supervised product
    # below is explicit, so the (modular) supervisors must be too
    res = synthesize(system, method="explicit", reduce=False, max_states=max_states)
    sup = sync(
        *res.components,
        *res.supervisors,
        name="supervised",
        max_states=max_states,
        state_names=False,
    )
    return Version(label, source, system, res, sup)


@dataclass(frozen=True)
class Difference:
    """The language difference between a base and a head automaton.

    Attributes
    ----------
    changed : bool
        Whether the closed or the marked languages differ.
    allowed, forbidden : list of tuple of str
        Shortest strings the head allows and the base forbids (``allowed``) and the
        reverse (``forbidden``): where one first goes beyond the other.
    completes, no_longer_completes : list of tuple of str
        Shortest strings both allow that only the head (``completes``) or only the base
        (``no_longer_completes``) marks.
    """

    changed: bool
    allowed: list[Witness] = field(default_factory=list)
    forbidden: list[Witness] = field(default_factory=list)
    completes: list[Witness] = field(default_factory=list)
    no_longer_completes: list[Witness] = field(default_factory=list)


def difference(
    base: Automaton, head: Automaton, k: int = 5, *, max_states: int = DEFAULT_MAX_STATES
) -> Difference:
    """Compare ``L`` and ``Lm`` of ``base`` and ``head``, with up to ``k`` witnesses each way.

    Raises :class:`~hshc.des.StateLimitError` if their product passes ``max_states``.

    Parameters
    ----------
    base : Automaton
    head : Automaton
    k : int, optional
    max_states : int, optional
        Limit for every product (a StateLimitError beyond it).

    Examples
    --------
    >>> old = Automaton.from_lists("old", ["0", "1"], ["a", "b"], [("0", "a", "1")],
    ...     "0", ["1"], ["a"])
    >>> new = Automaton.from_lists("new", ["0", "1"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "1")], "0", ["1"], ["a"])
    >>> d = difference(old, new)
    >>> d.changed, d.allowed, d.forbidden
    (True, [('a', 'b')], [])
    >>> difference(new, new.renamed("copy")).changed
    False
    """
    if base.is_empty or head.is_empty:
        return Difference(
            base.is_empty != head.is_empty,
            allowed=new_strings(head, base, k),
            forbidden=new_strings(base, head, k),
            completes=new_strings(head, base, k, marked=True),
            no_longer_completes=new_strings(base, head, k, marked=True),
        )
    P = Product(head, base, max_states)
    if P.equal:
        return Difference(False)
    return Difference(
        True,
        allowed=P.witnesses(k),
        forbidden=P.witnesses(k, reverse=True),
        completes=P.witnesses(k, marked=True),
        no_longer_completes=P.witnesses(k, marked=True, reverse=True),
    )


@dataclass(frozen=True)
class VerdictChange:
    """One verdict that differs between base and head (``None``: not applicable)."""

    label: str
    before: bool | None
    after: bool | None
    regresses: bool

    @property
    def is_regression(self) -> bool:
        """A regression verdict that was true (or absent) and is now false."""
        return self.regresses and self.after is False and self.before is not False


@dataclass(frozen=True)
class SpecSide:
    """One spec in one version.

    Attributes
    ----------
    policies : tuple of str
    plant : tuple of str
        Names of the components in its local plant.
    spec : Automaton
        The bound specification (K).
    supervisor : Automaton or None
        Its modular supervisor (None in monolithic mode).
    used : str
        ``direct`` (K itself) or ``supcon``; ``monolithic`` in monolithic mode.
    loop : Automaton
        The supervisor with its local plant (monolithic: K with the whole plant).
    verdicts : dict of str to bool
        Keys of :data:`SPEC_VERDICTS`.
    """

    policies: tuple[str, ...]
    plant: tuple[str, ...]
    spec: Automaton
    supervisor: Automaton | None
    used: str
    loop: Automaton
    verdicts: dict[str, bool]


@dataclass(frozen=True)
class SpecReview:
    """How one spec changed.

    Attributes
    ----------
    name : str
    status : str
        ``added``, ``removed``, ``changed`` or ``unchanged``.
    base, head : SpecSide or None
        None where the spec does not exist.
    spec_changed : bool
        Whether the spec's alphabet or languages changed.
    behaviour : Difference
        Of the spec's closed loop; a missing spec counts as its local plant unrestricted.
    verdicts : list of VerdictChange
    """

    name: str
    status: str
    base: SpecSide | None
    head: SpecSide | None
    spec_changed: bool
    behaviour: Difference
    verdicts: list[VerdictChange]

    @property
    def policies(self) -> tuple[str, ...]:
        """Policy ids of either version, sorted."""
        ids = set(self.base.policies if self.base else ()) | set(
            self.head.policies if self.head else ()
        )
        return tuple(sorted(ids))


@dataclass(frozen=True)
class SpecMove:
    """A removed spec recognised among the added ones: renamed, or split in two.

    Attributes
    ----------
    kind : {'renamed', 'split'}
        ``renamed``: one added spec has the removed one's alphabet and languages.
        ``split``: two added specs together cover its events and its policies.
    removed : str
    added : tuple of str
        The new name, or the two specs it was split into.
    same_language : bool
        Whether the added specs together (their product) have the removed spec's
        languages: always for a rename; for a split, whether nothing was lost or added.
    """

    kind: str
    removed: str
    added: tuple[str, ...]
    same_language: bool


def _moves(specs: Sequence[SpecReview], max_states: int) -> list[SpecMove]:
    """Renamed and split specs among the removed and added ones, removed names sorted."""
    gone = [s for s in specs if s.status == "removed" and s.base is not None]
    new = {s.name: s.head for s in specs if s.status == "added" and s.head is not None}
    out: list[SpecMove] = []
    for s in gone:
        b = s.base
        assert b is not None
        same = next(
            (
                n
                for n, h in new.items()
                if h.spec.event_set == b.spec.event_set and language_equal(b.spec, h.spec)
            ),
            None,
        )
        if same is not None:
            del new[same]
            out.append(SpecMove("renamed", s.name, (same,), True))
    for s in gone:
        b = s.base
        assert b is not None
        if any(m.removed == s.name for m in out):
            continue
        for n1, n2 in itertools.combinations(sorted(new), 2):
            h1, h2 = new[n1], new[n2]
            if not (
                b.spec.event_set <= h1.spec.event_set | h2.spec.event_set
                and set(b.policies) <= set(h1.policies) | set(h2.policies)
                and b.spec.event_set & h1.spec.event_set
                and b.spec.event_set & h2.spec.event_set
            ):
                continue
            both = sync(h1.spec, h2.spec, max_states=max_states, state_names=False)
            equal = both.event_set == b.spec.event_set and language_equal(both, b.spec)
            del new[n1], new[n2]
            out.append(SpecMove("split", s.name, (n1, n2), equal))
            break
    return out


@dataclass(frozen=True)
class ComponentReview:
    """How one plant component (robot instance) changed.

    Attributes
    ----------
    name : str
        Instance name (``ugv1``).
    status : str
        ``added``, ``removed``, ``changed`` or ``unchanged``.
    base, head : Automaton or None
    behaviour : Difference
        Of the component's own languages (no witnesses for an added or removed one).
    controllability : list of (str, bool or None, bool or None)
        Events whose controllability differs: (event, before, after); None where the
        component does not have the event.
    observability : list of (str, bool, bool)
        Events whose observability differs: (event, before, after).
    """

    name: str
    status: str
    base: Automaton | None
    head: Automaton | None
    behaviour: Difference
    controllability: list[tuple[str, bool | None, bool | None]]
    observability: list[tuple[str, bool, bool]] = field(default_factory=list)


@dataclass(frozen=True)
class ObservationChange:
    """How what one robot hears from the others changed (the system's ``observation``).

    Attributes
    ----------
    robot : str
    gained, lost : list of (str, str)
        Events (and their link) it hears only in the head / only in the base.
    relinked : list of (str, str, str)
        Events it hears in both over another link: (event, before, after).
    declared : (bool, bool)
        Whether the system names the robot in base and head (a robot it does not name
        hears what its local controllers need).
    """

    robot: str
    gained: list[tuple[str, str]]
    lost: list[tuple[str, str]]
    relinked: list[tuple[str, str, str]]
    declared: tuple[bool, bool]


def observation_changes(
    base: Mapping[str, Mapping[str, str]], head: Mapping[str, Mapping[str, str]]
) -> list[ObservationChange]:
    """The robots whose declared observation differs, sorted by name.

    Parameters
    ----------
    base, head : mapping of str to mapping of str to str
        :attr:`hshc.model.System.observation` of each version.

    Examples
    --------
    >>> [c] = observation_changes({"b": {"a.x": "radio"}}, {"b": {"a.x": "direct", "a.y": "radio"}})
    >>> c.gained, c.lost, c.relinked
    ([('a.y', 'radio')], [], [('a.x', 'radio', 'direct')])
    """
    out = []
    for r in sorted(set(base) | set(head)):
        b, h = dict(base.get(r, {})), dict(head.get(r, {}))
        if b == h and (r in base) == (r in head):
            continue
        out.append(
            ObservationChange(
                r,
                [(e, h[e]) for e in h if e not in b],
                [(e, b[e]) for e in b if e not in h],
                [(e, b[e], h[e]) for e in b if e in h and b[e] != h[e]],
                (r in base, r in head),
            )
        )
    return out


def _component_review(
    name: str, b: Automaton | None, h: Automaton | None, k: int
) -> ComponentReview:
    cb = {} if b is None else {e: bool(c) for e, c in zip(b.events, b.controllable, strict=True)}
    ch = {} if h is None else {e: bool(c) for e, c in zip(h.events, h.controllable, strict=True)}
    ctrl = [(e, cb.get(e), ch.get(e)) for e in sorted(set(cb) & set(ch)) if cb[e] != ch[e]]
    ob = {} if b is None else {e: bool(o) for e, o in zip(b.events, b.observable, strict=True)}
    oh = {} if h is None else {e: bool(o) for e, o in zip(h.events, h.observable, strict=True)}
    obs = [(e, ob[e], oh[e]) for e in sorted(set(ob) & set(oh)) if ob[e] != oh[e]]
    if b is None or h is None:  # the team-level witnesses show what it means
        return ComponentReview(
            name, "added" if h is not None else "removed", b, h, Difference(True), []
        )
    diff = difference(b, h, k)
    if b.event_set != h.event_set and not diff.changed:
        diff = Difference(True)  # same strings, other alphabet: other synchronization
    status = "changed" if diff.changed or ctrl or obs else "unchanged"
    return ComponentReview(name, status, b, h, diff, ctrl, obs)


@dataclass(frozen=True)
class Review:
    """Everything a reviewer needs about a spec change.

    Attributes
    ----------
    base, head : Version
    specs : list of SpecReview
        Every spec of either version, sorted by name.
    components : list of ComponentReview
        Every plant component of either version, sorted by name.
    behaviour : Difference
        Of the supervised systems.
    verdicts : list of VerdictChange
        Team verdicts that changed.
    k : int
        Most witnesses listed per direction.
    moves : list of SpecMove
        Removed specs recognised among the added ones (renamed, split).
    observation : list of ObservationChange
        Robots whose declared observation changed.
    """

    base: Version
    head: Version
    specs: list[SpecReview]
    components: list[ComponentReview]
    behaviour: Difference
    verdicts: list[VerdictChange]
    k: int
    moves: list[SpecMove] = field(default_factory=list)
    observation: list[ObservationChange] = field(default_factory=list)

    @property
    def new_conflict(self) -> tuple[tuple[str, ...], tuple[str, ...]] | None:
        """When nonconflicting went yes -> no: the head's shortest blocking witness and
        its minimal set of conflicting specifications (may be empty), else None."""
        b, h = self.base.result, self.head.result
        if not b.nonconflicting or h.nonconflicting or h.conflict_witness is None:
            return None
        return h.conflict_witness, h.conflict_specs

    def move_of(self, name: str) -> SpecMove | None:
        """The rename or split ``name`` takes part in (removed or added), if any.

        Parameters
        ----------
        name : str
            A spec's name, in either version.
        """
        return next((m for m in self.moves if name == m.removed or name in m.added), None)

    @property
    def changed_specs(self) -> list[SpecReview]:
        """The specs that are not ``unchanged``."""
        return [s for s in self.specs if s.status != "unchanged"]

    @property
    def changed_components(self) -> list[ComponentReview]:
        """The plant components that are not ``unchanged``."""
        return [c for c in self.components if c.status != "unchanged"]

    @property
    def regressions(self) -> list[str]:
        """One sentence per verdict that regressed, team first."""
        out = [
            f"{v.label}: {_word(v.before)} -> {_word(v.after)}"
            for v in self.verdicts
            if v.is_regression
        ]
        out += [
            f"{s.name}: {v.label}: {_word(v.before)} -> {_word(v.after)}"
            for s in self.specs
            for v in s.verdicts
            if v.is_regression
        ]
        return out

    @property
    def exit_code(self) -> int:
        """1 when a verdict regressed, else 0 (for CI)."""
        return 1 if self.regressions else 0


def _word(v: bool | None) -> str:
    return {True: "yes", False: "no", None: "n/a"}[v]


def _local(components: Sequence[Automaton], names: Sequence[str]) -> list[Automaton]:
    keep = set(names)
    return [c for c in components if c.name in keep]


def _side(r: SpecResult, v: Version, max_states: int) -> SpecSide:
    modular_mode = v.result.mode == "modular"
    plant = _local(v.result.components, r.local_plant) or list(v.result.components)
    sup = r.supervisor if modular_mode else None
    loop = sync(
        *plant,
        sup if sup is not None else r.spec,
        name=f"loop_{r.name}",
        max_states=max_states,
        state_names=False,
    )
    verdicts = {"controllable": r.controllable_as_given, "nonblocking": r.nonblocking_as_given}
    if sup is not None:
        verdicts["supervisor_nonblocking"] = is_nonblocking(loop)
        verdicts["supervisor_nonempty"] = not sup.is_empty
    used = r.used if modular_mode else "monolithic"
    return SpecSide(
        tuple(r.policies), tuple(c.name for c in plant), r.spec, sup, used, loop, verdicts
    )


def _unrestricted(side: SpecSide, v: Version, max_states: int) -> Automaton:
    """The local plant of ``side`` alone: the behaviour with the spec absent."""
    return sync(
        *_local(v.result.components, side.plant),
        name="plant",
        max_states=max_states,
        state_names=False,
    )


def _verdict_changes(
    table: Sequence[tuple[str, str, bool]],
    before: Mapping[str, bool | None],
    after: Mapping[str, bool | None],
) -> list[VerdictChange]:
    return [
        VerdictChange(label, before.get(key), after.get(key), reg)
        for key, label, reg in table
        if before.get(key) != after.get(key)
    ]


def _spec_review(
    name: str,
    b: SpecSide | None,
    h: SpecSide | None,
    base: Version,
    head: Version,
    k: int,
    max_states: int,
) -> SpecReview:
    if b is None or h is None:
        present = h if h is not None else b
        assert present is not None
        free = _unrestricted(present, head if h is not None else base, max_states)
        loops = (free, present.loop) if h is not None else (present.loop, free)
        return SpecReview(
            name,
            "added" if h is not None else "removed",
            b,
            h,
            True,
            difference(*loops, k, max_states=max_states),
            _verdict_changes(SPEC_VERDICTS, b.verdicts if b else {}, h.verdicts if h else {}),
        )
    spec_changed = b.spec.event_set != h.spec.event_set or not language_equal(b.spec, h.spec)
    behaviour = difference(b.loop, h.loop, k, max_states=max_states)
    verdicts = _verdict_changes(SPEC_VERDICTS, b.verdicts, h.verdicts)
    same = not (
        spec_changed
        or behaviour.changed
        or verdicts
        or b.policies != h.policies
        or b.used != h.used
    )
    return SpecReview(
        name, "unchanged" if same else "changed", b, h, spec_changed, behaviour, verdicts
    )


def _system_verdicts(v: Version) -> dict[str, bool | None]:
    return {
        "nonconflicting": v.result.nonconflicting,
        "modular_equals_centralized": v.result.modular_equals_centralized,
        "nonempty": not v.supervised.is_empty,
    }


def compare(
    base: Version, head: Version, k: int = 5, *, max_states: int = DEFAULT_MAX_STATES
) -> Review:
    """Review the change from ``base`` to ``head``.

    Parameters
    ----------
    base, head : Version
        From :func:`version`.
    k : int
        Most witness strings per direction and kind.
    max_states : int
        Limit for the per-spec closed loops.

    Returns
    -------
    Review

    Notes
    -----
    Each pair of languages is compared on one reachable product over the union alphabet
    (:class:`hshc.review.witness.Product`), which also yields the shortlex-first witness
    strings both ways (:func:`hshc.review.witness.new_strings`).  Specs and plant
    components are matched by name.

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> root = Path(__file__).resolve().parents[2]
    >>> f = root / "models/factory/factory.yaml"
    >>> one = version(load_system(f), "base", "factory")
    >>> two = version(load_system(f, {"n_m2": 2}), "head", "factory")
    >>> r = compare(one, two, k=1)
    >>> r.behaviour.allowed, r.exit_code
    ([('m1.start', 'm1.finish', 'm2_2.start')], 0)
    """
    if k < 0:
        raise ValueError(f"k must be >= 0, got {k}")
    bs = {r.name: _side(r, base, max_states) for r in base.result.specs}
    hs = {r.name: _side(r, head, max_states) for r in head.result.specs}
    specs = [
        _spec_review(n, bs.get(n), hs.get(n), base, head, k, max_states)
        for n in sorted(set(bs) | set(hs))
    ]
    bc = {c.name: c for c in base.result.components}
    hc = {c.name: c for c in head.result.components}
    comps = [_component_review(n, bc.get(n), hc.get(n), k) for n in sorted(set(bc) | set(hc))]
    return Review(
        base,
        head,
        specs,
        comps,
        difference(base.supervised, head.supervised, k, max_states=max_states),
        _verdict_changes(SYSTEM_VERDICTS, _system_verdicts(base), _system_verdicts(head)),
        k,
        _moves(specs, max_states),
        observation_changes(base.system.observation, head.system.observation),
    )
