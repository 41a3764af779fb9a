"""hshc serve on Eclipse Zenoh, its protocol, and hshc simulate --bus zenoh.

The protocol tests need no bus.  The bus tests start ``hshc serve`` as its own process
(peer mode, multicast scouting off, 127.0.0.1 only) and stop it; they are skipped when
the ``eclipse-zenoh`` package is missing (``pip install 'hshc[deploy]'``).
"""

from __future__ import annotations

import json
import re
import signal
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hshc.deploy import ProtocolError, TeamSupervisor, decode_event
from hshc.des import Automaton
from hshc.sim.loop.supervision import SupervisorBank

REPO = Path(__file__).resolve().parents[1]
TEAM = REPO / "models" / "field_team.yaml"


@cache
def _team() -> tuple[list[Automaton], dict[str, list[str]]]:
    from hshc.cli import _team_supervisors
    from hshc.model import load_system

    sups, _, _ = _team_supervisors(TEAM, {}, 10**7)
    sysm = load_system(TEAM)
    return sups, {r: list(m.values()) for r, m in sysm.event_map.items()}


# ------------------------------------------------------------------ protocol, no bus
def test_team_supervisor_agrees_with_the_runtime_bank() -> None:
    """A seeded walk over every team event: enabled sets and answers as SupervisorBank."""
    sups, robot_events = _team()
    team = TeamSupervisor(sups, robot_events)
    for r in robot_events:
        team.alive(r)
    bank = SupervisorBank(sups)
    events = [(r, e) for r, evs in robot_events.items() for e in evs]
    rng = np.random.default_rng(28)
    accepted = 0
    for _ in range(2000):
        for r, evs in robot_events.items():
            assert team.enabled(r) == [e for e in evs if bank.enabled(e)]
        r, e = events[int(rng.integers(len(events)))]
        on = [x for x in events if bank.enabled(x[1])]
        if on and rng.random() < 0.8:
            r, e = on[int(rng.integers(len(on)))]
        msg = team.report(r, e, 1)
        assert msg["after"]["accepted"] == bank.enabled(e)
        accepted += msg["after"]["accepted"]
        bank.execute(e)
        assert msg["states"] == bank.state_names()
        assert all(msg["marked"].values()) == bank.marked()
    assert accepted > 1000


def test_a_stale_robot_has_nothing_enabled() -> None:
    sups, robot_events = _team()
    team = TeamSupervisor(sups, robot_events)
    assert team.stale() == sorted(robot_events) and team.enabled("uav") == []
    team.alive("uav")
    assert "uav.arm" in team.enabled("uav") and "uav" not in team.stale()
    team.alive("uav", up=False)
    msg = team.message()
    assert team.robot_message("uav", msg) == {
        "robot": "uav",
        "seq": 0,
        "stale": True,
        "enabled": [],
        "after": None,
    }


def test_reports_of_unknown_events_are_refused_and_change_nothing() -> None:
    sups, robot_events = _team()
    team = TeamSupervisor(sups, robot_events)
    before = team.message()["states"]
    msg = team.report("uav", "ugv1.arm", 7)
    assert msg["after"]["accepted"] is False and "not an event of robot" in msg["after"]["error"]
    assert msg["states"] == before


@pytest.mark.parametrize(
    "payload",
    [b"nope", b"[1]", b'{"robot": 1, "event": "x"}', b'{"robot": "r", "event": "x", "id": "1"}'],
)
def test_malformed_event_messages_are_rejected(payload: bytes) -> None:
    with pytest.raises(ProtocolError):
        decode_event(payload)


