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

import itertools
import time
from collections import deque
from dataclasses import dataclass, field

import networkx as nx

from specc.compiler import Game, Variable

from .initial import canonical_semantics

__all__ = [
    "CHECKS", "NODE", "MEMORY", "Counterexample", "CheckResult", "Verification", "VerificationError",
    "verify_relation", "verify_strategy", "verify_machine", "expand_minimized", "check",
]

CHECKS = ("wellformed", "initial", "moves", "safety", "fairness")
NODE = "__node"  # key of the machine node in explicit counterexample states
MEMORY = "__goal"  # key of the goal label (`goal` node attribute) in them


# ---- results ----------------------------------------------------------------------

def _show(values: dict) -> str:
    def val(v):
        return str(v).lower() if isinstance(v, bool) else str(v)
    return "{" + ", ".join(f"{k}={val(v)}" for k, v in values.items()) + "}"


@dataclass
class Counterexample:
    """A concrete witness of a failed check, in spec variable names.

    `trace` is a play of the closed loop from an initial state: each entry maps
    every spec variable to its value (None for a code outside the variable's
    range) plus the memory (`__goal` for a symbolic strategy, `__node` for an
    explicit machine).  For `safety` the last step of the trace breaks a
    guarantee; for `moves` the last state has no answer to `inputs`; for
    `fairness` the trace is a lasso: after the last state the play returns to
    `trace[loop]` and repeats, and `goal` names the sys goal it never meets.
    """

    message: str
    trace: list[dict] = field(default_factory=list)
    loop: int | None = None
    inputs: dict | None = None
    goal: str | None = None

    def render(self) -> str:
        lines = [self.message]
        for k, s in enumerate(self.trace):
            mark = "  loop ->" if self.loop == k else "        "
            lines.append(f"{mark} {k:3}: {_show(s)}")
        if self.loop is not None:
            lines.append(f"          (then back to state {self.loop}, forever)")
        if self.inputs is not None:
            lines.append(f"          next inputs {_show(self.inputs)}: no move")
        return "\n".join(lines)


@dataclass
class CheckResult:
    name: str  # one of CHECKS
    passed: bool
    counterexample: Counterexample | None = None
    note: str = ""


@dataclass
class Verification:
    """The outcome of every check (`CHECKS`) on one strategy or machine."""

    subject: str  # "symbolic strategy" or "explicit machine"
    init_semantics: str
    checks: dict[str, CheckResult]
    stats: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks.values())

    @property
    def failures(self) -> list[CheckResult]:
        return [c for c in self.checks.values() if not c.passed]

    def __bool__(self) -> bool:
        return self.passed

    def summary(self) -> str:
        parts = [f"{c.name} {'ok' if c.passed else 'FAILED'}" for c in self.checks.values()]
        return f"{self.subject} ({self.init_semantics}): " + ", ".join(parts)

    def report(self) -> str:
        """A human-readable account: the summary, then each failure with its counterexample."""
        lines = [self.summary()]
        for c in self.failures:
            lines.append(f"[{c.name}] " + (c.counterexample.render() if c.counterexample
                                           else c.note))
        return "\n".join(lines)

    def raise_for_failure(self) -> "Verification":
        if not self.passed:
            raise VerificationError(self)
        return self


class VerificationError(RuntimeError):
    """A strategy failed its independent check: a bug in specc, not in the spec.

    Not a `SpeccError` (those are the user's to fix, exit status 2): the CLI
    reports it as an internal error (exit status 3).  `result` holds the full
    `Verification` with counterexamples."""

    kind = "internal error"

    def __init__(self, result: Verification):
        self.result = result
        names = ", ".join(c.name for c in result.failures)
        super().__init__(f"the synthesized {result.subject} failed verification ({names}); "
                         f"this is a bug in specc, please report it with the spec\n"
                         + result.report())

    def render(self) -> str:
        return f"{self.kind}: {self}"


