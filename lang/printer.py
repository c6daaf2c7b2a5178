"""Printing the AST of `specc.lang.ast` as `.gr1` text that parses back to the same AST.

    format_expr(e) -> str          an expression, with the fewest parentheses the
                                   grammar needs (precedence and associativity
                                   of `grammar.lark`)
    format_item(item) -> str       one declaration or property (may span lines)
    format_spec(spec, notes=...)   a whole spec; `notes` puts comment lines
                                   before chosen items

`parse(format_spec(s))` equals `s` up to locations (the tests check this on
every example, every documented snippet and random specs).  Two spellings are
normalised: `e'` is printed for `next(e)` when `e` is a name (or an indexed
name), and a property's outermost `G`/`G F` are printed as `always`/`always
eventually`.  The printer is iterative, so a deep AST does not overflow
Python's stack; note that `parse` refuses text nested more than
`parser.MAX_NESTING` levels, so a converter producing very deep formulas
should cut them into defines first (`specc.lang.slugs.to_gr1` does).
"""
from __future__ import annotations

from typing import Callable, Mapping, Sequence

from . import ast as A
from .quoting import printable
from .walk import fold

__all__ = ["format_expr", "format_item", "format_spec", "format_type"]

# precedence levels, loosest first (grammar.lark: expr .. atom)
_QUANT, _IFF, _IMP, _OR, _AND, _UNTIL, _UNARY, _CMP, _ADD, _MUL, _NEG, _POST, _ATOM = range(1, 14)

_LEVEL = {"<->": _IFF, "->": _IMP, "|": _OR, "xor": _OR, "&": _AND,
          "+": _ADD, "-": _ADD, "*": _MUL, "/": _MUL, "%": _MUL}
_RIGHT_ASSOC = {"<->", "->"}


def _paren(text: str, prec: int, need: int) -> str:
    return text if prec >= need else f"({text})"


def _children(e) -> list:
    """The sub-expressions `_combine` needs rendered, in order."""
    if isinstance(e, (A.Num, A.BoolLit, A.Name, A.Member)):
        return []
    if isinstance(e, A.Index):
        return [e.base, e.index]
    if isinstance(e, A.Call):
        return list(e.args)
    if isinstance(e, (A.Next, A.Unary, A.Temporal)):
        return [e.expr]
    if isinstance(e, (A.Binary, A.TemporalBinary)):
        return [e.left, e.right]
    if isinstance(e, A.InRange):
        return [e.expr, e.lo, e.hi]
    if isinstance(e, A.InSet):
        return [e.expr, *e.members]
    if isinstance(e, A.Quant):
        return [e.lo, e.hi, e.body]
    raise TypeError(f"not an expression: {e!r}")


def _combine(e, kids: list[tuple[str, int]]) -> tuple[str, int]:
    """The text and precedence of `e`, given those of its children."""
    if isinstance(e, A.Num):
        return (str(e.value), _ATOM) if e.value >= 0 else (str(e.value), _NEG)
    if isinstance(e, A.BoolLit):
        return ("true" if e.value else "false"), _ATOM
    if isinstance(e, A.Name):
        return e.id, _ATOM
    if isinstance(e, A.Member):
        return f"{e.base}.{e.member}", _ATOM
    if isinstance(e, A.Index):
        (b, bp), (i, _ip) = kids
        return f"{_paren(b, bp, _ATOM)}[{i}]", _ATOM
    if isinstance(e, A.Call):
        return f"{e.name}({', '.join(t for t, _p in kids)})", _ATOM
    if isinstance(e, A.Next):
        (t, p), = kids
        if isinstance(e.expr, (A.Name, A.Index, A.Member)):
            return t + "'", _POST
        return f"next({t})", _ATOM
    if isinstance(e, A.Unary):
        (t, p), = kids
        if e.op == "!":
            return "!" + _paren(t, p, _UNARY), _UNARY
        return "-" + _paren(t, p, _NEG), _NEG
    if isinstance(e, A.Temporal):
        (t, p), = kids
        return f"{e.op} {_paren(t, p, _UNARY)}", _UNARY
    if isinstance(e, A.TemporalBinary):
        (l, lp), (r, rp) = kids
        return f"{_paren(l, lp, _UNARY)} {e.op} {_paren(r, rp, _UNTIL)}", _UNTIL
    if isinstance(e, A.Binary):
        (l, lp), (r, rp) = kids
        if e.op in A.CMP_OPS:
            return f"{_paren(l, lp, _ADD)} {e.op} {_paren(r, rp, _ADD)}", _CMP
        level = _LEVEL[e.op]
        if e.op in _RIGHT_ASSOC:
            return f"{_paren(l, lp, level + 1)} {e.op} {_paren(r, rp, level)}", level
        right_need = _NEG if level == _MUL else level + 1
        return f"{_paren(l, lp, level)} {e.op} {_paren(r, rp, right_need)}", level
    if isinstance(e, A.InRange):
        (x, xp), (lo, lop), (hi, hip) = kids
        return (f"{_paren(x, xp, _ADD)} in {_paren(lo, lop, _ADD)}..{_paren(hi, hip, _ADD)}",
                _CMP)
    if isinstance(e, A.InSet):
        (x, xp), *ms = kids
        return f"{_paren(x, xp, _ADD)} in {{{', '.join(_paren(t, p, _ADD) for t, p in ms)}}}", \
            _CMP
    if isinstance(e, A.Quant):
        (lo, lop), (hi, hip), (b, _bp) = kids
        return (f"{e.kind} {e.var} in {_paren(lo, lop, _ADD)}..{_paren(hi, hip, _ADD)}: {b}",
                _QUANT)
    raise TypeError(f"not an expression: {e!r}")  # pragma: no cover


