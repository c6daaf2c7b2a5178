"""The interpreted controller: the reference semantics of every generated controller.

`InterpretedController(source)` runs a strategy without generating code, from
either form of `strategy.py`:

    SymbolicStrategy   each step is a BDD query on `strategy.relation`
                       (nothing is enumerated: it works for any size)
    Machine            the explicit Mealy machine of `explicit(...)` (a state
                       holds the inputs that lead to it) or of `minimize(...)`
                       (a transition lists the inputs that take it), walked move
                       by move

Both follow the controller API of docs/design.md and docs/codegen.md, which
the generated Python and C controllers implement too:

`reset(inputs) -> outputs`
    The initial state whose inputs equal `inputs`.  Under `forall-exists`
    (the default reading) there is at most one per input assignment.  Under
    `forall-forall` the system may start in any state its initial condition
    allows, so there may be several: the controller takes the first in the
    node order of `explicit`, the least state by value codes in spec-variable
    order (Booleans false < true, integers by value, enumeration names in
    declaration order), then by goal.  No
    initial state for these inputs: `AssumptionViolation`.
`step(inputs) -> outputs`
    The move of the strategy on the next inputs.  Inputs the environment's
    assumptions do not allow from the current state (including a state where
    the environment has no legal move at all): `AssumptionViolation`, and the
    state is left unchanged.
`schema`
    The variables as data: `{"inputs": (...), "outputs": (...), "internal": (...)}`,
    each entry `{"name", "type": "bool"|"int"|"enum"}` plus `lo`/`hi` for
    integers and `values` for enumerations.

Monitor variables the compiler introduced for LTL patterns (names beginning
with `__`) and the goal counter `__goal` are *internal*: they are part of the
controller's state (`state`) but not of the outputs `reset`/`step` return, nor
of the inputs: an environment monitor (for an assumption `F p`, `p U q`, ...)
is an input of the game, but its next value is a function of the current state,
which the controller computes.

Malformed inputs (a missing or unknown name, a value of the wrong Python type)
raise `InputError`; a value outside its declared range or enumeration is an
input the environment cannot give, an `AssumptionViolation`.
"""
from __future__ import annotations

from typing import Mapping

from specc.compiler import Game

from .contract import (AssumptionViolation, ControllerError, InputError, NotResetError, _entry,
                       check_inputs, controller_schema, hidden_bits, machine_schema,
                       public_inputs, show_values, value_code)
from .machine import Machine
from .strategy import MEMORY, SymbolicStrategy, reachable

__all__ = ["InterpretedController"]


