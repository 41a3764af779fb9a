"""Differential tests: hshc against libFAUDES and TCT (pitct) on random automata.

Each operation is run by hshc and by both reference tools on the same input; the
results must agree in state count, transition count and (closed and marked) language.
Each test says which notion of state count it compares, because the tools differ in
what they return (trim or not, minimal or not):

* ``sync``: reachable part of the synchronous product in all three tools.  A TCT DES
  has no alphabet (only the events on its transitions), so TCT builds plants as meets of
  self-looped components, which keeps declared-but-unused events blocked; TCT's own
  ``sync`` is compared on the components as TCT sees them (:func:`tct_view`).
* ``supcon``: trim supervisor built on the plant x spec product (TCT and hshc return
  it trim but not minimal; libFAUDES's result is trimmed with ``faudes.Trim`` first).
* ``project``: the projections are compared after minimization (the subset
  constructions of the tools need not produce the same number of states).
* ``minstate``: the minimal accessible automaton for both languages.

A disagreement is a bug in one of the tools: keep the failing example (hypothesis
prints it) as a regression test and report it; never weaken the comparison.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import automata, components, plant_and_spec

faudes = pytest.importorskip("faudes")
pitct = pytest.importorskip("pitct")

from refs import TctWorkspace, from_faudes, open_pitct, to_faudes  # noqa: E402

import hshc.des as des  # noqa: E402
from hshc.des.automaton import Automaton  # noqa: E402

#: ``HSHC_DIFF_EXAMPLES=2000 pytest tests/test_differential.py`` for a long local run.
EXAMPLES = int(os.environ.get("HSHC_DIFF_EXAMPLES", "60"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
SLOW = settings(SETTINGS, max_examples=max(1, EXAMPLES * 2 // 3))  # the costlier tests


# --------------------------------------------------------------------------- helpers
def workspace() -> tuple[tempfile.TemporaryDirectory[str], TctWorkspace]:
    tmp = tempfile.TemporaryDirectory()
    return tmp, open_pitct(Path(tmp.name) / "tct")


def alphabet_of(automata_: Sequence[Automaton]) -> tuple[list[str], list[bool]]:
    """Union alphabet (first-seen order) and controllability."""
    attrs: dict[str, bool] = {}
    for a in automata_:
        for e, c in zip(a.events, a.controllable, strict=True):
            attrs.setdefault(e, bool(c))
    return list(attrs), [attrs[e] for e in attrs]


def fa_parallel(parts: Sequence[Automaton]) -> object:
    """libFAUDES synchronous product of the parts, as a System with their attributes."""
    g = to_faudes(parts[0])
    for p in parts[1:]:
        r = faudes.System()
        faudes.Parallel(g, to_faudes(p), r)
        g = r
    events, ctrl = alphabet_of(parts)
    for e, c in zip(events, ctrl, strict=True):
        if c:
            g.SetControllable(e)
        else:
            g.ClrControllable(e)
    return g


def fa_selfloop(spec: Automaton, events: Sequence[str]) -> object:
    """libFAUDES spec self-looped with ``events`` it lacks (libFAUDES needs equal alphabets)."""
    k = to_faudes(spec)
    extra = [e for e in events if e not in spec.events]
    if extra:
        ns = faudes.EventSet()
        for e in extra:
            ns.Insert(e)
        faudes.SelfLoop(k, ns)
    return k


def tct_view(A: Automaton) -> Automaton:
    """``A`` as TCT sees it: a TCT DES has no alphabet, only the events on its transitions."""
    used = sorted(set(int(j) for j in A.evt))
    new = np.full(A.n_events, -1, dtype=np.int64)
    new[used] = np.arange(len(used))
    return Automaton.from_arrays(
        A.name,
        [A.events[j] for j in used],
        A.controllable[used],
        A.n_states,
        A.initial,
        A.marked,
        A.src,
        new[A.evt],
        A.dst,
        observable=A.observable[used],
        state_names=A.state_names,
    )


def tct_sync(ws: TctWorkspace, parts: Sequence[Automaton], name: str) -> str:
    """TCT's own sync (it sees only the events each component uses: see tct_view)."""
    names = [ws.put(p, f"{name}{i}") for i, p in enumerate(parts)]
    if len(names) == 1:
        return names[0]
    pitct.sync(name, *names)
    return name


