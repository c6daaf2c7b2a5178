r"""Lints on the game's BDDs: assumptions that cannot all hold, guarantees that cannot.

Issue 12, item 3.  Two questions about the sides of a GR(1) game, each answered
by the fair states of a graph (Emerson and Lei, "Efficient model checking in
fragments of the propositional mu-calculus", LICS 1986): is there any infinite
play from an initial state on which one side's safety holds at every step and
each of its justice goals infinitely often?

    fair(R, J) = nu Z. /\_i mu Y. Z & EX_R( Z' & (J_i | Y') )
    EX_R(T)    = exists x', y'. R & T                   (J_i may read next values)

1. The assumptions (W022).  R = rho_e, with the system's next values free
   (within their domains), from the initial states allowed by theta_e (the
   system's initial values free as well); J = the environment's justice.  If no
   such play exists, the assumptions cannot all hold, whatever the system does:
   every controller wins, and a realizable verdict is vacuous.  This is the
   strongest failure of well-separation in Maoz and Ringert, "On
   well-separation of GR(1) specifications" (FSE 2016): inconsistent
   assumptions.  The verdict reads `REALIZABLE (vacuously: ...)` (`Lints.vacuous`).
2. The assumptions against the guarantees' safety (W026).  The same, with
   R = rho_e & rho_s from theta_e & theta_s.  A system that keeps its initial
   and safety guarantees (as a winning strategy does, as long as the
   environment keeps its safety) then leaves the environment no way to keep its
   assumptions: a realizable verdict is vacuous as well, for every controller.
   Checked only when (1) finds nothing and the verdict is realizable (in an
   unrealizable spec a dead end may be the system's: `always BL <= 26` from an
   initial BL of 27 leaves no step).  This is "vacuous" for a spec, not for a
   strategy: Maoz and Ringert's general non-well-separation (the system *can*
   force a violation, by some strategy) is a game, and is not decided here.
3. The guarantees alone (W023).  R = rho_s, with the environment's next values
   free, from theta_s; J = the system's justice.  If no play exists, the
   guarantees cannot all hold even when the environment cooperates; on an
   unrealizable verdict this is the reason.

When a check fails, the properties responsible are named: a minimal subset of
that side's properties (each property's init, safety and justice conjuncts
together, LTL-pattern monitors with their property) that still has no fair
play, by deletion (drop each one whose removal keeps it unsatisfiable), when the
side has at most `_MAX_MINIMIZE` properties.  Each trial is one fixpoint.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from specc.compiler import Game
from specc.compiler.bdd import Node
from specc.lang.errors import Diagnostic, Location

from .cpre import Schedule
from .gr1 import Solution

__all__ = ["Lints", "check", "fair_states"]

_MAX_MINIMIZE = 40  # properties of one side up to which the responsible ones are named
_MAX_NAMED = 3  # names shown in a headline; more are counted


@dataclass
class Lints:
    """What the lints found: warnings, and why the verdict is vacuous (None: it is not)."""

    warnings: list[Diagnostic] = field(default_factory=list)
    vacuous: str | None = None
    # the properties responsible, for the JSON output: key -> [(name, location)]
    found: dict[str, list[tuple[str, Location | None]]] = field(default_factory=dict)

    def to_json(self) -> dict:
        """`{"vacuous": str | None, KEY: [{"name", "line"}]}` for each check that failed
        (KEY: `assumptions_unsatisfiable`, `assumptions_broken_by_guarantees`,
        `guarantees_unsatisfiable`); a name is null for an unnamed property."""
        out: dict = {"vacuous": self.vacuous}
        for k, v in self.found.items():
            out[k] = [{"name": None if n.startswith(("assume at line", "guarantee at line"))
                       else n, "line": loc.line if loc else None} for n, loc in v]
        return out


def fair_states(game: Game, rel: list[Node], justice: list[Node]) -> Node:
    """The states with an infinite path along the relation `rel` (a list of conjuncts over
    current and next bits) that takes a step in each `justice[i]` (transition-level)
    infinitely often.  Z is narrowed after each goal (as gr1.py's `gauss_seidel`: every
    iterate stays above the fixpoint), Y grows by its frontier."""
    b = game.bdd
    # EX over the relation kept as its conjuncts: clusters of bounded size, each next
    # bit quantified after the last cluster that reads it (as cpre.py does)
    sched = Schedule.of(b, rel, game.xp + game.yp)
    ex = sched.product
    goals = justice or [b.true]
    z = game.dom
    while True:
        before = z
        for j in goals:
            zp = game.prime(z)
            # Y = mu Y. Z & EX( Z' & (J | Y') ): Z-paths to a J-step that lands in Z
            y = frontier = z & ex(zp & j)
            while frontier != b.false:
                frontier = z & ex(game.prime(frontier)) & ~y
                y |= frontier
            z = y
            if z == b.false:
                return z
        if z == before:
            return z


@dataclass
class _Unit:
    """One property of a side: the conjunction of its init and safety constraints, and
    its justice goals."""

    name: str
    loc: Location
    init: Node
    safety: Node
    justice: list[Node]


def _units(game: Game, side: str) -> list[_Unit]:
    b = game.bdd
    bdds = game.constraint_bdds
    units: dict[str, _Unit] = {}
    if len(bdds) != len(game.spec.constraints):  # a game built without them: no names
        return []
    for c, u in zip(game.spec.constraints, bdds):
        if c.side != side:
            continue
        unit = units.setdefault(c.name, _Unit(c.name, c.loc, b.true, b.true, []))
        if c.part == "init":
            unit.init &= u
        elif c.part == "safety":
            unit.safety &= u
        else:
            unit.justice.append(u)
    return list(units.values())


def _unsat(game: Game, units: list[_Unit], base: tuple[Node, list[Node], list[Node]],
           goals: bool) -> bool:
    """No fair play with `base` (init, relation, justice) and `units` (their justice
    too when `goals`)."""
    init, rel, just = base[0], list(base[1]), list(base[2])
    for u in units:
        init &= u.init
        rel.append(u.safety)
        if goals:
            just += u.justice
    return (init & fair_states(game, rel, just)) == game.bdd.false


def _culprits(game: Game, side: str, base: tuple[Node, list[Node], list[Node]],
              goals: bool = True) -> list[_Unit] | None:
    """A minimal subset of the side's properties that, with `base`, has no fair play
    (deletion), or None when there are too many to try or no constraint-level BDDs."""
    units = _units(game, side)
    if not units or len(units) > _MAX_MINIMIZE:
        return None
    chosen = list(units)
    for u in list(chosen):
        rest = [v for v in chosen if v is not u]
        if _unsat(game, rest, base, goals):
            chosen = rest
    return chosen


def _names(units: list[_Unit] | None) -> str:
    """`a` (line 4), `b` (line 7) and lines 5, 6: the named properties first, then the
    lines of the unnamed ones; beyond `_MAX_NAMED`, a count of the rest."""
    if not units:
        return ""
    shown, more = units[:_MAX_NAMED], len(units) - _MAX_NAMED
    unnamed = ("assume at line", "guarantee at line")
    parts = [f"`{u.name}`" + (f" (line {u.loc.line})" if u.loc.line else "")
             for u in shown if not u.name.startswith(unnamed)]
    lines = [u.name.split("line ", 1)[1] for u in shown if u.name.startswith(unnamed)]
    if lines:
        parts.append(("line " if len(lines) == 1 else "lines ") + ", ".join(lines))
    if more > 0:
        return ", ".join(parts) + f" and {more} more"
    return ", ".join(parts[:-1]) + (" and " if len(parts) > 1 else "") + parts[-1]


def _loc(units: list[_Unit] | None) -> Location | None:
    return units[0].loc if units else None


def check(game: Game, solution: Solution) -> Lints:
    """The three checks of the module docstring on `game` (solved as `solution`)."""
    b = game.bdd
    out = Lints()
    # what no property states: the current domains, and the next domains of both sides
    frame = [game.dom, game.prime(game.dom)]
    env_rel = frame + list(game.env_safety)
    sys_rel = frame + list(game.sys_safety)
    env_just = [u for _n, u in game.env_justice]
    sys_just = [u for _n, u in game.sys_justice]
    base: tuple[Node, list[Node], list[Node]] = (game.dom, frame, [])

    # 1. the assumptions alone, the system's values free
    if (game.env_init & game.dom & fair_states(game, env_rel, env_just)) == b.false:
        culprits = _culprits(game, "env", base)
        names = f": {_names(culprits)}" if culprits else ""
        out.warnings.append(Diagnostic(
            f"the assumptions cannot all hold, no infinite play keeps them{names}",
            _loc(culprits), "W022"))
        out.found["assumptions_unsatisfiable"] = [(u.name, u.loc) for u in culprits or []]
        if solution.realizable:
            out.vacuous = f"the assumptions cannot all hold{names}"
    elif solution.realizable:
        # 2. the assumptions with the guarantees' init and safety kept: which guarantees
        # (with all assumptions) leave the environment no fair play.  Only for a
        # realizable verdict: there the system can always keep its safety from the
        # initial states, so a dead end is the environment's; in an unrealizable spec
        # it may be the system's own (`always BL <= 26` from BL = 27)
        init = game.env_init & game.sys_init & game.dom
        if (init & fair_states(game, env_rel + list(game.sys_safety), env_just)) == b.false:
            culprits = _culprits(game, "sys", (game.env_init & game.dom, env_rel, env_just),
                                 goals=False)
            names = f": {_names(culprits)}" if culprits else ""
            out.warnings.append(Diagnostic(
                f"the guarantees leave the environment no way to keep its assumptions{names}",
                _loc(culprits), "W026"))
            out.found["assumptions_broken_by_guarantees"] = [(u.name, u.loc)
                                                             for u in culprits or []]
            out.vacuous = f"the guarantees leave the assumptions no way to hold{names}"

    # 3. the guarantees alone, the environment cooperating
    if (game.sys_init & game.dom & fair_states(game, sys_rel, sys_just)) == b.false:
        culprits = _culprits(game, "sys", base)
        out.warnings.append(Diagnostic(
            "the guarantees cannot all hold, even if the environment cooperates"
            + (f": {_names(culprits)}" if culprits else ""), _loc(culprits), "W023"))
        out.found["guarantees_unsatisfiable"] = [(u.name, u.loc) for u in culprits or []]
    return out
