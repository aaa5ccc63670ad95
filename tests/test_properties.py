"""Property tests of the front end and the reference engine.

(1) Random well-formed rule bases parse, check and evaluate to finite outputs
    inside each output's universe.
(2) Junk text and mutations of valid files never raise anything but
    CompileError, and every diagnostic points inside the text.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

import fuzzyc
from fuzzyc.reference import ReferenceEngine

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

# ----------------------------------------------------------------- (1) well-formed rule bases


@st.composite
def variable(draw, kind: str, name: str, singleton_output: bool | None = None):
    lo = draw(st.integers(-50, 50))
    # widths of 10 .. 100 get the default step 0.01, which fits 16-bit raw units for
    # |lo|, |hi| <= 150 (a width below 10 gets step 0.001, and e.g. 24 .. 33 is then
    # rejected as not fitting; see the report)
    width = draw(st.integers(10, 100))
    hi = lo + width
    n = draw(st.integers(2, 5))
    term_names = [f"{name}T{i}" for i in range(n)]
    points = sorted(draw(st.lists(st.integers(lo, hi), min_size=n, max_size=n, unique=True)))
    if kind == "output" and singleton_output:
        body = " ".join(f"term {t} = singleton({p})" for t, p in zip(term_names, points))
    elif draw(st.booleans()):
        body = "partition " + " ".join(f"{t}@{p}" for t, p in zip(term_names, points))
    else:
        # explicit triangles/trapezoids around the points (need not cover the universe)
        parts = []
        for t, p in zip(term_names, points):
            a = draw(st.integers(lo, p))
            c = draw(st.integers(p, hi))
            if a == c:
                a, c = (lo, c) if p > lo else (a, hi)
            if draw(st.booleans()):
                parts.append(f"term {t} = triangle({a}, {p}, {c})")
            else:
                b2 = draw(st.integers(p, c))
                parts.append(f"term {t} = trapezoid({a}, {p}, {b2}, {c})")
        body = " ".join(parts)
    default = ""
    if kind == "output" and draw(st.booleans()):
        default = f" default {draw(st.integers(lo, hi))}"
    text = f"    {kind} {name} {lo} .. {hi} {{ {body}{default} }}\n"
    return text, (name, lo, hi, term_names)


@st.composite
def antecedent(draw, inputs, depth=0):
    """(text, key).  key is the identity under which the checker compares antecedents
    (a conjunction of `VAR is TERM` over distinct inputs: the set of pairs, however
    written or ordered; anything else: its structure), so no two rules share one."""
    choice = draw(st.integers(0, 5 if depth < 2 else 0))
    if choice <= 2:
        name, _, _, terms = draw(st.sampled_from(inputs))
        term = draw(st.sampled_from(terms))
        negated = choice == 2
        return f"{name} is {'not ' if negated else ''}{term}", ("is", name, term, negated)
    left, lnode = draw(antecedent(inputs, depth + 1))
    if choice == 3:
        return f"not ({left})", ("not", lnode)
    right, rnode = draw(antecedent(inputs, depth + 1))
    word = "and" if choice == 4 else "or"
    # the parser flattens a chain `a and b and c` from the left only
    lparts = lnode[1:] if lnode[0] == word else (lnode,)
    return f"({left}) {word} ({right})", (word, *lparts, rnode)


def antecedent_key(node):
    atoms = node[1:] if node[0] == "and" else (node,)
    if all(a[0] == "is" and not a[3] for a in atoms) and len({a[1] for a in atoms}) == len(atoms):
        return frozenset((a[1], a[2]) for a in atoms)
    return node


@st.composite
def rulebase_source(draw):
    defuzzify = draw(st.sampled_from(["centroid", "bisector", "mean_of_maxima", "weighted_average"]))
    inference = {
        "and": draw(st.sampled_from(["min", "product"])),
        "or": draw(st.sampled_from(["max", "probabilistic_sum"])),
        "implication": draw(st.sampled_from(["min", "product"])),
        "aggregation": draw(st.sampled_from(["max", "sum"])),
        "defuzzify": defuzzify,
    }
    keep = draw(st.lists(st.sampled_from(sorted(inference)), unique=True))
    text = "rulebase random {\n"
    if keep:
        text += "    inference { " + " ".join(f"{k} = {inference[k]}" for k in keep) + " }\n"
    else:
        defuzzify = "centroid"
    inputs, outputs = [], []
    for i in range(draw(st.integers(1, 3))):
        t, info = draw(variable("input", f"in{i}"))
        text += t
        inputs.append(info)
    for i in range(draw(st.integers(1, 2))):
        if defuzzify == "weighted_average":
            single = True
        elif defuzzify == "bisector":
            single = False
        else:
            single = draw(st.booleans())
        t, info = draw(variable("output", f"out{i}", single))
        text += t
        outputs.append(info)

    seen = set()  # antecedent identities used so far: no two rules share one
    for _ in range(draw(st.integers(1, 8))):
        if draw(st.booleans()):
            # a plain rule
            cond, node = draw(antecedent(inputs))
            if antecedent_key(node) in seen:
                continue
            seen.add(antecedent_key(node))
            chosen = draw(st.lists(st.sampled_from(outputs), min_size=1, unique_by=lambda o: o[0]))
            then = ", ".join(f"{o[0]} is {draw(st.sampled_from(o[3]))}" for o in chosen)
            weight = f" weight {draw(st.floats(0, 1)):.3f}" if draw(st.booleans()) else ""
            text += f"    if ({cond}) then {then}{weight}\n"
        else:
            cols_in = draw(st.lists(st.sampled_from(inputs), min_size=1, unique_by=lambda v: v[0]))
            cols_out = draw(st.lists(st.sampled_from(outputs), min_size=1, unique_by=lambda v: v[0]))
            rows = []
            for _ in range(draw(st.integers(1, 6))):
                cells = tuple(draw(st.sampled_from(["-"] + v[3])) for v in cols_in)
                key = frozenset((v[0], c) for v, c in zip(cols_in, cells) if c != "-")
                if key in seen:
                    continue
                outs = [draw(st.sampled_from(["-"] + v[3])) for v in cols_out]
                if all(c == "-" for c in outs):
                    outs[0] = cols_out[0][3][0]
                seen.add(key)
                rows.append(" ".join(cells) + " -> " + " ".join(outs))
            if not rows:
                continue
            header = " ".join(v[0] for v in cols_in) + " -> " + " ".join(v[0] for v in cols_out)
            text += "    table {\n        " + header + "\n" + "".join(f"        {r}\n" for r in rows) + "    }\n"
    if not seen:
        name, _, _, terms = inputs[0]
        text += f"    if {name} is {terms[0]} then {outputs[0][0]} is {outputs[0][3][0]}\n"
    text += "}\n"
    return text, inputs, outputs


@settings(max_examples=120, **SETTINGS)
@given(rulebase_source(), st.data())
def test_random_rule_bases_evaluate_inside_the_universes(generated, data):
    text, inputs, outputs = generated
    try:
        program, _ = fuzzyc.loads_with_warnings(text, "random.fuzzy")
    except fuzzyc.CompileError as error:
        raise AssertionError(error.render() + "\n" + text) from None
    rb = program.rulebase()
    assert [v.name for v in rb.inputs] == [i[0] for i in inputs]
    assert [v.name for v in rb.outputs] == [o[0] for o in outputs]
    engine = ReferenceEngine(rb)
    n = 25
    columns = []
    for _, lo, hi, _ in inputs:
        margin = (hi - lo) * 0.2
        xs = data.draw(st.lists(st.floats(lo - margin, hi + margin), min_size=n, max_size=n))
        columns.append(xs)
    points = np.array(columns).T
    values = engine.evaluate(points)
    assert values.shape == (n, len(outputs))
    assert np.all(np.isfinite(values)), (text, points, values)
    for j, (_, lo, hi, _) in enumerate(outputs):
        eps = 1e-9 * (hi - lo)
        assert np.all(values[:, j] >= lo - eps) and np.all(values[:, j] <= hi + eps), (text, points, values)
    # every rule's firing strength is a degree
    strengths = engine.firing(points)
    assert np.all((strengths >= 0) & (strengths <= 1 + 1e-12))


# ----------------------------------------------------------------- (2) junk and mutations

VALID = """\
rulebase demo "a demo" {
    inference { and = min defuzzify = centroid }
    input d -10 .. 10 mm "distance" { partition N@-10 Z@0 P@10 }
    input a -90 .. 90 deg { term L = triangle(-90, -90, 0) term R = trapezoid(0, 45, 90, 90) }
    output steer -1 .. 1 { term left = triangle(-1, -1, 0) term right = triangle(0, 1, 1) default 0 }
    "first" if d is N and a is L then steer is left weight 0.5
    if (d is P) or not a is not R then (steer is right)
    table "t" {
        d  a -> steer
        "group"
        Z  - -> left
    }
}
"""
RULE_FILES = sorted((Path(__file__).parent.parent / "rules").glob("*.fuzzy"))
# the shortest self-contained rule file (controllers import others, which a text alone cannot)
SOURCES = [VALID] + [min((p.read_text(encoding="utf-8") for p in RULE_FILES if "\nimport " not in p.read_text(encoding="utf-8")), key=len)]

TOKENS = ["rulebase", "input", "output", "term", "partition", "default", "inference", "table",
          "if", "then", "is", "not", "and", "or", "weight", "{", "}", "(", ")", ",", "=", "@",
          "..", "->", "-", '"', '"x"', "#", "\n", " ", "0", "-1", "1e3", "2.5", "x", "N", "%",
          "/", "triangle", "singleton", "trapezoid", "\t", "\r\n"]


def check_diagnostics_point_inside(text: str) -> None:
    try:
        program = fuzzyc.loads(text, "m.fuzzy")
    except fuzzyc.CompileError as error:
        assert error.diagnostics
        lines = text.split("\n")
        for d in error.diagnostics:
            assert d.span is not None, d
            assert d.span.path == "m.fuzzy"
            assert 1 <= d.span.line <= len(lines), (d, text)
            assert 1 <= d.span.column <= len(lines[d.span.line - 1]) + 1, (d, text)
            assert d.span.length >= 1
        error.render()
        return
    # valid after all: it must evaluate
    for rb in program.rulebases:
        engine = ReferenceEngine(rb)
        x = np.array([[(v.lo + v.hi) / 2 for v in rb.inputs], [v.lo - 1 for v in rb.inputs]])
        values = engine.evaluate(x)
        assert np.all(np.isfinite(values))


@settings(max_examples=250, **SETTINGS)
@given(st.text(max_size=200))
def test_junk_text_gives_only_compile_errors(text):
    check_diagnostics_point_inside(text)


@settings(max_examples=150, **SETTINGS)
@given(st.lists(st.sampled_from(TOKENS), max_size=40).map(" ".join))
def test_token_soup_gives_only_compile_errors(text):
    check_diagnostics_point_inside("rulebase r {\n" + text)
    check_diagnostics_point_inside(text)


@st.composite
def mutated(draw):
    text = draw(st.sampled_from(SOURCES))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "insert_char", "insert_token", "duplicate", "swap"]))
        i = draw(st.integers(0, len(text)))
        if kind == "delete":
            j = draw(st.integers(i, min(len(text), i + 12)))
            text = text[:i] + text[j:]
        elif kind == "insert_char":
            text = text[:i] + draw(st.characters(codec="utf-8")) + text[i:]
        elif kind == "insert_token":
            text = text[:i] + draw(st.sampled_from(TOKENS)) + text[i:]
        elif kind == "duplicate":
            j = draw(st.integers(i, min(len(text), i + 40)))
            text = text[:j] + text[i:j] + text[j:]
        else:
            words = text.split(" ")
            if len(words) > 2:
                k = draw(st.integers(0, len(words) - 2))
                words[k], words[k + 1] = words[k + 1], words[k]
                text = " ".join(words)
    return text


@settings(max_examples=300, **SETTINGS)
@given(mutated())
def test_mutations_of_valid_files_give_only_compile_errors(text):
    check_diagnostics_point_inside(text)


def test_the_unmutated_sources_are_valid():
    for source in SOURCES:
        fuzzyc.loads(source, "m.fuzzy")
