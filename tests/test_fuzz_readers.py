"""Issue 11, class 4: the interchange readers (.gen, .ads, .des) raise only their own errors.

Each reader gets the issue's examples (a character reference out of range, a
5000-digit number, a deeply nested or odd ``.des``) and a hypothesis fuzz test over
token soups and mutations of valid files; whatever the input, the reader returns an
automaton or raises a :class:`~hshc.des.DESError` (GenFormatError, AdsFormatError)
whose message starts with the source.  Sizes are bounded (``MAX_FILE_STATES``).
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hshc.des import Automaton, DESError
from hshc.export import read_ads, read_gen, read_pitct_des, write_ads, write_gen
from hshc.export.ads import AdsFormatError
from hshc.export.gen import MAX_FILE_STATES, GenFormatError

FUZZ = settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

M = Automaton.from_lists(
    "M",
    ["idle", "busy", "down"],
    ["s", "f", "b", "r"],
    [("idle", "s", "busy"), ("busy", "f", "idle"), ("busy", "b", "down"), ("down", "r", "idle")],
    "idle",
    ["idle"],
    ["s", "r"],
)
GEN = write_gen(M)
ADS = write_ads(M)


def _own_error(read, data) -> None:
    """``read(data)`` returns an Automaton or raises the project's own error type."""
    try:
        out = read(data)
    except DESError as e:
        assert str(e) and len(str(e)) < 400, str(e)
        return
    assert isinstance(out, Automaton)


def _mutate(draw, text: str, pieces: list[str]) -> str:
    for _ in range(draw(st.integers(1, 5))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["delete", "insert", "duplicate"]))
        if op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 12)) :]
        elif op == "insert":
            text = text[:i] + draw(st.sampled_from(pieces)) + text[i:]
        else:
            j = draw(st.integers(i, min(len(text), i + 40)))
            text = text[:j] + text[i:j] + text[j:]
    return text


# ------------------------------------------------------------------ .gen
GEN_PIECES = [
    "<Generator>",
    "</Generator>",
    "<Alphabet>",
    "</Alphabet>",
    "<States>",
    "</States>",
    "<TransRel>",
    "</TransRel>",
    "<InitStates>",
    "</InitStates>",
    "<MarkedStates>",
    "</MarkedStates>",
    "<Consecutive>",
    "</Consecutive>",
    '<Generator name="&#99999999;">',
    "+C+",
    "+o+",
    "+Co+",
    "+x+",
    " a ",
    " b ",
    " s ",
    " idle ",
    " 1 ",
    " 2 ",
    " 0 ",
    " -1 ",
    ' "q" ',
    ' "&#99999999;" ',
    ' "&#x110000;" ',
    " &#xD800; ",
    " &#0; ",
    " x#3 ",
    " y#0 ",
    " " + "9" * 5000 + " ",
    " 1e999 ",
    " 0x1F ",
    "%",
    "\n",
    "<",
    ">",
    '"',
    "<!x>",
    "<?xml?>",
    "<a b=>",
    " 100000000000 ",
    "&amp;",
    "&#1234567890123;",
]


@st.composite
def gen_texts(draw) -> str:
    if draw(st.booleans()):
        return _mutate(draw, GEN, GEN_PIECES)
    return "".join(draw(st.lists(st.sampled_from(GEN_PIECES), max_size=40)))


@FUZZ
@given(gen_texts())
def test_fuzz_read_gen(text):
    _own_error(read_gen, text if "<" in text else "<" + text)


@pytest.mark.parametrize(
    "text, message",
    [
        ('<Generator> <Alphabet> "&#99999999;" </Alphabet>', "is not a valid character"),
        ("<Generator> <Alphabet> &#x110000; </Alphabet>", "is not a valid character"),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> " + "9" * 5000 + " </States>",
            "is too large (at most 15 digits)",
        ),
        (
            "<Generator> <Alphabet> a </Alphabet> <States> <Consecutive> 1 100000000000 "
            "</Consecutive> </States>",
            f"has more than {MAX_FILE_STATES} states",
        ),
    ],
)
def test_gen_examples_of_the_issue(text, message):
    with pytest.raises(GenFormatError, match=r"^<string>:1:\d+: .*" + re.escape(message)):
        read_gen(text)


