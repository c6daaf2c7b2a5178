"""The SEA hopper as a plant adapter: the planner and the simulated leg behind a spec.

`examples/sea_hop.gr1` has the modes stand / crouch / jump / land and reads
`contact` (the foot is on the ground) and `go` (the operator's signal).  This
adapter duck-types the runtime's protocol (`specc.runtime.adapter`: `sense`,
`act`, `tick`, and `events`, `metrics`, `hold`); it imports nothing of the
runtime.  What each mode does when the executor `act`s it and then `tick`s:

stand    the leg holds its spring equilibrium (Appendix A) for `step_time` s
crouch   the leg gets ready: the lift-off is planned by sequential linear
         programming (`slp.plan`, Draco's default task) the first time and the
         plan is cached (every jump starts from the same equilibrium, so the
         plan is the same); `step_time` s
jump     the planned currents drive the *continuous* leg (`simulate.consistency`:
         the nonlinear SEA + two-link model under the plan's zero-order-hold
         currents) through the 0.798 s push-off; the foot leaves the ground with
         the COM velocity that simulation achieves (not the planner's V*), so
         `contact` is False afterwards
land     the flight: the COM rises and falls ballistically from the lift-off
         height, time 2 v / g, then `landing_time` s of touchdown; the leg is
         back at its start configuration, `contact` is True again

The operator (`go`) keeps the spec's assumptions: after `1..go_wait` standing
steps, drawn from `random.Random(seed)`, go rises and stays up until the leg
jumps.  The foot touches down again only after a jump, as `grounded` assumes.
"""
from __future__ import annotations

import random
from typing import Mapping

from .errors import ModelError

__all__ = ["SEAHopPlant", "make_sea_hop_plant", "MODES"]

MODES = ("stand", "crouch", "jump", "land")


class SEAHopPlant:
    """The Draco leg hopping under a GR(1) controller (see the module docstring)."""

    def __init__(self, robot=None, *, seed: int = 0, discretization: str = "thesis-code",
                 rigid: bool = False, go_wait: int = 3, step_time: float = 0.1,
                 landing_time: float = 0.2, backend: str = "highs", plan_result=None):
        if go_wait < 1:
            raise ModelError(f"go_wait is at least 1 standing step, got {go_wait}")
        if step_time <= 0 or landing_time <= 0:
            raise ModelError("step_time and landing_time must be positive")
        if robot is None:
            from .draco import draco_leg
            robot = draco_leg()
        self.robot, self.discretization, self.rigid = robot, discretization, rigid
        self.backend = backend
        self.go_wait, self.step_time, self.landing_time = go_wait, step_time, landing_time
        self.seed = seed
        self._rng = random.Random(seed)
        self.clock = 0.0
        self.contact, self.go = True, False
        self._standing = 0
        self._go_after = self._rng.randint(1, go_wait)
        self._mode = "stand"
        self._events: list[dict] = []
        self._plan = plan_result            # a `PlanResult` made elsewhere, or planned at crouch
        self._report = None
        self._airborne_v: float | None = None
        self.jumps = 0
        self.flights: list[dict] = []

    # ---- the plan, made once ----------------------------------------------------------
    def plan(self):
        """The cached lift-off plan and its continuous simulation (`ConsistencyReport`)."""
        if self._report is None:
            from .simulate import consistency
            from .slp import plan
            if self._plan is None:
                self._plan = plan(self.robot, rigid=self.rigid, backend=self.backend,
                                  discretization=self.discretization)
            # a rigid plan still drives the real, compliant leg
            self._report = consistency(self._plan, model="compliant")
            self._events.append({"type": "planned", "v_star": self._plan.v_star,
                                 "iterations": self._plan.iterations,
                                 "converged": self._plan.converged,
                                 "plan_time_s": round(self._plan.time_total, 3)})
        return self._plan, self._report

    # ---- the protocol -------------------------------------------------------------------
    def sense(self) -> dict:
        return {"contact": self.contact, "go": self.go}

    def act(self, outputs: Mapping) -> None:
        mode = outputs.get("mode")
        if mode not in MODES:
            raise ModelError(f"the hopper has the modes {', '.join(MODES)}; got mode={mode!r}")
        self._mode = mode

    def tick(self) -> float:
        mode = self._mode
        if mode == "jump" and not self.contact:
            raise ModelError("the controller asked for a jump in the air")
        if mode == "stand":
            self.clock += self.step_time
            self._standing += 1
            if not self.go and self._standing >= self._go_after:
                self.go = True
                self._events.append({"type": "go"})
        elif mode == "crouch":
            self.plan()
            self.clock += self.step_time
        elif mode == "jump":
            self._jump()
        else:  # land
            self._land()
        return self.clock

    def hold(self) -> float:
        self.clock += self.step_time
        return self.clock

    def events(self) -> list[dict]:
        out, self._events = self._events, []
        return out

    def metrics(self) -> dict:
        m = {"jumps": self.jumps}
        if self._report is not None:
            r = self._report
            m.update({"planned_v_star_m_s": round(self._plan.v_star, 6),
                      "liftoff_v_m_s": round(r.v_com_achieved, 6),
                      "liftoff_velocity_error": round(r.velocity_error, 6),
                      "plan_iterations": self._plan.iterations,
                      "plan_time_s": round(self._plan.time_total, 3)})
        if self.flights:
            m["apex_m"] = round(max(f["apex_m"] for f in self.flights), 6)
        return m

    # ---- the phases ---------------------------------------------------------------------
    def _jump(self) -> None:
        plan, report = self.plan()
        sim = report.sim
        self.clock += float(sim.t[-1])
        v = float(report.v_com_achieved)
        self.go = False                       # the operator's request is answered
        self._standing = 0
        self._go_after = self._rng.randint(1, self.go_wait)
        self.jumps += 1
        if v > 0:
            self.contact = False
            self._airborne_v = v
            self._events.append({"type": "liftoff", "v_com": round(v, 6),
                                 "v_star": round(plan.v_star, 6)})
        else:                                 # too slow to leave the ground
            self._events.append({"type": "no_liftoff", "v_com": round(v, 6)})

    def _land(self) -> None:
        if self._airborne_v is not None:
            robot = self.robot
            g = getattr(getattr(robot, "links", None), "g", 9.81)
            v = self._airborne_v
            q0 = robot.actuator_to_joint(self._plan.z[-1])
            com = getattr(robot, "com_position", None)
            y0 = float(com(q0)[1]) if callable(com) else 0.0
            flight = {"v_m_s": v, "flight_s": 2 * v / g, "apex_m": y0 + v * v / (2 * g)}
            self.flights.append(flight)
            self.clock += flight["flight_s"]
            self._airborne_v = None
            self._events.append({"type": "touchdown", "flight_s": round(flight["flight_s"], 6),
                                 "apex_m": round(flight["apex_m"], 6)})
        self.contact = True
        self.clock += self.landing_time


def make_sea_hop_plant(consts: dict, *, seed: int, **options) -> SEAHopPlant:
    """The plant `specc run SPEC --plant sea-hop` drives: the spec's `GO_WAIT`
    constant (if any) sets how many standing steps the operator waits at most."""
    go_wait = int(consts.get("GO_WAIT", options.pop("go_wait", 3)))
    return SEAHopPlant(seed=seed, go_wait=go_wait, **options)
