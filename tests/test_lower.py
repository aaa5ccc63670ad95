"""Lowering to the fixed-point IR: tables, polynomials, strategy choice."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir
from fuzzyc.lower import lower
from fuzzyc.lower_grid import _physical, _raw_bounds
from fuzzyc.reference import _clipped, _corners

from conftest import RULEBASE_FILES, compiled_and_verified

# (file, rule base) of every rule base in rules/
RULEBASES = [(p, rb.name) for p in RULEBASE_FILES for rb in fuzzyc.load(p).rulebases]
RULES = RULEBASES

TWO_INPUTS = """\
rulebase two {
    input x 0 .. 10 { partition A@0 B@4 C@10 }
    input y -5 .. 5 { step 0.01 partition N@-5 Z@0 P@5 }
    output u 0 .. 1 { partition L@0 M@0.5 H@1 default 0.5 }
    if x is A and y is not N then u is L weight 0.5
    if x is B or y is P then u is M
    if x is C and y is N then u is H
}
"""


def _lowered(text: str, **options) -> tuple[fuzzyc.model.RuleBase, ir.Controller]:
    program = fuzzyc.loads(text, "t.fuzzy")
    rb = program.rulebase()
    return rb, lower(rb, program.path, program.source, **options)


def _positions(chain: ir.Chain, g: np.ndarray, terms: int) -> np.ndarray:
    """The chain fuzzifier exactly as ir documents it."""
    cells, starts = np.array(chain.cells), np.array(chain.starts)
    bases, slopes = np.array(chain.bases), np.array(chain.slopes)
    seg = cells[g >> chain.shift]
    later = np.minimum(seg + 1, len(starts) - 1)
    seg = np.where((seg + 1 < len(starts)) & (g >= starts[later]), seg + 1, seg)
    return np.minimum(bases[seg] + (((g - starts[seg]) * slopes[seg] + 32768) >> 16), (terms - 1) << chain.frac_bits)


def _load(path, name):
    program = fuzzyc.load(path)
    rb = program.rulebase(name)
    return rb, lower(rb, program.path, program.source)


@pytest.mark.parametrize("path, name", RULEBASES, ids=lambda v: getattr(v, "stem", v))
def test_segment_tables_give_every_degree_within_one_step(path, name):
    rb, controller = _load(path, name)
    for var, inp in zip(rb.inputs, controller.inputs):
        if inp.chain is None:
            continue  # a B-spline: see the table tests
        lo, hi = _raw_bounds(var)
        g = np.arange(hi - lo + 1)
        position = _positions(inp.chain, g, len(var.terms)) / (1 << inp.chain.frac_bits)
        exact = sum(t * term.membership(_physical(var, lo + g)) for t, term in enumerate(var.terms))
        # one unit of the last place, and the slope's rounding across a segment
        assert np.abs(position - exact).max() <= 2.0 / (1 << inp.chain.frac_bits)
        assert len(inp.chain.cells) <= (hi - lo) // 16 + 1  # the shift keeps the table small


@pytest.mark.parametrize("path, name", RULEBASES, ids=lambda v: getattr(v, "stem", v))
def test_degrees_are_exact_at_every_peak_and_bound(path, name):
    """A neighbour's degree of one LSB where it should be 0 would let a weakly
    firing rule pull the centroid when the other rules fire weakly too."""
    rb, controller = _load(path, name)
    for var, inp in zip(rb.inputs, controller.inputs):
        if inp.chain is None:
            continue
        lo, hi = _raw_bounds(var)
        for k, term in enumerate(var.terms):
            g = np.array([round(term.peak / var.resolution) - lo])
            assert _positions(inp.chain, g, len(var.terms))[0] == k << inp.chain.frac_bits
        top = _positions(inp.chain, np.array([hi - lo]), len(var.terms))[0]
        assert top == (len(var.terms) - 1) << inp.chain.frac_bits or var.terms[-1].peak < var.hi


@pytest.mark.parametrize("path, name", RULEBASES, ids=lambda v: getattr(v, "stem", v))
def test_area_polynomials_match_the_closed_form(path, name):
    rb, controller = _load(path, name)
    h = np.arange(0, ir.ONE + 1, 97, dtype=np.int64)
    for var, out in zip(rb.outputs, controller.outputs):
        width = var.hi - var.lo
        for term, poly in zip(var.terms, out.polys):
            area = (poly.g0 - ((poly.g1 * h) >> 15)) * h / 2.0 ** 29
            inner = poly.p1 + ((poly.p2 * h) >> 15)
            moment = (poly.p0 + ((inner * h) >> 15)) * h / 2.0 ** 29
            normalised = [(c - var.lo) / width for c in _corners(term)]
            exact_area, exact_moment = _clipped(normalised, h / ir.ONE)
            assert np.abs(area - exact_area).max() < 4e-4
            assert np.abs(moment - exact_moment).max() < 4e-4


def test_paper_rule_bases_take_the_rules_strategy():
    for path, name in RULEBASES:
        _, controller = _load(path, name)
        assert controller.strategy == "rules"
        # the learned B-spline path tracker's order-3 inputs d and a take interpolated degree
        # tables of about 4.5 KB each; the paper's transcriptions fit in 4 KiB
        assert controller.sizes.rom < (10240 if name == "path_tracking_bspline" else 4096), (name, controller.sizes)


def test_bspline_inputs_get_a_degree_table_within_tolerance():
    from fuzzyc.lower_fuzzify import TABLE_TOLERANCE, _table_degrees

    rb, controller = _load(next(p for p in RULEBASE_FILES if p.stem == "contour_tracking_bspline"),
                           "contour_tracking_bspline")
    for var, inp in zip(rb.inputs, controller.inputs):
        assert inp.chain is None and inp.table.width == 4  # order 3: three non-zero, one more for the cell
        lo, hi = _raw_bounds(var)
        g = np.arange(hi - lo + 1)
        exact = np.stack([t.membership(_physical(var, lo + g)) for t in var.terms])
        assert np.abs(_table_degrees(inp.table, g, len(var.terms)) / ir.ONE - exact).max() <= TABLE_TOLERANCE
    assert [o.method for o in controller.outputs] == ["weighted_sum", "weighted_sum"]


def test_or_splits_into_one_ir_rule_per_alternative_and_not_becomes_a_literal():
    rb, controller = _lowered(TWO_INPUTS)
    assert len(rb.rules) == 3 and len(controller.rules) == 4
    first = controller.rules[0]
    assert first.literals == (0, ir.NEGATED | 0) and first.weight == ir.ONE // 2
    assert {r.literals for r in controller.rules[1:3]} == {(1, ir.DONT_CARE), (ir.DONT_CARE, 2)}


def test_masks_hold_the_rules_each_term_can_fire():
    _, controller = _lowered(TWO_INPUTS)
    x_masks = controller.masks[0]
    # x is A: rule 0, and the alternative of rule 1 that does not test x
    assert x_masks[0] == (0b0101,)
    # y terms: rule 0's literal is negated, so every y term may fire it
    assert all(words[0] & 1 for words in controller.masks[1])


def test_non_partition_triangles_fuzzify_from_their_corners():
    text = TWO_INPUTS.replace("partition A@0 B@4 C@10", "term A = triangle(0, 0, 5) term B = triangle(2, 5, 8) "
                                                        "term C = triangle(5, 10, 10)")
    rb, controller = _lowered(text)
    assert controller.strategy == "rules"
    x = controller.inputs[0]
    assert x.chain is None and x.table is None
    scale = 1 << x.trapezoids.shift  # raw offsets: 1000 steps of 0.01
    assert x.trapezoids.corners[1] == (200 * scale, 500 * scale, 500 * scale, 800 * scale)
    assert 1000 * scale < 1 << 15 <= 2000 * scale
    _, report = compiled_and_verified(text, samples=2000)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.2


def _curved_input(sigma: float):
    text = TWO_INPUTS.replace("partition A@0 B@4 C@10", f"term A = gaussian(0, {sigma}) term B = gaussian(5, {sigma}) "
                                                        f"term C = gaussian(10, {sigma})")
    rb, controller = _lowered(text)
    x = controller.inputs[0]
    assert x.chain is None and x.trapezoids is None and x.table is not None
    lo, hi = _raw_bounds(rb.inputs[0])
    g = np.arange(hi - lo + 1)
    exact = np.stack([t.membership(_physical(rb.inputs[0], lo + g)) for t in rb.inputs[0].terms])
    return x.table, g, exact


def test_a_curved_input_gets_an_interpolated_degree_table():
    from fuzzyc.lower_fuzzify import TABLE_TOLERANCE, _table_degrees

    table, g, exact = _curved_input(4)  # no term below 0.04: Q15 degrees
    assert not table.log
    assert np.abs(_table_degrees(table, g, 3) / ir.ONE - exact).max() <= TABLE_TOLERANCE


def test_a_thinly_covering_curved_input_gets_a_log_table():
    """Gaussians of width 2 fall to 4e-6 across the universe, where Q15 has nothing left: the
    table holds -log2 of the degrees, which come out wide (Q30) and exact relative to themselves."""
    from fuzzyc.lower_log import LOG_FLOOR, LOG_TOLERANCE, log_table_degrees

    table, g, exact = _curved_input(2)
    assert table.log
    wide = log_table_degrees(table, g, 3) / 2.0 ** 30
    deep = exact >= LOG_FLOOR
    assert exact.min() < 1e-5 and deep.all()
    assert np.all(np.abs(wide - exact) <= LOG_TOLERANCE * exact + 2.0 ** -30)


def test_rom_budget_bounds_the_surface():
    _, small = _lowered(TWO_INPUTS, strategy="surface", rom_budget=600)
    _, large = _lowered(TWO_INPUTS, strategy="surface", rom_budget=6000)
    assert small.sizes.rom <= 600 < large.sizes.rom <= 6000
    assert all(i.points >= 2 for i in small.inputs)
    with pytest.raises(fuzzyc.CompileError, match="ROM budget"):
        _lowered(TWO_INPUTS, strategy="surface", rom_budget=4)  # a 2 x 2 grid needs 8


def test_auto_takes_the_surface_when_rules_exceed_the_budget():
    _, rules = _lowered(TWO_INPUTS)
    _, chosen = _lowered(TWO_INPUTS, rom_budget=rules.sizes.rom - 1)
    assert rules.strategy == "rules" and chosen.strategy == "surface"


def test_three_overlapping_nested_output_terms_get_the_exact_centroid():
    # M and H both lie under L's and each other's span: every pair and the triple overlap
    text = TWO_INPUTS.replace("partition L@0 M@0.5 H@1", "term L = triangle(0, 0, 1) term M = triangle(0, 0.5, 1) "
                                                         "term H = triangle(0, 1, 1)")
    _, c = _lowered(text, strategy="rules")
    out = c.outputs[0]
    assert out.method == "centroid" and "up to 3 deep" in out.why
    assert {r.members for r in out.overlaps} == {(0, 1), (0, 2), (1, 2), (0, 1, 2)}
    assert {r.sign for r in out.overlaps if len(r.members) == 3} == {1}
    _, report = compiled_and_verified(text, samples=2000)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.1


def test_a_c_keyword_cannot_name_a_rule_base():
    with pytest.raises(fuzzyc.CompileError, match="C keyword"):
        _lowered(TWO_INPUTS.replace("rulebase two", "rulebase static"))


def test_raw_units_follow_the_step():
    rb, controller = _lowered(TWO_INPUTS)
    x, y = controller.inputs
    assert (x.raw_lo, x.raw_hi, x.step_num, x.step_den) == (0, 1000, 1, 100)  # default: 1000 steps
    assert (y.raw_lo, y.raw_hi, y.step_num, y.step_den) == (-500, 500, 1, 100)  # declared step 0.01
    assert controller.outputs[0].default_raw == 500


HEDGED = """rulebase h {
    input d 0 .. 100 mm { partition near@0 mid@50 far@100 }
    input a -90 .. 90 deg { partition L@-90 Z@0 R@90 }
    output s -10 .. 10 { partition neg@-10 zero@0 pos@10 default 0 }
    if d is very near and a is not somewhat L then s is neg
    if d is mid or a is extremely R then s is zero
    if d is far then s is pos
    if d is any and a is seldom Z then s is zero weight 0.5
    if a is not any then s is pos
}
"""


def test_hedged_conditions_hedge_their_base_terms_at_run_time():
    rb, c = _lowered(HEDGED)
    assert c.strategy == "rules"
    assert c.inputs[0].terms == ("near", "mid", "far", "very near")
    assert c.inputs[1].terms == ("L", "Z", "R", "somewhat L", "extremely R", "seldom Z")
    codes = ir.HEDGE_CODES
    assert c.inputs[0].hedged == ((0, (codes["very"],)),)
    assert c.inputs[1].hedged == ((0, (codes["somewhat"],)), (2, (codes["extremely"],)), (1, (codes["seldom"],)))
    assert c.inputs[0].chain is not None and c.inputs[1].chain is not None  # still strong partitions
    # a hedged term's rules are in its base term's mask; its own row is empty
    assert c.masks[0][3] == (0,) and c.masks[0][0][0] & 1
    # `d is any` is a don't-care, `a is not any` never fires: no IR rule
    assert [r.line for r in c.rules] == [5, 6, 6, 7, 8]
    assert c.rules[-1].literals[0] == ir.DONT_CARE
    _, report = compiled_and_verified(HEDGED, samples=2000)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.2


def test_an_inputs_terms_are_laid_out_base_then_hedged_then_combined():
    # ir.Input states the layout once; lower's masks and both backends' slots read it
    inp = ir.Input("x", 0, 0, 10, 1, 1, None, ("A", "B", "C", "very A", "A and not C", "B and C"), None, 0,
                   hedged=((0, (ir.HEDGE_CODES["very"],)),), combined=((0, 2 | ir.NEGATED), (1, 2)))
    assert [inp.first_slot(kind) for kind in ("base", "hedged", "combined")] == [0, 3, 4]
    assert [inp.term_kind(slot) for slot in range(6)] == [
        ("base", 0), ("base", 1), ("base", 2), ("hedged", 0), ("combined", 0), ("combined", 1)]
    plain = ir.Input("y", 1, 0, 10, 1, 1, None, ("A", "B", "A and B"), None, 0, combined=((0, 1),))
    assert plain.first_slot("hedged") == plain.first_slot("combined") == 2 and plain.term_kind(2) == ("combined", 0)


NARROW = """rulebase narrow {
    input x -2 .. 2 { term left = triangle(-2, -2, 0)  term ok = triangle(-0.1, 0, 0.1)  term right = triangle(0, 2, 2) }
    output force -101 .. 101 {
        term left = triangle(-101, -100, -99)  term zero = triangle(-1, 0, 1)  term right = triangle(99, 100, 101)
        default 0
    }
    if x is left then force is right
    if x is ok then force is zero
    if x is right then force is left
}
"""


def test_narrow_output_terms_keep_the_bits_their_centroid_needs():
    # three terms 2 wide in 202 (jFuzzyLogic's block.fcl): their polynomials take 5 more
    # bits (ir: centroid, scale), where 162 steps of Q14 put the centroid 0.7% off
    _, c = _lowered(NARROW)
    assert c.outputs[0].method == "centroid"
    assert c.outputs[0].polys[0].g0 == round(2 / 202 * (1 << (ir.COORD_BITS + 5)))
    _, report = compiled_and_verified(NARROW)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.1, report.errors[0]


TWICE = """rulebase twice {{
    inference {{ and = {and_} }}
    input x 0 .. 10 {{ partition lo@0 hi@10 }}
    input z 0 .. 10 {{ partition lo@0 hi@10 }}
    output y 0 .. 10 {{ term lo = triangle(0, 0, 5)  term hi = triangle(5, 10, 10)  default 5 }}
    if x is lo and z is lo and x is lo then y is lo
    if x is hi then y is hi
}}
"""


def test_one_test_twice_is_one_literal_under_min_and_an_expression_under_product():
    # min(d, d) = d; under a product the rule's strength is d^2 z, which one literal cannot
    # give: its condition is evaluated as an expression (ir: strength, condition)
    _, c = _lowered(TWICE.format(and_="min"))
    assert c.strategy == "rules" and c.rules[0].literals == (0, 0) and not c.rules[0].condition
    c, report = compiled_and_verified(TWICE.format(and_="product"), samples=300)
    assert c.strategy == "rules" and c.rules[0].literals == (ir.DONT_CARE,) * 2
    assert c.rules[0].condition == (0, 256, ir.COND_AND, 0, ir.COND_AND)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.5, report.errors
