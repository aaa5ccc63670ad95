"""FCL and FLL import and export (fuzzyc.interop): every construct, every error with
its position, round trips, agreement with pyfuzzylite, and fuzzylite's examples."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fuzzyc
from fuzzyc.cli import _json_model
from fuzzyc.interop import (export_fcl, export_fis, export_fll, import_fcl, import_fcl_with_warnings, import_file,
                            import_fis, import_fll, import_fll_with_warnings)
from fuzzyc.reference import ReferenceEngine

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data" / "interop"
PAPER = ["collision_avoidance", "path_tracking", "contour_tracking"]

try:
    import fuzzylite
except ImportError:  # a test-only dependency; CI installs it
    fuzzylite = None
needs_fuzzylite = pytest.mark.skipif(fuzzylite is None and not os.environ.get("CI"),
                                     reason="pyfuzzylite is not installed")


def semantic(program, keep_text: bool = False) -> dict:
    """`fuzzyc show --json` data without what interchange formats do not carry:
    line numbers, and (unless keep_text) descriptions, units and steps; an explicit
    default equal to the fallback is the same model."""
    data = _json_model(program)

    def strip(obj):
        if isinstance(obj, dict):
            drop = {"line", "default"} | (set() if keep_text else {"description", "unit", "step"})
            return {k: strip(v) for k, v in obj.items() if k not in drop}
        if isinstance(obj, list):
            return [strip(v) for v in obj]
        return obj

    return strip(data)


def fcl(body: str, inputs="x", outputs="y", rules="RULE 1 : IF x IS a THEN y IS b;", extra="") -> str:
    """A small FCL function block around the parts a test varies."""
    return f"""FUNCTION_BLOCK t
VAR_INPUT {inputs} : REAL; END_VAR
VAR_OUTPUT {outputs} : REAL; END_VAR
{body}
RULEBLOCK r
    AND : MIN;
{extra}    {rules}
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


X_Y = """FUZZIFY x
    RANGE := (0 .. 10);
    TERM a := (0, 0) (5, 1) (10, 0);
END_FUZZIFY
DEFUZZIFY y
    RANGE := (0 .. 1);
    TERM b := (0, 0) (0.5, 1) (1, 0);
    METHOD : COG;
    DEFAULT := 0;
END_DEFUZZIFY
"""


def error_of(call, *args):
    with pytest.raises(fuzzyc.CompileError) as info:
        call(*args)
    d = info.value.diagnostics[0]
    return d.message, (d.span.line, d.span.column), info.value.render()


def rb_of(text: str):
    return fuzzyc.loads(text).rulebases[0]


# ---------------------------------------------------------------- FCL constructs


def test_fcl_jfuzzylogic_dialect():
    text, warnings = import_file(DATA / "tipper_jfuzzylogic.fcl")
    rb = rb_of(text)
    assert rb.name == "tipper"
    service = rb.input("service")
    assert (service.lo, service.hi) == (0, 10)  # RANGE in the declaration
    assert [(t.name, t.shape, t.params) for t in service.terms] == [
        ("poor", "triangle", (0, 0, 4)),  # point list (0, 1) (4, 0): a left shoulder
        ("good", "trapezoid", (1, 4, 6, 9)),
        ("excellent", "trapezoid", (6, 9, 10, 10)),  # (6, 0) (9, 1): a right shoulder
    ]
    assert [(t.shape, t.params) for t in rb.input("food").terms] == [("trapezoid", (0, 0, 1, 3)),
                                                                      ("triangle", (7, 9, 10))]
    assert rb.output("tip").default == 0
    assert rb.inference.as_dict()["and"] == "min" and rb.inference.or_ == "max"  # OR is AND's dual
    assert rb.inference.aggregation == "max" and rb.inference.defuzzify == "centroid"
    assert [r.weight for r in rb.rules] == [1, 1, 0.8, 1]
    assert fuzzyc.model.expr_text(rb.rules[3].antecedent) == \
        "service is not poor and not (food is rancid or food is delicious)"
    assert fuzzyc.model.expr_text(rb.rules[0].antecedent) == "service is poor or food is rancid"
    assert not warnings


def test_fcl_fuzzylite_dialect_accu_in_defuzzify_and_class_names():
    text, warnings = import_file(DATA / "dimmer_fuzzylite.fcl")
    rb = rb_of(text)
    assert [(t.shape, t.params) for t in rb.input("Ambient").terms][2] == ("rectangle", (0.5, 1))  # Rectangle
    power = rb.output("Power")
    assert [(t.shape, t.params) for t in power.terms] == [
        ("triangle", (0, 0, 0.5)), ("triangle", (0.25, 0.5, 0.75)), ("triangle", (0.5, 1, 1))]  # Ramps
    assert rb.inference.implication == "product" and rb.inference.aggregation == "max"
    assert power.default is None  # DEFAULT := nan: the fallback
    assert any("DEFAULT := nan" in w.message and (w.span.line, w.span.column) == (26, 14) for w in warnings)
    # plain conjunctions are written as a table, as a person would
    assert "table {" in text and "DARK    -> HIGH" in text


def test_fcl_singletons_cogs_sum_nc_and_prod_dual():
    text, warnings = import_file(DATA / "sugeno.fcl")
    rb = rb_of(text)
    assert [(t.shape, t.params) for t in rb.output("y").terms] == [("singleton", (2,)), ("singleton", (8,))]
    assert rb.inference.defuzzify == "weighted_average"  # COGS
    assert rb.inference.aggregation == "sum"  # ACCU SUM: the unbounded sum
    assert rb.inference.and_ == "product" and rb.inference.or_ == "probabilistic_sum"
    assert any("DEFAULT := NC" in w.message and w.span.line == 14 for w in warnings)
    assert ReferenceEngine(rb)(x=-0.5)["y"] == pytest.approx(2)


@pytest.mark.parametrize("points, shape", [
    ("(0, 0) (5, 1) (10, 0)", ("triangle", (0, 5, 10))),
    ("(0, 0) (2, 0) (5, 1) (10, 0) (10, 0)", ("triangle", (2, 5, 10))),  # redundant points
    ("(1, 0) (2, 1) (3, 1) (4, 0)", ("trapezoid", (1, 2, 3, 4))),
    ("(1, 0) (2, 1) (2.5, 1) (3, 1) (4, 0)", ("trapezoid", (1, 2, 3, 4))),
    ("(3, 1) (4, 0)", ("trapezoid", (0, 0, 3, 4))),  # constant beyond the first point
    ("(0, 1) (3, 1) (4, 0)", ("trapezoid", (0, 0, 3, 4))),
    ("(3, 0) (4, 1)", ("trapezoid", (3, 4, 10, 10))),  # a ramp
    ("(3, 0) (10, 1)", ("triangle", (3, 10, 10))),
    ("(2, 0) (2, 1) (6, 1) (6, 0)", ("trapezoid", (2, 2, 6, 6))),  # vertical edges
    ("(0, 0) (2.5, 0.5) (5, 1) (10, 0)", ("triangle", (0, 5, 10))),  # a sampled edge
])
def test_fcl_point_lists(points, shape):
    body = X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", f"TERM a := {points};")
    term = rb_of(import_fcl(fcl(body))).input("x").terms[0]
    assert (term.shape, term.params) == shape


