"""Sampled areas of sets that jump: one doubling of samples more than the random patterns ask.

The drastic product implies a term's core [b, c] at a step of height h (for h < 1), the
nilpotent minimum its top at a step, and the drastic sum and nilpotent maximum jump to 1 where
sets meet.  A midpoint sees a jump inside its cell or not, so the midpoint rule's area is first
order in the cell, where a continuous set's is second order, and the random firing patterns that
size the sampled method (`lower_sampled._sample_count`) rarely meet the worst of it."""

from __future__ import annotations

import fuzzyc
from fuzzyc import build, verify
from fuzzyc.lower_sampled import SAMPLE_COUNTS

from conftest import compiled_and_verified
from random_bases import random_full_base

STEPS = """rulebase steps {
    inference { and = min  implication = drastic_product  aggregation = hamacher_sum  defuzzify = centroid }
    input x 0 .. 10 { partition lo@0 mid@5 hi@10 }
    input z 0 .. 10 { partition near@0 far@10 }
    output y 0 .. 100 {
        term a = trapezoid(0, 23, 35.43, 50.14)
        term b = trapezoid(21.86, 32.52, 46, 46.06)
        term c = trapezoid(55.79, 64.83, 74.07, 91.34)
        term d = trapezoid(88.39, 89.87, 92.68, 100)
        default 50
    }
    if x is lo then y is a
    if x is mid then y is c
    if x is hi then y is d
    if z is near then y is b
    if z is far and x is mid then y is d
}
"""


def test_steps_of_the_drastic_product_take_1024_samples_where_512_are_not_enough():
    """Rules below 1 imply the cores alone, rectangles whose edges 512 cells place to 0.195:
    0.611% of the range off at compile's points (refused); 1024 samples, 0.302%."""
    controller, report = compiled_and_verified(STEPS, samples=500)
    [output] = controller.outputs
    assert output.method == "sampled" and output.samples == 2 * SAMPLE_COUNTS[-1]
    assert report.mismatch_count == 0, verify.render_report(report)
    program = fuzzyc.loads(STEPS, "steps.fuzzy")
    [(rb, compiled)] = build.controllers(program, None)
    assert max(e.max_percent for e in verify.measure(rb, compiled)[1]) < 0.5


def test_a_bisector_of_steps_takes_one_doubling_more():
    """Random full base 58 (drastic product, bounded sum, bisector): the patterns took 256
    samples, and at the worst point the half of the area fell on the far piece, 28.8% off."""
    program = fuzzyc.loads(random_full_base(58), "full58.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    [output] = controller.outputs
    assert (output.method, output.defuzzify, output.samples) == ("sampled", "bisector", 512)
    assert max(e.max_percent for e in verify.measure(rb, controller)[1]) < 0.5
