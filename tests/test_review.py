"""``hshc review``: behaviour differences of spec changes, witnesses, verdicts, exit codes.

The issue's three cases on copies of the factory example (an edit that allows a new
event sequence shows exactly that sequence; semantically equal edits report no change;
a conflicting spec exits 1), git-revision mode on a temporary repository, bad input
(exit 2, no traceback), and property tests of the witness search against brute force.
"""

from __future__ import annotations

import itertools
import re
import shutil
from pathlib import Path

import pytest
from builders import git
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import automata
from typer.testing import CliRunner

from hshc.cli import app
from hshc.des import Automaton, is_sublanguage, language_equal
from hshc.review import (
    COMMENT_MARKER,
    ReviewInputError,
    difference,
    new_strings,
    review,
    review_markdown,
    review_text,
)

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data" / "review"
SYSTEM = "models/factory/factory.yaml"
BUFFER = "specs/factory/buffer.yaml"


def run(*args: str):
    return CliRunner().invoke(app, ["review", *args])


# ------------------------------------------------------------------ fixtures
def factory_copy(dest: Path) -> Path:
    """The factory example (system, plants, spec, policies) under ``dest``."""
    for sub in ("models/factory", "specs/factory"):
        shutil.copytree(ROOT / sub, dest / sub)
    return dest


@pytest.fixture
def pair(tmp_path: Path) -> tuple[Path, Path]:
    return factory_copy(tmp_path / "base"), factory_copy(tmp_path / "head")


def edit(root: Path, rel: str, old: str, new: str, count: int = 1) -> None:
    p = root / rel
    text = p.read_text()
    assert text.count(old) == count, f"{old!r} occurs {text.count(old)} times in {rel}"
    p.write_text(text.replace(old, new))


TWO_SLOTS = (
    "  - {from: full, event: m2.start, to: empty}\n",
    "  - {from: full, event: m2.start, to: empty}\n"
    "  - {from: full, event: m1.finish, to: full2}\n"
    "  - {from: full2, event: m2.start, to: full}\n",
)


def two_slot_buffer(root: Path) -> None:
    """Buffer capacity 1 -> 2: M1 may now start again while one part waits."""
    edit(root, BUFFER, "  - {name: full}\n", "  - {name: full}\n  - {name: full2}\n")
    edit(root, BUFFER, *TWO_SLOTS)


def add_starve(root: Path) -> None:
    """Add the Starve spec, which conflicts with Buffer."""
    shutil.copy(DATA / "starve.yaml", root / "specs/factory/starve.yaml")
    edit(
        root,
        SYSTEM,
        "bind: {m1: m1, m2: all}}\n",
        "bind: {m1: m1, m2: all}}\n"
        "  - {name: Starve, file: ../../specs/factory/starve.yaml, bind: {m1: m1, m2: all}}\n",
    )


# ------------------------------------------------------------------ issue: new sequence
def test_edit_allowing_a_new_sequence_shows_exactly_that_sequence(pair):
    base, head = pair
    two_slot_buffer(head)
    r = review(str(base), str(head), k=1)
    assert r.behaviour.allowed == [("m1.start", "m1.finish", "m1.start")]
    assert r.behaviour.forbidden == [] and r.behaviour.no_longer_completes == []
    (spec,) = r.changed_specs
    assert spec.name == "Buffer" and spec.status == "changed" and spec.spec_changed
    assert spec.behaviour.allowed == [("m1.start", "m1.finish", "m1.start")]
    assert (spec.base.spec.n_states, spec.head.spec.n_states) == (2, 3)
    assert r.exit_code == 0 and r.regressions == []


