"""Minimisation of an explicit strategy: merge equivalent Mealy states.

What a node means.  In the graph of `strategy.explicit` a node is the
(inputs, outputs, memory) the controller has just reached; an edge u -> v says
"in u, on the next inputs of v, the controller answers the outputs of v".  What
the controller does from u on therefore depends only on which next inputs u
accepts and, for each, on the answer and the node it leads to; the inputs and
the memory stored in u are bookkeeping.  The reset `reset(x0)` is one more
transition, from a virtual root into an initial node whose inputs are x0.

Equivalence (the coarsest one with these three properties):

    u ~ w  iff  (1) u and w hold the same outputs,
                (2) they accept the same set of next inputs, and
                (3) on every accepted input their successors are equivalent.

(1) keeps a node's outputs meaningful: every minimised node still says what the
robot is doing (the picture, the Slugs JSON and the runtime read them), and the
answer on a transition is the outputs of its target.  It merges a little less
than the pure Mealy equivalence (which would also merge nodes that differ only
in the outputs just given) and needs no output labels on edges.  Whether a node
is initial is *not* part of the equivalence: the reset is a transition from the
virtual root, and a class keeps the initial inputs of its members
(`initial_inputs`), so reset behaviour is preserved exactly.

The coarsest partition is computed by Hopcroft's partition refinement (J.
Hopcroft, "An n log n algorithm for minimizing states in a finite automaton",
1971) on the deterministic, partial transition function "node x input -> node":
the initial partition is by (1) and (2), which makes it stable with respect to
the whole node set for every input, so that, as in Valmari and Lehtinen's
treatment of partial DFAs (STACS 2008), processing the smaller half of each
split block suffices: O(m log n) for m transitions.

The minimised machine is a `networkx.DiGraph` with nodes 0, 1, ... numbered
breadth-first from the reset (initial inputs in value order, successors in
input order):

    node attributes   state           output variable -> value (the observed outputs)
                      goal            the least memory (goal index) of the members
                      goals           all memories of the members, sorted
                      members         the merged node ids of the machine minimised
                      initial         whether a reset lands here
                      initial_inputs  the reset inputs that land here (dicts, sorted)
    edge attribute    inputs          the next inputs that take the edge (dicts, sorted);
                                      the answer is the target's `state`
    graph attributes  inputs, outputs, variables, spec (as in `explicit`),
                      minimized=True, hidden (outputs not observed), dead_ends,
                      sizes {"before": ..., "after": ...} (`size`)

`check_equivalent` explores the product of two machines (either form) from the
resets and raises `MachinesDiffer` with a distinguishing input sequence.
"""
from __future__ import annotations

import logging
from collections import defaultdict, deque
from dataclasses import dataclass

import networkx as nx

__all__ = ["minimize", "check_equivalent", "MachinesDiffer", "size", "size_report"]

log = logging.getLogger(__name__)


class MachinesDiffer(ValueError):
    """Two machines behave differently; `trace` is a distinguishing input sequence
    (the reset inputs first), each a dict of input variable -> value."""

    def __init__(self, message: str, trace: list[dict]):
        super().__init__(message)
        self.trace = trace


def _order(key: tuple) -> tuple:
    """A sort key for a tuple of spec values (bools, ints, enum names)."""
    return tuple((0, x) if isinstance(x, (bool, int)) else (1, str(x)) for x in key)


