"""fuzzylite's FuzzyLite Language (FLL): import to .fuzzy text, export from a model.

Import (`import_fll`) reads the format as fuzzylite 6/7 and pyfuzzylite 8 write
it: `Engine:`, `InputVariable:`, `OutputVariable:` (`range`, `lock-range`,
`aggregation`, `defuzzifier`, `default`, `lock-previous`, `term`), `RuleBlock:`
(`conjunction`, `disjunction`, `implication`, `activation`, `rule`), `enabled`,
`description`, comments `#`.  Terms: Triangle, Trapezoid, Rectangle
(= trapezoid(a, a, b, b)), Ramp (a shoulder, where it lies inside the range),
Discrete point lists (as these shapes where they form one, else `discrete`),
Arc, SemiEllipse, Binary, Function (a formula, fuzzyc.expression: `function` on
inputs and integral outputs, `formula` on weighted ones), Linear on outputs
(Takagi-Sugeno), and Constant on outputs (a singleton, with WeightedAverage or
WeightedSum).  A trailing height parameter must be 1.

Semantics to know:
- `Centroid N`, `Bisector N`, `MeanOfMaximum N`: fuzzylite samples the output
  set at N midpoints; the import keeps that as `resolution = N` (N = 1000,
  pyfuzzylite 8's default, where the number is left out), and fuzzyc's reference
  engine then applies the same midpoint rule, so it agrees with fuzzylite to the
  last digit instead of differing by the discretisation error of N.
- Terms: fuzzylite's curves (Gaussian, GaussianProduct, Bell, Sigmoid,
  SigmoidDifference, SigmoidProduct, SShape, ZShape, PiShape, Cosine, Spike,
  Concave) import as the fuzzyc shapes of the same parameters; a Ramp that
  reaches beyond the range as a `ramp`.
- `aggregation: none` with a weighted defuzzifier: fuzzylite sums the activations
  of a term (UnboundedSum), so it imports as `aggregation = sum`.
- A weighted defuzzifier over area terms is Tsukamoto's (fuzzylite inverts each
  monotonic term): `defuzzify = tsukamoto`; such an output keeps its Ramps.
- Rules are fired in order, so a rule reading an output (a chained engine) sees
  the degrees given so far; fuzzyc's are final, so such a rule must come after
  the rules concluding that output (checked in `_common.build`).  Hedges of a
  conclusion carry on to the later conclusions of the rule (`_rules`).
- fuzzyc clamps every input to its universe (fuzzylite only with lock-range).
- `default: nan` and `lock-previous: true` have no equivalent: a warning, and the
  output's fallback is used when no rule fires.

Export (`export_fll`) writes inputs with `lock-range: true` (fuzzyc clamps),
singleton outputs as Constant terms with WeightedAverage (or WeightedSum), and
area outputs with the defuzzifier at the model's `resolution` if it has one, else
at `resolution` points: fuzzylite's midpoint
rule is exact on every cell where the aggregated set is linear, so its error
comes only from the cells holding a corner and shrinks as 1/resolution^2.
"""

from __future__ import annotations

import re

import numpy as np

from .. import format as fmt
from .. import expression, model, norms, terms
from ..diagnostics import Diagnostic
from ._common import (IRule, ITerm, IVar, Source, Where, build, check_term_shape, clip, finite, merge_settings,
                      points_shape, ramp, require_choice, widen_to_points)
from ._export import (conclusion_words, export_error, exported_rules, expr_words, has_not, push_not,
                      resolve_rulebase)
from ._rules import RuleParser, tokenize

CONJUNCTION = {"Minimum": "min", "AlgebraicProduct": "product", "BoundedDifference": "bounded_difference",
               "DrasticProduct": "drastic_product", "EinsteinProduct": "einstein_product",
               "HamacherProduct": "hamacher_product", "NilpotentMinimum": "nilpotent_minimum"}
DISJUNCTION = {"Maximum": "max", "AlgebraicSum": "probabilistic_sum", "BoundedSum": "bounded_sum",
               "DrasticSum": "drastic_sum", "EinsteinSum": "einstein_sum", "HamacherSum": "hamacher_sum",
               "NilpotentMaximum": "nilpotent_maximum", "NormalizedSum": "normalized_sum",
               "UnboundedSum": "sum"}
