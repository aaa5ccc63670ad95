"""Shared fixtures and helpers: where the repository's rule files are, a CLI
runner, pyfuzzylite's outputs for an FLL text, fuzzylite 6's (C++) for a .fis, .fcl or .fll
file, and compiling a rule base text
as `fuzzyc compile` and `fuzzyc verify` do; and the order in which the test
files are handed to pytest-xdist's workers (the longest first)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
RULES = sorted((ROOT / "rules").glob("*.fuzzy"))
# the files that define rule bases (the others define controllers of them)
RULEBASE_FILES = [p for p in RULES if "\nrulebase " in p.read_text(encoding="utf-8")]


# The test files that take longest, longest first (their sums of --durations on two workers:
# 185 s for test_interop.py down to 24 s for test_formatter.py; the whole suite 1,256 s).
# pytest-xdist (--dist loadfile, pyproject.toml) hands whole files to whichever worker is free, in
# collection order: started first, the long files run beside the many short ones instead of one
# of them running alone at the end.  Only the order changes; every test runs as before.
LONGEST_FIRST = ("test_interop.py", "test_random_bases.py", "test_sim.py", "test_verify.py", "test_drive.py",
                 "test_misra.py", "test_firmware.py", "test_backends.py", "test_lsp.py", "test_progress.py",
                 "test_takagi_sugeno.py", "test_formatter.py")


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(items):
    """The files of LONGEST_FIRST first, in its order, each file's tests in their own order."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))


@pytest.fixture(scope="session")
def fuzzylite6(tmp_path_factory):
    """fuzzylite6(path, x, resolution): fuzzylite 6's outputs (Debian's libfuzzylite-dev,
    through tests/fuzzylite6/evaluate.cpp) for the rows of x, the file read by its own
    importer for the file's extension (.fis, .fcl, .fll); NaN where no rule fires.
    fuzzylite6.written(path, "fcl" | "fis"): the file as its FclExporter / FisExporter writes it."""
    if shutil.which("g++") is None or not Path("/usr/include/fl/Headers.h").exists():
        pytest.skip("needs g++ and libfuzzylite-dev")
    exe = tmp_path_factory.mktemp("fuzzylite6") / "evaluate"
    subprocess.run(["g++", "-O1", "-o", str(exe), str(ROOT / "tests" / "fuzzylite6" / "evaluate.cpp"), "-lfuzzylite"],
                   check=True, capture_output=True)

    def run(path: Path, x: np.ndarray, resolution: int) -> np.ndarray:
        rows = "\n".join(" ".join(repr(float(v)) for v in row) for row in x) + "\n"
        out = subprocess.run([str(exe), str(path), str(resolution)], input=rows, capture_output=True, text=True,
                             check=True).stdout
        return np.array([[float(v) for v in line.split()] for line in out.strip().split("\n")])

    def written(path: Path, fmt: str) -> str:
        """The file as fuzzylite 6's own exporter of `fmt` (fcl or fis) writes it."""
        return subprocess.run([str(exe), str(path), f"--{fmt}"], capture_output=True, text=True, check=True).stdout

    run.written = written
    return run


@pytest.fixture
def run_cli():
    """Run `python -m fuzzyc.cli ARGS` as a user would; returns the CompletedProcess."""

    def run(*args, cwd=None, stdin=None):
        return subprocess.run(
            [sys.executable, "-m", "fuzzyc.cli", *map(str, args)],
            capture_output=True, text=True, cwd=cwd or ROOT, input=stdin,
        )

    return run


@pytest.fixture
def write(tmp_path):
    """Write a file under tmp_path and return its path."""

    def write_file(name: str, text: str) -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write_file


def pyfuzzylite_outputs(fll: str, x: np.ndarray, one_row_at_a_time: bool = False) -> np.ndarray:
    """pyfuzzylite's outputs (rows: the values of x, its only input; columns: outputs).
    `one_row_at_a_time` for formulas with min or max, which fuzzylite takes from
    Python and which do not take arrays."""
    fl = pytest.importorskip("fuzzylite")
    engine = fl.FllImporter().from_string(fll)
    if not one_row_at_a_time:
        engine.input_variables[0].value = x
        engine.process()
        return np.stack([v.value for v in engine.output_variables], axis=1)
    out = []
    for value in x:
        engine.input_variables[0].value = value
        engine.process()
        out.append([np.asarray(v.value).item() for v in engine.output_variables])
    return np.array(out)


def raw_inputs(rb, x) -> np.ndarray:
    """Physical input values (rows x inputs) as the raw integers a controller reads."""
    from fuzzyc import verify

    return np.round(np.asarray(x) / np.array([float(verify._step(v)) for v in rb.inputs])).astype(np.int64)


def thin_corner_points(rb, count: int = 400) -> np.ndarray:
    """Raw inputs with every input (0 .. 1) 0.04 .. 0.06 from a corner of the unit box: rules
    of narrow corner terms fire there at about 1e-5 or less, far below a Q15 step."""
    rng = np.random.default_rng(3)
    shape = (count, len(rb.inputs))
    return raw_inputs(rb, np.abs(rng.integers(0, 2, size=shape) - rng.uniform(0.04, 0.06, size=shape)))


def compiled_and_verified(text: str, samples: int = 500):
    """The file's one rule base compiled as `fuzzyc compile` does and checked as
    `fuzzyc verify` does (no whole-grid pass): (controller, report)."""
    import fuzzyc
    from fuzzyc import build, verify

    program = fuzzyc.loads(text, "t.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    return controller, verify.verify(program, rb, controller, samples=samples, grid_limit=0)