def test_gen_file_must_be_a_regular_file(tmp_path):
    import os

    fifo = tmp_path / "p.gen"
    os.mkfifo(fifo)
    with pytest.raises(GenFormatError, match="not a regular file"):
        read_gen(fifo)


# ------------------------------------------------------------------ .ads
ADS_PIECES = [
    "\n",
    "State size (State set will be (0,1....,size-1)):\n",
    "Marker states:\n",
    "Vocal states:\n",
    "Transitions:\n",
    "*\n",
    "0\n",
    "1\n",
    "-3\n",
    "0 1 1\n",
    "1 0 0\n",
    "0 10000 1\n",
    "2 1 0\n",
    "9" * 5000 + "\n",
    "50000000\n",
    "0 " + "7" * 5000 + " 1\n",
    '# hshc: event 1 = "s"\n',
    '# hshc: event 1 = "f"\n',
    "# hshc: state 0 = 1\n",
    "# hshc: state " + "1" * 5000 + ' = "x"\n',
    "# hshc: unobservable 1 2\n",
    '# hshc: name = "\\ud800"\n',
    '# hshc: event 3 = "\\u0000"\n',
    "x y\n",
    "\t\n",
]


@st.composite
def ads_texts(draw) -> str:
    if draw(st.booleans()):
        return _mutate(draw, ADS, ADS_PIECES)
    return "G\n" + "".join(draw(st.lists(st.sampled_from(ADS_PIECES), max_size=30)))


@FUZZ
@given(ads_texts())
def test_fuzz_read_ads(text):
    _own_error(read_ads, text if "\n" in text else text + "\n")


@pytest.mark.parametrize(
    "size, message",
    [
        ("9" * 5000, "is too large (at most 15 digits)"),
        ("50000000", f"larger than the limit of {MAX_FILE_STATES} states"),
    ],
)
def test_ads_examples_of_the_issue(size, message):
    text = ADS.replace("\n3\n", f"\n{size}\n")
    with pytest.raises(AdsFormatError, match=r"^<string>:\d+:1: .*" + re.escape(message)):
        read_ads(text)


# ------------------------------------------------------------------ .des (MessagePack)
def pack(v) -> bytes:
    """A small MessagePack encoder (the subset libtct writes, plus odd shapes)."""
    if v is None:
        return b"\xc0"
    if v is True or v is False:
        return b"\xc3" if v else b"\xc2"
    if isinstance(v, int):
        if 0 <= v <= 0x7F:
            return bytes([v])
        if -32 <= v < 0:
            return struct.pack("b", v)
        if 0 <= v < 2**64:
            return b"\xcf" + v.to_bytes(8, "big")
        return b"\xd3" + max(-(2**63), min(v, 2**63 - 1)).to_bytes(8, "big", signed=True)
    if isinstance(v, str):
        b = v.encode()
        return (bytes([0xA0 | len(b)]) if len(b) < 32 else b"\xd9" + bytes([len(b)])) + b
    if isinstance(v, list):
        return b"\xdc" + len(v).to_bytes(2, "big") + b"".join(pack(x) for x in v)
    assert isinstance(v, dict)
    return b"\xde" + len(v).to_bytes(2, "big") + b"".join(pack(k) + pack(x) for k, x in v.items())


def des_doc(n: int = 2) -> dict:
    states = {k: {"marked": k == 0, "next": [[11, (k + 1) % n]], "vocal": 0} for k in range(n)}
    return {"name": "libtct", "version": "2.0", "size": n, "init": 0, "states": states}


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.sampled_from(
        ["name", "libtct", "version", "2.0", "size", "init", "states", "marked", "next", "vocal"]
    ),
)
values = st.recursive(
    scalars,
    lambda kids: st.one_of(st.lists(kids, max_size=4), st.dictionaries(scalars, kids, max_size=4)),
    max_leaves=20,
)


