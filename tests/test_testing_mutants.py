"""Mutation testing of specc.testing: broken controllers must be caught.

Mutants of a synthesized, minimised machine (flip an output bit, drop a
refill, redirect a transition, delay a move) run through
`InterpretedController(machine, game=...)`.  The symbolic verifier
(`specc.synth.verify.check`) decides which mutants violate the spec; among
those, `specc.testing` must kill at least 95 % within a bounded number of
examples per mode, and the breadth-first `explore` (every legal input in every
reachable state, then the fair cycles of the graph it explored) must catch every
one of them, those that only break liveness included.  The default run mutates the
grid robot; the HSR delivery machine (each verification takes seconds) is
marked slow.
"""
from __future__ import annotations

import dataclasses
import pathlib
import random

import pytest
from hypothesis import HealthCheck, given, settings

from specc import codegen
from specc.controllers import SpecBundle
from specc.synth import verify
from specc.synth.interpret import InterpretedController
from specc.synth.machine import Transition
from specc.testing import CounterexampleError, check_controller, env_traces, explore

ROOT = pathlib.Path(__file__).resolve().parent.parent
CI = dict(derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
KINDS = ("flip", "drop_refill", "redirect", "delay")


def _with_values(m, n, values: dict):
    """`m` with some values of state `n` changed."""
    return m.with_states({n: dataclasses.replace(m.states[n], values={**m.states[n].values,
                                                                       **values})})


def _move_input(m, n, s, t, x):
    """`m` where on input `x` node `n` goes to `t` instead of `s`."""
    moves = {tr.target: list(tr.inputs) for tr in m.transitions[n]}  # in transition order
    moves[s].remove(x)
    if not moves[s]:
        del moves[s]
    moves[t] = moves.get(t, []) + [x]
    return m.with_transitions({n: [Transition(v, tuple(xs)) for v, xs in moves.items()]})


def mutant(machine, game, kind: str, rng: random.Random):
    """One mutant of `kind`, or None when the machine offers no place for it."""
    m = machine
    nodes = list(range(len(m.states)))
    if kind == "flip":
        n = rng.choice(nodes)
        st = m.states[n].values
        var = game.var(rng.choice(sorted(st)))
        if var.kind == "bool":
            return _with_values(m, n, {var.name: not st[var.name]})
        others = [v for v in var.domain() if v != st[var.name]]
        return _with_values(m, n, {var.name: rng.choice(others)})
    if kind == "drop_refill":
        full = [n for n in nodes if m.states[n].values.get("refill", 0) > 0]
        if not full:
            return None
        return _with_values(m, rng.choice(full), {"refill": 0})
    edges = sorted((u, t.target) for u, ts in enumerate(m.transitions) for t in ts)
    if not edges:
        return None
    n, s = rng.choice(edges)
    x = rng.choice(next(t.inputs for t in m.transitions[n] if t.target == s))
    if kind == "redirect":  # to another node with a different answer
        t = rng.choice([t for t in nodes if t != s] or [s])
    else:  # delay: stay where the controller was, repeating its outputs
        t = n
    if t == s:
        return None
    return _move_input(m, n, s, t, x)


def violates(m, game) -> set[str]:
    """The checks of the verifier the mutant fails (empty: it keeps the spec)."""
    try:
        verify.check(m, game=game)
    except verify.VerificationError as e:
        return {c.name for c in e.result.failures}
    return set()


def killed(b, m, examples: int, length: int) -> bool:
    for mode in ("safe", "adversarial", "fair"):
        @settings(max_examples=examples, **CI)
        @given(env_traces(b, length=length, mode=mode))
        def run(plan):
            check_controller(b, InterpretedController(m, game=b.game), plan)

        try:
            run()
        except CounterexampleError:
            return True
    return False


def explored(b, m, bound: int) -> bool:
    """Does `explore` (every legal input in every reachable state, at most `bound`
    transitions) find a counterexample on the mutant, compiled to Python?"""
    src = codegen.generate(b.strategy, "python", form="explicit", machine=m).files[".py"]
    ns: dict = {"__name__": "mutant"}
    exec(compile(src, "<mutant>", "exec"), ns)
    try:
        explore(b, ns["Controller"], max_transitions=bound)
    except CounterexampleError:
        return True
    return False


def kill_rate(name: str, n: int, examples: int, length: int, seed: int = 0,
              bound: int | None = None):
    """(violating mutants, killed by traces, safety violators (initial, moves, safety;
    the others break fairness only), killed by exploration, by either)."""
    b = SpecBundle.from_file(str(ROOT / "examples" / name))
    machine, game = b.machine, b.game
    rng = random.Random(seed)
    bad = dead = unsafe = found = either = 0
    tried = 0
    while bad < n and tried < 6 * n:
        tried += 1
        m = mutant(machine, game, KINDS[tried % len(KINDS)], rng)
        failed = violates(m, game) if m is not None else set()
        if not failed:
            continue
        bad += 1
        unsafe += bool(failed - {"fairness"})
        by_traces = killed(b, m, examples, length)
        by_explore = bound is not None and explored(b, m, bound)
        dead += by_traces
        found += by_explore
        either += by_traces or by_explore
    return bad, dead, unsafe, found, either


def _report(name, bad, dead, how="traces"):
    rate = dead / bad if bad else 0.0
    print(f"\nmutation {name} ({how}): {dead}/{bad} violating mutants killed "
          f"({100 * rate:.1f} %)")
    return rate


def test_mutants_of_the_grid_robot_are_killed():
    bad, dead, unsafe, found, either = kill_rate("grid_robot.gr1", 12, examples=40,
                                                 length=20, bound=5000)
    assert bad >= 10 and 5 <= unsafe < bad  # some mutants break liveness only
    assert _report("grid_robot.gr1", bad, dead) >= 0.95
    # exploration judges safety and fair cycles: it catches every violating mutant
    assert found == bad, (found, bad, unsafe)


@pytest.mark.slow
def test_mutants_of_the_hsr_controller_are_killed():
    # random traces reach the mutated state and input of about half the violating
    # mutants within 100 examples per mode (a mutation sits at one input of one of
    # ~1,400 closed-loop states); the breadth-first exploration reaches all of them
    bad, dead, unsafe, found, either = kill_rate("hsr_delivery.gr1", 24, examples=100,
                                                 length=30, bound=60000)
    assert bad >= 20
    _report("hsr_delivery.gr1", bad, dead)
    _report("hsr_delivery.gr1", bad, found, "exploration")
    assert found == bad, (found, bad, unsafe)
    assert _report("hsr_delivery.gr1", bad, either, "traces or exploration") >= 0.95
