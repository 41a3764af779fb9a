"""hshc: supervisory control of heterogeneous robot teams.

Layers, lowest first: :mod:`hshc.des` (automata and Ramadge-Wonham algorithms),
:mod:`hshc.model` (YAML models), :mod:`hshc.synthesis` (workflows and reports),
:mod:`hshc.export` (DOT, libFAUDES .gen, TCT .ADS), :mod:`hshc.control`
(continuous controllers), :mod:`hshc.sim` (PyBullet runner) and :mod:`hshc.cli`.
"""

__version__ = "0.1.0"
