"""Reading automata in any supported format, and writing a set of outputs atomically."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from hshc.des import Automaton
from hshc.errors import HshcError
from hshc.export import read_ads, read_gen, read_pitct_des
from hshc.fsio import OutputGroup, publish_set

__all__ = [
    "InputError",
    "SUPERVISOR_CHOICES",
    "adopt_attributes",
    "content_bytes",
    "load_automaton_file",
    "load_plant_file",
    "load_supervisor_folder",
    "read_quick_form",
    "supervisor_files_in",
    "write_files",
]


#: First line of the supervisor YAML files ``hshc synth`` writes.
YAML_HEADER = "# written by hshc synth; re-loadable\n"


class InputError(HshcError, ValueError):
    """An input file is missing, unreadable or of an unknown kind."""


def load_automaton_file(path: str | Path) -> Automaton:
    """Read an automaton from ``.gen`` (libFAUDES), ``.ads`` / ``.des`` (TCT) or hshc YAML.

    Parameters
    ----------
    path : str | Path
        The file.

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
        from hshc.export.yamlfmt import read_anonymous, read_columns

        data = p.read_bytes()
        if data.startswith(YAML_HEADER.encode()):  # a supervisor hshc wrote
            fast = read_anonymous(data)  # anonymous states: array operations on the bytes
            if fast is None:
                fast = read_columns(data.decode("utf-8", errors="replace"))  # a column at a time
            if fast is not None:
                return fast
        del data
        from hshc.model import load_automaton

        return load_automaton(p)
    raise InputError(
        f"{path}: unknown file kind {ext or '(none)'!r}; expected .gen, .ads, .des, .yaml or .yml"
    )


def load_plant_file(path: str | Path) -> list[Automaton]:
    """Plant components of a file: a system file's instances, or the one automaton.

    Parameters
    ----------
    path : str | Path
        The file.

    Raises
    ------
    InputError, hshc.model.ModelError, hshc.des.DESError
        As :func:`load_automaton_file` and :func:`hshc.model.load_system` raise them.
    """
    p = Path(path)
    if p.suffix.lower() in (".yaml", ".yml") and p.is_file():
        from hshc.model import load_model
        from hshc.model.models import SystemModel

        if isinstance(load_model(p), SystemModel):
            from hshc.model import load_system

            return list(load_system(p).components)
    return [load_automaton_file(p)]


def adopt_attributes(spec: Automaton, plants: list[Automaton]) -> Automaton:
    """``spec`` with the controllability and observability its events have in ``plants``.

    A specification file states no (or possibly stale) event attributes; the plant
    decides.  Events the plants lack keep the spec's own flags (supcon rejects them).

    Parameters
    ----------
    spec : Automaton
        The specification.
    plants : list[Automaton]
    """
    attrs: dict[str, tuple[bool, bool]] = {}
    for p in plants:
        attrs.update(p.event_attributes())
    ctrl = [
        attrs.get(e, (bool(c), True))[0]
        for e, c in zip(spec.events, spec.controllable, strict=True)
    ]
    obs = [
        attrs.get(e, (True, bool(o)))[1] for e, o in zip(spec.events, spec.observable, strict=True)
    ]
    return spec.replace(controllable=np.array(ctrl, bool), observable=np.array(obs, bool))


Content = str | bytes | Callable[[], Iterable[bytes | memoryview]]


def write_files(
    folder: str | Path,
    files: Mapping[str, Content],
    *,
    inputs: Iterable[Path] = (),
    manifest: bool = False,
    progress: Callable[[str], None] | None = None,
) -> list[Path]:
    """Write ``{relative name: content}`` into ``folder``, all files or none.

    A content is text, bytes, or a function returning UTF-8 chunks (large files are
    streamed, never held whole in memory; two threads format two files at once).  A
    thin form of :func:`hshc.fsio.publish_set` for one folder: every file is staged
    first and the set is published at once; no file may replace one of ``inputs``.
    With ``manifest`` the files an earlier hshc run wrote there and this one does not
    are removed.  ``progress`` is called with each name and size.

    Parameters
    ----------
    folder : str | Path
        The folder.
    files : Mapping[str, Content]
    inputs : Iterable[Path], optional
    manifest : bool, optional
    progress : Callable[[str], None] | None, optional
        Receives one line per step.
    """
    return publish_set(
        [OutputGroup(Path(folder), files, manifest=manifest)], inputs, progress=progress
    )


