"""Minimisation of an explicit strategy: merge equivalent Mealy states.

What a node means.  In the machine of `strategy.explicit` a node (state) is the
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

The minimised machine is a `Machine` of the minimised form (`machine.py`), its
states numbered breadth-first from the reset (initial inputs in value order,
successors in input order):

    State       values          output variable -> value (the observed outputs)
                goals           the memories (goal indices) of the members, sorted
                                (`goal`: the least)
                members         the merged state ids of the machine minimised
                initial         whether a reset lands here
                initial_inputs  the reset inputs that land here (sorted)
    Transition  inputs          the next inputs that take it (sorted); the answer is
                                the target's `values`
    Machine     inputs, outputs, variables, spec, init (as in `explicit`),
                minimized=True, hidden (outputs not observed), reset (inputs ->
                the state a reset starts in), sizes (before, after; `size`)

`check_equivalent` explores the product of two machines (either form) from the
resets and raises `MachinesDiffer` with a distinguishing input sequence.
"""
from __future__ import annotations

import dataclasses
import logging
from collections import defaultdict, deque
from dataclasses import dataclass

from .machine import (Machine, Size, Sizes, State, Transition, as_machine, breadth_first,
                      value_order)

__all__ = ["minimize", "check_equivalent", "MachinesDiffer", "size", "size_report"]

log = logging.getLogger(__name__)


class MachinesDiffer(ValueError):
    """Two machines behave differently; `trace` is a distinguishing input sequence
    (the reset inputs first), each a dict of input variable -> value."""

    def __init__(self, message: str, trace: list[dict]):
        super().__init__(message)
        self.trace = trace



@dataclass
class _View:
    """A machine as a deterministic transition function over input keys."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    nodes: list
    out: dict  # node -> {input key: successor}
    held: dict  # node -> output key (over `outputs`)
    resets: list  # (input key, node): `Machine.resets`, the reset's choice first


def _view(machine: Machine, outputs: list[str] | None = None) -> _View:
    machine = as_machine(machine)
    inputs = machine.inputs
    outs = tuple(machine.outputs if outputs is None else outputs)
    nodes = list(range(len(machine.states)))
    out: dict = {}
    for u in nodes:
        moves = {}
        for x, v in machine.moves(u):
            key = tuple(x[i] for i in inputs)
            # an explicit state's moves lead to states holding distinct inputs; a
            # minimised state's edges list theirs (the last one listed counts)
            if key in moves and not machine.minimized:
                raise ValueError(f"node {u} has two moves on the inputs {dict(zip(inputs, key))}")
            moves[key] = v
        out[u] = moves
    # where several nodes take the same reset inputs, the one `reset` names comes first
    resets = [(tuple(x[i] for i in inputs), u) for x, u in machine.resets()]
    held = {u: tuple(machine.states[u].values[o] for o in outs) for u in nodes}
    return _View(inputs, outs, nodes, out, held, resets)


def size(machine: Machine) -> Size:
    """(states, (state, next input) moves) of either form: `machine.size`."""
    return machine.size


def size_report(minimized: Machine) -> str:
    """One line for humans: the sizes before and after minimisation."""
    if minimized.sizes is None:
        raise ValueError("size_report needs a machine made by minimize (it records the sizes)")
    before, after = minimized.sizes
    return (f"explicit machine: {before.states} states, {before.transitions} transitions; "
            f"minimised: {after.states} states, {after.transitions} transitions")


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
        for a in sorted(pre, key=value_order):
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


def minimize(machine: Machine, *, hide: tuple[str, ...] | list[str] = (),
             hide_monitors: bool = False) -> Machine:
    """The minimal machine equivalent to `machine` (either form) on its observed outputs.

    `hide` names output variables that are not observed (they are dropped from the
    minimised states); `hide_monitors` hides the compiler's monitor variables (names
    starting with `__`), which are the controller's memory rather than robot outputs.
    """
    machine = as_machine(machine)
    all_outputs = list(machine.outputs)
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

    # canonical numbering: breadth-first from the reset, successors in input order
    resets = sorted(view.resets, key=lambda r: (value_order(r[0]), position[r[1]]))

    def successors(b):
        moves = view.out[rep[b]]
        return [block_of[moves[a]] for a in sorted(moves, key=value_order)]

    number = breadth_first((block_of[n] for _key, n in resets), successors)
    for n in view.nodes:  # classes not reachable from a reset (not in an `explicit` machine)
        number.setdefault(block_of[n], len(number))

    inputs = list(view.inputs)
    initial_inputs: dict = defaultdict(set)
    chosen: dict = {}  # what reset does: the first initial node (graph order) per input
    for key, n in view.resets:
        chosen.setdefault(key, block_of[n])
    for key, n in resets:
        initial_inputs[block_of[n]].add(key)
    # several initial states may share reset inputs (forall-forall): every one stays
    # initial, and `reset` records the one a controller starts in, as in the original
    reset = tuple((dict(zip(inputs, k)), number[chosen[k]]) for k in sorted(chosen, key=value_order))
    states, trans = [], []
    for b in sorted(number, key=number.__getitem__):
        ns = sorted(members[b], key=position.__getitem__)
        goals = sorted({g for n in ns for g in machine.states[n].goals})
        init = tuple(dict(zip(inputs, k)) for k in sorted(initial_inputs.get(b, ()), key=value_order))
        states.append(State(dict(zip(outputs, view.held[rep[b]])), tuple(goals), bool(init), init,
                            tuple(ns)))
        by_target: dict = defaultdict(list)
        moves = view.out[rep[b]]
        for a in sorted(moves, key=value_order):
            by_target[number[block_of[moves[a]]]].append(dict(zip(inputs, a)))
        trans.append(tuple(Transition(t, tuple(by_target[t])) for t in sorted(by_target)))
    m = Machine(spec=machine.spec, init=machine.init,
                variables=tuple(v for v in machine.variables if v not in hidden),
                inputs=tuple(inputs), outputs=tuple(outputs), states=tuple(states),
                transitions=tuple(trans), minimized=True, hidden=tuple(hidden), reset=reset)
    m = dataclasses.replace(m, sizes=Sizes(machine.size, m.size))
    log.info("%s", size_report(m))
    return m


def check_equivalent(a: Machine, b: Machine, *, outputs: list[str] | None = None) -> None:
    """Raise `MachinesDiffer` unless `a` and `b` answer every input sequence alike.

    Both machines are explored together from their resets (the product): a pair of
    nodes must hold the same `outputs` (default: the outputs both machines observe,
    which must then be the same list), accept the same next inputs, and lead on each
    to an equivalent pair.  A reset with several possible initial nodes (e.g.
    `--init forall-forall`) needs a matching node on the other side for each.
    """
    a, b = as_machine(a), as_machine(b)
    if outputs is None:
        if list(a.outputs) != list(b.outputs):
            raise ValueError("the machines observe different outputs "
                             f"({list(a.outputs)} and {list(b.outputs)}); pass `outputs`")
        outputs = list(a.outputs)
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
        only = sorted(set(ra) ^ set(rb), key=value_order)[0]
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
                extra = sorted(set(mx) ^ set(my), key=value_order)[0]
                side = "the first" if extra in mx else "the second"
                return trace([extra]), f"only {side} machine accepts the last one"
            for k in sorted(mx, key=value_order):
                q = (mx[k], my[k])
                if q not in seen:
                    seen[q] = None
                    parent[q] = (p, k)
                    queue.append(q)
        good.update(seen)
        return None

    for k in sorted(ra, key=value_order):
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