@pytest.mark.parametrize("method, fuzzyc_name", [("COG", "centroid"), ("COA", "bisector"), ("MM", "mean_of_maxima")])
def test_fcl_methods(method, fuzzyc_name):
    rb = rb_of(import_fcl(fcl(X_Y.replace("METHOD : COG;", f"METHOD : {method};"))))
    assert rb.inference.defuzzify == fuzzyc_name


def test_fcl_without_range_takes_the_span_of_its_terms():
    body = X_Y.replace("    RANGE := (0 .. 10);\n", "")
    text, warnings = import_fcl_with_warnings(fcl(body), "t.fcl")
    assert (rb_of(text).input("x").lo, rb_of(text).input("x").hi) == (0, 10)
    assert any("has no RANGE" in w.message for w in warnings)


def test_fcl_comments_keywords_case_and_consequent_forms():
    text = fcl(X_Y.replace("DEFAULT := 0;", "DEFAULT := 0; (* a (* comment *)"),
               outputs="y : REAL; z",
               rules="rule 1 : if (x is a) then y is b, z is c; // the end\n    RULE 2 : IF x IS a THEN (y IS b) AND z IS c;")
    text = text.replace("END_DEFUZZIFY\n", "END_DEFUZZIFY\nDEFUZZIFY z RANGE := (0 .. 1); TERM c := 0.5; "
                                           "METHOD : COG; DEFAULT := 0; END_DEFUZZIFY\n", 1)
    rb = rb_of(import_fcl(text))
    assert [r.then for r in rb.rules] == [(("y", "b"), ("z", "c"))] * 2


# ---------------------------------------------------------------- FLL constructs


def test_fll_names_renamed_and_shapes():
    text, warnings = import_file(DATA / "names.fll")
    assert "variable 'in.put' -> 'in_put'" in text and "term 'not' of 'in.put' -> 'not_'" in text
    assert "term '2high' of 'in.put' -> '_2high'" in text
    rb = rb_of(text)
    assert rb.name == "name_with_dashes" and rb.description == "renaming and shapes"
    assert [(t.name, t.shape, t.params) for t in rb.input("in_put").terms] == [
        ("not_", "triangle", (0, 0, 5)), ("mid", "rectangle", (2, 8)),
        ("_2high", "triangle", (5, 10, 10))]
    cold, warm = rb.input("other").terms
    assert cold.params == (-1, -1, -0.5, 0)  # cut at the range bound, where it is 1
    assert (warm.shape, warm.params) == ("trapezoid", (0, 0.5, 1, 1))  # a Discrete ramp
    assert rb.output("out").terms[1].params == (0.5, 0.75, 1)  # height 1 given explicitly
    assert rb.inference.as_dict() == {**rb.inference.as_dict(), "and": "product", "or": "probabilistic_sum",
                                      "implication": "product", "aggregation": "sum", "defuzzify": "centroid",
                                      "resolution": "200"}  # Centroid 200: fuzzylite's midpoint rule
    assert rb.output("out").default == 0.5
    assert fuzzyc.model.expr_text(rb.rules[0].antecedent) == "in_put is not not_ and other is cold"
    assert rb.rules[1].weight == 0.5
    assert any("reaches beyond the range" in w.message and w.span.line == 15 for w in warnings)


CURVES_FLL = """Engine: curves
InputVariable: x
  enabled: true
  range: 0 10
  lock-range: true
  term: g Gaussian 2 1.5
  term: gp GaussianProduct 3 1 5 2
  term: b Bell 5 2 3
  term: s Sigmoid 6 2
  term: sd SigmoidDifference 2 3 2 7
  term: sp SigmoidProduct 2 3 -2 7
  term: ss SShape 1 6
  term: zs ZShape 1 6
  term: pi PiShape 0 2 5 9
  term: co Cosine 5 4
  term: sk Spike 5 3
  term: cv Concave 2 6
  term: rp Ramp -2 4
  term: rc Rectangle 8 3
OutputVariable: y
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 300
  default: 0
  term: lo ZShape 0.1 0.6
  term: mid Gaussian 0.5 0.1
  term: hi Sigmoid 0.7 20
RuleBlock:
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is g or x is zs or x is rp then y is lo
  rule: if x is b or x is pi or x is co or x is sk or x is sd then y is mid
  rule: if x is s or x is ss or x is cv or x is rc or x is sp or x is gp then y is hi
"""


def test_fll_curves_and_resolution_agree_with_pyfuzzylite_to_the_last_digit():
    fl = pytest.importorskip("fuzzylite")
    rb = rb_of(import_fll(CURVES_FLL, "curves.fll"))
    assert [t.shape for t in rb.input("x").terms] == [
        "gaussian", "gaussian_product", "bell", "sigmoid", "sigmoid_difference", "sigmoid_product", "s_shape",
        "z_shape", "pi_shape", "cosine", "spike", "concave", "ramp", "rectangle"]
    assert rb.input("x").term("rc").params == (3, 8)  # fuzzylite sorts a Rectangle's ends
    assert rb.inference.resolution == 300
    engine = fl.FllImporter().from_string(CURVES_FLL)
    x = np.linspace(-1, 11, 1201)
    engine.input_variable("x").value = x
    engine.process()
    expected = engine.output_variable("y").value
    got = ReferenceEngine(rb).evaluate(x[:, None])[:, 0]
    assert np.abs(got - expected).max() <= 1e-15
    # and back: FLL and FCL exports import as the same model
    for export, load, ext in ((export_fll, import_fll, "fll"), (export_fcl, import_fcl, "fcl")):
        again = fuzzyc.loads(load(export(fuzzyc.loads(fuzzyc.format.rulebase(rb))), f"again.{ext}"))
        assert semantic(again) == semantic(fuzzyc.loads(fuzzyc.format.rulebase(rb)))


