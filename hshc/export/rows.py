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

__all__ = ["CHUNK", "Strings", "const", "digits", "padded_digits", "assemble", "optional",
           "spaces"]

#: Rows formatted at once by the chunked writers.
CHUNK = 1 << 18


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

    def take(self, idx: np.ndarray) -> np.ndarray:
        """The ``(len(idx), width)`` block of the strings ``idx``.

        Parameters
        ----------
        idx : np.ndarray
        """
        return self.mat[idx]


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
