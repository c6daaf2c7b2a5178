"""A Spectra module, with its imports, translated into the `.gr1` AST, as Spectra means it.

The translation follows SpectraSynthesizer's own (spectra-synt,
`tau.smlab.syntech.gameinputtrans.translator`): its auxiliary player `AUX`, which
holds the variables and constraints of patterns, monitors and past-time operators,
is part of the system player there, so here every such variable is a `sys`
variable and every such constraint a guarantee.  Because each of them is fully
determined by the play (a monitor of the trace), who owns it does not change who
wins; only the justice goal of a pattern stays with the property that used it.

    env/sys/aux VAR       `env`/`sys` variables (`aux` is `sys`); `T[n]` an array 0..n-1
    type T = ...          the type written out at each use
    define d := e         a `const` when `e` is a constant integer, a `define` otherwise
    predicate p(T x): e   a parameterised `define` (inlined where it uses past operators)
    asm/gar [N:] [kind] e `assume`/`guarantee`, kind: none or `ini` an initial condition,
                          `G`/`trans` `always e`, `GF`/`alwEv` `always eventually e`,
                          `alw` (a state invariant) `init e & always next(e)`
    asm N{Int(a..b) i}: e one property per value of `i`, labelled `N[i]`
    pattern P(x){...}     per use: fresh `sys` variables `P_k_var`, its initial and safety
                          parts as guarantees, its `GF` parts with the using property
    monitor T m {...}     a `sys` variable `m`, its parts as guarantees
    counter c(a..b) {...} a `sys` variable `c : a..b`, its predicates as guarantees
                          (`counter_props`, as SpectraSynthesizer's `CounterTranslator`)
    PREV e / Y e          a fresh Boolean `prev_k`: init !prev_k, always prev_k' <-> e
    H e, O e, a S b, a T b  fresh Booleans updated each step (docs/formats.md); in an
                          initial condition each is its value at step 0 (PREV e: false)
    ite(c, a, b)          (c & a) | (!c & b), Boolean only
"""
from __future__ import annotations

import dataclasses
import itertools
import os

from .. import ast as A
from ..errors import (Location, SpeccNameError, SpeccTypeError, SpeccUnsupportedError,
                      SpeccUsageError)
from .parser import (LTL, CounterD, DefineD, Ite, Module, MonitorD, Past, PatternD, PCall,
                     PredicateD, SType, TypeD, VarD, parse_module)

__all__ = ["parse_spectra", "read_module"]

_ORDER = {"<": lambda i, j: i < j, "<=": lambda i, j: i <= j, ">": lambda i, j: i > j,
          ">=": lambda i, j: i >= j}
_PAST_NAMES = {"PREV": "prev", "H": "hist", "O": "once", "S": "since", "T": "trig"}


def read_module(text: str, file: str) -> tuple[Module, list[Module]]:
    """The module of `text` and the modules it imports, transitively (paths relative
    to the importing file's folder; each file once)."""
    main = parse_module(text, file)
    imported: list[Module] = []
    seen = {os.path.abspath(file)} if file != "<stdin>" else set()
    todo = [main]
    while todo:
        mod = todo.pop()
        base = os.path.dirname(mod.file) if mod.file not in ("<stdin>", "<input>") else "."
        for path, loc in mod.imports:
            full = os.path.abspath(os.path.join(base, path))
            if full in seen:
                continue
            seen.add(full)
            try:
                with open(full, encoding="utf-8") as f:
                    sub = parse_module(f.read(), os.path.join(base, path))
            except OSError as e:
                raise SpeccUsageError(f"cannot read the imported file {path!r}: "
                                      f"{e.strerror or e}", loc, source=mod.source,
                                      code="E060", note=f"looked for {full}") from None
            imported.append(sub)
            todo.append(sub)
    return main, imported


def _map(e, f):
    """`e` with `f` applied to each direct child expression (the node rebuilt)."""
    if not dataclasses.is_dataclass(e):
        return e
    changes = {}
    for fld in dataclasses.fields(e):
        if fld.name == "loc":
            continue
        v = getattr(e, fld.name)
        if isinstance(v, tuple):
            nv = tuple(f(x) if dataclasses.is_dataclass(x) else x for x in v)
        elif dataclasses.is_dataclass(v):
            nv = f(v)
        else:
            continue
        if nv is not v:
            changes[fld.name] = nv
    return dataclasses.replace(e, **changes) if changes else e


