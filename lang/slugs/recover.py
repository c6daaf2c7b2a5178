"""Integer recovery for Slugs imports: bit families read back as integers.

The `.slugsin` importer gives every bit its own Boolean; `to_gr1.py` prints
the result as readable `.gr1`, and this module does the part of that which
changes how formulas look, never what they mean (`to_gr1.py`'s docstring
states the rules): it finds the bit families `x@0.lo.hi`, `x@1`, ... that
Slugs' structured compiler wrote for one integer `x : lo..hi` (with the range
constraints that make exactly its values reachable), evaluates subformulas
over recovered integers on all their values and prints them as comparisons,
sums or set membership, and folds constants.
"""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

from .. import ast as A
from ..errors import Location, SpeccRangeError
from ..numbers import int_literal
from ..walk import fold
from .slugsin import Names, _keywords, balanced

__all__ = ["MAX_TABLE_BITS"]  # the rest is for to_gr1.py, which prints what is recovered

MAX_TABLE_BITS = 14  # integer subformulas over more bits than this are left bit-level
_BIT0 = re.compile(r"(.+)@0\.(\d+)\.(\d+)\Z")


# ---- evaluating imported formulas ------------------------------------------------------

def _kids(e) -> tuple:
    if isinstance(e, (A.Unary, A.Next)):
        return (e.expr,)
    if isinstance(e, A.Binary):
        return (e.left, e.right)
    return ()


def _connective(e) -> bool:
    """Is `e` a `!`, `&`, `|`, `->` or `<->` (the connectives printed as they are)?"""
    return isinstance(e, A.Unary) or (isinstance(e, A.Binary)
                                      and e.op in ("&", "|", "->", "<->"))


def _ref(e):
    """(gr1 name, primed) if `e` is a variable reference, else None."""
    if isinstance(e, A.Name):
        return e.id, False
    if isinstance(e, A.Next) and isinstance(e.expr, A.Name):
        return e.expr.id, True
    return None


@dataclass
class _Int:
    name: str  # the recovered integer's .gr1 name
    owner: str
    lo: int
    hi: int
    bits: list[str]  # .gr1 names of the bit variables, least significant first
    decl_index: int  # item index of bit 0's declaration

    @property
    def width(self) -> int:
        return len(self.bits)


