"""Issue 24: hostile input, round two.

One section per class of the issue that this file covers: outputs that trust their
folder (1), markup injection in the pages hshc writes (2), review reading blobs (9),
outputs that load back (10), reports that claim no more than was checked (11), the
smaller ones (12) and a ``.gen`` of 300 k events (6).  Every command runs in-process
through typer's ``CliRunner``; :func:`run` fails on any escaped exception.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from builders import git
from typer.testing import CliRunner

from hshc import fsio
from hshc.cli import app

REPO = Path(__file__).resolve().parents[1]
runner = CliRunner()
FACTORY = "models/factory/factory.yaml"


def run(*args: object):
    """Invoke ``hshc args``; fail if an exception (a traceback for the user) escaped."""
    r = runner.invoke(app, [str(a) for a in args])
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        raise AssertionError(
            f"hshc {' '.join(map(str, args))} raised "
            f"{type(r.exception).__name__}: {r.exception}\n{r.output}"
        )
    assert "Traceback" not in r.output
    return r


@pytest.fixture
def project(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the factory models and specs, the current folder, marked as a project."""
    root = tmp_path / "proj"
    for sub in ("models/factory", "specs/factory"):
        shutil.copytree(REPO / sub, root / sub)
    (root / "pyproject.toml").write_text("", encoding="utf-8")
    monkeypatch.chdir(root)
    return root


# ------------------------------------------------------------------ class 1
def test_a_fifo_as_json_output_is_refused_not_replaced(project):
    fifo = project / "pipe"
    os.mkfifo(fifo)
    r = run("synth", FACTORY, "--out", "o", "--json", fifo)
    assert r.exit_code == 2, r.output
    assert "pipe: is a FIFO" in r.output
    assert fifo.is_fifo()
    assert not (project / "o").exists()  # refused before any work


def _device(path: Path) -> Path:
    """A character device (the same as /dev/null) at ``path``; tests never name the real
    /dev/null as an output, since code without the fix replaces it (as root)."""
    import stat

    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("creating a device node needs root (CAP_MKNOD)")
    return path


def test_a_device_is_never_replaced_by_an_output_set(tmp_path):
    null = _device(tmp_path / "null")
    with pytest.raises(fsio.OutputError, match="null: is a device"):
        fsio.publish_set([fsio.OutputGroup(null.parent, {null.name: "x"}, manifest=False)])
    with pytest.raises(fsio.OutputError, match="null: is a device"):
        fsio.write_atomic(null, "x")
    assert null.is_char_device()
    r = run("synth", REPO / FACTORY, "--out", tmp_path / "o", "--json", null)
    assert r.exit_code == 2 and f"{null}: is a device" in r.output, r.output
    assert null.is_char_device()
    with pytest.raises(fsio.OutputError, match="/dev/null: is a device"):
        fsio.check_output_file("/dev/null")  # only looks


def test_a_link_as_output_is_refused(tmp_path):
    (tmp_path / "real.json").write_text("keep", encoding="utf-8")
    (tmp_path / "link.json").symlink_to(tmp_path / "real.json")
    r = run("synth", REPO / FACTORY, "--out", tmp_path / "o", "--json", tmp_path / "link.json")
    assert r.exit_code == 2 and "link.json: is a symbolic link" in r.output, r.output
    assert (tmp_path / "link.json").is_symlink()
    assert (tmp_path / "real.json").read_text(encoding="utf-8") == "keep"


def test_writes_do_not_follow_a_linked_subfolder(tmp_path):
    out, outside = tmp_path / "o", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (outside / "a.txt").write_text("keep", encoding="utf-8")
    (out / "sub").symlink_to(outside)
    with pytest.raises(fsio.OutputError, match="sub: is a symbolic link inside"):
        fsio.publish_set([fsio.OutputGroup(out, {"sub/a.txt": "new", "b.txt": "new"})])
    assert (outside / "a.txt").read_text(encoding="utf-8") == "keep"
    assert not (out / "b.txt").exists()  # all or nothing


def _manifest(out: Path, names: dict[str, str]) -> None:
    """A manifest that says command ``synth`` wrote ``names`` (``{name: sha256}``)."""
    doc = {"commands": {"synth": sorted(names)}, "sha256": {"synth": names}}
    (out / fsio.MANIFEST).write_text(json.dumps(doc), encoding="utf-8")


