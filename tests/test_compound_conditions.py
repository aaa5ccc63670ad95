"""Compound conditions take the rules strategy under every AND and OR: `not` of a compound
condition, and an `or` inside an `and`.

Where the OR is the AND's dual (norms.DUALS), `not` is pushed onto the literals (De Morgan,
exact with NOT = 1 - x), and the condition flattens into rows as before (ir: strength).  A
condition that still does not flatten (an `or` inside an `and` under an OR other than max, a
`not` of a compound under a pair that is not dual) is evaluated as its expression tree at run
time (ir: strength, condition), in the integers of the AND fold and the OR of alternatives.
Each base: the rules strategy, C = Python bit for bit, within 0.5% of the reference engine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzyc
from fuzzyc import CompileError, build, norms, verify
from fuzzyc.interop import export_fll, import_fcl_with_warnings, import_fll
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified

DEMORGAN = Path(__file__).parent / "data" / "jfuzzylogic" / "demorgan.fcl"


@pytest.mark.parametrize("and_, or_", sorted(norms.DUALS.items()))
def test_each_dual_pair_satisfies_de_morgan(and_, or_):
    """S(a, b) = 1 - T(1 - a, 1 - b) on a grid with 0 and 1 and the nilpotent and
    drastic norms' thresholds (a + b = 1, a degree of 1)."""
    values = np.array([0.0, 0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 0.9, 1.0])
    a, b = (grid.ravel() for grid in np.meshgrid(values, values))
    complement = 1.0 - norms.T_NORMS[and_](1.0 - a, 1.0 - b)
    assert np.allclose(norms.S_NORMS[or_](a, b), complement, atol=1e-12)


def test_normalized_sum_is_nobodys_dual():
    assert "normalized_sum" not in norms.DUALS.values()
    assert set(norms.DUALS) <= set(norms.T_NORMS) and set(norms.DUALS.values()) <= set(norms.S_NORMS)


def demorgan(and_line: str) -> str:
    """demorgan.fcl (jFuzzyLogic's testDeMorgan rules) with the given AND, as .fuzzy text."""
    text = DEMORGAN.read_text(encoding="utf-8").replace("AND : PROD", f"AND : {and_line}")
    fuzzy, _ = import_fcl_with_warnings(text, str(DEMORGAN), None)
    return fuzzy


# jFuzzyLogic's AND keywords and the OR it implies with each (HAMACHER: EINSTEIN, not its dual)
DEMORGAN_ANDS = {"MIN": "max", "PROD": "probabilistic_sum", "BDIF": "bounded_sum", "DMIN": "drastic_sum",
                 "NIPMIN": "nilpotent_maximum", "HAMACHER": "einstein_sum"}


@pytest.mark.parametrize("and_line", sorted(DEMORGAN_ANDS))
def test_jfuzzylogic_demorgan_rules_take_the_rules_strategy(and_line):
    """Within 0.5% of the reference; C = Python where some condition is a program (the
    rows that the others flatten into are the OR alternatives' own, tested there)."""
    program = fuzzyc.loads(demorgan(and_line), "t.fuzzy")
    ((rb, controller),) = build.controllers(program, None)
    assert controller.or_op == DEMORGAN_ANDS[and_line]
    assert controller.strategy == "rules", controller.why
    assert verify.measure(rb, controller, samples=300)[1][0].max_percent < 0.5
    if any(r.condition for r in controller.rules):
        report = verify.verify(program, rb, controller, samples=300, grid_limit=0)
        assert report.mismatch_count == 0, report.mismatches


def test_the_nilpotent_pair_is_evaluated_as_written_where_its_degrees_sum_to_one():
    """The nilpotent pair is dual, but not its integer folds (a strict AND, an OR that takes
    a sum within four Q15 steps of 1 as 1): on the line x2 = x1 + 0.2, where the degrees of
    demorgan.fcl's terms sum to one, `not (x1 is value or x2 is value2)` flattened into the
    AND of the complements fired 0.5 (4.2% of the range off); evaluated as written, the
    compiled output stays within 0.5% there."""
    program = fuzzyc.loads(demorgan("NIPMIN"), "t.fuzzy")
    ((rb, controller),) = build.controllers(program, None)
    assert [bool(r.condition) for r in controller.rules if not r.or_next] == [True, False, True, False]
    module = verify.load_python_module(fuzzyc.backends.python.render(controller)["demorgan.py"], "demorgan")
    x1 = np.arange(0, 701)
    raw = np.stack([x1, x1 + 200], axis=1)  # (raw steps of 0.001)
    assert verify.accuracy(rb, raw, module.eval_raw(raw))[0].max_percent < 0.5


BASE = """rulebase cc {
    inference { and = AND  or = OR  implication = min  aggregation = max  defuzzify = centroid }
    input a 0 .. 10 { term lo = triangle(0, 0, 6)  term mid = triangle(2, 5, 8)  term hi = trapezoid(4, 8, 10, 10) }
    input b 0 .. 10 { partition lo@0 mid@5 hi@10 }
    input c 0 .. 10 { term lo = gaussian(0, 3)  term hi = gaussian(10, 3) }
    output y 0 .. 10 { term lo = triangle(0, 2, 5)  term mid = triangle(2, 5, 8)  term hi = triangle(5, 8, 10)
                        default 5 }
    if a is mid and (b is lo or c is hi) then y is mid
    if not (a is lo and b is hi) then y is lo weight 0.6
    if not (a is hi or (b is mid and not c is lo)) then y is hi weight 0.8
    if a is hi and b is hi then y is mid
    if a is lo and (b is mid or not (c is hi and b is lo)) then y is very hi weight 0.5
    if a is mid and a is not hi and c is lo then y is lo weight 0.4
}
"""
LINES = {"or in and": 8, "not and": 9, "not or": 10, "plain": 11, "nested": 12, "twice": 13}

