"""MATLAB Fuzzy Logic Toolbox `.fis` files: import to .fuzzy text, and export.

A `.fis` file is sections of `key=value` lines: `[System]` (Type mamdani or
sugeno, AndMethod, OrMethod, ImpMethod, AggMethod, DefuzzMethod), `[InputN]` and
`[OutputN]` (Name, Range=[lo hi], `MFk='name':'type',[params]`), and `[Rules]`,
one rule a line in MATLAB's index encoding `1 -2 0, 3 (0.5) : 1`: a term index
per input (negative: NOT, 0: don't care), a comma, one per output (0: the rule
leaves it unset), the weight in parentheses, and the connection (1 and, 2 or).

Membership functions with MATLAB's parameter orders (its documentation and
fuzzylite's FisImporter agree): trimf [a b c], trapmf [a b c d], gaussmf
[sigma c], gauss2mf [s1 c1 s2 c2] (fuzzylite's GaussianProduct), gbellmf [a b
c], sigmf [a c], dsigmf [a1 c1 a2 c2] (|s1 - s2|: fuzzylite's
SigmoidDifference), psigmf [a1 c1 a2 c2] (s1 s2), pimf [a b c d], smf [a b],
zmf [a b], linsmf / linzmf [a b] (shoulder trapezoids); sugeno outputs constant [c] and
linear [p1 .. pn c].

Real files (bench/fis_corpus.py) also read: keys in any order and with spaces around
'=', a Version line, type and method names in any case, Windows line ends; hand-edited
lines ending in ';' or a '%' comment (warned); MATLAB 5's MF parameter rows padded with
zeros (dropped, warned); Octave's fuzzy-logic-toolkit's operators (algebraic_product
and _sum, bounded_, drastic_, einstein_ and hamacher_ product / sum) and its power hedges
in a rule's input indices (1.2 very, 1.05 somewhat, 1.4 very very; other powers are
refused); a trimf or trapmf crossing a range bound at a degree between 0 and 1 (as
ANFIS writes them) as the point list of its corners inside the range.

MATLAB's evalfis samples a mamdani output set at 101 points from lo to hi,
ends included, and applies defuzz's rules to them; the import says so as
`resolution = 101` and `sampling = matlab` (the reference engine then computes
MATLAB's numbers), and where no rule fires the output is the middle of its
range, as in evalfis.  The export writes neither (a .fis has no field for them).
"""

from __future__ import annotations

import re

from .. import format as fmt
from .. import model, terms
from ..diagnostics import Diagnostic
from ._common import IRule, ITerm, IVar, Source, Where, build, clip, finite, require_choice, widen_to_points
from ._export import export_error, resolve_rulebase

AND = {"min": "min", "prod": "product"}
OR = {"max": "max", "probor": "probabilistic_sum"}
IMP = {"min": "min", "prod": "product"}
AGG = {"max": "max", "sum": "sum", "probor": "probabilistic_sum"}
# Octave fuzzy-logic-toolkit's further operator names (its eval_firing_strength.m and the
# norm files einstein_product.m, hamacher_sum.m, ...: the same formulas as fuzzyc's norms);
# read on import only, the export writes MATLAB's names
OCTAVE_T_NORMS = {"algebraic_product": "product", "bounded_difference": "bounded_difference",
                  "drastic_product": "drastic_product", "einstein_product": "einstein_product",
                  "hamacher_product": "hamacher_product"}
OCTAVE_S_NORMS = {"algebraic_sum": "probabilistic_sum", "bounded_sum": "bounded_sum", "drastic_sum": "drastic_sum",
                  "einstein_sum": "einstein_sum", "hamacher_sum": "hamacher_sum"}
DEFUZZ = {"centroid": "centroid", "bisector": "bisector", "mom": "mean_of_maxima", "som": "smallest_of_maxima",
          "lom": "largest_of_maxima", "wtaver": "weighted_average", "wtsum": "weighted_sum"}
