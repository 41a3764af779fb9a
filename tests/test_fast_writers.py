"""The vectorized writers write exactly the bytes the per-string writers wrote.

``legacy_writers`` holds verbatim copies of the writers as they were before they were
vectorized; every check here compares the two on random automata: named and anonymous
states, names that need quoting or escaping, marked and unmarked, empty automata, and
automata spanning several formatting chunks.
"""

from __future__ import annotations

import legacy_writers as legacy
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.des import Automaton
from hshc.export import read_gen, rows, to_dot, write_ads, write_gen
from hshc.export.yamlfmt import write_yaml

NAME = st.text(alphabet=st.sampled_from("abqAZ_09 (),.&<>é\\"), min_size=1, max_size=8)
GEN_NAME = st.text(alphabet=st.sampled_from("abqAZ_09(),.&<>é"), min_size=1, max_size=8)


@st.composite
def automata(draw: st.DrawFn, names: st.SearchStrategy[str] = NAME) -> Automaton:
    n = draw(st.integers(1, 40))
    m = draw(st.integers(1, 5))
    events = draw(st.lists(names, min_size=m, max_size=m, unique=True))
    ctrl = draw(st.lists(st.booleans(), min_size=m, max_size=m))
    obs = draw(st.lists(st.booleans(), min_size=m, max_size=m))
    pairs = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, m - 1)), unique=True, max_size=4 * n
        )
    )
    dst = draw(st.lists(st.integers(0, n - 1), min_size=len(pairs), max_size=len(pairs)))
    marked = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    named = draw(st.booleans())
    state_names = draw(st.lists(names, min_size=n, max_size=n, unique=True)) if named else None
    return Automaton.from_arrays(
        draw(names),
        events,
        ctrl,
        n,
        draw(st.integers(0, n - 1)),
        marked,
        [p[0] for p in pairs],
        [p[1] for p in pairs],
        dst,
        observable=obs,
        state_names=state_names,
    )


def same_bytes(A: Automaton) -> None:
    assert write_yaml(A, description='d "x"', header="h\n\nk") == legacy.write_yaml(
        A, description='d "x"', header="h\n\nk"
    )
    assert write_ads(A) == legacy.write_ads(A)
    assert to_dot(A) == legacy.to_dot(A)


@settings(max_examples=80, deadline=None)
@given(automata())
def test_yaml_ads_dot_bytes_unchanged(A):
    same_bytes(A)


@settings(max_examples=80, deadline=None)
@given(automata(GEN_NAME))
def test_gen_bytes_unchanged(A):
    assert write_gen(A) == legacy.write_gen(A)


def test_empty_automaton_bytes_unchanged():
    E = Automaton.empty("E", ["a", "b"], [True, False])
    same_bytes(E)
    assert write_gen(E) == legacy.write_gen(E)


@pytest.mark.parametrize("named", [False, True])
def test_several_chunks_bytes_unchanged(monkeypatch, named):
    """Automata larger than a chunk: chunk borders leave no trace in the text."""
    monkeypatch.setattr(rows, "CHUNK", 7)
    for mod in ("yamlfmt", "gen", "ads"):  # each imported the name
        monkeypatch.setattr(f"hshc.export.{mod}.CHUNK", 7)
    rng = np.random.default_rng(1)
    n, m = 60, 3
    src = np.repeat(np.arange(n), m)
    evt = np.tile(np.arange(m), n)
    keep = rng.random(n * m) < 0.7
    A = Automaton.from_arrays(
        "Big",
        ["x", "y", "z"],
        [True, False, True],
        n,
        5,
        rng.random(n) < 0.3,
        src[keep],
        evt[keep],
        rng.integers(0, n, n * m)[keep],
        state_names=[f"s{i}" for i in range(n)] if named else None,
    )
    same_bytes(A)
    assert write_gen(A) == legacy.write_gen(A)


def test_consecutive_runs_bytes_unchanged():
    """libFAUDES's <Consecutive> blocks: runs of 7+, and the element after a block."""
    for marks in ([1] * 7 + [0] + [1] * 8, [1] * 14, [1] * 6 + [0, 1], list(range(20))):
        n = len(marks)
        mk = np.array([bool(x) and (i % 9 != 3 or n != 20) for i, x in enumerate(marks)])
        A = Automaton.from_arrays("R", ["a"], [True], n, 0, mk, [], [], [])
        assert write_gen(A) == legacy.write_gen(A)


