"""3D aggregates: quaternions, BCCA and BPCA with spheres (exact first touch, contacts, draws,
isotropy, fractal dimensions), the rest projection, the Aggregate's 3D operations."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from grainsim.aggregates import (
    Aggregate,
    arrival_fractal_dimension,
    bcca,
    bpca,
    fractal_dimension,
    growth_fractal_dimension,
    hierarchical_fractal_dimension,
    info,
)
from grainsim.aggregates.quaternion import (
    multiply,
    multiply_jit,
    rotate_jit,
    rotation_matrix,
    uniform_direction_jit,
    uniform_rotation_jit,
)
from grainsim.aggregates.rest import aggregate_at_rest

R = 0.1e-6
JKR_DISTANCE = 2 * R - 1.02e-9
NECK_DISTANCE = 2 * R


def body_frame_offsets(agg):
    """Every contact's offset x_j - x_i in grain i's body frame: unchanged by any rigid turn."""
    i, j = agg.contacts.T
    offsets = agg.positions[j] - agg.positions[i]
    return np.array([rotation_matrix(agg.angles[a]).T @ v for a, v in zip(i, offsets)])


# --------------------------------------------------------------------------- quaternions


def test_uniform_directions_are_isotropic():
    """20 000 directions: mean 0 and second moments I / 3; each component's standard error is
    sqrt(1/3 / n) = 0.004 for the mean, ~0.002 for the moments: 5 of them as tolerance."""
    draws = np.random.default_rng(1).random((20_000, 2))
    u = np.array([uniform_direction_jit(a, b) for a, b in draws])
    assert np.allclose(np.linalg.norm(u, axis=1), 1.0, atol=1e-15)
    assert np.allclose(u.mean(axis=0), 0.0, atol=0.02)
    assert np.allclose(u.T @ u / len(u), np.eye(3) / 3, atol=0.01)


def test_uniform_rotations_have_the_haar_angle_distribution():
    """A uniform rotation's angle theta has density (1 - cos theta) / pi on [0, pi]: mean
    pi/2 + 2/pi = 2.2074 and P(theta < pi/2) = 1/2 - 1/pi = 0.1817 (standard errors 0.004 and
    0.003 at n = 20 000; tolerances 5 of them). Rotations about a fixed axis or with a uniform
    angle would give other numbers (e.g. mean pi/2)."""
    draws = np.random.default_rng(2).random((20_000, 3))
    q = np.array([uniform_rotation_jit(*d) for d in draws])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    theta = 2 * np.arccos(np.clip(np.abs(q[:, 0]), 0, 1))
    assert theta.mean() == pytest.approx(np.pi / 2 + 2 / np.pi, abs=0.02)
    assert np.mean(theta < np.pi / 2) == pytest.approx(0.5 - 1 / np.pi, abs=0.015)


def test_quaternion_turns_compose_and_match_the_matrix():
    rng = np.random.default_rng(3)
    q = np.array(uniform_rotation_jit(*rng.random(3)))
    r = np.array(uniform_rotation_jit(*rng.random(3)))
    v = rng.normal(size=3)
    assert np.allclose(rotate_jit(*q, *v), rotation_matrix(q) @ v, atol=1e-14)
    assert np.allclose(rotation_matrix(q) @ rotation_matrix(q).T, np.eye(3), atol=1e-14)
    rq = np.array(multiply_jit(*r, *q))
    # r q turns by q first, then by r.
    assert np.allclose(rotation_matrix(rq) @ v, rotation_matrix(r) @ (rotation_matrix(q) @ v), atol=1e-14)
    assert np.allclose(multiply(r, q[None, :])[0], rq, atol=1e-15)


# --------------------------------------------------------------------------- generators


@pytest.fixture(scope="module", params=[JKR_DISTANCE, NECK_DISTANCE], ids=["jkr", "neck"])
def aggregates_1024(request):
    d = request.param
    return [bcca(1024, R, d, seed=5, dimensions=3), bpca(1024, R, d, seed=5, dimensions=3)], d


def test_3d_aggregates_are_trees_with_exact_touches(aggregates_1024):
    """Every contact exactly at the contact distance (to rounding: 1e-12 R; measured 5e-14 R
    at 4096 grains), no pair closer (first touch exact), the contacts exactly the pairs within
    the distance (1 + 1e-9), one connected tree (N - 1 contacts)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    for agg in aggregates_1024[0]:
        d = aggregates_1024[1]
        assert agg.dimensions == 3 and agg.positions.shape == (1024, 3) and agg.angles.shape == (1024, 4)
        assert np.allclose(np.linalg.norm(agg.angles, axis=1), 1.0, atol=1e-15)
        assert np.allclose(agg.positions.mean(axis=0), 0.0, atol=1e-12 * R)
        i, j = agg.contacts.T
        assert np.all(i < j)
        assert np.max(np.abs(np.linalg.norm(agg.positions[i] - agg.positions[j], axis=1) - d)) <= 1e-12 * R
        assert not cKDTree(agg.positions).query_pairs(d * (1 - 1e-9))
        within = cKDTree(agg.positions).query_pairs(d * (1 + 1e-9), output_type="ndarray")
        assert {tuple(p) for p in within.tolist()} == {tuple(p) for p in agg.contacts.tolist()}
        assert len(agg.contacts) == 1023
        graph = coo_matrix((np.ones(1023), (i, j)), shape=(1024, 1024))
        assert connected_components(graph, directed=False)[0] == 1


