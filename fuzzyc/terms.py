"""Membership-function shapes: parameters, validation, and vectorised values.

Triangles and trapezoids are piecewise linear; they are stored as a polyline
(`xs`, `ms`) that is zero outside ``[xs[0], xs[-1]]`` and closed at both ends,
so a shoulder such as ``trapezoid(lo, lo, b, c)`` is 1 at ``lo``.  Where a
polyline jumps (a vertical edge), the membership of that point is the larger
of the two one-sided limits; integrals use the limits themselves, which is what
makes the reference engine's centroid exact.  A singleton has no polyline: it
is a point of height one.

The other shapes are fuzzylite's, with its formulas and parameter order (read
from pyfuzzylite 8, ``fuzzylite/term.py``: Gaussian, GaussianProduct, Bell,
Sigmoid, SigmoidDifference, SigmoidProduct, SShape, ZShape, PiShape, Cosine,
Spike, Concave, Ramp, Rectangle), at height one.  Rectangle and ramp are
piecewise linear and have polylines too; the rest are smooth curves, which the
reference engine integrates by fuzzylite's midpoint rule (see
``reference._discrete``).
"""

from __future__ import annotations

import numpy as np

# shape name -> parameter names
SHAPES: dict[str, tuple[str, ...]] = {
    "triangle": ("a", "b", "c"),
    "trapezoid": ("a", "b", "c", "d"),
    "singleton": ("x",),
    "linear": ("constant",),  # plus one named coefficient per input (model.Term.coefficients)
    "rectangle": ("start", "end"),
    "ramp": ("start", "end"),
    "gaussian": ("mean", "sigma"),
    "gaussian_product": ("mean_a", "sigma_a", "mean_b", "sigma_b"),
    "bell": ("center", "width", "slope"),
    "sigmoid": ("inflection", "slope"),
    "sigmoid_difference": ("left", "rising", "falling", "right"),
    "sigmoid_product": ("left", "rising", "falling", "right"),
    "s_shape": ("start", "end"),
    "z_shape": ("start", "end"),
    "pi_shape": ("bottom_left", "top_left", "top_right", "bottom_right"),
    "cosine": ("center", "width"),
    "spike": ("center", "width"),
    "concave": ("inflection", "end"),
    "arc": ("start", "end"),  # a quarter circle from 0 at start to 1 at end, 1 beyond
    "semi_ellipse": ("start", "end"),  # a half circle over start .. end
    "binary": ("start", "direction"),  # 1 from start on (direction +1) or up to it (-1), else 0
    # fuzzylite's Discrete: x, degree pairs (any number), linear between them and
    # constant beyond the first and the last (numpy's interp)
    "discrete": ("x", "degree"),
    # a formula (fuzzyc.expression, fuzzylite's Function) in a string, model.Term.formula:
    # function("...") is a membership function of x; formula("...") a Takagi-Sugeno
    # output term, a point computed from the inputs and the outputs declared before
    "function": (),
    "formula": (),
}

# output terms that are points rather than sets (see model.Term.is_point)
POINT_SHAPES = ("singleton", "linear", "formula")
# shapes given by a formula string instead of numbers
FORMULA_SHAPES = ("function", "formula")
# shapes whose membership is a polyline (`polyline` gives it)
PIECEWISE_LINEAR = frozenset({"triangle", "trapezoid", "rectangle", "ramp", "discrete", "binary"})
# shapes bounded by their parameters: those must lie in the universe, in order
_ORDERED = ("triangle", "trapezoid", "singleton")
# a ramp is constant beyond its ends: its polyline runs this far out
_FAR = 1e30


def is_piecewise_linear(shape: str) -> bool:
    return shape in PIECEWISE_LINEAR


# curves that only rise or only fall, with fuzzylite's inverse (Term.tsukamoto)
_MONOTONIC_CURVES = ("sigmoid", "s_shape", "z_shape", "concave", "arc")


