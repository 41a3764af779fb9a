"""The random-layout axis of a campaign (``layouts:``): seeded cube obstacles on and near
each ground mission's route, and the check that a route exists before a run.

A layout replaces the scenario's ``world.cubes``.  Each cube's centre is drawn on a ground
mission's path (a uniform arc length, then a uniform offset across it of at most
``near_route``), its edge in ``size`` and its yaw uniformly; a draw is kept only when the
cube stays inside the field and clear of every robot's start (``clear_start``), every
ground mission's target (``clear_target``: the finishing formation stands there, and a
mission ends in formation, out of every obstacle's range), every station a flying robot
holds and lands at (``clear_hold``) and every trunk of the orchard.  The draws of one
layout come from one generator seeded by the campaign's ``layouts.seed``, the layout's
index and the scenario's name, so a layout is the same on every machine and resume.

:func:`route_check` plans each ground mission's route with A* (the team's planner, on
the true obstacles inflated as the team's map is) before the run: a layout in which some
mission's target cannot be reached is reported as such and not run.
"""

from __future__ import annotations

import math
import zlib
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["LayoutsDecl", "draw_layout", "route_check", "ground_paths"]

_Len = Annotated[float, Field(ge=0, allow_inf_nan=False)]


class LayoutsDecl(BaseModel):
    """The random-layout axis: ``count`` layouts per scenario."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    count: int = Field(ge=1, le=100_000, description="Layouts per scenario.")
    seed: int = Field(0, ge=0, description="Seed of the layouts.")
    obstacles: list[Annotated[int, Field(ge=0, le=1000)]] = Field(
        [1, 4], min_length=2, max_length=2, description="Fewest and most cubes (inclusive)."
    )
    size: list[Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)]] = Field(
        [0.4, 0.8], min_length=2, max_length=2, description="Smallest and largest cube edge, m."
    )
    near_route: _Len = Field(
        1.2, description="Largest distance of a cube's centre from the route's path, m."
    )
    clear_start: _Len = Field(1.5, description="Free radius around each robot's start, m.")
    clear_target: _Len = Field(
        2.6,
        description="Free radius around each ground mission's target, m: the finishing "
        "formation's length plus the obstacle range and hysteresis (2.6 for the paper's "
        "two UGVs: 1.0 + 1.0 + 0.3 + 0.3 margin).",
    )
    clear_hold: _Len = Field(
        1.0, description="Free radius around each station a flying robot holds and lands at, m."
    )
    tries: int = Field(200, ge=1, le=100_000, description="Draws per cube before giving up.")

    @model_validator(mode="after")
    def _ordered(self) -> LayoutsDecl:
        for key in ("obstacles", "size"):
            lo, hi = getattr(self, key)
            if lo > hi:
                raise ValueError(f"{key}: the first value ({lo}) exceeds the second ({hi})")
        return self


def ground_paths(scn) -> list[tuple[list[str], np.ndarray]]:
    """Each ground mission (``path`` / ``waypoints``): its robots and its waypoints (K, 2).

    Parameters
    ----------
    scn : Scenario
        The loaded scenario.
    """
    from hshc.sim.robots.planning import mission_waypoints

    out = []
    for m in scn.team.missions:
        if m.kind == "path":
            out.append((list(m.robots), mission_waypoints(m.path, m.waypoint_spacing)))
        elif m.kind == "waypoints":
            out.append((list(m.robots), np.array(m.points, float)))
    return out


def _keep_out(scn, d: LayoutsDecl) -> list[tuple[float, float, float]]:
    """(x, y, radius) discs no cube may reach."""
    from hshc.sim.world.scene import orchard_obstacles

    discs = [(r.start[0], r.start[1], d.clear_start) for r in scn.team.robots]
    starts = {r.instance: r.start for r in scn.team.robots}
    for m in scn.team.missions:
        if m.kind in ("path", "waypoints"):
            continue
        holds = getattr(m, "hold", None) or ([m.at] if getattr(m, "at", None) else [])
        if not holds and m.kind == "hold":
            holds = [starts[n][:2] for n in m.robots if n in starts]
        discs += [(float(x), float(y), d.clear_hold) for x, y in holds]
    for _, wp in ground_paths(scn):
        discs.append((float(wp[-1][0]), float(wp[-1][1]), d.clear_target))
    obs = orchard_obstacles(scn.file)
    discs += [(float(x), float(y), obs.trunk_radius + 0.3) for x, y in obs.trunks]
    return discs


def _polyline_point(wp: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit normal at arc length ``s`` of the polyline ``wp``."""
    seg = np.diff(wp, axis=0)
    ln = np.linalg.norm(seg, axis=1)
    k = int(np.searchsorted(np.cumsum(ln), s, side="right"))
    k = min(k, len(seg) - 1)
    s0 = float(np.cumsum(ln)[k] - ln[k])
    t = seg[k] / max(ln[k], 1e-12)
    return wp[k] + t * (s - s0), np.array([-t[1], t[0]])


