"""A normal (non-editable) `pip install .` finds its grammar and templates.

The grammar and the templates live at the top of the repository; the wheel
must carry them.  This builds the wheel into a fresh virtual environment and
runs the installed `fuzzyc` from a folder outside the source tree.
"""

from __future__ import annotations

import os
import subprocess
import venv

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    home = tmp_path_factory.mktemp("install")
    env_dir = home / "venv"
    # dependencies (numpy, lark, ...) come from this interpreter's site-packages;
    # fuzzyc itself is built from the checkout and installed as a wheel
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    build = subprocess.run(
        [python, "-m", "pip", "install", "--no-deps", "--quiet", str(ROOT)],
        capture_output=True, text=True,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    return python, home


def test_installed_package_is_not_the_checkout(installed):
    python, home = installed
    where = subprocess.run(
        [python, "-c", "import fuzzyc, fuzzyc.resources as r; print(fuzzyc.__file__); print(r.grammar_path())"],
        capture_output=True, text=True, cwd=home, env={**os.environ, "PYTHONPATH": ""},
    )
    assert where.returncode == 0, where.stderr
    package, grammar = where.stdout.split()
    assert str(ROOT) not in package and "site-packages" in package
    assert "site-packages" in grammar and grammar.endswith("fuzzy.lark")


def test_installed_command_checks_a_rule_file(installed):
    python, home = installed
    rules = ROOT / "rules" / "path_tracking.fuzzy"
    fuzzyc = python.parent / "fuzzyc"
    result = subprocess.run([fuzzyc, "check", rules], capture_output=True, text=True, cwd=home,
                            env={**os.environ, "PYTHONPATH": ""})
    assert result.returncode == 0, result.stderr
    assert "ok (1 rule base, 49 rules)" in result.stdout
    # the templates travel with the wheel too
    templates = subprocess.run(
        [python, "-c", "from fuzzyc.resources import data_dir; print(data_dir('templates'))"],
        capture_output=True, text=True, cwd=home, env={**os.environ, "PYTHONPATH": ""},
    )
    assert templates.returncode == 0 and "site-packages" in templates.stdout, templates.stderr