def test_a_manifest_through_a_linked_subfolder_removes_nothing_outside(tmp_path):
    import hashlib

    out, outside = tmp_path / "o", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (outside / "victim.txt").write_text("keep", encoding="utf-8")
    (out / "sub").symlink_to(outside)
    _manifest(out, {"sub/victim.txt": hashlib.sha256(b"keep").hexdigest()})
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1"}, command="synth")])
    assert (outside / "victim.txt").read_text(encoding="utf-8") == "keep"


def test_a_manifest_removes_no_file_hshc_did_not_write(tmp_path):
    out = tmp_path / "o"
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1", "b": "2"}, command="synth")])
    (out / "b").write_text("the user's own content now", encoding="utf-8")
    (out / "c").write_text("mine", encoding="utf-8")
    doc = json.loads((out / fsio.MANIFEST).read_text(encoding="utf-8"))
    doc["commands"]["synth"].append("c")  # a copied or crafted entry, no digest
    (out / fsio.MANIFEST).write_text(json.dumps(doc), encoding="utf-8")
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1"}, command="synth")])
    assert (out / "b").read_text(encoding="utf-8") == "the user's own content now"
    assert (out / "c").read_text(encoding="utf-8") == "mine"


def test_a_stale_file_hshc_wrote_is_still_removed(tmp_path):
    out = tmp_path / "o"
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1", "sub/b": "2"}, command="synth")])
    fsio.publish_set([fsio.OutputGroup(out, {"a": "1"}, command="synth")])
    assert not (out / "sub/b").exists() and (out / "a").read_text(encoding="utf-8") == "1"


def test_a_second_run_waits_for_the_folder_lock_and_both_succeed(tmp_path):
    out = tmp_path / "o"
    fsio.publish_set([fsio.OutputGroup(out, {"a": "0"}, command="synth")])
    entered, release = threading.Event(), threading.Event()
    waits: list[str] = []

    def slow():
        entered.set()
        release.wait(30)
        yield b"first"

    first = threading.Thread(
        target=fsio.publish_set, args=([fsio.OutputGroup(out, {"a": slow}, command="synth")],)
    )
    first.start()
    entered.wait(30)

    def second() -> None:
        fsio.publish_set(
            [fsio.OutputGroup(out, {"b": "second"}, command="simulate")], wait=waits.append
        )

    t2 = threading.Thread(target=second)
    t2.start()
    while not waits and t2.is_alive():  # the second run reports that it waits
        t2.join(0.01)
    assert waits and "another hshc run is writing into this folder" in waits[0]
    assert str(out) in waits[0]
    release.set()
    first.join(30)
    t2.join(30)
    assert (out / "a").read_text(encoding="utf-8") == "first"
    assert (out / "b").read_text(encoding="utf-8") == "second"
    assert not [p for p in out.iterdir() if p.name.startswith(fsio.STAGE_PREFIX)]


