"""Where a step's time goes, phase by phase, against simple lower bounds.

    python benchmarks/phases.py [--grains 1024] [--steps 1000] [--repeats 5]

For the standard JKR and sintered collisions (timed after the aggregates
touch), calls each phase of the kernel on its own, on the live state, and
prints JSON: microseconds per call of

* ``grain_pass``: the one pass over the grains between two force
  evaluations (half kick ending a step, non-finite check, half kick, drift
  and rotation starting the next);
* ``neighbour_rebuild``: one build of the neighbour list (and how often a
  step needs one, counted over the timed steps);
* ``formation_pass``: the test of every listed pair for a new contact;
* ``contact_forces``: every contact's force law, summed on the grains;
* ``full_step``: ``run_chunk`` over ``--steps`` steps, per step;

and two lower bounds written as the plainest numba loops over the same
arrays: ``bound_integration`` (both kicks and the drift, no rotation, no
checks) and ``bound_contact_gather`` (a linear spring on every contact:
the gathers of positions and scatters of forces the contact loop cannot
avoid, with almost no arithmetic), plus ``numpy_integration``, the same
integration written with numpy array expressions.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from common import contact_pass_args, median, prepare, print_scenes, skip_to_contact, standard_config


@numba.njit(cache=True, error_model="numpy")
def bound_integration(dt, pos, vel, frc, omega, trq, inv_mass, inv_inertia, phi):
    half = 0.5 * dt
    for i in range(pos.shape[0]):
        vel[i, 0] += half * inv_mass[i] * frc[i, 0]
        vel[i, 1] += half * inv_mass[i] * frc[i, 1]
        omega[i] += half * inv_inertia[i] * trq[i]
        pos[i, 0] += dt * vel[i, 0]
        pos[i, 1] += dt * vel[i, 1]
        phi[i] += dt * omega[i]
    for i in range(pos.shape[0]):
        vel[i, 0] += half * inv_mass[i] * frc[i, 0]
        vel[i, 1] += half * inv_mass[i] * frc[i, 1]
        omega[i] += half * inv_inertia[i] * trq[i]


@numba.njit(cache=True, error_model="numpy")
def bound_contact_gather(pos, frc, trq, radius, ci, cj, n_contacts, k_n):
    frc[:, :] = 0.0
    trq[:] = 0.0
    for k in range(n_contacts):
        i = ci[k]
        j = cj[k]
        dx = pos[i, 0] - pos[j, 0]
        dy = pos[i, 1] - pos[j, 1]
        f = k_n * (radius[i] + radius[j] - np.sqrt(dx * dx + dy * dy))
        frc[i, 0] += f * dx
        frc[i, 1] += f * dy
        frc[j, 0] -= f * dx
        frc[j, 1] -= f * dy


def numpy_integration(dt, pos, vel, frc, omega, trq, inv_mass, inv_inertia, phi):
    half = 0.5 * dt
    vel += half * inv_mass[:, None] * frc
    omega += half * inv_inertia * trq
    pos += dt * vel
    phi += dt * omega
    vel += half * inv_mass[:, None] * frc
    omega += half * inv_inertia * trq


def per_call(call, calls: int, repeats: int, reset) -> float:
    """Median over ``repeats`` of the microseconds per call; ``reset`` before each repeat."""
    out = []
    for _ in range(repeats):
        reset()
        t0 = time.perf_counter()
        for _ in range(calls):
            call()
        out.append((time.perf_counter() - t0) / calls * 1e6)
    return median(out)


def count_rebuilds(sim, steps: int) -> int:
    """Neighbour-list builds during ``steps`` steps (a build resets posref)."""
    s = sim.state
    builds = 0
    for _ in range(steps):
        before = s.posref.copy()
        sim.advance(1)
        builds += not np.array_equal(before, s.posref)
    return builds


def measure(sintered: bool, grains: int, steps: int, repeats: int) -> dict:
    sim, _ = prepare(standard_config(sintered, grains))
    skip_to_contact(sim)
    sim.advance(10)
    kern, s, md = sim.kernel, sim.state, sim.mdata
    saved = sim.snapshot()

    def reset():
        sim.restore_snapshot(saved)

    def st():
        return sim.state

    phases = {
        "grain_pass": lambda: kern.kick_kick_drift(
            sim.dt, 0.25 * sim.skin**2, *(a.reshape(-1) for a in (st().pos, st().vel, st().frc)), st().phi,
            st().rot.reshape(-1), st().omega, st().trq, st().inv_mass, st().inv_inertia, st().posref.reshape(-1),
        ),
        "neighbour_rebuild": lambda: kern.build_pairs(
            st().pos, st().radius, sim.skin, st().gcont, st().gn, st().ci, st().cj, st().nli, st().nlj,
            st().posref, st().cells,
        ),
        "formation_pass": lambda: kern.form_contacts(
            st().pos, st().rot, st().radius, st().ci, st().cj, st().cmodel, st().cptr, st().cstate, st().gcont,
            st().gn, st().nli, st().nlj, st().counts, md,
        ),
        "contact_forces": lambda: kern.contact_forces(*contact_pass_args(st(), md)),
    }
    k_n = 1.0
    bounds = {
        "bound_integration": lambda: bound_integration(
            sim.dt, st().pos, st().vel, st().frc, st().omega, st().trq, st().inv_mass, st().inv_inertia, st().phi
        ),
        "numpy_integration": lambda: numpy_integration(
            sim.dt, st().pos, st().vel, st().frc, st().omega, st().trq, st().inv_mass, st().inv_inertia, st().phi
        ),
        "bound_contact_gather": lambda: bound_contact_gather(
            st().pos, st().frc, st().trq, st().radius, st().ci, st().cj, st().n_contacts, k_n
        ),
    }
    calls = max(10, steps)
    result = {"grains": s.n_grains, "contacts": s.n_contacts, "listed_pairs": int(s.counts[1])}
    for name, call in {**phases, **bounds}.items():
        call()  # compile or load outside the timing
        result[name + "_us"] = per_call(call, calls, repeats, reset)
    result["contact_forces_ns_per_contact"] = result["contact_forces_us"] * 1e3 / s.n_contacts
    result["bound_contact_gather_ns_per_contact"] = result["bound_contact_gather_us"] * 1e3 / s.n_contacts

    def chunk():
        sim.advance(steps)

    result["full_step_us"] = per_call(chunk, 1, repeats, reset) / steps
    reset()
    result["rebuilds_per_1000_steps"] = count_rebuilds(sim, 1000)
    parts = ("grain_pass", "formation_pass", "contact_forces")
    rebuild_share = result["neighbour_rebuild_us"] * result["rebuilds_per_1000_steps"] / 1000
    result["sum_of_phases_us"] = sum(result[p + "_us"] for p in parts) + rebuild_share
    return result


def main():
    print_scenes(__doc__, measure, steps=1000)


if __name__ == "__main__":
    main()
