"""Where the step's time goes in a run of one's own, from its checkpoint.

    python benchmarks/run_phases.py RUN_DIR [RUN_DIR ...] [--steps 3000] [--repeats 3] [--block 504]

Each RUN_DIR is a results directory of ``grainsim run`` (or a sweep's ``runs/<id>/``) that
holds ``checkpoint.npz`` and ``config.resolved.yaml`` (``--checkpoint-every``; a campaign
run keeps its last one). Its state is restored into the profiling kernel
(``grainsim.kernel.clock``) and stepped ``--steps`` steps, ``--repeats`` times from the same
state; nothing is written to RUN_DIR. Prints JSON per run: the checkpoint's time (T_n), CPU
microseconds per step and ns per contact-step (median of the repeats), the profile of
``window_phases.py`` (cycles per contact-step by phase, builds, cuts, the contact table's
memory order), and how the contact models share the steady pass's blocks of ``--block``
contacts (``template.FORCE_BLOCK``): a block holding several models pays each model's
vectorised law over the whole block unless the model has under 1 / ``MINORITY`` of it, so
a mixed table costs more per contact.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from common import from_checkpoint, machine
from window_phases import window_profile

from grainsim.kernel.clock import restart
from grainsim.kernel.template import MINORITY
from grainsim.state import FORCE_BLOCK
from grainsim.timestep import time_unit


def block_mix(models: np.ndarray, block: int) -> dict:
    """Contacts per model, and the blocks in which more than one model holds at least 1 / MINORITY."""
    names = sorted(set(models.tolist()))
    blocks = [models[b : b + block] for b in range(0, len(models), block)]
    mixed = sum(sum((part == m).sum() * MINORITY >= len(part) for m in names) > 1 for part in blocks)
    return {"contacts_by_model": {str(m): int((models == m).sum()) for m in names},
            "blocks": len(blocks), "mixed_blocks": int(mixed)}


def profile_run(directory: Path, steps: int, repeats: int, block: int) -> dict:
    config, sim, snapshot = from_checkpoint(directory, profile=True)
    time_tn = sim.time / time_unit(config.material, config.grains.radius)  # the checkpoint's, before any step
    names = [m.name for m, _ in sim.scene.models]
    mix = block_mix(np.asarray(sim.contact_models()), block)
    mix["contacts_by_model"] = {names[int(k)]: v for k, v in mix["contacts_by_model"].items()}
    sim.advance(1)  # compiles or loads the profiling kernel
    us = []
    for _ in range(repeats):
        sim.restore_snapshot(snapshot)
        restart(sim.state.clock)
        c0 = time.process_time()
        sim.advance(steps)
        us.append((time.process_time() - c0) * 1e6 / steps)
    profile = window_profile(sim)
    return {"time_tn": time_tn, "cpu_us_per_step": statistics.median(us),
            "cpu_us_per_step_runs": us,
            "cpu_ns_per_contact_step": statistics.median(us) * 1e3 / max(1.0, profile["mean_contacts"]),
            **mix, **profile}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--block", type=int, default=FORCE_BLOCK, help="contacts per block of the steady pass")
    a = p.parse_args()
    out = {"machine": machine(), "steps": a.steps}
    for directory in a.runs:
        out[directory.name] = profile_run(directory, a.steps, a.repeats, a.block)
        print(f"{directory.name} done", file=sys.stderr, flush=True)
    out["load_average_end"] = machine()["load_average"]
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