def test_two_processes_into_one_out_both_succeed(tmp_path):
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "hshc.cli", "-q", "synth", str(REPO / FACTORY), "--out", str(out)]
    procs = [subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errs = [p.communicate(timeout=300)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert (out / "report.txt").is_file()


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' not installed")
def test_diagram_vrml_writes_nothing_into_the_working_folder(project, tmp_path):
    before = sorted(p.name for p in project.iterdir())
    r = run("diagram", "models/factory/m1.yaml", "--format", "vrml", "--out", tmp_path / "m1.wrl")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "m1.wrl").stat().st_size > 0
    assert sorted(p.name for p in project.iterdir()) == before


# ------------------------------------------------------------------ class 2
EVIL = '<img src=x onerror="window.__pwned=(window.__pwned||0)+1">"\'&'


def _hostile_replay(tmp_path: Path) -> tuple[Path, dict]:
    """A replay page of a short real run whose every text from a model, a file name or a
    scenario is :data:`EVIL` (a supervisor named after its file, a robot, events,
    modes, states, the scenario's name)."""
    pytest.importorskip("pybullet")
    from hshc.sim.outputs import replay
    from hshc.sim.runner import simulate
    from hshc.sim.scenario import load_scenario

    res = simulate(load_scenario(REPO / "scenarios" / "case1.yaml"), max_time=2.0)
    data = replay.replay_data(res, graphviz=True)
    data["scenario"] = EVIL
    for k, r in enumerate(data["robots"]):
        r["name"] = f"{EVIL}r{k}"
        r["mode"] = [EVIL] * len(r["mode"])
    for k, s in enumerate(data["supervisors"]):
        s["name"] = f"{EVIL}s{k}"
        s["layout"] = EVIL
        s["states"] = [EVIL] * len(s["states"])
        s["disabled"] = [[EVIL] for _ in s["disabled"]]
        s["svg"] = replay.supervisor_svg(res.supervisors[k].renamed(EVIL))[0]
    for e in data["events"]:
        e.update(robot=EVIL, event=EVIL, mode=EVIL, deciders=[EVIL])
    page = tmp_path / "replay.html"
    page.write_text(replay._page(data), encoding="utf-8")
    return page, data


def test_replay_escapes_names_from_models_and_files_in_a_real_browser(tmp_path):
    page, data = _hostile_replay(tmp_path)
    import test_sim_replay as browser_test

    with browser_test.opened(page) as (tab, errors):
        assert tab.evaluate("window.__pwned") is None  # no handler ran
        assert tab.evaluate("document.querySelectorAll('img').length") == 0
        heads = tab.eval_on_selector_all("#sups h2", "hs => hs.map(h => h.textContent)")
        assert f"{EVIL}s0 ({EVIL})" in heads  # shown as text
        cells = tab.eval_on_selector_all("#log td", "ts => ts.map(t => t.textContent)")
        assert EVIL in cells
        assert tab.title() == f"{EVIL}: replay"
        assert not errors, errors
    assert data["events"], "the run fired no event: the log part tested nothing"


@pytest.mark.parametrize("graphviz", [True, False])
def test_supervisor_drawings_escape_the_names(graphviz):
    pytest.importorskip("pybullet")
    from hshc.des.automaton import Automaton
    from hshc.sim.outputs.replay import supervisor_svg

    A = Automaton.from_lists(
        EVIL, [EVIL, "q"], [EVIL], [(EVIL, EVIL, "q")], EVIL, marked=["q"], controllable=[EVIL]
    )
    svg, _ = supervisor_svg(A, graphviz)
    assert "<img" not in svg and 'onerror="' not in svg


def test_replay_templates_escape_every_interpolated_text():
    """Without a browser: every ``${...}`` that reaches ``innerHTML`` in the page's script
    goes through ``esc()``, except numbers (``fmt``), the drawing (``s.svg``, itself
    escaped, see the next test) and constant words."""
    import re

    from hshc.sim.outputs.replay import JS

    safe = {"fmt(e.t)", "s.svg", "e.controllable ? 'c' : 'u'"}
    safe.add("e.controllable ? 'controllable' : 'uncontrollable'")
    for block in re.findall(r"innerHTML = (.*?);\n", JS, re.S):
        for expr in re.findall(r"\$\{(.*?)\}", block):
            assert expr.startswith("esc(") or expr in safe, expr


def _campaign_module():
    import importlib

    for name in ("hshc.campaign", "hshc.sim.campaign"):
        try:
            return importlib.import_module(name)
        except ImportError:
            continue
    pytest.skip("no campaign module")


def test_campaign_md_escapes_the_description():
    pytest.importorskip("pydantic")
    mod = _campaign_module()
    f = mod.load_campaign(REPO / "campaigns" / "smoke.yaml")
    md = mod.campaign_md([], f.model_copy(update={"description": EVIL + " [x](javascript:f())"}))
    assert "<img" not in md and "](javascript:" not in md


def test_md_text_makes_markup_plain_text():
    from hshc.export.markdown import md_text

    out = md_text(EVIL + " **b** [x](javascript:f()) | c\nd", cell=True)
    assert "<img" not in out and "**" not in out and "](" not in out
    assert "\n" not in out and " | " not in out


# ------------------------------------------------------------------ class 12
@pytest.mark.parametrize(
    "value", ["1_0", "\u0661", "\uff12", "nan", "inf", "-infinity", "1_0.5", "0x2", "2 3"]
)
def test_a_parameter_override_takes_ascii_numbers_only(tmp_path, value):
    out = tmp_path / "o"
    r = run("synth", REPO / "models/field_team.yaml", "-p", f"n_ugv={value}", "--out", out)
    assert r.exit_code == 2, r.output
    assert f"parameter override n_ugv={value!r}: expected a number" in r.output
    assert "field_team.yaml:24:" in r.output  # located at the parameter


def test_parameter_numbers_still_parse():
    from hshc.model.system import _coerce

    assert [_coerce(v) for v in ("3", "+2", "-1", "0.5", ".5", "1e3", "2.", "TRUE")] == [
        3,
        2,
        -1,
        0.5,
        0.5,
        1000.0,
        2.0,
        True,
    ]


def test_a_count_of_zero_is_reported_where_the_group_is_bound(tmp_path):
    r = run("synth", REPO / "models/field_team.yaml", "-p", "n_ugv=0", "--out", tmp_path / "o")
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert lines[0].startswith(f"{REPO / 'models/field_team.yaml'}:33:") or lines[0].startswith(
        "models/field_team.yaml:33:"
    ), r.output
    assert "group 'ugv', which has none (its count n_ugv = 0, line 28)" in lines[0]
    assert "shares no event" not in r.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", ["simulate", "campaign"])
@pytest.mark.parametrize("kind", ["device", "fifo", "folder"])
def test_a_special_file_given_to_simulate_or_campaign_is_named_as_such(tmp_path, command, kind):
    target = tmp_path / "in.yaml"
    if kind == "device":
        _device(target)
    elif kind == "fifo":
        os.mkfifo(target)
    else:
        target.mkdir()
    r = run(command, target, "--out", tmp_path / "o")
    assert r.exit_code == 2, r.output
    want = {"device": "is a device", "fifo": "is a FIFO", "folder": "is a folder"}[kind]
    assert f"{target}: {want}" in r.output and "no such file" not in r.output


# ------------------------------------------------------------------ class 6 (.gen part)
def _gen_with_events(path: Path, n: int, extra: str = "") -> Path:
    events = " ".join(f"e{i}" for i in range(n)) + extra
    path.write_text(
        f'<Generator name="B" ftype="System">\n<Alphabet> {events} </Alphabet>\n'
        "<States> a </States>\n<TransRel> a e0 a </TransRel>\n"
        "<InitStates> a </InitStates>\n<MarkedStates> a </MarkedStates>\n</Generator>\n",
        encoding="utf-8",
    )
    return path


def test_a_gen_with_too_many_events_is_a_located_error_naming_the_file(tmp_path):
    from hshc.des.automaton import MAX_EVENTS

    gen = _gen_with_events(tmp_path / "big.gen", MAX_EVENTS + 10)
    r = run("validate", gen)
    assert r.exit_code == 2, r.output
    col = len("<Alphabet> ") + len(" ".join(f"e{i}" for i in range(MAX_EVENTS))) + 2
    assert f"{gen}:2:{col}: more than {MAX_EVENTS} events" in r.output, r.output[:300]


def test_the_gen_duplicate_event_check_is_linear(tmp_path, monkeypatch):
    """The duplicate check costs about one comparison per event, not a scan of the
    events so far (300 k events took more than 200 s): counted, not timed."""
    from hshc.export import gen as genmod

    compares = 0

    class Name(str):
        __hash__ = str.__hash__

        def __eq__(self, other: object) -> bool:
            nonlocal compares
            compares += 1
            return str.__eq__(self, other)

    real = genmod._unescape
    monkeypatch.setattr(genmod, "_unescape", lambda t: Name(real(t)))
    n = 3000
    A = genmod.read_gen(_gen_with_events(tmp_path / "g.gen", n).read_text(encoding="utf-8"))
    assert A.n_events == n
    assert compares < 10 * n, compares  # a scan of the list so far: n * n / 2
    monkeypatch.undo()
    r = run("validate", _gen_with_events(tmp_path / "d.gen", 3, " e1"))
    assert r.exit_code == 2 and "d.gen:2:" in r.output and "duplicate event 'e1'" in r.output


# ------------------------------------------------------------------ class 10
def _names_automaton(name: str, events: list[str], states: list[str]):
    from hshc.des.automaton import Automaton

    a, b = states
    e, f = events
    return Automaton.from_lists(
        name, states, events, [(a, e, b), (b, f, a), (b, e, b)], a, marked=[a], controllable=[e]
    )


_NAME = __import__("hypothesis").strategies.text(
    alphabet=__import__("hypothesis").strategies.characters(
        blacklist_categories=("Cs",)  # lone surrogates are not text
    ),
    min_size=1,
    max_size=12,
)


def _two(names):
    return names.filter(lambda p: p[0] != p[1])


@pytest.mark.parametrize("name", ["Transitions", "State size", "Marker states:", "Vocal states"])
def test_an_automaton_named_like_an_ads_header_loads_back(tmp_path, name):
    """Found by the property test below: the name line of an automaton called
    ``Transitions`` was read as the transitions header, and the file did not load."""
    from hshc.export import read_ads, write_ads

    A = _names_automaton(name, ["0", "00"], ["0", "00"])
    (tmp_path / "a.ads").write_text(write_ads(A), encoding="utf-8")
    B = read_ads(tmp_path / "a.ads")
    assert (B.name, B.n_transitions, B.n_states) == (name, A.n_transitions, A.n_states)


def test_names_with_quotes_entities_and_controls_load_back_from_every_output(tmp_path):
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from hshc.export import read_ads, read_gen, write_ads, write_gen
    from hshc.export.yamlfmt import event_names, identifier_names, write_yaml
    from hshc.model import load_automaton

    folder = tmp_path / "f"
    folder.mkdir()

    @settings(max_examples=150, deadline=None)
    @given(_NAME, _two(st.tuples(_NAME, _NAME)), _two(st.tuples(_NAME, _NAME)))
    def check(name, events, states):
        A = _names_automaton(name, list(events), list(states))
        G = read_gen(write_gen(A))  # .gen: every name exactly
        assert (G.name, list(G.events), G.state_names) == (A.name, list(A.events), A.state_names)
        assert G.transitions() == A.transitions()
        (folder / "a.yaml").write_text(write_yaml(A), encoding="utf-8")
        Y = load_automaton(folder / "a.yaml")  # YAML: loads, names made valid
        assert list(Y.events) == event_names(list(A.events))
        assert list(Y.state_names) == identifier_names(list(A.state_names))
        assert Y.n_transitions == A.n_transitions
        (folder / "a.ads").write_text(write_ads(A), encoding="utf-8")
        assert read_ads(folder / "a.ads").n_transitions == A.n_transitions

    check()


def test_synth_outputs_from_a_gen_with_entity_names_validate(tmp_path):
    plant = tmp_path / "p.gen"
    plant.write_text(
        '<Generator name="P&amp;Q" ftype="System">\n'
        '<Alphabet> "a&lt;b" +C+ "c&quot;d" "e f" </Alphabet>\n'
        '<States> "x&quot;y" "z&amp;w" </States>\n'
        '<TransRel> "x&quot;y" "a&lt;b" "z&amp;w"  "z&amp;w" "c&quot;d" "x&quot;y"\n'
        '"z&amp;w" "e f" "z&amp;w" </TransRel>\n'
        '<InitStates> "x&quot;y" </InitStates>\n<MarkedStates> "x&quot;y" </MarkedStates>\n'
        "</Generator>\n",
        encoding="utf-8",
    )
    spec = tmp_path / "s.gen"
    spec.write_text(plant.read_text(encoding="utf-8").replace("P&amp;Q", "S&lt;1"))
    out = tmp_path / "o"
    r = run("synth", "--plant", plant, "--spec", spec, "--out", out)
    assert r.exit_code == 0, r.output
    written = sorted(p for p in out.iterdir() if p.suffix in (".yaml", ".gen", ".ads"))
    assert [p.name for p in written] == ["SUPER.ads", "SUPER.gen", "SUPER.yaml"]
    for p in written:
        v = run("validate", p)
        assert v.exit_code == 0, v.output
    from hshc.export import read_gen

    assert list(read_gen(out / "SUPER.gen").events) == ["a<b", 'c"d', "e f"]
    assert 'description: "a<b"' in (out / "SUPER.yaml").read_text(encoding="utf-8")


# ------------------------------------------------------------------ class 9
def _repo(project: Path) -> Path:
    git(project, "init", "-q", "-b", "main")
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "base")
    return project


