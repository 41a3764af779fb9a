"""read(write(A)) == A in every format hshc writes (YAML, .gen, .ads), for random
automata: anonymous states and short event names (which the array readers take) and
named states, long or odd names (which the general readers take).  The array readers
must also refuse what is not exactly the writer's layout."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.des import Automaton
from hshc.export import read_ads, read_gen, write_ads, write_gen
from hshc.export.gen import _fixed_width_columns
from hshc.export.yamlfmt import read_anonymous, write_yaml
from hshc.synthesis.io import YAML_HEADER, load_automaton_file

SHORT = st.text(alphabet=st.sampled_from("abfsxyz_0123456789"), min_size=1, max_size=8).filter(
    lambda s: s[0].isalpha()
)
LONG = st.text(alphabet=st.sampled_from("abqAZ_09"), min_size=9, max_size=14).filter(
    lambda s: s[0].isalpha()
)


@st.composite
def automata(draw: st.DrawFn) -> Automaton:
    n = draw(st.integers(1, 300))
    m = draw(st.integers(1, 5))
    events = draw(
        st.lists(
            st.one_of(SHORT, LONG) if draw(st.booleans()) else SHORT,
            min_size=m,
            max_size=m,
            unique=True,
        )
    )
    pairs = draw(
        st.lists(
            st.tuples(st.integers(0, n - 1), st.integers(0, m - 1)), unique=True, max_size=3 * n
        )
    )
    dst = draw(st.lists(st.integers(0, n - 1), min_size=len(pairs), max_size=len(pairs)))
    named = draw(st.booleans())
    names = [f"st{i}x" for i in range(n)] if named else None
    return Automaton.from_arrays(
        "A",
        events,
        draw(st.lists(st.booleans(), min_size=m, max_size=m)),
        n,
        draw(st.integers(0, n - 1)),
        draw(st.lists(st.booleans(), min_size=n, max_size=n)),
        [p[0] for p in pairs],
        [p[1] for p in pairs],
        dst,
        observable=draw(st.lists(st.booleans(), min_size=m, max_size=m)),
        state_names=names,
    )


def same(A: Automaton, B: Automaton, *, names: bool) -> None:
    assert (B.events, B.n_states, B.initial) == (A.events, A.n_states, A.initial)
    assert B.controllable.tolist() == A.controllable.tolist()
    assert B.marked.tolist() == A.marked.tolist()
    for col in ("src", "evt", "dst"):
        assert getattr(B, col).tolist() == getattr(A, col).tolist()
    if names:
        assert B.state_names == A.state_names


@settings(max_examples=40, deadline=None)
@given(automata())
def test_gen_round_trip(tmp_path_factory, A):
    f = tmp_path_factory.mktemp("g") / "S.gen"  # from a file: the array reader's path
    f.write_text(write_gen(A), encoding="utf-8")
    for B in (read_gen(f), read_gen(write_gen(A))):
        same(A, B, names=True)
        assert B.observable.tolist() == A.observable.tolist()


@settings(max_examples=40, deadline=None)
@given(automata())
def test_ads_round_trip(A):
    """TCT numbers the initial state 0 and the others in order: A up to that renumbering."""
    B = read_ads(write_ads(A))
    tct = np.arange(A.n_states)
    tct = np.where(tct < A.initial, tct + 1, tct)
    tct[A.initial] = 0
    assert (B.events, B.n_states, B.initial) == (A.events, A.n_states, 0)
    assert B.controllable.tolist() == A.controllable.tolist()
    assert B.observable.tolist() == A.observable.tolist()
    assert B.marked[tct].tolist() == A.marked.tolist()
    assert sorted(zip(B.src.tolist(), B.evt.tolist(), B.dst.tolist(), strict=True)) == sorted(
        zip(tct[A.src].tolist(), A.evt.tolist(), tct[A.dst].tolist(), strict=True)
    )
    if A.state_names is not None:
        assert [B.state_names[t] for t in tct] == list(A.state_names)


@settings(max_examples=40, deadline=None)
@given(automata())
def test_yaml_round_trip_through_the_file_reader(tmp_path_factory, A):
    f = tmp_path_factory.mktemp("y") / "S.yaml"
    f.write_text(write_yaml(A, header=YAML_HEADER[2:].strip()), encoding="utf-8")
    B = load_automaton_file(f)
    same(A, B, names=False)
    assert B.observable.tolist() == A.observable.tolist()
    want = [f"q{i}" for i in range(A.n_states)] if A.state_names is None else list(A.state_names)
    assert list(B.state_names) == want


def anonymous(n: int = 50, seed: int = 0) -> Automaton:
    rng = np.random.default_rng(seed)
    src = np.repeat(np.arange(n), 3)
    evt = np.tile(np.arange(3), n)
    return Automaton.from_arrays(
        "T",
        ["s1", "f1", "s10"],
        [True, False, True],
        n,
        3,
        rng.random(n) < 0.3,
        src,
        evt,
        rng.integers(0, n, 3 * n),
    )


def test_array_readers_take_the_writers_layout_and_agree():
    A = anonymous()
    text = write_gen(A).encode()
    a, b = text.index(b"<TransRel>") + 10, text.index(b"</TransRel>")
    cols = _fixed_width_columns(memoryview(text)[a:b], list(A.events))
    assert cols is not None and (cols[0] - 1).tolist() == A.src.tolist()
    B = read_anonymous(write_yaml(A).encode())
    assert B is not None
    same(A, B, names=False)


@pytest.mark.parametrize(
    "old,new",
    [
        (b'event: "f1"', b'event: "f2"'),
        (b"{from:", b"{frm: "),
        (b'"q7"', b'"q07"'),
        (b'"q7"', b'"q 7"'),
        (b"marked: true", b"marked: tru_"),
    ],
)
def test_yaml_array_reader_refuses_anything_else(tmp_path, old, new):
    A = anonymous()
    text = write_yaml(A).encode()
    assert old in text
    assert read_anonymous(text.replace(old, new, 1)) is None


@pytest.mark.parametrize(
    "old,new",
    [
        (b"s10 ", b"s11 "),
        (b"\n7  ", b"\n07 "),
        (b"\n7  ", b"\n7x "),
        (b"\n7  ", b"\n 7 "),
        (b"\n7  ", b"\n99 "),
    ],
)
def test_gen_array_reader_agrees_with_the_token_reader_on_edited_files(tmp_path, old, new):
    """Whatever the array reader makes of an edited file, the token reader makes too."""
    from hshc.export import gen as gen_mod

    A = anonymous()
    text = write_gen(A).encode()
    a = text.index(b"<TransRel>") + 10
    assert old in text[a:]
    bad = text[:a] + text[a:].replace(old, new, 1)

    def outcome(read):
        try:
            B = read()
        except gen_mod.GenFormatError as e:
            return str(e)
        return B.transitions(), B.n_states

    f = tmp_path / "T.gen"
    f.write_bytes(bad)
    assert outcome(lambda: read_gen(f)) == outcome(
        lambda: gen_mod._read(bad.decode(), str(f), None)
    )


def test_big_files_read_back(tmp_path: Path):
    """Several reading chunks: the array readers join them exactly."""
    import hshc.export.gen as gen_mod
    import hshc.export.yamlfmt as yaml_mod

    A = anonymous(3000, seed=2)
    old = gen_mod._READ_CHUNK, yaml_mod._ROWS
    try:
        gen_mod._READ_CHUNK, yaml_mod._ROWS = 97, 101
        (tmp_path / "A.gen").write_text(write_gen(A))
        same(A, read_gen(tmp_path / "A.gen"), names=True)
        B = read_anonymous(write_yaml(A).encode())
        assert B is not None
        same(A, B, names=False)
    finally:
        gen_mod._READ_CHUNK, yaml_mod._ROWS = old


def _general(text: bytes, tmp: Path):
    """What the model loader (the general YAML reader) makes of ``text``: an automaton,
    or the error it reports."""
    from hshc.des import DESError
    from hshc.model import ModelError, load_automaton

    f = tmp / "S.yaml"
    f.write_bytes(text)
    try:
        return load_automaton(f)
    except (ModelError, DESError, ValueError) as e:
        return e


@settings(max_examples=150, deadline=None)
@given(
    n=st.integers(4, 40),
    seed=st.integers(0, 2**16),
    edit=st.sampled_from(["replace", "insert", "delete"]),
    where=st.floats(0.0, 1.0, exclude_max=True),
    byte=st.sampled_from(b'q0123456789 "{}:,\n-abfsx'),
    chunk=st.sampled_from([1, 2, 3, 7, 1 << 13]),
)
def test_yaml_array_reader_takes_an_edited_file_only_as_the_loader_reads_it(
    tmp_path_factory, n, seed, edit, where, byte, chunk
):
    """One byte changed, added or removed anywhere after the events, read in chunks of
    a few lines (so edits fall at chunk ends too, and the chunks go to two threads): the
    array reader returns None, or exactly the automaton the general model loader reads
    from it."""
    import hshc.export.yamlfmt as yaml_mod

    A = anonymous(n, seed=seed)
    text = write_yaml(A).encode()
    lo = text.index(b"\nstates:\n")
    at = lo + int(where * (len(text) - lo))
    old = text[at : at + 1]
    new = bytes([byte])
    edited = {
        "replace": text[:at] + new + text[at + 1 :],
        "insert": text[:at] + new + text[at:],
        "delete": text[:at] + text[at + 1 :],
    }[edit]
    old = yaml_mod._ROWS, yaml_mod.READ_THREADS
    yaml_mod._ROWS, yaml_mod.READ_THREADS = chunk, 2  # small chunks: on two threads
    try:
        B = read_anonymous(edited)
    finally:
        yaml_mod._ROWS, yaml_mod.READ_THREADS = old
    if B is None:
        return
    C = _general(edited, tmp_path_factory.mktemp("y"))
    assert isinstance(C, Automaton), (
        f"array reader took what the loader refuses ({old}->{new}): {C}"
    )
    same(C, B, names=True)
    assert B.observable.tolist() == C.observable.tolist()