def test_fcl_jfuzzylogic_curves_and_their_parameter_order():
    body = """FUZZIFY x
    RANGE := (0 .. 10);
    TERM a := gauss 5 2;
    TERM c := gbell 2 3 6;
    TERM d := sigm 4 7;
END_FUZZIFY
DEFUZZIFY y
    RANGE := (0 .. 1);
    TERM b := (0, 0) (0.5, 1) (1, 0);
    METHOD : COG;
    DEFAULT := 0;
END_DEFUZZIFY"""
    rb = rb_of(import_fcl(fcl(body), "j.fcl"))
    assert [(t.shape, t.params) for t in rb.input("x").terms] == [
        ("gaussian", (5, 2)), ("bell", (6, 2, 3)), ("sigmoid", (7, 4))]
    assert rb.inference.resolution is None  # COG is exact
    assert "gbell 2 3 6" in export_fcl(rb) and "sigm 4 7" in export_fcl(rb)


def test_fll_takagi_sugeno_constants():
    text = """Engine: ts
InputVariable: x
  range: 0 1
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: y
  range: 0 1
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  term: a Constant 0.25
  term: b Constant 0.75
RuleBlock:
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if x is lo then y is a
  rule: if x is hi then y is b
"""
    rb = rb_of(import_fll(text))
    assert rb.inference.defuzzify == "weighted_average" and rb.inference.aggregation == "sum"
    assert ReferenceEngine(rb)(x=0.25)["y"] == pytest.approx(0.75 * 0.25 + 0.25 * 0.75)


# ---------------------------------------------------------------- errors, with their positions


@pytest.mark.parametrize("term, points", [
    ("Triangle -5 5 10", (0, 0.5, 5, 1, 10, 0)),  # rises across the lower bound
    ("Triangle 0 15 20", (0, 0, 10, 2 / 3)),  # rises across the upper bound (no longer cut to a peak at 10)
    ("Trapezoid -8 -6 -2 4", (0, 2 / 3, 4, 0, 10, 0)),  # falls across the lower bound
])
def test_a_term_crossing_a_bound_at_a_degree_between_0_and_1_imports_as_its_points_inside(term, points):
    text, warnings = import_fcl_with_warnings(fcl(X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", f"TERM a := {term};")), "t.fcl")
    a = next(t for v in rb_of(text).inputs for t in v.terms if t.name == "a")
    assert a.shape == "discrete" and a.params == pytest.approx(points)
    assert any("crosses a bound of the range 0 .. 10" in w.message and w.span.line == 6 for w in warnings)


@pytest.mark.parametrize("body, message, where", [
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := psigm 1 2 3 4;"),
     "FCL term 'a' uses psigm, which fuzzyc does not support yet", (6, 15)),
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := gauss 5 0;"),
     "term 'a': gaussian parameter sigma must be positive, not 0 (in the imported model)", (6, 10)),
    (X_Y.replace("METHOD : COG;", "METHOD : LMM;"), "FCL METHOD LMM is unknown", (11, 14)),
    (X_Y.replace("METHOD : COG;", "ACCU : BOUNDED;"), "FCL ACCU BOUNDED is unknown", (11, 12)),
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := (0, 0) (6, 1) (5, 0.5) (10, 0);"),
     "FCL term 'a': the points of a point list must not decrease in x", (6, 10)),
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := Triangle 0 5 10 0.5;"),
     "FCL term 'a' has height 0.5", (6, 31)),
    (X_Y.replace("(* ", "") + "(* never closed", "FCL comment '(*' is never closed", (14, 1)),
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := (0, 0) (e5, 1) (10, 0);"),
     "FCL term 'a': 'e5' is not a number", (6, 23)),
    (X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := 5;"),
     "FCL term 'a' of input 'x' is a point (5: 1 there and 0 elsewhere", (6, 10)),
    (X_Y.replace("METHOD : COG;", "METHOD : COGS;"), "FCL METHOD COGS (the weighted average of singletons) needs "
     "singleton terms, but output 'y' has area terms (b)", (11, 14)),
])
def test_fcl_errors(body, message, where):
    got, at, rendered = error_of(import_fcl, fcl(body), "t.fcl")
    assert got.startswith(message), got
    assert at == where, rendered
    assert rendered.startswith(f"t.fcl:{where[0]}:{where[1]}: error: ")


@pytest.mark.parametrize("rules, message, where", [
    ("RULE 1 : IF w IS a THEN y IS b;", "FCL RULE 1: unknown variable 'w'", (17, 17)),
    ("RULE 1 : IF x IS c THEN y IS b;", "FCL RULE 1: 'x' has no term 'c'", (17, 22)),
    ("RULE 1 : IF y IS b THEN y IS b;", "FCL rule reads 'y is b', which it concludes itself", (17, 14)),
    ("RULE 1 : IF x IS a THEN x IS a;", "FCL RULE 1: 'x' is an input and cannot appear in a conclusion", (17, 29)),
    ("RULE 1 : IF x a THEN y IS b;", "FCL RULE 1: expected 'IS' after 'x'", (17, 19)),
    ("RULE 1 : IF x IS a y IS b;", "FCL RULE 1: expected 'THEN' after the condition", (17, 24)),
    ("RULE 1 : IF (x IS a THEN y IS b;", "FCL RULE 1: expected ')'", (17, 25)),
    ("RULE 1 : IF x IS a THEN y IS any;", "FCL RULE 1: a conclusion needs a term", (17, 29)),
    ("RULE 1 : IF x IS a THEN y IS b WITH 2;", "a rule weight lies in 0 .. 1, not 2 (in the imported model)",
     (17, 14)),
])
def test_fcl_rule_errors(rules, message, where):
    got, at, rendered = error_of(import_fcl, fcl(X_Y, rules=rules), "t.fcl")
    assert got.startswith(message), got
    assert at == where, rendered


def test_fcl_structure_errors():
    got, at, _ = error_of(import_fcl, "FUNCTION_BLOCK t\nVAR_INPUT x : REAL; END_VAR\n", "t.fcl")
    assert got == "FCL: FUNCTION_BLOCK is not closed with END_FUNCTION_BLOCK" and at == (1, 1)
    got, at, _ = error_of(import_fcl, fcl(X_Y.replace("FUZZIFY x", "FUZZIFY q", 1)), "t.fcl")
    assert got == "FCL FUZZIFY 'q' names no VAR_INPUT variable" and at == (4, 9)
    got, at, _ = error_of(import_fcl, fcl(X_Y, extra="    AND : HPRODUCT;\n"), "t.fcl")
    assert got.startswith("FCL AND HPRODUCT is unknown") and at == (17, 11)
    got, at, _ = error_of(import_fcl, fcl(X_Y, extra="    OR : MAX;\n    OR : ASUM;\n"), "t.fcl")
    assert "fuzzyc has one per rule base" in got and at == (18, 10)
    got, at, _ = error_of(import_fcl, "garbage", "t.fcl")
    assert got == "FCL: expected FUNCTION_BLOCK, found 'garbage'" and at == (1, 1)
    # an empty block (jFuzzyLogic's plotting files, once what fuzzyc cannot hold is left out) imports
    _, warnings = import_fcl_with_warnings(fcl(X_Y) + "FUNCTION_BLOCK u END_FUNCTION_BLOCK", "t.fcl")
    assert any("rule base 'u' has no variables: it computes nothing" in w.message for w in warnings)
    _, _, text = error_of(import_fcl, fcl(X_Y) + "FUNCTION_BLOCK u\nVAR_OUTPUT z : REAL; END_VAR\n"
                          "DEFUZZIFY z TERM a := 1; DEFAULT := 0; END_DEFUZZIFY\nEND_FUNCTION_BLOCK", "t.fcl")
    assert "error: rule base 'u' has no input variable (in the imported model)" in text


