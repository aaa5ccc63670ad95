"""Conditions on outputs (chained rules), hedges in conclusions and `is any`:
their meaning in the reference engine, the checker's loop error, FLL import
(fuzzylite's rule order and hedge carry-over) and export, and compilation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build
from fuzzyc.interop import export_fcl, export_fll, import_fll, import_fll_with_warnings
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified, pyfuzzylite_outputs

TRIANGLES = """
        term LOW = triangle(0, 0.25, 0.5)
        term MEDIUM = triangle(0.25, 0.5, 0.75)
        term HIGH = triangle(0.5, 0.75, 1)"""

DIMMER = f"""rulebase Dimmer {{
    input Ambient 0 .. 1 {{
        partition DARK@0.25 MEDIUM@0.5 BRIGHT@0.75
    }}
    output Power 0 .. 1 {{{TRIANGLES}
        default 0
    }}
    output Inverse 0 .. 1 {{{TRIANGLES}
        default 0
    }}
    if Power is LOW then Inverse is HIGH
    if Power is MEDIUM then Inverse is MEDIUM
    if Power is HIGH then Inverse is LOW
    if Ambient is DARK then Power is HIGH
    if Ambient is MEDIUM then Power is MEDIUM
    if Ambient is BRIGHT then Power is very LOW
    if Ambient is any then Inverse is somewhat MEDIUM weight 0.1
}}
"""


def dimmer():
    return fuzzyc.loads(DIMMER, "dimmer.fuzzy").rulebase()


def test_a_condition_on_an_output_reads_the_degree_its_rules_gave():
    rb = dimmer()
    engine = ReferenceEngine(rb)
    x = np.linspace(0, 1, 101)[:, None]
    f = engine.firing(x)
    dark, medium, bright = (rb.input("Ambient").term(t).membership(x[:, 0]) for t in ("DARK", "MEDIUM", "BRIGHT"))
    # rules 1-3 read Power's degrees: LOW from rule 6 (very: squared), MEDIUM rule 5, HIGH rule 4
    assert np.allclose(f[:, 0], bright ** 2) and np.allclose(f[:, 1], medium) and np.allclose(f[:, 2], dark)
    assert np.allclose(f[:, 6], 0.1)  # `Ambient is any`, weight 0.1
    # Inverse's MEDIUM: max of rule 2 and somewhat(0.1) of the `any` rule
    assert rb.rules[6].hedges_for("Inverse") == ("somewhat",)
    out = engine.evaluate([[0.375]])[0]
    plain = fuzzyc.loads(DIMMER.replace("somewhat MEDIUM weight 0.1", "MEDIUM weight 0.5"), "d.fuzzy").rulebase()
    assert out[1] == pytest.approx(ReferenceEngine(plain).evaluate([[0.375]])[0][1], abs=1e-12)  # 0.5 either way
    assert out[0] == pytest.approx(0.625)  # Power: HIGH and MEDIUM at 0.5


def test_an_output_that_reads_itself_through_another_is_an_error():
    text = DIMMER.replace("if Ambient is DARK then Power is HIGH", "if Inverse is LOW then Power is HIGH")
    with pytest.raises(fuzzyc.CompileError) as error:
        fuzzyc.loads(text, "loop.fuzzy")
    messages = [d.message for d in error.value.diagnostics]
    assert any("depends on itself (" in m and "Power -> Inverse -> Power" in m or
               "Inverse -> Power -> Inverse" in m for m in messages), messages


def test_show_round_trips_hedged_conclusions_and_any():
    rb = dimmer()
    text = fuzzyc.format.rulebase(rb)
    assert "Inverse is somewhat MEDIUM weight 0.1" in text and "if Ambient is any then" in text
    again = fuzzyc.loads(text, "again.fuzzy").rulebase().rules
    assert [replace(r, line=0) for r in again] == [replace(r, line=0) for r in rb.rules]


def test_chained_rules_compile_to_a_surface_that_c_and_python_agree_on():
    controller, report = compiled_and_verified(DIMMER)
    assert controller.strategy == "surface"
    assert report.mismatch_count == 0
    assert max(e.max_percent for e in report.errors) < 0.1


FLL_CHAIN = """Engine: chain
InputVariable: Ambient
  range: 0.000 1.000
  term: DARK Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: BRIGHT Triangle 0.500 0.750 1.000
OutputVariable: Power
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 200
  default: 0
  term: LOW Triangle 0.000 0.250 0.500
  term: MEDIUM Triangle 0.250 0.500 0.750
  term: HIGH Triangle 0.500 0.750 1.000
OutputVariable: Tip
  range: 0.000 20.000
  aggregation: Maximum
  defuzzifier: WeightedAverage
  default: 0
  term: low Constant 5
  term: high Constant 15
