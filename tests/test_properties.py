"""Property tests (hypothesis) on every contact law, through its public jitted functions.

For two grains in a random configuration below every critical displacement:

* the force and torques the law returns are minus the finite-difference
  gradient of the energy it reports (positions and angles);
* action equals reaction: the same law seen from the other grain (the pair
  swapped) gives the opposite force;
* a rigid rotation of the whole pair rotates the force and leaves the energy
  and torques unchanged (a translation cannot change anything: the laws only
  see relative positions);
* below the critical displacements nothing is booked after the contact formed.

Each law is tested with its default parameters and with every choice that
compiles other functions or changes its geometry (``VARIANTS``): a JKR or
rough contact born in equilibrium at touch (``snap_in: dissipated``, a
normal offset of -delta_0), a neck with the grains' radii as its sliding
levers (``shear_lever: radius``).

Tolerances: central differences with step h have an error ~ h^2 U''' / 6;
with h = 1e-7 R and 1e-8 rad that is < 1e-7 of the
force scale, so 1e-5 relative to the force scale is a tight but safe bound.
"""

import importlib
import math

import attrs
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from grainsim.contact import kernel_models
from grainsim.material import Material
from grainsim.registry import registry
from grainsim.simulation import Scene

MAT = Material()
R = 0.1e-6

# Below every critical displacement: (range of centre-distance offset from rest, in R;
# largest pointer turn da, rad). Pointer angles stay within 2 da of the line of
# centres, so |s| <= (R1 + R2) 2 da with R2 <= 2R: JKR's u_t_c = 4.3e-10 m allows
# da = 5e-4, the rough contact's 9.3e-11 m (f = 0.1) da = 1e-4; the neck's u_st_c
# = 2.5e-9 m and theta_c = 0.046 rad allow 4e-3.
SAFE = {
    "jkr": (0.004, 5e-4),
    "rough": (0.002, 1e-4),
    "sinter": (0.010, 4e-3),
    "linear": (0.008, 0.3),
}
VARIANTS = {
    "jkr": ("jkr", {}),
    "jkr snap_in=dissipated": ("jkr", {"snap_in": "dissipated"}),
    "rough": ("rough", {}),
    "rough snap_in=dissipated": ("rough", {"snap_in": "dissipated"}),
    "sinter": ("sinter", {}),
    "sinter shear_lever=radius": ("sinter", {"shear_lever": "radius"}),
    "linear": ("linear", {}),
}
"""Test case -> (registered model, parameters other than the defaults)."""

BORN_AT_TOUCH = {"jkr snap_in=dissipated", "rough snap_in=dissipated"}
"""Cases whose contact forms at ri + rj rather than at rest (so that its offset is not 0)."""

MODELS = [case for case, (name, _) in VARIANTS.items() if name in registry().names("contact model")]

# Floors of the comparisons: rounding of positions (1e-16 relative) moves forces by
# ~k_n 1e-23 m = 1e-21 N and torques by ~1e-28 N m; 1e-9 of the JKR pull-off
# force F_c (and F_c R for torques and energies) sits far above that and far
# below any physical difference.
FSCALE = 1e-9 * 4.7e-8
TSCALE = FSCALE * R


def function(model, role):
    module, _, name = model.functions[role].partition(":")
    return getattr(importlib.import_module(module), name)


