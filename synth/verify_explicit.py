"""Verification of explicit Mealy machines: the checks of `verify.py` on a `Machine`.

An explicit machine (`strategy.explicit`, or a minimised one from `minimize`,
unfolded by `expand_minimized`) is checked state by state and move by move
against the game's BDDs: initial states, an answer to every legal input,
safety of every reachable step, and fairness by strongly connected components
(`verify.py` describes each check; the results are those of `verify_results`).
No code is shared with the fixpoint or with strategy extraction.
"""
from __future__ import annotations

import time
from collections import deque

import networkx as nx

from specc.compiler import Game

from .initial import InitSemantics
from .machine import Machine, Progress, State, Transition
from .verify_results import (CHECKS, MEMORY, NODE, CheckResult, Counterexample, Verification,
                             _cube, _holds, _initial_coverage, _names, _pick)

__all__ = ["verify_machine", "expand_minimized"]


def _reading(machine: Machine, init: InitSemantics | str | None) -> InitSemantics:
    """The reading to check `machine` under: `init` if given, else the machine's own
    (never a default: a machine knows the reading its strategy was solved for)."""
    if init is None:
        if machine.init is None:
            raise TypeError("the machine does not record its initial-condition reading "
                            "(e.g. read from a Slugs file): pass init=...")
        return machine.init
    return InitSemantics.parse(init)


def verify_machine(game: Game, machine: Machine, *,
                   init: InitSemantics | str | None = None,
                   progress: Progress | None = None) -> Verification:
    """Check an explicit Mealy machine (a `Machine` of `strategy.explicit` or `minimize`).

    Each state holds every variable's value and whether it is initial; a move
    u -> v means: in u, on the next inputs of v, the controller outputs v's
    outputs.  The checks are those of `verify_relation` with the state as
    memory, done on the machine: each step is evaluated on the spec's BDDs,
    fairness by strongly connected components, under `init` (default: the
    machine's own reading).  A minimised machine is first unfolded by
    `expand_minimized`.  `progress` is told ("states unfolded", n, None) while
    unfolding, then ("transitions", checked, all) every few thousand moves."""
    t0 = time.perf_counter()
    sem = _reading(machine, init)
    b = game.bdd
    checks: dict[str, CheckResult] = {}
    variables = list(game.variables)
    if machine.minimized:
        machine = expand_minimized(game, machine, progress=progress)
    nodes = range(len(machine.states))

    def state(n) -> dict:
        s = machine.states[n]
        return {**s.values, NODE: n if s.origin is None else s.origin, MEMORY: s.goal}

    # wellformed: every state assigns every variable a value of its type
    codes = {v.name: {(type(d), d): v.encode(d) for d in v.domain()} for v in variables}
    cur: dict = {}
    malformed = None
    for n in nodes:
        values = machine.states[n].values
        a = {}
        for var in variables:
            val = values.get(var.name, None)
            code = codes[var.name].get((type(val), val))
            if code is None:
                malformed = (n, f"`{var.name}` = {val!r} is not a value of {var.type_text()}")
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
    initial = sorted((n for n in nodes if machine.states[n].initial), key=repr)
    starts = [n for n in initial if _holds(b, te, cur[n])]

    # (a) initial states
    checks["initial"] = _initial_explicit(game, cur, starts, sem, state)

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

    # a miss is evaluated on the BDD's cofactor by the current bits (one `let` of the
    # large BDD per distinct current assignment, then `let`s of a small one)
    cofactors: list[dict] = [{} for _ in funcs]

    def value(k: int, u, v) -> bool:
        key = (ckey[u][k], nkey[v][k])
        r = memo[k].get(key)
        if r is None:
            f = cofactors[k].get(key[0])
            if f is None:
                f = funcs[k]
                if cur_sup[k]:
                    f = b.bdd.let({n: cur[u][n] for n in cur_sup[k]}, f)
                cofactors[k][key[0]] = f
            r = memo[k][key] = _holds(b, f, {n: nxt[v][n] for n in nxt_sup[k]})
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
    all_moves = sum(len(ts) for ts in machine.transitions)
    done = 0
    while queue:
        u = queue.popleft()
        order.append(u)
        if progress is not None and len(order) % 64 == 0:
            progress("transitions", done, all_moves)
        done += len(machine.transitions[u])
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
    rank = {n: n for n in nodes}
    checks["fairness"] = _fairness_explicit(legal_edges, sys_goals, len(env_goals), path, state,
                                            rank)
    stats = {"time_s": time.perf_counter() - t0, "reachable": len(order),
             "steps": len(legal_edges)}
    return Verification("explicit machine", sem, {n: checks[n] for n in CHECKS}, stats)


def _initial_explicit(game, cur, starts, sem, state) -> CheckResult:
    b = game.bdd
    ts = game.sys_init
    good = b.false  # over x, y
    xy = set(game.x + game.y)
    for n in starts:
        if not _holds(b, ts, cur[n]):
            return CheckResult("initial", False, Counterexample(
                f"initial node {n} breaks the initial guarantees", [state(n)]))
        good |= _cube(b, {k: v for k, v in cur[n].items() if k in xy})
    failed = _initial_coverage(game, good, sem, owner="machine", noun="initial node")
    if failed is not None:
        return failed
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


