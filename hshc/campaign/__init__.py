"""Campaigns (``kind: campaign``): many seeded runs of scenarios on Dask distributed.

A campaign file lists scenarios and the axes swept (a full grid) or sampled: seeds, fault
sets, system-parameter values (e.g. ``n_ugv``).  Every run is materialized as its own
scenario file ``runs/<id>/scenario.yaml`` (the source scenario with the run's seed, faults
and parameters), so ``hshc simulate runs/<id>/scenario.yaml`` reproduces it byte for byte;
the run's outputs are written next to it by the same :func:`hshc.sim.outputs.files.write_outputs`.

Runs go to a Dask cluster: an embedded ``LocalCluster`` or a running scheduler.  A run
whose ``summary.json`` exists is complete and skipped (resume); a task whose worker dies
is retried by Dask (``retries``).  The results are one row per run in ``results.parquet``
and ``campaign.md`` with the aggregate table and plots.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import logging
import math
import os
import re
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from hshc.campaign.layouts import LayoutsDecl, draw_layout, route_check
from hshc.errors import HshcError
from hshc.model.errors import Collector, Diagnostic, ModelError, excerpt
from hshc.model.kinds import FileKind, read_kind_file, register
from hshc.model.parse import display_path
from hshc.model.system import inside, project_root
from hshc.ostune import DASK_WORKER_CONFIG, one_ray_thread
from hshc.sim.world.faults import FaultDecl

__all__ = [
    "CampaignError",
    "CampaignFile",
    "RunSpec",
    "load_campaign",
    "plan_runs",
    "run_key",
    "run_one",
    "inputs_digest",
    "write_record",
    "run_campaign",
    "check_scheduler",
    "campaign_schema",
    "ROW_COLUMNS",
]


#: The largest seed: seeds are stored in ``results.parquet`` as int64.
MAX_SEED = 2**63 - 1


class CampaignError(HshcError):
    """A campaign that cannot run: a bad ``--scheduler``, a scheduler that does not answer."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class FaultSet(_Strict):
    """One value of the fault axis: a named list of faults."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")] = Field(
        description="Its name in the results."
    )
    faults: list[FaultDecl] = Field(default_factory=list, description="The faults.")
    system: str | None = Field(
        None,
        description="System file for these runs (relative to "
        "the campaign), e.g. one with fault subplants.",
    )


class CommAxes(_Strict):
    """Radio axes: every run takes one value of each (the scenario's ``comm`` otherwise)."""

    packet_loss: list[Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)]] | None = Field(
        None,
        min_length=1,
        description="Values of comm.packet_loss (the probability that a link loses a "
        "tick's packet, and a message one delivery attempt).",
    )
    latency: list[Annotated[float, Field(ge=0, le=10, allow_inf_nan=False)]] | None = Field(
        None, min_length=1, description="Values of comm.latency, s."
    )


class SeedsDecl(_Strict):
    """Seeds ``start .. start + count - 1``."""

    start: int = Field(0, ge=0, le=MAX_SEED, description="First seed.")
    count: int = Field(description="Number of seeds.", ge=1, le=100_000)


Supervision = Literal["central", "local"]
Executive = Literal["priority", "random"]


def _central() -> list[Supervision]:
    return ["central"]


def _priority() -> list[Executive]:
    return ["priority"]


class CampaignFile(_Strict):
    """A ``kind: campaign`` file."""

    kind: Literal["campaign"] = Field(description="'campaign'.")
    name: Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$")] = Field(
        description="Campaign name."
    )
    description: str = Field("", description="What it checks.")
    scenarios: list[str] = Field(min_length=1, description="Scenario files, relative to this file.")
    seeds: SeedsDecl | list[Annotated[int, Field(ge=0, le=MAX_SEED)]] = Field(
        description="Seeds: a list, or {start, count}."
    )
    faults: list[FaultSet] = Field(
        default_factory=lambda: [FaultSet(name="none")],
        min_length=1,
        description="Fault axis (default: none).",
    )
    parameters: dict[str, list[int | float | bool]] = Field(
        default_factory=dict, description="System-parameter axes, e.g. {n_ugv: [2, 3]}."
    )
    layouts: LayoutsDecl | None = Field(
        None,
        description="Random-layout axis: this many seeded cube layouts per scenario, "
        "on and near each ground mission's route (they replace the scenario's cubes).",
    )
    supervision: list[Supervision] = Field(
        default_factory=_central,
        min_length=1,
        description="Supervision axis: central (the modular supervisors in one place) "
        "and/or local (each robot its local controllers, events as radio messages: "
        "hshc simulate --supervisors local).",
    )
    comm: CommAxes | None = Field(
        None, description="Radio axes (packet loss, latency), swept over every run."
    )
    executive: list[Executive] = Field(
        default_factory=_priority,
        min_length=1,
        description="Executive axis: priority (the event generators' choice) and/or random "
        "(a seeded uniform choice among the enabled events: hshc simulate --executive "
        "random, a stress test of the supervisors).",
    )
    sample: int | None = Field(
        None,
        ge=1,
        description="Draw this many runs from the grid "
        "(seeded by sample_seed) instead of running all of it.",
    )
    sample_seed: int = Field(0, ge=0, description="Seed of the sample.")
    max_time: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        None, description="Simulated-time limit of every run, s (default: the scenario's)."
    )
    retries: int = Field(2, ge=0, le=10, description="Retries of a run whose worker died.")


