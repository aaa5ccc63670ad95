"""Hedges in conclusions compile table-driven: `then y is very T` concludes T at very(strength).

The rules strategy hedges each rule's wide strength (after its weight) per output, in int32
(ir: hedges): `very` and `extremely` by an exactly rounded square of the Q30 strength,
`somewhat` and `seldom` by a bit-by-bit square root of the strength scaled into 2^28 .. 2^30
(15 bits however thin), `any` as 1.  Hand-made bases per hedge and a chain (`very very`,
`very somewhat`), singleton and centroid outputs, min and product AND: the default strategy
takes the rules, the error against the reference engine stays within 0.5% of the range at
verify's points, C = Python (batch and one row).  fuzzylite's sugeno_tip_calculator, the one
fuzzylite example a surface got wrong by more than 0.5%, is among them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, ir, m68k, verify

from conftest import compiled_and_verified

SINGLETONS = "term lo = singleton(1)  term mid = singleton(5)  term hi = singleton(9)"
TRIANGLES = "term lo = triangle(0, 2, 5)  term mid = triangle(2, 5, 8)  term hi = triangle(5, 8, 10)"


def hedged_base(hedges, settings: str) -> str:
    """Three overlapping input terms and two trapezoids; a centroid output y and a
    singleton output z (weighted average); three of the five rules hedge their
    conclusions, with hedges[0], [1] and [2], the last rule weighted (the hedge takes
    the weighted strength)."""
    h1, h2, h3 = (hedges, hedges, hedges) if isinstance(hedges, str) else hedges
    return f"""rulebase h {{
    inference {{ {settings}  implication = min  defuzzify = centroid }}
    input a 0 .. 10 {{ term lo = triangle(0, 0, 6)  term mid = triangle(2, 5, 8)  term hi = triangle(4, 10, 10) }}
    input b 0 .. 10 {{ term lo = trapezoid(0, 0, 3, 7)  term hi = trapezoid(3, 7, 10, 10) }}
    output y 0 .. 10 {{ {TRIANGLES}  default 5 }}
    output z 0 .. 10 {{ defuzzify = weighted_average  {SINGLETONS}  default 5 }}
    if a is lo and b is lo then y is {h1} lo, z is {h1} lo
    if a is mid then y is {h2} mid, z is {h2} mid
    if a is hi and b is hi then y is hi, z is hi
    if a is hi and b is lo then y is {h3} mid, z is {h3} hi weight 0.7
    if a is lo and b is hi then y is mid, z is mid
}}
"""


def _checked(text: str, samples: int = 200):
    """Compiled with the default strategy and verified: the controller, its report, and
    whether the one-row Python gives the batch's integers on 40 points."""
    controller, report = compiled_and_verified(text, samples=samples)
    python = verify.load_python_module(build.render(controller, "python")["h.py"], "h")
    raw = np.random.default_rng(0).integers(0, 101, (40, 2))
    one_row = [python.eval_raw(row).tolist() for row in raw] == python.eval_raw(raw).tolist()
    return controller, report, one_row


# every hedge under a Q15 and a wide AND, and under max and sum aggregation
CASES = [(("very", "somewhat", "seldom"), "and = min  aggregation = max"),
         (("extremely", "very very", "very somewhat"), "and = product  aggregation = max"),
         (("somewhat", "extremely", "very"), "and = einstein_product  aggregation = max"),
         (("seldom", "very", "somewhat"), "and = product  aggregation = sum"),
         (("very very", "seldom", "extremely"), "and = min  aggregation = sum")]


@pytest.mark.parametrize("hedges, settings", CASES)
def test_hedged_conclusions_take_the_rules_within_half_a_percent(hedges, settings):
    controller, report, one_row = _checked(hedged_base(hedges, settings))
    assert controller.strategy == "rules", controller.why
    assert [o.method for o in controller.outputs] == ["centroid", "singletons"]
    assert sum(1 for r in controller.rules if r.hedges) == 3
    assert report.mismatch_count == 0, verify.render_report(report)
    assert one_row
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)


def test_the_hedge_is_what_moves_the_output():
    """The same base without its hedges gives other outputs: the hedges are compiled, not dropped."""
    outputs = []
    for hedge in ("", "very", "somewhat"):
        program = fuzzyc.loads(hedged_base(hedge, "and = min  aggregation = max"), "h.fuzzy")
        [(_, controller)] = build.controllers(program, None)
        python = verify.load_python_module(build.render(controller, "python")["h.py"], "h")
        outputs.append(python.evaluate(a=3.5, b=4))
    plain, very, somewhat = outputs
    # rules 1 and 2 fire at 0.42 and 0.5, both concluding hedged terms
    for name in ("y", "z"):
        assert very[name] != plain[name] and somewhat[name] != plain[name] and very[name] != somewhat[name]


