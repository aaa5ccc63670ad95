"""Sum aggregation of product- or min-implied sets compiles to the exact centre of sums.

The aggregated set is the sum over terms of level times degree, so its centroid is
the weighted average of the terms' centroids weighted by level times area: no
sampling, a few bytes a term.  Terms here overlap three deep, one is a rectangle
(vertical edges) and two have equal areas."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir, m68k, verify

from conftest import compiled_and_verified
from random_bases import random_base

SOURCE = """rulebase cs {
    inference { and = product implication = product aggregation = sum defuzzify = centroid }
    input x 0 .. 1 { partition lo@0 mid@0.5 hi@1 }
    input z 0 .. 1 { partition lo@0 hi@1 }
    output y 0 .. 10 {
        term a = triangle(0, 1, 4)
        term b = trapezoid(2, 4, 6, 8)
        term c = triangle(5, 9, 10)
        term d = rectangle(3, 7)
        default 5
    }
    if x is lo then y is a
    if x is mid and z is lo then y is b
    if x is mid and z is hi then y is d
    if x is hi then y is c
    if z is hi then y is c
    if x is lo and z is lo then y is b
}
"""


def test_centre_of_sums_is_exact_and_table_driven():
    controller, report = compiled_and_verified(SOURCE, samples=2000)
    [output] = controller.outputs
    assert output.method == "singletons" and "centre of sums" in output.why
    # areas 2, 4, 2.5, 4 relative to the largest; centroids 5/3, 5, 8, 5 in Q14 of 0 .. 10
    assert output.term_weights == (ir.ONE // 2, ir.ONE, round(2.5 / 4 * ir.ONE), ir.ONE)
    assert output.positions == (round(5 / 30 * 16384), 8192, round(0.8 * 16384), 8192)
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.1, report.errors  # within one output step (0.1% of range)


def test_centre_of_sums_of_clipped_sets_is_exact_rule_by_rule():
    """min implication: the set is the sum over the firing rules of min(strength, term), so
    each rule adds its clipped term's area and moment polynomial (ir: centroid, summed);
    two rules conclude b and two c, so the sum differs from clipping the summed level."""
    text = SOURCE.replace("implication = product", "implication = min")
    controller, report = compiled_and_verified(text, samples=2000)
    [output] = controller.outputs
    assert output.method == "centroid" and output.sample_aggregation == "sum" and output.samples == 0
    assert output.rule_shift == 3  # six rules conclude y: each rule's share shifted by 3 bits
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.1, report.errors


THIN = """rulebase thin {
    inference { and = product  implication = min  aggregation = sum  defuzzify = centroid }
    input a 0 .. 100 { term lo = triangle(0, 0, 100)  term hi = triangle(0, 100, 100) }
    input b 0 .. 100 { term lo = triangle(0, 0, 100)  term hi = triangle(0, 100, 100) }
    input c 0 .. 100 { term lo = triangle(0, 0, 100)  term hi = triangle(0, 100, 100) }
    output y 0 .. 10 {
        term left = triangle(0, 2, 4)
        term right = triangle(6, 8, 10)
        default 5
    }
    if a is lo and b is lo and c is lo then y is left
    if a is lo and b is lo then y is right
}
"""


def test_a_thin_centre_of_sums_under_a_product_and_keeps_its_ratio():
    """At a = b = 99, c = 50 the two rules fire at 5e-5 and 1e-4, 1.6 and 3.3 Q15 steps:
    rounded to 2 and 3 steps they would give 5.6 for the exact 6.0.  Each rule's wide
    strength is lifted by the output's running lift instead (ir: centroid, summed), so
    the ratio keeps 15 bits; the one-row path (the scalar Python) sums as the batch does."""
    controller, report = compiled_and_verified(THIN, samples=2000)
    [output] = controller.outputs
    assert output.method == "centroid" and output.sample_aggregation == "sum" and output.levels == "wide"
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.5, report.errors
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    assert python.evaluate(a=99, b=99, c=50) == {"y": 6.0}
    raw = np.array([[990, 990, 500], [1000, 0, 0], [0, 0, 0], [3, 999, 1000], [999, 999, 999], [500, 1, 777]])
    assert [python.eval_raw(row).tolist() for row in raw] == python.eval_raw(raw).tolist()


SLIVERS = """rulebase slivers {
    inference { and = min  implication = bounded_difference  aggregation = sum  defuzzify = centroid }
    input x 0 .. 100 { term A = triangle(0, 60, 100)  term B = triangle(50, 100, 100) }
    input z 0 .. 100 { term C = triangle(0, 0, 80)  term D = triangle(30, 100, 100) }
    output y 0 .. 100 {
        term L = triangle(0, 3, 10)
        term M = triangle(40, 47, 52)
        term H = trapezoid(91, 94, 98, 100)
        default 50
    }
    if x is A then y is L
    if z is D then y is H
    if x is B and z is C then y is M
}
"""


def test_a_centre_of_sums_of_bounded_differences_keeps_its_thin_slivers():
    """Bounded difference implication: a rule at h implies max(0, h + T - 1), the trapezoid
    on [b, c] of height h with feet h (b - a) and h (d - c) wide, area (c - b) h + ((b - a) +
    (d - c)) h^2 / 2.  Sampled (512 midpoints, 0.195 apart), a rule at 0.002 on L implies a
    sliver 0.014 wide that no sample sees: 47% of the range off.  Summed exactly
    (ir: centroid, summed), lifted, each power of h after its multiply (a triangle's area is
    h^2 alone: rounded first, 0.002 kept 3 bits)."""
    controller, report = compiled_and_verified(SLIVERS, samples=2000)
    [output] = controller.outputs
    assert (output.method, output.implication, output.levels) == ("centroid", "bounded_difference", "wide")
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.5, report.errors
    python = verify.load_python_module(build.render(controller, "python")["slivers.py"], "slivers")
    assert abs(python.evaluate(x=0.12, z=0)["y"] - 3.0) <= 0.1  # L alone at 0.002: its apex
    # x = 80, z = 30.7: L at 0.5, M at 0.6, H at 0.01 (a sliver 0.07 wide), against the set on a fine grid
    ys = np.linspace(0, 100, 1_000_001)
    summed = sum(np.maximum(0.0, h + np.interp(ys, xs, ms) - 1.0) for h, xs, ms in (
        (0.5, [0, 3, 10], [0, 1, 0]), (0.6, [0, 40, 47, 52, 100], [0, 0, 1, 0, 0]),
        (0.01, [0, 91, 94, 98, 100], [0, 0, 1, 1, 0])))
    assert abs(python.evaluate(x=80, z=30.7)["y"] - (summed * ys).sum() / summed.sum()) <= 0.1
    raw = np.array([[1, 0], [800, 307], [999, 1000], [500, 300], [0, 0], [555, 444]])
    assert [python.eval_raw(row).tolist() for row in raw] == python.eval_raw(raw).tolist()


@pytest.mark.parametrize("seed", [115, 134])
def test_random_bases_that_fire_thinly_compile_within_half_a_percent(seed):
    """Seeds 115 and 134 (out of test_random_bases' sample): a product AND over 4 and 5
    inputs, min implication, sum aggregation.  With Q15 rule strengths they were 0.70%
    and 6.8% off (the default compile refused them); lifted, 0.20% and 0.30%."""
    text = random_base(seed)
    assert "and = product  implication = min  aggregation = sum  defuzzify = centroid" in text
    controller, report = compiled_and_verified(text, samples=1000)
    assert {o.levels for o in controller.outputs} == {"wide"}
    assert report.mismatch_count == 0, verify.render_report(report)
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)


@pytest.mark.skipif(not m68k.available(), reason="needs m68k-linux-gnu-gcc and qemu-m68k (.ci/run installs them)")
def test_the_lifted_centre_of_sums_agrees_on_the_cpu32():
    program = fuzzyc.loads(THIN, "thin.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    report = verify.verify(program, rb, controller, samples=200, m68k=True, grid_limit=0)
    assert report.ok and report.m68k_points > 0


def capped_slivers(aggregation: str) -> str:
    """SLIVERS under a bounded or normalized sum, with a second rule on L that caps it."""
    return SLIVERS.replace("aggregation = sum", f"aggregation = {aggregation}").replace(
        "    if x is A then y is L\n", "    if x is A then y is L\n    if x is B then y is L\n")


@pytest.mark.parametrize("aggregation", ["normalized_sum", "bounded_sum"])
def test_capped_sums_of_bounded_differences_keep_their_thin_slivers(aggregation):
    """Under a bounded or normalized sum the set is min(1, sum of the bounded differences),
    sampled; where the rules' strengths sum to at most 1 it is their sum (each set is at
    most its strength), and the output takes the exact centre of sums there (ir: sampled,
    below one): L alone at 0.002, a sliver 0.014 wide, was the default 50 (47% off); where
    they sum to more (L twice, capped near its apex), the samples."""
    controller, report = compiled_and_verified(capped_slivers(aggregation), samples=2000)
    assert report.mismatch_count == 0, verify.render_report(report)
    python = verify.load_python_module(build.render(controller, "python")["slivers.py"], "slivers")
    assert abs(python.evaluate(x=0.12, z=0)["y"] - 3.0) <= 0.1  # L alone at 0.002: its apex
    assert report.errors[0].max_percent < 0.5, report.errors
    [output] = controller.outputs
    assert (output.method, output.below_one, output.implication) == ("sampled", True, "bounded_difference")
    L, M, H = ([0, 3, 10], [0, 1, 0]), ([0, 40, 47, 52, 100], [0, 0, 1, 0, 0]), ([0, 91, 94, 98, 100], [0, 0, 1, 1, 0])
    ys = np.linspace(0, 100, 1_000_001)
    for x, z, fired in ((45, 30.7, ((0.75, L), (0.01, H))),  # strengths summing to 0.76: the centre of sums
                        (75, 0, ((0.625, L), (0.5, L), (0.5, M))),  # to 1.625, L capped near its apex: samples
                        (80, 30.7, ((0.5, L), (0.6, L), (0.6, M), (0.01, H)))):
        summed = np.minimum(1.0, sum(np.maximum(0.0, h + np.interp(ys, *shape) - 1.0) for h, shape in fired))
        assert abs(python.evaluate(x=x, z=z)["y"] - (summed * ys).sum() / summed.sum()) <= 0.2, (x, z)
    raw = np.array([[1, 0], [450, 307], [750, 0], [800, 307], [999, 1000], [500, 300], [0, 0], [555, 444]])
    assert [python.eval_raw(row).tolist() for row in raw] == python.eval_raw(raw).tolist()
