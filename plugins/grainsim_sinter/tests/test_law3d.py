"""The 3D sintered neck (grainsim_sinter.law3d) against closed forms, its own energy, and the 3D kernel.

Most tests call the jitted law on hand-built pairs (world-frame pointers made here, as in
plugins/grainsim_jkr/tests/test_law3d.py); the last ones run the 3D kernel on a pair. Default
ice, R0 = 0.1 um, beta = 0.7, shrinkage "source": the grains carry R' = 0.91 R0, the neck
rests at 2 R0. k_tw = pi a^4 G / (2 d) = k_st a^2 / 2 = 1.17e-12 N m / rad, its critical
angle phi_c = sqrt(2 pi a^2 gamma / k_tw) = 0.0512 rad.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from grainsim.simulation import Scene, Simulation
from grainsim.testing import approx, momenta
from grainsim.testing import floats as tup
from grainsim.testing import assert_minus_gradient
from grainsim.testing import rotation_matrix as turn
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams
from grainsim_sinter import law, law3d
from grainsim_sinter.model import MODEL, SinterParams, pack, twisting_stiffness
from grainsim_sinter.tests.test_law import C, E_NECK, L_REST, MAT, PARAMS, R0, RP  # the 2D tests' neck

RECORD = MODEL.in_dimensions(3)
K_TW = twisting_stiffness(PARAMS, MAT, R0)
PHI_C = math.sqrt(2.0 * E_NECK / K_TW)
X, Y, Z = np.eye(3)


def new_neck(ri=RP, rj=RP, params=PARAMS):
    """(md, cs) of one neck made at 2 R0."""
    vec, _ = pack(params, MAT, SimpleNamespace(reference_radius=R0))
    md = (vec, np.zeros(len(RECORD.ledger)), np.zeros(len(RECORD.elastic_modes)))
    cs = np.zeros((len(RECORD.slots), 1))
    law3d.init(md, cs, 0, ri, rj, L_REST, 0)
    return md, cs


class Pair:
    """Grain i at x[0], grain j at x[1], rotation matrices ``rot``; the neck made along ``nc``."""

    def __init__(self, nc=X, t=Y, r=(RP, RP), params=PARAMS):
        nc = np.asarray(nc, float) / np.linalg.norm(nc)
        self.r = r
        self.md, self.cs = new_neck(*r, params=params)
        self.body = [-nc, nc, np.asarray(t, float), np.asarray(t, float)]
        self.x = [L_REST * nc, np.zeros(3)]
        self.rot = [np.eye(3), np.eye(3)]
        self.force_fn, self.energy_fn = ((law3d.force_radius, law3d.energy_radius) if params.shear_lever == "radius"
                                         else (law3d.force, law3d.energy))

    def geometry(self):
        d = self.x[0] - self.x[1]
        dist = float(np.linalg.norm(d))
        n1, n2, t1, t2 = (self.rot[g] @ b for g, b in zip((0, 1, 0, 1), self.body))
        return dist, tup(d / dist), tup(n1), tup(n2), tup(t1), tup(t2)

    def energies(self):
        self.md[2][:] = 0.0
        self.energy_fn(self.md, self.cs, 0, *self.r, *self.geometry())
        return self.md[2].copy()

    def energy(self):
        return float(self.energies().sum())

    def force(self):
        return self.force_fn(self.md, self.cs, 0, *self.r, *self.geometry())


def loaded_pair(seed, params=PARAMS):
    """A neck along a random direction with unequal grains, every mode loaded to 5-40 % of its
    critical value by a stretch, a sideways shift and small turns of both grains."""
    rng = np.random.default_rng(seed)
    nc = rng.normal(size=3)
    nc /= np.linalg.norm(nc)
    t = np.cross(nc, rng.normal(size=3))
    pair = Pair(nc, t / np.linalg.norm(t), r=(RP, RP * (1.0 + 0.3 * seed)), params=params)
    pair.x[0] = pair.x[0] + 0.2 * C["u_ss_c"] * nc + 0.2 * C["u_st_c"] * np.cross(nc, t / np.linalg.norm(t))
    # Tilts about two axes across nc (so that they cannot cancel), and a twist of grain i.
    pair.rot = [turn(np.cross(nc, t), 0.3 * C["theta_c"]) @ turn(nc, 0.3 * PHI_C), turn(t, 0.15 * C["theta_c"])]
    return pair


def test_constants():
    """k_tw = pi a^4 G / (2 d) with the 2D springs' d (the closed form of the docs), stored by init;
    k_tw / k_sr = 2 G / E (polar against diametral moment of the same disk); the 3D record adds
    the twisting slot, ledger entries, elastic mode and period, and keeps site_halfwidth."""
    a, d = C["a"], C["d"]
    assert K_TW == approx(math.pi * a**4 * MAT.G / (2 * d), rel=1e-12)
    assert K_TW / C["k_sr"] == approx(2 * MAT.G / MAT.E, rel=1e-12)
    md, cs = new_neck()
    assert cs[law3d.KTW, 0] == approx(K_TW, rel=1e-12)
    assert cs[law.L0, 0] == L_REST
    names = [e.name for e in RECORD.ledger]
    assert names[law3d.L_BREAK_TWIST] == "break_sintered_twisting"
    assert names[law3d.L_N_TWIST] == "necks_broken_twisting"
    assert RECORD.elastic_modes[law3d.E_TWISTING] == "twisting"
    assert RECORD.slots[law3d.KTW] == "k_tw"
    assert RECORD.functions["site_halfwidth"] == "grainsim_sinter.law:site_halfwidth"
    inertia = 0.4 * MAT.grain_mass(R0) * R0**2
    periods = RECORD.periods(PARAMS, MAT, R0, MAT.grain_mass(R0), inertia)
    assert periods["sinter twisting"] == approx(2 * math.pi / math.sqrt(2 * K_TW / inertia), rel=1e-12)
    assert min(periods, key=periods.get) != "sinter twisting"  # torsion does not set dt


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("lever", ["mid_plane", "radius"])
def test_forces_and_torques_are_minus_the_energy_gradient(seed, lever):
    """Central differences of the stored energy in the position of grain i (steps 1e-3 u_ss,c) and
    the orientations of both grains (1e-6 rad), against the law's force and torques. U is smooth
    (its terms are quadratic in smooth displacements), so the differences are exact to
    O(h^2) ~ 1e-8 relative; tolerance 1e-6 of the largest component."""
    pair = loaded_pair(seed, SinterParams(shear_lever=lever))
    e = pair.energies()
    assert np.all(e > 0.002 * E_NECK) and np.all(e < E_NECK), e  # every mode loaded, none broken
    assert_minus_gradient(pair, 1e-3 * C["u_ss_c"], 1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_energy_is_rotation_invariant_and_torques_balance(seed):
    """Everything turned together (positions, grains, the neck's direction): the same energy in
    each mode (1e-12 of the total: rounding); and m1 + m2 + dist nc x f = 0 (1e-12 of the
    largest term), so one neck conserves angular momentum."""
    pair = loaded_pair(seed)
    before = pair.energies()
    f, m1, m2, *_ = pair.force()
    dist, nc, *_ = pair.geometry()
    total = np.add(m1, m2) + dist * np.cross(nc, f)
    assert np.abs(total).max() < 1e-12 * max(np.abs(m1).max(), np.abs(m2).max(), dist * np.abs(f).max())
    q = turn(np.random.default_rng(seed + 10).normal(size=3), 2.0)
    pair.x = [q @ x for x in pair.x]
    pair.rot = [q @ r for r in pair.rot]
    assert np.abs(pair.energies() - before).max() < 1e-12 * before.sum()


def stretch(pair, u):
    pair.x[0] = (L_REST + u) * X


def shear(axis):
    """Grain i on the circle of radius L0 about j, tilted about ``axis`` (pointers fixed): a pure
    shear of |zeta| = L0 sin(alpha), no stretch, bend or twist."""
    def apply(pair, amount):
        pair.x[0] = L_REST * turn(axis, math.asin(amount / L_REST)) @ X
    return apply


def bend(axis):
    """Grain i turned by +theta/2, grain j by -theta/2 about ``axis`` (perpendicular to nc): for
    equal grains a pure bend by theta (the shear of the two turns cancels)."""
    def apply(pair, amount):
        pair.rot = [turn(axis, 0.5 * amount), turn(axis, -0.5 * amount)]
    return apply


def twist(pair, amount):
    pair.rot = [turn(X, amount), np.eye(3)]


# (name, how, critical value, stiffness, elastic mode, break channel, count)
MODES = [
    ("stretch", stretch, C["u_ss_c"], C["k_ss"], law.E_STRETCHING, law.L_BREAK_STRETCH, law.L_N_STRETCH),
    ("compress", lambda p, u: stretch(p, -u), C["u_ss_c"], C["k_ss"], law.E_STRETCHING, law.L_BREAK_STRETCH,
     law.L_N_STRETCH),
    ("shear y", shear(Z), C["u_st_c"], C["k_st"], law.E_SLIDING, law.L_BREAK_SLIDE, law.L_N_SLIDE),
    ("shear z", shear(Y), C["u_st_c"], C["k_st"], law.E_SLIDING, law.L_BREAK_SLIDE, law.L_N_SLIDE),
    ("bend y", bend(Y), C["theta_c"], C["k_sr"], law.E_ROLLING, law.L_BREAK_ROLL, law.L_N_ROLL),
    ("bend z", bend(Z), C["theta_c"], C["k_sr"], law.E_ROLLING, law.L_BREAK_ROLL, law.L_N_ROLL),
    ("twist", twist, PHI_C, K_TW, law3d.E_TWISTING, law3d.L_BREAK_TWIST, law3d.L_N_TWIST),
]


@pytest.mark.parametrize("name, how, critical, k, mode, channel, count", MODES, ids=[m[0] for m in MODES])
def test_each_mode_stores_its_closed_form(name, how, critical, k, mode, channel, count):
    """At half the critical value the mode alone holds 1/2 k u^2 (1e-9: the path's construction
    is exact to rounding; shear by the arc's asin), every other mode below 1e-18 of it."""
    pair = Pair()
    how(pair, 0.5 * critical)
    e = pair.energies()
    assert e[mode] == approx(0.5 * k * (0.5 * critical) ** 2, rel=1e-9)
    assert np.delete(e, mode).max() <= 1e-18 * e[mode]


@pytest.mark.parametrize("name, how, critical, k, mode, channel, count", MODES, ids=[m[0] for m in MODES])
def test_each_mode_breaks_at_its_critical_value(name, how, critical, k, mode, channel, count):
    """1/2 k u^2 = pi a^2 gamma: at (1 - 1e-6) of the critical value the neck holds, with no
    booking; at (1 + 1e-6) it breaks (no force), the whole stored energy, 1/2 k u^2 = (1 + 2e-6)
    pi a^2 gamma, goes to the mode's channel (1e-9) and its count is 1, nothing else booked."""
    pair = Pair()
    how(pair, (1 - 1e-6) * critical)
    *_, broken = pair.force()
    assert not broken and not pair.md[1].any()
    how(pair, (1 + 1e-6) * critical)
    stored = pair.energy()
    f, m1, m2, cut, *_, broken = pair.force()
    assert broken and not cut and f == m1 == m2 == (0.0, 0.0, 0.0)
    assert pair.md[1][channel] == approx(stored, rel=1e-12)
    assert stored == approx(E_NECK * (1 + 1e-6) ** 2, rel=1e-9)
    assert pair.md[1][count] == 1.0
    assert np.count_nonzero(pair.md[1]) == 2


def test_a_break_books_every_mode_to_the_largest():
    """Two modes past critical together: all four energies go to the larger one's channel."""
    pair = Pair()
    bend(Y)(pair, 1.2 * C["theta_c"])
    pair.rot[0] = turn(X, 1.1 * PHI_C) @ pair.rot[0]
    stored = pair.energies()
    assert stored[law.E_ROLLING] > stored[law3d.E_TWISTING] > E_NECK
    *_, broken = pair.force()
    assert broken
    assert pair.md[1][law.L_BREAK_ROLL] == approx(stored.sum(), rel=1e-12)
    assert pair.md[1][law.L_N_ROLL] == 1.0 and pair.md[1][law3d.L_N_TWIST] == 0.0


def test_shear_lever_radius_is_the_3d_law_with_the_radii():
    """``shear_lever: radius``: a tangential translation D shears the neck by (R'/R0) D, as in 2D."""
    for params, factor in ((PARAMS, 1.0), (SinterParams(shear_lever="radius"), RP / R0)):
        pair = Pair(params=params)
        pair.x[0] = L_REST * X + 1e-10 * Y
        e = pair.energies()
        dist = math.hypot(L_REST, 1e-10)
        assert e[law.E_SLIDING] == approx(0.5 * C["k_st"] * (factor * 1e-10 * L_REST / dist) ** 2, rel=1e-9)


def test_a_3d_scene_compiles_the_lever_it_names():
    """``shear_lever`` in a 3D config: the kernel's records name the 3D laws of that lever."""
    from grainsim.config import load_config
    from grainsim.contact import kernel_models
    from grainsim.scenes import scene_models

    for lever, suffix in (("mid_plane", ""), ("radius", "_radius")):
        config = load_config({"scene": "pair", "pair": {"dimensions": 3}, "sinter": {"shear_lever": lever}})
        models, touch, bond = scene_models(config)
        record = kernel_models(models, touch)[bond]
        assert record.functions["force"] == f"grainsim_sinter.law3d:force{suffix}"
        assert record.functions["energy"] == f"grainsim_sinter.law3d:energy{suffix}"
        assert record.functions["init"] == "grainsim_sinter.law3d:init"


# --- through the 3D kernel ----------------------------------------------------------------


def pair_scene(seed, speed, spin):
    """Two grains and one neck along a random direction, random velocities (zero total momentum)
    and spins, the pair off the origin (so that the orbital angular momentum is not zero)."""
    rng = np.random.default_rng(seed)
    nc = rng.normal(size=3)
    nc /= np.linalg.norm(nc)
    vel = rng.normal(0.0, speed, (2, 3))
    vel -= vel.mean(axis=0)
    quat = rng.normal(size=(2, 4))
    return Scene(
        material=MAT, models=[(JKR, JKRParams()), (MODEL, PARAMS)], touch=0,
        pos=np.array([L_REST * nc, np.zeros(3)]) + 3 * R0, vel=vel, phi=quat / np.linalg.norm(quat, axis=1)[:, None],
        omega=rng.normal(0.0, spin, (2, 3)), radius=np.full(2, RP), mass=np.full(2, MAT.grain_mass(R0)),
        pairs=np.array([[0, 1]]), pair_models=np.array([1]), reference_radius=R0,
    )


def test_momenta_conserved_through_a_break():
    """A neck pulled, sheared, bent and twisted until it breaks, then the grains fly on (and may
    touch again): linear and angular momentum to rounding, 1e-12 of their scales."""
    sim = Simulation(pair_scene(3, 60.0, 4e8), 2e-12, 0.2 * R0)
    p0, l0 = momenta(sim.state)
    sim.advance(4000)
    counts = sim.books()["counts"]
    assert sum(counts[f"necks_broken_{m}"] for m in ("rolling", "sliding", "stretching", "twisting")) == 1
    p1, l1 = momenta(sim.state)
    s = sim.scene
    pscale = float(np.sum(s.mass * np.linalg.norm(s.vel, axis=1)))
    lscale = pscale * 5 * R0 + float(np.sum(sim.state.inertia * np.linalg.norm(s.omega, axis=1)))
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale


def worst_error(dt, duration=3.2e-9, samples=50):
    sim = Simulation(pair_scene(1, 5.0, 1.5e8), dt, 0.2 * R0)
    worst = 0.0
    for _ in range(samples):
        sim.advance(int(round(duration / dt)) // samples)
        books = sim.books()
        worst = max(worst, books["balance_error"])
    assert sum(books["counts"].values()) == 0  # the neck held
    assert min(books["elastic"][f"sinter.{m}"] for m in RECORD.elastic_modes) > 0
    return worst


def test_energy_books_close_as_dt_squared():
    """A neck oscillating in all four modes, short of a break: halving dt (8, 4 ps) divides the worst
    balance error over 3.2 ns by 4 (3.3-4.7, as the 2D neck's test: the sampled maximum of an
    oscillating error is not exactly its peak), and it is below 1e-2 at 4 ps."""
    coarse, fine = worst_error(8e-12), worst_error(4e-12)
    assert fine < 1e-2
    assert 3.3 < coarse / fine < 4.7, (coarse, fine)


def test_planar_3d_pair_is_the_2d_pair():
    """A neck in the z = 0 plane, pulled apart obliquely and spun about z until it breaks in shear: the 3D
    kernel and law give the 2D run. In the plane zeta = s t, theta = theta z and phi = 0 exactly,
    so the two laws are one energy; they differ in rounding only (the 2D kernel's small-angle
    series against atan2). Measured 1e-14 of the scales after 3000 steps; tolerances: positions
    1e-12 R, velocities and spins 1e-12 of their scales, the break in the same mode (shear) with
    the same energy (1e-10), nothing in torsion."""
    from grainsim.config import load_config
    from grainsim.scenes import SCENES

    sims = {}
    for dims in (2, 3):
        config = load_config({"scene": "pair", "pair": {"dimensions": dims, "velocity": -5.0, "offset": 0.2,
                                                        "spin": 8e8}, "sinter": {}, "run": {"dt": 2e-12}})
        sims[dims] = Simulation(SCENES["pair"].build(config), 2e-12, 0.2 * R0)
        sims[dims].advance(3000)
    two, three = sims[2].state, sims[3].state
    books2, books3 = sims[2].books(), sims[3].books()
    broken = {k: v for k, v in books2["counts"].items() if v}
    assert broken == {"necks_broken_sliding": 1}
    assert {k: v for k, v in books3["counts"].items() if v} == broken
    assert np.abs(three.pos[:, :2] - two.pos).max() < 1e-12 * R0
    assert np.abs(three.pos[:, 2]).max() == 0.0
    assert np.abs(three.vel[:, :2] - two.vel).max() < 1e-12 * 5.0
    assert np.abs(three.omega[:, 2] - two.omega).max() < 1e-12 * 8e8
    for channel, value in books2["dissipated"].items():
        assert books3["dissipated"][channel] == pytest.approx(value, rel=1e-10, abs=1e-12 * books2["total"])
    assert books3["dissipated"]["break_sintered_twisting"] == 0.0
