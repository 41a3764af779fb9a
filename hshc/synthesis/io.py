"""Reading automata in any supported format, and writing a set of outputs atomically."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from hshc.des import Automaton
from hshc.errors import HshcError
from hshc.export import read_ads, read_gen, read_pitct_des
from hshc.fsio import OutputGroup, publish_set

__all__ = ["load_automaton_file", "write_files", "adopt_attributes", "InputError"]


class InputError(HshcError, ValueError):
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
    if p.exists() and not p.is_file():
        raise InputError(f"{path}: not a regular file")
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


def write_files(folder: str | Path, files: Mapping[str, str | bytes], *,
                inputs: Iterable[Path] = (), manifest: bool = False) -> list[Path]:
    """Write ``{file name: text}`` into ``folder``, all files or none.

    A thin form of :func:`hshc.fsio.publish_set` for one folder: every file is staged
    first and the set is published at once; no file may replace one of ``inputs``.
    With ``manifest`` the files an earlier hshc run wrote there and this one does not
    are removed.
    """
    return publish_set([OutputGroup(Path(folder), files, manifest=manifest)], inputs)