def test_review_reads_files_marked_export_ignore(project):
    _repo(project)
    (project / ".gitattributes").write_text(
        "specs/** export-ignore\nmodels/factory/m2.yaml export-ignore\n", encoding="utf-8"
    )
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "attributes")
    r = run("review", "HEAD~1", "HEAD", FACTORY, "-f", "text")
    assert r.exit_code == 0, r.output  # git archive left the specs out: "no such file"
    assert "no such file" not in r.output


def test_review_reads_the_committed_bytes_not_export_subst(project):
    _repo(project)
    spec = project / "specs/factory/buffer.yaml"
    spec.write_text(
        spec.read_text(encoding="utf-8").replace("kind:", "# $Format:%H$\nkind:", 1),
        encoding="utf-8",
    )
    git(project, "commit", "-q", "-am", "a comment")
    (project / ".gitattributes").write_text("*.yaml export-subst\n", encoding="utf-8")
    git(project, "add", ".")
    git(project, "commit", "-q", "-m", "attributes")
    from hshc.review.sources import open_tree

    committed = subprocess.run(
        ["git", "-C", str(project), "show", "HEAD:specs/factory/buffer.yaml"],
        capture_output=True,
        check=True,
    ).stdout
    with open_tree("HEAD", project) as tree:
        assert (tree.root / "specs/factory/buffer.yaml").read_bytes() == committed
    assert b"$Format:%H$" in committed


