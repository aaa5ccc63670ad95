"""MISRA C:2012 (cppcheck's addon) on every generated C file: the rule bases in rules/ (both
strategies), random bases, bases that reach the template paths those do not, and the firmware
(navigation on both boards, exploration on the khepera board).

A finding passes only when docs/misra.md records its rule as a deviation for that file; a
deviation that no finding needs any more fails too, so the list stays as short as the code allows.
"""

from __future__ import annotations

import fnmatch
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import fuzzyc
from fuzzyc import build, deploy

from conftest import ROOT, RULES
from random_bases import random_base
from test_centre_of_sums import SLIVERS, capped_slivers
from test_compound_conditions import compound
from test_exact_bisector import bisector_text, capped_text, mixed_text
from test_exact_maxima import bounded_text, maxima_text
from test_hedged_conditions import TWICE
from test_level_folds import HYBRID
from test_norms_rules import BASE as NORM_BASE
from test_operators import BASE as OPERATOR_BASE
from test_or_alternatives import ALTERNATIVES
from test_wide_degrees import (FINE_NOTTED, FUZZIFIERS, GAUSSIAN, GAUSSIAN_TERMS, LARSEN, NOTTED, OR_ED,
                               _text as wide_text)
from test_takagi_sugeno import NO_TERMS, VARIANTS

DEVIATIONS = ROOT / "docs" / "misra.md"
RANDOM_SEEDS = (0, 1, 2, 10, 52, 78, 47, 131, 13)  # trapezoid corners with: centroid (overlaps, lifted), maxima,
# sampled (max), sampled per rule, the same lifted, summed maxima, summed centroid, summed centroid lifted
# (product AND), summed maxima lifted (product implication), a probabilistic sum's maxima on wide strengths
# paths no file in rules/ takes: linear terms, sum aggregation's level shift, rule weights,
# the weighted sum, an input without terms, the other t-norms
EXTRA_BASES = {
    "ts_sum": VARIANTS["sum"].rstrip()[:-1] + "    if y is far then z is flat weight 0.5\n}\n",
    "ts_weighted_sum": VARIANTS["weighted_sum"],
    "no_terms": NO_TERMS,
    # the other t-norms' folds (ir: strength): exact in Q15, dividing in Q15 and in order, wide
    "norm_bounded": NORM_BASE.format(norm="bounded_difference"),
    "norm_hamacher": NORM_BASE.format(norm="hamacher_product"),
    "norm_einstein": NORM_BASE.format(norm="einstein_product"),
    # a rule's alternatives OR-ed (ir: strength): Hamacher's two branches on Q15 strengths,
    # Einstein's quotient on wide ones
    "or_hamacher": ALTERNATIVES.replace("and = product", "and = min").replace("probabilistic_sum", "hamacher_sum"),
    "or_einstein": ALTERNATIVES.replace("probabilistic_sum", "einstein_sum"),
    # outputs folding their levels by max and by sum side by side (ir: levels)
    "hybrid": HYBRID.replace("AND", "product"),
    # the sampled sets' other t-norms and s-norms (ir: sampled)
    "sampled_norms": OPERATOR_BASE.replace("AND", "min").replace("OR", "max")
    .replace("IMPLICATION", "hamacher_product").replace("AGGREGATION", "einstein_sum"),
    # the maxima of the other t-norms' tops (their grid peaks) and of a bounded sum (ir: maxima)
    "maxima_t_norm": maxima_text("nilpotent_minimum"),
    "maxima_bounded": bounded_text("min", "bounded_sum"),
    # the exact bisectors of max and of summed sets (ir: maxima, bisector), alone and beside the maxima;
    "bisector_min": bisector_text("min"),
    "bisector_mixed": mixed_text("product"),
    # and of sums capped at 1 where they cross it (bounded, normalized), beside a plain sum
    "bisector_capped": capped_text("product", ("bounded_sum", "sum")),
    # the centre of sums of bounded differences: lifted under a Q15 AND, each power after its multiply
    "centre_bounded": SLIVERS,
    # sampled beside that centre of sums, taken where the strengths sum to at most 1 (ir: sampled, below one)
    "capped_bounded": capped_slivers("normalized_sum"),
    # conditions' hedged and combined terms, after the fuzzified ones (ir: fuzzify)
    "hedged_combined": TWICE,
    # conditions evaluated as expressions (ir: strength, condition): a min, a Q15 and a wide AND
    "conditions_min": compound("min", "bounded_sum"),
    "conditions_q15": compound("hamacher_product", "einstein_sum"),
    "conditions_wide": compound("product", "probabilistic_sum"),
    # wide degrees (ir: fuzzify, wide): segment tables under min, corners under a product
    "wide_degrees_min": wide_text(*FUZZIFIERS["segment tables"]),
    "wide_degrees_product": wide_text(*FUZZIFIERS["corners"]).replace("and = min", "and = product"),
    # log tables (ir: fuzzify, wide, table), scaled under min (fuzzify, scaled)
    "log_tables_scaled": GAUSSIAN.replace("AND", "min").replace("NOT ", "").replace("S)", "1.2)"),
    "log_tables_product": GAUSSIAN.replace("AND", "product").replace("NOT ", "").replace("S)", "1.8)"),
    # scaled under a product, a set clipped by min from log samples (ir: sampled, log samples)
    "log_not": FINE_NOTTED,  # 'is not' on a scaled product (ir: fuzzify, scaled, log_not)
    # 'is not' from its own tables (ir: fuzzify, wide, not): scaled min and product, unscaled min
    "not_tables_min": GAUSSIAN.replace("AND", "min").replace("S)", "1.2)"),
    "not_tables_product": NOTTED,
    "not_tables_unscaled": GAUSSIAN.replace("AND", "min" + OR_ED[0]).replace("S)", "1.8)").replace(
        OR_ED[1], OR_ED[2]),
    "log_samples": LARSEN.replace("IMPLICATION", "min").replace("DEFUZZIFY", "centroid").replace("TERMS", GAUSSIAN_TERMS),
}
# the surface strategy's C is one template whatever the rule base: a two-input and a five-input
# table, and a composite of several (the other rule files' surfaces add only sizes, and 40 s)
SURFACE_FILES = ("path_tracking", "collision_avoidance", "navigation")
FINDING = re.compile(r"^(?P<file>[^:]+):(?P<line>\d+):\d+:(?P<id>[^:]+):(?P<message>.*)$")


