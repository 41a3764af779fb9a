"""Read and write libFAUDES ``.gen`` files (the generator token format).

The format is the one ``faudes.Generator.Write()`` and ``faudes.System.Write()``
produce: a ``<Generator name="..." ftype="System">`` element holding the sections
``<Alphabet>``, ``<States>``, ``<TransRel>``, ``<InitStates>`` and ``<MarkedStates>``.
Event attributes follow the event as an option token: ``+C+`` controllable, ``+o+``
unobservable, ``+Co+`` both (``+F+`` forcible and ``+A+`` high-level are read and
ignored).  States are either anonymous (an integer index) or named (a symbol,
optionally with an explicit index ``name#7``); ``<Consecutive> a b </Consecutive>``
stands for the anonymous states ``a..b``.  ``%`` starts a comment that runs to the end
of the line.  Symbols whose first character is not a letter are double-quoted, and
``&``, ``<``, ``>`` are written as XML entities.

:func:`write_gen` returns the same bytes libFAUDES writes for the same system (layout,
statistics comment and all), so a ``.gen`` file diffs cleanly against one saved by
libFAUDES.  The older layout with a bare name string after ``<Generator>`` is read too.
"""

from __future__ import annotations

import bisect
import os
import re
from collections.abc import Container, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hshc.des.automaton import MAX_EVENTS, Automaton, DESError
from hshc.export import rows
from hshc.export.rows import CHUNK
from hshc.fsio import write_atomic

__all__ = ["GenFormatError", "read_gen", "write_gen", "iter_gen", "save_gen"]


class GenFormatError(DESError):
    """A ``.gen`` text is malformed, or an automaton cannot be written as one.

    Read errors start with ``source:line:column:`` of the offending token.
    """


#: Most states an interchange file (.gen, .ads, .des) may declare.
MAX_FILE_STATES = 10_000_000
#: Largest interchange file read, in bytes (a .gen of TL(10,2)'s supervisor, 26 M
#: transitions, is 1.1 GiB).
MAX_FILE_BYTES = 2 << 30
#: Most digits of a number in an interchange file (state indices, sizes, labels).
MAX_DIGITS = 15


#: What a reader's own defect can raise; it still reaches the user as a located error.
READER_DEFECTS = (
    ValueError,
    TypeError,
    KeyError,
    IndexError,
    OverflowError,
    RecursionError,
    MemoryError,
)


def read_guarded(read, error: type[DESError], where: str, what: str):
    """``read()``, with any defect of the reader (not a :class:`DESError` it raises on
    purpose) turned into ``error`` at ``where``: the user never sees a traceback.

    Parameters
    ----------
    read
    error : type[DESError]
    where : str
    what : str
    """
    try:
        return read()
    except DESError:
        raise
    except READER_DEFECTS as e:
        raise error(
            f"{where}: cannot read this {what} ({type(e).__name__}: {short(str(e), 60)})"
        ) from None


def short(text: object, limit: int = 40) -> str:
    """``repr`` of ``text`` cut to about ``limit`` characters, for messages.

    >>> short("x" * 100, 5)
    "'xxxxx...'"

    Parameters
    ----------
    text : object
        The text.
    limit : int, optional
    """
    t = text if isinstance(text, str) else str(text)
    return repr(t[:limit])[:-1] + "...'" if len(t) > limit else repr(t)


def _cut(text: str, limit: int = 40) -> str:
    """``text`` cut to ``limit`` characters (with ``...``), unquoted, for messages."""
    return text if len(text) <= limit else text[:limit] + "..."


def read_limited(path: Path, what: str) -> bytes:
    """The bytes of the regular file ``path``, refusing FIFOs, devices and huge files.

    Parameters
    ----------
    path : Path
        The file.
    what : str
    """
    import stat

    try:
        st = os.stat(path)
    except OSError as e:
        raise GenFormatError(f"{path}:1:1: cannot read {what} ({e.strerror or e})") from None
    if not stat.S_ISREG(st.st_mode):
        raise GenFormatError(f"{path}:1:1: not a regular file")
    if st.st_size > MAX_FILE_BYTES:
        raise GenFormatError(
            f"{path}:1:1: {what} of {st.st_size} bytes is larger than the "
            f"limit of {MAX_FILE_BYTES} bytes"
        )
    try:
        return path.read_bytes()
    except OSError as e:
        raise GenFormatError(f"{path}:1:1: cannot read {what} ({e.strerror or e})") from None


# --------------------------------------------------------------------------- tokens
_ENTITY = re.compile(r"&(lt|gt|amp|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);")
_ENTITIES = {"lt": "<", "gt": ">", "amp": "&", "quot": '"', "apos": "'"}
_INT = re.compile(r"[0-9]+")
_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|0x[0-9a-fA-F]+")
_ATTR = re.compile(r'\s*([A-Za-z_][\w.-]*)\s*=\s*"([^"]*)"')


def _unescape(s: str) -> str:
    def sub(m: re.Match[str]) -> str:
        k = m.group(1)
        if not k.startswith("#"):
            return _ENTITIES[k]
        digits = k[2:] if k.startswith("#x") else k[1:]
        code = int(digits, 16 if k.startswith("#x") else 10) if len(digits) <= 8 else -1
        if not 0 <= code <= 0x10FFFF or 0xD800 <= code <= 0xDFFF:
            raise ValueError(
                f"character reference {short('&' + k + ';', 20)} is not a valid character"
            )
        return chr(code)

    return _ENTITY.sub(sub, s)


