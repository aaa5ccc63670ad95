"""Controllers: imports, composition checks, lowering and the blended outputs."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build
from fuzzyc.reference import ControllerEngine, ReferenceEngine
from fuzzyc.verify import load_python_module

from conftest import ROOT

PARTS = """\
rulebase near {
    input x 0 .. 10 { partition L@0 H@10 }
    output v 0 .. 4 { partition S@0 F@4 default 0 }
    output k 0 .. 1 { partition LO@0 HI@1 default 0 }
    if x is L then v is F, k is LO
    if x is H then v is S, k is HI
}
rulebase far {
    input x 0 .. 10 { partition L@0 H@10 }
    input y -1 .. 1 { partition N@-1 P@1 }
    output v 0 .. 4 { partition S@0 F@4 default 0 }
    output w -90 .. 90 { partition R@-90 Z@0 T@90 default 0 }
    if x is L and y is N then v is S, w is R
    if y is P then v is F, w is T
}
"""


def _controller(body: str, write):
    write("parts.fuzzy", PARTS)
    path = write("c.fuzzy", 'import "parts.fuzzy"\n' + body)
    return fuzzyc.load(path)


def _errors(body: str, write) -> list[str]:
    with pytest.raises(fuzzyc.CompileError) as caught:
        _controller(body, write)
    return [f"{d.span.line}:{d.span.column}: {d.message}" for d in caught.value.diagnostics]


def test_inputs_of_the_same_name_are_one_input(write):
    program = _controller("controller c { use near use far output v = blend(near.k, near.v, far.v) }", write)
    (c,) = program.controllers
    assert [v.name for v in c.inputs] == ["x", "y"]
    assert [v.name for v in c.outputs] == ["v"] and c.outputs[0].lo == 0 and c.outputs[0].hi == 4


def test_blend_select_and_wheels_evaluate_as_defined(write):
    program = _controller("""controller c {
        use near as N
        use far as F
        input mode 0 .. 1 { step 1 }
        output v = blend(N.k, N.v, F.v)
        output chosen = select(mode, N.v, F.v)
        output turn = F.w
        output left, right = wheels(v, turn, base = 50, lever = 25)
    }""", write)
    (c,) = program.controllers
    engine = ControllerEngine(c)
    rows = np.array([[2.0, 0.5, 0], [7.0, -0.5, 1], [10.0, 1.0, 1]])
    out = engine.evaluate(rows)
    by_name = {rb.name: ReferenceEngine(rb) for rb in c.rulebases}
    for row, values in zip(rows, out):
        n = by_name["near"](x=row[0])
        f = by_name["far"](x=row[0], y=row[1])
        assert values[0] == pytest.approx(n["k"] * n["v"] + (1 - n["k"]) * f["v"])
        assert values[1] == pytest.approx(n["v"] if row[2] >= 0.5 else f["v"])
        angle = np.radians(f["w"])
        turn = np.sin(angle) * 50 / (2 * 25)
        assert values[3] == pytest.approx(values[0] * (np.cos(angle) + turn))
        assert values[4] == pytest.approx(values[0] * (np.cos(angle) - turn))


def test_wheels_turn_on_the_spot_at_90_degrees_and_go_straight_at_0():
    wheels = fuzzyc.model.Wheels(None, None, base=53, lever=40)
    left, right = wheels.left_right(np.array([10.0, 10.0, 10.0]), np.array([0.0, 90.0, -90.0]))
    assert left[0] == right[0] == pytest.approx(10)
    assert left[1] == pytest.approx(-right[1]) and left[1] > 0  # Steer > 0 turns right
    assert right[2] > 0 > left[2]


def test_the_generated_controller_matches_its_float_composition(write):
    program = _controller("""controller c {
        use near
        use far
        output v = blend(near.k, near.v, far.v)
        output left, right = wheels(v, far.w, base = 53, lever = 40)
    }""", write)
    ((model, composite),) = build.controllers(program, None)
    module = load_python_module(build.render(composite, "python")["c.py"], "c")
    assert [i["name"] for i in module.INPUTS] == ["x", "y"]
    raw = np.array([[x, y] for x in range(0, 1001, 50) for y in range(-100, 101, 25)])
    got = module.eval_raw(raw) * np.array([o["step"] for o in module.OUTPUTS])
    exact = ControllerEngine(model).evaluate(raw * np.array([i["step"] for i in module.INPUTS]))
    widths = np.array([v.hi - v.lo for v in model.outputs])
    assert (np.abs(got - exact) / widths).max() < 0.005
    np.testing.assert_array_equal(module.step(raw[:3]), module.eval_raw(raw[:3]))


@pytest.mark.parametrize("body, at, message", [
    ("controller c { use nera output v = near.v }", "nera", "unknown rule base 'nera'"),
    ("controller c { use near use near output v = near.v }", "near output", "rule base 'near' is used twice"),
    ("controller c { use near output v = near.speed }", "speed", "rule base 'near' has no output 'speed'"),
    ("controller c { use near output v = far.v }", "far", "'far' is not a rule base this controller uses"),
    ("controller c { use near output v = blend(near.k, near.v) }", "blend", "blend takes 3 arguments, not 2"),
    ("controller c { use near output v = mix(near.k, near.v, near.v) }", "mix", "unknown function 'mix'"),
    ("controller c { use near use far output v = blend(near.k, near.v, far.w) }", "blend",
     "blend needs two values of the same universe and step"),
    ("controller c { use near output a, b = wheels(near.v, near.k, base = 53) }", "wheels",
     "wheels needs lever = MM"),
    ("controller c { use near output a = wheels(near.v, near.k, base = 53, lever = 4) }", "a =",
     "this value defines 2 outputs, not 1"),
    ("controller c { use near output v = near.v output v = near.k }", "v = near.k", "'v' is already defined"),
    ("controller c { use near output v = x2 }", "x2", "unknown name 'x2'"),
    ("controller c { use near input x 0 .. 1 { } output v = near.v }", "x 0",
     "input 'x' is already an input of a used rule base"),
])
def test_composition_errors_point_at_the_mistake(write, body, at, message):
    errors = _errors(body, write)
    where = f"2:{body.index(at) + 1}: "  # line 2: line 1 is the import
    assert any(e.startswith(where) and message in e for e in errors), errors


def test_a_controller_output_is_not_a_number(write):
    with pytest.raises(fuzzyc.CompileError, match="unexpected"):
        _controller("controller c { use near output v = 1 }", write)


def test_import_problems_are_diagnostics(write):
    path = write("a.fuzzy", 'import "missing.fuzzy"\ncontroller c { use x output v = x.v }\n')
    with pytest.raises(fuzzyc.CompileError, match="cannot import 'missing.fuzzy'"):
        fuzzyc.load(path)
    write("b.fuzzy", 'import "a2.fuzzy"\n' + PARTS)
    loop = write("a2.fuzzy", 'import "b.fuzzy"\ncontroller c { use near output v = near.v }\n')
    with pytest.raises(fuzzyc.CompileError, match="imports itself"):
        fuzzyc.load(loop)


def test_errors_in_an_imported_file_name_that_file(write):
    write("parts.fuzzy", PARTS.replace("then v is F, k is LO", "then v is FAST, k is LO"))
    path = write("c.fuzzy", 'import "parts.fuzzy"\ncontroller c { use near output v = near.v }\n')
    with pytest.raises(fuzzyc.CompileError) as caught:
        fuzzyc.load(path)
    rendered = caught.value.render()
    assert "parts.fuzzy:5:" in rendered and "'v' has no term 'FAST'" in rendered
    assert "then v is FAST" in rendered  # the imported file's own line is shown


def test_paper_controllers_use_the_paper_rule_bases():
    nav = fuzzyc.load(ROOT / "rules" / "navigation.fuzzy").controllers[0]
    assert [rb.name for rb in nav.rulebases] == ["path_tracking", "collision_avoidance"]
    assert [v.name for v in nav.outputs] == ["Speed", "Steer", "K", "Replan", "left", "right"]
    exp = fuzzyc.load(ROOT / "rules" / "exploration.fuzzy").controllers[0]
    assert [v.name for v in exp.inputs] == ["SL85", "SL45", "SLR0", "SR45", "SR85", "mode"]
    assert [v.name for v in exp.outputs] == ["Speed", "Steer", "InContact", "left", "right"]
