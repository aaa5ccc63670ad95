"""Conformance with fuzzylite's example suite (pyfuzzylite's examples/*.fll and .fld).

    python bench/conformance.py            # every example, one table, counts by reason
    python bench/conformance.py --quick    # at most 200 .fld rows an example

Method
------
For every `.fll` under pyfuzzylite's `examples/` (mamdani/, takagi_sugeno/ and the
others), `fuzzyc.interop.import_fll` imports it; an example that does not import is
listed with the first construct that stopped it (the importer's diagnostic) and
counted under a short reason.  An imported one is checked by `fuzzyc.loads` and
evaluated by fuzzyc's exact reference engine on the `.fld` input columns; its
outputs are compared with the `.fld` output columns (the values fuzzylite
computed): the max abs error relative to each output's range, over all outputs.
Rows where fuzzylite's output is NaN or infinite (no rule fired and the
example's default is nan, which fuzzyc cannot represent: it uses the output's
fallback; a Tsukamoto sigmoid inverted at degree 1) are left out
and counted ("nan"), and so are rows where an output with `lock-previous: true`
held the previous row's value because none of its rules fired (also in "nan":
fuzzyc's controllers keep no state; found by running pyfuzzylite with
lock-previous off, where those rows give NaN).  fuzzyc holds every output in its
universe; where fuzzylite's value lies beyond it (the inverse of a Tsukamoto
term reaches beyond the range, as may a formula), the row is compared with that
value clamped into the universe, which is what fuzzylite computes with
`lock-range: true`, and counted ("N rows beyond the range").  Tolerance: 1e-4 of
the output range ("within 1e-4").

fuzzylite's Centroid, Bisector and MeanOfMaximum sample the output set at N
midpoints (N = 1000, pyfuzzylite 8's default, unless the .fll says otherwise;
the .fld files were computed so).  The importer keeps N as `resolution = N`, and
fuzzyc's reference engine then applies the same midpoint rule, so an imported
Mamdani example agrees to the precision the .fld prints (about 1e-9).  The
table also gives the error against pyfuzzylite itself run on the same inputs
with the resolution raised to 10^4 ("vs fl@1e4"): the size of fuzzylite's own
discretisation error at N.  Nothing is tuned to make a row match.

The tolerance is taken relative to the output range the .fll declares.  Where
fuzzylite does not lock an output's range and its Constant or Linear terms reach
beyond it (MATLAB's Sugeno examples), the importer widens the fuzzyc universe to
hold them (fuzzyc keeps every term inside its universe); the comparison still
uses the declared range, unless that range is empty (juggler: 0 .. 0).

Then every matched example is compiled (`fuzzyc.build.controllers`, strategy
auto: the rules strategy where it applies, else a control surface) and checked
by `fuzzyc.verify` as `fuzzyc verify` does, on its prototype points, special
values and `VERIFY_SAMPLES` random raw inputs: the C (built with the strict
flags, loaded through cffi) and the Python module must agree on every point, and
the table gives the fixed-point error against the reference engine (max over
outputs, percent of the fuzzyc universe).
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import fuzzyc  # noqa: E402
from fuzzyc.interop import import_fll  # noqa: E402
from fuzzyc.progress import progress  # noqa: E402
from fuzzyc.interop._common import valid_name  # noqa: E402
from fuzzyc.reference import ReferenceEngine  # noqa: E402

TOLERANCE = 1e-4
HIGH_RESOLUTION = 10_000
VERIFY_SAMPLES = 20_000
VERIFY_GRID = 1 << 20  # raw grids up to this many points are checked whole


@dataclass
class Row:
    example: str
    imported: bool
    reason: str | None = None  # the importer's first diagnostic
    error: float | None = None  # max |fuzzyc - fld| / range
    rows: int = 0
    nan_rows: int = 0
    held_rows: int = 0  # fuzzylite's lock-previous held the row before's value (no rule fired)
    clamped_rows: int = 0  # fuzzylite's value beyond the output's universe: compared clamped into it
    resolution: str = "-"
    error_high: float | None = None  # max |fuzzyc - pyfuzzylite at HIGH_RESOLUTION| / range
    crash: str | None = None  # anything but a CompileError: a bug
    strategy: str | None = None  # of the compiled controller (matched examples)
    points: int = 0  # checked by verify
    mismatches: int | None = None  # C against Python
    fixed_error: float | None = None  # max fixed-point error, percent of the universe
    fixed_mean: float | None = None  # its mean over the points verify checked (max over outputs)
    compile_reason: str | None = None  # why it did not compile

    @property
    def verified(self) -> bool:
        return self.mismatches == 0

    @property
    def matched(self) -> bool:
        return self.error is not None and self.error <= TOLERANCE


def examples_dir() -> Path:
    import fuzzylite

    return Path(os.path.dirname(fuzzylite.__file__)) / "examples"


def reason_key(message: str) -> str:
    """A short, countable reason from an importer's diagnostic."""
    m = re.search(r"uses (\w+), which fuzzyc does not support yet", message)
    if m:
        return f"term {m.group(1)}"
    m = re.search(r"FLL (\w+) (\w+)(?: \w+)? is not supported", message)
    if m:
        return f"{m.group(1)} {m.group(2)}"
    m = re.search(r"fuzzyc has one (\w+) per rule base", message)
    if m:
        return f"outputs need different {m.group(1)} (hybrid engine)"
    if "point list with intermediate degrees" in message:
        return "Discrete term that is not a triangle/trapezoid"
    if "hedge" in message:
        return "hedge"
    return message


