"""Faults injected into a run (scenario ``faults:``), seeded from the run's seed.

Each entry names a ``kind``, the ``robot`` it hits (an instance, or ``all``), and either a
start time ``at`` or a ``rate`` (onsets per minute of simulated time, a Poisson process),
with a ``duration`` (None: permanent) and a ``magnitude`` whose unit depends on the kind:

==================  ===============================================  =====================
kind                effect                                           magnitude
==================  ===============================================  =====================
lidar_failure       the lidar stops returning; ``lidar.ok`` false     --
                    (an uncontrollable event of the fault subplant)
link_loss           the robot's radio is dead; ``radio.ok`` false     --
                    (an uncontrollable event of the fault subplant)
lidar_dropout       no returns, undetected (a disturbance)           --
lidar_noise         extra range noise                                std. dev., m
packet_loss         each tick the robot's radio link drops           probability
partition           the robot's radio link is down                   --
motor_stuck         a UGV's wheels stop                              --
odometry_drift      measured position drifts                         m/s
wind_gust           horizontal force on the UAV                      N
mission_late        the ground station sends the mission late        --
mission_lost        the mission never arrives                        --
==================  ===============================================  =====================

The fault draws use their own generators (``default_rng([seed, 16, index, target])`` per
fault and robot), never the run's sensor-noise stream, so a scenario without faults runs
exactly as before; each onset is drawn with its direction, so a shorter run (``--max-time``)
has the same faults up to its end as the whole run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

__all__ = ["FAULT_KINDS", "FaultDecl", "FaultPlan", "Window"]

FAULT_KINDS = (
    "lidar_failure",
    "link_loss",
    "lidar_dropout",
    "lidar_noise",
    "packet_loss",
    "partition",
    "motor_stuck",
    "odometry_drift",
    "wind_gust",
    "mission_late",
    "mission_lost",
)
#: kinds that act on a UGV body only, and on the UAV only
UGV_ONLY = frozenset({"motor_stuck"})
UAV_ONLY = frozenset({"wind_gust"})

Num = Annotated[float, Field(allow_inf_nan=False)]


class FaultDecl(BaseModel):
    """One fault of a scenario's ``faults:`` list."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    kind: Literal[FAULT_KINDS] = Field(description="What fails (see hshc.sim.world.faults).")  # type: ignore[valid-type]
    robot: str = Field("all", description="Instance it hits, or 'all'.")
    at: Num | None = Field(None, ge=0, description="Onset time, s (or give 'rate').")
    rate: Num | None = Field(
        None, gt=0, description="Onsets per minute (Poisson), instead of 'at'."
    )
    duration: Num | None = Field(
        None, gt=0, description="How long it lasts, s (default: to the end of the run)."
    )
    magnitude: Num = Field(0.0, ge=0, description="Kind-dependent size (see the table).")


@dataclass(frozen=True)
class Window:
    """A fault active on ``robot`` from ``start`` to ``end`` (s)."""

    kind: str
    robot: str
    start: float
    end: float
    magnitude: float
    direction: float  # radians, for drift and wind


class FaultPlan:
    """The fault windows of one run and their per-tick queries.

    Parameters
    ----------
    faults : sequence of FaultDecl
    robots : sequence of str
        Instances with a body (``all`` expands to them).
    seed : int
        The run's seed.
    horizon : float
        Simulated-time limit of the run (s).

    Examples
    --------
    >>> plan = FaultPlan([FaultDecl(kind="partition", robot="ugv1", at=2.0, duration=1.0)],
    ...                  ["uav", "ugv1"], 0, 10.0)
    >>> plan.active("partition", "ugv1", 2.5), plan.active("partition", "ugv1", 3.5)
    (True, False)
    """

    def __init__(self, faults, robots, seed: int, horizon: float):
        self.windows: list[Window] = []
        self.horizon = horizon
        self._rngs: list[np.random.Generator] = []
        for i, f in enumerate(faults):
            targets = list(robots) if f.robot == "all" else [f.robot]
            for j, r in enumerate(targets):
                rng = np.random.default_rng([int(seed), 16, i, j])
                for start, direction in self._onsets(f, rng, horizon):
                    end = start + f.duration if f.duration is not None else math.inf
                    self.windows.append(Window(f.kind, r, start, end, f.magnitude, direction))
        self.noise = np.random.default_rng([int(seed), 16, 999])
        self._by: dict[tuple[str, str], list[Window]] = {}
        for w in self.windows:
            self._by.setdefault((w.kind, w.robot), []).append(w)

    @staticmethod
    def _onsets(
        f: FaultDecl, rng: np.random.Generator, horizon: float
    ) -> list[tuple[float, float]]:
        """(onset, direction) pairs, drawn in turn: the ones before a horizon do not
        depend on it."""
        if f.rate is None:
            return [(float(f.at if f.at is not None else 0.0), float(rng.uniform(0, 2 * math.pi)))]
        out: list[tuple[float, float]] = []
        t = 0.0
        while True:
            t += float(rng.exponential(60.0 / f.rate))
            direction = float(rng.uniform(0, 2 * math.pi))
            if t >= horizon:
                return out
            out.append((round(t, 3), direction))

    def __bool__(self) -> bool:
        return bool(self.windows)

    def window(self, kind: str, robot: str, t: float) -> Window | None:
        """The window of ``kind`` active on ``robot`` at ``t`` (the first one), or None.

        Parameters
        ----------
        kind : str
        robot : str
            The robot's name.
        t : float
        """
        for w in self._by.get((kind, robot), ()):
            if w.start <= t < w.end:
                return w
        return None

    def active(self, kind: str, robot: str, t: float) -> bool:
        """Whether ``kind`` acts on ``robot`` at ``t``.

        Parameters
        ----------
        kind : str
        robot : str
            The robot's name.
        t : float
        """
        return self.window(kind, robot, t) is not None

    def pending(self, t: float) -> bool:
        """Whether a fault starts or ends after ``t`` (within the run): the situation can
        still change, so a team at rest is not stalled yet.

        Parameters
        ----------
        t : float
        """
        return any(w.start > t or t < w.end < self.horizon for w in self.windows)

    def drift(self, robot: str, t: float) -> tuple[float, float]:
        """Accumulated odometry offset (m) of ``robot`` at ``t``.

        Parameters
        ----------
        robot : str
            The robot's name.
        t : float
        """
        ox = oy = 0.0
        for w in self._by.get(("odometry_drift", robot), ()):
            if t > w.start:
                d = w.magnitude * (min(t, w.end) - w.start)
                ox += d * math.cos(w.direction)
                oy += d * math.sin(w.direction)
        return ox, oy

    def mission_time(self, robot: str) -> float | None:
        """When the ground station sends ``robot`` its mission (None: never).

        Parameters
        ----------
        robot : str
            The robot's name.
        """
        if self._by.get(("mission_lost", robot)):
            return None
        late = self._by.get(("mission_late", robot))
        return min(w.start for w in late) if late else 0.0

    def log(self) -> list[dict]:
        """The windows, for summary.json (sorted; ``end`` None when permanent)."""
        return [
            {
                "kind": w.kind,
                "robot": w.robot,
                "start_s": round(w.start, 3),
                "end_s": None if math.isinf(w.end) else round(w.end, 3),
                "magnitude": w.magnitude,
            }
            for w in sorted(self.windows, key=lambda w: (w.start, w.robot, w.kind))
        ]
