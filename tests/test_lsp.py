"""`fuzzyc lsp` end to end: a real client talking JSON-RPC to the server over stdio.

One server process for the module (as an editor keeps one); each test opens
its own documents.  Plus the incremental parser against full parses.
"""

from __future__ import annotations

import random
import re
import sys
from pathlib import Path

import pytest

from fuzzyc.diagnostics import CompileError
from fuzzyc.formatter import format_text
from fuzzyc.lsp.analysis import Workspace
from fuzzyc.lsp.incremental import RuleCache
from fuzzyc.syntax import parse

from conftest import ROOT
from lsp_client import Client

sys.path.insert(0, str(ROOT / "bench"))
from lsp import big_rulebase  # noqa: E402

RULES = ROOT / "rules"
SMALL = """\
rulebase small {
    input dist 0 .. 100 mm { partition near@0 far@100 }
    output speed 0 .. 10 { term slow = triangle(0, 0, 10) term fast = triangle(0, 10, 10) }
    if dist is near then speed is slow
    if dist is far then speed is fast
}
"""


@pytest.fixture(scope="module")
def client():
    c = Client(cwd=ROOT)
    c.initialize(ROOT)
    yield c
    c.close()


def at(path: Path, line: int, character: int) -> dict:
    return {"textDocument": {"uri": path.as_uri()}, "position": {"line": line, "character": character}}


def position_of(text: str, needle: str, nth: int = 0) -> tuple[int, int]:
    """0-based (line, character) of the nth occurrence (ASCII lines)."""
    index = [m.start() for m in re.finditer(re.escape(needle), text)][nth]
    line = text.count("\n", 0, index)
    return line, index - (text.rfind("\n", 0, index) + 1)


def apply(text: str, edits: list[dict]) -> str:
    lines = text.split("\n")
    offsets = [sum(len(l) + 1 for l in lines[:i]) for i in range(len(lines))]
    for edit in sorted(edits, key=lambda e: (e["range"]["start"]["line"], e["range"]["start"]["character"]),
                       reverse=True):
        start = offsets[edit["range"]["start"]["line"]] + edit["range"]["start"]["character"]
        end = offsets[edit["range"]["end"]["line"]] + edit["range"]["end"]["character"] \
            if edit["range"]["end"]["line"] < len(lines) else len(text)
        text = text[:start] + edit["newText"] + text[end:]
    return text


def full_change(text: str) -> list[dict]:
    return [{"text": text}]


def test_the_rule_files_open_without_errors_and_imports_resolve(client):
    for name in ("path_tracking.fuzzy", "navigation.fuzzy"):
        path = RULES / name
        client.open(path, path.read_text(encoding="utf-8"))
        assert client.diagnostics(path.as_uri()) == []


def test_errors_mid_edit_come_and_go(client, tmp_path):
    path = tmp_path / "edit.fuzzy"
    client.open(path, SMALL.replace("speed 0 .. 10 {", "speed 0 .. 10 { default 0"))
    assert client.diagnostics(path.as_uri()) == []
    half = SMALL.replace("    if dist is far then speed is fast\n", "    if dist is\n")
    client.change(path, 2, full_change(half))
    found = client.diagnostics(path.as_uri(), version=2)
    errors = [d for d in found if d["severity"] == 1]
    assert len(errors) == 1 and errors[0]["range"]["start"]["line"] == 5  # the '}' after the unfinished rule
    hover = client.request("textDocument/hover", at(path, 3, len("    if di")))  # names still known mid-edit
    assert "**input dist**: 0 .. 100 mm" in hover["contents"]["value"]
    [definition] = client.request("textDocument/definition", at(path, 4, len("    if di")))
    assert definition["range"]["start"] == {"line": 1, "character": len("    input ")}
    client.change(path, 3, full_change(SMALL))
    found = client.diagnostics(path.as_uri(), version=3)
    assert [(d["severity"], d["message"]) for d in found] == [
        (2, "output 'speed' has no default; when no rule fires it is 0")]


