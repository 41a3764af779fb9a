"""Reports of a synthesis run: TCT-style text, machine-readable JSON, the files to write.

All functions are pure and return text or plain data; sorting is explicit and nothing
depends on the clock, so identical input gives byte-identical output.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from hshc import __version__
from hshc.des import Automaton, ControlTable, is_controllable, is_nonblocking
from hshc.export import rows, to_dot
from hshc.export.ads import iter_ads
from hshc.export.gen import iter_gen
from hshc.export.yamlfmt import iter_yaml

from .localization import (
    Localization,
    RobotObservation,
    local_stem,
    observation_plan,
    robot_needs,
)
from .results import EXPLICIT, MonolithicResult, SpecResult, SpecVerdict, SynthesisResult

__all__ = [
    "CONTROL_ROWS_IN_REPORT",
    "DEFAULT_FORMATS",
    "ADS_MAX_STATES",
    "ONE_FILE_TRANSITIONS",
    "DRAW_MAX_STATES",
    "FORMATS",
    "output_files",
    "report_text",
    "synthesis_json",
]

#: Every supervisor file format ``hshc synth --formats`` knows.
FORMATS = ("yaml", "gen", "ads", "dot", "svg")
#: Written when ``--formats`` is not given (DOT only for supervisors small enough to draw).
DEFAULT_FORMATS = ("yaml", "gen", "ads", "dot")
#: Above this many states a drawing is skipped unless asked for by ``--formats``.
DRAW_MAX_STATES = 1_000
#: Above this many transitions a default run writes one supervisor file, the ``.gen``
#: (libFAUDES's format, which every hshc command reads back fast): 26 M transitions are
#: 1.1 GiB as .gen, 1.4 GiB more as .yaml, and writing text that size is disk-bound.
ONE_FILE_TRANSITIONS = 1_000_000
#: TCT's own limit on an automaton's states (its ADS files say "in range 0 to 2000000"):
#: above it, a default run skips the .ads file, which TCT could not read.
ADS_MAX_STATES = 2_000_000
#: Above this many rows, control data goes to its own ``<S>DAT.txt`` file.
CONTROL_ROWS_IN_REPORT = 500

#: A file's content: its text, or a function giving its UTF-8 bytes chunk by chunk.
Content = str | Callable[[], Iterable[bytes | memoryview]]


#: Control data of a quotient supervisor is listed up to this many states in report.txt.
CONTROL_LINES = 40


def _yn(b: bool | None) -> str:
    return "n/a" if b is None else ("yes" if b else "no")


ControlData = Mapping[str, frozenset[str]] | ControlTable


def _n_rows(data: ControlData) -> int:
    return len(data) if isinstance(data, ControlTable) else sum(1 for v in data.values() if v)


def _control_lines(data: ControlData) -> list[str]:
    if _n_rows(data) == 0:
        return ["    (no controllable event is ever disabled)"]
    return b"".join(_control_rows(data)).decode("utf-8").rstrip("\n").split("\n")


def _control_rows(data: ControlData) -> Iterator[bytes | memoryview]:
    """``    state : e1, e2`` lines (events by name), a column at a time for a table."""
    if not isinstance(data, ControlTable):
        rows_ = [(s, sorted(evs)) for s, evs in data.items() if evs]
        width = max((len(s) for s, _ in rows_), default=0)
        yield "".join(f"    {s:<{width}} : {', '.join(evs)}\n" for s, evs in rows_).encode()
        return
    S = data.supervisor
    masks, inv = data.distinct()
    sets = rows.Strings(
        [" : " + ", ".join(sorted(S.events[e] for e in np.flatnonzero(m))) + "\n" for m in masks]
    )
    if S.state_names is None:
        width = len(str(int(data.states.max())))

        def names(idx: np.ndarray) -> rows.Field:
            return rows.Num(data.states[idx], width)
    else:
        picked = [S.state_names[s] for s in data.states.tolist()]
        width = max(len(s) for s in picked)
        table = rows.Strings([s.ljust(width) for s in picked])

        def names(idx: np.ndarray) -> rows.Field:
            return rows.Tok(table, idx)

    for lo in range(0, len(data), rows.CHUNK):
        idx = np.arange(lo, min(lo + rows.CHUNK, len(data)))
        yield rows.lines(
            len(idx), [rows.Text("    "), names(idx), rows.Tok(sets, inv[idx])]
        ).data  # no copy


def _control_summary(S: Automaton, data: ControlData, file: str) -> list[str]:
    """A few lines in place of control data too long for the report."""
    if isinstance(data, ControlTable):
        counts = dict(zip(S.events, data.disabled.sum(axis=0).tolist(), strict=True))
    else:
        counts = {}
        for evs in data.values():
            for e in evs:
                counts[e] = counts.get(e, 0) + 1
    per = ", ".join(f"{e} in {counts[e]:,}" for e in sorted(counts) if counts[e])
    return [
        f"    {_n_rows(data):,} of {S.n_states:,} states disable a controllable event; "
        f"the full control data is in {file}",
        f"    disabled: {per}",
    ]


def _control_block(S: Automaton, data: ControlData) -> list[str]:
    if _n_rows(data) > CONTROL_ROWS_IN_REPORT:
        return _control_summary(S, data, f"{S.name}DAT.txt")
    return _control_lines(data)


def _spec_section(r: SpecResult, mode: str) -> list[str]:
    pol = f" (policies {', '.join(r.policies)})" if r.policies else ""
    out = [
        f"== {r.name}{pol} ==",
        f"  local plant     : {_names(r.local_plant)}  "
        f"({r.local_size[0]} states, {r.local_size[1]} transitions)",
        f"  specification   : {r.spec.name}  ({r.spec.n_states} states, "
        f"{r.spec.n_transitions} transitions, {r.spec.n_events} events)",
        f"  method          : {r.method}",
    ]
    out += _role_lines(r)
    out.append(f"  controllable as given : {_yn(r.controllable_as_given)}")
    if r.counterexample is not None:
        c = r.counterexample
        s = " ".join(c.string) if c.string else "ε (at the start)"
        out.append(
            f"    shortest witness: after  {s}  the plant can execute uncontrollable "
            f"{c.event!r}, which {r.spec.name} forbids (state {c.state})"
        )
    out.append(f"  nonblocking as given  : {_yn(r.nonblocking_as_given)}")
    if mode == "monolithic":
        return out + [""]
    if r.used == "direct":
        out.append(
            f"  used            : direct — {r.spec.name} is the supervisor {r.s_name} "
            f"(its closed loop equals Supcon: {_yn(r.direct_matches_supcon)})"
        )
    else:
        out.append(f"  used            : supcon — {r.s_name} = Supcon(local plant, {r.spec.name})")
    n, t = r.size
    out.append(f"  supervisor      : {r.s_name}  ({n} states, {t} transitions)")
    if r.on_quotient:
        q = r.supervisor
        out.append(
            f"    computed on the symmetry quotient: {q.n_states} orbit states, "
            f"{q.n_transitions} transitions (files orbits/{r.s_name}.*; run it "
            "with hshc.des.symmetry.SymmetricSupervisor)"
        )
    if r.used == "supcon" and r.reduced is not None:
        out.append(
            f"  reduced         : {r.reduced.name}  ({r.reduced.n_states} states, "
            f"{r.reduced.n_transitions} transitions; same closed loop)"
        )
    where = " on the quotient (labels event@local state)" if r.method != EXPLICIT else ""
    out.append(f"  control data {r.s_name}DAT{where} (state : disabled controllable events):")
    data_lines = _control_block(r.supervisor, r.control_data)
    if r.on_quotient and len(data_lines) > CONTROL_LINES:
        more = len(data_lines) - CONTROL_LINES
        data_lines = data_lines[:CONTROL_LINES] + [
            f"    ... {more} more orbit states (all of them in orbits/{r.s_name}.dot)"
        ]
    out += data_lines
    out.append("")
    return out


def _role_lines(r: SpecVerdict) -> list[str]:
    """``role ugv -> any of ugv1, ugv2: ...`` for every role bound to several instances."""
    out = []
    for role, members in r.roles:
        first = members[0] + "."
        local = next((e[len(first) :] for e in r.spec.events if e.startswith(first)), None)
        head = f"  role {role} -> any of {_names(list(members))}"
        if local is None:
            out.append(f"{head}: its transitions fire on any member's event")
            continue
        alts = " or ".join(f"{m}.{local}" for m in members[:3])
        more = f" or ... ({len(members)} members)" if len(members) > 3 else ""
        out.append(
            f"{head}: a transition on {role}.{local} fires on whichever member's event "
            f"comes first ({alts}{more}), and so for every {role}.* event"
        )
    return out


def _names(names: list[str]) -> str:
    if len(names) <= 8:
        return ", ".join(names)
    return f"{', '.join(names[:3])}, ..., {names[-1]} ({len(names)} instances)"


def _check_lines(res: SynthesisResult) -> list[str]:
    out = ["## Checks and the method that proved each", ""]
    for c in res.checks:
        out.append(f"  {c.name} [{c.subject}]: {_yn(c.holds)} — {c.method}")
        if c.witness is not None:
            out.append(f"    shortest witness: {' '.join(c.witness) or 'ε'}")
    return out + [""]


def _central_section(res: MonolithicResult) -> list[str]:
    c = res.centralized
    out = [
        f"== {c.name} (monolithic supervisor) ==",
        f"  plant           : {', '.join(a.name for a in res.components)}  "
        f"({res.plant_size[0]} states, {res.plant_size[1]} transitions)",
        f"  supervisor      : {c.name}  ({c.n_states} states, {c.n_transitions} "
        "transitions)" + ("  EMPTY" if c.is_empty else ""),
    ]
    if res.central_data is not None:
        out.append(f"  control data {c.name}DAT (state : disabled controllable events):")
        out += _control_block(c, res.central_data)
    return out + [""]


def report_text(
    res: SynthesisResult,
    source: str = "",
    notes: Iterable[str] = (),
    localization: list[Localization] | None = None,
) -> str:
    """The TCT-style ``report.txt`` of a synthesis run.

    ``notes`` are lines for a closing ``## Files`` section (files skipped or moved out).

    Parameters
    ----------
    res : SynthesisResult
        The synthesis result.
    source : str, optional
    notes : Iterable[str], optional
    localization : list of Localization, optional
        Local controllers (``hshc synth --localize``), for a ``## Localization`` section.
    """
    head = [f"# hshc {__version__} synthesis report: {res.system} ({res.mode})"]
    if source:
        head.append(f"# input: {source}")
    lines = head + ["", "## Log (TCT MAKEIT style: NAME = Op(args)  (states,transitions))", ""]
    lines += res.log
    lines += ["", "## Specifications and supervisors", ""]
    for r in res.specs:
        lines += _spec_section(r, res.mode)
    if isinstance(res, MonolithicResult):
        lines += _central_section(res)
    if res.checks:
        lines += _check_lines(res)
    lines += ["## Verdicts", ""]
    if res.mode == "modular":
        for r in res.specs:
            lines.append(
                f"  {r.s_name:<8} controllable yes, nonblocking "
                f"{_yn(r.used == 'direct' or is_nonblocking(r.supervisor))}, "
                f"{r.used}"
            )
        lines.append(f"  nonconflicting (plant with all supervisors): {_yn(res.nonconflicting)}")
        if res.conflict_witness is not None:
            lines.append(
                "    shortest witness (after it no marked state can be reached): "
                + (" ".join(res.conflict_witness) or "ε")
            )
        if res.conflict_specs:
            lines.append(
                "  conflicting specifications (a minimal set: without any one of them the "
                f"rest are nonconflicting): {', '.join(res.conflict_specs)}"
            )
            lines.append(
                "    shortest witness (after it no marked state can be reached): "
                + (" ".join(res.conflict_specs_witness or ()) or "ε")
            )
        lines.append(
            f"  modular = centralized (same closed and marked language): "
            f"{_yn(res.modular_equals_centralized)}"
        )
        if res.central_size is not None:
            lines.append(
                f"  centralized supervisor S: {res.central_size[0]} states, "
                f"{res.central_size[1]} transitions"
                + (
                    " (EMPTY: the specifications together admit no nonblocking behaviour)"
                    if res.central_empty
                    else ""
                )
            )
    elif isinstance(res, MonolithicResult):
        c = res.centralized
        lines.append(
            f"  {c.name}: {c.n_states} states, {c.n_transitions} transitions, "
            f"controllable yes, nonblocking {_yn(res.nonconflicting)}"
        )
        for r in res.specs:
            lines.append(
                f"  {r.spec.name:<8} controllable as given "
                f"{_yn(r.controllable_as_given)}, nonblocking as given "
                f"{_yn(r.nonblocking_as_given)}"
            )
    if localization is not None:
        lines += _localization_lines(res, localization)
    else:
        lines += _declared_observation(res)
    if res.warnings:
        lines += ["", "## Warnings", ""]
        lines += [f"  WARNING: {w}" for w in res.warnings]
    notes = list(notes)
    if notes:
        lines += ["", "## Files", ""]
        lines += [f"  {n}" for n in notes]
    return "\n".join(lines).rstrip() + "\n"


def _localization_lines(res: SynthesisResult, locs: list[Localization]) -> list[str]:
    """The ``## Localization`` section: TCT ``localize`` lines per supervisor, then what
    each robot must hear."""
    out = [
        "",
        "## Localization (Cai & Wonham 2010, TCT localize: one local controller per robot)",
        "",
    ]
    for loc in locs:
        if loc.skipped is not None:
            out += [f"  {loc.supervisor}: not localized, {loc.skipped}", ""]
            continue
        out.append(f"  {loc.supervisor} on {loc.plant}:")
        for c in loc.controllers:
            A = c.automaton
            out.append(
                f"    localize           : {A.name} = Localize({loc.plant},{loc.supervisor},"
                f"{c.agent})  ({A.n_states} states, {A.n_transitions} transitions)"
            )
            out.append(f"      controls         : {', '.join(c.controls) or '-'}")
            out.append(f"      must hear        : {', '.join(c.must_hear) or '-'}")
        out.append(f"    control-equivalent : {_yn(loc.equivalent)}")
        out.append("")
    skipped = sum(loc.skipped is not None for loc in locs)
    out.append(
        "  events each robot must receive from the other robots ("
        + ("all supervisors" if not skipped else f"{len(locs) - skipped} localized supervisors")
        + "):"
    )
    for need in robot_needs(res, locs):
        heard = "; ".join(
            f"{who or '(no robot)'}: {', '.join(evs)}" for who, evs in need.hears.items()
        )
        out.append(f"    {need.robot:<8} {heard or '-'}")
    return out + _observation_lines(observation_plan(res, locs))


def _declared_observation(res: SynthesisResult) -> list[str]:
    """An ``## Observation`` section: the events declared unobservable and what each
    robot the system's ``observation`` names hears (none when neither is there)."""
    hidden = [
        e for c in res.components for e, o in zip(c.events, c.observable, strict=True) if not o
    ]
    if not hidden and not res.observation:
        return []
    out = ["", "## Observation", ""]
    if hidden:
        out.append(f"  unobservable events : {', '.join(hidden)}")
    for robot, heard in res.observation.items():
        by: dict[str, list[str]] = {}
        for e, link in heard.items():
            by.setdefault(link, []).append(e)
        out.append(
            f"  {robot:<8} hears    : "
            + "; ".join(f"over {k}: {', '.join(v)}" for k, v in sorted(by.items()))
        )
    out.append("  (hshc synth --localize checks this against what each robot must hear)")
    return out


