"""A Spectra spec printed as readable `.gr1` (`specc convert X.spectra --to gr1`).

    gr1_spec(spec) -> Spec                        the translation with `.gr1` spellings
    comments(text) -> [(line, text)]              the comments of a Spectra file
    comment_notes(spec, text) -> (notes, footer)  for `printer.format_spec`

The translation (`translate.py`) is already the `.gr1` AST; printing it needs two
things more.  Names: a Spectra name that is a `.gr1` keyword (`edge`, `W`,
`init`, ...) gets a trailing `_` (`edge_`, a numeric suffix on a clash, as the
Slugs importer does), and a property label of a parametric property (`serve[0]`)
is written `serve_0` (a `.gr1` label is an identifier); a negative number is
written `-1`, which `.gr1` reads as a negation.  Comments: each comment of the
main file goes before the first translated item that comes from a later line
(the translation reorders items: constants, variables, defines, then
properties, so a comment stays with the declaration or property written after
it); comments after the last item are the footer.  Comments of imported files
(the pattern library) are not copied.
"""
from __future__ import annotations

import dataclasses
import re

from .. import ast as A
from ..slugs.slugsin import Names, _keywords
from .parser import _TOKEN
from .translate import _map

__all__ = ["gr1_spec", "comments", "comment_notes"]


def _declared(spec: A.Spec) -> list[str]:
    out: list[str] = []
    for item in spec.items:
        if isinstance(item, A.VarDecl):
            out += item.names
            if isinstance(item.type, A.TEnum):
                out += item.type.values
        elif isinstance(item, (A.ConstDecl, A.DefineDecl)):
            out.append(item.name)
            if isinstance(item, A.DefineDecl):
                out += item.params
    return out


def gr1_spec(spec: A.Spec) -> A.Spec:
    """`spec` (a translated Spectra spec) with names and numbers `.gr1` can print."""
    declared = _declared(spec)
    names = Names(declared)
    for n in declared:
        names.add(n)
    labels = Names()
    keywords = _keywords()

    def name(n: str) -> str:  # a bound variable that is a keyword is renamed too
        return names.of[n] if n in names.of else names.add(n) if n in keywords else n

    def fix(x):
        if isinstance(x, A.Num) and x.value < 0:
            return A.Unary("-", A.Num(-x.value, x.loc), x.loc)
        if not dataclasses.is_dataclass(x):
            return x
        changes: dict[str, object] = {}
        for fld in ("id", "name", "var"):  # Name, Call, Quant, Block, Const/DefineDecl
            v = getattr(x, fld, None)
            if isinstance(v, str) and not isinstance(x, A.Prop) and name(v) != v:
                changes[fld] = name(v)
        for fld in ("names", "params", "values"):  # VarDecl, DefineDecl, TEnum
            v = getattr(x, fld, None)
            if isinstance(v, tuple) and any(name(n) != n for n in v):
                changes[fld] = tuple(name(n) for n in v)
        if isinstance(x, A.Prop) and x.name is not None:
            changes["name"] = labels.add(re.sub(r"\]$", "", x.name.replace("][", "_")
                                                .replace("[", "_")))
        return _map(dataclasses.replace(x, **changes) if changes else x, fix)

    return dataclasses.replace(spec, items=tuple(fix(i) for i in spec.items))


def comments(text: str) -> list[tuple[int, str]]:
    """(line, text) of each comment of `text` (`//`, `--`, `/* */`), its marker removed;
    a block comment gives one entry per line."""
    out: list[tuple[int, str]] = []
    line, pos = 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:  # the parser has reported it already; comments up to here
            break
        s = m.group()
        if m.lastgroup == "comment":
            block = s.startswith("/*")
            for k, part in enumerate((s[2:-2] if block else s[2:]).split("\n")):
                part = part.strip().lstrip("*").strip() if block else part.strip()
                if part or not block:
                    out.append((line + k, part))
        line += s.count("\n")
        pos = m.end()
    return out


def comment_notes(spec: A.Spec, text: str) -> tuple[dict[int, list[str]], list[str]]:
    """The notes (item index -> comment lines) and footer lines that put the comments of
    `text`, the main file of `spec`, before the items written after them."""
    starts = sorted((item.loc.line, i) for i, item in enumerate(spec.items)
                    if item.loc.line and item.loc.file == spec.file)
    notes: dict[int, list[str]] = {}
    footer: list[str] = []
    for line, body in comments(text):
        after = next((i for first, i in starts if first >= line), None)
        (footer if after is None else notes.setdefault(after, [])).append(body)
    return notes, footer
