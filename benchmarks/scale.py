"""Large collisions on one thread: generation, set-up, cost per grain-step, memory (issue 14, item 5).

    python benchmarks/scale.py [--sizes 1024,4096,16384,65536,131072] [--scenes jkr,sintered]
                               [--steps 200] [--repeats 5] [--velocity 10]

For each size (grains per aggregate) and scene, a fresh subprocess (so that no size's memory
counts for another) builds the head-on collision of two BCCA aggregates (JKR, or beta = 0.7
necks; ``collision.gap_from: touch``, ``gap: 0.05``: the first contact comes 0.05 R / velocity
after the start, 65 steps at 10 m/s, so the timed chunks hold the aggregates' own contacts and
the first new ones) and measures:

* generation: one BCCA aggregate of that size made alone (CPU seconds), before the scene;
* set-up: ``grainsim.api.prepare`` (both aggregates made and put at rest, placed, the state
  and the kernel's first force pass; the kernel loaded from numba's disk cache);
* cost: ``--repeats`` consecutive chunks of ``--steps`` steps after 10 warm-up steps, CPU time
  of the process per chunk (the machine is shared: CPU time is what other jobs disturb least)
  and wall time; the medians per grain-step;
* steps per T_n (T_n / dt) and, from the median, CPU and wall seconds per simulated T_n;
* the peak resident size of the subprocess (``ru_maxrss``), its bytes per grain, and bytes per
  grain above the smallest size's peak (what a grain adds, the interpreter, numba and the
  compiled kernel left out); and by phase (``memory_by_phase``: the peak and the resident
  size after generation, set-up, the first chunk, the timed chunks and a checkpoint written
  to a temporary directory), so that the phase that sets the peak shows;
* with the default placement (``gap_from: extents``, 0.5 R), how far the aggregates would
  travel before they touch, in R and in steps.

Prints one JSON document (the machine, the command's arguments, a row per size and scene).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine, standard_config

GAP_R = 0.05


def resident_bytes() -> int:
    """The process's resident size now (Linux: /proc/self/statm)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize()


