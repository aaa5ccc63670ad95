"""Formula terms: function("...") membership functions and formula("...")
Takagi-Sugeno points (fuzzylite's Function), in the checker, the reference
engine, FLL import/export (against pyfuzzylite) and compilation."""

from __future__ import annotations

import re

import numpy as np
import pytest

import fuzzyc
from fuzzyc import expression
from fuzzyc.interop import export_fll, import_fll
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified, pyfuzzylite_outputs

APPROX = """rulebase approx {
    input a 0 .. 10 {
        partition n1@1 n2@5 n3@9
        term bump = function("max(0, 1 - ((x - 5) / 2) ^ 2)")
    }
    output f -1 .. 1 {
        term c1 = singleton(0.8)
        term c2 = singleton(-0.2)
        term c3 = singleton(0.1)
        defuzzify = weighted_average
        default 0
    }
    output truth -1 .. 1 {
        term t = formula("sin(a) / a")
        defuzzify = weighted_average
        default 0
    }
    output diff -1 .. 1 {
        term d = formula("fabs(f - truth)")
        defuzzify = weighted_average
        default 0
    }
    output s 0 .. 1 {
        term lo = function("lt(x, 0.5) * (1 - 2 * x)")
        term hi = function("ge(x, 0.5) * (2 * x - 1)")
        default 0.5
    }
    if a is n1 then f is c1
    if a is n2 then f is c2
    if a is n3 then f is c3
    if a is any then truth is t, diff is d
    if a is bump then s is hi
    if a is not bump then s is lo
}
"""


def approx():
    return fuzzyc.loads(APPROX, "approx.fuzzy").rulebase()


def test_function_terms_are_membership_functions_of_x():
    rb = approx()
    bump = rb.input("a").term("bump")
    x = np.linspace(0, 10, 101)
    assert np.allclose(bump.membership(x), np.maximum(0, 1 - ((x - 5) / 2) ** 2))
    assert bump.peak == 5.0  # the highest degree on the universe: the prototype point verify uses
    firing = ReferenceEngine(rb).firing(x[:, None])
    assert np.allclose(firing[:, 4], bump.membership(x)) and np.allclose(firing[:, 5], 1 - bump.membership(x))


def test_formula_terms_read_inputs_and_earlier_outputs():
    engine = ReferenceEngine(approx())
    x = np.linspace(0.5, 10, 40)
    out = engine.evaluate(x[:, None])
    assert np.allclose(out[:, 1], np.sin(x) / x)  # one point, weight 1: the formula's value
    assert np.allclose(out[:, 2], np.abs(out[:, 0] - out[:, 1]))  # reads f and truth as computed
    # at a = 0, sin(0)/0 is NaN: no value, so the output's fallback (and diff reads that)
    at_zero = engine.evaluate([[0.0]])[0]
    assert at_zero[1] == 0.0 and at_zero[2] == pytest.approx(abs(at_zero[0]))


def test_format_round_trips_formulas():
    rb = approx()
    text = fuzzyc.format.rulebase(rb)
    assert 'term d = formula("fabs(f - truth)")' in text
    again = fuzzyc.loads(text, "again.fuzzy").rulebase()
    assert fuzzyc.format.rulebase(again) == text
    assert [t.formula for v in again.variables for t in v.terms] == [t.formula for v in rb.variables for t in v.terms]


@pytest.mark.parametrize("term, message, at", [
    ('term t = formula("sin(a) / (a")', "term 't': ", '(a")'),
    ('term t = formula("sinn(a)")', "unknown function 'sinn'", 'sinn(a)'),
    ('term t = formula("x * a")', "the formula reads 'x'; a formula term reads the inputs", '"x * a"'),
    ('term t = formula("diff * 2")', "the formula reads 'diff'; a formula term reads the inputs and the outputs "
                                     "declared before its own", '"diff * 2"'),
    ('term t = triangle("a", 1, 2)', "triangle takes numbers; a formula in quotes is for", '"a", 1'),
    ('term t = formula(1)', "formula takes one formula in quotes", 'formula(1)'),
])
def test_formula_errors_point_into_the_formula(term, message, at):
    text = APPROX.replace('term t = formula("sin(a) / a")', term)
    with pytest.raises(fuzzyc.CompileError) as error:
        fuzzyc.loads(text, "bad.fuzzy")
    [d] = [d for d in error.value.diagnostics if d.severity == "error"]
    assert message in d.message
    line = next(i for i, s in enumerate(text.splitlines(), 1) if at in s)
    column = text.splitlines()[line - 1].index(at) + 1
    assert (d.span.line, d.span.column) >= (line, column) and d.span.line == line


def test_a_function_beyond_zero_one_is_an_error():
    text = APPROX.replace('function("lt(x, 0.5) * (1 - 2 * x)")', 'function("1 - 2 * x")')
    with pytest.raises(fuzzyc.CompileError) as error:
        fuzzyc.loads(text, "bad.fuzzy")
    assert "the formula gives -1 .. 1 on the universe 0 .. 1; a membership degree lies in 0 .. 1" in str(error.value)


def test_formulas_compile_to_a_verified_surface():
    controller, report = compiled_and_verified(APPROX)
    assert controller.strategy == "surface"
    assert report.mismatch_count == 0 and max(e.max_percent for e in report.errors) < 0.1


def test_affine_formulas_are_read_as_constants_and_coefficients():
    def form(text):
        return expression.affine(expression.parse(text))

    assert form("(WTV * 0.6) + 1.2 + (OW * 0.6)") == (1.2, {"WTV": 0.6, "OW": 0.6})
    assert form("-x / 4 + 2 * (y - 1)") == (-2.0, {"x": -0.25, "y": 2.0})
    assert form("3 * pi") == (3 * np.pi, {})
    assert form("x - x") == (0.0, {"x": 0.0})
    for curved in ("x * y", "sin(x)", "x / y", "x ^ 2", "1 / x", "max(x, 1)", "x % 2", "x / 0"):
        assert form(curved) is None, curved


