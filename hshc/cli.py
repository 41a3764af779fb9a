"""The ``hshc`` command line: validate, synth, diagram, schema, simulate, review.

Bad input never produces a traceback: every error is printed as
``path:line:column: message`` (or a one-line reason) on stderr with exit code 2, and
nothing is written.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer

from hshc import __version__
from hshc.errors import HshcError
from hshc.ostune import keep_freed_memory

app = typer.Typer(
    name="hshc",
    help=(
        "Supervisory control of heterogeneous robot teams: YAML models -> synthesis -> "
        "PyBullet execution.\n\n"
        "Examples:\n\n"
        "  hshc validate models/\n\n"
        "  hshc synth models/field_team.yaml --out out/\n\n"
        "  hshc synth --plant m1.gen --plant m2.gen --spec buf.ads --json out.json --out out/\n\n"
        "  hshc diagram out/S_A1.yaml --out s_a1.svg\n\n"
        "  hshc simulate scenarios/case1.yaml --out out/case1\n\n"
        "  hshc review origin/main HEAD"
    ),
    no_args_is_help=True,
    add_completion=True,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Mode(StrEnum):
    """Synthesis mode of ``hshc synth --mode``."""

    modular = "modular"
    monolithic = "monolithic"


class Method(StrEnum):
    """How ``hshc synth --method`` explores products."""

    auto = "auto"
    explicit = "explicit"
    symmetric = "symmetric"
    symbolic = "symbolic"


class ReviewFormat(StrEnum):
    """Output format of ``hshc review --format``."""

    markdown = "markdown"
    text = "text"


#: How much ``hshc`` says on stderr while it works: 0 quiet, 1 normal, 2 verbose.
_VERBOSITY = {"level": 1}

EXIT_INPUT = 2


class _Fail(HshcError):
    """A user-facing failure of the command line itself: message printed, exit code 2."""


def _file_kinds(path: Path | None = None) -> None:
    """Import the owners of the upper layers' file kinds (they register themselves in
    :data:`hshc.model.kinds.FILE_KINDS`): the automaton files of other tools, scenarios,
    campaigns.  With ``path``, only when the file is not of a kind already registered
    (a model file needs none of them: no import cost for it)."""
    if path is not None:
        from hshc.model.kinds import kind_of

        if kind_of(path) is not None:
            return
    import hshc.campaign  # noqa: F401
    import hshc.sim.scenario  # noqa: F401
    import hshc.synthesis.io  # noqa: F401


def _err(msg: str) -> None:
    typer.echo(msg.rstrip("\n"), err=True)


#: The exceptions that are the user's input problems, by module (imported lazily).
@contextmanager
def _user_errors() -> Iterator[None]:
    """Turn every input problem into a clear message and exit code 2: every error of hshc
    is an :class:`hshc.errors.HshcError` (one clause, not a list of nine types)."""
    try:
        yield
    except HshcError as e:
        _err(str(e))
        raise typer.Exit(EXIT_INPUT) from None
    except MemoryError as e:
        _err(f"out of memory: {e}")
        raise typer.Exit(EXIT_INPUT) from None
    except OSError as e:
        where = e.filename if e.filename is not None else "output"
        _err(f"{where}: {e.strerror or e}")
        raise typer.Exit(EXIT_INPUT) from None


def _check_writable(path: Path, *, folder: bool) -> None:
    """Fail before any work is written if ``path`` cannot be the output it should be."""
    if folder and path.exists() and not path.is_dir():
        raise _Fail(f"{path}: exists and is not a folder")
    if not folder and path.is_dir():
        raise _Fail(f"{path}: is a folder, expected a file name")
    if not folder:
        from hshc.fsio import check_output_file

        check_output_file(path)  # a device, FIFO or link is refused, never replaced
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise _Fail(f"{parent}: exists and is not a folder")
            break


def _need_file(path: Path) -> None:
    """Fail unless ``path`` is a regular file, saying what it is instead."""
    import stat

    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise _Fail(f"{path}: no such file") from None
    except OSError as e:
        raise _Fail(f"{path}: cannot read it ({e.strerror or e})") from None
    if stat.S_ISDIR(mode):
        raise _Fail(f"{path}: is a folder, expected a YAML file")
    if not stat.S_ISREG(mode):
        what = (
            "a FIFO (named pipe)"
            if stat.S_ISFIFO(mode)
            else "a device"
            if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "a socket"
        )
        raise _Fail(f"{path}: is {what}, not a regular file; expected a YAML file")


def _version(value: bool) -> None:
    if value:
        typer.echo(f"hshc {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="Print no progress (errors and warnings still).")
    ] = False,
    verbose: Annotated[
        bool,
        typer.Option(
            "--verbose",
            "-v",
            help="Print every step and every file written, with sizes and elapsed time.",
        ),
    ] = False,
) -> None:
    """hshc command line."""
    _VERBOSITY["level"] = 0 if quiet else (2 if verbose else 1)


def _empty_argument(argv: list[str]) -> bool:
    """Whether an argument is empty: ``Path('')`` is ``.``, so an unset ``$OUT`` would
    silently mean "this folder" (and ``review '' HEAD`` review the working folder)."""
    if any(not a.strip() for a in argv):
        _err(
            "an empty argument was given (is a variable such as $BASE or $OUT unset?); "
            "every path, revision and value must be non-empty"
        )
        return True
    return False


# ------------------------------------------------------------------ validate
@app.command()
def validate(
    paths: Annotated[
        list[Path],
        typer.Argument(
            metavar="PATH...", help="Files or folders (recursed): YAML models, .gen, .ads, .des."
        ),
    ],
) -> None:
    """Check model and automaton files; one summary line per file, every problem as
    path:line:column.  Reads every format the other commands read: YAML models, libFAUDES
    .gen, TCT .ads and pitct .des files.

    \b
    Example: hshc validate models/ specs/
    """
    from hshc.model.kinds import suffixes, validate_file
    from hshc.model.loader import display_path

    if any(p.is_dir() for p in paths):
        _file_kinds()  # every suffix a folder may hold
    known = suffixes()

    bad = 0
    for p in paths:
        if not p.exists():
            _err(f"{p}: no such file or folder")
            bad += 1
            continue
        files = (
            sorted(
                x
                for x in p.rglob("*")
                if x.suffix.lower() in known
                and x.is_file()
                and not any(part.startswith(".") for part in x.relative_to(p).parts)
            )
            if p.is_dir()
            else [p]
        )
        for f in files:
            _file_kinds(f)
            diags = validate_file(f)
            if diags:
                bad += 1
                for d in diags:
                    _err(str(d))
                typer.echo(f"{display_path(f)}: {len(diags)} problem(s)")
            else:
                typer.echo(f"{display_path(f)}: ok")
    if bad:
        raise typer.Exit(EXIT_INPUT)


# ------------------------------------------------------------------ synth
def _progress() -> tuple[Callable[[str], None], Callable[[], None]]:
    """Progress on stderr: a rich status line on a terminal, plain lines in a pipe or CI log.

    Every message is shown with the time elapsed since the command started; in a pipe,
    file-by-file messages (``wrote ...``) only with ``--verbose``.  ``--quiet``: nothing.
    """
    level = _VERBOSITY["level"]
    if level == 0:
        return (lambda _msg: None), (lambda: None)
    start = time.perf_counter()

    def stamp(msg: str) -> str:
        return f"[{time.perf_counter() - start:6.1f} s] {msg}"

    if not sys.stderr.isatty():

        def line(msg: str) -> None:
            if level >= 2 or not msg.startswith("wrote "):
                typer.echo(f"hshc: {stamp(msg)}", err=True)

        return line, (lambda: None)
    from rich.console import Console
    from rich.status import Status

    console = Console(stderr=True)
    status = Status("working", console=console)
    status.start()

    def update(msg: str) -> None:
        if level >= 2:
            console.log(stamp(msg))
        status.update(stamp(msg))

    return update, status.stop


def _parse_params(items: list[str]) -> dict[str, str]:
    out = {}
    for it in items:
        if "=" not in it:
            raise _Fail(f"--param {it!r}: expected NAME=VALUE, e.g. --param n_ugv=4")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


@app.command()
def synth(
    system: Annotated[
        Path | None, typer.Argument(metavar="[SYSTEM]", help="A kind: system YAML file.")
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", metavar="DIR", help="Folder for the outputs.")
    ] = Path("out"),
    mode: Annotated[
        Mode | None,
        typer.Option(help="Synthesis mode (default: the system file's synthesis.mode)."),
    ] = None,
    json_path: Annotated[
        Path | None,
        typer.Option("--json", metavar="FILE", help="Also write the JSON summary to this file."),
    ] = None,
    plant: Annotated[
        list[Path] | None,
        typer.Option(
            "--plant",
            metavar="FILE",
            help="Quick form: a plant component (.gen, .ads or YAML); repeatable.",
        ),
    ] = None,
    spec: Annotated[
        list[Path] | None,
        typer.Option(
            "--spec",
            metavar="FILE",
            help="Quick form: a specification (.gen, .ads or YAML); repeatable.",
        ),
    ] = None,
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            "-p",
            metavar="NAME=VALUE",
            help="Override a system parameter, e.g. -p n_ugv=4; repeatable.",
        ),
    ] = None,
    max_states: Annotated[
        int | None, typer.Option(metavar="N", help="Stop any product larger than this many states.")
    ] = None,
    formats: Annotated[
        str | None,
        typer.Option(
            "--formats",
            metavar="LIST",
            help="Supervisor files to write, comma-separated among yaml, gen, ads, dot, svg "
            "(default: yaml,gen,ads and dot for supervisors of at most 1,000 states, ads only "
            "up to TCT's limit of 2,000,000 states, only gen above 1,000,000 transitions); listed "
            "drawings are written whatever the size.",
        ),
    ] = None,
    svg: Annotated[
        bool, typer.Option("--svg", help="Also render the diagrams as SVG (needs Graphviz).")
    ] = False,
    svg_budget: Annotated[
        float,
        typer.Option(
            "--svg-budget",
            metavar="SECONDS",
            help="Time each SVG layout may take: dot first, then the faster sfdp (straight "
            "edges; at once above 1,000 edges); a drawing over budget with both is skipped "
            "with a warning.",
        ),
    ] = 10.0,
    method: Annotated[
        Method,
        typer.Option(
            help="How products are explored (auto: explicit up to 25,000 plant states, then "
            "the exact symmetry reduction of identical instances; symbolic: one supervisor "
            "on BDDs, written as a guard per controllable event)."
        ),
    ] = Method.auto,
    progress: Annotated[
        bool,
        typer.Option(
            "--progress",
            help="Print each step (product or abstraction, and its size) as a "
            "line on stderr (as --verbose does).",
        ),
    ] = False,
    strict: Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Exit 1 on a bad verdict: an empty supervisor, a blocking or "
            "conflicting closed loop, modular smaller than centralized.",
        ),
    ] = False,
    localize: Annotated[
        bool,
        typer.Option(
            "--localize",
            help="Also split every supervisor into local controllers, one per robot of its "
            "plant (Cai & Wonham supervisor localization, TCT localize), written as "
            "DIR/local/<supervisor>__<robot>.*, with their sizes, control equivalence and "
            "the other robots' events each robot must hear in the report.",
        ),
    ] = False,
) -> None:
    """Synthesize supervisors and write report.txt, synthesis.json and each supervisor.

    \b
    Team form:  hshc synth models/field_team.yaml --out out/ [--mode modular|monolithic]
    Quick form: hshc synth --plant A.gen --plant B.gen --spec C.gen --json out.json --out DIR

    Outputs (in DIR): report.txt (TCT-style log, verdicts with shortest witnesses, control
    data), synthesis.json (schemas/synthesis.schema.json), and every supervisor as .yaml,
    .gen, .ads and .dot (drawings only up to 1,000 states, .ads up to TCT's limit of
    2,000,000, only .gen above 1,000,000 transitions, unless --formats asks), reduced
    supervisors as S_X.reduced.*, long control data as S_XDAT.txt.  Bad verdicts are
    printed as warnings; with --strict they exit 1.  A supervisor computed on the symmetry
    quotient of a large team goes to DIR/orbits/ (its events are group.event@state; run
    it with hshc.synthesis.verified_supervisors).  --localize adds one local controller
    per robot and supervisor in DIR/local/.
    """
    from hshc.des import DEFAULT_MAX_STATES

    keep_freed_memory()
    limit = DEFAULT_MAX_STATES if max_states is None else max_states
    with _user_errors():
        if limit < 1:
            raise _Fail(f"--max-states {limit}: must be at least 1")
        if not svg_budget > 0:
            raise _Fail(f"--svg-budget {svg_budget:g}: must be more than 0 seconds")
        for target in (out, *([json_path] if json_path else [])):
            _check_writable(target, folder=target is out)
        asked = _parse_formats(formats)
        if system is not None and (plant or spec):
            raise _Fail("give either a system file or --plant/--spec, not both")
        if system is None and not plant:
            raise _Fail("nothing to synthesize: give a system file or --plant ... --spec ...")
        if progress:  # every step as a line, as --verbose
            _VERBOSITY["level"] = max(_VERBOSITY["level"], 2)
        if method is Method.symbolic:
            if localize:
                raise _Fail(
                    "--localize needs explicit supervisors: not with --method symbolic "
                    "(its supervisor is a guard per event)"
                )
            _synth_symbolic(system, plant, spec, json_path, mode, param, out, strict)
            return
        update, stop = _progress()
        try:
            if system is not None:
                res, source, inputs = _synth_system(
                    system,
                    mode.value if mode else None,
                    _parse_params(param or []),
                    limit,
                    update,
                    method.value,
                )
            else:
                res, source = _synth_quick(plant or [], spec or [], limit, update)
                inputs = [*(plant or []), *(spec or [])]
            from hshc.export import has_graphviz
            from hshc.fsio import OutputGroup, publish_set
            from hshc.synthesis import output_files
            from hshc.synthesis.report import dumps, synthesis_json

            wants_svg = svg or (asked is not None and "svg" in asked)
            if wants_svg and not has_graphviz():
                _err(
                    "warning: Graphviz 'dot' not found, SVG diagrams skipped "
                    "(install it, e.g. apt-get install graphviz)"
                )
            locs = None
            if localize:
                from hshc.synthesis.localization import localize_result

                locs = localize_result(res, update)
            skipped: list[str] = []
            files = output_files(
                res,
                source,
                formats=asked,
                svg=svg,
                svg_ok=not wants_svg or has_graphviz(),
                localization=locs,
                svg_budget=svg_budget,
                progress=update,
                warnings=skipped,
            )
            update("writing files")
            groups = [OutputGroup(out, files, command="synth")]
            if json_path is not None:
                groups.append(
                    OutputGroup(
                        json_path.parent,
                        {json_path.name: dumps(synthesis_json(res, locs))},
                        manifest=False,
                    )
                )
            publish_set(groups, inputs, progress=update)
        finally:
            stop()
    for w in [*res.warnings, *skipped]:
        _err(f"warning: {w}")
    typer.echo(f"wrote {len(files)} files to {out}")
    if strict and res.warnings:
        raise typer.Exit(EXIT_REGRESSION)


def _parse_formats(text: str | None) -> list[str] | None:
    from hshc.synthesis.report import FORMATS

    if text is None:
        return None
    items = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in items if f not in FORMATS]
    if bad or not items:
        raise _Fail(f"--formats {text!r}: expected a comma-separated list of {', '.join(FORMATS)}")
    return items


def _synth_symbolic(
    system: Path | None,
    plant: list[Path] | None,
    spec: list[Path] | None,
    json_path: Path | None,
    mode: Mode | None,
    param: list[str] | None,
    out: Path,
    strict: bool,
) -> None:
    """``hshc synth SYSTEM --method symbolic``: one supervisor on BDDs, as guards
    (report.txt and S_guards.yaml, the closed loop as a model with variables)."""
    from hshc.fsio import OutputGroup, publish_set
    from hshc.model import load_system
    from hshc.model.kinds import expect_kind
    from hshc.synthesis.guarded import symbolic_synthesis

    if system is None or plant or spec or json_path is not None or mode is not None:
        raise _Fail(
            "--method symbolic takes a system file, without --plant/--spec, --json or "
            "--mode: it computes one supervisor for all specifications on BDDs"
        )
    if not system.is_file():
        raise _Fail(f"{system}: no such file")
    expect_kind(system, "system")
    update, stop = _progress()
    try:
        sysm = load_system(system, _parse_params(param or []) or None)
        res = symbolic_synthesis(sysm, progress=update)
        files = {"report.txt": res.report(), "S_guards.yaml": res.model_text}
        update("writing files")
        publish_set([OutputGroup(out, files, command="synth")], list(sysm.sources), progress=update)
    finally:
        stop()
    for w in res.warnings:
        _err(f"warning: {w}")
    typer.echo(f"wrote {len(files)} files to {out}")
    typer.echo(f"{res.timing()}; peak {res.peak_nodes:,} live BDD nodes")
    if strict and res.warnings:
        raise typer.Exit(EXIT_REGRESSION)


def _synth_system(
    path: Path,
    mode: str | None,
    params: dict[str, str],
    limit: int,
    update: Callable[[str], None],
    method: str = "auto",
) -> tuple[Any, str, list[Path]]:
    from hshc.model import load_system
    from hshc.model.kinds import expect_kind
    from hshc.model.loader import display_path
    from hshc.synthesis import synthesize

    _need_file(path)
    _file_kinds(path)
    expect_kind(path, "system")
    sysm = load_system(path, params or None)
    res = synthesize(sysm, mode=mode, method=method, max_states=limit, progress=update)
    source = display_path(path)
    if params:
        source += "  (" + ", ".join(f"{k}={v}" for k, v in sorted(params.items())) + ")"
    return res, source, list(sysm.sources)


def _synth_quick(
    plants: list[Path], specs: list[Path], limit: int, update: Callable[[str], None]
) -> tuple[Any, str]:
    from hshc.synthesis import quick
    from hshc.synthesis.io import read_quick_form

    G, K, source = read_quick_form(plants, specs, update)
    return quick(G, K, max_states=limit, progress=update), source


# ------------------------------------------------------------------ diagram
#: Largest automaton ``hshc diagram`` draws (a DOT file of ~30 bytes per state and edge).
MAX_DIAGRAM_STATES = 100_000


def _graphviz_formats() -> list[str]:
    import graphviz

    return sorted(graphviz.FORMATS)


@app.command()
def diagram(
    file: Annotated[
        Path, typer.Argument(metavar="FILE", help="A model or result: YAML, .gen, .ads or .des.")
    ],
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            "-o",
            metavar="FILE",
            help="Output file; its extension chooses the format (.dot, .svg, .png, .pdf...).",
        ),
    ],
    fmt: Annotated[
        str | None,
        typer.Option(
            "--format",
            "-f",
            metavar="FORMAT",
            help="dot or any Graphviz output format (svg, png, pdf...); default: the "
            "extension of --out.",
        ),
    ] = None,
    plant: Annotated[
        list[Path] | None,
        typer.Option(
            "--plant",
            metavar="FILE",
            help="Highlight the events this supervisor disables on this plant: a system "
            "file, or plant components (.gen, .ads, YAML); repeatable.",
        ),
    ] = None,
) -> None:
    """Draw an automaton: initial arrow, marked states double-circled, uncontrollable
    transitions dashed; with --plant, the supervisor's disabled events in red.

    \b
    Examples:
      hshc diagram out/S_A1.yaml --out s_a1.svg --plant models/field_team.yaml
      hshc diagram models/uav.yaml --out uav.pdf
      hshc diagram out/S_A1.gen --out s_a1.dot

    SVG, PNG, PDF and every other Graphviz format are rendered by Graphviz (the graphviz
    Python package runs its dot program: apt-get install graphviz); DOT needs nothing.
    """
    from hshc.export import to_dot
    from hshc.synthesis import load_automaton_file, write_files
    from hshc.synthesis.io import load_plant_file

    with _user_errors():
        kind = (fmt or out.suffix.lstrip(".") or "dot").lower()
        if kind != "dot" and kind not in _graphviz_formats():
            raise _Fail(
                f"--format {kind!r}: expected dot or a Graphviz format such as svg, "
                "png or pdf" + ("" if fmt else f" (from the extension of {out})")
            )
        A = load_automaton_file(file)
        if A.n_states > MAX_DIAGRAM_STATES:
            raise _Fail(
                f"{file}: {A.n_states} states are too many for a diagram (at most "
                f"{MAX_DIAGRAM_STATES}); draw a reduced supervisor instead"
            )
        disabled = None
        if plant:
            from hshc.des import condat

            G = [c for p in plant for c in load_plant_file(p)]
            disabled = {k: set(v) for k, v in condat(G, A).items()}
        text = to_dot(A, disabled=disabled)
        _check_writable(out, folder=False)
        if kind == "dot":
            data: str | bytes = text
        else:
            from hshc.export import render_bytes

            data = render_bytes(text, kind)
        write_files(out.parent, {out.name: data}, inputs=[file, *(plant or [])])
    typer.echo(f"wrote {out}")


# ------------------------------------------------------------------ schema
@app.command()
def schema(
    out: Annotated[
        Path, typer.Option("--out", "-o", metavar="DIR", help="Folder for the schema files.")
    ] = Path("schemas"),
    reference: Annotated[
        Path | None,
        typer.Option(
            "--reference",
            metavar="DIR",
            help="Also write the language reference (Markdown, one page per kind) into DIR "
            "(docs/reference); its examples are quoted from the repository's files.",
        ),
    ] = None,
) -> None:
    """Write the JSON Schema of every file kind (<kind>.schema.json) for editors, and of
    the synthesis.json that 'hshc synth' writes (synthesis.schema.json).

    Put this first line in a model file to get completion and checking in editors that
    use yaml-language-server:

    \b
      # yaml-language-server: $schema=schemas/automaton.schema.json
    """
    from hshc.model.kinds import schema_texts

    _file_kinds()
    from hshc.synthesis import write_files

    with _user_errors():
        from hshc.synthesis.schema import synthesis_schema_text

        files = schema_texts()  # every input kind of the registry
        files["synthesis.schema.json"] = synthesis_schema_text()  # the output
        write_files(out, files)
        pages = reference_pages() if reference is not None else {}
        if reference is not None:
            write_files(reference, pages)
    for k in sorted(files):
        typer.echo(f"wrote {out / k}")
    for k in sorted(pages):
        typer.echo(f"wrote {reference / k}")  # type: ignore[operator]


def reference_pages(root: Path | None = None) -> dict[str, str]:
    """The pages of docs/reference (``hshc schema --reference``), generated from every
    registered kind's schema, the repository's files and the simulator's sources.

    Parameters
    ----------
    root : Path, optional
        The repository whose models, specs, scenarios and campaigns give the examples
        (default: the one this hshc is in).

    Returns
    -------
    dict
        File name -> Markdown text.
    """
    import json

    from hshc.model.docgen import read_documents
    from hshc.model.docgen import reference_pages as pages
    from hshc.model.kinds import FILE_KINDS
    from hshc.model.schema import HybridEventDecl
    from hshc.sim.robots.signals import SOURCES

    _file_kinds()
    root = root if root is not None else Path(__file__).resolve().parents[1]
    schemas = {
        name: json.loads(text)
        for name, k in FILE_KINDS.items()
        if (text := k.schema_text()) is not None
    }
    effect = HybridEventDecl.model_json_schema()["properties"]["effect"]
    effects = [v for b in effect["anyOf"] for v in b.get("enum", [])]
    documents = read_documents(root, ("specs", "models", "scenarios", "campaigns", "examples"))
    from hshc.control.registry import BODIES, CONTROLLERS, TERMS
    from hshc.model.docgen import controllers_page

    ctl = {
        n: {"body": c.body, "terms": c.terms, "params": c.params, "description": c.description}
        for n, c in CONTROLLERS.items()
    }
    sources = {k: sorted(v) for k, v in SOURCES.items()}
    return pages(schemas, documents, sources, effects, controllers_page(ctl, TERMS, BODIES))


# ------------------------------------------------------------------ simulate
class Supervision(StrEnum):
    """--supervision choices."""

    on = "on"
    off = "off"


class Executive(StrEnum):
    """--executive choices."""

    priority = "priority"
    random = "random"


class Bus(StrEnum):
    """``hshc simulate --bus`` choices."""

    none = "none"
    zenoh = "zenoh"


def _progress_bar() -> tuple[Callable[[float, float], None], Callable[[], None]]:
    """A rich progress bar of simulated time on a terminal; silence otherwise."""
    if not sys.stderr.isatty():
        return (lambda _t, _l: None), (lambda: None)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("simulating"),
        BarColumn(),
        TextColumn("{task.completed:.0f}/{task.total:.0f} s simulated"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    )
    task = bar.add_task("sim", total=1.0)
    bar.start()

    def update(t: float, limit: float) -> None:
        bar.update(task, completed=t, total=limit)

    return update, bar.stop


@app.command()
def simulate(
    scenario: Annotated[
        Path, typer.Argument(metavar="SCENARIO", help="A kind: scenario YAML file.")
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", metavar="DIR", help="Folder for the outputs.")
    ] = Path("sim_out"),
    gui: Annotated[bool, typer.Option("--gui", help="Open the PyBullet window.")] = False,
    gif: Annotated[
        bool,
        typer.Option(
            "--gif",
            help="Also render animation.gif offscreen (640x480, 5 frames per simulated "
            "second; rendering makes the run about 20x slower).",
        ),
    ] = False,
    mp4: Annotated[
        bool,
        typer.Option("--mp4", help="Also write animation.mp4 (H.264, the same frames as --gif)."),
    ] = False,
    seed: Annotated[
        int | None,
        typer.Option("--seed", metavar="N", help="Seed of the run (default: the scenario's seed)."),
    ] = None,
    supervisors: Annotated[
        str | None,
        typer.Option(
            "--supervisors",
            metavar="DIR|local",
            help="Folder written by 'hshc synth': its S_*.yaml, or SUPER.yaml of --mode "
            "monolithic (default: synthesize in process).  local: synthesize, localize "
            "to one local controller per robot and run them distributed, the events "
            "sent as messages over the radio graph (writes messages.csv; a folder "
            "named local: ./local/).",
        ),
    ] = None,
    reduced: Annotated[
        bool,
        typer.Option(
            "--reduced",
            help="With --supervisors, run the reduced supervisors "
            "S_*.reduced.yaml (same closed loop, fewer states).",
        ),
    ] = False,
    max_time: Annotated[
        float | None,
        typer.Option(
            "--max-time", metavar="SECONDS", help="Stop after this much simulated time (s)."
        ),
    ] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
    mcap: Annotated[
        bool,
        typer.Option(
            "--mcap",
            help="Also write run.mcap, a Foxglove recording (3D scene, poses, states "
            "of robots and supervisors, events).",
        ),
    ] = False,
    html: Annotated[
        bool,
        typer.Option(
            "--html",
            help="Also write replay.html, a self-contained replay page (world, "
            "supervisors' diagrams, event log on one time slider).",
        ),
    ] = False,
    supervision: Annotated[
        Supervision,
        typer.Option(
            "--supervision",
            help="off: every controllable event enabled (the plant alone), an "
            "ablation the specification monitor measures.",
        ),
    ] = Supervision.on,
    executive: Annotated[
        Executive,
        typer.Option(
            "--executive",
            help="priority: the event generator's choice; random: a seeded "
            "uniform choice among every enabled event the plant can take (a stress test).",
        ),
    ] = Executive.priority,
    bus: Annotated[
        Bus,
        typer.Option(
            "--bus",
            help="zenoh: the supervisors answer from a running 'hshc serve' of the same "
            "system (the simulator is its plant); none: in process.",
        ),
    ] = Bus.none,
    connect: Annotated[
        str,
        typer.Option(
            "--connect", metavar="ENDPOINT", help="With --bus zenoh: where serve listens."
        ),
    ] = "tcp/127.0.0.1:7447",
    prefix: Annotated[
        str | None,
        typer.Option("--prefix", metavar="KEY", help="With --bus zenoh: key prefix of serve."),
    ] = None,
) -> None:
    """Run a scenario in PyBullet under the synthesized supervisors.

    \b
    Example: hshc simulate scenarios/case1.yaml --out out/case1 [--gui] [--gif] [--seed 3]

    Writes trace.csv (time,robot,state,event), telemetry.csv (50 Hz), summary.json,
    trajectories.png, states.png, events.png, relative_distance.png, uav.png, ugv.png,
    map.png (the shared occupancy map), comm.png (the radio graph over time) and, with
    --gif, animation.gif; with --mp4 animation.mp4; with --mcap run.mcap; with --html
    replay.html; with --supervisors local messages.csv (the event messages).
    """
    with _user_errors():
        if seed is not None and seed < 0:
            raise _Fail(f"--seed {seed}: must be >= 0")
        if max_time is not None and not max_time > 0:
            raise _Fail(f"--max-time {max_time}: must be > 0")
        _check_writable(out, folder=True)
        _need_file(scenario)
        if (
            gui
            and sys.platform.startswith("linux")
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
        ):
            raise _Fail(
                "--gui needs a display, and DISPLAY is not set; run without --gui "
                "(or under xvfb-run)"
            )
        from hshc.sim.outputs.files import PlotWorkers, write_outputs

        if mp4:
            try:
                import imageio_ffmpeg  # noqa: F401
            except ImportError:
                raise _Fail("--mp4 needs imageio-ffmpeg: pip install 'hshc[sim]'") from None
        if mcap:  # a missing package is reported before the run, not after it
            from hshc.sim.outputs.recording import check_available

            check_available()

        # plot helpers import matplotlib on the other core while this process simulates
        workers = PlotWorkers() if not no_plots else None
        try:
            from hshc.sim.runner import load_supervisors
            from hshc.sim.runner import simulate as run_simulation
            from hshc.sim.scenario import load_scenario

            local = _asks_local(supervisors, reduced, supervision, bus)
            scn = load_scenario(scenario)
            folder = None if supervisors is None or local else Path(supervisors)
            sups = None
            if folder is not None:
                sups = load_supervisors(folder, scn, "reduced" if reduced else "auto")
            _check_supervisors(folder, sups)
            client = _bus_hook(connect, prefix, scn.system) if _asks_bus(supervision, bus) else None
            update, stop = _progress_bar()
            try:
                res = run_simulation(
                    scn,
                    gui=gui,
                    gif=gif or mp4,
                    seed=seed,
                    supervisors=sups,
                    max_time=max_time,
                    progress=update,
                    supervision=supervision is Supervision.on,
                    executive=executive.value,
                    bus=client,
                    distributed=local,
                )
            except ValueError as e:
                _control_failure(scenario, e)
                raise
            finally:
                stop()
                if client is not None:
                    client.close()
            inputs = [scenario, *scn.system.sources]
            if folder is not None and folder.is_dir():
                inputs += sorted(folder.iterdir())
            written = write_outputs(
                res,
                out,
                plots=not no_plots,
                workers=workers,
                inputs=inputs,
                mcap=mcap,
                html=html,
                gif=gif,
                mp4=mp4,
            )
        finally:
            if workers is not None:
                workers.close()
    s = res.summary
    typer.echo(
        f"{s['scenario']}: {s['sim_time_s']:.1f} s simulated in {s['wall_time_s']:.1f} s "
        f"(x{s['real_time_factor']}), mission_complete={s['mission_complete']}, "
        f"collisions={s['collisions']}, monitor_violations={s['monitor_violations']}, "
        f"spec_violations={s['spec_violations']}, "
        f"invariant_violations={s['invariant_violations']}" + _unfinished(s)
    )
    typer.echo(f"wrote {len(written)} files to {out}")


def _asks_local(supervisors: str | None, reduced: bool, supervision: Any, bus: Bus) -> bool:
    """Whether ``--supervisors local`` asks for distributed execution (issue 27), and
    that nothing else given contradicts it."""
    if supervisors != "local":
        return False
    if reduced:
        raise _Fail("--reduced needs a folder of supervisors; --supervisors local localizes")
    if supervision.value == "off":
        raise _Fail("--supervisors local runs local controllers; it needs --supervision on")
    if bus is Bus.zenoh:
        raise _Fail("--supervisors local and --bus zenoh: choose one way to run the supervisors")
    return True


def _unfinished(s: dict) -> str:
    """``; not complete (max_time): ugv1 in B3 since 44.70 s at (5.50, 0.01), ...``."""
    from hshc.sim.result import unfinished_text

    return "" if s["mission_complete"] else f"; {unfinished_text(s)}"


def _check_supervisors(folder: Path | None, sups: list[Any] | None) -> None:
    """An empty supervisor (a specification with no reachable marked state) cannot run."""
    for a in sups or []:
        if getattr(a, "is_empty", False):  # an on-line supervisor is never empty
            f = folder / f"{a.name}.yaml" if folder is not None else Path(a.name)
            raise _Fail(
                f"{f}:1:1: supervisor {a.name!r} is empty (its specification "
                "reaches no marked state), so no robot may do anything; fix the "
                "specification"
            )


def _control_failure(scenario: Path, e: ValueError) -> None:
    """A controller parameter out of its range is a user error (exit 2), not a crash."""
    from hshc.control.errors import ControlError

    if isinstance(e, ControlError):
        raise _Fail(
            f"{scenario}:1:1: a controller parameter of the team is out of range: "
            f"{e} (declare 'min'/'max' on the model's parameter to have "
            "'hshc validate' check it)"
        ) from None


# ------------------------------------------------------------------ serve (issue 28)
def _asks_bus(supervision: Any, bus: Bus) -> bool:
    """Whether the run asks a supervisor process (``--bus zenoh`` needs supervision on)."""
    if bus is Bus.zenoh and supervision.value == "off":
        raise _Fail("--bus zenoh runs the supervisors of a process; it needs --supervision on")
    return bus is Bus.zenoh


class _BusHook:
    """``simulate(bus=...)``: wraps the run's bank in a :class:`hshc.deploy.bus.BusBank`."""

    def __init__(self, connect: str, prefix: str, system: Any):
        from hshc.deploy.bus import BusClient

        self.owner = {team: r for r, m in system.event_map.items() for team in m.values()}
        self.client = BusClient(prefix, list(system.instances), [connect])

    def __call__(self, bank: Any) -> Any:
        from hshc.deploy.bus import BusBank

        return BusBank(bank, self.client, self.owner)

    def close(self) -> None:
        self.client.close()


