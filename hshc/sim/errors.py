"""Errors of the simulation layer (importable without PyBullet)."""

from __future__ import annotations

__all__ = ["SimError", "SimDependencyError"]


class SimError(RuntimeError):
    """The simulator could not run (e.g. no display for ``--gui``)."""


class SimDependencyError(ImportError):
    """PyBullet (or another simulation extra) is not installed."""
