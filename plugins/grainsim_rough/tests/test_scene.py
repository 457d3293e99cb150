"""Sinter + JKR + rough in one Simulation: a neck breaks, its sites are recorded,
the contact that forms on them is rough; and a scene without rough pays nothing.

Two grains of the shrunk radius R' = 0.91 R0 (law "source", beta = 0.7) joined
by a neck at 2 R0, driven together at 48 m/s: the neck breaks in compression
(stretching mode) after ~30 ps, the grains fly on across the gap 2 R0 - 2 R'
= 18 nm and touch at 2 R' ~0.6 ns later, on the sites the neck left. Two
kernels are compiled: [jkr, sinter] and [jkr, rough, sinter], the models in the
order a config gives them (touch model first, then by name), so that the suite's
config-path tests load the same kernels.
"""

import math

import numpy as np

from grainsim.contact import kernel_models
from grainsim.kernel.codegen import kernel_source
from grainsim.material import Material
from grainsim.simulation import Scene, Simulation
from grainsim_jkr import law as jkr_law
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams
from grainsim_rough.model import MODEL as ROUGH
from grainsim_rough.model import RoughParams
from grainsim_sinter.model import MODEL as SINTER
from grainsim_sinter.model import SinterParams, sinter_constants
from grainsim.testing import approx



MAT = Material()
R0 = 0.1e-6
C = sinter_constants(SinterParams(), MAT, R0)
RP = C["R_shrunk"]
E_NECK = C["E_sint"]
SPEED = 24.0  # each grain; 1/2 (m/2) (48 m/s)^2 = 2.4e-15 J > E_neck = 1.54e-15 J
DT = 2e-13
# A brittle break is an O(dt) event for velocity Verlet (the step's first half-kick
# used the neck force, the second has none): F_c v dt / 2 ~ 1e-17 J, 0.4 % of the
# kinetic energy here. Hence the tolerance on the books.
BALANCE_TOL = 5e-3


def _scene(models):
    """The two grains joined by a neck (model ``sinter`` of ``models``)."""
    neck = [model for model, _ in models].index(SINTER)
    return Scene(
        material=MAT, models=models, touch=0, pos=np.array([[0.0, 0.0], [2 * R0, 0.0]]),
        vel=np.array([[SPEED, 0.0], [-SPEED, 0.0]]), radius=np.full(2, RP), mass=np.full(2, MAT.grain_mass(R0)),
        pairs=np.array([[0, 1]]), pair_models=np.array([neck]), reference_radius=R0,
    )


FULL = [(JKR, JKRParams()), (ROUGH, RoughParams()), (SINTER, SinterParams())]
NO_ROUGH = [(JKR, JKRParams()), (SINTER, SinterParams())]


def _run_until_contact(sim, chunk=250, max_chunks=20):
    """Advance until a contact is open again; returns the gap ri + rj - dist seen just before."""
    gap = None
    for _ in range(max_chunks):
        s = sim.state
        gap = float(np.hypot(*(s.pos[1] - s.pos[0]))) - 2 * RP
        sim.advance(chunk)
        assert sim.books()["balance_error"] < BALANCE_TOL
        if sim.state.n_contacts:
            return gap
    raise AssertionError("no contact formed")


