"""How long an idle OpenMP thread spins before it sleeps, on this host (grainsim.simulation.SPIN_COUNT).

    python benchmarks/omp_wait.py [--spincounts 0,1500,3000,6600,13000] [--gaps 10,20,40,60,80,120,160,240,400]
                                  [--repeats 300]

GNU OpenMP's idle thread polls its flag ``GOMP_SPINCOUNT`` times, one ``pause`` between two
polls, then sleeps in the kernel (``OMP_WAIT_POLICY=passive`` with a spin count, as the
multi-threaded kernel runs it). How long that is depends on the CPU's ``pause``: ~140 cycles on
Skylake and later Intel cores, far fewer on AMD's. Two measurements, each spin count in a
process of its own (libgomp reads the variable once, at start):

1. ``pause_ns``: one poll and one ``pause`` (libgomp's spin loop), the minimum over repeats of
   a loop of 3000, and what ``GOMP_SPINCOUNT`` spins take by it;
2. ``region_us_by_gap``: a parallel region of one empty iteration per thread, entered after
   the main thread worked alone for a gap of G us (the serial stretch between two regions of
   a step): the median and the 90th percentile of the region's wall time. While the other
   thread still spins the region takes a few us; once it sleeps, its wake-up.

Prints JSON. Run it on otherwise idle cores: another job on the second core delays the
waiting thread however it waits.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from common import machine

SPIN_LOOP = 3000


def child(gaps: list[float], repeats: int) -> dict:
    """The two measurements in this process (its ``GOMP_SPINCOUNT``)."""
    from grainsim.simulation import omp_environment

    omp_environment()
    import numba
    import numpy as np
    from llvmlite import ir
    from numba import njit, prange, types
    from numba.core import cgutils
    from numba.extending import intrinsic

    @intrinsic
    def pause(typingctx):
        def codegen(context, builder, signature, args):
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), []),
                                                "llvm.x86.sse2.pause")
            builder.call(fn, [])
            return context.get_dummy_value()

        return types.none(), codegen

    @njit
    def spin(flag, n):
        """libgomp's do_spin: poll, pause, n times (the flag never changes)."""
        seen = 0
        for _ in range(n):
            seen += flag[0]
            pause()
        return seen

    @njit(parallel=True)
    def region(out):
        for t in prange(out.shape[0]):
            out[t] += 1.0

    @njit
    def busy(seconds, clock):
        """Work alone for about ``seconds`` (``clock``: iterations per second)."""
        s = 0.0
        for i in range(int(seconds * clock)):
            s += i * 1e-12
        return s

    flag = np.zeros(1, np.int64)
    spin(flag, 10)
    loops = []
    for _ in range(200):
        t0 = time.perf_counter()
        spin(flag, SPIN_LOOP)
        loops.append(time.perf_counter() - t0)
    pause_ns = 1e9 * min(loops) / SPIN_LOOP

    threads = numba.config.NUMBA_NUM_THREADS
    out = np.zeros(threads)
    region(out)
    busy(1e-3, 1e9)
    t0 = time.perf_counter()
    busy(0.05, 1e9)
    clock = 1e9 * 0.05 / (time.perf_counter() - t0)
    by_gap = {}
    for gap in gaps:
        times = []
        for _ in range(repeats):
            busy(gap * 1e-6, clock)
            t0 = time.perf_counter()
            region(out)
            times.append(1e6 * (time.perf_counter() - t0))
        times.sort()
        by_gap[f"{gap:g}"] = {"median": times[len(times) // 2], "p90": times[(9 * len(times)) // 10]}
    spins = int(os.environ["GOMP_SPINCOUNT"])
    return {"pause_ns": pause_ns, "spin_us": spins * pause_ns * 1e-3, "threads": threads, "region_us_by_gap": by_gap}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--spincounts", default="0,1500,3000,6600,13000")
    p.add_argument("--gaps", default="10,20,40,60,80,120,160,240,400", help="us the main thread works alone")
    p.add_argument("--repeats", type=int, default=300)
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    gaps = [float(g) for g in a.gaps.split(",")]
    if a.child:
        print(json.dumps(child(gaps, a.repeats)))
        return
    out = {"machine": machine(), "spincounts": {}}
    for count in a.spincounts.split(","):
        env = {**os.environ, "GOMP_SPINCOUNT": count, "OMP_WAIT_POLICY": "passive"}
        done = subprocess.run([sys.executable, __file__, "--child", "--gaps", a.gaps, "--repeats", str(a.repeats)],
                              env=env, check=True, capture_output=True, text=True)
        out["spincounts"][count] = json.loads(done.stdout)
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