# (and, or): dual pairs and others, Q15 and wide ANDs, every OR
PAIRS = [("min", "max"), ("product", "probabilistic_sum"), ("product", "max"), ("min", "bounded_sum"),
         ("hamacher_product", "einstein_sum"), ("einstein_product", "hamacher_sum"),
         ("bounded_difference", "nilpotent_maximum"), ("drastic_product", "normalized_sum"),
         ("nilpotent_minimum", "drastic_sum")]


def compound(and_: str, or_: str) -> str:
    return BASE.replace("AND", and_).replace("OR", or_)


def _expressions(controller) -> set[int]:
    """The source lines of the rules evaluated as expressions (ir: strength, condition)."""
    return {r.line for r in controller.rules if r.condition}


@pytest.mark.parametrize("and_, or_", PAIRS)
def test_compound_conditions_take_the_rules_strategy_within_half_a_percent(and_, or_):
    controller, report = compiled_and_verified(compound(and_, or_), samples=400)
    assert controller.strategy == "rules", controller.why
    # what flattens into rows: a NOT of a compound under a dual pair; an OR inside an AND
    # under max (also where De Morgan makes one: 'not or', 'nested'); one input tested twice
    # under min (a combined term)
    dual, max_or = norms.DUALS[and_] == or_, or_ == "max"
    flat = {"plain"}.union(*(kinds for kinds, applies in (
        ({"not and"}, dual), ({"not or", "nested"}, dual and max_or), ({"or in and"}, max_or),
        ({"twice"}, and_ == "min")) if applies))
    assert _expressions(controller) == {line for kind, line in LINES.items() if kind not in flat}
    assert report.mismatch_count == 0, report.mismatches
    assert report.errors[0].max_percent < 0.5, report.errors


def test_the_operators_of_a_condition_matter():
    """The same base measured against the reference of another OR is far off: the conditions
    above weigh in the output (else the comparison would prove nothing about them)."""
    program = fuzzyc.loads(compound("min", "bounded_sum"), "t.fuzzy")
    ((_, controller),) = build.controllers(program, None)
    other = fuzzyc.loads(compound("min", "max"), "t.fuzzy")
    ((rb, _),) = build.controllers(other, None)
    assert verify.measure(rb, controller, samples=300)[1][0].max_percent > 5


GAPS = """rulebase gaps {
    inference { and = product  or = max  implication = min  aggregation = max  defuzzify = centroid }
    input x 0 .. 10 { term near = triangle(0, 2, 4) }
    input z 0 .. 10 { term far = triangle(6, 8, 10) }
    output y 0 .. 10 { term lo = triangle(0, 2, 4)  term hi = triangle(6, 8, 10)  default 5 }
    if not (x is near and z is far) then y is hi
    if x is near then y is lo
    if (x is any or z is far) and not (z is far and x is any) then y is lo weight 0.25
}
"""


def test_a_negated_compound_fires_where_none_of_its_terms_is_active():
    """`not (x is near and z is far)` under product and max (not dual) is 1 where neither
    term of x is active: its rule is a candidate everywhere (in every idle mask), so at
    x = 9, z = 8 the output is hi's centroid, 8, not the default.  The constants (`is any`)
    fold away: the third rule is `z is not far`, a row (0 there)."""
    program = fuzzyc.loads(GAPS, "gaps.fuzzy")
    ((rb, controller),) = build.controllers(program, None)
    assert controller.strategy == "rules", controller.why
    assert [bool(r.condition) for r in controller.rules] == [True, False, False]
    module = verify.load_python_module(fuzzyc.backends.python.render(controller)["gaps.py"], "gaps")
    raw = [round(value / i["step"]) for value, i in zip((9.0, 8.0), module.INPUTS)]
    step = module.OUTPUTS[0]["step"]
    assert abs(module._eval_one(raw)[0] * step - 8.0) < 0.01
    controller, report = compiled_and_verified(GAPS, samples=300)
    assert report.mismatch_count == 0, report.mismatches
    assert report.errors[0].max_percent < 0.5, report.errors


@pytest.mark.parametrize("and_, or_", [("bounded_difference", "bounded_sum"), ("hamacher_product", "hamacher_sum")])
def test_fll_export_pushes_not_onto_terms_under_every_dual_pair(and_, or_):
    """FLL has 'not' only on terms: the exporter rewrites a NOT of a compound by De Morgan,
    exact under every dual pair (the same outputs after the round trip), and refuses
    the others."""
    program = fuzzyc.loads(compound(and_, or_), "t.fuzzy")
    again = fuzzyc.loads(import_fll(export_fll(program), "again.fll"))
    x = np.random.default_rng(5).uniform(0, 10, (300, 3))
    first, second = (ReferenceEngine(p.rulebases[0]).evaluate(x) for p in (program, again))
    assert np.allclose(first, second, rtol=0, atol=1e-9)
    with pytest.raises(CompileError, match="dual pair"):
        export_fll(fuzzyc.loads(compound(and_, "max"), "t.fuzzy"))
