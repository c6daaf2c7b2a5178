"""Exhaustive closed-loop exploration: every legal input in every reachable state.

Random traces (`strategies.env_traces`) find bugs that many plays reach; a bug
at one input of one state out of tens of thousands is found only by luck.  A
controller is deterministic, so its closed loop with the spec's environment is
a graph over (spec state, controller memory), and `explore` walks it breadth
first, treating the controller as a black box:

    for each state reached (shortest path first):
        for each next input the assumptions allow there (rho_e, from the BDDs):
            a fresh controller replays the path, takes the input, and the step
            is judged like any other (sys safety, ranges, refusals: `run.py`)

The controller's memory comes from `run.memory_probe` (`node`, a C controller's
state buffer, else `state`), or from `memory=`; without one, two plays that
reach the same spec state count as the same state, which can miss bugs that
depend on hidden memory (the function says so in `Exploration.exact`).  Each
transition costs a replay of its path, which is why the exploration is bounded
by `max_transitions`; a transition the monitor has judged before is a dictionary
look-up (`SpecModel.transitions`).  The first violation raises
`CounterexampleError` with a shortest trace (breadth first); justice goals are
not judged (no lassos: use the `fair` mode of `env_traces`).

This is a bounded model check of a black-box controller, not a proof: it covers
what it reached within the bound (`Exploration.complete` says whether it
reached everything).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Mapping

from .model import Move, SpecModel, model_of
from .run import ClosedLoop, memory_probe

__all__ = ["explore", "Exploration"]


@dataclass
class Exploration:
    """What `explore` covered."""

    states: int  # closed-loop states reached (spec state, controller memory)
    transitions: int  # (state, input) pairs taken and judged
    complete: bool  # every reachable state expanded within the bound
    exact: bool  # the controller's memory was part of the state
    dead_ends: int  # transitions into a state the environment cannot move from


def _legal(model: SpecModel, key: tuple) -> list[Move]:
    """Every next input rho_e allows in `key` (the last of the model's tiers)."""
    cache = model.__dict__.setdefault("_explore_legal", {})
    got = cache.get(key)
    if got is None:
        b = model.bdd
        r = b.bdd.let(model.assignment(key), model._tiers[-1])
        got = model._enumerate(r) if r != b.false else []
        cache[key] = got
    return got


def _initial(model: SpecModel) -> list[Move]:
    """Every initial input the environment's initial condition allows."""
    cache = model.__dict__
    if "_explore_initial" not in cache:
        u = model._init_tiers[-1]
        cache["_explore_initial"] = model._enumerate(u, primed=False) \
            if u != model.bdd.false else []
    return cache["_explore_initial"]


def _frozen(value):
    """A hashable form of a memory value (a mapping becomes its sorted items)."""
    if isinstance(value, Mapping):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, (list, set)):
        return tuple(_frozen(v) for v in value)
    return value


def explore(spec, make_controller: Callable[[], object], *, max_transitions: int = 100_000,
            memory: Callable[[object], object] | None = None) -> Exploration:
    """Walk the closed loop of `make_controller()` breadth first (module docstring).

    `spec`: a path, `Game`, `SpecBundle` or `SpecModel`; `make_controller`: a
    function returning a fresh controller; `memory(controller)`: its memory, when
    `run.memory_probe` cannot read it.  Raises `CounterexampleError` on the first
    violation; returns an `Exploration` otherwise."""
    model = model_of(spec)

    def probe_of(ctl):
        if memory is not None:
            return lambda: _frozen(memory(ctl))
        return memory_probe(ctl)

    exact = True
    seen: set = set()
    queue: deque = deque()  # (path of moves, initial move first; the state it reaches)
    taken = dead = 0
    for m in _initial(model):
        if taken >= max_transitions:
            return Exploration(len(seen), taken, False, exact, dead)
        ctl = make_controller()
        loop = ClosedLoop(model, ctl, mode="explore")
        loop.reset(m)
        taken += 1
        probe = probe_of(ctl)
        exact &= probe is not None
        if loop.key is None:
            dead += 1
            continue
        node = (loop.key, probe() if probe else None)
        if node not in seen:
            seen.add(node)
            queue.append(((m,), loop.key))
    while queue:
        path, here = queue.popleft()
        for m in _legal(model, here):
            if taken >= max_transitions:
                return Exploration(len(seen), taken, False, exact, dead)
            ctl = make_controller()
            loop = ClosedLoop(model, ctl, mode="explore")
            loop.reset(path[0])
            for p in path[1:]:
                loop.step(p)
            loop.step(m)
            taken += 1
            if loop.key is None:
                dead += 1
                continue
            probe = probe_of(ctl)
            node = (loop.key, probe() if probe else None)
            if node not in seen:
                seen.add(node)
                queue.append((path + (m,), loop.key))
    return Exploration(len(seen), taken, True, exact, dead)
