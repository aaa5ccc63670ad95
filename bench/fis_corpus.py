"""How many real MATLAB / Octave .fis files fuzzyc imports, and how they compile.

    python bench/fis_corpus.py DIR              # every *.fis under DIR, recursively
    python bench/fis_corpus.py DIR --compile    # and compile's own check of each rule base

Method: every `.fis` file under DIR (a corpus of files written by MATLAB's Fuzzy
Logic Toolbox, Octave's fuzzy-logic-toolkit or by hand, gathered from public
repositories; not part of fuzzyc's repository, whose tests use their own
snippets) is imported as `fuzzyc import FILE` does (`fuzzyc.interop.import_file`,
which checks the result).  One line a file: `imported` (with its warning count)
or `refused` with the first error, located in the file.  Any other exception is
a bug in the importer and is printed as `CRASH` with its type.

`--compile` compiles every imported rule base with outputs as `fuzzyc compile`
does (`build.controllers`) and measures it with compile's own check
(`verify.measure`, what `--max-error` guards): one line each with its strategy,
the output's methods and its largest error in % of the output's range, and a
count within 0.5% (compile's default `--max-error`) and refused.

`--fuzzylite` also evaluates every imported file with fuzzylite 6's own FIS importer
(Debian's libfuzzylite-dev through tests/fuzzylite6/evaluate.cpp, built into build/ with
g++) and fuzzyc's reference engine, both at fuzzylite's 2000 midpoints (`sampling =
fuzzylite`, not MATLAB's grid), on 300 random inputs: the share of inputs where fuzzylite
fires a rule and the largest difference there in % of the output's range.  fuzzylite reads
a zero-padded parameter row's extra zero as the term's height, so MATLAB 5's padded files
fire nothing there (its own converted FLL of them keeps the first parameters, as fuzzyc).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fuzzyc  # noqa: E402
from fuzzyc import CompileError  # noqa: E402
from fuzzyc.interop import import_file  # noqa: E402

from corpus_check import compile_each, first_error  # noqa: E402


def measure(folder: Path) -> list[tuple[Path, str]]:
    """(file, imported .fuzzy text) of each file that imports; prints a line a file."""
    files = sorted(folder.rglob("*.fis"))
    ok: list[tuple[Path, str]] = []
    refused = crashed = 0
    for path in files:
        name = path.relative_to(folder)
        try:
            text, warnings = import_file(path)
        except CompileError as e:
            refused += 1
            print(f"refused  {name}:{first_error(e)}")
            continue
        except Exception as e:  # noqa: BLE001 - a crash is what this benchmark looks for
            crashed += 1
            print(f"CRASH    {name}: {type(e).__name__}: {e}")
            continue
        ok.append((path, text))
        print(f"imported {name}" + (f" ({len(warnings)} warnings)" if warnings else ""))
    share = 100 * len(ok) / len(files) if files else 0.0
    print(f"{len(ok)} of {len(files)} .fis files import ({share:.1f}%); {refused} refused, {crashed} crashed")
    return ok


def compiled(folder: Path, imported: list[tuple[Path, str]]) -> None:
    within = refused = 0
    for path, text in imported:
        got = compile_each(str(path.relative_to(folder)), fuzzyc.loads(text, path.stem + ".fuzzy"))
        within, refused = within + got[0], refused + got[1]
    print(f"{within} of {within + refused} rule bases with outputs compile within 0.5%; {refused} refused")


def against_fuzzylite(folder: Path, imported: list[tuple[Path, str]], resolution: int = 2000) -> None:
    import re
    import shutil
    import subprocess

    import numpy as np

    from fuzzyc.reference import ReferenceEngine

    if shutil.which("g++") is None or not Path("/usr/include/fl/Headers.h").exists():
        print("--fuzzylite needs g++ and libfuzzylite-dev")
        return
    exe = ROOT / "build" / "fuzzylite6_evaluate"
    exe.parent.mkdir(exist_ok=True)
    subprocess.run(["g++", "-O1", "-o", str(exe), str(ROOT / "tests" / "fuzzylite6" / "evaluate.cpp"), "-lfuzzylite"],
                   check=True)
    for path, text in imported:
        name = path.relative_to(folder)
        text = re.sub(r"\n\s*(resolution = \d+|sampling = matlab)", "", text)
        text = text.replace("smooth = false", f"smooth = false\n        resolution = {resolution}")
        rb = fuzzyc.loads(text, path.stem + ".fuzzy").rulebases[0]
        if not rb.rules or not rb.outputs:
            print(f"fuzzylite {name}: no rules")
            continue
        x = np.random.default_rng(7).uniform([v.lo for v in rb.inputs], [v.hi for v in rb.inputs],
                                             (300, len(rb.inputs)))
        rows = "\n".join(" ".join(repr(float(v)) for v in row) for row in x) + "\n"
        run = subprocess.run([str(exe), str(path), str(resolution)], input=rows, capture_output=True, text=True)
        if run.returncode:
            print(f"fuzzylite {name}: fuzzylite 6 does not read it: {run.stderr.strip().splitlines()[-1][:120]}")
            continue
        theirs = np.array([[float(v) for v in line.split()] for line in run.stdout.strip().split("\n")])
        fired = np.isfinite(theirs)
        if not fired.any():
            print(f"fuzzylite {name}: fuzzylite 6 fires no rule")
            continue
        span = np.array([v.hi - v.lo for v in rb.outputs])
        worst = (np.abs(ReferenceEngine(rb).evaluate(x) - theirs) / span)[fired].max()
        print(f"fuzzylite {name}: fires at {fired.mean():.0%} of the inputs, largest difference {100 * worst:.2g}%")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a folder holding .fis files (searched recursively)")
    parser.add_argument("--compile", action="store_true", help="compile's own check of each rule base")
    parser.add_argument("--fuzzylite", action="store_true", help="compare with fuzzylite 6's own FIS importer")
    args = parser.parse_args()
    start = time.time()
    imported = measure(args.folder)
    print(f"imported in {time.time() - start:.1f} s")
    if args.compile:
        start = time.time()
        compiled(args.folder, imported)
        print(f"compiled in {time.time() - start:.1f} s")
    if args.fuzzylite:
        against_fuzzylite(args.folder, imported)
    return 0


if __name__ == "__main__":
    sys.exit(main())
