"""The generated C and Python: what they contain, how they build, how they are written."""

from __future__ import annotations

import ast as python_ast
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, m68k
from fuzzyc.verify import STRICT_FLAGS, load_python_module

from conftest import ROOT, RULES

STRATEGIES = ("rules", "surface")


def _files(path, strategy="auto"):
    program = fuzzyc.load(path)
    files = {}
    for _, controller in build.controllers(program, None, strategy):
        files.update(build.render(controller, "all"))
    return files


@pytest.fixture(scope="module", params=[(p, s) for p in RULES for s in STRATEGIES],
                ids=lambda ps: f"{ps[0].stem}-{ps[1]}")
def generated(request, tmp_path_factory):
    path, strategy = request.param
    directory = tmp_path_factory.mktemp("gen")
    files = _files(path, strategy)
    build.write_atomically(files, directory)
    return path.stem, directory, files


def _c_code(text: str) -> str:
    """C text without comments and string literals."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def test_c_has_no_floating_point_heap_or_mutable_state(generated):
    name, _, files = generated
    for filename in (f"{name}.c", f"{name}.h"):
        code = _c_code(files[filename])
        assert not re.search(r"\b(float|double|malloc|calloc|realloc|free)\b", code), filename
        assert not re.search(r"\d\.\d|\d[eE][+-]?\d", code), "no floating literal"
        includes = set(re.findall(r"#include\s*[<\"]([^>\"]+)", code))
        assert includes <= {"stdint.h", f"{name}.h"}
        # every object at file scope is a const table; the only other statics are functions
        for line in code.splitlines():
            if line.startswith("static ") and "(" not in line.split("=")[0]:
                assert line.startswith("static const "), line


def test_c_compiles_warning_free_on_the_host(generated):
    name, directory, files = generated
    for source in (f for f in files if f.endswith(".c")):
        result = subprocess.run(["cc", *STRICT_FLAGS, "-O2", "-c", str(directory / source), "-o",
                                 str(directory / "host.o")], capture_output=True, text=True)
        assert result.returncode == 0 and result.stderr == "", result.stderr


def _require(tool: str) -> None:
    if shutil.which(tool) is None:
        if os.environ.get("CI"):
            pytest.fail(f"{tool} is missing: .ci/run installs it")
        pytest.skip(f"{tool} is not installed here (CI installs it)")


def test_c_is_clean_cpu32_code(generated):
    _require(m68k.GCC)
    name, directory, files = generated
    objects = [m68k.facts(m68k.compile_object(files, source[:-2], directory))  # -Werror -pedantic -mcpu=cpu32
               for source in files if source.endswith(".c")]
    defined = {symbol for facts in objects for symbol in facts.symbols}
    for facts in objects:
        assert facts.non_cpu32_words == 0
        # no libgcc or libc helpers (64-bit division, memset, ...): only the generated functions
        assert set(facts.undefined) <= defined
        assert facts.sections.get(".data", 0) + facts.sections.get(".bss", 0) == 0


def test_c_is_clean_under_cppcheck(generated):
    _require("cppcheck")
    name, directory, files = generated
    sources = [str(directory / f) for f in files if f.endswith(".c")]
    result = subprocess.run(["cppcheck", "-q", "--std=c99", "--enable=warning,style,portability",
                             "--platform=unix32", "--error-exitcode=1", f"-I{directory}", *sources],
                            capture_output=True, text=True)
    assert result.returncode == 0 and result.stderr.strip() == "", result.stderr


def test_python_imports_only_numpy(generated):
    name, _, files = generated
    tree = python_ast.parse(files[f"{name}.py"])
    imported = {alias.name for node in python_ast.walk(tree) if isinstance(node, python_ast.Import)
                for alias in node.names}
    imported |= {node.module for node in python_ast.walk(tree) if isinstance(node, python_ast.ImportFrom)}
    assert imported == {"numpy"}


def test_python_api(generated):
    name, _, files = generated
    module = load_python_module(files[f"{name}.py"], name)
    n_in, n_out = len(module.INPUTS), len(module.OUTPUTS)
    lo = np.array([i["raw_lo"] for i in module.INPUTS])
    hi = np.array([i["raw_hi"] for i in module.INPUTS])
    one = module.eval_raw(lo)
    assert one.shape == (n_out,) and one.dtype == np.int16
    batch = module.eval_raw(np.stack([lo, hi, (lo + hi) // 2]))
    assert batch.shape == (3, n_out) and batch.dtype == np.int16
    np.testing.assert_array_equal(batch[0], one)
    physical = module.evaluate(**{i["name"]: i["raw_lo"] * i["step"] for i in module.INPUTS})
    assert set(physical) == {o["name"] for o in module.OUTPUTS}
    for o in module.OUTPUTS:
        assert physical[o["name"]] == pytest.approx(one[o["index"]] * o["step"])
    # out-of-range raw inputs are clamped to the universe
    np.testing.assert_array_equal(module.eval_raw(lo - 1000), one)
    with pytest.raises(ValueError):
        module.eval_raw(np.zeros(n_in + 1, dtype=int))


def test_header_exports_the_api_and_scales(generated):
    name, _, files = generated
    header = files[f"{name}.h"]
    prefix = name.upper()
    program = fuzzyc.load(ROOT / "rules" / f"{name}.fuzzy")
    rb = (program.rulebases + program.controllers)[0]
    entry = "step" if program.controllers else "eval"  # a controller's one entry point is NAME_step
    assert f"void {name}_{entry}(const int16_t in[{prefix}_N_IN], int16_t out[{prefix}_N_OUT]);" in header
    assert f"void {name}_{entry}_batch(" in header
    for var in rb.inputs:
        assert f"{prefix}_IN_{var.name.upper()} = " in header
        assert f"#define {prefix}_IN_{var.name.upper()}_STEP_NUM " in header
    for var in rb.outputs:
        assert f"#define {prefix}_OUT_{var.name.upper()}_RAW_MAX " in header


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_output_is_reproducible_and_names_its_source(path):
    import hashlib

    first, second = _files(path), _files(path)
    assert first == second
    for filename, text in first.items():
        source, digest = re.search(r"Generated by fuzzyc from (\S+) \(sha256 ([0-9a-f]{64})\)", text).groups()
        assert hashlib.sha256(open(source, "rb").read()).hexdigest() == digest
        if filename.startswith(path.stem + "."):
            assert source == str(path)  # a controller's rule bases name their own files


def test_compile_cli_writes_all_files(run_cli, tmp_path):
    out = tmp_path / "out"
    result = run_cli("compile", ROOT / "rules" / "path_tracking.fuzzy", "-o", out, "--target", "all")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["path_tracking.c", "path_tracking.h", "path_tracking.py"]
    assert oct((out / "path_tracking.c").stat().st_mode & 0o777) != oct(0o600)
    c_only = tmp_path / "c"
    run_cli("compile", ROOT / "rules" / "path_tracking.fuzzy", "-o", c_only, "--target", "c")
    assert sorted(p.name for p in c_only.iterdir()) == ["path_tracking.c", "path_tracking.h"]


def test_compile_report_prints_sizes_and_error(run_cli, tmp_path):
    result = run_cli("compile", ROOT / "rules" / "collision_avoidance.fuzzy", "-o", tmp_path, "--report",
                     "--samples", "2000")
    assert result.returncode == 0, result.stderr
    assert "rules strategy" in result.stdout and "bytes of tables (ROM)" in result.stdout
    percents = [float(p) for p in re.findall(r"\(([\d.]+)% of range\)", result.stdout)]
    assert len(percents) == 4 and max(percents) < 0.5


def test_a_failed_compile_touches_nothing(run_cli, tmp_path, write):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.c").write_text("precious")
    source = (ROOT / "rules" / "path_tracking.fuzzy").read_text()
    bad = write("bad.fuzzy", re.sub(r"-> PB( +)LOW", r"-> PB\1SLOW", source, count=1))
    result = run_cli("compile", bad, "-o", out)
    assert result.returncode == 1 and "has no term 'SLOW'" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["keep.c"]
    assert (out / "keep.c").read_text() == "precious"
    fresh = tmp_path / "never"
    assert run_cli("compile", bad, "-o", fresh).returncode == 1
    assert not fresh.exists()


def test_unsupported_strategy_is_a_clear_error(run_cli, write, tmp_path):
    text = """rulebase g {
        inference { defuzzify = tsukamoto }
        input x 0 .. 10 { partition A@0 B@10 }
        output y 0 .. 1 { term L = ramp(1, 0) term H = ramp(0, 1)
                          default 0 }
        if x is A then y is L
        if x is B then y is H
    }"""
    path = write("g.fuzzy", text)
    result = run_cli("compile", path, "-o", tmp_path / "o", "--strategy", "rules")
    assert result.returncode == 1
    assert ("cannot use the rules strategy: output 'y' is defuzzified by tsukamoto, which only a control surface "
            "tabulates") in result.stderr
    assert run_cli("compile", path, "-o", tmp_path / "o").returncode == 0  # auto: surface
