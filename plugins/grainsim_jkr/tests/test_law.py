"""The JKR law against its closed forms (SPEC section 2), on two grains.

The law's jitted functions are called directly with hand-built data tuples,
so each check is a few thousand cheap calls, not a simulation.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from grainsim.material import Material
from grainsim_jkr import law
from grainsim_jkr.model import SLOTS, JKRParams, jkr_constants
from grainsim.testing import approx

MAT = Material()
R = 0.1e-6
C = jkr_constants(JKRParams(), MAT, R)


def contact(r1=R, r2=R, dist=None, xi_c=2e-10, snap_in="motion"):
    """(md, cs) of one fresh contact between grains of radii r1, r2 (formed at rest unless ``dist``)."""
    md = (law.params_vector(MAT, xi_c, 1.0, snap_in == "dissipated"), np.zeros(law.N_LEDGER), np.zeros(3))
    cs = np.zeros((len(SLOTS), 1))
    rstar = r1 * r2 / (r1 + r2)
    d0 = (9 * math.pi * MAT.gamma * rstar**2 / MAT.E_star) ** (2 / 3) / (3 * rstar)
    law.init(md, cs, 0, r1, r2, r1 + r2 - d0 if dist is None else dist, 0)
    return md, cs


def normal_force(md, cs, delta, r=R):
    """Normal force at overlap delta with the pointers aligned (no rolling, no sliding)."""
    dist = 2 * r - delta
    fn, ft, m1, m2, d1, d2, broken = law.force(md, cs, 0, r, r, dist, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0)
    return fn, broken


def test_source_numbers():
    """SPEC section 2 quotes these for 0.1 um ice (to the digits it prints)."""
    assert C["beta_0"] == approx(0.1237, abs=1e-4)
    assert C["F_c"] == approx(4.71e-8, rel=1e-3)
    assert C["delta_0"] == approx(1.02e-9, rel=5e-3)
    assert C["delta_c"] == approx(8.42e-10, rel=1e-3)
    assert C["k_n"] == approx(55.4, rel=1e-3)
    assert C["t_c"] == approx(1.94e-10, rel=5e-3)
    assert C["E_break"] / (C["F_c"] * C["delta_c"]) == approx(1.5426, abs=2e-4)


def test_equilibrium_overlap_has_zero_force():
    md, cs = contact()
    fn, broken = normal_force(md, cs, C["delta_0"])
    assert not broken
    assert abs(fn) < 1e-9 * C["F_c"]


def test_pull_off_force_and_break_point():
    """Pulling quasi-statically from delta_0: the largest pull is -F_c, the
    contact holds down to -delta_c and breaks just past it, at -(5/9) F_c."""
    md, cs = contact()
    deltas = np.linspace(C["delta_0"], -C["delta_c"] * (1 - 1e-9), 20001)
    forces = []
    for delta in deltas:
        fn, broken = normal_force(md, cs, delta)
        assert not broken, f"broke early at delta = {delta:.4e}"
        forces.append(fn)
    forces = np.array(forces)
    # Sampling 2e4 points resolves the maximum to ~1e-7 relative.
    assert forces.min() == approx(-C["F_c"], rel=1e-6)
    assert forces[-1] == approx(-5 / 9 * C["F_c"], rel=1e-4)
    fn, broken = normal_force(md, cs, -C["delta_c"] * (1 + 1e-9))
    assert broken and fn == 0.0


def test_quasi_static_pull_dissipates_e_break():
    """The work to separate from delta_0 to -delta_c (trapezoid over the force
    curve, an independent integration) equals E_break, which the ledger books."""
    md, cs = contact()
    deltas = np.linspace(C["delta_0"], -C["delta_c"], 40001)
    forces = np.array([normal_force(md, cs, d)[0] for d in deltas])
    # Separating: delta falls from delta_0 to -delta_c against the attraction (F < 0),
    # so the work done on the contact is the integral of F d(delta) along that path.
    work = np.trapezoid(forces, deltas)
    assert work == approx(C["E_break"], rel=1e-4)
    normal_force(md, cs, -1.001 * C["delta_c"])
    assert md[1][law.L_BREAK] == approx(1.5426 * C["F_c"] * C["delta_c"], rel=2e-4)
    assert md[1][law.L_BROKEN] == 1


def test_formation_books_the_energy_that_appears():
    """A contact formed at delta = 0 starts with U_N(0) - U_N(delta_0) = 0.61 F_c delta_c."""
    md, cs = contact(dist=2 * R)
    assert -md[1][law.L_FORM] == approx(0.61 * C["F_c"] * C["delta_c"], rel=5e-3)


# --- snap_in: dissipated ------------------------------------------------------------


FORCE = {"motion": law.force, "dissipated": law.force_dissipated}
ENERGY = {"motion": law.energy, "dissipated": law.energy_dissipated}


def pull(snap_in, md, cs, delta):
    """Normal force of the aligned pair at overlap delta, through the law of ``snap_in``."""
    dist = 2 * R - delta
    fn, ft, m1, m2, d1, d2, broken = FORCE[snap_in](md, cs, 0, R, R, dist, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0)
    return fn, broken


def stored(snap_in, md, cs, delta):
    """Stored energy of the aligned pair at overlap delta."""
    md[2][:] = 0.0
    ENERGY[snap_in](md, cs, 0, R, R, 2 * R - delta, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0)
    return float(md[2].sum())


@pytest.mark.parametrize("delta_f", [0.0, 0.3 * C["delta_0"]])
def test_dissipated_contact_is_born_in_equilibrium(delta_f):
    """Formed at delta_f, a dissipated contact holds no force and no energy; it books the
    same contact_formation as a motion contact, and the same amount to snap_in."""
    moving, moving_cs = contact(dist=2 * R - delta_f)
    md, cs = contact(dist=2 * R - delta_f, snap_in="dissipated")
    released = -moving[1][law.L_FORM]
    assert released == approx(stored("motion", moving, moving_cs, delta_f), rel=1e-12)
    bound = law.FORM_COEFF * C["F_c"] * C["delta_c"]  # 0.607 F_c delta_c, reached at delta_f = 0
    assert released <= bound * (1 + 1e-9) and (delta_f > 0 or released == approx(bound, rel=1e-9))
    assert md[1][law.L_FORM] == moving[1][law.L_FORM]
    assert md[1][law.L_SNAP] == released and moving[1][law.L_SNAP] == 0.0
    assert cs[law.OFFSET, 0] == approx(delta_f - C["delta_0"], rel=1e-12)
    fn, broken = pull("dissipated", md, cs, delta_f)
    assert not broken and abs(fn) < 1e-9 * C["F_c"]
    assert stored("dissipated", md, cs, delta_f) < 1e-12 * C["F_c"] * C["delta_c"]


@pytest.mark.parametrize("snap_in", ["motion", "dissipated"])
def test_pull_off_and_e_break_relative_to_equilibrium(snap_in):
    """Formed at touch and pulled quasi-statically from its equilibrium (delta_0 for motion,
    0 for dissipated: delta_f = 0, offset -delta_0): the largest pull is -F_c, the contact
    holds down to delta_c below the touch point (-delta_c; -delta_0 - delta_c) and breaks just past it,
    the work of the pull is E_break and the break books it."""
    md, cs = contact(dist=2 * R, snap_in=snap_in)
    shift = -C["delta_0"] if snap_in == "dissipated" else 0.0
    deltas = shift + np.linspace(C["delta_0"], -C["delta_c"] * (1 - 1e-9), 40001)
    forces = []
    for delta in deltas:
        fn, broken = pull(snap_in, md, cs, delta)
        assert not broken, f"broke early at delta = {delta:.4e}"
        forces.append(fn)
    forces = np.array(forces)
    assert abs(forces[0]) < 1e-9 * C["F_c"]
    assert forces.min() == approx(-C["F_c"], rel=1e-6)
    assert forces[-1] == approx(-5 / 9 * C["F_c"], rel=1e-4)
    assert np.trapezoid(forces, deltas) == approx(C["E_break"], rel=1e-4)
    fn, broken = pull(snap_in, md, cs, shift - C["delta_c"] * (1 + 1e-9))
    assert broken and fn == 0.0
    assert md[1][law.L_BREAK] == approx(C["E_break"], rel=1e-8)


def drive(md, cs, r1, r2, steps, phi1_of, phi2_of, theta_of):
    """Move two grains kinematically: grain 2 at the origin, grain 1 at angle
    theta around it; grain rotations phi1, phi2. Returns the body pointers' history."""
    b1 = np.array([-1.0, 0.0])  # body frame == world frame at phi = 0, theta = 0
    b2 = np.array([1.0, 0.0])
    dist = r1 + r2 - law_delta0(r1, r2)
    for n in range(steps + 1):
        theta, p1, p2 = theta_of(n), phi1_of(n), phi2_of(n)
        nc = np.array([math.cos(theta), math.sin(theta)])
        n1 = rot(b1, p1)
        n2 = rot(b2, p2)
        out = law.force(md, cs, 0, r1, r2, dist, nc[0], nc[1], n1[0], n1[1], n2[0], n2[1])
        b1 = rot(b1, out[4])
        b2 = rot(b2, out[5])
    return b1, b2


