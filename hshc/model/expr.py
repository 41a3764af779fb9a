"""The safe expression language of guards, invariants, resets and flow parameters.

An expression such as ``"obstacle_distance < D_o and not network_connected"`` is parsed
with :func:`ast.parse` in ``mode="eval"``; the Python syntax tree is then translated,
node by node against a strict whitelist, into a small tree of frozen dataclasses that
can only do arithmetic, comparisons, boolean logic and calls of a fixed set of math
functions.  User text is never passed to ``eval`` or ``compile``.  Translation also
checks names (against the names the caller allows, with their types) and types
(``real`` or ``bool``), and reports every problem with its offset in the text.

Examples
--------
>>> g = parse_expression("0 <= d < D_o and not connected",
...                      {"d": "real", "D_o": "real", "connected": "bool"}, expect="bool")
>>> g.type, sorted(g.names)
('bool', ['D_o', 'connected', 'd'])
>>> g.evaluate({"d": 1.0, "D_o": 1.5, "connected": False})
True
>>> parse_expression("hypot(3, 4) + max(1, 2) * 2", {}).evaluate({})
9.0
>>> parse_expression("__import__('os')", {})
Traceback (most recent call last):
...
hshc.model.expr.ExpressionError: 1: function '__import__' is not allowed (allowed: abs, ...)
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import ClassVar, Literal

from hshc.errors import HshcError

from .errors import Diagnostic, ModelError, did_you_mean

__all__ = [
    "Expression",
    "ExpressionError",
    "EvaluationError",
    "Node",
    "Const",
    "Name",
    "Unary",
    "Binary",
    "Compare",
    "BoolOp",
    "IfElse",
    "Call",
    "FUNCTIONS",
    "CONSTANTS",
    "parse_expression",
]

Type = Literal["real", "bool"]
Value = float | bool

#: Longest expression text accepted.
MAX_LENGTH = 2000


def _norm(*xs: float) -> float:
    return math.sqrt(sum(x * x for x in xs))


def _clip(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


#: Allowed functions: name -> (implementation, minimum arity, maximum arity or None).
FUNCTIONS: dict[str, tuple[Callable[..., float], int, int | None]] = {
    "abs": (abs, 1, 1),
    "min": (min, 1, None),
    "max": (max, 1, None),
    "sqrt": (math.sqrt, 1, 1),
    "hypot": (math.hypot, 1, None),
    "norm": (_norm, 1, None),
    "exp": (math.exp, 1, 1),
    "log": (math.log, 1, 2),
    "sin": (math.sin, 1, 1),
    "cos": (math.cos, 1, 1),
    "tan": (math.tan, 1, 1),
    "asin": (math.asin, 1, 1),
    "acos": (math.acos, 1, 1),
    "atan": (math.atan, 1, 1),
    "atan2": (math.atan2, 2, 2),
    "floor": (lambda x: float(math.floor(x)), 1, 1),
    "ceil": (lambda x: float(math.ceil(x)), 1, 1),
    "clip": (_clip, 3, 3),
}

#: Named constants every expression may use (declared names take precedence).
CONSTANTS: dict[str, Value] = {
    "pi": math.pi,
    "e": math.e,
    "true": True,
    "false": False,
    "True": True,
    "False": False,
}

_ARITH: dict[type, tuple[str, Callable[[float, float], float]]] = {
    ast.Add: ("+", lambda a, b: a + b),
    ast.Sub: ("-", lambda a, b: a - b),
    ast.Mult: ("*", lambda a, b: a * b),
    ast.Div: ("/", lambda a, b: a / b),
    ast.FloorDiv: ("//", lambda a, b: a // b),
    ast.Mod: ("%", lambda a, b: a % b),
    ast.Pow: ("**", lambda a, b: a**b),
}
_CMP: dict[type, tuple[str, Callable[[Value, Value], bool]]] = {
    ast.Lt: ("<", lambda a, b: a < b),
    ast.LtE: ("<=", lambda a, b: a <= b),
    ast.Gt: (">", lambda a, b: a > b),
    ast.GtE: (">=", lambda a, b: a >= b),
    ast.Eq: ("==", lambda a, b: a == b),
    ast.NotEq: ("!=", lambda a, b: a != b),
}
_ARITH_BY_SYMBOL = {sym: fn for sym, fn in _ARITH.values()}
_CMP_BY_SYMBOL = {sym: fn for sym, fn in _CMP.values()}

_FORBIDDEN = {
    ast.Attribute: "attribute access is",
    ast.Subscript: "subscripts are",
    ast.Lambda: "lambdas are",
    ast.List: "lists are",
    ast.Tuple: "tuples are",
    ast.Dict: "dicts are",
    ast.Set: "sets are",
    ast.ListComp: "comprehensions are",
    ast.SetComp: "comprehensions are",
    ast.DictComp: "comprehensions are",
    ast.GeneratorExp: "comprehensions are",
    ast.NamedExpr: "assignments ':=' are",
    ast.JoinedStr: "strings are",
    ast.Starred: "'*' unpacking is",
    ast.Await: "'await' is",
    ast.Yield: "'yield' is",
    ast.YieldFrom: "'yield' is",
    ast.Slice: "slices are",
}


class _Undefined(ArithmeticError):
    """Raised inside evaluation: the operation at character ``at`` has no value."""

    def __init__(self, at: int, message: str):
        super().__init__(message)
        self.at, self.message = at, message


class ExpressionError(HshcError, ValueError):
    """An expression is malformed, uses a forbidden construct, an unknown name or a wrong type.

    Attributes
    ----------
    problems : list of (int, int, str)
        ``(line, offset, message)``: 1-based line within the text (always 1 for single-line
        text), 0-based character offset within that line, and the message.
    """

    def __init__(self, problems: list[tuple[int, int, str]]):
        self.problems = problems
        super().__init__("\n".join(f"{off + 1}: {msg}" for _, off, msg in problems))


class EvaluationError(ModelError):
    """An expression has no value for the values it was given (``log(0)``, ``1/0``).

    A :class:`~hshc.model.errors.ModelError`, so it is reported as
    ``path:line:column: message`` (exit code 2 on the command line): the position is
    the operation's place in the model file when the expression came from one,
    ``<expression>:1:column`` otherwise.
    """


def _undefined(at: int, what: str, exc: BaseException | None = None) -> _Undefined:
    if isinstance(exc, ZeroDivisionError):
        return _Undefined(at, f"{what}: division by zero")
    if isinstance(exc, OverflowError):
        return _Undefined(at, f"{what}: the result is too large")
    if exc is not None:
        return _Undefined(at, f"{what}: {exc}")
    return _Undefined(at, f"{what}: the result is not a finite number")


def _all_checked(nodes: list[Node | None]) -> tuple[Node, ...] | None:
    """The checked operands, or None when one failed its check (already reported)."""
    out = tuple(n for n in nodes if n is not None)
    return out if len(out) == len(nodes) else None


def _real(x: object, at: int, what: str) -> float:
    """``x`` as a finite float, or :class:`_Undefined` (inf, nan, a complex power)."""
    if isinstance(x, complex):
        raise _Undefined(at, f"{what}: a negative number to a fractional power")
    v = float(x)  # type: ignore[arg-type]  # the evaluator passes numbers only (bool, int, float)
    if not math.isfinite(v):
        raise _undefined(at, what)
    return v


def _call(name: str, fn: Callable[..., float], args: list, at: int) -> float:
    """``fn(*args)`` as a finite float, or :class:`_Undefined` naming the call."""
    try:
        out = fn(*args)
    except (ArithmeticError, ValueError) as e:
        raise _undefined(at, _call_text(name, args), e) from None
    if isinstance(out, float) and math.isfinite(out):
        return out
    return _real(out, at, _call_text(name, args))


def _call_text(name: str, args: list) -> str:
    return f"{name}({', '.join(f'{float(v):g}' for v in args)})"


# --------------------------------------------------------------------- the checked tree
class Node:
    """Base class of the checked expression tree; every node is a frozen dataclass."""

    type: Type

    def evaluate(self, env: Mapping[str, Value]) -> Value:  # pragma: no cover - abstract
        """Value of this node with names looked up in ``env``.

        Parameters
        ----------
        env : Mapping[str, Value]
            The values of the names the expression uses.
        """
        raise NotImplementedError


@dataclass(frozen=True)
class Const(Node):
    """A number or boolean literal."""

    value: Value
    type: Type

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        return self.value


@dataclass(frozen=True)
class Name(Node):
    """A variable, parameter, signal or constant, looked up at evaluation time."""

    id: str
    type: Type

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        try:
            return env[self.id]
        except KeyError:
            if self.id in CONSTANTS:
                return CONSTANTS[self.id]
            raise ExpressionError([(1, 0, f"no value given for {self.id!r}")]) from None


@dataclass(frozen=True)
class Unary(Node):
    """``-x``, ``+x`` (real) or ``not x`` (bool)."""

    op: str
    operand: Node
    type: Type

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        v = self.operand.evaluate(env)
        if self.op == "not":
            return not v
        return -v if self.op == "-" else +v


@dataclass(frozen=True)
class Binary(Node):
    """An arithmetic operation on two reals."""

    op: str
    left: Node
    right: Node
    type: Type = "real"
    at: int = 0  # character offset of the operation in the text

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        a, b = self.left.evaluate(env), self.right.evaluate(env)
        try:
            out = _ARITH_BY_SYMBOL[self.op](a, b)
        except (ArithmeticError, ValueError) as e:
            raise _undefined(self.at, f"'{self.op}'", e) from None
        return _real(out, self.at, f"'{self.op}'")


@dataclass(frozen=True)
class Compare(Node):
    """A (possibly chained) comparison ``a < b <= c``."""

    ops: tuple[str, ...]
    operands: tuple[Node, ...]
    type: Type = "bool"

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        left = self.operands[0].evaluate(env)
        for op, node in zip(self.ops, self.operands[1:], strict=True):
            right = node.evaluate(env)
            if not _CMP_BY_SYMBOL[op](left, right):
                return False
            left = right
        return True


@dataclass(frozen=True)
class BoolOp(Node):
    """``a and b and ...`` or ``a or b or ...`` (short-circuit)."""

    op: str
    values: tuple[Node, ...]
    type: Type = "bool"

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        if self.op == "and":
            return all(v.evaluate(env) for v in self.values)
        return any(v.evaluate(env) for v in self.values)


@dataclass(frozen=True)
class IfElse(Node):
    """``then if cond else other``."""

    cond: Node
    then: Node
    other: Node
    type: Type

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        return self.then.evaluate(env) if self.cond.evaluate(env) else self.other.evaluate(env)


@dataclass(frozen=True)
class Call(Node):
    """A call of one of the :data:`FUNCTIONS`."""

    func: str
    args: tuple[Node, ...]
    type: Type = "real"
    at: int = 0  # character offset of the call in the text

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """The node's value.

        Parameters
        ----------
        env : mapping of str to value
            The values of the names the expression uses.
        """
        args = [a.evaluate(env) for a in self.args]
        return _call(self.func, FUNCTIONS[self.func][0], args, self.at)


# --------------------------------------------------------------------- the public object
@dataclass(frozen=True)
class Expression:
    """A checked expression: its source text, its tree, its type and the names it reads.

    Examples
    --------
    >>> r = parse_expression("0.5 * v if v > 0 else 0", {"v": "real"}, expect="real")
    >>> r.evaluate({"v": 3.0}), r.evaluate({"v": -1.0})
    (1.5, 0.0)
    >>> str(r)
    '0.5 * v if v > 0 else 0'
    """

    text: str
    root: Node
    type: Type
    names: frozenset[str]
    #: where the text is: (file, what it is, {offset: (line, column)}), set by the loader
    origin: tuple[str, str, Mapping[int, tuple[int, int]]] | None = field(
        default=None, compare=False, repr=False
    )

    def offsets(self) -> list[int]:
        """Character offsets of the operations that can fail (divisions, powers, calls)."""
        out, todo = set(), [self.root]
        while todo:
            n = todo.pop()
            if isinstance(n, Binary | Call):
                out.add(n.at)
            todo += _children(n)
        return sorted(out)

    def located(self, path: str, what: str, positions: Mapping[int, tuple[int, int]]) -> Expression:
        """This expression, reporting evaluation errors at ``positions`` of ``path``.

        Parameters
        ----------
        path : str
            The file.
        what : str
        positions : Mapping[int, tuple[int, int]]
        """
        return dataclasses.replace(self, origin=(path, what, dict(positions)))

    def evaluate(self, env: Mapping[str, Value]) -> Value:
        """Value of the expression.

        Parameters
        ----------
        env : mapping of str to float or bool
            Values of the variables, parameters and signals it reads.

        Returns
        -------
        float or bool
            ``bool`` for comparisons and logic, ``float`` for arithmetic.

        Raises
        ------
        ExpressionError
            A name it reads has no value in ``env``.
        EvaluationError
            Division by zero, overflow, a math domain error (``sqrt(-1)``, ``log(0)``) or
            a result that is not a finite number; located in the model file, and
            naming the values of the names the expression read.

        Examples
        --------
        >>> parse_expression("log(v) <= 1", {"v": "real"}).evaluate({"v": 0.0})
        Traceback (most recent call last):
        ...
        hshc.model.expr.EvaluationError: <expression>:1:1: log(0): math domain error (with v=0)
        """
        try:
            v = self._compiled(env)
        except _Undefined as e:
            raise self._error(e, env) from None
        return bool(v) if self.type == "bool" else float(v)

    @functools.cached_property
    def _compiled(self) -> Callable[[Mapping[str, Value]], Value]:
        """The tree as nested closures: the same values and errors as
        :meth:`Node.evaluate`, without a method dispatch per node (guards and invariants
        are evaluated on every simulation tick)."""
        return _compile(self.root)

    def _error(self, e: _Undefined, env: Mapping[str, Value]) -> EvaluationError:
        values = ", ".join(
            f"{n}={env[n]:g}" if not isinstance(env[n], bool) else f"{n}={env[n]}"
            for n in sorted(self.names)
            if n in env
        )
        msg = e.message + (f" (with {values})" if values else "")
        if self.origin is None:
            return EvaluationError([Diagnostic("<expression>", 1, e.at + 1, msg)])
        path, what, where = self.origin
        line, col = where.get(e.at, (1, 1))
        return EvaluationError([Diagnostic(path, line, col, f"{what}: {msg}")])

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        return f"Expression({self.text!r})"


# --------------------------------------------------------------------- translation
class _Translator:
    """Turns a Python AST into the checked tree, collecting every problem."""

    KINDS: ClassVar[dict[type, str]] = _FORBIDDEN

    def __init__(self, text: str, names: Mapping[str, Type]):
        self.lines = text.split("\n")
        self.names = names
        self.problems: list[tuple[int, int, str]] = []
        self.used: set[str] = set()

    def error(self, node: ast.AST, message: str, col: int | None = None) -> None:
        line = getattr(node, "lineno", 1)
        col = getattr(node, "col_offset", 0) if col is None else col
        raw = self.lines[line - 1].encode("utf-8")[:col] if line <= len(self.lines) else b""
        self.problems.append((line, len(raw.decode("utf-8", errors="replace")), message))

    def offset(self, node: ast.AST) -> int:
        """Character offset of ``node`` in the (one-line) text."""
        col = getattr(node, "col_offset", 0)
        return len(self.lines[0].encode("utf-8")[:col].decode("utf-8", errors="replace"))

    def operator(self, left: ast.AST, sym: str) -> int:
        """Character offset of the operator ``sym`` that follows the operand ``left``."""
        end = getattr(left, "end_col_offset", None)
        text = self.lines[0]
        start = (
            len(text.encode("utf-8")[:end].decode("utf-8", errors="replace"))
            if end is not None
            else 0
        )
        at = text.find(sym, start)
        return at if at >= 0 else start

    def fold(self, node: ast.AST, built: Node) -> Node | None:
        """``built``, or None with a located problem if it has constant operands and no
        value (``1/0``, ``9**9**9``, ``log(0)``): found at validate time, not at run time."""
        if not _constant(built):
            return built
        try:
            built.evaluate({})
        except _Undefined as e:
            self.problems.append((1, e.at, f"{e.message}, whatever the values"))
            return None
        return built

    def expect(self, node: ast.AST, got: Node | None, want: Type, what: str) -> None:
        if got is not None and got.type != want:
            article = "a boolean" if want == "bool" else "a number"
            self.error(node, f"{what} must be {article}, got a {_describe(got.type)} expression")

    def visit(self, node: ast.AST) -> Node | None:
        method = getattr(self, f"visit_{type(node).__name__}", None)
        if method is not None:
            return method(node)
        kind = self.KINDS.get(type(node), f"{type(node).__name__} expressions are")
        if isinstance(node, ast.Attribute):
            dot = (node.end_col_offset or 0) - len(node.attr) - 1  # point at the '.'
            self.error(node, f"attribute access '.{node.attr}' is not allowed", col=dot)
        else:
            self.error(node, f"{kind} not allowed in expressions")
        return None

    def visit_Constant(self, node: ast.Constant) -> Node | None:
        v = node.value
        if isinstance(v, bool):
            return Const(v, "bool")
        if isinstance(v, int | float):
            return Const(float(v), "real")
        what = "strings" if isinstance(v, str | bytes) else f"constant {v!r}"
        self.error(
            node,
            f"{what} are not allowed in expressions"
            if what == "strings"
            else f"{what} is not allowed in expressions",
        )
        return None

    def visit_Name(self, node: ast.Name) -> Node | None:
        n = node.id
        if n in self.names:
            self.used.add(n)
            return Name(n, self.names[n])
        if n in CONSTANTS:
            v = CONSTANTS[n]
            return Const(v, "bool" if isinstance(v, bool) else "real")
        if n.startswith("__"):
            self.error(node, f"name {n!r} is not allowed")
        elif n in FUNCTIONS:
            self.error(node, f"{n!r} is a function; call it, e.g. '{n}(x)'")
        else:
            known = [*self.names, *CONSTANTS]
            self.error(node, f"unknown name {n!r}{did_you_mean(n, known)}")
        return None

    def visit_Attribute(self, node: ast.Attribute) -> Node | None:
        """A qualified name ``component.location`` or ``component.variable``, when the
        caller allows it (guards over a team); any other attribute access is refused."""
        parts, cur = [node.attr], node.value
        while isinstance(cur, ast.Attribute):
            parts.append(cur.attr)
            cur = cur.value
        if isinstance(cur, ast.Name):
            dotted = ".".join([cur.id, *reversed(parts)])
            if dotted in self.names and not any(x.startswith("__") for x in dotted.split(".")):
                self.used.add(dotted)
                return Name(dotted, self.names[dotted])
        dot = (node.end_col_offset or 0) - len(node.attr) - 1  # point at the '.'
        self.error(node, f"attribute access '.{node.attr}' is not allowed", col=dot)
        return None

    def visit_UnaryOp(self, node: ast.UnaryOp) -> Node | None:
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.Not):
            self.expect(node.operand, operand, "bool", "the operand of 'not'")
            return None if operand is None else Unary("not", operand, "bool")
        if isinstance(node.op, ast.Invert):
            self.error(node, "operator '~' is not allowed; use 'not'")
            return None
        sym = "-" if isinstance(node.op, ast.USub) else "+"
        self.expect(node.operand, operand, "real", f"the operand of unary '{sym}'")
        return None if operand is None else Unary(sym, operand, "real")

    def visit_BinOp(self, node: ast.BinOp) -> Node | None:
        if type(node.op) not in _ARITH:
            self.error(node, "bitwise operators are not allowed; use 'and', 'or', 'not'")
            return None
        sym = _ARITH[type(node.op)][0]
        left, right = self.visit(node.left), self.visit(node.right)
        self.expect(node.left, left, "real", f"the left operand of '{sym}'")
        self.expect(node.right, right, "real", f"the right operand of '{sym}'")
        if left is None or right is None:
            return None
        return self.fold(node, Binary(sym, left, right, at=self.operator(node.left, sym)))

    def visit_Compare(self, node: ast.Compare) -> Node | None:
        if any(type(op) not in _CMP for op in node.ops):
            self.error(node, "only < <= > >= == != comparisons are allowed")
            return None
        nodes = [node.left, *node.comparators]
        operands = [self.visit(n) for n in nodes]
        ops: list[str] = []
        for i, op in enumerate(node.ops):
            sym = _CMP[type(op)][0]
            ops.append(sym)
            a, b = operands[i], operands[i + 1]
            if sym in ("==", "!="):
                if a is not None and b is not None and a.type != b.type:
                    self.error(
                        nodes[i + 1],
                        f"'{sym}' compares a {_describe(a.type)} with a {_describe(b.type)}",
                    )
            else:
                self.expect(nodes[i], a, "real", f"the left operand of '{sym}'")
                self.expect(nodes[i + 1], b, "real", f"the right operand of '{sym}'")
        checked = _all_checked(operands)
        return None if checked is None else Compare(tuple(ops), checked)

    def visit_BoolOp(self, node: ast.BoolOp) -> Node | None:
        sym = "and" if isinstance(node.op, ast.And) else "or"
        values = [self.visit(v) for v in node.values]
        for n, v in zip(node.values, values, strict=True):
            self.expect(n, v, "bool", f"an operand of '{sym}'")
        checked = _all_checked(values)
        return None if checked is None else BoolOp(sym, checked)

    def visit_IfExp(self, node: ast.IfExp) -> Node | None:
        cond, then, other = self.visit(node.test), self.visit(node.body), self.visit(node.orelse)
        self.expect(node.test, cond, "bool", "the condition of 'if'")
        if then is not None and other is not None and then.type != other.type:
            self.error(node.orelse, "both branches of 'if ... else' must have the same type")
        if cond is None or then is None or other is None:
            return None
        return IfElse(cond, then, other, then.type)

    def visit_Call(self, node: ast.Call) -> Node | None:
        func = node.func
        if not isinstance(func, ast.Name):
            return self.visit(func) and None
        allowed = ", ".join(sorted(FUNCTIONS))
        if func.id not in FUNCTIONS:
            hint = did_you_mean(func.id, FUNCTIONS) if not func.id.startswith("__") else ""
            self.error(node, f"function {func.id!r} is not allowed{hint} (allowed: {allowed})")
            return None
        if node.keywords:
            self.error(node.keywords[0].value, f"keyword arguments are not allowed in {func.id}()")
            return None
        args = [self.visit(a) for a in node.args]
        for a, v in zip(node.args, args, strict=True):
            self.expect(a, v, "real", f"an argument of {func.id}()")
        _, lo, hi = FUNCTIONS[func.id]
        if len(args) < lo or (hi is not None and len(args) > hi):
            want = f"{lo}" if lo == hi else f"at least {lo}" if hi is None else f"{lo} to {hi}"
            plural = "" if want.endswith("1") else "s"
            self.error(node, f"{func.id}() takes {want} argument{plural}, got {len(args)}")
            return None
        checked = _all_checked(args)
        if checked is None:
            return None
        return self.fold(node, Call(func.id, checked, at=self.offset(node)))


def _compile(n: Node) -> Callable[[Mapping[str, Value]], Value]:
    """Closures with :meth:`Node.evaluate`'s semantics (pinned by tests/test_model_expr.py)."""
    if isinstance(n, Const):
        value = n.value
        return lambda env: value
    if isinstance(n, Name):
        key = n.id
        return lambda env: env[key] if key in env else n.evaluate(env)
    if isinstance(n, Unary):
        f = _compile(n.operand)
        if n.op == "not":
            return lambda env: not f(env)
        return (lambda env: -f(env)) if n.op == "-" else (lambda env: +f(env))
    if isinstance(n, Binary):
        return _compile_binary(n)
    if isinstance(n, Compare):
        return _compile_compare(n)
    if isinstance(n, BoolOp):
        fs = [_compile(v) for v in n.values]
        if n.op == "and":
            return lambda env: all(f(env) for f in fs)
        return lambda env: any(f(env) for f in fs)
    if isinstance(n, IfElse):
        c, a, b = _compile(n.cond), _compile(n.then), _compile(n.other)
        return lambda env: a(env) if c(env) else b(env)
    if isinstance(n, Call):
        fn, args, name, at = FUNCTIONS[n.func][0], [_compile(a) for a in n.args], n.func, n.at
        return lambda env: _call(name, fn, [a(env) for a in args], at)
    return n.evaluate  # pragma: no cover - every node kind is handled above


