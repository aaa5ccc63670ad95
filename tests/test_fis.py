"""MATLAB .fis import (fuzzyc.interop.fis) against fuzzylite 6's own FIS
importer (Debian's libfuzzylite-dev), run through a small C++ harness
(tests/fuzzylite6/evaluate.cpp, the `fuzzylite6` fixture of conftest.py), on .fis files written in MATLAB's layout
(tests/data/fis): every membership type, mamdani and sugeno, negated and
don't-care indices, weights, and/or connections."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzyc
from fuzzyc import lower, verify
from fuzzyc.interop import export_fis, import_fis, import_text
from fuzzyc.reference import ReferenceEngine

HERE = Path(__file__).parent
FILES = sorted((HERE / "data" / "fis").glob("*.fis"))
RESOLUTION = 2000  # fuzzylite midpoints on both sides (10^4 measured too: the same to 1.4e-13)


def _rulebase(path: Path, resolution: int | None):
    """The imported rule base: MATLAB's 101-point grid, or (resolution) fuzzylite's midpoints."""
    text = import_fis(path.read_text(encoding="utf-8"), str(path))
    if resolution is not None:  # fuzzylite's midpoints, at the harness's resolution
        text = text.replace("        resolution = 101\n        sampling = matlab\n", "")
        text = text.replace("smooth = false", f"smooth = false\n        resolution = {resolution}")
    return fuzzyc.loads(text, path.stem + ".fuzzy").rulebase()


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_fis_import_equals_fuzzylite_6(path, fuzzylite6):
    rb = _rulebase(path, RESOLUTION)
    rng = np.random.default_rng(7)
    x = rng.uniform([v.lo for v in rb.inputs], [v.hi for v in rb.inputs], (300, len(rb.inputs)))
    expected = fuzzylite6(path, x, RESOLUTION)
    got = ReferenceEngine(rb).evaluate(x)
    fired = np.isfinite(expected)  # fuzzylite gives NaN where no rule fires; fuzzyc its fallback
    assert fired.mean() > 0.9
    span = np.array([v.hi - v.lo for v in rb.outputs])
    # the harness sets fuzzylite's macheps to 1e-14 (with its 1e-6 default, a rule firing
    # at most 1e-6 does not fire: 1.24e-6 of the tipper's range); measured: at most 3.2e-14
    assert (np.abs(got - expected)[fired] / np.broadcast_to(span, got.shape)[fired]).max() <= 1e-9


def test_fis_rules_read_matlabs_index_encoding():
    rb = _rulebase(HERE / "data" / "fis" / "shapes.fis", None)
    texts = [fuzzyc.model.expr_text(r.antecedent) for r in rb.rules]
    assert texts[1] == "x is mid and y is not band"  # 2 -3: a negated index
    assert texts[2] == "x is high"  # 3 0: don't care
    assert texts[3] == "x is hump or y is pos"  # connection 2: or
    assert [r.weight for r in rb.rules] == [1, 0.5, 1, 0.8, 1]
    assert rb.rules[1].consequents == {"u": "flat"}  # output index 0: the rule leaves v unset


def test_sugeno_linear_terms_take_a_coefficient_per_input_and_the_constant_last():
    rb = _rulebase(HERE / "data" / "fis" / "sugeno.fis", None)
    plane = rb.outputs[0].terms[1]
    assert plane.shape == "linear" and dict(plane.coefficients) == {"a": 2, "b": 1} and plane.params == (0.5,)
    assert rb.inference.defuzzify == "weighted_average"


def test_fis_errors_name_the_line():
    text = (HERE / "data" / "fis" / "tipper.fis").read_text().replace("'trimf',[0 5 10]", "'foomf',[0 5 10]")
    with pytest.raises(fuzzyc.CompileError) as info:
        import_text(text, "t.fis")
    d = info.value.diagnostics[0]
    assert "is a foomf, which fuzzyc does not import" in d.message and d.span.line == 33


def test_cli_imports_a_fis_file(run_cli):
    result = run_cli("import", HERE / "data" / "fis" / "tipper.fis")
    assert result.returncode == 0, result.stderr
    assert "rulebase tipper" in result.stdout and "gaussian(5, 1.5)" in result.stdout


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_fis_round_trip(path):
    rb = _rulebase(path, None)
    again = fuzzyc.loads(import_fis(export_fis(rb), "again.fis")).rulebase()
    x = np.random.default_rng(3).uniform([v.lo for v in rb.inputs], [v.hi for v in rb.inputs], (200, len(rb.inputs)))
    assert np.array_equal(ReferenceEngine(again).evaluate(x), ReferenceEngine(rb).evaluate(x))
    assert export_fis(again) == export_fis(rb)


def test_fis_export_refuses_what_fis_cannot_say():
    rb = fuzzyc.loads("""rulebase r {
        input x 0 .. 1 { partition lo@0 hi@1 }
        output y 0 .. 1 { partition a@0 b@1 default 0 }
        if x is very lo then y is a
    }""").rulebase()
    with pytest.raises(fuzzyc.CompileError, match="without hedges"):
        export_fis(rb)


# MATLAB's documented evalfis results for its tipper (the same numbers as
# tests/data/fis/tipper.fis): evalfis(fis, [2 1]) = 7.0169 and so on, 4 decimals
MATLAB_TIPPER = {(2, 1): 7.0169, (4, 5): 14.4585, (7, 8): 20.3414, (1, 2): 5.5586}


def test_imported_mamdani_takes_matlabs_101_points_and_reproduces_evalfis():
    rb = _rulebase(HERE / "data" / "fis" / "tipper.fis", None)
    assert (rb.inference.resolution, rb.inference.sampling) == (101, "matlab")
    assert rb.outputs[0].fallback == 15  # evalfis's middle of the range where no rule fires
    x = np.array(list(MATLAB_TIPPER), float)
    got = ReferenceEngine(rb).evaluate(x)[:, 0]
    assert np.array_equal(np.round(got, 4), list(MATLAB_TIPPER.values()))
    exact = ReferenceEngine(fuzzyc.loads(import_fis((HERE / "data" / "fis" / "tipper.fis").read_text(), "t.fis")
                                         .replace("        resolution = 101\n        sampling = matlab\n", ""))
                            .rulebase()).evaluate(x)[:, 0]
    assert not np.array_equal(np.round(exact, 4), list(MATLAB_TIPPER.values()))  # the grid is what matches


def _defuzz(x, mf, method):
    """MATLAB's defuzz, written from its documented rules, one row at a time."""
    if method == "centroid":
        return (mf * x).sum() / mf.sum()
    if method == "bisector":
        running = 0.0
        for k in range(len(x)):
            running += mf[k]
            if running >= mf.sum() / 2:
                return x[k]
    top = x[mf == mf.max()]
    if method == "mean_of_maxima":
        return top.mean()
    return top[np.argmin(np.abs(top))] if method == "smallest_of_maxima" else top[np.argmax(np.abs(top))]


