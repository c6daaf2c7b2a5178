"""Exhaustive closed-loop exploration: every legal input in every reachable state, then its cycles.

Random traces (`strategies.env_traces`) find bugs that many plays reach; a bug
at one input of one state out of tens of thousands is found only by luck.  A
controller is deterministic, so its closed loop with the spec's environment is
a graph over (spec state, controller memory), and `explore` walks it breadth
first, treating the controller as a black box:

    for each state reached (shortest path first):
        for each next input the assumptions allow there (rho_e, from the BDDs):
            a fresh controller replays the path, takes the input, and the step
            is judged like any other (sys safety, ranges, refusals: `run.py`)

The first safety violation raises `CounterexampleError` with a shortest trace.
The walk keeps the graph it explored, each edge labelled with the justice goals
that hold on it, and then searches it for a *fair cycle that misses a system
goal*: a reachable cycle on which every environment goal holds somewhere but
some guarantee's goal nowhere (the run that goes round it for ever keeps the
assumptions and breaks `G F` of that goal).  Emerson-Lei style, on the
explicit graph:

    for each strongly connected component C (Tarjan) with an edge:
        if some environment goal labels no edge of C: no cycle in C is fair
        if some system goal g labels no edge of C: C is a counterexample for g
        else, for each system goal g: the components of C without the edges
             labelled g; one in which every environment goal occurs is a
             counterexample for g (no deeper recursion is needed: fairness only
             shrinks with the sub-graph)

A counterexample is reported as a lasso: the shortest prefix from an initial
state into the component (breadth first) and, from the state it enters, the
shortest loop inside it that meets every environment goal and avoids g (one
breadth-first search per goal, nearest first, then back).  The lasso is played
on a fresh controller and judged by `ClosedLoop.judge_loop`, which cuts it to
its shortest form and raises the liveness `CounterexampleError`.

The controller's memory comes from `run.memory_probe` (`node`, a C controller's
state buffer, else `state`), or from `memory=`; without one, two plays that
reach the same spec state count as the same state, which can miss bugs that
depend on hidden memory (`Exploration.exact` is then false), and a cycle of
that merged graph is a counterexample only if the controller repeats it when
played (the loop is run for max(3 laps, `run.CONFIRM` steps), as the fair traces
do; one that does not is counted in `Exploration.unconfirmed`).  Each transition
costs a replay of its path, which is why the exploration is bounded by
`max_transitions`; a transition the monitor has judged before is a dictionary
look-up (`SpecModel.transitions`).

This is a bounded model check of a black-box controller, not a proof: it covers
what it reached within the bound.  `Exploration.complete` holds only when both
checks covered everything reachable: every reachable state expanded, the
controller's memory known, no cycle left unconfirmed; `summary()` says in
words what was and was not checked.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from .model import Move, SpecModel, model_of
from .run import CONFIRM, ClosedLoop, memory_probe

__all__ = ["explore", "Exploration"]


@dataclass
class Exploration:
    """What `explore` covered (module docstring)."""

    states: int  # closed-loop states reached (spec state, controller memory)
    transitions: int  # (state, input) pairs taken and judged
    expanded: bool  # every reachable state expanded within the bound
    exact: bool  # the controller's memory was part of the state
    dead_ends: int  # transitions into a state the environment cannot move from
    unconfirmed: int = 0  # fair cycles missing a goal that the controller did not repeat

    @property
    def complete(self) -> bool:
        """Safety and liveness were both checked over everything reachable."""
        return self.expanded and self.exact and not self.unconfirmed

    def summary(self) -> str:
        """What was and was not checked, in words (`specc test --explore` prints it)."""
        if self.complete:
            return ("complete: every reachable state expanded, safety judged on every "
                    "transition, no fair cycle misses a guarantee's goal (liveness)")
        why = []
        if not self.expanded:
            why.append(f"stopped at the bound of {self.transitions} transitions: safety was "
                       "judged on those and liveness on the cycles among them; states "
                       "beyond were not reached")
        if not self.exact:
            why.append("the controller's memory is not visible, so states are told apart by "
                       "the spec's variables only: safety and liveness were judged on that "
                       "merged graph (a `node` or `state` attribute makes it exact)")
        if self.unconfirmed:
            why.append(f"{self.unconfirmed} fair cycle(s) of that graph that miss a goal "
                       "did not repeat when played on the controller")
        return "not complete: " + "; ".join(why)


def _legal(model: SpecModel, key: tuple) -> list[Move]:
    """Every next input rho_e allows in `key` (the last of the model's tiers)."""
    cache = model.__dict__.setdefault("_explore_legal", {})
    got = cache.get(key)
    if got is None:
        b = model.bdd
        r = b.bdd.let(model.assignment(key), model._tiers[-1])
        got = model._enumerate(r) if r != b.false else []
        cache[key] = got
    return got


def _initial(model: SpecModel) -> list[Move]:
    """Every initial input the environment's initial condition allows."""
    cache = model.__dict__
    if "_explore_initial" not in cache:
        u = model._init_tiers[-1]
        cache["_explore_initial"] = model._enumerate(u, primed=False) \
            if u != model.bdd.false else []
    return cache["_explore_initial"]


def _frozen(value):
    """A hashable form of a memory value (a mapping becomes its sorted items)."""
    if isinstance(value, Mapping):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, (list, set)):
        return tuple(_frozen(v) for v in value)
    return value


