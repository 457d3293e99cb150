"""Collision-compacted aggregates, the rest projection, the cache, and aggregates at rest in the kernel."""

import hashlib

import attrs
import llvmlite.binding
import numpy as np
import pytest
from scipy.spatial import cKDTree

import grainsim
from grainsim.aggregates import bcca, bpca, mean_contacts_per_grain
from grainsim.generators import GeneratorContext
from grainsim.generators import compacted as cmod
from grainsim.generators.builtin import BCCAParams, make_bcca
from grainsim.generators.compacted import CompactedParams, compacted, compacted_cached
from grainsim.generators import merge as merge_module
from grainsim.generators.merge import (
    QUIET_CHECKS,
    RULES,
    SLOWER_FACTOR,
    SLOWER_RUNGS,
    MergeSetup,
    SettleWatch,
    first_touch_merge,
    try_stream,
)
from grainsim.aggregates.rest import relax_to_rest
from grainsim.material import Material
from grainsim.scenes import SCENES, place_pair
from grainsim.simulation import Scene, Simulation
from grainsim.state import SPHERE
from grainsim.timestep import choose_time_step
from test_2d_unchanged import RUNS_CPUS
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams

R = 0.1e-6
MATERIAL = Material()
MASS = MATERIAL.grain_mass(R)
REST = JKR.rest_distance(JKRParams(), MATERIAL, R, R)  # 2R - delta_0
MODELS = [(JKR, JKRParams())]
DT = choose_time_step(MODELS, MATERIAL, R, MASS, SPHERE * MASS * R**2, 0.05)[0]


@pytest.fixture(scope="module")
def slow_64():
    """64 grains grown at Vg = 1 m/s (seed 1); ~1-3 s."""
    return compacted(64, 1.0, R, MATERIAL, seed=1)


@pytest.fixture(scope="module")
def fast_64():
    """The same hierarchy (seed 1) grown at Vg = 5 m/s."""
    return compacted(64, 5.0, R, MATERIAL, seed=1)


def contact_lengths(agg):
    return np.linalg.norm(agg.positions[agg.contacts[:, 0]] - agg.positions[agg.contacts[:, 1]], axis=1)


def non_contact_pairs_within(agg, distance):
    pairs = {tuple(p) for p in cKDTree(agg.positions).query_pairs(distance, output_type="ndarray").tolist()}
    return pairs - {tuple(p) for p in agg.contacts.tolist()}


# --------------------------------------------------------------------------- the generator


def test_no_grain_is_lost_at_low_growth_velocity(slow_64):
    assert slow_64.n_grains == 64
    assert slow_64.provenance["lost_grains"] == 0
    assert all(level["lost_grains"] == 0 for level in slow_64.provenance["levels"])


def test_every_merge_settled_before_the_time_limit(slow_64, fast_64):
    for agg in (slow_64, fast_64):
        levels = agg.provenance["levels"]
        assert [level["level"] for level in levels] == [2, 3, 4, 5, 6]
        assert agg.provenance["all_settled"]
        assert all(level["settled"] == level["merges"] for level in levels)
        assert all(level["time_tn_max"] < agg.provenance["parameters"]["max_time"] for level in levels)


def test_product_is_one_cluster_with_every_contact_at_rest(slow_64, fast_64):
    from grainsim.analysis import fragment_labels

    for agg in (slow_64, fast_64):
        assert fragment_labels(agg.n_grains, agg.contacts).max() == 0
        assert np.allclose(contact_lengths(agg), REST, rtol=0, atol=1e-9 * R)
        # No other pair within 2R, where the kernel would open a contact.
        assert not non_contact_pairs_within(agg, 2 * R)


def test_contacts_per_grain_exceed_bcca_and_rise_with_growth_velocity(slow_64, fast_64):
    # BCCA aggregates are trees: 2 - 2/N = 1.97 contacts per grain. Every
    # compacted one is connected, hence at least that. Robustness: at 64 grains
    # Vg = 5 m/s gives 2.66-2.91 over seeds 1-6 (each merge closes many loops),
    # Vg = 1 m/s 2.00-2.16 (at most a few loops); the thresholds sit 0.4 below
    # the smallest gap, and both runs share the seed, i.e. the same random
    # draws of every first try.
    tree = 2 - 2 / 64
    z_slow, z_fast = mean_contacts_per_grain(slow_64), mean_contacts_per_grain(fast_64)
    assert z_slow >= tree
    assert z_fast > tree + 0.3
    assert z_fast > z_slow + 0.25


