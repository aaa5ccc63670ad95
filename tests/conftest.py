"""Shared fixtures: where the repository's rule files are, and a CLI runner."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
RULES = sorted((ROOT / "rules").glob("*.fuzzy"))
# the files that define rule bases (the others define controllers of them)
RULEBASE_FILES = [p for p in RULES if "\nrulebase " in p.read_text(encoding="utf-8")]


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