def campaign_schema() -> dict[str, Any]:
    """JSON Schema of campaign files."""
    return CampaignFile.model_json_schema()


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign."""

    run_id: str
    scenario: Path
    fault: FaultSet
    params: tuple[tuple[str, Any], ...]
    seed: int
    #: index of the random layout (None: the scenario's own cubes)
    layout: int | None = None
    #: ``central`` or ``local`` supervision
    supervision: str = "central"
    #: the run's ``comm`` values from the campaign's axes (``packet_loss``, ``latency``)
    comm: tuple[tuple[str, float], ...] = ()
    #: ``priority`` or ``random`` executive
    executive: str = "priority"


def load_campaign(path: str | Path) -> CampaignFile:
    """Read, validate and check a campaign file; every problem as ``path:line:column: message``.

    Checks what ``hshc campaign`` needs before it starts (so ``hshc validate`` says ok only
    to campaigns that run): the files exist, every scenario loads as a scenario, no seed,
    scenario or parameter value is listed twice (two runs would share a folder and a row),
    the seeds fit in 64 bits, and every run's materialized scenario (the scenario with
    the run's faults, system and parameters) loads.

    Parameters
    ----------
    path : str | Path
        The file.

    Raises
    ------
    ModelError
    """
    path = Path(path)
    out = Collector(display_path(path))
    f, doc = read_kind_file(path, "campaign", out)
    pos = doc.positions.value
    _check_files(f, path, pos, out)
    _check_twice(f, path, pos, out)
    out.raise_if_any()
    _check_sources(f, path, pos, out)
    out.raise_if_any()
    _check_materialized(f, path, pos, out)
    out.raise_if_any()
    return f


def _check_files(f: CampaignFile, path: Path, pos, out: Collector) -> None:
    """The scenarios and systems named lie inside the project (the campaign's, or the one
    hshc runs in), exist and are regular files (not this campaign).  A file outside the
    project is refused before it is read: its content is never echoed."""
    me = path.resolve()
    roots = [project_root(path), project_root(Path.cwd() / "campaign.yaml")]
    where = (
        f"the project folder {display_path(roots[0])}; it must be inside it or inside the "
        "project hshc runs in (a folder holding .git, pyproject.toml or .hshc-project marks "
        "the top of a project)"
    )
    for i, s in enumerate(f.scenarios):
        p = path.parent / s
        if not any(inside(p, r) for r in roots):
            out.add(pos(("scenarios", i)), f"scenario {excerpt(s)} leaves {where}")
        elif not p.is_file():
            out.add(pos(("scenarios", i)), f"scenario {s!r} not found")
        elif p.resolve() == me:
            out.add(pos(("scenarios", i)), f"scenario {s!r} is this campaign file")
    for i, fs in enumerate(f.faults):
        if fs.system is None:
            continue
        p = path.parent / fs.system
        if not any(inside(p, r) for r in roots):
            out.add(
                pos(("faults", i, "system")), f"system file {excerpt(fs.system)} leaves {where}"
            )
        elif not p.is_file():
            out.add(pos(("faults", i, "system")), f"system file {fs.system!r} not found")


def _check_twice(f: CampaignFile, path: Path, pos, out: Collector) -> None:
    """No fault set, scenario, seed or parameter value is listed twice."""
    names = [fs.name for fs in f.faults]
    for i, n in enumerate(names):
        if names.index(n) != i:
            out.add(pos(("faults", i, "name")), f"fault set {n!r} is used twice")
    seen: dict[Path, str] = {}
    for i, s in enumerate(f.scenarios):
        p = (path.parent / s).resolve()
        if p in seen:
            out.add(
                pos(("scenarios", i)),
                f"scenario {s!r} is listed twice (also as {seen[p]!r}): its runs would "
                "share folders and rows",
            )
        seen.setdefault(p, s)
    if isinstance(f.seeds, SeedsDecl):
        if f.seeds.start + f.seeds.count - 1 > MAX_SEED:
            out.add(pos(("seeds", "count")), f"the last seed is beyond {MAX_SEED} (64 bits)")
    else:
        for i, v in enumerate(f.seeds):
            if f.seeds.index(v) != i:
                out.add(pos(("seeds", i)), f"seed {v} is listed twice")
    for k, vals in f.parameters.items():
        for i, x in enumerate(vals):
            if any(x == w for w in vals[:i]):
                out.add(pos(("parameters", k, i)), f"parameter {k} value {x!r} is listed twice")
    for i, sup in enumerate(f.supervision):
        if sup in f.supervision[:i]:
            out.add(pos(("supervision", i)), f"supervision {sup!r} is listed twice")
    for i, ex in enumerate(f.executive):
        if ex in f.executive[:i]:
            out.add(pos(("executive", i)), f"executive {ex!r} is listed twice")
    for k in ("packet_loss", "latency"):
        vals = getattr(f.comm, k, None) or []
        for i, x in enumerate(vals):
            if x in vals[:i]:
                out.add(pos(("comm", k, i)), f"comm.{k} value {x!r} is listed twice")


def _check_sources(f: CampaignFile, path: Path, pos, out: Collector) -> None:
    """Every scenario named loads as a scenario (not a model, a campaign, /etc/passwd)."""
    from hshc.sim.scenario import load_scenario

    for i, s in enumerate(f.scenarios):
        try:
            load_scenario(path.parent / s)
        except ModelError as e:
            out.add(pos(("scenarios", i)), f"scenario {s!r} does not load: see below")
            out.diagnostics.extend(e.diagnostics)
        except HshcError as e:
            out.add(pos(("scenarios", i)), f"scenario {s!r} does not load: {e}")


def _check_materialized(f: CampaignFile, path: Path, pos, out: Collector) -> None:
    """Every (scenario, fault set, parameters) of the grid materializes into a scenario
    that loads: what ``hshc campaign`` checks before any run, in a temporary folder."""
    import tempfile

    from hshc.sim.scenario import load_scenario

    firsts: dict[tuple, RunSpec] = {}
    for spec in plan_runs(f, path.parent, sample=False):
        firsts.setdefault((spec.scenario, spec.fault.name, spec.params), spec)
    with tempfile.TemporaryDirectory(prefix="hshc-campaign-check-") as tmp:
        for n, spec in enumerate(firsts.values()):
            where = pos(("faults", f.faults.index(spec.fault)))
            shown = f"runs/{spec.run_id}/scenario.yaml"
            try:
                scn_file = materialize(spec, f, path.parent, Path(tmp) / str(n))
                load_scenario(scn_file, project=project_root(spec.scenario))
            except ModelError as e:
                out.add(where, f"run {spec.run_id} does not load: see below")
                out.diagnostics.extend(
                    Diagnostic(shown, d.line, d.column, d.message)
                    if d.path.endswith(f"{n}/scenario.yaml")
                    else d
                    for d in e.diagnostics
                )
            except (HshcError, KeyError, TypeError, ValueError) as e:
                out.add(where, f"run {spec.run_id} does not load: {type(e).__name__}: {e}")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_\-=.]+", "_", text)


def run_key(
    scenario: str,
    fault: str,
    params: tuple[tuple[str, Any], ...],
    seed: int,
    layout: int | None = None,
    supervision: str = "central",
    comm: tuple[tuple[str, float], ...] = (),
    executive: str = "priority",
) -> str:
    """What a run is, as text: its scenario (relative to the campaign's folder), fault
    set, parameter values (typed: ``1``, ``1.0`` and ``true`` differ) and seed.

    Parameters
    ----------
    scenario : str
    fault : str
    params : tuple of (name, value)
    seed : int
    layout : int, optional
        Index of the run's random layout (left out of the key when None, so runs of
        campaigns without layouts keep their ids).
    supervision : str
        ``central`` or ``local``.
    comm : tuple of (name, value)
        The run's radio values from the campaign's ``comm`` axes.
    executive : str
        ``priority`` or ``random``.  These three are left out of the key when at their
        defaults, for the same reason.

    Examples
    --------
    >>> run_key("../scenarios/case1.yaml", "none", (("n_ugv", 2),), 3)
    '["../scenarios/case1.yaml", "none", [["n_ugv", 2]], 3]'
    """
    key: list[Any] = [scenario, fault, [list(p) for p in params], seed]
    if layout is not None:
        key.append(layout)
    if supervision != "central" or comm:
        key.append({"supervision": supervision, "comm": [list(c) for c in comm]})
    if executive != "priority":
        key.append({"executive": executive})
    return json.dumps(key)


def plan_runs(f: CampaignFile, base: Path, sample: bool = True) -> list[RunSpec]:
    """The campaign's runs in a fixed order (the grid, or its seeded sample).

    A run's id is readable (scenario stem, fault set, parameters, seed) and ends with
    the first 8 hex digits of the SHA-1 of its :func:`run_key`: two runs never share a
    folder or a row (not two files named ``case1.yaml`` in two folders, not names whose
    parts join to the same text), and a run keeps its id across resumes.

    Parameters
    ----------
    f : CampaignFile
    base : Path
        The campaign file's folder.
    sample : bool
        Draw the campaign's ``sample`` (default); False: the whole grid.
    """
    seeds = (
        list(range(f.seeds.start, f.seeds.start + f.seeds.count))
        if isinstance(f.seeds, SeedsDecl)
        else list(f.seeds)
    )
    axes = sorted(f.parameters.items())
    grids = [
        tuple(zip([k for k, _ in axes], vals, strict=True))
        for vals in itertools.product(*[v for _, v in axes])
    ] or [()]
    runs = []
    top = base.resolve()
    layouts: list[int | None] = list(range(f.layouts.count)) if f.layouts else [None]
    for scn, fs, params, lay, sup, comm, ex, seed in itertools.product(
        f.scenarios, f.faults, grids, layouts, f.supervision, _comm_grid(f), f.executive, seeds
    ):
        resolved = (base / scn).resolve()
        rel = Path(os.path.relpath(resolved, top)).as_posix()
        key = run_key(rel, fs.name, params, seed, lay, sup, comm, ex)
        ptxt = ",".join(f"{k}={v}" for k, v in params)
        ltxt = "" if lay is None else f"l{lay}"
        stxt = "" if sup == "central" and len(f.supervision) == 1 else sup
        ctxt = ",".join(f"{_SHORT[k]}{v:g}" for k, v in comm)
        etxt = "" if ex == "priority" and len(f.executive) == 1 else ex
        parts = (Path(scn).stem, fs.name, ptxt, ltxt, stxt, ctxt, etxt, f"s{seed}")
        readable = _slug("-".join(x for x in parts if x))
        rid = f"{readable[:80]}-{hashlib.sha1(key.encode()).hexdigest()[:8]}"
        runs.append(RunSpec(rid, resolved, fs, params, seed, lay, sup, comm, ex))
    if len({r.run_id for r in runs}) != len(runs):  # only if SHA-1 collides in 32 bits
        raise CampaignError(f"campaign {f.name}: two runs have the same id")
    if sample and f.sample is not None and f.sample < len(runs):
        import numpy as np

        pick = np.random.default_rng(f.sample_seed).choice(len(runs), f.sample, replace=False)
        runs = [runs[i] for i in sorted(int(i) for i in pick)]
    return runs


#: Short names of the radio axes in run ids.
_SHORT = {"packet_loss": "loss", "latency": "lat"}


def _comm_grid(f: CampaignFile) -> list[tuple[tuple[str, float], ...]]:
    """Every combination of the campaign's radio axes (one empty one without them)."""
    if f.comm is None:
        return [()]
    axes: list[tuple[str, list[float]]] = [
        (k, v)
        for k, v in (("packet_loss", f.comm.packet_loss), ("latency", f.comm.latency))
        if v is not None
    ]
    return [
        tuple(zip([k for k, _ in axes], vals, strict=True))
        for vals in itertools.product(*[v for _, v in axes])
    ] or [()]


