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

The engine's techniques are switches of an `Engine` (`ENGINES` names the
configurations; "default" has all of the fast ones, "baseline" is the engine
as it was before them, kept so that `bench/gr1.py` can compare the two):

- `partitioned`: the system's safety as clusters with early quantification
  (`cpre.py`); `fused`: the final forall x' of `cpre` as one `or_forall`.
- `skip_trivial`: nu X with one cpre when the environment goal is `true`.
- `lazy_iterates`: keep no iterates while Z is computed; once Z has
  converged, one more pass with Z fixed computes the Y/X-sets a strategy
  needs (only when asked, `keep_iterates`).  Kept sets keep their nodes alive,
  and the whole fixpoint (CUDD reordering above all) slows down with them.
- `gauss_seidel`: Z := Z & Y_j after each system goal j (not the conjunction
  of all goals' Y at the end of the round), so goal j+1 already works in the
  smaller Z.  Sound: the winning region W stays below every iterate (the
  operators are monotone and Y_j(W) = W), and a round that changes nothing
  leaves Z a post-fixpoint of the textbook operator, so Z = W.
- `x_from_z`: start nu X from the current Z, not from TRUE, and keep X (so Y)
  inside Z: X := Z & cpre(...).  The same argument: at Z = W the textbook
  X- and Y-sets lie inside W already (Y_j(W) = W), so nothing is lost, and
  the X-iteration starts much nearer its fixpoint.
- `recycle` (baseline): start each nu X from its value in the previous Z round
  (sound because Z and the Y-iterates only shrink); it keeps the previous
  round's X-sets alive.
- `swap_prime`: Z', Y', X' by variable swap, not by composition (`Game.prime`,
  which checks that the set reads no next bit).
- `early_y` (with `x_from_z`; Firman, Maoz, Ringert, "Performance heuristics for GR(1)
  synthesis and related algorithms", Acta Informatica 57, 2020: early fixpoint
  detection): with `x_from_z` every X, so every Y, lies inside Z, so an
  iterate Y = Z is the fixpoint of mu Y; the confirming step is skipped.
  The iterates kept are the same.  When no iterates are kept, a Y step also
  stops at the first environment goal whose X brings Y up to Z: the rest
  cannot add to it (genbuf_40: 1038 to 961 cpre calls).
- `skip_stable` (with `gauss_seidel`): a goal j whose Y_j, computed at the
  current Z, was Z itself is not computed again until Z changes: Y_j(Z) = Z
  would come out again.  Z has converged once every goal is stable (each is
  then a fixpoint at the same Z: a post-fixpoint of the textbook operator), so
  the last round computes only the goals up to the last one that changed Z,
  not all of them.