@dataclass(frozen=True)
class _Tok:
    kind: str  # "begin", "end", "option", "string", "int", "number", "eof"
    value: str
    line: int
    col: int
    quoted: bool = False
    attrs: dict[str, str] = field(default_factory=dict)

    def describe(self) -> str:
        if self.kind == "begin":
            return f"<{_cut(self.value)}>"
        if self.kind == "end":
            return f"</{_cut(self.value)}>"
        if self.kind == "eof":
            return "end of file"
        if self.kind == "option":
            return f"option +{_cut(self.value)}+"
        if self.kind == "string":
            return f"symbol {short(self.value)}"
        return f"number {_cut(self.value)}"


_LEX = re.compile(
    r"""(?P<space>\s+)
      | (?P<comment>%[^\n]*)
      | (?P<markup><[^>]*>?)
      | (?P<quoted>"[^"\n]*"?)
      | (?P<word>[^\s<"]+)""",
    re.VERBOSE,
)


class _Lexer:
    """Splits the text with one master regex; positions come from a table of line starts."""

    def __init__(self, text: str, source: str) -> None:
        self.text, self.source = text, source
        self.bol = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(self, pos: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.bol, pos)
        return line, pos - self.bol[line - 1] + 1

    def error(self, line: int, col: int, msg: str) -> GenFormatError:
        return GenFormatError(f"{self.source}:{line}:{col}: {msg}")

    def tokens(self) -> list[_Tok]:
        out: list[_Tok] = []
        for m in _LEX.finditer(self.text):
            kind = m.lastgroup
            if kind in ("space", "comment"):
                continue
            line, col = self.where(m.start())
            try:
                self._token(out, kind, m.group(), line, col)
            except ValueError as e:
                if isinstance(e, GenFormatError):
                    raise
                raise self.error(line, col, str(e)) from None
        out.append(_Tok("eof", "", *self.where(len(self.text))))
        return out

    def _token(self, out: list[_Tok], kind: str | None, tok: str, line: int, col: int) -> None:
        """Append the token(s) of one lexeme ``tok`` (ValueError for a bad one)."""
        if kind == "markup":
            out.extend(self._markup(tok, line, col))
        elif kind == "quoted":
            if len(tok) < 2 or not tok.endswith('"'):
                raise self.error(line, col, "unterminated quoted string")
            out.append(_Tok("string", _unescape(tok[1:-1]), line, col, True))
        elif len(tok) > 2 and tok[0] == "+" and tok[-1] == "+":
            out.append(_Tok("option", tok[1:-1], line, col))
        elif tok.isdigit() and tok.isascii():
            if len(tok) > MAX_DIGITS:
                raise ValueError(
                    f"number {short(tok, 20)} is too large (at most {MAX_DIGITS} digits)"
                )
            out.append(_Tok("int", tok, line, col))
        elif _NUMBER.fullmatch(tok):
            out.append(_Tok("number", tok, line, col))
        else:
            out.append(_Tok("string", _unescape(tok), line, col))

    def _markup(self, tok: str, line: int, col: int) -> list[_Tok]:
        if not tok.endswith(">"):
            raise self.error(line, col, "unterminated markup: '<' without '>'")
        body = tok[1:-1]
        if body.startswith(("?", "!")):
            raise self.error(
                line, col, "XML files are not supported; save with Write(), not XWrite()"
            )
        closing = body.startswith("/")
        empty = body.endswith("/") and not closing
        body = body.strip("/")
        m = re.match(r"\s*([A-Za-z_][\w.-]*)", body)
        if not m:
            raise self.error(line, col, f"malformed markup {short(tok)}")
        tag, rest = m.group(1), body[m.end() :]
        attrs: dict[str, str] = {}
        while rest.strip():
            a = _ATTR.match(rest)
            if not a:
                raise self.error(
                    line, col, f"malformed attribute in <{_cut(tag)}>: {short(rest.strip())}"
                )
            attrs[a.group(1)] = _unescape(a.group(2))
            rest = rest[a.end() :]
        if closing:
            return [_Tok("end", tag, line, col)]
        begin = _Tok("begin", tag, line, col, attrs=attrs)
        return [begin, _Tok("end", tag, line, col)] if empty else [begin]


