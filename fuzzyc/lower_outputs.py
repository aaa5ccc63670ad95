"""An output's IR under the rules strategy: the method that computes it, with its tables.

Point outputs (singletons, linear terms, formulas affine in the inputs) take the weighted
average or the weighted sum; the centre of sums of trapezoids is exact (the clipped terms'
polynomials rule by rule, or a weighted average of the terms' centroids under product
implication); the maxima and bisector of trapezoids are exact where `lower_maxima` and
`lower_bisector` apply; a max-min (or max-product, disjoint terms) centroid of trapezoids is
exact (`lower_centroid`); every other area output is sampled (`lower_sampled`), and so, before
all of them, is a centroid on MATLAB's grid (`sampling = matlab`: evalfis's N points define the
set, of which the exact centroid is the grid's own error away).  `_output` chooses in that
order and says why (`Output.why`); where none applies, OutputUnsupported says
why, which the driver (`lower._lower_rules`) turns into its refusal of the rules strategy.
The levels' formats and folds, which depend on the rules too, stay with the driver.
"""

from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction

import numpy as np

from . import expression, ir, model, terms
from .lower_bisector import applies as bisector_applies
from .lower_bisector import bisector_output
from .lower_bisector import why_not as bisector_why_not
from .lower_centroid import INT31, PolynomialUnsupported, area_scale, centroid_output, fits_int32, term_polynomial
from .lower_fuzzify import _trapezoid_corners
from .lower_grid import _raw_bounds, _step
from .lower_maxima import MAXIMA, TRAPEZOID_SHAPES, maxima_output
from .lower_maxima import applies as maxima_applies
from .lower_maxima import why_not as maxima_why_not
from .lower_sampled import SamplingUnsupported, on_matlab_grid, sampled_output


class OutputUnsupported(Exception):
    """The rules strategy has no method for this output; says why."""


def _coordinate(var: model.Variable, y: float) -> float:
    return (y - var.lo) / (var.hi - var.lo)


def _output(rb: model.RuleBase, var: model.Variable, index: int) -> ir.Output:
    lo, hi = _raw_bounds(var)
    if hi - lo > ir.RATIO_ONE // 2 - 1:
        raise OutputUnsupported(f"output '{var.name}' spans more than 32767 raw units")
    step = _step(var)
    common = dict(name=var.name, index=index, raw_lo=lo, raw_hi=hi, step_num=step.numerator,
                  step_den=step.denominator, unit=var.unit, terms=tuple(t.name for t in var.terms),
                  default_raw=round(Fraction(repr(var.fallback)) / step))
    inf = rb.inference_for(var)
    if inf.defuzzify == "tsukamoto":
        raise OutputUnsupported(f"output '{var.name}' is defuzzified by tsukamoto, which only a control surface "
                                "tabulates")
    if var.terms[0].is_point and inf.defuzzify in MAXIMA + ("bisector",):
        raise OutputUnsupported(f"point output '{var.name}' is defuzzified by {inf.defuzzify}, which only a control "
                                "surface tabulates")
    var = _formulas_as_linear(rb, var)
    formulas = [t.name for t in var.terms if t.shape == "formula"]
    if formulas:
        raise OutputUnsupported(f"output '{var.name}' has formula terms ({', '.join(formulas)}), which only a control "
                                "surface tabulates")
    if var.terms[0].is_point and inf.aggregation not in ("max", "sum"):
        raise OutputUnsupported(f"point output '{var.name}' aggregates by {inf.aggregation}; the rules strategy "
                                "takes max or sum")
    if var.terms[0].is_point and inf.defuzzify == "weighted_sum":
        raw = [round(Fraction(repr(t.params[0])) / step) for t in var.terms]
        # the strengths of distinct conjunctive rules over partitions of unity sum to
        # at most 2^inputs, so shifting each level by inputs + 1 keeps the sum in int32
        return ir.Output(**common, method="weighted_sum", positions=tuple(raw),
                         weight_shift=len(rb.inputs) + 1, linear=_linear(rb, var, "raw"),
                         why="weighted sum of the terms' points")
    if var.terms[0].is_point:
        k = max(0, math.ceil(math.log2(len(var.terms))))
        positions = tuple(round(_coordinate(var, t.params[0]) * (1 << ir.COORD_BITS)) for t in var.terms)
        return ir.Output(**common, method="singletons", positions=positions, weight_shift=k,
                         ratio_shift=2 + k, linear=_linear(rb, var, "coordinate"),
                         why="weighted average of the terms' points")
    if on_matlab_grid(inf):  # its N points define the set: sampled there
        try:
            return replace(sampled_output(rb, var, common), why=f"MATLAB's centroid on its {inf.resolution} points "
                           "from lo to hi (sampling = matlab), as evalfis computes it")
        except SamplingUnsupported:
            pass  # (the exact centroid below, within the grid's own error of it)
    if (inf.aggregation, inf.defuzzify) == ("sum", "centroid") and inf.implication in ("min", "bounded_difference") \
            and all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        shapes = _shapes(var)
        scale = area_scale(shapes)
        polys = tuple(term_polynomial(s, inf.implication, scale) for s in shapes)
        if inf.implication == "min":
            return ir.Output(**common, method="centroid", polys=polys, sample_aggregation="sum",
                             why="exact centre of sums: the clipped terms' area and moment polynomials, rule by rule")
        # (not at `resolution = N`: there the N midpoints define the set, and a sliver thinner
        # than their spacing is nothing to them; the sampled method takes exactly those points)
        if inf.resolution is None and fits_int32(polys, ()):
            return ir.Output(**common, method="centroid", polys=polys, sample_aggregation="sum",
                             implication="bounded_difference",
                             why="exact centre of sums: the bounded differences' area and moment polynomials, "
                                 "rule by rule")
    if (inf.aggregation, inf.implication, inf.defuzzify) == ("sum", "product", "centroid") \
            and all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return _centre_of_sums(var, common)
    if maxima_applies(rb, var):
        return maxima_output(rb, var, common, _shapes(var))
    if bisector_applies(rb, var):
        return bisector_output(rb, var, common, _shapes(var))
    try:
        return _polynomial_output(var, common, inf)
    except OutputUnsupported as reason:
        because = maxima_why_not(rb, var) if inf.defuzzify in MAXIMA \
            else bisector_why_not(rb, var) if inf.defuzzify == "bisector" \
            else f"the exact polynomial centroid does not apply: {reason}"
        try:
            return _below_one(rb, var, replace(sampled_output(rb, var, common), why=because))
        except SamplingUnsupported as why:
            raise OutputUnsupported(str(why)) from None


