"""Fragments, sticking efficiency, gyration radius, outcome and the stopping rule (SPEC section 6)."""

from __future__ import annotations

import attrs
import numpy as np

from grainsim.analysis import (
    classify_outcome,
    fragment_labels,
    fragment_mass_fraction,
    fragment_masses,
    gyration_radius,
    outcome_is_final,
    sticking_efficiency,
)
from grainsim.observers import Observer, checked
from grainsim.validators import fraction, positive


def labels_of(sim) -> np.ndarray:
    """Fragment label of every grain (0 = heaviest), through contacts of any model."""
    return fragment_labels(sim.state.n_grains, sim.state.pairs(), sim.state.mass)


class FragmentObserver(Observer):
    """At the end: sticking efficiency, Rg of the largest fragment, fragment mass fraction."""

    name = "fragments"

    def finish(self, sim, context) -> dict:
        s = sim.state
        labels = labels_of(sim)
        largest = labels == 0
        masses = fragment_masses(labels, s.mass)
        return {
            "fragments": int(labels.max()) + 1,
            "fragment_grains": np.bincount(labels).tolist()[:20],
            "largest_fragment_mass_fraction": float(masses[0] / masses.sum()),
            "sticking_efficiency": float(sticking_efficiency(labels, s.mass)),
            "gyration_radius_R": float(gyration_radius(s.pos, s.mass, largest) / sim.scene.reference_radius),
            "fragment_mass_fraction": float(fragment_mass_fraction(labels, s.mass)),
        }


@attrs.frozen
class OutcomeParams:
    """When the outcome is settled, and how it is classified (docs/physics.md, 'Outcome')."""

    interval: float = attrs.field(default=200.0, validator=positive)
    """Time between checks of the stopping rule, in t_c."""
    settle_tolerance: float = attrs.field(default=1e-3, validator=fraction)
    """Largest growth of the dissipated energy between two checks, as a fraction of
    the initial kinetic energy, for the motion to count as settled."""
    checks: int = attrs.field(default=3, validator=positive)
    """Consecutive checks that must find the outcome final and the energy settled."""
    approach_tolerance: float = attrs.field(default=0.1, validator=fraction)
    """The collision of the two input aggregates counts as over once their centres of
    mass move relative to each other at less than this fraction of the initial
    approach speed (stuck), or recede (bounced, broke up)."""
    stop: bool = True
    """End the run once the outcome can no longer change."""


def approach_speed(sim) -> float:
    """Speed at which the centres of mass of the two input aggregates close in (m/s);
    0 for a scene made of one group."""
    s, groups = sim.state, sim.scene.groups
    if groups.max() < 1:
        return 0.0
    centres, velocities = [], []
    for g in (0, 1):
        m = s.mass[groups == g]
        centres.append((m[:, None] * s.pos[groups == g]).sum(axis=0) / m.sum())
        velocities.append((m[:, None] * s.vel[groups == g]).sum(axis=0) / m.sum())
    axis = centres[1] - centres[0]
    return float(-(velocities[1] - velocities[0]) @ axis / np.linalg.norm(axis))


class OutcomeObserver(Observer):
    """Outcome class (sticking, bouncing, fragmentation) and the stopping rule.

    The run stops when, at ``checks`` consecutive checks, (1) the centres of
    mass of the two input aggregates no longer close in faster than
    ``approach_tolerance`` of the initial speed, and if all grains form one
    fragment they also do not recede faster than that (stuck, not still
    rebounding inside one fragment), (2) no two fragments can meet again
    (:func:`grainsim.analysis.outcome_is_final`) and (3) the dissipated energy
    grew by less than ``settle_tolerance`` of the initial kinetic energy since
    the previous check.
    """

    name = "outcome"

    def __init__(self, params: OutcomeParams, context):
        super().__init__(params, context)
        self.every = None
        self.streak = 0
        self.final = False
        self.last_dissipated = None
        self.initial_approach = None

    def start(self, sim, context):
        self.initial_approach = approach_speed(sim)
        self.every = max(1, round(self.params.interval * context.time_unit / sim.dt))

    def observe(self, sim, context):
        s = sim.state
        labels = labels_of(sim)
        speed = approach_speed(sim)
        limit = self.params.approach_tolerance * max(self.initial_approach, 0.0)
        moving = speed > limit or (labels.max() == 0 and -speed > limit)
        self.final = not moving and bool(outcome_is_final(labels, s.pos, s.vel, s.mass, s.radius))
        dissipated = sum(sim.ledger.channels().values())
        settled = self.last_dissipated is not None and abs(dissipated - self.last_dissipated) < (
            self.params.settle_tolerance * sim.ledger.initial_kinetic
        )
        self.last_dissipated = dissipated
        self.streak = self.streak + 1 if (self.final and settled) else 0

    def should_stop(self, sim, context) -> bool:
        return self.params.stop and self.streak >= self.params.checks

    def state(self) -> dict:
        return {"streak": self.streak, "final": self.final, "last_dissipated": self.last_dissipated,
                "initial_approach": self.initial_approach}

    def restore(self, state, sim, context) -> None:
        checked(state, streak=int, final=bool, last_dissipated=(float, type(None)), initial_approach=float)
        if state["streak"] < 0:
            raise ValueError(f"streak must be >= 0, got {state['streak']}")
        for key, value in state.items():
            setattr(self, key, value)

    def finish(self, sim, context) -> dict:
        s = sim.state
        labels = labels_of(sim)
        return {
            "outcome": classify_outcome(labels, s.pos, s.vel, s.mass),
            "outcome_final": bool(outcome_is_final(labels, s.pos, s.vel, s.mass, s.radius)),
        }