def test_new_sequence_in_markdown_and_text(pair):
    base, head = pair
    two_slot_buffer(head)
    res = run(str(base), str(head), "-k", "2")
    assert res.exit_code == 0, res.output
    md = res.output
    assert md.startswith(COMMENT_MARKER + "\n")
    assert "| Buffer | POL1, POL2 | changed | 2 → 3 | 8 → 14 | — | yes |" in md
    assert (
        "**Allowed now, forbidden before (shortest 2):**\n- `m1.start m1.finish m1.start`\n"
        "- `m1.start m1.breakdown m1.repair m1.start m1.finish m1.start`\n" in md
    )
    assert "**Forbidden now, allowed before: none**" in md
    assert (
        "### Buffer (POL1, POL2): changed\n\n"
        "- POL1: An M2 machine may start only when the buffer holds a part.\n"
        "- POL2: M1 may not put a part into a full buffer.\n" in md
    )
    txt = run(str(base), str(head), "-k", "1", "--format", "text").output
    assert "Allowed now, forbidden before (shortest 1):\n      m1.start m1.finish m1.start\n" in txt
    assert "Buffer [POL1, POL2]: changed, behaviour change: yes" in txt


def test_reverse_direction_lists_the_sequence_as_forbidden(pair):
    base, head = pair
    two_slot_buffer(base)
    r = review(str(base), str(head), k=1)
    assert r.behaviour.forbidden == [("m1.start", "m1.finish", "m1.start")]
    assert r.behaviour.allowed == []


# ------------------------------------------------------------------ issue: no semantic change
def test_renaming_reordering_reformatting_reports_no_behaviour_change(pair):
    base, head = pair
    (head / BUFFER).write_text(
        "# reformatted: block style, other state names and order, transitions reversed\n"
        "kind: specification\nname: Buffer\n"
        "description: 'A one-slot buffer, said differently.'\n"
        "policies:\n  - POL1\n  - POL2\n"
        "events:\n  - m2.start\n  - m1.finish\n"
        "states:\n"
        "  - name: occupied\n"
        "  - name: vacant\n    marked: true\n    initial: true\n"
        "transitions:\n"
        "  - from: occupied\n    event: m2.start\n    to: vacant\n"
        "  - {from: vacant,   event: m1.finish, to: occupied}\n"
    )
    edit(head, "models/factory/m1.yaml", "idle", "waiting", count=4)
    m1 = (head / "models/factory/m1.yaml").read_text().splitlines(keepends=True)
    i = next(n for n, line in enumerate(m1) if line.startswith("transitions:"))
    (head / "models/factory/m1.yaml").write_text("".join(m1[: i + 1] + m1[i + 1 :][::-1]))
    res = run(str(base), str(head))
    assert res.exit_code == 0, res.output
    assert "**No behaviour change**" in res.output
    assert "No specification changed (1 compared)." in res.output
    assert "### Buffer" not in res.output
    r = review(str(base), str(head))
    assert not r.behaviour.changed and r.changed_specs == [] and r.regressions == []


def test_redundant_state_changes_sizes_but_not_behaviour(pair):
    base, head = pair
    edit(head, BUFFER, "  - {name: full}\n", "  - {name: full}\n  - {name: empty2, marked: true}\n")
    edit(
        head,
        BUFFER,
        "  - {from: full, event: m2.start, to: empty}\n",
        "  - {from: full, event: m2.start, to: empty2}\n"
        "  - {from: empty2, event: m1.finish, to: full}\n",
    )
    r = review(str(base), str(head))
    assert r.head.system.specs[0].automaton.n_states == 3
    assert not r.behaviour.changed and r.changed_specs == []
    assert r.specs[0].status == "unchanged"


def test_policy_change_is_listed_without_behaviour_change(pair):
    base, head = pair
    edit(head, BUFFER, "policies: [POL1, POL2]", "policies: [POL1]")
    r = review(str(base), str(head))
    (s,) = r.changed_specs
    assert s.status == "changed" and not s.behaviour.changed and not r.behaviour.changed
    md = review_markdown(r)
    assert "- policies: POL1, POL2 → POL1" in md and "**No behaviour change**" in md


