"""The proof that fragments stay as they are (grainsim.analysis.stoprule): its energy
bounds against closed forms, its verdicts on hand-made states, and its soundness on
small simulated collisions (stopped by the proof, or run to max_time: same outcome)."""

import math

import numpy as np
from pytest import approx
from scipy.integrate import quad

import grainsim
from grainsim.analysis.stoprule import EnergyBounds, proven_final
from grainsim.material import Material
from grainsim_jkr.model import JKRParams, energy_bounds, jkr_constants

R = 0.1e-6
MAT = Material()
C = jkr_constants(JKRParams(), MAT, R)
M = MAT.grain_mass(R)


def jkr_work(x_from, x_to):
    """Work of the JKR force between contact radii x = a/a0 (SPEC section 2's parametric
    F(x), delta(x)), by quadrature: independent of the law's closed-form energy."""
    force = lambda x: 4.0 * C["F_c"] * (x**3 - x**1.5)  # noqa: E731
    ddelta = lambda x: C["delta_0"] * (6.0 * x - x**-0.5)  # noqa: E731
    return quad(lambda x: force(x) * ddelta(x), x_from, x_to)[0]


def test_jkr_bounds_are_the_work_of_the_force():
    """E_break = work from equilibrium (x = 1) to the break (x = 6^(-2/3)); the energy at
    formation = work from equilibrium to delta = 0 (x^(3/2) = 2/3). Quadrature to 1e-10."""
    breaking, forming = energy_bounds(JKRParams(), MAT, R)
    assert breaking == approx(jkr_work(1.0, 6.0 ** (-2.0 / 3.0)), rel=1e-8)
    assert forming == approx(jkr_work(1.0, (2.0 / 3.0) ** (2.0 / 3.0)), rel=1e-8)
    assert breaking / (C["F_c"] * C["delta_c"]) == approx(1.5426, abs=1e-4)
    assert forming / (C["F_c"] * C["delta_c"]) == approx(0.607, abs=1e-3)


def grains(pos, vel, omega=None):
    pos, vel = np.asarray(pos, float) * R, np.asarray(vel, float)
    n = len(pos)
    return {"pos": pos, "vel": vel, "omega": np.zeros(n) if omega is None else np.asarray(omega, float),
            "mass": np.full(n, M), "inertia": np.full(n, 0.4 * M * R * R), "radius": np.full(n, R)}


BOUNDS = EnergyBounds(np.array([energy_bounds(JKRParams(), MAT, R)[0]]), energy_bounds(JKRParams(), MAT, R)[1])
NO_PAIRS = np.zeros((0, 2), dtype=np.int64)
HORIZON = 1e-5  # s, about 8000 T_n


def verdict(g, pairs=NO_PAIRS, bounds=BOUNDS, stored=0.0, horizon=HORIZON):
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    from grainsim.analysis import fragment_labels

    labels = fragment_labels(len(g["mass"]), pairs, g["mass"])
    return proven_final(g, pairs, np.zeros(len(pairs), dtype=np.int64), bounds, stored, 0.0, horizon, labels)


def test_single_grains_receding_are_final_and_approaching_are_not():
    assert verdict(grains([[0, 0], [3, 0]], [[-1, 0], [1, 0]]))
    assert not verdict(grains([[0, 0], [3, 0]], [[1, 0], [-1, 0]]))
    # Passing each other: they recede along the centre line now, but would not touch anyway.
    assert verdict(grains([[0, 0], [3, 5]], [[0, -1], [0, 1]]))


def test_touching_grains_are_not_final():
    assert not verdict(grains([[0, 0], [1.9, 0]], [[-1, 0], [1, 0]]))


def test_a_dimer_is_final_only_below_its_break_energy():
    """A JKR dimer with internal kinetic energy k E_break, far from a lone grain moving away."""
    e_break = BOUNDS.break_energy[0]

    def dimer(k):
        u = math.sqrt(k * e_break / M)  # two grains at +-u: internal energy k E_break
        return grains([[0, 0], [2, 0], [400, 0]], [[0, u], [0, -u], [5, 0]])

    # Free energy 1.1 (k E_break + 0) must stay below E_break: k < 0.9.
    assert verdict(dimer(0.5), [[0, 1]])
    assert not verdict(dimer(0.95), [[0, 1]])
    # Stored elastic energy counts as well.
    assert not verdict(dimer(0.5), [[0, 1]], stored=0.5 * e_break)


def test_reach_grows_with_the_internal_speed_over_the_horizon():
    """A dimer vibrating with half its break energy can reach u t further: a lone grain
    receding slowly is safe for a short horizon, not for a long one."""
    e_break = BOUNDS.break_energy[0]
    u = math.sqrt(0.5 * e_break / M)
    g = grains([[0, 0], [2, 0], [10, 0]], [[0, u], [0, -u], [0.01, 0]])
    assert verdict(g, [[0, 1]], horizon=1e-9)
    assert not verdict(g, [[0, 1]], horizon=1e-5)


def test_a_model_without_bounds_is_never_proven():
    g = grains([[0, 0], [2, 0], [400, 0]], [[0, 0], [0, 0], [5, 0]])
    unknown = EnergyBounds(np.array([np.nan]), np.nan)
    assert not verdict(g, [[0, 1]], bounds=unknown)
    # Single grains need no bounds.
    assert verdict(grains([[0, 0], [3, 0]], [[-1, 0], [1, 0]]), bounds=unknown)


