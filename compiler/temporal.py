"""GR(1) classification and the translation of LTL patterns into GR(1).

A GR(1) specification (Bloem, Jobstmann, Piterman, Pnueli, Sa'ar, "Synthesis
of Reactive(1) Designs", JCSS 2012) has, per side, an initial condition, a
safety condition `G rho` over current and next values, and justice goals
`G F J`.  This pass sorts every assumption and guarantee into those six parts:

    p                  init                (no temporal operator, no next)
    G p, always p      safety              (p reads current and next values;
                                            `X q` of a state formula q is next(q))
    G F p              justice
    G (a & b)          G a & G b, each classified

and translates the patterns below with a *monitor*: a fresh Boolean variable
owned by the side of the property, with its own init and safety constraints
(lagged by one step so that it reads only current values, which keeps the
type rules of both sides):

    F q              m(0) = false, m' <-> (m | q),      justice  m | q
    G (p -> F q)     w(0) = false, w' <-> ((w | p) & !q), justice  !w
    p U q            a(0) = true,  a' <-> (a & !q), G (a -> p | q), justice !a
    p W q            as U without the justice
    X q              f(0) = true,  !f', G (f -> next(q))

`w` is true while a request is pending from an earlier step: G(p -> F q) holds
iff it is false infinitely often.  Anything else is rejected with a message
naming the part that is not GR(1).  The type rules of `docs/design.md` are
checked here: env init reads env variables only, env safety may not read the
next value of a system variable.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from specc.lang.errors import Diagnostic, Location, SpeccGR1Error, SpeccTypeError, inside

from . import ir
from .elaborate import Model, Property
from .symbols import Variable

__all__ = ["Constraint", "GR1Spec", "classify"]


@dataclass(frozen=True)
class Constraint:
    """One conjunct of an init, safety or justice condition, with its origin."""

    name: str
    formula: ir.Formula
    loc: Location
    part: str  # "init", "safety" or "justice"
    side: str  # "env" or "sys"
    monitor: str | None = None  # the monitor variable it belongs to, if any


@dataclass
class GR1Spec:
    """A specification sorted into the six parts of a GR(1) game."""

    file: str
    source: str
    variables: list[Variable]
    constraints: list[Constraint]
    consts: dict
    warnings: list[Diagnostic] = field(default_factory=list)

    def part(self, side: str, part: str) -> list[Constraint]:
        return [c for c in self.constraints if c.side == side and c.part == part]

    @property
    def monitors(self) -> list[Variable]:
        return [v for v in self.variables if v.monitor]


def _is_state(f) -> bool:
    return not ir.has_temporal(f) and not ir.has_next(f)


def _describe(f) -> str:
    if isinstance(f, ir.Temp):
        inner = f.arg
        if f.op == "F" and isinstance(inner, ir.Temp) and inner.op == "G":
            return "F G (persistence)"
        if f.op == "G" and isinstance(inner, ir.Temp) and inner.op == "F":
            return "G F"
        return f.op
    if isinstance(f, ir.TempBin):
        return f.op
    return "a temporal operator"


def _bracket(text: str) -> str:
    """`text` as an operand of `always eventually`: bracketed unless it is one name."""
    plain = text.replace("_", "").replace("'", "").replace("[", "").replace("]", "")
    return text if plain.isalnum() else f"({text})"


def _gf_arg(f) -> ir.Formula | None:
    """p when `f` is `G F p` of a state formula p, else None."""
    if isinstance(f, ir.Temp) and f.op == "G" and isinstance(f.arg, ir.Temp) \
            and f.arg.op == "F" and _is_state(f.arg.arg):
        return f.arg.arg
    return None


def _gf_implication(f, *, nested: bool = False) -> tuple[list, list] | None:
    """The antecedents p_i and consequents q_j of `G F p_1 & ... -> G F q_1 | ...` (an Or of
    negated and plain `G F` state formulas after folding), or None.  `nested`: `f` is the
    argument of `G F`, as `always eventually p -> always eventually q` parses (an Or of
    state formulas, the negated antecedent, and `G F q`)."""
    if not isinstance(f, ir.Or):
        return None
    ps: list = []
    qs: list = []
    for a in f.args:
        inner = a.arg if isinstance(a, ir.Not) else None
        if _gf_arg(a) is not None:
            qs.append(_gf_arg(a))
        elif not nested and _gf_arg(inner) is not None:
            ps.append(_gf_arg(inner))
        elif (not nested and isinstance(inner, ir.And)
              and all(_gf_arg(x) is not None for x in inner.args)):  # G F p1 & G F p2 -> ...
            ps += [_gf_arg(x) for x in inner.args]
        elif nested and _is_state(a):
            ps.append(a.arg if isinstance(a, ir.Not) else ir.mk_not(a))
        else:
            return None
    # `G F p -> G F q1 | G F q2` has no GR(1) rewrite to suggest: the caller's generic error
    return (ps, qs) if ps and len(qs) == 1 else None


class _Classifier:
    def __init__(self, model: Model):
        self.model = model
        self.vars = {v.name: v for v in model.variables}
        self.out: list[Constraint] = []
        self.new_vars: list[Variable] = []
        self.nmon = 0
        self.current: Property | None = None  # the property being classified

    # ---- helpers
    def error(self, msg: str, loc: Location, note: str | None = None) -> SpeccGR1Error:
        """A located GR(1) error: `msg` is the headline (what to change, short: issue 12),
        `note` the one line after it (why); the story is E050's explanation."""
        p = self.current
        if p is not None and p.loc.line and not inside(loc, p.loc):  # text of a define or
            loc = p.loc  # a ts label: point at the property that uses it
        return SpeccGR1Error(msg, loc, source=self.model.source, note=note)

    def _text(self, node) -> str | None:
        """The user's own text of `node`, when it is written on one line inside the
        property being classified (not in a define elsewhere)."""
        loc, prop = getattr(node, "loc", None), self.current
        if loc is None or prop is None or not inside(loc, prop.loc) or loc.end_line != loc.line:
            return None
        lines = self.model.source.split("\n")
        if not 0 < loc.line <= len(lines) or loc.end_column <= loc.column:
            return None
        return lines[loc.line - 1][loc.column - 1:loc.end_column - 1] or None

    def gf_implication(self, p: Property, side: str, ps: list, qs: list, loc: Location, *,
                       precedence: bool) -> SpeccGR1Error:
        """`G F p -> G F q` (Streett, not GR(1)): say how to write it instead, in the
        user's text of p and q when the headline stays short, else in a note."""
        pt = [self._text(x) for x in ps]
        qt = [self._text(x) for x in qs]

        def headline(ptexts, qtexts) -> str:
            def gfs(kind: str, ts) -> str:
                if len(ts) > 1:  # several antecedents (or consequents): one property each
                    return f"one `{kind} always eventually {ts[0][0]}i` per {ts[0][0]}i"
                return f"`{kind} always eventually {_bracket(ts[0])}`"

            # the kind (`not GR(1)`) and the caret say what is wrong: the headline says
            # what to write, and stays under 120 characters with the location
            if side == "env":
                return f"`GF p -> GF q` in an assumption: strengthen it to {gfs('assume', qtexts)}"
            return f"`GF p -> GF q`: write {gfs('assume', ptexts)} and {gfs('guarantee', qtexts)}"

        notes = []
        msg = headline(pt, qt) if all(pt) and all(qt) and len(ps) == len(qs) == 1 else None
        if msg is None or len(msg) > 90:  # unknown text, or too long for one headline
            def letters(x: str, xs: list) -> list[str]:
                return [x] if len(xs) == 1 else [f"{x}{i}" for i in range(1, len(xs) + 1)]

            msg = headline(letters("p", ps), letters("q", qs))
            if all(pt) and all(qt):
                notes.append("here " + ", ".join(f"{n} is `{t}`" for n, t in
                                                  zip(letters("p", ps) + letters("q", qs), pt + qt)))
        if precedence:
            notes.append("`always eventually p -> always eventually q` reads as `always eventually "
                         "(p -> always eventually q)`; brackets do not make it GR(1) either")
        return SpeccGR1Error(msg, loc, source=self.model.source, note="; ".join(notes) or None)

    def _monitor(self, side: str, prop: Property, what: str) -> ir.BVar:
        self.nmon += 1
        name = f"__{what}{self.nmon}"
        while name in self.vars:
            name = "_" + name
        var = Variable(name, side, "bool", 0, 1, (), prop.loc, monitor=True)
        self.vars[name] = var
        self.new_vars.append(var)
        return ir.BVar(name, False, prop.loc)

    def add(self, prop: Property, side: str, part: str, f, monitor: str | None = None) -> None:
        if isinstance(f, ir.BConst) and f.value and part != "justice":
            return
        self.out.append(Constraint(prop.name, f, prop.loc, part, side, monitor))

    def transition(self, f, prop: Property):
        """`f` with X of state formulas turned into next(...); error otherwise."""
        if isinstance(f, ir.Temp) and f.op == "X":
            if not _is_state(f.arg):
                raise self.error("`X` applies here to a formula that already looks ahead or is "
                                 "temporal", f.loc,
                                 "a safety condition looks one step ahead: one `X` or prime, "
                                 "around state formulas only")
            return ir.shift_next(f.arg)
        if isinstance(f, (ir.Temp, ir.TempBin)):
            raise self.error(f"`{_describe(f)}` nested inside `always` is not GR(1); state it "
                             "as a property of its own", f.loc,
                             "under `always`, only a step formula (or `always eventually` of "
                             "a state formula) is GR(1)")
        kids = ir.children(f)
        if not kids or not any(ir.has_temporal(k) for k in kids):
            return f
        new = [self.transition(k, prop) for k in kids]
        if isinstance(f, ir.Not):
            return ir.mk_not(new[0], f.loc)
        if isinstance(f, ir.And):
            return ir.mk_and(new, f.loc)
        if isinstance(f, ir.Or):
            return ir.mk_or(new, f.loc)
        if isinstance(f, ir.Xor):
            return ir.mk_xor(new[0], new[1], f.loc)
        if isinstance(f, ir.Iff):
            return ir.mk_iff(new[0], new[1], f.loc)
        return f  # pragma: no cover - Cmp has no Boolean children

    # ---- the classification
    def prop(self, p: Property) -> None:
        self.current = p
        side = "env" if p.kind == "assume" else "sys"
        f = p.formula
        if p.init:
            if ir.has_temporal(f) or ir.has_next(f):
                raise self.error("an `init` condition may not contain next values or temporal "
                                 "operators", p.loc,
                                 "it is about the initial state only; a condition on every "
                                 "step is `always ...`")
            self.add(p, side, "init", f)
            return
        for part in (f.args if isinstance(f, ir.And) else (f,)):
            self.top(p, side, part)

    def top(self, p: Property, side: str, f) -> None:
        if not ir.has_temporal(f):
            if ir.has_next(f):
                raise self.error("this formula reads next values outside `always`; did you mean "
                                 "`always ...`?", f.loc,
                                 "a property without `always` is an initial condition, which "
                                 "cannot look ahead")
            self.add(p, side, "init", f)
            return
        if isinstance(f, ir.Temp) and f.op == "G":
            self.under_g(p, side, f.arg, f.loc)
            return
        if isinstance(f, ir.Temp) and f.op == "F":
            q = f.arg
            if isinstance(q, ir.Temp) and q.op == "G":
                raise self.error("`F G ...` (persistence) is not GR(1); write `G F ...` or "
                                 "`G ...` instead", f.loc,
                                 "`G F p` (p infinitely often) is weaker, `G p` (p always) "
                                 "stronger; `F G` has no GR(1) translation")
            if not _is_state(q):
                what = (f"the temporal operator `{_describe(q)}`" if ir.has_temporal(q)
                        else "next values")
                raise self.error(f"`F p` needs a state formula p; this one has {what}", q.loc,
                                 "a state formula reads current values only, and has no "
                                 "temporal operator")
            m = self._monitor(side, p, "ev")
            self.add(p, side, "init", ir.mk_not(m), m.name)
            self.add(p, side, "safety", ir.mk_iff(ir.shift_next(m), ir.mk_or([m, q])), m.name)
            self.add(p, side, "justice", ir.mk_or([m, q]), m.name)
            return
        if isinstance(f, ir.TempBin):
            a_, b_ = f.left, f.right
            if not (_is_state(a_) and _is_state(b_)):
                raise self.error(f"`{f.op}` needs state formulas on both sides", f.loc,
                                 "a state formula reads current values only, and has no "
                                 "temporal operator")
            a = self._monitor(side, p, "until")
            self.add(p, side, "init", a, a.name)
            self.add(p, side, "safety", ir.mk_iff(ir.shift_next(a), ir.mk_and([a, ir.mk_not(b_)])),
                     a.name)
            self.add(p, side, "safety", ir.mk_implies(a, ir.mk_or([a_, b_])), a.name)
            if f.op == "U":
                self.add(p, side, "justice", ir.mk_not(a), a.name)
            return
        if isinstance(f, ir.Temp) and f.op == "X":
            q = f.arg
            if not _is_state(q):
                raise self.error("`X` at the top level needs a state formula", f.loc)
            first = self._monitor(side, p, "first")
            self.add(p, side, "init", first, first.name)
            self.add(p, side, "safety", ir.mk_not(ir.shift_next(first)), first.name)
            self.add(p, side, "safety", ir.mk_implies(first, ir.shift_next(q)), first.name)
            return
        split = _gf_implication(f)
        if split is not None:
            raise self.gf_implication(p, side, *split, f.loc, precedence=False)
        bad = next(x for x in ir.walk(f) if isinstance(x, (ir.Temp, ir.TempBin)))
        raise self.error(f"`{_describe(bad)}` appears under a Boolean operator other than `&`; "
                         "rewrite it as a conjunction", bad.loc,
                         "a property is a conjunction (`&`) of an init condition, `G` safety, "
                         "`G F` justice and the patterns F p, G (p -> F q), p U q, p W q")

    def under_g(self, p: Property, side: str, g, loc: Location) -> None:
        if isinstance(g, ir.And):
            for part in g.args:
                self.under_g(p, side, part, loc)
            return
        if isinstance(g, ir.Temp) and g.op == "G":
            self.under_g(p, side, g.arg, loc)
            return
        if isinstance(g, ir.Temp) and g.op == "F":
            inner = g.arg
            if isinstance(inner, ir.Temp) and inner.op == "G":
                raise self.error("`G F G ...` is not GR(1)", inner.loc)
            split = _gf_implication(inner, nested=True)
            if split is not None:  # `always eventually p -> always eventually q`, unbracketed
                raise self.gf_implication(p, side, *split, g.loc, precedence=True)
            self.add(p, side, "justice", self.transition(inner, p))
            return
        # response: G (p -> F q), i.e. Or(!p, F q) after folding
        if isinstance(g, ir.Or) and any(isinstance(a, ir.Temp) and a.op == "F" for a in g.args):
            fs = [a for a in g.args if isinstance(a, ir.Temp) and a.op == "F"]
            rest = [a for a in g.args if a not in fs]
            if len(fs) > 1:
                raise self.error("`F p | F q` under `G` is not GR(1); write `F (p | q)`, which "
                                 "means the same", fs[1].loc,
                                 "`G (r -> F p | F q)` is `G (r -> F (p | q))`: one response "
                                 "with one eventuality")
            if len(fs) == 1 and all(_is_state(a) for a in rest) and _is_state(fs[0].arg):
                trigger = ir.mk_not(ir.mk_or(rest))
                q = fs[0].arg
                w = self._monitor(side, p, "resp")
                self.add(p, side, "init", ir.mk_not(w), w.name)
                self.add(p, side, "safety",
                         ir.mk_iff(ir.shift_next(w), ir.mk_and([ir.mk_or([w, trigger]), ir.mk_not(q)])),
                         w.name)
                self.add(p, side, "justice", ir.mk_not(w), w.name)
                return
            raise self.error("`G (p -> F q)` needs state formulas p and q", fs[0].loc,
                             "a state formula reads current values only, and has no temporal "
                             "operator")
        self.add(p, side, "safety", self.transition(g, p))

    # ---- type rules
    @staticmethod
    def _where(c: Constraint, name: str, nxt: bool | None) -> Location:
        """Where constraint `c` reads variable `name` (its next value if `nxt`), if that is
        inside the property's text; else the property."""
        for x in ir.walk(c.formula):
            if (isinstance(x, (ir.BVar, ir.IVar)) and x.name == name and nxt in (None, x.nxt)
                    and inside(x.loc, c.loc)):
                return x.loc
        return c.loc

    def check(self, c: Constraint) -> None:
        reads = ir.variables(c.formula)
        if c.side == "env" and c.part == "init":
            bad = sorted(n for n, _ in reads if self.vars[n].owner == "sys")
            if bad:
                raise SpeccTypeError(
                    f"an initial assumption may not read system variable `{bad[0]}`",
                    self._where(c, bad[0], None), source=self.model.source, code="E029",
                    note="it may read env variables only; state the system's initial values "
                         "with `guarantee init`")
        if c.side == "env" and c.part == "safety":
            bad = sorted(n for n, nx in reads if nx and self.vars[n].owner == "sys")
            if bad:
                raise SpeccTypeError(
                    f"an assumption may not read the next value of system variable `{bad[0]}`",
                    self._where(c, bad[0], True), source=self.model.source, code="E029",
                    note="the environment moves first and cannot see the system's next move; "
                         "drop the prime, or make it a guarantee")

    def run(self) -> GR1Spec:
        for p in self.model.props:
            self.prop(p)
        for c in self.out:
            self.check(c)
        return GR1Spec(self.model.file, self.model.source,
                       list(self.model.variables) + self.new_vars, self.out,
                       dict(self.model.consts), list(self.model.warnings))


def classify(model: Model) -> GR1Spec:
    """Sort the properties of `model` into GR(1) parts, adding pattern monitors."""
    return _Classifier(model).run()
