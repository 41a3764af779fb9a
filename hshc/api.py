"""The public Python API of hshc, in one place.

Everything a script or a notebook needs, from YAML files to verified supervisors to a
simulated run, re-exported from the layer that owns it (``docs/architecture.md``):

* models (`hshc.model`): `load_system`, `load_model`, `load_automaton`,
  `validate_path`, `System`, `Spec`, `ModelError`, `Diagnostic`;
* automata (`hshc.des`): `Automaton`, `supcon`, `sync`, `meet`, `trim`, `project`,
  `supreduce`, `is_controllable`, `is_nonblocking`, `nonconflicting`,
  `blocking_witness`;
* synthesis (`hshc.synthesis`): `synthesize`, `runnable_supervisors`,
  `verified_supervisors`, `modular`, `monolithic`, `quick`, `report_text`,
  `output_files`, `write_files`, `SynthesisResult`, `SynthesisError`;
* simulation (`hshc.sim`): `load_scenario`, `simulate`, `write_outputs` (imported when
  first used: they need the ``sim`` extra, PyBullet);
* review (`hshc.review`): `review` (imported when first used);
* errors (`hshc.errors`): `HshcError`, the root of every user error.

Importing this module imports neither PyBullet nor the simulator; ``simulate`` and
``load_scenario`` are looked up on first use.

Examples
--------
A plant and a specification written in Python, and their supremal controllable
sublanguage (Ramadge-Wonham):

>>> from hshc.api import Automaton, supcon, is_controllable
>>> M = Automaton.from_lists("M", ["idle", "busy"], ["start", "finish"],
...     [("idle", "start", "busy"), ("busy", "finish", "idle")], "idle", ["idle"],
...     controllable=["start"])
>>> K = Automaton.from_lists("K", ["idle"], ["start", "finish"], [], "idle", ["idle"])
>>> S = supcon(M, K)
>>> S.n_states, is_controllable(M, S)
(1, True)

A team from YAML (the paper's: one UAV, two UGVs, six specifications), its modular
supervisors, and the check that they may run together:

>>> from pathlib import Path
>>> import hshc
>>> from hshc.api import load_system, synthesize, runnable_supervisors
>>> team = load_system(Path(hshc.__file__).parents[1] / "models" / "field_team.yaml")
>>> team.instances, team.mode
(['uav', 'ugv1', 'ugv2'], 'modular')
>>> result = synthesize(team)
>>> result.nonconflicting
True
>>> [(s.name, s.n_states) for s in runnable_supervisors(result)]
[('S_A1', 5), ('S_A2', 6), ('S_A3', 5), ('S_B1', 4), ('S_B2', 3), ('S_B3', 30)]

A file with a mistake is reported at its line and column, every problem at once:

>>> import tempfile
>>> bad = Path(tempfile.mkdtemp()) / "m.yaml"
>>> _ = bad.write_text("kind: automaton\\nname: M\\nevents: []\\nstates: []\\ntranistions: []\\n")
>>> from hshc.api import validate_path
>>> print(validate_path(bad)[0].message)
unknown key 'tranistions' (did you mean 'transitions'?)

Simulating (needs ``pip install 'hshc[sim]'``)::

    from hshc.api import load_scenario, simulate
    run = simulate(load_scenario("scenarios/case1.yaml"), max_time=20.0)
    print(run.summary["spec_violations"])
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from hshc.des import (
    Automaton,
    blocking_witness,
    is_controllable,
    is_nonblocking,
    meet,
    nonconflicting,
    project,
    supcon,
    supreduce,
    sync,
    trim,
)
from hshc.errors import HshcError
from hshc.model import (
    Diagnostic,
    ModelError,
    Spec,
    System,
    load_automaton,
    load_model,
    load_system,
    validate_path,
)
from hshc.synthesis import (
    SynthesisError,
    SynthesisResult,
    modular,
    monolithic,
    output_files,
    quick,
    report_text,
    runnable_supervisors,
    synthesize,
    verified_supervisors,
    write_files,
)

if TYPE_CHECKING:  # for type checkers and editors; at run time: __getattr__
    from hshc.review import review as review
    from hshc.sim.outputs.files import write_outputs as write_outputs
    from hshc.sim.runner import simulate as simulate
    from hshc.sim.scenario import load_scenario as load_scenario

#: Names looked up on first use: module that owns each (the simulator needs PyBullet).
_LAZY = {
    "load_scenario": "hshc.sim.scenario",
    "simulate": "hshc.sim.runner",
    "write_outputs": "hshc.sim.outputs.files",
    "review": "hshc.review",
}

__all__ = [  # and the names of _LAZY
    "Automaton",
    "Diagnostic",
    "HshcError",
    "ModelError",
    "Spec",
    "SynthesisError",
    "SynthesisResult",
    "System",
    "blocking_witness",
    "is_controllable",
    "is_nonblocking",
    "load_automaton",
    "load_model",
    "load_system",
    "meet",
    "modular",
    "monolithic",
    "nonconflicting",
    "output_files",
    "project",
    "quick",
    "report_text",
    "runnable_supervisors",
    "supcon",
    "supreduce",
    "sync",
    "synthesize",
    "trim",
    "validate_path",
    "verified_supervisors",
    "write_files",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'hshc.api' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
