"""Safe YAML reading that keeps the position of every key and value.

The file is read as bytes (missing, binary and non-UTF-8 files are reported, not
raised), composed into a node graph, checked for tags outside
the YAML core schema and for alias bombs, and only then turned into plain Python data
(``dict``/``list``/``str``/``int``/``float``/``bool``/``None``).  We build the data from
the nodes ourselves instead of running a YAML constructor: no constructor ever sees a
tag, duplicate keys are caught, and positions are recorded for every path in a
:class:`Positions` table (1-based line and column) used to place diagnostics.

Composition uses libyaml (through PyYAML's C parser) with the YAML 1.2 core-schema
resolver of :mod:`ruamel.yaml`, which is ten times faster than ruamel's pure-Python
parser; a document libyaml rejects, or one with a ``%YAML`` directive or a tab, is
composed by ruamel instead, so syntax errors always carry ruamel's messages and positions.  Both
paths give the same data and positions (``tests/test_model_yaml_fast.py``).
"""

from __future__ import annotations

import io
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from ruamel.yaml import YAML
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from .errors import Collector, excerpt

__all__ = ["Positions", "YamlDocument", "read_yaml", "MAX_NODES"]


class YamlNode(Protocol):
    """A composed YAML node, of ruamel or of PyYAML's libyaml composer: both have these
    (``id`` is ``'scalar'``, ``'sequence'`` or ``'mapping'``)."""

    tag: Any
    id: str
    value: Any
    style: Any
    start_mark: Any
    end_mark: Any


#: Largest number of nodes that aliases may add to a document when expanded.
MAX_NODES = 100_000
#: Deepest nesting of lists and mappings accepted.
MAX_DEPTH = 100
#: Largest file accepted, in bytes.
MAX_BYTES = 10_000_000

Path_ = tuple[str | int, ...]

_CORE = "tag:yaml.org,2002:"
_SCALAR_TAGS = {f"{_CORE}{t}" for t in ("str", "int", "float", "bool", "null", "timestamp")}


@dataclass
class Positions:
    """Where every key and value of a document is, by path (1-based line, column).

    Attributes
    ----------
    keys : dict
        ``path -> (line, column)`` of the mapping key that ends ``path``.
    values : dict
        ``path -> (line, column)`` of the value (or list item) at ``path``.
    strings : dict
        ``path -> (start, end)`` character span in ``text`` of each string scalar; used
        to place errors inside expression strings.
    text : str
        The document's source text.
    """

    keys: dict[Path_, tuple[int, int]] = field(default_factory=dict)
    values: dict[Path_, tuple[int, int]] = field(default_factory=dict)
    strings: dict[Path_, tuple[int, int]] = field(default_factory=dict)
    text: str = ""

    def key(self, path: Path_) -> tuple[int, int]:
        """Position of the key at ``path``, else of its value, else of the nearest parent.

        Parameters
        ----------
        path : Path_
            The file.
        """
        p = tuple(path)
        if p in self.keys:
            return self.keys[p]
        return self.value(p)

    def value(self, path: Path_) -> tuple[int, int]:
        """Position of the value at ``path``, or of the nearest enclosing value that exists.

        Parameters
        ----------
        path : Path_
            The file.
        """
        p = tuple(path)
        while p:
            if p in self.values:
                return self.values[p]
            p = p[:-1]
        return self.values.get((), (1, 1))

    def inside(self, path: Path_, offset: int) -> tuple[int, int]:
        """Position of character ``offset`` (0-based) of the string value at ``path``.

        Walks the source text of the value, counting a line break plus the following
        indentation as the one character YAML folds it into, so the position is right
        for plain, quoted, multi-line and block scalars (escape sequences aside).

        Parameters
        ----------
        path : Path_
            The file.
        offset : int
        """
        p = tuple(path)
        if p not in self.strings:
            return self.value(p)
        start, end = self.strings[p]
        src = self.text
        i = start
        if i < end and src[i] in "|>":  # block scalar: content starts on the next line
            i = src.find("\n", i) + 1
            while i < end and src[i] in " \t":
                i += 1
        elif i < end and src[i] in "\"'":  # opening quote
            i += 1
        k = 0
        while i < end and k < offset:
            if src[i] in "\r\n":  # a line break and the next indentation: one character
                while i < end and src[i] in " \t\r\n":
                    i += 1
            else:
                i += 1
            k += 1
        while i < end and src[i] in "\r\n":
            i += 1
        line = src.count("\n", 0, i) + 1
        return line, i - (src.rfind("\n", 0, i) + 1) + 1


