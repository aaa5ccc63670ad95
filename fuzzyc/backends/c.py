"""IR -> a C99 header and source: const tables and integer code only."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ir
from .view import (below_one, bisector_view, combined_view, condition_view, environment, hedge_view, level_folds,
                   lifted_sets, lifted_sums, log_view, norm_view, precise_sums, offsets, sampled_norms, strides)


@dataclass(frozen=True)
class _Table:
    id: int
    chain: ir.Chain


@dataclass(frozen=True)
class _Variable:
    kind: str
    tag: str  # IN or OUT, in macro names
    name: str
    unit: str | None
    terms: tuple[str, ...]
    raw_lo: int
    raw_hi: int
    step_num: int
    step_den: int


def _variables(c: ir.Controller) -> list[_Variable]:
    return [_Variable(kind, tag, v.name, v.unit, v.terms, v.raw_lo, v.raw_hi, v.step_num, v.step_den)
            for kind, tag, group in (("input", "IN", c.inputs), ("output", "OUT", c.outputs)) for v in group]


@dataclass(frozen=True)
class _DegreeTable:
    id: int
    table: ir.Table


def _rules_view(c: ir.Controller) -> dict:
    tables: list[_Table] = []
    degree_tables: list[_DegreeTable] = []
    table_of = []
    for inp in c.inputs:  # identical tables are emitted once
        if inp.chain is not None:
            same = next((t for t in tables if t.chain == inp.chain), None)
            if same is None:
                same = _Table(len(tables), inp.chain)
                tables.append(same)
        elif inp.trapezoids is not None:  # its corners are listed per input
            table_of.append(None)
            continue
        elif inp.table is not None:
            same = next((t for t in degree_tables if t.table == inp.table), None)
            if same is None:
                same = _DegreeTable(len(degree_tables), inp.table)
                degree_tables.append(same)
        else:  # no terms: nothing to fuzzify
            table_of.append(None)
            continue
        table_of.append(same.id)
    # indexed by each output's first term: outputs of the other kind hold zeros there
    zero = ir.Polynomial(0, 0, 0, 0, 0)
    polys = [p for o in c.outputs for p in (o.polys or (zero,) * len(o.terms))]
    positions = [p for o in c.outputs for p in (o.positions or (0,) * len(o.terms))]
    sampled = [o for o in c.outputs if o.method == "sampled"]
    sample_starts, sample_counts, sample_offsets, sample_values = [], [], [], []
    for o in c.outputs:
        for t in range(len(o.terms)):
            values = o.sample_values[t] if o.method == "sampled" else ()
            sample_starts.append(o.sample_starts[t] if values else 0)
            sample_counts.append(len(values))
            sample_offsets.append(len(sample_values))
            sample_values.extend(values)
    trapezoid_inputs = [i for i in c.inputs if i.trapezoids is not None]
    corner_first = {}
    trapezoid_corners: list[tuple[int, int, int, int]] = []
    for i in trapezoid_inputs:
        corner_first[i.index] = len(trapezoid_corners)
        trapezoid_corners.extend(i.trapezoids.corners)
    maxima = [o for o in c.outputs if o.method == "maxima"]
    # outputs folded rule by rule outside the sampled method: maxima and centroids of summed sets
    summed = [o for o in maxima if o.sample_aggregation != "max"]
    summed_centroids = [o for o in c.outputs
                        if (o.method == "centroid" and o.sample_aggregation != "max") or o.below_one]
    concluding = [ir.concluding(c.rules, o.index) for o in c.outputs]
    # the maxima proper, beside the exact bisectors (ir: maxima, bisector): each reader emitted where used
    extrema = [o for o in maxima if o.defuzzify != "bisector"]
    depth = max((len(r.members) for o in c.outputs for r in o.overlaps), default=0)
    bisector_sizes = ir.bisector_sizes(c.outputs, c.rules)
    return dict(
        maxima=bool(maxima), maxima_terms=max([len(o.terms) for o in maxima] or [1]),
        maxima_corners=[z for o in c.outputs for z in (o.corners or ((0, 0, 0, 0),) * len(o.terms))],
        trapezoid_inputs=trapezoid_inputs, trapezoid_corners=trapezoid_corners, corner_first=corner_first,
        sampled=bool(sampled), total_samples=sum(o.samples for o in c.outputs),
        sample_first=offsets(o.samples for o in c.outputs), sample_start=sample_starts,
        sample_count=sample_counts, sample_offset=sample_offsets, sample_values=sample_values or [0],
        sample_positions=[p for o in c.outputs for p in o.sample_positions],
        position_first=offsets(len(o.sample_positions) for o in c.outputs),
        per_rule=any(o.sample_aggregation != "max" for o in sampled),
        summed_maxima=bool(summed),
        **bisector_view(c),
        maxima_extrema=bool(extrema),  # read_maxima (referenced wherever some maxima output is no bisector)
        reads_levels=not c.outputs or not all(o.method == "maxima" and o.defuzzify == "bisector"
                                              and o.sample_aggregation != "max" for o in c.outputs),
        summed_extrema=any(o.sample_aggregation != "max" for o in extrema),
        bisector_traps=bisector_sizes[0], bisector_kinks=bisector_sizes[1],
        summed_centroids=bool(summed_centroids),
        lifted_sums=lifted_sums(c), precise_sums=precise_sums(c), below_one=below_one(c),
        rule_shifts=[o.rule_shift if o in summed_centroids else 0xFF for o in c.outputs],
        summed_first=offsets(concluding[o.index] if o in summed else 0 for o in c.outputs),
        summed_rules=max(1, sum(concluding[o.index] for o in summed)),
        summed_kinks=max([4 * len(o.terms) + 2 * concluding[o.index] for o in summed] or [1]),
        implication_code=ir.SAMPLED_IMPLICATIONS, aggregation_code=ir.SAMPLED_AGGREGATIONS,
        defuzzify_code=ir.SAMPLED_DEFUZZIFIERS, sampled_defuzzifier=ir.sampled_defuzzifier,
        ends_centroid=ir.ENDS_CENTROID,
        chain_tables=tables, table_of=table_of, degree_tables=degree_tables, bias=ir.TABLE_BIAS,
        **log_view(c),
        chain_inputs=[i for i in c.inputs if i.chain is not None],
        table_inputs=[i for i in c.inputs if i.table is not None],
        first_term=offsets(len(i.terms) for i in c.inputs), total_terms=sum(len(i.terms) for i in c.inputs),
        # an input without terms starts at the end of degree[]; no rule reads it, but
        # the compiler cannot see that, so the array gets a spare slot
        degree_slots=sum(len(i.terms) for i in c.inputs) + any(not i.terms for i in c.inputs),
        out_first=offsets(len(o.terms) for o in c.outputs),
        total_out_terms=sum(len(o.terms) for o in c.outputs),
        overlap_first=offsets(len(o.overlaps) for o in c.outputs),
        polys=polys if any(o.method == "centroid" or o.below_one for o in c.outputs) else [],
        positions=positions if any(o.method in ("singletons", "weighted_sum") for o in c.outputs) else [],
        singleton_outputs=any(o.method == "singletons" for o in c.outputs),
        level_forms={o.levels for o in c.outputs},
        levels_vary=any(o.levels != "q15" for o in c.outputs),  # outputs[] carries each output's format
        term_weights=[w for o in c.outputs for w in (o.term_weights or (ir.ONE,) * len(o.terms))]
        if any(o.term_weights for o in c.outputs) else [],
        weighted_sums=any(o.method == "weighted_sum" for o in c.outputs),
        divides=any(o.method in ("centroid", "singletons", "sampled") for o in c.outputs),
        overlaps=[_overlap_row(r, depth) for o in c.outputs for r in o.overlaps],
        overlap_depth=depth,
        lifted=any(o.method in ("centroid", "maxima") and o.levels == "normalised" and o.implication == "min"
                   for o in c.outputs),
        weighted=any(r.weight != ir.ONE for r in c.rules),
        **norm_view(c), **condition_view(c), **sampled_norms(c), **hedge_view(c), **combined_view(c),
        **level_folds(c), **lifted_sets(c),
        linear=[row for o in c.outputs for row in (o.linear or ((0,) * (len(c.inputs) + 1),) * len(o.terms))]
        if any(o.linear for o in c.outputs) else [],
    )


def _overlap_row(r: ir.Overlap, depth: int) -> dict:
    """An overlap row as the C holds it: its members as a bit mask too, so that a row
    with a member that does not fire is skipped by one test, and padded to `depth`."""
    return dict(mask=sum(1 << t for t in r.members), members=r.members + (0,) * (depth - len(r.members)),
                size=len(r.members), cap=r.cap, start=r.start, sign=r.sign, poly=r.poly)


def render(c: ir.Controller) -> dict[str, str]:
    env = environment()
    view = dict(c=c, P=c.name.upper(), variables=_variables(c), strides=strides(c))
    if c.strategy == "rules":
        view.update(_rules_view(c))
    return {
        f"{c.name}.h": env.get_template("c/header.h.j2").render(**view),
        f"{c.name}.c": env.get_template("c/source.c.j2").render(**view),
    }
