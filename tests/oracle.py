"""An explicit-state GR(1) solver, used only as a test oracle for the BDD engine.

Small and obviously correct rather than fast; it shares nothing with the BDD
code except the classified spec (`GR1Spec`) it reads:

- states are all assignments of spec values (`Variable.domain()`) to the
  variables, and IR formulas are evaluated by a recursive evaluator with exact
  Python integers (no bits), so the bit-blaster is checked too;
- the game is unrolled into an explicit networkx `DiGraph` with a three-priority
  parity condition, and solved with Zielonka's recursive algorithm; no
  Piterman-Pnueli-Sa'ar fixpoint is involved.

The reduction.  From state s the environment picks next inputs x' with
rho_e(s, x'), then the system picks next outputs y' with rho_s(s, x', y'), and
the play moves to s' = (x', y').  The system wins a play iff it never gets stuck
and (/\\_i GF J^e_i) -> (/\\_j GF J^s_j), every J evaluated on the step (s, s').
The graph has

    env nodes  ("E", s, i, j, p)    the environment is to move at s,
    sys nodes  ("S", s, x', i, j)   the system is to answer x' at s,

where j indexes the system goal being waited for and i the environment goal.
On a step (s, s') the counter j advances iff J^s_j holds on the step, and when
it wraps around from the last goal to 0 all system goals have been met once
since the previous wrap (likewise for i).  The env node entered by the step
gets priority p = 2 if j wrapped, else 1 if i wrapped, else 0 (sys nodes have
priority 0).  The maximum priority seen infinitely often is even iff the system
goals wrap infinitely often (= every J^s_j holds infinitely often) or the
environment goals do not (= some J^e_i holds only finitely often): exactly the
GR(1) condition.  With one goal per side the counters stay 0 and this is
Büchi(J^s) or co-Büchi(J^e) (a one-pair Streett condition).  A player with no
move loses: an env node without a legal input gets an edge to a sink won by
the system, a sys node without a legal output one to a sink won by the
environment, so the graph is total.

The counters do not change who wins (the condition is prefix independent), so
a state s is winning for the system iff ("E", s, 0, 0, 0) is won by player 0.
"""
from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass

import networkx as nx

from specc.compiler import GR1Spec, Variable, ir

__all__ = [
    "evaluate", "term_value", "states", "ExplicitGame", "parity_game", "attractor", "zielonka",
    "OracleSolution", "solve_explicit", "SEMANTICS",
]

SEMANTICS = ("forall-exists", "forall-forall", "exists-forall", "exists-exists")

SYS, ENV = 0, 1  # parity players: the system wins even maximal priorities
SYS_WINS, ENV_WINS = ("sink", "sys wins"), ("sink", "env wins")

State = tuple  # spec values, in the order of GR1Spec.variables


# ---- evaluating the IR on explicit values --------------------------------------

def term_value(t, cur: dict, nxt: dict) -> int:
    """The exact integer value of an IR term; enums are their index 0..k-1."""
    if isinstance(t, ir.IConst):
        return t.value
    if isinstance(t, ir.IVar):
        return (nxt if t.nxt else cur)[t.name]
    if isinstance(t, ir.Add):
        return term_value(t.left, cur, nxt) + term_value(t.right, cur, nxt)
    if isinstance(t, ir.Mul):
        return t.factor * term_value(t.arg, cur, nxt)
    raise TypeError(f"not a term: {t!r}")


def evaluate(f, cur: dict, nxt: dict) -> bool:
    """The truth of an IR formula on a step (cur, nxt) of IR values.

    A formula that reads a value missing from `cur`/`nxt` raises KeyError (e.g. an
    assumption reading the next value of a system variable)."""
    if isinstance(f, ir.BConst):
        return f.value
    if isinstance(f, ir.BVar):
        return bool((nxt if f.nxt else cur)[f.name])
    if isinstance(f, ir.Not):
        return not evaluate(f.arg, cur, nxt)
    if isinstance(f, ir.And):
        return all([evaluate(a, cur, nxt) for a in f.args])
    if isinstance(f, ir.Or):
        return any([evaluate(a, cur, nxt) for a in f.args])
    if isinstance(f, ir.Xor):
        return evaluate(f.left, cur, nxt) != evaluate(f.right, cur, nxt)
    if isinstance(f, ir.Iff):
        return evaluate(f.left, cur, nxt) == evaluate(f.right, cur, nxt)
    if isinstance(f, ir.Cmp):
        a, b = term_value(f.left, cur, nxt), term_value(f.right, cur, nxt)
        return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b,
                ">": a > b, ">=": a >= b}[f.op]
    raise TypeError(f"not a GR(1) state/step formula: {f!r}")


def _ir_value(var: Variable, value):
    """Spec value -> the value the IR computes with (enum names become indices)."""
    if var.kind == "enum":
        return var.values.index(value)
    if var.kind == "bool":
        return bool(value)
    return int(value)


def states(variables: list[Variable]) -> list[State]:
    """All assignments of spec values to `variables` (tuples in their order)."""
    return list(itertools.product(*[v.domain() for v in variables]))


