"""What a replan makes known: the dead end as the robot's own sensors saw it (issue 16).

When Replan stays high, the host plans again from the pose the robot reports.  The planner knows
only the known obstacles, so it must be told where the dead end is, from what the robot itself
has: its pose (odometry) and the eight IR readings of that period (the firmware reports both
with its Replan event, firmware/navigation.c.j2).  Each sensor that reads at least ``level``
counts sees an obstacle point at the distance the inverse response model gives
(robot.ir_distance), along the sensor's axis from its place on the body.  A dead end continues
behind what is seen (the robot cannot see into it), so the mark is the convex hull of the seen
points and the same points ``depth`` mm further along the heading, each widened by SEEN_EXTENT
(a seen point is on the face of something: an arm's end is a wall's thickness wide), and of the ``radius`` circle
ahead that the main program always marked (tasks.Navigation._replan): the planner then plans
round the whole pocket, not through an arm whose end the 45-degree sensors see.  The mark is
the rectangle along the heading that holds all that (_box).

The robot stands within the planner's inflation of what it sees, so the new path starts with a
retreat: the nearest point straight behind the robot, on the way it came, outside every inflated
obstacle, and RETREAT_BEYOND further still.

A circling replan (tasks.CIRCLE_TURN: a pocket too wide for the rules' Replan) has a heading that
says nothing of the pocket, so its mark (circling_mark) is built along the current segment, and
its retreat goes back along the segment.
"""

from __future__ import annotations

import numpy as np

from . import robot as kh

SEEN_EXTENT = 25.0  # mm: a seen point stands for an obstacle about this far round it (a wall's end)
RETREAT_STEP, RETREAT_MAX = 10.0, 200.0  # mm: the retreat is searched behind the robot in these steps
RETREAT_BEYOND = 40.0  # mm further back than the first free point, so that the robot gets clear
CIRCLE_RADIUS = 120.0  # mm round the robot that a circling replan marks (the place it circled in)


def seen_points(pose, readings, level: float) -> np.ndarray:
    """(K, 2) obstacle points (mm, world frame) the sensors reading at least ``level`` see."""
    x, y, th = (float(v) for v in pose[:3])
    r = np.asarray(readings, dtype=float)
    seen = np.flatnonzero(r >= level)
    mount = th + kh.SENSOR_ANGLES[seen]
    reach = kh.RADIUS + np.minimum(kh.ir_distance(r[seen]), kh.IR_RANGE)
    return np.stack([x + reach * np.cos(mount), y + reach * np.sin(mount)], -1)


def mark(pose, readings, level: float, depth: float, radius: float) -> np.ndarray:
    """The corners of the dead end to mark (see the module's docstring)."""
    x, y, th = (float(v) for v in pose[:3])
    u = np.array([np.cos(th), np.sin(th)])
    front = min(float(kh.ir_distance(max(readings[2], readings[3]))), kh.IR_RANGE)
    ahead = np.array([x, y]) + (kh.RADIUS + front + radius) * u
    ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    circle = ahead + radius * np.stack([np.cos(ring), np.sin(ring)], -1)
    points = seen_points(pose, readings, level)
    points = np.concatenate([points, points + depth * u])
    around = (points[:, None, :] + SEEN_EXTENT * np.stack([np.cos(ring), np.sin(ring)], -1)[None]).reshape(-1, 2)
    return _box(np.concatenate([circle, around]), u)


def circling_mark(pose, readings, level: float, start, along: float) -> np.ndarray:
    """The corners of the place a circling robot is in (the heading turned a turn and a half on
    one segment, tasks.CIRCLE_TURN: a pocket wider than the rules' Replan rows see as one): the
    rectangle along the segment's direction ``along`` (rad, from ``start``) that holds the
    CIRCLE_RADIUS discs round the robot and round its foot on the segment's line, and what the
    sensors reading at least ``level`` see, each widened by SEEN_EXTENT.  The robot's heading
    says nothing of the pocket here (it circles), the segment does: the pocket lies across the
    path the robot was following, and the robot circles to one side of it."""
    p = np.array([float(pose[0]), float(pose[1])])
    u = np.array([np.cos(along), np.sin(along)])
    foot = np.asarray(start, dtype=float) + ((p - start) @ u) * u
    ring = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    disc = CIRCLE_RADIUS * np.stack([np.cos(ring), np.sin(ring)], -1)
    circle = np.concatenate([p + disc, foot + disc])
    points = seen_points(pose, readings, level)
    around = (points[:, None, :] + SEEN_EXTENT * np.stack([np.cos(ring), np.sin(ring)], -1)[None]).reshape(-1, 2)
    return _box(np.concatenate([circle, around]), u)


def _box(points: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The four corners of the rectangle along the heading u that holds the points: the planner
    inflates every vertex, and a replan at the same place again and again (Replan kept high)
    must not grow its graph by a hull of dozens of points each time."""
    v = np.array([-u[1], u[0]])
    along, across = points @ u, points @ v
    a0, a1, c0, c1 = along.min(), along.max(), across.min(), across.max()
    return np.array([a * u + c * v for a, c in ((a0, c0), (a1, c0), (a1, c1), (a0, c1))])


def retreat(planner, pose, along: float | None = None) -> np.ndarray | None:
    """The nearest point straight behind the robot (or back along the direction ``along``, rad:
    a circling replan's segment) outside every obstacle the planner knows, or None when there
    is none within RETREAT_MAX (twice that along a segment: the circling mark is wider), or
    the robot stands clear already."""
    x, y, th = (float(v) for v in pose[:3])
    if not planner.blocked_by(np.array([x, y])):
        return None
    back = -np.array([np.cos(th), np.sin(th)]) if along is None else -np.array([np.cos(along), np.sin(along)])
    reach = RETREAT_MAX if along is None else 2 * RETREAT_MAX
    for s in np.arange(RETREAT_STEP, reach + 1e-9, RETREAT_STEP):
        p = np.array([x, y]) + s * back
        if planner.inside_arena(p) and not planner.blocked_by(p):
            further = p + RETREAT_BEYOND * back
            free = planner.inside_arena(further) and not planner.blocked_by(further)
            return further if free else p
    return None
