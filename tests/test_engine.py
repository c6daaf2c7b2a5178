"""The engine's later techniques (issue 13): primes by variable swap, early detection of
the Y fixpoint, goals skipped while they are stable, and the counters in `Solution.stats`.

Each switch must leave the winning region and the iterates a strategy uses as they
are (the explicit oracle checks every switch on random specs: tests/test_oracle.py,
VARIANTS) and must do what it is for: fewer cpre calls, or the swap actually taken.
"""
from __future__ import annotations

import dataclasses
import importlib

import pytest

from specc.compiler import BACKENDS
from specc.synth import gr1, pipeline
from specc.synth.gr1 import ENGINES, Engine, resolve_engine, solve

from conftest import compile_example
from corpora import GR1EXPERIMENTS, SPECTRA

SMALL = ("synt15_4", "genbuf_5", "jcss12_2")


# a Spectra spec with five environment goals: the default engine shares the system's
# image there (shared_image, from three environment goals on)
GYRO = "SYNTECH15/GyroLTL_595_GyroAspect_fixed.spectra"


def _game(name: str, backend: str = "cudd"):
    if name.endswith(".spectra"):
        return pipeline.load(str(SPECTRA / name), backend=backend).game
    family = name.split("_")[0]
    return pipeline.load(str(GR1EXPERIMENTS / family / f"{name}.slugsin"), backend=backend).game


@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_prime_by_swap_is_the_renaming(backend):
    """`Game.prime` by swap gives what composition gives, for sets of states; a set that
    reads a next bit is not swapped (a swap would move that bit back to the present)."""
    game = compile_example("arbiter.gr1", backend=backend)
    b = game.bdd
    sol = solve(game, keep_iterates=True)
    sets = [sol.winning, game.dom, game.env_init & game.sys_init, ~sol.winning,
            *[y for ys in sol.iterates.y for y in ys][:10]]
    for u in sets:
        assert game.prime(u) == game.prime(u, swap=False)
    cur, nxt = game.x[0], game.x[0] + "'"
    mixed = b.var(cur) & ~b.var(nxt)  # x & !x': reads a next bit
    assert game.prime(mixed) == game.prime(mixed, swap=False) == b.var(nxt) & ~b.var(nxt)
    assert game.prime(mixed) == b.false  # composition: both occurrences become x'
    if backend == "cudd":  # what the check prevents: the swap exchanges x and x'
        assert b.rename_disjoint(mixed, {cur: nxt}) == b.var(nxt) & ~b.var(cur)


def test_the_swap_is_taken_for_sets_of_states(monkeypatch):
    """The default engine primes by swap (not by `rename`) on CUDD, the baseline never."""
    game = _game("genbuf_5")
    calls = {"swap": 0, "compose": 0}
    swap, compose = game.bdd.rename_disjoint, game.bdd.rename

    def counted(kind, f):
        def g(*a):
            calls[kind] += 1
            return f(*a)
        return g

    monkeypatch.setattr(game.bdd, "rename_disjoint", counted("swap", swap))
    monkeypatch.setattr(game.bdd, "rename", counted("compose", compose))
    solve(game, keep_iterates=False)
    assert calls["swap"] > 10 and calls["compose"] == 0, calls
    calls.update(swap=0, compose=0)
    solve(game, engine="baseline", keep_iterates=False)
    assert calls["swap"] == 0 and calls["compose"] > 10, calls


@pytest.mark.parametrize("name", SMALL + (GYRO,))
def test_each_switch_keeps_the_winning_region(name):
    """The default engine with each switch off in turn, and the baseline, agree on a
    corpus instance of each family (the oracle does the same on random specs)."""
    game = _game(name)
    ref = solve(game, engine="baseline", keep_iterates=False)
    default = ENGINES["default"]
    for f in dataclasses.fields(Engine):
        if f.name == "name" or not isinstance(getattr(default, f.name), bool):
            continue
        eng = dataclasses.replace(default, **{f.name: not getattr(default, f.name)})
        sol = solve(game, engine=eng, keep_iterates=False)
        assert sol.winning == ref.winning and sol.realizable == ref.realizable, f.name
    assert ref.realizable  # every gr1experiments instance is realizable, and GYRO


@pytest.mark.parametrize("switch", ["early_y", "skip_stable"])
def test_early_detection_saves_cpre_calls(switch):
    """Each of the two detections saves cpre calls on the arbiter family (the last round
    of Z confirms fewer goals; a Y that reaches Z stops without its confirming step)."""
    game = _game("synt15_4")
    on = solve(game, keep_iterates=False)
    off = solve(game, engine=resolve_engine("default", **{switch: False}), keep_iterates=False)
    assert on.winning == off.winning
    assert on.stats["cpre_calls"] < off.stats["cpre_calls"], (on.stats, off.stats)
    if switch == "skip_stable":
        assert on.stats["goals_skipped"] > 0 and off.stats["goals_skipped"] == 0


