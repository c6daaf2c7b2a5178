"""Robot impedance, F' elimination and the time-varying discrete model.

Thesis 2.2.2-2.2.3, equations (2.13)-(2.20); sea-slp.md 1.4-1.6 and 2.8.

* Impedance at the {z', F'} port (2.13)-(2.14): F' = Mt z'' + b with
  Mt = L^-T M L^-1 - M_p I and b = L^-T (C + G - M L^-1 L' q'^2).
* Admittance (2.15): z'' = S (A1 x + B1u u + B1F F').
* Eliminating F' (2.17): Z F' = Mt S A1 x + Mt S B1u u + b with Z = I - Mt S B1F,
  so F' = F_x x + F_u u + F_b.
* With the discrete (A, B = [B_u | B_F]) of `discretize`, and F' held over the
  step (2.20): A_lin = A + B_F F_x, B_lin = B_u + B_F F_u, bias = B_F F_b.

These are *frozen coefficients*, as in the author's code: Mt, Z, L, L' and all
of b are evaluated at the previous iterate X-hat (q = q(z-hat), q' = z'-hat / L
from the velocity states) and nothing is differentiated with respect to q or
q' (sea-slp.md 1.4).  Every step n is computed at once with numpy batches.

The contact wrench (thesis 2.4.2) is linearised in z'' only, around X-hat with
finite-difference velocities and accelerations (sea-slp.md 2.8):
basis^T Phi_n = W(q, q', q'')_n + CJ_n (S (x_{n+1} - x_n)/dT - a_n).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .actuator import ActuatorModel, continuous_model
from .discretize import discretize
from .errors import ModelError
from .robot import ContactModel, Robot

__all__ = ["DiscreteModel", "Linearization", "build_model", "impedance", "linearize",
           "equilibrium"]


@dataclass(frozen=True)
class DiscreteModel:
    """A robot's actuators in continuous (A1, B1u, B1F) and discrete (A, B_u, B_F) form."""

    robot: Robot
    actuator: ActuatorModel
    discretization: str
    dt: float
    A: np.ndarray
    B_u: np.ndarray
    B_F: np.ndarray

    @property
    def nx(self) -> int:
        return self.actuator.nx

    @property
    def p(self) -> int:
        return self.actuator.p

    @property
    def rigid(self) -> bool:
        return self.actuator.rigid


def build_model(robot: Robot, *, rigid: bool = False, discretization: str = "zoh",
                dt: float) -> DiscreteModel:
    """Continuous Kronecker model of the robot's actuators, discretised with `discretization`."""
    act = continuous_model(robot.actuator, robot.p, rigid=rigid)
    A, B = discretize(act.A1, np.hstack([act.B1u, act.B1F]), dt, discretization)
    return DiscreteModel(robot=robot, actuator=act, discretization=discretization, dt=dt,
                         A=A, B_u=B[:, :act.p], B_F=B[:, act.p:])


def impedance(robot: Robot, q: np.ndarray, qd: np.ndarray,
              pseudo_mass: float) -> tuple[np.ndarray, np.ndarray]:
    """(Mt, b) of F' = Mt z'' + b (thesis 2.13-2.14), batched over the leading axes."""
    L = robot.moment_arm(q)
    Linv = 1.0 / L
    M = robot.mass_matrix(q)
    # L^-T M L^-1 with diagonal L: scale rows and columns
    Mz = M * Linv[..., :, None] * Linv[..., None, :]
    Mt = Mz - pseudo_mass * np.eye(L.shape[-1])
    Ldot_qd = robot.moment_arm_slope(q) * qd ** 2          # L-dot q' = L' q'^2 per joint
    inner = robot.coriolis(q, qd) + robot.gravity(q) - np.einsum("...ij,...j->...i", M, Linv * Ldot_qd)
    return Mt, Linv * inner