def run_pair(velocity, stop, max_time=400, max_steps=None):
    config = grainsim.load_config({
        "scene": "pair", "pair": {"velocity": velocity, "bonded": False, "separation": 2.2},
        "run": {"max_time": max_time, "max_steps": max_steps},
        "observers": {"fragments": {}, "outcome": {"stop": stop, "interval": 2}},
    })
    return grainsim.run(config).summary


def test_a_bouncing_pair_stops_once_proven_and_agrees_with_the_full_run():
    """Two JKR grains at 30 m/s bounce (kinetic energy 4 E_break, no damping): the proof
    fires soon after they separate, and the run to max_time ends the same way."""
    stopped, full = run_pair(30.0, "proof"), run_pair(30.0, "never")
    assert stopped["stopped_by"] == "outcome" and stopped["simulated_time_tn"] < 40
    assert full["stopped_by"] == "max_time" and full["simulated_time_tn"] == approx(400, rel=1e-3)
    assert stopped["proof_stop_time_tn"] == approx(full["proof_stop_time_tn"])
    for key in ("fragments", "sticking_efficiency", "outcome"):
        assert stopped[key] == full[key], key
    assert stopped["fragments"] == 2 and stopped["outcome_final"] and full["outcome_final"]


def test_a_run_cut_by_max_steps_says_so():
    """``run.max_steps`` ending a run before max_time reads as such: ``stopped_by`` is
    ``max_steps``, and the outcome is final only where the proof, whose horizon stays
    max_time, showed it (before, the cut read as max_time and every outcome as final)."""
    full = run_pair(30.0, "never")
    approaching = run_pair(30.0, "never", max_steps=10)
    assert approaching["stopped_by"] == "max_steps" and not approaching["outcome_final"]
    assert approaching["proof_stop_time_tn"] is None
    past_the_proof = run_pair(30.0, "never", max_steps=full["steps"] // 4)
    assert full["proof_stop_time_tn"] < past_the_proof["simulated_time_tn"] < 400 / 3
    assert past_the_proof["stopped_by"] == "max_steps" and past_the_proof["outcome_final"]
    assert past_the_proof["proof_stop_time_tn"] == full["proof_stop_time_tn"]


def test_a_pair_that_sticks_below_its_break_energy_is_proven():
    """At 1 m/s the pair's kinetic energy plus the snap-in energy (0.607 F_c delta_c) stay
    below E_break: it can never separate, and the proof says so; the run to max_time agrees."""
    stopped, full = run_pair(1.0, "proof"), run_pair(1.0, "never")
    assert stopped["stopped_by"] == "outcome" and full["stopped_by"] == "max_time"
    assert stopped["fragments"] == full["fragments"] == 1
    assert stopped["outcome"] == full["outcome"] == "sticking"


def test_proof_stop_agrees_with_the_run_to_max_time():
    """Small non-sintered aggregates at 80 m/s shatter into single grains and dimers.
    Wherever the proof stops a run, the same run to max_time has the same fragments
    (count, sizes, outcome); and it does stop some (else the test would compare a run with
    itself). Small sintered pieces keep more vibration energy than one neck's surface
    energy after such a collision and are not proven (docs/physics.md, "Stop rule")."""
    def run(seed, stop):
        config = grainsim.load_config({
            "seed": seed, "scene": "collision",
            "collision": {"velocity": 80.0, "aggregates": [{"generator": "bcca", "grains": 4}]},
            "run": {"max_time": 500},
            "observers": {"fragments": {}, "outcome": {"stop": stop, "interval": 5}},
        })
        return grainsim.run(config).summary

    stopped_early = 0
    for seed in (1, 2, 3):
        stopped, full = run(seed, "proof"), run(seed, "never")
        stopped_early += stopped["stopped_by"] == "outcome"
        assert stopped["proof_stop_time_tn"] == full["proof_stop_time_tn"]
        for key in ("fragments", "fragment_grains", "sticking_efficiency", "outcome"):
            assert stopped[key] == full[key], (seed, key)
    assert stopped_early >= 1


def test_3d_fragments_get_no_per_grain_contact_cap():
    """A lone 20-grain chain, at rest: its free energy is the formation energy of the contacts
    it could still make, (C_max - 19) E_form. C_max = 3n = 60 in 2D, n(n-1)/2 = 190 in 3D
    (docs/physics.md, "Stop rule"), so a break energy of 100 E_form proves the 2D chain final
    (1.1 x 41 = 45 E_form) and not the 3D one (1.1 x 171 = 188), which 200 E_form does."""
    n, e_form = 20, BOUNDS.formation_energy
    chain = [[2.0 * k, 0.0] for k in range(n)]
    pairs = [[k, k + 1] for k in range(n - 1)]

    def proven(dimensions, strength):
        g = grains(chain, np.zeros((n, 2)))
        if dimensions == 3:
            g = {**g, "pos": np.column_stack([g["pos"], np.zeros(n)]), "vel": np.zeros((n, 3)),
                 "omega": np.zeros((n, 3))}
        return verdict(g, pairs, bounds=EnergyBounds(np.array([strength * e_form]), e_form))

    assert proven(2, 100.0) and not proven(3, 100.0) and proven(3, 200.0)
