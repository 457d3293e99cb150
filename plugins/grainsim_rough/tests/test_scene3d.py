"""The 3D kernel's break and claim paths with the rough contact, in Simulations.

A bond of the tests-only scarring model (the 3D JKR contact with a ``site_halfwidth``,
grainsim_rough.tests.scarring, written before the 3D neck existed) joins two grains of
R = 0.1 um turned at random; they fly apart at 6 m/s each (m V^2 = 1.5e-16 J > E_break =
6.1e-17 J), the bond breaks after ~80 steps and leaves a cap on each grain. Then the grains,
turned again, are sent back at each other so that the new contact point lies just inside or
just outside a cap. The same with the real 3D sintered neck (grainsim_sinter, beta = 0.7,
grains shrunk to R' = 0.91 R, the neck at 2 R): pulled apart or twisted past its critical
value, it leaves caps of half-width asin(beta), which the rough contact claims when the grains
touch again. Three kernels are compiled: [jkr, rough, scarring_jkr], [jkr, rough, sinter] and
[jkr, sinter]; the models in the order a config gives them (touch model first, then by name), so
that the last two are the kernels of tests/test_sinter3d.py's collisions too.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from grainsim import checkpoint
from grainsim.contact import kernel_models
from grainsim.errors import ResumeError
from grainsim.kernel.codegen import kernel_source
from grainsim.material import Material
from grainsim.simulation import Scene, Simulation
from grainsim.testing import approx, momenta
from grainsim_jkr import law as jkr_law
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams, jkr_constants
from grainsim_rough.model import MODEL as ROUGH
from grainsim_rough.model import RoughParams
from grainsim_rough.tests.scarring import MODEL as SCARRING
from grainsim_sinter.model import MODEL as SINTER
from grainsim_sinter.model import SinterParams, sinter_constants, twisting_stiffness

MAT = Material()
R = 0.1e-6
F = 0.1
C = jkr_constants(JKRParams(), MAT, R)
HW = math.asin(C["a0"] / R)
"""The scarring model's half-width for two grains of R (a0 of R* = R / 2)."""
DT = 2e-12
SPEED = 6.0
EPS = 1e-9
"""rad: far above the round-off of a body-frame direction through two quaternion turns (~1e-15),
far below the cap (HW = 0.124 rad)."""
FULL = [(JKR, JKRParams()), (ROUGH, RoughParams(f=F)), (SCARRING, JKRParams())]
ROUGH_ID = 1


def quaternion(rotation):
    x, y, z, w = rotation.as_quat()
    return np.array([w, x, y, z])


def body(rotation, world):
    """The world vector in the body frame of a grain turned by ``rotation``."""
    return rotation.inv().apply(world)


def scene(models, pos, vel, rots, omega=None, bonded=False, radius=R):
    """Two grains carrying ``radius`` (R' in a sintered scene) with the mass and reference radius
    of the original R; ``bonded``: joined by the bond model (the scarring bond or the neck)."""
    return Scene(
        material=MAT, models=models, touch=0, pos=np.asarray(pos, dtype=float), vel=np.asarray(vel, dtype=float),
        phi=np.array([quaternion(r) for r in rots]), omega=None if omega is None else np.asarray(omega, dtype=float),
        radius=np.full(2, radius), mass=np.full(2, MAT.grain_mass(R)), reference_radius=R,
        pairs=np.array([[0, 1]] if bonded else np.zeros((0, 2)), dtype=np.int64),
        pair_models=np.array([bond_id(models)] if bonded else [], dtype=np.int64),
    )


def bond_id(models):
    """The id of the bond model (role ``bond``) of ``models``."""
    return [model.role for model, _ in models].index("bond")


def broken_bond(seed=0):
    """The grains along a random direction e (from 1 to 0) at the JKR rest distance, bonded, flying
    apart; advanced until the bond broke. Returns (sim, e, rotations)."""
    rng = np.random.default_rng(seed)
    e = rng.normal(size=3)
    e /= np.linalg.norm(e)
    rots = [Rotation.random(random_state=rng), Rotation.random(random_state=rng)]
    d = 2 * R - C["delta_0"]
    sim = Simulation(scene(FULL, [d * e, [0, 0, 0]], [SPEED * e, -SPEED * e], rots, bonded=True), DT, 0.2 * R)
    assert sim.state.n_contacts == 1
    sim.advance(200)
    assert sim.state.n_contacts == 0
    return sim, e, rots


