"""The symmetry reduction (issue 13) against the explicit engine and libFAUDES.

* The paper's field team, N = 2..6 UGVs: every verdict, size, witness length of Algorithm 1
  on the quotient equals the explicit run, and the lifted witnesses are real team strings.
* A team with a deliberately broken spec conflicts at N = 2, 3 (explicit and symmetric
  agree) and at N = 20 (symmetric), with the same shortest witness.
* Random symmetric teams (hypothesis): a random base component, 2-3 copies of a random
  template and random specs that treat the copies alike, conflicting ones included.
* libFAUDES on the small factory with k identical second machines.
"""

from __future__ import annotations

import os
import random
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import automata

from hshc.des import (
    Automaton,
    blocking_witness,
    coaccessible,
    is_nonblocking,
    supcon,
    sync,
)
from hshc.des.fixpoint import coreachable
from hshc.des.symmetry import (
    SymmetricSupervisor,
    SymmetryError,
    concretize,
    explicit_size,
    find_groups,
    lift_spec,
)
from hshc.model import load_system
from hshc.synthesis import SpecInput, SynthesisError, modular

ROOT = Path(__file__).resolve().parents[1]
TEAM = ROOT / "models" / "field_team.yaml"
CONFLICT = ROOT / "tests" / "data" / "synth" / "field_team_conflict.yaml"
FACTORY = ROOT / "models" / "factory" / "factory.yaml"
EXAMPLES = int(os.environ.get("HSHC_HYPOTHESIS_EXAMPLES", "40"))


@cache
def system(path: Path, n: int):
    key = "n_m2" if path == FACTORY else "n_ugv"
    return load_system(path, {key: n})


def run(path: Path, n: int, method: str, centralized: bool = True):
    s = system(path, n)
    specs = [SpecInput(x.name, x.automaton, tuple(x.policies)) for x in s.specs]
    return modular(
        s.name,
        s.components,
        specs,
        method=method,
        groups=s.groups,
        reduce=False,
        centralized=centralized,
    )


@cache
def both(path: Path, n: int):
    return run(path, n, "explicit"), run(path, n, "symmetric")


def state_after(A: Automaton, string) -> int:
    """The state of ``A`` after ``string`` (events outside its alphabet ignored), or -1."""
    q = A.initial
    alphabet = A.event_set
    for e in string:
        if e in alphabet:
            q = A.succ(q, A.event_index(e))
            if q < 0:
                return -1
    return q


def assert_same(ex, sy) -> None:
    """Every verdict and size of two Algorithm 1 runs agree; witnesses are as short."""
    assert ex.plant_size == sy.plant_size
    for a, b in zip(ex.specs, sy.specs, strict=True):
        assert a.name == b.name
        assert a.local_plant == b.local_plant
        assert a.local_size == b.local_size, a.name
        assert a.controllable_as_given == b.controllable_as_given, a.name
        assert a.nonblocking_as_given == b.nonblocking_as_given, a.name
        assert a.used == b.used, a.name
        assert a.direct_matches_supcon == b.direct_matches_supcon, a.name
        assert a.size == b.size, a.name
        if a.counterexample is not None:
            assert len(a.counterexample.string) == len(b.counterexample.string), a.name
    assert ex.nonconflicting == sy.nonconflicting
    assert ex.modular_equals_centralized == sy.modular_equals_centralized
    assert ex.central_size == sy.central_size
    if ex.conflict_witness is not None:
        assert len(ex.conflict_witness) == len(sy.conflict_witness)


def assert_witnesses_real(ex, sy) -> None:
    """The lifted witnesses are team strings that show what they claim (explicitly)."""
    comps = ex.components
    for a, b in zip(ex.specs, sy.specs, strict=True):
        c = b.counterexample
        if c is None:
            continue
        sub = [x for x in comps if x.name in a.local_plant]
        closed = sync(*sub, a.spec)
        q = state_after(closed, c.string)
        assert q >= 0, f"{a.name}: witness {c.string} is not in L(G_sub || K)"
        plant = sync(*sub)
        assert state_after(plant, (*c.string, c.event)) >= 0, "the plant cannot do the event"
        assert state_after(a.spec, (*c.string, c.event)) < 0, "the spec allows the event"
        assert c.event in {
            e for e, k in zip(plant.events, plant.controllable, strict=True) if not k
        }
    if sy.conflict_witness is not None:
        loop = sync(*comps, *(r.supervisor for r in ex.specs), state_names=False)
        q = state_after(loop, sy.conflict_witness)
        assert q >= 0
        co = coreachable(loop.n_states, loop.src, loop.dst, np.flatnonzero(loop.marked))
        assert not co[q], "no marked state can be reached after the witness"