# ---- helpers on the game's BDDs -----------------------------------------------------

def _names(game: Game, side: str, part: str, n: int, extra: str) -> list[str]:
    """Property names of the safety conjuncts (the last conjunct is the domain)."""
    names = [c.name for c in game.spec.part(side, part)]
    if len(names) == n - 1:
        return names + [extra]
    return [f"{side} {part} #{k}" for k in range(n)]


def _pick(b, u, bits) -> dict | None:
    if u == b.false:
        return None
    for a in b.pick_iter(u, bits):
        return dict(a)
    return None  # pragma: no cover


def _cube(b, assignment: dict):
    u = b.true
    for name, on in assignment.items():
        v = b.var(name)
        u &= v if on else ~v
    return u


def _holds(b, u, assignment: dict) -> bool:
    """The truth of `u` under a total assignment of its support."""
    if u == b.true or u == b.false:
        return u == b.true
    r = b.bdd.let(assignment, u)
    if r == b.true:
        return True
    if r == b.false:
        return False
    raise ValueError(f"the assignment leaves {sorted(b.support(r))} free")  # pragma: no cover


def _mem_value(memory: Variable | None, bits: dict, primed: bool = False):
    if memory is None or not memory.nbits:
        return 0
    names = memory.next_bits if primed else memory.bits
    return sum(1 << k for k, n in enumerate(names) if bits.get(n, False))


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

    def post(self, s, t=None):
        """States reached in one step from s: exists s. s & T, renamed to current."""
        t = self.t if t is None else t
        return self.b.rename(self.b.and_exists(s, t, self.cur), self.to_cur)

    def pre(self, s, t=None):
        """States with a step into s: exists s'. T & s'."""
        t = self.t if t is None else t
        return self.b.and_exists(t, self.b.rename(s, self.to_next), self.nxt)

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
                    init: str = "forall-exists") -> Verification:
    """Check a symbolic strategy given as BDDs.

    `relation` is over x, y, memory, x', y', memory' (memory: the bits of
    `memory`, unprimed and primed; `None` for a memoryless strategy) and
    `initial` over x, y, memory.  The strategy may be nondeterministic: every
    move it allows must be correct."""
    t0 = time.perf_counter()
    sem = canonical_semantics(init)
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


def _initial_symbolic(game: Game, loop: _Loop, initial, mcur: list[str], sem: str) -> CheckResult:
    b = game.bdd
    te, ts = game.env_init, game.sys_init
    bad = initial & te & ~ts
    if bad != b.false:
        a = loop.pick_state(bad)
        return CheckResult("initial", False, Counterexample(
            "an initial state of the controller breaks the initial guarantees",
            [loop.state(a)]))
    good = b.exist(mcur, initial & te & ts)  # over x, y
    if sem == "forall-exists":
        miss = te & ~b.exist(game.y, good)
        if miss != b.false:
            x = game.decode(_pick(b, miss, game.x))
            return CheckResult("initial", False, Counterexample(
                f"initial inputs {_show(x)} allowed by the assumptions have no initial "
                f"state of the controller ({sem})"))
    elif sem == "forall-forall":
        miss = te & ts & ~good
        if miss != b.false:
            s = game.decode(_pick(b, miss, game.x + game.y))
            return CheckResult("initial", False, Counterexample(
                f"the initial state {_show(s)} allowed by both initial conditions is not an "
                f"initial state of the controller ({sem})"))
    elif sem == "exists-forall":
        ys = b.forall(game.x, ~te | good) & game.sys_dom
        if ys == b.false:
            return CheckResult("initial", False, Counterexample(
                f"no initial outputs of the controller serve every initial input ({sem})"))
    elif good == b.false:
        return CheckResult("initial", False, Counterexample(
            f"the controller has no initial state allowed by both initial conditions ({sem})"))
    return CheckResult("initial", True)


