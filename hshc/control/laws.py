"""The control laws of one controller, built from a model's flow parameters.

One place builds them, so that what the simulator runs and what ``hshc validate`` checks
are the same objects: :func:`drive_laws` for the ``drive`` controller of a unicycle group
(the look-ahead tracker, the formation potential and the swarm controller with its
obstacle potential and tracking PID), :func:`quadrotor_laws` for the ``quadrotor``
controller of a UAV (its virtual point's swarm law at cruise and at landing speed).  A
parameter a law refuses raises :class:`~hshc.control.errors.ControlParameterError`
naming it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from hshc.control.potentials import FormationPotential, ObstaclePotential
from hshc.control.swarm import PIDGains, SwarmController
from hshc.control.ugv import DiffDriveParams, UnicycleTracker

__all__ = ["DriveLaws", "QuadrotorLaws", "drive_laws", "quadrotor_laws"]


@dataclass(frozen=True)
class DriveLaws:
    """The laws of a group's ``drive`` controller."""

    params: DiffDriveParams
    tracker: UnicycleTracker
    formation: FormationPotential
    swarm: SwarmController
    spacing: float
    band: tuple[float, float]


def drive_laws(prm: Mapping[str, float], formation_range: float) -> DriveLaws:
    """Build the ``drive`` controller's laws from its flow parameters.

    Parameters
    ----------
    prm : mapping of str to float
        The flow's parameters (``speed_limit``, ``tracking_gain``, ..., as in
        :data:`hshc.control.registry.CONTROLLERS`); missing ones take the defaults.
    formation_range : float
        The scenario's ``comm.formation_range`` (the swarm's neighbour range).

    Raises
    ------
    ControlParameterError
        A parameter a law refuses (a gain that is not positive, a band that does not
        hold the spacing, ...).

    Examples
    --------
    >>> drive_laws({"speed_limit": 0.5}, 1.5).band
    (0.9, 1.1)
    >>> drive_laws({"formation_gain": 0.0}, 1.5)
    Traceback (most recent call last):
    ...
    hshc.control.errors.ControlParameterError: gain must be > 0, got 0.0
    """
    spacing = prm.get("spacing", 1.0)
    band = (prm.get("spacing_min", 0.9), prm.get("spacing_max", 1.1))
    v_max = prm.get("speed_limit", 0.5)
    params = DiffDriveParams(max_linear=v_max)
    tracker = UnicycleTracker(
        params, lookahead=prm.get("lookahead", 0.15), gain=prm.get("heading_gain", 1.5)
    )
    formation = FormationPotential(spacing, *band, gain=prm.get("formation_gain", 0.01))
    swarm = SwarmController(
        formation,
        ObstaclePotential(prm.get("obstacle_range", 1.0), prm.get("obstacle_gain", 0.08)),
        PIDGains(
            kp=prm.get("tracking_gain", 1.5),
            ki=prm.get("tracking_integral", 0.2),
            kp_ramp=prm.get("tracking_ramp", 0.0),
        ),
        comm_range=formation_range,
        max_speed=v_max,
        max_tracking_speed=v_max,
        shape_gain=prm.get("shape_gain", 1.0),
        shape_cap=prm.get("shape_speed", math.inf),
        hull_guard=prm.get("hull_guard", 0.0),
    )
    return DriveLaws(params, tracker, formation, swarm, spacing, band)


@dataclass(frozen=True)
class QuadrotorLaws:
    """The laws of a UAV's ``quadrotor`` controller: the virtual point's swarm law at
    the cruise speed limit and at the landing speed (keyed by the speed)."""

    cruise_height: float
    speed: float
    landing_speed: float
    laws: dict[float, SwarmController]


def quadrotor_laws(prm: Mapping[str, float]) -> QuadrotorLaws:
    """Build the ``quadrotor`` controller's laws from its flow parameters.

    Parameters
    ----------
    prm : mapping of str to float
        ``cruise_height``, ``speed_limit``, ``landing_speed``, ``tracking_gain``,
        ``obstacle_range``, ``obstacle_gain``; missing ones take the defaults.

    Raises
    ------
    ControlParameterError
        A parameter a law refuses (a speed or a gain that is not positive).

    Examples
    --------
    >>> sorted(quadrotor_laws({}).laws)
    [0.8, 2.0]
    >>> quadrotor_laws({"landing_speed": 0.0})
    Traceback (most recent call last):
    ...
    hshc.control.errors.ControlParameterError: max_speed must be > 0, got 0.0
    """
    speed, land = prm.get("speed_limit", 2.0), prm.get("landing_speed", 0.8)
    obstacle = ObstaclePotential(prm.get("obstacle_range", 1.5), prm.get("obstacle_gain", 0.2))
    pid = PIDGains(kp=prm.get("tracking_gain", 1.5), ki=0.0)
    far = FormationPotential(1.0, 0.5, 2.0)  # a single VP: no formation pairs
    laws = {
        v: SwarmController(far, obstacle, pid, comm_range=2.0, max_speed=v, max_tracking_speed=v)
        for v in (speed, land)
    }
    return QuadrotorLaws(prm.get("cruise_height", 3.0), speed, land, laws)