def materialize(spec: RunSpec, f: CampaignFile, base: Path, folder: Path) -> Path:
    """Write the run's own scenario file (``folder/scenario.yaml``) and return it.

    Parameters
    ----------
    spec : RunSpec
        The specification.
    f : CampaignFile
    base : Path
    folder : Path
        The folder.
    """
    import yaml

    data = yaml.safe_load(spec.scenario.read_text())
    system = (
        (base / spec.fault.system) if spec.fault.system else (spec.scenario.parent / data["system"])
    )
    data["system"] = str(system.resolve())
    data["seed"] = spec.seed
    if spec.params:
        data["parameters"] = {**data.get("parameters", {}), **dict(spec.params)}
        n = dict(spec.params).get("n_ugv")
        if n is not None:
            data["ugvs"] = _ugvs(data["ugvs"], int(n), data["world"]["bounds"])
    if spec.fault.faults:
        data["faults"] = [fd.model_dump(exclude_defaults=True) for fd in spec.fault.faults]
    if spec.comm:
        data["comm"] = {**data.get("comm", {}), **dict(spec.comm)}
    if f.max_time is not None:
        data.setdefault("mission", {})["max_time"] = f.max_time
    lay = ""
    if spec.layout is not None and f.layouts is not None:
        data["world"] = {**data["world"], "cubes": _layout(spec, f.layouts)}
        lay = f", random layout {spec.layout}"
    opts = [
        *(["--supervisors local"] if spec.supervision != "central" else []),
        *(["--executive random"] if spec.executive != "priority" else []),
    ]
    how = f"\n# reproduce: hshc simulate scenario.yaml {' '.join(opts)}" if opts else ""
    text = (
        f"# run {spec.run_id} of a campaign: {spec.scenario.name}, faults "
        f"{spec.fault.name}{lay}, seed {spec.seed}{how}\n" + yaml.safe_dump(data, sort_keys=True)
    )
    from hshc.fsio import write_atomic

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "scenario.yaml"
    if not path.is_file() or path.read_text() != text:
        write_atomic(path, text.encode())
    return path


#: Source scenarios loaded to draw layouts, by path (a campaign draws many from each).
_LAYOUT_SOURCES: dict[Path, Any] = {}


def _layout(spec: RunSpec, d: LayoutsDecl) -> list[dict]:
    """The cubes of the run's layout, drawn around its source scenario's team and routes."""
    from hshc.sim.scenario import load_scenario

    if spec.scenario not in _LAYOUT_SOURCES:
        _LAYOUT_SOURCES[spec.scenario] = load_scenario(
            spec.scenario, project=project_root(spec.scenario)
        )
    assert spec.layout is not None
    return draw_layout(_LAYOUT_SOURCES[spec.scenario], d, spec.layout, spec.scenario.stem)


