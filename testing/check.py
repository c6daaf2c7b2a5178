"""`check_controller(spec, controller, trace)`: one trace, every guarantee.

Runs any object with the controller API (`reset(inputs) -> outputs`,
`step(inputs) -> outputs`; docs/codegen.md) in closed loop with the
environment and checks, with the spec's `SpecMonitor`:

    sys init          on the state `reset` returns
    sys safety        on every step (transition constraints on (state, next
                      state), current-state constraints on every state), and
                      every output in its declared range
    sys justice       on a fair lasso (every environment goal holds in the
                      loop): every system goal holds somewhere in the loop
    the API itself    refusing inputs the assumptions allow, raising, or
                      returning anything but a mapping is a failure too
    the output names  compared with the spec's before any step is judged (from
                      the controller's `schema`, else its reset: `interface.py`);
                      a mismatch is a `ControllerInterfaceError`, not a
                      counterexample

A failure raises `CounterexampleError` (a `SpeccError` and an
`AssertionError`), whose message names the guarantee, its source line and the
step, and shows the trace as a table in spec names (a lasso in its shortest
form, `run.shortest_lasso`); under hypothesis the plan shrinks to a minimal one.  A trace ends without a verdict when the environment
has no legal move left (the system is then released, `docs/semantics.md`).
"""
from __future__ import annotations

from .model import model_of
from .run import realise, replay
from .strategies import TracePlan
from .trace import Trace

__all__ = ["check_controller"]


def check_controller(spec, controller, trace: TracePlan | Trace, *, memory=None) -> Trace:
    """Realise `trace` (a `TracePlan` from `env_traces`, or a `Trace` to replay) on `controller`.

    Returns the realised `Trace`; raises `CounterexampleError` on a violation.
    `memory`: a function returning the controller's memory (for lassos), when
    it has neither a `node` nor a `state` attribute (see `run.py`)."""
    model = model_of(spec)
    if isinstance(trace, TracePlan):
        return realise(model, controller, trace, memory=memory)
    if isinstance(trace, Trace):
        return replay(model, controller, trace, memory=memory)
    raise TypeError(f"expected a TracePlan (from env_traces) or a Trace, not "
                    f"{type(trace).__name__}")
