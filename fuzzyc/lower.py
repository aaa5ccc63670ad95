"""Model -> fixed-point IR: quantise, tabulate, and choose a strategy.

Two strategies, both table-driven and integer-only (see `ir` for the exact
arithmetic):

* ``rules``: per input a segment table that gives the two active terms of a
  strong partition and their degrees, the corners of triangles and trapezoids
  in any other arrangement, or an interpolated degree table (curved terms);
  per input term a mask of the rules that term can fire, so an evaluation
  visits only the rules whose terms are all active.  Area outputs: the exact
  max-min (or max-product, disjoint terms) centroid from each term's area and
  moment polynomials of the clip level; the exact maxima of clipped or scaled
  trapezoids, and the exact bisector of their envelope or sum (`lower_bisector`);
  every other case sampled (`lower_sampled`).  Point outputs
  (singleton or linear terms, Takagi-Sugeno) take max or sum aggregation with
  the weighted average or weighted sum.
* ``surface``: the controller's outputs tabulated by the reference engine on a
  grid, multilinear interpolation between grid points.  It works for any rule
  base; its error depends on the grid, which the ROM budget bounds.

``auto`` takes ``rules`` where it applies (and fits a given ROM budget), else
``surface``.  Every bound that keeps the integer arithmetic from overflowing
is checked here or in the modules this one asks, on the actual tables, not assumed.

This module is the driver; each part with a job of its own lives beside it: the raw grid
(`lower_grid`), the inputs' Q15 tables (`lower_fuzzify`), the conditions' rows and programs
(`lower_conditions`), the decision on wide degrees (`lower_wide`, with `lower_log`'s -log2
tables), the outputs' methods (`lower_outputs`: one module per exact method,
`lower_centroid`, `lower_bisector`, `lower_maxima`, and the sampled one, `lower_sampled`),
the sizes (`lower_sizes`), and the surface strategy (`lower_surface`).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import replace

from . import ir, model
from .diagnostics import CompileError, Diagnostic, ERROR, Span
from .lower_conditions import _combined_name, _combined_terms, _flattened, _program
from .lower_fuzzify import ChainUnsupported, _chain, _table, _trapezoids
from .lower_grid import _clamped_raw, _input_common, _physical
from .lower_maxima import TRAPEZOID_SHAPES
from .lower_outputs import OutputUnsupported, _output
from .lower_sizes import _with_sizes
from .lower_surface import DEFAULT_SURFACE_BUDGET, _lower_surface
from .lower_wide import (_clipped_wide, _log_samples, _log_scaled, _log_tables, _needs_wide_degrees, _negated_on,
                         _not_tables, _thin_ratios, _widened)

C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline "
    "int long register restrict return short signed sizeof static struct switch typedef union "
    "unsigned void volatile while _Bool _Complex _Imaginary".split()
)


class Unsupported(Exception):
    """The rules strategy cannot represent this rule base exactly; says why."""


# ---------------------------------------------------------------- entry point


def lower(rb: model.RuleBase, source_path: str, source_text: str, strategy: str = "auto",
          rom_budget: int | None = None) -> ir.Controller:
    span = Span(source_path, rb.line, 1)
    _check_names(rb, span)
    sha = hashlib.sha256(source_text.encode("utf-8")).hexdigest()
    why = "asked for (--strategy surface)"
    if strategy in ("auto", "rules"):
        try:
            controller = _lower_rules(rb, source_path, sha)
        except Unsupported as reason:
            if strategy == "rules":
                raise CompileError([Diagnostic(
                    ERROR, f"rule base '{rb.name}' cannot use the rules strategy: {reason}", span,
                    "use --strategy surface (a tabulated control surface)")]) from None
            why = f"the rules strategy does not apply: {reason}"
        else:
            if strategy == "rules" or rom_budget is None or controller.sizes.rom <= rom_budget:
                return controller
            why = f"the rules strategy's {controller.sizes.rom} bytes exceed --rom-budget {rom_budget}"
    return replace(_lower_surface(rb, source_path, sha, rom_budget or DEFAULT_SURFACE_BUDGET, span), why=why)


def _check_names(rb: model.RuleBase, span: Span) -> None:
    problems = []
    if rb.name in C_KEYWORDS:
        problems.append(f"rule base name '{rb.name}' is a C keyword")
    upper = {}
    for var in rb.variables:
        key = var.name.upper()
        if key in upper:
            problems.append(f"variables '{upper[key]}' and '{var.name}' differ only in case, "
                            "so their C macros would collide")
        upper[key] = var.name
    if problems:
        raise CompileError([Diagnostic(ERROR, p, span) for p in problems])


# ---------------------------------------------------------------- rules strategy


def _lower_rules(rb: model.RuleBase, path: str, sha: str) -> ir.Controller:
    if rb.inference.and_ not in ir.Q15_ANDS + ir.WIDE_ANDS:
        raise Unsupported(f"'and = {rb.inference.and_}': the rules strategy has no integer fold of it")
    rb = _inlined_chains(rb)
    tested, hedged = _hedged_terms(rb)
    dnf = [_flattened(rule.antecedent, tested.inference) for rule in tested.rules]
    combined = _combined_terms(dnf)
    inputs = tuple(_fuzzifier(v, i, hedged.get(v.name, []), combined.get(v.name, [])) for i, v in enumerate(rb.inputs))
    if sum(len(i.terms) for i in inputs) > 255:
        raise Unsupported("the inputs have more than 255 terms, hedged ones included")
    rules = tuple(_rules(tested, inputs, dnf))
    if not rules:
        raise Unsupported("it has no rules")
    _check_conditions(rb, rules)
    logs = _log_tables(rb, inputs, rules)
    uncovered = _thin_ratios(rb, inputs, rules) if logs else None  # (None: not looked for yet)
    nots = _not_tables(rb, rules, logs) if _negated_on(rules, logs) else None
    if uncovered and _negated_on(rules, logs) and nots is None:
        logs = {}  # 'is not' beside an uncovered combination without its own tables: see _log_tables
    wide_degrees = _needs_wide_degrees(rb, inputs, rules, logs, uncovered)
    if wide_degrees:
        widened = tuple(_widened(v, replace(inp, nots=nots.get(inp.index, ())) if nots else inp, logs.get(inp.index))
                        for v, inp in zip(rb.inputs, inputs))
        wide_degrees = all(w is not None for w in widened)
        inputs = widened if wide_degrees else inputs
    # hedged conclusions make Q30 strengths of a Q15 AND's (ir: hedges), and so do wide degrees (ir:
    # fuzzify, wide), which the outputs keep as a wide AND's
    wide = rb.inference.and_ in ir.WIDE_ANDS or ir.hedged(rules) or wide_degrees
    try:
        outputs = tuple(_with_level_format(rb.inference_for(v), _output(rb, v, j), wide) for j, v in enumerate(rb.outputs))
    except OutputUnsupported as reason:
        raise Unsupported(str(reason)) from None
    outputs = _with_level_folds(rb, outputs, rules)
    rules = _with_firing_floor(rules, outputs)
    outputs = tuple(_with_rule_shift(o, rules) for o in outputs)
    if any(o.method == "weighted_sum" for o in outputs):
        _check_weighted_sum_hedges(rb, outputs, hedged)
        if ir.negated(rules):
            raise Unsupported("weighted_sum bounds the strengths' sum by the partitions of unity, which "
                              "'is not' breaks")
        conditions = [r.line for r in rules if r.condition]
        if conditions:  # (a NOT, an OR other than max)
            raise Unsupported(f"weighted_sum bounds the strengths' sum by the partitions of unity, which the "
                              f"condition on line {conditions[0]} (evaluated as an expression) can break")
        for var in rb.inputs:
            x = _physical(var, _clamped_raw(var))
            if sum(t.membership(x) for t in var.terms).max() > 1 + 1e-9:
                raise Unsupported(f"weighted_sum needs inputs whose degrees sum to at most one; those of "
                                  f"'{var.name}' sum to more somewhere")
    words = (len(rules) + 31) // 32
    masks = tuple(tuple(_mask(rules, i, t, words, inp) if t < inp.base_terms else (0,) * words
                        for t in range(len(inp.terms))) for i, inp in enumerate(inputs))
    if any(o.method == "weighted_sum" for o in outputs) and any(i.combined for i in inputs):
        raise Unsupported("weighted_sum bounds the strengths' sum by the partitions of unity, which a condition "
                          "testing one input twice ('is not' among them) can break")
    log_scaled = _log_scaled(rb, inputs, outputs, rules) if wide_degrees else False
    if log_scaled:
        sampled = tuple(_log_samples(v, o) if _clipped_wide(o) else o for v, o in zip(rb.outputs, outputs))
        log_scaled = all(o is not None for o in sampled)  # (else the outputs keep their Q15 samples, unscaled)
        outputs = sampled if log_scaled else outputs
    controller = ir.Controller(
        name=rb.name, source_path=path, source_sha256=sha, strategy="rules", and_op=rb.inference.and_,
        or_op=rb.inference.or_,
        inputs=inputs, outputs=outputs, rules=rules, masks=masks, mask_words=words,
        idle=tuple(_mask(rules, i, -1, words, inp) for i, inp in enumerate(inputs)),
        wide_degrees=wide_degrees, log_scaled=log_scaled,
    )
    return _with_sizes(controller)


def _check_conditions(rb: model.RuleBase, rules) -> None:
    """The bounds of the rules' condition programs (ir: strength, condition): uint16
    codes with the input in the high byte, at most 65535 of them (uint16 offsets)."""
    if any(r.condition for r in rules) and len(rb.inputs) > 0xFF:
        raise Unsupported("a condition evaluated as an expression addresses at most 255 inputs")
    if sum(len(r.condition) for r in rules) > 0xFFFF:
        raise Unsupported("the conditions evaluated as expressions have more than 65535 steps")


def _check_weighted_sum_hedges(rb: model.RuleBase, outputs, hedged: dict) -> None:
    """A weighted sum's shift holds the sum of its strengths within the partitions of
    unity; of the hedges, in a condition (`hedged`, per input) or a conclusion, only
    `very` (x^2 <= x) never raises a strength."""
    for out in outputs:
        if out.method != "weighted_sum":
            continue
        for name, pairs in hedged.items():
            for base, words in pairs:
                if any(h != "very" for h in words):
                    raise Unsupported(f"weighted_sum bounds the strengths' sum by the partitions of unity, which "
                                      f"the condition '{name} is {' '.join(words + (base,))}' can raise")
        for rule in rb.rules:
            raising = [h for h in rule.hedges_for(out.name) if h != "very"]
            if raising:
                raise Unsupported(f"weighted_sum bounds the strengths' sum by the partitions of unity, which the "
                                  f"hedge '{raising[0]}' in the conclusion on line {rule.line} can raise")


def _with_firing_floor(rules, outputs) -> tuple[ir.Rule, ...]:
    """The rules with the hedge code FIRES last on every hedged conclusion of an output
    that reads Q15 strengths or levels (levels "q15": a weighted sum, sets folded rule by
    rule): a hedged strength below half a Q15 step (`very` of a strength below 2^-8)
    would round to 0 there, so the output would take its default where the reference
    engine's rule still fires (ir: hedges).  The other outputs lift their levels instead."""
    q15 = {o.index for o in outputs if o.levels == "q15"}
    if not q15 or not ir.hedged(rules):
        return rules
    result = []
    for rule in rules:
        chains = tuple(chain + (ir.FIRES,) if chain and j in q15 else chain for j, chain in enumerate(rule.hedges))
        if any(len(chain) > ir.MAX_HEDGES for chain in chains):
            raise Unsupported(f"a conclusion on line {rule.line} has {ir.MAX_HEDGES} hedges; this "
                              f"output takes at most {ir.MAX_HEDGES - 1}")
        result.append(replace(rule, hedges=chains))
    return tuple(result)


