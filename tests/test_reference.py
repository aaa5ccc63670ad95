"""The reference engine against values computed by hand.

The membership functions used throughout:

    input x 0 .. 10 { partition L@0 H@10 }
        L = trapezoid(0, 0, 0, 10): mu_L(x) = 1 - x/10
        H = trapezoid(0, 10, 10, 10): mu_H(x) = x/10
    so at x = 7.5: mu_L = 0.25, mu_H = 0.75; at x = 5: both 0.5.
"""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc.reference import ReferenceEngine


def engine(text: str) -> ReferenceEngine:
    return ReferenceEngine(fuzzyc.loads(text, "t.fuzzy").rulebase())


def one(e: ReferenceEngine, **inputs) -> float:
    (value,) = e(**inputs).values()
    return value


def two_triangles(a: str, b: str, implication="min", aggregation="max", defuzzify="centroid",
                  universe="0 .. 12") -> ReferenceEngine:
    return engine(f"""
rulebase r {{
    input x 0 .. 10 {{ partition L@0 H@10 }}
    output y {universe} {{
        term A = {a}
        term B = {b}
        default 6
    }}
    inference {{ implication = {implication} aggregation = {aggregation} defuzzify = {defuzzify} }}
    if x is L then y is A
    if x is H then y is B
}}
""")


# Overlapping triangles A = triangle(0, 4, 8), B = triangle(4, 8, 12) on y in 0 .. 12.
A = "triangle(0, 4, 8)"
B = "triangle(4, 8, 12)"


def test_centroid_of_two_separate_clipped_triangles():
    # A = triangle(0, 2, 4) clipped at 0.25: a trapezoid with base 4 and top 4 - 2*0.5 = 3,
    #   area 0.25 * (4 + 3) / 2 = 0.875, centroid 2 (symmetric).
    # B = triangle(6, 8, 10) clipped at 0.75: base 4, top 4 - 2*1.5 = 1,
    #   area 0.75 * (4 + 1) / 2 = 1.875, centroid 8.
    # They do not overlap: centroid = (0.875*2 + 1.875*8) / (0.875 + 1.875) = 16.75 / 2.75 = 67/11.
    e = two_triangles("triangle(0, 2, 4)", "triangle(6, 8, 10)")
    assert one(e, x=7.5) == pytest.approx(67 / 11, abs=1e-12)


def test_max_min_centroid_of_overlapping_triangles():
    # Clip A at 0.25 (cuts its edges at y = 1 and y = 7), B at 0.75 (cuts at y = 7 and 9).
    # B's rising edge (y-4)/4 passes 0.25 at y = 5.  The max of the two:
    #   [0,1]  y/4          area 1/8,      moment 1/8 * 2/3          = 1/12
    #   [1,5]  0.25         area 1,        moment 1 * 3              = 3
    #   [5,7]  (y-4)/4      area 2*(0.25+0.75)/2 = 1,
    #                       moment 1/4 * int_5^7 (y^2 - 4y) dy = 1/4 * (218/3 - 48) = 37/6
    #   [7,9]  0.75         area 1.5,      moment 1.5 * 8            = 12
    #   [9,12] (12-y)/4     area 3*0.75/2 = 1.125, moment 1.125 * 10 = 11.25
    # total area 4.75, moment 1/12 + 3 + 37/6 + 12 + 11.25 = 32.5, centroid 32.5/4.75 = 130/19
    e = two_triangles(A, B)
    assert one(e, x=7.5) == pytest.approx(130 / 19, abs=1e-12)


def test_bisector_by_hand():
    # Same set as above: half the area is 2.375.  Cumulative areas at y = 1, 5, 7:
    # 0.125, 1.125, 2.125; on [7, 9] the height is 0.75, so 2.125 + 0.75 s = 2.375, s = 1/3:
    # the bisector is 7 + 1/3 = 22/3.
    e = two_triangles(A, B, defuzzify="bisector")
    assert one(e, x=7.5) == pytest.approx(22 / 3, abs=1e-12)


