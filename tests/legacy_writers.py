"""The writers as they were before they were vectorized: the byte-identity reference.

``tests/test_fast_writers.py`` checks that :mod:`hshc.export` writes exactly these
bytes for random automata.  Copied verbatim (docstrings cut) from the per-string
implementations; do not "improve" them.
"""

# ruff: noqa
from __future__ import annotations

import json
import re

import numpy as np

from hshc.des import Automaton
from hshc.export.ads import tct_event_numbers
from hshc.export.yamlfmt import event_names, identifier_names


# ---- yaml
def _yq(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)


def write_yaml(A: Automaton, *, description: str = "", header: str = "") -> str:
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    # issue 24 class 10: a name that is no YAML model name becomes one ('0' -> 'q0'),
    # and so does an event name (its original kept as the event's description)
    name = re.sub(r"[^A-Za-z0-9_]", "_", A.name)
    name = name if re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", name) else f"q{name}"
    lines += ["kind: automaton", f"name: {_yq(name)}"]
    if description:
        lines.append(f"description: {_yq(description)}")
    lines.append("events:" if A.n_events else "events: []")
    evs = event_names(list(A.events))
    for e, n, c, o in zip(A.events, evs, A.controllable, A.observable, strict=True):
        lines.append(
            f"  - {{name: {_yq(n)}, controllable: {str(bool(c)).lower()}, "
            f"observable: {str(bool(o)).lower()}"
            + (f", description: {_yq(e)}}}" if n != e else "}")
        )
    names = [A.state_name(i) for i in range(A.n_states)]
    ids = identifier_names(names)
    lines.append("states:" if A.n_states else "states: []")
    for i, (orig, ident) in enumerate(zip(names, ids, strict=True)):
        attrs = [f"name: {_yq(ident)}"]
        if i == A.initial:
            attrs.append("initial: true")
        if A.marked[i]:
            attrs.append("marked: true")
        if orig != ident:
            attrs.append(f"description: {_yq(orig)}")
        lines.append("  - {" + ", ".join(attrs) + "}")
    lines.append("transitions:" if A.n_transitions else "transitions: []")
    for a, e, b in zip(A.src.tolist(), A.evt.tolist(), A.dst.tolist(), strict=True):
        lines.append(f"  - {{from: {_yq(ids[a])}, event: {_yq(evs[e])}, to: {_yq(ids[b])}}}")
    return "\n".join(lines) + "\n"


# ---- gen
_COLUMNS = 6


def _symbol(s: str, what: str) -> str:
    if not s or any(c in s for c in '"#') or any(ord(c) < 32 for c in s):
        raise GenFormatError(
            f"cannot write {what} {s!r} to a .gen file: names must be non-empty and "
            "contain no '\"', '#' or control characters"
        )
    esc = s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    if not (s[0].isascii() and s[0].isalpha()) or " " in s:
        return f'"{esc}"'
    return esc


def _field(tok: str) -> str:
    return tok + " " * max(14 - len(tok), 2)


class _Out:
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


