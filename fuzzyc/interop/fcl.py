"""IEC 61131-7 Fuzzy Control Language (FCL): import to .fuzzy text, export from a model.

Import (`import_fcl`) reads every FUNCTION_BLOCK (one rule base each), in the
standard's dialect and jFuzzyLogic's (`jfuzzylogic`: C comments, its membership
keywords, operators and universes):

- VAR_INPUT / VAR_OUTPUT declarations (`name : REAL;`, an optional `RANGE(lo .. hi)`);
- FUZZIFY / DEFUZZIFY blocks with `RANGE := (lo .. hi);` and terms: point lists
  `(x, m) ...` that form a triangle, trapezoid or ramp (constant beyond their ends,
  as the standard says), a number (a singleton), and the named shapes
  `Triangle`/`trian`, `Trapezoid`/`trape`, `Rectangle`, `Ramp`, `Singleton`,
  `Constant` (fuzzylite) and jFuzzyLogic's `singletons` where it is one point
  (`jfuzzylogic.singletons`; of degree below 1 under ACT PROD, a weight:
  `_scaled`); singletons of one output at the same
  point become one term, as jFuzzyLogic's COGS accumulates them (`_shared_points`);
- DEFUZZIFY settings `METHOD : COG | COGS | COGF | COA | MM | LM | RM;`, `DEFAULT :=
  value | NC;` (NC, "no change", is not supported: a warning, and the fallback is
  used; `DEFAULT = value` without ';' is read as jFuzzyLogic's parser recovers it,
  with a warning), and `ACCU` there as fuzzylite writes it;
- RULEBLOCK settings `AND`, `OR`, `ACT`, `ACCU` (jFuzzyLogic and the standard put
  ACCU here) and `RULE n : IF ... THEN ... [WITH w];`, several RULEBLOCKs;
- comments `(* ... *)`, `/* ... */` and `// ...`, a byte-order mark.  Keywords are
  case-insensitive;
- what fuzzylite 6's FclExporter writes: rules ended by their line (no ';'),
  `DEFAULT := nan | NC`, class-named terms (`Cosine center width`, where jFuzzyLogic's
  COSINE is `net_max offset`; `Linear`, `Function`, `Binary start -inf`), a term
  defined again (the last kept), weighted outputs with no ACCU (summed), Constant and
  Linear terms beyond the range (the output widened, as the FLL import does).

What fuzzyc cannot hold and no rule uses is left out with a warning: a term whose
parameters name other variables (jFuzzyLogic's membership with variables), a
point input term, a variable without terms; a block left with nothing imports as
an empty rule base, which `compile` refuses.

Where the standard gives only AND or only OR, the other is its dual
(MIN/MAX, PROD/ASUM, and jFuzzyLogic's pairs).  Without a RANGE a variable's
universe is what jFuzzyLogic estimates from its terms.

Named curves: fuzzylite's class names with FLL's parameters (Gaussian,
GaussianProduct, Bell, Sigmoid, SigmoidDifference, SigmoidProduct, SShape,
ZShape, PiShape, Spike, Concave) and jFuzzyLogic's keywords (`jfuzzylogic`;
its COSINE takes the name fuzzylite's Cosine shares).

Export (`export_fcl`) writes the standard dialect: point lists for triangles and
trapezoids, numbers for singletons, ACCU in the RULEBLOCK; curves as
jFuzzyLogic's gauss/gbell/sigm/COSINE where it has them, else fuzzylite's class
names; `resolution = N` (and `sampling`, when not fuzzylite's) as the comment
`(* fuzzyc: resolution = N[, sampling = S] *)` in the
DEFUZZIFY block, which the import reads back (the standard has no such
setting).  `dialect="jfuzzylogic"` writes jFuzzyLogic's keyword forms instead,
`dialect="fuzzylite"` what fuzzylite 6's C++ FclImporter reads (`export_fcl`).
"""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np

from .. import expression
from .. import format as fmt
from .. import model
from ..diagnostics import Diagnostic
from ..terms import POINT_SHAPES
from ._common import (IRule, ITerm, IVar, Source, Where, build, check_term_shape, clip, finite, merge_settings,
                      points_shape, ramp, require_choice, widen_to_points)
from ._export import conclusion_words, export_error, exported_rules, expr_words, resolve_rulebase
from . import fll, jfuzzylogic
from ._rules import HEDGES, KEYWORDS, RuleParser, Token, TokenCursor, describe, tokenize

# FCL operator names -> fuzzyc's (names fuzzyc has no choice for are reported as unsupported)
AND = {"MIN": "min", "PROD": "product", "BDIF": "bounded_difference", "DPROD": "drastic_product",
       "EPROD": "einstein_product", "HPROD": "hamacher_product", "NMIN": "nilpotent_minimum", **jfuzzylogic.AND}
OR = {"MAX": "max", "ASUM": "probabilistic_sum", "PROBOR": "probabilistic_sum", "BSUM": "bounded_sum",
      "NSUM": "normalized_sum", "DSUM": "drastic_sum", "ESUM": "einstein_sum", "HSUM": "hamacher_sum",
      "NMAX": "nilpotent_maximum", "SUM": "sum", **jfuzzylogic.OR}
DUAL = {"min": "max", "max": "min", "product": "probabilistic_sum", "probabilistic_sum": "product",
        **jfuzzylogic.PARTNER}
ACT = dict(AND)  # every t-norm: fuzzylite writes ACT : EPROD and the like
# fuzzyc's 'sum' is the unbounded sum: jFuzzyLogic's SUM, fuzzylite's UnboundedSum
ACCU = {**OR, "UNBOUNDEDSUM": "sum"}
METHOD = {"COG": "centroid", "COGS": "weighted_average", "COA": "bisector", "MM": "mean_of_maxima",
          "LM": "smallest_of_maxima", "RM": "largest_of_maxima", "COGSS": "weighted_sum", **jfuzzylogic.METHOD}

UNSUPPORTED_SHAPES = {
    "psigm": "psigm", "freeform": "freeform", "linear": "linear",
    "discrete": "discrete", "binary": "binary", "arc": "arc", "semiellipse": "semiellipse",
}
# named curves -> (fuzzyc shape, the fuzzyc parameter order as indices into the written ones):
# fuzzylite writes its class names with FLL's parameters; jFuzzyLogic writes
# `gauss mean stdev`, `gbell a b mean` (1 / (1 + |(x - mean) / a|^(2b))) and
# `sigm gain center` (1 / (1 + exp(-gain (x - center))))
CURVES = {
    "gaussian": ("gaussian", (0, 1)), "gauss": ("gaussian", (0, 1)),
    "gaussianproduct": ("gaussian_product", (0, 1, 2, 3)), "bell": ("bell", (0, 1, 2)),
    "gbell": ("bell", (2, 0, 1)), "sigmoid": ("sigmoid", (0, 1)), "sigm": ("sigmoid", (1, 0)),
    "sigmoiddifference": ("sigmoid_difference", (0, 1, 2, 3)), "sigmoidproduct": ("sigmoid_product", (0, 1, 2, 3)),
    "sshape": ("s_shape", (0, 1)), "zshape": ("z_shape", (0, 1)), "pishape": ("pi_shape", (0, 1, 2, 3)),
    "spike": ("spike", (0, 1)), "concave": ("concave", (0, 1)),
}


RESOLUTION_MARK = re.compile(r"(?:\(\*|//)\s*fuzzyc:\s*resolution\s*=\s*(\d+)\s*(?:,\s*sampling\s*=\s*(\w+)\s*)?"
                             r"(?:\*\)|$)", re.MULTILINE)


def _blank_comments(text: str, src: Source) -> str:
    """Comments replaced by spaces (newlines kept) so positions stay the same."""
    out = []
    i = 0
    n = len(text)
    while i < n:
        if text.startswith("(*", i):
            end = text.find("*)", i + 2)
            if end < 0:
                line = text.count("\n", 0, i) + 1
                col = i - (text.rfind("\n", 0, i) + 1) + 1
                src.error("FCL comment '(*' is never closed with '*)'", Where(line, col, 2))
            out.append(re.sub(r"[^\n]", " ", text[i:end + 2]))
            i = end + 2
        elif text.startswith("/*", i):  # jFuzzyLogic's C comments
            end = text.find("*/", i + 2)
            if end < 0:
                line = text.count("\n", 0, i) + 1
                col = i - (text.rfind("\n", 0, i) + 1) + 1
                src.error("FCL comment '/*' is never closed with '*/'", Where(line, col, 2))
            out.append(re.sub(r"[^\n]", " ", text[i:end + 2]))
            i = end + 2
        elif text.startswith("//", i):
            end = text.find("\n", i)
            end = n if end < 0 else end
            out.append(" " * (end - i))
            i = end
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


