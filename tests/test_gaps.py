"""The gap rows (issue 16, part 2): rules/collision_avoidance_gaps.fuzzy is a separate rule
base, NOT the paper's, beside an unchanged transcription of appendix C; controller
navigation_gaps uses it.  It checks and verifies, none of its rows repeats a row of appendix C,
and on a generated box (fuzzyc/sim/generate.py, the training seed) the paper's navigation stalls
where the gap rows reach the goal.  tests/test_verify.py verifies both files fully (every file
in rules/); here a short verify keeps the link to this file's claim."""

from __future__ import annotations

import hashlib

import pytest

import fuzzyc
from fuzzyc import build, verify
from fuzzyc.sim import generate
from fuzzyc.sim.scenario import scenario_from_text
from fuzzyc.tune_eval import simulate
from fuzzyc.sim.controller import generated_module

from conftest import ROOT

RULES = ROOT / "rules"
# sha256 of the transcription as committed (a44e902): the gap rows must not change it
TRANSCRIPTION_SHA256 = "152f737016e9184e1d16e9d13df0638a905ecbb591bef1ede60f48335504626b"


def test_the_transcription_is_unchanged():
    data = (RULES / "collision_avoidance.fuzzy").read_bytes()
    assert hashlib.sha256(data).hexdigest() == TRANSCRIPTION_SHA256


def test_gap_rows_check_verify_and_are_not_the_papers():
    gaps = fuzzyc.load(RULES / "collision_avoidance_gaps.fuzzy").rulebase("collision_avoidance_gaps")
    paper = fuzzyc.load(RULES / "collision_avoidance.fuzzy").rulebase("collision_avoidance")
    assert "NOT the paper" in gaps.description
    assert len(gaps.rules) == 20 and len(paper.rules) == 78
    conditions = [r.antecedent for r in paper.rules]
    for rule in gaps.rules:
        assert rule.antecedent not in conditions, rule
    program = fuzzyc.load(RULES / "collision_avoidance_gaps.fuzzy")
    for rb, controller in build.controllers(program, None):
        report = verify.verify(program, rb, controller, samples=2_000, seed=3)
        assert report.mismatch_count == 0, verify.render_report(report)


@pytest.fixture(scope="module")
def modules():
    return {name: generated_module(RULES / f"{name}.fuzzy", name) for name in ("navigation", "navigation_gaps")}


# box_1_0 of the training seed: 111 x 97 mm, flat face ahead, 19 mm off the path; the paper's
# rules stall before it in HIGH VH VH VL VL (no row of appendix C), the gap rows turn away
@pytest.mark.parametrize("kind, index", [("box", 0)])
def test_a_generated_box_the_gap_rows_pass_and_the_paper_does_not(modules, kind, index):
    name, text = generate.scenarios(kind, index + 1, seed=1)[index]
    paper = simulate(scenario_from_text(text, ROOT / "scenarios" / f"{name}.toml"), modules["navigation"], 7)
    assert not paper["task_met"] and paper["collisions"] == 0 and paper["uncovered_stalls"]
    gap_text = generate.with_controller(text, "navigation_gaps")
    gaps = simulate(scenario_from_text(gap_text, ROOT / "scenarios" / f"{name}.toml"), modules["navigation_gaps"], 7)
    assert gaps["task_met"] and gaps["collisions"] == 0, gaps
