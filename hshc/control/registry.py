"""The controllers and control terms a model may name, by body kind.

A hybrid model's mode declares ``flow: {controller: NAME, terms: [...], params: {...}}``
and a controllable event ``control: [...]`` (Sec. 4.2: controllable events are control
inputs).  This registry is the vocabulary: which controller drives which kind of body,
which terms of the VP law ``d' = u^u + u^f + u^o`` it can run, and which parameters it
reads.  The scenario loader checks every model against it, so a model that names a
controller the simulator does not have is a located error, not a surprise at run time.

Examples
--------
>>> CONTROLLERS["drive"].body, sorted(CONTROLLERS["drive"].terms)[:2]
('unicycle', ['u_formation', 'u_obstacle'])
>>> TERMS["u_station"]
"u^u towards the mission route's current point (the route does not advance)"
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Controller", "CONTROLLERS", "TERMS", "REFERENCE_TERMS", "BODIES"]

#: Control terms of the VP law and what each one is.
TERMS: dict[str, str] = {
    "u_tracking": "u^u (PID) towards a target moving along the mission route, with "
    "feed-forward of its velocity",
    "u_station": "u^u towards the mission route's current point (the route does not advance)",
    "u_home": "u^u towards the home point at cruise height",
    "u_descend": "u^u straight down to the ground at landing speed",
    "u_formation": "u^f, the formation potential Phi^f over the neighbours N_i",
    "u_obstacle": "u^o, the obstacle potential Phi^o of the nearest obstacle in range",
}

#: Terms that set the target of u^u; when several are active the first listed here wins.
REFERENCE_TERMS: tuple[str, ...] = ("u_tracking", "u_station", "u_home", "u_descend")

#: Body kinds a scenario's ``robots:`` may give, and what each one is.
BODIES: dict[str, str] = {
    "quadrotor": "a quadrotor UAV (rotor thrust, cascaded position/attitude loops)",
    "unicycle": "a differential-drive UGV (wheel speeds from a look-ahead tracker)",
    "static": "a fixed station: a sensor post or a mast (it does not move)",
}


@dataclass(frozen=True)
class Controller:
    """A low-level controller: the body it drives, the terms it runs, its parameters."""

    body: str
    terms: frozenset[str]
    params: tuple[str, ...]
    description: str


CONTROLLERS: dict[str, Controller] = {
    "motors_off": Controller(
        "quadrotor", frozenset(), (), "no rotor thrust; the VP rests at the body"
    ),
    "quadrotor": Controller(
        "quadrotor",
        frozenset({"u_tracking", "u_station", "u_home", "u_descend", "u_obstacle"}),
        (
            "cruise_height",
            "speed_limit",
            "tracking_gain",
            "obstacle_range",
            "obstacle_gain",
            "landing_speed",
        ),
        "VP law -> cascaded position/attitude loops -> rotor speeds; with no term the VP "
        "holds still (a body resting on the ground idles its rotors)",
    ),
    "station": Controller(
        "static", frozenset(), (), "nothing to drive: the station stands where it was put"
    ),
    "park": Controller("unicycle", frozenset(), (), "wheels stopped; the VP rests"),
    "drive": Controller(
        "unicycle",
        frozenset({"u_tracking", "u_station", "u_formation", "u_obstacle"}),
        (
            "speed_limit",
            "tracking_gain",
            "tracking_integral",
            "spacing",
            "spacing_min",
            "spacing_max",
            "formation_gain",
            "obstacle_range",
            "obstacle_gain",
            "lookahead",
            "heading_gain",
        ),
        "VP law -> look-ahead unicycle tracker -> wheel speeds; with no term the VP holds "
        "still and the UGV stops at it",
    ),
}
