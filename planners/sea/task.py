"""The planning problem: horizon, limits, end-point constraints and cost.

Thesis (2.21) with the Draco cost (2.23) and the P170 cost (2.24).  The LP
minimises  -g . z'_N + alpha sum |u - u_base| + gamma sum Phi,  and reports the
figure of merit V* = g . z'_N (Draco: g = J_com-y-velocity, so V* is the COM's
upward speed at lift-off; P170: g = -1, so V* = -z'_N).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ModelError

__all__ = ["Task"]


def _vec(a, p: int, name: str) -> np.ndarray:
    v = np.broadcast_to(np.asarray(a, dtype=float), (p,)).copy()
    if not np.all(np.isfinite(v)):
        raise ModelError(f"task field {name} must be finite, got {v}")
    return v


@dataclass(frozen=True)
class Task:
    """One trajectory-optimisation problem for a p-actuator robot.

    `z_init` is the configuration whose spring equilibrium starts the motion
    (Appendix A); `z_final` the end-point constraint z_N.  Bounds hold at every
    step: |delta| <= delta_max (compliant only), z_min <= z <= z_max, the
    trust region |z - z_base| <= trust_region, |ball-screw velocity| <=
    motor_velocity_max and |u| <= current_max.  `final_velocity_equalities`
    (k x p) imposes E z'_N = 0 (Draco: the COM's x-velocity).
    """

    N: int
    dt: float
    z_init: np.ndarray
    z_final: np.ndarray
    z_min: np.ndarray
    z_max: np.ndarray
    delta_max: float
    motor_velocity_max: float
    current_max: float
    trust_region: float
    velocity_gain: np.ndarray
    final_velocity_equalities: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    alpha: float = 1e-5
    gamma: float = 1e-8
    tolerance: float = 1e-3
    max_iterations: int = 40

    def __post_init__(self) -> None:
        p = np.atleast_1d(np.asarray(self.z_init)).size
        for name in ("z_init", "z_final", "z_min", "z_max", "velocity_gain"):
            object.__setattr__(self, name, _vec(getattr(self, name), p, name))
        E = np.asarray(self.final_velocity_equalities, dtype=float).reshape(-1, p) \
            if np.size(self.final_velocity_equalities) else np.zeros((0, p))
        object.__setattr__(self, "final_velocity_equalities", E)
        if self.N < 2:
            raise ModelError(f"the horizon needs N >= 2 steps, got N={self.N}")
        if self.dt <= 0:
            raise ModelError(f"the time step must be positive, got dt={self.dt}")
        if np.any(self.z_min >= self.z_max):
            raise ModelError(f"empty actuator-length range: z_min={self.z_min}, z_max={self.z_max}")
        for name in ("delta_max", "motor_velocity_max", "current_max", "trust_region", "tolerance"):
            if not getattr(self, name) > 0:
                raise ModelError(f"task field {name} must be positive, got {getattr(self, name)}")

    @property
    def p(self) -> int:
        return self.z_init.size