def law_delta0(r1, r2):
    rstar = r1 * r2 / (r1 + r2)
    return (9 * math.pi * MAT.gamma * rstar**2 / MAT.E_star) ** (2 / 3) / (3 * rstar)


def rot(v, a):
    c, s = math.cos(a), math.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def test_rolling_by_90_degrees_dissipates_e_roll():
    """Grain 1 rolls without sliding a quarter turn around a fixed equal grain:
    the rolling displacement moves by (pi/2) R, dissipating E_roll = 6 pi^2 gamma R xi_c
    (less the first xi_c of the path, which stays stored: 0.13 %). Tolerance 2 % (the issue's)."""
    md, cs = contact()
    steps = 4000
    theta = lambda n: 0.5 * math.pi * n / steps
    drive(md, cs, R, R, steps, lambda n: 2 * theta(n), lambda n: 0.0, theta)
    e_roll = 6 * math.pi**2 * MAT.gamma * R * 2e-10
    assert md[1][law.L_ROLL] == approx(e_roll, rel=0.02)
    assert md[1][law.L_SLIDE] == 0.0  # rolling without slip: the sliding spring never cuts


def test_sliding_spring_cuts_at_u_t_c():
    """Both grains turn the same way: pure sliding. |s| never exceeds u_t_c and
    what is cut is booked as sliding friction, nothing as rolling."""
    md, cs = contact()
    u_c = cs[law.UTC, 0]
    steps = 2000
    b1, b2 = drive(md, cs, R, R, steps, lambda n: 1e-2 * n / steps, lambda n: 1e-2 * n / steps, lambda n: 0.0)
    assert md[1][law.L_ROLL] == 0.0
    # Total slip 2R * 0.01 = 2e-9 m; all but the first u_c of it dissipates k_t u_c per unit length.
    slip = 2 * R * math.sin(1e-2)
    assert md[1][law.L_SLIDE] == approx(cs[law.KT, 0] * u_c * (slip - u_c), rel=2e-3)
    energy = np.zeros(3)
    md2 = (md[0], md[1], energy)
    n1, n2 = rot(b1, 1e-2), rot(b2, 1e-2)
    # The stored sliding energy sits at 1/2 k_t u_c^2 after the cuts.
    law.energy(md2, cs, 0, R, R, 2 * R - C["delta_0"], 1.0, 0.0, *n1, *n2)
    assert energy[law.E_SLIDING] == approx(0.5 * cs[law.KT, 0] * u_c**2, rel=1e-9)
    assert energy[law.E_ROLLING] < 1e-30


