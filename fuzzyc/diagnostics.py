"""Source positions and the messages a user reads about them.

Every error a user can cause in a .fuzzy file becomes a `Diagnostic` with a
`Span`; it renders as ``path:line:col: error: message`` followed by the
offending source line and a caret, the way compilers do.  Stages collect
diagnostics and raise one `CompileError` carrying all of them; only the CLI
turns that into an exit code.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field

ERROR = "error"
WARNING = "warning"
NOTE = "note"


@dataclass(frozen=True)
class Span:
    """Where something was written: 1-based line and column, and its length."""

    path: str
    line: int
    column: int
    length: int = 1

    def __str__(self) -> str:
        # line 0 stands for the whole file (it could not be read, say)
        return f"{self.path}:{self.line}:{self.column}" if self.line else self.path


@dataclass(frozen=True)
class Diagnostic:
    severity: str
    message: str
    span: Span | None = None
    hint: str | None = None

    def render(self, sources: dict[str, str] | None = None) -> str:
        """The text a user reads: location, message, source line and caret, hint."""
        where = f"{self.span}: " if self.span else ""
        lines = [f"{where}{self.severity}: {self.message}"]
        text = (sources or {}).get(self.span.path) if self.span else None
        if text is not None:
            source_lines = text.split("\n")  # as the parser counts lines
            if 1 <= self.span.line <= len(source_lines):
                line = source_lines[self.span.line - 1].rstrip("\r").expandtabs(1)
                lines.append(f"    {line}")
                width = max(1, min(self.span.length, len(line) - self.span.column + 1))
                lines.append("    " + " " * (self.span.column - 1) + "^" + "~" * (width - 1))
        if self.hint:
            lines.append(f"    {NOTE}: {self.hint}")
        return "\n".join(lines)


@dataclass
class Diagnostics:
    """An ordered collection that stages append to."""

    items: list[Diagnostic] = field(default_factory=list)

    def error(self, message: str, span: Span | None = None, hint: str | None = None) -> None:
        self.items.append(Diagnostic(ERROR, message, span, hint))

    def warning(self, message: str, span: Span | None = None, hint: str | None = None) -> None:
        self.items.append(Diagnostic(WARNING, message, span, hint))

    def extend(self, other: "Diagnostics") -> None:
        self.items.extend(other.items)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == WARNING]

    def raise_if_errors(self, sources: dict[str, str]) -> None:
        if self.errors:
            raise CompileError(list(self.items), sources)


class CompileError(Exception):
    """The input has errors; `diagnostics` says which and where."""

    def __init__(self, diagnostics: list[Diagnostic], sources: dict[str, str] | None = None):
        self.diagnostics = diagnostics
        self.sources = sources or {}
        super().__init__(self.render())

    def render(self) -> str:
        return "\n".join(d.render(self.sources) for d in self.diagnostics)


def did_you_mean(name: str, candidates) -> str | None:
    """A 'did you mean' hint for a misspelt name, or None when nothing is close."""
    candidates = list(candidates)
    close = difflib.get_close_matches(name, candidates, n=1, cutoff=0.5)
    if not close:
        lowered = {c.lower(): c for c in candidates}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    return f"did you mean '{close[0]}'?" if close else None
