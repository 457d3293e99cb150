"""Where the 3D step goes: the contact pass against the whole step, CPU time.

    python benchmarks/parts3d.py [--grains 1024] [--steps 200] [--repeats 9]

The 3D JKR collision of ``common.standard_config(False, N, dimensions=3)`` (the
scene of configs/3d/bcca_nonsintered.yaml) at t = 0, its aggregates' own
contacts. Per round, one chunk of ``--steps`` whole steps (the kernel's
``run_chunk``) and as many calls of the contact pass alone
(``forces``, ``compute_forces`` at the same positions, no neighbour-list build), in
alternating order; the grain passes (kicks and drift) are the difference.
Prints JSON: the medians over the rounds in microseconds per step (CPU time of
this process: less disturbed than the wall time by other jobs on a shared
machine) and ns per contact or grain.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from common import machine, standard_config
from grainsim.api import prepare


def contact_pass(sim, steps: int) -> float:
    """CPU seconds per call of the contact pass alone (with a chunk's contact table, made
    before the timing as ``run_chunk`` makes it once per chunk)."""
    s = sim.state
    (table,) = sim._contact_table(s)
    sim.kernel.body_table(table, s.radius, s.ci, s.cj, s.cptr, s.counts)
    t0 = time.process_time()
    for _ in range(steps):
        sim.kernel.forces(
            s.pos, s.rot, s.frc, s.trq, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cpend, s.cgeom,
            s.csteady, s.gcont, s.gn, s.nli, s.nlj, s.posref, s.cells, s.counts, sim.skin, sim.mdata, False, table,
        )
    return (time.process_time() - t0) / steps


def whole_steps(sim, steps: int) -> float:
    """CPU seconds per step of one chunk."""
    t0 = time.process_time()
    sim.advance(steps)
    return (time.process_time() - t0) / steps



def timing_scene(grains: int):
    """The 2 x ``grains`` 3D BCCA collision at its start, its kernel compiled or loaded
    (outside any timing)."""
    sim, _ = prepare(standard_config(False, grains, dimensions=3))
    sim.advance(10)
    return sim

def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grains", type=int, default=1024, help="grains per aggregate")
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--repeats", type=int, default=9)
    args = p.parse_args()
    sim = timing_scene(args.grains)
    contact_pass(sim, 1)
    steps, contacts = [], []
    for r in range(args.repeats):
        if r % 2:
            steps.append(whole_steps(sim, args.steps))
            contacts.append(contact_pass(sim, args.steps))
        else:
            contacts.append(contact_pass(sim, args.steps))
            steps.append(whole_steps(sim, args.steps))
    step, contact = statistics.median(steps), statistics.median(contacts)
    n_contacts, n_grains = sim.state.n_contacts, sim.state.pos.shape[0]
    print(json.dumps({
        "machine": machine(), "grains": n_grains, "contacts": n_contacts, "steps_per_round": args.steps,
        "rounds": args.repeats, "step_us": step * 1e6, "contact_pass_us": contact * 1e6,
        "grain_passes_us": (step - contact) * 1e6, "contact_pass_ns_per_contact": contact * 1e9 / n_contacts,
        "grain_passes_ns_per_grain": (step - contact) * 1e9 / n_grains,
    }, indent=1))


if __name__ == "__main__":
    main()
