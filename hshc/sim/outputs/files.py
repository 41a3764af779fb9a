"""Run outputs: pure functions that build text (CSV, JSON) or figures, and one writer.

``trace.csv`` (one row per executed event: ``time,robot,state,event`` with the mode
*after* the event), ``telemetry.csv`` (50 Hz: ``time,robot,x,y,z,vx,vy,vz,vp_x,vp_y,
vp_z,mode``), ``summary.json`` and the paper's plots (Sec. 5.2): trajectories with
obstacles, state transitions per robot, event occurrences, the UGVs' relative distance
with the 0.9-1.1 m band, the per-kind panels of cases 3 and 4 (``uav.png``,
``ugv.png``: states above events), the shared occupancy map over the true obstacles
(``map.png``) and the connectivity graph over time (``comm.png``); a distributed run
(``--supervisors local``) adds ``messages.csv``, its event messages.  Text is
byte-identical for identical runs except ``wall_time_s`` and ``real_time_factor`` in the
summary.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from hshc.ostune import helper_context
from hshc.sim.result import RunResult

__all__ = [
    "trace_csv",
    "telemetry_csv",
    "summary_json",
    "messages_csv",
    "plot_trajectories",
    "plot_states",
    "plot_events",
    "plot_relative_distance",
    "plot_kind",
    "plot_map",
    "plot_comm",
    "write_outputs",
    "PlotWorkers",
]

#: The control term whose samples the formation band is drawn for (hshc.control.registry).
FORMATION_TERM = "u_formation"

TELEMETRY_COLUMNS = (
    "time",
    "robot",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "vp_x",
    "vp_y",
    "vp_z",
    "mode",
)


def trace_csv(res: RunResult) -> str:
    """``trace.csv``: one row per executed event.

    >>> from types import SimpleNamespace
    >>> print(trace_csv(SimpleNamespace(trace=[(0.0, "bot", "Ready", "go")])), end="")
    time,robot,state,event
    0.00,bot,Ready,go

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    lines = ["time,robot,state,event"]
    lines += [f"{t:.2f},{r},{s},{e}" for t, r, s, e in res.trace]
    return "\n".join(lines) + "\n"


def telemetry_csv(res: RunResult) -> str:
    """``telemetry.csv``: every robot at every control tick (positions in m, speeds in m/s).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    lines = [",".join(TELEMETRY_COLUMNS) + "\n"]
    formats: dict[int, str] = {}  # one %-format per row length ("%.4f" is f"{v:.4f}")
    for row in res.telemetry:
        fmt = formats.get(len(row))
        if fmt is None:
            fmt = formats[len(row)] = "%.2f,%s," + ",".join(["%.4f"] * (len(row) - 3)) + ",%s\n"
        lines.append(fmt % tuple(row))
    return "".join(lines)


#: Columns of ``messages.csv`` (a distributed run's event messages).
MESSAGE_COLUMNS = ("send_time", "deliver_time", "sender", "receiver", "event", "attempts")


def messages_csv(res: RunResult) -> str:
    """``messages.csv`` of a distributed run: one row per event message, in the order
    sent (``deliver_time`` empty: not delivered when the run ended; ``attempts``: the
    first transmission and every resend after a loss).

    >>> from types import SimpleNamespace as NS
    >>> m = NS(sent=1.0, delivered=1.3, sender="uav", receiver="ugv1", event="uav.land",
    ...        attempts=2)
    >>> print(messages_csv(NS(messages=[m])), end="")
    send_time,deliver_time,sender,receiver,event,attempts
    1.00,1.30,uav,ugv1,uav.land,2

    Parameters
    ----------
    res : RunResult
        The run's result (``res.messages`` not None).
    """
    lines = [",".join(MESSAGE_COLUMNS)]
    for m in res.messages or ():
        at = "" if m.delivered is None else f"{m.delivered:.2f}"
        lines.append(f"{m.sent:.2f},{at},{m.sender},{m.receiver},{m.event},{m.attempts}")
    return "\n".join(lines) + "\n"


def summary_json(res: RunResult) -> str:
    """``summary.json`` (sorted keys, 2-space indent).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    return json.dumps(res.summary, indent=2, sort_keys=True) + "\n"


#: the last result's series: (its telemetry list, the series); every plot reads them
_SERIES_CACHE: list = []