def _emerson_lei(loop: _Loop, tj, accept: list):
    """nu Z. /\\_i mu Y. Z & ((exists s'. tj & acc_i & Z') | (exists s'. tj & Y'))."""
    b = loop.b
    z = loop.reach
    while True:
        znew = z
        for acc in accept:
            hit = z & loop.pre(z, tj & acc)  # a step of acc_i that stays in Z
            y = hit
            while True:
                ynew = hit | (z & loop.pre(y, tj))
                if ynew == y:
                    break
                y = ynew
            znew &= y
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


def verify_strategy(strategy, *, init: str | None = None) -> Verification:
    """Check a `SymbolicStrategy` (its `game`, `relation`, `init` and `memory`).

    `init` defaults to the reading the strategy was solved for."""
    if init is None:
        init = strategy.solution.init_semantics
    return verify_relation(strategy.game, strategy.relation, strategy.init,
                           memory=strategy.memory, init=init)


# ---- explicit machines ----------------------------------------------------------------

def verify_machine(game: Game, machine: nx.DiGraph, *,
                   init: str = "forall-exists") -> Verification:
    """Check an explicit Mealy machine (the `networkx.DiGraph` of `strategy.explicit`).

    Nodes carry `state` (spec variable -> value) and `initial`; an edge u -> v
    means: in u, on the next inputs of v, the controller outputs v's outputs.
    The checks are those of `verify_relation` with the node as memory, done on
    the graph: each step is evaluated on the spec's BDDs, fairness by strongly
    connected components.  A minimised machine (`synth.minimize`, graph
    attribute `minimized`) is first unfolded by `expand_minimized`."""
    t0 = time.perf_counter()
    sem = canonical_semantics(init)
    b = game.bdd
    checks: dict[str, CheckResult] = {}
    variables = list(game.variables)
    if machine.graph.get("minimized"):
        machine = expand_minimized(game, machine)

    def state(n) -> dict:
        out = {**machine.nodes[n].get("state", {}), NODE: machine.nodes[n].get("node", n)}
        if "goal" in machine.nodes[n]:
            out[MEMORY] = machine.nodes[n]["goal"]
        return out

    # wellformed: every node assigns every variable a value of its type
    codes = {v.name: {(type(d), d): v.encode(d) for d in v.domain()} for v in variables}
    cur: dict = {}
    malformed = None
    for n in machine.nodes:
        values = machine.nodes[n].get("state")
        if not isinstance(values, dict):
            malformed = (n, "no `state` attribute")
            break
        a = {}
        for v in variables:
            x = values.get(v.name, None)
            code = codes[v.name].get((type(x), x))
            if code is None:
                malformed = (n, f"`{v.name}` = {x!r} is not a value of {v.type_text()}")
                break
            a.update(code)
        if malformed:
            break
        cur[n] = a
    if malformed:
        n, why = malformed
        checks["wellformed"] = CheckResult("wellformed", False, Counterexample(
            f"node {n} of the machine is malformed: {why}"))
        for name in CHECKS[1:]:
            checks[name] = CheckResult(name, False, note="not checked: the machine is malformed")
        return Verification("explicit machine", sem, checks, {"time_s": time.perf_counter() - t0})
    checks["wellformed"] = CheckResult("wellformed", True)
    nxt = {n: {k + "'": v for k, v in a.items()} for n, a in cur.items()}

    te, ts = game.env_init, game.sys_init
    rho_e, rho_s = game.rho_env, game.rho_sys
    env_goals = [u for _n, u in game.env_justice]
    sys_goals = game.sys_justice
    initial = sorted((n for n in machine.nodes if machine.nodes[n].get("initial")),
                     key=repr)
    starts = [n for n in initial if _holds(b, te, cur[n])]

    # (a) initial states
    checks["initial"] = _initial_explicit(game, machine, cur, starts, sem, state)

    # the closed loop: the legal steps from the reachable nodes and their labels.
    # A label is the value of a BDD on a step; it depends only on the bits the BDD
    # reads, so values are memoised on those bits.
    xkey = {n: tuple(a[k] for k in game.xp) for n, a in nxt.items()}
    cur_set, nxt_set = set(game.x + game.y), set(game.xp + game.yp)
    funcs = [rho_e, rho_s] + env_goals + [g for _n, g in sys_goals]
    sups = [b.support(f) for f in funcs]
    cur_sup = [sorted(s & cur_set) for s in sups]
    nxt_sup = [sorted(s & nxt_set) for s in sups]
    memo: list[dict] = [{} for _ in funcs]
    n_env = len(env_goals)

    ckey = {n: [tuple([a[m] for m in sup]) for sup in cur_sup] for n, a in cur.items()}
    nkey = {n: [tuple([a[m] for m in sup]) for sup in nxt_sup] for n, a in nxt.items()}

    def value(k: int, u, v) -> bool:
        key = (ckey[u][k], nkey[v][k])
        r = memo[k].get(key)
        if r is None:
            a = {n: cur[u][n] for n in cur_sup[k]}
            a.update({n: nxt[v][n] for n in nxt_sup[k]})
            r = memo[k][key] = _holds(b, funcs[k], a)
        return r

    # rho_e reads many bits: per state, its cofactor and the number of legal inputs
    env_memo: dict = {}  # current bits read by rho_e -> (cofactor, count)
    env_next = {n: {m: a[m] for m in nxt_sup[0]} for n, a in nxt.items()}

    def env_at(u):
        e = env_memo.get(ckey[u][0])
        if e is None:
            f = b.bdd.let({n: cur[u][n] for n in cur_sup[0]}, rho_e) if cur_sup[0] else rho_e
            e = env_memo[ckey[u][0]] = (f, b.count(f, game.xp))
        return e

    def legal(e, v) -> bool:
        return _holds(b, e[0], env_next[v])

    parent: dict = {n: None for n in starts}
    queue = deque(starts)
    order = []
    legal_edges: dict = {}  # (u, v) -> (sys safe, env goals, sys goals)
    stuck = unsafe = None
    goal_idx = range(2, len(funcs))
    while queue:
        u = queue.popleft()
        order.append(u)
        inputs = set()
        e = env_at(u)
        for v in machine.successors(u):
            if not legal(e, v):
                continue  # the environment broke its assumption: not a closed-loop step
            inputs.add(xkey[v])
            goals = [value(k, u, v) for k in goal_idx]
            safe = value(1, u, v)
            legal_edges[u, v] = (safe, goals[:n_env], goals[n_env:])
            if not safe and unsafe is None:
                unsafe = (u, v)
            if v not in parent:
                parent[v] = u
                queue.append(v)
        if stuck is None and len(inputs) != e[1]:
            missing = e[0]
            for v in machine.successors(u):
                if xkey[v] in inputs:
                    missing &= ~_cube(b, {k: nxt[v][k] for k in game.xp})
            stuck = (u, game.decode(_pick(b, missing, game.xp), primed=True))

    def path(n) -> list[dict]:
        out = []
        while n is not None:
            out.append(state(n))
            n = parent[n]
        return out[::-1]

    if stuck is None:
        checks["moves"] = CheckResult("moves", True)
    else:
        u, x = stuck
        checks["moves"] = CheckResult("moves", False, Counterexample(
            "a reachable node has no move for a next input the assumptions allow",
            path(u), inputs=x))
    if unsafe is None:
        checks["safety"] = CheckResult("safety", True)
    else:
        u, v = unsafe
        names = _names(game, "sys", "safety", len(game.sys_safety), "the outputs' ranges")
        step = {**cur[u], **nxt[v]}
        broken = [n for n, g in zip(names, game.sys_safety) if not _holds(b, g, step)]
        checks["safety"] = CheckResult("safety", False, Counterexample(
            "a reachable step breaks the guarantee(s) " + ", ".join(f"`{n}`" for n in broken)
            + " although the assumptions hold", path(u) + [state(v)]))
    rank = {n: k for k, n in enumerate(machine.nodes)}
    checks["fairness"] = _fairness_explicit(legal_edges, sys_goals, len(env_goals), path, state,
                                            rank)
    stats = {"time_s": time.perf_counter() - t0, "reachable": len(order),
             "steps": len(legal_edges)}
    return Verification("explicit machine", sem, {n: checks[n] for n in CHECKS}, stats)


