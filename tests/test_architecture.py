"""The layers of docs/engine.md hold in the code: model -> des -> synthesis -> export ->
control -> sim -> cli, lower layers never import upper ones, and no module of a package
imports another in a cycle (not even from inside a function, which only hides one)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "hshc"

#: rank of each sub-package; a module may import only packages of lower or equal rank
RANK = {
    "des": 0,
    "model": 1,
    "synthesis": 2,
    "export": 2,
    "review": 3,
    "deploy": 3,
    "control": 3,
    "sim": 4,
    "campaign": 5,
    "cli": 6,
}


def _module(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Modules of hshc this file imports, anywhere in it."""
    mod = _module(path)
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("hshc")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if name.startswith("hshc"):
                out.add(name)
                out |= {f"{name}.{a.name}" for a in node.names}
    return out


def _graph() -> dict[str, set[str]]:
    files = {_module(p): p for p in PKG.rglob("*.py")}
    return {m: {i for i in _imports(p) if i in files and i != m} for m, p in files.items()}


def _layer(mod: str) -> str | None:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else None


def test_lower_layers_never_import_upper_ones():
    bad = []
    for mod, deps in _graph().items():
        a = _layer(mod)
        for d in deps:
            b = _layer(d)
            if a in RANK and b in RANK and RANK[b] > RANK[a]:
                bad.append((mod, d))
    assert bad == []


def _cycle(g: dict[str, set[str]]) -> list[str]:
    """One import cycle of the graph ``g`` (module -> modules it imports), or []."""
    seen: dict[str, int] = {}
    cycle: list[str] = []

    def visit(m: str, path: list[str]) -> None:
        if cycle:
            return
        seen[m] = 1
        for d in sorted(g.get(m, ())):
            if seen.get(d) == 1:
                cycle.extend(path[path.index(d) :] + [d] if d in path else [m, d])
                return
            if d not in seen:
                visit(d, path + [d])
        seen[m] = 2

    for m in sorted(g):
        if m not in seen:
            visit(m, [m])
    return cycle


def _is_init(mod: str) -> bool:
    return (PKG / Path(*mod.split(".")[1:]) / "__init__.py").is_file() or mod == "hshc"


@pytest.mark.parametrize(
    "package", ["des", "model", "synthesis", "export", "review", "control", "sim"]
)
def test_no_import_cycle_inside_a_package(package):
    g = {
        m: {
            d
            for d in deps
            if _layer(d) == package and not d.endswith("__init__") and d != f"hshc.{package}"
        }
        for m, deps in _graph().items()
        if _layer(m) == package and m != f"hshc.{package}"
    }
    assert _cycle(g) == []


def test_no_import_cycle_across_the_modules_of_hshc():
    """Over every module of hshc (cli, errors, fsio and every package's modules; a
    package's ``__init__`` only re-exports, so it is left out)."""
    g = {m: {d for d in deps if not _is_init(d)} for m, deps in _graph().items() if not _is_init(m)}
    assert _cycle(g) == []


def test_the_cycle_finder_finds_a_cycle():
    """The check above can fail: a two-module cycle and a three-module one are found."""
    assert _cycle({"a": {"b"}, "b": {"a"}}) == ["a", "b", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) == []


def test_synthesis_modules_import_each_other_one_way():
    """workflow -> symmetric -> steps -> results: the split that broke the cycle of
    workflow <-> symmetric (issue 14)."""
    g = _graph()
    assert "hshc.synthesis.symmetric" in g["hshc.synthesis.workflow"]
    for low in ("hshc.synthesis.symmetric", "hshc.synthesis.steps", "hshc.synthesis.results"):
        assert "hshc.synthesis.workflow" not in g[low], low
    assert "hshc.synthesis.symmetric" not in g["hshc.synthesis.steps"]
    assert (
        g["hshc.synthesis.results"] & {"hshc.synthesis.steps", "hshc.synthesis.symmetric"} == set()
    )


def test_every_error_class_of_hshc_is_an_hshc_error():
    """One root for every user error (issue 14), so the CLI needs one except clause."""
    import importlib
    import inspect

    from hshc.errors import HshcError

    bad = []
    for path in sorted(PKG.rglob("*.py")):
        mod = _module(path)
        if mod.startswith("hshc.sim") or mod.startswith("hshc.campaign"):
            try:
                m = importlib.import_module(mod)
            except ImportError:  # the sim extra is not installed
                continue
        else:
            m = importlib.import_module(mod)
        for name, obj in vars(m).items():
            if (
                inspect.isclass(obj)
                and issubclass(obj, Exception)
                and obj.__module__ == mod
                and not name.startswith("_")
            ):
                if not issubclass(obj, HshcError):
                    bad.append(f"{mod}.{name}")
    assert bad == []


def _code_lines(fn: ast.FunctionDef) -> int:
    """Lines of a function's body without its docstring."""
    body = (
        fn.body[1:]
        if (
            fn.body
            and isinstance(fn.body[0], ast.Expr)
            and isinstance(fn.body[0].value, ast.Constant)
        )
        else fn.body
    )
    return 0 if not body else body[-1].end_lineno - body[0].lineno + 1