def _series(res: RunResult):
    """Per robot: times (T,), xyz (T, 3), modes (T,) (read only).

    Computed in one pass over the telemetry and kept for the result whose telemetry
    list it was computed from (the plots of one result ask for it up to five times).
    """
    key = (res.telemetry, res.robots, len(res.telemetry))
    if _SERIES_CACHE:
        (tel, robots, n), hit = _SERIES_CACHE
        if tel is res.telemetry and robots is res.robots and n == key[2]:
            return hit
    rows_of: dict[str, list] = {}
    for r in res.telemetry:
        rows_of.setdefault(r[1], []).append(r)
    out = {}
    for name in res.robots:
        if res.kinds[name] == "fault":  # a fault subplant has no body (no telemetry)
            continue
        rows = rows_of.get(name, [])
        t = np.array([r[0] for r in rows])
        xyz = np.array([r[2:5] for r in rows], float).reshape(-1, 3)
        modes = [r[-1] for r in rows]
        out[name] = (t, xyz, modes)
    _SERIES_CACHE[:] = [key, out]
    return out


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


COLORS = {"uav": "tab:red"}
UAV_COLORS = ["tab:red", "tab:pink", "tab:brown"]
UGV_COLORS = [
    "tab:blue",
    "tab:cyan",
    "tab:purple",
    "tab:green",
    "tab:olive",
    "tab:brown",
    "tab:pink",
    "tab:gray",
    "navy",
    "teal",
]


def _color(res: RunResult, name: str) -> str:
    if res.kinds[name] == "uav":
        uavs = [n for n in res.robots if res.kinds[n] == "uav"]
        return UAV_COLORS[uavs.index(name) % len(UAV_COLORS)]
    if res.kinds[name] == "fault":
        return "0.4"
    if res.kinds[name] == "station":
        return "tab:orange"
    ugvs = [n for n in res.robots if res.kinds[n] == "ugv"]
    return UGV_COLORS[ugvs.index(name) % len(UGV_COLORS)]


def _routes(res: RunResult) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The flying robots' routes, and each ground group's route (once per group)."""
    if not res.routes:
        drive = [] if res.planned_path is None else [res.planned_path]
        return ([res.survey] if len(res.survey) else []), drive
    flights = [res.routes[n] for n in res.robots if res.kinds[n] == "uav" and n in res.routes]
    drives: list[np.ndarray] = []
    for n in res.robots:
        pts = res.routes.get(n)
        if res.kinds[n] == "ugv" and pts is not None and not any(pts is d for d in drives):
            drives.append(pts)
    return flights, drives


def _limits(res: RunResult, margin: float = 0.5) -> tuple[float, float, float, float]:
    """Axis limits holding the world bounds, the plans and every trajectory."""
    x0, y0, x1, y1 = res.bounds
    flights, drives = _routes(res)
    pts = [np.array([[x0, y0], [x1, y1]], float)]
    pts += [np.asarray(r, float)[:, :2] for r in (*flights, *drives) if len(r)]
    pts += [xyz[:, :2] for _t, xyz, _m in _series(res).values() if len(xyz)]
    a = np.vstack(pts)
    lo, hi = a.min(axis=0) - margin, a.max(axis=0) + margin
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def _draw_scene(ax, res: RunResult) -> None:
    """The orchard's canopies and trunks and the cubes, labelled once each."""
    from matplotlib.patches import Circle, Polygon

    o = res.obstacles
    for k, (x, y) in enumerate(o.trunks):
        first = k == 0
        ax.add_patch(
            Circle(
                (x, y),
                o.canopy_radius,
                color="tab:green",
                alpha=0.18,
                lw=0,
                label="tree canopy" if first else None,
            )
        )
        ax.add_patch(
            Circle(
                (x, y), o.trunk_radius, color="saddlebrown", label="tree trunk" if first else None
            )
        )
    for k, ((x, y, yaw), s) in enumerate(zip(o.cubes, o.cube_sizes, strict=True)):
        c, sn = np.cos(yaw), np.sin(yaw)
        h = s / 2
        pts = [
            (x + c * a - sn * b, y + sn * a + c * b)
            for a, b in ((-h, -h), (h, -h), (h, h), (-h, h))
        ]
        ax.add_patch(Polygon(pts, color="goldenrod", label="cube (obstacle)" if k == 0 else None))


