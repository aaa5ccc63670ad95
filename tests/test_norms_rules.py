"""Every t-norm fuzzyc has as the rules strategy's AND (ir: strength).

bounded_difference, drastic_product and nilpotent_minimum fold exactly in Q15;
hamacher_product in Q15 to within a step; einstein_product wide (Q30), like product,
since it is about half a product where both degrees are small.  Each norm is checked
on its own integers against the float formulas, then on a fixed rule base (overlapping
and nested terms, 'is not', a weight, conditions that name their inputs out of order,
a centroid and a weighted-average output) and on random ones: compiled with the
default strategy to the rules strategy, C == Python bit for bit, and within 0.5% of
the output range of the reference engine.
"""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir, m68k, norms, verify

from conftest import compiled_and_verified, thin_corner_points
from random_bases import random_base
from test_levels import CASES, _text

NORMS = ("bounded_difference", "drastic_product", "nilpotent_minimum", "hamacher_product", "einstein_product")
EXACT = ("bounded_difference", "drastic_product", "nilpotent_minimum")

BASE = """rulebase fold {{
    inference {{ and = {norm}  implication = min  aggregation = max  defuzzify = centroid }}
    input a 0 .. 10 {{
        term lo = triangle(0, 0.01, 6)
        term mid = trapezoid(2, 4, 6, 8)
        term hi = triangle(4, 9.99, 10)
    }}
    input b -5 .. 5 {{
        partition neg@-5 zero@0 pos@5
    }}
    input c 0 .. 1 {{
        term small = triangle(0, 0.01, 0.7)
        term big = triangle(0.3, 0.99, 1)
    }}
    output y 0 .. 100 {{
        term low = triangle(0, 20, 50)
        term med = trapezoid(20, 40, 60, 80)
        term high = triangle(50, 80, 100)
        term inner = triangle(30, 50, 70)
        default 50
    }}
    output z 0 .. 10 {{
        defuzzify = weighted_average
        term s1 = singleton(1)
        term s2 = singleton(5)
        term s3 = singleton(9)
        default 5
    }}
    if a is lo and b is neg then y is low, z is s1
    if b is zero and a is mid and c is small then y is med, z is s2
    if a is hi and b is not neg then y is high, z is s3
    if c is big and a is mid then y is inner, z is s2 weight 0.6
    if c is big and b is pos and a is lo then y is med, z is s3
    if a is mid and b is neg then y is low, z is s1
}}
"""

RANDOM = {  # per norm: a seed and the inference besides the AND (seeds 3 and 5: 5 and 4 inputs)
    "bounded_difference": (3, "implication = product  aggregation = sum  defuzzify = centroid"),
    "drastic_product": (5, "implication = min  aggregation = max  defuzzify = centroid"),
    "nilpotent_minimum": (3, "implication = min  aggregation = max  defuzzify = centroid"),
    "hamacher_product": (5, "implication = product  aggregation = max  defuzzify = centroid"),
    "einstein_product": (5, "implication = min  aggregation = max  defuzzify = centroid"),
}


