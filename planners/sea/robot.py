"""The robot side of the planner: what a robot must provide (thesis 2.2.2).

The planner sees a robot only through `Robot`: its p transmissions z = z(q)
with moment arms L(q) = dz/dq and their slopes L'(q) (thesis 2.12, 2.14, 2.22),
the rigid-body terms M(q), C(q, q'), G(q) of M q'' + C + G = L^T F (2.12), the
actuator parameters, and optionally a `ContactModel` (thesis 2.4.2).  Every
method is vectorised: `q` has shape (..., p) and results carry the same leading
axes, so a whole trajectory is linearised in one numpy call.

A user adds a robot by writing a class with these members; `isinstance(obj,
Robot)` checks their presence at run time.  Shipped: `specc.planners.sea.draco`
(the two-link Draco leg) and `specc.planners.sea.p170` (the one-joint testbed).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from .actuator import SEAParams

if TYPE_CHECKING:
    from .task import Task

__all__ = ["Robot", "ContactModel"]


@runtime_checkable
class ContactModel(Protocol):
    """Contacts as non-negative intensities Phi along friction-cone edges.

    `basis` has one row per intensity: the wrench [F_x, F_y, tau] that a unit
    intensity exerts (so the contact wrench is basis^T Phi).  `required_wrench`
    is the wrench the contacts must supply for the robot to move with (q, q',
    q''); `wrench_jacobian` its derivative with respect to q'' (the only part
    the LP keeps linear, sea-slp.md 2.8).
    """

    basis: np.ndarray

    def required_wrench(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray: ...

    def wrench_jacobian(self, q: np.ndarray) -> np.ndarray: ...


@runtime_checkable
class Robot(Protocol):
    """A robot driven by p identical SEAs, one per joint, through transmissions."""

    name: str
    actuator: SEAParams
    contact: ContactModel | None

    @property
    def p(self) -> int: ...

    def joint_to_actuator(self, q: np.ndarray) -> np.ndarray:
        """z(q), shape (..., p)."""
        ...

    def actuator_to_joint(self, z: np.ndarray) -> np.ndarray:
        """q(z), the inverse transmission; raises `ModelError` outside its range."""
        ...

    def moment_arm(self, q: np.ndarray) -> np.ndarray:
        """L(q) = dz/dq, the diagonal of L (thesis 2.22), shape (..., p)."""
        ...

    def moment_arm_slope(self, q: np.ndarray) -> np.ndarray:
        """L'(q) = d^2 z/dq^2 (so L-dot q' = L' q'^2), shape (..., p)."""
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (..., p, p)."""
        ...

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, q'), shape (..., p)."""
        ...

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), shape (..., p)."""
        ...

    def default_task(self) -> "Task":
        """The planning problem the robot is shipped with (horizon, limits, cost)."""
        ...
