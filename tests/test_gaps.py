"""The gap rows (issue 16, part 2): rules/collision_avoidance_gaps.fuzzy is a separate rule
base, NOT the paper's, beside an unchanged transcription of appendix C; controller
navigation_gaps uses it.  It checks and verifies, none of its rows repeats a row of appendix C,
on a generated box (fuzzyc/sim/generate.py, the training seed) the paper's navigation stalls
where the gap rows reach the goal, and on a generated pocket the gap rows reach the goal
through the main program's replan (sim/dead_end.py: the mark, the retreat, the turn toward the
new path), where the former replan (a 40 mm circle ahead, the path from where the robot stands,
path tracking left to turn it) left the robot at the mouth; and on generated boxes the main
program's guard (tasks.py) keeps the robot off the corner it turns away from, which it hit
without the guard; and in a generated wide pocket (no Replan row fires) the circling replan
(tasks.CIRCLE_TURN) gets the robot round, which circled inside without it.  tests/test_verify.py verifies both files fully (every file
in rules/); here a short verify keeps the link to this file's claim."""

from __future__ import annotations

import hashlib

import numpy as np

import pytest

import fuzzyc
from fuzzyc import build, verify
from fuzzyc.sim import generate
from fuzzyc.sim import robot as kh
from fuzzyc.sim import tasks
from fuzzyc.sim.scenario import Run, scenario_from_text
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
    assert len(gaps.rules) == 24 and len(paper.rules) == 78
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


# box_1_13 of the training seed: 85 x 86 mm, flat face ahead, 50 mm off the path; the paper's
# rules stall before it in VL HIGH LOW VL VL (no row of appendix C, and no front sensor near
# the guard's 900), the gap rows turn away.  (box_1_0, this test's box before the guard,
# the paper's rules now pass: the guard turns the robot away from the face they stall at.)
# The comparison is of the rule bases, so the main program's stall replan, which gets the
# paper's rules round this box too (a replan where they stall), is out of reach here.
@pytest.mark.parametrize("kind, index", [("box", 13)])
def test_a_generated_box_the_gap_rows_pass_and_the_paper_does_not(modules, monkeypatch, kind, index):
    name, text = generate.scenarios(kind, index + 1, seed=1)[index]
    scenario = scenario_from_text(text, ROOT / "scenarios" / f"{name}.toml")
    replanned = simulate(scenario, modules["navigation"], 7)
    assert replanned["task_met"] and replanned["stall_replans"] >= 1, replanned
    monkeypatch.setattr(tasks, "STALL_REPLAN", 10 ** 9)
    paper = simulate(scenario, modules["navigation"], 7)
    assert not paper["task_met"] and paper["collisions"] == 0 and paper["uncovered_stalls"]
    gap_text = generate.with_controller(text, "navigation_gaps")
    gaps = simulate(scenario_from_text(gap_text, ROOT / "scenarios" / f"{name}.toml"), modules["navigation_gaps"], 7)
    assert gaps["task_met"] and gaps["collisions"] == 0, gaps


# box_1_4 (132 x 72 mm, flat face ahead, 58 mm off the path) and box_1_5 (72 x 77 mm, turned
# -33 deg, 2 mm off) of the training seed: without the guard the robot, turning away from the
# box with collision avoidance leading, pivots about its inner wheel into the near corner
@pytest.mark.parametrize("index", [4, 5])
def test_the_guard_keeps_the_robot_off_the_corner_it_turns_away_from(modules, monkeypatch, index):
    name, text = generate.scenarios("box", index + 1, seed=1)[index]
    scenario = scenario_from_text(generate.with_controller(text, "navigation_gaps"),
                                  ROOT / "scenarios" / f"{name}.toml")
    now = simulate(scenario, modules["navigation_gaps"], 7)
    assert now["task_met"] and now["collisions"] == 0 and now["min_clearance_mm"] > 0, now
    monkeypatch.setattr(tasks, "GUARD_LEVEL", kh.IR_MAX + 1.0)     # no reading reaches it: no guard
    before = simulate(scenario, modules["navigation_gaps"], 7)
    assert before["collisions"] >= 1 and not before["task_met"], before


