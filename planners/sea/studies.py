"""The thesis's model studies: zero-input energy test and pseudo-mass selection.

Thesis 2.4.4 ("Zero Input Behavior", Fig. 2.8) and 2.4.5 (Fig. 2.9); sea-slp.md 2.12.

`zero_input_test` releases the robot from rest with the motors off and runs the
sequential scheme without an LP: re-linearise at the iterate X-hat, simulate
x[n+1] = A_lin,n x[n] + bias_n (u = 0) forward from the release state, and stop
when the matrix 2-norm of the change is below the tolerance (the planner's
criterion).  It then books the energy of the converged discrete trajectory:

    E = 1/2 q'^T M(q) q' + sum_i [1/2 M_m y_i'^2 + 1/2 M_s delta_i'^2 + 1/2 k delta_i^2]
        + U_grav(q) + int (beta_s delta'^2 + beta_m y'^2 + beta_L z'^2) dt

with q = q(z) and q' = z'/L(q) from the velocity states, every spring included
(the author's `checks.m` omits the knee's), nothing for the fictitious
pseudo-mass, U_grav measured from the ground (the ankle's height, robots
with a `com_position`) and the dissipation integral by the trapezoidal rule.
The *fluctuation* is (max E - min E) / E_0: the thesis does not define it, so
this is our reading.  The same release on the continuous model
(`simulate.simulate`) is run beside it as the reference.

Should an iterate leave a transmission's geometric range (the Matlab code then
silently continues in complex numbers, sea-slp.md 2.12), the linearisation
point is moved halfway back to the last one that worked, as Algorithm 1 does
after a failed LP.

`pseudo_mass_sweep` computes, for each pseudo-mass M_p, the spring mode of the
actuator alone, max |eig A1(M_p)|, the discrete model's along a trajectory,
max_n |log eig A_lin,n| / dT, and the coupled continuous system's,
max_n |eig (A1 + B1F F_x,n)|, which does not depend on M_p (the thesis's
"Continuous", 35 rad/s for Draco); the recommended M_p is where A1's mode meets
the continuous one.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .errors import ModelError
from .linearize import build_model, linearize
from .robot import Robot
from .simulate import actuator_energy, gravity_potential, simulate

__all__ = ["ZeroInputResult", "zero_input_test", "PseudoMassSweep", "pseudo_mass_sweep",
           "with_pseudo_mass", "trajectory_energy", "DRACO_RELEASE"]

# the zero-input release of the Draco leg: theta1 = pi/2, theta2u = pi - 0.1 (sea-slp.md 2.12)
DRACO_RELEASE = (np.pi / 2, np.pi - 0.1)


def with_pseudo_mass(robot: Robot, pseudo_mass: float) -> Robot:
    """A copy of `robot` whose actuators have another pseudo-mass (a dataclass robot)."""
    if pseudo_mass < 0:
        raise ModelError(f"a pseudo-mass is >= 0 kg, got {pseudo_mass}")
    if not dataclasses.is_dataclass(robot):
        raise ModelError(f"robot {robot.name!r} is not a dataclass: cannot change its pseudo-mass")
    return dataclasses.replace(robot, actuator=dataclasses.replace(robot.actuator,
                                                                   pseudo_mass=pseudo_mass))


def _ground_potential(robot: Robot, q0: np.ndarray) -> float:
    """m g y_COM at q0 (J, from the ankle's height), 0 for robots without a COM."""
    com = getattr(robot, "com_position", None)
    links = getattr(robot, "links", None)
    if not callable(com) or links is None:
        return 0.0
    return float((links.m1 + links.m2) * links.g * com(q0)[1])


def trajectory_energy(robot: Robot, x: np.ndarray, dt: float) -> np.ndarray:
    """E at each sample of a compliant actuator trajectory x (N x 4p), see the module docstring."""
    P = robot.actuator
    d, dd, yd = x[:, 0::4], x[:, 1::4], x[:, 3::4]
    z, zd = d + x[:, 2::4], dd + yd
    q = robot.actuator_to_joint(z)
    qd = zd / robot.moment_arm(q)
    M = robot.mass_matrix(q)
    kin = 0.5 * np.einsum("ni,nij,nj->n", qd, M, qd) + 0.5 * P.load_mass * np.sum(zd ** 2, 1)
    act = np.sum(0.5 * P.motor_mass * yd ** 2 + 0.5 * P.spring_mass * dd ** 2
                 + 0.5 * P.spring_stiffness * d ** 2, axis=1)
    power = np.sum(P.spring_damping * dd ** 2 + P.motor_damping * yd ** 2
                   + P.load_damping * zd ** 2, axis=1)
    diss = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * dt)])
    return kin + act + gravity_potential(robot, q) + _ground_potential(robot, q[0]) + diss


