"""Benchmark of the generated controllers: accuracy, CPU32 size and cost, Python and host-C speed.

    python bench/run.py            # full run (about 30 s on a 2-CPU Xeon VM)
    python bench/run.py --quick    # fewer points and rows (about 10 s)

On a terminal a progress bar on standard error shows the phase and the time left
(`--quiet` silences it); on a pipe nothing but the table is written.

Every rule base in rules/*.fuzzy is compiled with the default `rules` strategy and measured
against the targets below; one table is printed with each figure, its target and PASS/FAIL
(figures without a target for a rule base are printed with target "-").

Method
------
accuracy
    `fuzzyc.verify.points(rb, samples, seed=0)` (every rule's prototype points, bounds,
    out-of-range values, term breakpoints and their neighbours, and `samples` random rows),
    clipped to int16, evaluated by the generated Python module's `eval_raw` and compared with
    the exact reference engine by `fuzzyc.verify.accuracy`: max error in % of each output's
    range (target <= 0.5 %).
equivalence (not a figure: a failure here exits non-zero)
    On the same points, host C through cffi (`fuzzyc.verify.build_c`) == Python batch; the
    Python one-row path == Python batch on the first 2000 points; the CPU32 build under qemu
    == host C on all of those points (one batch run of the driver) and on the instruction sample.
CPU32 object
    `fuzzyc.m68k.compile_object` (m68k-linux-gnu-gcc -std=c99 -O2 -mcpu=cpu32 -c, warnings are
    errors) and `fuzzyc.m68k.facts`: .text + .rodata (target 4 KiB path_tracking, 8 KiB
    collision_avoidance), .data + .bss (target 0), words that do not decode as CPU32 (target 0),
    undefined symbols (target none: no libgcc or libc calls).
instructions per evaluation (CPU32 code run as m68020 under qemu-m68k)
    The TCG plugin /work/shared/tools/qemu-insncount.c is built into a temporary folder and
    given lo/hi = the address range [addr, addr + size) of NAME_eval in the static driver
    binary (`nm -S`), so it counts only instructions executed inside NAME_eval; its at-exit
    line "insns in [0xLO,0xHI): N" is parsed from the `-d plugin -D FILE` log.  NAME_eval is
    checked to contain no call (jsr/bsr): the generated helpers are inlined, so the range
    covers every instruction of an evaluation (if a call appears, the range is widened to all
    the object's functions and a note says so).  Start-up, scanf and printf lie outside the
    range and cost nothing here.  qemu runs under `env -i`.
    The sample: 200 points (50 with --quick) drawn with a fixed seed, half from the
    deterministic part of `verify.points` (prototypes, bounds, breakpoints) and half from its
    random part.  Each point is one qemu run of the driver with count 1, so each count is
    exactly one evaluation: the table gives the mean and the maximum of those counts.
    Determinism checks (failure exits non-zero): one batch run over the whole sample must
    count exactly the sum of the per-point counts, and the driver's repeat mode (count -5)
    must count exactly 5 times the single evaluation of the same point.  As extra information
    (no target), the mean over every accuracy point from one batch run is printed too.
    Because random points rarely put every input between two terms at once (where the most
    rules are candidates), the maximum is also taken over "overlap probes": per input and per
    pair of neighbouring terms the raw value where the upper term's degree is nearest 1/2, all
    combinations over the inputs (the 400 with the most candidate rules, 40 with --quick, when
    there are more), one qemu run each; this max is held to the same target.
    `python bench/profile.py rules/X.fuzzy RAW...` shows where one evaluation's instructions go.
Python speed
    `eval_raw` on 200,000 uniformly random in-range raw rows (int64 array), best of 3, as
    evaluations per second (target >= 1,000,000/s for collision_avoidance; numpy's elementwise
    code runs on one core); one call `eval_raw(row)` with a 1-D row, median over 3000 calls
    on different rows (target < 50 us).  The timings run after all qemu work, one at a time;
    the notes give the spread of the repeats and how much of the timing phase this process
    actually had a CPU, since wall-clock figures move with other load on the machine.
host C
    `NAME_eval_batch` through cffi (`verify.build_c`, cc -O2) on 1,000,000 random rows (200,000
    with --quick), best of 5, in ns per evaluation (no target; includes the cffi call and the
    numpy output allocation, negligible at this size).

Exit status: 0 when everything ran and agreed, even if some target is missed (the table says
so); 1 when something is broken (C and Python or CPU32 disagree, counts are not
deterministic, a tool failed).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from itertools import product
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fuzzyc  # noqa: E402
from fuzzyc import build, m68k, verify  # noqa: E402
from fuzzyc.lower_grid import _raw_bounds  # noqa: E402
from fuzzyc.progress import Stages  # noqa: E402

PLUGIN_SOURCE = Path("/work/shared/tools/qemu-insncount.c")
ROM_TARGET = {"path_tracking": 4096, "collision_avoidance": 8192}
INSN_TARGET = {"path_tracking": 2500, "collision_avoidance": 6000}
PY_RATE_TARGET = {"collision_avoidance": 1_000_000}
ACCURACY_TARGET = 0.5  # % of the output's range
SINGLE_CALL_TARGET_US = 50.0


class Broken(Exception):
    """Something that must not happen: disagreement, nondeterminism, a failing tool."""


def run(command, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        raise Broken(f"{' '.join(map(str, command))} exited {result.returncode}:\n{result.stderr[-2000:]}")
    return result


# ---------------------------------------------------------------- machine


def machine() -> list[str]:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass

    def first_line(command):
        try:
            return subprocess.run(command, capture_output=True, text=True).stdout.splitlines()[0]
        except (OSError, IndexError):
            return "not found"

    return [f"cpu:    {cpu} ({os.cpu_count()} logical CPUs), {platform.machine()}, {platform.system()} "
            f"{platform.release()}",
            f"python: {platform.python_version()}, numpy {np.__version__}",
            f"gcc:    {first_line(['gcc', '--version'])}",
            f"        {first_line([m68k.GCC, '--version'])}",
            f"qemu:   {first_line([m68k.QEMU, '--version'])}"]


# ---------------------------------------------------------------- CPU32 instruction counting


class Counter:
    """qemu-m68k with the insncount plugin, counting inside one address range of a driver binary."""

    LINE = re.compile(r"^insns in \[0x([0-9a-f]+),0x([0-9a-f]+)\): (\d+)$", re.M)

    def __init__(self, plugin: Path, binary: Path, lo: int, hi: int, work: Path):
        self.plugin, self.binary, self.lo, self.hi, self.work = plugin, binary, lo, hi, work
        self.qemu = shutil.which(m68k.QEMU)
        self._n = 0

    def count(self, stdin: str) -> tuple[int, str]:
        self._n += 1
        log = self.work / f"insn-{threading_id()}-{self._n}.log"
        result = run(["env", "-i", self.qemu, "-cpu", "m68020", "-plugin",
                      f"{self.plugin},lo={self.lo},hi={self.hi}", "-d", "plugin", "-D", str(log),
                      str(self.binary)], input=stdin)
        text = log.read_text()
        log.unlink()
        match = self.LINE.search(text)
        if not match or int(match.group(1), 16) != self.lo or int(match.group(2), 16) != self.hi:
            raise Broken(f"unexpected plugin output:\n{text}")
        return int(match.group(3)), result.stdout


def threading_id() -> int:
    import threading

    return threading.get_ident()


def rows_text(rows: np.ndarray, count: int | None = None) -> str:
    count = len(rows) if count is None else count
    return f"{count}\n" + "\n".join(" ".join(map(str, r)) for r in rows.tolist()) + "\n"


def parse_outputs(text: str) -> np.ndarray:
    return np.array([[int(v) for v in line.split()] for line in text.splitlines()], dtype=np.int16)


def eval_range(binary: Path, obj: Path, name: str) -> tuple[int, int, str | None]:
    """Address range of NAME_eval in the linked binary; widened when it calls anything."""
    symbols = {}
    for line in run(["m68k-linux-gnu-nm", "-S", "--defined-only", str(binary)]).stdout.splitlines():
        parts = line.split()
        if len(parts) == 4:
            symbols[parts[3]] = (int(parts[0], 16), int(parts[1], 16))
    if f"{name}_eval" not in symbols:
        raise Broken(f"{name}_eval not found in {binary}")
    lo, size = symbols[f"{name}_eval"]
    disassembly = run(["m68k-linux-gnu-objdump", "-d", f"--disassemble={name}_eval", str(obj)]).stdout
    calls = [line for line in disassembly.splitlines() if re.search(r"\t(jsr|bsr|jmp)", line)]
    if not calls:
        return lo, lo + size, None
    # helpers were not inlined: count every function of the generated object (the driver never
    # calls NAME_eval_batch, so its instructions are not executed)
    local = [s for s, _ in m68k.facts(obj).symbols.items()]
    spans = [symbols[s] for s in local if s in symbols]
    return (min(a for a, _ in spans), max(a + n for a, n in spans),
            f"{name}_eval contains {len(calls)} call(s); counted over all of the object's functions")


def insn_sample(rb, count: int) -> np.ndarray:
    """Half deterministic points (prototypes, bounds, breakpoints), half random, from verify.points."""
    rng = np.random.default_rng(1)
    n_random = 1000
    allpts = np.clip(verify.points(rb, n_random, seed=1), -32768, 32767)
    fixed, random = allpts[:-n_random], allpts[-n_random:]
    k_fixed = min(count // 2, len(fixed))
    pick_fixed = fixed[np.sort(rng.choice(len(fixed), k_fixed, replace=False))]
    pick_random = random[rng.choice(len(random), count - k_fixed, replace=False)]
    return np.concatenate([pick_fixed, pick_random])


def overlap_probes(controller, limit: int) -> tuple[np.ndarray, int]:
    """One raw point per combination of adjacent term pairs (every input between two of its terms).

    Per input and per pair of neighbouring terms (k, k+1), the raw value where term k+1's degree
    is closest to one half; the rows are the cartesian product over the inputs.  When there are
    more than `limit` combinations, those with the most candidate rules (from the IR's rule
    masks) are kept.  Returns the rows and the total number of combinations.
    """
    choices, actives = [], []
    for inp in controller.inputs:
        ch = inp.chain
        g = np.arange(inp.raw_hi - inp.raw_lo + 1)
        if ch is None:  # a degree table (e.g. a B-spline) or corners: where two neighbours are most alike
            from fuzzyc.lower_fuzzify import _table_degrees, trapezoid_degrees

            degrees = (trapezoid_degrees(inp.trapezoids, g) if inp.trapezoids is not None
                       else _table_degrees(inp.table, g, len(inp.terms)))
            values, terms = [], []
            for t in range(len(inp.terms) - 1):
                both = np.nonzero((degrees[t] > 0) & (degrees[t + 1] > 0))[0]
                if len(both):
                    best = both[np.argmin(np.abs(degrees[t, both] - degrees[t + 1, both]))]
                    values.append(int(best) + inp.raw_lo)
                    terms.append(t)
            if not values:  # no two terms in a row overlap: the middle of the universe
                values, terms = [inp.raw_lo + len(g) // 2], [0]
            choices.append(values)
            actives.append(terms)
            continue
        cells, starts = np.array(ch.cells), np.array(ch.starts)
        bases, slopes = np.array(ch.bases), np.array(ch.slopes, dtype=np.int64)
        seg = cells[g >> ch.shift]
        later = np.minimum(seg + 1, len(starts) - 1)
        seg = np.where((seg + 1 < len(starts)) & (g >= starts[later]), seg + 1, seg)
        position = np.minimum(bases[seg] + (((g - starts[seg]) * slopes[seg] + 32768) >> 16),
                              (len(inp.terms) - 1) << ch.frac_bits)
        k, frac = position >> ch.frac_bits, position & ((1 << ch.frac_bits) - 1)
        values, terms = [], []
        for t in range(len(inp.terms) - 1):
            where = np.nonzero((k == t) & (frac > 0))[0]
            if len(where):
                best = where[np.argmin(np.abs(frac[where] - (1 << (ch.frac_bits - 1))))]
                values.append(int(best) + inp.raw_lo)
                terms.append(t)
        choices.append(values)
        actives.append(terms)
    combos = list(product(*[range(len(c)) for c in choices]))
    if len(combos) > limit:
        def candidates(combo):
            words = []
            for w in range(controller.mask_words):
                word = 0xFFFFFFFF
                for i, c in enumerate(combo):
                    t = actives[i][c]
                    word &= controller.masks[i][t][w] | controller.masks[i][t + 1][w]
                words.append(bin(word).count("1"))
            return sum(words)
        combos = sorted(combos, key=candidates, reverse=True)[:limit]
    rows = np.array([[choices[i][c] for i, c in enumerate(combo)] for combo in combos], dtype=np.int64)
    return rows, len(list(product(*[range(len(c)) for c in choices])))


# ---------------------------------------------------------------- one rule base


def best_of(repeats: int, f) -> tuple[float, float]:
    """(best, worst) wall time of `repeats` calls."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times), max(times)


