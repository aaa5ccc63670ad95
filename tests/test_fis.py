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

from conftest import compiled_and_verified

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


def test_a_matlab_centroid_compiles_to_evalfis_on_its_grid():
    # the compiled centroid samples MATLAB's 101 points from lo to hi (sample_grid "ends"),
    # not the exact centroid: evalfis's documented tips, to the output's step, in C as in Python
    text = import_fis((HERE / "data" / "fis" / "tipper.fis").read_text(), "tipper.fis")
    controller, report = compiled_and_verified(text, samples=300)
    [out] = controller.outputs
    assert (out.method, out.sample_grid, out.samples) == ("sampled", "ends", 101)
    assert report.mismatch_count == 0 and report.errors[0].max_percent < 0.05, report.errors[0]
    python = verify.load_python_module(verify.render(controller, "python")[f"{controller.name}.py"], controller.name)
    step = out.step_num / out.step_den
    for (service, food), tip in MATLAB_TIPPER.items():
        assert python.evaluate(service=service, food=food)["tip"] == pytest.approx(tip, abs=step), (service, food)


def test_matlab_grid_compiles_by_the_sampled_method_within_tolerance():
    # the tipper with Gaussian tips: its centroid on MATLAB's grid
    text = (HERE / "data" / "fis" / "tipper.fis").read_text()
    for old, new in (("'trimf',[0 5 10]", "'gaussmf',[2 5]"), ("'trimf',[10 15 20]", "'gaussmf',[2 15]"),
                     ("'trimf',[20 25 30]", "'gaussmf',[2 25]")):
        text = text.replace(old, new)
    source = import_fis(text, "gauss_tipper.fis")
    rb = fuzzyc.loads(source, "gauss_tipper.fuzzy").rulebase()
    compiled = lower.lower(rb, "gauss_tipper.fuzzy", source)
    assert compiled.strategy == "rules" and compiled.outputs[0].method == "sampled"
    assert compiled.outputs[0].sample_grid == "ends"
    _, errors = verify.measure(rb, compiled, 300)
    assert errors[0].max_percent < 0.05  # against the reference on MATLAB's 101 points (Q15 rounding alone)


# ---------------------------------------------------------------- .fis files as people write them
# (the layouts and constructs found in real MATLAB / Octave files: bench/fis_corpus.py)

def _fis(system: str, mfs: str = "MF1='lo':'trimf',[0 0 10]\nMF2='hi':'trimf',[0 10 10]", rules: str = "1, 1 (1) : 1\n2, 2 (1) : 1",
         out: str = "MF1='a':'trimf',[0 0 10]\nMF2='b':'trimf',[0 10 10]") -> str:
    return (f"[System]\n{system}\n\n[Input1]\nName='x'\nRange=[0 10]\nNumMFs=2\n{mfs}\n\n"
            f"[Output1]\nName='y'\nRange=[0 10]\nNumMFs=2\n{out}\n\n[Rules]\n{rules}\n")


MAMDANI = "Name='m'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=2"


def test_fis_reads_hand_edited_layouts():
    # keys in another order, spaces around '=', a Version line, upper-case names of types and
    # methods, a trailing ';' and '%' comments, an indented section header, Windows line ends
    system = ("Type = 'Mamdani';  % the kind\nName = 'm'\nVersion = 1.0\nNumRules = 2\nNumInputs = 1\n"
              "NumOutputs = 1\nAndMethod = 'Min'\nDefuzzMethod = 'Centroid'")
    text = _fis(system, mfs="MF1 = 'lo' : 'TRIMF', [0, 0, 10];\nMF2='hi':'trimf',[0 10 10]  % rises")
    text = text.replace("[Input1]", "  [Input1]  % the input").replace("[Output1]", "[Output1];").replace("\n", "\r\n")
    source, warnings = fuzzyc.interop.import_fis_with_warnings(text, "h.fis")
    rb = fuzzyc.loads(source).rulebase()
    assert rb.inputs[0].terms[0].params == (0, 0, 10) and rb.inference.defuzzify == "centroid"
    assert [w.span.line for w in warnings if "';' or a '%' comment" in w.message] == [2]
    reference = fuzzyc.loads(import_fis(_fis(MAMDANI), "p.fis")).rulebase()
    x = np.linspace(0, 10, 21)[:, None]
    assert np.array_equal(ReferenceEngine(rb).evaluate(x), ReferenceEngine(reference).evaluate(x))


