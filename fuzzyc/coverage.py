"""Term-grid coverage: which crisp combinations of input terms the rules cover.

A *combination* picks one term per input; a rule covers it when its antecedent
is true with every input crisply equal to the picked term (don't-care inputs
match anything).  The report says how much of the grid is covered, lists the
uncovered combinations compressed into patterns with '-' (so 882 holes read as
a dozen lines), says what the controller does there (evaluated with the
reference engine at the combination's prototype point: each input at its term's
peak), and lists pairs of rules that cover a common combination but conclude
differently: where they overlap, the output is a compromise of both.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from . import model
from .reference import ReferenceEngine

_MAX_GRID = 1 << 20  # combinations enumerated at most


@dataclass(frozen=True)
class Overlap:
    first: model.Rule
    second: model.Rule
    shared: int  # combinations covered by both
    example: tuple[str, ...]  # one of them, a term name per input


@dataclass(frozen=True)
class Coverage:
    rulebase: model.RuleBase
    total: int
    covered: int
    uncovered: tuple[tuple[str | None, ...], ...]  # patterns; None is '-'
    uncovered_count: int
    silent: int  # uncovered combinations where no rule fires at the prototype point
    overlaps: tuple[Overlap, ...]

    @property
    def fraction(self) -> float:
        return self.covered / self.total if self.total else 1.0


def _truth(expr: model.Expr, combos: np.ndarray, columns: dict[str, int], rb: model.RuleBase) -> np.ndarray:
    """Crisp truth of an antecedent for each combination (rows of term indices)."""
    if isinstance(expr, model.Is):
        if "any" in expr.hedges:  # true everywhere; the other hedges keep where a term is non-zero
            hit = np.ones(len(combos), dtype=bool)
        elif expr.output:  # where a rule concluding that term is true (the checker rules out loops)
            hit = np.zeros(len(combos), dtype=bool)
            for rule in rb.rules:
                if rule.consequents.get(expr.variable) == expr.term:
                    hit |= _truth(rule.antecedent, combos, columns, rb)
        else:
            hit = combos[:, columns[expr.variable]] == rb.input(expr.variable).term_index(expr.term)
        return ~hit if expr.negated else hit
    if isinstance(expr, model.Not):
        return ~_truth(expr.operand, combos, columns, rb)
    if not expr.operands:
        return np.ones(len(combos), dtype=bool)
    parts = [_truth(o, combos, columns, rb) for o in expr.operands]
    return np.logical_and.reduce(parts) if isinstance(expr, model.And) else np.logical_or.reduce(parts)


def analyse(rb: model.RuleBase) -> Coverage | None:
    """The coverage of a rule base, or None when its grid is too large to enumerate."""
    sizes = [max(1, len(v.terms)) for v in rb.inputs]  # an input without terms (linear terms weigh it): one cell
    total = int(np.prod(sizes))
    if total > _MAX_GRID:
        return None
    combos = np.array(list(product(*(range(s) for s in sizes))), dtype=np.int32).reshape(total, len(sizes))
    columns = {v.name: i for i, v in enumerate(rb.inputs)}
    cover = np.stack([_truth(r.antecedent, combos, columns, rb) for r in rb.rules]) if rb.rules \
        else np.zeros((0, total), dtype=bool)
    hit = cover.any(axis=0)
    holes = combos[~hit]
    silent = 0
    if len(holes):
        peaks = np.array([[_cell_point(rb.inputs[i], k) for i, k in enumerate(row)] for row in holes])
        silent = int((ReferenceEngine(rb).firing(peaks).max(axis=1, initial=0.0) == 0).sum())
    return Coverage(
        rulebase=rb, total=total, covered=int(hit.sum()),
        uncovered=tuple(_names(rb, p) for p in compress([tuple(h) for h in holes], sizes)),
        uncovered_count=len(holes), silent=silent, overlaps=tuple(_overlaps(rb, cover, combos)),
    )


def _overlaps(rb: model.RuleBase, cover: np.ndarray, combos: np.ndarray):
    for i, j in zip(*np.triu_indices(len(rb.rules), k=1)):
        a, b = rb.rules[i], rb.rules[j]
        if not a.concludes_otherwise(b):
            continue
        both = cover[i] & cover[j]
        if both.any():
            example = combos[np.argmax(both)]
            yield Overlap(a, b, int(both.sum()),
                          tuple(v.terms[k].name if v.terms else "-" for v, k in zip(rb.inputs, example)))


def _cell_point(var: model.Variable, k: int) -> float:
    """The prototype point of term k of an input (the middle of an input without terms)."""
    return var.terms[k].peak if var.terms else (var.lo + var.hi) / 2


def compress(cells: list[tuple[int, ...]], sizes: list[int]) -> list[tuple[int | None, ...]]:
    """Merge combinations into patterns: a position becomes None ('-') where a
    group of patterns differing only there spans all of that input's terms."""
    patterns = set(cells)
    for position, size in enumerate(sizes):
        groups: dict[tuple, set] = {}
        for p in patterns:
            groups.setdefault(p[:position] + p[position + 1:], set()).add(p[position])
        merged = set()
        for rest, values in groups.items():
            if len(values) == size or None in values:
                merged.add(rest[:position] + (None,) + rest[position:])
            else:
                merged.update(rest[:position] + (v,) + rest[position:] for v in values)
        patterns = merged
    return sorted(patterns, key=lambda p: tuple(-1 if v is None else v for v in p))


