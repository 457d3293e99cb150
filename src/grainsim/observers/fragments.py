"""Fragments, sticking efficiency, gyration radius, outcome and the stopping rule (SPEC section 6)."""

from __future__ import annotations

import math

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
from grainsim.analysis.stoprule import bounds_of, proven_final
from grainsim.observers import Observer, checked
from grainsim.timestep import steps_to_max_time
from grainsim.validators import fraction, one_of, positive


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


STOP_RULES = ("proof", "heuristic", "never")


@attrs.frozen
class OutcomeParams:
    """When a run may end before ``run.max_time``, and the outcome statistics
    (docs/physics.md, "Stop rule" and "Outcome")."""

    interval: float = attrs.field(default=25.0, validator=positive)
    """Time between checks (T_n): of the stop rules, and of the connection statistics."""
    stop: str = attrs.field(default="proof", validator=one_of(*STOP_RULES))
    """'proof': end the run once its fragments provably stay as they are until max_time
    (:mod:`grainsim.analysis.stoprule`; a large fragment is never proven, so sticking
    collisions run to max_time); 'heuristic': end it once the motion looks settled
    (the rule below; faster, sometimes wrong, docs/validation.md); 'never': run to max_time.
    Whatever the choice, the summary says when each rule would have ended the run."""
    settle_tolerance: float = attrs.field(default=1e-3, validator=fraction)
    """Heuristic rule: largest growth of the dissipated energy between two checks, as a
    fraction of the initial kinetic energy, for the motion to count as settled."""
    checks: int = attrs.field(default=3, validator=positive)
    """Heuristic rule: consecutive checks that must find the outcome final and the energy settled."""
    approach_tolerance: float = attrs.field(default=0.1, validator=fraction)
    """Heuristic rule: the collision counts as over once the two input aggregates' centres of
    mass move relative to each other at less than this fraction of the initial approach
    speed (stuck), or recede (bounced, broke up)."""


def group_centres(sim) -> tuple[np.ndarray, np.ndarray] | None:
    """Centres of mass and velocities (2, 2) of the two input aggregates; None for a scene of one group."""
    s, groups = sim.state, sim.scene.groups
    if groups.max() < 1:
        return None
    centres, velocities = [], []
    for g in (0, 1):
        m = s.mass[groups == g]
        centres.append((m[:, None] * s.pos[groups == g]).sum(axis=0) / m.sum())
        velocities.append((m[:, None] * s.vel[groups == g]).sum(axis=0) / m.sum())
    return np.array(centres), np.array(velocities)


def approach_speed(sim) -> float:
    """Speed at which the centres of mass of the two input aggregates close in (m/s);
    0 for a scene made of one group."""
    both = group_centres(sim)
    if both is None:
        return 0.0
    (c0, c1), (v0, v1) = both
    axis = c1 - c0
    return float(-(v1 - v0) @ axis / np.linalg.norm(axis))


def connected(sim, labels) -> bool:
    """Whether the two input aggregates are joined: one fragment holds more than half of the
    mass of each (so a bounce that swapped a few grains is not a connection); for a scene of
    one group, whether it is one fragment."""
    s, groups = sim.state, sim.scene.groups
    if groups.max() < 1:
        return bool(labels.max() == 0)
    n = int(labels.max()) + 1
    shares = [np.bincount(labels[groups == g], s.mass[groups == g], minlength=n) / s.mass[groups == g].sum()
              for g in (0, 1)]
    return bool(np.any((shares[0] > 0.5) & (shares[1] > 0.5)))