class Pair:
    """One contact of test case ``case`` (see VARIANTS) between grain 1 (at the origin) and grain 2."""

    def __init__(self, case, ratio, offset):
        name, changes = VARIANTS[case]
        registered = registry().get("contact model", name)
        params = attrs.evolve(registered.default_params(), **changes)
        model = kernel_models([(registered, params)], 0)[0]
        self.model = model
        r1, r2 = R, R * ratio
        scene = Scene(material=MAT, models=[(model, params)], touch=0, pos=np.zeros((2, 2)), vel=np.zeros((2, 2)),
                      radius=np.array([r1, r2]), mass=np.ones(2), reference_radius=R)
        vec, extra = model.pack(params, MAT, scene)
        self.md = (vec, np.zeros(len(model.ledger)), np.zeros(len(model.elastic_modes)), *extra)
        self.cs = np.zeros((len(model.slots), 1))
        self.r1, self.r2 = r1, r2
        rest = model.rest_distance(params, MAT, r1, r2)
        born = r1 + r2 if case in BORN_AT_TOUCH else rest
        function(model, "init")(self.md, self.cs, 0, r1, r2, born, 0)
        self.booked_at_init = self.md[1].copy()
        self.dist0 = rest * (1 + offset)
        self.force = function(model, "force")
        self.energy_fn = function(model, "energy")

    def geometry(self, x1, y1, x2, y2, phi1, phi2, a1, a2):
        """Arguments of force/energy; body pointers at angles a1 (from -x) and a2 (from +x) at phi = 0."""
        dx, dy = x1 - x2, y1 - y2
        dist = math.hypot(dx, dy)
        n1 = (math.cos(math.pi + a1 + phi1), math.sin(math.pi + a1 + phi1))
        n2 = (math.cos(a2 + phi2), math.sin(a2 + phi2))
        return (self.r1, self.r2, dist, dx / dist, dy / dist, *n1, *n2)

    def energy(self, *config):
        out = self.md[2]
        out[:] = 0.0
        self.energy_fn(self.md, self.cs, 0, *self.geometry(*config))
        return float(out.sum())

    def forces(self, *config):
        """(F on grain 1 (x, y), torque 1, torque 2) from the law."""
        g = self.geometry(*config)
        fn, ft, m1, m2, d1, d2, broken = self.force(self.md, self.cs, 0, *g)
        assert not broken and d1 == 0.0 and d2 == 0.0, "the configuration must stay below every critical value"
        ncx, ncy = g[3], g[4]
        return np.array([fn * ncx - ft * ncy, fn * ncy + ft * ncx, m1, m2])


configs = st.tuples(
    st.sampled_from(MODELS), st.floats(0.5, 2.0), st.floats(-1.0, 1.0), st.floats(-math.pi, math.pi),
    st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0),
)


def build(case):
    name, ratio, offset, direction, u1, u2, u3, u4 = case
    dr, da = SAFE[VARIANTS[name][0]]
    pair = Pair(name, ratio, offset * dr * R / (R * (1 + ratio)))
    x2, y2 = pair.dist0 * math.cos(direction + math.pi), pair.dist0 * math.sin(direction + math.pi)
    # Pointers: along the line of centres, turned by small angles.
    config = [0.0, 0.0, x2, y2, direction + u1 * da, direction + u2 * da, u3 * da, u4 * da]
    return pair, config


@settings(max_examples=200, deadline=None)
@given(configs)
def test_force_is_minus_the_energy_gradient(case):
    pair, config = build(case)
    got = pair.forces(*config)
    h = [1e-7 * R, 1e-7 * R, 0, 0, 1e-8, 1e-8]  # x1, y1, -, -, phi1, phi2
    expected = []
    for index in (0, 1, 4, 5):
        plus, minus = list(config), list(config)
        plus[index] += h[index]
        minus[index] -= h[index]
        expected.append(-(pair.energy(*plus) - pair.energy(*minus)) / (2 * h[index]))
    expected = np.array(expected)
    force_scale = max(np.hypot(*got[:2]), 1e-3 * 4.7e-8)
    torque_scale = max(abs(got[2]), abs(got[3]), force_scale * R * 1e-3)
    assert np.allclose(got[:2], expected[:2], rtol=0, atol=1e-5 * force_scale), (got, expected)
    assert np.allclose(got[2:], expected[2:], rtol=0, atol=1e-5 * torque_scale), (got, expected)
    assert np.array_equal(pair.md[1], pair.booked_at_init), "nothing may be booked below the critical values"


@settings(max_examples=100, deadline=None)
@given(configs, st.floats(-math.pi, math.pi))
def test_rigid_rotation_rotates_force_and_keeps_energy(case, angle):
    pair, config = build(case)
    e0, f0 = pair.energy(*config), pair.forces(*config)
    c, s = math.cos(angle), math.sin(angle)
    x1, y1, x2, y2, p1, p2, a1, a2 = config
    turned = [c * x1 - s * y1, s * x1 + c * y1, c * x2 - s * y2, s * x2 + c * y2, p1 + angle, p2 + angle, a1, a2]
    e1, f1 = pair.energy(*turned), pair.forces(*turned)
    assert abs(e1 - e0) <= max(1e-9 * abs(e0), TSCALE)
    fx, fy = c * f0[0] - s * f0[1], s * f0[0] + c * f0[1]
    fscale = max(1e-8 * np.hypot(*f0[:2]), FSCALE)
    assert abs(f1[0] - fx) < fscale and abs(f1[1] - fy) < fscale
    tscale = max(1e-8 * abs(f0[2]), 1e-8 * abs(f0[3]), TSCALE)
    assert abs(f1[2] - f0[2]) < tscale and abs(f1[3] - f0[3]) < tscale


