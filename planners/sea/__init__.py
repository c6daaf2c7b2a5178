"""specc.planners.sea: the actuator-centred sequential-linear-programming planner
for robots driven by series elastic actuators (Schlossman 2019, chapter 2).

Modules, in the order of the thesis:

* `actuator`   - the three-mass SEA, pseudo-mass and p-joint Kronecker form (2.1-2.11)
* `robot`      - the `Robot` / `ContactModel` protocols a robot implements (2.12, 2.22)
* `task`       - horizon, limits, end-point constraints and cost (2.21, 2.23, 2.24)
* `discretize` - exact ZOH and the author's code's input matrix (2.18-2.19)
* `linearize`  - impedance, F' elimination, A_lin / B_lin / bias, wrench terms (2.13-2.20)
* `lp`         - the linear subproblem built once, on HiGHS or cvxpy (2.21, 2.23)
* `slp`        - Algorithm 1: `plan(robot, ...) -> PlanResult` (2.3)
* `draco`, `p170` - the two shipped robots (2.4, 2.6)
"""
from .actuator import ActuatorModel, SEAParams, continuous_model, descriptor
from .discretize import DISCRETIZATIONS, discretize
from .draco import DracoLeg, draco_leg
from .errors import InfeasibleError, ModelError, PlannerError
from .linearize import (DiscreteModel, Linearization, build_model,
                                          equilibrium, impedance, linearize)
from .lp import LP_BACKENDS, LPSolution, make_lp
from .p170 import TaurusArm, taurus_arm
from .robot import ContactModel, Robot
from .slp import (IterationRecord, PlanResult, initial_state, plan,
                                    rigid_to_compliant, shrinking_trust_region)
from .simulate import (ConsistencyReport, Simulation, consistency,
                                         consistency_reports, simulate)
from .studies import (PseudoMassSweep, ZeroInputResult, pseudo_mass_sweep,
                                        zero_input_test)
from .task import Task

__all__ = [
    "SEAParams", "ActuatorModel", "descriptor", "continuous_model",
    "DISCRETIZATIONS", "discretize",
    "Robot", "ContactModel", "Task",
    "DiscreteModel", "Linearization", "build_model", "impedance", "linearize", "equilibrium",
    "LP_BACKENDS", "LPSolution", "make_lp",
    "plan", "PlanResult", "IterationRecord", "initial_state", "rigid_to_compliant",
    "shrinking_trust_region",
    "DracoLeg", "draco_leg", "TaurusArm", "taurus_arm",
    "PlannerError", "ModelError", "InfeasibleError",
    "Simulation", "ConsistencyReport", "simulate", "consistency", "consistency_reports",
    "ZeroInputResult", "zero_input_test", "PseudoMassSweep", "pseudo_mass_sweep",
]
