"""Tsukamoto inference (`defuzzify = tsukamoto`): the inverse of every monotonic
shape, the checker's error for a term that is not monotonic, agreement with
pyfuzzylite through FLL import and export, and compilation."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import terms
from fuzzyc.interop import export_fll, import_fll
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified, pyfuzzylite_outputs

MONOTONIC = [("sigmoid", (0.5, -30)), ("s_shape", (0, 0.25)), ("z_shape", (0.3, 0.6)), ("concave", (0.5, 0.4)),
             ("concave", (0.24, 0.25)), ("arc", (0.2, 0.6)), ("arc", (0.9, 0.5)), ("ramp", (0.6, 0.4)),
             ("triangle", (0, 0, 0.5)), ("trapezoid", (0.2, 0.6, 1, 1)), ("discrete", (0, 0, 0.3, 0.5, 0.8, 1))]


@pytest.mark.parametrize("shape, params", MONOTONIC)
def test_the_inverse_gives_back_the_degree(shape, params):
    assert terms.is_monotonic(shape, params)
    y = np.linspace(0.01, 0.99, 99)
    x = terms.inverse(shape, params, y)
    assert np.abs(terms.membership(shape, params, x) - y).max() < 1e-12


@pytest.mark.parametrize("shape, params", [("triangle", (0, 0.5, 1)), ("gaussian", (0.5, 0.1)),
                                           ("discrete", (0, 0, 0.5, 1, 1, 0))])
def test_terms_that_rise_and_fall_are_not_monotonic(shape, params):
    assert not terms.is_monotonic(shape, params)


BASE = """rulebase t {
    input X -10 .. 10 {
        term small = bell(-10, 5, 3)
        term medium = bell(0, 5, 3)
        term large = bell(10, 5, 3)
    }
    output y 0 .. 1 {
        term a = s_shape(0, 0.25)
        term b = z_shape(0.3, 0.6)
        term c = ramp(0.7, 1)
        default 0.5
    }
    inference {
        defuzzify = tsukamoto
        aggregation = sum
    }
    if X is small then y is a
    if X is medium then y is b
    if X is large then y is c
}
"""


def test_tsukamoto_is_the_weighted_average_of_the_inverses():
    rb = fuzzyc.loads(BASE, "t.fuzzy").rulebase()
    x = np.linspace(-10, 10, 101)
    w = ReferenceEngine(rb).firing(x[:, None])
    y = rb.output("y")
    z = np.stack([terms.inverse(t.shape, t.params, w[:, k]) for k, t in enumerate(y.terms)], axis=1)
    expected = np.clip((w * z).sum(axis=1) / w.sum(axis=1), 0, 1)
    assert np.allclose(ReferenceEngine(rb).evaluate(x[:, None])[:, 0], expected, atol=1e-12)


def test_a_term_that_is_not_monotonic_is_an_error():
    with pytest.raises(fuzzyc.CompileError) as error:
        fuzzyc.loads(BASE.replace("ramp(0.7, 1)", "triangle(0.6, 0.8, 1)"), "t.fuzzy")
    assert "tsukamoto needs terms that only rise or only fall, but term 'c' of output 'y' does not" \
        in str(error.value)


FLL = """Engine: tsukamoto
InputVariable: X
  range: -10.000 10.000
  term: small Bell -10.000 5.000 3.000
  term: medium Bell 0.000 5.000 3.000
  term: large Bell 10.000 5.000 3.000
OutputVariable: Ramps
  range: 0.000 1.000
  lock-range: true
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  term: b Ramp 0.600 0.400
  term: a Ramp 0.000 0.250
  term: c Ramp 0.700 1.000
OutputVariable: Sigmoids
  range: 0.020 1.000
  lock-range: true
  aggregation: none
  defuzzifier: WeightedAverage Tsukamoto
  default: nan
  term: b Sigmoid 0.500 -30.000
  term: a Sigmoid 0.130 30.000
  term: c Sigmoid 0.830 30.000
OutputVariable: Concaves
  range: 0.000 1.000
  lock-range: true
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  term: b Concave 0.500 0.400
  term: a Concave 0.240 0.250
  term: c Arc 0.900 1.000
RuleBlock:
  activation: General
  rule: if X is small then Ramps is a and Sigmoids is a and Concaves is a
  rule: if X is medium then Ramps is b and Sigmoids is b and Concaves is b
  rule: if X is large then Ramps is c and Sigmoids is c and Concaves is c