@st.composite
def des_bytes(draw) -> bytes:
    kind = draw(st.sampled_from(["doc", "shape", "bytes", "mutated"]))
    if kind == "doc":  # right header, odd body
        doc = des_doc(draw(st.integers(0, 3)))
        key = draw(st.sampled_from(["size", "init", "states", "name"]))
        doc[key] = draw(values)
        return pack(doc)
    if kind == "shape":
        return pack(draw(values))
    if kind == "bytes":
        return draw(st.binary(max_size=64))
    data = bytearray(pack(des_doc(3)))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(data) - 1))
        data[i] = draw(st.integers(0, 255))
    return bytes(data)


@FUZZ
@given(des_bytes())
def test_fuzz_read_pitct_des(tmp_path, data):
    p = tmp_path / "F.DES"
    p.write_bytes(data)
    _own_error(read_pitct_des, p)


def test_des_examples_of_the_issue(tmp_path):
    p = tmp_path / "D.DES"
    p.write_bytes(b"\x91" * 100_000 + b"\xc0")  # arrays nested 100000 deep
    with pytest.raises(AdsFormatError, match="nested deeper than 32 levels"):
        read_pitct_des(p)
    p.write_bytes(b"\x81\x90\x00")  # a map whose key is an array (unhashable)
    with pytest.raises(AdsFormatError, match="a map key at byte 1 is a map or an array"):
        read_pitct_des(p)
    doc = des_doc(2)
    doc["size"] = 2**62  # set(range(n)) would never finish
    p.write_bytes(pack(doc))
    with pytest.raises(AdsFormatError, match=f"limit of {MAX_FILE_STATES} states"):
        read_pitct_des(p)
    doc = des_doc(2)
    doc["states"][0]["next"] = 5
    p.write_bytes(pack(doc))
    with pytest.raises(AdsFormatError, match="'next' must be an array"):
        read_pitct_des(p)


def test_des_valid_document_reads(tmp_path):
    p = tmp_path / "G.DES"
    p.write_bytes(pack(des_doc(3)))
    A = read_pitct_des(p, {11: "go"})
    assert (A.n_states, A.n_transitions, A.events) == (3, 3, ("go",))


def test_unknown_errors_are_still_own_errors(monkeypatch):
    """A defect deep in a reader surfaces as its format error, not a traceback."""
    import hshc.export.gen as gen

    def broken(*_a, **_k):
        raise TypeError("unhashable type: 'list'")

    monkeypatch.setattr(gen, "_state_names", broken)
    with pytest.raises(
        GenFormatError,
        match=r"^<string>:1:1: cannot read this .gen file "
        r"\(TypeError: ",
    ):
        read_gen(GEN)


def test_fifo_is_refused_by_every_reader(tmp_path):
    import os

    for name, read in (("f.ads", read_ads), ("f.DES", read_pitct_des)):
        os.mkfifo(tmp_path / name)
        with pytest.raises(DESError, match="not a regular file"):
            read(Path(tmp_path / name))


def test_diagram_of_a_huge_automaton_is_refused(tmp_path):
    from typer.testing import CliRunner

    from hshc.cli import MAX_DIAGRAM_STATES, app

    p = tmp_path / "big.ads"
    p.write_text(ADS.replace("\n3\n", f"\n{MAX_DIAGRAM_STATES + 1}\n"), encoding="utf-8")
    r = CliRunner().invoke(app, ["diagram", str(p), "--out", str(tmp_path / "big.dot")])
    assert r.exit_code == 2, r.output
    assert "too many for a diagram" in r.output
    assert not (tmp_path / "big.dot").exists()