# ------------------------------------------------------------------ issue: conflicting
def test_conflicting_supervisors_exit_1_and_say_so(pair):
    base, head = pair
    add_starve(head)
    res = run(str(base), str(head))
    assert res.exit_code == 1, res.output
    md = res.output
    assert "> **A verdict regressed** (exit code 1):\n> - nonconflicting: yes → no\n" in md
    assert "| nonconflicting | yes | no |" in md
    assert "| Starve | POL1 | added | - → 2 | - → 7 | controllable no | yes |" in md
    txt = run(str(base), str(head), "-f", "text").output
    assert "VERDICT REGRESSED (exit code 1):\n  nonconflicting: yes -> no\n" in txt
    r = review(str(base), str(head))
    assert "nonconflicting: yes -> no" in r.regressions
    assert "modular = centralized: yes -> no" in r.regressions
    # each supervisor alone is fine: the regression is the conflict, not a spec
    assert all(v.after for s in r.specs for v in s.verdicts if v.label.startswith("supervisor"))


def test_removing_the_conflicting_spec_exits_0(pair):
    base, head = pair
    add_starve(base)
    res = run(str(base), str(head), "-f", "text")
    assert res.exit_code == 0, res.output
    r = review(str(base), str(head))
    (s,) = [s for s in r.specs if s.name == "Starve"]
    assert s.status == "removed" and s.head is None
    # without Starve, M1 may start first again (Starve disabled it: m1.finish follows)
    assert s.behaviour.allowed[0] == ("m1.start",)
    assert r.behaviour.changed and not r.regressions


def test_empty_supervisor_regresses(pair):
    base, head = pair
    # M1 may never finish: the only way to complete is to never start, so supcon is
    # not empty; but unmarking the initial state leaves no marked string at all.
    edit(
        head,
        BUFFER,
        "  - {name: empty, initial: true, marked: true}",
        "  - {name: empty, initial: true}",
    )
    r = review(str(base), str(head))
    assert "Buffer: supervisor non-empty: yes -> no" in r.regressions
    assert "supervised system non-empty: yes -> no" in r.regressions
    assert r.exit_code == 1
    assert r.behaviour.forbidden == [()]  # the head's supervised system has no string at all


def test_mode_switch_to_monolithic_keeps_behaviour(pair):
    base, head = pair
    edit(head, SYSTEM, "synthesis: {mode: modular}", "synthesis: {mode: monolithic}")
    r = review(str(base), str(head))
    assert not r.behaviour.changed and r.exit_code == 0
    assert [(v.label, v.before, v.after) for v in r.verdicts] == [
        ("modular = centralized", True, None)
    ]


def test_plant_changes_are_reported_per_component(pair):
    base, head = pair
    edit(
        head,
        "models/factory/m1.yaml",
        "  - {from: down, event: repair, to: idle}\n",
        "  - {from: down, event: repair, to: idle}\n  - {from: idle, event: breakdown, to: down}\n",
    )
    edit(
        head,
        "models/factory/m1.yaml",
        "{name: repair, controllable: true",
        "{name: repair, controllable: false",
    )
    edit(head, SYSTEM, "parameters: {n_m2: 1}", "parameters: {n_m2: 2}")
    r = review(str(base), str(head), k=1)
    got = {c.name: c for c in r.changed_components}
    assert sorted(got) == ["m1", "m2_2"] and got["m2_2"].status == "added"
    assert got["m1"].behaviour.allowed == [("m1.breakdown",)]
    assert got["m1"].behaviour.forbidden == []
    assert got["m1"].controllability == [("m1.repair", True, False)]
    md = review_markdown(r)
    assert (
        "### Plant component `m1`: changed\n\n- 3 states, 4 transitions → 3 states, "
        "5 transitions\n- m1.repair: controllable → uncontrollable\n" in md
    )
    assert "### Plant component `m2_2`: added" in md
    edit(head, "models/factory/m1.yaml", "  - {from: idle, event: breakdown, to: down}\n", "")
    edit(
        head,
        "models/factory/m1.yaml",
        """  - {name: repair,""",
        "  - {name: idle_ping, controllable: true}\n  - {name: repair,",
    )
    c = next(c for c in review(str(base), str(head)).components if c.name == "m1")
    # a new event that never occurs: same strings, but now m1 takes part in it
    assert c.status == "changed" and c.behaviour.allowed == c.behaviour.forbidden == []
    assert "- events: +m1.idle_ping\n" in review_markdown(review(str(base), str(head)))
    assert "m1.repair: controllable -> uncontrollable" in review_text(r)


