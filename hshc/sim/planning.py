"""Mission paths of the scenario and their repair around mapped obstacles with A*.

The reference path (circle or straight line, with a straight run-up) is sampled densely;
runs of samples that fall into the inflated occupancy map shared by the UAV are
replaced by an A* detour (:func:`hshc.control.astar`) between the last free sample
before and the first free sample after them, shortened by line-of-sight shortcuts.
The UAV's survey is a lawn-mower pattern over the field.
"""

from __future__ import annotations

import math

import numpy as np

from hshc.control import OccupancyGrid, PlanningError, astar, shortcut

__all__ = ["reference_path", "repair_path", "survey_path"]


def reference_path(path, lead_in: float, slots: float, step: float = 0.2) -> np.ndarray:
    """Waypoints (K, 2) of a scenario path preceded by a straight run-up.

    ``slots`` extra metres are added to the run-up so that followers ``k D_f`` behind the
    leader have a target on the path from the start.

    Parameters
    ----------
    path
        The file.
    lead_in : float
    slots : float
    step : float, optional
    """
    if path.kind == "circle":
        sign = 1.0 if path.direction == "ccw" else -1.0
        a0 = math.radians(path.start_deg)
        n = max(int(math.ceil(2 * math.pi * path.radius * path.turns / step)), 8)
        ang = a0 + sign * np.linspace(0.0, 2 * math.pi * path.turns, n + 1)
        pts = np.column_stack([path.center[0] + path.radius * np.cos(ang),
                               path.center[1] + path.radius * np.sin(ang)])
        tangent = sign * np.array([-math.sin(a0), math.cos(a0)])
    else:
        a, b = np.asarray(path.start, float), np.asarray(path.end, float)
        n = max(int(math.ceil(np.linalg.norm(b - a) / step)), 1)
        pts = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
        tangent = (b - a) / np.linalg.norm(b - a)
    run = lead_in + slots
    if run > 0:
        m = max(int(math.ceil(run / step)), 1)
        pre = pts[0] - tangent * np.linspace(run, 0.0, m + 1)[:-1, None]
        pts = np.vstack([pre, pts])
    return pts


def repair_path(grid: OccupancyGrid, pts: np.ndarray, inflation: float) -> np.ndarray:
    """Replace the blocked stretches of ``pts`` by A* detours on ``grid`` inflated.

    Parameters
    ----------
    grid : OccupancyGrid
    pts : np.ndarray
    inflation : float
    """
    inflated = grid.inflate(inflation) if inflation > 0 else grid
    free = inflated.is_free(pts)
    if free.all():
        return pts
    out = [pts[0]]
    i, n = 1, len(pts)
    while i < n:
        if free[i]:
            out.append(pts[i])
            i += 1
            continue
        j = i
        while j < n and not free[j]:
            j += 1
        if j >= n:  # the end is blocked: stop before it
            break
        try:
            det = astar(inflated, out[-1], pts[j])
        except PlanningError:  # an end inside an inflated obstacle: keep the reference
            det = None
        if det is not None:
            det = shortcut(inflated, det)
            out.extend(det[1:])
        else:
            out.append(pts[j])
        i = j + 1
    return np.array(out)


def survey_path(bounds, spacing: float, altitude: float, start, end) -> np.ndarray:
    """Lawn-mower waypoints (K, 3) over ``bounds`` at ``altitude`` from ``start`` to ``end``.

    Parameters
    ----------
    bounds
    spacing : float
    altitude : float
    start
    end
    """
    x0, y0, x1, y1 = bounds
    ny = max(int(math.ceil((y1 - y0) / spacing)), 1)
    ys = y0 + spacing * (np.arange(ny) + 0.5)
    ys = np.clip(ys, y0, y1)
    pts = []
    for k, y in enumerate(ys):
        xs = (x0, x1) if k % 2 == 0 else (x1, x0)
        pts += [(xs[0], y), (xs[1], y)]
    pts = [(float(start[0]), float(start[1]))] + pts + [(float(end[0]), float(end[1]))]
    return np.array([(x, y, altitude) for x, y in pts], float)
