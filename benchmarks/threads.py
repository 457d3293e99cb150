"""One run on all cores: the multi-threaded kernel (``run.threads``) against one thread.

    python benchmarks/threads.py [--grains 16384] [--steps 200] [--repeats 7] [--scenes jkr,sintered]
                                 [--small-grains 256] [--threads 2] [--lanes 4,8] [--profile] [--lammps]

1. Large: the collision of two ``--grains`` BCCA aggregates at 10 m/s (JKR,
   and sintered at beta = 0.7), started 0.5 R of travel before their first
   contact (``collision.gap_from: touch``), advanced to it and 300 steps
   beyond; from that state, chunks of ``--steps`` steps with one thread (the
   serial kernel), with the multi-threaded kernel on one thread (its own
   overhead) and on ``--threads`` threads, alternating, each chunk from the
   same state (``--lanes``: also on ``--threads`` threads with that many lanes of the contact
   pass, each a variant). Medians of ``--repeats``, and the median of the same-repeat
   ratios. The runs must end bit-identical (checked).
2. Small: the same at 2 x ``--small-grains`` grains, where ``run.threads: 2``
   keeps the serial kernel (below grainsim.simulation.PARALLEL_CONTACTS);
   against it, the multi-threaded kernel forced on (what the threshold saves).

``--lammps``: LAMMPS on the same grains as the large runs' timed chunks (the state they start
from, fresh contact histories; ``peer_lammps.lammps_input``: JKR + Mindlin + rolling, same dt
and skin), one MPI rank against ``--threads`` ranks (``mpiexec -n R lmp``, the ``bench``
extra's ``mpich`` and ``lammps`` wheels, OMP_NUM_THREADS=1): ``--repeats`` chunks of
``--steps`` steps after one untimed chunk, each chunk's time from LAMMPS's "Loop time" line.

``--profile``: also where a step's time goes, by phase (grainsim.kernel.clock), for one
thread and for the multi-threaded kernel on ``--threads`` threads: each phase's share of
the cycles times the median us per step of the same variant; for the multi-threaded kernel
also each lane's busy time inside the contact pass's parallel region (its balance, and what
the region costs beyond its slowest lane) and the deferred additions per step.

Prints JSON with the machine (numba's threading layer included: ``NUMBA_THREADING_LAYER``
picks it) and its load average before and after: another
job on the cores makes two threads wait for each other at every parallel
region, so measure on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from common import machine, median, prepare, profile_totals, skip_to_contact, standard_config
from grainsim.kernel.clock import restart
from grainsim.simulation import PARALLEL_CONTACTS, Simulation

AFTER_CONTACT = 300


START_CLOSE = ("collision.gap_from=touch", "collision.gap=0.5")
"""The aggregates start 0.5 R of travel from their first contact: fractal aggregates placed by
their extents fly long before they meet (hundreds of R at 2 x 16384)."""


def window_start(sintered: bool, grains: int):
    """The collision just after first contact (the state every timed chunk starts from)."""
    sim, _ = prepare(standard_config(sintered, grains, overrides=START_CLOSE))
    skip_to_contact(sim, 200)
    sim.advance(AFTER_CONTACT)
    return sim


def timed(start, steps: int, repeats: int, variants: dict) -> dict:
    """Seconds per step of each variant (Simulation options), alternating, from ``start``'s state."""
    sims = {name: Simulation(start.scene, start.dt, start.skin, **options) for name, options in variants.items()}
    snapshot = start.snapshot()
    times = {name: [] for name in sims}
    for r in range(repeats + 1):
        order = list(sims) if r % 2 == 0 else list(reversed(sims))
        for name in order:
            sim = sims[name]
            sim.restore_snapshot(snapshot)
            t0 = time.perf_counter()
            sim.advance(steps)
            if r:  # the first round compiles / loads the kernels
                times[name].append((time.perf_counter() - t0) / steps)
    first = next(iter(sims.values())).state
    identical = all(np.array_equal(getattr(s.state, f), getattr(first, f)) for s in sims.values()
                    for f in ("pos", "vel", "omega", "cptr", "cstate", "counts"))
    return {
        "contacts_at_start": start.state.n_contacts,
        "us_per_step": {name: 1e6 * median(t) for name, t in times.items()},
        "parallel_steps_share": {name: s.parallel_steps / ((repeats + 1) * steps) for name, s in sims.items()},
        "bit_identical": bool(identical),
        "times": times,
    }


def profiled(start, steps: int, variants: dict, us_per_step: dict) -> dict:
    """Each variant's us per step by phase: its profiling kernel's phase shares over ``steps``
    steps from ``start``'s state, times the variant's median us per step (timed without clocks)."""
    out = {}
    for name, options in variants.items():
        sim = Simulation(start.scene, start.dt, start.skin, profile=True, **options)
        sim.restore_snapshot(start.snapshot())
        restart(sim.state.clock)
        sim.advance(steps)
        totals = profile_totals(sim.state.clock)
        totals["us_per_step_by_phase"] = {
            phase: share * us_per_step[name] for phase, share in totals.pop("phase_share").items()
        }
        if "lane_busy_share" in totals:
            totals["us_per_step_lane_busy"] = [share * us_per_step[name] for share in totals.pop("lane_busy_share")]
        out[name] = totals
    return out


