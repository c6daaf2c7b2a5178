"""The four initial-condition readings, on specs where they disagree (docs/semantics.md)."""
import pytest

from specc.compiler import compile_text
from specc.synth import SEMANTICS, canonical_semantics, solve
from specc.lang import SpeccUsageError

# y once false stays false, and must be true infinitely often: winning iff y starts true.
STICKY = """
sys y : bool
guarantee always !y -> !y'
guarantee always eventually y
"""
# the system must copy the initial input
COPY = """
env x : bool
sys y : bool
guarantee init y <-> x
"""
# no initial output works when x is true
PARTIAL = """
env x : bool
sys y : bool
guarantee init !x
"""
# the environment's initial condition is unsatisfiable
NO_ENV_INIT = """
env x : bool
sys y : bool
assume init x & !x
guarantee always false
"""

EXPECTED = {
    # spec:        forall-exists, forall-forall, exists-forall, exists-exists
    "STICKY": (True, False, True, True),
    "COPY": (True, True, False, True),
    "PARTIAL": (False, True, False, True),  # only x = 0 states are initial under forall-forall
    "NO_ENV_INIT": (True, True, True, False),
}


@pytest.mark.parametrize("backend", ["cudd", "autoref"])
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_readings(name, backend):
    game = compile_text(globals()[name], backend=backend)
    got = tuple(solve(game, init=sem).realizable for sem in SEMANTICS)
    assert got == EXPECTED[name]


def test_aliases():
    assert canonical_semantics("robotics") == "forall-forall"
    assert canonical_semantics("slugs") == "forall-exists"
    with pytest.raises(SpeccUsageError, match="unknown initial-condition semantics"):
        canonical_semantics("sometimes")


def test_witness_names_the_failing_input():
    sol = solve(compile_text(PARTIAL))
    assert not sol.realizable
    assert sol.witness == {"x": True}


def test_env_deadlock_releases_the_system():
    # from x = 1 the environment has no legal move, so the system wins there
    spec = """
    env x : bool
    sys y : bool
    assume always x -> false
    guarantee always eventually y & !y
    """
    game = compile_text(spec)
    sol = solve(game)
    assert sol.winning == game.encode({"x": True}) & game.dom
    assert not sol.realizable  # x = 0 is a legal initial input, and from it the system loses
    game2 = compile_text(spec + "assume init x\n")
    assert solve(game2).realizable


def test_early_stop_gives_the_same_verdict():
    for text in (STICKY, COPY, PARTIAL):
        g = compile_text(text)
        for sem in SEMANTICS:
            a = solve(g, init=sem, early_stop=True)
            b = solve(g, init=sem, early_stop=False)
            assert a.realizable == b.realizable
            assert b.complete