# ----------------------------------------------------------------------------- paper team
@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_field_team_symmetric_equals_explicit(n):
    ex, sy = both(TEAM, n)
    assert ex.method == "explicit product" and sy.method.startswith("symmetry reduction")
    assert_same(ex, sy)
    assert sy.nonconflicting and sy.modular_equals_centralized
    assert_witnesses_real(ex, sy)


@pytest.mark.parametrize("n,centralized", [(10, True), (20, False)])
def test_field_team_findings_at_scale(n, centralized):
    """Sec. 4.4's findings hold for 1 UAV + 10 and 20 UGVs; theorem and quotient agree."""
    r = run(TEAM, n, "auto", centralized)
    assert r.method.startswith("symmetry reduction")
    assert [s.used for s in r.specs] == ["supcon", "supcon", "direct", "direct", "direct", "supcon"]
    assert r.plant_size[0] == 5 * 4**n
    assert r.nonconflicting is True and r.modular_equals_centralized is True
    eq = [c for c in r.checks if c.name == "modular = centralized"]
    assert [c.holds for c in eq] == [True, True][: 1 + centralized]
    assert eq[0].method.startswith("theorem") and "Queiroz" in eq[0].method
    assert r.specs[5].counterexample.string[:2] == ("ugv1.receive_mission", "ugv1.start_mission")


def test_auto_keeps_the_explicit_product_for_the_paper_team():
    r = run(TEAM, 2, "auto")
    assert r.method == "explicit product"
    assert all(c.method.startswith(("explicit", "theorem")) for c in r.checks)


# ----------------------------------------------------------------------------- conflicts
@pytest.mark.parametrize("n", [2, 3])
def test_broken_team_conflicts_explicit_and_symmetric(n):
    ex, sy = both(CONFLICT, n)
    assert_same(ex, sy)
    assert ex.nonconflicting is False and sy.nonconflicting is False
    assert ex.modular_equals_centralized is False
    assert_witnesses_real(ex, sy)
    assert [c.holds for c in sy.checks if c.name == "nonconflicting"] == [False]
    faudes = pytest.importorskip("faudes")
    from refs import to_faudes

    for r in (ex, both(TEAM, n)[0]):  # libFAUDES: the broken team blocks, the paper's not
        loop = sync(*r.components, *(x.supervisor for x in r.specs), state_names=False)
        assert bool(faudes.IsNonblocking(to_faudes(loop))) is r.nonconflicting


def test_broken_team_conflicts_at_n20_with_the_shortest_witness():
    r = run(CONFLICT, 20, "auto", centralized=False)
    assert r.nonconflicting is False
    assert r.modular_equals_centralized is None  # the theorem needs nonconflict
    small = both(CONFLICT, 2)[0]
    assert (
        r.conflict_witness
        == small.conflict_witness
        == ("uav.arm", "uav.receive_mission", "uav.take_off", "uav.start_mission")
    )
    # the witness is a string of the supervised team: every supervisor allows it
    sups = r.supervisors
    for S in sups:
        if isinstance(S, SymmetricSupervisor):
            for e in r.conflict_witness:
                assert S.enabled(e), (S.name, e)
                S.execute(e)
        else:
            assert state_after(S, r.conflict_witness) >= 0, S.name


