"""Scene kinds a config can name (``scene: pair``), and the models a scene puts in play."""

from __future__ import annotations

import math
from typing import Callable

import attrs
import numpy as np

from grainsim.configtools import added_option
from grainsim.errors import ConfigError
from grainsim.registry import registry
from grainsim.simulation import Scene
from grainsim.validators import FieldError, at_most, non_negative, one_of, optional, positive

MAX_DISTANCE_R = 1.0e6
"""Largest distance a config may set, in R (separations, gaps, offsets; aggregates span ~100 R):
beyond, cell indices of the neighbour search would leave 64-bit integers."""
_DISTANCE = attrs.validators.and_(non_negative, at_most(MAX_DISTANCE_R))

DIMENSIONS = (2, 3)


def dimensions_option():
    """The ``dimensions`` key of a scene kind: 2 (the default, every 2D result as before) or 3
    (grainsim.kernel.template3d; docs/configs.md). Added after sweep stores were filled: at 2
    it is no part of a run's identity."""
    return added_option(2, validator=one_of(*DIMENSIONS))


def scene_dimensions(config) -> int:
    """2 or 3: the ``dimensions`` of the config's scene."""
    return getattr(config.scene_params, "dimensions", 2)


@attrs.frozen
class SceneKind:
    """A named way to build a :class:`Scene` from a config."""

    name: str
    params: type
    build: Callable
    """``build(config) -> Scene``."""
    resolve: Callable | None = None
    """``resolve(params, marks, path) -> extra`` validation of plugin names at load time,
    kept as ``config.scene_resolved``."""
    grains: Callable | None = None
    """``grains(config) -> int | None``: how many grains the scene will have, known before it
    is built (None: cannot say), for the memory check of :mod:`grainsim.checks`."""
    doc: str = ""


def scene_models(config):
    """(models in play as (ContactModel, params), touch id, bond id or None).

    The touch model gets id 0; the others follow sorted by name, so a config
    always compiles to the same kernel.
    """
    reg = registry()
    chosen = dict(config.contacts.models)
    if is_sintered(config):
        chosen["sinter"] = config.sinter
    names = [config.contacts.touch] + sorted(n for n in chosen if n != config.contacts.touch)
    dimensions = scene_dimensions(config)
    # In 3D the models' 3D records (grainsim.checks refused models without one at load time).
    models = [(reg.get("contact model", n).in_dimensions(dimensions), chosen[n]) for n in names]
    bond = names.index("sinter") if is_sintered(config) else None
    return models, 0, bond


def unsintered_beta(material, radius: float) -> float:
    """beta_0 = a0 / R of a JKR contact between equal grains (0.1237 for 0.1 um ice)."""
    rstar = radius / 2.0
    return (9.0 * math.pi * material.gamma * rstar**2 / material.E_star) ** (1.0 / 3.0) / radius


def is_sintered(config) -> bool:
    """A ``sinter`` block with beta above beta_0 sinters the initial contacts;
    at beta_0 (0.123, the source's 'non-sintered' case) they stay JKR."""
    if config.sinter is None:
        return False
    return config.sinter.beta > unsintered_beta(config.material, config.grains.radius) * (1.0 + 1e-3)


def initial_contact_model(config, models, touch, bond):
    """Model id and record of the initial contacts: the bond model if sintered, else touch."""
    mid = touch if bond is None else bond
    return mid, models[mid]


def shrunk_radius(config, models, bond) -> float:
    """Grain radius after sintering (SPEC section 3.3); R itself without sintering."""
    radius = config.grains.radius
    if bond is None:
        return radius
    model, params = models[bond]
    constants = model.constants(params, config.material, radius) if model.constants else {}
    return radius * (1.0 - constants.get("shrinkage", 0.0))


def touch_radius(config, models, bond) -> float:
    """The radius contacts see: the shrunk one, or the original R with ``sinter.recontact:
    original`` (docs/physics.md, "Grain shrinkage")."""
    if bond is not None and getattr(models[bond][1], "recontact", "shrunk") == "original":
        return config.grains.radius
    return shrunk_radius(config, models, bond)


def body_radii(config, models, bond, radii) -> np.ndarray | None:
    """:attr:`grainsim.simulation.Scene.body_radius` for grains whose contacts see ``radii``:
    None where those are the grains' own (shrunk) radii."""
    seen = touch_radius(config, models, bond)
    own = shrunk_radius(config, models, bond)
    return None if seen == own else radii * (own / seen)


