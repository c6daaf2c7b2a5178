r"""Independent verification of strategies: a model check of the closed loop.

Before a controller is emitted, the closed loop of the game and the strategy is
checked against the spec by code that shares nothing with the fixpoint
(`gr1.py`, `cpre.py`) or with strategy extraction (`strategy.py`): it reads only
the compiled spec's BDDs (`Game`: theta_e, theta_s, rho_e, rho_s, the justice
goals) and the strategy's relation and initial states, or an explicit Mealy
machine.  A failure is a bug in specc, never the user's: `check` raises
`VerificationError` (see "Errors" below).

The closed loop.  A state is (x, y, m): inputs, outputs and the strategy's
memory m (the goal counter of a symbolic strategy, the node of an explicit
machine).  A step (x, y, m) -> (x', y', m') is one the strategy allows, T =
strategy & rho_e: steps on which the environment breaks its safety assumption
are not steps of the closed loop (the system has won).  Reach is the least set
that contains the initial states I & theta_e and is closed under T.

    wellformed  the relation and initial set read only state, memory and next bits
                (explicit: every node assigns every variable a value of its type)
    initial     (a) I & theta_e & !theta_s is empty, and I covers the initial
                condition of the chosen reading (`docs/semantics.md`):
                  forall-exists  forall x. theta_e -> exists y, m. I & theta_s
                  forall-forall  forall x, y. theta_e & theta_s -> exists m. I
                  exists-forall  exists y. forall x. theta_e -> exists m. I & theta_s
                  exists-exists  exists x, y, m. I & theta_e & theta_s
    moves       (a, b) every reachable state answers every legal input:
                  Reach & rho_e & !(exists y', m'. T)  is empty
    safety      (b) every reachable step keeps the guarantees:
                  Reach & T & !rho_s  is empty
    fairness    (c) no reachable cycle on which every env goal recurs misses a sys
                goal: for each sys goal j, the graph T_j = Reach & T & !J^s_j has no
                cycle that takes, for every env goal i, a step satisfying J^e_i
                (generalised Büchi emptiness with the env goals as acceptance sets
                on steps).  Symbolically by the Emerson-Lei fixpoint

                  Z = nu Z. /\_i mu Y. Z & ( (exists s'. T_j & J^e_i & Z') | (exists s'. T_j & Y') )

                (Z is the set of states from which such a cycle is reachable
                inside T_j; it is empty iff there is none).  Explicitly: no
                nontrivial strongly connected component of T_j contains a step of
                every J^e_i.

Justice goals are read on steps (they may read next values), as in the game.
Every failure comes with a counterexample in spec names: a play prefix from an
initial state to the bad state or step, the unanswered input, or a lasso (a
prefix and a cycle) for fairness.

Errors.  `VerificationError` is deliberately *not* a `SpeccError`: those are
errors a user can cause and fix in the spec (exit status 2); a strategy that
fails its check is a bug in specc (exit status 3, "internal error").  It is a
`RuntimeError` so that a generic handler of internal errors reports it too.

E. A. Emerson, C.-L. Lei, "Efficient model checking in fragments of the
propositional mu-calculus", LICS 1986 (the fair-state fixpoint, here with
acceptance on steps instead of states).
"""
from __future__ import annotations

import time

from specc.compiler import Game, Variable

from .initial import DEFAULT_INIT, InitSemantics
from .machine import Machine
from .verify_explicit import expand_minimized, verify_machine
from .verify_results import (CHECKS, MEMORY, NODE, CheckResult, Counterexample, Verification,
                             VerificationError, _cube, _holds, _initial_coverage, _mem_value, _names,
                             _pick)

__all__ = [
    "CHECKS", "NODE", "MEMORY", "Counterexample", "CheckResult", "Verification", "VerificationError",
    "verify_relation", "verify_strategy", "verify_machine", "expand_minimized", "check",
]


# ---- the symbolic closed loop -------------------------------------------------------

