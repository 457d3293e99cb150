"""Collision-compacted aggregates (SPEC section 5): BCCA's hierarchy, each merge a DEM collision.

Procedure
---------
Start from 2^k single grains. The singles are paired exactly as BCCA pairs
them (random orientations, first touch, the contact at its JKR rest distance
2R - delta_0): two single grains cannot restructure, and a DEM collision of
two singles above ~8 m/s would bounce (the kinetic energy exceeds E_break).
More generally the clusters below ``dem_from`` grains (default 2: the singles
only) are made by :func:`grainsim.aggregates.bcca` and put at rest (below).
Every later level pairs the clusters of the previous one (in order), and
each pair is merged by :func:`grainsim.generators.merge.merge`:

1. both clusters get a random orientation (rotation about their centre of
   mass); the impact parameter is drawn uniformly from the range where the
   clusters can touch (their y extents widened by 2R), as BCCA draws it;
2. they are placed with :func:`grainsim.scenes.place_pair` (the placement of
   the ``collision`` scene): centres of mass on the x axis, relative speed
   Vg (``growth_velocity``), zero total momentum, and the second cluster
   START_GAP_R grain radii (along x) short of the exact first touch, so no
   time is spent in free flight;
3. the collision runs in the DEM kernel with the non-sintered JKR contact
   (``grainsim_jkr``, parameters ``xi_c`` and the default sliding
   stiffness), time step ``dt_factor`` x the shortest JKR spring period
   (:func:`grainsim.timestep.choose_time_step`), until the product has
   *settled* (below) or ``max_time`` (in T_n, :func:`grainsim.timestep.time_unit`)
   has passed;
4. the largest fragment goes on (SPEC) when it holds every grain of both
   clusters. When it does not, the *completion rule* of
   :mod:`grainsim.generators.merge` applies: the merge is retried at Vg with
   new orientations and a new impact parameter (``retries`` times), then at
   velocities lowered step by step (``fallback = "slower"``, the default),
   then, as the V -> 0 limit, at first touch. So the aggregate holds exactly
   ``grains`` grains. Without the rule, collisions of small clusters
   (2 + 2, 4 + 4 grains) fragment from ~7.5 m/s up, and at 15-20 m/s nearly
   every merge halves the product: 1024 grains ended as a handful.
   ``fallback = "largest"`` with ``retries = 0`` is the literal SPEC
   procedure, losses included (counted in ``lost_grains``). ``dem_from``
   (e.g. 64) makes the small clusters by first touch instead; it is not the
   SPEC procedure either;
5. the product is *relaxed* to rest (below) and becomes a cluster of the next
   level.

Settled
-------
The JKR contact has no normal damping (SPEC section 2), so the vibration left
by a collision (and by the ~2.4e-17 J each new contact releases when it snaps
in at delta = 0) never decays: below the critical rolling and sliding
displacements the motion is elastic. A product that merged off-centre also
keeps spinning (its angular momentum is conserved). "Kinetic energy in the
centre-of-mass frame below a small fraction of the collision energy" is
therefore never reached; settling is judged on the structure instead. Every
CHECK_INTERVAL_TN T_n (100 t_c) the state is checked, and the merge has settled after
QUIET_CHECKS consecutive checks at which

* no two fragments can meet again (:func:`grainsim.analysis.outcome_is_final`),
* no contact formed or broke since the previous check, and
* the dissipated energy (rolling and sliding friction, contact breaking)
  grew by less than SETTLE_TOLERANCE x E_ref since the previous check, with
  E_ref the collision's kinetic energy plus the energy released by the
  contacts formed so far.

What is left is sub-threshold vibration and rigid rotation; removing it (the
relaxation below) acts like a damping applied once the collision is over.
The window is a choice, not a physical end point: an undamped product never
stops moving, and with xi_c = 30e-10 m (elastic rolling range 0.06 rad)
slow elastic swings of the two halves about their first contacts can still
close gaps of ~1 R long after: a 128 + 128 merge at 1 m/s, run on
undamped, formed 3 more contacts between 7000 and 25000 t_c (1100 and 4000
T_n) with no dissipation at all. Measured on 256-grain aggregates (3 seeds each, xi_c =
30e-10 m at 1 and 5 m/s, 2e-10 m at 3 m/s), windows of 300, 1000 and 3000
t_c (48, 158 and 475 T_n) give the same mean contact number within 0.03 (the seed-to-seed spread
is ~0.1), at 3 to 10 times the cost for the longest window.

Relaxed
-------
The settled product is put at rest: velocities are dropped, and its
positions are moved (by up to ~1e-2 R: vibration amplitude and stretched or
compressed contacts; recorded as ``relax_shift_R``) so that every
contact sits at its rest distance 2R - delta_0 exactly and no other pair is
closer than 2R (where the kernel would open a new contact), by
:func:`relax_to_rest`, a Gauss-Seidel projection on the contact lengths.
Loading the product into a new scene resets the contact pointers anyway
(rolling and sliding springs start unloaded), so this state holds no stored
energy at all: the next level (and any later collision) starts exactly at
rest, as SPEC section 5 asks of aggregates that carry JKR contacts. The
vibration energy this removes is recorded per level in the provenance
(``residual_kinetic_fraction``). A contact network that cannot be put at
equal lengths (over-constrained) keeps the projection's residual, also
recorded (``rest_residual_R``).

In 3D
-----
With ``dimensions: 3`` (or a 3D scene) the same procedure runs with spheres:
the first clusters are 3D BCCA (:func:`grainsim.aggregates.bcca` with
``dimensions=3``), each merge turns both clusters by uniformly random
rotations and draws the offset across the line of motion as a 2-vector
(:func:`grainsim.generators.merge._geometry3`), the collision runs in the
3D kernel with the 3D JKR law (rolling, sliding and twisting), and the
settle criterion, the completion rule and the rest projection are the 2D
ones in three coordinates. The time step is chosen from the 3D law's periods.

Cost and caching
----------------
The last levels dominate: a merge lasts some crossing times (cluster size /
Vg) plus the settling checks, and at high Vg the retries of the completion
rule come on top. :func:`compacted_cached` keeps every made
aggregate in ``<cache root>/aggregates/`` (:func:`grainsim.jit.cache_root`:
$GRAINSIM_CACHE_DIR or ~/.cache/grainsim), keyed by the parameters, R, the material, the grainsim
version and ALGORITHM.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from pathlib import Path

import attrs
import numpy as np

from grainsim.aggregates import Aggregate, load_aggregate, save_aggregate
from grainsim.aggregates.aggregate import make_provenance
from grainsim.aggregates.rest import REST_TOLERANCE, aggregate_at_rest, relax_to_rest
from grainsim.generators import config_dimensions, dimensions_parameter, generator_dimensions
from grainsim.generators.merge import CHECK_INTERVAL_TN, FALLBACKS, QUIET_CHECKS, RULES, MergeSetup, merge
from grainsim.jit import cache_root as jit_cache_root
from grainsim.validators import one_of, optional, positive, seed, stable_dt_factor

ALGORITHM = 2
"""Version of this procedure; part of the cache key. Bump it when a change alters the aggregates made.
2: the completion rule (retries, slower fallback), a random stream per draw, times in T_n."""

MAX_TIME_TN = 7920.0
"""Default longest simulated time of one merge, in T_n (50 000 t_c)."""


def _power_of_two(instance, attribute, value):
    if not isinstance(value, int) or isinstance(value, bool) or value < 1 or value & (value - 1):
        raise ValueError(f"{attribute.name} must be a power of two (1, 2, 4, ... 1024, ...), got {value!r}")


def _at_least_two(instance, attribute, value):
    _power_of_two(instance, attribute, value)
    if value < 2:
        raise ValueError(f"{attribute.name} must be at least 2, got {value!r}")


def _count(instance, attribute, value):
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise ValueError(f"{attribute.name} must be a whole number >= 0, got {value!r}")


@attrs.frozen
class CompactedParams:
    """Parameters of the collision-compacted generator (SPEC section 5)."""

    grains: int = attrs.field(default=1024, validator=_power_of_two)
    """Number of grains (a power of two: the BCCA hierarchy); delivered exactly unless fallback = "largest"."""
    growth_velocity: float = attrs.field(default=1.0, validator=positive)
    """Growth velocity Vg (m/s): relative speed of every merge collision."""
    xi_c: float = attrs.field(default=2.0e-10, validator=positive)
    """Critical rolling displacement of the JKR contacts during growth (m)."""
    seed: int | None = attrs.field(default=None, validator=optional(seed))
    """Random seed; default: derived from the run's seed and the aggregate's position."""
    dt_factor: float = attrs.field(default=0.1, validator=stable_dt_factor)
    """Time step as a fraction of the shortest JKR spring period."""
    max_time: float = attrs.field(default=MAX_TIME_TN, validator=positive)
    """Longest simulated time of one merge collision, in T_n (a merge normally settles long before)."""
    dem_from: int = attrs.field(default=2, validator=_at_least_two)
    """Smallest cluster size merged by a DEM collision; smaller clusters merge at first touch
    as in BCCA. 2 (SPEC): only the singles are paired without a collision."""
    retries: int = attrs.field(default=8, validator=_count)
    """Further collisions at Vg after the first came apart, each with new random
    orientations and impact parameter (:mod:`grainsim.generators.merge`)."""
    fallback: str = attrs.field(default="slower", validator=one_of(*FALLBACKS))
    """When every try at Vg came apart: "slower" (the first draw at the highest slower velocity
    that keeps the clusters together, else at first touch) or "largest" (the largest product of
    the tries goes on, grains lost)."""
    dimensions: int | None = attrs.field(default=None, validator=dimensions_parameter)
    """2 (discs, growth collisions in the 2D kernel) or 3 (spheres, in the 3D kernel); default: the scene's."""

    def check_config(self, config) -> None:
        """At load time: the dimensions asked for are the scene's."""
        config_dimensions(self, config)