def test_parameter_override_applies_to_both_versions(pair):
    base, head = pair
    two_slot_buffer(head)
    r = review(str(base), str(head), parameters={"n_m2": "2"}, k=1)
    assert [c.name for c in r.head.result.components] == ["m1", "m2_1", "m2_2"]
    assert r.behaviour.allowed == [("m1.start", "m1.finish", "m1.start")]


def test_output_is_deterministic(pair):
    base, head = pair
    two_slot_buffer(head)
    add_starve(head)
    r1, r2 = review(str(base), str(head)), review(str(base), str(head))
    assert review_markdown(r1) == review_markdown(r2)
    assert review_text(r1) == review_text(r2)
    names = [s.name for s in r1.specs]
    assert names == sorted(names)


# ------------------------------------------------------------------ git revisions
@pytest.fixture
def repo(tmp_path: Path) -> Path:
    r = factory_copy(tmp_path / "repo")
    git(r, "init", "-q", "-b", "main")
    git(r, "add", ".")
    git(r, "commit", "-q", "-m", "base")
    two_slot_buffer(r)
    git(r, "commit", "-q", "-am", "two slots")
    return r


def test_git_revisions(repo):
    res = run("HEAD~1", "HEAD", SYSTEM, "--repo", str(repo), "-k", "1", "-f", "text")
    assert res.exit_code == 0, res.output
    assert f"base HEAD~1 (HEAD~1:{SYSTEM}) -> head HEAD (HEAD:{SYSTEM})" in res.output
    assert "      m1.start m1.finish m1.start\n" in res.output


def test_git_finds_the_only_system_file_and_mixes_with_a_folder(repo):
    res = run("main~1", "main", "--repo", str(repo), "-k", "1")  # no PATH: discovered
    assert res.exit_code == 0, res.output
    assert f"(`main~1:{SYSTEM}`)" in res.output
    # a revision against the working tree (a folder): the uncommitted edit shows
    edit(repo, BUFFER, "policies: [POL1, POL2]", "policies: [POL2]")
    r = review("HEAD", str(repo), SYSTEM, repo=str(repo))
    assert [s.policies for s in r.changed_specs] == [("POL1", "POL2")]
    assert not r.behaviour.changed


def test_a_file_against_a_revision_uses_its_path_in_the_repository(repo):
    edit(repo, BUFFER, "policies: [POL1, POL2]", "policies: [POL2]")  # uncommitted
    res = run("HEAD", str(repo / SYSTEM), "--repo", str(repo), "-f", "text")
    assert res.exit_code == 0, res.output
    assert f"base HEAD (HEAD:{SYSTEM}) -> head" in res.output
    assert "policies: POL1, POL2 -> POL2" in res.output


def test_git_invalid_model_names_the_revision_not_the_temp_folder(repo):
    edit(repo, BUFFER, "to: full2}", "to: nowhere}")
    git(repo, "commit", "-q", "-am", "broken")
    res = run("HEAD~1", "HEAD", SYSTEM, "--repo", str(repo))
    assert res.exit_code == 2
    assert re.search(r"HEAD:specs/factory/buffer\.yaml:\d+:\d+: .*'nowhere'", res.output)
    assert "hshc-review-" not in res.output and "Traceback" not in res.output


# ------------------------------------------------------------------ bad input: exit 2
def test_bad_inputs_exit_2(repo, tmp_path):
    cases = [
        (
            ["nosuchrev", "HEAD", SYSTEM, "--repo", str(repo)],
            "'nosuchrev' is neither a file or folder nor a git revision of",
        ),
        (
            ["HEAD~1", "HEAD", "models/nope.yaml", "--repo", str(repo)],
            "HEAD:models/nope.yaml: no such file",
        ),
        (
            ["HEAD", "HEAD", SYSTEM, "--repo", str(tmp_path / "base0")],
            "is not a file or folder, and",
        ),
        ([str(repo), str(repo), "-p", "n_m2"], "--param 'n_m2': expected NAME=VALUE"),
        ([str(repo), str(repo), "-f", "html"], "'html' is not one of 'markdown', 'text'"),
        ([str(repo), str(repo), "-k", "-1"], "--witnesses -1: expected a number >= 0"),
        ([str(repo), str(repo), "-p", "n_m2=zero"], "n_m2"),
        ([str(repo / "models"), str(repo / "specs")], "no 'kind: system' file found"),
        ([str(repo / SYSTEM), str(repo / SYSTEM), SYSTEM], "is for folders and revisions"),
    ]
    (tmp_path / "base0").mkdir()
    for args, message in cases:
        res = run(*args)
        assert res.exit_code == 2, (args, res.output)
        assert message in res.output, (args, res.output)
        assert "Traceback" not in res.output and isinstance(res.exception, SystemExit)


