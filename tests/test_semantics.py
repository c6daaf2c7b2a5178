"""The four initial-condition readings, on specs where they disagree (docs/semantics.md)."""
import pytest

from specc.compiler import BACKENDS, compile_text
from specc.synth import ALIASES, DEFAULT_INIT, SEMANTICS, InitSemantics, solve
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


@pytest.mark.parametrize("backend", list(BACKENDS))
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_readings(name, backend):
    game = compile_text(globals()[name], backend=backend)
    got = tuple(solve(game, init=sem).realizable for sem in SEMANTICS)
    assert got == EXPECTED[name]


def test_aliases():
    assert InitSemantics.parse("robotics") == "forall-forall"
    assert InitSemantics.parse("slugs") == "forall-exists"
    with pytest.raises(SpeccUsageError, match="unknown initial-condition semantics"):
        InitSemantics.parse("sometimes")


def test_parse_names_aliases_and_the_enum():
    for name in SEMANTICS:
        assert InitSemantics.parse(name) is InitSemantics(name)
    assert InitSemantics.parse("robotics") is InitSemantics.FORALL_FORALL
    assert InitSemantics.parse("slugs") is InitSemantics.FORALL_EXISTS is DEFAULT_INIT
    for sem in InitSemantics:
        assert InitSemantics.parse(sem) is sem
    assert set(ALIASES.values()) <= set(SEMANTICS)


def test_parse_unknown_name_lists_every_choice():
    with pytest.raises(SpeccUsageError) as info:
        InitSemantics.parse("forall")
    e = info.value
    assert e.kind == "usage error"
    assert e.message == ("unknown initial-condition semantics 'forall'; choose one of: "
                         "forall-exists, forall-forall, exists-forall, exists-exists, "
                         "robotics, slugs")
    with pytest.raises(SpeccUsageError, match="unknown initial-condition semantics 'FORALL-EXISTS'"):
        InitSemantics.parse("FORALL-EXISTS")  # names are case-sensitive, as on the CLI


def test_readings_as_quantifier_structures():
    # (env_universal, sys_universal, sys_first): forall x / forall y / exists y before x
    got = {sem: (sem.env_universal, sem.sys_universal, sem.sys_first) for sem in InitSemantics}
    assert got == {"forall-exists": (True, False, False), "forall-forall": (True, True, False),
                   "exists-forall": (True, False, True), "exists-exists": (False, False, False)}
    assert all(sem.text and str(sem) == sem.value for sem in InitSemantics)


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
