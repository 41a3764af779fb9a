"""The one place that imports PyBullet, with an actionable message when it is missing.

PyBullet's C code prints a "pybullet build time" banner to the process's stderr when it
is imported, where it reads like a warning.  The import runs with file descriptor 2
pointed at ``/dev/null`` (C's stdio flushed before it is restored), so stderr holds only
what hshc reports.  An import failure is a Python exception and is still reported.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from typing import Any

from hshc.sim.errors import SimDependencyError

__all__ = ["pybullet", "SimDependencyError"]


@contextlib.contextmanager
def _c_stderr_silenced():
    try:
        libc = ctypes.CDLL(None)
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no libc, or no fd 2: import as is
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _load() -> Any:
    try:
        with _c_stderr_silenced():
            import pybullet
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise SimDependencyError(
            "hshc.sim needs PyBullet, which is not installed: pip install 'hshc[sim]'"
        ) from e
    return pybullet


pybullet: Any = _load()