def _conclusion_hedges(rb: model.RuleBase, rule: model.Rule) -> tuple[tuple[int, ...], ...]:
    """Per output, the codes of the rule's conclusion hedges, innermost (last written)
    first (ir: hedges); () when it has none."""
    if not rule.then_hedges:
        return ()
    for output, words in rule.then_hedges:
        if len(words) > ir.MAX_HEDGES:
            raise Unsupported(f"the conclusion on '{output}' on line {rule.line} has {len(words)} hedges; the "
                              f"rules strategy takes at most {ir.MAX_HEDGES}")
    return tuple(tuple(ir.HEDGE_CODES[h] for h in reversed(rule.hedges_for(var.name))) for var in rb.outputs)


def _with_rule_shift(output: ir.Output, rules) -> ir.Output:
    """A centroid of summed sets: the shift of each rule's area and moment that keeps the
    sum over every rule concluding the output (each at most ONE << COORD_BITS) within 2^30."""
    if (output.method != "centroid" or output.sample_aggregation == "max") and not output.below_one:
        return output
    return replace(output, rule_shift=max(0, math.ceil(math.log2(max(1, ir.concluding(rules, output.index))))))


# the aggregations whose sets folded rule by rule are kept lifted (ir: sampled, lifted): those
# with a simple form in the lifted domain (lambda S(a, b) of lambda a and lambda b)
LIFTED_AGGREGATIONS = ("sum", "bounded_sum", "normalized_sum", "probabilistic_sum")


