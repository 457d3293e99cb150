"""Rough neck: parameters and registration record (SPEC section 4).

A rough contact is a JKR contact (same slots, same force and energy
functions, same ledger channels, which reports sum with the JKR model's)
whose adhesion uses R_rough = f R on the grain(s) where a sintered neck
broke; see :mod:`grainsim_rough.law` for which quantities use R_rough.
Its site list exists only when the model is in the scene: ``pack`` allocates
it (angles in 2D, spherical caps in 3D: :mod:`grainsim_rough.law3d`).
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from grainsim.configtools import added_option
from grainsim.contact import ContactModel, Law3D, LedgerEntry
from grainsim.validators import fraction, non_negative, one_of, positive
from grainsim_jkr import model as jkr
from grainsim_rough import law, law3d


MAX_SITES = 64
"""Largest max_sites accepted: a grain has at most 6 necks in 2D, and the site table is N x max_sites."""


def _max_sites(instance, attribute, value):
    if not (isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= MAX_SITES):
        raise ValueError(f"{attribute.name} must be an integer in 1..{MAX_SITES}, got {value!r}")


def _optional(validator):
    def check(instance, attribute, value):
        if value is not None:
            validator(instance, attribute, value)

    return check


@attrs.frozen
class RoughParams:
    """Parameters of the rough contact (SPEC section 4)."""

    f: float = attrs.field(default=0.1, validator=fraction)
    """R_rough / R: the asperity curvature radius on a broken-neck site, in (0, 1]."""
    max_sites: int = attrs.field(default=8, validator=_max_sites)
    """Sites stored per grain. Sites come only from broken initial necks, so a grain
    needs at most as many as it has necks (at most 6 in 2D); ``pack`` checks it."""
    xi_c: float | None = attrs.field(default=None, validator=_optional(positive))
    """Critical rolling displacement (m); None: that of the scene's JKR touch model."""
    sliding_stiffness: str | None = attrs.field(default=None, validator=_optional(one_of(*jkr.SLIDING_STIFFNESS)))
    """'source' or 'wada' as for JKR; None: that of the scene's JKR touch model."""
    snap_in: str | None = added_option(None, validator=_optional(one_of(*jkr.SNAP_IN)))
    """'motion' or 'dissipated' as for JKR; None: that of the scene's JKR touch model."""
    damping_time: float | None = added_option(None, validator=_optional(non_negative))
    """T_vis (s) of the normal damping as for JKR; None: that of the scene's JKR touch model."""
    adhesion_hysteresis: float | None = added_option(None, validator=_optional(non_negative))
    """Delta gamma / gamma as for JKR; None: that of the scene's JKR touch model."""

    def check_config(self, config) -> None:
        """As for JKR: a damping time of its own needs material.nu != 0."""
        jkr.check_damping(self.damping_time, config.material)


def jkr_params(params: RoughParams, touch_params=None) -> jkr.JKRParams:
    """The JKR parameters a rough contact runs with: its own where set, else those of the scene's
    touch model (``touch_params``, when they are JKR parameters), else JKR's defaults."""
    base = touch_params if isinstance(touch_params, jkr.JKRParams) else jkr.JKRParams()
    return jkr.JKRParams(
        xi_c=base.xi_c if params.xi_c is None else params.xi_c,
        sliding_stiffness=base.sliding_stiffness if params.sliding_stiffness is None else params.sliding_stiffness,
        snap_in=base.snap_in if params.snap_in is None else params.snap_in,
        damping_time=base.damping_time if params.damping_time is None else params.damping_time,
        adhesion_hysteresis=(
            base.adhesion_hysteresis if params.adhesion_hysteresis is None else params.adhesion_hysteresis
        ),
    )


def _check_capacity(params: RoughParams, scene) -> None:
    """Refuse a scene where a grain has more initial bonds (future sites) than max_sites."""
    pairs = np.asarray(scene.pairs, dtype=np.int64).reshape(-1, 2)
    mids = np.asarray(scene.pair_models, dtype=np.int64)
    bond = np.array([m.role == "bond" for m, _ in scene.models], dtype=bool)
    if len(pairs) == 0 or not bond.any():
        return
    counts = np.bincount(pairs[bond[mids]].ravel(), minlength=len(scene.radius))
    if counts.max(initial=0) > params.max_sites:
        raise ValueError(
            f"rough max_sites = {params.max_sites} but grain {int(counts.argmax())} has {int(counts.max())} "
            "sintered necks, each of which can leave a site: raise max_sites"
        )