def _bus_hook(connect: str, prefix: str | None, system: Any) -> _BusHook:
    return _BusHook(connect, prefix or f"hshc/{system.name}", system)


@app.command()
def serve(
    system: Annotated[Path, typer.Argument(metavar="SYSTEM", help="A kind: system YAML file.")],
    listen: Annotated[
        str, typer.Option("--listen", metavar="ENDPOINT", help="Zenoh endpoint to listen on.")
    ] = "tcp/127.0.0.1:7447",
    prefix: Annotated[
        str | None,
        typer.Option("--prefix", metavar="KEY", help="Key prefix (default: hshc/<system name>)."),
    ] = None,
    param: Annotated[
        list[str] | None,
        typer.Option("--param", "-p", metavar="NAME=VALUE", help="Override a system parameter."),
    ] = None,
) -> None:
    """Run the supervisors of a system as a process on Eclipse Zenoh until stopped.

    \b
    It runs until SIGTERM or Ctrl-C.  To try it: hshc serve models/field_team.yaml, and in
    another shell: hshc simulate scenarios/case1.yaml --bus zenoh --out out/bus

    Robots report events on PREFIX/robot/<robot>/event; after every event the process
    publishes PREFIX/state and each robot's PREFIX/robot/<robot>/enabled (JSON, see
    docs/deploy.md); PREFIX/snapshot answers queries.  A robot without its liveliness
    token PREFIX/alive/<robot> is stale: its enabled set is empty.  Peer mode, multicast
    scouting off, only the endpoint given.  Needs: pip install 'hshc[deploy]'.
    """
    with _user_errors():
        from hshc.deploy.bus import serve_team
        from hshc.des import DEFAULT_MAX_STATES
        from hshc.model import load_system

        params = _parse_params(param or [])
        sups, _owners, _inputs = _team_supervisors(system, params, DEFAULT_MAX_STATES)
        sysm = load_system(system, params or None)
        robot_events = {r: list(m.values()) for r, m in sysm.event_map.items()}
        key = prefix or f"hshc/{sysm.name}"
        server = serve_team(sups, robot_events, sysm.name, key, [listen])
    typer.echo(
        f"serving {len(sups)} supervisors of {sysm.name} on {listen} under {key}/", err=False
    )
    sys.stdout.flush()
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        server.close()