def _controller_files(program, strategy: str) -> dict[str, str]:
    files = {}
    for _, controller in build.controllers(program, None, strategy):
        files.update(build.render(controller, "c"))
    return files


def generated_folders(directory: Path) -> list[Path]:
    """Write every generated C file, one folder per translation-unit set; returns the folders."""
    folders: dict[str, dict[str, str]] = {}
    for path in RULES:
        for strategy in ("auto", "surface") if path.stem in SURFACE_FILES else ("auto",):
            folders[f"{path.stem}-{strategy}"] = _controller_files(fuzzyc.load(path), strategy)
    for seed in RANDOM_SEEDS:
        folders[f"random{seed}"] = _controller_files(fuzzyc.loads(random_base(seed), f"random{seed}.fuzzy"), "rules")
    for name, text in EXTRA_BASES.items():
        folders[name] = _controller_files(fuzzyc.loads(text, f"{name}.fuzzy"), "rules")
    for name, files in folders.items():
        build.write_atomically(files, directory / name)
    for board in deploy.BOARDS:
        firmware = deploy.render(fuzzyc.load(ROOT / "rules" / "navigation.fuzzy"), "navigation", "navigation", board)
        deploy.write(firmware, directory / f"firmware-{board}")
    exploration = deploy.render(fuzzyc.load(ROOT / "rules" / "exploration.fuzzy"), "exploration", "exploration",
                                "khepera")
    deploy.write(exploration, directory / "firmware-exploration")
    return sorted(p for p in directory.iterdir() if p.is_dir())


def cppcheck(folder: Path) -> list[dict]:
    """The addon's findings (and any other cppcheck message) on the folder's C files."""
    include = ["-I", str(folder)] + (["-I", str(folder / "bios")] if (folder / "bios").is_dir() else [])
    result = subprocess.run(
        ["cppcheck", "-q", "--addon=misra", "--std=c99", "--error-exitcode=0",
         "--template={file}:{line}:{column}:{id}:{message}", *include, *sorted(map(str, folder.glob("*.c")))],
        capture_output=True, text=True, check=True)
    findings = []
    for line in result.stderr.splitlines():
        match = FINDING.match(line)
        assert match, f"cppcheck said something unparsed: {line}"
        findings.append(dict(match.groupdict(), rule=match["id"].removeprefix("misra-c2012-"),
                             name=Path(match["file"]).name, folder=folder.name))
    return findings


def deviations() -> list[tuple[str, list[str]]]:
    """(rule, file patterns) of each row of docs/misra.md's deviation table."""
    rows = re.findall(r"^\| *(\d+\.\d+) *\| *([^|]+?) *\|", DEVIATIONS.read_text(), flags=re.M)
    assert rows, "docs/misra.md has no deviation table"
    return [(rule, re.findall(r"`([^`]+)`", where)) for rule, where in rows]


def _deviation_of(finding: dict, table) -> tuple[str, str] | None:
    for rule, patterns in table:
        for pattern in patterns:
            if finding["rule"] == rule and fnmatch.fnmatch(finding["name"], pattern):
                return rule, pattern
    return None


@pytest.fixture(scope="module")
def findings(tmp_path_factory) -> list[dict]:
    if shutil.which("cppcheck") is None:
        pytest.fail("cppcheck is missing: .ci/run installs it (with its MISRA addon)")
    folders = generated_folders(tmp_path_factory.mktemp("misra"))
    with ThreadPoolExecutor(max_workers=2) as pool:  # cppcheck processes: a second core where one is idle
        return [finding for found in pool.map(cppcheck, folders) for finding in found]


def test_the_addon_runs(tmp_path):
    """A file with a known violation is reported: a broken addon cannot pass the test below."""
    if shutil.which("cppcheck") is None:
        pytest.fail("cppcheck is missing: .ci/run installs it (with its MISRA addon)")
    (tmp_path / "bad.c").write_text("int f(int a, int b);\nint f(int a, int b) { if (a) { return b; } return 0; }\n")
    assert "14.4" in {f["rule"] for f in cppcheck(tmp_path)}


def test_every_finding_is_fixed_or_a_recorded_deviation(findings):
    table = deviations()
    open_findings = [f for f in findings if _deviation_of(f, table) is None]
    assert not open_findings, "\n".join(f"{f['folder']}/{f['name']}:{f['line']}: {f['rule']}" for f in open_findings)


def test_every_recorded_deviation_is_still_needed(findings):
    used = {_deviation_of(f, deviations()) for f in findings}
    stale = [(rule, p) for rule, patterns in deviations() for p in patterns if (rule, p) not in used]
    assert not stale, f"docs/misra.md records deviations no generated file needs: {stale}"
