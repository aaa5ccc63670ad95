"""The world: an arena, static obstacles, and movable ones (scripted motion, graspable objects).

Units: mm, seconds; angles in the TOML files are degrees.  Every obstacle is a convex polygon or
a circle.  ``known`` obstacles are given to the planner; unknown ones exist only in the world, for
the sensors and the collision check.  Static obstacles are shared by all robots of a batch; a
movable obstacle (one with a ``motion`` script, or ``graspable``) has its own state per robot:
a translation of its shape and an ``active`` flag (a grasped object leaves the world).

A motion script is a polyline of waypoints with a speed (mm/s) and a mode: ``once`` (stop at the
last waypoint), ``loop`` (back to the first) or ``pingpong`` (back and forth), after an optional
``delay``.  With ``yield = true`` (the default) the obstacle behaves like a person pushing a box:
it waits while its next position would bring its bounding circle closer than ``yield_margin`` to
a robot's body, so a collision is always the robot's doing.  Its script clock then stops, per robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import geometry as g


@dataclass
class Motion:
    waypoints: np.ndarray          # (W, 2), absolute positions of the shape's reference point
    speed: float                   # mm/s
    mode: str = "pingpong"         # once | loop | pingpong
    delay: float = 0.0             # s before it starts
    yield_: bool = True
    yield_margin: float = 8.0      # mm

    def __post_init__(self):
        pts = np.asarray(self.waypoints, dtype=float)
        if self.mode == "loop":
            pts = np.vstack([pts, pts[:1]])
        seg = np.sqrt((np.diff(pts, axis=0) ** 2).sum(-1))
        self._pts = pts
        self._cum = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        return float(self._cum[-1])

    def position(self, clock: np.ndarray) -> np.ndarray:
        """Reference point at script time ``clock`` (any shape) -> (..., 2)."""
        s = np.maximum(np.asarray(clock, dtype=float) - self.delay, 0.0) * self.speed
        L = self.length
        if L <= 0:
            return np.broadcast_to(self._pts[0], s.shape + (2,)).copy()
        if self.mode == "loop":
            s = np.mod(s, L)
        elif self.mode == "pingpong":
            s = np.mod(s, 2 * L)
            s = np.where(s > L, 2 * L - s, s)
        else:
            s = np.minimum(s, L)
        x = np.interp(s, self._cum, self._pts[:, 0])
        y = np.interp(s, self._cum, self._pts[:, 1])
        return np.stack([x, y], axis=-1)


@dataclass
class Obstacle:
    name: str
    kind: str                      # polygon | circle (TOML kinds: box, polygon, regular, circle)
    points: np.ndarray | None = None   # polygon, counter-clockwise, absolute at t = 0
    center: np.ndarray | None = None   # circle centre (absolute at t = 0)
    radius: float = 0.0
    known: bool = True
    graspable: bool = False
    motion: Motion | None = None

    @property
    def movable(self) -> bool:
        return self.motion is not None or self.graspable

    @property
    def reference(self) -> np.ndarray:
        """The point a motion script moves (centroid of a polygon, centre of a circle)."""
        if self.kind == "circle":
            return np.asarray(self.center, dtype=float)
        return np.asarray(self.points, dtype=float).mean(axis=0)

    def sides(self) -> list[float]:
        """True side lengths of a polygon (mm)."""
        if self.kind != "polygon":
            return []
        a, b = g.polygon_edges(self.points)
        return [float(v) for v in np.sqrt(((b - a) ** 2).sum(-1))]

    def extent(self) -> float:
        """Radius of a circle around the reference point containing the shape."""
        if self.kind == "circle":
            return self.radius
        return float(np.sqrt(((np.asarray(self.points) - self.reference) ** 2).sum(-1)).max())


def _polygon(spec: dict) -> np.ndarray:
    if "points" in spec:
        pts = np.asarray(spec["points"], dtype=float)
    elif "sides" in spec:  # regular polygon: center, sides, side (length), angle
        n, side = int(spec["sides"]), float(spec["side"])
        R = side / (2 * np.sin(np.pi / n))
        a = np.radians(spec.get("angle", 0.0)) + np.arange(n) * 2 * np.pi / n + np.pi / n
        pts = np.asarray(spec["center"], dtype=float) + R * np.stack([np.cos(a), np.sin(a)], -1)
    else:  # box
        cx, cy = spec["center"]
        w, h = spec["size"]
        ang = np.radians(spec.get("angle", 0.0))
        local = np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
        rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
        pts = local @ rot.T + [cx, cy]
    if g.polygon_area(pts) < 0:
        pts = pts[::-1]
    hull = g.convex_hull(pts)
    if len(hull) != len(pts):
        raise ValueError(f"obstacle {spec.get('name', '?')!r}: polygons must be convex "
                         "(build a concave obstacle from several convex ones)")
    return pts


def obstacle_from_spec(spec: dict, index: int) -> Obstacle:
    kind = spec.get("kind", "box")
    name = spec.get("name", f"obstacle{index}")
    motion = None
    if "motion" in spec:
        m = spec["motion"]
        motion = Motion(np.asarray(m["waypoints"], dtype=float), float(m["speed"]), m.get("mode", "pingpong"),
                        float(m.get("delay", 0.0)), bool(m.get("yield", True)), float(m.get("yield_margin", 8.0)))
    common = dict(name=name, known=bool(spec.get("known", motion is None)),
                  graspable=bool(spec.get("graspable", False)), motion=motion)
    if kind == "circle":
        return Obstacle(kind="circle", center=np.asarray(spec["center"], dtype=float),
                        radius=float(spec["radius"]), **common)
    if kind in ("box", "polygon", "regular"):
        return Obstacle(kind="polygon", points=_polygon(spec), **common)
    raise ValueError(f"obstacle {name!r}: unknown kind {kind!r} (box, polygon, circle)")


@dataclass
class World:
    width: float
    height: float
    obstacles: list[Obstacle] = field(default_factory=list)

    def __post_init__(self):
        static = [o for o in self.obstacles if not o.movable]
        self.movable = [o for o in self.obstacles if o.movable]
        # static segments: the arena walls and every static polygon's edges
        W, H = self.width, self.height
        corners = np.array([[0, 0], [W, 0], [W, H], [0, H]], dtype=float)
        A, B = [corners], [np.roll(corners, -1, axis=0)]
        for o in static:
            if o.kind == "polygon":
                a, b = g.polygon_edges(o.points)
                A.append(a)
                B.append(b)
        self.static_A = np.concatenate(A)[None]
        self.static_B = np.concatenate(B)[None]
        self.static_AB = self.static_B - self.static_A
        self.static_inv = 1.0 / np.maximum((self.static_AB ** 2).sum(-1), 1e-12)
        circles = [o for o in static if o.kind == "circle"]
        self.static_C = np.array([o.center for o in circles], dtype=float).reshape(1, -1, 2)
        self.static_r = np.array([o.radius for o in circles], dtype=float)
        # movable shapes in local coordinates around their reference point
        segA, segB, owner = [], [], []
        for j, o in enumerate(self.movable):
            if o.kind == "polygon":
                a, b = g.polygon_edges(np.asarray(o.points) - o.reference)
                segA.append(a)
                segB.append(b)
                owner += [j] * len(a)
        self.mov_A = np.concatenate(segA) if segA else np.zeros((0, 2))
        self.mov_B = np.concatenate(segB) if segB else np.zeros((0, 2))
        self.mov_owner = np.array(owner, dtype=int)
        self.mov_circle = np.array([j for j, o in enumerate(self.movable) if o.kind == "circle"], dtype=int)
        self.mov_circle_r = np.array([self.movable[j].radius for j in self.mov_circle], dtype=float)
        self.mov_ref0 = np.array([o.reference for o in self.movable], dtype=float).reshape(-1, 2)
        self.scripted = [j for j, o in enumerate(self.movable) if o.motion is not None]
        self.extent = np.array([o.extent() for o in self.movable], dtype=float)

    # ------------------------------------------------------------------ per-robot movable geometry
    def movable_geometry(self, T: np.ndarray, active: np.ndarray):
        """Segments and circles of the movable obstacles for positions T (N, J, 2) and flags (N, J).

        Inactive obstacles are moved far away (1e9 mm), which keeps the arrays rectangular."""
        far = np.where(active[..., None], 0.0, 1e9)
        Tm = T + far
        A = self.mov_A[None] + Tm[:, self.mov_owner]
        B = self.mov_B[None] + Tm[:, self.mov_owner]
        C = Tm[:, self.mov_circle]
        return A, B, C, self.mov_circle_r

    def clearance(self, P: np.ndarray, T: np.ndarray, active: np.ndarray, walls: bool = True) -> np.ndarray:
        """Distance from points P (N, Q, 2) to the nearest obstacle or wall (to the nearest
        obstacle only without ``walls``): (N, Q).

        The static part (shared by the batch, shape (1, S, 2)) and the movable part (per robot) are
        measured separately, so the static geometry is never copied per robot."""
        k = 0 if walls else 4          # the first four static segments are the arena's walls
        d = g.segment_distance(P, self.static_A[:, k:], self.static_B[:, k:], self.static_AB[:, k:],
                               self.static_inv[:, k:]).min(-1, initial=np.inf)
        if len(self.static_r):
            d = np.minimum(d, g.circle_distance(P, self.static_C, self.static_r).min(-1))
        if self.movable:
            A, B, C, r = self.movable_geometry(T, active)
            if len(self.mov_A):
                d = np.minimum(d, g.segment_distance(P, A, B).min(-1))
            if len(r):
                d = np.minimum(d, g.circle_distance(P, C, r).min(-1))
        # a point strictly outside the arena is a collision too
        lo, hi = P.min(), P.max()
        if not walls or (lo >= 0 and hi <= min(self.width, self.height)):
            return d
        x, y = P[..., 0], P[..., 1]
        outside = (x < 0) | (x > self.width) | (y < 0) | (y > self.height)
        return np.where(outside, -d, d)

    def object_distance(self, P: np.ndarray, j: int, offset: np.ndarray) -> np.ndarray:
        """Distance from points P (Q, 2) to movable obstacle j alone, its reference point at
        ``offset``: (Q,) (negative inside a circle)."""
        P = np.asarray(P, dtype=float).reshape(1, -1, 2)
        o = self.movable[j]
        if o.kind == "circle":
            return g.circle_distance(P, np.asarray(offset, dtype=float).reshape(1, 1, 2), np.array([o.radius]))[0, :, 0]
        sel = self.mov_owner == j
        return g.segment_distance(P, (self.mov_A[sel] + offset)[None], (self.mov_B[sel] + offset)[None])[0].min(-1)

    def known_obstacles(self) -> list[Obstacle]:
        return [o for o in self.obstacles if o.known and not o.movable]


def world_from_spec(spec: dict) -> World:
    arena = spec["arena"]
    W, H = arena["size"]
    obstacles = [obstacle_from_spec(o, i) for i, o in enumerate(spec.get("obstacle", []))]
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise ValueError("obstacle names must be unique")
    return World(float(W), float(H), obstacles)
