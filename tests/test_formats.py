"""Interchange formats: libFAUDES .gen and TCT .ADS.

Golden texts pin the exact output; round-trip properties run over random automata;
libFAUDES is used as the reference for the .gen syntax (it must write the same bytes
we write and read what we write), and pitct for the TCT event numbering.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import automata

from hshc.des import isomorphic
from hshc.des.automaton import Automaton, DESError
from hshc.export import (
    AdsFormatError,
    GenFormatError,
    read_ads,
    read_gen,
    read_pitct_des,
    save_ads,
    save_gen,
    write_ads,
    write_gen,
)
from hshc.export.ads import tct_event_numbers

GOLDEN = Path(__file__).parent / "golden"
SETTINGS = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def tiny() -> Automaton:
    """A machine that starts, finishes or breaks down; 'brk' is unobservable."""
    return Automaton.from_lists(
        "machine",
        ["idle", "busy", "down"],
        ["start", "finish", "brk", "repair"],
        [
            ("idle", "start", "busy"),
            ("busy", "finish", "idle"),
            ("busy", "brk", "down"),
            ("down", "repair", "idle"),
        ],
        "idle",
        ["idle"],
        controllable=["start", "repair"],
        observable=["start", "finish", "repair"],
    )


def golden(name: str, text: str) -> str:
    path = GOLDEN / name
    if os.environ.get("HSHC_REGEN_GOLDEN"):
        path.write_text(text, encoding="utf-8")
    return path.read_text(encoding="utf-8")


def same(A: Automaton, B: Automaton) -> None:
    """A and B are equal field by field (names, attributes, states, transitions)."""
    assert B.name == A.name
    assert B.events == A.events
    assert B.event_attributes() == A.event_attributes()
    assert B.n_states == A.n_states
    assert B.initial == A.initial
    assert B.marked.tolist() == A.marked.tolist()
    assert B.transitions() == A.transitions()
    assert (B.state_names or None) == (A.state_names or None)


def same_up_to_numbering(A: Automaton, B: Automaton) -> None:
    """Equal after renumbering states: by name when named, else by isomorphism."""
    assert B.name == A.name
    assert B.events == A.events
    assert B.event_attributes() == A.event_attributes()
    assert isomorphic(A, B)
    if A.state_names:
        assert B.state_names is not None
        assert sorted(B.transitions()) == sorted(A.transitions())
        assert B.state_name(B.initial) == A.state_name(A.initial)
        assert {B.state_name(int(i)) for i in np.flatnonzero(B.marked)} == {
            A.state_name(int(i)) for i in np.flatnonzero(A.marked)
        }


# =========================================================================== .gen
def test_gen_golden():
    assert write_gen(tiny()) == golden("tiny.gen", write_gen(tiny()))


def test_gen_golden_matches_libfaudes_bytes(tmp_path):
    faudes = pytest.importorskip("faudes")
    from refs import to_faudes

    path = tmp_path / "tiny.gen"
    to_faudes(tiny()).Write(str(path))
    assert path.read_text() == (GOLDEN / "tiny.gen").read_text()
    del faudes


def in_faudes_event_order(A: Automaton) -> Automaton:
    """``A`` with its events reordered as libFAUDES orders them.

    libFAUDES sorts an alphabet (and the transitions) by the index of each event in its
    process-wide symbol table, i.e. by when the name was first seen in the process.
    """
    from refs import to_faudes

    g = to_faudes(A)
    order = sorted(range(A.n_events), key=lambda j: g.EventIndex(A.events[j]))
    new = np.empty(A.n_events, dtype=np.int64)
    new[order] = np.arange(A.n_events)
    return Automaton.from_arrays(
        A.name,
        [A.events[j] for j in order],
        A.controllable[order],
        A.n_states,
        A.initial,
        A.marked,
        A.src,
        new[A.evt],
        A.dst,
        observable=A.observable[order],
        state_names=A.state_names,
    )


def same_as_faudes_sees_it(A: Automaton, B: Automaton) -> None:
    """``B`` (read back through libFAUDES) equals ``A`` up to libFAUDES's event order."""
    assert B.name == A.name
    assert B.event_attributes() == A.event_attributes()
    assert (B.n_states, B.initial, B.marked.tolist()) == (A.n_states, A.initial, A.marked.tolist())
    assert sorted(B.transitions()) == sorted(A.transitions())


@SETTINGS
@given(automata(max_states=9, max_events=8))
def test_gen_write_is_byte_identical_to_libfaudes(tmp_path_factory, A):
    pytest.importorskip("faudes")
    from refs import to_faudes

    A = in_faudes_event_order(A)
    path = tmp_path_factory.mktemp("gen") / "a.gen"
    to_faudes(A).Write(str(path))
    assert write_gen(A) == path.read_text()


