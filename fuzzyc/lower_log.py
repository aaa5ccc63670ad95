"""The -log2 degree tables of curved inputs under wide degrees (ir: fuzzify, wide, table).

A gaussian's degree in its tails is far below a Q15 step, where the rules of a sparse
cover fire; its -log2 is a parabola, which a table interpolates linearly to a constant
error in the log, that is, to a relative error of the degree however deep in the tail.
`log_table` builds such a table on the coarsest grid that keeps the degrees within
tolerance; `wide_from_log`, `log_table_logs` and `log_table_degrees` are the integer
arithmetic of `ir` in numpy, which lower's checks and the tests read the tables with.
`cell_rows` lays out the rows of a degree table (this one and `lower_fuzzify`'s Q15 tables).
"""

from __future__ import annotations

import numpy as np

from . import ir


def cell_rows(nonzero: np.ndarray) -> tuple[int, np.ndarray]:
    """(width, first term of each grid point's row) of a degree table whose rows hold every
    term active (nonzero: terms x points) at either end of their cell."""
    n = len(nonzero)
    cover = nonzero.copy()
    cover[:, :-1] |= nonzero[:, 1:]
    active = cover.any(axis=0)
    lowest = np.where(active, cover.argmax(axis=0), 0)
    highest = np.where(active, n - 1 - cover[::-1].argmax(axis=0), 0)
    width = int((highest - lowest).max()) + 1
    return width, np.minimum(lowest, n - width)


LOG_TOLERANCE = 2.0 ** -10  # largest relative error of a log table's wide degree, down to LOG_FLOOR
LOG_FLOOR = 2.0 ** -28  # below it, the error allowed is LOG_TOLERANCE * LOG_FLOOR (plus a unit of 2^-30)
LOG_UNITS = 1.5  # (units of 2^-LOG_FRAC, 1e-3 of the degree) the largest error of an interpolated -log2 degree ...
LOG_DEEP = 56  # ... down to 2^-LOG_DEEP (scaled degrees, ir: fuzzify, scaled, are as exact down there)
LOG_ENTRIES = 4096  # the most values a log table holds (8 KB)


def log_table(exact: np.ndarray) -> ir.Table | None:
    """The wide degree table of curved terms (ir: fuzzify, wide, table) whose degrees at every raw
    offset are `exact` (terms x offsets): -log2 of each degree
    in Q10 on the coarsest grid where, at every raw offset, the interpolated value is within
    LOG_UNITS of the exact one down to 2^-LOG_DEEP (scaled degrees reach so deep) and the Q30
    degree within LOG_TOLERANCE of itself down to LOG_FLOOR (within 1 + LOG_TOLERANCE *
    LOG_FLOOR units of 2^-30 below it); None where no grid of at most LOG_ENTRIES values is (a
    term whose log is not smooth: a triangle's or a B-spline's foot).  A gaussian's log2 is a
    parabola, log2(e) (x - c)^2 / (2 s^2), so its linear interpolation is off by at most
    log2(e) h^2 / (8 s^2) wherever the cell is (h the grid step): a relative error of the degree
    of h^2 / (8 s^2) however far in the tail (2^-10 at h = s / 11); a bell's and a sigmoid's
    tend to straight lines.  jFuzzyLogic's QoS inputs (s = 100 raw steps) take h = 4: 0.3
    units of interpolation, 1.25 with the values' rounding, 8.3e-4 of the degree at most."""
    span = exact.shape[1] - 1
    g = np.arange(span + 1)
    wide = exact * 2.0 ** 30
    with np.errstate(divide="ignore"):
        true_logs = -np.log2(exact) * (1 << ir.LOG_FRAC)
    allowed = LOG_TOLERANCE * np.maximum(wide, LOG_FLOOR * 2.0 ** 30) + 1
    best = None
    for shift in range(0, 16):
        if shift > 0 and (span >> shift) < 1:
            break
        table = _grid_log_table(exact, span, shift)
        if table is None:
            break
        if len(table.degrees) > LOG_ENTRIES:
            continue
        # (|v1 - v0| <= LOG_ZERO, so (v1 - v0) f < 2^16 2^15 for every shift <= 15)
        if (np.abs(log_table_degrees(table, g, len(exact)) - wide) > allowed).any():
            break
        logs = log_table_logs(table, g, len(exact))
        deep = true_logs <= LOG_DEEP << ir.LOG_FRAC
        if (np.abs(logs - true_logs)[deep] > LOG_UNITS).any() or (logs[~deep] < (LOG_DEEP - 1) << ir.LOG_FRAC).any():
            break
        best = table
    return best


