"""Tokens and the rule parser that FCL and FLL share.

Both write rules the same way, keywords case-insensitive:

    IF x IS a AND (y IS NOT b OR NOT z IS c) THEN u IS d, v IS e WITH 0.5

(FLL: `and` between consequents, `not` as a hedge: `x is not a`).  The parser
checks every name against the declared variables and terms so that an unknown
one is reported where it was written.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .. import hedges as fuzzy_hedges
from .. import model
from ._common import IRule, IVar, Source, Where

_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+|\n)
  | (?P<num>[+-]?(\d+(\.\d+)?|\.\d+)([eE][+-]?\d+)?(?![A-Za-z_]))
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z0-9_]+)*)
  | (?P<op>:=|\.\.|[():;,=\[\]*/^%+|-])
""", re.VERBOSE)


# FLL splits rules at white space and parentheses: a name is any other run of characters
_LOOSE_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+|\n)
  | (?P<num>[+-]?(\d+(\.\d+)?|\.\d+)([eE][+-]?\d+)?(?![^\s(),]))
  | (?P<op>[(),])
  | (?P<name>[^\s(),]+)
""", re.VERBOSE)


@dataclass(frozen=True)
class Token:
    kind: str  # name | num | op | eof
    text: str
    where: Where

    def is_(self, *words: str) -> bool:
        return self.kind == "name" and self.text.lower() in words


def tokenize(text: str, src: Source, line: int = 1, column: int = 1, loose: bool = False) -> list[Token]:
    """Tokens of `text` (comments already blanked out), positions counted from
    (line, column); `loose`: FLL's names (any run without white space or parentheses)."""
    tokens = []
    pos = 0
    pattern = _LOOSE_TOKEN if loose else _TOKEN
    while pos < len(text):
        m = pattern.match(text, pos)
        if m is None:
            src.error(f"{src.language}: unexpected character {text[pos]!r}", Where(line, column))
        kind = m.lastgroup
        value = m.group()
        if kind == "ws":
            if value == "\n":
                line, column = line + 1, 1
            else:
                column += len(value)
        else:
            tokens.append(Token(kind, value, Where(line, column, len(value))))
            column += len(value)
        pos = m.end()
    tokens.append(Token("eof", "", Where(line, column)))
    return tokens


def describe(token: Token) -> str:
    return "the end of the input" if token.kind == "eof" else f"'{token.text}'"


KEYWORDS = {"if", "then", "is", "not", "and", "or", "with"}
HEDGES = {"very", "somewhat", "extremely", "seldom", "any", "more_or_less", "rather", "slightly"}


class TokenCursor:
    """A position in a token list: the current token, and taking it (shared by the parsers)."""

    tokens: list[Token]
    pos: int

    @property
    def tok(self) -> Token:
        return self.tokens[self.pos]

    def next(self) -> Token:
        t = self.tokens[self.pos]
        self.pos += 1
        return t


