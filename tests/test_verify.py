"""The equivalence harness, run on every rule file: C == Python (== CPU32), and accuracy."""

from __future__ import annotations

import os

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, m68k, verify
from fuzzyc.reference import ReferenceEngine

from conftest import RULES, raw_inputs

# the paper's accuracy target: 0.5% of each output's range everywhere checked
TARGET_PERCENT = 0.5


def _on_target() -> bool:
    if m68k.available():
        return True
    if os.environ.get("CI"):
        pytest.fail("CI must install gcc-m68k-linux-gnu and qemu-user (.ci/run does)")
    return False


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_backends_agree_on_every_rule_file(path):
    program = fuzzyc.load(path)
    for rb, controller in build.controllers(program, None):
        # (the whole raw grid of the two-input files, 2^20 points, is the main job's: `fuzzyc
        # verify rules/*.fuzzy --m68k`, which CI runs too; here every other point verify takes)
        report = verify.verify(program, rb, controller, samples=20_000, seed=1, m68k=_on_target(),
                               grid_limit=1 << 16)
        assert report.points > 20_000
        assert report.mismatch_count == 0, verify.render_report(report)
        assert report.m68k_mismatches == 0
        for error in report.errors:
            assert error.max_percent <= TARGET_PERCENT, error


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_surface_strategy_agrees_too(path):
    program = fuzzyc.load(path)
    for rb, controller in build.controllers(program, None, "surface", 4096):
        report = verify.verify(program, rb, controller, samples=5_000, seed=2, grid_limit=1 << 16)
        assert report.mismatch_count == 0, verify.render_report(report)


def test_points_include_prototypes_bounds_and_out_of_range():
    program = fuzzyc.load(RULES[0])
    rb = program.rulebase()
    raw = verify.points(rb, samples=100, seed=0)
    for i, var in enumerate(rb.inputs):
        lo, hi = round(var.lo / var.resolution), round(var.hi / var.resolution)
        column = set(raw[:, i].tolist())
        assert {lo, hi, lo - 1, hi + 1, -32768, 32767} <= column
        for term in var.terms:
            assert round(term.peak / var.resolution) in column


def test_a_small_grid_is_checked_whole(write):
    path = write("g.fuzzy", """rulebase g {
        input x 0 .. 50 { step 1 partition A@0 B@20 C@50 }
        input y 0 .. 30 { step 1 partition N@0 P@30 }
        output u 0 .. 1 { partition L@0 H@1 default 0 }
        if x is A and y is N then u is L
        if x is C or y is P then u is H
    }""")
    rb = fuzzyc.load(path).rulebase()
    raw = verify.points(rb, samples=0, seed=0)
    inside = {tuple(r) for r in raw.tolist() if 0 <= r[0] <= 50 and 0 <= r[1] <= 30}
    assert len(inside) == 51 * 31


def test_a_mismatch_is_reported_and_fails(monkeypatch, run_cli):
    program = fuzzyc.load(RULES[0])
    rb = program.rulebase()
    (controller,) = [c for _, c in build.controllers(program, None)]
    real_render = verify.render

    def tampered(c, target):
        files = real_render(c, target)
        name = f"{c.name}.py"
        files[name] = files[name].replace("    return result.T\n", "    result[:, ::97] += 1\n    return result.T\n", 1)
        return files

    monkeypatch.setattr(verify, "render", tampered)
    report = verify.verify(program, rb, controller, samples=2000, seed=0)
    assert report.mismatch_count > 0 and not report.ok
    assert "verdict: MISMATCH" in verify.render_report(report)
    raw, c_out, py_out = report.mismatches[0]
    assert c_out != py_out


def test_overlapping_rules_of_contour_tracking_are_named():
    path = next(p for p in RULES if p.stem == "contour_tracking")
    rb = fuzzyc.load(path).rulebase()
    overlapped = dict(verify.overlapped_rules(rb))
    # appendix B: row 2 (LOW - - VL VL) and row 6 (- - HIGH - -) overlap at SLR0 = HIGH
    row2, row6 = rb.rules[1].line, rb.rules[5].line
    assert row6 in overlapped[row2] and row2 in overlapped[row6]
    path_tracking = fuzzyc.load(next(p for p in RULES if p.stem == "path_tracking")).rulebase()
    assert verify.overlapped_rules(path_tracking) == []


def test_verify_cli(run_cli):
    result = run_cli("verify", RULES[0], "--samples", "1000")
    assert result.returncode == 0, result.stderr
    assert "C and Python mismatches: 0" in result.stdout and "agree bit for bit" in result.stdout


