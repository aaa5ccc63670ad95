"""What a scenario file may hold, and the diagnostics of one that does not.

Scenario files get the discipline of rule files: a TOML syntax error is
``path:line:col: error:``; a missing or ill-typed key names its table and key
(``[arena] is missing (it needs size = [W, H])``) at the line it is on, or the
line of its table; an unknown key is a warning with a did-you-mean (a typo
would otherwise silently keep the default).  The simulator then reads a spec
it can trust, with the defaults it documents; the keys here are the ones
scenario.py, world.py, engine.py and tasks.py read, and a test holds them
together with the shipped scenarios.
"""

from __future__ import annotations

import re
import tomllib

from ..diagnostics import CompileError, Diagnostics, Span, did_you_mean


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _pair(v) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(_number(c) for c in v)


# key type: (test, what it must be)
TEXT = (lambda v: isinstance(v, str), "a string")
FLAG = (lambda v: isinstance(v, bool), "true or false")
NUMBER = (_number, "a number")
POSITIVE = (lambda v: _number(v) and v > 0, "a number above 0")
NONNEGATIVE = (lambda v: _number(v) and v >= 0, "a number, 0 or more")
WHOLE = (lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1, "a whole number, 1 or more")
POINT = (_pair, "[x, y]")
SIZE = (lambda v: _pair(v) and min(v) > 0, "[W, H], both above 0")
POINTS = (lambda v: isinstance(v, list) and len(v) > 0 and all(_pair(p) for p in v), "a list of [x, y] points")
NUMBERS = (lambda v: isinstance(v, list) and all(_number(c) for c in v), "a list of numbers")
TABLE = (lambda v: isinstance(v, dict), "a table")


def _one_of(*names):
    return (lambda v: v in names), " or ".join(f'"{n}"' for n in names)


TOP = {"name": TEXT, "description": TEXT, "figure": TEXT, "controller": TABLE, "sim": TABLE, "arena": TABLE,
       "robot": TABLE, "noise": TABLE, "task": TABLE,
       "obstacle": ((lambda v: isinstance(v, list) and all(isinstance(o, dict) for o in v)), "[[obstacle]] tables")}
TABLES = {
    "controller": {"file": TEXT, "name": TEXT},
    "sim": {"control_period": POSITIVE, "substeps": WHOLE},
    "arena": {"size": SIZE},
    "robot": {"start": POINT, "heading": NUMBER, "cone_half_angle": POSITIVE, "cone_rays": WHOLE},
    "noise": {"ir_sigma": NONNEGATIVE, "slip_sigma": NONNEGATIVE, "slip_bias": NUMBER},
}
REQUIRED = {"arena": {"size": "size = [W, H]"}, "task": {"kind": 'kind = "navigation" or "exploration"'}}
TASK = {"kind": _one_of("navigation", "exploration"), "expect": TEXT, "time_limit": POSITIVE}
NAVIGATION = {"goal": POINT, "subgoals": POINTS, "subgoal_radius": POSITIVE, "goal_radius": POSITIVE,
              "replan_threshold": NONNEGATIVE, "replan_steps": WHOLE, "mark_radius": NONNEGATIVE,
              "mark_level": NONNEGATIVE, "mark_depth": NONNEGATIVE, "localisation": TEXT, "planner": FLAG, "planner_margin": NONNEGATIVE}
EXPLORATION = {
    **{key: NONNEGATIVE for key in (
        "max_side", "follow_time", "lost_time", "leave_time", "drop_after", "settle", "guard_level",
        "guard_release", "guard_speed", "backoff_time", "backoff_speed", "drop_room", "drop_wall_room",
        "skip_dropped", "give_up", "enter_front", "stall_time", "same_size")},
    "turn_angle": NUMBER, "reject_turn": NUMBER, "drop_commands": NUMBERS, "min_grasps": WHOLE,
    "unsettled_sides": WHOLE, "stop_when_done": FLAG,
}
OBSTACLE = {"name": TEXT, "kind": _one_of("box", "polygon", "regular", "circle"), "known": FLAG,
            "graspable": FLAG, "center": POINT, "size": SIZE, "angle": NUMBER, "points": POINTS,
            "sides": (lambda v: WHOLE[0](v) and v >= 3, "a whole number, 3 or more"), "side": POSITIVE,
            "radius": POSITIVE, "motion": TABLE}
OBSTACLE_NEEDS = {"box": ("center", "size"), "polygon": ("points",), "regular": ("center", "sides", "side"),
                  "circle": ("center", "radius")}
MOTION = {"waypoints": POINTS, "speed": POSITIVE, "mode": _one_of("once", "loop", "pingpong"),
          "delay": NONNEGATIVE, "yield": FLAG, "yield_margin": NONNEGATIVE}


