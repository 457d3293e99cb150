"""Cost per grain-step and per contact-step of the 3D JKR collision against its size.

    python benchmarks/scaling3d.py [--sizes 1024,4096,16384] [--steps 400] [--repeats 7]

For each size N (grains per aggregate), two 3D BCCA aggregates of N grains
(``common.standard_config(False, N, dimensions=3)``: the scene of
configs/3d/bcca_nonsintered.yaml), from t = 0 (the aggregates' own N - 1
contacts each, as benchmarks/scaling.py does it in 2D: large fractal
aggregates take too long to meet for a scan over sizes). All sizes are built
first, then timed in rounds: one chunk of each size per round, the order
reversed every other round, so a change in the machine's load falls on all
sizes alike. A chunk is ``--steps`` x 1024 / N steps (at least 20), so each
takes about the same time. Prints JSON: per size the median wall time per
step, per grain-step and per contact-step (wall and CPU time), the cost to build
the scene, and each size's cost per grain-step over the smallest's (flat = 1).
"""

from __future__ import annotations

import argparse
import json
import time

from common import machine, median, standard_config
from grainsim.api import prepare


def interleaved(sims, steps, repeats) -> list[list[tuple[float, float]]]:
    """(wall, CPU) seconds per step of ``repeats`` rounds of one chunk of ``steps[k]`` steps of
    each ``sims[k]``, the order reversed every other round (CPU time: this process's, less
    disturbed by the other jobs on a shared machine)."""
    for sim in sims:
        sim.advance(10)  # compile / load the kernel outside the timing
    out = [[] for _ in sims]
    for r in range(repeats):
        order = range(len(sims)) if r % 2 == 0 else reversed(range(len(sims)))
        for k in order:
            t0, c0 = time.perf_counter(), time.process_time()
            sims[k].advance(steps[k])
            out[k].append(((time.perf_counter() - t0) / steps[k], (time.process_time() - c0) / steps[k]))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1024,4096,16384", help="grains per aggregate, comma list")
    p.add_argument("--steps", type=int, default=400, help="steps per chunk at 1024 grains per aggregate")
    p.add_argument("--repeats", type=int, default=7, help="rounds")
    a = p.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    info = machine()
    sims, build = [], []
    for n in sizes:
        t0 = time.process_time()
        sims.append(prepare(standard_config(False, n, dimensions=3))[0])
        build.append(time.process_time() - t0)
    steps = [max(20, a.steps * 1024 // n) for n in sizes]
    contacts = [sim.state.n_contacts for sim in sims]
    times = interleaved(sims, steps, a.repeats)
    rows = {}
    for n, sim, t, c0, chunk, cpu in zip(sizes, sims, times, contacts, steps, build):
        per_step = median(w for w, _ in t)
        cpu_per_step = median(c for _, c in t)
        grains = sim.state.n_grains
        mean_contacts = 0.5 * (c0 + sim.state.n_contacts)
        rows[f"2 x {n}"] = {
            "grains": grains,
            "contacts_start_end": [c0, sim.state.n_contacts],
            "steps_per_chunk": chunk,
            "us_per_step": per_step * 1e6,
            "us_per_step_all": [round(w * 1e6, 1) for w, _ in t],
            "ns_per_grain_step": per_step * 1e9 / grains,
            "ns_per_contact_step": per_step * 1e9 / mean_contacts,
            "cpu_ns_per_grain_step": cpu_per_step * 1e9 / grains,
            "cpu_ns_per_contact_step": cpu_per_step * 1e9 / mean_contacts,
            "scene_build_cpu_s": cpu,
        }
    first = rows[f"2 x {sizes[0]}"]
    for row in rows.values():
        row["per_grain_step_over_smallest"] = row["ns_per_grain_step"] / first["ns_per_grain_step"]
        row["cpu_per_grain_step_over_smallest"] = row["cpu_ns_per_grain_step"] / first["cpu_ns_per_grain_step"]
    info["load_average_after"] = machine()["load_average"]
    print(json.dumps({"machine": info, "command": "python benchmarks/scaling3d.py " + " ".join(
        f"--{k} {v}" for k, v in vars(a).items()), "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