MIXED = """\
rulebase mix {
    inference { and = product }
    input x 0 .. 10 { partition A@0 B@4 C@10 }
    input y -5 .. 5 { step 0.1 partition N@-5 Z@0 P@5 }
    output u 0 .. 1 { term L = singleton(0.1) term M = singleton(0.5) term H = singleton(0.9) default 0.5 }
    output v -1 .. 1 { partition L@-1 Z@0 H@1 default 0 }
    if x is A and y is not N then u is L, v is H weight 0.5
    if x is B or y is P then u is M
    if x is C and y is N then u is H, v is L
    if y is Z then v is Z weight 0.8
}
"""


@pytest.mark.parametrize("text", [MIXED, MIXED.replace("and = product", "and = min"),
                                  "\n".join(line for line in MIXED.splitlines() if "output v" not in line)
                                  .replace(", v is H", "").replace(", v is L", "")
                                  .replace("if y is Z then v is Z weight 0.8", "")],
                         ids=["product-mixed-outputs", "min-mixed-outputs", "singletons-only"])
def test_weights_negation_or_product_and_singletons_agree(write, text):
    path = write("mix.fuzzy", text)
    program = fuzzyc.load(path)
    ((rb, controller),) = build.controllers(program, None)
    assert controller.strategy == "rules"
    report = verify.verify(program, rb, controller, samples=2000, seed=3, m68k=_on_target())
    assert report.points > 1001 * 101  # the whole raw grid is small enough to check
    assert report.mismatch_count == 0 and report.m68k_mismatches == 0, verify.render_report(report)
    for error in report.errors:
        assert error.max_percent <= TARGET_PERCENT, error


SPLIT = """
rulebase split {
    input x 0 .. 10 { partition L@0 H@10 }
    output y 0 .. 100 {
        term A = triangle(0, 5, 10)
        term B = triangle(90, 95, 100)
        default 50
    }
    inference { defuzzify = bisector }
    if x is L then y is A
    if x is H then y is B
}
"""


def test_a_bisector_that_splits_the_area_to_its_resolution_is_one():
    """At x = 5 each far piece holds half the area: the exact bisector is A's end (10), and
    90, B's start, splits the area as well, so it is not an 80% error but a bisector
    (counted as hanging).  At x = 4.99 A holds 0.501 of it, more than 2^-11 off a half:
    there 90 is an error; and an output 3 off a well-defined bisector stays 3 off."""
    rb = fuzzyc.loads(SPLIT, "split.fuzzy").rulebases[0]
    x_step, y_step = float(verify._step(rb.inputs[0])), float(verify._step(rb.outputs[0]))
    raw = np.round(np.array([[5.0], [4.99], [2.0]]) / x_step).astype(np.int64)
    exact = ReferenceEngine(rb).evaluate(raw * x_step)[:, 0]
    assert exact[0] == pytest.approx(10.0) and exact[1] < 10.0 and exact[2] < 10.0
    out = np.round(np.array([90.0, 90.0, exact[2] + 3.0]) / y_step).astype(np.int64)[:, None]
    for rows, percent, hanging in (([0], 0.0, 1), ([1], 80.0, 0), ([2], 3.0, 0)):
        [error] = verify.accuracy(rb, raw[rows], out[rows])
        assert error.max_percent == pytest.approx(percent, abs=0.5) and error.hanging == hanging, (rows, error)


TIED_PEAKS = """
rulebase tied {{
    input x 0 .. 10 {{ partition lo@0 hi@10 }}
    input z 0 .. 10 {{ partition lo@0 hi@10 }}
    output y 0 .. 100 {{
        term A = triangle(0, 20, 40)
        term B = triangle(59.996, 80, 100)
        default 50
    }}
    inference {{ defuzzify = {method}  resolution = 100 }}
    if x is hi then y is A
    if z is hi then y is B
}}
"""


@pytest.mark.parametrize("method, tie, wrong, wrong_percent", [("smallest_of_maxima", 19.5, 15.0, 64.5),
                                                                ("mean_of_maxima", 50.0, 35.0, 15.0)])
