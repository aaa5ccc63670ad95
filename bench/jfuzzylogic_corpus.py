"""How many of jFuzzyLogic's own FCL files (or any folder of .fcl / .fll files) fuzzyc imports.

    python bench/jfuzzylogic_corpus.py DIR       # every *.fcl and *.fll under DIR (a checkout of jFuzzyLogic)
    python bench/jfuzzylogic_corpus.py DIR --each   # and a line for each file that imports
    python bench/jfuzzylogic_corpus.py --fetch   # clone pcingola/jFuzzyLogic into build/ first
    python bench/jfuzzylogic_corpus.py DIR --recorded   # and its recorded tables (junit_*.txt)
    python bench/jfuzzylogic_corpus.py DIR --compile    # and compile's own check of each rule base

Method: every `.fcl` and `.fll` file under DIR, recursively (jFuzzyLogic's repository holds 62
`.fcl`: examples, demos and test inputs; any other folder of FCL or FLL files from other tools
works the same way, e.g. the corpus of docs/interchange.md's "FCL and FLL from other tools"), is imported as `fuzzyc import FILE` does
(`fuzzyc.interop.import_file`, which checks the result).  A file counts as
imported when that raises no `CompileError`; warnings (parts left out, universes
estimated) do not stop it.  Each file that does not import is printed with its
first error, located in the file; an exception other than `CompileError` (a bug: the
importers must answer every input with a located error) is printed as `CRASH` with its type.

`--recorded` also compares jFuzzyLogic's recorded tables: each `junit_NAME.txt`
beside (or anywhere under DIR with) a `junit_NAME.fcl`.  Its columns are inputs,
terms of the first input (degrees) and outputs (values), all x100 and rounded
(Java's Math.round, floor(v + 0.5)); fuzzyc's degrees and its reference engine's
outputs (exact, as imported) are rounded so and compared.  (jFuzzyLogic's
COG sums 1000 points min + i (max - min) / 1000; that grid is within 5.3e-5 of
the exact centroid on the tipper, far below the table's 0.005.)
`--compile` compiles every imported rule base with outputs as `fuzzyc compile` does
(`build.controllers`) and measures it with compile's own check (`verify.measure`, what
`--max-error` guards): one line each with its strategy, the output's methods and its
largest error in % of the output's range, and a count within 0.5% and refused.
The corpus is not part of fuzzyc's tests
(tests/test_jfuzzylogic.py uses our own files); this script needs it on disk.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import fuzzyc  # noqa: E402
from fuzzyc import CompileError  # noqa: E402
from fuzzyc.interop import import_file  # noqa: E402
from fuzzyc.reference import ReferenceEngine  # noqa: E402

from corpus_check import compile_each, first_error  # noqa: E402

REPOSITORY = "https://github.com/pcingola/jFuzzyLogic.git"


def corpus(folder: Path) -> list[Path]:
    """Every .fcl and .fll file under folder, in name order."""
    return sorted(p for p in folder.rglob("*") if p.suffix.lower() in (".fcl", ".fll") and p.is_file())


def measure(folder: Path, each: bool = False) -> tuple[int, int]:
    files = corpus(folder)
    ok = 0
    for path in files:
        try:
            _, warnings = import_file(path)
            ok += 1
            if each:
                print(f"imports: {path.relative_to(folder)} ({len(warnings)} warnings)")
        except CompileError as e:
            print(f"does not import: {path.relative_to(folder)}:{first_error(e)}")
        except Exception as e:  # noqa: BLE001 - a crash is a finding, not the end of the run
            print(f"CRASH: {path.relative_to(folder)}: {type(e).__name__}: {e}")
    return ok, len(files)


def compiled(folder: Path) -> None:
    within = refused = 0
    for path in corpus(folder):
        try:
            text, _ = import_file(path)
            program = fuzzyc.loads(text, path.stem + ".fuzzy")
        except Exception:  # noqa: BLE001 - counted by measure()
            continue
        got = compile_each(str(path.relative_to(folder)), program)
        within, refused = within + got[0], refused + got[1]
    print(f"{within} of {within + refused} rule bases with outputs compile within 0.5%; {refused} refused")


def compare_table(fcl: Path, table: Path) -> str:
    """One recorded table against fuzzyc's import of its .fcl: a line of figures.
    Columns naming inputs are the inputs (x100), columns naming a term of the first
    input its degrees, columns naming an output its values (all x100, rounded)."""
    rows = [line.split("\t") for line in table.read_text().strip().split("\n")]
    head, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    rb = fuzzyc.loads(import_file(fcl)[0], fcl.name + ".fuzzy").rulebase()
    inputs = {v.name: v for v in rb.inputs}
    if head[0] not in inputs:
        return f"input '{head[0]}' was left out of the import"
    var = inputs[head[0]]
    found = []
    term_columns = [j for j, n in enumerate(head) if n not in inputs and n not in {v.name for v in rb.outputs}]
    missing = [head[j] for j in term_columns if all(t.name != head[j] for t in var.terms)]
    if missing:
        return f"terms {', '.join(missing)} were left out of the import"
    if term_columns:
        x = np.clip(data[:, 0] / 100, var.lo, var.hi)
        worst = max(np.abs(np.floor(100 * next(t for t in var.terms if t.name == head[j]).membership(x) + 0.5)
                           - data[:, j]).max() for j in term_columns)
        found.append(f"{len(x)} rows x {len(term_columns)} terms: largest difference of the x100 rounded degrees "
                     f"{worst:g}")
    for k, out in enumerate(rb.outputs):
        if out.name not in head:
            continue
        if any(v.name not in head for v in rb.inputs):
            return "the table does not give every input"
        got = ReferenceEngine(rb).evaluate(data[:, [head.index(v.name) for v in rb.inputs]] / 100)[:, k]
        recorded = data[:, head.index(out.name)]
        worst = np.abs(got - recorded / 100).max()
        equal = int((np.floor(100 * got + 0.5) == recorded).sum())
        found.append(f"'{out.name}' {equal} of {len(got)} rounded values equal, largest |fuzzyc - table| {worst:.3g}")
    return "; ".join(found) or "nothing to compare"


def recorded(folder: Path) -> None:
    fcls = {p.stem: p for p in sorted(folder.rglob("junit_*.fcl"))}
    for table in sorted(folder.rglob("junit_*.txt")):
        fcl = table.with_suffix(".fcl") if table.with_suffix(".fcl").exists() else fcls.get(table.stem)
        if fcl is None:
            continue
        try:
            print(f"recorded {table.relative_to(folder)}: {compare_table(fcl, table)}")
        except CompileError as e:
            print(f"recorded {table.relative_to(folder)}: its .fcl does not import ({first_error(e)})")
        except ValueError as e:  # a table in another layout
            print(f"recorded {table.relative_to(folder)}: not compared ({e})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", type=Path, help="a folder holding .fcl / .fll files (jFuzzyLogic's, or any)")
    parser.add_argument("--each", action="store_true", help="a line for every file, also those that import")
    parser.add_argument("--fetch", action="store_true", help=f"git clone {REPOSITORY} into build/jFuzzyLogic")
    parser.add_argument("--recorded", action="store_true", help="compare jFuzzyLogic's recorded junit_*.txt tables")
    parser.add_argument("--compile", action="store_true", help="compile's own check of each rule base")
    args = parser.parse_args()
    folder = args.folder
    if args.fetch:
        folder = ROOT / "build" / "jFuzzyLogic"
        if not folder.exists():
            subprocess.run(["git", "clone", "--depth", "1", REPOSITORY, str(folder)], check=True)
    if folder is None:
        parser.error("give a folder, or --fetch")
    start = time.time()
    ok, total = measure(folder, args.each)
    share = 100 * ok / total if total else 0.0
    print(f"{ok} of {total} .fcl/.fll files import ({share:.1f}%) in {time.time() - start:.1f} s")
    if args.recorded:
        recorded(folder)
    if args.compile:
        compiled(folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
