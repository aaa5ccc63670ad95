"""Membership-function shapes: parameters, validation, and vectorised values.

Triangles and trapezoids are piecewise linear; they are stored as a polyline
(`xs`, `ms`) that is zero outside ``[xs[0], xs[-1]]`` and closed at both ends,
so a shoulder such as ``trapezoid(lo, lo, b, c)`` is 1 at ``lo``.  Where a
polyline jumps (a vertical edge), the membership of that point is the larger
of the two one-sided limits; integrals use the limits themselves, which is what
makes the reference engine's centroid exact.  A singleton has no polyline: it
is a point of height one.
"""

from __future__ import annotations

import numpy as np

# shape name -> parameter names
SHAPES: dict[str, tuple[str, ...]] = {
    "triangle": ("a", "b", "c"),
    "trapezoid": ("a", "b", "c", "d"),
    "singleton": ("x",),
}


def problems(shape: str, params: tuple[float, ...], lo: float, hi: float) -> list[tuple[int | None, str]]:
    """What is wrong with a shape's parameters: (index of the parameter or None, message)."""
    names = SHAPES[shape]
    if len(params) != len(names):
        return [(None, f"{shape} takes {len(names)} parameters ({', '.join(names)}), not {len(params)}")]
    found = []
    for i, (name, value) in enumerate(zip(names, params)):
        if not lo <= value <= hi:
            found.append((i, f"{shape} parameter {name} = {value:g} is outside the universe {lo:g} .. {hi:g}"))
    for i in range(1, len(params)):
        if params[i] < params[i - 1]:
            found.append((i, f"{shape} parameters must not decrease: {names[i - 1]} = {params[i - 1]:g} "
                             f"> {names[i]} = {params[i]:g}"))
    if len(params) > 1 and params[0] == params[-1]:
        found.append((None, f"{shape} has zero width: {names[0]} = {names[-1]} = {params[0]:g}"))
    return found


