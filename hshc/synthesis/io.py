"""Reading automata in any supported format, and writing a set of outputs atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from hshc.des import Automaton
from hshc.export import read_ads, read_gen, read_pitct_des

__all__ = ["load_automaton_file", "write_files", "publish", "adopt_attributes", "InputError"]


class InputError(ValueError):
    """An input file is missing, unreadable or of an unknown kind."""


def load_automaton_file(path: str | Path) -> Automaton:
    """Read an automaton from ``.gen`` (libFAUDES), ``.ads`` / ``.des`` (TCT) or hshc YAML.

    Raises
    ------
    InputError
        For a missing file or an unknown extension.
    hshc.model.ModelError, hshc.des.DESError
        For malformed content, with ``path:line:column`` in the message.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{path}: no such file")
    ext = p.suffix.lower()
    if ext == ".gen":
        return read_gen(p)
    if ext == ".ads":
        return read_ads(p)
    if ext == ".des":
        return read_pitct_des(p)
    if ext in (".yaml", ".yml"):
        from hshc.model import load_automaton

        return load_automaton(p)
    raise InputError(f"{path}: unknown file kind {ext or '(none)'!r}; "
                     "expected .gen, .ads, .des, .yaml or .yml")


def adopt_attributes(spec: Automaton, plants: list[Automaton]) -> Automaton:
    """``spec`` with the controllability and observability its events have in ``plants``.

    A specification file states no (or possibly stale) event attributes; the plant
    decides.  Events the plants lack keep the spec's own flags (supcon rejects them).
    """
    attrs: dict[str, tuple[bool, bool]] = {}
    for p in plants:
        attrs.update(p.event_attributes())
    ctrl = [attrs.get(e, (bool(c), True))[0] for e, c in zip(spec.events, spec.controllable,
                                                                strict=True)]
    obs = [attrs.get(e, (True, bool(o)))[1] for e, o in zip(spec.events, spec.observable,
                                                            strict=True)]
    return spec.replace(controllable=np.array(ctrl, bool), observable=np.array(obs, bool))


def write_files(folder: str | Path, files: Mapping[str, str]) -> list[Path]:
    """Write ``{relative name: text}`` into ``folder``, each file atomically.

    Every text is complete before anything is written; each file goes to a temporary
    file in its target folder and is moved into place with :func:`os.replace`, so an
    interrupted run never leaves a half-written file.
    """
    root = Path(folder)
    written = []
    for rel in sorted(files):
        target = root / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
                f.write(files[rel])
            publish(Path(tmp), target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        written.append(target)
    return written


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish(tmp: Path, target: Path) -> None:
    """Give ``tmp`` the permissions a new file gets under the umask, then move it to
    ``target`` atomically (``mkstemp`` creates files with mode 0600)."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, target)


