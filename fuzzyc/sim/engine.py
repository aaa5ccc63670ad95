"""The physics: N Kheperas, each in its own copy of the world, stepped together.

One control period (default 50 ms) = SUBSTEPS physics steps (default 10 x 5 ms), all computed at
once: the wheel commands are constant over a period, so every substep's ground speeds (with slip)
and poses come from cumulative sums, and the collision check runs on all substep poses in one
vectorised call.

Wheels and slip: a wheel turns at the commanded speed (the Khepera's motor PID), and its encoder
counts that rotation (12 pulses per mm, integer counts).  The ground moves under it at
``cmd * (1 + bias + e)``: ``bias`` ~ N(0, slip_bias) per robot and wheel (a wheel-diameter
mismatch, drawn once), ``e`` ~ N(0, slip_sigma) per substep.  So odometry drifts as on the real
robot.  No acceleration limit is modelled.

Collisions: if the body would overlap an obstacle or wall at some substep, the robot stays at the
last free pose for the rest of the period (its motors stall, the encoders stop) and one collision
is counted per contact episode.  ``clearance`` is body-edge distance to the nearest obstacle.  A
robot whose clearance (minus the most it and the obstacles can move in a period) stays above
EXACT_RANGE (60 mm) skips the per-substep check and keeps a lower bound instead, so the reported
minimum clearance is exact below 60 mm (where it matters) and a lower bound of the true value above.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import robot as kh
from .world import World


EXACT_RANGE = 60.0   # mm: closer than this, clearance and collisions are checked at every substep


@dataclass
class Noise:
    ir_sigma: float = 0.0       # counts
    slip_sigma: float = 0.0     # relative, per substep
    slip_bias: float = 0.0      # relative, per robot and wheel

    @classmethod
    def from_spec(cls, spec: dict | None) -> "Noise":
        spec = spec or {}
        return cls(float(spec.get("ir_sigma", 0.0)), float(spec.get("slip_sigma", 0.0)),
                   float(spec.get("slip_bias", 0.0)))


class Batch:
    """State of N robots.  Poses are (x mm, y mm, theta rad)."""

    def __init__(self, world: World, start: np.ndarray, n: int, noise: Noise, seed=None,
                 control_period: float = 0.05, substeps: int = 10, ray_offsets: np.ndarray | None = None):
        self.world = world
        self.n = n
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.dt = control_period
        self.substeps = substeps
        self.ray_offsets = kh.RAY_OFFSETS if ray_offsets is None else np.asarray(ray_offsets, dtype=float)
        self.t = 0.0
        self.pose = np.tile(np.asarray(start, dtype=float), (n, 1))
        self.wheel_travel = np.zeros((n, 2))          # mm the wheels turned (encoder truth)
        self.encoders = np.zeros((n, 2), dtype=np.int64)
        self.odometry = self.pose.copy()               # dead reckoning from the encoders
        self.bias = self.rng.normal(0.0, noise.slip_bias, (n, 2)) if noise.slip_bias else np.zeros((n, 2))
        J = len(world.movable)
        self.T = np.tile(world.mov_ref0[None], (n, 1, 1)).reshape(n, J, 2)
        self.active = np.ones((n, J), dtype=bool)
        self.ticks = np.zeros((n, J), dtype=np.int64)  # per-robot script clocks (control periods)
        self._tables: dict[int, np.ndarray] = {}
        self.frozen = np.zeros(n, dtype=bool)          # finished robots do not move
        self.in_contact = np.zeros(n, dtype=bool)
        self.collisions = np.zeros(n, dtype=int)
        self.min_clearance = np.full(n, np.inf)
        self.path_length = np.zeros(n)
        self.readings = np.zeros((n, 8), dtype=np.int64)
        self.clearance_now = np.zeros(n)               # body clearance at the current pose
        self.obstacle_speed = max([world.movable[j].motion.speed for j in world.scripted], default=0.0)
        if J:
            self._place_scripted()
        self.clearance_now = world.clearance(self.pose[:, None, :2], self.T, self.active)[:, 0] - kh.RADIUS

    def refresh_clearance(self, robots=None) -> None:
        """Recompute the body clearance of ``robots`` (all by default) at their current poses.  Call
        it whenever the world changes outside the physics (an object dropped into it): the sensors and
        the collision check trust ``clearance_now`` to skip robots far from everything."""
        idx = np.arange(self.n) if robots is None else np.atleast_1d(np.asarray(robots))
        self.clearance_now[idx] = self.world.clearance(self.pose[idx, None, :2], self.T[idx],
                                                       self.active[idx])[:, 0] - kh.RADIUS

    # ------------------------------------------------------------------ sensors
    def sense(self) -> np.ndarray:
        """Integer readings (N, 8) of the eight IR sensors at the current true poses."""
        # only robots whose body is within sensing range of something need the ray cast
        near = np.flatnonzero(self.clearance_now <= kh.IR_RANGE + 1.0)
        r = np.zeros((self.n, 8))
        if len(near):
            O, D = kh.sensor_rays(self.pose[near], self.ray_offsets)
            dist = self.world.raycast(O, D, self.T[near], self.active[near]).reshape(len(near), 8, -1).min(-1)
            r[near] = kh.ir_response(dist)
        if self.noise.ir_sigma:
            r = r + self.rng.normal(0.0, self.noise.ir_sigma, r.shape)
        self.readings = np.clip(np.rint(r), 0, kh.IR_MAX).astype(np.int64)
        return self.readings

    # ------------------------------------------------------------------ moving obstacles
    def _scripted_position(self, j: int, ticks: np.ndarray) -> np.ndarray:
        """Position of scripted obstacle j after ``ticks`` control periods of its script clock,
        from a table extended a thousand periods at a time."""
        table = self._tables.get(j)
        need = int(ticks.max()) + 1
        if table is None or len(table) < need:
            size = (need // 1000 + 1) * 1000
            table = self.world.movable[j].motion.position(np.arange(size) * self.dt)
            self._tables[j] = table
        return table[ticks]

    def _scripted_positions(self, J: np.ndarray, ticks: np.ndarray) -> np.ndarray:
        """Positions (N, S, 2) of the scripted obstacles J at script clocks ticks (N, S), from one
        stacked table (S, L, 2), extended a thousand periods at a time."""
        table = getattr(self, "_stacked", None)
        if table is None or table.shape[1] <= int(ticks.max()):
            size = (int(ticks.max()) // 1000 + 1) * 1000
            table = np.stack([self.world.movable[j].motion.position(np.arange(size) * self.dt) for j in J])
            self._stacked = table
        return table[np.arange(len(J))[None], ticks]

    def _place_scripted(self):
        for j in self.world.scripted:
            self.T[:, j] = self._scripted_position(j, self.ticks[:, j])

    def _advance_obstacles(self) -> np.ndarray:
        """Next-period positions of the scripted obstacles, yielding to the robots.

        The yield test uses the obstacle's bounding circle (``extent``), so a box waits a little
        early near its corners."""
        T1 = self.T.copy()
        w = self.world
        if not w.scripted:
            return T1
        if not hasattr(self, "_J"):
            J = np.array(w.scripted)
            self._J = J
            self._polite = np.array([w.movable[j].motion.yield_ for j in J])
            self._yield_at = kh.RADIUS + np.array([w.movable[j].motion.yield_margin for j in J]) + w.extent[J]
        J = self._J
        ticks = self.ticks[:, J]
        nxt = self._scripted_positions(J, ticks + 1)                               # (N, S, 2)
        P = self.pose[:, None, :2]
        now = self.T[:, J] - P
        now = (now * now).sum(-1)
        then = nxt - P
        then = (then * then).sum(-1)
        # (squared centre distances: the same comparisons as body distance - extent)
        wait = self._polite & (then < self._yield_at ** 2) & (then < now) & self.active[:, J]
        go = ~wait
        self.ticks[:, J] = ticks + go
        T1[:, J] = np.where(go[..., None], nxt, self.T[:, J])
        return T1

    # ------------------------------------------------------------------ physics
    def step(self, left: np.ndarray, right: np.ndarray) -> None:
        """Apply wheel speeds (Khepera units, (N,)) for one control period."""
        n, K = self.n, self.substeps
        h = self.dt / K
        cmd = np.empty((n, 2))
        cmd[:, 0] = left
        cmd[:, 1] = right
        cmd *= kh.SPEED_UNIT                                          # mm/s
        cmd[self.frozen] = 0.0
        base = cmd * (1.0 + self.bias)
        if self.noise.slip_sigma:
            ground = base[:, None, :] * (1.0 + self.rng.normal(0.0, self.noise.slip_sigma, (n, K, 2)))
            gl, gr = ground[..., 0], ground[..., 1]
        else:
            gl = np.repeat(base[:, :1], K, axis=1)
            gr = np.repeat(base[:, 1:], K, axis=1)
        dth = (gr - gl) * (h / kh.WHEEL_BASE)                         # (N, K)
        th_end = np.cumsum(dth, axis=1)
        th_end += self.pose[:, 2:3]
        th_mid = th_end - 0.5 * dth
        half = 0.5 * dth
        small = np.abs(half) < 1e-9
        chord = (0.5 * h) * (gl + gr) * np.where(small, 1.0, np.sin(half) / np.where(small, 1.0, half))
        xy = np.empty((n, K, 2))
        xy[..., 0] = np.cumsum(chord * np.cos(th_mid), axis=1)
        xy[..., 1] = np.cumsum(chord * np.sin(th_mid), axis=1)
        xy += self.pose[:, None, :2]
        w = self.world
        T1 = self._advance_obstacles() if w.movable else self.T
        # exact collision check only for robots that could come within EXACT_RANGE of something
        # this period; the others keep a lower bound of their clearance
        travel = (np.abs(cmd).max(1) * (1.0 + 6.0 * self.noise.slip_sigma + 6.0 * self.noise.slip_bias)
                  + self.obstacle_speed) * self.dt
        need = np.flatnonzero(self.clearance_now - travel < EXACT_RANGE)
        clear = np.full((n, K), np.inf)
        if len(need):
            m = len(need)
            if w.movable:
                frac = (np.arange(1, K + 1) / K)[None, :, None, None]
                T0n = self.T[need]
                Tk = (T0n[:, None] + (T1[need] - T0n)[:, None] * frac).reshape(m * K, -1, 2)
                c = w.clearance(xy[need].reshape(m * K, 1, 2), Tk, np.repeat(self.active[need], K, axis=0))
                clear[need] = c.reshape(m, K) - kh.RADIUS
            else:
                clear[need] = w.clearance(xy[need], self.T, self.active) - kh.RADIUS
        bound = self.clearance_now - travel
        if not len(need):   # nobody near anything: no collision possible, skip the bookkeeping
            self.path_length += np.abs(chord).sum(1)
            self.in_contact[:] = False
            self.clearance_now = bound
            self.pose[:, :2] = xy[:, -1]
            self.pose[:, 2] = th_end[:, -1]
            turned = cmd * self.dt
        else:
            turned = self._resolve(clear, bound, xy, th_end, chord, cmd, h)
        # encoders count the wheel rotation for the substeps the motors actually turned
        self.wheel_travel += turned
        counts = np.floor(self.wheel_travel * kh.PULSES_PER_MM).astype(np.int64)
        delta = (counts - self.encoders) / kh.PULSES_PER_MM
        self.encoders = counts
        self._odometry(delta)
        self.T = T1
        self.t += self.dt

    def _resolve(self, clear, bound, xy, th_end, chord, cmd, h):
        """Collisions, clearance and the new poses when some robot is near an obstacle."""
        n, K = self.n, self.substeps
        self.clearance_now = np.where(np.isfinite(clear[:, -1]), clear[:, -1], bound)
        hit = clear < 0.0
        if not hit.any():           # the common case: nobody touches anything this period
            self.path_length += np.abs(chord).sum(1)
            np.minimum(self.min_clearance, clear.min(1), out=self.min_clearance)
            self.in_contact[:] = False
            self.pose[:, :2] = xy[:, -1]
            self.pose[:, 2] = th_end[:, -1]
            return cmd * self.dt
        colliding = hit.any(1)
        first = np.where(colliding, hit.argmax(1), K)                 # substeps completed
        ok = np.arange(K)[None] < first[:, None]
        self.path_length += np.where(ok, np.abs(chord), 0.0).sum(1)
        seen = np.where(ok, clear, np.inf).min(1)
        seen[colliding] = np.minimum(seen[colliding], 0.0)
        np.minimum(self.min_clearance, seen, out=self.min_clearance)
        self.collisions += colliding & ~self.in_contact
        self.in_contact = colliding
        if colliding.any():
            idx = np.arange(n)
            last = np.maximum(first - 1, 0)
            moved = first > 0
            self.pose[:, :2] = np.where(moved[:, None], xy[idx, last], self.pose[:, :2])
            self.pose[:, 2] = np.where(moved, th_end[idx, last], self.pose[:, 2])
            self.clearance_now = np.where(colliding, np.maximum(clear[idx, last], 0.0), self.clearance_now)
            turned = cmd * (h * first)[:, None]
        else:
            self.pose[:, :2] = xy[:, -1]
            self.pose[:, 2] = th_end[:, -1]
            turned = cmd * self.dt
        return turned

    def _odometry(self, delta: np.ndarray) -> None:
        dl, dr = delta[:, 0], delta[:, 1]
        ds = 0.5 * (dl + dr)
        dth = (dr - dl) / kh.WHEEL_BASE
        th = self.odometry[:, 2]
        self.odometry[:, 0] += ds * np.cos(th + 0.5 * dth)
        self.odometry[:, 1] += ds * np.sin(th + 0.5 * dth)
        self.odometry[:, 2] = th + dth
