"""An input's or output's raw grid: its step, its raw bounds, the physical value of raw units,
each term's exact degree at every raw offset, and an IR input's fields that say them.

Every stage that turns a variable into integers reads its grid the same way: the driver
(`lower`), the fuzzifiers' tables (`lower_fuzzify`), the decision on wide degrees
(`lower_wide`), the surface strategy (`lower_surface`), the controllers' bindings
(`lower_compose`) and the verifier.  Kept apart from `lower` so that the modules `lower`
imports can read the grid too without an import cycle.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from . import model


def _step(var: model.Variable) -> Fraction:
    return Fraction(repr(var.resolution)).limit_denominator(10 ** 9)


def _raw_bounds(var: model.Variable) -> tuple[int, int]:
    step = _step(var)
    return round(Fraction(repr(var.lo)) / step), round(Fraction(repr(var.hi)) / step)


def _clamped_raw(var: model.Variable) -> np.ndarray:
    lo, hi = _raw_bounds(var)
    return np.arange(lo, hi + 1)


def _physical(var: model.Variable, raw) -> np.ndarray:
    """Physical value of raw units, clamped to the universe (as the engine clamps)."""
    return np.clip(np.asarray(raw, dtype=float) * float(_step(var)), var.lo, var.hi)


def _degrees_at_every_offset(var: model.Variable) -> np.ndarray:
    """Each term's exact degree (terms x raw offsets) over the input's raw grid."""
    lo, hi = _raw_bounds(var)
    x = _physical(var, np.arange(lo, hi + 1))
    return np.stack([t.membership(x) for t in var.terms])


def _input_common(var: model.Variable, index: int) -> dict:
    lo, hi = _raw_bounds(var)
    step = _step(var)
    return dict(name=var.name, index=index, raw_lo=lo, raw_hi=hi, step_num=step.numerator,
                step_den=step.denominator, unit=var.unit, terms=tuple(t.name for t in var.terms))
