"""Held-out geometries for tuning and testing navigation, drawn from a seed (issue 16).

Two obstacle kinds (`KINDS`), each an unknown obstacle on the straight path from (100, 300) to (900, 300) in a
1000 x 600 mm arena, with the noise of the shipped scenarios:
  - box: a rectangle 60 .. 160 mm wide (across the path) and 40 .. 100 mm deep, its flat face
    ahead (half of them) or turned 15 .. 45 deg either way, its centre 0 .. 60 mm to either side
    of the path, 350 .. 550 mm along it;
  - pocket: a U of 20 mm walls, 60 .. 200 mm wide inside and 80 .. 200 mm deep, open toward the
    robot and straddling the path (Replan must rise, the planner then plans round it).
and one kind of free-space task, ``path`` (part 3, the path tracker): a polyline of 3 .. 5
segments, 200 .. 420 mm each, turning 0 .. 150 deg (either way) at each subgoal, inside a
1400 x 1000 mm arena and 150 mm from its walls (a draw that leaves it is drawn again), the
subgoals given as in scenarios/path_tracking.toml (no planner, no obstacles).
The scenarios are TOML text like the files in scenarios/, so the simulator, `fuzzyc tune` and
the benches read them the same way; the same seed gives the same list.  They name the paper's
controller, rules/navigation.fuzzy; `with_controller` points one at another controller of rules/
(the gap rows of issue 16, rules/navigation_gaps.fuzzy) with extra [task] keys, the geometry
unchanged.
"""

from __future__ import annotations

import numpy as np

from ..format import number

KINDS = ("box", "pocket")  # the obstacle kinds (part 2)
PATH = "path"  # the path-tracking kind (part 3)

_HEAD = """name = "{name}"
description = "{description}"
[controller]
file = "../rules/navigation.fuzzy"
name = "navigation"
[arena]
size = [1000, 600]
[robot]
start = [100, 300]
heading = 0
[noise]
ir_sigma = 6
slip_sigma = 0.05
slip_bias = 0.001
[task]
kind = "navigation"
goal = [900, 300]
subgoal_radius = 40
goal_radius = 25
replan_threshold = 0.5
replan_steps = 5
time_limit = {time_limit}
"""

_CONTROLLER = 'file = "../rules/navigation.fuzzy"\nname = "navigation"\n'


def with_controller(text: str, name: str, task: dict[str, float] | None = None) -> str:
    """A generated scenario's text with controller ``name`` of rules/``name``.fuzzy and the
    ``task`` keys added to its [task] table (numbers only)."""
    if _CONTROLLER not in text:
        raise ValueError("not a scenario of fuzzyc.sim.generate")
    text = text.replace(_CONTROLLER, f'file = "../rules/{name}.fuzzy"\nname = "{name}"\n', 1)
    extra = "".join(f"{key} = {number(value)}\n" for key, value in (task or {}).items())
    return text.replace("[task]\n", "[task]\n" + extra, 1)


_BOX = """[[obstacle]]
name = "{name}"
kind = "box"
center = [{x}, {y}]
size = [{w}, {h}]
angle = {angle}
known = false
"""


def _n(x: float) -> str:
    return number(round(float(x), 1))


def box(rng: np.random.Generator, name: str, time_limit: float) -> str:
    width, depth = rng.uniform(60, 160), rng.uniform(40, 100)
    angle = 0.0 if rng.random() < 0.5 else rng.choice([-1, 1]) * rng.uniform(15, 45)
    offset = rng.choice([-1, 1]) * rng.uniform(0, 60)
    x = rng.uniform(350, 550)
    description = (f"box {width:.0f} x {depth:.0f} mm, face at {angle:.0f} deg, {offset:.0f} mm off the path")
    return (_HEAD.format(name=name, description=description, time_limit=_n(time_limit))
            + _BOX.format(name="unknown box", x=_n(x), y=_n(300 + offset), w=_n(depth), h=_n(width),
                          angle=_n(angle)))


def pocket(rng: np.random.Generator, name: str, time_limit: float) -> str:
    width, depth = rng.uniform(60, 200), rng.uniform(80, 200)
    mouth = rng.uniform(380, 480)
    wall = 20.0
    arm_y = width / 2 + wall / 2
    description = f"pocket {width:.0f} mm wide, {depth:.0f} mm deep"
    walls = [("back", mouth + depth + wall / 2, 300, wall, width + 2 * wall),
             ("upper arm", mouth + depth / 2, 300 + arm_y, depth, wall),
             ("lower arm", mouth + depth / 2, 300 - arm_y, depth, wall)]
    return (_HEAD.format(name=name, description=description, time_limit=_n(time_limit))
            + "".join(_BOX.format(name=n, x=_n(x), y=_n(y), w=_n(w), h=_n(h), angle=0)
                      for n, x, y, w, h in walls))


_PATH = """name = "{name}"
description = "{description}"
[controller]
file = "../rules/navigation.fuzzy"
name = "navigation"
[arena]
size = [1400, 1000]
[robot]
start = [{x}, {y}]
heading = {heading}
[noise]
ir_sigma = 6
slip_sigma = 0.05
slip_bias = 0.001
[task]
kind = "navigation"
planner = false
subgoals = [{subgoals}]
goal = [{gx}, {gy}]
subgoal_radius = 40
goal_radius = 25
time_limit = {time_limit}
"""

TURN_MIN, TURN_MAX = 0.0, 150.0  # deg, the turn at each subgoal
_MARGIN = 150.0  # mm from the walls of the 1400 x 1000 arena


def path(rng: np.random.Generator, name: str, time_limit: float) -> str:
    while True:  # a polyline that leaves the arena's inner rectangle is drawn again
        points = [rng.uniform([_MARGIN, _MARGIN], [1400 - _MARGIN, 1000 - _MARGIN])]
        direction = rng.uniform(-np.pi, np.pi)
        turns = []
        for k in range(int(rng.integers(3, 6))):
            if k:
                turn = rng.choice([-1, 1]) * rng.uniform(TURN_MIN, TURN_MAX)
                turns.append(turn)
                direction += np.radians(turn)
            points.append(points[-1] + rng.uniform(200, 420) * np.array([np.cos(direction), np.sin(direction)]))
        inside = all(_MARGIN <= x <= 1400 - _MARGIN and _MARGIN <= y <= 1000 - _MARGIN for x, y in points)
        if inside:
            break
    # the robot starts on the path, heading along its first segment
    first = points[1] - points[0]
    description = f"{len(points) - 1} segments, turns {', '.join(f'{t:.0f}' for t in turns)} deg"
    return _PATH.format(name=name, description=description, x=_n(points[0][0]), y=_n(points[0][1]),
                        heading=_n(np.degrees(np.arctan2(first[1], first[0]))),
                        subgoals=", ".join(f"[{_n(x)}, {_n(y)}]" for x, y in points[1:-1]),
                        gx=_n(points[-1][0]), gy=_n(points[-1][1]), time_limit=_n(time_limit))


def scenarios(kind: str, count: int, seed: int, time_limit: float = 60.0) -> list[tuple[str, str]]:
    """``count`` (name, TOML text) of one kind, from ``seed``."""
    make = {"box": box, "pocket": pocket, PATH: path}[kind]
    rng = np.random.default_rng([seed, (*KINDS, PATH).index(kind)])
    return [(f"{kind}_{seed}_{k}", make(rng, f"{kind}_{seed}_{k}", time_limit)) for k in range(count)]
