"""The rule files in rules/ are faithful transcriptions of the reference paper.

J. Zhang, F. Wille and A. Knoll, "Fuzzy Logic Rules for Mapping Sensor Data to
Robot Control": appendix A (path tracking, PT), appendix B (contour tracking,
CT) and appendix C (the coalesced local collision avoidance and situation
evaluation base, LCA and SE).

The tables below are copied from the paper as printed, row for row, in its
order ("-" is a don't-care).  Everything asserted here is a fact of the paper,
or of the agreement the rule files must keep between themselves (CT and LCA
share their proximity inputs and Speed/Steer; PT's Speed/Steer are the same,
because the controller blends Speed = K*Speed_LCA + (1-K)*Speed_PT).
"""

from __future__ import annotations

from pathlib import Path

import pytest

import fuzzyc

RULES = Path(__file__).parent.parent / "rules"

PROXIMITY = ("SL85", "SL45", "SLR0", "SR45", "SR85")
SENSOR_TERMS = ("VL", "LOW", "HIGH", "VH")
SEVEN = ("NB", "NM", "N", "Z", "P", "PM", "PB")

# ----------------------------------------------------------------- the paper

# Appendix A: d a -> Steer Speed, grouped by the paper's labels.
APPENDIX_A = """
"Completely off the path on the left side"
NB NB PB LOW
NB NM PB LOW
NB N  PM LOW
NB Z  PM HIGH
NB P  P  HIGH
NB PM Z  VH
NB PB N  HIGH
"Far away on the left side"
NM NB PB LOW
NM NM PB LOW
NM N  PM LOW
NM Z  PM HIGH
NM P  P  HIGH
NM PM Z  HIGH
NM PB N  HIGH
"Slightly left of the path"
N  NB PB LOW
N  NM PB LOW
N  N  PM HIGH
N  Z  P  HIGH
N  P  Z  VH
N  PM N  HIGH
N  PB NB LOW
"Almost on the path"
Z  NB PB LOW
Z  NM PM LOW
Z  N  P  HIGH
Z  Z  Z  VH
Z  P  N  HIGH
Z  PM NM LOW
Z  PB NB LOW
"Slightly right of the path"
P  NB PB LOW
P  NM P  HIGH
P  N  Z  VH
P  Z  N  HIGH
P  P  NM HIGH
P  PM NB LOW
P  PB NB LOW
"Far away on the right side"
PM NB P  HIGH
PM NM Z  HIGH
PM N  N  HIGH
PM Z  NM HIGH
PM P  NM LOW
PM PM NB LOW
PM PB NB LOW
"Completely off the path on the right side"
PB NB P  HIGH
PB NM Z  VH
PB N  N  HIGH
PB Z  NM HIGH
PB P  NM LOW
PB PM NB LOW
PB PB NB LOW
"""

# Appendix B: SL85 SL45 SLR0 SR45 SR85 -> Speed Steer InContact (no labels).
APPENDIX_B = """
VL   VL   VL   VL   VL   VH  Z  LOW
LOW  -    -    VL   VL   LOW NM LOW
HIGH -    -    VL   VL   VL  NM LOW
VH   -    -    VL   VL   VL  NM LOW
VL   VL   LOW  VL   VL   LOW N  LOW
-    -    HIGH -    -    VL  NM LOW
-    -    VH   -    -    VL  NM LOW
VL   VL   VL   VL   LOW  LOW PM HIGH
VL   VL   -    -    HIGH LOW Z  HIGH
VL   VL   -    -    VH   VL  NM HIGH
"""

