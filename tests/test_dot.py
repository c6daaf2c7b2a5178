"""DOT pictures of strategies: deterministic, labelled in spec names, summaries, rendering."""
import re
import shutil

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from specc import SpeccError
from specc.compiler import compile_text
from specc.codegen import dot as dotmod
from specc.codegen.dot import GraphvizNotFound, render, to_dot
from specc.synth import solve
from specc.synth.machine import value_order
from specc.synth.minimize import minimize
from specc.synth.strategy import explicit, extract

from conftest import SMALL, compile_example

HAVE_DOT = shutil.which("dot") is not None


def _example(name):
    g = compile_example(name)
    return g, explicit(extract(g, solve(g)))


@pytest.mark.parametrize("name", SMALL)
def test_deterministic(name):
    g1, m1 = _example(name)
    g2, m2 = _example(name)
    assert to_dot(m1, g1) == to_dot(m2, g2)
    assert to_dot(minimize(m1), g1) == to_dot(minimize(m2), g2)
    assert to_dot(m1, g1, max_nodes=5) == to_dot(m2, g2, max_nodes=5)


def test_labels_are_in_spec_names():
    g, m = _example("arbiter.gr1")
    src = to_dot(m, g)
    assert src.startswith("// specc ")
    assert "arbiter.gr1 (sha256 " in src.splitlines()[0] and "N=3" in src.splitlines()[0]
    # every move is labelled inputs / outputs, Booleans as x or !x
    assert 'reset -> 0 [label="!r[1] !r[2] !r[3] / !g[1] !g[2] !g[3]"]' in src
    edges = [line for line in src.splitlines() if "->" in line and not line.strip().startswith("reset")]
    assert len(edges) == m.size.transitions
    assert all(" / " in e for e in edges)
    assert "__" not in src  # monitor variables stay out of the labels ...
    assert "__" in to_dot(m, g, show_monitors=True)  # ... unless asked for


def test_minimised_edges_list_their_inputs_as_exact_cubes():
    spec = """
    env r : bool
    env n : 0..3
    sys a : bool
    guarantee always a' <-> (r' & n' >= 2)
    """
    g = compile_text(spec)
    m = explicit(extract(g, solve(g)))
    mm = minimize(m)
    src = to_dot(mm, g)
    # to "a": r and n in 2..3; to "!a": the rest, as two disjoint cubes (one per line;
    # a variable any value is allowed for is left out)
    assert 'label="r n∈2..3 / a"' in src
    assert 'label="!r n∈2..3\\nn∈0..1 / !a"' in src


@settings(max_examples=200, derandomize=True, database=None, deadline=None)
@given(st.sets(st.tuples(st.booleans(), st.integers(0, 3), st.sampled_from("abc")), min_size=1))
def test_cubes_cover_exactly(keys):
    class V:  # the three variables' shape, as _cubes sees it
        def __init__(self, name, size):
            self.name, self.size = name, size
    variables = [V("p", 2), V("n", 4), V("e", 3)]
    cubes = dotmod._cubes(variables, sorted(keys, key=value_order))
    covered = []
    for c in cubes:
        covered += [(p, n, e) for p in c[0] for n in c[1] for e in c[2]]
    assert sorted(covered, key=value_order) == sorted(keys, key=value_order)  # disjoint, exact


def test_large_machines_are_summarised():
    g, m = _example("arbiter.gr1")
    src = to_dot(m, g, max_nodes=20)
    assert f"machine of {len(m.states)} nodes, grouped by" in src
    # one box per group, and the counts add up
    counts = re.findall(r'^\tg\d+ \[label="[^"]*\\n(\d+) nodes?"', src, re.M)
    assert counts and sum(map(int, counts)) == len(m.states)
    moves = sum(int(line.split('label="')[1].split()[0]) for line in src.split("\n")
                if "->" in line and "move" in line)
    assert moves == m.size.transitions


def test_group_by_a_chosen_variable():
    g, m = _example("grid_robot.gr1")
    src = to_dot(m, g, group_by="door")
    assert "grouped by door" in src and "door=open" in src and "door=closed" in src
    with pytest.raises(ValueError, match="cannot group by `nope`.*choose one of: door, pos"):
        to_dot(m, g, group_by="nope")
    # a minimised node has no inputs: group by an output
    with pytest.raises(ValueError, match="not an output"):
        to_dot(minimize(m), g, group_by="door")
    assert "grouped by pos" in to_dot(minimize(m), g, group_by="pos")


@pytest.mark.skipif(not HAVE_DOT, reason="the Graphviz `dot` program is not installed")
def test_renders_with_dot():
    # (dot's layout time grows fast with labelled edges: the arbiter's 288 take it
    # 10-20 s, so the full drawings here are of the 27-node grid robot)
    g, m = _example("grid_robot.gr1")
    for src in (to_dot(m, g), to_dot(minimize(m), g), to_dot(m, g, max_nodes=3)):
        svg = render(src, "svg")
        assert b"<svg" in svg and b"</svg>" in svg
    assert render(to_dot(m, g), "png").startswith(b"\x89PNG")
    assert render(to_dot(m, g), "svg") == render(to_dot(m, g), "svg")


@pytest.mark.skipif(not HAVE_DOT, reason="the Graphviz `dot` program is not installed")
@pytest.mark.parametrize("name", ["arbiter.gr1", "until.gr1"])
def test_summaries_render_with_dot(name):
    g, m = _example(name)
    assert b"<svg" in render(to_dot(m, g, max_nodes=10), "svg")


def test_render_without_dot_says_how_to_fix(monkeypatch):
    monkeypatch.setattr(dotmod.shutil, "which", lambda _name: None)
    with pytest.raises(GraphvizNotFound, match="apt-get install graphviz") as e:
        render("digraph {}", "svg")
    assert isinstance(e.value, SpeccError)


def test_render_rejects_unknown_formats():
    with pytest.raises(ValueError, match="formats: svg, png, pdf"):
        render("digraph {}", "gif")


@pytest.mark.slow
def test_hsr_summary_renders():
    g, m = _example("hsr_delivery.gr1")
    src = to_dot(m, g)
    assert "grouped by" in src and src.count("->") < 2000
    mm = minimize(m)
    src_min = to_dot(mm, g)
    assert "minimised machine of" in src_min
    if HAVE_DOT:
        assert b"<svg" in render(src_min, "svg")
