"""The independent strategy verifier (`specc.synth.verify`).

1. Extracted strategies pass, symbolic and explicit, for the examples (every
   initial reading under which they are realizable) and for random realizable
   specs drawn by `specgen.py`.
2. Injected faults are caught: mutants of extracted strategies (an output
   flipped, a transition redirected or dropped, the memory changed, an initial
   state added or removed) are judged by a ground truth that shares no code with
   the verifier, and the verifier must reject exactly the mutants that violate
   the spec, check by check, and accept the harmless ones.

The ground truth (`ground_truth`) evaluates the spec's IR formulas on explicit
values with the oracle's evaluator (`oracle.py`, no BDDs, no bits), walks the
machine's reachable steps for the initial, moves and safety checks, and decides
fairness by turning the closed loop into a one-player parity game (the oracle's
counter reduction of GR(1) to three priorities) solved by Zielonka's algorithm.
A mutated symbolic relation is first enumerated into a machine by brute force
(`enumerate_relation`, every state and memory value).  Counterexamples the
verifier gives are replayed against the ground truth too.
"""
from __future__ import annotations

import dataclasses
import random
from collections import deque

import networkx as nx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import oracle
import specgen
from specc import SpeccError
from specc.compiler import build_game, classify, elaborate
from specc.lang import parse
from specc.synth import SEMANTICS, InitSemantics, solve
from specc.synth.machine import Machine, State, Transition
from specc.synth.strategy import MEMORY, explicit, extract
from specc.synth.minimize import minimize
from specc.synth.verify import (CHECKS, NODE, Verification, VerificationError, check,
                                expand_minimized, verify_machine, verify_relation,
                                verify_strategy)

from conftest import RING, ROOT, compile_example

