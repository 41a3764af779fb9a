"""The connectivity graph C, the per-robot maps relayed over it, and what they change in
a run: scenarios/radio.yaml (the UGVs leave and re-enter the radio range) and the mast."""

from __future__ import annotations

import math
import os
from pathlib import Path
from types import SimpleNamespace

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.control import OccupancyGrid
from hshc.model import ModelError
from hshc.sim.scenario import load_scenario
from hshc.sim.world.network import CommGraph, RobotMaps, footprint_cells

ROOT = Path(__file__).resolve().parents[1]
DT = 0.02


def _comm(rng=5.0, loss=0.0, timeout=0.1, latency=0.0, formation=1.5):
    return SimpleNamespace(
        range=rng,
        formation_range=formation,
        packet_loss=loss,
        link_timeout=timeout,
        latency=latency,
    )


# ------------------------------------------------------------------ the graph alone
coords = st.floats(-10.0, 10.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(coords, coords, st.floats(0.0, 3.0)), min_size=2, max_size=6),
    st.lists(st.booleans(), min_size=6, max_size=6),
)
def test_graph_is_the_range_graph_and_connected_follows_its_definition(pos, down):
    names = ["uav", *(f"g{k}" for k in range(1, len(pos)))]
    down = down[: len(pos)]
    g = CommGraph(names, "uav", _comm(), DT, 0)
    g.update(0.0, pos, down)
    ref = nx.Graph()
    ref.add_nodes_from(names)
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            if not down[i] and not down[j] and math.dist(pos[i], pos[j]) <= 5.0:
                ref.add_edge(names[i], names[j])
    assert nx.utils.graphs_equal(g.graph, ref)
    assert g.components == sorted(sorted(c) for c in nx.connected_components(ref))
    for k, n in enumerate(names[1:], start=1):
        formation = any(
            math.dist(pos[k][:2], pos[j][:2]) <= 1.5
            for j in range(1, len(pos))
            if names[j] in ref.adj[n]
        )
        want = nx.has_path(ref, n, "uav") and (len(pos) == 2 or formation)
        assert g.connected(n) == want
        assert g.neighbours(n) == set(ref.adj[n])
    assert g.connected("uav") == (len(nx.node_connected_component(ref, "uav")) > 1)


def test_packet_loss_is_seeded_and_a_link_drops_only_after_the_timeout():
    pos = [(0, 0, 3), (3, 0, 0), (3.9, 0, 0)]

    def changes(seed, loss, timeout):
        g = CommGraph(["uav", "a", "b"], "uav", _comm(loss=loss, timeout=timeout), DT, seed)
        for k in range(2000):
            g.update(k * DT, pos, [False] * 3)
        return g.log

    assert changes(3, 0.3, 0.02) == changes(3, 0.3, 0.02)
    assert changes(3, 0.3, 0.02) != changes(4, 0.3, 0.02)
    assert len(changes(3, 0.3, 0.02)) > 100  # a lost packet drops the link at once
    assert len(changes(3, 0.3, 0.2)) == 1  # ten lost packets in a row: never in 2000 ticks
    assert len(changes(3, 0.0, 0.02)) == 1


def test_latency_delays_what_the_robots_perceive():
    g = CommGraph(["uav", "a"], "uav", _comm(latency=0.1), DT, 0)
    seen = []
    for k in range(20):
        far = k >= 5
        g.update(k * DT, [(0, 0, 3), (9.0 if far else 1.0, 0, 0)], [False, False])
        seen.append(g.connected("a"))
    # nothing arrives for 5 ticks, then the graph of 5 ticks earlier
    assert seen == [False] * 5 + [True] * 5 + [False] * 10


def test_the_map_is_relayed_multi_hop_and_only_over_live_links():
    grid = OccupancyGrid.empty((0.0, 0.0, 10.0, 10.0), 0.1)
    g = CommGraph(["uav", "a", "b"], "uav", _comm(rng=4.0), DT, 0)
    maps = RobotMaps(g.names, grid)
    maps.mark("uav", np.array([[5.05, 5.05]]))
    g.update(0.0, [(0, 0, 3), (2, 0, 0), (8, 0, 0)], [False] * 3)  # b out of range
    maps.relay(g.components)
    assert maps.layer("a").sum() == 1 and maps.layer("b").sum() == 0
    before = maps.union(["a", "b"])
    g.update(DT, [(0, 0, 3), (2, 0, 0), (5, 0, 0)], [False] * 3)  # b hears a, not the UAV
    assert "uav" not in g.neighbours("b") and "a" in g.neighbours("b")
    maps.relay(g.components)
    assert maps.layer("b").sum() == 1
    maps.mark("b", np.array([[1.0, 1.0]]))  # b's own lidar; back to everyone
    maps.relay(g.components)
    assert maps.layer("uav").sum() == 2
    after = maps.union(["a", "b"])
    assert after is not before and maps.union(["a", "b"]) is after
    g.update(2 * DT, [(0, 0, 3), (2, 0, 0), (5, 0, 0)], [False, True, False])  # a's radio dies
    maps.mark("uav", np.array([[9.0, 9.0]]))
    maps.relay(g.components)
    assert maps.layer("b").sum() == 2 and maps.layer("uav").sum() == 3