@SETTINGS
@given(automata(max_states=9, max_events=8))
def test_gen_round_trip(A):
    same(A, read_gen(write_gen(A)))


def test_gen_round_trip_empty_automaton():
    E = Automaton.empty("E", ["a", "b"], [True, False], [True, False])
    B = read_gen(write_gen(E))
    assert B.is_empty and B.events == ("a", "b") and B.event_attributes() == E.event_attributes()


@SETTINGS
@given(automata(max_states=9, max_events=8))
def test_libfaudes_reads_what_we_write(tmp_path_factory, A):
    faudes = pytest.importorskip("faudes")
    from refs import from_faudes

    path = tmp_path_factory.mktemp("gen") / "a.gen"
    save_gen(A, path)
    B = from_faudes(faudes.System(str(path)))
    if A.state_names is None:  # libFAUDES has no names either; from_faudes uses 1..n
        B = B.replace(state_names=None)
    same_as_faudes_sees_it(A, B)


def _faudes_products(faudes, tmp_path):
    """Real libFAUDES output: a product (named states, gaps after deletion) and more."""
    from refs import to_faudes

    M1 = Automaton.from_lists(
        "M1",
        ["i", "w", "d"],
        ["s1", "f1", "b1", "r1"],
        [("i", "s1", "w"), ("w", "f1", "i"), ("w", "b1", "d"), ("d", "r1", "i")],
        "i",
        ["i"],
        ["s1", "r1"],
    )
    M2 = Automaton.from_lists(
        "M2",
        ["i", "w"],
        ["s2", "f1", "f2"],
        [("i", "f1", "w"), ("w", "s2", "w"), ("w", "f2", "i")],
        "i",
        ["i"],
        ["s2"],
    )
    out = []
    p = faudes.System()
    faudes.Parallel(to_faudes(M1), to_faudes(M2), p)
    out.append(("parallel", p))
    q = faudes.System(p)
    faudes.StateMin(p, q)  # anonymous states
    out.append(("statemin", q))
    r = faudes.System(p)
    r.DelState(2)  # leaves a gap: explicit name#index or a jump in anonymous indices
    out.append(("gap", r))
    big = faudes.System()
    M3 = Automaton.from_lists(
        "M3",
        ["0", "1", "2"],
        ["x", "y"],
        [("0", "x", "1"), ("1", "x", "2"), ("2", "y", "0")],
        "0",
        ["0"],
        ["x"],
    )
    faudes.Parallel(p, to_faudes(M3), big)
    big.ClearStateNames()  # many anonymous states: <Consecutive> blocks
    out.append(("consecutive", big))
    return out


def test_read_gen_of_real_libfaudes_output(tmp_path):
    faudes = pytest.importorskip("faudes")
    from refs import from_faudes

    for label, g in _faudes_products(faudes, tmp_path):
        path = tmp_path / f"{label}.gen"
        g.Write(str(path))
        A = read_gen(path)
        B = from_faudes(g)
        if A.state_names is None:  # all anonymous 1..n: from_faudes names them "1".."n"
            A = A.replace(state_names=[str(i + 1) for i in range(A.n_states)])
        same(B, A)
    text = (tmp_path / "consecutive.gen").read_text()
    assert "<Consecutive>" in text  # the test did exercise the block syntax


def test_read_gen_explicit_indices_and_old_layout():
    text = """% written by an older libFAUDES
<Generator>
"simple machine"
<Alphabet>
alpha +C+ beta "1 odd name" +Co+
</Alphabet>
<States>
idle#1 busy#4 down#7
</States>
<TransRel>
idle alpha busy
4 beta idle   % by index
busy "1 odd name" down
</TransRel>
<InitStates> 1 </InitStates>
<MarkedStates> <Consecutive> 1 1 </Consecutive> down </MarkedStates>
</Generator>
"""
    A = read_gen(text)
    assert A.name == "simple machine"
    assert A.events == ("alpha", "beta", "1 odd name")
    assert A.event_attributes() == {
        "alpha": (True, True),
        "beta": (False, True),
        "1 odd name": (True, False),
    }
    assert A.state_names == ("idle", "busy", "down")
    assert A.transitions() == [
        ("idle", "alpha", "busy"),
        ("busy", "beta", "idle"),
        ("busy", "1 odd name", "down"),
    ]
    assert A.marked.tolist() == [True, False, True]


