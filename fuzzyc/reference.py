"""The reference engine: exact floating-point inference over a checked model.

It is the oracle that the fixed-point backends are measured against, so it
takes no shortcuts.  Every output set is piecewise linear (clipped or scaled
triangles and trapezoids, aggregated by max, sum or a sum capped at 1), so
instead of sampling it the engine finds every kink of the aggregated set -- term
corners, the points where a clip level cuts a term, where two clipped terms cross
under max, and where a capped sum reaches 1 -- and integrates exactly between
consecutive kinks, where the set is linear.
Centroid, bisector and mean of maxima are therefore exact up to float rounding
(about 1e-12 of the output range).

Some cases are integrated by fuzzylite's discrete rule instead (`_discrete`,
the midpoint rule of its Centroid, Bisector and MeanOfMaximum, copied from
pyfuzzylite 8's fuzzylite/defuzzifier.py): a rule base with `resolution = N`
(an imported `Centroid N`, so that it agrees with fuzzylite to the last digit);
outputs with curved terms (gaussian, bell, ...), and implication or aggregation
operators that curve the set (einstein_product, probabilistic_sum, ...: see
`norms`), which leave no kinks to integrate between: they take
DEFAULT_RESOLUTION points.  The maxima of a probabilistic sum of linear sets are
exact all the same: they lie at the set's kinks (norms.KINKED_MAXIMA).

Inputs outside a universe are clamped to it, as the compiled controllers do.
Everything is vectorised over a batch of input rows.
"""

from __future__ import annotations

import warnings
from itertools import combinations

import numpy as np

from . import hedges, model, norms, terms

_CHUNK = 4096  # rows evaluated at once: bounds the memory of the kink arrays
# points of the discrete rule for curved output terms without a `resolution`
DEFAULT_RESOLUTION = 10_000
_SAMPLES = 1 << 22  # rows x points of one discrete integration at once
_TOL = 1e-12