def content_bytes(content: Content) -> bytes:
    """The whole of a file content (text, bytes or a chunk function) as bytes.

    Parameters
    ----------
    content : Content
    """
    if isinstance(content, str):
        return content.encode("utf-8")
    if isinstance(content, bytes):
        return content
    return b"".join(content())


#: What :func:`load_supervisor_folder` picks from a folder ``hshc synth`` wrote.
SUPERVISOR_CHOICES = ("auto", "full", "reduced", "monolithic", "guards")

#: The supervisor as guards that ``hshc synth --method symbolic`` writes.
GUARDS_FILE = "S_guards.yaml"


def supervisor_files_in(folder: str | Path, which: str = "auto") -> list[Path]:
    """The supervisor YAML files of ``folder`` that :func:`load_supervisor_folder` loads.

    ``full``: every ``S_X.yaml`` (modular, one per spec); ``reduced``: ``S_X.reduced.yaml``
    where it exists, else ``S_X.yaml`` (a spec used directly has no reduced form);
    ``monolithic``: ``SUPER.yaml``; ``guards``: ``S_guards.yaml`` (the supervisor as
    guards over a model with variables, from ``hshc synth --method symbolic``); ``auto``:
    ``full`` if there is any ``S_X.yaml``, else ``monolithic`` if there is ``SUPER.yaml``,
    else ``guards``.

    Parameters
    ----------
    folder : str | Path
        The folder.
    which : str, optional

    Raises
    ------
    InputError
        ``which`` is unknown, or the folder holds no such file.
    """
    if which not in SUPERVISOR_CHOICES:
        raise InputError(f"supervisors {which!r}: expected one of {', '.join(SUPERVISOR_CHOICES)}")
    root = Path(folder)
    full = sorted(
        p
        for p in root.glob("S_*.yaml")
        if not p.name.endswith(".reduced.yaml") and p.name != GUARDS_FILE
    )
    mono, guards = root / "SUPER.yaml", root / GUARDS_FILE
    if which == "auto":
        if not full and not mono.is_file() and not guards.is_file():
            raise InputError(
                f"{folder}: no supervisor files S_*.yaml here, nor SUPER.yaml, nor "
                f"{GUARDS_FILE} (write them with: hshc synth SYSTEM --out DIR)"
            )
        which = "full" if full else "monolithic" if mono.is_file() else "guards"
    if which == "guards":
        if not guards.is_file():
            raise InputError(
                f"{folder}: no {GUARDS_FILE} here (write it with: hshc synth SYSTEM "
                "--method symbolic --out DIR)"
            )
        return [guards]
    if which == "monolithic":
        if not mono.is_file():
            raise InputError(
                f"{folder}: no SUPER.yaml here (write it with: hshc synth SYSTEM "
                "--mode monolithic --out DIR)"
            )
        return [mono]
    if not full:
        raise InputError(
            f"{folder}: no supervisor files S_*.yaml here (write them with: "
            "hshc synth SYSTEM --out DIR)"
        )
    if which == "reduced":
        return [
            p.with_name(p.stem + ".reduced.yaml")
            if p.with_name(p.stem + ".reduced.yaml").is_file()
            else p
            for p in full
        ]
    return full