def _slope(shape: str, params: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The polyline of a piecewise-linear term without vertical edges at its ends
    (a shoulder triangle(0, 0, 5) rises at 0 only in the drawing)."""
    xs, ms = polyline(shape, params)
    while len(xs) > 2 and xs[0] == xs[1]:
        xs, ms = xs[1:], ms[1:]
    while len(xs) > 2 and xs[-1] == xs[-2]:
        xs, ms = xs[:-1], ms[:-1]
    return xs, ms


def is_monotonic(shape: str, params: tuple[float, ...]) -> bool:
    """Whether a term's membership only rises or only falls, from 0 to 1 or back,
    so that every degree has one point: a Tsukamoto output term."""
    if shape in _MONOTONIC_CURVES:
        return True
    if shape not in PIECEWISE_LINEAR or shape in ("rectangle", "binary"):  # these jump: no point for most degrees
        return False
    ms = _slope(shape, params)[1]
    steps = np.diff(ms)
    return bool(ms[0] != ms[-1] and ((steps >= 0).all() or (steps <= 0).all()))


def inverse(shape: str, params: tuple[float, ...], y) -> np.ndarray:
    """The x where a monotonic term's membership is y (fuzzylite's Term.tsukamoto,
    with its formulas for the curves); a piecewise-linear term answers on its
    sloped part.  Curves that reach 0 or 1 only at infinity give +-inf there."""
    y = np.asarray(y, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if shape == "sigmoid":
            inflection, slope = params
            return inflection + np.log(1.0 / y - 1.0) / -slope
        if shape in ("s_shape", "z_shape"):
            s, e = params if shape == "s_shape" else params[::-1]
            return np.where(y <= 0.5, s + (e - s) * np.sqrt(y / 2), e - (e - s) * np.sqrt((1 - y) / 2))
        if shape == "concave":
            i, e = params
            return (i - e) / y + 2 * e - i
        if shape == "arc":
            start, end = params
            return end - (end - start) * np.sqrt(1 - y * y)
        if shape == "ramp":  # linear beyond 0 .. 1 too (a level summed above 1), as fuzzylite's Ramp
            start, end = params
            return start + (end - start) * y
    xs, ms = _slope(shape, params)
    if ms[-1] < ms[0]:
        xs, ms = xs[::-1], ms[::-1]
    first, last = np.nonzero(ms == ms.min())[0][-1], np.nonzero(ms == ms.max())[0][0]
    return np.interp(y, ms[first:last + 1], xs[first:last + 1])


def problems(shape: str, params: tuple[float, ...], lo: float, hi: float) -> list[tuple[int | None, str]]:
    """What is wrong with a shape's parameters: (index of the parameter or None, message)."""
    names = SHAPES[shape]
    if shape == "discrete":
        return _discrete_problems(params)
    if len(params) != len(names):
        return [(None, f"{shape} takes {len(names)} parameters ({', '.join(names)}), not {len(params)}")]
    found = []
    if any(not np.isfinite(p) for p in params):
        return [(None, f"{shape} parameters must be finite numbers")]
    if shape not in _ORDERED:
        return _curve_problems(shape, params)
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


def _discrete_problems(params: tuple[float, ...]) -> list[tuple[int | None, str]]:
    if not params or len(params) % 2:
        return [(None, f"discrete takes x, degree pairs, not {len(params)} numbers")]
    if any(not np.isfinite(p) for p in params):
        return [(None, "discrete parameters must be finite numbers")]
    found = []
    for i in range(2, len(params), 2):
        if params[i] < params[i - 2]:
            found.append((i, f"discrete points must not decrease in x: {params[i - 2]:g} > {params[i]:g}"))
    for i in range(1, len(params), 2):
        if not 0.0 <= params[i] <= 1.0:
            found.append((i, f"discrete degree {params[i]:g} is outside 0 .. 1"))
    if not any(params[1::2]):
        found.append((None, "discrete is zero everywhere"))
    return found


def _curve_problems(shape: str, params: tuple[float, ...]) -> list[tuple[int | None, str]]:
    """Only what a curve's formula needs (its parameters may lie outside the
    universe: a gaussian's mean, a sigmoid's inflection)."""
    names = SHAPES[shape]
    found = []

    def positive(i):
        if not params[i] > 0:
            found.append((i, f"{shape} parameter {names[i]} must be positive, not {params[i]:g}"))

    def nonzero(i):
        if params[i] == 0:
            found.append((i, f"{shape} parameter {names[i]} must not be zero"))

    def increasing(i, j):
        if not params[i] < params[j]:
            found.append((j, f"{shape} needs {names[i]} < {names[j]}, not {params[i]:g} >= {params[j]:g}"))

    if shape in ("rectangle", "s_shape", "z_shape"):
        increasing(0, 1)
    elif shape in ("arc", "semi_ellipse") and params[0] == params[1]:
        found.append((1, f"{shape} has zero width: {names[0]} = {names[1]} = {params[0]:g}"))
    elif shape == "binary" and params[1] not in (1.0, -1.0):
        found.append((1, f"binary direction is +1 (from start up) or -1 (up to start), not {params[1]:g}"))
    elif shape in ("ramp", "concave"):
        if params[0] == params[1]:
            found.append((1, f"{shape} has zero width: {names[0]} = {names[1]} = {params[0]:g}"))
    elif shape == "gaussian":
        positive(1)
    elif shape == "gaussian_product":
        positive(1)
        positive(3)
    elif shape == "bell":
        positive(1)
        positive(2)
    elif shape == "sigmoid":
        nonzero(1)
    elif shape == "pi_shape":
        increasing(0, 1)
        increasing(2, 3)
    elif shape in ("cosine", "spike"):
        positive(1)
    return found