def plot_trajectories(res: RunResult):
    """Top view: orchard, cubes, the UAV's survey, the planned UGV path, trajectories.

    The legend (robots, trees, cubes, plans) sits outside the axes, and the limits hold
    every trajectory, so nothing of the scene is covered or clipped.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9.0, 6.0), layout="constrained")
    _draw_scene(ax, res)
    flights, drives = _routes(res)
    for k, fr in enumerate(flights):
        label = "UAV survey (planned)" if k == 0 else None
        ax.plot(fr[:, 0], fr[:, 1], ":", color="tab:red", lw=0.8, label=label)
    for k, dr in enumerate(drives):
        label = "UGV path (A* on shared map)" if k == 0 else None
        ax.plot(dr[:, 0], dr[:, 1], "--", color="gray", lw=1, label=label)
    for name, (_t, xyz, _m) in _series(res).items():
        ax.plot(xyz[:, 0], xyz[:, 1], color=_color(res, name), lw=1.4, label=name)
        ax.plot(xyz[0, 0], xyz[0, 1], "o", color=_color(res, name), ms=4)
    x0, y0, x1, y1 = _limits(res)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{res.scenario}: trajectories")
    ax.legend(
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
        fontsize=7,
        title="o = start",
        title_fontsize=7,
    )
    return fig


def plot_states(res: RunResult):
    """Mode of every robot over time (paper's state-transition panels).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    plt = _plt()
    groups = [[n for n in res.robots if res.kinds[n] == k] for k in ("uav", "ugv")]
    groups = [g for g in groups if g]
    fig, axes = plt.subplots(
        len(groups), 1, figsize=(8, 2.6 * len(groups)), sharex=True, squeeze=False
    )
    series = _series(res)
    for ax, names in zip(axes[:, 0], groups, strict=True):
        order = res.mode_order[names[0]]
        for k, name in enumerate(names):
            t, _xyz, modes = series[name]
            t = np.concatenate([[0.0], t])
            modes = [res.initial_modes[name], *modes]
            y = np.array([order.index(m) for m in modes], float) + 0.06 * k
            ax.step(t, y, where="post", color=_color(res, name), label=name, lw=1.5)
        ax.set_yticks(range(len(order)), order)
        ax.set_ylim(-0.5, len(order) - 0.5)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
        ax.set_ylabel("state")
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(f"{res.scenario}: state transitions")
    fig.tight_layout()
    return fig


def plot_events(res: RunResult):
    """Event occurrences over time, one row per (robot, event).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    plt = _plt()
    keys = sorted(
        {(r, e) for _t, r, _s, e in res.trace}, key=lambda k: (res.robots.index(k[0]), k[1])
    )
    fig, ax = plt.subplots(figsize=(8, max(2.5, 0.22 * len(keys) + 1)))
    for i, (r, e) in enumerate(keys):
        ts = [t for t, rr, _s, ee in res.trace if rr == r and ee == e]
        ax.plot(ts, [i] * len(ts), "|", ms=9, mew=1.6, color=_color(res, r))
    ax.set_yticks(range(len(keys)), [f"{r}.{e}" for r, e in keys], fontsize=7)
    ax.set_xlabel("time (s)")
    ax.grid(alpha=0.3, axis="x")
    ax.set_title(f"{res.scenario}: event occurrences")
    fig.tight_layout()
    return fig


def plot_relative_distance(res: RunResult):
    """Distance between consecutive UGVs with the permitted band (Sec. 5.2.3).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    plt = _plt()
    ugvs = [n for n in res.robots if res.kinds[n] == "ugv"]
    series = _series(res)
    band = res.summary["formation"]["band_m"]
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    ax.axhspan(
        band[0],
        band[1],
        color="tab:green",
        alpha=0.15,
        label=f"permitted band {band[0]}-{band[1]} m",
    )
    for a, b in zip(ugvs, ugvs[1:], strict=False):
        t, pa, ma = series[a]
        _, pb, mb = series[b]
        d = np.linalg.norm(pa[:, :2] - pb[:, :2], axis=1)
        fa, fb = res.terms.get(a, []), res.terms.get(b, [])
        both = np.array(
            [FORMATION_TERM in x and FORMATION_TERM in y for x, y in zip(fa, fb, strict=True)], bool
        )
        if len(both) != len(d):
            both = np.zeros(len(d), bool)
        ax.plot(
            t,
            d,
            color="0.6",
            lw=0.8,
            label=f"|{a}-{b}| while not both run the formation term u^f (parked, "
            "joining, or one avoiding an obstacle): not held to the band",
        )
        ax.plot(
            t,
            np.where(both, d, np.nan),
            color=_color(res, b),
            lw=1.5,
            label=f"|{a}-{b}| while both run u^f (the formation the band applies to)",
        )
    ax.set_ylim(0, 3)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (m)")
    ax.set_title(f"{res.scenario}: relative distance between UGVs")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.22), fontsize=7, ncol=1)
    ax.grid(alpha=0.3)
    return fig