def polyline(shape: str, params: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The corner points of a piecewise-linear shape, edges of zero width dropped."""
    if shape == "triangle":
        a, b, c = params
        points = [(a, 0.0), (b, 1.0), (c, 0.0)]
    elif shape == "trapezoid":
        a, b, c, d = params
        points = [(a, 0.0), (b, 1.0), (c, 1.0), (d, 0.0)]
    else:
        raise ValueError(f"{shape} is not piecewise linear")
    # a zero-width rising first edge or falling last edge is a closed end
    if points[0][0] == points[1][0]:
        points = points[1:]
    if points[-1][0] == points[-2][0]:
        points = points[:-1]
    unique = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
    xs, ms = zip(*unique)
    return np.array(xs, dtype=float), np.array(ms, dtype=float)


def one_sided(xs: np.ndarray, ms: np.ndarray, x: np.ndarray, side: str) -> np.ndarray:
    """The limit of a polyline at x from the left (side='left') or right ('right')."""
    x = np.asarray(x, dtype=float)
    n = len(xs)
    # right: xs[seg] <= x < xs[seg+1];  left: xs[seg] < x <= xs[seg+1]
    seg = np.searchsorted(xs, x, side="right" if side == "right" else "left") - 1
    inside = (seg >= 0) & (seg < n - 1)
    seg = np.clip(seg, 0, n - 2)
    x0, x1 = xs[seg], xs[seg + 1]
    m0, m1 = ms[seg], ms[seg + 1]
    width = x1 - x0
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(width > 0, (x - x0) / np.where(width > 0, width, 1.0), 0.0)
    return np.where(inside, m0 + t * (m1 - m0), 0.0)


def membership(shape: str, params: tuple[float, ...], x) -> np.ndarray:
    """Degree of membership of each x (vectorised)."""
    x = np.asarray(x, dtype=float)
    if shape == "singleton":
        return (x == params[0]).astype(float)
    if shape == "bspline":
        return bspline(params, x)
    xs, ms = polyline(shape, params)
    return np.maximum(one_sided(xs, ms, x, "left"), one_sided(xs, ms, x, "right"))


def peak(shape: str, params: tuple[float, ...], lo: float, hi: float) -> float:
    """The prototype value of a term: a point of full membership.

    For a triangle its apex; for a shoulder (a trapezoid whose core reaches a
    universe bound) the inner end of its core, which is the peak a partition
    declares; for other trapezoids the middle of the core."""
    if shape == "singleton":
        return params[0]
    if shape == "triangle":
        return params[1]
    if shape == "bspline":
        return bspline_peak(params, lo, hi)
    a, b, c, d = params
    if a == b == lo and c < hi:
        return c
    if c == d == hi and b > lo:
        return b
    return (b + c) / 2


def partition(peaks: list[float], lo: float, hi: float) -> list[tuple[str, tuple[float, ...]]]:
    """The shapes of a strong partition with the given increasing peaks.

    Inner terms are triangles between their neighbours' peaks; the first and last
    are shoulders (trapezoids) reaching the universe bounds, so the memberships sum
    to one everywhere in ``[lo, hi]``.
    """
    if len(peaks) == 1:
        return [("trapezoid", (lo, lo, hi, hi))]
    shapes = []
    for i, p in enumerate(peaks):
        if i == 0:
            shapes.append(("trapezoid", (lo, lo, p, peaks[1])))
        elif i == len(peaks) - 1:
            shapes.append(("trapezoid", (peaks[i - 1], p, hi, hi)))
        else:
            shapes.append(("triangle", (peaks[i - 1], p, peaks[i + 1])))
    return shapes


# ---------------------------------------------------------------- B-splines
#
# A B-spline term's params are (order, index, *knots): the index-th basis
# function of that order over the knot vector.  They are not piecewise linear
# (order 3 is quadratic), so they are for inputs, whose degrees are only ever
# evaluated pointwise.


def uniform_knots(order: int, count: int, lo: float, hi: float) -> tuple[float, ...]:
    """Clamped uniform knots: `count` basis functions of `order` summing to one on [lo, hi]."""
    inner = np.linspace(lo, hi, count - order + 2)
    return tuple([lo] * (order - 1) + inner.tolist() + [hi] * (order - 1))


def bspline_problems(order: int, count: int, knots: tuple[float, ...], lo: float, hi: float) -> list[str]:
    found = []
    if order != int(order) or not 2 <= order <= 5:
        return [f"a B-spline order is 2, 3, 4 or 5, not {order:g}"]
    order = int(order)
    if count < order:
        found.append(f"a B-spline of order {order:g} needs at least {order:g} terms, not {count}")
    if len(knots) != count + order:
        found.append(f"{count} terms of order {order:g} need {count + order:g} knots, not {len(knots)}")
    elif any(b < a for a, b in zip(knots, knots[1:])):
        found.append("B-spline knots must not decrease")
    elif not (knots[order - 1] <= lo and knots[count] >= hi):
        found.append(f"the knots must cover the universe: knot {order} must be at most {lo:g} and knot "
                     f"{count + 1} at least {hi:g}, so that the terms sum to one there")
    return found


def bspline(params: tuple[float, ...], x) -> np.ndarray:
    """The basis function by Cox-de Boor, closed at the last knot."""
    order, index = int(params[0]), int(params[1])
    t = np.asarray(params[2:], dtype=float)
    x = np.asarray(x, dtype=float)
    last = max(i for i in range(len(t) - 1) if t[i] < t[i + 1])
    basis = [((t[i] <= x) & (x < t[i + 1])) | ((i == last) & (x == t[last + 1])) for i in range(len(t) - 1)]
    basis = [b.astype(float) for b in basis]
    for k in range(2, order + 1):
        raised = []
        for i in range(len(t) - k):
            left = t[i + k - 1] - t[i]
            right = t[i + k] - t[i + 1]
            value = np.zeros_like(x)
            if left > 0:
                value = value + (x - t[i]) / left * basis[i]
            if right > 0:
                value = value + (t[i + k] - x) / right * basis[i + 1]
            raised.append(value)
        basis = raised
    return basis[index]


def bspline_peak(params: tuple[float, ...], lo: float, hi: float) -> float:
    """Where the basis function is highest (within the universe)."""
    order, index = int(params[0]), int(params[1])
    t = params[2:]
    grid = np.linspace(max(lo, t[index]), min(hi, t[index + order]), 2001)
    return float(grid[np.argmax(bspline(params, grid))])


def corners(shape: str, params: tuple[float, ...]) -> tuple[float, ...]:
    """Points where a shape's formula changes: polyline corners, or B-spline knots."""
    if shape == "bspline":
        order, index = int(params[0]), int(params[1])
        return tuple(params[2 + index: 2 + index + order + 1])
    if shape == "singleton":
        return (params[0],)
    return tuple(polyline(shape, params)[0])