# MATLAB type -> (fuzzyc shape, fuzzyc parameters as indices into MATLAB's)
SHAPES = {"trimf": ("triangle", (0, 1, 2)), "trapmf": ("trapezoid", (0, 1, 2, 3)),
          "gaussmf": ("gaussian", (1, 0)), "gauss2mf": ("gaussian_product", (1, 0, 3, 2)),
          "gbellmf": ("bell", (2, 0, 1)), "sigmf": ("sigmoid", (1, 0)),
          "dsigmf": ("sigmoid_difference", (1, 0, 2, 3)), "psigmf": ("sigmoid_product", (1, 0, 2, 3)),
          "pimf": ("pi_shape", (0, 1, 2, 3)), "smf": ("s_shape", (0, 1)), "zmf": ("z_shape", (0, 1)),
          "constant": ("singleton", (0,))}

# Octave's hedges in a rule's input index: the fractional part, rounded to 2 digits, times 10, is
# the power of the degree, taken before a negation (fuzzy-logic-toolkit's get_mf_index_and_hedge.m
# and evalmf_private.m): 1.2 very (** 2), 1.05 somewhat (** 0.5), 1.4 very very (** 4), as fuzzyc's
# hedges; ** 3 (Octave's extremely) and custom powers have no fuzzyc hedge
OCTAVE_HEDGES = {2.0: ("very",), 0.5: ("somewhat",), 4.0: ("very", "very")}

# every MF type of MATLAB's and Octave's toolboxes (a type not among them is a custom MF)
MATLAB_TYPES = {*SHAPES, "linear", "linsmf", "linzmf"}

# evalfis's NumSamplePoints (numPts) default
MATLAB_POINTS = 101

_SECTION = re.compile(r"\[([A-Za-z]+)\s*(\d*)\]\s*$")
_MF = re.compile(r"'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]\s*$")
_RULE = re.compile(r"^([-\d.\s]+),([-\d.\s]+)\(([-\d.eE+\s]+)\)\s*:\s*(\d)\s*$")


def _where(line: int, text: str, part: str = "") -> Where:
    column = text.find(part) + 1 if part and part in text else 1
    return Where(line, column, max(1, len(part)))


