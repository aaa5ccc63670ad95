"""model.Controller -> ir.Composite: lower every used rule base, then the bindings.

Blends and selections are integer stages; the wheel computation table is a
bilinear lookup table over Speed x Steer, tabulated here from the formula in
`model.Wheels` (linear in Speed, so two points along Speed are exact; 2.5
degrees along Steer).
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from . import ir, model
from .lower import _check_names, lower
from .lower_grid import _input_common, _raw_bounds, _step
from .diagnostics import Span

STEER_SPACING = 2.5  # degrees between wheel-table points along Steer


def lower_controller(controller: model.Controller, source_path: str, sources: dict[str, str],
                     strategy: str = "auto", rom_budget: int | None = None) -> ir.Composite:
    """Each used rule base is lowered from its own file, exactly as compiling that
    file would, so its generated files are the same bytes either way."""
    span = Span(source_path, controller.line, 1)
    fake = model.RuleBase(controller.name, controller.inputs, controller.outputs, (), line=controller.line)
    _check_names(fake, span)
    parts = tuple(lower(rb, rb.source_path, sources[rb.source_path], strategy, rom_budget)
                  for rb in controller.rulebases)
    source_text = sources[source_path]
    names = [v.name for v in controller.inputs]
    part_inputs = tuple(tuple(names.index(v.name) for v in rb.inputs) for rb in controller.rulebases)
    slot, part_slots = len(names), []
    for rb in controller.rulebases:
        part_slots.append(slot)
        slot += len(rb.outputs)
    output_slot = slot
    slots = {}
    for rb, first in zip(controller.rulebases, part_slots):
        for k, var in enumerate(rb.outputs):
            slots[(rb.name, var.name)] = first + k
    for i, var in enumerate(controller.inputs):
        slots[(None, var.name)] = i
    for j, var in enumerate(controller.outputs):
        slots[(None, var.name)] = output_slot + j
    stages = tuple(_stage(controller, b, slots) for b in controller.bindings)
    inputs = tuple(ir.Input(**_input_common(v, i), chain=None, points=0) for i, v in enumerate(controller.inputs))
    outputs = tuple(_output(v, j) for j, v in enumerate(controller.outputs))
    tables = [(f"wheel table of {' '.join(controller.outputs[t - output_slot].name for t in s.targets)}",
               2 * sum(len(t) for t in s.tables)) for s in stages if s.kind == "table"]
    own = sum(b for _, b in tables)
    sizes = ir.Sizes(
        rom=own + sum(p.sizes.rom for p in parts),
        ram=2 * (output_slot + len(outputs)) + max(p.sizes.ram for p in parts),
        tables=tuple(tables) + tuple((f"{p.name}: {t}", b) for p in parts for t, b in p.sizes.tables),
    )
    return ir.Composite(
        name=controller.name, source_path=source_path,
        source_sha256=hashlib.sha256(source_text.encode("utf-8")).hexdigest(),
        inputs=inputs, outputs=outputs, parts=parts, part_inputs=part_inputs, part_slots=tuple(part_slots),
        output_slot=output_slot, stages=stages, sizes=sizes,
    )


def _output(var: model.Variable, index: int) -> ir.Output:
    lo, hi = _raw_bounds(var)
    step = _step(var)
    return ir.Output(name=var.name, index=index, raw_lo=lo, raw_hi=hi, step_num=step.numerator,
                     step_den=step.denominator, unit=var.unit, terms=(), default_raw=0, method="composite")


def _stage(controller: model.Controller, binding: model.Binding, slots) -> ir.Stage:
    value = binding.value
    targets = tuple(slots[(None, name)] for name in binding.outputs)

    def slot(source: model.Source) -> int:
        return slots[(source.rulebase, source.variable)]

    if isinstance(value, model.Pass):
        return ir.Stage("pass", (slot(value.source),), targets, ())
    if isinstance(value, (model.Blend, model.Select)):
        first = value.weight if isinstance(value, model.Blend) else value.condition
        lo, hi = _raw_bounds(controller.variable(first))
        kind = "blend" if isinstance(value, model.Blend) else "select"
        return ir.Stage(kind, (slot(first), slot(value.first), slot(value.second)), targets, (lo, hi))
    speed, steer = controller.variable(value.speed), controller.variable(value.steer)
    (x_lo, x_hi), (y_lo, y_hi) = _raw_bounds(speed), _raw_bounds(steer)
    y_points = max(2, int(math.ceil((steer.hi - steer.lo) / STEER_SPACING)) + 1)
    xs = speed.lo + np.arange(2) * (speed.hi - speed.lo)
    ys = steer.lo + np.arange(y_points) * (steer.hi - steer.lo) / (y_points - 1)
    grid_x, grid_y = np.meshgrid(xs, ys, indexing="ij")
    tables = []
    for name, values in zip(binding.outputs, value.left_right(grid_x, grid_y)):
        out = next(v for v in controller.outputs if v.name == name)
        lo, hi = _raw_bounds(out)
        raw = np.clip(np.round(values.ravel() / float(_step(out))), lo, hi).astype(int)
        tables.append(tuple(int(v) for v in raw))
    return ir.Stage("table", (slot(value.speed), slot(value.steer)), targets,
                    (x_lo, x_hi, 2, y_lo, y_hi, y_points), tuple(tables))