def read_fld(path: Path) -> tuple[list[str], np.ndarray]:
    lines = [line for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]
    header = lines[0].split()
    data = np.array([[float(x) for x in line.split()] for line in lines[1:]])
    return header, data


def pyfuzzylite_outputs(fll: str, names_in, names_out, x: np.ndarray, resolution: int | None,
                        unlock: bool = False) -> np.ndarray:
    """pyfuzzylite's outputs on the rows of x, at `resolution` (None: the file's);
    `unlock`: without lock-previous (an output with no rule firing is then nan)."""
    import fuzzylite as fl

    engine = fl.FllImporter().from_string(fll)
    for ov in engine.output_variables:
        if resolution is not None and hasattr(ov.defuzzifier, "resolution"):
            ov.defuzzifier.resolution = resolution
        if unlock:
            ov.lock_previous = False
    out = np.empty((len(x), len(names_out)))
    for start in range(0, len(x), 256):
        for i, name in enumerate(names_in):
            engine.input_variable(name).value = x[start:start + 256, i]
        engine.process()
        for j, name in enumerate(names_out):
            out[start:start + 256, j] = engine.output_variable(name).value
    return out


def declared_spans(fll: str, names_out: list[str], model_spans: np.ndarray) -> np.ndarray:
    """The output ranges the .fll declares (the model's where a declared range is empty)."""
    import fuzzylite as fl

    engine = fl.FllImporter().from_string(fll)
    declared = {valid_name(v.name): v.maximum - v.minimum for v in engine.output_variables}
    return np.array([declared[n] if declared[n] > 0 else s for n, s in zip(names_out, model_spans)])


def compile_and_verify(row: Row, program, samples: int, grid_limit: int) -> None:
    """Compile the example as `fuzzyc compile` does and run `fuzzyc verify`'s check."""
    from fuzzyc import build, verify

    try:
        [(rb, controller)] = build.controllers(program, None)
    except fuzzyc.CompileError as error:
        row.compile_reason = error.diagnostics[0].message
        return
    try:
        report = verify.verify(program, rb, controller, samples=samples, grid_limit=grid_limit)
    except RuntimeError as error:  # the generated C did not build: a bug, shown in the table
        row.strategy, row.compile_reason = controller.strategy, str(error).splitlines()[0]
        row.crash = str(error)
        return
    row.strategy, row.points, row.mismatches = controller.strategy, report.points, report.mismatch_count
    row.fixed_error = max(e.max_percent for e in report.errors)
    row.fixed_mean = max(e.mean_percent for e in report.errors)