def import_fis_with_warnings(text: str, path: str = "<input>") -> tuple[str, list[Diagnostic]]:
    """FIS text -> (.fuzzy text, warnings); CompileError at the line for anything
    malformed or not representable."""
    src = Source(text, path, "FIS")
    sections: list[tuple[str, int, dict[str, tuple[str, int]], list[tuple[str, int]]]] = []
    loose: Where | None = None  # the first line with a trailing ';' or '%' comment (hand-edited files)
    for number, raw in enumerate(text.removeprefix("\ufeff").split("\n"), 1):
        line = raw.strip()  # also a Windows line end's \r
        if not line or line.startswith(("%", "#", "//")):  # comments: MATLAB's %, fuzzylite's FisExporter's #
            continue
        bare = _without_trailing(line)
        if bare != line:
            loose = loose or _where(number, raw, line[len(bare):].strip())
            line = bare
            if not line:
                continue
        m = _SECTION.match(line)
        if m:
            sections.append((m.group(1), int(m.group(2) or 0), {}, []))
            continue
        if not sections:
            src.error("FIS: expected a [System] section first", _where(number, raw))
        name, _, values, lines = sections[-1]
        if name == "Rules":
            lines.append((line, number))
        elif "=" in line:
            key, value = line.split("=", 1)
            values[key.strip()] = (value.strip(), number)
        else:
            src.error(f"FIS: expected key=value in [{name}], found '{line}'", _where(number, raw))
    if loose is not None:
        src.warn("FIS: a line ends in ';' or a '%' comment, which MATLAB's own files do not (hand-edited); "
                 "read without them", loose)
    system = next((s for s in sections if s[0] == "System"), None)
    if system is None:
        src.error("FIS: no [System] section", Where(1, 1))
    settings = system[2]
    kind = _text(settings.get("Type", ("'mamdani'", 1))[0]).lower()
    if "TypeReductionMethod" in settings or kind.endswith("type2"):  # MATLAB R2019b's mamfistype2 / sugfistype2
        at = settings.get("TypeReductionMethod", settings.get("Type", ("", 1)))[1]
        src.error("FIS: a type-2 FIS (TypeReductionMethod; each MF with a lower MF's scale and lag), which "
                  "fuzzyc does not import (type-1 mamdani and sugeno only)", Where(at, 1))
    if kind not in ("mamdani", "sugeno"):
        src.error(f"FIS Type '{kind}' is not supported (mamdani or sugeno)", Where(settings["Type"][1], 1))
    variables: list[IVar] = []
    padded: list[Where] = []
    for section, index, values, _ in sections:
        if section in ("Input", "Output"):
            variables.append(_variable(src, section.lower(), index, values, padded))
    if padded:  # MATLAB 5's files: its FIS matrix padded each MF's parameter row with zeros
        src.warn(f"FIS: {len(padded)} MF parameter lists end in zeros beyond their type's parameters (the "
                 "padding of MATLAB's older files, whose trimf.m and the like read only their first "
                 "parameters); the zeros are left out", padded[0])
    inputs = [v for v in variables if v.kind == "input"]
    outputs = [v for v in variables if v.kind == "output"]
    for var in outputs:
        var.terms = [_linear(src, t, inputs) if t.shape == "linear" else t for t in var.terms]
    inference = {}
    for key, table, setting in (("AndMethod", {**AND, **OCTAVE_T_NORMS}, "and"),
                                ("OrMethod", {**OR, **OCTAVE_S_NORMS}, "or"),
                                ("ImpMethod", {**IMP, **OCTAVE_T_NORMS}, "implication"),
                                ("AggMethod", {**AGG, **OCTAVE_S_NORMS}, "aggregation"),
                                ("DefuzzMethod", DEFUZZ, "defuzzify")):
        if key not in settings:
            continue
        value, number = settings[key]
        name = _text(value).lower()
        if name not in table:
            src.error(f"FIS {key} '{name}' is not supported (the choices: {', '.join(table)})", Where(number, 1))
        inference[setting] = require_choice(src, setting, table[name], Where(number, 1), f"{key} {name}")
    if kind == "sugeno":  # each rule's point counts on its own (MATLAB's and fuzzylite's weighted average)
        inference.pop("implication", None)
        inference["aggregation"] = "sum"
    else:  # evalfis samples the output set at 101 points, ends included, and defuzzifies those
        if inference.get("defuzzify") in ("weighted_average", "weighted_sum") and any(
                t.shape not in terms.POINT_SHAPES for v in outputs for t in v.terms):
            value, number = settings["DefuzzMethod"]
            src.error(f"FIS DefuzzMethod {value} on a mamdani FIS whose output MFs are not points: MATLAB's "
                      "defuzz has no wtaver / wtsum (they are Sugeno's), which fuzzyc does not import",
                      _where(number, src.text.split("\n")[number - 1], value))
        inference["resolution"] = MATLAB_POINTS
        inference["sampling"] = "matlab"
    for var in outputs:  # where no rule fires (or the area is 0), evalfis gives the middle of the range
        var.default = (var.lo + var.hi) / 2
        widen_to_points(src, var, inputs, False)  # evalfis, like fuzzylite, lets a linear output leave its range
    rules_section = next((s for s in sections if s[0] == "Rules"), None)
    rules = [_rule(src, line, number, inputs, outputs) for line, number in (rules_section[3] if rules_section else [])]
    name = _text(settings.get("Name", ("'imported'", 1))[0]) or "imported"
    for var in variables:
        var.terms = [clip(t, var.lo, var.hi, src, f"FIS term '{t.name}'") for t in var.terms]
    return build(src, name, None, variables, [r for r in rules if r is not None], inference,
                 Where(system[2].get("Name", ("", 1))[1], 1)), src.warnings