def test_area_fraction_by_hand():
    # The set of test_bisector_by_hand (area 4.75): 2.125 of it left of y = 7, half of
    # it left of the bisector 22/3, none left of 0 and all of it left of 12.
    e = two_triangles(A, B, defuzzify="bisector")
    at = np.array([7.0, 22 / 3, 0.0, 12.0])
    share = e.area_fraction(np.full((4, 1), 7.5), 0, at)
    assert share == pytest.approx([2.125 / 4.75, 0.5, 0.0, 1.0], abs=1e-12)


def test_maxima_band_by_hand():
    # A = triangle(0, 2, 4) at 0.25 and B = triangle(6, 8, 10) at 0.75 (x = 7.5), clipped:
    # plateaus [0.5, 3.5] at 0.25 and [7.5, 8.5] at 0.75.  At 8 the set is at its top (gap 0);
    # at 7 it is 0.5 (gap 0.25), and within 0.5 of 7 it reaches 0.75 (at 7.5, gap 0).  Within
    # 0.25 of the top (0.5 and up) the set is [7, 9] (mean 8); within 0.5 of it (0.25 and up)
    # [0.5, 3.5] and [6.5, 9.5]: mean (3 * 2 + 3 * 8) / 6 = 5.
    e = two_triangles("triangle(0, 2, 4)", "triangle(6, 8, 10)", defuzzify="mean_of_maxima")
    x = np.full((2, 1), 7.5)
    gap, means = e.maxima_band(x, 0, np.array([8.0, 7.0]), (0.25, 0.5))
    assert gap == pytest.approx([0.0, 0.25], abs=1e-12)
    assert np.abs(means - [[8.0, 5.0]]).max() < 1e-12
    gap, _ = e.maxima_band(x, 0, np.array([8.0, 7.0]), (0.25,), within=0.5)
    assert gap == pytest.approx([0.0, 0.0], abs=1e-12)


def test_area_fraction_on_the_discrete_rule():
    # With `resolution = 100` the bisector is the midpoint (fuzzylite's rule) whose running
    # sum is nearest half the total: within half a midpoint's share of 1/2, and a midpoint
    # holds at most 0.12 (its width, the set at most 1 high) of an area above 1.5 here.
    e = engine(f"""
rulebase r {{
    input x 0 .. 10 {{ partition L@0 H@10 }}
    output y 0 .. 12 {{
        term A = {A}
        term B = {B}
        default 6
    }}
    inference {{ defuzzify = bisector  resolution = 100 }}
    if x is L then y is A
    if x is H then y is B
}}
""")
    x = np.array([[2.0], [5.0], [7.5]])
    bisector = e.evaluate(x)[:, 0]
    share = e.area_fraction(x, 0, bisector)
    assert np.abs(share - 0.5).max() <= 0.12 / 1.5 / 2
    assert (e.area_fraction(x, 0, bisector + 3) > 0.75).all()


def test_mean_of_maxima_by_hand():
    # The highest level, 0.75, is the plateau [7, 9] of clipped B: its middle is 8.
    assert one(two_triangles(A, B, defuzzify="mean_of_maxima"), x=7.5) == pytest.approx(8, abs=1e-12)
    # At x = 5 both are clipped at 0.5: A's top is [2, 6], B's top is [6, 10]; together
    # one plateau [2, 10] whose middle is 6.
    assert one(two_triangles(A, B, defuzzify="mean_of_maxima"), x=5) == pytest.approx(6, abs=1e-12)
    # With product implication the maxima are single points: at x = 7.5 the peak of 0.75*B at 8.
    e = two_triangles(A, B, implication="product", defuzzify="mean_of_maxima")
    assert one(e, x=7.5) == pytest.approx(8, abs=1e-12)


def test_symmetric_situation():
    # At x = 5 the aggregated set is symmetric about y = 6: centroid and bisector are 6.
    for method in ("centroid", "bisector"):
        for implication in ("min", "product"):
            for aggregation in ("max", "sum"):
                e = two_triangles(A, B, implication, aggregation, method)
                assert one(e, x=5) == pytest.approx(6, abs=1e-12), (method, implication, aggregation)