def test_read_gen_entities_and_quoted_numbers():
    A = read_gen(
        '<Generator name="a&amp;b &quot;x&quot;"> <Alphabet> x&lt;y "7up" </Alphabet>'
        '<States> "1" 2 </States> <TransRel> "1" "7up" 2 </TransRel>'
        "<InitStates> 2 </InitStates> <MarkedStates/> </Generator>"
    )
    assert A.name == 'a&b "x"'
    assert A.events == ("x<y", "7up")
    assert A.state_names == ("1", "2")  # the named state "1" and the anonymous state 2
    assert A.transitions() == [("1", "7up", "2")]
    assert A.state_name(A.initial) == "2"
    assert write_gen(A).count('"7up"') == 2


def test_write_gen_quotes_like_libfaudes():
    A = Automaton.from_lists(
        "q", ["s 1", "2"], ["_a", "b&c"], [("s 1", "_a", "2")], "s 1", controllable=["_a"]
    )
    text = write_gen(A)
    assert '"s 1"' in text and '"2"' in text and '"_a"' in text and "b&amp;c" in text
    same(A, read_gen(text))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 1 </State>",
            "<string>:1:49: expected </States>, found </State>",
        ),
        (
            "<Generator>\n<Alphabet> a +X+ </Alphabet>",
            r"<string>:2:14: unknown event attribute 'X' in \+X\+ of event 'a'",
        ),
        ("<Generator>\n<Alphabet> a b a </Alphabet>", "<string>:2:16: duplicate event 'a'"),
        (
            "<Generator> <Alphabet> 12 </Alphabet>",
            "<string>:1:24: expected an event name, found number 12",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> x y </States>\n"
            "<TransRel>\n x b y\n</TransRel>",
            "<string>:3:4: transition uses unknown event 'b'",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> x y </States>\n"
            "<TransRel> x a z </TransRel>",
            "<string>:2:16: unknown state 'z'",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 1 2 </States>\n"
            "<TransRel> 1 a 2\n1 a 1 </TransRel>",
            "<string>:3:1: nondeterministic: state 1 has two transitions on event 'a'",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 1 2 </States> <TransRel/>\n"
            "<InitStates> 1 2 </InitStates>",
            "<string>:2:1: expected at most one initial state, found 2",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> x#1 y </States>",
            "<string>:1:51: inconsistent explicit state indices",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> <Consecutive> 1 x </Consecutive>",
            "<string>:1:63: expected a state index in <Consecutive>, found symbol 'x'",
        ),
        ('<Generator> <Alphabet> "a </Alphabet>', "<string>:1:24: unterminated quoted string"),
        ("<?xml version='1.0'?>\n<Generator>", "<string>:1:1: XML files are not supported"),
        (
            "<Generator> <Alphabet/> <States> 1 </States> <TransRel/> <InitStates> 1 "
            "</InitStates> <MarkedStates/> </Generator> junk",
            "<string>:1:116: expected end of file, found symbol 'junk'",
        ),
        (
            "<Generator> <Alphabet/> <States> 1 </States> <TransRel/>",
            "<string>:1:57: expected <InitStates>, found end of file",
        ),
        ("<System>", "<string>:1:1: expected <Generator>, found <System>"),
        ("<Generator> < >", "<string>:1:13: malformed markup '< >'"),
        ("<Generator name=x>", "<string>:1:1: malformed attribute in <Generator>: 'name=x'"),
        ("<Generator\n name='a'\n>", "<string>:1:1: malformed attribute in <Generator>"),
        (
            '<Generator\n name="a"\n>\n<Alphabet> 3',
            "<string>:4:12: expected an event name, found number 3",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 0 </States>",
            "<string>:1:47: state indices start at 1",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 1 1 </States>",
            "<string>:1:49: duplicate state index 1",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> x x </States>",
            "<string>:1:49: duplicate state 'x'",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> 1 </States> <TransRel> 1 a 1.5",
            "<string>:1:74: expected a state, found number 1.5",
        ),
    ],
)
def test_read_gen_errors(text, message):
    with pytest.raises(GenFormatError, match="^" + message):
        read_gen(text)


def test_gen_errors_are_des_errors_and_name_the_file(tmp_path):
    path = tmp_path / "bad.gen"
    path.write_text("<Generator>\n  <Alphabet> a\n")
    with pytest.raises(DESError, match=rf"^{path}:3:1: expected </Alphabet>, found end of file"):
        read_gen(path)


