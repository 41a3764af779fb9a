"""What the simulator measures for a model's variables and signals, and the mission life cycle.

A hybrid model names, for every variable and signal, the quantity it is (``source``):
``body.*`` and ``vp.*`` from the physics and the VP law, ``lidar.min_range`` from the
sensors, ``network.connected`` from the radio, ``lidar.ok`` and ``radio.ok`` from the
robot's health (false after an injected failure, :mod:`hshc.sim.world.faults`), ``mission.*``
from the robot's mission life cycle, ``control.active`` from the active control terms, and
``clock`` for a clock.  :data:`SOURCES` is the vocabulary per body kind; the scenario
loader rejects a source the body does not provide.

The life cycle of one robot's mission (:class:`Mission`) is advanced only by executed
events whose model declares an ``effect``::

    offered --receive--> received --start--> active --finish--> finished --clear--> cleared

Examples
--------
>>> m = Mission()
>>> m.offer(); m.state, m.flags()["mission.uploaded"]
('offered', True)
>>> m.apply("mission.receive"), m.apply("mission.receive"), m.state
(True, False, 'received')
"""

from __future__ import annotations

__all__ = ["SOURCES", "BODY_EFFECTS", "Mission", "MISSION_STEPS"]

_COMMON = (
    "body.x",
    "body.y",
    "body.vx",
    "body.vy",
    "body.yaw",
    "body.speed",
    "body.yaw_rate",
    "vp.x",
    "vp.y",
    "vp.vx",
    "vp.vy",
    "lidar.min_range",
    "mission.uploaded",
    "mission.loaded",
    "mission.active",
    "mission.finished",
    "mission.goal_distance",
    "network.connected",
    "control.active",
    "clock",
    "lidar.ok",
    "radio.ok",
)

#: A ground robot's route recovery (:class:`hshc.sim.robots.agents.UnicycleTeam`): it runs
#: the obstacle term; seconds since it last came closer to its route's end; on a detour.
_ROUTE = ("route.avoiding", "route.progress_age", "route.detour")

#: Effects that act on the robot's body (the one a subplant is attached to), not on its
#: mission: ``route.replan`` plans a detour on the map the robot holds.
BODY_EFFECTS = frozenset({"route.replan"})

#: Sources each body kind provides.
SOURCES: dict[str, frozenset[str]] = {
    "quadrotor": frozenset((*_COMMON, "body.z", "body.vz", "vp.z", "vp.vz")),
    # drive.ok: the wheels turn as commanded (motor current / encoders; false while stuck);
    # route.*: the robot's progress on its route and its detours (route recovery)
    "unicycle": frozenset((*_COMMON, "drive.ok", *_ROUTE)),
    # a sensor station or a mast: it stands where it is put (no VP, no lidar of its own)
    "static": frozenset(
        (
            "body.x",
            "body.y",
            "mission.uploaded",
            "mission.loaded",
            "mission.active",
            "mission.finished",
            "network.connected",
            "control.active",
            "clock",
            "radio.ok",
        )
    ),
    # a fault subplant attached to a robot (ugv1_faults -> ugv1) reads its host's sources
    "attached": frozenset((*_COMMON, "drive.ok", *_ROUTE)),
}

#: effect -> (states it acts from, state it leads to)
MISSION_STEPS: dict[str, tuple[frozenset[str], str]] = {
    "mission.receive": (frozenset({"offered"}), "received"),
    "mission.start": (frozenset({"received"}), "active"),
    "mission.finish": (frozenset({"active"}), "finished"),
    "mission.clear": (frozenset({"received", "active", "finished"}), "cleared"),
}


class Mission:
    """One robot's mission life cycle (see the module docstring)."""

    __slots__ = ("state", "finished_once")

    def __init__(self) -> None:
        self.state = "none"
        self.finished_once = False

    def offer(self) -> None:
        """The ground station sends a mission (from ``none`` or ``cleared``)."""
        if self.state in ("none", "cleared"):
            self.state = "offered"

    def after(self, effect: str | None) -> str:
        """The state ``effect`` would lead to (unchanged where it does not act).

        Parameters
        ----------
        effect : str | None
        """
        if effect is None or effect in BODY_EFFECTS:
            return self.state
        sources, target = MISSION_STEPS[effect]
        return target if self.state in sources else self.state

    def apply(self, effect: str | None) -> bool:
        """Perform ``effect``; True when the state changed.

        Parameters
        ----------
        effect : str | None
        """
        new = self.after(effect)
        changed = new != self.state
        self.state = new
        if new == "finished":
            self.finished_once = True
        return changed

    def flags(self) -> dict[str, bool]:
        """The boolean ``mission.*`` sources."""
        s = self.state
        return {
            "mission.uploaded": s == "offered",
            "mission.loaded": s == "received",
            "mission.active": s == "active",
            "mission.finished": s == "finished",
        }