class _Loop:
    """The closed loop T = relation & rho_e over states (x, y, m)."""

    def __init__(self, game: Game, relation, memory: Variable | None):
        self.game = game
        b = self.b = game.bdd
        self.memory = memory
        mcur = list(memory.bits) if memory is not None else []
        mnxt = list(memory.next_bits) if memory is not None else []
        self.cur = game.x + game.y + mcur
        self.nxt = game.xp + game.yp + mnxt
        self.out_next = game.yp + mnxt  # what the strategy chooses
        self.to_next = dict(zip(self.cur, self.nxt))
        self.to_cur = dict(zip(self.nxt, self.cur))
        self.rho_e = game.rho_env
        self.t = relation & self.rho_e
        self.rings: list = []
        self.reach = b.false

    # Both rename by variable swap (`rename_disjoint`): a set of states reads no next
    # bit and an image no current one, so swapping is renaming, and far cheaper than
    # composition (synt15_14's fairness check, 6,900 calls: 6.2 s of renaming to 3.7).
    def post(self, s, t=None):
        """States reached in one step from s: exists s. s & T, renamed to current."""
        t = self.t if t is None else t
        return self.b.rename_disjoint(self.b.and_exists(s, t, self.cur), self.to_cur)

    def pre(self, s, t=None):
        """States with a step into s: exists s'. T & s'."""
        t = self.t if t is None else t
        return self.b.and_exists(t, self.b.rename_disjoint(s, self.to_next), self.nxt)

    def explore(self, start) -> None:
        """Reach = mu R. start | post(R), keeping the breadth-first rings."""
        b = self.b
        ring, seen = start, start
        self.rings = [start]
        while True:
            ring = self.post(ring) & ~seen  # the states first reached in this step
            if ring == b.false:
                break
            self.rings.append(ring)
            seen |= ring
        self.reach = seen

    def reach_within(self, start, within, t=None):
        """Forward reachable from `start` (one step or more) inside `within`."""
        seen = self.b.false
        ring = start
        while True:
            ring = self.post(ring, t) & within & ~seen
            if ring == self.b.false:
                return seen
            seen |= ring

    def back_within(self, target, within, t=None):
        """States of `within` that reach `target` (zero steps or more)."""
        seen = target & within
        ring = seen
        while True:
            ring = self.pre(ring, t) & within & ~seen
            if ring == self.b.false:
                return seen
            seen |= ring

    # -- concrete paths
    def state(self, assignment: dict) -> dict:
        values = self.game.decode(assignment)
        for v in self.game.variables:
            values.setdefault(v.name, None)
        if self.memory is not None:
            value = self.memory.decode(assignment) if self.memory.nbits else 0
            # a code outside the memory's range is shown as the raw code
            values[self.memory.name] = _mem_value(self.memory, assignment) \
                if value is None else value
        return values

    def pick_state(self, u) -> dict:
        a = _pick(self.b, u, self.cur)
        return {k: a[k] for k in self.cur}

    def path_to(self, target) -> list[dict]:
        """A shortest play (bit assignments) from an initial state into `target`."""
        b = self.b
        for k, ring in enumerate(self.rings):
            if ring & target != b.false:
                break
        else:  # pragma: no cover - callers pass reachable targets
            raise ValueError("target not reachable")
        here = self.pick_state(ring & target)
        path = [here]
        for prev in reversed(self.rings[:k]):
            here = self.pick_state(prev & self.pre(_cube(b, here)))
            path.append(here)
        path.reverse()
        return path

    def path_within(self, src: dict, target, within, t) -> list[dict]:
        """A shortest path src -> ... -> a state of `target` with every step in t, inside `within`."""
        b = self.b
        rings = [_cube(b, src)]
        seen = rings[0]
        while rings[-1] & target == b.false:
            ring = self.post(rings[-1], t) & within & ~seen
            if ring == b.false:  # pragma: no cover - callers know target is reachable
                raise ValueError("target not reachable")
            rings.append(ring)
            seen |= ring
        here = self.pick_state(rings[-1] & target)
        path = [here]
        for prev in reversed(rings[:-1]):
            here = self.pick_state(prev & self.pre(_cube(b, here), t))
            path.append(here)
        path.reverse()
        return path

    def successor(self, src: dict, t, within) -> dict:
        nxt = _pick(self.b, self.b.bdd.let(src, t) & self.b.rename(within, self.to_next), self.nxt)
        return {self.to_cur[k]: v for k, v in nxt.items() if k in self.to_cur}