# keywords that end any statement, and those that begin one (a statement without its ';' ends there)
_ENDS = {"end_var", "end_fuzzify", "end_defuzzify", "end_ruleblock", "end_function_block"}
_STATEMENTS = {"term", "range", "method", "accu", "default", "lock", "rule", "and", "or", "act", "var_input",
               "var_output", "fuzzify", "defuzzify", "ruleblock", "function_block"}

# the words that end a name of several words (FCL's structure and rule keywords)
_STRUCTURE = {"term", "range", "method", "accu", "default", "lock", "end_fuzzify", "end_defuzzify", "end_var",
              "var_input", "var_output", "fuzzify", "defuzzify", "ruleblock", "end_ruleblock",
              "end_function_block", "rule", "act"} | KEYWORDS | HEDGES


def _joined(parts: list[Token]) -> Token:
    """One name token of several on a line: their words joined by single spaces."""
    if len(parts) == 1:
        return parts[0]
    first, last = parts[0].where, parts[-1].where
    return Token("name", " ".join(p.text for p in parts), Where(first.line, first.column,
                                                                last.column + last.length - first.column))


def _join_names(tokens: list[Token], known: set[str]) -> list[Token]:
    """A rule's tokens with each run of names on one line that spells a declared
    name of several words joined: ridderware's JFuzzy writes names with spaces (`IF
    AoA IS Front Left THEN Roll Angle IS Hard Right`; its RuleBase.readFCL takes a
    name as the text up to IS, AND, THEN or WITH).  Other runs stay as they are (a
    missing IS is reported as before)."""
    out: list[Token] = []
    run: list[Token] = []
    for t in tokens + [Token("eof", "", Where(0, 0))]:
        if t.kind == "name" and not t.is_(*_STRUCTURE) and (not run or t.where.line == run[-1].where.line):
            run.append(t)
            continue
        joined = _joined(run) if run else None
        out += [joined] if joined is not None and joined.text in known else run
        run = [t] if t.kind == "name" and not t.is_(*_STRUCTURE) else []
        if not run:
            out.append(t)
    return out[:-1]


