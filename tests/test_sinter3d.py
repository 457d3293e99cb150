"""A sintered 3D collision through the config path (issue 15): configs/3d/bcca_beta07.yaml shrunk
to 2 x 16 grains, fast enough to break necks within a short run; and the same collision with the
rough neck, configs/3d/bcca_rough_beta07.yaml, where contacts on the broken necks' caps are
claimed by the rough contact."""

from pathlib import Path

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.testing import momenta, run_with_momenta
from grainsim.timestep import max_steps, time_unit
from grainsim_jkr import law as jkr_law
from grainsim_sinter import geometry

CONFIG = Path(__file__).parent.parent / "configs" / "3d" / "bcca_beta07.yaml"
R = 0.1e-6

# At 50 m/s (E_k / E_sint = 1.7) the aggregates close 0.6 R per T_n: 15 T_n (4100 steps of the
# neck's time step) take them into each other, far enough to break a few necks; 1 R of impact
# parameter gives the orbital angular momentum something to be conserved.
SMALL = ["collision.aggregates=[{generator: bcca, grains: 16}]", "collision.velocity=50",
         "collision.impact_parameter=1", "run.max_time=15"]


@pytest.fixture(scope="module")
def config():
    return grainsim.load_config(CONFIG, overrides=SMALL)


@pytest.fixture(scope="module")
def collided(config):
    """(initial momenta and their scales, the run's result)."""
    return run_with_momenta(config)


def test_the_config_loads_with_its_promised_keys():
    """The full config: 3D, 2 x 1024 BCCA, beta 0.7, 10 m/s, and the necks observer."""
    full = grainsim.load_config(CONFIG)
    p = full.scene_params
    assert p.dimensions == 3 and p.velocity == 10.0
    assert [spec["grains"] for spec in p.aggregates] == [1024, 1024]
    assert full.sinter.beta == 0.7 and "necks" in full.observers


def test_sintered_scene_starts_with_necks_at_rest_and_shrunk_grains(config):
    """Every initial contact a neck at 2 R0 (1e-9 R: the generator's rest distance, then a rigid
    turn), carrying no energy; the grains carry R' = R0 (1 - 0.09) and the original mass."""
    sim, _ = prepare(config)
    s = sim.state
    assert s.pos.shape == (32, 3)
    pairs = s.pairs()
    assert len(pairs) == 30
    names = [model.name for model, _ in sim.scene.models]
    assert set(s.cmodel[: len(pairs)]) == {names.index("sinter")}
    d = np.linalg.norm(s.pos[pairs[:, 0]] - s.pos[pairs[:, 1]], axis=1)
    assert np.abs(d - 2 * R).max() < 1e-9 * R
    assert np.allclose(s.radius, R * (1 - geometry.shrinkage(0.7, "source")), rtol=1e-12)
    assert np.allclose(s.mass, config.material.grain_mass(R), rtol=1e-12)
    books = sim.books()
    assert sum(books["elastic"].values()) < 1e-12 * books["kinetic_translational"]


def test_necks_break_momenta_hold_and_books_close(collided):
    """Necks break (the observer reports them by mode, twisting included), linear and angular
    momentum hold to 1e-12 of their scales through the breaks and the JKR contacts that form,
    and the books close: a brittle break is an O(dt) event for velocity Verlet (docs/physics.md,
    "Sintered neck"), 1.2e-3 here with three necks broken; 5e-3 leaves room for another seed's
    events, not for a channel left out of the books (the break channels are 4-10 %)."""
    p0, l0, pscale, lscale, result = collided
    s = result.summary
    broken = s["broken_necks"]
    assert set(broken) == {"rolling", "sliding", "stretching", "twisting"}
    assert set(s["broken_necks_per_grain"]) == set(broken)
    assert sum(broken.values()) > 0
    for mode, count in broken.items():
        assert s["events"][f"necks_broken_{mode}"] == count
        assert (s["energy_fractions"][f"break_sintered_{mode}"] > 0) == (count > 0)
    p1, l1 = momenta(result.simulation.state)
    assert np.abs(l0).max() > 1e-3 * lscale
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale
    assert s["max_energy_balance_error"] < 5e-3
    assert s["outcome"] in ("sticking", "bouncing", "fragmentation")
    assert sum(s["fragment_grains"]) == 32



# --- the rough neck in the same collision: configs/3d/bcca_rough_beta07.yaml ------------------

ROUGH_CONFIG = CONFIG.parent / "bcca_rough_beta07.yaml"
SAMPLE_STEPS = 20
"""Steps between looks at the contacts. A rough contact here forms at tens of m/s and adheres
weakly (F_c through f R'): it lasts a few hundred steps, so the summary's end-of-run
``contacts_by_model`` rarely holds one, and no count of claims is kept; the run is sampled."""


@pytest.fixture(scope="module")
def rough_collided():
    """The rough config at the sintered test's 2 x 16 grains, 50 m/s, 1 R off-axis and 15 T_n, built
    by the config path (prepare: the same scene and time step as grainsim.run) and stepped in
    samples: (sim, initial momenta, their scales, samples holding a rough contact, the adhesive
    R* of the rough contacts seen)."""
    config = grainsim.load_config(ROUGH_CONFIG, overrides=SMALL)
    sim, _ = prepare(config)
    s = sim.state
    start = momenta(s)
    pscale = float(np.sum(s.mass * np.linalg.norm(s.vel, axis=1)))
    lscale = float(np.sum(s.mass * np.linalg.norm(s.pos, axis=1) * np.linalg.norm(s.vel, axis=1)))
    rough = sim.scene.model_id("rough")
    held, rstars = 0, set()
    total = max_steps(config, sim.dt, time_unit(config.material, config.grains.radius))
    while s.steps < total:
        sim.advance(min(SAMPLE_STEPS, total - s.steps))
        claimed = np.flatnonzero(sim.contact_models() == rough)
        held += len(claimed) > 0
        rstars.update(float(x) for x in s.cstate[jkr_law.RSTAR_ADH, claimed])
    return sim, start, (pscale, lscale), held, rstars


def test_rough_contacts_claimed_after_neck_breaks(rough_collided):
    """Necks break and leave caps (two per neck); rough contacts form on them (claimed: the config's
    only way to a rough contact), each with a rough adhesive radius, f R' / (1 + f) on one side or
    f R' / 2 on both (1e-12; JKR's would be R' / 2, 10 times larger); momenta hold to 1e-12 of
    their scales through breaks and claims; the books close to 5e-3 (brittle breaks are O(dt)
    events, as in the sintered test above)."""
    sim, (p0, l0), (pscale, lscale), held, rstars = rough_collided
    counts = sim.books()["counts"]
    broken = sum(counts[f"necks_broken_{mode}"] for mode in ("rolling", "sliding", "stretching", "twisting"))
    assert broken > 0 and counts["rough_sites"] == 2 * broken and counts["rough_sites_dropped"] == 0
    assert held > 0 and rstars
    rp = sim.state.radius[0]
    assert np.all(sim.state.radius == rp)  # one grain size: two possible rough R*
    f = sim.scene.models[sim.scene.model_id("rough")][1].f
    for rstar in rstars:
        assert min(abs(rstar - f * rp / (1 + f)), abs(rstar - f * rp / 2)) < 1e-12 * rstar, rstar
    p1, l1 = momenta(sim.state)
    assert np.abs(l0).max() > 1e-3 * lscale
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale
    assert sim.books()["balance_error"] < 5e-3