LOOP_TIME = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps")


def lammps_ranks(start, steps: int, repeats: int, ranks: int) -> dict:
    """LAMMPS's seconds per step on 1 and on ``ranks`` MPI ranks, from ``start``'s grains."""
    # peer_lammps pins OMP_NUM_THREADS (and numba's threads) at import: import it once grainsim's
    # timings are done; the MPI ranks inherit OMP_NUM_THREADS=1.
    from peer_lammps import lammps_coefficients, lammps_input
    from peer_state import write_data

    out = {}
    with tempfile.TemporaryDirectory(prefix="threads_lammps_") as tmp:
        data = Path(tmp) / "data.jkr"
        write_data(data, start, False)
        script = lammps_input(start, data, False, lammps_coefficients(start))
        script += "run 0\n" + "".join(f"run {steps} pre no post no\n" for _ in range(repeats + 1))
        (Path(tmp) / "in.jkr.lmp").write_text(script)
        mpiexec = Path(sys.executable).with_name("mpiexec")
        lmp = Path(sys.executable).with_name("lmp")
        for n in (1, ranks):
            log = Path(tmp) / f"log.{n}"
            subprocess.run([str(mpiexec), "-n", str(n), str(lmp), "-in", "in.jkr.lmp", "-log", str(log), "-screen",
                            "none", "-nocite"], cwd=tmp, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
            loops = [m for m in LOOP_TIME.findall(log.read_text()) if int(m[2]) == steps]
            assert all(int(m[1]) == n for m in loops), f"LAMMPS ran on {loops[0][1]} ranks, not {n}"
            times = [float(m[0]) / steps for m in loops[1:]]  # the first chunk after setup is not timed
            out[f"{n}_ranks"] = {"us_per_step": 1e6 * median(times), "us_per_step_all": [1e6 * t for t in times]}
    one, more = out["1_ranks"]["us_per_step"], out[f"{ranks}_ranks"]["us_per_step"]
    out[f"speedup_{ranks}_ranks_over_1"] = one / more
    return out


def ratios(result: dict, base: str) -> dict:
    """Median over repeats of the same-repeat ratio base time / variant time."""
    times = result.pop("times")
    return {name: median([b / t for b, t in zip(times[base], ts)]) for name, ts in times.items() if name != base}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grains", type=int, default=16384)
    p.add_argument("--small-grains", type=int, default=256)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--threads", type=int, default=min(2, numba.config.NUMBA_NUM_THREADS))
    p.add_argument("--scenes", default="jkr,sintered", help="comma-separated subset of jkr,sintered")
    p.add_argument("--profile", action="store_true", help="also the us per step by phase")
    p.add_argument("--lanes", default="", help="comma-separated lane counts of further --threads variants")
    p.add_argument("--lammps", action="store_true", help="also LAMMPS on 1 and --threads MPI ranks (jkr scene)")
    a = p.parse_args()
    out = {"machine": {**machine(), "cores_used": a.threads, "cpu_count": os.cpu_count()},
           "parallel_contacts": PARALLEL_CONTACTS, "command_args": vars(a)}
    for scene in a.scenes.split(","):
        sintered = scene == "sintered"
        start = window_start(sintered, a.grains)
        variants = {
            "1_thread": {"threads": 1},
            "parallel_kernel_1_thread": {"threads": 1, "parallel_contacts": 0},
            f"{a.threads}_threads": {"threads": a.threads},
            **{f"{a.threads}_threads_{n}_lanes": {"threads": a.threads, "lanes": int(n)} for n in a.lanes.split(",") if n},
        }
        large = timed(start, a.steps, a.repeats, variants)
        large["speedup_over_1_thread"] = ratios(large, "1_thread")
        if a.profile:
            large["profile"] = profiled(start, a.steps, variants, large["us_per_step"])
        if a.lammps and not sintered:
            large["lammps"] = lammps_ranks(start, a.steps, a.repeats, a.threads)
        small = timed(window_start(sintered, a.small_grains), a.steps, a.repeats, {
            "1_thread": {"threads": 1},
            f"{a.threads}_threads_auto": {"threads": a.threads},
            f"{a.threads}_threads_forced_parallel": {"threads": a.threads, "parallel_contacts": 0},
        })
        small["speedup_over_1_thread"] = ratios(small, "1_thread")
        out[scene] = {f"2 x {a.grains}": large, f"2 x {a.small_grains}": small}
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    out["machine"]["threading_layer"] = numba.threading_layer()  # known once a parallel region ran
    out["machine"]["omp_wait_policy"] = os.environ.get("OMP_WAIT_POLICY")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