def polyline(shape: str, params: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The corner points of a piecewise-linear shape, edges of zero width dropped."""
    if shape == "rectangle":
        shape, params = "trapezoid", (params[0], params[0], params[1], params[1])
    if shape == "ramp":
        s, e = params
        points = [(s, 0.0), (e, 1.0), (e + _FAR, 1.0)] if s < e else [(e - _FAR, 1.0), (e, 1.0), (s, 0.0)]
        xs, ms = zip(*points)
        return np.array(xs, dtype=float), np.array(ms, dtype=float)
    if shape == "binary":
        s = params[0]
        points = [(s, 1.0), (s + _FAR, 1.0)] if params[1] > 0 else [(s - _FAR, 1.0), (s, 1.0)]
        xs, ms = zip(*points)
        return np.array(xs, dtype=float), np.array(ms, dtype=float)
    if shape == "discrete":
        pairs = list(zip(params[0::2], params[1::2]))
        points = [(pairs[0][0] - _FAR, pairs[0][1])] + pairs + [(pairs[-1][0] + _FAR, pairs[-1][1])]
        unique = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
        xs, ms = zip(*unique)
        return np.array(xs, dtype=float), np.array(ms, dtype=float)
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
    if shape in ("linear", "formula"):
        raise ValueError(f"a {shape} term is a point that moves with the inputs, not a membership function")
    if shape == "function":
        raise ValueError("a function term's membership needs its formula: model.Term.membership")
    if shape == "bspline":
        return bspline(params, x)
    if shape in _CURVES:
        return _CURVES[shape](x, *params)
    xs, ms = polyline(shape, params)
    return np.maximum(one_sided(xs, ms, x, "left"), one_sided(xs, ms, x, "right"))


def peak(shape: str, params: tuple[float, ...], lo: float, hi: float) -> float:
    """The prototype value of a term: a point of full membership.

    For a triangle its apex; for a shoulder (a trapezoid whose core reaches a
    universe bound) the inner end of its core, which is the peak a partition
    declares; for other trapezoids the middle of the core."""
    if shape in POINT_SHAPES:  # a linear term: its constant, the point at all-zero inputs
        return params[0]
    if shape == "triangle":
        return params[1]
    if shape == "bspline":
        return bspline_peak(params, lo, hi)
    if shape == "rectangle":  # its ends may lie outside the universe
        return _core_middle(params[0], params[1], lo, hi)
    if shape != "trapezoid":
        return _curve_peak(shape, params, lo, hi)
    a, b, c, d = params
    if a == b == lo and c < hi:
        return c
    if c == d == hi and b > lo:
        return b
    return (b + c) / 2


def _clip(x: float, lo: float, hi: float) -> float:
    return float(min(max(x, lo), hi))


def _curve_peak(shape: str, params: tuple[float, ...], lo: float, hi: float) -> float:
    """The point of highest membership in [lo, hi]: in closed form where the shape
    is unimodal or monotonic, else by a fine grid."""
    p = params
    if shape in ("gaussian", "bell", "cosine", "spike"):
        return _clip(p[0], lo, hi)
    if shape == "arc":
        return _clip(p[1], lo, hi)  # full membership at (and beyond) its end
    if shape == "semi_ellipse":
        return _clip((p[0] + p[1]) / 2, lo, hi)
    if shape == "binary":
        return _core_middle(p[0], hi, lo, hi) if p[1] > 0 else _core_middle(lo, p[0], lo, hi)
    if shape == "discrete":  # the middle of the highest run of points
        xs, ms = np.array(p[0::2]), np.array(p[1::2])
        top = xs[ms == ms.max()]
        first = lo if top[0] == xs[0] else float(top[0])  # the degree is constant beyond the ends
        last = hi if top[-1] == xs[-1] else float(top[-1])
        return _core_middle(first, last, lo, hi)
    if shape in ("ramp", "concave"):  # full membership from `end` on, away from the other parameter
        return _clip(p[1], lo, hi)
    if shape == "s_shape":
        return _clip(p[1], lo, hi)
    if shape == "z_shape":
        return _clip(p[0], lo, hi)
    if shape == "sigmoid":
        return float(hi if p[1] > 0 else lo)
    if shape == "gaussian_product" and p[0] <= p[2]:
        return _core_middle(p[0], p[2], lo, hi)
    if shape == "pi_shape" and p[1] <= p[2]:
        return _core_middle(p[1], p[2], lo, hi)
    grid = np.linspace(lo, hi, 20001)
    mu = membership(shape, params, grid)
    best = int(np.argmax(mu))
    near = mu >= mu[best] - 1e-9  # the middle of the (numerically) flat top around the maximum
    first, last = best, best
    while first > 0 and near[first - 1]:
        first -= 1
    while last < len(grid) - 1 and near[last + 1]:
        last += 1
    return float(grid[(first + last) // 2])


def _core_middle(b: float, c: float, lo: float, hi: float) -> float:
    """Like a trapezoid's peak: the inner end of a core that reaches a bound, else its middle."""
    b, c = _clip(b, lo, hi), _clip(c, lo, hi)
    if b == lo and c < hi:
        return c
    if c == hi and b > lo:
        return b
    return (b + c) / 2


# ---------------------------------------------------------------- fuzzylite's curves
#
# Each is fuzzylite's membership (pyfuzzylite 8, fuzzylite/term.py) at height 1,
# the same arithmetic in the same order so that results agree to the last digit.


def gaussian(x, mean, sigma):
    """fuzzylite Gaussian: exp(-(x - mean)^2 / (2 sigma^2))."""
    return np.exp(-np.square(x - mean) / (2.0 * sigma ** 2))


def gaussian_product(x, mean_a, sigma_a, mean_b, sigma_b):
    """fuzzylite GaussianProduct: the left gaussian below mean_a, times the right one above mean_b."""
    a = np.where(x < mean_a, gaussian(x, mean_a, sigma_a), 1.0)
    b = np.where(x > mean_b, gaussian(x, mean_b, sigma_b), 1.0)
    return a * b


def bell(x, center, width, slope):
    """fuzzylite Bell (generalised bell): 1 / (1 + |(x - center) / width|^(2 slope))."""
    return 1.0 / (1.0 + np.power(np.abs((x - center) / width), 2.0 * slope))


def sigmoid(x, inflection, slope):
    """fuzzylite Sigmoid: 1 / (1 + exp(-slope (x - inflection)))."""
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.exp(-slope * (x - inflection)))