@settings(max_examples=60, deadline=None)
@given(automata(GEN_NAME), st.booleans())
def test_gen_column_reader_equals_token_reader(A, repeat):
    """The column-at-a-time reading of <TransRel> gives what the token reader gives."""
    from hshc.export.gen import _read

    text = write_gen(A)
    if repeat and A.n_transitions:  # a transition listed twice is read once
        a = text.index("<TransRel>\n") + len("<TransRel>\n")
        line = text[a : text.index("\n", a) + 1]
        text = text[:a] + line + text[a:]
    fast, slow = read_gen(text), _read(text, "<string>", None)
    assert (fast.n_states, fast.transitions(), fast.marked.tolist(), fast.initial) == (
        slow.n_states,
        slow.transitions(),
        slow.marked.tolist(),
        slow.initial,
    )


def test_gen_column_reader_falls_back_for_precise_errors():
    A = Automaton.from_lists(
        "M",
        ["idle", "busy"],
        ["s", "f"],
        [("idle", "s", "busy"), ("busy", "f", "idle")],
        "idle",
        ["idle"],
        ["s"],
    )
    text = write_gen(A).replace(
        "busy           f              idle", "busy           g              idle"
    )
    with pytest.raises(Exception, match=r"<string>:\d+:\d+: transition uses unknown event 'g'"):
        read_gen(text)
    nondet = write_gen(A).replace("</TransRel>", "idle s idle\n</TransRel>")
    with pytest.raises(Exception, match="nondeterministic: state 'idle'"):
        read_gen(nondet)


@settings(max_examples=60, deadline=None)
@given(automata())
def test_yaml_column_reader_equals_the_model_loader(tmp_path_factory, A):
    """A supervisor YAML hshc wrote reads the same a column at a time as through the
    model loader; where the model loader rejects the file, the column reader declines."""
    from hshc.export.yamlfmt import read_columns
    from hshc.model import ModelError, load_automaton

    text = write_yaml(A, description="d", header="written by hshc synth; re-loadable")
    p = tmp_path_factory.mktemp("y") / "a.yaml"
    p.write_text(text, encoding="utf-8")
    fast = read_columns(text)
    try:
        ref = load_automaton(p)
    except ModelError:
        assert fast is None
        return
    if fast is None:  # declined (e.g. escapes): allowed, the loader is the reference
        return
    assert (fast.name, fast.events, fast.state_names, fast.initial) == (
        ref.name,
        ref.events,
        ref.state_names,
        ref.initial,
    )
    assert fast.transitions() == ref.transitions()
    assert fast.marked.tolist() == ref.marked.tolist()
    assert fast.controllable.tolist() == ref.controllable.tolist()
    assert fast.observable.tolist() == ref.observable.tolist()


def test_yaml_column_reader_reads_tl_supervisors(tmp_path):
    """A plain-named supervisor is read by the column reader, not declined."""
    from hshc.des import supcon
    from hshc.export.yamlfmt import read_columns

    M = [
        Automaton.from_lists(
            f"M{i}",
            ["i", "b"],
            [f"s{i}", f"f{i}"],
            [("i", f"s{i}", "b"), ("b", f"f{i}", "i")],
            "i",
            ["i"],
            [f"s{i}"],
        )
        for i in (1, 2)
    ]
    B = Automaton.from_lists(
        "B", ["0", "1"], ["f1", "s2"], [("0", "f1", "1"), ("1", "s2", "0")], "0", ["0"], ["s2"]
    )
    S = supcon(M, B, name="S", state_names=False)
    R = read_columns(write_yaml(S, header="written by hshc synth; re-loadable"))
    assert R is not None and R.transitions() == [
        (f"q{a}", e, f"q{b}") for a, e, b in S.transitions()
    ]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.integers(0, 10**12), min_size=1, max_size=30),
    st.lists(st.sampled_from(["", "a", "bc", "dé f", "ghij klmno"]), min_size=30, max_size=30),
    st.booleans(),
)
def test_lines_equals_python_formatting(values, words, few_classes):
    """rows.lines: numbers (plain and padded), tokens of several lengths, constants,
    through the class path and the fallback, give the text Python formats."""
    k = len(values)
    table = rows.Strings(sorted(set(words)))
    idx = np.array([sorted(set(words)).index(w) for w in words[:k]])
    v = np.array(values, dtype=np.int64)
    fields = [
        rows.Text("<"),
        rows.Num(v),
        rows.Text("|"),
        rows.Num(v % 1000, 5),
        rows.Tok(table, idx),
        rows.Text(">\n"),
    ]
    want = "".join(f"<{x}|{x % 1000:<5}{words[i]}>\n" for i, x in enumerate(values))
    import hshc.export.rows as rows_mod

    old = rows_mod.MAX_CLASSES
    try:
        if few_classes:
            rows_mod.MAX_CLASSES = 1  # every chunk of several classes takes the fallback
        assert bytes(rows.lines(k, fields)).decode("utf-8") == want
    finally:
        rows_mod.MAX_CLASSES = old
