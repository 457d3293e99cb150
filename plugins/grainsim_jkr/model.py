"""JKR non-sintered contact: parameters, derived constants and registration record."""

from __future__ import annotations

import math

import attrs

from grainsim.configtools import added_option
from grainsim.contact import ContactModel, Law3D, LedgerEntry
from grainsim.validators import FieldError, non_negative, one_of, positive
from grainsim_jkr import law, law3d, losses

SLIDING_STIFFNESS = {"source": 1.0, "wada": 0.5}
"""k_t = factor * 8 G a0 / (2 - nu): the source's value, or Wada et al.'s k_s = 8 G* a0."""

SNAP_IN = ("motion", "dissipated")
"""Where the energy released when a contact forms goes (law module docstring, "Snap-in")."""

DISSIPATED_FUNCTIONS = {
    role: f"grainsim_jkr.law:{role}_dissipated" for role in ("force", "steady_force", "steady_plain", "energy")
}
"""The laws of contacts born in equilibrium, which read the normal offset."""

LOSS_FUNCTIONS = {role: f"grainsim_jkr.losses:{role}_losses" for role in ("force", "steady_force", "energy")}
"""The laws with normal damping and adhesion hysteresis (they read the offset too)."""

LOSS_SLOTS = ("dist_prev", "damping_prev")
"""Slots of the loss laws: centre distance and damping force at the last force evaluation."""


@attrs.frozen
class JKRParams:
    """Parameters of the JKR contact (SPEC section 2)."""

    xi_c: float = attrs.field(default=2.0e-10, validator=positive)
    """Critical rolling displacement (m); the source also uses 30e-10."""
    sliding_stiffness: str = attrs.field(default="source", validator=one_of(*SLIDING_STIFFNESS))
    """'source': k_t = 8 G a0 / (2 - nu) (source Eqs. 11-12); 'wada': half of it."""
    snap_in: str = added_option("motion", validator=one_of(*SNAP_IN))
    """Energy released when a contact forms (0.607 F_c delta_c): 'motion', it stays in the new contact
    and becomes motion; 'dissipated', the contact is born in equilibrium and the energy is booked to
    ``snap_in``, as the elastic waves of a real snap-in would carry it away."""
    damping_time: float = added_option(0.0, validator=non_negative)
    """T_vis (s) of the viscoelastic normal damping F_d = (2 T_vis E* / nu^2) a d(delta)/dt
    (grainsim_jkr.losses; docs/physics.md, "Normal losses"); 0: no damping."""
    adhesion_hysteresis: float = added_option(0.0, validator=non_negative)
    """Delta gamma / gamma: the surface energy is gamma while a contact grows and gamma (1 + this)
    while it shrinks, the contact radius pinned in between; 0: no hysteresis."""

    def has_losses(self) -> bool:
        """Whether a normal loss is on (the kernel then compiles the laws of grainsim_jkr.losses)."""
        return self.damping_time > 0.0 or self.adhesion_hysteresis > 0.0

    def check_config(self, config) -> None:
        """The damping coefficient 2 T_vis E* / nu^2 needs a Poisson ratio other than 0."""
        check_damping(self.damping_time, config.material)


def check_damping(damping_time: float | None, material) -> None:
    """Refuse a damping time with material.nu = 0 (its coefficient would be infinite)."""
    if damping_time and material.nu == 0.0:
        raise FieldError("damping_time", "the normal damping 2 T_vis E* / nu^2 a d(delta)/dt needs material.nu != 0 "
                                         f"(got nu = 0 with damping_time = {damping_time:g} s)")