@pytest.mark.parametrize("method", ["centroid", "bisector", "mean_of_maxima", "smallest_of_maxima",
                                    "largest_of_maxima"])
def test_matlab_sampling_follows_defuzz_on_its_grid(method):
    text = (HERE / "data" / "fis" / "tipper.fis").read_text().replace("[0 30]", "[-12 18]")
    text = text.replace("[0 5 10]", "[-12 -7 -2]").replace("[10 15 20]", "[-2 3 8]").replace("[20 25 30]", "[8 13 18]")
    rb = fuzzyc.loads(import_fis(text, "t.fis").replace("defuzzify = centroid", f"defuzzify = {method}")).rulebase()
    rng = np.random.default_rng(5)
    inputs = rng.uniform(0, 10, (40, 2))
    got = ReferenceEngine(rb).evaluate(inputs)[:, 0]
    grid = np.linspace(-12, 18, 101)
    tip = rb.outputs[0]
    for row, (service, food) in zip(got, inputs):
        s = {t.name: float(t.membership(np.array([service]))[0]) for t in rb.inputs[0].terms}
        f = {t.name: float(t.membership(np.array([food]))[0]) for t in rb.inputs[1].terms}
        levels = [max(s["poor"], f["rancid"]), s["good"], max(s["excellent"], f["delicious"])]
        mf = np.max([np.minimum(h, t.membership(grid)) for h, t in zip(levels, tip.terms)], axis=0)
        assert row == pytest.approx(_defuzz(grid, mf, method), abs=1e-12)


def test_sampling_needs_a_resolution():
    with pytest.raises(fuzzyc.CompileError, match="'sampling' chooses the discrete rule of 'resolution = N'"):
        fuzzyc.loads("""rulebase r {
            inference { sampling = matlab }
            input x 0 .. 1 { partition lo@0 hi@1 }
            output y 0 .. 1 { partition a@0 b@1 default 0 }
            if x is lo then y is a
        }""")


def test_matlab_sampling_round_trips_through_fcl_and_fll_refuses_it():
    rb = _rulebase(HERE / "data" / "fis" / "tipper.fis", None)
    fcl = fuzzyc.interop.export_fcl(rb)
    assert "(* fuzzyc: resolution = 101, sampling = matlab *)" in fcl
    again = fuzzyc.loads(fuzzyc.interop.import_fcl(fcl, "t.fcl")).rulebase()
    assert (again.inference.resolution, again.inference.sampling) == (101, "matlab")
    x = np.random.default_rng(1).uniform(0, 10, (50, 2))
    assert np.array_equal(ReferenceEngine(again).evaluate(x), ReferenceEngine(rb).evaluate(x))
    with pytest.raises(fuzzyc.CompileError, match="sampling = matlab .* has no FLL equivalent"):
        fuzzyc.interop.export_fll(rb)


def test_matlab_grid_compiles_by_the_sampled_method_within_tolerance():
    # the tipper with Gaussian tips: the sampled method's midpoints stand in for MATLAB's grid
    text = (HERE / "data" / "fis" / "tipper.fis").read_text()
    for old, new in (("'trimf',[0 5 10]", "'gaussmf',[2 5]"), ("'trimf',[10 15 20]", "'gaussmf',[2 15]"),
                     ("'trimf',[20 25 30]", "'gaussmf',[2 25]")):
        text = text.replace(old, new)
    source = import_fis(text, "gauss_tipper.fis")
    rb = fuzzyc.loads(source, "gauss_tipper.fuzzy").rulebase()
    compiled = lower.lower(rb, "gauss_tipper.fuzzy", source)
    assert compiled.strategy == "rules" and compiled.outputs[0].method == "sampled"
    _, errors = verify.measure(rb, compiled, 300)
    assert errors[0].max_percent < 0.5  # against the reference on MATLAB's 101 points (measured 0.098%)
