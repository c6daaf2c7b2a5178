"""One suite for every BDD backend behind `specc.compiler.bdd.BDDBackend` (as dd's tests do)."""
import pytest

from specc.compiler import BACKENDS, make_backend
from specc.compiler.bdd import BDDBackend
from specc.lang import SpeccUsageError


@pytest.fixture(params=sorted(BACKENDS))
def bdd(request):
    b = make_backend(request.param)
    b.declare(["x", "x'", "y", "y'"])
    return b


def test_protocol(bdd):
    assert isinstance(bdd, BDDBackend)
    assert bdd.name in BACKENDS


def test_boolean_operations(bdd):
    x, y = bdd.var("x"), bdd.var("y")
    assert (x & ~x) == bdd.false
    assert (x | ~x) == bdd.true
    assert bdd.xor(x, y) == ((x & ~y) | (~x & y))
    assert bdd.ite(x, y, ~y) == ~bdd.xor(x, y)


def test_quantifiers_and_rename(bdd):
    x, y, xp = bdd.var("x"), bdd.var("y"), bdd.var("x'")
    assert bdd.exist(["x"], x & y) == y
    assert bdd.forall(["x"], x | y) == y
    assert bdd.and_exists(x, x & y, ["x"]) == y
    assert bdd.and_exists(x, y, []) == (x & y)
    # the fused dual: forall x. (x | y) is y; forall x'. (~x' | (x & y)) is x & y
    assert bdd.or_forall(x, y, ["x"]) == y
    assert bdd.or_forall(~xp, x & y, ["x'"]) == (x & y)
    assert bdd.or_forall(x, y, []) == (x | y)
    assert bdd.or_forall(x & y, ~y, ["x", "y"]) == bdd.false
    assert bdd.rename(x & y, {"x": "x'"}) == (xp & y)
    # the renaming of a function that reads none of the new names (CUDD: a swap)
    assert bdd.rename_disjoint(x & ~y, {"x": "x'", "y": "y'"}) == (xp & ~bdd.var("y'"))
    assert bdd.rename_disjoint(x, {}) == x
    assert bdd.support(x & y) == {"x", "y"}


def test_count_and_pick(bdd):
    x, y = bdd.var("x"), bdd.var("y")
    assert bdd.count(x | y, ["x", "y"]) == 3
    assert bdd.count(bdd.false, ["x"]) == 0
    picks = list(bdd.pick_iter(x & ~y, ["x", "y"]))
    assert picks == [{"x": True, "y": False}]


def test_unknown_backend():
    with pytest.raises(SpeccUsageError, match="unknown BDD backend"):
        make_backend("sylvan")


def test_statistics(bdd):
    x, y = bdd.var("x"), bdd.var("y")
    u = x & ~y  # keep a node alive
    st = bdd.statistics()
    assert st["live_nodes"] >= 2, st
    if bdd.name == "cudd":
        assert st["peak_live_nodes"] >= st["live_nodes"] and st["reorderings"] >= 0
    assert u != bdd.false


def test_taking_one_pick_leaves_reordering_as_it_was():
    """dd's pick_iter turns CUDD's dynamic reordering off until it is exhausted; the
    first assignment taken and the iterator dropped must not leave it off (it did,
    and a fixpoint after a lint ran without reordering, once 40x slower)."""
    b = make_backend("cudd")
    b.declare(["a", "b", "c"])
    u = b.var("a") | (b.var("b") & b.var("c"))
    assert b.bdd.configure()["reordering"] is True
    first = next(iter(b.pick_iter(u, ["a", "b", "c"])))
    assert first and b.bdd.configure()["reordering"] is True
    assert len(list(b.pick_iter(u, ["a", "b", "c"]))) == 5
    assert b.bdd.configure()["reordering"] is True
