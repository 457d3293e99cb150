"""The rough contact's law: sites, claims and the JKR adhesion through f R.

Called directly on hand-built data tuples (no kernel). Default ice, R = 0.1 um,
f = 0.1.
"""

import math

import numpy as np
import pytest

from grainsim.material import Material
from grainsim.state import SPHERE
from grainsim_jkr import law as jkr_law
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams, jkr_constants
from grainsim_rough import law
from grainsim_rough.model import MODEL, RoughParams, jkr_params, pack, rough_constants
from grainsim.testing import approx



MAT = Material()
R = 0.1e-6
F = 0.1


class _Scene:
    """The parts of a Scene that pack reads."""

    def __init__(self, n=2, models=None, touch=0, pairs=(), pair_models=()):
        self.radius = np.full(n, R)
        self.adhesion_scale = 1.0
        self.models = models or [(JKR, JKRParams())]
        self.touch = touch
        self.pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        self.pair_models = np.asarray(pair_models, dtype=np.int64)
        self.reference_radius = R


def new_md(params=RoughParams(), scene=None):
    vec, extra = pack(params, MAT, scene or _Scene())
    return (vec, np.zeros(len(MODEL.ledger)), np.zeros(len(MODEL.elastic_modes)), *extra)


# --- sites and claims ----------------------------------------------------------


def test_pack_allocates_the_site_arrays_and_keeps_the_jkr_layout():
    md = new_md(RoughParams(max_sites=5), _Scene(n=7))
    assert md[3].shape == (7, 5, 2) and md[3].dtype == np.float64
    assert md[4].shape == (7,) and md[4].dtype == np.int64
    jkr_vec, _ = JKR.pack(JKRParams(), MAT, _Scene())
    np.testing.assert_array_equal(md[0][: len(jkr_vec)], jkr_vec)
    assert md[0][law.P_F] == F and md[0][law.P_MAX_SITES] == 5
    assert [e.name for e in MODEL.ledger[: len(JKR.ledger)]] == [e.name for e in JKR.ledger]
    assert MODEL.slots == JKR.slots


def test_jkr_parameters_follow_the_touch_model_unless_set():
    scene = _Scene(models=[(JKR, JKRParams(xi_c=30e-10, sliding_stiffness="wada"))])
    touch = scene.models[0][1]
    assert jkr_params(RoughParams(), touch) == JKRParams(xi_c=30e-10, sliding_stiffness="wada")
    assert jkr_params(RoughParams(xi_c=5e-10), touch) == JKRParams(xi_c=5e-10, sliding_stiffness="wada")
    md = new_md(RoughParams(), scene)
    assert md[0][jkr_law.P_XI_C] == 30e-10 and md[0][jkr_law.P_KT_FACTOR] == 0.5


def test_snap_in_follows_the_touch_model_unless_set():
    """The rough contact compiles and packs the snap-in choice of the scene's JKR touch model,
    or its own when set (the laws with the normal offset only for 'dissipated')."""
    def compiled(rough, touch):
        models = [(JKR, touch), (MODEL, rough)]
        record = MODEL.compiled_for(rough, models, 0)
        flag = new_md(rough, _Scene(models=models))[0][jkr_law.P_SNAP_DISSIPATED]
        return record.functions["steady_force"], record.functions["force"], record.functions["energy"], flag

    dissipated = tuple(f"grainsim_jkr.law:{role}_dissipated" for role in ("steady_force", "force", "energy"))
    plain = tuple(f"grainsim_jkr.law:{role}" for role in ("steady_force", "force", "energy"))
    assert compiled(RoughParams(), JKRParams(snap_in="dissipated")) == (*dissipated, 1.0)
    assert compiled(RoughParams(), JKRParams()) == (*plain, 0.0)
    assert compiled(RoughParams(snap_in="motion"), JKRParams(snap_in="dissipated")) == (*plain, 0.0)
    assert compiled(RoughParams(snap_in="dissipated"), JKRParams()) == (*dissipated, 1.0)
    assert MODEL.compiled_for(RoughParams(), [(JKR, JKRParams()), (MODEL, RoughParams())], 0) is MODEL


def test_params_validation():
    for bad in (dict(f=0.0), dict(f=1.5), dict(max_sites=0), dict(max_sites=2.0), dict(xi_c=-1.0),
                dict(sliding_stiffness="rough"), dict(snap_in="heat")):
        with pytest.raises(ValueError):
            RoughParams(**bad)