# Appendix C: SL85 SL45 SLR0 SR45 SR85 -> Speed Steer K Replan
# (printed "Sp. St. K Repl."), grouped by the paper's labels.
APPENDIX_C = """
"Dead end situation - Requires replanning"
VH   VH   -    VH   VH   VL   Z  VH   HIGH
HIGH VH   VH   VH   VH   VL   Z  VH   HIGH
VH   HIGH VH   VH   VH   VL   Z  VH   HIGH
VH   VH   VH   HIGH VH   VL   Z  VH   HIGH
VH   VH   VH   VH   HIGH VL   Z  VH   HIGH
HIGH HIGH VH   VH   VH   VL   Z  VH   HIGH
VH   HIGH HIGH VH   VH   VL   Z  VH   HIGH
VH   VH   HIGH HIGH VH   VL   Z  VH   HIGH
VH   VH   VH   HIGH HIGH VL   Z  VH   HIGH
"Collision avoidance in free space - Obstacle from right"
VL   VL   VL   VL   LOW  HIGH N  LOW  LOW
VL   VL   VL   LOW  LOW  LOW  NM LOW  LOW
VL   VL   LOW  LOW  LOW  LOW  NB HIGH LOW
VL   LOW  LOW  LOW  LOW  LOW  NB HIGH LOW
VL   VL   VL   VL   HIGH LOW  NM HIGH LOW
VL   VL   VL   LOW  HIGH VL   NB HIGH LOW
VL   VL   LOW  LOW  HIGH VL   NB VH   LOW
VL   VL   VL   HIGH HIGH VL   NB VH   LOW
VL   VL   HIGH HIGH HIGH VL   NB VH   LOW
VL   VL   VL   VL   VH   VL   NB VH   LOW
VL   VL   VL   LOW  VH   VL   NB VH   LOW
VL   VL   VL   HIGH VH   VL   NB VH   LOW
VL   VL   LOW  HIGH VH   VL   NB VH   LOW
VL   LOW  HIGH HIGH VH   VL   NB VH   LOW
VL   VL   VL   VH   VH   VL   NB VH   LOW
VL   VL   LOW  VH   VH   VL   NB VH   LOW
VL   VL   VH   VH   VH   VL   NB VH   LOW
VL   LOW  VH   VH   VH   VL   NB VH   LOW
LOW  HIGH VH   VH   VH   VL   NB VH   LOW
"Collision avoidance in free space - Obstacle from left"
LOW  VL   VL   VL   VL   HIGH P  LOW  LOW
LOW  LOW  VL   VL   VL   LOW  PM LOW  LOW
LOW  LOW  LOW  VL   VL   LOW  PB HIGH LOW
LOW  LOW  LOW  LOW  VL   LOW  PB HIGH LOW
HIGH VL   VL   VL   VL   LOW  PM HIGH LOW
HIGH LOW  VL   VL   VL   VL   PB HIGH LOW
HIGH LOW  LOW  VL   VL   VL   PB VH   LOW
HIGH HIGH VL   VL   VL   VL   PB VH   LOW
HIGH HIGH HIGH VL   VL   VL   PB VH   LOW
VH   VL   VL   VL   VL   VL   PB VH   LOW
VH   LOW  VL   VL   VL   VL   PB VH   LOW
VH   HIGH VL   VL   VL   VL   PB VH   LOW
VH   HIGH LOW  VL   VL   VL   PB VH   LOW
VH   HIGH HIGH LOW  VL   VL   PB VH   LOW
VH   VH   VL   VL   VL   VL   PB VH   LOW
VH   VH   LOW  VL   VL   VL   PB VH   LOW
VH   VH   VH   VL   VL   VL   PB VH   LOW
VH   VH   VH   LOW  VL   VL   PB VH   LOW
VH   VH   VH   HIGH LOW  VL   PB VH   LOW
VH   VH   VH   VH   LOW  VL   PB VH   LOW
"Avoiding direct collision with obstacle ahead"
VL   VL   LOW  VL   VL   LOW  Z  HIGH LOW
VL   VL   HIGH VL   VL   VL   Z  VH   LOW
VL   VL   VH   VL   VL   VL   PB VH   LOW
VL   LOW  HIGH LOW  VL   LOW  Z  VH   LOW
VL   HIGH HIGH HIGH VL   VL   Z  VH   LOW
VL   HIGH VH   HIGH VL   VL   PB VH   LOW
VL   VH   VH   VH   VL   VL   PB VH   LOW
"Avoiding direct collision with obstacle from half-left/right"
VL   LOW  HIGH VL   VL   LOW  PM VH   LOW
VL   LOW  VH   VL   VL   VL   PB VH   LOW
VL   LOW  LOW  VL   VL   LOW  PM HIGH LOW
VL   HIGH VH   VL   VL   VL   PB VH   LOW
VL   VH   HIGH VL   VL   VL   PB VH   LOW
VL   VH   VH   VL   VL   VL   PB VH   LOW
LOW  HIGH HIGH LOW  VL   VL   PB VH   LOW
HIGH VH   HIGH VL   VL   VL   PB VH   LOW
HIGH VH   VH   LOW  VL   VL   PB VH   LOW
HIGH VH   VH   HIGH VL   VL   PB VH   LOW
HIGH VH   VH   HIGH LOW  VL   PB VH   LOW
VL   VL   HIGH LOW  VL   LOW  NM VH   LOW
VL   VL   VH   LOW  VL   VL   NB VH   LOW
VL   VL   LOW  LOW  VL   LOW  NM HIGH LOW
VL   VL   VH   HIGH VL   VL   NB VH   LOW
VL   VL   HIGH VH   VL   VL   NB VH   LOW
VL   VL   VH   VH   VL   VL   NB VH   LOW
VL   LOW  HIGH HIGH LOW  VL   NB VH   LOW
VL   VL   HIGH VH   HIGH VL   NB VH   LOW
VL   LOW  VH   VH   HIGH VL   NB VH   LOW
VL   HIGH VH   VH   HIGH VL   NB VH   LOW
LOW  HIGH VH   VH   HIGH VL   NB VH   LOW
"No obstacle in vicinity"
VL   VL   VL   VL   VL   VH   Z  VL   LOW
"""