def tct_plant(ws: TctWorkspace, parts: Sequence[Automaton], name: str) -> str:
    """The synchronous product built in TCT as meet of self-looped components.

    ``sync(G1, G2) = meet(selfloop(G1, S2 - S1), selfloop(G2, S1 - S2))`` keeps each
    component's declared alphabet: an event it declares but never enables stays blocked,
    which TCT's ``sync`` cannot express (a DES has no alphabet).
    """
    events, ctrl = alphabet_of(parts)
    names = [tct_selfloop(ws, p, events, ctrl, f"{name}L{i}") for i, p in enumerate(parts)]
    if len(names) == 1:
        return names[0]
    pitct.meet(name, *names)
    return name


def tct_selfloop(
    ws: TctWorkspace, spec: Automaton, events: Sequence[str], ctrl: Sequence[bool], name: str
) -> str:
    ws.put(spec, name + "0")
    extra = [(e, c) for e, c in zip(events, ctrl, strict=True) if e not in spec.events]
    if not extra:
        return name + "0"
    pitct.selfloop(name, name + "0", [ws.event_number(e, c) for e, c in extra])
    return name


def counts(A: Automaton) -> tuple[int, int]:
    return A.n_states, A.n_transitions


def agree(ours: Automaton, *refs: tuple[str, Automaton]) -> None:
    """Same state and transition counts and the same closed and marked language."""
    for tool, R in refs:
        assert counts(ours) == counts(R), f"{tool}: {counts(R)} vs hshc {counts(ours)}"
        assert des.language_equal(ours, R), f"{tool}: languages differ"


# --------------------------------------------------------------------------- sync
@SETTINGS
@given(components(2, 4, max_states=5))
def test_sync(parts):
    """Reachable synchronous product (no trimming) in all three tools."""
    ours = des.sync(*parts)
    fa = from_faudes(fa_parallel(parts))
    views = [tct_view(p) for p in parts]
    ours_view = des.sync(*views)
    tmp, ws = workspace()
    with tmp:
        events, _ = alphabet_of(parts)
        tct_meet = ws.get(tct_plant(ws, parts, "P"), events)
        tct = ws.get(tct_sync(ws, views, "S"), alphabet_of(views)[0])
    agree(ours, ("libFAUDES Parallel", fa), ("TCT meet of selfloops", tct_meet))
    agree(ours_view, ("TCT sync (used events only)", tct))


@SETTINGS
@given(st.data())
def test_meet(data):
    """Meet = product over the union alphabet; libFAUDES Product, TCT meet (reachable)."""
    parts = data.draw(components(2, 3, max_states=5))
    ours = des.meet(*parts)
    g = to_faudes(parts[0])
    for p in parts[1:]:
        r = faudes.Generator()
        faudes.Product(g, to_faudes(p), r)
        g = r
    fa = from_faudes(g)
    tmp, ws = workspace()
    with tmp:
        names = [ws.put(p, f"M{i}") for i, p in enumerate(parts)]
        pitct.meet("MEET", *names)
        tct = ws.get("MEET")
    # the alphabet of a meet result is irrelevant to its language; counts and language:
    agree(ours, ("libFAUDES Product", fa), ("TCT meet", tct))


# --------------------------------------------------------------------------- supcon
@SETTINGS
@given(plant_and_spec(1, 3, max_states=4, spec_max_states=4))
def test_supcon(ps):
    """Trim supervisor on the plant x spec product (libFAUDES result trimmed first)."""
    plants, spec = ps
    events, ctrl = alphabet_of(plants)
    ours = des.supcon(plants, spec)
    event("empty supervisor" if ours.is_empty else "non-empty supervisor")
    assert des.is_controllable(plants, ours)
    assert des.is_nonblocking(ours)

    G = fa_parallel(plants)
    sup = faudes.System()
    faudes.SupCon(G, fa_selfloop(spec, events), sup)
    faudes.Trim(sup)
    fa = from_faudes(sup)

    tmp, ws = workspace()
    with tmp:
        gname = tct_plant(ws, plants, "G")
        kname = tct_selfloop(ws, spec, events, ctrl, "K")
        pitct.supcon("SUP", gname, kname)
        tct = ws.get("SUP", events)
    agree(ours, ("libFAUDES SupCon+Trim", fa), ("TCT supcon", tct))