@attrs.frozen
class PairParams:
    """Two grains on the x axis: the smallest scene, for tests and checks."""

    separation: float | None = attrs.field(default=None, validator=optional(attrs.validators.and_(positive, _DISTANCE)))
    """Centre distance in units of R; default: rest distance of the initial contact."""
    velocity: float = 0.0
    """Relative speed along x (m/s), > 0 approaching."""
    bonded: bool = True
    """Start with the two grains in contact."""
    radius_ratio: float = attrs.field(default=1.0, validator=positive)
    """R2 / R1."""
    spin: float = 0.0
    """Initial angular velocity of grain 2 (rad/s)."""
    offset: float = attrs.field(default=0.0, validator=_DISTANCE)
    """Impact parameter (y offset of grain 2) in units of R."""
    dimensions: int = dimensions_option()
    """2 or 3: grains in the plane or in space (3D: the same pair in the z = 0 plane,
    the spin about z)."""

    def __attrs_post_init__(self):
        # Without a separation the grains sit at the contact's rest distance, at most 2 R.
        separation = 2.0 if self.separation is None else self.separation
        if self.offset > separation:
            raise ValueError(f"offset ({self.offset:g} R) must not exceed separation ({separation:g} R"
                             f"{'' if self.separation is not None else ', the rest distance at most'})")


def build_pair(config) -> Scene:
    p = config.scene_params
    models, touch, bond = scene_models(config)
    r1 = touch_radius(config, models, bond)
    r2 = r1 * p.radius_ratio
    mid, (model, params) = initial_contact_model(config, models, touch, bond)
    radius = config.grains.radius
    if p.separation is None:
        sep = model.rest_distance(params, config.material, radius, radius * p.radius_ratio)
    else:
        sep = p.separation * radius
    dy = p.offset * radius
    dx = math.sqrt(max(sep**2 - dy**2, 0.0))
    mass = np.array([config.material.grain_mass(radius), config.material.grain_mass(radius * p.radius_ratio)])
    pos = np.array([[0.0, 0.0], [dx, dy]])
    vel = np.array([[0.5 * p.velocity, 0.0], [-0.5 * p.velocity, 0.0]])
    omega = np.array([0.0, p.spin])
    if p.dimensions == 3:
        pos, vel = np.pad(pos, ((0, 0), (0, 1))), np.pad(vel, ((0, 0), (0, 1)))
        omega = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, p.spin]])
    return Scene(
        material=config.material,
        models=models,
        touch=touch,
        pos=pos,
        vel=vel,
        omega=omega,
        radius=np.array([r1, r2]),
        body_radius=body_radii(config, models, bond, np.array([r1, r2])),
        mass=mass,
        pairs=np.array([[0, 1]]) if p.bonded else np.zeros((0, 2), dtype=np.int64),
        pair_models=np.array([mid]) if p.bonded else np.zeros(0, dtype=np.int64),
        reference_radius=radius,
        inertia_factor=config.grains.inertia_factor,
    )


def derived_seed(seed: int, *keys: int) -> int:
    """A reproducible, independent seed for one part of a run (numpy SeedSequence)."""
    return int(np.random.SeedSequence([seed, *keys]).generate_state(1)[0])


def _one_aggregate_spec(value):
    if not isinstance(value, dict) or "generator" not in value:
        raise ValueError("each aggregate is a mapping with a 'generator' key, e.g. {generator: bcca, grains: 1024}")
    return value


GAP_FROM = ("extents", "touch")
"""How ``collision.gap`` is measured (see :class:`CollisionParams`)."""


