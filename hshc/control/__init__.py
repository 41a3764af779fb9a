"""Continuous low-level control of Sec. 2 (numpy/scipy only, no simulator import).

:mod:`~hshc.control.quadrotor` (UAV model, mixer, cascaded controller),
:mod:`~hshc.control.ugv` (unicycle, differential drive, VP tracking),
:mod:`~hshc.control.potentials` and :mod:`~hshc.control.swarm` (distributed swarm
control of virtual points) and :mod:`~hshc.control.planning` (occupancy grids, A*,
path following).  See ``docs/control.md`` for the equations and measured numbers.
"""

from hshc.control.errors import (
    ControlError,
    ControlParameterError,
    ControlShapeError,
    PlanningError,
)
from hshc.control.planning import (
    OccupancyGrid,
    PathFollower,
    astar,
    astar_cells,
    path_length,
    resample,
    segment_free,
    shortcut,
)
from hshc.control.potentials import (
    FormationPotential,
    ObstaclePotential,
    formation_field,
    obstacle_clearance,
    obstacle_field,
)
from hshc.control.quadrotor import (
    QuadrotorController,
    QuadrotorGains,
    QuadrotorParams,
    hover_rotor_speed,
    hover_state,
    mix,
    mixer_matrix,
    quadrotor_derivatives,
    rk4_step,
    rotor_loads_flu,
    state_from_enu,
    state_to_enu,
    unmix,
)
from hshc.control.swarm import PIDGains, SwarmController, neighbours
from hshc.control.ugv import (
    DiffDriveParams,
    UnicycleTracker,
    body_velocity,
    unicycle_derivatives,
    unicycle_step,
    wheel_speeds,
)

__all__ = [
    "ControlError",
    "ControlParameterError",
    "ControlShapeError",
    "PlanningError",
    "OccupancyGrid",
    "PathFollower",
    "astar",
    "astar_cells",
    "path_length",
    "resample",
    "segment_free",
    "shortcut",
    "FormationPotential",
    "ObstaclePotential",
    "formation_field",
    "obstacle_clearance",
    "obstacle_field",
    "QuadrotorController",
    "QuadrotorGains",
    "QuadrotorParams",
    "hover_rotor_speed",
    "hover_state",
    "mix",
    "mixer_matrix",
    "quadrotor_derivatives",
    "rk4_step",
    "rotor_loads_flu",
    "state_from_enu",
    "state_to_enu",
    "unmix",
    "PIDGains",
    "SwarmController",
    "neighbours",
    "DiffDriveParams",
    "UnicycleTracker",
    "body_velocity",
    "unicycle_derivatives",
    "unicycle_step",
    "wheel_speeds",
]
