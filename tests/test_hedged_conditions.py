"""Hedges in conditions cost no tables: `if d is very far` hedges far's degree at run time.

A hedged condition tests a term of its own, after the input's fuzzified terms, whose degree
is the hedges' integer arithmetic (that of hedged conclusions, ir: hedges) on its base
term's Q15 degree (ir: fuzzify, hedged).  The input keeps its fuzzifier: a strong partition
stays a segment table, triangles and trapezoids keep their corners, curved terms their
degree table.  Hand-made bases with every hedge and a chain on each kind of fuzzifier, under
min and product AND, negated and in an `or`: C = Python, within 0.5% of the range at
verify's points, and the hedges add only their own small table to the ROM (a degree table
at every raw input, 7-30 KB an input, before)."""

from __future__ import annotations

import pytest

import fuzzyc
from fuzzyc import build, ir

from conftest import compiled_and_verified

INPUTS = {
    # a strong partition (segment table), triangles overlapping freely (corners), gaussians (table)
    "chain": "partition lo@0 mid@5 hi@10",
    "corners": "term lo = triangle(0, 0, 6)  term mid = triangle(2, 5, 8)  term hi = trapezoid(4, 8, 10, 10)",
    "table": "term lo = gaussian(0, 2)  term mid = gaussian(5, 2)  term hi = gaussian(10, 2)",
}


def base(kind: str, settings: str, hedges: bool = True) -> str:
    """Input a of the given fuzzifier kind, input b a strong partition; a centroid
    output.  With `hedges`, the conditions hedge a (every hedge, a chain, negated,
    inside an `or`); without, the same rules unhedged (the ROM baseline)."""
    def h(words: str) -> str:
        return words + " " if hedges else ""

    return f"""rulebase h {{
    inference {{ {settings}  implication = min  aggregation = max  defuzzify = centroid }}
    input a 0 .. 10 {{ {INPUTS[kind]} }}
    input b 0 .. 10 {{ partition lo@0 hi@10 }}
    output y 0 .. 10 {{ term lo = triangle(0, 2, 5)  term mid = triangle(2, 5, 8)  term hi = triangle(5, 8, 10)
                        default 5 }}
    if a is {h("very")}lo and b is lo then y is lo
    if a is {h("somewhat")}mid and b is lo then y is mid
    if a is {h("extremely")}hi then y is hi
    if a is {h("seldom")}mid and b is hi then y is hi
    if a is {h("very somewhat")}lo and b is hi then y is mid
    if a is not {h("very")}hi and b is hi then y is lo
    if a is {h("extremely")}lo or b is hi then y is mid weight 0.5
}}
"""


@pytest.mark.parametrize("kind", sorted(INPUTS))
@pytest.mark.parametrize("settings", ["and = min  or = max", "and = product  or = probabilistic_sum"])
def test_hedged_conditions_compile_exactly_and_keep_the_fuzzifier(kind, settings):
    controller, report = compiled_and_verified(base(kind, settings), samples=400)
    assert controller.strategy == "rules"
    a = controller.inputs[0]
    assert a.terms[a.base_terms:] == ("very lo", "somewhat mid", "extremely hi", "seldom mid", "very somewhat lo",
                                      "very hi", "extremely lo")
    assert {"chain": a.chain, "corners": a.trapezoids, "table": a.table}[kind] is not None
    codes = ir.HEDGE_CODES  # innermost (last written) in the lowest bits
    assert a.hedged[4] == (0, (codes["somewhat"], codes["very"]))
    assert report.mismatch_count == 0
    assert report.errors[0].max_percent < 0.5, report.errors[0]
    plain = _lowered(base(kind, settings, hedges=False))
    # the hedged terms' own table and mask rows, and the hedge arithmetic's code
    assert controller.sizes.rom - plain.sizes.rom < 64


def _lowered(text: str) -> ir.Controller:
    [(_, controller)] = build.controllers(fuzzyc.loads(text, "t.fuzzy"), None, strategy="rules")
    return controller


WEIGHTED = """rulebase w {{
    input a 0 .. 10 {{ partition lo@0 hi@10 }}
    output z 0 .. 10 {{ defuzzify = weighted_sum  term lo = singleton(1)  term hi = singleton(9)  default 5 }}
    if a is {hedge} lo then z is lo
    if a is hi then z is hi
}}
"""


def test_weighted_sum_takes_very_and_refuses_a_hedge_that_raises_a_strength():
    assert _lowered(WEIGHTED.format(hedge="very")).outputs[0].method == "weighted_sum"
    with pytest.raises(Exception, match="'a is somewhat lo' can raise"):
        _lowered(WEIGHTED.format(hedge="somewhat"))


def test_six_hedges_on_a_condition_take_a_control_surface_saying_why():
    text = WEIGHTED.format(hedge="very very very very very very").replace("weighted_sum", "weighted_average")
    [(_, controller)] = build.controllers(fuzzyc.loads(text, "t.fuzzy"), None)
    assert controller.strategy == "surface"
    assert "'a is very very very very very very lo' has 6 hedges" in controller.why


TWICE = """rulebase twice {
    input x 0 .. 10 { partition NB@0 NS@2.5 Z@5 PS@7.5 PB@10 }
    input z 0 .. 10 { partition lo@0 hi@10 }
    output y 0 .. 10 { term lo = triangle(0, 0, 5)  term mid = triangle(2, 5, 8)  term hi = triangle(5, 10, 10)
                       default 5 }
    if z is hi and (x is not NB) and (x is not NS) then y is hi
    if z is lo and x is not PB and x is not PS then y is lo
    if x is Z and x is not very NS and z is lo then y is mid
    if (x is PS or x is Z) and z is hi then y is mid
}
"""


def test_a_condition_testing_one_input_twice_combines_its_literals_under_min():
    # jFuzzyLogic's ip2.fcl: `phi IS PB AND (dphidt IS NOT NB) AND (dphidt IS NOT NS)`
    controller, report = compiled_and_verified(TWICE, samples=400)
    assert controller.strategy == "rules"
    x = controller.inputs[0]
    assert x.terms[x.base_terms:] == ("very NS", "not NB and not NS", "not PB and not PS", "Z and not very NS")
    assert x.combined == ((0 | ir.NEGATED, 1 | ir.NEGATED), (4 | ir.NEGATED, 3 | ir.NEGATED), (2, 5 | ir.NEGATED))
    # an all-negated combined term passes where no term of x is active (idle); the third needs Z
    idle = controller.idle[0][0]
    assert idle & 0b11 == 0b11 and not idle & 0b100 and controller.masks[0][2][0] & 0b100
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.5, report.errors[0]
