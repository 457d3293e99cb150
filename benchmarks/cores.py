"""Both cores: two runs at once, or one run with parallel loops?

    python benchmarks/cores.py [--grains 1024] [--steps 3000] [--runs 4]

1. Runs per hour: ``--runs`` copies of the standard JKR collision (seeds
   1, 2, ...; set up, advanced to first contact, then ``--steps`` steps),
   in a process pool of 1 and of 2 workers, as ``grainsim sweep`` runs them.
2. What parallel loops could give one run: with numba's ``parallel=True``
   on 2 threads, the cost of entering a parallel region (an empty ``prange``
   loop), and a ``prange`` grain pass (half kick, drift) over the scene's
   grains against the same loop run serially. A step has at least two such
   regions (the grain pass and the contact passes), and the contact sums
   cannot be split without colouring or atomics.

Prints JSON; medians of ``--repeats``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import time

import numba
import numpy as np

from common import machine, prepare, skip_to_contact, standard_config


def one_run(args) -> float:
    seed, grains, steps = args
    sim, _ = prepare(standard_config(False, grains, overrides=[f"seed={seed}"]))
    skip_to_contact(sim)
    sim.advance(steps)
    return sim.state.steps


def runs_per_hour(workers: int, runs: int, grains: int, steps: int) -> dict:
    t0 = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        pool.map(one_run, [(seed, grains, steps) for seed in range(1, runs + 1)])
    wall = time.perf_counter() - t0
    return {"workers": workers, "runs": runs, "wall_s": wall, "runs_per_hour": runs * 3600 / wall}


@numba.njit(parallel=True, cache=True)
def empty_region(x):
    for i in numba.prange(2):
        x[i] += 1.0


def grain_pass(dt, pos, vel, frc, inv_mass):
    for i in numba.prange(pos.shape[0]):
        a = 0.5 * dt * inv_mass[i]
        vel[i, 0] += a * frc[i, 0]
        vel[i, 1] += a * frc[i, 1]
        pos[i, 0] += dt * vel[i, 0]
        pos[i, 1] += dt * vel[i, 1]


# The same loop twice: prange is a plain range without parallel=True.
grain_pass_parallel = numba.njit(parallel=True, cache=True, error_model="numpy")(grain_pass)
grain_pass_serial = numba.njit(cache=True, error_model="numpy")(grain_pass)


def us_per_call(call, args, calls: int = 2000, repeats: int = 7) -> float:
    call(*args)
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            call(*args)
        out.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grains", type=int, default=1024)
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--runs", type=int, default=4)
    p.add_argument("--repeats", type=int, default=7)
    a = p.parse_args()
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    sim, _ = prepare(standard_config(False, a.grains))
    s = sim.state
    args = (sim.dt, s.pos, s.vel, s.frc, s.inv_mass)
    regions = {
        "threads": numba.get_num_threads(),
        "empty_parallel_region_us": us_per_call(empty_region, (np.zeros(2),), repeats=a.repeats),
        "grain_pass_serial_us": us_per_call(grain_pass_serial, args, repeats=a.repeats),
        "grain_pass_parallel_us": us_per_call(grain_pass_parallel, args, repeats=a.repeats),
        "grains": s.n_grains,
    }
    pools = [runs_per_hour(w, a.runs, a.grains, a.steps) for w in (1, 2)]
    print(json.dumps({
        "machine": machine() | {"cpu_count": os.cpu_count()},
        "parallel_regions": regions,
        "process_pools": pools,
        "two_runs_speedup": pools[1]["runs_per_hour"] / pools[0]["runs_per_hour"],
    }, indent=2))


if __name__ == "__main__":
    main()
