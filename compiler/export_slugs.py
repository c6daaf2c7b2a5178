"""Writing a compiled spec in Slugs' formats, so that anyone can cross-check specc with Slugs.

    to_slugsin(spec) -> str            Slugs' own input (prefix formulas, `$` buffers)
    to_structuredslugs(spec) -> str    Slugs' structured format, where expressible

`spec` is a classified spec (`GR1Spec`, what `classify(elaborate(ast))` gives, or
the `Game` that holds it): every constraint is already one init, safety or
justice condition of one side, LTL patterns are monitor variables with their own
constraints, transition systems are their state variable's init and safety,
and defines, quantifiers and arrays are expanded.  So the written file is the
GR(1) game specc solves, part by part, and Slugs' default reading of it
(`forall-exists`) is specc's default too.

`.slugsin`.  Every integer `x : lo..hi` (an enumeration of k values: `0..k-1`
over the value indices) is written as Slugs' structured compiler writes it: the
bits `x@0.lo.hi`, `x@1`, ... (least significant first, holding `x - lo`), and,
when `hi - lo + 1` is not a power of two, the range constraint `x - lo <= hi - lo`
on the current bits in the owner's INIT section and on the next bits in its
TRANS section (those are the domain constraints specc adds).  Each constraint is
bit-blasted by the compiler's own `Blaster` (one source of truth for the integer
encoding: ripple adders that widen, comparisons on the exact difference) run on
a *circuit* backend instead of BDDs: hash-consed Boolean nodes with constants
folded, written in prefix notation.  A node used more than once in a line is an
element of the line's memory buffer `$ N e_0 ... e_(N-1)` (the line's value is
the last element) and recalled with `? i`, so an adder stays linear in size.
Slugs itself reads the result, and so does `specc check --from slugsin` (the
tests check both verdicts on every corpus file and example).

`.structuredslugs`.  Integers are declared `x:lo...hi` (Slugs' compiler then
adds the range constraints itself); a comparison of integer terms is written as
sums with natural constants on both sides (`x' + 1 = y`: the structured
language has no subtraction, no negative numbers and no usable `*`, so negative
coefficients move to the other side and `3 * x` is `x + x + x`); a negative
lower bound is shifted (`x:-2...3` is stored as `0...5`, each use as `x + 2`
on the other side), an enumeration is its value indices; `xor` is `!(a <-> b)`.
Not expressible, and an error: a factor above 64 and a formula whose shared
subformulas would expand to more than a million symbols.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
import re
from collections import Counter
from dataclasses import dataclass

from specc.lang.errors import Location
from specc.lang.errors import SpeccUnsupportedError
from specc.lang.quoting import printable
from specc.lang.walk import fold, postorder

from . import ir
from .bitblast import Blaster
from .symbols import Variable
from .temporal import GR1Spec

__all__ = ["to_slugsin", "to_structuredslugs", "slugs_names", "SECTION_OF"]

SECTION_OF = {("env", "init"): "[ENV_INIT]", ("sys", "init"): "[SYS_INIT]",
              ("env", "safety"): "[ENV_TRANS]", ("sys", "safety"): "[SYS_TRANS]",
              ("env", "justice"): "[ENV_LIVENESS]", ("sys", "justice"): "[SYS_LIVENESS]"}
_ORDER = ("[ENV_INIT]", "[SYS_INIT]", "[ENV_TRANS]", "[SYS_TRANS]", "[ENV_LIVENESS]",
          "[SYS_LIVENESS]")
_MAX_FACTOR = 64
_MAX_SYMBOLS = 1_000_000


def _spec_of(x) -> GR1Spec:
    return x if isinstance(x, GR1Spec) else x.spec  # a Game holds its GR1Spec


def _range(v: Variable) -> tuple[int, int]:
    return (v.lo, v.hi) if v.kind == "int" else (0, v.size - 1)


def slugs_names(v: Variable) -> list[str]:
    """Slugs' names of the bits of `v`, least significant first (as in its JSON output)."""
    if v.kind == "bool":
        return [v.name]
    lo, hi = _range(v)
    return [f"{v.name}@{i}" + (f".{lo}.{hi}" if i == 0 else "") for i in range(v.nbits)]


