"""The trace test as a hypothesis state machine: environment moves as rules, guarantees as invariants.

    Machine = controller_machine(spec, MyController)
    TestMyController = Machine.TestCase          # a unittest/pytest test case

    # or: hypothesis.stateful.run_state_machine_as_test(Machine, settings=...)

`initialize` resets a fresh controller with initial inputs drawn from the
spec's (live) initial inputs; the rule `env_moves` draws the next inputs from
the moves the assumptions allow in the current closed-loop state (its
precondition: the environment has a legal move) and steps the controller; the
invariant `guarantees_hold` re-raises the first violation a step found (sys
init, sys safety, ranges, the API) as a `CounterexampleError` with the trace so
far.  Liveness needs lassos: use `env_traces(..., mode="fair")` for it.
"""
from __future__ import annotations

from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

from .model import model_of
from .run import ClosedLoop
from .trace import CounterexampleError

__all__ = ["controller_machine"]


def controller_machine(spec, make_controller, *, mode: str = "safe") -> type:
    """A `RuleBasedStateMachine` subclass testing controllers made by `make_controller()`.

    `mode` "safe" draws among the live moves, "adversarial" among the hardest
    ones first (see `model.SpecModel`)."""
    model = model_of(spec)
    moves_of = model.hard_moves if mode == "adversarial" else model.moves

    class ControllerMachine(RuleBasedStateMachine):
        def __init__(self):
            super().__init__()
            self.loop = ClosedLoop(model, make_controller(), mode="stateful")
            self.failure: CounterexampleError | None = None

        def _do(self, fn, move):
            try:
                fn(move)
            except CounterexampleError as e:
                self.failure = e

        @initialize(data=st.data())
        def reset(self, data):
            init = model.initial_moves()
            if init:
                self._do(self.loop.reset, data.draw(st.sampled_from(init), label="initial"))

        @precondition(lambda self: self.failure is None and self.loop.key is not None
                      and bool(moves_of(self.loop.key)))
        @rule(data=st.data())
        def env_moves(self, data):
            move = data.draw(st.sampled_from(moves_of(self.loop.key)), label="inputs")
            self._do(self.loop.step, move)

        @invariant()
        def guarantees_hold(self):
            if self.failure is not None:
                err, self.failure = self.failure, None
                raise err

    ControllerMachine.__name__ = ControllerMachine.__qualname__ = "ControllerMachine"
    return ControllerMachine
