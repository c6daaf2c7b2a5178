"""Minimisation of explicit strategies: same behaviour, never larger, idempotent, minimal."""
import dataclasses

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import specgen
from specc.compiler import compile_text
from specc.synth import solve
from specc.synth.machine import Transition
from specc.synth.minimize import MachinesDiffer, check_equivalent, minimize, size, size_report
from specc.synth.strategy import explicit, extract

from conftest import SMALL, compile_example


def _solved(g, *, seed=0, init="forall-exists"):
    """(g, its explicit machine), the machine None if `g` is unrealizable."""
    sol = solve(g, init=init)
    if not sol.realizable:
        return g, None
    return g, explicit(extract(g, sol, seed=seed))


def _machine(text, *, seed=0, init="forall-exists"):
    return _solved(compile_text(text), seed=seed, init=init)


def _example(name):
    return _solved(compile_example(name))


# ---- an independent reference: a simulator and Moore's naive refinement -------------

def _key(values: dict, names) -> tuple:
    return tuple(values[n] for n in names)


def _moves(m, n):
    """{input key: successor} of node n, read directly off the machine's fields."""
    inputs = m.inputs
    if m.minimized:
        return {_key(d, inputs): t.target for t in m.transitions[n] for d in t.inputs}
    return {_key(m.states[t.target].values, inputs): t.target for t in m.transitions[n]}


def _resets(m):
    inputs = m.inputs
    out = []
    for n, s in enumerate(m.states):
        if m.minimized:
            out += [(_key(d, inputs), n) for d in s.initial_inputs]
        elif s.initial:
            out.append((_key(s.values, inputs), n))
    return out


def _nodes(m):
    return range(len(m.states))


def _edges(m):
    """(u, v, inputs) of every transition, sorted."""
    return sorted((u, t.target, t.inputs) for u, ts in enumerate(m.transitions) for t in ts)


def run(m, trace, outputs=None):
    """The answers of `m` to reset(trace[0]), step(trace[1]), ...; None once refused."""
    outputs = outputs or m.outputs
    inputs = m.inputs
    node = None
    answers = []
    for k, x in enumerate(trace):
        key = _key(x, inputs)
        if k == 0:
            node = next((n for kk, n in _resets(m) if kk == key), None)
        else:
            node = _moves(m, node).get(key)
        if node is None:
            answers.append(None)
            break
        answers.append(_key(m.states[node].values, outputs))
    return answers


def moore_classes(m, outputs=None) -> int:
    """The number of classes of the coarsest stable partition, by Moore's naive rounds."""
    outputs = outputs or m.outputs
    cls = {n: (_key(m.states[n].values, outputs), frozenset(_moves(m, n))) for n in _nodes(m)}
    while True:
        sig = {n: (cls[n], frozenset((a, cls[v]) for a, v in _moves(m, n).items()))
               for n in _nodes(m)}
        if len(set(sig.values())) == len(set(cls.values())):
            return len(set(cls.values()))
        cls = sig


def _same_graph(a, b):
    assert [s.values for s in a.states] == [s.values for s in b.states]
    assert [s.initial_inputs for s in a.states] == [s.initial_inputs for s in b.states]
    assert [s.goals for s in a.states] == [s.goals for s in b.states]
    assert _edges(a) == _edges(b)


def _check_all(m, **kw):
    mm = minimize(m, **kw)
    outs = list(mm.outputs)
    check_equivalent(m, mm, outputs=outs)
    assert size(mm).states <= size(m).states
    assert size(mm).transitions <= size(m).transitions
    assert len(mm.states) == moore_classes(m, outs), "not the coarsest partition"
    again = minimize(mm)
    _same_graph(mm, again)
    check_equivalent(mm, again)
    # every class is a set of equivalent nodes of the original, and the classes partition it
    members = sorted(n for c in mm.states for n in c.members)
    assert members == list(_nodes(m))
    return mm


# ---- examples -----------------------------------------------------------------------

@pytest.mark.parametrize("name", SMALL)
def test_examples_minimise_to_an_equivalent_machine(name):
    _g, m = _example(name)
    mm = _check_all(m)
    assert mm.minimized and mm.sizes.before == size(m)
    assert mm.sizes.after == size(mm)
    hidden = _check_all(m, hide_monitors=True)
    assert not any(o.startswith("__") for o in hidden.outputs)
    assert len(hidden.states) <= len(mm.states)


@pytest.mark.parametrize("name", SMALL)
def test_minimisation_is_deterministic(name):
    a = minimize(_example(name)[1])
    b = minimize(_example(name)[1])
    assert a.states == b.states
    assert a.transitions == b.transitions


REDUNDANT = """
env r : bool
sys a : bool
sys b : 0..2
guarantee init !a & b = 0
# the output follows the input: the node's own input is only bookkeeping
guarantee always a' <-> r'
# two goals, both met at every step: the memory is only bookkeeping too
guarantee always eventually a | !a
guarantee always eventually b = 0
guarantee always b' = 0
"""


def test_redundant_states_are_merged():
    _g, m = _machine(REDUNDANT)
    # explicit: (r, a, goal) with a = r after the first step, two goals, plus the resets
    assert len(m.states) > 2
    mm = _check_all(m)
    # what is left: "a is false" and "a is true"
    assert len(mm.states) == 2
    assert sorted(s.values["a"] for s in mm.states) == [False, True]
    assert size_report(mm).startswith(f"explicit machine: {len(m.states)} states")
    for ts in mm.transitions:
        # every input leads to the node holding the copied value
        for t in ts:
            assert {d["r"] for d in t.inputs} == {mm.states[t.target].values["a"]}


