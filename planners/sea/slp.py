"""Sequential linear programming with the feasibility fallback (thesis 2.3, Algorithm 1).

    X-hat <- X_eq (Appendix A) at every step; X_base <- X-hat
    for j = 1 .. max_iterations:
        linearise at X-hat                       (2.13)-(2.20), wrench terms
        solve the LP, trust region centred on X_base
        if optimal:   X_in <- X-hat; X_out <- X*; X-hat <- X*; X_base <- X*
                      stop if j > 1 and ||X_in - X_out||_2 < tol
        else:         X-hat <- (X_in + X-hat) / 2          (Algorithm 1, line 6)

As in the author's code (sea-slp.md 2.10): the norm is the matrix 2-norm
(largest singular value) of the N x nx raw-state difference; on a failure only
the linearisation point moves back, while the trust-region centre and x_1 stay
at the last successful output; x_1 never changes.  If the very first LP fails
there is nothing to fall back to and `InfeasibleError` is raised (the Matlab
code crashes there).

The rigid variant uses the same path with the 2-state actuator; its initial
state and U_base come from the *compliant* equilibrium (sea-slp.md 2.6), and a
rigid optimum can warm-start the compliant problem (y <- z, y' <- z',
delta = delta' = 0; thesis 2.5: 17 iterations instead of 19).
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import InfeasibleError, ModelError
from .linearize import DiscreteModel, Linearization, build_model, equilibrium, linearize
from .lp import make_lp
from .robot import Robot
from .task import Task

__all__ = ["IterationRecord", "PlanResult", "TrustRegionSchedule", "plan", "initial_state",
           "shrinking_trust_region",
           "rigid_to_compliant"]

# trust region for iteration j given the records so far (None: the task's fixed value)
TrustRegionSchedule = Callable[[int, Sequence["IterationRecord"]], float]


@dataclass(frozen=True)
class IterationRecord:
    """One SLP iteration: LP status, convergence error, V* and the time per phase (s)."""

    iteration: int
    status: str
    accepted: bool
    error: float             # ||X_in - X_out||_2 (nan when the LP failed)
    v_star: float            # g . z'_N of this LP's output (nan when it failed)
    objective: float
    trust_region: float
    t_linearize: float
    t_update: float
    t_solve: float
    z: np.ndarray            # actuator lengths of the LP output (N x p), or of X-hat on failure


@dataclass(frozen=True)
class PlanResult:
    """The planner's answer and the evidence behind it.

    `x` (N x nx), `u` (N-1 x p), `phi` (N x contacts) are the last accepted LP
    solution; `linearization` holds the discrete matrices A_lin, B_lin, bias per
    step at the point that LP was built on; `log` has one record per iteration.
    """

    robot: Robot
    task: Task
    model: DiscreteModel
    backend: str
    converged: bool
    iterations: int
    v_star: float
    x: np.ndarray
    u: np.ndarray
    phi: np.ndarray
    x_init: np.ndarray
    u_base: np.ndarray
    linearization: Linearization
    log: tuple[IterationRecord, ...]
    time_total: float
    time_setup: float = 0.0

    @property
    def discretization(self) -> str:
        return self.model.discretization

    @property
    def z(self) -> np.ndarray:
        return self.x @ self.model.actuator.Sz.T

    @property
    def zdot(self) -> np.ndarray:
        return self.x @ self.model.actuator.S.T

    @property
    def errors(self) -> np.ndarray:
        return np.array([r.error for r in self.log])

    @property
    def z_iterates(self) -> np.ndarray:
        """(iterations, N, p): the z trajectory of every iteration (Fig. 2.5c)."""
        return np.stack([r.z for r in self.log])

    def phase_times(self) -> dict[str, float]:
        """Total seconds per phase over all iterations."""
        return {k: float(sum(getattr(r, "t_" + k) for r in self.log))
                for k in ("linearize", "update", "solve")}


def rigid_to_compliant(X_rigid: np.ndarray, p: int) -> np.ndarray:
    """Compliant states from rigid ones: y <- z, y' <- z', delta = delta' = 0."""
    X_rigid = np.asarray(X_rigid, dtype=float)
    X = np.zeros((X_rigid.shape[0], 4 * p))
    X[:, 2::4] = X_rigid[:, 0::2]
    X[:, 3::4] = X_rigid[:, 1::2]
    return X


def initial_state(robot: Robot, task: Task, *, rigid: bool,
                  discretization: str) -> tuple[np.ndarray, np.ndarray]:
    """(x_init, u_base): the compliant spring equilibrium at z_init (Appendix A).

    The rigid problem takes [z, z'] of that compliant equilibrium and its
    current, as the author's code does (sea-slp.md 2.6).
    """
    compliant = build_model(robot, rigid=False, discretization=discretization, dt=task.dt)
    x_eq, u_eq = equilibrium(compliant, task.z_init)
    if not rigid:
        return x_eq, u_eq
    z, zd = compliant.actuator.Sz @ x_eq, compliant.actuator.S @ x_eq
    x = np.empty(2 * robot.p)
    x[0::2], x[1::2] = z, zd
    return x, u_eq


def _warm_start(warm_start, model: DiscreteModel, N: int) -> np.ndarray:
    X = warm_start.x if isinstance(warm_start, PlanResult) else np.asarray(warm_start, dtype=float)
    p = model.p
    if X.shape == (N, 2 * p) and not model.rigid:
        X = rigid_to_compliant(X, p)
    if X.shape != (N, model.nx):
        raise ModelError(f"a warm start has shape ({N}, {model.nx}) (or ({N}, {2 * p}) rigid), "
                         f"got {X.shape}")
    return X


