"""The unlumped three-mass SEA and its p-joint Kronecker form.

Thesis (Schlossman 2019) section 2.2.1, equations (2.1)-(2.11); sea-slp.md
section 1.  One actuator is a spring, a motor and a load subsystem joined by a
differential, z = delta + y (2.1).  Eliminating the differential force f gives
the descriptor form E0 x' = A0 x + B0u u + B0F F' (2.6) with the state
x = [delta, delta', y, y'] and F' = F - M_p z'' (2.5); p identical actuators
stack as I_p (x) E0 etc. (2.9)-(2.10), so A1 = (I_p (x) E0)^-1 (I_p (x) A0) (2.11).

The rigid variant (thesis 2.4.3: "without considering the spring subsystem")
has the state [z, z'] per actuator and (M_m + M_L + M_p) z'' + (beta_m + beta_L) z'
= k_m u - F' (sea-slp.md 2.11).  Both variants come out of `continuous_model` as
the same `ActuatorModel` record, so every later stage has one code path.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError

__all__ = ["SEAParams", "ActuatorModel", "descriptor", "continuous_model"]


@dataclass(frozen=True)
class SEAParams:
    """Parameters of one SEA, all in linear actuator-side units (m, kg, N, N s/m).

    `motor_constant` is the *effective* gain in the motor row: the Draco code
    stores -157 N/A and negates it when building the matrix, so it is +157 here
    (sea-slp.md 1.2, pitfall 5.1.3).  `load_mass + pseudo_mass` is M_Sigma of E0;
    only `pseudo_mass` is subtracted in the robot impedance (thesis 2.13).
    """

    spring_mass: float          # M_s
    spring_damping: float       # beta_s
    spring_stiffness: float     # k
    motor_mass: float           # M_m, reflected through the ball screw
    motor_damping: float        # beta_m
    motor_constant: float       # k_m (effective sign)
    load_mass: float            # M_L
    pseudo_mass: float          # M_p (fictitious, tunes the spring mode; thesis 2.3.1)
    load_damping: float = 0.0   # beta_L

    @property
    def load_total(self) -> float:
        """M_Sigma = M_L + M_p, the load entry of E0."""
        return self.load_mass + self.pseudo_mass


def descriptor(params: SEAParams, *, rigid: bool = False) -> tuple[np.ndarray, ...]:
    """(E0, A0, B0u, B0F) of one actuator (thesis 2.6; rigid: 2 states).

    The compliant rows 2 and 4 are the spring and motor equations each plus the
    load equation, which eliminates f (sea-slp.md 1.2).
    """
    P = params
    ms = P.load_total
    if rigid:
        E0 = np.array([[1.0, 0.0], [0.0, P.motor_mass + ms]])
        A0 = np.array([[0.0, 1.0], [0.0, -(P.motor_damping + P.load_damping)]])
        B0u = np.array([[0.0], [P.motor_constant]])
        B0F = np.array([[0.0], [-1.0]])
        return E0, A0, B0u, B0F
    bs, bl, bm = P.spring_damping, P.load_damping, P.motor_damping
    E0 = np.array([[1.0, 0.0, 0.0, 0.0],
                   [0.0, P.spring_mass + ms, 0.0, ms],
                   [0.0, 0.0, 1.0, 0.0],
                   [0.0, ms, 0.0, P.motor_mass + ms]])
    A0 = np.array([[0.0, 1.0, 0.0, 0.0],
                   [-P.spring_stiffness, -(bs + bl), 0.0, -bl],
                   [0.0, 0.0, 0.0, 1.0],
                   [0.0, -bl, 0.0, -(bl + bm)]])
    B0u = np.array([[0.0], [0.0], [0.0], [P.motor_constant]])
    B0F = np.array([[0.0], [-1.0], [0.0], [-1.0]])
    return E0, A0, B0u, B0F


@dataclass(frozen=True)
class ActuatorModel:
    """The continuous p-actuator model x' = A1 x + B1u u + B1F F' (thesis 2.11).

    Selectors (rows = actuators, columns = states): `S` picks z' (and so z'' of
    x', thesis 2.16), `Sz` picks z (A.4), `S_delta` the spring deflections (no
    rows when rigid), `S_motor_velocity` the ball-screw velocity (y' compliant,
    z' rigid: sea-slp.md 2.7).
    """

    params: SEAParams
    p: int
    rigid: bool
    A1: np.ndarray
    B1u: np.ndarray
    B1F: np.ndarray
    S: np.ndarray
    Sz: np.ndarray
    S_delta: np.ndarray
    S_motor_velocity: np.ndarray
    state_names: tuple[str, ...]

    @property
    def nx(self) -> int:
        return self.A1.shape[0]

    @property
    def states_per_actuator(self) -> int:
        return self.nx // self.p


def continuous_model(params: SEAParams, p: int, *, rigid: bool = False) -> ActuatorModel:
    """Stack p identical actuators in the Kronecker form of thesis (2.9)-(2.11)."""
    if p < 1:
        raise ModelError(f"an SEA model needs at least one actuator, got p={p}")
    E0, A0, B0u, B0F = descriptor(params, rigid=rigid)
    Ip = np.eye(p)
    E = np.kron(Ip, E0)
    A1 = np.linalg.solve(E, np.kron(Ip, A0))
    B1u = np.linalg.solve(E, np.kron(Ip, B0u))
    B1F = np.linalg.solve(E, np.kron(Ip, B0F))
    if rigid:
        sel = {"S": [0, 1], "Sz": [1, 0], "S_delta": None, "S_motor_velocity": [0, 1]}
        names: tuple[str, ...] = ("z", "zdot")
    else:
        sel = {"S": [0, 1, 0, 1], "Sz": [1, 0, 1, 0], "S_delta": [1, 0, 0, 0],
               "S_motor_velocity": [0, 0, 0, 1]}
        names = ("delta", "deltadot", "y", "ydot")
    n1 = E0.shape[0]
    mats = {k: (np.zeros((0, p * n1)) if v is None else np.kron(Ip, np.array([v], float)))
            for k, v in sel.items()}
    state_names = tuple(f"{s}{i + 1}" for i in range(p) for s in names)
    return ActuatorModel(params=params, p=p, rigid=rigid, A1=A1, B1u=B1u, B1F=B1F,
                         state_names=state_names, **mats)
