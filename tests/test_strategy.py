"""Strategy extraction: determinism, totality on legal inputs, and closed-loop safety."""
import networkx as nx
import pytest

from specc.compiler import compile_text
from specc.synth import solve
from specc.synth.strategy import explicit, extract

from conftest import RING, SMALL, compile_example


def _machine(name, seed=0):
    g = compile_example(name)
    sol = solve(g)
    return g, explicit(extract(g, sol, seed=seed))


@pytest.mark.parametrize("name", SMALL)
def test_every_legal_input_has_exactly_one_move(name):
    g, m = _machine(name)
    b = g.bdd
    inputs = [v.name for v in g.variables if v.owner == "env"]
    for n, st in enumerate(m.states):
        here = g.encode(st.values)
        legal = b.exist(g.yp, b.exist(g.x + g.y, here & g.rho_env))  # next inputs allowed
        seen = set()
        for s in m.successors(n):
            nxt = m.states[s].values
            key = tuple(nxt[v] for v in inputs)
            assert key not in seen, "two moves for the same input"
            seen.add(key)
            step = here & g.encode(nxt, primed=True)
            assert (step & g.rho_env) != b.false
            assert (step & g.rho_sys) != b.false, "the controller broke a guarantee"
            assert (g.encode(nxt) & solve(g).winning) != b.false
        assert len(seen) == b.count(legal, g.xp)


@pytest.mark.parametrize("name", SMALL)
def test_extraction_is_deterministic(name):
    _, a = _machine(name)
    _, b = _machine(name)
    assert a.states == b.states
    assert sorted(a.to_networkx().edges) == sorted(b.to_networkx().edges)


def test_seed_changes_choices_not_correctness():
    spec = """
    env r : bool
    sys a, c : bool
    guarantee always eventually a | c
    """
    g0, m0 = _machine_text(spec, 0)
    g1, m1 = _machine_text(spec, 7)
    for m in (m0, m1):
        assert not m.dead_ends
        assert all(len(ts) == 2 for ts in m.transitions)


def _machine_text(text, seed):
    g = compile_text(text)
    return g, explicit(extract(g, solve(g), seed=seed))


def test_goals_recur_on_every_cycle_of_a_simple_spec():
    # with no env goals, every cycle of the closed loop must pass through both goals
    g, m = _machine_text(RING, 0)
    for cyc in nx.simple_cycles(m.to_networkx()):
        values = {m.states[n].values["pos"] for n in cyc}
        assert {0, 3} <= values


def test_unrealizable_has_no_strategy():
    g = compile_text("sys y : bool\nguarantee always y & !y'\n")
    with pytest.raises(ValueError, match="unrealizable"):
        extract(g, solve(g))
