"""Broken sintered necks by mode, and the energy scales of the collision (SPEC section 6)."""

from __future__ import annotations

import math

from grainsim.observers import Observer
from grainsim.scenes import scene_dimensions

MODES = ("rolling", "sliding", "stretching")
"""The break modes of a neck in 2D."""
MODES_3D = MODES + ("twisting",)
"""In 3D the neck also breaks in torsion (grainsim_sinter.law3d)."""


def collision_energy(context) -> float:
    """E_k = m Vc^2 / 4 with m the grain mass (SPEC sections 5 and 6); 0 without a collision."""
    config = context.config
    velocity = getattr(config.scene_params, "velocity", 0.0)
    return config.material.grain_mass(config.grains.radius) * velocity**2 / 4.0


class NeckObserver(Observer):
    """Necks broken in each mode (twisting too in 3D), per grain, against E_k / E_sint."""

    name = "necks"

    def finish(self, sim, context) -> dict:
        counts = sim.ledger.counts()
        n = sim.state.n_grains
        config = context.config
        modes = MODES_3D if scene_dimensions(config) == 3 else MODES
        broken = {mode: counts.get(f"necks_broken_{mode}", 0) for mode in modes}
        beta = config.sinter.beta if config.sinter is not None else None
        e_sint = math.pi * config.material.gamma * (beta * config.grains.radius) ** 2 if beta else None
        return {
            "broken_necks": broken,
            "broken_necks_per_grain": {mode: value / n for mode, value in broken.items()},
            "E_sint_J": e_sint,
            "E_k_over_E_sint": collision_energy(context) / e_sint if e_sint else None,
        }


class ContactCountObserver(Observer):
    """Mean contacts per grain at start and end, by model, and E_k / E_roll."""

    name = "contacts"

    def finish(self, sim, context) -> dict:
        config = context.config
        jkr = config.contacts.models.get("jkr")
        xi_c = getattr(jkr, "xi_c", None)
        e_roll = 6 * math.pi**2 * config.material.gamma * config.grains.radius * xi_c if xi_c else None
        n = sim.state.n_grains
        return {
            "initial_mean_contacts_per_grain": 2.0 * len(sim.scene.pairs) / n,
            "E_roll_J": e_roll,
            "E_k_over_E_roll": collision_energy(context) / e_roll if e_roll else None,
        }