@attrs.frozen
class CollisionParams:
    """Two aggregates, head-on along x (SPEC sections 1 and 6)."""

    velocity: float = attrs.field(default=10.0, validator=positive)
    """Relative speed Vc (m/s); each aggregate moves at Vc/2 in the centre-of-mass frame (equal masses)."""
    impact_parameter: float = attrs.field(default=0.0, validator=_DISTANCE)
    """Offset of the second aggregate along y, in units of R."""
    gap: float = attrs.field(default=0.5, validator=_DISTANCE)
    """Gap along x at the start, in units of R, measured as ``gap_from`` says."""
    gap_from: str = added_option("extents", validator=attrs.validators.in_(GAP_FROM))
    """'extents': between the aggregates' extents along x (their outermost grain surfaces);
    'touch': short of where they would first touch, so the first contact comes after
    gap R / velocity whatever their size and shape. Added after sweep stores were filled:
    at its default it is no part of a run's identity (sweep point ids stay as they were)."""
    orientation: str = attrs.field(default="random", validator=attrs.validators.in_(("random", "fixed")))
    """'random': each aggregate is turned by a seeded random angle; 'fixed': as generated."""
    aggregates: list[dict] = attrs.field(factory=lambda: [{"generator": "bcca"}, {"generator": "bcca"}])
    """One or two aggregate specs ``{generator: NAME, ...its parameters}``; one spec is used for both."""
    dimensions: int = dimensions_option()
    """2 or 3; in 3D the generators must make 3D aggregates ((N, 3) positions, quaternions)
    and the impact parameter is along y."""

    @aggregates.validator
    def _one_or_two(self, attribute, value):
        if not 1 <= len(value) <= 2:
            raise ValueError(f"aggregates must list one or two aggregates, got {len(value)}")
        for spec in value:
            _one_aggregate_spec(spec)


def resolve_collision(params: CollisionParams, marks, path):
    """Validate each aggregate spec against its generator's parameters (at load time)."""
    from grainsim.configtools import build, suggest

    reg = registry()
    resolved = []
    for k, spec in enumerate(params.aggregates):
        where = path + ("aggregates", k)
        name = spec["generator"]
        if name not in reg.names("generator"):
            known = reg.names("generator")
            raise marks.error(where + ("generator",), f"unknown generator {name!r}{suggest(name, known)} (registered: {', '.join(known)})")
        generator = reg.get("generator", name)
        rest = {key: value for key, value in spec.items() if key != "generator"}
        resolved.append((generator, build(generator.params, rest, where, marks)))
    return resolved


@attrs.frozen
class PairPlacement:
    """Two aggregates placed for a collision along x (see :func:`place_pair`);
    grains of the first aggregate come first."""

    pos: np.ndarray
    """(N, D) grain centres (D = 2 or 3), m; the centre of mass (equal grain masses) at the origin."""
    vel: np.ndarray
    """(N, D) grain velocities, m/s; zero total momentum."""
    phi: np.ndarray
    """(N,) grain angles, rad; in 3D (N, 4) orientation quaternions."""
    radii: np.ndarray
    """(N,) grain radii as the aggregates give them, m."""
    pairs: np.ndarray
    """(M, 2) int64 initial contacts of both aggregates, in the combined numbering."""
    groups: np.ndarray
    """(N,) 0 for grains of the first aggregate, 1 for the second."""


def place_pair(a, b, velocity: float, impact_parameter: float, gap: float, touch_distance: float | None = None):
    """Place aggregate ``a`` left of ``b``, centres of mass on the x axis, approaching.

    ``b`` is offset by ``impact_parameter`` (m) along y. Without ``touch_distance``,
    ``b``'s leftmost grain surface lies ``gap`` (m) right of ``a``'s rightmost one.
    With it, ``b`` is put where it first comes within ``touch_distance`` (a centre
    distance, m) of ``a`` when moving along -x (exact, :func:`grainsim.aggregates.touch.first_touch`),
    then moved back by ``gap`` (m) along x; ValueError when it never touches.
    The relative speed is ``velocity`` (m/s), shared so that the total momentum is
    zero for equal grain masses. Returns a :class:`PairPlacement`.
    """
    dims = a.positions.shape[1]
    along, across = np.eye(dims)[0], np.eye(dims)[1]
    pa = a.positions - a.positions.mean(axis=0)
    pb = b.positions - b.positions.mean(axis=0)
    pb = pb + impact_parameter * across
    shift = (pa[:, 0] + a.radii).max() - (pb[:, 0] - b.radii).min() + gap
    pb = pb + shift * along
    if touch_distance is not None:
        from grainsim.aggregates.touch import first_touch

        s, _, _ = first_touch(pa, pb, np.array([-1.0, 0.0, 0.0][:dims]), float(touch_distance))
        if not np.isfinite(s):
            raise ValueError(f"the aggregates never touch at impact parameter {impact_parameter:.6g} m")
        pb = pb + (gap - s) * along
    ma, mb = a.n_grains, b.n_grains
    va, vb = velocity * mb / (ma + mb), -velocity * ma / (ma + mb)
    pos = np.vstack([pa, pb])
    pos -= pos.mean(axis=0)
    vel = np.zeros((ma + mb, dims))
    vel[:ma, 0], vel[ma:, 0] = va, vb
    return PairPlacement(
        pos=pos,
        vel=vel,
        phi=np.concatenate([a.angles, b.angles]),  # angles, or quaternions in 3D
        radii=np.concatenate([a.radii, b.radii]),
        pairs=np.vstack([a.contacts, b.contacts + ma]).astype(np.int64),
        groups=np.concatenate([np.zeros(ma, dtype=np.int64), np.ones(mb, dtype=np.int64)]),
    )


