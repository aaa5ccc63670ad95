"""The exact maxima method under every t-norm implication (ir: maxima, lower_maxima):
hand-made outputs with plateaus, apexes that the reference's midpoints miss or hit,
a plateau narrower than a midpoint cell, and ties between terms, compiled and checked
against the reference engine, C against Python."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir
from fuzzyc.lower_maxima import grid_peaks
from fuzzyc.reference import DEFAULT_RESOLUTION, ReferenceEngine

from conftest import compiled_and_verified

T_NORMS = ("bounded_difference", "drastic_product", "nilpotent_minimum", "hamacher_product", "einstein_product")
METHODS = ("mean_of_maxima", "smallest_of_maxima", "largest_of_maxima")

# apex: its apex (y = 2) lies between two of the reference's 10^4 midpoints; plateau:
# 4 .. 6; narrow: a plateau of 0.0004 (no midpoint on it); x = 0.25 ties apex and
# plateau at 0.5, z = 1 puts plateau at 1 beside whatever x fires (an apex at 1 beside
# a plateau at 1: a tie the midpoints break for the plateau); w fires narrow
SOURCE = """rulebase m {{
    inference {{ and = min implication = {implication} aggregation = max }}
    input x 0 .. 1 {{ partition lo@0 mid@0.5 hi@1 }}
    input z 0 .. 1 {{ partition off@0 on@1 }}
    input w 0 .. 1 {{ partition off@0 on@1 }}
{outputs}
    if x is lo then {apex}
    if x is mid then {plateau}
    if x is hi then {far}
    if z is on then {plateau}
    if w is on then {narrow}
}}
"""
OUTPUT = """    output {name} 0 .. 10 {{
        defuzzify = {method}
        term apex = triangle(0, 2, 5)
        term plateau = trapezoid(2, 4, 6, 8)
        term narrow = trapezoid(6, 7, 7.0004, 9)
        term far = triangle(5, 9, 10)
        default 5
    }}"""


def maxima_text(implication: str) -> str:
    names = [f"y_{m.split('_')[0]}" for m in METHODS]
    outputs = "\n".join(OUTPUT.format(name=n, method=m) for n, m in zip(names, METHODS))
    conclusions = {t: " and ".join(f"{n} is {t}" for n in names) for t in ("apex", "plateau", "narrow", "far")}
    return SOURCE.format(implication=implication, outputs=outputs, **conclusions)


def test_a_rule_may_conclude_several_outputs():
    """(the base above concludes every output in each rule)"""
    rb = fuzzyc.loads(maxima_text("drastic_product"), "m.fuzzy").rulebase()
    assert all(len(r.consequents) == 3 for r in rb.rules)


@pytest.mark.parametrize("implication", T_NORMS)
def test_every_t_norm_compiles_its_maxima_exactly(implication):
    controller, report = compiled_and_verified(maxima_text(implication), samples=50)
    assert [o.method for o in controller.outputs] == ["maxima"] * 3
    assert all(o.levels == "q15" and len(o.peaks) == 4 for o in controller.outputs)
    assert report.mismatch_count == 0
    # half an output step (0.05%), half a reference cell and the Q14 corners, also for the
    # mean of two short plateaus 5 apart (nilpotent minimum: apex and narrow at 0.984, 0.08 and
    # 0.05 long), weighed by their lengths in Q29 (0.2% when their ends were rounded to Q14)
    for error in report.errors:
        assert error.max_percent < 0.07, error


def _evaluate(implication: str, rows):
    program = fuzzyc.loads(maxima_text(implication), "m.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    from fuzzyc.verify import load_python_module, render

    python = load_python_module(render(controller, "python")[f"{controller.name}.py"], controller.name)
    steps = np.array([float(i.step_num) / i.step_den for i in controller.inputs])
    raw = np.round(np.array(rows) / steps).astype(np.int64)
    got = python.eval_raw(raw) * np.array([float(o.step_num) / o.step_den for o in controller.outputs])
    return got, ReferenceEngine(rb).evaluate(np.array(rows, dtype=float))


@pytest.mark.parametrize("implication", T_NORMS)
def test_known_maxima(implication):
    rows = [(0.25, 0, 0),  # apex and plateau at 0.5: the apex's top is a point (or unseen): the plateau,
            #                but for the nilpotent minimum, which clips both where mu > 0.5 as min
            (0.0, 1, 0),   # apex and plateau at 1: the midpoints see the apex below 1: the plateau
            (1.0, 0, 0),   # far alone at 1: its apex, y = 9
            (0.0, 0, 1)]   # apex at 1 beside narrow at 1: no midpoint reaches 1 on either
    got, reference = _evaluate(implication, rows)
    assert np.abs(got - reference).max() < 0.007  # an output step and half a reference cell
    mean, smallest, largest = got.T
    clipped = implication == "nilpotent_minimum"
    assert list(smallest[:2]) == [1 if clipped else 4, 4] and list(largest[:2]) == [7 if clipped else 6, 6]
    assert list(mean[:2]) == [4 if clipped else 5, 5]
    assert mean[2] == smallest[2] == largest[2] == 9
    # the reference sees narrow higher (a midpoint 0.0001 past its plateau, on a slope of 1/2)
    # than apex (0.0005 from its apex, slopes 1/2 and 1/3): narrow's point, by its b
    assert mean[3] == smallest[3] == largest[3] == pytest.approx(7, abs=0.011)


@pytest.mark.parametrize("implication", ["drastic_product", "bounded_difference"])
def test_an_apex_below_one(implication):
    """x = 0.1: apex at 0.8, plateau at 0.2.  The drastic product leaves apex a single point
    that no midpoint hits: unseen, the plateau is the top; the bounded difference leaves it
    a small tent, seen at its apex."""
    got, reference = _evaluate(implication, [(0.1, 0, 0)])
    expected = [5, 4, 6] if implication == "drastic_product" else [2] * 3
    assert list(got[0]) == expected
    assert reference[0] == pytest.approx(expected, abs=1e-3)


def test_nilpotent_minimum_clips_where_mu_plus_h_exceeds_one():
    """x = 0.1: apex at h = 0.8: the top is where mu >= 0.8, 1.6 .. 2.6 (as min's clip);
    x = 0.4: plateau at 0.8 and apex at 0.2 (below); x = 0.3: plateau at 0.6, apex at 0.4:
    plateau's top where mu >= 0.6, 3.2 .. 6.8; the apex's where mu > 0.6, below it."""
    got, reference = _evaluate("nilpotent_minimum", [(0.1, 0, 0), (0.3, 0, 0)])
    assert np.abs(got - reference).max() < 0.007
    assert list(got[0]) == [2.1, 1.6, 2.6]
    assert list(got[1]) == [5, 3.2, 6.8]


def test_grid_peaks_are_one_only_where_a_midpoint_reaches_one():
    rb = fuzzyc.loads(maxima_text("drastic_product"), "m.fuzzy").rulebase()
    apex, plateau, narrow, far = grid_peaks(rb.outputs[0], DEFAULT_RESOLUTION)
    assert plateau == ir.ONE
    assert apex < ir.ONE and narrow < ir.ONE and far < ir.ONE
    assert narrow > apex  # a midpoint 0.0001 past narrow's plateau, the nearest 0.0005 from apex's apex


# Two rules conclude `medium`, and `large` overlaps it: a bounded sum min(1, sum) tops at 1
# on a stretch that ends where a sloped sum crosses 1, or (below 1) at a kink
BOUNDED = """rulebase s {{
    inference {{ implication = {implication} aggregation = {aggregation} }}
    input x 0 .. 1 {{ partition lo@0 mid@0.5 hi@1 }}
    input z 0 .. 1 {{ partition lo@0 hi@1 }}
{outputs}
    if x is lo then {small}
    if x is mid then {medium}
    if z is hi then {medium}
    if x is hi and z is lo then {large}
    if x is mid and z is lo then {large}
}}
"""
BOUNDED_OUTPUT = """    output {name} 0 .. 10 {{
        defuzzify = {method}
        term small = triangle(0, 2, 5)
        term medium = trapezoid(2, 4, 6, 8)
        term large = triangle(5, 9, 10)
        default 5
    }}"""


def bounded_text(implication: str, aggregation: str) -> str:
    names = [f"y_{m.split('_')[0]}" for m in METHODS]
    outputs = "\n".join(BOUNDED_OUTPUT.format(name=n, method=m) for n, m in zip(names, METHODS))
    conclusions = {t: " and ".join(f"{n} is {t}" for n in names) for t in ("small", "medium", "large")}
    return BOUNDED.format(implication=implication, aggregation=aggregation, outputs=outputs, **conclusions)


@pytest.mark.parametrize("implication, aggregation", [("min", "bounded_sum"), ("product", "normalized_sum")])
def test_the_maxima_of_a_bounded_sum_are_exact(implication, aggregation):
    text = bounded_text(implication, aggregation)
    controller, report = compiled_and_verified(text, samples=50)
    assert [(o.method, o.sample_aggregation) for o in controller.outputs] == [("maxima", aggregation)] * 3
    assert report.mismatch_count == 0
    for error in report.errors:
        assert error.max_percent < 0.07, error
    program = fuzzyc.loads(text, "s.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    from fuzzyc.verify import load_python_module, render

    python = load_python_module(render(controller, "python")[f"{controller.name}.py"], controller.name)
    # x = 0.5, z = 1: medium twice at 1, large at 0: the sum 2 mu is 1 or more on 3 .. 7
    raw = np.array([[round(0.5 / float(i.step_num / i.step_den)) if k == 0 else round(1 / float(i.step_num / i.step_den))
                     for k, i in enumerate(controller.inputs)]])
    got = python.eval_raw(raw)[0] * np.array([float(o.step_num) / o.step_den for o in controller.outputs])
    assert list(got) == [5, 3, 7]
    assert ReferenceEngine(rb).evaluate(np.array([[0.5, 1.0]]))[0] == pytest.approx([5, 3, 7], abs=1e-3)


@pytest.mark.parametrize("implication", ["min", "product"])
def test_the_maxima_of_a_probabilistic_sum_are_exact(implication):
    # 1 - prod(1 - v) curves between the kinks, but its product is log-concave there, so its
    # maxima are kinks (a plateau where a segment's middle is at the top too); the product in Q30
    # ranks sets that Q15 would tie within a step of 1
    text = bounded_text(implication, "probabilistic_sum")
    controller, report = compiled_and_verified(text, samples=200)
    assert [(o.method, o.sample_aggregation) for o in controller.outputs] == [("maxima", "probabilistic_sum")] * 3
    assert report.mismatch_count == 0
    for error in report.errors:  # the worst: two kinks whose sets tie to 1e-5 (a third of a Q15 step)
        assert error.max_percent < 0.25, error
    program = fuzzyc.loads(text, "s.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    from fuzzyc.verify import load_python_module, render

    python = load_python_module(render(controller, "python")[f"{controller.name}.py"], controller.name)
    steps = [float(i.step_num / i.step_den) for i in controller.inputs]
    out_steps = np.array([float(o.step_num) / o.step_den for o in controller.outputs])
    # x = 0.5, z = 1: medium twice at 1: 1 - (1 - mu)^2 is 1 on medium's plateau 4 .. 6;
    # x = 0.49, z = 0.99: medium at 0.98 and 0.99, small at 0.02 and large at 0.01: on the
    # plateau 1 - 0.02 0.01 (1 - small) or (1 - large), 2e-6 apart, a tie in Q15; under min
    # small's clipped stretch (to 4.94) is the top: mean 4.46, not the plateau's 5
    engine = ReferenceEngine(rb)
    for x, z in [(0.5, 1.0), (0.49, 0.99)]:
        raw = np.array([[round(x / steps[0]), round(z / steps[1])]])
        got, exact = python.eval_raw(raw)[0] * out_steps, engine.evaluate(np.array([[x, z]]))[0]
        assert got == pytest.approx(exact, abs=0.011), (x, z)
    assert engine.evaluate(np.array([[0.5, 1.0]]))[0] == pytest.approx([5, 4, 6], abs=1e-9)
    if implication == "min":
        assert got[0] == pytest.approx(4.46, abs=0.011)


def test_the_maxima_of_a_hamacher_sum_are_refused_with_their_cause(run_cli, write, tmp_path):
    """A Hamacher sum is 1 only where an implied set is 1, but where several rules fire near 1
    it is within a Q15 step of 1 over a wide stretch: compile's check refuses, saying so.  (With
    100 random points it finds nothing beyond 0.5% since verify takes the maxima as a backward
    error, means of the set raised to its top within 2^-15 .. 2^-11; with 1,000, 21.6%.)"""
    path = write("h.fuzzy", bounded_text("min", "hamacher_sum"))
    result = run_cli("compile", path, "-o", tmp_path / "out", "--samples", "1000")
    assert result.returncode == 1
    line = next(row for row in result.stderr.splitlines() if "y_mean" in row)
    assert line.startswith(f"{path}:5:1: error: output 'y_mean' of 's' compiles with an error of ")
    assert "no exact maxima under hamacher_sum aggregation" in line and "ill-posed in fixed point" in line


SHORT_PLATEAUS = """rulebase plateaus {
    inference { and = min implication = min aggregation = max defuzzify = mean_of_maxima }
    input x 0 .. 1 { partition lo@0 hi@1 }
    input z 0 .. 1 { partition lo@0 hi@1 }
    output y 0 .. 10 {
        term left = triangle(0, 1, 3)
        term right = triangle(6, 9, 10)
        default 5
    }
    if x is hi then y is left
    if z is hi then y is right
}
"""


def test_a_mean_of_short_tied_plateaus_weighs_their_true_lengths():
    """x = z = 0.999 clips both triangles at one level: plateaus 0.003 and 0.004 long (5 and 7
    Q14 steps), 8 apart, whose mean is 5.571.  With ends rounded to Q14 their lengths were off
    by up to a step each, which moved the mean by 0.099 (1% of the range); the Q29 ends keep it within
    an output step."""
    program = fuzzyc.loads(SHORT_PLATEAUS, "plateaus.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert [o.method for o in controller.outputs] == ["maxima"]
    from fuzzyc.verify import load_python_module, render

    python = load_python_module(render(controller, "python")[f"{controller.name}.py"], controller.name)
    steps = np.array([float(i.step_num) / i.step_den for i in controller.inputs])
    raw = np.array([np.round(np.array([v, v]) / steps) for v in np.linspace(0.998, 0.999, 11)], dtype=np.int64)
    got = python.eval_raw(raw)[:, 0] * float(controller.outputs[0].step_num) / controller.outputs[0].step_den
    reference = ReferenceEngine(rb).evaluate(raw * steps)[:, 0]
    assert reference == pytest.approx(5.571, abs=0.01)  # (0.003 * 1.0005 + 0.004 * 8.999) / 0.007 at 0.999
    assert np.abs(got - reference).max() < 0.011  # an output step (0.01) and the Q15 level's rounding


# Thin firing: at x = 0.006, z = 0.004, w = 0.003 the rules fire at 2.4e-5 (small), 1.8e-5
# (large) and 1.2e-5 (medium), each a Q15 step or less.  A probabilistic sum ranks them by their
# wide strengths (Q30): under min the top is where small's clipped set meets medium's, 2 .. 5
# (mean 3.5; in Q15, all three one step, medium's meets large's as high: 2 .. 8, mean 5), under
# product small's apex (2; in Q15 its slope rounds to a flat step).  y_sum beside it sums the
# same sets (lifted alike under product implication), in one controller.
THIN = """rulebase thin {{
    inference {{ and = product implication = {implication} aggregation = probabilistic_sum }}
    input x 0 .. 1 {{ partition lo@0 hi@1 }}
    input z 0 .. 1 {{ partition lo@0 hi@1 }}
    input w 0 .. 1 {{ partition lo@0 hi@1 }}
{outputs}
    if x is hi and z is hi then {small}
    if x is hi and w is hi then {large}
    if z is hi and w is hi then {medium}
}}
"""
THIN_OUTPUT = """    output {name} 0 .. 10 {{
        defuzzify = {method}{aggregation}
        term small = triangle(0, 2, 5)
        term medium = trapezoid(2, 4, 6, 8)
        term large = triangle(5, 9, 10)
        default 5
    }}"""


@pytest.mark.parametrize("implication", ["min", "product"])
def test_a_thinly_fired_probabilistic_sum_keeps_its_wide_strengths(implication):
    names = ["y_mean", "y_smallest", "y_sum"]
    outputs = "\n".join(THIN_OUTPUT.format(name=n, method=m, aggregation=a) for n, m, a in zip(
        names, ["mean_of_maxima", "smallest_of_maxima", "mean_of_maxima"], ["", "", "\n        aggregation = sum"]))
    text = THIN.format(implication=implication, outputs=outputs,
                       **{t: " and ".join(f"{n} is {t}" for n in names) for t in ("small", "medium", "large")})
    controller, report = compiled_and_verified(text, samples=100)
    assert [(o.sample_aggregation, o.levels) for o in controller.outputs] == [
        ("probabilistic_sum", "wide"), ("probabilistic_sum", "wide"), ("sum", "wide" if implication == "product" else "q15")]
    assert report.mismatch_count == 0  # C == Python, on verify's points and every rule's prototypes
    for error in report.errors:
        assert error.max_percent < 0.07, error
    program = fuzzyc.loads(text, "thin.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    from fuzzyc.verify import load_python_module, render

    python = load_python_module(render(controller, "python")[f"{controller.name}.py"], controller.name)
    steps = np.array([float(i.step_num / i.step_den) for i in controller.inputs])
    raw = np.round(np.array([[0.006, 0.004, 0.003]]) / steps).astype(np.int64)
    got = python.eval_raw(raw)[0] * np.array([float(o.step_num) / o.step_den for o in controller.outputs])
    exact = ReferenceEngine(rb).evaluate(raw * steps)[0]
    firing = ReferenceEngine(rb).firing(raw * steps)[0]
    assert firing.max() < 1 / ir.ONE  # every rule below a Q15 step
    expected = [3.5, 2] if implication == "min" else [2, 2]
    assert exact[:2] == pytest.approx(expected, abs=0.01)
    assert got[:2] == pytest.approx(exact[:2], abs=0.011), (got, exact)
    if implication == "product":  # the sum's maxima, lifted alike: small's apex too
        assert got[2] == pytest.approx(exact[2], abs=0.011) and exact[2] == pytest.approx(2, abs=0.01)


def test_a_probabilistic_sums_maxima_take_the_rules_in_rule_order(tmp_path):
    # its product rounds factor by factor, so the order of the firing rules is part of the result:
    # the Python batch path took random seed 57's in the rows' order, the C and the one-row path in
    # the rules', and 7 of these 1,681 points around [564, 96] differed (y1 556 in C, 547 in Python)
    from fuzzyc.verify import build_c, load_python_module
    from random_bases import random_base

    program = fuzzyc.loads(random_base(57), "random57.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    assert any(o.method == "maxima" and o.sample_aggregation == "probabilistic_sum" for o in controller.outputs)
    files = build.render(controller, "all")
    c = build_c(files, controller.name, len(controller.outputs), tmp_path)
    python = load_python_module(files[f"{controller.name}.py"], controller.name)
    raw = np.array([[x, y] for x in range(544, 585) for y in range(76, 117)])
    batch = python.eval_raw(raw)
    assert (c(raw) == batch).all()
    assert (np.array([python.eval_raw(row) for row in raw[::41]]) == batch[::41]).all()  # the one-row path too