def _observation_lines(plan: list[RobotObservation]) -> list[str]:
    """What each robot hears and over which link, checked against what it needs."""
    if not any(p.declared or p.unobservable for p in plan):
        return [
            "",
            "  observation: every robot hears what its local controllers need, over the "
            "radio (the system declares no 'observation')",
        ]
    out = [
        "",
        "  observation (the system's 'observation'; a robot it does not name hears what "
        "it needs, over the radio):",
    ]
    for p in plan:
        links: dict[str, int] = {}
        for link in p.hears.values():
            links[link] = links.get(link, 0) + 1
        how = ", ".join(f"{n} over {k}" for k, n in sorted(links.items())) or "nothing"
        out.append(
            f"    {p.robot:<8} {'declared' if p.declared else 'default '}: hears {how}: "
            + ("ok" if p.ok else "FAILS")
        )
        if p.missing:
            out.append(f"      does not hear    : {', '.join(p.missing)}")
        if p.unobservable:
            out.append(f"      needs unobservable: {', '.join(p.unobservable)}")
        if p.unused:
            out.append(f"      hears, not needed: {', '.join(p.unused)}")
    return out


def observation_json(res: SynthesisResult, locs: list[Localization]) -> list[dict[str, Any]]:
    """Per robot, what it hears (event -> link) and what it misses.

    Parameters
    ----------
    res : SynthesisResult
    locs : list of Localization
    """
    return [
        {
            "robot": p.robot,
            "declared": p.declared,
            "hears": dict(p.hears),
            "missing": list(p.missing),
            "unobservable": list(p.unobservable),
            "unused": list(p.unused),
            "ok": p.ok,
        }
        for p in observation_plan(res, locs)
    ]


