"""Text from a model, a file name or a scenario, made safe to embed in Markdown.

A Markdown viewer renders raw HTML and Markdown syntax, so a description such as
``<img src=x onerror=...>`` or ``**[click](javascript:...)**`` embedded as is would be
markup, not text; :func:`md_text` makes it plain text.
"""

from __future__ import annotations

import html
import re

__all__ = ["md_text"]

_SPECIAL = re.compile(r"([\\`*_{}\[\]()#+!|~>-])")


def md_text(text: object, *, cell: bool = False) -> str:
    """``text`` as Markdown that shows exactly that text.

    HTML is escaped (``<`` ``>`` ``&``) and Markdown punctuation is backslash-escaped;
    in a table cell (``cell=True``) line breaks become spaces, since a row is one line.

    Parameters
    ----------
    text : object
        The text (``str()`` of it).
    cell : bool, optional
        Whether it goes into a table cell.

    Returns
    -------
    str

    Examples
    --------
    >>> md_text('<img src=x onerror="f()"> *a* | b')
    '&lt;img src=x onerror="f\\\\(\\\\)"&gt; \\\\*a\\\\* \\\\| b'
    >>> md_text("two\\nlines", cell=True)
    'two lines'
    """
    s = html.escape(str(text), quote=False)
    s = _SPECIAL.sub(r"\\\1", s)
    if cell:
        s = " ".join(s.splitlines())
    return s