def _index_set(idx: list[int], sym: list[str | None]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(idx):
        j = i
        while j < len(idx) and sym[j] is None and idx[j] == idx[i] + (j - i):
            j += 1
        if j - i > 6:
            out += ["<Consecutive>", str(idx[i]), str(idx[j - 1]), "</Consecutive>"]
            i = j
            if i == len(idx):
                break
        out.append(str(idx[i]) if sym[i] is None else sym[i])  # type: ignore[arg-type]
        i += 1
    return out


def write_gen(A: Automaton) -> str:
    n = A.n_states
    sym: list[str | None] = (
        [None] * n if A.state_names is None else [_symbol(s, "state") for s in A.state_names]
    )
    ref = [str(i + 1) if s is None else s for i, s in enumerate(sym)]
    ev = [_symbol(e, "event") for e in A.events]
    alphabet: list[str] = []
    n_attr = 0
    for e, c, o in zip(ev, A.controllable, A.observable, strict=True):
        alphabet.append(e)
        flags = ("C" if c else "") + ("" if o else "o")
        if flags:
            alphabet.append(f"+{flags}+")
            n_attr += 1
    attr_name = A.name.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    head = (
        '<Generator ftype="System">'
        if A.name == "Generator"
        else (f'<Generator name="{attr_name.replace(chr(34), "&quot;")}" ftype="System">')
    )
    stats = [
        ("States:", n),
        ("Init/Marked:", f"{int(not A.is_empty)}/{int(A.marked.sum())}"),
        ("Events:", A.n_events),
        ("Transitions:", A.n_transitions),
        ("StateSymbols:", n - sym.count(None)),
        ("Attrib. E/S/T:", f"{n_attr}/0/0"),
    ]
    out = _Out()
    out.lines += [head, "", "% ", f"%  Statistics for {attr_name}", "% "]
    out.lines += [f"%  {label:<15}{value}" for label, value in stats]
    out.lines += ["% ", ""]
    out.section("Alphabet", alphabet)
    out.section("States", _index_set(list(range(1, n + 1)), sym))
    trans = [
        x for a, e, b in zip(A.src, A.evt, A.dst, strict=True) for x in (ref[a], ev[e], ref[b])
    ]
    out.section("TransRel", trans, per_line=3)
    init = [] if A.is_empty else [A.initial]
    out.section("InitStates", _index_set([i + 1 for i in init], [sym[i] for i in init]))
    mk = [int(i) for i in np.flatnonzero(A.marked)]
    out.section("MarkedStates", _index_set([i + 1 for i in mk], [sym[i] for i in mk]))
    out.lines += ["", "</Generator>", ""]
    return "\n".join(out.lines)


# ---- ads
def write_ads(A: Automaton) -> str:
    num = tct_event_numbers(A)
    order = [] if A.is_empty else [A.initial] + [i for i in range(A.n_states) if i != A.initial]
    tct = {s: k for k, s in enumerate(order)}
    lines = ["# CTCT ADS auto-generated", f"# hshc: name = {json.dumps(A.name)}"]
    lines += [f"# hshc: event {k} = {json.dumps(e)}" for k, e in zip(num, A.events, strict=True)]
    unobs = [str(k) for k, o in zip(num, A.observable, strict=True) if not o]
    if unobs:
        lines.append(f"# hshc: unobservable {' '.join(unobs)}")
    if A.state_names:
        names = A.state_names
        lines += [f"# hshc: state {k} = {json.dumps(names[s])}" for k, s in enumerate(order)]
    name_line = re.sub(r"\s+", "_", A.name.strip()) or "DES"
    marked = sorted(tct[int(i)] for i in np.flatnonzero(A.marked))
    trans = sorted(
        (tct[int(a)], num[int(e)], tct[int(b)]) for a, e, b in zip(A.src, A.evt, A.dst, strict=True)
    )
    lines += [
        "",
        name_line,
        "",
        "State size (State set will be (0,1....,size-1)):",
        "# <-- Enter state size, in range 0 to 2000000, on line below.",
        str(A.n_states),
        "",
        "Marker states:",
        "# <-- Enter marker states, one per line.",
        "# To mark all states, enter *.",
        "# If no marker states, leave line blank.",
        "# End marker list with blank line.",
        *(str(k) for k in marked),
        "",
        "Vocal states:",
        "# <-- Enter vocal output states, one per line.",
        "# Format: State  Vocal_Output.  Vocal_Output in range 10 to 99.",
        "# Example: 0 10",
        "# If no vocal states, leave line blank.",
        "# End vocal list with blank line.",
        "",
        "Transitions:",
        "# <-- Enter transition triple, one per line.",
        "# Format: Exit_(Source)_State  Transition_Label  Entrance_(Target)_State.",
        "# Transition_Label in range 0 to 9999.",
        "# Example: 2 0 1 (for transition labeled 0 from state 2 to state 1).",
        *(f"{a} {e} {b}" for a, e, b in trans),
        "",
    ]
    return "\n".join(lines)


# ---- dot
def _dq(s: str) -> str:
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
        lines.append(f"  d{i} [shape=plaintext, fontcolor=red, label={_dq(label)}];")
        lines.append(f"  s{i} -> d{i} [color=red, style=dotted, arrowhead=none];")
    return lines


def to_dot(
    A: Automaton,
    *,
    disabled: Mapping[str, Iterable[str]] | None = None,
    title: str | None = None,
) -> str:
    lines = [
        f"digraph {_dq(A.name)} {{",
        "  rankdir=LR;",
        f"  label={_dq(A.name if title is None else title)};",
        "  labelloc=t;",
        "  node [shape=circle];",
    ]
    if not A.is_empty:
        lines += ["  init [shape=point, style=invis];", f"  init -> s{A.initial};"]
    for i in range(A.n_states):
        shape = ", shape=doublecircle" if A.marked[i] else ""
        lines.append(f"  s{i} [label={_dq(A.state_name(i))}{shape}];")
    edges: dict[tuple[int, int, bool], list[str]] = {}
    for a, e, b in zip(A.src, A.evt, A.dst, strict=True):
        edges.setdefault((int(a), int(b), not A.controllable[e]), []).append(A.events[e])
    for (a, b, unctrl), evs in sorted(edges.items()):
        style = ", style=dashed" if unctrl else ""
        lines.append(f"  s{a} -> s{b} [label={_dq(', '.join(evs))}{style}];")
    if disabled:
        lines += _disabled_notes(A, disabled)
    lines.append("}")
    return "\n".join(lines) + "\n"