def test_write_gen_writes_every_name_so_that_it_reads_back():
    # issue 24 class 10: '#', '"' and control characters were refused; they are
    # quoted and written as entities now (libFAUDES itself takes neither '"' nor spaces)
    A = Automaton.from_lists('q"1', ["a#1", 'b "x"\n'], ["e", 'f"'], [("a#1", 'f"', "a#1")], "a#1")
    text = write_gen(A)
    assert '"a#1"' in text and '"b &quot;x&quot;&#10;"' in text and "f&quot;" in text
    B = read_gen(text)
    assert (B.name, list(B.events), B.state_names) == (A.name, list(A.events), A.state_names)
    with pytest.raises(GenFormatError, match="cannot write an empty event name"):
        write_gen(Automaton.from_lists("q", ["a"], [""], [], "a"))


def test_save_gen_is_atomic_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / "m.gen"
    path.write_text("old")
    save_gen(tiny(), path)
    assert path.read_text() == write_gen(tiny())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.gen"]


# =========================================================================== .ads
def test_ads_golden():
    assert write_ads(tiny()) == golden("tiny.ads", write_ads(tiny()))


@SETTINGS
@given(automata(max_states=9, max_events=8))
def test_ads_round_trip(A):
    same_up_to_numbering(A, read_ads(write_ads(A)))


@SETTINGS
@given(automata(max_states=6, max_events=6, random_initial=False))
def test_ads_round_trip_keeps_numbering_when_initial_is_zero(A):
    same(A, read_ads(write_ads(A)))


def test_ads_round_trip_empty_and_odd_names():
    E = Automaton.empty('weird "name"\n', ["a b", "ü"], [True, False], [False, True])
    B = read_ads(write_ads(E))
    assert B.is_empty and B.name == E.name and B.events == E.events
    assert B.event_attributes() == E.event_attributes()


def test_read_plain_tct_ads_names_events_by_number():
    text = """# CTCT ADS auto-generated

MACH

State size (State set will be (0,1....,size-1)):
# <-- Enter state size, in range 0 to 2000000, on line below.
3

Marker states:
# <-- Enter marker states, one per line.
*

Vocal states:
1 10

Transitions:
0 11 1
1 10 0
1 12 2
2 13 0
"""
    A = read_ads(text)
    assert A.name == "MACH" and A.state_names is None
    assert A.events == ("10", "11", "12", "13")
    assert sorted(A.controllable_events) == ["11", "13"]
    assert A.marked.tolist() == [True, True, True]
    assert A.transitions() == [
        ("0", "11", "1"),
        ("1", "10", "0"),
        ("1", "12", "2"),
        ("2", "13", "0"),
    ]


def test_tct_numbers_match_pitct(tmp_path):
    """Our numbering is pitct's: first controllable 1, 3, ...; uncontrollable 0, 2, ..."""
    pitct = pytest.importorskip("pitct")
    pitct.init(str(tmp_path / "w"), overwrite=True)
    A = tiny()
    trans = [
        (a, e, b, "c" if A.controllable[A.event_index(e)] else "u") for a, e, b in A.transitions()
    ]
    pitct.create("TINY", A.n_states, trans, ["idle"])
    codes = pitct.name_converter.NameConverter.event_encode_dict
    ours = dict(zip(A.events, tct_event_numbers(A), strict=True))
    # pitct numbers events in order of first use on a transition; tiny() uses them in
    # alphabet order, so both numberings agree.
    assert {name: k for k, name in codes.items()} == ours
    lines = [
        ln for ln in write_ads(A).splitlines() if ln and ln[0].isdigit() and len(ln.split()) == 3
    ]
    assert sorted(tuple(map(int, ln.split())) for ln in lines) == sorted(
        pitct.trans("TINY", convert=False)
    )