# ------------------------------------------------------------------ codegen (issue 28)
class Language(StrEnum):
    """Target language of ``hshc codegen --lang``."""

    c = "c"
    python = "python"


def _team_supervisors(
    system: Path, params: dict[str, str], limit: int
) -> tuple[list[Any], dict[str, str], list[Path]]:
    """The runnable supervisors of a system file, team event -> robot, and the inputs."""
    from hshc.model import load_system
    from hshc.model.kinds import expect_kind
    from hshc.synthesis import runnable_supervisors, synthesize

    _need_file(system)
    _file_kinds(system)
    expect_kind(system, "system")
    sysm = load_system(system, params or None)
    res = synthesize(sysm, max_states=limit)
    owners = {team: r for r, m in sysm.event_map.items() for team in m.values()}
    return list(runnable_supervisors(res)), owners, list(sysm.sources)


@app.command()
def codegen(
    system: Annotated[Path, typer.Argument(metavar="SYSTEM", help="A kind: system YAML file.")],
    lang: Annotated[Language, typer.Option("--lang", help="Target language.")],
    out: Annotated[
        Path, typer.Option("--out", "-o", metavar="DIR", help="Folder for the generated files.")
    ],
    param: Annotated[
        list[str] | None,
        typer.Option("--param", "-p", metavar="NAME=VALUE", help="Override a system parameter."),
    ] = None,
) -> None:
    """Generate standalone code (C99 or pure Python) for every supervisor of a system.

    \b
    Example: hshc codegen models/field_team.yaml --lang c --out gen/c

    Each supervisor S becomes S.h + S.c (C99, constant tables, no allocation) or S.py
    (standard library only), with reset(), step(event) -> enabled, enabled(robot, out).
    Every file's header records the input files and their SHA-256, the hshc version and
    this command line; names in the code are the model's names, sanitized (the header
    lists both).  The code does not depend on hshc.
    """
    from hshc.fsio import OutputGroup, publish_set

    with _user_errors():
        _check_writable(out, folder=True)
        files, inputs = codegen_files(system, lang.value, out, _parse_params(param or []))
        publish_set([OutputGroup(out, files, command="codegen")], inputs)
    typer.echo(f"wrote {len(files)} files to {out}")


