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

from specc.compiler import Game
from specc.lang.errors import SpeccUsageError

__all__ = ["SEMANTICS", "ALIASES", "canonical_semantics", "check_initial"]

SEMANTICS = ("forall-exists", "forall-forall", "exists-forall", "exists-exists")
ALIASES = {"robotics": "forall-forall", "slugs": "forall-exists"}


def canonical_semantics(name: str) -> str:
    n = ALIASES.get(name, name)
    if n not in SEMANTICS:
        raise SpeccUsageError(f"unknown initial-condition semantics {name!r}; choose one of: "
                              + ", ".join(SEMANTICS + tuple(ALIASES)))
    return n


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
