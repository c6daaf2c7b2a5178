"""Text a user chose (a spec's file name, its names), made safe to show in generated files.

`printable(text)` is `text` on one line of printable characters: a backslash
doubled, and every other character that is not printable (a newline, a
carriage return, a control character, a surrogate that stands for an
undecodable byte of a file name) written as its Python escape (`\\n`, `\\x1b`,
`\\udcff`).  The stamp of every generated file shows a file name so
(docs/codegen.md, "Determinism"), and so do the headers `specc convert` writes;
each back end then quotes that for its own comments and literals (Python
docstrings, C comments, DOT labels), so that nothing a name holds can end a
comment or a literal early and become code.
"""
from __future__ import annotations

__all__ = ["printable"]

_ESCAPES = {"\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}


def printable(text: str) -> str:
    """`text` as one line of printable characters (see the module docstring)."""
    if text.isprintable() and "\\" not in text:
        return text
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ch.isprintable():
            out.append(ch)
        else:
            n = ord(ch)
            out.append(f"\\x{n:02x}" if n < 0x100 else f"\\u{n:04x}" if n < 0x10000
                       else f"\\U{n:08x}")
    return "".join(out)
