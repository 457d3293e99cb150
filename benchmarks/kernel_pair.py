"""Two 2D kernels on the same state in one process: the contact pass and whole steps, in turns.

    python benchmarks/kernel_pair.py --other FILE [--sintered] [--grains 1024] [--after 300] [--calls 50]
                                     [--rounds 300] [--steps 1000] [--pairs 20] [--run RUN_DIR]

``FILE``: a generated JKR (``--sintered``: sintered) kernel module of another tree (what that tree's
``sim.kernel.__file__`` names in its kernel cache, ``grainsim.kernel.codegen.cache_dir()``),
loaded beside this tree's kernel. The standard JKR (sintered) collision ``--after`` steps after the
aggregates touch; first both kernels run 2000 steps from that state and the JSON says
whether they end bit for bit alike; then ``--rounds`` rounds of ``--calls`` contact
passes of each kernel (the order alternating) and ``--pairs`` pairs of ``--steps``
steps from the same state. CPU time (thread time); the ratio this tree / other is the
median of the per-round (per-pair) ratios, with its quartiles: the host's speed moves
by up to 1.7x within seconds, the ratios of neighbouring rounds much less. ``--run``: the
scene and state of a run's checkpoint instead (a results directory, as for
``run_phases.py``; ``FILE`` then that scene's kernel).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import time

import numpy as np

from common import contact_pass_args, from_checkpoint, machine, prepare, skip_to_contact, standard_config


def load_module(path: str):
    name = "other_" + os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache finds a module's functions through it
    spec.loader.exec_module(module)
    return module


def paired(times_a, times_b) -> dict:
    a, b = np.array(times_a), np.array(times_b)
    return {"other_median": round(float(np.median(a)), 2), "this_median": round(float(np.median(b)), 2),
            "this_over_other": round(float(np.median(b / a)), 3),
            "quartiles": [round(float(np.percentile(b / a, q)), 3) for q in (25, 75)]}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--other", required=True)
    p.add_argument("--sintered", action="store_true", help="the beta = 0.7 collision")
    p.add_argument("--grains", type=int, default=1024, help="grains per aggregate")
    p.add_argument("--after", type=int, default=300, help="steps after the aggregates touch")
    p.add_argument("--calls", type=int, default=50)
    p.add_argument("--rounds", type=int, default=300)
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--pairs", type=int, default=20)
    p.add_argument("--run", help="a run's results directory: its checkpoint's state")
    args = p.parse_args()
    other = load_module(args.other)
    if args.run:
        sim = from_checkpoint(args.run)[1]
    else:
        sim, _ = prepare(standard_config(args.sintered, args.grains))
        skip_to_contact(sim)
        sim.advance(args.after)
    this = sim.kernel
    s, md = sim.state, sim.mdata
    n = s.n_contacts
    saved = sim.snapshot()

    def end_state(kernel):
        sim.restore_snapshot(saved)
        sim.kernel = kernel
        sim.advance(2000)
        m = s.n_contacts
        return b"".join(a.tobytes() for a in (s.pos, s.vel, s.phi, s.omega, s.frc, s.trq, s.cptr[:m], s.cstate[:, :m],
                                                s.ci[:m], s.cj[:m], md[0][1]))

    same = end_state(other) == end_state(this)
    sim.restore_snapshot(saved)

    def contact_pass(kernel):
        return lambda: kernel.contact_forces(*contact_pass_args(s, md))

    calls = [contact_pass(other), contact_pass(this)]
    for c in calls:
        c()
    passes = ([], [])
    for r in range(args.rounds):
        for i in ((0, 1) if r % 2 == 0 else (1, 0)):
            t0 = time.thread_time()
            for _ in range(args.calls):
                calls[i]()
            passes[i].append((time.thread_time() - t0) / args.calls / n * 1e9)
    steps = ([], [])
    for r in range(args.pairs):
        for i in ((0, 1) if r % 2 == 0 else (1, 0)):
            sim.restore_snapshot(saved)
            sim.kernel = (other, this)[i]
            t0 = time.thread_time()
            sim.advance(args.steps)
            steps[i].append((time.thread_time() - t0) / args.steps * 1e6)
    m = machine()
    m["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps({"machine": m, "contacts": n, "bit_identical_after_2000_steps": same,
                      "contact_pass_cpu_ns_per_contact": paired(*passes),
                      f"whole_step_cpu_us_{args.steps}_steps": paired(*steps)}, indent=2))


if __name__ == "__main__":
    main()
