"""One test per kind of model-file error, pinning the exact message and position.

Every message has the form ``path:line:column: message`` (1-based); a test breaks when
either the wording or the position changes, which is the point: the messages are part
of the interface (see docs/model-language.md).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from hshc.model import Diagnostic, ModelError, load_automaton, load_model, validate_path

DATA = Path(__file__).parent / "data" / "model"

UAV = """\
kind: automaton
name: UAV
events:
  - {name: takeoff, controllable: true}
  - {name: land, controllable: true}
states:
  - {name: ground, initial: true, marked: true}
  - {name: air}
transitions:
  - {from: ground, event: takeoff, to: air}
  - {from: air, event: land, to: ground}
"""

HYBRID = """\
kind: hybrid_automaton
name: UGV
variables:
  - {name: v, unit: m/s}
parameters: {D_o: 1.5}
signals:
  - {name: obstacle_distance}
events:
  - {name: go, controllable: true}
  - {name: stop, controllable: false}
states:
  - {name: s, initial: true, marked: true, invariant: "v >= 0"}
  - name: m
    invariant: obstacle_distance >= D_o
transitions:
  - {from: s, event: go, to: m, guard: "obstacle_distance > D_o and v < 1"}
  - {from: m, event: stop, to: s, reset: {v: "0.5 * v"}}