def localization_json(res: SynthesisResult, locs: list[Localization]) -> dict[str, Any]:
    """The ``localization`` key of ``synthesis.json`` (``hshc synth --localize``).

    Parameters
    ----------
    res : SynthesisResult
        The synthesis result.
    locs : list of Localization
        Its localization (:func:`~hshc.synthesis.localization.localize_result`).
    """
    return {
        "supervisors": [
            {
                "supervisor": loc.supervisor,
                "plant": loc.plant,
                "control_equivalent": loc.equivalent,
                "skipped": loc.skipped,
                "local": [
                    {
                        "robot": c.agent,
                        "name": c.automaton.name,
                        "states": c.automaton.n_states,
                        "transitions": c.automaton.n_transitions,
                        "controls": list(c.controls),
                        "must_hear": list(c.must_hear),
                    }
                    for c in loc.controllers
                ],
            }
            for loc in locs
        ],
        "robots": [
            {"robot": n.robot, "hears": {k: list(v) for k, v in n.hears.items()}}
            for n in robot_needs(res, locs)
        ],
        "observation": observation_json(res, locs),
    }


def _size(a: Automaton) -> dict[str, Any]:
    return {"name": a.name, "states": a.n_states, "transitions": a.n_transitions}


def _witness(r: SpecResult) -> dict[str, Any] | None:
    c = r.counterexample
    if c is None:
        return None
    return {"string": list(c.string), "event": c.event, "state": c.state}