def _initial_explicit(game, machine, cur, starts, sem, state) -> CheckResult:
    b = game.bdd
    te, ts = game.env_init, game.sys_init
    good = b.false  # over x, y
    xy = set(game.x + game.y)
    for n in starts:
        if not _holds(b, ts, cur[n]):
            return CheckResult("initial", False, Counterexample(
                f"initial node {n} breaks the initial guarantees", [state(n)]))
        good |= _cube(b, {k: v for k, v in cur[n].items() if k in xy})
    if sem == "forall-exists":
        miss = te & ~b.exist(game.y, good)
        if miss != b.false:
            x = game.decode(_pick(b, miss, game.x))
            return CheckResult("initial", False, Counterexample(
                f"initial inputs {_show(x)} allowed by the assumptions have no initial "
                f"node ({sem})"))
    elif sem == "forall-forall":
        miss = te & ts & ~good
        if miss != b.false:
            s = game.decode(_pick(b, miss, game.x + game.y))
            return CheckResult("initial", False, Counterexample(
                f"the initial state {_show(s)} allowed by both initial conditions is not an "
                f"initial node ({sem})"))
    elif sem == "exists-forall":
        if b.forall(game.x, ~te | good) & game.sys_dom == b.false:
            return CheckResult("initial", False, Counterexample(
                f"no initial outputs of the machine serve every initial input ({sem})"))
    elif good == b.false:
        return CheckResult("initial", False, Counterexample(
            f"the machine has no initial node allowed by both initial conditions ({sem})"))
    return CheckResult("initial", True)


