"""The jinja2 environment shared by the backends, and the view of an IR they print."""

from __future__ import annotations

from functools import lru_cache

import jinja2

from .. import ir
from ..resources import data_dir


def _ints(values) -> str:
    return ", ".join(str(int(v)) for v in values)


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(data_dir("templates"))),
        undefined=jinja2.StrictUndefined, keep_trailing_newline=True, trim_blocks=True,
        lstrip_blocks=True, autoescape=False,
    )
    env.filters["ints"] = _ints
    env.filters["pyrepr"] = repr
    env.filters["pytuple"] = lambda values: repr(tuple(int(v) for v in values))
    env.filters["upper_id"] = lambda name: name.upper()
    env.filters["add_suffix"] = lambda text, suffix: f"{text}{suffix}"
    env.filters["packed_hedges"] = ir.packed_hedges
    env.filters["packed"] = ir.packed
    return env


def strides(c: ir.Controller) -> list[int]:
    """Surface strategy: index step of each input in the flattened grid."""
    result, stride = [], 1
    for inp in reversed(c.inputs):
        result.append(stride)
        stride *= inp.points
    return list(reversed(result))


def _integer(words) -> int:
    return sum(w << (32 * k) for k, w in enumerate(words))


def mask_integers(c: ir.Controller) -> list[list[int]]:
    """Rules strategy: each mask as one integer of rule bits (for Python)."""
    return [[_integer(words) for words in per_input] for per_input in c.masks]


def idle_integers(c: ir.Controller) -> list[int]:
    """Rules strategy: each input's idle mask as one integer of rule bits (for Python)."""
    return [_integer(words) for words in c.idle]


def log_view(c: ir.Controller) -> dict:
    """The log tables' constants (ir: fuzzify, wide, table), where some input has one, and the
    'is not' tables (ir: fuzzify, wide, not) laid end to end: per negated term its slot in
    degree[] (not_terms) and where its values start in not_values."""
    not_terms, not_values = [], []
    for inp, first in zip(c.inputs, offsets(len(i.terms) for i in c.inputs)):
        for t, values in inp.nots:
            not_terms.append(dict(slot=first + t, start=len(not_values), input=inp.index, raw_lo=inp.raw_lo,
                                  raw_hi=inp.raw_hi, name=inp.name, term=inp.terms[t]))
            not_values.extend(values)
    return dict(log_tables=any(i.table is not None and i.table.log for i in c.inputs), exp2=ir.EXP2_Q30, log2=ir.LOG2_Q10,
                log_frac=ir.LOG_FRAC, log_zero=ir.LOG_ZERO,
                # 'is not' on scaled log tables (ir: fuzzify, scaled, log_not), unless it has its own tables
                log_not=c.log_scaled and ir.negated(c.rules) and not not_terms,
                not_tables=bool(not_terms), not_terms=not_terms, not_values=not_values)


def norm_view(c: ir.Controller) -> dict:
    """How the rules' AND and OR fold (ir: strength): wide_and, its strengths folded in
    Q30 (a wide AND, or min on wide degrees: wide_degrees, ir: fuzzify, wide); ordered, the literals folded in the order each condition names them;
    or_groups, some rule's alternatives OR-ed by or_op into one strength; conditions,
    some rule's condition evaluated as an expression (condition_view); or_wide, whether
    the OR of wide strengths is used (by either); wide_products, whether the
    wide_product helper is used (by the AND or the OR)."""
    or_groups = any(r.or_next for r in c.rules)
    conditions = any(r.condition for r in c.rules)
    return dict(wide_and=c.and_op in ir.WIDE_ANDS or c.wide_degrees, wide_degrees=c.wide_degrees,
                ordered=ir.folds_in_rule_order(c.and_op, c.rules),
                or_groups=or_groups, or_op=c.or_op, conditions=conditions, or_wide=or_groups or conditions,
                # (a product on wide degrees folds by wide_product30: wide_product only for the weights)
                wide_products=(c.and_op in ir.WIDE_ANDS and not (c.wide_degrees and c.and_op == "product"))
                or (c.wide_degrees and any(r.weight != ir.ONE for r in c.rules))
                or ((or_groups or conditions) and c.or_op in ("probabilistic_sum", "einstein_sum", "hamacher_sum")))


