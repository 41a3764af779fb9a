"""The team's bodies, built from the scenario's robots and missions.

Each robot of the scenario gets the body its ``body:`` (or its model's controllers)
names, from :data:`BODY_KINDS`: a ``quadrotor`` flies its own survey strip or holds its
station, the ``unicycle`` robots of one ``path`` or ``waypoints`` mission form one
group (:class:`~hshc.sim.robots.agents.UnicycleTeam`: the group's route, target and formation),
and a ``static`` body stands where it is put.  Which robot is which body comes from the
scenario and the models only, never from a name or a position in a list.
"""

from __future__ import annotations

from dataclasses import dataclass

from hshc.sim.robots.agents import Quadrotor3D, Station, UnicycleTeam
from hshc.sim.world.scene import World

__all__ = ["Fleet", "BODY_KINDS", "KIND_LABELS"]

#: Body kind -> the class that builds it (a unicycle group is built per mission).
BODY_KINDS: dict[str, type] = {
    "quadrotor": Quadrotor3D,
    "unicycle": UnicycleTeam,
    "static": Station,
}

#: Body kind -> the label outputs colour and group robots by.
KIND_LABELS: dict[str, str] = {"quadrotor": "uav", "unicycle": "ugv", "static": "station"}


@dataclass
class Fleet:
    """The bodies of one run.

    Attributes
    ----------
    uavs : list of Quadrotor3D
        Flying robots, in the scenario's order.
    groups : list of UnicycleTeam
        One per ``path`` / ``waypoints`` mission, in the missions' order.
    stations : list of Station
        Static bodies.
    """

    uavs: list[Quadrotor3D]
    groups: list[UnicycleTeam]
    stations: list[Station]

    @classmethod
    def build(cls, scn, world: World) -> Fleet:
        """Create every robot's body in ``world``.

        Parameters
        ----------
        scn : Scenario
        world : World
        """
        team, hy = scn.team, scn.system.hybrid
        uavs = []
        for name in team.names("quadrotor"):
            m = team.mission_of(name)
            strip = (m.robots.index(name), len(m.robots)) if m is not None else (0, 1)
            uavs.append(Quadrotor3D(scn, world, name, hy[name], strip))
        groups, color = [], 0
        for m in team.missions:
            if m.kind in ("path", "waypoints"):
                names = list(m.robots)
                groups.append(UnicycleTeam(scn, world, names, [hy[n] for n in names], color))
                color += len(names)
        stations = [Station(scn, world, n, hy[n]) for n in team.names("static")]
        return cls(uavs, groups, stations)

    @property
    def ugv_names(self) -> list[str]:
        """Every unicycle robot, group by group."""
        return [n for g in self.groups for n in g.names]

    @property
    def names(self) -> list[str]:
        """Every robot with a body: flying, then ground groups, then stations."""
        return [*(u.name for u in self.uavs), *self.ugv_names, *(s.name for s in self.stations)]

    @property
    def hubs(self) -> list[str]:
        """The relays of the radio graph: the flying robots."""
        return [u.name for u in self.uavs]

    def body_ids(self) -> list[int]:
        """PyBullet ids of the robots' bodies, in :attr:`names` order."""
        return [
            *(u.body.id for u in self.uavs),
            *(b.id for g in self.groups for b in g.bodies),
            *(s.body.id for s in self.stations),
        ]

    def positions(self) -> list[tuple[float, float, float]]:
        """Every robot's position (x, y, z), in :attr:`names` order."""
        return [
            *(u.pos for u in self.uavs),
            *((x, y, 0.0) for g in self.groups for x, y, _ in g.pose),
            *(s.pos for s in self.stations),
        ]

    def kinds(self) -> dict[str, str]:
        """Robot -> its kind label (:data:`KIND_LABELS`)."""
        return {
            **{u.name: "uav" for u in self.uavs},
            **{n: "ugv" for n in self.ugv_names},
            **{s.name: "station" for s in self.stations},
        }
