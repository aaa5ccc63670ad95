"""Formulas of fuzzylite's `Function` term: parse, evaluate with numpy, print.

A formula is arithmetic over named variables, nothing else: it is parsed by
`grammars/expression.lark` into a tree of `Num`, `Var` and `Apply` nodes, never
handed to `eval`.  It means what pyfuzzylite 8 makes of it (its `Function`
and `FunctionFactory`), with the same numpy functions:

- operators, loosest first: `or`, `and`; `+ -`; `* / %`; `^` (also `**`,
  right-associative) beside the prefix `.-` and `.+`; the prefix `~`
  (negate) and `!` (logical not).  So `.-2^2` is -4, `~2^2` is 4, `2^3^2` is 512;
- functions: gt ge eq neq le lt min max pow atan2 fmod (two arguments), abs
  fabs acos acosh asin asinh atan atanh ceil cos cosh exp floor log log10
  log1p round sin sinh sqrt tan tanh (one), and the constant pi (or pi()).

Beyond fuzzylite, which rejects them, `-` and `+` may be written as prefixes
(`-x^2` is `.-x^2`) and `1e-3` is a number.  Every result is float64: where
pyfuzzylite keeps numpy booleans, `ge(x, 0) + le(x, 1)` is 2 here but True
there, and `~!x` works.  pyfuzzylite's other quirks are not taken up:
functions without parentheses (`sin x`), `inf` and `nan` as numbers, and
unchecked argument counts (it reads `sin(2, -1)` as sin(1)).  `.text` prints
what pyfuzzylite reads back the same: prefix minus as `~`, no `e-` numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial

import numpy as np
from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput

from .diagnostics import did_you_mean
from .resources import data_dir

_same = partial(np.isclose, rtol=0, atol=0, equal_nan=True)  # fuzzylite's Op.eq: NaN == NaN

# name -> (number of arguments, function); fuzzylite's min and max are the
# builtins, which keep the first argument unless the second is strictly better
_FUNCTIONS = {
    "pi": (0, lambda: np.pi),
    **{name: (1, f) for name, f in dict(
        abs=np.fabs, fabs=np.fabs, acos=np.arccos, acosh=np.arccosh, asin=np.arcsin,
        asinh=np.arcsinh, atan=np.arctan, atanh=np.arctanh, ceil=np.ceil, cos=np.cos,
        cosh=np.cosh, exp=np.exp, floor=np.floor, log=np.log, log10=np.log10, log1p=np.log1p,
        round=np.round, sin=np.sin, sinh=np.sinh, sqrt=np.sqrt, tan=np.tan, tanh=np.tanh,
    ).items()},
    **{name: (2, f) for name, f in dict(
        gt=np.greater, lt=np.less, eq=_same, neq=lambda a, b: ~_same(a, b),
        ge=lambda a, b: (a >= b) | _same(a, b), le=lambda a, b: (a <= b) | _same(a, b),
        min=lambda a, b: np.where(b < a, b, a), max=lambda a, b: np.where(b > a, b, a),
        pow=np.float_power, atan2=np.arctan2, fmod=np.fmod,
    ).items()},
}
_OPERATORS = {
    "or": np.logical_or, "and": np.logical_and, "+": np.add, "-": np.subtract,
    "*": np.multiply, "/": np.true_divide, "%": np.remainder, "^": np.float_power,
    "~": np.negative, "!": np.logical_not,
}
# how tightly each operator binds, loosest first, for printing parentheses
_LEVEL = {"or": 1, "and": 2, "+": 3, "-": 3, "*": 4, "/": 4, "%": 4, "^": 5, "~": 6, "!": 6}
_ATOM = 7


class ExpressionError(Exception):
    """A formula that cannot be read; `column` is the 0-based offset of the problem."""

    def __init__(self, message: str, column: int):
        super().__init__(f"column {column}: {message}")
        self.message = message
        self.column = column


class Expression:
    """A parsed formula, compared by its structure: a `Num`, `Var` or `Apply`."""

    level = _ATOM
    variables: frozenset[str] = frozenset()  # the names it reads
    text: str  # canonical: parses back equal, and pyfuzzylite reads it alike

    def renamed(self, names: dict[str, str]) -> "Expression":
        """The same formula with variables renamed (an importer's valid names)."""
        if isinstance(self, Var):
            return Var(names.get(self.name, self.name))
        if isinstance(self, Apply):
            return Apply(self.op, tuple(arg.renamed(names) for arg in self.args))
        return self

    def evaluate(self, values: dict[str, float | np.ndarray]) -> np.ndarray:
        """The value, broadcast over the values given; KeyError for a missing one.
        0/0, log(0) and the like give nan and inf silently, as in pyfuzzylite."""
        with np.errstate(all="ignore"):
            return self._evaluate(values)


@dataclass(frozen=True)
class Num(Expression):
    value: float  # never negative: minus is an operator

    @property
    def text(self) -> str:
        # fuzzylite would split 1e-05 and 1e+16 at the sign
        shortest = repr(self.value)
        if "e+" in shortest:
            return shortest.replace("e+", "e")
        return np.format_float_positional(self.value, trim="-")

    def _evaluate(self, values) -> np.ndarray:
        return np.asarray(self.value, dtype=np.float64)


@dataclass(frozen=True)
class Var(Expression):
    name: str

    @property
    def variables(self) -> frozenset[str]:
        return frozenset({self.name})

    @property
    def text(self) -> str:
        return self.name

    def _evaluate(self, values) -> np.ndarray:
        return np.asarray(values[self.name], dtype=np.float64)


@dataclass(frozen=True)
class Apply(Expression):
    """An operator (`op` in _OPERATORS) or a function (in _FUNCTIONS) applied to `args`."""

    op: str
    args: tuple[Expression, ...]

    @property
    def level(self) -> int:
        return _LEVEL.get(self.op, _ATOM)

    @property
    def variables(self) -> frozenset[str]:
        return frozenset().union(*(arg.variables for arg in self.args))

    @property
    def text(self) -> str:
        if self.op in _FUNCTIONS:
            inner = ", ".join(arg.text for arg in self.args)
            return f"{self.op}({inner})" if self.args else self.op
        if len(self.args) == 1:
            return self.op + _wrap(self.args[0], _ATOM - 1)
        level = _LEVEL[self.op]
        # left-associative operators need a tighter right operand, ^ a tighter left one
        left, right = (level + 1, level) if self.op == "^" else (level, level + 1)
        return f"{_wrap(self.args[0], left)} {self.op} {_wrap(self.args[1], right)}"

    def _evaluate(self, values) -> np.ndarray:
        function = _FUNCTIONS[self.op][1] if self.op in _FUNCTIONS else _OPERATORS[self.op]
        # float64 throughout: numpy booleans would make True + True True
        return np.asarray(function(*(arg._evaluate(values) for arg in self.args)), np.float64)


def affine(formula: Expression) -> tuple[float, dict[str, float]] | None:
    """(constant, {name: coefficient}) when the formula is a constant plus a sum of
    coefficients times variables (`(WTV * 0.6) + 1.2 + OW * 0.6`, `-x / 4`), else
    None: a Takagi-Sugeno formula of that form is a linear term, which the rules
    strategy compiles, where any other formula takes a control surface."""
    if not formula.variables:
        value = float(formula.evaluate({}))
        return (value, {}) if np.isfinite(value) else None
    if isinstance(formula, Var):
        return 0.0, {formula.name: 1.0}
    if not isinstance(formula, Apply) or formula.op not in ("+", "-", "~", "*", "/"):
        return None
    parts = [affine(arg) for arg in formula.args]
    if any(part is None for part in parts):
        return None
    if formula.op == "~":
        return _scaled(parts[0], -1.0)
    left, right = parts
    if formula.op in ("+", "-"):
        sign = 1.0 if formula.op == "+" else -1.0
        names = left[1].keys() | right[1].keys()
        return left[0] + sign * right[0], {n: left[1].get(n, 0.0) + sign * right[1].get(n, 0.0) for n in names}
    if formula.op == "*" and not (left[1] and right[1]):  # one side a constant
        return _scaled(right, left[0]) if not left[1] else _scaled(left, right[0])
    if formula.op == "/" and not right[1] and right[0] != 0.0:
        return _scaled(left, 1.0 / right[0])
    return None


def _scaled(part: tuple[float, dict[str, float]], factor: float) -> tuple[float, dict[str, float]]:
    return part[0] * factor, {n: c * factor for n, c in part[1].items()}


def _wrap(node: Expression, level: int) -> str:
    return node.text if node.level >= level else f"({node.text})"


MAX_DEPTH = 100  # nesting of operators and calls: the tree is walked recursively


def parse(text: str) -> Expression:
    """Read a formula; raises `ExpressionError`.  Variable names are not checked."""
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as error:
        raise _syntax_error(error, text) from None
    level, depth = [tree], 0
    while level:
        depth += 1
        if depth > MAX_DEPTH:
            raise ExpressionError(f"the formula nests deeper than {MAX_DEPTH} operators", 0)
        level = [arg for node in level if isinstance(node, Apply) for arg in node.args]
    return tree


@v_args(inline=True)
class _ToTree(Transformer):
    """One method per grammar alias; run by the parser as it reduces."""

    def number(self, token: Token) -> Num:
        value = float(token)
        if not np.isfinite(value):
            raise ExpressionError(f"the number {token} is too large", token.start_pos)
        return Num(value)

    def name(self, token: Token) -> Expression:
        if token.lower() in ("inf", "infinity", "nan"):
            message = f"'{token}' is a number to fuzzylite, not a name"
            raise ExpressionError(message, token.start_pos)
        if token == "pi":
            return Apply("pi", ())
        if token in _FUNCTIONS:
            raise ExpressionError(f"'{token}' is a function: write {token}(...)", token.start_pos)
        return Var(str(token))

    def call(self, token: Token, *args: Expression) -> Apply:
        if token not in _FUNCTIONS:
            hint = did_you_mean(token, _FUNCTIONS)
            message = f"unknown function '{token}'" + (f"; {hint}" if hint else "")
            raise ExpressionError(message, token.start_pos)
        arity = _FUNCTIONS[token][0]
        if len(args) != arity:
            message = f"{token}() takes {arity} argument{'s' * (arity != 1)}, not {len(args)}"
            raise ExpressionError(message, token.start_pos)
        return Apply(str(token), args)

    def binary(self, left: Expression, op: Token, right: Expression) -> Apply:
        return Apply("^" if op == "**" else str(op), (left, right))

    def prefix(self, op: Token, operand: Expression) -> Expression:
        # -, .- and ~ all negate; they differ only in how tightly they bind
        return operand if op in ("+", ".+") else Apply("!" if op == "!" else "~", (operand,))


@lru_cache(maxsize=1)
def _parser() -> Lark:
    path = data_dir("grammars") / "expression.lark"
    return Lark.open(str(path), parser="lalr", lexer="basic", transformer=_ToTree())


_HINTS = {"&": "; write 'and'", "|": "; write 'or'",
          **dict.fromkeys("=<>", "; comparisons are functions: eq(a, b), neq, lt, le, gt, ge")}


def _syntax_error(error: UnexpectedInput, text: str) -> ExpressionError:
    if isinstance(error, UnexpectedCharacters):
        char = text[error.pos_in_stream]
        return ExpressionError(f"unexpected character {char!r}{_HINTS.get(char, '')}",
                               error.pos_in_stream)
    token = error.token
    at_end = token.type == "$END"
    found = "end of formula" if at_end else f"'{token}'"
    column = len(text.rstrip()) if at_end else token.start_pos
    if "NUMBER" in error.expected:
        expected = "a number, a name or '('"
    else:  # lark's LALR tables also offer ')' and ',' outside parentheses
        inside = text.count("(", 0, column) > text.count(")", 0, column)
        expected = "an operator, ',' or ')'" if inside else "an operator or the end"
    return ExpressionError(f"unexpected {found}: expected {expected}", column)
