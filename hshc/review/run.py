"""The whole review in one call: two revisions or folders in, a :class:`Review` out."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hshc.des import DEFAULT_MAX_STATES

from .changes import Review, compare, version
from .sources import ReviewInputError, Tree, load_side, open_tree, system_file

__all__ = ["review"]


def review(
    base: str,
    head: str,
    path: str | None = None,
    *,
    repo: str = ".",
    parameters: Mapping[str, Any] | None = None,
    k: int = 5,
    max_states: int = DEFAULT_MAX_STATES,
) -> Review:
    """Load, synthesize and compare two versions of a team.

    Parameters
    ----------
    base, head : str
        Each an existing file or folder, or else a git revision of ``repo``
        (``origin/main``, ``HEAD``).
    path : str, optional
        The system file, relative to each folder or to the repository's top folder
        (not allowed when a side is a file).  Default: a side's own file; else
        ``models/field_team.yaml`` if the head has it; else the only ``kind: system``
        file of the head.  The base then uses the head's path (for a head file inside
        the repository: its path there).
    repo : str
        A folder inside the git repository that revisions are looked up in.
    parameters : mapping, optional
        System parameter overrides applied to both versions (``{"n_ugv": 4}``).
    k : int
        Most witness strings per direction.
    max_states : int
        Limit for every product.

    Returns
    -------
    Review

    Raises
    ------
    ReviewInputError
        Unknown revision, missing file, no system file to choose, or ``k < 0``.
    ModelError
        A version does not load (files of a revision are named ``REV:path``).
    DESError
        Synthesis failed, e.g. a product grew past ``max_states``.

    Examples
    --------
    >>> from pathlib import Path
    >>> root = Path(__file__).resolve().parents[2]
    >>> r = review(str(root / "models"), str(root / "models"), "factory/factory.yaml")
    >>> r.behaviour.changed, r.exit_code
    (False, 0)
    """
    if k < 0:
        raise ReviewInputError(f"--witnesses {k}: expected a number >= 0")
    with open_tree(head, repo) as h_tree, open_tree(base, repo) as b_tree:
        if path is not None and (h_tree.file or b_tree.file):
            raise ReviewInputError(
                f"PATH {path!r} is for folders and revisions, but "
                f"{(h_tree if h_tree.file else b_tree).label!r} is a file"
            )
        h_file = system_file(h_tree, path)
        rel = path if path is not None else _relative(h_tree, h_file, b_tree)
        b_file = system_file(b_tree, rel if b_tree.file is None else None)
        versions = []
        for tree, f in ((b_tree, b_file), (h_tree, h_file)):
            system = load_side(tree, f, parameters)
            versions.append(version(system, tree.label, tree.display(f), max_states=max_states))
    return compare(versions[0], versions[1], k, max_states=max_states)


def _relative(tree: Tree, file: Path, other: Tree) -> str | None:
    """Where the base should find the head's system ``file`` (None: discover it)."""
    if tree.file is None:
        return file.relative_to(tree.root).as_posix()
    if other.top is not None:  # a head file against a revision: its path in the repository
        try:
            return file.resolve().relative_to(other.top.resolve()).as_posix()
        except ValueError:
            return None
    return None