TAKAGI_SUGENO = """rulebase trust {
    input ac 0 .. 5 {
        term low = triangle(0, 0, 3)
        term high = triangle(2, 5, 5)
    }
    input ow 0 .. 5 {
        term low = triangle(0, 0, 5)
        term high = triangle(0, 5, 5)
    }
    output t 0 .. 10 {
        term slow = formula("ac * 0.1 + 0.5")
        term fast = formula("(ac + ow) / 2 + 4.5")
        term steady = formula("3")
        defuzzify = weighted_average
        default 0
    }
    if ac is low and ow is low then t is slow
    if ac is high or ow is high then t is fast
    if ac is low and ow is high then t is steady
}
"""


def test_affine_formulas_compile_as_linear_terms_on_the_rules_strategy():
    """A Takagi-Sugeno output whose formulas are affine in the inputs is a linear
    output: the rules strategy, not a control surface, and as exact."""
    controller, report = compiled_and_verified(TAKAGI_SUGENO)
    assert controller.strategy == "rules"
    [output] = controller.outputs
    assert output.method == "singletons" and len(output.linear) == 3
    assert report.mismatch_count == 0 and max(e.max_percent for e in report.errors) < 0.1
    written = (TAKAGI_SUGENO.replace('formula("ac * 0.1 + 0.5")', "linear(ac = 0.1, 0.5)")
               .replace('formula("(ac + ow) / 2 + 4.5")', "linear(ac = 0.5, ow = 0.5, 4.5)")
               .replace('formula("3")', "linear(ac = 0, 3)"))
    [linear] = compiled_and_verified(written)[0].outputs
    assert output.linear == linear.linear and output.positions == linear.positions
    curved = TAKAGI_SUGENO.replace('"(ac + ow) / 2 + 4.5"', '"ac * ow / 5 + 4.5"')
    assert compiled_and_verified(curved)[0].strategy == "surface"
    beyond = TAKAGI_SUGENO.replace('"(ac + ow) / 2 + 4.5"', '"(ac + ow) + 4.5"')  # up to 14.5 on 0 .. 10
    assert compiled_and_verified(beyond)[0].strategy == "surface"


FLL = """Engine: approx
InputVariable: a
  range: 0.000 10.000
  term: n1 Triangle 0 1 5
  term: n2 Triangle 1 5 9
  term: n3 Triangle 5 9 10
  term: bump Function max(0, 1 - ((x - 5) / 2) ^ 2)
OutputVariable: f
  range: -1.000 1.000
  defuzzifier: WeightedAverage
  default: 0
  term: c1 Constant 0.8
  term: c2 Linear 0.01 -0.3
OutputVariable: g
  range: -1.000 1.000
  defuzzifier: WeightedAverage
  default: 0
  term: t Function cos(a) * f
OutputVariable: s
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 300
  default: 0.5
  term: lo Function lt(x, 0.5) * (1 - 2 * x)
  term: hi Function ge(x, 0.5) * (2 * x - 1)
RuleBlock:
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if a is n1 or a is n3 then f is c1
  rule: if a is n2 then f is c2
  rule: if a is any then g is t
  rule: if a is bump then s is hi
  rule: if a is not bump then s is lo
"""


def test_fll_functions_import_and_export_as_pyfuzzylite_computes_them():
    rb = fuzzyc.loads(import_fll(FLL, "approx.fll"), "approx.fuzzy").rulebase()
    assert rb.input("a").term("bump").shape == "function" and rb.output("g").term("t").shape == "formula"
    assert rb.output("s").term("lo").shape == "function"
    x = np.linspace(0, 10, 401)
    expected = pyfuzzylite_outputs(FLL, x, one_row_at_a_time=True)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - expected).max() < 1e-12
    exported = export_fll(rb)
    assert "term: t Function cos(a) * f" in exported
    assert np.abs(pyfuzzylite_outputs(exported, x, one_row_at_a_time=True) - expected).max() < 1e-12


def test_fll_formula_syntax_error_points_into_the_line():
    bad = FLL.replace("cos(a) * f", "cos(a) * * f")
    with pytest.raises(fuzzyc.CompileError) as error:
        import_fll(bad, "bad.fll")
    [d] = error.value.diagnostics
    line = bad.splitlines().index("  term: t Function cos(a) * * f") + 1
    assert d.span.line == line and d.span.column == len("  term: t Function cos(a) * ") + 1, d
    assert d.message.startswith("FLL term 't':")


def test_import_renames_variables_inside_formulas():
    text = re.sub(r"\ba\b(?= is|\))", "weight", FLL.replace("InputVariable: a", "InputVariable: weight"))
    rb = fuzzyc.loads(import_fll(text, "renamed.fll"), "r.fuzzy").rulebase()
    assert rb.output("g").term("t").formula == "cos(weight_) * f"
    x = np.linspace(0, 10, 41)
    expected = pyfuzzylite_outputs(text, x, one_row_at_a_time=True)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - expected).max() < 1e-12


def test_too_large_numbers_and_too_deep_formulas_are_errors():
    for formula, message in (("min(1, a * 1e400)", "the number 1e400 is too large"),
                             (" + ".join(["a"] * 300), "nests deeper than")):
        with pytest.raises(fuzzyc.CompileError, match=message):
            fuzzyc.loads(APPROX.replace("sin(a) / a", formula), "bad.fuzzy")
