"""Scenarios of the team-size sweep (issue 23): ``n`` UGVs on each of the paper's four paths.

:func:`sweep_scenario` takes the world, the UAV and the mission of ``scenarios/caseK.yaml``
and replaces the two UGVs by ``n`` of them (``parameters: {n_ugv: n}``), started by
:func:`ugv_starts` in two rows near the path's start: on the circle (cases 1, 2) in two
rows beside it (outside it, parallel to its tangent at the start, the places nearest the
start first, ugv1 ahead); on the straight lane (cases 3, 4) in two rows across the lane
at its start, centred on it, ugv1 on the left.  Every start keeps 1.2 m from every other
and from the UAV's start, 1.05 m (beyond ``D_o``) of clearance from every trunk and
cube, and 0.7 m from the field's edge.  On a path with cubes (cases 1 and 3) the
scenario declares ``map: {inflation: ROUTE_CLEARANCE}``: the route A* plans around the
mapped cubes keeps out of the band where B3 is entered and left (``D_o + D_hyst`` =
1.3 m) with 0.2 m for the column's tracking error.  With the paper's 0.55 m the route
passes within ``D_o`` of every cube; two to four UGVs pass it in turn, but from five
on a UGV that avoids a cube can rest in B3 where its own place on the route holds it,
short of free space, and the column waits for it (docs/simulation.md, "Team size on
the paper's paths").  Used by ``tests/test_sim_sweep.py`` and
``benchmarks/ugv_sweep.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CASES = ("case1", "case2", "case3", "case4")
#: least distance between two starts (m)
SPACING = 1.2
#: least clearance of a start from a trunk or cube surface (m): beyond D_o (no B3 at start)
CLEARANCE = 1.05
#: least distance of a start from the field's edge (m)
EDGE = 0.7
#: ``map.inflation`` of a sweep scenario on a path with cubes (m): D_o + D_hyst + 0.2
ROUTE_CLEARANCE = 1.5


def _case(case: str) -> dict:
    return yaml.safe_load((ROOT / "scenarios" / f"{case}.yaml").read_text())


def _trunks(world: dict) -> list[tuple[float, float]]:
    out = []
    for row in world.get("orchard", {}).get("rows", []):
        (x0, y0), (x1, y1), s = row["start"], row["end"], row["spacing"]
        length = math.hypot(x1 - x0, y1 - y0)
        k = int(math.floor(length / s + 1e-9))
        out += [
            (x0 + (x1 - x0) * i * s / length, y0 + (y1 - y0) * i * s / length) for i in range(k + 1)
        ]
    return out


def _clear(pt, world: dict, trunk_r: float = 0.15) -> bool:
    x, y = pt
    x0, y0, x1, y1 = world["bounds"]
    if not (x0 + EDGE <= x <= x1 - EDGE and y0 + EDGE <= y <= y1 - EDGE):
        return False
    for tx, ty in _trunks(world):
        if math.hypot(x - tx, y - ty) - trunk_r < CLEARANCE:
            return False
    for c in world.get("cubes", []):
        cx, cy = c["center"]
        if math.hypot(x - cx, y - cy) - c["size"] / math.sqrt(2.0) < CLEARANCE:
            return False
    return True


def _candidates(path: dict) -> list[tuple[float, float]]:
    """Start candidates in the order UGVs take them (ugv1 first)."""
    if path["kind"] == "circle":
        cx, cy = path["center"]
        a = math.radians(path["start_deg"])
        r = path["radius"]
        sx, sy = cx + r * math.cos(a), cy + r * math.sin(a)
        sign = 1.0 if path.get("direction", "ccw") == "ccw" else -1.0
        tx, ty = -math.sin(a) * sign, math.cos(a) * sign  # tangent at the start
        nx, ny = (ty, -tx) if sign > 0 else (-ty, tx)  # outwards, beside the circle
        # two rows beside the path, 0.5 m and 1.7 m out, zig-zag 0.6 m apart along it,
        # the places nearest the start (0.4 m behind it) first
        rows = (0.5, 1.7)
        out = []
        for k in range(-8, 14):
            along, off = -0.4 - 0.6 * k, rows[k % 2]
            out.append(
                (abs(along + 0.4), -along, sx + along * tx + off * nx, sy + along * ty + off * ny)
            )
        return [(x, y) for *_key, x, y in sorted(out)]
    raise ValueError("a lane's starts depend on n: see _lane")


def _lane(path: dict, n: int) -> list[tuple[float, float]]:
    """Two rows across the lane at its start (0.4 m ahead of it and 0.8 m behind), zig-zag
    0.6 m apart across it, centred on it, ugv1 on the left (the line abreast's order)."""
    (sx, sy), (ex, ey) = path["start"], path["end"]
    length = math.hypot(ex - sx, ey - sy)
    tx, ty = (ex - sx) / length, (ey - sy) / length
    lx, ly = -ty, tx
    out = []
    for k in range(n):
        lat, along = 0.6 * ((n - 1) / 2 - k), (0.4, -0.8)[k % 2]
        out.append((sx + along * tx + lat * lx, sy + along * ty + lat * ly))
    return out


def ugv_starts(case: str, n: int) -> list[tuple[float, float]]:
    """``n`` start points for the UGVs of ``case``'s path (ugv1 first; see the module).

    Parameters
    ----------
    case : str
        ``case1`` .. ``case4``.
    n : int
        Number of UGVs, 1 .. 10.
    """
    f = _case(case)
    world, path = f["world"], f["mission"]["path"]
    out: list[tuple[float, float]] = []
    cands = _candidates(path) if path["kind"] == "circle" else _lane(path, n)
    uav = f["uav"]["start"][:2]  # the UAV takes off from the ground: keep off its pad
    cands = [c for c in cands if _clear(c, world) and math.dist(c, uav) >= SPACING]
    for c in cands:
        if all(math.dist(c, o) >= SPACING - 1e-9 for o in out):
            out.append(c)
        if len(out) == n:
            if path["kind"] == "circle":  # ugv1 ahead: the column's order along the path
                tx, ty = _tangent(path)
                out.sort(key=lambda q: -(q[0] * tx + q[1] * ty))
            return [(round(x, 3), round(y, 3)) for x, y in out]
    raise ValueError(f"{case}: no room for {n} UGVs")


def sweep_scenario(
    case: str, n: int, max_time: float | None = None, seed: int | None = None
) -> str:
    """The text of ``case``'s scenario with ``n`` UGVs (see the module).

    Parameters
    ----------
    case : str
        ``case1`` .. ``case4``.
    n : int
        Number of UGVs.
    max_time : float, optional
        The mission's ``max_time`` (default: the case's).
    seed : int, optional
        The run's seed (default: the case's).
    """
    f = _case(case)
    if seed is not None:
        f["seed"] = int(seed)
    f["name"] = f"{case}_n{n}"
    f["description"] = f"{case}'s path with {n} UGVs (team-size sweep)."
    f["system"] = str(ROOT / "models" / "field_team.yaml")
    f["parameters"] = {"n_ugv": n}
    f["ugvs"] = [
        {"instance": f"ugv{k + 1}", "start": [x, y, _heading(f["mission"]["path"])]}
        for k, (x, y) in enumerate(ugv_starts(case, n))
    ]
    if max_time is not None:
        f["mission"]["max_time"] = float(max_time)
    if f["world"].get("cubes"):
        f["map"] = {**f.get("map", {}), "inflation": ROUTE_CLEARANCE}
    return yaml.safe_dump(f, sort_keys=False)


def _tangent(path: dict) -> tuple[float, float]:
    a = math.radians(_heading(path))
    return math.cos(a), math.sin(a)


def _heading(path: dict) -> float:
    """The path's direction at its start (degrees): the UGVs face along it."""
    if path["kind"] == "circle":
        a = path["start_deg"] + (90.0 if path.get("direction", "ccw") == "ccw" else -90.0)
        return round(a, 6)
    (sx, sy), (ex, ey) = path["start"], path["end"]
    return round(math.degrees(math.atan2(ey - sy, ex - sx)), 6)