def test_3d_bcca_keeps_clusters_as_consecutive_blocks():
    """Every level's clusters are consecutive grain blocks: the contacts inside the blocks of
    2^l grains number 2^l - 1 each (a connected tree per block)."""
    agg = bcca(256, R, JKR_DISTANCE, seed=8, dimensions=3)
    for size in (2, 8, 64):
        blocks_i, blocks_j = agg.contacts[:, 0] // size, agg.contacts[:, 1] // size
        inside = blocks_i[blocks_i == blocks_j]
        assert np.array_equal(np.bincount(inside, minlength=256 // size), np.full(256 // size, size - 1))


def test_3d_bcca_draws_in_the_documented_order():
    """Two grains: the first draws turn grain 0 (3), then grain 1 (3), then give the direction
    u (2); grain 1 arrives along u, so it ends behind grain 0 along u."""
    agg = bcca(2, R, JKR_DISTANCE, seed=11, dimensions=3)
    draws = np.random.default_rng(11).random(8)
    assert np.allclose(agg.angles[0], uniform_rotation_jit(*draws[0:3]), atol=1e-15)
    assert np.allclose(agg.angles[1], uniform_rotation_jit(*draws[3:6]), atol=1e-15)
    u = np.array(uniform_direction_jit(*draws[6:8]))
    assert (agg.positions[1] - agg.positions[0]) @ u < 0


def test_3d_same_seed_same_aggregate_bit_for_bit():
    for generator in (bcca, bpca):
        a, b = (generator(512, R, JKR_DISTANCE, seed=3, dimensions=3) for _ in range(2))
        c = generator(512, R, JKR_DISTANCE, seed=4, dimensions=3)
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.angles, b.angles)
        assert np.array_equal(a.contacts, b.contacts)
        assert not np.array_equal(a.positions, c.positions)


def test_3d_bcca_is_isotropic():
    """Over 32 seeds, each axis holds a third of the mean squared extent: per aggregate the
    fraction spreads by ~0.16 (elongated clusters), so the mean's standard error is 0.028 and
    the band +-0.12 is 4 of them. Shots confined to a plane would give ~0 on one axis."""
    fractions = []
    for seed in range(32):
        x = bcca(256, R, JKR_DISTANCE, seed=seed, dimensions=3).positions
        m = np.mean(x**2, axis=0)
        fractions.append(m / m.sum())
    assert np.allclose(np.mean(fractions, axis=0), 1 / 3, atol=0.12)


def test_2d_is_the_default_and_other_dimensions_are_refused():
    assert bcca(4, R, JKR_DISTANCE, seed=1).dimensions == 2
    for generator in (bcca, bpca):
        with pytest.raises(ValueError, match="dimensions must be 2 or 3"):
            generator(4, R, JKR_DISTANCE, seed=1, dimensions=4)


# --------------------------------------------------------------------------- fractal dimensions


def test_3d_bcca_fractal_dimension_near_the_literature():
    """Literature: about 1.9-2.0 for 3D BCCA (e.g. Mukai et al. 1992: D ~ 2). Measured here from the
    hierarchy (N ~ Rg^D over cluster levels from 16 grains): 1.88 +- 0.08 (mean and spread of
    single aggregates, 40 seeds at 4096 grains), so the mean of 8 aggregates has a standard
    error of 0.027; the band [1.78, 2.00] is 4 of them about 1.88 (and holds 1.9-2.0). 2D BCCA
    gives 1.48, a compact cluster 3. The correlation integral agrees within 0.1."""
    aggregates = [bcca(4096, R, JKR_DISTANCE, seed=seed, dimensions=3) for seed in range(1, 9)]
    hierarchy = np.mean([hierarchical_fractal_dimension(agg) for agg in aggregates])
    assert 1.78 <= hierarchy <= 2.00
    assert np.mean([fractal_dimension(agg) for agg in aggregates]) == pytest.approx(hierarchy, abs=0.1)


def test_3d_bpca_fractal_dimension_near_three():
    """BPCA tends to D = 3 (Mukai et al. 1992), slowly: N ~ Rg^D over the growth (the first n
    arrivals, n = 16 ... 4096) gives 2.89 +- 0.105 (20 seeds at 4096 grains), so the mean of 8
    has a standard error of 0.037; the band [2.74, 3.05] is 4 of them about 2.89."""
    dimension = np.mean([arrival_fractal_dimension(bpca(4096, R, JKR_DISTANCE, seed=seed, dimensions=3))
                         for seed in range(1, 9)])
    assert 2.74 <= dimension <= 3.05


def test_info_reports_dimensions_and_the_growth_fit():
    agg = bpca(256, R, JKR_DISTANCE, seed=1, dimensions=3)
    summary = info(agg)
    assert summary["dimensions"] == 3
    assert summary["growth_fractal_dimension"] == arrival_fractal_dimension(agg)
    assert growth_fractal_dimension(bcca(64, R, JKR_DISTANCE, seed=1, dimensions=3)) == hierarchical_fractal_dimension(
        bcca(64, R, JKR_DISTANCE, seed=1, dimensions=3))
    unknown = Aggregate(agg.positions, agg.radii, agg.angles, agg.contacts, provenance={"generator": "mine"})
    assert np.isnan(info(unknown)["growth_fractal_dimension"])


# --------------------------------------------------------------------------- at rest, Aggregate


@pytest.mark.parametrize("made_at", [JKR_DISTANCE, NECK_DISTANCE], ids=["jkr", "neck"])
def test_3d_aggregate_put_at_rest(made_at):
    """Put at the JKR rest distance (as the generators do): every contact at 2R - delta_0 to
    2e-12 R (REST_TOLERANCE 1e-12 of it, plus the centring's rounding), no other pair closer
    than 2R (where the kernel would open a contact), centred, orientations kept. Made at that
    distance already, only the pairs that ended between 2R - delta_0 and 2R move apart: by less
    than 0.01 R (delta_0 = 0.0102 R); made with necks (2R), every contact shrinks by delta_0."""
    made = bcca(1024, R, made_at, seed=8, dimensions=3)
    rest = aggregate_at_rest(made, JKR_DISTANCE, R)
    i, j = rest.contacts.T
    assert np.max(np.abs(np.linalg.norm(rest.positions[i] - rest.positions[j], axis=1) - JKR_DISTANCE)) < 2e-12 * R
    close = cKDTree(rest.positions).query_pairs(2 * R)
    assert close <= {tuple(p) for p in rest.contacts.tolist()}
    assert np.allclose(rest.positions.mean(axis=0), 0.0, atol=1e-12 * R)
    assert np.array_equal(rest.angles, made.angles)
    if made_at == JKR_DISTANCE:
        assert np.max(np.abs(rest.positions - made.positions)) < 0.01 * R
        # Some pairs did end within 2R (8 here), or this test would not test the projection.
        assert cKDTree(made.positions).query_pairs(2 * R) - {tuple(p) for p in made.contacts.tolist()}


def test_3d_rotation_turns_positions_and_orientations_together():
    agg = bcca(64, R, JKR_DISTANCE, seed=6, dimensions=3)
    turn = np.array(uniform_rotation_jit(0.3, 0.6, 0.9))
    turned = agg.rotated(turn)
    assert np.allclose(turned.centre_of_mass(), agg.centre_of_mass(), atol=1e-12 * R)
    # Rigid: pair distances and every contact's body-frame offset unchanged.
    assert np.allclose(body_frame_offsets(turned), body_frame_offsets(agg), atol=1e-12 * R)
    assert np.allclose(turned.positions - turned.centre_of_mass(),
                       (agg.positions - agg.centre_of_mass()) @ rotation_matrix(turn).T, atol=1e-12 * R)
    moved = agg.translated(R, -2 * R, 3 * R)
    assert np.allclose(moved.positions - agg.positions, [R, -2 * R, 3 * R])
    with pytest.raises(ValueError, match="3 lengths"):
        agg.translated(R, R)


@pytest.mark.parametrize(
    "angles, message",
    [(np.zeros(3), r"unit quaternions \(w, x, y, z\) of shape \(3, 4\)"),
     (np.full((3, 4), 0.6), r"unit quaternions \(\|q\| = 1")],
)
def test_3d_aggregate_needs_unit_quaternions(angles, message):
    with pytest.raises(ValueError, match=message):
        Aggregate(positions=np.zeros((3, 3)), radii=np.full(3, R), angles=angles, contacts=[])


# --------------------------------------------------------------------------- generator plugins


def context(dimensions, contact_distance=JKR_DISTANCE):
    from grainsim.generators import GeneratorContext
    from grainsim.material import Material

    return GeneratorContext(radius=R, contact_distance=contact_distance, material=Material(), seed=9,
                            dimensions=dimensions)


@pytest.mark.parametrize("name", ["bcca", "bpca"])
def test_generators_follow_the_scene_dimensions(name):
    from grainsim.generators.builtin import BallisticParams, BCCAParams, make_bcca, make_bpca

    params, make = (BCCAParams, make_bcca) if name == "bcca" else (BallisticParams, make_bpca)
    agg = make(params(grains=64), context(3))
    assert agg.dimensions == 3 and agg.n_grains == 64
    # At rest, as in 2D: contacts at the scene's rest distance, no other pair within 2R.
    i, j = agg.contacts.T
    assert np.max(np.abs(np.linalg.norm(agg.positions[i] - agg.positions[j], axis=1) - JKR_DISTANCE)) < 2e-12 * R
    assert cKDTree(agg.positions).query_pairs(2 * R) <= {tuple(p) for p in agg.contacts.tolist()}
    assert agg.provenance["seed"] == 9 and agg.provenance["parameters"]["dimensions"] == 3
    assert make(params(grains=64, dimensions=3), context(3)).positions.tobytes() == agg.positions.tobytes()
    assert make(params(grains=64), context(2)).dimensions == 2
    with pytest.raises(ValueError, match="the generator's dimensions is 3 but the scene is 2D"):
        make(params(grains=64, dimensions=3), context(2))
    for bad in (1, 4, 2.0, True, "3"):
        with pytest.raises(ValueError, match="dimensions must be 2 or 3"):
            params(grains=64, dimensions=bad)


def test_compacted_takes_three_dimensions_and_keeps_its_2d_cache_keys():
    """dimensions 3 is a parameter like another (its own cache key and file name); a 2D aggregate's
    key is the one it had before the parameter existed, whether dimensions is 2 or left out."""
    from grainsim.generators.compacted import CompactedParams, cache_key, cache_path
    from grainsim.material import MATERIALS

    params = CompactedParams(grains=64, growth_velocity=3.0, seed=1)
    # The key of this aggregate before the dimensions parameter existed.
    assert cache_key(params, R, MATERIALS["ice"]) == "469cc76c240271196f30"
    assert cache_key(CompactedParams(grains=64, growth_velocity=3.0, seed=1, dimensions=2), R, MATERIALS["ice"]) == (
        "469cc76c240271196f30")
    in_3d = CompactedParams(grains=64, growth_velocity=3.0, seed=1, dimensions=3)
    assert cache_key(in_3d, R, MATERIALS["ice"]) != "469cc76c240271196f30"
    assert cache_path(in_3d, R, MATERIALS["ice"]).name.startswith("compacted3d-N64-vg3-")


def test_file_generator_refuses_another_dimension(tmp_path):
    from grainsim.aggregates import save_aggregate
    from grainsim.errors import InputError
    from grainsim.generators.builtin import FileParams, make_file

    path = tmp_path / "b3.npz"
    save_aggregate(aggregate_at_rest(bcca(16, R, JKR_DISTANCE, seed=1, dimensions=3), JKR_DISTANCE, R), path)
    assert make_file(FileParams(str(path)), context(3)).dimensions == 3
    with pytest.raises(InputError, match="b3.npz: a 3D aggregate, but the scene is 2D"):
        make_file(FileParams(str(path)), context(2))


def test_generators_follow_the_dimensions_of_the_config_scene():
    """Without an explicit context dimensions, a generator follows the config's scene."""
    from types import SimpleNamespace

    from grainsim.generators import GeneratorContext
    from grainsim.generators.builtin import BCCAParams, make_bcca
    from grainsim.material import Material

    config = SimpleNamespace(scene_params=SimpleNamespace(dimensions=3))
    made = make_bcca(BCCAParams(grains=16), GeneratorContext(radius=R, contact_distance=JKR_DISTANCE,
                                                             material=Material(), seed=1, config=config))
    assert made.dimensions == 3