class _Parser(TokenCursor):
    def __init__(self, text: str, path: str):
        self.src = Source(text, path, "FCL")
        self.tokens = tokenize(_blank_comments(text.removeprefix("\ufeff"), self.src), self.src)
        self.pos = 0
        self._reset()
        # IEC 61131-7 has no resolution: fuzzyc's export writes it as a comment, `(* fuzzyc: resolution = N *)`
        self.resolution = {}
        for m in RESOLUTION_MARK.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            where = Where(line, m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1, len(m.group()))
            self.resolution["resolution"] = (m.group(1), where)
            if m.group(2):
                self.resolution["sampling"] = (m.group(2), where)

    def _reset(self) -> None:
        """The state of one FUNCTION_BLOCK."""
        self.vars: dict[str, IVar] = {}
        self.raw_terms: dict[str, list] = {}  # var -> [(name token, definition tokens)]
        self.declared_range: dict[str, tuple[float, float, Where]] = {}
        self.block: dict[str, tuple[str, Where]] = {}
        self.rule_slices: list[tuple[str, list[Token]]] = []
        self.degrees: dict[tuple[str, str], float] = {}  # SINGLETONS points of degree below 1 (ACT PROD)
        self.locked: set[str] = set()  # outputs with LOCK : RANGE
        self.name = None
        self.where = None

    # -------------------------------------------------------------- token helpers

    def error(self, message, where, hint=None):
        self.src.error(message, where, hint)

    def expect_op(self, op: str, context: str) -> Token:
        if not (self.tok.kind == "op" and self.tok.text == op):
            self.error(f"FCL: expected '{op}' {context}, found {describe(self.tok)}", self.tok.where)
        return self.next()

    def expect_name(self, context: str) -> Token:
        if self.tok.kind != "name":
            self.error(f"FCL: expected a name {context}, found {describe(self.tok)}", self.tok.where)
        return self.next()

    def expect_names(self, context: str, then: str | None = None) -> Token:
        """A name, of several words when they follow on its line and then comes `then`
        (':' or ':='), or, with no `then`, when they spell a declared variable:
        ridderware's JFuzzy writes `Amplitude Slope : REAL;`, `FUZZIFY Amplitude Slope`
        and `TERM Rear Left := ...` (its RuleBase.readFCL takes the text up to ':', to
        ':=' or to the line's end).  The words are joined by single spaces (and renamed
        like any invalid name); otherwise only the first is taken, as before."""
        first = self.expect_name(context)
        k = self.pos
        while self.tokens[k].kind == "name" and self.tokens[k].where.line == first.where.line \
                and not self.tokens[k].is_(*_STRUCTURE):
            k += 1
        if k == self.pos:
            return first
        joined = _joined([first] + self.tokens[self.pos:k])
        after = self.tokens[k]
        if (after.kind == "op" and after.text == then) if then else joined.text in self.vars:
            self.pos = k
            return joined
        return first

    def expect_num(self, context: str) -> float:
        if self.tok.kind != "num":
            self.error(f"FCL: expected a number {context}, found {describe(self.tok)}", self.tok.where)
        return float(self.next().text)

    def _starts_statement(self, k: int, line: int) -> bool:
        """tokens[k] cannot belong to a statement begun on `line`: an END_ keyword, or,
        on a later line, a statement's keyword (AND / OR / ACT / ACCU / METHOD with
        their ':') or a declaration `name :`."""
        t = self.tokens[k]
        if t.is_(*_ENDS):
            return True
        if t.kind != "name" or t.where.line == line:
            return False
        after = self.tokens[k + 1] if k + 1 < len(self.tokens) else t
        colon = after.kind == "op" and after.text in (":", ":=")
        return t.is_(*_STATEMENTS) or colon

    def until_semicolon(self, context: str) -> list[Token]:
        """A statement's tokens up to its ';'.  Without the ';' (jfuzzyqt's FCLParser
        and ridderware's JFuzzy read FCL line by line and need none after METHOD, ACCU,
        AND, ACT or a declaration) it ends where the next statement or an END_ keyword
        begins, with a warning, instead of taking that statement in."""
        found = []
        before = self.tokens[self.pos - 1] if self.pos else self.tok  # the statement's line: its keyword's
        while not (self.tok.kind == "op" and self.tok.text == ";"):
            if self.tok.kind == "eof":
                self.error(f"FCL: {context} is not closed with ';'", found[0].where if found else self.tok.where)
            if self._starts_statement(self.pos, before.where.line):
                self.src.warn(f"FCL: {context} is not closed with ';'; read up to the end of its line",
                              (found[-1] if found else before).where)
                return found
            found.append(self.next())
        self.next()
        return found

    def _rule_body(self, context: str) -> list[Token]:
        """A rule's tokens up to its ';', or up to the next RULE or END_RULEBLOCK:
        fuzzylite 6's FclExporter ends each rule with its line, not with ';'."""
        found = []
        while not (self.tok.kind == "op" and self.tok.text == ";"):
            if found and self.tok.is_("rule", "end_ruleblock"):
                return found
            if self.tok.kind == "eof":
                self.error(f"FCL: {context} is not closed with ';'", found[0].where if found else self.tok.where)
            found.append(self.next())
        self.next()
        return found

    def _default_value(self) -> list[Token]:
        """The tokens of `DEFAULT := value;`.  `DEFAULT = 0` with no ';' (a file in
        jFuzzyLogic's own tests) is a syntax error its ANTLR parser reports and
        recovers from, reading `DEFAULT := 0;`; fuzzyc reads it so too, with a warning."""
        if self.tok.kind == "op" and self.tok.text == "=":
            eq = self.next()
            after = self.tokens[self.pos + 1] if self.tok.kind == "num" else None
            if after is not None and not (after.kind == "op" and after.text == ";"):
                self.src.warn("FCL: 'DEFAULT = value' without ';' is a syntax error (jFuzzyLogic reports it and "
                              "reads DEFAULT := value;); read so", eq.where)
                return [self.next()]
            self.src.warn("FCL: 'DEFAULT =' should be 'DEFAULT :='; read so", eq.where)
            return self.until_semicolon("DEFAULT")
        self.expect_op(":=", "after DEFAULT")
        return self.until_semicolon("DEFAULT")

    # -------------------------------------------------------------- structure

    def parse(self, block: str | None = None) -> str:
        """The .fuzzy text of every FUNCTION_BLOCK (jFuzzyLogic allows several; one
        rule base each), or of the one named `block`."""
        if not self.tok.is_("function_block"):
            self.error(f"FCL: expected FUNCTION_BLOCK, found {describe(self.tok)}", self.tok.where)
        texts, names = [], []
        while self.tok.is_("function_block"):
            self._reset()
            self.block.update(self.resolution)
            earlier, self.src.warnings = self.src.warnings, []  # each block's header lists its own
            text = self.function_block()
            self.src.warnings = earlier + self.src.warnings
            names.append(self.name.text if self.name else _stem(self.src.path))
            if block is None or block == names[-1]:
                texts.append(text)
        if self.tok.kind != "eof":
            self.error(f"FCL: unexpected {describe(self.tok)} after END_FUNCTION_BLOCK", self.tok.where)
        if not texts:
            raise KeyError(f"no FUNCTION_BLOCK '{block}' (the blocks: {', '.join(names)})")
        return "\n".join(texts)

    def function_block(self) -> str:
        self.where = self.next().where
        if self.tok.kind == "name" and not self.tok.is_("var_input", "var_output", "fuzzify", "defuzzify",
                                                        "ruleblock", "end_function_block"):
            self.name = self.next()
        while not self.tok.is_("end_function_block"):
            t = self.tok
            if t.is_("var_input", "var_output"):
                self.declarations()
            elif t.is_("fuzzify", "defuzzify"):
                self.fuzzify()
            elif t.is_("ruleblock"):
                self.ruleblock()
            elif t.is_("var"):
                self.error("FCL: VAR ... END_VAR (local variables) is not supported by fuzzyc", t.where)
            elif t.kind == "eof":
                self.error("FCL: FUNCTION_BLOCK is not closed with END_FUNCTION_BLOCK", self.where)
            else:
                self.error(f"FCL: unexpected {describe(t)} in the FUNCTION_BLOCK", t.where,
                           "expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY or RULEBLOCK")
        self.next()
        return self.finish()

    def declarations(self) -> None:
        kind = "input" if self.next().is_("var_input") else "output"
        while not self.tok.is_("end_var"):
            if self.tok.kind == "eof":
                self.error("FCL: VAR_INPUT/VAR_OUTPUT is not closed with END_VAR", self.tok.where)
            names = [self.expect_names("(a variable declaration)", ":")]
            while self.tok.kind == "op" and self.tok.text == "," and self.tokens[self.pos + 1].kind == "name":
                self.next()  # IEC 61131-3 declares a list of names at once: `x, y : REAL;`
                names.append(self.expect_names("(a variable declaration)", ":"))
            name = names[-1]
            self.expect_op(":", f"after '{name.text}'")
            rest = self.until_semicolon(f"the declaration of '{name.text}'")
            if not rest or rest[0].kind != "name":
                self.error(f"FCL: expected a type (REAL) for '{name.text}'", name.where)
            if not rest[0].is_("real", "lreal", "int", "dint", "sint", "uint"):
                self.error(f"FCL variable '{name.text}' has type {rest[0].text}; fuzzyc reads REAL variables",
                           rest[0].where)
            declared = None
            # jFuzzyLogic: name : REAL; with RANGE(lo .. hi) before the ';'
            texts = [t.text.upper() for t in rest]
            if "RANGE" in texts:
                i = texts.index("RANGE")
                declared = self._range(rest[i + 1:], rest[i].where)
            if self.tok.is_("range"):  # jFuzzyLogic: `x : REAL; RANGE := (lo .. hi);`
                where = self.next().where
                declared = self._range(self.until_semicolon("RANGE"), where)
            for n in names:
                if n.text in self.vars:
                    self.error(f"FCL variable '{n.text}' is declared twice", n.where)
                self.vars[n.text] = IVar(n.text, kind, n.where)
                self.raw_terms[n.text] = []
                if declared is not None:
                    self.declared_range[n.text] = declared
        self.next()

    def _range(self, tokens: list[Token], where: Where) -> tuple[float, float, Where]:
        texts = [t.text for t in tokens]
        if ".." not in texts:
            self.error("FCL RANGE must read (lo .. hi)", where)
        nums = [t for t in tokens if t.kind == "num"]
        if len(nums) != 2:
            self.error("FCL RANGE must read (lo .. hi)", where)
        return float(nums[0].text), float(nums[1].text), where

    def fuzzify(self) -> None:
        block = self.next()
        is_output = block.is_("defuzzify")
        name = self.expect_names(f"after {block.text}")
        var = self.vars.get(name.text)
        kind = "VAR_OUTPUT" if is_output else "VAR_INPUT"
        if var is None or var.kind != ("output" if is_output else "input"):
            self.error(f"FCL {block.text.upper()} '{name.text}' names no {kind} variable", name.where)
        end = "end_defuzzify" if is_output else "end_fuzzify"
        while not self.tok.is_(end):
            t = self.next()
            if t.kind == "eof":
                self.error(f"FCL: {block.text.upper()} '{name.text}' is not closed with {end.upper()}", block.where)
            if t.is_("term"):
                tname = self.expect_names("after TERM", ":=")
                self.expect_op(":=", f"after TERM {tname.text}")
                definition = self.until_semicolon(f"TERM {tname.text}")
                self.raw_terms[name.text].append((tname, definition))
            elif t.is_("range"):  # `RANGE := (lo .. hi);`, or `RANGE : (lo .. hi);` as some files write it
                if not (self.tok.kind == "op" and self.tok.text == ":"):
                    self.expect_op(":=", "after RANGE")
                else:
                    self.next()
                self.declared_range[name.text] = self._range(self.until_semicolon("RANGE"), t.where)
            elif is_output and t.is_("method"):
                self.expect_op(":", "after METHOD")
                m = self.expect_name("after METHOD :")
                self.until_semicolon("METHOD")
                value = METHOD.get(m.text.upper())
                if value is None:
                    self.error(f"FCL METHOD {m.text} is unknown", m.where, f"the methods are {', '.join(METHOD)}")
                require_choice(self.src, "defuzzify", value, m.where, f"METHOD {m.text.upper()}")
                var.settings["defuzzify"] = (value, m.where)
            elif is_output and t.is_("accu"):
                var.settings["aggregation"] = (self._accu(), t.where)
            elif is_output and t.is_("default"):
                value = self._default_value()
                if len(value) == 3 and value[0].kind == "num" and value[1].text == "|" and value[2].is_("nc"):
                    # fuzzylite's FclExporter: `DEFAULT := value | NC;` for a default with lock-previous
                    self.src.warn(f"FCL DEFAULT := {value[0].text} | NC of '{name.text}': NC (keep the last value "
                                  "when no rule fires) is not supported; fuzzyc uses the default", value[2].where)
                    value = value[:1]
                if len(value) == 1 and value[0].kind == "num":
                    var.default = float(value[0].text)
                    var.default_where = value[0].where
                elif value and all(v.is_("nc", "nan") or (v.kind == "op" and v.text == "|") for v in value):
                    # NC: keep the last value; fuzzylite 6 writes `nan | NC` (no value, or the last one)
                    written = " ".join(v.text for v in value)
                    self.src.warn(f"FCL DEFAULT := {written} of '{name.text}' (no value, or the last value) is not "
                                  "supported; fuzzyc uses its fallback when no rule fires", value[0].where)
                else:
                    self.error("FCL DEFAULT takes a number or NC", value[0].where if value else t.where)
            elif is_output and t.is_("lock"):
                self._lock(var, t)
            else:
                self.error(f"FCL: unexpected {describe(t)} in {block.text.upper()} '{name.text}'", t.where)
        self.next()

    def _lock(self, var: IVar, lock: Token) -> None:
        """fuzzylite's FclExporter writes `LOCK : RANGE;` (lock-range), `LOCK : VALID;`
        (lock-previous, fuzzylite 5) or both joined by '|': RANGE keeps the output in its
        RANGE (fuzzyc's results always are; its terms may not be widened beyond it),
        VALID has no equivalent (a warning, as FLL's lock-previous)."""
        self.expect_op(":", "after LOCK")
        words = [w for w in self.until_semicolon("LOCK") if not (w.kind == "op" and w.text == "|")]
        for w in words:
            if w.is_("range"):
                self.locked.add(var.name)
            elif w.is_("valid", "previous"):
                self.src.warn(f"FCL LOCK : {w.text} of '{var.name}' (keep the last value when no rule fires) is not "
                              "supported; fuzzyc uses the output's default", w.where)
            else:
                self.error(f"FCL LOCK {w.text} is unknown (RANGE or VALID)", w.where)
        if not words:
            self.error("FCL LOCK needs RANGE or VALID", lock.where)

    def _accu(self) -> str:
        self.expect_op(":", "after ACCU")
        m = self.expect_name("after ACCU :")
        self.until_semicolon("ACCU")
        value = ACCU.get(m.text.upper())
        if value is None:
            self.error(f"FCL ACCU {m.text} is unknown", m.where)
        written = f"ACCU {m.text.upper()}" + {"bounded_sum": " (bounded sum)", "normalized_sum": " (normalized sum)",
                                              "probabilistic_sum": " (probabilistic sum)"}.get(value, "")
        return require_choice(self.src, "aggregation", value, m.where, written)

    def ruleblock(self) -> None:
        start = self.next()
        if self.tok.kind == "name" and not self.tok.is_("and", "or", "act", "accu", "rule", "end_ruleblock"):
            self.next()
        while not self.tok.is_("end_ruleblock"):
            t = self.next()
            if t.kind == "eof":
                self.error("FCL: RULEBLOCK is not closed with END_RULEBLOCK", start.where)
            if t.is_("and", "or", "act"):
                self.expect_op(":", f"after {t.text.upper()}")
                m = self.expect_name(f"after {t.text.upper()} :")
                self.until_semicolon(t.text.upper())
                table, key = {"and": (AND, "and"), "or": (OR, "or"), "act": (ACT, "implication")}[t.text.lower()]
                value = table.get(m.text.upper())
                if value is None:
                    self.error(f"FCL {t.text.upper()} {m.text} is unknown", m.where,
                               f"the choices are {', '.join(table)}")
                require_choice(self.src, key, value, m.where, f"{t.text.upper()} {m.text.upper()}")
                self._set(key, value, m.where)
            elif t.is_("accu"):
                self._set("aggregation", self._accu(), t.where)
            elif t.is_("rule"):
                number = self.next()
                if number.kind not in ("num", "name"):
                    self.error(f"FCL: expected a rule number after RULE, found {describe(number)}", number.where)
                self.expect_op(":", f"after RULE {number.text}")
                known = set(self.vars) | {n.text for terms in self.raw_terms.values() for n, _ in terms}
                self.rule_slices.append((number.text, _join_names(self._rule_body(f"RULE {number.text}"), known)))
            else:
                self.error(f"FCL: unexpected {describe(t)} in the RULEBLOCK", t.where,
                           "expected AND, OR, ACT, ACCU or RULE")
        self.next()

    def _set(self, key: str, value: str, where: Where) -> None:
        if key in self.block and self.block[key][0] != value:
            self.error(f"FCL {key} is {self.block[key][0]} on line {self.block[key][1].line} and {value} here; "
                       "fuzzyc has one per rule base", where)
        self.block[key] = (value, where)

    # -------------------------------------------------------------- terms and the result

    def _term(self, var: IVar, name: Token, definition: list[Token], lo: float, hi: float) -> ITerm:
        what = f"FCL term '{name.text}'"
        if not definition:
            self.error(f"{what} has no definition", name.where)
        head = definition[0]
        nums = [t for t in definition[1:] if not (t.kind == "op" and t.text == ",")]
        if head.kind == "op" and head.text == "(":
            return ITerm(name.text, *points_shape(self._points(definition, what), lo, hi, self.src, name.where,
                                                  what), name.where)
        if head.kind == "num" and len(definition) == 1:
            return ITerm(name.text, "singleton", (float(head.text),), name.where)
        if head.kind != "name":
            self.error(f"{what}: unexpected {describe(head)}", head.where)
        shape = head.text.lower()
        if shape == "singletons":
            term, degree = jfuzzylogic.singletons(
                self.src, name, head, self._points(definition[1:], what), var.kind == "output",
                self._names(var.name, name.text), self.block.get("implication", ("min",))[0] == "product",
                f"{what} of '{var.name}'")
            if degree < 1:
                self.degrees[(var.name, name.text)] = degree
            return term
        weighted = var.kind == "output" and var.settings.get("defuzzify", ("",))[0] in ("weighted_average",
                                                                                      "weighted_sum")
        if shape == "function" and weighted:  # jFuzzyLogic's FUNCTION, fuzzylite's Function: a point
            return jfuzzylogic.term(self.src, name, head, [], definition, True, what)
        if shape == "function":  # fuzzylite's Function elsewhere: a membership function of x
            if len(definition) < 2:
                self.error(f"{what}: Function needs an expression", head.where)
            return ITerm(name.text, "function", (), name.where,
                         formula=jfuzzylogic.formula(self.src, definition[1:], what))
        if shape == "linear" and weighted:  # fuzzylite's `Linear c_1 .. c_n [k]`, the inputs in declared order
            return self._linear(name, head, nums, what)
        if shape == "binary":  # fuzzylite's `Binary start direction`, the direction often inf or -inf
            values = self._infinite_numbers(definition[1:], what)
            if len(values) not in (2, 3) or values[0] != values[0] or abs(values[0]) == float("inf") \
                    or values[1] == values[0] or values[1] != values[1]:
                self.error(f"{what}: Binary takes a start and a direction different from it", head.where)
            return ITerm(name.text, "binary", (values[0], 1.0 if values[1] > values[0] else -1.0), name.where)
        if shape in UNSUPPORTED_SHAPES:
            check_term_shape(self.src, UNSUPPORTED_SHAPES[shape], head.where, what)
        if any(t.kind != "num" for t in nums):
            bad = next(t for t in nums if t.kind != "num")
            self.error(f"{what}: expected numbers after {head.text}, found {describe(bad)}", bad.where)
        values = [finite(float(t.text), self.src, t.where, f"{what}: a parameter") for t in nums]
        if head.text == "Cosine" and len(values) == 2:  # fuzzylite's class (center, width), as its FclExporter
            return ITerm(name.text, "cosine", tuple(values), name.where)  # writes it; COSINE is jFuzzyLogic's
        if shape in jfuzzylogic.KEYWORDS:
            return jfuzzylogic.term(self.src, name, head, values, definition, var.kind == "output", what)
        counts = {"triangle": 3, "trian": 3, "trapezoid": 4, "trape": 4, "rectangle": 2, "rect": 2, "ramp": 2,
                  "singleton": 1, "constant": 1, **{k: len(order) for k, (_, order) in CURVES.items()}}
        if shape not in counts:
            self.error(f"{what} uses the unknown shape '{head.text}'", head.where)
        n = counts[shape]
        if len(values) == n + 1 and shape not in ("constant", "singleton"):
            if values[-1] != 1.0:
                self.error(f"{what} has height {values[-1]:g}; fuzzyc's terms have height 1", nums[-1].where)
            values = values[:-1]
        if len(values) != n:
            self.error(f"{what}: {head.text} takes {n} parameters, not {len(values)}", head.where)
        if shape in ("triangle", "trian"):
            return ITerm(name.text, "triangle", tuple(values), name.where)
        if shape in ("trapezoid", "trape"):
            return ITerm(name.text, "trapezoid", tuple(values), name.where)
        if shape in ("rectangle", "rect"):
            a, b = sorted(values)
            return ITerm(name.text, "rectangle", (a, b), name.where)
        if shape in CURVES:
            fuzzyc_shape, order = CURVES[shape]
            return ITerm(name.text, fuzzyc_shape, tuple(values[i] for i in order), name.where)
        if shape == "ramp":
            start, end = values
            if start != end and lo <= min(start, end) and max(start, end) <= hi:
                return ITerm(name.text, *ramp(start, end, lo, hi, self.src, name.where, what), name.where)
            return ITerm(name.text, "ramp", (start, end), name.where)
        return ITerm(name.text, "singleton", (values[0],), name.where)

    def _linear(self, name: Token, head: Token, nums: list[Token], what: str) -> ITerm:
        """fuzzylite's `Linear c_1 .. c_n [k]`: a coefficient per input in the order
        they are declared, and the constant (0 when left out)."""
        inputs = [v for v in self.vars.values() if v.kind == "input"]
        if any(t.kind != "num" for t in nums) or len(nums) not in (len(inputs), len(inputs) + 1):
            self.error(f"{what}: Linear takes a coefficient for each of the {len(inputs)} inputs "
                       f"({', '.join(v.name for v in inputs)}) and an optional constant", head.where)
        values = [finite(float(t.text), self.src, t.where, f"{what}: a coefficient") for t in nums]
        constant = values[len(inputs)] if len(values) > len(inputs) else 0.0
        return ITerm(name.text, "linear", (constant,), name.where,
                     tuple((v.name, c) for v, c in zip(inputs, values) if c != 0.0))

    def _infinite_numbers(self, tokens: list[Token], what: str) -> list[float]:
        """Numbers that may be written inf, -inf or nan (fuzzylite writes them so)."""
        values, sign = [], 1.0
        for t in tokens:
            if t.kind == "op" and t.text in "+-" and sign == 1.0:
                sign = -1.0 if t.text == "-" else 1.0
            elif t.kind == "num":
                values.append(sign * float(t.text))
                sign = 1.0
            elif t.kind == "name" and t.text.lower() in ("inf", "nan"):
                values.append(sign * float(t.text.lower()))
                sign = 1.0
            else:
                self.error(f"{what}: expected a number, found {describe(t)}", t.where)
        return values

    def _names(self, variable: str, term: str) -> bool:
        """Whether a rule writes `variable IS [NOT ...] term`."""
        for _, body in self.rule_slices:
            for i, t in enumerate(body[:-2]):
                if t.kind == "name" and t.text == variable and body[i + 1].is_("is"):
                    j = i + 2
                    while j < len(body) - 1 and body[j].is_("not"):
                        j += 1
                    if body[j].kind == "name" and body[j].text == term:
                        return True
        return False

    def _points(self, tokens: list[Token], what: str) -> list[tuple[float, float]]:
        points = []
        i = 0
        while i < len(tokens):
            group = tokens[i:i + 5]
            shape = [t.kind if t.kind != "op" else t.text for t in group]
            if shape != ["(", "num", ",", "num", ")"]:
                where = group[0].where if group else tokens[-1].where
                odd = next((t for t in group[1:4:2] if t.kind == "name"), None)
                if shape[:1] == ["("] and odd is not None:  # e.g. (e5, 0.5): a name where a number goes
                    self.error(f"{what}: '{odd.text}' is not a number (a point list is (x, degree) pairs of "
                               "numbers; a variable there is jFuzzyLogic's membership with variables, which "
                               "fuzzyc's fixed terms cannot hold)", odd.where)
                self.error(f"{what}: a point list is (x, degree) pairs", where)
            points.append((float(group[1].text), float(group[3].text)))
            i += 5
        return points

    def _universe(self, var: IVar) -> tuple[float, float]:
        """The declared RANGE, else what jFuzzyLogic estimates from the terms
        (`jfuzzylogic.universe`, the span of the points for the rest)."""
        if var.name in self.declared_range:
            lo, hi, _ = self.declared_range[var.name]
            return lo, hi
        spans = []
        for _, definition in self.raw_terms[var.name]:
            if definition and definition[0].is_("function"):
                spans.append(self._formula_span(definition))
                continue
            nums = [float(t.text) for t in definition if t.kind == "num"]
            shape = definition[0].text.lower() if definition and definition[0].kind == "name" else ""
            if definition and (definition[0].kind == "op" or shape == "singletons"):  # points: their x
                nums = [float(t.text) for i, t in enumerate(definition) if t.kind == "num"
                        and definition[i - 1].text == "("]
            spans.append(jfuzzylogic.universe(shape, nums) or ((min(nums), max(nums)) if nums else None))
        spans = [s for s in spans if s is not None]
        if not spans:
            self.error(f"FCL variable '{var.name}' has no RANGE and no terms", var.where)
        lo, hi = min(s[0] for s in spans), max(s[1] for s in spans)
        self.src.warn(f"FCL variable '{var.name}' has no RANGE; using the span of its terms, {lo:g} .. {hi:g}",
                      var.where)
        if lo == hi:
            return jfuzzylogic.degenerate_universe(self.src, var.name, lo, hi, var.where)
        return lo, hi

    def _widen_to_default(self, var: IVar) -> None:
        """An output with no RANGE whose DEFAULT lies outside the span of its terms
        (`TERM cheap := 5; ... DEFAULT := 0;` over singletons 5 .. 25) is widened to
        hold it, with a warning: jFuzzyLogic takes the default as it is, whatever the
        terms (rule/Variable.java: reset() sets the value to the default, defuzzify()
        keeps it when the defuzzifier gives NaN, no rule fired; jfuzzyqt's
        FCLParser::loadDefuzzify reads it so too); the terms, and so every output
        where a rule fires, stay the same.  With a
        RANGE the default must lie in it (an error in the check)."""
        if var.kind != "output" or var.default is None or var.name in self.declared_range:
            return
        if var.lo <= var.default <= var.hi:
            return
        lo, hi = min(var.lo, var.default), max(var.hi, var.default)
        self.src.warn(f"FCL DEFAULT {var.default:g} of '{var.name}' lies outside the span of its terms, "
                      f"{var.lo:g} .. {var.hi:g}; its universe is widened to {lo:g} .. {hi:g} to hold it",
                      var.default_where or var.where)
        var.lo, var.hi = lo, hi

    def _formula_span(self, definition: list[Token]) -> tuple[float, float]:
        """The values a FUNCTION term takes over its inputs' universes (sampled on a grid)."""
        if len(definition) < 2:
            self.error("FCL: FUNCTION needs an expression", definition[0].where)
        text = jfuzzylogic.formula(self.src, definition[1:], "FCL FUNCTION")
        formula = expression.parse(text)
        names = sorted(formula.variables)
        for n in names:
            if n not in self.vars or self.vars[n].kind != "input" or self.vars[n].lo is None:
                self.error(f"FCL FUNCTION reads '{n}', which is not an input", definition[0].where)
        per_axis = max(2, int(4096 ** (1 / max(1, len(names)))))
        grid = np.meshgrid(*[np.linspace(self.vars[n].lo, self.vars[n].hi, per_axis) for n in names])
        values = np.broadcast_to(formula.evaluate(dict(zip(names, grid))), grid[0].shape if grid else ())
        values = values[np.isfinite(values)]
        return (float(values.min()), float(values.max())) if values.size else None

    def _static_parameters(self) -> None:
        """jFuzzyLogic's "membership with variables" reads a term's parameters from
        other variables at run time; fuzzyc's terms are fixed.  A term no rule names
        (the membership test files declare them to plot) cannot change an output, so
        it is left out with a warning; one a rule names is an error."""
        named = {t.text for _, body in self.rule_slices for t in body if t.kind == "name"}
        for var in self.vars.values():
            for name, definition in list(self.raw_terms[var.name]):
                if definition and definition[0].is_("function"):
                    continue
                t = jfuzzylogic.parameter_variable(definition, self.vars)
                if t is None:
                    continue
                what = (f"FCL term '{name.text}' of '{var.name}' takes a parameter from the variable '{t.text}' "
                        "(jFuzzyLogic's membership with variables, read at run time); fuzzyc's terms are fixed")
                if name.text in named:
                    self.error(what, t.where, "write the parameter as a number")
                self.src.warn(what + "; no rule names it, so it is left out", t.where)
                self.raw_terms[var.name].remove((name, definition))

    def _named(self) -> set[str]:
        """The names the rules use, and every input when a Linear term reads them all
        (fuzzylite's `Linear c_1 .. c_n`: a coefficient per declared input, in order)."""
        named = {t.text for _, body in self.rule_slices for t in body if t.kind == "name"}
        if any(d and d[0].kind == "name" and d[0].text.lower() == "linear"
               for definitions in self.raw_terms.values() for _, d in definitions):
            named |= {v.name for v in self.vars.values() if v.kind == "input"}
        return named

    def _drop_unused_variables(self) -> None:
        """A variable without terms that no rule names (a declaration jFuzzyLogic
        keeps unused, or the parameter source of a left-out term) is left out."""
        named = self._named()
        for var in list(self.vars.values()):
            if not self.raw_terms[var.name] and var.name not in named:
                self.src.warn(f"FCL {var.kind} '{var.name}' has no terms and no rule names it; left out", var.where)
                del self.vars[var.name]

    def _drop_point_inputs(self) -> None:
        """A number as an input term is 1 at exactly that point and 0 elsewhere in
        jFuzzyLogic; fuzzyc's input terms need width.  One that no rule names (the
        membership test files declare them for show) is left out, and so is an input
        left with no terms."""
        named = self._named()
        for var in list(self.vars.values()):
            if var.kind != "input":
                continue
            for t in [t for t in var.terms if t.shape == "singleton" and t.name in named]:
                self.error(f"FCL term '{t.name}' of input '{var.name}' is a point ({t.params[0]:g}: 1 there and 0 "
                           "elsewhere, as jFuzzyLogic reads a number as a term), which fuzzyc's inputs cannot "
                           "hold, and a rule names it", t.where,
                           "give the term width (for a category, a triangle from the value before to the one after)")
            for t in [t for t in var.terms if t.shape == "singleton" and t.name not in named]:
                self.src.warn(f"FCL term '{t.name}' of input '{var.name}' is a point ({t.params[0]:g}: 1 there "
                              "and 0 elsewhere), which fuzzyc's inputs cannot hold; no rule names it, so it is "
                              "left out", t.where)
                var.terms.remove(t)
            if not var.terms and var.name not in named:
                self.src.warn(f"FCL input '{var.name}' has no terms left; left out", var.where)
                del self.vars[var.name]

    def _weighted_over_areas(self) -> None:
        """METHOD COGS (COGSS) over an output of area terms only: jFuzzyLogic's COGS is the
        weighted average of singletons (DefuzzifierCenterOfGravitySingletons), jfuzzyqt's
        the same (defuzzifiercenterofgravitysingletons.cpp); IEC 61131-7 has no Tsukamoto
        inference (fuzzylite's FclExporter writes its Tsukamoto outputs as COGS over their
        terms).  A located error at METHOD instead of the model check's."""
        for var in self.vars.values():
            method = var.settings.get("defuzzify")
            if var.kind != "output" or not method or method[0] not in ("weighted_average", "weighted_sum") \
                    or not var.terms or any(t.shape in POINT_SHAPES for t in var.terms):
                continue
            written = {"weighted_average": "COGS", "weighted_sum": "COGSS"}[method[0]]
            self.error(f"FCL METHOD {written} (the weighted average of singletons) needs singleton terms, but "
                       f"output '{var.name}' has area terms ({', '.join(t.name for t in var.terms)})", method[1],
                       "COG takes the centroid of area terms; FCL has no Tsukamoto inference (fuzzylite's "
                       "FclExporter writes its Tsukamoto outputs as COGS over their terms)")

    def _empty_terms(self, var: IVar) -> set[str]:
        """Terms that are 0 everywhere: a point list of zero degrees (jFuzzyLogic files
        use one to stretch the universe) and, on outputs, a triangle of zero width
        (TRIAN c c c), whose area adds nothing to a centroid; they are left out."""
        empty = set()
        for t in var.terms:
            zero = t.shape == "discrete" and not any(t.params[1::2])
            point = var.kind == "output" and t.shape == "triangle" and t.params[0] == t.params[2]
            if zero or point:
                self.src.warn(f"FCL term '{t.name}' of '{var.name}' is 0 everywhere"
                              + (" but at one point, so it has no area" if point else "")
                              + "; left out, and so are the conclusions that name it", t.where)
                empty.add(t.name)
        return empty

    def finish(self) -> str:
        self._static_parameters()
        self._drop_unused_variables()
        empty = {}
        for var in sorted(self.vars.values(), key=lambda v: v.kind != "input"):  # FUNCTION outputs read inputs
            var.lo, var.hi = self._universe(var)
            self._widen_to_default(var)
            for name, definition in self.raw_terms[var.name]:
                term = self._term(var, name, definition, var.lo, var.hi)
                if term is None:  # left out, with a warning
                    continue
                term = clip(term, var.lo, var.hi, self.src, f"FCL term '{name.text}'")
                earlier = next((k for k, t in enumerate(var.terms) if t.name == name.text), None)
                if earlier is not None:  # fuzzylite's rules bind a name to its last definition (as FLL's)
                    self.src.warn(f"FCL term '{name.text}' of '{var.name}' is defined again (before on line "
                                  f"{var.terms[earlier].where.line}); fuzzylite's rules use the last definition "
                                  "of a name, so only that one is kept", name.where)
                    var.terms[earlier] = term
                else:
                    var.terms.append(term)
            if var.kind == "output":
                widen_to_points(self.src, var, [v for v in self.vars.values() if v.kind == "input"],
                                var.name in self.locked)
            empty[var.name] = self._empty_terms(var)
        self._drop_point_inputs()
        self._weighted_over_areas()
        rules = []
        for number, body in self.rule_slices:
            end = Token("eof", "", body[-1].where if body else self.tok.where)
            rule = RuleParser(body + [end], self.src, self.vars, f"FCL RULE {number}",
                              warn_left_to_right=True).parse()
            rules += _kept(rule, empty, self.src, number)
        for var in self.vars.values():
            var.terms = [t for t in var.terms if t.name not in empty[var.name]]
        if "aggregation" not in self.block:  # no ACCU: a weighted output sums each rule's point (fuzzylite's
            for var in self.vars.values():  # aggregation none, jFuzzyLogic's COGS), as the FLL import does
                if var.kind == "output" and "aggregation" not in var.settings and \
                        var.settings.get("defuzzify", ("",))[0] in ("weighted_average", "weighted_sum"):
                    var.settings["aggregation"] = ("sum", var.settings["defuzzify"][1])
                elif var.kind == "output" and "aggregation" not in var.settings and var.terms:
                    # jFuzzyLogic's rule/RuleBlock.java fclTree starts from ruleAccumulationMethodType = "SUM",
                    # jfuzzyqt's FCLParser::loadRuleBlock from "sum": a file written for them means SUM
                    var.settings["aggregation"] = ("sum", var.where)
                    self.src.warn(f"FCL: no ACCU for output '{var.name}'; summed (ACCU SUM), as jFuzzyLogic and "
                                  "jfuzzyqt take it when none is given: write ACCU to choose", var.where)
        inference = merge_settings(self.src, [v for v in self.vars.values() if v.kind == "output"], self.block)
        if "and" in inference and "or" not in inference and inference["and"] in DUAL:
            inference["or"] = DUAL[inference["and"]]
        if "or" in inference and "and" not in inference and inference["or"] in DUAL:
            inference["and"] = DUAL[inference["or"]]
        rules = _shared_points(self.src, self.vars, _scaled(rules, self.degrees), inference)
        rules = _unions(self.src, self.vars, rules, inference)
        name = self.name.text if self.name else _stem(self.src.path)
        return build(self.src, name, None, list(self.vars.values()), rules, inference, self.where)


