"""What the FCL and FLL importers share: positions, errors, names, and the
step from an imported rule base to checked, hand-written-looking .fuzzy text.

An importer parses its format into the plain records below (`IVar`, `ITerm`,
`IRule`) with the position of every construct, then `build` renames what is not
a valid .fuzzy name, builds a `model.RuleBase`, prints it with `fuzzyc.format`
(rules as a table when they are all plain conjunctions) and checks the text with
`fuzzyc.loads`.  Whatever the checker rejects is reported at the construct's
line and column in the imported file, not in the generated text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

from .. import format as fmt
from .. import expression, model, terms
from ..diagnostics import ERROR, WARNING, CompileError, Diagnostic, Span


# ---------------------------------------------------------------- positions and errors


@dataclass(frozen=True)
class Where:
    line: int
    column: int
    length: int = 1


class Source:
    """The imported file: its path and text, and the diagnostics found so far."""

    def __init__(self, text: str, path: str, language: str):
        self.text = text
        self.path = path
        self.language = language  # "FCL" or "FLL", for messages
        self.warnings: list[Diagnostic] = []

    def span(self, where: Where | None) -> Span:
        if where is None:
            return Span(self.path, 0, 0)
        return Span(self.path, where.line, where.column, max(1, where.length))

    def error(self, message: str, where: Where | None, hint: str | None = None):
        """Raise a CompileError at `where` (never returns)."""
        raise CompileError([Diagnostic(ERROR, message, self.span(where), hint)], {self.path: self.text})

    def warn(self, message: str, where: Where | None, hint: str | None = None) -> None:
        self.warnings.append(Diagnostic(WARNING, message, self.span(where), hint))


# ---------------------------------------------------------------- imported records


@dataclass
class ITerm:
    name: str
    shape: str  # a fuzzyc shape: triangle, trapezoid, singleton, linear, ...
    params: tuple[float, ...]
    where: Where
    coefficients: tuple[tuple[str, float], ...] = ()  # linear: (imported input name, coefficient)
    formula: str | None = None  # function / formula: the canonical text (fuzzyc.expression)

    def extent(self, inputs: list[IVar]) -> tuple[float, float]:
        """The lowest and highest point of a singleton or linear term over the inputs' ranges."""
        ranges = {v.name: (v.lo, v.hi) for v in inputs}
        return model.Term(self.name, self.shape, self.params, 0.0, coefficients=self.coefficients).extent(ranges)


@dataclass
class IVar:
    name: str
    kind: str  # input | output
    where: Where
    lo: float | None = None
    hi: float | None = None
    terms: list[ITerm] = field(default_factory=list)
    default: float | None = None
    default_where: Where | None = None
    description: str | None = None
    # output settings as fuzzyc names, with where they were written
    settings: dict[str, tuple[str, Where]] = field(default_factory=dict)
    overrides: dict[str, str] = field(default_factory=dict)  # an output's own defuzzify / aggregation


@dataclass
class IRule:
    antecedent: model.Expr  # with the imported names
    then: list[tuple[str, str]]
    weight: float
    where: Where
    # where each name of the rule was written: (variable, term) -> Where, for error messages
    names: dict[tuple[str, str | None], Where] = field(default_factory=dict)
    then_hedges: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)  # as model.Rule's


# ---------------------------------------------------------------- names

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# rule-language words that cannot be a variable or term name in .fuzzy
# (case-insensitive, like the rule keywords themselves)
RESERVED = {"if", "then", "is", "not", "and", "or", "weight", "very", "somewhat", "extremely", "seldom", "any"}


def valid_name(name: str) -> str:
    """`name` as a .fuzzy name: invalid characters become '_', a leading digit gets
    a leading '_', a reserved word a trailing '_'."""
    fixed = re.sub(r"[^A-Za-z0-9_]", "_", name) or "_"
    if fixed[0].isdigit():
        fixed = "_" + fixed
    if fixed.lower() in RESERVED:
        fixed += "_"
    return fixed