def plot_kind(res: RunResult, kind: str):
    """The paper's per-kind panel of cases 3 and 4 (Figs. res_3, res_4 b and c): the
    states of the robots of one kind (top) above their event occurrences (bottom).

    Parameters
    ----------
    res : RunResult
        The run's result.
    kind : str
    """
    plt = _plt()
    names = [n for n in res.robots if res.kinds[n] == kind]
    first: dict[tuple[str, str], float] = {}
    for t, r, _s, e in res.trace:
        if r in names:
            first.setdefault((r, e), t)
    # robot by robot, each robot's events in the order they first occur, top to bottom
    keys = sorted(first, key=lambda k: (names.index(k[0]), first[k], k[1]))[::-1]
    order = res.mode_order[names[0]] if names else []
    fig, (top, bottom) = plt.subplots(
        2,
        1,
        figsize=(8, 2.4 + max(2.0, 0.2 * len(keys) + 0.8)),
        sharex=True,
        layout="constrained",
        gridspec_kw={"height_ratios": [2.4, max(2.0, 0.2 * len(keys))]},
    )
    series = _series(res)
    for k, name in enumerate(names):
        t, _xyz, modes = series[name]
        y = np.array([order.index(m) for m in [res.initial_modes[name], *modes]], float)
        top.step(
            np.concatenate([[0.0], t]),
            y + 0.06 * k,
            where="post",
            color=_color(res, name),
            label=name,
            lw=1.5,
        )
    top.set_yticks(range(len(order)), order)
    top.set_ylim(-0.5, len(order) - 0.5)
    top.set_ylabel("state")
    top.grid(alpha=0.3)
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)
    for i, (r, e) in enumerate(keys):
        ts = [t for t, rr, _s, ee in res.trace if rr == r and ee == e]
        bottom.plot(ts, [i] * len(ts), "|", ms=9, mew=1.6, color=_color(res, r))
    bottom.set_yticks(range(len(keys)), [f"{r}.{e}" for r, e in keys], fontsize=7)
    bottom.set_ylim(-0.7, max(len(keys), 1) - 0.3)
    bottom.grid(alpha=0.3, axis="x")
    bottom.set_xlabel("time (s)")
    label = kind.upper()
    top.set_title(f"{res.scenario}: {label} states and events")
    return fig


def _obstacle_outlines(ax, res: RunResult) -> None:
    """The true obstacles as outlines: canopies (dashed), trunks, cubes."""
    from matplotlib.patches import Circle, Polygon

    o = res.obstacles
    for k, (x, y) in enumerate(o.trunks):
        ax.add_patch(
            Circle(
                (x, y),
                o.canopy_radius,
                fill=False,
                ls="--",
                lw=0.7,
                color="tab:green",
                label="tree canopy (true)" if k == 0 else None,
            )
        )
        ax.add_patch(
            Circle(
                (x, y),
                o.trunk_radius,
                fill=False,
                lw=0.8,
                color="saddlebrown",
                label="tree trunk (true)" if k == 0 else None,
            )
        )
    for k, ((x, y, yaw), sz) in enumerate(zip(o.cubes, o.cube_sizes, strict=True)):
        c, sn = np.cos(yaw), np.sin(yaw)
        h = sz / 2
        pts = [
            (x + c * a - sn * b, y + sn * a + c * b)
            for a, b in ((-h, -h), (h, -h), (h, h), (-h, h))
        ]
        ax.add_patch(
            Polygon(
                pts,
                fill=False,
                lw=1.2,
                color="goldenrod",
                label="cube (true footprint)" if k == 0 else None,
            )
        )


def _draw_cells(ax, res: RunResult) -> None:
    """The team's occupancy map as grey cells."""
    from matplotlib.colors import ListedColormap

    occ = res.map_occupied
    h = res.map_resolution
    x0, y0 = res.map_origin
    if occ is not None:
        nx_, ny_ = occ.shape
        ax.imshow(
            occ.T.astype(float),
            origin="lower",
            interpolation="nearest",
            extent=(x0, x0 + nx_ * h, y0, y0 + ny_ * h),
            cmap=ListedColormap(["white", "0.25"]),
            vmin=0,
            vmax=1,
        )


