"""Each output folds its terms' levels its own way (ir: levels), and the reported RAM.

A rule base may hold a Mamdani output under max aggregation beside a Takagi-Sugeno
output that sums its rules (fuzzylite's hybrid engines): each output's levels fold by
max or by sum as its aggregation says, in the C, the one-row Python and the batch
Python alike, so such a base compiles table-driven instead of through a control
surface.  The reported RAM (`compile --report`, NAME_STACK_BYTES) counts every
automatic array of the C evaluation; it is held against gcc's -fstack-usage.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, interop, verify
from fuzzyc.backends import c as c_backend
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified
from random_bases import random_base
from test_compound_conditions import compound
from test_takagi_sugeno import NO_TERMS
from test_wide_degrees import GAUSSIAN, OR_ED

HYBRID = """rulebase hybrid {
    inference { and = AND  implication = min  aggregation = max  defuzzify = centroid }
    input d 0 .. 100 {
        term near = trapezoid(0, 0, 20, 60)
        term mid = triangle(20, 50, 80)
        term far = trapezoid(40, 80, 100, 100)
    }
    input a -1 .. 1 {
        term left = trapezoid(-1, -1, -0.6, 0.2)
        term ahead = triangle(-0.5, 0, 0.5)
        term right = trapezoid(-0.2, 0.6, 1, 1)
    }
    output speed 0 .. 10 {
        term slow = triangle(0, 2, 5)
        term cruise = trapezoid(3, 4.5, 6, 7.5)
        term fast = triangle(5, 8, 10)
        default 0
    }
    output turn -1 .. 1 {
        term l = singleton(-1)
        term z = singleton(0)
        term r = singleton(1)
        aggregation = sum
        defuzzify = weighted_average
        default 0
    }
    if d is near and a is left then speed is slow, turn is r
    if d is near and a is ahead then speed is slow, turn is r
    if d is near then turn is r
    if d is mid and a is right then speed is cruise, turn is l
    if d is mid and a is ahead then speed is cruise, turn is z
    if d is far then speed is fast, turn is z
    if d is far and a is right then speed is fast, turn is z
    if a is left then turn is r
}
"""


def _tipper() -> str:
    fl = pytest.importorskip("fuzzylite")
    text, _ = interop.import_file(Path(fl.__file__).parent / "examples" / "hybrid" / "tipper.fll")
    return text


def test_hybrid_tipper_compiles_table_driven_within_half_a_percent():
    """fuzzylite's hybrid/tipper: mTip (max, centroid) beside tsTip (no aggregation: a sum,
    weighted average).  It took an 8,100-byte control surface (0.239% and 0.069% of the range)."""
    program = fuzzyc.loads(_tipper(), "tipper.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert controller.strategy == "rules", controller.why
    assert [(o.name, o.level_fold) for o in controller.outputs] == [("mTip", "max"), ("tsTip", "sum")]
    assert controller.sizes.rom < 1024
    report = verify.verify(program, rb, controller, samples=500, seed=1, grid_limit=0)
    assert report.mismatch_count == 0, verify.render_report(report)
    assert all(e.max_percent < 0.5 for e in report.errors), report.errors


# the same outputs over strong partitions, turn by a weighted sum of points a third of its range
# (its levels in Q15, not normalised: the other conversion back from the wide levels)
WEIGHTED_SUM = (HYBRID.replace("defuzzify = weighted_average", "defuzzify = weighted_sum")
                .replace("singleton(-1)", "singleton(-0.3)").replace("singleton(1)", "singleton(0.3)")
                .replace("""term near = trapezoid(0, 0, 20, 60)
        term mid = triangle(20, 50, 80)
        term far = trapezoid(40, 80, 100, 100)""", "partition near@0 mid@50 far@100")
                .replace("""term left = trapezoid(-1, -1, -0.6, 0.2)
        term ahead = triangle(-0.5, 0, 0.5)
        term right = trapezoid(-0.2, 0.6, 1, 1)""", "partition left@-1 ahead@0 right@1"))
FOLDED = {  # Q15 strengths and wide ones (the batch Python folds each its own way)
    "min": (HYBRID.replace("AND", "min"), "singletons"),
    "product": (HYBRID.replace("AND", "product"), "singletons"),
    "weighted_sum": (WEIGHTED_SUM.replace("AND", "min"), "weighted_sum"),
}


@pytest.mark.parametrize("case", sorted(FOLDED))
def test_a_centroid_under_max_beside_points_under_sum(case):
    text, method = FOLDED[case]
    controller, report = compiled_and_verified(text)
    assert controller.strategy == "rules", controller.why
    speed, turn = controller.outputs
    assert (speed.method, speed.level_fold, speed.sum_shift) == ("centroid", "max", 0)
    assert (turn.method, turn.level_fold, turn.sum_shift) == (method, "sum", 2)  # 'r': four rules
    assert report.mismatch_count == 0, verify.render_report(report)
    assert all(e.max_percent < 0.5 for e in report.errors), report.errors
    # the fold matters: turn's levels taken by max would be more than 0.5% of its range away
    rb = fuzzyc.loads(text, "hybrid.fuzzy").rulebases[0]
    as_max = fuzzyc.loads(text.replace("aggregation = sum\n", ""), "max.fuzzy").rulebases[0]
    x = np.stack(np.meshgrid(np.linspace(0, 100, 41), np.linspace(-1, 1, 41)), axis=-1).reshape(-1, 2)
    apart = np.abs(ReferenceEngine(rb).evaluate(x)[:, 1] - ReferenceEngine(as_max).evaluate(x)[:, 1]).max()
    assert apart / 2 > 0.005


# ---------------------------------------------------------------- the reported RAM

# bases whose C declares the arrays of each path (tests/test_misra.py RANDOM_SEEDS): the
# centroid with overlaps, lifted (lift), maxima (read_maxima's ends), sampled sets folded rule
# by rule, summed maxima (fired rules, kinks), centres of sums (rule_area, rule_moment) and
# lifted ones (rule_lift), a probabilistic sum's summed maxima on wide strengths (13); linear
# terms and an input without terms (offset, a spare degree slot); and the two folds of a hybrid base
STACK_BASES = {f"random{seed}": random_base(seed) for seed in (0, 1, 10, 52, 78, 47, 13)}
STACK_BASES.update(no_terms=NO_TERMS, hybrid=HYBRID.replace("AND", "product"),
                   conditions=compound("min", "bounded_sum"),  # the condition programs' stack
                   # 'is not' tables (nl, ir: fuzzify, wide, not): scaled (with lg) and unscaled
                   not_scaled=GAUSSIAN.replace("AND", "min").replace("S)", "1.2)"),
                   not_unscaled=GAUSSIAN.replace("AND", "min" + OR_ED[0]).replace("S)", "1.8)").replace(OR_ED[1], OR_ED[2]))


def _stack_usage(compiler: str, flags: list[str], files: dict[str, str], name: str, directory: Path) -> int:
    """gcc's -fstack-usage of NAME_eval: its frame, with every defuzzifier inlined at -O2."""
    for file, text in files.items():
        (directory / file).write_text(text)
    subprocess.run([compiler, "-std=c99", "-O2", *flags, "-fstack-usage", "-c", f"{name}.c"], cwd=directory,
                   check=True, capture_output=True)
    rows = [line.split("\t") for line in (directory / f"{name}.su").read_text().splitlines()]
    callees = {where.rsplit(":", 1)[1]: int(size) for where, size, _ in rows}
    assert callees, rows
    return callees[f"{name}_eval"]


