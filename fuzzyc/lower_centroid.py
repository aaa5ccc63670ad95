"""The exact centroid of clipped trapezoids under max aggregation, by inclusion-exclusion.

The aggregated set of a max-min output is max_t min(h_t, T_t(x)).  Pointwise, the
maximum of any numbers is the alternating sum of the minima of their subsets
(max(f, g, k) = f + g + k - min(f, g) - min(f, k) - min(g, k) + min(f, g, k)),
and min over a subset S of min(h_t, T_t) is min(min_S h_t, C_S(x)), C_S = min_S T_t:
one level clipping one fixed shape.  Only subsets whose terms share an interval
contribute, so the rows are the terms and their overlapping pairs, triples...,
however the terms nest or overlap.

Each C_S is concave (a minimum of trapezoids), so its cut at height y is one
interval [l(y), r(y)], with l the largest of the members' left edges and r the
smallest of their right edges, both piecewise linear in y.  The area and moment
of min(h, C_S) are then the integrals over y < h of r - l and (r^2 - l^2) / 2:
piecewise polynomials of h, quadratic and cubic, whose pieces begin where the
active edge changes (a kink) and end at the shape's top (the cap).  A row holds
one piece as the polynomial of u = min(h, cap) - start that the piece adds to
the pieces below it, so the run-time arithmetic of a row is the same as a term's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import ir

INT31 = (1 << 31) - 1
MAX_ROWS = 128  # rows of one output; beyond, the sampled method is cheaper and smaller


class PolynomialUnsupported(Exception):
    """The exact polynomial centroid does not apply to this output; says why."""


@dataclass(frozen=True)
class _Piece:
    """Where a piece of a cut begins (height y0) and its edges l = al + bl y, r = ar + br y."""

    y0: float
    al: float
    bl: float
    ar: float
    br: float


def _pieces(shapes: list[tuple[float, float, float, float]]) -> tuple[list[_Piece], float] | None:
    """The pieces of the cuts of the minimum of the trapezoids (a, b, c, d) and its top,
    or None where they share no interval."""
    lefts = [(a, b - a) for a, b, _, _ in shapes]  # l_t(y) = a + (b - a) y
    rights = [(d, -(d - c)) for _, _, c, d in shapes]  # r_t(y) = d - (d - c) y
    if max(a for a, _ in lefts) >= min(d for d, _ in rights):
        return None
    heights = {0.0, 1.0}
    for lines in (lefts, rights):
        for i, (a1, s1) in enumerate(lines):
            for a2, s2 in lines[i + 1:]:
                if s1 != s2 and 0.0 < (a2 - a1) / (s1 - s2) < 1.0:
                    heights.add((a2 - a1) / (s1 - s2))
    heights = sorted(heights)

    def active(y: float) -> tuple[tuple[float, float], tuple[float, float]]:
        return max(lefts, key=lambda ln: ln[0] + ln[1] * y), min(rights, key=lambda ln: ln[0] + ln[1] * y)

    def width(y: float, lines) -> float:
        (al, bl), (ar, br) = lines
        return (ar + br * y) - (al + bl * y)

    pieces: list[_Piece] = []
    top = 1.0
    for y0, y1 in zip(heights, heights[1:]):
        lines = active((y0 + y1) / 2)
        if pieces and width(y0, lines) <= 0:  # closed exactly at a kink
            top = y0
            break
        if not pieces or (pieces[-1].al, pieces[-1].bl, pieces[-1].ar, pieces[-1].br) != (*lines[0], *lines[1]):
            pieces.append(_Piece(y0, *lines[0], *lines[1]))
        if width(y1, lines) < 0:  # the cut closes inside this piece: the shape's top, where r = l
            (al, bl), (ar, br) = lines
            top = (ar - al) / (bl - br)
            break
    return pieces, top


def _coefficients(piece: _Piece, below: _Piece | None) -> tuple[float, float, float, float, float]:
    """(W, c, Q, e1, e2): the area and moment that the piece adds above its start, as
    W u + c u^2 / 2 and Q u + e1 u^2 / 2 + e2 u^3 / 3, u the height above its start
    (`below`, the piece under it, extended; None for the first piece: nothing)."""
    def integrands(p: _Piece | None) -> tuple[float, float, float, float, float]:
        if p is None:
            return 0.0, 0.0, 0.0, 0.0, 0.0
        y = piece.y0
        left, right = p.al + p.bl * y, p.ar + p.br * y
        return (right - left, p.br - p.bl, (right * right - left * left) / 2, right * p.br - left * p.bl,
                (p.br * p.br - p.bl * p.bl) / 2)

    return tuple(now - then for now, then in zip(integrands(piece), integrands(below)))


MAX_AREA_SCALE = 8  # narrow terms: at most this many more bits for the polynomials


def area_scale(shapes: list[tuple[float, float, float, float]]) -> int:
    """The extra bits the output's polynomials may take (ir: centroid, scale): the
    aggregated area is at most the sum of the terms' widths, so scaling by 2^scale
    with that sum times 2^scale at most 1 keeps every total within the bounds of a
    term spanning the universe.  Narrow terms (a width of 2 in 202) then keep the
    bits their moment needs: 162 steps of Q14 rounded a centroid by 0.7% of the range."""
    total = sum(d - a for a, _, _, d in shapes)
    return 0 if total <= 0 else max(0, min(MAX_AREA_SCALE, math.floor(-math.log2(total))))


def polynomial(coefficients: tuple[float, float, float, float, float], scale: int = 0) -> ir.Polynomial:
    """The row arithmetic's coefficients (ir: centroid): area = (G0 - G1 u) u and
    moment = (P0 + (P1 + P2 u) u) u, in 2^-(COORD_BITS + scale) of a coordinate."""
    unit = float(1 << (ir.COORD_BITS + scale))
    w, c, q, e1, e2 = coefficients
    return ir.Polynomial(g0=round(w * unit), g1=round(-c / 2 * unit), p0=round(q * unit),
                         p1=round(e1 / 2 * unit), p2=round(e2 / 3 * unit))


def term_polynomial(shape: tuple[float, float, float, float], implication: str, scale: int = 0) -> ir.Polynomial:
    """A term's own polynomial: its clipped set (min), the whole term times its level
    (product), or its bounded difference max(0, h + T - 1) (bounded_difference)."""
    if implication == "bounded_difference":
        # the set's cut at height y < h is T's cut at y + 1 - h: [b - (b - a) u, c + (d - c) u] at
        # u = h - y, so its area and moment are those of that piece from u = 0 to h
        # (area (c - b) h + ((b - a) + (d - c)) h^2 / 2): a trapezoid on [b, c] of height h
        a, b, c, d = shape
        return polynomial(_coefficients(_Piece(0.0, b, -(b - a), c, d - c), None), scale)
    [piece], _ = _pieces([shape])
    w, c, q, e1, e2 = _coefficients(piece, None)
    if implication == "product":  # h T: the area and moment of T, times h
        return polynomial((w + c / 2, 0.0, q + e1 / 2 + e2 / 3, 0.0, 0.0), scale)
    return polynomial((w, c, q, e1, e2), scale)


def overlaps(shapes: list[tuple[float, float, float, float]], names, scale: int = 0) -> tuple[ir.Overlap, ...]:
    """The rows of every subset of two or more terms that share an interval."""
    order = sorted(range(len(shapes)), key=lambda t: shapes[t][0])
    rows: list[ir.Overlap] = []

    def grow(members: tuple[int, ...], rest: list[int]) -> None:
        for k, t in enumerate(rest):
            subset = members + (t,)
            found = _pieces([shapes[m] for m in subset])
            if found is None:
                continue
            pieces, top = found
            cap = int(math.floor(top * ir.ONE))
            sign = 1 if len(subset) % 2 else -1
            for below, piece in zip([None] + pieces, pieces):
                start = round(piece.y0 * ir.ONE)
                if start < cap:
                    rows.append(ir.Overlap(members=tuple(sorted(subset)), cap=cap, start=start, sign=sign,
                                           poly=polynomial(_coefficients(piece, below), scale)))
            if len(rows) > MAX_ROWS:
                raise PolynomialUnsupported(
                    f"terms {', '.join(names[m] for m in sorted(subset))} and others overlap in more than "
                    f"{MAX_ROWS} ways")
            grow(subset, rest[k + 1:])

    for k, t in enumerate(order):
        grow((t,), order[k + 1:])
    return tuple(rows)


def _values(poly: ir.Polynomial, h: np.ndarray) -> list[np.ndarray]:
    """Every intermediate of a row's arithmetic at the levels h (the C's order)."""
    inner = poly.p1 + ((poly.p2 * h) >> 15)
    return [poly.g1 * h, (poly.g0 - ((poly.g1 * h) >> 15)) * h, poly.p2 * h, inner * h,
            (poly.p0 + ((inner * h) >> 15)) * h]


def fits_int32(polys, rows) -> bool:
    """Every coefficient fits int16 and every intermediate of a term's or row's
    arithmetic fits int32, for every level.  (Their sums are taken modulo 2^32: the
    total area and moment, at most ONE << COORD_BITS each (see area_scale), fit int32
    whatever the partial sums of the inclusion-exclusion do.)"""
    h = np.arange(ir.ONE + 1, dtype=np.int64)
    for poly in list(polys) + [r.poly for r in rows]:
        if max(abs(v) for v in (poly.g0, poly.g1, poly.p0, poly.p1, poly.p2)) > 32767:
            return False
        if max(int(np.abs(v).max()) for v in _values(poly, h)) > INT31:
            return False
    return True


def centroid_output(names, shapes, implication: str, common: dict) -> ir.Output:
    """The exact centroid output: each term's polynomial and the rows of its overlaps."""
    disjoint = not any(_pieces([shapes[f], shapes[g]]) for f in range(len(shapes)) for g in range(f))
    if implication == "product" and not disjoint:
        raise PolynomialUnsupported("product implication on overlapping terms (the maximum of two scaled sets has "
                                    "no polynomial form)")
    scale = area_scale(shapes)
    polys = tuple(term_polynomial(s, implication, scale) for s in shapes)
    rows = () if implication == "product" else overlaps(shapes, names, scale)
    if rows and len(shapes) > 32:
        raise PolynomialUnsupported(f"{len(shapes)} overlapping terms: the C marks the firing ones in 32 bits")
    if not fits_int32(polys, rows):
        raise PolynomialUnsupported("a term's area arithmetic would overflow int32")
    why = "exact centroid: area and moment polynomials of the clipped terms"
    deepest = max((len(r.members) for r in rows), default=0)
    if deepest == 2 and all(r.start == 0 for r in rows):
        why += f" and of their {len(rows)} pairwise overlaps"
    elif rows:
        why += f" and of the {len(rows)} pieces of their overlaps, up to {deepest} deep"
    return ir.Output(**common, method="centroid", polys=polys, overlaps=rows, implication=implication, why=why)
