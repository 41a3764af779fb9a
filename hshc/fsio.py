"""Writing outputs safely: one atomic file writer and an all-or-nothing output set.

Every file hshc writes goes through :func:`write_atomic` (temporary file in the target
folder, mode ``0666 & ~umask``, :func:`os.replace`).  A command that writes several
files publishes them with :func:`publish_set`:

1. every target is checked first: none may be an input of the run (same path or same
   file), none may be named twice, none may be a folder;
2. every file is written into a staging folder ``.hshc-stage-*`` inside its target
   folder, so a full disk or an unwritable folder fails before anything is replaced;
3. with SIGINT/SIGTERM/SIGHUP blocked, each staged file is renamed onto its target (the
   previous file kept aside until the end); a failure puts every previous file back;
4. files that an earlier hshc run wrote into the same output folder (listed in its
   ``.hshc-manifest.json``) and that this run does not write are removed, and the
   manifest is replaced.

Messages name the targets, never the staging files.  This module imports only the
standard library so that every layer may use it.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path

from hshc.errors import HshcError

__all__ = [
    "OutputError",
    "OutputGroup",
    "MANIFEST",
    "STAGE_PREFIX",
    "write_atomic",
    "publish_set",
    "check_targets",
    "deferred_signals",
]

#: Name of the file listing what the last hshc run wrote into an output folder.
MANIFEST = ".hshc-manifest.json"
#: Prefix of the staging folders (removed on every exit but SIGKILL, and by the next run).
STAGE_PREFIX = ".hshc-stage-"

#: A file's content: text (UTF-8), bytes, or a function returning UTF-8 chunks (a large
#: file streamed, never held whole in memory).
Data = str | bytes | Callable[[], Iterable[bytes | memoryview]]

#: Files of one set are written by this many threads (streamed writers spend their time
#: in numpy, which releases the GIL); the largest kinds start first.
WRITER_THREADS = 2
_WEIGHT = {".yaml": 3, ".gen": 2, ".ads": 1}


class OutputError(HshcError, OSError):
    """An output cannot be written where asked (the message names the target)."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _bytes(data: str | bytes) -> bytes:
    return data.encode("utf-8") if isinstance(data, str) else data