# ---- Zielonka's algorithm ----------------------------------------------------------

def attractor(g: nx.DiGraph, nodes: set, target: set, player: int) -> set:
    """The nodes of the subgame `nodes` from which `player` can force a visit to `target`."""
    attr = set(target) & nodes
    # for each opponent node: successors (in the subgame) not yet attracted
    left = {v: sum(1 for w in g.successors(v) if w in nodes)
            for v in nodes if g.nodes[v]["player"] != player}
    queue = deque(attr)
    while queue:
        w = queue.popleft()
        for v in g.predecessors(w):
            if v not in nodes or v in attr:
                continue
            if g.nodes[v]["player"] == player:
                attr.add(v)
                queue.append(v)
            else:
                left[v] -= 1
                if left[v] == 0:
                    attr.add(v)
                    queue.append(v)
    return attr


def zielonka(g: nx.DiGraph, nodes: set | None = None) -> tuple[set, set]:
    """Winning regions (player 0, player 1) of the max-parity game `g` restricted to `nodes`.

    Player 0 wins a play iff the maximal priority seen infinitely often is even.
    Every node must have a successor in `nodes` (true for `g` total and for the
    subgames the recursion builds, which are traps).  The second recursive call
    of the textbook algorithm is a tail call, written here as the loop, so the
    recursion depth is bounded by the number of priorities."""
    nodes = set(g.nodes) if nodes is None else set(nodes)
    win: list[set] = [set(), set()]
    while nodes:
        top = max(g.nodes[v]["priority"] for v in nodes)
        me = top % 2
        other = 1 - me
        u = {v for v in nodes if g.nodes[v]["priority"] == top}
        a = attractor(g, nodes, u, me)       # `me` can force a visit to the top priority
        w = zielonka(g, nodes - a)           # the rest, a trap for `me`
        if not w[other]:                     # `other` wins nowhere there: `me` wins all
            win[me] |= nodes
            break
        b = attractor(g, nodes, w[other], other)  # `other` wins b in the whole subgame
        win[other] |= b
        nodes = nodes - b                    # solve the rest (a trap for `other`)
    return win[0], win[1]


# ---- the explicit GR(1) game ----------------------------------------------------

class ExplicitGame:
    """The spec's variables, states and conditions, on explicit values."""

    def __init__(self, spec: GR1Spec):
        self.spec = spec
        self.variables = list(spec.variables)
        self.env_idx = [k for k, v in enumerate(self.variables) if v.owner == "env"]
        self.sys_idx = [k for k, v in enumerate(self.variables) if v.owner == "sys"]
        self.env_vars = [self.variables[k] for k in self.env_idx]
        self.sys_vars = [self.variables[k] for k in self.sys_idx]
        self.states = states(self.variables)
        self.env_values = states(self.env_vars)
        self.sys_values = states(self.sys_vars)
        self.env_safety = [c.formula for c in spec.part("env", "safety")]
        self.sys_safety = [c.formula for c in spec.part("sys", "safety")]
        self.env_init = [c.formula for c in spec.part("env", "init")]
        self.sys_init = [c.formula for c in spec.part("sys", "init")]
        self.env_goals = [c.formula for c in spec.part("env", "justice")] or [ir.TRUE]
        self.sys_goals = [c.formula for c in spec.part("sys", "justice")] or [ir.TRUE]

    def vals(self, vars_: list[Variable], values) -> dict:
        return {v.name: _ir_value(v, x) for v, x in zip(vars_, values)}

    def cur(self, s: State) -> dict:
        return self.vals(self.variables, s)

    def join(self, xv, yv) -> State:
        s = [None] * len(self.variables)
        for k, x in zip(self.env_idx, xv):
            s[k] = x
        for k, y in zip(self.sys_idx, yv):
            s[k] = y
        return tuple(s)

    def env_part(self, s: State) -> tuple:
        return tuple(s[k] for k in self.env_idx)

    def sys_part(self, s: State) -> tuple:
        return tuple(s[k] for k in self.sys_idx)

    def env_moves(self, s: State) -> list[tuple]:
        """Next inputs x' with rho_e(s, x'); rho_e may not read next outputs."""
        c = self.cur(s)
        return [xv for xv in self.env_values
                if all(evaluate(f, c, self.vals(self.env_vars, xv)) for f in self.env_safety)]

    def sys_moves(self, s: State, xv) -> list[tuple]:
        c = self.cur(s)
        return [yv for yv in self.sys_values
                if all(evaluate(f, c, self.cur(self.join(xv, yv))) for f in self.sys_safety)]

    def theta_e(self, s: State) -> bool:
        # env init reads env variables only: evaluate it on those alone
        c = self.vals(self.env_vars, self.env_part(s))
        return all(evaluate(f, c, {}) for f in self.env_init)

    def theta_s(self, s: State) -> bool:
        return all(evaluate(f, self.cur(s), {}) for f in self.sys_init)


