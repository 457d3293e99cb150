"""Sintered neck: parameters, derived constants and registration record (SPEC section 3).

The neck's geometry, springs, critical values and the grain shrinkage all come
from :mod:`grainsim_sinter.geometry`; this module only packs them for the
jitted law (:mod:`grainsim_sinter.law`).

Radii. Every neck of a scene has the radius a = beta R0, R0 =
``scene.reference_radius`` the original (unshrunk) grain radius, and rests at
the centre distance it was made at (2 R0 in a sintered scene). The grains
themselves carry their current, shrunk radius R' = R0 (1 - shrinkage); this
model does not shrink anything: whoever builds the scene gives the grains R'
(``constants()["shrinkage"]`` is the relative shrinkage of the chosen law)
and places sintered pairs at 2 R0, and :func:`rest_distance` must be called
with the original radii.
"""

from __future__ import annotations

import math

import attrs

from grainsim.configtools import added_option
from grainsim.contact import ContactModel, Law3D, LedgerEntry
from grainsim.validators import one_of
from grainsim_sinter import geometry, law

SHEAR_LEVERS = ("mid_plane", "radius")
"""Lever arms of the neck's sliding displacement (docs/physics.md, "Choice: the lever arm")."""

RECONTACTS = ("shrunk", "original")
"""Where shrunk grains meet again (docs/physics.md, "Grain shrinkage": "Re-contact at 2R' or 2R")."""

BETA_MAX = geometry.SHRINKAGE_BETA_MAX
"""sqrt(2/3): beyond it the shrinkage balance (both laws) has no solution."""


def _beta_range(instance, attribute, value):
    if not (isinstance(value, (int, float)) and 0.0 < value < BETA_MAX):
        raise ValueError(
            f"{attribute.name} must lie in (0, sqrt(2/3) = {BETA_MAX:.4f}) (the grain-shrinkage balance has no "
            f"solution beyond); got {value!r}. It must also exceed the unsintered beta_0 = a0 / R "
            "(0.124 for 0.1 um ice), which is checked once the material and radius are known"
        )


@attrs.frozen
class SinterParams:
    """Parameters of the sintered neck (SPEC section 3)."""

    beta: float = attrs.field(default=0.7, validator=_beta_range)
    """Sintering degree a / R0, in (beta_0, sqrt(2/3)); beta_0 = a0 / R0 is the JKR contact's."""
    shrinkage_law: str = attrs.field(default="source", validator=one_of(*geometry.SHRINKAGE_LAWS))
    """'source': the geometric shrinkage rescaled to the source's 0.09 R at beta = 0.7; 'geometric': the balance;
    'none': grains keep R (broken necks re-contact at 2R, new JKR contacts use R)."""
    shear_lever: str = added_option("mid_plane", validator=one_of(*SHEAR_LEVERS))
    """Lever arms h1, h2 of the sliding displacement: 'mid_plane', the rest length L0 split in the
    ratio of the radii (the slip at the neck's mid-plane, R0 from each centre of equal grains), or
    'radius', the grains' current radii R' (as the JKR law)."""
    recontact: str = added_option("shrunk", validator=one_of(*RECONTACTS))
    """Where grains shrunk to R' touch: 'shrunk', at R1' + R2'; 'original', at R1 + R2, the
    original radii, every contact's overlap, lever arms and pointers measured from them, while the
    grains keep the moments of inertia of R' and new contacts the adhesion of R' (only the
    distance changes). The same as 'shrunk' where nothing shrinks (shrinkage_law: none)."""


def beta_0(material, radius: float) -> float:
    """The unsintered degree a0 / R of a JKR contact between two equal grains of ``radius``."""
    rstar = radius / 2.0
    return (9.0 * math.pi * material.gamma * rstar**2 / material.E_star) ** (1.0 / 3.0) / radius