def sigmoid_difference(x, left, rising, falling, right):
    """fuzzylite SigmoidDifference: |sigmoid(left, rising) - sigmoid(right, falling)|."""
    return np.abs(sigmoid(x, left, rising) - sigmoid(x, right, falling))


def sigmoid_product(x, left, rising, falling, right):
    """fuzzylite SigmoidProduct: sigmoid(left, rising) * sigmoid(right, falling)."""
    return sigmoid(x, left, rising) * sigmoid(x, right, falling)


def s_shape(x, start, end):
    """fuzzylite SShape: 0, a rising quadratic spline from start to end, 1."""
    s, e = start, end
    return np.where(x <= s, 0.0, np.where(x <= 0.5 * (s + e), 2.0 * np.square((x - s) / (e - s)),
                                          np.where(x < e, 1.0 - 2.0 * np.square((x - e) / (e - s)), 1.0)))


def z_shape(x, start, end):
    """fuzzylite ZShape: 1, a falling quadratic spline from start to end, 0."""
    s, e = start, end
    return np.where(x <= s, 1.0, np.where(x < 0.5 * (s + e), 1.0 - 2.0 * np.square((x - s) / (e - s)),
                                          np.where(x < e, 2.0 * np.square((x - e) / (e - s)), 0.0)))


def pi_shape(x, bottom_left, top_left, top_right, bottom_right):
    """fuzzylite PiShape: SShape(bottom_left, top_left) * ZShape(top_right, bottom_right)."""
    return s_shape(x, bottom_left, top_left) * z_shape(x, top_right, bottom_right)


