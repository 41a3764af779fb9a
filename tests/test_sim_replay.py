"""replay.html: self-contained, deterministic, and checked in a real headless browser
(Debian's chromium driven by playwright; skipped with the reason where it is missing)."""

from __future__ import annotations

import contextlib
import csv
import os
import re
from pathlib import Path

import pytest

pytest.importorskip("pybullet")

from hshc.sim.outputs.files import write_outputs  # noqa: E402
from hshc.sim.outputs.replay import disabled_events, replay_data, replay_html  # noqa: E402
from hshc.sim.runner import simulate  # noqa: E402
from hshc.sim.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    res = simulate(load_scenario(ROOT / "scenarios" / "case1.yaml"), max_time=40.0)
    out = tmp_path_factory.mktemp("replay")
    write_outputs(res, out, plots=False, html=True)
    with open(out / "telemetry.csv") as f:
        telemetry = list(csv.DictReader(f))
    with open(out / "trace.csv") as f:
        trace = list(csv.DictReader(f))
    return res, out / "replay.html", telemetry, trace


def test_page_is_self_contained_and_deterministic(run):
    res, page, _tel, _trace = run
    text = page.read_text()
    assert text == replay_html(res)
    # nothing to fetch: no external scripts, styles, images or frames
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert "<link" not in text and "<iframe" not in text
    assert "default-src 'none'" in text  # and the page forbids fetching anything
    assert text.count("<svg") >= 1 + len(res.supervisors)


def test_builtin_layout_without_graphviz(run):
    res, *_ = run
    data = replay_data(res, graphviz=False)
    for a, sup in zip(res.supervisors, data["supervisors"], strict=True):
        assert sup["layout"] == "builtin"
        svg = sup["svg"]
        assert svg.count('<g class="node">') == a.n_states
        assert f"<title>{a.name}</title>" in svg
        assert sup["disabled"] == disabled_events(a) and len(sup["timeline"]) == 1 + len(
            res.firings
        )
    assert "<\\/svg>" in replay_html(res, graphviz=False)  # "</" is escaped in the JSON


def _browser():
    if not os.path.exists(CHROMIUM):
        pytest.skip(
            f"{CHROMIUM} is missing (apt-get install -y chromium); the replay page "
            "is checked in a real browser only where one is installed"
        )
    sync = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (pip install -e '.[test]')"
    )
    return sync.sync_playwright()


@contextlib.contextmanager
def opened(path: Path):
    """A headless page showing ``path``, loaded, and the list of its script errors."""
    with _browser() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            page = browser.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(path.as_uri())
            page.wait_for_selector("body[data-ready='1']", timeout=20_000)
            yield page, errors
        finally:
            browser.close()


def _move(page, index: int) -> None:
    page.evaluate(
        "(i) => { const s = document.getElementById('slider'); s.value = i; "
        "s.dispatchEvent(new Event('input')); }",
        index,
    )


def _replayed_state(a, team_events: list[str]) -> str:
    q = a.initial
    for e in team_events:
        if e in a.event_set:
            q = a.succ(q, a.event_index(e))
    return a.state_name(q)


def test_slider_shows_states_positions_and_log_in_a_real_browser(run, tmp_path):
    res, html_file, telemetry, trace = run
    with _browser() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            fetched, errors = [], []
            page.route(
                "**/*",
                lambda route: (
                    fetched.append(route.request.url)
                    if not route.request.url.startswith("file:")
                    else None,
                    route.continue_() if route.request.url.startswith("file:") else route.abort(),
                ),
            )
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(html_file.as_uri())
            page.wait_for_selector("body[data-ready='1']", timeout=20_000)
            times = [round(r[0], 2) for r in res.telemetry if r[1] == res.robots[0]]
            # a known event: the first one after the first second that moves a supervisor
            k, (t_ev, fz) = next(
                (k, f) for k, f in enumerate(res.firings) if f[0] > 1.0 and f[1].deciders
            )
            done = [f.team_event for tt, f in res.firings if tt <= t_ev]
            before = [f.team_event for tt, f in res.firings if tt < t_ev]
            sup = next(a for a in res.supervisors if a.name == fz.deciders[0])
            i = times.index(round(t_ev, 2))
            _move(page, i)
            assert page.text_content("#time") == f"t = {t_ev:.2f} s"
            assert page.text_content(f"#mode-{fz.robot}") == fz.mode
            want = _replayed_state(sup, done)
            box = f"#sup-{sup.name}"
            assert page.text_content(f"#state-{sup.name}") == want
            node = page.locator(f"{box} g.node.current")
            assert node.count() == 1
            assert node.locator("text").first.text_content() == want
            assert page.locator("#sups g.node.current").count() == len(res.supervisors)
            dis = disabled_events(sup)[sup.state_index(want)]
            assert page.text_content(f"#dis-{sup.name}") == (", ".join(dis) or "(none)")
            if dis:
                assert page.locator(f"{box} text.disabled-now").count() > 0
            # the robot position shown is telemetry.csv's row at that time
            row = next(
                r
                for r in telemetry
                if r["robot"] == fz.robot and float(r["time"]) == round(t_ev, 2)
            )
            x, y, z = (float(row[c]) for c in ("x", "y", "z"))
            assert page.text_content(f"#pos-{fz.robot}") == f"x={x:.2f} y={y:.2f} z={z:.2f}"
            cx = float(page.get_attribute(f"#robot-{fz.robot}", "cx"))
            assert cx == pytest.approx(x, abs=1e-3)
            # the log: the current row is the last event executed by then
            cur = page.locator("#log tr.current td")
            last = [r for r in trace if float(r["time"]) <= t_ev][-1]
            assert cur.nth(0).text_content() == f"{float(last['time']):.2f}"
            # (the event that left a robot where the run ended says so after its name)
            assert cur.nth(2).text_content().split(" (left in ")[0] == last["event"]
            # one tick earlier the supervisor was still in its previous state
            _move(page, i - 1)
            assert page.text_content(f"#state-{sup.name}") == _replayed_state(sup, before)
            page.screenshot(path=str(tmp_path / "replay.png"))
            # the keyboard moves the slider too, and play advances it
            page.focus("#slider")
            page.keyboard.press("ArrowRight")
            assert page.text_content("#time") == f"t = {times[i]:.2f} s"
            page.click("#play")
            for _ in range(100):  # (the page's CSP forbids wait_for_function's eval)
                if int(page.input_value("#slider")) > i + 5:
                    break
                page.wait_for_timeout(100)
            assert int(page.input_value("#slider")) > i + 5
            page.click("#play")
            # the run stops at 40 s, incomplete: the header says why, the map and the log
            # mark where and since when each robot was left
            stall = replay_data(res)["stall"]
            assert page.text_content("#stall") == stall["text"]
            assert page.locator("circle.stalled").count() == sum(
                u["at"] is not None for u in stall["robots"]
            )
            assert page.locator("#log tr.stall-at").count() >= 1
            assert not errors, errors
            assert not fetched, fetched
        finally:
            browser.close()
    assert (tmp_path / "replay.png").stat().st_size > 10_000