class _Graph:
    """The explored closed loop: node i is `nodes[i]` (spec key, memory), reached first
    by `path(i)`; `succ[i]` holds (j, goal mask, move), the mask's bit k set when goal
    number k (environment goals first, then system goals) holds on the edge."""

    def __init__(self, goals: Sequence[str]):
        self.nodes: list = []
        self.index: dict = {}
        self.parent: list[tuple[int, Move]] = []  # (parent node or -1, the move into it)
        self.depth: list[int] = []  # the length of `path(i)`
        self.succ: list[list[tuple[int, int, Move]]] = []
        self._bit = {name: 1 << k for k, name in enumerate(goals)}

    def add(self, node, parent: int, move: Move) -> tuple[int, bool]:
        i = self.index.get(node)
        if i is not None:
            return i, False
        i = self.index[node] = len(self.nodes)
        self.nodes.append(node)
        self.parent.append((parent, move))
        self.depth.append(self.depth[parent] + 1 if parent >= 0 else 1)
        self.succ.append([])
        return i, True

    def mask(self, held: frozenset) -> int:
        return sum(self._bit.get(n, 0) for n in held)

    def path(self, i: int) -> tuple[Move, ...]:
        out = []
        while i >= 0:
            i, m = self.parent[i]
            out.append(m)
        return tuple(reversed(out))


def _sccs(g: _Graph, members: Sequence[int], avoid: int) -> list[list[int]]:
    """Tarjan's strongly connected components of the sub-graph on `members` without the
    edges whose mask meets `avoid` (iterative: the graph may be deep)."""
    inside = set(members)
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on: set[int] = set()
    stack: list[int] = []
    out: list[list[int]] = []
    for root in members:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        work = [(root, 0)]
        while work:
            v, i = work[-1]
            edges = g.succ[v]
            while i < len(edges):
                w, mask, _m = edges[i]
                i += 1
                if w not in inside or mask & avoid:
                    continue
                if w not in index:
                    work[-1] = (v, i)
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, 0))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    out.append(comp)
    return out


def _labels(g: _Graph, comp: list[int], avoid: int) -> int | None:
    """The union of the masks of the component's own edges (without `avoid`), or None
    when it has no edge (a single state without a self-loop is no cycle)."""
    inside = set(comp)
    got, any_edge = 0, False
    for v in comp:
        for w, mask, _m in g.succ[v]:
            if w in inside and not mask & avoid:
                got |= mask
                any_edge = True
    return got if any_edge else None


def _unfair_components(g: _Graph, n_env: int, n_sys: int) -> list[tuple[list[int], int]]:
    """(component, system goal number) for every fair component that misses that goal
    (module docstring)."""
    env_all = (1 << n_env) - 1
    found = []
    for comp in _sccs(g, range(len(g.nodes)), 0):
        lab = _labels(g, comp, 0)
        if lab is None or lab & env_all != env_all:
            continue
        missed = [s for s in range(n_sys) if not lab >> (n_env + s) & 1]
        if missed:
            found.append((comp, missed[0]))
            continue
        for s in range(n_sys):
            bit = 1 << (n_env + s)
            for sub in _sccs(g, comp, bit):
                lab = _labels(g, sub, bit)
                if lab is not None and lab & env_all == env_all:
                    found.append((sub, s))
    return found


def _loop(g: _Graph, entry: int, comp: list[int], avoid: int, need: int) -> list[int]:
    """A shortest-first cycle from `entry` inside `comp`, without the edges meeting
    `avoid`, whose edges meet every bit of `need`: the successive nodes it visits
    (ending with `entry`).  Breadth first to the nearest edge with a goal still
    needed, then the next, then back to `entry`."""
    inside = set(comp)
    cur, visited = entry, []
    while True:
        prev: dict[int, int | None] = {cur: None}
        queue = deque([cur])
        hit = None
        while queue and hit is None:
            u = queue.popleft()
            for w, mask, _m in g.succ[u]:
                if w not in inside or mask & avoid:
                    continue
                if (mask & need) if need else w == entry:
                    hit = (u, w)
                    break
                if w not in prev:
                    prev[w] = u
                    queue.append(w)
        if hit is None:  # pragma: no cover - a component is strongly connected
            raise RuntimeError("explore: no cycle in a strongly connected component")
        u, w = hit
        seg: list[int] = [w]
        x: int | None = u
        while x is not None and x != cur:
            seg.append(x)
            x = prev[x]
        seg.reverse()
        a = cur
        for b in seg:
            need &= ~next(mask for j, mask, _m in g.succ[a] if j == b)
            a = b
        visited += seg
        cur = w
        if not need and cur == entry:
            return visited


