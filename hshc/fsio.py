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
   ``.hshc-manifest.json`` with the SHA-256 of what it wrote) and that this run does not
   write are removed, and the manifest is replaced.

What is already in a folder is not trusted: a target that is a special file (device,
FIFO, socket, ``/dev/null``, ``/dev/stdout``) or a symbolic link is refused, never
replaced; no write or removal goes through a symbolic link below the folder; a stale
file is removed only if it is a regular file inside the folder whose content is still
what the manifest says hshc wrote (a copied or crafted manifest removes nothing else).
Two runs publishing into one folder take turns: each holds an exclusive lock
(``flock``) on the folder while it stages and publishes, and a run that has to wait
says so.

Messages name the targets, never the staging files.  This module imports only the
standard library so that every layer may use it.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import signal
import stat
import sys
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path

from hshc.errors import HshcError
from hshc.ostune import WRITER_THREADS

__all__ = [
    "OutputError",
    "OutputGroup",
    "MANIFEST",
    "STAGE_PREFIX",
    "write_atomic",
    "publish_set",
    "check_targets",
    "check_output_file",
    "deferred_signals",
]

#: Name of the file listing what the last hshc run wrote into an output folder.
MANIFEST = ".hshc-manifest.json"
#: Prefix of the staging folders (removed on every exit but SIGKILL, and by the next run).
STAGE_PREFIX = ".hshc-stage-"

#: A file's content: text (UTF-8), bytes, or a function returning UTF-8 chunks (a large
#: file streamed, never held whole in memory).
Data = str | bytes | Callable[[], Iterable[bytes | memoryview]]

#: Files of one set are written by :data:`hshc.ostune.WRITER_THREADS` threads; the largest
#: kinds start first.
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


def _write_new(path: Path, data: Data) -> tuple[int, str]:
    """Create ``path`` (which must not exist) with ``data`` and the umask's permissions;
    the number of bytes written and their SHA-256 (hex)."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o666 & ~_umask())
    h = hashlib.sha256()
    n = 0
    with os.fdopen(fd, "wb") as f:
        for chunk in data() if callable(data) else (_bytes(data),):
            h.update(chunk)
            n += f.write(chunk)
    return n, h.hexdigest()


def _file_sha256(path: Path) -> str | None:
    """SHA-256 of a regular file reached without following a link (None otherwise)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            return None
        h = hashlib.sha256()
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
        return h.hexdigest()


def _kind(mode: int) -> str:
    """What a non-regular file is, in words."""
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISDIR(mode):
        return "a folder"
    return "not a regular file"