def test_fcl_outputs_may_defuzzify_differently():
    two = X_Y + X_Y.split("END_FUZZIFY\n")[1].replace("DEFUZZIFY y", "DEFUZZIFY z").replace("COG", "COA")
    source = import_fcl(fcl(two, outputs="y : REAL; z"), "t.fcl")
    assert "        defuzzify = bisector\n" in source
    rb = fuzzyc.loads(source, "t.fuzzy").rulebases[0]
    assert rb.inference_for(rb.output("y")).defuzzify == "centroid"
    assert rb.inference_for(rb.output("z")).defuzzify == "bisector"
    engine = ReferenceEngine(rb)
    y, z = engine.evaluate([[2.0]])[0]
    single = fuzzyc.loads(source.replace("        defuzzify = bisector\n", ""), "t.fuzzy").rulebases[0]
    assert ReferenceEngine(single).evaluate([[2.0]])[0][0] == y  # y is untouched by z's choice


FLL = """Engine: e
InputVariable: x
  enabled: true
  range: 0 10
  term: a Triangle 0 5 10
OutputVariable: y
  enabled: true
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: 0
  term: b Triangle 0 0.5 1
RuleBlock:
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is a then y is b
"""


@pytest.mark.parametrize("old, new, message, where", [
    ("a Triangle 0 5 10", "a Function 5 * (x", "FLL term 'a': unexpected end of formula", (5, 26)),
    ("a Triangle 0 5 10", "a Function x / 5", "term 'a': the formula gives 0 .. 2 on the universe 0 .. 10; a "
                                              "membership degree lies in 0 .. 1 (in the imported model)", (5, 9)),
    ("a Triangle 0 5 10", "a Bell 5 0 2", "term 'a': bell parameter width must be positive, not 0 (in the "
                                          "imported model)", (5, 9)),
    ("a Triangle 0 5 10", "a Gaussian 5 1 2", "FLL term 'a' has height 2", (5, 24)),
    ("b Triangle 0 0.5 1", "b Linear 1 0", "FLL term 'b' is a Linear term, which needs an output with "
                                           "WeightedAverage or WeightedSum", (12, 11)),
    ("Centroid 100", "Centroid many", "FLL Centroid resolution 'many' is not a whole number", (10, 25)),
    ("b Triangle 0 0.5 1", "b Constant 0.5", "FLL term 'b' is a Constant on an output whose defuzzifier is not",
     (12, 11)),
    ("aggregation: Maximum", "aggregation: Sum", "FLL aggregation Sum is unknown", (9, 16)),
    ("Centroid 100", "LeftmostOfMaximum 100", "FLL defuzzifier LeftmostOfMaximum is unknown", (10, 16)),
    ("conjunction: Minimum", "conjunction: Einstein", "FLL conjunction Einstein is unknown", (15, 16)),
    ("activation: General", "activation: Highest 2", "FLL activation Highest is not supported", (18, 15)),
    ("if x is a then", "if x is rather a then", "FLL rule on line 19: the hedge 'rather' is not supported", (19, 17)),
    ("if x is a then", "if x is very then", "FLL rule on line 19: the hedge 'very' needs a term after it", (19, 17)),
    ("then y is b", "then y is very any", "FLL rule on line 19: a conclusion needs a term", (19, 24)),
    ("if x is a then", "if x is q then", "FLL rule on line 19: 'x' has no term 'q'", (19, 17)),
    ("then y is b", "then z is b", "FLL rule on line 19: unknown variable 'z'", (19, 24)),
    ("range: 0 10", "range: 0 ten", "FLL range: 'ten' is not a number", (4, 12)),
    ("  enabled: true\n  range: 0 10", "  enabled: false\n  range: 0 10",
     "FLL InputVariable 'x' is disabled", (3, 12)),
    ("default: 0", "default: 2", "default 2 of 'y' is outside the universe 0 .. 1 (in the imported model)", (11, 12)),
    ("a Triangle 0 5 10", "a Triangle 0 5 10 0.5", "FLL term 'a' has height 0.5", (5, 27)),
    ("  term: a Triangle 0 5 10", "  term: a Triangle 0 5 10\n  what is this",
     "FLL: expected 'key: value', found 'what is this'", (6, 3)),
    # fuzzylite 6's WeightedAverage TakagiSugeno evaluates an area term's membership at the degree
    ("Centroid 100", "WeightedAverage TakagiSugeno",
     "FLL WeightedAverage TakagiSugeno over the area terms of 'y' (b): fuzzylite evaluates", (10, 16)),
])
def test_fll_errors(old, new, message, where):
    assert old in FLL
    got, at, rendered = error_of(import_fll, FLL.replace(old, new, 1), "e.fll")
    assert got.startswith(message), got
    assert at == where, rendered


def test_fll_fuzzylite_5_names_read_as_fuzzylite_6_reads_them():
    # fuzzylite 6's FllImporter: accumulation -> aggregation, RuleBlock activation: TNorm -> implication,
    # lock-valid -> lock-previous
    old = FLL.replace("aggregation: Maximum", "accumulation: Maximum").replace(
        "implication: Minimum\n  activation: General", "activation: AlgebraicProduct").replace(
        "default: 0", "default: 0\n  lock-valid: false")
    fuzzy, warnings = import_fll_with_warnings(old, "e.fll")
    new = FLL.replace("implication: Minimum", "implication: AlgebraicProduct")
    assert semantic(fuzzyc.loads(fuzzy)) == semantic(fuzzyc.loads(import_fll(new, "e.fll")))
    assert [(w.span.line, w.message.split(" is ")[0]) for w in warnings] == [
        (9, "FLL 'accumulation'"), (18, "FLL 'activation: AlgebraicProduct'")]


def test_fll_without_an_engine_line_is_named_after_the_file():
    # fuzzylite 6's FllImporter::fromString reads a file with no `Engine:` line (the engine unnamed)
    fuzzy, warnings = import_fll_with_warnings(FLL.replace("Engine: e\n", ""), "dir/plant.fll")
    assert rb_of(fuzzy).name == "plant" and warnings[0].message.startswith("FLL: no 'Engine:' line")
    got, at, rendered = error_of(import_fll, "# nothing\n", "e.fll")
    assert got.startswith("FLL: no 'Engine:' line and no variables") and rendered.startswith("e.fll:1:1: error: ")


