"""Discretisation of the actuator admittance (thesis 2.2.3, (2.18)-(2.19)).

Two input matrices, selected by name:

* ``"zoh"``: the exact zero-order hold the thesis text states,
  B = int_0^dT e^{A1 (dT - s)} ds B1, read off the top-right block of
  expm([[A1 dT, B1 dT], [0, 0]]).
* ``"thesis-code"``: what the author's `get_discrete_matrices.m` computes.  Its
  100-term Riemann sum has a summand independent of the loop index, so it
  collapses to B = dT e^{0.99 A1 dT} B1 (sea-slp.md 1.5): roughly "apply the input
  at the start of the step and carry it for the whole step".  The published
  1.92 / 1.65 m/s and the stored trajectories rely on it.

A = e^{A1 dT} in both.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from .errors import ModelError

__all__ = ["DISCRETIZATIONS", "discretize"]

DISCRETIZATIONS = ("zoh", "thesis-code")

# the code's sum evaluates every one of its 100 terms at the 99th sub-step
_THESIS_CODE_FRACTION = 0.99


def discretize(A1: np.ndarray, B1: np.ndarray, dt: float,
               method: str = "zoh") -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of x[n+1] = A x[n] + B w[n] with w held over the step of length dt."""
    if method not in DISCRETIZATIONS:
        raise ModelError(f"unknown discretization {method!r}; known: {', '.join(DISCRETIZATIONS)}")
    if dt <= 0:
        raise ModelError(f"the time step must be positive, got {dt}")
    nx, nw = B1.shape
    if method == "zoh":
        aug = np.zeros((nx + nw, nx + nw))
        aug[:nx, :nx] = A1 * dt
        aug[:nx, nx:] = B1 * dt
        E = expm(aug)
        return E[:nx, :nx], E[:nx, nx:]
    return expm(A1 * dt), dt * expm(_THESIS_CODE_FRACTION * dt * A1) @ B1
