"""specc.runtime: executing controllers against plant adapters.

docs/runtime.md.  `Executor`/`run` drive any controller with the common API
(`reset`, `step`; interpreted, generated Python, generated C) against a plant
adapter (`sense`, `act`, `tick`: `adapter.PlantAdapter`), check every step with
a monitor compiled from the spec (`specc.compiler.SpecMonitor`, passed in), apply
the declared policy after an assumption violation (stop, hold, recover), and
write the run as JSON Lines (`trace`).  The simulated HSR work cell of
Schlossman (2019, chapter 3) is a plant adapter here too.

The runtime imports nothing of specc's stages: controllers and monitors reach it
as objects with the documented API (docs/design.md, docs/architecture.md).
"""

from .adapter import Controller, PlantAdapter
from .executor import POLICIES, Executor, RunResult, RuntimeConfigError, run
from .trace import TRACE_VERSION, Trace, TraceError, TraceWriter, read_trace
from .hsr_sim import Break, HSRSimError, HSRSimulation, make_hsr_plant, parse_breaks
from .plot import hsr_series, plot_hsr

__all__ = [
    "Executor", "run", "RunResult", "POLICIES", "RuntimeConfigError",
    "PlantAdapter", "Controller",
    "TraceWriter", "read_trace", "Trace", "TraceError", "TRACE_VERSION",
    "HSRSimulation", "make_hsr_plant", "parse_breaks", "Break", "HSRSimError",
    "plot_hsr", "hsr_series",
]
