"""Partial observation (:mod:`hshc.des.observation`) against TCT (pitct) and libFAUDES.

Every comparison is on languages (``language_equal``), never on state counts.  The
reference inputs are built from ``des.sync`` of the plant components (the composition
itself is cross-checked in ``test_differential.py``).  What each tool computes, and so
what is compared with what:

* ``observer`` / TCT ``project`` (null list = unobservable events) / libFAUDES
  ``Project``: the projected closed and marked languages.
* ``is_normal``: libFAUDES ``IsNormal`` on the plant and the plant x spec product
  (marked languages); ``marked=False`` against ``IsNormal`` on all-marked copies.
* ``supnorm``: TCT ``supnorm(E, G, null)`` is ``E - P⁻¹P(Lm(G) - E)`` for
  ``E = Lm(G) ∩ Lm(K)``.  libFAUDES ``SupNorm`` works on the *closed* language of its
  candidate (it marks every state of both arguments before the difference), so it is
  compared on all-marked plant and spec; ``SupNormClosed`` against ``closed=True``.
* ``supconnorm``: libFAUDES ``SupConNorm`` (closure normal) on a trim plant, since
  libFAUDES trims the plant first; ``marked=True`` against TCT ``supscop``.
* ``is_observable``: TCT ``observable(G, G x K, 'o', null)``; TCT checks every event
  (not only controllable ones), as our default does.
* ``supconrobs``: TCT ``supconrobs(G, K, null)``, whose ambient language is
  ``Lm(supcon(G, K))``, not ``Lm(G) ∩ Lm(K)``.

A disagreement is a bug in one of the tools: keep the failing example as a regression
test and report it; never weaken the comparison.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import automata, plant_and_spec

faudes = pytest.importorskip("faudes")
pitct = pytest.importorskip("pitct")

from refs import TctWorkspace, from_faudes, to_faudes  # noqa: E402
from test_differential import fa_selfloop, tct_selfloop, workspace  # noqa: E402

import hshc.des as des  # noqa: E402
from hshc.des.automaton import AlphabetError, Automaton  # noqa: E402
from hshc.des.observation import ObservationCounterexample  # noqa: E402

EXAMPLES = int(os.environ.get("HSHC_OBS_EXAMPLES", "40"))
#: Fixed examples (the same on every run, as CI must be); HSHC_OBS_RANDOM=1 explores.
#: A random draw once made TCT's own supconrobs run for minutes at 9 GB.
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=os.environ.get("HSHC_OBS_RANDOM") != "1",
)


# --------------------------------------------------------------------------- helpers
def unobserve(A: Automaton, hidden: Sequence[str]) -> Automaton:
    """``A`` with the events of ``hidden`` unobservable (the others observable)."""
    return A.replace(observable=np.array([e not in hidden for e in A.events], dtype=bool))


@st.composite
def problems(draw: st.DrawFn, max_n: int = 2) -> tuple[Automaton, Automaton, list[str]]:
    """A plant (the product of 1-2 components), a spec over its events, and 1-3
    unobservable events (shared attributes everywhere)."""
    plants, spec = draw(plant_and_spec(1, max_n, max_states=4, spec_max_states=3))
    G = des.sync(*plants) if len(plants) > 1 else plants[0]
    hidden = draw(st.lists(st.sampled_from(G.events), min_size=1, max_size=3, unique=True))
    hidden.sort()
    return unobserve(G, hidden), unobserve(spec, hidden), hidden


def nameset(events: Sequence[str]) -> object:
    ns = faudes.EventSet()
    for e in events:
        ns.Insert(e)
    return ns


def observed(G: Automaton) -> list[str]:
    return [e for e, o in zip(G.events, G.observable, strict=True) if o]


def all_marked(A: Automaton) -> Automaton:
    return A.replace(marked=np.ones(A.n_states, dtype=bool))


def fa_product(G: Automaton, K: Automaton) -> object:
    """libFAUDES ``G x K`` (K self-looped to G's events): its candidates must be in G."""
    out = faudes.Generator()
    faudes.Product(to_faudes(G), fa_selfloop(K, G.events), out)
    return out


def tct_pair(ws: TctWorkspace, G: Automaton, K: Automaton) -> tuple[str, str]:
    """TCT names of the plant and of the spec self-looped with the plant's events."""
    return ws.put(G, "G"), tct_selfloop(ws, K, G.events, list(G.controllable), "K")


def tct_nondeterministic(name: str) -> bool:
    """Whether TCT DES ``name`` has two transitions on one event from one state."""
    tr = pitct.trans(name, convert=False)
    return len({(a, e) for a, e, _ in tr}) != len(tr)


def legal(G: Automaton, K: Automaton) -> Automaton:
    """``G x K`` (K self-looped): closed ``L(G) ∩ L(K)``, marked ``Lm(G) ∩ Lm(K)``."""
    return des.sync(G, K)


def run(A: Automaton, s: Sequence[str]) -> int:
    """The state of ``A`` after ``s``, or -1."""
    if A.is_empty:
        return -1
    x = A.initial
    for e in s:
        x = A.succ(x, A.event_index(e))
        if x < 0:
            return -1
    return x


def proj(G: Automaton, s: Sequence[str]) -> tuple[str, ...]:
    keep = set(observed(G))
    return tuple(e for e in s if e in keep)


# --------------------------------------------------------------------------- observer
@SETTINGS
@given(st.data())
def test_observer(data):
    """Observer = projection onto the observable events (TCT project, libFAUDES Project)."""
    A = data.draw(automata(max_states=6, min_events=2, max_events=5))
    hidden = data.draw(st.lists(st.sampled_from(A.events), unique=True, max_size=A.n_events))
    A = unobserve(A, hidden)
    ours = des.observer(A)
    assert set(ours.events) == set(observed(A))
    assert ours.n_states == des.minstate(ours).n_states, "the observer is minimal"
    p = faudes.Generator()
    faudes.Project(to_faudes(A), nameset(observed(A)), p)
    tmp, ws = workspace()
    with tmp:
        name = ws.put(A, "A")
        if hidden:
            pitct.project("P", name, ws.numbers(hidden))
            name = "P"
        tct = ws.get(name, observed(A))
    assert des.language_equal(ours, from_faudes(p)), "libFAUDES Project disagrees"
    assert des.language_equal(ours, tct), "TCT project disagrees"


def test_observer_textbook():
    """Subset construction: after the unobservable u the observer does not know where A is."""
    A = Automaton.from_lists(
        "A",
        ["0", "1", "2", "3"],
        ["a", "u", "b"],
        [("0", "u", "1"), ("0", "a", "2"), ("1", "a", "3"), ("3", "b", "0")],
        "0",
        ["2"],
        observable=["a", "b"],
    )
    obs = des.observer(A)
    ab = Automaton.from_lists(
        "ab", ["x", "y", "z"], ["a", "b"], [("x", "a", "y"), ("y", "b", "x")], "x", ["y"]
    )
    assert des.language_equal(obs, ab)
    assert obs.n_states == 2


# --------------------------------------------------------------------------- normality
@SETTINGS
@given(problems())
def test_is_normal(problem):
    """Marked normality = libFAUDES IsNormal(G, Σo, G x K); closed = IsNormal on
    all-marked copies; a counterexample is a real witness."""
    G, K, hidden = problem
    for marked in (False, True):
        cex = des.normality_counterexample(G, K, marked=marked)
        event(f"marked={marked} normal={cex is None}")
        if marked:
            ref = faudes.IsNormal(to_faudes(G), nameset(observed(G)), fa_product(G, K))
        else:
            Gm = all_marked(G)
            ref = faudes.IsNormal(
                to_faudes(Gm), nameset(observed(G)), fa_product(Gm, all_marked(K))
            )
        assert (cex is None) == bool(ref), f"libFAUDES IsNormal disagrees (marked={marked})"
        assert des.is_normal(G, K, marked=marked) == (cex is None)
        if cex is not None:
            check_normality_witness(G, K, cex, marked)


def check_normality_witness(
    G: Automaton, K: Automaton, cex: ObservationCounterexample, marked: bool
) -> None:
    H = legal(G, K)
    assert proj(G, cex.string) == proj(G, cex.other)
    s, o = run(H, cex.string), run(H, cex.other)
    assert s >= 0 and run(G, cex.other) >= 0
    if marked:
        assert H.marked[s] and G.marked[run(G, cex.other)]
        assert o < 0 or not H.marked[o]
    else:
        assert o < 0
    assert str(cex)


def test_normality_textbook():
    """Unobservable u then a: {ε, a} is not normal (u looks like ε), {ε, u, a, ua} is."""
    G = Automaton.from_lists(
        "G",
        ["0", "1", "2", "3"],
        ["u", "a"],
        [("0", "u", "1"), ("0", "a", "2"), ("1", "a", "3")],
        "0",
        ["0", "1", "2", "3"],
        observable=["a"],
    )
    K = Automaton.from_lists("K", ["0", "1"], ["u", "a"], [("0", "a", "1")], "0", ["0", "1"])
    cex = des.normality_counterexample(G, K)
    assert cex is not None and (cex.string, cex.other) == ((), ("u",))
    assert des.is_normal(G, G) and des.is_normal(G, G, marked=True)
    assert not des.is_normal(G, K, observable_events=["a"])
    assert des.is_normal(G, K, observable_events=["a", "u"])


# --------------------------------------------------------------------------- supnorm
@SETTINGS
@given(problems())
def test_supnorm(problem):
    """TCT supnorm; libFAUDES SupNorm (all-marked inputs) and SupNormClosed; properties."""
    G, K, hidden = problem
    ours = des.supnorm(G, K)
    event("empty" if ours.is_empty else "non-empty")
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G, K)
        pitct.supnorm("N", g, k, ws.numbers(hidden))
        broken = tct_nondeterministic("N")  # a TCT bug: test_tct_supnorm_nondeterministic
        tct = None if broken else ws.get("N", G.events)
    if tct is None:
        event("TCT supnorm returned a nondeterministic DES")
    else:
        assert des.language_equal(ours, tct), "TCT supnorm disagrees"

    Gm, Km = all_marked(G), all_marked(K)
    r = faudes.Generator()
    faudes.SupNorm(to_faudes(Gm), nameset(observed(G)), fa_product(Gm, Km), r)
    assert des.language_equal(des.supnorm(Gm, Km), from_faudes(r)), "libFAUDES SupNorm"
    closed = des.supnorm(G, K, closed=True)
    r = faudes.Generator()
    faudes.SupNormClosed(to_faudes(G), nameset(observed(G)), fa_product(G, K), r)
    assert des.language_equal(closed, from_faudes(r)), "libFAUDES SupNormClosed disagrees"

    E = legal(G, K)
    assert des.is_sublanguage(ours, E) and des.is_sublanguage(closed, E, marked=False)
    assert des.is_normal(G, ours, marked=True)
    assert des.is_normal(G, closed)
    assert des.language_equal(des.supnorm(G, ours), ours), "supnorm is idempotent"
    assert des.language_equal(des.supnorm(G, closed, closed=True), closed)
    if des.is_normal(G, K, marked=True):
        assert des.language_equal(ours, des.trim(E))