class ReferenceEngine:
    """Exact inference.  `general=True` forces the kink-finding integration for
    every output (the tests compare it with the closed form used by default
    for max-min centroid outputs whose terms overlap at most pairwise)."""

    def __init__(self, rulebase: model.RuleBase, general: bool = False):
        self.rulebase = rulebase
        self.general = general
        self.input_names = [v.name for v in rulebase.inputs]
        self.output_names = [v.name for v in rulebase.outputs]
        self._column = {name: i for i, name in enumerate(self.input_names)}
        self._lo = np.array([v.lo for v in rulebase.inputs])
        self._hi = np.array([v.hi for v in rulebase.inputs])
        inf = rulebase.inference
        self._and = norms.T_NORMS[inf.and_]
        self._or = norms.S_NORMS[inf.or_]
        self._conjunctions = self._conjunction_groups()
        self._weights = np.array([r.weight for r in rulebase.rules])
        self._unweighted = bool(np.all(self._weights == 1.0))
        self._concluding = {var.name: self._conclusions(var) for var in rulebase.outputs}

    def _conjunction_groups(self):
        """When every rule is a plain conjunction of input terms (a table, the
        paper's bases): the rules grouped by the inputs they test, in the order
        they test them, with each one's term indices (the input's term count for
        `is any`), so that their strengths fold as whole columns; else None."""
        groups: dict[tuple[str, ...], list] = {}
        for i, rule in enumerate(self.rulebase.rules):
            conditions = rule.conditions
            if conditions is None:
                return None
            groups.setdefault(tuple(conditions), []).append((i, conditions))
        result = []
        for names, members in groups.items():
            terms = []
            for name in names:
                var = self.rulebase.input(name)
                terms.append(np.array([len(var.terms) if c[name] is None else var.term_index(c[name])
                                       for _, c in members]))
            result.append((names, np.array([i for i, _ in members]), terms))
        return result

    def _conjunctive_firing(self, x: np.ndarray, quantum: float | None) -> np.ndarray:
        """`firing` for plain conjunctions: each input term's degrees once, then the
        AND folded over the tested inputs in the rules' own order (the same numbers
        as the expression walk, a column of rules at a time).  Only the rules whose
        every tested term is above 0 somewhere in the batch are folded: every t-norm
        gives 0 where one degree is 0, so the others are 0 exactly, and a batch of
        neighbouring rows (`evaluate` sorts them) leaves most of a table's rules out."""
        degrees = {var.name: np.stack([t.membership(x[:, self._column[var.name]]) for t in var.terms]
                                      + [np.ones(len(x))], axis=1) for var in self.rulebase.inputs}
        if quantum is not None:
            degrees = {name: np.round(d / quantum) * quantum for name, d in degrees.items()}
        alive = {name: d.any(axis=0) for name, d in degrees.items()}
        ufunc = isinstance(self._and, np.ufunc)  # min, product: folded in place
        out = np.zeros((len(x), len(self.rulebase.rules)))
        for names, members, terms in self._conjunctions:
            live = np.ones(len(members), dtype=bool)
            for name, index in zip(names, terms):
                live &= alive[name][index]
            folded = None
            for name, index in zip(names, terms):
                d = degrees[name][:, index[live]]  # a copy (fancy indexing): free to fold into
                folded = d if folded is None else self._and(folded, d, out=folded) if ufunc else self._and(folded, d)
            out[:, members[live]] = 1.0 if folded is None else folded  # None: a row with every input '-'
        return out if self._unweighted else out * self._weights

    # ------------------------------------------------------------ public API

    def clamp(self, x) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.shape[1] != len(self.input_names):
            raise ValueError(f"expected {len(self.input_names)} input columns, got {x.shape[1]}")
        return np.clip(x, self._lo, self._hi)

    def firing(self, x, quantum: float | None = None) -> np.ndarray:
        """Firing strength of every rule (weight applied, before its conclusions'
        hedges): shape (N, rules).  A rule whose conditions read an output's
        degrees is evaluated after the rules that give them (the checker rules
        out loops).  With `quantum`, every input term's (hedged) degree is first
        rounded to a multiple of it (see evaluate)."""
        x = self.clamp(x)
        rules = self.rulebase.rules
        if not rules:
            return np.zeros((len(x), 0))
        if self._conjunctions is not None:
            return self._conjunctive_firing(x, quantum)
        strengths: dict[int, np.ndarray] = {}
        memberships: dict[tuple[str, str], np.ndarray] = {}  # each input term's degrees, once per call

        def strength(i: int) -> np.ndarray:
            if i not in strengths:
                strengths[i] = rules[i].weight * self._strength(rules[i].antecedent, x, degree, memberships,
                                                                quantum)
            return strengths[i]

        def degree(output: str, term: str) -> np.ndarray:
            levels = [hedges.apply(r.hedges_for(output), strength(i))
                      for i, r in enumerate(rules) if r.consequents.get(output) == term]
            aggregation = self.rulebase.inference_for(self.rulebase.output(output)).aggregation
            return norms.fold(norms.AGGREGATIONS[aggregation], levels) if levels else np.zeros(len(x))

        return np.stack([strength(i) for i in range(len(rules))], axis=1)

    def evaluate(self, x, quantum: float | None = None) -> np.ndarray:
        """Crisp outputs for each input row: shape (N, outputs).  With `quantum`,
        every input term's degree and every rule strength is first rounded to a
        multiple of it: what a machine whose degrees have that resolution can at
        best compute (verify measures against it where the exact answer hangs on a
        smaller difference: thin strengths, and the sums of degrees that a
        nilpotent or drastic norm tests against 1, which float rounding puts a
        hair's breadth either side)."""
        x = self.clamp(x)
        chunk = max(256, min(_CHUNK, (1 << 21) // max(1, len(self.rulebase.rules))))  # bounds the memory
        if len(x) <= chunk:
            return self._evaluate_chunks(x, chunk, quantum)
        order = np.lexsort(x.T[::-1])  # neighbours batched together (see _conjunctive_firing)
        out = np.empty((len(x), len(self.output_names)))
        out[order] = self._evaluate_chunks(x[order], chunk, quantum)
        return out

    def _evaluate_chunks(self, x: np.ndarray, chunk: int, quantum: float | None) -> np.ndarray:
        out = np.empty((len(x), len(self.output_names)))
        for start in range(0, len(x), chunk):
            rows = x[start:start + chunk]
            strengths = self.firing(rows, quantum)
            if quantum is not None:
                strengths = np.round(strengths / quantum) * quantum
            columns = {name: rows[:, i] for i, name in enumerate(self.input_names)}
            for j, var in enumerate(self.rulebase.outputs):
                out[start:start + chunk, j] = columns[var.name] = self._defuzzify(var, strengths, columns)
        return out

    def _output_pieces(self, x, output: int):
        """(x clamped, output `output`'s variable, its inference, its pieces at x): what
        area_fraction and maxima_band read the aggregated set from."""
        x = self.clamp(x)
        var = self.rulebase.outputs[output]
        return x, var, self.rulebase.inference_for(var), self._pieces(var, self.firing(x))

    def area_fraction(self, x, output: int, at: np.ndarray) -> np.ndarray:
        """Per input row, the share of output `output`'s aggregated set's area that
        lies left of `at` (on the discrete rule's points where the output takes it:
        the running sum up to the point nearest `at`); nan where the set is empty.

        A bisector is where it is 1/2.  Where one piece of the set holds half the
        area to 1e-4 (two far pieces alike), the bisector jumps from one to the
        other for a change that small: `verify` asks whether a compiled bisector
        splits the exact set to within the degrees' resolution there."""
        x, var, inference, pieces = self._output_pieces(x, output)
        at = np.asarray(at, dtype=float)
        if not pieces:  # no rule concludes it
            return np.full(len(x), np.nan)
        resolution = discrete_resolution(var, inference)
        with np.errstate(invalid="ignore", divide="ignore"):
            if resolution is not None:
                points = sample_points(var.lo, var.hi, resolution, inference.sampling)
                nearest = np.abs(points[None, :] - at[:, None]).argmin(axis=1)
                share = np.empty(len(x))
                for rows, sets in _sets_by_chunk(pieces, points, inference, len(x)):
                    running = np.cumsum(sets, axis=1)
                    share[rows] = running[np.arange(len(running)), nearest[rows]] / running[:, -1]
                return share
            a, b, ua, ub = _linear_pieces(pieces, var.lo, var.hi, inference)
            width = b - a
            left = np.clip(at[:, None] - a, 0.0, width)  # each linear piece's part left of `at`
            slope = np.where(width > 0, (ub - ua) / np.where(width > 0, width, 1.0), 0.0)
            part = left * (ua + (ua + slope * left)) / 2
            return part.sum(axis=1) / (width * (ua + ub) / 2).sum(axis=1)

    def maxima_band(self, x, output: int, at: np.ndarray, depths: tuple[float, ...],
                    within: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Per input row, how far output `output`'s aggregated set lies below its highest
        value at its highest point within `within` of `at` (gap, N: a compiled output is
        rounded to its step), or inf where, for a smallest (largest) of maxima, the set
        does not fall 2 within (or a cell of the discrete rule) left (right) of `at`: a
        point inside a plateau is no end of it; and for each depth d the mean of the
        points where the set is within d of its highest (means, N x len(depths)): the
        mean of maxima of the set with those points raised to its top, a set changed by
        at most d.  nan where the set is empty or the band has no length.

        The maxima are ill-posed where the set stays within a degree step of its top over
        a wide stretch or at two far peaks: the exact maximum moves by the output's width
        for a change of the set far below the degrees' resolution.  A point at most g
        below the top, where the set falls on its outer side, is the smallest (largest) of
        maxima of a set changed by 2g (raised there, lowered beside it) that keeps its
        plateaus flat, so `verify` asks whether a compiled maximum is that of a set within
        the degrees' resolution of the exact one."""
        x, var, inference, pieces = self._output_pieces(x, output)
        side = {"smallest_of_maxima": -1, "largest_of_maxima": 1}.get(inference.defuzzify, 0)  # its outer side
        at = np.asarray(at, dtype=float)
        gap, means = np.full(len(x), np.nan), np.full((len(x), len(depths)), np.nan)
        if not pieces:  # no rule concludes it
            return gap, means
        resolution = discrete_resolution(var, inference)
        with np.errstate(invalid="ignore", divide="ignore"):
            if resolution is not None:
                points = sample_points(var.lo, var.hi, resolution, inference.sampling)
                distance = np.abs(points[None, :] - at[:, None])
                near = (distance <= within) | (distance == distance.min(axis=1, keepdims=True))
                past = at + side * max(2 * within, points[1] - points[0])  # (a cell of the rule at least)
                outer = np.abs(points[None, :] - past[:, None]).argmin(axis=1)
                beyond = (past < var.lo) | (past > var.hi)
                for rows, y in _sets_by_chunk(pieces, points, inference, len(x)):
                    top = y.max(axis=1)
                    here = np.where(near[rows], y, 0.0).max(axis=1)
                    falls = beyond[rows] | (y[np.arange(len(y)), outer[rows]] < here) | (side == 0)
                    gap[rows] = np.where(top > 0, np.where(falls, top - here, np.inf), np.nan)
                    for k, depth in enumerate(depths):
                        band = (y > 0) & (y >= top[:, None] - depth)
                        means[rows, k] = (band * points).sum(axis=1) / band.sum(axis=1)
                return gap, means
            kinks = _kinks(pieces, var.lo, var.hi, inference)
            a, b, ua, ub = _linear_pieces(pieces, var.lo, var.hi, inference, kinks)
            top = np.maximum(ua, ub).max(axis=1)
            # the set's highest point within the window: at its ends or a kink inside it
            window = np.concatenate([(at - within)[:, None], (at + within)[:, None],
                                     np.where(np.abs(kinks - at[:, None]) <= within, kinks, at[:, None])], axis=1)
            here = _highest(pieces, window, inference).max(axis=1)
            past = (at + side * 2 * within)[:, None]
            outside = _highest(pieces, past, inference)[:, 0]
            falls = (outside < here) | (side == 0)
            gap = np.where(top > _TOL, np.where(falls, top - here, np.inf), np.nan)
            for k, depth in enumerate(depths):
                floor = (top - depth)[:, None]
                # each linear piece's stretch at or above the floor
                rise = np.where(ub != ua, (floor - ua) / np.where(ub != ua, ub - ua, 1.0), 0.0)
                cut = a + np.clip(rise, 0.0, 1.0) * (b - a)
                start = np.where(ua >= floor, a, np.where(ub >= floor, cut, b))
                end = np.where(ub >= floor, b, np.where(ua >= floor, cut, a))
                length = np.maximum(end - start, 0.0)
                means[:, k] = np.where(top > _TOL, (length * (start + end) / 2).sum(axis=1) / length.sum(axis=1), np.nan)
            return gap, means

    def __call__(self, **values: float) -> dict[str, float]:
        """Evaluate one point given by input name; returns {output: value}."""
        missing = set(self.input_names) - set(values)
        unknown = set(values) - set(self.input_names)
        if missing or unknown:
            raise KeyError(f"missing inputs {sorted(missing)}, unknown inputs {sorted(unknown)}")
        row = self.evaluate([[values[n] for n in self.input_names]])[0]
        return dict(zip(self.output_names, row.tolist()))

    # ------------------------------------------------------------ antecedents

    def _strength(self, expr: model.Expr, x: np.ndarray, degree, memberships: dict,
                  quantum: float | None = None) -> np.ndarray:
        """The degree of a condition; `degree(output, term)` gives an output's."""
        if isinstance(expr, model.Is):
            if expr.term is None:  # `is any`
                mu = np.ones(len(x))
            elif expr.output:
                mu = degree(expr.variable, expr.term)
            else:
                key = (expr.variable, expr.term)
                if key not in memberships:
                    memberships[key] = self.rulebase.input(expr.variable).term(expr.term).membership(
                        x[:, self._column[expr.variable]])
                mu = memberships[key]
            mu = hedges.apply(expr.hedges, mu)
            if quantum is not None and not expr.output:
                mu = np.round(mu / quantum) * quantum
            return 1.0 - mu if expr.negated else mu
        if isinstance(expr, model.Not):
            return 1.0 - self._strength(expr.operand, x, degree, memberships, quantum)
        if not expr.operands:  # a table row with every input '-': always applies
            return np.ones(len(x))
        values = [self._strength(o, x, degree, memberships, quantum) for o in expr.operands]
        return norms.fold(self._and if isinstance(expr, model.And) else self._or, values)

    # ------------------------------------------------------------ consequents

    def _conclusions(self, var: model.Variable):
        """The rules concluding `var`: (their strength columns, the term each
        concludes, the hedges of each conclusion or None when none has any, and
        per term of `var` the positions of its rules among them), found once, as a
        table of thousands of rules is evaluated many chunks at a time."""
        pairs = [(i, var.term_index(r.consequents[var.name]), r.hedges_for(var.name))
                 for i, r in enumerate(self.rulebase.rules) if var.name in r.consequents]
        columns = np.array([i for i, _, _ in pairs], dtype=np.intp)
        conclusions = np.array([t for _, t, _ in pairs], dtype=np.intp)
        hedged = tuple(h for _, _, h in pairs) if any(h for _, _, h in pairs) else None
        by_term = [np.nonzero(conclusions == t)[0] for t in range(len(var.terms))]
        return columns, conclusions, hedged, by_term

    def _pieces(self, var: model.Variable, strengths: np.ndarray):
        """(term, level) pairs whose implied sets aggregate to the output set.

        Under max aggregation only the strongest rule per term matters, and a point
        output (singleton, linear, formula) or a Tsukamoto one weighs each term by
        its rules' strengths aggregated (fuzzylite 8 groups them so); otherwise
        every rule contributes its own implied set."""
        columns, conclusions, hedged, by_term = self._concluding[var.name]
        if hedged is None:
            levels, positions = strengths, columns  # read in place: no copy of a whole table's columns
        else:
            levels = np.stack([hedges.apply(h, strengths[:, i]) for i, h in zip(columns, hedged)], axis=1)
            positions = np.arange(len(columns))
        n = len(strengths)
        inference = self.rulebase.inference_for(var)
        aggregation = inference.aggregation
        if aggregation == "max" or var.terms[0].is_point or inference.defuzzify == "tsukamoto":
            pieces = []
            # under max, only the rules that fire: a table's rules mostly do not in a batch of neighbours
            fired = levels.any(axis=0) if aggregation == "max" else None
            for term, mine in zip(var.terms, by_term):
                if fired is not None:  # the same as the fold: max is exact in any order, 0 the least level
                    mine = mine[fired[positions[mine]]]
                if not len(mine):
                    pieces.append((term, np.zeros(n)))
                elif aggregation == "max":
                    pieces.append((term, levels[:, positions[mine]].max(axis=1)))
                else:
                    pieces.append((term, norms.fold(norms.AGGREGATIONS[aggregation],
                                                    [levels[:, k] for k in positions[mine]])))
            return pieces
        return [(var.terms[k], levels[:, p]) for p, k in zip(positions, conclusions)]

    def _defuzzify(self, var: model.Variable, strengths: np.ndarray, inputs: dict[str, np.ndarray]) -> np.ndarray:
        pieces = self._pieces(var, strengths)
        inference = self.rulebase.inference_for(var)
        method = inference.defuzzify
        n = len(strengths)
        if not pieces:
            return np.full(n, var.fallback)
        if method == "tsukamoto":
            result = np.clip(_tsukamoto(pieces), var.lo, var.hi)
        elif var.terms[0].is_point:
            result = _points(pieces, inputs, method)
            if any(t.shape == "formula" for t in var.terms):  # a formula may leave the universe: held in it
                result = np.clip(result, var.lo, var.hi)
        elif discrete_resolution(var, inference) is not None:
            result = _discrete(pieces, var, inference, method, discrete_resolution(var, inference))
        elif not self.general and _pairwise_applies(var, inference):
            result = _pairwise_centroid(var, pieces)
        else:
            result = _areas(pieces, var.lo, var.hi, inference, method)
        return np.where(np.isnan(result), var.fallback, result)


def discrete_resolution(var: model.Variable, inference: model.Inference) -> int | None:
    """The points of the discrete rule for an area output, or None when it is
    integrated exactly: the declared resolution, else DEFAULT_RESOLUTION if a
    term is curved."""
    if (var.terms and var.terms[0].is_point) or inference.defuzzify == "tsukamoto":
        return None
    if inference.resolution is not None:
        return inference.resolution
    if any(not terms.is_piecewise_linear(t.shape) for t in var.terms):
        return DEFAULT_RESOLUTION
    if inference.implication not in norms.LINEAR_IMPLICATIONS:
        return DEFAULT_RESOLUTION  # the implied set is curved
    if inference.aggregation in norms.LINEAR_AGGREGATIONS:
        return None
    if inference.defuzzify in _MAXIMA and inference.aggregation in norms.KINKED_MAXIMA:
        return None  # the aggregated set is curved, but its maxima lie at its kinks
    return DEFAULT_RESOLUTION


# ---------------------------------------------------------------- discrete rule


def midpoints(lo: float, hi: float, resolution: int) -> np.ndarray:
    """fuzzylite's Op.midpoints: lo + (i + 0.5) (hi - lo) / resolution."""
    return lo + (np.array(range(resolution)) + 0.5) * ((hi - lo) / resolution)


def sample_points(lo: float, hi: float, resolution: int, sampling: str = "fuzzylite") -> np.ndarray:
    """The points of the discrete rule: fuzzylite's midpoints, or MATLAB's
    linspace(lo, hi, N) (`sampling = matlab`, the grid of evalfis)."""
    if sampling == "matlab":
        return np.linspace(lo, hi, resolution)
    return midpoints(lo, hi, resolution)


def _discrete(pieces, var: model.Variable, inference, method: str, resolution: int) -> np.ndarray:
    """fuzzylite's Centroid / Bisector / MeanOfMaximum at `resolution` midpoints
    (pyfuzzylite 8, fuzzylite/defuzzifier.py), the aggregated set sampled as its
    Aggregated term does: implication of each level and term, then aggregation."""
    x = sample_points(var.lo, var.hi, resolution, inference.sampling)
    out = np.empty(len(pieces[0][1]))
    for rows, total in _sets_by_chunk(pieces, x, inference, len(out)):
        out[rows] = (_matlab_rule if inference.sampling == "matlab" else _discrete_rule)(x[None, :], total, method)
    return out


def _sets_by_chunk(pieces, x: np.ndarray, inference, n: int):
    """(rows, their aggregated sets at the points x) for the n rows of `pieces`, as many rows
    at a time as _SAMPLES values hold, each term's degrees at x computed once."""
    memberships: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    step = max(1, _SAMPLES // len(x))
    for start in range(0, n, step):
        rows = slice(start, start + step)
        yield rows, _sampled_sets(pieces, x, inference, rows, memberships)


def _sampled_sets(pieces, x: np.ndarray, inference, rows: slice,
                  memberships: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> np.ndarray:
    """The aggregated sets of `rows` at the points x, as fuzzylite's Aggregated term
    samples them: implication of each level and term, then aggregation.
    `memberships` keeps each term's degrees at x and their support between calls."""
    memberships = {} if memberships is None else memberships
    implication = norms.T_NORMS[inference.implication]
    aggregation, in_place = norms.AGGREGATIONS[inference.aggregation], _IN_PLACE.get(inference.aggregation)
    total = np.zeros((len(pieces[0][1][rows]), len(x)))
    for term, level in pieces:
        if term.name not in memberships:
            mu = term.membership(x)
            support = np.nonzero(mu)[0]
            if len(support) and support[-1] - support[0] + 1 == len(support):  # one stretch: a view, no copy
                support = slice(support[0], support[-1] + 1)
            memberships[term.name] = mu, support
        mu, columns = memberships[term.name]
        h = level[rows, None]
        # each implied set folded in on its term's support only: elsewhere it is 0,
        # and every s-norm leaves a value unchanged by 0 (the same numbers, faster)
        if len(mu[columns]) and h.any():
            if in_place is not None and isinstance(columns, slice):
                in_place(total[:, columns], implication(h, mu[columns]))
            else:
                total[:, columns] = aggregation(total[:, columns], implication(h, mu[columns]))
    return total


def _probabilistic_sum_into(t: np.ndarray, d: np.ndarray) -> None:
    product = t * d
    t += d
    t -= product


# aggregations written into their first operand, in the same float operations as norms'
# (a + b - a b as (a + b) - (a b)): the discrete rule's time goes into them
_IN_PLACE = {
    "max": lambda t, d: np.maximum(t, d, out=t),
    "sum": lambda t, d: np.add(t, d, out=t),
    "bounded_sum": lambda t, d: np.minimum(np.add(t, d, out=t), 1.0, out=t),
    "probabilistic_sum": _probabilistic_sum_into,
}


def _matlab_rule(x: np.ndarray, y: np.ndarray, method: str) -> np.ndarray:
    """MATLAB's defuzz on its grid: the centroid and mean of maxima as fuzzylite's;
    the bisector is the first point where the running sum reaches half the total;
    the smallest / largest of maxima are the maxima's points of least / greatest
    absolute value."""
    if method in ("centroid", "mean_of_maxima"):
        return _discrete_rule(x, y, method)
    total = y.sum(axis=1)
    with np.errstate(invalid="ignore"):
        if method == "bisector":
            k = np.argmax(np.cumsum(y, axis=1) >= total[:, None] / 2, axis=1)
            return np.where(total > 0, x[0, k], np.nan)
        top = (y == y.max(axis=1, keepdims=True)) & (total[:, None] > 0)
        size = np.where(top, np.abs(x), np.inf if method == "smallest_of_maxima" else -np.inf)
        k = (np.argmin if method == "smallest_of_maxima" else np.argmax)(size, axis=1)
        return np.where(total > 0, x[0, k], np.nan)


def _discrete_rule(x: np.ndarray, y: np.ndarray, method: str) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        if method == "centroid":
            return (x * y).sum(axis=1) / y.sum(axis=1)
        if method == "bisector":
            area = np.nancumsum(y, axis=1)
            area = np.abs((area / area[:, [-1]]) - 0.5)
            index = area == area.min(axis=1, keepdims=True)
            chosen = np.where(index, x, np.nan)
        else:  # mean, smallest or largest of maxima
            top = (y > 0) & (y == y.max(axis=1, keepdims=True))
            chosen = np.where(top, x, np.nan)
        with warnings.catch_warnings():  # a row without any: nan, "mean of empty slice"
            warnings.simplefilter("ignore")
            return _OF_MAXIMA.get(method, np.nanmean)(chosen, axis=1)


# the maxima's reduction other than their mean: fuzzylite's SmallestOfMaximum and
# LargestOfMaximum (FCL's LM and RM)
_OF_MAXIMA = {"smallest_of_maxima": np.nanmin, "largest_of_maxima": np.nanmax}
_MAXIMA = ("mean_of_maxima", *_OF_MAXIMA)


# ---------------------------------------------------------------- singletons


def _points(pieces, inputs: dict[str, np.ndarray], method: str) -> np.ndarray:
    """Weighted average (or sum, or mean of maxima) of the points of singleton
    and linear terms, each weighted by its level: the centroid of a discrete set,
    and Takagi-Sugeno inference when the points move with the inputs."""
    n = len(pieces[0][1])
    positions = np.stack([np.broadcast_to(term.position(inputs), (n,)) for term, _ in pieces], axis=1)
    heights = np.stack([level for _, level in pieces], axis=1)
    if method == "weighted_sum":  # on a partition of unity the strengths already sum to one
        total = heights.sum(axis=1)
        return np.where(total > 0, (heights * positions).sum(axis=1), np.nan)
    if method in _OF_MAXIMA:
        top = heights.max(axis=1, keepdims=True)
        at_top = (heights >= top - _TOL) & (top > 0)
        with warnings.catch_warnings():  # a row where nothing fired: nan
            warnings.simplefilter("ignore")
            return _OF_MAXIMA[method](np.where(at_top, positions, np.nan), axis=1)
    if method == "mean_of_maxima":
        top = heights.max(axis=1, keepdims=True)
        at_top = (heights >= top - _TOL) & (top > 0)
        counts = at_top.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(counts > 0, (at_top * positions).sum(axis=1) / counts, np.nan)
    total = heights.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, (heights * positions).sum(axis=1) / total, np.nan)


def _tsukamoto(pieces) -> np.ndarray:
    """Tsukamoto: each term's inverse at its level (the point where it reaches the
    level), weighted by the level (fuzzylite's WeightedAverage of monotonic terms).
    An inverse may lie beyond the universe (a sigmoid reaches 0 at infinity); the
    caller clamps the average into it, as the compiled controllers do."""
    heights = np.stack([level for _, level in pieces], axis=1)
    positions = np.stack([terms.inverse(t.shape, t.params, level) for t, level in pieces], axis=1)
    active = heights > 0
    total = heights.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        moment = (heights * np.where(active, positions, 0.0)).sum(axis=1)
        return np.where(total > 0, moment / total, np.nan)


# ---------------------------------------------------------------- closed form


def _corners(term: model.Term) -> tuple[float, float, float, float]:
    p = term.params
    if term.shape == "rectangle":
        return (p[0], p[0], p[1], p[1])
    return p if term.shape == "trapezoid" else (p[0], p[1], p[1], p[2])


def _pairwise_applies(var: model.Variable, inference) -> bool:
    """Max-min centroid over terms of which at most two overlap anywhere, each
    pair ordered (left term's corners all left of the right one's)."""
    if (inference.implication, inference.aggregation, inference.defuzzify) != ("min", "max", "centroid"):
        return False
    if any(t.shape not in ("triangle", "trapezoid", "rectangle") for t in var.terms):
        return False
    return _overlap_pairs(var) is not None


def _overlap_pairs(var: model.Variable):
    shapes = [_corners(t) for t in var.terms]
    edges = sorted({x for s in shapes for x in s})
    for left, right in zip(edges, edges[1:]):
        middle = (left + right) / 2
        if sum(s[0] < middle < s[3] for s in shapes) > 2:
            return None
    pairs = []
    for f, g in combinations(range(len(shapes)), 2):
        if shapes[g][0] < shapes[f][0]:
            f, g = g, f
        (af, bf, cf, df), (ag, bg, cg, dg) = shapes[f], shapes[g]
        if df <= ag or dg <= af:
            continue
        if not (af <= ag and bf <= bg and cf <= cg and df <= dg):
            return None
        pairs.append((f, g, (ag, bg, cf, df)))
    return pairs


def _clipped(corners, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area and moment of min(h, trapezoid(a, b, c, d)), in closed form.

    At level s the set spans x_L = a + s (b - a) to x_R = d - s (d - c); the area
    is the integral of x_R - x_L over s in [0, h], the moment that of
    (x_R^2 - x_L^2) / 2."""
    a, b, c, d = corners
    width, slopes, skew, ends = d - a, (b - a) + (d - c), (b - a) - (d - c), a + d
    area = h * (width - slopes * h / 2)
    moment = h * (width * ends / 2 + (width * skew - slopes * ends) * h / 4 - slopes * skew * h * h / 6)
    return area, moment


def _pairwise_centroid(var: model.Variable, pieces) -> np.ndarray:
    """The max of clipped sets is their sum minus the pairwise minima, and the
    minimum of two clipped neighbours is their crossing region clipped at the
    lower level: a pseudo-trapezoid valid up to the height where they cross."""
    levels = [level for _, level in pieces]
    area = np.zeros_like(levels[0])
    moment = np.zeros_like(levels[0])
    for term, level in pieces:
        a, m = _clipped(_corners(term), level)
        area += a
        moment += m
    for f, g, corners in _overlap_pairs(var):
        ag, bg, cf, df = corners
        slopes = (bg - ag) + (df - cf)
        cap = 1.0 if slopes <= 0 else min(1.0, (df - ag) / slopes)
        a, m = _clipped(corners, np.minimum(np.minimum(levels[f], levels[g]), cap))
        area -= a
        moment -= m
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(area > _TOL * (var.hi - var.lo), moment / area, np.nan)


# ---------------------------------------------------------------- area sets


def _implied(term: model.Term, level: np.ndarray, y: np.ndarray, side: str, implication: str) -> np.ndarray:
    """One-sided value at y (N, M) of a term implied by its level (N,)."""
    xs, ms = terms.polyline(term.shape, term.params)
    if len(xs) > 1 and (np.diff(xs) > 0).all():
        # continuous inside its ends: numpy's interpolation, several times faster on the
        # kinks of many rows than the general one-sided limit (the same values to an ulp)
        mu = np.interp(y, xs, ms, left=0.0, right=0.0)
        mu[y == (xs[0] if side == "left" else xs[-1])] = 0.0
    else:
        mu = terms.one_sided(xs, ms, y, side)
    lv = level[:, None]
    return np.minimum(mu, lv) if implication == "min" else mu * lv


def _aggregate(pieces, y, side, inference) -> np.ndarray:
    return norms.fold(norms.AGGREGATIONS[inference.aggregation],
                      [_implied(t, lv, y, side, inference.implication) for t, lv in pieces])


def _highest(pieces, y, inference) -> np.ndarray:
    """The aggregated set at y, the greater of its one-sided limits (the top of a jump)."""
    return np.maximum(_aggregate(pieces, y, "left", inference), _aggregate(pieces, y, "right", inference))


def _kinks(pieces, lo: float, hi: float, inference) -> np.ndarray:
    """Sorted points (N, M) between which the aggregated set is linear."""
    n = len(pieces[0][1])
    static = [lo, hi]
    cuts = []
    for term, level in pieces:
        xs, ms = terms.polyline(term.shape, term.params)
        static.extend(xs.tolist())
        if inference.implication == "min":  # where the clip level cuts a sloped edge
            for j in range(len(xs) - 1):
                m0, m1 = ms[j], ms[j + 1]
                if m0 == m1:
                    continue
                t = (level - m0) / (m1 - m0)
                ok = (t > 0) & (t < 1)
                cuts.append(np.where(ok, xs[j] + t * (xs[j + 1] - xs[j]), lo))
    points = np.concatenate([np.tile(np.clip(static, lo, hi), (n, 1))] + [c[:, None] for c in cuts], axis=1)
    points = np.sort(points, axis=1)
    if inference.aggregation in norms.CAPPED_SUMS:
        return _where_sum_reaches_one(pieces, points, inference)
    if inference.aggregation != "max" or len(pieces) < 2:
        return points
    # under max, two implied sets may cross inside an interval: add each crossing
    a, b = points[:, :-1], points[:, 1:]
    fa = [_implied(t, lv, a, "right", inference.implication) for t, lv in pieces]
    fb = [_implied(t, lv, b, "left", inference.implication) for t, lv in pieces]
    crossings = [_sign_changes(a, b, fa[k] - fa[l], fb[k] - fb[l], lo) for k, l in _overlapping(pieces)]
    return np.sort(np.concatenate([points] + crossings, axis=1), axis=1)


def _sign_changes(a, b, da, db, elsewhere) -> np.ndarray:
    """Per interval [a, b], the point where a difference linear across it (da at a, db at b)
    changes sign, or `elsewhere` where it does not: where two implied sets cross, or a sum 1."""
    ok = da * db < 0
    with np.errstate(invalid="ignore", divide="ignore"):
        at = a + (b - a) * da / np.where(ok, da - db, 1.0)
    return np.where(ok, at, elsewhere)


def _where_sum_reaches_one(pieces, points: np.ndarray, inference) -> np.ndarray:
    """points (the sum's kinks) with each point between two of them where the sum
    of the implied sets, linear there, crosses 1: the kinks of min(1, sum)."""
    a, b = points[:, :-1], points[:, 1:]
    ua = np.add.reduce([_implied(t, lv, a, "right", inference.implication) for t, lv in pieces]) - 1.0
    ub = np.add.reduce([_implied(t, lv, b, "left", inference.implication) for t, lv in pieces]) - 1.0
    return np.sort(np.concatenate([points, _sign_changes(a, b, ua, ub, points[:, :1])], axis=1), axis=1)


def _overlapping(pieces):
    """Pairs of pieces whose supports overlap: only they can cross."""
    support = [terms.polyline(t.shape, t.params)[0][[0, -1]] for t, _ in pieces]
    return [(k, l) for k, l in combinations(range(len(pieces)), 2)
            if support[k][0] < support[l][1] and support[l][0] < support[k][1]]


def _linear_pieces(pieces, lo: float, hi: float, inference, points: np.ndarray | None = None):
    """(a, b, ua, ub), each (N, M): the aggregated set is linear from ua at a to ub at b."""
    points = _kinks(pieces, lo, hi, inference) if points is None else points
    a, b = points[:, :-1], points[:, 1:]
    return a, b, _aggregate(pieces, a, "right", inference), _aggregate(pieces, b, "left", inference)


def _areas(pieces, lo: float, hi: float, inference, method: str) -> np.ndarray:
    points = _kinks(pieces, lo, hi, inference)
    a, b, ua, ub = _linear_pieces(pieces, lo, hi, inference, points)
    width = b - a
    area = width * (ua + ub) / 2
    total = area.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        if method == "centroid":
            moment = width / 6 * (ua * (2 * a + b) + ub * (a + 2 * b))
            result = moment.sum(axis=1) / total
        elif method == "bisector":
            result = _bisector(a, width, ua, ub, area, total)
        elif method in _OF_MAXIMA:
            return _extreme_of_maxima(points, pieces, inference, method)
        else:
            result = _mean_of_maxima(points, a, b, ua, ub, pieces, inference)
            return result
    return np.where(total > _TOL * (hi - lo), result, np.nan)


def _bisector(a, width, ua, ub, area, total) -> np.ndarray:
    """The y that splits the area in two halves, solved exactly in its interval."""
    before = np.cumsum(area, axis=1) - area
    half = (total / 2)[:, None]
    inside = (before <= half) & (before + area >= half) & (area > 0)
    k = np.argmax(inside, axis=1)
    rows = np.arange(len(a))
    a0, w, u0, u1 = a[rows, k], width[rows, k], ua[rows, k], ub[rows, k]
    need = half[:, 0] - before[rows, k]
    slope = np.where(w > 0, (u1 - u0) / np.where(w > 0, w, 1.0), 0.0)
    # need = u0 s + slope s^2 / 2, for s in [0, w]
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = np.sqrt(np.maximum(u0 * u0 + 2 * slope * need, 0.0))
        quadratic = np.where(np.abs(slope) > _TOL, (disc - u0) / slope, need / u0)
    return a0 + np.clip(quadratic, 0.0, w)


def _mean_of_maxima(points, a, b, ua, ub, pieces, inference) -> np.ndarray:
    """Mean of the points where the set is highest: plateaus by length, else points.  A
    plateau is at the top at both ends and in the middle (norms.KINKED_MAXIMA: a curved
    set equal there is constant between)."""
    at_points = _highest(pieces, points, inference)
    top = at_points.max(axis=1)
    plateau = (np.abs(ua - top[:, None]) < _TOL) & (np.abs(ub - top[:, None]) < _TOL) & (b > a)
    if inference.aggregation not in norms.LINEAR_AGGREGATIONS:
        plateau &= np.abs(_aggregate(pieces, (a + b) / 2, "left", inference) - top[:, None]) < _TOL
    length = np.where(plateau, b - a, 0.0).sum(axis=1)
    middle = np.where(plateau, (b - a) * (a + b) / 2, 0.0).sum(axis=1)
    fresh = np.ones_like(points, dtype=bool)
    fresh[:, 1:] = points[:, 1:] != points[:, :-1]
    peak = (np.abs(at_points - top[:, None]) < _TOL) & fresh
    with np.errstate(invalid="ignore", divide="ignore"):
        by_points = (peak * points).sum(axis=1) / peak.sum(axis=1)
        result = np.where(length > 0, middle / np.where(length > 0, length, 1.0), by_points)
    return np.where(top > _TOL, result, np.nan)


def _extreme_of_maxima(points, pieces, inference, method: str) -> np.ndarray:
    """The first or last point where the set is highest.  The set is linear
    between kinks, so its maximum is reached at a kink, and a plateau begins and
    ends at one: the extreme kink at the top height is exact."""
    at_points = _highest(pieces, points, inference)
    top = at_points.max(axis=1)
    peak = np.abs(at_points - top[:, None]) < _TOL
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = _OF_MAXIMA[method](np.where(peak, points, np.nan), axis=1)
    return np.where(top > _TOL, result, np.nan)


class ControllerEngine:
    """Exact evaluation of a composed controller: its rule bases' reference
    engines, then the bindings in floating point (the wheel formula itself, not
    the table the compiler makes of it)."""

    def __init__(self, controller: model.Controller):
        self.controller = controller
        self.input_names = [v.name for v in controller.inputs]
        self.output_names = [v.name for v in controller.outputs]
        self._engines = [(rb, ReferenceEngine(rb)) for rb in controller.rulebases]
        self._lo = np.array([v.lo for v in controller.inputs])
        self._hi = np.array([v.hi for v in controller.inputs])

    def evaluate(self, x) -> np.ndarray:
        x = np.clip(np.atleast_2d(np.asarray(x, dtype=float)), self._lo, self._hi)
        values: dict[tuple[str | None, str], np.ndarray] = {}
        for i, name in enumerate(self.input_names):
            values[(None, name)] = x[:, i]
        for rb, engine in self._engines:
            columns = [self.input_names.index(v.name) for v in rb.inputs]
            out = engine.evaluate(x[:, columns])
            for j, var in enumerate(rb.outputs):
                values[(rb.name, var.name)] = out[:, j]

        def get(source: model.Source) -> np.ndarray:
            return values[(source.rulebase, source.variable)]

        for binding in self.controller.bindings:
            value = binding.value
            if isinstance(value, model.Pass):
                results = [get(value.source)]
            elif isinstance(value, model.Blend):
                var = self.controller.variable(value.weight)
                k = np.clip((get(value.weight) - var.lo) / (var.hi - var.lo), 0.0, 1.0)
                results = [k * get(value.first) + (1 - k) * get(value.second)]
            elif isinstance(value, model.Select):
                var = self.controller.variable(value.condition)
                high = get(value.condition) >= (var.lo + var.hi) / 2
                results = [np.where(high, get(value.first), get(value.second))]
            else:
                speed = np.clip(get(value.speed), *_bounds(self.controller.variable(value.speed)))
                steer = np.clip(get(value.steer), *_bounds(self.controller.variable(value.steer)))
                results = list(value.left_right(speed, steer))
            for name, result in zip(binding.outputs, results):
                values[(None, name)] = result
        return np.stack([values[(None, name)] for name in self.output_names], axis=1)


def _bounds(var: model.Variable) -> tuple[float, float]:
    return var.lo, var.hi
