"""The SEA planner's model pieces (specc.planners.sea): actuator, Kronecker form,
discretisation, transmissions, rigid-body terms, impedance and equilibrium.

Reference values are sea-slp.md's (sections 1.2, 1.5, 2.3-2.6, 2.9), which were
checked there against the author's Matlab closed forms.
"""
import pathlib

import numpy as np
import pytest
from scipy.integrate import quad_vec
from scipy.linalg import expm

from specc import SpeccError
from specc.planners import sea
from specc.planners.sea import (ModelError, PlannerError, build_model, continuous_model,
                                descriptor, discretize, draco_leg, equilibrium, impedance,
                                linearize)
from specc.planners.sea.draco import DRACO_ACTUATOR

from corpora import SEA

CORPUS = SEA


@pytest.fixture(scope="module")
def draco():
    return draco_leg()


@pytest.fixture(scope="module")
def task(draco):
    return draco.default_task()


# -- actuator ---------------------------------------------------------------------

def test_descriptor_matches_closed_form_acceleration():
    # beta_s = beta_L = 0: z'' = [-M_m k delta - M_s beta_m y' + M_s k_m u - (M_m + M_s) F'] / D
    P = DRACO_ACTUATOR
    E0, A0, B0u, B0F = descriptor(P)
    ms = P.load_total
    D = P.spring_mass * P.motor_mass + ms * (P.spring_mass + P.motor_mass)
    assert D == pytest.approx(171424.1)
    S = np.array([0, 1, 0, 1.0])
    sel = S @ np.linalg.inv(E0)
    np.testing.assert_allclose(sel @ A0, np.array([-P.motor_mass * P.spring_stiffness, 0, 0,
                                                   -P.spring_mass * P.motor_damping]) / D)
    assert (sel @ B0u)[0] == pytest.approx(P.spring_mass * P.motor_constant / D)
    assert (sel @ B0F)[0] == pytest.approx(-(P.motor_mass + P.spring_mass) / D)
    assert (sel @ A0)[0] == pytest.approx(-427.3028, rel=1e-6)


def test_spring_mode_with_the_pseudo_mass():
    A1 = continuous_model(DRACO_ACTUATOR, 1).A1
    assert max(abs(np.linalg.eigvals(A1))) == pytest.approx(35.58, abs=0.01)
    assert min(abs(np.linalg.eigvals(A1))) == pytest.approx(0.0, abs=1e-12)   # free z
    # without the pseudo mass the spring mode is an order of magnitude faster (thesis 2.4.5)
    light = sea.SEAParams(**{**DRACO_ACTUATOR.__dict__, "pseudo_mass": 0.0})
    assert max(abs(np.linalg.eigvals(continuous_model(light, 1).A1))) > 300


@pytest.mark.parametrize("p", [1, 2, 3])
def test_kronecker_form_is_block_diagonal(p):
    m = continuous_model(DRACO_ACTUATOR, p)
    one = continuous_model(DRACO_ACTUATOR, 1)
    assert m.A1.shape == (4 * p, 4 * p) and m.B1u.shape == (4 * p, p) and m.B1F.shape == (4 * p, p)
    assert m.S.shape == m.Sz.shape == m.S_delta.shape == m.S_motor_velocity.shape == (p, 4 * p)
    for i in range(p):
        blk = slice(4 * i, 4 * i + 4)
        np.testing.assert_allclose(m.A1[blk, blk], one.A1)
        np.testing.assert_allclose(m.B1u[blk, i], one.B1u[:, 0])
        off = np.delete(m.A1[blk], np.arange(4 * i, 4 * i + 4), axis=1)
        assert not off.any()
    x = np.arange(4 * p, dtype=float)
    np.testing.assert_array_equal(m.S @ x, x[1::4] + x[3::4])       # z' = delta' + y'
    np.testing.assert_array_equal(m.Sz @ x, x[0::4] + x[2::4])      # z = delta + y
    assert m.state_names[:4] == ("delta1", "deltadot1", "y1", "ydot1")


