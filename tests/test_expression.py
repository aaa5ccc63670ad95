"""Function-term formulas: pyfuzzylite's meaning, round trips, and errors in words."""

from __future__ import annotations

import warnings

import fuzzylite as fl
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fuzzyc.expression import Apply, ExpressionError, Num, Var, parse

FACTORY = fl.FunctionFactory().objects
FUNCTIONS = {name: e.arity for name, e in FACTORY.items() if e.is_function()}
OPERATORS = {name: e.arity for name, e in FACTORY.items() if e.is_operator()}

# Formulas pyfuzzylite reads, covering its precedences; the first three are from FLL files.
FORMULAS = [
    "lt(x, 0.333) * (x - 0) / (0.333 - 0) + gt(x, 0.333) * (0.666 - x) / (0.666 - 0.333)"
    " + eq(x, 0.333)",
    "sin(inputX)/inputX",
    "fabs(outputFx-trueFx)",
    ".-2^2", "~2^2", "2^3^2", "2**3**2", "1-2-3", "8/2/2", "5%3", "x % 0.7 * y", "x - y - 1",
    "x / y * 2", "2 + 3 * 4 ^ 2", ".-x^2 + 1", "2 ^ .-x * 3", ".-x * y", "~x ^ 2", ".+x * 2",
    "!x * 2 + 1", "x and y or 0", "x or y and 0", "(x or y) and x", "!(x - y)",
    "max(min(x, y), sin(x) ^ 2)", "pow(fmod(x, 3), 2) - atan2(y, x)", "round(x * 2) / 2",
    "eq(round(x), x) * x", "log(0 * x) + x", "x / (y - y)", "1e3 * x + .5", "pi * x", "pi() + x",
    "sqrt(x) + log10(y)", "min(x, y) + max(y, x)", "~ ~x", ".- .-x", ".-~x",
]
# Formulas only fuzzyc reads (prefix - and +, 1e-3); pyfuzzylite reads their .text.
EXTENSIONS = ["-2^2", "2 * -x", "-x + +y", "x * 1e-5 - 1e+20", "-(x - y) ^ 2", "2 ^ -x ^ 2"]

GRID = [np.nan, -np.inf, -3.0, -1.0, -0.5, 0.0, 0.333, 0.5, 1.0, 2.5, 3.7, np.inf]


def points(names, n=300, seed=0):
    """Values for each name: draws from a grid (for ties, NaN and inf), then uniform ones."""
    rng = np.random.default_rng(seed)
    return {name: np.concatenate([rng.choice(GRID, n), rng.uniform(-4, 4, n)])
            for name in sorted(names)}


def size(values):
    return len(next(iter(values.values()), [0]))  # one point when there are no variables


def fuzzylite_values(text, values):
    """pyfuzzylite's Function, one point at a time (its min and max take scalars only)."""
    function = fl.Function.create("f", text)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return np.array([float(function.evaluate({k: v[i] for k, v in values.items()}))
                         for i in range(size(values))])


def ours(expression, values):
    return np.broadcast_to(expression.evaluate(values), (size(values),))


@pytest.mark.parametrize("text", FORMULAS)
def test_evaluates_as_fuzzylite(text):
    expression = parse(text)
    values = points(expression.variables)
    expected = fuzzylite_values(text, values)
    np.testing.assert_array_equal(ours(expression, values), expected)
    np.testing.assert_array_equal(fuzzylite_values(expression.text, values), expected)


@pytest.mark.parametrize("text", EXTENSIONS)
def test_extensions_export_to_what_fuzzylite_reads(text):
    expression = parse(text)
    values = points(expression.variables)
    np.testing.assert_array_equal(
        ours(expression, values), fuzzylite_values(expression.text, values)
    )


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_fuzzylite_function(name):
    arguments = ", ".join(["x", "y"][: FUNCTIONS[name]])
    text = f"{name}({arguments})"
    values = points(parse(text).variables)
    np.testing.assert_array_equal(ours(parse(text), values), fuzzylite_values(text, values))


@pytest.mark.parametrize("op", sorted(OPERATORS))
def test_every_fuzzylite_operator(op):
    text = f"x {op} y" if OPERATORS[op] == 2 else f"{op}x"
    values = points({"x", "y"})
    np.testing.assert_array_equal(ours(parse(text), values), fuzzylite_values(text, values))


@pytest.mark.parametrize("text, value", [
    ("-2^2", -4), (".-2^2", -4), ("~2^2", 4), ("2^3^2", 512), ("1-2-3", -4), ("8/2/2", 2),
    ("5%3", 2), ("-5%3", 1), ("1e-3", 0.001), ("2*-3", -6), ("1 or 0 and 0", 1),
    ("2+3*4^2", 50), ("2^-1", 0.5), ("max(1, 2) - min(1, 2)", 1), ("round(2.5)", 2),
])
def test_precedence_and_values(text, value):
    assert parse(text).evaluate({}) == value


def test_prefix_minus_is_fuzzylites_dot_minus_and_prints_as_tilde():
    assert parse("-x^2") == parse(".-x^2") == parse("~(x^2)") != parse("~x^2")
    assert parse("-x^2").text == "~(x ^ 2)"
    assert parse("+x") == parse(".+x") == Var("x")


