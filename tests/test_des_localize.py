"""Supervisor localization (:func:`hshc.des.localize`) against TCT's ``localize`` (pitct).

On random plants (each component an agent, its controllable events the ones it
controls) both tools' local controllers must be control equivalent to the supervisor.
Local controllers are not unique (the cell merging is greedy in both tools), so their
sizes are bounded, not compared: ours may have at most :data:`SIZE_SLACK` states more
than TCT's.  When the test was written, 1,500 random cases here and 300 with plants of
up to 6 states gave exactly TCT's state counts every time, hence a slack of 0.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from strategies import plant_and_spec

pitct = pytest.importorskip("pitct")

from refs import open_pitct  # noqa: E402

import hshc.des as des  # noqa: E402
from hshc.des import Automaton  # noqa: E402

EXAMPLES = int(os.environ.get("HSHC_DIFF_EXAMPLES", "60"))
#: Fixed examples (the same on every run, as CI must be); HSHC_DIFF_RANDOM=1 explores.
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=os.environ.get("HSHC_DIFF_RANDOM") != "1",
)

#: how many states a local controller of ours may have beyond TCT's
SIZE_SLACK = 0


def _agents(plants: list[Automaton]) -> dict[str, list[str]]:
    """Each component is an agent with the events on its transitions (TCT's view)."""
    return {p.name: sorted({p.events[int(j)] for j in p.evt}) for p in plants}


def _tct_localize(plants: list[Automaton], S: Automaton) -> dict[str, Automaton]:
    """TCT's local controllers of ``S``, with every controllable event of the agent in
    their alphabet again: a TCT DES keeps only the events on its transitions, and TCT
    drops an agent's event that only labels selfloops (read back as a selfloop at every
    state; one that ``S`` never enables as an event on no transition: always disabled)."""
    tmp = tempfile.TemporaryDirectory()
    with tmp:
        ws = open_pitct(Path(tmp.name) / "tct")
        events = {e: bool(c) for p in plants for e, c in zip(p.events, p.controllable, strict=True)}
        for e, c in events.items():
            ws.event_number(e, c)
        names = [ws.put(p, f"C{i}") for i, p in enumerate(plants)]
        # the plant as a meet of self-looped components keeps declared, unused events blocked
        looped = []
        for i, (p, n) in enumerate(zip(plants, names, strict=True)):
            extra = [ws.event_number(e, c) for e, c in events.items() if e not in p.events]
            if extra:
                pitct.selfloop(f"L{i}", n, extra)
                looped.append(f"L{i}")
            else:
                looped.append(n)
        if len(looped) > 1:
            pitct.meet("G", *looped)
        else:
            pitct.selfloop("G", looped[0], [])
        # TCT's localize needs a sub-DES of G (else it writes nothing): G x S, with S
        # self-looped with the plant events it lacks
        ws.put(S, "S0")
        lack = [ws.event_number(e, c) for e, c in events.items() if e not in S.events]
        pitct.selfloop("S1", "S0", lack)
        pitct.meet("S", "G", "S1")
        locs = [f"LOC{i}" for i in range(len(plants))]
        pitct.localize(locs, "G", "S", names)
        out = {}
        used = {S.events[int(j)] for j in S.evt}
        for p, loc in zip(plants, locs, strict=True):
            A = ws.get(loc, result_name=f"TCT_{p.name}")
            ctl = [e for e, c in zip(p.events, p.controllable, strict=True) if c]
            lost = [e for e in ctl if e not in A.events and e in S.event_set]
            # TCT drops an own event that only labels selfloops everywhere (always
            # enabled); one S never enables is always disabled
            loops = [e for e in lost if e in used]
            rest = [e for e in lost if e not in used]
            A = des.selfloop(A, loops, controllable=loops)
            out[p.name] = _with_events(A, rest) if rest else A
        return out


def _with_events(A: Automaton, events: list[str]) -> Automaton:
    """``A`` with more controllable events in its alphabet, on no transition."""
    return Automaton.from_arrays(
        A.name,
        [*A.events, *events],
        [*A.controllable, *([True] * len(events))],
        A.n_states,
        A.initial,
        A.marked,
        A.src,
        A.evt,
        A.dst,
    )


# --------------------------------------------------------------------------- hand examples
def _machine(k: int) -> Automaton:
    return Automaton.from_lists(
        f"M{k}", ["I", "W"], [f"a{k}", f"b{k}"],
        [("I", f"a{k}", "W"), ("W", f"b{k}", "I")], "I", ["I"], [f"a{k}"],
    )  # fmt: skip


def test_small_factory():
    """Wonham & Cai's small factory (buffer of one slot between M1 and M2): M1's local
    controller hears only M2's take (a2), M2's only M1's put (b1); two states each."""
    M1, M2 = _machine(1), _machine(2)
    buf = Automaton.from_lists(
        "B", ["0", "1"], ["b1", "a2"], [("0", "b1", "1"), ("1", "a2", "0")], "0", ["0"]
    )
    S = des.supcon([M1, M2], buf)
    loc = des.localize([M1, M2], S, {"M1": ["a1", "b1"], "M2": ["a2", "b2"]})
    assert loc["M1"].controls == ("a1",) and loc["M1"].must_hear == ("a2",)
    assert loc["M2"].controls == ("a2",) and loc["M2"].must_hear == ("b1",)
    assert [c.automaton.n_states for c in loc.values()] == [2, 2]
    assert des.is_control_equivalent([M1, M2], S, loc.values())
    tct = _tct_localize([M1, M2], S)
    assert [a.n_states for a in tct.values()] == [2, 2]
    assert des.is_control_equivalent([M1, M2], S, tct.values())


def test_mutual_exclusion_and_missing_agent():
    """Two machines never working together; without M2's agent, a2 is never disabled,
    so the local controllers are not control equivalent."""
    M1, M2 = _machine(1), _machine(2)
    mutex = Automaton.from_lists(
        "X", ["0", "1", "2"], ["a1", "b1", "a2", "b2"],
        [("0", "a1", "1"), ("1", "b1", "0"), ("0", "a2", "2"), ("2", "b2", "0")],
        "0", ["0"], ["a1", "a2"],
    )  # fmt: skip
    S = des.supcon([M1, M2], mutex)
    both = des.localize([M1, M2], S, {"m1": ["a1"], "m2": ["a2"]})
    assert both["m1"].must_hear == ("a2", "b2")  # M1 at rest: a1 and b1 are selfloops
    assert des.is_control_equivalent([M1, M2], S, both.values())
    one = des.localize([M1, M2], S, {"m1": ["a1", "b1"]})
    assert not des.is_control_equivalent([M1, M2], S, one.values())
    again = des.localize([M1, M2], S, {"m1": ["a1"], "m2": ["a2"]})
    assert [x.automaton.transitions() for x in both.values()] == [
        x.automaton.transitions() for x in again.values()
    ], "deterministic"


def test_one_agent_is_supreduce():
    """With one agent owning every controllable event, localization is supreduce."""
    M1, M2 = _machine(1), _machine(2)
    buf = Automaton.from_lists(
        "B", ["0", "1"], ["b1", "a2"], [("0", "b1", "1"), ("1", "a2", "0")], "0", ["0"]
    )
    S = des.supcon([M1, M2], buf)
    loc = des.localize([M1, M2], S, {"all": ["a1", "b1", "a2", "b2"]})["all"]
    R = des.supreduce([M1, M2], S)
    assert loc.automaton.n_states == R.n_states
    assert des.is_control_equivalent([M1, M2], S, [loc])


def test_empty_supervisor():
    M1 = _machine(1)
    S = des.supcon(M1, Automaton.from_lists("K", ["0"], ["b1"], [], "0", []))
    assert S.is_empty
    loc = des.localize(M1, S, {"m1": ["a1", "b1"]})
    assert loc["m1"].automaton.is_empty and loc["m1"].controls == ("a1",)
    assert des.is_control_equivalent(M1, S, loc.values())


def test_too_large():
    big = Automaton.from_arrays("Big", ["a"], [True], 6000, 0, [True] * 6000, [], [], [])
    with pytest.raises(des.DESError, match="localize handles"):
        des.localize(big, big, {"x": ["a"]})


# --------------------------------------------------------------------------- against TCT
@SETTINGS
@given(plant_and_spec(1, 3, max_states=4, spec_max_states=3))
def test_localize_against_tct(ps):
    """Control equivalence of ours and TCT's; ours at most SIZE_SLACK states larger."""
    plants, spec = ps
    S = des.supcon(plants, spec)
    if S.is_empty:
        event("empty supervisor")
        return
    ours = des.localize(plants, S, _agents(plants))
    assert des.is_control_equivalent(plants, S, ours.values())
    for name, loc in ours.items():
        assert set(loc.controls) <= set(loc.automaton.events)
        assert not set(loc.must_hear) & set(_agents(plants)[name])
        assert loc.automaton.n_states <= S.n_states
    tct = _tct_localize(plants, S)
    assert des.is_control_equivalent(plants, S, tct.values()), "TCT localize changes behavior"
    for name, loc in ours.items():
        n, t = loc.automaton.n_states, tct[name].n_states
        event("ours smaller" if n < t else "same size" if n == t else "ours larger")
        assert n <= t + SIZE_SLACK, f"{name}: {n} states, TCT {t}"


# --------------------------------------------------------------------------- the paper team
#: (states per local controller) of ours and of TCT's localize of G x S, the paper team
#: with 2 UGVs; ours localizes a specification used directly (S_A3, S_B1, S_B2) on its own
#: few states, TCT needs G x S (a sub-DES of G), hence S_B2's 2 against 3
PAPER_SIZES = {
    "S_A1": ([2], [2]),
    "S_A2": ([2], [2]),
    "S_A3": ([5, 3, 3], [5, 3, 3]),
    "S_B1": ([3, 4, 4], [3, 4, 4]),
    "S_B2": ([2, 2], [3, 3]),
    "S_B3": ([8, 8], [8, 8]),
}


def test_paper_team_against_tct():
    from hshc.model import load_system
    from hshc.synthesis import synthesize

    repo = Path(__file__).resolve().parents[1]
    res = synthesize(load_system(repo / "models" / "field_team.yaml"), method="explicit")
    comps = {c.name: c for c in res.components}
    for r in res.specs:
        plant = [comps[n] for n in r.local_plant]
        ours = des.localize(plant, r.supervisor, {c.name: c.events for c in plant})
        assert des.is_control_equivalent(plant, r.supervisor, ours.values()), r.s_name
        tct = _tct_localize(plant, r.supervisor)
        assert des.is_control_equivalent(plant, r.supervisor, tct.values()), r.s_name
        sizes = ([c.automaton.n_states for c in ours.values()], [a.n_states for a in tct.values()])
        assert sizes == PAPER_SIZES[r.s_name], r.s_name


# --------------------------------------------------------------------------- symbolic
def _same(A: Automaton, B: Automaton) -> bool:
    return (
        list(A.events) == list(B.events)
        and A.n_states == B.n_states
        and sorted(zip(A.src.tolist(), A.evt.tolist(), A.dst.tolist(), strict=True))
        == sorted(zip(B.src.tolist(), B.evt.tolist(), B.dst.tolist(), strict=True))
        and A.marked.tolist() == B.marked.tolist()
        and A.initial == B.initial
    )


@SETTINGS
@given(plant_and_spec(1, 3, max_states=4, spec_max_states=3))
def test_symbolic_control_data_gives_the_explicit_local_controllers(ps):
    """localize(symbolic=True) reads the control data off BDDs: the same local
    controllers as the explicit exploration; and the BDD control-equivalence check
    agrees with the explicit one, also on controllers that are not equivalent."""
    plants, spec = ps
    S = des.supcon(plants, spec)
    if S.is_empty:
        return
    agents = _agents(plants)
    ours = des.localize(plants, S, agents)
    sym = des.localize(plants, S, agents, symbolic=True)
    for a in agents:
        assert _same(ours[a].automaton, sym[a].automaton), a
        assert (ours[a].controls, ours[a].must_hear) == (sym[a].controls, sym[a].must_hear)
    assert des.is_control_equivalent(plants, S, sym.values(), symbolic=True)
    for drop in agents:  # without one agent's controller: equivalent only if it did nothing
        rest = [c for a, c in ours.items() if a != drop]
        assert des.is_control_equivalent(plants, S, rest, symbolic=True) == (
            des.is_control_equivalent(plants, S, rest)
        )
    # the plant alone (no controllers): equivalent iff S restricts nothing
    assert des.is_control_equivalent(plants, S, [], symbolic=True) == (
        des.is_control_equivalent(plants, S, [])
    )