def test_rigid_variant():
    m = continuous_model(DRACO_ACTUATOR, 2, rigid=True)
    tot = 293.0 + 580.0
    np.testing.assert_allclose(m.A1[:2, :2], [[0, 1], [0, -1680 / tot]])
    np.testing.assert_allclose(m.B1u[:2, 0], [0, 157 / tot])
    np.testing.assert_allclose(m.B1F[:2, 0], [0, -1 / tot])
    assert m.S_delta.shape == (0, 4)
    np.testing.assert_array_equal(m.S_motor_velocity, m.S)         # ball-screw limit on z'


def test_bad_actuator_count():
    with pytest.raises(ModelError):
        continuous_model(DRACO_ACTUATOR, 0)


# -- discretisation ---------------------------------------------------------------

def test_zoh_is_the_integral():
    m = continuous_model(DRACO_ACTUATOR, 1)
    B1 = np.hstack([m.B1u, m.B1F])
    dt = 0.0095
    A, B = discretize(m.A1, B1, dt, "zoh")
    np.testing.assert_allclose(A, expm(m.A1 * dt), rtol=1e-12, atol=1e-14)
    integral, _ = quad_vec(lambda s: expm(m.A1 * (dt - s)) @ B1, 0, dt, epsabs=1e-16, epsrel=1e-12)
    np.testing.assert_allclose(B, integral, rtol=1e-8, atol=1e-18)


def test_scalar_discretizations():
    a, b, dt = -3.0, 2.0, 0.1
    A, B = discretize(np.array([[a]]), np.array([[b]]), dt, "zoh")
    assert A[0, 0] == pytest.approx(np.exp(a * dt))
    assert B[0, 0] == pytest.approx((np.exp(a * dt) - 1) / a * b)
    _, Bc = discretize(np.array([[a]]), np.array([[b]]), dt, "thesis-code")
    assert Bc[0, 0] == pytest.approx(dt * np.exp(0.99 * a * dt) * b)


def test_thesis_code_doubles_the_position_gain(draco, task):
    # sea-slp.md 1.5: z-row F' gain -1.526e-7 (code) against -7.733e-8 (ZOH),
    # u gain on z' 1.068e-4 against 4.622e-5
    got = {}
    for d in sea.DISCRETIZATIONS:
        m = build_model(draco, discretization=d, dt=task.dt)
        got[d] = ((m.actuator.Sz @ m.B_F)[0, 0], (m.actuator.S @ m.B_u)[0, 0])
    assert got["thesis-code"][0] == pytest.approx(-1.526e-7, rel=1e-3)
    assert got["zoh"][0] == pytest.approx(-7.733e-8, rel=1e-3)
    assert got["thesis-code"][1] == pytest.approx(1.068e-4, rel=1e-3)
    assert got["zoh"][1] == pytest.approx(4.622e-5, rel=1e-3)


def test_unknown_discretization():
    with pytest.raises(ModelError, match="known: zoh, thesis-code"):
        discretize(np.eye(1), np.eye(1), 0.1, "euler")
    assert issubclass(ModelError, PlannerError) and issubclass(PlannerError, SpeccError)
    assert issubclass(ModelError, ValueError)


# -- Draco transmissions and dynamics ---------------------------------------------

@pytest.mark.parametrize("theta,z,L,dL", [
    (1.0, 0.17680239, 0.02427814, 0.03750532),
    (1.5, 0.19272444, 0.03750763, 0.01490119),
    (2.5, 0.23074196, 0.03252987, -0.02092865)])
def test_ankle_table(draco, theta, z, L, dL):
    a = draco.ankle
    assert a.z(theta) == pytest.approx(z, abs=1e-8)
    assert a.L(theta) == pytest.approx(L, abs=1e-8)
    assert a.dL(theta) == pytest.approx(dL, abs=1e-8)


@pytest.mark.parametrize("theta,z,L,dL", [
    (0.51, 0.23043298, -0.03217277, -0.0209089),
    (1.0, 0.21256684, -0.03982771, -0.0096217),
    (2.1539189, 0.16798866, -0.03055878, 0.0247463)])
def test_knee_table(draco, theta, z, L, dL):
    k = draco.knee
    assert k.z(theta) == pytest.approx(z, abs=1e-8)
    assert k.L(theta) == pytest.approx(L, abs=1e-7)
    assert k.dL(theta) == pytest.approx(dL, abs=1e-6)


