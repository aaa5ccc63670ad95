"""Whether and how an input's degrees widen to Q30 (ir: fuzzify, wide, scaled).

The rules strategy's fuzzifiers give Q15 degrees, unless some rule fires so thinly
(below THIN_STEPS Q15 steps) beside a combination of terms that no rule covers, or
beside a cover of gaussians thin at its edges, that the rounding of Q15 degrees would
move the output's ratio of strengths (`_needs_wide_degrees`, with `_thinnest`,
`_thin_ratios` and `_thin_cover`).  Then a strong partition gets its rising edges
(`_widened`), and curved inputs their -log2 tables (`_log_tables`; their arithmetic is
`lower_log`'s), which may further be scaled by a common power of two (`_log_scaled`), the
clipped sampled outputs taking -log2 samples to match (`_clipped_wide`, `_log_samples`).
One decision with its reasons, kept apart from the driver (`lower._lower_rules`), which asks
for the log tables first (the decision reads them), then whether the degrees widen and, once
the outputs are built, whether they are scaled.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import ir, model, reference
from .lower_fuzzify import _trapezoids
from .lower_grid import _degrees_at_every_offset, _physical, _raw_bounds
from .lower_log import log_table, log_values
from .lower_maxima import TRAPEZOID_SHAPES


def _log_tables(rb: model.RuleBase, inputs: tuple[ir.Input, ...], rules) -> dict[int, ir.Table]:
    """The log tables (ir: fuzzify, wide, table) of the inputs with degree tables, by input
    index, where wide degrees may be chosen (_wide_candidate) and every degree table has one
    (else none: their degrees are then the Q15 ones shifted).  Not for a weighted sum, whose
    bound takes the degrees of an input to sum to at most one (a log table's are relative), and
    (lower._lower_rules) not where 'is not' tests one beside an uncovered combination without
    its own tables (_not_tables): the thin rules fire near the peaks of its terms there, where
    2^30 - degree is as coarse as the -log2 degree's rounding (1e-3 of 1; Q15's tables are
    finer at a peak: jFuzzyLogic's trust SingletonFewRules went from 16.3% to 75.9%), while
    beside a complete cover the thin rules fire in the tails, where 'is not' is near 1."""
    tabled = [i for i, inp in enumerate(inputs) if inp.table is not None]
    if not tabled or not _wide_candidate(rb, inputs, rules) or \
            any(rb.inference_for(v).defuzzify == "weighted_sum" for v in rb.outputs):
        return {}
    logs = {i: log_table(_degrees_at_every_offset(rb.inputs[i])) for i in tabled}
    return logs if all(t is not None for t in logs.values()) else {}


def _negated_on(rules, logs: dict[int, ir.Table]) -> bool:
    """Whether some rule tests an input with a log table with 'is not'."""
    return any(r.literals[i] != ir.DONT_CARE and r.literals[i] & ir.NEGATED for r in rules for i in logs)


NOT_ENTRIES = 8192  # the most values the 'is not' tables of a base hold (16 KB; ir: fuzzify, wide, not)


def _not_tables(rb: model.RuleBase, rules, logs: dict[int, ir.Table]) -> dict[int, tuple] | None:
    """The 'is not' tables (ir: fuzzify, wide, not) of the negated terms of the log-tabled
    inputs, by input index: per negated term, -log2(1 - degree) in Q10 at every raw offset.
    Near a curved term's peak 1 - degree is far below a step of 2^30 - degree's exactness (the
    log's rounding, 1e-3 of 1: jFuzzyLogic's trust bases fire their thin rules at 5e-5 there),
    and on the raw grid itself, since the peak is a raw point where the log is infinite (any
    interpolation across it is off by all of the complement).  None where some rule tests an
    input without a log table with 'is not', or the tables would hold more than NOT_ENTRIES
    values."""
    negated = sorted({(i, lit & 0x7F) for r in rules for i, lit in enumerate(r.literals)
                      if lit != ir.DONT_CARE and lit & ir.NEGATED})
    if not negated or any(i not in logs for i, _ in negated):
        return None
    tables: dict[int, list] = {}
    for i, t in negated:
        mu = _degrees_at_every_offset(rb.inputs[i])[t]
        with np.errstate(divide="ignore"):
            values = log_values(-np.log2(1.0 - mu))
        tables.setdefault(i, []).append((t, tuple(int(v) for v in values)))
    if sum(len(v) for rows in tables.values() for _, v in rows) > NOT_ENTRIES:
        return None
    return {i: tuple(rows) for i, rows in tables.items()}


def _thin_cover(rb: model.RuleBase, logs: dict[int, ir.Table]) -> bool:
    """Whether some input with a log table has every term below THIN_STEPS Q15 steps somewhere on
    its raw grid (gaussians beyond the outer centres): a complete cover then fires no rule
    above that there, so wide degrees are needed without an uncovered combination too."""
    for i in logs:
        if _degrees_at_every_offset(rb.inputs[i]).max(axis=0).min() * ir.ONE < THIN_STEPS:
            return True
    return False


def _log_scaled(rb: model.RuleBase, inputs: tuple[ir.Input, ...], outputs, rules) -> bool:
    """Whether the log tables' degrees are scaled by a common power of two (ir: fuzzify, scaled):
    under 'and = min' or 'product', where every input with terms has a log table and every output is
    normalised (its value does not change when all its levels are scaled alike) or a set
    clipped by min on wide levels integrated by the discrete rule (_clipped_wide: its samples
    scaled alike too, _log_samples), with no
    OR-ed rows, no hedged conclusions and, under min, no 'is not' unless it reads its own
    table (_not_tables: -log2(1 - degree) is then scaled as a degree's log).  The min of degrees scaled alike, and clamped at 1,
    is the min scaled, so every rule's strength is 2^(E) times the true one, E the -log2 of the
    strongest rule's: where every rule fires below 2^-30 (jFuzzyLogic's QoS bases at their
    worst points, 7e-10) the strengths keep their ratios, which Q30 degrees round to 0.  Under
    'and = product' a rule's -log2 strength is the sum of its literals' (exact in the log domain;
    a don't-care adds nothing), the scale the least such sum and each strength exp2 of its sum
    less the scale: again the true one times one power of two, whichever literals a rule tests
    (degrees scaled alike would scale a product by one power per literal).  The sums stay below
    2^31 (len(inputs) LOG_ZERO).  Not for a product whose outputs include an area of linear
    sets integrated exactly (reference._areas): the reference fires nothing where its area is
    below 1e-12 of the range, and a product's strongest rule gets that thin (a scaled one
    would fire there, 38% off on tests/test_wide_degrees.py's Larsen base with triangles)."""
    discrete = [(v.terms and v.terms[0].is_point) or reference.discrete_resolution(v, rb.inference_for(v)) is not None
                for v in rb.outputs]
    if rb.inference.and_ == "product" and not all(discrete):
        return False
    negated = ir.negated(rules)
    return (rb.inference.and_ in ("min", "product") and (2 * len(inputs) + 1) * ir.LOG_ZERO < 2**31
            and all(i.table is not None and i.table.log for i in inputs if i.terms)
            and all(o.levels == "normalised" or (_clipped_wide(o) and d) for o, d in zip(outputs, discrete))
            and not ir.hedged(rules)
            and not any(r.or_next for r in rules)
            and not (negated and rb.inference.and_ == "min" and not any(i.nots for i in inputs)))


def _clipped_wide(output: ir.Output) -> bool:
    """Whether an output is a sampled set clipped by min on wide levels under max aggregation,
    whose centroid or bisector (midpoint samples) scaled degrees carry through once its
    samples are scaled alike (_log_samples)."""
    return (output.method == "sampled" and output.levels == "wide" and output.implication == "min"
            and output.sample_aggregation == "max" and output.defuzzify in ("centroid", "bisector"))


def _log_samples(var: model.Variable, output: ir.Output) -> ir.Output | None:
    """A clipped wide output (_clipped_wide) under scaled degrees (ir: fuzzify, scaled): its
    samples as -log2 of each term's degree, Q10 (uint16 below LOG_ZERO, the range where a term
    is above 2^-64), which the backends raise at the run's scale, so that the clipped set
    min(2^E h, 2^E mu) is the true one times 2^E (ir: sampled, log samples); None where the
    tables would hold more than 65535 values."""
    x = reference.midpoints(var.lo, var.hi, output.samples)
    starts, values = [], []
    for t in var.terms:
        with np.errstate(divide="ignore"):
            logs = log_values(-np.log2(t.membership(x)))
        kept = np.nonzero(logs < ir.LOG_ZERO)[0]
        start, stop = (int(kept[0]), int(kept[-1]) + 1) if len(kept) else (0, 0)
        starts.append(start)
        values.append(tuple(int(v) for v in logs[start:stop]))
    if sum(len(v) for v in values) > 65535:
        return None  # more than the tables' uint16 offsets hold
    return replace(output, sample_starts=tuple(starts), sample_values=tuple(values), sample_logs=True)


def _wide_candidate(rb: model.RuleBase, inputs: tuple[ir.Input, ...], rules) -> bool:
    """Whether wide degrees may be chosen at all (see _needs_wide_degrees)."""
    if rb.inference.and_ not in ("min", "product") or any(r.condition for r in rules):
        return False
    return not any(i.hedged or i.combined for i in inputs) and any(i.terms for i in inputs)


def _needs_wide_degrees(rb: model.RuleBase, inputs: tuple[ir.Input, ...], rules,
                        logs: dict[int, ir.Table], uncovered: bool | None) -> bool:
    """Whether the fuzzifiers give wide (Q30) degrees (ir: fuzzify, wide): under 'and = min' or
    'product', where some combination of one term per input is covered by no rule and the
    rules that fire beside it conclude different terms of an output.  With a complete cover,
    wherever each input's strongest term is (at least 1/2 on a strong partition), some rule
    tests exactly those terms and fires at least that (min; 2^-n for n inputs under a product,
    whose wide strengths are lifted), times its weight, which normalised and lifted levels
    scale away, so the Q15 degrees keep the strengths' ratios.  Near the peaks of an uncovered
    combination only rules through the other terms' edges fire, as thinly as the inputs are
    close to the peaks (jFuzzyLogic's robot.fcl, 40 rules over 80 combinations: every rule
    below 1e-3 at its worst points, where a Q15 degree is 33 steps and its rounding 3% of it);
    the output is then a ratio of such strengths where they conclude different terms, and
    their degrees' rounding moves it, as much as the thinnest are thin: where no rule fires
    below THIN_STEPS Q15 steps (_thinnest) Q15 keeps them within 3% of themselves (the paper's
    contour tracking and collision avoidance, whose sparse tables are within 0.2% so, and the
    issue's cost case: wide degrees there cost 16% more instructions for no change of its
    error), and where they conclude one term (or none) the ratio does not matter.  The complete
    cover's argument needs a strong partition: gaussians (log tables) are all thin beyond their
    outer centres (_thin_cover), where every rule fires thinly however complete the cover
    (jFuzzyLogic's QoS bases with 31 rules: 2e-4 at commitment = 5.19, clarity = 4.31, influence =
    -4), so there a thin rule suffices.  Conditions evaluated as
    expressions, and hedged and combined terms, keep Q15 degrees (their arithmetic is Q15's),
    and so do the other ANDs (their Q15 and Einstein folds).  uncovered: _thin_ratios's answer
    where the caller has it already (the search visits up to COVER_NODES combinations)."""
    if not _wide_candidate(rb, inputs, rules) or _thinnest(rb, inputs, rules, logs) >= THIN_STEPS:
        return False
    if uncovered is None:
        uncovered = _thin_ratios(rb, inputs, rules)
    return uncovered or bool(logs) and _thin_cover(rb, logs)


THIN_STEPS = 16  # (Q15 steps) a thinner rule's Q15 strength is over 3% off: see _needs_wide_degrees


def _thinnest(rb: model.RuleBase, inputs: tuple[ir.Input, ...], rules, logs: dict[int, ir.Table]) -> float:
    """The thinnest strength (in Q15 steps) a rule fires with near the peaks of its other
    terms: its weight times the smallest non-zero degree its tested terms take on the raw
    grid (one raw step inside an edge).  The random bases' and the paper's are 30 steps or more
    (the issue's cost case 30, contour tracking and collision avoidance 67: their Q15 strengths
    within 1.7% of themselves, compile's check within 0.2% of the range); jFuzzyLogic's robot
    files 1.4 (an edge 2,000 raw steps wide, weights down to 0.094).  Degree tables (curved
    terms) count where they have log tables (logs): their wide degrees are then exact to 2^-10
    of themselves far into the tails (a gaussian's finest degree above a Q15 step is half a
    step: jFuzzyLogic's gaussian QoS and trust bases fire at 1e-5 there); without, they do not
    count: shifted to Q30, a Q15 table is no finer."""
    finest = {}
    for i, inp in enumerate(inputs):
        if inp.terms and (inp.table is None or i in logs):
            mu = _degrees_at_every_offset(rb.inputs[i])
            finest[i] = [float(m[m > 2.0 ** -16].min()) if (m > 2.0 ** -16).any() else 1.0 for m in mu]  # (a Q15 step)
    thinnest = 1.0
    for rule in rules:
        degrees = [finest[i][lit] for i, lit in enumerate(rule.literals)
                   if i in finest and lit != ir.DONT_CARE and lit < len(finest[i])]  # ('is not' never thinner)
        if rule.weight > 0:
            thinnest = min(thinnest, rule.weight / ir.ONE * min(degrees, default=1.0))
    return thinnest * ir.ONE


COVER_NODES = 1 << 17  # the most partial term combinations _thin_ratios visits (beyond: taken as covered)


def _thin_ratios(rb: model.RuleBase, inputs: tuple[ir.Input, ...], rules) -> bool:
    """Whether some combination of one term per input (of those with terms) has no rule that
    tests only those terms (or none, or 'is not' another), while the rules that test only them
    or terms overlapping them (those firing beside it) conclude two or more terms of some
    output; a depth-first walk over the inputs keeping the rules that still fit and those
    that fit beside, at most COVER_NODES partial combinations."""
    tested = [i for i, inp in enumerate(inputs) if inp.terms]
    firing = np.array([r.weight > 0 for r in rules])
    fits, beside = [], []
    for i in tested:
        mu = _degrees_at_every_offset(rb.inputs[i]) > 0
        overlap = (mu[:, None, :] & mu[None, :, :]).any(axis=2)
        lits = np.array([r.literals[i] for r in rules])
        negated = ((lits & ir.NEGATED) != 0) & (lits != ir.DONT_CARE)
        free = (lits == ir.DONT_CARE) | negated
        term = np.where(free, 0, lits & 0x7F)
        base = term < inputs[i].base_terms
        exact, near = [], []
        for t in range(inputs[i].base_terms):
            exact.append((lits == ir.DONT_CARE) | (~free & (term == t)) | (negated & ((lits & 0x7F) != t)))
            near.append(free | (~free & base & overlap[t, np.minimum(term, len(mu) - 1)]))
        fits.append(exact)
        beside.append(near)
    conclusions = np.array([r.consequents for r in rules]).reshape(len(rules), -1)
    visited = 0

    def walk(depth: int, alive: np.ndarray, close: np.ndarray) -> bool:
        nonlocal visited
        visited += 1
        if not alive.any():  # uncovered (and so is every completion of it)
            concluded = conclusions[close]
            return any(len(set(column[column != ir.NO_TERM].tolist())) > 1 for column in concluded.T) \
                if depth == len(fits) else any(walk(depth + 1, alive, close & row) for row in beside[depth]) \
                if visited <= COVER_NODES else False
        if depth == len(fits) or visited > COVER_NODES:
            return False
        return any(walk(depth + 1, alive & row, close & near) for row, near in zip(fits[depth], beside[depth]))

    return walk(0, firing, firing)


def _widened(var: model.Variable, inp: ir.Input, log: ir.Table | None = None) -> ir.Input | None:
    """The input with its fuzzifier's wide (Q30) degrees (ir: fuzzify, wide): a strong
    partition of triangles and trapezoids gets, per segment, the rising edge of its upper
    term (its start and width in raw offsets times 2^shift, the corners' scaling), whose
    degree is a rounded quotient; `lower` checks at every raw offset that the offset lies on
    that edge and the degree is within a Q15 step of the exact one (within half a unit of
    2^-30 where the corners lie on the scaled grid); None where it does not hold.  Triangles
    and trapezoids from their corners need nothing more; a degree table takes its log table
    (log) if it has one, else its Q15 degrees are shifted."""
    chain = inp.chain
    if chain is None:
        return replace(inp, table=log) if log is not None else inp
    if not all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return None
    scaled = _trapezoids(var)
    lo, hi = _raw_bounds(var)
    x = _physical(var, np.arange(lo, hi + 1))
    mu = np.stack([t.membership(x) for t in var.terms])
    position = (np.arange(len(var.terms))[:, None] * mu).sum(axis=0)
    ends = list(chain.starts[1:]) + [hi - lo + 1]
    starts, widths = [], []
    wide_one = 1 << 30
    for s, e, base in zip(chain.starts, ends, chain.bases):
        k = base >> chain.frac_bits
        exact = (position[s:e] - k) * wide_one
        a, b = scaled.corners[k + 1][:2] if k + 1 < len(var.terms) else (0, 0)
        if b - a <= 0 or exact.max() <= 0:  # no rising edge here: the upper term is 0
            if np.abs(exact).max() > 0:
                return None
            starts.append(0)
            widths.append(0)
            continue
        offset = (np.arange(s, e, dtype=np.int64) << scaled.shift) - a
        if offset.min() < 0 or offset.max() > b - a or b - a >= 1 << 16 or abs(a) >= 1 << 30:
            return None
        n = offset << 15
        q = n // (b - a)
        d = (q << 15) + ((((n - q * (b - a)) << 15) + ((b - a) >> 1)) // (b - a))
        if np.abs(d - exact).max() > 1 << 15:
            return None
        starts.append(int(a))
        widths.append(int(b - a))
    return replace(inp, chain=replace(chain, edge_shift=scaled.shift, edge_starts=tuple(starts),
                                      edge_widths=tuple(widths)))
