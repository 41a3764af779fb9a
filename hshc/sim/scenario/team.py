"""The robots of a scenario and their missions (:class:`Team`), from ``robots:`` /
``missions:`` or desugared from ``uav:`` / ``ugvs:``; the body of each robot; the robot
each fault subplant belongs to (:func:`attached_hosts`, the one rule for it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hshc.control.registry import CONTROLLERS
from hshc.model import System

from .schema import (
    FormationDecl,
    HoldMission,
    PathMission,
    RobotDecl,
    ScenarioFile,
    SurveyMission,
    WaypointsMission,
)

__all__ = ["Team", "Mission", "model_body", "attached_hosts"]

Mission = SurveyMission | PathMission | WaypointsMission | HoldMission


@dataclass(frozen=True)
class Team:
    """The robots of a scenario and their missions, as declared (``robots:`` /
    ``missions:``) or desugared from ``uav:`` / ``ugvs:``.

    Attributes
    ----------
    robots : tuple of RobotDecl
        Every robot with a body, in the file's order.
    missions : tuple
        The missions (survey, path, waypoints, hold).
    where : dict
        Robot instance or ``("mission", k)`` -> the key path of its declaration in the
        file (for located errors).
    """

    robots: tuple[RobotDecl, ...]
    missions: tuple[Mission, ...]
    where: dict[Any, tuple]

    def body(self, name: str) -> str:
        """The body kind of robot ``name``.

        Parameters
        ----------
        name : str
        """
        for r in self.robots:
            if r.instance == name:
                return r.body or ""
        raise KeyError(name)

    def mission_of(self, name: str) -> Mission | None:
        """The mission robot ``name`` takes part in (None: it has none).

        Parameters
        ----------
        name : str
        """
        for m in self.missions:
            if name in m.robots:
                return m
        return None

    def names(self, body: str | None = None) -> list[str]:
        """The robots (of one body kind), in the file's order.

        Parameters
        ----------
        body : str, optional
        """
        return [r.instance for r in self.robots if body is None or r.body == body]


def _sugar(f: ScenarioFile) -> Team:
    """``uav:`` / ``ugvs:`` / ``mission.path`` as robots and missions."""
    u, ugvs, path = f.uav, f.ugvs or [], f.mission.path
    if u is None or path is None:  # _check_style refuses such a file first
        raise ValueError("the uav:/ugvs: sugar needs uav:, ugvs: and mission.path")
    robots = [
        RobotDecl(instance=u.instance, body="quadrotor", start=u.start, vehicle=u.vehicle),
        *(RobotDecl(instance=g.instance, body="unicycle", start=g.start) for g in ugvs),
    ]
    where: dict[Any, tuple] = {u.instance: ("uav",)}
    where.update({g.instance: ("ugvs", i) for i, g in enumerate(ugvs)})
    survey = SurveyMission(
        kind="survey",
        robots=[u.instance],
        spacing=u.survey_spacing,
        speed=u.speed,
        hold=None if u.hover is None else [u.hover],
    )
    m = f.mission
    route = PathMission(
        kind="path",
        robots=[g.instance for g in ugvs],
        path=path,
        waypoint_spacing=m.waypoint_spacing,
        speed=m.ugv_speed,
        formation=FormationDecl(shape=m.formation),
    )
    where[("mission", 0)], where[("mission", 1)] = ("uav",), ("mission", "path")
    return Team(tuple(robots), (survey, route), where)


def _team(f: ScenarioFile, system: System | None) -> Team:
    """The scenario's robots and missions; bodies not given are the models' (the body the
    controllers of the instance's hybrid model drive)."""
    if f.robots is None:
        team = _sugar(f)
    else:
        where: dict[Any, tuple] = {r.instance: ("robots", i) for i, r in enumerate(f.robots)}
        where.update({("mission", k): ("missions", k) for k in range(len(f.missions or ()))})
        team = Team(tuple(f.robots), tuple(f.missions or ()), where)
    if system is None:
        return team
    robots = tuple(
        r if r.body is not None else r.model_copy(update={"body": model_body(system, r.instance)})
        for r in team.robots
    )
    return Team(robots, team.missions, team.where)


def model_body(system: System, instance: str) -> str | None:
    """The body kind the controllers of ``instance``'s hybrid model drive (None: no
    model, its modes name no known controller, or controllers of different bodies).

    Parameters
    ----------
    system : System
    instance : str
    """
    hy = system.hybrid.get(instance)
    if hy is None:
        return None
    bodies = {
        CONTROLLERS[st.flow.controller].body
        for st in hy.file.states
        if st.flow is not None and st.flow.controller in CONTROLLERS
    }
    # controllers of different bodies: no body follows (the model check says which mode)
    return bodies.pop() if len(bodies) == 1 else None


def attached_hosts(system: System) -> dict[str, str]:
    """Instances without a body -> the robot they are attached to.

    A hybrid model none of whose modes declares a flow is a subplant (a fault automaton)
    of the robot whose instance name its own starts with: ``ugv1_faults`` -> ``ugv1``.
    It reads that robot's quantities and drives nothing.

    Parameters
    ----------
    system : System
    """
    out = {}
    for n in system.instances:
        hy = system.hybrid.get(n)
        if hy is not None and hy.file.states and all(st.flow is None for st in hy.file.states):
            out[n] = n.rsplit("_", 1)[0] if "_" in n else ""
    return out