def plan(robot: Robot, *, task: Task | None = None, rigid: bool = False,
         discretization: str = "zoh", warm_start: PlanResult | np.ndarray | None = None,
         max_iterations: int | None = None, tolerance: float | None = None,
         trust_region: TrustRegionSchedule | None = None, backend: str = "highs",
         callback: Callable[[IterationRecord], None] | None = None) -> PlanResult:
    """Plan a trajectory for `robot` by sequential linear programming (Algorithm 1).

    `task` defaults to `robot.default_task()`; `max_iterations` and `tolerance`
    default to the task's.  `trust_region(j, log)` may shrink or grow the trust
    region per iteration (default: the task's constant).  `backend` names the LP
    implementation (`specc.planners.sea.lp.LP_BACKENDS`).  `callback` receives
    each `IterationRecord` as it is made.
    """
    t_start = time.perf_counter()
    task = robot.default_task() if task is None else task
    if task.p != robot.p:
        raise ModelError(f"the task is for {task.p} actuators, the robot {robot.name!r} has {robot.p}")
    max_iterations = task.max_iterations if max_iterations is None else max_iterations
    if max_iterations < 1:
        raise ModelError(f"the SLP needs max_iterations >= 1, got {max_iterations}")
    tolerance = task.tolerance if tolerance is None else tolerance
    model = build_model(robot, rigid=rigid, discretization=discretization, dt=task.dt)
    act = model.actuator
    x_init, u_base = initial_state(robot, task, rigid=rigid, discretization=discretization)
    if warm_start is None:
        X_hat = np.tile(x_init, (task.N, 1))
    else:
        X_hat = _warm_start(warm_start, model, task.N)
        x_init = X_hat[0].copy()            # the code's X_base <- warm start, x_1 included
    X_base = X_hat
    lp = make_lp(backend, model, task, x_init, u_base)
    t_setup = time.perf_counter() - t_start

    log: list[IterationRecord] = []
    X_in = None
    best: tuple[np.ndarray, np.ndarray, np.ndarray, Linearization, float] | None = None
    #                                        (X*, U*, Phi*, linearisation, v*)
    converged = False
    for j in range(1, max_iterations + 1):
        t0 = time.perf_counter()
        lin = linearize(model, X_hat)
        t1 = time.perf_counter()
        tr = task.trust_region if trust_region is None else float(trust_region(j, log))
        lp.update(lin, X_base @ act.Sz.T, tr)
        t2 = time.perf_counter()
        sol = lp.solve()
        t3 = time.perf_counter()
        if sol.ok:
            x, u, phi = sol.arrays()
            X_in, X_hat, X_base = X_hat, x, x
            err = float(np.linalg.norm(X_in - x, 2))
            v = float(task.velocity_gain @ (act.S @ x[-1]))
            best = (x, u, phi, lin, v)
            rec = IterationRecord(j, sol.status, True, err, v, sol.objective, tr,
                                  t1 - t0, t2 - t1, t3 - t2, x @ act.Sz.T)
        else:
            if X_in is None:
                raise InfeasibleError(f"the first LP of {robot.name!r} failed ({sol.status}); "
                                      "Algorithm 1 has no successful trajectory to fall back to")
            X_hat = 0.5 * (X_in + X_hat)
            rec = IterationRecord(j, sol.status, False, float("nan"), float("nan"), float("nan"),
                                  tr, t1 - t0, t2 - t1, t3 - t2, X_hat @ act.Sz.T)
        log.append(rec)
        if callback is not None:
            callback(rec)
        if sol.ok and j > 1 and rec.error < tolerance:
            converged = True
            break
    if best is None:  # not reached: the first iteration either succeeds or raises
        raise InfeasibleError(f"no LP of {robot.name!r} succeeded")
    X, U, Phi, lin, v = best
    return PlanResult(robot=robot, task=task, model=model, backend=backend, converged=converged,
                      iterations=len(log), v_star=v, x=X, u=U, phi=Phi, x_init=x_init,
                      u_base=u_base, linearization=lin, log=tuple(log),
                      time_total=time.perf_counter() - t_start, time_setup=t_setup)


def shrinking_trust_region(radius: float, *, factor: float = 0.5,
                           minimum: float = 1e-5) -> TrustRegionSchedule:
    """A trust-region schedule for problems where the plain SLP cycles.

    Starts at `radius`; whenever the convergence error of the last accepted
    iteration did not fall below that of the one before, the radius becomes
    `factor` times the largest actuator-length step just taken (never more than
    the current radius, never less than `minimum`).  Draco's nominal 0.1 m is
    larger than either stroke, so it never binds (sea-slp.md 2.7); shrinking it
    relative to the step taken is what breaks a two-cycle of the iteration.
    """
    state = {"radius": float(radius), "seen": 0}

    def schedule(j: int, log: Sequence[IterationRecord]) -> float:
        acc = [r for r in log if r.accepted]
        if len(acc) > state["seen"] and len(acc) >= 3:
            state["seen"] = len(acc)
            if acc[-1].error >= acc[-2].error:
                step = float(np.abs(acc[-1].z - acc[-2].z).max())
                state["radius"] = max(minimum, min(state["radius"], factor * step))
        return state["radius"]

    return schedule
