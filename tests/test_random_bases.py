"""The compiler on rule bases as people write them (tests/random_bases.py), not the paper's.

100 random bases from seeds: 2-5 inputs, 2-7 triangles or trapezoids per variable that
overlap, nest and touch freely, every inference setting of the rules strategy.  Every one
compiles table-driven (the rules strategy), and each is within 0.5% of the exact reference,
measured as `compile` measures it (verify.measure, its own points: what --max-error checks),
but for THIN_FIRING, which compile refuses, saying why (none now).  A sample is built in C
(C == Python on every point) and on the CPU32 under qemu.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import fuzzyc
from fuzzyc import build, cli, m68k, verify
from fuzzyc.diagnostics import CompileError

from random_bases import random_base

SEEDS = range(100)
# refused: none.  Seeds 4 and 13 (a probabilistic sum's mean of maxima, product AND), at whose
# worst points every rule fires below two Q15 steps (4.8e-5; 2.7e-5 and 1.8e-5) at the edge of
# the rules' cover, were 2.17% and 7.2% off while the summed maxima read Q15 strengths; reading
# the wide ones (ir: maxima, probabilistic) they are 0.05%
THIN_FIRING: set[int] = set()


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
def test_every_random_base_but_thin_firing_is_within_half_a_percent(part):
    """Compile's own check on every base, a quarter of the seeds a test (the corpus is
    compiled once: _compiled keeps it); THIN_FIRING's are beyond, as compile says."""
    errors = {}
    for seed in SEEDS[part::4]:
        _, rb, controller = _compiled(seed)
        errors[seed] = _error(rb, controller)
    beyond = {s: round(e, 2) for s, e in errors.items() if e > 0.5}
    print(f"{len(errors) - len(beyond)} of {len(errors)} within 0.5%; beyond: {beyond}")
    assert set(beyond) == THIN_FIRING & set(SEEDS[part::4]), beyond


def test_thin_firing_compiles_and_a_tighter_check_says_its_cause(run_cli, tmp_path):
    # min implication, probabilistic sum, mean of maxima: at its former worst point two rules
    # fire at 2.7e-5 and 1.8e-5, both one Q15 step (7.2% off on Q15 strengths: a tie)
    text = random_base(13)
    path = tmp_path / "r.fuzzy"
    path.write_text(text)
    out = tmp_path / "out"
    assert run_cli("compile", path, "-o", out).returncode == 0
    _, rb, controller = _compiled(13)
    python = verify.load_python_module(verify.render(controller, "python")["random13.py"], "random13")
    steps = np.array([float(verify._step(v)) for v in rb.inputs])
    raw = np.round(np.array([[-5.61, -0.01, -9.99, -4.67, -3.41]]) / steps).astype(np.int64)
    errors = verify.accuracy(rb, raw, python.eval_raw(raw))
    assert errors[0].strongest < cli.THIN_FIRING and errors[0].max_percent < 0.06  # half an output step
    with pytest.raises(CompileError) as refused:  # beyond a check tighter than that error: said why
        cli._check_errors([(rb, controller)], {"random13": (1, errors)}, errors[0].max_percent / 2)
    assert "every rule fires below 2.7e-05 there, at the edge of the rules' cover" in str(refused.value)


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
