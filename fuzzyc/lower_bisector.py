"""The bisector of piecewise-linear sets, exact (ir: maxima, bisector).

Where the reference engine integrates the aggregated set exactly (triangles,
trapezoids and rectangles, min or product implication, max, sum, bounded_sum or
normalized_sum aggregation, no `resolution = N`), the set is linear between kinks,
and so is the compiled one: each firing term (max) or rule (the sums) implies a
trapezoid a <= l <= r <= d of height h (min: l and r where the term's edges meet h;
product: b and c), the set is their upper envelope (max: its kinks are the corners
and the crossings of the lines active between two corners) or their sum (a bounded
or normalized sum: min(1, sum), each interval between corners where the sum crosses
1 split there, at the Q14 step nearest), and the bisector is solved in
integers in the linear piece where the running area reaches half.  It takes the
exact maxima method's IR (method "maxima", defuzzify "bisector"), which carries
the terms' corners in Q14 and reads the levels (max) or the firing rules (sum).
Its error is the Q14 rounding of the corners and the Q15 one of the levels, far
below a midpoint rule's: `lower_sampled` keeps the other bisectors.
"""

from __future__ import annotations

from . import ir, model, norms
from .lower_maxima import LINEAR, MAX_SUMMED_RULES, TRAPEZOID_SHAPES
from .reference import discrete_resolution

AGGREGATIONS = norms.LINEAR_AGGREGATIONS  # max, sum and the capped sums: linear between kinks (and where a sum crosses 1)


def applies(rb: model.RuleBase, var: model.Variable) -> bool:
    """Whether the exact bisector takes this output: a bisector of trapezoid terms under min
    or product implication and max, sum or a capped sum (bounded, normalized) aggregation
    (at most MAX_SUMMED_RULES rules concluding it under the sums), integrated exactly by
    the reference (no `resolution = N`)."""
    inf = rb.inference_for(var)
    if inf.defuzzify != "bisector" or not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return False
    if inf.implication not in LINEAR or inf.aggregation not in AGGREGATIONS or discrete_resolution(var, inf):
        return False
    return inf.aggregation == "max" or sum(var.name in r.consequents for r in rb.rules) <= MAX_SUMMED_RULES


def why_not(rb: model.RuleBase, var: model.Variable) -> str:
    """Why the exact bisector does not take this bisector output (`applies` fails), for
    `compile --report`: the sampled method takes it instead."""
    inf = rb.inference_for(var)
    if not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return "the exact bisector takes triangles, trapezoids and rectangles only"
    if inf.resolution is not None:
        return f"the reference integrates it by fuzzylite's midpoints (resolution = {inf.resolution})"
    if inf.implication not in LINEAR:
        return f"no exact bisector of {inf.implication}-implied sets: the reference integrates them by midpoints"
    if inf.aggregation not in AGGREGATIONS:
        return f"no exact bisector under {inf.aggregation} aggregation: the reference integrates it by midpoints"
    return f"the exact bisector of summed sets keeps at most {MAX_SUMMED_RULES} rules an output"


def bisector_output(rb: model.RuleBase, var: model.Variable, common: dict,
                    shapes: list[tuple[float, float, float, float]]) -> ir.Output:
    """The exact bisector output of `var` (`applies` holds); shapes: each term's corners
    as coordinates 0 .. 1 of the universe."""
    inf = rb.inference_for(var)
    corners = tuple(tuple(round(p * (1 << ir.COORD_BITS)) for p in shape) for shape in shapes)
    why = ("exact bisector of the clipped terms' upper envelope, integrated kink by kink" if inf.aggregation == "max"
           else "exact bisector of the summed sets, integrated kink by kink" + (
               "" if inf.aggregation == "sum" else f" ({inf.aggregation}: min(1, sum), split where the sum crosses 1)"))
    if inf.implication == "product":
        why = why.replace("clipped", "scaled")
    return ir.Output(**common, method="maxima", corners=corners, implication=inf.implication,
                     sample_aggregation=inf.aggregation, defuzzify="bisector", why=why)