def paper_rows(table: str, inputs, outputs):
    """[(label or None, {input: term} without don't-cares, {output: term})]."""
    rows, label = [], None
    for line in table.strip().splitlines():
        line = line.strip()
        if line.startswith('"'):
            label = line.strip('"')
            continue
        cells = line.split()
        assert len(cells) == len(inputs) + len(outputs), line
        conditions = {v: t for v, t in zip(inputs, cells) if t != "-"}
        consequents = dict(zip(outputs, cells[len(inputs):]))
        rows.append((label, conditions, consequents))
    return rows


BASES = {
    # file stem: (rule base name, inputs, outputs in table column order, paper table, rule count)
    "path_tracking": ("path_tracking", ("d", "a"), ("Steer", "Speed"), APPENDIX_A, 49),
    "contour_tracking": ("contour_tracking", PROXIMITY, ("Speed", "Steer", "InContact"), APPENDIX_B, 10),
    "collision_avoidance": ("collision_avoidance", PROXIMITY, ("Speed", "Steer", "K", "Replan"), APPENDIX_C, 78),
}

# The group labels of each appendix, verbatim, with the number of rows under each.
GROUPS = {
    "path_tracking": [
        ("Completely off the path on the left side", 7),
        ("Far away on the left side", 7),
        ("Slightly left of the path", 7),
        ("Almost on the path", 7),
        ("Slightly right of the path", 7),
        ("Far away on the right side", 7),
        ("Completely off the path on the right side", 7),
    ],
    "contour_tracking": [],
    "collision_avoidance": [
        ("Dead end situation - Requires replanning", 9),
        ("Collision avoidance in free space - Obstacle from right", 19),
        ("Collision avoidance in free space - Obstacle from left", 20),
        ("Avoiding direct collision with obstacle ahead", 7),
        ("Avoiding direct collision with obstacle from half-left/right", 22),
        ("No obstacle in vicinity", 1),
    ],
}

# ----------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def bases():
    """file stem -> (rule base, source text)."""
    loaded = {}
    for stem, (name, *_rest) in BASES.items():
        path = RULES / f"{stem}.fuzzy"
        try:
            program = fuzzyc.load(path)
        except fuzzyc.CompileError as error:  # show the diagnostics, not just "failed"
            pytest.fail(f"{path} does not compile:\n{error}\n{getattr(error, 'diagnostics', '')}")
        loaded[stem] = (program.rulebase(name), path.read_text(encoding="utf-8"))
    return loaded


def rb_of(bases, stem):
    return bases[stem][0]


def definition(variable):
    """Everything that defines a variable except where it is written."""
    return (
        variable.kind,
        variable.lo,
        variable.hi,
        variable.unit,
        variable.description,
        variable.default,
        tuple((t.name, t.shape, tuple(t.params)) for t in variable.terms),
    )


STEMS = list(BASES)

# ----------------------------------------------------------------- tests


def test_the_paper_tables_above_have_the_printed_sizes():
    # guards the test's own copy of the paper: 49, 10 and 78 rows, labels as counted
    for stem, (_name, inputs, outputs, table, count) in BASES.items():
        rows = paper_rows(table, inputs, outputs)
        assert len(rows) == count, stem
        labels = [label for label, _, _ in rows]
        assert [(g, labels.count(g)) for g in dict.fromkeys(labels) if g is not None] == GROUPS[stem]


@pytest.mark.parametrize("stem", STEMS)
def test_one_rulebase_per_file_with_the_paper_rule_count(stem):
    name, _inputs, _outputs, _table, count = BASES[stem]
    program = fuzzyc.load(RULES / f"{stem}.fuzzy")
    assert [rb.name for rb in program.rulebases] == [name]
    assert len(program.rulebase(name).rules) == count


