"""The reconstructed models of Ju & Son reproduce every number and finding the paper states.

Paper (Sec. 4.2): G_A has 5 states, 23 transitions, 15 events; G_B has 4 states,
13 transitions, 12 events; initial/marked states; Table ``table_ev`` (labels and
controllability).  Sec. 4.3: six specifications with the named states.  Sec. 4.4
(Algorithm 1): K_A3, K_B1, K_B2 are controllable and nonblocking w.r.t. their local plants
and are used as supervisors; K_A1, K_A2, K_B3 are not controllable and are replaced by
supcon; the six supervisors are nonconflicting and together equal the centralized
supervisor.  Sec. 5: the mission run is possible under supervision.  The same holds for
1 UAV + 4 UGVs.  See docs/paper-models.md for every reconstruction choice.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from hshc.des import (
    condat,
    controllability_counterexample,
    is_controllable,
    is_nonblocking,
    language_equal,
    nonconflicting,
    supcon,
    sync,
    trim,
)
from hshc.model import load_model, load_system

ROOT = Path(__file__).resolve().parents[1]
TEAM = ROOT / "models" / "field_team.yaml"
SPEC_NAMES = ["H_A1", "H_A2", "H_A3", "H_B1", "H_B2", "H_B3"]
DIRECT = {"H_A3", "H_B1", "H_B2"}  # controllable + nonblocking: S = K (Sec. 4.4)
SUPCON = {"H_A1", "H_A2", "H_B3"}  # not controllable: S = supcon

# Table table_ev: label -> (description, controllable as printed in the table).
TABLE_UAV = {
    "α1": ("Arm", True),
    "α3": ("Disarm", True),
    "α5": ("Take off", True),
    "α7": ("Land", True),
    "α9": ("Keep hovering", True),
    "α11": ("Return to home", True),
    "α14": ("Start mission", False),
    "α15": ("Keep mission", True),
    "α18": ("Receive mission", False),
    "α20": ("Finish mission", False),
    "α22": ("Time out", False),
    "α24": ("Detect obstacles", False),
    "α26": ("Detect free space", False),
    "α27": ("Keep avoiding", True),
    "α29": ("Clear mission", False),  # the table says X; we resolve it (parity rule)
}
TABLE_UGV = {
    "β1": ("Start mission", True),
    "β4": ("Detect obstacles", False),
    "β6": ("Detect free space", False),
    "β7": ("Keep avoiding", True),
    "β10": ("Network connected", False),
    "β12": ("Network disconnected", False),
    "β13": ("Keep formation", True),
    "β15": ("Keep mission", True),
    "β18": ("Receive mission", False),
    "β20": ("Finish mission", False),
    "β21": ("Clear mission", True),
    "β23": ("Break formation", True),
}


# ----------------------------------------------------------------------------- helpers
@cache
def team(n_ugv: int = 2):
    return load_system(TEAM, {"n_ugv": n_ugv})


def spec(system, name):
    return next(s.automaton for s in system.specs if s.name == name)


def local_plant(system, H):
    """G_sub,i: the components that share events with the spec (Algorithm 1, step 1)."""
    return [c for c in system.components if set(c.events) & set(H.events)]


@cache
def supervisors(n_ugv: int = 2):
    """The six modular supervisors of Sec. 4.4, as Algorithm 1 chooses them."""
    s = team(n_ugv)
    out = {}
    for sp in s.specs:
        loc = local_plant(s, sp.automaton)
        if is_controllable(loc, sp.automaton) and is_nonblocking(sync(*loc, sp.automaton)):
            out[sp.name] = trim(sync(*loc, sp.automaton, name=f"S_{sp.name}"))
        else:
            out[sp.name] = supcon(loc, sp.automaton, name=f"S_{sp.name}")
    return out


def mission_run(ugvs):
    """The Sec. 5.2.1 run: UAV A1-A2-A3-A4-(A5)-A4-A3, UGVs navigate, avoid, form, finish,
    UAV lands (A2) and the mission is cleared (A1)."""
    a, b = ugvs[0], ugvs[-1]
    run = [
        "uav.arm",
        "uav.receive_mission",
        "uav.take_off",
        "uav.keep_hovering",
        "uav.start_mission",
        "uav.keep_mission",
        "uav.detect_obstacle",
        "uav.keep_avoiding",
        "uav.detect_free",
        "uav.keep_mission",
        "uav.finish_mission",
        "uav.keep_hovering",
    ]
    run += [f"{u}.receive_mission" for u in ugvs] + [f"{u}.start_mission" for u in ugvs]
    run += [f"{u}.keep_mission" for u in ugvs]
    run += [f"{a}.detect_obstacle", f"{a}.keep_avoiding", f"{a}.detect_free", f"{a}.keep_mission"]
    run += [f"{u}.network_connected" for u in ugvs] + [f"{u}.keep_formation" for u in ugvs]
    run += [
        f"{b}.detect_obstacle",
        f"{b}.keep_avoiding",
        f"{b}.detect_free",
        f"{b}.network_connected",
        f"{b}.keep_formation",
    ]
    run += [f"{u}.finish_mission" for u in ugvs] + ["uav.land", "uav.clear_mission"]
    return run


def in_language(A, string, marked=False):
    """Whether ``string`` is in L(A) (or Lm(A))."""
    B = _word(A, string)
    from hshc.des import is_sublanguage

    return is_sublanguage(B, A, marked=marked)


def _word(A, string):
    from hshc.des import Automaton

    states = [str(i) for i in range(len(string) + 1)]
    tr = [(str(i), e, str(i + 1)) for i, e in enumerate(string)]
    ctrl = [e for e, c in zip(A.events, A.controllable, strict=True) if c]
    return Automaton.from_lists("w", states, list(A.events), tr, "0", [states[-1]], ctrl)


# ----------------------------------------------------------------------------- Sec. 4.2
def test_uav_counts_initial_marked():
    G = team().component("uav")
    assert (G.n_states, G.n_transitions, len(G.events)) == (5, 23, 15)
    assert G.state_names == ("A1", "A2", "A3", "A4", "A5")
    assert G.state_names[G.initial] == "A1"
    assert {G.state_names[i] for i in np.flatnonzero(G.marked)} == {"A1", "A3"}


def test_ugv_counts_initial_marked():
    for u in ("ugv1", "ugv2"):
        G = team().component(u)
        assert (G.n_states, G.n_transitions, len(G.events)) == (4, 13, 12)
        assert G.state_names == ("B1", "B2", "B3", "B4")
        assert G.state_names[G.initial] == "B1"
        assert {G.state_names[i] for i in np.flatnonzero(G.marked)} == {"B1", "B4"}


@pytest.mark.parametrize(
    "path,table", [("models/uav.yaml", TABLE_UAV), ("models/ugv.yaml", TABLE_UGV)]
)
def test_events_follow_table_and_parity_rule(path, table):
    m = load_model(ROOT / path)
    labels = {e.label: e for e in m.file.events}
    assert set(labels) == set(table)
    for label, (text, ctrl) in table.items():
        e = labels[label]
        assert e.description.startswith(text), (label, e.description)
        parity = int(re.sub(r"\D", "", label)) % 2 == 1
        assert e.controllable == parity, label  # "odd-numbered events are controllable"
        if label != "α29":
            assert e.controllable == ctrl, label  # agrees with the table everywhere else


def test_alpha29_resolved_as_controllable():
    G = team().component("uav")
    assert "uav.clear_mission" in G.controllable_events  # parity rule / TCT, not the table's X


def test_sec4_given_transitions():
    tu = set(team().component("uav").transitions())
    assert ("A2", "uav.take_off", "A3") in tu  # "if alpha5 occurs in A2 ... to A3"
    assert ("A3", "uav.land", "A2") in tu  # Sec. 5.2.1: land, hovering -> arming
    assert ("A2", "uav.clear_mission", "A1") in tu  # mission cleared -> A1
    assert ("A3", "uav.start_mission", "A4") in tu
    assert ("A4", "uav.finish_mission", "A3") in tu
    tg = set(team().component("ugv1").transitions())
    assert ("B4", "ugv1.detect_obstacle", "B3") in tg  # Sec. 4.2
    assert ("B2", "ugv1.detect_obstacle", "B3") in tg  # Sec. 5.2.2
    assert ("B2", "ugv1.network_connected", "B4") in tg  # formation after connection
    assert ("B3", "ugv1.keep_avoiding", "B3") in tg


def test_plant_is_the_shuffle_of_one_uav_and_n_ugvs():
    for n in (2, 4):
        G = sync(*team(n).components)
        assert G.n_states == 5 * 4**n
        names = [c.name for c in team(n).components]
        assert names == ["uav"] + [f"ugv{i}" for i in range(1, n + 1)]


def test_hybrid_parts():
    h = team().hybrid["uav"]
    g = {k: v.text for k, v in h.guards.items()}
    assert g[("A4", "detect_obstacle")] == "obstacle_distance < D_o"
    assert g[("A5", "detect_free")] == "obstacle_distance > D_o + D_hyst"
    assert ("A2", "receive_mission") in g and ("A4", "finish_mission") in g
    assert ("A2", "time_out") in g and ("A4", "time_out") in g and ("A5", "time_out") in g
    assert h.flows["A1"].controller == "motors_off" and h.flows["A3"].controller == "quadrotor"
    assert h.flows["A5"].terms == ("u_obstacle",)  # the avoidance reflex on detection
    inv = h.invariants["A3"]
    env = h.environment(
        {
            "h": 3.0,
            "vx": 0.0,
            "vy": 0.0,
            "vz": 0.01,
            "ux": 0.0,
            "uy": 0.1,
            "uz": 0.0,
            "obstacle_distance": 5.0,
            "control_active": True,
            "tau": 20.0,
        }
    )
    assert inv.evaluate(env) is True
    assert inv.evaluate({**env, "h": 0.0}) is False
    assert inv.evaluate({**env, "h": 0.0, "tau": 1.0}) is True  # settling after a jump
    assert inv.evaluate({**env, "control_active": False}) is False
    zero = ("h", "vx", "vy", "vz", "ux", "uy", "uz")  # Sec. 4.2: h, R-dot, d-dot = 0
    assert all(v.initial == 0.0 for v in h.variables if v.name in zero)
    b = team().hybrid["ugv1"]
    gb = {k: v.text for k, v in b.guards.items()}
    assert gb[("B2", "detect_obstacle")] == "obstacle_distance < D_o"
    assert gb[("B3", "detect_free")] == "obstacle_distance > D_o + D_hyst"
    assert gb[("B2", "network_connected")] == "network_connected"
    assert b.flows["B1"].controller == "park" and b.flows["B4"].controller == "drive"
    assert b.flows["B4"].terms == ("u_tracking",) and b.flows["B3"].terms == ("u_obstacle",)
    ctl = {e.name: e.control for e in b.file.events if e.control is not None}
    assert ctl["keep_formation"] == ["u_tracking", "u_formation"]  # beta13 is the input
    assert ctl["keep_avoiding"] == ["u_tracking", "u_obstacle"]  # beta7
    envb = b.environment(
        {
            "v": 0.4,
            "ux": 0.2,
            "uy": 0.0,
            "obstacle_distance": 0.5,
            "network_connected": True,
            "drive_ok": True,
        }
    )
    assert b.invariants["B3"].evaluate(envb) is True
    assert b.invariants["B3"].evaluate({**envb, "obstacle_distance": 3.0}) is False
    # B3 claims motion of a working drive only (issue 16: stuck wheels, drive_ok false)
    still = {**envb, "v": 0.0, "ux": 0.0}
    assert b.invariants["B3"].evaluate(still) is False
    assert b.invariants["B3"].evaluate({**still, "drive_ok": False}) is True


# ----------------------------------------------------------------------------- Sec. 4.3
def test_six_specs_with_policies_and_state_names():
    s = team()
    assert [sp.name for sp in s.specs] == SPEC_NAMES
    pol = {sp.name: set(sp.policies) for sp in s.specs}
    assert pol["H_A1"] == {"POL1", "POL2", "POL7"}
    assert pol["H_A2"] == {"POL8"} and pol["H_B2"] == {"POL8"}
    assert {"POL9", "POL10", "POL3"} <= pol["H_A3"]
    assert pol["H_B1"] == {"POL3", "POL4", "POL5", "POL6", "POL7"}
    assert pol["H_B3"] == {"POL9", "POL10"}
    assert set().union(*pol.values()) == {f"POL{i}" for i in range(1, 11)}
    assert set(s.policies) == {f"POL{i}" for i in range(1, 11)}
    names = {sp.name: sp.automaton.state_names for sp in s.specs}
    assert names["H_A1"] == ("t1", "t2", "t3", "t4")
    assert names["H_A2"] == ("o1", "o2", "o3")
    assert names["H_B2"] == ("v1", "v2", "v3")
    assert names["H_B3"] == ("s1", "s2", "s3", "s4")


def test_avoidance_specs_follow_the_text():
    s = team()
    for name, (x1, x2, x3), (det, keep, free) in [
        (
            "H_A2",
            ("o1", "o2", "o3"),
            ("uav.detect_obstacle", "uav.keep_avoiding", "uav.detect_free"),
        ),
        (
            "H_B2",
            ("v1", "v2", "v3"),
            ("ugv1.detect_obstacle", "ugv1.keep_avoiding", "ugv1.detect_free"),
        ),
    ]:
        t = set(spec(s, name).transitions())
        assert (x1, det, x2) in t and (x2, keep, x3) in t and (x3, det, x2) in t
        assert (x3, free, x1) in t


def test_h_b3_transitions_of_sec_4_3_for_every_ugv():
    for n in (2, 4):
        t = set(spec(team(n), "H_B3").transitions())
        for i in range(1, n + 1):
            u = f"ugv{i}"
            assert ("s1", f"{u}.start_mission", "s2") in t
            assert ("s2", f"{u}.keep_mission", "s2") in t
            assert ("s2", f"{u}.finish_mission", "s4") in t
            assert ("s2", f"{u}.clear_mission", "s3") in t
            assert ("s3", f"{u}.receive_mission", "s1") in t
            assert ("s4", f"{u}.receive_mission", "s1") in t


# ----------------------------------------------------------------------------- Sec. 4.4
@pytest.mark.parametrize("n", [2, 4])
def test_local_plants(n):
    s = team(n)
    ugvs = [f"ugv{i}" for i in range(1, n + 1)]
    expect = {
        "H_A1": ["uav"],
        "H_A2": ["uav"],
        "H_A3": ["uav", *ugvs],
        "H_B1": ["uav", *ugvs],
        "H_B2": ugvs,
        "H_B3": ugvs,
    }
    for sp in s.specs:
        assert [c.name for c in local_plant(s, sp.automaton)] == expect[sp.name]


@pytest.mark.parametrize("n", [2, 4])
def test_controllability_and_nonblocking_findings(n):
    s = team(n)
    for sp in s.specs:
        loc = local_plant(s, sp.automaton)
        ctrl = is_controllable(loc, sp.automaton)
        assert ctrl == (sp.name in DIRECT), sp.name
        if sp.name in DIRECT:
            assert is_nonblocking(sync(*loc, sp.automaton)), sp.name


def test_shortest_witnesses():
    s = team()
    got = {}
    for name in SUPCON:
        H = spec(s, name)
        cex = controllability_counterexample(local_plant(s, H), H)
        got[name] = cex
        unc = set(team().component("uav").uncontrollable_events).union(
            *[c.uncontrollable_events for c in s.components]
        )
        assert cex.event in unc
    assert list(got["H_A1"].string) == ["uav.arm", "uav.take_off", "uav.keep_mission"]
    assert list(got["H_A2"].string)[-1] == "uav.return_home" and len(got["H_A2"].string) == 5
    assert got["H_A2"].event == "uav.start_mission"
    assert len(got["H_B3"].string) == 5 and got["H_B3"].event.endswith(".finish_mission")
    assert got["H_B3"].string[-1].endswith(".clear_mission")


def test_supervisor_sizes_n2():
    S = supervisors(2)
    sizes = {k: (v.n_states, v.n_transitions) for k, v in S.items()}
    assert sizes == {
        "H_A1": (5, 21),
        "H_A2": (6, 26),
        "H_A3": (192, 2064),
        "H_B1": (125, 1267),
        "H_B2": (29, 172),
        "H_B3": (30, 160),
    }


def test_supcon_disables_only_what_it_must():
    s = team()
    uav = s.component("uav")
    S1 = supervisors()["H_A1"]
    dis1 = {k: v for k, v in condat([uav], S1).items() if v}
    assert dis1 == {
        "(A3,t2)": frozenset({"uav.keep_mission"}),
        "(A4,t3)": frozenset({"uav.keep_hovering"}),
    }
    S2 = supervisors()["H_A2"]
    dis2 = {k: v for k, v in condat([uav], S2).items() if v}
    assert dis2 == {
        "(A5,o2)": frozenset({"uav.return_home"}),
        "(A5,o3)": frozenset({"uav.return_home"}),
    }
    # S_B3: a UGV may clear the mission only when the other UGV is not on the road.
    S3 = supervisors()["H_B3"]
    assert in_language(S3, ["ugv1.receive_mission", "ugv1.start_mission", "ugv1.clear_mission"])
    assert not in_language(
        S3,
        ["ugv1.receive_mission", "ugv1.start_mission", "ugv2.start_mission", "ugv1.clear_mission"],
    )


@pytest.mark.parametrize("n", [2, 4])
def test_supervisors_nonempty_and_sensible(n):
    S = supervisors(n)
    for name, sup in S.items():
        assert not sup.is_empty, name
    uav_run = [
        "uav.arm",
        "uav.receive_mission",
        "uav.take_off",
        "uav.start_mission",
        "uav.keep_mission",
        "uav.detect_obstacle",
        "uav.keep_avoiding",
        "uav.detect_free",
        "uav.return_home",
        "uav.land",
        "uav.disarm",
    ]
    for name in ("H_A1", "H_A2"):
        assert in_language(S[name], uav_run, marked=True), name
    ugv_run = [
        "ugv1.receive_mission",
        "ugv1.start_mission",
        "ugv1.keep_mission",
        "ugv1.detect_obstacle",
        "ugv1.keep_avoiding",
        "ugv1.detect_free",
        "ugv1.network_connected",
        "ugv1.keep_formation",
        "ugv1.finish_mission",
    ]
    assert in_language(S["H_B3"], ugv_run, marked=True)
    assert in_language(S["H_B2"], ugv_run, marked=True)


@pytest.mark.parametrize("n", [2, 4])
def test_modular_supervisors_nonconflicting_and_equal_to_centralized(n):
    s = team(n)
    S = supervisors(n)
    assert nonconflicting(*s.components, *S.values())
    central = supcon(s.components, [sp.automaton for sp in s.specs])
    modular = sync(*s.components, *S.values())
    assert language_equal(modular, central)  # closed and marked languages
    assert not central.is_empty
    if n == 2:
        assert (central.n_states, central.n_transitions) == (678, 5482)


@pytest.mark.parametrize("n", [2, 4])
def test_sec5_mission_run_under_supervision(n):
    s = team(n)
    modular = sync(*s.components, *supervisors(n).values())
    run = mission_run([f"ugv{i}" for i in range(1, n + 1)])
    assert in_language(modular, run, marked=True)
    uav_modes = []
    G = s.component("uav")
    table = {(a, e): b for a, e, b in G.transitions()}
    state = G.state_names[G.initial]
    for e in run:
        if e.startswith("uav."):
            state = table[(state, e)]
            if not uav_modes or uav_modes[-1] != state:
                uav_modes.append(state)
    assert uav_modes[:4] == ["A2", "A3", "A4", "A5"] and uav_modes[-3:] == ["A3", "A2", "A1"]


def test_uav_cannot_land_before_the_ugvs_complete():
    modular = sync(*team().components, *supervisors().values())
    early = [
        "uav.arm",
        "uav.receive_mission",
        "uav.take_off",
        "uav.start_mission",
        "uav.finish_mission",
        "ugv1.receive_mission",
        "ugv1.start_mission",
        "uav.land",
    ]
    assert not in_language(modular, early)
    assert in_language(modular, early[:-1])


def test_ugvs_start_only_after_the_uav_mapped():
    modular = sync(*team().components, *supervisors().values())
    assert not in_language(modular, ["ugv1.receive_mission", "ugv1.start_mission"])


def test_findings_hold_with_alpha29_uncontrollable():
    """The table's reading of alpha29 (X) gives the same findings (robustness of the choice)."""
    s = team()

    def flip(A):
        if "uav.clear_mission" not in A.events:
            return A
        pairs = zip(A.events, A.controllable, strict=True)
        mask = np.array([c and e != "uav.clear_mission" for e, c in pairs])
        return A.replace(controllable=mask)

    plant = [flip(c) for c in s.components]
    specs = {sp.name: flip(sp.automaton) for sp in s.specs}
    sups = []
    for name, H in specs.items():
        loc = [c for c in plant if set(c.events) & set(H.events)]
        ok = is_controllable(loc, H)
        assert ok == (name in DIRECT), name
        sups.append(trim(sync(*loc, H)) if ok else supcon(loc, H))
    assert nonconflicting(*plant, *sups)
    assert language_equal(sync(*plant, *sups), supcon(plant, list(specs.values())))


