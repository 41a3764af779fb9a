"""The ``hshc simulate`` command, ready to register on the CLI's typer app.

Register it with::

    from hshc.sim.cli_command import simulate_command
    app.command("simulate")(simulate_command)

It follows :mod:`hshc.cli`: input problems (a bad scenario, model or supervisor file,
a missing PyBullet, an unusable ``--out``) are one message per problem on stderr as
``path:line:column: message``, exit code 2, no traceback and nothing written; outputs
are built in memory and each written atomically (temporary file + ``os.replace``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["simulate_command"]

EXIT_INPUT = 2


class _Fail(Exception):
    """A user-facing failure (message, exit code 2)."""


@contextmanager
def _user_errors() -> Iterator[None]:
    from hshc.des import DESError
    from hshc.model import ModelError
    from hshc.sim.errors import SimError

    try:
        yield
    except (ModelError, DESError, _Fail, ImportError, SimError) as e:
        typer.echo(str(e).rstrip("\n"), err=True)
        raise typer.Exit(EXIT_INPUT) from None


def _progress_bar() -> tuple[Callable[[float, float], None], Callable[[], None]]:
    """A rich progress bar of simulated time on a terminal; silence otherwise."""
    if not sys.stderr.isatty():
        return (lambda _t, _l: None), (lambda: None)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("simulating"), BarColumn(),
                   TextColumn("{task.completed:.0f}/{task.total:.0f} s simulated"),
                   TimeElapsedColumn(), console=Console(stderr=True), transient=True)
    task = bar.add_task("sim", total=1.0)
    bar.start()

    def update(t: float, limit: float) -> None:
        bar.update(task, completed=t, total=limit)

    return update, bar.stop


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise _Fail(f"{out}: exists and is not a folder")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise _Fail(f"{parent}: exists and is not a folder")
            break


def simulate_command(
    scenario: Annotated[Path, typer.Argument(help="A kind: scenario YAML file.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the outputs.")] = Path(
        "sim_out"),
    gui: Annotated[bool, typer.Option("--gui", help="Open the PyBullet window.")] = False,
    gif: Annotated[bool, typer.Option("--gif", help="Also render animation.gif offscreen.")]
    = False,
    seed: Annotated[int | None, typer.Option(
        "--seed", help="Seed of the run (default: the scenario's seed).")] = None,
    supervisors: Annotated[Path | None, typer.Option(
        "--supervisors", help="Folder of S_*.yaml written by 'hshc synth' (default: "
        "synthesize in process).")] = None,
    max_time: Annotated[float | None, typer.Option(
        "--max-time", help="Stop after this much simulated time (s).")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
) -> None:
    """Run a scenario in PyBullet under the synthesized supervisors.

    Example: hshc simulate scenarios/case1.yaml --out out/case1 [--gui] [--gif] [--seed 3]

    Writes trace.csv (time,robot,state,event), telemetry.csv (50 Hz), summary.json,
    trajectories.png, states.png, events.png, relative_distance.png and, with --gif,
    animation.gif.
    """
    with _user_errors():
        if seed is not None and seed < 0:
            raise _Fail(f"--seed {seed}: must be >= 0")
        if max_time is not None and not max_time > 0:
            raise _Fail(f"--max-time {max_time}: must be > 0")
        _check_out(out)
        if not scenario.is_file():
            raise _Fail(f"{scenario}: no such file")
        from hshc.sim.scenario import load_scenario

        scn = load_scenario(scenario)
        from hshc.sim.runner import load_supervisors, simulate

        sups = load_supervisors(supervisors, scn) if supervisors is not None else None
        update, stop = _progress_bar()
        try:
            res = simulate(scn, gui=gui, gif=gif, seed=seed, supervisors=sups,
                           max_time=max_time, progress=update)
        finally:
            stop()
        from hshc.sim.outputs import write_outputs

        written = write_outputs(res, out, plots=not no_plots)
    s = res.summary
    typer.echo(f"{s['scenario']}: {s['sim_time_s']:.1f} s simulated in {s['wall_time_s']:.1f} s "
               f"(x{s['real_time_factor']}), mission_complete={s['mission_complete']}, "
               f"collisions={s['collisions']}, monitor_violations={s['monitor_violations']}")
    typer.echo(f"wrote {len(written)} files to {out}")
