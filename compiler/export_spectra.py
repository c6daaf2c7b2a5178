"""Writing a compiled spec as Spectra text (`specc convert X.gr1 --to spectra`).

    to_spectra(spec) -> str    the classified spec (or a `Game`) as a Spectra module

Like the Slugs exporters (`export_slugs.py`), this prints the classified spec, the
GR(1) game specc solves: defines, quantifiers, arrays, transition systems and
LTL patterns are already expanded into variables and the six parts, so every
`.gr1` construct has a Spectra form, and reading the result back (`specc check
X.spectra`) gives the same game.  Each constraint becomes one property:

    env init / sys init        asm ini f;  /  gar ini f;
    env safety / sys safety    asm G f;    /  gar G f;
    env / sys justice          asm GF f;   /  gar GF f;

with the constraint's name and source line as a comment above it (Spectra's
property names are identifiers; specc's are often `guarantee 3` or `serve[0]`).
Variables keep their names; a flattened array element `a[1]` is written `a_1`
(renamed on a clash), and a name that is a Spectra keyword is escaped with `^`
(`^G`), as Spectra allows.  An enumeration is declared with its values when the
spec only compares it with its values and with variables of the same values;
otherwise (arithmetic on it) it is written as `Int(0..k-1)` over the value
indices, with the values in a comment.  Formulas are fully parenthesised, so
Spectra's precedence (`!` binds tighter than `=`) cannot change them.

Integer arithmetic is written as specc reads it, exactly; Spectra's own
synthesizer bounds intermediate results differently (docs/formats.md), so a spec
whose sums leave the declared ranges may read differently there.
"""
from __future__ import annotations

import re

from specc.lang.quoting import printable
from specc.lang.walk import fold

from . import ir
from .export_slugs import _header, _range, _spec_of, _where
from .symbols import Variable
from .temporal import GR1Spec

__all__ = ["to_spectra"]

_PROPERTY = {("env", "init"): "asm ini", ("sys", "init"): "gar ini",
             ("env", "safety"): "asm G", ("sys", "safety"): "gar G",
             ("env", "justice"): "asm GF", ("sys", "justice"): "gar GF"}
_ORDER = (("env", "init"), ("sys", "init"), ("env", "safety"), ("sys", "safety"),
          ("env", "justice"), ("sys", "justice"))

# Spectra's keywords (spectra-lang, Spectra.xtext): a variable or value of this name
# is written `^name`
_KEYWORDS = frozenset("""
    module spec import env sys aux input output in out envvar sysvar auxvar boolean Int
    type define predicate pattern monitor counter var weight regexp asm assumption gar
    guarantee ini initially G trans always alw GF alwEv alwaysEventually GE GEF trig
    next forall exists not and or xor implies iff mod true false TRUE FALSE ite
    Y PREV H HISTORICALLY O ONCE S SINCE T TRIGGERED keep onb reset inc dec overflow
    underflow modulo false_ true_ all any prod sum min max
""".split())


def _identifier(name: str) -> str:
    base = re.sub(r"[^A-Za-z0-9_]", "_", name.replace("][", "_").rstrip("]"))
    if not re.match(r"[A-Za-z_]", base):
        base = "v_" + base
    return base