def _compile_binary(n: Binary) -> Callable[[Mapping[str, Value]], Value]:
    op, left, right, at, sym = (
        _ARITH_BY_SYMBOL[n.op],
        _compile(n.left),
        _compile(n.right),
        n.at,
        f"'{n.op}'",
    )

    def binary(env: Mapping[str, Value]) -> Value:
        a, b = left(env), right(env)
        try:
            out = op(a, b)
        except (ArithmeticError, ValueError) as e:
            raise _undefined(at, sym, e) from None
        if isinstance(out, float) and math.isfinite(out):
            return out
        return _real(out, at, sym)

    return binary


def _compile_compare(n: Compare) -> Callable[[Mapping[str, Value]], Value]:
    fs = [_compile(x) for x in n.operands]
    ops = [_CMP_BY_SYMBOL[o] for o in n.ops]
    if len(ops) == 1:
        cmp, a, b = ops[0], fs[0], fs[1]
        return lambda env: cmp(a(env), b(env))

    def chain(env: Mapping[str, Value]) -> Value:
        left = fs[0](env)
        for op, f in zip(ops, fs[1:], strict=True):
            right = f(env)
            if not op(left, right):
                return False
            left = right
        return True

    return chain


def _children(n: Node) -> list[Node]:
    out = [v for v in vars(n).values() if isinstance(v, Node)]
    return out + [
        x for v in vars(n).values() if isinstance(v, tuple) for x in v if isinstance(x, Node)
    ]