# --------------------------------------------------------------------------- parser
class _Parser:
    def __init__(self, text: str, source: str) -> None:
        self.lex = _Lexer(text, source)
        self.toks = self.lex.tokens()
        self.i = 0

    def peek(self) -> _Tok:
        return self.toks[self.i]

    def next(self) -> _Tok:
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def error(self, tok: _Tok, msg: str) -> GenFormatError:
        return self.lex.error(tok.line, tok.col, msg)

    def expected(self, tok: _Tok, what: str) -> GenFormatError:
        return self.error(tok, f"expected {what}, found {tok.describe()}")

    def begin(self, tag: str) -> _Tok:
        tok = self.next()
        if tok.kind != "begin" or tok.value != tag:
            raise self.expected(tok, f"<{tag}>")
        return tok

    def at_end(self, tag: str) -> bool:
        tok = self.peek()
        if tok.kind == "end" and tok.value == tag:
            self.i += 1
            return True
        if tok.kind in ("end", "eof"):
            raise self.expected(tok, f"</{tag}>")
        return False

    # ---- sections
    def alphabet(self) -> tuple[list[str], list[bool], list[bool]]:
        self.begin("Alphabet")
        events: list[str] = []
        seen: set[str] = set()  # a set: the list's `in` made 300 k events quadratic
        ctrl: list[bool] = []
        obs: list[bool] = []
        while not self.at_end("Alphabet"):
            tok = self.next()
            if tok.kind != "string":
                raise self.expected(tok, "an event name")
            if tok.value in seen:
                raise self.error(tok, f"duplicate event {short(tok.value)}")
            if len(events) >= MAX_EVENTS:
                raise self.error(tok, f"more than {MAX_EVENTS} events (event indices are 16-bit)")
            seen.add(tok.value)
            c, o = False, True
            if self.peek().kind == "option":
                c, o = self._flags(self.next(), tok.value)
            events.append(tok.value)
            ctrl.append(c)
            obs.append(o)
        return events, ctrl, obs

    def _flags(self, tok: _Tok, event: str) -> tuple[bool, bool]:
        c, o = False, True
        for ch in tok.value:
            if ch in "Cc":
                c = ch == "C"
            elif ch in "Oo":
                o = ch == "O"
            elif ch not in "FfAa":
                raise self.error(
                    tok,
                    f"unknown event attribute {short(ch)} in +{tok.value}+ "
                    f"of event {short(event)} (expected C, c, O, o, F, f, A or a)",
                )
        return c, o

    def states(self) -> tuple[list[int], dict[int, str], dict[str, int]]:
        """Faudes indices in file order, index -> name, name -> index."""
        self.begin("States")
        order: list[int] = []
        seen: set[int] = set()
        names: dict[int, str] = {}
        by_name: dict[str, int] = {}
        explicit: bool | None = None

        def add(idx: int, tok: _Tok, name: str | None = None) -> None:
            if len(order) >= MAX_FILE_STATES:
                raise self.error(tok, f"more than {MAX_FILE_STATES} states")
            if idx in seen:
                raise self.error(tok, f"duplicate state index {idx}")
            order.append(idx)
            seen.add(idx)
            if name is not None:
                if name in by_name:
                    raise self.error(tok, f"duplicate state {short(name)}")
                names[idx], by_name[name] = name, idx

        while not self.at_end("States"):
            tok = self.next()
            if tok.kind == "int":
                add(self._index(tok), tok)
            elif tok.kind == "begin" and tok.value == "Consecutive":
                a, b = self._consecutive(tok)
                block = range(a, b + 1)
                if not order and self.peek().kind == "end" and self.peek().value == "States":
                    order = block  # type: ignore[assignment]  # all states, one block
                    continue
                if seen.isdisjoint(block):  # the usual case, without a call per state
                    order.extend(block)
                    seen.update(block)
                else:
                    for k in block:
                        add(k, tok)
            elif tok.kind == "string":
                name, idx = tok.value, None
                if not tok.quoted and "#" in name:
                    name, _, num = name.rpartition("#")
                    if not _INT.fullmatch(num) or not name:
                        raise self.expected(tok, "a state name or name#index")
                    idx = self._index(tok, num)
                if explicit is not None and explicit != (idx is not None):
                    raise self.error(
                        tok,
                        "inconsistent explicit state indices: either every "
                        "named state has #index or none has",
                    )
                explicit = idx is not None
                add(len(order) + 1 if idx is None else idx, tok, name)
            else:
                raise self.expected(tok, "a state name, a state index or <Consecutive>")
        return order, names, by_name

    def _index(self, tok: _Tok, text: str | None = None) -> int:
        k = int(tok.value if text is None else text)
        if k <= 0:
            raise self.error(tok, "state indices start at 1")
        return k

    def _consecutive(self, start: _Tok) -> tuple[int, int]:
        toks = [self.next(), self.next()]
        for tok in toks:
            if tok.kind != "int":
                raise self.expected(tok, "a state index in <Consecutive>")
        a, b = (self._index(tok) for tok in toks)
        if b < a:
            raise self.error(toks[1], f"empty <Consecutive> range {a}..{b}")
        if b - a >= MAX_FILE_STATES:
            raise self.error(
                toks[1], f"<Consecutive> range {a}..{b} has more than {MAX_FILE_STATES} states"
            )
        if not self.at_end("Consecutive"):
            raise self.expected(self.peek(), "</Consecutive>")
        return a, b

    def state_ref(self, tok: _Tok, known: Container[int], by_name: dict[str, int]) -> int:
        if tok.kind == "int":
            k = int(tok.value)
            if k not in known:
                raise self.error(tok, f"unknown state index {k}")
            return k
        if tok.kind == "string":
            if tok.value not in by_name:
                raise self.error(tok, f"unknown state {short(tok.value)}")
            return by_name[tok.value]
        raise self.expected(tok, "a state")

    def trans_rel(
        self,
        events: list[str],
        pos: Mapping[int, int],
        names: dict[int, str],
        by_name: dict[str, int],
        known: Container[int],
    ) -> tuple[list[int], list[int], list[int]]:
        """Transitions as (source, event, target) index lists; duplicates dropped."""
        self.begin("TransRel")
        eidx = {e: j for j, e in enumerate(events)}
        src: list[int] = []
        evt: list[int] = []
        dst: list[int] = []
        seen: dict[tuple[int, int], int] = {}
        while not self.at_end("TransRel"):
            t1 = self.next()
            a = self.state_ref(t1, known, by_name)
            te = self.next()
            if te.kind != "string":
                raise self.expected(te, "an event")
            if te.value not in eidx:
                raise self.error(te, f"transition uses unknown event {short(te.value)}")
            b = pos[self.state_ref(self.next(), known, by_name)]
            key = (pos[a], eidx[te.value])
            if key in seen:
                if seen[key] != b:
                    raise self.error(
                        t1,
                        f"nondeterministic: state {names.get(a, a)!r} has two "
                        f"transitions on event {short(te.value)}; hshc automata are "
                        "deterministic",
                    )
                continue
            seen[key] = b
            src.append(key[0])
            evt.append(key[1])
            dst.append(b)
        return src, evt, dst

    def state_set(self, tag: str, known: Container[int], by_name: dict[str, int]) -> list[int]:
        self.begin(tag)
        out: list[int] = []
        while not self.at_end(tag):
            tok = self.next()
            if tok.kind == "begin" and tok.value == "Consecutive":
                a, b = self._consecutive(tok)
                for k in range(a, b + 1):
                    if k not in known:
                        raise self.error(tok, f"unknown state index {k}")
                    out.append(k)
            else:
                out.append(self.state_ref(tok, known, by_name))
        return out