def check_beta(params: SinterParams, material, radius: float) -> None:
    """Refuse a neck no larger than the JKR contact it grew from (beta <= beta_0)."""
    b0 = beta_0(material, radius)
    if params.beta <= b0:
        raise ValueError(
            f"beta = {params.beta!r} is not above the unsintered beta_0 = a0 / R = {b0:.4f} of this material "
            f"and radius {radius!r} m: a sintered neck grows from the JKR contact"
        )


def sinter_constants(params: SinterParams, material, radius: float) -> dict[str, float]:
    """Closed-form neck quantities for grains of original radius ``radius`` (SI)."""
    a = params.beta * radius
    k_ss, k_st, k_sr = geometry.neck_springs(a, radius, material.E, material.G)
    u_ss_c, u_st_c, theta_c = geometry.neck_critical(a, radius, material.E, material.G, material.gamma)
    shrink = geometry.shrinkage(params.beta, params.shrinkage_law)
    return {
        "beta": params.beta,
        "beta_0": beta_0(material, radius),
        "a": a,
        "x": geometry.neck_circle_radius(a, radius),
        "d": geometry.neck_thickness(a, radius),
        "k_ss": k_ss,
        "k_st": k_st,
        "k_sr": k_sr,
        "u_ss_c": float(u_ss_c),
        "u_st_c": float(u_st_c),
        "theta_c": float(theta_c),
        "E_sint": geometry.sintering_energy(params.beta, radius, material.gamma),
        "neck_volume_fraction": geometry.neck_volume_fraction(params.beta),
        "shrinkage": shrink,
        "R_shrunk": radius * (1.0 - shrink),
        "site_halfwidth": math.asin(params.beta),
    }


def energy_bounds(params: SinterParams, material, radius: float) -> tuple[float, float]:
    """(pi a^2 gamma, 0) for necks of radius a = beta ``radius``: a neck breaks once one of its
    modes holds its surface energy; necks never form during a run."""
    return geometry.sintering_energy(params.beta, radius, material.gamma), 0.0


def pack(params: SinterParams, material, scene):
    """Parameter vector for the scene's reference (original) radius R0; necks need no per-grain arrays."""
    radius = float(scene.reference_radius)
    check_beta(params, material, radius)
    a = params.beta * radius
    springs = geometry.neck_springs(a, radius, material.E, material.G)
    e_neck = geometry.sintering_energy(params.beta, radius, material.gamma)  # pi a^2 gamma
    return law.params_vector(material, radius, params.beta, springs, e_neck), ()


def spring_periods(constants: dict[str, float], mass: float, inertia: float, lever: float) -> dict[str, float]:
    """Oscillation periods 2 pi / omega of the neck springs between two equal grains.

    stretching: k_ss on the reduced mass m/2; sliding: k_st on a slip that
    translation (1/m each) and rotation (lever^2/I each) both feed, like the
    JKR sliding spring; rolling (bending): k_sr on the relative rotation (1/I each).
    """
    omega2 = {
        "sinter stretching": constants["k_ss"] * 2.0 / mass,
        "sinter sliding": constants["k_st"] * (2.0 / mass + 2.0 * lever**2 / inertia),
        "sinter rolling": constants["k_sr"] * 2.0 / inertia,
    }
    return {name: 2.0 * math.pi / math.sqrt(w2) for name, w2 in omega2.items()}