def test_the_hedges_are_exact_integers():
    """The generated Python's hedges (the C's arithmetic) against the exact values: `very`
    is w^2 / 2^30 rounded, `somewhat` within half a unit of its root's last bit (15 bits of
    sqrt(w) for any w > 0), one value and a row of them alike."""
    program = fuzzyc.loads(hedged_base(("very", "somewhat", "very"), "and = product  aggregation = max"), "h.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    python = verify.load_python_module(build.render(controller, "python")["h.py"], "h")
    w = np.concatenate([np.arange(0, 70), (1 << 29) + np.arange(-3, 4), (1 << 30) - np.arange(0, 5),
                        np.random.default_rng(1).integers(0, (1 << 30) + 1, 3000)]).astype(np.int64)
    very = [python._hedged(int(v), 1) for v in w]
    assert very == [(int(v) ** 2 + (1 << 29)) >> 30 for v in w]
    assert python._np_hedged(w, 1).tolist() == very
    somewhat = np.array([python._hedged(int(v), 3) for v in w])
    assert python._np_hedged(w, 3).tolist() == somewhat.tolist()
    exact = np.sqrt(w.astype(float) * 2.0 ** 30)
    bits = np.maximum(0, (30 - np.frexp(w.astype(float))[1]) // 2)  # the scaling k: the root's last bit is 2^(15-k)
    assert (np.abs(somewhat - exact) <= 2.0 ** (14 - bits) + 1e-6).all()
    assert python._hedged(1 << 30, 3) == 1 << 30 and python._hedged(0, 3) == 0


WEIGHTED_SUM = """rulebase ws {
    inference { and = product  defuzzify = weighted_sum }
    input a 0 .. 10 { partition lo@0 mid@5 hi@10 }
    input b 0 .. 10 { partition lo@0 hi@10 }
    output z 0 .. 10 { term lo = singleton(1)  term hi = singleton(9)  default 5 }
    if a is lo and b is lo then z is HEDGE lo
    if a is mid then z is hi
    if a is hi and b is hi then z is HEDGE hi
}
"""


def test_a_weighted_sum_takes_very_but_not_a_hedge_that_raises_strengths():
    """The weighted sum bounds its sum by the partitions of unity: `very` (x^2 <= x) keeps
    it, `somewhat` can raise a strength past it, so that base takes a surface, saying why."""
    controller, report = compiled_and_verified(WEIGHTED_SUM.replace("HEDGE", "very"), samples=200)
    assert controller.strategy == "rules", controller.why
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.5, verify.render_report(report)
    program = fuzzyc.loads(WEIGHTED_SUM.replace("HEDGE", "somewhat"), "ws.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    assert controller.strategy == "surface"
    assert "the hedge 'somewhat' in the conclusion on line 6 can raise" in controller.why


def test_compile_reports_the_rules_strategy(run_cli, write, tmp_path):
    path = write("h.fuzzy", hedged_base("very", "and = min  aggregation = max"))
    result = run_cli("compile", path, "-o", tmp_path / "out", "--report")
    assert result.returncode == 0, result.stderr
    assert "rule base h: rules strategy" in result.stdout and "conclusion hedges" in result.stdout
    assert "surface" not in result.stdout


def _tip_calculator() -> Path:
    fuzzylite = pytest.importorskip("fuzzylite")
    return Path(fuzzylite.__file__).parent / "examples" / "takagi_sugeno" / "octave" / "sugeno_tip_calculator.fll"


def test_sugeno_tip_calculator_compiles_table_driven_within_half_a_percent():
    """fuzzylite's example (Einstein product, `AverageTip is very extremely Low`): a control
    surface of 7,776 bytes was 1.6% of the range off; the rules are within 0.03% (measured)."""
    from fuzzyc.interop import import_fll

    path = _tip_calculator()
    controller, report = compiled_and_verified(import_fll(path.read_text(), str(path)), samples=300)
    assert controller.strategy == "rules", controller.why
    assert {o.method for o in controller.outputs} == {"singletons"}
    assert report.mismatch_count == 0, verify.render_report(report)
    assert max(e.max_percent for e in report.errors) < 0.5, verify.render_report(report)


@pytest.mark.skipif(not m68k.available(), reason="needs m68k-linux-gnu-gcc and qemu-m68k (.ci/run installs them)")
def test_hedged_conclusions_agree_on_the_cpu32():
    """Every hedge in one base (the square roots' loops among them), under a product AND."""
    text = hedged_base(("very", "somewhat", "seldom"), "and = product  aggregation = max")
    text = text.replace("y is hi, z is hi", "y is extremely hi, z is any hi")
    program = fuzzyc.loads(text, "h.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    assert controller.strategy == "rules"
    report = verify.verify(program, rb, controller, samples=200, m68k=True, grid_limit=0)
    assert report.ok and report.m68k_points > 0, verify.render_report(report)


def test_the_ir_holds_each_conclusions_hedges_innermost_first():
    """`very somewhat mid` is very(somewhat(strength)): somewhat's code first, in the lowest
    bits of the backends' uint16; a conclusion without hedges in a hedged rule is ()."""
    text = hedged_base(("very", "very somewhat", "seldom"), "and = min  aggregation = max")
    text = text.replace("y is very lo, z is very lo", "y is very lo, z is lo")
    program = fuzzyc.loads(text, "h.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    very, somewhat, seldom = (ir.HEDGE_CODES[h] for h in ("very", "somewhat", "seldom"))
    assert [r.hedges for r in controller.rules] == [((very,), ()), ((somewhat, very), (somewhat, very)), (),
                                                    ((seldom,), (seldom,)), ()]
    assert ir.packed_hedges(controller.rules[1]) == (somewhat | very << ir.HEDGE_BITS,) * 2
    assert ir.packed_hedges(controller.rules[2]) == (0, 0)


def test_a_condition_on_a_term_whose_rules_hedge_their_conclusion_takes_a_surface():
    """Inlined, a condition on an output's term is the `or` of its rules' conditions: a hedge
    on those rules' conclusions would be lost, so the rules strategy says no."""
    text = hedged_base("very", "and = min  aggregation = max").replace(
        "    if a is lo and b is hi then y is mid, z is mid\n",
        "    if a is lo and b is hi then y is mid, z is mid\n    if y is lo then z is hi\n")
    program = fuzzyc.loads(text, "h.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    assert controller.strategy == "surface"
    assert "a condition on 'y is lo' reads rules with hedged conclusions" in controller.why