def _kept(rule: IRule, empty: dict[str, set[str]], src: Source, number: str) -> list[IRule]:
    """A rule without its conclusions on empty terms (none if nothing is left)."""
    then = [(o, t) for o, t in rule.then if t not in empty.get(o, ())]
    if not then:
        src.warn(f"FCL RULE {number} concludes only terms that were left out; left out", rule.where)
        return []
    return [replace(rule, then=list(dict.fromkeys(then)))]


def _aggregation(var: IVar, inference: dict) -> str:
    return var.overrides.get("aggregation", inference.get("aggregation", "max"))


def _scaled(rules: list[IRule], degrees: dict[tuple[str, str], float]) -> list[IRule]:
    """Conclusions on a SINGLETONS point of degree d below 1 (ACT PROD): jFuzzyLogic
    adds strength x d there, which is the rule's weight times d.  A rule whose other
    conclusions keep their weight is split, one rule per weight (fuzzyc takes the same
    conditions for different outputs)."""
    if not degrees:
        return rules
    result = []
    for r in rules:
        by_weight: dict[float, list[tuple[str, str]]] = {}
        for o, t in r.then:
            by_weight.setdefault(r.weight * degrees.get((o, t), 1.0), []).append((o, t))
        for weight, then in by_weight.items():
            outputs = {o for o, _ in then}
            result.append(replace(r, then=then, weight=weight,
                                  then_hedges=[h for h in r.then_hedges if h[0] in outputs]))
    return result


