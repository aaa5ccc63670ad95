"""The flashed program in the simulator's loop: a SIL firmware as a child process.

`fuzzyc simulate SCENARIO --firmware cpu32|host` builds the scenario's controller and program with
the sil board (fuzzyc.deploy), starts it (under qemu-m68k for cpu32) and plays the robot's world
and the host for it.  Each period, the same as scenario.Run.step with the task's logic moved into
the firmware:

    Python task (tasks.Navigation)          here
    sense                                   b.sense() -> "S readings counters"
    inputs, controller, control             the firmware: "O in out", "E ..." events, "V left right"
    physics                                 b.step(left, right)
    update (subgoals, goal)                 the firmware, at the start of its next period
    _replan (the planner is the host's)     on "E 2 x y heading" (16, 17: the circling and stall
                                            replans) and "I ir0 .. ir7": mark what those readings
                                            see from that pose, plan, send "W path"

The firmware's controller I/O of every period is run through the generated Python module too;
``controller_mismatches`` counts the periods where they differ.  A firmware that exits, sends
something else than the protocol, or does not answer within ``timeout`` seconds stops the run
with a FirmwareFault that names the period and the last exchange.  The exploration program's
host is sim/sil_exploration.py (the same Link, with the gripper's lines).
"""

from __future__ import annotations

import math
import os
import selectors
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import deploy, deploy_build, load
from ..progress import progress as bar
from .controller import load_controller
from .engine import Batch
from .tasks import Navigation, _term_pattern

TARGETS = deploy_build.TARGETS
TURN = 2.0 ** 32
LIMIT_MM = 2047      # the navigation program's geometry works in 1/16 mm within 32-bit products
# board.h's events the host answers with a path, each followed by an "I" line of readings
REPLAN, CIRCLING, STALL_REPLAN = 2, 16, 17
REPLANS = (REPLAN, CIRCLING, STALL_REPLAN)


class FirmwareFault(Exception):
    """The firmware crashed, hung or answered garbage (the message says when and what)."""


def _sixteenths(v: float) -> int:
    return int(round(float(v) * 16))


def _angle(theta: float) -> int:
    return int(round(theta / (2 * math.pi) * TURN)) % (1 << 32)


class Link:
    """Lines to and from the child process, with a timeout on every answer."""

    def __init__(self, command: list[str], timeout: float):
        self.timeout = timeout
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE)
        self.selector = selectors.DefaultSelector()
        self.selector.register(self.process.stdout, selectors.EVENT_READ)
        self.buffer = b""
        self.sent: list[str] = []
        self.received: list[str] = []
        self.period = 0

    def ended(self) -> str:
        code = self.process.wait()
        return f"was killed by {signal.Signals(-code).name}" if code < 0 else f"exited (code {code})"

    def fault(self, what: str) -> FirmwareFault:
        self.close()
        err = self.process.stderr.read().decode(errors="replace").strip() if self.process.stderr else ""
        sent = " | ".join(self.sent[-3:]) or "nothing"
        received = " | ".join(self.received[-4:]) or "nothing"
        return FirmwareFault(f"firmware {what} in period {self.period}; last sent: {sent}; "
                             f"last received: {received}" + (f"; its stderr: {err}" if err else ""))

    def send(self, lines: list[str]) -> None:
        self.sent = self.sent[-8:] + lines
        try:    # one write per period: the child wakes once
            os.write(self.process.stdin.fileno(), ("\n".join(lines) + "\n").encode())
        except (BrokenPipeError, OSError):
            raise self.fault(self.ended()) from None

    def line(self) -> str:
        deadline = time.monotonic() + self.timeout
        while b"\n" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not self.selector.select(left):
                raise self.fault(f"gave no answer within {self.timeout:g} s")
            chunk = os.read(self.process.stdout.fileno(), 65536)
            if not chunk:
                raise self.fault(self.ended())
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\n", 1)
        text = raw.decode(errors="replace")
        self.received = self.received[-8:] + [text]
        return text

    def close(self) -> None:
        if self.process.poll() is None:
            try:
                self.process.stdin.write(b"Q\n")
                self.process.stdin.close()
                self.process.wait(timeout=2)
            except (OSError, subprocess.TimeoutExpired):
                self.process.kill()
                self.process.wait()


def _ints(link: Link, text: str) -> list[int]:
    try:
        return [int(v) for v in text.split()[1:]]
    except ValueError:
        raise link.fault("answered garbage") from None


