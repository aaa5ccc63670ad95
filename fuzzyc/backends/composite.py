"""A composite controller's IR -> its own C and Python, plus its rule bases' files.

The rule bases are rendered by the ordinary backends, so their files are the
same bytes as when their own .fuzzy files are compiled; the controller's C
calls them, the controller's Python embeds their modules.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import ir
from . import c as c_backend, python as python_backend
from .c import _variables
from .view import environment


@dataclass(frozen=True)
class _Table:
    id: int
    label: str
    stage: ir.Stage


def _view(c: ir.Composite) -> dict:
    tables, table_of = [], {}
    for index, stage in enumerate(c.stages):
        if stage.kind == "table":
            names = " ".join(c.outputs[t - c.output_slot].name for t in stage.targets)
            table_of[index] = len(tables)
            tables.append(_Table(len(tables), f"wheel table of {names}", stage))
    return dict(c=c, P=c.name.upper(), variables=_variables(c), tables=tables, table_of=table_of,
                n_slots=c.output_slot + len(c.outputs))


def render_c(c: ir.Composite) -> dict[str, str]:
    env = environment()
    view = _view(c)
    files = {
        f"{c.name}.h": env.get_template("c/composite_header.h.j2").render(**view),
        f"{c.name}.c": env.get_template("c/composite.c.j2").render(**view),
    }
    for part in c.parts:
        files.update(c_backend.render(part))
    return files


def render_python(c: ir.Composite) -> dict[str, str]:
    sources = [python_backend.render(part)[f"{part.name}.py"] for part in c.parts]
    text = environment().get_template("python/composite.py.j2").render(part_sources=sources, **_view(c))
    return {f"{c.name}.py": text}