def _ugvs(given: list[dict], n: int, bounds: list[float]) -> list[dict]:
    """Start poses for ``n`` UGVs: the given ones, then more 1.2 m behind the last one (or
    beside it, left then right, where behind leaves the field)."""
    out = [dict(u) for u in given[:n]]
    while len(out) < n:
        x, y, yaw = out[-1]["start"]
        c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        for dx, dy in ((-1.2 * c, -1.2 * s), (-1.2 * s, 1.2 * c), (1.2 * s, -1.2 * c)):
            q = [round(x + dx, 6), round(y + dy, 6)]
            if bounds[0] <= q[0] <= bounds[2] and bounds[1] <= q[1] <= bounds[3]:
                break
        out.append({"instance": f"ugv{len(out) + 1}", "start": [*q, yaw]})
    return out


#: Columns of results.parquet, in order.
ROW_COLUMNS = (
    "run_id",
    "scenario",
    "fault",
    "parameters",
    "seed",
    "mission_complete",
    "end_reason",
    "mission_time_s",
    "sim_time_s",
    "wall_time_s",
    "spec_violations",
    "monitor_violations",
    "invariant_violations",
    "collisions",
    "min_clearance_m",
    "min_robot_distance_m",
    "fault_events",
    "explanation",
    "unexplained",
    "layout",
    "supervision",
    "packet_loss",
    "latency_s",
    "messages",
    "messages_lost",
    "stale_decisions",
    "stale_disabled_if_told",
    "executive",
)

#: ``end_reason`` of a run not simulated: its random layout leaves no route to a target.
NO_ROUTE = "no_route"

#: A fault explains a collision, violation or stall that starts within this long (s)
#: after the fault ends (the team recovering from it: catching up, re-forming).
RECOVERY_S = 20.0


def explain(s: dict) -> tuple[str, int]:
    """Each collision, invariant violation and incomplete mission of a run's summary, with
    the fault windows that explain it (active, or ended at most RECOVERY_S before; on a
    robot involved when there is one), and how many have none.  An event with no such
    window is put to the last earlier fault of a robot involved, with the delay ("56 s
    after"), to be read in the run's trace; an event before any fault is unexplained.

    Parameters
    ----------
    s : dict
        The run's ``summary.json``.

    Examples
    --------
    >>> explain({"faults": [{"kind": "motor_stuck", "robot": "ugv1", "start_s": 90.0,
    ...                      "end_s": 95.0}], "collision_log": [{"time": 96.0,
    ...          "bodies": ["ugv1", "ugv2"]}], "mission_complete": True})
    ('collision ugv1/ugv2 at 96 s: motor_stuck ugv1 90-95 s', 0)
    """
    faults = s.get("faults", [])
    items = [
        (f"collision {'/'.join(c['bodies'])}", c["time"], set(c["bodies"]))
        for c in s.get("collision_log", [])
    ]
    items += [
        (f"invariant {v['robot']} {v['mode']}", v["time"], {v["robot"]})
        for v in s.get("invariant_violation_log", [])
    ]
    if not s.get("mission_complete", True):
        from hshc.sim.result import unfinished_text

        who = {u["robot"] for u in s.get("unfinished", [])}
        items.append((unfinished_text(s), s.get("sim_time_s", 0.0), who))
    parts: list[list] = []  # [what, first t, last t, count, why]
    unexplained = 0
    for what, t, who in items:
        near = [
            f
            for f in faults
            if f["start_s"] <= t and (f["end_s"] is None or t <= f["end_s"] + RECOVERY_S)
        ]
        mine = [f for f in near if f["robot"] in who] or near
        late = ""
        if not mine:  # the last earlier fault (of a robot involved, if any)
            before = [f for f in faults if f["start_s"] <= t]
            mine = ([f for f in before if f["robot"] in who] or before)[-1:]
            late = "".join(f" ({t - f['end_s']:.0f} s after)" for f in mine)
        why = (
            ", ".join(
                f"{f['kind']} {f['robot']} {f['start_s']:g}-"
                f"{'end' if f['end_s'] is None else format(f['end_s'], 'g')} s"
                for f in mine[-2:]
            )
            or "UNEXPLAINED"
        )
        unexplained += not mine
        if parts and parts[-1][0] == what and parts[-1][4].split(" (")[0] == why:
            parts[-1][2] = t  # the same event again, explained the same way: one item
            parts[-1][3] += 1
        else:
            parts.append([what, t, t, 1, why + late])
    return "; ".join(
        f"{w} at {a:g} s: {y}" if n == 1 else f"{n} x {w} at {a:g}-{b:g} s: {y}"
        for w, a, b, n, y in parts
    ), unexplained


def _row(
    spec_id: str,
    scenario: str,
    fault: str,
    params: str,
    s: dict,
    layout: int = -1,
    radio: tuple[str, float | None, float | None] = ("central", None, None),
) -> dict:
    dist = s.get("distributed") or {}
    total = dist.get("messages_total") or {}
    stale = dist.get("stale_decisions") or {}
    unsafe = dist.get("stale_decisions_disabled_if_told") or {}
    return {
        "layout": layout,
        "supervision": radio[0],
        "packet_loss": radio[1],
        "latency_s": radio[2],
        "messages": int(total.get("sent", 0)),
        "messages_lost": int(total.get("lost", 0)),
        "stale_decisions": int(sum(stale.values())),
        "stale_disabled_if_told": int(sum(unsafe.values())),
        "run_id": spec_id,
        "scenario": scenario,
        "fault": fault,
        "parameters": params,
        "seed": int(s["seed"]),
        "mission_complete": bool(s["mission_complete"]),
        "end_reason": s.get("end_reason", ""),
        "mission_time_s": s["mission_time_s"],
        "sim_time_s": float(s["sim_time_s"]),
        "wall_time_s": float(s["wall_time_s"]),
        "spec_violations": int(s["spec_violations"]),
        "monitor_violations": int(s["monitor_violations"]),
        "invariant_violations": int(s["invariant_violations"]),
        "collisions": int(s["collisions"]),
        "min_clearance_m": s["min_robot_obstacle_distance_m"],
        "min_robot_distance_m": s["min_robot_robot_distance_m"],
        "fault_events": int(s.get("fault_events", 0)),
        **dict(zip(("explanation", "unexplained"), explain(s), strict=True)),
    }


#: Supervisors synthesized in this process, by system (its files' bytes and parameters):
#: the runs of a campaign share a handful of systems, and synthesis is deterministic.
_SUPERVISORS: dict[str, list] = {}


def _supervisors(scn) -> list:
    """The scenario's supervisors, synthesized once per system and process."""
    from hshc.sim.runner import synthesize_supervisors

    h = hashlib.sha1(json.dumps(sorted(scn.file.parameters.items()), default=str).encode())
    for src in scn.system.sources:
        h.update(str(src).encode() + b"\0" + Path(src).read_bytes())
    key = h.hexdigest()
    if key not in _SUPERVISORS:
        _SUPERVISORS[key] = synthesize_supervisors(scn)
    return _SUPERVISORS[key]


