"""Vectorised 2-D geometry: distances and ray casts against segments and circles.

Everything is numpy broadcasting over a leading robot axis N, so one call serves one robot or a
batch.  Units are whatever the caller uses (the simulator uses mm).  Shapes:

    points  P (N, Q, 2)          rays  O, D (N, R, 2), D of unit length
    segments A, B (N | 1, S, 2)  circles C (N | 1, M, 2), radii r (M,)

Results are (N, Q, S) / (N, R) arrays; a ray that hits nothing gives +inf.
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
    np.clip(t, 0.0, 1.0, out=t)
    px -= t * ux
    py -= t * uy
    return np.sqrt(px * px + py * py)


def circle_distance(P: np.ndarray, C: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Signed distance from every point to every circle's outline (negative inside): (N, Q, M)."""
    if C.shape[-2] == 0:
        return np.full(P.shape[:-1] + (0,), INF)
    diff = P[:, :, None, :] - C[:, None]
    return np.sqrt((diff * diff).sum(-1)) - r


def ray_segments(O: np.ndarray, D: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distance along each ray to the nearest segment it hits: (N, R)."""
    if A.shape[-2] == 0:
        return np.full(O.shape[:-1], INF)
    E = (B - A)[:, None]                       # (N|1, 1, S, 2)
    W = A[:, None] - O[:, :, None, :]          # (N, R, S, 2)
    Dx = D[:, :, None, :]
    denom = cross(Dx, E)                       # (N, R, S)
    safe = np.where(np.abs(denom) < 1e-12, 1e-12, denom)
    t = cross(W, E) / safe
    u = cross(W, Dx) / safe
    hit = (np.abs(denom) >= 1e-12) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(hit, t, INF).min(-1)


def ray_circles(O: np.ndarray, D: np.ndarray, C: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Distance along each ray to the nearest circle it hits (0 from inside): (N, R)."""
    if C.shape[-2] == 0:
        return np.full(O.shape[:-1], INF)
    W = O[:, :, None, :] - C[:, None]          # (N, R, M, 2)
    b = (W * D[:, :, None, :]).sum(-1)
    c = (W * W).sum(-1) - r * r
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    t = -b - root
    t = np.where(c <= 0.0, 0.0, t)
    hit = (disc >= 0.0) & (t >= 0.0)
    return np.where(hit, t, INF).min(-1)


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


def segments_cross(p1, p2, q1, q2, eps: float = 1e-9) -> bool:
    """Proper crossing of two segments (touching at an end point does not count)."""
    d1 = cross(q2 - q1, p1 - q1)
    d2 = cross(q2 - q1, p2 - q1)
    d3 = cross(p2 - p1, q1 - p1)
    d4 = cross(p2 - p1, q2 - p1)
    return bool(((d1 > eps and d2 < -eps) or (d1 < -eps and d2 > eps))
                and ((d3 > eps and d4 < -eps) or (d3 < -eps and d4 > eps)))


# ---------------------------------------------------------------------- component (x / y) kernels
# The same computations on separate x and y arrays, one segment / circle at a time against all
# rays (long contiguous inner loops, small temporaries that stay in cache, no (..., 2) arrays).
# Rays ox, oy, dx, dy share one shape; segment k is ax[k], ay[k], ex[k], ey[k] (``E = B - A``),
# scalars or arrays broadcastable to the ray shape; likewise circle k is cx[k], cy[k], r[k].

def ray_segments_xy(ox, oy, dx, dy, ax, ay, ex, ey) -> np.ndarray:
    """Distance along each ray to the nearest segment A + u E it hits (+inf for none), in the
    rays' shape.  Bit for bit the arithmetic of ``ray_segments``."""
    best = np.full(np.broadcast_shapes(np.shape(ox), np.shape(dx)), INF)
    for k in range(len(ax)):
        axk, ayk, exk, eyk = ax[k], ay[k], ex[k], ey[k]
        denom = dx * eyk
        denom -= dy * exk
        wx = axk - ox
        wy = ayk - oy
        t = wx * eyk
        t -= wy * exk
        u = wx * dy
        u -= wy * dx
        small = np.abs(denom) < 1e-12
        np.copyto(denom, 1e-12, where=small)
        t /= denom
        u /= denom
        hit = u >= 0.0
        hit &= u <= 1.0
        hit &= t >= 0.0
        hit &= ~small
        hit &= t < best
        np.copyto(best, t, where=hit)
    return best


def ray_circles_xy(ox, oy, dx, dy, cx, cy, r) -> np.ndarray:
    """Distance along each ray to the nearest circle it hits (0 from inside), as ``ray_circles``."""
    best = np.full(np.broadcast_shapes(np.shape(ox), np.shape(dx)), INF)
    for k in range(len(r)):
        wx = ox - cx[k]
        wy = oy - cy[k]
        b = wx * dx
        b += wy * dy
        c = wx * wx
        c += wy * wy
        c -= r[k] * r[k]
        disc = b * b
        disc -= c
        root = np.sqrt(np.maximum(disc, 0.0))
        t = -b
        t -= root
        inside = c <= 0.0
        np.copyto(t, 0.0, where=inside)
        hit = disc >= 0.0
        hit &= t >= 0.0
        hit &= t < best
        np.copyto(best, t, where=hit)
    return best