def _shared_points(src: Source, variables: dict[str, IVar], rules: list[IRule], inference: dict) -> list[IRule]:
    """Singletons of one output at the same point.  jFuzzyLogic's COGS keeps one degree
    per point (DefuzzifierDiscrete maps each x to what ACCU gathered there), so the
    conclusions of both accumulate into one; fuzzyc's weighted average weighs each term
    on its own, which would count the point twice.  They import as one term, the first
    one's, and the conclusions naming the others name it: the same sums, under any ACCU."""
    renamed: dict[tuple[str, str], str] = {}
    for var in variables.values():
        if var.kind != "output":
            continue
        first: dict[float, ITerm] = {}
        for t in var.terms:
            keep = first.setdefault(t.params[0], t) if t.shape == "singleton" else t
            if keep is not t:
                renamed[(var.name, t.name)] = keep.name
                src.warn(f"FCL terms '{keep.name}' and '{t.name}' of '{var.name}' are singletons at the same point "
                         f"{t.params[0]:g}, which jFuzzyLogic's COGS accumulates as one; '{t.name}' imports as "
                         f"'{keep.name}'", t.where)
        var.terms = [t for t in var.terms if (var.name, t.name) not in renamed]
    if not renamed:
        return rules
    result = []
    for r in rules:
        then = [(o, renamed.get((o, t), t)) for o, t in r.then]
        twice = next((o for o, t in then if then.count((o, t)) > 1), None)
        if twice is not None and _aggregation(variables[twice], inference) != "max":
            src.error(f"FCL rule at line {r.where.line} concludes the point of two singletons of '{twice}' at the "
                      f"same x, which jFuzzyLogic accumulates twice; a fuzzyc rule concludes a term once, the same "
                      f"only under ACCU MAX, not {_aggregation(variables[twice], inference)}", r.where)
        result.append(replace(r, then=list(dict.fromkeys(then))))
    return result


