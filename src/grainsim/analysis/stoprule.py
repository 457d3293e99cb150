"""A proof that a collision's fragments stay as they are until the end of the run.

A run may stop before ``run.max_time`` only when the outcome it would report at
``max_time`` is already known (SPEC section 6). The outcome is a function of
the partition of the grains into fragments, so it is known once no fragment
can come apart and no two fragments can touch before ``max_time``. In an
undamped model neither can be read off a settled-looking state: a single
fragment can still split (the issue's seed 5 came apart after 59 000 t_c of
one-fragment vibration). This module proves both from energy and geometry
alone, with no assumption about how the fragments move.

The argument (docs/physics.md, "Stop rule"), for each fragment f in free flight:

* **Free energy.** Every contact law stores energy >= 0 above its ground state
  (``ContactModel.energy``); breaking a contact needs at least
  ``break_energy`` above it (JKR: E_break = 1.5426 F_c delta_c; a neck: pi a^2
  gamma). Outside contact formation the mechanical energy of f only falls
  (spring cuts and breaks dissipate), and a contact that forms starts with at
  most ``formation_energy`` above its ground state (JKR: 0.607 F_c delta_c).
  So the fragment's free energy (internal kinetic energy plus stored energy
  above the ground states) can never exceed
  F_f = K_int + E_stored + (C_max - C_f) formation_energy,
  with C_f its contacts now and C_max the most an n-grain fragment can have:
  min(n(n-1)/2, 3n) in 2D (at most six neighbours per grain), n(n-1)/2 in 3D
  (twelve equal spheres can touch one, but shrunk grains with necks at 2 R0
  can have more: no per-grain cap is assumed).
* **No split.** A contact can break only while it holds its break energy, so
  f cannot lose a contact while F_f < min over its contacts of the break energy.
* **No meeting.** Each grain's speed about the fragment's centre of mass is
  at most u_f = sqrt(2 F_f / m_min), so its reach about that centre grows at
  most as rho_f + u_f t; the centres of mass move uniformly. Two fragments
  cannot touch before the horizon T if the gap D + (s - u_a - u_b) t - rho_a -
  rho_b stays positive for t in [0, T] (linear in t: its ends suffice), with
  D the distance of their centres and s their separation speed (|D(t)| >= D + s t).

Both halves hold together by induction on the first time either fails. A
one-grain fragment has u = 0 and cannot split. In a 2 x 1024-grain collision
the free energy of a large fragment exceeds a contact's break energy by orders
of magnitude, so such a run is never proven final and goes to ``max_time``:
that is the point. Small pieces flying apart are proven final soon.
"""

from __future__ import annotations

import attrs
import numpy as np

from grainsim.state import spin_squares

from .fragments import fragment_kinematics
from .outcome import separation_speed

SAFETY = 1.1
"""The free energy is taken 10 % larger than computed, on top of the integrator's measured
energy error: the books close to O(dt^2), not exactly."""


@attrs.frozen
class EnergyBounds:
    """What the proof needs to know of the contact models in play.

    ``break_energy[m]``: the least energy above its ground state a contact of model id m holds
    when it breaks (J; NaN when the model does not say); ``formation_energy``: the most a new
    contact holds when it forms (J; NaN when unknown)."""

    break_energy: np.ndarray
    formation_energy: float


def bounds_of(scene_models, material, radii, reference_radius: float, touch: int) -> EnergyBounds:
    """The scene's :class:`EnergyBounds`, from each model's ``energy_bounds``, taken at the
    smallest and largest radius in play (the bounds grow with the radius)."""
    sizes = (float(np.min(radii)), float(np.max(radii)), float(reference_radius))
    breaks, forms = [], []
    for mid, (model, params) in enumerate(scene_models):
        if model.energy_bounds is None:
            breaks.append(np.nan)
            forms.append(np.nan if mid == touch or model.role == "claim" else 0.0)
            continue
        values = np.array([model.energy_bounds(params, material, r) for r in sizes])
        breaks.append(values[:, 0].min())
        forms.append(values[:, 1].max() if mid == touch or model.role == "claim" else 0.0)
    return EnergyBounds(np.array(breaks, dtype=float), float(max(forms)))


def proven_final(grains: dict, pairs, contact_models, bounds: EnergyBounds, stored_energy: float,
                 energy_error: float, horizon: float, labels: np.ndarray) -> bool:
    """Whether the fragments of ``labels`` provably stay as they are for ``horizon`` seconds
    (see the module docstring).

    ``grains``: arrays ``pos`` (N, D), ``vel`` (N, D), ``omega`` ((N,) in 2D, (N, 3) in 3D), ``mass``, ``inertia``,
    ``radius`` (N,); ``pairs`` (C, 2) the contacts and ``contact_models`` their model ids;
    ``stored_energy``: the elastic energy of all contacts above their ground states (J;
    each fragment is charged all of it, which is safe); ``energy_error``: the
    integrator's energy error so far (J).
    """
    pos, vel, mass, radius = grains["pos"], grains["vel"], grains["mass"], grains["radius"]
    n_fragments = int(labels.max()) + 1
    if n_fragments == 1 and len(pairs) == 0:
        return True
    kin = fragment_kinematics(labels, pos, vel, mass)
    relative = vel - kin.velocity[labels]
    internal = 0.5 * mass * np.sum(relative**2, axis=1) + 0.5 * grains["inertia"] * spin_squares(grains["omega"])
    members = np.bincount(labels, minlength=n_fragments)
    contact_fragment = labels[pairs[:, 0]]
    contacts = np.bincount(contact_fragment, minlength=n_fragments)
    most = members * (members - 1) // 2
    if pos.shape[1] == 2:
        most = np.minimum(most, 3 * members)
    free = (np.bincount(labels, internal, minlength=n_fragments) + stored_energy
            + (most - contacts) * bounds.formation_energy + abs(energy_error)) * SAFETY
    weakest = np.full(n_fragments, np.inf)
    with np.errstate(invalid="ignore"):  # NaN: a model without bounds
        np.minimum.at(weakest, contact_fragment, bounds.break_energy[contact_models])
    several = members > 1
    # NaN (a model that gives no bounds) fails the comparison: not proven.
    if not np.all(free[several] < weakest[several]):
        return False
    if n_fragments == 1:
        return True
    lightest = np.full(n_fragments, np.inf)
    np.minimum.at(lightest, labels, mass)
    speed = np.where(several, np.sqrt(2.0 * free / lightest), 0.0)
    reach = np.zeros(n_fragments)
    np.maximum.at(reach, labels, np.linalg.norm(pos - kin.centre[labels], axis=1) + radius)
    for a in range(n_fragments - 1):
        b = np.arange(a + 1, n_fragments)
        distance = np.linalg.norm(kin.centre[b] - kin.centre[a], axis=1)
        closing = separation_speed(kin.centre[a], kin.centre[b], kin.velocity[a], kin.velocity[b])
        closing = closing - speed[a] - speed[b]
        room = reach[a] + reach[b]
        if np.any(distance <= room) or np.any(distance + closing * horizon <= room):
            return False
    return True
