"""The parser: source text -> AST, with spans; and its syntax errors."""

from __future__ import annotations

import pytest

import fuzzyc
from fuzzyc import ast
from fuzzyc.syntax import parse

PATH = "t.fuzzy"


def loc(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    """1-based (line, column) of the nth occurrence of needle in text."""
    start = -1
    for _ in range(nth + 1):
        start = text.index(needle, start + 1)
    return text.count("\n", 0, start) + 1, start - (text.rfind("\n", 0, start) + 1) + 1


def one_rulebase(text: str) -> ast.RuleBaseDecl:
    file = parse(text, PATH)
    assert file.path == PATH
    assert len(file.rulebases) == 1
    return file.rulebases[0]


def syntax_error(text: str) -> fuzzyc.Diagnostic:
    with pytest.raises(fuzzyc.CompileError) as info:
        parse(text, PATH)
    assert len(info.value.diagnostics) == 1
    diag = info.value.diagnostics[0]
    assert diag.severity == "error"
    return diag


# ----------------------------------------------------------------- variables

VARIABLES = """\
rulebase pt "path tracking" {
    input d -1e1 .. 2.5 mm/s "distance" {
        partition N@-10 Z@0 P@2.5
    }
    output Speed 0 .. 100 % {
        term LOW "slow" = triangle(0, 25, 50)
        term HIGH = trapezoid(25, 50.5, 100, 100)
        term STOP = singleton(0)
        default 0.5
    }
    output flag 0 .. 1 { term on = singleton(1) }
}
"""


def test_rulebase_name_and_description():
    rb = one_rulebase(VARIABLES)
    assert rb.name.text == "pt"
    assert (rb.name.span.line, rb.name.span.column) == loc(VARIABLES, "pt")
    assert rb.description == "path tracking"
    assert rb.rules == () and rb.inferences == ()


def test_variables():
    rb = one_rulebase(VARIABLES)
    d, speed, flag = rb.variables
    assert (d.kind, d.name.text, d.lo.value, d.hi.value, d.unit, d.description) == (
        "input", "d", -10.0, 2.5, "mm/s", "distance")
    assert (speed.kind, speed.unit, speed.description) == ("output", "%", None)
    assert flag.unit is None and flag.description is None
    assert (d.lo.span.line, d.lo.span.column, d.lo.span.length) == (*loc(VARIABLES, "-1e1"), 4)
    assert (d.name.span.line, d.name.span.column) == loc(VARIABLES, "d -1e1")


def test_partition():
    (partition,) = one_rulebase(VARIABLES).variables[0].partitions
    assert [(p.name.text, p.at.value) for p in partition.peaks] == [("N", -10.0), ("Z", 0.0), ("P", 2.5)]
    z = partition.peaks[1]
    assert (z.name.span.line, z.name.span.column) == loc(VARIABLES, "Z@0")
    assert (z.at.span.line, z.at.span.column) == loc(VARIABLES, "0 P@")


def test_terms_and_default():
    speed = one_rulebase(VARIABLES).variables[1]
    low, high, stop = speed.terms
    assert (low.name.text, low.description, low.shape.text) == ("LOW", "slow", "triangle")
    assert [p.value for p in low.params] == [0, 25, 50]
    assert [p.value for p in high.params] == [25, 50.5, 100, 100]
    assert high.description is None
    assert (stop.shape.text, [p.value for p in stop.params]) == ("singleton", [0])
    assert (high.shape.span.line, high.shape.span.column) == loc(VARIABLES, "trapezoid")
    assert (high.params[1].span.column, high.params[1].span.length) == (loc(VARIABLES, "50.5")[1], 4)
    assert [n.value for n in speed.defaults] == [0.5]


def test_a_term_with_no_parameters_parses():
    rb = one_rulebase("rulebase r { output y 0 .. 1 { term A = triangle() } }")
    assert rb.variables[0].terms[0].params == ()


def test_comments_and_free_layout():
    text = "# top\nrulebase r{input x 0 .. 1{partition A@0 B@1}# trailing\n}# end"
    rb = one_rulebase(text)
    assert rb.variables[0].name.text == "x"


def test_universe_written_without_spaces():
    """`0..10` is as natural as `0 .. 10` (the number must not swallow the dot)."""
    rb = one_rulebase("rulebase r { input x 0..10 { partition A@0 B@10 } }")
    assert (rb.variables[0].lo.value, rb.variables[0].hi.value) == (0.0, 10.0)


def test_several_rulebases():
    file = parse("rulebase a { }\nrulebase b \"second\" { }\n", PATH)
    assert [rb.name.text for rb in file.rulebases] == ["a", "b"]
    assert file.rulebases[1].description == "second"
    assert parse("", PATH).rulebases == ()


# ----------------------------------------------------------------- rules


def rule_of(source: str) -> ast.RuleDecl:
    (rule,) = one_rulebase("rulebase r {\n    " + source + "\n}\n").rules
    return rule


def shape(expr) -> object:
    """The antecedent as nested tuples, for comparing structure."""
    if isinstance(expr, ast.IsTerm):
        return (expr.variable.text, "is not" if expr.negated else "is", expr.term.text)
    if isinstance(expr, ast.Not):
        return ("not", shape(expr.operand))
    word = "and" if isinstance(expr, ast.AllOf) else "or"
    return (word, *(shape(o) for o in expr.operands))


def test_a_simple_rule():
    rule = rule_of("if x is A then y is B")
    assert shape(rule.antecedent) == ("x", "is", "A")
    assert [(c.variable.text, c.term.text) for c in rule.consequents] == [("y", "B")]
    assert rule.weight is None and rule.description is None
    assert (rule.span.line, rule.span.column) == (2, 5)


def test_keywords_are_case_insensitive_as_in_the_paper():
    rule = rule_of("IF (d IS N) AND (a IS Z) THEN (Steer IS P) AND (Speed IS LOW)")
    assert shape(rule.antecedent) == ("and", ("d", "is", "N"), ("a", "is", "Z"))
    assert [(c.variable.text, c.term.text) for c in rule.consequents] == [("Steer", "P"), ("Speed", "LOW")]


def test_consequents_separated_by_commas():
    rule = rule_of("if x is A then y is B, z is C, w is D")
    assert [c.variable.text for c in rule.consequents] == ["y", "z", "w"]


def test_and_binds_tighter_than_or():
    rule = rule_of("if a is A or b is B and c is C then y is Y")
    assert shape(rule.antecedent) == ("or", ("a", "is", "A"), ("and", ("b", "is", "B"), ("c", "is", "C")))


def test_chains_are_flattened():
    rule = rule_of("if a is A and b is B and c is C then y is Y")
    assert shape(rule.antecedent) == ("and", ("a", "is", "A"), ("b", "is", "B"), ("c", "is", "C"))
    rule = rule_of("if a is A or b is B or c is C then y is Y")
    assert shape(rule.antecedent) == ("or", ("a", "is", "A"), ("b", "is", "B"), ("c", "is", "C"))


def test_parentheses_group():
    rule = rule_of("if (a is A or b is B) and c is C then y is Y")
    assert shape(rule.antecedent) == ("and", ("or", ("a", "is", "A"), ("b", "is", "B")), ("c", "is", "C"))


def test_not_and_is_not():
    rule = rule_of("if not a is A and b is not B then y is Y")
    assert shape(rule.antecedent) == ("and", ("not", ("a", "is", "A")), ("b", "is not", "B"))
    rule = rule_of("if not not (a is A or b is B) then y is Y")
    assert shape(rule.antecedent) == ("not", ("not", ("or", ("a", "is", "A"), ("b", "is", "B"))))


def test_weight_and_description():
    text = 'rulebase r {\n    "keep left" if x is A then y is B weight 0.25\n}\n'
    (rule,) = one_rulebase(text).rules
    assert rule.description == "keep left"
    assert rule.weight.value == 0.25
    assert (rule.weight.span.line, rule.weight.span.column) == loc(text, "0.25")
    # a rule's span starts at its description
    assert (rule.span.line, rule.span.column) == loc(text, '"keep')


def test_spans_of_names_in_rules():
    text = "rulebase r {\n  if x is A and zz is B\n     then y is C\n}\n"
    (rule,) = one_rulebase(text).rules
    zz = rule.antecedent.operands[1]
    assert (zz.variable.span.line, zz.variable.span.column, zz.variable.span.length) == (*loc(text, "zz"), 2)
    assert (zz.term.span.line, zz.term.span.column) == loc(text, "B\n")
    y = rule.consequents[0]
    assert (y.variable.span.line, y.variable.span.column) == loc(text, "y is C")


def test_inference_settings():
    text = "rulebase r { inference { and = product OR = probabilistic_sum defuzzify = bisector } }"
    (inference,) = one_rulebase(text).inferences
    assert [(s.key.text, s.value.text) for s in inference.settings] == [
        ("and", "product"), ("OR", "probabilistic_sum"), ("defuzzify", "bisector")]


# ----------------------------------------------------------------- tables

TABLE = """\
rulebase r {
    table "LCA" {
        x   z  -> y    w      # columns
        "first group"
        A   -  -> B    C
        -   D  -> -    E
        "second group"
        F   G  -> H    -
    }
}
"""


def test_table_header_and_rows():
    (table,) = one_rulebase(TABLE).rules
    assert isinstance(table, ast.TableDecl)
    assert table.description == "LCA"
    assert [c.text for c in table.header.inputs] == ["x", "z"]
    assert [c.text for c in table.header.outputs] == ["y", "w"]
    assert [([c.text for c in r.inputs], [c.text for c in r.outputs], r.label) for r in table.rows] == [
        (["A", "-"], ["B", "C"], "first group"),
        (["-", "D"], ["-", "E"], "first group"),
        (["F", "G"], ["H", "-"], "second group"),
    ]


def test_table_cells_have_their_own_columns():
    (table,) = one_rulebase(TABLE).rules
    row = table.rows[1]
    d, e = row.inputs[1], row.outputs[1]
    assert (d.span.line, d.span.column, d.span.length) == (*loc(TABLE, "D  ->"), 1)
    assert (e.span.line, e.span.column) == loc(TABLE, "E\n")
    w = table.header.outputs[1]
    assert (w.span.line, w.span.column) == loc(TABLE, "w ")
    assert (row.span.line, row.span.column) == loc(TABLE, "-   D")


def test_arrow_without_spaces():
    (table,) = one_rulebase("rulebase r { table {\n x z->y\n A B->C\n } }").rules
    assert [c.text for c in table.header.inputs] == ["x", "z"]
    assert [c.text for c in table.rows[0].outputs] == ["C"]


# ----------------------------------------------------------------- syntax errors


def test_syntax_errors_are_compile_errors_with_a_rendering():
    with pytest.raises(fuzzyc.CompileError) as info:
        parse("rulebase r { if x is A then }", PATH)
    text = info.value.render()
    assert text.startswith(f"{PATH}:1:29: error: ")
    assert "rulebase r { if x is A then }" in text


def test_missing_is_in_the_first_rule():
    diag = syntax_error("rulebase r {\n    if x A then y is B\n}\n")
    assert diag.message.startswith("a condition needs 'is'")
    assert (diag.span.line, diag.span.column) == (2, 10)


def test_missing_is_in_a_rule_after_other_items():
    """The labelled message applies wherever the rule stands, not only first."""
    text = "rulebase r {\n    input x 0 .. 1 { partition A@0 B@1 }\n    if x A then y is B\n}\n"
    diag = syntax_error(text)
    assert diag.message.startswith("a condition needs 'is'"), diag.message
    assert (diag.span.line, diag.span.column) == loc(text, "A then")


def test_missing_then_in_a_rule_after_another_rule():
    text = "rulebase r {\n    if x is A then y is B\n    if x is B y is A\n}\n"
    diag = syntax_error(text)
    assert diag.message.startswith("a rule needs 'then'"), diag.message
    assert (diag.span.line, diag.span.column) == loc(text, "y is A")


def test_missing_is_in_a_consequent():
    diag = syntax_error("rulebase r { if x is A then y B }")
    assert diag.message.startswith("a consequent needs 'is'")
    assert diag.span.column == len("rulebase r { if x is A then y ") + 1


def test_missing_then():
    diag = syntax_error("rulebase r { if x is A y is B }")
    assert diag.message.startswith("a rule needs 'then'")
    assert "'then'" in diag.hint


def test_universe_hint_names_the_dots():
    """After `input x 0` only '..' can follow, and the hint should say so."""
    diag = syntax_error("rulebase r { input x 0 { } }")
    assert diag.message.startswith("a universe is written 'LO .. HI'")
    assert diag.hint is not None and "'..'" in diag.hint


def test_partition_peak_without_at():
    diag = syntax_error("rulebase r { input x 0 .. 1 { partition A 0 } }")
    assert diag.message.startswith("a partition peak is written NAME@VALUE")
    assert diag.span.column == len("rulebase r { input x 0 .. 1 { partition A ") + 1


def test_unexpected_token_names_what_was_expected():
    diag = syntax_error("rulebase r { input x 0 .. 1 { term A triangle(0, 0, 1) } }")
    assert diag.message == "unexpected 'triangle'"
    assert diag.hint == "expected '=' or a \"description\""


def test_end_of_file():
    diag = syntax_error("rulebase r {\n  input x 0 .. 1 {\n")
    assert diag.message == "unexpected end of file (is a '}' missing?)"
    assert (diag.span.line, diag.span.column) == (2, len("  input x 0 .. 1 {") + 1)


def test_end_of_file_inside_a_rule():
    diag = syntax_error("rulebase r { if x is")
    assert diag.message.startswith("unexpected end of file")
    assert (diag.span.line, diag.span.column) == (1, 21)


def test_stray_character():
    diag = syntax_error("rulebase r {\n  ! \n}")
    assert diag.message == "unexpected character '!'"
    assert (diag.span.line, diag.span.column) == (2, 3)


def test_unterminated_string():
    diag = syntax_error('rulebase r "oops {\n}\n')
    assert diag.message.startswith("unterminated string")
    assert (diag.span.line, diag.span.column) == (1, 12)


def test_table_line_without_arrow():
    text = "rulebase r { table {\n  x -> y\n  A B\n} }"
    diag = syntax_error(text)
    assert (diag.span.line, diag.span.column) == loc(text, "A B")


def test_form_feed_does_not_shift_lines():
    """A form feed is white space, not a line break: positions count lines by '\\n'."""
    text = "rulebase r {\x0c input x 0 .. 1 { partition A@0 }\n $ }"
    with pytest.raises(fuzzyc.CompileError) as info:
        parse(text, PATH)
    (diag,) = info.value.diagnostics
    assert (diag.span.line, diag.span.column) == (2, 2)
    rendered = info.value.render().split("\n")
    assert rendered[1] == "     $ }"
    assert rendered[2] == "     ^"