def _unions(src: Source, variables: dict[str, IVar], rules: list[IRule], inference: dict) -> list[IRule]:
    """One strength activating several terms of one output: a rule concluding it
    twice (`valve IS a, valve IS b`), or rules with the same conditions and weight
    (jFuzzyLogic fires each).  A fuzzyc rule sets an output to one term, so these
    become one rule concluding the terms' union (their pointwise max): under max
    accumulation and min or product activation the aggregated set is the same.
    Anything else stays as it is (the checker then names the conflict), or is an
    error where the union cannot be formed."""
    groups: dict[object, list[int]] = {}
    for i, r in enumerate(rules):
        conditions = model.Rule(r.antecedent, tuple(r.then)).conditions
        key = frozenset(conditions.items()) if conditions is not None else model.expr_text(r.antecedent)
        groups.setdefault((key, r.weight), []).append(i)
    merged, dropped = {}, set()
    for indices in groups.values():
        group = [rules[i] for i in indices]
        then: dict[str, list[str]] = {}
        for r in group:
            for o, t in r.then:
                terms_of = then.setdefault(o, [])
                if t not in terms_of:
                    terms_of.append(t)
        if all(len(ts) == 1 for ts in then.values()) or any(r.then_hedges for r in group):
            continue
        conclusions = []
        for o, ts in then.items():
            conclusions.append((o, ts[0] if len(ts) == 1 else _union_term(src, variables[o], ts, group, inference)))
        merged[indices[0]] = replace(group[0], then=conclusions)
        dropped.update(indices[1:])
    return [merged.get(i, r) for i, r in enumerate(rules) if i not in dropped]


