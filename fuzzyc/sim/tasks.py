"""The main programs around the controllers: navigation (paper Fig. 12) and exploration (Fig. 14).

Both run for a batch of N robots.  Each control period:  sense -> task inputs -> generated
controller -> task logic on its outputs -> wheel speeds -> physics.

Navigation (Fig. 12): the planner gives subgoals; for the current segment (previous subgoal ->
next subgoal) the task computes
    d = signed shortest distance from the robot's centre to the segment, NEGATIVE when the robot is
        LEFT of it (looking along the segment);
    a = angle of divergence, segment direction minus heading in the counter-clockwise world frame,
        wrapped to -180..180 deg: NEGATIVE when the heading is turned LEFT (counter-clockwise) of
        the segment, so that "d is Z and a is N -> Steer is P" (steer right) turns back onto it,
and feeds them with the five sensor inputs to `controller navigation`.  Within ``subgoal_radius``
of a subgoal it switches to the next segment; within ``goal_radius`` of the goal it stops.  When
Replan stays above ``replan_threshold`` for ``replan_steps`` periods, it marks the dead end as
blocked (sim/dead_end.py: what the sensors reading at least ``mark_level`` see, that again
``mark_depth`` mm further on, and a circle of ``mark_radius`` where the front sensors see the
obstacle), plans again from the odometry pose, through a retreat straight back when the robot
stands within the planner's margin of the mark, and turns on the spot toward the new path
(REPLAN_TURN_SPEED, until the path is within REPLAN_TURN_RELEASE of the heading: the rules
answer the sensors at a pocket's mouth with Speed VL or nothing, so path tracking could not
turn the robot round) before the controller drives again; on a replanned path it turns so at
each subgoal too (from the retreat, path tracking's wide turn missed the next subgoal).  Its three
reflexes: exploration's guard (the GUARD_* constants): a front sensor (SL45, SLR0, SR45) at
GUARD_LEVEL or more turns the robot on the spot, away from the side that reads more, until the
three read below GUARD_RELEASE; the controller then drives again.  Without it the robot hit box
corners it was turning away from (issue 16: in the 16 collisions of bench/gap_rows.py's held-out
boxes with the gap rows, collision avoidance led, K at 0.93 or more over the last 2 s in 15 of
them; docs/self-optimisation.md): at VL speed and a steer of 30 to 60 deg the robot pivots about its inner wheel and the
front quarter on the outer side sweeps forward into the corner; a turn on the spot cannot
touch anything (the body is round and turns about its centre).  The guard does not act during
the turn toward a new path, nor does it change how Replan is counted.  The circling replan: in a
pocket too wide for the rules' Replan rows (they need both sides and the front high at once) the
robot circled inside until the time limit (issue 16); when the pose's heading has turned
CIRCLE_TURN one way on one segment (the sum restarts at each subgoal, at a replan and during the
turn toward a path), the task replans as for Replan, marking the place round the robot and round
its foot on the segment (dead_end.circling_mark) and retreating back along the segment.  The stall
replan: at a pocket's mouth both 45-degree sensors see an arm (VL LOW VL LOW VL), no rule of
appendix C covers that, and the robot stood there until the time limit (scenarios/dead_end.toml,
issue 16); when every output has been at its default (no rule fired, so Speed 0: the robot
stands) for STALL_REPLAN periods in a row, not turning toward a path and not guarded, the task
replans as for Replan, with the same mark and retreat.  The test is the one the stall report
below uses, exact in the firmware too (the defaults are raw integers there).  The pose
it uses is the odometry (``localisation = "odometry"``, the default: what the Khepera knows) or
the true pose (``"true"``).

The same program in C for the robot is firmware/navigation.c.j2 (`fuzzyc firmware`): its
odometry(), update(), geometry() and control() are _step_one's encoder lines, _update_one,
_geometry_one and _control_one here, step for step; sim/sil.py runs it in this loop.  Exploration's
is firmware/exploration.c.j2: its control(), follow(), decide(), grasp(), drop(), start_turn(),
enter(), finish() are Exploration._control_one, _follow_one, _decide, _grasp, _drop, _start_turn,
_enter, _finish, and add_sample(), corner(), current(), last_loop() are _Sides._add_one, _corner,
current_one, last_loop; what needs the world (the gripper's catch, the room for a drop, the true
side lengths) is the host's, sim/sil_exploration.py.

A robot that stands still while the controller returns every output's default (K = 1, Speed = 0,
Steer = 0, Replan = 0: no rule fired) is *stalled in an uncovered situation*; after a second the
task records the sensor pattern (the dominant term of each input), and the stall replan above
plans a way out.

Exploration (Fig. 14), repeated: SEARCH with collision avoidance (mode 1) until contour tracking's
InContact (an output of the exploration controller in either mode) goes high with the front free
(SLR0 below ``enter_front``), i.e. an outline is on the robot's right -> FOLLOW it with contour
tracking (mode 0) while InContact is high (with ``lost_time`` of hysteresis; lost -> SEARCH),
measuring each side with the outer (left) wheel's encoder -> DECIDE:
  - a side longer than ``max_side`` (not one of the first ``unsettled_sides``, measured while the
    robot settles onto the outline), or ``give_up`` mm of outline without a corner (a wall): too
    big, TURN away (``reject_turn``) and LEAVE with collision avoidance for ``leave_time``;
  - after ``follow_time``, with a full loop measured after the unsettled sides: if the loop's mean
    side matches (within ``same_size``) an object this robot has put down, it is that one: leave it
    the same way; otherwise GRASP: the gripper takes the object nearest to the robot's right side
    (removed from the world and carried) ->
CARRY with collision avoidance -> on the drop command (``drop_after`` s after the grasp, or at the
times in ``drop_commands``) DROP it in front of the robot -> BACK off -> TURN away (``turn_angle``)
-> LEAVE -> SEARCH again.  After the ``min_grasps``-th drop and its leave the task is done and the
robot stops (``stop_when_done``).

The main program's reflexes (the rule bases are used as the paper prints them; these sit around
them, like the flow chart's own decisions):
  - a front sensor (SL45, SLR0, SR45) above ``guard_level`` (900 counts, about 9.5 mm) stops the
    robot and turns it on the spot toward the side that reads less, until the three read below
    ``guard_release`` (300): appendix C answers such readings with VL speed and a hard steer, and
    appendix B (following into an inner corner, a wall met at a slant) drives on at VL: the front
    of the body can touch;
  - under collision avoidance, when no LCA rule fires (Speed at its default 0) for ``stall_time``
    the robot turns on the spot the same way until a rule fires (the situations appendix C does not
    cover, recorded in the metrics as ``uncovered_stalls``);
  - a drop needs room: the object's bounding circle must keep ``drop_room`` from every other
    object and ``drop_wall_room`` from the walls, so that it never makes a gap too narrow to pass
    or to follow a neighbour's outline through (the left sensors would see it and InContact
    drop); without room ahead the robot turns on the spot to a side with room (45 .. 180 deg), and
    without room anywhere it carries on and tries again next period;
  - after a drop the robot stands still for that period, then backs off (BACK) for ``backoff_time``
    at ``backoff_speed`` (stopping if a rear sensor reads HIGH), turns away and leaves;
  - with ``skip_dropped`` (mm, 0 = off) an outline met within that distance of a drop spot (as the
    odometry knows it) is not followed again.

Side measurement: along the outline the robot's encoder heading stays constant on a side and turns
at each corner.  A corner is complete when the heading has been steady for ``settle`` mm of travel
after turning by more than 30 deg; its midpoint is where the heading crossed half of the turn.
Between two corner midpoints the outer wheel travels the side length L plus its arcs round the two
corners, rho * phi / 2 each, where rho is the outer wheel's distance from the side (the robot's
radius + the wheel's half base + the right sensor's distance, from the inverse response model)
and phi the corner's turn.  So L = travel - rho * (phi1 + phi2) / 2.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import geometry as g
from . import dead_end
from . import robot as kh
from .planner import Planner

# The turn toward a new path after a replan (firmware/navigation.c.j2 has them from deploy.py):
REPLAN_TURN_SPEED = 3.0      # Khepera speed units (8 mm/s each), the wheels opposite
REPLAN_TURN_RELEASE = 15.0   # deg: |a| at most this ends the turn
# The guard (firmware/navigation.c.j2 has them from deploy.py); exploration's defaults, which its
# [task] keys guard_level, guard_release and guard_speed override (navigation has no such keys):
GUARD_LEVEL = 900.0          # counts (about 9.5 mm): a front sensor at this or more starts the turn
GUARD_RELEASE = 300.0        # counts: the three front sensors below this end it
GUARD_SPEED = 3.0            # Khepera speed units, the wheels opposite
# The circling replan (firmware/navigation.c.j2 has it from deploy.py): the odometry heading
# turned through this much, one way, on one segment, raises a replan as the rules' Replan does
CIRCLE_TURN = 540.0          # deg
# The stall replan (firmware/navigation.c.j2 has it from deploy.py): this many control periods in
# a row with every output at its default (no rule fired: the robot stands), not turning, no guard,
# raise a replan as the rules' Replan does
STALL_REPLAN = 20            # control periods (1 s at 50 ms; chosen on the training set, bench/gap_rows.py)


def _clearance(value: float):
    """Minimum body clearance in mm; None when nothing came within the exact range (60 mm)."""
    return round(float(value), 1) if np.isfinite(value) else None


def _term_pattern(rb, values: np.ndarray) -> tuple[str, ...]:
    out = []
    for var, x in zip(rb.inputs, values):
        degrees = [float(t.membership(np.array([x]))[0]) for t in var.terms]
        out.append(var.terms[int(np.argmax(degrees))].name)
    return tuple(out)


class Navigation:
    def __init__(self, scenario, batch, spec: dict):
        self.s = scenario
        self.b = batch
        n = batch.n
        self.goal = np.asarray(spec["goal"], dtype=float)
        self.subgoal_radius = float(spec.get("subgoal_radius", 30.0))
        self.goal_radius = float(spec.get("goal_radius", 20.0))
        self.time_limit = float(spec.get("time_limit", 120.0))
        self.replan_threshold = float(spec.get("replan_threshold", 0.5))
        self.replan_steps = int(spec.get("replan_steps", 5))
        self.mark_radius = float(spec.get("mark_radius", 40.0))
        self.mark_level = float(spec.get("mark_level", 40.0))
        self.mark_depth = float(spec.get("mark_depth", 150.0))
        self.localisation = spec.get("localisation", "odometry")
        margin = float(spec.get("planner_margin", 25.0))
        self.use_planner = bool(spec.get("planner", True))
        start = batch.pose[0, :2].copy()
        self.planners = []
        if self.use_planner:
            base = Planner(scenario.world.width, scenario.world.height, scenario.world.known_obstacles(),
                           kh.RADIUS + margin)
            path = base.plan(start, self.goal)
            if path is None:
                raise ValueError(f"{scenario.name}: the planner finds no path from start to goal")
            self.initial_path = path
            self.planners = [None] * n   # per-robot copies made on the first replan
            self._base = base
        else:
            path = [start] + [np.asarray(p, float) for p in spec.get("subgoals", [])] + [self.goal]
            self.initial_path = path
        self.paths = [list(path) for _ in range(n)]
        self.index = np.zeros(n, dtype=int)          # current segment: paths[i][index] -> [index + 1]
        self.done = np.zeros(n, dtype=bool)
        self.time = np.full(n, np.nan)
        self.replan_count = np.zeros(n, dtype=int)
        self.replan_run = np.zeros(n, dtype=int)
        self.replan_max = np.zeros(n)                # the highest Replan the rules gave
        self.turning = np.zeros(n, dtype=bool)       # turning toward the path after a replan
        self.replanned = np.zeros(n, dtype=bool)     # on a replanned path: turn at each subgoal too
        self.guard = np.zeros(n)                     # the guard's turn: +1 right, -1 left, 0 off
        self.turned = np.zeros(n)                    # rad the heading turned on this segment
        self.heading = self.pose()[:, 2].copy()      # last period's heading, for ``turned``
        self.circled = np.zeros(n, dtype=int)        # the replans the circling raised
        self.stand_run = np.zeros(n, dtype=int)      # periods in a row stood with no rule firing
        self.stood = np.zeros(n, dtype=int)          # the replans the stall raised
        self.stall_time = np.zeros(n)
        self.uncovered: list[set] = [set() for _ in range(n)]
        self.last = {}
        self._refresh()

    def _refresh(self):
        self.A = np.array([p[i] for p, i in zip(self.paths, self.index)])
        self.B = np.array([p[i + 1] for p, i in zip(self.paths, self.index)])
        self.last_segment = np.array([i + 2 == len(p) for p, i in zip(self.paths, self.index)])
        if self.b.one:
            self._A1, self._B1 = self.A[0].tolist(), self.B[0].tolist()

    def pose(self) -> np.ndarray:
        return self.b.odometry if self.localisation == "odometry" else self.b.pose

    def geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """d (mm) and a (deg) for the current segments."""
        p = self.pose()
        if self.b.one:       # one robot: Python floats (numpy's per-call cost dominates)
            return self._geometry_one(p[0].tolist())
        A = self.A
        ux = self.B[:, 0] - A[:, 0]
        uy = self.B[:, 1] - A[:, 1]
        rx = p[:, 0] - A[:, 0]
        ry = p[:, 1] - A[:, 1]
        L2 = np.maximum(ux * ux + uy * uy, 1e-12)
        t = np.clip((rx * ux + ry * uy) / L2, 0.0, 1.0)
        dist = np.hypot(rx - t * ux, ry - t * uy)                  # distance to the segment
        side = ux * ry - uy * rx                                   # > 0: robot left of the segment
        d = -np.sign(side) * dist
        a = np.degrees(g.wrap_angle(np.arctan2(uy, ux) - p[:, 2]))
        return d, a

    def _geometry_one(self, p) -> tuple[np.ndarray, np.ndarray]:
        (ax, ay), (bx, by) = self._A1, self._B1
        ux, uy = bx - ax, by - ay
        rx, ry = p[0] - ax, p[1] - ay
        L2 = max(ux * ux + uy * uy, 1e-12)
        t = min(max((rx * ux + ry * uy) / L2, 0.0), 1.0)
        dist = math.hypot(rx - t * ux, ry - t * uy)
        side = ux * ry - uy * rx
        d = -dist if side > 0 else (dist if side < 0 else 0.0)
        a = math.degrees((math.atan2(uy, ux) - p[2] + math.pi) % (2.0 * math.pi) - math.pi)
        return np.array([d]), np.array([a])

    def inputs(self, logical: np.ndarray) -> dict:
        d, a = self.geometry()
        ins = {"d": d, "a": a}
        for k, name in enumerate(kh.LOGICAL):
            ins[name] = logical[:, k]
        self.last_inputs = ins
        return ins

    def _control_one(self, out: dict) -> tuple[np.ndarray, np.ndarray]:
        dt = self.b.dt
        done = bool(self.done[0])
        left = 0.0 if done else float(out["left"][0])
        right = 0.0 if done else float(out["right"][0])
        replan = float(out["Replan"][0])
        if replan > self.replan_max[0]:
            self.replan_max[0] = replan
        default = (out["K"][0] >= 0.9995 and out["Speed"][0] == 0 and out["Steer"][0] == 0 and replan == 0)
        stall = float(self.stall_time[0]) + dt if default and not done else 0.0
        self.stall_time[0] = stall
        if stall >= 1.0 and stall - dt < 1.0:
            values = [self.last_inputs[n][0] for n in kh.LOGICAL]
            self.uncovered[0].add(_term_pattern(self.s.lca_rulebase, values))
        turning = bool(self.turning[0]) and not done
        if turning:
            a = float(self.last_inputs["a"][0])
            turning = abs(a) > REPLAN_TURN_RELEASE
            self.turning[0] = turning
            if turning:
                left, right = (-REPLAN_TURN_SPEED, REPLAN_TURN_SPEED) if a > 0 else (REPLAN_TURN_SPEED,
                                                                                     -REPLAN_TURN_SPEED)
        guard = 0.0 if done or turning else self._guard_one(float(self.guard[0]))
        self.guard[0] = guard
        if guard != 0.0:
            left, right = GUARD_SPEED * guard, -GUARD_SPEED * guard
        run = int(self.replan_run[0]) + 1 if replan > self.replan_threshold and not done and not turning else 0
        if run >= self.replan_steps:
            self._replan(0)
            run = 0
        self.replan_run[0] = run
        # the stall replan (default excludes a Replan at the threshold: never both in one period)
        stand = int(self.stand_run[0]) + 1 if default and not done and not turning and guard == 0.0 else 0
        if stand >= STALL_REPLAN:
            self._replan(0, stalled=True)
            stand = 0
        self.stand_run[0] = stand
        heading = float(self.pose()[0, 2])
        turn = (heading - float(self.heading[0]) + math.pi) % (2.0 * math.pi) - math.pi
        self.heading[0] = heading
        # (not while turning toward a path, nor in the period of a replan: then turning is set)
        turned = 0.0 if done or self.turning[0] else float(self.turned[0]) + turn
        if abs(turned) >= math.radians(CIRCLE_TURN):
            self._replan(0, circling=True)
            turned = 0.0
        self.turned[0] = turned
        return np.array([left]), np.array([right])

    def _guard_one(self, guard: float) -> float:
        """The guard's turn this period (+1 right, -1 left, 0 off; see the module docstring),
        from last period's and the front sensors."""
        x = [float(self.last_inputs[n][0]) for n in kh.LOGICAL]
        front = max(x[1], x[2], x[3])
        if guard == 0.0 and front >= GUARD_LEVEL:
            return 1.0 if x[0] + x[1] >= x[3] + x[4] else -1.0
        if guard != 0.0 and front < GUARD_RELEASE:
            return 0.0
        return guard

    def control(self, out: dict) -> tuple[np.ndarray, np.ndarray]:
        if self.b.one:
            return self._control_one(out)
        left, right = out["left"].copy(), out["right"].copy()
        left[self.done] = right[self.done] = 0.0
        # stalls in situations no rule covers: every output at its default
        default = (out["K"] >= 0.9995) & (out["Speed"] == 0) & (out["Steer"] == 0) & (out["Replan"] == 0)
        self.stall_time = np.where(default & ~self.done, self.stall_time + self.b.dt, 0.0)
        for i in np.flatnonzero(self.stall_time >= 1.0):
            if self.stall_time[i] - self.b.dt < 1.0:
                values = [self.last_inputs[n][i] for n in kh.LOGICAL]
                self.uncovered[i].add(_term_pattern(self.s.lca_rulebase, values))
        # the turn toward a new path (_control_one, step for step)
        a = self.last_inputs["a"]
        self.turning &= ~self.done & (np.abs(a) > REPLAN_TURN_RELEASE)
        spin = np.where(a > 0, REPLAN_TURN_SPEED, -REPLAN_TURN_SPEED)
        left = np.where(self.turning, -spin, left)
        right = np.where(self.turning, spin, right)
        # the guard (_guard_one, step for step)
        x = np.stack([self.last_inputs[n] for n in kh.LOGICAL], 1)
        front = x[:, 1:4].max(1)
        side = np.where(x[:, 0] + x[:, 1] >= x[:, 3] + x[:, 4], 1.0, -1.0)
        self.guard = np.where((self.guard == 0) & (front >= GUARD_LEVEL), side, self.guard)
        self.guard[(front < GUARD_RELEASE) | self.done | self.turning] = 0.0
        left = np.where(self.guard != 0, GUARD_SPEED * self.guard, left)
        right = np.where(self.guard != 0, -GUARD_SPEED * self.guard, right)
        # replanning
        np.maximum(self.replan_max, out["Replan"], out=self.replan_max)
        high = out["Replan"] > self.replan_threshold
        self.replan_run = np.where(high & ~self.done & ~self.turning, self.replan_run + 1, 0)
        # the stall replan (_control_one, step for step), counted before the replans turn robots
        self.stand_run = np.where(default & ~self.done & ~self.turning & (self.guard == 0), self.stand_run + 1, 0)
        for i in np.flatnonzero(self.replan_run >= self.replan_steps):
            self._replan(i)
            self.replan_run[i] = 0
        for i in np.flatnonzero(self.stand_run >= STALL_REPLAN):
            self._replan(i, stalled=True)
            self.stand_run[i] = 0
        # the circling replan (_control_one, step for step)
        heading = self.pose()[:, 2].copy()
        turn = (heading - self.heading + np.pi) % (2.0 * np.pi) - np.pi
        self.heading = heading
        self.turned = np.where(self.done | self.turning, 0.0, self.turned + turn)
        for i in np.flatnonzero(np.abs(self.turned) >= np.radians(CIRCLE_TURN)):
            self._replan(i, circling=True)
            self.turned[i] = 0.0
        return left, right

    def _replan(self, i: int, pose: np.ndarray | None = None, readings: np.ndarray | None = None,
                circling: bool = False, stalled: bool = False):
        """Plan again from ``pose`` and ``readings`` (default: the task's own); the firmware in the
        loop (sim/sil.py) passes the pose its odometry and the readings it reported with the
        Replan event.  The robot then turns toward the new path (``turning``; the firmware
        starts its turn when the host's path arrives).  A ``circling`` replan (the heading
        turned CIRCLE_TURN on one segment: a pocket too wide for the rules' Replan) marks the
        place the robot circled in (dead_end.circling_mark) and retreats along the segment.  A
        ``stalled`` replan (STALL_REPLAN periods with no rule firing) is the rules' Replan, only
        counted apart: it marks what the sensors see and retreats behind the heading."""
        self.replan_count[i] += 1
        self.circled[i] += circling
        self.stood[i] += stalled
        self.turning[i] = self.replanned[i] = True
        if not self.use_planner:
            return
        if self.planners[i] is None:
            self.planners[i] = Planner(self._base.width, self._base.height, [], self._base.inflation)
            self.planners[i].polygons = list(self._base.polygons)
        # a copy: the path's first point must stay where the robot was (a view of the odometry
        # moved with the robot, and the firmware, given the numbers, did not)
        p = np.array(self.pose()[i] if pose is None else pose, dtype=float)
        r = self.b.readings[i] if readings is None else readings
        planner = self.planners[i]
        if circling:
            u = self.B[i] - self.A[i]
            along = float(np.arctan2(u[1], u[0]))
            planner.add_polygon(dead_end.circling_mark(p, r, self.mark_level, self.A[i], along))
            back = dead_end.retreat(planner, p, along)
        else:
            planner.add_polygon(dead_end.mark(p, r, self.mark_level, self.mark_depth, self.mark_radius))
            back = dead_end.retreat(planner, p)
        path = planner.plan(p[:2] if back is None else back, self.goal)
        if path is not None:
            self.paths[i] = path if back is None else [p[:2]] + path
            self.index[i] = 0
            self._refresh()

    def _update_one(self):
        x, y = self.pose()[0, :2].tolist()
        if self.done[0]:
            return
        for _ in range(4):   # a subgoal reached switches to the next segment
            bx, by = self._B1
            if self.last_segment[0] or math.hypot(x - bx, y - by) >= self.subgoal_radius:
                break
            self.index[0] += 1
            self.turning[0] |= self.replanned[0]
            self.turned[0] = 0.0
            self._refresh()
        if math.hypot(x - self.goal[0], y - self.goal[1]) < self.goal_radius:
            self.time[0] = self.b.t
            self.done[0] = True
            self.b.frozen[0] = True

    def update(self):
        if self.b.one:
            return self._update_one()
        p = self.pose()[:, :2]
        for _ in range(4):   # a subgoal reached switches to the next segment
            near = np.hypot(*(p - self.B).T)
            switch = (near < self.subgoal_radius) & ~self.last_segment & ~self.done
            if not switch.any():
                break
            self.index[switch] += 1
            self.turning |= switch & self.replanned
            self.turned[switch] = 0.0
            self._refresh()
        near = np.hypot(*(p - self.goal).T)
        arrived = (near < self.goal_radius) & ~self.done
        self.time[arrived] = self.b.t
        self.done |= arrived
        self.b.frozen |= arrived

    def finished(self) -> bool:
        return bool(self.done.all()) or self.b.t >= self.time_limit

    def metrics(self, i: int) -> dict:
        b = self.b
        met = bool(self.done[i] and b.collisions[i] == 0)
        truth = body_metrics(b, i, self.goal)
        return {
            "goal_reached": bool(self.done[i]),
            "time": float(self.time[i]) if self.done[i] else None,
            "path_length_mm": truth["path_length_mm"],
            "min_clearance_mm": truth["min_clearance_mm"],
            "collisions": truth["collisions"],
            "replans": int(self.replan_count[i]),
            "circling_replans": int(self.circled[i]),
            "stall_replans": int(self.stood[i]),
            "max_replan": round(float(self.replan_max[i]), 3),
            "final_error_mm": truth["final_error_mm"],
            "odometry_error_mm": truth["odometry_error_mm"],
            "uncovered_stalls": sorted(" ".join(p) for p in self.uncovered[i]),
            "task_met": met,
        }


