"""One evaluation of `fuzzyc tune`: a candidate rule file, simulated on scenarios and seeds.

A job carries everything as text (the candidate's copy of the controller's rule folder and
each scenario's TOML), so that it runs the same in this process, in a local process pool or
on a Dask worker on another machine: the result depends only on the job, never on where it
ran.  Each run is one robot with its own seed (the one-robot path is the fastest, and a run's
noise then depends on its seed alone, not on which runs share a batch).  The candidate is
compiled by fuzzyc into the generated module that would be flashed, once per job and process.
"""

from __future__ import annotations

import functools
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# The metrics the objective weighs, with their default weights: failed (1 when the task is not
# met: goal not reached, or reached with a collision), collisions (their number), time (s to the
# goal; the time limit when not reached), rms_distance (mm from the current path segment), stalls
# (uncovered-situation stalls: no rule fired for a second), clearance (the minimum body
# clearance, mm; 60, the exact range, when nothing came near: give it a negative weight to
# reward it), final_error (mm from the goal at the end).
DEFAULT_WEIGHTS = {"failed": 60.0, "collisions": 20.0, "time": 1.0, "rms_distance": 0.05, "stalls": 5.0,
                   "clearance": 0.0, "final_error": 0.05}


@dataclass(frozen=True)
class Job:
    rules: tuple[tuple[str, str], ...]  # (file name, text) of the controller's folder, candidate in place
    controller_file: str  # its file name in that folder
    controller_name: str
    runs: tuple[tuple[str, str, int], ...]  # (scenario label, TOML text, seed)


@functools.lru_cache(maxsize=8)
def candidate_module(rules: tuple[tuple[str, str], ...], controller_file: str, controller_name: str):
    """The generated module of the controller in a folder given as (file name, text) pairs."""
    from .sim.controller import generated_module

    with tempfile.TemporaryDirectory(prefix="fuzzyc-tune-") as tmp:
        for name, text in rules:
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        return generated_module(Path(tmp) / controller_file, controller_name, cache=False)


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (N,) of the points p from the segments a -> b (N, 2 each)."""
    ab = b - a
    t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-9), 0, 1)
    return np.hypot(*(p - (a + t[:, None] * ab)).T)


STUCK_TIME, STUCK_DISTANCE = 8.0, 10.0  # s, mm: a robot that moved less is stuck for good


def simulate(scenario, module, seed: int) -> dict:
    """One noisy run: the task's metrics plus the rms distance from the current segment.

    A run whose robot moved less than STUCK_DISTANCE in the last STUCK_TIME seconds ends
    there (``stuck``: the obstacles of the tuning scenarios stand still, so a robot that has not
    got away by then, through a guard turn, a replan or the stall replan after tasks.STALL_REPLAN
    periods with no rule firing, stands or turns on the spot until the time limit); it counts as
    not arrived, with the time limit as its time, as it would have."""
    from .sim.scenario import Run

    run = Run(scenario, 1, seed=seed, controller=module, record=False)
    squares, steps = 0.0, 0
    window = max(1, int(round(STUCK_TIME / (scenario.control_period))))
    trail: list[np.ndarray] = []
    stuck = False
    while not run.task.finished():
        run.step()
        if run.task.done[0]:
            continue
        squares += float(segment_distance(run.batch.pose[:, :2], run.task.A, run.task.B)[0]) ** 2
        steps += 1
        trail.append(run.batch.pose[0, :2].copy())
        if len(trail) > window:
            trail.pop(0)
            if all(np.hypot(*(p - trail[-1])) < STUCK_DISTANCE for p in trail[::20]):
                stuck = True
                break
    metrics = run.task.metrics(0)
    metrics["rms_distance"] = round(float(np.sqrt(squares / max(steps, 1))), 2)
    metrics["time_limit"] = run.task.time_limit
    metrics["stuck"] = stuck
    return metrics


def run_job(job: Job) -> list[dict]:
    """The metrics of every run of the job, in order."""
    from .sim.scenario import scenario_from_text

    module = candidate_module(job.rules, job.controller_file, job.controller_name)
    with tempfile.TemporaryDirectory(prefix="fuzzyc-tune-") as tmp:
        controller = Path(tmp) / job.controller_file  # present for the loader; the module is given
        controller.write_text(dict(job.rules)[job.controller_file], encoding="utf-8")
        results = []
        for label, text, seed in job.runs:
            scenario = scenario_from_text(text, label, controller_file=controller)
            results.append(simulate(scenario, module, seed))
    return results


def cost(metrics: dict, weights: dict[str, float]) -> float:
    """The objective of one run: the weighted metrics (lower is better)."""
    met = metrics["task_met"]
    values = {
        "failed": 0.0 if met else 1.0,
        "collisions": float(metrics["collisions"]),
        "time": metrics["time"] if metrics["goal_reached"] else metrics["time_limit"],
        "rms_distance": metrics["rms_distance"],
        "stalls": float(len(metrics["uncovered_stalls"])),
        "clearance": metrics["min_clearance_mm"] if metrics["min_clearance_mm"] is not None else 60.0,
        "final_error": metrics["final_error_mm"],
    }
    return float(sum(w * values[k] for k, w in weights.items()))