def import_fis(text: str, path: str = "<input>") -> str:
    return import_fis_with_warnings(text, path)[0]


def _text(value: str) -> str:
    return value.strip().strip("'").strip()


def _without_trailing(line: str) -> str:
    """`line` without a '%' comment after its text (outside quotes) and a trailing ';'
    (MATLAB statement syntax that hand-edited files carry: `Name='tip';  % the output`)."""
    quoted = False
    for i, c in enumerate(line):
        if c == "'":
            quoted = not quoted
        elif c == "%" and not quoted:
            line = line[:i]
            break
    return line.rstrip().rstrip(";").rstrip()


def _numbers(src: Source, text: str, where: Where, what: str) -> list[float]:
    try:
        return [finite(float(v), src, where, what) for v in text.replace(",", " ").split()]
    except ValueError:
        src.error(f"{what}: expected numbers, found '{text}'", where)


def _variable(src: Source, kind: str, index: int, values, padded: list[Where]) -> IVar:
    name, number = values.get("Name", (f"'{kind}{index}'", 0))
    var = IVar(_text(name), kind, Where(number or 1, 1))
    if "Range" not in values:
        src.error(f"FIS [{kind.capitalize()}{index}] has no Range", var.where)
    rng, rline = values["Range"]
    bounds = _numbers(src, rng.strip("[]"), Where(rline, 1), f"FIS Range of '{var.name}'")
    if len(bounds) != 2:
        src.error(f"FIS Range of '{var.name}' must be [lo hi]", Where(rline, 1))
    var.lo, var.hi = bounds
    mfs = sorted((int(k[2:]), v) for k, v in values.items() if re.fullmatch(r"MF\d+", k))
    for _, (value, line) in mfs:
        m = _MF.match(value)
        if m is None:
            src.error(f"FIS: an MF line reads 'name':'type',[params], found '{value}'", Where(line, 1))
        tname, mtype, params = m.groups()
        mtype = mtype.lower()
        where = Where(line, 1)
        numbers = _numbers(src, params, where, f"FIS term '{tname}'")
        if any(t.name == tname for t in var.terms):  # rules name MFs by index: MATLAB allows the same name twice
            taken = {t.name for t in var.terms}
            renamed = next(f"{tname}_{k}" for k in range(2, len(taken) + 3) if f"{tname}_{k}" not in taken)
            src.warn(f"FIS term '{tname}' of '{var.name}' is named twice (rules name terms by index); this one "
                     f"is renamed '{renamed}'", where)
            tname = renamed
        if kind == "output" and mtype == "linear":
            var.terms.append(ITerm(tname, "linear", tuple(numbers), where))
            continue
        if mtype in ("linsmf", "linzmf") and len(numbers) == 2:
            # MATLAB R2022a's linear saturations (linsmf.html, linzmf.html): 0 below a, the line to 1 at
            # b (linzmf: 1 down to 0); shoulder trapezoids, cut at the range below
            a, b = numbers
            if not a < b:
                src.error(f"FIS term '{tname}': {mtype} [{a:g} {b:g}] is a crisp step (a = b) or has a > b, "
                          "which fuzzyc does not import", where)
            params = (a, b, max(b, var.hi), max(b, var.hi)) if mtype == "linsmf" else \
                (min(a, var.lo), min(a, var.lo), a, b)
            var.terms.append(ITerm(tname, "trapezoid", params, where))
            continue
        if mtype not in SHAPES:
            custom = "" if mtype in MATLAB_TYPES else " (not one of MATLAB's types: a custom MF, a function " \
                "on MATLAB's path that the file does not hold)"
            src.error(f"FIS term '{tname}' is a {mtype}, which fuzzyc does not import{custom}; the types: "
                      f"{', '.join(SHAPES)}, linsmf, linzmf, linear", where)
        shape, order = SHAPES[mtype]
        if len(numbers) > len(order) and not any(numbers[len(order):]):
            numbers = numbers[:len(order)]
            padded.append(where)
        if len(numbers) != len(order):
            src.error(f"FIS term '{tname}': {mtype} takes {len(order)} parameters, not {len(numbers)}", where)
        var.terms.append(ITerm(tname, shape, tuple(numbers[i] for i in order), where))
    return var


