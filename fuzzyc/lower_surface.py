"""The surface strategy: a rule base's outputs tabulated by the reference engine on a grid.

It works for any rule base (`lower.lower` takes it where the rules strategy does not apply or
does not fit the ROM budget, or where it is asked for): the grid has as many points along
each input as the budget allows, the same number on every axis (fewer where an input has
fewer raw values), and the backends interpolate multilinearly between them (ir: surface).
Its error depends on the grid, which the budget bounds.
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import product

import numpy as np

from . import ir, model
from .diagnostics import CompileError, Diagnostic, ERROR, Span
from .lower_grid import _input_common, _physical, _raw_bounds, _step
from .lower_sizes import _with_sizes
from .reference import ReferenceEngine


DEFAULT_SURFACE_BUDGET = 8192  # bytes of grid when the surface strategy has no budget given


def _lower_surface(rb: model.RuleBase, path: str, sha: str, budget: int, span: Span) -> ir.Controller:
    n_out = len(rb.outputs)
    spans = [hi - lo for lo, hi in map(_raw_bounds, rb.inputs)]
    points = 2
    while True:
        bigger = [min(points + 1, s + 1) for s in spans]
        if bigger == [min(points, s + 1) for s in spans] or math.prod(bigger) * n_out * 2 > budget:
            break
        points += 1
    counts = [min(points, s + 1) for s in spans]
    if math.prod(counts) * n_out * 2 > budget:
        raise CompileError([Diagnostic(
            ERROR, f"a control surface of rule base '{rb.name}' needs at least "
                   f"{math.prod(counts) * n_out * 2} bytes, more than the ROM budget of {budget}", span)])
    axes = []
    for var, count in zip(rb.inputs, counts):
        lo, hi = _raw_bounds(var)
        axes.append(_physical(var, lo + np.arange(count) * (hi - lo) / (count - 1)))
    grid = np.array(list(product(*axes)))
    values = ReferenceEngine(rb).evaluate(grid)
    surface = []
    for j, var in enumerate(rb.outputs):
        lo, hi = _raw_bounds(var)
        raw = np.clip(np.round(values[:, j] / float(_step(var))), lo, hi).astype(int)
        surface.append(tuple(int(v) for v in raw))
    inputs = tuple(ir.Input(**_input_common(v, i), chain=None, points=c)
                   for i, (v, c) in enumerate(zip(rb.inputs, counts)))
    outputs = []
    for j, var in enumerate(rb.outputs):
        lo, hi = _raw_bounds(var)
        step = _step(var)
        outputs.append(ir.Output(
            name=var.name, index=j, raw_lo=lo, raw_hi=hi, step_num=step.numerator, step_den=step.denominator,
            unit=var.unit, terms=tuple(t.name for t in var.terms),
            default_raw=round(Fraction(repr(var.fallback)) / step), method="surface"))
    controller = ir.Controller(
        name=rb.name, source_path=path, source_sha256=sha, strategy="surface", and_op=rb.inference.and_,
        inputs=inputs, outputs=tuple(outputs), surface=tuple(surface),
    )
    return _with_sizes(controller)