def check(path: Path, base: Path, max_rows: int | None = None, samples: int | None = VERIFY_SAMPLES,
          grid_limit: int = VERIFY_GRID, high: bool = True) -> Row:
    name = str(path.relative_to(base))
    text = path.read_text()
    try:
        source = import_fll(text, str(path))
    except fuzzyc.CompileError as error:
        errors = [d for d in error.diagnostics if d.severity == "error"] or error.diagnostics
        return Row(name, False, reason=errors[0].message)
    except Exception as error:  # a bug in the importer: report it, never hide it
        return Row(name, False, reason=f"importer crashed: {error!r}", crash=repr(error))
    program = fuzzyc.loads(source, f"{path}.fuzzy")
    rb = program.rulebases[0]
    fld = path.with_suffix(".fld")
    row = Row(name, True)
    resolutions = sorted(set(re.findall(r"defuzzifier:\s*(?:Centroid|Bisector|MeanOfMaximum|SmallestOfMaximum|"
                                        r"LargestOfMaximum)\s*(\d*)", text)))
    row.resolution = ",".join(r or "1000" for r in resolutions) or "-"
    if not fld.exists():
        row.reason = "no .fld data"
        return row
    header, data = read_fld(fld)
    if max_rows:
        data = data[:max_rows]
    names_in = [v.name for v in rb.inputs]
    names_out = [v.name for v in rb.outputs]
    fll_names = {valid_name(h): h for h in header}
    col = {valid_name(h): i for i, h in enumerate(header)}
    x = data[:, [col[n] for n in names_in]]
    expected = data[:, [col[n] for n in names_out]]
    got = ReferenceEngine(rb).evaluate(x)
    # fuzzyc holds every output in its universe (fuzzylite's lock-range); where fuzzylite's
    # value lies beyond it (a Tsukamoto inverse, a formula), compare with it clamped
    lo, hi = np.array([v.lo for v in rb.outputs]), np.array([v.hi for v in rb.outputs])
    beyond = np.isfinite(expected) & ((expected < lo) | (expected > hi))
    row.clamped_rows = int(beyond.any(axis=1).sum())
    expected = np.where(beyond, np.clip(expected, lo, hi), expected)
    span = declared_spans(text, names_out, np.array([v.hi - v.lo for v in rb.outputs]))
    finite = np.all(np.isfinite(expected), axis=1)
    if re.search(r"lock-previous:\s*true", text):  # rows holding an earlier row's value are left out
        own = pyfuzzylite_outputs(text, [fll_names[n] for n in names_in], [fll_names[n] for n in names_out], x,
                                  None, unlock=True)
        row.held_rows = int((finite & ~np.all(np.isfinite(own), axis=1)).sum())
        finite &= np.all(np.isfinite(own), axis=1)
    row.rows, row.nan_rows = int(finite.sum()), int((~finite).sum()) - row.held_rows
    if finite.any():
        row.error = float(np.max(np.abs(got[finite] - expected[finite]) / span))
    if resolutions and high:
        at_high = pyfuzzylite_outputs(text, [fll_names[n] for n in names_in], [fll_names[n] for n in names_out], x,
                                      HIGH_RESOLUTION)
        ok = np.all(np.isfinite(at_high), axis=1)
        if ok.any():
            row.error_high = float(np.max(np.abs(got[ok] - at_high[ok]) / span))
    if row.matched and samples is not None:
        compile_and_verify(row, program, samples, grid_limit)
    return row


