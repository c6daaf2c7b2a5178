"""The abstract syntax of `.gr1` specifications: frozen dataclasses with positions.

Every node keeps the `Location` it was parsed from (excluded from equality, so
two parses of the same text in different places compare equal).  The compiler
(`specc.compiler`) consumes these nodes; nothing here knows about BDDs.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .errors import Location

__all__ = [
    "Expr", "Num", "BoolLit", "Name", "Member", "Index", "Call", "Next", "Unary",
    "Binary", "InRange", "InSet", "Temporal", "TemporalBinary", "Quant",
    "TBool", "TRange", "TEnum", "VarType", "Dim",
    "ConstDecl", "VarDecl", "DefineDecl", "Prop", "Block",
    "TSInit", "TSEdge", "TSBlock", "TSDecl", "Item", "Spec",
    "BOOL_OPS", "ARITH_OPS", "CMP_OPS",
]

_NOLOC = Location()


def _loc() -> Location:
    return field(default=_NOLOC, compare=False, repr=False)


BOOL_OPS = frozenset({"&", "|", "xor", "->", "<->"})
ARITH_OPS = frozenset({"+", "-", "*", "/", "%"})
CMP_OPS = frozenset({"=", "!=", "<", "<=", ">", ">="})


# ---- expressions ----------------------------------------------------------

@dataclass(frozen=True)
class Num:
    value: int
    loc: Location = _loc()


@dataclass(frozen=True)
class BoolLit:
    value: bool
    loc: Location = _loc()


@dataclass(frozen=True)
class Name:
    id: str
    loc: Location = _loc()


@dataclass(frozen=True)
class Member:
    """`ts.label`: the edge label `label` of transition system `ts`."""

    base: str
    member: str
    loc: Location = _loc()


@dataclass(frozen=True)
class Index:
    base: "Expr"
    index: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class Call:
    """A use of a parameterised `define`."""

    name: str
    args: tuple["Expr", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class Next:
    """`next(e)` or `e'`: the value of `e` in the next state."""

    expr: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class Unary:
    op: str  # "!" or "-"
    expr: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class Binary:
    op: str  # one of BOOL_OPS | ARITH_OPS | CMP_OPS
    left: "Expr"
    right: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class InRange:
    expr: "Expr"
    lo: "Expr"
    hi: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class InSet:
    expr: "Expr"
    members: tuple["Expr", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class Temporal:
    op: str  # "G", "F" or "X"  (`always` is G, `eventually` is F)
    expr: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class TemporalBinary:
    op: str  # "U" or "W"
    left: "Expr"
    right: "Expr"
    loc: Location = _loc()


@dataclass(frozen=True)
class Quant:
    kind: str  # "forall" or "exists"
    var: str
    lo: "Expr"
    hi: "Expr"
    body: "Expr"
    loc: Location = _loc()


Expr = Union[Num, BoolLit, Name, Member, Index, Call, Next, Unary, Binary,
             InRange, InSet, Temporal, TemporalBinary, Quant]


# ---- types ----------------------------------------------------------------

@dataclass(frozen=True)
class TBool:
    loc: Location = _loc()


@dataclass(frozen=True)
class TRange:
    lo: Expr
    hi: Expr
    loc: Location = _loc()


@dataclass(frozen=True)
class TEnum:
    values: tuple[str, ...]
    loc: Location = _loc()


VarType = Union[TBool, TRange, TEnum]


@dataclass(frozen=True)
class Dim:
    lo: Expr
    hi: Expr
    loc: Location = _loc()


# ---- declarations and properties -------------------------------------------

@dataclass(frozen=True)
class ConstDecl:
    name: str
    value: Expr
    loc: Location = _loc()


@dataclass(frozen=True)
class VarDecl:
    owner: str  # "env" or "sys"
    names: tuple[str, ...]
    dims: tuple[Dim, ...]
    type: VarType
    loc: Location = _loc()


@dataclass(frozen=True)
class DefineDecl:
    name: str
    params: tuple[str, ...]
    body: Expr
    loc: Location = _loc()


@dataclass(frozen=True)
class Prop:
    """`assume`/`guarantee` [name:] [init] formula."""

    kind: str  # "assume" or "guarantee"
    name: str | None
    init: bool
    body: Expr
    loc: Location = _loc()


@dataclass(frozen=True)
class Block:
    """`forall j in lo..hi { items }` at the top level."""

    var: str
    lo: Expr
    hi: Expr
    items: tuple["Item", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class TSInit:
    values: tuple[Expr, ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class TSEdge:
    label: str | None
    src: Expr
    dsts: tuple[Expr, ...]
    guard: Expr | None
    action: Expr | None
    loc: Location = _loc()


@dataclass(frozen=True)
class TSBlock:
    var: str
    lo: Expr
    hi: Expr
    items: tuple["TSInit | TSEdge | TSBlock", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class TSDecl:
    """A transition system owned by env or sys; its state is a variable named like it."""

    owner: str
    name: str
    type: VarType
    items: tuple[TSInit | TSEdge | TSBlock, ...]
    loc: Location = _loc()


Item = Union[ConstDecl, VarDecl, DefineDecl, Prop, Block, TSDecl]


@dataclass(frozen=True)
class Spec:
    items: tuple[Item, ...]
    file: str = "<input>"
    source: str = field(default="", compare=False, repr=False)
    # Spectra's monitors, (variable name, span of the `monitor` block): the importer
    # writes them as `sys` variables and guarantees, and the compiler checks that
    # each is complete, as Spectra does (compiler/monitor_complete.py)
    monitors: tuple[tuple[str, Location], ...] = field(default=(), compare=False, repr=False)