@dataclass
class _View:
    """A machine as a deterministic transition function over input keys."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    nodes: list
    out: dict  # node -> {input key: successor}
    held: dict  # node -> output key (over `outputs`)
    resets: list  # (input key, node), in graph order


def _view(machine: nx.DiGraph, outputs: list[str] | None = None) -> _View:
    if "inputs" not in machine.graph or "outputs" not in machine.graph:
        raise TypeError("not a strategy machine: the graph has no `inputs`/`outputs` "
                        "attributes (build it with specc.synth.strategy.explicit)")
    inputs = tuple(machine.graph["inputs"])
    outs = tuple(machine.graph["outputs"] if outputs is None else outputs)
    nodes = list(machine.nodes)
    out: dict = {}
    resets = []
    if machine.graph.get("minimized"):
        for u in nodes:
            moves = {}
            for v in machine.successors(u):
                for d in machine.edges[u, v]["inputs"]:
                    moves[tuple(d[i] for i in inputs)] = v
            out[u] = moves
            for d in machine.nodes[u].get("initial_inputs", ()):
                resets.append((tuple(d[i] for i in inputs), u))
        # where several nodes take the same reset inputs, the one `reset` names comes first
        pick = {tuple(d[i] for i in inputs): u for d, u in machine.graph.get("reset", ())}
        resets.sort(key=lambda r: pick.get(r[0]) != r[1])
    else:
        for u in nodes:
            moves = {}
            for v in machine.successors(u):
                state = machine.nodes[v]["state"]
                key = tuple(state[i] for i in inputs)
                if key in moves:
                    raise ValueError(f"node {u} has two moves on the inputs {dict(zip(inputs, key))}")
                moves[key] = v
            out[u] = moves
            if machine.nodes[u].get("initial"):
                state = machine.nodes[u]["state"]
                resets.append((tuple(state[i] for i in inputs), u))
    held = {u: tuple(machine.nodes[u]["state"][o] for o in outs) for u in nodes}
    return _View(inputs, outs, nodes, out, held, resets)


def size(machine: nx.DiGraph) -> dict:
    """{"states": nodes, "transitions": (node, next input) moves} of either form."""
    if machine.graph.get("minimized"):
        moves = sum(len(d["inputs"]) for _u, _v, d in machine.edges(data=True))
    else:
        moves = machine.number_of_edges()
    return {"states": machine.number_of_nodes(), "transitions": moves}


def size_report(minimized: nx.DiGraph) -> str:
    """One line for humans: the sizes before and after minimisation."""
    before, after = minimized.graph["sizes"]["before"], minimized.graph["sizes"]["after"]
    return (f"explicit machine: {before['states']} states, {before['transitions']} transitions; "
            f"minimised: {after['states']} states, {after['transitions']} transitions")


def _coarsest(view: _View, held: dict) -> dict:
    """Hopcroft's refinement: node -> block number of the coarsest stable partition."""
    blocks: list[set] = []
    block_of: dict = {}
    index: dict = {}
    for n in view.nodes:
        k = (held[n], frozenset(view.out[n]))  # (1) same outputs, (2) same accepted inputs
        b = index.get(k)
        if b is None:
            b = index[k] = len(blocks)
            blocks.append(set())
        blocks[b].add(n)
        block_of[n] = b
    inverse: dict = {n: [] for n in view.nodes}
    for u in view.nodes:
        for a, v in view.out[u].items():
            inverse[v].append((a, u))
    # the initial partition is stable w.r.t. the whole node set (same accepted inputs),
    # so all blocks but one are splitters
    largest = max(range(len(blocks)), key=lambda b: len(blocks[b]), default=None)
    work = [b for b in range(len(blocks)) if b != largest]
    waiting = set(work)
    while work:
        s = work.pop()
        waiting.discard(s)
        pre: dict = defaultdict(list)  # input -> nodes whose move on it lands in s
        for v in blocks[s]:
            for a, u in inverse[v]:
                pre[a].append(u)
        for a in sorted(pre, key=_order):
            hit: dict = defaultdict(list)
            for u in pre[a]:
                hit[block_of[u]].append(u)
            for b, us in hit.items():
                if len(us) == len(blocks[b]):
                    continue
                new = len(blocks)
                moved = set(us)
                blocks[b] -= moved
                blocks.append(moved)
                for u in us:
                    block_of[u] = new
                if b in waiting:
                    work.append(new)
                    waiting.add(new)
                else:
                    smaller = new if len(moved) <= len(blocks[b]) else b
                    work.append(smaller)
                    waiting.add(smaller)
    return block_of


def minimize(machine: nx.DiGraph, *, hide: tuple[str, ...] | list[str] = (),
             hide_monitors: bool = False) -> nx.DiGraph:
    """The minimal machine equivalent to `machine` (either form) on its observed outputs.

    `hide` names output variables that are not observed (they are dropped from the
    minimised states); `hide_monitors` hides the compiler's monitor variables (names
    starting with `__`), which are the controller's memory rather than robot outputs.
    """
    if "outputs" not in machine.graph:
        _view(machine)  # raises the "not a strategy machine" error
    all_outputs = list(machine.graph["outputs"])
    unknown = [h for h in hide if h not in all_outputs]
    if unknown:
        raise ValueError(f"cannot hide {', '.join(unknown)}: not an output; outputs: "
                         f"{', '.join(all_outputs)}")
    hidden = [o for o in all_outputs if o in hide or (hide_monitors and o.startswith("__"))]
    outputs = [o for o in all_outputs if o not in hidden]
    view = _view(machine, outputs)
    block_of = _coarsest(view, view.held)
    position = {n: k for k, n in enumerate(view.nodes)}

    members: dict = defaultdict(list)
    for n in view.nodes:
        members[block_of[n]].append(n)
    rep = {b: ns[0] for b, ns in members.items()}  # graph order: the first member

    # canonical numbering: breadth-first from the reset
    resets = sorted(view.resets, key=lambda r: (_order(r[0]), position[r[1]]))
    number: dict = {}
    queue: deque = deque()

    def visit(b):
        if b not in number:
            number[b] = len(number)
            queue.append(b)

    for _key, n in resets:
        visit(block_of[n])
    while queue:
        b = queue.popleft()
        moves = view.out[rep[b]]
        for a in sorted(moves, key=_order):
            visit(block_of[moves[a]])
    for n in view.nodes:  # classes not reachable from a reset (not in an `explicit` graph)
        visit(block_of[n])
    while queue:
        queue.popleft()

    inputs = list(view.inputs)
    variables = [v for v in machine.graph.get("variables", inputs + all_outputs) if v not in hidden]
    m = nx.DiGraph(spec=machine.graph.get("spec"), variables=variables, inputs=inputs,
                   outputs=outputs, hidden=hidden, minimized=True)
    initial_inputs: dict = defaultdict(set)
    chosen: dict = {}  # what reset does: the first initial node (graph order) per input
    for key, n in view.resets:
        chosen.setdefault(key, block_of[n])
    for key, n in resets:
        initial_inputs[block_of[n]].add(key)
    # several initial states may share reset inputs (forall-forall): every one stays
    # initial, and `reset` records the one a controller starts in, as in the original
    m.graph["reset"] = [(dict(zip(inputs, k)), number[chosen[k]]) for k in sorted(chosen, key=_order)]
    for b in sorted(number, key=number.get):
        ns = sorted(members[b], key=position.get)
        goals = sorted({g for n in ns
                        for g in machine.nodes[n].get("goals", [machine.nodes[n].get("goal", 0)])})
        init = [dict(zip(inputs, k)) for k in sorted(initial_inputs.get(b, ()), key=_order)]
        m.add_node(number[b], state=dict(zip(outputs, view.held[rep[b]])), goal=goals[0],
                   goals=goals, members=ns, initial=bool(init), initial_inputs=init)
    for b in sorted(number, key=number.get):
        by_target: dict = defaultdict(list)
        moves = view.out[rep[b]]
        for a in sorted(moves, key=_order):
            by_target[number[block_of[moves[a]]]].append(dict(zip(inputs, a)))
        for t in sorted(by_target):
            m.add_edge(number[b], t, inputs=by_target[t])
    m.graph["dead_ends"] = [n for n in m if m.out_degree(n) == 0]
    m.graph["sizes"] = {"before": size(machine), "after": size(m)}
    log.info("%s", size_report(m))
    return m