@SLOW
@given(st.data())
def test_supcon_with_two_specs(data):
    """A list of specs means their conjunction (TCT: meet; libFAUDES: Product)."""
    plants, K1 = data.draw(plant_and_spec(1, 2, max_states=4, spec_max_states=3))
    events, ctrl = alphabet_of(plants)
    sub = data.draw(st.lists(st.sampled_from(events), min_size=1, unique=True))
    K2 = data.draw(
        automata(
            max_states=3,
            alphabet=sorted(sub),
            name="K2",
            random_initial=False,
            density=0.75,
            min_marked=1,
            controllable=dict(zip(events, ctrl, strict=True)),
        )
    )
    ours = des.supcon(plants, [K1, K2])
    event("empty supervisor" if ours.is_empty else "non-empty supervisor")

    spec = faudes.Generator()
    faudes.Product(fa_selfloop(K1, events), fa_selfloop(K2, events), spec)
    sup = faudes.System()
    faudes.SupCon(fa_parallel(plants), spec, sup)
    faudes.Trim(sup)
    fa = from_faudes(sup)

    tmp, ws = workspace()
    with tmp:
        gname = tct_plant(ws, plants, "G")
        k1 = tct_selfloop(ws, K1, events, ctrl, "KA")
        k2 = tct_selfloop(ws, K2, events, ctrl, "KB")
        pitct.meet("K", k1, k2)
        pitct.supcon("SUP", gname, "K")
        tct = ws.get("SUP", events)
    agree(ours, ("libFAUDES SupCon+Trim", fa), ("TCT supcon", tct))


@SETTINGS
@given(automata(max_states=6, max_events=4))
def test_accessible_and_coaccessible(A):
    """Accessible part and coaccessible part (no reachability cut) against libFAUDES."""
    acc = to_faudes(A)
    faudes.Accessible(acc)
    co = to_faudes(A)
    faudes.Coaccessible(co)
    for ours, theirs in ((des.accessible(A), acc), (des.coaccessible(A), co)):
        R = from_faudes(theirs)
        assert counts(ours) == counts(R)
        assert des.language_equal(ours, R)


@SETTINGS
@given(plant_and_spec(1, 3, max_states=4, spec_max_states=4))
def test_is_controllable(ps):
    """Controllability of the spec (self-looped to the plant alphabet) w.r.t. the plant."""
    plants, spec = ps
    events, ctrl = alphabet_of(plants)
    ours = des.is_controllable(plants, spec)
    event(f"controllable: {ours}")
    fa = faudes.IsControllable(fa_parallel(plants), fa_selfloop(spec, events))
    tmp, ws = workspace()
    with tmp:
        gname = tct_plant(ws, plants, "G")
        kname = tct_selfloop(ws, spec, events, ctrl, "K")
        tct = pitct.is_controllable(gname, kname)
    assert ours == bool(fa), "libFAUDES IsControllable disagrees"
    assert ours == bool(tct), "TCT condat/is_controllable disagrees"


# --------------------------------------------------------------------------- blocking
@SETTINGS
@given(automata(max_states=6, max_events=4))
def test_is_nonblocking(A):
    ours = des.is_nonblocking(A)
    event(f"nonblocking: {ours}")
    fa = faudes.IsNonblocking(to_faudes(A))
    tmp, ws = workspace()
    with tmp:
        tct = pitct.is_nonblocking(ws.put(A, "A"))
    assert ours == bool(fa), "libFAUDES IsNonblocking disagrees"
    assert ours == bool(tct), "TCT is_nonblocking disagrees"


@SETTINGS
@given(automata(max_states=6, max_events=4))
def test_trim(A):
    """Accessible and coaccessible part: same counts and language."""
    ours = des.trim(A)
    g = to_faudes(A)
    faudes.Trim(g)
    fa = from_faudes(g)
    tmp, ws = workspace()
    with tmp:
        pitct.trim("T", ws.put(A, "A"))
        tct = ws.get("T", A.events)
    agree(ours, ("libFAUDES Trim", fa), ("TCT trim", tct))


@SETTINGS
@given(components(2, 2, max_states=4))
def test_nonconflicting(parts):
    """Nonconflict of the trimmed automata: their synchronous product is nonblocking.

    TCT's nonconflict uses meet, so both are self-looped to the union alphabet first.
    """
    ours = des.nonconflicting(*parts)
    event(f"nonconflicting: {ours}")
    trimmed = [to_faudes(p) for p in parts]
    for g in trimmed:
        faudes.Trim(g)
    both = faudes.Generator()
    faudes.Parallel(trimmed[0], trimmed[1], both)
    fa = faudes.IsNonblocking(both)
    events, ctrl = alphabet_of(parts)
    tmp, ws = workspace()
    with tmp:
        names = []
        for i, p in enumerate(parts):
            looped = tct_selfloop(ws, p, events, ctrl, f"L{i}")
            pitct.trim(f"T{i}", looped)
            names.append(f"T{i}")
        tct = pitct.nonconflict(*names)
    assert ours == bool(fa), "libFAUDES disagrees"
    assert ours == bool(tct), "TCT nonconflict disagrees"