# (compiler, flags, the most bytes it may spend beyond the figure on saved registers and
# spills): the robot's CPU32 spent 4 to 68 on these bases (68: random52's summed maxima, whose
# kinks' evaluation, summed_at, gcc inlines with 8 bytes more than the loop it was); x86-64 spends 56 on its return
# address and six saved registers before any spill, and 8 per spilled pointer (32 to 128).
# Without the red zone, which would hide the frame of an x86-64 leaf function.
COMPILERS = {"cpu32": ("m68k-linux-gnu-gcc", ["-mcpu=cpu32"], 72), "host": ("gcc", ["-mno-red-zone"], 128)}


@pytest.fixture(scope="module")
def stack_controllers():
    """Each base of STACK_BASES lowered once: (its reported RAM, its C files, its name)."""
    result = {}
    for name, text in STACK_BASES.items():
        [(_, controller)] = build.controllers(fuzzyc.loads(text, f"{name}.fuzzy"), None, "rules")
        result[name] = (controller.sizes.ram, c_backend.render(controller), controller.name)
    return result


@pytest.mark.parametrize("target", sorted(COMPILERS))
def test_reported_ram_is_the_evaluation_stack_within_a_margin(tmp_path, stack_controllers, target):
    compiler, flags, margin = COMPILERS[target]
    if shutil.which(compiler) is None:
        pytest.skip(f"needs {compiler}")
    measured = {}
    for name, (ram, files, c_name) in stack_controllers.items():
        (tmp_path / name).mkdir()
        measured[name] = (ram, _stack_usage(compiler, flags, files, c_name, tmp_path / name))
    assert all(ram <= usage <= ram + margin for ram, usage in measured.values()), measured