def test_fll_default_nan_and_lock_previous_warn():
    text = FLL.replace("default: 0", "default: nan\n  lock-previous: true")
    fuzzy, warnings = import_fll_with_warnings(text, "e.fll")
    assert rb_of(fuzzy).output("y").default is None
    assert [(w.span.line, w.message.split(" of")[0]) for w in warnings][:2] == [
        (11, "FLL default: nan"), (12, "FLL lock-previous: true")]


# ---------------------------------------------------------------- round trips


def _same_outputs(a, b, n=400):
    ra, rb = a.rulebases[0], b.rulebases[0]
    x = np.random.default_rng(3).uniform([v.lo for v in ra.inputs], [v.hi for v in ra.inputs], (n, len(ra.inputs)))
    return np.allclose(ReferenceEngine(ra).evaluate(x), ReferenceEngine(rb).evaluate(x), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.iterdir()))
def test_import_export_import(name):
    first = fuzzyc.loads(import_file(DATA / name)[0])
    again = fuzzyc.loads(import_fcl(export_fcl(first), "again.fcl"))
    assert semantic(again) == semantic(first)
    # FLL has 'not' only on terms, so 'not (a or b)' comes back as 'a is not .. and ..' (De Morgan, exact):
    # the same outputs, and from then on the same model
    second = fuzzyc.loads(import_fll(export_fll(first), "again.fll"))
    third = fuzzyc.loads(import_fll(export_fll(second), "again.fll"))
    assert semantic(third, keep_text=True) == semantic(second, keep_text=True)
    if "not (" not in fuzzyc.format.program(first):
        assert semantic(second, keep_text=True) == semantic(first, keep_text=True)
    assert _same_outputs(first, second)


@pytest.mark.parametrize("name", PAPER)
@pytest.mark.parametrize("fmt", ["fcl", "fll"])
def test_paper_rule_bases_export_import(name, fmt):
    program = fuzzyc.load(ROOT / "rules" / f"{name}.fuzzy")
    export, load = (export_fcl, import_fcl) if fmt == "fcl" else (export_fll, import_fll)
    text = load(export(program), f"{name}.{fmt}")
    assert semantic(fuzzyc.loads(text)) == semantic(program)
    assert "table {" in text  # the paper's tables stay tables
    # and the same outputs on random points
    rb, back = program.rulebases[0], fuzzyc.loads(text).rulebases[0]
    x = np.random.default_rng(0).uniform([v.lo for v in rb.inputs], [v.hi for v in rb.inputs], (500, len(rb.inputs)))
    assert np.array_equal(ReferenceEngine(rb).evaluate(x), ReferenceEngine(back).evaluate(x))


def test_export_not_and_weights_to_fll_by_de_morgan():
    program = fuzzyc.loads("""rulebase r {
    input x 0 .. 1 { partition A@0 B@1 }
    input z 0 .. 1 { partition C@0 D@1 }
    output y 0 .. 1 { partition L@0 H@1  default 0 }
    if not (x is A or z is C) then y is H weight 0.5
    if x is A then y is L
}""")
    fll = export_fll(program)
    assert "rule: if x is not A and z is not C then y is H with 0.5" in fll
    back = fuzzyc.loads(import_fll(fll))
    x = np.random.default_rng(1).uniform(0, 1, (200, 2))
    assert np.allclose(ReferenceEngine(back.rulebases[0]).evaluate(x),
                       ReferenceEngine(program.rulebases[0]).evaluate(x), atol=1e-12)
    assert "RULE 1 : IF NOT (x IS A OR z IS C) THEN y IS H WITH 0.5;" in export_fcl(program)


def test_export_errors():
    program = fuzzyc.load(ROOT / "rules" / "navigation.fuzzy")
    with pytest.raises(fuzzyc.CompileError, match="rule bases; name one|has no rule base"):
        export_fll(fuzzyc.loads("rulebase a { input x 0 .. 1 { partition A@0 B@1 } output y 0 .. 1 "
                                "{ partition L@0 H@1 default 0 } if x is A then y is L }\n"
                                "rulebase b { input x 0 .. 1 { partition A@0 B@1 } output y 0 .. 1 "
                                "{ partition L@0 H@1 default 0 } if x is A then y is L }"))
    del program


# ---------------------------------------------------------------- pyfuzzylite agrees


def _fuzzylite_outputs(fll: str, rb, x: np.ndarray) -> np.ndarray:
    engine = fuzzylite.FllImporter().from_string(fll)
    out = np.empty((len(x), len(rb.outputs)))
    for start in range(0, len(x), 100):
        for i, v in enumerate(rb.inputs):
            engine.input_variable(v.name).value = x[start:start + 100, i]
        engine.process()
        for j, v in enumerate(rb.outputs):
            out[start:start + 100, j] = engine.output_variable(v.name).value
    return out


@needs_fuzzylite
def test_pyfuzzylite_matches_the_reference_engine_on_collision_avoidance():
    """fuzzylite integrates the centroid with the midpoint rule at the exported
    resolution; the rule is exact on cells where the aggregated set is linear, so the
    difference comes only from the few cells holding a corner and falls like
    1/resolution^2 (measured: 2.6e-4 of the range at 1000 points, 8.7e-6 at 10^4 on
    these inputs).  Tolerance at 10^4 points: 5e-5 of each output's range, and the
    error must shrink at least tenfold from 1000 to 10^4 points (it is the
    discretisation, not a difference of semantics)."""
    program = fuzzyc.load(ROOT / "rules" / "collision_avoidance.fuzzy")
    rb = program.rulebases[0]
    rng = np.random.default_rng(6)
    # uniform points, and points near the terms' peaks where several rules fire
    peaks = np.array([[t.peak for t in v.terms] for v in rb.inputs])
    near = peaks[np.arange(5), rng.integers(0, 4, (500, 5))] + rng.normal(0, 40, (500, 5))
    x = np.clip(np.vstack([rng.uniform(0, 1023, (500, 5)), near]), 0, 1023)
    reference = ReferenceEngine(rb).evaluate(x)
    span = np.array([v.hi - v.lo for v in rb.outputs])
    fine = np.abs(_fuzzylite_outputs(export_fll(program, resolution=10_000), rb, x) - reference) / span
    coarse = np.abs(_fuzzylite_outputs(export_fll(program, resolution=1000), rb, x[:500]) - reference[:500]) / span
    assert fine.max() <= 5e-5, fine.max(axis=0)
    assert coarse.max() >= 10 * fine[:500].max()


