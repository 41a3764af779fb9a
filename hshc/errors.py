"""The root of every error hshc raises for a user's input or surroundings.

Each layer has its own exception hierarchy (``DESError``, ``ModelError``,
``SynthesisError``, ``ControlError``, ``SimError``, ...), rooted in a builtin type as
python-control does (``ModelError(HshcError, ValueError)``), and every one of them is an
:class:`HshcError`, so the command line turns all of them into ``file:line:column:
message`` and exit code 2 with one ``except`` clause.

Examples
--------
>>> from hshc.des import DESError
>>> from hshc.model import ModelError
>>> issubclass(DESError, HshcError) and issubclass(ModelError, HshcError)
True
"""

from __future__ import annotations

__all__ = ["HshcError"]


class HshcError(Exception):
    """An error caused by hshc's input or environment (never a bug of hshc itself)."""