def run(max_rows: int | None = None, samples: int | None = VERIFY_SAMPLES, grid_limit: int = VERIFY_GRID,
        quiet: bool = False, high: bool = True) -> list[Row]:
    """Every example; `samples` random points for verify (None: do not compile),
    and the whole raw input grid where it has at most `grid_limit` points; with
    `high`, each example with a resolution against pyfuzzylite at HIGH_RESOLUTION too
    (the table's `vs fl@1e4`).  A progress bar of the examples on a terminal unless `quiet`."""
    base = examples_dir()
    examples = progress(sorted(base.rglob("*.fll")), desc="conformance", unit="example", quiet=quiet)
    return [check(p, base, max_rows, samples, grid_limit, high) for p in examples]


def table(rows: list[Row]) -> str:
    out = [f"{'example':44} {'status':10} {'max err/range':>13} {'<=1e-4':6} {'fl res':>6} {'vs fl@1e4':>9} "
           f"{'rows':>5} {'nan':>4}  {'compiled':8} {'C=Py':>5} {'fixed err % max/mean':>20}  reason (first unsupported "
           "construct)"]
    for r in rows:
        if not r.imported:
            out.append(f"{r.example:44} {'unsupported':10} {'':>13} {'':6} {'':>6} {'':>9} {'':>5} {'':>4}  "
                       f"{'':8} {'':>5} {'':>20}  {r.reason}")
            continue
        status = "matched" if r.matched else ("no data" if r.error is None else "differs")
        err = f"{r.error:.3g}" if r.error is not None else "-"
        high = f"{r.error_high:.2g}" if r.error_high is not None else "-"
        compiled = r.strategy or ("no" if r.compile_reason else "-")
        same = "-" if r.mismatches is None else ("yes" if r.mismatches == 0 else f"{r.mismatches}")
        fixed = f"{r.fixed_error:.3f} / {r.fixed_mean:.4f}" if r.fixed_error is not None else "-"
        notes = [r.reason or r.compile_reason, r.clamped_rows and f"{r.clamped_rows} rows beyond the range, compared "
                                                                  "clamped"]
        out.append(f"{r.example:44} {status:10} {err:>13} {'yes' if r.matched else 'no':6} {r.resolution:>6} "
                   f"{high:>9} {r.rows:>5} {r.nan_rows + r.held_rows:>4}  {compiled:8} {same:>5} {fixed:>20}  "
                   + "; ".join(n for n in notes if n))
    return "\n".join(out)


def summary(rows: list[Row]) -> str:
    groups = collections.Counter()
    for r in rows:
        if not r.imported:
            groups[f"unsupported: {reason_key(r.reason)}"] += 1
        elif r.matched:
            groups["imported, matched within 1e-4"] += 1
        elif r.error_high is not None and r.error_high <= TOLERANCE:
            groups["imported, differs only by fuzzylite's discrete integration (matches fl@1e4)"] += 1
        else:
            groups["imported, differs"] += 1
    out = [f"{len(rows)} examples"]
    out += [f"{n:4}  {k}" for k, n in sorted(groups.items(), key=lambda kv: (-kv[1], kv[0]))]
    matched = [r for r in rows if r.matched]
    verified = [r for r in matched if r.verified]
    out.append(f"{len(verified)} of {len(matched)} matched examples compile and pass verify (C = Python on every "
               "point)" + (f"; fixed-point error at most {max(r.fixed_error for r in verified):.3f}% of range"
                           if verified else ""))
    by_dir = collections.Counter((r.example.split("/")[0], r.matched) for r in rows)
    for d in sorted({r.example.split("/")[0] for r in rows}):
        total = sum(n for (dd, _), n in by_dir.items() if dd == d)
        out.append(f"{d}: {by_dir[(d, True)]} of {total} matched")
    return "\n".join(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="at most 200 .fld rows an example")
    parser.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    args = parser.parse_args()
    rows = run(200 if args.quick else None, quiet=args.quiet)
    print(table(rows))
    print()
    print(summary(rows))
    crashes = [r for r in rows if r.crash]
    return 1 if crashes else 0


if __name__ == "__main__":
    sys.exit(main())
