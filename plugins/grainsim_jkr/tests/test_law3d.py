"""The 3D JKR law (grainsim_jkr.law3d) against its closed forms and its own energy.

The jitted functions are called directly on hand-built contacts, as in
test_law.py: the pointers are world-frame vectors made here, so each check
is a few thousand cheap calls, not a simulation.
"""

import math

import numpy as np
import pytest

from grainsim.material import Material
from grainsim.testing import approx
from grainsim.testing import floats as tup
from grainsim.testing import assert_minus_gradient
from grainsim.testing import rotation_matrix as turn
from grainsim_jkr import law, law3d
from grainsim_jkr.model import THREE_D, JKRParams, jkr_constants, twisting_stiffness

MAT = Material()
R = 0.1e-6
C = jkr_constants(JKRParams(), MAT, R)
XI_C = 2e-10


def contact(r1=R, r2=R, dist=None, xi_c=XI_C):
    """(md, cs) of one fresh 3D contact between grains of radii r1, r2 (formed at rest unless ``dist``)."""
    md = (law.params_vector(MAT, xi_c, 1.0, False), np.zeros(law3d.N_LEDGER + 1), np.zeros(4))
    cs = np.zeros((len(THREE_D.slots), 1))
    rstar = r1 * r2 / (r1 + r2)
    d0 = (9 * math.pi * MAT.gamma * rstar**2 / MAT.E_star) ** (2 / 3) / (3 * rstar)
    law3d.init(md, cs, 0, r1, r2, r1 + r2 - d0 if dist is None else dist, 0)
    return md, cs


class Pair:
    """Two grains and one contact: positions, rotation matrices, body-frame pointers."""

    def __init__(self, rng, r1=R, r2=R, tilt=1e-3, twist=5e-3):
        self.r = (r1, r2)
        self.md, self.cs = contact(r1, r2)
        nc = rng.normal(size=3)
        nc /= np.linalg.norm(nc)
        t = np.cross(nc, [1.0, 0.0, 0.0])
        t /= np.linalg.norm(t)
        self.body = [-nc, nc, t, t]
        self.x = [nc * (r1 + r2 - C["delta_0"] * 0.7), np.zeros(3)]
        # Small turns of both grains: every spring loaded, none past its critical value.
        self.rot = [turn(rng.normal(size=3), tilt) @ turn(nc, twist), turn(rng.normal(size=3), tilt)]

    def geometry(self):
        d = self.x[0] - self.x[1]
        dist = float(np.linalg.norm(d))
        n1, n2, t1, t2 = (self.rot[g] @ b for g, b in zip((0, 1, 0, 1), self.body))
        return dist, tup(d / dist), tup(n1), tup(n2), tup(t1), tup(t2)

    def energy(self):
        self.md[2][:] = 0.0
        law3d.energy(self.md, self.cs, 0, *self.r, *self.geometry())
        return float(self.md[2].sum())

    def force(self):
        return law3d.force(self.md, self.cs, 0, *self.r, *self.geometry())


@pytest.mark.parametrize("seed", range(4))
def test_forces_and_torques_are_minus_the_energy_gradient(seed):
    """Central differences of the stored energy (every spring loaded, none cut) in the position
    and the orientation of grain i, and in the orientation of grain j, against the law's force
    and torques. Steps of 1e-4 of each displacement's scale: the differences are exact to
    O(h^2) ~ 1e-8 relative; tolerance 1e-5 of the largest component."""
    assert_minus_gradient_jkr(Pair(np.random.default_rng(seed), r2=R * (1.0 + 0.5 * seed)))


def assert_minus_gradient_jkr(pair):
    """The check of the test above on ``pair`` (whatever law constants its contact holds)."""
    assert_minus_gradient(pair, 1e-4 * C["delta_0"], 1e-5)


@pytest.mark.parametrize("seed", range(3))
def test_one_contact_conserves_angular_momentum(seed):
    """The energy does not change under a common rotation, so m1 + m2 + d nc x f = 0
    (the forces on i and j are f and -f). Rounding: 1e-12 of the largest term."""
    pair = Pair(np.random.default_rng(seed), tilt=2e-3, twist=1e-2)
    f, m1, m2, *_ = pair.force()
    dist, nc, *_ = pair.geometry()
    total = np.add(m1, m2) + dist * np.cross(nc, f)
    scale = max(np.abs(m1).max(), np.abs(m2).max(), dist * np.abs(f).max())
    assert np.abs(total).max() < 1e-12 * scale