def codegen_files(
    system: Path, lang: str, out: Path, params: dict[str, str]
) -> tuple[dict[str, str], list[Path]]:
    """What ``hshc codegen SYSTEM --lang LANG --out OUT`` writes, and its input files.

    Parameters
    ----------
    system : Path
        The system file.
    lang : {'c', 'python'}
        Target language.
    out : Path
        The output folder (only recorded in the command line of the headers).
    params : dict of str to str
        System parameter overrides.
    """
    import hashlib

    from hshc.des import DEFAULT_MAX_STATES
    from hshc.export.codegen import Provenance, generate
    from hshc.model.loader import display_path

    sups, owners, inputs = _team_supervisors(system, params, DEFAULT_MAX_STATES)
    command = " ".join(
        ["hshc codegen", display_path(system), "--lang", lang, "--out", display_path(out)]
        + [f"--param {k}={v}" for k, v in sorted(params.items())]
    )
    digests = [(display_path(p), hashlib.sha256(p.read_bytes()).hexdigest()) for p in inputs]
    return generate(sups, owners, lang, Provenance(digests, command)), inputs


# ------------------------------------------------------------------ campaign
@app.command()
def campaign(
    campaign_file: Annotated[Path, typer.Argument(help="A kind: campaign YAML file.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for runs and results.")] = Path(
        "campaign_out"
    ),
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Address of a running Dask scheduler (tcp://host:8786); "
            "default: an embedded LocalCluster.",
        ),
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", help="Worker processes of the embedded LocalCluster.")
    ] = 2,
) -> None:
    """Run many seeded scenario runs on Dask distributed; resume what is complete.

    \b
    Example: hshc campaign campaigns/smoke.yaml --out out/smoke [--scheduler tcp://host:8786]

    Writes runs/<id>/ (each run's scenario.yaml and the outputs hshc simulate writes),
    results.parquet (one row per run), campaign.md with plots, campaign.log.  Exit 1 when a
    run violates a specification, the monitor or an invariant.
    """
    with _user_errors():
        if workers < 1:
            raise _Fail(f"--workers {workers}: must be >= 1")
        _need_file(campaign_file)
        _check_writable(out, folder=True)
        try:
            import dask.distributed  # noqa: F401
            import pyarrow  # noqa: F401
        except ImportError as e:
            raise _Fail(
                f"hshc campaign needs the campaign extra: pip install 'hshc[campaign]' ({e})"
            ) from None
        from hshc.campaign import run_campaign, violations

        bar, stop = _campaign_bar()
        try:
            rows = run_campaign(
                campaign_file,
                out,
                scheduler=scheduler,
                workers=workers,
                log=None if sys.stderr.isatty() else (lambda m: typer.echo(m, err=True)),
                progress=bar,
            )
        except KeyboardInterrupt:
            stop()
            _err(f"campaign interrupted; completed runs kept in {out} (run again to resume)")
            raise typer.Exit(128 + 2) from None  # SIGINT, as the shell reports it
        finally:
            stop()
    from hshc.campaign import load_campaign, plan_runs

    planned = len(plan_runs(load_campaign(campaign_file), campaign_file.parent))
    bad = violations(rows)
    if len(rows) < planned:
        typer.echo(
            f"{planned - len(rows)} of {planned} runs failed (see {out / 'campaign.log'})", err=True
        )
    typer.echo(
        f"{len(rows)} runs: {sum(r['mission_complete'] for r in rows)} complete, "
        f"{len(bad)} with violations, {sum(r['collisions'] for r in rows)} collisions; "
        f"results in {out / 'results.parquet'} and {out / 'campaign.md'}"
    )
    for r in bad:
        typer.echo(
            f"violation: {r['run_id']} (spec={r['spec_violations']}, monitor="
            f"{r['monitor_violations']}, invariant={r['invariant_violations']})"
        )
    if bad or len(rows) < planned:
        raise typer.Exit(1)


