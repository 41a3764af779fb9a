"""Exceptions raised by :mod:`hshc.control`.

Every error derives from :class:`ControlError`, itself a :class:`ValueError`, so callers
can catch the family or one precise case.
"""

from __future__ import annotations

from hshc.errors import HshcError

__all__ = ["ControlError", "ControlParameterError", "ControlShapeError", "PlanningError"]


class ControlError(HshcError, ValueError):
    """Base class of every error raised by :mod:`hshc.control`."""


class ControlParameterError(ControlError):
    """A physical or controller parameter is out of its admissible range."""


class ControlShapeError(ControlError):
    """An array argument has the wrong shape."""


class PlanningError(ControlError):
    """A planning query is malformed (start or goal outside the map or inside an obstacle)."""