def test_broken_neck_leaves_sites_and_the_new_contact_is_rough():
    sim = Simulation(_scene(FULL), dt=DT, skin=0.2 * R0)
    rough_id = sim.scene.model_id("rough")
    sim.advance(250)  # 50 ps: the neck has broken, the grains are in flight
    books = sim.books()
    assert sim.state.n_contacts == 0
    assert books["counts"]["necks_broken_stretching"] == 1
    assert books["counts"]["necks_broken_rolling"] == books["counts"]["necks_broken_sliding"] == 0
    # Booked: the stored energy at the break step, E_neck plus at most one step's overshoot
    # (du = 48 m/s * dt = 0.6 % of u_ss,c, so 1.2 % in energy).
    booked = books["dissipated"]["break_sintered_stretching"]
    assert E_NECK <= booked <= 1.012 * E_NECK
    assert books["balance_error"] < BALANCE_TOL

    # Sites: grain 0's neck pointed along +x (body angle 0), grain 1's along -x (angle pi).
    sites, nsites = sim.mdata[rough_id][3], sim.mdata[rough_id][4]
    assert nsites.tolist() == [1, 1]
    assert abs(jkr_law.wrap(sites[0, 0, 0])) < 1e-12
    assert abs(jkr_law.wrap(sites[1, 0, 0] - math.pi)) < 1e-12
    np.testing.assert_allclose(sites[:, 0, 1], math.asin(0.7), rtol=1e-14)
    assert books["counts"]["rough_sites"] == 2

    gap = _run_until_contact(sim)
    assert gap > 0  # no contact while dist > 2 R': the neck's rest length is not the touch distance
    assert sim.contact_models().tolist() == [rough_id]
    # Rough on both sides (tag 3): the adhesion sees R* = f R' / 2.
    assert sim.state.cstate[jkr_law.RSTAR_ADH, 0] == approx(0.1 * RP / 2, rel=1e-14)
    rough_ledger = dict(zip((e.name for e in ROUGH.ledger), sim.mdata[rough_id][1]))
    jkr_ledger = dict(zip((e.name for e in JKR.ledger), sim.mdata[0][1]))
    assert rough_ledger["contacts_formed"] == 1 and jkr_ledger["contacts_formed"] == 0


def test_snap_in_motion_compiles_no_offset_law():
    """Only 'dissipated' puts the offset laws into the kernel (for JKR and the rough contact alike)."""
    def source(snap_in):
        models = [(JKR, JKRParams(snap_in=snap_in)), (ROUGH, RoughParams()), (SINTER, SinterParams())]
        return kernel_source(kernel_models(models, 0), 0)

    assert "_dissipated" not in source("motion")
    assert source("dissipated").count("import steady_force_dissipated") == 2


def test_without_rough_the_new_contact_is_jkr_and_no_site_exists():
    assert "grainsim_rough" not in kernel_source([m for m, _ in NO_ROUGH], 0)
    assert "grainsim_rough" in kernel_source([m for m, _ in FULL], 0)  # the check above can fail
    assert "grainsim_sinter" not in kernel_source([JKR], 0)

    sim = Simulation(_scene(NO_ROUGH), dt=DT, skin=0.2 * R0)
    assert all(len(md) == 3 for md in sim.mdata)  # (params, ledger, elastic): no site arrays
    assert sim.extras == [(), ()]
    gap = _run_until_contact(sim)
    assert gap > 0
    assert sim.contact_models().tolist() == [sim.scene.model_id("jkr")]
    assert sim.state.cstate[jkr_law.RSTAR_ADH, 0] == approx(RP / 2, rel=1e-14)  # the shrunk R'
    assert sim.books()["counts"]["necks_broken_stretching"] == 1

    full = Simulation(_scene(FULL), dt=DT, skin=0.2 * R0)
    assert [len(md) for md in full.mdata] == [3, 5, 3]
    assert full.mdata[full.scene.model_id("rough")][3].shape == (2, RoughParams().max_sites, 2)


def test_registration_through_the_hook():
    """Both plugins register their record through grainsim_contact_models (a manager holding only them)."""
    import pluggy

    import grainsim_rough
    import grainsim_sinter
    from grainsim import hookspecs
    from grainsim.registry import Registry

    manager = pluggy.PluginManager("grainsim")
    manager.add_hookspecs(hookspecs)
    manager.register(grainsim_sinter)
    manager.register(grainsim_rough)
    registry = Registry(manager)
    assert registry.names("contact model") == ["rough", "sinter"]
    assert registry.get("contact model", "sinter") is SINTER
    assert registry.get("contact model", "rough") is ROUGH
