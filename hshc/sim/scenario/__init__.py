"""Scenario files (``kind: scenario``): a strict schema and a loader with exact positions.

A scenario names the team's system file (models, specifications), the world, the
robots and their missions, rates, sensors, communication and the seed.  It is read
through the registry of file kinds (:func:`hshc.model.kinds.read_kind_file`: the model
layer's safe reader and schema validation), so a bad scenario gets the same
``path:line:column: message`` diagnostics, all at once, in one
:class:`hshc.model.ModelError`.  :mod:`.schema` is what users write, :mod:`.team` the
robots and missions it describes, :mod:`.checks` the cross-field rules, :mod:`.loader`
the entry point.
"""

from .checks import check_model_for_body
from .loader import Scenario, load_scenario
from .schema import ScenarioFile, scenario_schema
from .team import Team, attached_hosts, model_body

__all__ = [
    "ScenarioFile",
    "Scenario",
    "Team",
    "load_scenario",
    "scenario_schema",
    "attached_hosts",
    "model_body",
    "check_model_for_body",
]
