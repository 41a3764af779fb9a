"""libyaml's composer (the fast path of hshc.model.yamlio) agrees with ruamel's.

``read_yaml`` composes with libyaml under ruamel's YAML 1.2 resolvers and falls back to
ruamel when libyaml rejects a document.  Every YAML file of the repository and random
documents built from YAML's tricky corners (1.1-only booleans and octals, merge keys,
anchors, folded and literal blocks, flow collections, ``=``, timestamps) must give the
same data, positions and diagnostics on both paths.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hshc.model import yamlio
from hshc.model.errors import Collector

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted(
    p
    for d in ("models", "specs", "scenarios", "tests/data", "schemas", "docs")
    for p in (ROOT / d).rglob("*.yaml")
)


def _both(path: Path) -> tuple[tuple, tuple]:
    def run() -> tuple:
        out = Collector(path)
        doc = yamlio.read_yaml(path, out)
        got = (
            None
            if doc is None
            else (doc.data, doc.positions.keys, doc.positions.values, doc.positions.strings)
        )
        return got, [(d.line, d.column, d.message) for d in out.diagnostics]

    fast = run()
    saved = yamlio._compose_fast
    yamlio._compose_fast = lambda _text: None
    try:
        slow = run()
    finally:
        yamlio._compose_fast = saved
    return fast, slow


def test_libyaml_is_available():
    """The fast path is really used (PyYAML wheels ship libyaml)."""
    assert yamlio._compose_fast("a: 1\n") is not None


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_repository_files_compose_alike(path):
    fast, slow = _both(path)
    assert repr(fast) == repr(slow)


SCALARS = [
    "yes",
    "No",
    "on",
    "OFF",
    "y",
    "n",
    "true",
    "False",
    "null",
    "~",
    "Null",
    "",
    "0o17",
    "017",
    "0x1F",
    "0b101",
    "1_000",
    "-3",
    "+4",
    "1e3",
    "1.5e-3",
    ".5",
    "1.",
    ".inf",
    "-.Inf",
    ".nan",
    "=",
    "2001-12-14",
    "2001-12-14t21:59:43.10-05:00",
    "12:30",
    "a b",
    "uav.arm",
    "x < 0.5 and h > 1",
    "'quoted: yes'",
    '"dq \\t é"',
    "é",
    "0.1",
    "-0",
    "1_0.5",
]


@st.composite
def documents(draw, depth: int = 0) -> str:
    """Block-style YAML text with random keys, scalars, flows, blocks and anchors."""
    lines = []
    n = draw(st.integers(1, 4))
    keys = draw(
        st.lists(
            st.sampled_from(["a", "b", "kind", "yes", "on", "1", "x y", "<<", "events", "é"]),
            min_size=n,
            max_size=n,
        )
    )
    for k in keys:
        form = draw(st.integers(0, 6 if depth < 2 else 3))
        pad = "  " * depth
        if form == 0:
            lines.append(f"{pad}{k}: {draw(st.sampled_from(SCALARS))}")
        elif form == 1:
            items = draw(st.lists(st.sampled_from(SCALARS[:30]), max_size=3))
            lines.append(f"{pad}{k}: [{', '.join(x or 'null' for x in items)}]")
        elif form == 2:
            lines.append(f"{pad}{k}: >\n{pad}  folded line one\n{pad}  line two\n")
        elif form == 3:
            lines.append(f"{pad}{k}: |\n{pad}  literal {draw(st.sampled_from(SCALARS))}\n")
        elif form == 4:
            lines.append(f"{pad}{k}: &anc{depth}\n" + draw(documents(depth + 1)))
        elif form == 5:
            lines.append(f"{pad}{k}:")
            for x in draw(st.lists(st.sampled_from(SCALARS), min_size=1, max_size=3)):
                lines.append(f"{pad}  - {x}")
        else:
            lines.append(f"{pad}{k}: {{p: {draw(st.sampled_from(SCALARS[:20])) or '~'}, q: 2}}")
        if draw(st.booleans()):
            lines.append(f"{pad}# comment {draw(st.sampled_from(SCALARS))}")
    return "\n".join(lines) + "\n"


@pytest.mark.filterwarnings("ignore::ruamel.yaml.error.ReusedAnchorWarning")
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    text=documents(),
    noise=st.sampled_from(["", "\t", "  ", ": ", "- ", "*anc0", "&", "---\n", "[", "'", "!!str x"]),
    where=st.integers(0, 400),
)
def test_random_documents_compose_alike(tmp_path_factory, text, noise, where):
    """Valid documents, and documents broken by one inserted token (which libyaml may
    reject: then ruamel reports, on both paths)."""
    i = min(where, len(text))
    path = tmp_path_factory.mktemp("y") / "doc.yaml"
    path.write_text(text[:i] + noise + text[i:], encoding="utf-8")
    fast, slow = _both(path)
    assert repr(fast) == repr(slow)  # repr: nan == nan
