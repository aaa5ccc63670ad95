"""Vectorised 2-D geometry: distances and ray casts against segments and circles.

Everything is numpy broadcasting over a leading robot axis N, so one call serves one robot or a
batch.  Units are whatever the caller uses (the simulator uses mm).  Distances take points and
shapes as (..., 2) arrays:

    points  P (N, Q, 2)    segments A, B (N | 1, S, 2)    circles C (N | 1, M, 2), radii r (M,)

and give (N, Q, S) / (N, Q, M) arrays.  Ray casts take x and y components (see ``ray_segments``)
and give one distance per ray, +inf for a ray that hits nothing.
"""

from __future__ import annotations

import numpy as np

INF = np.inf


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def segment_distance(P: np.ndarray, A: np.ndarray, B: np.ndarray, AB=None, inv_len2=None) -> np.ndarray:
    """Distance from every point to every segment: (N, Q, S).  ``AB = B - A`` and ``inv_len2 =
    1 / |AB|^2`` may be given precomputed (fixed segments)."""
    if A.shape[-2] == 0:
        return np.full(P.shape[:-1] + (0,), INF)
    if AB is None:
        AB = B - A
        inv_len2 = 1.0 / np.maximum((AB * AB).sum(-1), 1e-12)
    ax, ay = A[..., 0][:, None], A[..., 1][:, None]              # (N|1, 1, S)
    ux, uy = AB[..., 0][:, None], AB[..., 1][:, None]
    px = P[..., 0][:, :, None] - ax                              # (N, Q, S)
    py = P[..., 1][:, :, None] - ay
    t = (px * ux + py * uy) * inv_len2[:, None]
    np.maximum(t, 0.0, out=t)           # clip to 0 .. 1
    np.minimum(t, 1.0, out=t)
    px -= t * ux
    py -= t * uy
    return np.sqrt(px * px + py * py)


def circle_distance(P: np.ndarray, C: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Signed distance from every point to every circle's outline (negative inside): (N, Q, M)."""
    if C.shape[-2] == 0:
        return np.full(P.shape[:-1] + (0,), INF)
    diff = P[:, :, None, :] - C[:, None]
    return np.sqrt((diff * diff).sum(-1)) - r


def wrap_angle(a):
    """Wrap radians to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def polygon_edges(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    points = np.asarray(points, dtype=float)
    return points, np.roll(points, -1, axis=0)


def polygon_area(points: np.ndarray) -> float:
    p = np.asarray(points, dtype=float)
    q = np.roll(p, -1, axis=0)
    return 0.5 * float((p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]).sum())


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain), no repeated first point."""
    pts = sorted(set(map(tuple, np.round(np.asarray(points, dtype=float), 9))))
    if len(pts) <= 2:
        return np.array(pts)

    def half(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def point_in_convex(p: np.ndarray, poly: np.ndarray, eps: float = 1e-9) -> bool:
    """Strictly inside a counter-clockwise convex polygon."""
    a, b = polygon_edges(poly)
    return bool((cross(b - a, np.asarray(p) - a) > eps).all())


# ---------------------------------------------------------------------- ray casts
# Rays and shapes as separate x and y component arrays (no (..., 2) arrays).  The rays ox, oy, dx,
# dy (origin, unit direction) share one shape; segment k is A + u E, u in [0, 1], with ax[k],
# ay[k], ex[k], ey[k] (E = B - A), circle k has centre cx[k], cy[k] and radius r[k].  A shape's
# entries are scalars or arrays broadcastable against the rays (per-robot shapes: (m, 1) against
# rays (m, R)); a 1-D array holds one scalar per shape.  Shapes are taken in chunks of CHUNK ray-shape
# pairs at once: for one robot (40 rays, a few dozen shapes) that is one vectorised pass, for a
# batch the temporaries stay small enough for the cache.

CHUNK = 8192


def _lead(v, lo: int, hi: int, nd: int) -> np.ndarray:
    """Shapes lo:hi of ``v`` with a leading shape axis, broadcastable against rays of ``nd`` axes."""
    if not isinstance(v, np.ndarray):
        v = np.asarray(v, dtype=float)
    if v.ndim != nd + 1:
        v = v.reshape(v.shape + (1,) * (nd + 1 - v.ndim))
    return v if lo == 0 and hi == len(v) else v[lo:hi]


def ray_segments(ox, oy, dx, dy, ax, ay, ex, ey) -> np.ndarray:
    """Distance along each ray to the nearest segment it hits (+inf for none), in the rays' shape
    (ox, oy, dx, dy: arrays of one shape)."""
    n, nd = len(ax), ox.ndim
    step = max(1, CHUNK // max(ox.size, 1))
    if step == 1:                        # many rays: one segment at a time against all of them
        best = np.full(ox.shape, INF)
        for k in range(n):
            t = _ray_segment(ox, oy, dx, dy, ax[k], ay[k], ex[k], ey[k])
            np.minimum(best, t, out=best)
        return best
    best = None
    for lo in range(0, n, step):
        hi = min(lo + step, n)
        t = _ray_segment(ox, oy, dx, dy, _lead(ax, lo, hi, nd), _lead(ay, lo, hi, nd), _lead(ex, lo, hi, nd),
                         _lead(ey, lo, hi, nd))
        best = t.min(0) if best is None else np.minimum(best, t.min(0), out=best)
    return np.full(ox.shape, INF) if best is None else best


def _ray_segment(ox, oy, dx, dy, ax, ay, ex, ey) -> np.ndarray:
    """Distance along the rays to the segments (broadcast against the rays), +inf where missed."""
    denom = dx * ey
    denom -= dy * ex
    wx = ax - ox
    wy = ay - oy
    small = np.abs(denom) < 1e-12
    denom[small] = 1e-12
    t = wx * ey
    t -= wy * ex
    t /= denom
    u = wx * dy
    u -= wy * dx
    u /= denom
    small |= t < 0.0
    small |= u < 0.0
    small |= u > 1.0
    t[small] = INF
    return t


def ray_circles(ox, oy, dx, dy, cx, cy, r) -> np.ndarray:
    """Distance along each ray to the nearest circle it hits (0 from inside, +inf for none)."""
    n, nd = len(r), ox.ndim
    step = max(1, CHUNK // max(ox.size, 1))
    if step == 1:                        # many rays: one circle at a time against all of them
        best = np.full(ox.shape, INF)
        for k in range(n):
            np.minimum(best, _ray_circle(ox, oy, dx, dy, cx[k], cy[k], r[k]), out=best)
        return best
    best = None
    for lo in range(0, n, step):
        hi = min(lo + step, n)
        t = _ray_circle(ox, oy, dx, dy, _lead(cx, lo, hi, nd), _lead(cy, lo, hi, nd), _lead(r, lo, hi, nd))
        best = t.min(0) if best is None else np.minimum(best, t.min(0), out=best)
    return np.full(ox.shape, INF) if best is None else best


def _ray_circle(ox, oy, dx, dy, cx, cy, r) -> np.ndarray:
    """Distance along the rays to the circles (broadcast against the rays), 0 from inside, +inf
    where missed."""
    wx = ox - cx
    wy = oy - cy
    b = wx * dx + wy * dy
    c = wx * wx + wy * wy - r * r
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    t[c <= 0.0] = 0.0
    t[(disc < 0.0) | (t < 0.0)] = INF
    return t