"""

GUARD = '"obstacle_distance > D_o and v < 1"'


@pytest.fixture
def bad(tmp_path: Path):
    """Write text (or bytes) to ``bad.yaml`` and return its path."""

    def write(content: str | bytes) -> Path:
        p = tmp_path / "bad.yaml"
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
        return p

    return write


def edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


# ----------------------------------------------------------------- reading the file
def test_valid_files_load(bad):
    assert load_automaton(bad(UAV)).n_transitions == 2
    assert load_model(bad(HYBRID)).guards[("s", "go")].text == GUARD.strip('"')


def test_missing_file(tmp_path):
    with pytest.raises(ModelError, match=r"nope\.yaml:1:1: file not found$"):
        load_model(tmp_path / "nope.yaml")


def test_empty_file(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:1:1: file is empty; expected a YAML "
        r"mapping with a 'kind' key",
    ):
        load_model(bad("# nothing here\n"))


def test_non_utf8_file(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:2:10: file is not valid UTF-8 "
        r"\(byte 0xe9\); save it as UTF-8",
    ):
        load_model(bad(b"kind: automaton\nname: caf\xe9\n"))


def test_binary_file(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:1:1: binary file \(contains NUL bytes\)"):
        load_model(bad(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"))


def test_yaml_syntax_error(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:3:6: YAML syntax error: mapping values "
        r"are not allowed here",
    ):
        load_model(bad(edit(UAV, "name: UAV\n", "name: UAV\n  bad: [1\n")))


def test_python_object_tag_is_rejected():
    with pytest.raises(
        ModelError,
        match=r"python_tag\.yaml:3:9: YAML tag "
        r"'!!python/object/apply:os\.system' is not allowed",
    ):
        load_model(DATA / "python_tag.yaml")


def test_custom_tag_is_rejected(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:2:7: YAML tag '!Name' is not allowed"):
        load_model(bad(edit(UAV, "name: UAV", "name: !Name UAV")))


def test_billion_laughs_is_rejected_before_expansion():
    """Counted on the composed graph, never expanded (the expansion has billions of
    nodes: a run that expanded it would not finish).  No wall-time assertion: timing
    belongs in benchmarks/."""
    with pytest.raises(
        ModelError,
        match=r"billion_laughs\.yaml:2:1: YAML aliases expand to "
        r"more than 100000 nodes \(an alias bomb\?\)",
    ):
        load_model(DATA / "billion_laughs.yaml")


def test_recursive_alias(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:3:4: recursive YAML alias"):
        load_model(bad("kind: automaton\nname: X\nx: &a [*a]\n"))


def test_deep_nesting(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:2:104: lists and mappings are nested "
        r"deeper than 100 levels",
    ):
        load_model(bad("kind: automaton\na: " + "[" * 150 + "]" * 150))


def test_nesting_too_deep_for_the_parser(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:1:1: lists and mappings are nested "
        r"deeper than 100 levels",
    ):
        load_model(bad("kind: automaton\na: " + "{b: " * 5000 + "1" + "}" * 5000))


def test_huge_file(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:1:1: file is larger than 10 MB"):
        load_model(bad("# " + "x" * 10_000_001 + "\n"))


def test_duplicate_key(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:3:1: duplicate key 'name'"):
        load_model(bad(edit(UAV, "name: UAV\n", "name: UAV\nname: UAV2\n")))


def test_several_documents(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:13:1: a model file holds one YAML "
        r"document, found several",
    ):
        load_model(bad(UAV + "---\nkind: automaton\n"))


def test_top_level_not_a_mapping(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:1:1: the file must be a mapping with a "
        r"'kind' key, got a list",
    ):
        load_model(bad("- a\n- b\n"))


def test_unknown_kind(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:1:7: unknown kind 'automata' \(did you "
        r"mean 'automaton'\?\)",
    ):
        load_model(bad(edit(UAV, "kind: automaton", "kind: automata")))


def test_missing_kind(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:1:1: missing required key 'kind'"):
        load_model(bad(edit(UAV, "kind: automaton\n", "")))


# ----------------------------------------------------------------- schema errors
def test_unknown_key_with_did_you_mean(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:9:1: unknown key 'tranistions' \(did "
        r"you mean 'transitions'\?\)",
    ):
        load_model(bad(edit(UAV, "transitions:", "tranistions:")))


def test_unknown_nested_key_with_did_you_mean(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:7:35: unknown key 'markd' \(did you "
        r"mean 'marked'\?\)",
    ):
        load_model(bad(edit(UAV, "marked: true", "markd: true")))


def test_wrong_type(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:4:35: events\[0\]\.controllable: expected "
        r"a boolean \(true or false\), got 'yes'",
    ):
        load_model(bad(edit(UAV, "controllable: true", "controllable: yes")))


def test_empty_value_is_reported_at_its_key(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:6:1: states: expected a list, got nothing "
        r"\(null\)",
    ):
        load_model(
            bad(
                UAV.replace(
                    "states:\n  - {name: ground, initial: true, marked: true}\n  - {name: air}\n",
                    "states:\n",
                )
            )
        )


def test_missing_required_key(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:11:5: transitions\[1\]: missing required "
        r"key 'to'",
    ):
        load_model(bad(edit(UAV, ", to: ground}", "}")))


def test_invalid_name(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:8:12: states\[1\]\.name: expected a name "
        r"\(letters, digits and '_', not starting with a digit\), got 'in air'",
    ):
        load_model(bad(edit(UAV, "{name: air}", "{name: in air}")))


def test_literal_choice(bad):
    text = edit(HYBRID, "{name: obstacle_distance}", "{name: obstacle_distance, type: float}")
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:7:37: signals\[0\]\.type: expected one of "
        r"'real' or 'bool', got 'float'",
    ):
        load_model(bad(text))


# ----------------------------------------------------------------- semantic errors
def test_duplicate_state(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:9:12: duplicate state name 'ground' "
        r"\(first defined at line 7\)",
    ):
        load_model(bad(edit(UAV, "  - {name: air}\n", "  - {name: air}\n  - {name: ground}\n")))


def test_duplicate_event(bad):
    text = edit(
        UAV,
        "  - {name: land, controllable: true}\n",
        "  - {name: land, controllable: true}\n  - {name: land, controllable: false}\n",
    )
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:6:12: duplicate event name 'land' "
        r"\(first defined at line 5\)",
    ):
        load_model(bad(text))


def test_unknown_event_in_transition(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:10:27: transition uses unknown event "
        r"'takeof' \(did you mean 'takeoff'\?\)",
    ):
        load_model(bad(edit(UAV, "event: takeoff,", "event: takeof,")))


def test_unknown_state_in_transition(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:11:34: transition uses unknown state "
        r"'grund' \(did you mean 'ground'\?\)",
    ):
        load_model(bad(edit(UAV, "to: ground}", "to: grund}")))


def test_nondeterminism(bad):
    text = UAV + "  - {from: ground, event: takeoff, to: ground}\n"
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:12:5: nondeterministic: state 'ground' "
        r"already has a transition on 'takeoff' \(to 'air', line 10\)",
    ):
        load_model(bad(text))


def test_duplicate_transition(bad):
    text = UAV + "  - {from: ground, event: takeoff, to: air}\n"
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:12:5: duplicate transition \(ground, "
        r"takeoff, air\) \(first listed at line 10\)",
    ):
        load_model(bad(text))


def test_no_initial_state(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:6:1: no initial state: mark one state "
        r"with 'initial: true'",
    ):
        load_model(bad(edit(UAV, "initial: true, ", "")))


def test_two_initial_states(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:8:17: two initial states: 'air' and "
        r"'ground' \(line 7\)",
    ):
        load_model(bad(edit(UAV, "{name: air}", "{name: air, initial: true}")))


def test_duplicate_policy_id(bad):
    text = "kind: policies\nname: P\npolicies:\n  - {id: POL1, text: a}\n  - {id: POL1, text: b}\n"
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:5:10: duplicate policy id 'POL1' "
        r"\(first defined at line 4\)",
    ):
        load_model(bad(text))


# ----------------------------------------------------------------- expressions
def test_expression_syntax_error(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:16:68: guard: syntax error in expression: "
        r"unexpected end of expression",
    ):
        load_model(bad(edit(HYBRID, GUARD, '"obstacle_distance > D_o and"')))


def test_expression_unknown_variable(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:16:41: guard: unknown name "
        r"'obstacle_distanc' \(did you mean 'obstacle_distance'\?\)",
    ):
        load_model(bad(edit(HYBRID, GUARD, '"obstacle_distanc > D_o"')))


def test_expression_unknown_name_in_plain_scalar(bad):
    text = edit(HYBRID, "invariant: obstacle_distance >= D_o", "invariant: speed >= D_o")
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:14:16: invariant of 'm': unknown name "
        r"'speed'$",
    ):
        load_model(bad(text))


def test_expression_dunder_import(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:16:41: guard: function '__import__' is "
        r"not allowed \(allowed: abs, acos, ",
    ):
        load_model(bad(edit(HYBRID, GUARD, "\"__import__('os')\"")))


def test_expression_dunder_attribute(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:16:42: guard: attribute access "
        r"'\.__class__' is not allowed",
    ):
        load_model(bad(edit(HYBRID, GUARD, '"v.__class__ == 1"')))


def test_expression_call_outside_whitelist(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:16:41: guard: function 'open' is not "
        r"allowed \(allowed: abs, ",
    ):
        load_model(bad(edit(HYBRID, GUARD, "\"open('f')\"")))


def test_expression_wrong_type(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:17:47: reset of 'v': expression must be "
        r"a number, got a boolean expression",
    ):
        load_model(bad(edit(HYBRID, 'reset: {v: "0.5 * v"}', "reset: {v: 'v > 1'}")))


def test_reset_of_unknown_variable(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:17:43: reset of unknown variable 'w'"):
        load_model(bad(edit(HYBRID, 'reset: {v: "0.5 * v"}', 'reset: {w: "0.5 * v"}')))


def test_name_clash_between_variable_and_parameter(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:5:24: parameter 'v' has the same name as "
        r"a variable",
    ):
        load_model(bad(edit(HYBRID, "parameters: {D_o: 1.5}", "parameters: {D_o: 1.5, v: 2}")))


MULTILINE = """\
kind: hybrid_automaton
name: H
variables: [{name: v}]
events: [{name: go, controllable: true}]
states:
  - name: s
    initial: true
    invariant: %s