def measure_one(grains: int, sintered: bool, steps: int, repeats: int, velocity: float) -> dict:
    """The row of one size and scene, measured in this process."""
    import numpy as np

    from grainsim import checkpoint
    from grainsim.aggregates import bcca
    from grainsim.aggregates.touch import first_touch
    from grainsim.api import prepare
    from grainsim.timestep import time_unit

    config = standard_config(sintered, grains, velocity,
                             overrides=[f"collision.gap={GAP_R}", "collision.gap_from=touch", "run.threads=1"])
    radius = config.grains.radius
    bcca(64, radius, 2 * radius, 0)  # compile or load from the disk cache outside the timing
    t0 = time.process_time()
    bcca(grains, radius, 2 * radius, 1)
    generation = time.process_time() - t0

    phases = {}

    def phase(name):
        phases[name] = {"peak_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
                        "resident_bytes": resident_bytes()}

    phase("generation")
    t0, w0 = time.process_time(), time.perf_counter()
    sim, _ = prepare(config, threads=1)
    setup_cpu, setup_wall = time.process_time() - t0, time.perf_counter() - w0
    n = sim.state.n_grains

    # The default placement differs from this one by a shift along x only: its travel to the
    # first touch is this one's plus the difference of the gaps between the extents.
    pos, r, groups = sim.state.pos, sim.state.radius, sim.scene.groups
    extents_gap = (pos[groups == 1, 0] - r[groups == 1]).min() - (pos[groups == 0, 0] + r[groups == 0]).max()
    s, _, _ = first_touch(pos[groups == 0], pos[groups == 1], np.array([-1.0, 0.0]), 2.0 * r[0])
    extents_travel = s + (GAP_R * radius - extents_gap)

    phase("setup")
    sim.advance(10)
    phase("first chunk")
    cpu, wall = [], []
    for _ in range(repeats):
        t0, w0 = time.process_time(), time.perf_counter()
        sim.advance(steps)
        cpu.append((time.process_time() - t0) / steps)
        wall.append((time.perf_counter() - w0) / steps)
    phase("timed chunks")
    with tempfile.TemporaryDirectory() as out:
        state, ledger, extras = sim.snapshot(copy=False)
        record = checkpoint.RunRecord(state=state, ledger=ledger, extras=extras, reference_energy=0.0,
                                      initial_kinetic=0.0, energy_scale=0.0, wall_seconds=0.0, phase_seconds={},
                                      observers={})
        checkpoint.write(Path(out) / checkpoint.CHECKPOINT, record, config.digest())
    phase("checkpoint")
    t0, w0 = time.process_time(), time.perf_counter()
    sim.restart.save(*sim.snapshot(copy=False))  # what every chunk pays for its restart copy
    save_cpu, save_wall = time.process_time() - t0, time.perf_counter() - w0
    per_step_cpu, per_step_wall = statistics.median(cpu), statistics.median(wall)
    steps_per_tn = time_unit(config.material, radius) / sim.dt
    groups_of = sim.scene.groups
    pairs = sim.state.pairs()
    return {
        "grains_per_aggregate": grains,
        "grains": n,
        "scene": "sintered" if sintered else "jkr",
        "generation_cpu_s": generation,
        "setup_cpu_s": setup_cpu,
        "setup_wall_s": setup_wall,
        "ns_per_grain_step_cpu": per_step_cpu * 1e9 / n,
        "ns_per_grain_step_wall": per_step_wall * 1e9 / n,
        "ns_per_grain_step_cpu_chunks": [c * 1e9 / n for c in cpu],
        "us_per_step_cpu": per_step_cpu * 1e6,
        "steps_per_tn": steps_per_tn,
        "cpu_s_per_tn": per_step_cpu * steps_per_tn,
        "wall_s_per_tn": per_step_wall * steps_per_tn,
        "contacts_at_end": sim.state.n_contacts,
        "cross_contacts_at_end": int(np.sum(groups_of[pairs[:, 0]] != groups_of[pairs[:, 1]])),
        "timed_steps": 10 + steps * repeats,
        "extents_gap_travel_R": extents_travel / radius,
        "extents_gap_travel_steps": extents_travel / velocity / sim.dt,
        "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "memory_by_phase": phases,
        "restart_copy": {"spilled": sim.restart.spilled, "buffers_made": sim.restart.allocations,
                         "save_cpu_s": save_cpu, "save_wall_s": save_wall},
    }


def run_child(grains, scene, a) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--one", str(grains), "--scenes", scene,
           "--steps", str(a.steps), "--repeats", str(a.repeats), "--velocity", str(a.velocity)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1024,4096,16384,65536,131072", help="grains per aggregate")
    p.add_argument("--scenes", default="jkr,sintered", help="comma-separated subset of jkr,sintered")
    p.add_argument("--steps", type=int, default=200, help="steps per timed chunk")
    p.add_argument("--repeats", type=int, default=5, help="timed chunks")
    p.add_argument("--velocity", type=float, default=10.0, help="collision velocity (m/s)")
    p.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)  # a child's single size
    a = p.parse_args()
    if a.one is not None:
        print(json.dumps(measure_one(a.one, a.scenes == "sintered", a.steps, a.repeats, a.velocity)))
        return
    sizes = [int(s) for s in a.sizes.split(",")]
    rows = []
    for scene in a.scenes.split(","):
        scene_rows = [run_child(n, scene, a) for n in sizes]
        base = scene_rows[0]
        for row in scene_rows:
            row["bytes_per_grain"] = row["peak_rss_bytes"] / row["grains"]
            extra = row["grains"] - base["grains"]
            row["bytes_per_grain_above_smallest"] = (
                (row["peak_rss_bytes"] - base["peak_rss_bytes"]) / extra if extra else None
            )
            row["cost_ratio_to_smallest"] = row["ns_per_grain_step_cpu"] / base["ns_per_grain_step_cpu"]
            print(json.dumps({k: v for k, v in row.items() if k != "ns_per_grain_step_cpu_chunks"}), file=sys.stderr)
        rows += scene_rows
    with open("/proc/cpuinfo") as f:
        model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "unknown")
    print(json.dumps({"machine": {**machine(), "cpu_model": model, "cores": __import__("os").cpu_count()},
                      "arguments": vars(a), "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