def random_turn(rng: np.random.Generator, dimensions: int):
    """A uniformly random rotation: an angle in 2D (the draw 2D runs always made), a unit
    quaternion (w, x, y, z) in 3D (Shoemake's method, as the 3D aggregates draw theirs)."""
    if dimensions == 2:
        return rng.uniform(0.0, 2.0 * np.pi)
    from grainsim.aggregates.quaternion import uniform_rotation_jit

    return np.array(uniform_rotation_jit(*rng.uniform(size=3)))


def build_collision(config) -> Scene:
    from grainsim.generators import GeneratorContext

    p = config.scene_params
    specs = config.scene_resolved
    if len(specs) == 1:
        specs = [specs[0], specs[0]]
    models, touch, bond = scene_models(config)
    mid, (model, params) = initial_contact_model(config, models, touch, bond)
    radius = config.grains.radius
    contact_distance = model.rest_distance(params, config.material, radius, radius)
    rng = np.random.default_rng(derived_seed(config.seed, 0))
    parts = []
    for k, (generator, gparams) in enumerate(specs):
        context = GeneratorContext(
            radius=radius, contact_distance=contact_distance, material=config.material,
            seed=derived_seed(config.seed, k + 1), config=config,
        )
        agg = generator.make(gparams, context)
        if agg.positions.shape[1] != p.dimensions:
            raise ConfigError(
                f"generator {specs[k][0].name!r} made a {agg.positions.shape[1]}D aggregate, the scene has "
                f"dimensions: {p.dimensions}", config.source, ("collision", "aggregates", k, "generator"),
            )
        still = 0.0 if p.dimensions == 2 else np.array([1.0, 0.0, 0.0, 0.0])
        parts.append(agg.rotated(random_turn(rng, p.dimensions) if p.orientation == "random" else still))
    a, b = parts
    r_now = touch_radius(config, models, bond)
    # A contact opens when two grains come within the sum of the radii contacts see.
    touch_distance = 2.0 * r_now if p.gap_from == "touch" else None
    try:
        placed = place_pair(a, b, p.velocity, p.impact_parameter * radius, p.gap * radius, touch_distance)
    except ValueError:
        raise ConfigError(
            f"with gap_from: touch the aggregates must meet, but moving along x at impact_parameter "
            f"{p.impact_parameter:g} R they never touch", config.source, ("collision", "impact_parameter"),
        ) from None
    return Scene(
        material=config.material,
        models=models,
        touch=touch,
        pos=placed.pos,
        vel=placed.vel,
        phi=placed.phi,
        radius=placed.radii * (r_now / radius),
        body_radius=body_radii(config, models, bond, placed.radii * (r_now / radius)),
        mass=np.array([config.material.grain_mass(r) for r in placed.radii]),
        pairs=placed.pairs,
        pair_models=np.full(len(placed.pairs), mid, dtype=np.int64),
        reference_radius=radius,
        groups=placed.groups,
        inertia_factor=config.grains.inertia_factor,
    )


def collision_grains(config) -> int | None:
    """Grains of the two aggregates as their generators announce them (None if one cannot say)."""
    specs = config.scene_resolved
    counts = []
    for k, (generator, params) in enumerate(specs):
        if generator.grains is None:
            return None
        try:
            counts.append(int(generator.grains(params)))
        except FieldError as exc:
            raise FieldError(("aggregates", k) + exc.path, str(exc)) from None
    return 2 * counts[0] if len(counts) == 1 else sum(counts)


SCENES: dict[str, SceneKind] = {
    "pair": SceneKind("pair", PairParams, build_pair, grains=lambda config: 2, doc="two grains on the x axis"),
    "collision": SceneKind(
        "collision", CollisionParams, build_collision, resolve=resolve_collision, grains=collision_grains,
        doc="two aggregates, head-on",
    ),
}