def test_tct_supnorm_nondeterministic():
    """Regression (TCT bug, found by test_supnorm): TCT's supnorm returned a DES whose
    initial state has two transitions on a9, and read as a nondeterministic automaton
    it accepts a9 a0, which the plant cannot do.  Ours is normal and inside E."""
    ev = ["a0", "a2", "a9", "a1", "a3", "a4"]
    tr = [(0, 1, 0), (0, 2, 1), (0, 4, 0), (0, 5, 0), (1, 2, 0), (1, 3, 2), (1, 5, 2)]
    tr += [(2, 1, 0), (2, 2, 3), (2, 4, 2), (2, 5, 2), (3, 0, 4), (3, 2, 2), (3, 3, 0)]
    tr += [(3, 5, 0), (4, 0, 0), (4, 2, 5), (4, 3, 0), (4, 5, 0), (5, 2, 4), (5, 3, 2)]
    tr += [(5, 5, 2)]
    G = Automaton.from_arrays(
        "G",
        ev,
        [True, True, False, False, False, True],
        6,
        0,
        [True, False, True, False, False, False],
        [a for a, _, _ in tr],
        [e for _, e, _ in tr],
        [b for _, _, b in tr],
        observable=[False, True, True, True, True, True],
    )
    K = Automaton.from_lists("K", ["0"], ["a1"], [], "0", ["0"])
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G, K)
        pitct.supnorm("N", g, k, ws.numbers(["a0"]))
        assert tct_nondeterministic("N")
        a9, a0 = ws.number["a9"], ws.number["a0"]
        after_a9 = {b for a, e, b in pitct.trans("N", convert=False) if a == 0 and e == a9}
        can_a0 = {a for a, e, _ in pitct.trans("N", convert=False) if e == a0}
        assert after_a9 & can_a0, "TCT's result has a9 a0"
    assert run(G, ["a9", "a0"]) < 0, "which the plant cannot do"
    ours = des.supnorm(G, K)
    assert not ours.is_empty
    assert des.is_normal(G, ours, marked=True) and des.is_sublanguage(ours, legal(G, K))


