"""The core IR: typed, fully expanded formulas over declared variables.

After elaboration (`elaborate.py`) no constants, defines, quantifiers, arrays or
enum names remain: Boolean formulas are built from `BVar`, `Not`, `And`, `Or`,
`Xor`, `Iff`, comparisons `Cmp` between integer terms, and the temporal
operators `Temp` (G, F, X) and `TempBin` (U, W).  `nxt` on a variable means its
value in the next state.  Integer terms (`IVar`, `IConst`, `Add`, `Mul`) have
exact, unbounded integer semantics; enumerations are integers 0..k-1.

Smart constructors fold constants, so a formula that is constant after
substitution becomes a `BConst`.  Every node keeps the source location of the
text it came from, for diagnostics.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator, Union

from specc.lang.errors import Location
from specc.lang.walk import preorder

__all__ = [
    "BConst", "BVar", "Not", "And", "Or", "Xor", "Iff", "Cmp", "Temp", "TempBin",
    "IConst", "IVar", "Add", "Mul", "Formula", "Term",
    "TRUE", "FALSE", "mk_not", "mk_and", "mk_or", "mk_implies", "mk_iff", "mk_xor",
    "mk_cmp", "mk_add", "mk_mul", "mk_neg", "walk", "variables", "has_next", "has_temporal",
    "shift_next", "interval",
]

_NOLOC = Location()


def _loc():
    return field(default=_NOLOC, compare=False, repr=False)


@dataclass(frozen=True)
class BConst:
    value: bool
    loc: Location = _loc()


@dataclass(frozen=True)
class BVar:
    name: str
    nxt: bool = False
    loc: Location = _loc()


@dataclass(frozen=True)
class Not:
    arg: "Formula"
    loc: Location = _loc()


@dataclass(frozen=True)
class And:
    args: tuple["Formula", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class Or:
    args: tuple["Formula", ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class Xor:
    left: "Formula"
    right: "Formula"
    loc: Location = _loc()


@dataclass(frozen=True)
class Iff:
    left: "Formula"
    right: "Formula"
    loc: Location = _loc()


@dataclass(frozen=True)
class Cmp:
    op: str  # = != < <= > >=
    left: "Term"
    right: "Term"
    loc: Location = _loc()


@dataclass(frozen=True)
class Temp:
    op: str  # G F X
    arg: "Formula"
    loc: Location = _loc()


@dataclass(frozen=True)
class TempBin:
    op: str  # U W
    left: "Formula"
    right: "Formula"
    loc: Location = _loc()


@dataclass(frozen=True)
class IConst:
    value: int
    loc: Location = _loc()


@dataclass(frozen=True)
class IVar:
    """An integer or enumeration variable with its declared range lo..hi."""

    name: str
    lo: int
    hi: int
    nxt: bool = False
    loc: Location = _loc()


@dataclass(frozen=True)
class Add:
    left: "Term"
    right: "Term"
    loc: Location = _loc()


@dataclass(frozen=True)
class Mul:
    factor: int
    arg: "Term"
    loc: Location = _loc()


Formula = Union[BConst, BVar, Not, And, Or, Xor, Iff, Cmp, Temp, TempBin]
Term = Union[IConst, IVar, Add, Mul]


def _cache_hash(cls):
    """Memoise the structural hash of a composite node.

    Formulas may be DAGs: the elaborator shares the IR of a parameterless `define`
    among its uses (imported Slugs memory buffers recall subformulas many times).
    The bit-blaster caches by formula, and a dataclass hash recomputed through the
    whole DAG at every lookup would take exponential time.  Pickled nodes drop the
    memo (string hashes differ between processes).
    """
    structural = cls.__hash__

    def __hash__(self):
        h = self.__dict__.get("_hash")
        if h is None:
            h = structural(self)
            object.__setattr__(self, "_hash", h)
        return h

    def __getstate__(self):
        state = dict(self.__dict__)
        state.pop("_hash", None)
        return state

    cls.__hash__ = __hash__
    cls.__getstate__ = __getstate__
    return cls


for _cls in (Not, And, Or, Xor, Iff, Cmp, Temp, TempBin, Add, Mul):
    _cache_hash(_cls)

TRUE = BConst(True)
FALSE = BConst(False)


# ---- smart constructors (constant folding) -----------------------------------

def mk_not(a: Formula, loc: Location = _NOLOC) -> Formula:
    if isinstance(a, BConst):
        return BConst(not a.value, loc)
    if isinstance(a, Not):
        return a.arg
    return Not(a, loc)


def mk_and(args, loc: Location = _NOLOC) -> Formula:
    out: list[Formula] = []
    for a in args:
        if isinstance(a, BConst):
            if not a.value:
                return BConst(False, loc)
            continue
        if isinstance(a, And):
            out.extend(a.args)
        else:
            out.append(a)
    if not out:
        return BConst(True, loc)
    if len(out) == 1:
        return out[0]
    return And(tuple(out), loc)


def mk_or(args, loc: Location = _NOLOC) -> Formula:
    out: list[Formula] = []
    for a in args:
        if isinstance(a, BConst):
            if a.value:
                return BConst(True, loc)
            continue
        if isinstance(a, Or):
            out.extend(a.args)
        else:
            out.append(a)
    if not out:
        return BConst(False, loc)
    if len(out) == 1:
        return out[0]
    return Or(tuple(out), loc)


def mk_implies(a: Formula, b: Formula, loc: Location = _NOLOC) -> Formula:
    return mk_or([mk_not(a, loc), b], loc)


def mk_iff(a: Formula, b: Formula, loc: Location = _NOLOC) -> Formula:
    if isinstance(a, BConst) and isinstance(b, BConst):
        return BConst(a.value == b.value, loc)
    if isinstance(a, BConst):
        return b if a.value else mk_not(b, loc)
    if isinstance(b, BConst):
        return a if b.value else mk_not(a, loc)
    return Iff(a, b, loc)


def mk_xor(a: Formula, b: Formula, loc: Location = _NOLOC) -> Formula:
    if isinstance(a, BConst) or isinstance(b, BConst):
        return mk_not(mk_iff(a, b, loc), loc)
    return Xor(a, b, loc)


_CMP = {"=": lambda x, y: x == y, "!=": lambda x, y: x != y, "<": lambda x, y: x < y,
        "<=": lambda x, y: x <= y, ">": lambda x, y: x > y, ">=": lambda x, y: x >= y}


def mk_cmp(op: str, a: Term, b: Term, loc: Location = _NOLOC) -> Formula:
    if isinstance(a, IConst) and isinstance(b, IConst):
        return BConst(_CMP[op](a.value, b.value), loc)
    lo_a, hi_a = interval(a)
    lo_b, hi_b = interval(b)
    # decided by the ranges alone: fold, so the BDD never sees it
    if all(_CMP[op](x, y) for x in (lo_a, hi_a) for y in (lo_b, hi_b)) and op in ("<", "<=", ">", ">="):
        return BConst(True, loc)
    if op in ("<", "<=", ">", ">=") and not any(_CMP[op](x, y) for x in (lo_a, hi_a) for y in (lo_b, hi_b)):
        return BConst(False, loc)
    if op in ("=", "!=") and (hi_a < lo_b or hi_b < lo_a):
        return BConst(op == "!=", loc)
    return Cmp(op, a, b, loc)


def mk_add(a: Term, b: Term, loc: Location = _NOLOC) -> Term:
    if isinstance(a, IConst) and isinstance(b, IConst):
        return IConst(a.value + b.value, loc)
    if isinstance(b, IConst) and b.value == 0:
        return a
    if isinstance(a, IConst) and a.value == 0:
        return b
    return Add(a, b, loc)


def mk_mul(c: int, a: Term, loc: Location = _NOLOC) -> Term:
    if isinstance(a, IConst):
        return IConst(c * a.value, loc)
    if c == 0:
        return IConst(0, loc)
    if c == 1:
        return a
    if isinstance(a, Mul):
        return mk_mul(c * a.factor, a.arg, loc)
    return Mul(c, a, loc)


def mk_neg(a: Term, loc: Location = _NOLOC) -> Term:
    return mk_mul(-1, a, loc)


# ---- queries ------------------------------------------------------------------

def children(n) -> tuple:
    if isinstance(n, (Not, Temp)):
        return (n.arg,)
    if isinstance(n, (And, Or)):
        return n.args
    if isinstance(n, (Xor, Iff, Cmp, TempBin, Add)):
        return (n.left, n.right)
    if isinstance(n, Mul):
        return (n.arg,)
    return ()


def walk(n) -> Iterator:
    """All nodes of `n`, pre-order; a subformula shared by several parents (a formula
    may be a DAG: see `_cache_hash`) is visited once."""
    return preorder([n], children)


def variables(n) -> set[tuple[str, bool]]:
    """The (name, is_next) pairs read by `n`."""
    return {(x.name, x.nxt) for x in walk(n) if isinstance(x, (BVar, IVar))}


def has_next(n) -> bool:
    return any(isinstance(x, (BVar, IVar)) and x.nxt for x in walk(n)) or \
        any(isinstance(x, Temp) and x.op == "X" for x in walk(n))


def has_temporal(n) -> bool:
    return any(isinstance(x, (Temp, TempBin)) for x in walk(n))


def interval(t: Term) -> tuple[int, int]:
    """The range of values an integer term can take (from declared ranges)."""
    if isinstance(t, IConst):
        return t.value, t.value
    if isinstance(t, IVar):
        return t.lo, t.hi
    if isinstance(t, Add):
        a, b = interval(t.left), interval(t.right)
        return a[0] + b[0], a[1] + b[1]
    if isinstance(t, Mul):
        lo, hi = interval(t.arg)
        x, y = t.factor * lo, t.factor * hi
        return min(x, y), max(x, y)
    raise TypeError(f"not a term: {t!r}")


def shift_next(n, loc: Location | None = None):
    """`n` evaluated one step later: every variable becomes its next value.

    Returns None if `n` already reads a next value (two steps are not allowed).
    """
    if isinstance(n, (BVar, IVar)):
        if n.nxt:
            return None
        return type(n)(**{**n.__dict__, "nxt": True})
    if isinstance(n, (BConst, IConst)):
        return n
    if isinstance(n, (Temp, TempBin)):
        return None
    kids = children(n)
    shifted = [shift_next(k) for k in kids]
    if any(s is None for s in shifted):
        return None
    if isinstance(n, Not):
        return Not(shifted[0], n.loc)
    if isinstance(n, And):
        return And(tuple(shifted), n.loc)
    if isinstance(n, Or):
        return Or(tuple(shifted), n.loc)
    if isinstance(n, Mul):
        return Mul(n.factor, shifted[0], n.loc)
    return type(n)(*( [n.op] if hasattr(n, "op") else []), *shifted, n.loc)
