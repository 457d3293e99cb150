"""Collision-compacted aggregates in 3D (issue 15, item 4): the growth collisions in the 3D kernel."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import grainsim
from grainsim.analysis import fragment_labels
from grainsim.generators.compacted import compacted
from grainsim.generators.merge import _geometry3, first_touch_merge, try_stream
from grainsim.material import Material
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams

R = 0.1e-6
MATERIAL = Material()
REST = JKR.rest_distance(JKRParams(), MATERIAL, R, R)  # 2R - delta_0


@pytest.fixture(scope="module")
def grown():
    """8 spheres grown at Vg = 1 m/s (seed 1), twice."""
    return compacted(8, 1.0, R, MATERIAL, seed=1, dimensions=3), compacted(8, 1.0, R, MATERIAL, seed=1, dimensions=3)


def test_3d_compacted_aggregate_is_one_cluster_at_rest(grown):
    agg = grown[0]
    assert agg.n_grains == 8 and agg.positions.shape == (8, 3) and agg.angles.shape == (8, 4)
    np.testing.assert_allclose(np.linalg.norm(agg.angles, axis=1), 1.0, atol=1e-12)
    assert fragment_labels(agg.n_grains, agg.contacts).max() == 0
    lengths = np.linalg.norm(agg.positions[agg.contacts[:, 0]] - agg.positions[agg.contacts[:, 1]], axis=1)
    np.testing.assert_allclose(lengths, REST, rtol=1e-9)
    close = {tuple(p) for p in cKDTree(agg.positions).query_pairs(2 * R, output_type="ndarray").tolist()}
    assert close <= {tuple(p) for p in agg.contacts.tolist()}  # no other pair would open a contact
    assert np.allclose(agg.positions.mean(axis=0), 0.0, atol=1e-12 * R)
    provenance = agg.provenance
    assert provenance["parameters"]["dimensions"] == 3 and provenance["lost_grains"] == 0
    assert provenance["all_settled"] and provenance["collisions"] >= 3  # 2 + 2, 2 + 2, 4 + 4 by DEM
    # Out of the plane: the 3D clusters are not flat.
    assert np.linalg.matrix_rank(agg.positions - agg.positions.mean(axis=0), tol=0.1 * R) == 3


def test_3d_compacted_aggregate_is_seeded(grown):
    a, b = grown
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.angles, b.angles)
    assert np.array_equal(a.contacts, b.contacts)


def test_3d_geometry_puts_the_offset_along_y_and_the_clusters_touch():
    """A 3D draw ends with the clusters turned so that the drawn offset is the impact parameter
    along y: moving b along -x at that offset reaches a; the first-touch merge joins them at rest."""
    from grainsim.aggregates import bcca
    from grainsim.aggregates.touch import first_touch

    a, b = bcca(8, R, REST, seed=1, dimensions=3), bcca(8, R, REST, seed=2, dimensions=3)
    for draw in range(5):
        ta, tb, impact, grazing = _geometry3(a, b, 2 * R, try_stream(3, 1, 0, draw))
        assert 0.0 <= grazing <= 1.0
        pa, pb = ta.positions - ta.positions.mean(axis=0), tb.positions - tb.positions.mean(axis=0)
        s, _, _ = first_touch(pa, pb + [0.0, impact, 0.0], np.array([-1.0, 0.0, 0.0]), 2 * R)
        assert np.isfinite(s)

    class Setup:
        radius, rest_distance = R, REST

    product, facts = first_touch_merge(a, b, Setup, try_stream(3, 1, 0, 0))
    assert product.n_grains == 16 and fragment_labels(16, product.contacts).max() == 0
    assert facts["rest_residual_R"] < 1e-9


def test_3d_geometry_is_the_drawn_collision_seen_turned():
    """The turn about x that puts the drawn (y, z) offset along +y is a rigid turn of the whole
    drawn collision about the line of motion: b, moving along -x from the turned placement, first
    touches a after the same travel (1e-9 R) and at the same pair of grains as from the drawn offset
    (the draw replayed from the same stream). A turn of the wrong sense or about the wrong centre
    would place another collision (issue 15: the 3D compacted aggregates at 5 m/s)."""
    from grainsim.aggregates import bcca
    from grainsim.aggregates.shots3d import HIT_MARGIN
    from grainsim.aggregates.touch import first_touch
    from grainsim.scenes import random_turn

    a, b = bcca(16, R, REST, seed=1, dimensions=3), bcca(16, R, REST, seed=2, dimensions=3)
    along, reach = np.array([-1.0, 0.0, 0.0]), 2 * R * (1.0 - HIT_MARGIN)
    for draw in range(8):
        ta, tb, impact, _ = _geometry3(a, b, 2 * R, try_stream(3, 1, 0, draw))
        rng = try_stream(3, 1, 0, draw)
        ra, rb = a.rotated(random_turn(rng, 3)), b.rotated(random_turn(rng, 3))
        pa, pb = ra.positions - ra.positions.mean(axis=0), rb.positions - rb.positions.mean(axis=0)
        low = pa[:, 1:].min(axis=0) - pb[:, 1:].max(axis=0) - 2 * R
        high = pa[:, 1:].max(axis=0) - pb[:, 1:].min(axis=0) + 2 * R
        while True:
            drawn = first_touch(pa, pb + [0.0, *(low + rng.uniform(size=2) * (high - low))], along, reach)
            if np.isfinite(drawn[0]):
                break
        qa, qb = ta.positions - ta.positions.mean(axis=0), tb.positions - tb.positions.mean(axis=0)
        turned = first_touch(qa, qb + [0.0, impact, 0.0], along, reach)
        assert turned[0] == pytest.approx(drawn[0], abs=1e-9 * R) and turned[1:] == drawn[1:]


def test_a_3d_config_takes_compacted_aggregates():
    config = grainsim.load_config({
        "scene": "collision",
        "collision": {"dimensions": 3, "aggregates": [{"generator": "compacted", "grains": 8, "growth_velocity": 1}]},
    })
    assert config.scene_resolved[0][1].dimensions is None  # follows the scene
