"""Reports of a synthesis run: TCT-style text, machine-readable JSON, the files to write.

All functions are pure and return text or plain data; sorting is explicit and nothing
depends on the clock, so identical input gives byte-identical output.
"""

from __future__ import annotations

import json
from typing import Any

from hshc import __version__
from hshc.des import Automaton, is_controllable, is_nonblocking
from hshc.export import to_dot, write_ads, write_gen
from hshc.export.yamlfmt import write_yaml

from .workflow import EXPLICIT, SpecResult, SynthesisResult

__all__ = ["report_text", "synthesis_json", "quick_json", "output_files"]


#: Control data of a quotient supervisor is listed up to this many states in report.txt.
CONTROL_LINES = 40


def _yn(b: bool | None) -> str:
    return "n/a" if b is None else ("yes" if b else "no")


def _control_lines(data: dict[str, frozenset[str]]) -> list[str]:
    rows = [(s, sorted(evs)) for s, evs in data.items() if evs]
    if not rows:
        return ["    (no controllable event is ever disabled)"]
    width = max(len(s) for s, _ in rows)
    return [f"    {s:<{width}} : {', '.join(evs)}" for s, evs in rows]


def _spec_section(r: SpecResult, mode: str) -> list[str]:
    pol = f" (policies {', '.join(r.policies)})" if r.policies else ""
    out = [f"== {r.name}{pol} ==",
           f"  local plant     : {_names(r.local_plant)}  "
           f"({r.local_size[0]} states, {r.local_size[1]} transitions)",
           f"  specification   : {r.spec.name}  ({r.spec.n_states} states, "
           f"{r.spec.n_transitions} transitions, {r.spec.n_events} events)",
           f"  method          : {r.method}",
           f"  controllable as given : {_yn(r.controllable_as_given)}"]
    if r.counterexample is not None:
        c = r.counterexample
        s = " ".join(c.string) if c.string else "ε (at the start)"
        out.append(f"    shortest witness: after  {s}  the plant can execute uncontrollable "
                   f"{c.event!r}, which {r.spec.name} forbids (state {c.state})")
    out.append(f"  nonblocking as given  : {_yn(r.nonblocking_as_given)}")
    if mode == "monolithic":
        return out + [""]
    if r.used == "direct":
        out.append(f"  used            : direct — {r.spec.name} is the supervisor {r.s_name} "
                   f"(its closed loop equals Supcon: {_yn(r.direct_matches_supcon)})")
    else:
        out.append(f"  used            : supcon — {r.s_name} = Supcon(local plant, "
                   f"{r.spec.name})")
    n, t = r.size
    out.append(f"  supervisor      : {r.s_name}  ({n} states, {t} transitions)")
    if r.on_quotient:
        q = r.supervisor
        out.append(f"    computed on the symmetry quotient: {q.n_states} orbit states, "
                   f"{q.n_transitions} transitions (files orbits/{r.s_name}.*; run it "
                   "with hshc.des.symmetry.SymmetricSupervisor)")
    if r.used == "supcon" and r.reduced is not None:
        out.append(f"  reduced         : {r.reduced.name}  ({r.reduced.n_states} states, "
                   f"{r.reduced.n_transitions} transitions; same closed loop)")
    where = " on the quotient (labels event@local state)" if r.method != EXPLICIT else ""
    out.append(f"  control data of {r.s_name}{where} (state : disabled controllable events):")
    rows = _control_lines(r.control_data)
    if r.on_quotient and len(rows) > CONTROL_LINES:
        more = len(rows) - CONTROL_LINES
        rows = rows[:CONTROL_LINES] + [f"    ... {more} more orbit states (all of them in "
                                       f"orbits/{r.s_name}.dot)"]
    out += rows
    out.append("")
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


def report_text(res: SynthesisResult, source: str = "") -> str:
    """The TCT-style ``report.txt`` of a synthesis run."""
    head = [f"# hshc {__version__} synthesis report: {res.system} ({res.mode})"]
    if source:
        head.append(f"# input: {source}")
    lines = head + ["", "## Log (TCT MAKEIT style: NAME = Op(args)  (states,transitions))", ""]
    lines += res.log
    lines += ["", "## Specifications and supervisors", ""]
    for r in res.specs:
        lines += _spec_section(r, res.mode)
    if res.checks:
        lines += _check_lines(res)
    lines += ["## Verdicts", ""]
    if res.mode == "modular":
        for r in res.specs:
            lines.append(f"  {r.s_name:<8} controllable yes, nonblocking "
                         f"{_yn(r.used == 'direct' or is_nonblocking(r.supervisor))}, "
                         f"{r.used}")
        lines.append(f"  nonconflicting (plant with all supervisors): {_yn(res.nonconflicting)}")
        if res.conflict_witness is not None:
            lines.append("    shortest witness (after it no marked state can be reached): "
                         + (" ".join(res.conflict_witness) or "ε"))
        lines.append(f"  modular = centralized (same closed and marked language): "
                     f"{_yn(res.modular_equals_centralized)}")
        if res.central_size is not None:
            lines.append(f"  centralized supervisor S: {res.central_size[0]} states, "
                         f"{res.central_size[1]} transitions")
    else:
        c = res.centralized
        lines.append(f"  {c.name}: {c.n_states} states, {c.n_transitions} transitions, "
                     f"controllable yes, nonblocking {_yn(res.nonconflicting)}")
    return "\n".join(lines).rstrip() + "\n"