def _names(rb: model.RuleBase, pattern) -> tuple[str | None, ...]:
    return tuple(None if k is None or not v.terms else v.terms[k].name for v, k in zip(rb.inputs, pattern))


def render(report: Coverage, limit: int = 30) -> str:
    rb = report.rulebase
    grid = "x".join(str(max(1, len(v.terms))) for v in rb.inputs)
    lines = [
        f"rule base {rb.name}: {len(rb.rules)} rules over a term grid of {grid} = {report.total} combinations",
        f"  covered: {report.covered} of {report.total} ({100 * report.fraction:.1f}%)",
    ]
    if report.uncovered_count:
        lines.append(f"  uncovered: {report.uncovered_count} combinations, as {len(report.uncovered)} patterns:")
        width = [max(len(v.name), 4) for v in rb.inputs]
        lines.append("    " + " ".join(v.name.ljust(w) for v, w in zip(rb.inputs, width)).rstrip())
        for pattern in report.uncovered[:limit]:
            lines.append("    " + " ".join((t or "-").ljust(w) for t, w in zip(pattern, width)).rstrip())
        if len(report.uncovered) > limit:
            more = len(report.uncovered) - limit
            lines.append(f"    ... and {more} more pattern{'s' * (more != 1)}")
        defaults = ", ".join(f"{v.name} = {v.fallback:g}" for v in rb.outputs)
        lines.append(
            f"  at the prototype points of {report.silent} of the {report.uncovered_count} uncovered "
            f"combinations no rule fires, so each output takes its default ({defaults})"
        )
        if report.silent < report.uncovered_count:
            lines.append(
                f"  at the other {report.uncovered_count - report.silent}, rules of overlapping terms "
                "fire and decide the outputs"
            )
    if report.overlaps:
        lines.append(f"  overlapping rules with different consequents: {len(report.overlaps)} pair{'s' * (len(report.overlaps) != 1)}")
        for o in report.overlaps[:limit]:
            example = " ".join(f"{v.name}={t}" for v, t in zip(rb.inputs, o.example))
            lines.append(f"    lines {o.first.line} and {o.second.line} share {o.shared} "
                         f"combination{'s' * (o.shared != 1)}, e.g. {example}")
        if len(report.overlaps) > limit:
            more = len(report.overlaps) - limit
            lines.append(f"    ... and {more} more pair{'s' * (more != 1)}")
    else:
        lines.append("  no overlapping rules with different consequents")
    return "\n".join(lines)