def cosine(x, center, width):
    """fuzzylite Cosine: (1 + cos(2 pi (x - center) / width)) / 2 within width / 2 of the center."""
    within = (x >= center - 0.5 * width) & (x <= center + 0.5 * width)
    return np.where(np.isfinite(x) & within, 0.5 * (1.0 + np.cos(2.0 / width * np.pi * (x - center))), 0.0)


def spike(x, center, width):
    """fuzzylite Spike: exp(-|10 (x - center) / width|)."""
    return np.exp(-np.abs(10.0 / width * (x - center)))


def concave(x, inflection, end):
    """fuzzylite Concave: (e - i) / (2e - i - x) below end when i <= e (increasing),
    (i - e) / (i - 2e + x) above end when i >= e (decreasing), else 1."""
    i, e = inflection, end
    increasing = (i <= e) & (x < e)
    decreasing = (i >= e) & (x > e)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(increasing, (e - i) / (2.0 * e - i - x),
                        np.where(decreasing, (i - e) / (i - 2.0 * e + x), 1.0))


def arc(x, start, end):
    """fuzzylite's Arc: sqrt(r^2 - (x - end)^2) / |r| between start and end (r = end - start),
    1 beyond end, 0 before start."""
    r = end - start
    inside = (start <= x) & (x <= end) if start < end else (end <= x) & (x <= start)
    beyond = (x > end) if start < end else (x < end)
    with np.errstate(invalid="ignore"):
        return np.where(inside, np.sqrt(np.maximum(r * r - (x - end) ** 2, 0.0)) / abs(r), beyond.astype(float))


def semi_ellipse(x, start, end):
    """fuzzylite's SemiEllipse: a half circle of radius (end - start) / 2 scaled to height 1."""
    s, e = min(start, end), max(start, end)
    r, c = (e - s) / 2, (s + e) / 2
    with np.errstate(invalid="ignore"):
        return np.where((x >= s) & (x <= e), np.sqrt(np.maximum(r * r - (x - c) ** 2, 0.0)) / r, 0.0)


_CURVES = {
    "gaussian": gaussian, "gaussian_product": gaussian_product, "bell": bell, "sigmoid": sigmoid,
    "sigmoid_difference": sigmoid_difference, "sigmoid_product": sigmoid_product, "s_shape": s_shape,
    "z_shape": z_shape, "pi_shape": pi_shape, "cosine": cosine, "spike": spike, "concave": concave,
    "arc": arc, "semi_ellipse": semi_ellipse,
}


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
    """Points where a shape's formula changes: polyline corners, B-spline knots, or
    for a curve its breakpoints and where it is essentially zero (mean +- 3 sigma)."""
    p = params
    if shape == "ramp":
        return (p[0], p[1])
    if shape == "discrete":
        return tuple(p[0::2])
    if shape in ("arc", "semi_ellipse"):
        return (p[0], p[1])
    if shape == "binary":
        return (p[0],)
    if shape in ("gaussian",):
        return (p[0] - 3 * p[1], p[0], p[0] + 3 * p[1])
    if shape == "gaussian_product":
        return (p[0] - 3 * p[1], p[0], p[2], p[2] + 3 * p[3])
    if shape == "bell":
        return (p[0] - 2 * p[1], p[0] - p[1], p[0], p[0] + p[1], p[0] + 2 * p[1])
    if shape == "sigmoid":
        return (p[0] - 4 / abs(p[1]), p[0], p[0] + 4 / abs(p[1]))
    if shape in ("sigmoid_difference", "sigmoid_product"):
        left, rising, falling, right = p
        return tuple(v for v in (left - 4 / abs(rising), left, left + 4 / abs(rising), right - 4 / abs(falling),
                                 right, right + 4 / abs(falling)) if np.isfinite(v))
    if shape in ("s_shape", "z_shape"):
        return (p[0], (p[0] + p[1]) / 2, p[1])
    if shape == "pi_shape":
        return (p[0], (p[0] + p[1]) / 2, p[1], p[2], (p[2] + p[3]) / 2, p[3])
    if shape == "cosine":
        return (p[0] - p[1] / 2, p[0], p[0] + p[1] / 2)
    if shape == "spike":
        return (p[0] - p[1] / 2, p[0], p[0] + p[1] / 2)
    if shape == "concave":
        return (p[0], p[1])
    if shape == "bspline":
        order, index = int(params[0]), int(params[1])
        return tuple(params[2 + index: 2 + index + order + 1])
    if shape == "singleton":
        return (params[0],)
    if shape in FORMULA_SHAPES:  # nothing known about a formula's shape
        return ()
    return tuple(polyline(shape, params)[0])