class _Recovery:
    """Integer recovery and constant folding over the items of an imported slugsin spec."""

    def __init__(self, items: list, ints: dict[str, _Int], names: Names):
        self.items = items
        self.ints = ints
        self.bit_of: dict[str, tuple[_Int, int]] = {b: (v, i) for v in ints.values()
                                                    for i, b in enumerate(v.bits)}
        self.defines = {d.name: d for d in items if isinstance(d, A.DefineDecl)}
        self.names = names
        self.support_memo: dict[int, frozenset | None] = {}
        self.structural_memo: dict[int, bool] = {}
        self.nice_memo: dict[int, object] = {}
        self.points_memo: dict = {}
        self.regrouped: set[int] = set()
        self._keep: list = []  # nodes whose id() is memoised must stay alive
        self.bit_defines: dict[tuple[str, int], str] = {}
        self.new_defines: list[A.DefineDecl] = []

    # ---- supports: the (integer, primed) pairs a formula reads, None if it reads more
    def support(self, e) -> frozenset | None:
        """Memoised by node identity."""
        return fold(e, self._operands, self._support_of, self.support_memo)

    def _body(self, n):
        """The body of the define `n` recalls (an unprimed reference to it), else None."""
        r = _ref(n)
        if r is not None and not r[1] and r[0] in self.defines:
            return self.defines[r[0]].body
        return None

    def _operands(self, n) -> tuple:
        """What the folds over an imported formula compute `n`'s value from: the body of
        a define it recalls, nothing for a variable, else the operands of a Boolean
        operator."""
        if _ref(n) is not None:
            body = self._body(n)
            return () if body is None else (body,)
        return _kids(n) if isinstance(n, (A.Unary, A.Binary)) else ()

    def _support_of(self, n, kids: list) -> frozenset | None:
        if self._body(n) is not None:
            return kids[0]
        r = _ref(n)
        if r is not None:
            hit = self.bit_of.get(r[0])
            return frozenset({(hit[0].name, r[1])}) if hit else None
        if isinstance(n, A.BoolLit):
            return frozenset()
        if not isinstance(n, (A.Unary, A.Binary)):
            return None
        acc: frozenset = frozenset()
        for s in kids:
            if s is None:
                return None
            acc = acc | s
        return acc

    # ---- truth tables over the codes of some integers
    def table(self, e, frame: list[tuple[str, bool]]) -> int:
        """The truth table of `e` as an int: bit k is its value at the code point k, where
        the codes of `frame`'s integers are packed in order (least significant first)."""
        offs, pos = {}, 0
        for key in frame:
            offs[key] = pos
            pos += self.ints[key[0]].width
        size = 1 << pos
        full = (1 << size) - 1

        def bitmask(var: str, primed: bool, i: int) -> int:
            # point k has the bit set iff bit j of k is 1: per period of 2^(j+1) points,
            # 2^j zeros then 2^j ones (a repunit times the pattern)
            j = offs[(var, primed)] + i
            period = 1 << (j + 1)
            pattern = ((1 << (1 << j)) - 1) << (1 << j)
            return pattern * (full // ((1 << period) - 1))

        def value(n, kids: list[int]) -> int:
            if self._body(n) is not None:
                return kids[0]
            r = _ref(n)
            if r is not None:
                v, i = self.bit_of[r[0]]
                return bitmask(v.name, r[1], i)
            if isinstance(n, A.BoolLit):
                return full if n.value else 0
            if isinstance(n, A.Unary):
                return full & ~kids[0]
            a, b = kids
            return {"&": a & b, "|": a | b, "xor": a ^ b,
                    "->": (full & ~a) | b, "<->": full & ~(a ^ b)}[n.op]

        return fold(e, self._operands, value)

    def points(self, frame, full: bool = False) -> list[tuple[int, tuple[int, ...]]]:
        """(code point, values) for every point whose codes all encode values (`full`:
        every point, reading a code above hi - lo as the value it would encode)."""
        key = (tuple(frame), full)
        hit = self.points_memo.get(key)
        if hit is not None:
            return hit
        ranges, offs, pos = [], [], 0
        for name, _p in frame:
            v = self.ints[name]
            n = (1 << v.width) if full else v.hi - v.lo + 1
            ranges.append([(c << pos, v.lo + c) for c in range(n)])
            offs.append(pos)
            pos += v.width
        out = [(sum(k for k, _v in combo), tuple(v for _k, v in combo))
               for combo in itertools.product(*ranges)]
        self.points_memo[key] = out
        return out

    # ---- printing a truth table as a comparison
    def predicate(self, e, sup: frozenset, loc: Location, full: bool = False):
        """`e`, which reads only the integers `sup`, as a comparison (None if none fits).
        `full`: match `e` on every code, not only on those that encode values."""
        frame = sorted(sup, key=lambda k: (k[0], k[1]))
        if sum(self.ints[k[0]].width for k in frame) > MAX_TABLE_BITS:
            return None
        tt = self.table(e, frame)
        width = sum(self.ints[k[0]].width for k in frame)
        bits = format(tt, "b").zfill(1 << width)[::-1]  # bits[k]: the value at point k
        pts = [(vals, bits[k] == "1") for k, vals in self.points(frame, full)]
        if all(t for _v, t in pts):
            return A.BoolLit(True, loc)
        if not any(t for _v, t in pts):
            return A.BoolLit(False, loc)
        if len(frame) == 1:
            return self.one_var(frame[0], {v[0] for v, t in pts if t}, loc, full)
        return self.linear(frame, pts, loc)

    def term(self, key, loc: Location):
        name = A.Name(key[0], loc)
        return A.Next(name, loc) if key[1] else name

    def one_var(self, key, true_values: set[int], loc: Location, full: bool = False):
        v = self.ints[key[0]]
        x = self.term(key, loc)
        hi = v.lo + (1 << v.width) - 1 if full else v.hi
        return _set_predicate(x, true_values, v.lo, hi, loc)

    def linear(self, frame, pts, loc: Location):
        """`sum(P) - sum(Q) op c` if the truth depends only on that difference."""
        m = len(frame)
        for mask in range(1 << (m - 1)):
            signs = [1] + [-1 if (mask >> i) & 1 else 1 for i in range(m - 1)]
            by_d: dict[int, bool] = {}
            ok = True
            for vals, t in pts:
                d = sum(s * x for s, x in zip(signs, vals))
                if by_d.setdefault(d, t) != t:
                    ok = False
                    break
            if not ok:
                continue
            rel = _threshold(by_d)
            if rel is None:
                continue
            op, c = rel
            pos = [self.term(k, loc) for k, s in zip(frame, signs) if s > 0]
            neg = [self.term(k, loc) for k, s in zip(frame, signs) if s < 0]
            primed = lambda side: any(isinstance(t, A.Next) for t in side)  # noqa: E731
            if neg and (len(neg) < len(pos) or (len(neg) == len(pos) and primed(neg)
                                                  and not primed(pos))):
                # the shorter side on the left, or the next value (`x' = x + 1`)
                pos, neg, c, op = neg, pos, -c, _MIRROR_NEG[op]
            left, right = list(pos), list(neg)  # sum(left) - sum(right) op c
            if c > 0 or (c == 0 and not right):
                right.append(A.Num(c, loc))
            elif c < 0:
                left.append(A.Num(-c, loc))
            return A.Binary(op, _sum(left, loc), _sum(right, loc), loc)
        return None

    # ---- the rewrite
    def bit_define(self, v: _Int, i: int, loc: Location) -> str:
        key = (v.name, i)
        if key not in self.bit_defines:
            name = self.names.fresh(f"{v.name}_bit{i}")
            values = {v.lo + c for c in range(v.hi - v.lo + 1) if (c >> i) & 1}
            loc = Location(loc.file)  # not from one line of the source
            body = _set_predicate(A.Name(v.name, loc), values, v.lo, v.hi, loc, bit=i)
            self.new_defines.append(A.DefineDecl(name, (), body, loc))
            self.bit_defines[key] = name
        return self.bit_defines[key]

    def structural(self, e) -> bool:
        """Is `e` a Boolean combination (`! & | -> <->`) of formulas that each read one
        integer?  Then it is printed with its own structure, not as one sum."""
        def one_int(n) -> frozenset | None:
            sup = self.support(n)
            return sup if sup is not None and len(sup) <= 1 else None

        def parts(n) -> tuple:
            if one_int(n) is not None:
                return ()
            r = _ref(n)
            if r is not None:  # a define stands for its body; another variable is no part
                return (self.defines[r[0]].body,) if r[0] in self.defines else ()
            return _kids(n) if _connective(n) else ()

        def value(n, kids: list[bool]) -> bool:
            sup = one_int(n)
            if sup is not None:
                return not sup or self.nice(n, sup) is not None
            return bool(kids) and all(kids)  # no parts: neither a connective nor a define

        return fold(e, parts, value, self.structural_memo)

    def nice(self, n, sup: frozenset):
        """The comparison `n` (reading the one integer of `sup`) is, if it is short: a
        comparison or two (`x <= 3`, `x = 1 | x = 5`), not a long list of values."""
        if id(n) in self.nice_memo:
            return self.nice_memo[id(n)]
        p = self.predicate(n, sup, n.loc)
        if p is not None and self._collapses(n, p):
            # a condition the range decides (`x <= 2` for x : 0..2): say what the file
            # says, on the codes above the range too
            p = self.predicate(n, sup, n.loc, full=True)
            if isinstance(p, A.BoolLit):
                p = None
        if p is not None and (_cost(p) > 2 or (_ref(n) is not None and not isinstance(
                p, (A.Binary, A.InRange)))):  # a lone bit: a define unless it is one comparison
            p = None
        self.nice_memo[id(n)] = p
        return p

    def _collapses(self, n, p) -> bool:
        """Would `p` (a constant) hide what the user wrote? (`a = 0 | a = 1` stays)"""
        return isinstance(p, A.BoolLit) and any(self.support(k) for k in _kids(n))

    def regroup(self, n):
        """A chain `a & b & c ...` (or `|`) whose operands read integers apart from the
        rest, with those operands replaced by one comparison: Slugs' compiler spreads
        `x + y = 0` or `x = 0` over the conjuncts of one chain, mixed with the others.
        None if nothing changes."""
        if not (isinstance(n, A.Binary) and n.op in ("&", "|")) or id(n) in self.regrouped:
            return None
        operands, todo = [], [n]
        while todo:
            m = todo.pop()
            if isinstance(m, A.Binary) and m.op == n.op and _ref(m) is None:
                todo += [m.right, m.left]
            else:
                operands.append(m)
        ints = [o for o in operands if self.support(o)]
        if len(ints) < 2:
            return None
        whole = balanced(ints, n.op, n.loc)
        self._keep.append(whole)
        sup = self.support(whole)
        by: dict[frozenset, list] = {}  # operands over one and the same integer
        for o in ints:
            if len(self.support(o)) == 1:
                by.setdefault(self.support(o), []).append(o)
        attempts = [[ints]] if len(sup) == 1 or not self.structural(whole) else []
        attempts.append([g for g in by.values() if len(g) > 1])
        replaced: dict[int, object] = {}
        for groups in attempts:
            for g in groups:
                e = balanced(g, n.op, n.loc)
                self._keep.append(e)
                sup = self.support(e)
                p = self.nice(e, sup) if len(sup) == 1 else self.predicate(e, sup, n.loc)
                if p is None or (len(sup) > 1 and self._collapses(e, p)):
                    continue
                replaced[id(g[0])] = p
                replaced.update({id(o): None for o in g[1:]})
            if replaced:
                break
        if not replaced:
            return None
        new = [replaced.get(id(o), o) for o in operands]
        new = balanced([o for o in new if o is not None], n.op, n.loc)
        self.regrouped.add(id(new))
        self._keep.append(new)
        return new

    def rewrite(self, e):
        """`e` with integer subformulas recovered and constants folded (iterative)."""
        out: dict[int, object] = {}
        stack = [(e, False)]
        while stack:
            n, done = stack.pop()
            if id(n) in out:
                continue
            if not done:
                r = _ref(n)
                if r is not None:
                    hit = self.bit_of.get(r[0])
                    if hit is None:  # a Boolean variable or a define
                        out[id(n)] = n
                        continue
                    v, i = hit
                    p = self.nice(n, frozenset({(v.name, r[1])}))
                    if p is None:
                        ref = A.Name(self.bit_define(v, i, n.loc), n.loc)
                        p = A.Next(ref, n.loc) if r[1] else ref
                    out[id(n)] = p
                    continue
                sup = self.support(n)
                if sup is not None and isinstance(n, (A.Unary, A.Binary)):
                    if not sup:
                        out[id(n)] = _const(n)
                        continue
                    if len(sup) == 1:
                        p = self.nice(n, sup)
                    elif not self.structural(n):
                        p = self.predicate(n, sup, n.loc)
                        if p is not None and self._collapses(n, p):
                            p = None
                    else:
                        p = None
                    if p is not None:
                        out[id(n)] = p
                        continue
                regrouped = self.regroup(n)
                if regrouped is not None:
                    out[id(n)] = self.rewrite(regrouped)
                    continue
                kids = _kids(n)
                if not kids:
                    out[id(n)] = n
                    continue
                stack.append((n, True))
                stack.extend((k, False) for k in kids)
                continue
            out[id(n)] = _fold(n, [out[id(k)] for k in _kids(n)])
        return out[id(e)]


def _const(e):
    """The value of a formula without variables (constants only), as a BoolLit."""
    def value(n, kids: list[bool]) -> bool:
        if isinstance(n, A.BoolLit):
            return n.value
        if isinstance(n, A.Unary):
            return not kids[0]
        a, b = kids
        return {"&": a and b, "|": a or b, "xor": a != b, "->": (not a) or b,
                "<->": a == b}[n.op]

    return A.BoolLit(fold(e, _kids, value), e.loc)


def _fold(n, kids):
    """Rebuild `n` over rewritten children, folding Boolean constants."""
    if isinstance(n, A.Next):
        return A.Next(kids[0], n.loc)
    if isinstance(n, A.Unary):
        a = kids[0]
        if isinstance(a, A.BoolLit):
            return A.BoolLit(not a.value, n.loc)
        if isinstance(a, A.Unary) and a.op == "!":
            return a.expr
        return A.Unary(n.op, a, n.loc)
    a, b = kids
    op = n.op
    for x, y in ((a, b), (b, a)):
        if not isinstance(x, A.BoolLit):
            continue
        if op == "&":
            return y if x.value else A.BoolLit(False, n.loc)
        if op == "|":
            return A.BoolLit(True, n.loc) if x.value else y
        if op == "xor":
            return _negate(y, n.loc) if x.value else y
        if op == "<->":
            return y if x.value else _negate(y, n.loc)
    if op == "->":
        if isinstance(a, A.BoolLit):
            return b if a.value else A.BoolLit(True, n.loc)
        if isinstance(b, A.BoolLit):
            return A.BoolLit(True, n.loc) if b.value else _negate(a, n.loc)
    if op == "|" and isinstance(a, A.Unary) and a.op == "!":
        return A.Binary("->", a.expr, b, n.loc)  # Slugs' compiler writes `a -> b` so
    return A.Binary(op, a, b, n.loc)


def _negate(e, loc):
    if isinstance(e, A.Unary) and e.op == "!":
        return e.expr
    if isinstance(e, A.BoolLit):
        return A.BoolLit(not e.value, loc)
    return A.Unary("!", e, loc)


_MIRROR_NEG = {"=": "=", "!=": "!=", "<": ">", "<=": ">=", ">": "<", ">=": "<="}


def _threshold(by_d: dict[int, bool]):
    """(op, c) with `d op c` true exactly on the true values of `by_d`, or None."""
    ds = sorted(by_d)
    true = [d for d in ds if by_d[d]]
    false = [d for d in ds if not by_d[d]]
    if len(true) == 1:
        return "=", true[0]
    if len(false) == 1:
        return "!=", false[0]
    if max(true) < min(false):
        return "<=", max(true)
    if min(true) > max(false):
        return ">=", min(true)
    return None


def _sum(terms, loc):
    e = terms[0]
    for t in terms[1:]:
        e = A.Binary("+", e, t, loc)
    return e


def _runs(values: list[int]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for v in values:
        if out and out[-1][1] == v - 1:
            out[-1] = (out[-1][0], v)
        else:
            out.append((v, v))
    return out


def _set_predicate(x, values: set[int], lo: int, hi: int, loc: Location, bit: int | None = None):
    """The simplest comparison of `x` (ranging over lo..hi) true exactly on `values`."""
    allv = set(range(lo, hi + 1))
    if values == allv:
        return A.BoolLit(True, loc)
    if not values:
        return A.BoolLit(False, loc)
    inside, outside = _runs(sorted(values)), _runs(sorted(allv - values))
    num = lambda v: A.Num(v, loc)  # noqa: E731

    def positive(runs):
        if len(runs) == 1:
            a, b = runs[0]
            if a == b:
                return A.Binary("=", x, num(a), loc)
            if a == lo:
                return A.Binary("<=", x, num(b), loc)
            if b == hi:
                return A.Binary(">=", x, num(a), loc)
            return A.InRange(x, num(a), num(b), loc)
        if sum(b - a + 1 for a, b in runs) <= 8:
            return A.InSet(x, tuple(num(v) for a, b in runs for v in range(a, b + 1)), loc)
        return None

    def negative(runs):
        if len(runs) == 1 and runs[0][0] == runs[0][1]:
            return A.Binary("!=", x, num(runs[0][0]), loc)
        p = positive(runs)
        return None if p is None else A.Unary("!", p, loc)

    options = [p for p in (positive(inside), negative(outside)) if p is not None]
    if options:
        return min(options, key=_size)
    if bit is not None:  # bit `bit` of x - lo: one block of 2^bit values every 2^(bit+1)
        period, width = 1 << (bit + 1), 1 << bit
        k = A.Name("k", loc)
        off = A.Binary("-", A.Binary("-", x, num(lo), loc) if lo else x,
                       A.Binary("*", num(period), k, loc), loc)
        test = (A.Binary("=", off, num(width), loc) if width == 1
                else A.InRange(off, num(width), num(period - 1), loc))
        return A.Quant("exists", "k", num(0), num((hi - lo) // period), test, loc)
    parts = [A.Binary("=", x, num(a), loc) if a == b else A.InRange(x, num(a), num(b), loc)
             for a, b in inside]
    e = parts[0]
    for p in parts[1:]:
        e = A.Binary("|", e, p, loc)
    return e


def _cost(e) -> int:
    """How many comparisons a predicate from `_set_predicate` shows."""
    if isinstance(e, A.BoolLit):
        return 0
    if isinstance(e, A.Unary):
        return _cost(e.expr)
    if isinstance(e, A.Binary) and e.op == "|":
        return _cost(e.left) + _cost(e.right)
    if isinstance(e, A.Quant):
        return 10
    return 1


def _size(e) -> int:
    if isinstance(e, A.InSet):
        return 2 + len(e.members)
    if isinstance(e, A.Unary):
        return 1 + _size(e.expr)
    return 3


# ---- integer recovery: which bit families are integers -----------------------------------

def _find_integers(imp, items: list) -> dict[str, _Int]:
    """Bit families `x@0.lo.hi, x@1, ...` declared together in one section."""
    decl_index = {}
    owner = {}
    for k, it in enumerate(items):
        if isinstance(it, A.VarDecl):
            decl_index[it.names[0]] = k
            owner[it.names[0]] = it.owner
    originals = imp.names  # original -> gr1 name
    found: dict[str, _Int] = {}
    for orig, gname in originals.items():
        m = _BIT0.match(orig)
        if not m:
            continue
        try:
            base, lo, hi = m.group(1), int_literal(m.group(2)), int_literal(m.group(3))
        except SpeccRangeError:  # bounds beyond specc's integers: keep the bits as Booleans
            continue
        if hi <= lo:
            continue
        width = (hi - lo).bit_length()
        bits = [gname] + [originals.get(f"{base}@{i}") for i in range(1, width)]
        if any(b is None for b in bits) or f"{base}@{width}" in originals:
            continue
        if len({owner[b] for b in bits}) != 1:
            continue
        found[base] = _Int(base, owner[gname], lo, hi, bits, decl_index[gname])
    return found


def _range_lines(rec: _Recovery, ints: dict[str, _Int], items, section_of) -> dict:
    """For each integer: the items that state its range, as Slugs' structured compiler
    writes them (a line over its current bits in the owner's INIT section and one over
    its next bits in the owner's TRANS section, each true exactly on the codes that
    encode values).  An integer with a power-of-two range needs none; one whose lines
    are missing is not in the result."""
    out: dict[str, tuple[int, ...]] = {}
    for name, v in ints.items():
        if v.hi - v.lo + 1 == 1 << v.width:
            out[name] = ()
            continue
        side = "[ENV" if v.owner == "env" else "[SYS"
        valid = (1 << (v.hi - v.lo + 1)) - 1
        found: dict[bool, int] = {}
        for k, it in enumerate(items):
            if not isinstance(it, A.Prop):
                continue
            sec = section_of.get(it.loc.line, "")
            body = it.body
            if sec == side + "_INIT]":
                primed = False
            elif sec == side + "_TRANS]" and isinstance(body, A.Temporal):
                body, primed = body.expr, True
            else:
                continue
            if primed in found or rec.support(body) != frozenset({(name, primed)}):
                continue
            if rec.table(body, [(name, primed)]) == valid:
                found[primed] = k
        if len(found) == 2:
            out[name] = (found[False], found[True])
    return out


def _ident(base: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_]", "_", base) or "_"
    if s[0].isdigit():
        s = "_" + s
    if s in _keywords():
        s += "_"
    return s
