"""bench/profile.py, the CPU32 profiler: it builds the driver the benchmarks build and maps one
evaluation's instructions to source lines and phases; run here so that it does not rot."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyc import m68k

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.skipif(not m68k.available(), reason="needs m68k-linux-gnu-gcc and qemu-m68k (.ci/run installs them)")
def test_the_profiler_accounts_for_every_instruction_of_an_evaluation():
    command = [sys.executable, str(ROOT / "bench" / "profile.py"), str(ROOT / "rules" / "collision_avoidance.fuzzy"),
               "682", "572", "968", "840", "438"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    total = int(re.search(r": (\d+) instructions in collision_avoidance_eval", result.stdout).group(1))
    phases = result.stdout.split("by phase:")[1].split("\n  (")[0]
    counts = [int(line.split()[-1]) for line in phases.strip().splitlines()]
    assert total > 0 and sum(counts) == total, result.stdout