# fuzzyc's aggregation 'sum' is fuzzylite's UnboundedSum
AGGREGATION = dict(DISJUNCTION)
DEFUZZIFIER = {"Centroid": "centroid", "Bisector": "bisector", "MeanOfMaximum": "mean_of_maxima",
               "SmallestOfMaximum": "smallest_of_maxima", "LargestOfMaximum": "largest_of_maxima",
               "WeightedAverage": "weighted_average", "WeightedSum": "weighted_sum"}
INTEGRAL = {"Centroid", "Bisector", "MeanOfMaximum", "SmallestOfMaximum", "LargestOfMaximum"}
UNSUPPORTED_TERMS = {"Activated", "Aggregated"}
# the classes fuzzylite's weighted defuzzifiers invert (Term.is_monotonic): Tsukamoto's inference
TSUKAMOTO_CLASSES = {"Arc", "Concave", "Ramp", "Sigmoid", "SShape", "ZShape"}
# FLL term class -> fuzzyc shape, with the same parameters in the same order
CURVES = {"Gaussian": "gaussian", "GaussianProduct": "gaussian_product", "Bell": "bell", "Sigmoid": "sigmoid",
          "SigmoidDifference": "sigmoid_difference", "SigmoidProduct": "sigmoid_product", "SShape": "s_shape",
          "ZShape": "z_shape", "PiShape": "pi_shape", "Cosine": "cosine", "Spike": "spike", "Concave": "concave",
          "Arc": "arc", "SemiEllipse": "semi_ellipse"}
COUNTS = {"Triangle": 3, "Trapezoid": 4, "Rectangle": 2, "Ramp": 2, "Binary": 2, **{c: len(terms.SHAPES[s]) for c, s in CURVES.items()}}
# pyfuzzylite 8's IntegralDefuzzifier.default_resolution: the points of `Centroid` written without a number
# (fuzzylite 6/7 always write the number)
DEFAULT_RESOLUTION = 1000
# the comment export puts after the defuzzifier of a model that fuzzyc integrates exactly, so that
# importing the export gives that model back (fuzzylite itself samples the written N points)
EXACT_MARK = "fuzzyc: resolution = exact"


class _Line:
    def __init__(self, number: int, key: str, value: str, key_col: int, value_col: int):
        self.number, self.key, self.value, self.key_col, self.value_col = number, key, value, key_col, value_col

    def at(self, offset: int = 0, length: int | None = None) -> Where:
        return Where(self.number, self.value_col + offset, length or max(1, len(self.value) - offset))

    @property
    def key_where(self) -> Where:
        return Where(self.number, self.key_col, len(self.key))

    def words(self) -> list[tuple[str, Where]]:
        return [(m.group(), Where(self.number, self.value_col + m.start(), len(m.group())))
                for m in re.finditer(r"\S+", self.value)]


def _lines(text: str, src: Source) -> list[_Line]:
    found = []
    for number, raw in enumerate(text.split("\n"), 1):
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        m = re.match(r"(\s*)([A-Za-z][A-Za-z0-9_-]*)\s*:\s?(.*)\Z", line)
        if m is None:
            src.error(f"FLL: expected 'key: value', found '{line.strip()}'", Where(number, len(line) - len(line.lstrip()) + 1,
                                                                                 len(line.strip())))
        value = m.group(3).strip()
        value_col = m.start(3) + 1 + (len(m.group(3)) - len(m.group(3).lstrip()))
        found.append(_Line(number, m.group(2), value, m.start(2) + 1, value_col))
    return found