def _render(e) -> tuple[str, int]:
    """The text and precedence of `e`, bottom-up (`fold`: deep ASTs must not recurse)."""
    return fold(e, _children, _combine)


def format_expr(e: A.Expr) -> str:
    """`e` as `.gr1` text (parenthesised only where the grammar needs it)."""
    return _render(e)[0]


def _arith(e: A.Expr) -> str:
    t, p = _render(e)
    return _paren(t, p, _ADD)


def format_type(t: A.VarType) -> str:
    if isinstance(t, A.TBool):
        return "bool"
    if isinstance(t, A.TRange):
        return f"{_arith(t.lo)}..{_arith(t.hi)}"
    if isinstance(t, A.TEnum):
        return "{" + ", ".join(t.values) + "}"
    raise TypeError(f"not a type: {t!r}")


def _prop_body(e: A.Expr) -> str:
    if isinstance(e, A.Temporal) and e.op == "G":
        inner = e.expr
        if isinstance(inner, A.Temporal) and inner.op == "F":
            return "always eventually " + format_expr(inner.expr)
        return "always " + format_expr(inner)
    if isinstance(e, A.Temporal) and e.op == "F":
        return "eventually " + format_expr(e.expr)
    return format_expr(e)


def _ts_lines(item, indent: str) -> list[str]:
    if isinstance(item, A.TSInit):
        return [indent + "init " + ", ".join(_arith(v) for v in item.values)]
    if isinstance(item, A.TSEdge):
        s = indent + "edge "
        if item.label is not None:
            s += item.label + ": "
        s += f"{_arith(item.src)} -> " + ", ".join(_arith(d) for d in item.dsts)
        if item.guard is not None:
            s += " when " + format_expr(item.guard)
        if item.action is not None:
            s += " do " + format_expr(item.action)
        return [s]
    if isinstance(item, A.TSBlock):
        return _nested(_forall(item), item.items, _ts_lines, indent)
    raise TypeError(f"not a transition-system item: {item!r}")


def _forall(block: A.Block | A.TSBlock) -> str:
    return f"forall {block.var} in {_arith(block.lo)}..{_arith(block.hi)}"


def _nested(head: str, items: Sequence, lines: Callable[..., list[str]],
            indent: str) -> list[str]:
    """`head {`, then the `lines` of each item indented one more level, then `}`."""
    out = [f"{indent}{head} {{"]
    for sub in items:
        out += lines(sub, indent + "  ")
    return out + [indent + "}"]


def _item_lines(item, indent: str = "") -> list[str]:
    if isinstance(item, A.ConstDecl):
        return [f"{indent}const {item.name} = {format_expr(item.value)}"]
    if isinstance(item, A.VarDecl):
        dims = "".join(f"[{_arith(d.lo)}..{_arith(d.hi)}]" for d in item.dims)
        return [f"{indent}{item.owner} {', '.join(item.names)}{dims} : {format_type(item.type)}"]
    if isinstance(item, A.DefineDecl):
        params = f"({', '.join(item.params)})" if item.params else ""
        return [f"{indent}define {item.name}{params} := {format_expr(item.body)}"]
    if isinstance(item, A.Prop):
        s = f"{indent}{item.kind} "
        if item.name is not None:
            s += item.name + ": "
        if item.init:
            s += "init "
        return [s + _prop_body(item.body)]
    if isinstance(item, A.Block):
        return _nested(_forall(item), item.items, _item_lines, indent)
    if isinstance(item, A.TSDecl):
        return _nested(f"{item.owner} ts {item.name} : {format_type(item.type)}", item.items,
                       _ts_lines, indent)
    raise TypeError(f"not an item: {item!r}")


def format_item(item: A.Item) -> str:
    """One item (declaration, define, property, block, transition system) as text."""
    return "\n".join(_item_lines(item))


def _comment(text: str) -> str:
    # a comment ends at a newline: each line of the text (as an editor breaks it, at a
    # carriage return too) is a comment of its own, so that nothing in it (a file name
    # in a header) becomes spec text
    lines = text.splitlines()
    if text and lines != [text]:
        return "\n".join(_comment(line) for line in lines)
    if not text.isprintable():  # a control character, an undecodable byte of a file name
        text = printable(text)
    if text.startswith("#"):
        return text
    return "# " + text if text else "#"


def format_spec(spec: A.Spec, *, notes: Mapping[int, Sequence[str]] | None = None,
                header: Sequence[str] = (), footer: Sequence[str] = ()) -> str:
    """The spec as `.gr1` text, one item per line.

    `notes[i]` are comment lines printed before item `i` (a blank line first, so
    they read as a heading); `header` and `footer` are comment lines at the top
    and at the end.  A note line that already starts with `#` is kept as is.
    """
    notes = notes or {}
    out = [_comment(h) for h in header]
    for i, item in enumerate(spec.items):
        if i in notes:
            if out and out[-1] != "":
                out.append("")
            out += [_comment(n) for n in notes[i]]
        out += _item_lines(item)
    if footer:
        out.append("")
        out += [_comment(f) for f in footer]
    return "\n".join(out) + "\n"