# --------------------------------------------------------------------------- projection
@SETTINGS
@given(st.data())
def test_project(data):
    """Natural projection; state counts compared after minimization in every tool."""
    A = data.draw(automata(max_states=6, min_events=2, max_events=5))
    keep = data.draw(st.lists(st.sampled_from(A.events), unique=True, max_size=A.n_events))
    erased = [e for e in A.events if e not in keep]
    ours = des.project(A, keep)
    assert set(ours.events) == set(keep)
    ours_min = des.minstate(ours)

    ns = faudes.EventSet()
    for e in keep:
        ns.Insert(e)
    p = faudes.Generator()
    faudes.Project(to_faudes(A), ns, p)
    assert p.IsDeterministic()
    fa = from_faudes(p)
    q = faudes.Generator()
    faudes.StateMin(p, q)
    fa_min = from_faudes(q)

    tmp, ws = workspace()
    with tmp:
        name = ws.put(A, "A")
        if erased:
            pitct.project("P", name, ws.numbers(erased))
            name = "P"
        tct = ws.get(name, keep)
        pitct.minstate("PM", name)
        tct_min = ws.get("PM", keep)
    assert des.language_equal(ours, fa), "libFAUDES Project: languages differ"
    assert des.language_equal(ours, tct), "TCT project: languages differ"
    agree(ours_min, ("libFAUDES Project+StateMin", fa_min), ("TCT project+minstate", tct_min))


# --------------------------------------------------------------------------- minstate
@SETTINGS
@given(automata(max_states=7, max_events=4))
def test_minstate(A):
    """Minimal accessible automaton keeping both the closed and the marked language."""
    ours = des.minstate(A)
    g = to_faudes(A)
    faudes.Accessible(g)
    m = faudes.Generator()
    faudes.StateMin(g, m)
    fa = from_faudes(m)
    tmp, ws = workspace()
    with tmp:
        pitct.minstate("M", ws.put(A, "A"))
        tct = ws.get("M", A.events)
    agree(ours, ("libFAUDES StateMin", fa), ("TCT minstate", tct))
    assert des.language_equal(ours, A)


# --------------------------------------------------------------------------- condat
@SLOW
@given(plant_and_spec(1, 2, max_states=4, spec_max_states=3))
def test_condat(ps):
    """Disabled controllable events per supervisor state agree with TCT's condat."""
    plants, spec = ps
    events, ctrl = alphabet_of(plants)
    S = des.supcon(plants, spec)
    if S.is_empty:
        event("empty supervisor")
        return
    ours = des.condat(plants, S)
    event("some event disabled" if any(ours.values()) else "nothing disabled")
    tmp, ws = workspace()
    with tmp:
        gname = tct_plant(ws, plants, "G")
        sname = ws.put(S, "S")  # TCT state k is S's k-th state, initial first
        theirs = tct_condat(ws, gname, sname, S)
    assert {k: v for k, v in ours.items() if v} == theirs


def parse_tct_control_data(text: str) -> dict[int, list[int]]:
    """Control data from TCT's printdat text: ``state: ev ev ...`` entries after
    ``control data:``, possibly several entries on one line.

    pitct's own ``DatInfo.control_data`` keeps at most two events per state (its regex
    is ``\\d+:\\s*\\d+\\s{1,4}\\d*``), so the text is parsed here.
    """
    body = text.split("control data:", 1)[1]
    out: dict[int, list[int]] = {}
    state = None
    for tok in body.split():
        if tok.endswith(":") and tok[:-1].isdigit():
            state = int(tok[:-1])
            out[state] = []
        elif tok.isdigit() and state is not None:
            out[state].append(int(tok))
    return out


def tct_condat(ws: TctWorkspace, gname: str, sname: str, S: Automaton) -> dict[str, frozenset[str]]:
    """TCT's condat of supervisor ``S`` (stored as ``sname``), keyed by S's state names."""
    pitct.condat(sname + "DAT", gname, sname)
    info = pitct.printdat(sname + "DAT_txt", sname + "DAT", convert=False)
    order = [S.initial] + [i for i in range(S.n_states) if i != S.initial]
    return {
        S.state_name(order[k]): frozenset(ws.name_of[e] for e in evs)
        for k, evs in parse_tct_control_data(info._text).items()
    }