def _write_new(path: Path, data: Data) -> int:
    """Create ``path`` (which must not exist) with ``data`` and the umask's permissions;
    the number of bytes written."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666 & ~_umask())
    with os.fdopen(fd, "wb") as f:
        if callable(data):
            return sum(f.write(chunk) for chunk in data())
        return f.write(_bytes(data))


def _human(n: int) -> str:
    """``1536`` -> ``'1.5 KiB'``."""
    size = float(n)
    for unit in ("B", "KiB", "MiB"):
        if size < 1024:
            return f"{size:.0f} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    return f"{size:.1f} GiB"


def write_atomic(path: str | os.PathLike[str], data: Data) -> None:
    """Write ``data`` (text as UTF-8 with ``\\n`` newlines, or bytes) to ``path`` atomically.

    The file gets the permissions of any new file under the current umask; a reader
    sees the old content or the new one, never a part.

    Parameters
    ----------
    path : str | os.PathLike[str]
        The file.
    data : Data

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> write_atomic(p, "x\\n"); p.read_text()
    'x\\n'
    """
    target = Path(path)
    folder = target.parent
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            if callable(data):  # a stream of chunks, as the output sets take
                for chunk in data():
                    f.write(chunk)
            else:
                f.write(_bytes(data))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException:
        with suppress(OSError):
            os.unlink(tmp)
        raise


@dataclass
class OutputGroup:
    """Files to write into one folder.

    Parameters
    ----------
    folder : Path
        Target folder (created if missing).
    files : mapping of str to str or bytes
        ``{name: content}``; names are file names or relative paths (``sub/a.txt``)
        without ``..``.
    manifest : bool
        Keep a :data:`MANIFEST` in ``folder`` and remove the stale files it lists.
    command : str
        Which command writes the set; the manifest lists each command's files apart,
        so ``simulate`` writing into a ``synth`` folder removes no supervisor.
    """

    folder: Path
    files: Mapping[str, Data]
    manifest: bool = True
    command: str = "hshc"
    _stage: Path | None = field(default=None, repr=False)


def _same(a: Path, b: Path) -> bool:
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _safe_name(name: str) -> bool:
    """A relative path of plain parts (``a.txt``, ``sub/a.txt``): no ``..``, no root."""
    if not name or "\\" in name or "\0" in name or name.startswith("/"):
        return False
    return all(part not in ("", ".", "..") for part in name.split("/"))


def check_targets(targets: Sequence[Path], inputs: Iterable[Path]) -> None:
    """Refuse targets that are inputs, named twice, or folders.

    Parameters
    ----------
    targets : Sequence[Path]
    inputs : Iterable[Path]

    Raises
    ------
    OutputError
        Naming the first bad target.
    """
    ins = [Path(p) for p in inputs]
    seen: list[Path] = []
    for t in targets:
        for s in seen:
            if _same(s, t):
                raise OutputError(f"{t}: written twice by this run (two outputs share the path)")
        seen.append(t)
        for i in ins:
            if _same(i, t):
                raise OutputError(f"{t}: is an input of this run; refusing to overwrite it")
        if t.is_dir() and not t.is_symlink():
            raise OutputError(f"{t}: is a folder, expected a file name")


@contextmanager
def deferred_signals() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP until the block ends (then they are delivered).

    Blocking them in the main thread is not enough once the process has other threads
    (a signal sent to the process goes to any thread that does not block it, and Python
    runs its handler in the main thread at once), so the Python handlers are replaced
    by a recorder as well, and what it recorded is raised again after the block.
    """
    sigs = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    old_handlers = {s: signal.signal(s, lambda n, _f: got.append(n)) for s in sigs}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, set(sigs))
    except (AttributeError, ValueError, OSError):  # not POSIX
        old = None
    try:
        yield
    finally:
        for s, h in old_handlers.items():
            signal.signal(s, h)
        if old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)  # pending ones arrive now
        for n in dict.fromkeys(got):
            signal.raise_signal(n)


def _remove_stale_stages(folder: Path) -> None:
    """Staging folders a killed (SIGKILL) earlier run left behind."""
    with suppress(OSError):
        for p in folder.iterdir():
            if p.name.startswith(STAGE_PREFIX) and p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)


def _mkdirs(folder: Path) -> None:
    for parent in [*reversed(folder.parents), folder]:
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{parent}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{folder}: cannot create the folder ({e.strerror or e})") from None


def _stage(group: OutputGroup, progress: Callable[[str], None] | None = None) -> None:
    _mkdirs(group.folder)
    _remove_stale_stages(group.folder)
    try:
        stage = group._stage = Path(tempfile.mkdtemp(dir=group.folder, prefix=STAGE_PREFIX))
        (stage / "new").mkdir()
    except OSError as e:
        raise OutputError(f"{group.folder}: cannot write there ({e.strerror or e})") from None

    def write(name: str) -> tuple[str, int]:
        try:
            (stage / "new" / name).parent.mkdir(parents=True, exist_ok=True)
            return name, _write_new(stage / "new" / name, group.files[name])
        except OSError as e:
            raise OutputError(
                f"{group.folder / name}: cannot write it ({e.strerror or e})"
            ) from None

    names = sorted(group.files, key=lambda n: (-_WEIGHT.get(Path(n).suffix, 0), n))
    with ThreadPoolExecutor(max_workers=WRITER_THREADS) as pool:
        for name, size in pool.map(write, names):
            if progress is not None:
                progress(f"wrote {name} ({_human(size)})")


def _read_manifest(folder: Path) -> dict[str, list[str]]:
    """``{command: [file names]}`` of the folder's manifest (empty if none or unreadable)."""
    try:
        if (folder / MANIFEST).stat().st_size > 1_000_000:
            return {}
        doc = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    runs = doc.get("commands") if isinstance(doc, dict) else None
    if not isinstance(runs, dict):
        return {}
    return {
        str(k): [n for n in v if isinstance(n, str) and _safe_name(n) and n != MANIFEST]
        for k, v in runs.items()
        if isinstance(v, list)
    }


