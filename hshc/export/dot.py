"""Draw automata as Graphviz DOT text, and render that text with Graphviz.

:func:`to_dot` is a pure function: the same automaton always gives the same bytes
(edges sorted by source, target and kind; no timestamps), so drawings diff cleanly.
:func:`render_bytes` and :func:`render` (through the ``graphviz`` package) are the only
places that need Graphviz's ``dot`` program installed.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from hshc.des.automaton import Automaton
from hshc.errors import HshcError

__all__ = [
    "DotRenderError",
    "DotTimeoutError",
    "FAST_LAYOUT",
    "FAST_LAYOUT_EDGES",
    "to_dot",
    "render",
    "render_bytes",
    "render_within",
    "has_graphviz",
]

#: The fallback layout of a drawing ``dot`` cannot lay out within its budget: ``sfdp``
#: (force-directed, multilevel) with straight edges; on the 606-state, 5,962-edge
#: S_B3 of a 5-robot team it takes about 4 s where ``dot`` takes more than 6 minutes.
FAST_LAYOUT = ("sfdp", "-Goverlap=scale", "-Gsplines=line")
#: Drawings with more edges than this go straight to :data:`FAST_LAYOUT` (``dot``'s
#: crossing minimization grows much faster than linearly in the edges).
FAST_LAYOUT_EDGES = 1_000


class DotRenderError(HshcError, RuntimeError):
    """Graphviz is missing or failed to render a drawing."""


class DotTimeoutError(DotRenderError):
    """A Graphviz layout ran longer than its time budget (the program was killed)."""


def _q(s: str) -> str:
    """A DOT double-quoted string."""
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _disabled_notes(A: Automaton, disabled: Mapping[str, Iterable[str]]) -> list[str]:
    lines: list[str] = []
    rows: list[tuple[int, list[str]]] = []
    for state, events in disabled.items():
        i = A.state_index(state)  # raises UnknownStateError
        evs = sorted(set(events), key=lambda e: (A.event_index(e), e))
        if evs:
            rows.append((i, evs))
    for i, evs in sorted(rows):
        label = "\n".join(f"\u2715 {e}" for e in evs)
        lines.append(f"  d{i} [shape=plaintext, fontcolor=red, label={_q(label)}];")
        lines.append(f"  s{i} -> d{i} [color=red, style=dotted, arrowhead=none];")
    return lines


def to_dot(
    A: Automaton,
    *,
    disabled: Mapping[str, Iterable[str]] | None = None,
    title: str | None = None,
) -> str:
    """Graphviz DOT text of an automaton.

    Parameters
    ----------
    A : Automaton
    disabled : mapping of state name to event names, optional
        Events a supervisor disables in each state (e.g. from ``condat``); drawn as a
        red note attached to the state by a red dotted line.
    title : str, optional
        Graph label; the automaton name by default.

    Returns
    -------
    str
        DOT text.  Nodes are ``s0..s{n-1}`` labelled with the state names; the initial
        state has an arrow from an invisible node; marked states are double circles.
        Transitions between the same two states are merged into one edge whose label
        lists the events (in alphabet order), one edge for the controllable events
        (solid) and one for the uncontrollable ones (dashed).

    Raises
    ------
    UnknownStateError, UnknownEventError
        ``disabled`` names a state or event the automaton does not have.

    Examples
    --------
    >>> A = Automaton.from_lists("M", ["idle", "busy"], ["s", "f", "b"],
    ...     [("idle", "s", "busy"), ("busy", "f", "idle"), ("busy", "b", "idle")],
    ...     "idle", ["idle"], ["s"])
    >>> print(to_dot(A, disabled={"idle": {"s"}}))
    digraph "M" {
      rankdir=LR;
      label="M";
      labelloc=t;
      node [shape=circle];
      init [shape=point, style=invis];
      init -> s0;
      s0 [label="idle", shape=doublecircle];
      s1 [label="busy"];
      s0 -> s1 [label="s"];
      s1 -> s0 [label="f, b", style=dashed];
      d0 [shape=plaintext, fontcolor=red, label="✕ s"];
      s0 -> d0 [color=red, style=dotted, arrowhead=none];
    }
    <BLANKLINE>
    """
    lines = [
        f"digraph {_q(A.name)} {{",
        "  rankdir=LR;",
        f"  label={_q(A.name if title is None else title)};",
        "  labelloc=t;",
        "  node [shape=circle];",
    ]
    if not A.is_empty:
        lines += ["  init [shape=point, style=invis];", f"  init -> s{A.initial};"]
    for i in range(A.n_states):
        shape = ", shape=doublecircle" if A.marked[i] else ""
        lines.append(f"  s{i} [label={_q(A.state_name(i))}{shape}];")
    edges: dict[tuple[int, int, bool], list[str]] = {}
    for a, e, b in zip(A.src, A.evt, A.dst, strict=True):
        edges.setdefault((int(a), int(b), not A.controllable[e]), []).append(A.events[e])
    for (a, b, unctrl), evs in sorted(edges.items()):
        style = ", style=dashed" if unctrl else ""
        lines.append(f"  s{a} -> s{b} [label={_q(', '.join(evs))}{style}];")
    if disabled:
        lines += _disabled_notes(A, disabled)
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_bytes(
    dot_text: str, fmt: str, *, timeout: float | None = None, layout: Sequence[str] = ("dot",)
) -> bytes:
    """Render DOT text with Graphviz (through the ``graphviz`` package) in format ``fmt``.

    Parameters
    ----------
    dot_text : str
        DOT text, e.g. from :func:`to_dot`.
    fmt : str
        Any Graphviz output format (``"svg"``, ``"png"``, ``"pdf"``...).
    timeout : float, optional
        Seconds the layout may take; the program is killed beyond them.
    layout : sequence of str
        The Graphviz program and its options (``("dot",)``; :data:`FAST_LAYOUT`).

    Raises
    ------
    DotRenderError
        The format is unknown, the Graphviz program is not installed, or it rejected
        the input.
    DotTimeoutError
        The layout ran longer than ``timeout`` (nothing is returned, nothing written).

    Notes
    -----
    The program runs in a private temporary folder, removed afterwards: some formats
    (``vrml`` writes a ``nodeN.png`` per node) write side files into the current
    folder, and none of them may land in the user's.
    """
    import subprocess
    import tempfile

    import graphviz

    if fmt not in graphviz.FORMATS:
        raise DotRenderError(
            f"unknown Graphviz format {fmt!r}; expected one of "
            f"{', '.join(sorted(graphviz.FORMATS))}"
        )
    prog, *opts = layout
    exe = shutil.which(prog)
    if exe is None:
        raise DotRenderError(
            f"Graphviz's {prog!r} program was not found on PATH; install graphviz "
            "(e.g. 'apt-get install graphviz' or 'brew install graphviz')"
        )
    with tempfile.TemporaryDirectory(prefix="hshc-dot-") as cwd:
        try:
            r = subprocess.run(
                [exe, *opts, f"-T{fmt}"],
                input=dot_text.encode("utf-8"),
                capture_output=True,
                cwd=cwd,
                timeout=timeout,
            )
        except subprocess.TimeoutExpired:  # run() has killed and reaped it
            raise DotTimeoutError(
                f"{prog} -T{fmt} ran longer than {timeout:g} s and was stopped"
            ) from None
    if r.returncode != 0:
        err = r.stderr.decode("utf-8", "replace").strip()
        raise DotRenderError(f"{prog} -T{fmt} failed (exit {r.returncode}): {err}")
    return r.stdout


def render_within(
    dot_text: str, fmt: str, budget: float, *, edges: int | None = None
) -> tuple[bytes, str]:
    """Render within a time budget: ``dot``, then the fast layout if ``dot`` runs over.

    Each layout gets ``budget`` seconds, so a drawing takes at most twice that.  A
    drawing of more than :data:`FAST_LAYOUT_EDGES` edges goes straight to
    :data:`FAST_LAYOUT`, with no second try.

    Parameters
    ----------
    dot_text : str
        DOT text, e.g. from :func:`to_dot`.
    fmt : str
        A Graphviz output format.
    budget : float
        Seconds each layout may take.
    edges : int, optional
        The drawing's edges (by default counted in ``dot_text``).

    Returns
    -------
    (bytes, str)
        The drawing and the program that laid it out (``dot`` or ``sfdp``).

    Raises
    ------
    DotTimeoutError
        Every layout tried ran over the budget.
    DotRenderError
        See :func:`render_bytes`.
    """
    n = dot_text.count("->") if edges is None else edges
    if n <= FAST_LAYOUT_EDGES:
        try:
            return render_bytes(dot_text, fmt, timeout=budget), "dot"
        except DotTimeoutError:
            pass  # the fast layout, with its own budget
    return render_bytes(dot_text, fmt, timeout=budget, layout=FAST_LAYOUT), FAST_LAYOUT[0]


def render(dot_text: str, fmt: str, out_path: str | os.PathLike[str]) -> Path:
    """Render DOT text with Graphviz into ``out_path`` in format ``fmt``.

    Parameters
    ----------
    dot_text : str
        DOT text, e.g. from :func:`to_dot`.
    fmt : str
        Any Graphviz output format (``"svg"``, ``"png"``, ``"pdf"``...).
    out_path : path-like
        File to write.

    Returns
    -------
    pathlib.Path
        ``out_path``.

    Raises
    ------
    DotRenderError
        See :func:`render_bytes`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "g.svg"
    >>> render('digraph { a -> b; }', "svg", out).read_text().count("<svg")  # doctest: +SKIP
    1
    """
    out = Path(out_path)
    out.write_bytes(render_bytes(dot_text, fmt))
    return out


def has_graphviz() -> bool:
    """Whether Graphviz's ``dot`` program is installed (needed to render drawings)."""
    return shutil.which("dot") is not None