@pytest.mark.parametrize("stem", STEMS)
def test_variable_names(bases, stem):
    _name, inputs, outputs, _table, _count = BASES[stem]
    rb = rb_of(bases, stem)
    assert tuple(v.name for v in rb.inputs) == inputs
    assert {v.name for v in rb.outputs} == set(outputs)
    assert len(rb.outputs) == len(outputs)
    assert all(v.kind == "input" for v in rb.inputs)
    assert all(v.kind == "output" for v in rb.outputs)


def test_path_tracking_terms(bases):
    rb = rb_of(bases, "path_tracking")
    # section 3.1: seven terms for d and a (the paper's "MB" is PB)
    assert tuple(t.name for t in rb.input("d").terms) == SEVEN
    assert tuple(t.name for t in rb.input("a").terms) == SEVEN
    assert tuple(t.name for t in rb.output("Steer").terms) == SEVEN
    assert {"LOW", "HIGH", "VH"} <= {t.name for t in rb.output("Speed").terms}


@pytest.mark.parametrize("stem", ["contour_tracking", "collision_avoidance"])
def test_proximity_and_speed_steer_terms(bases, stem):
    rb = rb_of(bases, stem)
    for name in PROXIMITY:
        # section 3.2: VL, LOW, HIGH, VH
        assert tuple(t.name for t in rb.input(name).terms) == SENSOR_TERMS, name
    assert tuple(t.name for t in rb.output("Speed").terms) == SENSOR_TERMS
    assert tuple(t.name for t in rb.output("Steer").terms) == SEVEN


def test_state_variable_terms(bases):
    ct = rb_of(bases, "contour_tracking")
    lca = rb_of(bases, "collision_avoidance")
    assert tuple(t.name for t in ct.output("InContact").terms) == ("LOW", "HIGH")
    # section 3.3: K has VL, LOW, HIGH, VH; Replan has LOW, HIGH
    assert tuple(t.name for t in lca.output("K").terms) == SENSOR_TERMS
    assert tuple(t.name for t in lca.output("Replan").terms) == ("LOW", "HIGH")


@pytest.mark.parametrize("stem", STEMS)
def test_every_row_matches_the_paper(bases, stem):
    _name, inputs, outputs, table, _count = BASES[stem]
    rb = rb_of(bases, stem)
    expected = paper_rows(table, inputs, outputs)
    assert len(rb.rules) == len(expected)
    for number, (rule, (_label, conditions, consequents)) in enumerate(zip(rb.rules, expected), 1):
        assert rule.conditions == conditions, f"{stem} row {number} (line {rule.line})"
        assert rule.consequents == consequents, f"{stem} row {number} (line {rule.line})"


