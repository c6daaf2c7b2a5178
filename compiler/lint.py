"""Lints that need no solving: constant constraints and unused names (issue 12, item 3).

Two families of warnings, each computed once per compile (`compile_spec` calls
both and appends them to `game.warnings`, which every command prints):

- `constant_constraints(game)`: an init, safety or justice constraint whose BDD
  is constant within the variables' domains.  `always (button & room != B ->
  button)` holds in every state and constrains nothing; `always (x & !x)` holds
  in none.  Both are almost always typing slips, most often a missing prime
  (`button'`).  For a constant *safety* constraint, each occurrence of a current
  value is primed in turn, the last in source order first (the type rules of
  `temporal.py` kept: an assumption may not read a system variable's next
  value), the constraint is bit-blasted again, and the first that makes it
  non-constant is named: "did you mean `button'`?".  Only constant constraints
  are bit-blasted again, so the cost is one BDD test per constraint.
- `unused_names(spec, model)`: variables declared and never read by any
  property (a define or transition system counts where a property uses it;
  a transition system's own `init` and edges do not count as reading its state),
  and defines never expanded.  One warning per declaration (an array once, when
  none of its elements is read).

Codes (explanations in `specc.lang.codes`): W020 holds in every state, W021
holds in no state, W024 variable never read, W025 define never used.

Imported specs: Slugs files declare every bit they use and have no defines, and
their tautologies (`[SYS_LIVENESS] 1`) are Slugs' idiom for "no goal", so
the unused-name lint runs for `.gr1` sources only (`spec.file` not of a
Slugs or Spectra extension), and the constraints that hold everywhere are
reported once per imported file (Slugs and Spectra authors write free choice as
`x' | !x'`); a justice goal that is the literal `true` is never reported.  On the
corpora in tests/corpus, reporting all of them would give 39 W020 on 11 of the 45
Slugs files, 49 on the 230 Spectra files, 152 on 12 gr1experiments files, and
509 unused defines on the Spectra files (their pattern libraries).
"""
from __future__ import annotations

import dataclasses

from specc.lang import ast as A
from specc.lang.errors import Diagnostic, Location, inside

from . import ir
from .bdd import Node
from .bitblast import Blaster
from .elaborate import Model
from .temporal import Constraint

__all__ = ["constant_constraints", "unused_names", "owner_word", "is_imported"]

def owner_word(side: str) -> str:
    """`assumption` or `guarantee`, as the spec writes its properties."""
    return "assumption" if side == "env" else "guarantee"


def _title(c: Constraint) -> str:
    """How a message names the property a constraint comes from: `guarantee `safe``, or
    `the guarantee` when it has no name of its own (the location says which)."""
    who = owner_word(c.side)
    if c.name.startswith(("assume at line", "guarantee at line")):
        return f"this {who}"
    return f"{who} `{c.name}`"


def _where(c: Constraint) -> Location:
    """The conjunct's own text when it lies inside the property, else the property."""
    loc = getattr(c.formula, "loc", None)
    if loc is not None and inside(loc, c.loc):
        return loc
    return c.loc


def _occurrences(f: ir.Formula, within: Location) -> list:
    """Current-value variable nodes of `f` written inside `within`, in source order."""
    seen: dict[int, object] = {}
    for x in ir.walk(f):
        if isinstance(x, (ir.BVar, ir.IVar)) and not x.nxt and inside(x.loc, within):
            seen.setdefault(id(x), x)
    return sorted(seen.values(), key=lambda x: (x.loc.line, x.loc.column))


def _replace(f, target, new):
    """`f` with the node `target` (by identity) replaced by `new`; other nodes shared."""
    memo: dict[int, object] = {}

    def go(n):
        if n is target:
            return new
        hit = memo.get(id(n))
        if hit is not None:
            return hit
        kids = ir.children(n)
        if not kids:
            out = n
        else:
            repl = [go(k) for k in kids]
            if all(a is b for a, b in zip(repl, kids)):
                out = n
            elif isinstance(n, (ir.And, ir.Or)):
                out = dataclasses.replace(n, args=tuple(repl))
            elif isinstance(n, (ir.Not, ir.Temp, ir.Mul)):
                out = dataclasses.replace(n, arg=repl[0])
            else:  # Xor, Iff, Cmp, TempBin, Add: left and right
                out = dataclasses.replace(n, left=repl[0], right=repl[1])
        memo[id(n)] = out
        return out

    return go(f)


def _shown(x) -> str:
    return f"{x.name}'"


def _prime_hint(game, bl: Blaster, group: list[tuple[Constraint, Node]], care,
                value: bool):
    """The last current-value occurrence (in source order, over the conjuncts of one
    property) whose prime makes the property's part non-constant: the node, or None.
    The last first: a missing prime is most often in the consequent, the value the
    step is to reach (`a -> b` meant as `a -> b'`)."""
    owners = {v.name: v.owner for v in game.variables}
    b = game.bdd
    cands = []
    for k, (c, _u) in enumerate(group):
        for x in _occurrences(c.formula, c.loc):
            if c.side == "env" and owners.get(x.name) == "sys":
                continue  # an assumption may not read a system variable's next value
            cands.append((x.loc.line, x.loc.column, k, x))
    cands.sort(key=lambda t: t[:3], reverse=True)
    try:
        for _l, _c, k, x in cands:
            c, _u = group[k]
            u = bl.formula(_replace(c.formula, x, dataclasses.replace(x, nxt=True)))
            for j, (_c2, u2) in enumerate(group):
                if j != k:
                    u &= u2
            if (care & u) != b.false and (care & ~u) != b.false:
                return x
    except RecursionError:  # a formula nested too deeply to rebuild: no hint
        return None
    return None


