"""Dynamic consistency: the continuous nonlinear robot under the planned currents.

Thesis 2.4.3 and 2.6 (Fig. 2.13, Table 2.7): a plan is *dynamically consistent*
when the robot, driven open loop by the planned currents, follows the planned
trajectory.  The planner's model is a discretised, frozen-coefficient
approximation with a fictitious pseudo-mass; this module integrates the model it
approximates, written from the physics rather than from the planner's matrices:

per actuator i (thesis 2.1-2.4, with f the differential's back-force and F the
force on the robot):

    spring   M_s delta'' + beta_s delta' + k delta = -f
    motor    M_m y''     + beta_m y'             = k_m u - f
    load     M_L z''     + beta_L z'             = f - F          (no pseudo-mass)
    z = delta + y = z_i(q_i),  so  delta'' + y'' = L_i q_i'' + L_i' q_i'^2

and the robot (2.12): M(q) q'' + C(q, q') + G(q) = L^T F.

At each instant the accelerations (delta'', y'', q'') and forces (f, F) are the
solution of that 5p x 5p linear system; the state is (delta, delta', y, y') of
every actuator plus (q, q') of the leg, 6p numbers, integrated by
`scipy.integrate.solve_ivp` over each step with the step's current held (the
plan's zero-order hold).  The closure z(q) = delta + y is an invariant of the
exact flow; its numerical drift is reported.  The foot stays on the ground (the
planner's contact model assumes it; the contact wrench the motion needs is
recomputed and checked against the friction cones).

The rigid actuator ("without considering the spring subsystem", 2.4.3) is the
motor driving the load directly: (M_m + M_L) z'' + (beta_m + beta_L) z' = k_m u - F,
state (q, q').

`consistency(result)` runs the plan's currents through the model of the kind it
was planned for and reports tracking error and achieved final velocity;
`consistency_reports(result)` adds, for a rigid plan, the same currents on the
*compliant* actuator, the thesis's argument that a rigid plan is not
dynamically consistent with a compliant robot (Fig. 2.13 f-j: 8.21 % error in
the final velocity on the P170).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import nnls

from .errors import ModelError
from .robot import Robot

__all__ = ["Simulation", "ConsistencyReport", "simulate", "consistency", "consistency_reports",
           "actuator_energy"]


@dataclass(frozen=True)
class Simulation:
    """The continuous model sampled on the plan's grid t_n = n dT, n = 0..N-1.

    `x` holds the actuator states in the planner's layout (compliant: delta,
    delta', y, y' per actuator; rigid: z, z'), `q`, `qd` the leg's joints, `u`
    the currents applied over each step.  `closure_drift` is max |z(q) - (delta + y)|
    (m, compliant only), `dissipated` the energy the dampers took (J) up to each
    sample.
    """

    robot: Robot
    rigid: bool
    t: np.ndarray
    x: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    dissipated: np.ndarray
    closure_drift: float
    nfev: int

    @property
    def z(self) -> np.ndarray:
        return self.robot.joint_to_actuator(self.q)

    @property
    def zdot(self) -> np.ndarray:
        return self.robot.moment_arm(self.q) * self.qd

    @property
    def delta(self) -> np.ndarray | None:
        return None if self.rigid else self.x[:, 0::4]


def _accelerations(robot: Robot, rigid: bool, s: np.ndarray, u: np.ndarray):
    """(state derivative, dissipated power) of the continuous model at state s."""
    P, p = robot.actuator, robot.p
    if rigid:
        q, qd = s[:p], s[p:]
        L, Lp = robot.moment_arm(q), robot.moment_arm_slope(q)
        M = robot.mass_matrix(q)
        rhs_robot = -robot.coriolis(q, qd) - robot.gravity(q)
        zd = L * qd
        beta = P.motor_damping + P.load_damping
        mass = P.motor_mass + P.load_mass
        # unknowns [q'' (p), F (p)]
        K = np.zeros((2 * p, 2 * p))
        r = np.zeros(2 * p)
        K[:p, :p] = mass * np.diag(L)
        K[:p, p:] = np.eye(p)
        r[:p] = P.motor_constant * u - beta * zd - mass * Lp * qd ** 2
        K[p:, :p] = M
        K[p:, p:] = -np.diag(L)
        r[p:] = rhs_robot
        sol = np.linalg.solve(K, r)
        return np.concatenate([qd, sol[:p]]), float(beta * zd @ zd)
    xa, q, qd = s[:4 * p], s[4 * p:5 * p], s[5 * p:]
    d, dd, yd = xa[0::4], xa[1::4], xa[3::4]
    L, Lp = robot.moment_arm(q), robot.moment_arm_slope(q)
    M = robot.mass_matrix(q)
    zd = dd + yd
    I, O = np.eye(p), np.zeros((p, p))
    # unknowns [delta'', y'', q'', f, F], one block row per equation of the module docstring
    K = np.block([
        [P.spring_mass * I, O, O, I, O],
        [O, P.motor_mass * I, O, I, O],
        [P.load_mass * I, P.load_mass * I, O, -I, I],
        [I, I, -np.diag(L), O, O],
        [O, O, M, O, -np.diag(L)],
    ])
    r = np.concatenate([
        -P.spring_damping * dd - P.spring_stiffness * d,
        P.motor_constant * u - P.motor_damping * yd,
        -P.load_damping * zd,
        Lp * qd ** 2,
        -robot.coriolis(q, qd) - robot.gravity(q),
    ])
    sol = np.linalg.solve(K, r)
    dxa = np.empty(4 * p)
    dxa[0::4], dxa[1::4], dxa[2::4], dxa[3::4] = dd, sol[:p], yd, sol[p:2 * p]
    power = P.spring_damping * dd @ dd + P.motor_damping * yd @ yd + P.load_damping * zd @ zd
    return np.concatenate([dxa, qd, sol[2 * p:3 * p]]), float(power)


def _initial(robot: Robot, rigid: bool, x0: np.ndarray) -> np.ndarray:
    p = robot.p
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != ((2 if rigid else 4) * p,):
        raise ModelError(f"an initial actuator state of {robot.name!r} has "
                         f"{(2 if rigid else 4) * p} entries, got shape {x0.shape}")
    if rigid:
        z, zd = x0[0::2], x0[1::2]
    else:
        z, zd = x0[0::4] + x0[2::4], x0[1::4] + x0[3::4]
    q = robot.actuator_to_joint(z)
    qd = zd / robot.moment_arm(q)
    return np.concatenate([x0, q, qd]) if not rigid else np.concatenate([q, qd])


def simulate(robot: Robot, u: np.ndarray, x0: np.ndarray, dt: float, *, rigid: bool = False,
             method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12) -> Simulation:
    """Integrate the continuous model from actuator state x0 under the currents u.

    `u` has one row per step (N-1 x p), each held for `dt` seconds; `x0` is in
    the planner's layout.  Returns the N samples at the step boundaries.
    """
    p = robot.p
    u = np.asarray(u, dtype=float).reshape(-1, p)
    if dt <= 0:
        raise ModelError(f"the time step must be positive, got {dt}")
    s = _initial(robot, rigid, x0)
    states, diss = [s], [0.0]
    nfev = 0
    for n, un in enumerate(u):
        def f(_t, y, un=un):
            ds, pw = _accelerations(robot, rigid, y[:-1], un)
            return np.append(ds, pw)
        sol = solve_ivp(f, (n * dt, (n + 1) * dt), np.append(states[-1], diss[-1]),
                        method=method, rtol=rtol, atol=atol)
        if not sol.success:
            raise ModelError(f"the continuous {robot.name!r} model failed at step {n}: {sol.message}")
        nfev += sol.nfev
        states.append(sol.y[:-1, -1])
        diss.append(sol.y[-1, -1])
    S = np.array(states)
    if rigid:
        q, qd = S[:, :p], S[:, p:]
        z, zd = robot.joint_to_actuator(q), robot.moment_arm(q) * qd
        x = np.empty((len(S), 2 * p))
        x[:, 0::2], x[:, 1::2] = z, zd
        drift = 0.0
    else:
        x, q, qd = S[:, :4 * p], S[:, 4 * p:5 * p], S[:, 5 * p:]
        drift = float(np.max(np.abs(robot.joint_to_actuator(q) - (x[:, 0::4] + x[:, 2::4]))))
    return Simulation(robot=robot, rigid=rigid, t=dt * np.arange(len(S)), x=x, q=q, qd=qd, u=u,
                      dissipated=np.array(diss), closure_drift=drift, nfev=nfev)


def actuator_energy(sim: Simulation, *, potential_datum: float = 0.0) -> np.ndarray:
    """Physical energy (J) at each sample, dissipated energy included.

    E = 1/2 q'^T M(q) q' + sum_i [1/2 M_m y_i'^2 + 1/2 M_s delta_i'^2 + 1/2 k delta_i^2]
        + U_grav(q) + (energy dissipated by beta_s, beta_m, beta_L so far).
    Every spring's potential is included (the author's `checks.m` leaves out
    the knee's) and the fictitious pseudo-mass carries none.  The gravity
    potential is `gravity_potential` (zero at the first sample) plus
    `potential_datum`.
    With M_L = 0 the load carries no kinetic energy of its own.
    """
    robot, P = sim.robot, sim.robot.actuator
    M = robot.mass_matrix(sim.q)
    kin = 0.5 * np.einsum("ni,nij,nj->n", sim.qd, M, sim.qd)
    if sim.rigid:
        kin = kin + 0.5 * (P.motor_mass + P.load_mass) * np.sum(sim.zdot ** 2, axis=1)
        act = 0.0
    else:
        d, dd, yd = sim.x[:, 0::4], sim.x[:, 1::4], sim.x[:, 3::4]
        kin = kin + 0.5 * P.load_mass * np.sum(sim.zdot ** 2, axis=1)
        act = np.sum(0.5 * P.motor_mass * yd ** 2 + 0.5 * P.spring_mass * dd ** 2
                     + 0.5 * P.spring_stiffness * d ** 2, axis=1)
    return kin + act + gravity_potential(robot, sim.q) + potential_datum + sim.dissipated


def gravity_potential(robot: Robot, q: np.ndarray) -> np.ndarray:
    """U(q_n) - U(q_0) as the line integral of G(q) . dq along the samples (J).

    Each segment uses Simpson's rule on the straight line between samples; for
    a gradient field the result does not depend on the path, so this is exact
    up to the quadrature error of one segment.
    """
    q = np.asarray(q, dtype=float)
    a, b = q[:-1], q[1:]
    dq = b - a
    g = (robot.gravity(a) + 4 * robot.gravity(0.5 * (a + b)) + robot.gravity(b)) / 6
    return np.concatenate([[0.0], np.cumsum(np.sum(g * dq, axis=1))])


@dataclass(frozen=True)
class ConsistencyReport:
    """The plan's currents on a continuous model, against the plan.

    Velocities in m/s: `v_planned` is the planner's V* = g . z'_N, `v_achieved`
    the same figure of merit on the simulated z'_N, `v_com_planned` and
    `v_com_achieved` the COM's upward velocity at t_N (Draco; the robot's
    `com_velocity_jacobian` at the actual final configuration; None if the robot
    has none).  Tracking errors compare the simulated and planned actuator
    lengths z (m) and velocities z' (m/s) on the N grid points;
    `contact_violation` is the largest distance (N, N m) of the required contact
    wrench from the friction cones along the simulation (0: the foot could stay
    down), `contact_violation_plan` the same measure on the planned trajectory
    (not 0 either: the LP keeps the wrench only linearised), None without contacts.
    """

    plan: str                 # "compliant" | "rigid"
    model: str                # "compliant" | "rigid": the actuator simulated
    discretization: str
    v_planned: float
    v_achieved: float
    v_com_planned: float | None
    v_com_achieved: float | None
    z_error_max: float
    z_error_rms: float
    zdot_error_max: float
    z_final_error: float
    delta_max: float | None   # largest |spring deflection| in the simulation (m)
    closure_drift: float
    contact_violation: float | None
    contact_violation_plan: float | None
    sim: Simulation

    @property
    def velocity_error(self) -> float:
        """Relative error of the achieved final velocity (thesis Table 2.7's
        tracking error): the COM's, where the robot defines one, else V*'s."""
        if self.v_com_achieved is not None and self.v_com_planned:
            return abs(self.v_com_achieved - self.v_com_planned) / abs(self.v_com_planned)
        return abs(self.v_achieved - self.v_planned) / abs(self.v_planned)

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in (
            "plan", "model", "discretization", "v_planned", "v_achieved", "v_com_planned",
            "v_com_achieved", "z_error_max", "z_error_rms", "zdot_error_max", "z_final_error",
            "delta_max", "closure_drift", "contact_violation", "contact_violation_plan")}
        d["velocity_error"] = self.velocity_error
        return d


def _com_vy(robot: Robot, q: np.ndarray, zd: np.ndarray) -> float | None:
    jac = getattr(robot, "com_velocity_jacobian", None)
    if not callable(jac):
        return None
    return float(jac(q)[1] @ zd)


def _contact_violation(robot: Robot, q: np.ndarray, qd: np.ndarray, dt: float) -> float | None:
    """max over the steps of min_{Phi >= 0} |basis^T Phi - W|, W the wrench that the
    motion sampled as (q, q') needs (finite differences of the samples, as the
    planner's wrench model takes them, sea-slp.md 2.8)."""
    contact = robot.contact
    if contact is None:
        return None
    qdd = np.diff(qd, axis=0) / dt
    qd = np.diff(q, axis=0) / dt
    W = contact.required_wrench(q[:-1], qd, qdd)
    B = np.asarray(contact.basis, dtype=float).T
    return float(max(nnls(B, w)[1] for w in W))


def consistency(result, *, model: str | None = None, **options) -> ConsistencyReport:
    """Simulate `result.u` (a `PlanResult`) on the continuous model of kind `model`
    (default: the kind the plan was made for) and compare with the plan.

    A rigid plan on the compliant model starts from the compliant spring
    equilibrium the rigid plan's initial state was taken from (sea-slp.md 2.6).
    """
    from .slp import initial_state

    robot, task = result.robot, result.task
    plan_kind = "rigid" if result.model.rigid else "compliant"
    model = plan_kind if model is None else model
    if model not in ("compliant", "rigid"):
        raise ModelError(f"unknown actuator model {model!r}; use compliant or rigid")
    rigid = model == "rigid"
    if rigid == result.model.rigid:
        x0 = result.x_init
    else:
        x0, _ = initial_state(robot, task, rigid=rigid, discretization=result.discretization)
    sim = simulate(robot, result.u, x0, task.dt, rigid=rigid, **options)
    z_plan, zd_plan = result.z, result.zdot
    ez = sim.z - z_plan
    q_plan_N = robot.actuator_to_joint(z_plan[-1])
    return ConsistencyReport(
        plan=plan_kind, model=model, discretization=result.discretization,
        v_planned=float(result.v_star),
        v_achieved=float(task.velocity_gain @ sim.zdot[-1]),
        v_com_planned=_com_vy(robot, q_plan_N, zd_plan[-1]),
        v_com_achieved=_com_vy(robot, sim.q[-1], sim.zdot[-1]),
        z_error_max=float(np.max(np.abs(ez))), z_error_rms=float(np.sqrt(np.mean(ez ** 2))),
        zdot_error_max=float(np.max(np.abs(sim.zdot - zd_plan))),
        z_final_error=float(np.max(np.abs(ez[-1]))),
        delta_max=None if sim.delta is None else float(np.max(np.abs(sim.delta))),
        closure_drift=sim.closure_drift,
        contact_violation=_contact_violation(robot, sim.q, sim.qd, task.dt),
        contact_violation_plan=_contact_violation(
            robot, robot.actuator_to_joint(z_plan),
            zd_plan / robot.moment_arm(robot.actuator_to_joint(z_plan)), task.dt),
        sim=sim)


def consistency_reports(result, **options) -> list[ConsistencyReport]:
    """The plan on its own model; a rigid plan also on the compliant actuator."""
    out = [consistency(result, **options)]
    if result.model.rigid:
        out.append(consistency(result, model="compliant", **options))
    return out