# ----------------------------------------------------------------------------- supervisors
def test_symmetric_supervisor_enables_like_the_explicit_one():
    """Random walks of 1 UAV + 3 UGVs under S_B3: same enabled events at every step."""
    ex, sy = both(TEAM, 3)
    S = ex.specs[5].supervisor
    Q = sy.supervisors[5]
    assert isinstance(Q, SymmetricSupervisor) and sy.specs[5].on_quotient
    assert set(Q.events) == set(S.events)
    plant = sync(*[c for c in ex.components if c.name.startswith("ugv")])
    rng = random.Random(13)
    for _ in range(20):
        Q.reset()
        q, g = S.initial, plant.initial
        for _ in range(40):
            choices = [
                plant.events[int(e)] for e in plant.evt[plant.indptr()[g] : plant.indptr()[g + 1]]
            ]
            for e in choices:
                assert Q.enabled(e) == (S.succ(q, S.event_index(e)) >= 0), e
            allowed = [e for e in choices if Q.enabled(e)]
            if not allowed:
                break
            e = rng.choice(allowed)
            Q.execute(e)
            q = S.succ(q, S.event_index(e))
            g = plant.succ(g, plant.event_index(e))


# ----------------------------------------------------------------------------- errors
def test_a_spec_that_singles_out_a_member_is_not_lifted():
    s = system(TEAM, 2)
    groups = find_groups(s.components, s.groups)
    K = next(x.automaton for x in s.specs if x.name == "H_B3")
    keep = [i for i, e in enumerate(K.events) if not e.startswith("ugv2.")]
    one = Automaton.from_lists(
        "H_one",
        list(K.state_names),
        [K.events[i] for i in keep],
        [t for t in K.transitions() if not t[1].startswith("ugv2.")],
        K.state_name(K.initial),
        [K.state_name(i) for i in np.flatnonzero(K.marked)],
        [e for e in K.controllable_events if not e.startswith("ugv2.")],
    )
    with pytest.raises(SymmetryError, match=r"'H_one'.*no transition for ugv2\.|does not treat"):
        lift_spec(one, groups)
    specs = [SpecInput("H_one", one)]
    with pytest.raises(SynthesisError, match="method 'symmetric'.*H_one"):
        modular("t", s.components, specs, method="symmetric", groups=s.groups)
    r = modular("t", s.components, specs, method="auto", groups=s.groups)
    assert r.method == "explicit product"


def test_a_team_without_identical_instances_has_no_group():
    s = system(TEAM, 1)
    specs = [SpecInput(x.name, x.automaton) for x in s.specs]
    with pytest.raises(SynthesisError, match="no two instances have the same automaton"):
        modular("t", s.components, specs, method="symmetric")


def test_counter_automaton_and_explicit_sizes():
    s = system(TEAM, 4)
    (g,) = find_groups(s.components, s.groups)
    C, counts = g.counter()
    assert C.n_states == 35  # C(4+3, 3)
    assert (counts.sum(axis=1) == 4).all()
    ugvs = [c for c in s.components if c.name.startswith("ugv")]
    full = sync(*ugvs)
    assert explicit_size(C, [g]) == (full.n_states, full.n_transitions)
    assert sum(g.multiplicities()) == 4**4


def test_concretize_picks_the_first_member_in_the_state():
    s = system(TEAM, 3)
    (g,) = find_groups(s.components, s.groups)
    labels = [
        "ugv.receive_mission@B1",
        "ugv.start_mission@B1",
        "ugv.start_mission@B1",
        "uav.arm",
        "ugv.receive_mission@B1",
        "ugv.detect_obstacle@B2",
    ]
    assert concretize(labels, [g]) == (
        "ugv1.receive_mission",
        "ugv1.start_mission",
        "ugv2.start_mission",
        "uav.arm",
        "ugv3.receive_mission",
        "ugv1.detect_obstacle",
    )
    with pytest.raises(SymmetryError, match="no member"):
        concretize(["ugv.finish_mission@B2"], [g])


# ----------------------------------------------------------------------------- random teams
LOCAL = ["t0", "t1", "t2", "t3"]  # template events: t0, t2 controllable
BASE = ["b.b0", "b.b1", "b.b2"]  # base events: b0, b2 controllable


def _ctrl(e: str) -> bool:
    return e[-1] in "02"