"""


def test_fll_tsukamoto_imports_and_exports_as_pyfuzzylite_computes_it():
    rb = fuzzyc.loads(import_fll(FLL, "tsukamoto.fll"), "t.fuzzy").rulebase()
    assert all(rb.inference_for(v).defuzzify == "tsukamoto" for v in rb.outputs)
    assert [t.shape for t in rb.output("Ramps").terms] == ["ramp"] * 3  # not shoulders: the inverse is a ramp's
    x = np.linspace(-9.9, 10, 400)  # at -10 a sigmoid's inverse at degree ~0 makes fuzzylite's sum inf - inf
    expected = pyfuzzylite_outputs(FLL, x)  # lock-range: true, as fuzzyc clamps
    got = ReferenceEngine(rb).evaluate(x[:, None])
    assert np.abs(got - expected).max() < 1e-12
    exported = export_fll(rb)
    assert "defuzzifier: WeightedAverage Tsukamoto" in exported and "lock-range: true" in exported
    assert np.abs(pyfuzzylite_outputs(exported, x) - expected).max() < 1e-12


@pytest.mark.parametrize("term", ["b Triangle 0.2 0.5 0.8", "b Trapezoid 0 0 0.4 0.6", "b Rectangle 0.2 0.6"])
def test_fll_weighted_average_over_a_term_fuzzylite_does_not_invert_is_an_error(term):
    # fuzzylite inverts only Arc, Concave, Ramp, Sigmoid, SShape and ZShape; over anything else its
    # WeightedAverage evaluates the membership at the degree, which fuzzyc does not take on
    text = FLL.replace("term: b Ramp 0.600 0.400", f"term: {term}")
    with pytest.raises(fuzzyc.CompileError) as error:
        import_fll(text, "bad.fll")
    [d] = error.value.diagnostics
    assert f"FLL term 'b' of 'Ramps' is a {term.split()[1]}, which fuzzylite does not invert" in d.message
    line = text.splitlines().index(f"  term: {term}")
    assert (d.span.line, d.span.column) == (line + 1, len("  term: b ") + 1)


def test_terms_without_a_point_for_every_degree_are_an_error():
    for term in ("rectangle(0.2, 0.6)", "binary(0.5, 1)", "discrete(0, 0.5, 1, 0.5)"):
        with pytest.raises(fuzzyc.CompileError) as error:
            fuzzyc.loads(BASE.replace("ramp(0.7, 1)", term), "t.fuzzy")
        assert "term 'c' of output 'y' does not" in str(error.value)


SHOULDERS = BASE.replace("s_shape(0, 0.25)", "trapezoid(0, 0, 0.3, 0.6)").replace("ramp(0.7, 1)", "triangle(0.4, 1, 1)")


def test_shoulders_export_as_the_ramps_fuzzylite_inverts():
    rb = fuzzyc.loads(SHOULDERS, "t.fuzzy").rulebase()
    exported = export_fll(rb)
    assert "term: a Ramp 0.6 0.3" in exported and "term: c Ramp 0.4 1" in exported
    x = np.linspace(-10, 10, 201)
    assert np.abs(pyfuzzylite_outputs(exported, x)[:, 0] - ReferenceEngine(rb).evaluate(x[:, None])[:, 0]).max() < 1e-12
    with pytest.raises(fuzzyc.CompileError, match="fuzzylite does not invert"):
        export_fll(fuzzyc.loads(BASE.replace("ramp(0.7, 1)", "discrete(0.7, 0, 0.8, 0.5, 1, 1)"), "d.fuzzy"))


def test_a_ramp_inverts_linearly_beyond_degree_one_as_fuzzylite_does():
    # two rules concluding one term under sum aggregation: a level above 1
    text = BASE.replace("if X is large then y is c", "if X is large then y is c\n    if X is not small then y is c")
    rb = fuzzyc.loads(text, "t.fuzzy").rulebase()
    assert terms.inverse("ramp", (0.7, 1), 1.5) == pytest.approx(1.15)
    x = np.linspace(-10, 10, 201)
    assert np.abs(pyfuzzylite_outputs(export_fll(rb), x)[:, 0] - ReferenceEngine(rb).evaluate(x[:, None])[:, 0]).max() < 1e-12


def test_tsukamoto_compiles_to_a_verified_surface():
    controller, report = compiled_and_verified(BASE)
    assert controller.strategy == "surface"
    assert report.mismatch_count == 0 and max(e.max_percent for e in report.errors) < 0.5
