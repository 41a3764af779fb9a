"""run.mcap: read back with the MCAP reader, every channel decoded with its schema, and
checked against trace.csv and telemetry.csv of the same run."""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path

import pytest
from typer.testing import CliRunner

pytest.importorskip("pybullet")
pytest.importorskip("mcap")
pytest.importorskip("foxglove_schemas_protobuf")
pytest.importorskip("mcap_protobuf")

from mcap.decoder import DecoderFactory as _Base  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders  # noqa: E402

from hshc.sim.outputs.files import write_outputs  # noqa: E402
from hshc.sim.outputs.recording import run_mcap  # noqa: E402
from hshc.sim.runner import simulate  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"


class JsonDecoders(_Base):
    """Decode ``json`` channels whose schema is a JSON schema."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding == "json" and schema is not None and schema.encoding == "jsonschema":
            json.loads(schema.data)  # the schema itself is valid JSON
            return lambda data: json.loads(data)
        return None


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    scn = load_scenario(CASE1)
    res = simulate(scn, max_time=60.0)
    out = tmp_path_factory.mktemp("rec")
    write_outputs(res, out, plots=False, mcap=True)
    with open(out / "trace.csv") as f:
        trace = list(csv.DictReader(f))
    with open(out / "telemetry.csv") as f:
        telemetry = list(csv.DictReader(f))
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders(), JsonDecoders()])
        summary = reader.get_summary()
        msgs = defaultdict(list)
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            msgs[channel.topic].append((schema.name, message, decoded))
    return res, trace, telemetry, summary, msgs, out


def _t(message) -> float:
    return round(message.log_time / 1e9, 2)


def test_every_channel_decodes_with_its_schema(run):
    res, trace, _tel, summary, msgs, _out = run
    topics = {c.topic for c in summary.channels.values()}
    expected = {
        "/scene",
        "/map",
        "/tf",
        "/virtual_points",
        "/events",
        "/events/detail",
        *(f"/{n}/{k}" for n in res.robots for k in ("pose", "velocity", "state")),
        *(f"/supervisor/{a.name}/state" for a in res.supervisors),
    }
    assert topics == expected
    assert set(msgs) == expected  # every channel has messages, and all of them decoded
    schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert schemas["/scene"] == "foxglove.SceneUpdate"
    assert schemas["/map"] == "foxglove.Grid"
    assert schemas["/events"] == "foxglove.Log"
    assert schemas["/uav/pose"] == "foxglove.PoseInFrame"
    assert summary.statistics.message_count == sum(len(v) for v in msgs.values())
    assert len(trace) > 5 and res.supervisors


def test_pose_and_velocity_match_the_telemetry(run):
    res, _trace, telemetry, _s, msgs, _out = run
    for name in res.robots:
        rows = [r for r in telemetry if r["robot"] == name]
        poses, vels = msgs[f"/{name}/pose"], msgs[f"/{name}/velocity"]
        assert len(poses) == len(vels) == len(rows)
        for row, (_sn, m, pose), (_sv, mv, vel) in zip(rows, poses, vels, strict=True):
            assert _t(m) == _t(mv) == float(row["time"])
            assert pose.timestamp.ToNanoseconds() == m.log_time
            assert pose.pose.position.x == pytest.approx(float(row["x"]), abs=6e-5)
            assert pose.pose.position.y == pytest.approx(float(row["y"]), abs=6e-5)
            assert pose.pose.position.z == pytest.approx(float(row["z"]), abs=6e-5)
            assert vel.x == pytest.approx(float(row["vx"]), abs=6e-5)
            assert vel.y == pytest.approx(float(row["vy"]), abs=6e-5)
    ticks = sorted({float(r["time"]) for r in telemetry})
    tf = msgs["/tf"]
    assert [_t(m) for _s, m, _d in tf] == ticks
    assert all(len(d.transforms) == len(res.robots) for _s, _m, d in tf)
    assert len(msgs["/virtual_points"]) == len(ticks)


def test_events_are_logged_with_controllability_and_deciders(run):
    res, trace, _tel, _s, msgs, _out = run
    logs, detail = msgs["/events"], msgs["/events/detail"]
    assert len(logs) == len(detail) == len(trace)
    n_ctrl = 0
    for row, (_a, m, log), (_b, md, d) in zip(trace, logs, detail, strict=True):
        assert _t(m) == _t(md) == float(row["time"])
        assert log.name == d["robot"] == row["robot"]
        assert d["event"] == row["event"] and d["mode"] == row["state"]
        kind = "controllable" if d["controllable"] else "uncontrollable"
        assert log.file == kind and f"({kind};" in log.message
        assert f"{row['robot']}.{row['event']} " in log.message
        for s in d["enabled_by"]:
            assert s in log.message
        holders = [a.name for a in res.supervisors if d["team_event"] in a.event_set]
        assert d["enabled_by"] == holders
        n_ctrl += d["controllable"]
    assert 0 < n_ctrl < len(trace)  # both kinds occur in the first minute of case 1


def test_discrete_states_follow_the_trace_and_the_supervisors(run):
    res, trace, _tel, _s, msgs, _out = run
    for name in res.robots:
        ms = msgs[f"/{name}/state"]
        rows = [r for r in trace if r["robot"] == name]
        assert len(ms) == 1 + len(rows)
        assert ms[0][2]["state"] == res.initial_modes[name] and _t(ms[0][1]) == 0.0
        for row, (_n, m, d) in zip(rows, ms[1:], strict=True):
            assert (_t(m), d["state"], d["event"]) == (
                float(row["time"]),
                row["state"],
                row["event"],
            )
    team_events = [d["team_event"] for _a, _m, d in msgs["/events/detail"]]
    for a in res.supervisors:  # an independent replay on the automaton's own transitions
        ms = msgs[f"/supervisor/{a.name}/state"]
        mine = [e for e in team_events if e in a.event_set]
        assert len(ms) == 1 + len(mine)
        q = a.initial
        assert ms[0][2]["state"] == a.state_name(q)
        for e, (_n, _m, d) in zip(mine, ms[1:], strict=True):
            nxt = a.succ(q, a.event_index(e))
            assert nxt >= 0, f"{a.name} could not take {e}: the run broke its supervisor"
            q = nxt
            assert (d["event"], d["state"]) == (e, a.state_name(q))
    assert any(len(msgs[f"/supervisor/{a.name}/state"]) > 1 for a in res.supervisors)


def test_scene_and_map(run):
    res, _trace, _tel, _s, msgs, _out = run
    [(_n, m, scene)] = msgs["/scene"]
    assert m.log_time == 0
    ids = {e.id for e in scene.entities}
    assert {"ground", "trees", "cubes", "uav_survey", "planned_path"} <= ids
    assert {f"robot/{n}" for n in res.robots} <= ids
    ent = {e.id: e for e in scene.entities}
    assert len(ent["trees"].cylinders) == len(res.obstacles.trunks)
    assert len(ent["cubes"].cubes) == len(res.obstacles.cubes)
    [(_g, _m, grid)] = msgs["/map"]
    nx, ny = res.map_occupied.shape
    assert grid.column_count == nx and len(grid.data) == nx * ny
    assert sum(b == 100 for b in grid.data) == int(res.map_occupied.sum()) > 0


def test_same_run_same_bytes(run):
    res, *_rest, out = run
    scn = load_scenario(CASE1)
    again = simulate(scn, max_time=60.0)
    assert run_mcap(again) == (out / "run.mcap").read_bytes()
    assert b"hshc" in (out / "run.mcap").read_bytes()[:64]


def test_cli_writes_run_mcap_and_replay_html(tmp_path):
    from hshc.cli import app

    out = tmp_path / "out"
    r = CliRunner().invoke(
        app,
        [
            "simulate",
            str(CASE1),
            "--out",
            str(out),
            "--max-time",
            "3",
            "--no-plots",
            "--mcap",
            "--html",
        ],
    )
    assert r.exit_code == 0, r.output
    assert "<svg" in (out / "replay.html").read_text()
    with open(out / "run.mcap", "rb") as f:
        n = make_reader(f).get_summary().statistics.message_count
    assert n > 3 * 50 * 3  # three robots' poses at 50 Hz, at least


def test_cli_without_the_recording_packages_exits_2_before_running(tmp_path, monkeypatch):
    from hshc.cli import app
    from hshc.sim.outputs import recording

    def missing():
        raise recording.RecordingUnavailable(f"No module named 'mcap'; {recording.MCAP_HINT}")

    monkeypatch.setattr(recording, "_modules", missing)
    out = tmp_path / "out"
    r = CliRunner().invoke(
        app, ["simulate", str(CASE1), "--out", str(out), "--max-time", "3", "--no-plots", "--mcap"]
    )
    assert r.exit_code == 2
    assert "pip install 'hshc[sim]'" in r.output and "Traceback" not in r.output
    assert not out.exists()
