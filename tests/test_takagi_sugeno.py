"""Takagi-Sugeno outputs: linear terms in the language, the reference engine,
the fixed-point backends (bit for bit), and FLL; inputs without terms."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, format as fmt, verify
from fuzzyc.interop import export_fll, import_fll
from fuzzyc.reference import ReferenceEngine

from test_check import assert_error, loc

TS = """rulebase ts {
    inference {
        and = product
        defuzzify = weighted_average
    }
    input x -5 .. 5 {
        partition low@-5 high@5
    }
    input y 0 .. 10 {
        partition near@0 far@10
    }
    output z -20 .. 20 {
        term down = linear(x = -1, y = 0.5, -1)
        term up = linear(x = 1, 2)
        term flat = singleton(3)
        default 0
    }
    table {
        x    y    -> z
        low  -    -> down
        high near -> up
        high far  -> flat
    }
}
"""


def _model(text: str) -> fuzzyc.model.RuleBase:
    return fuzzyc.loads(text, "ts.fuzzy").rulebases[0]


def _terms(rb) -> list:
    """Every output term without its source line."""
    return [(t.name, t.shape, t.params, t.coefficients) for v in rb.outputs for t in v.terms]


def _by_hand(x: float, y: float) -> float:
    low, high = (5 - x) / 10, (x + 5) / 10
    near, far = (10 - y) / 10, y / 10
    weights = np.array([low, high * near, high * far])
    points = np.array([-x + 0.5 * y - 1, x + 2, 3])
    return float(weights @ points / weights.sum())


@pytest.mark.parametrize("x, y", [(1, 3), (-4.5, 9), (5, 0), (0, 5)])
def test_weighted_average_of_linear_terms_by_hand(x, y):
    assert ReferenceEngine(_model(TS))(x=x, y=y)["z"] == pytest.approx(_by_hand(x, y), abs=1e-12)


def test_canonical_text_round_trips():
    rb = _model(TS)
    text = fmt.rulebase(rb)
    assert "term down = linear(x = -1, y = 0.5, -1)" in text
    again = _model(text)
    assert _terms(again) == _terms(rb)
    assert [(r.antecedent, r.then) for r in again.rules] == [(r.antecedent, r.then) for r in rb.rules]


@pytest.mark.parametrize("old, new, fragment, needle", [
    ("linear(x = 1, 2)", "linear(x = 1, w = 2)", "'w' is not an input of rule base 'ts'", "w = 2"),
    ("linear(x = 1, 2)", "linear(x = 1, x = 2)", "input 'x' has two coefficients", "x = 2"),
    ("linear(x = 1, 2)", "linear(z = 1, 2)", "'z' is an output; a linear term weighs", "z = 1"),
    ("linear(x = 1, 2)", "linear(x = 1, 2, 3)", "linear takes one constant after its named", "3)"),
    ("linear(x = 1, 2)", "linear(x = 4, 2)", "term 'up' ranges over -18 .. 22 across the inputs' universes, "
                                            "beyond the universe -20 .. 20 of 'z'", "linear(x = 4"),
    ("singleton(3)", "singleton(x = 3)", "singleton takes numbers only", "x = 3"),
    ("partition near@0 far@10", "term near = linear(x = 1)", "linear terms are for outputs", "linear(x = 1)"),
])
def test_linear_term_diagnostics(old, new, fragment, needle):
    text = TS.replace(old, new, 1)
    assert_error(text, fragment, loc(text, needle))


def test_the_widening_hint_names_the_universe_needed():
    text = TS.replace("linear(x = 1, 2)", "linear(x = 4, 2)", 1)
    diag = assert_error(text, "term 'up' ranges over", loc(text, "linear(x = 4"))
    assert "widen the universe of 'z' to -20 .. 22" in diag.hint


VARIANTS = {
    "max": TS,
    "sum": TS.replace("and = product", "and = product\n        aggregation = sum", 1)
             .replace("high far  -> flat", "high far  -> flat\n        high -    -> up", 1),
    "weighted_sum": TS.replace("weighted_average", "weighted_sum", 1),
}


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_compiled_linear_outputs_agree_bit_for_bit(write, variant):
    program = fuzzyc.load(write(f"{variant}.fuzzy", VARIANTS[variant].replace("rulebase ts", f"rulebase {variant}")))
    ((rb, controller),) = build.controllers(program, None)
    assert controller.strategy == "rules" and controller.outputs[0].linear
    report = verify.verify(program, rb, controller, samples=2000, seed=1)
    assert report.points > 101 * 1001  # the whole raw grid
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.05, report.errors


def test_sum_aggregation_shifts_strengths_of_terms_concluded_twice():
    program = fuzzyc.loads(VARIANTS["sum"], "sum.fuzzy")
    ((_, controller),) = build.controllers(program, None)
    assert controller.outputs[0].level_fold == "sum"
    assert controller.outputs[0].sum_shift == 1  # 'up' is concluded by two rules: a sum of two wide strengths
    assert controller.outputs[0].levels == "normalised"  # a weighted average: levels scaled to a top near ONE


NO_TERMS = """rulebase plant {
    inference {
        and = product
        defuzzify = weighted_average
    }
    input error -1 .. 1 {
        partition neg@-1 pos@1
    }
    input rate -2 .. 2 { }
    output u -10 .. 10 {
        term push = linear(error = 2, rate = -1, 1)
        term pull = linear(error = 3, rate = 0.5)
    }
    if error is neg then u is pull
    if error is pos then u is push
}
"""


def test_an_input_weighed_only_by_linear_terms_needs_no_terms(write):
    program = fuzzyc.load(write("plant.fuzzy", NO_TERMS))
    rb = program.rulebases[0]
    assert rb.input("rate").terms == ()
    engine = ReferenceEngine(rb)
    # neg = 0.25, pos = 0.75 at error 0.5: pull = 3 * 0.5 + 0.5 * 1, push = 2 * 0.5 - 1 + 1
    assert engine(error=0.5, rate=1.0)["u"] == pytest.approx(0.25 * 2.0 + 0.75 * 1.0)
    ((rb, controller),) = build.controllers(program, None)
    report = verify.verify(program, rb, controller, samples=3000, seed=2)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.05, verify.render_report(report)


def test_an_input_without_terms_that_nothing_weighs_is_an_error():
    text = NO_TERMS.replace("rate = -1, 1", "1").replace("rate = 0.5", "0")
    assert_error(text, "variable 'rate' has no terms", loc(text, "rate -2"), hint="linear or formula output term")


def test_fll_export_of_linear_terms_gives_pyfuzzylite_the_same_outputs():
    fl = pytest.importorskip("fuzzylite")
    rb = _model(TS)
    text = export_fll(rb)
    assert "term: down Linear -1 0.5 -1" in text
    engine = fl.FllImporter().from_string(text)
    rng = np.random.default_rng(4)
    x = np.column_stack([rng.uniform(-5, 5, 300), rng.uniform(0, 10, 300)])
    engine.input_variable("x").value = x[:, 0]
    engine.input_variable("y").value = x[:, 1]
    engine.process()
    assert np.allclose(engine.output_variable("z").value, ReferenceEngine(rb).evaluate(x)[:, 0], atol=1e-12)
    # and back: the same model
    again = fuzzyc.loads(import_fll(text, "ts.fll"), "again.fuzzy").rulebases[0]
    assert _terms(again) == _terms(rb)


def test_fll_widens_an_unlocked_output_range_to_its_linear_terms():
    text = """Engine: w
