"""Where the two versions of a review come from: files, folders or git revisions.

A side of a review (``BASE`` or ``HEAD``) that exists as a file or folder is read from
disk; anything else is a git revision of the repository, whose committed blobs are
written into a temporary folder (``git ls-tree`` and ``git cat-file --batch``; not
``git archive``, whose output the revision's own ``.gitattributes`` changes with
``export-ignore`` and ``export-subst``).  Submodules are not read (their folder stays
empty).  Every problem is a :class:`ReviewInputError` whose message says what is wrong
(git's own message where git refused), and model errors found in an extracted tree name
the file as ``REV:path`` instead of the temporary folder.
"""

from __future__ import annotations

import os
import posixpath
import re
import subprocess
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hshc.errors import HshcError
from hshc.model import Diagnostic, ModelError, System, load_system
from hshc.model.system import inside, project_root

__all__ = [
    "DEFAULT_SYSTEM",
    "ReviewInputError",
    "Tree",
    "open_tree",
    "system_file",
    "load_side",
]

#: The system file reviewed when no PATH is given and the tree has it.
DEFAULT_SYSTEM = "models/field_team.yaml"

_SKIP_DIRS = {".git", ".venv", "venv", "node_modules", "__pycache__", "out", "build", "dist"}
_KIND_SYSTEM = re.compile(r"^kind:\s*['\"]?system['\"]?\s*(#.*)?$", re.MULTILINE)


class ReviewInputError(HshcError, ValueError):
    """A review cannot start: unknown revision, missing file, no system to review."""


@dataclass(frozen=True)
class Tree:
    """One side of a review, readable on disk.

    Attributes
    ----------
    label : str
        What the user gave (``origin/main``, ``old/``, ``a.yaml``).
    root : Path
        Folder that a PATH is relative to (the extracted tree for a revision).
    file : Path or None
        The system file when the side is a file.
    revision : str or None
        The commit id when the side is a git revision.
    top : Path or None
        The repository's top folder on disk, for a revision.
    """

    label: str
    root: Path
    file: Path | None = None
    revision: str | None = None
    top: Path | None = None

    def display(self, path: Path) -> str:
        """How ``path`` inside this tree is shown: ``REV:rel/path`` for a revision.

        Parameters
        ----------
        path : Path
            The file.
        """
        if self.revision is None:
            return os.path.normpath(str(path))
        return f"{self.label}:{path.relative_to(self.root).as_posix()}"

    def clean_message(self, text: str) -> str:
        """``text`` with the extracted tree's folder replaced by ``REV:`` (the tree itself
        by ``the tree of REV``): messages never name the temporary folder.

        Parameters
        ----------
        text : str
            The text.
        """
        if self.revision is None:
            return text
        text = text.replace(str(self.root) + os.sep, f"{self.label}:")
        return text.replace(str(self.root), f"the tree of {self.label}")


def _git(repo: Path, *args: str) -> subprocess.CompletedProcess[bytes]:
    try:
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, check=False)
    except FileNotFoundError:
        raise ReviewInputError("git is not installed; give two files or folders instead") from None