def _campaign_bar() -> tuple[Callable[[int, int], None], Callable[[], None]]:
    """A rich progress bar of completed runs on a terminal; silence otherwise."""
    if not sys.stderr.isatty():
        return (lambda _d, _t: None), (lambda: None)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("runs"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    )
    task = bar.add_task("runs", total=None)
    bar.start()
    return (lambda d, t: bar.update(task, completed=d, total=t)), bar.stop


# ------------------------------------------------------------------ review
EXIT_REGRESSION = 1


@app.command()
def review(
    base: Annotated[
        str,
        typer.Argument(
            metavar="BASE", help="Old version: a git revision (origin/main) or a file or folder."
        ),
    ],
    head: Annotated[
        str,
        typer.Argument(
            metavar="HEAD", help="New version: a git revision (HEAD) or a file or folder."
        ),
    ],
    path: Annotated[
        str | None,
        typer.Argument(
            metavar="[PATH]",
            help="System file, relative to the repository or folders "
            "(default: models/field_team.yaml, or the only kind: system file).",
        ),
    ] = None,
    fmt: Annotated[
        ReviewFormat | None,
        typer.Option(
            "--format", "-f", help="Report format (default: markdown unless stdout is a terminal)."
        ),
    ] = None,
    witnesses: Annotated[
        int,
        typer.Option("--witnesses", "-k", metavar="K", help="Most witness strings per direction."),
    ] = 5,
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            "-p",
            metavar="NAME=VALUE",
            help="Override a system parameter in both versions, e.g. -p n_ugv=4; repeatable.",
        ),
    ] = None,
    repo: Annotated[
        str,
        typer.Option(
            metavar="DIR", help="A folder of the git repository that revisions are looked up in."
        ),
    ] = ".",
    max_states: Annotated[
        int | None, typer.Option(metavar="N", help="Stop any product larger than this many states.")
    ] = None,
) -> None:
    """Review a spec change by behaviour: what the robots may now do, and no longer can.

    Synthesizes both versions and reports, for every changed spec and supervisor, sizes,
    verdict changes, policies, and the shortest event strings the new version allows and
    the old forbids (and the reverse).  A side that exists as a file or folder is read
    from disk, anything else is a git revision.

    \b
    Examples:
      hshc review origin/main HEAD
      hshc review old/ new/ models/factory/factory.yaml --format text

    Exit codes: 0 no verdict regressed; 1 a verdict regressed (the supervisors became
    conflicting or blocking, modular no longer equals centralized, a supervisor became
    empty); 2 bad input.
    """
    from hshc.des import DEFAULT_MAX_STATES
    from hshc.review import format_review
    from hshc.review import review as run_review

    with _user_errors():
        fmt_name = fmt.value if fmt is not None else ("text" if sys.stdout.isatty() else "markdown")
        if witnesses < 0:
            raise _Fail(f"--witnesses {witnesses}: expected a number >= 0")
        limit = DEFAULT_MAX_STATES if max_states is None else max_states
        if limit < 1:
            raise _Fail(f"--max-states {limit}: must be at least 1")
        r = run_review(
            base,
            head,
            path,
            repo=repo,
            parameters=_parse_params(param or []),
            k=witnesses,
            max_states=limit,
        )
        text = format_review(r, fmt_name)
    typer.echo(text, nl=False)
    if r.exit_code:
        raise typer.Exit(EXIT_REGRESSION)