#: The file in a run's folder that says what the run was made from and what it wrote:
#: ``{"inputs": SHA-256 of its inputs, "outputs": {name: SHA-256}}``.  Written after the
#: outputs; a run without it (or whose inputs or outputs differ from it) is run again.
RECORD = "campaign-run.json"

#: The outputs of a run a resume checks (what the row is read from, and the trace).
RUN_OUTPUTS = ("summary.json", "trace.csv", "telemetry.csv")


def inputs_digest(scenario_file: str | Path, sources: Iterable[str | Path]) -> str:
    """SHA-256 of a run's inputs: its materialized scenario and the system files it loads.

    Parameters
    ----------
    scenario_file : str | Path
        The run's ``scenario.yaml``.
    sources : iterable of path
        The files of its system (``Scenario.system.sources``).
    """
    h = hashlib.sha256(Path(scenario_file).read_bytes())
    for src in sources:
        data = Path(src).read_bytes()
        h.update(b"\0%d\0" % len(data) + data)
    return h.hexdigest()


def write_record(folder: str | Path, digest: str) -> None:
    """Record a completed run: its inputs' digest and the SHA-256 of its outputs.

    Parameters
    ----------
    folder : str | Path
        The run's folder.
    digest : str
        :func:`inputs_digest` of its inputs.
    """
    from hshc.fsio import write_atomic

    folder = Path(folder)
    outs = {n: hashlib.sha256((folder / n).read_bytes()).hexdigest() for n in RUN_OUTPUTS}
    rec = {"inputs": digest, "outputs": outs}
    write_atomic(folder / RECORD, (json.dumps(rec, indent=1, sort_keys=True) + "\n").encode())


def run_one(scenario_file: str, out: str, meta: tuple, project: str | None = None) -> dict:
    """Simulate one materialized run into ``out`` (what ``hshc simulate --no-plots``
    writes), record it (:data:`RECORD`) and return its row.  Runs in a Dask worker.

    An error of the run (a scenario that no longer loads, a model error) is returned as
    ``{"error": message}``, not raised: it would fail again, and Dask retries only what
    raises.  A run whose worker dies is what Dask retries.

    Parameters
    ----------
    scenario_file : str
        The run's materialized scenario.
    out : str
        Its output folder.
    meta : tuple
        Run id, scenario, fault set and parameters, for the row; then, optionally, the
        layout index (-1: none), the supervision (``central`` or ``local``: distributed
        execution of the localized supervisors), the radio's packet loss and latency,
        and the executive (``priority`` or ``random``).
    project : str, optional
        The project of the scenario the campaign named (its system may lie there).
    """
    try:
        from hshc.sim.outputs.files import write_outputs
        from hshc.sim.runner import simulate
        from hshc.sim.scenario import load_scenario

        one_ray_thread()  # the workers share the cores (the same scans)
        (Path(out) / RECORD).unlink(missing_ok=True)
        scn = load_scenario(scenario_file, project=project)
        digest = inputs_digest(scenario_file, scn.system.sources)
        ex = str(meta[8]) if len(meta) > 8 else "priority"
        if len(meta) > 5 and meta[5] == "local":
            res = simulate(scn, distributed=True, executive=ex)
        else:
            res = simulate(scn, supervisors=_supervisors(scn), executive=ex)
        write_outputs(res, out, plots=False, inputs=[Path(scenario_file), *scn.system.sources])
        write_record(out, digest)
        return _meta_row(meta, res.summary)
    except Exception as e:  # noqa: BLE001 -- deterministic: reported once, not retried
        return {"error": f"{type(e).__name__}: {e}"}


def _meta_row(meta: tuple, s: dict) -> dict:
    """The row of a run from its meta (id, scenario, faults, parameters[, layout]) and
    its summary."""
    lay = int(meta[4]) if len(meta) > 4 else -1
    radio = (str(meta[5]), meta[6], meta[7]) if len(meta) > 7 else ("central", None, None)
    row = _row(str(meta[0]), str(meta[1]), str(meta[2]), str(meta[3]), s, lay, radio)
    row["executive"] = str(meta[8]) if len(meta) > 8 else "priority"
    return row


def _no_route_row(meta: tuple, seed: int, why: str) -> dict:
    """The row of a run not simulated: its layout leaves a target unreachable."""
    s = {
        "seed": seed,
        "mission_complete": False,
        "end_reason": NO_ROUTE,
        "mission_time_s": None,
        "sim_time_s": 0.0,
        "wall_time_s": 0.0,
        "spec_violations": 0,
        "monitor_violations": 0,
        "invariant_violations": 0,
        "collisions": 0,
        "min_robot_obstacle_distance_m": None,
        "min_robot_robot_distance_m": None,
    }
    row = _meta_row(meta, s)
    row["explanation"], row["unexplained"] = why, 0
    return row


def _done_row(folder: Path, meta: tuple, digest: str) -> tuple[dict | None, str]:
    """The row of a completed run, or None and why it is to be run (again): no record
    (never run, interrupted, an older hshc), other inputs, outputs missing, truncated or
    changed, a malformed ``summary.json``.  The reason is empty for a run never started."""
    try:
        rec = json.loads((folder / RECORD).read_text())
        if not isinstance(rec, dict) or not isinstance(rec.get("outputs"), dict):
            raise ValueError("not a record")
    except FileNotFoundError:
        started = any((folder / n).exists() for n in RUN_OUTPUTS)
        return None, "its outputs have no record of their inputs" if started else ""
    except (OSError, ValueError) as e:
        return None, f"its {RECORD} is unreadable ({e})"
    if rec.get("inputs") != digest:
        return None, "its inputs changed (scenario, system, faults or parameters)"
    for name in RUN_OUTPUTS:
        try:
            got = hashlib.sha256((folder / name).read_bytes()).hexdigest()
        except OSError:
            return None, f"its {name} is missing"
        if got != rec["outputs"].get(name):
            return None, f"its {name} is truncated or changed"
    try:
        s = json.loads((folder / "summary.json").read_text())
        return _meta_row(meta, s), ""
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        return None, f"its summary.json is malformed ({type(e).__name__}: {e})"