@dataclass
class YamlDocument:
    """Plain data of a YAML file together with its :class:`Positions`."""

    path: Path
    data: Any
    positions: Positions


def _mark(node: YamlNode) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _expanded_size(root: YamlNode, out: Collector) -> bool:
    """Check tags, nesting depth, and that aliases add few nodes; False if not.

    Sizes are memoised per node, so the check costs one pass over the distinct nodes
    even for an alias bomb whose expansion has billions.
    """
    size: dict[int, int] = {}
    active: set[int] = set()

    def visit(node: YamlNode, depth: int = 0) -> int:
        k = id(node)
        if k in size:
            return size[k]
        if k in active:
            raise _Recursive(node)
        if depth > MAX_DEPTH:
            raise _TooDeep(node)
        tag = str(node.tag)
        kind = node.id
        if (
            kind == "scalar"
            and tag not in _SCALAR_TAGS
            or (kind == "mapping" and tag != f"{_CORE}map")
            or (kind == "sequence" and tag != f"{_CORE}seq")
        ):
            raise _BadTag(node)
        active.add(k)
        n = 1
        if kind == "mapping":
            for kn, vn in node.value:
                if str(kn.tag) == f"{_CORE}merge":
                    n += visit(vn, depth + 1)
                    continue
                n += visit(kn, depth + 1) + visit(vn, depth + 1)
        elif kind == "sequence":
            for vn in node.value:
                n += visit(vn, depth + 1)
        active.discard(k)
        size[k] = n
        return n

    try:
        total = visit(root)
    except _BadTag as e:
        tag = str(e.node.tag).replace(_CORE, "!!")
        out.add(
            _mark(e.node),
            f"YAML tag {excerpt(tag)} is not allowed; "
            "model files use plain YAML (maps, lists, strings, numbers, booleans)",
        )
        return False
    except _Recursive as e:
        out.add(_mark(e.node), "recursive YAML alias: a node contains itself")
        return False
    except _TooDeep as e:
        out.add(_mark(e.node), f"lists and mappings are nested deeper than {MAX_DEPTH} levels")
        return False
    if total - len(size) > MAX_NODES:  # nodes added by expanding aliases
        out.add(
            _mark(root),
            f"YAML aliases expand to more than {MAX_NODES} nodes "
            "(an alias bomb?); write the data out instead of nesting aliases",
        )
        return False
    return True


class _BadTag(Exception):
    def __init__(self, node: YamlNode):
        self.node = node


class _TooDeep(Exception):
    def __init__(self, node: YamlNode):
        self.node = node


class _Recursive(Exception):
    def __init__(self, node: YamlNode):
        self.node = node


def _number(text: str, tag: str) -> int | float:
    t = text.replace("_", "")
    if tag.endswith("int"):
        sign = -1 if t.startswith("-") else 1
        body = t.lstrip("+-")
        low = body.lower()
        if low.startswith(("0x", "0o", "0b")):
            return sign * int(body, 0)
        return sign * int(body, 10)  # YAML 1.2: a leading 0 is still decimal
    low = t.lower()
    if low.lstrip("+-") == ".inf":
        return float("-inf") if low.startswith("-") else float("inf")
    if low == ".nan":
        return float("nan")
    return float(t)