def test_product_implication_max_aggregation():
    # 0.25*A and 0.75*B.  On [4, 8] A falls as 0.25(8-y)/4 and B rises as 0.75(y-4)/4;
    # they cross where 8 - y = 3(y - 4): y = 5, height 0.1875.
    #   [0,4]  0.25 y/4    area 0.5,      moment 0.5 * 8/3 = 4/3
    #   [4,5]  0.25(8-y)/4 area 0.21875,  moment 1/16 * int_4^5 (8y - y^2) dy = 1/16 * 47/3 = 47/48
    #   [5,8]  0.75(y-4)/4 area 3/16 * 7.5 = 45/32,
    #                      moment 3/16 * int_5^8 (y^2 - 4y) dy = 3/16 * (129 - 78) = 153/16
    #   [8,12] 0.75(12-y)/4 area 1.5,     moment 1.5 * 28/3 = 14
    # area 29/8, moment 4/3 + 47/48 + 153/16 + 14 = 1242/48 = 207/8: centroid 207/29
    e = two_triangles(A, B, implication="product")
    assert one(e, x=7.5) == pytest.approx(207 / 29, abs=1e-12)


def test_product_implication_sum_aggregation():
    # Scaled triangles, summed: each full triangle has area 4, centroids 4 and 8:
    # (0.25*4*4 + 0.75*4*8) / (0.25*4 + 0.75*4) = (4 + 24) / 4 = 7
    e = two_triangles(A, B, implication="product", aggregation="sum")
    assert one(e, x=7.5) == pytest.approx(7, abs=1e-12)


def test_min_implication_sum_aggregation():
    # Clipped sets, summed: clipped A has top [1, 7], area 0.25 (8 + 6)/2 = 1.75, centroid 4;
    # clipped B has top [7, 9], area 0.75 (8 + 2)/2 = 3.75, centroid 8;
    # (1.75*4 + 3.75*8) / 5.5 = 37 / 5.5 = 74/11
    e = two_triangles(A, B, aggregation="sum")
    assert one(e, x=7.5) == pytest.approx(74 / 11, abs=1e-12)


def test_a_single_fully_fired_term_gives_its_centroid():
    # x = 0: only L fires (1), the set is triangle A itself: centroid (0+4+8)/3 = 4.
    e = two_triangles(A, B)
    assert one(e, x=0) == pytest.approx(4, abs=1e-12)
    # An asymmetric one: triangle(0, 0, 6) (a right triangle) has centroid (0+0+6)/3 = 2.
    e = two_triangles("triangle(0, 0, 6)", B)
    assert one(e, x=0) == pytest.approx(2, abs=1e-12)
    # trapezoid(0, 2, 4, 6): symmetric, centroid 3.  A shoulder trapezoid(0, 0, 2, 6):
    # rectangle [0,2] area 2 moment 2; triangle [2,6] area 2 moment 2*(2 + 4/3) = 20/3;
    # centroid (2 + 20/3) / 4 = 13/6
    assert one(two_triangles("trapezoid(0, 2, 4, 6)", B), x=0) == pytest.approx(3, abs=1e-12)
    assert one(two_triangles("trapezoid(0, 0, 2, 6)", B), x=0) == pytest.approx(13 / 6, abs=1e-12)


def test_out_of_range_inputs_are_clamped():
    e = two_triangles(A, B)
    # x = -5 is clamped to 0 (only A, centroid 4); x = 100 to 10 (only B, centroid 8).
    assert one(e, x=-5) == pytest.approx(4, abs=1e-12)
    assert one(e, x=100) == pytest.approx(8, abs=1e-12)
    assert e.clamp([[-5.0], [3.0], [100.0]]).tolist() == [[0.0], [3.0], [10.0]]


# ----------------------------------------------------------------- singletons and antecedents