def normal_force(md, cs, delta, nc=(0.0, 0.6, 0.8)):
    """Normal force on grain i along nc at overlap delta, pointers aligned."""
    zero, minus = nc, tuple(-c for c in nc)
    t = (0.0, 0.8, -0.6)
    f, m1, m2, cut, *_, broken = law3d.force(md, cs, 0, R, R, 2 * R - delta, nc, minus, zero, t, t)
    return float(np.dot(f, nc)), broken


def test_pull_off_force_break_point_and_e_break():
    """Pulling quasi-statically from delta_0 (along a tilted nc): the largest pull is -F_c,
    the contact holds to -delta_c and breaks past it, booking E_break = 1.5426 F_c delta_c;
    the work of the force curve (trapezoid, 4e4 points) equals E_break to 1e-4."""
    md, cs = contact()
    deltas = np.linspace(C["delta_0"], -C["delta_c"] * (1 - 1e-9), 40001)
    forces = []
    for delta in deltas:
        fn, broken = normal_force(md, cs, delta)
        assert not broken
        forces.append(fn)
    forces = np.array(forces)
    assert forces.min() == approx(-C["F_c"], rel=1e-6)
    assert np.trapezoid(forces, deltas) == approx(C["E_break"], rel=1e-4)
    fn, broken = normal_force(md, cs, -C["delta_c"] * (1 + 1e-9))
    assert broken and fn == 0.0
    assert md[1][law.L_BREAK] == approx(C["E_break"], rel=1e-9)


def drive(md, cs, steps, orbit, spin1, spin2, axis=(0.0, 0.0, 1.0), spin_axis=None):
    """Grain i at nc(n) = turn(axis, orbit(n)) x from a fixed grain j, the grains turned by
    spin1(n), spin2(n) about ``spin_axis`` (default ``axis``); the pointers kept in the body
    frames between calls, as the kernel keeps them. Returns the body-frame pointers."""
    spin_axis = axis if spin_axis is None else spin_axis
    x = np.array([1.0, 0.0, 0.0])
    body = [-x, x, np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 0.0])]
    dist = 2 * R - C["delta_0"]
    for n in range(steps + 1):
        rots = [turn(spin_axis, spin1(n)), turn(spin_axis, spin2(n))]
        world = [rots[g] @ b for g, b in zip((0, 1, 0, 1), body)]
        nc = turn(axis, orbit(n)) @ x
        out = law3d.force(md, cs, 0, R, R, dist, tup(nc), *(tup(w) for w in world))
        if out[3]:
            body = [rots[g].T @ np.array(w) for g, w in zip((0, 1, 0, 1), out[4:8])]
    return body


def test_rolling_by_90_degrees_dissipates_e_roll():
    """Grain i rolls without sliding a quarter turn around a fixed equal grain (orbit theta,
    spin 2 theta): E_roll = 6 pi^2 gamma R xi_c dissipated (less the first xi_c of the path,
    which stays stored: 0.13 %), tolerance 2 % as in 2D; no sliding or twisting cut."""
    md, cs = contact()
    steps = 4000
    theta = lambda n: 0.5 * math.pi * n / steps
    drive(md, cs, steps, theta, lambda n: 2 * theta(n), lambda n: 0.0)
    assert md[1][law.L_ROLL] == approx(6 * math.pi**2 * MAT.gamma * R * XI_C, rel=0.02)
    assert md[1][law.L_SLIDE] == 0.0
    assert md[1][law3d.L_TWIST] == 0.0


def test_sliding_spring_cuts_at_u_s_c():
    """Both grains turn the same way about z, nc fixed: pure sliding of 2 R sin(0.01); all but
    the first u_c of it dissipates k_s u_c per unit length (2e-3: the slip is booked per step
    as a chord), nothing as rolling; the sliding energy left is 1/2 k_s u_c^2 (1e-9)."""
    md, cs = contact()
    steps = 2000
    b = drive(md, cs, steps, lambda n: 0.0, lambda n: 1e-2 * n / steps, lambda n: 1e-2 * n / steps)
    u_c = cs[law.UTC, 0]
    slip = 2 * R * math.sin(1e-2)
    assert md[1][law.L_ROLL] == 0.0
    assert md[1][law.L_SLIDE] == approx(cs[law.KT, 0] * u_c * (slip - u_c), rel=2e-3)
    rot = turn((0, 0, 1), 1e-2)
    md[2][:] = 0.0
    law3d.energy(md, cs, 0, R, R, 2 * R - C["delta_0"], (1.0, 0.0, 0.0), tup(rot @ b[0]), tup(rot @ b[1]),
                 tup(rot @ b[2]), tup(rot @ b[3]))
    assert md[2][law3d.E_SLIDING] == approx(0.5 * cs[law.KT, 0] * u_c**2, rel=1e-9)


