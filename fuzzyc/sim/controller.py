"""The controllers the simulator runs: always the GENERATED Python module.

"What is simulated is what gets flashed": the module text comes out of fuzzyc's own pipeline
(``build.controllers`` -> ``build.render(..., "python")``), byte-identical to ``fuzzyc compile``,
and is imported with ``build.load_python_module``.  The simulator talks to it only through the
generated interface: ``INPUTS`` / ``OUTPUTS`` (name, index, raw_lo, raw_hi, step, unit) and
``eval_raw`` (raw ints -> int16 raw outputs).  Physical values become raw with round(value / step)
(clipped to the raw range, which the module would clamp to anyway), outputs come back as raw * step.

The scenarios run the composed controllers ``navigation`` (rules/navigation.fuzzy) and
``exploration`` (rules/exploration.fuzzy); any rule base or controller with the same interface works.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from .. import build, load
from ..diagnostics import CompileError, Diagnostic, ERROR, Span, did_you_mean
from ..build import load_python_module


def generated_text(path: str | Path, name: str) -> str:
    """The generated Python source of rule base or controller ``name`` in ``path``."""
    program = load(path)
    found = build.controllers(program, [name])
    if len(found) != 1:  # a diagnostic, as for any input error (the commands print it, exit 1)
        names = [rb.name for rb in program.rulebases] + [c.name for c in program.controllers]
        raise CompileError([Diagnostic(ERROR, f"no rule base or controller named '{name}' (the scenario's "
                                              "[controller] name)", Span(program.path, 1, 1),
                                       did_you_mean(name, names))], {program.path: program.source})
    [(_, ctrl)] = found
    return build.render(ctrl, "python")[f"{name}.py"]


@functools.lru_cache(maxsize=None)
def _cached_text(path: str, name: str) -> str:
    return generated_text(path, name)


def generated_module(path: str | Path, name: str, cache: bool = True):
    """Render the generated Python of ``name`` in ``path`` and import it (a fresh module each call;
    the rendered text is cached per process unless ``cache`` is false)."""
    text = _cached_text(str(Path(path).resolve()), name) if cache else generated_text(path, name)
    return load_python_module(text, name)


def load_controller(path: str | Path, name: str):
    """The generated module of controller (or rule base) ``name`` in ``path``."""
    return generated_module(path, name)


class Controller:
    """Physical <-> raw around a generated module's eval_raw, for a batch of robots."""

    def __init__(self, module):
        self.module = module
        self.inputs = [v["name"] for v in module.INPUTS]
        self.outputs = [v["name"] for v in module.OUTPUTS]
        self.in_step = np.array([v["step"] for v in module.INPUTS], dtype=float)
        self.in_lo = np.array([v["raw_lo"] for v in module.INPUTS], dtype=np.int64)
        self.in_hi = np.array([v["raw_hi"] for v in module.INPUTS], dtype=np.int64)
        self.out_step = np.array([v["step"] for v in module.OUTPUTS], dtype=float)
        self.column = {n: i for i, n in enumerate(self.outputs)}
        self._one = [(n, float(st), int(lo), int(hi))
                     for n, st, lo, hi in zip(self.inputs, self.in_step, self.in_lo, self.in_hi)]

    def __call__(self, inputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Physical input arrays (N,) by name -> physical output arrays (N,) by name.

        One robot goes through the module's one-row path (eval_raw of shape (n_in,)), a batch
        through one batch call."""
        first = inputs[self.inputs[0]]
        if np.ndim(first) == 1 and len(first) == 1:
            raw = np.array([min(max(int(round(float(inputs[n][0]) / st)), lo), hi)
                            for n, st, lo, hi in self._one], dtype=np.int64)
            out = self.module.eval_raw(raw) * self.out_step
            return {n: out[i:i + 1] for i, n in enumerate(self.outputs)}
        X = np.stack([np.asarray(inputs[n], dtype=float) for n in self.inputs], axis=1)
        raw = np.clip(np.rint(X / self.in_step), self.in_lo, self.in_hi).astype(np.int64)
        out = self.module.eval_raw(raw[0] if len(raw) == 1 else raw)
        out = np.asarray(out).reshape(len(raw), -1) * self.out_step
        return {n: out[:, i] for i, n in enumerate(self.outputs)}