TWO_INPUTS = """
rulebase r {{
    input x 0 .. 10 {{ partition L@0 H@10 }}
    input z 0 .. 10 {{ partition L@0 H@10 }}
    output s 0 .. 10 {{
        term LO = singleton(2)
        term HI = singleton(8)
        default 5
    }}
    inference {{ {inference} }}
{rules}
}}
"""


def singletons(rules: str, inference: str = "defuzzify = weighted_average") -> ReferenceEngine:
    return engine(TWO_INPUTS.format(rules=rules, inference=inference))


def test_weighted_average_of_singletons():
    # x = 7.5: LO fires 0.25, HI 0.75: (0.25*2 + 0.75*8) / (0.25 + 0.75) = 6.5
    e = singletons("if x is L then s is LO\nif x is H then s is HI")
    assert one(e, x=7.5, z=0) == pytest.approx(6.5, abs=1e-12)
    # centroid of singletons is the same weighted average
    e = singletons("if x is L then s is LO\nif x is H then s is HI", "defuzzify = centroid")
    assert one(e, x=7.5, z=0) == pytest.approx(6.5, abs=1e-12)


def test_min_and_versus_product_and():
    rules = "if x is H and z is H then s is HI\nif x is L then s is LO"
    # x = 7.5 (H 0.75, L 0.25), z = 5 (H 0.5)
    # min:     HI = min(0.75, 0.5) = 0.5:     (0.25*2 + 0.5*8) / 0.75 = 4.5/0.75 = 6
    # product: HI = 0.75 * 0.5 = 0.375:       (0.25*2 + 0.375*8) / 0.625 = 3.5/0.625 = 5.6
    e_min = singletons(rules, "and = min defuzzify = weighted_average")
    e_prod = singletons(rules, "and = product defuzzify = weighted_average")
    assert one(e_min, x=7.5, z=5) == pytest.approx(6, abs=1e-12)
    assert one(e_prod, x=7.5, z=5) == pytest.approx(5.6, abs=1e-12)
    assert e_min.firing([[7.5, 5]]) == pytest.approx(np.array([[0.5, 0.25]]), abs=1e-12)
    assert e_prod.firing([[7.5, 5]]) == pytest.approx(np.array([[0.375, 0.25]]), abs=1e-12)


def test_or_max_versus_probabilistic_sum():
    rules = "if x is L or z is L then s is LO\nif x is H then s is HI"
    # x = 7.5 (L 0.25, H 0.75), z = 5 (L 0.5)
    # max:  LO = 0.5                        -> (0.5*2 + 0.75*8) / 1.25 = 7/1.25 = 5.6
    # psum: LO = 0.25 + 0.5 - 0.125 = 0.625 -> (0.625*2 + 0.75*8) / 1.375 = 7.25/1.375 = 58/11
    e_max = singletons(rules)
    e_sum = singletons(rules, "or = probabilistic_sum defuzzify = weighted_average")
    assert e_max.firing([[7.5, 5]])[0] == pytest.approx([0.5, 0.75], abs=1e-12)
    assert e_sum.firing([[7.5, 5]])[0] == pytest.approx([0.625, 0.75], abs=1e-12)
    assert one(e_max, x=7.5, z=5) == pytest.approx(5.6, abs=1e-12)
    assert one(e_sum, x=7.5, z=5) == pytest.approx(58 / 11, abs=1e-12)


def test_not_and_is_not():
    e = singletons(
        "if not x is H then s is LO\n"
        "if x is not L then s is HI\n"
        "if not (x is H and z is H) then s is LO weight 0.5\n"
        "if x is not H or not z is L then s is HI\n"
    )
    # x = 7.5 (H 0.75, L 0.25), z = 2 (H 0.2, L 0.8)
    #   not H = 0.25;  not L = 0.75;  not min(0.75, 0.2) = 0.8, times weight 0.5 = 0.4;
    #   max(1 - 0.75, 1 - 0.8) = 0.25
    assert e.firing([[7.5, 2]])[0] == pytest.approx([0.25, 0.75, 0.4, 0.25], abs=1e-12)
    # max aggregation per term: LO = max(0.25, 0.4) = 0.4, HI = max(0.75, 0.25) = 0.75
    # (0.4*2 + 0.75*8) / 1.15 = 6.8 / 1.15 = 136/23
    assert one(e, x=7.5, z=2) == pytest.approx(136 / 23, abs=1e-12)