@needs_fuzzylite
@pytest.mark.parametrize("name", ["path_tracking", "contour_tracking"])
def test_pyfuzzylite_matches_the_other_paper_rule_bases(name):
    program = fuzzyc.load(ROOT / "rules" / f"{name}.fuzzy")
    rb = program.rulebases[0]
    x = np.random.default_rng(2).uniform([v.lo for v in rb.inputs], [v.hi for v in rb.inputs], (500, len(rb.inputs)))
    span = np.array([v.hi - v.lo for v in rb.outputs])
    error = np.abs(_fuzzylite_outputs(export_fll(program, resolution=10_000), rb, x) - ReferenceEngine(rb).evaluate(x))
    assert (error / span).max() <= 5e-5


def _random_program(seed: int):
    """Random rule base `seed` (tests/random_bases.py) with `resolution = 1000` unless its
    outputs are singletons: the reference then integrates by fuzzylite's midpoint rule."""
    sys.path.insert(0, str(ROOT / "tests"))
    from random_bases import random_base

    text = random_base(seed)
    if "weighted_average" not in text:
        text = text.replace("inference { ", "inference { resolution = 1000  ", 1)
    return fuzzyc.loads(text, f"random{seed}.fuzzy")


# means of maxima whose sets, sampled at `resolution` midpoints, tie between far samples to the
# last bit, where float rounding picks one in fuzzylite and another in the reference
TIED_MAXIMA = {("probabilistic_sum", "mean_of_maxima"), ("bounded_sum", "mean_of_maxima")}


@needs_fuzzylite
def test_pyfuzzylite_matches_the_reference_engine_on_random_rule_bases():
    """Rule bases as users write them (tests/random_bases.py: 2-5 inputs, terms overlapping
    and nested freely, every inference setting of the corpus), not the paper's: with
    `resolution = 1000` the reference integrates by fuzzylite's midpoint rule, so
    fuzzylite 8 on the FLL export must give the same numbers to float rounding.  The
    mean of maxima of a probabilistic or bounded sum is left out: on the midpoints its
    maxima are a plateau whose samples tie to the last bit (TIED_MAXIMA); seeds
    0-99 and 100-399 were run, and the only other difference found was seed 275, where
    a triangle's peak falls on a midpoint and ties with a plateau (0.2% of range)."""
    checked = set()
    for seed in range(60):
        program = _random_program(seed)
        rb = program.rulebases[0]
        if (rb.inference.aggregation, rb.inference.defuzzify) in TIED_MAXIMA:
            continue
        x = np.random.default_rng(seed).uniform(-10, 10, (200, len(rb.inputs)))
        expected = _fuzzylite_outputs(export_fll(program), rb, x)
        got = ReferenceEngine(rb).evaluate(x)
        assert (np.isnan(got) == np.isnan(expected)).all(), seed
        assert np.nanmax(np.abs(got - expected)) <= 1e-9, (seed, rb.inference)
        checked.add((rb.inference.and_, rb.inference.implication, rb.inference.aggregation, rb.inference.defuzzify))
    assert len(checked) >= 25  # the settings really vary


def test_fcl_fuzzylite_dialect_reads_in_fuzzylite_6_as_the_fll_export_does(fuzzylite6, tmp_path):
    """`export --dialect fuzzylite`: what fuzzylite 6's C++ FclImporter reads (`//` comments,
    lower-case rule keywords, conclusions joined by `and`, ACCU in each DEFUZZIFY, class
    names).  On random rule bases fuzzylite 6 gives for it exactly what it gives for the
    FLL export, and both equal the reference where the two fuzzylites agree (centroid:
    fuzzylite 6's bisector sits half a sample from fuzzylite 8's, its mean of maxima and
    weighted average of singletons differ from fuzzylite 8's, which fuzzyc follows);
    fuzzyc reads the file back as the same model.  The .fis export of the centroid
    bases gives, through fuzzylite 6's FIS importer, the same numbers."""
    centroids = 0
    for seed in range(24):
        program = _random_program(seed)
        rb = program.rulebases[0]
        fcl_text = export_fcl(program, dialect="fuzzylite")
        assert "(*" not in fcl_text and "IS" not in fcl_text.split("RULEBLOCK")[1]
        (tmp_path / "r.fcl").write_text(fcl_text)
        (tmp_path / "r.fll").write_text(export_fll(program))
        x = np.random.default_rng(seed).uniform(-10, 10, (60, len(rb.inputs)))
        from_fcl = fuzzylite6(tmp_path / "r.fcl", x, 1000)
        from_fll = fuzzylite6(tmp_path / "r.fll", x, 1000)
        assert np.array_equal(from_fcl, from_fll, equal_nan=True), seed
        fired = np.isfinite(from_fcl)
        assert fired.mean() > 0.5, seed
        if rb.inference.defuzzify == "centroid":
            centroids += 1
            exact = ReferenceEngine(rb).evaluate(x)
            assert np.abs(exact - from_fcl)[fired].max() <= 1e-9, seed
            if rb.inference.aggregation in ("max", "sum", "probabilistic_sum"):  # what .fis has
                (tmp_path / "r.fis").write_text(export_fis(program))
                from_fis = fuzzylite6(tmp_path / "r.fis", x, 1000)
                fis_fired = np.isfinite(from_fis)  # a .fis has no default: NaN where no rule fires
                assert fis_fired.any() and np.abs(exact - from_fis)[fis_fired].max() <= 1e-9, seed
                fallback = np.broadcast_to([v.fallback for v in rb.outputs], exact.shape)
                assert (exact[~fis_fired] == fallback[~fis_fired]).all(), seed  # fuzzyc: the default there
        assert semantic(fuzzyc.loads(import_fcl(fcl_text, f"random{seed}.fcl"))) == semantic(program), seed
    assert centroids >= 6


# what fuzzylite 6's FclExporter writes that fuzzyc's FCL import does not read, and why
FUZZYLITE6_FCL_NOT_READ = {
    "function": "a membership degree",  # its Function terms go below 0 (the FLL import refuses them too)
    "tsukamoto": "COGS (the weighted average of singletons) needs singleton terms",  # FCL has no Tsukamoto
}


# ---------------------------------------------------------------- fuzzylite's examples


def _examples():
    if fuzzylite is None:
        return []
    base = Path(fuzzylite.__file__).parent / "examples"
    return sorted(base.rglob("*.fll"))


def _assert_same_as_fll(rb, path: Path) -> None:
    """rb gives the outputs of the example at `path` as fuzzyc imports its FLL, at 100 random
    points to float rounding, both integrated exactly (the FCL and .fis exports carry no
    fuzzylite resolution)."""
    expected = fuzzyc.loads(re.sub(r"\n\s*resolution = \d+", "", import_fll(path.read_text(), str(path)))).rulebases[0]
    x = np.random.default_rng(0).uniform([v.lo for v in expected.inputs], [v.hi for v in expected.inputs],
                                         (100, len(expected.inputs)))
    span = np.array([v.hi - v.lo for v in expected.outputs])
    got, want = ReferenceEngine(rb).evaluate(x), ReferenceEngine(expected).evaluate(x)
    assert np.nanmax(np.abs(got - want) / span) <= 1e-9, path