def load_and_steal() -> tuple[float, int]:
    """1-minute load average and the machine's steal ticks so far (a VM's stolen time)."""
    load = os.getloadavg()[0]
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()
        steal = int(fields[8]) if len(fields) > 8 else 0
    except OSError:
        steal = 0
    return load, steal


class Bench:
    def __init__(self, path: Path, name: str, args, plugin: Path, work: Path):
        self.path, self.args, self.plugin = path, args, plugin
        program = fuzzyc.load(str(path))
        [(self.rb, self.controller)] = build.controllers(program, [name], "rules")
        self.name = self.controller.name
        self.files = build.render(self.controller, "all")
        self.python = verify.load_python_module(self.files[f"{self.name}.py"], self.name)
        self.work = work / self.name
        self.work.mkdir()
        self.rows: list[tuple[str, str, str, bool | None]] = []  # figure, value, target, passed
        self.notes: list[str] = []

    def add(self, figure: str, value: str, target: str = "-", passed: bool | None = None):
        self.rows.append((figure, value, target, passed))

    # -- accuracy and equivalence
    def correctness(self):
        raw = np.clip(verify.points(self.rb, self.args.samples, seed=0), -32768, 32767)
        self.points = raw
        from_python = self.python.eval_raw(raw)
        (self.work / "cffi").mkdir()
        self.c_eval = verify.build_c(self.files, self.name, len(self.controller.outputs), self.work / "cffi")
        from_c = self.c_eval(raw)
        self.from_c = from_c
        bad = int((from_c != from_python).any(axis=1).sum())
        if bad:
            k = int(np.nonzero((from_c != from_python).any(axis=1))[0][0])
            raise Broken(f"{self.name}: host C and Python disagree on {bad} of {len(raw)} points, e.g. "
                         f"{raw[k].tolist()}: C {from_c[k].tolist()}, Python {from_python[k].tolist()}")
        single = np.array([self.python.eval_raw(row) for row in raw[:2000]])
        if (single != from_python[:2000]).any():
            raise Broken(f"{self.name}: Python one-row path disagrees with its batch path")
        for e in verify.accuracy(self.rb, raw, from_python):
            self.add(f"max error {e.name} (% of range)", f"{e.max_percent:.3f}", f"<= {ACCURACY_TARGET}",
                     e.max_percent <= ACCURACY_TARGET)
        self.notes.append(f"{len(raw)} points checked: host C == Python (batch; one-row on 2000)")

    # -- CPU32 object
    def cpu32_object(self):
        obj = m68k.compile_object(self.files, self.name, self.work)
        self.obj = obj
        f = m68k.facts(obj)
        rom = f.sections.get(".text", 0) + f.sections.get(".rodata", 0)
        limit = ROM_TARGET.get(self.name)
        self.add(".text + .rodata (bytes)",
                 f"{rom} ({f.sections.get('.text', 0)} + {f.sections.get('.rodata', 0)})",
                 f"<= {limit}" if limit else "-", rom <= limit if limit else None)
        ram = f.sections.get(".data", 0) + f.sections.get(".bss", 0)
        self.add(".data + .bss (bytes)", str(ram), "0", ram == 0)
        self.add("non-CPU32 words", str(f.non_cpu32_words), "0", f.non_cpu32_words == 0)
        self.add("undefined symbols", ", ".join(f.undefined) or "none", "none", not f.undefined)

    # -- instructions under qemu
    def instructions(self):
        n_in, n_out = len(self.controller.inputs), len(self.controller.outputs)
        binary = m68k.build_driver(self.files, self.name, n_in, n_out, self.work)
        lo, hi, note = eval_range(binary, self.obj, self.name)
        if note:
            self.notes.append(note)
        counter = Counter(self.plugin, binary, lo, hi, self.work)
        sample = insn_sample(self.rb, self.args.insn_points)
        expected = self.c_eval(sample)

        def one(row):
            return counter.count(rows_text(row[None, :]))

        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            results = list(pool.map(one, sample))
        counts = np.array([c for c, _ in results])
        outs = np.concatenate([parse_outputs(o) for _, o in results])
        if (outs != expected).any():
            raise Broken(f"{self.name}: CPU32 (qemu) and host C disagree on the instruction sample")
        total, stdout = counter.count(rows_text(sample))
        if total != counts.sum():
            raise Broken(f"{self.name}: batch count {total} != sum of per-point counts {counts.sum()}")
        repeat, _ = counter.count(rows_text(sample[:1], count=-5))
        if repeat != 5 * counts[0]:
            raise Broken(f"{self.name}: repeat count {repeat} != 5 x {counts[0]}")
        # all accuracy points in one batch run: equivalence with host C, and the mean over them
        total_all, stdout = counter.count(rows_text(self.points))
        on_target = parse_outputs(stdout)
        if on_target.shape != self.from_c.shape or (on_target != self.from_c).any():
            bad = int((on_target != self.from_c).any(axis=1).sum()) if on_target.shape == self.from_c.shape else -1
            raise Broken(f"{self.name}: CPU32 (qemu) and host C disagree on {bad} of {len(self.points)} points")
        self.notes.append(f"CPU32 (qemu) == host C on all {len(self.points)} points; counts deterministic "
                          f"(batch == sum of {len(sample)} single runs, repeat x5 == 5 x single)")
        limit = INSN_TARGET.get(self.name)
        target = f"<= {limit}" if limit else "-"
        self.add(f"CPU32 insns/eval, mean of {len(sample)}", f"{counts.mean():.1f}", target,
                 counts.mean() <= limit if limit else None)
        self.add(f"CPU32 insns/eval, max of {len(sample)}", str(counts.max()), target,
                 counts.max() <= limit if limit else None)
        self.add("CPU32 insns/eval, min of sample", str(counts.min()))
        self.add(f"CPU32 insns/eval, mean of all {len(self.points)}", f"{total_all / len(self.points):.1f}")
        self.worst = sample[int(counts.argmax())].tolist()
        self.notes.append(f"most expensive sampled point (raw inputs): {self.worst}, {counts.max()} insns; "
                          f"cheapest {sample[int(counts.argmin())].tolist()}, {counts.min()} insns")
        probes, combinations = overlap_probes(self.controller, self.args.probes)
        if not len(probes):  # (no terms overlap, or none asked for)
            return
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            results = list(pool.map(one, probes))
        probe_counts = np.array([c for c, _ in results])
        if (np.concatenate([parse_outputs(o) for _, o in results]) != self.c_eval(probes)).any():
            raise Broken(f"{self.name}: CPU32 (qemu) and host C disagree on the overlap probes")
        label = f"all {combinations}" if len(probes) == combinations else f"{len(probes)} of {combinations}"
        self.add(f"CPU32 insns/eval, max of {label} overlap probes", str(probe_counts.max()), target,
                 probe_counts.max() <= limit if limit else None)
        self.notes.append(f"most expensive overlap probe: {probes[int(probe_counts.argmax())].tolist()}, "
                          f"{probe_counts.max()} insns (probe mean {probe_counts.mean():.0f})")

    # -- host timings
    def timings(self):
        rng = np.random.default_rng(2)
        bounds = [_raw_bounds(v) for v in self.rb.inputs]
        lo = np.array([b[0] for b in bounds])
        hi = np.array([b[1] for b in bounds])
        rows = rng.integers(lo, hi + 1, size=(self.args.py_rows, len(bounds)))
        seconds, worst = best_of(3, lambda: self.python.eval_raw(rows))
        spread = [f"Python batch {100 * (worst / seconds - 1):.0f}%"]
        rate = len(rows) / seconds
        limit = PY_RATE_TARGET.get(self.name)
        self.add(f"Python eval_raw batch ({len(rows) // 1000}k rows, evals/s)", f"{rate:,.0f}",
                 f">= {limit:,}" if limit else "-", rate >= limit if limit else None)
        singles = rows[:self.args.single_calls]
        eval_raw = self.python.eval_raw
        for row in singles[:100]:  # warm up
            eval_raw(row)
        times = []
        for row in singles:
            t = time.perf_counter_ns()
            eval_raw(row)
            times.append(time.perf_counter_ns() - t)
        median = float(np.median(times)) / 1000
        self.add(f"Python eval_raw(row), median of {len(singles)} (us)", f"{median:.1f}",
                 f"< {SINGLE_CALL_TARGET_US:g}", median < SINGLE_CALL_TARGET_US)
        c_rows = rng.integers(lo, hi + 1, size=(self.args.c_rows, len(bounds))).astype(np.int16)
        self.c_eval(c_rows[:1000])
        seconds, worst = best_of(5, lambda: self.c_eval(c_rows))
        spread.append(f"C batch {100 * (worst / seconds - 1):.0f}%")
        q1, q3 = np.percentile(times, [25, 75]) / 1000
        spread.append(f"one-row calls interquartile {q1:.1f} .. {q3:.1f} us")
        self.notes.append("timing spread (worst over best repeat): " + ", ".join(spread))
        self.add(f"host C via cffi batch ({len(c_rows) // 1000}k rows, ns/eval)",
                 f"{1e9 * seconds / len(c_rows):.1f}")