@st.composite
def symmetric_teams(draw):
    """(components, specs, groups): a base, 2-3 copies of a template, 1-3 uniform specs."""
    dense = st.sampled_from([0.5, 0.75, 1.0])
    T = draw(
        automata(
            max_states=3,
            alphabet=LOCAL,
            controllable=_ctrl,
            name="T",
            random_initial=False,
            density=draw(dense),
            min_marked=1,
            named_states=True,
        )
    )
    base = draw(
        automata(
            max_states=3,
            alphabet=BASE,
            controllable=_ctrl,
            name="b",
            random_initial=False,
            density=draw(dense),
            min_marked=1,
        )
    )
    n = draw(st.integers(2, 3))
    members = [
        T.replace(name=f"r{i}", events=tuple(f"r{i}.{x}" for x in LOCAL)) for i in range(1, n + 1)
    ]
    specs = []
    for k in range(draw(st.integers(1, 3))):
        pool = [*BASE, *(f"r.{x}" for x in LOCAL)]
        evs = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=4, unique=True))
        H = draw(
            automata(
                max_states=3,
                alphabet=sorted(evs),
                controllable=_ctrl,
                name=f"H_{k}",
                random_initial=False,
                density=draw(dense),
                min_marked=1,
                named_states=True,
            )
        )
        specs.append(SpecInput(f"H_{k}", _expand(H, n)))
    return [base, *members], specs, {"r": [m.name for m in members]}


def _expand(H: Automaton, n: int) -> Automaton:
    """Role ``r.x`` -> one transition per member ``ri.x`` (same source and target)."""

    def team(e):
        return [f"r{i}.{e[2:]}" for i in range(1, n + 1)] if e.startswith("r.") else [e]

    events = [g for e in H.events for g in team(e)]
    tr = [(a, g, b) for a, e, b in H.transitions() for g in team(e)]
    return Automaton.from_lists(
        H.name,
        list(H.state_names),
        events,
        tr,
        H.state_name(H.initial),
        [H.state_name(i) for i in np.flatnonzero(H.marked)],
        [e for e in events if _ctrl(e)],
    )


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(symmetric_teams())
def test_random_symmetric_teams_agree_with_the_explicit_engine(team):
    comps, specs, groups = team
    ex = modular("r", comps, specs, method="explicit", reduce=False)
    sy = modular("r", comps, specs, method="symmetric", groups=groups)
    event("conflicting" if not ex.nonconflicting else "nonconflicting")
    event(
        "some spec uncontrollable"
        if not all(r.controllable_as_given for r in ex.specs)
        else "all controllable"
    )
    assert_same(ex, sy)
    assert_witnesses_real(ex, sy)