def test_rule_weights():
    # x = 7.5: LO 0.25 * 0.5 = 0.125, HI 0.75: (0.125*2 + 0.75*8) / 0.875 = 6.25/0.875 = 50/7
    e = singletons("if x is L then s is LO weight 0.5\nif x is H then s is HI")
    assert one(e, x=7.5, z=0) == pytest.approx(50 / 7, abs=1e-12)
    # weight 0: the rule never counts; only HI remains -> 8
    e = singletons("if x is L then s is LO weight 0\nif x is H then s is HI")
    assert one(e, x=7.5, z=0) == pytest.approx(8, abs=1e-12)


def test_weights_scale_area_outputs_too():
    # weight 0.5 on the B rule at x = 7.5 clips B at 0.375 instead of 0.75.
    # Separate triangles A = triangle(0,2,4) at 0.25: area 0.875, centroid 2;
    # B = triangle(6,8,10) at 0.375: top 4 - 2*0.75 = 2.5, area 0.375*(4+2.5)/2 = 1.21875, centroid 8
    # (0.875*2 + 1.21875*8) / 2.09375 = 11.5 / 2.09375 = 368/67
    e = engine("""
rulebase r {
    input x 0 .. 10 { partition L@0 H@10 }
    output y 0 .. 10 { term A = triangle(0, 2, 4) term B = triangle(6, 8, 10) default 5 }
    if x is L then y is A
    if x is H then y is B weight 0.5
}
""")
    assert one(e, x=7.5) == pytest.approx(368 / 67, abs=1e-12)


def test_singleton_sum_aggregation_counts_every_rule():
    rules = "if x is L then s is LO\nif z is L then s is LO\nif x is H then s is HI"
    # x = 7.5 (L 0.25, H 0.75), z = 5 (L 0.5)
    # max: LO = max(0.25, 0.5) = 0.5:       (0.5*2 + 0.75*8) / 1.25 = 5.6
    # sum: LO = 0.25 + 0.5 = 0.75:          (0.75*2 + 0.75*8) / 1.5 = 5
    e_max = singletons(rules)
    e_sum = singletons(rules, "aggregation = sum defuzzify = weighted_average")
    assert one(e_max, x=7.5, z=5) == pytest.approx(5.6, abs=1e-12)
    assert one(e_sum, x=7.5, z=5) == pytest.approx(5, abs=1e-12)


def test_table_rows_with_dont_cares():
    e = engine("""
rulebase r {
    input x 0 .. 10 { partition L@0 H@10 }
    input z 0 .. 10 { partition L@0 H@10 }
    output s 0 .. 10 { term LO = singleton(2) term HI = singleton(8) default 5 }
    table {
        x  z  -> s
        L  -  -> LO
        H  H  -> HI
    }
}
""")
    # x = 7.5, z = 5: LO = 0.25 (z is don't-care), HI = min(0.75, 0.5) = 0.5
    # (0.25*2 + 0.5*8) / 0.75 = 6
    assert one(e, x=7.5, z=5) == pytest.approx(6, abs=1e-12)


# ----------------------------------------------------------------- no rule fires

GAPPY = """
rulebase r {{
    input x 0 .. 10 {{ term N = triangle(0, 2, 4) term F = triangle(6, 8, 10) }}
    output y {universe} {{
        term A = {a}
        term B = {b}
        {default}
    }}
    {inference}
    if x is N then y is A
    if x is F then y is B
}}
"""


