"""A 3D collision of two 3D BCCA aggregates through the config path (issue 15): the scene built
from configs/3d/bcca_nonsintered.yaml, shrunk to 2 x 32 grains and a short run."""

from pathlib import Path

import numpy as np
import pytest

import grainsim
from grainsim.errors import ConfigError
from grainsim.api import prepare
from grainsim.scenes import scene_models
from grainsim.testing import momenta, run_with_momenta

CONFIG = Path(__file__).parent.parent / "configs" / "3d" / "bcca_nonsintered.yaml"
R = 0.1e-6

# 2 R of impact parameter turns the collision off-axis, so the orbital angular momentum is not zero;
# at 10 m/s the aggregates close 0.12 R per T_n: 60 T_n (9500 steps) takes them through their first
# contacts and into each other.
SMALL = ["collision.aggregates=[{generator: bcca, grains: 32}]", "collision.impact_parameter=2", "run.max_time=60"]


@pytest.fixture(scope="module")
def config():
    return grainsim.load_config(CONFIG, overrides=SMALL)


@pytest.fixture(scope="module")
def collided(config):
    """(initial state's momenta, scales, the result of the run)."""
    return run_with_momenta(config)


def test_aggregates_start_3d_turned_and_at_rest(config):
    """Both aggregates are 3D (they span z), turned by their random rotations (no grain keeps the
    identity orientation the generator gives them), every initial contact at the JKR rest
    distance 2R - delta_0 (1e-9 R: the generator's rest projection and a rigid turn), and the
    contacts carry no elastic energy."""
    sim, _ = prepare(config)
    s = sim.state
    assert s.pos.shape == (64, 3) and s.rot.shape == (64, 4)
    for group in (slice(0, 32), slice(32, 64)):
        assert np.ptp(s.pos[group, 2]) > 2 * R
        assert np.all(np.abs(s.rot[group, 0]) < 1.0 - 1e-6)
    assert np.allclose(np.linalg.norm(s.rot, axis=1), 1.0, rtol=0, atol=1e-14)
    models, _, _ = scene_models(config)
    model, params = models[0]
    rest = model.rest_distance(params, config.material, R, R)
    pairs = s.pairs()
    assert len(pairs) == 62  # two trees of 32 grains
    d = np.linalg.norm(s.pos[pairs[:, 0]] - s.pos[pairs[:, 1]], axis=1)
    assert np.abs(d - rest).max() < 1e-9 * R
    books = sim.books()
    assert sum(books["elastic"].values()) < 1e-12 * books["kinetic_translational"]


def test_momenta_conserved_through_the_collision(collided):
    """Pairwise forces and rotation-invariant contact energies (docs/physics.md, "JKR in 3D"):
    linear and angular momentum hold through the first contacts to rounding, 1e-12 of their
    scales (sum of m |v|, sum of m |r| |v|), as for the hand-made 3D clusters of test_dim3."""
    p0, l0, pscale, lscale, result = collided
    assert result.summary["events"]["contacts_formed"] > 0
    p1, l1 = momenta(result.simulation.state)
    assert np.abs(l0).max() > 1e-3 * lscale  # off-axis: something to conserve
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale


def test_books_close_and_observers_report(collided):
    """The energy books close and the fragments and outcome observers report sane values. Contact
    events make the balance error first order in dt (docs/physics.md, "JKR contact"): the 2D
    non-sintered runs at this time step reach 5e-4 (docs/accuracy.md); this one, with eight
    contacts formed and one broken, 1.4e-3; 5e-3 leaves room for another seed's events, not for a
    channel left out of the books (each is a few per cent of the kinetic energy here)."""
    s = collided[-1].summary
    assert s["dimensions"] == 3 and s["grains"] == 64
    assert s["max_energy_balance_error"] < 5e-3
    fractions = s["energy_fractions"]
    assert abs(sum(v for k, v in fractions.items() if k != "kinetic_rotational") - 1.0) <= s["energy_balance_error"] + 1e-9
    assert fractions["rolling_friction"] > 0 and fractions["twisting_friction"] > 0  # the 3D law's channel
    assert s["outcome"] in ("sticking", "bouncing", "fragmentation")
    assert 0.0 <= s["sticking_efficiency"] <= 1.0
    assert sum(s["fragment_grains"]) == 64 and s["fragments"] == len(s["fragment_grains"])
    assert s["largest_fragment_mass_fraction"] == pytest.approx(max(s["fragment_grains"]) / 64)
    # Met and held together at 10 m/s: one fragment, as the contacts formed say.
    assert s["fragments"] == 1 and s["outcome"] == "sticking"


@pytest.mark.parametrize("dimensions, spec, key, message", [
    (3, "{generator: bcca, grains: 32, dimensions: 2}", "collision.aggregates.0.dimensions", "scene is 3D"),
    (2, "{generator: bpca, grains: 32, dimensions: 3}", "collision.aggregates.0.dimensions", "scene is 2D"),
    (3, "{generator: compacted, grains: 32, dimensions: 2}", "collision.aggregates.0.dimensions", "scene is 3D"),
])
def test_aggregates_of_other_dimensions_are_refused_at_load_time(dimensions, spec, key, message):
    """An aggregate must have the scene's dimensions: refused when the config loads, naming the key
    (before, the generator refused it while the scene was built, naming nothing)."""
    with pytest.raises(ConfigError, match=message) as info:
        grainsim.load_config(CONFIG, overrides=[f"collision.dimensions={dimensions}", f"collision.aggregates=[{spec}]"])
    assert key in str(info.value)


def test_an_aggregate_file_of_other_dimensions_is_refused_at_load_time(tmp_path):
    from grainsim.aggregates import bcca, save_aggregate

    save_aggregate(bcca(8, R, 1.99 * R, 1, 2), tmp_path / "flat.npz")
    with pytest.raises(ConfigError, match="a 2D aggregate, but the scene is 3D") as info:
        grainsim.load_config(CONFIG, overrides=[f"collision.aggregates=[{{generator: file, path: {tmp_path / 'flat.npz'}}}]"])
    assert "collision.aggregates.0.path" in str(info.value)