def test_pack_refuses_too_few_sites_for_the_scenes_necks():
    from grainsim_sinter.model import MODEL as SINTER
    from grainsim_sinter.model import SinterParams

    models = [(JKR, JKRParams()), (SINTER, SinterParams())]
    star = _Scene(n=4, models=models, pairs=[[0, 1], [0, 2], [0, 3]], pair_models=[1, 1, 1])
    with pytest.raises(ValueError, match="max_sites"):
        pack(RoughParams(max_sites=2), MAT, star)
    pack(RoughParams(max_sites=3), MAT, star)
    # JKR pairs leave no sites and do not count.
    mixed = _Scene(n=4, models=models, pairs=[[0, 1], [0, 2], [0, 3]], pair_models=[0, 0, 1])
    pack(RoughParams(max_sites=2), MAT, mixed)


HW = math.asin(0.7)
EPS = 1e-9  # rad: far above round-off of wrap (~1e-15), far below any site's width


def test_on_break_records_a_site_on_both_grains():
    md = new_md(scene=_Scene(n=3))
    law.on_break(md, 2, 0, 0.25, 0.25 + math.pi, HW)
    assert md[4].tolist() == [1, 0, 1]
    np.testing.assert_allclose(md[3][2, 0], [0.25, HW])
    np.testing.assert_allclose(md[3][0, 0], [0.25 - math.pi, HW])  # wrapped to (-pi, pi]
    assert md[1][law.L_SITES] == 2.0


@pytest.mark.parametrize("site", [0.3, 3.0, -3.0])
def test_claim_inside_and_just_outside_the_halfwidth(site):
    """Tags 0/1/2/3 at EPS inside and outside both edges of a site, and across the +-pi seam."""
    md = new_md(scene=_Scene(n=2))
    site_j = site + 2.5
    law.on_break(md, 0, 1, site, site_j, HW)
    far_i, far_j = site + math.pi, site_j + math.pi  # on the far side of each grain
    for edge in (+HW, -HW):
        inward = -math.copysign(EPS, edge)
        assert law.claim(md, 0, 1, site + edge + inward, far_j) == 1
        assert law.claim(md, 0, 1, site + edge - inward, far_j) == 0
        assert law.claim(md, 0, 1, far_i, site_j + edge + inward) == 2
        assert law.claim(md, 0, 1, far_i, site_j + edge - inward) == 0
        assert law.claim(md, 0, 1, site + edge + inward, site_j + edge + inward) == 3
    assert law.claim(md, 0, 1, far_i, far_j) == 0
    # The kernel passes atan2(...) - phi, unwrapped: any number of turns away is the same angle.
    assert law.claim(md, 0, 1, site + HW - EPS + 6 * math.pi, far_j - 4 * math.pi) == 1
    assert law.claim(md, 0, 1, site + HW + EPS - 6 * math.pi, far_j) == 0
    # The grain index matters: with i and j swapped, grain 1's site (site_j) is asked about.
    assert law.claim(md, 1, 0, site, far_i) == 0
    assert law.claim(md, 1, 0, site_j, far_i) == 1


def test_full_site_list_drops_and_counts():
    md = new_md(RoughParams(max_sites=2), _Scene(n=2))
    for angle in (0.0, 1.0, 2.0):
        law.on_break(md, 0, 1, angle, angle, 0.1)
    assert md[4].tolist() == [2, 2]
    np.testing.assert_allclose(md[3][0, :, 0], [0.0, 1.0])
    assert md[1][law.L_SITES] == 4.0 and md[1][law.L_SITES_DROPPED] == 2.0
    assert law.claim(md, 0, 1, 2.0, 5.0) == 0


# --- the JKR contact through R_rough -------------------------------------------


def _pull(tag, md=None, ri=R, rj=R, n=20000):
    """Form a contact at delta = 0, push to delta_0, then pull it apart quasi-statically until it breaks.

    Returns (contact slots after formation, forces along the pull, dist at break).
    """
    md = md or new_md()
    cs = np.zeros((len(MODEL.slots), 1))
    law.init(md, cs, 0, ri, rj, ri + rj, tag)
    slots = cs[:, 0].copy()
    d0, dc = slots[jkr_law.D0], slots[jkr_law.DC]
    dists = ri + rj + np.linspace(-d0, 1.05 * dc, n)
    forces = []
    for dist in dists:
        out = jkr_law.force(md, cs, 0, ri, rj, dist, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0)
        if out[-1]:
            return slots, np.array(forces), dist, md
        forces.append(out[0])
    raise AssertionError("the contact did not break")