def test_fis_drops_the_zero_padding_of_older_matlab_files_and_refuses_other_extra_parameters():
    source, warnings = fuzzyc.interop.import_fis_with_warnings(
        _fis(MAMDANI, mfs="MF1='lo':'trimf',[0 0 10 0]\nMF2='hi':'gbellmf',[5 2 10 0]"), "old.fis")
    terms = fuzzyc.loads(source).rulebase().inputs[0].terms
    assert terms[0].params == (0, 0, 10) and (terms[1].shape, terms[1].params) == ("bell", (10, 5, 2))
    assert any("2 MF parameter lists end in zeros" in w.message and w.span.line == 12 for w in warnings)
    with pytest.raises(fuzzyc.CompileError, match="trimf takes 3 parameters, not 4") as info:
        import_fis(_fis(MAMDANI, mfs="MF1='lo':'trimf',[0 0 10 1]\nMF2='hi':'trimf',[0 10 10]"), "bad.fis")
    assert info.value.diagnostics[0].span.line == 12


def test_fis_reads_octaves_operators_and_power_hedges():
    system = MAMDANI.replace("NumRules=2", "NumRules=3") + (
        "\nAndMethod='einstein_product'\nOrMethod='hamacher_sum'\nImpMethod='algebraic_product'\n"
        "AggMethod='bounded_sum'\nDefuzzMethod='centroid'")
    text = _fis(system, mfs="MF1='lo':'trimf',[0 0 10]\nMF2='hi':'trimf',[0 10 10]",
                rules="1.2, 1 (1) : 1\n-2.05, 2 (0.5) : 1\n2.4, 2 (1) : 1")
    rb = fuzzyc.loads(import_fis(text, "oct.fis")).rulebase()
    inf = rb.inference
    assert (inf.and_, inf.or_, inf.implication, inf.aggregation) == (
        "einstein_product", "hamacher_sum", "product", "bounded_sum")
    conditions = [r.antecedent for r in rb.rules]
    assert [(c.hedges, c.negated) for c in conditions] == [(("very",), False), (("somewhat",), True),
                                                          (("very", "very"), False)]
    x = np.array([0.3, 0.7])  # Octave: mu ** power, then 1 - mu for a negated index
    hi = rb.inputs[0].terms[1]
    assert np.allclose(fuzzyc.hedges.apply(conditions[1].hedges, hi.membership(x)), np.sqrt(x / 10))
    with pytest.raises(fuzzyc.CompileError, match="einstein_product has no FIS equivalent"):
        export_fis(rb)  # the export writes MATLAB's names only, and MATLAB has no Einstein product


def test_fis_refuses_octave_hedges_fuzzyc_has_no_word_for_at_the_rule():
    text = _fis(MAMDANI + "\nAndMethod='min'", rules="1.3, 1 (1) : 1\n2, 2 (1) : 1")
    with pytest.raises(fuzzyc.CompileError, match=r"Octave's hedge degree \*\* 3 on term 1") as info:
        import_fis(text, "oct.fis")
    assert info.value.diagnostics[0].span.line == 24
    with pytest.raises(fuzzyc.CompileError, match="Octave's hedge on a conclusion"):
        import_fis(_fis(MAMDANI, rules="1, 1.2 (1) : 1\n2, 2 (1) : 1"), "oct.fis")