def _below_one(rb: model.RuleBase, var: model.Variable, output: ir.Output) -> ir.Output:
    """A sampled centroid of bounded differences under a bounded or normalized sum, with
    the bounded differences' centre of sums beside its samples (ir: sampled, below one):
    where the rules' strengths sum to at most 1, min(1, sum of the sets) is their sum
    (each set is at most its strength), whose centroid the polynomials give exactly; there
    thin rules imply slivers narrower than a cell, which the midpoints miss (random full
    seed 38: two rules at 0.00243 on triangle(0, 2.57, 25.03), a sliver on 2.564 .. 2.625
    between the midpoints 2.441 and 2.637).  Where they sum to more, some rule fires at
    more than 1 / (the rules concluding the output), and the samples take it."""
    inf = rb.inference_for(var)
    if (inf.implication, inf.defuzzify) != ("bounded_difference", "centroid") \
            or inf.aggregation not in ("bounded_sum", "normalized_sum") or inf.resolution is not None \
            or not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return output
    shapes = _shapes(var)
    polys = tuple(term_polynomial(s, "bounded_difference", area_scale(shapes)) for s in shapes)
    if not fits_int32(polys, ()):
        return output
    return replace(output, polys=polys, below_one=True,
                   why=output.why + "; where the strengths sum to at most 1, the exact centre of sums of the "
                                    "bounded differences")


def _centre_of_sums(var: model.Variable, common: dict) -> ir.Output:
    """Sum aggregation of product-implied sets: the set is the sum over terms of level
    times degree, so its centroid is the weighted average of the terms' own centroids,
    each weighted by level times the term's area (the centre of sums): a singletons
    output whose levels are first scaled by each term's relative area."""
    areas, centres = [], []
    for t in var.terms:
        xs, ms = terms.polyline(t.shape, t.params)  # (inside the universe: the checker sees to it)
        x, m = np.concatenate([xs[:1], xs, xs[-1:]]), np.concatenate([[0.0], ms, [0.0]])  # vertical ends too
        width = np.diff(x)
        area = float((width * (m[:-1] + m[1:]) / 2).sum())
        moment = float((width / 6 * (m[:-1] * (2 * x[:-1] + x[1:]) + m[1:] * (x[:-1] + 2 * x[1:]))).sum())
        areas.append(area)
        centres.append(moment / area if area > 0 else var.lo)
    if max(areas) <= 0:
        raise OutputUnsupported(f"output '{var.name}' has no term with an area")
    k = max(0, math.ceil(math.log2(len(var.terms))))
    positions = tuple(round(_coordinate(var, c) * (1 << ir.COORD_BITS)) for c in centres)
    return ir.Output(**common, method="singletons", positions=positions, weight_shift=k, ratio_shift=2 + k,
                     term_weights=tuple(round(a / max(areas) * ir.ONE) for a in areas),
                     why="exact centre of sums: the terms' centroids weighted by level times area")


