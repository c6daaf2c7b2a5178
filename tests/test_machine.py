"""The typed explicit machine (`specc.synth.machine.Machine`): both forms' fields,
frozen-ness, the networkx view, and verification under the machine's own reading."""
import dataclasses

import networkx as nx
import pytest

from specc.codegen.slugs_json import from_slugs_json, to_slugs_json
from specc.compiler import compile_text
from specc.synth import InitSemantics, Machine, solve, verify
from specc.synth.machine import Size, State, Transition, as_machine, breadth_first
from specc.synth.minimize import minimize
from specc.synth.strategy import explicit, extract

# the output copies the input; no initial condition, so the readings differ
COPY = "env r : bool\nsys a : bool\nguarantee always a' <-> r'\n"


def _machine(text=COPY, init="forall-exists"):
    g = compile_text(text)
    return g, explicit(extract(g, solve(g, init=init)))


def test_explicit_form():
    g, m = _machine()
    assert not m.minimized and m.init is InitSemantics.FORALL_EXISTS
    assert m.spec == g.spec.file
    assert (m.inputs, m.outputs, m.variables) == (("r",), ("a",), ("r", "a"))
    assert m.hidden == () and m.reset == () and m.sizes is None
    # every state assigns every variable; one goal (the memory), no members
    assert all(set(s.values) == {"r", "a"} and s.goals == (0,) == (s.goal,) and not s.members
               for s in m.states)
    # forall-exists: one initial state per initial input, numbered first
    assert [m.inputs_of(s.values) for s in m.states if s.initial] == [{"r": False}, {"r": True}]
    assert m.resets() == [({"r": False}, 0), ({"r": True}, 1)]
    for n, ts in enumerate(m.transitions):
        assert ts and all(t.inputs == () for t in ts)  # the target holds the inputs
        # on the next input r the controller answers a = r
        assert sorted((x["r"], m.states[v].values["a"]) for x, v in m.moves(n)) == \
            [(False, False), (True, True)]
    assert m.dead_ends == ()
    assert m.size == Size(len(m.states), sum(len(ts) for ts in m.transitions))


def test_minimised_form():
    g, m = _machine()
    mm = minimize(m)
    assert mm.minimized and mm.init is m.init and mm.spec == m.spec
    assert (mm.inputs, mm.outputs, mm.variables, mm.hidden) == (("r",), ("a",), ("r", "a"), ())
    # what is left: "a is false" and "a is true"; the classes partition the explicit states
    assert [s.values for s in mm.states] == [{"a": False}, {"a": True}]
    assert sorted(n for s in mm.states for n in s.members) == list(range(len(m.states)))
    # the initial output is free: each reset copies nothing yet, both land in a state
    assert sorted(x["r"] for s in mm.states for x in s.initial_inputs) == [False, True]
    assert [x for x, _n in mm.reset] == [{"r": False}, {"r": True}]
    for n, ts in enumerate(mm.transitions):
        for t in ts:  # an edge lists the inputs that take it: to the state holding a = r
            assert t.inputs and all(x["r"] == mm.states[t.target].values["a"] for x in t.inputs)
    assert mm.sizes.before == m.size and mm.sizes.after == mm.size
    assert mm.size.transitions == sum(len(t.inputs) for ts in mm.transitions for t in ts)
    assert mm.resets()[:1] == [mm.reset[0]]


def test_hidden_outputs_are_recorded():
    spec = "env r : bool\nsys a, b : bool\nguarantee always eventually a\n"
    _g, m = _machine(spec)
    mm = minimize(m, hide=["b"])
    assert mm.outputs == ("a",) and mm.hidden == ("b",) and mm.variables == ("r", "a")
    assert all(set(s.values) == {"a"} for s in mm.states)


def test_machines_are_frozen():
    _g, m = _machine()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.minimized = True
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.states[0].initial = False
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.transitions[0][0].target = 0
    assert isinstance(m.states, tuple) and all(isinstance(ts, tuple) for ts in m.transitions)
    # a variant is a new machine; the original is unchanged
    flipped = m.with_states({0: dataclasses.replace(m.states[0], initial=False)})
    dropped = m.with_transitions({0: ()})
    assert not flipped.states[0].initial and m.states[0].initial
    assert dropped.dead_ends == (0,) and m.dead_ends == ()
    with pytest.raises(ValueError, match="not a state"):
        m.with_transitions({0: [Transition(len(m.states))]})


def test_networkx_view():
    _g, m = _machine()
    g = m.to_networkx()
    assert isinstance(g, nx.DiGraph) and g is m.to_networkx()
    assert list(g.nodes) == list(range(len(m.states)))
    assert sorted(g.edges) == sorted((u, v) for u in g for v in m.successors(u))
    starts = [n for n, s in enumerate(m.states) if s.initial]  # the machine is what they reach
    assert set(starts).union(*(nx.descendants(g, n) for n in starts)) == set(g)
    with pytest.raises(nx.NetworkXError):
        g.add_edge(0, 0)  # frozen: the view cannot drift from the machine


def test_check_uses_the_machines_own_reading():
    spec = "env x : bool\nsys y : bool\nguarantee always eventually y\n"
    g, every = _machine(spec, init="forall-forall")
    assert every.init is InitSemantics.FORALL_FORALL
    assert len([s for s in every.states if s.initial]) == 4  # every initial state
    assert verify.check(every, game=g).init_semantics is InitSemantics.FORALL_FORALL
    small = minimize(every, hide_monitors=True)
    assert verify.check(small, game=g).init_semantics is InitSemantics.FORALL_FORALL
    # a forall-exists machine starts in one state per input: right for its own
    # reading, wrong for forall-forall, which must then be asked for
    g2, one = _machine(spec, init="forall-exists")
    assert verify.check(one, game=g2).passed
    with pytest.raises(verify.VerificationError, match="initial"):
        verify.check(one, game=g2, init="forall-forall")


def test_a_machine_that_does_not_know_its_reading_needs_one():
    g, m = _machine()
    back = from_slugs_json(to_slugs_json(m, g), g)
    assert back.init is None and back.states == m.states
    with pytest.raises(TypeError, match="init="):
        verify.check(back, game=g)
    assert verify.check(back, game=g, init="forall-exists").passed
    assert from_slugs_json(to_slugs_json(m, g), g, init="forall-exists").init is m.init


def test_not_a_machine():
    with pytest.raises(TypeError, match="not a strategy machine"):
        as_machine(nx.DiGraph())
    g, m = _machine()
    unknown = from_slugs_json(to_slugs_json(m, g))  # without the game: no inputs, outputs
    with pytest.raises(TypeError, match="inputs and outputs are unknown"):
        minimize(unknown)
    assert as_machine(m) is m and isinstance(m, Machine) and isinstance(m.states[0], State)


def test_breadth_first_numbering():
    succ = {"a": ["c", "b"], "b": ["d", "a"], "c": ["d"], "d": [], "e": ["a"]}
    assert breadth_first(["a"], succ.__getitem__) == {"a": 0, "c": 1, "b": 2, "d": 3}
    assert list(breadth_first(["e", "d"], succ.__getitem__)) == ["e", "d", "a", "c", "b"]
