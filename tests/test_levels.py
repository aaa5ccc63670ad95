"""Thin firing: wide (Q30) strengths and the format of each output's levels (ir: levels).

Under product AND the strength of a rule over four inputs each at degree 0.05 is
6e-6, below one Q15 step: a controller that kept Q15 strengths would fire no rule
there and answer its default.  The wide strengths keep such products, a weighted
average or a product-implied set is normalised (scaled to a top near ONE, which
does not change its value), the exact centroid of sets clipped by min is normalised
too (each power of a level shifted back by the scale), a sampled set clipped by
min keeps its levels wide, and a centre of sums of clipped sets lifts each rule's wide
strength as it sums them.  Each
case is compiled, proven C == Python, and measured against the reference at the
thin points themselves.
"""

from __future__ import annotations

import pytest

import fuzzyc
from fuzzyc import build, verify

from conftest import compiled_and_verified, thin_corner_points

INPUTS = "".join(f"    input x{i} 0 .. 1 {{ partition lo@0 hi@1 }}\n" for i in range(4))
RULES = """    if x0 is lo and x1 is lo and x2 is lo and x3 is lo then y is a
    if x0 is hi and x1 is hi and x2 is hi and x3 is hi then y is b
    if x0 is hi and x1 is lo and x2 is hi and x3 is lo then y is c
"""
POINTS = """        term a = triangle(0, 2, 4)
        term b = trapezoid(3, 5, 6, 9)
        term c = triangle(6, 9, 10)
"""
CASES = {
    # (inference, output terms, the format its levels take)
    "weighted average": ("and = product aggregation = sum defuzzify = weighted_average",
                         "        term a = singleton(1)\n        term b = singleton(5)\n        term c = singleton(9)\n",
                         "normalised"),
    "product centroid": ("and = product implication = product defuzzify = centroid", POINTS, "normalised"),
    # (overlapping terms: between disjoint sets of equal area a bisector is any point of the gap)
    "product bisector": ("and = product implication = product defuzzify = bisector",
                         POINTS.replace("triangle(0, 2, 4)", "triangle(0, 3, 7)"), "normalised"),
    # (the exact centroid by inclusion-exclusion: its levels lifted, each power shifted back)
    "min-clipped centroid, nested": ("and = product implication = min defuzzify = centroid",
                                     POINTS + "        term d = triangle(2, 5, 8)\n", "normalised"),
    "min-clipped mean of maxima": ("and = product implication = min defuzzify = mean_of_maxima", POINTS,
                                   "normalised"),
    # (the exact bisector: its clipped levels lifted, the clip points taken at the true ones, as the maxima's)
    "min-clipped bisector, nested": ("and = product implication = min defuzzify = bisector",
                                     POINTS + "        term d = triangle(2, 5, 8)\n", "normalised"),
    # (a curved term: the set sampled, its min-clipped samples kept wide)
    "min-clipped bisector, curved": ("and = product implication = min defuzzify = bisector",
                                     POINTS.replace("triangle(6, 9, 10)", "gaussian(8, 1)"), "wide"),
    # (summed rule by rule: each rule's wide strength lifted by the output's running lift)
    "min-clipped centre of sums, nested": ("and = product implication = min aggregation = sum defuzzify = centroid",
                                           POINTS + "        term d = triangle(2, 5, 8)\n", "wide"),
}


def _text(inference: str, terms: str) -> str:
    return (f"rulebase thin {{\n    inference {{ {inference} }}\n{INPUTS}    output y 0 .. 10 {{\n{terms}"
            f"        default 5\n    }}\n{RULES}    if x0 is lo and x1 is hi and x2 is lo and x3 is hi then y is "
            f"{'d' if 'term d' in terms else 'b'}\n}}\n")


@pytest.mark.parametrize("case", CASES)
def test_thin_firing_keeps_its_ratios(case):
    inference, terms, levels = CASES[case]
    text = _text(inference, terms)
    controller, report = compiled_and_verified(text, samples=300)
    assert controller.strategy == "rules" and controller.outputs[0].levels == levels
    assert report.mismatch_count == 0, verify.render_report(report)  # C == Python, thin points included
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    raw = thin_corner_points(rb)  # each rule's strength about 1e-5 or less
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    [error] = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert error.max_percent < 0.2, error
    assert python.eval_raw(raw)[:, 0].std() > 0  # the answers are not the default everywhere


def test_clipped_centroids_are_lifted_only_under_a_product_and():
    """min implication clips by the level itself, so a normalised clipped centroid shifts
    each power of its lifted levels back; under a min AND the strengths are degrees,
    never thinner than one Q15 step, and the levels stay Q15 (the paper's tables)."""
    for and_, levels in (("product", "normalised"), ("min", "q15")):
        text = _text(f"and = {and_} implication = min defuzzify = centroid", POINTS)
        [(_, controller)] = build.controllers(fuzzyc.loads(text, "t.fuzzy"), None)
        assert controller.outputs[0].method == "centroid" and controller.outputs[0].levels == levels