EXAMPLES = sorted(p.name for p in (ROOT / "examples").glob("*.gr1"))
SETTINGS = dict(derandomize=True, database=None, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


# ---- building blocks ---------------------------------------------------------------

@dataclasses.dataclass
class Case:
    text: str
    gr1: object
    game: object
    sem: str
    strategy: object
    machine: Machine
    ex: oracle.ExplicitGame


def make_case(text: str, sem: str, seed: int = 0, backend: str = "cudd") -> Case | None:
    gr1 = classify(elaborate(parse(text)))
    game = build_game(gr1, backend=backend)
    sol = solve(game, init=sem)
    if not sol.realizable:
        return None
    strategy = extract(game, sol, seed=seed)
    return Case(text, gr1, game, sem, strategy, explicit(strategy), oracle.ExplicitGame(gr1))


def verdicts(result: Verification) -> dict[str, bool]:
    """check name -> violated?"""
    return {name: not c.passed for name, c in result.checks.items()}


# ---- the ground truth ----------------------------------------------------------------

def _well_formed(ex: oracle.ExplicitGame, machine: Machine) -> bool:
    for s in machine.states:
        values = s.values
        for v in ex.variables:
            x = values.get(v.name)
            if not any(x == d and type(x) is type(d) for d in v.domain()):
                return False
    return True


def ground_truth(ex: oracle.ExplicitGame, machine: Machine, sem: str) -> dict[str, bool]:
    """check name -> violated?, decided on explicit values without BDDs."""
    if not _well_formed(ex, machine):
        return {name: True for name in CHECKS}
    state = {n: tuple(s.values[v.name] for v in ex.variables)
             for n, s in enumerate(machine.states)}
    out = {"wellformed": False}

    # initial: the nodes the environment can start in, and the reading's coverage
    starts = [n for n, s in enumerate(machine.states) if s.initial and ex.theta_e(state[n])]
    covered = {state[n] for n in starts}
    if not all(ex.theta_s(state[n]) for n in starts):
        out["initial"] = True
    elif sem == "forall-exists":
        out["initial"] = not all(any(ex.join(xv, yv) in covered for yv in ex.sys_values)
                                 for xv in ex.env_values
                                 if ex.theta_e(ex.join(xv, ex.sys_values[0])))
    elif sem == "forall-forall":
        out["initial"] = not all(s in covered for s in ex.states
                                 if ex.theta_e(s) and ex.theta_s(s))
    elif sem == "exists-forall":
        out["initial"] = not any(all(ex.join(xv, yv) in covered for xv in ex.env_values
                                     if ex.theta_e(ex.join(xv, yv)))
                                 for yv in ex.sys_values)
    else:
        out["initial"] = not covered

    # moves and safety: the steps with a legal input, from the reachable nodes
    env_moves = ex.__dict__.setdefault("_env_moves", {})  # memoised per spec
    labels = ex.__dict__.setdefault("_labels", {})

    def label(s, t):
        """(sys safety, env goals, sys goals) on the step s -> t."""
        if (s, t) not in labels:
            c, n = ex.cur(s), ex.cur(t)
            labels[s, t] = (all(oracle.evaluate(f, c, n) for f in ex.sys_safety),
                            [oracle.evaluate(f, c, n) for f in ex.env_goals],
                            [oracle.evaluate(f, c, n) for f in ex.sys_goals])
        return labels[s, t]

    steps = {}  # u -> [v] along legal inputs
    seen, queue = set(starts), deque(starts)
    stuck = unsafe = False
    while queue:
        u = queue.popleft()
        s = state[u]
        if s not in env_moves:
            env_moves[s] = set(ex.env_moves(s))
        legal = env_moves[s]
        steps[u] = []
        answered = set()
        for v in machine.successors(u):
            xv = ex.env_part(state[v])
            if xv not in legal:
                continue
            answered.add(xv)
            steps[u].append(v)
            if not label(s, state[v])[0]:
                unsafe = True
            if v not in seen:
                seen.add(v)
                queue.append(v)
        if answered != legal:
            stuck = True
    out["moves"], out["safety"] = stuck, unsafe

    # fairness: the environment (owning every node) wins the one-player parity game
    # iff some play meets every env goal infinitely often and some sys goal finitely often
    ne, ns = len(ex.env_goals), len(ex.sys_goals)
    g = nx.DiGraph()
    g.add_node(oracle.SYS_WINS, player=oracle.ENV, priority=0)
    g.add_edge(oracle.SYS_WINS, oracle.SYS_WINS)
    roots = [("N", n, 0, 0, 0) for n in starts]
    todo = deque(roots)
    for r in roots:
        g.add_node(r, player=oracle.ENV, priority=0)
    while todo:
        node = todo.popleft()
        _, u, i, j, _p = node
        if not steps[u]:
            g.add_edge(node, oracle.SYS_WINS)  # no infinite play from here
        for v in steps[u]:
            _safe, env_goals, sys_goals = label(state[u], state[v])
            env_ok, sys_ok = env_goals[i], sys_goals[j]
            i2, j2 = ((i + 1) % ne if env_ok else i), ((j + 1) % ns if sys_ok else j)
            p = 2 if sys_ok and j + 1 == ns else 1 if env_ok and i + 1 == ne else 0
            w = ("N", v, i2, j2, p)
            if w not in g:
                g.add_node(w, player=oracle.ENV, priority=p)
                todo.append(w)
            g.add_edge(node, w)
    _w0, w1 = oracle.zielonka(g)
    out["fairness"] = any(r in w1 for r in roots)
    return out


def enumerate_relation(case: Case, relation, init) -> Machine:
    """The machine of a symbolic relation, by brute force over states and memory."""
    game, mem = case.game, case.strategy.memory
    b = game.bdd
    cur = game.x + game.y + mem.bits
    nxt = game.xp + game.yp + mem.next_bits
    to_cur = dict(zip(nxt, cur))
    ids: dict = {}  # sorted bits -> state id, in the order found
    found: list[dict] = []  # per state: its bits, values, goal, initial and successors

    def add(a, initial):
        k = tuple(sorted(a.items()))
        if k not in ids:
            ids[k] = len(found)
            found.append({"bits": a, "values": game.decode(a), "initial": initial,
                          "goal": mem.decode(a) if mem.nbits else 0, "succ": {}})
        elif initial:
            found[ids[k]]["initial"] = True
        return ids[k]

    todo = [add(dict(a), True) for a in b.pick_iter(init, cur)]
    done = set()
    while todo:
        k = todo.pop()
        if k in done:
            continue
        done.add(k)
        succ = b.bdd.let(found[k]["bits"], relation)
        for c in b.pick_iter(succ, nxt):
            w = add({to_cur[n]: v for n, v in c.items()}, False)
            found[k]["succ"].setdefault(w)
            todo.append(w)
    return Machine(spec=game.spec.file, init=InitSemantics.parse(case.sem),
                   variables=tuple(v.name for v in game.variables),
                   inputs=tuple(v.name for v in game.variables if v.owner == "env"),
                   outputs=tuple(v.name for v in game.variables if v.owner == "sys"),
                   states=tuple(State(f["values"], (f["goal"],), f["initial"]) for f in found),
                   transitions=tuple(tuple(Transition(w) for w in f["succ"]) for f in found))


# ---- counterexamples replayed --------------------------------------------------------

def replay(case: Case, machine: Machine, result: Verification) -> None:
    """Every counterexample of an explicit check is a real play of the machine."""
    ex = case.ex
    for c in result.failures:
        cx = c.counterexample
        if cx is None or not cx.trace:
            continue
        nodes = [s[NODE] for s in cx.trace]
        assert machine.states[nodes[0]].initial, c.name
        for s in cx.trace:
            assert {k: v for k, v in s.items() if k not in (NODE, MEMORY)} == \
                machine.states[s[NODE]].values
        for u, v in zip(nodes, nodes[1:]):
            assert v in machine.successors(u), (c.name, u, v)
        val = [tuple(s[v.name] for v in ex.variables) for s in cx.trace]
        for s, t in zip(val, val[1:]):
            assert ex.env_part(t) in ex.env_moves(s), (c.name, "an illegal input in the trace")
        if c.name == "safety":
            s, t = val[-2], val[-1]
            assert ex.sys_part(t) not in ex.sys_moves(s, ex.env_part(t))
        elif c.name == "moves":
            xv = tuple(cx.inputs[v.name] for v in ex.env_vars)
            assert xv in ex.env_moves(val[-1])
            assert all(tuple(machine.states[w].values[v.name] for v in ex.env_vars) != xv
                       for w in machine.successors(nodes[-1]))
        elif c.name == "fairness":
            assert nodes[cx.loop] in machine.successors(nodes[-1])
            cycle = list(zip(val[cx.loop:], val[cx.loop + 1:] + [val[cx.loop]]))
            assert ex.env_part(val[cx.loop]) in ex.env_moves(val[-1])
            cur = [(ex.cur(s), ex.cur(t)) for s, t in cycle]
            for f in ex.env_goals:
                assert any(oracle.evaluate(f, a, b) for a, b in cur), "an env goal is missing"
            j = [name for name, _u in case.game.sys_justice].index(cx.goal)
            assert not any(oracle.evaluate(ex.sys_goals[j], a, b) for a, b in cur)


# ---- 1. extracted strategies pass ------------------------------------------------------

def _assert_passes(result: Verification) -> None:
    assert result.passed, result.report()


@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_pass(name):
    game = compile_example(name)
    realizable = 0
    for sem in SEMANTICS:
        sol = solve(game, init=sem)
        if not sol.realizable:
            continue
        realizable += 1
        strategy = extract(game, sol)
        assert check(strategy).passed  # raises VerificationError with the report
        if name == "hsr_delivery.gr1" and sem != SEMANTICS[0]:
            continue  # the explicit machine has 10^4 states: one reading is enough
        machine = explicit(strategy)
        assert check(machine, game=game, init=sem).passed
        if name != "hsr_delivery.gr1":  # (HSR: test_minimized_hsr, marked slow)
            assert check(minimize(machine, hide_monitors=True), game=game, init=sem).passed
    assert realizable


def test_random_realizable_specs_pass():
    count = {"specs": 0}

    @settings(max_examples=120, **SETTINGS)
    @given(specgen.specs(), st.sampled_from(SEMANTICS), st.integers(0, 3))
    def run(text, sem, seed):
        case = make_case(text, sem, seed)
        if case is None:  # not `assume`: its exception would keep the BDDs in a cycle
            return
        count["specs"] += 1
        _assert_passes(verify_strategy(case.strategy))
        _assert_passes(verify_machine(case.game, case.machine, init=sem))
        assert not any(ground_truth(case.ex, case.machine, sem).values()), text
        small = minimize(case.machine, hide_monitors=True)
        _assert_passes(verify_machine(case.game, small, init=sem))

    run()
    assert count["specs"] >= 60


def test_autoref_backend():
    @settings(max_examples=20, **SETTINGS)
    @given(specgen.specs())
    def run(text):
        case = make_case(text, "forall-exists", backend="autoref")
        if case is None:
            return
        _assert_passes(verify_strategy(case.strategy))
        _assert_passes(verify_machine(case.game, case.machine))

    run()


# ---- 2. injected faults ------------------------------------------------------------------

def _other_value(rng: random.Random, var, value):
    return rng.choice([d for d in var.domain() if d != value])


MACHINE_FAULTS = ("output", "redirect", "cycle", "drop", "initial", "goal", "input")
RELATION_FAULTS = ("output", "memory", "redirect", "drop", "init-drop", "init-add", "freeze")


def _edges(m: Machine) -> list[tuple[int, int]]:
    return sorted((u, t.target) for u, ts in enumerate(m.transitions) for t in ts)


def _redirected(m: Machine, u: int, v: int, w: int | None) -> Machine:
    """`m` with the move u -> v dropped (w None) or redirected to w (as the last move)."""
    moves = [t for t in m.transitions[u] if t.target != v]
    if w is not None and all(t.target != w for t in moves):
        moves.append(Transition(w))
    return m.with_transitions({u: moves})


def mutate_machine(case: Case, rng: random.Random, kind: str) -> tuple[str, Machine]:
    """One fault of `kind` in a copy of the explicit machine."""
    m = case.machine
    nodes = list(range(len(m.states)))
    edges = _edges(m)
    ins = [v for v in case.game.variables if v.owner == "env"]
    outs = [v for v in case.game.variables if v.owner == "sys"]
    if not nodes:  # no initial state (e.g. an unsatisfiable initial condition)
        return "none", m
    if kind in ("redirect", "cycle") and edges:
        # to another node on the same inputs; "cycle": one that leads back to u
        u, v = rng.choice(edges)
        inputs = {w.name: m.states[v].values[w.name] for w in ins}
        same = [w for w in nodes if w != v
                and all(m.states[w].values[k] == x for k, x in inputs.items())]
        if kind == "cycle":
            back = nx.ancestors(m.to_networkx(), u) | {u}
            same = [w for w in same if w in back] or same
        if same:
            return "redirect", _redirected(m, u, v, rng.choice(same))
        kind = "drop"
    if kind == "drop" and edges:
        return kind, _redirected(m, *rng.choice(edges), None)
    if kind in ("initial", "goal"):
        n = rng.choice(nodes)
        s = m.states[n]
        if kind == "initial":
            return kind, m.with_states({n: dataclasses.replace(s, initial=not s.initial)})
        # a label only: never changes behaviour
        return kind, m.with_states({n: dataclasses.replace(s, goals=(rng.randrange(4),))})
    var = rng.choice(ins if kind == "input" else outs)
    n = rng.choice(nodes)
    values = dict(m.states[n].values)
    values[var.name] = _other_value(rng, var, values[var.name])
    return ("input" if kind == "input" else "output"), \
        m.with_states({n: dataclasses.replace(m.states[n], values=values)})


def _cube(game, bits: dict, primed: bool = False):
    b = game.bdd
    u = b.true
    for k, on in bits.items():
        v = b.var(k + "'" if primed else k)
        u &= v if on else ~v
    return u


def mutate_relation(case: Case, rng: random.Random, kind: str):
    """One fault of `kind` in the symbolic strategy: (kind, relation, init)."""
    s, game, m = case.strategy, case.game, case.machine
    mem = s.memory
    n_goals = len(game.sys_justice)
    b = game.bdd
    rel, init = s.relation, s.init
    edges = _edges(m)

    def node_bits(n):
        st_ = m.states[n].values
        bits = {}
        for v in game.variables:
            bits.update(v.encode(st_[v.name]))
        if mem.nbits:
            bits.update(mem.encode(m.states[n].goal))
        return bits

    if kind == "freeze":  # the memory never changes
        if not mem.nbits:
            return kind, rel, init
        same = b.true
        for c, p in zip(mem.bits, mem.next_bits):
            same &= ~b.xor(b.var(c), b.var(p))
        return kind, b.exist(mem.next_bits, rel) & same, init
    if kind == "init-add":
        values = {v.name: rng.choice(v.domain()) for v in game.variables}
        bits = {}
        for v in game.variables:
            bits.update(v.encode(values[v.name]))
        if mem.nbits:
            bits.update(mem.encode(rng.randrange(n_goals)))
        return kind, rel, init | _cube(game, bits)
    if kind == "init-drop":
        starts = [n for n, st_ in enumerate(m.states) if st_.initial]
        if not starts:
            return "none", rel, init
        return kind, rel, init & ~_cube(game, node_bits(rng.choice(starts)))
    if not edges:
        return "none", rel, init
    u, v = rng.choice(edges)
    ub, vb = node_bits(u), node_bits(v)
    x_names = set(game.x)
    point = _cube(game, ub) & _cube(game, {k: x for k, x in vb.items() if k in x_names},
                                    primed=True)
    rest = rel & ~point
    if kind == "drop":
        return kind, rest, init
    target = dict(vb)
    if kind == "memory":
        if n_goals < 2:
            return kind, rel, init
        target.update(mem.encode(_other_value(rng, mem, m.states[v].goal)))
    elif kind == "redirect":
        inputs = {w.name: m.states[v].values[w.name] for w in game.variables if w.owner == "env"}
        same = [w for w in range(len(m.states)) if w != v
                and all(m.states[w].values[k] == x for k, x in inputs.items())]
        if not same:
            return "drop", rest, init
        target = node_bits(rng.choice(same))
    else:  # output: another value of one output on this step
        outs = [w for w in game.variables if w.owner == "sys"]
        var = rng.choice(outs)
        values = dict(m.states[v].values)
        values[var.name] = _other_value(rng, var, values[var.name])
        for w in game.variables:
            target.update(w.encode(values[w.name]))
    y_names = set(game.y) | set(mem.bits)
    new = point & _cube(game, {k: x for k, x in target.items() if k in y_names}, primed=True)
    return kind, rest | new, init


def judge_machine(case: Case, kind: str, mutant: Machine, tally: dict) -> None:
    """The verifier rejects the mutant exactly when, and for the reasons, it is wrong."""
    truth = ground_truth(case.ex, mutant, case.sem)
    result = verify_machine(case.game, mutant, init=case.sem)
    got = verdicts(result)
    assert got == truth, f"machine {kind}: verifier {got}, ground truth {truth}\n" \
                         f"{case.text}{result.report()}"
    replay(case, mutant, result)
    _count(tally, "machine " + kind, truth)
    if any(truth.values()):
        with pytest.raises(VerificationError):
            check(mutant, game=case.game, init=case.sem)


def judge_relation(case: Case, kind: str, rel, init, tally: dict) -> None:
    machine = enumerate_relation(case, rel, init)
    truth = ground_truth(case.ex, machine, case.sem)
    mem = case.strategy.memory
    result = verify_relation(case.game, rel, init, memory=mem, init=case.sem)
    got = verdicts(result)
    assert got == truth, f"relation {kind}: verifier {got}, ground truth {truth}\n" \
                         f"{case.text}{result.report()}"
    # the explicit verifier agrees on the enumerated machine
    assert verdicts(verify_machine(case.game, machine, init=case.sem)) == truth, \
        (kind, case.text)
    _replay_symbolic(case, rel, init, result)
    _count(tally, "relation " + kind, truth)
    if any(truth.values()):
        with pytest.raises(VerificationError):
            check(dataclasses.replace(case.strategy, relation=rel, init=init), init=case.sem)


def judge_mutant(case: Case, on_machine: bool, mfault: str, rfault: str, seed: int,
                 tally: dict) -> None:
    """One mutant of `case`: its machine with the fault `mfault` (`on_machine`) or its
    relation with the fault `rfault`, judged."""
    rng = random.Random(seed)
    if on_machine:
        judge_machine(case, *mutate_machine(case, rng, mfault), tally)
    else:
        judge_relation(case, *mutate_relation(case, rng, rfault), tally)


def _count(tally: dict, kind: str, truth: dict) -> None:
    bad = any(truth.values())
    tally[kind, bad] = tally.get((kind, bad), 0) + 1
    tally["violating" if bad else "harmless"] = tally.get("violating" if bad else "harmless",
                                                          0) + 1
    for name in CHECKS:
        if truth[name]:
            tally[name] = tally.get(name, 0) + 1


def _summary(tally: dict) -> str:
    return ", ".join(f"{k}: {n}" for k, n in sorted(tally.items(), key=str))


def test_mutants_of_random_specs():
    """Faults in the strategies of random specs, machines and relations."""
    tally: dict = {}

    @settings(max_examples=300, **SETTINGS)
    @given(specgen.specs(), st.sampled_from(SEMANTICS), st.booleans(),
           st.sampled_from(MACHINE_FAULTS), st.sampled_from(RELATION_FAULTS),
           st.integers(0, 2**32 - 1))
    def run(text, sem, on_machine, mfault, rfault, seed):
        case = make_case(text, sem)
        if case is None:  # unrealizable under this reading
            return
        judge_mutant(case, on_machine, mfault, rfault, seed, tally)

    run()
    print("random-spec mutants:", _summary(tally))
    assert tally.get("violating", 0) >= 40 and tally.get("harmless", 0) >= 30, tally
    for name in ("initial", "moves", "safety"):
        assert tally.get(name, 0) >= 5, (name, _summary(tally))
    assert not tally.get(("machine goal", True)), "a goal label is not behaviour"


CURATED = {
    "arbiter": (ROOT / "examples" / "arbiter.gr1").read_text(),
    "grid_robot": (ROOT / "examples" / "grid_robot.gr1").read_text(),
    "until": (ROOT / "examples" / "until.gr1").read_text(),
    "ring": None,  # RING (conftest)
}


def test_mutants_of_the_examples():
    """Faults in the strategies of the small examples, which have several goals."""
    tally: dict = {}
    cases: dict = {}

    def case_of(name, sem):
        if (name, sem) not in cases:
            cases[name, sem] = make_case(CURATED[name] or RING, sem)
        return cases[name, sem]

    @settings(max_examples=160, **SETTINGS)
    @given(st.sampled_from(sorted(CURATED)), st.sampled_from(("forall-exists", "exists-exists")),
           st.booleans(), st.sampled_from(MACHINE_FAULTS), st.sampled_from(RELATION_FAULTS),
           st.integers(0, 2**32 - 1))
    def run(name, sem, on_machine, mfault, rfault, seed):
        judge_mutant(case_of(name, sem), on_machine, mfault, rfault, seed, tally)

    run()
    cases.clear()
    print("example mutants:", _summary(tally))
    assert tally.get("violating", 0) >= 40 and tally.get("harmless", 0) >= 20, tally
    for name in ("initial", "moves", "safety", "fairness"):
        assert tally.get(name, 0) >= 5, (name, _summary(tally))


def _replay_symbolic(case: Case, rel, init, result: Verification) -> None:
    """A symbolic counterexample is a play of the relation from an initial state."""
    game, mem = case.game, case.strategy.memory
    b = game.bdd

    def bits(s, primed=False):
        out = {}
        for v in game.variables:
            if s[v.name] is None:
                return None
            out.update(v.encode(s[v.name]))
        if mem.nbits:
            out.update(mem.encode(s[MEMORY]))
        return {k + "'" if primed else k: x for k, x in out.items()}

    for c in result.failures:
        cx = c.counterexample
        if cx is None or not cx.trace:
            continue
        first = bits(cx.trace[0])
        assert b.bdd.let(first, init & game.env_init) == b.true, c.name
        steps = list(zip(cx.trace, cx.trace[1:]))
        if cx.loop is not None:
            steps.append((cx.trace[-1], cx.trace[cx.loop]))
        for s, t in steps:
            a, n = bits(s), bits(t, primed=True)
            if n is None:  # an output outside its range: only the unsafe last step
                assert c.name == "safety"
                continue
            assert b.bdd.let({**a, **n}, rel & game.rho_env) == b.true, c.name


# ---- hand-made faults with known answers ---------------------------------------------------

def _ring_case():
    case = make_case(RING, "forall-exists")
    assert case is not None
    return case


def test_a_machine_that_stops_moving_is_unfair():
    case = _ring_case()
    m = case.machine
    # from every node at pos 3 that leaves it, stay at pos 3 instead
    for u, su in enumerate(m.states):
        if su.values["pos"] != 3:
            continue
        for v in m.successors(u):
            w = next((w for w, sw in enumerate(m.states) if sw.values ==
                      {**m.states[v].values, "pos": 3}), None)
            if w is not None and w != v:
                m = _redirected(m, u, v, w)
    result = verify_machine(case.game, m)
    assert verdicts(result) == ground_truth(case.ex, m, "forall-exists")
    assert not result.checks["fairness"].passed, result.report()
    cx = result.checks["fairness"].counterexample
    assert cx.loop is not None and cx.goal == case.game.sys_justice[0][0]
    assert all(s["pos"] == 3 for s in cx.trace[cx.loop:])
    replay(case, m, result)


def test_a_jump_breaks_safety_and_the_message_names_the_guarantee():
    case = _ring_case()
    s = case.strategy
    game = case.game
    # at pos = 0 with memory 0 answer every input with pos' = 2 (a jump)
    b = game.bdd
    at0 = game.encode({"pos": 0})
    to2 = game.encode({"pos": 2}, primed=True)
    rel = (s.relation & ~at0) | (b.exist(game.yp, s.relation & at0) & to2)
    result = verify_relation(game, rel, s.init, memory=s.memory)
    assert not result.checks["safety"].passed
    cx = result.checks["safety"].counterexample
    assert cx.trace[-2]["pos"] == 0 and cx.trace[-1]["pos"] == 2
    name = game.spec.part("sys", "safety")[0].name
    assert f"`{name}`" in cx.message
    with pytest.raises(VerificationError) as info:
        check(dataclasses.replace(s, relation=rel))
    err = info.value
    del info  # the traceback holds this frame: no reference cycle through the BDDs
    assert isinstance(err, RuntimeError) and not isinstance(err, SpeccError)
    assert "bug in specc" in str(err) and "safety" in str(err)
    assert err.result is not None and err.render().startswith("internal error")
    err.__traceback__ = None


def test_wrong_initial_reading_is_caught():
    # realizable under forall-exists with y := x, but under forall-forall every
    # initial state allowed by both must be an initial state of the controller
    text = "env x : bool\nsys y : bool\nguarantee init y <-> x\nguarantee always y' <-> x'\n"
    case = make_case(text, "forall-exists")
    assert verify_strategy(case.strategy).passed
    assert verify_strategy(case.strategy, init="exists-exists").passed
    r = verify_strategy(case.strategy, init="exists-forall")
    assert not r.checks["initial"].passed
    # drop the initial state for x = true
    game, s = case.game, case.strategy
    init = s.init & ~game.encode({"x": True})
    r = verify_relation(game, s.relation, init, memory=s.memory)
    assert not r.checks["initial"].passed
    assert "x=true" in r.checks["initial"].counterexample.message


def test_nondeterminism_is_checked_on_every_branch():
    case = _ring_case()
    game, s = case.game, case.strategy
    # allow any move rho_s allows: some of them wander away from the goals forever
    rel = game.rho_sys & game.rho_env
    r = verify_relation(game, rel, game.encode({"go": False, "pos": 0}) |
                        game.encode({"go": True, "pos": 0}), memory=None)
    assert r.checks["safety"].passed and r.checks["moves"].passed
    assert not r.checks["fairness"].passed
    cx = r.checks["fairness"].counterexample
    assert cx.loop is not None


def test_malformed_machine():
    case = _ring_case()
    m = case.machine
    n = 0
    bad = {**m.states[n].values, "pos": 7}
    m = m.with_states({n: dataclasses.replace(m.states[n], values=bad)})
    r = verify_machine(case.game, m)
    assert not r.checks["wellformed"].passed
    assert "pos" in r.checks["wellformed"].counterexample.message
    assert not r.passed


def test_stray_bits_are_malformed():
    case = _ring_case()
    game, s = case.game, case.strategy
    game.bdd.declare(["__stray"])
    r = verify_relation(game, s.relation & game.bdd.var("__stray"), s.init, memory=s.memory)
    assert not r.checks["wellformed"].passed and not r.passed


def test_environment_deadlock_is_not_a_failure():
    # the environment promises x stays false, then is free to set it: a state with
    # x true has no legal input; the controller need not answer there
    text = "env x : bool\nsys y : bool\nassume always !x\nguarantee always eventually y\n"
    case = make_case(text, "forall-exists")
    assert verify_strategy(case.strategy).passed
    assert verify_machine(case.game, case.machine).passed
    assert case.machine.dead_ends


# ---- minimised machines ------------------------------------------------------------

@pytest.mark.slow
def test_minimized_hsr():
    game = compile_example("hsr_delivery.gr1")
    machine = minimize(explicit(extract(game, solve(game))), hide_monitors=True)
    assert check(machine, game=game).passed


def test_mutants_of_minimized_machines():
    """A fault in a minimised machine is judged on the machine it stands for."""
    tally: dict = {}
    cases: dict = {}

    @settings(max_examples=60, **SETTINGS)
    @given(st.sampled_from(sorted(CURATED)), st.sampled_from(("output", "edge")),
           st.integers(0, 2**32 - 1))
    def run(name, fault, seed):
        if name not in cases:
            case = make_case(CURATED[name] or RING, "forall-exists")
            cases[name] = (case, minimize(case.machine, hide_monitors=True))
        case, small = cases[name]
        rng = random.Random(seed)
        m = small
        nodes = list(range(len(m.states)))
        n = rng.choice(nodes)
        if fault == "output":
            values = dict(m.states[n].values)
            var = case.game.var(rng.choice(sorted(values)))
            values[var.name] = _other_value(rng, var, values[var.name])
            m = m.with_states({n: dataclasses.replace(m.states[n], values=values)})
        else:  # move one input label of an edge to another edge's target
            u, v = rng.choice(_edges(m))
            moves = {t.target: list(t.inputs) for t in m.transitions[u]}  # in transition order
            labels = moves[v]
            moved = labels.pop(rng.randrange(len(labels)))
            w = rng.choice(nodes)
            if not labels:
                del moves[v]
            moves[w] = moves.get(w, []) + [moved]
            m = m.with_transitions({u: [Transition(t, tuple(xs)) for t, xs in moves.items()]})
        unfolded = expand_minimized(case.game, m)
        truth = ground_truth(case.ex, unfolded, "forall-exists")
        got = verdicts(verify_machine(case.game, m))
        assert got == truth, (name, fault)
        _count(tally, fault, truth)

    run()
    cases.clear()
    assert tally.get("violating", 0) >= 10 and tally.get("harmless", 0) >= 3, tally


def test_a_minimized_machine_must_determine_what_it_hides():
    text = "env x : bool\nsys y, z : bool\nguarantee always eventually y\n"
    case = make_case(text, "forall-exists")
    small = minimize(case.machine, hide=["z"])
    with pytest.raises(ValueError, match="hides `z`"):
        verify_machine(case.game, small)
