"""What was written in a .fuzzy file, before any name is resolved.

Frozen dataclasses, every node with the `Span` it came from, so that the
checker can point at the exact place of a mistake.  Names are still strings
here; `check` turns this into the `model`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .diagnostics import Span


@dataclass(frozen=True)
class Name:
    text: str
    span: Span


@dataclass(frozen=True)
class Number:
    value: float
    span: Span


@dataclass(frozen=True)
class TermDecl:
    name: Name
    description: str | None
    shape: Name
    params: tuple[Number, ...]
    span: Span
    coefficients: tuple[tuple[Name, Number], ...] = ()  # linear(NAME = c, ...): per input
    formulas: tuple[Name, ...] = ()  # function("...") / formula("..."): the text inside the quotes


@dataclass(frozen=True)
class Peak:
    name: Name
    at: Number


@dataclass(frozen=True)
class PartitionDecl:
    """`partition A@p0 B@p1 ...`: a strong partition given by its term peaks."""

    peaks: tuple[Peak, ...]
    span: Span


@dataclass(frozen=True)
class BSplineDecl:
    """`bspline order K [knots(...)] NAME...`: the basis functions of a B-spline."""

    order: Number
    knots: tuple[Number, ...] | None
    names: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class VariableDecl:
    kind: str  # "input" or "output"
    name: Name
    lo: Number
    hi: Number
    unit: str | None
    description: str | None
    terms: tuple[TermDecl, ...]
    partitions: tuple[PartitionDecl | BSplineDecl, ...]
    defaults: tuple[Number, ...]
    steps: tuple[Number, ...]
    span: Span
    settings: tuple["Setting", ...] = ()  # an output's own inference settings


@dataclass(frozen=True)
class Setting:
    key: Name
    value: Name


@dataclass(frozen=True)
class InferenceDecl:
    settings: tuple[Setting, ...]
    span: Span


# Antecedent expressions -----------------------------------------------------


@dataclass(frozen=True)
class IsTerm:
    variable: Name
    term: Name | None  # None: `d is any` (the hedges end in `any`)
    negated: bool
    span: Span
    hedges: tuple[Name, ...] = ()  # `d is very far`: the words between `is [not]` and the term


@dataclass(frozen=True)
class Not:
    operand: "Expr"
    span: Span


@dataclass(frozen=True)
class AllOf:
    operands: tuple["Expr", ...]
    span: Span


@dataclass(frozen=True)
class AnyOf:
    operands: tuple["Expr", ...]
    span: Span


Expr = IsTerm | Not | AllOf | AnyOf


@dataclass(frozen=True)
class Consequent:
    variable: Name
    term: Name
    hedges: tuple[Name, ...] = ()  # `Tip is very high`: applied to the rule's degree for this output


@dataclass(frozen=True)
class RuleDecl:
    description: str | None
    antecedent: Expr
    consequents: tuple[Consequent, ...]
    weight: Number | None
    span: Span


# Tables -----------------------------------------------------------------------

DONT_CARE = "-"


@dataclass(frozen=True)
class Cell:
    """One cell of a table line; its text is a term name or `-`."""

    text: str
    span: Span


@dataclass(frozen=True)
class Row:
    inputs: tuple[Cell, ...]
    outputs: tuple[Cell, ...]
    label: str | None  # the group label above it, if any
    span: Span


@dataclass(frozen=True)
class TableDecl:
    description: str | None
    header: Row
    rows: tuple[Row, ...]
    span: Span


@dataclass(frozen=True)
class RuleBaseDecl:
    name: Name
    description: str | None
    variables: tuple[VariableDecl, ...]
    inferences: tuple[InferenceDecl, ...]
    rules: tuple[RuleDecl | TableDecl, ...]  # in source order
    span: Span


# Controllers ------------------------------------------------------------------


@dataclass(frozen=True)
class Ref:
    """`RB.VAR` (a rule base's variable) or `NAME` (a controller input or output)."""

    scope: Name | None
    name: Name
    span: Span


@dataclass(frozen=True)
class Call:
    function: Name
    arguments: tuple["Value", ...]
    options: tuple[tuple[Name, Number], ...]
    span: Span


Value = Ref | Call


@dataclass(frozen=True)
class Use:
    rulebase: Name
    alias: Name | None


@dataclass(frozen=True)
class Binding:
    kind: str  # "output"; "input" is an error the checker reports
    names: tuple[Name, ...]
    value: Value
    span: Span


@dataclass(frozen=True)
class ControllerDecl:
    name: Name
    description: str | None
    uses: tuple[Use, ...]
    variables: tuple[VariableDecl, ...]
    bindings: tuple[Binding, ...]
    span: Span


@dataclass(frozen=True)
class Import:
    path: str
    span: Span


@dataclass(frozen=True)
class File:
    path: str
    rulebases: tuple[RuleBaseDecl, ...]
    imports: tuple[Import, ...] = ()
    controllers: tuple[ControllerDecl, ...] = ()
