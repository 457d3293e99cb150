"""Where the snap-in energy goes (``snap_in``), on two grains that touch at 0.1 m/s.

With ``motion`` the new contact holds 0.607 F_c delta_c above equilibrium
(2.4e-17 J), 2300 times the pair's kinetic energy 1/2 (m/2) v^2 = 1.05e-20 J,
and that energy becomes motion. With ``dissipated`` the contact is born in
equilibrium at the distance where it formed: only the approach velocity
drives it, so it oscillates about that distance with amplitude v / omega_n,
omega_n = sqrt(k_n / (m/2)) = 2 pi / T_n, and the kinetic energy never
exceeds its value before the touch; the ledger books the same
``contact_formation`` either way and its opposite to ``snap_in``. The same in 3D
(spheres, the 3D law's offset functions), head-on, where the normal spring is the
2D one.
"""

import math

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.testing import approx
from grainsim.timestep import time_unit

R = 0.1e-6
V = 0.1


DIMENSIONS = [2, 3]


def touching_pair(snap_in, dimensions=2):
    """(distances, kinetic energies) per step over 3 T_n after the grains touch; the books; sim."""
    config = grainsim.load_config({
        "scene": "pair", "pair": {"velocity": V, "bonded": False, "separation": 2.0005, "dimensions": dimensions},
        "contacts": {"models": {"jkr": {"snap_in": snap_in}}},
    })
    sim, _ = prepare(config)
    k0 = sim.ledger.initial_kinetic
    while sim.state.n_contacts == 0:
        sim.advance(1)
    formed_at = float(np.linalg.norm(sim.state.pos[0] - sim.state.pos[1]))
    dists, kinetic = [], []
    for _ in range(int(3 * time_unit(config.material, R) / sim.dt)):
        sim.advance(1)
        dists.append(float(np.linalg.norm(sim.state.pos[0] - sim.state.pos[1])))
        kinetic.append(sum(sim.ledger.kinetic(sim.state)))
    return np.array(dists), np.array(kinetic), k0, formed_at, sim


@pytest.mark.parametrize("dimensions", DIMENSIONS)
def test_motion_puts_the_snap_in_energy_into_motion(dimensions):
    dists, kinetic, k0, formed_at, sim = touching_pair("motion", dimensions)
    books = sim.books()
    released = -books["dissipated"]["contact_formation"]
    assert books["dissipated"]["snap_in"] == 0.0
    assert released > 1000 * k0
    # The released energy becomes kinetic energy when the contact swings through equilibrium.
    assert kinetic.max() == approx(k0 + released, rel=0.02)
    # Switching a force of ~F_c on between two half kicks is an O(dt) event error, here
    # ~1e-3 of the released energy (twice the pair's tiny kinetic energy).
    assert books["balance_error"] * k0 < 2e-3 * released


@pytest.mark.parametrize("dimensions", DIMENSIONS)
def test_dissipated_contact_oscillates_about_where_it_formed(dimensions):
    """Amplitude v / omega_n to 2 %: the spring is the JKR law linearised at equilibrium
    (k_n, exact to first order in the amplitude, 2e-2 delta_0 here) and the maximum is
    sampled once per step (~150 steps per period)."""
    dists, kinetic, k0, formed_at, sim = touching_pair("dissipated", dimensions)
    books = sim.books()
    released = -books["dissipated"]["contact_formation"]
    assert released > 1000 * k0
    assert books["dissipated"]["snap_in"] == approx(released, rel=1e-12)
    assert kinetic.max() <= k0 * (1 + 1e-3)
    omega_n = 2 * math.pi / time_unit(sim.scene.material, R)
    amplitude = 0.5 * (dists.max() - dists.min())
    assert amplitude == approx(V / omega_n, rel=0.02)
    assert 0.5 * (dists.max() + dists.min()) == approx(formed_at, rel=1e-6)
    # Born without force, the contact makes no event error: the books close to Verlet's own error.
    assert books["balance_error"] < 1e-3


def test_3d_kernel_compiles_the_offset_laws_only_for_dissipated():
    """A 3D scene without ``snap_in: dissipated`` compiles no offset law and has no offset slot;
    with it, JKR and the rough contact (which inherits the choice) compile both offset laws."""
    from grainsim.contact import kernel_models
    from grainsim.kernel.codegen import kernel_source
    from grainsim_jkr.model import MODEL as JKR
    from grainsim_jkr.model import JKRParams
    from grainsim_rough.model import MODEL as ROUGH
    from grainsim_rough.model import RoughParams

    def records(snap_in):
        models = [(JKR.in_dimensions(3), JKRParams(snap_in=snap_in)), (ROUGH.in_dimensions(3), RoughParams())]
        return kernel_models(models, 0)

    def source(snap_in):
        return kernel_source(records(snap_in), 0, dimensions=3)

    assert "_dissipated" not in source("motion")
    assert all("offset" not in model.slots for model in records("motion"))
    assert source("dissipated").count("import force_dissipated") == 2
    assert source("dissipated").count("import energy_dissipated") == 2
    assert all(model.slots[-1] == "offset" and "steady_force" not in model.functions for model in records("dissipated"))