@pytest.mark.parametrize(
    "tag, rstar",
    [(0, R / 2), (1, F * R / (1 + F)), (2, F * R / (1 + F)), (3, F * R / 2)],
    ids=["smooth", "rough-i", "rough-j", "rough-both"],
)
def test_pull_off_force_scales_with_the_curvature(tag, rstar):
    """The largest pull along the JKR curve is F_c = 3 pi gamma R*_rough.

    Sampled in 2e4 steps over delta_0 + delta_c; the force is flat (quadratic)
    at its minimum, so the sampled extreme is F_c to ~1e-7; tolerance 1e-5.
    The contact breaks at -delta_c(R*_rough) within one step.
    """
    slots, forces, dist_break, md = _pull(tag)
    f_c = 3.0 * math.pi * MAT.gamma * rstar
    assert slots[jkr_law.RSTAR_ADH] == approx(rstar, rel=1e-14)
    assert slots[jkr_law.FC] == approx(f_c, rel=1e-14)
    assert -forces.min() == approx(f_c, rel=1e-5)
    smooth = 3.0 * math.pi * MAT.gamma * R / 2
    if tag == 3:
        assert -forces.min() / smooth == approx(F, rel=1e-5)  # the SPEC's "falls by about 1/f"
    c = jkr_constants(JKRParams(), MAT, R, rstar=rstar)
    step = (c["delta_0"] + 1.05 * c["delta_c"]) / 19999
    assert 0.0 <= dist_break - (2 * R + c["delta_c"]) <= step * 1.0001
    assert slots[jkr_law.A0] == approx(c["a0"], rel=1e-12)
    assert slots[jkr_law.KT] == approx(c["k_t"], rel=1e-12)
    assert slots[jkr_law.UTC] == approx(c["u_t_c"], rel=1e-12)
    assert slots[jkr_law.KR] == approx(12 * math.pi * MAT.gamma, rel=1e-12)
    led = md[1]
    assert led[jkr_law.L_BREAK] == approx(jkr_law.E_BREAK_COEFF * c["F_c"] * c["delta_c"], rel=1e-12)
    assert led[jkr_law.L_BROKEN] == 1.0 and led[jkr_law.L_FORMED] == 1.0


def test_rough_constants_match_a_both_sides_contact():
    c = rough_constants(RoughParams(), MAT, R)
    slots, _, _, _ = _pull(3)
    assert c["F_c"] == approx(slots[jkr_law.FC], rel=1e-12)
    assert c["F_c"] == approx(3 * math.pi * MAT.gamma * F * R / 2, rel=1e-12)
    assert MODEL.rest_distance(RoughParams(), MAT, R, R) == approx(2 * R - slots[jkr_law.D0], rel=1e-15)
    mass = MAT.grain_mass(R)
    periods = MODEL.periods(RoughParams(), MAT, R, mass, SPHERE * mass * R**2)
    jkr_periods = JKR.periods(JKRParams(), MAT, R, mass, SPHERE * mass * R**2)
    assert periods["rough normal"] > jkr_periods["jkr normal"]  # k_n ~ R*^(2/3): softer
    assert periods["rough rolling"] == approx(jkr_periods["jkr rolling"], rel=1e-12)  # k_r R*^2, true R*


def test_rough_force_is_minus_gradient_of_energy():
    """Along the normal, fn = -dU/d(dist) for the JKR functions running on rough slots (central differences,
    step 1e-5 delta_c, tolerance 1e-5 F_c: the energy is smooth on the step's scale)."""
    md = new_md()
    cs = np.zeros((len(MODEL.slots), 1))
    law.init(md, cs, 0, R, R, 2 * R, 3)
    fc, dc, d0 = cs[jkr_law.FC, 0], cs[jkr_law.DC, 0], cs[jkr_law.D0, 0]

    def energy(dist):
        md[2][:] = 0.0
        jkr_law.energy(md, cs, 0, R, R, dist, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0)
        return md[2].sum()

    h = 1e-5 * dc
    for delta in np.linspace(0.9 * d0, -0.9 * dc, 7):
        dist = 2 * R - delta
        fn = jkr_law.force(md, cs, 0, R, R, dist, -1.0, 0.0, 1.0, 0.0, -1.0, 0.0)[0]
        fd = -(energy(dist + h) - energy(dist - h)) / (2 * h)
        assert abs(fd - fn) < 1e-5 * fc