def _scalar(node: YamlNode) -> Any:
    tag = str(node.tag)
    if tag in (f"{_CORE}int", f"{_CORE}float"):
        try:
            return _number(node.value, tag)
        except ValueError:
            return str(node.value)
    if tag == f"{_CORE}bool":
        return str(node.value).lower() in ("true", "yes", "on", "y")
    if tag == f"{_CORE}null":
        return None
    if node.style == ">" and _is_ruamel(node):
        # ruamel marks the fold points of folded scalars with '\a'
        return str(node.value).replace("\a", "")
    return str(node.value)


def _build(node: YamlNode, path: Path_, pos: Positions, out: Collector) -> Any:
    pos.values.setdefault(path, _mark(node))
    if node.id == "scalar":
        value = _scalar(node)
        if isinstance(value, str):
            pos.strings[path] = (node.start_mark.index, node.end_mark.index)
        return value
    if node.id == "sequence":
        return [_build(v, (*path, i), pos, out) for i, v in enumerate(node.value)]
    result: dict[Any, Any] = {}
    merged: list[YamlNode] = []
    for kn, vn in node.value:
        if str(kn.tag) == f"{_CORE}merge":
            merged.extend(vn.value if vn.id == "sequence" else [vn])
            continue
        key = _build_key(kn, out)
        if key is None:
            continue
        if key in result:
            out.add(_mark(kn), f"duplicate key {excerpt(key)}")
            continue
        pos.keys[(*path, key)] = _mark(kn)
        result[key] = _build(vn, (*path, key), pos, out)
    for mn in merged:
        if mn.id != "mapping":
            out.add(_mark(mn), "a merge key '<<' must refer to a mapping")
            continue
        for k, v in _build(mn, path, pos, out).items():
            result.setdefault(k, v)
    return result


def _build_key(node: YamlNode, out: Collector) -> str | None:
    if node.id != "scalar":
        out.add(_mark(node), "mapping keys must be plain names, not lists or mappings")
        return None
    value = _scalar(node)
    return str(value).lower() if isinstance(value, bool) else str(value)