InputVariable: x
  range: 0 1
  term: a Triangle 0 0 1
  term: b Triangle 0 1 1
OutputVariable: y
  range: 0 1
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  term: one Linear 4 1
  term: two Constant -2
RuleBlock:
  rule: if x is a then y is one
  rule: if x is b then y is two
"""
    rb = fuzzyc.loads(import_fll(text, "w.fll"), "w.fuzzy").rulebases[0]
    assert (rb.output("y").lo, rb.output("y").hi) == (-2, 5)
    with pytest.raises(fuzzyc.CompileError, match="locks its range"):
        import_fll(text.replace("lock-range: false", "lock-range: true"), "w.fll")


def test_rules_that_need_no_term_of_an_uncovered_input_still_fire(write):
    """A partition that leaves a gap (no term active there) must not silence the
    rules that do not test that input (the idle mask)."""
    text = """rulebase gap {
    input a 0 .. 10 {
        term lo = trapezoid(0, 0, 1, 3)
        term hi = trapezoid(7, 9, 10, 10)
    }
    input b 0 .. 10 {
        partition s@0 l@10
    }
    output y 0 .. 10 {
        partition n@0 p@10
        default 5
    }
    if a is lo then y is n
    if b is l then y is p
}
"""
    program = fuzzyc.load(write("gap.fuzzy", text))
    ((rb, controller),) = build.controllers(program, None)
    assert controller.inputs[0].chain is None  # not a strong partition: its terms' corners
    report = verify.verify(program, rb, controller, samples=2000, seed=5)
    assert report.mismatch_count == 0, verify.render_report(report)
    python = verify.load_python_module(build.render(controller, "python")["gap.py"], "gap")
    raw = [50, 100]  # a = 5: no term of a; b = 10: 'l' fires
    assert python.eval_raw(np.array(raw))[0] > 50 and python.eval_raw(np.array([raw]))[0, 0] > 50


HYBRID = """rulebase hybrid {
    inference {
        and = product
    }
    input x 0 .. 10 {
        partition low@0 high@10
    }
    output mamdani 0 .. 10 {
        partition small@0 large@10
        default 5
    }
    output sugeno 0 .. 20 {
        defuzzify = weighted_average
        term small = linear(x = 0.5, 1)
        term large = singleton(18)
        default 5
    }
    if x is low then mamdani is small, sugeno is small
    if x is high then mamdani is large, sugeno is large
}
"""


def test_an_output_may_choose_its_own_defuzzification(write):
    program = fuzzyc.load(write("hybrid.fuzzy", HYBRID))
    rb = program.rulebases[0]
    assert rb.inference_for(rb.output("mamdani")).defuzzify == "centroid"
    assert rb.inference_for(rb.output("sugeno")).defuzzify == "weighted_average"
    low, high = 0.7, 0.3  # at x = 3
    assert ReferenceEngine(rb)(x=3.0)["sugeno"] == pytest.approx(low * 2.5 + high * 18)
    assert "        defuzzify = weighted_average\n" in fmt.rulebase(rb)
    ((rb, controller),) = build.controllers(program, None)
    assert controller.strategy == "rules"
    assert [o.method for o in controller.outputs] == ["centroid", "singletons"]
    report = verify.verify(program, rb, controller, samples=1000, seed=3)
    assert report.mismatch_count == 0 and max(e.max_percent for e in report.errors) < 0.3, verify.render_report(report)


@pytest.mark.parametrize("old, new, fragment, needle", [
    ("        defuzzify = weighted_average\n", "        defuzzify = weighted_averge\n",
     "'weighted_averge' is not a choice for 'defuzzify'", "weighted_averge"),
    ("        partition low@0 high@10\n", "        partition low@0 high@10\n        defuzzify = centroid\n",
     "'defuzzify' cannot be set in input 'x'", "defuzzify = centroid"),
])
def test_output_setting_diagnostics(old, new, fragment, needle):
    text = HYBRID.replace(old, new, 1)
    assert_error(text, fragment, loc(text, needle))