def _with_level_format(inf: model.Inference, output: ir.Output, wide: bool) -> ir.Output:
    """The output with the format of its levels (see `ir`, levels): normalised where its
    value does not change when all its levels are scaled alike (a weighted average of
    points; product implication under max aggregation, whose scaled sets scale
    alike), wide where a sampled set clips them (min implication under max); the
    polynomial centroid of clipped sets is normalised too under a product AND, its
    powers of the level shifted back by the lift (ir: centroid); the maxima of the other
    t-norms' sets stay Q15 (T(peak, h) is no multiple of h).  Thin firing (products
    of small degrees) then keeps all 15 bits of its levels' ratios.

    Per AND: the wide ones (product, einstein_product: about a product / 2 for small
    degrees) lift clipped levels, as their wide strengths hold more than Q15 can (a
    centre of sums, folded rule by rule, lifts each rule's wide strength: "wide"); the
    Q15 ones (min, and bounded_difference, drastic_product, nilpotent_minimum, whose
    strengths are exact multiples of a Q15 step, and hamacher_product, never below half
    the smaller degree, so as coarse as min) have nothing below a step to lift, unless a
    conclusion hedges their strengths (`very`: a square, as thin as a product): `wide`
    says whether the strengths are Q30 (a wide AND, or some hedged conclusion).

    Sets folded rule by rule (ir: sampled, lifted) keep "wide" too: under product
    implication (a Q15 strength of a few steps scales a term to a few distinct samples,
    whatever the AND) and under min implication on Q30 strengths, for the aggregations
    with a lifted form (LIFTED_AGGREGATIONS); and the summed maxima of product-scaled
    sets, whose maxima do not move when the strengths are scaled alike (ir: maxima; a
    summed bisector reads the wide strengths themselves, ir: maxima, bisector); and the
    maxima of a probabilistic sum, which do move (1 - prod(1 - v) is no sum): it reads
    the wide strengths themselves, in Q30, under product implication (mu w in Q30 keeps
    a thin rule's slope where Q15 rounds it flat) and under min implication on Q30
    strengths (ir: maxima, probabilistic)."""
    if output.method == "singletons" or (inf.implication == "product" and inf.aggregation == "max"
                                         and output.method in ("centroid", "maxima", "sampled")):
        return replace(output, levels="normalised")
    if output.method in ("centroid", "maxima") and inf.aggregation == "max" and inf.implication == "min" and wide:
        return replace(output, levels="normalised")  # clipped: lifted (ir: centroid, maxima)
    if output.method == "sampled" and inf.implication == "min" and inf.aggregation == "max":
        return replace(output, levels="wide")
    if output.method == "centroid" and output.sample_aggregation == "sum" \
            and (wide or output.implication == "bounded_difference"):
        return replace(output, levels="wide")  # the centre of sums lifts its rules' wide strengths (ir: centroid)
    if (output.method == "sampled" and output.sample_aggregation in LIFTED_AGGREGATIONS
            and (inf.implication == "product" or (inf.implication == "min" and wide))):
        return replace(output, levels="wide")  # a set folded rule by rule, lifted (ir: sampled, lifted)
    if (output.method == "maxima" and output.defuzzify != "bisector" and output.sample_aggregation == "sum"
            and inf.implication == "product"):
        return replace(output, levels="wide")  # summed maxima of scaled sets: the strengths lifted alike (ir: maxima)
    if (output.method == "maxima" and output.sample_aggregation == "probabilistic_sum"
            and (inf.implication == "product" or (inf.implication == "min" and wide))):
        return replace(output, levels="wide")  # a probabilistic sum's maxima: the wide strengths in Q30 (ir: maxima)
    return output


