"""Area outputs of any shape and inference: the aggregated set sampled in fixed point.

The rules strategy's polynomial centroid (`lower_outputs._output`) is exact, but only for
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

The maxima (mean, smallest, largest) sample more points (`points`): beside the N
midpoints, the reference's own grid points at every term's corners.  Between two
neighbouring corners every term is monotone, so every implied set is (each t-norm
is monotone) and, where they all move the same way, so is the aggregated set (each
s-norm is): its highest value on the reference's grid there is at a grid point
next to a corner.  A triangle's apex between two midpoints, which N midpoints see
lower than it is (so that the maximum jumps to a far peak), is seen as high as the
reference sees it; a drastic product's single point that no grid point hits stays
unseen, as in the reference.  Each sample then carries its position (Q14), and the
mean of maxima weights each point at the top by its cell (ir: sampled).
"""

from __future__ import annotations

import numpy as np

from . import ir, model, norms, terms
from .lower_maxima import MAXIMA
from .reference import ReferenceEngine, discrete_resolution, midpoints, sample_points

SAMPLE_COUNTS = (32, 64, 128, 256, 512)
# the fewest midpoints of the maxima: a top's end at a point that moves with the levels (a clip
# point, where a bounded sum crosses 1) is found to half a cell, 0.2% of the range at 256
# (random full seed 10, a bounded sum's plateau: 0.905% at 32 midpoints and its corners)
MAXIMA_SAMPLES = 256
_CURVE_CORNERS = 16  # a curved term's corners on the reference's grid kept at most (its highest)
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


def on_matlab_grid(inf: model.Inference) -> bool:
    """Whether a centroid is MATLAB's on its grid (`sampling = matlab`): evalfis's N points from
    lo to hi define the set, so the sampled method takes exactly them (ir: sampled, "ends")."""
    return inf.sampling == "matlab" and inf.defuzzify == "centroid"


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
    ends = on_matlab_grid(inf)
    if inf.resolution is not None and (inf.sampling == "fuzzylite" or ends):
        count = inf.resolution
        if count > 4096:
            raise SamplingUnsupported(f"output '{var.name}': resolution = {count} is more than 4096 samples")
    else:
        count = _sample_count(rb, var)
    concluding = sum(var.name in r.consequents for r in rb.rules)
    bound = ir.ONE * max(1, concluding) if inf.aggregation == "sum" else ir.ONE
    if bound >= 1 << 31:
        raise SamplingUnsupported(f"output '{var.name}': the sum of {concluding} rules' sets overflows int32")
    x = sample_points(var.lo, var.hi, count, "matlab") if ends else points(var, inf, count)
    positions = ()
    if inf.defuzzify in MAXIMA:
        q14 = np.round((x - var.lo) / (var.hi - var.lo) * (1 << ir.COORD_BITS)).astype(np.int64)
        # corners closer than a Q14 step (a point list's (5e-08, 0.999) beside 0): the first of each
        _, first = np.unique(q14, return_index=True)
        x, positions = x[first], tuple(int(p) for p in q14[first])
    starts, values = [], []
    for mu in _degrees(var, x):
        nonzero = np.nonzero(mu)[0]
        start, stop = (int(nonzero[0]), int(nonzero[-1]) + 1) if len(nonzero) else (0, 0)
        starts.append(start)
        values.append(tuple(int(v) for v in mu[start:stop]))
    if sum(len(v) for v in values) > 65535:
        raise SamplingUnsupported(f"output '{var.name}': more than 65535 tabulated degrees")
    return ir.Output(**common, method="sampled", samples=len(x),
                     sample_limit=(1 << 30) // (2 * count * count),
                     sample_starts=tuple(starts), sample_values=tuple(values), sample_positions=positions,
                     sample_grid="ends" if ends else "midpoints",
                     implication=inf.implication, sample_aggregation=inf.aggregation, defuzzify=inf.defuzzify)


def points(var: model.Variable, inf: model.Inference, count: int) -> np.ndarray:
    """The points the output's set is sampled at, ascending: the `count` midpoints, and
    for the maxima also the reference's grid points next to each term's corners (the
    two grid points either side of a polyline corner; for a curved term, the grid
    points where its slope on the grid changes sign, and their neighbours) and its
    first and last points, or, where the reference integrates exactly, the corners
    themselves.  The grid point nearest a corner has its grid neighbours as neighbours
    too, so that a top there alone weighs one grid cell in a mean of maxima, as in the
    reference, not half the way to the next midpoint."""
    x = midpoints(var.lo, var.hi, count)
    if inf.defuzzify not in MAXIMA:
        return x
    resolution = discrete_resolution(var, inf)
    if resolution is None:  # exact: the corners, and the universe's ends
        corners = [var.lo, var.hi] + [c for t in var.terms if terms.is_piecewise_linear(t.shape)
                                      for c in terms.polyline(t.shape, t.params)[0]]
        return np.union1d(x, [c for c in corners if var.lo <= c <= var.hi])
    grid = sample_points(var.lo, var.hi, resolution, inf.sampling)
    chosen = [0, len(grid) - 1]
    for t in var.terms:
        if terms.is_piecewise_linear(t.shape):
            corners = terms.polyline(t.shape, t.params)[0]
            corners = corners[(corners >= grid[0]) & (corners <= grid[-1])]
            right = np.searchsorted(grid, corners)  # grid[right - 1] < corner <= grid[right]
            on = grid[np.minimum(right, len(grid) - 1)] == corners
            chosen += (right - 2).tolist() + (right - 1).tolist() + right.tolist() + (right + 1).tolist()
            chosen += (right + 2)[on].tolist()
        else:
            mu = t.membership(grid)
            slope = np.sign(np.diff(mu))
            turns = np.nonzero(slope[1:] != slope[:-1])[0] + 1  # grid points where the slope changes
            turns = turns[np.argsort(-mu[turns], kind="stable")][:_CURVE_CORNERS]
            chosen += (turns - 1).tolist() + turns.tolist() + (turns + 1).tolist()
    chosen = np.clip(chosen, 0, len(grid) - 1)
    return np.union1d(x, grid[chosen])


def _degrees(var: model.Variable, x: np.ndarray) -> list[np.ndarray]:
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
        if inf.defuzzify in MAXIMA and count < MAXIMA_SAMPLES:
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
    if inf.defuzzify in MAXIMA:  # the midpoints and the grid points at the corners (`points`)
        at = points(var, inf, count)
        x = (at - var.lo) / (var.hi - var.lo)
    else:
        at, x = midpoints(var.lo, var.hi, count), midpoints(0.0, 1.0, count)
    mu = [t.membership(at) for t in var.terms]
    implied = norms.T_NORMS[inf.implication]
    n = len(strengths)
    agg = np.zeros((n, len(x)))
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
            index = np.arange(len(x))
            first = np.where(top, index, len(x) - 1).min(axis=1)
            last = np.where(top, index, 0).max(axis=1)
            cell = np.concatenate([[-x[0]], x, [2 - x[-1]]])
            cell = cell[2:] - cell[:-2]  # twice each point's cell, the ends clipped to the universe
            ratio = {"mean_of_maxima": (top * cell * x).sum(axis=1) / (top * cell).sum(axis=1),
                     "smallest_of_maxima": x[first],
                     "largest_of_maxima": x[last]}[inf.defuzzify]
    return np.where(total > 0, var.lo + ratio * (var.hi - var.lo), np.nan)