def _linear(src: Source, term: ITerm, inputs: list[IVar]) -> ITerm:
    """Sugeno's linear [p1 .. pn c]: a coefficient per input and the constant last."""
    params = term.params
    if len(params) != len(inputs) + 1:
        src.error(f"FIS term '{term.name}': linear takes {len(inputs) + 1} parameters (one per input and a "
                  f"constant), not {len(params)}", term.where)
    return ITerm(term.name, "linear", (params[-1],), term.where,
                 tuple((v.name, c) for v, c in zip(inputs, params) if c != 0.0))


def _rule(src: Source, line: str, number: int, inputs: list[IVar], outputs: list[IVar]) -> IRule | None:
    m = _RULE.match(line)
    where = Where(number, 1, len(line))
    if m is None:
        src.error(f"FIS rule '{line}' does not read 'inputs, outputs (weight) : connection'", where)
    ins = _numbers(src, m.group(1), where, "FIS rule")
    outs = _numbers(src, m.group(2), where, "FIS rule")
    weight = _numbers(src, m.group(3), where, "FIS rule weight")[0]
    if len(ins) != len(inputs) or len(outs) != len(outputs):
        src.error(f"FIS rule has {len(ins)} input and {len(outs)} output indices; the file has {len(inputs)} "
                  f"inputs and {len(outputs)} outputs", where)
    atoms = []
    for var, k in zip(inputs, ins):
        if k == 0:
            continue
        index, power = int(abs(k)), round(100 * (abs(k) - int(abs(k)))) / 10
        if not 1 <= index <= len(var.terms):
            src.error(f"FIS rule: '{var.name}' has no term {k:g}", where)
        if power and power not in OCTAVE_HEDGES:
            src.error(f"FIS rule: '{var.name}' {k:g} is Octave's hedge degree ** {power:g} on term {index}, which "
                      "fuzzyc does not import (it has no hedge for that power: it reads .05 somewhat, .2 very and "
                      ".4 very very; its extremely is fuzzylite's, not ** 3)", where)
        atoms.append(model.Is(var.name, var.terms[index - 1].name, negated=k < 0,
                              hedges=OCTAVE_HEDGES.get(power, ())))
    then = []
    for var, k in zip(outputs, outs):
        if k == 0:
            continue
        if k < 0:
            src.error(f"FIS rule: a negated conclusion ({var.name} {k:g}) is not supported", where)
        if k != int(k) and 1 <= int(k) <= len(var.terms):
            src.error(f"FIS rule: '{var.name}' {k:g} is Octave's hedge on a conclusion (term {int(k)}), which "
                      "fuzzyc does not import", where)
        if k > len(var.terms) or k != int(k):
            src.error(f"FIS rule: '{var.name}' has no term {k:g}", where)
        then.append((var.name, var.terms[int(k) - 1].name))
    if not atoms or not then:
        src.warn("FIS rule with no condition or no conclusion; left out", where)
        return None
    antecedent = atoms[0] if len(atoms) == 1 else (model.And if m.group(4) == "1" else model.Or)(tuple(atoms))
    return IRule(antecedent, then, weight, where)


# ---------------------------------------------------------------- export

_OUT = {shape: (mtype, order) for mtype, (shape, order) in SHAPES.items()}
_INVERSE = {"and": AND, "or": OR, "implication": IMP, "aggregation": AGG, "defuzzify": DEFUZZ}


def _method(rb, key: str, value: str) -> str:
    names = {v: k for k, v in _INVERSE[key].items()}
    if value not in names:
        export_error(rb, rb.line, f"{key} = {value} has no FIS equivalent")
    return names[value]


