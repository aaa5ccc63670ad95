"""An 'or' that cannot be split into one rule per alternative compiles table-driven.

Under 'or = max' with max aggregation the strongest alternative decides, so each
alternative is a rule of its own.  Under any other OR, or where an output sums its
rules (a centre of sums, a weighted average), the alternatives are rows OR-ed into
one strength before the weight and the conclusions (ir: strength)."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, norms, verify
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified
from random_bases import random_base

ORS = sorted(norms.S_NORMS)


def _with_ors(text: str) -> str:
    """Every other rule's ANDs turned into ORs (rules that test one input keep it)."""
    lines = text.splitlines()
    rules = [k for k, line in enumerate(lines) if line.lstrip().startswith("if ")]
    for k in rules[::2]:
        lines[k] = lines[k].replace(" and ", " or ")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("k, or_", list(enumerate(ORS)))
def test_random_bases_with_ors_compile_table_driven_within_half_a_percent(k, or_):
    """A random base per OR, its AND, aggregation and defuzzifier drawn from the seed."""
    rng = np.random.default_rng(400 + k)
    and_ = rng.choice(["min", "product"])
    aggregation = rng.choice(["max", "sum"])
    implication = rng.choice(["min", "product"])
    settings = (f"and = {and_}  or = {or_}  implication = {implication}  aggregation = {aggregation}  "
                f"defuzzify = centroid")
    text = _with_ors(random_base(400 + k, inputs=int(rng.integers(2, 4)), rules=int(rng.integers(4, 12)),
                                 outputs=1, settings=settings))
    controller, report = compiled_and_verified(text, samples=300)
    assert controller.strategy == "rules", controller.why
    assert any(r.or_next for r in controller.rules) == (or_ != "max" or aggregation != "max")
    assert report.mismatch_count == 0, verify.render_report(report)
    assert all(e.max_percent < 0.5 for e in report.errors), (settings, report.errors)


ALTERNATIVES = """rulebase alt {
    inference { and = product  or = probabilistic_sum  aggregation = sum  defuzzify = weighted_average }
    input x 0 .. 1 { partition lo@0 hi@1 }
    input z 0 .. 1 { partition lo@0 hi@1 }
    output y 0 .. 10 {
        term a = singleton(2)
        term b = singleton(8)
        default 5
    }
    if x is hi or z is hi then y is b weight 0.5
    if x is lo and z is lo then y is a
}
"""


@pytest.mark.parametrize("x, z", [(1.0, 0.0), (0.0, 1.0), (0.6, 0.7), (0.0, 0.0)])
def test_a_rule_fires_when_any_alternative_does(x, z):
    """Where only the first alternative fires, the rule still concludes (its last row is a
    candidate wherever any of its rows is); the weight applies once, to the OR."""
    program = fuzzyc.loads(ALTERNATIVES, "alt.fuzzy")
    ((rb, controller),) = build.controllers(program, None)
    assert [r.or_next for r in controller.rules] == [True, False, False]
    assert [r.weight for r in controller.rules[:2]] == [1 << 15, 1 << 14]
    strengths = ReferenceEngine(rb).firing([[x, z]])[0]
    assert strengths[0] == pytest.approx(0.5 * (x + z - x * z))
    module = verify.load_python_module(
        next(text for name, text in fuzzyc.backends.python.render(controller).items() if name.endswith(".py")), "alt")
    raw = [round(value / i["step"]) for value, i in zip((x, z), module.INPUTS)]
    step = module.OUTPUTS[0]["step"]
    expected = ReferenceEngine(rb).evaluate([[x, z]])[0, 0]
    assert module.eval_raw(np.array([raw, raw]))[0, 0] == module._eval_one(raw)[0]  # the batch, one row
    assert abs(module._eval_one(raw)[0] * step - expected) <= step


def test_nilpotent_maximum_takes_a_sum_of_exactly_one_as_one():
    """At x = 0.48, z = 0.46 the degrees of 'x is hi' and 'z is hi' are 0.48 and 0.52,
    which round to Q15 steps summing to one step below 1: the OR is 1 within four
    steps of 1, as the exact degrees say, not max(0.48, 0.52)."""
    text = ALTERNATIVES.replace("probabilistic_sum", "nilpotent_maximum").replace(
        "input z 0 .. 1 { partition lo@0 hi@1 }", "input z 0 .. 1 { term lo = trapezoid(0, 0, 0.2, 0.7)  "
        "term hi = trapezoid(0.2, 0.7, 1, 1) }")
    controller, report = compiled_and_verified(text, samples=300)
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.5, report.errors
    module = verify.load_python_module(
        next(text for name, text in fuzzyc.backends.python.render(controller).items() if name.endswith(".py")), "nil")
    one, low = 0.5, 0.52 * 0.48  # rule 1: OR = 1, weight 0.5; rule 2: 0.52 * 0.48
    raw = [round(value / i["step"]) for value, i in zip((0.48, 0.46), module.INPUTS)]
    step = module.OUTPUTS[0]["step"]
    assert module._eval_one(raw)[0] * step == pytest.approx((one * 8 + low * 2) / (one + low), abs=step)


@pytest.mark.parametrize("defuzzify", ["weighted_average", "centroid"])
def test_alternatives_with_a_hedged_conclusion(defuzzify):
    """The OR of the alternatives, then the weight, then the conclusion's hedge (ir: strength,
    hedges): `very` of 0.5 (x + z - x z)."""
    text = ALTERNATIVES.replace("then y is b weight 0.5", "then y is very b weight 0.5")
    if defuzzify == "centroid":
        text = (text.replace("weighted_average", "centroid").replace("aggregation = sum", "aggregation = max")
                .replace("singleton(2)", "triangle(0, 2, 6)").replace("singleton(8)", "triangle(4, 8, 10)"))
    controller, report = compiled_and_verified(text, samples=300)
    assert [r.or_next for r in controller.rules] == [True, False, False]
    assert controller.rules[0].hedges == () and controller.rules[1].hedges
    assert report.mismatch_count == 0, verify.render_report(report)
    assert report.errors[0].max_percent < 0.5, report.errors