angles = st.floats(-0.3, 0.3)
ratios = st.floats(0.3, 3.0)


def cut_by_angles(a1, a2, r1, r2, rstar, xi_c, theta=0.0):
    """law.rolling_cut on pointers at angles a1 (from -nc) and a2 (from +nc), nc at
    angle theta: the pointer angles after the cut."""
    c, s = math.cos(theta), math.sin(theta)
    n1 = rot(np.array([-c, -s]), a1)
    n2 = rot(np.array([c, s]), a2)
    m1x, m1y, m2x, m2y = law.rolling_cut(r1, r2, *law.cut_constants(r1, r2, rstar, xi_c), c, s, *n1, *n2)
    b1 = math.atan2(-(m1y * c - m1x * s), -(m1x * c + m1y * s))
    b2 = math.atan2(m2y * c - m2x * s, m2x * c + m2y * s)
    return b1, b2, math.hypot(m1x, m1y), math.hypot(m2x, m2y)


@settings(max_examples=300, deadline=None)
@given(a1=angles, a2=angles, ratio=ratios, xi_scale=st.floats(0.02, 0.5), theta=st.floats(-math.pi, math.pi))
def test_rolling_cut_lands_exactly_and_keeps_sliding(a1, a2, ratio, xi_scale, theta):
    """Closed-form rolling correction: |xi| = xi_c exactly, s unchanged, unit
    pointers, for equal and unequal radii and any direction of the contact."""
    # The pointers' rounding (~1e-16 rad each, after the turn by theta) is 1e-9 of an angle
    # between them of 1e-7 rad: so the angle after the cut, about xi_scale |a1 - a2|, is kept
    # above 1e-6 rad (hypothesis found a1 - a2 = 2.4e-6, xi_scale 0.021: 1.4e-9 off).
    assume(xi_scale * abs(a1 - a2) > 1e-6)
    r1, r2 = R, R * ratio
    rstar = r1 * r2 / (r1 + r2)
    xi = 2 * rstar * abs(math.sin((a1 - a2) / 2))
    xi_c = xi_scale * xi
    b1, b2, len1, len2 = cut_by_angles(a1, a2, r1, r2, rstar, xi_c, theta)
    assert 2 * rstar * abs(math.sin((b1 - b2) / 2)) == approx(xi_c, rel=1e-9)
    s_before = -(r1 * math.sin(a1) + r2 * math.sin(a2))
    s_after = -(r1 * math.sin(b1) + r2 * math.sin(b2))
    assert abs(s_after - s_before) < 1e-12 * R
    assert abs(len1 - 1.0) < 1e-14 and abs(len2 - 1.0) < 1e-14
    # The nearest solution: keeping s turns the pointers opposite ways, by no
    # more in all than the change of a1 - a2 (the other root turns them by ~pi).
    assert abs(b1 - a1) + abs(b2 - a2) <= abs(abs(a1 - a2) - abs(b1 - b2)) * (1 + 1e-9) + 1e-12