def _polynomial_output(var: model.Variable, common: dict, inf: model.Inference) -> ir.Output:
    """The exact centroid of max-min (or max-product on disjoint terms) clipped
    trapezoids (`lower_centroid`); OutputUnsupported (the output is sampled instead) where
    terms are curved or another inference is asked."""
    curved = [t.name for t in var.terms if t.shape not in TRAPEZOID_SHAPES]
    if curved:
        raise OutputUnsupported(f"the terms {', '.join(curved)} are not triangles, trapezoids or rectangles")
    # (with `resolution = N` too: the exact centroid computed here differs from the
    # midpoint rule at N points by that rule's own error, far below one raw step,
    # and verify measures the compiled output against the midpoint rule itself)
    if (inf.aggregation, inf.defuzzify) != ("max", "centroid"):
        raise OutputUnsupported(f"the polynomial centroid needs max aggregation and centroid "
                                f"(it has {inf.aggregation}, {inf.defuzzify})")
    if inf.implication not in ("min", "product"):
        raise OutputUnsupported(f"implication = {inf.implication}")
    try:
        return centroid_output([t.name for t in var.terms], _shapes(var), inf.implication, common)
    except PolynomialUnsupported as reason:
        raise OutputUnsupported(f"output '{var.name}': {reason}") from None


def _shapes(var: model.Variable) -> list[tuple[float, float, float, float]]:
    """Each trapezoid-family term's corners a, b, c, d as coordinates (0 .. 1 over the universe)."""
    return [tuple(_coordinate(var, p) for p in _trapezoid_corners(t)) for t in var.terms]


def _formulas_as_linear(rb: model.RuleBase, var: model.Variable) -> model.Variable:
    """The output with its formula terms as linear terms where every one is affine in
    the inputs (jFuzzyLogic's `FUNCTION (AC * 0.1)`, fuzzylite's Function `2*x + 1`)
    and stays in the output's universe over the inputs' (as the checker demands of a
    linear term); else unchanged, and the formulas take a control surface.  The
    reference engine still evaluates the formulas, so verify measures the two alike."""
    if not any(t.shape == "formula" for t in var.terms):
        return var
    names = {inp.name for inp in rb.inputs}
    universes = {inp.name: (inp.lo, inp.hi) for inp in rb.inputs}
    slack = 1e-9 * (var.hi - var.lo)
    linear = []
    for t in var.terms:
        if t.shape == "formula":
            form = expression.affine(expression.parse(t.formula))
            if form is None or not form[1].keys() <= names:
                return var
            constant, slopes = form
            t = replace(t, shape="linear", params=(constant,), formula=None,
                        coefficients=tuple((n, c) for n, c in sorted(slopes.items()) if c != 0.0))
            low, high = t.extent(universes)
            if low < var.lo - slack or high > var.hi + slack:
                return var
        linear.append(t)
    return replace(var, terms=tuple(linear))


def _linear(rb: model.RuleBase, var: model.Variable, unit: str) -> tuple[tuple[int, ...], ...]:
    """Linear terms: per term (A, B_1 .. B_n) with position = ASR(A + sum B_j g_j +
    2^(LINEAR_SHIFT - 1), LINEAR_SHIFT), g_j the offset of input j's clamped raw value,
    in Q14 coordinates (unit "coordinate", weighted average) or output raw units
    (unit "raw", weighted sum).  Empty when every term is a singleton."""
    if not any(t.shape == "linear" for t in var.terms):
        return ()
    step = _step(var)
    if unit == "coordinate":
        scale, offset = Fraction(1 << ir.COORD_BITS) / (Fraction(repr(var.hi)) - Fraction(repr(var.lo))), \
            Fraction(repr(var.lo))
    else:
        scale, offset = 1 / step, Fraction(0)
    one = 1 << ir.LINEAR_SHIFT
    rows = []
    for t in var.terms:
        c = dict(t.coefficients)
        constant = Fraction(repr(t.params[0])) - offset
        slopes = []
        for inp in rb.inputs:
            cj = Fraction(repr(c.get(inp.name, 0.0)))
            constant += cj * _step(inp) * _raw_bounds(inp)[0]
            slopes.append(round(cj * _step(inp) * scale * one))
        rows.append((round(constant * scale * one), *slopes))
    # every partial sum A + B_1 g_1 + ... stays in int32 (the order the templates add in)
    spans = [_raw_bounds(inp)[1] - _raw_bounds(inp)[0] for inp in rb.inputs]
    for t, row in zip(var.terms, rows):
        if abs(row[0]) + sum(abs(b) * g for b, g in zip(row[1:], spans)) + one > INT31:
            raise OutputUnsupported(f"linear term '{t.name}' of '{var.name}' overflows the int32 sum of its "
                                    "position; narrow the inputs' universes or coarsen their steps")
    return tuple(rows)