def _subst(e, env: dict):
    """Replace the names in `env` (parameters, pattern variables) throughout `e`."""
    if isinstance(e, A.Name) and e.id in env:
        return env[e.id]
    if isinstance(e, A.Quant) and e.var in env:
        inner = {k: v for k, v in env.items() if k != e.var}
        return _map(e, lambda c: _subst(c, inner))
    return _map(e, lambda c: _subst(c, env))


def _contains(e, kinds: tuple) -> bool:
    found = False

    def visit(x):
        nonlocal found
        if isinstance(x, kinds):
            found = True
            return x
        return _map(x, visit)

    visit(e)
    return found


def _const_value(e, consts: dict) -> int | None:
    """The value of a constant integer expression (numbers, constant defines, + - *)."""
    if isinstance(e, A.Num):
        return e.value
    if isinstance(e, A.Name) and e.id in consts:
        return consts[e.id]
    if isinstance(e, A.Unary) and e.op == "-":
        v = _const_value(e.expr, consts)
        return None if v is None else -v
    if isinstance(e, A.Binary) and e.op in ("+", "-", "*"):
        a, b = _const_value(e.left, consts), _const_value(e.right, consts)
        if a is None or b is None:
            return None
        return a + b if e.op == "+" else a - b if e.op == "-" else a * b
    return None