def run_campaign(
    path: str | Path,
    out: str | Path,
    scheduler: str | None = None,
    workers: int = 2,
    log: Callable[[str], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict]:
    """Run (or resume) a campaign and write its results; return the rows by run id.

    Parameters
    ----------
    path : path
        The campaign file.
    out : path
        Output folder: ``runs/<id>/``, ``results.parquet``, ``campaign.md``, plots and
        ``campaign.log``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: an embedded
        ``LocalCluster`` with ``workers`` single-threaded worker processes.
    workers : int
        Worker processes of the embedded cluster.
    log : callable, optional
        Also receives every line written to ``campaign.log``.
    progress : callable, optional
        Called with (runs done, runs in all) as runs finish.
    """
    path, out = Path(path), Path(out)
    f = load_campaign(path)
    runs = plan_runs(f, path.parent)
    out.mkdir(parents=True, exist_ok=True)
    logf = (out / "campaign.log").open("a")

    def say(msg: str) -> None:
        line = f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {msg}"
        logf.write(line + "\n")
        logf.flush()
        if log is not None:
            log(msg)

    rows: dict[str, dict] = {}
    todo: list[tuple] = []
    if scheduler is not None:
        check_scheduler(scheduler)
    # the cluster starts (worker processes spawn and import) while the runs are written
    cluster = (
        _Cluster(scheduler, workers)
        if any(not (out / "runs" / s.run_id / RECORD).is_file() for s in runs)
        else None
    )
    try:
        _prepare(runs, f, path, out, rows, todo, say)
        say(
            f"campaign {f.name}: {len(runs)} runs, {len(rows)} already complete, "
            f"{len(todo)} to run on {scheduler or f'a LocalCluster of {workers} workers'}"
        )
        if todo:
            cluster = cluster or _Cluster(scheduler, workers)
            _dask_runs(todo, rows, cluster.client(), f.retries, say, progress, len(runs))
    except KeyboardInterrupt:
        # the workers are stopped mid-run: Dask's warnings about killing them say nothing
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        if cluster is not None:
            cluster.quiet()
        say(f"interrupted: {len(rows)} of {len(runs)} runs complete are kept (resume: run again)")
        _finish(cluster, logf, rows, runs, out, f)
        raise
    except BaseException:
        if cluster is not None:
            cluster.close()
        logf.close()
        raise
    return _finish(cluster, logf, rows, runs, out, f)


def _finish(cluster, logf, rows: dict, runs: list, out: Path, f: CampaignFile) -> list[dict]:
    """Close the cluster and the log; write the results of the completed runs."""
    if cluster is not None:
        cluster.close()
    logf.close()
    ordered = [rows[s.run_id] for s in runs if s.run_id in rows]
    write_results(ordered, out, f)
    return ordered


def check_scheduler(address: str, timeout: float = 5.0) -> None:
    """Fail at once, naming the address, unless a scheduler may be listening there.

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` (or ``tls://``, or ``HOST:PORT``).
    timeout : float
        Seconds to wait for the TCP connection.

    Raises
    ------
    CampaignError
        Not such an address, or nothing accepts connections there.
    """
    import socket

    m = re.fullmatch(r"(?:(tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+):(\d{1,5})/?", address)
    if m is None or not 0 < int(m[3]) < 65536:
        raise CampaignError(
            f"--scheduler {address}: not a scheduler address (expected tcp://HOST:PORT)"
        )
    host, port = m[2].strip("[]"), int(m[3])
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as e:
        raise CampaignError(
            f"--scheduler {address}: cannot connect to {host}:{port} ({e.strerror or e})"
        ) from None


def _prepare(runs, f, path: Path, out: Path, rows: dict, todo: list, say) -> None:
    """Materialize every run's scenario; read the rows of completed runs whose record
    matches their inputs and outputs, list the rest (saying why one is run again)."""
    from hshc.sim.scenario import load_scenario

    sources: dict[tuple, tuple[list, float, float]] = {}
    routes: dict[tuple, str | None] = {}
    for spec in runs:
        folder = out / "runs" / spec.run_id
        scn_file = materialize(spec, f, path.parent, folder)
        combo = (spec.scenario, spec.fault.name, spec.params, spec.comm)
        if combo not in sources:  # bad input fails here (exit 2), not in a worker
            scn = load_scenario(scn_file, project=project_root(spec.scenario))
            c = scn.file.comm
            sources[combo] = (list(scn.system.sources), float(c.packet_loss), float(c.latency))
        meta: tuple = (
            spec.run_id,
            spec.scenario.stem,
            spec.fault.name,
            ",".join(f"{k}={v}" for k, v in spec.params),
            -1 if spec.layout is None else spec.layout,
            spec.supervision,
            *sources[combo][1:],
            spec.executive,
        )
        if spec.layout is not None and f.layouts is not None:
            lay = (spec.scenario, spec.layout)
            if lay not in routes:  # checked before the run: not a failure of the team
                routes[lay] = route_check(_LAYOUT_SOURCES[spec.scenario], _layout(spec, f.layouts))
            if routes[lay] is not None:
                rows[spec.run_id] = _no_route_row(meta, spec.seed, str(routes[lay]))
                continue
        row, why = _done_row(folder, meta, inputs_digest(scn_file, sources[combo][0]))
        if row is not None:
            rows[spec.run_id] = row
        else:
            if why:
                say(f"run {spec.run_id}: {why}; running it again")
            todo.append((spec, str(scn_file), str(folder), meta))


#: Worker settings of the embedded LocalCluster: :data:`hshc.ostune.DASK_WORKER_CONFIG`.
WORKER_CONFIG = DASK_WORKER_CONFIG


def _ignoring_interrupts():
    """A Dask worker plugin whose ``setup`` makes the worker ignore SIGINT (pickled by
    value: distributed is imported only where a campaign runs)."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class IgnoreInterrupt(WorkerPlugin):
        def setup(self, worker) -> None:
            _ignore_interrupt()

    return IgnoreInterrupt()


def _ignore_interrupt() -> None:
    """In a worker process: SIGINT ignored (its main thread; elsewhere nothing)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet_dask_logs() -> None:
    """In a worker or nanny process: Dask's logs off (see :meth:`_Cluster.quiet`)."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


class _Cluster:
    """A Dask client, connected in a background thread: an embedded ``LocalCluster`` of
    ``workers`` single-threaded processes, or a running ``scheduler``."""

    def __init__(self, scheduler: str | None, workers: int):
        import threading

        self._scheduler, self._workers = scheduler, workers
        self._cluster: Any = None  # dask.distributed.LocalCluster, imported lazily
        self._client: Any = None  # dask.distributed.Client
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._start, daemon=True)
        self._thread.start()

    def _start(self) -> None:
        import signal

        # Ctrl-C is the command's: this thread, the cluster's threads it starts and the
        # worker processes they spawn (a mask is inherited) never see SIGINT
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            import dask
            from dask.distributed import Client, LocalCluster

            if self._scheduler is not None:
                self._client = Client(self._scheduler, timeout="20s")
                return
            with dask.config.set(WORKER_CONFIG):
                self._cluster = LocalCluster(
                    n_workers=self._workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    host="127.0.0.1",
                    # the workers' own warnings (a task cancelled by Ctrl-C, a worker
                    # shut down with the cluster) say nothing the campaign log does not
                    silence_logs=logging.ERROR,
                )
            self._client = Client(self._cluster)
            # Ctrl-C reaches every process of the terminal's group, the embedded workers
            # too: they ignore it (the command stops them), so none prints a traceback
            self._client.register_plugin(_ignoring_interrupts(), name="hshc-ignore-sigint")
        except BaseException as e:  # noqa: BLE001 -- re-raised in the caller's thread
            self._error = e

    def client(self):
        """The connected client (waits for the start); the start's error is raised here."""
        self._thread.join()
        e = self._error
        if isinstance(e, (OSError, TimeoutError, ValueError)) and self._scheduler is not None:
            raise CampaignError(f"--scheduler {self._scheduler}: {type(e).__name__}: {e}") from e
        if e is not None:
            raise e
        return self._client

    def quiet(self) -> None:
        """Before an interrupted campaign closes the embedded cluster: its workers' and
        nannies' Dask logs off.  A worker's heartbeat that meets the closing scheduler
        logs an error with a traceback on the terminal (seen once in the Ctrl-C test of
        ``tests/test_campaign_hostile.py``), which says nothing the campaign's own
        message does not.  Workers of a ``--scheduler`` are not ours to quiet."""
        self._thread.join()
        if self._cluster is None or self._client is None:
            return
        for nanny in (False, True):
            try:
                self._client.run(_quiet_dask_logs, nanny=nanny)
            except Exception:  # noqa: BLE001, S110 -- a worker already gone has no logs
                pass

    def close(self) -> None:
        """Close the client and the embedded cluster (after the start has ended)."""
        self._thread.join()
        for x in (self._client, self._cluster):
            if x is not None:
                x.close()


def _dask_runs(todo, rows, client, retries, say, progress, total) -> None:
    """Submit the runs to the cluster (Dask retries a run whose worker died); collect
    their rows as they finish."""
    from dask.distributed import as_completed

    futs = {
        client.submit(
            run_one,
            scn,
            folder,
            meta,
            str(project_root(spec.scenario)),
            key=f"run-{spec.run_id}-{_digest(scn)}",
            retries=retries,
            pure=False,
        ): spec
        for spec, scn, folder, meta in todo
    }
    _warm_result_writers()
    done = len(rows)
    for fut in as_completed(futs):
        spec = futs[fut]
        try:
            row = fut.result()
        except Exception as e:  # noqa: BLE001 -- a run that failed is reported, not fatal
            row = {"error": f"{type(e).__name__}: {e}"}
        if "error" in row:
            say(f"run {spec.run_id} FAILED: {row['error']}")
            continue
        rows[spec.run_id] = row
        done += 1
        say(
            f"[{done}/{total}] {spec.run_id}: complete={row['mission_complete']} "
            f"end={row['end_reason']} spec={row['spec_violations']} "
            f"monitor={row['monitor_violations']} invariant={row['invariant_violations']} "
            f"collisions={row['collisions']} wall={row['wall_time_s']:.1f}s"
        )
        if progress is not None:
            progress(done, total)


def _warm_result_writers() -> None:
    """Import what :func:`write_results` needs (matplotlib, pyarrow: about 0.7 s) on a
    thread while this process only waits for the runs, not after the last one."""
    import threading

    def warm() -> None:
        try:
            import matplotlib.backends.backend_agg  # noqa: F401
            import matplotlib.figure  # noqa: F401
            import pyarrow.parquet  # noqa: F401
        except ImportError:  # reported where they are used
            pass

    threading.Thread(target=warm, daemon=True, name="hshc-warm-writers").start()


def _digest(path: str) -> str:
    return hashlib.sha1(Path(path).read_bytes()).hexdigest()[:10]


def violations(rows: list[dict]) -> list[dict]:
    """Rows with a specification, monitor or invariant violation.

    Parameters
    ----------
    rows : list[dict]
    """
    return [
        r
        for r in rows
        if r["spec_violations"] or r["monitor_violations"] or r["invariant_violations"]
    ]


def write_results(rows: list[dict], out: Path, f: CampaignFile) -> None:
    """``results.parquet`` (one row per run), ``campaign.md`` and its plots, atomically.

    Parameters
    ----------
    rows : list[dict]
    out : Path
    f : CampaignFile
    """
    import io

    import pyarrow as pa
    import pyarrow.parquet as pq

    from hshc.fsio import write_atomic

    cols = {c: [r[c] for r in rows] for c in ROW_COLUMNS}
    table = pa.table(cols)
    buf = io.BytesIO()
    pq.write_table(table, buf)
    write_atomic(out / "results.parquet", buf.getvalue())
    for name, png in _plots(rows).items():
        write_atomic(out / name, png)
    write_atomic(out / "campaign.md", campaign_md(rows, f).encode())


def _agg(rows: list[dict]) -> dict:
    times = [r["mission_time_s"] for r in rows if r["mission_time_s"] is not None]
    clear = [r["min_clearance_m"] for r in rows if r["min_clearance_m"] is not None]
    return {
        "runs": len(rows),
        "complete": sum(r["mission_complete"] for r in rows),
        "spec": sum(r["spec_violations"] for r in rows),
        "monitor": sum(r["monitor_violations"] for r in rows),
        "invariant": sum(r["invariant_violations"] for r in rows),
        "collisions": sum(r["collisions"] for r in rows),
        "time": f"{sum(times) / len(times):.1f}" if times else "-",
        "clearance": f"{min(clear):.3f}" if clear else "-",
    }


def campaign_md(rows: list[dict], f: CampaignFile) -> str:
    """The aggregate table (by scenario and fault set), the runs with problems, plots.

    Parameters
    ----------
    rows : list[dict]
    f : CampaignFile
    """
    from hshc.export.markdown import md_text

    skipped = [r for r in rows if r["end_reason"] == NO_ROUTE]
    rows = [r for r in rows if r["end_reason"] != NO_ROUTE]
    lines = [
        f"# Campaign {md_text(f.name)}",
        "",
        md_text(f.description),
        "",
        *(
            [
                f"{len(skipped)} random layouts leave a target unreachable: detected before "
                "the run, listed below, not run and not counted.",
                "",
            ]
            if skipped
            else []
        ),
        f"{len(rows)} runs; {len(violations(rows))} with a specification, monitor or "
        "invariant violation; collisions, violations and incomplete missions not "
        f"explained by a fault: {sum(r['unexplained'] for r in rows)}.",
        "",
        "| scenario | faults | runs | complete | spec | monitor | invariant | collisions "
        "| mean completion (s) | min clearance (m) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(r["scenario"], r["fault"]) for r in rows})
    for sc, fa in keys:
        a = _agg([r for r in rows if (r["scenario"], r["fault"]) == (sc, fa)])
        lines.append(
            f"| {md_text(sc, cell=True)} | {md_text(fa, cell=True)} | {a['runs']} | "
            f"{a['complete']} | {a['spec']} | "
            f"{a['monitor']} | {a['invariant']} | {a['collisions']} | {a['time']} | "
            f"{a['clearance']} |"
        )
    a = _agg(rows)
    lines.append(
        f"| **all** | | {a['runs']} | {a['complete']} | {a['spec']} | {a['monitor']} "
        f"| {a['invariant']} | {a['collisions']} | {a['time']} | {a['clearance']} |"
    )
    if len(f.supervision) > 1 or f.comm is not None:
        lines += _radio_table(rows)
    if f.parameters or f.executive != ["priority"]:
        lines += _axes_table(rows)
    odd = [r for r in rows if r["collisions"] or not r["mission_complete"] or r in violations(rows)]
    if odd:
        lines += [
            "",
            "## Runs with a collision, a violation or an incomplete mission",
            "",
            "| run | end reason | collisions | spec | monitor | invariant | fault events "
            "| explained by |",
            "|---|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {md_text(r['run_id'], cell=True)} | {md_text(r['end_reason'], cell=True)} | "
            f"{r['collisions']} | "
            f"{r['spec_violations']} | {r['monitor_violations']} | "
            f"{r['invariant_violations']} | {r['fault_events']} | "
            f"{md_text(_cut(r['explanation']), cell=True)} |"
            for r in odd
        ]
    if skipped:
        lines += [
            "",
            "## Layouts without a route (not run)",
            "",
            "| run | why |",
            "|---|---|",
        ]
        lines += [
            f"| {md_text(r['run_id'], cell=True)} | {md_text(r['explanation'], cell=True)} |"
            for r in skipped
        ]
    lines += [
        "",
        "![completion time](completion_time.png) ![clearance](clearance.png) "
        "![violations by fault](violations_by_fault.png)",
        "",
    ]
    return "\n".join(lines)


def _radio_table(rows: list[dict]) -> list[str]:
    """Per scenario, supervision, packet loss and latency: completion, its time,
    violations, and the messages of the local controllers (means per run)."""
    from hshc.export.markdown import md_text

    out = [
        "",
        "## Supervision and radio",
        "",
        "Local supervision: each robot runs its local controllers and hears the others' "
        "events as radio messages (lost ones are resent); central: the supervisors in one "
        "place see every event at once.  Messages, lost attempts and stale decisions (a "
        "robot deciding while a message to it is in flight) are means per run; "
        "'disabled if told' counts the stale decisions its local controllers would have "
        "refused had every message arrived at once (the races the delays lose).",
        "",
        "| scenario | supervision | packet loss | latency (s) | runs | complete "
        "| mean completion (s) | spec | monitor | invariant | collisions | messages | lost "
        "| stale decisions | disabled if told |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def key(r: dict) -> tuple:
        return (r["scenario"], r["supervision"], r["packet_loss"] or 0.0, r["latency_s"] or 0.0)

    for sc, sup, loss, lat in sorted({key(r) for r in rows}):
        group = [r for r in rows if key(r) == (sc, sup, loss, lat)]
        a, n = _agg(group), len(group)

        def mean(col: str, rs: list[dict] = group, n: int = n) -> str:
            return f"{sum(r[col] for r in rs) / n:.1f}"

        out.append(
            f"| {md_text(sc, cell=True)} | {sup} | {loss:g} | {lat:g} | {n} | {a['complete']} "
            f"| {a['time']} | {a['spec']} | {a['monitor']} | {a['invariant']} | "
            f"{a['collisions']} | {mean('messages')} | {mean('messages_lost')} | "
            f"{mean('stale_decisions')} | {sum(r['stale_disabled_if_told'] for r in group)} |"
        )
    return out


def _axes_table(rows: list[dict]) -> list[str]:
    """Per scenario, parameter values and executive: completion and violations."""
    from hshc.export.markdown import md_text

    out = [
        "",
        "## By parameters and executive",
        "",
        "| scenario | parameters | executive | runs | complete | mean completion (s) | spec "
        "| monitor | invariant | collisions |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]

    def key(r: dict) -> tuple:
        return (r["scenario"], r["parameters"], r["executive"])

    for sc, par, ex in sorted({key(r) for r in rows}):
        a = _agg([r for r in rows if key(r) == (sc, par, ex)])
        out.append(
            f"| {md_text(sc, cell=True)} | {md_text(par or '-', cell=True)} | {ex} | "
            f"{a['runs']} | {a['complete']} | {a['time']} | {a['spec']} | {a['monitor']} | "
            f"{a['invariant']} | {a['collisions']} |"
        )
    return out


def _cut(text: str, n: int = 4) -> str:
    """The first ``n`` items of an explanation (the table stays readable)."""
    parts = text.split("; ")
    return "; ".join(parts[:n]) + (f"; ... ({len(parts) - n} more)" if len(parts) > n else "")


def _plots(rows: list[dict]) -> dict[str, bytes]:
    import io

    from matplotlib.figure import Figure  # not pyplot: 0.3 s less at the campaign's end

    def png(fig) -> bytes:
        b = io.BytesIO()
        fig.savefig(b, format="png", dpi=90, metadata={"Software": None})
        return b.getvalue()

    def histogram(key: str, label: str) -> bytes:
        fig = Figure(figsize=(5, 3))
        ax = fig.subplots()
        ax.hist([r[key] for r in rows if r[key] is not None], bins=20)
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        fig.tight_layout()
        return png(fig)

    out = {
        "completion_time.png": histogram("mission_time_s", "completion time (s)"),
        "clearance.png": histogram("min_clearance_m", "min robot-obstacle clearance (m)"),
    }
    faults = sorted({r["fault"] for r in rows})
    fig = Figure(figsize=(5, 3))
    ax = fig.subplots()
    vals = [
        sum(
            r["spec_violations"] + r["monitor_violations"] + r["invariant_violations"]
            for r in rows
            if r["fault"] == fa
        )
        for fa in faults
    ]
    inc = [sum(not r["mission_complete"] for r in rows if r["fault"] == fa) for fa in faults]
    x = range(len(faults))
    ax.bar([i - 0.2 for i in x], vals, 0.4, label="violations")
    ax.bar([i + 0.2 for i in x], inc, 0.4, label="incomplete missions")
    ax.set_xticks(list(x), faults, rotation=30, fontsize=7)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out["violations_by_fault.png"] = png(fig)
    return out


register(FileKind("campaign", load_campaign, "hshc campaign", schema=CampaignFile))
