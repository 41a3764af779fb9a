"""Spec review for pull requests: what the robots may now do, and what they no longer can.

``hshc review BASE HEAD [PATH]`` synthesizes two versions of a team (git revisions,
folders or files) and compares them by language, not by text: per specification and
for the supervised team it reports sizes, verdict changes and the shortest witness
strings of the language difference both ways (:mod:`.witness`), as Markdown for a
pull-request comment or as text (:mod:`.render`).  :func:`review` does it all in one
call; :mod:`.cli_command` holds the typer command.
"""

from .compare import (
    Difference,
    Review,
    SpecReview,
    SpecSide,
    VerdictChange,
    Version,
    compare,
    difference,
    synthesize,
)
from .render import COMMENT_MARKER, render, render_markdown, render_text
from .run import review
from .sources import ReviewInputError, open_tree, system_file
from .witness import new_strings

__all__ = [
    "COMMENT_MARKER",
    "Difference",
    "Review",
    "ReviewInputError",
    "SpecReview",
    "SpecSide",
    "VerdictChange",
    "Version",
    "compare",
    "difference",
    "new_strings",
    "open_tree",
    "render",
    "render_markdown",
    "render_text",
    "review",
    "synthesize",
    "system_file",
]
