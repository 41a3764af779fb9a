"""Every public function and method of hshc has a numpydoc docstring, and one that takes
parameters names each of them in a ``Parameters`` section (as python-control checks its
own; issue 14).

Public: not starting with ``_``, at the top of a module whose path has no ``_`` part, or
a method of such a class.  The typer commands of :mod:`hshc.cli` are left out: their
parameters are documented by their ``help=`` texts, and their docstring is ``--help``.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "hshc"
SECTION = re.compile(r"^Parameters\n-{3,}\n", re.M)
NEXT = re.compile(
    r"^(Returns|Yields|Receives|Other Parameters|Raises|Warns|Warnings|"
    r"See Also|Notes|References|Examples|Attributes|Methods)\n-{3,}$",
    re.M,
)


def _params(fn: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> list[str]:
    a = fn.args
    names = [x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
    if method and names and names[0] in ("self", "cls") and not _is_static(fn):
        names = names[1:]
    names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
    return names


def _is_static(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list)


def _is_command(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    for d in fn.decorator_list:
        t = d.func if isinstance(d, ast.Call) else d
        if isinstance(t, ast.Attribute) and t.attr in ("command", "callback"):
            return True
    return False


def documented_parameters(doc: str) -> set[str] | None:
    """The names listed in a docstring's Parameters section (None: no such section).

    Parameters
    ----------
    doc : str
        A docstring as :func:`ast.get_docstring` gives it (dedented).
    """
    m = SECTION.search(doc)
    if m is None:
        return None
    body = doc[m.end() :]
    end = NEXT.search(body)
    body = body[: end.start()] if end else body
    names: set[str] = set()
    for line in body.splitlines():
        if line and not line[0].isspace():
            head = line.split(" :", 1)[0]
            names |= {n.strip().lstrip("*") for n in head.split(",")}
    return names


def public_functions() -> list[tuple[str, str, ast.FunctionDef | ast.AsyncFunctionDef, bool]]:
    """(file, qualified name, node, is a method) of every public function of hshc."""
    out = []
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent)
        if any(part.startswith("_") and part != "__init__.py" for part in rel.parts):
            continue
        funcs = (ast.FunctionDef, ast.AsyncFunctionDef)
        for n in ast.parse(p.read_text(encoding="utf-8")).body:
            if isinstance(n, funcs) and not n.name.startswith("_") and not _is_command(n):
                out.append((str(rel), n.name, n, False))
            elif isinstance(n, ast.ClassDef) and not n.name.startswith("_"):
                out += [
                    (str(rel), f"{n.name}.{m.name}", m, True)
                    for m in n.body
                    if isinstance(m, funcs) and not m.name.startswith("_")
                ]
    return out


def problems() -> list[str]:
    """One line per public function whose docstring is missing or incomplete."""
    bad = []
    for rel, name, fn, method in public_functions():
        doc = ast.get_docstring(fn)
        where = f"{rel}:{fn.lineno} {name}"
        if doc is None:
            bad.append(f"{where}: no docstring")
            continue
        params = _params(fn, method)
        if not params:
            continue
        listed = documented_parameters(doc)
        if listed is None:
            bad.append(f"{where}: no Parameters section (for {', '.join(params)})")
        elif missing := [p for p in params if p not in listed]:
            bad.append(f"{where}: Parameters does not name {', '.join(missing)}")
    return bad


def test_every_public_function_has_a_numpydoc_docstring():
    assert problems() == []


def test_the_check_finds_what_it_should():
    """The meta-test can fail: a section that names every parameter passes, others not."""
    good = "Sum.\n\nParameters\n----------\na, b : int\n    Terms.\n*args\n\nReturns\n-------\nint"
    assert documented_parameters(good) == {"a", "b", "args"}
    assert documented_parameters("Sum of a and b.") is None
    assert documented_parameters("Sum.\n\nParameters\n----------\na : int\n") == {"a"}


@pytest.mark.parametrize(
    "src, method, want",
    [
        ("def f(a, *b, c=1, **d): pass", False, ["a", "c", "b", "d"]),
        ("def f(self, x): pass", True, ["x"]),
    ],
)
def test_parameters_of_a_signature(src, method, want):
    fn = ast.parse(src).body[0]
    assert _params(fn, method) == want
