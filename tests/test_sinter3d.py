"""A sintered 3D collision through the config path (issue 15): configs/3d/bcca_beta07.yaml shrunk
to 2 x 16 grains, fast enough to break necks within a short run."""

from pathlib import Path

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.testing import momenta, run_with_momenta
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
