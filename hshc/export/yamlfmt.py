"""Write an automaton as an hshc ``kind: automaton`` YAML file (readable, re-loadable).

The text is deterministic: events and states in index order, transitions sorted by
(source, event), strings JSON-quoted (valid YAML).  State names that are not
identifiers (product states such as ``(A1,t1)``) are turned into identifiers and the
original name is kept as the state's description.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from hshc.des import Automaton
from hshc.export import rows
from hshc.export.rows import CHUNK, Field, Num, Strings, Text, Tok
from hshc.ostune import READ_THREADS

__all__ = ["write_yaml", "iter_yaml", "identifier_names", "event_names"]

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def identifier_names(names: list[str]) -> list[str]:
    """Distinct identifiers for ``names``: ``(A1,t1)`` -> ``A1_t1``; clashes get ``_2``...

    Parameters
    ----------
    names : list[str]

    Examples
    --------
    >>> identifier_names(["(A1,t1)", "A1_t1", "0"])
    ['A1_t1', 'A1_t1_2', 'q0']
    """
    out: list[str] = []
    used: set[str] = set()
    for n in names:
        base = n if _IDENT.match(n) else re.sub(r"[^A-Za-z0-9_]+", "_", n).strip("_")
        if not base or not _IDENT.match(base):
            base = f"q{base}"
        cand, k = base, 2
        while cand in used:
            cand, k = f"{base}_{k}", k + 1
        used.add(cand)
        out.append(cand)
    return out


def event_names(events: list[str]) -> list[str]:
    """Event names a ``kind: automaton`` file accepts: a valid name is kept, another one
    (read from a ``.gen`` or ``.ads`` file: ``a<b``, ``e f``) becomes a distinct
    identifier, its original kept in the event's ``description``.

    Parameters
    ----------
    events : list[str]

    Examples
    --------
    >>> event_names(["uav.go", "a<b", "a_b", "e f"])
    ['uav.go', 'a_b_2', 'a_b', 'e_f']
    """
    used = {e for e in events if _EVENT_NAME.fullmatch(e)}
    out: list[str] = []
    for e in events:
        if _EVENT_NAME.fullmatch(e):
            out.append(e)
            continue
        base = re.sub(r"[^A-Za-z0-9_]+", "_", e).strip("_")
        if not _IDENT.match(base):
            base = f"e{base}"
        cand, k = base, 2
        while cand in used:
            cand, k = f"{base}_{k}", k + 1
        used.add(cand)
        out.append(cand)
    return out


def _q(s: str) -> str:
    """A YAML double-quoted string; characters YAML does not allow raw (DEL, the C1
    controls, U+FFFE/U+FFFF) are escaped as ``\\uXXXX``."""
    return _NONPRINTABLE.sub(
        lambda m: f"\\u{ord(m.group()):04x}", json.dumps(s, ensure_ascii=False)
    )


_NONPRINTABLE = re.compile("[\x7f-\x84\x86-\x9f\ufffe\uffff]")


def write_yaml(A: Automaton, *, description: str = "", header: str = "") -> str:
    """The ``kind: automaton`` YAML text of ``A``.

    Parameters
    ----------
    A : Automaton
    description : str
        Text for the file's ``description`` field.
    header : str
        Comment lines placed at the top (without ``#``).

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["idle", "busy"], ["s", "f"],
    ...     [("idle", "s", "busy"), ("busy", "f", "idle")], "idle", ["idle"], ["s"])
    >>> print(write_yaml(A))
    kind: automaton
    name: "M"
    events:
      - {name: "s", controllable: true, observable: true}
      - {name: "f", controllable: false, observable: true}
    states:
      - {name: "idle", initial: true, marked: true}
      - {name: "busy"}
    transitions:
      - {from: "idle", event: "s", to: "busy"}
      - {from: "busy", event: "f", to: "idle"}
    <BLANKLINE>
    """
    return b"".join(iter_yaml(A, description=description, header=header)).decode("utf-8")


def iter_yaml(
    A: Automaton, *, description: str = "", header: str = ""
) -> Iterator[bytes | memoryview]:
    """:func:`write_yaml` as UTF-8 chunks, the states and transitions a column at a time.

    Parameters
    ----------
    A : Automaton
        An automaton.
    description : str, optional
    header : str, optional
    """
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    name = re.sub(r"[^A-Za-z0-9_]", "_", A.name)
    name = name if _IDENT.match(name) else f"q{name}"  # '0' or '' is not a name
    lines += ["kind: automaton", f"name: {_q(name)}"]
    if description:
        lines.append(f"description: {_q(description)}")
    lines.append("events:" if A.n_events else "events: []")
    names = event_names(list(A.events))
    for e, n, c, o in zip(A.events, names, A.controllable, A.observable, strict=True):
        lines.append(
            f"  - {{name: {_q(n)}, controllable: {str(bool(c)).lower()}, "
            f"observable: {str(bool(o)).lower()}" + (f", description: {_q(e)}}}" if n != e else "}")
        )
    lines.append("states:" if A.n_states else "states: []")
    yield ("\n".join(lines) + "\n").encode("utf-8")
    ids = _StateIds(A)
    for lo in range(0, A.n_states, CHUNK):
        idx = np.arange(lo, min(lo + CHUNK, A.n_states), dtype=np.int64)
        yield _state_lines(ids, idx, idx == A.initial, A.marked[idx]).data  # no copy
    yield b"transitions:\n" if A.n_transitions else b"transitions: []\n"
    evq = Strings([_q(e) for e in names])
    for lo in range(0, A.n_transitions, CHUNK):
        sl = slice(lo, lo + CHUNK)
        yield _transition_lines(ids, evq, A.src[sl], A.evt[sl], A.dst[sl]).data


_FLAG_INIT = Strings(["", ", initial: true"])
_FLAG_MARKED = Strings(["", ", marked: true"])


def _state_lines(
    ids: _StateIds, idx: np.ndarray, initial: np.ndarray, marked: np.ndarray
) -> np.ndarray:
    """The bytes of the state lines of states ``idx``."""
    return rows.lines(
        len(idx),
        [
            Text("  - {name: "),
            *ids.fields(idx),
            Tok(_FLAG_INIT, initial.view(np.int8)),
            Tok(_FLAG_MARKED, marked.view(np.int8)),
            *ids.description_fields(idx),
            Text("}\n"),
        ],
    )


def _transition_lines(
    ids: _StateIds, evq: Strings, src: np.ndarray, evt: np.ndarray, dst: np.ndarray
) -> np.ndarray:
    """The bytes of the transition lines of ``(src, evt, dst)``."""
    return rows.lines(
        len(src),
        [
            Text("  - {from: "),
            *ids.fields(src),
            Text(", event: "),
            Tok(evq, evt),
            Text(", to: "),
            *ids.fields(dst),
            Text("}\n"),
        ],
    )


class _StateIds:
    """Quoted identifiers (and, where they differ, quoted original names) of states."""

    def __init__(self, A: Automaton | None) -> None:
        self.anonymous = A is None or A.state_names is None
        if self.anonymous:  # "0", "1"... become q0, q1... described by the number
            return
        assert A is not None and A.state_names is not None  # not anonymous
        names = list(A.state_names)
        ids = identifier_names(names)
        self.ids = Strings([_q(i) for i in ids])
        differ = [o != i for o, i in zip(names, ids, strict=True)]
        self.differ = np.array(differ, dtype=bool)
        self.orig = Strings([_q(o) if d else "" for o, d in zip(names, differ, strict=True)])
        self.has_description = Strings(["", ", description: "])

    def fields(self, idx: np.ndarray) -> list[Field]:
        """The quoted identifiers of states ``idx`` as fields of :func:`rows.lines`."""
        if self.anonymous:
            return [Text('"q'), Num(idx), Text('"')]
        return [Tok(self.ids, idx)]

    def description_fields(self, idx: np.ndarray) -> list[Field]:
        """``, description: "original name"`` where the identifier differs from it."""
        if self.anonymous:
            return [Text(', description: "'), Num(idx), Text('"')]
        return [Tok(self.has_description, self.differ[idx].view(np.int8)), Tok(self.orig, idx)]


# --------------------------------------------------------------------------- reading
_EVENT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")
_EVENT_LINE = re.compile(
    r'  - \{name: "([^"]*)", controllable: (true|false), '
    r"observable: (true|false)\}"
)
_STATE_LINE = re.compile(
    r'^  - \{name: "([^"]*)"(, initial: true)?(, marked: true)?'
    r'(?:, description: "[^"\n]*")?\}$',
    re.M,
)
_HEAD = re.compile(
    r'(?:#[^\n]*\n)*kind: automaton\nname: "([A-Za-z0-9_]*)"\n'
    r'(?:description: "[^"\n]*"\n)?'
)


def read_columns(text: str) -> Automaton | None:
    """Read a YAML automaton in exactly the layout :func:`write_yaml` writes, fast.

    The states and transitions are read a block at a time (a regular expression over
    the state lines, a split at the quotes of the transition lines) instead of through
    the general YAML model loader.

    Parameters
    ----------
    text : str
        The text.

    Returns
    -------
    Automaton or None
        The automaton the model loader would build from the same text, or None when the
        text is not in the writer's plain layout (escapes, other spacing, unknown names,
        nondeterminism...): then the model loader reads it and reports any problem at
        its line and column.

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["idle", "busy"], ["s", "f"],
    ...     [("idle", "s", "busy"), ("busy", "f", "idle")], "idle", ["idle"], ["s"])
    >>> read_columns(write_yaml(A)).transitions()
    [('idle', 's', 'busy'), ('busy', 'f', 'idle')]
    >>> read_columns("kind: automaton\\nname: M\\n") is None
    True
    """
    if "\\" in text or "\r" in text:
        return None
    head = _HEAD.match(text)
    if head is None or not _IDENT.match(head.group(1)):
        return None
    parts = _blocks(text, head.end())
    if parts is None:
        return None
    ev_block, st_block, tr_block = parts
    events = _events(ev_block)
    if events is None:
        return None
    names, ctrl, obs = events
    states = _STATE_LINE.findall(st_block)
    if len(states) != st_block.count("\n"):
        return None
    if not states:
        return Automaton.empty(head.group(1), names, ctrl, obs) if tr_block == "" else None
    ids = [s[0] for s in states]
    initial = [i for i, s in enumerate(states) if s[1]]
    if len(initial) != 1 or len(set(ids)) != len(ids) or not all(_IDENT.match(s) for s in ids):
        return None
    arrays = _transitions(
        tr_block, {s: i for i, s in enumerate(ids)}, {e: j for j, e in enumerate(names)}
    )
    if arrays is None:
        return None
    src, evt, dst = arrays
    if len(src) > 1:
        key = src * len(names) + evt
        if len(np.unique(key)) != len(key):
            return None  # repeated or nondeterministic: the model loader decides
    return Automaton.from_arrays(
        head.group(1),
        names,
        ctrl,
        len(ids),
        initial[0],
        [bool(s[2]) for s in states],
        src,
        evt,
        dst,
        observable=obs,
        state_names=ids,
    )


def _blocks(text: str, at: int) -> tuple[str, str, str] | None:
    """The event, state and transition lines (each block ends with a newline)."""
    out = []
    rest = text[at:]
    for key in ("events", "states", "transitions"):
        if rest.startswith(f"{key}: []\n"):
            out.append("")
            rest = rest[len(key) + 5 :]
            continue
        if not rest.startswith(f"{key}:\n"):
            return None
        rest = rest[len(key) + 2 :]
        nxt = {"events": "states:", "states": "transitions:", "transitions": None}[key]
        end = len(rest) if nxt is None else rest.find(f"\n{nxt}") + 1
        if end <= 0:
            return None
        out.append(rest[:end])
        rest = rest[end:]
    return (out[0], out[1], out[2]) if rest == "" else None


def _events(block: str) -> tuple[list[str], list[bool], list[bool]] | None:
    lines = block.splitlines()
    found = [_EVENT_LINE.fullmatch(ln) for ln in lines]
    if not all(found):
        return None
    names = [m.group(1) for m in found]  # type: ignore[union-attr]
    if len(set(names)) != len(names) or not all(_EVENT_NAME.fullmatch(e) for e in names):
        return None
    return (
        names,
        [m.group(2) == "true" for m in found],  # type: ignore[union-attr]
        [m.group(3) == "true" for m in found],  # type: ignore[union-attr]
    )


def _transitions(
    block: str,
    sidx: dict[str, int],
    eidx: dict[str, int],
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    if block == "":
        z = np.empty(0, dtype=np.int64)
        return z, z, z
    toks = block.split('"')
    if len(toks) % 6 != 1 or toks[0] != "  - {from: " or toks[-1] != "}\n":
        return None
    if (
        set(toks[2::6]) != {", event: "}
        or set(toks[4::6]) != {", to: "}
        or not set(toks[6:-1:6]) <= {"}\n  - {from: "}
    ):
        return None
    n = len(toks) // 6
    try:
        return (
            np.fromiter(map(sidx.__getitem__, toks[1::6]), np.int64, n),
            np.fromiter(map(eidx.__getitem__, toks[3::6]), np.int64, n),
            np.fromiter(map(sidx.__getitem__, toks[5::6]), np.int64, n),
        )
    except KeyError:
        return None


# --------------------------------------------------------------------------- big files
#: Lines the array reader of anonymous automata converts at once (about 400 kB of the
#: file: its arrays stay in the core's cache; 1 << 18 lines took 1.7 times as long).
_ROWS = 1 << 13


def read_anonymous(data: bytes) -> Automaton | None:
    """Read, with array operations on the bytes, a YAML automaton in exactly the layout
    :func:`write_yaml` writes for anonymous states (``q0 .. q{n-1}``, each described by
    its number), events of at most 8 bytes; None for anything else (then
    :func:`read_columns` or the model loader reads it).

    Lines are located by their quotes; every other byte of a line is then checked in
    place (the constant text between the quotes eight bytes at a time, the numbers as
    decimal digits without a leading zero, the events against the declared names), so
    any departure from the writer's layout (a changed constant, a leading zero, a stray
    space) is refused, and nothing is formatted again.

    Parameters
    ----------
    data : bytes
        The file's content.

    Examples
    --------
    >>> A = Automaton.from_arrays("M", ["s", "f"], [True, False], 2, 0, [True, False],
    ...                           [0, 1], [0, 1], [1, 0])
    >>> read_anonymous(write_yaml(A).encode()).transitions()
    [('q0', 's', 'q1'), ('q1', 'f', 'q0')]
    """
    a = data.find(b"\nstates:\n")
    b = data.find(b"\ntransitions:\n", a)
    if a < 0 or b < 0 or b"\\" in data[:a] or b"\r" in data[:a]:
        return None
    head = read_columns(data[: a + 1].decode("utf-8", "replace") + "states: []\ntransitions: []\n")
    if head is None:  # the same header and events as read_columns takes
        return None
    events = list(head.events)
    if not events or max(len(e.encode()) for e in events) > 8:
        return None
    buf = np.frombuffer(data, dtype=np.uint8)
    states = _state_lines_read(buf, a + len(b"\nstates:\n"), b + 1)
    if states is None:
        return None
    initial, marked, names = states
    n = len(marked)
    arrays = _transition_columns(buf, b + len(b"\ntransitions:\n"), len(data), events, n)
    if arrays is None:
        return None
    src, evt, dst = arrays
    if not _increasing(src, evt, len(events)):
        return None  # unsorted or repeated: the general readers decide
    # checked here: indices in range, (source, event) pairs distinct, q0.. distinct names
    return Automaton.from_arrays(
        head.name,
        events,
        head.controllable,
        n,
        initial,
        marked,
        src,
        evt,
        dst,
        observable=head.observable,
        state_names=names,
        presorted=True,
        check=False,
    )


def _increasing(src: np.ndarray, evt: np.ndarray, m: int) -> bool:
    """Whether the (source, event) pairs strictly increase (a chunk at a time)."""
    for lo in range(0, max(len(src) - 1, 0), _ROWS):
        s = src[lo : lo + _ROWS + 1].astype(np.int64)
        key = s * m + evt[lo : lo + _ROWS + 1]
        if not (key[1:] > key[:-1]).all():
            return False
    return True


def _words(buf: np.ndarray) -> np.ndarray:
    """The 8 bytes starting at every position of ``buf``, as little-endian integers."""
    return np.ndarray((max(len(buf) - 7, 0),), dtype="<u8", buffer=buf, strides=(1,))


_MASK = np.array([(1 << (8 * n)) - 1 for n in range(8)] + [(1 << 64) - 1], dtype=np.uint64)
_ZERO_CHARS = np.uint64(0x3030303030303030)
_HIGH_NIBBLES = np.uint64(0xF0F0F0F0F0F0F0F0)
_SIXES = np.uint64(0x0606060606060606)


def _spells(words: np.ndarray, pos: np.ndarray, const: bytes) -> bool:
    """Whether ``const`` is written at every position ``pos`` (8 bytes per comparison;
    each ``pos + len(const)`` at least 8 bytes before the buffer's end)."""
    for k in range(0, len(const), 8):
        piece = const[k : k + 8]
        w = words[pos + k]
        if len(piece) < 8:
            w = w & _MASK[len(piece)]
        if not (w == np.uint64(int.from_bytes(piece, "little"))).all():
            return False
    return True


#: What the writer puts between a state's two quoted fields, by flags (initial, marked).
_STATE_GAPS = {
    (False, False): b'", description: "',
    (True, False): b'", initial: true, description: "',
    (False, True): b'", marked: true, description: "',
    (True, True): b'", initial: true, marked: true, description: "',
}


def _state_lines_read(
    buf: np.ndarray, lo: int, hi: int
) -> tuple[int, np.ndarray, list[str]] | None:
    """(initial state, marked flags, names) of the state lines in ``buf[lo:hi]`` if they
    are exactly what the writer writes for anonymous states ``q0, q1, ...``; else None."""
    if hi + 8 > len(buf):
        return None
    W = _words(buf)
    parts = _map_chunks(lambda at, stop: _state_chunk(buf, W, at, stop), buf, lo, hi, 40)
    if parts is None:
        return None
    names: list[str] = []
    for first, _i, _m, chunk_names in parts:
        if first != len(names):  # each chunk numbers its states on from the one before
            return None
        names += chunk_names
    flags = np.concatenate([p[1] for p in parts])
    if int(flags.sum()) != 1:
        return None
    return int(np.flatnonzero(flags)[0]), np.concatenate([p[2] for p in parts]), names


def _map_chunks(fn: Callable[[int, int], Any], buf: np.ndarray, lo: int, hi: int, width: int):
    """``fn(at, stop)`` for the chunks of lines of ``buf[lo:hi]`` (see :func:`_line_chunks`),
    in order; None if any is None.  On two cores the chunks go to ``READ_THREADS``
    threads, 8 times as large (numpy lets go of the GIL inside its array operations;
    with chunks of 1 << 16 lines the reader takes 0.55 of the time on one thread)."""
    threads = READ_THREADS if hi - lo > 64 * _ROWS * width else 1
    chunks = list(_line_chunks(buf, lo, hi, width * (8 if threads > 1 else 1)))
    if threads > 1:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(threads) as pool:
            parts = list(pool.map(lambda c: fn(*c), chunks))
    else:
        parts = [fn(*c) for c in chunks]
    return None if any(p is None for p in parts) else parts


def _line_chunks(buf: np.ndarray, lo: int, hi: int, width: int) -> Iterator[tuple[int, int]]:
    """``buf[lo:hi]`` in pieces of about ``_ROWS`` lines of ``width`` bytes, each ending
    at a line end (or at ``hi``)."""
    at = lo
    while at < hi:
        stop = min(hi, at + _ROWS * width)
        if stop < hi:
            ends = np.flatnonzero(buf[stop : min(hi, stop + 4096)] == 10)
            stop = int(ends[0]) + stop + 1 if len(ends) else hi
        yield at, stop
        at = stop


def _word(text: bytes) -> np.uint64:
    return np.uint64(int.from_bytes(text, "little"))


#: A state line's constant text as 8-byte words: ``"}\n  - {name: "q`` from each line's
#: last quote into the next line; ``", description: "`` after the name of a state
#: without flags.
_STATE_JOIN = (_word(b'"}\n  - {'), _word(b'name: "q'))
_PLAIN = (_word(b'", descr'), _word(b"iption: "), _word(b'"'))


def _state_chunk(
    buf: np.ndarray, W: np.ndarray, lo: int, hi: int
) -> tuple[int, np.ndarray, np.ndarray, list[str]] | None:
    """(first state's number, initial flags, marked flags, names) of the lines ``  -
    {name: "q<i>"<flags>, description: "<i>"}`` filling ``buf[lo:hi]``, ``i`` counting
    up by one: the four quotes found, the constants around them and both numbers
    checked."""
    q = np.flatnonzero(buf[lo:hi] == 34) + lo
    n, left = divmod(len(q), 4)
    if left or n == 0 or q[0] != lo + 11 or q[-1] + 3 != hi:
        return None
    if buf[hi - 2] != 0x7D or buf[hi - 1] != 10 or not _spells(W, np.array([lo]), b'  - {name: "q'):
        return None  # the last line's end, the first one's start (the rest from the quotes)
    q0, q1, q2, q3 = q[0::4], q[1::4], q[2::4], q[3::4]
    join = _windows(buf, 16)[q3[:-1]].view("<u8").reshape(n - 1, 2)
    if (q0[1:] - q3[:-1] != 14).any() or (
        (join[:, 0] ^ _STATE_JOIN[0]) | (join[:, 1] ^ _STATE_JOIN[1])
    ).any():
        return None
    gap = q2 - q1 + 1  # the bytes from the one quote to the other, both included
    initial = (gap == len(_STATE_GAPS[True, False])) | (gap == len(_STATE_GAPS[True, True]))
    marked = (gap == len(_STATE_GAPS[False, True])) | (gap == len(_STATE_GAPS[True, True]))
    plain = ~(initial | marked)
    at = _windows(buf, 32)[q1 - 8].view("<u8").reshape(n, 4)  # name's digits, what follows
    w = at[plain]
    if (gap[plain] != len(_STATE_GAPS[False, False])).any() or (
        (w[:, 1] ^ _PLAIN[0]) | (w[:, 2] ^ _PLAIN[1]) | ((w[:, 3] & _MASK[1]) ^ _PLAIN[2])
    ).any():
        return None
    for (i, m), const in _STATE_GAPS.items():
        sel = (initial == i) & (marked == m) & ~plain
        if (gap[sel] != len(const)).any() or not _spells(W, q1[sel], const):
            return None
    nd = q1 - q0 - 2  # the name's digits (after its 'q'); the description has as many
    name = _number_words(at[:, 0], nd)
    keep = ~_MASK[8 - nd]
    if name is None or (q3 - q2 - 1 != nd).any() or ((W[q3 - 8] ^ at[:, 0]) & keep).any():
        return None
    first = int(name[0])
    if (name != np.arange(first, first + n)).any():
        return None
    return first, initial, marked, _quoted_names(buf, q0 + 1, q1)


def _quoted_names(buf: np.ndarray, start: np.ndarray, end: np.ndarray) -> list[str]:
    """The strings ``buf[start[i]:end[i]]`` (ASCII, no quote inside), cut out together."""
    lens = end - start + 1  # each with the quote that ends it, the separator
    offs = np.repeat(start - np.cumsum(lens) + lens, lens) + np.arange(int(lens.sum()))
    return buf[offs].tobytes().decode("ascii").split('"')[:-1]


def _transition_columns(
    buf: np.ndarray,
    lo: int,
    hi: int,
    events: list[str],
    n: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(source, event, target) of the transition lines filling ``buf[lo:hi]``, a chunk of
    lines at a time; None unless they are exactly what the writer writes."""
    if lo == hi:
        z = np.empty(0, dtype=np.int64)
        return z, z, z
    W = _words(buf)
    lookup = _EventLookup(events)
    parts = _map_chunks(
        lambda at, stop: _transition_chunk(buf, W, at, stop, lookup, n), buf, lo, hi, 48
    )
    if parts is None:
        return None
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(3))  # type: ignore


#: A transition line's constant text, as 8-byte words at its quotes: ``"}\n  - {from:
#: "q`` from each line's last quote into the next line, ``", event: "`` at the second
#: quote and ``, to: "q`` after the fourth.
_JOIN = (_word(b'"}\n  - {'), _word(b'from: "q'))
_EVENT = (_word(b'", event'), _word(b': "'))
_TO = _word(b', to: "q')
_START = b'  - {from: "q'
#: Quote-to-quote distances of a line that do not depend on its numbers and event.
_FIXED_GAPS = np.array([10, 7, 14])


def _windows(buf: np.ndarray, width: int) -> np.ndarray:
    """The ``width`` bytes starting at every position of ``buf`` (one gather of such a
    window costs about as much as one of a single byte)."""
    return np.ndarray((max(len(buf) - width + 1, 0),), dtype=f"V{width}", buffer=buf, strides=(1,))


def _transition_chunk(
    buf: np.ndarray,
    W: np.ndarray,
    lo: int,
    hi: int,
    lookup: _EventLookup,
    n: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The numbers and events of the lines ``  - {from: "q<s>", event: "<e>", to:
    "q<d>"}`` filling ``buf[lo:hi]``: the six quotes of each line found, every byte
    between them checked.  Three gathers per line: 32 bytes around the second quote
    (source number, ``", event: "``, event), 24 around the last (target number, the
    text to the next line's first number) and the 8 after the fourth."""
    q = np.flatnonzero(buf[lo:hi] == 34) + lo
    k, left = divmod(len(q), 6)
    if left or k == 0 or q[0] != lo + 11 or q[-1] + 3 != hi:
        return None
    if buf[hi - 2] != 0x7D or buf[hi - 1] != 10 or not _spells(W, np.array([lo]), _START):
        return None  # the last line's end, the first one's start (the rest from the quotes)
    flat = np.empty(6 * k, dtype=np.int64)
    np.subtract(q[1:], q[:-1], out=flat[:-1])
    flat[-1] = 14  # the next chunk's first line is checked by that chunk
    gaps = flat.reshape(k, 6)
    if (gaps[:, 1::2] != _FIXED_GAPS).any():
        return None
    q1, q5 = q[1::6], q[5::6]
    at1 = _windows(buf, 32)[q1 - 8].view("<u8").reshape(k, 4)
    at5 = np.empty((k, 3), dtype=np.uint64)
    at5[:-1] = _windows(buf, 24)[q5[:-1] - 8].view("<u8").reshape(k - 1, 3)
    at5[-1, 0], at5[-1, 1:] = W[q5[-1] - 8], _JOIN  # the file may end after the last
    if (
        ((at5[:, 1] ^ _JOIN[0]) | (at5[:, 2] ^ _JOIN[1])).any()
        or ((at1[:, 1] ^ _EVENT[0]) | ((at1[:, 2] & _MASK[3]) ^ _EVENT[1])).any()
        or (W[q[3::6] + 1] != _TO).any()
    ):
        return None
    evt = lookup((at1[:, 2] >> np.uint64(24)) | (at1[:, 3] << np.uint64(40)), gaps[:, 2] - 1)
    src = _number_words(at1[:, 0], gaps[:, 0] - 2)
    dst = _number_words(at5[:, 0], gaps[:, 4] - 2)
    if evt is None or src is None or dst is None or max(int(src.max()), int(dst.max())) >= n:
        return None
    return src, evt, dst


#: The smallest number of each count of digits (a leading zero makes it smaller).
_SMALLEST = np.array([0, 0] + [10**i for i in range(1, 8)], dtype=np.int64)


def _number_words(words: np.ndarray, nd: np.ndarray) -> np.ndarray | None:
    """The numbers written in the last ``nd[i]`` bytes of ``words[i]`` (8 bytes, little
    endian), or None unless every one is 1 to 8 decimal digits without a leading zero,
    as the writer writes them."""
    if len(nd) and (nd.min() < 1 or nd.max() > 8):
        return None
    keep = ~_MASK[8 - nd]
    v = (words & keep) ^ (_ZERO_CHARS & keep)  # digits become 0..9, the rest 0
    if (((v + _SIXES) | v) & _HIGH_NIBBLES).any():  # a byte that was not a digit
        return None
    v = (v * np.uint64(10) + (v >> np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
    v = (v * np.uint64(100) + (v >> np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
    v = ((v * np.uint64(10000) + (v >> np.uint64(32))) & np.uint64(0xFFFFFFFF)).astype(np.int32)
    if (v < _SMALLEST[nd]).any():
        return None
    return v  # int32: the automaton's own index type


class _EventLookup:
    """Event indices of names of at most 8 bytes read as little-endian words: a table
    indexed by a multiplicative hash of the word, each hit then compared with the name
    (a binary search of the sorted words where no small table separates them)."""

    def __init__(self, events: list[str]) -> None:
        enc = [e.encode() for e in events]
        self.keys = np.array([int.from_bytes(e, "little") for e in enc], dtype=np.uint64)
        self.lens = np.array([len(e) for e in enc], dtype=np.int64)
        self.table: np.ndarray | None = None
        bits = max(len(enc) - 1, 1).bit_length() + 4  # a table 16 times the events
        for mult in range(0x9E3779B97F4A7C15, 0x9E3779B97F4A7C15 + 64 * 2, 2):
            m, shift = np.uint64(mult), np.uint64(64 - bits)
            h = (self.keys * m) >> shift
            if len(np.unique(h)) == len(h):
                self.mult, self.shift = m, shift
                self.table = np.full(1 << bits, 0, dtype=np.int16)
                self.table[h.astype(np.intp)] = np.arange(len(enc))
                break
        self.order = np.argsort(self.keys).astype(np.int16)

    def __call__(self, words: np.ndarray, length: np.ndarray) -> np.ndarray | None:
        """The event written in the first ``length[i]`` bytes of ``words[i]`` (None if a
        name is not an event)."""
        if length.min() < 1 or length.max() > 8:
            return None
        ew = words & _MASK[length]
        if self.table is not None:
            idx = self.table[((ew * self.mult) >> self.shift).astype(np.intp)]
        else:
            pos = np.searchsorted(self.keys[self.order], ew)
            idx = self.order[np.minimum(pos, len(self.keys) - 1)]
        if ((self.keys[idx] != ew) | (self.lens[idx] != length)).any():
            return None
        return idx
