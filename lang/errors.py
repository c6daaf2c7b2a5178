"""Diagnostics: source locations, the root exception `SpeccError`, and warnings.

Every error a user can cause is a `SpeccError` subclass that carries a
`Location` (file, line, column) and renders the offending line with a caret,
the way compilers do.  Subclasses also inherit the builtin they resemble, as
lark does (`ConfigurationError(LarkError, ValueError)`), so callers that catch
`ValueError` keep working.

Every error and warning has a code (`E010`, `W001`: the registry and the long
explanations are in `codes.py`, shown by `specc explain CODE`, as rustc's error
index).  A message renders as one short headline, `file:line:col: kind[CODE]:
message`, the source line with a caret, and at most one `= note:` line; the
story behind it is the code's explanation, not the headline.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from .quoting import printable

__all__ = [
    "Location",
    "inside",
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
        # the file name as the user chose it, on one line: a newline or an escape sequence
        # in it must not split or colour the headline (lang/quoting.py)
        if self.line:
            return f"{printable(self.file)}:{self.line}:{self.column}"
        return printable(self.file)


def inside(loc: Location, outer: Location) -> bool:
    """`loc` lies within the text span `outer` (a define or a `ts.label` expands text
    written elsewhere; a monitor's constraints lie in its block)."""
    return bool(loc.line and outer.line and outer.end_line
                and (outer.line, outer.column) <= (loc.line, loc.column)
                <= (outer.end_line, outer.end_column))


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029]")


def render(message: str, loc: Location | None, source: str | None, *, kind: str = "error",
           code: str | None = None, note: str | None = None) -> str:
    """Format `message` as `file:line:col: kind[CODE]: message` plus the line and a caret,
    and `note` (when given) on a last `= note:` line."""
    label = f"{kind}[{code}]" if code else kind
    head = f"{label}: {message}" if loc is None else f"{loc}: {label}: {message}"
    tail = f"\n       = note: {note}" if note else ""
    if loc is None or not source or loc.line <= 0:
        return head + tail
    # lines end at "\n" only, as the parser counts them (str.splitlines also splits at
    # \r, \f, \v, \x1c-\x1e, \x85, \u2028 and \u2029, and would show the wrong line)
    lines = source.split("\n")
    if loc.line > len(lines):
        return head + tail
    # one column per character, as the parser counts: tabs and other control characters
    # are shown as one space each, so the caret stays under its column
    text = _CONTROL.sub(" ", lines[loc.line - 1].rstrip("\r"))
    col = max(loc.column, 1)
    width = 1
    if loc.end_line == loc.line and loc.end_column > loc.column:
        width = loc.end_column - loc.column
    width = max(1, min(width, len(text) - col + 2))
    start = 0
    if len(text) > SHOWN:
        # a long line (a generated Slugs file has lines of 80,000 characters): show a
        # window of it around the column, marked with "..." where it is cut
        start = max(0, min(col - 1 - SHOWN // 3, len(text) - SHOWN))
        end = start + SHOWN
        text = ("..." if start else "") + text[start:end] + ("..." if end < len(text) else "")
        start -= 3 if start else 0
        width = max(1, min(width, end - (col - 1)))
    pad = " " * (col - 1 - start)
    return f"{head}\n  {loc.line:>4} | {text}\n       | {pad}{'^' * width}{tail}"


SHOWN = 100  # the most characters of a source line shown under a message


class SpeccError(Exception):
    """The root of every error specc reports to a user.

    `loc` says where, `source` (optional) is the text the location points into,
    used to show the line with a caret.  `code` names the entry of `codes.py`
    that explains the message (each class has a default; a raise site whose
    message means something more specific passes its own), `note` is an
    optional second line (an example, what to write instead).
    """

    kind = "error"
    code = "E090"

    def __init__(self, message: str, loc: Location | None = None, *, source: str | None = None,
                 code: str | None = None, note: str | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc
        self.source = source
        if code is not None:
            self.code = code
        self.note = note

    def with_source(self, source: str | None) -> "SpeccError":
        if self.source is None:
            self.source = source
        return self

    def render(self) -> str:
        return render(self.message, self.loc, self.source, kind=self.kind, code=self.code,
                      note=self.note)

    def __str__(self) -> str:
        if self.loc is None:
            return self.message
        return f"{self.loc}: {self.message}"


class SpeccSyntaxError(SpeccError, SyntaxError):
    """The text does not follow the grammar."""

    kind = "syntax error"
    code = "E001"

    def __init__(self, message: str, loc: Location | None = None, *, source: str | None = None,
                 code: str | None = None, note: str | None = None):
        SpeccError.__init__(self, message, loc, source=source, code=code, note=note)

    def __str__(self) -> str:  # SyntaxError overrides __str__; keep ours
        return SpeccError.__str__(self)


class SpeccNameError(SpeccError, NameError):
    """An undeclared or duplicate name."""

    kind = "name error"
    code = "E010"


class SpeccTypeError(SpeccError, TypeError):
    """An expression of the wrong type, or reading a variable it may not read."""

    kind = "type error"
    code = "E020"


class SpeccRangeError(SpeccError, ValueError):
    """A constant or index outside its range, or out-of-range arithmetic."""

    kind = "range error"
    code = "E040"


class SpeccGR1Error(SpeccError, ValueError):
    """A temporal formula that is not GR(1) and matches no translatable pattern."""

    kind = "not GR(1)"
    code = "E050"


class SpeccUsageError(SpeccError, ValueError):
    """Bad command-line usage or option values (not tied to a source location)."""

    kind = "usage error"
    code = "E064"


class SpeccUnsupportedError(SpeccError, ValueError):
    """A construct of a foreign format that specc does not (yet) import or export."""

    kind = "unsupported"
    code = "E070"


@dataclass(frozen=True)
class Diagnostic:
    """A warning: reported to the user, does not stop compilation.

    `message` is the headline (short: the long story is the explanation of
    `code` in `codes.py`), `note` an optional second line."""

    message: str
    loc: Location | None = None
    code: str = "W000"  # every warning passes its own; W000 is no entry (a test checks)
    note: str | None = None

    def render(self, source: str | None = None) -> str:
        return render(self.message, self.loc, source, kind="warning", code=self.code,
                      note=self.note)
