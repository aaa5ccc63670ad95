"""The equivalence harness: C (through cffi) and Python agree bit for bit.

Both backends are generated from the same IR, built in a temporary folder and
run on the same raw input points: every rule's prototype point, the universe
bounds and out-of-range values, every term breakpoint and its neighbours, the
whole raw grid when it is small, and seeded random points.  Any difference is
a mismatch.  The report also measures both against the reference engine,
which is exact, and lists the rules whose prototype point does not give
their own consequent because overlapping rules fire there too.
"""

from __future__ import annotations

import importlib.util
import subprocess
import tempfile
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Callable

import numpy as np

from . import ir, model, terms
from .build import load_python_module, render
from .lower_fuzzify import TABLE_TOLERANCE
from .lower_grid import _raw_bounds, _step
from .lower_maxima import MAXIMA
from .reference import ControllerEngine, ReferenceEngine, discrete_resolution

GRID_LIMIT = 1 << 22
STRICT_FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]


@dataclass
class OutputError:
    name: str
    unit: str | None
    max_error: float  # output units
    mean_error: float
    max_percent: float  # of the output's range
    mean_percent: float
    hanging: int = 0  # points measured against strengths rounded to 2^-11, or bisectors to 2^-11 (see accuracy)
    # the worst point: its inputs (name, value), the compiled and the exact output there, and its
    # strongest rule's strength
    worst: tuple[tuple[str, float], ...] = ()
    compiled: float = float("nan")
    exact: float = float("nan")
    strongest: float = float("nan")


@dataclass
class Report:
    name: str
    strategy: str
    points: int
    mismatches: list[tuple[list[int], list[int], list[int]]]  # (input, C, Python), first ones
    mismatch_count: int
    errors: list[OutputError]
    overlapped: list[tuple[int, list[int]]]  # (rule line, lines of the other rules that fire there)
    m68k_points: int = 0
    m68k_mismatches: int = 0
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.mismatch_count == 0 and self.m68k_mismatches == 0


# ---------------------------------------------------------------- building


def entry_point(files: dict[str, str], name: str) -> str:
    """The batch function of a rule base (NAME_eval_batch) or a controller (NAME_step_batch)."""
    return f"{name}_step_batch" if f"void {name}_step_batch(" in files[f"{name}.h"] else f"{name}_eval_batch"


def build_c(files: dict[str, str], name: str, n_out: int, directory: Path):
    """Compile the generated C with cffi; returns a batch function raw -> raw."""
    import cffi

    for filename, text in files.items():
        (directory / filename).write_text(text, encoding="utf-8")
    sources = sorted(str(directory / f) for f in files if f.endswith(".c"))
    for source in sources:
        check = subprocess.run(["cc", *STRICT_FLAGS, "-O2", "-c", source, "-o", str(directory / "strict.o")],
                               capture_output=True, text=True)
        if check.returncode != 0:
            raise RuntimeError(f"generated C does not compile warning-free:\n{check.stderr}")
    entry = entry_point(files, name)
    ffi = cffi.FFI()
    ffi.cdef(f"void {entry}(const int16_t *in, int16_t *out, int32_t count);")
    module_name = f"_fuzzyc_{name}"
    ffi.set_source(module_name, f'#include "{name}.h"', sources=sources, include_dirs=[str(directory)],
                   extra_compile_args=["-std=c99", "-O2"])
    library_path = ffi.compile(tmpdir=str(directory), verbose=False)
    spec = importlib.util.spec_from_file_location(module_name, library_path)
    extension = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(extension)
    batch = getattr(extension.lib, entry)

    def evaluate(raw: np.ndarray) -> np.ndarray:
        raw = np.ascontiguousarray(raw, dtype=np.int16)
        out = np.empty((len(raw), n_out), dtype=np.int16)
        batch(extension.ffi.cast("const int16_t *", raw.ctypes.data),
              extension.ffi.cast("int16_t *", out.ctypes.data), len(raw))
        return out

    return evaluate


# ---------------------------------------------------------------- points


def _raw(var: model.Variable, value: float) -> int:
    return int(round(value / float(_step(var))))


