"""The bytes a lowered controller's generated code takes (ir.Sizes): its tables (ROM),
one per fuzzifier, mask, rule column and output, as the C lays them out, and the stack of
one evaluation (RAM), counted from the IR alone.

`compile --report` prints them and `--rom-budget` decides by them (`lower.lower` takes the
control surface where the rules strategy's tables exceed the budget), so they must follow
the C templates; kept apart from the driver, as they read the finished IR and nothing of
the model.
"""

from __future__ import annotations

from dataclasses import replace

from . import ir


def _overlap_bytes(out: ir.Output) -> int:
    """The C's overlap rows: member mask, polynomial, cap, start, sign, the members' count
    and the members (padded to the deepest), in 2-byte alignment."""
    deepest = max((len(r.members) for r in out.overlaps), default=0)
    return (20 + deepest + 1) // 2 * 2 * len(out.overlaps)


def _eval_ram(c: ir.Controller) -> int:
    """Bytes of the automatic arrays that the C's NAME_eval declares (templates/c/rules.c.j2,
    in the order it declares them), those of the defuzzifiers it calls (each is called from
    one place, so gcc inlines them, where they do not share the stack), and a few scalars: the
    stack of one evaluation, but for the registers the compiler saves and spills
    (tests/test_level_folds.py holds it against gcc's -fstack-usage)."""
    outs = c.outputs
    every_maxima = [o for o in outs if o.method == "maxima"]
    bisectors = [o for o in every_maxima if o.defuzzify == "bisector"]  # the exact bisectors (ir: maxima)
    maxima = [o for o in every_maxima if o.defuzzify != "bisector"]
    summed = [o for o in maxima if o.sample_aggregation != "max"]  # summed maxima: kinks of the sums
    fired = [o for o in every_maxima if o.sample_aggregation != "max"]  # the firing lists: theirs, summed bisectors'
    fired_rules = [ir.concluding(c.rules, o.index) for o in fired]
    # the exact bisectors' arrays (ir.bisector_sizes): T trapezoids (5 words) and K kinks;
    # the max path keeps the trapezoids, two words a trapezoid and two a kink, the sum path the
    # trapezoids, four words a kink and some 12 scalars
    traps, kinks = ir.bisector_sizes(c.outputs, c.rules)
    centres = [o for o in outs if o.method == "centroid" and o.sample_aggregation != "max"]  # centres of sums
    summed_rules = [ir.concluding(c.rules, o.index) for o in summed]
    lifted = [o for o in outs if o.method == "sampled" and o.sample_aggregation != "max" and o.levels == "wide"]
    words = (
        sum(len(i.terms) for i in c.inputs) + any(not i.terms for i in c.inputs)  # degree (and a spare slot)
        # scaled log tables: lg (as degree), each table's cell, the scale (ir: fuzzify, scaled)
        + (sum(len(i.terms) for i in c.inputs) + any(not i.terms for i in c.inputs) + len(c.inputs) + 1
           if c.log_scaled else 0)
        # 'is not' tables: nl, each negated curved term's -log2(1 - degree) (ir: fuzzify, wide, not)
        + (sum(len(i.terms) for i in c.inputs) + any(not i.terms for i in c.inputs) if any(i.nots for i in c.inputs)
           else 0)
        + sum(len(o.terms) for o in outs)  # level
        + len(outs) * any(o.method in ("centroid", "maxima") and o.levels == "normalised"
                          and o.implication == "min" for o in outs)  # lift
        + len(outs) * (2 + any(o.levels == "wide" for o in centres) if centres else 0)  # rule_area, _moment, _lift
        # set_lift, and fold_lifted inlined into the rules' loop: its seven scalars (n, now, h, cap, k,
        # v, p) a lifted output, as gcc keeps more of them on the stack the more lifted outputs share
        # the loop (the 47 such random seeds of 0-199 against -fstack-usage on the CPU32 and x86-64)
        + (len(outs) + 7 * len(lifted) if lifted else 0)
        + (2 * max(1, sum(fired_rules)) + len(outs) if fired else 0)  # fired_term, fired_strength, fired
        + c.mask_words  # candidates
        + len(c.inputs) * any(o.linear for o in outs)  # offset
        + sum(o.samples for o in outs)  # set
        + c.mask_words * any(i.table or i.trapezoids for i in c.inputs)  # active, in those fuzzifiers' loops
        + (4 * max(len(o.terms) for o in maxima) if maxima else 0)  # read_maxima's lefts, rights, lengths, middles
        + (2 * max(4 * len(o.terms) + 2 * n for o, n in zip(summed, summed_rules)) if summed else 0)  # its xs, vs
        + (7 * traps + 2 * kinks if any(o.sample_aggregation == "max" for o in bisectors) else 0)
        + (5 * traps + 4 * kinks + 12 if any(o.sample_aggregation != "max" for o in bisectors) else 0)
        + ir.condition_depth(c.rules)  # the conditions' stack (ir: strength, condition)
        + 4)  # scalars
    return 4 * words