def expand_minimized(game: Game, machine: Machine, *,
                     progress: Progress | None = None) -> Machine:
    """The machine of `explicit`'s form that a minimised machine stands for.

    A minimised state holds the outputs only; its transitions carry the
    `inputs` on which they are taken, and `initial_inputs` the inputs on which
    a reset lands in it.  A state of the unfolded machine is (node, last inputs,
    hidden values): variables hidden by the minimisation (the compiler's
    monitors) are recomputed along the play from the constraints that define
    them (their initial values from theta_s, their next values from the
    guarantees that read them primed), which must determine them; a machine
    whose hidden variables are not determined raises ValueError.  `origin` of each
    unfolded state names the minimised state it comes from.  `progress` is told
    ("states unfolded", n, None) every few hundred states."""
    b = game.bdd
    hidden = [game.var(h) for h in machine.hidden]
    h_next = {n for v in hidden for n in v.next_bits}
    # the guarantees that say what the hidden variables' next values are
    defs = b.true
    for c in game.sys_safety:
        if b.support(c) & h_next:
            defs &= c
    first = {v.name: v.domain()[0] for v in hidden}

    encoded: dict = {}  # (variable, value, primed) -> its bits: encode each value once

    def bits(values: dict, primed: bool = False) -> dict:
        out: dict[str, bool] = {}
        for v in game.variables:
            if v.name in values:
                key = (v.name, values[v.name], primed)
                e = encoded.get(key)
                if e is None:
                    e = encoded[key] = {k + "'" if primed else k: on
                                        for k, on in v.encode(values[v.name]).items()}
                out.update(e)
        return out

    def solve(r, what: str) -> dict:
        """The hidden values `r` (a BDD over the hidden bits alone: every other bit
        is fixed) allows: exactly one, or ValueError; none: `first` (the check then
        reports the broken guarantee)."""
        primed = what == "next"
        names = [n for v in hidden for n in (v.next_bits if primed else v.bits)]
        free = b.support(r) - set(names)
        if free:  # pragma: no cover - callers fix every other bit
            raise ValueError(f"the assignment leaves {sorted(free)} free")
        found: list[dict] = []
        for a in b.pick_iter(r, names):  # stops at the second value: cheap either way
            h = {v.name: v.decode(a, primed=primed) for v in hidden}
            if None in h.values() or h in found:
                continue  # a code outside a variable's range is no value of it
            found.append(h)
            if len(found) > 1:
                shown = ", ".join(f"`{v.name}`" for v in hidden)
                raise ValueError(f"cannot verify a minimised machine that hides {shown}: "
                                 f"the guarantees do not determine their {what} values")
        return found[0] if found else dict(first)

    # The next hidden values are read off `defs` restricted to a step: one `let` of
    # the current bits per distinct current assignment (on the bits `defs` reads),
    # then one of the next shown bits per distinct assignment of the bits that
    # restriction still reads; what remains is a BDD over the hidden next bits.
    # Memoised at both levels, a machine costs a few `let`s per state, not one per
    # step and candidate value as a search over the hidden values would.
    now_bits = {n for v in game.variables for n in v.bits}
    defs_cur = sorted(b.support(defs) & now_bits)
    by_cur: dict = {}  # current bits read by defs -> (restriction, next bits it reads, memo)

    def next_hidden(cur: dict, shown_next: dict) -> dict:
        key = tuple(cur[m] for m in defs_cur)
        entry = by_cur.get(key)
        if entry is None:
            r = b.bdd.let({m: cur[m] for m in defs_cur}, defs) if defs_cur else defs
            fresh: dict[tuple, dict] = {}  # next bits read -> the hidden values
            entry = by_cur[key] = (r, sorted(b.support(r) - h_next), fresh)
        r, reads, memo = entry
        nkey = tuple(shown_next[m] for m in reads)
        h = memo.get(nkey)
        if h is None:
            rest = b.bdd.let({m: shown_next[m] for m in reads}, r) if reads else r
            h = memo[nkey] = solve(rest, "next")
        return h

    def initial_hidden(shown_now: dict) -> dict:
        f = game.sys_init
        reads = sorted(b.support(f) & set(shown_now))
        return solve(b.bdd.let({m: shown_now[m] for m in reads}, f) if reads else f, "initial")

    ids: dict = {}
    queue: deque = deque()
    found: list[list] = []  # per unfolded state: [minimised state, values, initial]
    trans: list[tuple[Transition, ...]] = []

    def node(n, values: dict, initial: bool) -> int:
        key = (n, tuple(values[v.name] for v in game.variables))
        k = ids.get(key)
        if k is None:
            k = ids[key] = len(ids)
            found.append([n, values, initial])
            queue.append(k)
        elif initial:
            found[k][2] = True
        return k

    for n, s in enumerate(machine.states):
        for a in s.initial_inputs:
            shown = {**a, **s.values}
            h = initial_hidden(bits(shown)) if hidden else {}
            node(n, {v.name: {**shown, **h}.get(v.name) for v in game.variables}, True)
    while queue:
        k = queue.popleft()
        if progress is not None and k % 256 == 0:
            progress("states unfolded", k, None)
        n, here, _initial = found[k]
        cur = bits(here) if hidden else {}
        targets: dict[int, None] = {}  # in the order first reached, each once
        for t in machine.transitions[n]:
            for a in t.inputs:
                shown = {**a, **machine.states[t.target].values}
                # nothing hidden (no monitors): nothing to recompute
                h = next_hidden(cur, bits(shown, True)) if hidden else {}
                values = {w.name: {**shown, **h}.get(w.name) for w in game.variables}
                targets.setdefault(node(t.target, values, False))
        trans.append(tuple(Transition(v) for v in targets))
    return Machine(spec=machine.spec, init=machine.init,
                   variables=tuple(v.name for v in game.variables), inputs=machine.inputs,
                   outputs=tuple(v.name for v in game.variables if v.owner == "sys"),
                   states=tuple(State(values, (machine.states[n].goal,), initial, origin=n)
                                for n, values, initial in found),
                   transitions=tuple(trans))