@settings(max_examples=100, deadline=None)
@given(configs)
def test_action_equals_reaction(case):
    """Swapping the two grains gives the opposite force on the other grain, and
    the torques swap: the kernel applies +F to i and -F to j, so the law must
    not depend on which grain it calls 1."""
    name, ratio, *_ = case
    pair, config = build(case)
    f = pair.forces(*config)
    swapped = Pair(name, 1.0 / ratio, 0.0)
    swapped.r1, swapped.r2 = pair.r2, pair.r1
    swapped.cs[:] = pair.cs
    x1, y1, x2, y2, p1, p2, a1, a2 = config
    # The same world pointers: slot 1 measures its angle from -x, slot 2 from +x.
    g = swapped.forces(x2, y2, x1, y1, p2, p1, a2 - math.pi, a1 + math.pi)
    fscale = max(1e-9 * np.hypot(*f[:2]), FSCALE)
    assert np.allclose(g[:2], -f[:2], rtol=0, atol=fscale)
    tscale = max(1e-9 * abs(f[2]), 1e-9 * abs(f[3]), TSCALE)
    assert abs(g[2] - f[3]) < tscale and abs(g[3] - f[2]) < tscale


def test_every_shipped_model_is_covered():
    """A new built-in model must get a SAFE range here (and so these tests)."""
    assert {"jkr", "sinter", "rough", "linear"} <= {VARIANTS[case][0] for case in MODELS}
    assert set(SAFE) >= {VARIANTS[case][0] for case in MODELS}


STEADY = [name for name in MODELS if registry().get("contact model", VARIANTS[name][0]).has("steady_force")]


@settings(max_examples=150, deadline=None)
@given(configs.filter(lambda case: case[0] in STEADY))
def test_steady_force_is_force(case):
    """Below every critical value the vectorised steady path handles the contact and
    returns what ``force`` does, and the new value of its steady slot. ``force``
    runs first (solving the JKR root to 1e-13 from the formation state), then
    the steady path from there: forces and torques agree to 1e-12 of their
    scale, floored at the rounding level FSCALE, TSCALE."""
    pair, config = build(case)
    model = pair.model
    steady = function(model, "steady_force")
    f = pair.forces(*config)
    g = pair.geometry(*config)
    before = pair.cs.copy()
    results = steady(pair.md, pair.cs, 0, *g)
    fn, ft, m1, m2, handled, value, *cut = results
    assert handled
    assert np.array_equal(pair.cs, before), "steady_force must not write the state"
    if model.has("steady_plain"):
        # The common path of the steady pass: the same numbers, bit for bit.
        assert function(model, "steady_plain")(pair.md, pair.cs, 0, *g) == results
    if model.has("steady_cut_due"):
        assert not function(model, "steady_cut_due")(pair.md, pair.cs, 0, *g), "no cut is due below xi_c"
    if model.steady_cut is not None:
        rolls, *pointers, loss = cut
        assert not rolls and tuple(pointers) == g[5:] and loss == 0.0
    ncx, ncy = g[3], g[4]
    fscale = max(1e-12 * np.hypot(*f[:2]), FSCALE)
    assert abs(fn * ncx - ft * ncy - f[0]) < fscale and abs(fn * ncy + ft * ncx - f[1]) < fscale
    tscale = max(1e-12 * abs(f[2]), 1e-12 * abs(f[3]), TSCALE)
    assert abs(m1 - f[2]) < tscale and abs(m2 - f[3]) < tscale
    if model.steady_slot is not None:
        slot = model.slots.index(model.steady_slot)
        assert value == pytest.approx(pair.cs[slot, 0], rel=1e-13, abs=0)


