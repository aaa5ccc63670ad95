"""Mean, smallest and largest of maxima of trapezoid terms, exact (ir: maxima).

Under max aggregation every t-norm T has T(1, h) = h and is monotone, so the top
of a term's implied set is its level h, where mu = 1: on [b, c] (product,
bounded_difference, drastic_product, hamacher_product, einstein_product), and
where min(mu, h) = h and mu + h > 1 for nilpotent_minimum (mu >= max(h, 1 - h)),
or min's clipped [l, r].  The output's maxima are those tops at the highest level.

min and product keep piecewise-linear sets, which the reference engine integrates
exactly, kink by kink.  The others it samples at fuzzylite's midpoints (10^4 of
them, or the model's `resolution`: `reference.discrete_resolution`), and there a
sharp peak is seen only as high as its best midpoint: a triangle's apex (b = c)
at level 1 is below a plateau at 0.9999, and a drastic product clips a triangle
at h < 1 to a single point that no midpoint hits, so the reference sees nothing
of it.  The exact method follows the reference there: each term carries its
highest degree on the reference's grid (peak, Q15: 1 only where a midpoint has
degree 1, else below ONE), and its implied set tops at T(peak, h): at h on its
region when the grid reaches the plateau, else at a single point b, and not at all
where T(peak, h) = 0 (the drastic product's unseen apex).  So the point found is
within half a reference cell of the reference's own (its midpoint rule's).
"""

from __future__ import annotations

import numpy as np

from . import ir, model
from .reference import discrete_resolution, sample_points

MAXIMA = ("mean_of_maxima", "smallest_of_maxima", "largest_of_maxima")
TRAPEZOID_SHAPES = ("triangle", "trapezoid", "rectangle")
MAX_SUMMED_RULES = 64  # summed maxima: the firing rules an evaluation keeps (on the stack) and sums at each kink
LINEAR = ("min", "product")  # the implications whose sets the reference integrates by their kinks
# aggregations folded rule by rule whose maxima lie at the sets' kinks: the sum and min(1, sum)
# (a bounded sum, and a normalized sum folded rule by rule: (a + b) / max(1, a + b)), linear
# between kinks, and the probabilistic sum 1 - prod(1 - v), least product at a kink (norms.KINKED_MAXIMA)
SUMMED = ("sum", "bounded_sum", "normalized_sum", "probabilistic_sum")


def applies(rb: model.RuleBase, var: model.Variable) -> bool:
    """Whether the exact maxima method takes this output: trapezoid terms under max
    aggregation with any t-norm (the others on fuzzylite's midpoints), or summed
    min or product sets of at most MAX_SUMMED_RULES rules."""
    inf = rb.inference_for(var)
    if inf.defuzzify not in MAXIMA or not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return False
    if inf.aggregation in SUMMED:
        return inf.implication in LINEAR and sum(var.name in r.consequents for r in rb.rules) <= MAX_SUMMED_RULES
    return inf.aggregation == "max" and inf.implication in ir.SAMPLED_IMPLICATIONS and (
        inf.implication in LINEAR or inf.sampling == "fuzzylite")


# s-norms that are 1 only where an operand is 1: near where several rules fire at nearly 1, their
# set is within a Q15 step of 1 over a wide stretch, where the reference's float64 still ranks it
STRICT_SUMS = ("einstein_sum", "hamacher_sum")


def why_not(rb: model.RuleBase, var: model.Variable) -> str:
    """Why the exact maxima method does not take this maxima output (`applies` fails),
    for `compile --report` and the --max-error diagnostic of the sampled method."""
    inf = rb.inference_for(var)
    if not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return "the exact maxima take triangles, trapezoids and rectangles only"
    if inf.aggregation in SUMMED and inf.implication not in LINEAR:
        return f"the exact maxima of {inf.aggregation}-aggregated sets take min or product implication"
    if inf.aggregation in SUMMED:
        return f"the exact maxima of summed sets keep at most {MAX_SUMMED_RULES} rules an output"
    if inf.aggregation == "max":
        return f"the exact maxima of {inf.implication}-implied sets read fuzzylite's midpoints (sampling = fuzzylite)"
    why = f"no exact maxima under {inf.aggregation} aggregation: its set is curved or jumps between kinks"
    if inf.aggregation in STRICT_SUMS:
        why += ("; where several rules fire near 1 it lies within a Q15 step of 1 over a wide stretch, which "
                "the samples see as one plateau and the reference (float64) ranks to 1e-12: its maxima are "
                "ill-posed in fixed point")
    return why


def maxima_output(rb: model.RuleBase, var: model.Variable, common: dict,
                  shapes: list[tuple[float, float, float, float]]) -> ir.Output:
    """The maxima output of `var` (`applies` holds); shapes: each term's corners as
    coordinates 0 .. 1 of the universe."""
    inf = rb.inference_for(var)
    summed = inf.aggregation in SUMMED
    corners = tuple(tuple(round(p * (1 << ir.COORD_BITS)) for p in shape) for shape in shapes)
    why = "exact maxima of the clipped terms' plateaus"
    if summed:
        why = "exact maxima of the summed sets, evaluated at their kinks" + (
            "" if inf.aggregation == "sum" else
            " (probabilistic_sum: 1 - prod(1 - v) in Q30, its product least at a kink)"
            if inf.aggregation == "probabilistic_sum" else
            f" ({inf.aggregation}: min(1, sum), to where the sum crosses 1)")
    peaks = ()
    if inf.implication not in LINEAR:
        peaks = grid_peaks(var, discrete_resolution(var, inf))
        why = f"exact maxima of the {inf.implication}-implied terms' tops, as the reference's midpoints see them"
    return ir.Output(**common, method="maxima", corners=corners, implication=inf.implication,
                     sample_aggregation=inf.aggregation, defuzzify=inf.defuzzify, peaks=peaks, why=why)


def grid_peaks(var: model.Variable, resolution: int) -> tuple[int, ...]:
    """Each term's highest degree at the reference's `resolution` midpoints, Q15:
    ONE only where some midpoint has degree 1 exactly, else at most ONE - 1 (a peak
    that the grid misses stays below a plateau it hits, as in the reference)."""
    x = sample_points(var.lo, var.hi, resolution)
    peaks = []
    for t in var.terms:
        top = float(np.max(t.membership(x)))
        peaks.append(ir.ONE if top >= 1.0 else min(ir.ONE - 1, max(0, round(top * ir.ONE))))
    return tuple(peaks)