#: The signal that is stopping this run (0: none), whether it is being re-delivered, and
#: whether the unraisable hook is running (a stop raised there would be lost).
_STOP = {"signal": 0, "retry": False, "in_hook": False}


def _exit_on_signal(signum: int, _frame: Any) -> None:
    """SIGTERM/SIGHUP end the run like an error would: ``finally`` blocks and context
    managers run, so helpers stop, temporary folders go and no partial output is left.

    Parameters
    ----------
    signum : int
        The signal.
    _frame : frame
        Unused.
    """
    if _STOP["in_hook"]:  # raised here it would be printed and lost: deliver it later
        _STOP["signal"], _STOP["retry"] = signum, True
        _resend_later(signum)
        return
    if _STOP["signal"] and not _STOP["retry"]:
        return  # already stopping: let the clean-up finish
    _STOP["signal"], _STOP["retry"] = signum, False
    raise SystemExit(128 + signum)


def _resend_later(signum: int) -> None:
    """Send ``signum`` to this process from another thread, so that its handler runs in
    the main thread's own code, after the hook that could not take it has returned."""
    import threading

    timer = threading.Timer(0.005, os.kill, (os.getpid(), signum))
    timer.daemon = True  # never holds the exit up
    timer.start()


def _unraisable(hook: Callable[[Any], None], info: Any) -> None:
    """A stop raised where Python cannot propagate it (a callback from C) is re-sent.

    Parameters
    ----------
    hook : callable
        The hook this one wraps (Python's default).
    info : UnraisableHookArgs
        What could not be raised.
    """
    _STOP["in_hook"] = True
    try:
        if isinstance(info.exc_value, SystemExit) and _STOP["signal"]:
            _STOP["retry"] = True
            _resend_later(_STOP["signal"])
            return
        hook(info)
    finally:
        _STOP["in_hook"] = False


def main() -> None:
    """Entry point of the ``hshc`` script."""
    import functools
    import signal

    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _exit_on_signal)
    sys.unraisablehook = functools.partial(_unraisable, sys.unraisablehook)
    if _empty_argument(sys.argv[1:]):
        raise SystemExit(EXIT_INPUT)
    app()


if __name__ == "__main__":
    main()