def _fairness_explicit(edges: dict, sys_goals, n_env: int, path, state,
                       rank: dict) -> CheckResult:
    """For each sys goal j: no SCC of the steps missing j has a step of every env goal."""
    for j, (name, _g) in enumerate(sys_goals):
        h = nx.DiGraph()
        h.add_edges_from(e for e, (_s, _je, js) in edges.items() if not js[j])
        comps = [c for c in nx.strongly_connected_components(h)
                 if len(c) > 1 or h.has_edge(next(iter(c)), next(iter(c)))]
        for comp in sorted(comps, key=lambda c: min(rank[n] for n in c)):
            sub = h.subgraph(comp)
            if sub.number_of_edges() == 0:
                continue  # a single state without a self-loop: no cycle
            witness = []
            for i in range(n_env):
                e = next((e for e in sorted(sub.edges, key=lambda e: (rank[e[0]], rank[e[1]]))
                          if edges[e][1][i]), None)
                if e is None:
                    break
                witness.append(e)
            else:
                s = witness[0][0]
                cycle = [s]
                for u, v in witness:
                    cycle += nx.shortest_path(sub, cycle[-1], u)[1:]
                    cycle.append(v)
                cycle += nx.shortest_path(sub, cycle[-1], s)[1:]
                cycle.pop()
                prefix = path(s)
                trace = prefix[:-1] + [state(n) for n in cycle]
                return CheckResult("fairness", False, Counterexample(
                    f"a reachable cycle meets every environment goal but never the guarantee "
                    f"`{name}`", trace, loop=len(prefix) - 1, goal=name))
    return CheckResult("fairness", True)