@settings(max_examples=300, deadline=None)
@given(a1=angles, a2=angles, ratio=ratios, frac=st.floats(0.01, 0.99))
def test_sliding_cut_lands_exactly_and_keeps_rolling(a1, a2, ratio, frac):
    """Closed-form sliding correction: s = target exactly, a1 - a2 (hence xi) unchanged."""
    r1, r2 = R, R * ratio
    s = -(r1 * math.sin(a1) + r2 * math.sin(a2))
    target = math.copysign(frac * abs(s), s)
    c = law.sliding_cut(a1, a2, r1, r2, target)
    assert -(r1 * math.sin(a1 + c) + r2 * math.sin(a2 + c)) == approx(target, rel=1e-9, abs=1e-15 * R)
    assert abs(c) < math.pi / 2


def test_first_order_correction_would_miss():
    """The literature's first-order rolling shift (e/R1, -e/R2) misses xi_c at a
    finite excess; the closed form does not (guards against regressing to it)."""
    r1 = r2 = R
    rstar = R / 2
    a1, a2 = 0.05, -0.05
    xi = 2 * rstar * abs(math.sin((a1 - a2) / 2))
    xi_c = 0.2 * xi
    excess = xi - xi_c
    # First order: shift by e/(2 R*) on each side towards each other.
    f1, f2 = a1 - excess / (2 * rstar), a2 + excess / (2 * rstar)
    first_order = 2 * rstar * abs(math.sin((f1 - f2) / 2))
    b1, b2, _, _ = cut_by_angles(a1, a2, r1, r2, rstar, xi_c)
    exact = 2 * rstar * abs(math.sin((b1 - b2) / 2))
    assert abs(first_order - xi_c) > 1e-6 * xi_c
    assert exact == approx(xi_c, rel=1e-12)