def _fluctuation(E: np.ndarray) -> float:
    return float(np.ptp(E) / abs(E[0]))


@dataclass(frozen=True)
class ZeroInputResult:
    """A zero-input release: the converged discrete fall and its energy books.

    `errors` and `z_iterates` have one entry per iteration (Fig. 2.8);
    `fallbacks` counts linearisation points moved back after leaving a
    transmission's range.  `energy` (J) is along the discrete trajectory,
    `continuous_energy` along the continuous model's (same release, same
    samples); `q_final` / `continuous_q_final` the joints at the end.
    """

    pseudo_mass: float
    dt: float
    N: int
    discretization: str
    iterations: int
    converged: bool
    fallbacks: int
    errors: np.ndarray
    z_iterates: np.ndarray
    x: np.ndarray
    energy: np.ndarray
    continuous_t: np.ndarray
    continuous_energy: np.ndarray
    q_final: np.ndarray
    continuous_q_final: np.ndarray

    @property
    def fluctuation(self) -> float:
        """(max E - min E) / E_0 of the discrete trajectory."""
        return _fluctuation(self.energy)

    @property
    def continuous_fluctuation(self) -> float:
        return _fluctuation(self.continuous_energy)

    def as_dict(self) -> dict:
        return {"pseudo_mass": self.pseudo_mass, "dt": self.dt, "N": self.N,
                "discretization": self.discretization, "iterations": self.iterations,
                "converged": self.converged, "fallbacks": self.fallbacks,
                "energy_initial_J": float(self.energy[0]),
                "energy_fluctuation": self.fluctuation,
                "energy_drift_J": float(self.energy[-1] - self.energy[0]),
                "continuous_energy_fluctuation": self.continuous_fluctuation,
                "q_final": self.q_final.tolist(),
                "continuous_q_final": self.continuous_q_final.tolist()}


def _forward(lin, x0: np.ndarray) -> np.ndarray:
    X = np.empty((lin.A_lin.shape[0], x0.size))
    X[0] = x0
    for n in range(X.shape[0] - 1):
        X[n + 1] = lin.A_lin[n] @ X[n] + lin.bias[n]
    return X