def _without(A, drop):
    from hshc.des import Automaton

    tr = [t for t in A.transitions() if t not in drop]
    return Automaton.from_lists(
        A.name,
        list(A.state_names),
        list(A.events),
        tr,
        A.state_names[A.initial],
        [A.state_names[i] for i in np.flatnonzero(A.marked)],
        list(A.controllable_events),
    )


def test_the_reasons_of_the_uncontrollable_findings():
    """Each 'not controllable' finding has the cause docs/paper-models.md names: remove
    that cause and the spec becomes controllable (so these checks can fail)."""
    s = team()
    uav = s.component("uav")
    # K_A1: the pause/resume pair (alpha9 A4->A3, alpha15 A3->A4) bypasses start/finish.
    g1 = _without(uav, {("A3", "uav.keep_mission", "A4"), ("A4", "uav.keep_hovering", "A3")})
    assert not is_controllable([uav], spec(s, "H_A1"))
    assert is_controllable([g1], spec(s, "H_A1"))
    # K_A2: return to home (alpha11) leaves Avoiding without free space.
    g2 = _without(uav, {("A5", "uav.return_home", "A3")})
    assert not is_controllable([uav], spec(s, "H_A2"))
    assert is_controllable([g2], spec(s, "H_A2"))
    # K_B3: clearing while another UGV can still finish -- needs a second UGV.
    s1 = team(1)
    assert is_controllable([s1.component("ugv1")], spec(s1, "H_B3"))
    assert not is_controllable([s.component("ugv1"), s.component("ugv2")], spec(s, "H_B3"))