def load_supervisor_folder(
    folder: str | Path, team_events: Iterable[str], which: str = "auto"
) -> list[Automaton]:
    """Load the supervisors ``hshc synth`` wrote into ``folder`` (see :func:`supervisor_files_in`).

    A reduced supervisor is returned under the name of the supervisor it stands for
    (``S_B3``, not ``S_B3_RED``), so either choice drops into the same place.

    Parameters
    ----------
    folder : path
        The ``--out`` folder of ``hshc synth``.
    team_events : iterable of str
        Every event of the team; a supervisor using another event is rejected.
    which : {"auto", "full", "reduced", "monolithic"}

    Raises
    ------
    InputError
        No such file (see :func:`supervisor_files_in`).
    hshc.model.ModelError
        A file does not load, or uses an event the team does not have.
    """
    from hshc.model import ModelError, load_automaton
    from hshc.model.errors import Diagnostic

    team = set(team_events)
    out: list = []
    for f in supervisor_files_in(folder, which):
        if f.name == GUARDS_FILE:
            out.append(_guards_runner(f, team))
            continue
        a = load_automaton(f)
        extra = sorted(a.event_set - team)
        if extra:
            raise ModelError(
                [
                    Diagnostic(
                        str(f),
                        1,
                        1,
                        f"supervisor uses event {extra[0]!r}, which no robot of the team has",
                    )
                ]
            )
        if f.name.endswith(".reduced.yaml"):
            a = a.renamed(f.name.removesuffix(".reduced.yaml"))
        out.append(a)
    return out


def _guards_runner(path: Path, team: set[str]):
    """``S_guards.yaml`` as an on-line supervisor: its guards evaluated as events come
    (:class:`hshc.model.data.DataRunner`), never expanded."""
    from hshc.model import ModelError, load_model
    from hshc.model.data import DataRunner
    from hshc.model.errors import Diagnostic

    model = load_model(path)
    if getattr(model, "data", None) is None:
        raise ModelError([Diagnostic(str(path), 1, 1, "not a supervisor as guards (no vars)")])
    extra = sorted(set(e.name for e in model.file.events) - team)
    if extra:
        raise ModelError(
            [Diagnostic(str(path), 1, 1, f"supervisor uses event {extra[0]!r}, which no robot has")]
        )
    return DataRunner(model)


def read_quick_form(
    plants: Sequence[str | Path],
    specs: Sequence[str | Path],
    progress: Callable[[str], None] = lambda _: None,
) -> tuple[list[Automaton], list[Automaton], str]:
    """Read the inputs of the quick form (``hshc synth --plant G ... --spec K ...``).

    Parameters
    ----------
    plants, specs : sequence of path
        Automaton files in any format :func:`load_automaton_file` reads; every spec
        adopts the plants' controllability (:func:`adopt_attributes`).
    progress : callable, optional
        Told ``reading inputs`` once the inputs are known to be complete.

    Returns
    -------
    (plants, specs, source)
        The automata, and the report's ``# input:`` text naming the files.

    Raises
    ------
    InputError
        No spec is given, or a file is missing or of an unknown kind.
    """
    if not specs:
        raise InputError("the quick form needs at least one --spec")
    progress("reading inputs")
    G = [load_automaton_file(p) for p in plants]
    K = [adopt_attributes(load_automaton_file(p), G) for p in specs]
    source = " ".join(
        [
            *(f"--plant {os.path.normpath(str(p))}" for p in plants),
            *(f"--spec {os.path.normpath(str(p))}" for p in specs),
        ]
    )
    return G, K, source


def _register_kinds() -> None:
    """The automaton files of other tools, as kinds of :data:`hshc.model.kinds.FILE_KINDS`."""
    from hshc.model.kinds import FileKind, register

    for name, tool in (("gen", "libFAUDES"), ("ads", "TCT"), ("des", "pitct")):
        register(
            FileKind(
                name,
                load_automaton_file,
                f"hshc synth --plant/--spec, hshc diagram ({tool})",
                suffix=f".{name}",
            )
        )


_register_kinds()