def check_equivalent(a: nx.DiGraph, b: nx.DiGraph, *, outputs: list[str] | None = None) -> None:
    """Raise `MachinesDiffer` unless `a` and `b` answer every input sequence alike.

    Both machines are explored together from their resets (the product): a pair of
    nodes must hold the same `outputs` (default: the outputs both machines observe,
    which must then be the same list), accept the same next inputs, and lead on each
    to an equivalent pair.  A reset with several possible initial nodes (e.g.
    `--init forall-forall`) needs a matching node on the other side for each.
    """
    if outputs is None:
        if list(a.graph["outputs"]) != list(b.graph["outputs"]):
            raise ValueError("the machines observe different outputs "
                             f"({a.graph['outputs']} and {b.graph['outputs']}); pass `outputs`")
        outputs = list(a.graph["outputs"])
    va, vb = _view(a, outputs), _view(b, outputs)
    if va.inputs != vb.inputs:
        raise MachinesDiffer(f"different inputs: {list(va.inputs)} and {list(vb.inputs)}", [])
    inputs = va.inputs

    def show(keys) -> list[dict]:
        return [dict(zip(inputs, k)) for k in keys]

    ra: dict = defaultdict(list)
    rb: dict = defaultdict(list)
    for k, n in va.resets:
        ra[k].append(n)
    for k, n in vb.resets:
        rb[k].append(n)
    if set(ra) != set(rb):
        only = sorted(set(ra) ^ set(rb), key=_order)[0]
        side = "the first" if only in ra else "the second"
        raise MachinesDiffer(f"only {side} machine can be reset on {show([only])[0]}", show([only]))

    good: set = set()

    def explore(u, w, prefix: tuple):
        """None if (u, w) is equivalent (and its pairs are then added to `good`), else
        (trace, reason)."""
        seen = {(u, w): None}
        queue = deque([(u, w)])
        parent: dict = {}
        while queue:
            p = queue.popleft()
            if p in good:
                continue
            x, y = p

            def trace(last=()):
                keys = []
                q = p
                while q in parent:
                    q, k = parent[q]
                    keys.append(k)
                return show(prefix + tuple(reversed(keys)) + tuple(last))

            if va.held[x] != vb.held[y]:
                return trace(), (f"outputs differ: {dict(zip(outputs, va.held[x]))} "
                                 f"and {dict(zip(outputs, vb.held[y]))}")
            mx, my = va.out[x], vb.out[y]
            if set(mx) != set(my):
                extra = sorted(set(mx) ^ set(my), key=_order)[0]
                side = "the first" if extra in mx else "the second"
                return trace([extra]), f"only {side} machine accepts the last one"
            for k in sorted(mx, key=_order):
                q = (mx[k], my[k])
                if q not in seen:
                    seen[q] = None
                    parent[q] = (p, k)
                    queue.append(q)
        good.update(seen)
        return None

    for k in sorted(ra, key=_order):
        for side, mine, theirs, first in (("first", ra[k], rb[k], True),
                                          ("second", rb[k], ra[k], False)):
            for u in mine:
                failure = None
                for w in theirs:
                    failure = explore(u, w, (k,)) if first else explore(w, u, (k,))
                    if failure is None:
                        break
                if failure is not None:
                    tr, reason = failure
                    raise MachinesDiffer(f"after the inputs {tr}: {reason} (reset into node "
                                         f"{u} of the {side} machine)", tr)
