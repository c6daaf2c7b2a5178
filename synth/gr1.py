r"""GR(1) realizability by the three-nested fixpoint of Piterman, Pnueli and Sa'ar.

N. Piterman, A. Pnueli, Y. Sa'ar, "Synthesis of Reactive(1) Designs", VMCAI 2006;
R. Bloem et al., "Synthesis of Reactive(1) Designs", JCSS 78(3), 2012.

    Z = nu Z. /\_j mu Y. \/_i nu X. cpre( (J^s_j & Z') | Y' | (!J^e_i & X') )

    cpre(T) = forall x'. ( rho_e -> exists y'. ( rho_s & T ) )

The goal sets are transition-level (J may read next values, as in Slugs), so
they sit inside `cpre`; a state from which the environment has no legal move
satisfies every `cpre` (a safety violation by the environment releases the
system).  The iterates of the last (converged) round of Z are kept: for each
system goal j the increasing Y-sets Y_j[r] and the X-sets X_j[r][i], which is
what a memoryful strategy needs (rank r toward goal j, and the X-set that holds
while env goal i is not met).

Options: `partitioned` keeps the system's safety as clusters with early
quantification (`cpre.py`), `skip_trivial` computes nu X with one cpre when
the environment goal is `true` (X then does not occur), `recycle` starts each nu X from its value in the previous Z round
(sound because Z and the Y-iterates only shrink), `early_stop` ends as soon
as the initial condition fails for the current Z (a superset of the winning
region, so it fails for the winning region too).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from specc.compiler import Game

from .cpre import ControllablePre
from .initial import DEFAULT_INIT, InitSemantics, check_initial

__all__ = ["Iterates", "Solution", "solve", "cpre"]


@dataclass
class Iterates:
    """The fixpoint sets of the converged round: y[j][r] and x[j][r][i] (current-state BDDs)."""

    z: object
    y: list[list] = field(default_factory=list)
    x: list[list[list]] = field(default_factory=list)


@dataclass
class Solution:
    realizable: bool
    winning: object  # BDD over current bits, within the domain
    init_semantics: InitSemantics
    iterates: Iterates | None
    complete: bool  # False when stopped early (winning is then a superset)
    witness: dict | None  # failing initial values, when unrealizable
    z_rounds: int
    time_s: float
    stats: dict = field(default_factory=dict)


def cpre(game: Game, target, *, rho_e=None, rho_s=None):
    """Controllable predecessor of a transition-level target: forall x'. (rho_e -> exists y'. (rho_s & T))."""
    b = game.bdd
    rho_e = game.rho_env if rho_e is None else rho_e
    rho_s = game.rho_sys if rho_s is None else rho_s
    ex = b.and_exists(rho_s, target, game.yp)
    return b.forall(game.xp, ex | ~rho_e)


def solve(game: Game, *, init: InitSemantics | str = DEFAULT_INIT, recycle: bool = True,
          early_stop: bool = False, keep_iterates: bool = True, partitioned: bool = True,
          skip_trivial: bool = True) -> Solution:
    """Decide realizability; return the winning region and the kept iterates.

    `init` is the initial-condition reading (`InitSemantics`, or its name or an
    alias: this is where the API parses it)."""
    t0 = time.perf_counter()
    sem = InitSemantics.parse(init)
    b = game.bdd
    dom = game.dom
    prime = game.prime
    je = [u for _n, u in game.env_justice]
    js = [u for _n, u in game.sys_justice]
    not_je = [~u for u in je]

    pre = ControllablePre(game, partitioned=partitioned)

    z = dom
    old_x: dict[tuple[int, int, int], object] = {}
    rounds = 0
    cpre_calls = 0
    iterates = None
    stopped = False
    while True:
        rounds += 1
        z_next = prime(z)
        z_new = dom
        it = Iterates(z)
        new_x: dict[tuple[int, int, int], object] = {}
        for j, goal in enumerate(js):
            reach_goal = goal & z_next  # J^s_j & Z'
            y = b.false
            ys, xs = [], []
            r = 0
            while True:
                start = reach_goal | prime(y)  # (J^s_j & Z') | Y'
                y_new = y
                xs_r = []
                for i, nj in enumerate(not_je):
                    key = (j, r, i)
                    x = b.true
                    if recycle and old_x:
                        # nu X from its value in the previous round (same j, r, i, or the
                        # last r reached then): a post-fixpoint above the new one
                        prev = old_x.get(key)
                        if prev is None:
                            prev = old_x.get(_last_key(old_x, j, i))
                        if prev is not None:
                            x = prev
                    if skip_trivial and nj == b.false:
                        # no env goal (J^e_i = true): X does not occur, nu X is one cpre
                        x = pre(start) & dom
                        cpre_calls += 1
                    while not (skip_trivial and nj == b.false):
                        # X = cpre( (J^s_j & Z') | Y' | (!J^e_i & X') )
                        x_new = pre(start | (nj & prime(x))) & dom
                        cpre_calls += 1
                        if x_new == x:
                            break
                        x = x_new
                    new_x[key] = x
                    xs_r.append(x)
                    y_new = y_new | x
                if y_new == y:
                    break
                y = y_new
                ys.append(y)
                xs.append(xs_r)
                r += 1
            z_new &= y
            if keep_iterates:
                it.y.append(ys)
                it.x.append(xs)
        old_x = new_x
        if z_new == z:
            iterates = it if keep_iterates else None
            break
        z = z_new
        if early_stop and not check_initial(game, z, sem)[0]:
            stopped = True
            break
    ok, witness = check_initial(game, z, sem)
    return Solution(ok, z, sem, iterates, not stopped, None if ok else witness, rounds,
                    time.perf_counter() - t0, {"cpre_calls": cpre_calls, "clusters": pre.clusters})


def _last_key(old_x: dict, j: int, i: int):
    rs = [r for (jj, r, ii) in old_x if jj == j and ii == i]
    return (j, max(rs), i) if rs else None
