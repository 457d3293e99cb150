"""The rough contact's 3D law: caps, claims, the reduced adhesion, forces from the energy.

Called directly on hand-built data tuples (no kernel), as test_law.py does in 2D.
Default ice, R = 0.1 um, f = 0.1.
"""

import math

import numpy as np
import pytest

from grainsim.material import Material
from grainsim.testing import approx
from grainsim_jkr import law as jkr_law
from grainsim_jkr import law3d as jkr_law3d
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams, jkr_constants
from grainsim_jkr.tests.test_law3d import Pair, assert_minus_gradient_jkr, normal_force, turn
from grainsim_rough import law3d
from grainsim_rough.model import MODEL, RoughParams, check_extras, pack

MAT = Material()
R = 0.1e-6
F = 0.1
ROUGH3 = MODEL.in_dimensions(3)


class _Scene:
    """The parts of a 3D Scene that pack reads."""

    dimensions = 3

    def __init__(self, n=2):
        self.radius = np.full(n, R)
        self.adhesion_scale = 1.0
        self.models = [(JKR, JKRParams())]
        self.touch = 0
        self.pairs = np.zeros((0, 2), dtype=np.int64)
        self.pair_models = np.zeros(0, dtype=np.int64)


def new_md(params=RoughParams(), n=2):
    vec, extra = pack(params, MAT, _Scene(n))
    return (vec, np.zeros(len(ROUGH3.ledger)), np.zeros(len(ROUGH3.elastic_modes)), *extra)


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def tup(v):
    return tuple(float(x) for x in v)


def test_3d_record_keeps_the_jkr_layout_and_its_ledger_order():
    """The 3D law writes the JKR entries and twisting_friction at the 3D JKR law's indices, the
    site counts after them; slots and modes are the 3D JKR law's."""
    names = [e.name for e in ROUGH3.ledger]
    jkr3 = [e.name for e in JKR.in_dimensions(3).ledger]
    assert names[: len(jkr3)] == jkr3
    assert names[law3d.L_SITES] == "rough_sites" and names[law3d.L_SITES_DROPPED] == "rough_sites_dropped"
    assert ROUGH3.slots == JKR.in_dimensions(3).slots
    assert ROUGH3.elastic_modes == JKR.in_dimensions(3).elastic_modes
    md = new_md(RoughParams(max_sites=5), n=7)
    assert md[3].shape == (7, 5, 4) and md[4].shape == (7,) and md[4].dtype == np.int64


HW = math.asin(0.7)
EPS = 1e-9  # rad: far above the round-off of the angle (~1e-16), far below any cap's width


def edge_points(centre, hw, rng, count=6):
    """Unit vectors at angle hw from ``centre``, towards random directions around it."""
    out = []
    for _ in range(count):
        axis = unit(np.cross(centre, rng.normal(size=3)))
        out.append(turn(axis, hw) @ centre)
    return out


@pytest.mark.parametrize("seed", range(3))
def test_claim_inside_and_just_outside_a_cap(seed):
    """A contact point at hw - EPS from a cap's centre is claimed, one at hw + EPS is not, around
    the whole rim and on either grain (tags 1, 2, 3 as in 2D); caps at random directions."""
    rng = np.random.default_rng(seed)
    md = new_md()
    ci = unit(rng.normal(size=3))
    cj = turn(np.cross(ci, rng.normal(size=3)), 2.0) @ ci  # 2 rad from ci: each outside the other's cap
    law3d.on_break(md, 0, 1, tup(ci), tup(cj), HW)
    far_i, far_j = tup(-ci), tup(-cj)
    for inside, outside in zip(edge_points(ci, HW - EPS, rng), edge_points(ci, HW + EPS, rng)):
        assert law3d.claim(md, 0, 1, tup(inside), far_j) == 1
        assert law3d.claim(md, 0, 1, tup(outside), far_j) == 0
    for inside, outside in zip(edge_points(cj, HW - EPS, rng), edge_points(cj, HW + EPS, rng)):
        assert law3d.claim(md, 0, 1, far_i, tup(inside)) == 2
        assert law3d.claim(md, 0, 1, far_i, tup(outside)) == 0
        assert law3d.claim(md, 0, 1, tup(edge_points(ci, HW - EPS, rng, 1)[0]), tup(inside)) == 3
    assert law3d.claim(md, 0, 1, tup(ci), tup(cj)) == 3
    assert law3d.claim(md, 0, 1, far_i, far_j) == 0
    # The grain index matters: with i and j swapped, grain 1's cap is asked about.
    assert law3d.claim(md, 1, 0, tup(ci), far_i) == 0
    assert law3d.claim(md, 1, 0, tup(cj), far_i) == 1


def test_claim_at_tiny_and_wide_caps():
    """The angle is exact at every size (atan2 of |u x c| and u . c): a cap of 1e-6 rad and one
    of 3 rad each claim at their half-width - 1e-12 relative and refuse at + 1e-12 relative."""
    rng = np.random.default_rng(7)
    for hw in (1e-6, 3.0):
        md = new_md()
        c = unit(rng.normal(size=3))
        law3d.on_break(md, 0, 1, tup(c), tup(-c), hw)
        for inside, outside in zip(edge_points(c, hw * (1 - 1e-9), rng), edge_points(c, hw * (1 + 1e-9), rng)):
            assert law3d.claim(md, 0, 1, tup(inside), tup(c)) & 1
            assert not law3d.claim(md, 0, 1, tup(outside), tup(c)) & 1