def exchange(link: Link, lines: list[str], n_in: int, n_out: int):
    """Send this period's lines; (inputs, outputs, events, speeds) of the answer.  A replan event
    (REPLANS) carries the eight readings of its "I" line after its pose."""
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
        elif kind == "I" and len(values) == 8 and events and events[-1][0] in REPLANS:
            events[-1] = events[-1] + values       # the readings the Replan event was raised with
        elif kind == "V" and len(values) == 2:
            return trace, events, values
        else:
            raise link.fault("answered garbage")


def command(target: str, binary: Path, counting: deploy_build.Counting | None, log: Path) -> list[str]:
    if target == "host":
        return [str(binary)]
    if counting is not None:
        return counting.command(binary, log)
    return [deploy_build.QEMU, "-cpu", "m68020", str(binary)]


def build(scenario, target: str, directory: Path, program: str = "navigation"):
    """(firmware, binary, counting) of the scenario's controller with the sil board in directory."""
    fw = deploy.render(load(scenario.controller_file), scenario.controller_name, program, "sil")
    deploy.write(fw, directory)
    binary = deploy_build.build_sil(fw, directory, target)
    counting = deploy_build.counting(fw, directory) if target == "cpu32" else None
    return fw, binary, counting


class SilRun:
    """What a firmware run of either program shares (FirmwareRun here, ExplorationRun in
    sil_exploration): one simulated robot, its task, the generated Python module that
    checks the firmware's controller, and `run`, which builds the sil firmware unless it
    was given, drives the subclass's `_loop` over a Link until the task ends and reads the
    instruction counts.  ``binary`` (and for cpu32 its ``counting``): a built SIL firmware
    to run instead of building the scenario's own."""

    PROGRAM = "navigation"

    def __init__(self, scenario, target: str, task_class, seed=None, timeout: float = 5.0,
                 binary: Path | None = None, counting: deploy_build.Counting | None = None, module=None):
        self.scenario = scenario
        self.target = target
        self.timeout = timeout
        self.seed = seed
        self.binary = binary
        self.counting = counting
        self.batch = Batch(scenario.world, scenario.start, 1, scenario.noise, seed, scenario.control_period,
                           scenario.substeps, scenario.ray_offsets)
        self.task = task_class(scenario, self.batch, scenario.task)
        self.module = module or load_controller(scenario.controller_file, scenario.controller_name)
        self.trajectory: list[np.ndarray] = []
        self.steps = 0
        self.mismatches = 0
        self.insn_max = None

    def run(self, directory: Path | None = None, progress: bool = False) -> dict:
        """Build (unless given a binary) and run to the end; `progress`: a bar of the
        periods against the task's time limit on a terminal."""
        with tempfile.TemporaryDirectory(prefix="fuzzyc-sil-") as tmp:
            work = Path(directory or tmp)
            if self.binary is None:
                _, binary, counting = build(self.scenario, self.target, work, self.PROGRAM)
            else:
                binary, counting = self.binary, self.counting
            log = work / "insns.log"
            link = Link(command(self.target, binary, counting, log), self.timeout)
            limit = math.ceil(self.task.time_limit / self.scenario.control_period - 1e-9)
            try:
                with bar(total=limit, desc=f"{self.scenario.name} ({self.target} firmware)", unit="period",
                         quiet=not progress) as shown:
                    self._loop(link, shown.update)
            finally:
                link.close()
            if counting is not None:
                _, self.insn_max, _ = deploy_build.read_counts(log)
        return self.metrics()