def _text_of(path_or_text: str | os.PathLike[str]) -> tuple[str | bytes, str]:
    """The text to read (the file's bytes for a path) and the name for messages."""
    if isinstance(path_or_text, os.PathLike) or "<" not in path_or_text:
        p = Path(path_or_text)
        return read_limited(p, "the .gen file"), str(p)
    return path_or_text, "<string>"


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def read_gen(path_or_text: str | os.PathLike[str]) -> Automaton:
    """Read a libFAUDES generator (``.gen`` token format).

    Parameters
    ----------
    path_or_text : str or path-like
        A path, or the text itself (any ``str`` containing ``<`` is taken as text).

    Returns
    -------
    Automaton
        Events in alphabet order, states in file order.  State names are kept; when
        every state is anonymous and numbered ``1..n`` the result has no state names
        (state ``k`` of the file is state ``k-1``), otherwise an anonymous state is
        named by its index.  ``+C+`` events are controllable, ``+o+`` unobservable.

    Raises
    ------
    GenFormatError
        ``source:line:column: what was expected`` for a malformed file, for several
        initial states, and for a nondeterministic transition relation.

    Notes
    -----
    A generator without an initial state has the empty language and is read as
    :meth:`Automaton.empty` over its alphabet (its states are dropped).

    Examples
    --------
    >>> A = read_gen('''<Generator name="M" ftype="System">
    ... <Alphabet> s +C+ f </Alphabet>
    ... <States> idle busy </States>
    ... <TransRel> idle s busy  busy f idle </TransRel>
    ... <InitStates> idle </InitStates> <MarkedStates> idle </MarkedStates>
    ... </Generator>''')
    >>> A, sorted(A.controllable_events)
    (Automaton('M', states=2, transitions=2, events=2), ['s'])
    >>> A.transitions()
    [('idle', 's', 'busy'), ('busy', 'f', 'idle')]
    >>> read_gen('<Generator> <Alphabet> a </Alphabet> <States> 1 </State>')
    Traceback (most recent call last):
    ...
    hshc.export.gen.GenFormatError: <string>:1:49: expected </States>, found </State>
    """
    text, source = _text_of(path_or_text)
    return read_guarded(
        lambda: _read_gen(text, source), GenFormatError, f"{source}:1:1", ".gen file"
    )


def _read_gen(text: str | bytes, source: str) -> Automaton:
    fast = _split_trans_rel(text)
    if fast is not None:
        try:
            return _read(fast[0], source, fast[1])
        except (GenFormatError, _NotSimple):
            pass  # the token-by-token reader below says precisely what is wrong
    return _read(text if isinstance(text, str) else _decode(text), source, None)


class _NotSimple(Exception):
    """The transition relation is not in the plain layout the column reader takes."""


def _split_trans_rel(text: str | bytes) -> tuple[str, str | memoryview] | None:
    """The text without the body of ``<TransRel>``, and that body (a view of the bytes,
    undecoded, when ``text`` is bytes); None unless the body is plain tokens.
    (Positions in the rest may shift: any error re-reads the original.)"""
    if isinstance(text, bytes):
        a = text.find(b"<TransRel>")
        b = text.rfind(b"</TransRel>")  # near the end (another one inside: '<' refused)
        if a < 0 or b < a:
            return None
        a += len("<TransRel>")
        if any(text.find(c, a, b) >= 0 for c in (b'"', b"%", b"<", b"&", b"#", b"+")):
            return None
        return _decode(text[:a] + b"\n" + text[b:]), memoryview(text)[a:b]
    a = text.find("<TransRel>")
    b = text.find("</TransRel>", a)
    if a < 0 or b < 0:
        return None
    a += len("<TransRel>")
    body = text[a:b]
    if any(c in body for c in '"%<&#+'):
        return None
    return text[:a] + "\n" + text[b:], body


#: Bytes of a padded state token and of the separator after it in libFAUDES's layout.
_NUM_FIELD = 14


