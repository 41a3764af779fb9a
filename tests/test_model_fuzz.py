"""Bad input never escapes as anything but ModelError (no tracebacks for users)."""

from __future__ import annotations

import io
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from hshc.model import ModelError, load_model
from hshc.model.schema import FILE_MODELS

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [
    ROOT / "models" / "factory" / "m1.yaml",
    ROOT / "models" / "factory" / "m2.yaml",
    ROOT / "specs" / "factory" / "buffer.yaml",
    ROOT / "models" / "factory" / "factory.yaml",
]
TEXTS = [p.read_text(encoding="utf-8") for p in SOURCES]

FUZZ = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def loads_or_reports(path: Path) -> None:
    try:
        load_model(path)
    except ModelError as e:
        assert e.diagnostics, "a ModelError always carries diagnostics"
        for d in e.diagnostics:
            assert d.line >= 1 and d.column >= 1 and d.message


@st.composite
def mutated(draw):
    text = draw(st.sampled_from(TEXTS))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["delete", "insert", "duplicate_line"]))
        if op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 5)) :]
        elif op == "insert":
            junk = draw(st.text(alphabet=" :-{}[],'\"!&*#|>\n\tabc01_.x", max_size=6))
            text = text[:i] + junk + text[i:]
        else:
            lines = text.splitlines(keepends=True)
            k = draw(st.integers(0, len(lines) - 1))
            text = "".join(lines[: k + 1] + lines[k:])
    return text


@FUZZ
@given(text=mutated())
def test_mutated_files_never_crash(tmp_path, text):
    p = tmp_path / "fuzz.yaml"
    p.write_text(text, encoding="utf-8")
    loads_or_reports(p)


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 3),
    st.floats(allow_nan=False),
    st.sampled_from(["idle", "x", "a.b", "x > 1", "__import__('os')", ""]),
)
values = st.recursive(
    scalars,
    lambda c: (
        st.lists(c, max_size=3)
        | st.dictionaries(
            st.sampled_from(
                [
                    "name",
                    "from",
                    "to",
                    "event",
                    "guard",
                    "reset",
                    "initial",
                    "count",
                    "controllable",
                    "model",
                    "bind",
                    "flow",
                    "params",
                    "value",
                ]
            ),
            c,
            max_size=4,
        )
    ),
    max_leaves=12,
)
keys = st.sampled_from(
    [
        "name",
        "events",
        "states",
        "transitions",
        "variables",
        "parameters",
        "signals",
        "policies",
        "instances",
        "specifications",
        "synthesis",
        "shared_events",
        "description",
    ]
)


@FUZZ
@given(kind=st.sampled_from(sorted(FILE_MODELS)), body=st.dictionaries(keys, values, max_size=6))
def test_random_documents_never_crash(tmp_path, kind, body):
    buf = io.StringIO()
    YAML(typ="safe", pure=True).dump({"kind": kind, **body}, buf)
    p = tmp_path / "fuzz.yaml"
    p.write_text(buf.getvalue(), encoding="utf-8")
    loads_or_reports(p)


@FUZZ
@given(raw=st.binary(max_size=60))
def test_random_bytes_never_crash(tmp_path, raw):
    p = tmp_path / "fuzz.yaml"
    p.write_bytes(raw)
    loads_or_reports(p)


@FUZZ
@given(which=st.integers(0, len(SOURCES) - 1), text=st.data())
def test_mutated_systems_never_crash(tmp_path, which, text):
    import shutil

    from hshc.model import load_system

    target = tmp_path / "case"
    if target.exists():
        shutil.rmtree(target)
    for folder in ("models/factory", "specs/factory"):
        shutil.copytree(ROOT / folder, target / folder)
    victim = target / SOURCES[which].relative_to(ROOT)
    victim.write_text(text.draw(mutated()), encoding="utf-8")
    try:
        load_system(
            target / "models" / "factory" / "factory.yaml",
            {"n_m2": text.draw(st.sampled_from([0, 1, 2, "3", "x", -1, 1.5]))},
        )
    except ModelError as e:
        assert e.diagnostics