def test_did_you_mean_is_related_information_and_a_quick_fix(client, tmp_path):
    path = tmp_path / "typo.fuzzy"
    text = SMALL.replace("if dist is far", "if dist is fra").replace("10 { term slow", "10 { default 0 term slow")
    client.open(path, text)
    [d] = client.diagnostics(path.as_uri())
    assert d["message"] == "'dist' has no term 'fra'" and d["severity"] == 1
    line, character = position_of(text, "fra")
    assert d["range"] == {"start": {"line": line, "character": character},
                          "end": {"line": line, "character": character + 3}}
    assert d["relatedInformation"][0]["message"] == "did you mean 'far'?"
    actions = client.request("textDocument/codeAction", {"textDocument": {"uri": path.as_uri()},
                                                         "range": d["range"], "context": {"diagnostics": [d]}})
    fix = next(a for a in actions if a["title"] == "Change to 'far'")
    fixed = apply(text, fix["edit"]["changes"][path.as_uri()])
    assert fixed == text.replace("fra", "far")
    client.change(path, 2, full_change(fixed))
    assert client.diagnostics(path.as_uri(), version=2) == []


def test_add_the_missing_default(client, tmp_path):
    path = tmp_path / "nodefault.fuzzy"
    text = SMALL.replace("output speed 0 .. 10 { term slow = triangle(0, 0, 10) term fast = triangle(0, 10, 10) }",
                         "output speed 0 .. 10 {\n        term slow = triangle(0, 0, 10)\n"
                         "        term fast = triangle(0, 10, 10)\n    }")
    client.open(path, text)
    [d] = client.diagnostics(path.as_uri())
    assert d["severity"] == 2  # a warning stays a warning
    actions = client.request("textDocument/codeAction", {"textDocument": {"uri": path.as_uri()},
                                                         "range": d["range"], "context": {"diagnostics": [d]}})
    [action] = [a for a in actions if a["title"].startswith("Add 'default")]
    fixed = apply(text, action["edit"]["changes"][path.as_uri()])
    assert "        term fast = triangle(0, 10, 10)\n        default 0\n    }" in fixed
    client.change(path, 2, full_change(fixed))
    assert client.diagnostics(path.as_uri(), version=2) == []


def test_a_file_that_is_not_utf8_and_positions_after_wide_characters(client, tmp_path):
    (tmp_path / "latin1.fuzzy").write_bytes(b'rulebase other "caf\xe9" { }\n')
    path = tmp_path / "imports.fuzzy"
    client.open(path, 'import "latin1.fuzzy"\n')
    [d] = [d for d in client.diagnostics(path.as_uri()) if "not UTF-8 text" in d["message"]]
    assert d["severity"] == 1 and d["range"]["start"]["line"] == 0  # at the import
    (tmp_path / "wrong.fuzzy").write_text("rulebase wrong { if x is A then y is B }\n", encoding="utf-8")
    client.change(path, 2, full_change('import "wrong.fuzzy"\n'))
    found = client.diagnostics(path.as_uri(), version=2)
    assert "wrong.fuzzy:1:21: unknown variable 'x'" in [d["message"] for d in found]
    assert {d["range"]["start"]["line"] for d in found} == {0}
    # a character outside the BMP is two UTF-16 code units: the range must count it so
    wide = tmp_path / "wide.fuzzy"
    text = SMALL.replace("rulebase small {", 'rulebase small "\U0001F916 robot" {').replace("is fast", "is fats")
    client.open(wide, text)
    errors = [d for d in client.diagnostics(wide.as_uri()) if d["severity"] == 1]
    line, character = position_of(text, "fats")
    assert errors[0]["range"]["start"] == {"line": line, "character": character}
    text_with_emoji_before = text.replace("if dist is far then speed is fats",
                                          '"\U0001F916" if dist is far then speed is fats')
    client.change(wide, 2, full_change(text_with_emoji_before))
    errors = [d for d in client.diagnostics(wide.as_uri(), version=2) if d["severity"] == 1]
    line, character = position_of(text_with_emoji_before, "fats")
    assert errors[0]["range"]["start"] == {"line": line, "character": character + 1}  # the emoji: 1 char, 2 units


