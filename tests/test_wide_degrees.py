"""Wide (Q30) degrees from the fuzzifiers where the rules leave term combinations uncovered
(ir: fuzzify, wide; lower_wide._needs_wide_degrees).

Under `and = min` (or a product) a rule base whose rules do not cover every combination of one term per
input fires, near an uncovered combination's peaks, only rules through the other terms'
edges: all of them as thinly as the inputs are close to the peaks (jFuzzyLogic's robot.fcl:
every rule below 1e-3 at its worst points).  The centroid is then a ratio of such strengths,
which Q15 degrees (a degree of 2e-4 is 6.6 steps) carry a rounding of several percent into.
The fuzzifiers give Q30 degrees there, folded by min in Q30 into the wide level formats.
"""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir, lower_log, m68k, verify

from conftest import compiled_and_verified

OUTPUT = ("    output y 0 .. 10 { term lo = triangle(0, 1, 2)  term mid = triangle(3, 5, 7)  "
          "term hi = triangle(8, 9, 10)  default 5 }\n")
# (a L, b L) is covered by no rule: near a = b = 0 only the first two fire, each through an edge
RULES = ("    if a is L and b is H then y is lo weight 0.7\n"
         "    if a is H and b is L then y is hi weight 0.3\n"
         "    if a is H and b is H then y is mid\n")
STRONG = ("    input a 0 .. 1 { step 0.0002  term L = triangle(0, 0, 1)  term H = triangle(0, 1, 1) }\n"
          "    input b 0 .. 1 { step 0.0002  term L = triangle(0, 0, 1)  term H = triangle(0, 1, 1) }\n")
FUZZIFIERS = {
    "segment tables": ("or = max", STRONG, RULES),
    "corners": ("or = max",  # not strong partitions: each term from its corners
                "    input a 0 .. 1 { step 0.0002  term L = triangle(0, 0, 0.6)  term H = triangle(0, 1, 1) }\n"
                "    input b 0 .. 1 { step 0.0002  term L = trapezoid(0, 0, 0.1, 1)  term H = triangle(0, 0.7, 1) }\n",
                RULES),
    "degree table, 'is not', alternatives": (  # a gaussian input, and an OR folded into one strength
        "or = probabilistic_sum",
        STRONG + "    input c 0 .. 1 { step 0.0002  term L = gaussian(0, 0.3)  term H = gaussian(1, 0.3) }\n",
        "    if a is L and b is not L then y is lo weight 0.7\n"
        "    if a is H and b is L or c is H and a is H then y is hi weight 0.3\n"
        "    if a is H and b is H then y is mid\n"),
}


def _text(or_op: str, inputs: str, rules: str) -> str:
    return ("rulebase sparse {\n    inference { and = min " + or_op + " implication = min aggregation = max "
            "defuzzify = centroid }\n" + inputs + OUTPUT + rules + "}\n")


def _thin_raw(rb, count: int = 300) -> np.ndarray:
    """Points 1 .. 8 raw steps from the uncovered corner a = b = 0 (every rule below 2e-3)."""
    rng = np.random.default_rng(5)
    raw = np.zeros((count, len(rb.inputs)), dtype=np.int64)
    for k, var in enumerate(rb.inputs):
        raw[:, k] = rng.integers(1, 9, size=count) if var.name in ("a", "b") else rng.integers(0, 5001, size=count)
    return raw


@pytest.mark.parametrize("and_op", ["min", "product"])
def test_a_sparse_cover_passes_compiles_check_with_wide_degrees(and_op):
    """Compile's own check (verify.measure): 0.959% (min) and 0.503% (product) of the range
    with Q15 degrees, at points a raw step or two beside the uncovered corner; within 0.5%
    (0.100%, 0.107%) with wide ones."""
    text = _text(*FUZZIFIERS["segment tables"]).replace("and = min", "and = " + and_op)
    [(rb, controller)] = build.controllers(fuzzyc.loads(text, "sparse.fuzzy"), None)
    assert controller.wide_degrees
    assert all(i.chain is not None and i.chain.edge_widths for i in controller.inputs)
    _, [error] = verify.measure(rb, controller)
    assert error.max_percent < 0.5, error


