"""Area outputs of any shape and inference: the aggregated set sampled in fixed point.

The rules strategy's polynomial centroid (`lower._output`) is exact, but only for
max-min (or max-product on disjoint terms) centroids of trapezoids overlapping at
most pairwise.  Every other Mamdani output -- terms nested or overlapping three
deep, curved terms, sum and the other aggregations, bisector and the maxima --
takes this method (ir: sampled): each term's degree is tabulated at N midpoints
of the output universe (fuzzylite's own points, `resolution = N` compiles to that
N), and at run time the implied sets are aggregated sample by sample and the
defuzzifier reads the samples.  Its error is the midpoint rule's; N is the
smallest power of two whose error, measured here against the exact reference on
random firing patterns of the rule base's own rules and on its firing at random
inputs, stays within
SAMPLING_TOLERANCE of the output range.
"""

from __future__ import annotations

import numpy as np

from . import ir, model, norms, terms
from .reference import ReferenceEngine, discrete_resolution, midpoints

SAMPLE_COUNTS = (32, 64, 128, 256, 512)
SAMPLING_TOLERANCE = 0.002  # of the output range: the sampling's share of the 0.5% budget
_PATTERNS = 300  # random firing patterns that the sampling error is measured on
# sets with jumps: the drastic product and nilpotent minimum imply a term's top at a step of
# height h, the drastic sum and nilpotent maximum jump to 1 where sets meet; a midpoint sees a
# jump inside its cell or not, so the midpoint rule's error of an area is first order in the
# cell, and the random patterns, which rarely meet a jump's worst, took counts half as fine as
# the worst points need (random full base 58, a bisector: 256 samples, 28.8% off)
JUMPING = ("drastic_product", "nilpotent_minimum", "drastic_sum", "nilpotent_maximum")
JUMPING_COUNTS = SAMPLE_COUNTS + (1024,)


class SamplingUnsupported(Exception):
    """This output cannot be sampled by the rules strategy; says why."""


def sampled_output(rb: model.RuleBase, var: model.Variable, common: dict) -> ir.Output:
    inf = rb.inference_for(var)
    for setting, value, choices in (("implication", inf.implication, ir.SAMPLED_IMPLICATIONS),
                                    ("aggregation", inf.aggregation, ir.SAMPLED_AGGREGATIONS),
                                    ("defuzzify", inf.defuzzify, ir.SAMPLED_DEFUZZIFIERS)):
        if value not in choices:
            raise SamplingUnsupported(f"output '{var.name}' has '{setting} = {value}'; the sampled rules strategy "
                                      f"takes {', '.join(choices)}")
    if inf.sampling != "fuzzylite" and inf.defuzzify not in ("centroid", "mean_of_maxima"):
        raise SamplingUnsupported(f"output '{var.name}': the sampled method tabulates midpoints; MATLAB's "
                                  f"{inf.defuzzify} on its grid (sampling = {inf.sampling}) is left to the surface")
    if inf.resolution is not None and inf.sampling == "fuzzylite":
        count = inf.resolution
        if count > 4096:
            raise SamplingUnsupported(f"output '{var.name}': resolution = {count} is more than 4096 samples")
    else:
        count = _sample_count(rb, var)
    concluding = sum(var.name in r.consequents for r in rb.rules)
    bound = ir.ONE * max(1, concluding) if inf.aggregation == "sum" else ir.ONE
    if bound >= 1 << 31:
        raise SamplingUnsupported(f"output '{var.name}': the sum of {concluding} rules' sets overflows int32")
    starts, values = [], []
    for mu in _degrees(var, count):
        nonzero = np.nonzero(mu)[0]
        start, stop = (int(nonzero[0]), int(nonzero[-1]) + 1) if len(nonzero) else (0, 0)
        starts.append(start)
        values.append(tuple(int(v) for v in mu[start:stop]))
    if sum(len(v) for v in values) > 65535:
        raise SamplingUnsupported(f"output '{var.name}': more than 65535 tabulated degrees")
    return ir.Output(**common, method="sampled", samples=count,
                     sample_limit=(1 << 30) // (2 * count * count),
                     sample_starts=tuple(starts), sample_values=tuple(values),
                     implication=inf.implication, sample_aggregation=inf.aggregation, defuzzify=inf.defuzzify)


def _degrees(var: model.Variable, count: int) -> list[np.ndarray]:
    x = midpoints(var.lo, var.hi, count)
    return [np.clip(np.round(t.membership(x) * ir.ONE), 0, ir.ONE).astype(np.int64) for t in var.terms]