def _constant(n: Node) -> bool:
    """Whether ``n`` reads no name (its value is the same for every evaluation)."""
    return not isinstance(n, Name) and all(_constant(k) for k in _children(n))


def _describe(t: Type) -> str:
    return "boolean" if t == "bool" else "numeric"


def parse_expression(
    text: str,
    names: Mapping[str, Type] | None = None,
    *,
    expect: Type | None = None,
) -> Expression:
    """Parse and check an expression.

    Parameters
    ----------
    text : str
        The expression, e.g. ``"obstacle_distance < D_o"``.
    names : mapping of str to {'real', 'bool'}
        Names the expression may read and their types (variables, parameters, signals).
        The constants ``pi``, ``e``, ``true``, ``false`` are always available.
    expect : {'real', 'bool'}, optional
        Required type of the whole expression (``'bool'`` for guards and invariants,
        ``'real'`` for resets).

    Returns
    -------
    Expression

    Raises
    ------
    ExpressionError
        With every problem found and its offset in ``text``.

    Examples
    --------
    >>> parse_expression("x.__class__", {"x": "real"})
    Traceback (most recent call last):
    ...
    hshc.model.expr.ExpressionError: 2: attribute access '.__class__' is not allowed
    >>> parse_expression("speed < v_mx", {"speed": "real", "v_max": "real"})
    Traceback (most recent call last):
    ...
    hshc.model.expr.ExpressionError: 9: unknown name 'v_mx' (did you mean 'v_max'?)
    >>> parse_expression("x + 1", {"x": "real"}, expect="bool")
    Traceback (most recent call last):
    ...
    hshc.model.expr.ExpressionError: 1: expression must be a boolean, got a numeric expression
    """
    names = dict(names or {})
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError([(1, 0, "empty expression")])
    if len(text) > MAX_LENGTH:
        raise ExpressionError([(1, 0, f"expression longer than {MAX_LENGTH} characters")])
    source = text.replace("\r", " ").replace("\n", " ")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as e:
        if not e.offset:  # Python reports an early end of input at offset 0
            off, msg = len(source.rstrip()), "unexpected end of expression"
        else:
            off, msg = min(e.offset - 1, len(source)), e.msg
        raise ExpressionError([(1, off, f"syntax error in expression: {msg}")]) from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError([(1, 0, "expression is too deeply nested")]) from None
    tr = _Translator(source, names)
    try:
        root = tr.visit(tree.body)
    except RecursionError:
        raise ExpressionError([(1, 0, "expression is too deeply nested")]) from None
    if root is not None and expect is not None and root.type != expect:
        tr.expect(tree.body, root, expect, "expression")
    if tr.problems:
        raise ExpressionError(sorted(tr.problems))
    assert root is not None  # no problems means a tree was built
    return Expression(text, root, root.type, frozenset(tr.used))