def test_review_does_not_read_a_submodule(project, tmp_path):
    _repo(project)
    head = (
        subprocess.run(
            ["git", "-C", str(project), "rev-parse", "HEAD"], capture_output=True, check=True
        )
        .stdout.decode()
        .strip()
    )
    git(project, "update-index", "--add", "--cacheinfo", f"160000,{head},vendor")
    git(project, "commit", "-q", "-m", "a submodule")
    from hshc.review.sources import open_tree

    with open_tree("HEAD", project) as tree:
        assert (tree.root / "vendor").is_dir() and not list((tree.root / "vendor").iterdir())
        assert (tree.root / FACTORY).is_file()
    r = run("review", "HEAD~1", "HEAD", FACTORY, "-f", "text")
    assert r.exit_code == 0, r.output


def test_review_passes_git_s_own_refusal_through(project, tmp_path, monkeypatch):
    _repo(project)
    if os.geteuid() != 0:
        pytest.skip("changing the repository's owner needs root")
    os.chown(project / ".git", 12345, 12345)  # not ours: git refuses (safe.directory)
    monkeypatch.setenv("GIT_CONFIG_GLOBAL", str(tmp_path / "empty.gitconfig"))
    monkeypatch.setenv("GIT_CONFIG_NOSYSTEM", "1")
    probe = subprocess.run(["git", "-C", str(project), "status"], capture_output=True)
    if probe.returncode == 0:
        pytest.skip("this git does not refuse a repository of another owner")
    r = run("review", "HEAD~1", "HEAD", FACTORY, "-f", "text")
    assert r.exit_code == 2, r.output
    assert "dubious ownership" in r.output and "safe.directory" in r.output
    assert "not in a git repository" not in r.output