def synthesis_json(
    res: SynthesisResult, localization: list[Localization] | None = None
) -> dict[str, Any]:
    """The ``synthesis.json`` document, the same shape for the team and the quick form.

    ``schemas/synthesis.schema.json`` describes it; the keys ``components``, ``specs``,
    ``nonconflicting`` and ``modular_equals_centralized`` are the paper team's.

    Parameters
    ----------
    res : SynthesisResult
        The synthesis result.
    localization : list of Localization, optional
        Local controllers (``hshc synth --localize``): adds the ``localization`` key.
    """
    comps = [
        {"name": c.name, "states": c.n_states, "transitions": c.n_transitions, "events": c.n_events}
        for c in res.components
    ]
    specs = []
    for r in res.specs:
        sup = res.centralized if isinstance(res, MonolithicResult) else r.supervisor
        specs.append(
            {
                "name": r.name,
                "local_plant": list(r.local_plant),
                "controllable_as_given": r.controllable_as_given,
                "nonblocking_as_given": r.nonblocking_as_given,
                "witness": _witness(r),
                "used": r.used,
                "method": r.method,
                "supervisor": (
                    {"name": r.s_name, "states": r.size[0], "transitions": r.size[1]}
                    if res.mode == "modular"
                    else {
                        "name": sup.name,
                        "states": sup.n_states,
                        "transitions": sup.n_transitions,
                    }
                ),
            }
        )
    sups = []
    quotient = {r.s_name: r for r in res.specs if getattr(r, "on_quotient", False)}
    for S, data, reduced in _supervisors(res):
        q = quotient.get(S.name) if not isinstance(res, MonolithicResult) else None
        team = q.size if q is not None else (S.n_states, S.n_transitions)
        sups.append(
            {
                "name": S.name,
                "states": team[0],  # the team's, whichever method decided (issue 24)
                "transitions": team[1],
                "quotient": None
                if q is None
                else {"states": S.n_states, "transitions": S.n_transitions},
                "empty": S.is_empty,
                "control_states": _n_rows(data),
                "reduced": None if reduced is None else _size(reduced),
            }
        )
    doc: dict[str, Any] = {
        "form": res.form,
        "system": res.system,
        "mode": res.mode,
        "components": comps,
        "plant": None
        if res.plant_size is None
        else {"states": res.plant_size[0], "transitions": res.plant_size[1]},
        "specs": specs,
        "supervisors": sups,
        "nonconflicting": res.nonconflicting,
        "modular_equals_centralized": res.modular_equals_centralized,
        "warnings": res.warnings,
    }
    # the same keys for both forms: a monolithic run has one method and no modular checks
    doc["method"] = res.method
    doc["conflict_witness"] = None if res.conflict_witness is None else list(res.conflict_witness)
    doc["checks"] = [c.as_json() for c in res.checks]
    if localization is not None:
        doc["localization"] = localization_json(res, localization)
    return doc