@pytest.mark.parametrize(
    "stem, number, conditions, consequents",
    [
        # first and last row of every group of appendix A
        ("path_tracking", 1, {"d": "NB", "a": "NB"}, {"Steer": "PB", "Speed": "LOW"}),
        ("path_tracking", 7, {"d": "NB", "a": "PB"}, {"Steer": "N", "Speed": "HIGH"}),
        ("path_tracking", 8, {"d": "NM", "a": "NB"}, {"Steer": "PB", "Speed": "LOW"}),
        ("path_tracking", 14, {"d": "NM", "a": "PB"}, {"Steer": "N", "Speed": "HIGH"}),
        ("path_tracking", 15, {"d": "N", "a": "NB"}, {"Steer": "PB", "Speed": "LOW"}),
        ("path_tracking", 21, {"d": "N", "a": "PB"}, {"Steer": "NB", "Speed": "LOW"}),
        ("path_tracking", 22, {"d": "Z", "a": "NB"}, {"Steer": "PB", "Speed": "LOW"}),
        ("path_tracking", 28, {"d": "Z", "a": "PB"}, {"Steer": "NB", "Speed": "LOW"}),
        ("path_tracking", 29, {"d": "P", "a": "NB"}, {"Steer": "PB", "Speed": "LOW"}),
        ("path_tracking", 35, {"d": "P", "a": "PB"}, {"Steer": "NB", "Speed": "LOW"}),
        ("path_tracking", 36, {"d": "PM", "a": "NB"}, {"Steer": "P", "Speed": "HIGH"}),
        ("path_tracking", 42, {"d": "PM", "a": "PB"}, {"Steer": "NB", "Speed": "LOW"}),
        ("path_tracking", 43, {"d": "PB", "a": "NB"}, {"Steer": "P", "Speed": "HIGH"}),
        ("path_tracking", 49, {"d": "PB", "a": "PB"}, {"Steer": "NB", "Speed": "LOW"}),
        # the typical PT rule of section 3.1
        ("path_tracking", 18, {"d": "N", "a": "Z"}, {"Steer": "P", "Speed": "HIGH"}),
        # all ten rows of appendix B
        ("contour_tracking", 1, dict(SL85="VL", SL45="VL", SLR0="VL", SR45="VL", SR85="VL"),
         dict(Speed="VH", Steer="Z", InContact="LOW")),
        ("contour_tracking", 2, dict(SL85="LOW", SR45="VL", SR85="VL"),
         dict(Speed="LOW", Steer="NM", InContact="LOW")),
        ("contour_tracking", 3, dict(SL85="HIGH", SR45="VL", SR85="VL"),
         dict(Speed="VL", Steer="NM", InContact="LOW")),
        ("contour_tracking", 4, dict(SL85="VH", SR45="VL", SR85="VL"),
         dict(Speed="VL", Steer="NM", InContact="LOW")),
        ("contour_tracking", 5, dict(SL85="VL", SL45="VL", SLR0="LOW", SR45="VL", SR85="VL"),
         dict(Speed="LOW", Steer="N", InContact="LOW")),
        ("contour_tracking", 6, dict(SLR0="HIGH"), dict(Speed="VL", Steer="NM", InContact="LOW")),
        ("contour_tracking", 7, dict(SLR0="VH"), dict(Speed="VL", Steer="NM", InContact="LOW")),
        ("contour_tracking", 8, dict(SL85="VL", SL45="VL", SLR0="VL", SR45="VL", SR85="LOW"),
         dict(Speed="LOW", Steer="PM", InContact="HIGH")),
        # also the typical CT rule of section 3.4
        ("contour_tracking", 9, dict(SL85="VL", SL45="VL", SR85="HIGH"),
         dict(Speed="LOW", Steer="Z", InContact="HIGH")),
        ("contour_tracking", 10, dict(SL85="VL", SL45="VL", SR85="VH"),
         dict(Speed="VL", Steer="NM", InContact="HIGH")),
        # first and last row of every group of appendix C
        ("collision_avoidance", 1, dict(SL85="VH", SL45="VH", SR45="VH", SR85="VH"),
         dict(Speed="VL", Steer="Z", K="VH", Replan="HIGH")),
        ("collision_avoidance", 9, dict(SL85="VH", SL45="VH", SLR0="VH", SR45="HIGH", SR85="HIGH"),
         dict(Speed="VL", Steer="Z", K="VH", Replan="HIGH")),
        ("collision_avoidance", 10, dict(SL85="VL", SL45="VL", SLR0="VL", SR45="VL", SR85="LOW"),
         dict(Speed="HIGH", Steer="N", K="LOW", Replan="LOW")),
        ("collision_avoidance", 28, dict(SL85="LOW", SL45="HIGH", SLR0="VH", SR45="VH", SR85="VH"),
         dict(Speed="VL", Steer="NB", K="VH", Replan="LOW")),
        ("collision_avoidance", 29, dict(SL85="LOW", SL45="VL", SLR0="VL", SR45="VL", SR85="VL"),
         dict(Speed="HIGH", Steer="P", K="LOW", Replan="LOW")),
        # also the typical LCA/SE rule of section 3.3
        ("collision_avoidance", 33, dict(SL85="HIGH", SL45="VL", SLR0="VL", SR45="VL", SR85="VL"),
         dict(Speed="LOW", Steer="PM", K="HIGH", Replan="LOW")),
        ("collision_avoidance", 48, dict(SL85="VH", SL45="VH", SLR0="VH", SR45="VH", SR85="LOW"),
         dict(Speed="VL", Steer="PB", K="VH", Replan="LOW")),
        ("collision_avoidance", 49, dict(SL85="VL", SL45="VL", SLR0="LOW", SR45="VL", SR85="VL"),
         dict(Speed="LOW", Steer="Z", K="HIGH", Replan="LOW")),
        ("collision_avoidance", 55, dict(SL85="VL", SL45="VH", SLR0="VH", SR45="VH", SR85="VL"),
         dict(Speed="VL", Steer="PB", K="VH", Replan="LOW")),
        ("collision_avoidance", 56, dict(SL85="VL", SL45="LOW", SLR0="HIGH", SR45="VL", SR85="VL"),
         dict(Speed="LOW", Steer="PM", K="VH", Replan="LOW")),
        ("collision_avoidance", 77, dict(SL85="LOW", SL45="HIGH", SLR0="VH", SR45="VH", SR85="HIGH"),
         dict(Speed="VL", Steer="NB", K="VH", Replan="LOW")),
        ("collision_avoidance", 78, dict(SL85="VL", SL45="VL", SLR0="VL", SR45="VL", SR85="VL"),
         dict(Speed="VH", Steer="Z", K="VL", Replan="LOW")),
    ],
)
def test_selected_rows(bases, stem, number, conditions, consequents):
    # spelled out independently of the tables above (1-based row number in the appendix)
    rule = rb_of(bases, stem).rules[number - 1]
    assert rule.conditions == conditions
    assert rule.consequents == consequents


