"""Write an automaton as an hshc ``kind: automaton`` YAML file (readable, re-loadable).

The text is deterministic: events and states in index order, transitions sorted by
(source, event), strings JSON-quoted (valid YAML).  State names that are not
identifiers (product states such as ``(A1,t1)``) are turned into identifiers and the
original name is kept as the state's description.
"""

from __future__ import annotations

import json
import re

from hshc.des import Automaton

__all__ = ["write_yaml", "identifier_names"]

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
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    lines += ["kind: automaton", f"name: {_q(re.sub(r'[^A-Za-z0-9_]', '_', A.name))}"]
    if description:
        lines.append(f"description: {_q(description)}")
    lines.append("events:" if A.n_events else "events: []")
    for e, c, o in zip(A.events, A.controllable, A.observable, strict=True):
        lines.append(f"  - {{name: {_q(e)}, controllable: {str(bool(c)).lower()}, "
                     f"observable: {str(bool(o)).lower()}}}")
    names = [A.state_name(i) for i in range(A.n_states)]
    ids = identifier_names(names)
    lines.append("states:" if A.n_states else "states: []")
    for i, (orig, ident) in enumerate(zip(names, ids, strict=True)):
        attrs = [f"name: {_q(ident)}"]
        if i == A.initial:
            attrs.append("initial: true")
        if A.marked[i]:
            attrs.append("marked: true")
        if orig != ident:
            attrs.append(f"description: {_q(orig)}")
        lines.append("  - {" + ", ".join(attrs) + "}")
    lines.append("transitions:" if A.n_transitions else "transitions: []")
    for a, e, b in zip(A.src.tolist(), A.evt.tolist(), A.dst.tolist(), strict=True):
        lines.append(f"  - {{from: {_q(ids[a])}, event: {_q(A.events[e])}, to: {_q(ids[b])}}}")
    return "\n".join(lines) + "\n"