AT_20_DIGEST = "b61a83e65ad0813ffd6f4c3a08f632ad"
"""aggregate_digest of compacted(8, 20 m/s, seed 4), made on the commit before the 3D growth
collisions (6f4f413) on a skylake-avx512 machine, and the same on znver3 (9cafd67): the 2D aggregates stay
bit for bit what they were (on the RUNS_CPUS)."""


def aggregate_digest(agg) -> str:
    """SHA-256 (first 32 hex digits) of an aggregate's positions, orientations and contacts."""
    h = hashlib.sha256()
    for array in (agg.positions, agg.angles, agg.contacts):
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()[:32]


def test_same_seed_same_aggregate():
    # At 20 m/s the completion rule retries and slows down (checked below), so
    # every path of the rule is covered by the seeded streams.
    a = compacted(8, 20.0, R, MATERIAL, seed=4)
    b = compacted(8, 20.0, R, MATERIAL, seed=4)
    assert a.provenance["retries"] > 0
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.contacts, b.contacts)
    assert a.provenance["rules"] == b.provenance["rules"]
    if llvmlite.binding.get_host_cpu_name() in RUNS_CPUS:
        assert aggregate_digest(a) == AT_20_DIGEST


# --------------------------------------------------------------------------- the completion rule at 20 m/s


@pytest.fixture(scope="module")
def at_20():
    """32 grains grown at Vg = 20 m/s (seed 1), by default and by the literal SPEC procedure."""
    return compacted(32, 20.0, R, MATERIAL, seed=1), compacted(32, 20.0, R, MATERIAL, seed=1, retries=0,
                                                                 fallback="largest")


def test_every_grain_is_kept_at_20_m_s(at_20):
    """The source grew 1024-grain aggregates at up to 20 m/s. One collision per
    merge with the largest product going on (retries = 0, fallback = "largest",
    the generator before the completion rule) keeps 3 of 32 grains at 20 m/s
    with this seed: most 2 + 2 merges bounce or fragment (about 1 in 50 sticks).
    The default rule must deliver all 32, and can only do so by firing."""
    agg, literal = at_20
    assert literal.n_grains < 16 and literal.provenance["lost_grains"] == 32 - literal.n_grains
    assert literal.provenance["rules"]["largest"] > 0
    assert agg.n_grains == 32 and agg.provenance["lost_grains"] == 0
    rules = agg.provenance["rules"]
    assert rules["retry"] + rules["slower"] > 0 and rules["largest"] == 0


def test_the_20_m_s_product_is_one_cluster_at_rest(at_20):
    from grainsim.analysis import fragment_labels

    agg, _ = at_20
    assert fragment_labels(agg.n_grains, agg.contacts).max() == 0
    assert np.allclose(contact_lengths(agg), REST, rtol=0, atol=1e-9 * R)
    assert not non_contact_pairs_within(agg, 2 * R)


def test_provenance_counts_every_merge_once(at_20):
    prov = at_20[0].provenance
    levels = prov["levels"]
    assert [level["merges"] for level in levels] == [8, 4, 2, 1]
    for level in levels:
        assert sum(level["rules"].values()) == level["merges"]
        assert level["grains_out"] == level["grains_in"] and level["lost_grains"] == 0
        # Every merge ran its first collision; the retries are among the collisions.
        assert level["merges"] + level["retries"] <= level["collisions"]
        assert 0.0 <= level["velocity_min"] <= 20.0
    assert prov["rules"] == {rule: sum(level["rules"][rule] for level in levels) for rule in RULES}
    assert prov["collisions"] == sum(level["collisions"] for level in levels)
    # The slower fallback lowers the velocity of some merges, never raises one.
    assert 0.0 < prov["effective_growth_velocity"] < 20.0
    assert prov["effective_growth_energy_ratio"] < prov["growth_energy_ratio"]


# --------------------------------------------------------------------------- the completion rule, scripted


class ScriptedCollide:
    """Stands in for merge.collide: the tries listed in ``complete_at`` (counted from 1)
    keep both clusters, the others lose grains. Records (velocity, random state) per try."""

    def __init__(self, complete, partial, complete_at=()):
        self.complete, self.partial, self.complete_at = complete, partial, set(complete_at)
        self.calls = []

    def __call__(self, a, b, setup, velocity, rng, on_check=None, give_up_apart=False):
        self.calls.append((velocity, rng.bit_generator.state["state"]["state"], give_up_apart))
        product = self.complete if len(self.calls) in self.complete_at else self.partial
        facts = {"steps": 10, "lost_grains": a.n_grains + b.n_grains - product.n_grains, "grazing": 0.5}
        return product, facts