def _module(norm: str):
    program = fuzzyc.loads(BASE.format(norm=norm), "fold.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    return controller, verify.load_python_module(build.render(controller, "python")["fold.py"], "fold")


@pytest.mark.parametrize("norm", NORMS)
def test_the_integer_norm_is_the_float_one_to_its_rounding(norm):
    """Every pair of Q15 degrees on a grid (and the corners 0, 1): the exact norms give
    the float value exactly, hamacher within a step, einstein (a wide strength and a
    degree) within 2^-16 of itself and a Q30 step."""
    _, python = _module(norm)
    q15 = np.unique(np.concatenate([np.linspace(0, ir.ONE, 181).round(), [1, 2, ir.ONE - 1]])).astype(np.int64)
    a, b = (g.ravel() for g in np.meshgrid(q15, q15))
    if norm == "einstein_product":
        wide = a << 15 | (b * 7919 % (1 << 15))  # wide strengths with low bits set
        wide = np.minimum(wide, 1 << 30)
        got = python._np_and(wide, b) / 2.0 ** 30
        want = norms.T_NORMS[norm](wide / 2.0 ** 30, b / ir.ONE)
        assert np.all(np.abs(got - want) <= want * 2.0 ** -15 + 2.0 ** -30)
        assert np.array_equal(python._np_and(wide, np.full_like(b, ir.ONE)), wide)  # 1 is its identity
        assert [python._and_wide(int(w), int(d)) for w, d in zip(wide[::97], b[::97])] == \
            python._np_and(wide[::97], b[::97]).tolist()  # the one-row path
        return
    got = python._np_and(a, b)
    want = norms.T_NORMS[norm](a / ir.ONE, b / ir.ONE) * ir.ONE
    if norm in EXACT:
        assert np.array_equal(got, want)
    else:
        assert np.abs(got - want).max() <= 1
        assert np.all(got <= np.minimum(a, b))  # never above min, as every t-norm
    assert np.array_equal(python._np_and(a, np.full_like(a, ir.ONE)), a)
    assert [python._and_q15(int(x), int(y)) for x, y in zip(a[::97], b[::97])] == \
        python._np_and(a[::97], b[::97]).tolist()


@pytest.mark.parametrize("norm", NORMS)
def test_a_fixed_base_compiles_to_the_rules_strategy_within_half_a_percent(norm):
    controller, report = compiled_and_verified(BASE.format(norm=norm), samples=400)
    assert controller.strategy == "rules" and controller.and_op == norm
    assert [o.method for o in controller.outputs] == ["centroid", "singletons"]
    assert report.mismatch_count == 0, verify.render_report(report)
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)
    c_source = build.render(controller, "c")["fold.c"]
    # the rounding norms fold in the order each condition names its inputs (line 2: b, a, c)
    assert ("static const uint8_t order[" in c_source) == (norm in ir.ORDERED_ANDS)
    assert ("rule order", 6 * 3) in controller.sizes.tables or norm not in ir.ORDERED_ANDS
    assert "float" not in c_source and "double" not in c_source


@pytest.mark.parametrize("norm", NORMS)
def test_random_bases_compile_to_the_rules_strategy_within_half_a_percent(norm):
    seed, inference = RANDOM[norm]
    controller, report = compiled_and_verified(random_base(seed, settings=f"and = {norm}  {inference}"), samples=300)
    assert controller.strategy == "rules"
    assert report.mismatch_count == 0, verify.render_report(report)
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)


def test_a_thin_einstein_product_keeps_its_ratios():
    """test_levels' thin firing under an Einstein product: four degrees of about 0.05
    give a strength of about 1e-6, below one Q15 step; the wide strengths and the
    normalised (lifted) levels keep the ratios of such rules.  Hamacher's strengths are
    at least half the smaller degree and stay in Q15."""
    inference, terms, _ = CASES["min-clipped centroid, nested"]
    text = _text(inference.replace("and = product", "and = einstein_product"), terms)
    controller, report = compiled_and_verified(text, samples=200)
    assert controller.and_op == "einstein_product" and controller.outputs[0].levels == "normalised"
    assert report.mismatch_count == 0, verify.render_report(report)
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    raw = thin_corner_points(rb)
    python = verify.load_python_module(build.render(controller, "python")["thin.py"], "thin")
    [error] = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert error.max_percent < 0.2, error
    assert python.eval_raw(raw)[:, 0].std() > 0  # not the default everywhere
    assert _module("hamacher_product")[0].outputs[0].levels == "q15"


@pytest.mark.skipif(not m68k.available(), reason="needs m68k-linux-gnu-gcc and qemu-m68k (.ci/run installs them)")
@pytest.mark.parametrize("norm", ["hamacher_product", "einstein_product"])
def test_the_dividing_norms_agree_on_the_cpu32(norm):
    program = fuzzyc.loads(BASE.format(norm=norm), "fold.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    report = verify.verify(program, rb, controller, samples=100, m68k=True, grid_limit=0)
    assert report.ok and report.m68k_points > 0