def test_shared_image_keeps_the_iterates():
    """The image of (J^s_j & Z') | Y' computed once per Y step: the same cpre calls, the
    same sets a strategy uses as without it."""
    game = _game(GYRO)
    assert len(game.env_justice) >= 3
    on = solve(game)
    off = solve(game, engine=resolve_engine("default", shared_image=False))
    assert on.iterates.y == off.iterates.y and on.iterates.x == off.iterates.x
    assert on.stats["cpre_calls"] == off.stats["cpre_calls"]


@pytest.mark.parametrize("name", ("jcss12_2", "genbuf_5", GYRO))
def test_an_x_joins_y_within_the_step(name):
    """y_within_step: each environment goal's X joins Y at once, so the next X starts
    from more: fewer cpre calls for the same winning region (with shared images too:
    GYRO), and the iterates a strategy uses, computed the textbook's way, the same."""
    game = _game(name)
    on = solve(game)
    off = solve(game, engine=resolve_engine("default", y_within_step=False))
    assert on.winning == off.winning and on.realizable == off.realizable
    assert on.iterates.y == off.iterates.y and on.iterates.x == off.iterates.x
    assert on.stats["cpre_calls"] < off.stats["cpre_calls"], (on.stats, off.stats)


# a Spectra spec whose environment moves are few: the probe of `env_in_image` keeps
# rho_e in the clusters there
ELEVATOR = "SYNTECH17/all_realizable/Elevator_cmp_Elevator_120.spectra"


def test_env_in_image_keeps_the_iterates():
    """rho_e & exists y'. (rho_s & T) for the image, where the probe finds it smaller:
    the same cpre, so the same sets and calls; on the arbiter the probe keeps rho_e out."""
    game = _game(ELEVATOR)
    on = solve(game)
    off = solve(game, engine=resolve_engine("default", env_in_image=False))
    assert on.stats["env_in_image"] is True and off.stats["env_in_image"] is False
    assert on.winning == off.winning and on.realizable == off.realizable
    assert on.iterates.y == off.iterates.y and on.iterates.x == off.iterates.x
    assert on.stats["cpre_calls"] == off.stats["cpre_calls"]
    assert solve(_game("synt15_4")).stats["env_in_image"] is False


def test_skipped_goals_leave_the_iterates_complete():
    """With iterates kept during the search (lazy_iterates off), a last round that
    skipped goals has no complete iterates: they are computed once more for the final
    Z, and equal those of the baseline (which keeps every round's)."""
    game = _game("synt15_4")
    eager = solve(game, engine=resolve_engine("default", lazy_iterates=False))
    base = solve(game, engine="baseline")
    assert eager.iterates is not None and len(eager.iterates.y) == len(game.sys_justice)
    assert eager.iterates.y == base.iterates.y and eager.iterates.x == base.iterates.x


@pytest.mark.parametrize("backend", sorted(BACKENDS))
def test_stats_carry_the_managers_counters(backend):
    game = compile_example("arbiter.gr1", backend=backend)
    sol = solve(game, keep_iterates=False)
    st = sol.stats
    assert st["engine"] == "default" and st["cpre_calls"] > 0 and st["live_nodes"] > 0
    if backend == "cudd":
        assert st["peak_live_nodes"] >= st["live_nodes"] and st["reorderings"] >= 0
        assert st["reordering_s"] >= 0
    else:
        assert "reorderings" not in st
    quiet = solve(game, keep_iterates=False, counters=False)
    assert "peak_live_nodes" not in quiet.stats and quiet.winning == sol.winning


def test_a_cluster_that_quantifies_little_is_joined_to_the_next():
    """join_sparse (cpre.early_schedule): the first cluster reads a', b', c' but is
    the last to read only c'; the second reads a' and b' too.  Apart, the first
    would leave a' and b' in the product: joined, one cluster quantifies all three.
    Without the switch the clusters stay as the size bound made them."""
    from specc.synth.cpre import early_schedule
    b = BACKENDS["cudd"]()
    b.declare(["a'", "b'", "c'", "d'", "x"])
    v = b.var
    first = (v("a'") | v("b'") | v("c'")) & (v("x") | v("c'"))
    second = (v("a'") | ~v("b'")) & v("d'")
    q = {"a'", "b'", "c'", "d'"}
    early, apart = early_schedule(b, [first, second], q, cluster_limit=1,
                                     join_sparse=False)
    assert [qs for _c, qs in apart] == [{"c'"}, {"a'", "b'", "d'"}] and early == set()
    early, joined = early_schedule(b, [first, second], q, cluster_limit=1)
    assert len(joined) == 1 and joined[0][1] == q and joined[0][0] == first & second
    # a cluster that quantifies what it reads stays apart (the jcss12 family's)
    third = v("c'") & v("x")
    _e, kept = early_schedule(b, [second, third], q, cluster_limit=1)
    assert [qs for _c, qs in kept] == [{"a'", "b'", "d'"}, {"c'"}]