def _draw_missed(ax, res: RunResult) -> None:
    """The cubes' footprint cells the team's map does not hold, as red crosses."""
    occ, h = res.map_occupied, res.map_resolution
    fp = res.footprint
    if fp is not None and len(fp) and occ is not None:
        miss = fp[~occ[fp[:, 0], fp[:, 1]]]
        if len(miss):
            xy = np.asarray(res.map_origin) + (miss + 0.5) * h
            ax.plot(
                xy[:, 0],
                xy[:, 1],
                "x",
                color="tab:red",
                ms=3,
                mew=0.8,
                label="cube footprint cell not mapped",
            )


def plot_map(res: RunResult):
    """``map.png``: the occupancy map the whole team holds at the end.

    The map (every robot's scans, merged over the links) is drawn as cells over the true
    obstacles; the cubes' footprint cells the map missed are marked.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    from matplotlib.patches import Patch

    fig, ax = _plt().subplots(figsize=(9.0, 6.0), layout="constrained")
    _draw_cells(ax, res)
    h = res.map_resolution
    _obstacle_outlines(ax, res)
    m = res.summary.get("map", {})
    _draw_missed(ax, res)
    handles, labels = ax.get_legend_handles_labels()
    handles.insert(0, Patch(color="0.25", label=f"occupied cell ({h:g} m)"))
    ax.set_xlim(res.bounds[0], res.bounds[2])
    ax.set_ylim(res.bounds[1], res.bounds[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    frac = m.get("mapped_fraction_end_team")
    start = m.get("mapped_fraction_at_ugv_start")
    note = (
        ""
        if frac is None
        else f"; cube footprint mapped {100 * frac:.0f} % at the end"
        + ("" if start is None else f", {100 * start:.0f} % when the UGVs started")
    )
    ax.set_title(f"{res.scenario}: shared occupancy map{note}", fontsize=9)
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.09),
        ncol=3,
        borderaxespad=0.0,
        fontsize=7,
    )
    return fig


#: With more robot pairs than this, comm.png draws per robot when it reaches the UAV.
COMM_PAIRS_MAX = 12


def _link_intervals(res: RunResult, end: float) -> dict[str, list]:
    """Row -> [(start, duration)] while it held in the perceived graph: each pair's link,
    or, for a team with more than :data:`COMM_PAIRS_MAX` pairs, each robot's path to the
    UAV (multi-hop)."""
    from hshc.sim.world.network import component_of

    nodes = [n for n in res.robots if res.kinds[n] != "fault"]
    pairs = [(a, b) for i, a in enumerate(nodes) for b in nodes[i + 1 :]]
    by_pair = len(pairs) <= COMM_PAIRS_MAX
    uav = next((n for n in nodes if res.kinds[n] == "uav"), nodes[0])
    rows = (
        [f"{a}-{b}" for a, b in pairs]
        if by_pair
        else [f"{n} reaches {uav}" for n in nodes if n != uav]
    )
    out: dict[str, list] = {r: [] for r in rows}
    log = list(res.comm_log)
    for k, (t, edges) in enumerate(log):
        t1 = log[k + 1][0] if k + 1 < len(log) else end
        if t1 <= t:
            continue
        if by_pair:
            up = {"-".join(sorted(e, key=nodes.index)) for e in edges}
        else:
            comp = component_of(nodes, edges, uav)
            up = {f"{n} reaches {uav}" for n in comp if n != uav}
        for r in rows:
            if r not in up:
                continue
            spans = out[r]
            if spans and abs(spans[-1][0] + spans[-1][1] - t) < 1e-9:  # still up: extend
                spans[-1] = (spans[-1][0], t1 - spans[-1][0])
            else:
                spans.append((t, t1 - t))
    return out


def _draw_components(bottom, res: RunResult, end: float) -> None:
    """The number of connected components of the radio graph over time."""
    from hshc.sim.world.network import component_count

    nodes = [n for n in res.robots if res.kinds[n] != "fault"]
    ts, counts = [], []
    for t, edges in res.comm_log:
        ts.append(t)
        counts.append(component_count(nodes, edges))
    if ts:
        bottom.step(
            [*ts, end],
            [*counts, counts[-1]],
            where="post",
            color="0.2",
            lw=1.3,
            label="connected components",
        )
    bottom.set_ylim(0.5, max([*counts, 2]) + 0.5)
    bottom.set_yticks(range(1, max([*counts, 2]) + 1))
    bottom.set_ylabel("components")
    bottom.set_xlabel("time (s)")
    bottom.grid(alpha=0.3)


def _draw_network_events(top, bottom, res: RunResult) -> None:
    """The events the network raised, as vertical lines on both axes (one style per
    event, labelled once per robot and event)."""
    styles = ["-", "--", ":", "-."]
    kinds: list[str] = []
    for t, r, _s, e in res.trace:
        if e in res.network_events.get(r, ()):
            if e not in kinds:
                kinds.append(e)
            first = not any(ln.get_label() == f"{r}: {e}" for ln in bottom.lines)
            for ax in (top, bottom):
                ax.axvline(
                    t,
                    color=_color(res, r),
                    lw=0.9,
                    ls=styles[kinds.index(e) % 4],
                    label=f"{r}: {e}" if first and ax is bottom else None,
                )


def plot_comm(res: RunResult):
    """``comm.png``: the connectivity graph over time.

    Every pair's radio link (top; in a team of more than :data:`COMM_PAIRS_MAX` pairs,
    every robot's multi-hop path to the UAV), the number of connected components
    (bottom), and the events the network raised (the models' events whose guards read
    ``network.connected``) as markers.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    plt = _plt()
    end = float(res.summary.get("sim_time_s", res.telemetry[-1][0] if res.telemetry else 1.0))
    links = _link_intervals(res, end)
    fig, (top, bottom) = plt.subplots(
        2,
        1,
        figsize=(8, 2.0 + 0.35 * len(links) + 1.8),
        sharex=True,
        layout="constrained",
        gridspec_kw={"height_ratios": [max(1.0, 0.35 * len(links)), 1.6]},
    )
    what = "path to the UAV" if any(" reaches " in r for r in links) else "link up"
    for i, spans in enumerate(links.values()):
        top.broken_barh(
            spans, (i - 0.35, 0.7), color="tab:blue", alpha=0.7, label=what if i == 0 else None
        )
    top.set_yticks(range(len(links)), list(links), fontsize=7)
    top.set_ylim(-0.7, max(len(links), 1) - 0.3)
    top.grid(alpha=0.3, axis="x")
    _draw_components(bottom, res, end)
    _draw_network_events(top, bottom, res)
    top.set_title(
        f"{res.scenario}: connectivity graph C over time "
        f"(radio range {res.summary.get('network', {}).get('range_m', '?')} m)"
    )
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)
    return fig


