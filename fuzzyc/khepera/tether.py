"""``fuzzyc tether``: the PC's end of a robot program that runs on the robot.

``fuzzyc firmware --board khepera`` builds the program that is flashed; its host link
(firmware/hostlink.c: the SIL board's lines, over the robot's serial line) waits for a host, and
this is that host.  It is the simulator's host (sim/sil.py FirmwareRun, sil_exploration.py
ExplorationRun: the same start lines, the same planner answering a Replan) without the simulated
world, which on the robot is the world:

    robot                                   tether
    E 14 0 0 0      ready                   navigation: P start pose, C settings, W path;
                                            exploration: P start pose, X settings (the scenario's)
    E 2 x y heading Replan, then            mark what those readings see from that pose on the
    I ir0 .. ir7    its readings            scenario's map (sim/dead_end.py), plan again: W path
    E 1 / E 12      goal reached / done     the run ends
    any other E     stall, sides, ...       printed

The exploration program's drop command is not sent: the khepera board cannot grasp (its gripper
is not written, docs/firmware.md), so nothing is ever carried.

Every way out (the goal, ``seconds``, Ctrl-C, SIGTERM, the port gone) ends by sending Q, on which
the board stops the motors and the program.  Only what the robot reports is known here: the poses
are its odometry's.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import time

import numpy as np
import serial

from ..sim import sil
from ..sim.sil_exploration import ExplorationRun
from ..sim.scenario import load_scenario
from . import protocol as p
from .drive import _sigterm_raises, _Terminated

EVENTS = {1: "goal reached", 2: "Replan", 3: "stall (every output at its default for 1 s)", 4: "grasp",
          5: "drop", 6: "following an outline", 7: "a side measured", 8: "outline rejected (too big)",
          9: "outline lost", 10: "an object already put down", 11: "guard turn", 12: "task done",
          13: "side history full", 14: "ready", 15: "the robot dropped a line",
          16: "circling (Replan)", 17: "stood still, no rule firing (Replan)"}
GOAL, REPLAN, STALL, SIDE, DONE, READY, DROPPED, CIRCLING, STALL_REPLAN = 1, 2, 3, 7, 12, 14, 15, 16, 17


class TetherError(Exception):
    """The port cannot be used, or the robot answered something else than the protocol."""


class _Port:
    """Lines to and from the robot at ``baud`` (8N2, as the BIOS's serial manager), each one
    written to ``transcript`` (a CSV: seconds, who sent it, the line; flushed as it goes) if given."""

    def __init__(self, port: str, baud: int, transcript=None):
        self.name = port
        self.transcript = csv.writer(transcript) if transcript else None
        self.file = transcript
        self.started = time.monotonic()
        try:
            self.serial = serial.Serial(port, baudrate=baud, bytesize=p.BYTESIZE, parity=p.PARITY,
                                        stopbits=p.STOPBITS, timeout=0.1, write_timeout=2.0)
        except (serial.SerialException, OSError, ValueError) as error:
            raise TetherError(f"port {port}: cannot open ({error})") from None
        self.buffer = b""

    def _note(self, who: str, line: str) -> None:
        if self.transcript:
            self.transcript.writerow([f"{time.monotonic() - self.started:.3f}", who, line])
            self.file.flush()

    def send(self, line: str) -> None:
        try:
            self.serial.write(line.encode() + b"\n")
        except (serial.SerialException, OSError) as error:
            raise TetherError(f"port {self.name}: lost while sending '{line}' ({error})") from None
        self._note("host", line)

    def line(self) -> str | None:
        """The next line from the robot, or None when none came within 0.1 s."""
        while b"\n" not in self.buffer:
            try:
                chunk = self.serial.read(256)
            except (serial.SerialException, OSError) as error:
                raise TetherError(f"port {self.name}: lost ({error})") from None
            if not chunk:
                return None
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\n", 1)
        text = raw.decode("ascii", "replace").strip()
        self._note("robot", text)
        return text

    def close(self) -> None:
        try:
            self.send("Q")
            self.serial.flush()
            self.serial.close()
        except (TetherError, serial.SerialException, OSError):
            pass
        if self.file:
            self.file.close()


def _event(text: str) -> list[int]:
    parts = text.split()
    try:
        values = [int(v) for v in parts[1:]]
    except ValueError:
        values = []
    if parts[:1] != ["E"] or len(values) != 4:
        raise TetherError(f"the robot sent '{text}', not an event line (E event x y heading)")
    return values


def _readings(link: _Port, wait: float = 2.0) -> np.ndarray:
    """The readings line that follows a Replan event."""
    deadline = time.monotonic() + wait
    while (text := link.line()) is None:
        if time.monotonic() > deadline:
            raise TetherError(f"port {link.name}: a Replan event without its readings line (I) within {wait:g} s")
    parts = text.split()
    if parts[:1] != ["I"] or len(parts) != 9 or not all(v.lstrip("-").isdigit() for v in parts[1:]):
        raise TetherError(f"the robot sent '{text}' after a Replan event, not its readings (I ir0 .. ir7)")
    return np.array([int(v) for v in parts[1:]])


def tether(scenario_path, port: str, baud: int = p.BAUD, seconds: float | None = None,
           ready_seconds: float = 60.0, as_json: bool = False, log_path=None, say=print) -> int:
    """Host the onboard program of ``scenario_path`` (navigation or exploration) over ``port``: 0
    when the robot reports the goal or the task done, 1 when it does not within ``seconds`` (or is
    interrupted)."""
    scenario = load_scenario(scenario_path)
    run = sil.FirmwareRun if scenario.task["kind"] == "navigation" else ExplorationRun    # (the schema's two)
    host = run(scenario, "host")        # the start lines and the planner; no world runs
    try:
        transcript = open(log_path, "w", newline="") if log_path else None
    except OSError as error:
        print(f"fuzzyc tether: error: cannot write the log {log_path}: {error.strerror}", file=sys.stderr)
        return 1
    try:
        link = _Port(port, baud, transcript)
    except TetherError as error:
        if transcript:
            transcript.close()
        print(f"fuzzyc tether: error: {error}", file=sys.stderr)
        return 1
    say(f"port {port} open ({baud} baud, 8N2): waiting for the robot's ready line; start the program on the robot")
    counts = {"replans": 0, "stalls": 0, "dropped_lines": 0}
    started = time.monotonic()
    goal, why = False, ""
    try:
        with _sigterm_raises():
            deadline = started + ready_seconds
            while True:         # the board says when it listens (after the download's leftovers)
                text = link.line()
                if text is not None and text.split()[:2] == ["E", str(READY)]:
                    break       # (what came before it, a banner or the download's echo, is not ours)
                if time.monotonic() > deadline:
                    raise TetherError(f"port {port}: the robot did not say it is ready (E 14) within "
                                      f"{ready_seconds:g} s: is the program started?")
            say(f"{_clock(started)} robot ready: sending the start pose and settings"
                + (f" and a path of {len(host.task.paths[0])} points" if scenario.task["kind"] == "navigation" else ""))
            for line in host.start_lines():
                link.send(line)
            while not goal:
                if seconds is not None and time.monotonic() - started > seconds:
                    why = f"the goal was not reported within {seconds:g} s"
                    break
                text = link.line()
                if text is None:
                    continue
                kind, x, y, heading = _event(text)
                pose = np.array([x / 16, y / 16, (heading % (1 << 32)) / sil.TURN * 2 * math.pi])
                where = f"at ({pose[0]:.0f}, {pose[1]:.0f}) mm, {math.degrees(pose[2]):.0f} deg"
                detail = f"{x / 10:.1f} mm" if kind == SIDE else where if kind != DROPPED else f"({x} {y})"
                say(f"{_clock(started)} {EVENTS.get(kind, f'event {kind}')} {detail}")
                if kind in (GOAL, DONE):
                    goal = True
                elif kind in (REPLAN, CIRCLING, STALL_REPLAN):
                    counts["replans"] += 1
                    host.task._replan(0, pose, _readings(link), circling=kind == CIRCLING,
                                      stalled=kind == STALL_REPLAN)
                    link.send(host.path_line())
                    say(f"{_clock(started)} sent a new path of {len(host.task.paths[0])} points")
                elif kind == STALL:
                    counts["stalls"] += 1
                elif kind == DROPPED:
                    counts["dropped_lines"] += 1
    except (KeyboardInterrupt, _Terminated):
        why = "interrupted"
    except TetherError as error:
        print(f"fuzzyc tether: error: {error}; Q sent (the robot stops)", file=sys.stderr)
        return 1
    finally:
        link.close()
    summary = {"goal": goal, **counts, "seconds": round(time.monotonic() - started, 2)}
    say(json.dumps(summary) if as_json else
        ("goal reached" if goal else f"stopped: {why}") + f"; Q sent (the robot stops); replans "
        f"{counts['replans']}, stalls {counts['stalls']}, dropped lines {counts['dropped_lines']}")
    return 0 if goal else 1


def _clock(started: float) -> str:
    return f"{time.monotonic() - started:7.2f} s"