def test_maxima_that_tie_to_the_resolution_are_maxima(method, tie, wrong, wrong_percent):
    """Both rules fire at 1; on the reference's 100 midpoints A's apex is seen at 0.975 (19.5
    and 20.5) and B's at 0.975005 (79.5): the exact smallest and mean of maxima are 79.5, B's.
    A's 19.5 is 5e-6 below the top: it is the smallest of maxima of a set changed by 1e-5,
    and 50 the mean of maxima of the set raised to its top where it is within 2^-15 of it
    (19.5, 20.5, 79.5, 80.5): both are counted as hanging, not as a 60% and a 29.5% error.
    An output that is no maximum of any such set stays an error: 15 (at 0.75), and 35 for the
    mean, 15 from the nearest such mean (and 44.5 from the exact one)."""
    rb = fuzzyc.loads(TIED_PEAKS.format(method=method), "tied.fuzzy").rulebases[0]
    x_step, y_step = float(verify._step(rb.inputs[0])), float(verify._step(rb.outputs[0]))
    raw = np.round(np.array([[10.0, 10.0]]) / x_step).astype(np.int64)
    assert ReferenceEngine(rb).evaluate(raw * x_step)[0, 0] == pytest.approx(79.5)
    for output, percent, hanging in ((tie, 0.0, 1), (wrong, wrong_percent, int(method == "mean_of_maxima"))):
        out = np.round(np.array([[output]]) / y_step).astype(np.int64)
        [error] = verify.accuracy(rb, raw, out)
        assert error.max_percent == pytest.approx(percent, abs=0.1) and error.hanging == hanging, (output, error)


GAP = """
rulebase gap {
    input x 0 .. 1 { partition lo@0 hi@1 }
    input z 0 .. 1 { partition lo@0 hi@1 }
    output y 0 .. 100 {
        term A = triangle(0, 10, 20)
        term B = triangle(80, 90, 100)
        default 50
    }
    if x is hi then y is A
    if z is hi then y is B
}
"""


def test_the_max_error_diagnostic_names_the_worst_point_and_thin_firing():
    """No rule covers x and z both low: near 0 both rules fire thinly, and the output is the
    ratio of two strengths of a few dozen Q15 steps (at x = 0.001, z = 0.002: 0.58% off).  The
    measurement keeps the worst point, its compiled and exact output and its strongest rule's
    strength, and compile's diagnostic names them and the gap in the rules' cover."""
    from fuzzyc import build
    from fuzzyc.cli import _check_errors
    from fuzzyc.diagnostics import CompileError

    program = fuzzyc.loads(GAP, "gap.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    raw = raw_inputs(rb, [[0.001, 0.002], [0.5, 0.5], [1.0, 0.0]])
    python = verify.load_python_module(verify.render(controller, "python")["gap.py"], "gap")
    [error] = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert [name for name, _ in error.worst] == ["x", "z"]
    assert [v for _, v in error.worst] == pytest.approx([0.001, 0.002], abs=1e-4)
    assert error.strongest == pytest.approx(0.002, abs=1e-4)
    assert verify.error_line(error).endswith("%); worst at x = 0.001, z = 0.002")  # (and no hanging note)
    assert abs(error.compiled - error.exact) >= error.max_error - 1e-9  # (the error may be the rounded reference's)
    assert error.max_percent > 0.5
    with pytest.raises(CompileError) as refused:
        _check_errors([(rb, controller)], {"gap": (len(raw), [error])}, 0.5)
    text = str(refused.value)
    assert "worst at x = 0.001, z = 0.002:" in text and "every rule fires below 0.002 there" in text, text


def test_a_smallest_of_maxima_inside_a_plateau_stays_an_error():
    """A clipped plateau is flat in the exact set as in any set its strengths can give: B clipped
    at 0.75 tops on 7.5 .. 8.5, and 8 is on its top but not its smallest point: 0.5 off (5%), not
    a maximum of a nearby set; 7.5 is the exact one."""
    rb = fuzzyc.loads("""
rulebase plateau {
    input x 0 .. 10 { partition L@0 H@10 }
    output y 0 .. 10 {
        term A = triangle(0, 2, 4)
        term B = triangle(6, 8, 10)
        default 5
    }
    inference { defuzzify = smallest_of_maxima }
    if x is L then y is A
    if x is H then y is B
}
""", "plateau.fuzzy").rulebases[0]
    x_step, y_step = float(verify._step(rb.inputs[0])), float(verify._step(rb.outputs[0]))
    raw = np.round(np.array([[7.5]]) / x_step).astype(np.int64)
    for output, percent in ((8.0, 5.0), (7.5, 0.0)):
        [error] = verify.accuracy(rb, raw, np.round(np.array([[output]]) / y_step).astype(np.int64))
        assert error.max_percent == pytest.approx(percent, abs=0.06) and error.hanging == 0, (output, error)