def synthesis_json(res: SynthesisResult) -> dict[str, Any]:
    """The ``synthesis.json`` document (keys fixed by the paper-team issue)."""
    comps = [{"name": c.name, "states": c.n_states, "transitions": c.n_transitions,
              "events": c.n_events} for c in res.components]
    specs = []
    for r in res.specs:
        sup = r.supervisor if res.mode == "modular" else res.centralized
        specs.append({
            "name": r.name,
            "local_plant": list(r.local_plant),
            "controllable_as_given": r.controllable_as_given,
            "nonblocking_as_given": r.nonblocking_as_given,
            "used": r.used,
            "method": r.method,
            "supervisor": ({"name": r.s_name, "states": r.size[0], "transitions": r.size[1]}
                           if res.mode == "modular" else
                           {"name": sup.name, "states": sup.n_states,
                            "transitions": sup.n_transitions}),
        })
        if r.counterexample is not None:
            specs[-1]["witness"] = [*r.counterexample.string, r.counterexample.event]
    doc: dict[str, Any] = {
        "components": comps,
        "specs": specs,
        "nonconflicting": res.nonconflicting,
        "modular_equals_centralized": res.modular_equals_centralized,
    }
    if res.mode == "modular":
        doc["method"] = res.method
        if res.plant_size is not None:
            doc["plant"] = {"states": res.plant_size[0], "transitions": res.plant_size[1]}
        if res.conflict_witness is not None:
            doc["conflict_witness"] = list(res.conflict_witness)
        doc["checks"] = [c.as_json() for c in res.checks]
    return doc


def quick_json(plant: list[Automaton], results: list[tuple[Automaton, bool, bool]]) -> list:
    """``out.json`` of the quick form: name, states, transitions, controllable, nonblocking."""
    del plant
    return [{"name": a.name, "states": a.n_states, "transitions": a.n_transitions,
             "controllable": bool(c), "nonblocking": bool(nb)} for a, c, nb in results]


def dumps(doc: Any) -> str:
    """Deterministic JSON text."""
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def supervisor_files(
    S: Automaton, *, disabled: dict[str, frozenset[str]] | None = None, note: str = ""
) -> dict[str, str]:
    """``{file name: text}`` of one supervisor in all four formats."""
    return {
        f"{S.name}.yaml": write_yaml(S, description=note,
                                     header="written by hshc synth; re-loadable"),
        f"{S.name}.dot": to_dot(S, disabled={k: set(v) for k, v in (disabled or {}).items()}),
        f"{S.name}.gen": write_gen(S),
        f"{S.name}.ads": write_ads(S),
    }


def output_files(res: SynthesisResult, source: str = "") -> dict[str, str]:
    """Every file ``hshc synth`` writes for a system, as ``{relative path: text}``."""
    files = {"report.txt": report_text(res, source), "synthesis.json": dumps(synthesis_json(res))}
    if res.mode == "modular":
        for r in res.specs:
            if r.on_quotient:
                note = (f"{r.s_name} for {r.name} ({r.used}) on the symmetry quotient: events "
                        "are group.event@local_state; not loadable as a team supervisor")
                sub = supervisor_files(r.supervisor.renamed(r.s_name),
                                       disabled=r.control_data, note=note)
                files.update({f"orbits/{k}": v for k, v in sub.items()})
                continue
            disabled = r.control_data if r.method == EXPLICIT else None
            files.update(supervisor_files(r.supervisor, disabled=disabled,
                                          note=f"{r.s_name} for {r.name} ({r.used})"))
    else:
        files.update(supervisor_files(res.centralized, note="monolithic supervisor"))
    return files


def verdicts(plant: list[Automaton], A: Automaton) -> tuple[bool, bool]:
    """(controllable w.r.t. plant, nonblocking in closed loop) of a result automaton."""
    return is_controllable(plant, A), is_nonblocking(A)
