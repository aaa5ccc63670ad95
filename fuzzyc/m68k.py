"""The robot's CPU family: cross-compile for the CPU32 core and run under qemu.

The 68331 has a CPU32 core; Debian's m68k-linux-gnu-gcc builds for it with
-mcpu=cpu32, and qemu-m68k runs the result as an m68020 (qemu has no CPU32
model, so running proves the arithmetic, and `objdump -m m68k:cpu32` proves
that the generated object uses only CPU32 instructions).
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .backends.view import environment

GCC = "m68k-linux-gnu-gcc"
QEMU = "qemu-m68k"
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-mcpu=cpu32"]


def available() -> bool:
    return shutil.which(GCC) is not None and shutil.which(QEMU) is not None


@dataclass(frozen=True)
class ObjectFacts:
    sections: dict[str, int]  # section -> bytes
    non_cpu32_words: int  # words that do not decode as CPU32 instructions
    undefined: tuple[str, ...]  # symbols the object needs from elsewhere (libgcc, libc)
    symbols: dict[str, tuple[int, int]]  # function -> (address, size)


def compile_object(files: dict[str, str], name: str, directory: Path) -> Path:
    for filename, text in files.items():
        (directory / filename).write_text(text, encoding="utf-8")
    obj = directory / f"{name}.m68k.o"
    _run([GCC, *FLAGS, "-c", str(directory / f"{name}.c"), "-o", str(obj)])
    return obj


def facts(obj: Path) -> ObjectFacts:
    sizes = {}
    for line in _run(["m68k-linux-gnu-size", "-A", str(obj)]).splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    disassembly = _run(["m68k-linux-gnu-objdump", "-d", "-m", "m68k:cpu32", str(obj)])
    bad = sum(1 for line in disassembly.splitlines() if "\t.short" in line)
    undefined = tuple(line.split()[-1] for line in _run(["m68k-linux-gnu-nm", "-u", str(obj)]).splitlines()
                      if line.strip())
    symbols = {}
    for line in _run(["m68k-linux-gnu-nm", "-S", "--defined-only", str(obj)]).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tT":
            symbols[parts[3]] = (int(parts[0], 16), int(parts[1], 16))
    return ObjectFacts(sizes, bad, undefined, symbols)


def build_driver(files: dict[str, str], name: str, n_in: int, n_out: int, directory: Path) -> Path:
    compile_object(files, name, directory)
    header = files[f"{name}.h"]
    function = f"{name}_step" if f"void {name}_step(" in header else f"{name}_eval"
    driver = directory / f"{name}_driver.c"
    driver.write_text(environment().get_template("c/driver.c.j2").render(
        name=name, function=function, n_in=n_in, n_out=n_out))
    binary = directory / f"{name}.m68k"
    sources = sorted(str(directory / f) for f in files if f.endswith(".c"))
    _run([GCC, "-std=c99", "-O2", "-mcpu=cpu32", "-static", "-I", str(directory), "-o", str(binary),
          str(driver), *sources])
    return binary


def run_points(files: dict[str, str], name: str, raw: np.ndarray, directory: Path) -> np.ndarray:
    """Raw outputs computed on the emulated CPU for each row of raw inputs."""
    n_in = raw.shape[1]
    header = files[f"{name}.h"]
    n_out = int(next(line.split()[-1] for line in header.splitlines()
                     if line.startswith(f"#define {name.upper()}_N_OUT ")))
    binary = build_driver(files, name, n_in, n_out, directory)
    text = f"{len(raw)}\n" + "\n".join(" ".join(map(str, row)) for row in raw.tolist()) + "\n"
    result = subprocess.run([QEMU, "-cpu", "m68020", str(binary)], input=text, capture_output=True, text=True,
                            check=True)
    return np.array([[int(v) for v in line.split()] for line in result.stdout.splitlines()], dtype=np.int16)


def _run(command: list[str]) -> str:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{result.stderr}")
    return result.stdout