@pytest.fixture(scope="module")
def broken():
    return broken_bond()


def test_a_broken_bond_leaves_caps_on_both_grains(broken):
    """Caps on grain 0 at -e and on grain 1 at +e, in their body frames (the pointers the bond had:
    no spin, no cut, so they are those of formation), to 1e-14; half-width asin(a0 / R) to 1e-13."""
    sim, e, rots = broken
    caps, ncaps = sim.mdata[ROUGH_ID][3], sim.mdata[ROUGH_ID][4]
    assert ncaps.tolist() == [1, 1]
    np.testing.assert_allclose(caps[0, 0, :3], body(rots[0], -e), rtol=0, atol=1e-14)
    np.testing.assert_allclose(caps[1, 0, :3], body(rots[1], e), rtol=0, atol=1e-14)
    assert caps[0, 0, 3] == approx(HW, rel=1e-13) and caps[1, 0, 3] == approx(HW, rel=1e-13)
    books = sim.books()
    assert books["counts"]["contacts_broken"] == 1 and books["counts"]["rough_sites"] == 2
    assert books["balance_error"] < 5e-3  # a brittle break is an O(dt) event, as in 2D


def off_centre(centre, angle, rng):
    """A unit vector at ``angle`` from the unit ``centre``, towards a random side."""
    axis = np.cross(centre, rng.normal(size=3))
    return Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).apply(centre)


def turned_to(target, world, rng):
    """A rotation that takes the body vector ``target`` to the world vector ``world``, with a random
    turn about ``world`` (so each case turns the grains differently)."""
    align, _ = Rotation.align_vectors([world], [target])
    return Rotation.from_rotvec(rng.uniform(-math.pi, math.pi) * world) * align


def approach(models, caps, ncaps, ui, uj, seed, spin=0.0, slide=0.0, radius=R):
    """A fresh Simulation (no contact) with the given caps, grain 0 turned so that its contact point
    will be the body direction ui, grain 1 so that its point will be uj, 0.002 ``radius`` apart
    and closing at 2 m/s along the line of centres (plus ``slide`` m/s across it, and spins of
    ``spin`` rad/s)."""
    rng = np.random.default_rng(seed)
    nc = rng.normal(size=3)
    nc /= np.linalg.norm(nc)
    rots = [turned_to(ui, -nc, rng), turned_to(uj, nc, rng)]
    across = np.cross(nc, rng.normal(size=3))
    across *= slide / np.linalg.norm(across)
    vel = [-nc + across, nc - across]
    omega = rng.normal(0.0, spin, (2, 3))
    sim = Simulation(scene(models, [2.002 * radius * nc, [0, 0, 0]], vel, rots, omega, radius=radius), DT, 0.2 * R)
    sim.mdata[ROUGH_ID][3][:] = caps
    sim.mdata[ROUGH_ID][4][:] = ncaps
    for _ in range(10):
        sim.advance(20)
        if sim.state.n_contacts:
            return sim
    raise AssertionError("no contact formed")


FAR = 2.0
"""rad from a cap centre: outside any cap of these tests (half-widths 0.124 and 0.775 rad)."""
CASES = {
    # (offset of grain 0's point from its cap's rim, of grain 1's; None: FAR from the centre): model, tag
    "inside on 0": ((-EPS, None), ROUGH_ID, 1),
    "outside on 0": ((EPS, None), 0, 0),
    "inside on 1": ((None, -EPS), ROUGH_ID, 2),
    "outside on 1": ((None, EPS), 0, 0),
    "inside on both": ((-EPS, -EPS), ROUGH_ID, 3),
    "outside on both": ((EPS, EPS), 0, 0),
}