def periods(params: SinterParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Spring periods of this model (see :func:`spring_periods`); ``radius`` the original R, which
    is the sliding lever of equal grains with ``shear_lever: mid_plane`` (R' with ``radius``)."""
    constants = sinter_constants(params, material, radius)
    lever = constants["R_shrunk"] if params.shear_lever == "radius" else radius
    return spring_periods(constants, mass, inertia, lever)


def rest_distance(params: SinterParams, material, ri: float, rj: float) -> float:
    """A neck rests where it was made: ri + rj with the ORIGINAL radii (2 R0), not 2 R'."""
    return ri + rj


SLOTS = ("L0", "a", "k_ss", "k_st", "k_sr", "E_neck")
"""Rest length, neck radius, the three springs and pi a^2 gamma, fixed when the neck is made."""

LEDGER = (
    LedgerEntry("break_sintered_rolling", doc="stored energy of necks that broke in bending (rolling)"),
    LedgerEntry("break_sintered_sliding", doc="stored energy of necks that broke in shear (sliding)"),
    LedgerEntry("break_sintered_stretching", doc="stored energy of necks that broke in stretching or compression"),
    LedgerEntry("necks_broken_rolling", kind="count"),
    LedgerEntry("necks_broken_sliding", kind="count"),
    LedgerEntry("necks_broken_stretching", kind="count"),
)

ELASTIC_MODES = ("stretching", "sliding", "rolling")

FUNCTIONS = {role: f"grainsim_sinter.law:{role}" for role in ("init", "force", "steady_force", "energy", "site_halfwidth")}

RADIUS_LEVER_FUNCTIONS = {role: f"grainsim_sinter.law:{role}_radius" for role in ("force", "steady_force", "energy")}
"""The laws with the grains' radii as sliding levers (``shear_lever: radius``)."""


def compiled_functions(params: SinterParams, models, touch: int) -> dict[str, str]:
    """The radius-lever laws for ``shear_lever: radius`` (compiled, so that the default
    ``mid_plane`` runs the code it had before the choice existed)."""
    return dict(RADIUS_LEVER_FUNCTIONS) if params.shear_lever == "radius" else {}


def twisting_stiffness(params: SinterParams, material, radius: float) -> float:
    """k_tw = pi a^4 G / (2 d) = k_st a^2 / 2 (N m / rad): the torsion of the neck disk (polar
    moment pi a^4 / 2, thickness d of the 2D springs), the 3D law's spring (grainsim_sinter.law3d)."""
    constants = sinter_constants(params, material, radius)
    return 0.5 * constants["a"] ** 2 * constants["k_st"]


def twisting_periods(params: SinterParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Period of the 3D torsion spring between two equal grains: k_tw on the relative rotation
    about the line of centres (1/I each)."""
    return {"sinter twisting": 2.0 * math.pi / math.sqrt(twisting_stiffness(params, material, radius) * 2.0 / inertia)}


def compiled_functions_3d(params: SinterParams, models, touch: int) -> dict[str, str]:
    """The 3D laws with the grains' radii as shear levers for ``shear_lever: radius``."""
    if params.shear_lever != "radius":
        return {}
    return {role: f"grainsim_sinter.law3d:{role}_radius" for role in ("force", "steady_force", "energy")}


THREE_D = Law3D(
    functions={**{role: f"grainsim_sinter.law3d:{role}" for role in ("init", "force", "steady_force", "energy")},
               "site_halfwidth": FUNCTIONS["site_halfwidth"]},
    slots=SLOTS + ("k_tw",),
    ledger=(
        LedgerEntry("break_sintered_twisting", doc="stored energy of necks that broke in torsion (3D)"),
        LedgerEntry("necks_broken_twisting", kind="count"),
    ),
    elastic_modes=("twisting",),
    periods=twisting_periods,
    compiled_functions=compiled_functions_3d,
)
"""The 3D neck: stretching, shear and bending as vectors, and torsion (grainsim_sinter.law3d); its
``site_halfwidth`` is the 2D one (it does not depend on the dimensions)."""

MODEL = ContactModel(
    name="sinter",
    params=SinterParams,
    functions=FUNCTIONS,
    slots=SLOTS,
    ledger=LEDGER,
    elastic_modes=ELASTIC_MODES,
    role="bond",
    pack=pack,
    periods=periods,
    rest_distance=rest_distance,
    constants=sinter_constants,
    energy_bounds=energy_bounds,
    compiled_functions=compiled_functions,
    three_d=THREE_D,
    doc="sintered neck: linear stretching, shear and bending springs, brittle break (source Section 3.1)",
)