@needs_fuzzylite
def test_fcl_that_fuzzylite_6_writes_of_its_examples_imports_as_their_fll(fuzzylite6, tmp_path):
    """Files another tool writes: fuzzylite 6's FclExporter (rules ended by their line, not
    ';', `DEFAULT := nan | NC`, ACT EPROD, class-named terms such as Cosine center width,
    Linear, Function, Binary with -inf, terms defined twice, Takagi-Sugeno outputs with no
    ACCU, Constant and Linear terms beyond the range, Linear terms over inputs without
    terms) for every example it can write:
    each imports as the same controller as the example's FLL (the same outputs at 100
    points, to float rounding), except the few FUZZYLITE6_FCL_NOT_READ says why."""
    read = []
    for path in _examples():
        try:
            fcl_text = fuzzylite6.written(path, "fcl")
        except subprocess.CalledProcessError:  # fuzzylite 6 has no Arc or SemiEllipse class
            assert path.stem in ("arc", "semi_ellipse")
            continue
        (tmp_path / "x.fcl").write_text(fcl_text)
        try:
            rb = fuzzyc.loads(import_fcl(fcl_text, str(tmp_path / "x.fcl"))).rulebases[0]
        except fuzzyc.CompileError as error:
            assert FUZZYLITE6_FCL_NOT_READ.get(path.stem, "(none)") in str(error), path
            continue
        _assert_same_as_fll(rb, path)
        read.append(path.stem)
    assert len(read) >= 57 and not set(read) & set(FUZZYLITE6_FCL_NOT_READ)


@needs_fuzzylite
def test_fis_that_fuzzylite_6_writes_of_its_examples_imports_as_their_fll(fuzzylite6, tmp_path):
    """The same through fuzzylite 6's FisExporter (a `#` comment first; Linear outputs
    beyond their range, widened as evalfis lets them): where the file keeps to MATLAB's
    membership types and methods, it imports as the example's FLL does, compared without
    MATLAB's 101-point sampling, which the .fis import sets.  The others (fuzzylite's own
    rampmf, cosinemf, discretemf, ..., hybrid and tsukamoto types, einstein_product) are
    refused with the reason.  MF names given twice (juggler) are renamed: MATLAB's rules
    name MFs by index."""
    read = []
    for path in _examples():
        try:
            fis_text = fuzzylite6.written(path, "fis")
        except subprocess.CalledProcessError:
            continue
        try:
            text = import_fis(fis_text, str(tmp_path / "x.fis"))
        except fuzzyc.CompileError as error:
            assert re.search(r"is not supported|which fuzzyc does not import|expected numbers|an MF line reads|"
                             r"universe of 'theta' is empty", str(error)), path
            continue
        rb = fuzzyc.loads(re.sub(r"\n\s*(resolution = \d+|sampling = matlab)", "", text)).rulebases[0]
        if path.stem == "juggler":  # nine MFs named out1mf: the .fis rules name each by index, fuzzylite's
            continue  # FLL rules name the last one (its own conversion of MATLAB's file lost the other eight)
        _assert_same_as_fll(rb, path)
        read.append(path.stem)
    assert len(read) >= 38


@needs_fuzzylite
def test_every_fll_example_imports_or_fails_with_a_compile_error():
    examples = _examples()
    assert len(examples) >= 50
    imported = []
    for path in examples:
        try:
            text = import_fll(path.read_text(), str(path))
        except fuzzyc.CompileError as error:
            d = error.diagnostics[0]
            assert d.span is not None and d.span.path == str(path) and d.message
            continue
        fuzzyc.loads(text)
        imported.append(path.name)
    assert {"simple_dimmer.fll", "obstacle_avoidance.fll", "shower.fll"} <= set(imported)


@needs_fuzzylite
def test_point_lists_with_intermediate_degrees_import_as_discrete():
    text = fcl(X_Y.replace("TERM a := (0, 0) (5, 1) (10, 0);", "TERM a := (0, 0) (5, 0.5) (6, 1) (10, 0);"))
    rb = fuzzyc.loads(import_fcl(text, "d.fcl"), "d.fuzzy").rulebases[0]
    term = rb.inputs[0].terms[0]
    assert (term.shape, term.params) == ("discrete", (0, 0, 5, 0.5, 6, 1, 10, 0))
    assert term.membership([2.5, 5.5, 8, 12]).tolist() == [0.25, 0.75, 0.5, 0.0]


def test_conformance_bench_matches_what_it_imports():
    import importlib.util

    spec = importlib.util.spec_from_file_location("conformance", ROOT / "bench" / "conformance.py")
    conformance = importlib.util.module_from_spec(spec)
    sys.modules["conformance"] = conformance  # dataclasses look their module up
    spec.loader.exec_module(conformance)
    # (without pyfuzzylite at 10^4 points: the bench's column for the examples that differ)
    rows = conformance.run(max_rows=200, samples=400, grid_limit=0, high=False)
    assert not [r for r in rows if r.crash], [r.crash for r in rows if r.crash]
    imported = [r for r in rows if r.imported]
    assert imported and all(r.matched for r in imported), conformance.table(imported)
    # every matched example compiles, and its C and Python agree on every point checked
    assert all(r.verified and r.points > 400 for r in imported), conformance.table(imported)
    mamdani_ts = [r for r in rows if r.example.startswith(("mamdani/", "takagi_sugeno/"))]
    assert len(mamdani_ts) == 36 and all(r.matched for r in mamdani_ts), conformance.summary(rows)
    assert {r.example for r in imported} >= {"mamdani/simple_dimmer.fll", "takagi_sugeno/simple_dimmer.fll",
                                             "mamdani/obstacle_avoidance.fll", "takagi_sugeno/obstacle_avoidance.fll"}


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.iterdir()))
def test_mutated_files_fail_only_with_compile_errors(name):
    import random

    text = (DATA / name).read_text()
    load = import_fcl if name.endswith(".fcl") else import_fll
    rng = random.Random(name)
    for _ in range(150):
        chars = list(text)
        for _ in range(rng.randint(1, 4)):
            k = rng.randrange(len(chars))
            op = rng.random()
            if op < 0.4:
                del chars[k]
            elif op < 0.7:
                chars.insert(k, rng.choice("();:,.- \n0123456789aZ_*/#"))
            else:
                chars[k] = rng.choice("();:,.- \n0123456789aZ")
        try:
            load("".join(chars), "mutated")
        except fuzzyc.CompileError:
            pass


# ---------------------------------------------------------------- FCL as other tools write it


