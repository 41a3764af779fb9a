"""Every YAML example in docs/model-language.md loads, so the page stays true."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from hshc.model import load_model, load_system

DOC = Path(__file__).resolve().parents[1] / "docs" / "model-language.md"
BLOCKS = re.findall(r"```yaml\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
KINDS = [re.search(r"^kind: (\w+)", b, flags=re.M).group(1) for b in BLOCKS]


def test_the_page_shows_every_kind():
    assert sorted(set(KINDS)) == [
        "automaton",
        "hybrid_automaton",
        "policies",
        "specification",
        "system",
    ]


@pytest.mark.parametrize("block", BLOCKS, ids=KINDS)
def test_example_loads(tmp_path, block):
    path = tmp_path / "example.yaml"
    path.write_text(block, encoding="utf-8")
    model = load_model(path)
    assert model.kind in KINDS
    if hasattr(model, "to_automaton"):
        n = model.to_automaton().n_states
        if getattr(model.file, "vars", None):  # location x valuation
            assert n >= len(model.file.states)
        else:
            assert n == len(model.file.states)


# Files the system example refers to, written just big enough to bind.
REFERENCED = {
    "uav.yaml": """
kind: automaton
name: UAV
events:
  - {name: start_mission, controllable: false}
  - {name: network_connected, controllable: false}
states: [{name: idle, initial: true, marked: true}]
transitions:
  - {from: idle, event: start_mission, to: idle}
  - {from: idle, event: network_connected, to: idle}
""",
    "ugv.yaml": """
kind: hybrid_automaton
name: UGV
parameters: {D_o: 1.5}
events:
  - {name: start_mission, controllable: true}
  - {name: network_connected, controllable: false}
states: [{name: stationary, initial: true, marked: true}]
transitions:
  - {from: stationary, event: start_mission, to: stationary}
  - {from: stationary, event: network_connected, to: stationary}
""",
    "h_a1.yaml": """
kind: specification
name: HA1
policies: [POL1]
events: [start_mission]
states: [{name: s, initial: true, marked: true}]
transitions: [{from: s, event: start_mission, to: s}]
""",
    "h_ab.yaml": """
kind: specification
name: HAB
events: [uav.start_mission, ugv.start_mission, ugv.network_connected]
states: [{name: a, initial: true, marked: true}, {name: b}]
transitions:
  - {from: a, event: uav.start_mission, to: b}
  - {from: b, event: ugv.start_mission, to: a}
  - {from: b, event: ugv.network_connected, to: b}
""",
    "h_b1.yaml": """
kind: specification
name: HB1
events: [start_mission]
states: [{name: s, initial: true, marked: true}]
transitions: [{from: s, event: start_mission, to: s}]
""",
    "policies.yaml": "kind: policies\nname: P\npolicies: [{id: POL1, text: t}]\n",
}


def test_system_example_expands(tmp_path):
    (system,) = [b for b, k in zip(BLOCKS, KINDS, strict=True) if k == "system"]
    (tmp_path / "team.yaml").write_text(system, encoding="utf-8")
    for name, text in REFERENCED.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    S = load_system(tmp_path / "team.yaml", {"n_ugv": "3"})
    assert S.instances == ["uav", "ugv1", "ugv2", "ugv3"]
    assert [s.name for s in S.specs] == ["H_A1", "H_AB", "H_B1_ugv2", "H_B1_1", "H_B1_2", "H_B1_3"]
    assert S.specs[1].automaton.events == (
        "uav.start_mission",
        "ugv1.start_mission",
        "ugv2.start_mission",
        "ugv3.start_mission",
        "network_connected",
    )
    assert S.hybrid["ugv2"].parameters["D_o"] == 2.0
    assert S.mode == "modular"


# The run-time keys section quotes the paper's models in ```yml blocks (excerpts, not
# files): every quoted item is in the file it names, with the values shown.
ROOT = DOC.parents[1]
EXCERPTS = re.findall(r"```yml\n(# (\S+\.yaml).*?)```", DOC.read_text(encoding="utf-8"), re.S)


def _subset(part, whole) -> bool:
    if isinstance(part, dict):
        return isinstance(whole, dict) and all(
            k in whole and _subset(v, whole[k]) for k, v in part.items()
        )
    return part == whole


@pytest.mark.parametrize("block, file", EXCERPTS, ids=[f for _, f in EXCERPTS])
def test_run_time_excerpt_is_true_of_its_file(block, file):
    import yaml

    quoted = yaml.safe_load(block)
    model = yaml.safe_load((ROOT / file).read_text(encoding="utf-8"))
    assert quoted
    for key, items in quoted.items():
        for item in items:
            ident = "event" if key == "generator" else "name"
            same = [x for x in model[key] if x.get(ident) == item[ident]]
            if key == "generator":
                same = [x for x in same if _subset(item, x)]
            assert len(same) == 1 and _subset(item, same[0]), (file, key, item)


def test_the_run_time_section_quotes_both_paper_models():
    assert {f for _, f in EXCERPTS} == {"models/ugv.yaml", "models/uav.yaml"}
    assert len(EXCERPTS) >= 5