class FirmwareRun(SilRun):
    """One robot through a navigation scenario with the firmware as its program."""

    def __init__(self, scenario, target: str, seed=None, timeout: float = 5.0, binary: Path | None = None,
                 counting: deploy_build.Counting | None = None, module=None):
        if scenario.task["kind"] != "navigation":
            raise deploy.FirmwareError(f"{scenario.name}: FirmwareRun runs navigation scenarios "
                                       "(exploration: sim/sil_exploration.py ExplorationRun)")
        if max(scenario.world.width, scenario.world.height) > LIMIT_MM:
            raise deploy.FirmwareError(f"{scenario.name}: the arena is larger than {LIMIT_MM} mm, "
                                       "beyond the navigation program's fixed-point range")
        super().__init__(scenario, target, Navigation, seed, timeout, binary, counting, module)

    def start_lines(self) -> list[str]:
        """The start pose, the task settings and the path (also what `fuzzyc tether` sends the robot)."""
        spec, b = self.scenario.task, self.batch
        x, y, th = b.pose[0]
        replan = next(v for v in self.module.OUTPUTS if v["name"] == "Replan")
        threshold = int(round(float(spec.get("replan_threshold", 0.5)) / replan["step"]))
        return [f"P {_sixteenths(x)} {_sixteenths(y)} {_angle(th)}",
                f"C {_sixteenths(self.task.subgoal_radius)} {_sixteenths(self.task.goal_radius)} {threshold} "
                f"{self.task.replan_steps}",
                self.path_line()]

    def path_line(self) -> str:
        """The task's current path as a W line."""
        path = self.task.paths[0]
        if len(path) > deploy.board_max_points():
            raise deploy.FirmwareError(f"{self.scenario.name}: a path of {len(path)} points, more than the "
                                       f"board's {deploy.board_max_points()}")
        return f"W {len(path)} " + " ".join(f"{_sixteenths(p[0])} {_sixteenths(p[1])}" for p in path)

    def _loop(self, link: Link, period_done) -> None:
        b, task = self.batch, self.task
        n_in, n_out = len(self.module.INPUTS), len(self.module.OUTPUTS)
        out_index = {v["name"]: v["index"] for v in self.module.OUTPUTS}
        replan_step = self.module.OUTPUTS[out_index["Replan"]]["step"]
        pending = self.start_lines()
        while not task.finished():
            link.period = self.steps
            readings = b.sense()
            enc = b.encoders[0]
            sense = "S " + " ".join(str(int(r)) for r in readings[0]) + f" {int(enc[0])} {int(enc[1])}"
            trace, events, (left, right) = exchange(link, pending + [sense], n_in, n_out)
            pending = []
            if any(e[0] == 1 for e in events):      # goal: the move that reached it was the last step
                task.done[0] = True
                task.time[0] = b.t
                b.frozen[0] = True
                break
            if trace is None:
                raise link.fault("sent no controller trace")
            raw_in, raw_out = trace
            if [int(v) for v in self.module.eval_raw(np.array(raw_in, dtype=np.int64))] != raw_out:
                self.mismatches += 1
            task.replan_max[0] = max(task.replan_max[0], raw_out[out_index["Replan"]] * replan_step)
            for kind, x, y, heading, *readings in events:
                pose = np.array([x / 16, y / 16, (heading % (1 << 32)) / TURN * 2 * math.pi])
                if kind in REPLANS:       # the rules' Replan, the circling and the stall replans
                    if len(readings) != 8:
                        raise link.fault("sent a Replan event without its readings")
                    task._replan(0, pose, np.array(readings), circling=kind == CIRCLING,
                                 stalled=kind == STALL_REPLAN)
                    pending.append(self.path_line())
                elif kind == 3:
                    task.uncovered[0].add(_term_pattern(self.scenario.lca_rulebase, raw_in[2:7]))
            b.step(np.array([left / 100]), np.array([right / 100]))
            self.steps += 1
            self.trajectory.append(b.pose[0].copy())
            period_done()

    def metrics(self) -> dict:
        return {**self.task.metrics(0), "firmware": {
            "target": self.target, "periods": self.steps, "insn_per_period_max": self.insn_max,
            "controller_mismatches": self.mismatches}}


def compare(firmware_run: FirmwareRun, python_run) -> dict:
    """The largest pose difference over the common steps (mm, deg) and each metric's difference."""
    a = np.array(firmware_run.trajectory)
    p = np.array([t[0] for t in python_run.trajectory])
    n = min(len(a), len(p))
    dxy = float(np.hypot(*(a[:n, :2] - p[:n, :2]).T).max()) if n else 0.0
    dth = float(np.degrees(np.abs((a[:n, 2] - p[:n, 2] + np.pi) % (2 * np.pi) - np.pi)).max()) if n else 0.0
    fm, pm = firmware_run.task.metrics(0), python_run.task.metrics(0)
    diff = {}
    for key, value in fm.items():
        other = pm[key]
        if isinstance(value, (int, float)) and not isinstance(value, bool) and isinstance(other, (int, float)):
            diff[key] = round(value - other, 3)
        elif value != other:
            diff[key] = {"firmware": value, "python": other}
    return {"max_position_difference_mm": round(dxy, 2), "max_heading_difference_deg": round(dth, 3),
            "steps": {"firmware": len(a), "python": len(p)}, "metric_differences": diff}