TRUTH = ("path_length_mm", "min_clearance_mm", "collisions", "final_error_mm", "odometry_error_mm")


def body_metrics(b, i: int, goal) -> dict:
    """The metrics only the simulator knows (the true pose, contacts), robot i of batch b: the
    task's metrics hold them, and ``fuzzyc sim-robot`` reports them, since over a serial line the
    PC knows only what the robot reports."""
    return {
        "path_length_mm": round(float(b.path_length[i]), 1),
        "min_clearance_mm": _clearance(b.min_clearance[i]),
        "collisions": int(b.collisions[i]),
        "final_error_mm": round(float(np.hypot(*(b.pose[i, :2] - goal))), 1),
        "odometry_error_mm": round(float(np.hypot(*(b.pose[i, :2] - b.odometry[i, :2]))), 1),
    }


@functools.lru_cache(maxsize=None)
def _rho_table() -> list[float]:
    """The outer wheel's distance from the side for every right-sensor reading 0 .. 1023, as
    ``_follow`` computes it (one reading at a time, so the very same numbers)."""
    return [float(kh.RADIUS + kh.WHEEL_BASE / 2 + np.minimum(kh.ir_distance(np.array([r])), kh.IR_RANGE)[0])
            for r in range(kh.IR_MAX + 1)]


