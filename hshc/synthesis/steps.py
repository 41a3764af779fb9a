"""The steps both workflows share: Algorithm 1 for one specification, the plant lines of
the log, the names of the log, and the verdicts of one specification.

:mod:`hshc.synthesis.workflow` (explicit) and :mod:`hshc.synthesis.symmetric` (on the
quotient) call these; this module imports neither of them.
"""

from __future__ import annotations

from collections.abc import Sequence

from hshc.des import (
    AlphabetError,
    Automaton,
    condat,
    controllability_counterexample,
    is_nonblocking,
    language_equal,
    supcon,
    supreduce,
    sync,
)
from hshc.des.control import SUPREDUCE_MAX_STATES

from .results import (
    Check,
    Progress,
    SpecInput,
    SpecResult,
    SynthesisError,
    spec_name,
    supervisor_name,
)


def _size(a: Automaton) -> str:
    return f"({a.n_states},{a.n_transitions})"


def _upper(name: str) -> str:
    return name.upper().replace(".", "_")


def local_plant(components: Sequence[Automaton], spec: Automaton) -> list[Automaton]:
    """The components that share at least one event with ``spec`` (Algorithm 1, Step 1).

    Parameters
    ----------
    components : Sequence[Automaton]
        The plant components (robot instances).
    spec : Automaton
        The specification.
    """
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
    components: Sequence[Automaton],
    s: SpecInput,
    log: list[str],
    max_states: int,
    reduce: bool = True,
    sub: list[Automaton] | None = None,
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
    log.append(
        f"{K.name}DAT = Condat({gname},{K.name})  "
        f"{'Controllable.' if cex is None else 'Uncontrollable.'}"
    )
    log.append(f"{'true' if nonblocking else 'false'} = Nonblocking(Sync({gname},{K.name}))")
    direct_ok = None
    if cex is None and nonblocking:
        direct_ok = language_equal(closed, S)
        log.append(
            f"{'true' if direct_ok else 'false'} = Langequal(Sync({gname},{K.name}),{sname})"
        )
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
        name=s.name,
        policies=tuple(s.policies),
        spec=K,
        local_plant=[c.name for c in sub],
        local_size=(G.n_states, G.n_transitions),
        controllable_as_given=cex is None,
        nonblocking_as_given=nonblocking,
        counterexample=cex,
        supcon=S,
        used=used,
        supervisor=sup,
        control_data=data,
        reduced=reduced,
        direct_matches_supcon=direct_ok,
    )


def _check_names(specs: Sequence[SpecInput]) -> None:
    """Two specs must not share a supervisor name: their output files would collide."""
    owner: dict[str, str] = {}
    for s in specs:
        sup = supervisor_name(s.name)
        if sup in owner:
            if owner[sup] == s.name:
                raise SynthesisError(f"two specifications are named {s.name!r}")
            raise SynthesisError(
                f"specifications {owner[sup]!r} and {s.name!r} both give "
                f"supervisor {sup!r}; rename one"
            )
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
    out = [
        Check(
            "controllable",
            r.k_name,
            r.controllable_as_given,
            method,
            None if cex is None else (*cex.string, cex.event),
        ),
        Check("nonblocking", r.k_name, r.nonblocking_as_given, method),
    ]
    how = (
        f"{method}: Langequal(Sync(G_sub,{r.k_name}),Supcon)"
        if r.used == "direct"
        else f"{method}: Supcon (controllable and nonblocking by construction)"
    )
    out.append(Check("supervisor controllable and nonblocking", r.s_name, True, how))
    return out


def _minimal_conflict(
    plant: Sequence[Automaton], sups: Sequence[Automaton], max_states: int
) -> tuple[list[int], tuple[str, ...] | None]:
    """A minimal set of conflicting supervisors (indices into ``sups``) and its witness.

    Deletion-based: each supervisor in turn is dropped when the others still conflict
    with the plant (their closed loop is blocking, as the nonconflict check decides),
    so that without any one of those kept the rest are nonconflicting.  The witness is
    a shortest string of ``plant || kept`` after which no marked state can be reached.
    Called only when all of ``sups`` conflict; ``plant`` may be the team's components
    or a quotient's.

    Examples
    --------
    >>> G = Automaton.from_lists("G", ["0", "1", "2", "3"], ["a", "b", "c"],
    ...     [("0", "a", "1"), ("1", "b", "3"), ("0", "b", "2"), ("2", "a", "3"),
    ...      ("0", "c", "0")], "0", ["3"], ["a", "b", "c"])
    >>> ab = Automaton.from_lists("AB", ["0", "1", "2"], ["a", "b"],
    ...     [("0", "a", "1"), ("1", "b", "2")], "0", ["2"], ["a", "b"])
    >>> ba = Automaton.from_lists("BA", ["0", "1", "2"], ["a", "b"],
    ...     [("0", "b", "1"), ("1", "a", "2")], "0", ["2"], ["a", "b"])
    >>> free = Automaton.from_lists("C", ["0"], ["c"], [("0", "c", "0")], "0", ["0"], ["c"])
    >>> _minimal_conflict([G], [free, ab, ba], 1000)
    ([1, 2], ())
    """
    from hshc.des import blocking_witness

    def loop(keep: list[int]) -> Automaton:
        return sync(*plant, *(sups[j] for j in keep), max_states=max_states, state_names=False)

    def conflict(keep: list[int]) -> bool:
        L = loop(keep)
        return not L.is_empty and not is_nonblocking(L)

    keep = list(range(len(sups)))
    for i in range(len(sups)):
        rest = [j for j in keep if j != i]
        if rest and conflict(rest):
            keep = rest
    L = loop(keep)
    return keep, None if L.is_empty else blocking_witness(L)