def test_twisting_energy_and_cut():
    """Grain i turns about nc = x by psi, grain j stays: below phi_c = 1/(16 pi) the stored
    twisting energy is 1/2 k_tw psi^2 with k_tw = (16/3) G a0^3 (1e-9); turned on to 0.2 rad,
    k_tw phi_c (0.2 - phi_c) is dissipated (the cut's constant torque over the turn; 1e-6:
    2000 steps of a linear path, the booking is exact per step) and 1/2 k_tw phi_c^2 stays."""
    md, cs = contact()
    k_tw = twisting_stiffness(MAT, C["a0"])
    assert cs[law3d.KTW, 0] == approx(k_tw, rel=1e-12)
    x = (1.0, 0.0, 0.0)
    y = np.array([0.0, 1.0, 0.0])
    dist = 2 * R - C["delta_0"]
    psi = 0.5 * law3d.PHI_C
    md[2][:] = 0.0
    law3d.energy(md, cs, 0, R, R, dist, x, (-1.0, 0.0, 0.0), x, tup(turn(x, psi) @ y), tup(y))
    assert md[2][law3d.E_TWISTING] == approx(0.5 * k_tw * psi**2, rel=1e-9)
    steps = 2000
    b = drive(md, cs, steps, lambda n: 0.0, lambda n: 0.2 * n / steps, lambda n: 0.0, axis=x)
    assert md[1][law3d.L_TWIST] == approx(k_tw * law3d.PHI_C * (0.2 - law3d.PHI_C), rel=1e-6)
    assert md[1][law.L_ROLL] == 0.0 and md[1][law.L_SLIDE] == 0.0
    md[2][:] = 0.0
    rot = turn(x, 0.2)
    law3d.energy(md, cs, 0, R, R, dist, x, tup(rot @ b[0]), tup(b[1]), tup(rot @ b[2]), tup(b[3]))
    assert md[2][law3d.E_TWISTING] == approx(0.5 * k_tw * law3d.PHI_C**2, rel=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_cuts_land_exactly(seed):
    """Past every critical value at once: after the cuts |xi| = xi_c, |zeta| = u_s_c and
    |phi| = phi_c to rounding (1e-9), the pointers stay unit vectors (1e-12), and zeta
    keeps its direction. A rolling cut alone keeps zeta (1e-9 of u_s_c)."""
    rng = np.random.default_rng(seed)
    pair = Pair(rng, r2=R * rng.uniform(0.5, 2.0), tilt=0.05, twist=0.1)
    dist, nc, n1, n2, t1, t2 = pair.geometry()
    rstar = pair.cs[law.RSTAR, 0]
    xi, v, zeta, (phi, _, _) = law3d.displacements(rstar, *pair.r, nc, n1, n2, t1, t2)
    u_c = pair.cs[law.UTC, 0]
    assert np.linalg.norm(xi) > XI_C and np.linalg.norm(zeta) > u_c and abs(phi) > law3d.PHI_C
    out = pair.force()
    m1, m2, s1, s2 = out[4:8]
    for p in out[4:8]:
        assert abs(np.linalg.norm(p) - 1.0) < 1e-12
    xi2, _, zeta2, (phi2, _, _) = law3d.displacements(rstar, *pair.r, nc, m1, m2, s1, s2)
    assert np.linalg.norm(xi2) == approx(XI_C, rel=1e-9)
    assert np.linalg.norm(zeta2) == approx(u_c, rel=1e-9)
    assert abs(phi2) == approx(law3d.PHI_C, rel=1e-9)
    assert np.dot(zeta2, zeta) > 0.999999 * np.linalg.norm(zeta2) * np.linalg.norm(zeta)
    rolled = law3d.rolling_cut(rstar, XI_C, *pair.r, nc, n1, n2)
    _, _, zeta3, _ = law3d.displacements(rstar, *pair.r, nc, *rolled, t1, t2)
    assert np.abs(np.subtract(zeta3, zeta)).max() < 1e-9 * u_c
