"""Rule bases as people write them: the compiler's accuracy and cost beyond the paper's bases.

    python bench/random_corpus.py                 # 100 random bases, CPU32 figures for 12 of them
    python bench/random_corpus.py --count 20 --cpu32 4
    python bench/random_corpus.py --scale         # also the 100 / 1,000 / 6,561-rule tables
    python bench/random_corpus.py --full --count 12 --cpu32 0   # every setting the language has

Each base comes from `tests/random_bases.py` (2-5 inputs, 2-7 triangles or trapezoids per
variable overlapping freely, 3-30 rules, every inference setting the rules strategy takes).
It is compiled with the default strategy and measured as `fuzzyc compile` measures it
(`verify.measure`: prototypes, breakpoints and their neighbours, bounds and 20,000 random
points against the exact reference engine).  For the first --cpu32 bases that compile, and
for the issue's cost case (5 inputs, 7 overlapping terms a variable, 50 rules, two centroid
outputs), `bench/run.py`'s Bench proves host C == Python and measures the CPU32 object and
the instructions of one evaluation under qemu (mean and max over its sample and its overlap
probes).  --full takes `random_full_base` instead: any t-norm as AND and implication,
any s-norm as OR and aggregation, every area defuzzifier, conditions with 'or', 'not',
hedges and weights (slow: the reference integrates most of these by 10^4 midpoints).
--scale times the default compile (with its error check) of full 4-input tables of
9 terms, 100 / 1,000 / 6,561 rules, as a child process: wall time and peak memory.
"""

from __future__ import annotations

import argparse
import itertools
import os
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

import fuzzyc  # noqa: E402
from fuzzyc import build, verify  # noqa: E402
from fuzzyc.progress import Stages  # noqa: E402
from random_bases import random_base, random_full_base  # noqa: E402

COST_CASE = dict(inputs=5, terms=7, rules=50, outputs=2,
                 settings="and = min  implication = min  aggregation = max  defuzzify = centroid")