class RuleParser(TokenCursor):
    """Parses one rule from tokens[pos:] (up to `stop`, a closing ';' in FCL)."""

    def __init__(self, tokens: list[Token], src: Source, variables: dict[str, IVar], what: str,
                 warn_left_to_right: bool = False):
        self.tokens = tokens
        self.pos = 0
        self.src = src
        self.vars = variables
        self.what = what  # e.g. "FCL rule 3"
        # FCL: jFuzzyLogic reads AND and OR at one precedence, left to right (its Fcl.g:
        # `condition : subcondition ((AND^|OR^) subcondition)*`); say where that differs
        self.warn_left_to_right = warn_left_to_right

    def expect_word(self, word: str, context: str) -> Token:
        if not self.tok.is_(word):
            self.src.error(f"{self.what}: expected '{word.upper()}' {context}, found {describe(self.tok)}",
                           self.tok.where)
        return self.next()

    def parse(self, end=("eof",)) -> IRule:
        start = self.tok.where
        self.names: dict = {}
        self.expect_word("if", "to start the rule")
        antecedent = self.disjunction()
        self.expect_word("then", "after the condition")
        conclusions = [self.consequent()]
        while self.tok.is_("and") or (self.tok.kind == "op" and self.tok.text == ","):
            self.next()
            conclusions.append(self.consequent())
        then, then_hedges = self._carried(conclusions)
        weight = 1.0
        if self.tok.is_("with"):
            self.next()
            t = self.next()
            if t.kind != "num":
                self.src.error(f"{self.what}: expected a weight after WITH, found {describe(t)}", t.where)
            weight = float(t.text)
        if self.tok.kind not in end and not (self.tok.kind == "op" and self.tok.text in end):
            self.src.error(f"{self.what}: unexpected {describe(self.tok)} after the rule", self.tok.where)
        return IRule(antecedent, then, weight, start, self.names, then_hedges)

    def _carried(self, conclusions):
        """fuzzylite applies a conclusion's hedges to the degree it then passes on
        to the conclusions after it (Consequent.modify), so `then a is very x and
        b is y` gives b very(degree) too; fuzzyc's hedges belong to their own
        conclusion, so each gets the hedges written before it as well."""
        then, then_hedges, carried = [], [], ()
        for name, term, own, where in conclusions:
            if carried:
                self.src.warn(f"{self.what}: fuzzylite applies the hedges of earlier conclusions to "
                              f"'{name}' too; imported as '{name} is {' '.join(own + carried)} {term}'", where)
            carried = own + carried
            then.append((name, term))
            if carried:
                then_hedges.append((name, carried))
        return then, then_hedges

    def disjunction(self) -> model.Expr:
        parts = [self.conjunction()]
        while self.tok.is_("or"):
            where = self.next().where
            parts.append(self.conjunction())
            if self.warn_left_to_right and isinstance(parts[-1], model.And) and self._bare_and:
                self.src.warn(f"{self.what}: AND after OR without parentheses; fuzzyc (and IEC 61131-7) binds AND "
                              "tighter, jFuzzyLogic reads AND and OR left to right, (a OR b) AND c; add "
                              "parentheses to say which", where)
        return parts[0] if len(parts) == 1 else model.Or(tuple(parts))

    def conjunction(self) -> model.Expr:
        parts = [self.negation()]
        while self.tok.is_("and"):
            self.next()
            parts.append(self.negation())
        self._bare_and = len(parts) > 1  # an AND written at this level (not inside parentheses)
        return parts[0] if len(parts) == 1 else model.And(tuple(parts))

    def negation(self) -> model.Expr:
        if self.tok.is_("not"):
            self.next()
            return model.Not(self.negation())
        if self.tok.kind == "op" and self.tok.text == "(":
            self.next()
            inner = self.disjunction()
            self.close()
            return inner
        return self.condition()

    def close(self) -> None:
        if not (self.tok.kind == "op" and self.tok.text == ")"):
            self.src.error(f"{self.what}: expected ')', found {describe(self.tok)}", self.tok.where)
        self.next()

    def _name(self, role: str) -> Token:
        t = self.next()
        if t.kind != "name" or t.text.lower() in KEYWORDS - {"not"}:
            self.src.error(f"{self.what}: expected {role}, found {describe(t)}", t.where)
        return t

    def _variable(self, kind: str | None) -> tuple[Token, IVar]:
        """A variable name; of the given kind unless None (a condition may read an output)."""
        t = self._name("a variable")
        var = self.vars.get(t.text)
        if var is None:
            self.src.error(f"{self.what}: unknown variable '{t.text}'", t.where,
                           f"the variables are {', '.join(self.vars)}")
        if kind is not None and var.kind != kind:
            self.src.error(f"{self.what}: '{t.text}' is an {var.kind} and cannot appear in a conclusion", t.where)
        return t, var

    def _hedges(self, var: IVar) -> tuple[str, ...]:
        """fuzzylite's hedges before a term: `is very somewhat far` (each followed by a name)."""
        found = []
        while (self.tok.kind == "name" and self.tok.text.lower() in HEDGES
               and self.tok.text not in {term.name for term in var.terms}):
            following = self.tokens[self.pos + 1]
            alone = following.kind != "name" or following.text.lower() in KEYWORDS
            if alone and self.tok.text.lower() == "any":  # `x is any`: true whatever x is
                found.append("any")
                self.next()
                break
            if alone:
                self.src.error(f"{self.what}: the hedge '{self.tok.text}' needs a term after it", self.tok.where)
            if self.tok.text.lower() not in fuzzy_hedges.HEDGES:
                self.src.error(f"{self.what}: the hedge '{self.tok.text}' is not supported by fuzzyc (its hedges "
                               f"are {', '.join(fuzzy_hedges.HEDGES)})", self.tok.where)
            found.append(self.tok.text.lower())
            self.next()
        return tuple(found)

    def _term(self, var: IVar) -> Token:
        t = self._name("a term")
        if t.text not in {term.name for term in var.terms}:
            self.src.error(f"{self.what}: '{var.name}' has no term '{t.text}'", t.where,
                           f"its terms are {' '.join(term.name for term in var.terms)}")
        return t

    def condition(self) -> model.Expr:
        vt, var = self._variable(None)
        self.expect_word("is", f"after '{vt.text}'")
        negated = False
        while self.tok.is_("not"):
            following = self.tokens[self.pos + 1]
            if following.kind != "name" or following.text.lower() in KEYWORDS - {"not"}:
                break  # 'not' is the term's name
            self.next()
            negated = not negated
        hedged = self._hedges(var)
        if hedged[-1:] == ("any",) and not (self.tok.kind == "name" and self.tok.text in {t.name for t in var.terms}):
            return model.Is(var.name, None, negated, hedged, output=var.kind == "output")
        tt = self._term(var)
        self.names[(var.name, tt.text)] = tt.where
        return model.Is(var.name, tt.text, negated, hedged, output=var.kind == "output")

    def consequent(self) -> tuple[str, str, tuple[str, ...], Where]:
        paren = self.tok.kind == "op" and self.tok.text == "("
        if paren:
            self.next()
        vt, var = self._variable("output")
        self.expect_word("is", f"after '{vt.text}'")
        if self.tok.is_("not"):
            self.src.error(f"{self.what}: a conclusion cannot be negated ('{vt.text} is not ...')", self.tok.where)
        hedged = self._hedges(var)
        if hedged[-1:] == ("any",) and not (self.tok.kind == "name" and self.tok.text in {t.name for t in var.terms}):
            self.src.error(f"{self.what}: a conclusion needs a term ('{vt.text} is any' concludes nothing)",
                           vt.where)
        tt = self._term(var)
        if paren:
            self.close()
        return var.name, tt.text, hedged, vt.where
