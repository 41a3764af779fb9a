"""Spec review for pull requests: what the robots may now do, and what they no longer can.

``hshc review BASE HEAD [PATH]`` synthesizes two versions of a team (git revisions,
folders or files) and compares them by language, not by text: per specification, per
plant component and for the supervised team it reports sizes, verdict changes and the
shortest witness strings of the language difference both ways (:mod:`.witness`), as
Markdown for a pull-request comment or as text (:mod:`.formats`).  :func:`review` does
it all in one call; the ``review`` command of :mod:`hshc.cli` calls it.

Names are imported on first use, so importing the package stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "COMMENT_MARKER": "formats",
    "ComponentReview": "changes",
    "Difference": "changes",
    "Review": "changes",
    "ReviewInputError": "sources",
    "SpecReview": "changes",
    "SpecMove": "changes",
    "SpecSide": "changes",
    "VerdictChange": "changes",
    "Version": "changes",
    "compare": "changes",
    "difference": "changes",
    "new_strings": "witness",
    "open_tree": "sources",
    "format_review": "formats",
    "review_markdown": "formats",
    "review_text": "formats",
    "review": "run",
    "version": "changes",
    "system_file": "sources",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'hshc.review' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