def test_hover(client):
    path = RULES / "path_tracking.fuzzy"
    text = path.read_text(encoding="utf-8")
    client.open(path, text)
    client.diagnostics(path.as_uri())
    variable = client.request("textDocument/hover", at(path, *position_of(text, "input d ")[:1],
                                                       position_of(text, "input d ")[1] + 6))
    assert "**input d**: -200 .. 200 mm, step 0.1" in variable["contents"]["value"]
    line, character = position_of(text, "term VL")
    term = client.request("textDocument/hover", at(path, line, character + 6))["contents"]["value"]
    assert "`triangle(0, 0, 3)`" in term and "1 at 0" in term and "█" in term
    line, _ = position_of(text, "NB NB -> PB    LOW")
    row = client.request("textDocument/hover", at(path, line, 0))["contents"]["value"]
    assert "reads d, a; sets Steer, Speed" in row
    line, character = position_of(text, "defuzzify = centroid")
    setting = client.request("textDocument/hover", at(path, line, character + 2))["contents"]["value"]
    assert "**defuzzify**" in setting and "`bisector`" in setting and "here: `centroid`" in setting


def test_completion(client, tmp_path):
    path = tmp_path / "complete.fuzzy"
    text = SMALL.replace("    if dist is far then speed is fast\n", "    if dist is \n    table {\n"
                         "        dist -> speed\n        near \n    }\n")
    client.open(path, text)
    client.diagnostics(path.as_uri())

    def labels(line, character):
        return [i["label"] for i in client.request("textDocument/completion", at(path, line, character))["items"]]

    assert labels(4, len("    if dist is ")) == ["near", "far", "very", "somewhat", "extremely", "seldom", "any", "not"]
    assert labels(4, len("    if dist ")) == ["is"]
    assert labels(4, len("    if ")) == ["dist", "speed", "not"]
    assert labels(3, len("    if dist is near then ")) == ["speed"]
    assert labels(7, len("        near ")) == ["->"]
    assert labels(7, len("        ")) == ["-", "near", "far"]
    assert "rulebase" in labels(0, 0)


def test_definition_and_references_across_imports(client):
    nav, pt = RULES / "navigation.fuzzy", RULES / "path_tracking.fuzzy"
    nav_text, pt_text = nav.read_text(encoding="utf-8"), pt.read_text(encoding="utf-8")
    client.open(nav, nav_text)
    client.diagnostics(nav.as_uri())
    line, character = position_of(nav_text, "PT.Speed")
    [target] = client.request("textDocument/definition", at(nav, line, character + 4))
    assert target["uri"] == pt.as_uri()
    assert target["range"]["start"] == dict(zip(("line", "character"), position_of(pt_text, "Speed 0 .. 20")))
    client.open(pt, pt_text)
    client.diagnostics(pt.as_uri())
    line, character = position_of(pt_text, "Speed 0 .. 20")
    found = client.request("textDocument/references", {**at(pt, line, character), "context": {
        "includeDeclaration": False}})
    uris = [f["uri"] for f in found]
    assert uris.count(nav.as_uri()) == 1  # blend(LCA.K, LCA.Speed, PT.Speed); wheels(Speed, ...) is the controller's
    assert uris.count(pt.as_uri()) == 1  # the table header
    line, character = position_of(pt_text, "term VH")
    found = client.request("textDocument/references", {**at(pt, line, character + 5), "context": {
        "includeDeclaration": True}})
    assert len(found) == 1 + len(re.findall(r"-> \S+ +VH\n", pt_text))  # its term, and one cell a row


def test_document_symbols(client):
    path = RULES / "path_tracking.fuzzy"
    client.open(path, path.read_text(encoding="utf-8"))
    client.diagnostics(path.as_uri())
    [rulebase] = client.request("textDocument/documentSymbol", {"textDocument": {"uri": path.as_uri()}})
    assert rulebase["name"] == "path_tracking"
    assert [v["name"] for v in rulebase["children"]] == ["d", "a", "Speed", "Steer"]
    assert [t["name"] for t in rulebase["children"][0]["children"]] == ["NB", "NM", "N", "Z", "P", "PM", "PB"]


def test_formatting_is_fmt(client, tmp_path):
    path = tmp_path / "messy.fuzzy"
    text = "rulebase r {  input x 0..1 { partition A@0 B@1.0 }   # note\n output y 0 .. 1 {partition L@0 H@1 default 0}\n" \
           " IF x IS A THEN y is L\n}\n"
    client.open(path, text)
    client.diagnostics(path.as_uri())
    edits = client.request("textDocument/formatting", {"textDocument": {"uri": path.as_uri()},
                                                       "options": {"tabSize": 4, "insertSpaces": True}})
    assert apply(text, edits) == format_text(text, str(path))