def test_goals_of_one_shape_are_taken_in_turn_with_the_others():
    """spread_shapes: GenBuf lists its senders' goals (one shape) before the goal that
    changes Z last; taken in turn with it, the first round settles Z sooner and the
    last round confirms fewer goals.  A spec whose goals all differ keeps its order."""
    game = _game("genbuf_5")
    run = gr1._Run(game, ENGINES["default"])
    assert run.first_order()[:2] == [0, len(game.sys_justice) - 1]
    on = solve(game, keep_iterates=False)
    off = solve(game, engine=resolve_engine("default", spread_shapes=False),
                keep_iterates=False)
    assert on.winning == off.winning
    assert on.stats["cpre_calls"] < off.stats["cpre_calls"], (on.stats, off.stats)
    # where one shape's goals come first already, or all share one, the order is listed
    for name in ("jcss12_2", "synt15_4"):
        assert gr1._Run(_game(name), ENGINES["default"]).first_order() == [0, 1, 2, 3]


def test_bits_the_target_does_not_read_leave_the_cluster_first():
    """unread (cpre.ControllablePre): exists y'. (rho_s & T) with the next outputs T
    does not read quantified from the clusters alone, once per set of such bits: the
    same image.  On GenBuf some outputs are read by no fixpoint set, so the narrowed
    clusters are used, and the fixpoint makes the same calls to the same sets."""
    from specc.synth.cpre import ControllablePre, Schedule
    game = _game("genbuf_5")
    plain, narrow = ControllablePre(game, unread=False), ControllablePre(game)
    sol = solve(game)
    for target in (game.prime(sol.winning), game.prime(sol.iterates.x[0][0][0]),
                   game.sys_justice[0][1] & game.prime(sol.winning), game.bdd.true):
        assert narrow.image(target) == plain.image(target)
        assert narrow(target) == plain(target)
    assert any(narrow._plain.narrowed), "no target left a bit unread"
    off = solve(game, engine=resolve_engine("default", unread=False))
    assert off.stats["cpre_calls"] == sol.stats["cpre_calls"]
    assert off.iterates.y == sol.iterates.y and off.iterates.x == sol.iterates.x
    # a cluster with a bit that an earlier cluster reads keeps it (the product reads it)
    b = BACKENDS["cudd"]()
    b.declare(["a'", "b'", "x"])
    v = b.var
    first, second = v("a'") | v("x"), b.xor(v("a'"), v("x")) & (v("b'") | v("x"))
    sched = Schedule(b, set(), [(first, set()), (second, {"a'", "b'"})])
    target = v("x")
    assert sched.product(target) == b.exist({"a'", "b'"}, first & second & target)
    assert sched.narrowed[1][0] == frozenset({"b'"})


def test_the_image_is_probed_again_after_the_first_calls(monkeypatch):
    """env_in_image: after the first PROBE_CALLS calls, both images are computed again
    REPROBE_EVERY calls on, then twice as far each time the choice stands (the choice
    may change; the cpre does not).  Where rho_e reads no next output, the image with
    rho_e is the plain one conjoined with rho_e, which the probe computes that way."""
    mod = importlib.import_module("specc.synth.cpre")  # the package exports `cpre`
    game = _game(ELEVATOR)
    pre = mod.ControllablePre(game, env_in_image=True)
    target = game.prime(game.dom)
    ref = mod.ControllablePre(game, env_in_image=False)(target)
    chosen = []
    real_choose = mod.ControllablePre._choose
    monkeypatch.setattr(mod.ControllablePre, "_choose",
                        lambda self, w: chosen.append((self._calls, w)) or real_choose(self, w))
    every = mod.REPROBE_EVERY
    for _ in range(mod.PROBE_CALLS + 7 * every):
        assert pre(target) == ref
    first = mod.PROBE_CALLS
    assert chosen[0][0] == first  # the first calls' sizes decide
    assert [w for _c, w in chosen[1:]] == [chosen[1][1]] * (len(chosen) - 1)  # it stands
    assert [c for c, _w in chosen[1:]] == [first + every, first + 3 * every, first + 7 * every]
    assert pre._env_apart and not game.bdd.support(game.rho_env) & set(game.yp)
    merged = mod.Schedule.of(game.bdd, *pre._merged)
    assert pre._run(merged, target) == pre._run(pre._plain, target) & game.rho_env
