"""Building firmware (fuzzyc.deploy) and measuring it against the robot's budget.

`build` compiles a written firmware folder: the robot's CPU32 objects always (strict C99, -O1: the
one level at which the exploration program with the host link meets both the ROM and the
instruction budget; with each function's frame and calls, -fcallgraph-info=su),
plus a SIL executable for the host or for the CPU32 (a static ELF that qemu-m68k runs).  `sizes`
reads the objects' sections and the deepest call chain's stack, and, when a CPU32 SIL build runs,
the instructions per control period counted by a small qemu plugin (firmware/tools/qemu_periods.c)
over the robot program's own code (program, controller, fixmath; the SIL board's stdio is not on
the robot, the BIOS calls are not counted either).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .deploy import Firmware
from .resources import data_dir

GCC68 = "m68k-linux-gnu-gcc"
QEMU = "qemu-m68k"
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1"]
TARGETS = ("cpu32", "host")

ROM_BUDGET = 16 * 1024          # bytes: .text + .rodata
RAM_BUDGET = 2 * 1024           # bytes: .data + .bss + stack
INSN_BUDGET = 20_000            # per 50 ms period: 10% of a 16 MHz CPU32


class BuildError(Exception):
    """A compiler or tool failed (its message is in the exception)."""


def available(target: str) -> bool:
    tools = [GCC68] + ([QEMU] if target == "cpu32" else ["cc"])
    return all(shutil.which(t) for t in tools)


def _run(command: list[str], cwd: Path | None = None) -> str:
    result = subprocess.run(command, capture_output=True, text=True, cwd=cwd)
    if result.returncode != 0:
        raise BuildError(f"{' '.join(command)} failed:\n{result.stderr}")
    return result.stdout


def _include(fw: Firmware, directory: Path) -> list[str]:
    return ["-I", str(directory)] + (["-I", str(directory / "bios")] if fw.board == "khepera" else [])


def build_objects(fw: Firmware, directory: Path) -> list[Path]:
    """The CPU32 objects of every source (the robot's build), with .su stack files and .ci call
    graphs beside them."""
    objects = []
    for source in fw.sources:
        obj = directory / source.replace(".c", ".o")
        _run([GCC68, *STRICT, "-mcpu=cpu32", *_include(fw, directory), "-fstack-usage",
              "-fcallgraph-info=su", "-c", str(directory / source), "-o", str(obj)], cwd=directory)
        objects.append(obj)
    return objects


def build_sil(fw: Firmware, directory: Path, target: str) -> Path:
    """The SIL executable: firmware.m68k (static CPU32 ELF, with a link map) or firmware.host."""
    if fw.board != "sil":
        raise BuildError(f"a {target} executable needs the sil board (this firmware is for {fw.board})")
    sources = [str(directory / s) for s in fw.sources]
    if target == "cpu32":   # linked from the robot's objects, own code first (see counting)
        binary = directory / "firmware.m68k"
        objects = [str(o) for o in build_objects(fw, directory)]
        _run([GCC68, "-mcpu=cpu32", "-static", f"-Wl,-Map,{directory / 'firmware.map'}", "-o", str(binary),
              *objects])
    else:
        binary = directory / "firmware.host"
        _run(["cc", *STRICT, *_include(fw, directory), "-o", str(binary), *sources])
    return binary


def link_srec(fw: Firmware, directory: Path, bios_lib: Path) -> Path:
    """firmware.s37 for the K-Team S-loader: the robot's objects linked with K-Team's library.
    Not tried here (the library is K-Team's); the link flags are those of the Makefile."""
    if not bios_lib.is_file():
        raise BuildError(f"--bios-lib {bios_lib}: no such file")
    elf = directory / "firmware.elf"
    _run([GCC68, "-mcpu=cpu32", "-nostartfiles", "-o", str(elf),
          *[str(directory / s.replace(".c", ".o")) for s in fw.sources], str(bios_lib)])
    _run([f"{GCC68[:-3]}objcopy", "-O", "srec", str(elf), str(directory / "firmware.s37")])
    return directory / "firmware.s37"


@dataclass(frozen=True)
class Sizes:
    rom: int            # .text + .rodata of every object
    ram: int            # .data + .bss
    stack: int          # the deepest call chain from program_run, board and host link included
    chain: tuple[str, ...]  # its functions, outermost first
    per_object: dict[str, tuple[int, int]]
    float_symbols: tuple[str, ...]   # soft-float helpers the objects need (must be none)


_FLOAT = re.compile(r"^__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord|fix|float|extend|trunc)"
                    r"[sdtx]f|^__(fix|float)un|^(sin|cos|atan2?|sqrt|floor|ceil|fabs|round)f?$")


def sizes(fw: Firmware, objects: list[Path]) -> Sizes:
    rom = ram = 0
    per_object = {}
    floats = []
    for obj in objects:
        sections = {}
        for line in _run([f"{GCC68[:-3]}size", "-A", str(obj)]).splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[0].startswith(".") and parts[1].isdigit():
                sections[parts[0]] = int(parts[1])
        code = sum(v for k, v in sections.items() if k.startswith((".text", ".rodata")))
        data = sum(v for k, v in sections.items() if k.startswith((".data", ".bss")))
        per_object[obj.name] = (code, data)
        rom += code
        ram += data
        undefined = _run([f"{GCC68[:-3]}nm", "-u", str(obj)]).split()
        floats += [s for s in undefined if _FLOAT.search(s)]
    stack, chain = deepest_chain([obj.with_suffix(".ci") for obj in objects])
    return Sizes(rom, ram, stack, chain, per_object, tuple(sorted(set(floats))))


_NODE = re.compile(r'^node: \{ title: "([^"]+)" label: "([^"]*)"')
_EDGE = re.compile(r'^edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def deepest_chain(call_graphs: list[Path], root: str = "program_run") -> tuple[int, tuple[str, ...]]:
    """The stack of the deepest call chain from ``root`` over gcc's call graphs (.ci files), and
    its functions.  Functions outside them (the BIOS's, compiler builtins) count 0 bytes; a frame
    gcc cannot bound, or recursion, has no bound and is a BuildError."""
    frames: dict[str, int] = {}
    calls: dict[str, set[str]] = {}
    for path in call_graphs:
        for line in path.read_text().splitlines():
            node, edge = _NODE.match(line), _EDGE.match(line)
            if node and " bytes (" in node.group(2):
                size = node.group(2).split("\\n")[-1]
                if "dynamic" in size and "bounded" not in size:
                    raise BuildError(f"{node.group(1)}: a stack frame gcc cannot bound ({size})")
                frames[node.group(1)] = int(size.split()[0])
            elif edge:
                calls.setdefault(edge.group(1), set()).add(edge.group(2))
    if root not in frames:
        raise BuildError(f"no {root} in the call graphs")
    memo: dict[str, tuple[int, tuple[str, ...]]] = {}

    def deepest(name: str, path: tuple[str, ...]) -> tuple[int, tuple[str, ...]]:
        if name in path:
            raise BuildError("recursion, so no stack bound: " + " -> ".join(path + (name,)))
        if name not in memo:
            below = [deepest(callee, path + (name,)) for callee in sorted(calls.get(name, ()))]
            size, chain = max(below, default=(0, ()))
            memo[name] = (frames.get(name, 0) + size, (name,) + chain)
        return memo[name]

    size, chain = deepest(root, ())
    return size, tuple(c.split(":")[-1] for c in chain)


@dataclass(frozen=True)
class Counting:
    """How to run a CPU32 SIL build under qemu with the period-counting plugin."""
    plugin: Path
    lo: int
    hi: int
    mark: int

    def command(self, binary: Path, log: Path) -> list[str]:
        return ["env", "-i", QEMU, "-cpu", "m68020", "-plugin",
                f"{self.plugin},lo={self.lo:#x},hi={self.hi:#x},mark={self.mark:#x}",
                "-d", "plugin", "-D", str(log), str(binary)]


def counting(fw: Firmware, directory: Path) -> Counting:
    """The plugin (built into directory) and the address range of the program's own code, from the
    link map: the own sources come first on the link line, so their .text is one range."""
    plugin = directory / "libqemu_periods.so"
    _run(["cc", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(plugin),
          str(data_dir("firmware") / "tools" / "qemu_periods.c")])
    own = {s.replace(".c", ".o") for s in fw.own_sources}
    lo, hi = None, None
    pattern = re.compile(r"^\s*\.text\S*\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$")
    for line in (directory / "firmware.map").read_text().splitlines():
        m = pattern.match(line)
        if m and Path(m.group(3)).name in own:
            start, size = int(m.group(1), 16), int(m.group(2), 16)
            if size:
                lo = start if lo is None else min(lo, start)
                hi = start + size if hi is None else max(hi, start + size)
    symbols = _run([f"{GCC68[:-3]}nm", str(directory / "firmware.m68k")])
    mark = next((int(line.split()[0], 16) for line in symbols.splitlines()
                 if line.split()[-1] == "board_wait_period"), None)
    if lo is None or mark is None:
        raise BuildError("cannot find the program's code or board_wait_period in the link map")
    return Counting(plugin, lo, hi, mark)


def read_counts(log: Path) -> tuple[int, int, int]:
    """(periods, max, total) from the plugin's log."""
    text = log.read_text() if log.exists() else ""
    m = re.search(r"periods (\d+) max (\d+) total (\d+)", text)
    if not m:
        raise BuildError(f"the instruction-counting plugin wrote no result to {log}")
    return int(m.group(1)), int(m.group(2)), int(m.group(3))


def synthetic_exchange(periods: int = 200, seed: int = 0) -> str:
    """Host lines for a SIL run without the simulator: a start pose, a three-point path, then
    periods of random readings (some near, some out of range) and counters moving forward."""
    import numpy as np

    rng = np.random.default_rng(seed)
    lines = ["P 2400 2400 0", "C 480 320 500 5", "W 3 2400 2400 8000 4000 12800 9600"]
    left = right = 0
    for _ in range(periods):
        ir = np.where(rng.random(8) < 0.5, 0, rng.integers(0, 1024, 8))
        left += int(rng.integers(0, 100))
        right += int(rng.integers(0, 100))
        lines.append("S " + " ".join(map(str, ir.tolist())) + f" {left} {right}")
    return "\n".join(lines) + "\n"


def measure_periods(fw: Firmware, directory: Path, periods: int = 200) -> tuple[int, int, float]:
    """(periods, max, mean) instructions per period of a CPU32 SIL build on a synthetic exchange."""
    count = counting(fw, directory)
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "insns.log"
        exchange = synthetic_exchange(periods)
        if fw.program == "exploration":        # the program's settings: tasks.py's defaults
            from .sim.sil_exploration import default_settings
            exchange = "X " + " ".join(map(str, default_settings())) + "\n" + exchange
        result = subprocess.run(count.command(directory / "firmware.m68k", log), input=exchange,
                                capture_output=True, text=True, timeout=120)
        if result.returncode != 0:
            raise BuildError(f"the firmware failed under qemu:\n{result.stderr}")
        n, worst, total = read_counts(log)
    return n, worst, total / max(n, 1)