@pytest.fixture
def pair():
    a, b = bcca(4, R, REST, seed=1), bcca(4, R, REST, seed=2)
    return a, b, bcca(8, R, REST, seed=3), bpca(6, R, REST, seed=4)


def scripted_setup(fallback="slower", retries=3):
    return MergeSetup(radius=R, material=MATERIAL, models=MODELS, dt=DT, time_unit=1.0, growth_velocity=10.0,
                      max_steps=1, check_steps=1, rest_distance=REST, seed=5, retries=retries, fallback=fallback)


def draw_state(draw):
    return try_stream(5, 3, 7, draw).bit_generator.state["state"]["state"]


@pytest.mark.parametrize(
    "complete_at, rule, velocities, draws",
    [
        ((1,), "first", [10.0], [0]),
        ((3,), "retry", [10.0] * 3, [0, 1, 2]),
        # All 1 + 3 draws at Vg come apart; the first draw goes on at 0.8 Vg, then 0.64 Vg.
        ((6,), "slower", [10.0] * 4 + [8.0, 6.4], [0, 1, 2, 3, 0, 0]),
    ],
)
def test_completion_rule_order(monkeypatch, pair, complete_at, rule, velocities, draws):
    a, b, complete, partial = pair
    collide = ScriptedCollide(complete, partial, complete_at)
    monkeypatch.setattr(merge_module, "collide", collide)
    product, facts = merge_module.merge(a, b, scripted_setup(), 3, 7, cmod._NoProgress())
    assert product is complete
    assert facts["rule"] == rule
    assert [v for v, _, _ in collide.calls] == pytest.approx(velocities)
    assert [state for _, state, _ in collide.calls] == [draw_state(d) for d in draws]
    assert facts["collisions"] == len(velocities) and facts["steps"] == 10 * len(velocities)
    assert facts["retries"] == min(len(velocities), 4) - 1
    assert facts["velocity"] == pytest.approx(velocities[-1])
    assert all(give_up for _, _, give_up in collide.calls)  # a failed try stops once apart


def test_completion_rule_ends_with_a_first_touch_merge(monkeypatch, pair):
    a, b, complete, partial = pair
    collide = ScriptedCollide(complete, partial)
    monkeypatch.setattr(merge_module, "collide", collide)
    product, facts = merge_module.merge(a, b, scripted_setup(), 3, 7, cmod._NoProgress())
    assert len(collide.calls) == 4 + SLOWER_RUNGS
    assert collide.calls[-1][0] == pytest.approx(10.0 * SLOWER_FACTOR**SLOWER_RUNGS)
    assert facts["rule"] == "first_touch" and facts["velocity"] == 0.0 and facts["lost_grains"] == 0
    assert product.n_grains == 8


def test_largest_fallback_keeps_the_largest_product_of_the_tries(monkeypatch, pair):
    a, b, complete, partial = pair
    collide = ScriptedCollide(complete, partial)
    monkeypatch.setattr(merge_module, "collide", collide)
    product, facts = merge_module.merge(a, b, scripted_setup("largest", retries=2), 3, 7, cmod._NoProgress())
    assert product is partial and facts["rule"] == "largest" and facts["collisions"] == 3
    assert not any(give_up for _, _, give_up in collide.calls)  # each try runs until settled


def test_first_touch_merge_joins_two_clusters_at_rest():
    from grainsim.analysis import fragment_labels

    a, b = bcca(16, R, REST, seed=1), bcca(16, R, REST, seed=2)
    setup = scripted_setup()
    product, facts = first_touch_merge(a, b, setup, try_stream(1, 5, 0, 0))
    assert product.n_grains == 32 and facts["lost_grains"] == 0
    assert fragment_labels(32, product.contacts).max() == 0
    assert len(product.contacts) >= len(a.contacts) + len(b.contacts) + 1
    assert np.allclose(contact_lengths(product), REST, rtol=0, atol=1e-9 * R)
    assert not non_contact_pairs_within(product, 2 * R)


def test_dem_from_merges_small_clusters_at_first_touch():
    agg = compacted(16, 20.0, R, MATERIAL, seed=1, dem_from=8)
    assert [level["level"] for level in agg.provenance["levels"]] == [4]
    assert agg.provenance["parameters"]["dem_from"] == 8


@pytest.mark.parametrize(
    "change",
    [{"grains": 12}, {"grains": 0}, {"growth_velocity": 0.0}, {"growth_velocity": -1.0}, {"xi_c": 0.0},
     {"dem_from": 1}, {"dem_from": 6}, {"retries": -1}, {"retries": 1.5}, {"fallback": "faster"}],
)
def test_parameters_are_validated(change):
    with pytest.raises(ValueError):
        CompactedParams(**change)