def dumps(doc: Any) -> str:
    """Deterministic JSON text.

    Parameters
    ----------
    doc : Any
    """
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def _supervisors(
    res: SynthesisResult,
) -> list[tuple[Automaton, ControlData, Automaton | None]]:
    """(supervisor, its control data, its reduced form) for every supervisor written."""
    if isinstance(res, MonolithicResult):
        data: ControlData = res.central_data if res.central_data is not None else {}
        return [(res.centralized, data, None)]
    return [(r.supervisor, r.control_data, r.reduced) for r in res.specs]


def _stream(make: Callable[[], Iterable[bytes | memoryview]]) -> Content:
    return make


def _disabled_dict(data: ControlData) -> dict[str, set[str]]:
    d = data.as_dict() if isinstance(data, ControlTable) else data
    return {k: set(v) for k, v in d.items()}


def supervisor_files(
    S: Automaton,
    *,
    disabled: ControlData | None = None,
    note: str = "",
    stem: str | None = None,
    formats: Iterable[str] = DEFAULT_FORMATS,
) -> dict[str, Content]:
    """``{file name: content}`` of one supervisor in the given formats.

    Large files are streamed: their content is a function yielding UTF-8 chunks.
    ``svg`` needs Graphviz and is rendered when the file is written.

    Parameters
    ----------
    S : Automaton
        The supervisor.
    disabled : ControlData | None, optional
    note : str, optional
    stem : str | None, optional
    formats : Iterable[str], optional
    """
    stem = S.name if stem is None else stem
    fmts = set(formats)
    out: dict[str, Content] = {}
    if "yaml" in fmts:
        out[f"{stem}.yaml"] = _stream(
            lambda: iter_yaml(S, description=note, header="written by hshc synth; re-loadable")
        )
    if "gen" in fmts:
        out[f"{stem}.gen"] = _stream(lambda: iter_gen(S))
    if "ads" in fmts:
        out[f"{stem}.ads"] = _stream(lambda: iter_ads(S))
    if fmts & {"dot", "svg"}:
        dot = to_dot(S, disabled=_disabled_dict(disabled or {}))
        if "dot" in fmts:
            out[f"{stem}.dot"] = dot
        if "svg" in fmts:
            out[f"{stem}.svg"] = _Drawing(dot, f"{stem}.svg", S.n_states, S.n_transitions)
    return out