def _header(spec: GR1Spec, fmt: str) -> list[str]:
    try:
        version = importlib.metadata.version("specc")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - not installed
        version = "unknown"
    digest = hashlib.sha256(spec.source.encode("utf-8")).hexdigest()
    name = spec.file.replace("\\", "/").rsplit("/", 1)[-1] or "<input>"
    # one comment line whatever the file name holds (a newline would start spec text)
    out = [f"# {fmt} written by specc {version} from {printable(name)} (sha256 {digest})"]
    consts = {k: v for k, v in spec.consts.items() if isinstance(v, (bool, int))}
    if consts:
        shown = ", ".join(f"{k}={str(v).lower() if isinstance(v, bool) else v}"
                          for k, v in sorted(consts.items()))
        out.append(f"# constants: {shown}")
    out.append("# Slugs reads it with its default initial-condition reading, specc's "
               "--init forall-exists")
    return out


def _where(loc: Location | None) -> str:
    return f" ({printable(loc.file)}:{loc.line})" if loc is not None and loc.line else ""


# ---- .slugsin: a circuit backend for the bit-blaster -------------------------------------

class _Node:
    """A hash-consed Boolean circuit node: op in var, const, !, &, |, ^."""

    __slots__ = ("op", "args", "name", "serial", "circuit")

    def __init__(self, circuit, op, args=(), name=None):
        self.circuit = circuit
        self.op = op
        self.args = args
        self.name = name
        self.serial = len(circuit.table)

    def __and__(self, other):
        return self.circuit.mk("&", self, other)

    def __or__(self, other):
        return self.circuit.mk("|", self, other)

    def __xor__(self, other):
        return self.circuit.mk("^", self, other)

    def __invert__(self):
        return self.circuit.neg(self)


class _Circuit:
    """The part of the `BDDBackend` interface `Blaster` uses, on circuit nodes."""

    name = "circuit"

    def __init__(self):
        self.table: dict = {}
        self.false = self._intern(("const", False), lambda: _Node(self, "const", (), False))
        self.true = self._intern(("const", True), lambda: _Node(self, "const", (), True))

    def _intern(self, key, make):
        node = self.table.get(key)
        if node is None:
            node = make()
            self.table[key] = node
        return node

    def var(self, name: str) -> _Node:
        return self._intern(("var", name), lambda: _Node(self, "var", (), name))

    def neg(self, a: _Node) -> _Node:
        if a.op == "const":
            return self.false if a.name else self.true
        if a.op == "!":
            return a.args[0]
        return self._intern(("!", a.serial), lambda: _Node(self, "!", (a,)))

    def mk(self, op: str, a: _Node, b: _Node) -> _Node:
        t, f = self.true, self.false
        if a.serial > b.serial:
            a, b = b, a
        if op in ("&", "|"):  # duals: `|` is `&` with the constants swapped
            zero, one = (f, t) if op == "&" else (t, f)  # (absorbing, neutral)
            if a is zero or b is zero:
                return zero
            if a is one:
                return b
            if b is one or a is b:
                return a
            if (a.op == "!" and a.args[0] is b) or (b.op == "!" and b.args[0] is a):
                return zero
        else:  # ^
            if a is f:
                return b
            if b is f:
                return a
            if a is t:
                return self.neg(b)
            if b is t:
                return self.neg(a)
            if a is b:
                return f
        return self._intern((op, a.serial, b.serial), lambda: _Node(self, op, (a, b)))

    def xor(self, a, b):
        return self.mk("^", a, b)


def _prefix(root: _Node, names: dict[str, str]) -> str:
    """`root` in prefix notation; nodes used more than once become buffer elements."""
    order = postorder(root, lambda n: n.args, key=lambda n: n.serial)  # children first
    indeg = Counter(a.serial for n in order for a in n.args)
    shared = [n for n in order if indeg.get(n.serial, 0) > 1 and n.op in ("&", "|", "^")
              or (n.op == "!" and indeg.get(n.serial, 0) > 1 and n.args[0].op != "var")]
    slot = {n.serial: i for i, n in enumerate(shared)}

    def tokens(top: _Node) -> list[str]:
        out: list[str] = []
        todo = [(top, True)]
        while todo:
            n, is_top = todo.pop()
            if not is_top and n.serial in slot:
                out += ["?", str(slot[n.serial])]
            elif n.op == "var":
                out.append(names[n.name])
            elif n.op == "const":
                out.append("1" if n.name else "0")
            else:
                out.append(n.op)
                todo.extend((a, False) for a in reversed(n.args))
        return out

    if not shared:
        return " ".join(tokens(root))
    parts = ["$", str(len(shared) + 1)]
    for n in shared:
        parts += tokens(n)
    parts += tokens(root)
    return " ".join(parts)