# ---------------------------------------------------------------- table


def table(benches: list[Bench]) -> str:
    header = ("rule base", "figure", "value", "target", "result")
    lines = []
    body = []
    for b in benches:
        for i, (figure, value, target, passed) in enumerate(b.rows):
            result = "-" if passed is None else ("PASS" if passed else "FAIL")
            body.append((b.name if i == 0 else "", figure, value, target, result))
        body.append(None)
    widths = [max(len(header[k]), *(len(r[k]) for r in body if r)) for k in range(5)]

    def fmt(r):
        return "  ".join([r[0].ljust(widths[0]), r[1].ljust(widths[1]), r[2].rjust(widths[2]),
                          r[3].ljust(widths[3]), r[4]]).rstrip()

    rule = "-" * len(fmt(tuple("x" * w for w in widths)))
    lines += [fmt(header), rule]
    for r in body[:-1]:
        lines.append(rule if r is None else fmt(r))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer points and rows (about 10 s)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    args = parser.parse_args(argv)
    args.samples = 20_000 if args.quick else 100_000
    args.insn_points = 50 if args.quick else 200
    args.py_rows = 50_000 if args.quick else 200_000
    args.single_calls = 500 if args.quick else 3000
    args.c_rows = 200_000 if args.quick else 1_000_000
    args.probes = 40 if args.quick else 400

    if not m68k.available():
        print(f"bench: needs {m68k.GCC} and {m68k.QEMU}", file=sys.stderr)
        return 1
    started = time.perf_counter()
    paper = {"path_tracking": 0, "contour_tracking": 1, "collision_avoidance": 2}  # the paper's order first
    paths = sorted((ROOT / "rules").glob("*.fuzzy"), key=lambda p: (paper.get(p.stem, 3), p.stem))
    try:
        with tempfile.TemporaryDirectory(prefix="fuzzyc-bench-") as tmp:
            work = Path(tmp)
            plugin = work / "libinsncount.so"
            run(["gcc", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(plugin), str(PLUGIN_SOURCE)])
            benches = []
            # every rule base (a controller's are benchmarked in their own files)
            names = [(path, rb.name) for path in paths for rb in fuzzyc.load(str(path)).rulebases]
            with Stages(3 * len(names), "bench", quiet=args.quiet) as bar:
                for path, name in names:
                    bar.begin(f"{name}: accuracy and equivalence")
                    b = Bench(path, name, args, plugin, work)
                    b.correctness()
                    b.cpu32_object()
                    bar.begin(f"{name}: CPU32 instruction counts")
                    b.instructions()
                    benches.append(b)
                load, steal = load_and_steal()
                t0, c0 = time.perf_counter(), time.process_time()
                for b in benches:  # after all qemu work, one at a time
                    bar.begin(f"{b.name}: host timings")
                    b.timings()
            stolen = (load_and_steal()[1] - steal) / os.sysconf("SC_CLK_TCK")
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            timing_note = (f"host timings: {wall:.1f} s wall, this process on a CPU {100 * cpu / wall:.0f}% of it, "
                           f"{stolen:.2f} s stolen by the hypervisor (load average {load:.2f} at the start, "
                           "from this script's own qemu runs too); the host figures vary with other load")
    except (Broken, fuzzyc.CompileError) as error:
        text = error.render() if isinstance(error, fuzzyc.CompileError) else str(error)
        print(f"bench: BROKEN: {text}", file=sys.stderr)
        return 1

    print(f"fuzzyc benchmark{' (--quick)' if args.quick else ''}: rules strategy, "
          f"{len(benches)} rule bases from rules/")
    print("\n".join(machine()))
    print()
    print(table(benches))
    print()
    for b in benches:
        for note in b.notes:
            print(f"{b.name}: {note}")
    print(timing_note)
    failed = [(b.name, r[0]) for b in benches for r in b.rows if r[3] is False]
    print()
    print(f"{sum(r[3] is not None for b in benches for r in b.rows) - len(failed)} targets met, "
          f"{len(failed)} missed" + (": " + "; ".join(f"{n} {f}" for n, f in failed) if failed else "")
          + f"  ({time.perf_counter() - started:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