def test_supnorm_textbook():
    """E = {a, ua}: ua is legal, but a looks like ua... both survive; forbid ua and a
    goes too (its look-alike ua is a marked plant string outside E)."""
    G = Automaton.from_lists(
        "G",
        ["0", "1", "2", "3"],
        ["u", "a"],
        [("0", "u", "1"), ("0", "a", "2"), ("1", "a", "3")],
        "0",
        ["2", "3"],
        observable=["a"],
    )
    assert des.language_equal(des.supnorm(G, G), des.trim(G))
    K = Automaton.from_lists("K", ["0", "1"], ["u", "a"], [("0", "a", "1")], "0", ["1"])
    assert des.supnorm(G, K).is_empty
    assert not des.supnorm(G, K, observable_events=["a", "u"]).is_empty


# --------------------------------------------------------------------------- supconnorm
@SETTINGS
@given(problems())
def test_supconnorm(problem):
    """libFAUDES SupConNorm (trim plant: libFAUDES trims it) and TCT supscop (marked=True)."""
    G0, K, hidden = problem
    G = des.trim(G0)
    if G.is_empty:
        return
    ours = des.supconnorm(G, K)
    event("empty" if ours.is_empty else "non-empty")
    sup = faudes.System()
    faudes.SupConNorm(to_faudes(G), fa_selfloop(K, G.events), sup)
    assert des.language_equal(ours, des.trim(from_faudes(sup))), "libFAUDES SupConNorm"
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G0, K)
        pitct.supscop("S", g, k, ws.numbers(hidden))
        tct = ws.get("S", G.events)
    scop = des.supconnorm(G0, K, marked=True)
    assert des.language_equal(scop, tct), "TCT supscop disagrees"
    for J, plant, marked in ((ours, G, False), (scop, G0, True)):
        assert des.is_controllable(plant, J)
        assert des.is_nonblocking(J)
        assert des.is_normal(plant, J)
        assert not marked or des.is_normal(plant, J, marked=True)
        assert des.is_sublanguage(J, legal(plant, K))
        assert des.is_sublanguage(J, des.supcon(plant, K))