def _with_level_folds(rb: model.RuleBase, outputs: tuple[ir.Output, ...], rules) -> tuple[ir.Output, ...]:
    """Each output's fold of its terms' levels (ir: levels): max or sum, as its
    aggregation says.  An output that reads no levels (a set folded rule by rule:
    sample_aggregation other than max) folds like those that do when they agree, so
    that the evaluation keeps one fold for all (and its code is that of one fold)."""
    reading = {rb.inference_for(v).aggregation for v, o in zip(rb.outputs, outputs) if o.sample_aggregation == "max"}
    unread = reading.pop() if len(reading) == 1 else "max"
    folds = [rb.inference_for(v).aggregation if o.sample_aggregation == "max" else unread
             for v, o in zip(rb.outputs, outputs)]
    summing = [o.index for o, fold in zip(outputs, folds) if fold == "sum"]
    shift = _sum_shift(rules, summing)
    return tuple(replace(o, level_fold=fold, sum_shift=shift if fold == "sum" else 0)
                 for o, fold in zip(outputs, folds))


def _sum_shift(rules, summing: list[int]) -> int:
    """The shift that keeps a term's sum of wide strengths (each at most 2^30) within
    2^30, from the most rules concluding one term of the outputs that sum their levels,
    one shift for all of them (one constant in the code when every output sums).  Exact
    under a Q15 AND (its wide strengths end in 15 zero bits); under a wide AND a term's
    sum of n strengths loses under n 2^(shift - 30)."""
    counts: dict[tuple[int, int], int] = {}
    for rule in rules:
        for j in summing:
            if rule.consequents[j] != ir.NO_TERM:
                counts[(j, rule.consequents[j])] = counts.get((j, rule.consequents[j]), 0) + 1
    shift = max(0, math.ceil(math.log2(max(counts.values(), default=1))))
    if shift > 14:
        raise Unsupported(f"a term is concluded by {max(counts.values())} rules; the sum of levels takes at most 2^14")
    return shift