def test_transmission_jacobians_by_finite_differences(draco):
    q = np.stack(np.meshgrid(np.linspace(0.8, 2.6, 7), np.linspace(0.6, 2.6, 7)), -1).reshape(-1, 2)
    h = 1e-6
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        dz = (draco.joint_to_actuator(q + e) - draco.joint_to_actuator(q - e)) / (2 * h)
        np.testing.assert_allclose(dz[:, j], draco.moment_arm(q)[:, j], rtol=1e-7)
        dL = (draco.moment_arm(q + e) - draco.moment_arm(q - e)) / (2 * h)
        np.testing.assert_allclose(dL[:, j], draco.moment_arm_slope(q)[:, j], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(draco.actuator_to_joint(draco.joint_to_actuator(q)), q, atol=1e-10)
    assert np.all(draco.moment_arm(q)[:, 0] > 0) and np.all(draco.moment_arm(q)[:, 1] < 0)


def test_inverse_transmission_out_of_range(draco):
    with pytest.raises(ModelError, match="ankle"):
        draco.actuator_to_joint(np.array([0.30, 0.2]))


def test_start_configuration(draco, task):
    q0 = draco.start_configuration()
    np.testing.assert_allclose(q0, [1.9617744630, 5.2955115810 - np.pi], atol=1e-9)
    np.testing.assert_allclose(task.z_init, [0.2109033596, 0.1679886589], atol=1e-10)
    np.testing.assert_allclose(draco.com_position(q0), [-0.008, 0.67], atol=1e-12)
    np.testing.assert_allclose(task.velocity_gain, [-0.201392, -5.461558], atol=1e-6)
    np.testing.assert_allclose(task.final_velocity_equalities[0], [-16.866569, 8.040018], atol=1e-6)
    np.testing.assert_allclose(task.z_min, [0.171045, 0.156299], atol=1e-6)
    np.testing.assert_allclose(task.z_max, [0.235127, 0.230433], atol=1e-6)
    assert task.delta_max == pytest.approx(0.012)


def test_rigid_body_terms(draco):
    q0 = draco.start_configuration()
    np.testing.assert_allclose(draco.mass_matrix(q0), [[9.348440, 3.657183], [3.657183, 2.122279]],
                               atol=1e-6)
    np.testing.assert_allclose(draco.gravity(q0), [-1.473070, 30.731672], atol=1e-6)
    F = draco.gravity(q0) / draco.moment_arm(q0)          # L^-T G, the static actuator forces
    np.testing.assert_allclose(F, [-37.0830, -1005.6568], atol=1e-4)


def test_coriolis_and_gravity_from_the_lagrangian(draco):
    # C_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) q'_j q'_k; G = dV/dq with V = m g y_com
    rng = np.random.default_rng(1)
    q, qd = rng.uniform([1.2, 0.8], [2.4, 2.4]), rng.normal(size=2)
    h = 1e-6
    dM = np.stack([(draco.mass_matrix(q + h * e) - draco.mass_matrix(q - h * e)) / (2 * h)
                   for e in np.eye(2)], -1)                 # dM[i, j, k] = dM_ij/dq_k
    C = np.einsum("ijk,j,k->i", dM, qd, qd) - 0.5 * np.einsum("jki,j,k->i", dM, qd, qd)
    np.testing.assert_allclose(draco.coriolis(q, qd), C, rtol=1e-6, atol=1e-9)
    m = draco.links.m1 + draco.links.m2
    V = lambda q: m * draco.links.g * draco.com_position(q)[1]
    G = [(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(2)]
    np.testing.assert_allclose(draco.gravity(q), G, rtol=1e-7)


def test_com_velocity_jacobian(draco):
    q = draco.start_configuration() + [0.1, -0.2]
    z = draco.joint_to_actuator(q)
    h = 1e-7
    J = np.stack([(draco.com_position(draco.actuator_to_joint(z + h * e))
                   - draco.com_position(draco.actuator_to_joint(z - h * e))) / (2 * h)
                  for e in np.eye(2)], -1)
    np.testing.assert_allclose(draco.com_velocity_jacobian(q), J, rtol=1e-6)


def test_wrench_terms(draco):
    c = draco.contact
    q = draco.start_configuration()
    W = c.required_wrench(q, np.zeros(2), np.zeros(2))
    k = draco.links
    np.testing.assert_allclose(W, [0.0, (k.m1 + k.m2) * k.g, draco.gravity(q)[0]])
    rng = np.random.default_rng(2)
    qd, qdd = rng.normal(size=2), rng.normal(size=2)
    h = 1e-6
    J = np.stack([(c.required_wrench(q, qd, qdd + h * e) - c.required_wrench(q, qd, qdd - h * e))
                  / (2 * h) for e in np.eye(2)], -1)
    np.testing.assert_allclose(c.wrench_jacobian(q), J, rtol=1e-7, atol=1e-9)
    # four unit intensities: the cone edges and their moments about the ankle
    np.testing.assert_allclose(c.basis[:, 1], 1.0)
    np.testing.assert_allclose(c.basis.T @ [1, -1, -1, 1], 0.0, atol=1e-15)   # the toe/heel null vector


def test_draco_is_a_robot(draco):
    assert isinstance(draco, sea.Robot)
    assert isinstance(draco.contact, sea.ContactModel)


# -- impedance, elimination, equilibrium -------------------------------------------

def test_f_prime_elimination_is_consistent(draco, task):
    m = build_model(draco, discretization="zoh", dt=task.dt)
    act = m.actuator
    rng = np.random.default_rng(3)
    x = np.zeros((3, 8))
    x[:, 2::4] = task.z_init + rng.uniform(-0.01, 0.01, (3, 2))
    x[:, 0::4] = rng.uniform(-0.005, 0.005, (3, 2))
    x[:, 1::2] = rng.normal(scale=0.1, size=(3, 4))
    u = rng.normal(size=(3, 2))
    lin = linearize(m, x)
    Fp = np.einsum("nij,nj->ni", lin.F_x, x) + np.einsum("nij,nj->ni", lin.F_u, u) + lin.F_b
    zdd = (x @ act.A1.T + u @ act.B1u.T + Fp @ act.B1F.T) @ act.S.T
    Mt, b = impedance(draco, lin.q, lin.qd, draco.actuator.pseudo_mass)
    np.testing.assert_allclose(Fp, np.einsum("nij,nj->ni", Mt, zdd) + b, rtol=1e-10, atol=1e-8)
    # (2.20): A_lin x + B_lin u + bias is A x + B_u u + B_F F'
    nxt = np.einsum("nij,nj->ni", lin.A_lin, x) + np.einsum("nij,nj->ni", lin.B_lin, u) + lin.bias
    np.testing.assert_allclose(nxt, x @ m.A.T + u @ m.B_u.T + Fp @ m.B_F.T, rtol=1e-12, atol=1e-12)


def test_equilibrium_thesis_code_matches_the_stored_baseline(draco, task):
    m = build_model(draco, discretization="thesis-code", dt=task.dt)
    x, u = equilibrium(m, task.z_init)
    stored = np.loadtxt(CORPUS / "draco_u_baseline_stored.csv", delimiter=",", comments="#")
    np.testing.assert_allclose(u, stored[0], atol=1e-9)
    first = np.loadtxt(CORPUS / "draco_compliant_X_stored.csv", delimiter=",", comments="#")[0, 1:]
    np.testing.assert_allclose(x, first, atol=1e-9)
    assert abs(m.actuator.S @ x).max() > 1e-4        # not static (sea-slp.md 2.6)


def test_equilibrium_zoh_is_static(draco, task):
    m = build_model(draco, discretization="zoh", dt=task.dt)
    x, u = equilibrium(m, task.z_init)
    np.testing.assert_allclose(m.actuator.Sz @ x, task.z_init, atol=1e-12)
    np.testing.assert_allclose(x[1::2], 0.0, atol=1e-12)          # every velocity is zero
    q0 = draco.start_configuration()
    F = draco.gravity(q0) / draco.moment_arm(q0)
    P = draco.actuator
    np.testing.assert_allclose(P.motor_constant * u, F, rtol=1e-9)        # motor holds F
    np.testing.assert_allclose(P.spring_stiffness * x[0::4], -F, rtol=1e-9)  # k delta = -F