SITE_COLUMNS = {2: 2, 3: law3d.CAP_COLUMNS}
"""Numbers per site by scene dimension: (angle, half-width) in 2D, (centre x, y, z, half-width) in 3D."""


def pack(params: RoughParams, material, scene):
    """JKR parameter vector + (f, max_sites), and the empty site arrays (N, max_sites, 2) in 2D,
    (N, max_sites, 4) in 3D, and the counts (N,)."""
    _check_capacity(params, scene)
    base = jkr_params(params, scene.models[scene.touch][1])
    vec = law.params_vector(jkr.params_vector(base, material, scene.adhesion_scale), params.f, params.max_sites)
    n = len(scene.radius)
    columns = SITE_COLUMNS[getattr(scene, "dimensions", 2)]
    return vec, (np.zeros((n, params.max_sites, columns)), np.zeros(n, dtype=np.int64))


CENTRE_TOLERANCE = 1e-9
"""How far from 1 a cap centre's length may be in a checkpoint: the centres are rotated unit
pointers (a few ulp off), so anything farther is not a cap this model recorded."""


def check_extras(params: RoughParams, extras) -> list[str]:
    """Site arrays read back from a checkpoint: each grain's site count within its table, the
    values finite; in 3D the recorded caps' centres unit vectors and half-widths in [0, pi]."""
    sites, nsites = extras
    problems = []
    if nsites.size and (nsites.min() < 0 or nsites.max() > params.max_sites):
        problems.append(f"site counts out of range 0..{params.max_sites}")
    if not np.all(np.isfinite(sites)):
        problems.append("non-finite site angles" if sites.shape[-1] == SITE_COLUMNS[2] else "non-finite caps")
    if sites.shape[-1] == law3d.CAP_COLUMNS:
        recorded = sites[np.arange(sites.shape[1])[None, :] < nsites[:, None]]
        length = np.linalg.norm(recorded[:, :3], axis=1)
        if np.any(~(np.abs(length - 1.0) <= CENTRE_TOLERANCE)):
            problems.append(f"cap centres that are not unit vectors (|c| - 1 up to {np.max(np.abs(length - 1.0)):.3g})")
        halfwidth = recorded[:, law3d.C_HALFWIDTH]
        if np.any(~((halfwidth >= 0.0) & (halfwidth <= math.pi))):
            problems.append("cap half-widths outside [0, pi]")
    return problems


def rough_constants(params: RoughParams, material, radius: float) -> dict[str, float]:
    """JKR quantities of a contact between two equal grains rough on both sides (R* = f R / 2)."""
    out = jkr.jkr_constants(jkr_params(params), material, radius, rstar=params.f * radius / 2.0)
    out["f"] = params.f
    out["F_c_one_side"] = 3.0 * math.pi * material.gamma * params.f * radius / (1.0 + params.f)
    return out


def energy_bounds(params: RoughParams, material, radius: float) -> tuple[float, float]:
    """The JKR bounds (:func:`grainsim_jkr.model.energy_bounds`) with the adhesive radius of a
    contact rough on both sides for the break (the weakest) and on one side for the
    formation (the strongest a rough contact can be). Without the scene, a ``snap_in`` inherited
    from the touch model counts as ``motion``: its formation bound is the larger, so the bounds
    stay safe."""
    base = jkr_params(params)
    weakest, _ = jkr.energy_bounds(base, material, radius, rstar=params.f * radius / 2.0)
    _, strongest = jkr.energy_bounds(base, material, radius, rstar=params.f * radius / (1.0 + params.f))
    return weakest, strongest


def compiled_functions(params: RoughParams, models, touch: int) -> dict[str, str]:
    """The JKR laws of the snap-in and loss choices the rough contact runs with (:func:`jkr_params`)."""
    return jkr.law_functions(jkr_params(params, models[touch][1]))


def compiled_slots(params: RoughParams, models, touch: int) -> tuple[str, ...]:
    """The slots those laws need (:func:`grainsim_jkr.model.law_slots`)."""
    return jkr.law_slots(jkr_params(params, models[touch][1]))