def expand_minimized(game: Game, machine: nx.DiGraph) -> nx.DiGraph:
    """The machine of `explicit`'s form that a minimised machine stands for.

    A minimised node holds the outputs only; its edges carry the lists of
    `inputs` on which they are taken, and `initial_inputs` the inputs on which
    a reset lands in it.  A state of the unfolded machine is (node, last inputs,
    hidden values): variables hidden by the minimisation (the compiler's
    monitors) are recomputed along the play from the constraints that define
    them (their initial values from theta_s, their next values from the
    guarantees that read them primed), which must determine them; a machine
    whose hidden variables are not determined raises ValueError.  `node` on each
    unfolded node names the minimised node it comes from."""
    b = game.bdd
    hidden = [game.var(h) for h in machine.graph.get("hidden", ())]
    h_next = {n for v in hidden for n in v.next_bits}
    # the guarantees that say what the hidden variables' next values are
    defs = b.true
    for c in game.sys_safety:
        if b.support(c) & h_next:
            defs &= c
    choices = [dict(zip([v.name for v in hidden], vals))
               for vals in itertools.product(*[v.domain() for v in hidden])]

    encoded: dict = {}  # (variable, value, primed) -> its bits: encode each value once

    def bits(values: dict, primed: bool = False) -> dict:
        out = {}
        for v in game.variables:
            if v.name in values:
                key = (v.name, values[v.name], primed)
                e = encoded.get(key)
                if e is None:
                    e = encoded[key] = {k + "'" if primed else k: on
                                        for k, on in v.encode(values[v.name]).items()}
                out.update(e)
        return out

    def determined(f, fixed: dict, what: str) -> dict:
        ok = [h for h in choices if _holds(b, f, {**fixed, **bits(h, what == "next")})] \
            if hidden else [{}]
        if len(ok) > 1:
            names = ", ".join(f"`{v.name}`" for v in hidden)
            raise ValueError(f"cannot verify a minimised machine that hides {names}: the "
                             f"guarantees do not determine their {what} values")
        return ok[0] if ok else choices[0]  # none: the check reports the broken guarantee

    out = nx.DiGraph(**{k: v for k, v in machine.graph.items() if k != "minimized"})
    ids: dict = {}
    queue: deque = deque()

    def node(n, values: dict, initial: bool) -> int:
        key = (n, tuple(values[v.name] for v in game.variables))
        k = ids.get(key)
        if k is None:
            k = ids[key] = len(ids)
            out.add_node(k, state=values, node=n, goal=machine.nodes[n].get("goal", 0),
                         initial=initial)
            queue.append(k)
        elif initial:
            out.nodes[k]["initial"] = True
        return k

    for n in machine.nodes:
        for a in machine.nodes[n].get("initial_inputs", ()):
            shown = {**a, **machine.nodes[n]["state"]}
            h = determined(game.sys_init, bits(shown), "initial")
            node(n, {v.name: {**shown, **h}.get(v.name) for v in game.variables}, True)
    while queue:
        k = queue.popleft()
        n, here = out.nodes[k]["node"], out.nodes[k]["state"]
        cur = bits(here) if hidden else {}
        for v in machine.successors(n):
            for a in machine.edges[n, v].get("inputs", ()):
                shown = {**a, **machine.nodes[v]["state"]}
                # nothing hidden (no monitors): nothing to recompute
                h = determined(defs, {**cur, **bits(shown, True)}, "next") if hidden else {}
                values = {w.name: {**shown, **h}.get(w.name) for w in game.variables}
                out.add_edge(k, node(v, values, False))
    return out


# ---- the build's gate -------------------------------------------------------------

def check(subject, *, game: Game | None = None, init: str | None = None) -> Verification:
    """Verify a `SymbolicStrategy` or an explicit machine; raise `VerificationError` on failure.

    For a machine (`networkx.DiGraph`) `game` is required and `init` defaults to
    `forall-exists`; for a strategy they default to its own game and reading."""
    if isinstance(subject, nx.DiGraph):
        if game is None:
            raise TypeError("check(machine) needs the game: check(machine, game=...)")
        result = verify_machine(game, subject, init=init or "forall-exists")
    else:
        result = verify_strategy(subject, init=init)
    return result.raise_for_failure()