def _inlined_chains(rb: model.RuleBase) -> model.RuleBase:
    """The rule base with every condition on an output's term (`Power is low`)
    replaced by the disjunction of the conditions of the rules concluding it: under
    max aggregation that degree is the largest of their strengths, which is what
    `or = max` makes of their antecedents (weights 1, no conclusion hedges)."""
    if not any(r.reads_outputs for r in rb.rules):
        return rb
    if rb.inference.or_ != "max":
        raise Unsupported("a condition on an output is inlined as an 'or' of its rules' conditions, which needs "
                          "'or = max'")

    def degree(atom: model.Is) -> model.Expr:
        if atom.hedges:
            raise Unsupported(f"the hedge in '{model.expr_text(atom)}' is not tabulated for a condition on an output")
        if rb.inference_for(rb.output(atom.variable)).aggregation != "max":
            raise Unsupported(f"a condition on output '{atom.variable}' needs its aggregation to be max")
        sources = [r for r in rb.rules if r.consequents.get(atom.variable) == atom.term]
        if any(r.weight != 1.0 for r in sources):
            raise Unsupported(f"a condition on '{atom.variable} is {atom.term}' reads weighted rules")
        if any(r.hedges_for(atom.variable) for r in sources):
            raise Unsupported(f"a condition on '{atom.variable} is {atom.term}' reads rules with hedged conclusions")
        inner = model.Or(tuple(rewrite(r.antecedent) for r in sources))  # no rule: never true
        return model.Not(inner) if atom.negated else inner

    def rewrite(expr: model.Expr) -> model.Expr:  # the checker ruled out loops
        return model.map_atoms(expr, lambda atom: degree(atom) if atom.output else atom)

    return replace(rb, rules=tuple(replace(r, antecedent=rewrite(r.antecedent)) for r in rb.rules))


