"""Read and write TCT ``.ADS`` files (the ASCII DES description TCT reads and writes).

An ADS file is line based.  Lines starting with ``#`` are comments; the first other
line is the DES name; then come four sections, each opened by a header line::

    State size (State set will be (0,1....,size-1)):   one integer n
    Marker states:                                      state numbers, or * for all
    Vocal states:                                       "state output" pairs
    Transitions:                                        "source event target" triples

States are ``0..n-1`` with initial state ``0``.  Events are integers: odd ones are
controllable, even ones uncontrollable.

TCT has no names for events or states, so :func:`write_ads` keeps them in comment
lines that TCT ignores (the *hshc comment convention*)::

    # hshc: name = "robot arm"
    # hshc: event 1 = "take_off"
    # hshc: event 0 = "land"
    # hshc: unobservable 0
    # hshc: state 0 = "A1"

Names are JSON strings, so any name survives.  :func:`read_ads` restores names from
these comments; without them, events are named by their numbers and states have no
names.  :func:`read_pitct_des` reads the ``.DES`` files that pitct (the Python TCT)
keeps in its working directory.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hshc.des.automaton import Automaton, DESError
from hshc.export import rows
from hshc.export.gen import (
    MAX_DIGITS,
    MAX_FILE_STATES,
    _atomic_write,
    read_guarded,
    read_limited,
    short,
)
from hshc.export.rows import CHUNK

__all__ = [
    "AdsFormatError",
    "read_ads",
    "read_pitct_des",
    "save_ads",
    "tct_event_numbers",
    "write_ads",
    "iter_ads",
]


class AdsFormatError(DESError):
    """A TCT ADS text is malformed; the message starts with ``source:line:column:``."""


_HEADERS = {
    "size": "State size (State set will be (0,1....,size-1)):",
    "marker": "Marker states:",
    "vocal": "Vocal states:",
    "trans": "Transitions:",
}
_PREFIX = {
    "size": "State size",
    "marker": "Marker states",
    "vocal": "Vocal states",
    "trans": "Transitions",
}
_HSHC = re.compile(r"#\s*hshc:\s*(\w+)\s*(.*)$")
_WORD = re.compile(r"\S+")


def tct_event_numbers(A: Automaton) -> list[int]:
    """TCT event numbers: the k-th controllable event is ``2k+1``, the k-th uncontrollable ``2k``.

    Parameters
    ----------
    A : Automaton
        An automaton.

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["0"], ["s", "f", "b", "r"], [], "0",
    ...                          controllable=["s", "r"])
    >>> tct_event_numbers(A)
    [1, 0, 2, 3]
    """
    out, odd, even = [], 1, 0
    for c in A.controllable:
        if c:
            out.append(odd)
            odd += 2
        else:
            out.append(even)
            even += 2
    return out


def write_ads(A: Automaton) -> str:
    """The TCT ADS text of ``A``, with names kept in ``# hshc:`` comments.

    The initial state becomes TCT state 0; the other states follow in index order.
    The empty automaton is written with state size 0.

    Parameters
    ----------
    A : Automaton

    Returns
    -------
    str

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["idle", "busy"], ["s", "f"],
    ...     [("idle", "s", "busy"), ("busy", "f", "idle")], "idle", ["idle"], ["s"])
    >>> print(write_ads(A))
    # CTCT ADS auto-generated
    # hshc: name = "M"
    # hshc: event 1 = "s"
    # hshc: event 0 = "f"
    # hshc: state 0 = "idle"
    # hshc: state 1 = "busy"
    <BLANKLINE>
    M
    <BLANKLINE>
    State size (State set will be (0,1....,size-1)):
    # <-- Enter state size, in range 0 to 2000000, on line below.
    2
    <BLANKLINE>
    Marker states:
    # <-- Enter marker states, one per line.
    # To mark all states, enter *.
    # If no marker states, leave line blank.
    # End marker list with blank line.
    0
    <BLANKLINE>
    Vocal states:
    # <-- Enter vocal output states, one per line.
    # Format: State  Vocal_Output.  Vocal_Output in range 10 to 99.
    # Example: 0 10
    # If no vocal states, leave line blank.
    # End vocal list with blank line.
    <BLANKLINE>
    Transitions:
    # <-- Enter transition triple, one per line.
    # Format: Exit_(Source)_State  Transition_Label  Entrance_(Target)_State.
    # Transition_Label in range 0 to 9999.
    # Example: 2 0 1 (for transition labeled 0 from state 2 to state 1).
    0 1 1
    1 0 0
    <BLANKLINE>
    """
    return b"".join(iter_ads(A)).decode("utf-8")


def iter_ads(A: Automaton) -> Iterator[bytes | memoryview]:
    """:func:`write_ads` as UTF-8 chunks, the transitions a column at a time.

    Parameters
    ----------
    A : Automaton
        An automaton.
    """
    num = np.array(tct_event_numbers(A), dtype=np.int64)
    tct = _tct_states(A)
    yield ("\n".join(_ads_header(A, num)) + "\n").encode("utf-8")
    marked = np.sort(tct[A.marked])
    for lo in range(0, len(marked), CHUNK):
        part = marked[lo : lo + CHUNK]
        yield rows.lines(len(part), [rows.Num(part), rows.Text("\n")]).data  # no copy
    yield ("\n".join(_VOCAL_AND_TRANS) + "\n").encode("utf-8")
    for a, e, d in _tct_order(A, tct, num):
        sp, nl = rows.Text(" "), rows.Text("\n")
        fields: list[rows.Text | rows.Num | rows.Tok] = [rows.Num(a), sp, rows.Num(e), sp]
        fields += [rows.Num(d), nl]
        yield rows.lines(len(a), fields).data  # memoryview(array): no copy


#: the .ads lines between the marker list and the transitions (no vocal states)
_VOCAL_AND_TRANS = [
    "",
    _HEADERS["vocal"],
    "# <-- Enter vocal output states, one per line.",
    "# Format: State  Vocal_Output.  Vocal_Output in range 10 to 99.",
    "# Example: 0 10",
    "# If no vocal states, leave line blank.",
    "# End vocal list with blank line.",
    "",
    _HEADERS["trans"],
    "# <-- Enter transition triple, one per line.",
    "# Format: Exit_(Source)_State  Transition_Label  Entrance_(Target)_State.",
    "# Transition_Label in range 0 to 9999.",
    "# Example: 2 0 1 (for transition labeled 0 from state 2 to state 1).",
]


def _tct_states(A: Automaton) -> np.ndarray:
    """TCT's number of each state: the initial state is 0, the others follow in index
    order."""
    tct = np.arange(A.n_states, dtype=np.int64)
    if not A.is_empty:
        tct = np.where(tct < A.initial, tct + 1, tct)
        tct[A.initial] = 0
    return tct


def _ads_header(A: Automaton, num: np.ndarray) -> list[str]:
    """The lines before the marker list: hshc's comments (name, events, unobservable
    events, state names), the DES name and the state size."""
    n = A.n_states
    lines = ["# CTCT ADS auto-generated", f"# hshc: name = {json.dumps(A.name)}"]
    lines += [
        f"# hshc: event {k} = {json.dumps(e)}" for k, e in zip(num.tolist(), A.events, strict=True)
    ]
    unobs = [str(k) for k, o in zip(num.tolist(), A.observable, strict=True) if not o]
    if unobs:
        lines.append(f"# hshc: unobservable {' '.join(unobs)}")
    if A.state_names:
        names = A.state_names
        order = [A.initial] + [i for i in range(n) if i != A.initial]
        lines += [f"# hshc: state {k} = {json.dumps(names[s])}" for k, s in enumerate(order)]
    name_line = re.sub(r"\s+", "_", A.name.strip()) or "DES"
    if any(name_line.startswith(h) for h in _PREFIX.values()):  # not read as a header
        name_line = "DES_" + name_line
    return lines + [
        "",
        name_line,
        "",
        _HEADERS["size"],
        "# <-- Enter state size, in range 0 to 2000000, on line below.",
        str(n),
        "",
        _HEADERS["marker"],
        "# <-- Enter marker states, one per line.",
        "# To mark all states, enter *.",
        "# If no marker states, leave line blank.",
        "# End marker list with blank line.",
    ]


def _tct_order(
    A: Automaton,
    tct: np.ndarray,
    num: np.ndarray,
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(TCT source, event number, TCT target) of the transitions in TCT's order (by source,
    then event number), a chunk at a time.

    A's transitions are sorted by (source, event index); only the initial state's
    transitions move (it is TCT state 0) and each source's transitions are re-sorted by
    event number, so chunks end at source boundaries and are sorted on their own.
    """
    src = A.src
    if not A.n_transitions:
        return
    first = np.zeros(0, dtype=np.int64)
    if not A.is_empty and A.initial != 0:
        lo, hi = np.searchsorted(src, [A.initial, A.initial + 1])
        first = np.arange(lo, hi)
    width = int(num.max(initial=0)) + 1
    bounds = list(range(0, A.n_transitions, CHUNK)) + [A.n_transitions]
    cuts = np.searchsorted(src, src[np.minimum(bounds, A.n_transitions - 1)])
    cuts[-1] = A.n_transitions
    cuts = np.unique(cuts)
    pieces: list[np.ndarray] = [first] if len(first) else []
    pieces += [np.arange(a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    for sel in pieces:
        if len(first) and sel is not first:
            sel = sel[(src[sel] != A.initial)]
        if not len(sel):
            continue
        a = tct[src[sel]]
        e = num[A.evt[sel]]
        key = (a - a[0]) * width + e
        order = np.argsort(key, kind="stable")
        yield a[order], e[order], tct[A.dst[sel[order]]]


def save_ads(A: Automaton, path: str | os.PathLike[str]) -> None:
    """Write :func:`write_ads` of ``A`` to ``path`` atomically (temp file + rename).

    Parameters
    ----------
    A : Automaton
        An automaton.
    path : str | os.PathLike[str]
        The file.
    """
    _atomic_write(Path(path), write_ads(A))


# --------------------------------------------------------------------------- reading
@dataclass
class _Parsed:
    name: str | None = None
    size: int | None = None
    marked: list[int] = field(default_factory=list)
    all_marked: bool = False
    trans: list[tuple[int, int, int, int, int]] = field(default_factory=list)  # +line, col
    ev_names: dict[int, str] = field(default_factory=dict)
    unobs: set[int] = field(default_factory=set)
    st_names: dict[int, str] = field(default_factory=dict)
    hshc_name: str | None = None


class _Reader:
    def __init__(self, text: str, source: str) -> None:
        self.lines = text.splitlines()
        self.source = source
        self.p = _Parsed()
        self.used_names: dict[str, set[str]] = {}

    def error(self, line: int, col: int, msg: str) -> AdsFormatError:
        return AdsFormatError(f"{self.source}:{line}:{col}: {msg}")

    def ints(self, no: int, text: str, count: int | None, what: str) -> list[tuple[int, int]]:
        words = list(_WORD.finditer(text))
        if count is not None and len(words) != count:
            col = words[count].start() + 1 if len(words) > count else len(text) + 1
            found = short(words[count].group()) if len(words) > count else "end of line"
            raise self.error(no, col, f"expected {what}, found {found}")
        out = []
        for w in words:
            if not re.fullmatch(r"-?[0-9]+", w.group()):
                raise self.error(no, w.start() + 1, f"expected {what}, found {short(w.group())}")
            if len(w.group().lstrip("-")) > MAX_DIGITS:
                raise self.error(
                    no,
                    w.start() + 1,
                    f"number {short(w.group(), 20)} is too large (at most {MAX_DIGITS} digits)",
                )
            out.append((int(w.group()), w.start() + 1))
        return out

    def comment(self, no: int, line: str) -> None:
        m = _HSHC.match(line.strip())
        if not m:
            return
        key, rest = m.group(1), m.group(2)
        col = line.index(rest) + 1 if rest else len(line) + 1
        if key == "name":
            self.p.hshc_name = self.json_name(no, col, rest.removeprefix("=").strip())
        elif key in ("event", "state"):
            mm = re.fullmatch(r"(-?[0-9]{1,15})\s*=\s*(.*)", rest)
            if not mm:
                raise self.error(no, col, f"expected '# hshc: {key} <number> = \"<name>\"'")
            k = int(mm.group(1))
            table = self.p.ev_names if key == "event" else self.p.st_names
            if k in table:
                raise self.error(no, col, f"{key} {k} is named twice")
            nm = self.json_name(no, line.index(mm.group(2), col - 1) + 1, mm.group(2))
            used = self.used_names.setdefault(key, set())
            if nm in used:
                raise self.error(no, col, f"duplicate {key} name {short(nm)}")
            table[k] = nm
            used.add(nm)
        elif key == "unobservable":
            self.p.unobs |= {k for k, _ in self.ints(no, rest, None, "an event number")}

    def json_name(self, no: int, col: int, text: str) -> str:
        try:
            v = json.loads(text)
        except json.JSONDecodeError:
            v = None
        if not isinstance(v, str):
            raise self.error(no, col, f"expected a JSON string name, found {short(text)}")
        return v

    def parse(self) -> _Parsed:
        section = None
        for no, raw in enumerate(self.lines, start=1):
            line = raw.rstrip()
            if line.lstrip().startswith("#"):
                self.comment(no, line)
                continue
            if not line.strip():
                continue
            hdr = next((k for k, h in _PREFIX.items() if line.strip().startswith(h)), None)
            if hdr is not None:
                self.header(no, hdr, section)
                section = hdr
                continue
            if section is None:
                if self.p.name is not None:
                    raise self.error(no, 1, f"expected {_HEADERS['size']!r}, found {short(line)}")
                self.p.name = line.strip()
            else:
                self.body(no, section, line)
        if self.p.size is None:
            raise self.error(
                len(self.lines) + 1, 1, "expected the state size section, found end of file"
            )
        return self.p

    def header(self, no: int, hdr: str, section: str | None) -> None:
        order = list(_HEADERS)
        expected = (
            order[0]
            if section is None
            else (order[order.index(section) + 1] if section != "trans" else None)
        )
        if hdr != expected:
            want = "end of file" if expected is None else repr(_HEADERS[expected])
            raise self.error(no, 1, f"expected {want}, found {_HEADERS[hdr]!r}")
        if section == "size" and self.p.size is None:
            raise self.error(no, 1, "expected the state size, found " + repr(_HEADERS[hdr]))

    def body(self, no: int, section: str, line: str) -> None:
        p = self.p
        if section == "size":
            if p.size is not None:
                raise self.error(no, 1, f"expected {_HEADERS['marker']!r}, found {short(line)}")
            ((n, col),) = self.ints(no, line, 1, "the state size (one integer)")
            if n < 0:
                raise self.error(no, col, f"state size must be at least 0, found {n}")
            if n > MAX_FILE_STATES:
                raise self.error(
                    no, col, f"state size {n} is larger than the limit of {MAX_FILE_STATES} states"
                )
            p.size = n
        elif section == "marker":
            if line.strip() == "*":
                p.all_marked = True
                return
            for k, col in self.ints(no, line, None, "a marker state or *"):
                self.check_state(no, col, k)
                p.marked.append(k)
        elif section == "vocal":
            (k, col), (v, vcol) = self.ints(no, line, 2, "'state vocal_output'")
            self.check_state(no, col, k)
        else:
            (a, ca), (e, ce), (b, cb) = self.ints(no, line, 3, "'source event target'")
            self.check_state(no, ca, a)
            self.check_state(no, cb, b)
            if not 0 <= e <= 9999:
                raise self.error(no, ce, f"event label must be in 0..9999, found {e}")
            p.trans.append((a, e, b, no, ca))

    def check_state(self, no: int, col: int, k: int) -> None:
        assert self.p.size is not None  # the size section comes first
        if not 0 <= k < self.p.size:
            raise self.error(no, col, f"state {k} is out of range 0..{self.p.size - 1}")


def read_ads(path_or_text: str | os.PathLike[str]) -> Automaton:
    """Read a TCT ADS file.

    Parameters
    ----------
    path_or_text : str or path-like
        A path, or the text itself (any ``str`` containing a newline is taken as text).

    Returns
    -------
    Automaton
        States ``0..n-1`` with initial state 0.  Events are the ones named in
        ``# hshc: event`` comments (in comment order) followed by the others used in
        transitions (by number); an event without a name comment is named by its
        number.  Odd events are controllable.  States are named only if the file
        carries ``# hshc: state`` comments.

    Raises
    ------
    AdsFormatError
        ``source:line:column: what was expected`` for a malformed file or a
        nondeterministic transition.

    Examples
    --------
    >>> text = '''G
    ... State size (State set will be (0,1....,size-1)):
    ... 2
    ... Marker states:
    ... 0
    ... Vocal states:
    ... Transitions:
    ... 0 11 1
    ... 1 10 0
    ... '''
    >>> G = read_ads(text)
    >>> G, G.events, sorted(G.controllable_events)
    (Automaton('G', states=2, transitions=2, events=2), ('10', '11'), ['11'])
    >>> read_ads(text.replace("1 10 0", "1 10 7"))
    Traceback (most recent call last):
    ...
    hshc.export.ads.AdsFormatError: <string>:9:6: state 7 is out of range 0..1
    """
    if isinstance(path_or_text, os.PathLike) or "\n" not in path_or_text:
        path = Path(path_or_text)
        raw = read_limited(path, "the .ads file")
        text, source = raw.decode("utf-8", errors="replace"), str(path)
    else:
        text, source = path_or_text, "<string>"
    return read_guarded(
        lambda: _read_ads(text, source), AdsFormatError, f"{source}:1:1", ".ads file"
    )


def _read_ads(text: str, source: str) -> Automaton:
    r = _Reader(text, source)
    p = r.parse()
    assert p.size is not None  # parse() checks it
    numbers, names = _ads_events(r, p)
    src, evt, dst = _ads_transitions(r, p, {k: j for j, k in enumerate(numbers)})
    ctrl = np.array([k % 2 == 1 for k in numbers], dtype=bool)
    obs = np.array([k not in p.unobs for k in numbers], dtype=bool)
    name = p.hshc_name if p.hshc_name is not None else (p.name or "DES")
    if p.size == 0:
        return Automaton.empty(name, names, ctrl.tolist(), obs.tolist())
    marked = np.zeros(p.size, dtype=bool)
    marked[p.marked] = True
    if p.all_marked:
        marked[:] = True
    state_names = None
    if p.st_names:
        state_names = [p.st_names.get(k, str(k)) for k in range(p.size)]
        if len(set(state_names)) != p.size:
            raise r.error(1, 1, "state names from '# hshc: state' comments clash with numbers")
    return Automaton.from_arrays(
        name, names, ctrl, p.size, 0, marked, src, evt, dst, observable=obs,
        state_names=state_names,
    )  # fmt: skip


def _ads_events(r: _Reader, p) -> tuple[list[int], list[str]]:
    """TCT event numbers (named ones first, then the numbers only transitions use) and
    their names; a name used by a named and a numbered event is an error."""
    used = sorted({e for _, e, _, _, _ in p.trans} - set(p.ev_names))
    numbers = list(p.ev_names) + used
    names = [p.ev_names.get(k, str(k)) for k in numbers]
    if len(set(names)) != len(names):
        dup = next(x for x in names if names.count(x) > 1)
        raise r.error(1, 1, f"event name {short(dup)} is used by a named and a numbered event")
    return numbers, names


def _ads_transitions(r: _Reader, p, eidx: dict[int, int]) -> tuple[list[int], list[int], list[int]]:
    """The transition columns; a repeated triple is dropped, two targets for one (state,
    event) are an error at the second one's line."""
    seen: dict[tuple[int, int], int] = {}
    src, evt, dst = [], [], []
    for a, e, b, no, col in p.trans:
        key = (a, eidx[e])
        if key in seen:
            if seen[key] != b:
                raise r.error(
                    no,
                    col,
                    f"nondeterministic: state {a} has two transitions on "
                    f"event {e} (to {seen[key]} and to {b})",
                )
            continue
        seen[key] = b
        src.append(a)
        evt.append(eidx[e])
        dst.append(b)
    return src, evt, dst


class _MsgPack:
    """The MessagePack subset libtct writes: maps, arrays, strings, ints, bools, nil."""

    #: deepest nesting of maps and arrays (libtct writes 4 levels)
    MAX_DEPTH = 32

    def __init__(self, data: bytes) -> None:
        self.data, self.pos, self.depth = data, 0, 0

    def take(self, k: int) -> bytes:
        if self.pos + k > len(self.data):
            raise ValueError(f"truncated at byte {self.pos}")
        out = self.data[self.pos : self.pos + k]
        self.pos += k
        return out

    def uint(self, k: int, signed: bool = False) -> int:
        return int.from_bytes(self.take(k), "big", signed=signed)

    def value(self) -> object:
        self.depth += 1
        try:
            if self.depth > self.MAX_DEPTH:
                raise ValueError(f"nested deeper than {self.MAX_DEPTH} levels at byte {self.pos}")
            return self._value()
        finally:
            self.depth -= 1

    def _value(self) -> object:
        b = self.uint(1)
        if b <= 0x7F or b >= 0xE0:
            return b if b <= 0x7F else b - 0x100
        if 0x80 <= b <= 0x8F:
            return self.map(b & 0x0F)
        if 0x90 <= b <= 0x9F:
            return [self.value() for _ in range(b & 0x0F)]
        if 0xA0 <= b <= 0xBF:
            return self.take(b & 0x1F).decode("utf-8")
        simple = {0xC0: None, 0xC2: False, 0xC3: True}
        if b in simple:
            return simple[b]
        sizes = {0xCC: 1, 0xCD: 2, 0xCE: 4, 0xCF: 8, 0xD0: 1, 0xD1: 2, 0xD2: 4, 0xD3: 8}
        if b in sizes:
            return self.uint(sizes[b], signed=b >= 0xD0)
        lengths = {0xD9: 1, 0xDA: 2, 0xDB: 4, 0xDC: 2, 0xDD: 4, 0xDE: 2, 0xDF: 4}
        if b not in lengths:
            raise ValueError(f"unsupported MessagePack type 0x{b:02x} at byte {self.pos - 1}")
        k = self.uint(lengths[b])
        if b <= 0xDB:
            return self.take(k).decode("utf-8")
        if b <= 0xDD:
            return [self.value() for _ in range(k)]
        return self.map(k)

    def map(self, k: int) -> dict[object, object]:
        out: dict[object, object] = {}
        for _ in range(k):
            at = self.pos
            key = self.value()
            if isinstance(key, list | dict):
                raise ValueError(f"a map key at byte {at} is a map or an array")
            out[key] = self.value()
        return out


def _des_states(
    where: str, n: int, states: dict[object, object]
) -> tuple[list[bool], list[tuple[int, int, int]]]:
    """Marking and (source, event, target) triples of a libtct ``states`` map."""
    trans: list[tuple[int, int, int]] = []
    marked = []
    for k in range(n):
        st = states[k]
        if not isinstance(st, dict):
            raise AdsFormatError(f"{where}: state {k}: expected a map, found {short(st)}")
        marked.append(bool(st.get("marked")))
        nxt = st.get("next") or []
        if not isinstance(nxt, list):
            raise AdsFormatError(f"{where}: state {k}: 'next' must be an array, found {short(nxt)}")
        for pair in nxt:
            if (
                not isinstance(pair, list)
                or len(pair) != 2
                or not all(isinstance(v, int) for v in pair)
            ):
                raise AdsFormatError(
                    f"{where}: state {k}: expected [event, target] pairs, found {short(pair)}"
                )
            e, b = pair
            if not 0 <= b < n:
                raise AdsFormatError(f"{where}: state {k}: target {b} is out of range 0..{n - 1}")
            trans.append((k, e, b))
    return marked, trans


def read_pitct_des(
    path: str | os.PathLike[str],
    event_names: Mapping[int, str] | None = None,
    name: str | None = None,
) -> Automaton:
    """Read a ``.DES`` file written by pitct (libtct's MessagePack format, version 2.0).

    Parameters
    ----------
    path : path-like
        The ``.DES`` file (pitct keeps one per DES in its working directory).
    event_names : mapping of int to str, optional
        Names of TCT event numbers; unnamed events are named by their numbers.
    name : str, optional
        Automaton name; the file stem by default (the file itself stores none).

    Returns
    -------
    Automaton
        States ``0..n-1`` without names, initial state as stored; events in increasing
        number order (plus those named in ``event_names``), odd ones controllable.  A
        DES of size 0 is :meth:`Automaton.empty`.

    Raises
    ------
    AdsFormatError
        The file is not a libtct 2.0 DES or is inconsistent; the message says where.

    Notes
    -----
    A TCT DES stores no alphabet: only events used on transitions appear.  The file is
    decoded by a small built-in MessagePack reader, so pitct need not be installed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "M.DES"
    >>> _ = p.write_bytes(  # what pitct.create("M", 2, [(0, 11, 1)], [0]) writes
    ...     b"\\x85\\xa4name\\xa6libtct\\xa7version\\xa32.0\\xa4size\\x02\\xa4init\\x00"
    ...     b"\\xa6states\\x82\\x00\\x83\\xa6marked\\xc3\\xa4next\\x91\\x92\\x0b\\x01"
    ...     b"\\xa5vocal\\x00\\x01\\x83\\xa6marked\\xc2\\xa4next\\xc0\\xa5vocal\\x00")
    >>> M = read_pitct_des(p, {11: "start"})
    >>> M, M.transitions(), sorted(M.controllable_events)
    (Automaton('M', states=2, transitions=1, events=1), [('0', 'start', '1')], ['start'])
    """
    p = Path(path)
    where = str(p)
    data = read_limited(p, "the .des file")
    try:
        raw = _MsgPack(data).value()
    except (ValueError, UnicodeDecodeError) as exc:
        raise AdsFormatError(f"{where}: not a MessagePack file ({exc})") from None
    nm = p.stem if name is None else name
    return read_guarded(
        lambda: _des_automaton(where, raw, event_names, nm), AdsFormatError, where, ".des file"
    )


def _des_automaton(
    where: str, raw: object, event_names: Mapping[int, str] | None, nm: str
) -> Automaton:
    """The automaton of a decoded libtct DES document."""
    if not isinstance(raw, dict) or raw.get("name") != "libtct" or raw.get("version") != "2.0":
        raise AdsFormatError(f"{where}: expected a libtct 2.0 DES (name 'libtct', version '2.0')")
    n, init, states = raw.get("size"), raw.get("init"), raw.get("states")
    if not isinstance(n, int) or n < 0 or not isinstance(states, dict):
        raise AdsFormatError(f"{where}: expected an integer 'size' and a 'states' map")
    if n > MAX_FILE_STATES:
        raise AdsFormatError(
            f"{where}: size {n} is larger than the limit of {MAX_FILE_STATES} states"
        )
    if set(states) != set(range(n)):
        raise AdsFormatError(f"{where}: 'states' must hold exactly the states 0..{n - 1}")
    marked, trans = _des_states(where, n, states)
    label = dict(event_names or {})
    numbers = sorted({e for _, e, _ in trans} | set(label))
    events = [label.get(e, str(e)) for e in numbers]
    ctrl = [e % 2 == 1 for e in numbers]
    if n == 0:
        return Automaton.empty(nm, events, ctrl)
    if not (isinstance(init, int) and 0 <= init < n):
        raise AdsFormatError(f"{where}: initial state {short(init)} is out of range 0..{n - 1}")
    eidx = {e: j for j, e in enumerate(numbers)}
    try:
        return Automaton.from_arrays(
            nm,
            events,
            ctrl,
            n,
            init,
            marked,
            [a for a, _, _ in trans],
            [eidx[e] for _, e, _ in trans],
            [b for _, _, b in trans],
        )
    except DESError as exc:
        raise AdsFormatError(f"{where}: {exc}") from None
