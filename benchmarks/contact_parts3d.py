"""The 3D steady contact pass's parts timed alone: gathers, steady loops, the whole pass.

    python benchmarks/contact_parts3d.py [--grains 1024] [--calls 200] [--repeats 7]

The 3D JKR collision of ``common.standard_config(False, N, dimensions=3)`` at
t = 0 (its aggregates' own contacts). Per round: ``--calls`` calls of the whole
contact pass (``compute_forces``, no neighbour-list build: ``parts3d.contact_pass``), then as many passes
over the blocks of the kernel's own ``gather`` alone and of ``gather`` plus
``steady_forces`` (jitted loops over the blocks, as ``contact_forces_steady``
runs them); the steady loops are the difference of the last two, the sums onto
the grains and the full law's few contacts what the whole pass has beyond both.
Prints JSON: medians over the rounds, CPU nanoseconds per contact (CPU time of
this process: less disturbed than the wall time by other jobs).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numba

from common import machine
from parts3d import contact_pass, timing_scene


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grains", type=int, default=1024, help="grains per aggregate")
    p.add_argument("--calls", type=int, default=200)
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args()
    sim = timing_scene(args.grains)
    kernel, s = sim.kernel, sim.state
    block = kernel.BLOCK

    @numba.njit
    def blocks(calls, steady, pos, rot, ci, cj, cmodel, table, cgeom, csteady, cstate, mdata, n):
        geom = cgeom.reshape(cgeom.size)
        results = csteady.reshape(csteady.size)
        for _ in range(calls):
            for start in range(0, n, block):
                stop = min(n, start + block)
                present = kernel.gather(pos, rot, ci, cj, cmodel, geom, start, stop)
                if steady:
                    kernel.steady_forces(mdata, cmodel, cstate, geom, table, results, start, stop, present)

    n = s.n_contacts
    (table,) = sim._contact_table(s)
    kernel.body_table(table, s.radius, s.ci, s.cj, s.cptr, s.counts)
    arrays = (s.pos, s.rot, s.ci, s.cj, s.cmodel, table, s.cgeom, s.csteady, s.cstate, sim.mdata, n)
    blocks(1, True, *arrays)  # compile the timing loops outside the timing
    contact_pass(sim, 1)

    def per_contact(run) -> float:
        t0 = time.process_time()
        run()
        return (time.process_time() - t0) / args.calls / n * 1e9

    passes, gathers, both = [], [], []
    for _ in range(args.repeats):
        passes.append(contact_pass(sim, args.calls) / n * 1e9)
        gathers.append(per_contact(lambda: blocks(args.calls, False, *arrays)))
        both.append(per_contact(lambda: blocks(args.calls, True, *arrays)))
    gather, steady = statistics.median(gathers), statistics.median(both)
    print(json.dumps({
        "machine": machine(), "contacts": n, "calls_per_round": args.calls, "rounds": args.repeats,
        "gathers_ns_per_contact": gather, "steady_loops_ns_per_contact": steady - gather,
        "contact_pass_ns_per_contact": statistics.median(passes),
    }, indent=1))


if __name__ == "__main__":
    main()
