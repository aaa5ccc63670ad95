"""The back half of the pipeline: model -> IR -> {filename: text}, and writing it.

`generate` renders every requested file in memory; `write_atomically` writes
them only once all of them exist, each through a temporary file renamed over
the old one, so a failed compile never touches the output folder and a reader
never sees half a file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from . import ir, model
from .backends import c as c_backend, python as python_backend
from .lower import lower

TARGETS = ("c", "python", "all")


def controllers(program: model.Program, names: list[str] | None, strategy: str = "auto",
                rom_budget: int | None = None) -> list[tuple[model.RuleBase, ir.Controller]]:
    chosen = [rb for rb in program.rulebases if names is None or rb.name in names]
    return [(rb, lower(rb, program.path, program.source, strategy, rom_budget)) for rb in chosen]


def render(controller: ir.Controller, target: str) -> dict[str, str]:
    files: dict[str, str] = {}
    if target in ("c", "all"):
        files.update(c_backend.render(controller))
    if target in ("python", "all"):
        files.update(python_backend.render(controller))
    return files


def write_atomically(files: dict[str, str], directory: str | Path) -> list[Path]:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in sorted(files.items()):
        target = directory / name
        mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
        handle, temporary = tempfile.mkstemp(prefix=f".{name}.", dir=directory)
        try:
            with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
            os.chmod(temporary, mode)  # mkstemp makes it private; a generated file is not
            os.replace(temporary, target)
        except BaseException:
            os.unlink(temporary)
            raise
        written.append(target)
    return written