class Renamer:
    """Unique valid names within one scope, remembering what was renamed."""

    def __init__(self, what: str, renamed: list[str], owner: str = ""):
        self.what = what
        self.owner = owner
        self.renamed = renamed
        self.map: dict[str, str] = {}
        self.used: set[str] = set()

    def __call__(self, name: str) -> str:
        if name in self.map:
            return self.map[name]
        new = valid_name(name)
        base, n = new, 2
        while new in self.used:
            new, n = f"{base}_{n}", n + 1
        self.map[name] = new
        self.used.add(new)
        if new != name:
            self.renamed.append(f"{self.what} '{name}'{self.owner} -> '{new}'")
        return new


# ---------------------------------------------------------------- shapes


def number(text: str, src: Source, where: Where, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        src.error(f"{src.language} {what}: '{text}' is not a number", where)
    return value


def finite(value: float, src: Source, where: Where, what: str) -> float:
    if value != value or value in (float("inf"), float("-inf")):
        src.error(f"{what} is {value:g}; fuzzyc needs finite numbers here", where)
    return value


def ramp(start: float, end: float, lo: float, hi: float, src: Source, where: Where, what: str):
    """A ramp as a shoulder trapezoid, where it reaches the universe bound it rises to."""
    if start == end:
        src.error(f"{what} is a ramp of zero width ({start:g} .. {end:g})", where)
    if not (lo <= min(start, end) and max(start, end) <= hi):
        src.error(f"{what} is a ramp from {start:g} to {end:g} that leaves the range {lo:g} .. {hi:g}; "
                  "fuzzyc can represent a ramp only as a shoulder inside the range", where)
    if start < end:
        return "trapezoid", (start, end, hi, hi)
    return "trapezoid", (lo, lo, end, start)


def points_shape(points: list[tuple[float, float]], lo: float, hi: float, src: Source, where: Where, what: str):
    """A point list (x, degree), constant beyond its ends as IEC 61131-7 says, as a
    triangle or trapezoid where it is one (a ramp is a shoulder trapezoid), else as
    a discrete term."""
    xs = [x for x, _ in points]
    if any(b < a for a, b in zip(xs, xs[1:])):
        src.error(f"{what}: the points of a point list must not decrease in x", where)
    if any(not 0.0 <= m <= 1.0 for _, m in points):
        src.error(f"{what}: membership degrees of a point list lie in 0 .. 1", where)
    pts = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
    # inner points of a straight run add nothing (a sampled triangle is a triangle)
    kept = pts[:1]
    for i in range(1, len(pts) - 1):
        (x0, y0), (x1, y1), (x2, y2) = kept[-1], pts[i], pts[i + 1]
        scale = max(abs(x2 - x0), 1e-300)
        if abs((y1 - y0) * (x2 - x1) - (y2 - y1) * (x1 - x0)) > 1e-9 * scale or (x1 - x0) * (x2 - x1) < 0:
            kept.append(pts[i])
    pts = kept + pts[-1:] if len(pts) > 1 else pts
    # beyond the ends the degree is constant: of a constant run at an end only its inner point matters
    while len(pts) >= 2 and pts[0][1] == pts[1][1]:
        pts = pts[1:]
    while len(pts) >= 2 and pts[-1][1] == pts[-2][1]:
        pts = pts[:-1]
    degrees = [m for _, m in pts]
    if any(m not in (0.0, 1.0) for m in degrees):  # any other polyline
        return "discrete", tuple(v for point in pts for v in point)
    pattern = "".join(str(int(m)) for m in degrees)
    x = [p for p, _ in pts]
    shapes = {
        "010": lambda: ("triangle", (x[0], x[1], x[2])),
        "0110": lambda: ("trapezoid", (x[0], x[1], x[2], x[3])),
        "10": lambda: ("trapezoid", (lo, lo, x[0], x[1])),
        "01": lambda: ("trapezoid", (x[0], x[1], hi, hi)),
        "1": lambda: ("trapezoid", (lo, lo, hi, hi)),
    }
    if pattern not in shapes:  # two humps, a notch: any other polyline
        return "discrete", tuple(v for point in pts for v in point)
    return shapes[pattern]()


def clip(term: ITerm, lo: float, hi: float, src: Source, what: str) -> ITerm:
    """A triangle or trapezoid that reaches beyond the universe, cut at its bounds: to a
    trapezoid where the term is 0 or 1 at each bound it crosses, else (an edge crossing a
    bound at a degree strictly between 0 and 1: MATLAB and jFuzzyLogic allow any corners,
    ANFIS writes such terms) to the point list of its corners inside the range and its
    degrees at the bounds.  Either is the same function inside the range, which is all
    that counts: fuzzyc clamps inputs, and output sets are integrated over the universe."""
    if term.shape not in ("triangle", "trapezoid"):
        return term
    p = term.params
    a, b, c, d = p if term.shape == "trapezoid" else (p[0], p[1], p[1], p[2])
    if lo <= a and d <= hi:
        return term
    if d <= lo or a >= hi:
        src.error(f"{what} lies outside the range {lo:g} .. {hi:g}", term.where)

    def degree(x: float) -> float:
        if b <= x <= c:
            return 1.0
        if x <= a or x >= d:
            return 0.0
        return (x - a) / (b - a) if x < b else (d - x) / (d - c)

    if 0.0 < degree(lo) < 1.0 or 0.0 < degree(hi) < 1.0:
        # the corners inside the range (a vertical edge, a == b or c == d, keeps both of its points)
        inner = [(x, m) for x, m in dict.fromkeys([(a, 0.0), (b, 1.0), (c, 1.0), (d, 0.0)]) if lo < x < hi]
        points = [(lo, degree(lo)), *inner, (hi, degree(hi))]  # (a triangle's apex once)
        src.warn(f"{what} crosses a bound of the range {lo:g} .. {hi:g} at a degree between 0 and 1; imported "
                 "as the point list of its corners inside the range (the same function there)", term.where)
        return ITerm(term.name, "discrete", tuple(v for point in points for v in point), term.where)
    if a < lo:
        a = b = lo
        c = max(c, lo)
    if d > hi:
        c = d = hi
        b = min(b, hi)
    src.warn(f"{what} reaches beyond the range {lo:g} .. {hi:g}; cut to trapezoid({a:g}, {b:g}, {c:g}, {d:g}), "
             "the same inside the range", term.where)
    return ITerm(term.name, "trapezoid", (a, b, c, d), term.where)


# ---------------------------------------------------------------- building the .fuzzy text


def _chain_order(src: Source, rules: list[IRule]) -> None:
    """fuzzylite fires rules in order, so a condition on an output reads the
    degrees the rules before it gave; fuzzyc reads those of all the output's
    rules.  The two agree when every rule reading an output comes after the
    rules that conclude it, as in fuzzylite's chained examples."""
    last: dict[tuple[str, str], IRule] = {}
    for r in rules:
        for o, t in r.then:
            last[(o, t)] = r
    for i, r in enumerate(rules):
        for atom in model.expr_atoms(r.antecedent):
            later = last.get((atom.variable, atom.term)) if atom.output else None
            if later is r:
                src.error(f"{src.language} rule reads '{atom.variable} is {atom.term}', which it concludes itself",
                          r.where)
            if later is not None and rules.index(later) > i:
                src.error(f"{src.language} rule reads '{atom.variable} is {atom.term}' before the rule on line "
                          f"{later.where.line} concludes it: fuzzylite fires rules in order and reads the degree "
                          "given so far, fuzzyc that of all the rules; move this rule after the ones it reads",
                          r.where)


def build(src: Source, name: str, description: str | None, variables: list[IVar], rules: list[IRule],
          inference: dict[str, str], where: Where | None) -> str:
    """The imported rule base as checked .fuzzy text (CompileError at the imported
    construct if the checker rejects it)."""
    _chain_order(src, rules)
    renamed: list[str] = []
    rb_name = Renamer("rule base", renamed)(name)
    var_names = Renamer("variable", renamed)
    term_renamers: dict[str, Renamer] = {}
    by_name = {v.name: v for v in variables}
    for v in variables:
        var_names(v.name)
        term_renamers[v.name] = Renamer("term", renamed, f" of '{v.name}'")
        for t in v.terms:
            term_renamers[v.name](t.name)

    def term_name(var: str, term: str) -> str:
        return term_renamers[var](term) if var in term_renamers else term

    def var_name(var: str) -> str:
        return var_names.map.get(var, var)

    built_vars = []
    origin: dict[tuple, Where] = {}
    for v in variables:
        lo, hi = v.lo, v.hi
        made = []
        for t in v.terms:
            if t.shape == "trapezoid" and t.params[1] == t.params[2]:  # the same set, named as people write it
                t = ITerm(t.name, "triangle", (t.params[0], t.params[1], t.params[3]), t.where)
            ok = t.shape in terms.SHAPES and t.shape not in terms.FORMULA_SHAPES \
                and not terms.problems(t.shape, tuple(t.params), lo, hi)
            made.append(model.Term(term_name(v.name, t.name), t.shape, tuple(float(p) for p in t.params),
                                   terms.peak(t.shape, t.params, lo, hi) if ok else 0.0,
                                   coefficients=tuple((var_name(n), float(c)) for n, c in t.coefficients),
                                   formula=t.formula and expression.parse(t.formula).renamed(var_names.map).text))
            origin[("term", var_name(v.name), made[-1].name)] = t.where
        built_vars.append(model.Variable(var_name(v.name), v.kind, float(lo), float(hi), tuple(made),
                                         default=v.default, description=_text(v.description),
                                         overrides=tuple(v.overrides.items())))
        origin[("var", var_name(v.name))] = v.where
        origin[("default", var_name(v.name))] = v.default_where or v.where
    built_rules = []
    for i, r in enumerate(rules):
        antecedent = model.map_atoms(r.antecedent, lambda atom: replace(
            atom, variable=var_name(atom.variable),
            term=None if atom.term is None else term_name(atom.variable, atom.term)))
        then = tuple((var_name(o), term_name(o, t)) for o, t in r.then)
        then_hedges = tuple((var_name(o), h) for o, h in r.then_hedges)
        built_rules.append(model.Rule(antecedent, then, r.weight, then_hedges=then_hedges))
        origin[("rule", i)] = r.where
    inputs = tuple(v for v in built_vars if v.kind == "input")
    outputs = tuple(v for v in built_vars if v.kind == "output")
    keys = {"and": "and_", "or": "or_"}
    settings = {keys.get(k, k): v for k, v in inference.items()}
    if "resolution" in settings:
        if all(t.is_point for v in outputs for t in v.terms):
            del settings["resolution"]  # weighted defuzzifiers do not sample
            settings.pop("sampling", None)
        else:
            settings["resolution"] = int(settings["resolution"])
    rb = model.RuleBase(rb_name, inputs, outputs, tuple(built_rules), model.Inference(**settings),
                        _text(description))
    header = [f"# Imported from {src.path} ({src.language}) by fuzzyc."]
    if renamed:
        header.append("# Renamed to valid .fuzzy names: " + "; ".join(renamed) + ".")
    for w in src.warnings:
        header.append(f"# warning: {w.span}: {w.message}")
    text = "\n".join(header) + "\n\n" + fmt.rulebase(rb)
    _check(src, text, origin, by_name)
    return text


def _text(description: str | None) -> str | None:
    """A description as a .fuzzy string can hold it (one line, no double quotes)."""
    if not description:
        return None
    return " ".join(description.replace('"', "'").split()) or None


def _line_origins(text: str, origin: dict[tuple, Where]) -> dict[int, Where]:
    """Generated line number -> where its construct was written in the imported file,
    by reading the canonical text the way fuzzyc.format writes it."""
    lines = text.split("\n")
    found: dict[int, Where] = {}
    var = None
    in_table = header_seen = False
    rule = 0
    for number_, line in enumerate(lines, 1):
        s = line.strip()
        m = re.match(r"(input|output)\s+(\S+)", s)
        if m and s.endswith("{") and not in_table:
            var = m.group(2)
            if ("var", var) in origin:
                found[number_] = origin[("var", var)]
            continue
        if var is not None and not in_table and re.match(r"(default|step)\s", s):
            found[number_] = origin.get(("default", var)) if s.startswith("default") else origin.get(("var", var))
            continue
        m = re.match(r"term\s+(\S+)", s)
        if m and var is not None and not in_table:
            if ("term", var, m.group(1)) in origin:
                found[number_] = origin[("term", var, m.group(1))]
            continue
        if s.startswith("table {") or s == "table {":
            in_table, header_seen = True, False
            continue
        if in_table:
            if s == "}":
                in_table = False
            elif not header_seen:
                header_seen = True
            elif not s.startswith('"'):
                if ("rule", rule) in origin:
                    found[number_] = origin[("rule", rule)]
                rule += 1
            continue
        if re.match(r'(".*"\s+)?if\s', s, re.IGNORECASE):
            if ("rule", rule) in origin:
                found[number_] = origin[("rule", rule)]
            rule += 1
    return found


def _check(src: Source, text: str, origin: dict[tuple, Where], by_name) -> None:
    from .. import loads_with_warnings

    generated = f"{src.path}.fuzzy"
    try:
        _, warnings = loads_with_warnings(text, generated)
    except CompileError as error:
        lines = _line_origins(text, origin)
        diagnostics = []
        for d in error.diagnostics:
            where = lines.get(d.span.line) if d.span is not None and d.span.path == generated else None
            message = f"{d.message} (in the imported model)"
            diagnostics.append(Diagnostic(d.severity, message, src.span(where) if where else Span(src.path, 0, 0),
                                          d.hint))
        raise CompileError(diagnostics, {src.path: src.text}) from None
    lines = _line_origins(text, origin)
    for d in warnings:
        where = lines.get(d.span.line) if d.span is not None else None
        src.warnings.append(Diagnostic(WARNING, d.message, src.span(where) if where else Span(src.path, 0, 0),
                                       d.hint))


def widen_to_points(src: Source, var: IVar, inputs: list[IVar], locked: bool) -> None:
    """fuzzylite does not bound an output without lock-range: its Constant and
    Linear terms may lie beyond the range, and so may the weighted average.  fuzzyc
    keeps every point term in its output's universe, so that universe grows to
    hold them (a warning says so): the results are the same.  (FLL, the FCL fuzzylite
    writes, and .fis, whose evalfis does not bound a sugeno output either.)"""
    points = [t for t in var.terms if t.shape in terms.POINT_SHAPES and t.shape != "formula"]
    if not points:
        return
    extents = [t.extent(inputs) for t in points]
    low, high = min(e[0] for e in extents), max(e[1] for e in extents)
    if var.lo <= low and high <= var.hi and var.lo < var.hi:
        return
    if locked:
        src.error(f"{src.language} output '{var.name}' locks its range {var.lo:g} .. {var.hi:g}, but its terms reach "
                  f"{low:g} .. {high:g}: fuzzylite clamps only the result, fuzzyc keeps every term inside "
                  "the universe", var.where)
    lo, hi = min(var.lo, low), max(var.hi, high)
    src.warn(f"{src.language} output '{var.name}': range {var.lo:g} .. {var.hi:g} widened to {lo:g} .. {hi:g}, "
             "where its terms reach (fuzzylite does not lock it, so the results are the same)", var.where)
    var.lo, var.hi = lo, hi


def merge_settings(src: Source, outputs: list[IVar], block: dict[str, tuple[str, Where]]) -> dict[str, str]:
    """One inference for the rule base from the rule block's settings and each
    output's own (aggregation, defuzzify): the first output's choice becomes the
    rule base's, and an output that chooses otherwise keeps its own (`overrides`);
    the other settings must agree."""
    chosen: dict[str, tuple[str, Where | None]] = dict(block)
    for var in outputs:
        for key, (value, where) in var.settings.items():
            if key in model.OUTPUT_SETTINGS and key in chosen and chosen[key][0] != value:
                var.overrides[key] = value
                continue
            if key in chosen and chosen[key][0] != value:
                first = chosen[key][1]
                src.error(f"output '{var.name}' uses {key} = {value}, but {chosen[key][0]} is used "
                          f"{'on line ' + str(first.line) if first else 'elsewhere'}; fuzzyc has one "
                          f"{key} per rule base", where)
            chosen.setdefault(key, (value, where))
    return {k: v for k, (v, _) in chosen.items()}


def require_choice(src: Source, key: str, value: str, where: Where, written: str) -> str:
    """`value` if the core supports it for `key`, else an error naming what was written."""
    if value not in model.INFERENCE_CHOICES.get(key, ()):
        src.error(f"{src.language} {written} is not supported by fuzzyc yet (its {key} choices are "
                  f"{', '.join(model.INFERENCE_CHOICES.get(key, ()))})", where)
    return value


def check_term_shape(src: Source, shape: str, where: Where, what: str) -> None:
    if shape not in terms.SHAPES:
        src.error(f"{what} uses {shape}, which fuzzyc does not support yet", where)
