"""The supervisory-control core: automata and the Ramadge-Wonham operations on them.

Integer-indexed automata on numpy arrays (:class:`Automaton`), composition of many
components in one pass, and fixpoints vectorized over whole state sets.  Imports
only numpy; nothing above this package.
"""

from .automaton import (
    DEFAULT_MAX_STATES,
    AlphabetError,
    Automaton,
    AutomatonError,
    DESError,
    NoInitialStateError,
    NondeterminismError,
    StateLimitError,
    UnknownEventError,
    UnknownStateError,
)
from .control import (
    ControlTable,
    Counterexample,
    blocking_witness,
    condat,
    condat_table,
    controllability_counterexample,
    is_controllable,
    is_nonblocking,
    nonconflicting,
    supcon,
    supcon_with_data,
    supreduce,
)
from .localize import LocalController, is_control_equivalent, localize
from .ops import (
    accessible,
    coaccessible,
    distinguishing_string,
    is_sublanguage,
    isomorphic,
    language_equal,
    meet,
    minstate,
    project,
    selfloop,
    sync,
    trim,
)

__all__ = [
    "DEFAULT_MAX_STATES",
    "AlphabetError",
    "Automaton",
    "AutomatonError",
    "Counterexample",
    "LocalController",
    "DESError",
    "NoInitialStateError",
    "NondeterminismError",
    "StateLimitError",
    "UnknownEventError",
    "UnknownStateError",
    "accessible",
    "blocking_witness",
    "coaccessible",
    "condat",
    "condat_table",
    "ControlTable",
    "supcon_with_data",
    "controllability_counterexample",
    "distinguishing_string",
    "is_control_equivalent",
    "is_controllable",
    "is_nonblocking",
    "is_sublanguage",
    "isomorphic",
    "language_equal",
    "localize",
    "meet",
    "minstate",
    "nonconflicting",
    "project",
    "selfloop",
    "supcon",
    "supreduce",
    "sync",
    "trim",
]
