"""Diagnostics: source locations, the root exception `SpeccError`, and warnings.

Every error a user can cause is a `SpeccError` subclass that carries a
`Location` (file, line, column) and renders the offending line with a caret,
the way compilers do.  Subclasses also inherit the builtin they resemble, as
lark does (`ConfigurationError(LarkError, ValueError)`), so callers that catch
`ValueError` keep working.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = [
    "Location",
    "SpeccError",
    "SpeccSyntaxError",
    "SpeccNameError",
    "SpeccTypeError",
    "SpeccRangeError",
    "SpeccGR1Error",
    "SpeccUsageError",
    "SpeccUnsupportedError",
    "Diagnostic",
    "render",
]


@dataclass(frozen=True)
class Location:
    """A span in a source text; lines and columns count from 1."""

    file: str = "<input>"
    line: int = 0
    column: int = 0
    end_line: int = 0
    end_column: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.column}"
        return self.file


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029]")


def render(message: str, loc: Location | None, source: str | None, *, kind: str = "error") -> str:
    """Format `message` as `file:line:col: kind: message` plus the line and a caret."""
    if loc is None:
        return f"{kind}: {message}"
    head = f"{loc}: {kind}: {message}"
    if not source or loc.line <= 0:
        return head
    # lines end at "\n" only, as the parser counts them (str.splitlines also splits at
    # \r, \f, \v, \x1c-\x1e, \x85, \u2028 and \u2029, and would show the wrong line)
    lines = source.split("\n")
    if loc.line > len(lines):
        return head
    # one column per character, as the parser counts: tabs and other control characters
    # are shown as one space each, so the caret stays under its column
    text = _CONTROL.sub(" ", lines[loc.line - 1].rstrip("\r"))
    col = max(loc.column, 1)
    width = 1
    if loc.end_line == loc.line and loc.end_column > loc.column:
        width = loc.end_column - loc.column
    width = max(1, min(width, len(text) - col + 2))
    return f"{head}\n  {loc.line:>4} | {text}\n       | {' ' * (col - 1)}{'^' * width}"


class SpeccError(Exception):
    """The root of every error specc reports to a user.

    `loc` says where, `source` (optional) is the text the location points into,
    used to show the line with a caret.
    """

    kind = "error"

    def __init__(self, message: str, loc: Location | None = None, *, source: str | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc
        self.source = source

    def with_source(self, source: str | None) -> "SpeccError":
        if self.source is None:
            self.source = source
        return self

    def render(self) -> str:
        return render(self.message, self.loc, self.source, kind=self.kind)

    def __str__(self) -> str:
        if self.loc is None:
            return self.message
        return f"{self.loc}: {self.message}"


class SpeccSyntaxError(SpeccError, SyntaxError):
    """The text does not follow the grammar."""

    kind = "syntax error"

    def __init__(self, message: str, loc: Location | None = None, *, source: str | None = None):
        SpeccError.__init__(self, message, loc, source=source)

    def __str__(self) -> str:  # SyntaxError overrides __str__; keep ours
        return SpeccError.__str__(self)


class SpeccNameError(SpeccError, NameError):
    """An undeclared or duplicate name."""

    kind = "name error"


class SpeccTypeError(SpeccError, TypeError):
    """An expression of the wrong type, or reading a variable it may not read."""

    kind = "type error"


class SpeccRangeError(SpeccError, ValueError):
    """A constant or index outside its range, or out-of-range arithmetic."""

    kind = "range error"


class SpeccGR1Error(SpeccError, ValueError):
    """A temporal formula that is not GR(1) and matches no translatable pattern."""

    kind = "not GR(1)"


class SpeccUsageError(SpeccError, ValueError):
    """Bad command-line usage or option values (not tied to a source location)."""

    kind = "usage error"


class SpeccUnsupportedError(SpeccError, ValueError):
    """A construct of a foreign format that specc does not (yet) import or export."""

    kind = "unsupported"


@dataclass(frozen=True)
class Diagnostic:
    """A warning: reported to the user, does not stop compilation."""

    message: str
    loc: Location | None = None
    code: str = "warning"

    def render(self, source: str | None = None) -> str:
        return render(self.message, self.loc, source, kind="warning")
