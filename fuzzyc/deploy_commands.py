"""Entry points for `fuzzyc firmware` and `fuzzyc simulate --firmware` (wired in fuzzyc/cli.py).

Both print what a user reads and return an exit code; errors of the inputs are raised as
deploy.FirmwareError or deploy_build.BuildError for the CLI to report.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from . import deploy, deploy_build as db, load

# What a build leaves besides the sources, copied into the output folder once it all succeeded.
_PRODUCTS = ("firmware.m68k", "firmware.host", "firmware.map", "firmware.elf", "firmware.s37")


def _percent(value: int, budget: int) -> str:
    return f"{value:>6} of {budget:>6} bytes ({100 * value / budget:.0f}%)"


def report_lines(fw: deploy.Firmware, sizes: db.Sizes, periods: tuple[int, int, float] | None) -> list[str]:
    lines = [f"firmware: controller {fw.name}, program {fw.program}, board {fw.board} (CPU32 objects)",
             f"  ROM  .text + .rodata     {_percent(sizes.rom, db.ROM_BUDGET)}",
             f"  RAM  .data + .bss        {_percent(sizes.ram, db.RAM_BUDGET)}",
             f"       + stack <= {sizes.stack} (the deepest call chain, {' -> '.join(sizes.chain)}):"
             f" {sizes.ram + sizes.stack} of {db.RAM_BUDGET}",
             "  objects: " + ", ".join(f"{n} {c}+{d}" for n, (c, d) in sizes.per_object.items()),
             "  float helpers needed: " + (" ".join(sizes.float_symbols) or "none")]
    if periods is None:
        lines.append("  instructions per period: not measured (needs m68k-linux-gnu-gcc and qemu-m68k)")
    else:
        n, worst, mean = periods
        lines.append(f"  instructions per period (CPU32 SIL build under qemu, {n} periods of random readings, "
                     f"own code only): max {worst}, mean {mean:.0f}, budget {db.INSN_BUDGET}")
    return lines


def firmware(path, name: str, program: str, board: str, output, target: str | None,
             bios_lib: str | None = None) -> int:
    """Write the firmware into output; with a target, build it first (nothing is written when the
    build fails) and print the report against the robot's budget."""
    fw = deploy.render(load(path), name, program, board)
    if target is None:
        for written in deploy.write(fw, output):
            print(f"wrote {written}")
        return 0
    if not db.available(target):
        raise db.BuildError(f"--build {target} needs m68k-linux-gnu-gcc" + (" and qemu-m68k" if target == "cpu32"
                                                                          else " and cc"))
    with tempfile.TemporaryDirectory(prefix="fuzzyc-firmware-") as tmp:
        work = Path(tmp)
        deploy.write(fw, work)
        sizes = db.sizes(fw, db.build_objects(fw, work))
        if board == "sil":
            db.build_sil(fw, work, target)
        elif bios_lib:
            db.link_srec(fw, work, Path(bios_lib))
        periods = _measure(fw, path, name, program)
        written = deploy.write(fw, output)
        for product in _PRODUCTS + tuple(s.replace(".c", ext) for s in fw.sources for ext in (".o", ".su", ".ci")):
            if (work / product).exists():
                shutil.copy2(work / product, work / f".{product}.new")
                os.replace(work / f".{product}.new", Path(output) / product)
                written.append(Path(output) / product)
    for w in written:
        print(f"wrote {w}")
    print("\n".join(report_lines(fw, sizes, periods)))
    over = sizes.rom > db.ROM_BUDGET or sizes.ram + sizes.stack > db.RAM_BUDGET or (
        periods is not None and periods[1] > db.INSN_BUDGET)
    return 1 if over or sizes.float_symbols else 0


def _measure(fw: deploy.Firmware, path, name: str, program: str):
    """Instructions per period of the same program on the sil board (CPU32), or None without qemu."""
    if not db.available("cpu32"):
        return None
    sil = fw if fw.board == "sil" else deploy.render(load(path), name, program, "sil")
    with tempfile.TemporaryDirectory(prefix="fuzzyc-periods-") as tmp:
        work = Path(tmp)
        deploy.write(sil, work)
        db.build_sil(sil, work, "cpu32")
        return db.measure_periods(sil, work)


def simulate_firmware(scenario_path, target: str, seed=None, as_json: bool = False, timeout: float = 5.0,
                      progress: bool = False) -> int:
    """Run the scenario with the sil firmware in the loop and with the Python task on the same seed;
    print the metrics, the firmware's figures and the differences.  0 if the task was met with 0
    controller mismatches, else 1.  `progress`: bars of both runs on a terminal."""
    from .sim import sil
    from .sim.scenario import Run, load_scenario

    scenario = load_scenario(scenario_path)
    if scenario.task["kind"] == "exploration":
        from .sim.sil_exploration import ExplorationRun
        run = ExplorationRun(scenario, target, seed=seed, timeout=timeout)
    else:
        run = sil.FirmwareRun(scenario, target, seed=seed, timeout=timeout)
    try:
        metrics = run.run(progress=progress)
    except sil.FirmwareFault as fault:
        print(f"fuzzyc simulate: error: {fault}", file=sys.stderr)
        return 1
    python = Run(scenario, 1, seed=seed)
    python.run(progress=progress)
    metrics = {"scenario": scenario.name, "seed": seed, "steps": run.steps, **metrics,
               "versus_python_task": sil.compare(run, python)}
    if as_json:
        print(json.dumps(metrics, indent=2))
    else:
        for key, value in metrics.items():
            print(f"{key}: {value}")
    return 0 if metrics["task_met"] and metrics["firmware"]["controller_mismatches"] == 0 else 1
