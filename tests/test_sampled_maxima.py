"""The sampled method's maxima (curved aggregations: ir sampled, lower_sampled.points):
besides the N midpoints the set is sampled at the reference's grid points next to every
term's corners, so a triangle's apex between two midpoints is seen as high as the
reference sees it, and the mean of maxima weights each point at the top by its cell."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, verify
from fuzzyc.reference import ReferenceEngine

from conftest import compiled_and_verified

# u = 998 fires `far` at 0.998999, v = 1000 fires `apex` at 1.  Under bounded_difference
# implication far's set is flat at 0.998999 on [60, 90]; apex's triangle tops at 1 at 30.1,
# which the reference's midpoints (0.01 apart) see at 0.99975, but no count of midpoints
# from 32 to 512 comes within 0.02 of it: they see it below 0.999, and took far's plateau
APEX = """rulebase apex {{
    inference {{ implication = bounded_difference  aggregation = {aggregation}  defuzzify = {method} }}
    input u 0 .. 1000 {{ term on = trapezoid(0, 999, 1000, 1000) }}
    input v 0 .. 1000 {{ term on = trapezoid(0, 999, 1000, 1000) }}
    output y 0 .. 100 {{
        term apex = triangle(10, 30.1, 50)
        term far = trapezoid(55, 60, 90, 95)
        default 0
    }}
    if v is on then y is apex
    if u is on then y is far
}}
"""


def _controller(text: str):
    program = fuzzyc.loads(text, "t.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    return rb, controller


@pytest.mark.parametrize("aggregation, method", [("probabilistic_sum", "mean_of_maxima"),
                                                 ("hamacher_sum", "smallest_of_maxima"),
                                                 ("einstein_sum", "largest_of_maxima")])
def test_an_apex_between_midpoints_is_the_maximum(aggregation, method):
    text = APEX.format(aggregation=aggregation, method=method)
    rb, controller = _controller(text)
    [out] = controller.outputs
    assert out.method == "sampled" and out.sample_positions
    exact = ReferenceEngine(rb).evaluate(np.array([[998.0, 1000.0]]))[0, 0]
    assert abs(exact - 30.1) < 0.01  # the reference: the apex, not far's plateau
    py = verify.load_python_module(verify.render(controller, "python")["apex.py"], "apex")
    for u in (997, 998):
        assert abs(py.evaluate(u=u, v=1000)["y"] - 30.1) < 0.11, u  # an output step (0.1)
    controller, report = compiled_and_verified(text, samples=300)  # C = Python, within 0.5%
    assert report.ok and report.mismatch_count == 0, report
    assert report.errors[0].max_percent < 0.1, report.errors[0]


# plateau is fired fully: its top, [30.03, 69.97], is the output's maximum; spur's three
# corners put twelve more sample points into the plateau's left half, which weigh only their
# cells: the mean of maxima stays the plateau's middle (a mean of the points alone: 49.0)
PLATEAU = """rulebase plateau {
    inference { implication = min  aggregation = einstein_sum  defuzzify = mean_of_maxima }
    input u 0 .. 1000 { term on = trapezoid(0, 999, 1000, 1000) }
    input v 0 .. 1000 { term on = trapezoid(0, 999, 1000, 1000) }
    output y 0 .. 100 {
        term plateau = trapezoid(20, 30.03, 69.97, 80)
        term spur = triangle(35, 40.02, 45.01)
        default 0
    }
    if u is on then y is plateau
    if v is on then y is spur
}
"""


def test_the_mean_of_maxima_weights_points_by_their_cells():
    rb, controller = _controller(PLATEAU)
    [out] = controller.outputs
    positions = np.array(out.sample_positions) / 16384 * 100
    top = positions[(positions > 30.03) & (positions < 69.97)]
    assert (top < 50).sum() >= (top > 50).sum() + 8  # the spur's corners: more points left of the middle
    py = verify.load_python_module(verify.render(controller, "python")["plateau.py"], "plateau")
    step = out.step_num / out.step_den
    row = np.array([[1000, 0]])
    assert abs(ReferenceEngine(rb).evaluate(row.astype(float))[0, 0] - 50.0) < 0.01
    assert abs(py.eval_raw(row)[0, 0] * step - 50.0) <= step
    assert abs(py.eval_raw(row[0])[0] * step - 50.0) <= step  # the scalar path


# jFuzzyLogic's TORCS driver (zollinka/JFuzzyLogic-x-Torcs-driver) writes `nogas` as the point
# list (5e-08, 0.999) (0.05, 0): its corner 5e-08 and the universe's end 0 share a Q14 position
CLOSE_CORNERS = """rulebase close {
    inference { defuzzify = largest_of_maxima }
    input speed 0 .. 100 { partition slow@0 fast@100 }
    output accelerate 0 .. 1 {
        term nogas = discrete(5e-08, 0.999, 0.05, 0)
        term fullgas = discrete(0.495, 0.00058, 0.5, 0.998, 1, 1)
        default 0
    }
    if speed is fast then accelerate is nogas
    if speed is slow then accelerate is fullgas
}
"""


def test_corners_closer_than_a_q14_step_keep_one_sample():
    rb, controller = _controller(CLOSE_CORNERS)
    [out] = controller.outputs
    assert controller.strategy == "rules" and out.method == "sampled"
    assert len(set(out.sample_positions)) == len(out.sample_positions)
    controller, report = compiled_and_verified(CLOSE_CORNERS, samples=200)  # C = Python
    assert report.ok and report.mismatch_count == 0, report
    # the worst (0.23%): the largest maximum where nogas's steep edge meets its clip level, between samples
    assert report.errors[0].max_percent < 0.5, report.errors[0]
