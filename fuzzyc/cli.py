"""The `fuzzyc` command: subcommands only.

Each subcommand parses its arguments, calls the pipeline, prints, and maps
errors to exit codes.  Nothing else lives here.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from . import coverage, format as fmt, loads_with_warnings
from .cli_args import count, fraction, nonnegative, positive_int
from .diagnostics import CompileError, Diagnostic, ERROR, Span, did_you_mean
from .model import Controller, Program, RuleBase
from .reference import ControllerEngine, ReferenceEngine
from .textfile import read_text

EXIT_OK, EXIT_INPUT, EXIT_USAGE = 0, 1, 2

EPILOG = """\
exit codes:
  0  success
  1  errors in the input (a .fuzzy, .fcl, .fll, CSV or scenario file), reported as
     path:line:col: error: ..., or an output that cannot be written
  2  usage: unknown option, missing argument, a number out of its range, unknown rule base or variable
"""


class UsageError(Exception):
    """A command-line mistake (exit code 2)."""


def _load(path: str) -> tuple[Program, list[Diagnostic]]:
    text = read_text(path)
    return loads_with_warnings(text, path)


def _load_reporting(path: str, werror: bool = False) -> Program:
    """Load a file, printing its warnings to stderr."""
    program, warnings = _load(path)
    for w in warnings:
        print(w.render({path: program.source}), file=sys.stderr)
    if werror and warnings:
        raise CompileError(warnings, {path: program.source})
    return program


def _rulebase(program: Program, name: str | None):
    """The rule base or controller of that name, or the only one of the file."""
    everything = {item.name: item for item in program.rulebases + program.controllers}
    if name is None:
        if len(everything) != 1:
            raise UsageError(f"{program.path} has {', '.join(everything)}: choose one with --rulebase")
        return next(iter(everything.values()))
    if name not in everything:
        hint = did_you_mean(name, everything)
        raise UsageError(f"{program.path} has no rule base or controller '{name}'" + (f"; {hint}" if hint else ""))
    return everything[name]


# ---------------------------------------------------------------- check


def cmd_check(args) -> int:
    failed = False
    for path in args.files:
        try:
            program = _load_reporting(path, args.werror)
        except CompileError as error:
            print(error.render(), file=sys.stderr)
            failed = True
            continue
        rules = sum(len(rb.rules) for rb in program.rulebases)
        parts = [f"{len(program.rulebases)} rule base{'s' * (len(program.rulebases) != 1)}, {rules} rules"]
        for controller in program.controllers:
            parts.append(f"controller {controller.name} of {', '.join(rb.name for rb in controller.rulebases)}")
        print(f"{path}: ok ({'; '.join(parts)})")
        if args.coverage:
            for rb in program.rulebases:
                report = coverage.analyse(rb)
                if report is None:
                    print(f"rule base {rb.name}: term grid too large to enumerate; coverage not computed")
                else:
                    print(coverage.render(report, limit=args.limit))
    return EXIT_INPUT if failed else EXIT_OK


def cmd_fmt(args) -> int:
    """Rewrite files in canonical layout (atomically); --check and --diff only report."""
    import difflib

    from .build import write_atomically
    from .formatter import format_text

    failed = False
    for path in args.files:
        try:
            text = read_text(path)
            formatted = format_text(text, path)
        except CompileError as error:
            print(error.render(), file=sys.stderr)
            failed = True
            continue
        if formatted == text:
            continue
        if args.diff:
            sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), formatted.splitlines(True),
                                                       f"{path} (original)", f"{path} (formatted)"))
        if args.check:
            print(f"would reformat {path}", file=sys.stderr)
            failed = True
        elif not args.diff:
            write_atomically({Path(path).name: formatted}, Path(path).parent)
            print(f"reformatted {path}", file=sys.stderr)
    return EXIT_INPUT if failed else EXIT_OK


def cmd_lsp(args) -> int:
    from .lsp.server import main as serve  # pygls loads only for the server

    return serve()


# ---------------------------------------------------------------- eval


def _parse_assignments(rb, assignments: list[str]) -> list[float]:
    values: dict[str, float] = {}
    names = [v.name for v in rb.inputs]
    for item in assignments:
        name, sep, value = item.partition("=")
        if not sep:
            raise UsageError(f"'{item}' is not VAR=VALUE")
        if name not in names:
            hint = did_you_mean(name, names)
            raise UsageError(f"rule base {rb.name} has no input '{name}'" + (f"; {hint}" if hint else ""))
        try:
            values[name] = float(value)
        except ValueError:
            raise UsageError(f"the value of {name} is not a number: '{value}'") from None
    missing = [n for n in names if n not in values]
    if missing:
        raise UsageError(f"give a value for every input of {rb.name}; missing: {', '.join(missing)}")
    return [values[n] for n in names]


def _warn_clamped(rb, row: list[float]) -> None:
    for var, value in zip(rb.inputs, row):
        if not var.lo <= value <= var.hi:
            print(f"warning: {var.name} = {value:g} is outside {var.lo:g} .. {var.hi:g}; "
                  "clamped to the universe", file=sys.stderr)


def _fired(target, row: list[float]) -> list[tuple[str, object, float]]:
    """(rule base, rule, strength) of every rule that fires at the row."""
    parts = target.rulebases if isinstance(target, Controller) else (target,)
    names = [v.name for v in target.inputs]
    fired = []
    for rb in parts:
        columns = [row[names.index(v.name)] for v in rb.inputs]
        strengths = ReferenceEngine(rb).firing([columns])[0]
        fired.extend((rb.name, rule, float(s)) for rule, s in zip(rb.rules, strengths) if s > 0)
    return fired


def cmd_eval(args) -> int:
    program = _load_reporting(args.file)
    rb = _rulebase(program, args.rulebase)
    engine = ControllerEngine(rb) if isinstance(rb, Controller) else ReferenceEngine(rb)
    if args.csv:
        return _eval_csv(rb, engine, args.csv)
    row = _parse_assignments(rb, args.values)
    _warn_clamped(rb, row)
    outputs = dict(zip(engine.output_names, engine.evaluate([row])[0].tolist()))
    fired = [(rule, s) for _, rule, s in _fired(rb, row)]
    rules = len(rb.rules) if isinstance(rb, RuleBase) else sum(len(p.rules) for p in rb.rulebases)
    if args.json:
        print(json.dumps({
            "rulebase": rb.name,
            "outputs": outputs,
            "fired": [{"rulebase": name, "line": r.line, "strength": s, "rule": r.text,
                       "description": r.description} for name, r, s in _fired(rb, row)],
        }, indent=2))
        return EXIT_OK
    inputs = ", ".join(f"{v.name} = {x:g}{' ' + v.unit if v.unit else ''}" for v, x in zip(rb.inputs, row))
    print(f"{rb.name}: {inputs}")
    for var in rb.outputs:
        print(f"  {var.name} = {outputs[var.name]:.6g}{' ' + var.unit if var.unit else ''}")
    if not fired:
        print("no rule fired: every output is its default")
        return EXIT_OK
    print(f"fired rules ({len(fired)} of {rules}), strongest first:")
    for rule, strength in sorted(fired, key=lambda f: (-f[1], f[0].line)):
        label = f"   [{rule.description}]" if rule.description else ""
        print(f"  {strength:.4f}  line {rule.line:<4} {rule.text}{label}")
    return EXIT_OK


def _eval_csv(rb, engine, path: str) -> int:
    text = read_text(path)
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        raise CompileError([Diagnostic(ERROR, "the CSV file is empty", Span(path, 0, 0))])
    header = [h.strip() for h in header]
    missing = [v.name for v in rb.inputs if v.name not in header]
    if missing:
        raise CompileError([Diagnostic(ERROR, f"the header has no column for {', '.join(missing)}",
                                       Span(path, 1, 1))], {path: text})
    columns = [header.index(v.name) for v in rb.inputs]
    rows = []
    for number, record in enumerate(reader, start=2):
        if not any(cell.strip() for cell in record):
            continue
        try:
            rows.append([float(record[c]) for c in columns])
        except (ValueError, IndexError):
            raise CompileError([Diagnostic(ERROR, "expected a number in every input column "
                                                  f"({', '.join(v.name for v in rb.inputs)})",
                                           Span(path, number, 1))], {path: text}) from None
    out = csv.writer(sys.stdout, lineterminator="\n")
    out.writerow([v.name for v in rb.inputs] + [v.name for v in rb.outputs])
    if rows:
        for row, result in zip(rows, engine.evaluate(rows)):
            out.writerow([fmt.number(x) for x in row] + [repr(float(y)) for y in result])
    return EXIT_OK


# ---------------------------------------------------------------- show


def _json_model(program: Program) -> dict:
    def variable(v):
        data = {"name": v.name, "range": [v.lo, v.hi], "unit": v.unit, "description": v.description,
                "terms": [{"name": t.name, "shape": t.shape, "params": list(t.params),
                           **({"coefficients": dict(t.coefficients)} if t.coefficients else {}),
                           **({"formula": t.formula} if t.formula is not None else {})} for t in v.terms]}
        data["step"] = v.resolution
        if v.kind == "output":
            data["default"] = v.default
            if v.overrides:  # the output's own defuzzify / aggregation
                data["inference"] = dict(v.overrides)
            data["fallback"] = v.fallback
        return data

    def rule(r):
        data = {}
        if r.conditions is not None:
            data["if"] = r.conditions
        else:
            data["expr"] = fmt.model.expr_text(r.antecedent)
        data.update({"then": r.consequents, "weight": r.weight, "line": r.line, "description": r.description})
        if r.then_hedges:  # `then Tip is very high`
            data["then_hedges"] = {o: list(h) for o, h in r.then_hedges}
        return data

    def controller(c):
        return {"name": c.name, "description": c.description, "uses": [rb.name for rb in c.rulebases],
                "inputs": [v.name for v in c.inputs],
                "outputs": [{"name": v.name, "range": [v.lo, v.hi], "unit": v.unit, "step": v.resolution}
                            for v in c.outputs],
                "bindings": [{"outputs": list(b.outputs), "value": fmt.composition(b.value), "line": b.line}
                             for b in c.bindings]}

    return {"controllers": [controller(c) for c in program.controllers], "rulebases": [{
        "name": rb.name, "description": rb.description,
        "inputs": [variable(v) for v in rb.inputs], "outputs": [variable(v) for v in rb.outputs],
        "inference": rb.inference.as_dict(), "rules": [rule(r) for r in rb.rules],
    } for rb in program.rulebases]}


def cmd_show(args) -> int:
    program = _load_reporting(args.file)
    if args.json:
        print(json.dumps(_json_model(program), indent=2))
    else:
        sys.stdout.write(fmt.program(program))
    return EXIT_OK


# ---------------------------------------------------------------- compile / verify


def _selected(program: Program, name: str | None) -> list[str] | None:
    return None if name is None else [_rulebase(program, name).name]


def _programs(args) -> list[Program]:
    if args.rulebase and len(args.files) > 1:
        raise UsageError("--rulebase needs a single FILE")
    return [_load_reporting(path) for path in args.files]


def cmd_compile(args) -> int:
    from . import build, verify

    built = [pair for program in _programs(args)
             for pair in build.controllers(program, _selected(program, args.rulebase), args.strategy,
                                           args.rom_budget)]
    names = [controller.name for _, controller in built]
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise UsageError(f"rule bases of the same name in several files: {', '.join(clash)}")
    measured = {controller.name: verify.measure(rb, controller, args.samples) for rb, controller in built}
    _check_errors(built, measured, args.max_error)
    files: dict[str, str] = {}
    for _, controller in built:
        for filename, text in build.render(controller, args.target).items():
            if files.get(filename, text) != text:
                raise UsageError(f"two different versions of {filename} (rule bases of the same name?)")
            files[filename] = text
    for path in build.write_atomically(files, args.output):
        print(f"wrote {path}")
    if args.report:
        for rb, controller in built:
            print(_size_report(controller))
            count, errors = measured[controller.name]
            print(f"  error against the reference engine ({count} points: prototypes, breakpoints, "
                  f"bounds and {args.samples} random):")
            for e in errors:
                print(verify.error_line(e))
    return EXIT_OK


def _method(controller, output) -> str:
    """How an output is computed, and why (for --report and the --max-error diagnostic)."""
    if controller.strategy != "rules":
        return f"{controller.strategy} strategy"
    if output.method == "sampled":
        return f"rules strategy, {output.defuzzify} of the set sampled at {output.samples} points ({output.why})"
    return f"rules strategy, {output.why}"


THIN_FIRING = 1.0 / 256  # the --max-error diagnostic: below this (128 Q15 steps) the strongest rule fires thinly


def _check_errors(built, measured, max_error: float) -> None:
    """A compiled output farther than --max-error (% of its range) from the
    reference is an error: never a silent bad controller."""
    from . import verify

    problems = []
    for rb, controller in built:
        _, errors = measured[controller.name]
        for e, output in zip(errors, controller.outputs):
            if e.max_percent > max_error:
                var = next(v for v in rb.outputs if v.name == output.name)
                note = "raise --max-error, give the output a finer step or `resolution = N`, or simplify its terms"
                if e.strongest < THIN_FIRING:
                    note = (f"every rule fires below {e.strongest:.2g} there, at the edge of the rules' cover, "
                            "where the output is a ratio of strengths finer than the compiled degrees resolve: "
                            "a rule for those inputs, or wider terms, removes the gap; or " + note)
                problems.append(Diagnostic(
                    ERROR, f"output '{output.name}' of '{controller.name}' compiles with an error of "
                           f"{e.max_percent:.3f}% of its range (mean {e.mean_percent:.3f}%), more than "
                           f"--max-error {max_error:g}%: {_method(controller, output)}; worst at {verify.worst_point(e)}: "
                           f"{e.compiled:.6g} compiled, {e.exact:.6g} exact",
                    Span(getattr(rb, "source_path", "") or controller.source_path, var.line, 1), note))
    if problems:
        raise CompileError(problems)


def _size_report(controller) -> str:
    what = "controller" if controller.strategy == "composite" else "rule base"
    lines = [f"{what} {controller.name}: {controller.strategy} strategy, "
             f"{controller.sizes.rom} bytes of tables (ROM), {controller.sizes.ram} bytes of stack (RAM), "
             "no static RAM"]
    for table, size in controller.sizes.tables:
        lines.append(f"  {table:<32} {size:>6} bytes")
    if controller.strategy == "surface":
        grid = " x ".join(str(i.points) for i in controller.inputs)
        lines.append(f"  control surface grid {grid}, multilinear interpolation")
        lines.append(f"  why: {controller.why}")
    elif controller.strategy == "rules":
        for output in controller.outputs:
            lines.append(f"  {output.name}: {_method(controller, output)}")
        if controller.wide_degrees:  # (ir: fuzzify, wide; lower_wide._needs_wide_degrees)
            from .lower_wide import THIN_STEPS

            logs = [i.name for i in controller.inputs if i.table is not None and i.table.log]
            lines.append(f"  fuzzifiers: Q30 degrees, since some rule fires below {THIN_STEPS} Q15 steps where the rules "
                         "leave a term combination uncovered or in curved terms' tails"
                         + (f"; -log2 degree tables for {', '.join(logs)}" if logs else "")
                         + ("; the strengths scaled by the strongest rule's power of two" if controller.log_scaled
                            else ""))
        expressions = [str(r.line) for r in controller.rules if r.condition]
        if expressions:  # (ir: strength, condition)
            lines.append(f"  conditions that do not flatten into rows, evaluated as expressions: "
                         f"line{'s' * (len(expressions) > 1)} {', '.join(expressions)}")
    return "\n".join(lines)


def cmd_verify(args) -> int:
    from . import build, m68k, verify
    from .progress import Stages

    if args.m68k and not m68k.available():
        raise UsageError("--m68k needs m68k-linux-gnu-gcc and qemu-m68k "
                         "(apt-get install gcc-m68k-linux-gnu qemu-user)")
    ok = True
    built = [(program, rb, controller) for program in _programs(args)
             for rb, controller in build.controllers(program, _selected(program, args.rulebase), args.strategy,
                                                     args.rom_budget)]
    with Stages(len(built) * len(verify.stages(args.m68k)), "verify", quiet=args.quiet) as bar:
        for program, rb, controller in built:
            report = verify.verify(program, rb, controller, samples=args.samples, seed=args.seed,
                                   m68k=args.m68k, stage=lambda name: bar.begin(f"{controller.name}: {name}"))
            bar.write(verify.render_report(report))
            ok = ok and report.ok
    return EXIT_OK if ok else EXIT_INPUT


# ---------------------------------------------------------------- fit


def cmd_fit(args) -> int:
    from . import fit as fitting
    from .build import write_atomically
    from .progress import Stages

    program = _load_reporting(args.file)
    rb = _rulebase(program, args.rulebase)
    if not isinstance(rb, RuleBase):
        raise UsageError(f"{rb.name} is a controller; fit one of its rule bases")
    text = read_text(args.data)
    rows = list(csv.reader(io.StringIO(text)))
    header = [h.strip() for h in rows[0]] if rows else []
    missing = [v.name for v in rb.inputs if v.name not in header]
    targets = [v.name for v in rb.outputs if v.name in header]
    if missing or not targets:
        what = f"no column for {', '.join(missing)}" if missing else "no column for any output"
        raise CompileError([Diagnostic(ERROR, f"the header has {what}", Span(args.data, 1, 1))], {args.data: text})
    columns = [header.index(n) for n in [v.name for v in rb.inputs] + targets]
    with Stages(1 + len(fitting.stages(rb, targets)), "fit", quiet=args.quiet) as bar:
        bar.begin("read samples")
        samples = []
        for number, record in enumerate(rows[1:], start=2):
            if not any(cell.strip() for cell in record):
                continue
            try:
                samples.append([float(record[c]) for c in columns])
            except (ValueError, IndexError):
                raise CompileError([Diagnostic(ERROR, "expected a number in every input and output column",
                                               Span(args.data, number, 1))], {args.data: text}) from None
        data = np.array(samples)
        if not len(data):
            raise CompileError([Diagnostic(ERROR, "no samples after the header", Span(args.data, 0, 0))])
        n_in = len(rb.inputs)
        result = fitting.fit(rb, data[:, :n_in], {n: data[:, n_in + k] for k, n in enumerate(targets)},
                             ridge=args.ridge, holdout=args.holdout, stage=bar.begin)
    fitted = fitting.rewrite(program.source, program.path, rb.name, result.values)
    write_atomically({Path(args.output).name: fitted}, Path(args.output).parent)
    print(f"fitted {sum(len(v) for v in result.values.values())} values of {rb.name} on {len(data)} samples "
          f"({100 * args.holdout:.0f}% held out); wrote {args.output}")
    for name, e in result.errors.items():
        print(f"  {name:<10} rms {e['train_rms']:.4g} max {e['train_max']:.4g} (training), "
              f"rms {e['holdout_rms']:.4g} max {e['holdout_max']:.4g} (held out)")
    if result.at_bound:
        print(f"  at a bound of the universe (the best fit within it): "
              f"{', '.join(f'{name} = {fmt.number(bound)}' for name, bound in result.at_bound)}")
    return EXIT_OK


# ---------------------------------------------------------------- interchange


def _emit(text: str, output: str | None) -> None:
    """Write text to the output file (atomically), or to standard output."""
    from .build import write_atomically

    if output:
        write_atomically({Path(output).name: text}, Path(output).parent)
        print(f"wrote {output}")
    else:
        sys.stdout.write(text)


def cmd_import(args) -> int:
    from .interop import FORMATS, import_text

    fmt_ = args.format or Path(args.file).suffix.lstrip(".").lower()
    if fmt_ not in FORMATS:
        print(f"fuzzyc import: error: cannot tell the format of '{args.file}' from its suffix (choose "
              f"{', '.join(FORMATS)} with --format)", file=sys.stderr)
        return EXIT_USAGE
    text = read_text(args.file)
    try:
        fuzzy, warnings = import_text(text, args.file, fmt_, block=args.block)
    except KeyError as e:  # --block names no block of the file
        print(f"fuzzyc import: error: {e.args[0]}", file=sys.stderr)
        return EXIT_USAGE
    for w in warnings:
        print(w.render({args.file: text}), file=sys.stderr)
    _emit(fuzzy, args.output)
    return EXIT_OK


def cmd_export(args) -> int:
    from .interop import export

    program = _load_reporting(args.file)
    if args.rulebase:
        _rulebase(program, args.rulebase)
    _emit(export(program, args.format, args.rulebase, dialect=args.dialect), args.output)
    return EXIT_OK


# ---------------------------------------------------------------- simulation


def cmd_simulate(args) -> int:
    from .sim.commands import simulate

    if not Path(args.scenario).is_file():
        raise UsageError(f"no scenario file {args.scenario}")
    if args.firmware:
        return _firmware_errors(lambda c: c.simulate_firmware(args.scenario, args.firmware, seed=args.seed,
                                                              as_json=args.json, progress=not args.quiet))
    return simulate(args.scenario, seed=args.seed, plot=args.plot, as_json=args.json,
                    progress=not args.quiet)


def cmd_drive(args) -> int:
    from .khepera.drive import drive

    if not Path(args.scenario).is_file():
        raise UsageError(f"no scenario file {args.scenario}")
    return drive(args.scenario, args.port, baud=args.baud, period_ms=args.period, steps=args.steps,
                 seconds=args.seconds, log_path=args.log, as_json=args.json, timeout=args.timeout,
                 lockstep=args.lockstep, arm=(args.arm_down, args.arm_up))


def cmd_tether(args) -> int:
    from .khepera.tether import tether

    if not Path(args.scenario).is_file():
        raise UsageError(f"no scenario file {args.scenario}")
    return _firmware_errors(lambda _: tether(args.scenario, args.port, baud=args.baud, seconds=args.seconds,
                                             ready_seconds=args.ready, as_json=args.json, log_path=args.log))


def cmd_sim_robot(args) -> int:
    from .khepera.simrobot import Fault, sim_robot

    if not Path(args.scenario).is_file():
        raise UsageError(f"no scenario file {args.scenario}")
    try:
        faults = [Fault.parse(f, args.delay) for f in args.fault]
    except ValueError as error:
        raise UsageError(str(error)) from None
    return sim_robot(args.scenario, port=args.port, seed=args.seed, realtime=args.realtime, faults=faults,
                     idle=args.idle, as_json=args.json, baud=args.baud)


def cmd_firmware(args) -> int:
    if not Path(args.file).is_file():
        raise UsageError(f"no such file {args.file}")
    return _firmware_errors(lambda c: c.firmware(args.file, args.controller, args.program, args.board,
                                                 args.output, args.build, args.bios_lib))


def _firmware_errors(command) -> int:
    """Run a fuzzyc.deploy_commands entry point; its input and build errors are usage errors."""
    from . import deploy, deploy_build, deploy_commands

    try:
        return command(deploy_commands)
    except (deploy.FirmwareError, deploy_build.BuildError) as error:
        raise UsageError(str(error)) from None


def cmd_tune(args) -> int:
    from . import tune
    from .sim.scenario import load_scenario
    from .tune_params import parse_param

    for path in args.tomls:
        if not Path(path).is_file():
            raise UsageError(f"no such file {path}")
    specs = [t for t in args.tomls if "[[param]]" in read_text(Path(t))]
    if len(specs) > 1:
        raise UsageError("give one tuning file (with [[param]]); the other TOML files are scenarios")
    try:
        spec = tune.read_spec(specs[0] if specs else tune.STEER_PEAKS)
        if args.param:
            spec["params"] = [parse_param(p) for p in args.param]
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.file:
        spec["file"] = Path(args.file)
    train = [Path(t) for t in args.tomls if t not in specs] or spec["scenarios"]
    heldout = [Path(h) for h in args.heldout] or spec["heldout"]
    if not train:
        raise UsageError("name the training scenarios (SCENARIO.toml) or give them in the tuning file")
    first = load_scenario(train[0])
    for warning in first.warnings:
        print(warning, file=sys.stderr)
    seeds = [1000 * args.seed + k for k in range(args.robots)]
    held_seeds = [1000 * args.seed + 500 + k for k in range(args.robots)]
    try:
        problem = tune.problem(spec["file"], spec["params"], tune.runs_of(train, seeds),
                               tune.runs_of(heldout or train, held_seeds), first.controller_file,
                               first.controller_name, spec["weights"])
        result = tune.tune(problem, iterations=args.iterations, popsize=args.popsize, seed=args.seed,
                           jobs=args.jobs, scheduler=args.scheduler, log=args.log, quiet=args.quiet,
                           say=None if args.quiet else (lambda text: print(text, file=sys.stderr)))
    except ValueError as error:
        raise UsageError(str(error)) from None
    print(f"tuned {len(result.params)} numbers of {problem.path.name} on {len(problem.train)} training runs "
          f"({result.simulated} runs simulated now, the rest replayed from the log)")
    for p, a, b in zip(result.params, result.start, result.best):
        print(f"  {p.name:<16} {a:g} -> {b:g}   ({len(p.places)} place(s), bounds {p.lo:g} .. {p.hi:g})")
    held = "held-out" if heldout else "the training scenarios, held-out seeds"
    for label, pair in (("training", result.train), (held, result.heldout)):
        for when, s in zip(("before", "after"), pair):
            print(f"  {label}, {when}: objective {s.objective:.2f}, task met {s.met}/{s.runs}, "
                  f"collisions {s.collisions}, mean time {s.mean_time:.2f} s, rms distance {s.rms_distance:.1f} mm")
    if args.output:
        _emit(result.text, args.output)
    return EXIT_OK


def cmd_plot(args) -> int:
    from .sim.commands import plot_surface

    program = _load_reporting(args.file)
    name = _rulebase(program, args.rulebase).name
    fixed = {}
    for item in args.values:
        var, sep, value = item.partition("=")
        try:
            fixed[var] = float(value)
        except ValueError:
            raise UsageError(f"'{item}' is not VAR=VALUE") from None
        if not sep:
            raise UsageError(f"'{item}' is not VAR=VALUE")
    compare = _rulebase(program, args.compare).name if args.compare else None
    code = plot_surface(args.file, name, args.x, args.y, args.output_var, fixed, args.out, compare=compare)
    return EXIT_OK if code == 0 else EXIT_USAGE


# ---------------------------------------------------------------- main


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fuzzyc", description="Compiler for fuzzy-logic rule bases (.fuzzy files).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="check .fuzzy files and report diagnostics", epilog=EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    check.add_argument("files", nargs="+", metavar="FILE")
    check.add_argument("--coverage", action="store_true",
                       help="report term-grid coverage, uncovered combinations and overlapping rules")
    check.add_argument("--limit", type=count, default=30, help="list at most this many patterns (default 30)")
    check.add_argument("--werror", action="store_true", help="treat warnings as errors")
    check.set_defaults(run=cmd_check)

    fmt_ = sub.add_parser("fmt", help="rewrite .fuzzy files in canonical layout, keeping every comment",
                          epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    fmt_.add_argument("files", nargs="+", metavar="FILE")
    fmt_.add_argument("--check", action="store_true", help="change nothing; exit 1 listing the files it would change")
    fmt_.add_argument("--diff", action="store_true", help="change nothing; print a unified diff of the changes")
    fmt_.set_defaults(run=cmd_fmt)

    lsp = sub.add_parser("lsp", help="run the language server on standard input and output (for editors)",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    lsp.set_defaults(run=cmd_lsp)

    ev = sub.add_parser("eval", help="evaluate a rule base with the exact reference engine", epilog=EPILOG,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    ev.add_argument("file", metavar="FILE")
    ev.add_argument("values", nargs="*", metavar="VAR=VALUE")
    ev.add_argument("--rulebase", metavar="NAME")
    ev.add_argument("--json", action="store_true", help="print outputs and fired rules as JSON")
    ev.add_argument("--csv", metavar="CSV", help="evaluate every row of a CSV file (one column per input); "
                                                 "writes CSV to stdout")
    ev.set_defaults(run=cmd_eval)

    comp = sub.add_parser("compile", help="generate fixed-point C and/or Python from a .fuzzy file",
                          epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    comp.add_argument("files", nargs="+", metavar="FILE")
    comp.add_argument("--rulebase", metavar="NAME", help="only this rule base of a single FILE (default: all)")
    comp.add_argument("--target", choices=("c", "python", "all"), default="all")
    comp.add_argument("-o", "--output", metavar="DIR", required=True, help="folder for the generated files")
    comp.add_argument("--report", action="store_true",
                      help="print table sizes, ROM and RAM, and the error against the reference engine")
    comp.add_argument("--samples", type=count, default=4000,
                      help="random points of the error check (default 4000)")
    comp.add_argument("--max-error", type=nonnegative, default=0.5, metavar="PERCENT",
                      help="fail when an output is farther than this from the reference engine, in %% of its "
                           "range (default 0.5)")
    _strategy_options(comp)
    comp.set_defaults(run=cmd_compile)

    ver = sub.add_parser("verify", help="prove that the generated C and Python agree bit for bit",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    ver.add_argument("files", nargs="+", metavar="FILE")
    ver.add_argument("--rulebase", metavar="NAME", help="only this rule base of a single FILE (default: all)")
    ver.add_argument("--samples", type=count, default=100_000, help="random points (default 100000)")
    ver.add_argument("--seed", type=count, default=0)
    ver.add_argument("--m68k", action="store_true",
                     help="also run the C on the CPU32 target under qemu and require identical results")
    ver.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    _strategy_options(ver)
    ver.set_defaults(run=cmd_verify)

    fit = sub.add_parser("fit", help="learn the singleton output values of a rule base from samples",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    fit.add_argument("file", metavar="FILE")
    fit.add_argument("--rulebase", metavar="NAME")
    fit.add_argument("--data", metavar="CSV", required=True, help="samples: one column per input and output")
    fit.add_argument("--ridge", type=nonnegative, default=0.0, help="ridge regularisation (default 0)")
    fit.add_argument("--holdout", type=fraction, default=0.2, help="share of samples held out (default 0.2)")
    fit.add_argument("-o", "--output", metavar="FITTED.fuzzy", required=True)
    fit.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    fit.set_defaults(run=cmd_fit)

    imp = sub.add_parser("import", help="convert an FCL (IEC 61131-7), FLL (fuzzylite) or MATLAB .fis file to .fuzzy",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    imp.add_argument("file", metavar="FILE.fcl|FILE.fll|FILE.fis")
    imp.add_argument("--format", choices=("fcl", "fll", "fis"), help="default: from the file's suffix")
    imp.add_argument("--block", metavar="NAME", help="FCL: import only this FUNCTION_BLOCK (default: all)")
    imp.add_argument("-o", "--output", metavar="FILE.fuzzy", help="default: standard output")
    imp.set_defaults(run=cmd_import)

    exp = sub.add_parser("export", help="write a .fuzzy file as FCL or FLL", epilog=EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    exp.add_argument("file", metavar="FILE.fuzzy")
    exp.add_argument("--format", choices=("fcl", "fll", "fis"), required=True)
    exp.add_argument("--rulebase", metavar="NAME")
    exp.add_argument("--dialect", choices=("iec", "jfuzzylogic", "fuzzylite"), default="iec",
                     help="FCL: the standard's (default), jFuzzyLogic's keyword forms, or what fuzzylite's "
                          "C++ FclImporter reads")
    exp.add_argument("-o", "--output", metavar="OUT", help="default: standard output")
    exp.set_defaults(run=cmd_export)

    sim = sub.add_parser("simulate", help="run a Khepera scenario with the generated controller module",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sim.add_argument("scenario", metavar="SCENARIO.toml")
    sim.add_argument("--seed", type=count, default=0)
    sim.add_argument("--plot", metavar="OUT.png", help="draw the world and the trajectory")
    sim.add_argument("--json", action="store_true", help="print the metrics as JSON")
    sim.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    sim.add_argument("--firmware", choices=("cpu32", "host"),
                     help="run the sil firmware (fuzzyc firmware) in the loop instead of the Python task")
    sim.set_defaults(run=cmd_simulate)

    drv = sub.add_parser("drive", help="run a scenario's task on a Khepera over its serial line",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    drv.add_argument("scenario", metavar="SCENARIO.toml")
    drv.add_argument("--port", required=True, metavar="DEVICE", help="e.g. /dev/ttyUSB0, or sim-robot's pty")
    drv.add_argument("--baud", type=int, default=9600, help="as the robot's start mode (default 9600; 8N2)")
    drv.add_argument("--period", type=float, metavar="MS", help="control period (default: the scenario's, 50)")
    budget = drv.add_mutually_exclusive_group()
    budget.add_argument("--steps", type=int, metavar="N", help="stop after N periods")
    budget.add_argument("--seconds", type=float, metavar="S", help="stop after S s of periods")
    drv.add_argument("--log", metavar="RUN.csv", help="one row per period, flushed as it goes")
    drv.add_argument("--json", action="store_true", help="print the metrics as JSON")
    drv.add_argument("--timeout", type=float, default=0.5, metavar="S", help="longest wait for a reply")
    drv.add_argument("--lockstep", action="store_true",
                     help="no pacing: the robot is a lock-step sim-robot whose time advances with each D")
    from .khepera import protocol as kp          # (only numbers: cheap at start-up)
    drv.add_argument("--arm-down", type=int, default=kp.ARM_DOWN, metavar="POS",
                     help=f"exploration: the gripper arm's position to grasp and drop (T,1,E; default {kp.ARM_DOWN})")
    drv.add_argument("--arm-up", type=int, default=kp.ARM_UP, metavar="POS",
                     help=f"exploration: the gripper arm's position to carry (default {kp.ARM_UP})")
    drv.set_defaults(run=cmd_drive)

    tth = sub.add_parser("tether", help="be the PC host of a robot program flashed with the khepera board (navigation, exploration)",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    tth.add_argument("scenario", metavar="SCENARIO.toml", help="its start pose, settings, path and map")
    tth.add_argument("--port", required=True, metavar="DEVICE", help="the robot's serial line, e.g. /dev/ttyUSB0")
    tth.add_argument("--baud", type=int, default=9600, help="the BIOS serial manager's rate (default 9600; 8N2)")
    tth.add_argument("--seconds", type=float, metavar="S", help="give up (and stop the robot) after S s")
    tth.add_argument("--ready", type=float, default=60.0, metavar="S",
                     help="longest wait for the program's ready line after the port opens (default 60)")
    tth.add_argument("--log", metavar="RUN.csv", help="every line both ways, with its time (flushed as it goes)")
    tth.add_argument("--json", action="store_true", help="print the summary as JSON")
    tth.set_defaults(run=cmd_tether)

    srb = sub.add_parser("sim-robot", help="the simulated Khepera behind the serial protocol, on a pty",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    srb.add_argument("scenario", metavar="SCENARIO.toml")
    where = srb.add_mutually_exclusive_group()
    where.add_argument("--pty", action="store_true", help="a new pseudo-terminal, its path printed (default)")
    where.add_argument("--port", metavar="DEVICE", help="serve on this serial device instead")
    srb.add_argument("--baud", type=int, default=9600, help="with --port (default 9600; 8N2)")
    srb.add_argument("--seed", type=int, default=0)
    srb.add_argument("--realtime", action="store_true", help="the world steps with wall time, not with each D")
    srb.add_argument("--fault", action="append", default=[], metavar="KIND@N",
                     help="misbehave at the N-th command (KIND@TN: the N-th turret command): silent, "
                          "garble, short, cut, letter, late, vanish")
    srb.add_argument("--delay", type=float, default=1.0, metavar="S", help="how late a 'late' reply is")
    srb.add_argument("--idle", type=float, metavar="S", help="end after S s without a command")
    srb.add_argument("--json", action="store_true", help="print the final summary as JSON")
    srb.set_defaults(run=cmd_sim_robot)

    fw = sub.add_parser("firmware", help="write (and build) the robot's firmware: controller, program, board",
                        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    fw.add_argument("file", metavar="FILE")
    fw.add_argument("--controller", required=True, metavar="NAME")
    fw.add_argument("--program", required=True, metavar="navigation|exploration|PATH.c")
    fw.add_argument("--board", required=True, choices=("khepera", "sil"))
    fw.add_argument("-o", "--output", required=True, metavar="DIR")
    fw.add_argument("--build", choices=("cpu32", "host"),
                    help="build it and report ROM, RAM, stack and instructions per period")
    fw.add_argument("--bios-lib", metavar="PATH", help="K-Team's library: also link an S-record (khepera)")
    fw.set_defaults(run=cmd_firmware)

    tun = sub.add_parser("tune", help="tune named numbers of a rule file by simulated runs, CMA-ES (paper 4.3)",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    tun.add_argument("tomls", nargs="+", metavar="TOML",
                     help="training scenarios, and optionally one tuning file (file, [[param]], [objective]; "
                          "default: tuning/steer_peaks.toml, path tracking's Steer peaks)")
    tun.add_argument("--param", action="append", default=[], metavar="PLACE[,PLACE]=LO:HI[:RES]",
                     help="a number to tune instead of the tuning file's, e.g. 'collision_avoidance.S*.LOW=60:300:1' "
                          "(one pattern matching several places ties them)")
    tun.add_argument("--file", metavar="FILE.fuzzy", help="the file tuned (in the controller's folder)")
    tun.add_argument("--heldout", action="append", default=[], metavar="SCENARIO.toml",
                     help="held-out scenarios, never seen by the search (default: the training ones, other seeds)")
    tun.add_argument("--iterations", type=count, default=4, help="CMA-ES generations (default 4)")
    tun.add_argument("--popsize", type=positive_int, help="candidates per generation (default: CMA-ES's)")
    tun.add_argument("--robots", type=positive_int, default=2, help="seeds per scenario (default 2)")
    tun.add_argument("--seed", type=count, default=1, help="the search's and the runs' seed (default 1)")
    tun.add_argument("--log", metavar="LOG.jsonl", help="log of evaluations; rerunning with it resumes")
    tun.add_argument("--jobs", type=positive_int, default=1, help="local processes (default 1)")
    tun.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask distributed scheduler")
    tun.add_argument("--quiet", action="store_true", help="no progress bar or generation lines")
    tun.add_argument("-o", "--output", metavar="FILE.fuzzy", help="write the tuned file")
    tun.set_defaults(run=cmd_tune)

    plot = sub.add_parser("plot", help="draw a control surface of a rule base or controller (paper, Fig. 2)",
                          epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    plot.add_argument("file", metavar="FILE")
    plot.add_argument("values", nargs="*", metavar="VAR=VALUE", help="the other inputs (default: mid-range)")
    plot.add_argument("--rulebase", metavar="NAME")
    plot.add_argument("--compare", metavar="NAME", help="draw this rule base's surface beside it")
    plot.add_argument("--x", required=True, metavar="INPUT")
    plot.add_argument("--y", required=True, metavar="INPUT")
    plot.add_argument("--output", dest="output_var", required=True, metavar="OUTPUT")
    plot.add_argument("-o", dest="out", required=True, metavar="SURFACE.png")
    plot.set_defaults(run=cmd_plot)

    show = sub.add_parser("show", help="print the checked model (canonical .fuzzy text, or JSON)",
                          epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    show.add_argument("file", metavar="FILE")
    show.add_argument("--json", action="store_true")
    show.set_defaults(run=cmd_show)
    return parser


def _strategy_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--strategy", choices=("auto", "rules", "surface"), default="auto",
                        help="rules: table-driven inference; surface: interpolated control-surface grid; "
                             "auto (default): rules where it applies and fits the ROM budget")
    parser.add_argument("--rom-budget", type=positive_int, metavar="BYTES",
                        help="largest table size; the surface grid is sized to fit it")


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except CompileError as error:
        print(error.render(), file=sys.stderr)
        return EXIT_INPUT
    except UsageError as error:
        print(f"fuzzyc {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        return EXIT_OK
    except OSError as error:  # a file no diagnostic covers (a figure matplotlib cannot save, say)
        where = f"{error.filename}: " if error.filename else ""
        print(f"fuzzyc {args.command}: error: {where}{error.strerror or error}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())