def test_on_break_records_caps_and_a_full_list_drops():
    md = new_md(RoughParams(max_sites=2), n=3)
    a, b = unit([1.0, 2.0, -2.0]), unit([0.0, -1.0, 0.5])
    law3d.on_break(md, 2, 0, tup(a), tup(b), HW)
    assert md[4].tolist() == [1, 0, 1]
    np.testing.assert_array_equal(md[3][2, 0], [*a, HW])
    np.testing.assert_array_equal(md[3][0, 0], [*b, HW])
    assert md[1][law3d.L_SITES] == 2.0
    law3d.on_break(md, 2, 0, tup(b), tup(a), 0.1)
    law3d.on_break(md, 2, 0, tup(b), tup(a), 0.1)
    assert md[4].tolist() == [2, 0, 2]
    assert md[1][law3d.L_SITES] == 4.0 and md[1][law3d.L_SITES_DROPPED] == 2.0
    assert md[1][jkr_law3d.L_TWIST] == 0.0  # the counts do not land on the twisting channel


def rough_contact(tag, dist=None):
    """(md, cs) of one fresh rough 3D contact between grains of radius R with ``tag``."""
    md = new_md()
    cs = np.zeros((len(ROUGH3.slots), 1))
    c = jkr_constants(JKRParams(), MAT, R, rstar=adhesive(tag))
    law3d.init(md, cs, 0, R, R, 2 * R - c["delta_0"] if dist is None else dist, tag)
    return md, cs


def adhesive(tag):
    """The closed-form adhesive R*: f R / 2 on both sides, f R / (1 + f) on one, R / 2 on none."""
    return {0: R / 2, 1: F * R / (1 + F), 2: F * R / (1 + F), 3: F * R / 2}[tag]


@pytest.mark.parametrize("tag", [1, 2, 3])
def test_pull_off_force_is_the_reduced_adhesion(tag):
    """Pulling quasi-statically from delta_0 along a tilted nc: the largest pull is F_c = 3 pi gamma R*'
    with R*' = f R / 2 (both sides rough) or f R / (1 + f) (one side), to 1e-6 (the 4e4-point grid,
    as for the 3D JKR law); the contact breaks past -delta_c of that R*' and books its E_break."""
    md, cs = rough_contact(tag)
    c = jkr_constants(JKRParams(), MAT, R, rstar=adhesive(tag))
    assert cs[jkr_law.RSTAR, 0] == approx(R / 2, rel=1e-15)  # the pointer geometry keeps the true R*
    assert cs[jkr_law3d.KTW, 0] == approx(jkr_law3d.TWIST_FACTOR * MAT.G * c["a0"] ** 3, rel=1e-12)
    deltas = np.linspace(c["delta_0"], -c["delta_c"] * (1 - 1e-9), 40001)
    forces = []
    for delta in deltas:
        fn, broken = normal_force(md, cs, delta)
        assert not broken
        forces.append(fn)
    assert min(forces) == approx(-3.0 * math.pi * MAT.gamma * adhesive(tag), rel=1e-6)
    assert min(forces) == approx(-c["F_c"], rel=1e-6)
    fn, broken = normal_force(md, cs, -c["delta_c"] * (1 + 1e-9))
    assert broken and fn == 0.0
    assert md[1][jkr_law.L_BREAK] == approx(c["E_break"], rel=1e-9)
    assert md[1][jkr_law.L_FORMED] == 1.0


@pytest.mark.parametrize("seed, tag", [(0, 3), (1, 1), (2, 2)])
def test_forces_and_torques_are_minus_the_energy_gradient(seed, tag):
    """The 3D JKR law on a rough contact's constants: central differences of the stored energy in
    the position and the orientations against the force and torques, as for the 3D JKR law (steps
    1e-4 of each scale, O(h^2) ~ 1e-8; tolerance 1e-5 of the largest component). Tilts of 3e-4
    keep the rough contact's shorter sliding spring (u_t_c from its a0) uncut."""
    pair = Pair(np.random.default_rng(seed), tilt=3e-4)
    pair.md, pair.cs = rough_contact(tag)
    assert_minus_gradient_jkr(pair)
    # Every spring loaded: the check covers rolling, sliding and twisting.
    assert np.all(pair.md[2] > 0.0) and pair.md[2].size == 4


def test_check_extras_for_3d_caps():
    """What a 3D checkpoint's caps must be: counts within the table, finite values, recorded
    centres unit vectors (to 1e-9) and half-widths in [0, pi]; unrecorded rows are not read."""
    params = RoughParams(max_sites=3)
    caps, ncaps = np.zeros((2, 3, 4)), np.array([1, 0])
    caps[0, 0] = [0.6, 0.0, 0.8, 0.2]
    caps[1, 2] = [5.0, 5.0, 5.0, 9.0]  # not recorded (ncaps[1] = 0): ignored
    assert check_extras(params, [caps, ncaps]) == []
    for change, message in (
        (lambda c, n: n.__setitem__(0, 4), "site counts out of range"),
        (lambda c, n: c.__setitem__((0, 0, 0), 0.61), "not unit vectors"),
        (lambda c, n: c.__setitem__((0, 0, 3), 3.5), "half-widths outside"),
        (lambda c, n: c.__setitem__((0, 0, 3), -0.1), "half-widths outside"),
        (lambda c, n: c.__setitem__((1, 1, 1), np.nan), "non-finite caps"),
    ):
        c, n = caps.copy(), ncaps.copy()
        change(c, n)
        problems = check_extras(params, [c, n])
        assert any(message in p for p in problems), (message, problems)
