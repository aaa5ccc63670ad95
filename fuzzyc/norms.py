"""Triangular norms and conorms: the AND, OR, implication and aggregation operators.

The names are fuzzyc's (the .fuzzy `inference` settings); the formulas are
fuzzylite's, read from pyfuzzylite 8 (``fuzzylite/norm.py``), so that imported
engines mean the same here.  Each takes two arrays of degrees in 0 .. 1.

As implications only min/product, and as aggregations max, sum and the capped
sums (bounded and normalized: min(1, sum)), keep the output set piecewise linear;
the reference engine integrates the others by the midpoint rule (see
`reference.discrete_resolution`).  As the AND of the antecedents every t-norm
here compiles to the rules strategy, folded in integers (`ir`, strength), as
these formulas are.
"""

from __future__ import annotations

import numpy as np


def _hamacher_product(a, b):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(a + b != 0.0, (a * b) / (a + b - a * b), 0.0)


def _hamacher_sum(a, b):
    """fuzzylite's (a + b - 2ab) / (1 - ab), written as 1 - pq / (p + q - pq) of the
    complements p = 1 - a, q = 1 - b (the same number): fuzzylite's form cancels
    catastrophically where a and b are both near 1 (a centroid of its sets came out
    at 588 on a universe of 0 .. 100), this one adds only positive terms."""
    p, q = 1.0 - a, 1.0 - b
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((p > 0.0) & (q > 0.0), 1.0 - (p * q) / (p + q - p * q), 1.0)


T_NORMS = {
    "min": np.minimum,
    "product": np.multiply,
    "bounded_difference": lambda a, b: np.maximum(0.0, a + b - 1.0),
    "drastic_product": lambda a, b: np.where(np.maximum(a, b) == 1.0, np.minimum(a, b), 0.0),
    "einstein_product": lambda a, b: (a * b) / (2.0 - (a + b - a * b)),
    "hamacher_product": _hamacher_product,
    "nilpotent_minimum": lambda a, b: np.where(a + b > 1.0, np.minimum(a, b), 0.0),
}

S_NORMS = {
    "max": np.maximum,
    "probabilistic_sum": lambda a, b: a + b - a * b,
    "bounded_sum": lambda a, b: np.minimum(1.0, a + b),
    "drastic_sum": lambda a, b: np.where(np.minimum(a, b) == 0.0, np.maximum(a, b), 1.0),
    "einstein_sum": lambda a, b: (a + b) / (1.0 + a * b),
    "hamacher_sum": _hamacher_sum,
    "nilpotent_maximum": lambda a, b: np.where(a + b < 1.0, np.maximum(a, b), 1.0),
    "normalized_sum": lambda a, b: (a + b) / np.maximum(1.0, a + b),
}

# the s-norm dual to each t-norm under the standard negation 1 - x: S(a, b) = 1 - T(1 - a, 1 - b),
# so that De Morgan's laws hold exactly (not (A and B) = not A or not B); each checked against the
# formulas above (tests/test_compound_conditions.py); normalized_sum is nobody's dual
DUALS = {
    "min": "max",
    "product": "probabilistic_sum",
    "bounded_difference": "bounded_sum",
    "drastic_product": "drastic_sum",
    "einstein_product": "einstein_sum",
    "hamacher_product": "hamacher_sum",
    "nilpotent_minimum": "nilpotent_maximum",
}

# aggregation: the conorms, and the unbounded sum (several rules add up)
AGGREGATIONS = {**S_NORMS, "sum": np.add}

# operators under which implied and aggregated sets of linear pieces stay linear
LINEAR_IMPLICATIONS = ("min", "product")
# the sums capped at 1: a bounded sum, and a normalized sum folded rule by rule, whose
# (a + b) / max(1, a + b) is min(1, a + b) too: linear between the sum's kinks and where it crosses 1
CAPPED_SUMS = ("bounded_sum", "normalized_sum")
LINEAR_AGGREGATIONS = ("max", "sum") + CAPPED_SUMS
# a probabilistic sum 1 - prod(1 - v) of linear sets curves between their kinks, but its maxima
# lie on them: there prod(1 - v) is a product of linear factors >= 0, log-concave, so it is least
# at an end of each interval (and constant on it where it is so at both ends and the middle)
KINKED_MAXIMA = LINEAR_AGGREGATIONS + ("probabilistic_sum",)


def fold(operator, values):
    """operator(...operator(values[0], values[1])..., values[-1]), left to right."""
    result = values[0]
    for v in values[1:]:
        result = operator(result, v)
    return result
