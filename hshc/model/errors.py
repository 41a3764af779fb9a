"""Diagnostics and the :class:`ModelError` every model-loading problem is reported with.

A :class:`Diagnostic` is one problem at one place in a file (1-based line and column).
Loaders collect diagnostics in a :class:`Collector` and raise a single
:class:`ModelError` carrying all of them, so a user sees every problem of a file at once.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from hshc.errors import HshcError

__all__ = ["Diagnostic", "ModelError", "Collector", "did_you_mean", "excerpt"]

#: Most characters of user text quoted in a message.
EXCERPT_LENGTH = 40


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One problem found in a model file.

    Attributes
    ----------
    path : str
        File the problem is in, as given by the caller.
    line, column : int
        1-based position; ``1, 1`` when the problem concerns the whole file.
    message : str
        What is wrong, naming the offending key, state, event or name.

    Examples
    --------
    >>> str(Diagnostic("m1.yaml", 7, 13, "transition uses unknown event 'strat'"))
    "m1.yaml:7:13: transition uses unknown event 'strat'"
    """

    path: str
    line: int
    column: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}: {self.message}"


class ModelError(HshcError, ValueError):
    """One or more problems in model files.

    Parameters
    ----------
    diagnostics : iterable of Diagnostic
        The problems, reported in file order.

    Examples
    --------
    >>> err = ModelError([Diagnostic("a.yaml", 2, 1, "x"), Diagnostic("a.yaml", 1, 1, "y")])
    >>> print(err)
    a.yaml:1:1: y
    a.yaml:2:1: x
    """

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics: list[Diagnostic] = sorted(set(diagnostics))
        super().__init__("\n".join(str(d) for d in self.diagnostics))


@dataclass
class Collector:
    """Accumulates diagnostics for one file.

    Parameters
    ----------
    path : str or Path
        File name used in every diagnostic.
    """

    path: str | Path
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def add(self, pos: tuple[int, int], message: str) -> None:
        """Record ``message`` at ``pos`` = (line, column).

        Parameters
        ----------
        pos : tuple[int, int]
        message : str
        """
        self.diagnostics.append(Diagnostic(str(self.path), pos[0], pos[1], message))

    def raise_if_any(self) -> None:
        """Raise :class:`ModelError` if anything was recorded."""
        if self.diagnostics:
            raise ModelError(self.diagnostics)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A `` (did you mean 'x'?)`` suffix naming the closest choice, or ``''``.

    Parameters
    ----------
    word : str
    choices : Iterable[str]

    Examples
    --------
    >>> did_you_mean("takeof", ["takeoff", "land"])
    " (did you mean 'takeoff'?)"
    >>> did_you_mean("zzz", ["takeoff"])
    ''
    """
    best = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {best[0]!r}?)" if best else ""


def excerpt(value: object, limit: int = EXCERPT_LENGTH) -> str:
    """``value`` quoted for a message: escaped (``repr``), at most ``limit`` characters.

    Messages quote the user's own text only through this, so a message never carries
    more than a short, printable piece of a file.

    Parameters
    ----------
    value : object
    limit : int, optional

    Examples
    --------
    >>> excerpt("takeoff")
    "'takeoff'"
    >>> excerpt("root:x:0:0:root:/root:/bin/bash\\ndaemon:x:1:1:daemon:/usr/sbin", 20)
    "'root:x:0:0:root:/roo...'"
    >>> excerpt("a\\x1b[31mb")
    "'a\\\\x1b[31mb'"
    """
    text = value if isinstance(value, str) else str(value)
    if len(text) > limit:
        return repr(text[:limit])[:-1] + "...'"
    return repr(text)
