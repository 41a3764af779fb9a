"""The ``hshc review`` command, ready to register: ``app.command("review")(review_command)``.

Follows :mod:`hshc.cli`: every input problem is one clear message on stderr with exit
code 2 and never a traceback.  Exit code 1 means the review ran and a verdict regressed
(for CI); 0 otherwise.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated

import typer

__all__ = ["review_command", "EXIT_REGRESSION", "EXIT_INPUT"]

#: Exit code when a verdict regressed.
EXIT_REGRESSION = 1
#: Exit code for bad input (as every hshc command).
EXIT_INPUT = 2


def _err(msg: str) -> None:
    typer.echo(msg.rstrip("\n"), err=True)


@contextmanager
def _user_errors() -> Iterator[None]:
    """Turn every input problem into a clear message and exit code 2 (as hshc.cli does)."""
    from hshc.des import DESError
    from hshc.model import ModelError
    from hshc.synthesis.io import InputError

    from .sources import ReviewInputError

    try:
        yield
    except (ModelError, DESError, InputError, ReviewInputError) as e:
        _err(str(e))
        raise typer.Exit(EXIT_INPUT) from None
    except MemoryError as e:
        _err(f"out of memory: {e}")
        raise typer.Exit(EXIT_INPUT) from None


def _parse_params(items: list[str]) -> dict[str, str]:
    from .sources import ReviewInputError

    out = {}
    for it in items:
        if "=" not in it:
            raise ReviewInputError(f"--param {it!r}: expected NAME=VALUE, e.g. --param n_ugv=4")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def review_command(
    base: Annotated[str, typer.Argument(
        help="Old version: a git revision (origin/main) or a file or folder.")],
    head: Annotated[str, typer.Argument(
        help="New version: a git revision (HEAD) or a file or folder.")],
    path: Annotated[str | None, typer.Argument(
        help="System file, relative to the repository or folders "
             "(default: models/field_team.yaml, or the only kind: system file).")] = None,
    fmt: Annotated[str | None, typer.Option(
        "--format", "-f",
        help="markdown or text (default: markdown unless stdout is a terminal).")] = None,
    witnesses: Annotated[int, typer.Option(
        "--witnesses", "-k", help="Most witness strings per direction.")] = 5,
    param: Annotated[list[str] | None, typer.Option(
        "--param", "-p", help="Override a system parameter in both versions, e.g. "
                              "-p n_ugv=4; repeatable.")] = None,
    repo: Annotated[str, typer.Option(
        help="A folder of the git repository that revisions are looked up in.")] = ".",
    max_states: Annotated[int | None, typer.Option(
        help="Stop any product larger than this many states.")] = None,
) -> None:
    """Review a spec change by behaviour: what the robots may now do, and no longer can.

    Synthesizes both versions and reports, for every changed spec and supervisor, sizes,
    verdict changes, policies, and the shortest event strings the new version allows and
    the old forbids (and the reverse).  A side that exists as a file or folder is read
    from disk, anything else is a git revision.

    Examples:

      hshc review origin/main HEAD

      hshc review old/ new/ models/factory/factory.yaml --format text

    Exit codes: 0 no verdict regressed; 1 a verdict regressed (the supervisors became
    conflicting or blocking, modular no longer equals centralized, a supervisor became
    empty); 2 bad input.
    """
    from hshc.des import DEFAULT_MAX_STATES

    from .formats import render
    from .run import review
    from .sources import ReviewInputError

    with _user_errors():
        if fmt is None:
            fmt = "text" if sys.stdout.isatty() else "markdown"
        if fmt not in ("markdown", "text"):
            raise ReviewInputError(f"--format {fmt!r}: expected 'markdown' or 'text'")
        if witnesses < 0:
            raise ReviewInputError(f"--witnesses {witnesses}: expected a number >= 0")
        r = review(base, head, path, repo=repo, parameters=_parse_params(param or []),
                   k=witnesses, max_states=max_states or DEFAULT_MAX_STATES)
        text = render(r, fmt)
    typer.echo(text, nl=False)
    if r.exit_code:
        raise typer.Exit(EXIT_REGRESSION)