def _grid_log_table(exact: np.ndarray, span: int, shift: int) -> ir.Table | None:
    count = (span >> shift) + 2
    g = np.minimum(np.arange(count) << shift, span)
    with np.errstate(divide="ignore"):
        logs = -np.log2(exact[:, g])
    last = (span >> shift) << shift
    if last < span:  # the point past the top continues the last cell's line, so that g = span is exact
        with np.errstate(divide="ignore", invalid="ignore"):  # (inf - inf where both degrees are 0: nan, 0)
            top = -np.log2(exact[:, span])
            logs[:, -1] = logs[:, -2] + (top - logs[:, -2]) * (1 << shift) / (span - last)
    values = log_values(logs)  # (terms, points)
    width, first = cell_rows(values < ir.LOG_ZERO)
    if first.max() > 255:
        return None
    rows = [values[first[i]:first[i] + width, i] for i in range(count)]
    return ir.Table(shift=shift, width=width, first=tuple(int(f) for f in first),
                    degrees=tuple(int(v) for row in rows for v in row), log=True)


def log_values(logs: np.ndarray) -> np.ndarray:
    """-log2 degrees (floats; inf or nan where the degree is 0) as the tables' Q10 integers,
    LOG_ZERO for 0 and for degrees below 2^-(LOG_ZERO / 2^LOG_FRAC)."""
    with np.errstate(invalid="ignore"):
        scaled = np.where(np.isfinite(logs), np.round(np.maximum(logs, 0) * (1 << ir.LOG_FRAC)), np.inf)
    return np.minimum(scaled, ir.LOG_ZERO).astype(np.int64)


def wide_from_log(l: np.ndarray) -> np.ndarray:
    """The Q30 degree of a log table's value l (0 <= l <= LOG_ZERO; ir: fuzzify, wide, table)."""
    exp2 = np.array(ir.EXP2_Q30, dtype=np.int64)
    n = l >> ir.LOG_FRAC
    i, r = (l >> (ir.LOG_FRAC - 6)) & 63, l & ((1 << (ir.LOG_FRAC - 6)) - 1)
    v = exp2[i] - (((exp2[i] - exp2[i + 1]) * r + (1 << (ir.LOG_FRAC - 7))) >> (ir.LOG_FRAC - 6))
    n = np.minimum(n, 31)
    return np.where(n > 30, 0, (v + ((1 << n) >> 1)) >> n)


def log_table_degrees(table: ir.Table, g: np.ndarray, n_terms: int) -> np.ndarray:
    """Wide degrees (terms, len(g)) by a log table's arithmetic (ir: fuzzify, wide, table)."""
    return wide_from_log(log_table_logs(table, g, n_terms))


def log_table_logs(table: ir.Table, g: np.ndarray, n_terms: int) -> np.ndarray:
    """The interpolated -log2 degrees (terms, len(g)) of a log table, LOG_ZERO off its rows."""
    first = np.array(table.first)
    values = np.array(table.degrees, dtype=np.int64).reshape(-1, table.width)
    i, f = g >> table.shift, g & ((1 << table.shift) - 1)
    out = np.full((n_terms, len(g)), ir.LOG_ZERO, dtype=np.int64)
    for j in range(table.width):
        t = first[i] + j
        v0 = values[i, j]
        k = t - first[i + 1]
        v1 = np.where((k >= 0) & (k < table.width), values[i + 1, np.clip(k, 0, table.width - 1)], ir.LOG_ZERO)
        out[t, np.arange(len(g))] = v0 + (((v1 - v0) * f + ((1 << table.shift) >> 1)) >> table.shift)
    return out