def _commit(repo: Path, rev: str) -> tuple[Path, str]:
    """The repository's top folder and the commit id of ``rev``."""
    top = _git(repo, "rev-parse", "--show-toplevel")
    if top.returncode != 0:
        said = top.stderr.decode("utf-8", "replace").strip()
        if not said or "not a git repository" in said.lower():
            raise ReviewInputError(
                f"{rev!r} is not a file or folder, and {os.path.normpath(str(repo))} is not "
                "in a git repository to look it up as a revision"
            )
        raise ReviewInputError(  # e.g. a safe.directory refusal: git says what to do
            f"{rev!r} is not a file or folder, and git cannot look it up as a revision "
            f"in {os.path.normpath(str(repo))}: {said}"
        )
    sha = _git(repo, "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    if sha.returncode != 0 or rev.startswith("-"):
        raise ReviewInputError(
            f"{rev!r} is neither a file or folder nor a git revision of "
            f"{top.stdout.decode().strip()}"
        )
    return Path(top.stdout.decode().strip()), sha.stdout.decode().strip()


@contextmanager
def open_tree(ref: str, repo: str | Path = ".") -> Iterator[Tree]:
    """Make one side of a review readable on disk for the duration of a ``with`` block.

    Parameters
    ----------
    ref : str
        An existing file or folder, or else a git revision (``HEAD~1``, ``origin/main``).
    repo : str or Path
        Any folder inside the git repository that revisions are looked up in.

    Yields
    ------
    Tree
        For a revision, its whole tree extracted into a temporary folder (removed
        afterwards); ``Tree.root`` is then the repository's top folder at that revision.

    Raises
    ------
    ReviewInputError
        If ``ref`` is neither a path nor a revision, or git fails.

    Examples
    --------
    >>> from pathlib import Path
    >>> root = Path(__file__).resolve().parents[2]
    >>> with open_tree(str(root / "models")) as t:
    ...     t.file is None and t.root.name == "models"
    True
    """
    if not ref.strip():
        raise ReviewInputError(
            "an empty revision or path was given (is a variable such as "
            "$BASE unset?); name a git revision, file or folder"
        )
    p = Path(ref)
    if p.exists():
        yield Tree(ref, p if p.is_dir() else p.parent, p if p.is_file() else None)
        return
    top, sha = _commit(Path(repo), ref)
    entries = _ls_tree(top, sha, ref)
    _remove_orphans()
    with tempfile.TemporaryDirectory(prefix=f"{_TMP_PREFIX}{os.getpid()}-") as tmp:
        root = Path(tmp).resolve()
        _write_tree(top, entries, root, ref)
        yield Tree(ref, root, None, sha, top)


_TMP_PREFIX = "hshc-review-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process
        return True
    return True


def _remove_orphans() -> None:
    """Remove ``hshc-review-PID-*`` folders whose review was killed (SIGKILL, power loss).

    A review removes its own folders on every exit it can handle; only a process that
    no longer exists leaves one, and only folders of such processes are removed.
    """
    import shutil

    base = Path(tempfile.gettempdir())
    try:
        entries = list(base.iterdir())
    except OSError:
        return
    for d in entries:
        m = re.fullmatch(re.escape(_TMP_PREFIX) + r"([0-9]+)-\w+", d.name)
        if m and d.is_dir() and not d.is_symlink() and not _alive(int(m.group(1))):
            try:
                if d.stat().st_uid == os.getuid():
                    shutil.rmtree(d, ignore_errors=True)
            except OSError:
                pass


def _git_said(proc: subprocess.CompletedProcess[bytes]) -> str:
    return proc.stderr.decode("utf-8", "replace").strip() or f"exit {proc.returncode}"


def _ls_tree(top: Path, sha: str, ref: str) -> list[tuple[str, str, str]]:
    """``(mode, object id, path)`` of every blob and submodule of the commit's tree."""
    ls = _git(top, "ls-tree", "-r", "-z", "--full-tree", sha)
    if ls.returncode != 0:
        raise ReviewInputError(f"git ls-tree {ref}: {_git_said(ls)}")
    out = []
    for item in ls.stdout.split(b"\0"):
        if not item:
            continue
        meta, _, path = item.partition(b"\t")
        mode, _kind, oid = meta.decode("ascii").split(" ")
        name = path.decode("utf-8", "surrogateescape")
        parts = name.split("/")
        if name.startswith("/") or any(p in ("", ".", "..", ".git") for p in parts):
            raise ReviewInputError(f"{ref}:{name}: not a plain path inside the tree")
        out.append((mode, oid, name))
    return out


def _cat_blobs(top: Path, oids: list[str], ref: str) -> list[bytes]:
    """The contents of the blobs ``oids``, in order (one ``git cat-file --batch``)."""
    if not oids:
        return []
    try:
        proc = subprocess.run(
            ["git", "-C", str(top), "cat-file", "--batch"],
            input="".join(f"{o}\n" for o in oids).encode("ascii"),
            capture_output=True,
            check=False,
        )
    except FileNotFoundError:
        raise ReviewInputError("git is not installed; give two files or folders instead") from None
    if proc.returncode != 0:
        raise ReviewInputError(f"git cat-file {ref}: {_git_said(proc)}")
    data, at, blobs = proc.stdout, 0, []
    for oid in oids:
        nl = data.index(b"\n", at)
        head = data[at:nl].split(b" ")
        if len(head) != 3 or head[0].decode("ascii") != oid:
            raise ReviewInputError(f"git cat-file {ref}: unexpected answer for {oid}")
        size = int(head[2])
        blobs.append(data[nl + 1 : nl + 1 + size])
        at = nl + 1 + size + 1  # the content, then a newline
    return blobs


def _write_tree(top: Path, entries: list[tuple[str, str, str]], root: Path, ref: str) -> None:
    """Write the blobs of ``entries`` below ``root``: files first, then the links (each
    checked to point inside the tree), so no file is written through a link;
    submodules (mode 160000) become empty folders, as in a fresh clone."""
    blobs = [(m, o, n) for m, o, n in entries if m != "160000"]
    contents = _cat_blobs(top, [o for _m, o, _n in blobs], ref)
    links = []
    for (mode, _oid, name), data in zip(blobs, contents, strict=True):
        if mode == "120000":
            links.append((name, data.decode("utf-8", "surrogateescape")))
            continue
        target = root / name
        target.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
    for m, _o, name in entries:
        if m == "160000":
            (root / name).mkdir(parents=True, exist_ok=True)
    for name, dest in links:
        inside_tree = posixpath.normpath(posixpath.join(posixpath.dirname(name), dest))
        if dest.startswith("/") or inside_tree == ".." or inside_tree.startswith("../"):
            raise ReviewInputError(
                f"{ref}:{name}: a link that points outside the tree ({dest}); refusing to "
                "review a tree that reads files outside itself"
            )
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        os.symlink(dest, root / name)


def _system_files(root: Path) -> list[Path]:
    """Every YAML file under ``root`` whose top-level ``kind`` is ``system``."""
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d not in _SKIP_DIRS and not d.startswith("."))
        for f in sorted(filenames):
            if f.endswith((".yaml", ".yml")):
                p = Path(dirpath) / f
                try:
                    head = p.read_text(encoding="utf-8", errors="replace")[:20_000]
                except OSError:
                    continue
                if _KIND_SYSTEM.search(head):
                    found.append(p)
    return found