def _union_term(src: Source, var: IVar, names: list[str], group: list[IRule], inference: dict) -> str:
    """The name of the union of `names` on output `var` (added to its terms once)."""
    where = group[-1].where
    lines = ", ".join(f"line {r.where.line}" for r in group)
    subject = f"FCL rule at {lines} activates" if len(group) == 1 else f"FCL rules at {lines} activate"
    what = (f"{subject} {' and '.join(names)} of '{var.name}' with one strength (jFuzzyLogic "
            "activates each)")
    aggregation = _aggregation(var, inference)
    implication = inference.get("implication", "min")
    chosen = [next(t for t in var.terms if t.name == n) for n in names]
    if all(t.shape == "singleton" for t in chosen):
        src.error(f"{what}; jFuzzyLogic's COGS adds that strength at each of their points "
                  f"({', '.join(f'{t.params[0]:g}' for t in chosen)}), and a fuzzyc rule sets an output to one "
                  "singleton (two rules with these conditions would conflict)", where)
    if aggregation != "max" or implication not in ("min", "product"):
        src.error(f"{what}; a fuzzyc rule sets an output once, and their union stands for them only under ACCU "
                  f"MAX with ACT MIN or PROD, not {aggregation} / {implication}", where)
    points = jfuzzylogic.union_points([(t.shape, t.params) for t in chosen], var.lo, var.hi)
    if points is None:
        src.error(f"{what}; a fuzzyc rule sets an output once, and the union of these terms is not a point list "
                  "(a singleton, a curve or a jump)", where)
    shape, params = points_shape(points, var.lo, var.hi, src, where, f"FCL term '{'_or_'.join(names)}'")
    name, k = "_or_".join(names), 1
    while any(t.name == name and (t.shape, t.params) != (shape, params) for t in var.terms):  # a name of its own
        name, k = f"{'_or_'.join(names)}_{k}", k + 1
    if not any(t.name == name for t in var.terms):
        var.terms.append(ITerm(name, shape, params, where))
    src.warn(f"{what}; imported as one rule concluding their union '{name}' (the same aggregated set under "
             f"ACCU MAX and ACT {implication.upper() if implication == 'min' else 'PROD'})", where)
    return name


def _stem(path: str) -> str:
    base = re.split(r"[\\/]", path)[-1]
    return base.rsplit(".", 1)[0] or "imported"


def import_fcl_with_warnings(text: str, path: str = "<input>", block: str | None = None
                             ) -> tuple[str, list[Diagnostic]]:
    """FCL text -> (.fuzzy text, warnings); CompileError if it cannot be represented,
    KeyError if there is no FUNCTION_BLOCK `block`.  Every FUNCTION_BLOCK is a rule
    base of the result unless `block` names one."""
    parser = _Parser(text, path)
    result = parser.parse(block)
    return result, parser.src.warnings


def import_fcl(text: str, path: str = "<input>") -> str:
    """FCL text -> checked .fuzzy source text (CompileError, at the FCL construct's
    line and column, for anything malformed or not representable)."""
    return import_fcl_with_warnings(text, path)[0]


# ---------------------------------------------------------------- export

_AND_OUT = {v: k for k, v in AND.items()}
_OR_OUT = {v: k for k, v in OR.items() if k not in ("PROBOR", "SUM")}
_ACT_OUT = {**_AND_OUT, "min": "MIN", "product": "PROD"}
_ACCU_OUT = {v: k for k, v in ACCU.items() if k != "PROBOR"}
_METHOD_OUT = {"centroid": "COG", "weighted_average": "COGS", "bisector": "COA", "mean_of_maxima": "MM",
               "smallest_of_maxima": "LM", "largest_of_maxima": "RM"}


# fuzzyc shapes FCL export writes by name: (keyword, the written parameters as indices into fuzzyc's),
# jFuzzyLogic's keywords where it has one, else fuzzylite's class names
_NAMED_OUT = {"gaussian": ("gauss", (0, 1)), "bell": ("gbell", (1, 2, 0)), "sigmoid": ("sigm", (1, 0)),
              "gaussian_product": ("GaussianProduct", (0, 1, 2, 3)),
              "sigmoid_difference": ("SigmoidDifference", (0, 1, 2, 3)),
              "sigmoid_product": ("SigmoidProduct", (0, 1, 2, 3)), "s_shape": ("SShape", (0, 1)),
              "z_shape": ("ZShape", (0, 1)), "pi_shape": ("PiShape", (0, 1, 2, 3)),
              "spike": ("Spike", (0, 1)), "concave": ("Concave", (0, 1)), "ramp": ("Ramp", (0, 1)),
              "rectangle": ("Rectangle", (0, 1))}