def _former_replan(self, i, pose=None, readings=None):
    """Navigation._replan before issue 16's pocket work (f9de3d9; its start point copied, as now), for
    the comparison below."""
    self.replan_count[i] += 1
    if self.planners[i] is None:
        self.planners[i] = tasks.Planner(self._base.width, self._base.height, [], self._base.inflation)
        self.planners[i].polygons = list(self._base.polygons)
    p = np.array(self.pose()[i], dtype=float)
    front = min(float(kh.ir_distance(max(self.b.readings[i, 2], self.b.readings[i, 3]))), kh.IR_RANGE)
    ahead = p[:2] + (kh.RADIUS + front + self.mark_radius) * np.array([np.cos(p[2]), np.sin(p[2])])
    self.planners[i].add_circle(ahead, self.mark_radius)
    path = self.planners[i].plan(p[:2], self.goal)
    if path is not None:
        self.paths[i], self.index[i] = path, 0
        self._refresh()


# pocket_1_2 of the training seed: 71 mm wide, 132 mm deep; the mouth rows raise Replan
def test_a_generated_pocket_the_replan_now_gets_round(modules, monkeypatch):
    name, text = generate.scenarios("pocket", 3, seed=1)[2]
    gap_text = generate.with_controller(text, "navigation_gaps")
    scenario = scenario_from_text(gap_text, ROOT / "scenarios" / f"{name}.toml")
    now = simulate(scenario, modules["navigation_gaps"], 7)
    assert now["task_met"] and now["collisions"] == 0 and now["replans"] >= 1, now
    monkeypatch.setattr(tasks.Navigation, "_replan", _former_replan)
    monkeypatch.setattr(tasks, "STALL_REPLAN", 10 ** 9)     # (nor was there a stall replan)
    before = simulate(scenario, modules["navigation_gaps"], 7)
    assert before["replans"] >= 1 and not before["goal_reached"], before


# pocket_1_6 of the training seed: 197 mm wide, 134 mm deep.  No row of appendix C or of the gap
# rows raises Replan in a pocket that wide: the robot circled inside until the time limit.  The
# circling replan (tasks.CIRCLE_TURN: the odometry heading turned 540 deg on one segment) marks
# the place (dead_end.circling_mark) and the robot backs out along the segment and drives round.
def test_a_wide_pocket_the_circling_replan_gets_round(modules, monkeypatch):
    name, text = generate.scenarios("pocket", 7, seed=1)[6]
    scenario = scenario_from_text(generate.with_controller(text, "navigation_gaps"),
                                  ROOT / "scenarios" / f"{name}.toml")
    now = simulate(scenario, modules["navigation_gaps"], 7)
    assert now["task_met"] and now["collisions"] == 0 and now["circling_replans"] == 1, now
    monkeypatch.setattr(tasks, "CIRCLE_TURN", 1e9)         # no heading turns that far: no circling replan
    before = simulate(scenario, modules["navigation_gaps"], 7)
    assert not before["goal_reached"] and before["replans"] == 0 and before["collisions"] == 0, before


def test_the_circling_replan_is_the_same_in_the_batch_and_the_one_robot_path(modules):
    """tasks.Navigation counts the heading turned on a segment twice, in _control_one and in the
    batch control: turned the same way, the two raise the circling replan in the same period."""
    name, text = generate.scenarios("pocket", 7, seed=1)[6]
    scenario = scenario_from_text(generate.with_controller(text, "navigation_gaps"),
                                  ROOT / "scenarios" / f"{name}.toml")
    one = Run(scenario, 1, seed=0, controller=modules["navigation_gaps"], record=False).task
    batch = Run(scenario, 1, seed=0, controller=modules["navigation_gaps"], record=False).task
    batch.b.one = False
    out = {"K": np.array([1.0]), "Speed": np.array([1.0]), "Steer": np.array([30.0]),
           "Replan": np.array([0.0]), "left": np.array([1.2]), "right": np.array([0.4])}
    ins = {"d": np.array([0.0]), "a": np.array([0.0]), **{n: np.array([0.0]) for n in kh.LOGICAL}}
    raised = []
    for k in range(200):
        for task in (one, batch):
            task.b.odometry[0, :2] = (450.0, 300.0)
            task.b.odometry[0, 2] = (np.radians(7.0) * k + np.pi) % (2 * np.pi) - np.pi
            task.last_inputs = ins
            task.turning[0] = False       # (the turn toward the new path is not under test)
            task.control(out)
        assert one.turned[0] == pytest.approx(batch.turned[0], abs=1e-9)
        assert one.replan_count[0] == batch.replan_count[0]
        raised.append(int(one.circled[0]))
    assert raised.index(1) == 540 // 7 + 1 and raised[-1] == 200 * 7 // 540
