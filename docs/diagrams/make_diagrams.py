"""Regenerate the SVG diagrams of the paper's models, specs and supervisors.

Run from the repository root (Graphviz's `dot` must be installed):

    python docs/diagrams/make_diagrams.py

Draws, with the same code as `hshc diagram`: the plant templates models/uav.yaml and
models/ugv.yaml, the six specification files specs/h_*.yaml (over their role events),
and the six modular supervisors of models/field_team.yaml (1 UAV + 2 UGVs) with the
controllable events each disables highlighted in red.
"""

from __future__ import annotations

from pathlib import Path

from hshc.des import condat
from hshc.export import render, to_dot
from hshc.model import load_automaton, load_system
from hshc.synthesis import SpecInput, modular

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).resolve().parent


def draw(A, name: str, disabled=None) -> None:
    text = to_dot(A, disabled=disabled)
    (OUT / f"{name}.dot").write_text(text, encoding="utf-8")
    render(text, "svg", OUT / f"{name}.svg")
    print(f"wrote docs/diagrams/{name}.svg")


def main() -> None:
    for model in ("uav", "ugv"):
        draw(load_automaton(ROOT / "models" / f"{model}.yaml"), f"G_{model.upper()}")
    for spec in sorted((ROOT / "specs").glob("h_*.yaml")):
        draw(load_automaton(spec), spec.stem.upper())
    team = load_system(ROOT / "models" / "field_team.yaml")
    res = modular(team.name, team.components,
                  [SpecInput(s.name, s.automaton, s.policies) for s in team.specs])
    for r in res.specs:
        plant = [c for c in team.components if c.name in r.local_plant]
        dis = {k: set(v) for k, v in condat(plant, r.supervisor).items()}
        draw(r.supervisor, r.s_name, dis)


if __name__ == "__main__":
    main()