def _hedged_terms(rb: model.RuleBase) -> tuple[model.RuleBase, dict[str, list[tuple[str, tuple[str, ...]]]]]:
    """The rule base with every hedged condition `d is very far` testing a term of
    its own, "very far" (no term name has a space), for `_rules`, and per input the
    (base term, hedges) of those terms: the controller hedges the base term's degree
    at run time (ir: fuzzify, hedged), so the input keeps its fuzzifier.  A condition
    with `any` among its hedges is always true (every hedge keeps 1 at 1): `is any`."""
    wanted: dict[str, list[tuple[str, tuple[str, ...]]]] = {}

    def as_hedged(atom: model.Is) -> model.Is:
        if not atom.hedges or atom.term is None:
            return atom
        if "any" in atom.hedges:
            return replace(atom, term=None, hedges=())
        if (atom.term, atom.hedges) not in wanted.setdefault(atom.variable, []):
            wanted[atom.variable].append((atom.term, atom.hedges))
        return replace(atom, term=" ".join(atom.hedges + (atom.term,)), hedges=())

    rules = tuple(replace(r, antecedent=model.map_atoms(r.antecedent, as_hedged)) for r in rb.rules)
    return replace(rb, rules=rules), {name: pairs for name, pairs in wanted.items() if pairs}


def _fuzzifier(var: model.Variable, index: int, hedged: list[tuple[str, tuple[str, ...]]],
               combined: list[tuple[tuple[str, bool], ...]]) -> ir.Input:
    """A strong partition gets the exact segment table; any other partition the
    interpolated table of its active terms' degrees; the hedged and the combined
    terms follow (ir: fuzzify).  An input without terms (only linear output terms
    weigh it) has no fuzzifier."""
    if not var.terms:
        return ir.Input(**_input_common(var, index), chain=None, points=0)
    common = _input_common(var, index)
    if hedged:
        base, longest = max(hedged, key=lambda pair: len(pair[1]))
        if len(longest) > ir.MAX_HEDGES:
            raise Unsupported(f"the condition '{var.name} is {' '.join(longest + (base,))}' has {len(longest)} "
                              f"hedges; the rules strategy takes at most {ir.MAX_HEDGES}")
        common["terms"] += tuple(" ".join(words + (base,)) for base, words in hedged)
        common["hedged"] = tuple((var.term_index(base), tuple(ir.HEDGE_CODES[h] for h in reversed(words)))
                                 for base, words in hedged)
    if combined:
        named = common["terms"]
        common["terms"] += tuple(_combined_name(parts) for parts in combined)
        common["combined"] = tuple(tuple(named.index(t) | (ir.NEGATED if negated else 0) for t, negated in parts)
                                   for parts in combined)
    if len(common["terms"]) > ir.NEGATED - 1:
        raise Unsupported(f"input '{var.name}' has more than {ir.NEGATED - 1} terms, hedged ones included")
    try:
        return ir.Input(**common, chain=_chain(var), points=0)
    except ChainUnsupported as reason:
        chain_reason = Unsupported(str(reason))
    if all(t.shape in TRAPEZOID_SHAPES for t in var.terms):
        return ir.Input(**common, chain=None, points=0, trapezoids=_trapezoids(var))
    table = _table(var)
    if table is None:
        raise chain_reason
    return ir.Input(**common, chain=None, points=0, table=table)


def _splits(rb: model.RuleBase) -> bool:
    """Whether a rule whose condition is an OR may be one rule per alternative: under
    'or = max' where every output aggregates by max, the strongest alternative decides
    alike (else its rows are OR-ed into one strength, ir: strength)."""
    return rb.inference.or_ == "max" and all(rb.inference_for(v).aggregation == "max" for v in rb.outputs)