def system_file(tree: Tree, path: str | None) -> Path:
    """The system file to review in ``tree``.

    Parameters
    ----------
    tree : Tree
    path : str or None
        Relative to ``tree.root``.  When None: the side's own file, else
        :data:`DEFAULT_SYSTEM` if present, else the only ``kind: system`` file.

    Raises
    ------
    ReviewInputError
        If the file is missing, or there is no or more than one system file to choose.

    Examples
    --------
    >>> from pathlib import Path
    >>> root = Path(__file__).resolve().parents[2]
    >>> system_file(Tree("models", root / "models"), "factory/factory.yaml").name
    'factory.yaml'
    """
    if path is not None:
        p = tree.root / path
        if not inside(p, tree.root):
            raise ReviewInputError(f"{tree.label}: {path!r} is outside the tree under review")
        if not p.is_file():
            raise ReviewInputError(f"{tree.display(p)}: no such file")
        return p
    if tree.file is not None:
        return tree.file
    if (tree.root / DEFAULT_SYSTEM).is_file():
        return tree.root / DEFAULT_SYSTEM
    found = _system_files(tree.root)
    if len(found) == 1:
        return found[0]
    if not found:
        raise ReviewInputError(f"{tree.label}: no 'kind: system' file found; give PATH")
    names = ", ".join(tree.display(f) for f in found[:5])
    more = f" and {len(found) - 5} more" if len(found) > 5 else ""
    raise ReviewInputError(
        f"{tree.label}: {len(found)} system files ({names}{more}); give PATH to choose one"
    )


def load_side(tree: Tree, file: Path, parameters: Mapping[str, Any] | None) -> System:
    """Load the system ``file`` of ``tree``; model errors name files as the user knows them.

    Parameters
    ----------
    tree : Tree
    file : Path
    parameters : Mapping[str, Any] | None

    Raises
    ------
    ModelError
        With every problem; inside a revision, files are named ``REV:path``.
    """
    root = tree.root  # a revision (a pull request): only its own tree
    if tree.revision is None:  # on disk: the project around the folder, if there is one
        project = project_root(file)
        root = project if inside(tree.root, project) else tree.root
    try:
        return load_system(file, parameters or None, root=root)
    except ModelError as e:
        if tree.revision is None:
            raise
        raise ModelError(
            Diagnostic(tree.clean_message(d.path), d.line, d.column, tree.clean_message(d.message))
            for d in e.diagnostics
        ) from None
