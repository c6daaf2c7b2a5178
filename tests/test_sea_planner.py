"""The SEA planner end to end (specc.planners.sea.plan): the thesis' numbers, the
stored optimal trajectories, both discretisations, Algorithm 1's fallback and the
LP backends.

Expected values (Schlossman 2019, 2.4.3 and 2.5; sea-slp.md 4.1) are computed by
the planner here, never copied: thesis-code compliant V* = 1.92 m/s in 19
iterations, rigid 1.65 m/s in 25, warm start 17; zoh compliant 1.78 m/s.
"""
import pathlib

import numpy as np
import pytest

from specc.planners import sea
from specc.planners.sea import (InfeasibleError, ModelError, Task, draco_leg, plan,
                                shrinking_trust_region, taurus_arm)
from specc.planners.sea import lp as lpmod
from specc.planners.sea import slp as slpmod

from corpora import SEA

CORPUS = SEA


def _csv(name):
    return np.loadtxt(CORPUS / name, delimiter=",", comments="#")


@pytest.fixture(scope="module")
def draco():
    return draco_leg()


@pytest.fixture(scope="module")
def compliant(draco):
    return plan(draco, discretization="thesis-code")


@pytest.fixture(scope="module")
def rigid(draco):
    return plan(draco, rigid=True, discretization="thesis-code")


# -- thesis-code: the published numbers ------------------------------------------

def test_compliant_thesis_code(compliant):
    assert compliant.converged
    assert compliant.v_star == pytest.approx(1.92, rel=5e-3)
    assert abs(compliant.iterations - 19) <= 2
    assert compliant.errors[-1] < 1e-3 <= compliant.errors[-2]


def test_rigid_thesis_code(rigid, compliant):
    assert rigid.converged
    assert rigid.v_star == pytest.approx(1.65, rel=5e-3)
    assert abs(rigid.iterations - 25) <= 3
    assert compliant.v_star / rigid.v_star == pytest.approx(1.16, abs=0.01)


def test_matches_the_stored_trajectories(compliant, rigid):
    X = _csv("draco_compliant_X_stored.csv")[:, 1:]
    Z = _csv("draco_rigid_Z_stored.csv")[:, 1:]
    assert np.abs(compliant.x - X).max() < 1e-3
    assert np.abs(rigid.x - Z).max() < 1e-3
    # the stored COM velocity at lift-off is the same V*
    vy = _csv("draco_com_vy_stored.csv")
    assert compliant.v_star == pytest.approx(vy[-1, 1], abs=1e-4)
    assert rigid.v_star == pytest.approx(vy[-1, 2], abs=1e-4)


def test_contact_wrenches_match_the_stored_ones(draco, compliant):
    # Phi is not unique (toe/heel trade-off): compare the wrench basis^T Phi
    basis = draco.contact.basis
    stored = _csv("draco_compliant_Phi_stored.csv")[:, 1:]
    diff = compliant.phi @ basis - stored @ basis
    assert np.abs(diff[:, :2]).max() < 1.0                # N
    assert np.all(compliant.phi >= -1e-9)
    assert np.abs(compliant.phi[-1]).max() == 0.0


def test_constraints_hold_at_the_optimum(draco, compliant):
    task, act = compliant.task, compliant.model.actuator
    x, u = compliant.x, compliant.u
    tol = 1e-7
    assert np.abs(x @ act.S_delta.T).max() <= task.delta_max + tol
    assert np.abs(x @ act.S_motor_velocity.T).max() <= task.motor_velocity_max + tol
    assert np.abs(u).max() <= task.current_max + tol
    z = compliant.z
    assert np.all(z >= task.z_min - tol) and np.all(z <= task.z_max + tol)
    np.testing.assert_allclose(x[0], compliant.x_init, atol=1e-9)
    np.testing.assert_allclose(z[-1], task.z_final, atol=1e-9)
    assert abs(task.final_velocity_equalities @ compliant.zdot[-1]).max() < 1e-8
    # the dynamics (2.20) at the linearisation the last LP was built on
    lin = compliant.linearization
    pred = np.einsum("nij,nj->ni", lin.A_lin[:-1], x[:-1]) + np.einsum(
        "nij,nj->ni", lin.B_lin[:-1], u) + lin.bias[:-1]
    assert np.abs(pred - x[1:]).max() < 1e-6          # HiGHS primal feasibility tolerance
    # the deflection and ball-screw limits are active in the compliant optimum (sea-slp.md 2.7)
    assert np.abs(x @ act.S_delta.T).max() == pytest.approx(task.delta_max, abs=1e-7)
    assert np.abs(x @ act.S_motor_velocity.T).max() == pytest.approx(0.3, abs=1e-7)


def test_result_arrays(compliant):
    N = compliant.task.N
    assert compliant.x.shape == (N, 8) and compliant.u.shape == (N - 1, 2)
    assert compliant.phi.shape == (N, 4)
    assert compliant.z_iterates.shape == (compliant.iterations, N, 2)
    assert compliant.linearization.A_lin.shape == (N, 8, 8)
    assert len(compliant.log) == compliant.iterations
    assert set(compliant.phase_times()) == {"linearize", "update", "solve"}
    assert compliant.time_total > 0


def test_rigid_warm_start_is_faster(draco, compliant, rigid):
    warm = plan(draco, discretization="thesis-code", warm_start=rigid)
    assert warm.converged
    assert warm.iterations < compliant.iterations          # thesis 2.5: 17 against 19
    assert warm.v_star == pytest.approx(compliant.v_star, rel=0.01)
    np.testing.assert_allclose(warm.x[0], sea.rigid_to_compliant(rigid.x, 2)[0])


