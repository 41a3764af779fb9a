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


def iter_yaml(A: Automaton, *, description: str = "", header: str = "") -> Iterator[bytes]:
    """:func:`write_yaml` as UTF-8 chunks, the states and transitions a column at a time."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    lines += ["kind: automaton", f"name: {_q(re.sub(r'[^A-Za-z0-9_]', '_', A.name))}"]
    if description:
        lines.append(f"description: {_q(description)}")
    lines.append("events:" if A.n_events else "events: []")
    for e, c, o in zip(A.events, A.controllable, A.observable, strict=True):
        lines.append(f"  - {{name: {_q(e)}, controllable: {str(bool(c)).lower()}, "
                     f"observable: {str(bool(o)).lower()}}}")
    lines.append("states:" if A.n_states else "states: []")
    yield ("\n".join(lines) + "\n").encode("utf-8")
    ids = _StateIds(A)
    flag_init = Strings(["", ", initial: true"])
    flag_marked = Strings(["", ", marked: true"])
    for lo in range(0, A.n_states, CHUNK):
        idx = np.arange(lo, min(lo + CHUNK, A.n_states), dtype=np.int64)
        yield memoryview(rows.lines(len(idx), [
            Text("  - {name: "), *ids.fields(idx),
            Tok(flag_init, (idx == A.initial).view(np.int8)),
            Tok(flag_marked, A.marked[idx].view(np.int8)),
            *ids.description_fields(idx), Text("}\n"),
        ]))
    yield b"transitions:\n" if A.n_transitions else b"transitions: []\n"
    evq = Strings([_q(e) for e in A.events])
    for lo in range(0, A.n_transitions, CHUNK):
        sl = slice(lo, lo + CHUNK)
        src, evt, dst = A.src[sl], A.evt[sl], A.dst[sl]
        yield memoryview(rows.lines(len(src), [
            Text("  - {from: "), *ids.fields(src), Text(", event: "), Tok(evq, evt),
            Text(", to: "), *ids.fields(dst), Text("}\n"),
        ]))


class _StateIds:
    """Quoted identifiers (and, where they differ, quoted original names) of states."""

    def __init__(self, A: Automaton) -> None:
        self.anonymous = A.state_names is None
        if self.anonymous:  # "0", "1"... become q0, q1... described by the number
            return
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
        return [Tok(self.has_description, self.differ[idx].view(np.int8)),
                Tok(self.orig, idx)]


# --------------------------------------------------------------------------- reading
_EVENT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")
_EVENT_LINE = re.compile(r'  - \{name: "([^"]*)", controllable: (true|false), '
                         r'observable: (true|false)\}')
_STATE_LINE = re.compile(r'^  - \{name: "([^"]*)"(, initial: true)?(, marked: true)?'
                         r'(?:, description: "[^"\n]*")?\}$', re.M)
_HEAD = re.compile(r'(?:#[^\n]*\n)*kind: automaton\nname: "([A-Za-z0-9_]*)"\n'
                   r'(?:description: "[^"\n]*"\n)?')


def read_columns(text: str) -> Automaton | None:
    """Read a YAML automaton in exactly the layout :func:`write_yaml` writes, fast.

    The states and transitions are read a block at a time (a regular expression over
    the state lines, a split at the quotes of the transition lines) instead of through
    the general YAML model loader.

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
    if (len(initial) != 1 or len(set(ids)) != len(ids)
            or not all(_IDENT.match(s) for s in ids)):
        return None
    arrays = _transitions(tr_block, {s: i for i, s in enumerate(ids)},
                          {e: j for j, e in enumerate(names)})
    if arrays is None:
        return None
    src, evt, dst = arrays
    if len(src) > 1:
        key = src * len(names) + evt
        if len(np.unique(key)) != len(key):
            return None  # repeated or nondeterministic: the model loader decides
    return Automaton.from_arrays(
        head.group(1), names, ctrl, len(ids), initial[0], [bool(s[2]) for s in states],
        src, evt, dst, observable=obs, state_names=ids,
    )


def _blocks(text: str, at: int) -> tuple[str, str, str] | None:
    """The event, state and transition lines (each block ends with a newline)."""
    out = []
    rest = text[at:]
    for key in ("events", "states", "transitions"):
        if rest.startswith(f"{key}: []\n"):
            out.append("")
            rest = rest[len(key) + 5:]
            continue
        if not rest.startswith(f"{key}:\n"):
            return None
        rest = rest[len(key) + 2:]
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
    return (names, [m.group(2) == "true" for m in found],  # type: ignore[union-attr]
            [m.group(3) == "true" for m in found])  # type: ignore[union-attr]


def _transitions(
    block: str, sidx: dict[str, int], eidx: dict[str, int],
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    if block == "":
        z = np.empty(0, dtype=np.int64)
        return z, z, z
    toks = block.split('"')
    if len(toks) % 6 != 1 or toks[0] != "  - {from: " or toks[-1] != "}\n":
        return None
    if (set(toks[2::6]) != {", event: "} or set(toks[4::6]) != {", to: "}
            or not set(toks[6:-1:6]) <= {"}\n  - {from: "}):
        return None
    n = len(toks) // 6
    try:
        return (np.fromiter(map(sidx.__getitem__, toks[1::6]), np.int64, n),
                np.fromiter(map(eidx.__getitem__, toks[3::6]), np.int64, n),
                np.fromiter(map(sidx.__getitem__, toks[5::6]), np.int64, n))
    except KeyError:
        return None