def verify_relation(game: Game, relation, initial, *, memory: Variable | None = None,
                    init: InitSemantics | str = DEFAULT_INIT) -> Verification:
    """Check a symbolic strategy given as BDDs.

    `relation` is over x, y, memory, x', y', memory' (memory: the bits of
    `memory`, unprimed and primed; `None` for a memoryless strategy) and
    `initial` over x, y, memory.  The strategy may be nondeterministic: every
    move it allows must be correct."""
    t0 = time.perf_counter()
    sem = InitSemantics.parse(init)
    b = game.bdd
    loop = _Loop(game, relation, memory)
    checks: dict[str, CheckResult] = {}
    te, ts = game.env_init, game.sys_init
    mcur = list(memory.bits) if memory is not None else []

    # wellformed: the BDDs read nothing but the closed loop's bits
    stray = (b.support(relation) - set(loop.cur) - set(loop.nxt)) | \
            (b.support(initial) - set(loop.cur))
    checks["wellformed"] = CheckResult(
        "wellformed", not stray,
        note=f"the strategy reads bits outside the state and memory: {sorted(stray)}"
        if stray else "")
    if stray:  # nothing below would mean anything
        for name in CHECKS[1:]:
            checks[name] = CheckResult(name, False, note="not checked: the strategy is malformed")
        return Verification("symbolic strategy", sem, checks,
                            {"time_s": time.perf_counter() - t0})

    # (a) initial states
    start = initial & te
    checks["initial"] = _initial_symbolic(game, loop, initial, mcur, sem)

    loop.explore(start)
    reach = loop.reach

    # (a, b) every reachable state has a move for every legal input
    answered = b.exist(loop.out_next, loop.t)  # over x, y, m, x'
    stuck = reach & loop.rho_e & ~answered
    if stuck == b.false:
        checks["moves"] = CheckResult("moves", True)
    else:
        a = _pick(b, stuck, loop.cur + game.xp)
        src = {k: a[k] for k in loop.cur}
        path = loop.path_to(_cube(b, src))
        inputs = game.decode({k: a[k] for k in game.xp}, primed=True)
        checks["moves"] = CheckResult("moves", False, Counterexample(
            "a reachable state has no move for a next input the assumptions allow",
            [loop.state(p) for p in path], inputs=inputs))

    # (b) every reachable step keeps the guarantees
    rho_s = game.rho_sys
    unsafe = reach & loop.t & ~rho_s
    if unsafe == b.false:
        checks["safety"] = CheckResult("safety", True)
    else:
        a = _pick(b, unsafe, loop.cur + loop.nxt)
        src = {k: a[k] for k in loop.cur}
        dst = {loop.to_cur[k]: a[k] for k in loop.nxt}
        path = loop.path_to(_cube(b, src)) + [dst]
        names = _names(game, "sys", "safety", len(game.sys_safety), "the outputs' ranges")
        step = {**src, **{loop.to_next[k]: v for k, v in dst.items()}}
        broken = [n for n, u in zip(names, game.sys_safety) if not _holds(b, u, step)]
        checks["safety"] = CheckResult("safety", False, Counterexample(
            "a reachable step breaks the guarantee(s) " + ", ".join(f"`{n}`" for n in broken)
            + " although the assumptions hold", [loop.state(p) for p in path]))

    # (c) fair cycles
    checks["fairness"] = _fairness_symbolic(game, loop)
    stats = {"time_s": time.perf_counter() - t0, "depth": len(loop.rings),
             "reachable": b.count(reach, loop.cur)}
    return Verification("symbolic strategy", sem, {n: checks[n] for n in CHECKS}, stats)


