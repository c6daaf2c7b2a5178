"""The P170 Orion SEA on the one-joint Taurus testbed (thesis 2.6; sea-slp.md 3).

No P170 code is public and the thesis leaves gaps, so this is the simplest
model consistent with every published P170 number (sea-slp.md 3.2).  Table 2.5
gives the actuator, Table 2.6 the limits; everything else is marked
`# assumed:` below and in docs/sea.md:

* the arm is a rigid pendulum, q measured from straight down, carrying the 5 lb
  weight as a point mass at 0.30 m (the arm's own mass neglected);
* the transmission is a law-of-cosines linkage z(q) = sqrt(a^2 + b^2 + 2ab cos q)
  (the triangle angle is pi - q), so L = dz/dq < 0 on (0, pi) as the thesis
  says, with a and b calibrated so that z(pi/2) = z_N = 0.11597 m and the arm's
  reflected inertia I/L(q_N)^2 equals M_p = 220 kg (the thesis' footnote 4);
* the motor constant, absent from Table 2.5, is calibrated to 175.5 N/A, which
  reproduces the published compliant optimum |z'_N| = 0.0767 m/s.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .actuator import SEAParams
from .errors import ModelError
from .task import Task

__all__ = ["P170_ACTUATOR", "TaurusArm", "taurus_arm"]

P170_ACTUATOR = SEAParams(  # Table 2.5 (identified)
    spring_mass=1.0, spring_damping=500.0, spring_stiffness=698_600.0,
    motor_mass=250.0, motor_damping=5885.0,
    motor_constant=175.5,   # assumed: not in Table 2.5; calibrated to |z'_N| = 0.0767 m/s
    load_mass=0.227, pseudo_mass=220.0, load_damping=0.0)

_Z_N = 0.11597      # Table 2.6: start and end actuator length (m)


@dataclass(frozen=True)
class TaurusArm:
    """The testbed arm as a `Robot` (p = 1, no contacts)."""

    mass: float = 2.268         # assumed: the 5 lb weight as a point mass (kg)
    length: float = 0.30        # assumed: its distance from the joint (m)
    g: float = 9.81
    z_nominal: float = _Z_N     # z(q_N) with q_N = pi/2 (Table 2.6: 1.57 rad)
    actuator: SEAParams = P170_ACTUATOR
    name: str = "p170"
    contact: None = None

    @property
    def p(self) -> int:
        return 1

    @property
    def inertia(self) -> float:
        return self.mass * self.length ** 2

    @property
    def linkage(self) -> tuple[float, float]:
        """(a, b): a^2 + b^2 = z_N^2 and ab / z_N = sqrt(I / M_p)  # assumed calibration."""
        zn = self.z_nominal
        ab = zn * np.sqrt(self.inertia / self.actuator.pseudo_mass)
        s, d = np.sqrt(zn ** 2 + 2 * ab), np.sqrt(zn ** 2 - 2 * ab)
        return (s + d) / 2, (s - d) / 2

    def joint_to_actuator(self, q):
        a, b = self.linkage
        return np.sqrt(a ** 2 + b ** 2 + 2 * a * b * np.cos(np.asarray(q, dtype=float)))

    def actuator_to_joint(self, z):
        a, b = self.linkage
        c = (np.asarray(z, dtype=float) ** 2 - a ** 2 - b ** 2) / (2 * a * b)
        if np.any(~np.isfinite(c)) or np.any(np.abs(c) > 1.0):
            raise ModelError(f"actuator length outside the P170 linkage's range "
                             f"[{a - b:.4f}, {a + b:.4f}] m: z={np.ravel(z)}")
        return np.arccos(c)

    def moment_arm(self, q):
        a, b = self.linkage
        q = np.asarray(q, dtype=float)
        return -a * b * np.sin(q) / self.joint_to_actuator(q)

    def moment_arm_slope(self, q):
        a, b = self.linkage
        q = np.asarray(q, dtype=float)
        z = self.joint_to_actuator(q)
        return -a * b * np.cos(q) / z - (a * b * np.sin(q)) ** 2 / z ** 3

    def mass_matrix(self, q):
        q = np.asarray(q, dtype=float)
        return np.full(q.shape[:-1] + (1, 1), self.inertia)

    def coriolis(self, q, qd):
        return np.zeros_like(np.asarray(q, dtype=float))

    def gravity(self, q):
        return self.mass * self.g * self.length * np.sin(np.asarray(q, dtype=float))

    def default_task(self) -> Task:
        """Maximise the actuator's retraction speed at t_N (cost 2.24), Table 2.6 limits."""
        zn = np.array([self.z_nominal])  # one actuator: vectors of length p = 1
        return Task(N=105, dt=0.005, z_init=zn, z_final=zn,
                    z_min=np.array([0.0911]), z_max=np.array([0.1389]), delta_max=0.01,
                    motor_velocity_max=0.3, current_max=3.0, trust_region=0.1,
                    velocity_gain=np.array([-1.0]),  # minimise z'_N: V* = -z'_N (L < 0)
                    alpha=1e-8, gamma=0.0, tolerance=1e-3, max_iterations=40)


def taurus_arm() -> TaurusArm:
    """The P170 testbed with the assumed arm and linkage of sea-slp.md 3.2."""
    return TaurusArm()
