"""The gap rows (issue 16, part 2): the paper's navigation against navigation_gaps on generated boxes and pockets.

    python bench/gap_rows.py [--heldout N] [--train N] [--jobs J] [--ablate] [--stall-replan N,N,..]

rules/navigation_gaps.fuzzy is the paper's controller with the rows of
rules/collision_avoidance_gaps.fuzzy (NOT the paper's) where appendix C has none.  The bench
prints, for both controllers, the share of held-out geometries (fuzzyc/sim/generate.py, seed 2,
one noisy run each, seed 7) that meet the task with 0 collisions, the runs with a collision and
the runs that replanned.  With --ablate it also removes each group of gap rows in turn and
prints the same on the training geometries (seed 1, the only ones the rows were chosen on).
With --stall-replan it prints the same on the training geometries (seed 1) for each value of
tasks.STALL_REPLAN given (the periods with no rule firing before the stall replan; 0 means
never), which is how that constant was chosen.
The runs go through fuzzyc.tune_eval.run_job, as `fuzzyc tune` runs them (a robot stuck for
8 s ends its run, not arrived: the column "stuck").
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fuzzyc.sim import generate, tasks  # noqa: E402
from fuzzyc.tune_eval import Job, run_job  # noqa: E402

HELD_SEED, TRAIN_SEED, RUN_SEED = 2, 1, 7
GAPS = "collision_avoidance_gaps.fuzzy"


def folder(drop: set[str] = frozenset()) -> tuple[tuple[str, str], ...]:
    """rules/ as (file name, text), the gap rows of the groups labelled in ``drop`` removed."""
    files = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "rules").glob("*.fuzzy"))}
    if drop:
        kept, group = [], None
        for line in files[GAPS].splitlines(keepends=True):
            stripped = line.strip()
            if stripped.startswith('"') and stripped.endswith('"'):
                group = stripped.strip('"')
            if group in drop and "->" in line and "Speed" not in line:
                continue
            kept.append(line)
        files[GAPS] = "".join(kept)
    return tuple(sorted(files.items()))


def groups() -> list[str]:
    text = (ROOT / "rules" / GAPS).read_text(encoding="utf-8")
    body = text[text.index("table {"):]
    return [line.strip().strip('"') for line in body.splitlines() if line.strip().startswith('"')]


def measure(rules, controller: str, kind: str, count: int, seed: int, pool) -> dict:
    runs = [(name, generate.with_controller(text, controller) if controller != "navigation" else text, RUN_SEED)
            for name, text in generate.scenarios(kind, count, seed)]
    chunks = [tuple(runs[i::8]) for i in range(8) if runs[i::8]]
    results = [m for part in pool.map(run_job, [Job(rules, f"{controller}.fuzzy", controller, c) for c in chunks])
               for m in part]
    return {"met": sum(m["task_met"] for m in results), "runs": len(results),
            "collided": sum(m["collisions"] > 0 for m in results),
            "replanned": sum(m["replans"] > 0 for m in results),
            "stall_replanned": sum(m["stall_replans"] > 0 for m in results),
            "stuck": sum(m["stuck"] for m in results)}


def _row(label: str, kind: str, m: dict) -> str:
    share = f"{m['met']}/{m['runs']} ({100 * m['met'] / m['runs']:.0f} %)"
    return (f"{label:<36} {kind:<8} {share:>14} {m['collided']:>9} {m['replanned']:>10} "
            f"{m['stall_replanned']:>10} {m['stuck']:>6}")


def _stall_replan(periods: int) -> None:
    """A worker's tasks.STALL_REPLAN (0: never; the pool's initializer, so that it holds in the
    processes that run the jobs)."""
    tasks.STALL_REPLAN = periods if periods > 0 else 10 ** 9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heldout", type=int, default=50, help="held-out geometries of each kind (seed 2)")
    ap.add_argument("--train", type=int, default=50, help="training boxes for --ablate (seed 1; pockets: 20)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--ablate", action="store_true", help="remove each group of gap rows in turn (training set)")
    ap.add_argument("--stall-replan", help="comma-separated values of tasks.STALL_REPLAN (periods, 0: never) "
                    "to compare on the training set (seed 1), instead of the held-out table")
    args = ap.parse_args()
    started = time.time()
    header = (f"{'controller':<36} {'set':<8} {'met, 0 coll.':>14} {'collided':>9} {'replanned':>10} "
              f"{'by stall':>10} {'stuck':>6}")
    if args.stall_replan:
        print(f"training geometries (seed {TRAIN_SEED}), one run each (seed {RUN_SEED})\n{header}")
        for periods in (int(v) for v in args.stall_replan.split(",")):
            with ProcessPoolExecutor(args.jobs, initializer=_stall_replan, initargs=(periods,)) as pool:
                rules = folder()
                for kind, count in (("box", args.train), ("pocket", min(args.train, 20))):
                    for controller in ("navigation", "navigation_gaps"):
                        label = f"STALL_REPLAN {periods}, {controller}"
                        print(_row(label, kind, measure(rules, controller, kind, count, TRAIN_SEED, pool)), flush=True)
        print(f"\n{time.time() - started:.0f} s")
        return
    with ProcessPoolExecutor(args.jobs) as pool:
        rules = folder()
        print(f"held-out (seed {HELD_SEED}), one run each (seed {RUN_SEED})\n{header}")
        for kind in generate.KINDS:
            for controller, label in (("navigation", "paper's rules (navigation)"),
                                      ("navigation_gaps", "with the gap rows (navigation_gaps)")):
                print(_row(label, kind, measure(rules, controller, kind, args.heldout, HELD_SEED, pool)), flush=True)
        if args.ablate:
            print(f"\nablation on the training geometries (seed {TRAIN_SEED})\n{header}")
            variants = [("all gap rows", set())] + [(f"without \"{g[:22]}..\"", {g}) for g in groups()]
            for label, drop in variants:
                rules = folder(drop)
                for kind, count in (("box", args.train), ("pocket", min(args.train, 20))):
                    print(_row(label, kind, measure(rules, "navigation_gaps", kind, count, TRAIN_SEED, pool)),
                          flush=True)
    print(f"\n{time.time() - started:.0f} s")


if __name__ == "__main__":
    main()