@dataclass(frozen=True)
class _Drawing:
    """An SVG drawing still to render: callable as streamed content (no time limit), or
    rendered within a budget by :func:`_draw_all`."""

    dot: str
    file: str
    states: int
    transitions: int

    def __call__(self) -> list[bytes]:
        from hshc.export import render_bytes

        return [render_bytes(self.dot, "svg")]

    @property
    def size(self) -> str:
        return f"{self.states:,} states, {self.transitions:,} transitions"


def _draw_all(
    files: dict[str, Content],
    budget: float,
    progress: Callable[[str], None],
    warnings: list[str],
) -> list[str]:
    """Render every :class:`_Drawing` of ``files`` within ``budget`` seconds per layout.

    A drawing ``dot`` cannot lay out in time is redrawn with the fast layout
    (:func:`hshc.export.render_within`); one that runs over with it too is dropped from
    ``files`` (so no file, and no half-written one) and a warning is appended to
    ``warnings``.  Two drawings are laid out at a time.  Returns the report's notes.
    """
    from concurrent.futures import ThreadPoolExecutor

    from hshc.export import DotTimeoutError, render_within

    todo = [(k, v) for k, v in files.items() if isinstance(v, _Drawing)]
    if not todo:
        return []

    def draw(job: tuple[int, tuple[str, _Drawing]]) -> tuple[str, bytes | None, str]:
        i, (key, d) = job
        progress(f"drawing {i}/{len(todo)}: {d.file} ({d.size})")
        try:
            data, layout = render_within(d.dot, "svg", budget, edges=d.transitions)
        except DotTimeoutError:
            return key, None, ""
        return key, data, layout

    notes = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        for key, data, layout in pool.map(draw, enumerate(todo, 1)):
            d = files[key]
            assert isinstance(d, _Drawing)
            if data is None:
                del files[key]
                msg = (
                    f"{key} not written: its layout ran over the drawing budget of "
                    f"{budget:g} s ({d.size}); raise it with --svg-budget SECONDS"
                )
                warnings.append(msg)
                notes.append(msg)
                continue
            files[key] = data.decode("utf-8")
            if layout != "dot":
                notes.append(
                    f"{key}: laid out with {layout} (straight edges), faster than dot "
                    f"for its size ({d.size})"
                )
    return notes