def zero_input_test(robot: Robot, q0, *, dt: float = 1e-4, horizon: float = 0.5986,
                    N: int | None = None, pseudo_mass: float | None = None, discretization: str = "thesis-code",
                    tolerance: float = 1e-3, max_iterations: int = 40) -> ZeroInputResult:
    """Release `robot` from rest at joints q0 with u = 0 (thesis 2.4.4; see the module docstring).

    N = round(horizon / dT) + 1 samples unless `N` is given (the thesis's 0.60 s:
    5987 at dT = 1e-4; the author's code comment has N = 65 at dT = 0.0095).
    """
    if pseudo_mass is not None:
        robot = with_pseudo_mass(robot, pseudo_mass)
    if dt <= 0 or horizon <= dt or (N is not None and N < 2):
        raise ModelError(f"a zero-input test needs dt > 0, horizon > dt and N >= 2, got "
                         f"dt={dt}, horizon={horizon}, N={N}")
    N = int(round(horizon / dt)) + 1 if N is None else int(N)
    q0 = np.asarray(q0, dtype=float)
    model = build_model(robot, rigid=False, discretization=discretization, dt=dt)
    act = model.actuator
    z0 = robot.joint_to_actuator(q0)
    x0 = act.Sz.T @ z0 - act.S_delta.T @ z0        # springs relaxed, motors carry z, at rest
    X_hat = np.tile(x0, (N, 1))
    X_good = X_hat
    errors, zs = [], []
    fallbacks = 0
    converged = False
    for j in range(1, max_iterations + 1):
        try:
            lin = linearize(model, X_hat)
        except ModelError:
            fallbacks += 1
            X_hat = 0.5 * (X_good + X_hat)
            errors.append(float("nan"))
            zs.append(X_hat @ act.Sz.T)
            continue
        X_good = X_hat
        X_new = _forward(lin, x0)
        err = float(np.linalg.norm(X_new - X_hat, 2))
        errors.append(err)
        zs.append(X_new @ act.Sz.T)
        X_hat = X_new
        if j > 1 and err < tolerance:
            converged = True
            break
    if not converged:
        X_hat = X_good                             # the last iterate that could be linearised
    z = X_hat @ act.Sz.T
    q_final = robot.actuator_to_joint(z[-1])
    energy = trajectory_energy(robot, X_hat, dt)
    # the continuous reference on the same samples (its own adaptive steps inside each)
    step = max(1, int(round(0.0095 / dt)))          # sample the reference at about 10 ms
    sim = simulate(robot, np.zeros(((N - 1) // step, robot.p)), x0, dt * step)
    cont = actuator_energy(sim, potential_datum=_ground_potential(robot, q0))
    return ZeroInputResult(pseudo_mass=robot.actuator.pseudo_mass, dt=dt, N=N,
                           discretization=discretization, iterations=len(errors),
                           converged=converged, fallbacks=fallbacks, errors=np.array(errors),
                           z_iterates=np.stack(zs), x=X_hat, energy=energy,
                           continuous_t=sim.t, continuous_energy=cont, q_final=q_final,
                           continuous_q_final=sim.q[-1])


@dataclass(frozen=True)
class PseudoMassSweep:
    """Spring-mode frequencies (rad/s) against the pseudo-mass M_p (kg), Fig. 2.9.

    `a1` = max |eig A1(M_p)|; `a_lin` = max_n |log eig A_lin,n| / dT along the
    trajectory; `continuous` = max_n |eig(A1 + B1F F_x,n)| for each M_p (equal up
    to rounding: the coupled system does not depend on M_p); `crossing` the M_p
    at which `a1` equals the continuous frequency (None if it does not cross in
    the swept range).
    """

    masses: np.ndarray
    a1: np.ndarray
    a_lin: np.ndarray
    continuous: np.ndarray
    crossing: float | None
    discretization: str
    dt: float

    @property
    def continuous_frequency(self) -> float:
        return float(np.median(self.continuous))

    def as_dict(self) -> dict:
        return {"masses_kg": self.masses.tolist(), "a1_rad_s": self.a1.tolist(),
                "a_lin_rad_s": self.a_lin.tolist(), "continuous_rad_s": self.continuous.tolist(),
                "continuous_frequency_rad_s": self.continuous_frequency,
                "crossing_kg": self.crossing, "discretization": self.discretization,
                "dt": self.dt}


def _frequencies(robot: Robot, X: np.ndarray, mp: float, dt: float, discretization: str):
    r = with_pseudo_mass(robot, mp)
    model = build_model(r, rigid=False, discretization=discretization, dt=dt)
    act = model.actuator
    lin = linearize(model, X)
    a1 = float(np.max(np.abs(np.linalg.eigvals(act.A1))))
    ev = np.linalg.eigvals(lin.A_lin[:-1])
    a_lin = float(np.max(np.abs(np.log(ev.astype(complex)))) / dt)
    cont = float(np.max(np.abs(np.linalg.eigvals(act.A1 + act.B1F @ lin.F_x))))
    return a1, a_lin, cont


def pseudo_mass_sweep(robot: Robot, X: np.ndarray, *, masses, dt: float,
                      discretization: str = "thesis-code") -> PseudoMassSweep:
    """Fig. 2.9 along the compliant trajectory X (N x 4p), e.g. a plan's `x`."""
    masses = np.asarray(masses, dtype=float)
    X = np.asarray(X, dtype=float)
    rows = np.array([_frequencies(robot, X, mp, dt, discretization) for mp in masses])
    a1, a_lin, cont = rows.T
    target = float(np.median(cont))

    def gap(mp):
        return _frequencies(robot, X, mp, dt, discretization)[0] - target

    crossing = None
    d = a1 - target
    for k in np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:])):
        crossing = float(brentq(gap, masses[k], masses[k + 1], xtol=1e-6))
        break
    return PseudoMassSweep(masses=masses, a1=a1, a_lin=a_lin, continuous=cont,
                           crossing=crossing, discretization=discretization, dt=dt)
