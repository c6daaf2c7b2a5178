"""SpecMonitor (compiler/monitor.py) and compiled formulas (compiler/evaluate.py).

The monitor must agree with the BDDs: on random closed-loop runs of synthesized
controllers it accepts exactly the inputs the controller's `legal_inputs` lists
(those come from the game's env safety BDDs), never flags a synthesized
controller's outputs, and names the property a hand-made step breaks.
"""
import random

import pytest

from specc.compiler import ir
from specc.compiler.evaluate import codes, compile_formula, decode, evaluate
from specc.compiler.monitor import SpecMonitor
from specc.synth.gr1 import solve
from specc.synth.contract import public_inputs
from specc.synth.interpret import InterpretedController
from specc.synth.strategy import extract

from conftest import compile_example

EXAMPLES = ["until.gr1", "arbiter.gr1", "grid_robot.gr1", "hsr_delivery.gr1"]


def _key(d):
    return tuple(sorted(d.items()))


@pytest.mark.parametrize("name", EXAMPLES)
def test_monitor_agrees_with_the_bdds(name):
    g = compile_example(name)
    ctl = InterpretedController(extract(g, solve(g)))
    mon = SpecMonitor(g.spec)
    rng = random.Random(7)
    ins = public_inputs(g)
    init = ctl.initial_inputs()
    steps = 0
    while steps < 150:
        x0 = rng.choice(init)
        y = ctl.reset(x0)
        ev = mon.start({**x0, **y})
        for _ in range(40):
            legal = ctl.legal_inputs()
            # a state that breaks a current-state assumption is a dead end (the
            # environment stepped into it), and only such a state is flagged
            assert all(e.kind == "assumption" and e.prop.part == "safety" for e in ev)
            assert bool(ev) <= (not legal)
            if not legal:
                break
            allowed = {_key(x) for x in legal}
            for _ in range(5):
                x = {v.name: rng.choice(v.domain()) for v in ins}
                assert mon.would_accept(x) == (_key(x) in allowed), x
            x = rng.choice(legal)
            assert mon.inputs(x) == []
            ev = mon.outputs(ctl.step(x))
            steps += 1


def test_hand_made_violations_are_named():
    g = compile_example("until.gr1")
    mon = SpecMonitor(g.spec)
    ctl = InterpretedController(extract(g, solve(g)))
    x0 = ctl.initial_inputs()[0]
    y0 = ctl.reset(x0)
    bad = {**x0, **y0, "docked": not y0["docked"]}
    names = [e.prop.name for e in mon.start(bad)]
    assert "guarantee at line 29" in names
    assert all(e.step == 0 and e.kind == "guarantee" for e in mon.start(bad))
    assert mon.start({**x0, **y0}) == []
    x = ctl.legal_inputs()[0]
    assert mon.inputs(x) == []
    y = ctl.step(x)
    ev = mon.outputs({**y, "working": True, "docked": True})
    hit = [e for e in ev if e.prop.name == "not_both"]
    assert len(hit) == 1 and hit[0].step == 1 and hit[0].prop.line == 34


def test_range_violations():
    g = compile_example("hsr_delivery.gr1")
    mon = SpecMonitor(g.spec)
    ctl = InterpretedController(extract(g, solve(g)))
    x0 = ctl.initial_inputs()[0]
    ev = mon.start({**x0, "BL": 31, **ctl.reset(x0)})
    assert [(e.prop.name, e.detail) for e in ev] == [("range of BL", "BL = 31")]
    assert ev[0].kind == "assumption"


def test_compiled_formula_matches_the_interpreter():
    a = ir.IVar("a", 0, 7)
    b = ir.IVar("b", 0, 7, nxt=True)
    f = ir.mk_or([ir.mk_cmp("<=", ir.mk_add(a, ir.mk_mul(2, b)), ir.IConst(9)),
                  ir.mk_iff(ir.BVar("p"), ir.mk_not(ir.BVar("p", True)))])
    fn = compile_formula(f)
    for av in range(8):
        for bv in range(8):
            for p in (False, True):
                for q in (False, True):
                    c, n = {"a": av, "p": p}, {"b": bv, "p": q}
                    assert fn(c, n) == evaluate(f, c, n) == ((av + 2 * bv <= 9) or (p == (not q)))


def test_codes_round_trip():
    g = compile_example("hsr_delivery.gr1")
    state = {"BL": 12, "human": "wait", "HF": True}
    assert decode(g.variables, codes(g.variables, state)) == state