@pytest.mark.parametrize("universe, a, b, default, expected", [
    ("0 .. 10", "triangle(0, 2, 4)", "triangle(6, 8, 10)", "default 3", 3.0),
    # no default: 0 clamped into the universe
    ("0 .. 10", "triangle(0, 2, 4)", "triangle(6, 8, 10)", "", 0.0),
    ("2 .. 10", "triangle(2, 3, 4)", "triangle(6, 8, 10)", "", 2.0),
    ("-10 .. -2", "triangle(-10, -8, -6)", "triangle(-6, -4, -2)", "", -2.0),
    ("-10 .. 10", "triangle(-10, -8, -6)", "triangle(6, 8, 10)", "", 0.0),
])
@pytest.mark.parametrize("defuzzify", ["centroid", "bisector", "mean_of_maxima"])
def test_default_when_no_rule_fires(universe, a, b, default, expected, defuzzify):
    text = GAPPY.format(universe=universe, a=a, b=b, default=default,
                        inference=f"inference {{ defuzzify = {defuzzify} }}")
    program, _ = fuzzyc.loads_with_warnings(text, "t.fuzzy")
    e = ReferenceEngine(program.rulebase())
    # x = 5 lies between N (0..4) and F (6..10): nothing fires
    assert e.firing([[5.0]])[0].tolist() == [0.0, 0.0]
    assert one(e, x=5) == expected
    # and at x = 2 the A rule fires fully: the centroid/bisector/mean of maxima of a
    # symmetric triangle is its peak
    peak = float(a.split(",")[1])
    assert one(e, x=2) == pytest.approx(peak, abs=1e-12)


@pytest.mark.parametrize("default, expected", [("default 3", 3.0), ("", 0.0)])
def test_singleton_default_when_no_rule_fires(default, expected):
    text = GAPPY.format(universe="0 .. 10", a="singleton(2)", b="singleton(8)", default=default,
                        inference="inference { defuzzify = weighted_average }")
    program, _ = fuzzyc.loads_with_warnings(text, "t.fuzzy")
    e = ReferenceEngine(program.rulebase())
    assert one(e, x=5) == expected
    assert one(e, x=8) == pytest.approx(8, abs=1e-12)


# ----------------------------------------------------------------- vectorised


def test_evaluate_is_vectorised():
    e = engine("""
rulebase r {
    input x 0 .. 10 { partition L@0 M@4 H@10 }
    input z -5 .. 5 { partition N@-5 Z@0 P@5 }
    output y 0 .. 12 { term A = triangle(0, 4, 8) term B = triangle(4, 8, 12) term C = trapezoid(0, 0, 2, 5) default 6 }
    output w 0 .. 1 { partition OFF@0 ON@1 default 0 }
    if x is L and z is N then y is A, w is ON
    if x is M or z is Z then y is C
    if x is H then y is B, w is OFF
    if not z is P then w is ON weight 0.5
}
""")
    rng = np.random.default_rng(1)
    batch = np.column_stack([rng.uniform(-2, 12, 257), rng.uniform(-7, 7, 257)])
    together = e.evaluate(batch)
    assert together.shape == (257, 2)
    singly = np.array([e.evaluate(row[None, :])[0] for row in batch])
    assert np.array_equal(together, singly) or np.allclose(together, singly, rtol=0, atol=1e-12)
    by_name = [e(x=row[0], z=row[1]) for row in batch[:10]]
    assert np.allclose([[d["y"], d["w"]] for d in by_name], together[:10], rtol=0, atol=1e-12)
    # a batch larger than one chunk
    big = np.tile(batch, (20, 1))
    assert np.allclose(e.evaluate(big), np.tile(together, (20, 1)), rtol=0, atol=1e-12)


# ----------------------------------------------------------------- against brute force

# Output terms of the brute-force test: shoulders with vertical edges at the universe
# bounds, overlapping triangles and trapezoids, and one vertical edge inside (at y = 2).
BRUTE_TERMS = [
    ("T1", (0, 0, 0, 3)),     # triangle(0, 0, 3)
    ("T2", (1, 4, 4, 7)),     # triangle(1, 4, 7)
    ("T3", (3, 5, 6, 9)),     # trapezoid(3, 5, 6, 9)
    ("T4", (6, 10, 10, 10)),  # triangle(6, 10, 10)
    ("T5", (2, 2, 3, 8)),     # trapezoid(2, 2, 3, 8)
]
# rule i: if u_i is H then y is TARGET[i]; T2 is the target of two rules (max != sum)
TARGETS = ["T1", "T2", "T3", "T4", "T5", "T2"]