faudes = pytest.importorskip("faudes")


def _to_faudes(A):
    g = faudes.System()
    for e, c in zip(A.events, A.controllable, strict=True):
        g.InsEvent(e)
        if c:
            g.SetControllable(e)
    idx = [g.InsState(f"q{i}") for i in range(A.n_states)]
    g.SetInitState(idx[A.initial])
    for i in np.flatnonzero(A.marked):
        g.SetMarkedState(idx[int(i)])
    names = {n: i for i, n in enumerate(A.state_names)} if A.state_names else None
    for a, e, b in A.transitions():
        ia = names[a] if names else int(a)
        ib = names[b] if names else int(b)
        g.SetTransition(idx[ia], g.EventIndex(e), idx[ib])
    return g


def test_libfaudes_agrees_n2():
    s = team()
    for sp in s.specs:
        loc = local_plant(s, sp.automaton)
        G = sync(*loc)
        fG = _to_faudes(G)
        fH = faudes.Generator()
        fH.Assign(_to_faudes(sp.automaton))
        faudes.InvProject(fH, fG.Alphabet())
        fK = faudes.Generator()
        faudes.Parallel(fG, fH, fK)
        assert faudes.IsControllable(fG, fK) == (sp.name in DIRECT), sp.name
        fS = faudes.Generator()
        faudes.SupCon(fG, fH, fS)
        S = supervisors()[sp.name]
        assert (fS.Size(), fS.TransRelSize()) == (S.n_states, S.n_transitions), sp.name