class OutcomeObserver(Observer):
    """Outcome class (sticking, bouncing, fragmentation), the stop rules, and statistics of
    the run's last quarter that do not hinge on one instant.

    Every ``interval`` it records whether the two input aggregates are connected and the
    distance of their centres of mass, and evaluates both stop rules:

    * proof (:func:`grainsim.analysis.stoprule.proven_final`): the fragments provably stay
      as they are until max_time, so the outcome at max_time is the outcome now;
    * heuristic (the rule of earlier versions): at ``checks`` consecutive checks (1) the
      centres of mass of the input aggregates no longer close in faster than
      ``approach_tolerance`` of the initial speed, and, if all grains form one fragment,
      do not recede faster than that either, (2) no two fragments can meet again if they
      keep their shape (:func:`grainsim.analysis.outcome_is_final`) and (3) the dissipated
      energy grew by less than ``settle_tolerance`` of the initial kinetic energy.

    ``stop`` chooses which one ends the run; the summary reports when each would have, and
    the heuristic's outcome at that moment, so one run to max_time measures both.
    """

    name = "outcome"

    def __init__(self, params: OutcomeParams, context):
        super().__init__(params, context)
        self.streak = 0
        self.last_dissipated = None
        self.initial_approach = None
        self.end_time = None
        self.bounds = None
        self.proof = None
        self.heuristic = None
        self.times: list[float] = []
        self.joined: list[bool] = []
        self.distances: list[float] = []

    def start(self, sim, context):
        self.initial_approach = approach_speed(sim)
        self.every = self.steps_of(self.params.interval, sim, context)
        # The proof's horizon and "final" are about max_time, which run.max_steps may cut short.
        self.end_time = steps_to_max_time(context.config, sim.dt, context.time_unit) * sim.dt
        scene = sim.scene
        self.bounds = bounds_of(scene.models, scene.material, scene.law_radii, scene.reference_radius, scene.touch)

    def observe(self, sim, context):
        s = sim.state
        labels = labels_of(sim)
        t = sim.time / context.time_unit
        self.times.append(t)
        self.joined.append(connected(sim, labels))
        both = group_centres(sim)
        self.distances.append(float(np.linalg.norm(both[0][1] - both[0][0])) if both is not None else math.nan)

        books = sim.books()
        if self.proof is None:
            stored = sum(books["elastic"].values())
            error = books["total"] - sim.ledger.reference_energy
            horizon = max(self.end_time - sim.time, 0.0)
            grains = {"pos": s.pos, "vel": s.vel, "omega": s.omega, "mass": s.mass, "inertia": s.inertia,
                      "radius": s.radius}
            if proven_final(grains, s.pairs(), sim.contact_models(), self.bounds, stored, error, horizon, labels):
                self.proof = verdict_now(t, labels, s)
        if self.heuristic is None and self._heuristic_final(sim, labels, books):
            self.heuristic = verdict_now(t, labels, s)

    def _heuristic_final(self, sim, labels, books) -> bool:
        s = sim.state
        speed = approach_speed(sim)
        limit = self.params.approach_tolerance * max(self.initial_approach, 0.0)
        moving = speed > limit or (labels.max() == 0 and -speed > limit)
        final = not moving and bool(outcome_is_final(labels, s.pos, s.vel, s.mass, s.radius))
        dissipated = sum(books["dissipated"].values())
        settled = self.last_dissipated is not None and abs(dissipated - self.last_dissipated) < (
            self.params.settle_tolerance * sim.ledger.initial_kinetic
        )
        self.last_dissipated = dissipated
        self.streak = self.streak + 1 if (final and settled) else 0
        return self.streak >= self.params.checks

    def should_stop(self, sim, context) -> bool:
        if self.params.stop == "proof":
            return self.proof is not None
        return self.params.stop == "heuristic" and self.heuristic is not None

    SAVED = ("streak", "last_dissipated", "initial_approach", "proof", "heuristic", "times", "joined", "distances")
    """What a checkpoint keeps; the rest is made again by :meth:`start`."""

    def state(self) -> dict:
        return {key: getattr(self, key) for key in self.SAVED}

    def restore(self, state, sim, context) -> None:
        checked(state, streak=int, last_dissipated=(float, type(None)), initial_approach=float,
                proof=(dict, type(None)), heuristic=(dict, type(None)), times=list, joined=list, distances=list)
        if state["streak"] < 0:
            raise ValueError(f"streak must be >= 0, got {state['streak']}")
        for verdict in (state["proof"], state["heuristic"]):
            if verdict is not None:
                checked(verdict, time_tn=float, outcome=str, sticking_efficiency=float)
        series = (state["times"], state["joined"], state["distances"])
        if len({len(s) for s in series}) != 1 or not all(
            checked({"t": t, "j": j, "d": d}, t=float, j=bool, d=float) for t, j, d in zip(*series)
        ):
            raise ValueError("times, joined and distances must be series of equal length (numbers, flags, numbers)")
        for key in self.SAVED:
            setattr(self, key, state[key])

    def finish(self, sim, context) -> dict:
        s = sim.state
        labels = labels_of(sim)
        t_end = sim.time / context.time_unit
        stopped_early = sim.time < self.end_time * (1.0 - 1e-12)
        out = {
            "outcome": classify_outcome(labels, s.pos, s.vel, s.mass),
            "outcome_final": bool(not stopped_early or self.proof is not None),
            "collided": self._collided(sim, labels),
            "stop_rule": self.params.stop,
        }
        for rule, verdict in (("proof", self.proof), ("heuristic", self.heuristic)):
            verdict = verdict or dict.fromkeys(("time_tn", "outcome", "sticking_efficiency"))
            out[f"{rule}_stop_time_tn"] = verdict["time_tn"]
            out[f"{rule}_outcome"] = verdict["outcome"]
            out[f"{rule}_sticking_efficiency"] = verdict["sticking_efficiency"]
        out.update(last_quarter(self.times, self.joined, self.distances, t_end, context.time_unit))
        return out

    def _collided(self, sim, labels) -> bool | None:
        """Whether the input aggregates touched: True once a check found them joined; False when
        the run formed no contact at all (so none between them: a miss, which the outcome rule
        of SPEC section 6 would call a bounce); None when contacts formed but no check saw them
        joined (a touch shorter than ``interval``, or contacts inside one aggregate)."""
        if any(self.joined) or connected(sim, labels):
            return True
        return False if sim.ledger.counts().get("contacts_formed", 0) == 0 else None


def verdict_now(t: float, labels, state) -> dict:
    """What a stop rule firing at time ``t`` (T_n) would report."""
    return {
        "time_tn": t,
        "outcome": classify_outcome(labels, state.pos, state.vel, state.mass),
        "sticking_efficiency": float(sticking_efficiency(labels, state.mass)),
    }


def last_quarter(times, joined, distances, t_end: float, unit: float) -> dict:
    """Statistics of the checks in the last quarter of the run (t >= 3/4 t_end):
    the fraction of them in which the two input aggregates were connected, and the
    least-squares slope of the distance of their centres of mass (m/s; > 0 receding)."""
    times = np.asarray(times, dtype=float)
    late = times >= 0.75 * t_end
    out = {"connected_fraction_last_quarter": None, "separation_speed_last_quarter_m_s": None}
    if not late.any():
        return out
    out["connected_fraction_last_quarter"] = float(np.mean(np.asarray(joined)[late]))
    d = np.asarray(distances, dtype=float)[late]
    if late.sum() >= 2 and np.all(np.isfinite(d)):
        out["separation_speed_last_quarter_m_s"] = float(np.polyfit(times[late] * unit, d, 1)[0])
    return out
