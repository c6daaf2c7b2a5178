"""Minimisation of explicit strategies: same behaviour, never larger, idempotent, minimal."""
import pathlib

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import specgen
from specc.compiler import compile_text
from specc.synth import solve
from specc.synth.minimize import MachinesDiffer, check_equivalent, minimize, size, size_report
from specc.synth.strategy import explicit, extract

ROOT = pathlib.Path(__file__).resolve().parent.parent
SMALL = ["arbiter.gr1", "grid_robot.gr1", "until.gr1"]


def _machine(text, *, seed=0, init="forall-exists", file="<input>"):
    g = compile_text(text, file)
    sol = solve(g, init=init)
    if not sol.realizable:
        return g, None
    return g, explicit(extract(g, sol, seed=seed))


def _example(name):
    path = ROOT / "examples" / name
    return _machine(path.read_text(), file=str(path))


# ---- an independent reference: a simulator and Moore's naive refinement -------------

def _key(values: dict, names) -> tuple:
    return tuple(values[n] for n in names)


def _moves(m, n):
    """{input key: successor} of node n, read directly off the graph."""
    inputs = m.graph["inputs"]
    if m.graph.get("minimized"):
        return {_key(d, inputs): v for v in m.successors(n) for d in m.edges[n, v]["inputs"]}
    return {_key(m.nodes[v]["state"], inputs): v for v in m.successors(n)}


def _resets(m):
    inputs = m.graph["inputs"]
    out = []
    for n in sorted(m):
        if m.graph.get("minimized"):
            out += [(_key(d, inputs), n) for d in m.nodes[n]["initial_inputs"]]
        elif m.nodes[n]["initial"]:
            out.append((_key(m.nodes[n]["state"], inputs), n))
    return out


def run(m, trace, outputs=None):
    """The answers of `m` to reset(trace[0]), step(trace[1]), ...; None once refused."""
    outputs = outputs or m.graph["outputs"]
    inputs = m.graph["inputs"]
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
        answers.append(_key(m.nodes[node]["state"], outputs))
    return answers


def moore_classes(m, outputs=None) -> int:
    """The number of classes of the coarsest stable partition, by Moore's naive rounds."""
    outputs = outputs or m.graph["outputs"]
    cls = {n: (_key(m.nodes[n]["state"], outputs), frozenset(_moves(m, n))) for n in m}
    while True:
        sig = {n: (cls[n], frozenset((a, cls[v]) for a, v in _moves(m, n).items())) for n in m}
        if len(set(sig.values())) == len(set(cls.values())):
            return len(set(cls.values()))
        cls = sig


def _same_graph(a, b):
    assert [a.nodes[n]["state"] for n in a] == [b.nodes[n]["state"] for n in b]
    assert [a.nodes[n]["initial_inputs"] for n in a] == [b.nodes[n]["initial_inputs"] for n in b]
    assert [a.nodes[n]["goals"] for n in a] == [b.nodes[n]["goals"] for n in b]
    assert sorted(a.edges(data="inputs")) == sorted(b.edges(data="inputs"))


def _check_all(m, **kw):
    mm = minimize(m, **kw)
    outs = mm.graph["outputs"]
    check_equivalent(m, mm, outputs=outs)
    assert size(mm)["states"] <= size(m)["states"]
    assert size(mm)["transitions"] <= size(m)["transitions"]
    assert mm.number_of_nodes() == moore_classes(m, outs), "not the coarsest partition"
    again = minimize(mm)
    _same_graph(mm, again)
    check_equivalent(mm, again)
    # every class is a set of equivalent nodes of the original, and the classes partition it
    members = sorted(n for c in mm for n in mm.nodes[c]["members"])
    assert members == sorted(m)
    return mm


# ---- examples -----------------------------------------------------------------------

@pytest.mark.parametrize("name", SMALL)
def test_examples_minimise_to_an_equivalent_machine(name):
    _g, m = _example(name)
    mm = _check_all(m)
    assert mm.graph["minimized"] and mm.graph["sizes"]["before"] == size(m)
    assert mm.graph["sizes"]["after"] == size(mm)
    hidden = _check_all(m, hide_monitors=True)
    assert not any(o.startswith("__") for o in hidden.graph["outputs"])
    assert hidden.number_of_nodes() <= mm.number_of_nodes()


