"""The exploration program (firmware/exploration.c.j2) in the simulator's loop.

The robot program decides everything the Python task decides (tasks.Exploration._control_one:
states, side measurement, reflexes, grasp or not); the host plays the world and the user:

    Python task (tasks.Exploration)        here (the firmware's lines -> what the host does)
    settings from the scenario              "X ..." in the program's units (periods, pulses, 2h)
    _grasp: the gripper takes the object    "G" -> the nearest object within 60 mm, if graspable,
                                            leaves the world: "g 1" (else "g 0": grasp_failed)
    _drop: room for it? (drop_room_at)      each period the drop is due: "D turn reach"
    _drop: the object put down              "R" -> it is put at the spot the host found
    _enter(FOLLOW), _identify, _decide      "E 6", "E 7 length turn heading", "E 8/9/10": the logs
                                            and metrics (found, true side lengths) need the world
    _guard, _note_stall, _finish            "E 11", "E 3", "E 12"

The metrics are then tasks.Exploration.metrics of a task object the host keeps up to date from
those lines, so the two runs print the same keys.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import deploy, deploy_build
from . import robot as kh
from .sil import Link, FirmwareFault, SilRun, TURN, _angle, _ints, _sixteenths
from .tasks import FOLLOW, Exploration

H_PER_RAD = deploy.H_PER_RAD
EVENT_STALL, EVENT_FOLLOW, EVENT_SIDE, EVENT_REJECT, EVENT_LOST, EVENT_KNOWN = 3, 6, 7, 8, 9, 10
EVENT_GUARD, EVENT_DONE, EVENT_OVERFLOW = 11, 12, 13


def periods(limit: float, dt: float, strict: bool) -> int:
    """The period count at which the task's float clock (0.0 plus dt each period) first reaches
    ``limit`` (>=, or > when strict): the very comparison tasks.py makes."""
    if not math.isfinite(limit):
        return 1 << 30
    t, k = 0.0, 0
    while not (t > limit if strict else t >= limit):
        t += dt
        k += 1
    return k


def settings(task: Exploration, dt: float) -> list[int]:
    """The BOARD_CMD_EXPLORE values (exploration.c.j2's enum setting, in order)."""
    angle = lambda a: math.ceil(a * H_PER_RAD)         # |dh| / 636 >= a
    return [
        math.floor(task.max_side * 10),                 # measured (0.1 mm) > max_side
        math.floor(task.give_up * kh.PULSES_PER_MM),    # pulses > give_up
        periods(task.follow_time, dt, False), periods(task.lost_time, dt, True),
        periods(task.leave_time, dt, False), periods(task.backoff_time, dt, False),
        task.stall_steps, task.sides.unsettled, task.min_grasps,
        math.ceil(task.enter_front), math.ceil(task.guard_level), math.ceil(task.guard_release),
        round(task.guard_speed * 100), round(task.backoff_speed * 100),
        angle(task.turn_angle), angle(task.reject_turn), round(task.same_size * 1000),
        round(task.skip_dropped), round(task.settle * kh.PULSES_PER_MM), int(task.stop_when_done),
    ]


def default_settings(dt: float = 0.05) -> list[int]:
    """``settings`` of tasks.py's defaults (an exploration task of an empty scenario): what the
    instruction count of ``fuzzyc firmware --build`` runs the program with."""
    from types import SimpleNamespace

    task = Exploration(SimpleNamespace(world=SimpleNamespace(extent=[])), SimpleNamespace(n=1, dt=dt), {})
    return settings(task, dt)


class ExplorationRun(SilRun):
    """One robot through an exploration scenario with the firmware as its program."""

    PROGRAM = "exploration"

    def __init__(self, scenario, target: str, seed=None, timeout: float = 5.0, binary: Path | None = None,
                 counting: deploy_build.Counting | None = None, module=None):
        super().__init__(scenario, target, Exploration, seed, timeout, binary, counting, module)
        self.overflows = 0
        self.following = False
        self.spot = None

    def start_lines(self) -> list[str]:
        """The start pose and the exploration settings (also what `fuzzyc tether` sends the robot)."""
        x, y, th = self.batch.pose[0]
        return [f"P {_sixteenths(x)} {_sixteenths(y)} {_angle(th)}",
                "X " + " ".join(str(v) for v in settings(self.task, self.batch.dt))]

    def _drop_line(self) -> list[str]:
        """The user's drop command when it is due (tasks.py _control_one's CARRY test)."""
        task, b = self.task, self.batch
        if task.carrying[0] < 0:
            return []
        k = int(task.commands_done[0])
        due = b.t >= task.drop_due[0] or (k < len(task.drop_commands) and b.t >= task.drop_commands[k])
        if not due:
            return []
        room, spots = task.drop_room_at(0)
        if room is None:
            self.spot = None
            return []
        self.spot = spots[0]
        turn = float(task._drop_angles[room])
        reach = kh.RADIUS + float(self.scenario.world.extent[task.carrying[0]]) + 15.0
        signed = 0 if room == 0 else (1 if turn > 0 else -1) * math.ceil(abs(turn) * H_PER_RAD)
        return [f"D {signed} {_sixteenths(reach)}"]

    def _grasp(self) -> int:
        """tasks.py _grasp's world part: 1 when the gripper caught an object."""
        task, b = self.task, self.batch
        j, dist = task._nearest_object(0)
        sides = task.sides
        if j is None or dist > 60 or not self.scenario.world.movable[j].graspable:
            task.log[0].append({"t": b.t, "event": "grasp_failed", "sides": sides.sides[0]})
            return 0
        loop = sides.last_loop(0)
        task.carried_size[0] = float(np.mean([s["measured_mm"] for s in loop]))
        b.active[0, j] = False
        task.carrying[0] = j
        task.drop_due[0] = b.t + task.drop_after
        task.grasps[0] += 1
        task.log[0].append({"t": b.t, "event": "grasp", "object": self.scenario.world.movable[j].name,
                            "sides": sides.sides[0], "loop": loop})
        return 1

    def _release(self) -> None:
        """tasks.py _drop's world part: the object at the spot found for the drop command."""
        task, b = self.task, self.batch
        j = int(task.carrying[0])
        o = self.scenario.world.movable[j]
        b.T[0, j] = self.spot
        b.active[0, j] = True
        b.refresh_clearance(0)
        task.carrying[0] = -1
        task.drop_due[0] = np.inf
        task.drops[0] += 1
        task.commands_done[0] += 1
        q = b.odometry[0]
        task.dropped[0].append(q[:2] + (kh.RADIUS + o.extent() + 15.0) * np.array([np.cos(q[2]), np.sin(q[2])]))
        task.delivered[0].append(float(task.carried_size[0]))
        task.log[0].append({"t": b.t, "event": "drop", "object": o.name})

    def _exchange(self, link: Link, lines: list[str], n_in: int, n_out: int):
        """sil.exchange with the gripper's lines: G is answered at once, R puts the object down."""
        link.send(lines)
        trace, events = None, []
        while True:
            text = link.line()
            kind = text[:1]
            values = _ints(link, text)
            if kind == "O" and len(values) == n_in + n_out + 2 and values[0] == n_in and values[n_in + 1] == n_out:
                trace = (values[1:n_in + 1], values[n_in + 2:])
            elif kind == "E" and len(values) == 4:
                events.append(values)
            elif kind == "G" and not values:
                self._events(events)        # what happened before the grasp, in order
                events = []
                self.following = False
                link.send([f"g {self._grasp()}"])
            elif kind == "R" and not values and self.spot is not None and self.task.carrying[0] >= 0:
                self._release()
            elif kind == "V" and len(values) == 2:
                return trace, events, values
            else:
                raise link.fault("answered garbage")

    def _events(self, events) -> None:
        task, b = self.task, self.batch
        for kind, a, c, d in events:
            if kind == EVENT_FOLLOW:
                task._enter(0, FOLLOW)
                self.following = True
            elif kind == EVENT_SIDE:
                # _Sides._corner's side, then _follow_one's _identify (the world's true length)
                side = {"measured_mm": a / 10, "t": b.t, "rho_mm": None, "turn": c / (2 * H_PER_RAD)}
                task.sides.sides[0].append(side)
                task.sides.ref[0] = (d + c) / (2 * H_PER_RAD)
                task.sides.corners[0].append((None, c / (2 * H_PER_RAD)))
                task._identify(0, side)
                task.sides.pending[0] = side["true_mm"] is None
                self._identified = True
            elif kind in (EVENT_REJECT, EVENT_LOST, EVENT_KNOWN):
                event = {EVENT_REJECT: "reject", EVENT_LOST: "lost", EVENT_KNOWN: "known"}[kind]
                task.rejected[0] += kind == EVENT_REJECT
                j, dist = task._nearest_object(0)
                what = self.scenario.world.movable[j].name if j is not None and dist < 60 else None
                entry = {"t": b.t, "event": event, "object": what, "sides": task.sides.sides[0]}
                if kind == EVENT_KNOWN:
                    entry["loop"] = task.sides.last_loop(0)
                task.log[0].append(entry)
                self.following = False
            elif kind == EVENT_GUARD:
                task.guarded[0] += 1
            elif kind == EVENT_STALL:
                task.stalls[0] += 1
                task._note_stall(0)
            elif kind == EVENT_DONE:
                task.done[0] = True
                task.time_done[0] = b.t
                b.frozen[0] = True
            elif kind == EVENT_OVERFLOW:
                self.overflows += 1

    def _loop(self, link: Link, period_done) -> None:
        b, task = self.batch, self.task
        n_in, n_out = len(self.module.INPUTS), len(self.module.OUTPUTS)
        pending = self.start_lines()
        while not task.finished():
            link.period = self.steps
            readings = b.sense()
            task.logical = kh.logical_inputs(readings)
            enc = b.encoders[0]
            sense = "S " + " ".join(str(int(r)) for r in readings[0]) + f" {int(enc[0])} {int(enc[1])}"
            was_following = self.following
            self._identified = False
            trace, events, (left, right) = self._exchange(link, pending + self._drop_line() + [sense], n_in, n_out)
            pending = []
            if trace is None:
                raise link.fault("sent no controller trace")
            raw_in, raw_out = trace
            if [int(v) for v in self.module.eval_raw(np.array(raw_in, dtype=np.int64))] != raw_out:
                self.mismatches += 1
            if was_following and task.sides.pending[0] and not any(e[0] == EVENT_SIDE for e in events):
                # _follow_one tries again each period to name the edge just measured
                side = task.sides.sides[0][-1]
                task._identify(0, side)
                task.sides.pending[0] = side["true_mm"] is None
            self._events(events)
            step = [o["step"] for o in self.module.OUTPUTS if o["name"] == "left"][0]
            b.step(np.array([left * step]), np.array([right * step]))
            self.steps += 1
            period_done(1)
            self.trajectory.append(b.pose[0].copy())

    def metrics(self) -> dict:
        return {**self.task.metrics(0), "firmware": {
            "target": self.target, "periods": self.steps, "insn_per_period_max": self.insn_max,
            "controller_mismatches": self.mismatches, "history_overflows": self.overflows}}


__all__ = ["ExplorationRun", "FirmwareFault", "TURN"]
