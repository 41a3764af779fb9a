"""hshc: supervisory control of heterogeneous robot teams.

Layers, lowest first: :mod:`hshc.des` (automata and Ramadge-Wonham algorithms),
:mod:`hshc.model` (YAML models), :mod:`hshc.synthesis` (workflows and reports),
:mod:`hshc.export` (DOT, libFAUDES .gen, TCT .ADS), :mod:`hshc.control`
(continuous controllers), :mod:`hshc.sim` (PyBullet runner) and :mod:`hshc.cli`.
"""

import sys

if sys.version_info < (3, 11):  # noqa: UP036 - pip refuses too; this catches a checkout on sys.path
    raise ImportError(f"hshc needs Python >= 3.11; this is Python {sys.version.split()[0]}")

__version__ = "0.1.0"
