"""Firmware: the robot builds' reports, and SIL runs of the navigation and exploration scenarios, host and CPU32.

    python bench/firmware.py [--seeds 0-9] [--scenarios path_tracking,integrated,avoid_obstacle,exploration]
                             [--targets host,cpu32] [--markdown]

First the `fuzzyc firmware --board khepera --build cpu32` reports of both programs (ROM, RAM, stack, instructions
per period), and what the khepera board's host link costs on the CPU32 per period.  Then each scenario and seed with the firmware in the loop: task met, collisions,
controller mismatches, the most instructions in a period (cpu32), the largest pose difference
from the Python task on the same seed (and the metrics that differ), and the speed: simulated time over the wall time of the
loop (the firmware is built once per target, untimed; the cpu32 runs count instructions with the
qemu plugin, as `fuzzyc simulate --firmware cpu32` does), by the wall clock and by the CPU time of
the simulator and the firmware together (what one core spends; other engineers' load on a shared
machine inflates the wall clock, not this).  Target: >= 20x real time under qemu.
"""

from __future__ import annotations

import argparse
import re
import resource
import subprocess
import tempfile
import time
from pathlib import Path

from fuzzyc import deploy, deploy_build as db, load
from fuzzyc.deploy_commands import _measure, report_lines
from fuzzyc.progress import Stages
from fuzzyc.sim import sil
from fuzzyc.sim.sil_exploration import ExplorationRun
from fuzzyc.sim.scenario import Run, load_scenario

ROOT = Path(__file__).resolve().parents[1]
NAV = ROOT / "rules" / "navigation.fuzzy"


EXPLORATION = ROOT / "rules" / "exploration.fuzzy"
PROGRAMS = {"navigation": NAV, "exploration": EXPLORATION}


def robot_report(program: str = "navigation") -> list[str]:
    rules = PROGRAMS[program]
    fw = deploy.render(load(rules), program, program, "khepera")
    with tempfile.TemporaryDirectory() as tmp:
        deploy.write(fw, tmp)
        sizes = db.sizes(fw, db.build_objects(fw, Path(tmp)))
    return report_lines(fw, sizes, _measure(fw, rules, program, program))


def link_cost(scenario_name: str = "integrated") -> str:
    """The khepera board's host link on the CPU32: instructions of board_khepera.c and hostlink.c per
    period while the scenario's start lines and one replanned path arrive at 48 bytes a period (the
    board over tests/khepera_link/bios_stub.c under qemu, counted by the same plugin)."""
    host = sil.FirmwareRun(load_scenario(ROOT / "scenarios" / f"{scenario_name}.toml"), "host")
    stream = "\n".join(host.start_lines() + [host.path_line(), "Q"]) + "\n"
    fw = deploy.render(load(NAV), "navigation", "navigation", "khepera")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        deploy.write(fw, d)
        objects = []
        for source in (d / "hostlink.c", d / "board_khepera.c", ROOT / "tests" / "khepera_link" / "bios_stub.c"):
            objects.append(str(d / f"{source.stem}.o"))
            db._run([db.GCC68, *db.STRICT, "-mcpu=cpu32", "-I", str(d), "-I", str(d / "bios"), "-c", str(source),
                     "-o", objects[-1]])
        binary, plugin, log = d / "link.m68k", d / "plugin.so", d / "insns.log"
        db._run([db.GCC68, "-mcpu=cpu32", "-static", f"-Wl,-Map,{d / 'link.map'}", "-o", str(binary), *objects])
        db._run(["cc", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(plugin),
                 str(ROOT / "firmware" / "tools" / "qemu_periods.c")])
        ranges = [(int(m.group(1), 16), int(m.group(2), 16)) for m in
                  (re.match(r"^\s*\.text\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+\S*(hostlink|board_khepera)\.o$", line)
                   for line in (d / "link.map").read_text().splitlines()) if m]
        mark = next(int(line.split()[0], 16) for line in db._run([f"{db.GCC68[:-3]}nm", str(binary)]).splitlines()
                    if line.split()[-1] == "board_wait_period")
        lo, hi = min(a for a, _ in ranges), max(a + n for a, n in ranges)
        subprocess.run(["env", "-i", db.QEMU, "-cpu", "m68020", "-plugin", f"{plugin},lo={lo:#x},hi={hi:#x},mark={mark:#x}",
                        "-d", "plugin", "-D", str(log), str(binary)], input=stream, capture_output=True, text=True,
                       check=True)
        periods, worst, total = db.read_counts(log)
    return (f"host link (board_khepera.c + hostlink.c on the CPU32): {scenario_name}'s start lines and a replanned "
            f"path, {len(stream)} bytes at 48 a period: {periods} periods, at most {worst} instructions in one, "
            f"{total / len(stream):.0f} per byte")


def _firmware_run(scenario, target, seed, binary, counting):
    if scenario.task["kind"] == "exploration":
        return ExplorationRun(scenario, target, seed=seed, binary=binary, counting=counting)
    return sil.FirmwareRun(scenario, target, seed=seed, binary=binary, counting=counting)


def _children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--scenarios", default="path_tracking,integrated,avoid_obstacle,exploration")
    ap.add_argument("--targets", default="host,cpu32")
    ap.add_argument("--markdown", action="store_true", help="rows for the README's table")
    ap.add_argument("--quiet", action="store_true", help="no progress bar on a terminal")
    args = ap.parse_args()
    for program in PROGRAMS:
        print("\n".join(robot_report(program)))
        print()
    print(link_cost())
    print()
    header = ("scenario", "target", "seed", "met", "coll.", "mismatches", "insn max", "pose diff mm",
              "heading diff deg", "speed (wall)", "speed (CPU)", "metric differences")
    print(("| " + " | ".join(header) + " |") if args.markdown else "  ".join(header))
    if args.markdown:
        print("|" + "---|" * len(header))
    names, targets, seeds = args.scenarios.split(","), args.targets.split(","), _seeds(args.seeds)
    with tempfile.TemporaryDirectory() as tmp, \
            Stages(len(names) * len(targets) * (1 + len(seeds)), "bench firmware", quiet=args.quiet) as bar:
        for name in names:
            scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
            for target in targets:
                work = Path(tmp) / f"{name}-{target}"
                work.mkdir()
                bar.begin(f"{name}: build {target}")
                _, binary, counting = sil.build(scenario, target, work, scenario.task["kind"])
                for seed in seeds:
                    bar.begin(f"{name}: {target}, seed {seed}")
                    run = _firmware_run(scenario, target, seed, binary, counting)
                    t0, c0, k0 = time.perf_counter(), time.process_time(), _children()
                    m = run.run(work)
                    wall = time.perf_counter() - t0
                    cpu = time.process_time() - c0 + _children() - k0
                    python = Run(scenario, 1, seed=seed)
                    python.run()
                    d = sil.compare(run, python)
                    row = (name, target, seed, m["task_met"], m["collisions"], m["firmware"]["controller_mismatches"],
                           m["firmware"]["insn_per_period_max"] or "-", d["max_position_difference_mm"],
                           d["max_heading_difference_deg"], f"{run.batch.t / wall:.0f}x", f"{run.batch.t / cpu:.0f}x",
                           " ".join(f"{k} {v:+g}" for k, v in d["metric_differences"].items()
                                    if isinstance(v, (int, float)) and v) or "none")
                    bar.write(("| " + " | ".join(map(str, row)) + " |") if args.markdown else "  ".join(map(str, row)))


if __name__ == "__main__":
    main()
