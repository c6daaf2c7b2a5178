"""The environment's side of a spec, prepared for drawing traces: regions, move lists, caches.

A trace test plays the environment against a controller.  The environment
moves first (it picks the next inputs x' allowed by rho_e in the current
closed-loop state), then the controller answers.  Picking any legal input is not
enough: in the HSR spec most states are *dead ends*, states where the
assumptions leave the environment no legal move at all (the system is then
released, and the trace ends).  Uniformly random legal inputs walk into one
within a few steps.

The environment cannot know the controller's answer in advance, and it cannot
survive against every correct controller either (a correct controller may step
into a dead end: the game counts that as a win of the system), so the model
computes, on the game's BDDs,

    Live = nu Z. dom & exists x'. rho_e & exists y'. (rho_s & Z')

the states from which the environment can move for ever *if the controller
cooperates*, and offers the moves of three tiers, the first one not empty:

    robust(s, x')  = rho_e & exists y'. (rho_s & Live')  &  forall y'. (rho_s -> Live')
                     (whatever legal answer the controller gives, the play stays in Live)
    live(s, x')    = rho_e & exists y'. (rho_s & Live')
    legal(s, x')   = rho_e

Initial inputs are tiered the same way over theta_e, theta_s and dom.  At trace
time the closed-loop state is known (the trace is realised step by step against
the controller), so the move list of a state is the BDD of its tier restricted
to that state, enumerated once and cached by the state's codes.

Fair traces pursue the environment's justice goals one at a time: for goal i,
with J the goal as a step predicate (a goal over current values is read on the
state entered, as `SpecMonitor` judges it), the layers

    A_0 = exists x'. rho_e & exists y'. (rho_s & J & Live')
    A_k = A_{k-1} | exists x'. rho_e & exists y'. (rho_s & Live' & A_{k-1}')

rank the states by their (cooperative) distance to the goal, and in a state of
layer k the moves are those that can enter layer k - 1 (or satisfy J when
k = 0).  Adversarial traces order the robust/live moves by how easy it is for
the controller to go wrong: the share of its legal answers y' that leave the
system's winning region W (from `specc.synth.solve`), then by how few legal
answers there are.

Every list is sorted by input codes (spec order, each variable's code: Booleans
false first, integers by value, enumerations in declaration order), so a
choice index means the same input in every run.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Mapping, Sequence

from specc.compiler import Game, SpecMonitor
from specc.synth import pipeline, solve

__all__ = ["SpecModel", "Move", "load", "model_of"]


@dataclass(frozen=True)
class Move:
    """One next input of the environment: spec values, and codes (for keys and order)."""

    values: Mapping  # public input name -> spec value
    codes: tuple  # the codes of the public inputs, spec order


class SpecModel:
    """A compiled spec with everything a trace test needs, computed once (module docstring).

    Build it with `load(path)` or `SpecModel(game)`; every function of
    `specc.testing` also accepts a `Game`, an object with a `game` attribute (a
    `specc.controllers.SpecBundle`) or a path, and prepares (and caches) the
    model itself."""

    def __init__(self, game: Game):
        b = game.bdd
        self.bdd = b
        self.spec = game.spec
        self.file = game.spec.file
        self.variables = list(game.variables)
        self.names = tuple(v.name for v in self.variables)
        pub = [v for v in self.variables if not (v.monitor or v.name.startswith("__"))]
        self.inputs = [v for v in pub if v.owner == "env"]
        self.outputs = [v for v in pub if v.owner == "sys"]
        self.input_names = tuple(v.name for v in self.inputs)
        self.output_names = tuple(v.name for v in self.outputs)
        self._xp = list(game.xp)
        self._x = list(game.x)
        self._yp = list(game.yp)
        self._y = list(game.y)
        # ---- the regions (module docstring)
        rho_e, rho_s, dom = game.rho_env, game.rho_sys, game.dom
        self._rho_s = rho_s
        live = dom
        while True:
            nxt = dom & b.and_exists(rho_e, b.and_exists(rho_s, game.prime(live), self._yp),
                                     self._xp)
            if nxt == live:
                break
            live = nxt
        self.live = live
        live_p = game.prime(live)
        coop = rho_e & b.and_exists(rho_s, live_p, self._yp)
        robust = coop & ~b.and_exists(rho_s, ~live_p, self._yp)
        # the answers of a correct controller stay in W; good ones avoid immediate dead ends
        self.winning = solve(game, early_stop=False, keep_iterates=False).winning
        self._winning_p = game.prime(self.winning)
        alive_p = game.prime(b.exist(self._xp, rho_e))
        good = rho_s & self._winning_p & alive_p  # the answers of a good controller
        careful = coop & ~b.and_exists(good, ~live_p, self._yp)
        self._tiers = (robust, careful, coop, rho_e)
        self._good, self._good_live = good, good & live_p
        self._live_p = live_p
        th = game.env_init & game.env_dom
        ths = game.sys_init & dom
        i_coop = th & b.exist(self._y, ths & live)
        i_robust = i_coop & b.forall(self._y, ~ths | live)
        self._init_tiers = (i_robust, i_coop, th)
        # env justice goals as step predicates over (s, s')
        self.env_goals = []  # (name, BDD over (s, x', y'))
        for name, j in game.env_justice:
            if j == b.true and name == "true":
                continue
            reads_next = any(bit.endswith("'") for bit in b.support(j))
            self.env_goals.append((name, j if reads_next else game.prime(j)))
        self._goal_layers = [self._layers(game, j) for _n, j in self.env_goals]
        # ---- the caches, by state key (the codes of every variable, `names` order)
        self._moves: dict = {}
        self._goal_moves: dict = {}
        self._hard_moves: dict = {}
        self._extremes: dict = {}
        self._safest: dict = {}
        self._initial: list[Move] | None = None
        self._dead: dict = {}
        self._can_move = b.exist(self._xp, rho_e)
        self.transitions: dict = {}  # (key, input codes, outputs) -> verdict (`run.py`)
        self.starts: dict = {}  # (input codes, outputs) -> verdict
        self.shared_monitor = SpecMonitor(self.spec)  # positioned before each use
        self._bit_maps = [self._bit_map(v) for v in self.variables]

    # ---- construction helpers
    def _layers(self, game: Game, j) -> list:
        """[(layer states A_k, moves into A_{k-1} (k = 0: satisfying J))]."""
        b = self.bdd
        rho_e = game.rho_env
        step0 = rho_e & b.and_exists(self._rho_s, j & self._live_p, self._yp)
        layers = [(b.exist(self._xp, step0), step0)]
        reach = layers[0][0]
        while True:
            step = rho_e & b.and_exists(self._rho_s, self._live_p & game.prime(reach), self._yp)
            new = reach | b.exist(self._xp, step)
            if new == reach:
                return layers
            layers.append((new, step))
            reach = new

    @staticmethod
    def _bit_map(v) -> tuple[list[dict[str, bool]], int]:
        """code -> {bit: value} for one variable (codes as the monitor keeps them)."""
        lo = v.lo if v.kind == "int" else 0
        size = 2 if v.kind == "bool" else (len(v.values) if v.kind == "enum" else v.hi - v.lo + 1)
        return [{bit: bool((c >> i) & 1) for i, bit in enumerate(v.bits)}
                for c in range(size)], lo

    def assignment(self, key: Sequence) -> dict:
        """The current-state bit assignment of a state key."""
        out = {}
        for (table, lo), code in zip(self._bit_maps, key):
            out.update(table[int(code) - lo])
        return out

    def _enumerate(self, u, primed: bool = True) -> list[Move]:
        b = self.bdd
        bits = self._xp if primed else self._x
        moves = []
        for a in b.pick_iter(u, bits):
            vals: dict[str, bool | int | str] = {}
            codes: list[int] = []  # (a bool code is a bool)
            for v in self.inputs:
                names = v.next_bits if primed else v.bits
                code = sum(1 << i for i, n in enumerate(names) if a.get(n, False))
                if v.kind == "bool":
                    vals[v.name] = bool(code)
                    codes.append(bool(code))
                elif v.kind == "enum":
                    vals[v.name] = v.values[code]
                    codes.append(code)
                else:
                    vals[v.name] = v.lo + code
                    codes.append(v.lo + code)
            moves.append(Move(vals, tuple(codes)))
        moves.sort(key=lambda m: tuple(int(c) for c in m.codes))
        # an env monitor's next bits are a function of the current state: one move each
        out, seen = [], set()
        for m in moves:
            if m.codes not in seen:
                seen.add(m.codes)
                out.append(m)
        return out

    # ---- what the environment may do
    def initial_moves(self) -> list[Move]:
        """The initial inputs of the first non-empty tier (robust, live, legal)."""
        if self._initial is None:
            self._initial = []
            for u in self._init_tiers:
                if u != self.bdd.false:
                    self._initial = self._enumerate(u, primed=False)
                    break
        return self._initial

    def moves(self, key: tuple) -> list[Move]:
        """The next inputs offered in the state `key` (the first non-empty tier); [] at a dead end."""
        got = self._moves.get(key)
        if got is None:
            a = self.assignment(key)
            got = []
            for u in self._tiers:
                r = self.bdd.bdd.let(a, u)
                if r != self.bdd.false:
                    got = self._rank(a, self._enumerate(r))
                    break
            self._moves[key] = got
        return got

    def is_dead_end(self, key: tuple) -> bool:
        """Does the environment have no legal move (rho_e) in the state `key`?"""
        got = self._dead.get(key)
        if got is None:
            b = self.bdd
            got = self._dead[key] = b.bdd.let(self.assignment(key), self._can_move) == b.false
        return got

    def _rank(self, a: dict, moves: list[Move]) -> list[Move]:
        """Safest first: by the share of a good controller's answers that stay in Live."""
        if len(moves) < 2:
            return moves
        b = self.bdd
        good, live = b.bdd.let(a, self._good), b.bdd.let(a, self._good_live)
        scored = []
        for i, m in enumerate(moves):
            xa = self._next_assignment(m)
            n = b.count(b.bdd.let(xa, good), self._yp) if good != b.false else 0
            k = b.count(b.bdd.let(xa, live), self._yp) if live != b.false else 0
            scored.append((-(k / n) if n else 0.0, i, m))
        scored.sort(key=lambda t: (t[0], t[1]))
        best = scored[0][0]
        ranked = [m for _s, _i, m in scored]
        # keyed by the list's id, with the list itself kept (an id is reused once its
        # object is freed, and the naive benchmark frees every list)
        self._safest[id(ranked)] = (ranked, ranked[:sum(1 for s, _i, _m in scored if s == best)])
        return ranked

    def safest(self, moves: list[Move]) -> list[Move]:
        """The leading moves of a `moves` list that share its best rank."""
        got = self._safest.get(id(moves))
        return got[1] if got is not None and got[0] is moves else moves

    def _next_assignment(self, m: Move) -> dict:
        return {bit + "'": on for v in self.inputs for bit, on in v.encode(m.values[v.name]).items()}

    def goal_moves(self, key: tuple, goal: int) -> list[Move]:
        """Moves toward env goal `goal` (module docstring); the plain moves off its layers."""
        k = (key, goal)
        got = self._goal_moves.get(k)
        if got is None:
            a = self.assignment(key)
            got = None
            for states, step in self._goal_layers[goal]:
                if self.bdd.bdd.let(a, states) == self.bdd.true:
                    r = self.bdd.bdd.let(a, step)
                    got = self._enumerate(r) if r != self.bdd.false else None
                    break
            if not got:
                got = self.moves(key)
            self._goal_moves[k] = got
        return got

    def hard_moves(self, key: tuple) -> list[Move]:
        """The moves of `moves(key)`, hardest for the controller first (module docstring)."""
        got = self._hard_moves.get(key)
        if got is None:
            moves = self.moves(key)
            b = self.bdd
            r = b.bdd.let(self.assignment(key), self._rho_s)
            lose = r & ~self._winning_p
            scored = []
            for m in moves:
                xa = self._next_assignment(m)
                allowed = b.count(b.bdd.let(xa, r), self._yp) if r != b.false else 0
                bad = b.count(b.bdd.let(xa, lose), self._yp) if lose != b.false else 0
                share = bad / allowed if allowed else 1.0
                scored.append((-share, allowed, m))
            scored.sort(key=lambda t: (t[0], t[1]))
            got = [m for _s, _a, m in scored]
            self._hard_moves[key] = got
        return got

    def extreme(self, moves: list[Move], var: int, high: bool) -> Move:
        """The first move whose input `var` takes its least (greatest) value among `moves`."""
        k = (id(moves), var, high)
        got = self._extremes.get(k)
        if got is None or got[0] is not moves:
            pick = (max if high else min)(moves, key=lambda m: int(m.codes[var]))
            got = (moves, pick)
            self._extremes[k] = got
        return got[1]

    def monitor(self) -> SpecMonitor:
        """A fresh monitor of the spec's properties."""
        return SpecMonitor(self.spec)

    def cache_info(self) -> dict:
        return {"states": len(self._moves), "goal_states": len(self._goal_moves),
                "hard_states": len(self._hard_moves)}


def load(path: str | os.PathLike, *, defines: Mapping[str, int | bool] | None = None,
         fmt: str | None = None, backend: str = "cudd") -> SpecModel:
    """Read and compile the spec at `path` (.gr1 or Slugs' formats) into a `SpecModel`
    (`synth.pipeline.load`: read as the CLI reads it, with the same errors)."""
    return SpecModel(pipeline.load(path, fmt=fmt, defines=defines, backend=backend).game)


_CACHE: dict[int, SpecModel] = {}


def model_of(spec) -> SpecModel:
    """A `SpecModel` for a model, a `Game`, an object with `.game`, or a path (cached per game)."""
    if isinstance(spec, SpecModel):
        return spec
    if isinstance(spec, (str, os.PathLike)):
        return load(spec)
    game = getattr(spec, "game", spec)
    if not isinstance(game, Game):
        raise TypeError(f"expected a SpecModel, a Game, a SpecBundle or a path, not "
                        f"{type(spec).__name__}")
    got = _CACHE.get(id(game))
    if got is None:
        import weakref
        got = _CACHE[id(game)] = SpecModel(game)
        weakref.finalize(game, _CACHE.pop, id(game), None)
    return got
