"""Initial states from which the environment cannot move: realizability "for free".

A state from which no next input satisfies the environment's safety `rho_e` is
won by the system (the environment has broken its promise: `docs/semantics.md`).
An unprimed formula under `always` in an assumption (Slugs: a formula in
`[ENV_TRANS]` without primes) constrains the current state too, so an initial
state that violates it has no legal environment move, and a spec can be
realizable for that reason alone.  Slugs reads such specs the same way and says
nothing; specc gives the same verdict and says so:

    dead    = dom & !(exists x'. rho_e)                 no legal environment move
    initial = theta_e & theta_s & dom                   allowed by both initial conditions

`check(game, solution)` returns `None` when the spec is unrealizable or no
initial state is dead; otherwise a `Vacuity` with how many initial states are
dead, one of them, the environment safety constraints that block it (a
minimal set: each alone if one suffices, else a subset none of whose members
can be dropped), and whether the verdict depends on them: the initial
condition of the chosen reading is checked once more with the dead states
counted as lost for the system (`W & !dead`), and without the initial inputs
that no initial output allowed by theta_s keeps out of `dead` (there the
environment's own initial condition breaks its assumptions, whatever the
system does; if every initial input is such, the environment cannot start at
all and the verdict depends on it).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from specc.compiler import Game
from specc.compiler.bdd import Node
from specc.lang.errors import Diagnostic, Location

from .gr1 import Solution
from .initial import InitSemantics, check_initial, least

__all__ = ["Vacuity", "check"]


@dataclass
class Vacuity:
    """Initial states without a legal environment move, and why."""

    count: int  # initial states (over inputs and outputs) without a legal env move
    state: dict  # one of them, in spec values
    blocking: list[tuple[str, Location | None]]  # the env safety constraints that block it
    only_reason: bool  # the verdict holds only because of these states
    semantics: InitSemantics
    witness: dict | None = None  # for only_reason: what fails when they are counted as lost
    extra: dict = field(default_factory=dict)
    env_fault: bool = False  # every such state comes from initial inputs no output saves

    def message(self) -> str:
        """The headline (short; the long story is the explanation of W001/W002)."""
        names = _names(self.blocking)
        many = f"{self.count} initial states" if self.count != 1 else "an initial state"
        if self.only_reason:
            return f"vacuous: {names} leave{self._s} {many} no environment move"
        return f"{names} leave{self._s} {many} no environment move"

    @property
    def _s(self) -> str:
        return "s" if len(self.blocking) == 1 else ""

    def note(self) -> str:
        """The second line: an example state and what the verdict depends on."""
        shown = ", ".join(f"{k}={_val(v)}" for k, v in self.state.items()) or "(no variables)"
        if self.only_reason:
            why = (f"the verdict depends on them (unrealizable under --init {self.semantics} "
                   "without them); add the constraint to `assume init`, or prime it")
        elif self.env_fault:  # the inputs are the environment's own breach
            why = "inputs `assume init` allows; no initial output saves them, no verdict needs them"
        else:
            why = "the verdict does not depend on them: other initial states win"
        return f"e.g. {shown}: {why}"

    @property
    def code(self) -> str:
        return "W002" if self.only_reason else "W001"

    def diagnostic(self) -> Diagnostic:
        loc = next((loc for _n, loc in self.blocking if loc is not None and loc.line), None)
        return Diagnostic(self.message(), loc, self.code, self.note())


def _names(blocking: list[tuple[str, Location | None]]) -> str:
    """The blocking constraints in a headline: their names (an unnamed one by its line),
    the first two and how many more."""
    if len(blocking) == 1 and blocking[0][0].startswith("assume at ") and blocking[0][1]:
        return "this assumption"  # unnamed, and the caret points at it
    shown = [n.replace("assume at line", "the assumption at line") if n.startswith("assume at ")
             else n if n.startswith("the range") else f"`{n}`" for n, _loc in blocking]
    if len(shown) > 2:
        return f"{shown[0]}, {shown[1]} and {len(shown) - 2} more"
    return " and ".join(shown)


def _val(v) -> str:
    return str(v).lower() if isinstance(v, bool) else str(v)


def _dead(game: Game):
    """Current states (within the domain) from which no next input satisfies rho_e."""
    b = game.bdd
    can_move = b.true
    # exists x'. /\ rho_e_i: one and-exists at the end, the conjunction built first
    for c in game.env_safety:
        can_move &= c
    return game.dom & ~b.exist(game.xp, can_move)


def _blocking(game: Game, cube) -> list[tuple[tuple[str, Location | None], Node]]:
    """A minimal set of env safety constraints that leave the state `cube` no move:
    ((name, location), BDD) pairs."""
    b = game.bdd
    named: list[tuple[str, Location | None]] = [
        (c.name, c.loc) for c in game.spec.part("env", "safety")]
    ints = [v.name for v in game.variables if v.owner == "env" and v.kind != "bool"
            and v.size != 1 << v.nbits]
    named.append((f"the range of {', '.join(ints)}" if ints else "the ranges of the inputs",
                  None))
    parts = list(zip(named, game.env_safety))

    def blocks(us) -> bool:
        r = cube
        for u in us:
            r &= u
        return b.exist(game.xp, r) == b.false

    alone = [(n, u) for n, u in parts if blocks([u])]
    if alone:
        return alone
    chosen = list(parts)
    for item in list(chosen):  # deletion: drop each one that is not needed
        rest = [p for p in chosen if p is not item]
        if blocks([u for _n, u in rest]):
            chosen = rest
    return chosen


def check(game: Game, solution: Solution) -> Vacuity | None:
    """Dead initial states of a realizable spec (see the module docstring), or None."""
    if not solution.realizable:
        return None
    b = game.bdd
    dead = _dead(game)
    initial = game.env_init & game.sys_init & game.dom
    bad = initial & dead
    if bad == b.false:
        return None
    bits = game.x + game.y
    count = b.count(bad, bits)
    sem = solution.init_semantics
    # initial inputs that no initial output the guarantees allow can save: the
    # environment's own initial condition contradicts its assumptions there, which
    # is its breach, whatever the system does; the verdict is judged without them
    # (unless they are all there is: then the environment cannot start at all)
    saved = b.exist(game.y, game.sys_init & game.dom & ~dead)
    self_blocked = b.exist(game.y, initial) & ~saved
    env_fault = (bad & ~self_blocked) == b.false
    rest = game.env_init & ~self_blocked
    if b.exist(game.x, rest & game.env_dom) == b.false:
        holds, witness = False, None
    else:
        holds, witness = check_initial(dataclasses.replace(game, env_init=rest),
                                       solution.winning & ~dead, sem)
    pick = bad
    if not holds and witness:  # show a dead state the verdict depends on
        pick = bad & game.encode(witness)
        if pick == b.false:
            pick = bad
    # the least such state in spec order (`initial.least`): a function of the set,
    # not of the manager's variable order, so the message is the same on every run
    state = least(game, pick, game.variables)
    assert state is not None  # pick is not empty
    cube = game.encode(state)
    blocking = _blocking(game, cube)
    # show the values of the variables the blocking constraints read (now, not next)
    read = set()
    for _n, u in blocking:
        read |= b.support(u)
    shown = {v.name for v in game.variables if set(v.bits) & read}
    if shown:
        state = {k: x for k, x in state.items() if k in shown}
    return Vacuity(count, state, [n for n, _u in blocking], not holds, sem,
                   witness if not holds else None, env_fault=env_fault)