class _Translator:
    def __init__(self, main: Module, imported: list[Module]):
        self.main = main
        self.source = main.source
        self.file = main.file
        self.types: dict[str, TypeD] = {}
        self.defines: dict[str, DefineD] = {}
        self.predicates: dict[str, PredicateD] = {}
        self.patterns: dict[str, PatternD] = {}
        self.vars: list[VarD] = []
        self.monitors: list[MonitorD] = []
        self.counters: list[CounterD] = []
        self.ltls: list[LTL] = []
        for mod in imported:
            self.collect(mod, imported=True)
        self.collect(main, imported=False)
        self.names = {d.name for d in self.vars} | set(self.defines) | set(
            self.predicates) | {m.name for m in self.monitors} | {
            c.name for c in self.counters} | set(self.types)
        for t in self.types.values():
            self.names.update(t.type.values)
        for v in self.vars:
            self.names.update(v.type.values)
        self.consts: dict[str, int] = {}
        self.out_vars: list = []
        self.out_defs: list = []
        self.out_props: list = []
        self.labels: set[str] = set()
        self.past: dict = {}
        self.enums: dict[str, tuple[str, ...]] = {}  # enumeration variables: their values
        self.counter = 0

    def err(self, cls, msg: str, loc: Location | None, note: str | None = None):
        """A `cls` error: `msg` the short headline (what to change), `note` the why."""
        src = self.source if loc is None or loc.file == self.file else None
        if src is None and loc is not None:
            try:
                with open(loc.file, encoding="utf-8") as f:
                    src = f.read()
            except OSError:
                src = None
        return cls(msg, loc, source=src, note=note)

    def collect(self, mod: Module, imported: bool) -> None:
        for d in mod.decls:
            if imported and isinstance(d, (VarD, MonitorD, LTL, CounterD)):
                raise self.err(SpeccUnsupportedError, "an imported module with variables, "
                               "monitors or properties is not supported", d.loc,
                               "specc imports the patterns, predicates, defines and types of "
                               "a module")
            name = getattr(d, "name", None)
            tables: dict[type, dict] = {TypeD: self.types, DefineD: self.defines,
                                        PredicateD: self.predicates, PatternD: self.patterns}
            table = tables.get(type(d))
            if table is not None and isinstance(name, str):
                if isinstance(d, TypeD) and name in table and \
                        self.types[name].type.values == d.type.values and \
                        d.type.kind == self.types[name].type.kind == "enum":
                    continue  # the same enumeration declared again, as Spectra allows
                if name in table and not imported:
                    raise self.err(SpeccNameError, f"`{name}` is already declared (at line "
                                   f"{table[name].loc.line})", d.loc)
                table[name] = d
            elif isinstance(d, VarD):
                self.vars.append(d)
            elif isinstance(d, MonitorD):
                self.monitors.append(d)
            elif isinstance(d, CounterD):
                self.counters.append(d)
            elif isinstance(d, LTL):
                self.ltls.append(d)

    def fresh(self, base: str) -> str:
        while True:
            self.counter += 1
            name = f"{base}_{self.counter}"
            if name not in self.names:
                self.names.add(name)
                return name

    def label(self, name: str | None) -> str | None:
        if name is None:
            return None
        out, k = name, 1
        while out in self.labels:
            k += 1
            out = f"{name}_{k}"
        self.labels.add(out)
        return out

    # ---- types
    def vtype(self, st: SType) -> tuple[A.VarType, tuple]:
        dims = st.dims
        while st.kind == "ref":
            td = self.types.get(st.ref)
            if td is None:
                raise self.err(SpeccNameError, f"undeclared type `{st.ref}`", st.loc)
            dims = td.type.dims + dims
            st = td.type
        if st.kind == "bool":
            t: A.VarType = A.TBool(st.loc)
        elif st.kind == "int":
            t = A.TRange(self.expr(st.lo, True), self.expr(st.hi, True), st.loc)
        else:
            t = A.TEnum(tuple(st.values), st.loc)
        out = tuple(A.Dim(A.Num(0, st.loc), A.Binary("-", self.expr(n, True), A.Num(1), st.loc),
                          st.loc) for n in dims)
        return t, out

    def inlined(self, pred: PredicateD) -> bool:
        """Whether the uses of `pred` are expanded in place rather than kept as a
        parameterised define: past operators over the parameters need their own
        variables per use, a `.gr1` define takes no arrays, and an enumeration
        parameter compared by order needs its type (`enum_order`)."""
        def plain(st: SType) -> bool:
            while st.kind == "ref" and st.ref in self.types:
                st = self.types[st.ref].type
            return st.kind in ("bool", "int") and not self.dims_of(st)
        return _contains(pred.body, (Past, PCall)) or not all(
            plain(t) and not self.dims_of(t) for t, _n in pred.params)

    def dims_of(self, st: SType) -> tuple:
        dims = st.dims
        while st.kind == "ref" and st.ref in self.types:
            st = self.types[st.ref].type
            dims = st.dims + dims
        return dims

    def declare(self, owner: str, name: str, st: SType, loc: Location) -> None:
        t, dims = self.vtype(st)
        if isinstance(t, A.TEnum):
            self.enums[name] = t.values
        self.out_vars.append(A.VarDecl("sys" if owner == "aux" else owner, (name,), dims, t,
                                       loc))

    # ---- expressions
    def expr(self, e, init: bool):
        """`e` in the `.gr1` AST; `init`: it is read at the first step only."""
        if isinstance(e, Past):
            return self.past_op(e, init)
        if isinstance(e, PCall):
            return self.call(e, init)
        if isinstance(e, Ite):
            c = self.expr(e.cond, init)
            return A.Binary("|", A.Binary("&", c, self.expr(e.then, init), e.loc),
                            A.Binary("&", A.Unary("!", c, e.loc), self.expr(e.other, init),
                                     e.loc), e.loc)
        out = _map(e, lambda c: self.expr(c, init))
        if isinstance(out, A.Binary) and out.op in _ORDER:
            return self.enum_order(out)
        return out

    def enum_of(self, e) -> tuple[str, ...] | None:
        """The values of the enumeration variable `e` reads (`v`, `v[i]`, `next(v)`)."""
        while isinstance(e, (A.Next, A.Index)):
            e = e.expr if isinstance(e, A.Next) else e.base
        return self.enums.get(e.id) if isinstance(e, A.Name) else None

    def enum_order(self, e: A.Binary):
        """`a < b` on enumerations compares the values' positions in the declaration,
        as in Spectra (which encodes them as integers); `.gr1` compares enumerations
        only by `=`/`!=`, so the comparison is written out as the pairs it allows."""
        values = self.enum_of(e.left) or self.enum_of(e.right)
        if values is None:
            return e
        test = _ORDER[e.op]
        loc = e.loc

        def const(x):
            return x.id if isinstance(x, A.Name) and x.id in values and \
                self.enum_of(x) is None else None

        a, b = const(e.left), const(e.right)
        if a is not None and b is not None:
            return A.BoolLit(test(values.index(a), values.index(b)), loc)
        if b is not None or a is not None:
            var, k = (e.left, values.index(b)) if b is not None else (e.right, values.index(a))
            ok = [v for i, v in enumerate(values)
                  if (test(i, k) if b is not None else test(k, i))]
            if not ok:
                return A.BoolLit(False, loc)
            return A.InSet(var, tuple(A.Name(v, loc) for v in ok), loc)
        pairs: A.Expr = A.BoolLit(False, loc)
        for i, u in enumerate(values):
            ok = [v for j, v in enumerate(values) if test(i, j)]
            if ok:
                case = A.Binary("&", A.Binary("=", e.left, A.Name(u, loc), loc),
                                A.InSet(e.right, tuple(A.Name(v, loc) for v in ok), loc), loc)
                pairs = case if isinstance(pairs, A.BoolLit) else A.Binary("|", pairs, case,
                                                                           loc)
        return pairs

    def call(self, e: PCall, init: bool):
        if e.name in self.patterns:
            raise self.err(SpeccUnsupportedError, f"the pattern `{e.name}` is used inside a "
                           "formula; use it as a whole property", e.loc,
                           "specc translates a pattern only as a whole assumption or "
                           "guarantee")
        pred = self.predicates.get(e.name)
        if pred is None:
            raise self.err(SpeccNameError, f"`{e.name}` is not a predicate or a pattern",
                           e.loc)
        if len(pred.params) != len(e.args):
            raise self.err(SpeccTypeError, f"`{e.name}` takes {len(pred.params)} "
                           f"argument(s), {len(e.args)} given", e.loc)
        if self.inlined(pred):
            # per use: past operators over the parameters need their own variables, and
            # an array parameter is replaced by the array (a `.gr1` define takes values)
            env = {name: a for (_t, name), a in zip(pred.params, e.args)}
            return self.expr(_subst(pred.body, env), init)
        args = tuple(self.expr(a, init) for a in e.args)
        if not args:
            return A.Name(e.name, e.loc)
        return A.Call(e.name, args, e.loc)

    def past_op(self, e: Past, init: bool):
        args = [self.expr(a, init) for a in e.args]
        if init:  # the operator's value at the first step
            if e.op == "PREV":
                return A.BoolLit(False, e.loc)
            if e.op in ("H", "O"):
                return args[0]
            if e.op == "S":
                return args[1]
            return A.Binary("|", args[0], args[1], e.loc)
        key = (e.op, tuple(args))
        if key in self.past:
            return A.Name(self.past[key], e.loc)
        name = self.fresh(_PAST_NAMES[e.op])
        self.past[key] = name
        loc = e.loc
        v = A.Name(name, loc)
        self.out_vars.append(A.VarDecl("sys", (name,), (), A.TBool(loc), loc))
        nxt = A.Next(v, loc)
        if e.op == "PREV":
            ini: A.Expr = A.Unary("!", v, loc)
            step: A.Expr = args[0]
        else:
            first = args[0] if e.op in ("H", "O") else args[1] if e.op == "S" else \
                A.Binary("|", args[0], args[1], loc)
            ini = A.Binary("<->", v, first, loc)
            if e.op == "H":
                step = A.Binary("&", v, A.Next(args[0], loc), loc)
            elif e.op == "O":
                step = A.Binary("|", v, A.Next(args[0], loc), loc)
            else:
                step = A.Binary("|", A.Next(args[1], loc),
                                A.Binary("&", v, A.Next(args[0], loc), loc), loc)
        self.out_props.append(A.Prop("guarantee", None, True, ini, loc))
        self.out_props.append(A.Prop("guarantee", None, False, A.Temporal(
            "G", A.Binary("<->", nxt, step, loc), loc), loc))
        return v

    # ---- properties
    def prop(self, kind: str, name: str | None, temporal: str, body, loc: Location) -> None:
        if temporal == "ini":
            self.out_props.append(A.Prop(kind, self.label(name), True, self.expr(body, True),
                                         loc))
            return
        if temporal == "alw":
            first = self.expr(body, True)
            later = A.Temporal("G", A.Next(self.expr(body, False), loc), loc)
            self.out_props.append(A.Prop(kind, self.label(name), False,
                                         A.Binary("&", first, later, loc), loc))
            return
        e = self.expr(body, False)
        if temporal == "GF":
            e = A.Temporal("F", e, loc)
        self.out_props.append(A.Prop(kind, self.label(name), False, A.Temporal("G", e, loc),
                                     loc))

    def ltl(self, d: LTL) -> None:
        if d.params:
            self.parametric(d, 0, {}, d.name or "")
            return
        self.ltl_body(d, d.body, d.name)

    def parametric(self, d: LTL, k: int, env: dict, name: str) -> None:
        if k == len(d.params):
            self.ltl_body(d, _subst(d.body, env), name)
            return
        st, var = d.params[k]
        if st.kind != "int" or st.dims:
            raise self.err(SpeccUnsupportedError, "a parameter over a domain other than "
                           "`Int(lo..hi)` is not supported", st.loc)
        lo, hi = self.const(st.lo), self.const(st.hi)
        for v in range(lo, hi + 1):
            self.parametric(d, k + 1, {**env, var: A.Num(v, st.loc)}, f"{name}[{v}]")

    def const(self, e) -> int:
        v = _const_value(e, self.consts)
        if v is None:
            raise self.err(SpeccTypeError, "a range bound must be a constant integer",
                           getattr(e, "loc", None))
        return v

    def ltl_body(self, d: LTL, body, name: str | None) -> None:
        if isinstance(body, PCall) and body.name in self.patterns:
            self.pattern_use(d, body, name)
            return
        self.prop(d.kind, name, d.temporal, body, d.loc)

    def pattern_use(self, d: LTL, use: PCall, name: str | None) -> None:
        pat = self.patterns[use.name]
        if len(pat.params) != len(use.args):
            raise self.err(SpeccTypeError, f"the pattern `{pat.name}` takes "
                           f"{len(pat.params)} argument(s), {len(use.args)} given", use.loc)
        env = dict(zip(pat.params, use.args))
        for v in pat.vars:
            fresh = self.fresh(f"{pat.name}_{v.name}")
            env[v.name] = A.Name(fresh, use.loc)
            self.declare("aux", fresh, v.type, use.loc)
        for kind, e, _loc in pat.items:
            body = _subst(e, env)
            if kind == "GF":
                self.prop(d.kind, name, "GF", body, d.loc)
            else:
                self.prop("guarantee", None, kind, body, d.loc)

    def counter_props(self, c: CounterD) -> None:
        """A counter as SpectraSynthesizer's `CounterTranslator` writes it: an
        `Int(lo..hi)` variable, its initial condition, and one safety guarantee per
        predicate -- `inc -> next(c) = c + 1 | overflow`, `dec -> next(c) = c - 1 |
        underflow`, `reset -> next(c) = lo`, and `c` kept when none of them holds.
        Overflow (and underflow) is `false` unless given: `keep` stays at the bound,
        `modulo` goes round to the other one."""
        loc = c.loc
        v = A.Name(c.name, loc)
        nxt = A.Next(v, loc)
        lo, hi = A.Num(self.const(c.lo), loc), A.Num(self.const(c.hi), loc)
        preds: dict = {}
        methods = {"overflow": "false", "underflow": "false"}
        for kind, value, at in c.items:
            if kind in methods:
                methods[kind] = value
            elif kind == "ini":
                self.prop("guarantee", None, "ini", value, at)
            elif kind in preds:
                raise self.err(SpeccNameError, f"the counter `{c.name}` has two `{kind}:` "
                               "predicates", at, "write them as one, joined by `|`")
            else:
                preds[kind] = (value, at)

        def bound(at_bound, to) -> A.Expr:
            return A.Binary("&", A.Binary("=", v, at_bound, loc), A.Binary("=", nxt, to, loc),
                            loc)

        edge = {"false": lambda b, o: A.BoolLit(False, loc), "keep": lambda b, o: bound(b, b),
                "modulo": lambda b, o: bound(b, o)}
        steps = {"inc": ("+", edge[methods["overflow"]](hi, lo)),
                 "dec": ("-", edge[methods["underflow"]](lo, hi))}
        rest: list = []
        for kind in ("inc", "dec", "reset"):
            if kind not in preds:
                continue
            pred, at = preds[kind]
            if kind == "reset":
                then: A.Expr = A.Binary("=", nxt, lo, at)
            else:
                op, over = steps[kind]
                # `c < hi &` changes nothing (c + 1 is out of range there) and keeps the
                # range warning W007 for what the user wrote
                room = A.Binary("<", v, hi, at) if op == "+" else A.Binary(">", v, lo, at)
                then = A.Binary("|", A.Binary("&", room, A.Binary(
                    "=", nxt, A.Binary(op, v, A.Num(1, at), at), at), at), over, at)
            # the predicates are Spectra expressions: `prop` translates the whole body
            self.prop("guarantee", None, "G", A.Binary("->", pred, then, at), at)
            rest.append(A.Unary("!", pred, at))
        still: A.Expr = A.Binary("=", nxt, v, loc)
        if rest:
            cond = rest[0]
            for r in rest[1:]:
                cond = A.Binary("&", cond, r, loc)
            still = A.Binary("->", cond, still, loc)
        self.prop("guarantee", None, "G", still, loc)

    # ---- the whole spec
    def spec(self) -> A.Spec:
        consts = []
        for d in self.defines.values():
            value = _const_value(d.body, self.consts)
            if value is not None and not isinstance(d.body, A.BoolLit):
                self.consts[d.name] = value
                consts.append(A.ConstDecl(d.name, A.Num(value, d.loc), d.loc))
        for var in self.vars:
            self.declare(var.owner, var.name, var.type, var.loc)
        for m in self.monitors:
            self.declare("aux", m.name, m.type, m.loc)
        for c in self.counters:
            self.declare("aux", c.name, SType("int", lo=c.lo, hi=c.hi, loc=c.loc), c.loc)
        for d in self.defines.values():
            if d.name not in self.consts:
                self.out_defs.append(A.DefineDecl(d.name, (), self.expr(d.body, False), d.loc))
        for p in self.predicates.values():
            if p.params and not self.inlined(p):
                self.out_defs.append(A.DefineDecl(p.name, tuple(n for _t, n in p.params),
                                                  self.expr(p.body, False), p.loc))
            elif not p.params:
                self.out_defs.append(A.DefineDecl(p.name, (), self.expr(p.body, False),
                                                  p.loc))
        for m in self.monitors:
            for kind, e, loc in m.items:
                self.prop("guarantee", None, kind, e, loc)
        for c in self.counters:
            self.counter_props(c)
        for ltl in self.ltls:
            self.ltl(ltl)
        self.project_env_inits()
        self.check_reads()
        items = tuple(consts) + tuple(self.out_vars) + tuple(self.out_defs) + tuple(
            self.out_props)
        return A.Spec(items, self.file, self.source,
                      monitors=tuple((m.name, m.loc) for m in self.monitors))


    def project_env_inits(self) -> None:
        """An initial assumption that reads system variables means, in Spectra, that
        some values of them satisfy it (its check is `forall env. (ini_env -> exists
        sys. ini_sys & win)`, with `ini_env` over all variables): the assumption is
        replaced by the disjunction over those variables' values."""
        defs = {d.name: d for d in self.out_defs}
        kinds = {}
        for v in self.out_vars:
            if v.owner == "sys":
                for n in v.names:
                    kinds[n] = v
        for k, p in enumerate(self.out_props):
            if p.kind != "assume" or not p.init:
                continue
            body = self.inline(p.body, defs)
            refs: dict = {}

            def find(x):
                if isinstance(x, A.Index) and isinstance(x.base, A.Name) and \
                        x.base.id in kinds and isinstance(x.index, A.Num):
                    refs[(x.base.id, x.index.value)] = x
                    return x
                if isinstance(x, A.Name) and x.id in kinds:
                    if kinds[x.id].dims:
                        raise self.err(SpeccUnsupportedError, "an initial assumption may not "
                                       f"read system array `{x.id}` at a variable index",
                                       p.loc)
                    refs[(x.id, None)] = x
                return _map(x, find)

            find(body)
            if not refs:
                continue
            choices = []
            total = 1
            for (name, _i) in refs:
                t = kinds[name].type
                if isinstance(t, A.TBool):
                    vals: list = [A.BoolLit(False, p.loc), A.BoolLit(True, p.loc)]
                elif isinstance(t, A.TEnum):
                    vals = [A.Name(v, p.loc) for v in t.values]
                else:
                    assert isinstance(t, A.TRange)
                    vals = [A.Num(v, p.loc) for v in range(self.const(t.lo),
                                                            self.const(t.hi) + 1)]
                choices.append(vals)
                total *= len(vals)
            if total > 4096:
                raise self.err(SpeccUnsupportedError, "an initial assumption that reads "
                               f"{len(refs)} system variables is not supported", p.loc,
                               f"specc writes out their values: {total} combinations, more "
                               "than 4096")
            keys = list(refs)
            out: A.Expr | None = None
            for combo in itertools.product(*choices):
                env = dict(zip(keys, combo))

                def put(x):
                    if isinstance(x, A.Index) and isinstance(x.base, A.Name) and \
                            isinstance(x.index, A.Num) and (x.base.id, x.index.value) in env:
                        return env[(x.base.id, x.index.value)]
                    if isinstance(x, A.Name) and (x.id, None) in env:
                        return env[(x.id, None)]
                    return _map(x, put)

                case = put(body)
                out = case if out is None else A.Binary("|", out, case, p.loc)
            self.out_props[k] = dataclasses.replace(p, body=out)

    def inline(self, e, defs: dict):
        """`e` with every define expanded (for `project_env_inits`)."""
        if isinstance(e, A.Name) and e.id in defs and not defs[e.id].params:
            return self.inline(defs[e.id].body, defs)
        if isinstance(e, A.Call) and e.name in defs:
            d = defs[e.name]
            return self.inline(_subst(d.body, dict(zip(d.params, e.args))), defs)
        return _map(e, lambda c: self.inline(c, defs))

    def check_reads(self) -> None:
        """Refuse, at their property, the two readings GR(1) has no place for: an
        assumption that reads a system variable's next value, and an initial condition
        that reads next values (Spectra accepts both and gives them no documented
        meaning; its folders call some of these specs realizable)."""
        defs = {d.name: d for d in self.out_defs}
        sys_vars = {n for v in self.out_vars if v.owner == "sys" for n in v.names}
        memo: dict[str, tuple[frozenset, frozenset]] = {}

        def of_define(name: str) -> tuple[frozenset, frozenset]:
            if name not in memo:
                memo[name] = (frozenset(), frozenset())  # a cycle is the compiler's error
                cur: set = set()
                nxt: set = set()
                walk(defs[name].body, False, cur, nxt)
                memo[name] = (frozenset(cur), frozenset(nxt))
            return memo[name]

        def walk(e, under: bool, cur: set, nxt: set) -> None:
            stack = [(e, under)]
            while stack:
                x, u = stack.pop()
                if isinstance(x, A.Next):
                    stack.append((x.expr, True))
                    continue
                name = x.id if isinstance(x, A.Name) else x.name if isinstance(x, A.Call) \
                    else None
                if name is not None and name in defs:
                    c, n = of_define(name)
                    (nxt if u else cur).update(c)
                    nxt.update(n)
                elif name is not None:
                    (nxt if u else cur).add(name)
                for fld in dataclasses.fields(x) if dataclasses.is_dataclass(x) else ():
                    v = getattr(x, fld.name)
                    for c in v if isinstance(v, tuple) else (v,):
                        if dataclasses.is_dataclass(c) and fld.name != "loc":
                            stack.append((c, u))

        for p in self.out_props:
            cur: set = set()
            nxt: set = set()
            walk(p.body, False, cur, nxt)
            if p.init and nxt:
                raise self.err(SpeccUnsupportedError, "an initial condition reads next "
                               "values; add `G`, or drop `next`", p.loc,
                               "a property without `G`, `GF` or `alw` is about the initial "
                               "state only")
            bad = sorted(nxt & sys_vars)
            if p.kind == "assume" and bad:
                raise self.err(SpeccUnsupportedError, "an assumption may not read the next "
                               f"value of system variable `{bad[0]}`", p.loc,
                               "the environment moves first, so GR(1) gives it no meaning; "
                               "drop `next`, or make it a guarantee")


def parse_spectra(text: str, file: str = "<input>") -> A.Spec:
    """Read Spectra `text` (imports relative to `file`'s folder) into the `.gr1` AST."""
    main, imported = read_module(text, file)
    try:
        return _Translator(main, imported).spec()
    except RecursionError:
        raise SpeccUnsupportedError("the formulas are nested too deeply to translate",
                                    Location(file), source=text, code="E006") from None

