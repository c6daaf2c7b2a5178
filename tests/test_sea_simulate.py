"""The continuous SEA + leg model of `specc.planners.sea.simulate` and the
dynamic-consistency report (thesis 2.4.3, 2.6; sea-slp.md 1.4, 2.6)."""
import dataclasses

import numpy as np
import pytest

from specc.planners.sea import ModelError, build_model, draco_leg, equilibrium, linearize
from specc.planners.sea.simulate import (_accelerations, actuator_energy, consistency,
                                         consistency_reports, simulate)


@pytest.fixture(scope="module")
def leg():
    return draco_leg()


def _state(leg, x):
    """The simulator's state (actuator states, q, q') for a planner-layout x."""
    z, zd = x[0::4] + x[2::4], x[1::4] + x[3::4]
    q = leg.actuator_to_joint(z)
    return np.concatenate([x, q, zd / leg.moment_arm(q)])


def test_derivative_matches_the_planners_F_prime_elimination(leg):
    # independent derivation (5p x 5p system, no pseudo-mass) against thesis (2.17):
    # x' = A1 x + B1u u + B1F (F_x x + F_u u + F_b) at the same state
    model = build_model(leg, discretization="zoh", dt=0.0095)
    act = model.actuator
    x = np.array([3e-4, -0.2, 0.2106, 0.05, 4e-3, 0.3, 0.164, -0.1])
    u = np.array([2.0, -7.5])
    lin = linearize(model, np.tile(x, (2, 1)))
    Fp = lin.F_x[0] @ x + lin.F_u[0] @ u + lin.F_b[0]
    expected = act.A1 @ x + act.B1u @ u + act.B1F @ Fp
    got, power = _accelerations(leg, False, _state(leg, x), u)
    assert np.allclose(got[:8], expected, rtol=1e-9, atol=1e-9)
    assert power == pytest.approx(leg.actuator.motor_damping * (0.05 ** 2 + 0.1 ** 2))


def test_zoh_equilibrium_is_static(leg):
    # with exact ZOH Appendix A's fixed point is a true equilibrium (sea-slp.md 2.6)
    task = leg.default_task()
    x_eq, u_eq = equilibrium(build_model(leg, discretization="zoh", dt=task.dt), task.z_init)
    sim = simulate(leg, np.tile(u_eq, (20, 1)), x_eq, task.dt)
    assert np.max(np.abs(sim.x - x_eq)) < 1e-8
    assert np.max(np.abs(sim.qd)) < 1e-7


def test_energy_is_conserved_without_input(leg):
    # released from rest with the motors off: kinetic + spring + gravity + dissipated
    # stays constant (a sign error in any coupling would break this)
    q0 = np.array([np.pi / 2, np.pi - 0.1])
    z0 = leg.joint_to_actuator(q0)
    x0 = np.zeros(8)
    x0[2::4] = z0
    sim = simulate(leg, np.zeros((30, 2)), x0, 0.01)
    E = actuator_energy(sim)
    assert sim.dissipated[-1] > 1.0                 # the motion is real: the dampers took > 1 J
    assert np.ptp(E) < 1e-6 * np.max(np.abs(sim.dissipated))
    assert sim.closure_drift < 1e-9


def test_pseudo_mass_is_fictitious(leg):
    # the continuous model is the physics: M_p must not change it
    other = dataclasses.replace(leg, actuator=dataclasses.replace(leg.actuator, pseudo_mass=20.0))
    x0 = np.array([3e-4, 0, 0.2106, 0, 4e-3, 0, 0.164, 0])
    u = np.tile([1.0, -9.0], (10, 1))
    a, b = simulate(leg, u, x0, 0.0095), simulate(other, u, x0, 0.0095)
    assert np.allclose(a.x, b.x, atol=1e-10)


def test_bad_initial_state(leg):
    with pytest.raises(ModelError, match="8 entries"):
        simulate(leg, np.zeros((3, 2)), np.zeros(4), 0.01)


@pytest.fixture(scope="module")
def plans(leg):
    from specc.planners.sea.slp import plan
    return {rigid: plan(leg, rigid=rigid, discretization="thesis-code") for rigid in (False, True)}


def test_compliant_plan_is_more_consistent_than_rigid_on_a_compliant_robot(plans):
    c = consistency(plans[False])
    assert (c.plan, c.model) == ("compliant", "compliant")
    assert c.v_planned == pytest.approx(1.92174, abs=1e-4)
    rig_on_rig, rig_on_comp = consistency_reports(plans[True])
    assert (rig_on_comp.plan, rig_on_comp.model) == ("rigid", "compliant")
    assert rig_on_rig.v_planned == pytest.approx(1.65364, abs=1e-4)
    # the thesis's point (2.6, Table 2.7): the rigid plan loses much more of its
    # velocity on the compliant actuator than the compliant plan does
    assert c.velocity_error < 0.1
    assert rig_on_comp.velocity_error > 2 * c.velocity_error
    assert rig_on_comp.z_error_max > c.z_error_max
    # and the compliant robot under the compliant plan still jumps faster than planned rigid
    assert c.v_com_achieved > rig_on_comp.v_com_achieved
    for r in (c, rig_on_rig, rig_on_comp):
        assert r.closure_drift < 1e-8
        assert set(r.as_dict()) >= {"v_planned", "v_achieved", "z_error_max", "velocity_error"}
