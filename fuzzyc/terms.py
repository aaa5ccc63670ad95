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