def test_an_incomplete_run_is_marked_with_who_is_left_where(run):
    res, *_ = run  # case 1 stopped at 40 s (issue 26, item 4)
    assert not res.summary["mission_complete"]
    stall = replay_data(res)["stall"]
    assert stall["text"].startswith("not complete (max_time): ")
    assert [u["robot"] for u in stall["robots"]] == [u["robot"] for u in res.summary["unfinished"]]
    assert all(f"{u['robot']} in {u['mode']}" in stall["text"] for u in stall["robots"])
    done = simulate(load_scenario(ROOT / "scenarios" / "unmapped_cube.yaml"))
    assert done.summary["mission_complete"] and replay_data(done)["stall"] is None


def test_a_run_without_supervisors_has_a_page_saying_so():
    res = simulate(
        load_scenario(ROOT / "scenarios" / "case1.yaml"), max_time=3.0, supervision=False
    )
    data = replay_data(res)
    assert data["supervisors"] == [] and len(data["events"]) == len(res.trace) > 0
    assert "--supervision off" in replay_html(res)


def test_symmetric_and_guard_supervisors_get_panels(tmp_path):
    """The replay and the recording of a team whose S_B3 is computed on the symmetry
    quotient (two_groups), and of a run under the guards of --method symbolic: before,
    both stopped with a traceback."""
    from typer.testing import CliRunner

    from hshc.cli import app

    res = simulate(load_scenario(ROOT / "scenarios" / "two_groups.yaml"), max_time=8.0)
    data = replay_data(res, graphviz=False)
    quot = [s for s in data["supervisors"] if s["layout"].endswith("symmetry quotient")]
    assert quot and all(len(s["timeline"]) == len(data["events"]) + 1 for s in quot)
    assert all(0 <= q < len(s["states"]) for s in quot for q in s["timeline"])
    from hshc.sim.outputs.recording import run_mcap

    pytest.importorskip("mcap")
    assert len(run_mcap(res)) > 0
    if os.path.exists(CHROMIUM):  # 12 supervisors: folded, their states still listed
        page_file = tmp_path / "replay.html"
        page_file.write_text(replay_html(res, graphviz=False))
        with opened(page_file) as (page, errors):
            assert (
                page.eval_on_selector_all("details.sup", "ds => ds.filter(d => d.open).length") == 0
            )
            name = quot[0]["name"]
            _move(page, len(data["t"]) - 1)
            last = quot[0]["states"][quot[0]["timeline"][-1]]
            assert page.text_content(f"#state-{name}") == last
            page.click(f"#sup-{name} summary")
            assert page.eval_on_selector(f"#sup-{name}", "d => d.open") is True
            assert errors == []
    synth = tmp_path / "g"
    r = CliRunner().invoke(
        app,
        ["synth", str(ROOT / "models/field_team.yaml"), "--method", "symbolic", "-o", str(synth)],
    )
    assert r.exit_code == 0, r.output
    out = tmp_path / "run"
    r = CliRunner().invoke(
        app,
        ["simulate", str(ROOT / "scenarios/case1.yaml"), "--supervisors", str(synth),
         "--max-time", "10", "--html", "--no-plots", "-o", str(out)],
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    assert "(held as guards: no graph)" in (out / "replay.html").read_text()