def brute_engine(implication: str, aggregation: str, defuzzify: str = "centroid") -> ReferenceEngine:
    inputs = "".join(f"    input u{i} 0 .. 1 {{ partition L@0 H@1 }}\n" for i in range(len(TARGETS)))
    terms = (
        "term T1 = triangle(0, 0, 3) term T2 = triangle(1, 4, 7) term T3 = trapezoid(3, 5, 6, 9) "
        "term T4 = triangle(6, 10, 10) term T5 = trapezoid(2, 2, 3, 8)"
    )
    rules = "".join(f"    if u{i} is H then y is {t}\n" for i, t in enumerate(TARGETS))
    return engine(f"""
rulebase r {{
{inputs}    output y 0 .. 10 {{ {terms} default 5 }}
    inference {{ implication = {implication} aggregation = {aggregation} defuzzify = {defuzzify} }}
{rules}}}
""")


def trapezoid_mu(y: np.ndarray, a, b, c, d) -> np.ndarray:
    """Trapezoid membership written out (no fuzzyc code)."""
    mu = np.zeros_like(y)
    mu[(y >= b) & (y <= c)] = 1.0
    if b > a:
        rise = (y > a) & (y < b)
        mu[rise] = (y[rise] - a) / (b - a)
    if d > c:
        fall = (y > c) & (y < d)
        mu[fall] = (d - y[fall]) / (d - c)
    return mu


# the aggregations whose sets stay linear (norms.LINEAR_AGGREGATIONS), integrated kink by kink:
# the capped sums' kinks include where the sum reaches 1
AGGREGATIONS = ["max", "sum", "bounded_sum", "normalized_sum"]
N_GRID = 10**6
LO, HI = 0.0, 10.0
H_STEP = (HI - LO) / N_GRID
GRID = LO + (np.arange(N_GRID) + 0.5) * H_STEP  # cell midpoints
MU = {name: trapezoid_mu(GRID, *p) for name, p in BRUTE_TERMS}


def brute_force(strengths, implication: str, aggregation: str) -> tuple[np.ndarray, float]:
    """The aggregated output set on the grid, and its midpoint-rule area."""
    sets = []
    for s, target in zip(strengths, TARGETS):
        mu = MU[target]
        sets.append(np.minimum(mu, s) if implication == "min" else mu * s)
    agg = np.maximum.reduce(sets) if aggregation == "max" else np.add.reduce(sets)
    if aggregation in ("bounded_sum", "normalized_sum"):  # min(1, sum), folded rule by rule or not
        agg = np.minimum(agg, 1.0)
    if aggregation == "probabilistic_sum":
        agg = 1.0 - np.multiply.reduce([1.0 - v for v in sets])
    return agg, agg.sum() * H_STEP


@pytest.mark.parametrize("implication", ["min", "product"])
@pytest.mark.parametrize("aggregation", AGGREGATIONS)
def test_centroid_matches_brute_force_integration(implication, aggregation):
    e = brute_engine(implication, aggregation)
    rng = np.random.default_rng(["min", "product"].index(implication) * 4 + AGGREGATIONS.index(aggregation))
    for _ in range(8):
        # a random firing situation: u_i = mu_H(u_i) is rule i's strength; some rules silent
        u = rng.uniform(0, 1, len(TARGETS)) * (rng.uniform(0, 1, len(TARGETS)) < 0.7)
        u[rng.integers(len(TARGETS))] = rng.uniform(0.3, 1)  # at least one rule fires clearly
        assert e.firing(u[None, :])[0] == pytest.approx(u, abs=1e-15)
        agg, area = brute_force(u, implication, aggregation)
        expected = (agg * GRID).sum() * H_STEP / area
        # Tolerance from the grid step h: the midpoint rule is exact on every cell where
        # the set is linear; the vertical edges (y = 0 and y = 2) fall on cell boundaries
        # (2 = 200000 h), so error comes only from the K cells holding a kink, each at most
        # S h^2 / 4 in area and 10 S h^2 / 4 in moment (S <= 2 the largest slope change,
        # K <= 60 kinks): |centroid error| <= 2 * K * 10 * S * h^2 / 4 / area, plus rounding.
        tol = 2 * 60 * 10 * 2 * H_STEP**2 / 4 / area + 1e-9
        got = e.evaluate(u[None, :])[0, 0]
        assert abs(got - expected) <= tol, (u, got, expected, tol)


