"""``load_scenario``: read a scenario through the registry of file kinds, check it, load
its team; the ``scenario`` kind is registered here."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hshc.model import System, load_system
from hshc.model.errors import Collector, excerpt
from hshc.model.kinds import FileKind, read_kind_file, register
from hshc.model.parse import display_path
from hshc.model.system import inside, project_root

from .checks import _check, _check_clear, _check_team
from .schema import ScenarioFile
from .team import Team, _team

__all__ = ["Scenario", "load_scenario"]


@dataclass(frozen=True)
class Scenario:
    """A checked scenario with its loaded team.

    Attributes
    ----------
    file : ScenarioFile
        The validated document.
    system : System
        The team (components, specs, hybrid models).
    path : Path
        The scenario file.
    team : Team
        The robots and their missions (``robots:`` / ``missions:``, or the ``uav:`` /
        ``ugvs:`` sugar), with the body of every robot resolved.
    """

    file: ScenarioFile
    system: System
    path: Path
    team: Team

    @property
    def name(self) -> str:
        """The scenario's name (its ``name:``)."""
        return self.file.name


def load_scenario(
    path: str | Path, parameters: dict[str, Any] | None = None, project: str | Path | None = None
) -> Scenario:
    """Read, validate and check a scenario file and load its team.

    Parameters
    ----------
    path : str or Path
        The scenario file.
    parameters : dict, optional
        Extra system-parameter overrides (win over the file's ``parameters``).
    project : str or Path, optional
        A further project folder the system file may lie in: a campaign's run scenario
        is written into the run's folder, and its system belongs to the project of the
        scenario the campaign named.

    Raises
    ------
    ModelError
        Every problem of the scenario (or of the team files it names) as
        ``path:line:column: message``.
    """
    path = Path(path)
    out = Collector(display_path(path))
    f, doc = read_kind_file(path, "scenario", out, " (use hshc synth/validate for model files)")
    plain = _check(f, doc.positions, out)
    out.raise_if_any()
    sys_path = path.parent / f.system
    # the scenario's project, or the one hshc runs in (a campaign's run folders may lie
    # outside the project whose models they name)
    roots = [project_root(path), project_root(Path.cwd() / "scenario.yaml")]
    if project is not None:
        roots.append(Path(os.path.abspath(project)))
    if not any(inside(sys_path, r) for r in roots):
        out.add(
            doc.positions.value(("system",)),
            f"system file {excerpt(f.system)} leaves the project folder "
            f"{display_path(roots[0])}; it must be inside it or inside the project hshc runs "
            "in (a folder holding .git, pyproject.toml or .hshc-project marks the top of a "
            "project)",
        )
        out.raise_if_any()
    if not sys_path.is_file():
        out.add(
            doc.positions.value(("system",)),
            f"system file {f.system!r} not found (looked for {display_path(sys_path)})",
        )
        out.raise_if_any()
    params = {**f.parameters, **(parameters or {})}
    system = load_system(sys_path, params or None)
    if plain is None:  # _check said why (raise_if_any above)
        out.raise_if_any()
    team = _team(f, system)
    _check_clear(f, team, doc.positions, out)
    _check_team(f, team, system, doc.positions, out)
    out.raise_if_any()
    return Scenario(f, system, path, team)


register(FileKind("scenario", load_scenario, "hshc simulate, campaigns", schema=ScenarioFile))