CUTTING = [name for name in STEADY if registry().get("contact model", VARIANTS[name][0]).steady_cut is not None]


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(CUTTING), st.floats(0.9, 1.1), st.floats(-1.0, 1.0), st.floats(-math.pi, math.pi),
       st.floats(0.005, 0.03), st.floats(-1.0, 1.0))
def test_steady_cut_is_force(name, ratio, offset, direction, roll, slip):
    """Past the rolling limit (the grains rolled on each other by 2 roll rad, slipped
    by at most a third of u_t_c) the steady path cuts the spring itself, as ``force``
    does: the same forces and torques (1e-12 of their scale), the pointers ``force``
    turns to (1e-12 rad), the same energy booked (1e-12). As in the test above,
    ``force`` solves the root first (with the pointers aligned)."""
    dr, _ = SAFE[VARIANTS[name][0]]
    pair = Pair(name, ratio, offset * dr * R / (R * (1 + ratio)))
    model = pair.model
    x2, y2 = pair.dist0 * math.cos(direction + math.pi), pair.dist0 * math.sin(direction + math.pi)
    u_c = pair.cs[model.slots.index("u_t_c"), 0]
    # a1 = -a2 = roll: |xi| = 2 R* sin(roll) > xi_c; s = -(R1 - R2) sin(roll) + the slip.
    a1 = roll + slip * u_c / (3 * (pair.r1 + pair.r2))
    config = [0.0, 0.0, x2, y2, direction, direction, a1, -roll]
    g = pair.geometry(*config)
    assume(abs(-(pair.r1 * math.sin(a1) - pair.r2 * math.sin(roll))) < 0.9 * u_c)
    pair.forces(*config[:6], 0.0, 0.0)  # the root at this distance, as a previous step leaves it
    fn, ft, m1, m2, handled, value, rolls, n1x, n1y, n2x, n2y, loss = function(model, "steady_force")(
        pair.md, pair.cs, 0, *g)
    assert handled and rolls
    if model.has("steady_plain"):
        assert not function(model, "steady_plain")(pair.md, pair.cs, 0, *g)[4], "steady_plain must decline a cut"
    if model.has("steady_cut_due"):
        assert function(model, "steady_cut_due")(pair.md, pair.cs, 0, *g), "the cut must be due"
    entry = [e.name for e in model.ledger].index(model.steady_cut)
    booked = pair.md[1][entry]
    f = pair.force(pair.md, pair.cs, 0, *g)
    assert not f[6]
    ncx, ncy = g[3], g[4]
    fscale = max(1e-12 * np.hypot(f[0], f[1]), FSCALE)
    assert abs(fn * ncx - ft * ncy - (f[0] * ncx - f[1] * ncy)) < fscale
    assert abs(fn * ncy + ft * ncx - (f[0] * ncy + f[1] * ncx)) < fscale
    tscale = max(1e-12 * abs(f[2]), 1e-12 * abs(f[3]), TSCALE)
    assert abs(m1 - f[2]) < tscale and abs(m2 - f[3]) < tscale
    for (x, y), dth, (gx, gy) in (((n1x, n1y), f[4], g[5:7]), ((n2x, n2y), f[5], g[7:9])):
        assert abs(x - (math.cos(dth) * gx - math.sin(dth) * gy)) < 1e-12
        assert abs(y - (math.sin(dth) * gx + math.cos(dth) * gy)) < 1e-12
    assert loss == pytest.approx(pair.md[1][entry] - booked, rel=1e-12)


@pytest.mark.parametrize("name", STEADY)
@pytest.mark.parametrize("past", ["stretch", "turn"])
def test_steady_force_declines_breaks_and_cuts(name, past):
    """Past a critical value (a break in stretch, a cut or a break when the pointers
    turn) the steady path says it cannot handle the contact, and books nothing."""
    pair = Pair(name, 1.0, 0.0)
    steady = function(pair.model, "steady_force")
    stretch, turn = (0.5, 0.0) if past == "stretch" else (0.0, 0.5)
    dist = pair.dist0 * (1 + stretch)
    config = [0.0, 0.0, -dist, 0.0, 0.0, 0.0, turn, turn]
    booked = pair.md[1].copy()
    handled = steady(pair.md, pair.cs, 0, *pair.geometry(*config))[4]
    assert not handled
    assert np.array_equal(pair.md[1], booked)