class _Importer:
    def __init__(self, text: str, path: str):
        self.src = Source(text, path, "FLL")
        self.vars: dict[str, IVar] = {}
        self.raw_terms: dict[str, list[_Line]] = {}
        self.rule_lines: list[_Line] = []
        self.block: dict[str, tuple[str, Where]] = {}
        self.name = None
        self.description = None
        self.where = None
        self.weighted: dict[str, tuple[str, Where, str]] = {}  # output -> (defuzzifier, where, its type word)
        self.locked: dict[str, bool] = {}  # variable -> lock-range

    def error(self, message, where, hint=None):
        self.src.error(message, where, hint)

    def run(self) -> str:
        section = None
        var: IVar | None = None
        for line in _lines(self.src.text, self.src):
            key = line.key
            if key in ("Engine", "InputVariable", "OutputVariable", "RuleBlock"):
                section, var = key, None
                if key == "Engine":
                    if self.where is not None:
                        self.error("FLL: a second Engine; import takes one per file", line.key_where)
                    self.name, self.where = line.value or None, line.key_where
                elif key == "RuleBlock":
                    pass
                else:
                    name = line.value
                    if not name:
                        self.error(f"FLL {key} needs a name", line.key_where)
                    if name in self.vars:
                        self.error(f"FLL variable '{name}' is declared twice", line.at())
                    kind = "input" if key == "InputVariable" else "output"
                    var = IVar(name, kind, line.at())
                    self.vars[name] = var
                    self.raw_terms[name] = []
                continue
            if section is None:
                self.error(f"FLL: '{key}' before any Engine, InputVariable, OutputVariable or RuleBlock",
                           line.key_where)
            if key == "description":
                if section == "Engine":
                    self.description = line.value or None
                elif var is not None:
                    var.description = line.value or None
                continue
            if key == "enabled":
                if line.value.lower() != "true":
                    what = f"{section} '{var.name}'" if var else section
                    self.error(f"FLL {what} is disabled (enabled: {line.value}); fuzzyc imports enabled "
                               "components only", line.at())
                continue
            if section in ("InputVariable", "OutputVariable"):
                self.variable_property(var, line)
            elif section == "RuleBlock":
                self.ruleblock_property(line)
            else:
                self.error(f"FLL: '{key}' is not a property of the Engine", line.key_where)
        return self.finish()

    def variable_property(self, var: IVar, line: _Line) -> None:
        key = line.key
        # fuzzylite 5's names, which fuzzylite 6 still reads (its FllImporter::processOutputVariable:
        # `accumulation` as aggregation, with a warning; `lock-valid` as lock-previous)
        if var.kind == "output" and key == "accumulation":
            self.src.warn("FLL 'accumulation' is fuzzylite 5's name of 'aggregation' (fuzzylite 6 reads it so, "
                          "with a warning); read so", line.key_where)
            key = "aggregation"
        elif var.kind == "output" and key == "lock-valid":
            key = "lock-previous"
        if key == "range":
            words = line.words()
            if len(words) != 2:
                self.error("FLL range takes two numbers: range: lo hi", line.at())
            var.lo, var.hi = (finite(self._number(w, where, "range"), self.src, where, f"FLL range of '{var.name}'")
                              for w, where in words)
        elif key == "lock-range":  # fuzzyc clamps inputs always; an output's range may be widened (finish)
            self.locked[var.name] = line.value.lower() == "true"
        elif key == "term":
            self.raw_terms[var.name].append(line)
        elif var.kind == "input":
            self.error(f"FLL: '{key}' is not a property of an InputVariable", line.key_where)
        elif key == "default":
            value = line.value
            if value.lower() in ("nan", "-nan"):
                self.src.warn(f"FLL default: nan of '{var.name}' has no equivalent; fuzzyc uses the output's "
                              "fallback when no rule fires", line.at())
            else:
                var.default = finite(self._number(value, line.at(), "default"), self.src, line.at(),
                                     f"FLL default of '{var.name}'")
                var.default_where = line.at()
        elif key == "lock-previous":
            if line.value.lower() == "true":
                self.src.warn(f"FLL lock-previous: true of '{var.name}' (keep the last value when no rule fires) is "
                              "not supported; fuzzyc uses the output's fallback", line.at())
        elif key == "aggregation":
            name = line.value.split()[0] if line.value else "none"
            if name == "none":
                var.settings.setdefault("_aggregation_none", ("none", line.at()))
                return
            value = AGGREGATION.get(name)
            if value is None:
                self.error(f"FLL aggregation {name} is unknown", line.at())
            var.settings["aggregation"] = (require_choice(self.src, "aggregation", value, line.at(),
                                                          f"aggregation {name}"), line.at())
        elif key == "defuzzifier":
            words = line.words()
            name = words[0][0] if words else "none"
            if name == "none":
                self.error(f"FLL output '{var.name}' has no defuzzifier", line.at())
            value = DEFUZZIFIER.get(name)
            if value is None:
                self.error(f"FLL defuzzifier {name} is unknown", line.at())
            if name == "WeightedAverage" or name == "WeightedSum":
                kind = words[1][0] if len(words) > 1 else "Automatic"
                if kind == "Tsukamoto" and name == "WeightedSum":
                    self.error(f"FLL {name} Tsukamoto is not supported by fuzzyc yet", words[1][1])
                if kind not in ("Automatic", "TakagiSugeno", "Tsukamoto"):
                    self.error(f"FLL {name} {kind} is unknown (Automatic, TakagiSugeno or Tsukamoto)", words[1][1])
                self.weighted[var.name] = (name, line.at(), kind)
            require_choice(self.src, "defuzzify", value, line.at(), f"defuzzifier {name}")
            var.settings["defuzzify"] = (value, line.at())
            raw = self.src.text.split("\n")[line.number - 1]
            if name in INTEGRAL and EXACT_MARK in raw.split("#", 1)[-1]:
                pass  # written by fuzzyc's export from an exact model: exact again
            elif name in INTEGRAL:  # fuzzylite samples the set at N midpoints: keep N, to agree to the last digit
                resolution = words[1][0] if len(words) > 1 else str(DEFAULT_RESOLUTION)
                where = words[1][1] if len(words) > 1 else line.at()
                if not resolution.isdigit() or int(resolution) < 2:
                    self.error(f"FLL {name} resolution '{resolution}' is not a whole number of points", where)
                var.settings["resolution"] = (str(int(resolution)), where)
        else:
            self.error(f"FLL: '{key}' is not a property of an OutputVariable", line.key_where)

    def _number(self, text: str, where: Where, what: str) -> float:
        try:
            return float(text)
        except ValueError:
            self.error(f"FLL {what}: '{text}' is not a number", where)

    def ruleblock_property(self, line: _Line) -> None:
        key = line.key
        name = line.value.split()[0] if line.value else "none"
        if key == "rule":
            self.rule_lines.append(line)
            return
        if key == "activation" and name in CONJUNCTION:
            # fuzzylite 5's `activation: TNorm` is the implication (fuzzylite 6's FllImporter::processRuleBlock
            # reads it so, with a warning)
            self.src.warn(f"FLL 'activation: {name}' is fuzzylite 5's name of 'implication: {name}' (fuzzylite 6 "
                          "reads it so, with a warning); read so", line.key_where)
            key = "implication"
        elif key == "activation":
            if name not in ("none", "General"):
                self.error(f"FLL activation {name} is not supported by fuzzyc (only General: every rule)",
                           line.at())
            return
        tables = {"conjunction": (CONJUNCTION, "and"), "disjunction": (DISJUNCTION, "or"),
                  "implication": (CONJUNCTION, "implication")}
        if key not in tables:
            self.error(f"FLL: '{key}' is not a property of a RuleBlock", line.key_where)
        if name == "none":
            return
        table, setting = tables[key]
        value = table.get(name)
        if value is None:
            self.error(f"FLL {key} {name} is unknown", line.at())
        require_choice(self.src, setting, value, line.at(), f"{key} {name}")
        if setting in self.block and self.block[setting][0] != value:
            self.error(f"FLL {key} is {self.block[setting][0]} in an earlier RuleBlock (line "
                       f"{self.block[setting][1].line}) and {value} here; fuzzyc has one per rule base", line.at())
        self.block[setting] = (value, line.at())

    def term(self, var: IVar, line: _Line) -> ITerm:
        words = line.words()
        if len(words) < 2:
            self.error("FLL term: expected 'term: NAME Class parameters'", line.at())
        (name, name_at), (cls, cls_at) = words[0], words[1]
        what = f"FLL term '{name}'"
        params = words[2:]
        if cls == "Function":
            return self.function(var, name, name_at, cls_at, line)
        if cls in UNSUPPORTED_TERMS:
            check_term_shape(self.src, cls, cls_at, what)
        if cls == "Discrete":
            values = [self._number(w, at, what) for w, at in params]
            if len(values) % 2:
                self.error(f"{what}: Discrete takes x y pairs", cls_at)
            points = list(zip(values[0::2], values[1::2]))
            return ITerm(name, *points_shape(points, var.lo, var.hi, self.src, cls_at, what), name_at)
        if cls == "Constant":
            if var.kind == "input":
                self.error(f"{what} is a Constant on an input, which fuzzyc does not support", cls_at)
            if var.name not in self.weighted:
                self.error(f"{what} is a Constant on an output whose defuzzifier is not WeightedAverage or "
                           "WeightedSum", cls_at)
            if len(params) != 1:
                self.error(f"{what}: Constant takes one value", cls_at)
            value = finite(self._number(params[0][0], params[0][1], what), self.src, params[0][1], what)
            return ITerm(name, "singleton", (value,), name_at)
        if cls == "Linear":
            return self.linear(var, name, name_at, cls_at, params)
        if cls == "Binary":  # `Binary start direction`: on from start towards direction (often inf or -inf)
            if len(params) not in (2, 3):
                self.error(f"{what}: Binary takes a start and a direction (and an optional height)", cls_at)
            start = finite(self._number(*params[0], what), self.src, params[0][1], f"{what}: the start")
            direction = self._number(*params[1], what)
            if direction == start or direction != direction:
                self.error(f"{what}: Binary's direction must differ from its start", params[1][1])
            return ITerm(name, "binary", (start, 1.0 if direction > start else -1.0), name_at)
        if cls not in COUNTS:
            self.error(f"{what} uses the unknown term class '{cls}'", cls_at)
        n = COUNTS[cls]
        values = [finite(self._number(w, at, what), self.src, at, f"{what}: a parameter") for w, at in params]
        if len(values) == n + 1:
            if values[-1] != 1.0:
                self.error(f"{what} has height {values[-1]:g}; fuzzyc's terms have height 1", params[-1][1])
            values = values[:-1]
        if len(values) != n:
            self.error(f"{what}: {cls} takes {n} parameters (and an optional height), not {len(values)}", cls_at)
        if cls == "Triangle":
            return ITerm(name, "triangle", tuple(values), name_at)
        if cls == "Trapezoid":
            return ITerm(name, "trapezoid", tuple(values), name_at)
        if cls == "Rectangle":
            a, b = sorted(values)
            return ITerm(name, "rectangle", (a, b), name_at)
        if cls in CURVES:
            return ITerm(name, CURVES[cls], tuple(values), name_at)
        start, end = values
        tsukamoto = var.kind == "output" and var.name in self.weighted  # keeps its shape: the inverse is its own
        if start != end and var.lo <= min(start, end) and max(start, end) <= var.hi and not tsukamoto:
            return ITerm(name, *ramp(start, end, var.lo, var.hi, self.src, name_at, what), name_at)
        return ITerm(name, "ramp", (start, end), name_at)  # a shoulder reaching beyond the range

    def linear(self, var: IVar, name: str, name_at: Where, cls_at: Where, params) -> ITerm:
        """`Linear c_1 .. c_n [k]`: a coefficient per input variable in the order they
        are declared, and the constant (0 when left out), as fuzzylite reads it."""
        what = f"FLL term '{name}'"
        if var.kind == "input" or var.name not in self.weighted:
            self.error(f"{what} is a Linear term, which needs an output with WeightedAverage or WeightedSum",
                       cls_at)
        inputs = [v for v in self.vars.values() if v.kind == "input"]
        values = [finite(self._number(w, at, what), self.src, at, f"{what}: a coefficient") for w, at in params]
        if len(values) not in (len(inputs), len(inputs) + 1):
            self.error(f"{what}: Linear takes a coefficient for each of the {len(inputs)} inputs "
                       f"({', '.join(v.name for v in inputs)}) and an optional constant, not {len(values)} numbers",
                       cls_at)
        constant = values[len(inputs)] if len(values) > len(inputs) else 0.0
        return ITerm(name, "linear", (constant,), name_at,
                     tuple((v.name, c) for v, c in zip(inputs, values) if c != 0.0))

    def function(self, var: IVar, name: str, name_at: Where, cls_at: Where, line: _Line) -> ITerm:
        """`Function FORMULA`: on an output with a weighted defuzzifier a point term
        (fuzzyc's formula), elsewhere a membership function of x (fuzzyc's function)."""
        start = cls_at.column + len("Function") - line.value_col
        try:
            formula = expression.parse(line.value[start:])
        except expression.ExpressionError as error:
            self.error(f"FLL term '{name}': {error.message}", line.at(start + error.column, 1))
        shape = "formula" if var.kind == "output" and var.name in self.weighted else "function"
        return ITerm(name, shape, (), name_at, formula=formula.text)

    def tsukamoto(self, var: IVar) -> None:
        """fuzzylite's weighted defuzzifiers over area terms are Tsukamoto's (each
        term's inverse at its level): fuzzyc's `defuzzify = tsukamoto`."""
        name, where, kind = self.weighted[var.name]
        area = [t for t in var.terms if t.shape not in terms.POINT_SHAPES]
        if kind == "TakagiSugeno" and area and len(area) == len(var.terms):
            # fuzzylite 6's WeightedAverage/WeightedSum::defuzzify, type TakagiSugeno: z = term->membership(w)
            self.error(f"FLL {name} TakagiSugeno over the area terms of '{var.name}' ({', '.join(t.name for t in area)}):"
                       " fuzzylite evaluates each term's membership at its rule's degree ('inverse Tsukamoto'), "
                       "which fuzzyc does not support", where,
                       "Constant, Linear or Function terms are Takagi-Sugeno's; WeightedAverage Tsukamoto (or "
                       "Automatic) over terms that only rise or only fall is Tsukamoto's inference")
        if kind == "TakagiSugeno" or not area:
            return  # points (or the checker's error about mixing them with areas)
        for line in self.raw_terms[var.name]:
            (term, _), (cls, cls_at) = line.words()[:2]
            if cls not in TSUKAMOTO_CLASSES | {"Constant", "Linear", "Function"}:
                self.error(f"FLL term '{term}' of '{var.name}' is a {cls}, which fuzzylite does not invert: its "
                           f"{name} evaluates the membership at the degree instead (not supported by fuzzyc); "
                           f"Tsukamoto's inference takes {', '.join(sorted(TSUKAMOTO_CLASSES))}", cls_at)
        if name == "WeightedSum":
            self.error("FLL WeightedSum over area terms (Tsukamoto) is not supported by fuzzyc yet", where)
        curved = [t.name for t in area if t.shape in ("sigmoid", "concave")]
        if curved:
            self.src.warn(f"FLL output '{var.name}': where the degree of {', '.join(curved)} is 0 its inverse is "
                          "infinite and fuzzylite's result NaN; fuzzyc leaves a term of degree 0 out", where)
        var.settings["defuzzify"] = ("tsukamoto", where)

    def finish(self) -> str:
        if self.where is None:
            if not self.vars:
                self.error("FLL: no 'Engine:' line and no variables (is this an FLL file?)", Where(1, 1))
            # fuzzylite 6's FllImporter::fromString needs no Engine line (the engine stays unnamed)
            self.where = Where(1, 1)
            self.src.warn(f"FLL: no 'Engine:' line (fuzzylite reads the file so, the engine unnamed); the rule "
                          f"base is named after the file, '{_stem(self.src.path)}'", self.where)
        for var in self.vars.values():
            if var.lo is None:
                self.error(f"FLL variable '{var.name}' has no range", var.where)
            for line in self.raw_terms[var.name]:
                term = clip(self.term(var, line), var.lo, var.hi, self.src, f"FLL term '{line.words()[0][0]}'")
                earlier = next((k for k, t in enumerate(var.terms) if t.name == term.name), None)
                if earlier is not None:  # pyfuzzylite's rules bind a name to its last definition
                    self.src.warn(f"FLL term '{term.name}' of '{var.name}' is defined again (before on line "
                                  f"{var.terms[earlier].where.line}); fuzzylite's rules use the last definition "
                                  "of a name, so only that one is kept", term.where)
                    var.terms[earlier] = term
                    continue
                var.terms.append(term)
            if var.kind == "output":
                widen_to_points(self.src, var, [v for v in self.vars.values() if v.kind == "input"],
                                self.locked.get(var.name, False))  # fuzzylite does not bound an unlocked output
                if var.name in self.weighted:
                    self.tsukamoto(var)
                none = var.settings.pop("_aggregation_none", None)
                if "aggregation" not in var.settings:
                    if var.name in self.weighted:  # fuzzylite sums a term's activations (UnboundedSum)
                        var.settings["aggregation"] = ("sum", none[1] if none else var.where)
                    elif none is not None:
                        self.error(f"FLL output '{var.name}' has aggregation none with an integral defuzzifier",
                                   none[1])
        rules: list[IRule] = []
        for line in self.rule_lines:
            tokens = tokenize(line.value, self.src, line.number, line.value_col, loose=True)
            rules.append(RuleParser(tokens, self.src, self.vars, f"FLL rule on line {line.number}").parse())
        inference = merge_settings(self.src, [v for v in self.vars.values() if v.kind == "output"], self.block)
        name = self.name or _stem(self.src.path)
        return build(self.src, name, self.description, list(self.vars.values()), rules, inference, self.where)