def check_rim_case(models, caps, ncaps, case, radius):
    """The grains turned anew, the new contact point at half-width -+ EPS from the cap centre on
    grain 0, on grain 1 or on both (FAR from it on the other): inside, the contact is rough with
    the tag's adhesive R* (f r / (1 + f) on one side, f r / 2 on both, r = ``radius``, to 1e-14);
    outside, it is the JKR touch model's (r / 2)."""
    offsets, model, tag = CASES[case]
    rng = np.random.default_rng(sorted(CASES).index(case))
    ui, uj = (off_centre(caps[g, 0, :3], FAR if o is None else caps[g, 0, 3] + o, rng) for g, o in enumerate(offsets))
    new = approach(models, caps, ncaps, ui, uj, seed=sorted(CASES).index(case), radius=radius)
    assert new.contact_models().tolist() == [model]
    rstar = {0: radius / 2, 1: F * radius / (1 + F), 2: F * radius / (1 + F), 3: F * radius / 2}[tag]
    assert new.state.cstate[jkr_law.RSTAR_ADH, 0] == approx(rstar, rel=1e-14)
    # The contact's pointers are the points asked about (the cap test saw these directions).
    np.testing.assert_allclose(new.state.cptr[0, :3], ui, rtol=0, atol=1e-12)
    np.testing.assert_allclose(new.state.cptr[0, 3:6], uj, rtol=0, atol=1e-12)


@pytest.mark.parametrize("case", sorted(CASES))
def test_new_contact_at_a_cap_rim_after_the_grains_turned(broken, case):
    """The caps of the broken bond (half-width HW = 0.124 rad), grains of R: see :func:`check_rim_case`."""
    sim, _, _ = broken
    check_rim_case(FULL, sim.mdata[ROUGH_ID][3], sim.mdata[ROUGH_ID][4], case, R)


def test_momenta_conserved_through_a_claim(broken):
    """Spinning grains sliding across each other meet on both caps' centres: the contact is rough,
    rolls, slides and twists; linear and angular momentum hold over 3000 steps to 1e-12 of their
    scales (pairwise forces; the 3D JKR law's torques from a rotation-invariant energy)."""
    sim, _, _ = broken
    caps, ncaps = sim.mdata[ROUGH_ID][3], sim.mdata[ROUGH_ID][4]
    new = approach(FULL, caps, ncaps, caps[0, 0, :3], caps[1, 0, :3], seed=11, spin=3e8, slide=0.5)
    assert new.contact_models().tolist() == [ROUGH_ID]
    p0, l0 = momenta(new.state)
    new.advance(3000)
    books = new.books()
    assert books["dissipated"]["rolling_friction"] > 0 and books["dissipated"]["twisting_friction"] > 0
    p1, l1 = momenta(new.state)
    s = new.state
    pscale = float(np.sum(s.mass * np.linalg.norm(s.vel, axis=1))) + 2 * float(s.mass[0])
    lscale = pscale * 3 * R + float(np.sum(s.inertia * 3e8))
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale


# --- the real 3D sintered neck (grainsim_sinter.law3d) breaks and leaves the caps --------------

NECK_PARAMS = SinterParams()
NECK = sinter_constants(NECK_PARAMS, MAT, R)
R_SHRUNK = NECK["R_shrunk"]
"""R' = 0.91 R: what the grains of a sintered scene carry; the neck rests at 2 R."""
NECKED = [(JKR, JKRParams()), (ROUGH, RoughParams(f=F)), (SINTER, NECK_PARAMS)]
OFF_ORIGIN = np.array([3.0, -2.0, 1.0]) * R
"""Where grain 1 starts: off the origin and off the line of centres, so that the orbital
angular momentum about the origin is not zero."""
BREAKS = {
    # mode: (speed of each grain along +-e in m/s, spin of each about +-e in rad/s). The neck
    # breaks when one mode holds pi a^2 gamma = 1.54e-15 J; the pull brings m V^2 = 3.8e-15 J, the
    # opposite spins I w^2 = 3.5e-15 J (I = (2/5) m R'^2), each into its own mode alone.
    "stretching": (30.0, 0.0),
    "twisting": (0.0, 5e8),
}
MODES = ("rolling", "sliding", "stretching", "twisting")
K_TW = twisting_stiffness(NECK_PARAMS, MAT, R)
STEP_WORK = {
    "stretching": NECK["k_ss"] * NECK["u_ss_c"] * 2 * BREAKS["stretching"][0] * DT,
    "twisting": K_TW * math.sqrt(2 * NECK["E_sint"] / K_TW) * 2 * BREAKS["twisting"][1] * DT,
}
"""J: the work of the critical force (torque) over one step at the initial relative speed (spin),
2.3e-16 and 1.2e-16 J, bounds of the books' error of a brittle break: the force jumps to 0 within
a step, which velocity Verlet integrates to O(dt) (as in 2D; 6 and 3 % of these pairs' energies,
which are barely above the break energy)."""


