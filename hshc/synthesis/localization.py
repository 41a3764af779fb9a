"""Supervisor localization of a synthesis result: one local controller per robot.

``hshc synth SYSTEM --localize`` splits every supervisor into local controllers
(:func:`hshc.des.localize`, Cai & Wonham 2010), one per robot instance of the
supervisor's local plant: the robot's controllable events are those of its plant
component, and its local controller enables and disables only them.  The other robots'
events a local controller changes state on are the ones the robot must be told of
(:attr:`RobotNeeds.hears`).  Everything here is deterministic (supervisor order, then
the system's instance order).

References
----------
K. Cai and W. M. Wonham, "Supervisor localization: a top-down approach to distributed
control of discrete-event systems", IEEE Trans. Autom. Control 55(3), 605-618, 2010.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from hshc.des import Automaton, LocalController, is_control_equivalent, localize
from hshc.des.control import SUPREDUCE_MAX_STATES

from .results import MonolithicResult, SynthesisResult

__all__ = [
    "LOCALIZE_MAX_PLANT",
    "Localization",
    "RobotNeeds",
    "RobotObservation",
    "localize_result",
    "observation_plan",
    "robot_needs",
    "local_stem",
]

#: Localization explores the supervisor's plant explicitly (and the plant under all
#: local controllers, for control equivalence) up to this many local-plant states
#: (product of the component sizes); above, it reads the control data and decides
#: control equivalence on BDDs (:func:`hshc.des.localize` with ``symbolic=True``).  The
#: paper team's largest local plant is 5 * 4**n_ugv states: explicit up to n_ugv = 6.
LOCALIZE_MAX_PLANT = 25_000


@dataclass(frozen=True)
class Localization:
    """The local controllers of one supervisor.

    Attributes
    ----------
    supervisor : str
        The supervisor's name (``S_A1``).
    plant : str
        The name of its plant in the log (``G_SUB_A1``, ``PLANT``).
    controllers : tuple of LocalController
        One per robot of its local plant, in the system's instance order.
    equivalent : bool or None
        Whether the plant under the local controllers has the supervisor's closed and
        marked language (:func:`hshc.des.is_control_equivalent`); ``None`` if skipped.
    skipped : str or None
        Why the supervisor was not localized (e.g. computed on a symmetry quotient).
    """

    supervisor: str
    plant: str
    controllers: tuple[LocalController, ...]
    equivalent: bool | None
    skipped: str | None = None


@dataclass(frozen=True)
class RobotNeeds:
    """What one robot's local controllers must hear from the other robots.

    Attributes
    ----------
    robot : str
        The robot (instance) name.
    hears : dict of str to tuple of str
        Other robot -> its events that some local controller of this robot changes
        state on (sorted by the other robot's event order), other robots in instance
        order.  Events of no robot (none here: every event is a component's) are
        listed under ``""``.
    """

    robot: str
    hears: dict[str, tuple[str, ...]]


@dataclass(frozen=True)
class RobotObservation:
    """What one robot hears from the others and over which link, against what its local
    controllers need.

    Attributes
    ----------
    robot : str
    declared : bool
        The system's ``observation`` names the robot; otherwise it hears what it needs,
        over the radio.
    hears : dict of str to str
        Team event -> link (``radio``, ``direct``): what the robot receives.
    missing : tuple of str
        Events its local controllers change state on that it does not hear (declared
        robots only): the local controllers cannot run with this observation.
    unobservable : tuple of str
        Events it needs that are declared ``observable: false``: no robot can send them.
    unused : tuple of str
        Events it is declared to hear that no local controller of it needs.
    """

    robot: str
    declared: bool
    hears: dict[str, str]
    missing: tuple[str, ...] = ()
    unobservable: tuple[str, ...] = ()
    unused: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """It hears every event it needs, and each can be heard."""
        return not self.missing and not self.unobservable


def observation_plan(res: SynthesisResult, locs: list[Localization]) -> list[RobotObservation]:
    """Per robot, the events it receives (the system's ``observation``, else what its
    local controllers need over the radio) checked against what they need.

    Parameters
    ----------
    res : SynthesisResult
        The synthesis result (its :attr:`~SynthesisResult.observation` is the system's).
    locs : list of Localization
        Its localization (:func:`localize_result`).

    Returns
    -------
    list of RobotObservation
        One per component of ``res``, in instance order.
    """
    hidden = {
        e
        for comp in res.components
        for e, o in zip(comp.events, comp.observable, strict=True)
        if not o
    }
    out = []
    for need in robot_needs(res, locs):
        needed = [e for evs in need.hears.values() for e in evs]
        declared = res.observation.get(need.robot)
        if declared is None:
            hears = {e: "radio" for e in needed if e not in hidden}
            missing: tuple[str, ...] = ()
            unused: tuple[str, ...] = ()
        else:
            hears = dict(declared)
            missing = tuple(e for e in needed if e not in hears and e not in hidden)
            unused = tuple(e for e in hears if e not in needed)
        bad = tuple(e for e in needed if e in hidden)
        out.append(RobotObservation(need.robot, declared is not None, hears, missing, bad, unused))
    return out


def local_stem(supervisor: str, robot: str) -> str:
    """File stem (and automaton name) of a robot's local controller: ``S_A1__uav``.

    Parameters
    ----------
    supervisor : str
        The supervisor's name.
    robot : str
        The robot's name.
    """
    return f"{supervisor}__{robot}"


def _targets(res: SynthesisResult) -> list[tuple[Automaton, str, list[str], str | None]]:
    """(supervisor, plant name, robots of its plant, why skipped) per supervisor."""
    if isinstance(res, MonolithicResult):
        return [(res.centralized, "PLANT", [c.name for c in res.components], None)]
    out = []
    for r in res.specs:
        why = None
        if getattr(r, "on_quotient", False):
            why = "computed on the symmetry quotient (its events are not the team's)"
        out.append((r.supervisor, "G_SUB_" + r.s_name[2:], list(r.local_plant), why))
    return out


def localize_result(
    res: SynthesisResult, progress: Callable[[str], None] | None = None
) -> list[Localization]:
    """Localize every supervisor of a synthesis result, one controller per robot.

    Parameters
    ----------
    res : SynthesisResult
        A result of :func:`hshc.synthesis.synthesize` (or :func:`~hshc.synthesis.quick`).
    progress : callable, optional
        Called with a short message before each supervisor.

    Returns
    -------
    list of Localization
        One per supervisor written by ``hshc synth``, in the same order.

    Notes
    -----
    A supervisor's plant is its local plant (Algorithm 1's ``G_sub``; the whole plant
    for a monolithic run); each component of it is one agent whose controllable events
    are the component's.  Supervisors computed on a symmetry quotient, larger than
    :data:`~hshc.des.control.SUPREDUCE_MAX_STATES` states, or empty are skipped, with
    the reason in :attr:`Localization.skipped`; one whose plant has more than
    :data:`LOCALIZE_MAX_PLANT` states is localized on BDDs.

    References
    ----------
    K. Cai and W. M. Wonham, IEEE TAC 55(3), 2010.

    Examples
    --------
    >>> from hshc.synthesis import quick
    >>> M1 = Automaton.from_lists("M1", ["I", "W"], ["a1", "b1"],
    ...     [("I", "a1", "W"), ("W", "b1", "I")], "I", ["I"], ["a1"])
    >>> M2 = Automaton.from_lists("M2", ["I", "W"], ["a2", "b2"],
    ...     [("I", "a2", "W"), ("W", "b2", "I")], "I", ["I"], ["a2"])
    >>> B = Automaton.from_lists("B", ["0", "1"], ["b1", "a2"],
    ...     [("0", "b1", "1"), ("1", "a2", "0")], "0", ["0"], ["a2"])
    >>> [loc] = localize_result(quick([M1, M2], [B]))
    >>> [(c.agent, c.size, c.must_hear) for c in loc.controllers], loc.equivalent
    ([('M1', (2, 3), ('a2',)), ('M2', (2, 2), ('b1',))], True)
    """
    by_name = {c.name: c for c in res.components}
    out = []
    for S, gname, robots, why in _targets(res):
        if why is None and S.is_empty:
            why = "empty supervisor"
        if why is None and S.n_states > SUPREDUCE_MAX_STATES:
            why = f"{S.n_states:,} states, above localize's limit of {SUPREDUCE_MAX_STATES:,}"
        space = math.prod(max(by_name[r].n_states, 1) for r in robots)
        if why is not None:
            out.append(Localization(S.name, gname, (), None, why))
            continue
        big = space > LOCALIZE_MAX_PLANT
        if progress is not None:
            progress(
                f"localizing {S.name} ({S.n_states} states) for {', '.join(robots)}"
                + (f" on BDDs (plant of {space:,} states)" if big else "")
            )
        plant = [by_name[r] for r in robots]
        agents = {c.name: c.events for c in plant}
        locs = localize(plant, S, agents, name=local_stem(S.name, "{agent}"), symbolic=big)
        ok = is_control_equivalent(plant, S, locs.values(), symbolic=big)
        out.append(Localization(S.name, gname, tuple(locs.values()), ok))
    return out


def robot_needs(res: SynthesisResult, locs: list[Localization]) -> list[RobotNeeds]:
    """Per robot of the system, the other robots' events its local controllers hear.

    Parameters
    ----------
    res : SynthesisResult
        The synthesis result.
    locs : list of Localization
        Its localization (:func:`localize_result`).

    Returns
    -------
    list of RobotNeeds
        One per component of ``res``, in instance order.
    """
    owner: dict[str, str] = {}
    for comp in res.components:
        for e in comp.events:
            owner.setdefault(e, comp.name)
    order = {e: i for comp in res.components for i, e in enumerate(comp.events)}
    rank = {comp.name: i for i, comp in enumerate(res.components)}
    heard: dict[str, set[str]] = {comp.name: set() for comp in res.components}
    for loc in locs:
        for c in loc.controllers:
            heard.setdefault(c.agent, set()).update(c.must_hear)
    out = []
    for robot, evs in heard.items():
        by: dict[str, list[str]] = {}
        for e in evs:
            by.setdefault(owner.get(e, ""), []).append(e)
        hears = {
            o: tuple(sorted(v, key=lambda e: (order.get(e, 0), e)))
            for o, v in sorted(by.items(), key=lambda kv: (rank.get(kv[0], -1), kv[0]))
        }
        out.append(RobotNeeds(robot, hears))
    return out
