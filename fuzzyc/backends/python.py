"""IR -> a Python module (numpy only) with the same integer arithmetic as the C."""

from __future__ import annotations

from .. import ir
from .view import (below_one, bisector_view, combined_view, condition_view, environment, hedge_view, idle_integers,
                   level_folds, lifted_sets, lifted_sums, log_view, mask_integers, norm_view, precise_sums,
                   sampled_norms, strides)


def render(c: ir.Controller) -> dict[str, str]:
    text = environment().get_template("python/module.py.j2").render(
        c=c, masks=mask_integers(c) if c.strategy == "rules" else [],
        idle=idle_integers(c) if c.strategy == "rules" else [], strides=strides(c), bias=ir.TABLE_BIAS,
        implication_code=ir.SAMPLED_IMPLICATIONS, aggregation_code=ir.SAMPLED_AGGREGATIONS,
        defuzzify_code=ir.SAMPLED_DEFUZZIFIERS, sampled_defuzzifier=ir.sampled_defuzzifier,
        ends_centroid=ir.ENDS_CENTROID, lifted_sums=c.strategy == "rules" and lifted_sums(c),
        precise_sums=c.strategy == "rules" and precise_sums(c), below_one=c.strategy == "rules" and below_one(c),
        **bisector_view(c), **norm_view(c),
        **condition_view(c), **sampled_norms(c), **hedge_view(c), **combined_view(c), **level_folds(c),
        **lifted_sets(c), **log_view(c),
    )
    return {f"{c.name}.py": text}