def momentum_scales(state):
    """(pscale, lscale): sum of m (|v| + R |omega|) (the spins' surface speeds count, so that a
    twisted pair at rest has a scale) and that times the largest |r|, plus sum of I |omega|."""
    speed = np.linalg.norm(state.vel, axis=1) + R * np.linalg.norm(state.omega, axis=1)
    pscale = float(np.sum(state.mass * speed))
    lscale = pscale * float(np.linalg.norm(state.pos, axis=1).max()) + float(np.sum(
        state.inertia * np.linalg.norm(state.omega, axis=1)))
    return pscale, lscale


def assert_momenta_kept(before, after, scales):
    """Linear and angular momentum equal to 1e-12 of their scales (pairwise forces; torques from a
    rotation-invariant energy: what is left is rounding)."""
    (p0, l0), (p1, l1), (pscale, lscale) = before, after, scales
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale


def broken_neck(mode, seed=0, models=NECKED):
    """A neck at 2 R along a random direction e (from grain 1 to grain 0) between grains of R'
    turned at random, pulled apart or twisted about e (:data:`BREAKS`), advanced until it broke.
    Returns (sim, e, rotations, initial momenta, their scales)."""
    rng = np.random.default_rng(seed)
    e = rng.normal(size=3)
    e /= np.linalg.norm(e)
    rots = [Rotation.random(random_state=rng), Rotation.random(random_state=rng)]
    speed, spin = BREAKS[mode]
    sim = Simulation(scene(models, [2 * R * e + OFF_ORIGIN, OFF_ORIGIN], [speed * e, -speed * e], rots,
                           [spin * e, -spin * e], bonded=True, radius=R_SHRUNK), DT, 0.2 * R)
    assert sim.contact_models().tolist() == [bond_id(models)]
    start, scales = momenta(sim.state), momentum_scales(sim.state)
    for _ in range(50):
        sim.advance(10)
        if sim.state.n_contacts == 0:
            return sim, e, rots, start, scales
    raise AssertionError(f"the neck did not break in {mode}")


@pytest.fixture(scope="module", params=sorted(BREAKS))
def broken_neck_run(request):
    return (request.param,) + broken_neck(request.param)


def test_a_broken_neck_leaves_caps_of_half_width_asin_beta(broken_neck_run):
    """A real neck broken in stretching or in torsion: one break, in that mode; a cap on grain 0
    at -e and on grain 1 at +e in their body frames (a neck is never cut, so its pointers are
    those the kernel set at the start, even on spinning grains), to 1e-14 (rounding of a
    rotation); half-width asin(beta) = 0.775 rad (the neck's site_halfwidth, asin(a / R) with
    a = beta R: its rounding) to 1e-14; momenta through the break to 1e-12 of their scales; the
    books close to within one step's work at the break (:data:`STEP_WORK`)."""
    mode, sim, e, rots, start, scales = broken_neck_run
    counts = sim.books()["counts"]
    assert {m: counts[f"necks_broken_{m}"] for m in MODES} == {m: int(m == mode) for m in MODES}
    assert counts["rough_sites"] == 2 and counts["rough_sites_dropped"] == 0
    caps, ncaps = sim.mdata[ROUGH_ID][3], sim.mdata[ROUGH_ID][4]
    assert ncaps.tolist() == [1, 1]
    np.testing.assert_allclose(caps[0, 0, :3], body(rots[0], -e), rtol=0, atol=1e-14)
    np.testing.assert_allclose(caps[1, 0, :3], body(rots[1], e), rtol=0, atol=1e-14)
    hw = math.asin(NECK_PARAMS.beta)
    assert caps[0, 0, 3] == approx(hw, rel=1e-14) and caps[1, 0, 3] == approx(hw, rel=1e-14)
    assert_momenta_kept(start, momenta(sim.state), scales)
    error = abs(sim.books()["total"] - sim.ledger.reference_energy)
    assert error < STEP_WORK[mode], (error, STEP_WORK[mode])


