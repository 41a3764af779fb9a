"""Local against central supervision over the radio (issue 27 item 5): the campaign axes
``supervision`` and ``comm`` (packet loss, latency), their run ids, materialized
scenarios, rows and the ``campaign.md`` table."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from hshc.campaign import load_campaign, plan_runs
from hshc.model import ModelError

if importlib.util.find_spec("distributed") is None or importlib.util.find_spec("pybullet") is None:
    pytest.skip("needs the campaign and sim extras", allow_module_level=True)

ROOT = Path(__file__).resolve().parents[1]


def _rows(c: Path, out: Path, key: str) -> list[dict]:
    """Run the campaign in a fresh interpreter (Dask leaves threads behind); its rows
    sorted by ``key``."""
    code = (
        "import json\nfrom hshc.campaign import run_campaign\n"
        f"rows = run_campaign({str(c)!r}, {str(out)!r}, workers=2)\n"
        f"print(json.dumps(sorted(rows, key=lambda r: r[{key!r}])))\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.splitlines()[-1])


def _campaign(tmp_path: Path, axes: str) -> Path:
    p = tmp_path / "c.yaml"
    p.write_text(
        f"kind: campaign\nname: radio\nscenarios: [{ROOT / 'scenarios' / 'case1.yaml'}]\n"
        f"seeds: [1]\nmax_time: 12.0\n{axes}"
    )
    return p


def test_the_axes_make_one_run_each_with_its_own_id_and_scenario(tmp_path):
    c = _campaign(
        tmp_path,
        "supervision: [central, local]\ncomm: {packet_loss: [0.0, 0.3], latency: [0.5]}\n",
    )
    f = load_campaign(c)
    runs = plan_runs(f, c.parent)
    assert [(r.supervision, r.comm) for r in runs] == [
        (s, (("packet_loss", x), ("latency", 0.5))) for s in ("central", "local") for x in (0, 0.3)
    ]
    ids = [r.run_id for r in runs]
    assert len(set(ids)) == 4
    assert ids[3].startswith("case1-none-local-loss0.3_lat0.5-s1-")
    # without the axes a run keeps the id it had before they existed
    [plain] = plan_runs(load_campaign(_campaign(tmp_path, "")), c.parent)
    assert plain.run_id == "case1-none-s1-" + plain.run_id[-8:]
    assert plain.supervision == "central" and plain.comm == ()


def test_the_executive_axis_runs_the_random_executive_with_its_seed(tmp_path):
    c = _campaign(tmp_path, "executive: [priority, random]\nparameters: {n_ugv: [1]}\n")
    runs = plan_runs(load_campaign(c), c.parent)
    assert [r.executive for r in runs] == ["priority", "random"]
    assert runs[1].run_id.startswith("case1-none-n_ugv=1-random-s1-")
    out = tmp_path / "out"
    pri, rnd = _rows(c, out, "executive")
    assert (pri["executive"], rnd["executive"]) == ("priority", "random")
    folder = out / "runs" / rnd["run_id"]
    assert (folder / "scenario.yaml").read_text().splitlines()[1] == (
        "# reproduce: hshc simulate scenario.yaml --executive random"
    )
    # the run is what hshc simulate --executive random gives on its scenario file
    from typer.testing import CliRunner

    from hshc.cli import app

    again = tmp_path / "again"
    res = CliRunner().invoke(
        app,
        [
            "simulate",
            str(folder / "scenario.yaml"),
            "--executive",
            "random",
            "--no-plots",
            "-o",
            str(again),
        ],
    )
    assert res.exit_code == 0, res.output
    assert (again / "trace.csv").read_bytes() == (folder / "trace.csv").read_bytes()
    assert (folder / "trace.csv").read_bytes() != (
        out / "runs" / pri["run_id"] / "trace.csv"
    ).read_bytes()
    md = (out / "campaign.md").read_text()
    assert "## By parameters and executive" in md
    assert "| case1 | n\\_ugv=1 | random | 1 |" in md


def test_duplicate_axis_values_are_located_errors(tmp_path):
    c = _campaign(
        tmp_path, "supervision: [local, local]\ncomm: {packet_loss: [0.1, 0.1], latency: [2]}\n"
    )
    with pytest.raises(ModelError) as e:
        load_campaign(c)
    text = str(e.value)
    assert "c.yaml:6:22: supervision 'local' is listed twice" in text, text
    assert "c.yaml:7:27: comm.packet_loss value 0.1 is listed twice" in text, text
    bad = _campaign(tmp_path, "comm: {packet_loss: [1.0]}\n")
    with pytest.raises(ModelError) as e:
        load_campaign(bad)
    assert "c.yaml:6:" in str(e.value) and "less than 1" in str(e.value)


def test_local_and_central_runs_over_a_lossy_late_radio(tmp_path):
    c = _campaign(
        tmp_path, "supervision: [central, local]\ncomm: {packet_loss: [0.3], latency: [0.5]}\n"
    )
    out = tmp_path / "out"
    central, local = _rows(c, out, "supervision")
    for row in (central, local):
        assert (row["packet_loss"], row["latency_s"]) == (0.3, 0.5)
        assert row["spec_violations"] == row["monitor_violations"] == 0
    assert central["supervision"] == "central" and central["messages"] == 0
    assert local["supervision"] == "local" and local["messages"] > 0
    assert local["messages_lost"] > 0  # 30 % of the attempts
    folder = out / "runs" / local["run_id"]
    scn = (folder / "scenario.yaml").read_text()
    assert scn.splitlines()[1] == "# reproduce: hshc simulate scenario.yaml --supervisors local"
    assert "packet_loss: 0.3" in scn
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["distributed"]["messages_total"]["sent"] == local["messages"]
    md = (out / "campaign.md").read_text()
    assert "## Supervision and radio" in md
    assert "| case1 | central | 0.3 | 0.5 | 1 | 0 |" in md
    assert "| case1 | local | 0.3 | 0.5 | 1 | 0 |" in md
    assert local["stale_disabled_if_told"] >= 0 and central["stale_disabled_if_told"] == 0