def test_condat_more_than_two_disabled_events():
    """Regression: pitct's DatInfo drops all but two disabled events of a state.

    Found by test_condat: a one-state plant with five controllable self-loops and a spec
    allowing only the uncontrollable one.
    """
    events = ["a0", "a2", "a3", "a4", "a6", "a8"]
    ctrl = [e for e in events if e != "a3"]
    G = Automaton.from_lists("G", ["0"], events, [("0", e, "0") for e in events], "0", ["0"], ctrl)
    K = Automaton.from_lists("K", ["0"], events, [("0", "a3", "0")], "0", ["0"], ctrl)
    S = des.supcon(G, K)
    ours = des.condat(G, S)
    assert ours == {S.state_name(0): frozenset(ctrl)}
    tmp, ws = workspace()
    with tmp:
        theirs = tct_condat(ws, ws.put(G, "G"), ws.put(S, "S"), S)
    assert theirs == ours


def test_language_equal_without_events():
    """Regression found by test_sync/test_project: automata with an empty alphabet
    (TCT view of a component without transitions; projection onto no events) made
    language_equal fail with 'need at least one array to concatenate'."""
    A = Automaton.from_lists("A", ["0"], [], [], "0")
    M = Automaton.from_lists("M", ["0"], [], [], "0", ["0"])
    assert des.language_equal(A, A)
    assert not des.language_equal(A, M)
    assert des.language_equal(A, M, marked=False)
    assert des.is_sublanguage(A, M)


# --------------------------------------------------------------------------- supreduce
@SLOW
@given(plant_and_spec(1, 2, max_states=4, spec_max_states=3))
def test_supreduce_controls_like_supcon(ps):
    """A reduced supervisor, met with the plant, gives the supcon behavior (as TCT's does).

    Reduced supervisors are not unique, so only sizes are bounded, not compared.
    """
    plants, spec = ps
    events, _ = alphabet_of(plants)
    S = des.supcon(plants, spec)
    if S.is_empty:
        event("empty supervisor")
        return
    R = des.supreduce(plants, S)
    event(f"reduced {S.n_states} -> {R.n_states} states")
    assert R.n_states <= des.minstate(S).n_states
    G = des.sync(*plants)
    closed = des.trim(des.meet(G, R))
    assert des.language_equal(closed, S)
    tmp, ws = workspace()
    with tmp:
        gname = tct_plant(ws, plants, "G")
        sname = ws.put(S, "S")
        pitct.condat("SDAT", gname, sname)
        pitct.supreduce("SRED", gname, sname, "SDAT")
        tct = ws.get("SRED", events)
    tct_closed = des.trim(des.meet(G, tct))
    assert des.language_equal(tct_closed, S), "TCT supreduce changes the behavior"


# --------------------------------------------------------------------------- isomorphism
@SETTINGS
@given(st.data())
def test_isomorphic(data):
    """Isomorphism of A with a renumbered copy and with an unrelated automaton (TCT isomorph).

    Compared on accessible TCT views (used events only), since TCT keeps no alphabet and
    its isomorph is wrong on DES with unreachable states: ``create(4, [(2,0,1)], [])``
    and ``create(4, [(1,0,3)], [])`` are isomorphic (0->0, 2->1, 1->3, 3->2), but
    ``isomorph`` says no (and says yes with the arguments swapped).
    """
    A = tct_view(
        des.accessible(data.draw(automata(max_states=5, max_events=4, random_initial=False)))
    )
    perm = data.draw(st.permutations(range(A.n_states)))
    inv = np.argsort(perm)
    P = Automaton.from_arrays(
        "P",
        A.events,
        A.controllable,
        A.n_states,
        int(inv[A.initial]),
        A.marked[perm],
        inv[A.src],
        A.evt,
        inv[A.dst],
    )
    B = tct_view(
        des.accessible(data.draw(automata(max_states=5, alphabet=A.events, random_initial=False)))
    )
    assert des.isomorphic(A, P)
    ours = des.isomorphic(A, B)
    event(f"isomorphic: {ours}")
    tmp, ws = workspace()
    with tmp:
        a, p, b = ws.put(A, "A"), ws.put(P, "P"), ws.put(B, "B")
        assert pitct.isomorph(a, p)
        assert ours == pitct.isomorph(a, b), "TCT isomorph disagrees"