def test_state_limit_exits_2(pair):
    base, head = pair
    res = run(str(base), str(head), "--max-states", "5")
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert re.search(r"\b5\b", res.output), res.output


def test_product_state_limit():
    from hshc.des import StateLimitError
    from hshc.review.witness import Product

    A = Automaton.from_lists("A", ["0", "1"], ["a"], [("0", "a", "1"), ("1", "a", "0")], "0", ["0"])
    B = Automaton.from_lists(
        "B", ["0", "1", "2"], ["a"], [("0", "a", "1"), ("1", "a", "2"), ("2", "a", "0")], "0", ["0"]
    )
    assert Product(A, B).n_states == 6
    with pytest.raises(StateLimitError, match=r"comparing 'A' with 'B'.*max_states=4"):
        Product(A, B, max_states=4)


def test_several_system_files_need_path(pair, tmp_path):
    base, head = pair
    shutil.copy(head / SYSTEM, head / "models/factory/other.yaml")
    with pytest.raises(ReviewInputError, match=r"2 system files .*give PATH"):
        review(str(base), str(head))


def test_invalid_model_in_a_folder_exits_2(pair):
    base, head = pair
    edit(head, BUFFER, "event: m2.start, to: empty", "event: m2.strat, to: empty")
    res = run(str(base), str(head))
    assert res.exit_code == 2
    assert re.search(r"buffer\.yaml:\d+:\d+: .*m2\.strat", res.output)


# ------------------------------------------------------------------ the paper's team
def test_field_team_self_review_is_clean():
    r = review(str(ROOT), str(ROOT), "models/field_team.yaml", k=1)
    assert not r.behaviour.changed and r.changed_specs == [] and r.exit_code == 0
    assert len(r.specs) == 6


# ------------------------------------------------------------------ witness properties
SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _run(A: Automaton, s: tuple[str, ...]) -> int:
    """State reached by ``s`` in ``A``, or -1."""
    q = A.initial if not A.is_empty else -1
    for e in s:
        if q < 0 or e not in A.events:
            return -1
        q = A.succ(q, A.event_index(e))
    return q


def in_L(A, s):
    return _run(A, s) >= 0


def in_Lm(A, s):
    q = _run(A, s)
    return q >= 0 and bool(A.marked[q])


def brute(A, B, marked, n=4):
    events = sorted(set(A.events) | set(B.events))
    out = []
    for length in range(n + 1):
        for s in itertools.product(events, repeat=length):
            if marked:
                ok = in_Lm(A, s) and in_L(B, s) and not in_Lm(B, s)
            else:
                ok = in_L(A, s) and not in_L(B, s) and (not s or in_L(B, s[:-1]))
            if ok:
                out.append(s)
    return out  # shortlex: by length, then itertools' lexicographic order


pairs = st.tuples(automata(max_states=4, max_events=3), automata(max_states=4, max_events=3))


@SETTINGS
@given(pairs, st.integers(1, 6), st.booleans())
def test_witnesses_are_the_shortlex_first_strings(ab, k, marked):
    A, B = ab
    got = new_strings(A, B, k, marked=marked)
    expect = brute(A, B, marked)
    assert len(got) == min(k, len(got)) and len(set(got)) == len(got)
    if len(expect) >= k:
        assert got == expect[:k]
    else:
        assert got[: len(expect)] == expect
        assert all(len(s) > 4 for s in got[len(expect) :])


