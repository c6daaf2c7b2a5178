"""The thesis's figures of chapter 2, drawn with matplotlib (Agg backend, PNG files).

    fig2_4_convergence.png      error of each SLP iteration (Fig. 2.4)
    fig2_5_deflection_current.png  spring deflections and currents of the plan (Fig. 2.5a-b)
    fig2_5c_z_iterations.png    z of every iteration (Fig. 2.5c; Fig. 2.8 for the zero-input test)
    fig2_7_com_velocity.png     compliant vs rigid upward COM velocity, planned and simulated (Fig. 2.7)
    fig2_9_pseudo_mass.png      spring-mode frequency vs pseudo-mass (Fig. 2.9)
    zero_input_energy.png       energy of the zero-input release, discrete and continuous

Each function takes results computed elsewhere (`slp.plan`, `simulate`,
`studies`) and a directory, writes one file and returns its path.
"""
from __future__ import annotations

import os

import numpy as np

__all__ = ["plot_convergence", "plot_deflection_current", "plot_z_iterations",
           "plot_com_velocity", "plot_pseudo_mass", "plot_zero_input_energy", "velocity_trace"]


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, directory: str, name: str) -> str:
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def _t(n: int, dt: float) -> np.ndarray:
    return dt * np.arange(n)


def velocity_trace(robot, task, q: np.ndarray, zd: np.ndarray) -> tuple[np.ndarray, str]:
    """The figure of merit over time: the COM's upward velocity where the robot
    has one (Draco), else g . z' (P170: -z')."""
    jac = getattr(robot, "com_velocity_jacobian", None)
    if callable(jac):
        return np.einsum("ni,ni->n", jac(q)[:, 1, :], zd), "COM upward velocity (m/s)"
    return zd @ task.velocity_gain, "V = g . z' (m/s)"