# --------------------------------------------------------------------------- settling


def at_rest_scene(agg, velocity=None):
    n = agg.n_grains
    return Scene(
        material=MATERIAL,
        models=MODELS,
        touch=0,
        pos=agg.positions,
        vel=np.zeros((n, 2)) if velocity is None else velocity,
        phi=agg.angles,
        radius=agg.radii,
        mass=np.full(n, MASS),
        pairs=agg.contacts,
        pair_models=np.zeros(len(agg.contacts), dtype=np.int64),
    )


def test_settle_watch_settles_an_aggregate_at_rest(slow_64):
    sim = Simulation(at_rest_scene(slow_64), DT, 0.2 * R)
    watch = SettleWatch(collision_energy=64 * MASS / 4)
    for _ in range(QUIET_CHECKS):
        assert not watch.settled
        sim.advance(200)
        assert watch.check(sim)
    assert watch.settled


def watched_pair(velocity):
    """Two 16-grain BCCA clusters 2R apart, approaching at ``velocity`` (m/s; negative: receding)."""
    a = bcca(16, R, REST, seed=1)
    placed = place_pair(a, a, velocity, 0.0, 2 * R, touch_distance=2 * R)
    scene = Scene(
        material=MATERIAL, models=MODELS, touch=0, pos=placed.pos, vel=placed.vel, phi=placed.phi,
        radius=placed.radii, mass=np.full(32, MASS), pairs=placed.pairs,
        pair_models=np.zeros(len(placed.pairs), dtype=np.int64),
    )
    return Simulation(scene, DT, 0.2 * R), SettleWatch(collision_energy=16 * MASS / 4)


def test_settle_watch_waits_while_two_aggregates_approach():
    sim, watch = watched_pair(1.0)
    for _ in range(2 * QUIET_CHECKS):
        sim.advance(50)  # 2R at 1 m/s takes ~10^4 steps: still in free flight
        assert not watch.check(sim)
        assert not watch.apart
    assert not watch.settled


def test_settle_watch_sees_receding_clusters_apart():
    sim, watch = watched_pair(-1.0)
    sim.advance(50)
    watch.check(sim)
    assert watch.apart and watch.labels.max() == 1


def test_place_pair_stops_the_gap_short_of_the_first_touch():
    a, b = bcca(32, R, REST, seed=2), bcca(32, R, REST, seed=3)
    gap = 0.05 * R
    placed = place_pair(a, b, 1.0, 3 * R, gap, touch_distance=2 * R)
    left, right = placed.pos[:32], placed.pos[32:]
    assert np.min(np.linalg.norm(left[:, None] - right[None], axis=2)) > 2 * R
    # Moving b by the gap along -x makes the closest cross pair touch exactly.
    moved = right - [gap, 0.0]
    assert np.min(np.linalg.norm(left[:, None] - moved[None], axis=2)) == pytest.approx(2 * R, rel=1e-9)
    assert np.allclose(placed.vel[:32], [0.5, 0.0]) and np.allclose(placed.vel[32:], [-0.5, 0.0])


def test_place_pair_reports_a_miss():
    a = bcca(4, R, REST, seed=1)
    with pytest.raises(ValueError, match="never touch"):
        place_pair(a, a, 1.0, 100 * R, 0.0, touch_distance=2 * R)


# --------------------------------------------------------------------------- rest projection


def test_relax_to_rest_makes_a_perturbed_loop_equilateral():
    # A square loop with sides off by up to 1 %: a loop of equal sides always exists.
    rng = np.random.default_rng(0)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float) * REST + rng.normal(0, 0.01 * R, (4, 2))
    contacts = np.array([[0, 1], [1, 2], [2, 3], [0, 3]])
    positions, residual = relax_to_rest(square, contacts, REST, 2 * R)
    assert residual <= 1e-12 * REST
    lengths = np.linalg.norm(positions[contacts[:, 0]] - positions[contacts[:, 1]], axis=1)
    assert np.allclose(lengths, REST, rtol=0, atol=1e-9 * R)
    # The diagonals are not contacts: kept at least 2R apart.
    assert np.linalg.norm(positions[0] - positions[2]) > 2 * R
    assert np.linalg.norm(positions[1] - positions[3]) > 2 * R