@dataclass(frozen=True)
class Linearization:
    """The frozen-coefficient model along one iterate X-hat (N steps).

    x[n+1] = A_lin[n] x[n] + B_lin[n] u[n] + bias[n]; F'[n] = F_x[n] x[n] + F_u[n] u[n] + F_b[n].
    Rows n = 0..N-1 (the last is not used by the dynamics).  Contact terms
    (`W`, `CJ`, `a_hat`, rows n = 0..N-2) are None without contacts.
    """

    A_lin: np.ndarray
    B_lin: np.ndarray
    bias: np.ndarray
    F_x: np.ndarray
    F_u: np.ndarray
    F_b: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    W: np.ndarray | None
    CJ: np.ndarray | None
    a_hat: np.ndarray | None

    def contact_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(W, CJ, a_hat); a `ModelError` for a robot without contacts."""
        if self.W is None or self.CJ is None or self.a_hat is None:
            raise ModelError("the linearization has no contact terms (the robot has no contacts)")
        return self.W, self.CJ, self.a_hat


def linearize(model: DiscreteModel, X: np.ndarray) -> Linearization:
    """Linearise along the iterate X (N x nx): F' elimination, (2.20) and the contact wrench."""
    X = np.asarray(X, dtype=float)
    act, robot = model.actuator, model.robot
    if X.ndim != 2 or X.shape[1] != act.nx:
        raise ModelError(f"an iterate has shape (N, {act.nx}), got {X.shape}")
    z = X @ act.Sz.T
    zd = X @ act.S.T
    q = robot.actuator_to_joint(z)
    L = robot.moment_arm(q)
    qd = zd / L
    Mt, b = impedance(robot, q, qd, robot.actuator.pseudo_mass)
    p = act.p
    Z = np.eye(p) - Mt @ (act.S @ act.B1F)
    # one batched solve for [F_x | F_u | F_b]
    rhs = np.concatenate([Mt @ (act.S @ act.A1), Mt @ (act.S @ act.B1u), b[..., None]], axis=-1)
    F = np.linalg.solve(Z, rhs)
    F_x, F_u, F_b = F[..., :act.nx], F[..., act.nx:act.nx + p], F[..., -1]
    A_lin = model.A + model.B_F @ F_x
    B_lin = model.B_u + model.B_F @ F_u
    bias = F_b @ model.B_F.T
    W = CJ = a_hat = None
    if robot.contact is not None:
        W, CJ, a_hat = _wrench_terms(robot, robot.contact, z, zd, model.dt)
    return Linearization(A_lin=A_lin, B_lin=B_lin, bias=bias, F_x=F_x, F_u=F_u, F_b=F_b,
                         q=q, qd=qd, W=W, CJ=CJ, a_hat=a_hat)


def _wrench_terms(robot: Robot, contact: ContactModel, z: np.ndarray, zd: np.ndarray,
                  dt: float):
    """(W, CJ, a_hat) for n = 0..N-2 from finite differences of the iterate.

    v = (z[n+1] - z[n]) / dT from positions, a = (z'[n+1] - z'[n]) / dT from the
    velocity states; q' = T v and q'' = T' v^2 + T a with T = 1/L, T' = -L'/L^3.
    """
    v = np.diff(z, axis=0) / dt
    a = np.diff(zd, axis=0) / dt
    q = robot.actuator_to_joint(z[:-1])
    L = robot.moment_arm(q)
    T, Tp = 1.0 / L, -robot.moment_arm_slope(q) / L ** 3
    W = contact.required_wrench(q, T * v, Tp * v ** 2 + T * a)
    CJ = contact.wrench_jacobian(q) * T[..., None, :]
    return W, CJ, a


def equilibrium(model: DiscreteModel, z_init: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x_eq, u_eq) at the configuration z_init: thesis Appendix A, (A.5).

    Linearise once at x_nom (springs undeflected, the motors carrying the whole
    length, at rest) and solve [[I - A_lin, -B_lin], [S_z, 0]] [x; u] = [bias; z].
    With the "thesis-code" B the fixed point has nonzero velocities; with exact
    ZOH it is static (sea-slp.md 2.6).
    """
    act = model.actuator
    z_init = np.asarray(z_init, dtype=float)
    # the motor carries the whole length: z on the y rows (z rows when rigid), delta = 0
    x_nom = act.Sz.T @ z_init - act.S_delta.T @ z_init
    lin = linearize(model, np.tile(x_nom, (2, 1)))
    nx, p = act.nx, act.p
    K = np.block([[np.eye(nx) - lin.A_lin[0], -lin.B_lin[0]], [act.Sz, np.zeros((p, p))]])
    sol = np.linalg.solve(K, np.concatenate([lin.bias[0], z_init]))
    return sol[:nx], sol[nx:]