# --------------------------------------------------------------------------- the generator


class _NoProgress:
    def level(self, level, merges, grains):
        pass

    def attempt(self, number, velocity):
        pass

    def check(self, t_tn, contacts_per_grain, streak):
        pass

    def merged(self, facts):
        pass


def first_clusters(n_grains: int, size: int, setup: MergeSetup, dimensions: int) -> list[Aggregate]:
    """n_grains / size BCCA clusters of ``size`` grains (first-touch merges, contacts at the JKR
    rest distance), each put at rest by relax_to_rest so that no non-contact pair is closer than 2R."""
    from grainsim.aggregates import bcca

    clusters = []
    for index in range(n_grains // size):
        seed = int(np.random.default_rng([setup.seed, 0, index]).integers(0, 2**63 - 1))
        cluster = bcca(size, setup.radius, setup.rest_distance, seed, dimensions=dimensions)
        positions, _ = relax_to_rest(cluster.positions, cluster.contacts, setup.rest_distance, 2.0 * setup.radius)
        clusters.append(Aggregate(positions=positions, radii=cluster.radii, angles=cluster.angles,
                                  contacts=cluster.contacts))
    return clusters


def compacted(
    n_grains: int,
    growth_velocity: float,
    radius: float,
    material,
    seed: int,
    xi_c: float = 2.0e-10,
    dt_factor: float = 0.1,
    max_time: float = MAX_TIME_TN,
    dem_from: int = 2,
    retries: int = 8,
    fallback: str = "slower",
    progress=None,
    dimensions: int = 2,
) -> Aggregate:
    """A collision-compacted aggregate (module docstring), not cached.

    Args:
        n_grains: grains, a power of two.
        growth_velocity: Vg, relative speed of every merge (m/s).
        radius: grain radius R (m).
        material: a :class:`grainsim.material.Material`.
        seed: seed (>= 0) of the random streams; the same seed gives the same aggregate.
        xi_c: critical rolling displacement of the JKR contacts (m).
        dt_factor: time step as a fraction of the shortest JKR spring period.
        max_time: longest simulated time of one merge collision (T_n).
        dem_from: smallest cluster size merged by a DEM collision (see CompactedParams).
        retries: further collisions at Vg, each with a new draw, after the first came apart.
        fallback: "slower" or "largest" (see :mod:`grainsim.generators.merge`).
        progress: optional object with ``level(level, merges, grains)``,
            ``attempt(number, velocity)``, ``check(t_tn, contacts_per_grain, streak)``
            and ``merged(facts)`` (see :class:`CompactionProgress`).
        dimensions: 2 (discs in the plane) or 3 (spheres; module docstring, "In 3D").

    Returns:
        The aggregate, centre of mass at the origin, every contact at the
        JKR rest distance 2R - delta_0; its provenance records the
        parameters and, per level, the merges' facts (how often each rule
        of the completion rule fired, collisions run, the slowest velocity
        used, grains lost, simulated time, settled or not, residual
        vibration, wall time).
    """
    from grainsim_jkr.model import JKRParams, jkr_constants

    params = CompactedParams(
        grains=n_grains, growth_velocity=growth_velocity, xi_c=xi_c, seed=seed, dt_factor=dt_factor,
        max_time=max_time, dem_from=dem_from, retries=retries, fallback=fallback,
        dimensions=None if dimensions == 2 else dimensions,
    )
    if not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a whole number >= 0, got {seed!r}")
    progress = progress or _NoProgress()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    jkr = JKRParams(xi_c=params.xi_c)
    setup = merge_setup(params, radius, material, seed, dimensions)
    dt, unit = setup.dt, setup.time_unit
    levels = []
    first = min(n_grains, params.dem_from)
    clusters = first_clusters(n_grains, first, setup, dimensions)
    level = first.bit_length() - 1
    while len(clusters) > 1:
        level += 1
        merges = len(clusters) // 2
        progress.level(level, merges, sum(c.n_grains for c in clusters))
        t0 = time.perf_counter()
        merged, facts = [], []
        for index, (a, b) in enumerate(zip(clusters[0::2], clusters[1::2])):
            product, fact = merge(a, b, setup, level, index, progress)
            merged.append(product)
            facts.append(fact)
            progress.merged(fact)
        levels.append(_level_summary(level, clusters, merged, facts, time.perf_counter() - t0))
        clusters = merged
    final = clusters[0]
    v_eff = _effective_velocity(levels)
    mass, e_roll = material.grain_mass(radius), jkr_constants(jkr, material, radius)["E_roll"]
    parameters = {**recorded_parameters(params), "radius": float(radius)}
    provenance = make_provenance("compacted", parameters, seed)
    provenance.update(
        {
            "algorithm": ALGORITHM,
            "material": attrs.asdict(material),
            "dt_s": dt,
            "time_unit_s": unit,
            "lost_grains": n_grains - final.n_grains,
            "all_settled": all(level["settled"] == level["merges"] for level in levels),
            "rules": {rule: sum(level["rules"][rule] for level in levels) for rule in RULES},
            "collisions": sum(level["collisions"] for level in levels),
            "retries": sum(level["retries"] for level in levels),
            "effective_growth_velocity": v_eff,
            "growth_energy_ratio": _energy_ratio(params.growth_velocity, mass, e_roll),
            "effective_growth_energy_ratio": None if v_eff is None else _energy_ratio(v_eff, mass, e_roll),
            "levels": levels,
            "wall_seconds": time.perf_counter() - wall0,
            "cpu_seconds": time.process_time() - cpu0,
        }
    )
    return attrs.evolve(final, provenance=provenance)


def merge_setup(params: CompactedParams, radius: float, material, seed: int, dimensions: int = 2) -> MergeSetup:
    """What every merge of one aggregate shares: the JKR growth contact in ``dimensions``, its time
    step, the settle checks and the completion rule of ``params`` (the first clusters and the
    merges of :func:`compacted` take it; ``benchmarks/compacted_merges.py`` replays them)."""
    from grainsim.state import SPHERE
    from grainsim.timestep import choose_time_step, time_unit
    from grainsim_jkr.model import MODEL, JKRParams

    jkr = JKRParams(xi_c=params.xi_c)
    # The 3D record's periods (its twisting spring among them) choose the 3D time step.
    models = [(MODEL.in_dimensions(dimensions), jkr)]
    mass = material.grain_mass(radius)
    # Growth collisions are between spheres whatever a run's grains.inertia: the aggregate
    # (and its cache file) depends on the generator's parameters only.
    dt, _, _ = choose_time_step(models, material, radius, mass, SPHERE * mass * radius**2, params.dt_factor)
    unit = time_unit(material, radius)
    return MergeSetup(
        radius=radius,
        material=material,
        models=models,
        dt=dt,
        time_unit=unit,
        growth_velocity=params.growth_velocity,
        max_steps=max(1, math.ceil(params.max_time * unit / dt)),
        check_steps=max(1, math.ceil(CHECK_INTERVAL_TN * unit / dt)),
        rest_distance=MODEL.rest_distance(jkr, material, radius, radius),
        seed=seed,
        retries=params.retries,
        fallback=params.fallback,
    )


def _energy_ratio(velocity: float, mass: float, e_roll: float) -> float:
    """E_k / E_roll with E_k = m V^2 / 4 (SPEC section 5)."""
    return mass * velocity**2 / 4.0 / e_roll


def _effective_velocity(levels) -> float | None:
    """sqrt of the mean V^2 of the DEM merges, each weighted by the grains it merged (so every
    level weighs the same); a first-touch merge counts V = 0. None without DEM merges."""
    grains = sum(level["grains_in"] for level in levels)
    if not grains:
        return None
    return math.sqrt(sum(level["grains_in"] * level["velocity_squared_mean"] for level in levels) / grains)


def _level_summary(level, clusters, merged, facts, wall):
    times = [f["time_tn"] for f in facts]
    return {
        "level": level,
        "merges": len(facts),
        "grains_in": int(sum(c.n_grains for c in clusters)),
        "grains_out": int(sum(c.n_grains for c in merged)),
        "lost_grains": int(sum(f["lost_grains"] for f in facts)),
        "rules": {rule: sum(f["rule"] == rule for f in facts) for rule in RULES},
        "collisions": int(sum(f["collisions"] for f in facts)),
        "retries": int(sum(f["retries"] for f in facts)),
        "velocity_min": float(min(f["velocity"] for f in facts)),
        "velocity_squared_mean": float(np.mean([f["velocity"] ** 2 for f in facts])),
        "grazing_mean": float(np.mean([f["grazing"] for f in facts])),
        "settled": int(sum(f["settled"] for f in facts)),
        "time_tn_max": float(max(times)),
        "time_tn_median": float(np.median(times)),
        "steps": int(sum(f["steps"] for f in facts)),
        "residual_kinetic_fraction_max": float(max(f["residual_kinetic_fraction"] for f in facts)),
        "rest_residual_R_max": float(max(f["rest_residual_R"] for f in facts)),
        "relax_shift_R_max": float(max(f["relax_shift_R"] for f in facts)),
        "energy_balance_error_max": float(max(f["energy_balance_error"] for f in facts)),
        "mean_contacts_per_grain": float(np.mean([2.0 * len(c.contacts) / c.n_grains for c in merged])),
        "wall_seconds": wall,
    }


class CompactionProgress:
    """A rich progress display, one bar per level (merges done / merges), with the
    current merge's try and velocity, simulated time, contacts per grain and settle streak.

    Use as a context manager; pass it as ``progress`` to :func:`compacted`.
    """

    def __init__(self, label: str = "compacted", console=None):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.label = label
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[status]}"),
            TimeElapsedColumn(),
            console=console,
            transient=False,
        )
        self._task = None
        self._attempt = ""

    def __enter__(self):
        self._progress.__enter__()
        return self

    def __exit__(self, *exc):
        self._progress.__exit__(*exc)
        return False

    def level(self, level, merges, grains):
        size = grains // (2 * merges)
        self._task = self._progress.add_task(
            f"{self.label} level {level}: {merges} x ({size}+{size})", total=merges, status=""
        )

    def attempt(self, number, velocity):
        self._attempt = f"try {number} at {velocity:.3g} m/s, "

    def check(self, t_tn, contacts_per_grain, streak):
        self._progress.update(
            self._task,
            status=f"{self._attempt}t = {t_tn:6.0f} T_n, {contacts_per_grain:.2f} contacts/grain, "
            f"quiet {streak}/{QUIET_CHECKS}",
        )

    def merged(self, facts):
        self._progress.advance(self._task)