def _term_fcl(rb: model.RuleBase, var: model.Variable, t: model.Term) -> str:
    if t.shape == "singleton":
        return fmt.number(t.params[0])
    if t.shape == "cosine":  # jFuzzyLogic's COSINE net_max offset (the name fuzzylite's Cosine shares)
        center, width = t.params
        return f"COSINE {fmt.number(width / 2)} {fmt.number(center)}"
    if t.shape in _NAMED_OUT:
        keyword, order = _NAMED_OUT[t.shape]
        return keyword + " " + " ".join(fmt.number(t.params[i]) for i in order)
    if t.shape == "triangle":
        a, b, c = t.params
        points = [(a, 0), (b, 1), (c, 0)]
    elif t.shape == "trapezoid":
        a, b, c, d = t.params
        points = [(a, 0), (b, 1), (c, 1), (d, 0)]
    elif t.shape == "discrete":  # a point list is constant beyond its ends, as discrete is
        points = list(zip(t.params[0::2], t.params[1::2]))
    else:
        export_error(rb, t.line, f"term '{t.name}' of '{var.name}' is a {t.shape}, which FCL export does not "
                                 "write yet")
    # a shoulder: the standard keeps the degree constant beyond the first and last points
    if points[0][0] == points[1][0] == var.lo:
        points = points[1:]
    if points[-1][0] == points[-2][0] == var.hi:
        points = points[:-1]
    points = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
    return " ".join(f"({fmt.number(x)}, {m})" for x, m in points)


def export_fcl(program_or_rulebase, rulebase: str | None = None, dialect: str = "iec") -> str:
    """A rule base (or the named / only rule base of a program) as FCL text, in the
    standard's dialect, jFuzzyLogic's (`jfuzzylogic`: its keyword terms, RANGE in
    the declaration, the AND it pairs an OR with) or fuzzylite's (`fuzzylite`: what
    fuzzylite 6's FclImporter reads: `//` comments, as it reads no `(* *)`; ACCU in
    each DEFUZZIFY block, so outputs may aggregate differently; terms by fuzzylite's
    class names with FLL's parameters)."""
    rb = resolve_rulebase(program_or_rulebase, rulebase)
    inf = rb.inference
    jfl = dialect == "jfuzzylogic"
    fl = dialect == "fuzzylite"
    tool = {"jfuzzylogic": "jFuzzyLogic", "fuzzylite": "fuzzylite"}.get(dialect, "FCL")

    def choice(table, value, key):
        if value not in table:
            export_error(rb, rb.line, f"{key} = {value} has no {tool} equivalent")
        return table[value]

    def comment(text: str) -> str:
        return f"// {text}" if fl else f"(* {text} *)"

    and_ = choice(jfuzzylogic.AND_OUT if jfl else _AND_OUT, inf.and_, "and")
    or_ = choice(_OR_OUT, inf.or_, "or")
    if jfl and jfuzzylogic.IMPLIED_OR[inf.and_] != inf.or_:
        export_error(rb, rb.line, f"jFuzzyLogic pairs 'and = {inf.and_}' with "
                                  f"'or = {jfuzzylogic.IMPLIED_OR[inf.and_]}', not {inf.or_}")
    act = choice(_ACT_OUT, inf.implication, "implication")
    accu = choice(jfuzzylogic.ACCU_OUT if jfl else _ACCU_OUT, inf.aggregation, "aggregation")
    if not fl and any(rb.inference_for(v).aggregation != inf.aggregation for v in rb.outputs):
        export_error(rb, rb.line, "its outputs aggregate differently, and FCL has one ACCU per rule block "
                                  "(--dialect fuzzylite writes one per output)")
    if jfl:
        _jfuzzylogic_names(rb)
    out = [comment(rb.description or f"rule base {rb.name}"),
           comment(f"exported by fuzzyc from {rb.source_path or 'a model'}"), f"FUNCTION_BLOCK {rb.name}", ""]
    for kind, variables in (("VAR_INPUT", rb.inputs), ("VAR_OUTPUT", rb.outputs)):
        out.append(kind)
        for v in variables:
            note = ", ".join(x for x in (v.description, v.unit) if x)
            universe = f" RANGE := ({fmt.number(v.lo)} .. {fmt.number(v.hi)});" if jfl else ""
            out.append(f"    {v.name} : REAL;{universe}" + (" " + comment(note) if note else ""))
        out += ["END_VAR", ""]
    for v in rb.variables:
        block = "FUZZIFY" if v.kind == "input" else "DEFUZZIFY"
        out.append(f"{block} {v.name}")
        if not jfl:
            out.append(f"    RANGE := ({fmt.number(v.lo)} .. {fmt.number(v.hi)});")
        for t in v.terms:
            text = (jfuzzylogic.term_text(t, fmt.number) if jfl else fll.term_text(rb, v, t) if fl
                    else _term_fcl(rb, v, t))
            if text is None:
                export_error(rb, t.line, f"term '{t.name}' of '{v.name}' is a {t.shape}, which jFuzzyLogic "
                                         "has no keyword for")
            out.append(f"    TERM {t.name} := {text};")
        if v.kind == "output":
            method = rb.inference_for(v).defuzzify
            if fl:  # (fuzzylite 6 reads no SUM: its class name)
                aggregation = rb.inference_for(v).aggregation
                written = "UnboundedSum" if aggregation == "sum" else choice(_ACCU_OUT, aggregation, "aggregation")
                out.append(f"    ACCU : {written};")
            if jfl and method in ("weighted_average", "centroid") and any(t.shape in ("formula", "linear")
                                                                            for t in v.terms):
                out.append("    METHOD : COGF;")
            else:
                out.append(f"    METHOD : {choice(jfuzzylogic.METHOD_OUT if jfl else _METHOD_OUT, method, 'defuzzify')};")
            if inf.resolution is not None and not all(t.is_point for t in v.terms):
                sampling = "" if inf.sampling == "fuzzylite" else f", sampling = {inf.sampling}"
                out.append("    " + comment(f"fuzzyc: resolution = {inf.resolution}{sampling}"))
            out.append(f"    DEFAULT := {fmt.number(v.fallback)};")
        out += [f"END_{block}", ""]
    out.append("RULEBLOCK rules")
    out += [f"    AND : {and_};"] + ([] if jfl else [f"    OR : {or_};"]) + [f"    ACT : {act};"]
    out += [] if fl else [f"    ACCU : {accu};"]
    label = None
    for i, (r, conclusions) in enumerate(exported_rules(rb), 1):
        if jfl and (r.then_hedges or any(a.hedges for a in model.expr_atoms(r.antecedent))):
            export_error(rb, r.line, "jFuzzyLogic has no hedges")
        if r.description and r.description != label:
            out.append("    " + comment(r.description))
        label = r.description
        # fuzzylite's rule parser reads its keywords in lower case only (an upper-case rule stays unloaded)
        if_, is_, not_, and_word, or_word, then_, with_ = (("if", "is", "not", "and", "or", "then", "with") if fl
                                                           else ("IF", "IS", "NOT", "AND", "OR", "THEN", "WITH"))
        then = (" and " if fl else ", ").join(conclusion_words(c, is_) for c in conclusions)  # fuzzylite: `and`
        weight = f" {with_} {fmt.number(r.weight)}" if r.weight != 1.0 else ""
        out.append(f"    RULE {i} : {if_} {expr_words(r.antecedent, is_, not_, and_word, or_word)} {then_} "
                   f"{then}{weight};")
    out += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK", ""]
    return "\n".join(out)


def _jfuzzylogic_names(rb: model.RuleBase) -> None:
    """jFuzzyLogic's names start with a letter and are none of its keywords."""
    names = [rb.name] + [v.name for v in rb.variables] + [t.name for v in rb.variables for t in v.terms]
    for name in names:
        if name.lower() in jfuzzylogic.RESERVED or not name[0].isalpha():
            export_error(rb, rb.line, f"'{name}' is not a name jFuzzyLogic reads (a keyword of its, or not "
                                      "starting with a letter)")