def _plan(
    S: Automaton, asked: set[str] | None, draw_limit: int, svg: bool, svg_ok: bool
) -> tuple[list[str], list[str]]:
    """Formats to write for ``S``, and report lines for the drawings skipped."""
    if asked is None:
        fmts = [*DEFAULT_FORMATS, *(["svg"] if svg else [])]
    else:
        fmts = [f for f in FORMATS if f in asked]
    notes = []
    big = [f for f in fmts if f in ("dot", "svg")] if asked is None else []
    if big and S.n_states > draw_limit:
        fmts = [f for f in fmts if f not in big]
        notes.append(
            f"{' and '.join(f'{S.name}.{f}' for f in big)} not written: "
            f"{S.n_states:,} states is above the drawing limit of {draw_limit:,} "
            f"(ask with --formats yaml,gen,ads,{','.join(big)})"
        )
    if asked is None and S.n_transitions > ONE_FILE_TRANSITIONS:
        rest = [f for f in fmts if f in ("yaml", "ads")]
        fmts = [f for f in fmts if f not in rest]
        if rest:
            notes.append(
                f"{' and '.join(f'{S.name}.{f}' for f in rest)} not written: "
                f"{S.n_transitions:,} transitions is above {ONE_FILE_TRANSITIONS:,}, "
                f"where a default run writes one supervisor file, {S.name}.gen "
                "(libFAUDES's format, read by every hshc command); ask with "
                "--formats yaml,gen,ads"
            )
    if asked is None and "ads" in fmts and S.n_states > ADS_MAX_STATES:
        fmts.remove("ads")
        notes.append(
            f"{S.name}.ads not written: {S.n_states:,} states is above TCT's limit of "
            f"{ADS_MAX_STATES:,} states, so TCT could not read it (ask with "
            "--formats yaml,gen,ads)"
        )
    if "svg" in fmts and not svg_ok:
        fmts.remove("svg")
        notes.append(
            f"{S.name}.svg not written: Graphviz's 'dot' program was not found "
            "(install graphviz to draw)"
        )
    return fmts, notes