def periods(params: RoughParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Spring periods of a both-sides rough contact (longer than the JKR ones: softer springs; the
    normal one shortened by a damping set on this model, see :func:`grainsim_jkr.model.loss_periods`)."""
    return jkr.loss_periods(jkr_params(params), material, rough_constants(params, material, radius), radius, mass,
                            inertia, prefix="rough")


def rest_distance(params: RoughParams, material, ri: float, rj: float) -> float:
    """ri + rj - delta_0 with the adhesive radius of a contact rough on both sides."""
    rstar = params.f * ri * rj / (ri + rj)
    a0 = (9.0 * math.pi * material.gamma * rstar**2 / material.E_star) ** (1.0 / 3.0)
    return ri + rj - a0**2 / (3.0 * rstar)


def twisting_periods(params: RoughParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Period of the 3D twisting spring of a both-sides rough contact (k_tw from the rough a0)."""
    k_tw = jkr.twisting_stiffness(material, rough_constants(params, material, radius)["a0"])
    return {"rough twisting": 2.0 * math.pi / math.sqrt(k_tw * 2.0 / inertia)}


def compiled_functions_3d(params: RoughParams, models, touch: int) -> dict[str, str]:
    """The 3D JKR laws of the snap-in choice the rough contact runs with (:func:`jkr_params`)."""
    return jkr.law3d_functions(jkr_params(params, models[touch][1]))


def compiled_slots_3d(params: RoughParams, models, touch: int) -> tuple[str, ...]:
    """The slot those laws need (:func:`grainsim_jkr.model.law3d_slots`)."""
    return jkr.law3d_slots(jkr_params(params, models[touch][1]))


def unsupported_3d(params: RoughParams) -> list[str]:
    """The rough choices the 3D law does not have yet: those the 3D JKR law lacks, when set on
    this model (an inherited one is refused on the JKR touch model)."""
    return jkr.unsupported_3d(jkr_params(params))


LEDGER = jkr.LEDGER + (
    LedgerEntry("rough_sites", kind="count", doc="broken-neck sites recorded (two per broken neck)"),
    LedgerEntry("rough_sites_dropped", kind="count", doc="sites not recorded because a grain's list was full"),
)

FUNCTIONS = {
    "init": "grainsim_rough.law:init",
    "force": "grainsim_jkr.law:force",
    "steady_force": "grainsim_jkr.law:steady_force",
    "energy": "grainsim_jkr.law:energy",
    "claim": "grainsim_rough.law:claim",
    "on_break": "grainsim_rough.law:on_break",
}

THREE_D = Law3D(
    functions={
        "init": "grainsim_rough.law3d:init", "force": "grainsim_jkr.law3d:force", "energy": "grainsim_jkr.law3d:energy",
        "claim": "grainsim_rough.law3d:claim", "on_break": "grainsim_rough.law3d:on_break",
    },
    slots=jkr.THREE_D.slots,
    ledger=jkr.THREE_D.ledger,
    ledger_after=len(jkr.LEDGER),
    elastic_modes=jkr.THREE_D.elastic_modes,
    periods=twisting_periods,
    unsupported=unsupported_3d,
    compiled_functions=compiled_functions_3d,
    compiled_slots=compiled_slots_3d,
)
"""The 3D law: the 3D JKR contact with the rough adhesion, on scar caps (grainsim_rough.law3d)."""

MODEL = ContactModel(
    name="rough",
    params=RoughParams,
    functions=FUNCTIONS,
    slots=jkr.SLOTS,
    steady_slot="y",
    steady_cut="rolling_friction",
    ledger=LEDGER,
    elastic_modes=jkr.MODEL.elastic_modes,
    role="claim",
    pack=pack,
    periods=periods,
    rest_distance=rest_distance,
    constants=rough_constants,
    check_extras=check_extras,
    energy_bounds=energy_bounds,
    compiled_functions=compiled_functions,
    compiled_slots=compiled_slots,
    time_step_param=jkr.law.P_DT,
    three_d=THREE_D,
    doc="JKR contact with adhesion through the asperity radius f R on broken-neck sites (SPEC section 4)",
)
