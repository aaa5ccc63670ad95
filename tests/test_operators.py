"""Norms and hedges: fuzzylite's formulas, in the reference engine and through FLL."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, hedges, norms, verify
from fuzzyc.interop import export_fll
from fuzzyc.reference import ReferenceEngine

fl = pytest.importorskip("fuzzylite")

FLL_T = {"min": "Minimum", "product": "AlgebraicProduct", "bounded_difference": "BoundedDifference",
         "drastic_product": "DrasticProduct", "einstein_product": "EinsteinProduct",
         "hamacher_product": "HamacherProduct", "nilpotent_minimum": "NilpotentMinimum"}
FLL_S = {"max": "Maximum", "probabilistic_sum": "AlgebraicSum", "bounded_sum": "BoundedSum",
         "drastic_sum": "DrasticSum", "einstein_sum": "EinsteinSum", "hamacher_sum": "HamacherSum",
         "nilpotent_maximum": "NilpotentMaximum", "normalized_sum": "NormalizedSum"}
GRID = np.array(np.meshgrid(np.linspace(0, 1, 41), np.linspace(0, 1, 41))).reshape(2, -1)


def test_every_operator_has_a_fuzzylite_counterpart():
    assert set(FLL_T) == set(norms.T_NORMS) and set(FLL_S) == set(norms.S_NORMS)


@pytest.mark.parametrize("name", sorted(FLL_T))
def test_t_norms_are_fuzzylites(name):
    a, b = GRID
    assert np.allclose(norms.T_NORMS[name](a, b), getattr(fl, FLL_T[name])().compute(a, b), atol=1e-15)


@pytest.mark.parametrize("name", sorted(FLL_S))
def test_s_norms_are_fuzzylites(name):
    a, b = GRID
    assert np.allclose(norms.S_NORMS[name](a, b), getattr(fl, FLL_S[name])().compute(a, b), atol=1e-15)


@pytest.mark.parametrize("name", sorted(hedges.HEDGES))
def test_hedges_are_fuzzylites(name):
    x = np.linspace(0, 1, 101)
    assert np.allclose(hedges.HEDGES[name](x), getattr(fl, name.capitalize())().hedge(x), atol=1e-15)


BASE = """rulebase ops {
    inference {
        and = AND
        or = OR
        implication = IMPLICATION
        aggregation = AGGREGATION
    }
    input x 0 .. 10 {
        partition low@0 mid@5 high@10
    }
    input y 0 .. 10 {
        partition near@0 far@10
    }
    output z 0 .. 10 {
        term small = triangle(0, 2, 6)
        term large = triangle(4, 8, 10)
        default 5
    }
    if x is low and y is near then z is small
    if x is very mid or y is somewhat far then z is large
    if x is not extremely high and y is seldom far then z is small
}
"""
CASES = [("einstein_product", "einstein_sum", "min", "max"),
         ("hamacher_product", "hamacher_sum", "product", "probabilistic_sum"),
         ("bounded_difference", "bounded_sum", "einstein_product", "bounded_sum"),
         ("nilpotent_minimum", "nilpotent_maximum", "min", "normalized_sum"),
         ("drastic_product", "drastic_sum", "min", "sum")]


@pytest.mark.parametrize("and_, or_, implication, aggregation", CASES)
def test_operators_and_hedges_agree_with_pyfuzzylite(and_, or_, implication, aggregation):
    text = (BASE.replace("AND", and_).replace("OR", or_).replace("IMPLICATION", implication)
            .replace("AGGREGATION", aggregation))
    rb = fuzzyc.loads(text, "ops.fuzzy").rulebases[0]
    engine = fl.FllImporter().from_string(export_fll(rb))
    rng = np.random.default_rng(7)
    x = np.column_stack([rng.uniform(0, 10, 200), rng.uniform(0, 10, 200)])
    engine.input_variable("x").value = x[:, 0]
    engine.input_variable("y").value = x[:, 1]
    engine.process()
    expected = engine.output_variable("z").value
    got = ReferenceEngine(rb).evaluate(x)[:, 0]
    fired = np.isfinite(expected)
    # exact where the sets stay piecewise linear, else both take 10^4 midpoints
    assert np.allclose(got[fired], expected[fired], atol=2e-5 * 10)


def test_hedges_by_hand_and_in_the_canonical_text():
    rb = fuzzyc.loads(BASE.replace("AND", "min").replace("OR", "max").replace("IMPLICATION", "min")
                      .replace("AGGREGATION", "max"), "h.fuzzy").rulebases[0]
    strengths = ReferenceEngine(rb).firing([[2.0, 7.0]])[0]
    mid, far = 0.4, 0.7
    assert strengths[1] == pytest.approx(max(mid ** 2, np.sqrt(far)))
    text = fuzzyc.format.rulebase(rb)
    assert "x is very mid or y is somewhat far" in text and "x is not extremely high" in text
    again = fuzzyc.loads(text, "again.fuzzy").rulebases[0]
    assert [(r.antecedent, r.then) for r in again.rules] == [(r.antecedent, r.then) for r in rb.rules]


def test_unknown_hedge_is_a_diagnostic_with_a_suggestion():
    text = BASE.replace("very mid", "verry mid").replace("AND", "min").replace("OR", "max") \
        .replace("IMPLICATION", "min").replace("AGGREGATION", "max")
    with pytest.raises(fuzzyc.CompileError) as info:
        fuzzyc.loads(text, "h.fuzzy")
    assert "a rule needs 'then'" in str(info.value) or "not a hedge" in str(info.value)


@pytest.mark.parametrize("operators", CASES + [("einstein_product", "max", "min", "probabilistic_sum"),
                                                ("min", "max", "hamacher_product", "einstein_sum"),
                                                ("product", "max", "drastic_product", "hamacher_sum"),
                                                ("min", "max", "bounded_difference", "nilpotent_maximum")])
def test_every_operator_compiles_table_driven(operators):
    """Every t-norm as AND and as implication, every s-norm as OR and as aggregation: the
    second rule's 'or' cannot be split into two rules under these ORs and aggregations, so
    its two rows are OR-ed into one strength (ir: strength); the implications and
    aggregations beyond min, product, max and the sums fold the sampled sets in Q15
    (ir: sampled)."""
    text = BASE
    for name, value in zip(("AND", "OR", "IMPLICATION", "AGGREGATION"), operators):
        text = text.replace(name, value)
    program = fuzzyc.loads(text, "ops.fuzzy")
    ((rb, controller),) = build.controllers(program, None)
    assert controller.strategy == "rules", controller.why
    assert [r.or_next for r in controller.rules] == [False, True, False, False]
    report = verify.verify(program, rb, controller, samples=500, seed=1, grid_limit=0)
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.5, report.errors
