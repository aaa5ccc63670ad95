"""Interoperability: IEC 61131-7 FCL and fuzzylite's FLL, to and from .fuzzy.

    import_fcl(text, path) -> .fuzzy text      export_fcl(program_or_rulebase) -> FCL text
    import_fll(text, path) -> .fuzzy text      export_fll(program_or_rulebase) -> FLL text

Importers return .fuzzy source formatted like a hand-written file (rules as a
table when they are all plain conjunctions), already checked by fuzzyc; whatever
is malformed or cannot be represented is a `fuzzyc.CompileError` whose
diagnostic names the construct and its line and column in the imported file.
Names that are not valid .fuzzy names are renamed (invalid characters become
'_', a leading digit gets a leading '_', the rule words if/then/is/not/and/or/
weight get a trailing '_'); the header comment of the result lists them.
"""

from __future__ import annotations

from pathlib import Path

from .fcl import export_fcl, import_fcl, import_fcl_with_warnings
from .fis import export_fis, import_fis, import_fis_with_warnings
from .fll import export_fll, import_fll, import_fll_with_warnings

# the interchange formats, by file suffix
FORMATS = ("fcl", "fll", "fis")

__all__ = ["FORMATS", "export", "export_fis", "export_fcl", "export_fll", "import_file", "import_fcl", "import_fcl_with_warnings",
           "import_fis", "import_fis_with_warnings",
           "import_fll", "import_fll_with_warnings", "import_text"]


def import_text(text: str, path: str, format: str | None = None, block: str | None = None):
    """(.fuzzy text, warnings) from FCL or FLL text; the format from the suffix unless
    given; `block`: FCL's one FUNCTION_BLOCK to import (KeyError if there is none)."""
    fmt = (format or Path(path).suffix.lstrip(".")).lower()
    if fmt == "fcl":
        return import_fcl_with_warnings(text, path, block)
    if fmt == "fll":
        return import_fll_with_warnings(text, path)
    if fmt == "fis":
        return import_fis_with_warnings(text, path)
    raise ValueError(f"unknown interchange format '{fmt}' ({', '.join(FORMATS)})")


def import_file(path: str | Path, format: str | None = None):
    """(.fuzzy text, warnings) from an .fcl or .fll file."""
    from ..textfile import read_text

    return import_text(read_text(path), str(path), format)


def export(program_or_rulebase, format: str, rulebase: str | None = None, dialect: str = "iec") -> str:
    """FCL, FLL or .fis text of a rule base (FCL in the standard's, jFuzzyLogic's or fuzzylite's dialect)."""
    if format.lower() == "fcl":
        return export_fcl(program_or_rulebase, rulebase, dialect)
    if format.lower() == "fll":
        return export_fll(program_or_rulebase, rulebase)
    if format.lower() == "fis":
        return export_fis(program_or_rulebase, rulebase)
    raise ValueError(f"unknown interchange format '{format}' (fcl or fll)")
