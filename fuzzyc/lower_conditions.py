"""A rule's condition in the shape the rules strategy evaluates (ir: strength): rows, or a program.

Rows are an OR of conjunctions of literals, one literal per input tested, `is any` folded
away and NOT pushed onto the literals by De Morgan where that is exact in the integers
(`_flattened`, `_dnf`); an input tested twice under `and = min` is one combined literal
(`_merge`, `_combined_terms`, `_combined_name`: ir: fuzzify, combined).  A condition that
does not flatten (`_NotFlat`) is evaluated as written, by its postfix program (`_program`).
Kept apart from the driver (`lower`), which makes the IR rules of these and chooses the
fuzzifiers of the combined literals.
"""

from __future__ import annotations

from . import ir, model, norms


class _NotFlat(Exception):
    """A condition that does not flatten into rows (an OR of conjunctions); it is
    evaluated as an expression instead (ir: strength, condition)."""


# dual pairs whose integer folds (ir: strength) are not each other's duals, so that De Morgan
# does not flatten them exactly: the nilpotent minimum tests a + b > ONE strictly, the nilpotent
# maximum takes a sum within four Q15 steps of 1 as 1 (for the degrees' rounding).  Flattened,
# `not (a or b)` at a + b = 1 fired 0.5 (the strict AND of the complements of floor-rounded
# degrees) where the reference takes 0: tests/data/jfuzzylogic/demorgan.fcl 4.19% of the range
# off; evaluated as written (an expression) 0.090%, on the whole raw grid
_NOT_DUAL_IN_INTEGERS = ("nilpotent_minimum",)


def _flattened(expr: model.Expr, inf: model.Inference) -> list[dict[str, tuple[str, bool]]] | model.Expr:
    """The condition with its constants folded away (`_without_constants`: `not (a is any
    and b is lo)` is `b is not lo`) as _dnf's OR of conjunctions (rows), or, where it does
    not flatten, as itself, which the controller evaluates as an expression (ir: strength,
    condition)."""
    simple = _without_constants(expr)
    if isinstance(simple, bool):  # always true: one row testing nothing; never: no row
        return [{}] if simple else []
    try:
        return _dnf(simple, False, inf)
    except _NotFlat:
        return simple


def _without_constants(expr: model.Expr) -> model.Expr | bool:
    """The expression with `is any` (1) and `is not any` (0) folded away, or True or False
    where nothing else is left: 1 is every t-norm's identity and every s-norm's absorbing
    element, 0 the other way round (norms: T(1, b) = b, S(1, b) = 1, T(0, b) = 0, S(0, b)
    = b), and NOT swaps them; exact, as the reference engine's values of these."""
    if isinstance(expr, model.Is):
        return expr if expr.term is not None else not expr.negated
    if isinstance(expr, model.Not):
        inner = _without_constants(expr.operand)
        return (not inner) if isinstance(inner, bool) else model.Not(inner)
    is_and = isinstance(expr, model.And)
    kept = []
    for operand in map(_without_constants, expr.operands):
        if isinstance(operand, bool):
            if operand != is_and:  # AND of 0, OR of 1
                return operand
            continue
        kept.append(operand)
    if not kept:
        return is_and
    return kept[0] if len(kept) == 1 else type(expr)(tuple(kept))