@settings(max_examples=25, deadline=None)
@given(automata(max_states=5, max_events=5))
def test_ads_of_tct_results_round_trip(A):
    """TCT's own minstate output, written as ADS and read back, is unchanged."""
    pytest.importorskip("pitct")
    import tempfile

    from refs import open_pitct

    with tempfile.TemporaryDirectory() as tmp:
        ws = open_pitct(Path(tmp) / "w")
        ws.put(A, "A")
        import pitct

        pitct.minstate("AMIN", "A")
        M = ws.get("AMIN", A.events)
        same(M, read_ads(write_ads(M)))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "G\nState size (State set will be (0,1....,size-1)):\nthree\n",
            r"<string>:3:1: expected the state size \(one integer\), found 'three'",
        ),
        ("G\nState size:\n2\nMarker states:\n0 5\n", r"<string>:5:3: state 5 is out of range 0..1"),
        (
            "G\nState size:\n2\nMarker states:\nVocal states:\nTransitions:\n0 1\n",
            r"<string>:7:4: expected 'source event target', found end of line",
        ),
        (
            "G\nState size:\n2\nMarker states:\nVocal states:\nTransitions:\n0 1 1 1\n",
            r"<string>:7:7: expected 'source event target', found '1'",
        ),
        (
            "G\nState size:\n2\nMarker states:\nVocal states:\nTransitions:\n0 1 1\n0 1 0\n",
            r"<string>:8:1: nondeterministic: state 0 has two transitions on event 1 "
            r"\(to 1 and to 0\)",
        ),
        (
            "G\nState size:\n2\nTransitions:\n",
            r"<string>:4:1: expected 'Marker states:', found 'Transitions:'",
        ),
        ("G\nH\n", r"<string>:2:1: expected 'State size .*', found 'H'"),
        ("G\n", r"<string>:2:1: expected the state size section, found end of file"),
        (
            "# hshc: event 1 = take_off\nG\nState size:\n1\n",
            r"<string>:1:19: expected a JSON string name, found 'take_off'",
        ),
        (
            '# hshc: event 1 = "a"\n# hshc: event 3 = "a"\nG\nState size:\n1\n',
            r"<string>:2:15: duplicate event name 'a'",
        ),
        (
            "G\nState size:\n2\nMarker states:\nVocal states:\nTransitions:\n0 10000 1\n",
            r"<string>:7:3: event label must be in 0..9999, found 10000",
        ),
    ],
)
def test_read_ads_errors(text, message):
    with pytest.raises(AdsFormatError, match="^" + message):
        read_ads(text)


def test_save_ads_and_read_path(tmp_path):
    path = tmp_path / "m.ads"
    save_ads(tiny(), path)
    same(tiny(), read_ads(path))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.ads"]


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_gen_and_ads_agree(data):
    A = data.draw(automata(max_states=6, max_events=6))
    B = read_ads(write_ads(read_gen(write_gen(A))))
    same_up_to_numbering(
        A.replace(observable=np.ones(A.n_events, bool)),
        B.replace(observable=np.ones(B.n_events, bool)),
    )


# =========================================================================== pitct .DES
@settings(max_examples=40, deadline=None)
@given(automata(max_states=6, max_events=5))
def test_read_pitct_des_of_real_pitct_output(A):
    """pitct's own files (a DES we created and its TCT minstate) read like pitct reads them."""
    pytest.importorskip("pitct")
    import tempfile

    import pitct
    from refs import open_pitct

    with tempfile.TemporaryDirectory() as tmp:
        ws = open_pitct(Path(tmp) / "w")
        ws.put(A, "A")
        pitct.minstate("AMIN", "A")
        for name in ("A", "AMIN"):
            ours = read_pitct_des(ws.folder / f"{name}.DES", ws.name_of)
            theirs = ws.get(name, ours.events)  # pitct's API, same alphabet
            same(theirs, ours)


@settings(max_examples=100, deadline=None)
@given(
    st.recursive(
        st.none() | st.booleans() | st.integers(-(2**63), 2**64 - 1) | st.text(max_size=40),
        lambda inner: (
            st.lists(inner, max_size=20)
            | st.dictionaries(st.integers(-1000, 1000) | st.text(max_size=5), inner, max_size=20)
        ),
        max_leaves=60,
    )
)
def test_msgpack_subset_decodes_like_umsgpack(value):
    umsgpack = pytest.importorskip("umsgpack")  # comes with pitct
    from hshc.export.ads import _MsgPack

    assert _MsgPack(umsgpack.packb(value)).value() == value


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"\xc1", r"not a MessagePack file \(unsupported MessagePack type 0xc1 at byte 0\)"),
        (b"\x92\x01", r"not a MessagePack file \(truncated at byte 2\)"),
        (b"\x81\xa4name\xa3tct", r"expected a libtct 2.0 DES"),
        (
            b"\x85\xa4name\xa6libtct\xa7version\xa32.0\xa4size\x01\xa4init\x00\xa6states\x81\x00"
            b"\x81\xa4next\x91\x92\x0b\x05",
            r"state 0: target 5 is out of range 0..0",
        ),
        (
            b"\x85\xa4name\xa6libtct\xa7version\xa32.0\xa4size\x02\xa4init\x00\xa6states\x81\x00"
            b"\x80",
            r"'states' must hold exactly the states 0..1",
        ),
    ],
)
def test_read_pitct_des_errors(tmp_path, data, message):
    path = tmp_path / "X.DES"
    path.write_bytes(data)
    with pytest.raises(AdsFormatError, match=f"^{path}: {message}"):
        read_pitct_des(path)