def _rules(rb: model.RuleBase, inputs: tuple[ir.Input, ...], dnf: list):
    """The IR rules, one per conjunction of each antecedent (`dnf`, per rule: split,
    or alternatives OR-ed into the last: see _splits), testing the inputs' terms
    (hedged and combined ones included); under an AND that rounds (ir.ORDERED_ANDS)
    each keeps the order its condition names the inputs in.  A condition that does
    not flatten (an expression in `dnf`) is one rule with its program (ir: strength,
    condition) and every literal DONT_CARE, so that `_mask` puts it in every input's
    idle mask: a NOT can make it fire where none of its terms is active (`not (a is x
    and b is y)` is 1 there), so it must be a candidate everywhere."""
    column = {var.name: i for i, var in enumerate(rb.inputs)}
    splits = _splits(rb)
    for rule, conjunctions in zip(rb.rules, dnf):
        hedged = _conclusion_hedges(rb, rule)  # (split by `or` under max: a hedge is monotone, so exact)
        if not isinstance(conjunctions, list):
            yield ir.Rule((ir.DONT_CARE,) * len(rb.inputs), _consequent_terms(rb, rule.consequents),
                          round(rule.weight * ir.ONE), rule.line,
                          hedges=hedged, condition=tuple(_program(conjunctions, column, inputs)))
            continue
        for k, conj in enumerate(conjunctions):
            literals = []
            for var in rb.inputs:
                if var.name not in conj:
                    literals.append(ir.DONT_CARE)
                else:
                    term, negated = conj[var.name]
                    name = _combined_name(term) if isinstance(term, tuple) else term
                    literals.append(inputs[column[var.name]].terms.index(name) | (ir.NEGATED if negated else 0))
            or_next = not splits and k + 1 < len(conjunctions)
            consequents = _consequent_terms(rb, {} if or_next else rule.consequents)
            order = tuple(column[name] for name in conj) if rb.inference.and_ in ir.ORDERED_ANDS else ()
            weight = ir.ONE if or_next else round(rule.weight * ir.ONE)
            yield ir.Rule(tuple(literals), consequents, weight, rule.line, order, or_next, () if or_next else hedged)


def _consequent_terms(rb: model.RuleBase, then: dict[str, str]) -> tuple[int, ...]:
    """Per output: the index of the term `then` concludes on it, or NO_TERM."""
    return tuple(var.term_index(then[var.name]) if var.name in then else ir.NO_TERM for var in rb.outputs)


def _needed_term(inp: ir.Input, slot: int) -> int | None:
    """The fuzzified term that must be active for the term in `slot` to be non-zero
    (ir: fuzzify): itself, a hedged term's base, a combined term's first un-negated
    literal's; None where none must be (every literal of a combined term negated)."""
    kind, k = inp.term_kind(slot)
    if kind == "base":
        return slot
    if kind == "hedged":
        return inp.hedged[k][0]
    return next((_needed_term(inp, p) for p in inp.combined[k] if not p & ir.NEGATED), None)


def _mask(rules, input_index: int, term: int, words: int, inp: ir.Input) -> tuple[int, ...]:
    """The rules that term `term` of the input can make fire (term -1: the rules
    that need none of its terms, which every term's mask holds too), with those
    whose hedged or combined terms need it (ir: fuzzify), and those with an `any`
    conclusion, which gives its term a level of 1 whatever the strength (the
    reference engine's hedge, 0 included)."""
    wanted = None if term < 0 else term
    bits = 0
    earlier = False  # an earlier row of the same rule fits: its last row is a candidate too
    for r, rule in enumerate(rules):
        literal = rule.literals[input_index]
        fits = literal == ir.DONT_CARE or bool(literal & ir.NEGATED) or _needed_term(inp, literal) in (None, wanted) \
            or any(ir.HEDGE_CODES["any"] in chain for chain in rule.hedges)
        if fits or (earlier and not rule.or_next):
            bits |= 1 << r
        earlier = (earlier or fits) and rule.or_next
    return tuple((bits >> (32 * w)) & 0xFFFFFFFF for w in range(words))