def test_a_large_file_answers_an_edit_with_that_rules_diagnostics_first(client, tmp_path):
    path = tmp_path / "big.fuzzy"
    text = big_rulebase(3000)
    client.open(path, text)
    assert client.diagnostics(path.as_uri(), timeout=300) == []
    lines = text.split("\n")
    middle = 7 + 1500
    lines[middle] = lines[middle].replace("then o is", "then o is very").replace(" is NB ", " is NBB ", 1)
    assert " is NBB " in lines[middle]
    client.change(path, 2, full_change("\n".join(lines)))
    first = client.diagnostics(path.as_uri(), version=2, timeout=300)
    final = client.diagnostics(path.as_uri(), version=2, timeout=300)
    assert first == final
    assert [(d["message"], d["range"]["start"]["line"], d["relatedInformation"][0]["message"]) for d in final] == [
        ("'a' has no term 'NBB'", middle, "did you mean 'NB'?")]


EDITS = ["", "    if a is Z then o is Z", "  # comment", "    if a is", "and b is N", "    then o is P",
         "    if a iz N then o is P", "}", "    input q 0 .. 1 { partition A@0 B@1 }", '"x"',
         '    "label" if a is Z then o is PB', "    if b is N then o is Z weight 0.5"]


def test_rechecking_only_the_edited_rules_gives_a_full_checks_diagnostics():
    """Random edits to a file with errors and warnings (unknown terms, repeated and
    conflicting rules, an unused input): the server's analysis, which re-checks only
    the rules an edit made (check_memo), reports what a fresh check reports."""
    text = big_rulebase(40).replace("    input e", "    input q 0 .. 1 { partition A@0 B@1 }\n    input e")
    path, rnd = "/tmp/f.fuzzy", random.Random(7)
    memo_edits = EDITS[:3] + ["    if a is NBB then o is P", "    if a is NB and b is NB and c is NB and d is NB and e is NB "
                          "then o is PB", "    if q is A then o is Z"]
    workspace, start = Workspace(), text
    workspace.analyse(text, path, request=1)
    for request in range(2, 60):
        lines = (text if rnd.random() < 0.7 else start).split("\n")  # now and then back to a file that parses
        i, choice = rnd.randrange(7, len(lines) - 1), rnd.random()
        if choice < 0.4:
            lines[i] = rnd.choice(memo_edits)
        elif choice < 0.7:
            lines.insert(i, rnd.choice(memo_edits))
        else:
            del lines[i]
        text = "\n".join(lines)
        got = workspace.analyse(text, path, request=request).diagnostics
        assert got == Workspace().analyse(text, path).diagnostics, text
    assert workspace.caches[path].spliced > 10


@pytest.mark.parametrize("seed", range(3))
def test_incremental_parses_equal_full_parses(seed):
    """Random line edits, insertions and deletions: the cache's AST (or syntax
    error) is always the one a full parse gives, and some edits are splices."""
    text = big_rulebase(40).replace("    if a is NB and b is NB and c is NB and d is NB and e is NM",
                                    '    "desc"\n    if a is NB and b is NB and c is NB and d is NB and e is NM')
    cache, rnd = RuleCache(), random.Random(seed)
    cache.parse(text, "f.fuzzy")
    for _ in range(100):
        lines = cache.text.split("\n")
        i, choice = rnd.randrange(len(lines)), rnd.random()
        if choice < 0.4:
            lines[i] = rnd.choice(EDITS)
        elif choice < 0.7:
            lines.insert(i, rnd.choice(EDITS))
        else:
            del lines[i]
        new = "\n".join(lines)
        try:
            expected = parse(new, "f.fuzzy")
        except CompileError as error:
            expected = error.diagnostics
        try:
            got = cache.parse(new, "f.fuzzy")
        except CompileError as error:
            got = error.diagnostics
        assert got == expected, new
        if isinstance(expected, list) and rnd.random() < 0.5:
            cache.parse(text, "f.fuzzy")
    assert cache.spliced > 10