def _stem(path: str) -> str:
    base = re.split(r"[\\/]", path)[-1]
    return base.rsplit(".", 1)[0] or "imported"


def import_fll_with_warnings(text: str, path: str = "<input>") -> tuple[str, list[Diagnostic]]:
    """FLL text -> (.fuzzy text, warnings); CompileError if it cannot be represented."""
    importer = _Importer(text, path)
    return importer.run(), importer.src.warnings


def import_fll(text: str, path: str = "<input>") -> str:
    """FLL text -> checked .fuzzy source text (CompileError, at the FLL construct's
    line and column, for anything malformed or not representable)."""
    return import_fll_with_warnings(text, path)[0]


# ---------------------------------------------------------------- export

_AND_OUT = {v: k for k, v in CONJUNCTION.items()}
_OR_OUT = {v: k for k, v in DISJUNCTION.items() if v != "sum"}
_AGG_OUT = {v: k for k, v in AGGREGATION.items()}
_DEFUZZ_OUT = {"centroid": "Centroid", "bisector": "Bisector", "mean_of_maxima": "MeanOfMaximum",
               "smallest_of_maxima": "SmallestOfMaximum", "largest_of_maxima": "LargestOfMaximum"}

# the default resolution of exported integral defuzzifiers (fuzzylite's own default is 100)
RESOLUTION = 10_000