def _fixed_width_columns(
    body: memoryview,
    events: list[str],
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(source, event, target) of a transition relation in libFAUDES's own layout for
    anonymous states, read with array operations on the bytes; None if it is not.

    That layout (what :func:`write_gen` and libFAUDES write) has one transition per line,
    every token padded to 14 columns: ``source(14) ' ' event(w) target(14) '\\n'`` with
    the same width ``w`` on every line when all events are short.  Numbers of at most 8
    digits are parsed eight bytes at a time (SWAR); events of at most 8 bytes are
    matched as 64-bit words.
    """
    if not events or max(len(e.encode()) for e in events) > 8 or len(body) < 2:
        return None
    raw = np.frombuffer(body, dtype=np.uint8)
    nl = np.flatnonzero(raw[:256] == 10)
    if len(nl) < 2 or nl[0] != 0:
        return None
    width = int(nl[1])  # bytes of the first line, newline included
    k, left = divmod(len(raw) - 1, width)
    if width != 3 * _NUM_FIELD + 3 or left:  # events of at most 12 characters
        return None
    ev_at, dst_at = _NUM_FIELD + 1, width - 1 - _NUM_FIELD
    out = [np.empty(k, dtype=np.int64) for _ in range(3)]
    for lo in range(0, k, _READ_CHUNK):  # small temporaries, reused: no page faults
        n = min(_READ_CHUNK, k - lo)

        def words(at: int, n: int = n, lo: int = lo) -> np.ndarray:
            # bytes at..at+7 of every line of the chunk, as one integer
            return np.ndarray(
                (n,), dtype="<u8", buffer=raw, offset=1 + lo * width + at, strides=(width,)
            ).copy()

        if ((words(ev_at + 7) >> np.uint64(8)) != (_SPACES >> np.uint64(8))).any():
            return None  # an event name longer than 8 bytes
        # bytes 8-13 of a number field are spaces, then a space (source) or the newline
        if ((words(7) >> np.uint64(8)) != (_SPACES >> np.uint64(8))).any() or (
            (words(dst_at + 7) >> np.uint64(8)) != _LINE_END
        ).any():
            return None
        src = _swar_numbers(words(0))
        dst = _swar_numbers(words(dst_at))
        evt = _event_words(words(ev_at), events)
        if src is None or dst is None or evt is None:
            return None
        for o, col in zip(out, (src, evt, dst), strict=True):
            o[lo : lo + n] = col
    return out[0], out[1], out[2]


#: Lines the fixed-width reader converts at once.
_READ_CHUNK = 1 << 18


_SPACES = np.uint64(0x2020202020202020)
_LOW7 = np.uint64(0x7F7F7F7F7F7F7F7F)
_LINE_END = np.uint64(0x0A202020202020)  # six spaces and a newline (7 bytes)
_HIGH = np.uint64(0x8080808080808080)
#: Per digit count n: the flags (0x01 per byte) of a field whose first n bytes are digits.
_PREFIX = np.array(
    [int.from_bytes(b"\1" * n + b"\0" * (8 - n), "little") for n in range(9)], dtype=np.uint64
)
#: Per digit count n: 10**(n - 8), which scales the value of n digits followed by zeros.
_SCALE = np.array([10.0 ** (n - 8) for n in range(9)])


def _swar_numbers(head: np.ndarray) -> np.ndarray | None:
    """The numbers of 14-byte fields (left-aligned, at most 8 digits, padded with spaces)
    given as their bytes 0-7 (``head``; the caller checks the rest are spaces); None if
    a field is anything else.

    Eight bytes at a time: spaces become zero digits, the eight digits are combined by
    three multiply-and-mask steps, and the trailing zeros are divided out.
    """
    y = head ^ _SPACES  # spaces -> 0x00, digits -> 0x10..0x19
    used = (((y & _LOW7) + _LOW7) | y) & _HIGH  # 0x80 on every byte that is not a space
    flags = used >> np.uint64(7)
    nd = ((flags * np.uint64(0x0101010101010101)) >> np.uint64(56)).astype(np.intp)
    if (_PREFIX[nd] != flags).any() or nd.min(initial=1) == 0:
        return None  # not digits-then-spaces (nd: the bytes that are not spaces)
    v = y ^ (used >> np.uint64(3))  # digit values; spaces stay 0
    if np.bitwise_or.reduce((v | (v + np.uint64(0x7676767676767676))) & _HIGH):
        return None  # a byte that is neither a digit nor a space
    v = (v * np.uint64(2561)) >> np.uint64(8)
    v = ((v & np.uint64(0x00FF00FF00FF00FF)) * np.uint64(6553601)) >> np.uint64(16)
    v = ((v & np.uint64(0x0000FFFF0000FFFF)) * np.uint64(42949672960001)) >> np.uint64(32)
    scaled = v.astype(np.float64)
    scaled *= _SCALE[nd]
    scaled += 0.5
    return scaled.astype(np.int64)


def _event_words(words: np.ndarray, events: list[str]) -> np.ndarray | None:
    """Event index of each 8-byte word (a name padded with spaces); None if a word is not
    one of ``events``."""
    keys = np.array(
        [int.from_bytes(e.encode().ljust(8, b" "), "little") for e in events], dtype=np.uint64
    )
    order = np.argsort(keys)
    pos = np.searchsorted(keys[order], words)
    pos[pos >= len(keys)] = 0
    hit = keys[order][pos] == words
    if not hit.all():
        return None
    return order[pos].astype(np.int64)


def _columns(
    body: str | memoryview,
    events: list[str],
    order: list[int] | range,
    by_name: dict[str, int],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(source, event, target) arrays of a plain transition relation, a column at a time.

    Raises
    ------
    _NotSimple
        Anything unusual (unknown names, nondeterminism, ...): the caller re-reads the
        file token by token for a positioned message.
    """
    fixed = (
        _fixed_width_columns(body, events) if isinstance(body, memoryview) and not by_name else None
    )
    if fixed is not None:
        src, evt, dst = fixed
    else:
        src, evt, dst = _split_columns(
            body if isinstance(body, str) else _decode(bytes(body)), events, by_name
        )
    return _checked(src, evt, dst, events, order)


def _split_columns(
    body: str,
    events: list[str],
    by_name: dict[str, int],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_columns` of any plain layout: split at white space, names looked up."""
    toks = body.split()
    if len(toks) % 3:
        raise _NotSimple
    eidx = {e: j for j, e in enumerate(events)}
    try:
        evt = np.fromiter((eidx[e] for e in toks[1::3]), dtype=np.int64, count=len(toks) // 3)
        if by_name:
            ends = [
                np.fromiter((by_name[s] for s in col), dtype=np.int64, count=len(col))
                for col in (toks[0::3], toks[2::3])
            ]
        else:
            ends = [np.array(col, dtype=np.int64) for col in (toks[0::3], toks[2::3])]
    except (KeyError, ValueError, OverflowError):
        raise _NotSimple from None
    return ends[0], evt, ends[1]


def _checked(
    src: np.ndarray,
    evt: np.ndarray,
    dst: np.ndarray,
    events: list[str],
    order: list[int] | range,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """File state numbers mapped to indices; repeated transitions dropped.

    Raises
    ------
    _NotSimple
        An unknown state or a nondeterministic pair.
    """
    file_idx = (
        np.arange(order.start, order.stop, dtype=np.int64)
        if isinstance(order, range)
        else np.array(order, dtype=np.int64)
    )
    table = np.full(int(file_idx.max(initial=0)) + 1, -1, dtype=np.int64)
    table[file_idx] = np.arange(len(file_idx))
    if len(src) and (src.min() < 1 or dst.min() < 1 or max(src.max(), dst.max()) >= len(table)):
        raise _NotSimple
    if isinstance(order, range) and order.start == 1:
        src, dst = src - 1, dst - 1  # the table is k -> k - 1
    else:
        src, dst = table[src], table[dst]
    if len(src) and (src.min() < 0 or dst.min() < 0):
        raise _NotSimple
    if _sorted_pairs(src, evt, len(events)):  # sorted and distinct, as writers write them
        return src, evt, dst
    key = src * max(len(events), 1) + evt
    perm = np.argsort(key, kind="stable")
    k, d = key[perm], dst[perm]
    same = k[1:] == k[:-1]
    if same.any():
        if (d[1:][same] != d[:-1][same]).any():
            raise _NotSimple  # nondeterministic: the slow reader names the transition
        keep = np.concatenate([[True], ~same])
        first = np.sort(perm[keep])  # the first of repeated transitions, in file order
        return src[first], evt[first], dst[first]
    return src, evt, dst


def _read(text: str, source: str, trans_body: str | memoryview | None) -> Automaton:
    p = _Parser(text, source)
    head = p.begin("Generator")
    name = head.attrs.get("name", "Generator")
    if p.peek().kind == "string":  # old layout: <Generator> "name" <Alphabet> ...
        name = p.next().value
    events, ctrl, obs = p.alphabet()
    order, names, by_name = p.states()
    if isinstance(order, range):  # one <Consecutive> block: no table per state
        pos: Mapping[int, int] = _RangeIndex(order)
        known: Container[int] = order
    else:
        pos = {k: i for i, k in enumerate(order)}
        known = set(order)
    src: list[int] | np.ndarray  # token by token, or a column at a time (plain body)
    evt: list[int] | np.ndarray
    dst: list[int] | np.ndarray
    src, evt, dst = p.trans_rel(events, pos, names, by_name, known)
    if trans_body is not None:
        src, evt, dst = _columns(trans_body, events, order, by_name)
    init_tok = p.peek()
    init = sorted(set(p.state_set("InitStates", known, by_name)))
    if len(init) > 1:
        raise p.error(
            init_tok,
            f"expected at most one initial state, found {len(init)}; "
            "hshc automata are deterministic",
        )
    marked = np.zeros(len(order), dtype=bool)
    if p.peek().kind == "begin" and p.peek().value == "MarkedStates":
        for k in p.state_set("MarkedStates", known, by_name):
            marked[pos[k]] = True
    if not p.at_end("Generator"):
        raise p.expected(p.peek(), "</Generator>")
    if p.peek().kind != "eof":
        raise p.expected(p.peek(), "end of file")
    if not init:  # no initial state: the empty language
        return Automaton.empty(name, events, ctrl, obs)
    return Automaton.from_arrays(
        name,
        events,
        ctrl,
        len(order),
        pos[init[0]],
        marked,
        src,
        evt,
        dst,
        observable=obs,
        state_names=_state_names(order, names),
        presorted=_sorted_pairs(src, evt, len(events)),
    )


def _sorted_pairs(src: np.ndarray | list[int], evt: np.ndarray | list[int], m: int) -> bool:
    """Whether (source, event) pairs are strictly increasing (a chunk at a time)."""
    s, e = np.asarray(src, dtype=np.int64), np.asarray(evt, dtype=np.int64)
    step = 1 << 20
    for lo in range(0, max(len(s) - 1, 0), step):
        key = s[lo : lo + step + 1] * max(m, 1) + e[lo : lo + step + 1]
        if not (key[1:] > key[:-1]).all():
            return False
    return True


class _RangeIndex(Mapping[int, int]):
    """``{k: k - start}`` for the file states of one ``<Consecutive>`` block."""

    def __init__(self, block: range) -> None:
        self.block = block

    def __getitem__(self, k: int) -> int:
        if k not in self.block:
            raise KeyError(k)
        return k - self.block.start

    def __iter__(self) -> Iterator[int]:
        return iter(self.block)

    def __len__(self) -> int:
        return len(self.block)


def _state_names(order: list[int] | range, names: dict[int, str]) -> list[str] | None:
    """None when all states are anonymous 1..n; else names, anonymous ones by index."""
    if not names and (
        order == range(1, len(order) + 1) or list(order) == list(range(1, len(order) + 1))
    ):
        return None
    taken = set(names.values())
    return [names[k] if k in names else (str(k) if str(k) not in taken else f"#{k}") for k in order]


# --------------------------------------------------------------------------- writer
_COLUMNS = 6


def _symbol(s: str, what: str) -> str:
    """A name as a ``.gen`` symbol that :func:`read_gen` reads back as the same name.

    ``&``, ``<``, ``>``, ``"`` and control characters are written as XML entities
    (``&quot;``, ``&#10;``); a name that does not start with an ASCII letter, or holds
    white space or ``#`` (an index in a bare state symbol), is double-quoted.
    """
    if not s:
        raise GenFormatError(f"cannot write an empty {what} name to a .gen file")
    esc = _entities(s)
    if not (s[0].isascii() and s[0].isalpha()) or any(c.isspace() or c in '#"' for c in s):
        return f'"{esc}"'
    return esc


_ESCAPE = re.compile(r'[&<>"\x00-\x1f\x7f]')
_ESCAPES = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}


def _entities(s: str, quote: bool = True) -> str:
    """``s`` with ``&``, ``<``, ``>``, control characters (and ``"``) as XML entities."""
    return _ESCAPE.sub(
        lambda m: (
            m.group()
            if m.group() == '"' and not quote
            else _ESCAPES.get(m.group()) or f"&#{ord(m.group())};"
        ),
        s,
    )


def _field(tok: str) -> str:
    return tok + " " * max(14 - len(tok), 2)


class _Out:
    """Mimics libFAUDES's TokenWriter: six columns, markup on lines of its own."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.row: list[str] = []

    def tok(self, t: str) -> None:
        if len(self.row) == _COLUMNS:
            self.endl()
        self.row.append(t)

    def endl(self) -> None:
        if self.row:
            self.lines.append(" ".join(_field(t) for t in self.row))
            self.row = []

    def markup(self, m: str) -> None:
        self.endl()
        self.lines.append(m)

    def section(self, tag: str, items: list[str], per_line: int | None = None) -> None:
        if not items:
            self.markup(f"<{tag}/>")
            return
        self.markup(f"<{tag}>")
        for k, it in enumerate(items):
            if it.startswith("<"):
                self.markup(it)
            else:
                self.tok(it)
                if per_line and (k + 1) % per_line == 0:
                    self.endl()
        self.markup(f"</{tag}>")
        self.lines.append("")


_FIELD = 14  # libFAUDES pads every token to 14 columns, with at least 2 spaces


class _Refs:
    """How states are written: their name, or ``index + 1`` for anonymous states."""

    def __init__(self, A: Automaton) -> None:
        names = A.state_names
        self.anonymous = names is None
        if names is not None:
            self.fields = rows.Strings([_field(_symbol(s, "state")) for s in names])

    def field(self, idx: np.ndarray) -> list[np.ndarray]:
        """Blocks of the padded tokens of states ``idx``."""
        if self.anonymous:
            return rows.padded_digits(idx + 1, _FIELD)  # numbers of up to 12 digits
        return [self.fields.take(idx)]

    def column(self, idx: np.ndarray) -> rows.Field:
        """The padded tokens of states ``idx`` as a field of :func:`rows.lines`."""
        if self.anonymous:
            return rows.Num(idx + 1, _FIELD)
        return rows.Tok(self.fields, idx)


def _token_lines(fields: list[np.ndarray]) -> bytes:
    """Padded tokens laid out six to a line, as libFAUDES's TokenWriter does."""
    k = len(fields[0])
    if k == 0:
        return b""
    pos = np.arange(k)
    end = (pos % _COLUMNS == _COLUMNS - 1) | (pos == k - 1)
    sep = np.where(end, np.uint8(10), np.uint8(32))[:, None]
    return rows.assemble([*fields, sep])


def _runs(idx: np.ndarray) -> list[tuple[int, int]]:
    """``(start, stop)`` positions in ``idx`` written as ``<Consecutive>`` blocks.

    libFAUDES's layout: a run of more than six consecutive anonymous states becomes a
    block, and the element right after a block is always written alone.
    """
    if len(idx) < 7:
        return []
    brk = np.flatnonzero(np.diff(idx) != 1) + 1
    starts = np.concatenate([[0], brk])
    stops = np.concatenate([brk, [len(idx)]])
    long = np.flatnonzero(stops - starts >= 7)
    out: list[tuple[int, int]] = []
    last_stop = -1
    for r in long.tolist():
        a, b = int(starts[r]), int(stops[r])
        if a == last_stop:  # the previous run was a block: its successor is taken alone
            a += 1
        if b - a > 6:
            out.append((a, b))
            last_stop = b
    return out


def _state_set(tag: str, idx: np.ndarray, refs: _Refs) -> bytes:
    """A ``<tag>`` section of states ``idx`` (0-based, increasing)."""
    if len(idx) == 0:
        return f"<{tag}/>\n".encode()
    parts = [f"<{tag}>\n".encode()]
    blocks = _runs(idx) if refs.anonymous else []
    at = 0
    for a, b in blocks:
        parts.append(_plain(idx[at:a], refs))
        parts.append(
            f"<Consecutive>\n{_field(str(idx[a] + 1))} "
            f"{_field(str(idx[b - 1] + 1))}\n</Consecutive>\n".encode()
        )
        at = b
    parts.append(_plain(idx[at:], refs))
    parts.append(f"</{tag}>\n\n".encode())
    return b"".join(parts)


def _plain(idx: np.ndarray, refs: _Refs) -> bytes:
    out = []
    for lo in range(0, len(idx), CHUNK * _COLUMNS):
        part = idx[lo : lo + CHUNK * _COLUMNS]
        out.append(_token_lines(refs.field(part)))
    return b"".join(out)


def write_gen(A: Automaton) -> str:
    """The libFAUDES ``.gen`` text of an automaton, byte for byte as libFAUDES writes it.

    States ``0..n-1`` become libFAUDES states ``1..n``, named when ``A`` has state
    names and anonymous otherwise.  The result is a ``System``: controllable events
    carry ``+C+``, unobservable ones ``+o+``.

    Parameters
    ----------
    A : Automaton

    Returns
    -------
    str
        The file text, ending with a newline.

    Raises
    ------
    GenFormatError
        A name is empty or contains ``"``, ``#`` or a control character.

    Notes
    -----
    libFAUDES itself accepts only ASCII symbols without spaces; names with spaces are
    written quoted and :func:`read_gen` reads them back, but libFAUDES will refuse them.

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["idle", "busy"], ["s", "f"],
    ...     [("idle", "s", "busy"), ("busy", "f", "idle")], "idle", ["idle"], ["s"])
    >>> print(write_gen(A))  # doctest: +NORMALIZE_WHITESPACE
    <Generator name="M" ftype="System">
    <BLANKLINE>
    %
    %  Statistics for M
    %
    %  States:        2
    %  Init/Marked:   1/1
    %  Events:        2
    %  Transitions:   2
    %  StateSymbols:  2
    %  Attrib. E/S/T: 1/0/0
    %
    <BLANKLINE>
    <Alphabet>
    s              +C+            f
    </Alphabet>
    <BLANKLINE>
    <States>
    idle           busy
    </States>
    <BLANKLINE>
    <TransRel>
    idle           s              busy
    busy           f              idle
    </TransRel>
    <BLANKLINE>
    <InitStates>
    idle
    </InitStates>
    <BLANKLINE>
    <MarkedStates>
    idle
    </MarkedStates>
    <BLANKLINE>
    <BLANKLINE>
    </Generator>
    <BLANKLINE>
    >>> read_gen(write_gen(A)).transitions() == A.transitions()
    True
    """
    return b"".join(iter_gen(A)).decode("utf-8")


def iter_gen(A: Automaton) -> Iterator[bytes | memoryview]:
    """:func:`write_gen` as UTF-8 chunks, the transition relation a column at a time.

    Parameters
    ----------
    A : Automaton
        An automaton.
    """
    n = A.n_states
    refs = _Refs(A)
    ev = [_symbol(e, "event") for e in A.events]
    alphabet: list[str] = []
    n_attr = 0
    for e, c, o in zip(ev, A.controllable, A.observable, strict=True):
        alphabet.append(e)
        flags = ("C" if c else "") + ("" if o else "o")
        if flags:
            alphabet.append(f"+{flags}+")
            n_attr += 1
    attr_name = _entities(A.name, quote=False)  # the comment below: no line break
    head = (
        '<Generator ftype="System">'
        if A.name == "Generator"
        else (f'<Generator name="{_entities(A.name)}" ftype="System">')
    )
    n_sym = 0 if refs.anonymous else n
    stats = [
        ("States:", n),
        ("Init/Marked:", f"{int(not A.is_empty)}/{int(A.marked.sum())}"),
        ("Events:", A.n_events),
        ("Transitions:", A.n_transitions),
        ("StateSymbols:", n_sym),
        ("Attrib. E/S/T:", f"{n_attr}/0/0"),
    ]
    out = _Out()
    out.lines += [head, "", "% ", f"%  Statistics for {attr_name}", "% "]
    out.lines += [f"%  {label:<15}{value}" for label, value in stats]
    out.lines += ["% ", ""]
    out.section("Alphabet", alphabet)
    yield ("\n".join(out.lines) + "\n").encode("utf-8")
    yield _state_set("States", np.arange(n, dtype=np.int64), refs)
    yield from _trans_rel(A, refs, rows.Strings([_field(e) + " " for e in ev]))
    init = np.array([] if A.is_empty else [A.initial], dtype=np.int64)
    yield _state_set("InitStates", init, refs)
    yield _state_set("MarkedStates", np.flatnonzero(A.marked).astype(np.int64), refs)
    yield b"\n</Generator>\n"


def _trans_rel(A: Automaton, refs: _Refs, ev: rows.Strings) -> Iterator[bytes | memoryview]:
    if not A.n_transitions:
        yield b"<TransRel/>\n"
        return
    yield b"<TransRel>\n"
    for lo in range(0, A.n_transitions, CHUNK):
        sl = slice(lo, lo + CHUNK)
        src, evt, dst = A.src[sl], A.evt[sl], A.dst[sl]
        yield rows.lines(
            len(src),
            [
                refs.column(src),
                rows.Text(" "),
                rows.Tok(ev, evt),
                refs.column(dst),
                rows.Text("\n"),
            ],
        ).data  # memoryview(array): no copy
    yield b"</TransRel>\n\n"


def save_gen(A: Automaton, path: str | os.PathLike[str]) -> None:
    """Write :func:`write_gen` of ``A`` to ``path`` atomically (temp file + rename).

    Parameters
    ----------
    A : Automaton
        An automaton.
    path : str | os.PathLike[str]
        The file.
    """
    _atomic_write(Path(path), write_gen(A))


def _atomic_write(path: Path, text: str) -> None:
    write_atomic(path, text)