def prototype_points(rb: model.RuleBase, per_rule: int = 4096) -> list[tuple[model.Rule, list[list[int]]]]:
    """Per rule: its antecedent terms at their peaks, each other input at every peak
    (at most `per_rule` of those combinations, spread evenly)."""
    peaks = {var.name: {t.name: _raw(var, t.peak) for t in var.terms} for var in rb.inputs}  # once: a table
    every = [sorted(set(peaks[var.name].values())) or list(_raw_bounds(var)) for var in rb.inputs]
    result = []
    for rule in rb.rules:
        conditions = rule.conditions or {}
        axes = [[peaks[var.name][conditions[var.name]]] if var.name in conditions else every[i]
                for i, var in enumerate(rb.inputs)]
        rows = [list(p) for p in product(*axes)]
        result.append((rule, rows[::max(1, len(rows) // per_rule)][:per_rule]))
    return result


def special_values(var: model.Variable) -> list[int]:
    lo, hi = _raw_bounds(var)
    values = {lo, hi, lo - 1, hi + 1, -32768, 32767, lo + 1, hi - 1}
    step = float(_step(var))
    for t in var.terms:
        for x in terms.corners(t.shape, t.params):
            b = x / step
            values.update({int(np.floor(b)) - 1, int(np.floor(b)), int(np.ceil(b)), int(np.ceil(b)) + 1})
    return sorted(v for v in values if -32768 <= v <= 32767)


def points(rb: model.RuleBase | model.Controller, samples: int, seed: int, grid_limit: int = GRID_LIMIT,
           per_rule: int = 4096) -> np.ndarray:
    """Raw input rows to check: prototypes, special values, the whole raw grid
    when it has at most `grid_limit` points, random."""
    rng = np.random.default_rng(seed)
    specials = [special_values(v) for v in rb.inputs]
    if isinstance(rb, model.Controller):
        names = [v.name for v in rb.inputs]
        rows = []
        for part in rb.rulebases:  # each part's prototypes, the other inputs at special values
            columns = [names.index(v.name) for v in part.inputs]
            for _, proto in prototype_points(part, per_rule):
                for row in proto:
                    full = [int(rng.choice(s)) for s in specials]
                    for c, v in zip(columns, row):
                        full[c] = v
                    rows.append(full)
    else:
        rows = [row for _, proto in prototype_points(rb, per_rule) for row in proto]
    for i, values in enumerate(specials):
        for v in values:  # each special value with the other inputs at random special values
            for _ in range(4):
                row = [int(rng.choice(s)) for s in specials]
                row[i] = v
                rows.append(row)
    bounds = [_raw_bounds(v) for v in rb.inputs]
    if np.prod([hi - lo + 1 for lo, hi in bounds], dtype=float) <= grid_limit:
        grid = np.stack(np.meshgrid(*[np.arange(lo, hi + 1) for lo, hi in bounds], indexing="ij"), -1)
        rows.extend(grid.reshape(-1, len(bounds)).tolist())
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    random = rng.integers(lo, hi + 1, size=(samples, len(bounds)))
    return np.concatenate([np.array(rows, dtype=np.int64).reshape(-1, len(bounds)), random]).astype(np.int64)


# ---------------------------------------------------------------- checking


def accuracy(rb: model.RuleBase, raw_in: np.ndarray, raw_out: np.ndarray) -> list[OutputError]:
    """Error of fixed-point outputs against the reference engine, at the same inputs.

    Each input is raw * num / den, one rounding (not raw * float(step), two): a raw
    value on a term's corner given in decimals is then that corner's float exactly,
    where a discontinuous norm (drastic_product, nilpotent_minimum) tests a degree
    for 1 or a sum of degrees against 1."""
    steps = [_step(v) for v in rb.inputs]
    numerators = np.array([s.numerator for s in steps], dtype=np.int64)
    denominators = np.array([s.denominator for s in steps], dtype=np.int64)
    steps_out = np.array([float(_step(v)) for v in rb.outputs])
    engine = ControllerEngine(rb) if isinstance(rb, model.Controller) else ReferenceEngine(rb)
    physical = (raw_in * numerators) / denominators
    exact = engine.evaluate(physical)
    error = np.abs(raw_out * steps_out - exact)
    hanging = np.zeros(error.shape, dtype=bool)
    # (only the rows more than one output step off can change, so only those are evaluated again)
    far = np.nonzero((error > steps_out).any(axis=1))[0]
    if isinstance(rb, model.RuleBase) and len(far):
        # where the exact answer hangs on a difference of strengths below the degree
        # tables' resolution (lower_fuzzify.TABLE_TOLERANCE, 2^-11: a rule firing at 1e-4
        # instead of not at all, two maxima of a mean of maxima 1e-4 apart), no
        # compiled degree can resolve it: there the error is taken against the
        # reference with its strengths rounded to that resolution, and counted
        rounded = np.abs(raw_out[far] * steps_out - engine.evaluate(physical[far], quantum=TABLE_TOLERANCE))
        hanging[far] = rounded < error[far] - steps_out  # (counted where that changes it by more than a step)
        error[far] = np.minimum(error[far], rounded)
        for j, var in enumerate(rb.outputs):
            method = rb.inference_for(var).defuzzify
            rows = far[error[far, j] > steps_out[j]]
            if not len(rows) or (method != "bisector" and method not in MAXIMA):
                continue
            at = raw_out[rows, j] * steps_out[j]
            if method == "bisector":
                # a bisector that splits the exact set's area in halves to within that
                # resolution is one: where half the area lies in one of two far pieces to
                # 1e-4, the exact bisector jumps between them for a change that small
                found = np.abs(engine.area_fraction(physical[rows], j, at) - 0.5) <= TABLE_TOLERANCE
                hanging[rows[found], j] = True
                error[rows[found], j] = 0.0
                continue
            # the maxima the same way: a compiled smallest or largest of maxima within half
            # that resolution of the exact set's top, where the set falls beyond it, is the
            # exact one of a set changed by at most the resolution, and a compiled mean of
            # maxima is measured also against the means of the set raised to its top where it
            # is within 2^-15 .. 2^-11 of it (ReferenceEngine.maxima_band)
            gap, means = engine.maxima_band(physical[rows], j, at, _BANDS, steps_out[j] / 2)
            if method == "mean_of_maxima":
                banded = np.nanmin(np.abs(means - at[:, None]), axis=1, initial=np.inf)
                found = banded < error[rows, j] - steps_out[j]
                error[rows[found], j] = banded[found]
            else:
                found = gap <= TABLE_TOLERANCE / 2
                error[rows[found], j] = 0.0
            hanging[rows[found], j] = True
    result = []
    for j, var in enumerate(rb.outputs):
        width = var.hi - var.lo
        k = int(error[:, j].argmax())
        strongest = float(engine.firing(physical[k:k + 1]).max(initial=0.0)) if isinstance(rb, model.RuleBase) \
            else float("nan")
        result.append(OutputError(var.name, var.unit, float(error[:, j].max()), float(error[:, j].mean()),
                                  float(100 * error[:, j].max() / width), float(100 * error[:, j].mean() / width),
                                  int(hanging[:, j].sum()),
                                  tuple((v.name, float(x)) for v, x in zip(rb.inputs, physical[k])),
                                  float(raw_out[k, j] * steps_out[j]), float(exact[k, j]), strongest))
    return result


_BANDS = tuple(TABLE_TOLERANCE / 2 ** k for k in range(5))  # 2^-11 .. 2^-15: the depths of accuracy's raised tops


MEASURE_GRID_LIMIT = 1 << 12  # compile's check: the raw grid only when it is this small
MEASURE_PER_RULE = 16  # compile's check: prototype points per rule
DISCRETE_SAMPLES = 1000  # compile's check: random points where the reference integrates by 10^4 midpoints


def measure(rb: model.RuleBase | model.Controller, controller: ir.Controller | ir.Composite, samples: int = 4000,
            seed: int = 0) -> tuple[int, list[OutputError]]:
    """(points, error per output) of the generated Python module against the
    reference engine: what `compile` checks against --max-error.  The points are
    verify's (prototypes, breakpoints and their neighbours, bounds, random), so
    C, which verify proves equal to Python, has the same error."""
    files = render(controller, "python")
    python = load_python_module(files[f"{controller.name}.py"], controller.name)
    per_rule = MEASURE_PER_RULE
    if isinstance(rb, model.RuleBase) and any(discrete_resolution(v, rb.inference_for(v)) for v in rb.outputs):
        samples, per_rule = min(samples, DISCRETE_SAMPLES), per_rule // 4  # the reference: 10^4 points a row
    raw = np.clip(points(rb, samples, seed, MEASURE_GRID_LIMIT, per_rule), -32768, 32767)
    if not len(raw):
        return 0, []
    return len(raw), accuracy(rb, raw, python.eval_raw(raw))


def overlapped_rules(rb: model.RuleBase) -> list[tuple[int, list[int]]]:
    """Rules at whose prototype points (any of them, don't-cares at every peak)
    other rules with different consequents fire too, so that the output there
    is not the rule's own consequent."""
    engine = ReferenceEngine(rb)
    steps = np.array([float(_step(v)) for v in rb.inputs])
    found = []
    for index, (rule, rows) in enumerate(prototype_points(rb)):
        fired = engine.firing(np.array(rows, dtype=float) * steps).max(axis=0)
        others = [rb.rules[k].line for k in np.nonzero(fired > 0)[0]
                  if k != index and rb.rules[k].concludes_otherwise(rule)]
        if others:
            found.append((rule.line, others))
    return found


def stages(m68k: bool = False) -> tuple[str, ...]:
    """The names of `verify`'s stages, in the order it begins them (for a progress bar)."""
    return ("points", "build C", "run C and Python", "reference engine", "overlapping rules") + (
        ("CPU32 under qemu",) if m68k else ())


def verify(program: model.Program, rb: model.RuleBase | model.Controller, controller: ir.Controller | ir.Composite,
           samples: int = 100_000, seed: int = 0, m68k: bool = False, grid_limit: int = GRID_LIMIT,
           stage: Callable[[str], None] = lambda name: None) -> Report:
    """Prove C == Python on `points`; `stage(name)` is called as each of `stages(m68k)` begins."""
    files = render(controller, "all")
    python = load_python_module(files[f"{controller.name}.py"], controller.name)
    stage("points")
    raw_in = points(rb, samples, seed, grid_limit)
    if isinstance(rb, model.Controller) and not len(raw_in):
        raw_in = np.zeros((0, len(rb.inputs)), dtype=np.int64)
    with tempfile.TemporaryDirectory(prefix="fuzzyc-verify-") as tmp:
        stage("build C")
        c_eval = build_c(files, controller.name, len(controller.outputs), Path(tmp))
        stage("run C and Python")
        from_c = c_eval(np.clip(raw_in, -32768, 32767))
        from_python = python.eval_raw(raw_in)
        # the one-row path of the Python module is checked on a slice
        single = np.array([python.eval_raw(row) for row in raw_in[:2000]])
        differ = np.nonzero((from_c != from_python).any(axis=1) | np.pad(
            (single != from_python[:2000]).any(axis=1), (0, len(raw_in) - min(2000, len(raw_in)))))[0]
        stage("reference engine")
        errors = accuracy(rb, np.clip(raw_in, -32768, 32767), from_c)
        stage("overlapping rules")
        report = Report(
            name=controller.name, strategy=controller.strategy, points=len(raw_in),
            mismatches=[(raw_in[k].tolist(), from_c[k].tolist(), from_python[k].tolist()) for k in differ[:10]],
            mismatch_count=len(differ), errors=errors,
            overlapped=overlapped_rules(rb) if isinstance(rb, model.RuleBase) else [],
        )
        if m68k:
            from .m68k import run_points

            stage("CPU32 under qemu")
            on_target = run_points(files, controller.name, np.clip(raw_in, -32768, 32767), Path(tmp))
            report.m68k_points = len(raw_in)
            report.m68k_mismatches = int((on_target != from_c).any(axis=1).sum())
    return report


def error_line(e: OutputError) -> str:
    """One output's line of the error reports (`verify`, `compile --report`): its largest and
    mean error, the points measured at the degrees' resolution (see accuracy), and where the
    error is largest."""
    unit = f" {e.unit}" if e.unit else ""
    hang = f"; {e.hanging} points hang on sub-resolution differences" if e.hanging else ""
    return (f"    {e.name:<10} max {e.max_error:.4g}{unit} ({e.max_percent:.3f}% of range), "
            f"mean {e.mean_error:.3g}{unit} ({e.mean_percent:.4f}%){hang}"
            + (f"; worst at {worst_point(e)}" if e.max_error > 0 else ""))


def worst_point(error: OutputError) -> str:
    """The inputs of the output's worst point, as `name = value, ...`."""
    return ", ".join(f"{name} = {value:.6g}" for name, value in error.worst)


def render_report(report: Report) -> str:
    what = "controller" if report.strategy == "composite" else "rule base"
    lines = [f"{what} {report.name} ({report.strategy} strategy): {report.points} points checked",
             f"  C and Python mismatches: {report.mismatch_count}"]
    for raw, c_out, py_out in report.mismatches:
        lines.append(f"    inputs {raw}: C {c_out}, Python {py_out}")
    if report.m68k_points:
        lines.append(f"  CPU32 (qemu) against host C: {report.m68k_mismatches} mismatches in {report.m68k_points} points")
    lines.append("  error against the reference engine:")
    lines.extend(error_line(e) for e in report.errors)
    if report.strategy == "composite":
        pass  # its rule bases' overlaps are reported when their own files are verified
    elif report.overlapped:
        lines.append(f"  rules whose prototype point does not give their own consequent alone "
                     f"({len(report.overlapped)}):")
        for line, others in report.overlapped[:20]:
            lines.append(f"    line {line}: rules on lines {', '.join(map(str, others))} fire there too")
    else:
        lines.append("  every rule's prototype point fires that rule alone (or rules that agree with it)")
    lines.append("  verdict: " + ("agree bit for bit" if report.ok else "MISMATCH"))
    return "\n".join(lines)