@pytest.mark.parametrize("implication", ["min", "product"])
@pytest.mark.parametrize("aggregation", AGGREGATIONS)
def test_bisector_matches_brute_force_integration(implication, aggregation):
    e = brute_engine(implication, aggregation, "bisector")
    rng = np.random.default_rng(7 + len(implication) + 3 * len(aggregation))
    for _ in range(4):
        u = rng.uniform(0.2, 1, len(TARGETS))
        agg, area = brute_force(u, implication, aggregation)
        cumulative = np.cumsum(agg) * H_STEP
        k = int(np.searchsorted(cumulative, area / 2))
        # the half-area point lies in cell k: within one step of its midpoint
        expected = GRID[k]
        got = e.evaluate(u[None, :])[0, 0]
        assert abs(got - expected) <= H_STEP + 1e-9, (u, got, expected)


@pytest.mark.parametrize("implication", ["min", "product"])
@pytest.mark.parametrize("aggregation", ["bounded_sum", "normalized_sum"])
def test_maxima_of_a_capped_sum_match_brute_force(implication, aggregation):
    # T2 concluded twice at 0.6 and 0.7 (and its neighbours): the sum crosses 1 on T2's
    # edges, and min(1, sum) is 1 between the crossings, which are the plateau's ends
    u = np.array([0.3, 0.6, 0.5, 0.2, 0.4, 0.7])
    agg, _ = brute_force(u, implication, aggregation)
    top = agg >= 1.0 - 1e-12
    for defuzzify, expected in [("mean_of_maxima", GRID[top].mean()), ("smallest_of_maxima", GRID[top][0]),
                                ("largest_of_maxima", GRID[top][-1])]:
        got = brute_engine(implication, aggregation, defuzzify).evaluate(u[None, :])[0, 0]
        assert abs(got - expected) <= H_STEP + 1e-9, (defuzzify, got, expected)


@pytest.mark.parametrize("implication", ["min", "product"])
def test_maxima_of_a_probabilistic_sum_lie_at_its_kinks(implication):
    # 1 - prod(1 - v) curves between the kinks, but prod(1 - v) is log-concave there, so the
    # maxima are kinks: the reference takes them exactly (no midpoint rule), as a 10^6-cell grid
    # finds them to a cell; at 0.6 / 0.7 no plateau, at 1 / 1 T2's apex alone is highest
    for u in ([0.3, 0.6, 0.5, 0.2, 0.4, 0.7], [0.9, 1.0, 0.2, 0.6, 0.5, 1.0], [0.2, 0.35, 0.9, 0.9, 0.8, 0.3]):
        u = np.array(u)
        agg, _ = brute_force(u, implication, "probabilistic_sum")
        top = agg >= agg.max() - 1e-14  # (a peak of 1 - (1 - mu)^2 is flat to 1e-9 over 1e-4)
        for defuzzify, expected in [("mean_of_maxima", GRID[top].mean()), ("smallest_of_maxima", GRID[top][0]),
                                    ("largest_of_maxima", GRID[top][-1])]:
            e = brute_engine(implication, "probabilistic_sum", defuzzify)
            got = e.evaluate(u[None, :])[0, 0]
            assert abs(got - expected) <= 2 * H_STEP + 1e-9, (u, defuzzify, got, expected)