def output_files(
    res: SynthesisResult,
    source: str = "",
    *,
    formats: Iterable[str] | None = None,
    draw_limit: int | None = None,
    svg: bool = False,
    svg_ok: bool = True,
    localization: list[Localization] | None = None,
    svg_budget: float | None = None,
    progress: Callable[[str], None] | None = None,
    warnings: list[str] | None = None,
) -> dict[str, Content]:
    """Every file ``hshc synth`` writes for a result, as ``{relative path: content}``.

    Parameters
    ----------
    res : SynthesisResult
    source : str
        The input, for the report's header.
    formats : iterable of str, optional
        Supervisor formats among :data:`FORMATS`.  By default :data:`DEFAULT_FORMATS`,
        with drawings only for supervisors of at most ``draw_limit`` states, ``.ads``
        only up to TCT's limit of :data:`ADS_MAX_STATES` states, and only ``.gen``
        above :data:`ONE_FILE_TRANSITIONS` transitions; formats asked for explicitly are
        written whatever the size.
    draw_limit : int, optional
        See ``formats``; :data:`DRAW_MAX_STATES` by default.
    svg : bool
        With the default formats, also SVG drawings (of supervisors small enough).
    svg_ok : bool
        Whether Graphviz can render SVG; if not, SVG files are skipped with a note.
    localization : list of Localization, optional
        Local controllers (``hshc synth --localize``), written as
        ``local/<supervisor>__<robot>.*`` in the same formats, with a report section
        and the ``localization`` key of ``synthesis.json``.
    svg_budget : float, optional
        Render the SVG drawings here, each layout within this many seconds: ``dot``,
        then (or, above :data:`hshc.export.dot.FAST_LAYOUT_EDGES` edges, only) the
        faster ``sfdp``; a drawing over budget with both is not written, and the
        report and ``warnings`` say so.  By default SVG content is rendered, without
        a time limit, when the file is written.
    progress : callable, optional
        Told ``drawing i/n: FILE (N states, M transitions)`` as each drawing starts.
    warnings : list, optional
        Receives a line for every drawing skipped.

    Notes
    -----
    Reduced supervisors (``S_X_RED``) are written as ``S_X.reduced.*``; control data
    longer than :data:`CONTROL_ROWS_IN_REPORT` rows goes to ``S_XDAT.txt`` and the
    report summarizes it.  The report's ``## Files`` section says what was skipped.
    """
    asked = None if formats is None else set(formats)
    if draw_limit is None:
        draw_limit = DRAW_MAX_STATES
    unknown = sorted((asked or set()) - set(FORMATS))
    if unknown:
        raise ValueError(f"unknown format {unknown[0]!r}; expected some of {', '.join(FORMATS)}")
    files: dict[str, Content] = {}
    notes: list[str] = []
    for S, found, reduced in _supervisors(res):
        data: ControlData | None = found
        note = _note(res, S)
        fmts, skipped = _plan(S, asked, draw_limit, svg, svg_ok)
        notes += skipped
        r = (
            None
            if res.mode == "monolithic"
            else next((r for r in res.specs if r.supervisor is S), None)
        )
        if r is not None and r.on_quotient:
            note = (
                f"{r.s_name} for {r.name} ({r.used}) on the symmetry quotient: events "
                "are group.event@local_state; not loadable as a team supervisor"
            )
            sub = supervisor_files(S.renamed(r.s_name), disabled=data, note=note, formats=fmts)
            files.update({f"orbits/{k}": v for k, v in sub.items()})
            notes.append(f"orbits/{r.s_name}.*: {r.s_name}, computed on the symmetry quotient")
            continue
        if r is not None and r.method != EXPLICIT:
            data = None  # its control data is over quotient labels, not the team's events
        files.update(supervisor_files(S, disabled=data, note=note, formats=fmts))
        if reduced is not None:
            rf, rskip = _plan(reduced, asked, draw_limit, svg, svg_ok)
            notes += rskip
            files.update(
                supervisor_files(
                    reduced,
                    note=f"reduced supervisor of {S.name}: same closed loop",
                    stem=f"{S.name}.reduced",
                    formats=rf,
                )
            )
        if data is not None and _n_rows(data) > CONTROL_ROWS_IN_REPORT:
            files[f"{S.name}DAT.txt"] = _stream(partial(_dat_file, S, data))
            notes.append(
                f"{S.name}DAT.txt: the control data of {S.name} "
                f"({_n_rows(data):,} states), summarized above"
            )
    for loc in localization or []:
        for c in loc.controllers:
            A = c.automaton
            lf, lskip = _plan(A, asked, draw_limit, svg, svg_ok)
            notes += lskip
            note = (
                f"local controller of {loc.supervisor} for {c.agent} (Cai & Wonham "
                f"localization); controls {', '.join(c.controls) or 'nothing'}; must hear "
                f"{', '.join(c.must_hear) or 'nothing'}"
            )
            sub = supervisor_files(
                A, note=note, stem=local_stem(loc.supervisor, c.agent), formats=lf
            )
            files.update({f"local/{k}": v for k, v in sub.items()})
    if svg_budget is not None:
        notes += _draw_all(
            files,
            svg_budget,
            progress or (lambda _m: None),
            [] if warnings is None else warnings,
        )
    files["report.txt"] = report_text(res, source, notes, localization)
    files["synthesis.json"] = dumps(synthesis_json(res, localization))
    return files


def _note(res: SynthesisResult, S: Automaton) -> str:
    if res.mode == "monolithic":
        return "monolithic supervisor"
    r = next(r for r in res.specs if r.supervisor is S)
    return f"{r.s_name} for {r.name} ({r.used})"


def _dat_file(S: Automaton, data: ControlData) -> Iterator[bytes | memoryview]:
    yield (
        f"# {S.name}DAT: control data of {S.name} (state : disabled controllable events)\n"
    ).encode()
    yield from _control_rows(data)


def verdicts(plant: list[Automaton], A: Automaton) -> tuple[bool, bool]:
    """(controllable w.r.t. plant, nonblocking in closed loop) of a result automaton.

    Parameters
    ----------
    plant : list[Automaton]
        The plant components.
    A : Automaton
        An automaton.
    """
    return is_controllable(plant, A), is_nonblocking(A)