def read_scenario(text: str, path: str) -> tuple[dict, list]:
    """The spec of a scenario file's text and its warnings; a `CompileError` if it has errors."""
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        found = Diagnostics()
        found.error(f"TOML: {_reason(error)}", _syntax_span(error, text, path))
        raise CompileError(found.items, {path: text}) from None
    checker = _Checker(text, path)
    checker.scenario(spec)
    checker.found.raise_if_errors({path: text})
    return spec, checker.found.warnings


def _reason(error: tomllib.TOMLDecodeError) -> str:
    return re.sub(r" \(at (line \d+, column \d+|end of document)\)$", "", str(error))


def _syntax_span(error: tomllib.TOMLDecodeError, text: str, path: str) -> Span:
    match = re.search(r"\(at line (\d+), column (\d+)\)", str(error))
    if match:
        return Span(path, int(match[1]), int(match[2]))
    lines = text.split("\n")
    return Span(path, len(lines), len(lines[-1]) + 1)  # at end of document


class _Checker:
    def __init__(self, text: str, path: str):
        self.found = Diagnostics()
        self.path = path
        self.places = _places(text)

    def span(self, table: str, index: int, key: str | None = None) -> Span:
        line, column, length = self.places.get((table, index, key)) or self.places.get((table, index, None)) \
            or (0, 0, 1)
        return Span(self.path, line, column, length)

    def keys(self, table: dict, allowed: dict, name: str, index: int = 0, label: str | None = None) -> None:
        label = label or (f"[{name}]" if name else "the top level")
        for key, value in table.items():
            if key not in allowed:
                self.found.warning(f"{label} has no key '{key}' (ignored)", self.span(name, index, key),
                                   did_you_mean(key, allowed))
                continue
            test, what = allowed[key]
            if not test(value):
                self.found.error(f"{label} {key} = {_toml(value)} must be {what}", self.span(name, index, key))

    def needs(self, table: dict, keys: dict, name: str, index: int = 0, label: str | None = None) -> None:
        for key, example in keys.items():
            if key not in table:
                self.found.error(f"{label or f'[{name}]'} has no {key} (it needs {example})", self.span(name, index))

    def scenario(self, spec: dict) -> None:
        self.keys(spec, TOP, "")
        for table, example in REQUIRED.items():
            if table not in spec:
                self.found.error(f"[{table}] is missing (it needs {', '.join(example.values())})",
                                 Span(self.path, 0, 0))
        for table, keys in TABLES.items():
            if isinstance(spec.get(table), dict):
                self.keys(spec[table], keys, table)
                self.needs(spec[table], REQUIRED.get(table, {}), table)
        if isinstance(spec.get("task"), dict):
            self.task(spec["task"])
        if TOP["obstacle"][0](spec.get("obstacle", [])):
            for index, obstacle in enumerate(spec.get("obstacle", [])):
                self.obstacle(obstacle, index)

    def task(self, task: dict) -> None:
        self.needs(task, REQUIRED["task"], "task")
        kind = task.get("kind")
        settings = {"navigation": NAVIGATION, "exploration": EXPLORATION}.get(kind, {})
        self.keys(task, {**TASK, **settings} if settings else {**TASK, **NAVIGATION, **EXPLORATION}, "task")
        if kind == "navigation":
            self.needs(task, {"goal": "goal = [x, y]"}, "task")

    def obstacle(self, obstacle: dict, index: int) -> None:
        label = f"[[obstacle]] {index + 1}" + (f" ('{obstacle['name']}')" if isinstance(obstacle.get("name"), str)
                                               else "")
        self.keys(obstacle, OBSTACLE, "obstacle", index, label)
        kind = obstacle.get("kind", "box")
        if kind in OBSTACLE_NEEDS:
            self.needs(obstacle, {k: f"{k} = ..." for k in OBSTACLE_NEEDS[kind]}, "obstacle", index,
                       f"{label} of kind \"{kind}\"")
        if isinstance(obstacle.get("motion"), dict):
            motion_label = f"{label}: [obstacle.motion]"
            self.keys(obstacle["motion"], MOTION, "obstacle.motion", index, motion_label)
            self.needs(obstacle["motion"], {"waypoints": "waypoints = [[x, y], ...]", "speed": "speed = mm/s"},
                       "obstacle.motion", index, motion_label)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-]+)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")


def _places(text: str) -> dict:
    """(table, index of an [[array]] table, key or None) -> (line, column, length), for the
    messages' positions (tomllib gives none): a plain line scan, enough for scenario files."""
    places: dict = {}
    table, counts = "", {}
    for number, line in enumerate(text.split("\n"), start=1):
        header = _HEADER.match(line)
        if header:
            table = header[2]
            if header[1] == "[[":
                counts[table] = counts.get(table, -1) + 1
            top = table.split(".")[0]
            places.setdefault((table, counts.get(top, 0), None), (number, header.start(2) + 1, len(table)))
            continue
        key = _KEY.match(line)
        if key:
            top = table.split(".")[0]
            places.setdefault((table, counts.get(top, 0), key[1]), (number, key.start(1) + 1, len(key[1])))
    return places