_CLASS_OUT = {"triangle": "Triangle", "trapezoid": "Trapezoid", "rectangle": "Rectangle", "ramp": "Ramp",
              **{s: c for c, s in CURVES.items()}}


def term_text(rb, var: model.Variable, t: model.Term) -> str:
    """A term as fuzzylite writes it: its class and parameters (FLL, and fuzzylite's FCL)."""
    if var.kind == "output" and rb.inference_for(var).defuzzify == "tsukamoto":
        return _tsukamoto_term(rb, var, t)
    if t.shape == "singleton":
        return f"Constant {fmt.number(t.params[0])}"
    if t.shape == "discrete":
        return "Discrete " + " ".join(fmt.number(p) for p in t.params)
    if t.shape == "binary":
        return f"Binary {fmt.number(t.params[0])} {'inf' if t.params[1] > 0 else '-inf'}"
    if t.shape in terms.FORMULA_SHAPES:
        return f"Function {t.formula}"
    if t.shape == "linear":
        c = dict(t.coefficients)
        return "Linear " + " ".join(fmt.number(x) for x in [c.get(v.name, 0.0) for v in rb.inputs] + [t.params[0]])
    if t.shape in _CLASS_OUT:
        return _CLASS_OUT[t.shape] + " " + " ".join(fmt.number(p) for p in t.params)
    export_error(rb, t.line, f"term '{t.name}' of '{var.name}' is a {t.shape}, which FLL export does not write yet")


