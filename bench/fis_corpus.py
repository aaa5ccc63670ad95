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


def first_error(e: CompileError) -> str:
    d = next((d for d in e.diagnostics if d.severity == "error"), e.diagnostics[0])
    where = f"{d.span.line}:{d.span.column}" if d.span and d.span.line else ""
    return f"{where}: {d.message}" if where else f" {d.message}"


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
    from fuzzyc import build, verify

    within = refused = 0
    for path, text in imported:
        name = path.relative_to(folder)
        program = fuzzyc.loads(text, path.stem + ".fuzzy")
        for rb in program.rulebases:
            if not rb.outputs:
                continue
            try:
                [(rb, controller)] = build.controllers(program, [rb.name])
            except CompileError as e:
                print(f"compile  {name} {rb.name}: does not compile:{first_error(e)}")
                refused += 1
                continue
            _, errors = verify.measure(rb, controller)
            worst = max(e.max_percent for e in errors)
            methods = ",".join(o.method for o in controller.outputs)
            ok = worst <= 0.5  # compile's default --max-error, % of the range
            within, refused = within + ok, refused + (not ok)
            print(f"compile  {name} {rb.name}: {controller.strategy} ({methods}) "
                  f"{worst:.3f}%{'' if ok else '  REFUSED by --max-error'}")
    print(f"{within} of {within + refused} rule bases with outputs compile within 0.5%; {refused} refused")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a folder holding .fis files (searched recursively)")
    parser.add_argument("--compile", action="store_true", help="compile's own check of each rule base")
    args = parser.parse_args()
    start = time.time()
    imported = measure(args.folder)
    print(f"imported in {time.time() - start:.1f} s")
    if args.compile:
        start = time.time()
        compiled(args.folder, imported)
        print(f"compiled in {time.time() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