def parity_game(spec: GR1Spec) -> nx.DiGraph:
    """The GR(1) game of `spec` as an explicit three-priority parity game (see module doc).

    Nodes carry `player` (0 = system, 1 = environment) and `priority`; only the
    part reachable from the nodes ("E", s, 0, 0, 0) is built."""
    ex = ExplicitGame(spec)
    ne, ns = len(ex.env_goals), len(ex.sys_goals)
    g = nx.DiGraph()
    g.add_node(SYS_WINS, player=SYS, priority=0)
    g.add_edge(SYS_WINS, SYS_WINS)
    g.add_node(ENV_WINS, player=ENV, priority=1)
    g.add_edge(ENV_WINS, ENV_WINS)
    env_moves = {s: ex.env_moves(s) for s in ex.states}
    sys_moves: dict = {}
    goals: dict = {}  # (s, s') -> (env goals that hold, sys goals that hold)

    def step_goals(s, s2):
        key = (s, s2)
        if key not in goals:
            c, n = ex.cur(s), ex.cur(s2)
            goals[key] = ([evaluate(f, c, n) for f in ex.env_goals],
                          [evaluate(f, c, n) for f in ex.sys_goals])
        return goals[key]

    start = [("E", s, 0, 0, 0) for s in ex.states]
    for v in start:
        g.add_node(v, player=ENV, priority=0)
    queue = deque(start)
    seen = set(start)

    def visit(v, **attrs):
        if v not in seen:
            seen.add(v)
            g.add_node(v, **attrs)
            queue.append(v)

    while queue:
        v = queue.popleft()
        if v[0] == "E":
            _, s, i, j, _p = v
            if not env_moves[s]:  # the environment cannot move: it broke its promise
                g.add_edge(v, SYS_WINS)
            for xv in env_moves[s]:
                w = ("S", s, xv, i, j)
                visit(w, player=SYS, priority=0)
                g.add_edge(v, w)
        else:
            _, s, xv, i, j = v
            if (s, xv) not in sys_moves:
                sys_moves[s, xv] = ex.sys_moves(s, xv)
            if not sys_moves[s, xv]:  # the system cannot answer x': it loses
                g.add_edge(v, ENV_WINS)
            for yv in sys_moves[s, xv]:
                s2 = ex.join(xv, yv)
                env_ok, sys_ok = step_goals(s, s2)
                i2, j2 = i, j
                env_wrap = sys_wrap = False
                if sys_ok[j]:
                    j2 = (j + 1) % ns
                    sys_wrap = j + 1 == ns
                if env_ok[i]:
                    i2 = (i + 1) % ne
                    env_wrap = i + 1 == ne
                p = 2 if sys_wrap else 1 if env_wrap else 0
                w = ("E", s2, i2, j2, p)
                visit(w, player=ENV, priority=p)
                g.add_edge(v, w)
    return g


@dataclass(frozen=True)
class OracleSolution:
    variables: tuple[Variable, ...]
    states: tuple[State, ...]
    winning: frozenset  # of State
    realizable: dict  # semantics name -> bool
    env_init: frozenset  # states satisfying theta_e
    sys_init: frozenset  # states satisfying theta_s

    def as_dict(self, s: State) -> dict:
        return {v.name: x for v, x in zip(self.variables, s)}

    def state_of(self, values: dict) -> State:
        return tuple(values[v.name] for v in self.variables)


def solve_explicit(spec: GR1Spec) -> OracleSolution:
    """Winning region and realizability (all four initial readings) of `spec`."""
    ex = ExplicitGame(spec)
    g = parity_game(spec)
    w0, w1 = zielonka(g)
    if w0 & w1 or (w0 | w1) != set(g.nodes):  # pragma: no cover - Zielonka partitions
        raise AssertionError("Zielonka's algorithm did not partition the game")
    win = frozenset(s for s in ex.states if ("E", s, 0, 0, 0) in w0)
    te = frozenset(s for s in ex.states if ex.theta_e(s))
    ts = frozenset(s for s in ex.states if ex.theta_s(s))
    by_env = {}
    for s in ex.states:
        by_env.setdefault(ex.env_part(s), []).append(s)
    good = lambda s: s in ts and s in win  # noqa: E731
    real = {
        # for all x with theta_e there is y with theta_s and (x, y) in W
        "forall-exists": all(any(good(ex.join(xv, yv)) for yv in ex.sys_values)
                             for xv in ex.env_values if ex.join(xv, ex.sys_values[0]) in te),
        # every (x, y) with theta_e and theta_s is in W
        "forall-forall": all(s in win for s in ex.states if s in te and s in ts),
        # there is y such that for all x with theta_e: theta_s and (x, y) in W
        "exists-forall": any(all(good(ex.join(xv, yv)) for xv in ex.env_values
                                 if ex.join(xv, yv) in te)
                             for yv in ex.sys_values),
        # there is (x, y) with theta_e, theta_s and in W
        "exists-exists": any(s in te and good(s) for s in ex.states),
    }
    return OracleSolution(tuple(ex.variables), tuple(ex.states), win, real, te, ts)
