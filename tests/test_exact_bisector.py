"""The exact bisector of piecewise-linear sets (ir: maxima, bisector; lower_bisector):
hand-made outputs whose terms nest, overlap three deep, touch at one point and lie far
apart, under max and sum aggregation, min and product implication, against the reference
engine, C against Python; sums capped at 1 (bounded, normalized) where they cross 1; and the
random bases whose sampled bisector compile refused."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, verify
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified
from random_bases import random_base

# each rule fires at its own input's value (a degree 0 .. 1), so the points are any firing
# pattern; the outputs: nest (a narrow triangle inside a wide trapezoid, one term under the
# other), deep (three terms over one stretch), touch (two triangles meeting at 5 and a
# trapezoid from 5), far (two pieces 0 .. 1.5 and 7.7 .. 10, as random seed 30's, whose
# bisector jumps between them where their areas tie); each output by max and by sum
SOURCE = """rulebase b {{
    inference {{ and = min  implication = {implication} }}
    input p 0 .. 1 {{ term on = triangle(0, 1, 1) }}
    input q 0 .. 1 {{ term on = triangle(0, 1, 1) }}
    input r 0 .. 1 {{ term on = triangle(0, 1, 1) }}
{outputs}
    if p is on then {first}
    if q is on then {second}
    if r is on then {third}
    if p is on and q is on then {second}
}}
"""
SHAPES = {
    "nest": ("trapezoid(1, 2, 8, 9)", "triangle(4, 5, 6)", "triangle(3, 7, 7.5)"),
    "deep": ("triangle(0, 4, 8)", "trapezoid(2, 3, 5, 9)", "triangle(3, 6, 10)"),
    "touch": ("triangle(0, 2.5, 5)", "triangle(5, 7.5, 10)", "trapezoid(5, 5, 6, 8)"),
    "far": ("triangle(0, 0.5, 1.5)", "trapezoid(7.76, 7.8, 9, 10)", "triangle(0.2, 1, 1.4)"),
}
OUTPUT = """    output {name} 0 .. 10 {{
        aggregation = {aggregation}
        defuzzify = bisector
        term t0 = {0}
        term t1 = {1}
        term t2 = {2}
        default 5
    }}"""


def bisector_text(implication: str) -> str:
    outputs = [OUTPUT.format(*shape, name=f"{name}_{aggregation}", aggregation=aggregation)
               for name, shape in SHAPES.items() for aggregation in ("max", "sum")]
    names = [f"{name}_{aggregation}" for name in SHAPES for aggregation in ("max", "sum")]
    conclusions = {key: ", ".join(f"{n} is t{k}" for n in names)
                   for key, k in (("first", 0), ("second", 1), ("third", 2))}
    return SOURCE.format(implication=implication, outputs="\n".join(outputs), **conclusions)


def mixed_text(implication: str) -> str:
    """The same with nest's two outputs by the mean of maxima: the exact bisectors beside the
    maxima proper, of max and of summed sets, in one evaluation."""
    return bisector_text(implication).replace("defuzzify = bisector", "defuzzify = mean_of_maxima", 2)


@pytest.mark.parametrize("implication", ["min", "product"])
def test_the_bisector_of_nested_deep_touching_and_far_terms_is_exact(implication):
    """Against the reference at random firing (and verify's points): within 0.1% of the
    range: half an output step (0.05%: the step is 0.01), and the rest from the Q14 corners and
    Q15 levels (the compiled point is the nearest Q14 step, 0.006%, of its integer set's
    bisector; where the set is thin there, a small area error moves it further: 0.082% at most
    here, by touch's meeting point under max), or, where the exact bisector jumps between far
    pieces whose areas tie, at a point that splits the exact set's area in halves to 2^-11
    (verify's rule)."""
    text = bisector_text(implication)
    controller, report = compiled_and_verified(text, samples=300)
    assert [(o.method, o.defuzzify) for o in controller.outputs] == [("maxima", "bisector")] * 8
    assert [o.sample_aggregation for o in controller.outputs] == ["max", "sum"] * 4
    assert report.mismatch_count == 0  # C == Python, batch and one row
    program = fuzzyc.loads(text, "b.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    python = verify.load_python_module(verify.render(controller, "python")[f"{controller.name}.py"], controller.name)
    rng = np.random.default_rng(1)
    firing = np.where(rng.random((400, 3)) < 0.8, rng.random((400, 3)), 0.0)  # some rules off
    raw = np.round(firing * 1000).astype(np.int64)  # (the inputs' step: 0.001)
    assert all(i.step_num * 1000 == i.step_den for i in controller.inputs)
    errors = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert max(e.max_percent for e in errors) < 0.1, errors
    assert max(e.max_percent for e in report.errors) < 0.1, report.errors


def test_a_bisector_between_two_far_pieces_splits_the_exact_area():
    """far by max: t0 at 0.77 (area 0.71) and t1 at 0.35 (area 0.72): the half lies on t1's
    steep rising edge (7.76 .. 7.8, 0.0024 of the area), as in random seed 30, where a
    midpoint rule's area errors put it on the other piece."""
    program = fuzzyc.loads(bisector_text("min"), "b.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    python = verify.load_python_module(verify.render(controller, "python")[f"{controller.name}.py"], controller.name)
    raw = np.array([[770, 350, 0]])
    got = python.eval_raw(raw)[0] * 0.01
    exact = ReferenceEngine(rb).evaluate(raw * 0.001)[0]
    j = [o.name for o in controller.outputs].index("far_max")
    assert 7.76 < exact[j] < 7.8
    assert got[j] == pytest.approx(exact[j], abs=0.011)  # an output step
    share = ReferenceEngine(rb).area_fraction(raw * 0.001, j, np.array([got[j]]))
    assert abs(share[0] - 0.5) < 2 ** -11


def test_the_report_says_which_bisector_is_exact_and_why_the_others_are_sampled():
    text = bisector_text("min")
    [(_, controller)] = build.controllers(fuzzyc.loads(text, "b.fuzzy"), None)
    assert controller.outputs[0].why == "exact bisector of the clipped terms' upper envelope, integrated kink by kink"
    assert controller.outputs[1].why == "exact bisector of the summed sets, integrated kink by kink"
    bounded = text.replace("aggregation = sum", "aggregation = bounded_sum")
    [(_, controller)] = build.controllers(fuzzyc.loads(bounded, "b.fuzzy"), None)
    assert controller.outputs[1].why == ("exact bisector of the summed sets, integrated kink by kink "
                                         "(bounded_sum: min(1, sum), split where the sum crosses 1)")
    probabilistic = text.replace("aggregation = sum", "aggregation = probabilistic_sum")
    [(_, controller)] = build.controllers(fuzzyc.loads(probabilistic, "b.fuzzy"), None)
    assert controller.outputs[1].method == "sampled"
    assert "no exact bisector under probabilistic_sum aggregation" in controller.outputs[1].why


def test_bisectors_beside_maxima_agree_c_and_python():
    controller, report = compiled_and_verified(mixed_text("product"), samples=100)
    assert [o.defuzzify for o in controller.outputs] == ["mean_of_maxima"] * 2 + ["bisector"] * 6
    assert report.mismatch_count == 0
    assert max(e.max_percent for e in report.errors) < 0.1, report.errors


@pytest.mark.parametrize("seed", [5, 30, 53, 97])
def test_the_random_bisectors_that_sampling_failed_pass_compiles_check(seed):
    """Sampled, compile refused them (0.543%, 61.7%, 0.753%, 0.736% of range on its points)."""
    program = fuzzyc.loads(random_base(seed), f"r{seed}.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert all((o.method, o.defuzzify) == ("maxima", "bisector") for o in controller.outputs)
    _, errors = verify.measure(rb, controller)
    assert max(e.max_percent for e in errors) < 0.2, errors


# capped sums (bounded_sum, normalized_sum: min(1, sum)): overlap, two terms whose sum crosses 1
# on both sides of [4.5, 6.5] once p and q fire high; far, t0 and t2 overlapping on 0 .. 2.5
# (their sum capped there) and t1 far off on 7.76 .. 10
CAPPED = """rulebase c {{
    inference {{ and = min  implication = {implication} }}
    input p 0 .. 1 {{ term on = triangle(0, 1, 1) }}
    input q 0 .. 1 {{ term on = triangle(0, 1, 1) }}
    input r 0 .. 1 {{ term on = triangle(0, 1, 1) }}
{outputs}
    if p is on then {first}
    if q is on then {second}
    if r is on then {third}
}}
"""
CAPPED_SHAPES = {
    "overlap": ("trapezoid(1, 3, 6, 8)", "triangle(3, 6, 9)", "triangle(0, 1, 4)"),
    "far": ("triangle(0, 1, 2)", "trapezoid(7.76, 7.8, 9, 10)", "trapezoid(0.5, 1, 1.5, 2.5)"),
}


def capped_text(implication: str, aggregations=("bounded_sum", "normalized_sum")) -> str:
    names = [(name, aggregation) for name in CAPPED_SHAPES for aggregation in aggregations]
    outputs = [OUTPUT.format(*CAPPED_SHAPES[name], name=f"{name}_{aggregation}", aggregation=aggregation)
               for name, aggregation in names]
    conclusions = {key: ", ".join(f"{n}_{a} is t{k}" for n, a in names)
                   for key, k in (("first", 0), ("second", 1), ("third", 2))}
    return CAPPED.format(implication=implication, outputs="\n".join(outputs), **conclusions)


@pytest.mark.parametrize("implication", ["min", "product"])
def test_the_bisector_of_a_bounded_sum_that_crosses_one_is_exact(implication):
    """Overlapping terms at high strengths, so that their sum crosses 1 inside intervals between
    corners: C == Python (with a plain sum beside the capped ones), and within 0.1% of the
    range of the reference (verify's rule for far pieces whose areas tie), where the uncapped
    sum's bisector lies further off."""
    text = capped_text(implication, ("bounded_sum", "normalized_sum", "sum"))  # and a plain sum beside them
    controller, report = compiled_and_verified(text, samples=200)
    assert [(o.method, o.defuzzify) for o in controller.outputs] == [("maxima", "bisector")] * 6
    assert report.mismatch_count == 0  # C == Python, batch and one row
    assert max(e.max_percent for e in report.errors) < 0.1, report.errors
    [(rb, controller)] = build.controllers(fuzzyc.loads(text, "c.fuzzy"), None)
    python = verify.load_python_module(verify.render(controller, "python")[f"{controller.name}.py"], controller.name)
    rng = np.random.default_rng(2)
    raw = np.round((0.6 + 0.4 * rng.random((300, 3))) * 1000).astype(np.int64)  # every rule at 0.6 .. 1
    errors = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert max(e.max_percent for e in errors) < 0.1, errors
    # the cap matters there: the plain sum's bisector of overlap is off by more than 1% somewhere
    summed = capped_text(implication, ("sum",))
    [(rb_sum, _)] = build.controllers(fuzzyc.loads(summed, "c.fuzzy"), None)
    capped = ReferenceEngine(rb).evaluate(raw * 0.001)[:, 0]
    plain = ReferenceEngine(rb_sum).evaluate(raw * 0.001)[:, 0]
    assert np.max(np.abs(capped - plain)) > 0.1


@pytest.mark.parametrize("implication, firing", [("min", (800, 950, 800)), ("product", (800, 900, 850))])
def test_a_bounded_sum_bisector_between_two_far_pieces_splits_the_exact_area(implication, firing, tmp_path):
    """far: t0 and t2 fire at 0.8 or more on 0 .. 2.5, their sum capped at 1, against t1 on
    7.76 .. 10: the half lies on t1's steep rising edge (7.76 .. 7.8), where the uncapped
    sum's lies on the near piece (below 2.5); C == Python there."""
    text = capped_text(implication)
    [(rb, controller)] = build.controllers(fuzzyc.loads(text, "c.fuzzy"), None)
    python = verify.load_python_module(verify.render(controller, "python")[f"{controller.name}.py"], controller.name)
    raw = np.array([firing])
    got = python.eval_raw(raw)[0] * 0.01
    engine = ReferenceEngine(rb)
    exact = engine.evaluate(raw * 0.001)[0]
    [(rb_sum, _)] = build.controllers(fuzzyc.loads(capped_text(implication, ("sum",)), "c.fuzzy"), None)
    assert ReferenceEngine(rb_sum).evaluate(raw * 0.001)[0][1] < 2.5
    for j in (2, 3):  # far_bounded_sum, far_normalized_sum
        assert 7.76 < exact[j] < 7.8
        # half an output step (0.005) and a Q14 step (0.0006): on this steep edge an output
        # step holds 0.2% of the area, so the point is held by its place, not its area share
        assert got[j] == pytest.approx(exact[j], abs=0.0057)
        share = engine.area_fraction(raw * 0.001, j, np.array([got[j] - 0.01, got[j] + 0.01]))
        assert share[0] < 0.5 < share[1]
    files = verify.render(controller, "c")
    c_eval = verify.build_c(files, controller.name, len(controller.outputs), tmp_path)
    assert (np.asarray(c_eval(raw)) == python.eval_raw(raw)).all()
