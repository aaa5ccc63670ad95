"""Subgoal planner: a visibility graph over the KNOWN static obstacles, shortest path by Dijkstra.

Each known obstacle is inflated by the robot's radius plus a margin: the Minkowski sum of the
convex polygon (or circle) with a circumscribed regular 16-gon, so the inflated shape contains the
true configuration-space obstacle.  Nodes are the start, the goal and the inflated vertices that
lie inside the arena shrunk by the same amount and in no other inflated obstacle; an edge joins two
nodes when the segment between them crosses no inflated obstacle's interior.  The path's interior
nodes are the subgoals.  Extra obstacles (e.g. places where the robot met a dead end) can be added
as circles, or as the convex hull of points the robot saw.  Unknown obstacles are never given to the planner.
"""

from __future__ import annotations

import heapq

import numpy as np

from . import geometry as g
from .world import Obstacle

SIDES = 16


def inflate(o: Obstacle, amount: float) -> np.ndarray:
    ang = np.arange(SIDES) * 2 * np.pi / SIDES + np.pi / SIDES
    unit = np.stack([np.cos(ang), np.sin(ang)], -1) / np.cos(np.pi / SIDES)
    if o.kind == "circle":
        return g.convex_hull(np.asarray(o.center) + unit * (o.radius + amount))
    pts = (np.asarray(o.points)[:, None, :] + amount * unit[None]).reshape(-1, 2)
    return g.convex_hull(pts)


class Planner:
    def __init__(self, width: float, height: float, obstacles: list[Obstacle], inflation: float):
        self.width, self.height, self.inflation = width, height, inflation
        self.polygons = [inflate(o, inflation) for o in obstacles]

    def add_circle(self, center, radius: float) -> None:
        self.polygons.append(inflate(Obstacle("mark", "circle", center=np.asarray(center, float),
                                              radius=radius), self.inflation))

    def add_polygon(self, points) -> None:
        """An obstacle the robot found (sim/dead_end.py): the convex hull of ``points``."""
        hull = g.convex_hull(np.asarray(points, float))
        self.polygons.append(inflate(Obstacle("mark", "polygon", points=hull), self.inflation))

    def inside_arena(self, p) -> bool:
        m = self.inflation
        return m <= p[0] <= self.width - m and m <= p[1] <= self.height - m

    def blocked_by(self, p) -> list[int]:
        return [i for i, poly in enumerate(self.polygons) if g.point_in_convex(p, poly)]

    def _edges(self):
        A, B, owner = [], [], []
        for i, poly in enumerate(self.polygons):
            a, b = g.polygon_edges(poly)
            A.append(a)
            B.append(b)
            owner += [i] * len(a)
        return np.concatenate(A), np.concatenate(B), np.array(owner)

    def free(self, p, q, ignore=()) -> bool:
        """The segment p-q crosses no inflated obstacle's interior (vectorised over all edges)."""
        if not self.polygons:
            return True
        A, B, owner = self._cache if getattr(self, "_cache_n", -1) == len(self.polygons) else self._rebuild()
        keep = ~np.isin(owner, list(ignore)) if ignore else np.ones(len(A), bool)
        eps = 1e-9
        e = B - A
        d1 = g.cross(e, p - A)
        d2 = g.cross(e, q - A)
        r = q - p
        d3 = g.cross(r, A - p)
        d4 = g.cross(r, B - p)
        crossing = (((d1 > eps) & (d2 < -eps)) | ((d1 < -eps) & (d2 > eps))) & \
                   (((d3 > eps) & (d4 < -eps)) | ((d3 < -eps) & (d4 > eps)))
        if (crossing & keep).any():
            return False
        # a chord between two vertices of one polygon: its midpoint is inside
        mid = 0.5 * (p + q)
        inside = g.cross(e, mid - A) > eps
        per = np.ones(len(self.polygons), bool)
        np.logical_and.at(per, owner, inside)
        if ignore:
            per[list(ignore)] = False
        return not per.any()

    def _visibility(self, P: np.ndarray, ignore_from_start) -> np.ndarray:
        """vis[u, v]: the segment between nodes u and v crosses no inflated obstacle (all pairs at once)."""
        n = len(P)
        if not self.polygons:
            return ~np.eye(n, dtype=bool)
        A, B, owner = self._rebuild()
        eps = 1e-9
        p, q = P[:, None, None, :], P[None, :, None, :]            # (n, 1, 1, 2), (1, n, 1, 2)
        e = (B - A)[None, None]
        d1 = g.cross(e, p - A)
        d2 = g.cross(e, q - A)
        r = q - p
        d3 = g.cross(r, A - p)
        d4 = g.cross(r, B - p)
        crossing = (((d1 > eps) & (d2 < -eps)) | ((d1 < -eps) & (d2 > eps))) & \
                   (((d3 > eps) & (d4 < -eps)) | ((d3 < -eps) & (d4 > eps)))          # (n, n, E)
        inside = g.cross(e, 0.5 * (p + q) - A) > eps
        per = np.ones((n, n, len(self.polygons)), bool)
        for i in range(len(self.polygons)):
            per[:, :, i] = inside[:, :, owner == i].all(-1)
        blocked_edge = np.zeros((n, n, len(self.polygons)), bool)
        for i in range(len(self.polygons)):
            blocked_edge[:, :, i] = crossing[:, :, owner == i].any(-1)
        blocked = blocked_edge | per
        for i in ignore_from_start:            # the start may leave the obstacle it is in
            blocked[0, :, i] = blocked[:, 0, i] = False
        vis = ~blocked.any(-1)
        np.fill_diagonal(vis, False)
        return vis

    def _rebuild(self):
        self._cache = self._edges()
        self._cache_n = len(self.polygons)
        return self._cache

    def plan(self, start, goal) -> list[np.ndarray] | None:
        """Waypoints start .. goal (both included), or None when the goal cannot be reached."""
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        # a start inside an inflated obstacle (the robot came close to it) may leave it directly
        ignore = set(self.blocked_by(start))
        nodes = [start, goal]
        for i, poly in enumerate(self.polygons):
            for v in poly:
                if self.inside_arena(v) and not [j for j in self.blocked_by(v) if j != i]:
                    nodes.append(v)
        n = len(nodes)
        vis = self._visibility(np.array(nodes), ignore)
        W = np.hypot(*(np.array(nodes)[:, None] - np.array(nodes)[None]).transpose(2, 0, 1))
        dist = np.full(n, np.inf)
        prev = [-1] * n
        dist[0] = 0.0
        heap = [(0.0, 0)]
        done = np.zeros(n, bool)
        while heap:
            d, u = heapq.heappop(heap)
            if done[u]:
                continue
            done[u] = True
            if u == 1:
                break
            for v in np.flatnonzero(vis[u] & ~done):
                if d + W[u, v] < dist[v]:
                    dist[v] = d + W[u, v]
                    prev[v] = u
                    heapq.heappush(heap, (dist[v], v))
        if not np.isfinite(dist[1]):
            return None
        path, u = [], 1
        while u != -1:
            path.append(nodes[u])
            u = prev[u]
        return path[::-1]