- `shared_image` (from three environment goals on): cpre(T) = forall x'. (rho_e
  -> E(T)) with E(T) = exists y'. rho_s & T, and E distributes over disjunction.
  The target of every X step of every environment goal is (J^s_j & Z') | Y' |
  (!J^e_i & X'): E of the first part is computed once per call, E(Y') once per Y
  step, and each X step computes only E(!J^e_i & X') and joins them.  The same
  cpre calls and the same sets; on the SYNTECH specs with many assumption goals
  (SimpleVehicle, 19) the fixpoint takes about a third less (`python3
  bench/gr1.py --files SPEC --ablation`).

- `env_in_image`: the image computed with rho_e among the clusters, rho_e &
  exists y'. (rho_s & T), which the environment's half reads only where rho_e
  holds; chosen by comparing both images' sizes on the first calls
  (`ControllablePre.image`), and again later (64 calls on, then twice as far
  each time the choice stands).  On SYNTECH's elevators and shuttles, whose
  environment moves are few, the fixpoint is about 4x faster (Elevator_cmp_156,
  AirportShuttleWithTechnicalJob_275; `bench/gr1.py --files SPEC --ablation`);
  elsewhere the probe keeps the image without rho_e.

- `join_sparse` (with `partitioned`): a cluster that quantifies fewer than half
  the next-output bits it reads is joined to the next (`cpre.early_schedule`).
  SYNTECH's robotic arm (`roboticarm_Robot_230`, `_235`), whose first cluster
  quantified 1 of the 6 it read, had not ended its second image call after five
  minutes without it, and checks in about four with it (`specc check
  --no-deadlock-check SPEC`).

- `unread` (`cpre.py`): the next outputs that the target of an image does not
  read (nor a cluster before the one that quantifies them) are quantified from that
  cluster alone, exists u. (T & rho_s) = T & exists u. rho_s, kept while u stays the
  same, instead of again inside every and-exists.  GenBuf's outputs include bits
  no Z, Y or X reads: its fixpoint is faster (`python3 bench/gr1.py --instances
  genbuf_65 --no-baseline --ablation --switches unread`, loaded: 9.2 s against
  12.1 s of CPU).

- `tight_sifting`: while the fixpoint runs, CUDD's dynamic sifting stops moving a
  variable once the BDDs have grown by 5 % (`SIFT_GROWTH`; CUDD's default is 20 %),
  and the manager is given back as it was.  Each reordering costs less, and the
  orders it finds served the fixpoint better or about as well (the fixpoint's CPU
  time, 5 % against 20 %, at load 1 to 1.4: genbuf_65 7.9 s against 20.1 s,
  Elevator_cmp_Elevator_60 3.8 s against 32.0 s, roboticarm_Robot_122 24.6 s
  against 37.7 s, jcss12_10 25.8 s against 24.6 s; `python3 bench/gr1.py
  --no-baseline --instances genbuf_65,jcss12_10 --files S/all_unrealizable/
  Elevator_cmp_Elevator_60.spectra,S/all_realizable/roboticarm_Robot_122.spectra
  --ablation --switches tight_sifting`, S = tests/corpus/spectra/SYNTECH17).  The
  strategy's extraction (`strategy.extract`) sifts the same way under an engine
  with the switch.

- `spread_shapes` (with `skip_stable`): the first round takes the goals of each
  shape in turn with the others (goal shape: the number of bits it reads and of
  its assignments to them, so the order is the spec's whatever the BDD order;
  `_shapes`).  Once Z has settled, every goal must be computed at it once more,
  so each goal found stable before the last goal that changes Z is work thrown
  away; a family of like goals (GenBuf's forty senders) tends to agree, and
  listed first it hides the one goal of another shape that changes Z (GenBuf's
  last).  Taking shapes in turn meets that goal early: genbuf_40 703 to 407 cpre
  calls (`python3 bench/gr1.py --no-baseline --instances genbuf_40 --ablation
  --switches spread_shapes`); the listed order is kept where every goal has a
  shape of its own.

- `y_within_step` (no iterates kept): within a Y step, each environment goal's X
  joins Y at once, so the next goal's X is computed with it in its start:
  chaotic iteration of the least fixpoint (every set stays below it, since the
  X-sets are monotone in the start, and the step that ends it adds nothing, as
  the textbook's last step does).  An environment goal whose X added nothing at
  the Y it was computed at is not computed again while Y stays the same.  Fewer
  Y steps: cpre calls jcss12_5 375 to 298, genbuf_40 553 to 407, synt15_40 1659
  to 1358 (`python3 bench/gr1.py --no-baseline --instances
  jcss12_5,genbuf_40,synt15_40 --ablation --switches y_within_step`).  The
  iterates a strategy uses are computed the textbook's way (each X-set of a step
  reads only the Y of the step before: the strategy's ranks).

`early_stop` ends as soon as the initial condition fails for the current Z
(a superset of the winning region, so it fails for the winning region too).
"""
from __future__ import annotations

import contextlib
import dataclasses
import itertools
import time
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Iterator

from specc.compiler import Game
from specc.lang.errors import SpeccUsageError

from .cpre import ControllablePre
from .initial import DEFAULT_INIT, InitSemantics, check_initial

__all__ = ["Iterates", "Solution", "Engine", "ENGINES", "resolve_engine", "solve", "cpre"]


@dataclass
class Iterates:
    """The fixpoint sets of the converged round: y[j][r] and x[j][r][i] (current-state BDDs)."""

    z: object
    y: list[list] = field(default_factory=list)
    x: list[list[list]] = field(default_factory=list)


@dataclass(frozen=True)
class Engine:
    """The fixpoint's switches (module docstring); `ENGINES` names the configurations."""

    name: str = "default"
    partitioned: bool = True
    fused: bool = True
    skip_trivial: bool = True
    lazy_iterates: bool = True
    gauss_seidel: bool = True
    x_from_z: bool = True
    recycle: bool = False
    swap_prime: bool = True
    early_y: bool = True  # only with x_from_z (it rests on Y inside Z)
    skip_stable: bool = True  # only with gauss_seidel (Z changes per goal)
    shared_image: bool = True  # exists y'. rho_s & (J_j & Z' | Y') once per Y step
    env_in_image: bool = True  # rho_e in the image's clusters, where that is smaller
    join_sparse: bool = True  # a cluster that quantifies little is joined to the next
    spread_shapes: bool = True  # goals of one shape taken in turn with the others
    unread: bool = True  # next outputs the target does not read: out of the cluster first
    tight_sifting: bool = True  # CUDD's sifting bounded to 5 % growth (not 20 %) meanwhile
    y_within_step: bool = True  # an X joins Y at once, for the next X (no iterates kept)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name != "name" and not isinstance(getattr(self, f.name), bool):
                raise TypeError(f"Engine.{f.name} must be a bool, not "
                                f"{getattr(self, f.name)!r}")


ENGINES = {
    "default": Engine(),
    # the engine before the gr1x techniques (issue 13): iterates kept in every round,
    # X recycled from the previous round, Jacobi rounds, X from TRUE, forall unfused
    # and before the later ones: compose for primes, no early detection, no skipped goals
    "baseline": Engine("baseline", fused=False, lazy_iterates=False, gauss_seidel=False,
                       x_from_z=False, recycle=True, swap_prime=False, early_y=False,
                       skip_stable=False, shared_image=False, env_in_image=False,
                       join_sparse=False, spread_shapes=False, unread=False,
                       tight_sifting=False, y_within_step=False),
}


def resolve_engine(spec: Engine | str = "default", **switches: bool | None) -> Engine:
    """The engine `spec` (an `Engine`, or a name of `ENGINES`) with `switches`
    (those not None) replaced: the one place engine options are checked."""
    if isinstance(spec, str):
        try:
            spec = ENGINES[spec]
        except KeyError:
            raise SpeccUsageError(f"unknown engine {spec!r}; choose one of: "
                                  + ", ".join(ENGINES), code="E061") from None
    changes: dict[str, Any] = {k: v for k, v in switches.items() if v is not None}
    unknown = set(changes) - {f.name for f in dataclasses.fields(Engine)} - {"name"}
    if unknown:
        raise TypeError(f"unknown engine switch(es): {', '.join(sorted(unknown))}")
    return dataclasses.replace(spec, **changes) if changes else spec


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
    engine: Engine = field(default_factory=Engine)  # the configuration that solved it


def cpre(game: Game, target, *, rho_e=None, rho_s=None):
    """Controllable predecessor of a transition-level target: forall x'. (rho_e -> exists y'. (rho_s & T))."""
    b = game.bdd
    rho_e = game.rho_env if rho_e is None else rho_e
    rho_s = game.rho_sys if rho_s is None else rho_s
    ex = b.and_exists(rho_s, target, game.yp)
    return b.forall(game.xp, ex | ~rho_e)


def solve(game: Game, *, init: InitSemantics | str = DEFAULT_INIT,
          engine: Engine | str = "default", early_stop: bool = False,
          keep_iterates: bool = True, recycle: bool | None = None,
          partitioned: bool | None = None, skip_trivial: bool | None = None,
          z_start: Any = None, counters: bool = True) -> Solution:
    """Decide realizability; return the winning region and (`keep_iterates`) the
    iterates of the final Z.

    `init` is the initial-condition reading (`InitSemantics`, or its name or an
    alias: this is where the API parses it); `engine` the configuration
    (`ENGINES`), whose switches `recycle`, `partitioned`, `skip_trivial` override.
    `z_start` (a warm start, `synth.core`) is a set known to contain the winning
    region: nu Z starts there instead of at the domain.  Sound only with
    `x_from_z`, which keeps every iterate inside the current Z, so that Z only
    shrinks from any start above W and stops at a post-fixpoint (= W).
    `counters=False` leaves the manager's counters (reorderings, peak nodes) out of
    `Solution.stats`: CUDD reads them by scanning its cache, about 1 ms a read, which
    dominates a tiny game's solve (`synth.core` solves many candidates)."""
    t0 = time.perf_counter()
    sem = InitSemantics.parse(init)
    eng = resolve_engine(engine, recycle=recycle, partitioned=partitioned,
                         skip_trivial=skip_trivial)
    before = game.bdd.statistics() if counters else None
    with sifting(game, eng):
        return _solve(game, eng, sem, early_stop, keep_iterates, z_start, before, t0)


# tight_sifting: the growth factor of CUDD's sifting during the fixpoint (CUDD's is 1.2)
SIFT_GROWTH = 1.05


@contextlib.contextmanager
def sifting(game: Game, eng: Engine) -> Iterator[None]:
    """The manager's sifting as `eng` has it (`tight_sifting`: `SIFT_GROWTH`) for the
    block, and as it was after it (for what comes after: compilation, code generation)."""
    growth = game.bdd.sift_growth(SIFT_GROWTH if eng.tight_sifting else None)
    try:
        yield
    finally:
        game.bdd.sift_growth(growth)


def _solve(game: Game, eng: Engine, sem: InitSemantics, early_stop: bool,
           keep_iterates: bool, z_start: Any, before: dict | None, t0: float) -> Solution:
    run = _Run(game, eng)  # builds the clusters: in the counters too
    z = game.dom
    if z_start is not None:
        if not eng.x_from_z:
            raise ValueError("z_start needs an engine with x_from_z (see solve's docstring)")
        z = z_start & game.dom
    n_goals = len(run.js)
    skip = eng.skip_stable and eng.gauss_seidel
    rounds = 0
    iterates = None
    stopped = False
    # gauss_seidel: the goals whose Y, computed at the current Z, was Z (emptied when Z
    # changes); with skip_stable they are not computed again
    stable: set[int] = set()
    z_next, z_primed = None, None  # Z' and the Z it was primed from
    order = run.first_order()  # the goals' indices in the order a round computes them
    while True:
        rounds += 1
        z_start = z
        z_new = game.dom
        keep = keep_iterates and not eng.lazy_iterates
        kept: dict[int, tuple[list, list]] = {}  # goal: its Y-iterates and X-sets
        new_x: dict[tuple[int, int, int], object] = {}
        for n, j in enumerate(order):
            if skip and j in stable:
                run.skipped += 1
                continue
            if z_primed is None or (eng.gauss_seidel and z != z_primed):
                z_next, z_primed = run.prime(z), z  # Z already shrunk by the goals before j
            y, ys, xs = run.goal(j, run.js[j] & z_next, z, keep, new_x)
            if eng.gauss_seidel:
                y = y if eng.x_from_z else z & y  # Y inside Z already with x_from_z
                stable = stable | {j} if y == z else set()
                z = y
                if skip and len(stable) == n_goals:
                    run.skipped += n_goals - 1 - n  # the rest of the round, also stable
                    break  # every goal is a fixpoint at this Z
            else:
                z_new &= y
            if keep:
                kept[j] = (ys, xs)
        run.old_x = new_x
        if not eng.gauss_seidel:
            z = z_new
            z_primed = None
        if (len(stable) == n_goals) if skip else (z == z_start):
            if keep and len(kept) == n_goals:  # the round computed every goal at this Z
                iterates = Iterates(z, [kept[j][0] for j in range(n_goals)],
                                    [kept[j][1] for j in range(n_goals)])
            break
        if early_stop and not check_initial(game, z, sem)[0]:
            stopped = True
            break
    ok, witness = check_initial(game, z, sem)
    if keep_iterates and iterates is None and ok and not stopped:
        iterates = run.iterates(z)  # a strategy's sets, for the final Z only
    return Solution(ok, z, sem, iterates, not stopped, None if ok else witness, rounds,
                    time.perf_counter() - t0, run.stats(before), eng)


_SHARED_FROM = 3  # environment goals from which `shared_image` is used


class _Run:
    """One solve's state: the cpre, the goals, the recycled X-sets, the cpre count."""

    def __init__(self, game: Game, eng: Engine):
        self.game, self.eng = game, eng
        self.pre = ControllablePre(game, partitioned=eng.partitioned, fused=eng.fused,
                                   env_in_image=eng.env_in_image, join_sparse=eng.join_sparse,
                                   unread=eng.unread)
        self.js = [u for _n, u in game.sys_justice]
        self.not_je = [~u for _n, u in game.env_justice]
        self.old_x: dict[tuple[int, int, int], object] = {}
        self.prime = partial(game.prime, swap=eng.swap_prime)
        self.cpre_calls = 0
        self.skipped = 0  # goals not computed (skip_stable)
        # with shared_image: the system's half of cpre (`ControllablePre.image`) of
        # (J^s_j & Z') | Y', computed once per Y step instead of once per X step of
        # every environment goal, and the goal's part once per call.  It pays from
        # three environment goals on; with two (the AMBA and GenBuf instances) joining
        # the images cost more than it saved (bench/gr1.py --ablation)
        self.shared = eng.shared_image and len(self.not_je) >= _SHARED_FROM

    def first_order(self) -> list[int]:
        """The order of the first round: the goals as listed, or (`spread_shapes`)
        taken in turn from their shapes (`_shapes`), so that a family of like goals
        does not all come before the goal that differs."""
        order = list(range(len(self.js)))
        if self.eng.spread_shapes:
            groups = _shapes(self.game.bdd, self.js)
            order = [j for turn in itertools.zip_longest(*groups) for j in turn
                     if j is not None]
        return order

    def stats(self, before: dict | None) -> dict:
        """`Solution.stats`: the counts of this solve, and the manager's counters
        (`BDDBackend.statistics`) since `before` (the peak is the manager's own; None:
        the live nodes only, `solve(counters=False)`)."""
        after = self.game.bdd.statistics() if before is not None else \
            {"live_nodes": self.game.bdd.node_count()}
        out: dict = {"cpre_calls": self.cpre_calls, "clusters": self.pre.clusters,
                     "env_in_image": self.pre.env_in_image,
                     "goals_skipped": self.skipped, "engine": self.eng.name,
                     "live_nodes": after["live_nodes"]}
        if before is not None and "reorderings" in after:
            out["reorderings"] = after["reorderings"] - before["reorderings"]
            out["reordering_s"] = round(after["reordering_s"] - before["reordering_s"], 3)
            out["peak_live_nodes"] = after["peak_live_nodes"]
        return out

    def goal(self, j: int, reach_goal, z, keep: bool, new_x: dict):
        r"""mu Y. \/_i nu X. cpre( (J^s_j & Z') | Y' | (!J^e_i & X') ) for a fixed Z;
        with `keep`, the Y-iterates and X-sets too (`Iterates`)."""
        game, eng, pre = self.game, self.eng, self.pre
        b = game.bdd
        prime = self.prime
        # X is kept inside Z (x_from_z) or inside the domain
        within = z if eng.x_from_z else game.dom
        y = b.false
        ys: list = []
        xs: list = []
        r = 0
        shared = self.shared
        early_z = eng.early_y and eng.x_from_z and not keep
        # (not with recycle: its X-sets are upper bounds by position (j, r, i) in the
        # textbook's order of steps, which this changes)
        within_step = eng.y_within_step and not keep and not eng.recycle
        # y_within_step: per environment goal, the Y its X was last computed at, if that
        # X added nothing to it (computed again at the same Y, it would add nothing)
        fresh: list = [None] * len(self.not_je)
        img_goal = pre.image(reach_goal) if shared else None
        while True:
            if shared:
                start = img_goal | pre.image(prime(y)) if y != b.false else img_goal
            else:
                start = reach_goal | prime(y)  # (J^s_j & Z') | Y'
            y_new = y
            xs_r = []
            for i, nj in enumerate(self.not_je):
                if within_step and fresh[i] is not None and fresh[i] == y_new:
                    continue
                key = (j, r, i)
                x = z if eng.x_from_z else b.true
                if eng.recycle and self.old_x:
                    # nu X from its value in the previous round (same j, r, i, or the
                    # last r reached then): a post-fixpoint above the new one
                    prev = self.old_x.get(key)
                    if prev is None:
                        prev = self.old_x.get(_last_key(self.old_x, j, i))
                    if prev is not None:
                        x = prev & z if eng.x_from_z else prev
                x = self._nu_x(start, nj, x, within)
                if eng.recycle:
                    new_x[key] = x
                if keep:
                    xs_r.append(x)
                grew = y_new | x
                if within_step:
                    # the X joins Y at once: the next environment goal's X is computed
                    # with it in its start (below the least fixpoint all the same), and
                    # the Y step ends when a pass adds nothing, as the textbook's does
                    fresh[i] = y_new if grew == y_new else None
                    if grew != y_new and i + 1 < len(self.not_je):
                        start = start | (pre.image(prime(x)) if shared else prime(x))
                y_new = grew
                if early_z and y_new == z:
                    break  # Y = Z already: the other environment goals cannot add to it
            if y_new == y:
                break
            y = y_new
            if keep:
                ys.append(y)
                xs.append(xs_r)
            r += 1
            if eng.early_y and eng.x_from_z and y == z:
                break  # Y lies inside Z (x_from_z): Y = Z is the fixpoint
        return y, ys, xs

    def _nu_x(self, start, nj, x, within):
        """nu X. cpre(start | (!J^e_i & X')) from `x`, inside `within`; `start` is
        (J^s_j & Z') | Y', or with `shared_image` its image (`ControllablePre.image`)."""
        pre, b, shared = self.pre, self.game.bdd, self.shared
        if self.eng.skip_trivial and nj == b.false:
            # no env goal (J^e_i = true): X does not occur, nu X is one cpre
            self.cpre_calls += 1
            return (pre.finish(start) if shared else pre(start)) & within
        while True:
            if shared:
                x_new = pre.finish(start | pre.image(nj & self.prime(x))) & within
            else:
                x_new = pre(start | (nj & self.prime(x))) & within
            self.cpre_calls += 1
            if x_new == x:
                return x
            x = x_new

    def iterates(self, z) -> Iterates:
        """The Y-iterates and X-sets of every goal for the final Z (computed once)."""
        it = Iterates(z)
        z_next = self.prime(z)
        self.old_x = {}  # recycled sets come from other Z: none here
        for j, goal in enumerate(self.js):
            _y, ys, xs = self.goal(j, goal & z_next, z, True, {})
            it.y.append(ys)
            it.x.append(xs)
        return it


def _shapes(b, goals) -> list[list[int]]:
    """The goals' indices grouped by shape (the number of bits a goal reads and of its
    assignments to them: both the spec's, whatever the BDD order), groups in the order
    of their first goal, each in the listed order."""
    groups: dict[tuple[int, int], list[int]] = {}
    for j, u in enumerate(goals):
        bits = b.support(u)
        groups.setdefault((len(bits), b.count(u, bits)), []).append(j)
    return list(groups.values())


def _last_key(old_x: dict, j: int, i: int):
    rs = [r for (jj, r, ii) in old_x if jj == j and ii == i]
    return (j, max(rs), i) if rs else None
