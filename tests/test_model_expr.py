"""The expression language: evaluation, whitelisting, types, and a differential test."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.model import ExpressionError, parse_expression
from hshc.model.expr import FUNCTIONS, BoolOp, Compare, Const, EvaluationError, Name

NAMES = {"x": "real", "y": "real", "D_o": "real", "ok": "bool", "obstacle_distance": "real"}


def messages(text: str, names=NAMES, expect=None) -> list[tuple[int, str]]:
    with pytest.raises(ExpressionError) as err:
        parse_expression(text, names, expect=expect)
    return [(off, msg) for _, off, msg in err.value.problems]


@pytest.mark.parametrize(
    "text, env, value",
    [
        ("1 + 2 * 3", {}, 7.0),
        ("2 ** 3 ** 2", {}, 512.0),
        ("-x + +y", {"x": 1, "y": 3}, 2.0),
        ("7 // 2 + 7 % 2", {}, 4.0),
        ("0 <= x < D_o", {"x": 1.0, "D_o": 1.5}, True),
        ("0 <= x < D_o", {"x": 1.5, "D_o": 1.5}, False),
        ("x == y != 0", {"x": 2, "y": 2}, True),
        ("not ok or x > 1", {"ok": True, "x": 0}, False),
        ("ok and x > 0 and y > 0", {"ok": True, "x": 1, "y": 1}, True),
        ("x if ok else y", {"ok": False, "x": 1, "y": 2}, 2.0),
        ("abs(-2) + min(3, 1, 2) + max(x, 4)", {"x": 0}, 7.0),
        ("sqrt(16) + hypot(3, 4) + norm(1, 2, 2)", {}, 12.0),
        ("clip(x, 0, 1)", {"x": 5}, 1.0),
        ("floor(2.7) + ceil(2.2)", {}, 5.0),
        ("atan2(1, 1) * 4", {}, math.pi),
        ("pi > 3 and e < 3 and true and not False", {}, True),
        ("obstacle_distance < D_o", {"obstacle_distance": 1.0, "D_o": 1.5}, True),
    ],
)
def test_evaluation(text, env, value):
    ex = parse_expression(text, NAMES)
    got = ex.evaluate(env)
    assert got == (pytest.approx(value) if isinstance(value, float) else value)
    assert type(ex.evaluate(env)) is type(value)


def test_tree_is_made_of_frozen_dataclasses():
    ex = parse_expression("0 <= x < D_o and ok", NAMES)
    assert isinstance(ex.root, BoolOp)
    cmp = ex.root.values[0]
    assert isinstance(cmp, Compare) and cmp.ops == ("<=", "<")
    assert cmp.operands == (Const(0.0, "real"), Name("x", "real"), Name("D_o", "real"))
    with pytest.raises(AttributeError):
        cmp.ops = ()  # type: ignore[misc]
    assert ex.names == {"x", "D_o", "ok"}


@pytest.mark.parametrize(
    "text, expected",
    [
        (
            "__import__('os')",
            [
                (
                    0,
                    "function '__import__' is not allowed (allowed: "
                    + ", ".join(sorted(FUNCTIONS))
                    + ")",
                )
            ],
        ),
        ("x.__class__", [(1, "attribute access '.__class__' is not allowed")]),
        ("x.real", [(1, "attribute access '.real' is not allowed")]),
        (
            "open('f')",
            [(0, "function 'open' is not allowed (allowed: " + ", ".join(sorted(FUNCTIONS)) + ")")],
        ),
        ("(lambda: 1)()", [(1, "lambdas are not allowed in expressions")]),
        ("x[0]", [(0, "subscripts are not allowed in expressions")]),
        ("'abc' == x", [(0, "strings are not allowed in expressions")]),
        ("[x, y]", [(0, "lists are not allowed in expressions")]),
        ("(y := 2)", [(1, "assignments ':=' are not allowed in expressions")]),
        ("x & 1", [(0, "bitwise operators are not allowed; use 'and', 'or', 'not'")]),
        ("~ok", [(0, "operator '~' is not allowed; use 'not'")]),
        ("x is None", [(0, "only < <= > >= == != comparisons are allowed")]),
        ("sqrt(x, y)", [(0, "sqrt() takes 1 argument, got 2")]),
        ("min()", [(0, "min() takes at least 1 argument, got 0")]),
        ("max(x=1)", [(6, "keyword arguments are not allowed in max()")]),
        ("__builtins__", [(0, "name '__builtins__' is not allowed")]),
        ("sqrt", [(0, "'sqrt' is a function; call it, e.g. 'sqrt(x)'")]),
        (
            "obstacle_distanc < D_o",
            [(0, "unknown name 'obstacle_distanc' (did you mean 'obstacle_distance'?)")],
        ),
        ("not x", [(4, "the operand of 'not' must be a boolean, got a numeric expression")]),
        ("ok + 1", [(0, "the left operand of '+' must be a number, got a boolean expression")]),
        ("ok < 1", [(0, "the left operand of '<' must be a number, got a boolean expression")]),
        ("ok == 1", [(6, "'==' compares a boolean with a numeric")]),
        ("x and ok", [(0, "an operand of 'and' must be a boolean, got a numeric expression")]),
        ("1 if ok else ok", [(13, "both branches of 'if ... else' must have the same type")]),
        ("x <", [(3, "syntax error in expression: unexpected end of expression")]),
        ("x y", [(2, "syntax error in expression: invalid syntax")]),
        ("", [(0, "empty expression")]),
        ("zz + qq", [(0, "unknown name 'zz'"), (5, "unknown name 'qq'")]),
    ],
)
def test_rejections(text, expected):
    assert messages(text) == expected


def test_expected_type():
    assert messages("x + 1", expect="bool") == [
        (0, "expression must be a boolean, got a numeric expression")
    ]
    assert messages("x > 1", expect="real") == [
        (0, "expression must be a number, got a boolean expression")
    ]


def test_offsets_count_characters_not_bytes():
    assert messages("'é' == 1") == [(0, "strings are not allowed in expressions")]
    assert messages("x + 1 < ωmega", {"x": "real"}) == [(8, "unknown name 'ωmega'")]


def test_no_code_runs_and_limits():
    with pytest.raises(ExpressionError, match="too deeply nested|syntax error"):
        parse_expression("(" * 300 + "1" + ")" * 300)
    with pytest.raises(ExpressionError, match="longer than 2000"):
        parse_expression("1+" * 1001 + "1")
    with pytest.raises(
        ExpressionError,
        match=r"^4: '\*\*': the result is too large, "
        "whatever the values",
    ):
        parse_expression("10 ** 10 ** 10")  # floats: overflow, found at parse time
    big = parse_expression("x ** 10 ** 10", NAMES)  # not a hang either at run time
    with pytest.raises(
        EvaluationError,
        match=r"^<expression>:1:3: '\*\*': the result is "
        r"too large \(with x=10\)",
    ):
        big.evaluate({"x": 10.0})


def test_missing_value_at_evaluation():
    with pytest.raises(ExpressionError, match="no value given for 'x'"):
        parse_expression("x + 1", NAMES).evaluate({})


# ----------------------------------------------------------------- differential test
@st.composite
def arithmetic(draw, depth=0):
    """Random arithmetic over x, y and small constants (texts Python can evaluate too)."""
    if depth > 3 or draw(st.booleans()):
        return draw(st.sampled_from(["x", "y", "1", "2.5", "0.5", "3"]))
    op = draw(st.sampled_from(["+", "-", "*", "unary-", "abs", "max", "min"]))
    a = draw(arithmetic(depth + 1))
    if op == "unary-":
        return f"(-{a})"
    if op == "abs":
        return f"abs({a})"
    b = draw(arithmetic(depth + 1))
    if op in ("max", "min"):
        return f"{op}({a}, {b})"
    return f"({a} {op} {b})"


@settings(max_examples=200, deadline=None)
@given(
    text=arithmetic(),
    x=st.floats(-10, 10),
    y=st.floats(-10, 10),
    cmp=st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
)
def test_agrees_with_python(text, x, y, cmp):
    env = {"x": x, "y": y}
    want = eval(text, {"abs": abs, "max": max, "min": min}, dict(env))  # trusted test text
    assert parse_expression(text, NAMES).evaluate(env) == pytest.approx(want, nan_ok=True)
    both = f"{text} {cmp} x"
    want_b = eval(both, {"abs": abs, "max": max, "min": min}, dict(env))
    assert parse_expression(both, NAMES).evaluate(env) is bool(want_b)


# ----------------------------------------------------------------------------- compiled
def _real_text(draw, depth):
    from hypothesis import strategies as st

    if depth <= 0:
        return draw(st.sampled_from(["x", "y", "0", "1.5", "-2", "pi"]))
    kind = draw(st.sampled_from(["leaf", "bin", "call", "neg", "if"]))
    if kind == "leaf":
        return _real_text(draw, 0)
    if kind == "bin":
        op = draw(st.sampled_from(["+", "-", "*", "/", "//", "%", "**"]))
        return f"({_real_text(draw, depth - 1)} {op} {_real_text(draw, depth - 1)})"
    if kind == "call":
        f = draw(st.sampled_from(["sqrt", "log", "exp", "abs", "norm", "max", "atan2", "clip"]))
        n = {"atan2": 2, "clip": 3, "norm": 2, "max": 2}.get(f, 1)
        return f"{f}({', '.join(_real_text(draw, depth - 1) for _ in range(n))})"
    if kind == "neg":
        return f"-{_real_text(draw, depth - 1)}"
    return (
        f"({_real_text(draw, depth - 1)} if {_bool_text(draw, depth - 1)} "
        f"else {_real_text(draw, depth - 1)})"
    )


def _bool_text(draw, depth):
    from hypothesis import strategies as st

    if depth <= 0:
        return draw(st.sampled_from(["b", "true", "x < y"]))
    kind = draw(st.sampled_from(["cmp", "chain", "and", "or", "not"]))
    if kind == "cmp":
        op = draw(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]))
        return f"({_real_text(draw, depth - 1)} {op} {_real_text(draw, depth - 1)})"
    if kind == "chain":
        return f"({_real_text(draw, 0)} <= {_real_text(draw, depth - 1)} < {_real_text(draw, 0)})"
    if kind == "not":
        return f"not {_bool_text(draw, depth - 1)}"
    return f"({_bool_text(draw, depth - 1)} {kind} {_bool_text(draw, depth - 1)})"


def test_compiled_closures_give_the_tree_s_values_and_errors():
    """Expression.evaluate runs closures compiled from the tree; they must agree with
    Node.evaluate on every value and every located error."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from hshc.model.expr import _compile, _Undefined

    @st.composite
    def case(draw):
        text = _bool_text(draw, 3) if draw(st.booleans()) else _real_text(draw, 3)
        env = {
            "x": draw(st.floats(-1e3, 1e3)),
            "y": draw(st.sampled_from([0.0, 1.0, -0.5, 1e300])),
            "b": draw(st.booleans()),
        }
        return text, env

    def outcome(fn, env):
        try:
            return ("value", fn(env))
        except _Undefined as e:
            return ("error", e.at, e.message)

    @settings(max_examples=400, deadline=None)
    @given(case())
    def check(c):
        text, env = c
        try:
            ex = parse_expression(text, {"x": "real", "y": "real", "b": "bool"})
        except ExpressionError:
            return  # constant operands with no value: found when parsing
        want = outcome(ex.root.evaluate, env)
        got = outcome(_compile(ex.root), env)
        if want[0] == "value" and isinstance(want[1], float) and want[1] != want[1]:
            assert got[0] == "value" and got[1] != got[1]
        else:
            assert got == want, text

    check()
