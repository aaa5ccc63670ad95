"""Firmware for the robot: a generated controller, a robot program and a board, as C files.

`render` builds the whole firmware in memory ({filename: text}, like the backends) and writes
nothing; `write` puts it into a folder atomically (fuzzyc.build.write_atomically).  The C sources
live in the top-level `firmware/` folder: board.h and the boards are plain C; the programs and the
trigonometry tables are jinja2 templates, because they name the controller and hold computed
numbers.  The controller is wrapped as the C backend generates it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import jinja2

from . import build, ir, model
from .resources import data_dir
from .sim import robot as kh
from .sim import tasks

PROGRAMS = ("navigation", "exploration")
BOARDS = ("khepera", "sil")

# What each program reads and writes of its controller (by name, as in the rule files).
NEEDS = {
    "navigation": (("d", "a", "SL85", "SL45", "SLR0", "SR45", "SR85"),
                   ("Speed", "Steer", "K", "Replan", "left", "right")),
    "exploration": (("SL85", "SL45", "SLR0", "SR45", "SR85", "mode"),
                    ("Speed", "InContact", "left", "right")),
}
HISTORY = 96            # samples of the exploration program's side history (see its header): the RAM budget
H_PER_RAD = round(kh.PULSES_PER_MM * kh.WHEEL_BASE)     # right - left pulses per radian: 636

KOS_HEADER = "bios/sys/kos.h"   # the BIOS declarations, for compiling the khepera board here


class FirmwareError(Exception):
    """A firmware that cannot be made from these inputs (the CLI reports it as a usage error)."""


@dataclass(frozen=True)
class Firmware:
    name: str                       # the controller's name
    program: str                    # navigation, exploration or the path of a user program
    board: str
    files: dict[str, str]
    own_sources: tuple[str, ...]    # the robot's own code: program, controller, fixmath (not the board)
    board_sources: tuple[str, ...]  # the board and the host link it speaks (hostlink.c)

    @property
    def sources(self) -> tuple[str, ...]:
        return self.own_sources + self.board_sources


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(data_dir("firmware"))),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["ints"] = lambda values: ", ".join(str(int(v)) for v in values)
    return env


def fixmath_tables() -> dict[str, list[int]]:
    """The sine (Q15, first quadrant, 257 points) and arctangent (binary angle, ratio 0 .. 1)
    tables of firmware/fixmath.c."""
    turn = 2.0 ** 32
    return {
        "sine": [round(32768 * math.sin(k * math.pi / 512)) for k in range(257)],
        "arctan": [round(math.atan(k / 256) / (2 * math.pi) * turn) for k in range(257)],
    }


def board_max_points() -> int:
    """Points in one path from the host (BOARD_MAX_POINTS of firmware/board.h)."""
    text = (data_dir("firmware") / "board.h").read_text(encoding="utf-8")
    return int(re.search(r"#define BOARD_MAX_POINTS (\d+)", text).group(1))


def _check_interface(controller, program: str) -> None:
    ins, outs = NEEDS[program]
    have_in = [v.name for v in controller.inputs]
    have_out = [v.name for v in controller.outputs]
    missing = [n for n in ins if n not in have_in] + [n for n in outs if n not in have_out]
    if missing:
        raise FirmwareError(f"the {program} program needs a controller with inputs {' '.join(ins)} and "
                            f"outputs {' '.join(outs)}; {controller.name} lacks {' '.join(missing)}")


def _program_view(controller: ir.Controller | ir.Composite, navigation: bool = True) -> dict:
    pos_one_mm = int(2 * kh.PULSES_PER_MM * 32768)      # pulse sum (2 x 12 per mm) times a Q15 cosine
    view = dict(
        name=controller.name, P=controller.name.upper(), pos_one_mm=pos_one_mm,
        pulses_per_mm=kh.PULSES_PER_MM, wheel_base=kh.WHEEL_BASE,
        turn_per_pulse=round(2.0 ** 32 / (2 * math.pi * kh.PULSES_PER_MM * kh.WHEEL_BASE)),
    )
    if navigation:
        replan = next(o for o in controller.outputs if o.name == "Replan")
        k = next(o for o in controller.outputs if o.name == "K")
        view.update(
            stall_periods=20,
            # tasks.py: Replan > 0.5 in physical units, K at its default 1 (K >= 0.9995)
            replan_threshold_raw=round(0.5 * replan.step_den / replan.step_num),
            k_one=round(1.0 * k.step_den / k.step_num),
            replan_turn_speed_raw=round(100 * tasks.REPLAN_TURN_SPEED),
            replan_turn_release=round(10 * tasks.REPLAN_TURN_RELEASE),
            guard_level=round(tasks.GUARD_LEVEL), guard_release=round(tasks.GUARD_RELEASE),
            guard_speed_raw=round(100 * tasks.GUARD_SPEED),
            # binary angle / 256 (2^24 per turn): int32 holds 128 turns of accumulated heading
            circle_turn=round(tasks.CIRCLE_TURN / 360.0 * 2 ** 24),
            stall_replan=tasks.STALL_REPLAN,
        )
    return view


def rho_table() -> list[int]:
    """tasks.py's rho (the outer wheel's distance from the side, from the right sensor's reading) in
    1/256 mm at the readings 0, 4, .. 1020 and 1023: the exploration program interpolates."""
    table = tasks._rho_table()
    return [round(256 * table[min(4 * k, kh.IR_MAX)]) for k in range(257)]


def _exploration_view(controller: ir.Controller | ir.Composite) -> dict:
    contact = next(o for o in controller.outputs if o.name == "InContact")
    view = _program_view(controller, navigation=False)
    view.update(
        history=HISTORY, h_per_rad=H_PER_RAD,
        steady=math.floor(math.radians(8.0) * H_PER_RAD),           # hmax - hmin <= 88.8
        turn2=math.floor(2 * math.radians(30.0) * H_PER_RAD),       # |2h| < 666.02
        loop2=math.ceil(2 * (2 * math.pi - 0.3) * H_PER_RAD),
        # InContact > 0.5 in physical units: raw * num / den > 1 / 2
        contact_raw=(contact.step_den // (2 * contact.step_num)),
        rho=rho_table(),
    )
    return view


def render(program_model: model.Program, name: str, program: str, board: str) -> Firmware:
    """The firmware of controller (or rule base) ``name`` with ``program`` (a shipped program's name
    or the path of a C file over board.h that defines program_run) on ``board``."""
    if board not in BOARDS:
        raise FirmwareError(f"unknown board {board!r} (boards: {', '.join(BOARDS)})")
    found = build.controllers(program_model, [name])
    if len(found) != 1:
        raise FirmwareError(f"{program_model.path}: no rule base or controller named {name!r}")
    [(_, controller)] = found
    env = _environment()
    firmware_dir = data_dir("firmware")
    files = dict(build.render(controller, "c"))
    if f"void {name}_step(" not in files[f"{name}.h"]:
        raise FirmwareError(f"{name} is a single rule base; the programs call a controller's {name}_step "
                            "(declare a controller that uses it)")
    if program in PROGRAMS:
        _check_interface(controller, program)
        program_file = f"program_{program}.c"    # not {name}.c: the controller's own file
        view = _exploration_view(controller) if program == "exploration" else _program_view(controller)
        files[program_file] = env.get_template(f"{program}.c.j2").render(**view)
    else:
        path = Path(program)
        if not path.is_file() or path.suffix != ".c":
            raise FirmwareError(f"--program {program}: neither {' nor '.join(PROGRAMS)} nor a .c file")
        program_file = f"program_{path.stem}.c"
        files[program_file] = path.read_text(encoding="utf-8")
    # the exploration program needs no atan2 or square root (their 1 KiB table stays out of ROM)
    files["fixmath.c"] = env.get_template("fixmath.c.j2").render(**fixmath_tables(),
                                                                  geometry=program != "exploration")
    for plain in ("board.h", "fixmath.h", "hostlink.h", "hostlink.c", f"board_{board}.c"):
        files[plain] = (firmware_dir / plain).read_text(encoding="utf-8")
    if board == "khepera":
        files[KOS_HEADER] = (firmware_dir / KOS_HEADER).read_text(encoding="utf-8")
    controller_sources = tuple(sorted(f for f in files if f.endswith(".c") and f not in
                                      (program_file, "fixmath.c", "hostlink.c", f"board_{board}.c")))
    files["Makefile"] = env.get_template("Makefile.j2").render(
        name=name, board=board, own=" ".join((program_file,) + controller_sources + ("fixmath.c",)))
    return Firmware(name, program, board, files, (program_file,) + controller_sources + ("fixmath.c",),
                    (f"board_{board}.c", "hostlink.c"))


def write(firmware: Firmware, directory: str | Path) -> list[Path]:
    """Write every file atomically (a file in a subfolder through that folder)."""
    directory = Path(directory)
    flat = {n: t for n, t in firmware.files.items() if "/" not in n}
    written = build.write_atomically(flat, directory)
    for name in sorted(n for n in firmware.files if "/" in n):
        sub = directory / Path(name).parent
        written += build.write_atomically({Path(name).name: firmware.files[name]}, sub)
    return written