@pytest.mark.parametrize("case", sorted(CASES))
def test_new_contact_at_the_rim_of_a_neck_cap(broken_neck_run, case):
    """The caps of the broken neck (half-width asin(beta) = 0.775 rad), grains of R' (the rough
    adhesive radii are f R' / (1 + f) and f R' / 2, JKR's R' / 2): see :func:`check_rim_case`."""
    _, sim, _, _, _, _ = broken_neck_run
    check_rim_case(NECKED, sim.mdata[ROUGH_ID][3], sim.mdata[ROUGH_ID][4], case, R_SHRUNK)


@pytest.mark.parametrize("mode", sorted(BREAKS))
def test_grains_brought_back_after_a_neck_broke_touch_rough(mode):
    """In the run where the neck broke, the grains are sent back along e at 5 m/s each (their
    spins kept): they touch once the centre distance is below 2 R' at the caps' centres (no turn
    about an axis across e: the contact points are the broken neck's pointers), so the new
    contact is rough on both sides, R* = f R' / 2 (1e-14), its pointers the caps' centres (1e-12:
    the line of centres drifts off e by the rounding of positions 4 R from the origin over ~1000
    steps of flight, 1e-13 measured). It then bounces off; over 2000 more steps linear and angular
    momentum from the moment the grains were sent back hold to 1e-12 of their scales (4e-14
    measured)."""
    sim, e, _, _, _ = broken_neck(mode)
    sim.state.vel[:] = [-5.0 * e, 5.0 * e]
    start, scales = momenta(sim.state), momentum_scales(sim.state)
    for _ in range(300):
        sim.advance(10)
        if sim.state.n_contacts:
            break
    assert sim.contact_models().tolist() == [ROUGH_ID]
    assert sim.state.cstate[jkr_law.RSTAR_ADH, 0] == approx(F * R_SHRUNK / 2, rel=1e-14)
    caps = sim.mdata[ROUGH_ID][3]
    np.testing.assert_allclose(sim.state.cptr[0, :3], caps[0, 0, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.state.cptr[0, 3:6], caps[1, 0, :3], rtol=0, atol=1e-12)
    # Counted as it forms, in the rough model's own contacts_formed (not the JKR touch model's),
    # as the 2D kernel counts it (test_scene.py): the 3D claim path inits it as model 1.
    assert model_counts(sim, ROUGH_ID)["contacts_formed"] == 1 and model_counts(sim, 0)["contacts_formed"] == 0
    sim.advance(2000)
    assert sim.books()["counts"]["contacts_formed"] >= 1
    assert_momenta_kept(start, momenta(sim.state), scales)


def model_counts(sim, mid):
    """The ledger entries of model ``mid`` by name (its own, not summed over models)."""
    return dict(zip((entry.name for entry in sim.models[mid].ledger), sim.mdata[mid][1]))


def test_without_rough_no_claim_code_and_no_caps():
    """[jkr, sinter]: the kernel has no claim or on-break call (a scene without rough pays
    nothing), the neck breaks the same, the data tuples carry no cap arrays."""
    def source_of(models):
        return kernel_source(kernel_models([(m.in_dimensions(3), p) for m, p in models], 0), 0, dimensions=3)

    no_rough = [NECKED[0], NECKED[2]]
    source, full = source_of(no_rough), source_of(NECKED)
    # (site_halfwidth is imported, as in 2D, but never called: numba compiles nothing of it.)
    assert "claim_" not in source and "on_break_" not in source and "site_halfwidth_1(" not in source
    assert "claim_1(" in full and "on_break_1(" in full and "site_halfwidth_2(" in full  # the check can fail
    sim, _, _, _, _ = broken_neck("stretching", models=no_rough)
    assert [len(md) for md in sim.mdata] == [3, 3]
    assert sim.books()["counts"]["necks_broken_stretching"] == 1


def record_of(sim):
    state, values, extras = sim.snapshot()
    return checkpoint.RunRecord(state=state, ledger=values, extras=extras, reference_energy=0.0, initial_kinetic=1.0,
                                energy_scale=1.0, wall_seconds=0.0, phase_seconds={}, observers={})


def test_checkpoint_round_trip_of_the_caps_is_bit_identical(broken, tmp_path):
    """The caps written to a checkpoint and read back into a fresh Simulation of the scene: bit for bit."""
    sim, e, rots = broken
    path = tmp_path / "checkpoint.npz"
    checkpoint.write(path, record_of(sim), "digest")
    fresh = Simulation(sim.scene, DT, 0.2 * R)
    record = checkpoint.read(path, "digest").record(fresh)
    fresh.restore_snapshot((record.state, record.ledger, record.extras))
    for a, b in zip(sim.mdata[ROUGH_ID][3:], fresh.mdata[ROUGH_ID][3:]):
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    assert fresh.mdata[ROUGH_ID][4].tolist() == [1, 1]


@pytest.mark.parametrize("damage, message", [
    (lambda caps, n: caps.__setitem__((0, 0, 0), caps[0, 0, 0] + 1e-3), "cap centres that are not unit vectors"),
    (lambda caps, n: caps.__setitem__((1, 0, 3), 4.0), r"cap half-widths outside \[0, pi\]"),
    (lambda caps, n: n.__setitem__(0, 99), r"site counts out of range 0..8"),
])
def test_a_bad_3d_checkpoint_of_caps_is_refused(broken, tmp_path, damage, message):
    """Damaged caps (checksums rewritten: the file is consistent, its numbers are not) are refused
    with the model's name and what is wrong, not run."""
    sim, _, _ = broken
    record = record_of(sim)
    caps, ncaps = record.extras[-2], record.extras[-1]
    damage(caps, ncaps)
    path = tmp_path / "checkpoint.npz"
    checkpoint.write(path, record, "digest")
    with pytest.raises(ResumeError, match=f"contact model 'rough': .*{message}"):
        checkpoint.read(path, "digest").record(Simulation(sim.scene, DT, 0.2 * R))


def test_a_3d_config_with_rough_loads_and_runs(tmp_path):
    """contacts.models.rough in a dimensions: 3 scene is accepted now (it was refused without a 3D
    law); without a model that leaves scars it records none, and the contact is JKR's. A rough
    choice the 3D law lacks is still refused, naming the key."""
    from grainsim import api
    from grainsim.config import load_config
    from grainsim.configtools import ConfigError

    data = {"scene": "pair", "pair": {"dimensions": 3, "velocity": 3.0, "offset": 0.5, "bonded": False,
                                      "separation": 2.1, "spin": 1e8},
            "contacts": {"models": {"rough": {}}}, "run": {"max_time": 3, "chunk_steps": 50},
            "observers": ["energy", "contacts"]}
    summary = api.run(load_config(data), tmp_path / "out").summary
    assert summary["dimensions"] == 3 and summary["energy_balance_error"] < 0.02
    assert summary["contacts_by_model"] == {"jkr": 1, "rough": 0}
    assert summary["events"]["rough_sites"] == 0 and summary["events"]["contacts_formed"] == 1
    with pytest.raises(ConfigError, match="only its default") as info:
        load_config({**data, "contacts": {"models": {"rough": {"adhesion_hysteresis": 0.1}}}})
    assert "contacts.models.rough.adhesion_hysteresis" in str(info.value)