def plot_convergence(result, directory: str) -> str:
    """Fig. 2.4: ||X_j - X_{j-1}||_2 per iteration, and the z distance to the final iterate."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    j = np.array([r.iteration for r in result.log])
    ax.semilogy(j, result.errors, "o-", label=r"$\|X_j - X_{j-1}\|_2$")
    zs = result.z_iterates
    dist = np.array([np.linalg.norm(z - zs[-1], 2) for z in zs])
    ax.semilogy(j[:-1], dist[:-1], "s--", label=r"$\|z_j - z_{final}\|_2$")
    ax.axhline(result.task.tolerance, color="gray", lw=0.8, ls=":", label="tolerance")
    ax.set_xlabel("SLP iteration j")
    ax.set_ylabel("error")
    kind = "rigid" if result.model.rigid else "compliant"
    ax.set_title(f"{result.robot.name} {kind}, {result.discretization}: convergence")
    ax.legend()
    return _save(fig, directory, "fig2_4_convergence.png")


def plot_deflection_current(result, directory: str) -> str:
    """Fig. 2.5a-b: spring deflections (compliant plans) and the planned currents."""
    plt = _pyplot()
    act, task = result.model.actuator, result.task
    rows = 1 if result.model.rigid else 2
    fig, axes = plt.subplots(rows, 1, figsize=(6.5, 3 * rows + 0.5), sharex=True, squeeze=False)
    axes = axes[:, 0]
    t = _t(task.N, task.dt)
    if not result.model.rigid:
        d = result.x @ act.S_delta.T
        for i in range(act.p):
            axes[0].plot(t, 1e3 * d[:, i], label=f"delta{i + 1}")
        axes[0].axhline(1e3 * task.delta_max, color="gray", ls=":", lw=0.8)
        axes[0].axhline(-1e3 * task.delta_max, color="gray", ls=":", lw=0.8)
        axes[0].set_ylabel("spring deflection (mm)")
        axes[0].legend()
    ax = axes[-1]
    for i in range(act.p):
        ax.step(t[:-1], result.u[:, i], where="post", label=f"u{i + 1}")
    ax.axhline(task.current_max, color="gray", ls=":", lw=0.8)
    ax.axhline(-task.current_max, color="gray", ls=":", lw=0.8)
    ax.set_ylabel("current (A)")
    ax.set_xlabel("t (s)")
    ax.legend()
    axes[0].set_title(f"{result.robot.name} {'rigid' if result.model.rigid else 'compliant'} plan "
                      f"({result.discretization})")
    return _save(fig, directory, "fig2_5_deflection_current.png")


def plot_z_iterations(z_iterates: np.ndarray, dt: float, directory: str, *, title: str,
                      name: str = "fig2_5c_z_iterations.png") -> str:
    """Fig. 2.5c / 2.8: actuator lengths of every iteration, light to dark."""
    plt = _pyplot()
    z_iterates = np.asarray(z_iterates)
    k, N, p = z_iterates.shape
    fig, axes = plt.subplots(p, 1, figsize=(6.5, 2.6 * p + 0.5), sharex=True, squeeze=False)
    t = _t(N, dt)
    cmap = plt.get_cmap("viridis")
    for i in range(p):
        ax = axes[i, 0]
        for j in range(k):
            ax.plot(t, z_iterates[j, :, i], color=cmap(j / max(1, k - 1)), lw=0.9)
        ax.set_ylabel(f"z{i + 1} (m)")
    axes[-1, 0].set_xlabel("t (s)")
    axes[0, 0].set_title(f"{title}: {k} iterations (light: first, dark: last)")
    return _save(fig, directory, name)


def plot_com_velocity(results, reports, directory: str) -> str:
    """Fig. 2.7: the planned figure of merit over time for each plan in `results`,
    with the continuous simulations of `reports` (`simulate.ConsistencyReport`s) dashed."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    label = ""
    for res in results:
        task, robot = res.task, res.robot
        q = robot.actuator_to_joint(res.z)
        v, label = velocity_trace(robot, task, q, res.zdot)
        kind = "rigid" if res.model.rigid else "compliant"
        ax.plot(_t(task.N, task.dt), v, lw=1.6, label=f"{kind} plan (V* = {res.v_star:.3f})")
    for rep in reports:
        sim = rep.sim
        v, _ = velocity_trace(sim.robot, results[0].task, sim.q, sim.zdot)
        ax.plot(sim.t, v, ls="--", lw=1.0,
                label=f"{rep.plan} plan on {rep.model} robot (simulated, {v[-1]:.3f})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(label)
    ax.set_title(f"{results[0].robot.name}: compliant vs rigid ({results[0].discretization})")
    ax.legend(fontsize=8)
    return _save(fig, directory, "fig2_7_com_velocity.png")


def plot_pseudo_mass(sweep, directory: str) -> str:
    """Fig. 2.9: max |eig A1| and the discrete model's mode against M_p, with the
    continuous system's (independent of M_p)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    m = sweep.masses
    ax.plot(m, sweep.a1, "o-", label=r"$A_1$ (actuator with pseudo-mass)")
    ax.plot(m, sweep.a_lin, "s-", label=r"$A_{lin}$ (discrete, along the plan)")
    ax.plot(m, sweep.continuous, "k--", label="continuous (coupled, nonlinear)")
    if sweep.crossing is not None:
        ax.axvline(sweep.crossing, color="gray", ls=":", lw=0.8,
                   label=f"crossing M_p = {sweep.crossing:.0f} kg")
    ax.set_yscale("log")
    ax.set_xlabel("pseudo-mass M_p (kg)")
    ax.set_ylabel("max eigenvalue frequency (rad/s)")
    ax.set_title(f"pseudo-mass selection ({sweep.discretization}, dT = {sweep.dt} s)")
    ax.legend()
    return _save(fig, directory, "fig2_9_pseudo_mass.png")


def plot_zero_input_energy(result, directory: str) -> str:
    """Energy (J) of the zero-input release: the discrete fall and the continuous reference."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(_t(result.N, result.dt), result.energy,
            label=f"discrete, M_p = {result.pseudo_mass:g} kg ({100 * result.fluctuation:.2f} %)")
    ax.plot(result.continuous_t, result.continuous_energy, "k--",
            label=f"continuous ({100 * result.continuous_fluctuation:.1e} %)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("E incl. dissipated (J)")
    ax.set_title(f"zero-input release, dT = {result.dt} s, {result.discretization}")
    ax.legend()
    return _save(fig, directory, "zero_input_energy.png")
