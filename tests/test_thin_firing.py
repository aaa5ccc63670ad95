"""Thin firing in sets folded rule by rule (issue 12; ir: sampled, lifted, and maxima).

A sampled set that aggregates rule by rule (sum, bounded or normalized sum,
probabilistic sum) folded Q15 strengths: a rule firing at 1e-5 (a third of a Q15
step) implied a product-scaled set whose samples were 0 or 1, its shape lost, or
nothing at all.  Such sets are now folded lifted, the true set times 2^lift with
the lift fitted to the strongest rule so far, and the summed maxima of scaled sets
lift their strengths alike (their maxima do not move).  Each path is compiled,
proven C == Python, and measured against the reference at thin points; the random
bases that compile's check refused for this reason now pass it.
"""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir, verify
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified, raw_inputs, thin_corner_points
from random_bases import random_base
from test_levels import POINTS, _text

NESTED = POINTS + "        term d = triangle(2, 5, 8)\n"
CASES = {
    # (inference, output terms, method)
    "product, probabilistic sum, centroid": (
        "and = product implication = product aggregation = probabilistic_sum defuzzify = centroid", NESTED, "sampled"),
    "product, bounded sum, bisector": (  # the exact bisector of min(1, sum), from the wide strengths too
        "and = product implication = product aggregation = bounded_sum defuzzify = bisector", NESTED, "maxima"),
    "product, sum, bisector": (  # the exact bisector, which reads the rules' wide strengths itself
        "and = product implication = product aggregation = sum defuzzify = bisector", NESTED, "maxima"),
    "min, probabilistic sum, centroid": (
        "and = product implication = min aggregation = probabilistic_sum defuzzify = centroid", NESTED, "sampled"),
    "min, normalized sum, centroid": (
        "and = product implication = min aggregation = normalized_sum defuzzify = centroid", NESTED, "sampled"),
    "product, sum, mean of maxima": (
        "and = product implication = product aggregation = sum defuzzify = mean_of_maxima", NESTED, "maxima"),
}


@pytest.mark.parametrize("case", CASES)
def test_thin_sets_folded_rule_by_rule_keep_their_shape(case):
    inference, terms, method = CASES[case]
    text = _text(inference, terms)
    controller, report = compiled_and_verified(text, samples=200)
    [output] = controller.outputs
    assert output.method == method and output.sample_aggregation != "max"
    assert output.levels == "wide" or output.defuzzify == "bisector"
    assert report.mismatch_count == 0, verify.render_report(report)  # C == Python, thin points included
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    raw = thin_corner_points(rb)  # the rules fire at 6e-6 .. 0.8, most far below a Q15 step
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    batch = python.eval_raw(raw)
    [error] = verify.accuracy(rb, raw, batch)
    assert error.max_percent < 0.25, error
    assert batch[:, 0].std() > 0  # the answers are not the default everywhere
    # the one-row path (the scalar Python, the C's order) folds as the batch does
    assert [python.eval_raw(row).tolist() for row in raw[:60]] == batch[:60].tolist()


# (inputs, the rules that fire there): two rules at 4e-4 and 1e-4 (13 and 3 Q15 steps, 4.3
# to 1 where the truth is 4 to 1), one rule alone at 1.6e-5 (half a step), two at 7e-5 and 2.7e-4
THIN_POINTS = (((0.0, 0.5, 0.999, 0.2), (0, 3)), ((1.0, 0.0, 0.004, 0.996), (2,)), ((0.0, 0.3, 0.999, 0.9), (0, 3)))


@pytest.mark.parametrize("case", CASES)
def test_rules_firing_below_a_few_steps_give_the_reference_answer(case):
    """Where only rules far below a Q15 step fire, the answer is the reference's to within
    0.02 (0.2% of the range): in Q15 it was 0.05 (min: the two clipped heights' ratio), 0.11
    (product: the lone set's samples 0 or 1), 0.07 (bisector) and 0.5 (mean of maxima) off."""
    text = _text(CASES[case][0], CASES[case][1])
    [(rb, controller)] = build.controllers(fuzzyc.loads(text, "t.fuzzy"), None)
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    engine = ReferenceEngine(rb)
    for point, firing in THIN_POINTS:
        strengths = engine.firing(np.array([point]))[0]
        assert set(np.nonzero(strengths)[0]) == set(firing) and strengths.max() < 5e-4
        exact = engine.evaluate(np.array([point]))[0, 0]
        assert abs(python.evaluate(**dict(zip(("x0", "x1", "x2", "x3"), point)))["y"] - exact) < 0.02, point


def test_edges_summing_to_a_plateau_keep_it():
    """At x0 = x2 = 1, x3 = 1 - x1 the rules concluding b = trapezoid(3, 5, 6, 9) and
    c = triangle(6, 9, 10) fire alike (x1 (1 - x1), down to 1e-6): b's falling edge and c's
    rising one sum to a plateau on [6, 9], so the mean of maxima is 7 (the plateau [5, 9]).
    Each rule's scaled degree at a kink is rounded once (ir: maxima), so the two edges sum to
    the lifted strength itself at every kink: Q15 degrees times the strength, rounded twice,
    put the kink at 8 one step below it at 170 of these 999 points (5.5 instead of 7)."""
    text = _text("and = product implication = product aggregation = sum defuzzify = mean_of_maxima", NESTED)
    [(rb, controller)] = build.controllers(fuzzyc.loads(text, "t.fuzzy"), None)
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    x1 = np.arange(1, 1000) / 1000
    x = np.stack([np.ones_like(x1), x1, np.ones_like(x1), 1 - x1], axis=1)
    raw = raw_inputs(rb, x)
    exact = ReferenceEngine(rb).evaluate(raw * 0.001)[:, 0]
    assert np.allclose(exact, 7.0)
    assert np.allclose(python.eval_raw(raw)[:, 0] * float(verify._step(rb.outputs[0])), 7.0)


def test_hedged_conclusions_under_a_min_and_fold_lifted():
    """A conclusion's hedge makes Q30 strengths of a min AND's (ir: hedges): `very` of a degree
    at 0.05 is 0.0025, `extremely` less; the min-clipped set folded rule by rule then keeps them
    lifted (levels wide) instead of the firing floor of a Q15 set, C == Python on the hedged rows."""
    text = _text("and = min implication = min aggregation = probabilistic_sum defuzzify = centroid", NESTED)
    text = text.replace("then y is a", "then y is very a").replace("then y is c", "then y is extremely c")
    controller, report = compiled_and_verified(text, samples=200)
    [output] = controller.outputs
    assert output.method == "sampled" and output.levels == "wide"
    assert all(ir.FIRES not in chain for r in controller.rules for chain in r.hedges)  # no firing floor (ir: hedges)
    assert report.mismatch_count == 0, verify.render_report(report)
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)


@pytest.mark.parametrize("seed", [89, 119, 124, 131, 179, 197])
def test_random_bases_refused_for_thin_firing_now_compile(seed):
    """compile's own check (verify.measure): 0.92%, 0.56%, 1.48%, 1.93%, 1.01%, 1.48% of range
    with Q15 strengths (one or two rules firing at 2e-5 .. 2e-3 at the worst points); lifted,
    within 0.3%."""
    program = fuzzyc.loads(random_base(seed), f"r{seed}.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert {o.levels for o in controller.outputs} == {"wide"}
    _, errors = verify.measure(rb, controller)
    assert max(e.max_percent for e in errors) < 0.5, errors
