"""Differential tests: the BDD engine against an explicit-state oracle.

`oracle.py` solves the GR(1) game of a classified spec on explicit states, by a
reduction to a three-priority parity game and Zielonka's algorithm; `specgen.py`
draws small random specs.  For each generated spec and each BDD backend the
winning region (decoded to spec-level states) and the realizability under all
four initial-condition readings must agree with the oracle, whatever the
solver options.  The oracle itself is checked on hand-written specs with known
answers, and the comparison is checked to catch deliberately broken games.
"""
from __future__ import annotations

import functools

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings

import oracle
import specgen
from specc.compiler import BACKENDS, build_game, classify, elaborate, ir
from specc.lang import parse
from specc.synth import SEMANTICS, solve
import importlib

from specc.synth import gr1

cpre_module = importlib.import_module("specc.synth.cpre")  # the package exports `cpre`
from specc.synth.gr1 import Engine

# hypothesis draws some specs twice; this many examples give >= 300 distinct ones
EXAMPLES = 400
MIN_DISTINCT = 300
# solver options that must not change the winning region
VARIANTS = ({"recycle": True}, {"partitioned": False}, {"keep_iterates": False},
            {"engine": "baseline"}, {"engine": "baseline", "recycle": False},
            *({"engine": Engine(**{switch: False})}
              for switch in ("fused", "lazy_iterates", "gauss_seidel", "x_from_z", "swap_prime",
                             "early_y", "skip_stable", "shared_image", "env_in_image",
                             "join_sparse", "spread_shapes", "unread", "tight_sifting",
                             "y_within_step")))

assert tuple(oracle.SEMANTICS) == tuple(SEMANTICS)


@pytest.fixture(autouse=True, scope="module")
def _shared_image_always():
    """The default engine shares the system's image from three environment goals on
    (synth/gr1.py); random specs have fewer, so here it shares from one, and the
    `shared_image` variant checks the other way.  (Module scope: hypothesis refuses
    function-scoped fixtures such as monkeypatch.)"""
    before = gr1._SHARED_FROM
    gr1._SHARED_FROM = 1
    yield
    gr1._SHARED_FROM = before


@pytest.fixture(autouse=True, scope="module")
def _env_in_image_always():
    """Likewise the image with rho_e in the clusters (`env_in_image`): the default
    engine takes it where the probe finds it smaller; here it always does, once the
    probe chooses, and the `env_in_image` variant checks the image without it."""
    choose = cpre_module.ControllablePre._choose
    cpre_module.ControllablePre._choose = lambda self, _with_env: choose(self, True)
    yield
    cpre_module.ControllablePre._choose = choose


def gr1_of(text: str):
    return classify(elaborate(parse(text)))


def engine_region(game, sol) -> set:
    """The BDD winning region as a set of spec-level states (tuples in variable order)."""
    out = set()
    for bits in game.bdd.pick_iter(sol.winning, game.x + game.y):
        values = game.decode(bits)
        if None in values.values():
            raise AssertionError(f"the winning region contains a code outside the domain: {values}")
        out.add(tuple(values[v.name] for v in game.variables))
    return out


def _show(expected: oracle.OracleSolution, states) -> str:
    return "; ".join(str(expected.as_dict(s)) for s in sorted(states, key=repr)[:4])


def _check_witness(expected: oracle.OracleSolution, sem: str, witness) -> None:
    """An unrealizability witness must really be a failing initial choice."""
    if sem == "forall-exists":
        xs = [s for s in expected.states if all(s[k] == witness[v.name]
                                                for k, v in enumerate(expected.variables)
                                                if v.name in witness)]
        assert xs and all(s in expected.env_init for s in xs), witness
        assert not any(s in expected.sys_init and s in expected.winning for s in xs), witness
    elif sem == "forall-forall":
        s = expected.state_of(witness)
        assert s in expected.env_init and s in expected.sys_init and s not in expected.winning


def check_against_oracle(text: str, backends=BACKENDS, gr1=None,
                         expected=None) -> oracle.OracleSolution:
    """Compare engine and oracle on one spec; raise AssertionError with the details."""
    gr1 = gr1 or gr1_of(text)
    expected = expected or oracle.solve_explicit(gr1)
    for backend in backends:
        check_game(build_game(gr1, backend=backend), expected, text)
    return expected