# ------------------------------------------------------------------ class 11
def _shared_u_team():
    """G1 (``a``, ``b`` controllable; ``u`` uncontrollable into a dead end) and G3, which
    shares ``u`` but never takes it: locally S1 must disable ``a`` (u could follow), in
    the team u never happens.  Not a product system, so the theorem does not apply, and
    modular != centralized.  Two identical robots r1, r2 give the symmetry method a
    group to reduce."""
    from hshc.des.automaton import Automaton
    from hshc.synthesis.results import SpecInput

    G1 = Automaton.from_lists(
        "g1", ["0", "1", "2"], ["a", "b", "u"],
        [("0", "a", "1"), ("1", "b", "0"), ("1", "u", "2")], "0", ["0"], ["a", "b"],
    )  # fmt: skip
    G3 = Automaton.from_lists("g3", ["0"], ["u", "c"], [("0", "c", "0")], "0", ["0"], ["c"])
    R = [
        Automaton.from_lists(
            f"r{k}",
            ["0", "1"],
            [f"r{k}.d"],
            [("0", f"r{k}.d", "1"), ("1", f"r{k}.d", "0")],
            "0",
            ["0"],
            [f"r{k}.d"],
        )  # fmt: skip
        for k in (1, 2)
    ]
    H1 = Automaton.from_lists(
        "h1", ["h"], ["a", "b"], [("h", "a", "h"), ("h", "b", "h")], "h", ["h"], ["a", "b"]
    )
    return [G1, G3, *R], [SpecInput("H1", H1)]