def condition_view(c: ir.Controller) -> dict:
    """The rules' condition programs (ir: strength, condition) as both backends hold them:
    every code in rule order (condition_code), rule r's from condition_first[r] to
    condition_first[r + 1], and the stack depth they need."""
    first = offsets((len(r.condition) for r in c.rules), end=True)
    return dict(condition_code=[code for r in c.rules for code in r.condition], condition_first=first,
                condition_depth=max(1, ir.condition_depth(c.rules)))


def offsets(counts, *, end: bool = False) -> list[int]:
    """The running sums 0, n0, n0 + n1, ...: where each run of these lengths starts when
    they are laid end to end in one array, and with `end`, where the last one ends too
    (one more than counts: run r is then [first[r], first[r + 1]))."""
    result, total = [], 0
    for n in counts:
        result.append(total)
        total += n
    return result + [total] if end else result


def sampled_norms(c: ir.Controller) -> dict:
    """Whether some sampled output implies by a t-norm other than min and product
    (sampled_t_norms) or aggregates by an s-norm other than max and the sums
    (sampled_s_norms): their Q15 folds are emitted only then (ir: sampled); whether
    some maxima output tops its terms by such a t-norm (maxima_t_norms, ir: maxima),
    and then every output term's grid peak (0 for the other outputs' terms); whether
    some sampled output reads its maxima at its samples' points (sampled_maxima); whether
    some maxima output is of a bounded (saturated_maxima) or probabilistic sum, on Q15
    strengths (probabilistic_maxima) or wide ones (wide_probabilistic, levels "wide"; ir: maxima)."""
    sampled = [o for o in c.outputs if o.method == "sampled"]
    peaked = any(o.peaks for o in c.outputs if o.method == "maxima")
    return dict(sampled_t_norms=any(ir.SAMPLED_IMPLICATIONS[o.implication] >= 3 for o in sampled),
                sampled_s_norms=any(ir.SAMPLED_AGGREGATIONS[o.sample_aggregation] >= 4 for o in sampled),
                maxima_t_norms=peaked,
                sampled_maxima=any(o.sample_positions for o in sampled),  # their points (ir: sampled, maxima)
                saturated_maxima=any(o.method == "maxima" and o.defuzzify != "bisector"
                                     and ir.SAMPLED_AGGREGATIONS[o.sample_aggregation] == 2 for o in c.outputs),
                probabilistic_maxima=any(o.method == "maxima" and o.sample_aggregation == "probabilistic_sum"
                                         and o.levels != "wide" for o in c.outputs),
                wide_probabilistic=any(o.method == "maxima" and o.sample_aggregation == "probabilistic_sum"
                                       and o.levels == "wide" for o in c.outputs),
                maxima_peaks=[p for o in c.outputs for p in (o.peaks or (0,) * len(o.terms))] if peaked else [])


def hedge_view(c: ir.Controller) -> dict:
    """Whether some conclusion is hedged (ir: hedges), whether some input has hedged
    terms (hedged_terms, ir: fuzzify), and the hedge codes both use: the templates
    emit the arithmetic of those only, and none for a base without them."""
    codes = {code for r in c.rules for chain in r.hedges for code in chain}
    codes |= {code for inp in c.inputs for _, chain in inp.hedged for code in chain}
    hedged_terms = [(i, inp.first_slot("hedged") + k, base, ir.packed(chain)) for i, inp in enumerate(c.inputs)
                    for k, (base, chain) in enumerate(inp.hedged)]
    return dict(hedged=any(r.hedges for r in c.rules), hedged_terms=hedged_terms, hedge_codes=sorted(codes))