def _mf(rb, var, t, inputs) -> str:
    if t.shape == "linear":
        coefficients = dict(t.coefficients)
        params = [coefficients.get(v.name, 0.0) for v in inputs] + [t.params[0]]
        return f"'{t.name}':'linear',[{' '.join(fmt.number(p) for p in params)}]"
    if t.shape not in _OUT:
        export_error(rb, t.line, f"term '{t.name}' of '{var.name}' is a {t.shape}, which FIS has no type for")
    mtype, order = _OUT[t.shape]
    params = [0.0] * len(order)
    for mine, theirs in enumerate(order):
        params[theirs] = t.params[mine]
    return f"'{t.name}':'{mtype}',[{' '.join(fmt.number(p) for p in params)}]"


def _rule_line(rb, rule, inputs, outputs) -> str:
    expr = rule.antecedent
    atoms = [expr] if isinstance(expr, model.Is) else list(getattr(expr, "operands", ()))
    connection = "2" if isinstance(expr, model.Or) else "1"
    by_var = {}
    for a in atoms:
        if not isinstance(a, model.Is) or a.hedges or a.term is None or a.output or a.variable in by_var:
            export_error(rb, rule.line, "FIS rules are one and-ed (or or-ed) condition per input, without hedges")
        by_var[a.variable] = a
    if rule.then_hedges:
        export_error(rb, rule.line, "FIS rules have no hedges")
    ins = []
    for v in inputs:
        a = by_var.get(v.name)
        ins.append("0" if a is None else str((-1 if a.negated else 1) * (v.term_index(a.term) + 1)))
    outs = [str(v.term_index(rule.consequents[v.name]) + 1) if v.name in rule.consequents else "0" for v in outputs]
    return f"{' '.join(ins)}, {' '.join(outs)} ({fmt.number(rule.weight)}) : {connection}"


def export_fis(program_or_rulebase, rulebase: str | None = None) -> str:
    """A rule base as MATLAB .fis text (mamdani, or sugeno when its outputs are points)."""
    rb = resolve_rulebase(program_or_rulebase, rulebase)
    inf = rb.inference
    sugeno = all(t.is_point for v in rb.outputs for t in v.terms)
    if any(rb.inference_for(v) != inf for v in rb.outputs):
        export_error(rb, rb.line, "its outputs defuzzify or aggregate differently; FIS has one method each")
    out = ["[System]", f"Name='{rb.name}'", f"Type='{'sugeno' if sugeno else 'mamdani'}'", "Version=2.0",
           f"NumInputs={len(rb.inputs)}", f"NumOutputs={len(rb.outputs)}", f"NumRules={len(rb.rules)}",
           f"AndMethod='{_method(rb, 'and', inf.and_)}'", f"OrMethod='{_method(rb, 'or', inf.or_)}'",
           f"ImpMethod='{_method(rb, 'implication', inf.implication)}'",
           f"AggMethod='{'sum' if sugeno else _method(rb, 'aggregation', inf.aggregation)}'",
           f"DefuzzMethod='{_method(rb, 'defuzzify', inf.defuzzify)}'"]
    if sugeno and inf.aggregation != "sum" and any(
            sum(1 for r in rb.rules if r.consequents.get(v.name) == t.name) > 1 for v in rb.outputs for t in v.terms):
        export_error(rb, rb.line, "a Sugeno FIS weighs each rule's point on its own (aggregation = sum)")
    for kind, variables in (("Input", rb.inputs), ("Output", rb.outputs)):
        for i, v in enumerate(variables, 1):
            out += ["", f"[{kind}{i}]", f"Name='{v.name}'", f"Range=[{fmt.number(v.lo)} {fmt.number(v.hi)}]",
                    f"NumMFs={len(v.terms)}"]
            out += [f"MF{k}={_mf(rb, v, t, rb.inputs)}" for k, t in enumerate(v.terms, 1)]
    out += ["", "[Rules]"] + [_rule_line(rb, r, rb.inputs, rb.outputs) for r in rb.rules]
    return "\n".join(out) + "\n"