def test_footprint_cells_are_the_cells_a_cube_covers():
    grid = OccupancyGrid.empty((0.0, 0.0, 4.0, 4.0), 0.1)
    cells = footprint_cells(
        grid, np.array([[1.05, 1.05, 0.0], [3.0, 3.0, math.pi / 4]]), np.array([0.6, 0.4])
    )
    square = {(i, j) for i in range(7, 14) for j in range(7, 14)}  # [0.75, 1.35]: 7 x 7
    got = {tuple(c) for c in cells.tolist()}
    assert square <= got and len(got - square) > 16  # the rotated one covers 0.16 m^2


def test_a_bad_radio_parameter_is_a_located_error(tmp_path):
    text = (
        (ROOT / "scenarios" / "radio.yaml")
        .read_text()
        .replace(
            "system: ../models/field_team.yaml", f"system: {ROOT / 'models' / 'field_team.yaml'}"
        )
        .replace("packet_loss: 0.05", "packet_loss: 1.5")
    )
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    row = next(i for i, x in enumerate(text.splitlines()) if x.startswith("comm:")) + 1
    errs = [str(d).replace(os.path.normpath(str(p)), "bad.yaml") for d in e.value.diagnostics]
    assert len(errs) == 1 and errs[0].startswith(f"bad.yaml:{row}:")
    assert "comm.packet_loss" in errs[0] and "1" in errs[0]
    p.write_text(
        text.replace("packet_loss: 1.5", "packet_loss: 0.1") + "sensors: {fan_rate_hz: 30.0}\n"
    )
    with pytest.raises(ModelError) as e:
        load_scenario(p)
    last = len(p.read_text().splitlines())
    assert [str(d).replace(os.path.normpath(str(p)), "bad.yaml") for d in e.value.diagnostics] == [
        f"bad.yaml:{last}:24: fan_rate_hz 30 must divide control_hz 50"
    ]


def test_radio_faults_cut_the_robots_links_in_the_graph():
    pytest.importorskip("pybullet", reason="the sim extra is not installed")
    from hshc.sim.loop.tick import radio_down
    from hshc.sim.world.faults import FaultDecl, FaultPlan

    plan = FaultPlan(
        [
            FaultDecl(kind="partition", robot="ugv2", at=2.0, duration=1.0),
            FaultDecl(kind="link_loss", robot="uav", at=5.0, duration=1.0),
        ],
        ["uav", "ugv1", "ugv2"],
        0,
        10.0,
    )
    g = CommGraph(["uav", "ugv1", "ugv2"], "uav", _comm(rng=12.0), DT, 0)
    pos = [(0, 0, 3), (1, 0, 0), (2, 0, 0)]
    seen = {}
    for t in (1.0, 2.5, 5.5):
        g.update(t, pos, radio_down(t, plan, ["uav", "ugv1", "ugv2"]))
        seen[t] = (g.components, [g.connected(n) for n in g.names])
    assert seen[1.0] == ([["uav", "ugv1", "ugv2"]], [True, True, True])
    # ugv2 partitioned: isolated, and ugv1 has lost its only formation neighbour
    assert seen[2.5] == ([["uav", "ugv1"], ["ugv2"]], [True, False, False])
    # the UAV's radio is dead: the UGVs still hear each other, but not the UAV
    assert seen[5.5] == ([["uav"], ["ugv1", "ugv2"]], [False, False, False])


# ------------------------------------------------------------------ in a run
pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.sim.runner import simulate  # noqa: E402


@pytest.fixture(scope="module")
def radio():
    return simulate(load_scenario(ROOT / "scenarios" / "radio.yaml"))


def _steps(res, robot):
    """(time, mode before, event, mode after) of the robot's events."""
    mode, out = res.initial_modes[robot], []
    for t, r, s, e in res.trace:
        if r == robot:
            out.append((t, mode, e, s))
            mode = s
    return out


