"""The Draco two-link leg (thesis 2.4; sea-slp.md section 2).

A shank (link 1, absolute angle theta1 from +x) and an upper leg with the load
(link 2) on a foot fixed to the ground, driven by an ankle SEA through a
slider-crank and a knee SEA through a four-bar plus bell-crank (Fig. 2.2b,
Table 2.2).  Every number is the author's code's (`get_parameters.m`, main file
`main_file_Draco_20_lb_load.m`), recovered in sea-slp.md 2.1, because the
thesis' Table 2.1 is garbled.

Joint coordinates are q = (theta1, theta2u): theta2u is the knee angle the knee
transmission uses; the Lagrangian relative angle is theta2s = theta2u + pi
(sea-slp.md 2.2), so cos theta2s = -cos theta2u, and d theta2s = d theta2u.
L1 > 0 and L2 < 0 over the working range.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import fsolve

from .actuator import SEAParams
from .errors import ModelError
from .task import Task

__all__ = ["DRACO_ACTUATOR", "DracoLinks", "AnkleLinkage", "KneeLinkage", "TwoPointFoot",
           "DracoLeg", "draco_leg"]

# spring_scale = 2.5/3 in the main file: k = 300000 * 2.5/3, delta_max = 0.01/scale
_SPRING_SCALE = 2.5 / 3

DRACO_ACTUATOR = SEAParams(
    spring_mass=1.7, spring_damping=0.0, spring_stiffness=300_000 * _SPRING_SCALE,
    motor_mass=293.0, motor_damping=1680.0,
    motor_constant=157.0,    # stored as Km_M = -157 and used negated (sea-slp.md 1.2)
    # the code lumps M_L + M_p into one 580 kg "mass" and subtracts all of it in the
    # impedance: M_L = 0 and M_p = 580 reproduces both uses (sea-slp.md 1.2)
    load_mass=0.0, pseudo_mass=580.0, load_damping=0.0)


@dataclass(frozen=True)
class DracoLinks:
    """Link masses (kg), lengths and COM offsets (m), inertias about the COMs (kg m^2)."""

    m1: float = 3.77
    m2: float = 15.0
    l1: float = 0.5
    l2: float = 0.5          # used only for drawing
    lc1: float = 0.29557
    lc2: float = 0.37167
    I1: float = 0.077
    I2: float = 0.0502
    g: float = 9.81


def _sqrt(x):
    return np.sqrt(x)


@dataclass(frozen=True)
class AnkleLinkage:
    """Ankle slider-crank: z1 = sqrt(a^2 + b^2 - 2ab cos(theta1 - zeta)), zeta = atan(c/b)."""

    a: float = 0.21
    b: float = 0.04
    c: float = 0.02

    @property
    def zeta(self) -> float:
        return float(np.arctan(self.c / self.b))

    def z(self, th):
        return _sqrt(self.a ** 2 + self.b ** 2 - 2 * self.a * self.b * np.cos(th - self.zeta))

    def theta(self, z):
        c = (self.a ** 2 + self.b ** 2 - z ** 2) / (2 * self.a * self.b)
        _check_range(c, "ankle", z)
        return self.zeta + np.arccos(c)

    def L(self, th):
        return self.a * self.b * np.sin(th - self.zeta) / self.z(th)

    def dL(self, th):
        ab, z = self.a * self.b, self.z(th)
        return ab * np.cos(th - self.zeta) / z - (ab * np.sin(th - self.zeta)) ** 2 / z ** 3


@dataclass(frozen=True)
class KneeLinkage:
    """Knee four-bar O-A-B-C plus bell-crank (sea-slp.md 2.3, the code's seven lengths).

    O is the knee, A the bell-crank pivot (|OA| = f), C the coupler pin on the
    shank side (|OC| = e), |AB| = c, |BC| = d, the bell-crank's second arm b
    drives the rod; the actuator base sits at (a, q) from A; phi is the fixed
    angle between the bell-crank arms.
    """

    a: float = 0.20
    q: float = 0.01
    b: float = 0.05
    c: float = 0.04
    d: float = 0.04
    e: float = 0.03
    f: float = 0.03
    phi: float = np.pi / 6

    def psi(self, th):
        """Bell-crank angle psi(theta2u) by the forward chain (steps 1-6)."""
        e, f, c, d = self.e, self.f, self.c, self.d
        m = _sqrt(e ** 2 + f ** 2 - 2 * e * f * np.cos(th))
        oac = np.arcsin(e * np.sin(th) / m)
        gamma = np.arccos((c ** 2 + d ** 2 - m ** 2) / (2 * c * d))
        cab = np.arcsin(d * np.sin(gamma) / m)
        # the code folds angle OAB into [0, pi]
        return np.arccos(np.cos(oac + cab)) - self.phi

    def z_of_psi(self, psi):
        a, q, b = self.a, self.q, self.b
        return _sqrt(a ** 2 + q ** 2 + b ** 2 - 2 * b * (a * np.cos(psi) + q * np.sin(psi)))

    def z(self, th):
        return self.z_of_psi(self.psi(th))

    def theta(self, z):
        a, q, b, c, d, e, f = self.a, self.q, self.b, self.c, self.d, self.e, self.f
        r = np.hypot(a, q)
        cpsi = (a ** 2 + q ** 2 + b ** 2 - z ** 2) / (2 * b * r)
        _check_range(cpsi, "knee", z)
        psi = np.arctan(q / a) + np.arccos(cpsi)
        mu = _sqrt(f ** 2 + c ** 2 - 2 * f * c * np.cos(self.phi + psi))
        return (np.arccos((mu ** 2 + e ** 2 - d ** 2) / (2 * mu * e))
                + np.arccos((mu ** 2 + f ** 2 - c ** 2) / (2 * mu * f)))

    def L_of_psi(self, psi):
        """dz2/dtheta2u through the inverse chain theta(psi) (sea-slp.md 2.3)."""
        a, q, b, c, d, e, f = self.a, self.q, self.b, self.c, self.d, self.e, self.f
        dz = b * (a * np.sin(psi) - q * np.cos(psi)) / self.z_of_psi(psi)
        mu = _sqrt(f ** 2 + c ** 2 - 2 * f * c * np.cos(self.phi + psi))
        dmu = f * c * np.sin(self.phi + psi) / mu
        h1 = np.arccos((mu ** 2 + e ** 2 - d ** 2) / (2 * mu * e))
        h2 = np.arccos((mu ** 2 + f ** 2 - c ** 2) / (2 * mu * f))
        dh1 = -(mu ** 2 - e ** 2 + d ** 2) / (2 * mu ** 2 * e * np.sin(h1))
        dh2 = -(mu ** 2 - f ** 2 + c ** 2) / (2 * mu ** 2 * f * np.sin(h2))
        return dz / ((dh1 + dh2) * dmu)

    def L(self, th):
        return self.L_of_psi(self.psi(th))

    def dL(self, th):
        # complex-step derivative of the analytic L: exact to rounding, no step to tune
        # (every function in the chain is analytic away from the fold at 0 and pi)
        h = 1e-30
        return np.imag(self.L(np.asarray(th, dtype=complex) + 1j * h)) / h


def _check_range(cosine, which: str, z) -> None:
    if np.any(~np.isfinite(cosine)) or np.any(np.abs(cosine) > 1.0):
        raise ModelError(f"actuator length outside the {which} linkage's geometric range: z={np.ravel(z)}")


@dataclass(frozen=True)
class TwoPointFoot:
    """Front and heel point contacts with 2-D friction cones (thesis 2.4.2).

    Intensities in the order (front, +mu), (front, -mu), (heel, +mu), (heel, -mu);
    the front point lies at x = -front, the heel at x = +heel on y = 0, the
    ankle at the origin.  The required wrench is Newton-Euler of the two links
    with the foot massless and fixed: [sum m p''_x, sum m (p''_y + g), tau_1].
    """

    links: DracoLinks
    front: float = 0.1319
    heel: float = 0.06456
    mu: float = 0.8
    basis: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        mu, lf, lb = self.mu, self.front, self.heel
        object.__setattr__(self, "basis", np.array(
            [[mu, 1.0, -lf], [-mu, 1.0, -lf], [mu, 1.0, lb], [-mu, 1.0, lb]]))

    def required_wrench(self, q, qd, qdd):
        k = self.links
        t1, phi = q[..., 0], q[..., 0] + q[..., 1] + np.pi
        w1, wphi = qd[..., 0], qd[..., 0] + qd[..., 1]
        a1, aphi = qdd[..., 0], qdd[..., 0] + qdd[..., 1]
        s1, c1, sp, cp = np.sin(t1), np.cos(t1), np.sin(phi), np.cos(phi)
        m1l = k.m1 * k.lc1 + k.m2 * k.l1
        m2l = k.m2 * k.lc2
        fx = m1l * (-s1 * a1 - c1 * w1 ** 2) + m2l * (-sp * aphi - cp * wphi ** 2)
        fy = m1l * (c1 * a1 - s1 * w1 ** 2) + m2l * (cp * aphi - sp * wphi ** 2) + (k.m1 + k.m2) * k.g
        H = _mass_matrix(k, q)
        tau1 = H[..., 0, 0] * a1 + H[..., 0, 1] * qdd[..., 1] + _coriolis(k, q, qd)[..., 0] \
            + _gravity(k, q)[..., 0]
        return np.stack([fx, fy, tau1], axis=-1)

    def wrench_jacobian(self, q):
        k = self.links
        t1, phi = q[..., 0], q[..., 0] + q[..., 1] + np.pi
        m1l = k.m1 * k.lc1 + k.m2 * k.l1
        m2l = k.m2 * k.lc2
        H = _mass_matrix(k, q)
        rx = np.stack([-m1l * np.sin(t1) - m2l * np.sin(phi), -m2l * np.sin(phi)], axis=-1)
        ry = np.stack([m1l * np.cos(t1) + m2l * np.cos(phi), m2l * np.cos(phi)], axis=-1)
        return np.stack([rx, ry, H[..., 0, :]], axis=-2)


def _mass_matrix(k: DracoLinks, q):
    c2 = np.cos(q[..., 1] + np.pi)
    h11 = k.m1 * k.lc1 ** 2 + k.I1 + k.m2 * (k.l1 ** 2 + k.lc2 ** 2 + 2 * k.l1 * k.lc2 * c2) + k.I2
    h12 = k.m2 * (k.lc2 ** 2 + k.l1 * k.lc2 * c2) + k.I2
    h22 = np.full_like(h11, k.m2 * k.lc2 ** 2 + k.I2)
    return np.stack([np.stack([h11, h12], -1), np.stack([h12, h22], -1)], -2)


def _coriolis(k: DracoLinks, q, qd):
    h = k.m2 * k.l1 * k.lc2 * np.sin(q[..., 1] + np.pi)
    w1, w2 = qd[..., 0], qd[..., 1]
    return np.stack([-h * w2 ** 2 - 2 * h * w1 * w2, h * w1 ** 2], axis=-1)


def _gravity(k: DracoLinks, q):
    t1, phi = q[..., 0], q[..., 0] + q[..., 1] + np.pi
    g2 = k.m2 * k.g * k.lc2 * np.cos(phi)
    return np.stack([(k.m1 * k.lc1 + k.m2 * k.l1) * k.g * np.cos(t1) + g2, g2], axis=-1)


@dataclass(frozen=True)
class DracoLeg:
    """The Draco leg as a `Robot` (p = 2: ankle, knee)."""

    links: DracoLinks = DracoLinks()
    ankle: AnkleLinkage = AnkleLinkage()
    knee: KneeLinkage = KneeLinkage()
    actuator: SEAParams = DRACO_ACTUATOR
    name: str = "draco"
    contact: TwoPointFoot = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "contact", TwoPointFoot(self.links))

    @property
    def p(self) -> int:
        return 2

    # transmissions: the ankle drives theta1, the knee theta2u -------------------------
    def _per_joint(self, ankle, knee, v):
        v = np.asarray(v, dtype=float)
        return np.stack([ankle(v[..., 0]), knee(v[..., 1])], axis=-1)

    def joint_to_actuator(self, q):
        return self._per_joint(self.ankle.z, self.knee.z, q)

    def actuator_to_joint(self, z):
        return self._per_joint(self.ankle.theta, self.knee.theta, z)

    def moment_arm(self, q):
        return self._per_joint(self.ankle.L, self.knee.L, q)

    def moment_arm_slope(self, q):
        return self._per_joint(self.ankle.dL, self.knee.dL, q)

    # rigid-body dynamics (Asada & Leonard form, sea-slp.md 2.4) -------------------
    def mass_matrix(self, q):
        return _mass_matrix(self.links, np.asarray(q, dtype=float))

    def coriolis(self, q, qd):
        return _coriolis(self.links, np.asarray(q, dtype=float), np.asarray(qd, dtype=float))

    def gravity(self, q):
        return _gravity(self.links, np.asarray(q, dtype=float))

    # centre of mass ---------------------------------------------------------------
    def com_position(self, q) -> np.ndarray:
        """Robot COM (x, y) in m, ankle at the origin."""
        k, q = self.links, np.asarray(q, dtype=float)
        t1, phi = q[..., 0], q[..., 0] + q[..., 1] + np.pi
        m1l = k.m1 * k.lc1 + k.m2 * k.l1
        x = m1l * np.cos(t1) + k.m2 * k.lc2 * np.cos(phi)
        y = m1l * np.sin(t1) + k.m2 * k.lc2 * np.sin(phi)
        return np.stack([x, y], axis=-1) / (k.m1 + k.m2)

    def com_velocity_jacobian(self, q) -> np.ndarray:
        """d(COM velocity)/d(z'), shape (..., 2, p): rows v_x, v_y (sea-slp.md 2.2)."""
        k, q = self.links, np.asarray(q, dtype=float)
        t1, phi = q[..., 0], q[..., 0] + q[..., 1] + np.pi
        m1l = k.m1 * k.lc1 + k.m2 * k.l1
        m2l = k.m2 * k.lc2
        jx = -np.stack([m1l * np.sin(t1) + m2l * np.sin(phi), m2l * np.sin(phi)], -1)
        jy = np.stack([m1l * np.cos(t1) + m2l * np.cos(phi), m2l * np.cos(phi)], -1)
        Jq = np.stack([jx, jy], -2) / (k.m1 + k.m2)
        return Jq / self.moment_arm(q)[..., None, :]

    def start_configuration(self, height: float = 0.67, offset: float = -0.008) -> np.ndarray:
        """q with the COM at (offset, height), the knee bent backwards (sea-slp.md 2.5).

        `get_starting_position(h=0.67, d=-0.008)` keeps the root theta1 = 1.96,
        theta2s = -0.99 (+2 pi); the mirror root bends the knee the other way.
        """
        def residual(v):
            q = np.array([v[0], v[1] - np.pi])      # theta2u = theta2s - pi
            return self.com_position(q) - np.array([offset, height])
        sol, info, ok, msg = fsolve(residual, [1.96, -0.99], full_output=True, xtol=1e-13)
        if ok != 1:
            raise ModelError(f"no Draco configuration puts the COM at ({offset}, {height}): {msg}")
        theta2s = sol[1] + 2 * np.pi
        return np.array([sol[0], theta2s - np.pi])

    # the jump task -----------------------------------------------------------------
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Actuator-length limits: the intersection of the code's two joint-limit sets.

        Set 1: theta1 in [0.67, pi], theta2u in [0.01, pi]; set 2 (Table 2.3):
        theta1 in [0.5, pi - 0.5], theta2u in [0.51, pi - 0.5]; z2 falls as theta2u
        grows (sea-slp.md 2.7).
        """
        sets = ([(0.67, np.pi), (0.01, np.pi)], [(0.5, np.pi - 0.5), (0.51, np.pi - 0.5)])
        lo, hi = np.full(2, -np.inf), np.full(2, np.inf)
        for (t1a, t1b), (t2a, t2b) in sets:
            za = self.joint_to_actuator(np.array([[t1a, t2a], [t1b, t2b]]))
            lo = np.maximum(lo, za.min(axis=0))
            hi = np.minimum(hi, za.max(axis=0))
        return lo, hi

    def default_task(self) -> Task:
        """The lift-off phase of a jump: maximise the COM's upward speed at t_N (thesis 2.4.3)."""
        q0 = self.start_configuration()
        z0 = self.joint_to_actuator(q0)
        J = self.com_velocity_jacobian(q0)     # the final configuration is fixed: constant
        zmin, zmax = self.joint_limits()
        return Task(N=85, dt=0.0095, z_init=z0, z_final=z0, z_min=zmin, z_max=zmax,
                    delta_max=0.01 / _SPRING_SCALE, motor_velocity_max=0.3, current_max=15.0,
                    trust_region=0.1, velocity_gain=J[1], final_velocity_equalities=J[:1],
                    alpha=1e-5, gamma=1e-8, tolerance=1e-3, max_iterations=40)


def draco_leg() -> DracoLeg:
    """The Draco leg with the thesis' parameters."""
    return DracoLeg()
