"""Unsupervised improvement of path tracking in simulation."""

from __future__ import annotations

import fuzzyc
from fuzzyc import tune

from conftest import ROOT


def test_moving_the_steer_peaks_changes_only_those_numbers():
    source = (ROOT / "rules" / "path_tracking.fuzzy").read_text()
    assert tune.with_steer_peaks(source, (10, 30, 60)) == source  # the hand-written peaks
    moved = tune.with_steer_peaks(source, (12.5, 40, 70))
    changed = [(a, b) for a, b in zip(source.split("\n"), moved.split("\n")) if a != b]
    assert len(changed) == 7 and all("triangle(" in b for _, b in changed)
    steer = fuzzyc.loads(moved, "pt.fuzzy").rulebase().output("Steer")
    assert steer.term("PM").params == (12.5, 40, 70) and steer.term("NB").params == (-90, -70, -40)


def test_tuning_keeps_only_improvements_and_reports_held_out_seeds():
    lines = []
    start, best, before, after = tune.tune(ROOT / "scenarios" / "path_tracking.toml", iterations=1, robots=4,
                                           progress=lines.append)
    costs = [float(line.rsplit(" ", 1)[1]) for line in lines]
    assert costs == sorted(costs, reverse=True)  # every accepted step lowered the training cost
    assert before.runs == after.runs == 4 and before.arrived == 4
    assert after.collisions == 0
    # the tuned controller compiles like any other
    module = tune.navigation_module(best)
    assert [o["name"] for o in module.OUTPUTS] == ["Speed", "Steer", "K", "Replan", "left", "right"]