# -- zoh ------------------------------------------------------------------------------

def test_zoh_compliant(draco):
    res = plan(draco, discretization="zoh")
    assert res.converged
    assert res.v_star == pytest.approx(1.78, rel=5e-3)
    # the thesis-code input matrix is what carries the published 1.92 m/s
    assert res.v_star < 1.80


def test_zoh_rigid_cycles_and_a_shrinking_trust_region_settles_it(draco):
    plain = plan(draco, rigid=True, discretization="zoh")
    assert not plain.converged and plain.iterations == 40
    v = np.array([r.v_star for r in plain.log])
    # a two-cycle of the SLP map: alternate iterates at two different V*
    assert np.ptp(v[-10::2]) < 1e-3 and np.ptp(v[-9::2]) < 1e-3
    assert abs(v[-1] - v[-2]) > 0.03
    shrunk = plan(draco, rigid=True, discretization="zoh",
                  trust_region=shrinking_trust_region(0.1, factor=0.5))
    assert shrunk.converged and shrunk.iterations <= 40
    assert min(v[-2:]) < shrunk.v_star < max(v[-2:])
    # at the end the trust region does not bind, so the answer is a fixed point of the plain LP
    last_step = np.abs(shrunk.z_iterates[-1] - shrunk.z_iterates[-2]).max()
    assert last_step < 0.1 * shrunk.log[-1].trust_region


# -- Algorithm 1 and errors ---------------------------------------------------------

class _FailsOnce:
    """An LP backend whose second solve fails, to exercise the fallback."""

    def __init__(self, inner):
        self.inner, self.solves = inner, 0

    def update(self, lin, z_base, trust_region):
        self.inner.update(lin, z_base, trust_region)

    def solve(self):
        self.solves += 1
        if self.solves == 2:
            return lpmod.LPSolution(ok=False, status="Infeasible")
        return self.inner.solve()


def test_fallback_halves_the_step(draco, monkeypatch):
    real = slpmod.make_lp
    monkeypatch.setattr(slpmod, "make_lp", lambda *a: _FailsOnce(real(*a)))
    seen = []
    res = plan(draco, discretization="thesis-code", callback=seen.append)
    assert [r.accepted for r in res.log[:3]] == [True, False, True]
    assert len(seen) == res.iterations
    # after the failure the linearisation point is (X_in + X-hat)/2, X_in the equilibrium
    z_eq = res.x_init @ res.model.actuator.Sz.T
    np.testing.assert_allclose(res.log[1].z, 0.5 * (z_eq + res.log[0].z), atol=1e-12)
    assert res.converged and res.v_star == pytest.approx(1.92, rel=5e-3)


def test_first_lp_infeasible(draco):
    t = draco.default_task()
    weak = Task(**{**t.__dict__, "current_max": 1.0})      # cannot even hold the leg up
    with pytest.raises(InfeasibleError, match="first LP"):
        plan(draco, task=weak, discretization="thesis-code")


def test_bad_inputs(draco):
    with pytest.raises(ModelError, match="warm start"):
        plan(draco, warm_start=np.zeros((3, 8)))
    with pytest.raises(ModelError, match="actuators"):
        plan(draco, task=taurus_arm().default_task())
    with pytest.raises(ModelError, match="backend"):
        plan(draco, backend="gurobi")
    with pytest.raises(ModelError, match="known: zoh"):
        plan(draco, discretization="euler")


# -- backends -------------------------------------------------------------------------

def _first_lp(draco, backend):
    task = draco.default_task()
    model = sea.build_model(draco, discretization="thesis-code", dt=task.dt)
    x0, u0 = sea.initial_state(draco, task, rigid=False, discretization="thesis-code")
    X = np.tile(x0, (task.N, 1))
    lp = sea.make_lp(backend, model, task, x0, u0)
    lp.update(sea.linearize(model, X), X @ model.actuator.Sz.T, task.trust_region)
    return lp, lp.solve()


def test_cvxpy_problem_is_dpp_and_agrees(draco):
    lp, sol = _first_lp(draco, "cvxpy")
    assert lp.problem.is_dpp()
    _, ref = _first_lp(draco, "highs")
    assert sol.ok and ref.ok
    assert sol.objective == pytest.approx(ref.objective, abs=1e-6)


def test_highs_coeff_mode_same_path(draco, compliant):
    res = plan(draco, discretization="thesis-code", backend="highs-coeff")
    assert res.iterations == compliant.iterations
    assert res.v_star == pytest.approx(compliant.v_star, abs=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["cvxpy", "cvxpy-rebuild"])
def test_cvxpy_backends_reach_the_same_optimum(draco, compliant, backend):
    res = plan(draco, discretization="thesis-code", backend=backend)
    assert res.converged
    # the LP has degenerate optimal faces: another vertex can change the path a little
    assert res.v_star == pytest.approx(compliant.v_star, rel=1e-4)
    assert abs(res.iterations - 19) <= 4


# -- P170 (assumed model) -----------------------------------------------------------------

def test_p170(draco):
    arm = taurus_arm()
    assert isinstance(arm, sea.Robot)
    comp = plan(arm)
    rig = plan(arm, rigid=True)
    assert comp.converged and rig.converged
    # thesis Table 2.7: 0.07671 and 0.05094 m/s (ratio 1.506); the model is calibrated
    # on the compliant value only (k_m), the rigid one is a prediction
    assert comp.v_star == pytest.approx(0.07671, rel=0.01)
    assert rig.v_star == pytest.approx(0.05094, rel=0.02)
    assert comp.iterations <= 6 and rig.iterations <= 6
    assert np.abs(comp.u).max() <= 3.0 + 1e-9