@pytest.mark.parametrize("stem", STEMS)
def test_group_labels_and_row_counts(bases, stem):
    rb = rb_of(bases, stem)
    descriptions = [rule.description for rule in rb.rules]
    groups = []
    for d in descriptions:
        if groups and groups[-1][0] == d:
            groups[-1][1] += 1
        else:
            groups.append([d, 1])
    expected = [list(g) for g in GROUPS[stem]] or [[None, len(rb.rules)]]
    assert groups == expected


@pytest.mark.parametrize("stem", STEMS)
def test_each_rule_is_described_by_its_group_label(bases, stem):
    _name, inputs, outputs, table, _count = BASES[stem]
    rb = rb_of(bases, stem)
    labels = [label for label, _, _ in paper_rows(table, inputs, outputs)]
    assert [rule.description for rule in rb.rules] == labels


@pytest.mark.parametrize("stem", STEMS)
def test_rule_lines_point_at_their_rows(bases, stem):
    """rule.line is the table row it was read from, and rows appear in the paper's order."""
    _name, inputs, outputs, _table, _count = BASES[stem]
    rb, source = bases[stem]
    lines = source.splitlines()
    numbers = [rule.line for rule in rb.rules]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
    for rule in rb.rules:
        left, right = lines[rule.line - 1].split("->")
        cells = left.split()
        assert len(cells) == len(inputs)
        assert {v: t for v, t in zip(inputs, cells) if t != "-"} == rule.conditions
        assert dict(zip(outputs, right.split())) == rule.consequents


@pytest.mark.parametrize("stem", STEMS)
def test_no_two_rows_have_the_same_antecedent(bases, stem):
    # true of all three appendices as printed
    antecedents = [tuple(sorted(rule.conditions.items())) for rule in rb_of(bases, stem).rules]
    assert len(set(antecedents)) == len(antecedents)


def test_path_tracking_covers_every_combination(bases):
    # appendix A is the full 7 x 7 table: one rule for each (d, a)
    rb = rb_of(bases, "path_tracking")
    pairs = {(r.conditions["d"], r.conditions["a"]) for r in rb.rules}
    assert pairs == {(d, a) for d in SEVEN for a in SEVEN}


def test_ct_and_lca_share_proximity_inputs(bases):
    ct = rb_of(bases, "contour_tracking")
    lca = rb_of(bases, "collision_avoidance")
    for name in PROXIMITY:
        assert definition(ct.input(name)) == definition(lca.input(name)), name


@pytest.mark.parametrize("stem", ["contour_tracking", "collision_avoidance"])
def test_proximity_sensors_are_alike(bases, stem):
    # the five IR sensors are the same kind of device: same universe, unit and terms
    rb = rb_of(bases, stem)
    shapes = {definition(rb.input(name))[1:4] + definition(rb.input(name))[6:] for name in PROXIMITY}
    assert len(shapes) == 1


@pytest.mark.parametrize("output", ["Speed", "Steer"])
def test_speed_and_steer_are_the_same_in_all_three_bases(bases, output):
    ct = definition(rb_of(bases, "contour_tracking").output(output))
    assert definition(rb_of(bases, "collision_avoidance").output(output)) == ct
    assert definition(rb_of(bases, "path_tracking").output(output)) == ct


@pytest.mark.parametrize("stem", STEMS)
def test_every_output_has_a_default_in_its_universe(bases, stem):
    for v in rb_of(bases, stem).outputs:
        assert v.default is not None, v.name
        assert v.lo <= v.default <= v.hi, v.name