def combined_view(c: ir.Controller) -> dict:
    """The inputs' combined terms (ir: fuzzify, combined), for both backends to gate their
    code on (none for a base without them) and for the C's table: each one's slot in
    degree[], its input's first slot, its first literal in combined_parts and how many."""
    combined_terms, combined_parts = [], []
    for inp, first in zip(c.inputs, offsets(len(i.terms) for i in c.inputs)):
        for k, parts in enumerate(inp.combined):
            slot = inp.first_slot("combined") + k
            combined_terms.append(dict(slot=first + slot, first_term=first, first_part=len(combined_parts),
                                       parts=len(parts), input=inp.name, term=inp.terms[slot]))
            combined_parts.extend(parts)
    return dict(combined_terms=combined_terms, combined_parts=combined_parts)


def lifted_sums(c: ir.Controller) -> bool:
    """Whether the centres of sums lift their rules' wide strengths (ir: centroid): under a
    wide AND (levels "wide"), all of them, as the AND is the controller's."""
    return any((o.method == "centroid" and o.sample_aggregation != "max" and o.levels == "wide") or o.below_one
               for o in c.outputs)


def precise_sums(c: ir.Controller) -> bool:
    """Whether the lifted centres of sums take each power of the strength beyond the first
    after the multiply (ir: centroid, summed, bounded difference): some is of bounded
    differences, whose area of a triangle is quadratic in the strength alone."""
    return any((o.method == "centroid" and o.sample_aggregation != "max" and o.implication == "bounded_difference")
               or o.below_one for o in c.outputs)


def below_one(c: ir.Controller) -> bool:
    """Whether some sampled output takes its centre of sums where its rules' strengths
    sum to at most 1 (ir: sampled, below one)."""
    return any(o.below_one for o in c.outputs)


def bisector_view(c: ir.Controller) -> dict:
    """Whether some output takes the exact bisector (ir: maxima, bisector), under max or under
    a sum, and whether some sum is capped at 1 (capped_bisectors: bounded or normalized)."""
    bisectors = [o for o in c.outputs if o.method == "maxima" and o.defuzzify == "bisector"]
    return dict(bisectors=bool(bisectors), max_bisectors=any(o.sample_aggregation == "max" for o in bisectors),
                sum_bisectors=any(o.sample_aggregation != "max" for o in bisectors),
                capped_bisectors=any(ir.SAMPLED_AGGREGATIONS[o.sample_aggregation] == 2 for o in bisectors))


def lifted_sets(c: ir.Controller) -> dict:
    """Whether some sampled output folds its rules' sets lifted (lifted_sets, ir: sampled,
    lifted) and whether some summed maxima output lifts its rules' strengths alike
    (lifted_maxima, ir: maxima): levels "wide" on an output that reads no levels; whether
    some summed maxima output reads its rules' wide strengths (wide_maxima: the lifted ones,
    and a probabilistic sum's, not lifted)."""
    per_rule = [o for o in c.outputs if o.sample_aggregation != "max" and o.levels == "wide"]
    return dict(lifted_sets=any(o.method == "sampled" for o in per_rule),
                lifted_maxima=any(o.method == "maxima" and o.sample_aggregation != "probabilistic_sum"
                                  for o in per_rule),
                wide_maxima=any(o.method == "maxima" for o in per_rule))


def level_folds(c: ir.Controller) -> dict:
    """How the levels fold the rules' wide strengths (ir: levels): fold "max" or "sum"
    when every output folds so, with the one sum_shift of the summing outputs, printed
    as constants; else "mixed", each output's fold and shift read per output."""
    folds = {o.level_fold for o in c.outputs}
    shifts = {o.sum_shift for o in c.outputs if o.level_fold == "sum"}
    return dict(fold=folds.pop() if len(folds) == 1 else "mixed", sum_shift=max(shifts, default=0))