def check_game(game, expected: oracle.OracleSolution, text: str) -> None:
    """The solutions of `game` under all initial readings and options match `expected`."""
    backend = game.bdd.name
    assert [v.name for v in game.variables] == [v.name for v in expected.variables]
    for sem in SEMANTICS:
        sol = solve(game, init=sem)
        assert sol.complete
        if sem == SEMANTICS[0]:
            got = engine_region(game, sol)
            if got != expected.winning:
                raise AssertionError(
                    f"{backend}: winning regions differ\n{text}"
                    f"engine only: {_show(expected, got - expected.winning)}\n"
                    f"oracle only: {_show(expected, expected.winning - got)}")
            winning = sol.winning
        assert sol.winning == winning, (backend, sem, text)
        assert sol.realizable == expected.realizable[sem], \
            f"{backend} init={sem}: engine says {sol.realizable}, " \
            f"oracle {expected.realizable[sem]}\n{text}"
        if not sol.realizable:
            _check_witness(expected, sem, sol.witness)
            # stopping early (only an unrealizable spec can stop early) may leave a
            # superset of the winning region, never another answer
            early = solve(game, init=sem, early_stop=True)
            assert not early.realizable, (backend, sem, "early_stop", text)
            if early.complete:
                assert early.winning == winning, (backend, sem, "early_stop", text)
            else:
                assert winning & ~early.winning == game.bdd.false, (backend, sem, text)
            _check_witness(expected, sem, early.witness)
    for opts in VARIANTS:
        sol = solve(game, **opts)
        assert sol.winning == winning, f"{backend} {opts}: another winning region\n{text}"
        assert sol.realizable == expected.realizable[SEMANTICS[0]], (backend, opts, text)


# ---- the differential test ---------------------------------------------------------

def _stats(expected: oracle.OracleSolution, gr1) -> set[str]:
    ex = oracle.ExplicitGame(gr1)
    tags = {"realizable" if expected.realizable["forall-exists"] else "unrealizable"}
    n, total = len(expected.winning), len(expected.states)
    tags.add("empty" if n == 0 else "full" if n == total else "partial")
    if len(set(expected.realizable.values())) > 1:
        tags.add("semantics differ")
    if any(not ex.env_moves(s) for s in ex.states):
        tags.add("env deadlock")
    if any(not ex.sys_moves(s, xv) for s in ex.states for xv in ex.env_moves(s)):
        tags.add("sys deadlock")
    if len(ex.sys_goals) > 1 and len(ex.env_goals) > 1:
        tags.add("several goals each side")
    kinds = {v.kind for v in gr1.variables}
    tags |= {f"{k} variable" for k in kinds}
    if gr1.monitors:
        tags.add("monitor")
    return tags


def test_engine_agrees_with_oracle_on_random_specs():
    seen: set[str] = set()
    tally: dict[str, int] = {}

    @settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None)
    @given(specgen.specs())
    def check(text):
        if text in seen:  # hypothesis draws some specs more than once
            return
        gr1 = gr1_of(text)
        expected = check_against_oracle(text, gr1=gr1)
        seen.add(text)  # only once it passed, so that a failure replays as a failure
        for tag in _stats(expected, gr1):
            tally[tag] = tally.get(tag, 0) + 1

    check()
    assert len(seen) >= MIN_DISTINCT, f"only {len(seen)} distinct specs were generated"
    # the generated specs exercise what the comparison is meant to check
    for tag in ("realizable", "unrealizable", "empty", "full", "partial", "semantics differ",
                "env deadlock", "sys deadlock"):
        assert tally.get(tag, 0) >= len(seen) // 10, (tag, tally)
    for tag in ("several goals each side", "int variable", "enum variable", "monitor"):
        assert tally.get(tag, 0) >= 10, (tag, tally)