def _manifest_text(runs: Mapping[str, Iterable[str]]) -> str:
    doc = {"written_by": "hshc", "commands": {k: sorted(v) for k, v in sorted(runs.items())}}
    return json.dumps(doc, indent=2) + "\n"


def _swap_in(group: OutputGroup, done: list[tuple[Path, Path | None]]) -> None:
    """Rename every staged file onto its target, keeping the previous file aside."""
    assert group._stage is not None
    keep = group._stage / "old"
    keep.mkdir()
    names = list(group.files)
    if group.manifest:
        runs = _read_manifest(group.folder)
        runs[group.command] = names
        _write_new(group._stage / "new" / MANIFEST, _manifest_text(runs))
        names = [*names, MANIFEST]
    for name in names:
        target = group.folder / name
        old: Path | None = None
        _mkdirs(target.parent)
        if target.exists() or target.is_symlink():
            old = keep / name
            old.parent.mkdir(parents=True, exist_ok=True)
            os.replace(target, old)
        done.append((target, old))
        try:
            os.replace(group._stage / "new" / name, target)
        except OSError as e:
            raise OutputError(f"{target}: cannot write it ({e.strerror or e})") from None


def _roll_back(done: list[tuple[Path, Path | None]]) -> None:
    for target, old in reversed(done):
        with suppress(OSError):
            if old is not None:
                os.replace(old, target)
            else:
                target.unlink()


def _remove_stale(group: OutputGroup, stale: list[str], inputs: Sequence[Path]) -> None:
    for name in stale:
        p = group.folder / name
        if name in group.files or any(_same(p, i) for i in inputs):
            continue
        if p.is_file() or p.is_symlink():
            with suppress(OSError):
                p.unlink()


def publish_set(
    groups: Sequence[OutputGroup],
    inputs: Iterable[Path] = (),
    progress: Callable[[str], None] | None = None,
) -> list[Path]:
    """Write every file of ``groups``, all of them or none.

    Parameters
    ----------
    groups : sequence of OutputGroup
        The folders and their files.
    inputs : iterable of Path
        Files the run read; no output may replace one of them.
    progress : callable, optional
        Called with ``wrote NAME (SIZE)`` as each file is staged.

    Returns
    -------
    list of Path
        The files written (manifests excluded), in order.

    Raises
    ------
    OutputError
        A target is an input, is named twice or is a folder, or a file cannot be
        written; nothing was changed then (stale staging folders aside).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> [p.name for p in publish_set([OutputGroup(d, {"a.txt": "1", "b.txt": "2"})])]
    ['a.txt', 'b.txt']
    >>> _ = publish_set([OutputGroup(d, {"a.txt": "3"})])
    >>> sorted(p.name for p in d.iterdir())  # b.txt was an earlier run's output
    ['.hshc-manifest.json', 'a.txt']
    """
    ins = [Path(p) for p in inputs]
    for g in groups:
        bad = [n for n in g.files if not _safe_name(n) or n == MANIFEST]
        if bad:
            raise OutputError(f"{g.folder / bad[0]}: not a valid output file name")
    targets = [g.folder / n for g in groups for n in g.files]
    check_targets(targets, ins)
    done: list[tuple[Path, Path | None]] = []
    try:
        for g in groups:
            _stage(g, progress)
        with deferred_signals():
            stale = {
                id(g): _read_manifest(g.folder).get(g.command, []) if g.manifest else []
                for g in groups
            }
            try:
                for g in groups:
                    _swap_in(g, done)
            except OSError as e:
                _roll_back(done)
                if isinstance(e, OutputError):
                    raise
                raise OutputError(
                    f"{e.filename or 'output'}: cannot write it ({e.strerror or e})"
                ) from None
            for g in groups:
                _remove_stale(g, stale[id(g)], ins)
    finally:
        for g in groups:
            if g._stage is not None:
                shutil.rmtree(g._stage, ignore_errors=True)
                g._stage = None
    return targets