def check_output_file(path: str | os.PathLike[str]) -> None:
    """Refuse an output path that names anything but a regular file or nothing.

    hshc replaces outputs by renaming a new file onto them, so a device (``/dev/null``),
    a FIFO, a socket or a symbolic link (``/dev/stdout``) named as an output would be
    replaced by a regular file; such a target is refused instead.

    Parameters
    ----------
    path : str | os.PathLike[str]

    Raises
    ------
    OutputError
        Saying what the path is.

    Examples
    --------
    >>> check_output_file("/dev/null")
    Traceback (most recent call last):
    ...
    hshc.fsio.OutputError: /dev/null: is a device; hshc writes outputs only as regular ...
    """
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as e:
        raise OutputError(f"{path}: cannot check it ({e.strerror or e})") from None
    if stat.S_ISLNK(st.st_mode):
        try:
            to = os.stat(path).st_mode
        except OSError:
            to = None
        what = "" if to is None or stat.S_ISREG(to) else f" to {_kind(to)}"
        raise OutputError(
            f"{path}: is a symbolic link{what}; hshc writes outputs only as regular files "
            "and never replaces a link (name a regular file)"
        )
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(f"{path}: is a folder, expected a file name")
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(
            f"{path}: is {_kind(st.st_mode)}; hshc writes outputs only as regular files "
            "(name a file)"
        )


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
    check_output_file(target)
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
    _digests: dict[str, str] = field(default_factory=dict, repr=False)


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
    """Refuse targets that are inputs, named twice, folders, links or special files.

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
        check_output_file(t)


def _check_inside(folder: Path, name: str) -> None:
    """Refuse a target ``folder/name`` whose path below ``folder`` goes through a link
    (a write there would land outside the folder) or through a file."""
    parts = name.split("/")
    for i in range(1, len(parts)):
        sub = folder.joinpath(*parts[:i])
        try:
            st = os.lstat(sub)
        except FileNotFoundError:
            return
        except OSError as e:
            raise OutputError(f"{sub}: cannot check it ({e.strerror or e})") from None
        if stat.S_ISLNK(st.st_mode):
            raise OutputError(
                f"{sub}: is a symbolic link inside the output folder; hshc does not "
                "write through links (remove it)"
            )
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{sub}: exists and is not a folder")
    check_output_file(folder / name)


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
    """Staging folders a killed (SIGKILL) earlier run left behind (called with the
    folder's lock held, so no live run's stage is among them)."""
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


def _say(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@contextmanager
def _locked(folders: Iterable[Path], wait: Callable[[str], None]) -> Iterator[None]:
    """Hold an exclusive ``flock`` on each folder (in a fixed order, each folder once);
    a folder another run holds is waited for, after ``wait`` is told."""
    fds: list[int] = []
    try:
        for folder in sorted({os.path.realpath(f) for f in folders}):
            try:
                fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
            except OSError as e:
                raise OutputError(f"{folder}: cannot open the folder ({e.strerror or e})") from None
            fds.append(fd)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                wait(
                    f"{folder}: another hshc run is writing into this folder; "
                    "waiting for it to finish"
                )
                fcntl.flock(fd, fcntl.LOCK_EX)
            except OSError:  # a file system without locks (some network mounts)
                pass
        yield
    finally:
        for fd in reversed(fds):
            os.close(fd)  # releases the lock


def _stage(group: OutputGroup, progress: Callable[[str], None] | None = None) -> None:
    try:
        stage = group._stage = Path(tempfile.mkdtemp(dir=group.folder, prefix=STAGE_PREFIX))
        (stage / "new").mkdir()
    except OSError as e:
        raise OutputError(f"{group.folder}: cannot write there ({e.strerror or e})") from None

    def write(name: str) -> tuple[str, int, str]:
        try:
            (stage / "new" / name).parent.mkdir(parents=True, exist_ok=True)
            return name, *_write_new(stage / "new" / name, group.files[name])
        except OSError as e:
            raise OutputError(
                f"{group.folder / name}: cannot write it ({e.strerror or e})"
            ) from None

    names = sorted(group.files, key=lambda n: (-_WEIGHT.get(Path(n).suffix, 0), n))
    with ThreadPoolExecutor(max_workers=WRITER_THREADS) as pool:
        for name, size, digest in pool.map(write, names):
            group._digests[name] = digest
            if progress is not None:
                progress(f"wrote {name} ({_human(size)})")


@dataclass
class _Manifest:
    """An output folder's manifest: each command's file names and their SHA-256."""

    names: dict[str, list[str]] = field(default_factory=dict)
    digests: dict[str, dict[str, str]] = field(default_factory=dict)


def _read_manifest(folder: Path) -> _Manifest:
    """The folder's manifest (empty if none, unreadable, a link or not a regular file)."""
    try:
        fd = os.open(folder / MANIFEST, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        return _Manifest()
    try:
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or st.st_size > 4_000_000:
                return _Manifest()
            doc = json.loads(f.read().decode("utf-8"))
    except (OSError, ValueError):
        return _Manifest()
    runs = doc.get("commands") if isinstance(doc, dict) else None
    if not isinstance(runs, dict):
        return _Manifest()
    names = {
        str(k): [n for n in v if isinstance(n, str) and _safe_name(n) and n != MANIFEST]
        for k, v in runs.items()
        if isinstance(v, list)
    }
    sums = doc.get("sha256")
    digests = {
        str(k): {str(n): d for n, d in v.items() if isinstance(d, str)}
        for k, v in (sums.items() if isinstance(sums, dict) else ())
        if isinstance(v, dict)
    }
    return _Manifest(names, digests)


def _manifest_text(m: _Manifest) -> str:
    doc = {
        "written_by": "hshc",
        "commands": {k: sorted(v) for k, v in sorted(m.names.items())},
        "sha256": {k: dict(sorted(m.digests.get(k, {}).items())) for k in sorted(m.names)},
    }
    return json.dumps(doc, indent=2) + "\n"


def _swap_in(group: OutputGroup, done: list[tuple[Path, Path | None]]) -> None:
    """Rename every staged file onto its target, keeping the previous file aside."""
    assert group._stage is not None
    keep = group._stage / "old"
    keep.mkdir()
    names = list(group.files)
    if group.manifest:
        m = _read_manifest(group.folder)
        m.names[group.command] = names
        m.digests[group.command] = dict(group._digests)
        _write_new(group._stage / "new" / MANIFEST, _manifest_text(m))
        names = [*names, MANIFEST]
    for name in names:
        target = group.folder / name
        old: Path | None = None
        _check_inside(group.folder, name)
        _mkdirs(target.parent)
        if target.exists():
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


def _remove_stale(group: OutputGroup, stale: Mapping[str, str], inputs: Sequence[Path]) -> None:
    """Remove the files an earlier run of the same command wrote (``{name: sha256}``)
    that this run does not: only regular files reached without a link inside the
    folder, and only while their content is still what that run wrote."""
    for name, digest in stale.items():
        p = group.folder / name
        if name in group.files or any(_same(p, i) for i in inputs):
            continue
        try:
            _check_inside(group.folder, name)
        except OutputError:
            continue
        if _file_sha256(p) == digest:
            with suppress(OSError):
                p.unlink()


def _stale_of(group: OutputGroup) -> dict[str, str]:
    """``{name: sha256}`` of the files the folder's manifest says this command wrote."""
    if not group.manifest:
        return {}
    m = _read_manifest(group.folder)
    sums = m.digests.get(group.command, {})
    return {n: sums[n] for n in m.names.get(group.command, []) if n in sums}


def publish_set(
    groups: Sequence[OutputGroup],
    inputs: Iterable[Path] = (),
    progress: Callable[[str], None] | None = None,
    wait: Callable[[str], None] | None = None,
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
    wait : callable, optional
        Told (default: a line on stderr) when another run holds a folder's lock and
        this one waits for it.

    Returns
    -------
    list of Path
        The files written (manifests excluded), in order.

    Raises
    ------
    OutputError
        A target is an input, is named twice, is a folder, a link or a special file,
        lies behind a link inside its folder, or a file cannot be written; nothing
        was changed then (stale staging folders aside).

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
    for g in groups:
        for n in g.files:
            _check_inside(g.folder, n)
        _mkdirs(g.folder)
    done: list[tuple[Path, Path | None]] = []
    with _locked((g.folder for g in groups), wait or _say):
        try:
            for folder in {os.path.realpath(g.folder): g.folder for g in groups}.values():
                _remove_stale_stages(folder)
            for g in groups:
                _stage(g, progress)
            with deferred_signals():
                stale = {id(g): _stale_of(g) for g in groups}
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
                g._digests.clear()
    return targets
