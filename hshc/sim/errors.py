"""Errors of the simulation layer (importable without PyBullet)."""

from __future__ import annotations

from hshc.errors import HshcError

__all__ = ["SimError", "SimDependencyError"]


class SimError(HshcError, RuntimeError):
    """The simulator could not run (e.g. no display for ``--gui``)."""


class SimDependencyError(HshcError, ImportError):
    """PyBullet (or another simulation extra) is not installed."""
