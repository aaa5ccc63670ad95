"""What the FCL and FLL exporters share."""

from __future__ import annotations

from dataclasses import replace

from .. import model
from ..diagnostics import ERROR, CompileError, Diagnostic, Span


def export_error(rb: model.RuleBase, line: int, message: str):
    """A CompileError at a line of the rule base's .fuzzy source (never returns)."""
    path = rb.source_path or "<model>"
    raise CompileError([Diagnostic(ERROR, f"cannot export: {message}", Span(path, line, 1) if line else Span(path, 0, 0))])


def resolve_rulebase(obj, name: str | None = None) -> model.RuleBase:
    if isinstance(obj, model.RuleBase):
        return obj
    if isinstance(obj, model.Program):
        if name is None and len(obj.rulebases) != 1:
            raise CompileError([Diagnostic(
                ERROR, f"cannot export: {obj.path} has {len(obj.rulebases)} rule bases; name one "
                       f"({', '.join(rb.name for rb in obj.rulebases) or 'and controllers are not exported'})",
                Span(obj.path, 0, 0))])
        try:
            return obj.rulebase(name)
        except KeyError:
            raise CompileError([Diagnostic(ERROR, f"cannot export: {obj.path} has no rule base '{name}'",
                                           Span(obj.path, 0, 0))]) from None
    raise TypeError(f"expected a fuzzyc Program or RuleBase, not {type(obj).__name__}")


Conclusion = tuple[str, tuple[str, ...], str]  # (output, hedges as fuzzylite is to read them, term)


def exported_rules(rb: model.RuleBase) -> list[tuple[model.Rule, list[Conclusion]]]:
    """The rules as fuzzylite fires them: in order, except that a rule reading an
    output comes after the rules concluding it (fuzzylite reads the degrees given
    so far); each with its conclusions.  fuzzylite applies a conclusion's hedges to
    the degree it passes on to the conclusions after it, so each is written with
    the hedges it adds to those before; where a conclusion's hedges do not extend
    the ones before it, the rule becomes one rule per conclusion."""
    pending, ordered = list(rb.rules), []
    while pending:
        concluding = {o for r in pending for o, _ in r.then}
        ready = next((r for r in pending
                      if not any(a.output and a.variable in concluding for a in model.expr_atoms(r.antecedent))),
                     pending[0])  # the checker rules out loops, so one is always ready
        pending.remove(ready)
        ordered.append(ready)
    result = []
    for r in ordered:
        carried: tuple[str, ...] = ()
        together: list[Conclusion] | None = []
        for o, t in r.then:
            own = r.hedges_for(o)
            if own[len(own) - len(carried):] != carried:
                together = None
                break
            together.append((o, own[:len(own) - len(carried)], t))
            carried = own
        if together is None:
            result.extend((r, [(o, r.hedges_for(o), t)]) for o, t in r.then)
        else:
            result.append((r, together))
    return result


def conclusion_words(conclusion: Conclusion, is_: str) -> str:
    output, hedges, term = conclusion
    return " ".join((output, is_) + hedges + (term,))


def expr_words(expr: model.Expr, is_: str, not_: str, and_: str, or_: str, top: bool = True) -> str:
    """The expression in FCL/FLL words, parenthesised where needed."""
    if isinstance(expr, model.Is):
        words = [not_] * expr.negated + list(expr.hedges) + [expr.term] * (expr.term is not None)
        return f"{expr.variable} {is_} {' '.join(words)}"
    if isinstance(expr, model.Not):
        return f"{not_} ({expr_words(expr.operand, is_, not_, and_, or_)})"
    word = f" {and_} " if isinstance(expr, model.And) else f" {or_} "
    text = word.join(expr_words(o, is_, not_, and_, or_, top=False) for o in expr.operands)
    return text if top else f"({text})"


def push_not(expr: model.Expr, negate: bool = False) -> model.Expr:
    """The expression with NOT only on literals (De Morgan).  Exact for the dual
    pairs (norms.DUALS) with NOT = 1 - x: 1 - max(a, b) = min(1 - a, 1 - b),
    1 - (a + b - ab) = (1 - a)(1 - b), and so on."""
    if isinstance(expr, model.Is):
        return replace(expr, negated=expr.negated != negate)
    if isinstance(expr, model.Not):
        return push_not(expr.operand, not negate)
    operands = tuple(push_not(o, negate) for o in expr.operands)
    cls = (model.Or if negate else model.And) if isinstance(expr, model.And) else (model.And if negate else model.Or)
    flat = []
    for o in operands:  # a and (b and c) is a and b and c
        flat.extend(o.operands if isinstance(o, cls) else (o,))
    return cls(tuple(flat))


def has_not(expr: model.Expr) -> bool:
    if isinstance(expr, model.Not):
        return True
    if isinstance(expr, model.Is):
        return False
    return any(has_not(o) for o in expr.operands)