SEARCH, FOLLOW, LEAVE, CARRY, BACK, TURN = range(6)      # state codes (int8)
STATE_NAMES = ("search", "follow", "leave", "carry", "back off", "turn away")

_STEADY = np.radians(8.0)      # a side's heading varies less than this over `settle` mm
_TURN = np.radians(30.0)       # a corner turns by more than this


class _Sides:
    """Side lengths of the outlines N robots follow, from the outer wheel's encoder and the encoder
    heading.  The history since the last corner (left-wheel travel s, heading h, outer wheel's
    distance rho) is held in preallocated (N, capacity) arrays, appended to for every following
    robot in one vectorised call per period; the corners and sides (rare events) are Python lists
    per robot."""

    def __init__(self, n: int, settle: float, capacity: int = 512):
        self.settle = settle
        self.S = np.zeros((n, capacity))      # left-wheel travel, mm
        self.H = np.zeros((n, capacity))      # encoder heading, rad (unwrapped)
        self.R = np.zeros((n, capacity))      # outer wheel's distance from the side, mm
        self.count = np.zeros(n, dtype=np.int64)
        self.ref = np.full(n, np.nan)         # heading of the current side (nan: none yet)
        self.last_mid = np.full(n, np.nan)    # travel at the last corner's midpoint (nan: none)
        self.long_side = np.zeros(n, dtype=bool)   # some measured side > max_side
        self.has_loop = np.zeros(n, dtype=bool)    # last_loop() is not empty
        self.pending = np.zeros(n, dtype=bool)     # the last side's true length is still unknown
        self.corners: list[list[tuple[float, float]]] = [[] for _ in range(n)]  # (midpoint, turn)
        self.sides: list[list[dict]] = [[] for _ in range(n)]
        self.turned = np.zeros(n)
        self.max_side = np.inf
        self.unsettled = 2

    def reset(self, i: int) -> None:
        self.count[i] = 0
        self.ref[i] = self.last_mid[i] = np.nan
        self.long_side[i] = self.has_loop[i] = self.pending[i] = False
        self.corners[i] = []
        self.sides[i] = []            # new lists: the logs keep the old ones
        self.turned[i] = 0.0

    def add(self, idx: np.ndarray, s: np.ndarray, h: np.ndarray, rho: np.ndarray, t: float,
            one: bool = False) -> None:
        """Append one sample for robots idx and find completed corners (``one``: one robot, the
        scalar path)."""
        if one:
            return self._add_one(int(idx[0]), float(s[0]), float(h[0]), float(rho[0]), t)
        c = self.count[idx]
        if int(c.max()) >= self.S.shape[1]:
            grow = self.S.shape[1]
            self.S, self.H, self.R = (np.concatenate([a, np.zeros_like(a[:, :grow])], 1)
                                      for a in (self.S, self.H, self.R))
        self.S[idx, c] = s
        self.H[idx, c] = h
        self.R[idx, c] = rho
        self.count[idx] = c + 1
        fresh = np.isnan(self.ref[idx])
        if fresh.any():
            self.ref[idx[fresh]] = h[fresh]
            keep = ~fresh
            idx, s, c = idx[keep], s[keep], c[keep]
            if not len(idx):
                return
        # steady for `settle` mm (and the history reaches that far back)?
        W = int(c.max()) + 1
        Sw, Hw = self.S[idx, :W], self.H[idx, :W]
        lo = s - self.settle
        window = (Sw >= lo[:, None]) & (np.arange(W)[None] <= c[:, None])
        hmax = np.where(window, Hw, -np.inf).max(1)
        hmin = np.where(window, Hw, np.inf).min(1)
        ref = self.ref[idx]
        # the median lies in [hmin, hmax]: only where that interval reaches a 30-deg turn is it needed
        maybe = ((Sw[:, 0] <= lo) & (hmax - hmin <= _STEADY)
                 & ~((hmin - ref > -_TURN) & (hmax - ref < _TURN)))
        for k in np.flatnonzero(maybe):
            self._corner(int(idx[k]), float(s[k]), t)

    def _add_one(self, i: int, s: float, h: float, rho: float, t) -> None:
        """``add`` for one robot (basic indexing, few numpy calls)."""
        c = int(self.count[i])
        if c >= self.S.shape[1]:
            return self._grow_and_add(i, s, h, rho, t)
        self.S[i, c], self.H[i, c], self.R[i, c] = s, h, rho
        self.count[i] = c + 1
        ref = self.ref[i]
        if ref != ref:          # nan: the first sample
            self.ref[i] = h
            return
        S = self.S[i, :c + 1]
        lo = s - self.settle
        if S[0] > lo:
            return
        Hw = self.H[i, :c + 1][S >= lo]
        hmax, hmin = Hw.max(), Hw.min()
        if hmax - hmin > _STEADY or (hmin - ref > -_TURN and hmax - ref < _TURN):
            return
        self._corner(i, s, t)

    def _grow_and_add(self, i, s, h, rho, t) -> None:
        grow = self.S.shape[1]
        self.S, self.H, self.R = (np.concatenate([a, np.zeros_like(a[:, :grow])], 1)
                                  for a in (self.S, self.H, self.R))
        self._add_one(i, s, h, rho, t)

    def _corner(self, i: int, s: float, t) -> None:
        n = int(self.count[i])
        S, H = self.S[i, :n], self.H[i, :n]
        window = S >= s - self.settle
        new = float(np.median(H[window]))
        ref = float(self.ref[i])
        phi = new - ref
        if abs(phi) < _TURN:
            return
        half = ref + phi / 2
        cross = np.flatnonzero(np.diff(np.sign(H - half)) != 0)
        mid = float(S[cross[-1] + 1]) if len(cross) else s
        corners = self.corners[i]
        corners.append((mid, phi))
        self.turned[i] += phi
        self.ref[i] = new
        self.last_mid[i] = mid
        if len(corners) >= 2:
            m_prev = corners[-2][0]
            inside = (S >= m_prev) & (S <= mid)
            side_rho = float(np.median(self.R[i, :n][inside])) if inside.any() else 60.0
        # keep only the history since this corner's midpoint: the next side starts there
        keep = int(np.searchsorted(S, mid))
        rest = n - keep
        for a in (self.S, self.H, self.R):
            a[i, :rest] = a[i, keep:n].copy()
        self.count[i] = rest
        if len(corners) >= 2:
            (m0, p0), (m1, p1) = corners[-2], corners[-1]
            r = side_rho
            length = (m1 - m0) - r * (abs(p0) + abs(p1)) / 2
            side = {"measured_mm": round(float(length), 1), "t": t, "rho_mm": round(r, 1), "turn": float(p1)}
            self.sides[i].append(side)
            self.pending[i] = True
            # the first sides are measured while the robot settles onto the outline (the first
            # starts where it turned onto it, maybe mid-edge; a corner is missed now and then, which
            # merges two sides): only the sides after them decide "too big"
            self.long_side[i] |= len(self.sides[i]) > self.unsettled and side["measured_mm"] > self.max_side
            self.has_loop[i] = bool(self.last_loop(i))

    def last_loop(self, i: int) -> list[dict]:
        """The sides of the last complete trip round the outline (the first ones, measured while
        the robot was still settling onto its following distance, are left out)."""
        out, turned = [], 0.0
        for side in reversed(self.sides[i][self.unsettled:]):
            out.append(side)
            turned += abs(side["turn"])
            if turned >= 2 * np.pi - 0.3:
                return out[::-1]
        return []

    def current(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Length of the side in progress so far (for the too-long check), robots idx."""
        mid = self.last_mid[idx]
        first = np.where(self.count[idx] > 0, self.S[idx, 0], s)
        return np.where(np.isnan(mid), s - first, s - mid)

    def current_one(self, i: int, s: float) -> float:
        """``current`` for robot i alone."""
        mid = float(self.last_mid[i])
        if mid != mid:          # nan: no corner yet
            return s - (float(self.S[i, 0]) if self.count[i] > 0 else s)
        return s - mid


class Exploration:
    def __init__(self, scenario, batch, spec: dict):
        self.s = scenario
        self.b = batch
        n = batch.n
        self.max_side = float(spec.get("max_side", 200.0))
        self.follow_time = float(spec.get("follow_time", 25.0))
        self.lost_time = float(spec.get("lost_time", 1.5))
        self.leave_time = float(spec.get("leave_time", 4.0))
        self.time_limit = float(spec.get("time_limit", 180.0))
        self.drop_commands = np.array(sorted(float(t) for t in spec.get("drop_commands", [])))
        self.drop_after = float(spec.get("drop_after", np.inf))      # s after each grasp
        self.min_grasps = int(spec.get("min_grasps", 1))
        self.settle = float(spec.get("settle", 25.0))
        # the main program's reflexes (see the module docstring)
        self.guard_level = float(spec.get("guard_level", GUARD_LEVEL))
        self.guard_release = float(spec.get("guard_release", GUARD_RELEASE))
        self.guard_speed = float(spec.get("guard_speed", GUARD_SPEED))
        self.backoff_time = float(spec.get("backoff_time", 1.0))
        self.backoff_speed = float(spec.get("backoff_speed", 3.0))
        self.drop_room = float(spec.get("drop_room", 140.0))
        self.drop_wall_room = float(spec.get("drop_wall_room", 100.0))
        self._drop_angles = np.radians([0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0])
        self.skip_dropped = float(spec.get("skip_dropped", 0.0))
        self.turn_angle = np.radians(float(spec.get("turn_angle", 150.0)))
        self.reject_turn = np.radians(float(spec.get("reject_turn", 90.0)))
        # mm of outline without a corner after which it counts as too long (a wall, a huge object);
        # corners are missed now and then, so well beyond max_side
        self.give_up = float(spec.get("give_up", 3 * self.max_side + kh.DIAMETER))
        self.enter_front = float(spec.get("enter_front", 110.0))
        self.stop_when_done = bool(spec.get("stop_when_done", True))
        self.state = np.full(n, SEARCH, dtype=np.int8)      # SEARCH .. TURN (STATE_NAMES)
        self._extent = [float(v) for v in scenario.world.extent]
        self.turn_dir = np.zeros(n)
        self.turn_from = np.zeros(n)
        self.turn_goal = np.zeros(n)
        self.turn_then = np.full(n, LEAVE, dtype=np.int8)
        self.done = np.zeros(n, dtype=bool)
        self.time_done = np.full(n, np.nan)
        self.since = np.zeros(n)
        self.lost = np.zeros(n)
        self.sides = _Sides(n, self.settle)
        self.sides.max_side = self.max_side
        self.sides.unsettled = int(spec.get("unsettled_sides", 2))
        self.found: list[set] = [set() for _ in range(n)]
        self.grasps = np.zeros(n, dtype=int)
        self.drops = np.zeros(n, dtype=int)
        self.rejected = np.zeros(n, dtype=int)
        self.guarded = np.zeros(n, dtype=int)           # reflex episodes (turns in place)
        self.stall_steps = max(1, int(round(float(spec.get("stall_time", 0.5)) / batch.dt)))
        self.stall_run = np.zeros(n, dtype=int)          # periods LCA has stood still (no rule fired)
        self.stalls = np.zeros(n, dtype=int)             # stall reflex episodes
        self.uncovered: list[set] = [set() for _ in range(n)]
        self.turning = np.zeros(n)                       # reflex: -1 turn left, +1 right, 0 off
        self.carrying = np.full(n, -1)
        self.dropped: list[list[np.ndarray]] = [[] for _ in range(n)]   # drop spots (odometry)
        self.log: list[list[dict]] = [[] for _ in range(n)]
        self.commands_done = np.zeros(n, dtype=int)
        self.drop_due = np.full(n, np.inf)              # time of the drop command after a grasp
        self.carried_size = np.zeros(n)                 # mean measured side of the carried object
        self.delivered: list[list[float]] = [[] for _ in range(n)]     # ... of the ones put down
        self.same_size = float(spec.get("same_size", 0.07))
        self.mode = np.zeros(n)

    def inputs(self, logical: np.ndarray) -> dict:
        ins = {name: logical[:, k] for k, name in enumerate(kh.LOGICAL)}
        if self.b.one:
            self.mode = np.array([0.0 if self.state[0] == FOLLOW else 1.0])
        else:
            self.mode = (self.state != FOLLOW).astype(float)
        ins["mode"] = self.mode
        self.last_inputs = ins
        self.logical = logical
        return ins

    def _nearest_object(self, i: int, side_angle: float = -np.pi / 2):
        """Index of the movable object nearest to the robot's right side, and its distance."""
        w = self.s.world
        if not w.movable:
            return None, np.inf
        p = self.b.pose[i]
        probe = p[:2] + kh.RADIUS * np.array([np.cos(p[2] + side_angle), np.sin(p[2] + side_angle)])
        px, py = probe.tolist()
        best, dist = None, np.inf
        far, far_j = np.inf, None
        for j, ((tx, ty), on) in enumerate(zip(self.b.T[i].tolist(), self.b.active[i].tolist())):
            if not on:
                continue
            # the callers only ask whether it is within 60 mm: beyond that by the bounding
            # circle, the exact distance is not needed
            bound = math.hypot(px - tx, py - ty) - self._extent[j]
            if bound > 60.0 + 1e-6:
                if bound < far:
                    far, far_j = bound, j
                continue
            d = float(w.object_distance(probe[None], j, self.b.T[i, j])[0])
            if d < dist:
                best, dist = j, d
        return (best, dist) if best is not None else (far_j, far)

    def _near_drop_spot(self, i: int) -> bool:
        if not self.skip_dropped or not self.dropped[i]:
            return False
        p = self.b.odometry[i, :2]
        return min(float(np.hypot(*(p - q))) for q in self.dropped[i]) < self.skip_dropped

    def _heading(self, idx) -> np.ndarray:
        """Encoder heading (rad, unwrapped) of robots idx."""
        enc = self.b.encoders[idx]
        return (enc[..., 1] - enc[..., 0]) / (kh.PULSES_PER_MM * kh.WHEEL_BASE)

    def _start_turn(self, i: int, angle: float, direction: float = 0.0, then: int = LEAVE) -> None:
        """TURN on the spot by ``angle`` (rad), clockwise for ``direction`` +1, counter-clockwise
        for -1, by default toward the side whose sensors read less; then go on in state ``then``:
        LEAVE, away from the object just put down (after BACK) or just rejected, or CARRY, facing
        the room to put the carried object down."""
        x = self.logical[i]
        self.turn_dir[i] = direction or (1.0 if x[0] + x[1] >= x[3] + x[4] else -1.0)
        self.turn_from[i] = self._heading(i)
        self.turn_goal[i] = angle
        self.turn_then[i] = then
        self.state[i] = TURN
        self.since[i] = 0.0

    def _note_stall(self, i: int) -> None:
        """Record the sensor pattern (dominant term of each input) LCA had no rule for."""
        self.uncovered[i].add(_term_pattern(self.s.lca_rulebase, self.logical[i].tolist()))

    def _finish(self, i: int) -> None:
        """After the ``min_grasps``-th drop and the leave that follows it the task is done: with
        ``stop_when_done`` (the default) the robot stops there."""
        if self.stop_when_done and self.drops[i] >= self.min_grasps and not self.done[i]:
            self.done[i] = True
            self.time_done[i] = self.b.t
            self.b.frozen[i] = True

    def _control_one(self, out: dict) -> tuple[np.ndarray, np.ndarray]:
        """``control`` for one robot, step for step, in Python scalars."""
        b = self.b
        dt = b.dt
        left, right = float(out["left"][0]), float(out["right"][0])
        self.since[0] += dt
        contact = float(out["InContact"][0]) > 0.5
        stop = False
        state = self.state
        st = int(state[0])                  # (re-read after every call that may change it)
        if (st == SEARCH and contact and self.logical[0, 2] < self.enter_front
                and not self._near_drop_spot(0)):
            self._enter(0, FOLLOW)
            st = FOLLOW
        if st == FOLLOW:
            self.lost[0] = 0.0 if contact else self.lost[0] + dt
            self._follow_one()
            st = int(state[0])
        if st == LEAVE and self.since[0] >= self.leave_time:
            state[0] = st = SEARCH
            self._finish(0)
        elif st == BACK and self.since[0] >= self.backoff_time:
            self._start_turn(0, self.turn_angle)
            st = TURN
        elif st == TURN and abs(float(self._heading(0)) - self.turn_from[0]) >= self.turn_goal[0]:
            self.since[0] = 0.0
            state[0] = self.turn_then[0]
            st = int(state[0])
        if st == CARRY:
            k = int(self.commands_done[0])
            if b.t >= self.drop_due[0] or k < len(self.drop_commands) and b.t >= self.drop_commands[k]:
                stop = self._drop(0)     # the robot stands still while it puts the object down
                st = int(state[0])
        if len(self.drop_commands) and st != CARRY and self.carrying[0] < 0:
            passed = int(np.searchsorted(self.drop_commands, b.t, side="right"))
            self.commands_done[0] = max(int(self.commands_done[0]), passed)
        if st == BACK:
            speed = 0.0 if b.readings[0, 6:8].max() >= 380 else -self.backoff_speed
            left = right = speed
        elif st == TURN:
            left = self.guard_speed * float(self.turn_dir[0])
            right = -left
        # the reflexes (see _guard)
        guarded = st != BACK and st != TURN
        lca = guarded and st != FOLLOW
        x = self.logical[0].tolist()
        front = max(x[1], x[2], x[3])
        turning = float(self.turning[0])
        stalled = lca and float(out["Speed"][0]) == 0.0
        run = int(self.stall_run[0]) + 1 if stalled and turning == 0 else 0
        if guarded and turning == 0 and (front >= self.guard_level or run >= self.stall_steps):
            turning = 1.0 if x[0] + x[1] >= x[3] + x[4] else -1.0
            if run >= self.stall_steps:
                self.stalls[0] += 1
                self._note_stall(0)
            else:
                self.guarded[0] += 1
            run = 0
        self.stall_run[0] = run
        if not guarded or (front < self.guard_release and not stalled):
            turning = 0.0
        self.turning[0] = turning
        if turning != 0:
            left, right = self.guard_speed * turning, -self.guard_speed * turning
        if stop:
            left = right = 0.0
        return np.array([left]), np.array([right])

    def control(self, out: dict) -> tuple[np.ndarray, np.ndarray]:
        if self.b.one:
            return self._control_one(out)
        b = self.b
        dt = b.dt
        left, right = out["left"].copy(), out["right"].copy()
        self.since += dt
        contact = out["InContact"] > 0.5
        state = self.state
        stop = np.zeros(b.n, dtype=bool)
        # SEARCH -> FOLLOW when an outline is on the right (not one the robot has just put down)
        for i in np.flatnonzero((state == SEARCH) & contact & (self.logical[:, 2] < self.enter_front)):
            if not self._near_drop_spot(i):
                self._enter(i, FOLLOW)
        # FOLLOW: measure the sides, decide (per robot: each has its own outline history)
        following = np.flatnonzero(state == FOLLOW)
        if len(following):
            self.lost[following] = np.where(contact[following], 0.0, self.lost[following] + dt)
            self._follow(following)
        # LEAVE -> SEARCH; BACK -> TURN -> LEAVE
        left_done = np.flatnonzero((state == LEAVE) & (self.since >= self.leave_time))
        state[left_done] = SEARCH
        for i in left_done:
            self._finish(i)
        for i in np.flatnonzero((state == BACK) & (self.since >= self.backoff_time)):
            self._start_turn(i, self.turn_angle)
        turned = (state == TURN) & (np.abs(self._heading(slice(None)) - self.turn_from) >= self.turn_goal)
        self.since[turned] = 0.0
        state[turned] = self.turn_then[turned]
        # CARRY: drop on command (when there is room)
        k = self.commands_done
        due = (state == CARRY) & (k < len(self.drop_commands))
        if due.any():
            due &= b.t >= self.drop_commands[np.minimum(k, len(self.drop_commands) - 1)]
        due |= (state == CARRY) & (b.t >= self.drop_due)
        if due.any():
            for i in np.flatnonzero(due):
                if self._drop(i):
                    stop[i] = True          # the robot stands still while it puts the object down
        # a drop command with nothing to drop is ignored
        idle = (state != CARRY) & (self.carrying < 0)
        if idle.any() and len(self.drop_commands):
            passed = np.searchsorted(self.drop_commands, b.t, side="right")
            self.commands_done = np.where(idle, np.maximum(self.commands_done, passed), self.commands_done)
        # the main program's reflexes on top of the active rule base
        back = state == BACK
        if back.any():
            # after a drop: reverse out of the gripper's reach, unless something is close behind
            rear = b.readings[:, 6:8].max(1) >= 380
            speed = np.where(rear, 0.0, -self.backoff_speed)
            left = np.where(back, speed, left)
            right = np.where(back, speed, right)
        turn = state == TURN
        if turn.any():
            # then turn on the spot, away from it
            left = np.where(turn, self.guard_speed * self.turn_dir, left)
            right = np.where(turn, -self.guard_speed * self.turn_dir, right)
        self._guard(left, right, ~back & ~turn, out["Speed"])
        left[stop] = right[stop] = 0.0
        return left, right

    def _guard(self, left, right, guarded: np.ndarray, speed: np.ndarray) -> None:
        """Under collision avoidance (searching, leaving, carrying), a front sensor reading above
        ``guard_level`` (about 9.5 mm) stops the robot and turns it on the spot toward the freer side
        until the three front sensors read below ``guard_release``: the paper's LCA creeps forward
        at VL speed with a hard steer there, and the Khepera's corner of the body can touch.  A turn
        on the spot cannot collide (the body is round and turns about its centre).  The same turn
        starts when LCA has stood still for ``stall_time`` because no rule fired (Speed at its
        default 0, a sensor situation appendix C does not cover), and goes on until a rule fires."""
        x = self.logical
        front = x[:, 1:4].max(1)
        lca = guarded & (self.state != FOLLOW)
        stalled = lca & (speed == 0.0)
        self.stall_run = np.where(stalled & (self.turning == 0), self.stall_run + 1, 0)
        stall = lca & (self.turning == 0) & (self.stall_run >= self.stall_steps)
        start = guarded & (self.turning == 0) & ((front >= self.guard_level) | stall)
        if start.any():
            # turn away from the side that reads more (+1: turn right, i.e. clockwise)
            lhs = x[:, 0] + x[:, 1]
            rhs = x[:, 3] + x[:, 4]
            self.turning[start] = np.where(lhs >= rhs, 1.0, -1.0)[start]
            self.guarded += start & ~stall
            self.stalls += stall
            for i in np.flatnonzero(stall):
                self._note_stall(i)
            self.stall_run[start] = 0
        self.turning[~guarded | ((front < self.guard_release) & ~stalled)] = 0.0
        on = self.turning != 0
        if on.any():
            left[on] = self.guard_speed * self.turning[on]
            right[on] = -self.guard_speed * self.turning[on]

    def _follow(self, idx: np.ndarray) -> None:
        """The following robots idx: measure the sides (one vectorised call), then decide."""
        b = self.b
        sides = self.sides
        enc = b.encoders[idx]
        sl = enc[:, 0] / kh.PULSES_PER_MM
        heading = (enc[:, 1] - enc[:, 0]) / kh.PULSES_PER_MM / kh.WHEEL_BASE
        rho = kh.RADIUS + kh.WHEEL_BASE / 2 + np.minimum(kh.ir_distance(b.readings[idx, 5]), kh.IR_RANGE)
        sides.add(idx, sl, heading, rho, b.t, b.one)
        for i in idx[sides.pending[idx]]:
            side = sides.sides[i][-1]
            self._identify(i, side)
            sides.pending[i] = side["true_mm"] is None
        # a side still growing far beyond max_side (a wall, a huge object) is too long as well
        too_long = sides.long_side[idx] | (sides.current(idx, sl) > self.give_up)
        lost = ~too_long & (self.lost[idx] > self.lost_time)
        grasp = ~too_long & ~lost & (self.since[idx] >= self.follow_time) & sides.has_loop[idx]
        for k in np.flatnonzero(too_long | lost | grasp):
            self._decide(int(idx[k]), bool(too_long[k]), bool(grasp[k]))

    def _follow_one(self) -> None:
        """``_follow`` for one robot, in Python scalars."""
        b = self.b
        sides = self.sides
        el, er = b.encoders[0].tolist()
        sl = el / kh.PULSES_PER_MM
        heading = (er - el) / kh.PULSES_PER_MM / kh.WHEEL_BASE
        sides._add_one(0, sl, heading, _rho_table()[int(b.readings[0, 5])], b.t)
        if sides.pending[0]:
            side = sides.sides[0][-1]
            self._identify(0, side)
            sides.pending[0] = side["true_mm"] is None
        too_long = bool(sides.long_side[0]) or sides.current_one(0, sl) > self.give_up
        lost = not too_long and self.lost[0] > self.lost_time
        grasp = not too_long and not lost and self.since[0] >= self.follow_time and bool(sides.has_loop[0])
        if too_long or lost or grasp:
            self._decide(0, too_long, grasp)

    def _decide(self, i: int, too_long: bool, grasp: bool) -> None:
        """Robot i stops following: the outline was too long (reject), lost, or followed long
        enough (grasp)."""
        if grasp:
            self._grasp(i)
            return
        event = "reject" if too_long else "lost"
        self.rejected[i] += event == "reject"
        j, dist = self._nearest_object(i)
        what = self.s.world.movable[j].name if j is not None and dist < 60 else None
        self.log[i].append({"t": self.b.t, "event": event, "object": what, "sides": self.sides.sides[i]})
        if event == "reject":
            self._enter(i, LEAVE)
            self._start_turn(i, self.reject_turn)
        else:
            self._enter(i, SEARCH)

    def _identify(self, i, side):
        """Attach the true length of the object edge the robot was beside (for the metrics)."""
        j, dist = self._nearest_object(i)
        side["object"] = None
        side["true_mm"] = None
        if j is None or dist > 60:
            return
        o = self.s.world.movable[j]
        if o.kind != "polygon":
            return
        a, bb = g.polygon_edges(np.asarray(o.points) - o.reference + self.b.T[i, j])
        k = self._edge_along_heading(i, a, bb)
        side["object"] = o.name
        side["true_mm"] = round(float(np.hypot(*(bb[k] - a[k]))), 1)

    def _edge_along_heading(self, i, a, bb):
        """The edge whose direction matches the side just followed (clockwise: object on the right)."""
        sides = self.sides
        # heading of the side just measured = reference before the last corner
        h_prev = float(sides.ref[i]) - sides.corners[i][-1][1]
        # true heading = encoder heading + (true - encoder) offset now
        sl, sr = self.b.encoders[i] / kh.PULSES_PER_MM
        offset = self.b.pose[i, 2] - (sr - sl) / kh.WHEEL_BASE
        h = h_prev + offset
        u = np.array([np.cos(h), np.sin(h)])
        e = bb - a
        e = e / np.hypot(e[:, 0], e[:, 1])[:, None]
        # following clockwise with the object on the right the robot runs against the ccw edge order
        score = -(e @ u)
        p = self.b.pose[i, :2]
        near = g.segment_distance(p[None, None], a[None], bb[None])[0, 0]
        return int(np.argmax(score - 1e-3 * near))

    def _enter(self, i, state):
        if state == FOLLOW:
            self.sides.reset(i)
            j, dist = self._nearest_object(i)
            if j is not None and dist < 60:
                self.found[i].add(self.s.world.movable[j].name)
        self.state[i] = state
        self.since[i] = 0.0
        self.lost[i] = 0.0

    def _grasp(self, i):
        sides = self.sides
        loop = sides.last_loop(i)
        size = float(np.mean([s["measured_mm"] for s in loop]))
        if any(abs(size - m) <= self.same_size * m for m in self.delivered[i]):
            # the size of an object this robot has put down already: leave it where it is
            j, dist = self._nearest_object(i)
            what = self.s.world.movable[j].name if j is not None and dist < 60 else None
            self.log[i].append({"t": self.b.t, "event": "known", "object": what, "sides": sides.sides[i],
                                "loop": loop})
            self._enter(i, LEAVE)
            self._start_turn(i, self.reject_turn)
            return
        j = self._catch(i)
        if j is None:
            self.log[i].append({"t": self.b.t, "event": "grasp_failed", "sides": sides.sides[i]})
            self._enter(i, LEAVE)
            return
        self.carried_size[i] = size
        self.carrying[i] = j
        self.drop_due[i] = self.b.t + self.drop_after
        self.grasps[i] += 1
        self.log[i].append({"t": self.b.t, "event": "grasp", "object": self.s.world.movable[j].name,
                            "sides": sides.sides[i], "loop": sides.last_loop(i)})
        self._enter(i, CARRY)

    def _drop(self, i) -> bool:
        """Put the carried object down in front of the robot, if there is room: its bounding circle
        must keep ``drop_room`` from every other obstacle and wall, so that no gap is made too narrow
        for the robot to pass or to follow an outline through (a pocket no rule base covers, or a
        neighbour its left sensors see while it follows an object).  Then back off for
        ``backoff_time``, turn away and leave.  Without room ahead, if there is room to one side
        (45, 90, 135 or 180 deg) the robot first turns on the spot to face it and puts the object
        down there; without room anywhere it carries on.  True when the object was put down."""
        b = self.b
        j = self.carrying[i]
        o = self.s.world.movable[j]
        room, spots = self.drop_room_at(i)
        if room is None:
            return False
        if room != 0:
            turn = float(self._drop_angles[room])       # > 0: counter-clockwise
            self._start_turn(i, abs(turn), -1.0 if turn > 0 else 1.0, then=CARRY)
            return False
        self._release(i, j, spots[0])
        self.carrying[i] = -1
        self.drop_due[i] = np.inf
        self.drops[i] += 1
        self.commands_done[i] += 1
        # where the robot put it, as the robot knows it (odometry): the object's reference point
        q = b.odometry[i]
        self.dropped[i].append(q[:2] + (kh.RADIUS + o.extent() + 15.0) * np.array([np.cos(q[2]), np.sin(q[2])]))
        self.delivered[i].append(float(self.carried_size[i]))
        self.log[i].append({"t": b.t, "event": "drop", "object": o.name})
        self._enter(i, BACK)
        return True

    # The gripper's two acts on the world.  ``fuzzyc drive`` (khepera/gripper.py) overrides these
    # two only: there they are the gripper turret's serial commands, and ``fuzzyc sim-robot``
    # answers those commands with these very methods on its own world.
    def _catch(self, i):
        """Close the gripper: the object nearest the robot's right side, if within 60 mm and
        graspable, leaves the world and its index is returned; None when nothing was caught."""
        j, dist = self._nearest_object(i)
        if j is None or dist > 60 or not self.s.world.movable[j].graspable:
            return None
        self.b.active[i, j] = False
        return j

    def _release(self, i, j, spot) -> None:
        """Open the gripper: object j is put down at ``spot``."""
        self.b.T[i, j] = spot
        self.b.active[i, j] = True
        self.b.refresh_clearance(i)     # the world changed: the sensors must see the object now

    def drop_room_at(self, i) -> tuple[int | None, np.ndarray]:
        """Where robot i can put its object down (``_drop``'s test): the first of ``_drop_angles``
        with room, or None, and the spots.  The firmware's host (sim/sil_exploration.py) asks the
        same to play the user who commands the drop."""
        b = self.b
        j = self.carrying[i]
        p = b.pose[i]
        extent = float(self.s.world.extent[j])
        reach = kh.RADIUS + extent + 15.0
        ang = p[2] + self._drop_angles
        spots = p[:2] + reach * np.stack([np.cos(ang), np.sin(ang)], -1)
        w = self.s.world
        wall = np.minimum(np.minimum(spots[:, 0], w.width - spots[:, 0]), np.minimum(spots[:, 1], w.height - spots[:, 1]))
        room = np.flatnonzero(wall >= extent + self.drop_wall_room)       # the cheap test first
        if not len(room):
            return None, spots
        clear = w.clearance(spots[room][None], b.T[i:i + 1], b.active[i:i + 1], walls=False)[0]
        room = room[clear >= extent + self.drop_room]
        return (int(room[0]) if len(room) else None), spots

    def update(self):
        pass

    def finished(self) -> bool:
        return bool(self.done.all()) or self.b.t >= self.time_limit

    def metrics(self, i: int) -> dict:
        b = self.b
        # the sides the decisions rest on: each grasped object's last loop, and the side that was
        # too long for each rejected one
        measured = []
        for e in self.log[i]:
            if e["event"] == "grasp":
                measured += [{**s, "decision": "grasp"} for s in e["loop"]]
            elif (e["event"] == "reject" and e["sides"] and e["sides"][-1]["measured_mm"] > self.max_side
                  and e["sides"][-1].get("object")):      # (a wall is no object: not listed)
                measured.append({**e["sides"][-1], "decision": "reject"})
        errors = [abs(s["measured_mm"] - s["true_mm"]) / s["true_mm"] for s in measured if s.get("true_mm")]
        return {
            "objects_found": sorted(self.found[i]),
            "time": float(self.time_done[i]) if self.done[i] else None,
            "grasps": int(self.grasps[i]),
            "drops": int(self.drops[i]),
            "rejected_outlines": int(self.rejected[i]),
            "guard_turns": int(self.guarded[i]),
            "stall_turns": int(self.stalls[i]),
            "uncovered_stalls": sorted(" ".join(p) for p in self.uncovered[i]),
            "sides": [{k: s.get(k) for k in ("object", "measured_mm", "true_mm", "decision")} for s in measured],
            "max_side_error": round(max(errors), 4) if errors else None,
            "collisions": int(b.collisions[i]),
            "min_clearance_mm": _clearance(b.min_clearance[i]),
            "path_length_mm": round(float(b.path_length[i]), 1),
            "events": [{k: v for k, v in e.items() if k not in ("sides", "loop")} for e in self.log[i]],
            "task_met": bool(self.grasps[i] >= self.min_grasps and self.drops[i] >= self.min_grasps
                             and b.collisions[i] == 0 and errors and max(errors) <= 0.10
                             and all(s.get("true_mm") for s in measured)),
        }
