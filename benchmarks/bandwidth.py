"""What the two cores' memory gives: a STREAM-like probe, one thread against two, and two processes at once.

    python benchmarks/bandwidth.py [--sizes 0.25,4,16,128] [--seconds 1.0]

For each size (MB per array), numba loops over float64 arrays of that size:

* ``read``: the sum of one array (what the contact pass mostly does: it reads the contacts'
  rows and the grains' and writes a few);
* ``copy``: ``a[i] = b[i]``;
* ``triad``: ``a[i] = b[i] + s c[i]``;

on one thread (a plain loop), on two (a parallel loop of two lanes, each a plain loop over its
half, as the multi-threaded kernel's lanes), and in two processes at once, each one thread on
arrays of its own (what two runs side by side get). GB/s counts the bytes each loop reads and
writes; each figure is the best of repeated passes over ``--seconds``. When two threads or two
processes get about twice one thread's GB/s at a size, a loop over that much memory is not
limited by what the cores share (the L3 cache, the memory bus); when they get about the same,
it is.

Two threads wait for each other as the multi-threaded kernel's do
(``grainsim.simulation.omp_environment``). Prints JSON with the machine and its load average
before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numba
import numpy as np
from numba import njit, prange

from common import machine
from grainsim.simulation import omp_environment


@njit(cache=True, fastmath=True)  # a vectorised sum: the loop is then bound by memory, not by the adds
def read(a, b, c):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i]
    return s


@njit(cache=True)
def copy(a, b, c):
    for i in range(a.shape[0]):
        a[i] = b[i]
    return 0.0


@njit(cache=True)
def triad(a, b, c):
    for i in range(a.shape[0]):
        a[i] = b[i] + 3.0 * c[i]
    return 0.0


KERNELS = {"read": (read, 1), "copy": (copy, 2), "triad": (triad, 3)}
"""Each loop and the arrays it moves per element (reads plus writes)."""


@njit(cache=True, parallel=True)
def two_lanes(which, a, b, c):
    """``KERNELS[which]`` over two halves of the arrays, one per thread, each a plain loop."""
    n = a.shape[0]
    total = 0.0
    for lane in prange(2):
        lo = n * lane // 2
        hi = n * (lane + 1) // 2
        if which == 0:
            total += read(a[lo:hi], b[lo:hi], c[lo:hi])
        elif which == 1:
            total += copy(a[lo:hi], b[lo:hi], c[lo:hi])
        else:
            total += triad(a[lo:hi], b[lo:hi], c[lo:hi])
    return total


def best_gbs(run, arrays, moved: int, seconds: float) -> float:
    """The best GB/s of repeated calls of ``run`` over ``seconds``."""
    run(*arrays)
    best = float("inf")
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        t0 = time.perf_counter()
        run(*arrays)
        best = min(best, time.perf_counter() - t0)
    return moved * arrays[0].nbytes / best / 1e9


def measure(sizes, seconds: float, threads: bool) -> dict:
    out = {}
    for mb in sizes:
        n = int(mb * 2**20 / 8)
        arrays = [np.ones(n), np.ones(n), np.ones(n)]
        row = {}
        for name, (kernel, moved) in KERNELS.items():
            row[f"{name}_1_thread"] = best_gbs(kernel, arrays, moved, seconds)
            if threads:
                which = list(KERNELS).index(name)
                row[f"{name}_2_threads"] = best_gbs(lambda a, b, c, w=which: two_lanes(w, a, b, c), arrays, moved,
                                                    seconds)
        out[f"{mb:g} MB"] = row
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="0.25,4,16,128", help="MB per array, comma-separated")
    p.add_argument("--seconds", type=float, default=1.0, help="per loop and size")
    p.add_argument("--single", action="store_true", help=argparse.SUPPRESS)  # one of the two processes
    a = p.parse_args()
    sizes = [float(s) for s in a.sizes.split(",")]
    if a.single:
        print(json.dumps(measure(sizes, a.seconds, False)))
        return
    omp_environment()  # the multi-threaded kernel's wait policy and spin count
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    out = {"machine": {**machine(), "cores_used": 2}, "threads": measure(sizes, a.seconds, True)}
    command = [sys.executable, __file__, "--single", "--sizes", a.sizes, "--seconds", str(a.seconds)]
    procs = [subprocess.Popen(command, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    pair = [json.loads(proc.communicate()[0]) for proc in procs]
    out["two_processes"] = {size: {name: [run[size][name] for run in pair] for name in pair[0][size]}
                            for size in pair[0]}
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    out["machine"]["threading_layer"] = numba.threading_layer()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