def jkr_constants(params: JKRParams, material, radius: float, rstar: float | None = None) -> dict[str, float]:
    """Closed-form JKR quantities for two equal grains of ``radius`` (SI).

    ``rstar`` overrides the reduced radius used by the adhesion (rough contacts).
    """
    rstar = radius / 2.0 if rstar is None else rstar
    e_star, gamma = material.E_star, material.gamma
    a0 = (9.0 * math.pi * gamma * rstar**2 / e_star) ** (1.0 / 3.0)
    f_c = 3.0 * math.pi * gamma * rstar
    delta_0 = a0**2 / (3.0 * rstar)
    delta_c = a0**2 / (2.0 * 6.0 ** (1.0 / 3.0) * rstar)
    k_t = SLIDING_STIFFNESS[params.sliding_stiffness] * 8.0 * material.G * a0 / (2.0 - material.nu)
    mass = material.grain_mass(radius)
    return {
        "a0": a0,
        "beta_0": a0 / radius,
        "F_c": f_c,
        "delta_0": delta_0,
        "delta_c": delta_c,
        "E_break": law.E_BREAK_COEFF * f_c * delta_c,
        "k_n": 6.0 * f_c / (5.0 * delta_0),
        "k_r": 4.0 * f_c / rstar,
        "k_t": k_t,
        "u_t_c": (2.0 - material.nu) * a0 / (16.0 * math.pi),
        "xi_c": params.xi_c,
        "E_roll": 6.0 * math.pi**2 * gamma * radius * params.xi_c,
        "t_c": math.sqrt(0.5 * mass * delta_c / f_c),
    }


def energy_bounds(params: JKRParams, material, radius: float, rstar: float | None = None) -> tuple[float, float]:
    """(E_break, energy at formation) above equilibrium for two grains of ``radius``:
    1.5426 and 0.607 F_c delta_c (0 with ``snap_in: dissipated``: born in equilibrium).
    Only the normal energy counts towards a break (the rolling and sliding springs hold
    energy on top of it), so E_break is the least a breaking contact holds. ``rstar`` as
    in :func:`jkr_constants`. With adhesion hysteresis a contact breaks at the end of the
    unloading curve, holding at least the (larger) energy there: the smaller of the two is
    returned, which stays a lower bound."""
    c = jkr_constants(params, material, radius, rstar)
    scale = c["F_c"] * c["delta_c"]
    forming = 0.0 if params.snap_in == "dissipated" else law.FORM_COEFF * scale
    q = (1.0 + params.adhesion_hysteresis) ** (1.0 / 3.0)
    unloading = losses.break_energy.py_func(q) * c["F_c"] * c["delta_0"]
    return min(law.E_BREAK_COEFF * scale, unloading), forming


def params_vector(params: JKRParams, material, adhesion: float = 1.0):
    """:func:`grainsim_jkr.law.params_vector` for these parameters (``adhesion``: the scene's
    :attr:`~grainsim.simulation.Scene.adhesion_scale`)."""
    return law.params_vector(
        material, params.xi_c, SLIDING_STIFFNESS[params.sliding_stiffness], params.snap_in == "dissipated",
        params.damping_time, params.adhesion_hysteresis, adhesion,
    )


def pack(params: JKRParams, material, scene):
    """The jitted functions' parameter vector; JKR needs no per-grain arrays."""
    return params_vector(params, material, scene.adhesion_scale), ()


def law_functions(params: JKRParams) -> dict[str, str]:
    """The laws these parameters compile in place of the default ones: the loss laws when a normal
    loss is on (whatever ``snap_in``), the offset laws for ``snap_in: dissipated``, none for the
    defaults (whose kernel is then the one without the choices)."""
    if params.has_losses():
        return dict(LOSS_FUNCTIONS)
    return dict(DISSIPATED_FUNCTIONS) if params.snap_in == "dissipated" else {}


def law_slots(params: JKRParams) -> tuple[str, ...]:
    """The slots the compiled laws need beyond :data:`SLOTS`."""
    return LOSS_SLOTS if params.has_losses() else ()


def compiled_functions(params: JKRParams, models, touch: int) -> dict[str, str]:
    """See :attr:`grainsim.contact.ContactModel.compiled_functions`."""
    return law_functions(params)


def compiled_slots(params: JKRParams, models, touch: int) -> tuple[str, ...]:
    """See :attr:`grainsim.contact.ContactModel.compiled_slots`."""
    return law_slots(params)