"""


@pytest.mark.parametrize(
    "invariant, line, column",
    [
        ("v  >=  0 and  qq", 8, 30),  # plain, several spaces
        ("'v >= 0 and qq'", 8, 28),  # single-quoted
        ('"v >= 0 and\n      qq > 1"', 9, 7),  # double-quoted over two lines
        ("v >= 0 and\n      qq > 1", 9, 7),  # plain over two lines
        ("|\n      v >= 0 and\n      qq > 1", 10, 7),  # literal block
        (">-\n      v >= 0 and\n      qq > 1", 10, 7),  # folded block
    ],
)
def test_expression_positions_in_every_scalar_style(bad, invariant, line, column):
    with pytest.raises(ModelError) as err:
        load_model(bad(MULTILINE % invariant))
    (d,) = err.value.diagnostics
    assert (d.line, d.column, d.message) == (line, column, "invariant of 's': unknown name 'qq'")


# ----------------------------------------------------------------- all at once
SEVERAL = """\
several_problems.yaml:3:1: unknown key 'evnets_extra'
several_problems.yaml:7:12: duplicate event name 'land' (first defined at line 6)
several_problems.yaml:10:17: two initial states: 'air' and 'ground' (line 9)
several_problems.yaml:12:27: transition uses unknown event 'takeof' (did you mean 'takeoff'?)
several_problems.yaml:13:34: transition uses unknown state 'grund' (did you mean 'ground'?)
several_problems.yaml:14:5: nondeterministic: state 'air' already has a transition on 'land' \
(to 'grund', line 13)"""


def test_several_problems_are_all_reported(monkeypatch):
    monkeypatch.chdir(DATA)
    with pytest.raises(ModelError) as err:
        load_model("several_problems.yaml")
    assert str(err.value) == SEVERAL
    assert all(isinstance(d, Diagnostic) for d in err.value.diagnostics)
    assert isinstance(err.value, ValueError)


def test_several_expression_problems_in_one_file(bad):
    text = edit(HYBRID, GUARD, '"obstacle_distanc > D_o and open(1)"')
    text = edit(text, '"v >= 0"', '"v >= 0 +"')
    with pytest.raises(ModelError) as err:
        load_model(bad(text))
    messages = [(d.line, d.column, d.message) for d in err.value.diagnostics]
    assert messages == [
        (12, 64, "invariant of 's': syntax error in expression: unexpected end of expression"),
        (16, 41, "guard: unknown name 'obstacle_distanc' (did you mean 'obstacle_distance'?)"),
        (
            16,
            68,
            "guard: function 'open' is not allowed (allowed: abs, "
            "acos, asin, atan, atan2, ceil, clip, cos, exp, floor, hypot, log, max, min, "
            "norm, sin, sqrt, tan)",
        ),
    ]


def test_validate_path_returns_diagnostics_instead_of_raising(tmp_path):
    (tmp_path / "ok.yaml").write_text(UAV)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "bad.yml").write_text(edit(UAV, "event: takeoff,", "event: takeof,"))
    (tmp_path / ".hidden").mkdir()
    (tmp_path / ".hidden" / "x.yaml").write_text("nonsense: [")
    found = validate_path(tmp_path)
    assert [(Path(d.path).name, d.line, d.column) for d in found] == [("bad.yml", 10, 27)]
    assert validate_path(tmp_path / "ok.yaml") == []


def test_load_automaton_rejects_policies_file(bad):
    with pytest.raises(ModelError, match=r"bad\.yaml:1:1: a 'policies' file has no automaton"):
        load_automaton(bad("kind: policies\nname: P\npolicies: []\n"))


def test_boolean_literals_are_guards_and_invariants(bad):
    text = edit(HYBRID, GUARD, "true")
    text = edit(text, '"v >= 0"', "false")
    m = load_model(bad(text))
    assert m.guards[("s", "go")].evaluate({}) is True
    assert m.invariants["s"].evaluate({}) is False


def test_qualified_event_names_load(bad):
    """Supervisors over team events (written by hshc synth) have dotted event names."""
    text = UAV.replace("takeoff", "uav1.takeoff").replace("land", "uav1.land")
    A = load_automaton(bad(text))
    assert A.events == ("uav1.takeoff", "uav1.land")


def test_bad_event_name(bad):
    with pytest.raises(
        ModelError,
        match=r"bad\.yaml:5:12: events\[1\]\.name: expected an "
        r"event name \('event', 'role\.event'; letters, digits, '_' and dots\), "
        r"got 'land\.'",
    ):
        load_model(bad(UAV.replace("{name: land,", "{name: land.,")))


def test_alias_limit_counts_only_nodes_aliases_add(bad, monkeypatch):
    import hshc.model.yamlio as yamlio

    monkeypatch.setattr(yamlio, "MAX_NODES", 50)
    states = "".join(f"  - {{name: s{i}}}\n" for i in range(60))  # 120+ distinct nodes
    big = UAV.replace("  - {name: air}\n", "  - {name: air}\n" + states)
    assert load_automaton(bad(big)).n_states == 62
    aliased = (
        UAV + "x: &x [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n" + "".join(f"y{i}: *x\n" for i in range(6))
    )  # the aliases add 6 * 11 = 66 nodes
    with pytest.raises(ModelError, match=r"bad\.yaml:1:1: YAML aliases expand to more than 50"):
        load_model(bad(aliased))


def test_empty_state_list_is_the_empty_automaton(tmp_path):
    """``states: []`` loads as the empty automaton (what synth writes for no supervisor)."""
    from hshc.model import load_automaton

    f = tmp_path / "empty.yaml"
    f.write_text(
        "kind: automaton\nname: S\nevents:\n  - {name: a, controllable: true}\n"
        "states: []\ntransitions: []\n",
        encoding="utf-8",
    )
    A = load_automaton(f)
    assert A.is_empty
    assert A.events == ("a",) and bool(A.controllable[0])