class InterpretedController:
    """Run a `SymbolicStrategy` (BDD queries) or an explicit machine (graph walk).

    A machine needs `game` too (the schema's types are read from the game's
    symbol table): pass the game its strategy was extracted from.
    """

    def __init__(self, source, *, game: Game | None = None):
        if isinstance(source, SymbolicStrategy):
            self._mode = "bdd"
            self._strategy = source
            self._game = source.game
            memory = source.memory if source.memory.nbits else None
        elif isinstance(source, Machine):
            self._mode = "graph"
            self._machine = source
            if game is None:
                raise TypeError("InterpretedController(machine) needs game=... for the schema")
            self._game = game
        else:
            raise TypeError(f"expected a SymbolicStrategy or a Machine, not "
                            f"{type(source).__name__}")
        if self._mode == "graph":
            self.schema = machine_schema(self._game, source)
        else:
            self.schema = controller_schema(self._game, memory)
        self._inputs = [e["name"] for e in self.schema["inputs"]]
        self._outputs = [e["name"] for e in self.schema["outputs"]]
        self._state: dict | None = None  # full state: every variable, and the goal
        self._reach = None  # the closed loop's reachable states (resume), built on first use
        self._node: int | None = None  # graph mode
        if self._mode == "graph":
            self._by_inputs: dict[int, dict[tuple, int]] = {}
            inits: dict[tuple, int] = {}
            for x, n in source.resets():  # the state reset starts in comes first
                inits.setdefault(self._key(x), n)
            self._inits = inits
            self._inputs_now: dict | None = None

    # ---- shared -----------------------------------------------------------------
    def _key(self, values: Mapping) -> tuple:
        return tuple(values[n] for n in self._inputs)

    def _result(self, state: dict) -> dict:
        return {n: state[n] for n in self._outputs}

    def _current(self) -> dict:
        """The current state (every variable, and the goal); NotResetError before reset."""
        if self._state is None:
            raise NotResetError("no current state before reset: call reset(inputs) first")
        return self._state

    def _here(self) -> int:
        """The current node of the machine (graph mode); NotResetError before reset."""
        if self._node is None:
            raise NotResetError("no current node before reset: call reset(inputs) first")
        return self._node

    @property
    def state(self) -> dict | None:
        """Every variable's current value (inputs, outputs, internal), and `__goal`."""
        return None if self._state is None else dict(self._state)

    @property
    def node(self) -> int | None:
        """The current node of the explicit machine (graph mode only)."""
        return self._node

    def reset(self, inputs: Mapping) -> dict:
        x = check_inputs(self.schema["inputs"], inputs)
        if self._mode == "graph":
            n = self._inits.get(self._key(x))
            if n is None:
                raise AssumptionViolation(f"no initial state for the inputs {show_values(x)}", x)
            self._enter(n, x)
        else:
            self._state = self._bdd_reset(x)
        return self._result(self._current())

    def step(self, inputs: Mapping) -> dict:
        if self._state is None:
            raise NotResetError("step before reset: call reset(inputs) first")
        x = check_inputs(self.schema["inputs"], inputs)
        if self._mode == "graph":
            succ = self._successors(self._here()).get(self._key(x))
            if succ is None:
                raise AssumptionViolation(self._refusal(x), x)
            self._enter(succ, x)
        else:
            self._state = self._bdd_step(x)
        return self._result(self._current())

    def _refusal(self, x: dict) -> str:
        return (f"the inputs {show_values(x)} are not allowed by the environment's assumptions "
                f"in the current state")

    def legal_inputs(self) -> list[dict]:
        """The next inputs allowed from the current state, sorted (empty: a dead end)."""
        if self._state is None:
            raise NotResetError("legal_inputs before reset: see initial_inputs()")
        if self._mode == "graph":
            keys = sorted(self._successors(self._here()), key=self._sort_key)
            return [dict(zip(self._inputs, k)) for k in keys]
        return self._bdd_legal()

    def initial_inputs(self) -> list[dict]:
        """The inputs `reset` accepts, sorted."""
        if self._mode == "graph":
            keys = sorted(self._inits, key=self._sort_key)
            return [dict(zip(self._inputs, k)) for k in keys]
        return self._bdd_initial_inputs()

    def is_dead_end(self) -> bool:
        return not self.legal_inputs()

    def snapshot(self):
        """The controller's whole state, to `restore` later (a look-ahead: try an
        input, look, go back).  Opaque; valid for this controller only."""
        return (self._state, self._node, getattr(self, "_inputs_now", None))

    def restore(self, snap) -> None:
        """Go back to a state taken by `snapshot`."""
        self._state, self._node, now = snap
        if self._mode == "graph":
            self._inputs_now = now

    def resume(self, inputs: Mapping, outputs: Mapping | None = None) -> dict:
        """Jump to a winning state whose inputs are `inputs` and return its outputs.

        The runtime's `recover` policy (docs/runtime.md): after the environment
        broke an assumption, the controller's state no longer matches the world.
        The candidates are the states with these inputs that the strategy can
        continue from (it has a move there) and that the environment can move
        from (not a dead end).  Among them, in this order of preference:

        1. a state the system could have stepped to from the current state under
           its safety guarantees (the robot's position follows its announced
           move; only the environment broke the rules);
        2. a state the closed loop reaches in normal operation (from its
           initial states, the environment keeping its assumptions): there the
           strategy's moves are the ones the synthesized controller was seen to
           make, while far from it a winning strategy may win by leaving the
           environment without a legal move;
        3. agreeing with `outputs` (the last outputs) on as many output
           variables as possible, in spec order;
        4. keeping the current goal counter and monitor values;

        ties go to the least state in the order of `reset`.  No candidate:
        `AssumptionViolation`, and nothing changes.  Symbolic strategies only (an
        explicit machine does not know the states it did not enumerate)."""
        if self._mode != "bdd":
            raise ControllerError("resume needs the symbolic strategy (InterpretedController"
                                  "(strategy)); an explicit machine knows only its own states")
        x = check_inputs(self.schema["inputs"], inputs)
        s, g = self._strategy, self._game
        b = g.bdd
        hidden_next = hidden_bits(g)[1]
        primed = hidden_next + g.xp + g.yp + s.mem_next_bits
        alive = b.exist(g.xp, g.rho_env)  # the environment has a legal move from here
        u = b.bdd.let(self._bits_of(x), b.exist(primed, s.relation) & alive)
        if u == b.false:
            raise AssumptionViolation(f"no winning state with the inputs {show_values(x)}", x)
        if self._state is not None:  # 1. a successor of the current state under rho_sys
            here = {k: v for k, v in self._bits_of(self._state).items()}
            moved = b.bdd.let({**here, **self._bits_of(x, primed=True)}, g.rho_sys)
            mapping = {bit: bit[:-1] for bit in g.yp + hidden_next}
            moved = b.rename(b.exist(g.xp, moved), mapping)
            if (u & moved) != b.false:
                u &= moved
        if self._reach is None:
            self._reach = reachable(s)
        reach = b.bdd.let(self._bits_of(x), self._reach)
        if (u & reach) != b.false:  # 2. the states of normal operation
            u &= reach
        prefer: list[tuple[str, object]] = list((outputs or {}).items())
        if self._state is not None:
            prefer += [(k, v) for k, v in self._state.items()
                       if k == MEMORY or k.startswith("__")]
        for name, value in prefer:
            if name not in self._outputs and name != MEMORY and not name.startswith("__"):
                continue
            try:
                bits = self._bits_of({name: value})
            except (KeyError, ValueError):
                continue
            cube = b.true
            for bit, on in bits.items():
                cube &= b.var(bit) if on else ~b.var(bit)
            if (u & cube) != b.false:
                u &= cube
        rest = hidden_bits(g)[0] + g.y + s.mem_bits
        cands = [self._full({**self._bits_of(x), **a}) for a in b.pick_iter(u, rest)]
        self._state = min(cands, key=self._state_order)
        return self._result(self._current())

    def _sort_key(self, key: tuple) -> tuple:
        return tuple(value_code(e, v) for e, v in zip(self.schema["inputs"], key))

    # ---- graph mode ---------------------------------------------------------------
    def _successors(self, n: int) -> dict[tuple, int]:
        got = self._by_inputs.get(n)
        if got is None:
            got = {}
            for x, s in sorted(self._machine.moves(n), key=lambda move: move[1]):
                k = self._key(x)
                if got.setdefault(k, s) != s:
                    raise ValueError(f"node {n} has two moves on the inputs {k}: the machine "
                                     "is not deterministic in the inputs a controller reads")
            self._by_inputs[n] = got
        return got

    def _enter(self, n: int, inputs: dict) -> None:
        data = self._machine.states[n]
        self._node = n
        st = {**inputs, **data.values}
        if any(e["name"] == MEMORY for e in self.schema["internal"]):
            st[MEMORY] = data.goal
        self._state = st

    # ---- BDD mode -----------------------------------------------------------------
    def _cur_bits(self) -> list[str]:
        g = self._game
        return g.x + g.y + self._strategy.mem_bits

    def _full(self, bits: dict, *, primed: bool = False) -> dict:
        g = self._game
        st = g.decode(bits, primed=primed)
        mem = self._strategy.memory
        if mem.nbits:
            st[MEMORY] = mem.decode(bits, primed=primed)
        return st

    def _bits_of(self, values: Mapping, *, primed: bool = False) -> dict[str, bool]:
        out = {}
        for name, value in values.items():
            var = self._strategy.memory if name == MEMORY else self._game.var(name)
            for bit, on in var.encode(value).items():
                out[bit + "'" if primed else bit] = on
        return out

    def _state_order(self, st: dict) -> tuple:
        return tuple(value_code(_entry(v), st[v.name]) for v in self._game.variables) + \
            (st.get(MEMORY, 0),)

    def _bdd_reset(self, x: dict) -> dict:
        b = self._game.bdd
        u = b.bdd.let(self._bits_of(x), self._strategy.init)
        rest = hidden_bits(self._game)[0] + self._game.y + self._strategy.mem_bits
        cands = [self._full({**self._bits_of(x), **a}) for a in b.pick_iter(u, rest)]
        if not cands:
            raise AssumptionViolation(f"no initial state for the inputs {show_values(x)}", x)
        return min(cands, key=self._state_order)

    def _bdd_step(self, x: dict) -> dict:
        s = self._strategy
        b = self._game.bdd
        here = self._bits_of(self._current())
        u = b.bdd.let({**here, **self._bits_of(x, primed=True)}, s.relation)
        moves = list(b.pick_iter(u, hidden_bits(self._game)[1] + self._game.yp + s.mem_next_bits))
        if not moves:
            raise AssumptionViolation(self._refusal(x), x)
        if len(moves) > 1:  # pragma: no cover - extract() determinizes
            raise RuntimeError("the strategy is not deterministic")
        nxt = self._full({**self._bits_of(x, primed=True), **moves[0]}, primed=True)
        return nxt

    def _bdd_legal(self) -> list[dict]:
        s = self._strategy
        g = self._game
        b = g.bdd
        u = b.exist(hidden_bits(g)[1] + g.yp + s.mem_next_bits,
                    b.bdd.let(self._bits_of(self._current()), s.relation))
        xp = [bit for v in public_inputs(g) for bit in v.next_bits]
        out = [g.decode(a, primed=True) for a in b.pick_iter(u, xp)]
        out = [{n: d[n] for n in self._inputs} for d in out]
        out.sort(key=lambda d: self._sort_key(self._key(d)))
        return out

    def _bdd_initial_inputs(self) -> list[dict]:
        s = self._strategy
        g = self._game
        b = g.bdd
        u = b.exist(hidden_bits(g)[0] + g.y + s.mem_bits, s.init)
        x = [bit for v in public_inputs(g) for bit in v.bits]
        out = [{n: d[n] for n in self._inputs}
               for d in (g.decode(a) for a in b.pick_iter(u, x))]
        out.sort(key=lambda d: self._sort_key(self._key(d)))
        return out