def table_text(rules: int) -> str:
    """A 4-input table of 9-term partitions, its first `rules` rows."""
    names = [f"T{k}" for k in range(9)]
    peaks = " ".join(f"{t}@{-100 + 25 * k}" for k, t in enumerate(names))
    lines = ["rulebase big {"] + [f"    input x{i} -100 .. 100 {{ partition {peaks} }}" for i in range(4)]
    lines += [f"    output y -100 .. 100 {{ partition {peaks} default 0 }}", "    table {", "        x0 x1 x2 x3 -> y"]
    for k, combo in enumerate(itertools.islice(itertools.product(range(9), repeat=4), rules)):
        lines.append("        " + " ".join(names[c] for c in combo) + " -> "
                     + names[min(8, max(0, sum(combo) // 4 + k % 3 - 1))])
    return "\n".join(lines + ["    }", "}"]) + "\n"


# `fuzzyc compile` that writes its own peak resident memory (VmHWM) last on stderr: the rusage of a
# child counts the parent's resident size at the fork as the child's peak (Linux keeps the larger
# across exec), and this process holds the corpus's controllers by then
_MEASURED_COMPILE = """import atexit, sys
atexit.register(lambda: sys.stderr.write(next(l for l in open('/proc/self/status') if l.startswith('VmHWM'))))
from fuzzyc.cli import main
sys.exit(main())
"""


def scale(work: Path) -> None:
    print("default compile (with its error check) of 4-input tables, one child process each:")
    for rules in (100, 1000, 6561):
        path = work / f"table{rules}.fuzzy"
        path.write_text(table_text(rules))
        started = time.perf_counter()
        child = subprocess.Popen([sys.executable, "-c", _MEASURED_COMPILE, "compile", str(path), "-o", str(work / "out")],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        stderr = child.stderr.read().strip().splitlines()
        _, code, usage = os.wait4(child.pid, 0)  # this child's own CPU time
        wall = time.perf_counter() - started
        code = os.waitstatus_to_exitcode(code)
        peak = int(stderr.pop().split()[1]) / 1024 if stderr and stderr[-1].startswith("VmHWM") else float("nan")
        status = "ok" if code == 0 else f"exit {code}: {' '.join(stderr)[:200]}"
        print(f"  {rules:>5} rules: {wall:6.1f} s wall, {usage.ru_utime + usage.ru_stime:6.1f} s CPU, "
              f"peak {peak:6.0f} MB  {status}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--cpu32", type=int, default=12, help="bases measured on the CPU32 (default 12)")
    parser.add_argument("--scale", action="store_true")
    parser.add_argument("--full", action="store_true", help="every inference setting and condition form")
    parser.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    args = parser.parse_args(argv)
    from run import PLUGIN_SOURCE, Bench, Broken, run  # bench/run.py

    bench_args = argparse.Namespace(samples=20_000, insn_points=50, probes=40)
    outcome: Counter = Counter()
    worst: dict[str, float] = {}
    cpu32_rows = []
    with tempfile.TemporaryDirectory(prefix="fuzzyc-random-") as tmp:
        work = Path(tmp)
        plugin = work / "libinsncount.so"
        run(["gcc", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(plugin), str(PLUGIN_SOURCE)])
        generate = random_full_base if args.full else random_base
        cases = [(seed, generate(seed)) for seed in range(args.count)]
        if not args.full:
            cases.append(("cost", random_base(1000, name="cost", **COST_CASE)))
        print(f"{'seed':>5}  {'and impl aggregation defuzzify':<44} {'outputs: method (samples)':<34} "
              f"{'ROM':>6} {'max err %':>9}  compile")
        with Stages(len(cases), "bench random corpus", quiet=args.quiet) as bar:
            for seed, text in cases:
                bar.begin(f"base {seed}")
                path = work / f"r{seed}.fuzzy"
                path.write_text(text)
                program = fuzzyc.load(str(path))
                rb = program.rulebases[0]
                started = time.perf_counter()
                [(_, controller)] = build.controllers(program, None)
                _, errors = verify.measure(rb, controller)
                took = time.perf_counter() - started
                inf = rb.inference
                settings = f"{inf.and_} {inf.or_ + ' ' if args.full else ''}{inf.implication} {inf.aggregation} " \
                           f"{inf.defuzzify}"
                methods = ", ".join(f"{o.method}" + (f" ({o.samples})" if o.samples else "") for o in controller.outputs)
                error = max(e.max_percent for e in errors)
                ok = controller.strategy == "rules" and error <= 0.5
                outcome[(inf.aggregation, inf.defuzzify, ok)] += 1
                worst[settings] = max(worst.get(settings, 0.0), error)
                bar.write(f"{seed:>5}  {settings:<44} {controller.strategy + ': ' + methods:<34} "
                          f"{controller.sizes.rom:>6} {error:>9.3f}  {took:.1f} s"
                          + ("" if ok else "  REFUSED by --max-error"))
                if ok and (len(cpu32_rows) < args.cpu32 or seed == "cost"):
                    try:
                        b = Bench(path, rb.name, bench_args, plugin, work)
                        b.correctness()
                        b.cpu32_object()
                        b.instructions()
                    except Broken as broken:
                        bar.write(f"BROKEN: {broken}")
                        return 1
                    cpu32_rows.append((seed, {figure: value for figure, value, _, _ in b.rows}))
        compiled = sum(n for (_, _, ok), n in outcome.items() if ok)
        print(f"\n{compiled} of {len(cases)} compile table-driven within 0.5% of the range; refused by --max-error:")
        for (aggregation, defuzzify, ok), n in sorted(outcome.items()):
            if not ok:
                print(f"  {n} x {aggregation} aggregation, {defuzzify}")
        print("\nCPU32 (host C == Python on every point; instructions of one evaluation under qemu):")
        for seed, figures in cpu32_rows:
            shown = {k: v for k, v in figures.items() if k.startswith((".text", "CPU32 insns/eval, m"))}
            print(f"  {seed}: " + "; ".join(f"{k} {v}" for k, v in shown.items()))
        if args.scale:
            print()
            scale(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
