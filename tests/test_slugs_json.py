"""The Slugs explicit-strategy JSON: Slugs' layout and bit names, rank = goal, round trips."""
import dataclasses
import json
import re

import pytest
from hypothesis import HealthCheck, given, settings

import specgen
from specc.compiler import compile_text
from specc.codegen.slugs_json import from_slugs_json, slugs_bit_names, to_slugs_json
from specc.synth import solve
from specc.synth.minimize import check_equivalent, minimize
from specc.synth.strategy import explicit, extract

from conftest import SMALL, compile_example

# declared out of order on purpose: Slugs lists inputs first, then outputs
CYCLE = """
sys c : {red, green, blue}
env r : bool
sys y : 0..2
env n : 1..3
sys k : 4..4
guarantee init y = 0 & c = red
guarantee always (y = 2 -> y' = 0) & (y != 2 -> y' = y + 1)
guarantee always (y' = 1 -> c' = green) & (y' != 1 -> c' = red)
guarantee first: always eventually y = 1
guarantee second: always eventually y = 2
"""


def _machine(g):
    return g, explicit(extract(g, solve(g)))


def _example(name):
    return _machine(compile_example(name))


@pytest.fixture(scope="module")
def cycle():
    return _machine(compile_text(CYCLE))


def test_variables_are_slugs_bit_names_inputs_first(cycle):
    g, m = cycle
    doc = json.loads(to_slugs_json(m, g))
    # r: a Boolean keeps its name; n : 1..3 takes two bits holding n - 1, the first
    # carrying the range; enumerations are integers over their value indices; k : 4..4
    # has one value and no bit (as in Slugs' compiler.py)
    assert doc["variables"] == ["r", "n@0.1.3", "n@1", "c@0.0.2", "c@1", "y@0.0.2", "y@1"]
    assert slugs_bit_names(g.var("k")) == []


def test_layout_is_slugs(cycle):
    g, m = cycle
    text = to_slugs_json(m, g)
    doc = json.loads(text)
    assert set(doc) == {"version", "slugs", "specc", "variables", "nodes"}
    assert doc["version"] == 0 and doc["slugs"] == "0.0.1"
    assert text.startswith('{"version": 0,\n "slugs": "0.0.1",\n')
    assert text.endswith("\n\n}}\n")
    assert list(doc["nodes"]) == [str(i) for i in range(len(m.states))]
    for sid, node in doc["nodes"].items():
        assert list(node) == ["rank", "state", "trans"]
        assert len(node["state"]) == len(doc["variables"])
        assert set(node["state"]) <= {0, 1}
        assert all(isinstance(t, int) and str(t) in doc["nodes"] for t in node["trans"])
    # Slugs' own whitespace, node by node
    blocks = re.findall(r'"(\d+)": \{\n\t"rank": \d+,\n\t"state": \[[01, ]*\],\n\t"trans": \[[\d, ]*\]\n\}',
                        text)
    assert blocks == list(doc["nodes"])
    meta = doc["specc"]
    assert set(meta) == {"version", "spec", "sha256", "consts", "initial"}
    assert meta["initial"] == [n for n, s in enumerate(m.states) if s.initial]
    assert re.fullmatch(r"[0-9a-f]{64}", meta["sha256"])


def test_states_and_ranks_by_hand(cycle):
    g, m = cycle
    doc = json.loads(to_slugs_json(m, g))
    names = doc["variables"]
    for sid, node in doc["nodes"].items():
        bits = dict(zip(names, node["state"]))
        state = m.states[int(sid)].values
        assert bits["r"] == int(state["r"])
        assert bits["n@0.1.3"] + 2 * bits["n@1"] == state["n"] - 1
        assert bits["c@0.0.2"] + 2 * bits["c@1"] == ["red", "green", "blue"].index(state["c"])
        assert bits["y@0.0.2"] + 2 * bits["y@1"] == state["y"]
        # rank is the goal pursued from the node (Slugs' `current.second`): goal 0 is
        # y = 1; it is met on the step from y = 1, whose target (y = 2) pursues goal 1,
        # met on the step from y = 2 back to y = 0
        assert node["rank"] == (1 if state["y"] == 2 else 0) == m.states[int(sid)].goal
        assert node["trans"] == sorted(m.successors(int(sid)))
    # the initial nodes come first, as in Slugs
    assert doc["specc"]["initial"] == list(range(len(doc["specc"]["initial"])))