def _with_sizes(c: ir.Controller) -> ir.Controller:
    tables: list[tuple[str, int]] = []
    if c.strategy == "rules":
        sharing: dict[object, list[str]] = {}
        for inp in c.inputs:  # identical tables are emitted once; inputs without terms have none
            if inp.chain or inp.table or inp.trapezoids:
                sharing.setdefault(inp.chain or inp.table or inp.trapezoids, []).append(inp.name)
        for fuzzifier, names in sharing.items():
            if isinstance(fuzzifier, ir.Trapezoids):
                tables.append((f"term corners of {' '.join(names)}", 16 * len(fuzzifier.corners) + 8))
            elif isinstance(fuzzifier, ir.Chain):
                tables.append((f"segments of {' '.join(names)}", len(fuzzifier.cells) + 8 * len(fuzzifier.starts)
                               + 2 * len(fuzzifier.edge_widths)))  # (wide: edge start, width; no slope)
            else:
                tables.append((f"degree table of {' '.join(names)}",
                               len(fuzzifier.first) + 2 * len(fuzzifier.degrees)))
        if any(i.table is not None and i.table.log for i in c.inputs):
            tables.append(("exp2 of the log tables", 4 * len(ir.EXP2_Q30)))
        nots = [(inp.name, inp.terms[t], len(v)) for inp in c.inputs for t, v in inp.nots]
        for name, term, count in nots:  # C: the values, and a not_term row each (ir: fuzzify, wide, not)
            tables.append((f"'is not' table of {name} {term}", 2 * count + 8))
        idle = len(c.inputs) if any(i.table or i.trapezoids for i in c.inputs) else 0  # C: with those fuzzifiers
        tables.append(("rule masks", 4 * c.mask_words * (sum(len(i.terms) for i in c.inputs) + idle)))
        tables.append(("rule literals", len(c.rules) * len(c.inputs)))
        tables.append(("rule consequents", len(c.rules) * len(c.outputs)))
        if ir.folds_in_rule_order(c.and_op, c.rules):
            tables.append(("rule order", len(c.rules) * len(c.inputs)))
        if any(r.weight != ir.ONE for r in c.rules):
            tables.append(("rule weights", 2 * len(c.rules)))
        if ir.hedged(c.rules):
            tables.append(("conclusion hedges", 2 * len(c.rules) * len(c.outputs)))
        if any(r.condition for r in c.rules):  # C: the codes, and each rule's first code (ir: strength, condition)
            tables.append(("rule conditions", 2 * (sum(len(r.condition) for r in c.rules) + len(c.rules) + 1)))
        if len({o.level_fold for o in c.outputs}) > 1:
            tables.append(("level folds", len(c.outputs)))  # C: each output's sum shift, or 0xFF for max
        for out in c.outputs:
            tables.append((f"{out.name} defuzzification",
                           10 * len(out.polys) + _overlap_bytes(out) + 2 * len(out.positions)
                           + 4 * sum(len(row) for row in out.linear)
                           + 6 * len(out.sample_starts) + 2 * sum(len(v) for v in out.sample_values)
                           + 2 * len(out.sample_positions)
                           + 8 * len(out.corners)))
        if any(out.peaks for out in c.outputs):  # C: one per term of every output (ir: maxima)
            tables.append(("maxima grid peaks", 2 * sum(len(out.terms) for out in c.outputs)))
        ram = _eval_ram(c)
    else:
        for out, values in zip(c.outputs, c.surface):
            tables.append((f"{out.name} surface", 2 * len(values)))
        ram = 4 * (2 * len(c.inputs) + 8)
    return replace(c, sizes=ir.Sizes(rom=sum(b for _, b in tables), ram=ram, tables=tuple(tables)))
