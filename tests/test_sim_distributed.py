"""Distributed execution of localized supervisors (issue 27 item 4, ``--supervisors local``).

The bank's message semantics on a two-machine toy (fast), then runs: with perfect links
case 1's trace is the centralized one byte for byte; on the radio scenario with 0.3 s of
latency the monitors count no violation, and the test says why; runs are deterministic
and the message counts add up.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hshc.des import Automaton, localize
from hshc.sim.loop.distributed import DistributedBank

ROOT = Path(__file__).resolve().parents[1]


class _Net:
    """A stand-in for the CommGraph: fixed components."""

    def __init__(self, *comps: list[str]):
        self.comps = [sorted(c) for c in comps]

    def component(self, name: str) -> list[str]:
        return next(c for c in self.comps if name in c)


def _toy(delay: int, loss: float = 0.0, seed: int = 0, hears=None) -> DistributedBank:
    """Two machines that must not work at once (hshc.des.localize's example)."""
    M1 = Automaton.from_lists(
        "M1", ["i", "w"], ["a1", "b1"], [("i", "a1", "w"), ("w", "b1", "i")], "i", ["i"], ["a1"]
    )
    M2 = Automaton.from_lists(
        "M2", ["i", "w"], ["a2", "b2"], [("i", "a2", "w"), ("w", "b2", "i")], "i", ["i"], ["a2"]
    )
    S = Automaton.from_lists(
        "S",
        ["0", "1", "2"],
        ["a1", "b1", "a2", "b2"],
        [("0", "a1", "1"), ("1", "b1", "0"), ("0", "a2", "2"), ("2", "b2", "0")],
        "0",
        ["0"],
        ["a1", "a2"],
    )
    loc = localize([M1, M2], S, {"m1": ["a1", "b1"], "m2": ["a2", "b2"]})
    owner = {"a1": "m1", "b1": "m1", "a2": "m2", "b2": "m2"}
    ctl = {a: [c.automaton] for a, c in loc.items()}
    return DistributedBank([S], ctl, owner, {}, delay, loss, seed, hears)


def test_a_message_arrives_after_the_latency_and_until_then_the_receiver_is_stale():
    bank, net = _toy(delay=2), _Net(["m1", "m2"])
    bank.deliver(0, 0.0, net)
    assert bank.enabled("a1") and bank.enabled("a2")
    bank.execute("a1")  # m1 starts; m2 must hear it
    assert not bank.marked() and bank.enabled("a2")  # stale for 2 ticks: a race window
    bank.deliver(1, 0.02, net)
    assert bank.enabled("a2")
    bank.deliver(2, 0.04, net)
    assert not bank.enabled("a2") and bank.marked() is False  # m1 is working
    [m] = bank.log
    assert (m.sender, m.receiver, m.event, m.sent, m.delivered, m.attempts) == (
        "m1",
        "m2",
        "a1",
        0.0,
        0.04,
        1,
    )


def test_a_message_waits_for_a_path_and_messages_keep_their_order():
    bank = _toy(delay=0)
    apart = _Net(["m1"], ["m2"])
    bank.deliver(0, 0.0, apart)
    bank.execute("a1")
    bank.execute("b1")
    assert [m.delivered for m in bank.log] == [None, None] and len(bank.pending) == 2
    assert bank.summary()["messages"]["m1"]["undelivered"] == 2
    bank.deliver(1, 0.02, _Net(["m1", "m2"]))
    assert [m.delivered for m in bank.log] == [0.02, 0.02]
    assert bank.enabled("a2") and bank.marked()  # a1 then b1: m2's controller is back at 0
    assert not any(m.rejected for m in bank.log)


def test_a_direct_link_delivers_in_the_tick_whatever_the_radio_and_extra_hearers_get_it():
    # m2 hears a1 over a wire; m1 hears a2 and b2 over the radio and, declared, also b2
    hears = {"m2": {"a1": "direct", "b1": "direct"}, "m1": {"a2": "radio", "b2": "radio"}}
    bank = _toy(delay=5, loss=0.9, seed=1, hears=hears)
    apart = _Net(["m1"], ["m2"])
    bank.deliver(0, 0.0, apart)
    bank.execute("a1")
    [m] = bank.log
    assert m.delivered == 0.0 and m.attempts == 1 and not bank.pending
    assert not bank.enabled("a2")  # m2 knows at once that m1 works
    bank.execute("b1")
    assert bank.enabled("a2") and bank.marked()
    bank.execute("a2")  # over the radio, apart: waits
    assert [x.event for x in bank.pending] == ["a2"] and bank.enabled("a1")
    # without the declaration m2 hears a1 over the radio: not delivered while apart
    plain = _toy(delay=5)
    plain.deliver(0, 0.0, apart)
    plain.execute("a1")
    assert plain.pending and plain.enabled("a2")


def test_a_lost_message_is_resent_on_the_next_tick_until_it_arrives():
    bank, net = _toy(delay=0, loss=0.6, seed=3), _Net(["m1", "m2"])
    t = 0
    bank.deliver(t, 0.0, net)
    for _ in range(6):
        bank.execute("a1")
        bank.execute("b1")
        while bank.pending:
            t += 1
            bank.deliver(t, t * 0.02, net)
    total = bank.summary()["messages_total"]
    assert total["sent"] == total["received"] == 12 and total["undelivered"] == 0
    assert total["lost"] == total["resent"] == sum(m.attempts - 1 for m in bank.log) > 0
    assert bank.marked()


def test_the_cli_refuses_local_with_a_folder_only_option(tmp_path):
    from hshc.cli import app

    case = str(ROOT / "scenarios" / "case1.yaml")
    for extra in (["--reduced"], ["--supervision", "off"], ["--bus", "zenoh"]):
        r = CliRunner().invoke(
            app,
            ["simulate", case, "-o", str(tmp_path / "x"), "--no-plots", "--supervisors", "local"]
            + extra,
        )
        assert r.exit_code == 2, r.output
        assert "--supervisors local" in r.output or "localizes" in r.output


# ------------------------------------------------------------------ in a run
pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.sim.outputs.files import messages_csv, trace_csv  # noqa: E402
from hshc.sim.runner import simulate  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402


def _comm(scn, **kw):
    f = scn.file
    return dataclasses.replace(
        scn, file=f.model_copy(update={"comm": f.comm.model_copy(update=kw)})
    )


def test_with_perfect_links_the_trace_is_the_centralized_one_byte_for_byte(tmp_path):
    from hshc.cli import app

    case = str(ROOT / "scenarios" / "case1.yaml")  # range 12 m, no loss, no latency
    out = {}
    for name, extra in (("central", []), ("local", ["--supervisors", "local"])):
        out[name] = tmp_path / name
        args = ["simulate", case, "-o", str(out[name]), "--no-plots", "--max-time", "60"]
        r = CliRunner().invoke(app, args + extra)
        assert r.exit_code == 0, r.output
        assert "monitor_violations=0, spec_violations=0" in r.output
    trace = (out["local"] / "trace.csv").read_bytes()
    assert trace == (out["central"] / "trace.csv").read_bytes()
    assert trace.count(b"\n") > 15
    assert not (out["central"] / "messages.csv").exists()
    rows = (out["local"] / "messages.csv").read_text().splitlines()
    assert rows[0] == "send_time,deliver_time,sender,receiver,event,attempts"
    # latency 0: every message arrives in the tick it was sent, at the first attempt
    assert len(rows) > 10 and all(r.split(",")[0] == r.split(",")[1] for r in rows[1:])
    assert all(r.endswith(",1") for r in rows[1:])


@pytest.fixture(scope="module")
def radio_late():
    """radio.yaml (7 m radio: the UGVs leave the UAV's range; 5 % packet loss) with 0.3 s
    of latency instead of 0.1 s, the whole mission."""
    scn = _comm(load_scenario(ROOT / "scenarios" / "radio.yaml"), latency=0.3)
    return scn, simulate(scn, distributed=True)


def test_radio_with_latency_counts_its_messages_and_has_no_violation(radio_late):
    scn, res = radio_late
    s, d = res.summary, res.summary["distributed"]
    assert s["mission_complete"] and s["collisions"] == 0
    assert d["latency_ticks"] == 15 and d["packet_loss"] == 0.05
    total = d["messages_total"]
    assert total["sent"] == total["received"] > 30 and total["undelivered"] == 0
    assert total["lost"] >= 1 and total["rejected"] == 0  # loss happened and was resent
    assert 0.3 <= d["max_delay_s"] < 1.0
    # Why no violation, though latency leaves local controllers stale for 0.3 s: a robot
    # does decide while messages to it are in flight (5 stale decisions: the UGVs
    # receive, start, keep and finish the mission in the same tick or one apart), but
    # in none of them would its local controllers, told at once, have disabled the
    # event: the other UGV's same step never forbids this one's.  The steps a late
    # message would forbid (clear_mission after the other started, for one) the event
    # generator does not ask for inside the window.  (With the random executive it can:
    # docs/simulation.md counts that run's violation.)  And no message has to cross
    # the UGVs' disconnection from the UAV: what they must hear of each other happens
    # in range, at the mission's start and end.
    stale = d["stale_decisions"]
    assert sum(stale.values()) > 0
    assert sum(d["stale_decisions_disabled_if_told"].values()) == 0
    assert s["monitor_violations"] == 0 and s["spec_violations"] == 0


@pytest.fixture(scope="module")
def lossy():
    """Two 30 s runs of radio.yaml with 0.3 s latency and 30 % packet loss."""
    scn = _comm(load_scenario(ROOT / "scenarios" / "radio.yaml"), latency=0.3, packet_loss=0.3)
    return [simulate(scn, distributed=True, max_time=30.0) for _ in range(2)]


def test_a_distributed_run_is_deterministic_and_its_counts_add_up(lossy):
    a, b = lossy
    assert trace_csv(a) == trace_csv(b) and messages_csv(a) == messages_csv(b)
    d = a.summary["distributed"]
    per, total = d["messages"], d["messages_total"]
    assert total["lost"] > 0
    for k in ("sent", "received", "lost", "resent", "undelivered", "rejected"):
        assert sum(c[k] for c in per.values()) == total[k]
    assert total["sent"] == total["received"] + total["undelivered"] == len(a.messages)
    attempts = sum(m.attempts for m in a.messages)
    assert attempts == total["received"] + total["lost"]
    # a message lost last and not yet resent when the run ended is lost but not resent
    waiting = sum(1 for m in a.messages if m.delivered is None and m.attempts)
    assert total["lost"] - total["resent"] == waiting


def test_the_recording_has_a_channel_of_the_messages(lossy):
    pytest.importorskip("mcap")
    pytest.importorskip("foxglove_schemas_protobuf")
    import io
    import json

    from mcap.reader import make_reader

    from hshc.sim.outputs.recording import run_mcap

    a = lossy[0]
    reader = make_reader(io.BytesIO(run_mcap(a)))
    got = [
        json.loads(msg.data) for _s, ch, msg in reader.iter_messages() if ch.topic == "/messages"
    ]
    assert len(got) == len(a.messages) > 0
    assert {(g["sender"], g["receiver"], g["event"]) for g in got} == {
        (m.sender, m.receiver, m.event) for m in a.messages
    }


def test_the_replay_page_lists_the_messages_and_draws_those_in_flight(lossy, tmp_path):
    from hshc.sim.outputs.replay import replay_data, replay_html

    a = lossy[0]
    data = replay_data(a, graphviz=False)
    assert [(m["sender"], m["receiver"], m["event"], m["sent"]) for m in data["messages"]] == [
        (m.sender, m.receiver, m.event, m.sent) for m in a.messages
    ]
    page_file = tmp_path / "replay.html"
    page_file.write_text(replay_html(a, graphviz=False))
    # a message that spent some time in flight, and a time inside that window
    m = max((m for m in a.messages if m.delivered is not None), key=lambda m: m.delivered - m.sent)
    times = data["t"]
    i = next(k for k, t in enumerate(times) if m.sent + 1e-9 < t < m.delivered - 1e-9)
    j = next(k for k, t in enumerate(times) if t >= m.delivered + 1e-9)
    k = a.messages.index(m)
    import test_sim_replay as tr

    with tr.opened(page_file) as (page, errors):
        rows = page.query_selector_all("#msgs tr")
        assert len(rows) == len(a.messages)
        tr._move(page, i)
        assert "inflight" in rows[k].get_attribute("class")
        lines = page.query_selector_all("line.msg")
        assert lines[k].get_attribute("visibility") == "visible"
        tr._move(page, j)
        assert "inflight" not in (rows[k].get_attribute("class") or "")
        assert lines[k].get_attribute("visibility") == "hidden"
        tr._move(page, 0)
        assert all(
            "future" in (r.get_attribute("class") or "")
            for r, x in zip(rows, a.messages, strict=True)
            if x.sent > times[0] + 1e-9
        )
        assert errors == []