def constant_constraints(game, *, imported: bool = False) -> list[Diagnostic]:
    """W020/W021: properties of `game` whose init, safety or justice part holds in every
    state or in none, within the variables' domains (see the module docstring).

    A property's part is the conjunction of its conjuncts (`always (a & b)` is split
    into `always a` and `always b`): it is reported when that conjunction holds
    nowhere, and each conjunct that holds everywhere is reported on its own.  Monitor
    constraints of LTL patterns are the compiler's, not the user's, and are skipped.

    `imported` (a Slugs or Spectra file): the constraints that hold everywhere are
    reported once, at the first, with how many there are: those formats spell "free
    choice" as a tautology (`obstacle' | !obstacle'`), and the corpora hold many."""
    b = game.bdd
    bdds = getattr(game, "constraint_bdds", None) or []
    constraints = game.spec.constraints
    if len(bdds) != len(constraints):
        return []
    care = game.dom & game.prime(game.dom)
    groups: dict[tuple[str, str, str], list[tuple[Constraint, Node]]] = {}
    names = {v.name for v in game.variables}
    for c, u in zip(constraints, bdds):
        if c.monitor is not None:
            continue
        ts, _, what = c.name.rpartition(".")
        if ts in names and what in ("init", "edges"):
            # a transition system's own init and edges: one that allows every move is an
            # idiom (its edge labels are what properties read), and states without an
            # edge are elaborate's warning already
            continue
        if c.part == "justice" and isinstance(c.formula, ir.BConst) and c.formula.value:
            continue  # `always eventually true`: Slugs' way of writing "no goal"
        groups.setdefault((c.side, c.name, c.part), []).append((c, u))
    bl: Blaster | None = None
    out: list[Diagnostic] = []
    for (_side, _name, part), group in groups.items():
        # (on a slugsin file a group is a whole section, [SYS_TRANS] say, so this builds
        # its monolithic relation once; the sifting that sets off leaves an order under
        # which jcss12_10's fixpoint ran about twice as fast as with the lint left out:
        # mind the fixpoint before making this cheaper)
        conj = b.true
        for _c, u in group:
            conj &= u
        if (care & conj) == b.false:
            found = [(group, False, group[0][0].loc if len(group) > 1 else _where(group[0][0]))]
        else:
            found = [([(c, u)], True, _where(c)) for c, u in group if (care & ~u) == b.false]
        for members, value, loc in found:
            hint = None
            if part == "safety":
                if bl is None:
                    bl = Blaster(b, {v.name: v for v in game.variables})
                hint = _prime_hint(game, bl, members, care, value)
            what = _title(members[0][0])
            msg = f"{what} holds in {'every' if value else 'no'} state"
            if value:
                msg += ": it constrains nothing"
            if hint is not None:
                msg += f"; did you mean `{_shown(hint)}`?"
                loc = hint.loc
            out.append(Diagnostic(msg, loc, "W020" if value else "W021"))
    every = [w for w in out if w.code == "W020"]
    if imported and len(every) > 1:
        first = every[0]
        out = [w for w in out if w.code != "W020"]
        out.insert(0, dataclasses.replace(first, message=(
            f"{first.message.split(';')[0]} (and {len(every) - 1} more constraint"
            f"{'s' if len(every) > 2 else ''} of this file)")))
    return out


# ---- unused names ------------------------------------------------------------------

_FOREIGN = (".structuredslugs", ".slugsin", ".spectra", ".txt")


def is_imported(spec: A.Spec) -> bool:
    """`spec` was read from a Slugs or Spectra file (by the extension of its name)."""
    return spec.file.endswith(_FOREIGN)


def _defines(items) -> list[A.DefineDecl]:
    # a define is declared at the top level only (elaborate refuses one inside `forall`)
    return [item for item in items if isinstance(item, A.DefineDecl)]


def unused_names(spec: A.Spec, model: Model) -> list[Diagnostic]:
    """W024/W025: variables never read, defines never used (`.gr1` sources only)."""
    if is_imported(spec):
        return []
    reads: set[str] = set()
    ts_names = {p.name.rsplit(".", 1)[0] for p in model.props
                if p.origin in ("ts-init", "ts-edges")}
    for p in model.props:
        own = p.name.rsplit(".", 1)[0] if p.origin in ("ts-init", "ts-edges") else None
        for name, _nxt in ir.variables(p.formula):
            if name != own:
                reads.add(name)
    out: list[Diagnostic] = []
    # one warning per declaration: an array (its elements share the declaration's
    # location and are named `O[1]`, `O[2]`, ...) only when no element is read
    groups: dict[str, list] = {}
    for v in model.variables:
        if not v.monitor:
            groups.setdefault(v.name.split("[", 1)[0], []).append(v)
    for base, vs in groups.items():
        if any(v.name in reads for v in vs):
            continue
        v = vs[0]
        kind = ("transition system" if base in ts_names
                else "input" if v.owner == "env" else "output")
        what = f"array `{base}`" if len(vs) > 1 or v.name != base else f"`{base}`"
        out.append(Diagnostic(f"{kind} {what} is declared but never read by any property",
                              v.loc, "W024"))
    for d in _defines(spec.items):
        if d.name not in model.used_defines:
            out.append(Diagnostic(f"define `{d.name}` is never used", d.loc, "W025"))
    out.sort(key=lambda w: (w.loc.line, w.loc.column) if w.loc else (0, 0))
    return out
