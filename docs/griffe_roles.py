"""A griffe extension for the API pages (mkdocs.yml): the docstrings' Sphinx roles
(``:class:`Automaton```, ``:func:`~hshc.model.load_system```) become code spans, so the
numpy docstrings read the same in ``help()`` and on the site."""

from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:mod|class|func|meth|attr|data|exc|obj|term|ref):`~?([^`]+)`")


class SphinxRoles(griffe.Extension):
    """Rewrite ``:role:`target``` as ```target``` in every docstring."""

    def on_object(self, *, obj: Any, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(r"`\1`", obj.docstring.value)
