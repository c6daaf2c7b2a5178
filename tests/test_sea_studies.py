"""Zero-input energy test (thesis 2.4.4) and pseudo-mass sweep (2.4.5, Fig. 2.9)."""
import numpy as np
import pytest

from specc.planners.sea import ModelError, draco_leg
from specc.planners.sea.studies import (DRACO_RELEASE, pseudo_mass_sweep, trajectory_energy,
                                        with_pseudo_mass, zero_input_test)


@pytest.fixture(scope="module")
def leg():
    return draco_leg()


def test_sweep_finds_the_thesis_pseudo_mass(leg):
    from specc.planners.sea.slp import plan
    res = plan(leg, discretization="thesis-code")
    sw = pseudo_mass_sweep(leg, res.x, masses=[0, 20, 100, 300, 580, 1000, 1500], dt=0.0095)
    # the coupled continuous system does not depend on the fictitious mass
    assert np.ptp(sw.continuous) < 1e-6 * sw.continuous_frequency
    assert sw.continuous_frequency == pytest.approx(35.62, abs=0.01)
    assert np.all(np.diff(sw.a1) < 0)                   # more pseudo-mass, slower spring mode
    assert sw.a1[4] == pytest.approx(35.58, abs=0.01)   # 580 kg (sea-slp.md 2.12)
    assert sw.a1[0] == pytest.approx(383.5, abs=0.1)    # M_p = 0: the bare spring mass
    assert 550 < sw.crossing < 600                      # the thesis picked 580 kg
    # far from the crossing the discrete model aliases (Mp = 0) or drifts less
    assert abs(sw.a_lin[0] - sw.continuous_frequency) > 100 > abs(sw.a_lin[4] - sw.continuous_frequency)


def test_zero_input_large_step(leg):
    good = zero_input_test(leg, DRACO_RELEASE, dt=0.0095, pseudo_mass=580)
    small = zero_input_test(leg, DRACO_RELEASE, dt=0.0095, pseudo_mass=20)
    assert good.converged and good.iterations <= 15          # thesis: 12 (Fig. 2.8: 15)
    assert good.z_iterates.shape == (good.iterations, good.N, 2)
    assert good.q_final[0] > DRACO_RELEASE[0] + 0.2          # the leg falls
    assert good.fluctuation < 0.03                           # thesis 1.79 %
    assert small.fluctuation > 5 * good.fluctuation          # thesis 46 % at 20 kg
    # the continuous reference conserves energy to integrator accuracy
    assert good.continuous_fluctuation < 1e-6
    assert set(good.as_dict()) >= {"energy_fluctuation", "iterations", "converged"}


def test_energy_counts_every_spring(leg):
    # a still, deflected knee spring: 1/2 k delta^2 must appear in E (checks.m omits it)
    x = np.zeros((3, 8))
    x[:, 2], x[:, 6] = 0.21, 0.17
    x[:, 4] = 0.01
    x[:, 6] -= 0.01
    k = leg.actuator.spring_stiffness
    E = trajectory_energy(leg, x, 0.01)
    x0 = x.copy()
    x0[:, 4], x0[:, 6] = 0.0, 0.17
    assert E[0] - trajectory_energy(leg, x0, 0.01)[0] == pytest.approx(0.5 * k * 0.01 ** 2)


def test_bad_options(leg):
    with pytest.raises(ModelError, match="pseudo-mass"):
        with_pseudo_mass(leg, -1.0)
    with pytest.raises(ModelError, match="N >= 2"):
        zero_input_test(leg, DRACO_RELEASE, dt=0.01, N=1)


@pytest.mark.slow
def test_zero_input_small_step(leg):
    good = zero_input_test(leg, DRACO_RELEASE, dt=1e-4, pseudo_mass=580)
    none = zero_input_test(leg, DRACO_RELEASE, dt=1e-4, pseudo_mass=0)
    assert good.converged and none.converged
    assert good.fluctuation < 0.002                          # thesis 0.55 %
    assert none.fluctuation > 10 * good.fluctuation          # thesis 2.73 %
    # at a small step the discrete fall ends where the continuous one does
    assert np.max(np.abs(good.q_final - good.continuous_q_final)) < 0.02