def to_slugsin(spec) -> str:
    """The classified spec (or a `Game`) as a `.slugsin` text (see the module docstring)."""
    spec = _spec_of(spec)
    circuit = _Circuit()
    varmap = {v.name: v for v in spec.variables}
    blaster = Blaster(circuit, varmap)
    names: dict[str, str] = {}
    for v in spec.variables:
        for bit, slugs in zip(v.bits, slugs_names(v)):
            names[bit] = slugs
            names[bit + "'"] = slugs + "'"
    lines = _header(spec, ".slugsin")
    sections: dict[str, list[str]] = {s: [] for s in _ORDER}
    for owner, head in (("env", "[INPUT]"), ("sys", "[OUTPUT]")):
        lines += ["", head]
        for v in spec.variables:
            if v.owner != owner:
                continue
            if v.kind != "bool" or v.monitor:
                what = ("monitor variable of an LTL pattern" if v.monitor
                        else f"{v.name} : {v.type_text()}")
                lines.append(f"# {what}")
            lines += slugs_names(v)
    # the domain constraints specc adds: value <= hi on the owner's init (current bits)
    # and safety (next bits), as Slugs' structured compiler writes them
    for v in spec.variables:
        if v.kind == "bool" or v.size == 1 << v.nbits:
            continue
        lo, hi = _range(v)
        for nxt, part in ((False, "init"), (True, "safety")):
            shown = f"{v.name}'" if nxt else v.name
            sec = sections[SECTION_OF[v.owner, part]]
            sec.append(f"# range: {lo} <= {shown} <= {hi}")
            sec.append(_prefix(blaster.domain(v, nxt), names))
    for c in spec.constraints:
        sec = sections[SECTION_OF[c.side, c.part]]
        sec.append(f"# {c.name}{_where(c.loc)}")
        sec.append(_prefix(blaster.formula(c.formula), names))
    for s in _ORDER:
        lines += ["", s] + sections[s]
    return "\n".join(lines) + "\n"


# ---- .structuredslugs -----------------------------------------------------------------

_STRUCT_KEYWORDS = {"X", "F", "G", "U", "W", "next", "TRUE", "FALSE",
                    "LEASTSIGNIFICANTBITOVERWRITES"}


@dataclass
class _SVar:
    name: str  # the structured name
    shift: int  # stored value = value - shift (0 unless lo < 0)