@pytest.mark.parametrize("robot", ["ugv1", "ugv2"])
def test_leaving_the_radio_range_breaks_the_formation_and_coming_back_restores_it(radio, robot):
    s = radio.summary
    assert s["mission_complete"] and s["collisions"] == 0
    assert s["spec_violations"] == s["monitor_violations"] == s["invariant_violations"] == 0
    steps = _steps(radio, robot)
    lost = next(k for k, x in enumerate(steps) if x[1:] == ("B4", "network_disconnected", "B2"))
    # disconnected, the UGV meets the cube: B2 -> B3 (Sec. 5.2.2), then navigates again
    seen = [x[1:] for x in steps[lost + 1 :]]
    back = seen.index(("B2", "network_connected", "B4"))
    assert ("B2", "detect_obstacle", "B3") in seen[:back]
    assert ("B3", "detect_free", "B2") in seen[:back]
    assert all(e != "keep_formation" for _m, e, _s in seen[:back])
    assert seen[back + 1][1] == "keep_formation"  # the formation re-forms on beta10
    # out of range indeed: at beta12 the UGVs are in a component without the UAV
    t_lost = steps[lost][0]
    edges = [e for t, e in radio.comm_log if t <= t_lost][-1]
    g = nx.Graph(list(edges))
    g.add_nodes_from(radio.robots)
    assert not nx.has_path(g, robot, "uav")
    assert s["network"]["events"][robot]["network_disconnected"] >= 1
    assert s["network"]["max_components"] == 2


def test_radio_run_is_deterministic_with_packet_loss_and_latency(radio):
    assert radio.summary["network"]["packet_loss"] > 0 and radio.summary["network"]["latency_s"]
    again = simulate(load_scenario(ROOT / "scenarios" / "radio.yaml"), max_time=60.0)
    assert again.trace == [x for x in radio.trace if x[0] < 60.0 - 1e-9]
    assert again.comm_log == [x for x in radio.comm_log if x[0] < 60.0 - 1e-9]


def test_the_uav_meets_the_mast_in_flight():
    res = simulate(load_scenario(ROOT / "scenarios" / "mast.yaml"), max_time=20.0)
    seq = [x[1:] for x in _steps(res, "uav")]
    k = seq.index(("A4", "detect_obstacle", "A5"))
    after = seq[k + 1 :]
    assert ("A5", "keep_avoiding", "A5") in after
    assert ("A5", "detect_free", "A4") in after


def test_map_and_comm_plots_draw_the_run_and_are_deterministic(radio):
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    from hshc.sim.outputs.files import PLOTS, _png, plot_comm, plot_map

    assert {"map.png", "comm.png"} <= set(PLOTS)
    fig = plot_map(radio)
    img = fig.axes[0].get_images()[0].get_array()
    assert np.array_equal(np.asarray(img).T > 0.5, radio.map_occupied)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "cube (true footprint)" in labels and "tree trunk (true)" in labels
    plt.close(fig)
    fig = plot_comm(radio)
    top, bottom = fig.axes
    assert len(top.collections) == 3  # one bar series per pair of the three robots
    steps = bottom.lines[0].get_ydata()
    assert max(steps) == 2 and min(steps) == 1
    marks = bottom.lines[1:]
    fired = sum(1 for _t, r, _s, e in radio.trace if e in radio.network_events[r])
    assert len(marks) == fired >= 4
    plt.close(fig)
    assert _png(plot_comm(radio)) == _png(plot_comm(radio))
    assert _png(plot_map(radio)) == _png(plot_map(radio))


def test_comm_rows_are_pairs_for_small_teams_and_paths_to_the_uav_for_large_ones():
    from hshc.sim.outputs.files import _link_intervals

    def fake(n):
        robots = ["uav", *(f"g{k}" for k in range(1, n))]
        kinds = {"uav": "uav", **{r: "ugv" for r in robots[1:]}}
        chain = tuple((robots[k], robots[k + 1]) for k in range(n - 1))  # a relay chain
        cut = chain[1:]  # the UAV's link lost at t = 4
        return SimpleNamespace(
            robots=robots, kinds=kinds, comm_log=[(0.0, chain), (2.0, chain), (4.0, cut)]
        )

    small = _link_intervals(fake(3), 10.0)
    assert small == {"uav-g1": [(0.0, 4.0)], "uav-g2": [], "g1-g2": [(0.0, 10.0)]}
    large = _link_intervals(fake(7), 10.0)  # 21 pairs: one row per robot
    assert list(large) == [f"g{k} reaches uav" for k in range(1, 7)]
    assert all(spans == [(0.0, 4.0)] for spans in large.values())  # multi-hop, then cut


def test_vectorised_links_equal_the_loop():
    """The numpy pass over many pairs gives the loop's links, silences and draws."""
    c = SimpleNamespace(
        range=6.0, formation_range=1.5, packet_loss=0.3, link_timeout=0.06, latency=0.0
    )
    names = ["uav", *(f"u{k}" for k in range(11))]
    fast, slow = (CommGraph(names, "uav", c, 0.02, 4) for _ in range(2))
    assert fast._vector
    slow._vector = False
    rng = np.random.default_rng(2)
    pos = rng.uniform(0, 10, (len(names), 3))
    for _ in range(300):
        pos += rng.normal(0, 0.3, pos.shape)
        down = list(rng.random(len(names)) < 0.1)
        p = [tuple(x) for x in pos]
        assert fast._links(p, down) == slow._links(p, down)
    assert fast._silent.tolist() == slow._silent_list