def test_relax_to_rest_pushes_a_near_pair_out_to_2r():
    # Three grains in a chain folded so that the ends sit between 2R - delta_0 and 2R.
    angle = 2 * np.arcsin(0.5 * 1.995 * R / REST)
    positions = np.array([[0.0, 0.0], [REST, 0.0], [REST - REST * np.cos(angle), REST * np.sin(angle)]])
    contacts = np.array([[0, 1], [1, 2]])
    assert np.linalg.norm(positions[0] - positions[2]) < 2 * R
    relaxed, _ = relax_to_rest(positions, contacts, REST, 2 * R)
    assert np.linalg.norm(relaxed[0] - relaxed[2]) >= 2 * R
    assert np.allclose(np.linalg.norm(relaxed[[0, 1]] - relaxed[[1, 2]], axis=1), REST, rtol=0, atol=1e-9 * R)


# --------------------------------------------------------------------------- at rest in the kernel


def max_kinetic_over(agg, steps=10_000, every=100):
    sim = Simulation(at_rest_scene(agg), DT, 0.2 * R)
    peak = 0.0
    for _ in range(steps // every):
        sim.advance(every)
        peak = max(peak, sum(sim.ledger.kinetic(sim.state)))
    return peak, sim.state.n_contacts


def one_metre_per_second_collision(agg):
    """Kinetic energy of two such aggregates colliding at 1 m/s: 2 x (N m / 2)(0.5 m/s)^2."""
    return 2 * 0.5 * agg.n_grains * MASS * 0.5**2


def bcca_generator(seed):
    """BCCA as configs get it: through the generator plugin, which puts it at rest."""
    context = GeneratorContext(radius=R, contact_distance=REST, material=MATERIAL, seed=seed)
    return make_bcca(BCCAParams(grains=256, seed=seed), context)


@pytest.mark.parametrize(
    "make",
    [
        pytest.param(lambda: [bcca_generator(seed) for seed in (1, 2, 3)], id="bcca"),
    ],
)
def test_fresh_jkr_aggregate_at_rest_holds_no_spurious_energy(make):
    for agg in make():
        peak, contacts = max_kinetic_over(agg)
        assert contacts == len(agg.contacts)
        assert peak < 1e-3 * one_metre_per_second_collision(agg)


def test_compacted_aggregate_at_rest_holds_no_spurious_energy(fast_64):
    peak, contacts = max_kinetic_over(fast_64)
    assert contacts == len(fast_64.contacts)
    assert peak < 1e-3 * one_metre_per_second_collision(fast_64)


# --------------------------------------------------------------------------- cache and plugin


@pytest.fixture
def cache(tmp_path, monkeypatch):
    root = tmp_path / "aggregates"
    root.mkdir()
    monkeypatch.setattr(cmod, "aggregate_cache", lambda: root)
    return root


def test_cache_returns_the_saved_aggregate_and_keys_on_parameters(cache):
    params = CompactedParams(grains=4, growth_velocity=2.0, seed=3)
    made, path, hit = compacted_cached(params, R, MATERIAL)
    assert not hit and path.parent == cache and path.exists()
    again, path_again, hit_again = compacted_cached(params, R, MATERIAL)
    assert hit_again and path_again == path
    assert np.array_equal(again.positions, made.positions) and again.provenance == made.provenance
    for other in (attrs.evolve(params, growth_velocity=3.0), attrs.evolve(params, xi_c=3e-9),
                  attrs.evolve(params, seed=4), attrs.evolve(params, retries=2),
                  attrs.evolve(params, fallback="largest")):
        assert cmod.cache_path(other, R, MATERIAL) != path
    assert cmod.cache_path(params, 2 * R, MATERIAL) != path
    assert cmod.cache_path(params, R, attrs.evolve(MATERIAL, gamma=0.2)) != path


def test_unreadable_cache_file_is_made_again(cache):
    params = CompactedParams(grains=4, growth_velocity=2.0, seed=3)
    cmod.cache_path(params, R, MATERIAL).write_bytes(b"not an archive")
    agg, _, hit = compacted_cached(params, R, MATERIAL)
    assert not hit and agg.n_grains == 4


def test_a_config_can_collide_compacted_aggregates(cache):
    config = grainsim.load_config(
        {
            "seed": 2,
            "scene": "collision",
            "collision": {"velocity": 1.0, "aggregates": [{"generator": "compacted", "grains": 8, "growth_velocity": 3}]},
            "contacts": {"touch": "jkr", "models": {"jkr": {}}},
        }
    )
    scene = SCENES["collision"].build(config)
    assert len(scene.radius) == 16
    assert list(cache.iterdir())  # both aggregates went through the cache
