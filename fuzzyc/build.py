"""The back half of the pipeline: model -> IR -> {filename: text}, and writing it.

`controllers` lowers the chosen rule bases and controllers, `render` renders every
requested file in memory (`load_python_module` imports the generated Python from its
text); `write_atomically` writes them only once all of them exist, each through a
temporary file renamed over the old one, so a failed compile never touches the output
folder and a reader never sees half a file.
"""

from __future__ import annotations

import os
import tempfile
import types
from pathlib import Path

from . import ir, model
from .backends import c as c_backend, composite as composite_backend, python as python_backend
from .diagnostics import ERROR, CompileError, Diagnostic, Span
from .lower import lower
from .lower_compose import lower_controller

TARGETS = ("c", "python", "all")


def controllers(program: model.Program, names: list[str] | None, strategy: str = "auto",
                rom_budget: int | None = None):
    """(model, IR) of each rule base and controller of the file (or of those named)."""
    chosen = [rb for rb in program.rulebases if names is None or rb.name in names]
    for rb in chosen:
        if not rb.outputs:
            raise CompileError([Diagnostic(ERROR, f"rule base '{rb.name}' has no output variable: nothing to compile",
                                           Span(program.path, rb.line, 1))], {program.path: program.source})
    built = [(rb, lower(rb, program.path, program.source, strategy, rom_budget)) for rb in chosen]
    sources = dict(program.sources) or {program.path: program.source}
    for controller in program.controllers:
        if names is None or controller.name in names:
            built.append((controller, lower_controller(controller, program.path, sources, strategy, rom_budget)))
    return built


def render(controller: ir.Controller | ir.Composite, target: str) -> dict[str, str]:
    composite = isinstance(controller, ir.Composite)
    files: dict[str, str] = {}
    if target in ("c", "all"):
        files.update(composite_backend.render_c(controller) if composite else c_backend.render(controller))
    if target in ("python", "all"):
        files.update(composite_backend.render_python(controller) if composite
                     else python_backend.render(controller))
    return files


def load_python_module(text: str, name: str) -> types.ModuleType:
    """Import generated Python source text as a module (not added to sys.modules): what the
    simulator runs and `verify` checks."""
    module = types.ModuleType(name)
    exec(compile(text, f"<generated {name}.py>", "exec"), module.__dict__)
    return module


def write_atomically(files: dict[str, str], directory: str | Path) -> list[Path]:
    """Write every file or none: each to a temporary file in the folder first, and only when all
    are written, each renamed over the old one.  A folder that cannot be made or written to is a
    `CompileError` that names it and says why."""
    directory = Path(directory)
    pending: list[tuple[str, Path]] = []
    try:
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise _unwritable(directory, "cannot create the output folder", error) from None
        for name, text in sorted(files.items()):
            target = directory / name
            if target.is_dir():  # found now, before anything is written, not at the rename
                raise CompileError([Diagnostic(ERROR, "is a folder; cannot write the file over it",
                                               Span(str(target), 0, 0))])
            mode = target.stat().st_mode & 0o777 if target.exists() else 0o644
            try:
                handle, temporary = tempfile.mkstemp(prefix=f".{name}.", dir=directory)
            except OSError as error:
                raise _unwritable(directory, "cannot write in the output folder", error) from None
            pending.append((temporary, target))
            with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
            os.chmod(temporary, mode)  # mkstemp makes it private; a generated file is not
        for temporary, target in pending:
            os.replace(temporary, target)
    except BaseException:
        for temporary, _ in pending:
            if os.path.exists(temporary):
                os.unlink(temporary)
        raise
    return [target for _, target in pending]


def _unwritable(path: Path, what: str, error: OSError) -> CompileError:
    return CompileError([Diagnostic(ERROR, f"{what}: {error.strerror or error}", Span(str(path), 0, 0))])
