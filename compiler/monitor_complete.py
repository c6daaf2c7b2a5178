"""Incomplete Spectra monitors (W027): a monitor without a value where the play may be.

A Spectra `monitor T m { ... }` is a variable the system does not choose: its
constraints are meant to *compute* it from the play (Maoz and Ringert, "Spectra: a
specification language for reactive systems", SoSyM 2021, on monitors).  The
importer (`lang/spectra/translate.py`) writes it as SpectraSynthesizer does, a `sys`
variable whose constraints are guarantees.  So where a monitor's constraints leave
it no value, it computes nothing: it forbids the play from going there, and the
system is blamed, which can make a spec unrealizable for that reason alone
(`G floor1 <-> current = 1` leaves `current` no value between floors).

SpectraSynthesizer has a completeness check (spectra-synt,
`checkMonitorsForCompleteness`, `performMonitorCompletenessCheck`): every initial
assignment of the other variables leaves the monitor an initial value, and in every
state reachable under the monitor's own constraints every next assignment of the
other variables leaves it a next value.  This module reports two of those failures,
the ones that are almost always mistakes, on the compiled game:

1. an initial assignment that the rest of the spec allows (the assumptions' and the
   other guarantees' initial conditions) and that leaves the monitor no initial value;
2. a state that the rest of the spec allows (its safety constraints without `next`
   over the variables the monitor reads) in which no value of the monitor, and no
   next state, satisfies the monitor's constraints: they contradict each other there.

What it leaves out is Spectra's second half proper: a move after which the monitor
has no next value, such as `goingUp <-> next(h) = h + 1` at the top of `h`'s range.
Such a monitor restricts the system's moves, which is usually meant (the same specs
forbid going up at the top floor in a guarantee), and on the SYNTECH corpus it
warns on many realizable specs.  Both checks cost a few BDD operations over the
variables the monitor reads, not a step of the game (and leave no garbage of that
size behind, which would change when CUDD reorders during the fixpoint).  A state
is shown over the fewest variables that make it fail.

The monitor's constraints are the guarantees written inside its `monitor` block,
with the past-time variables translated from it (the importer records each
monitor's block in `Spec.monitors`).
"""
from __future__ import annotations

from specc.lang.errors import Diagnostic, Location, inside

from .bitblast import Blaster
from .symbols import Variable

__all__ = ["incomplete_monitors"]

_SHOWN = 4  # values in a headline


def _values(game, bits: dict, variables: list[Variable], primed: bool) -> str:
    """`name=value, ...` for those of `variables` that `bits` assigns (`Game.decode`)."""
    values = game.decode(bits, primed=primed)
    shown = []
    for v in variables:
        if v.name in values:
            x = values[v.name]
            shown.append(f"{v.name}={str(x).lower() if v.kind == 'bool' else x}")
    return ", ".join(shown)


def _pick(b, u, care: list[str]) -> dict:
    """One assignment of `care` in `u`, the other bits quantified away first."""
    rest = b.support(u) - set(care)
    return next(iter(b.pick_iter(b.exist(rest, u) if rest else u, care)))


def _fewest(game, region, bits: dict, variables: list[Variable]) -> list[Variable]:
    """The variables of the assignment `bits` that suffice for it to lie in `region`
    (greedily, in declaration order): the headline shows those only."""
    b = game.bdd
    kept = list(variables)
    for v in variables:
        rest = [w for w in kept if w is not v]
        cube = game.dom
        for w in rest:
            for x in w.bits:
                cube &= b.var(x) if bits[x] else ~b.var(x)
        if cube & ~region == b.false:
            kept = rest
    return kept


def incomplete_monitors(game, monitors) -> list[Diagnostic]:
    """W027: the monitors of `monitors` ((name, block span), from `Spec.monitors`) whose
    constraints leave them without a value where the rest of the spec lets the play
    start or be (the module docstring)."""
    b = game.bdd
    bdds = getattr(game, "constraint_bdds", None) or []
    if len(bdds) != len(game.spec.constraints):
        return []
    nexts = game.xp + game.yp
    primed = set(nexts)
    bl = Blaster(b, {v.name: v for v in game.variables})
    out: list[Diagnostic] = []
    for name, span in monitors:
        mine = [v for v in game.variables if v.owner == "sys" and (
            v.name == name or v.name.startswith(name + "[") or inside(v.loc, span))]
        # the rest of the spec: its initial conditions, and its safety constraints that
        # read no next value and only variables the monitor reads (the states they
        # allow there).  Everything is kept to those variables: the whole relation
        # would cost a step of the fixpoint, and garbage on that scale, left in the
        # manager, changes when CUDD reorders during the fixpoint (once 40x slower)
        init, trans = b.true, b.true
        init_rest = game.env_init & game.dom
        rest: list = []
        for c, u in zip(game.spec.constraints, bdds):
            own = c.side == "sys" and inside(c.loc, span)
            if c.part == "init" and c.side == "sys":
                init, init_rest = (init & u, init_rest) if own else (init, init_rest & u)
            elif c.part == "safety" and own:
                trans &= u
            elif c.part == "safety" and not (b.support(u) & primed):
                rest.append(u)
        cur = [bit for v in mine for bit in v.bits]
        read = b.support(init) | b.support(trans)
        others = [v for v in game.variables if v not in mine
                  and any(bit in read or bit + "'" in read for bit in v.bits)]
        local = {x for v in mine + others for x in v.bits}
        dom_now, dom_next = b.true, b.true
        for v in mine + others:
            dom_now &= bl.domain(v, False)
            dom_next &= bl.domain(v, True)
        states_rest = dom_now
        for u in rest:
            if b.support(u) <= local:
                states_rest &= u
        shown = [x for v in others for x in v.bits]
        loc = Location(span.file, span.line, span.column, span.line, span.column + 6)
        note = ("its constraints are guarantees, so the system must keep the play out of "
                "there: give the monitor a value in every case")
        # 1. an initial value wherever the rest of the spec lets the play start
        missing = b.exist(cur, init_rest) & ~b.exist(cur, init_rest & init)
        if missing != b.false:
            bits = _pick(b, missing, shown)
            out.append(Diagnostic(
                f"the monitor `{name}` has no initial value when "
                f"{_values(game, bits, others, False) or 'the spec starts'}", loc, "W027",
                note=note))
            continue
        # 2. a value in every state the rest of the spec allows a move from: a constraint
        # without `next` (`G floor1 <-> current = 1`) restricts the current state itself
        valueless = b.exist(cur, dom_now) & ~b.exist(cur + nexts, trans & dom_now & dom_next)
        nowhere = b.exist(cur, states_rest) & valueless
        if nowhere != b.false:
            bits = _pick(b, nowhere, shown)
            needed = _fewest(game, valueless, bits, others)
            state = _values(game, bits, needed, False)
            head = _values(game, bits, needed[:_SHOWN], False)
            if len(needed) > _SHOWN:  # the headline stays short; the note has the state
                head += f", ... ({len(needed)} values)"
            out.append(Diagnostic(
                f"no value of the monitor `{name}` satisfies its constraints when {head}",
                loc, "W027", note=note if head == state else f"when {state}"))
    return out