def _sample_count(rb: model.RuleBase, var: model.Variable) -> int:
    """The fewest samples whose midpoint rule stays within SAMPLING_TOLERANCE of
    the exact defuzzification (or of MATLAB's grid, `sampling = matlab`, whose
    points the compiled midpoints do not reproduce), on random firing patterns of
    the rules."""
    rules = [i for i, r in enumerate(rb.rules) if var.name in r.consequents]
    rng = np.random.default_rng(0)
    strengths = np.zeros((_PATTERNS, len(rb.rules)))
    for row in range(_PATTERNS):  # one to four rules firing, as near a prototype point
        fired = rng.choice(rules, size=min(len(rules), int(rng.integers(1, 5))), replace=False)
        strengths[row, fired] = 10.0 ** rng.uniform(-3, 0, size=len(fired))  # down to thin slabs
    strengths[: len(rules), :] = 0.0
    strengths[np.arange(min(len(rules), _PATTERNS)), rules[:_PATTERNS]] = 1.0  # each rule alone, fully
    engine = ReferenceEngine(rb)
    strengths = np.concatenate([strengths, _firing_at_random_points(engine, rng)])
    inf = rb.inference_for(var)
    if discrete_resolution(var, inf) is None or inf.sampling != "fuzzylite":  # exact, or MATLAB's own grid
        exact = engine._defuzzify(var, strengths, {})
    else:  # the reference's own midpoint rule (at 4096 points: within 1e-5 of its 10^4, far faster)
        exact = _emulate(rb, var, inf, strengths, min(4096, discrete_resolution(var, inf)))
    defined = ~np.isnan(exact) & (strengths[:, rules].max(axis=1) > 0)
    # an area (centroid, bisector) of a set with jumps: one doubling more than the patterns
    # ask, up to 512, and 1024 where 512 is not enough (4 KB of stack for the set, and each
    # sample shifted to 9 bits for the sums, where 512 keep 11: ir, sampled, sample_limit)
    jumping = inf.defuzzify in ("centroid", "bisector") and (inf.implication in JUMPING or inf.aggregation in JUMPING)
    counts = JUMPING_COUNTS if jumping else SAMPLE_COUNTS
    for k, count in enumerate(counts):
        if inf.defuzzify != "centroid" and count < _resolving(var):
            continue
        approx = _emulate(rb, var, inf, strengths, count)
        error = np.abs(approx - exact)[defined & ~np.isnan(approx)]
        if not len(error) or error.max() <= SAMPLING_TOLERANCE * (var.hi - var.lo):
            return counts[k + 1] if jumping and count < SAMPLE_COUNTS[-1] else count
    return counts[-1]


def _resolving(var: model.Variable) -> int:
    """Samples whose cells are no wider than the narrowest sloped edge of the
    triangles and trapezoids: a bisector or a maximum next to a steeper edge moves
    by up to a cell, which random firing patterns rarely catch."""
    widths = []
    for t in var.terms:
        if t.shape in ("triangle", "trapezoid"):
            xs, ms = terms.polyline(t.shape, t.params)  # (edges of zero width dropped)
            widths += np.diff(xs)[np.diff(ms) != 0].tolist()
    return int(np.ceil((var.hi - var.lo) / min(widths))) if widths else 0


def _firing_at_random_points(engine: ReferenceEngine, rng: np.random.Generator) -> np.ndarray:
    """The rules' strengths at _PATTERNS random inputs: the many-rule, uneven firing
    that a controller meets between its prototypes, where a bisector's or a
    maximum's sampling error is largest."""
    lo = np.array([v.lo for v in engine.rulebase.inputs])
    hi = np.array([v.hi for v in engine.rulebase.inputs])
    return engine.firing(lo + rng.random((_PATTERNS, len(lo))) * (hi - lo))


def _emulate(rb: model.RuleBase, var: model.Variable, inf: model.Inference, strengths: np.ndarray,
             count: int) -> np.ndarray:
    """The sampled method in floating point (its sampling error, not its rounding)."""
    x = midpoints(0.0, 1.0, count)
    mu = [t.membership(midpoints(var.lo, var.hi, count)) for t in var.terms]
    implied = norms.T_NORMS[inf.implication]
    n = len(strengths)
    agg = np.zeros((n, count))
    if inf.aggregation == "max":
        for t, term in enumerate(var.terms):
            rows = [i for i, r in enumerate(rb.rules) if r.consequents.get(var.name) == term.name]
            if rows:
                agg = np.maximum(agg, implied(strengths[:, rows].max(axis=1)[:, None], mu[t][None, :]))
    else:
        for i, r in enumerate(rb.rules):
            if var.name in r.consequents:
                v = implied(strengths[:, i:i + 1], mu[var.term_index(r.consequents[var.name])][None, :])
                agg = norms.AGGREGATIONS[inf.aggregation](agg, v)
    total = agg.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        if inf.defuzzify == "centroid":
            ratio = (agg * x).sum(axis=1) / total
        elif inf.defuzzify == "bisector":
            cum = np.cumsum(agg, axis=1)
            k = np.argmax(2 * cum >= total[:, None], axis=1)
            rows = np.arange(n)
            before = np.where(k > 0, cum[rows, np.maximum(k - 1, 0)], 0.0)
            ratio = (k + (total / 2 - before) / agg[rows, k]) / count
        else:
            top = (agg == agg.max(axis=1, keepdims=True)) & (agg > 0)
            index = np.arange(count)
            first = np.where(top, index, count).min(axis=1)
            last = np.where(top, index, -1).max(axis=1)
            ratio = {"mean_of_maxima": (top * x).sum(axis=1) / top.sum(axis=1),
                     "smallest_of_maxima": (first + 0.5) / count,
                     "largest_of_maxima": (last + 0.5) / count}[inf.defuzzify]
    return np.where(total > 0, var.lo + ratio * (var.hi - var.lo), np.nan)