def test_fcl_names_of_several_words_as_ridderwares_jfuzzy_writes_them():
    # its RuleBase.readFCL takes a name as the text up to ':', ':=', IS or the line's end
    text, _ = import_fcl_with_warnings("""FUNCTION_BLOCK
VAR_INPUT
    Angle of Attack : REAL;
END_VAR
VAR_OUTPUT
    Roll Angle : REAL;
END_VAR
FUZZIFY Angle of Attack
    TERM Far Left := (-90, 1) (0, 0);
    TERM Far Right := (0, 0) (90, 1);
END_FUZZIFY
DEFUZZIFY Roll Angle
    TERM Hard Left := (-30, 1) (0, 0);
    TERM Hard Right := (0, 0) (30, 1);
    METHOD : COG;
    DEFAULT := 0.0;
END_DEFUZZIFY
RULEBLOCK
    AND : MIN;
    RULE 1 : IF Angle of Attack IS Far Left THEN Roll Angle IS Hard Left WITH 0.5;
    RULE 2 : IF Angle of Attack IS NOT Far Left THEN Roll Angle IS Hard Right;
END_RULEBLOCK
END_FUNCTION_BLOCK
""", "fly.fcl")
    rb = rb_of(text)
    assert [v.name for v in rb.inputs] == ["Angle_of_Attack"] and [v.name for v in rb.outputs] == ["Roll_Angle"]
    assert [t.name for t in rb.input("Angle_of_Attack").terms] == ["Far_Left", "Far_Right"]
    assert [fuzzyc.model.expr_text(r.antecedent) for r in rb.rules] == [
        "Angle_of_Attack is Far_Left", "Angle_of_Attack is not Far_Left"]
    assert [r.weight for r in rb.rules] == [0.5, 1]
    assert "variable 'Roll Angle' -> 'Roll_Angle'" in text  # the header lists the renames
    # words that spell no declared name stay apart, so a missing IS is still reported as one
    got, at, _ = error_of(import_fcl, fcl(X_Y, rules="RULE 1 : IF x a THEN y IS b;"), "t.fcl")
    assert got == "FCL RULE 1: expected 'IS' after 'x', found 'a'" and at == (17, 19)


def test_fcl_default_outside_the_span_of_the_terms_widens_the_universe():
    # jFuzzyLogic's Variable.reset() sets an output to its DEFAULT, whatever its terms
    body = X_Y.replace("    RANGE := (0 .. 1);\n    TERM b := (0, 0) (0.5, 1) (1, 0);",
                       "    TERM b := 5;\n    TERM c := 25;").replace("METHOD : COG;", "METHOD : COGS;")
    text, warnings = import_fcl_with_warnings(fcl(body, rules="RULE 1 : IF x IS a THEN y IS b;\n"
                                                  "    RULE 2 : IF x IS NOT a THEN y IS c;"), "t.fcl")
    y = rb_of(text).output("y")
    assert (y.lo, y.hi, y.default) == (0, 25, 0)
    assert any(w.message == "FCL DEFAULT 0 of 'y' lies outside the span of its terms, 5 .. 25; its universe "
               "is widened to 0 .. 25 to hold it" and (w.span.line, w.span.column) == (12, 16) for w in warnings)
    # with a RANGE the default must lie in it, as before
    got, at, _ = error_of(import_fcl, fcl(X_Y.replace("DEFAULT := 0;", "DEFAULT := 3;")), "t.fcl")
    assert got.startswith("default 3 of 'y' is outside the universe 0 .. 1") and at == (12, 16)


def test_fcl_statements_without_semicolon_end_at_the_next_statement():
    # jfuzzyqt's FCLParser and ridderware's JFuzzy read FCL line by line: no ';' after METHOD, ACCU, AND, ACT
    body = X_Y.replace("METHOD : COG;", "METHOD : COG").replace("DEFAULT := 0;", "DEFAULT := 0.5")
    text, warnings = import_fcl_with_warnings(fcl(body, extra="    ACT : PROD\n"), "t.fcl")
    rb = rb_of(text)
    assert rb.output("y").default == 0.5 and rb.inference.implication == "product" and len(rb.rules) == 1
    assert sorted((w.span.line, w.message) for w in warnings if "';'" in w.message) == [
        (11, "FCL: METHOD is not closed with ';'; read up to the end of its line"),
        (12, "FCL: DEFAULT is not closed with ';'; read up to the end of its line"),
        (17, "FCL: ACT is not closed with ';'; read up to the end of its line")]


def test_fcl_as_fuzzylites_exporter_writes_defaults_and_locks_and_iec_declaration_lists():
    # fuzzylite's FclExporter: `DEFAULT := value | NC;` (lock-previous) and `LOCK : RANGE;` (lock-range)
    body = X_Y.replace("DEFAULT := 0;", "DEFAULT := 0.25 | NC;\n    LOCK : RANGE;")
    text, warnings = import_fcl_with_warnings(fcl(body, inputs="x, z"), "t.fcl")
    assert rb_of(text).output("y").default == 0.25
    assert any(w.message.startswith("FCL DEFAULT := 0.25 | NC of 'y': NC (keep the last value") for w in warnings)
    assert any(w.message == "FCL input 'z' has no terms and no rule names it; left out" for w in warnings)
    # LOCK : RANGE forbids widening the range to hold a term beyond it
    singleton = body.replace("TERM b := (0, 0) (0.5, 1) (1, 0);", "TERM b := 2;").replace("COG", "COGS")
    got, _, _ = error_of(import_fcl, fcl(singleton), "t.fcl")
    assert got.startswith("FCL output 'y' locks its range 0 .. 1, but its terms reach 2 .. 2")
    got, at, _ = error_of(import_fcl, fcl(X_Y.replace("DEFAULT := 0;", "LOCK : TIGHT;")), "t.fcl")
    assert got == "FCL LOCK TIGHT is unknown (RANGE or VALID)" and at == (12, 12)


def test_fcl_without_accu_sums_as_jfuzzylogic_does():
    # jFuzzyLogic's RuleBlock.fclTree and jfuzzyqt's FCLParser take SUM when no ACCU is given
    text, warnings = import_fcl_with_warnings(fcl(X_Y), "t.fcl")
    assert rb_of(text).inference.aggregation == "sum"
    assert [w.message for w in warnings if "ACCU" in w.message] == [
        "FCL: no ACCU for output 'y'; summed (ACCU SUM), as jFuzzyLogic and jfuzzyqt take it when none is "
        "given: write ACCU to choose"]
    text, warnings = import_fcl_with_warnings(fcl(X_Y, extra="    ACCU : MAX;\n"), "t.fcl")
    assert rb_of(text).inference.aggregation == "max" and not [w for w in warnings if "ACCU" in w.message]