class _Writer:
    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.vars = {v.name: v for v in spec.variables}
        self.names: dict[str, str] = {}
        taken: set[str] = set()
        for v in spec.variables:
            base = _identifier(v.name)
            name, k = base, 2
            while name in taken:
                name, k = f"{base}_{k}", k + 1
            taken.add(name)
            self.names[v.name] = "^" + name if name in _KEYWORDS else name
        self.as_int = self._enums_as_int(taken)

    def _enums_as_int(self, taken: set[str]) -> set[str]:
        """The enumerations written as integers: those the spec does arithmetic on,
        compares with a number outside its values or with another enumeration, or
        whose values are not plain identifiers distinct from the variables."""
        enums = {v.name for v in self.spec.variables if v.kind == "enum"}
        out = {n for n in enums if any(
            not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", x) or x in _KEYWORDS or x in taken
            for x in self.vars[n].values)}
        for c in self.spec.constraints:
            for n in ir.walk(c.formula):
                if isinstance(n, ir.Cmp):
                    evars = [t for t in (n.left, n.right)
                             if isinstance(t, ir.IVar) and t.name in enums]
                    if len(evars) == 2:
                        plain = self.vars[evars[0].name].values == \
                            self.vars[evars[1].name].values
                    elif evars:
                        o = n.right if evars[0] is n.left else n.left
                        plain = isinstance(o, ir.IConst) and \
                            0 <= o.value < len(self.vars[evars[0].name].values)
                    else:
                        continue
                    if not plain:
                        out.update(t.name for t in evars)
                elif isinstance(n, (ir.Add, ir.Mul)):
                    out.update(t.name for t in ir.children(n)
                               if isinstance(t, ir.IVar) and t.name in enums)
        # a comparison of two enumerations is written by name only if both are
        changed = True
        while changed:
            changed = False
            for c in self.spec.constraints:
                for n in ir.walk(c.formula):
                    if isinstance(n, ir.Cmp) and isinstance(n.left, ir.IVar) and \
                            isinstance(n.right, ir.IVar):
                        pair = {n.left.name, n.right.name} & enums
                        if pair & out and not pair <= out:
                            out |= pair
                            changed = True
        return out

    # ---- formulas
    def _var(self, name: str, nxt: bool) -> str:
        n = self.names[name]
        return f"next({n})" if nxt else n

    def _term(self, t, kids: list[str]) -> str:
        if isinstance(t, ir.IConst):
            return str(t.value) if t.value >= 0 else f"({t.value})"
        if isinstance(t, ir.IVar):
            return self._var(t.name, t.nxt)
        if isinstance(t, ir.Add):
            return f"({kids[0]} + {kids[1]})"
        if isinstance(t, ir.Mul):
            f = str(t.factor) if t.factor >= 0 else f"({t.factor})"
            return f"({f} * {kids[0]})"
        raise TypeError(f"not a term: {t!r}")  # pragma: no cover

    def _side(self, t, enum_of: Variable | None) -> str:
        if enum_of is not None and isinstance(t, ir.IConst):
            return enum_of.values[t.value]
        return fold(t, ir.children, self._term)

    def _compare(self, f: ir.Cmp) -> str:
        enum_of = None
        for t in (f.left, f.right):
            if isinstance(t, ir.IVar) and t.name in self.vars and \
                    self.vars[t.name].kind == "enum" and t.name not in self.as_int:
                enum_of = self.vars[t.name]
        return f"({self._side(f.left, enum_of)} {f.op} {self._side(f.right, enum_of)})"

    def _one(self, n, kids: list[str]) -> str:
        joiner = {ir.And: " & ", ir.Or: " | ", ir.Iff: " <-> ", ir.Xor: " xor "}.get(type(n))
        if joiner is not None:  # fully parenthesised: Spectra's precedence plays no part
            return "(" + joiner.join(kids) + ")"
        if isinstance(n, ir.Not):
            return "!" + kids[0]
        if isinstance(n, ir.Cmp):
            return self._compare(n)
        if isinstance(n, ir.BVar):
            return self._var(n.name, n.nxt)
        if isinstance(n, ir.BConst):
            return "true" if n.value else "false"
        raise TypeError(f"{type(n).__name__} has no Spectra form here")  # pragma: no cover

    def formula(self, f) -> str:
        return fold(f, lambda x: () if isinstance(x, ir.Cmp) else ir.children(x), self._one)

    # ---- the module
    def _type(self, v: Variable) -> str:
        if v.kind == "bool":
            return "boolean"
        if v.kind == "enum" and v.name not in self.as_int:
            return "{" + ", ".join(v.values) + "}"
        lo, hi = _range(v)
        return f"Int({lo}..{hi})"

    def text(self) -> str:
        spec = self.spec
        # the Slugs header's first lines (who wrote it from what, the constants), then ours
        lines = ["//" + h[1:] for h in _header(spec, ".spectra")[:-1]]
        lines.append("// the game specc solves, part by part; integer arithmetic is exact, "
                     "as specc reads it (docs/formats.md)")
        stem = spec.file.replace("\\", "/").rsplit("/", 1)[-1].split(".")[0]
        module = _identifier(stem) if stem else "Spec"
        lines += ["", f"module {'^' + module if module in _KEYWORDS else module}", ""]
        for v in spec.variables:
            notes = []
            if self.names[v.name].lstrip("^") != v.name:
                notes.append(f"`{printable(v.name)}` in the spec")
            if v.monitor:
                notes.append("monitor variable of an LTL pattern")
            if v.kind == "enum" and v.name in self.as_int:
                notes.append("values " + ", ".join(f"{i} = {x}" for i, x in
                                                   enumerate(v.values)))
            if notes:
                lines.append("// " + "; ".join(notes))
            lines.append(f"{v.owner} {self._type(v)} {self.names[v.name]};")
        for key in _ORDER:
            parts = [c for c in spec.constraints if (c.side, c.part) == key]
            if parts:
                lines.append("")
            for c in parts:
                lines.append(f"// {printable(c.name)}{_where(c.loc)}")
                lines.append(f"{_PROPERTY[key]} {self.formula(c.formula)};")
        return "\n".join(lines) + "\n"


def to_spectra(spec) -> str:
    """The classified spec (or a `Game`) as the text of a Spectra module."""
    return _Writer(_spec_of(spec)).text()
