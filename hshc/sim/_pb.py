"""The one place that imports PyBullet, with an actionable message when it is missing."""

from __future__ import annotations

from typing import Any

from .errors import SimDependencyError

__all__ = ["pybullet", "SimDependencyError"]


def _load() -> Any:
    try:
        import pybullet  # type: ignore[import-not-found]
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise SimDependencyError(
            "hshc.sim needs PyBullet, which is not installed: pip install 'hshc[sim]'"
        ) from e
    return pybullet


pybullet: Any = _load()
