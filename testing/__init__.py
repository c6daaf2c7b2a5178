"""specc.testing: test any controller (synthesized, generated, edited or hand-written)
against its spec with hypothesis (docs/testing.md).

    from hypothesis import given, settings
    from specc.testing import load, env_traces, check_controller

    spec = load("examples/hsr_delivery.gr1")

    @settings(derandomize=True, database=None)
    @given(env_traces(spec, length=30, mode="fair"))
    def test_my_controller(plan):
        check_controller(spec, MyController(), plan)

`env_traces` draws the environment's choices (`TracePlan`), `check_controller`
realises them in closed loop against the controller and checks sys init, sys
safety and, on fair lassos, sys justice; a failure raises `CounterexampleError`
with the trace as a table.  `controller_machine` is the same as a hypothesis
`RuleBasedStateMachine`; `explore` walks the closed loop breadth first (every
legal input in every reachable state, within a bound) and searches the graph
it explored for fair cycles that miss a guarantee's goal.  A controller whose
output names are not the spec's is a `ControllerInterfaceError` before any
step is judged (`check_interface` asks up front).
"""
from .check import check_controller
from .explore import Exploration, explore
from .interface import ControllerInterfaceError, check_interface
from .model import Move, SpecModel, load, model_of
from .run import ClosedLoop, memory_probe
from .stateful import controller_machine
from .strategies import MODES, TracePlan, env_traces
from .trace import CounterexampleError, Trace

__all__ = ["env_traces", "check_controller", "controller_machine", "CounterexampleError",
           "Trace", "TracePlan", "SpecModel", "Move", "load", "model_of", "MODES",
           "ClosedLoop", "memory_probe", "explore", "Exploration", "ControllerInterfaceError",
           "check_interface"]