def test_the_random_teams_include_conflicting_ones():
    """The strategy above reaches both verdicts (so the comparison covers conflicts)."""
    seen = set()

    @settings(
        max_examples=60,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(symmetric_teams())
    def probe(team):
        comps, specs, groups = team
        seen.add(
            modular(
                "r", comps, specs, method="symmetric", groups=groups, centralized=False
            ).nonconflicting
        )

    probe()
    assert seen == {True, False}


# ----------------------------------------------------------------------------- libFAUDES
@pytest.mark.parametrize("k", [2, 3, 4, 6, 8, 10])
def test_factory_against_libfaudes(k):
    """M1 feeding k identical M2s: supervisor sizes and nonconflict as libFAUDES finds them."""
    faudes = pytest.importorskip("faudes")
    from refs import from_faudes, to_faudes

    sy = run(FACTORY, k, "symmetric")
    s = system(FACTORY, k)
    G = to_faudes(sync(*s.components))
    events = list(sync(*s.components).events)
    spec = s.specs[0].automaton
    K = to_faudes(spec)
    extra = faudes.EventSet()
    for e in events:
        if e not in spec.events:
            extra.Insert(e)
    faudes.SelfLoop(K, extra)
    sup = faudes.System()
    faudes.SupCon(G, K, sup)
    faudes.Trim(sup)
    fa = from_faudes(sup)
    assert sy.specs[0].size == (fa.n_states, fa.n_transitions)
    ours = supcon(s.components, spec)
    loop = sync(*s.components, ours)
    assert bool(faudes.IsNonblocking(to_faudes(loop))) == sy.nonconflicting
    assert is_nonblocking(coaccessible(loop)) and blocking_witness(loop) is None


# ----------------------------------------------------------------------------- for the runtime
def test_verified_supervisors_for_ten_ugvs():
    from hshc.synthesis import verified_supervisors

    s = system(TEAM, 10)
    specs = [SpecInput(x.name, x.automaton) for x in s.specs]
    sups = verified_supervisors(s.name, s.components, specs, groups=s.groups)
    assert [type(x).__name__ for x in sups] == ["Automaton"] * 5 + ["SymmetricSupervisor"]
    assert [x.name for x in sups] == ["S_A1", "S_A2", "S_A3", "S_B1", "S_B2", "S_B3"]
    b3 = sups[5]
    for e in ["ugv1.receive_mission", "ugv1.start_mission"]:
        assert b3.enabled(e)
        b3.execute(e)
    assert b3.enabled("ugv1.clear_mission")  # the only UGV on the road may clear
    b3.execute("ugv2.start_mission")
    # now another UGV is on the road: whoever clears, it could still finish the mission
    assert not b3.enabled("ugv1.clear_mission") and not b3.enabled("ugv2.clear_mission")
    assert b3.enabled("ugv3.receive_mission")  # uncontrollable: never disabled
    b = system(CONFLICT, 3)
    with pytest.raises(SynthesisError, match="conflict; after uav.arm uav.receive_mission"):
        verified_supervisors(
            b.name, b.components, [SpecInput(x.name, x.automaton) for x in b.specs], groups=b.groups
        )


# ----------------------------------------------------------------------------- a new kind
SENSORS = ROOT / "models" / "sensor_team" / "team.yaml"


def test_a_robot_of_a_new_kind_joins_with_yaml_only():
    """Ground sensors (models/sensor_team): two groups reduced at once, same as explicit."""
    s = load_system(SENSORS, {"n_ugv": 3, "n_sensor": 2})
    specs = [SpecInput(x.name, x.automaton, tuple(x.policies)) for x in s.specs]
    ex = modular(s.name, s.components, specs, method="explicit", reduce=False)
    sy = modular(s.name, s.components, specs, method="symmetric", groups=s.groups)
    assert [g.name for g in sy.groups] == ["ugv", "sensor"]
    assert_same(ex, sy)
    assert sy.nonconflicting and sy.modular_equals_centralized
    assert [r.used for r in sy.specs][-2:] == ["direct", "direct"]
    assert [r.used for r in sy.specs][:6] == [r.used for r in run(TEAM, 3, "explicit").specs]


# ----------------------------------------------------------------------------- command line
def test_cli_method_and_progress(tmp_path):
    import json

    from typer.testing import CliRunner

    from hshc.cli import app

    runner = CliRunner()
    out = tmp_path / "f3"
    r = runner.invoke(
        app,
        [
            "synth",
            str(FACTORY),
            "-p",
            "n_m2=3",
            "--method",
            "symmetric",
            "--progress",
            "--out",
            str(out),
        ],
    )
    assert r.exit_code == 0, r.output
    assert (
        "symmetry: 3 identical instances m2_1..m2_3 -> M2^3 (4 count states for 8 combinations)"
    ) in r.stderr
    assert "nonconflict: Sync(<" in r.stderr
    assert sorted(p.name for p in (out / "orbits").iterdir()) == [
        "S_Buffer.ads",
        "S_Buffer.dot",
        "S_Buffer.gen",
        "S_Buffer.yaml",
    ]
    doc = json.loads((out / "synthesis.json").read_text(encoding="utf-8"))
    assert doc["method"].startswith("symmetry reduction (3 x m2 as M2^3")
    assert {c["check"] for c in doc["checks"]} == {
        "controllable",
        "nonblocking",
        "supervisor controllable and nonblocking",
        "nonconflicting",
        "modular = centralized",
    }
    r = runner.invoke(
        app, ["synth", str(FACTORY), "--method", "symmetric", "--out", str(tmp_path / "f1")]
    )
    assert r.exit_code == 2
    assert "method 'symmetric': no two instances have the same automaton" in r.stderr
    assert "Traceback" not in r.output
    r = runner.invoke(
        app, ["synth", str(FACTORY), "--method", "fast", "--out", str(tmp_path / "f2")]
    )
    assert r.exit_code == 2 and "'fast' is not one of 'auto', 'explicit', 'symmetric'" in r.stderr