@pytest.mark.parametrize("method", ["explicit", "symmetric"])
def test_the_theorem_is_not_cited_on_a_plant_with_a_shared_uncontrollable_event(method):
    from hshc.synthesis import modular
    from hshc.synthesis.report import report_text, synthesis_json

    comps, specs = _shared_u_team()
    res = modular("shared_u", comps, specs, method=method)
    assert res.nonconflicting is True and res.modular_equals_centralized is False
    eq = [c for c in res.checks if c.name == "modular = centralized"]
    assert [c.holds for c in eq] == [False], [c.method for c in eq]
    assert not any(c.method.startswith("theorem") for c in res.checks)
    assert synthesis_json(res)["modular_equals_centralized"] is False
    assert "theorem" not in report_text(res)


@pytest.mark.parametrize("method", ["explicit", "symmetric"])
def test_without_the_centralized_supervisor_the_equality_is_not_claimed(method):
    from hshc.synthesis import modular

    comps, specs = _shared_u_team()
    res = modular("shared_u", comps, specs, method=method, centralized=False)
    assert res.modular_equals_centralized is None
    assert not any(c.method.startswith("theorem") for c in res.checks)


def test_the_theorem_is_cited_where_its_condition_was_checked():
    from hshc.model import load_system
    from hshc.synthesis import synthesize

    res = synthesize(load_system(REPO / "models/field_team.yaml"), mode="modular")
    cited = [c for c in res.checks if c.method.startswith("theorem")]
    assert len(cited) == 1 and cited[0].holds is True
    assert "condition checked" in cited[0].method and "product system" in cited[0].method


@pytest.fixture(scope="module")
def team3():
    """The paper's field team at N=3, by the explicit and by the symmetry method."""
    from hshc.model import load_system
    from hshc.synthesis import synthesize

    s = load_system(REPO / "models/field_team.yaml", {"n_ugv": 3})
    return (
        synthesize(s, mode="modular", method="explicit"),
        synthesize(s, mode="modular", method="symmetric"),
    )


def test_synthesis_json_supervisor_sizes_are_the_team_s_whichever_method(team3):
    import jsonschema

    from hshc.synthesis.report import synthesis_json
    from hshc.synthesis.schema import synthesis_schema

    explicit, symmetric = (synthesis_json(r) for r in team3)
    for doc in (explicit, symmetric):
        jsonschema.Draft202012Validator(synthesis_schema()).validate(doc)
    size = {s["name"]: (s["states"], s["transitions"]) for s in explicit["supervisors"]}
    assert {s["name"]: (s["states"], s["transitions"]) for s in symmetric["supervisors"]} == size
    b3 = next(s for s in symmetric["supervisors"] if s["name"] == "S_B3")
    assert (b3["states"], b3["transitions"]) == (138, 1140)  # the team's
    assert b3["quotient"] == {"states": 40, "transitions": 230}  # what S_B3.* hold
    assert all(s["quotient"] is None for s in explicit["supervisors"])


def test_checks_without_a_group_are_not_labelled_symmetry_reduction(team3):
    _explicit, symmetric = team3
    for c in symmetric.checks:
        if c.subject in ("K_A1", "K_A2", "S_A1", "S_A2"):  # the UAV alone
            assert not c.method.startswith("symmetry"), (c.subject, c.method)
    assert any(c.method.startswith("symmetry") for c in symmetric.checks if c.subject == "K_B3")
