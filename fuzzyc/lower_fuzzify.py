"""The Q15 tables of an input's fuzzifier (ir: fuzzify), each built from its terms on the raw grid.

Three tables, in the order `lower._fuzzifier` tries them: the segment table of a strong
partition (`_chain`: per segment the position k + degree of term k+1, two active terms), the
corners of triangles and trapezoids in any other arrangement (`_trapezoids`), and the
interpolated degree table of curved terms (`_table`, on the coarsest grid within
TABLE_TOLERANCE); `trapezoid_degrees` and `_table_degrees` are the arithmetic of `ir` in numpy,
which the checks here, the tests and the benchmarks read the tables with.  Kept apart from
`lower` so that the decision on wide degrees (`lower_wide`) can read the corners too; the
wide degrees' own tables are `lower_log`'s.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from . import ir, model, terms
from .lower_centroid import INT31
from .lower_grid import _clamped_raw, _degrees_at_every_offset, _physical, _raw_bounds, _step
from .lower_log import cell_rows


class ChainUnsupported(Exception):
    """The segment table cannot represent this input (not a strong partition of ordered
    piecewise-linear neighbours, or too many segments); says why."""


def _chain(var: model.Variable) -> ir.Chain:
    """The segment table of a strong partition, or ChainUnsupported."""
    curved = [t.name for t in var.terms if not terms.is_piecewise_linear(t.shape)]
    if curved:
        raise ChainUnsupported(f"the terms {', '.join(curved)} of input '{var.name}' are not piecewise linear")
    raw = _clamped_raw(var)
    x = _physical(var, raw)
    mu = np.stack([t.membership(x) for t in var.terms])
    if np.abs(mu.sum(axis=0) - 1).max() > 1e-9:
        raise ChainUnsupported(f"the terms of input '{var.name}' are not a strong partition (their degrees "
                               "do not sum to one everywhere)")
    active = mu > 1e-12
    index = np.arange(len(var.terms))[:, None]
    low = np.where(active, index, len(var.terms)).min(axis=0)
    high = np.where(active, index, -1).max(axis=0)
    if (high - low > 1).any() or (np.diff(low) < 0).any():
        raise ChainUnsupported(f"the terms of input '{var.name}' are not ordered neighbours (at most two adjacent "
                               "terms may overlap, in their declared order)")
    position = (index * mu).sum(axis=0)  # k + degree of term k+1
    frac_bits = min(14, int(math.floor(math.log2(65535 / max(1, len(var.terms) - 1)))))
    lo, hi = int(raw[0]), int(raw[-1])
    step = float(_step(var))
    corners = sorted({float(p) / step for t in var.terms for p in terms.polyline(t.shape, t.params)[0]})
    starts = [0] + sorted({math.ceil(b - 1e-9) - lo for b in corners if lo < b < hi})
    starts = [s for i, s in enumerate(starts) if i == 0 or s > starts[i - 1]]
    ends = starts[1:] + [hi - lo + 1]
    one = 1 << frac_bits
    bases, slopes = [], []
    for s, e in zip(starts, ends):
        p0 = position[s]
        slope = (position[e - 1] - p0) / (e - 1 - s) if e - 1 > s else 0.0
        bases.append(int(round(p0 * one)))
        slopes.append(int(round(slope * one * 65536)))
    shortest = min(e - s for s, e in zip(starts, ends))
    shift = min(15, int(math.floor(math.log2(shortest))))
    span = hi - lo
    cells = [int(np.searchsorted(starts, c << shift, side="right") - 1) for c in range((span >> shift) + 1)]
    if len(starts) > 255:
        raise ChainUnsupported(f"input '{var.name}' has more than 255 segments")
    for s, e, slope in zip(starts, ends, slopes):
        if (e - s) * slope + 32768 > INT31:
            raise ChainUnsupported(f"input '{var.name}': a segment's position would overflow")
    return ir.Chain(shift=shift, cells=tuple(cells), starts=tuple(starts), bases=tuple(bases),
                    slopes=tuple(slopes), frac_bits=frac_bits)


def _trapezoids(var: model.Variable) -> ir.Trapezoids:
    """Each term's corners in raw offsets, scaled by the largest power of two
    that keeps every scaled offset below 2^16 (the degree's numerator < 2^31)."""
    lo, hi = _raw_bounds(var)
    span = hi - lo
    shift = max(0, 15 - span.bit_length())
    step = _step(var)
    scale = 1 << shift
    corners = []
    for t in var.terms:
        points = [(Fraction(repr(v)) / step - lo) * scale for v in _trapezoid_corners(t)]
        corners.append(tuple(int(round(v)) for v in points))
    return ir.Trapezoids(shift=shift, corners=tuple(corners))


def trapezoid_degrees(trapezoids: ir.Trapezoids, g: np.ndarray) -> np.ndarray:
    """Degrees (terms, len(g)) by the corner arithmetic of `ir` (Q15)."""
    x = np.asarray(g, dtype=np.int64) << trapezoids.shift
    out = np.zeros((len(trapezoids.corners), len(x)), dtype=np.int64)
    for t, (a, b, c, d) in enumerate(trapezoids.corners):
        rising, falling = ((x - a) << 15) // max(1, b - a), ((d - x) << 15) // max(1, d - c)
        out[t] = np.where((x >= b) & (x <= c), ir.ONE, np.where((x <= a) | (x >= d), 0,
                                                                 np.where(x < b, rising, falling)))
    return out


def _trapezoid_corners(term: model.Term) -> tuple[float, float, float, float]:
    p = term.params
    return p if term.shape == "trapezoid" else (p[0], p[0], p[1], p[1]) if term.shape == "rectangle" else (
        p[0], p[1], p[1], p[2])


TABLE_TOLERANCE = 1.0 / 2048  # largest degree error of an interpolated table


def _table(var: model.Variable) -> ir.Table | None:
    """The coarsest grid whose interpolated degrees stay within TABLE_TOLERANCE."""
    lo, hi = _raw_bounds(var)
    span = hi - lo
    exact = _degrees_at_every_offset(var)
    best = None
    for shift in range(0, 16):
        if (span >> shift) < 1 and shift > 0:
            break
        table = _grid_table(var, exact, lo, span, shift)
        if table is None:
            break
        error = np.abs(_table_degrees(table, np.arange(span + 1), len(var.terms)) / ir.ONE - exact).max()
        steps = np.abs(np.diff(np.array(table.degrees).reshape(-1, table.width), axis=0)).max()
        if error > TABLE_TOLERANCE or (steps + ir.ONE) * ((1 << shift) - 1) > INT31:
            break
        best = table
    return best


def _grid_table(var: model.Variable, exact: np.ndarray, lo: int, span: int, shift: int) -> ir.Table | None:
    n = len(var.terms)
    count = (span >> shift) + 2
    g = np.minimum(np.arange(count) << shift, span)
    values = exact[:, g]
    last = (span >> shift) << shift
    if last < span:  # the point past the top continues the last cell's line, so that g = span is exact
        values[:, -1] = values[:, -2] + (exact[:, span] - values[:, -2]) * (1 << shift) / (span - last)
    # stored with a bias, so that the extrapolated point may dip below zero
    degrees = np.clip(np.round(values * ir.ONE) + ir.TABLE_BIAS, 0, 65535).astype(int)  # (terms, points), uint16
    nonzero = np.round(exact[:, g] * ir.ONE) > 0
    first_nonzero = np.where(nonzero.any(axis=0), nonzero.argmax(axis=0), 0)
    last_nonzero = np.where(nonzero.any(axis=0), n - 1 - nonzero[::-1].argmax(axis=0), 0)
    width = min(n, int((last_nonzero - first_nonzero).max()) + 2)
    first = np.minimum(first_nonzero, n - width)
    # a row must hold every term active anywhere in its cell: where terms are not
    # ordered by position (they nest or overlap out of order), each row spans the
    # terms active at either end of its cell
    if any(first_nonzero[i + 1] < first[i] or last_nonzero[i + 1] >= first[i] + width for i in range(count - 1)):
        width, first = cell_rows(nonzero)
    rows = [degrees[first[i]:first[i] + width, i] for i in range(count)]
    return ir.Table(shift=shift, width=width, first=tuple(int(f) for f in first),
                    degrees=tuple(int(v) for row in rows for v in row))


def _table_degrees(table: ir.Table, g: np.ndarray, n_terms: int) -> np.ndarray:
    """Degrees (terms, len(g)) by the table arithmetic of `ir` (Q15)."""
    first = np.array(table.first)
    values = np.array(table.degrees).reshape(-1, table.width) - ir.TABLE_BIAS
    i, f = g >> table.shift, g & ((1 << table.shift) - 1)
    out = np.zeros((n_terms, len(g)), dtype=np.int64)
    for j in range(table.width):
        t = first[i] + j
        v0 = values[i, j]
        k = t - first[i + 1]
        v1 = np.where((k >= 0) & (k < table.width), values[i + 1, np.clip(k, 0, table.width - 1)], 0)
        out[t, np.arange(len(g))] = np.clip(v0 + (((v1 - v0) * f) >> table.shift), 0, ir.ONE)
    return out