def plot_uav(res: RunResult):
    """``uav.png``: :func:`plot_kind` of the UAV.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    return plot_kind(res, "uav")


def plot_ugv(res: RunResult):
    """``ugv.png``: :func:`plot_kind` of the UGVs.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    return plot_kind(res, "ugv")


def plot_station(res: RunResult):
    """``station.png``: :func:`plot_kind` of the static bodies (sensor stations, masts).

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    return plot_kind(res, "station")


PLOTS = {
    "trajectories.png": plot_trajectories,
    "states.png": plot_states,
    "events.png": plot_events,
    "relative_distance.png": plot_relative_distance,
    "uav.png": plot_uav,
    "ugv.png": plot_ugv,
    "map.png": plot_map,
    "comm.png": plot_comm,
    "station.png": plot_station,
}

#: Plots of one kind of robot: drawn only when the team has such a robot.
KIND_PLOTS = {"uav.png": "uav", "ugv.png": "ugv", "station.png": "station"}


def plots_for(res: RunResult) -> list[str]:
    """The plots of :data:`PLOTS` that ``res``'s team has something to draw in.

    Parameters
    ----------
    res : RunResult
        The run's result.
    """
    have = set(res.kinds.values())
    return [n for n in PLOTS if n not in KIND_PLOTS or KIND_PLOTS[n] in have]


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    _plt().close(fig)
    return buf.getvalue()


#: animation frames per second of simulated time (hshc.sim.runner renders 5 per second)
FRAME_RATE = 5


def _gif(frames: list[np.ndarray]) -> bytes:
    import imageio.v3 as iio

    return iio.imwrite(
        "<bytes>", np.stack(frames), extension=".gif", duration=1000 // FRAME_RATE, loop=0
    )


def _mp4(frames: list[np.ndarray]) -> bytes:
    """H.264 MP4 of the frames (imageio-ffmpeg), real time; same frames, same bytes."""
    import imageio.v3 as iio

    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError as e:
        from hshc.sim.errors import SimDependencyError

        raise SimDependencyError("--mp4 needs imageio-ffmpeg: pip install 'hshc[sim]'") from e
    return iio.imwrite(
        "<bytes>",
        np.stack(frames),
        extension=".mp4",
        fps=FRAME_RATE,
        codec="libx264",
        macro_block_size=16,
    )


class PlotWorkers:
    """Helper processes that render the PNG plots, started before the run.

    Importing matplotlib and drawing four figures costs about 1.5 s, a quarter of a
    whole case-1 run.  Each helper imports matplotlib on the other core while the main
    process simulates, then receives the finished :class:`RunResult` once and draws
    :data:`PLOTS` one at a time, the next one whenever it is free (heaviest first,
    :attr:`ORDER`).  The bytes are those of in-process rendering (same code, same
    matplotlib, whichever helper draws a plot); if a helper cannot start or dies, its
    plots are drawn in process.

    Parameters
    ----------
    n : int
        Number of helpers (the plots are shared between them).

    Examples
    --------
    >>> with PlotWorkers(1) as pool:
    ...     pool.alive()
    1
    """

    #: the order plots are handed out in, heaviest first (measured with 10 UGVs, whose
    #: per-robot plots dominate): a helper that is free takes the next one, so the two
    #: finish together whatever the team (a fixed split left one helper drawing 2.8 s
    #: and the other 1.1 s for the 10-UGV benchmark team)
    ORDER = (
        "comm.png",
        "ugv.png",
        "events.png",
        "relative_distance.png",
        "trajectories.png",
        "map.png",
        "states.png",
        "uav.png",
    )
    #: longest wait for one plot of a helper (a 400 s mission draws in under 3 s)
    TIMEOUT_S = 120.0

    def __init__(self, n: int = 2):
        ctx = helper_context()
        self._helpers: list = []
        for _ in range(n):
            try:
                mine, theirs = ctx.Pipe()
                # a forked helper inherits the parent's pipe ends; it closes them so that it
                # sees EOF (and ends) when the parent dies, however it dies
                ours = [mine, *(c for _, c in self._helpers)]
                proc = ctx.Process(
                    target=_plot_helper, args=(theirs, ours, os.getpid()), daemon=True
                )
                proc.start()
                theirs.close()
            except OSError:
                break
            self._helpers.append((proc, mine))

    def alive(self) -> int:
        """Number of helpers running."""
        return sum(proc.is_alive() for proc, _ in self._helpers)

    def render(self, res: RunResult, names: list[str]) -> dict[str, bytes]:
        """PNG bytes of the plots ``names``, drawn by the helpers when they can.

        Parameters
        ----------
        res : RunResult
            The run's result.
        names : list[str]
        """
        return self.collect(self.submit(res, names))

    def _order(self, names: list[str]) -> list[str]:
        rank = {n: i for i, n in enumerate(self.ORDER)}
        return sorted(names, key=lambda n: (rank.get(n, len(rank)), n))

    def submit(self, res: RunResult, names: list[str]) -> dict:
        """Hand the run and one plot to each helper; :meth:`collect` hands out the rest
        as helpers finish and returns the bytes.

        Parameters
        ----------
        res : RunResult
            The run's result.
        names : list[str]
        """
        res = dataclasses.replace(res, frames=[])  # the GIF frames stay here
        todo = self._order(names)
        busy: dict[int, str] = {}
        for k, (proc, conn) in enumerate(self._helpers):
            if not todo or not proc.is_alive():
                continue
            try:
                conn.send((res, [todo[0]]))  # the run travels once per helper
            except (OSError, ValueError):
                continue
            busy[k] = todo.pop(0)
        return {"res": res, "names": list(names), "todo": todo, "busy": busy}

    def collect(self, pending: dict) -> dict[str, bytes]:
        """The bytes of a :meth:`submit`; plots whose helper failed are drawn here.

        Parameters
        ----------
        pending : dict
        """
        from multiprocessing.connection import wait

        res, todo, busy = pending["res"], pending["todo"], pending["busy"]
        out: dict[str, bytes] = {}
        while busy:
            conns = {self._helpers[k][1]: k for k in busy}
            ready = wait(list(conns), timeout=self.TIMEOUT_S)
            if not ready:  # every busy helper hangs: given up on (stopped), drawn here
                for k in busy:
                    self._helpers[k][0].kill()
                todo = list(busy.values()) + todo
                busy = {}
                break
            for ready_conn in ready:
                k = conns[ready_conn]
                conn = self._helpers[k][1]
                name = busy.pop(k)
                try:
                    got = conn.recv()
                except (EOFError, OSError):
                    got = None
                if not isinstance(got, dict):  # it failed: its plot is drawn here
                    out[name] = _png(PLOTS[name](res))
                    continue
                out.update(got)
                if todo:
                    try:
                        conn.send((None, [todo[0]]))
                        busy[k] = todo.pop(0)
                    except (OSError, ValueError):
                        pass
        for name in todo:  # no helper left: drawn here
            out[name] = _png(PLOTS[name](res))
        return {name: out[name] for name in pending["names"]}

    def close(self) -> None:
        """Stop the helpers (idempotent)."""
        for _proc, conn in self._helpers:
            try:
                conn.send(None)
            except (OSError, ValueError):
                pass
            conn.close()
        for proc, _ in self._helpers:
            proc.join(timeout=2)
            if proc.is_alive():
                proc.terminate()
                proc.join()
        self._helpers = []

    def __enter__(self) -> PlotWorkers:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _die_with_parent() -> None:
    """Ask Linux to send this process SIGTERM when its parent ends (PR_SET_PDEATHSIG)."""
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _plot_helper(conn, parent_ends: list | None = None, parent: int | None = None) -> None:
    """Body of a :class:`PlotWorkers` helper: import matplotlib, then serve jobs."""
    import signal

    _die_with_parent()
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what Ctrl-C stops
    for c in parent_ends or []:
        c.close()
    if parent is not None and os.getppid() != parent:  # it died before the signal was armed
        return
    try:
        # not niced: once the run ends, the helpers' plots are the critical path (a
        # niced helper waits behind every other process of a loaded machine)
        _plt()
        res: RunResult | None = None
        while True:
            job = conn.recv()
            if job is None:
                return
            given, names = job
            res = given if given is not None else res  # the run, sent with its first plot
            assert res is not None, "the first job carries the run"
            try:
                conn.send({name: _png(PLOTS[name](res)) for name in names})
            except Exception as e:  # noqa: BLE001 - reported to the parent, which redraws
                conn.send(f"{type(e).__name__}: {e}")
    except (EOFError, OSError, KeyboardInterrupt):
        return


def _tables_and_plots(res: RunResult, plots: bool, workers: PlotWorkers | None) -> dict:
    """The CSV and JSON files and the PNG plots (drawn by ``workers`` while the tables
    are written, when given)."""
    names = plots_for(res)
    pending = workers.submit(res, names) if plots and workers is not None else None
    files: dict[str, bytes] = {
        "trace.csv": trace_csv(res).encode(),
        "telemetry.csv": telemetry_csv(res).encode(),
        "summary.json": summary_json(res).encode(),
    }
    if res.messages is not None:
        files["messages.csv"] = messages_csv(res).encode()
    if plots:
        if pending is not None:
            files.update(workers.collect(pending))  # type: ignore[union-attr]
        else:
            for name in names:
                files[name] = _png(PLOTS[name](res))
    return files


def write_outputs(
    res: RunResult,
    out: str | Path,
    plots: bool = True,
    workers: PlotWorkers | None = None,
    inputs: Iterable[Path] = (),
    mcap: bool = False,
    html: bool = False,
    gif: bool = True,
    mp4: bool = False,
) -> list[Path]:
    """Build every output in memory, then publish the whole set into ``out`` at once.

    With ``workers`` the plots are drawn by those helper processes (same bytes); with
    ``mcap`` also ``run.mcap`` (:mod:`hshc.sim.outputs.recording`), with ``html``
    ``replay.html`` (:mod:`hshc.sim.outputs.replay`); the run's animation frames become
    ``animation.gif`` (unless ``gif`` is False) and with ``mp4`` ``animation.mp4``.  No
    output may replace one of ``inputs``; files an earlier run wrote into ``out`` and
    this one does not are removed (:func:`hshc.fsio.publish_set`).  Returns the paths
    written, in order.

    Parameters
    ----------
    res : RunResult
        The run's result.
    out : str | Path
    plots, mcap, html, gif, mp4 : bool, optional
    workers : PlotWorkers | None, optional
    inputs : Iterable[Path], optional
    """
    files = _tables_and_plots(res, plots, workers)
    if res.frames and gif:
        files["animation.gif"] = _gif(res.frames)
    if res.frames and mp4:
        files["animation.mp4"] = _mp4(res.frames)
    if mcap:
        from hshc.sim.outputs.recording import run_mcap

        files["run.mcap"] = run_mcap(res)
    if html:
        from hshc.sim.outputs.replay import replay_html

        files["replay.html"] = replay_html(res).encode()
    from hshc.fsio import OutputGroup, publish_set

    return publish_set([OutputGroup(Path(out), files, command="simulate")], inputs)