def damping_ratio(params: JKRParams, material, constants: dict[str, float], mass: float) -> float:
    """zeta = c / (2 sqrt(k_n m/2)) of the normal spring at equilibrium, c = (2 T_vis E* / nu^2) a0."""
    c = 2.0 * params.damping_time * material.E_star / material.nu**2 * constants["a0"]
    return c / (2.0 * math.sqrt(constants["k_n"] * 0.5 * mass))


def stability_factor(zeta: float) -> float:
    """sqrt(1 + zeta^2) - zeta: velocity Verlet with the damping rate taken one step back is stable
    for omega dt < 2 (sqrt(1 + zeta^2) - zeta) (docs/physics.md, "Normal losses"), so the normal
    spring counts as a spring of that factor times its period."""
    return math.sqrt(1.0 + zeta * zeta) - zeta


def spring_periods(constants: dict[str, float], radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Oscillation periods 2 pi / omega of the JKR springs between two equal grains.

    normal: k_n on the reduced mass m/2; sliding: k_t on a tangential slip that
    both translation (1/m each) and rotation (R^2/I each) feed; rolling: k_r R*^2
    on the relative rotation (1/I each).
    """
    rstar = radius / 2.0
    omega2 = {
        "jkr normal": constants["k_n"] * 2.0 / mass,
        "jkr sliding": constants["k_t"] * (2.0 / mass + 2.0 * radius**2 / inertia),
        "jkr rolling": constants["k_r"] * rstar**2 * 2.0 / inertia,
    }
    return {name: 2.0 * math.pi / math.sqrt(w2) for name, w2 in omega2.items()}


def loss_periods(params: JKRParams, material, constants: dict[str, float], radius: float, mass: float,
                 inertia: float, prefix: str = "jkr") -> dict[str, float]:
    """:func:`spring_periods` with the normal spring's period shortened by the damping's
    :func:`stability_factor` (and renamed ``<prefix> normal (damped)``), so that the time step and
    its check (grainsim.checks) keep their margin to the damped spring's stability limit."""
    out = {name.replace("jkr", prefix): value for name, value in spring_periods(constants, radius, mass, inertia).items()}
    if params.damping_time > 0.0:
        normal = out.pop(f"{prefix} normal")
        zeta = damping_ratio(params, material, constants, mass)
        out[f"{prefix} normal (damped)"] = normal * stability_factor(zeta)
    return out


def periods(params: JKRParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Spring periods of this model (see :func:`loss_periods`)."""
    return loss_periods(params, material, jkr_constants(params, material, radius), radius, mass, inertia)


def rest_distance(params: JKRParams, material, ri: float, rj: float) -> float:
    """A JKR contact rests at ri + rj - delta_0, not at ri + rj (SPEC section 5)."""
    rstar = ri * rj / (ri + rj)
    a0 = (9.0 * math.pi * material.gamma * rstar**2 / material.E_star) ** (1.0 / 3.0)
    return ri + rj - a0**2 / (3.0 * rstar)


SLOTS = (
    "y", "a0", "F_c", "delta_0", "delta_c", "k_r", "k_t", "u_t_c", "rstar_adh", "inv_delta_0", "rstar", "offset",
    "roll_cos_d", "roll_sin_d", "roll_inv_h",
)
"""``offset``: delta_form - delta_0 of a contact born in equilibrium (``snap_in: dissipated``), else 0.
``roll_cos_d``, ``roll_sin_d``, ``roll_inv_h``: the constants of the contact's rolling cut
(law.cut_constants)."""

LEDGER = (
    LedgerEntry("rolling_friction", doc="energy dissipated by cutting the rolling spring"),
    LedgerEntry("sliding_friction", doc="energy dissipated by cutting the sliding spring"),
    LedgerEntry("break_nonsintered", doc="stored energy lost when a contact breaks at -delta_c (E_break each)"),
    LedgerEntry("contact_formation", doc="minus the elastic energy that forming contacts release (0.607 F_c delta_c "
                "each at delta = 0)"),
    LedgerEntry("snap_in", doc="the part of it dissipated at formation (all of it with snap_in: dissipated, "
                "none with motion)"),
    LedgerEntry("contacts_broken", kind="count"),
    LedgerEntry("contacts_formed", kind="count"),
    LedgerEntry("normal_damping", doc="work of the viscoelastic normal damping force (damping_time > 0)"),
    LedgerEntry("adhesion_hysteresis", doc="2 Delta gamma per area of contact lost while a contact shrinks "
                "(adhesion_hysteresis > 0)"),
)

def twisting_stiffness(material, a0: float) -> float:
    """k_tw = (16/3) G a0^3 (N m / rad), the 3D law's twisting spring (grainsim_jkr.law3d)."""
    return law3d.TWIST_FACTOR * material.G * a0**3


def twisting_periods(params: JKRParams, material, radius: float, mass: float, inertia: float) -> dict[str, float]:
    """Period of the 3D twisting spring between two equal grains: k_tw on the relative rotation
    about the line of centres (1/I each)."""
    k_tw = twisting_stiffness(material, jkr_constants(params, material, radius)["a0"])
    return {"jkr twisting": 2.0 * math.pi / math.sqrt(k_tw * 2.0 / inertia)}


DISSIPATED_3D_FUNCTIONS = {role: f"grainsim_jkr.law3d:{role}_dissipated" for role in ("force", "energy")}
"""The 3D laws of contacts born in equilibrium, which read the normal offset."""


def law3d_functions(params: JKRParams, models=None, touch: int = 0) -> dict[str, str]:
    """The 3D laws these parameters compile in place of the default ones: the offset laws for
    ``snap_in: dissipated``, none for the default (whose kernel is then the one without the choice)."""
    return dict(DISSIPATED_3D_FUNCTIONS) if params.snap_in == "dissipated" else {}


def law3d_slots(params: JKRParams, models=None, touch: int = 0) -> tuple[str, ...]:
    """The slot the 3D offset laws need beyond the 3D slots (grainsim_jkr.law3d.OFFSET)."""
    return ("offset",) if params.snap_in == "dissipated" else ()


def unsupported_3d(params: JKRParams) -> list[str]:
    """The JKR choices the 3D law does not have yet (the normal losses)."""
    defaults = JKRParams()
    out = []
    for key in ("damping_time", "adhesion_hysteresis"):
        if getattr(params, key) != getattr(defaults, key):
            out.append(f"{key}: only its default ({getattr(defaults, key)!r}) exists in 3D so far")
    return out


THREE_D = Law3D(
    functions={role: f"grainsim_jkr.law3d:{role}" for role in ("init", "force", "steady_force", "energy")},
    slots=SLOTS[: law.RSTAR + 1] + ("k_twist",),
    steady_slot=SLOTS[law.Y],
    ledger=(LedgerEntry("twisting_friction", doc="energy dissipated by cutting the twisting spring (3D)"),),
    elastic_modes=("twisting",),
    periods=twisting_periods,
    unsupported=unsupported_3d,
    compiled_functions=law3d_functions,
    compiled_slots=law3d_slots,
)
"""The 3D law: normal, rolling, sliding and twisting on contact pointers (grainsim_jkr.law3d)."""

FUNCTIONS = {
    role: f"grainsim_jkr.law:{role}" for role in (
        "init", "force", "steady_force", "steady_plain", "steady_cut_due", "energy")
}

MODEL = ContactModel(
    name="jkr",
    params=JKRParams,
    functions=FUNCTIONS,
    slots=SLOTS,
    steady_slot="y",
    steady_cut="rolling_friction",
    ledger=LEDGER,
    elastic_modes=("normal", "rolling", "sliding"),
    role="touch",
    pack=pack,
    periods=periods,
    rest_distance=rest_distance,
    constants=jkr_constants,
    energy_bounds=energy_bounds,
    compiled_functions=compiled_functions,
    compiled_slots=compiled_slots,
    time_step_param=law.P_DT,
    three_d=THREE_D,
    doc="JKR adhesion with rolling and sliding friction (Dominik & Tielens 1997; Wada et al. 2007)",
)