def explore(spec, make_controller: Callable[[], object], *, max_transitions: int = 100_000,
            memory: Callable[[object], object] | None = None) -> Exploration:
    """Walk the closed loop of `make_controller()` breadth first, then search it for fair
    cycles that miss a guarantee's goal (module docstring).

    `spec`: a path, `Game`, `SpecBundle` or `SpecModel`; `make_controller`: a
    function returning a fresh controller; `memory(controller)`: its memory, when
    `run.memory_probe` cannot read it.  Raises `CounterexampleError` on the first
    safety violation, or with a lasso on a fair cycle that misses a goal; returns
    an `Exploration` otherwise."""
    model = model_of(spec)
    mon = model.shared_monitor
    env_goals = [info.name for info, _f, _n in mon.goals["env"]]
    sys_goals = [info.name for info, _f, _n in mon.goals["sys"]]
    g = _Graph(env_goals + sys_goals)

    def play(path: Sequence[Move]):
        ctl = make_controller()
        loop = ClosedLoop(model, ctl, mode="explore")
        loop.reset(path[0])
        for p in path[1:]:
            loop.step(p)
        return loop, ctl

    def probe_of(ctl):
        if memory is not None:
            return lambda: _frozen(memory(ctl))
        return memory_probe(ctl)

    def node_of(loop, ctl):
        probe = probe_of(ctl)
        return (loop.key, probe() if probe else None), probe is not None

    exact = True
    queue: deque[int] = deque()
    taken = dead = 0
    expanded = True
    for m in _initial(model):
        if taken >= max_transitions:
            expanded = False
            break
        loop, ctl = play((m,))
        taken += 1
        node, known = node_of(loop, ctl)
        exact &= known
        if loop.key is None:
            dead += 1
            continue
        i, new = g.add(node, -1, m)
        if new:
            queue.append(i)
    while queue and expanded:
        here = queue.popleft()
        path = g.path(here)
        for m in _legal(model, g.nodes[here][0]):
            if taken >= max_transitions:
                expanded = False
                break
            loop, ctl = play(path + (m,))
            taken += 1
            if loop.key is None:
                dead += 1
                continue
            node, _known = node_of(loop, ctl)
            j, new = g.add(node, here, m)
            g.succ[here].append((j, g.mask(loop.held[-1]), m))
            if new:
                queue.append(j)
    unconfirmed = _liveness(model, g, len(env_goals), len(sys_goals), play, probe_of, exact)
    return Exploration(len(g.nodes), taken, expanded, exact, dead, unconfirmed)


def _liveness(model, g: _Graph, n_env: int, n_sys: int, play, probe_of, exact: bool) -> int:
    """Search `g` for fair cycles that miss a system goal and play them, shortest lasso
    first: the first one the controller repeats raises; the number that it did not."""
    lassos = []
    for comp, s in _unfair_components(g, n_env, n_sys):
        entry = min(comp, key=lambda v: (g.depth[v], v))
        loop = _loop(g, entry, comp, 1 << (n_env + s), (1 << n_env) - 1)
        lassos.append((g.depth[entry] + len(loop), len(loop), s, entry, loop))
    lassos.sort(key=lambda t: t[:3])
    unconfirmed = 0
    for _len, _n, _s, entry, cycle in lassos:
        _play_lasso(model, g, entry, cycle, play, probe_of, exact)
        unconfirmed += 1  # the controller did not repeat it (hidden memory)
    return unconfirmed


def _play_lasso(model, g: _Graph, entry: int, cycle: list[int], play, probe_of,
                exact: bool) -> None:
    """Play the prefix to `entry` and the loop `cycle` on a fresh controller; if the run
    follows the graph (for max(3 laps, CONFIRM steps) when the memory is hidden),
    `judge_loop` raises the liveness counterexample."""
    prefix = g.path(entry)
    moves = []
    a = entry
    for b in cycle:
        moves.append(next(m for j, _mask, m in g.succ[a] if j == b))
        a = b
    loop, ctl = play(prefix[:1])
    probe = probe_of(ctl) or (lambda: None)
    nodes = [(loop.key, probe())]
    for m in prefix[1:]:
        loop.step(m)
        nodes.append((loop.key, probe()))
    if nodes[-1] != g.nodes[entry]:
        return
    laps = 1 if exact else max(3, -(-CONFIRM // len(cycle)))
    start = len(nodes) - 1
    for _lap in range(laps):
        start = len(nodes) - 1
        for m, b in zip(moves, cycle):
            if loop.key is None:
                return
            loop.step(m)
            nodes.append((loop.key, probe()))
            if nodes[-1] != g.nodes[b]:
                return
    loop.judge_loop(start, nodes)
