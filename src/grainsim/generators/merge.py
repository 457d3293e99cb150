"""One merge of the compacted generator: DEM collisions of two clusters, and the rule that completes it.

A merge collides two clusters at a velocity V (:func:`collide`): random
orientations and impact parameter, a DEM run with non-sintered JKR contacts
until the product has settled (:class:`SettleWatch`), the largest fragment
put at rest. SPEC section 5 lets the largest product go on; at growth
velocities of ~7.5 m/s and more most collisions of small clusters lose
grains that way (module docstring of :mod:`grainsim.generators.compacted`),
and the aggregate ends far short of its ``grains``. :func:`merge` applies
the *completion rule* instead, which keeps every grain:

1. **first**: one collision at Vg. If its largest fragment holds every grain
   of both clusters, it goes on.
2. **retry**: otherwise the same two clusters collide again at Vg with new
   random orientations and a new impact parameter, up to ``retries`` times;
   the first complete product goes on. This is the source's procedure with
   a different draw: nothing in it but the random geometry changes.
3. **slower** (``fallback = "slower"``, the default): when every try at Vg
   came apart, the merge as first drawn (the orientations and impact
   parameter of step 1) is run at SLOWER_FACTOR x Vg, SLOWER_FACTOR^2 x Vg,
   ... (at most SLOWER_RUNGS slower velocities): the product is that
   merge at the highest velocity of this ladder that keeps both clusters
   together. Reusing the first draw keeps the fallback's geometry unbiased:
   a new draw per velocity would favour grazing impacts, the ones that
   stick (measured: docs/aggregates.md).
4. **first_touch**: should even the slowest rung come apart, the clusters are
   joined where they first touch in that same draw (the BCCA merge, the
   limit V -> 0).

A collision that comes apart is abandoned as soon as its fragments provably
cannot meet again (:func:`grainsim.analysis.outcome_is_final`), which is
what makes the retries cheap. ``fallback = "largest"`` instead keeps, after
the retries, the largest product of all tries (each run until settled):
with ``retries = 0`` that is the literal SPEC procedure, grains lost
included.

Every draw (the first, each retry) has its own random stream,
``numpy.random.default_rng([seed, level, merge, draw])``: an aggregate is
the same for the same seed, and two growth velocities share the draws of
every first try.

In 3D (clusters with (N, 3) positions) the same rule runs with the 3D
kernel: a draw turns both clusters by uniformly random rotations and draws
the offset across the line of motion (-x) as the 3D shots draw theirs
(:func:`_geometry3`); the collision, the settle watch and the rest
projection are the 2D ones in three coordinates.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import attrs
import numpy as np

from grainsim.aggregates import Aggregate
from grainsim.aggregates.rest import relax_to_rest

CHECK_INTERVAL_TN = 15.84
"""Time between settle checks, in the time unit T_n (100 t_c, the interval the
settle windows of docs/performance.md were measured with)."""
QUIET_CHECKS = 3
"""Consecutive quiet checks that make a merge settled."""
SETTLE_TOLERANCE = 1e-3
"""Largest growth of the dissipated energy between two quiet checks, as a fraction of E_ref."""
START_GAP_R = 0.02
"""Distance (in R, along x) the second cluster still travels before the first touch."""
SKIN_R = 0.2
"""Neighbour-list skin, in R (the run config's default)."""

FALLBACKS = ("slower", "largest")
"""What a merge does when 1 + retries collisions at Vg all came apart (module docstring)."""
SLOWER_FACTOR = 0.8
"""Ratio of two consecutive velocities of the "slower" ladder (0.64 in collision energy)."""
SLOWER_RUNGS = 12
"""Slower velocities tried before the first-touch merge: down to 0.8^12 = 0.07 Vg."""
RULES = ("first", "retry", "slower", "first_touch", "largest")
"""The rule that made a merge's product, in the order the rule tries them."""


# --------------------------------------------------------------------------- settling


class SettleWatch:
    """The settle criterion (module docstring of :mod:`grainsim.generators.compacted`), fed one check at a time.

    ``collision_energy`` is the kinetic energy of the collision in its
    centre-of-mass frame (J). After each :meth:`check`, ``streak`` counts the
    consecutive quiet checks, ``settled`` says whether it reached QUIET_CHECKS,
    ``apart`` whether the state holds several fragments that can never meet
    again, and ``labels`` holds the fragment labels of the state checked
    (0 = largest).
    """

    def __init__(self, collision_energy: float):
        self.collision_energy = float(collision_energy)
        self.streak = 0
        self.labels = None
        self.apart = False
        self._dissipated = 0.0
        self._events = 0

    @property
    def settled(self) -> bool:
        return self.streak >= QUIET_CHECKS

    def check(self, sim) -> bool:
        """Judge the simulation's current state; returns whether this check was quiet."""
        from grainsim.analysis import fragment_labels, outcome_is_final

        s = sim.state
        self.labels = fragment_labels(s.n_grains, s.pairs(), s.mass)
        channels = sim.ledger.channels()
        released = -channels.get("contact_formation", 0.0)
        dissipated = sum(value for name, value in channels.items() if name != "contact_formation")
        counts = sim.ledger.counts()
        events = counts.get("contacts_formed", 0) + counts.get("contacts_broken", 0)
        final = outcome_is_final(self.labels, s.pos, s.vel, s.mass, s.radius)
        self.apart = bool(final and self.labels.max() > 0)
        quiet = bool(
            events == self._events
            and dissipated - self._dissipated < SETTLE_TOLERANCE * (self.collision_energy + released)
            and final
        )
        self.streak = self.streak + 1 if quiet else 0
        self._dissipated, self._events = dissipated, events
        return quiet


# --------------------------------------------------------------------------- one collision


@attrs.define
class MergeSetup:
    """What every merge of one aggregate shares."""

    radius: float
    material: Any
    models: list
    dt: float
    time_unit: float
    """T_n (s), :func:`grainsim.timestep.time_unit`."""
    growth_velocity: float
    max_steps: int
    check_steps: int
    rest_distance: float
    seed: int
    retries: int
    fallback: str


def try_stream(seed: int, level: int, merge_index: int, draw: int) -> np.random.Generator:
    """The random stream of one draw of one merge (module docstring)."""
    return np.random.default_rng([seed, level, merge_index, draw])


def _geometry(a: Aggregate, b: Aggregate, reach: float, rng: np.random.Generator):
    """a and b turned by random angles, and an impact parameter drawn uniformly over the
    y offsets (centres of mass) at which b moving along -x can touch a: as BCCA draws them.
    Returns (a, b, impact parameter, grazing): grazing = |2u - 1|, u the impact parameter's
    place in its range (0: through the middle of the range, 1: at its edge). 3D clusters:
    :func:`_geometry3`."""
    if a.dimensions == 3:
        return _geometry3(a, b, reach, rng)
    a = a.rotated(rng.uniform(0.0, 2.0 * np.pi))
    b = b.rotated(rng.uniform(0.0, 2.0 * np.pi))
    ya = a.positions[:, 1] - a.positions[:, 1].mean()
    yb = b.positions[:, 1] - b.positions[:, 1].mean()
    low, high = ya.min() - yb.max() - reach, ya.max() - yb.min() + reach
    u = rng.uniform()
    return a, b, float(low + u * (high - low)), abs(2.0 * u - 1.0)


MAX_OFFSET_DRAWS = 100_000
"""Offsets drawn for one 3D draw before the clusters count as never touching (a hit takes a few)."""


def _geometry3(a: Aggregate, b: Aggregate, reach: float, rng: np.random.Generator):
    """:func:`_geometry` in 3D: a and b turned by uniformly random rotations (3 draws each, Shoemake),
    then the offset of b across the line of motion (-x), a (y, z) 2-vector, drawn (2 draws each)
    uniformly over the rectangle where the clusters' projections, each grain widened by reach / 2,
    can overlap, again until b moving along -x comes within ``reach`` of a: uniform over the
    offsets that give a touch, as the 3D shots draw theirs (:mod:`grainsim.aggregates.shots3d`; a
    cluster's projection has holes). Both are then turned together about x so that the offset
    lies along +y, where :func:`grainsim.scenes.place_pair` puts the impact parameter: the same
    collision seen turned. Grazing: the larger |2u - 1| of the offset's two places u in the
    rectangle (0 at its centre, 1 at an edge)."""
    from grainsim.aggregates.shots3d import HIT_MARGIN
    from grainsim.aggregates.touch import first_touch
    from grainsim.scenes import random_turn

    a = a.rotated(random_turn(rng, 3))
    b = b.rotated(random_turn(rng, 3))
    pa = a.positions - a.positions.mean(axis=0)
    pb = b.positions - b.positions.mean(axis=0)
    low = pa[:, 1:].min(axis=0) - pb[:, 1:].max(axis=0) - reach
    high = pa[:, 1:].max(axis=0) - pb[:, 1:].min(axis=0) + reach
    along = np.array([-1.0, 0.0, 0.0])
    for _ in range(MAX_OFFSET_DRAWS):
        u = rng.uniform(size=2)
        offset = low + u * (high - low)
        if np.isfinite(first_touch(pa, pb + np.array([0.0, *offset]), along, reach * (1.0 - HIT_MARGIN))[0]):
            break
    else:
        raise RuntimeError(f"no offset of {MAX_OFFSET_DRAWS} drawn lets the clusters touch: one fell apart")
    half = -0.5 * math.atan2(offset[1], offset[0])
    turn = np.array([math.cos(half), math.sin(half), 0.0, 0.0])
    return a.rotated(turn), b.rotated(turn), float(math.hypot(*offset)), float(np.abs(2.0 * u - 1.0).max())


def _cross_pairs(fixed: np.ndarray, moving: np.ndarray, threshold: float) -> np.ndarray:
    """(K, 2) pairs (i fixed, j moving) with centre distance <= threshold, in 2D or 3D."""
    from grainsim.aggregates.touch import pairs_within

    if fixed.shape[1] == 2:
        return pairs_within(fixed, moving, threshold)
    from scipy.spatial import cKDTree

    found = cKDTree(fixed).sparse_distance_matrix(cKDTree(moving), threshold, output_type="ndarray")
    return np.column_stack([found["i"], found["j"]]).astype(np.int64).reshape(-1, 2)


def _unit_orientations(angles: np.ndarray) -> np.ndarray:
    """2D angles into [0, 2 pi); 3D quaternions renormalised (the kernel keeps them unit to rounding)."""
    if angles.ndim == 2:
        return angles / np.linalg.norm(angles, axis=1, keepdims=True)
    return np.mod(angles, 2.0 * np.pi)


def _rest_product(positions, radii, angles, pairs, setup: MergeSetup):
    """The cluster at rest: every contact at the rest distance, no other pair within 2R
    (:func:`relax_to_rest`), centre at the origin; returns (aggregate, projection residual, largest shift)."""
    relaxed, residual = relax_to_rest(positions, pairs, setup.rest_distance, 2.0 * setup.radius)
    shift = float(np.linalg.norm(relaxed - positions, axis=1).max()) if len(positions) else 0.0
    product = Aggregate(positions=relaxed - relaxed.mean(axis=0), radii=radii, angles=_unit_orientations(angles),
                        contacts=pairs)
    return product, residual, shift


def collide(a: Aggregate, b: Aggregate, setup: MergeSetup, velocity: float, rng: np.random.Generator,
            on_check: Callable | None = None, give_up_apart: bool = False):
    """One DEM collision of a and b at ``velocity`` (m/s); returns (the relaxed largest
    fragment, facts about the collision). With ``give_up_apart`` the run stops as soon
    as the fragments can never meet again (the product is then incomplete anyway)."""
    from grainsim.scenes import place_pair
    from grainsim.simulation import Scene, Simulation

    radius = setup.radius
    a, b, impact, grazing = _geometry(a, b, 2.0 * radius, rng)
    placed = place_pair(a, b, velocity, impact, START_GAP_R * radius, touch_distance=2.0 * radius)
    n = len(placed.radii)
    scene = Scene(
        material=setup.material,
        models=setup.models,
        touch=0,
        pos=placed.pos,
        vel=placed.vel,
        phi=placed.phi,
        radius=placed.radii,
        mass=np.full(n, setup.material.grain_mass(radius)),
        pairs=placed.pairs,
        pair_models=np.zeros(len(placed.pairs), dtype=np.int64),
        reference_radius=radius,
        groups=placed.groups,
    )
    sim = Simulation(scene, setup.dt, SKIN_R * radius)
    watch = SettleWatch(sim.ledger.initial_kinetic)
    while sim.state.steps < setup.max_steps and not watch.settled and not (give_up_apart and watch.apart):
        sim.advance(min(setup.check_steps, setup.max_steps - sim.state.steps))
        watch.check(sim)
        if on_check is not None:
            on_check(sim.time / setup.time_unit, 2.0 * sim.state.n_contacts / n, watch.streak)
    s = sim.state
    keep = np.flatnonzero(watch.labels == 0)
    index = np.full(n, -1, dtype=np.int64)
    index[keep] = np.arange(len(keep))
    pairs = np.sort(s.pairs(), axis=1)
    pairs = index[pairs[(index[pairs[:, 0]] >= 0) & (index[pairs[:, 1]] >= 0)]]
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    # Kinetic energy left in the product, relative to its own centre-of-mass motion.
    vel = s.vel[keep] - s.vel[keep].mean(axis=0)
    residual_kinetic = 0.5 * float(np.sum(s.mass[keep, None] * vel**2)) + 0.5 * float(
        np.sum(s.inertia[keep] * s.spin_squares()[keep])
    )
    orientations = s.rot if sim.dimensions == 3 else s.phi
    product, rest_residual, shift = _rest_product(s.pos[keep], s.radius[keep], orientations[keep], pairs, setup)
    facts = {
        "settled": watch.settled,
        "grazing": grazing,
        "time_tn": sim.time / setup.time_unit,
        "steps": s.steps,
        "lost_grains": n - len(keep),
        "collision_energy_J": watch.collision_energy,
        "residual_kinetic_fraction": residual_kinetic / watch.collision_energy,
        "rest_residual_R": rest_residual / radius,
        "relax_shift_R": shift / radius,
        "energy_balance_error": sim.books()["balance_error"],
    }
    return product, facts


def first_touch_merge(a: Aggregate, b: Aggregate, setup: MergeSetup, rng: np.random.Generator):
    """a and b joined where b, moving along -x, first comes within the rest distance of a
    (random orientations and impact parameter as in :func:`collide`); returns (product, facts)."""
    from grainsim.scenes import place_pair

    a, b, impact, grazing = _geometry(a, b, setup.rest_distance, rng)
    placed = place_pair(a, b, 0.0, impact, 0.0, touch_distance=setup.rest_distance)
    na = a.n_grains
    cross = _cross_pairs(placed.pos[:na], placed.pos[na:], setup.rest_distance * (1.0 + 1e-9)) + [0, na]
    pairs = np.vstack([placed.pairs, cross])
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    product, rest_residual, shift = _rest_product(placed.pos, placed.radii, placed.phi, pairs, setup)
    facts = {
        "settled": True, "grazing": grazing, "time_tn": 0.0, "steps": 0, "lost_grains": 0, "collision_energy_J": 0.0,
        "residual_kinetic_fraction": 0.0, "rest_residual_R": rest_residual / setup.radius,
        "relax_shift_R": shift / setup.radius, "energy_balance_error": 0.0,
    }
    return product, facts


# --------------------------------------------------------------------------- the completion rule


def merge(a: Aggregate, b: Aggregate, setup: MergeSetup, level: int, merge_index: int, progress):
    """Merge a and b by the completion rule (module docstring); returns (product, facts).

    The facts are those of the collision that made the product (:func:`collide`),
    with ``steps`` summed over every try, plus ``rule`` (one of RULES),
    ``collisions`` (DEM runs made), ``retries`` (re-runs at Vg with a new draw
    after a collision came apart) and ``velocity`` (m/s; 0 for a first-touch merge).
    """
    complete = a.n_grains + b.n_grains
    tries, steps, best = 0, 0, None
    give_up_apart = setup.fallback == "slower"

    def run(velocity: float, draw: int):
        nonlocal tries, steps
        tries += 1
        progress.attempt(tries, velocity)
        stream = try_stream(setup.seed, level, merge_index, draw)
        product, facts = collide(a, b, setup, velocity, stream, progress.check, give_up_apart=give_up_apart)
        steps += facts["steps"]
        return product, facts

    for draw in range(1 + setup.retries):
        product, facts = run(setup.growth_velocity, draw)
        if product.n_grains == complete:
            return product, _merge_facts(facts, "retry" if draw else "first", tries, steps, setup.growth_velocity, setup)
        if best is None or product.n_grains > best[0].n_grains:
            best = (product, facts)
    if setup.fallback == "largest":
        product, facts = best
        return product, _merge_facts(facts, "largest", tries, steps, setup.growth_velocity, setup)
    for rung in range(1, 1 + SLOWER_RUNGS):
        velocity = setup.growth_velocity * SLOWER_FACTOR**rung
        product, facts = run(velocity, 0)
        if product.n_grains == complete:
            return product, _merge_facts(facts, "slower", tries, steps, velocity, setup)
    product, facts = first_touch_merge(a, b, setup, try_stream(setup.seed, level, merge_index, 0))
    return product, _merge_facts(facts, "first_touch", tries, steps, 0.0, setup)


def _merge_facts(facts, rule, tries, steps, velocity, setup):
    return {
        **facts, "steps": steps, "rule": rule, "collisions": tries,
        "retries": min(tries, 1 + setup.retries) - 1, "velocity": velocity,
    }