def test_initial_nodes_merge_with_later_ones_and_keep_their_reset():
    _g, m = _machine(REDUNDANT)
    mm = minimize(m)
    resets = {tuple(d.items()) for s in mm.states for d in s.initial_inputs}
    assert resets == {(("r", False),), (("r", True),)}
    # the initial output is !a whatever r is, so both resets land in the "!a" node,
    # which later steps also reach
    (start,) = [n for n, s in enumerate(mm.states) if s.initial]
    assert mm.states[start].values["a"] is False and mm.to_networkx().in_degree(start) > 0


def test_forall_forall_resets_with_several_initial_nodes():
    # the robotics reading: every initial output is possible, so one input has
    # several initial nodes; the minimised machine keeps each reset choice
    spec = "env r : bool\nsys a : bool\nguarantee always eventually a\n"
    _g, m = _machine(spec, init="forall-forall")
    assert len([s for s in m.states if s.initial]) == 4
    mm = _check_all(m)
    per_input = {}
    for s in mm.states:
        for d in s.initial_inputs:
            per_input.setdefault(d["r"], set()).add(s.values["a"])
    assert per_input == {False: {False, True}, True: {False, True}}


# ---- the checker catches differences (tests of the test) -----------------------------

def _other_output(mm, node):
    """`mm` with the outputs of `node` replaced by those of a node that holds others."""
    other = next(w for w in mm.states if w.values != mm.states[node].values)
    return mm.with_states({node: dataclasses.replace(mm.states[node], values=dict(other.values))})


def _assert_distinguishes(a, b, exc):
    assert exc.trace, "no distinguishing trace"
    assert run(a, exc.trace) != run(b, exc.trace)


@pytest.mark.parametrize("name", SMALL)
def test_checker_rejects_mutants(name):
    _g, m = _example(name)
    mm = minimize(m)
    rejected = 0
    for n in list(_nodes(mm))[:6]:
        bad = _other_output(mm, n)
        with pytest.raises(MachinesDiffer) as e:
            check_equivalent(m, bad)
        _assert_distinguishes(m, bad, e.value)
        rejected += 1
    # redirect one move to a node with other outputs, or drop one move
    edges = [(u, t) for u, ts in enumerate(mm.transitions) for t in ts]
    for u, edge in edges[:6]:
        targets = [w for w, s in enumerate(mm.states) if s.values != mm.states[edge.target].values]
        # drop the move, or give its inputs to (the move to) another target
        moves = [t for t in mm.transitions[u] if t != edge]
        if targets:
            to = Transition(targets[0], edge.inputs)
            moves = ([to if t.target == to.target else t for t in moves]
                     if any(t.target == to.target for t in moves) else moves + [to])
        bad = mm.with_transitions({u: moves})
        with pytest.raises(MachinesDiffer) as e:
            check_equivalent(m, bad)
        _assert_distinguishes(m, bad, e.value)
        rejected += 1
    assert rejected >= 6


def test_checker_rejects_a_missing_reset():
    _g, m = _machine(REDUNDANT)
    mm = minimize(m)
    start = next(n for n, s in enumerate(mm.states) if s.initial)
    bad = mm.with_states({start: dataclasses.replace(
        mm.states[start], initial_inputs=mm.states[start].initial_inputs[:1])})
    with pytest.raises(MachinesDiffer, match="reset"):
        check_equivalent(m, bad)


def test_checker_rejects_a_differently_seeded_strategy_only_if_it_differs():
    spec = "env r : bool\nsys a, c : bool\nguarantee always eventually a | c\n"
    _g, m0 = _machine(spec, seed=0)
    _g, m7 = _machine(spec, seed=7)
    check_equivalent(m0, m0)
    if run(m0, [{"r": False}]) != run(m7, [{"r": False}]):
        with pytest.raises(MachinesDiffer):
            check_equivalent(m0, m7)


def test_bad_arguments():
    _g, m = _machine(REDUNDANT)
    with pytest.raises(ValueError, match="not an output"):
        minimize(m, hide=["r"])
    with pytest.raises(TypeError, match="not a strategy machine"):
        minimize(nx.DiGraph())
    with pytest.raises(ValueError, match="different outputs"):
        check_equivalent(m, minimize(m, hide=["b"]))


# ---- random specs ---------------------------------------------------------------------

def test_random_specs_minimise_to_equivalent_minimal_machines():
    seen = {"realizable": 0, "merged": 0}

    @settings(max_examples=60, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(specgen.specs(), st.sampled_from(["forall-exists", "forall-forall", "exists-exists"]),
           st.integers(0, 3))
    def check(text, init, seed):
        _g, m = _machine(text, init=init, seed=seed)
        if m is None:
            return
        seen["realizable"] += 1
        mm = _check_all(m)
        _check_all(m, hide_monitors=True)
        seen["merged"] += len(mm.states) < len(m.states)

    check()
    assert seen["realizable"] >= 15 and seen["merged"] >= 5, seen


# ---- the HSR controller (`-m slow`: compile, solve, extract, minimise, check) ---------

@pytest.fixture(scope="module")
def hsr():
    return _example("hsr_delivery.gr1")


@pytest.mark.slow
def test_hsr_minimisation(hsr):
    _g, m = hsr
    mm = minimize(m)
    before, after = size(m), size(mm)
    print(f"\nHSR: {size_report(mm)}")
    assert before.states > 10_000
    assert after.states < before.states // 5
    check_equivalent(m, mm)
    _same_graph(mm, minimize(mm))
