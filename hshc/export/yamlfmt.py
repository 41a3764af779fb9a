"""Write an automaton as an hshc ``kind: automaton`` YAML file (readable, re-loadable).

The text is deterministic: events and states in index order, transitions sorted by
(source, event), strings JSON-quoted (valid YAML).  State names that are not
identifiers (product states such as ``(A1,t1)``) are turned into identifiers and the
original name is kept as the state's description.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator

import numpy as np

from hshc.des import Automaton
from hshc.export import rows
from hshc.export.rows import CHUNK, Field, Num, Strings, Text, Tok

__all__ = ["write_yaml", "iter_yaml", "identifier_names"]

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


def _q(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)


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
    lines += ["kind: automaton", f"name: {_q(re.sub(r'[^A-Za-z0-9_]', '_', A.name))}"]
    if description:
        lines.append(f"description: {_q(description)}")
    lines.append("events:" if A.n_events else "events: []")
    for e, c, o in zip(A.events, A.controllable, A.observable, strict=True):
        lines.append(
            f"  - {{name: {_q(e)}, controllable: {str(bool(c)).lower()}, "
            f"observable: {str(bool(o)).lower()}}}"
        )
    lines.append("states:" if A.n_states else "states: []")
    yield ("\n".join(lines) + "\n").encode("utf-8")
    ids = _StateIds(A)
    for lo in range(0, A.n_states, CHUNK):
        idx = np.arange(lo, min(lo + CHUNK, A.n_states), dtype=np.int64)
        yield _state_lines(ids, idx, idx == A.initial, A.marked[idx]).data  # no copy
    yield b"transitions:\n" if A.n_transitions else b"transitions: []\n"
    evq = Strings([_q(e) for e in A.events])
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
#: Lines the array reader of anonymous automata converts at once.
_ROWS = 1 << 18


def read_anonymous(data: bytes) -> Automaton | None:
    """Read, with array operations on the bytes, a YAML automaton in exactly the layout
    :func:`write_yaml` writes for anonymous states (``q0 .. q{n-1}``, each described by
    its number), events of at most 8 bytes; None for anything else (then
    :func:`read_columns` or the model loader reads it).

    Lines are located by their quotes, the numbers between them parsed eight bytes at a
    time; then each chunk is formatted again by the writer's own code and compared with
    the file's bytes, so anything but the exact layout (a changed constant, a leading
    zero, a stray space) is refused without a check per part.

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
    states = _state_flags(buf, a + len(b"\nstates:\n"), b + 1)
    if states is None:
        return None
    initial, marked = states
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
        state_names=[f"q{i}" for i in range(n)],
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
    return np.ndarray((len(buf) - 7,), dtype="<u8", buffer=buf, strides=(1,))


_MASK = np.array([(1 << (8 * n)) - 1 for n in range(8)] + [(1 << 64) - 1], dtype=np.uint64)
_ZERO_CHARS = np.uint64(0x3030303030303030)


def _numbers_before(words: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray | None:
    """The numbers in bytes ``start[i] .. end[i] - 1`` if they are decimal digits (1 to
    8 of them, ending at least 8 bytes into the buffer); a wrong digit gives a wrong
    number, which the caller's comparison with the formatted text catches."""
    nd = (end - start).astype(np.intp)
    if len(nd) and (nd.min() < 1 or nd.max() > 8):
        return None
    keep = ~_MASK[8 - nd]
    v = (words[end - 8] & keep) | (_ZERO_CHARS & ~keep)  # low 8 - nd bytes become '0'
    v = (v - _ZERO_CHARS) & np.uint64(0x0F0F0F0F0F0F0F0F)
    v = (v * np.uint64(10) + (v >> np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
    v = (v * np.uint64(100) + (v >> np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
    v = (v * np.uint64(10000) + (v >> np.uint64(32))) & np.uint64(0xFFFFFFFF)
    return v.astype(np.int64)


def _state_flags(buf: np.ndarray, lo: int, hi: int) -> tuple[int, np.ndarray] | None:
    """(initial state, marked flags) of the state lines in ``buf[lo:hi]`` if they are
    exactly what the writer writes for anonymous states ``q0, q1, ...``; else None."""
    block = buf[lo:hi]
    q = np.flatnonzero(block == 34)
    n, left = divmod(len(q), 4)
    if left or n == 0:
        return None
    gap = q[2::4] - q[1::4] - 1  # ", initial: true, marked: true, description: "
    initial, marked = (gap == 30) | (gap == 44), (gap == 29) | (gap == 44)
    if int(initial.sum()) != 1:
        return None
    ids = _StateIds(None)
    pos = lo
    for at in range(0, n, _ROWS):
        idx = np.arange(at, min(n, at + _ROWS), dtype=np.int64)
        text = _state_lines(ids, idx, initial[idx], marked[idx])
        if not np.array_equal(text, buf[pos : pos + len(text)]):
            return None
        pos += len(text)
    if pos != hi:
        return None
    return int(np.flatnonzero(initial)[0]), marked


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
    keys = np.array([int.from_bytes(e.encode(), "little") for e in events], dtype=np.uint64)
    korder = np.argsort(keys)
    ksorted = keys[korder]
    evq = Strings([_q(e) for e in events])
    ids = _StateIds(None)
    cols: list[list[np.ndarray]] = [[], [], []]
    at = lo
    while at < hi:
        stop = min(hi, at + _ROWS * 48)
        if stop < hi:  # end the chunk at a line end
            ends = np.flatnonzero(buf[stop : min(hi, stop + 4096)] == 10)
            stop = int(ends[0]) + stop + 1 if len(ends) else hi
        part = _transition_chunk(buf, W, at, stop, ksorted, korder, n)
        if part is None:
            return None
        if not np.array_equal(_transition_lines(ids, evq, *part), buf[at:stop]):
            return None
        for c, p, dt in zip(cols, part, (np.int32, np.int16, np.int32), strict=True):
            c.append(p.astype(dt))  # the automaton's own index types: 10 bytes a row
        at = stop
    return np.concatenate(cols[0]), np.concatenate(cols[1]), np.concatenate(cols[2])


def _transition_chunk(
    buf: np.ndarray,
    W: np.ndarray,
    lo: int,
    hi: int,
    ksorted: np.ndarray,
    korder: np.ndarray,
    n: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The numbers and events between the six quotes of each line of ``buf[lo:hi]``."""
    q = np.flatnonzero(buf[lo:hi] == 34) + lo
    k, left = divmod(len(q), 6)
    if left or k == 0 or q[0] < 8:
        return None
    length = (q[3::6] - q[2::6] - 1).astype(np.intp)
    if length.min() < 1 or length.max() > 8:
        return None
    ew = W[q[2::6] + 1] & _MASK[length]
    pos = np.searchsorted(ksorted, ew)
    pos[pos >= len(ksorted)] = 0
    if not (ksorted[pos] == ew).all():
        return None
    src = _numbers_before(W, q[0::6] + 2, q[1::6])
    dst = _numbers_before(W, q[4::6] + 2, q[5::6])
    if src is None or dst is None or max(int(src.max()), int(dst.max())) >= n:
        return None
    return src, korder[pos].astype(np.int64), dst