@pytest.mark.slow
def test_engine_agrees_with_oracle_on_larger_specs():
    """More specs, any variable an integer or enumeration, deeper formulas (`-m slow`)."""

    @settings(max_examples=1000, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(specgen.specs(wide=True, depth=3))
    def check(text):
        check_against_oracle(text)

    check()


# ---- tests of the test: broken games are caught ------------------------------------

def _drop_env_goals(game):
    game.env_justice = [("true", game.bdd.true)]


def _first_sys_goal_only(game):
    game.sys_justice = game.sys_justice[:1]


def _no_env_safety(game):
    game.env_safety = [game.env_safety[-1]]  # keep only the domain constraint


def _no_env_domain(game):
    # the domain constraint is the last conjunct: without it the environment may
    # move to a code that encodes no value (e.g. 3 for 0..2), where the system loses
    game.env_safety = game.env_safety[:-1]


@functools.lru_cache(maxsize=1)
def _sample(n: int) -> tuple[str, ...]:
    """The first `n` specs the generator draws (deterministic)."""
    out: list[str] = []

    @settings(max_examples=n, derandomize=True, database=None, deadline=None)
    @given(specgen.specs())
    def collect(text):
        out.append(text)

    collect()
    return tuple(dict.fromkeys(out))


@pytest.mark.parametrize("mutate", [_drop_env_goals, _first_sys_goal_only, _no_env_safety,
                                    _no_env_domain])
def test_comparison_catches_a_broken_game(mutate):
    """On the generated specs, a game with a part left out disagrees with the oracle somewhere."""
    texts = _sample(150)
    for text in texts:
        gr1 = gr1_of(text)
        game = build_game(gr1, backend="cudd")
        mutate(game)
        try:
            check_game(game, oracle.solve_explicit(gr1), text)
        except AssertionError:
            return
    pytest.fail(f"{mutate.__name__} went unnoticed on {len(texts)} generated specs")


# ---- the oracle on hand-written specs with known answers ---------------------------

def _fe(fe, ff, ef, ee):
    return dict(zip(SEMANTICS, (fe, ff, ef, ee)))


KNOWN = {
    # from x the environment has no legal move (it promised !x): the system wins
    # there, and only there, since elsewhere the env can keep x false forever and
    # the system's goal is unsatisfiable
    "env deadlock": ("""
env x: bool
sys y: bool
assume always !x
guarantee always eventually false
""", lambda s: s["x"], _fe(False, False, False, True)),
    # the environment can keep x false: G F x' cannot be guaranteed
    "unrealizable": ("""
env x: bool
sys y: bool
guarantee always eventually (x' & y')
""", lambda s: False, _fe(False, False, False, False)),
    # ... unless it is assumed
    "assumed": ("""
env x: bool
sys y: bool
assume always eventually x
guarantee always eventually (x' & y')
""", lambda s: True, _fe(True, True, True, True)),
    # y once true stays true, !y infinitely often: only y = false wins, so forall-forall
    # (which also tries y = true) differs from forall-exists
    "forall-forall differs": ("""
env x: bool
sys y: bool
guarantee always (y -> y')
guarantee always eventually !y
""", lambda s: not s["y"], _fe(True, False, True, True)),
    # the system must copy the initial input: exists-forall differs from forall-exists
    "exists-forall differs": ("""
env x: bool
sys y: bool
guarantee init y <-> x
""", lambda s: True, _fe(True, True, False, True)),
    # x once true stays true; the system needs x: won from x only, so only exists-exists holds
    "exists-exists only": ("""
env x: bool
sys y: bool
assume always (x -> x')
guarantee always eventually x'
""", lambda s: s["x"], _fe(False, False, False, True)),
    # two system goals: both must hold infinitely often (alternating y works) ...
    "two goals": ("""
sys y: bool
guarantee always eventually y
guarantee always eventually !y
""", lambda s: True, _fe(True, True, True, True)),
    # ... and cannot if y is frozen, though each goal alone could be met
    "two goals frozen": ("""
sys y: bool
guarantee always y' = y
guarantee always eventually y
guarantee always eventually !y
""", lambda s: False, _fe(False, False, False, False)),
    # two environment goals, each assumed: the system may rely on each of them ...
    "two env goals": ("""
env a: bool
env b: bool
sys y: bool
assume always eventually a
assume always eventually b
guarantee always eventually a'
guarantee always eventually b'
""", lambda s: True, _fe(True, True, True, True)),
    # ... but not on both at once
    "two env goals not together": ("""
env a: bool
env b: bool
sys y: bool
assume always eventually a
assume always eventually b
guarantee always eventually (a' & b')
""", lambda s: False, _fe(False, False, False, False)),
    # goals are read on a step (s, s'): y must change infinitely often
    "step goal": ("""
sys y: bool
guarantee always eventually (y' != y)
""", lambda s: True, _fe(True, True, True, True)),
    # the environment keeps its goal (x changes infinitely often) and the frozen y must
    # be true infinitely often: won from y only
    "env step goal": ("""
env x: bool
sys y: bool
assume always eventually (x' != x)
guarantee always y' = y
guarantee always eventually y
""", lambda s: s["y"], _fe(True, False, True, True)),
    # a counter 0..2 that must reach 2 infinitely often; 3 is not a value (2 bits)
    "counter": ("""
sys n: 0..2
guarantee always (n' = n + 1 | n' = 0)
guarantee always eventually n = 2
""", lambda s: True, _fe(True, True, True, True)),
    # n' = n + 1 is false at n = 2 (no wrap-around): from 2 the system is stuck
    "counter no wrap": ("""
sys n: 1..3
guarantee always n' = n + 1
""", lambda s: False, _fe(False, False, False, False)),
    # the system can escape a bad input only when it sees it coming; the env may
    # not stay in x forever (justice), and while x holds the system must not set y
    "mealy": ("""
env x: bool
sys y: bool
assume always eventually !x
guarantee always (x' -> !y')
guarantee always eventually y
""", lambda s: True, _fe(True, True, True, True)),
    # the system needs to see x' to answer it (Mealy): y' <-> x' is fine, y <-> x' is not
    "mealy lag": ("""
env x: bool
sys y: bool
guarantee always (y <-> x')
""", lambda s: False, _fe(False, False, False, False)),
    # an enumeration that has to cycle through its values
    "enum cycle": ("""
env go: bool
sys c: {red, green, blue}
assume always eventually go
guarantee always (!go' -> c' = c)
guarantee always eventually c = blue
guarantee always eventually c = red
""", lambda s: True, _fe(True, True, True, True)),
}


@pytest.mark.parametrize("name", list(KNOWN))
def test_oracle_on_known_specs(name):
    text, winning, realizable = KNOWN[name]
    expected = oracle.solve_explicit(gr1_of(text))
    want = {s for s in expected.states if winning(expected.as_dict(s))}
    assert set(expected.winning) == want, name
    assert expected.realizable == realizable, name
    check_against_oracle(text, expected=expected)


def test_oracle_counts_states_with_domains():
    text = "env x: bool\nsys n: 0..2\nsys c: {red, green, blue}\n"
    expected = oracle.solve_explicit(gr1_of(text))
    assert len(expected.states) == 2 * 3 * 3
    assert {s[1] for s in expected.states} == {0, 1, 2}
    assert {s[2] for s in expected.states} == {"red", "green", "blue"}
    assert len(expected.winning) == 18


def test_evaluator_exact_integers():
    gr1 = gr1_of("sys n: 1..3\nsys m: 0..2\nguarantee always (n' = n + 1 & m' = 2 * m - 1)\n")
    f = ir.mk_and([c.formula for c in gr1.part("sys", "safety")])
    assert oracle.evaluate(f, {"n": 1, "m": 1}, {"n": 2, "m": 1})
    assert not oracle.evaluate(f, {"n": 3, "m": 1}, {"n": 1, "m": 1})  # 4 is no value: no wrap
    assert not oracle.evaluate(f, {"n": 1, "m": 0}, {"n": 2, "m": 0})  # 2 * 0 - 1 = -1
    with pytest.raises(KeyError):  # a next value the step does not have
        oracle.evaluate(ir.BVar("n", True), {"n": 1}, {})


def _parity(edges, nodes):
    g = nx.DiGraph()
    for v, (player, priority) in nodes.items():
        g.add_node(v, player=player, priority=priority)
    g.add_edges_from(edges)
    return g


def test_zielonka_small_games():
    # a: player 0 chooses between a self-loop of priority 1 (losing) and b;
    # b (priority 2) and c (priority 1): player 1 at b may go to c, which returns to b;
    # max priority infinitely often is 2: player 0 wins a, b, c.
    g = _parity([("a", "a"), ("a", "b"), ("b", "c"), ("c", "b")],
                {"a": (0, 1), "b": (1, 2), "c": (1, 1)})
    assert oracle.zielonka(g) == ({"a", "b", "c"}, set())
    # d: player 1 picks the odd loop e (priority 3) or the even loop f (priority 2)
    g = _parity([("d", "e"), ("d", "f"), ("e", "e"), ("f", "f")],
                {"d": (1, 0), "e": (0, 3), "f": (0, 2)})
    assert oracle.zielonka(g) == ({"f"}, {"d", "e"})
    # the same with player 0 choosing
    g = _parity([("d", "e"), ("d", "f"), ("e", "e"), ("f", "f")],
                {"d": (0, 0), "e": (0, 3), "f": (0, 2)})
    assert oracle.zielonka(g) == ({"d", "f"}, {"e"})
    # nested: player 1 can visit 1 forever, player 0 can interrupt with 2 only from q
    g = _parity([("p", "q"), ("q", "p"), ("q", "r"), ("r", "p"), ("p", "p")],
                {"p": (1, 1), "q": (0, 0), "r": (0, 2)})
    assert oracle.zielonka(g) == (set(), {"p", "q", "r"})  # player 1 loops at p


def test_attractor_counts_all_opponent_successors():
    g = _parity([("u", "t"), ("u", "v"), ("v", "v"), ("w", "t")],
                {"u": (1, 0), "v": (1, 0), "w": (1, 0), "t": (0, 0)})
    nodes = set(g.nodes)
    assert oracle.attractor(g, nodes, {"t"}, 0) == {"t", "w"}
    assert oracle.attractor(g, nodes, {"t"}, 1) == {"t", "u", "w"}


def test_parity_game_single_goals_are_buchi():
    """With one goal per side the counters stay 0: priorities mark the goals directly."""
    gr1 = gr1_of("env x: bool\nsys y: bool\nassume always eventually x'\n"
                 "guarantee always eventually y'\n")
    g = oracle.parity_game(gr1)
    entered = set()
    for v, data in g.nodes(data=True):
        if v[0] == "S":
            assert data["priority"] == 0
        if v[0] != "E":
            continue
        assert v[2:4] == (0, 0)
        x, y = v[1]
        p = data["priority"]
        if g.in_degree(v):
            entered.add(p)
            assert p == (2 if y else 1 if x else 0), v
    assert entered == {0, 1, 2}


def test_engines_keep_the_same_iterates():
    """The final Z's Y/X-sets, recomputed once by the default engine (`lazy_iterates`,
    X inside Z), are those the baseline keeps while it computes Z (at the winning
    region the textbook sets lie inside it), and a strategy extracted from them
    verifies."""
    from specc.synth.strategy import extract
    from specc.synth.verify import check
    compared = 0
    for text in _sample(150):
        game = build_game(gr1_of(text), backend="cudd")
        new = solve(game)
        old = solve(game, engine="baseline")
        assert new.winning == old.winning and new.realizable == old.realizable, text
        if not new.realizable:
            assert new.iterates is None, text
            continue
        assert new.iterates.y == old.iterates.y, text
        assert new.iterates.x == old.iterates.x, text
        check(extract(game, new))
        compared += 1
    assert compared >= 30, compared


def test_engine_options_are_checked_in_one_place():
    from specc.lang import SpeccUsageError
    from specc.synth.gr1 import ENGINES, resolve_engine
    assert resolve_engine("baseline") is ENGINES["baseline"]
    assert resolve_engine("default", recycle=True, fused=None).recycle
    with pytest.raises(SpeccUsageError, match="unknown engine 'fast'; choose one of: default"):
        resolve_engine("fast")
    with pytest.raises(TypeError, match="unknown engine switch"):
        resolve_engine("default", turbo=True)
    with pytest.raises(TypeError, match="must be a bool"):
        Engine(fused="yes")  # type: ignore[arg-type]