def test_the_report_says_why_the_fuzzifiers_are_wide(run_cli, tmp_path):
    sparse, gaussian = tmp_path / "sparse.fuzzy", tmp_path / "tails.fuzzy"
    sparse.write_text(_text(*FUZZIFIERS["segment tables"]))
    gaussian.write_text(GAUSSIAN.replace("AND", "min").replace("NOT ", "").replace("S)", "1.2)"))
    result = run_cli("compile", sparse, gaussian, "-o", tmp_path / "out", "--report")
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.splitlines() if "fuzzifiers: Q30 degrees" in line]
    assert len(lines) == 2 and "term combination uncovered" in lines[0]
    assert "-log2 degree tables" not in lines[0]
    assert "-log2 degree tables for x, y; the strengths scaled by the strongest rule's" in lines[1]
    covered = tmp_path / "covered.fuzzy"  # every combination covered: Q15 degrees, no such line
    inference, inputs, rules = FUZZIFIERS["segment tables"]
    covered.write_text(_text(inference, inputs, rules + "    if a is L and b is L then y is mid\n"))
    result = run_cli("compile", covered, "-o", tmp_path / "out2", "--report")
    assert result.returncode == 0 and "rules strategy" in result.stdout and "fuzzifiers:" not in result.stdout


@pytest.mark.parametrize("case", FUZZIFIERS)
def test_wide_degrees_agree_in_c_and_python_and_keep_thin_ratios(case):
    text = _text(*FUZZIFIERS[case])
    if case == "corners":  # and the product of wide degrees (ir: strength)
        text = text.replace("and = min", "and = product")
    controller, report = compiled_and_verified(text, samples=200)
    assert controller.wide_degrees
    assert report.mismatch_count == 0, verify.render_report(report)  # C == Python (both paths)
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    raw = _thin_raw(rb)
    python = verify.load_python_module(build.render(controller, "python")["sparse.py"], "sparse")
    batch = python.eval_raw(raw)
    assert batch[:, 0].std() > 0  # the thin rules decide, not the default
    [error] = verify.accuracy(rb, raw, batch)
    assert error.max_percent < 0.2, error
    assert [python.eval_raw(row).tolist() for row in raw[:60]] == batch[:60].tolist()


def test_a_complete_cover_or_another_and_keeps_q15_degrees():
    """Every combination covered (the strongest rule fires at least 1/2 (min) or 2^-n
    (product) times its weight wherever the inputs are), or an AND other than min and
    product: the fuzzifiers stay Q15."""
    complete = _text("or = max", STRONG, RULES + "    if a is L and b is L then y is mid\n")
    [(_, controller)] = build.controllers(fuzzyc.loads(complete, "complete.fuzzy"), None)
    assert not controller.wide_degrees
    assert not any(i.chain.edge_widths for i in controller.inputs)
    einstein = _text("or = max", STRONG, RULES).replace("and = min", "and = einstein_product")
    [(_, controller)] = build.controllers(fuzzyc.loads(einstein, "einstein.fuzzy"), None)
    assert not controller.wide_degrees


# gaussian inputs whose rules leave (x high, y high) uncovered: at x = y = 10 every rule fires
# in the gaussians' tails (2e-7 at s = 1.8, below a Q15 step; 8e-16 at s = 1.2, below 2^-30)
GAUSSIAN = """rulebase tails {
    inference { and = AND  defuzzify = weighted_average }
    input x 0 .. 10 { term low = gaussian(0, S)  term high = gaussian(10, S) }
    input y 0 .. 10 { term low = gaussian(0, S)  term high = gaussian(10, S) }
    output z 0 .. 10 { term a = singleton(0)  term b = singleton(5)  term c = singleton(10)  default 0 }

    if x is low and y is low then z is a
    if x is high and y is low then z is b
    if x is low and y is NOT high then z is c
}
"""


@pytest.mark.parametrize("and_op, s", [("min", "1.2"), ("product", "1.8")])
def test_gaussian_tails_take_log_tables(and_op, s):
    """Degree tables of -log2 of the degree (ir: fuzzify, wide, table), under min scaled by the
    strongest rule's (ir: fuzzify, scaled): compile's check 25.2% (min, s = 1.2) and 17.9%
    (product, s = 1.8) of the range with Q15 tables; 0.059% and 0.058% with log tables (min
    unscaled: 28.3%, its rules below 2^-30 at the corner)."""
    text = GAUSSIAN.replace("AND", and_op).replace("NOT ", "").replace("S)", s + ")")
    controller, report = compiled_and_verified(text, samples=200)
    assert controller.wide_degrees and all(i.table is not None and i.table.log for i in controller.inputs)
    assert controller.log_scaled
    assert report.mismatch_count == 0, verify.render_report(report)  # C == Python (both paths)
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    _, [error] = verify.measure(rb, controller)
    assert error.max_percent < 0.5, error
    python = verify.load_python_module(build.render(controller, "python")["tails.py"], "tails")
    corner = np.array([[1000 - k, 1000 - j] for k in range(0, 40, 3) for j in range(0, 40, 3)], dtype=np.int64)
    batch = python.eval_raw(corner)  # every rule below 1e-10 there at s = 1.2
    assert [python.eval_raw(row).tolist() for row in corner] == batch.tolist()
    [error] = verify.accuracy(rb, corner, batch)
    assert error.max_percent < 0.5, error
    var, table = rb.inputs[0], controller.inputs[0].table
    g = np.arange(controller.inputs[0].raw_hi - controller.inputs[0].raw_lo + 1)
    exact = np.stack([t.membership(g * 0.01) for t in var.terms]) * 2.0 ** 30
    wide = lower_log.log_table_degrees(table, g, len(var.terms))
    deep = exact >= 2.0 ** 10  # down to 2^-20: within 2^-10 of itself
    assert (np.abs(wide - exact)[deep] <= exact[deep] * 2.0 ** -10).all()


