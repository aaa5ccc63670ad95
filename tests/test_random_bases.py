"""The compiler on rule bases as people write them (tests/random_bases.py), not the paper's.

100 random bases from seeds: 2-5 inputs, 2-7 triangles or trapezoids per variable that
overlap, nest and touch freely, every inference setting of the rules strategy.  Every one
compiles table-driven (the rules strategy), and each well-posed one is within 0.5% of the
exact reference, measured as `compile` measures it (verify.measure, its own points: what
--max-error checks).  The mean of maxima under a
curved aggregation (a probabilistic sum) is ill-posed: where several rules fire near 1 the
highest point of such a set moves by the output's width for a change of strengths below any
degree resolution.  A sample is built in C (C == Python on every point) and on the CPU32 under qemu.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, m68k, verify

from random_bases import random_base

SEEDS = range(100)
ILL_POSED = {("probabilistic_sum", "mean_of_maxima")}
# of that class, within 0.5% all the same: 36, a probabilistic sum whose top is a triangle's
# apex between two midpoints, which the sampled maxima see at the reference's grid points
# beside the corners (60.8% of the range when they sampled the midpoints alone)
WELL_POSED_ALL_THE_SAME = {36}


@functools.lru_cache(maxsize=None)
def _compiled(seed: int):
    program = fuzzyc.loads(random_base(seed), f"random{seed}.fuzzy")
    [(rb, controller)] = build.controllers(program, None)
    return program, rb, controller


def _error(rb, controller) -> float:
    """The largest error against the reference, in % of the range, on compile's own points
    (verify.measure: what --max-error checks)."""
    return max(e.max_percent for e in verify.measure(rb, controller)[1])


@pytest.fixture(scope="module")
def corpus():
    return {seed: _compiled(seed) for seed in SEEDS}


def test_every_random_base_compiles_table_driven(corpus):
    strategies = {seed: c.strategy for seed, (_, _, c) in corpus.items()}
    assert set(strategies.values()) == {"rules"}, strategies
    methods = {o.method for _, _, c in corpus.values() for o in c.outputs}
    assert {"centroid", "sampled", "maxima", "singletons"} <= methods  # the corpus reaches every path
    inputs = {("chain" if i.chain else "table" if i.table else "corners") for _, _, c in corpus.values()
              for i in c.inputs}
    assert "corners" in inputs


@pytest.mark.parametrize("part", range(4))
def test_every_well_posed_random_base_is_within_half_a_percent(part):
    """Compile's own check on every well-posed base, a quarter of the seeds a test (the
    corpus is compiled once: _compiled keeps it)."""
    errors, refused = {}, []
    for seed in SEEDS[part::4]:
        _, rb, controller = _compiled(seed)
        inf = rb.inference
        if (inf.aggregation, inf.defuzzify) in ILL_POSED and seed not in WELL_POSED_ALL_THE_SAME:
            refused.append(seed)
        else:
            errors[seed] = _error(rb, controller)
    beyond = {s: round(e, 2) for s, e in errors.items() if e > 0.5}
    print(f"{len(errors) - len(beyond)} of {len(errors)} within 0.5%; beyond: {beyond}; refused class: {refused}")
    assert not beyond, beyond


def test_an_ill_posed_mean_of_maxima_is_refused_with_its_cause(run_cli, tmp_path):
    # min implication, probabilistic sum, mean of maxima: at one point B1_2's apex (0.99985 on
    # the reference's midpoints) and B1_3's, concluded twice (1 - (1 - 0.99964)(1 - 0.545) =
    # 0.99984), are within a Q15 step of each other, 21% of the range apart
    text = random_base(3)
    inf = fuzzyc.loads(text, "r.fuzzy").rulebases[0].inference
    assert (inf.aggregation, inf.defuzzify) in ILL_POSED
    path = tmp_path / "r.fuzzy"
    path.write_text(text)
    out = tmp_path / "out"
    result = run_cli("compile", path, "-o", out)
    assert result.returncode == 1 and not out.exists()
    assert "more than --max-error 0.5%" in result.stderr and "ill-posed in fixed point" in result.stderr
    assert run_cli("compile", path, "-o", out, "--max-error", "100").returncode == 0


@pytest.mark.parametrize("seed", [0, 1, 2, 5, 6, 8, 9, 11, 13, 17])
def test_random_bases_agree_in_c_and_python(corpus, seed):
    program, rb, controller = corpus[seed]
    report = verify.verify(program, rb, controller, samples=150, grid_limit=0)  # and every rule's prototypes
    assert report.mismatch_count == 0, report.mismatches


@pytest.mark.skipif(not m68k.available(), reason="needs m68k-linux-gnu-gcc and qemu-m68k (.ci/run installs them)")
@pytest.mark.parametrize("seed", [1, 2, 5])
def test_random_bases_agree_on_the_cpu32(corpus, seed):
    program, rb, controller = corpus[seed]
    report = verify.verify(program, rb, controller, samples=200, m68k=True, grid_limit=0)
    assert report.ok and report.m68k_points > 0
