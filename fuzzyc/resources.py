"""Where the grammar and the templates are, in a source checkout or an install.

In a checkout they are the top-level `grammars/` and `templates/` folders; a
wheel carries copies inside the package (see `pyproject.toml`), so the package
looks beside itself first.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"fuzzyc is installed without its '{name}' folder")


def grammar_path() -> Path:
    return data_dir("grammars") / "fuzzy.lark"