def _initial_symbolic(game: Game, loop: _Loop, initial, mcur: list[str],
                      sem: InitSemantics) -> CheckResult:
    b = game.bdd
    te, ts = game.env_init, game.sys_init
    bad = initial & te & ~ts
    if bad != b.false:
        a = loop.pick_state(bad)
        return CheckResult("initial", False, Counterexample(
            "an initial state of the controller breaks the initial guarantees",
            [loop.state(a)]))
    good = b.exist(mcur, initial & te & ts)  # over x, y
    failed = _initial_coverage(game, good, sem, owner="controller",
                               noun="initial state of the controller")
    if failed is not None:
        return failed
    return CheckResult("initial", True)


def _emerson_lei(loop: _Loop, tj, accept: list):
    """nu Z. /\\_i mu Y. Z & ((exists s'. tj & acc_i & Z') | (exists s'. tj & Y'))."""
    z = loop.reach
    while True:
        znew = z
        for acc in accept:
            hit = z & loop.pre(z, tj & acc)  # a step of acc_i that stays in Z
            # mu Y. hit | (Z & pre(Y)): the states of Z that reach `hit` inside Z,
            # computed by frontiers (pre distributes over union)
            znew &= loop.back_within(hit, z, tj)
        if znew == z:
            return z
        z = znew


def _fairness_symbolic(game: Game, loop: _Loop) -> CheckResult:
    b = game.bdd
    env_goals = [u for _n, u in game.env_justice]
    for name, js in game.sys_justice:
        tj = loop.t & loop.reach & ~js  # steps that miss sys goal j
        z = _emerson_lei(loop, tj, env_goals)
        if z == b.false:
            continue
        # a terminal strongly connected component of tj inside Z: every state of Z
        # has a successor in Z, so walking down the component DAG ends in one
        s = loop.pick_state(z)
        while True:
            fwd = loop.reach_within(_cube(b, s), z, tj)
            bwd = loop.back_within(_cube(b, s), z, tj)
            rest = fwd & ~bwd
            if rest == b.false:
                break
            s = loop.pick_state(rest)
        comp = fwd  # contains s, all of it reaches s back: one SCC, fair (see above)
        prefix = loop.path_to(_cube(b, s))
        cycle = [s]
        for acc in env_goals:
            # walk inside the component to a step of acc_i, then take it
            src_set = comp & loop.pre(comp, tj & acc)
            seg = loop.path_within(cycle[-1], src_set, comp, tj)
            cycle += seg[1:]
            cycle.append(loop.successor(cycle[-1], tj & acc, comp))
        back = loop.path_within(cycle[-1], _cube(b, s), comp, tj)
        cycle += back[1:]
        cycle.pop()  # the last state is s again: the loop returns there
        trace = prefix[:-1] + cycle
        return CheckResult("fairness", False, Counterexample(
            f"a reachable cycle meets every environment goal but never the guarantee "
            f"`{name}`", [loop.state(p) for p in trace], loop=len(prefix) - 1, goal=name))
    return CheckResult("fairness", True)


def verify_strategy(strategy, *, init: InitSemantics | str | None = None) -> Verification:
    """Check a `SymbolicStrategy` (its `game`, `relation`, `init` and `memory`).

    `init` defaults to the reading the strategy was solved for."""
    if init is None:
        init = strategy.solution.init_semantics
    return verify_relation(strategy.game, strategy.relation, strategy.init,
                           memory=strategy.memory, init=init)


# ---- the build's gate -------------------------------------------------------------

def check(subject, *, game: Game | None = None,
          init: InitSemantics | str | None = None) -> Verification:
    """Verify a `SymbolicStrategy` or an explicit machine; raise `VerificationError` on failure.

    For a `Machine` `game` is required; `init` defaults to the reading the machine
    records (its strategy's), for a strategy to its own reading, and a strategy
    brings its game."""
    if isinstance(subject, Machine):
        if game is None:
            raise TypeError("check(machine) needs the game: check(machine, game=...)")
        result = verify_machine(game, subject, init=init)
    else:
        result = verify_strategy(subject, init=init)
    return result.raise_for_failure()
