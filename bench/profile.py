"""Where the CPU32 instructions of one evaluation go, by source line and by phase.

    python bench/profile.py rules/collision_avoidance.fuzzy 682 572 968 840 438

Builds the generated C and the test driver with -g for the CPU32 (same -O2 -mcpu=cpu32 code
as the benchmark), runs one evaluation of the given raw inputs under qemu-m68k with
`-singlestep -d exec,nochain`, keeps the executed PCs inside NAME_eval and maps them to
source lines with addr2line.  Prints the hottest lines and a per-phase total (zeroing,
fuzzify, fire rules, defuzzify), plus how many rules fire at that point (reference engine).
A diagnostic aid only; bench/run.py gives the figures.
"""

from __future__ import annotations

import collections
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fuzzyc  # noqa: E402
from fuzzyc import build, m68k  # noqa: E402
from fuzzyc.backends.view import environment  # noqa: E402
from fuzzyc.lower_grid import _step  # noqa: E402
from fuzzyc.reference import ReferenceEngine  # noqa: E402

MARKS = [("zeroing", "zeroed store"), ("fuzzify", "/* fuzzify"), ("fire rules", "/* fire the candidate"),
         ("defuzzify", "/* defuzzify")]


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    program = fuzzyc.load(argv[0])
    [(rb, controller)] = build.controllers(program, None, "rules")
    name = controller.name
    raw = [int(v) for v in argv[1:]]
    if len(raw) != len(rb.inputs):
        print(f"{name} has {len(rb.inputs)} inputs", file=sys.stderr)
        return 2
    files = build.render(controller, "c")
    with tempfile.TemporaryDirectory(prefix="fuzzyc-profile-") as tmp:
        d = Path(tmp)
        for filename, text in files.items():
            (d / filename).write_text(text)
        (d / "driver.c").write_text(environment().get_template("c/driver.c.j2").render(
            name=name, function=f"{name}_eval", n_in=len(rb.inputs), n_out=len(rb.outputs)))
        binary = d / "prog"
        subprocess.run([m68k.GCC, "-std=c99", "-O2", "-mcpu=cpu32", "-g", "-static", "-I", str(d), "-o",
                        str(binary), str(d / "driver.c"), str(d / f"{name}.c")], check=True)
        log = d / "trace.log"
        subprocess.run(["env", "-i", shutil.which(m68k.QEMU), "-cpu", "m68020", "-singlestep", "-d", "exec,nochain",
                        "-D", str(log), str(binary)], input=f"1\n{' '.join(map(str, raw))}\n", text=True,
                       check=True, capture_output=True)
        nm = subprocess.run(["m68k-linux-gnu-nm", "-S", str(binary)], capture_output=True, text=True).stdout
        lo, size = next((int(p[0], 16), int(p[1], 16)) for p in map(str.split, nm.splitlines())
                        if len(p) == 4 and p[3] == f"{name}_eval")
        hist = collections.Counter()
        for line in log.read_text().splitlines():
            if line.startswith("Trace"):
                pc = int(line.split("[")[1].split("/")[1], 16)
                if lo <= pc < lo + size:
                    hist[pc] += 1
        pcs = sorted(hist)
        where = subprocess.run(["m68k-linux-gnu-addr2line", "-e", str(binary), *map(hex, pcs)],
                               capture_output=True, text=True).stdout.splitlines()
        source = files[f"{name}.c"].splitlines()
    by_line = collections.Counter()
    for pc, w in zip(pcs, where):
        t = w.split(":")[-1].split()[0]
        by_line[int(t) if t.isdigit() else 0] += hist[pc]
    x = np.array([raw], dtype=float) * np.array([float(_step(v)) for v in rb.inputs])
    fired = int((ReferenceEngine(rb).firing(x)[0] > 0).sum())
    print(f"{name} at raw {raw}: {sum(hist.values())} instructions in {name}_eval; "
          f"{fired} of {len(rb.rules)} rules fire (reference engine)")
    print("hottest source lines (instructions, line, text):")
    for ln, c in by_line.most_common(20):
        print(f"  {c:6d}  {ln:4d}  {source[ln - 1].strip()[:88] if ln else '?'}")
    starts = [(next(i for i, line in enumerate(source, 1) if m in line), label) for label, m in MARKS
              if any(m in line for line in source)]
    helpers = next(i for i, line in enumerate(source, 1) if line.startswith("void ") and f"{name}_eval(" in line)
    phase = collections.Counter()
    for ln, c in by_line.items():
        label = "inlined helpers (asr, add_clipped) / other"
        if ln >= helpers:
            label = "prologue/epilogue"
            for start, lab in starts:
                if ln >= start:
                    label = lab
        phase[label] += c
    print("by phase:")
    for label, c in phase.most_common():
        print(f"  {label:44} {c:6d}")
    shift = sum(c for ln, c in by_line.items() if ln and "(area >> s) >= 32768" in source[ln - 1])
    print(f"  (normalising loop `for (s = 0; (area >> s) >= 32768; ++s)`: {shift})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