def test_tct_agrees_n2(tmp_path, monkeypatch):
    """TCT (pitct) derives controllability from the parity of the event code, as the
    authors' tool did: alpha_k -> k, beta_k of ugv i -> 100 i + k.  Same verdicts, sizes,
    nonconflict and modular = centralized (isomorphic after minstate)."""
    pitct = pytest.importorskip("pitct")
    monkeypatch.chdir(tmp_path)
    pitct.init("tct", overwrite=True)
    s = team()
    labels = {
        inst: {e.name: int(e.label[1:]) for e in s.models[inst].file.events} for inst in s.instances
    }

    def code(ev):
        inst, name = ev.split(".")
        return labels[inst][name] + (0 if inst == "uav" else 100 * int(inst[3:]))

    def create(name, A):
        order = [A.initial] + [i for i in range(A.n_states) if i != A.initial]  # TCT: init 0
        num = {A.state_names[q]: j for j, q in enumerate(order)}
        tr = [(num[a], code(e), num[b]) for a, e, b in A.transitions()]
        marked = [num[A.state_names[int(i)]] for i in np.flatnonzero(A.marked)]
        pitct.create(name, A.n_states, tr, marked)
        return name

    for c in s.components:
        ctrl = set(c.controllable_events)
        assert all((code(e) % 2 == 1) == (e in ctrl) for e in c.events)  # TCT's parity rule
        create(c.name.upper(), c)
    plant = [c.name.upper() for c in s.components]
    every = {code(e) for c in s.components for e in c.events}
    full = []
    for sp in s.specs:
        H, k = sp.automaton, sp.name[2:]
        loc = [c.name.upper() for c in local_plant(s, H)]
        pitct.sync("G" + k, *(loc if len(loc) > 1 else loc * 2))
        create("R" + k, H)
        local = {code(e) for c in local_plant(s, H) for e in c.events}
        pitct.selfloop("K" + k, "R" + k, sorted(local - {code(e) for e in H.events}))
        assert pitct.is_controllable("G" + k, "K" + k) == (sp.name in DIRECT), sp.name
        pitct.supcon("S" + k, "G" + k, "K" + k)
        sup = supervisors()[sp.name]
        assert (pitct.statenum("S" + k), pitct.transnum("S" + k)) == (
            sup.n_states,
            sup.n_transitions,
        ), sp.name
        pitct.selfloop("F" + k, "S" + k, sorted(every - local))
        pitct.selfloop("A" + k, "R" + k, sorted(every - {code(e) for e in H.events}))
        full.append(k)
    pitct.sync("PLANT", *plant)
    pitct.meet("MOD", "PLANT", *["F" + k for k in full])
    assert pitct.is_nonblocking("MOD")
    pitct.meet("KALL", *["A" + k for k in full])
    pitct.supcon("SC", "PLANT", "KALL")
    assert (pitct.statenum("SC"), pitct.transnum("SC")) == (678, 5482)
    pitct.minstate("SCM", "SC")
    pitct.minstate("MODM", "MOD")
    assert pitct.isomorph("SCM", "MODM")


def test_return_home_in_flight_but_not_while_avoiding():
    modular = sync(*team().components, *supervisors().values())
    fly = ["uav.arm", "uav.receive_mission", "uav.take_off", "uav.start_mission"]
    assert in_language(modular, [*fly, "uav.return_home"])
    assert in_language(modular, [*fly, "uav.detect_obstacle", "uav.keep_avoiding"])
    assert not in_language(modular, [*fly, "uav.detect_obstacle", "uav.return_home"])
    assert in_language(modular, [*fly, "uav.detect_obstacle", "uav.detect_free", "uav.return_home"])
