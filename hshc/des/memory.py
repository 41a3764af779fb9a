"""How much memory a composition may use, and how much this process uses now.

The breadth-first products of :mod:`hshc.des.product` check, before each layer is
expanded, that the memory the layer needs fits in :func:`memory_limit`: by default
80 % of what the machine has available when the check runs plus what this process
already holds, and never more than a ``ulimit -v`` (``RLIMIT_AS``) allows.  The
environment variable ``HSHC_MAX_MEMORY`` (bytes, or a number with ``K``, ``M``, ``G``
or ``T``) sets the limit instead.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable

__all__ = ["memory_limit", "footprint", "check_memory", "parse_size", "format_bytes", "MEMORY_ENV"]

#: Environment variable that overrides the memory limit of compositions.
MEMORY_ENV = "HSHC_MAX_MEMORY"
#: Share of the available memory a composition may use by default.
DEFAULT_SHARE = 0.8

_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def parse_size(text: str) -> int:
    """Bytes of ``"12G"``, ``"512M"``, ``"1.5g"``, ``"1000000"``.

    Parameters
    ----------
    text : str
        The text.

    Raises
    ------
    ValueError
        For any other text.

    Examples
    --------
    >>> parse_size("2G"), parse_size("1.5k"), parse_size("100")
    (2147483648, 1536, 100)
    """
    m = re.fullmatch(r"\s*([0-9]+(?:\.[0-9]+)?)\s*([kKmMgGtT]?)[iI]?[bB]?\s*", text)
    if not m:
        raise ValueError(f"{text!r} is not a size such as 8G, 512M or 1000000")
    return int(float(m.group(1)) * _UNITS[m.group(2).upper()])


def format_bytes(n: float) -> str:
    """``1.5 GiB``-style text.

    >>> format_bytes(3 * 2**30), format_bytes(1536)
    ('3.0 GiB', '1.5 KiB')

    Parameters
    ----------
    n : float
    """
    for unit in ("B", "KiB", "MiB", "GiB"):
        if abs(n) < 1024 or unit == "GiB":
            return f"{n:.0f} B" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")  # pragma: no cover


def _meminfo(key: str) -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _address_limit() -> int | None:
    try:
        import resource

        soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):
        return None
    return None if soft == resource.RLIM_INFINITY else int(soft)


def _statm() -> tuple[int, int]:
    """(virtual size, resident size) of this process in bytes; (0, 0) if unknown."""
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            size, resident = f.read().split()[:2]
        page = os.sysconf("SC_PAGE_SIZE")
        return int(size) * page, int(resident) * page
    except (OSError, ValueError):
        return 0, 0


def footprint() -> int:
    """Bytes this process holds, as the binding limit counts them.

    The virtual size under a ``ulimit -v``, the resident size otherwise.
    """
    virtual, resident = _statm()
    return virtual if _address_limit() is not None else resident


def memory_limit() -> int | None:
    """Most bytes this process may hold while composing; None when it cannot be told.

    Raises
    ------
    DESError
        If ``HSHC_MAX_MEMORY`` is set to something that is not a size.
    """
    env = os.environ.get(MEMORY_ENV)
    if env:
        try:
            return parse_size(env)
        except ValueError as e:
            from .automaton import DESError

            raise DESError(f"{MEMORY_ENV}: {e}") from None
    limits = []
    available = _meminfo("MemAvailable")
    if available is not None:
        limits.append(int(DEFAULT_SHARE * available) + _statm()[1])
    address = _address_limit()
    if address is not None:
        limits.append(int(0.9 * address))
    return min(limits) if limits else None


#: Steps needing less than this run without asking how much memory is left.
SMALL_STEP = 32 << 20


def check_memory(
    limit: int | None, need: int, reached: int, frontier: int, what: Callable[[], str]
) -> None:
    """Stop before a breadth-first layer whose expansion would not fit in ``limit``.

    Parameters
    ----------
    limit : int or None
        :func:`memory_limit` (None: no check).
    need : int
        Estimated peak bytes of the next layer.
    reached, frontier : int
        States reached so far, states in the next layer (for the message).
    what : callable
        Names the product, e.g. ``"the product of m1, m2_1"``.

    Raises
    ------
    StateLimitError
        Saying how many states were reached, in which product, and how to raise the
        limit.
    """
    from .automaton import StateLimitError

    if limit is None or need < SMALL_STEP:
        return
    held = footprint()
    if held + need <= limit:
        return
    raise StateLimitError(
        f"{what()} stopped at {reached:,} states reached: the next breadth-first layer "
        f"({frontier:,} states) needs about {format_bytes(need)} and only "
        f"{format_bytes(max(limit - held, 0))} of the {format_bytes(limit)} memory limit is "
        f"left; set {MEMORY_ENV} (e.g. {MEMORY_ENV}=64G) on a machine with more memory, or "
        "reduce the model"
    )