# OR-ed alternatives under a probabilistic sum: rows OR-ed into one strength, so not scaled
OR_ED = ("  or = probabilistic_sum", "if x is high and y is low then z is b",
                "if x is high and y is low or x is low and y is high then z is b")


@pytest.mark.parametrize("and_op, s, scaled", [("min", "1.2", True), ("product", "1.2", True), ("min", "1.8", False)])
def test_is_not_on_a_gaussian_near_its_peak_reads_its_own_table(and_op, s, scaled):
    """'is not T' beside the uncovered (x high, y high): at x = y = 10 the thin rule `y is not
    high` fires near T's peak, where 1 - degree is 1e-5 and 2^30 - degree from a log table (to
    2^-10 of itself) would be off by all of it; it reads its own table of -log2(1 - degree) on the
    raw grid (ir: fuzzify, wide, not), scaled under min too.  Compile's check with the Q15 tables
    (and Q15 degrees) it kept before: 25.2% (min), 49.8% (product), 17.8% (unscaled: OR-ed
    alternatives, s = 1.8); now 0.058%, 0.064%, 0.066%; C == Python (and the CPU32 where qemu
    is installed)."""
    text = GAUSSIAN.replace("AND", and_op + ("" if scaled else OR_ED[0])).replace("S)", s + ")")
    text = text if scaled else text.replace(OR_ED[1], OR_ED[2])
    program = fuzzyc.loads(text, "t.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert controller.wide_degrees and controller.log_scaled == scaled
    assert all(i.table is not None and i.table.log for i in controller.inputs)
    [(negated, values)] = controller.inputs[1].nots  # y is not high
    assert negated == 1 and len(values) == controller.inputs[1].raw_hi - controller.inputs[1].raw_lo + 1
    assert values[-1] == ir.LOG_ZERO and values[0] == 0  # (1 - degree: 0 at the peak, 1 far from it)
    g = np.arange(len(values) - 1)
    exact = -np.log2(1.0 - rb.inputs[1].terms[1].membership(g * 0.01)) * 1024
    assert (np.abs(np.array(values[:-1]) - exact) <= 0.5).all()
    report = verify.verify(program, rb, controller, samples=200, grid_limit=0, m68k=m68k.available())
    assert report.mismatch_count == 0 and report.ok, verify.render_report(report)
    assert report.m68k_points > 0 or not m68k.available()
    _, [error] = verify.measure(rb, controller)
    assert error.max_percent < 0.5, error
    python = verify.load_python_module(build.render(controller, "python")["tails.py"], "tails")
    corner = np.array([[1000 - k, 1000 - j] for k in range(0, 40, 3) for j in range(0, 40, 3)], dtype=np.int64)
    batch = python.eval_raw(corner)  # the negated term near its peak, every rule thin
    assert batch[:, 0].std() > 0
    assert [python.eval_raw(row).tolist() for row in corner] == batch.tolist()
    [error] = verify.accuracy(rb, corner, batch)
    assert error.max_percent < 0.5, error


COVER = """rulebase cover {
    inference { and = min  defuzzify = weighted_average }
    input x -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    input y -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    output z 0 .. 10 { term a = singleton(0)  term b = singleton(4)  term c = singleton(7)  term d = singleton(10)  default 0 }

    if x is low and y is low then z is a
    if x is low and y is high then z is b
    if x is high and y is low then z is c
    if x is high and y is high then z is d
}
"""


def test_a_complete_cover_of_gaussians_thin_at_the_edges_takes_log_tables():
    """Every combination covered, but beyond the outer centres every term of a gaussian input
    is thin (at x = -4 both below 3.4e-4), so every rule is (lower_wide._thin_cover): compile's
    check 2.723% with Q15 tables, 0.056% with scaled log tables."""
    controller, report = compiled_and_verified(COVER, samples=200)
    assert controller.wide_degrees and controller.log_scaled
    assert report.mismatch_count == 0, verify.render_report(report)
    _, [error] = verify.measure(fuzzyc.loads(COVER, "t.fuzzy").rulebases[0], controller)
    assert error.max_percent < 0.5, error


# three gaussian inputs under a product AND, rules with don't-cares: far from the centres the
# rules multiply tails of different counts (at x = 9, y = u = -4: 1e-13 and below), so degrees
# scaled alike would scale the strengths by different powers (one per literal)
LARSEN = """rulebase larsen {
    inference { and = product  implication = IMPLICATION  aggregation = max  defuzzify = DEFUZZIFY }
    input x -4 .. 9 { term low = gaussian(0, 1)  term mid = gaussian(2.5, 1)  term high = gaussian(5, 1) }
    input y -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    input u -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    output z -4 .. 9 { TERMS  default 0 }

    if x is high and u is high then z is a
    if x is mid and y is high and u is low then z is b
    if x is low then z is c
}
"""


GAUSSIAN_TERMS = "term a = gaussian(5, 1)  term b = gaussian(2.5, 1)  term c = gaussian(0, 1)"


@pytest.mark.parametrize("implication, defuzzify, terms", [
    ("product", "weighted_average", "term a = singleton(5)  term b = singleton(2.5)  term c = singleton(0)"),
    ("product", "centroid", GAUSSIAN_TERMS), ("min", "centroid", GAUSSIAN_TERMS)])
def test_a_product_of_log_degrees_keeps_the_ratios_of_rules_with_dont_cares(implication, defuzzify, terms):
    """Under a product AND the scaled strengths are exp2 of each rule's sum of -log2 degrees less
    the least sum (ir: fuzzify, scaled), and a set clipped by min takes log samples raised at
    the same scale (ir: sampled, log samples): compile's check 7.164% (points), 2.638% (product
    implication on gaussians) and 7.756% (min implication) with unscaled log tables, 0.044%,
    0.052% and 0.121% scaled; C == Python."""
    text = LARSEN.replace("IMPLICATION", implication).replace("DEFUZZIFY", defuzzify).replace("TERMS", terms)
    controller, report = compiled_and_verified(text, samples=200)
    assert controller.wide_degrees and controller.log_scaled
    assert all(o.sample_logs == (implication == "min") for o in controller.outputs)
    assert report.mismatch_count == 0, verify.render_report(report)
    rb = fuzzyc.loads(text, "t.fuzzy").rulebases[0]
    _, [error] = verify.measure(rb, controller)
    assert error.max_percent < 0.5, error
    python = verify.load_python_module(build.render(controller, "python")["larsen.py"], "larsen")
    far = np.array([[900 - k, -400 + j, -400 + j] for k in range(0, 60, 7) for j in range(0, 60, 7)], dtype=np.int64)
    batch = python.eval_raw(far)  # every rule below 2^-30 there
    assert [python.eval_raw(row).tolist() for row in far] == batch.tolist()
    [error] = verify.accuracy(rb, far, batch)
    assert error.max_percent < 0.5, error


# a complete cover under a product AND, with don't-cares and 'is not' on a gaussian (no
# uncovered combination, so log tables): at x = 9, y = -4 every rule is below 2^-30
NOTTED = """rulebase notted {
    inference { and = product  implication = min  aggregation = max  defuzzify = centroid }
    input x -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    input y -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    input u -4 .. 9 { term low = gaussian(0, 1)  term high = gaussian(5, 1) }
    output z -4 .. 9 { term a = gaussian(5, 1)  term b = gaussian(2.5, 1)  term c = gaussian(0, 1)  default 0 }

    if x is low and y is low then z is c
    if x is low and y is high and u is not low then z is b
    if x is low and y is high and u is low then z is a
    if x is high and u is high then z is a
    if x is high and u is low then z is b
}
"""


# NOTTED on 13,001 raw values: its 'is not' table would exceed lower_wide.NOT_ENTRIES
FINE_NOTTED = NOTTED.replace("-4 .. 9 {", "-4 .. 9 { step 0.001")


@pytest.mark.parametrize("text, own", [(NOTTED, True), (FINE_NOTTED, False)])
def test_is_not_on_a_scaled_product_takes_the_log_of_its_complement(text, own):
    """'is not T' under a scaled product adds -log2(1 - degree), from its own table (ir: fuzzify,
    wide, not: 0.122%) or, where that would be too large, from the wide degree's complement (ir:
    fuzzify, scaled, log_not: 0.091% on 13,001 raw values); compile's check 4.198% unscaled;
    C == Python."""
    controller, report = compiled_and_verified(text, samples=200)
    assert controller.log_scaled and any(lit != 0xFF and lit & 0x80 for r in controller.rules for lit in r.literals)
    assert any(i.nots for i in controller.inputs) == own
    assert report.mismatch_count == 0, verify.render_report(report)
    _, [error] = verify.measure(fuzzyc.loads(text, "t.fuzzy").rulebases[0], controller)
    assert error.max_percent < 0.5, error