def _dnf(expr: model.Expr, negate: bool, inf: model.Inference) -> list[dict[str, tuple[str, bool]]]:
    """The antecedent as an OR of conjunctions of literals {input: (term, negated)}: NOT
    pushed onto the literals by De Morgan where the OR is the AND's dual (`norms.DUALS`:
    exact with NOT = 1 - x) in the integers too, an AND of ORs distributed where the OR is max.
    `is any` is folded away before (_flattened)."""
    if isinstance(expr, model.Is):  # hedged conditions test terms of their own by now (lower._hedged_terms)
        return [{expr.variable: (expr.term, expr.negated != negate)}]
    if isinstance(expr, model.Not):
        return _dnf(expr.operand, not negate, inf)
    is_and = isinstance(expr, model.And) != negate  # De Morgan
    if negate and (norms.DUALS.get(inf.and_) != inf.or_ or inf.and_ in _NOT_DUAL_IN_INTEGERS):
        raise _NotFlat(f"'not' of a compound condition needs the OR dual to 'and = {inf.and_}' (De Morgan)")
    parts = [_dnf(o, negate, inf) for o in expr.operands]
    if is_and:
        result = [{}]
        for alternatives in parts:
            if len(alternatives) > 1 and inf.or_ != "max":
                raise _NotFlat("'or' inside 'and' needs 'or = max' (distributivity)")
            result = [_merge(a, b, inf) for a in result for b in alternatives]
        return result
    return [conj for alternatives in parts for conj in alternatives]


def _merge(a: dict, b: dict, inf: model.Inference) -> dict:
    """The conjunction of two conjunctions.  Under 'and = min' an input tested more
    than once gets one combined literal ((literals...), False), whose degree is the
    min of theirs (ir: fuzzify, combined; the same test twice is one test, min(d, d) =
    d); under the other ANDs the condition does not flatten (d d under a product, and so
    on: it is evaluated as an expression, ir: strength, condition)."""
    merged = dict(a)
    for name, literal in b.items():
        if name in a and a[name] != literal:
            if inf.and_ != "min":
                raise _NotFlat(f"a condition tests input '{name}' twice (one literal under 'and = min' only)")
            parts = _literals(a[name]) + tuple(p for p in _literals(literal) if p not in _literals(a[name]))
            merged[name] = (parts, False)
        elif name in a and inf.and_ != "min":
            raise _NotFlat(f"a condition tests input '{name}' twice (one literal under 'and = min' only)")
        else:
            merged[name] = literal
    return merged


def _literals(literal: tuple) -> tuple[tuple[str, bool], ...]:
    """The (term, negated) literals of a conjunction's literal on one input, combined or not."""
    return literal[0] if isinstance(literal[0], tuple) else (literal,)


def _combined_name(parts: tuple[tuple[str, bool], ...]) -> str:
    return " and ".join(("not " if negated else "") + term for term, negated in parts)


def _combined_terms(conjunctions: list) -> dict[str, list[tuple[tuple[str, bool], ...]]]:
    """Per input, the combined literals the rules' conjunctions (per rule, _dnf's, or an
    expression: none) take, in rule order."""
    found: dict[str, list[tuple[tuple[str, bool], ...]]] = {}
    for alternatives in conjunctions:
        for conj in alternatives if isinstance(alternatives, list) else ():
            for name, literal in conj.items():
                if isinstance(literal[0], tuple) and literal[0] not in found.setdefault(name, []):
                    found[name].append(literal[0])
    return {name: combos for name, combos in found.items() if combos}


def _program(expr: model.Expr, column: dict[str, int], inputs: tuple[ir.Input, ...],
             negate: bool = False) -> list[int]:
    """The postfix program of a condition (ir: strength, condition), in the order the
    condition names its operands (the reference engine's left fold); a NOT of a literal
    or of a NOT is folded into the literal (1 - (1 - x) = x exactly)."""
    if isinstance(expr, model.Is):
        i = column[expr.variable]
        negated = ir.NEGATED if expr.negated != negate else 0
        return [(i << 8) | inputs[i].terms.index(expr.term) | negated]
    if isinstance(expr, model.Not):
        return _program(expr.operand, column, inputs, not negate)
    operator = ir.COND_AND if isinstance(expr, model.And) else ir.COND_OR
    code = _program(expr.operands[0], column, inputs)
    for operand in expr.operands[1:]:
        code += _program(operand, column, inputs) + [operator]
    return code + [ir.COND_NOT] if negate else code
