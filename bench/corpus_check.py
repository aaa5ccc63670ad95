"""What the corpus benchmarks (jfuzzylogic_corpus.py, fis_corpus.py) share: the first error of a
refusal as a located line, and each imported rule base compiled and measured by compile's own
check (`verify.measure`, what --max-error guards), a line a rule base."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fuzzyc import CompileError, build, verify  # noqa: E402

MAX_ERROR = 0.5  # compile's default --max-error, % of the range


def first_error(e: CompileError) -> str:
    d = next((d for d in e.diagnostics if d.severity == "error"), e.diagnostics[0])
    where = f"{d.span.line}:{d.span.column}" if d.span and d.span.line else ""
    return f"{where}: {d.message}" if where else f" {d.message}"


def compile_each(label: str, program) -> tuple[int, int]:
    """Each rule base of `program` with outputs compiled as `fuzzyc compile` does and measured:
    (within MAX_ERROR, refused), a line printed for each; a crash counts as refused."""
    within = refused = 0
    for rb in program.rulebases:
        if not rb.outputs:
            continue
        try:
            [(rb, controller)] = build.controllers(program, [rb.name])
            _, errors = verify.measure(rb, controller)
        except CompileError as e:
            print(f"compile {label} {rb.name}: does not compile:{first_error(e)}")
            refused += 1
            continue
        except Exception as e:  # noqa: BLE001 - a crash is what these benchmarks look for
            print(f"compile {label} {rb.name}: CRASH: {type(e).__name__}: {e}")
            refused += 1
            continue
        worst = max(e.max_percent for e in errors)
        methods = ",".join(o.method for o in controller.outputs)
        ok = worst <= MAX_ERROR
        within, refused = within + ok, refused + (not ok)
        print(f"compile {label} {rb.name}: {controller.strategy} ({methods}) "
              f"{worst:.3f}%{'' if ok else '  REFUSED by --max-error'}")
    return within, refused