# --------------------------------------------------------------------------- cache


def aggregate_cache() -> Path:
    """``aggregates/`` under the grainsim cache root."""
    path = jit_cache_root() / "aggregates"
    path.mkdir(parents=True, exist_ok=True)
    return path


def recorded_parameters(params: CompactedParams) -> dict:
    """The parameters that decide the aggregate, as the provenance and the cache key record them:
    ``dimensions`` only when it is 3 (a 2D aggregate's keys, made before the key existed, still hold)."""
    return attrs.asdict(params, filter=lambda attribute, value: attribute.name != "dimensions" or value == 3)


def cache_key(params: CompactedParams, radius: float, material) -> str:
    """Hash of everything that decides the aggregate (params with a resolved seed)."""
    from grainsim import __version__

    if params.seed is None:
        raise ValueError("cache_key needs a resolved seed")
    record = {
        "generator": "compacted",
        "algorithm": ALGORITHM,
        "params": recorded_parameters(params),
        "radius": float(radius),
        "material": attrs.asdict(material),
        "grainsim_version": __version__,
    }
    text = json.dumps(record, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def cache_path(params: CompactedParams, radius: float, material) -> Path:
    """The cache file of these parameters (it may not exist yet)."""
    vg = f"{params.growth_velocity:g}".replace(".", "p")
    kind = "compacted3d" if params.dimensions == 3 else "compacted"
    return aggregate_cache() / f"{kind}-N{params.grains}-vg{vg}-{cache_key(params, radius, material)}.npz"


def compacted_cached(params: CompactedParams, radius: float, material, progress=None, cache: bool = True):
    """:func:`compacted` through the on-disk cache: returns (aggregate, cache file or None, hit).

    A cached file that no longer loads is made again and replaced.
    """
    if params.seed is None:
        raise ValueError("compacted_cached needs params with a seed")
    path = cache_path(params, radius, material) if cache else None
    if path is not None and path.exists():
        try:
            return load_aggregate(path), path, True
        except ValueError:
            pass
    agg = compacted(
        params.grains, params.growth_velocity, radius, material, params.seed,
        xi_c=params.xi_c, dt_factor=params.dt_factor, max_time=params.max_time, dem_from=params.dem_from,
        retries=params.retries, fallback=params.fallback, progress=progress, dimensions=params.dimensions or 2,
    )
    if path is not None:
        save_aggregate(agg, path)
    return agg, path, False


def make_compacted(params: CompactedParams, context) -> Aggregate:
    """The generator plugin's ``make``: cached; contacts moved to ``context.contact_distance``
    when the scene's initial contacts rest elsewhere than JKR's (e.g. sintered necks at 2R)."""
    dimensions = generator_dimensions(params, context)
    seed = context.seed if params.seed is None else params.seed
    # The aggregate does not depend on how its dimensions were asked for (the cache key neither).
    params = attrs.evolve(params, seed=seed, dimensions=None if dimensions == 2 else 3)
    agg, _, _ = compacted_cached(params, context.radius, context.material)
    from grainsim_jkr.model import MODEL, JKRParams

    rest = MODEL.rest_distance(JKRParams(xi_c=params.xi_c), context.material, context.radius, context.radius)
    if abs(context.contact_distance - rest) > REST_TOLERANCE * rest * 10:
        agg = aggregate_at_rest(agg, context.contact_distance, context.radius)
    return agg