# ------------------------------------------------------------------ on the bus
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def _serve(endpoint: str) -> Iterator[subprocess.Popen[str]]:
    """``hshc serve`` as its own process, up (it printed its line) until the block ends."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "hshc.cli", "serve", str(TEAM), "--listen", endpoint],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("serving 6 supervisors of field_team"), proc.stderr.read()
        yield proc
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM


def test_serve_answers_events_and_shows_a_dropped_robot_as_stale() -> None:
    pytest.importorskip("zenoh")
    from hshc.deploy.bus import BusClient

    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    with _serve(endpoint) as proc:
        watcher = BusClient("hshc/field_team", [], [endpoint], timeout=30)
        try:
            snap = watcher.snapshot()
            assert snap["supervisors"] == ["S_A1", "S_A2", "S_A3", "S_B1", "S_B2", "S_B3"]
            assert snap["stale"] == ["uav", "ugv1", "ugv2"] and snap["enabled"]["uav"] == []
            cdr: list[bytes] = []
            got = threading.Condition()

            def on_cdr(sample: Any) -> None:
                with got:
                    cdr.append(sample.payload.to_bytes())
                    got.notify_all()

            watcher.session.declare_subscriber("hshc/field_team/robot/uav/enabled/cdr", on_cdr)
            uav = BusClient("hshc/field_team", ["uav"], [endpoint], timeout=30)
            assert uav.wait_connected()["stale"] == ["ugv1", "ugv2"]
            m = uav.report("uav", "uav.arm")
            assert m["after"] == {"accepted": True, "event": "uav.arm", "id": 1, "robot": "uav"}
            assert "uav.disarm" in m["enabled"]["uav"] and "uav.arm" not in m["enabled"]["uav"]
            m = uav.report("uav", "uav.arm")  # refused: already armed
            assert m["after"]["accepted"] is False and m["seq"] == 2
            from hshc.deploy.cdr import decode_enabled

            with got:  # the ROS 2 (CDR) message of the same answer
                assert got.wait_for(lambda: any(decode_enabled(b)["seq"] == 2 for b in cdr), 60)
            last = [decode_enabled(b) for b in cdr if decode_enabled(b)["seq"] == 2][-1]
            assert last == {
                "robot": "uav",
                "seq": 2,
                "stale": False,
                "enabled": m["enabled"]["uav"],
            }
            uav.close()  # the connection drops: uav is stale, nothing of it enabled
            with watcher._cond:
                assert watcher._cond.wait_for(
                    lambda: bool(watcher.last and "uav" in watcher.last["stale"]), 60
                )
            assert watcher.last is not None and watcher.last["enabled"]["uav"] == []
        finally:
            watcher.close()
    assert "robot uav: stale" in proc.stderr.read()  # type: ignore[union-attr]


def _trace(args: list[str], out: Path) -> str:
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "simulate", "scenarios/case1.yaml", "--no-plots"]
        + ["--out", str(out), *args],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert r.returncode == 0, r.stderr
    return (out / "trace.csv").read_text()


def test_simulate_against_serve_gives_the_in_process_trace(tmp_path: Path) -> None:
    pytest.importorskip("zenoh")
    pytest.importorskip("pybullet")
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    with _serve(endpoint):
        bus = _trace(["--bus", "zenoh", "--connect", endpoint], tmp_path / "bus")
    local = _trace([], tmp_path / "local")
    assert bus == local and len(local.splitlines()) > 40
    a = json.loads((tmp_path / "bus" / "summary.json").read_text())
    b = json.loads((tmp_path / "local" / "summary.json").read_text())
    assert a["supervisor_states"] == b["supervisor_states"] and a["mission_complete"]


def test_simulate_without_serve_fails_clearly(tmp_path: Path) -> None:
    pytest.importorskip("zenoh")
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "simulate", "scenarios/case1.yaml", "--no-plots"]
        + ["--out", str(tmp_path), "--bus", "zenoh", "--connect", endpoint],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert r.returncode == 2 and "hshc serve" in r.stderr and "Traceback" not in r.stderr


def test_serve_rejects_a_bad_endpoint() -> None:
    pytest.importorskip("zenoh")
    r = subprocess.run(
        [sys.executable, "-m", "hshc.cli", "serve", str(TEAM), "--listen", "nowhere"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "bad Zenoh endpoint" in r.stderr and "Traceback" not in r.stderr


def test_a_robot_without_hshc_talks_to_serve() -> None:
    """examples/deploy/robot.py (plain zenoh and json, as docs/deploy.md shows) against serve."""
    pytest.importorskip("zenoh")
    script = REPO / "examples" / "deploy" / "robot.py"
    text = script.read_text()
    assert not re.search(r"^\s*(import|from)\s+hshc\b", text, re.MULTILINE)
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    events = ["uav.arm", "uav.arm", "uav.disarm"]
    with _serve(endpoint):
        r = subprocess.run(
            [sys.executable, str(script), endpoint, "hshc/field_team", "uav", *events],
            capture_output=True,
            text=True,
        )
    assert r.returncode == 0, r.stderr
    lines = [ln.split() for ln in r.stdout.splitlines()]
    assert [ln[:2] for ln in lines] == [
        ["uav.arm", "accepted"],
        ["uav.arm", "refused"],
        ["uav.disarm", "accepted"],
    ]
    assert "uav.disarm" in lines[0][2:] and "uav.arm" in lines[2][2:]


@pytest.mark.parametrize(
    "msg",
    [
        ("uav", 0, False, []),
        ("ugv1", 3, True, ["ugv1.arm"]),
        ("é-bot", 2**40 + 5, False, ["a", "bb", "ccc", "dddd", "", "ü.x"]),
    ],
)
def test_cdr_message_matches_the_ros2_serializer(msg: tuple) -> None:
    """hshc.deploy.cdr writes what a ROS 2 CDR serializer (rosbags) writes, and reads it."""
    from hshc.deploy.cdr import (
        ENABLED_EVENTS_MSG,
        ENABLED_EVENTS_TYPE,
        decode_enabled,
        encode_enabled,
    )

    typesys = pytest.importorskip("rosbags.typesys")
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    store.register(typesys.get_types_from_msg(ENABLED_EVENTS_MSG, ENABLED_EVENTS_TYPE))
    robot, seq, stale, enabled = msg
    ref = store.types[ENABLED_EVENTS_TYPE](robot=robot, seq=seq, stale=stale, enabled=enabled)
    want = bytes(store.serialize_cdr(ref, ENABLED_EVENTS_TYPE))
    got = encode_enabled(robot, seq, stale, enabled)
    assert got == want
    assert decode_enabled(got) == {"robot": robot, "seq": seq, "stale": stale, "enabled": enabled}
    back = store.deserialize_cdr(got, ENABLED_EVENTS_TYPE)
    assert (back.robot, back.seq, back.stale, list(back.enabled)) == msg[:3] + (enabled,)


def test_cdr_reader_refuses_cut_messages() -> None:
    from hshc.deploy.cdr import decode_enabled, encode_enabled

    data = encode_enabled("uav", 1, False, ["uav.arm"])
    with pytest.raises(ProtocolError):
        decode_enabled(data[:-3])
    with pytest.raises(ProtocolError):
        decode_enabled(b"\x01\x00" + data[2:])
