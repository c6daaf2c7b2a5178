"""Mutation testing of specc.testing: broken controllers must be caught.

Mutants of a synthesized, minimised machine (flip an output bit, drop a
refill, redirect a transition, delay a move) run through
`InterpretedController(machine, game=...)`.  The symbolic verifier
(`specc.synth.verify.check`) decides which mutants violate the spec; among
those, `specc.testing` must kill at least 95 % within a bounded number of
examples per mode.  The default run mutates the grid robot; the HSR delivery
machine (each verification takes seconds) is marked slow.
"""
from __future__ import annotations

import pathlib
import random

import pytest
from hypothesis import HealthCheck, given, settings

from specc.controllers import SpecBundle
from specc.synth import verify
from specc.synth.interpret import InterpretedController
from specc.testing import CounterexampleError, check_controller, env_traces

ROOT = pathlib.Path(__file__).resolve().parent.parent
CI = dict(derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
KINDS = ("flip", "drop_refill", "redirect", "delay")


def _copy(machine):
    m = machine.copy()
    for n in m:
        m.nodes[n]["state"] = dict(m.nodes[n]["state"])
    for u, v in m.edges:
        m.edges[u, v]["inputs"] = list(m.edges[u, v]["inputs"])
    return m


def _move_input(m, n, s, t, x):
    """On input `x` node `n` goes to `t` instead of `s`."""
    m.edges[n, s]["inputs"].remove(x)
    if not m.edges[n, s]["inputs"]:
        m.remove_edge(n, s)
    if m.has_edge(n, t):
        m.edges[n, t]["inputs"].append(x)
    else:
        m.add_edge(n, t, inputs=[x])


def mutant(machine, game, kind: str, rng: random.Random):
    """One mutant of `kind`, or None when the machine offers no place for it."""
    m = _copy(machine)
    nodes = sorted(m)
    if kind == "flip":
        n = rng.choice(nodes)
        var = game.var(rng.choice(sorted(m.nodes[n]["state"])))
        st = m.nodes[n]["state"]
        if var.kind == "bool":
            st[var.name] = not st[var.name]
        else:
            others = [v for v in var.domain() if v != st[var.name]]
            st[var.name] = rng.choice(others)
        return m
    if kind == "drop_refill":
        full = [n for n in nodes if m.nodes[n]["state"].get("refill", 0) > 0]
        if not full:
            return None
        m.nodes[rng.choice(full)]["state"]["refill"] = 0
        return m
    edges = sorted(m.edges)
    if not edges:
        return None
    n, s = rng.choice(edges)
    x = rng.choice(m.edges[n, s]["inputs"])
    if kind == "redirect":  # to another node with a different answer
        t = rng.choice([t for t in nodes if t != s] or [s])
    else:  # delay: stay where the controller was, repeating its outputs
        t = n
    if t == s:
        return None
    _move_input(m, n, s, t, x)
    return m


def violates(m, game) -> bool:
    try:
        verify.check(m, game=game)
    except verify.VerificationError:
        return True
    return False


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


def kill_rate(name: str, n: int, examples: int, length: int, seed: int = 0):
    b = SpecBundle.from_file(str(ROOT / "examples" / name))
    machine, game = b.machine, b.game
    rng = random.Random(seed)
    bad = dead = 0
    tried = 0
    while bad < n and tried < 6 * n:
        tried += 1
        m = mutant(machine, game, KINDS[tried % len(KINDS)], rng)
        if m is None or not violates(m, game):
            continue
        bad += 1
        dead += killed(b, m, examples, length)
    return bad, dead


def _report(name, bad, dead):
    rate = dead / bad if bad else 0.0
    print(f"\nmutation {name}: {dead}/{bad} violating mutants killed ({100 * rate:.1f} %)")
    return rate


def test_mutants_of_the_grid_robot_are_killed():
    bad, dead = kill_rate("grid_robot.gr1", 12, examples=40, length=20)
    assert bad >= 10
    assert _report("grid_robot.gr1", bad, dead) >= 0.95


@pytest.mark.slow
def test_mutants_of_the_hsr_controller_are_killed():
    bad, dead = kill_rate("hsr_delivery.gr1", 24, examples=100, length=30)
    assert bad >= 20
    assert _report("hsr_delivery.gr1", bad, dead) >= 0.95