def test_a_trimf_crossing_the_range_at_a_fractional_degree_imports_as_its_points_inside():
    # what ANFIS writes: corners beyond the range; 'hi' is 0.8 at the bound 10
    text = _fis(MAMDANI, mfs="MF1='lo':'trimf',[-10 0 10]\nMF2='hi':'trapmf',[2 6 8 18]")
    source, warnings = fuzzyc.interop.import_fis_with_warnings(text, "anfis.fis")
    rb = fuzzyc.loads(source).rulebase()
    lo, hi = rb.inputs[0].terms
    assert lo.shape == "triangle" and hi.shape == "discrete"  # lo is 1 at 0: cut exactly, as before
    x = np.linspace(0, 10, 201)
    matlab = np.maximum(0, np.minimum.reduce([(x - 2) / 4, np.ones_like(x), (18 - x) / 10]))  # trapmf.m
    assert np.allclose(hi.membership(x), matlab, atol=1e-12) and hi.membership(np.array([10.0]))[0] == 0.8
    assert [w.span.line for w in warnings if "point list of its corners" in w.message] == [13]
    # a rising edge across the upper bound (0.667 at 10): not cut to a triangle peaking at 10
    rb = fuzzyc.loads(import_fis(_fis(MAMDANI, mfs="MF1='lo':'trimf',[0 0 10]\nMF2='hi':'trimf',[0 15 20]"),
                                 "edge.fis")).rulebase()
    assert np.allclose(rb.inputs[0].terms[1].membership(x), x / 15, atol=1e-12)
    # a vertical edge inside the range stays vertical (trapmf.m: 1 from b = a on)
    rb = fuzzyc.loads(import_fis(_fis(MAMDANI, mfs="MF1='lo':'trimf',[0 0 10]\nMF2='hi':'trapmf',[2 2 8 12]"),
                                 "edge.fis")).rulebase()
    x = np.array([1.0, 1.99, 2.01, 9.0])
    assert np.allclose(rb.inputs[0].terms[1].membership(x), [0, 0, 1, 0.75], atol=1e-9)


def test_fis_constructs_fuzzyc_cannot_represent_stop_at_their_line():
    cases = [  # (text, line, message): never a traceback
        (_fis(MAMDANI, rules="(x == lo) => (y == a) (1)\n2, 2 (1) : 1"), 23, "does not read 'inputs, outputs"),
        (_fis(MAMDANI, mfs="MF1='lo':'gaussmf',[0 0]\nMF2='hi':'trimf',[0 10 10]"), 12, "sigma must be positive"),
        (_fis(MAMDANI + "\nAndMethod='sum'"), 7, "AndMethod 'sum' is not supported"),
        (_fis(MAMDANI, mfs="MF1='lo':'unicamf',[0 1 2 3]\nMF2='hi':'trimf',[0 10 10]"), 12,
         r"is a unicamf, which fuzzyc does not import \(not one of MATLAB's types: a custom MF"),
        (_fis(MAMDANI + "\nDefuzzMethod='wtaver'"), 7, "DefuzzMethod 'wtaver' on a mamdani FIS"),
        (_fis(MAMDANI + "\nTypeReductionMethod='karnikmendel'",
              mfs="MF1='lo':'trimf',[0 0 10],[1],[0.2 0.2]\nMF2='hi':'trimf',[0 10 10],[1],[0.2 0.2]"), 7,
         "a type-2 FIS"),
    ]
    for text, line, message in cases:
        with pytest.raises(fuzzyc.CompileError, match=message) as info:
            import_fis(text, "c.fis")
        assert info.value.diagnostics[0].span.line == line, message


def test_fis_reads_matlabs_linear_saturations_as_shoulder_trapezoids():
    rb = fuzzyc.loads(import_fis(_fis(MAMDANI, mfs="MF1='lo':'linzmf',[2 6]\nMF2='hi':'linsmf',[4 12]"),
                                 "lin.fis")).rulebase()
    lo, hi = rb.inputs[0].terms
    x = np.linspace(0, 10, 101)
    assert np.allclose(lo.membership(x), np.clip((6 - x) / 4, 0, 1))  # linzmf.html: 1, the line, 0
    assert np.allclose(hi.membership(x), np.clip((x - 4) / 8, 0, 1))  # linsmf: 0, the line (to 1 at 12)
    with pytest.raises(fuzzyc.CompileError, match="linsmf \\[4 4\\] is a crisp step"):
        import_fis(_fis(MAMDANI, mfs="MF1='lo':'linzmf',[2 6]\nMF2='hi':'linsmf',[4 4]"), "lin.fis")
