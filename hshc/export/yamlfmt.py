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
from hshc.export.rows import CHUNK, Strings, assemble, const, digits, optional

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
    for lo in range(0, A.n_states, CHUNK):
        idx = np.arange(lo, min(lo + CHUNK, A.n_states), dtype=np.int64)
        k = len(idx)
        yield assemble([
            const("  - {name: ", k), ids.take(idx),
            optional(", initial: true", idx == A.initial),
            optional(", marked: true", A.marked[idx]),
            *ids.description(idx), const("}\n", k),
        ])
    yield b"transitions:\n" if A.n_transitions else b"transitions: []\n"
    evq = Strings([_q(e) for e in A.events])
    for lo in range(0, A.n_transitions, CHUNK):
        sl = slice(lo, lo + CHUNK)
        src, evt, dst = A.src[sl], A.evt[sl], A.dst[sl]
        k = len(src)
        yield assemble([
            const("  - {from: ", k), ids.take(src), const(", event: ", k), evq.take(evt),
            const(", to: ", k), ids.take(dst), const("}\n", k),
        ])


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

    def take(self, idx: np.ndarray) -> np.ndarray:
        if self.anonymous:
            k = len(idx)
            return np.concatenate([const('"q', k), digits(idx), const('"', k)], axis=1)
        return self.ids.take(idx)

    def description(self, idx: np.ndarray) -> list[np.ndarray]:
        k = len(idx)
        if self.anonymous:
            return [const(', description: "', k), digits(idx), const('"', k)]
        return [optional(", description: ", self.differ[idx]), self.orig.take(idx)]