@pytest.mark.parametrize("name", SMALL)
def test_round_trip(name):
    g, m = _example(name)
    text = to_slugs_json(m, g)
    back = from_slugs_json(text, g)
    assert len(back.states) == len(m.states)
    for b, s in zip(back.states, m.states):
        assert b.values == s.values
        assert b.goal == s.goal  # the rank
        assert b.initial == s.initial
    assert sorted(back.to_networkx().edges) == sorted(m.to_networkx().edges)
    assert back.inputs == m.inputs
    assert back.outputs == m.outputs
    check_equivalent(m, back)
    assert to_slugs_json(m, g) == text, "not deterministic"


def test_reader_without_the_game_gives_slugs_integers(cycle):
    g, m = cycle
    back = from_slugs_json(to_slugs_json(m, g))
    for b, s in zip(back.states, m.states, strict=True):
        st = b.values
        assert set(st) == {"r", "n", "c", "y"}  # k has no bit
        assert st["c"] == ["red", "green", "blue"].index(s.values["c"])
        assert st["n"] == s.values["n"] and st["r"] is s.values["r"]


@pytest.mark.parametrize("name", SMALL)
def test_minimised_machines_are_written_unfolded_and_equivalent(name):
    g, m = _example(name)
    for mm in (minimize(m), minimize(m, hide_monitors=True)):
        back = from_slugs_json(to_slugs_json(mm, g), g)
        assert list(back.outputs) == list(mm.outputs)
        check_equivalent(m, back, outputs=list(mm.outputs))
        check_equivalent(mm, back)


def test_random_specs_round_trip():
    count = {"n": 0}

    @settings(max_examples=30, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(specgen.specs())
    def check(text):
        g = compile_text(text)
        sol = solve(g)
        if not sol.realizable:
            return
        m = explicit(extract(g, sol))
        back = from_slugs_json(to_slugs_json(m, g), g)
        for b, s in zip(back.states, m.states, strict=True):
            assert b.values == s.values
        check_equivalent(m, back)
        count["n"] += 1

    check()
    assert count["n"] >= 10


def test_reads_a_slugs_file_without_specc_key():
    text = """{"version": 0,
 "slugs": "0.0.1",

 "variables": ["a", "x@0.2.5", "x@1", "b"],

 "nodes": {
"0": {
\t"rank": 0,
\t"state": [1, 1, 1, 0],
\t"trans": [1]
},

"1": {
\t"rank": 1,
\t"state": [0, 0, 0, 1],
\t"trans": [0, 1]
}

}}
"""
    g = from_slugs_json(text)
    assert g.states[0].values == {"a": True, "x": 5, "b": False}
    assert g.states[1].values == {"a": False, "x": 2, "b": True}
    assert g.states[1].goal == 1 and not g.states[0].initial  # goal: the rank
    assert sorted(g.to_networkx().edges) == [(0, 1), (1, 0), (1, 1)]


@pytest.mark.parametrize("doc, message", [
    ({"variables": []}, "no 'nodes'"),
    ({"variables": ["x@1"], "nodes": {}}, "before x@0"),
    ({"variables": ["x@0.1"], "nodes": {}}, "bad Slugs bit name"),
    ({"variables": ["a"], "nodes": {"0": {"rank": 0, "state": [], "trans": []}}}, "0 bits"),
    ({"variables": ["a"], "nodes": {"0": {"rank": 0, "state": [1], "trans": [3]}}}, "not a node"),
])
def test_reader_errors(doc, message):
    with pytest.raises(ValueError, match=message):
        from_slugs_json(json.dumps(doc))


def test_writer_rejects_what_is_not_a_machine(cycle):
    import networkx as nx
    g, m = cycle
    with pytest.raises(TypeError, match="not a strategy machine"):
        to_slugs_json(nx.DiGraph(), g)
    bad = m.with_states({0: dataclasses.replace(m.states[0], values={**m.states[0].values,
                                                                    "y": 7})})
    with pytest.raises(ValueError, match="outside its type"):
        to_slugs_json(bad, g)


@pytest.mark.slow
def test_hsr_json():
    g, m = _example("hsr_delivery.gr1")
    text = to_slugs_json(m, g)
    doc = json.loads(text)
    assert len(doc["nodes"]) == len(m.states)
    assert doc["variables"][:4] == ["O[2]", "O[3]", "BL@0.0.30", "BL@1"]
    mm = minimize(m)
    unfolded = json.loads(to_slugs_json(mm, g))
    print(f"\nHSR Slugs JSON: {len(doc['nodes'])} nodes; of the minimised machine "
          f"({len(mm.states)} classes): {len(unfolded['nodes'])} nodes")
    check_equivalent(m, from_slugs_json(to_slugs_json(mm, g), g))
