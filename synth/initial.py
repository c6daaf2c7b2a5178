"""Readings of the initial condition of a GR(1) game, selectable by name.

With theta_e the env initial condition (over inputs x), theta_s the sys initial
condition (over x and outputs y) and W the winning region:

    forall-exists   for all x with theta_e there is a y with theta_s and (x, y) in W
                    (Slugs' default)
    forall-forall   every (x, y) with theta_e and theta_s is in W
                    (alias `robotics`; Slugs' --sysInitRoboticsSemantics)
    exists-forall   there is a y such that for all x with theta_e: theta_s and (x, y) in W
                    (the system fixes its initial outputs before seeing the inputs)
    exists-exists   there is (x, y) with theta_e, theta_s and (x, y) in W
                    (the system picks the whole initial state)

Each function returns whether the condition holds and, when it does not, a
witness: the initial inputs (and outputs) on which it fails.
"""
from __future__ import annotations

import enum

from specc.compiler import Game
from specc.lang.errors import SpeccUsageError

__all__ = ["InitSemantics", "DEFAULT_INIT", "SEMANTICS", "ALIASES", "canonical_semantics",
           "check_initial"]


class InitSemantics(enum.StrEnum):
    """A reading of the initial condition.  Parsed once, where a user names it
    (`InitSemantics.parse`: the CLI's `--init`, the public API); everything below
    takes the enum.  The value is the name users write, so it prints and
    serialises (JSON, trace headers) as that name."""

    FORALL_EXISTS = "forall-exists"
    FORALL_FORALL = "forall-forall"
    EXISTS_FORALL = "exists-forall"
    EXISTS_EXISTS = "exists-exists"

    @classmethod
    def parse(cls, name: "str | InitSemantics") -> "InitSemantics":
        """The reading `name` names (a canonical name or an alias of `ALIASES`)."""
        if isinstance(name, cls):
            return name
        try:
            return cls(ALIASES.get(name, name))
        except ValueError:
            raise SpeccUsageError(f"unknown initial-condition semantics {name!r}; choose one of: "
                                  + ", ".join(SEMANTICS + tuple(ALIASES))) from None

    @property
    def env_universal(self) -> bool:
        """Is every initial input allowed by theta_e considered (forall), or one (exists)?"""
        return self in (InitSemantics.FORALL_EXISTS, InitSemantics.FORALL_FORALL)

    @property
    def sys_universal(self) -> bool:
        """Must every initial output allowed by theta_s win (forall), or one (exists)?"""
        return self is InitSemantics.FORALL_FORALL

    @property
    def sys_first(self) -> bool:
        """Does the system fix its initial outputs before it sees the inputs?"""
        return self is InitSemantics.EXISTS_FORALL

    @property
    def text(self) -> str:
        """What the reading says, in one line (the CLI prints it)."""
        return _TEXT[self]


DEFAULT_INIT = InitSemantics.FORALL_EXISTS
SEMANTICS = tuple(s.value for s in InitSemantics)
ALIASES = {"robotics": InitSemantics.FORALL_FORALL.value, "slugs": InitSemantics.FORALL_EXISTS.value}
_TEXT = {
    InitSemantics.FORALL_EXISTS: "for every initial input allowed by the assumptions there is an "
                                 "initial output allowed by the guarantees from which the system "
                                 "wins",
    InitSemantics.FORALL_FORALL: "every initial state allowed by the assumptions and guarantees "
                                 "together must be winning",
    InitSemantics.EXISTS_FORALL: "the system fixes its initial outputs before it sees the initial "
                                 "inputs",
    InitSemantics.EXISTS_EXISTS: "the system picks the whole initial state",
}


def canonical_semantics(name: "str | InitSemantics") -> InitSemantics:
    """`InitSemantics.parse(name)`."""
    return InitSemantics.parse(name)


def _pick(game: Game, u, bits) -> dict | None:
    if u == game.bdd.false:
        return None
    for a in game.bdd.pick_iter(u, bits):
        return game.decode(a)
    return None  # pragma: no cover


def check_initial(game: Game, winning, semantics: str) -> tuple[bool, dict | None]:
    """Does the initial condition hold for the set `winning`?  (holds, witness)."""
    b = game.bdd
    sem = canonical_semantics(semantics)
    te, ts = game.env_init, game.sys_init
    x, y = game.x, game.y
    if sem == "forall-exists":
        good = b.exist(y, ts & winning)
        bad = te & ~good
        return bad == b.false, _pick(game, b.exist(y, bad), x)
    if sem == "forall-forall":
        bad = te & ts & ~winning
        return bad == b.false, _pick(game, bad, x + y)
    if sem == "exists-forall":
        ok = b.forall(x, ~te | (ts & winning)) & game.sys_dom
        holds = b.exist(y, ok) == b.true
        return holds, None if holds else {}
    good = te & ts & winning
    return good != b.false, None if good != b.false else {}