@SETTINGS
@given(pairs, st.integers(1, 4))
def test_witnesses_are_in_a_not_b_and_exist_iff_not_included(ab, k):
    A, B = ab
    closed = new_strings(A, B, k)
    marked = new_strings(A, B, k, marked=True)
    assert all(in_L(A, s) and not in_L(B, s) for s in closed)
    assert all(in_Lm(A, s) and not in_Lm(B, s) for s in marked)
    included = is_sublanguage(A, B, marked=True)
    assert included == (not closed and not marked)


@SETTINGS
@given(pairs)
def test_difference_agrees_with_language_equal_and_both_directions(ab):
    A, B = ab
    d = difference(A, B, 2)
    assert d.changed == (not language_equal(A, B))
    assert d.changed == bool(d.allowed or d.forbidden or d.completes or d.no_longer_completes)
    if d.changed:  # one product serves both directions
        assert d.allowed == new_strings(B, A, 2) and d.forbidden == new_strings(A, B, 2)
        assert d.completes == new_strings(B, A, 2, marked=True)
        assert d.no_longer_completes == new_strings(A, B, 2, marked=True)


@SETTINGS
@given(automata(max_states=5, max_events=3))
def test_no_witness_against_itself_or_a_renumbered_copy(A):
    from hshc.des import minstate

    assert new_strings(A, A, 3) == [] and new_strings(A, A, 3, marked=True) == []
    M = minstate(A)
    assert new_strings(A, M, 3) == [] and new_strings(M, A, 3, marked=True) == []


@settings(max_examples=40, deadline=None)
@given(pairs, st.booleans())
def test_sparse_and_dense_product_agree(ab, marked):
    from hshc.des import search  # the shortest-string engine's pair set

    A, B = ab
    dense = new_strings(A, B, 4, marked=marked)
    saved, search.DENSE_PAIRS = search.DENSE_PAIRS, 0
    try:
        assert new_strings(A, B, 4, marked=marked) == dense
    finally:
        search.DENSE_PAIRS = saved


def test_long_witness_on_a_ring():
    """A difference far from the initial state: the witness is the one shortest path."""
    n = 300
    ring = [(f"q{i}", "a", f"q{(i + 1) % n}") for i in range(n)]
    A = Automaton.from_lists(
        "A",
        [f"q{i}" for i in range(n)],
        ["a", "b"],
        [*ring, (f"q{n - 1}", "b", "q0")],
        "q0",
        ["q0"],
    )
    B = Automaton.from_lists("B", [f"q{i}" for i in range(n)], ["a", "b"], ring, "q0", ["q0"])
    assert new_strings(A, B, 2) == [("a",) * (n - 1) + ("b",), ("a",) * (2 * n - 1) + ("b",)]
    assert new_strings(B, A, 2) == []


def test_k_zero_and_negative():
    A = Automaton.from_lists("A", ["0"], ["a"], [("0", "a", "0")], "0", ["0"])
    B = Automaton.from_lists("B", ["0"], ["a"], [], "0", ["0"])
    assert new_strings(A, B, 0) == []
    assert new_strings(A, B, 1) == [("a",)]
    with pytest.raises(ValueError, match="k must be >= 0"):
        new_strings(A, B, -1)


def test_empty_automata():
    A = Automaton.from_lists("A", ["0"], ["a"], [("0", "a", "0")], "0", ["0"])
    E = Automaton.empty("E", ["a"], [True])
    assert new_strings(A, E, 2) == [()]
    assert new_strings(A, E, 2, marked=True) == []
    assert new_strings(E, A, 2) == [] and new_strings(E, A, 2, marked=True) == []