RuleBlock:
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if Ambient is DARK then Power is HIGH and Tip is very high
  rule: if Ambient is MEDIUM then Power is MEDIUM
  rule: if Ambient is BRIGHT then Power is LOW
  rule: if Power is LOW or Power is somewhat MEDIUM then Tip is low
  rule: if Ambient is any then Tip is extremely high with 0.2
"""


def test_fll_chains_and_conclusion_hedges_agree_with_pyfuzzylite():
    source, warnings = import_fll_with_warnings(FLL_CHAIN, "chain.fll")
    rb = fuzzyc.loads(source, "chain.fuzzy").rulebase()
    assert rb.rules[0].hedges_for("Power") == () and rb.rules[0].hedges_for("Tip") == ("very",)
    x = np.linspace(0, 1, 257)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - pyfuzzylite_outputs(FLL_CHAIN, x)).max() < 1e-12
    # exported and read by pyfuzzylite: the same outputs
    exported = export_fll(rb)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - pyfuzzylite_outputs(exported, x)).max() < 1e-12
    assert not warnings  # the hedge is on the last conclusion: nothing carried


def test_fuzzylite_carries_conclusion_hedges_on_and_the_import_writes_them_out():
    text = FLL_CHAIN.replace("then Power is HIGH and Tip is very high", "then Tip is very high and Power is HIGH")
    source, warnings = import_fll_with_warnings(text, "carry.fll")
    assert any("applies the hedges of earlier conclusions to 'Power'" in w.message for w in warnings)
    rb = fuzzyc.loads(source, "carry.fuzzy").rulebase()
    assert rb.rules[0].hedges_for("Power") == ("very",)
    x = np.linspace(0, 1, 257)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - pyfuzzylite_outputs(text, x)).max() < 1e-12
    # fuzzyc's own meaning (each conclusion its own hedges) exports as one FLL rule per conclusion
    own = fuzzyc.loads(source.replace("Power is very HIGH", "Power is HIGH"), "own.fuzzy").rulebase()
    exported = export_fll(own)
    assert "then Tip is very high\n" in exported and "then Power is HIGH\n" in exported
    assert np.abs(ReferenceEngine(own).evaluate(x[:, None]) - pyfuzzylite_outputs(exported, x)).max() < 1e-12


def test_export_puts_rules_reading_an_output_after_the_rules_concluding_it():
    rb = dimmer()  # written with the chained rules first
    for exported in (export_fll(rb), export_fcl(rb)):
        lines = [line for line in exported.splitlines() if "Power" in line and ("rule" in line or "RULE" in line)]
        concluding = [i for i, line in enumerate(lines) if "then Power" in line or "THEN Power" in line]
        reading = [i for i, line in enumerate(lines) if "if Power" in line or "IF Power" in line]
        assert max(concluding) < min(reading), exported
    x = np.linspace(0, 1, 129)
    # fuzzyc's exact centroid exports as fuzzylite's midpoint rule at a high resolution
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - pyfuzzylite_outputs(export_fll(rb), x)).max() < 1e-7


def test_fll_rule_reading_an_output_before_its_rules_is_an_error_at_that_rule():
    text = FLL_CHAIN.replace("  rule: if Power is LOW or Power is somewhat MEDIUM then Tip is low\n", "")
    text = text.replace("  rule: if Ambient is DARK", "  rule: if Power is LOW then Tip is low\n  rule: if Ambient is DARK")
    with pytest.raises(fuzzyc.CompileError) as error:
        import_fll(text, "order.fll")
    [d] = [d for d in error.value.diagnostics if d.severity == "error"]
    assert "reads 'Power is LOW' before the rule on line" in d.message
    line = text.splitlines().index("  rule: if Power is LOW then Tip is low") + 1
    assert d.span.line == line


def test_is_not_any_reads_back_and_imports():
    text = DIMMER.replace("if Ambient is any then", "if Ambient is not any then")
    rb = fuzzyc.loads(text, "d.fuzzy").rulebase()
    assert "if Ambient is not any then" in fuzzyc.format.rulebase(rb)
    assert np.all(ReferenceEngine(rb).firing(np.linspace(0, 1, 11)[:, None])[:, 6] == 0)
    fll = FLL_CHAIN.replace("if Ambient is any then", "if Ambient is not any then")
    assert "is not any then" in import_fll(fll, "n.fll")


def test_fll_any_before_a_term_in_a_conclusion_is_a_hedge():
    source = import_fll(FLL_CHAIN.replace("then Tip is extremely high", "then Tip is any high"), "a.fll")
    assert "Tip is any high" in source


def test_fll_rule_may_read_a_term_whose_rules_all_came_before():
    # Power's MEDIUM and LOW are concluded before the reading rule; a HIGH rule after it is fine
    text = FLL_CHAIN.replace("  rule: if Ambient is DARK then Power is HIGH and Tip is very high\n", "")
    text = text.replace("with 0.2\n", "with 0.2\n  rule: if Ambient is DARK then Power is HIGH and Tip is very high\n")
    rb = fuzzyc.loads(import_fll(text, "late.fll"), "late.fuzzy").rulebase()
    x = np.linspace(0, 1, 101)
    assert np.abs(ReferenceEngine(rb).evaluate(x[:, None]) - pyfuzzylite_outputs(text, x)).max() < 1e-12


def test_a_rule_differing_only_in_a_conclusion_hedge_is_not_a_repeat():
    text = DIMMER.replace("if Ambient is BRIGHT then Power is very LOW",
                          "if Ambient is BRIGHT then Power is very LOW\n    if Ambient is BRIGHT then Power is LOW")
    with pytest.raises(fuzzyc.CompileError, match="same conditions as the rule on line .* but different consequents"):
        fuzzyc.loads(text, "d.fuzzy")


def test_coverage_does_not_call_rules_for_different_outputs_overlapping():
    from fuzzyc import coverage

    report = coverage.analyse(dimmer())
    # Ambient's rules set Power, the chained ones Inverse: where both fire, neither is a compromise
    assert report.overlaps and all(set(o.first.consequents) & set(o.second.consequents) for o in report.overlaps)


def test_fit_applies_conclusion_hedges():
    from fuzzyc import fit

    text = """rulebase f {
    input x 0 .. 1 { partition lo@0 hi@1 }
    output y 0 .. 10 { term a = singleton(2) term b = singleton(8) default 0 }
    inference { defuzzify = weighted_sum  aggregation = sum }
    if x is lo then y is very a
    if x is hi then y is b
}
"""
    rb = fuzzyc.loads(text, "f.fuzzy").rulebase()
    x = np.linspace(0, 1, 21)[:, None]
    a = fit.design(rb, x)["y"]
    assert np.allclose(a @ np.array([2.0, 8.0]), ReferenceEngine(rb).evaluate(x)[:, 0])


SMOOTH = """rulebase s {
    inference { and = product  aggregation = sum  defuzzify = weighted_sum  smooth = true }
    input x 0 .. 1 { bspline order 3 a b c d }
    output y 0 .. 1 { term lo = singleton(0)  term hi = singleton(1)  default 0 }
    if x is a then y is lo
    if x is b then y is very hi
    if x is c then y is hi
    if x is d then y is lo
}
"""


@pytest.mark.parametrize("hedge", ["somewhat", "seldom"])
def test_smooth_rejects_square_root_hedges(hedge):
    fuzzyc.loads(SMOOTH, "s.fuzzy")  # very (x^2) keeps the surface smooth
    with pytest.raises(fuzzyc.CompileError, match=f"the hedge '{hedge}' is a square root"):
        fuzzyc.loads(SMOOTH.replace("y is very hi", f"y is {hedge} hi"), "s.fuzzy")
    with pytest.raises(fuzzyc.CompileError, match=f"the hedge '{hedge}' is a square root"):
        fuzzyc.loads(SMOOTH.replace("if x is c then", f"if x is {hedge} c then"), "s.fuzzy")


CHAIN_RULES = """rulebase Dimmer {
    input Ambient 0 .. 1 { partition DARK@0.25 MEDIUM@0.5 BRIGHT@0.75 }
    input Room 0 .. 10 { partition small@0 big@10 }
    output Power 0 .. 1 { partition LOW@0.25 MEDIUM@0.5 HIGH@0.75 default 0 }
    output Inverse 0 .. 1 { partition LOW@0.25 MEDIUM@0.5 HIGH@0.75 default 0 }
    if Power is LOW then Inverse is HIGH
    if Power is MEDIUM and Room is big then Inverse is MEDIUM
    if Power is not HIGH then Inverse is LOW
    if Ambient is DARK or Room is big then Power is HIGH
    if Ambient is MEDIUM then Power is MEDIUM
    if Ambient is BRIGHT and Room is small then Power is LOW
}
"""


def test_chained_rules_inline_into_the_rules_strategy():
    controller, report = compiled_and_verified(CHAIN_RULES, samples=2000)
    assert controller.strategy == "rules"
    # Power is HIGH has two alternatives, so 'not HIGH' is one conjunction and 'Power is MEDIUM' one:
    # the IR has a rule per alternative of each inlined condition
    assert [r.line for r in controller.rules] == [6, 7, 8, 9, 9, 10, 11]
    assert report.mismatch_count == 0 and max(e.max_percent for e in report.errors) < 0.2


@pytest.mark.parametrize("change, reason", [
    ("then Power is MEDIUM\n", "then Power is MEDIUM weight 0.5\n"),
    ("if Power is LOW then", "if Power is very LOW then"),
])
def test_chained_rules_the_rules_strategy_cannot_inline_take_a_surface(change, reason):
    program = fuzzyc.loads(CHAIN_RULES.replace(change, reason), "c.fuzzy")
    [(_, controller)] = build.controllers(program, None)
    assert controller.strategy == "surface"