def _decode(raw: bytes, out: Collector) -> str | None:
    if b"\x00" in raw:
        out.add((1, 1), "binary file (contains NUL bytes); expected a UTF-8 YAML text file")
        return None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        before = raw[: e.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        col = len(before) - (before.rfind("\n") + 1) + 1
        out.add(
            (line, col), f"file is not valid UTF-8 (byte 0x{raw[e.start]:02x}); save it as UTF-8"
        )
        return None
    return text.removeprefix("\ufeff")


def _is_ruamel(node: YamlNode) -> bool:
    return type(node).__module__.startswith("ruamel")


def _make_fast_loader():
    """A libyaml composer with ruamel's YAML 1.2 implicit resolvers, or ``None``."""
    try:
        import yaml
        from yaml.cyaml import CParser  # only present when PyYAML was built with libyaml
    except ImportError:
        return None
    from ruamel.yaml.resolver import implicit_resolvers

    class Loader(CParser, yaml.resolver.BaseResolver):
        def __init__(self, stream: str):
            CParser.__init__(self, stream)
            yaml.resolver.BaseResolver.__init__(self)

    Loader.yaml_implicit_resolvers = {}
    for versions, tag, regexp, first in implicit_resolvers:
        if (1, 2) in versions:
            Loader.add_implicit_resolver(tag, regexp, first)
    return Loader


_FAST_LOADER: Any = False  # built on first use


def _compose_fast(text: str) -> list | None:
    """All documents' root nodes composed by libyaml; ``None`` to let ruamel do it: no
    libyaml, a ``%YAML`` directive, a tab (libyaml accepts some tabs ruamel rejects), or
    anything libyaml rejects."""
    global _FAST_LOADER
    if _FAST_LOADER is False:
        _FAST_LOADER = _make_fast_loader()
    if _FAST_LOADER is None or "%YAML" in text or "\t" in text:
        return None
    import yaml

    loader = _FAST_LOADER(text)
    try:
        nodes = []
        while loader.check_node():
            nodes.append(loader.get_node())
    except (yaml.YAMLError, RecursionError, ValueError):
        return None
    finally:
        loader.dispose()
    # an empty plain scalar (``key:`` with no value) is placed differently by the two
    # (libyaml: after the colon, ruamel: at the next token); keep ruamel's positions
    return None if any(_has_empty_plain(n, set()) for n in nodes) else nodes


def _has_empty_plain(node, seen: set) -> bool:
    stack = [node]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if n.id == "scalar":
            if n.value == "" and not n.style:
                return True
        elif n.id == "sequence":
            stack.extend(n.value)
        else:
            for k, v in n.value:
                stack.append(k)
                stack.append(v)
    return False


_DIRECTIVE = re.compile(r"^%YAML[ \t]+(\S*)", re.MULTILINE)


def _version_ok(text: str, out: Collector) -> bool:
    """Only YAML 1.2: a ``%YAML 1.1`` directive would bring back 1.1 booleans (``yes``)."""
    for m in _DIRECTIVE.finditer(text):
        if m.group(1) != "1.2":
            line = text.count("\n", 0, m.start()) + 1
            out.add(
                (line, m.start(1) - m.start() + 1),
                f"%YAML {excerpt(m.group(1), 10)} directive: model files are YAML 1.2 "
                "(where yes, no, on and off are strings); remove the directive",
            )
            return False
    return True


def read_yaml(path: str | Path, out: Collector) -> YamlDocument | None:
    """Read one YAML file safely; problems go to ``out`` and give ``None``.

    Parameters
    ----------
    path : str or Path
        The file.
    out : Collector
        Receives a diagnostic for every problem found.

    Returns
    -------
    YamlDocument or None
        ``None`` when the file cannot be read as a single, safe YAML document.
    """
    p = Path(path)
    try:
        if not stat.S_ISREG(os.stat(p).st_mode) and not p.is_dir():
            out.add((1, 1), "not a regular file (a FIFO, device or socket); expected a YAML file")
            return None
        raw = p.read_bytes()
    except FileNotFoundError:
        out.add((1, 1), "file not found")
        return None
    except IsADirectoryError:
        out.add((1, 1), "is a directory, expected a YAML file")
        return None
    except OSError as e:
        out.add((1, 1), f"cannot read file: {e.strerror}")
        return None
    if len(raw) > MAX_BYTES:
        out.add(
            (1, 1),
            f"file is larger than {MAX_BYTES // 1_000_000} MB; model files are small text files",
        )
        return None
    text = _decode(raw, out)
    if text is None or not _version_ok(text, out):
        return None
    try:
        nodes = _compose_fast(text)
        if nodes is None:
            nodes = list(YAML(typ="rt").compose_all(io.StringIO(text)))
    except MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = e.problem or e.context or "syntax error"
        ctx = f" ({e.context})" if e.context and e.problem else ""
        out.add(where, f"YAML syntax error: {problem}{ctx}")
        return None
    except YAMLError as e:
        out.add((1, 1), f"YAML error: {e}")
        return None
    except RecursionError:
        out.add((1, 1), f"lists and mappings are nested deeper than {MAX_DEPTH} levels")
        return None
    nodes = [n for n in nodes if n is not None]
    if not nodes:
        out.add((1, 1), "file is empty; expected a YAML mapping with a 'kind' key")
        return None
    if len(nodes) > 1:
        out.add(_mark(nodes[1]), "a model file holds one YAML document, found several")
        return None
    root = nodes[0]
    if not _expanded_size(root, out):
        return None
    pos = Positions(text=text)
    data = _build(root, (), pos, out)
    return YamlDocument(p, data, pos)