@pytest.mark.parametrize(
    "path, name",
    [
        ("des/product.py", "explore"),
        ("des/control.py", "supreduce"),
        ("des/ops.py", "distinguishing_string"),
        ("des/automaton.py", "from_lists"),
        ("export/ads.py", "iter_ads"),
        ("export/ads.py", "_read_ads"),
    ],
)
def test_the_long_functions_stay_split_into_named_steps(path, name):
    """They were 90-131 lines (issue 14); now named steps of at most 40 lines each."""
    tree = ast.parse((PKG / path).read_text())
    fns = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == name]
    assert fns and all(_code_lines(f) <= 40 for f in fns), [_code_lines(f) for f in fns]


def _attribute_writes(tree: ast.AST) -> list[tuple[str, int, str]]:
    """(function, line, target) of every assignment to an attribute, with the class the
    function is a method of ('' for a module-level function)."""
    out = []

    def visit(node: ast.AST, cls: str, fn: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                visit(child, child.name, fn)
            elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(child, cls, f"{cls}.{child.name}" if cls else child.name)
            else:
                targets: list[ast.expr] = []
                if isinstance(child, ast.Assign):
                    targets = list(child.targets)
                elif isinstance(child, ast.AugAssign | ast.AnnAssign):
                    targets = [child.target]
                while targets:
                    t = targets.pop()
                    if isinstance(t, ast.Tuple | ast.List):
                        targets.extend(t.elts)
                    elif isinstance(t, ast.Starred):
                        targets.append(t.value)
                    elif isinstance(t, ast.Attribute):  # obj.x = ..., not d[obj.x] = ...
                        out.append((fn, t.lineno, ast.unparse(t)))
                visit(child, cls, fn)

    visit(tree, "", "")
    return out


def test_no_phase_of_the_loop_writes_into_another_modules_objects():
    """Issue 23: each phase of a tick reads typed values and calls the robots' own
    methods; only the Simulation sets its own attributes (``self.x``)."""
    tree = ast.parse((PKG / "sim" / "loop" / "tick.py").read_text())
    own = {n.name for n in ast.walk(tree) if isinstance(n, ast.ClassDef)}
    bad = [
        (fn, line, target)
        for fn, line, target in _attribute_writes(tree)
        if not (target.startswith("self.") and fn.split(".")[0] in own)
    ]
    assert bad == []


def test_the_tick_reads_in_one_screen():
    """Issue 23: ``Simulation.tick`` calls the phases and is at most 30 lines."""
    tree = ast.parse((PKG / "sim" / "loop" / "tick.py").read_text())
    tick = next(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == "tick")
    assert tick.end_lineno - tick.lineno + 1 <= 30
    called = {
        c.func.id
        for c in ast.walk(tick)
        if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)
    }
    assert {"sense", "communicate", "decide", "actuate", "record"} <= called


#: the simulator's folders, lowest first (issue 23): the world knows no robot, the robots
#: no loop, the result no loop at run time, the outputs read the result (and the bank's
#: names, for the supervisors' timeline); only the runner sees everything
SIM_RANK = {
    "errors": 0,
    "_pb": 0,
    "world": 1,
    "robots": 2,
    "scenario": 3,
    "result": 4,
    "loop": 5,
    "outputs": 6,
    "runner": 7,
}


def _runtime_imports(path: Path) -> set[str]:
    """Like :func:`_imports`, without what ``if TYPE_CHECKING:`` imports (annotations)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
            node.body = [ast.Pass()]
    tmp = ast.unparse(tree)
    out = set()
    for node in ast.walk(ast.parse(tmp)):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hshc.sim."):
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("hshc.sim.")}
        elif isinstance(node, ast.ImportFrom) and node.level:
            out.add("hshc.sim.<relative>")
    return out


def test_the_simulator_folders_import_downwards():
    sim = PKG / "sim"
    bad = []
    for f in sim.rglob("*.py"):
        part = f.relative_to(sim).parts[0].removesuffix(".py")
        if part == "__init__":
            continue
        for d in _runtime_imports(f):
            if f.relative_to(sim).parts[0] == "scenario" and d == "hshc.sim.<relative>":
                continue  # the scenario package's modules import each other
            other = d.split(".")[2]
            if other not in SIM_RANK or SIM_RANK[other] > SIM_RANK[part]:
                bad.append((str(f.relative_to(sim)), d))
    assert bad == []
    assert set(SIM_RANK) >= {p.stem for p in sim.iterdir() if p.name != "__init__.py"} - {
        "__pycache__"
    }


def test_operating_system_settings_live_in_one_module():
    """The allocator, thread counts and helper processes are set in hshc/ostune.py only
    (issue 23): no other module calls mallopt, picks a multiprocessing start method,
    sets the ray-cast threads or holds Dask's worker settings."""
    markers = {"mallopt", "get_context", "get_all_start_methods", "cpu_count"}
    texts = ("HSHC_RAY_THREADS", "distributed.nanny", "MALLOC_")
    bad = []
    for f in PKG.rglob("*.py"):
        if f.name == "ostune.py":
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Attribute) and node.attr in markers:
                bad.append((f.name, node.lineno, node.attr))
            elif (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and node.value.startswith(texts)
            ):
                bad.append((f.name, node.lineno, node.value))
    assert bad == []