# ------------------------------------------------------------------ docs/review.md
DOC = ROOT / "docs" / "review.md"


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```$", DOC.read_text(), flags=re.S | re.M)


def test_doc_workflow_runs_validate_synth_review_and_posts_the_comment():
    from ruamel.yaml import YAML

    (text,) = _blocks("yaml")
    wf = YAML(typ="safe").load(text)
    assert "pull_request" in wf["on"]  # YAML 1.2: 'on' is a string, not true
    assert wf["permissions"]["pull-requests"] == "write"
    (job,) = wf["jobs"].values()
    runs = "\n".join(s.get("run", "") for s in job["steps"])
    for cmd in (
        "hshc validate models/ specs/",
        'hshc synth "$SYSTEM"',
        'hshc review "origin/${{ github.base_ref }}" HEAD "$SYSTEM" --format markdown',
    ):
        assert cmd in runs
    script = next(
        s["with"]["script"]
        for s in job["steps"]
        if s.get("uses", "").startswith("actions/github-script")
    )
    assert COMMENT_MARKER in script and "createComment" in script
    assert job["steps"][0]["with"]["fetch-depth"] == 0


def test_doc_example_output_is_what_the_review_prints(repo):
    (example,) = _blocks("markdown")
    res = run("HEAD~1", "HEAD", SYSTEM, "--repo", str(repo), "-k", "2")
    assert res.exit_code == 0
    for line in example.splitlines():
        if line != "...":
            assert line in res.output.splitlines(), line


# ------------------------------------------------------------------ issue 29, item 4c
def test_new_conflict_shows_the_blocking_witness_and_the_minimal_set(pair):
    base, head = pair
    add_starve(head)
    r = review(str(base), str(head))
    assert r.new_conflict == ((), ("Buffer", "Starve"))
    md, txt = review_markdown(r), review_text(r)
    assert (
        "> - nonconflicting: yes → no\n"
        ">   - shortest witness of the conflict (after it no marked state can be reached): "
        "`(empty string)`\n"
        ">   - conflicting specifications (a minimal set: without any one of them the rest "
        "are nonconflicting): Buffer, Starve\n"
    ) in md
    assert (
        "  nonconflicting: yes -> no\n"
        "    shortest witness of the conflict (after it no marked state can be reached): "
        "(empty string)\n"
    ) in txt
    # no new conflict, no witness line
    assert review(str(base), str(base)).new_conflict is None


def test_renamed_spec_is_recognised(pair):
    base, head = pair
    edit(head, SYSTEM, "{name: Buffer,", "{name: Store,")
    r = review(str(base), str(head))
    assert [(m.kind, m.removed, m.added) for m in r.moves] == [("renamed", "Buffer", ("Store",))]
    md, txt = review_markdown(r), review_text(r)
    assert "Recognised: Buffer was renamed Store (same language)." in md
    assert "| Buffer | POL1, POL2 | renamed to Store |" in md
    assert "| Store | POL1, POL2 | renamed from Buffer |" in md
    assert "  recognised: Buffer was renamed Store (same language)\n" in txt
    assert r.exit_code == 0 and not r.behaviour.changed


def test_split_spec_is_recognised(pair):
    base, head = pair
    for f in ("no_overflow.yaml", "no_underflow.yaml"):
        shutil.copy(DATA / f, head / "specs/factory" / f)
    edit(
        head,
        SYSTEM,
        "  - {name: Buffer, file: ../../specs/factory/buffer.yaml, bind: {m1: m1, m2: all}}\n",
        "  - {name: NoOverflow, file: ../../specs/factory/no_overflow.yaml, "
        "bind: {m1: m1, m2: all}}\n"
        "  - {name: NoUnderflow, file: ../../specs/factory/no_underflow.yaml, "
        "bind: {m1: m1, m2: all}}\n",
    )
    r = review(str(base), str(head))
    assert [(m.kind, m.removed, m.added, m.same_language) for m in r.moves] == [
        ("split", "Buffer", ("NoOverflow", "NoUnderflow"), True)
    ]
    md, txt = review_markdown(r), review_text(r)
    assert (
        "Recognised: Buffer was split into NoOverflow and NoUnderflow (together the same language)."
    ) in md
    assert "| Buffer | POL1, POL2 | split into NoOverflow, NoUnderflow |" in md
    assert "### NoUnderflow (POL1): split from Buffer" in md
    assert "  recognised: Buffer was split into NoOverflow and NoUnderflow" in txt
    assert not r.behaviour.changed