def _tsukamoto_term(rb, var: model.Variable, t: model.Term) -> str:
    """A term fuzzylite inverts: its own class, or a shoulder as the Ramp along its
    slope (the same inside the universe)."""
    if t.shape in ("triangle", "trapezoid") and len(terms.polyline(t.shape, t.params)[0]) <= 4:
        start, end = terms.inverse(t.shape, t.params, np.array([0.0, 1.0]))
        return f"Ramp {fmt.number(float(start))} {fmt.number(float(end))}"
    if t.shape not in ("ramp", "sigmoid", "s_shape", "z_shape", "concave", "arc"):
        export_error(rb, t.line, f"term '{t.name}' of tsukamoto output '{var.name}' is a {t.shape}, which "
                                 "fuzzylite does not invert (it inverts ramps, sigmoids, S and Z shapes, "
                                 "concaves and arcs)")
    return _CLASS_OUT[t.shape] + " " + " ".join(fmt.number(p) for p in t.params)


def export_fll(program_or_rulebase, rulebase: str | None = None, resolution: int = RESOLUTION) -> str:
    """A rule base (or the named / only rule base of a program) as FLL text.
    `resolution`: the points fuzzylite's Centroid / Bisector / MeanOfMaximum sample."""
    rb = resolve_rulebase(program_or_rulebase, rulebase)
    inf = rb.inference
    for key, value, table in (("and", inf.and_, _AND_OUT), ("or", inf.or_, _OR_OUT),
                              ("implication", inf.implication, _AND_OUT), ("aggregation", inf.aggregation, _AGG_OUT)):
        if value not in table:
            export_error(rb, rb.line, f"{key} = {value} has no FLL equivalent")
    out = [f"# exported by fuzzyc from {rb.source_path or 'a model'}", f"Engine: {rb.name}"]
    if rb.description:
        out.append(f"  description: {_one_line(rb.description)}")
    for v in rb.inputs:
        out += [f"InputVariable: {v.name}"]
        if v.description:
            out.append(f"  description: {_one_line(v.description)}")
        out += ["  enabled: true", f"  range: {fmt.number(v.lo)} {fmt.number(v.hi)}", "  lock-range: true"]
        out += [f"  term: {t.name} {term_text(rb, v, t)}" for t in v.terms]
    for v in rb.outputs:
        own = rb.inference_for(v)  # an output may choose its defuzzify and aggregation
        singletons = all(t.is_point for t in v.terms)
        if singletons:
            if own.defuzzify in ("centroid", "weighted_average"):
                defuzzifier = "WeightedAverage TakagiSugeno"
            elif own.defuzzify == "weighted_sum":
                defuzzifier = "WeightedSum TakagiSugeno"
            else:
                export_error(rb, v.line, f"defuzzify = {own.defuzzify} of singleton output '{v.name}' has no FLL "
                                         "equivalent")
        elif own.defuzzify == "tsukamoto":
            defuzzifier = "WeightedAverage Tsukamoto"
        else:
            if own.defuzzify not in _DEFUZZ_OUT:
                export_error(rb, rb.line, f"defuzzify = {own.defuzzify} has no FLL equivalent for area terms")
            if inf.sampling != "fuzzylite":
                export_error(rb, rb.line, f"sampling = {inf.sampling} (its grid and rules) has no FLL equivalent: "
                                          "fuzzylite samples N midpoints; write sampling = fuzzylite to export that")
            points = inf.resolution if inf.resolution is not None else resolution
            defuzzifier = f"{_DEFUZZ_OUT[own.defuzzify]} {int(points)}"
            if inf.resolution is None:
                defuzzifier += f"  # {EXACT_MARK}"
        out += [f"OutputVariable: {v.name}"]
        if v.description:
            out.append(f"  description: {_one_line(v.description)}")
        # fuzzyc holds tsukamoto and formula results in the universe: fuzzylite's lock-range
        clamped = own.defuzzify == "tsukamoto" or any(t.shape == "formula" for t in v.terms)
        out += ["  enabled: true", f"  range: {fmt.number(v.lo)} {fmt.number(v.hi)}",
                f"  lock-range: {'true' if clamped else 'false'}",
                f"  aggregation: {_AGG_OUT[own.aggregation]}", f"  defuzzifier: {defuzzifier}",
                f"  default: {fmt.number(v.fallback)}", "  lock-previous: false"]
        out += [f"  term: {t.name} {term_text(rb, v, t)}" for t in v.terms]
    out += ["RuleBlock: rules", "  enabled: true", f"  conjunction: {_AND_OUT[inf.and_]}",
            f"  disjunction: {_OR_OUT[inf.or_]}", f"  implication: {_AND_OUT[inf.implication]}",
            "  activation: General"]
    for r, conclusions in exported_rules(rb):
        antecedent = r.antecedent
        if has_not(antecedent):  # FLL has 'not' only as a hedge on a term
            if norms.DUALS.get(inf.and_) != inf.or_:
                export_error(rb, r.line, f"'not' over an expression needs and/or to be a dual pair (min/max, "
                                         f"product/probabilistic_sum, ...: norms.DUALS) to be rewritten for FLL, "
                                         f"not {inf.and_}/{inf.or_}")
            antecedent = push_not(antecedent)
        then = " and ".join(conclusion_words(c, "is") for c in conclusions)
        weight = f" with {fmt.number(r.weight)}" if r.weight != 1.0 else ""
        out.append(f"  rule: if {expr_words(antecedent, 'is', 'not', 'and', 'or')} then {then}{weight}")
    return "\n".join(out) + "\n"


def _one_line(text: str) -> str:
    return " ".join(text.split())