def draw_layout(scn, d: LayoutsDecl, index: int, name: str) -> list[dict]:
    """Layout ``index`` of the scenario: its cubes as scenario ``world.cubes`` entries.

    Parameters
    ----------
    scn : Scenario
        The loaded scenario (its team, missions, field and orchard).
    d : LayoutsDecl
        The campaign's axis.
    index : int
        The layout's index.
    name : str
        The scenario's name in the campaign (part of the seed).

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.sim.scenario import load_scenario
    >>> scn = load_scenario(Path("scenarios/case3.yaml"))
    >>> a = draw_layout(scn, LayoutsDecl(count=1), 0, "case3")
    >>> a == draw_layout(scn, LayoutsDecl(count=1), 0, "case3"), 1 <= len(a) <= 4
    (True, True)
    """
    rng = np.random.default_rng([d.seed, index, zlib.crc32(name.encode())])
    paths = [wp for _, wp in ground_paths(scn) if len(wp) > 1]
    if not paths:
        return []
    x0, y0, x1, y1 = scn.file.world.bounds
    discs = _keep_out(scn, d)
    lo, hi = d.obstacles
    cubes: list[dict] = []
    for _ in range(int(rng.integers(lo, hi + 1))):
        for _ in range(d.tries):
            wp = paths[int(rng.integers(len(paths)))]
            length = float(np.linalg.norm(np.diff(wp, axis=0), axis=1).sum())
            p, nrm = _polyline_point(wp, float(rng.uniform(0.0, length)))
            c = p + nrm * float(rng.uniform(-d.near_route, d.near_route))
            size = float(rng.uniform(d.size[0], d.size[1]))
            yaw = float(rng.uniform(0.0, 90.0))
            half = size * math.sqrt(0.5)
            inside = x0 + half <= c[0] <= x1 - half and y0 + half <= c[1] <= y1 - half
            if inside and all(math.hypot(c[0] - x, c[1] - y) >= r + half for x, y, r in discs):
                cubes.append(
                    {
                        "center": [round(float(c[0]), 3), round(float(c[1]), 3)],
                        "size": round(size, 3),
                        "yaw_deg": round(yaw, 1),
                    }
                )
                break
    return cubes


def route_check(scn, cubes: list[dict] | None = None) -> str | None:
    """None when every ground mission's target can be reached on the true obstacles
    (inflated as the team's map is); else which mission cannot, and from where.

    Parameters
    ----------
    scn : Scenario
        The scenario.
    cubes : list of dict, optional
        Its cubes as ``world.cubes`` entries (a layout); default: the scenario's own.
    """
    from hshc.control import OccupancyGrid
    from hshc.sim.robots.planning import plan_route
    from hshc.sim.world.scene import orchard_obstacles

    f = scn.file
    grid = OccupancyGrid.empty(tuple(f.world.bounds), f.map.resolution)
    obs = orchard_obstacles(f)
    pts = [_disc_points(c, obs.trunk_radius, f.map.resolution) for c in obs.trunks]
    if cubes is None:
        cubes = [
            {"center": [x, y], "size": float(e), "yaw_deg": math.degrees(yaw)}
            for (x, y, yaw), e in zip(obs.cubes, obs.cube_sizes, strict=True)
        ]
    for c in cubes:
        x, y = c["center"]
        yaw = math.radians(c.get("yaw_deg", 0.0))
        pts.append(_square_points(x, y, yaw, float(c.get("size", 0.6)), f.map.resolution))
    if pts:
        grid = grid.mark_points(np.vstack(pts))
    starts = {r.instance: r.start for r in scn.team.robots}
    for robots, wp in ground_paths(scn):
        here = np.mean([starts[n][:2] for n in robots if n in starts], axis=0)
        r = plan_route(grid, here, wp, f.map.inflation)
        if not np.allclose(r.points[-1], wp[-1]):
            return (
                f"no route for {', '.join(robots)} from ({here[0]:.2f}, {here[1]:.2f}) to "
                f"the target ({wp[-1][0]:.2f}, {wp[-1][1]:.2f})"
            )
    return None


def _square_points(x: float, y: float, yaw: float, size: float, h: float) -> np.ndarray:
    n = max(int(math.ceil(size / h)) + 1, 2)
    u = np.linspace(-size / 2, size / 2, n)
    gx, gy = np.meshgrid(u, u)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack(
        [x + c * gx.ravel() - s * gy.ravel(), y + s * gx.ravel() + c * gy.ravel()]
    )


def _disc_points(c, r: float, h: float) -> np.ndarray:
    n = max(int(math.ceil(2 * r / h)) + 1, 2)
    u = np.linspace(-r, r, n)
    gx, gy = np.meshgrid(u, u)
    keep = gx**2 + gy**2 <= r * r
    return np.column_stack([c[0] + gx[keep], c[1] + gy[keep]])
