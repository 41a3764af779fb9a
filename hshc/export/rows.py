"""Text tables at numpy speed: rows assembled from byte blocks, zero bytes squeezed out.

The writers format whole columns at once instead of one string per transition.  A row
of output is a sequence of *blocks*, each a ``(rows, width)`` ``uint8`` array: constant
text, a token looked up in a table (:class:`Strings`), or a decimal number
(:func:`digits`).  Short tokens are padded with zero bytes, and :func:`assemble`
concatenates the blocks and drops every zero byte, so variable-width text comes out of
fixed-width arrays.  Zero bytes never occur in the written formats (YAML strings are
JSON-escaped, ``.gen`` names may not contain control characters).

Writers work in chunks of :data:`CHUNK` rows, so memory stays bounded whatever the
automaton's size.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "CHUNK",
    "Strings",
    "const",
    "digits",
    "padded_digits",
    "assemble",
    "optional",
    "spaces",
    "Text",
    "Num",
    "Tok",
    "lines",
]

#: Rows formatted at once by the chunked writers.
CHUNK = 1 << 18


def _pieces(mat: np.ndarray, width: int) -> list[tuple[int, np.ndarray]]:
    """``(offset, words)`` covering columns ``0..width-1`` of ``mat`` (see Strings.pieces)."""
    size = next(b for b in (8, 4, 2, 1) if b <= width)
    starts = list(range(0, width - size + 1, size))
    if starts[-1] != width - size:
        starts.append(width - size)
    return [
        (a, np.ascontiguousarray(mat[:, a : a + size]).view(f"<u{size}").ravel()) for a in starts
    ]


class Strings:
    """A table of strings as a zero-padded ``uint8`` matrix.

    Parameters
    ----------
    items : sequence of str
        The strings (none may contain a NUL character).

    Examples
    --------
    >>> t = Strings(["a", "bcd"])
    >>> assemble([t.take(np.array([1, 0, 1]))])
    b'bcdabcd'
    >>> t.lens.tolist()
    [1, 3]
    """

    def __init__(self, items: Sequence[str]) -> None:
        enc = [s.encode("utf-8") for s in items]
        if any(b"\0" in b for b in enc):
            raise ValueError("a string with a NUL character cannot be formatted by rows")
        width = max((len(b) for b in enc), default=0) or 1
        arr = np.array(enc, dtype=f"S{width}") if enc else np.zeros(0, f"S{width}")
        self.mat = arr.view(np.uint8).reshape(len(enc), width)
        self.lens = np.array([len(s) for s in items], dtype=np.int64)  # in characters
        self._narrow: dict[int, list[tuple[int, np.ndarray]]] = {}

    def take(self, idx: np.ndarray) -> np.ndarray:
        """The ``(len(idx), width)`` block of the strings ``idx``.

        Parameters
        ----------
        idx : np.ndarray
        """
        return self.mat[idx]

    def length_classes(self) -> tuple[np.ndarray, np.ndarray]:
        """(the distinct byte lengths, the class of each string among them), cached."""
        if not hasattr(self, "_classes"):
            nbytes = (self.mat != 0).sum(axis=1)
            self._classes = np.unique(nbytes, return_inverse=True)
        return self._classes

    def pieces(self, width: int) -> list[tuple[int, np.ndarray]]:
        """The first ``width`` bytes of every string as ``(offset, words)`` pieces (cached).

        Each piece is an array of 1-, 2-, 4- or 8-byte integers holding the bytes at
        ``offset``; pieces may overlap (with the same bytes), so a token is copied with
        a few word copies whatever its width.

        Parameters
        ----------
        width : int
            Number of leading bytes, at least 1 and at most the table's width.
        """
        if width not in self._narrow:
            self._narrow[width] = _pieces(self.mat, width)
        return self._narrow[width]


def const(text: str, rows: int) -> np.ndarray:
    """A block repeating ``text`` on every row.

    Parameters
    ----------
    text : str
        The text.
    rows : int
    """
    b = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    return np.broadcast_to(b, (rows, len(b)))


def optional(text: str, where: np.ndarray) -> np.ndarray:
    """``text`` on the rows where ``where`` is true, nothing elsewhere.

    Parameters
    ----------
    text : str
        The text.
    where : np.ndarray
    """
    b = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    return np.where(where[:, None], b[None, :], np.uint8(0)).astype(np.uint8)


def spaces(count: np.ndarray, width: int) -> np.ndarray:
    """``count[i]`` spaces on row ``i`` (each at most ``width``).

    Parameters
    ----------
    count : np.ndarray
    width : int
    """
    return np.where(np.arange(width)[None, :] < count[:, None], np.uint8(32), np.uint8(0))


def n_digits(values: np.ndarray) -> np.ndarray:
    """Number of decimal digits of each non-negative integer.

    >>> n_digits(np.array([0, 9, 10, 12345])).tolist()
    [1, 1, 2, 5]

    Parameters
    ----------
    values : np.ndarray
    """
    v = np.asarray(values, dtype=np.int64)
    out = np.ones(len(v), dtype=np.int64)
    p = 10
    while len(v) and p <= int(v.max()):
        out += v >= p
        p *= 10
    return out


def digits(values: np.ndarray) -> np.ndarray:
    """The ``(n, D)`` block of the decimal digits of non-negative integers.

    Leading zeros are zero bytes (padding), so ``block == 0`` marks them.

    >>> assemble([digits(np.array([7, 0, 120])), const(",", 3)])
    b'7,0,120,'

    Parameters
    ----------
    values : np.ndarray
    """
    v = np.asarray(values)
    top = int(v.max()) if len(v) else 0
    v = v.astype(np.uint32 if top < 1 << 32 else np.int64)
    width = len(str(top))
    out = np.empty((len(v), width), dtype=np.uint8)
    q = v
    p = 1
    for k in range(width - 1, -1, -1):
        q2 = q // 10
        r = (q - q2 * 10).astype(np.uint8)
        r += 48
        if k < width - 1:
            r *= v >= p  # a leading zero becomes padding
        out[:, k] = r
        q = q2
        p *= 10
    return out


def padded_digits(values: np.ndarray, width: int) -> list[np.ndarray]:
    """Blocks of numbers each followed by spaces up to ``width`` characters in all.

    >>> assemble([*padded_digits(np.array([5, 123]), 4), const("|", 2)])
    b'5   |123 |'

    Parameters
    ----------
    values : np.ndarray
    width : int
    """
    d = digits(values)
    if d.shape[1] > width:
        raise ValueError(f"numbers of {d.shape[1]} digits do not fit in {width} columns")
    lead = (d == 0).view(np.uint8) * np.uint8(32)  # one space per leading zero
    return [d, const(" " * (width - d.shape[1]), len(d)), lead]


def assemble(blocks: Sequence[np.ndarray]) -> bytes:
    """Concatenate row blocks and drop the zero bytes: the text of all rows.

    Parameters
    ----------
    blocks : Sequence[np.ndarray]
    """
    if not blocks or blocks[0].shape[0] == 0:
        return b""
    flat = np.concatenate(blocks, axis=1).ravel()
    return flat[flat != 0].tobytes()


# --------------------------------------------------------------------------- layouts
# The writers' fast path.  A row is a list of *fields*: constant text (:class:`Text`), a
# decimal number (:class:`Num`, optionally padded with spaces to a fixed width) or a
# token from a table (:class:`Tok`).  Rows whose fields have the same widths form a
# *class*; each class is built as one fixed-width byte matrix through a structured
# dtype (one strided copy per field, numbers four digits at a time from a table of
# "0000".."9999"), and the classes are copied to their offsets in the output with a
# stride-1 view of the buffer.  Nothing is compacted byte by byte.

#: The most distinct field-width combinations a chunk may have before :func:`lines`
#: falls back to :func:`assemble` (many long token tables: named states).
MAX_CLASSES = 512


def _digit_table(width: int) -> np.ndarray:
    """``uint{8 width}`` table of the zero-filled decimal strings of ``0 .. 10**width - 1``."""
    v = np.arange(10**width, dtype=np.uint32)
    mat = np.empty((len(v), width), dtype=np.uint8)
    for k in range(width - 1, -1, -1):
        mat[:, k] = v % 10 + 48
        v //= 10
    return mat.view(f"<u{width}").ravel()


_TABLES: dict[int, np.ndarray] = {}


def _table(width: int) -> np.ndarray:
    if width not in _TABLES:
        _TABLES[width] = _digit_table(width)
    return _TABLES[width]


class Text:
    """A field of the same text on every row."""

    def __init__(self, text: str | bytes) -> None:
        self.raw = text.encode("utf-8") if isinstance(text, str) else text

    def widths(self, k: int) -> tuple[np.ndarray | None, int]:
        """(None, 1): every row is of one class, the text's width.

        Parameters
        ----------
        k : int
            Number of rows (unused).
        """
        return None, 1

    def width_of(self, _c: int) -> int:
        """The text's length in bytes.

        Parameters
        ----------
        _c : int
            The width class (unused: there is one).
        """
        return len(self.raw)


class Num:
    """A field of the decimal digits of non-negative integers, padded with spaces on the
    right to ``pad`` characters in all when ``pad`` is given (each must fit)."""

    def __init__(self, values: np.ndarray, pad: int = 0) -> None:
        v = np.asarray(values)
        top = int(v.max()) if len(v) else 0
        low = int(v.min()) if len(v) else 0
        wide = np.uint32 if top < 1 << 32 else np.uint64
        self.values: np.ndarray = v if v.dtype == wide else v.astype(wide)
        self.pad = pad
        self.nd = len(str(top))
        self.low = len(str(low))  # digits of the smallest: no class below
        if pad and self.nd > pad:
            raise ValueError(f"numbers of {self.nd} digits do not fit in {pad} columns")

    def widths(self, k: int) -> tuple[np.ndarray | None, int]:
        """(class of each row: its digit count less the smallest number's, number of
        classes); the classes are None when all numbers have as many digits.

        Parameters
        ----------
        k : int
            Number of rows (the length of ``values``).
        """
        if self.nd == self.low:
            return None, 1
        cls = np.zeros(k, dtype=np.uint8)
        typ = self.values.dtype.type
        for d in range(self.low, self.nd):
            cls += self.values >= typ(10**d)
        return cls, self.nd - self.low + 1

    def width_of(self, c: int) -> int:
        """The field's width in bytes for the rows of class ``c``: ``pad`` if given,
        else their digit count.

        Parameters
        ----------
        c : int
            A width class of :meth:`widths`.
        """
        return self.pad or c + self.low


class Tok:
    """A field of strings ``table[idx]`` (UTF-8; a table entry may be empty)."""

    def __init__(self, table: Strings, idx: np.ndarray) -> None:
        self.table, self.idx = table, np.asarray(idx)
        self.lengths, self.cls = table.length_classes()

    def widths(self, k: int) -> tuple[np.ndarray | None, int]:
        """(class of each row: the rank of its string's byte length among the table's
        distinct lengths, number of classes); the classes are None when the table's
        strings all have one length.

        Parameters
        ----------
        k : int
            Number of rows (the length of ``idx``; unused).
        """
        if len(self.lengths) == 1:
            return None, 1
        return self.cls[self.idx], len(self.lengths)

    def width_of(self, c: int) -> int:
        """The byte length of the strings of width class ``c``.

        Parameters
        ----------
        c : int
            A width class of :meth:`widths`.
        """
        return int(self.lengths[c])


Field = Text | Num | Tok


def _merge(fields: Sequence[Field]) -> list[Field]:
    """Adjacent :class:`Text` fields as one."""
    out: list[Field] = []
    for f in fields:
        if isinstance(f, Text) and out and isinstance(out[-1], Text):
            out[-1] = Text(out[-1].raw + f.raw)
        else:
            out.append(f)
    return out


def lines(k: int, fields: Sequence[Field]) -> np.ndarray:
    """The bytes (a ``uint8`` array) of ``k`` rows made of ``fields``, row after row.

    Parameters
    ----------
    k : int
        Number of rows; every field that is not a :class:`Text` has ``k`` values.
    fields : sequence of Text, Num or Tok
        The fields of a row, left to right.

    Examples
    --------
    >>> bytes(lines(3, [Num(np.array([7, 0, 120])), Text(","), Num(np.array([1, 22, 3]), 4),
    ...                 Tok(Strings(["a", "", "xyz"]), np.array([2, 1, 0])), Text("\\n")]))
    b'7,1   xyz\\n0,22  \\n120,3   a\\n'
    """
    if k == 0:
        return np.zeros(0, dtype=np.uint8)
    fields = _merge(fields)
    key: np.ndarray | None = None
    radix = 1
    per = []
    for f in fields:
        c, n = f.widths(k)
        per.append(n)
        if c is not None:
            part = c.astype(np.int32) * radix if radix > 1 else c.astype(np.int32)
            key = part if key is None else key + part
        radix *= n
    if key is None:
        cl = [0] * len(fields)
        return _build(fields, cl, [f.width_of(0) for f in fields], None, k).view(np.uint8).ravel()
    if radix > MAX_CLASSES * 64:
        return _fallback(k, fields)
    counts = np.bincount(key, minlength=radix)
    present = np.flatnonzero(counts)
    if len(present) > MAX_CLASSES:
        return _fallback(k, fields)
    classes = [_decode(int(c), per) for c in present]
    widths = [[f.width_of(c) for f, c in zip(fields, cl, strict=True)] for cl in classes]
    if len(classes) == 1:
        return _build(fields, classes[0], widths[0], None, k).view(np.uint8).ravel()
    row_len = np.array([sum(w) for w in widths], dtype=np.int64)
    slot = np.zeros(radix, dtype=np.int16)
    slot[present] = np.arange(len(present))
    which = slot[key]
    starts = np.cumsum(row_len[which])
    out = np.empty(int(starts[-1]), dtype=np.uint8)
    starts -= row_len[which]
    order = np.argsort(which, kind="stable")  # radix sort of 16-bit keys
    bounds = np.concatenate([[0], np.cumsum(counts[present])])
    for j, cl in enumerate(classes):
        L = int(row_len[j])
        if L == 0:
            continue
        rows_j = order[bounds[j] : bounds[j + 1]]
        block = _build(fields, cl, widths[j], rows_j, k)
        view = np.ndarray((len(out) - L + 1,), dtype=f"V{L}", buffer=out, strides=(1,))
        view[starts[rows_j]] = block
    return out


def _decode(code: int, per: list[int]) -> list[int]:
    out = []
    for n in per:
        out.append(code % n)
        code //= n
    return out


def _build(
    fields: Sequence[Field], cl: list[int], widths: list[int], rows_j: np.ndarray | None, k: int
) -> np.ndarray:
    """The rows ``rows_j`` (all ``k`` if None) of one class, as a ``V{row length}`` array.

    The constant bytes (texts, padding) come from one template row; then every variable
    part is a gather of integer words copied into its columns.
    """
    L = sum(widths)
    template = bytearray(L)
    parts: list[tuple[int, np.ndarray]] = []  # (offset, integer words of each row)
    at = 0
    for f, c, w in zip(fields, cl, widths, strict=True):
        if w == 0:
            continue
        if isinstance(f, Text):
            template[at : at + w] = f.raw
        elif isinstance(f, Tok):
            idx = f.idx if rows_j is None else f.idx[rows_j]
            parts += [(at + off, words[idx]) for off, words in f.table.pieces(w)]
        else:
            v = f.values if rows_j is None else f.values[rows_j]
            nd = c + f.low
            parts += _number_parts(v, nd, at)
            template[at + nd : at + w] = b" " * (w - nd)
        at += w
    rec = np.empty(k if rows_j is None else len(rows_j), dtype=f"V{L}")
    rec[...] = np.frombuffer(bytes(template), dtype=f"V{L}")[0]
    for off, words in parts:
        dt = np.dtype({"names": ["w"], "formats": [words.dtype], "offsets": [off], "itemsize": L})
        np.copyto(rec.view(dt)["w"], words)
    return rec


def _number_parts(v: np.ndarray, nd: int, at: int) -> list[tuple[int, np.ndarray]]:
    """The digits of ``v`` (all of ``nd`` digits) at column ``at``: four at a time from
    the right, then two and one."""
    out = []
    end = at + nd
    typ = v.dtype.type
    for size in (4, 2, 1):
        while nd >= size and (size == 4 or nd < 4):
            if nd == size:
                out.append((at, _table(size)[v]))
                return out
            q = v // typ(10**size)
            out.append((end - size, _table(size)[v - q * typ(10**size)]))
            v, nd, end = q, nd - size, end - size
    return out


def _fallback(k: int, fields: Sequence[Field]) -> np.ndarray:
    """:func:`lines` through zero-padded blocks and :func:`assemble` (many classes)."""
    blocks = []
    for f in fields:
        if isinstance(f, Text):
            blocks.append(const(f.raw.decode("utf-8"), k))
        elif isinstance(f, Tok):
            blocks.append(f.table.take(f.idx))
        elif f.pad:
            blocks += padded_digits(f.values, f.pad)
        else:
            blocks.append(digits(f.values))
    return np.frombuffer(assemble(blocks), dtype=np.uint8)