def test_logical_results_are_numbers():
    # pyfuzzylite adds numpy booleans: True + True is True there, 2 here
    assert parse("ge(x, 0) + le(x, 1)").evaluate({"x": 0.5}) == 2


@pytest.mark.parametrize("text", FORMULAS + EXTENSIONS)
def test_round_trip(text):
    expression = parse(text)
    assert parse(expression.text) == expression
    assert parse(expression.text).text == expression.text


def test_canonical_text():
    assert parse("sin(inputX)/inputX").text == "sin(inputX) / inputX"
    assert parse("x*1e-5+1e+20*y**2").text == "x * 0.00001 + 1e20 * y ^ 2"
    assert parse("(x+y)*(x-(y-1))").text == "(x + y) * (x - (y - 1))"
    assert parse("pi()").text == "pi"
    assert parse("~x^2 * -y").text == "~x ^ 2 * ~y"


def test_variables():
    assert parse(FORMULAS[0]).variables == {"x"}
    assert parse(FORMULAS[1]).variables == {"inputX"}
    assert parse(FORMULAS[2]).variables == {"outputFx", "trueFx"}
    assert parse("pi * 2").variables == frozenset()


def test_evaluate_broadcasts_in_float64_without_warnings():
    expression = parse("x / y - log(y)")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = expression.evaluate({"x": np.arange(3.0)[:, None], "y": [0, 1, 2, 4]})
    assert result.shape == (3, 4) and result.dtype == np.float64
    assert np.isnan(result[0, 0]) and result[1, 0] == np.inf and result[2, 1] == 2
    assert parse("gt(x, 1)").evaluate({"x": 2}).dtype == np.float64


def test_missing_variable_is_a_key_error():
    with pytest.raises(KeyError, match="y"):
        parse("x + y").evaluate({"x": 1.0})


@pytest.mark.parametrize("text, column, words", [
    ("sin(x", 5, "expected an operator, ',' or ')'"),
    ("x +", 3, "expected a number, a name or '('"),
    ("2x", 1, "unexpected 'x': expected an operator or the end"),
    ("x orz", 2, "unexpected 'orz'"),
    (")", 0, "unexpected ')'"),
    ("x == 1", 2, "comparisons are functions: eq(a, b)"),
    ("x && y", 2, "write 'and'"),
    ("1 + ~-x", 5, "unexpected '-'"),
    ("", 0, "unexpected end of formula"),
])
def test_syntax_error_column_and_words(text, column, words):
    with pytest.raises(ExpressionError) as caught:
        parse(text)
    assert caught.value.column == column
    assert words in caught.value.message and "Token" not in caught.value.message


@pytest.mark.parametrize("text, column, words", [
    ("1 + sinn(x)", 4, "unknown function 'sinn'; did you mean 'sin'?"),
    ("Max(x, 1)", 0, "unknown function 'Max'; did you mean 'max'?"),
    ("x + sin(x, y)", 4, "sin() takes 1 argument, not 2"),
    ("atan2(x)", 0, "atan2() takes 2 arguments, not 1"),
    ("pi(1)", 0, "pi() takes 0 arguments, not 1"),
    ("2 * sqrt", 4, "'sqrt' is a function: write sqrt(...)"),
    ("x + nan", 4, "'nan' is a number to fuzzylite"),
])
def test_name_errors(text, column, words):
    with pytest.raises(ExpressionError) as caught:
        parse(text)
    assert caught.value.column == column and caught.value.message.startswith(words)


# -------------------------------------------- random trees: print, reread, ask fuzzylite

UNARY = sorted(name for name, arity in FUNCTIONS.items() if arity == 1)
BINARY = sorted(name for name, arity in FUNCTIONS.items() if arity == 2)

leaves = st.one_of(
    st.floats(0, 1e25, allow_nan=False).map(Num),
    st.sampled_from([0.333, 1e-7, 2.0, 3e20]).map(Num),
    st.sampled_from(["x", "y"]).map(Var),
    st.just(Apply("pi", ())),
)


def apply(op, *args):
    return Apply(op, args)


def extend(children):
    return st.one_of(
        st.builds(apply, st.sampled_from(["or", "and", "+", "-", "*", "/", "%", "^"]),
                  children, children),
        st.builds(apply, st.sampled_from(["~", "!"] + UNARY), children),
        st.builds(apply, st.sampled_from(BINARY), children, children),
    )


def fuzzylite_tree_value(node, values):
    """pyfuzzylite's reading of a formula, with its own functions but in float64
    (the one intended difference, see test_logical_results_are_numbers)."""
    if node.element:
        arguments = [fuzzylite_tree_value(n, values) for n in (node.left, node.right) if n]
        return np.float64(node.element.method(*arguments))
    return np.float64(values[node.variable] if node.variable else node.constant)


@settings(max_examples=300, deadline=None)
@given(st.recursive(leaves, extend, max_leaves=10),
       st.sampled_from(GRID) | st.floats(-4, 4), st.sampled_from(GRID) | st.floats(-4, 4))
def test_random_trees_round_trip_and_fuzzylite_reads_them_alike(tree, x, y):
    assert parse(tree.text) == tree
    values = {"x": x, "y": y}
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        expected = fuzzylite_tree_value(fl.Function.parse(tree.text), values)
    np.testing.assert_array_equal(tree.evaluate(values), expected)