# --------------------------------------------------------------------------- observability
@SETTINGS
@given(problems())
def test_is_observable(problem):
    """TCT observable (every event); the counterexample is a real witness."""
    G, K, hidden = problem
    cex = des.observability_counterexample(G, K)
    event(f"observable={cex is None}")
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G, K)
        pitct.meet("KG", g, k)
        tct = pitct.observable(g, "KG", "o", ws.numbers(hidden))
    assert (cex is None) == bool(tct), "TCT observable disagrees"
    assert des.is_observable(G, K) == (cex is None)
    if des.is_observable(G, K):
        assert des.is_observable(G, K, all_events=False)
    if des.is_normal(G, K) and des.is_normal(G, K, marked=True):
        assert cex is None, "normal implies observable"
    if cex is not None:
        H = legal(G, K)
        assert proj(G, cex.string) == proj(G, cex.other)
        if cex.event is None:
            s, o = run(H, cex.string), run(H, cex.other)
            assert H.marked[s] and o >= 0 and not H.marked[o] and G.marked[run(G, cex.other)]
        else:
            assert run(H, cex.string) >= 0 and run(H, cex.other[:-1]) >= 0
            assert run(H, cex.other) < 0 and run(G, cex.other) >= 0


def test_observability_textbook():
    """c after u is illegal, u is unobservable: c and u·c look alike, so K is not
    observable when c may follow ε; it is when c is disabled altogether."""
    G = Automaton.from_lists(
        "G",
        ["0", "1", "2", "3"],
        ["u", "c"],
        [("0", "u", "1"), ("0", "c", "2"), ("1", "c", "3")],
        "0",
        ["0", "1", "2", "3"],
        controllable=["c"],
        observable=["c"],
    )
    K = Automaton.from_lists(
        "K", ["0", "1", "2"], ["u", "c"], [("0", "u", "1"), ("0", "c", "2")], "0", ["0", "1", "2"]
    )
    cex = des.observability_counterexample(G, K)
    assert cex is not None
    assert (cex.string, cex.other, cex.event) == (("c",), ("u", "c"), "c")
    assert des.is_observable(G, K, observable_events=["u", "c"])
    only_u = Automaton.from_lists("Ku", ["0", "1"], ["u", "c"], [("0", "u", "1")], "0", ["0", "1"])
    assert des.is_observable(G, only_u)