class _Structured:
    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.vars: dict[str, _SVar] = {}
        taken: set[str] = set()
        for v in spec.variables:
            base = re.sub(r"[^A-Za-z0-9_]", "_", v.name.replace("][", "_").rstrip("]"))
            if base in _STRUCT_KEYWORDS or not re.match(r"[A-Za-z_]", base):
                base = "_" + base if not re.match(r"[A-Za-z_]", base) else base + "_"
            name, k = base, 2
            while name in taken:
                name, k = f"{base}_{k}", k + 1
            taken.add(name)
            lo, _hi = _range(v)
            self.vars[v.name] = _SVar(name, lo if lo < 0 else 0)

    # ---- integer terms: {(var, nxt): coefficient} and a constant
    def linear(self, t) -> tuple[dict, int]:
        if isinstance(t, ir.IConst):
            return {}, t.value
        if isinstance(t, ir.IVar):
            return {(t.name, t.nxt): 1}, self.vars[t.name].shift
        if isinstance(t, ir.Add):
            (a, c), (b, d) = self.linear(t.left), self.linear(t.right)
            out = dict(a)
            for k, v in b.items():
                out[k] = out.get(k, 0) + v
            return out, c + d
        if isinstance(t, ir.Mul):
            a, c = self.linear(t.arg)
            return {k: t.factor * v for k, v in a.items()}, t.factor * c
        raise TypeError(f"not a term: {t!r}")  # pragma: no cover

    def side(self, coefs: dict, const: int, loc) -> str:
        parts = []
        for (name, nxt), c in coefs.items():
            if c > _MAX_FACTOR:
                raise SpeccUnsupportedError(
                    f"the factor {c} of `{name}` is not expressible in Slugs' structured format "
                    f"(it has no usable `*`, and specc writes at most {_MAX_FACTOR} repeated "
                    "additions); export to slugsin instead", loc)
            parts += [self.vars[name].name + ("'" if nxt else "")] * c
        if const or not parts:
            parts.append(str(const))
        return " + ".join(parts)

    def compare(self, f: ir.Cmp) -> str:
        (a, c), (b, d) = self.linear(f.left), self.linear(f.right)
        diff = dict(a)
        for k, v in b.items():
            diff[k] = diff.get(k, 0) - v
        k = c - d  # left - right = sum(diff) + k
        pos = {x: v for x, v in diff.items() if v > 0}
        neg = {x: -v for x, v in diff.items() if v < 0}
        lc, rc = (k, 0) if k >= 0 else (0, -k)
        return f"{self.side(pos, lc, f.loc)} {f.op} {self.side(neg, rc, f.loc)}"

    def formula(self, f) -> str:
        """Infix text of a Boolean IR formula, fully bracketed below the top."""
        size = _tree_size(f)
        if size > _MAX_SYMBOLS:
            raise SpeccUnsupportedError(
                f"a formula of this spec shares subformulas that would expand to about {size} "
                "symbols in Slugs' structured format, which cannot share them; export to "
                "slugsin instead (it keeps the sharing in memory buffers)", f.loc)
        text = fold(f, _operands, self._one)
        return text[1:-1] if text.startswith("(") and _balanced(text[1:-1]) else text

    def _one(self, n, kids: list[str]) -> str:
        if isinstance(n, ir.BConst):
            return "TRUE" if n.value else "FALSE"
        if isinstance(n, ir.BVar):
            return self.vars[n.name].name + ("'" if n.nxt else "")
        if isinstance(n, ir.Not):
            return "!" + kids[0]
        if isinstance(n, ir.And):
            return "(" + " & ".join(kids) + ")"
        if isinstance(n, ir.Or):
            return "(" + " | ".join(kids) + ")"
        if isinstance(n, ir.Iff):
            return f"({kids[0]} <-> {kids[1]})"
        if isinstance(n, ir.Xor):
            return f"!({kids[0]} <-> {kids[1]})"
        if isinstance(n, ir.Cmp):
            return f"({self.compare(n)})"
        raise SpeccUnsupportedError(f"{type(n).__name__} has no structuredslugs form",
                                    getattr(n, "loc", None))  # pragma: no cover

    def text(self) -> str:
        spec = self.spec
        lines = _header(spec, ".structuredslugs")
        for owner, head in (("env", "[INPUT]"), ("sys", "[OUTPUT]")):
            lines += ["", head]
            for v in spec.variables:
                if v.owner != owner:
                    continue
                sv = self.vars[v.name]
                notes = []
                if sv.name != v.name:
                    notes.append(f"`{v.name}` in the spec")
                if v.monitor:
                    notes.append("monitor variable of an LTL pattern")
                if v.kind == "enum":
                    notes.append("values " + ", ".join(f"{i} = {x}" for i, x in
                                                       enumerate(v.values)))
                if sv.shift:
                    notes.append(f"stored as {v.name} - ({sv.shift}): Slugs has no negative "
                                 "numbers")
                if notes:
                    lines.append("# " + "; ".join(notes))
                if v.kind == "bool":
                    lines.append(sv.name)
                else:
                    lo, hi = _range(v)
                    lines.append(f"{sv.name}:{lo - sv.shift}...{hi - sv.shift}")
        sections: dict[str, list[str]] = {s: [] for s in _ORDER}
        for c in spec.constraints:
            sec = sections[SECTION_OF[c.side, c.part]]
            sec.append(f"# {c.name}{_where(c.loc)}")
            sec.append(self.formula(c.formula))
        for s in _ORDER:
            lines += ["", s] + sections[s]
        return "\n".join(lines) + "\n"


def _balanced(s: str) -> bool:
    depth = 0
    for ch in s:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                return False
    return depth == 0


def _tree_size(f) -> int:
    """The size of `f` written as a tree (its DAG expanded), capped above _MAX_SYMBOLS."""
    return fold(f, _operands, lambda n, kids: min(1 + sum(kids), _MAX_SYMBOLS + 1))


def _operands(f) -> tuple:
    """The Boolean operands of an IR formula; a comparison is written whole."""
    return () if isinstance(f, ir.Cmp) else ir.children(f)


def to_structuredslugs(spec) -> str:
    """The classified spec (or a `Game`) as a `.structuredslugs` text, where expressible."""
    return _Structured(_spec_of(spec)).text()