@pytest.mark.parametrize("name", SMALL)
def test_minimisation_is_deterministic(name):
    a = minimize(_example(name)[1])
    b = minimize(_example(name)[1])
    assert list(a.nodes(data=True)) == list(b.nodes(data=True))
    assert list(a.edges(data=True)) == list(b.edges(data=True))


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
    assert m.number_of_nodes() > 2
    mm = _check_all(m)
    # what is left: "a is false" and "a is true"
    assert mm.number_of_nodes() == 2
    assert sorted(mm.nodes[n]["state"]["a"] for n in mm) == [False, True]
    assert size_report(mm).startswith(f"explicit machine: {m.number_of_nodes()} states")
    for n in mm:
        # every input leads to the node holding the copied value
        for v in mm.successors(n):
            assert {d["r"] for d in mm.edges[n, v]["inputs"]} == {mm.nodes[v]["state"]["a"]}


def test_initial_nodes_merge_with_later_ones_and_keep_their_reset():
    _g, m = _machine(REDUNDANT)
    mm = minimize(m)
    resets = {tuple(d.items()) for n in mm for d in mm.nodes[n]["initial_inputs"]}
    assert resets == {(("r", False),), (("r", True),)}
    # the initial output is !a whatever r is, so both resets land in the "!a" node,
    # which later steps also reach
    (start,) = [n for n in mm if mm.nodes[n]["initial"]]
    assert mm.nodes[start]["state"]["a"] is False and mm.in_degree(start) > 0


def test_forall_forall_resets_with_several_initial_nodes():
    # the robotics reading: every initial output is possible, so one input has
    # several initial nodes; the minimised machine keeps each reset choice
    spec = "env r : bool\nsys a : bool\nguarantee always eventually a\n"
    _g, m = _machine(spec, init="forall-forall")
    assert len([n for n in m if m.nodes[n]["initial"]]) == 4
    mm = _check_all(m)
    per_input = {}
    for n in mm:
        for d in mm.nodes[n]["initial_inputs"]:
            per_input.setdefault(d["r"], set()).add(mm.nodes[n]["state"]["a"])
    assert per_input == {False: {False, True}, True: {False, True}}


# ---- the checker catches differences (tests of the test) -----------------------------

def _other_output(mm, node):
    """`mm` with the outputs of `node` replaced by those of a node that holds others."""
    out = mm.copy()
    other = next(w for w in mm if mm.nodes[w]["state"] != mm.nodes[node]["state"])
    out.nodes[node]["state"] = dict(mm.nodes[other]["state"])
    return out


def _assert_distinguishes(a, b, exc):
    assert exc.trace, "no distinguishing trace"
    assert run(a, exc.trace) != run(b, exc.trace)


@pytest.mark.parametrize("name", SMALL)
def test_checker_rejects_mutants(name):
    _g, m = _example(name)
    mm = minimize(m)
    rejected = 0
    for n in list(mm)[:6]:
        bad = _other_output(mm, n)
        with pytest.raises(MachinesDiffer) as e:
            check_equivalent(m, bad)
        _assert_distinguishes(m, bad, e.value)
        rejected += 1
    # redirect one move to a node with other outputs, or drop one move
    for u, v, d in list(mm.edges(data=True))[:6]:
        bad = mm.copy()
        bad.remove_edge(u, v)
        targets = [w for w in mm if mm.nodes[w]["state"] != mm.nodes[v]["state"]]
        if targets:
            bad.add_edge(u, targets[0], inputs=d["inputs"])
        with pytest.raises(MachinesDiffer) as e:
            check_equivalent(m, bad)
        _assert_distinguishes(m, bad, e.value)
        rejected += 1
    assert rejected >= 6


def test_checker_rejects_a_missing_reset():
    _g, m = _machine(REDUNDANT)
    mm = minimize(m)
    bad = mm.copy()
    start = next(n for n in bad if bad.nodes[n]["initial"])
    bad.nodes[start]["initial_inputs"] = bad.nodes[start]["initial_inputs"][:1]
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
        seen["merged"] += mm.number_of_nodes() < m.number_of_nodes()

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
    assert before["states"] > 10_000
    assert after["states"] < before["states"] // 5
    check_equivalent(m, mm)
    _same_graph(mm, minimize(mm))