# --------------------------------------------------------------------------- supconrobs
@SETTINGS
@given(problems())
def test_supconrobs(problem):
    """TCT supconrobs; result controllable, observable, inside supcon; contains every
    controllable sublanguage that is normal in both senses."""
    G, K, hidden = problem
    ours = des.supconrobs(G, K)
    event("empty" if ours.is_empty else "non-empty")
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G, K)
        pitct.supconrobs("R", g, k, ws.numbers(hidden))
        tct = ws.get("R", G.events)
    assert des.language_equal(ours, tct), "TCT supconrobs disagrees"
    assert des.is_controllable(G, ours)
    assert des.is_nonblocking(ours)
    assert des.is_observable(G, ours)
    assert des.is_sublanguage(ours, des.supcon(G, K))
    scop = des.supconnorm(G, K, marked=True)
    if des.is_normal(G, scop):
        assert des.is_sublanguage(scop, ours), "normal ⊆ relatively observable"


def test_supconrobs_beats_supconnorm():
    """Cai, Zhang & Wonham's point: disabling the unobservable controllable v keeps c
    (relative observability ignores look-alikes the supervisor prevents); normality
    does not, and loses everything."""
    G = Automaton.from_lists(
        "G",
        ["0", "1", "2", "3"],
        ["v", "c"],
        [("0", "v", "1"), ("1", "c", "2"), ("0", "c", "3")],
        "0",
        ["0", "1", "2", "3"],
        controllable=["v", "c"],
        observable=["c"],
    )
    K = Automaton.from_lists(
        "K", ["0", "1"], ["v", "c"], [("0", "c", "1")], "0", ["0", "1"], ["v", "c"]
    )
    robs = des.supconrobs(G, K)
    assert des.language_equal(robs, K)
    assert des.supconnorm(G, K).is_empty and des.supconnorm(G, K, marked=True).is_empty
    tmp, ws = workspace()
    with tmp:
        g, k = tct_pair(ws, G, K)
        pitct.supconrobs("R", g, k, ws.numbers(["v"]))
        assert des.language_equal(robs, ws.get("R", G.events))
        pitct.supscop("S", g, k, ws.numbers(["v"]))
        assert ws.get("S", G.events).is_empty


def test_foreign_spec_event():
    """Like supcon, a specification may not use an event the plant lacks."""
    G = Automaton.from_lists("G", ["0"], ["a"], [("0", "a", "0")], "0", ["0"])
    K = Automaton.from_lists("K", ["0"], ["a", "z"], [("0", "z", "0")], "0", ["0"])
    for f in (des.supnorm, des.supconnorm, des.supconrobs, des.is_normal, des.is_observable):
        with pytest.raises(AlphabetError):
            f(G, K)


def test_state_limit(monkeypatch):
    """The Python-level constructions stop with StateLimitError past their bound."""
    from hshc.des import observation

    G = Automaton.from_lists(
        "G", ["0", "1", "2"], ["a"], [("0", "a", "1"), ("1", "a", "2")], "0", ["2"]
    )
    monkeypatch.setattr(observation, "OBSERVATION_MAX_STATES", 2)
    for f in (des.supnorm, des.is_normal, des.supconrobs):
        with pytest.raises(des.StateLimitError, match="OBSERVATION_MAX_STATES"):
            f(G, G)
