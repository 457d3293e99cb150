"""What a contact table grouped by model would save: one kernel, a run's state in today's row
order and the same state with its contact rows sorted by model, in turns.

    python benchmarks/grouped_order.py --run RUN_DIR [--steps 1000] [--pairs 20] [--calls 50] [--rounds 200]

``RUN_DIR``: a run's results directory with its checkpoint (a campaign run keeps its last one),
as for ``run_phases.py``. Today a new contact takes the next free row and a broken one's row
takes the last contact, so after necks break the JKR contacts are spread among the necks and a
steady block of 504 contacts runs both laws over every column, masked
(``grainsim.kernel.template.MINORITY``; "The late steps of campaign runs" in
docs/performance.md). The grouped state is the same contacts, rows permuted (a stable sort by
model id) and the grains' contact lists renumbered: the same physics, the sums in another
order, so the numbers differ at rounding level; nothing in the kernel changes. Prints, by CPU
(thread) time, the contact pass and whole steps of both states (the median of the per-round
ratios, with its quartiles, ``this`` the grouped state and ``other`` today's), and how many
blocks hold two models at a quarter of the block or more each.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from common import contact_pass_args, from_checkpoint, machine
from grainsim.state import CONTACT_AXIS, FORCE_BLOCK
from kernel_pair import paired
from run_phases import block_mix


def grouped(snapshot):
    """A copy of ``snapshot`` (state, ledger, extras) with its contact rows sorted by model."""
    state, ledger, extras = snapshot
    out = state.copy()
    n = int(out.n_contacts)
    order = np.argsort(out.cmodel[:n], kind="stable")
    for name, axis in CONTACT_AXIS.items():
        if name == "cpend":  # a per-step list of rows, rebuilt by every contact pass
            continue
        array = getattr(out, name)
        if axis == 0:
            array[:n] = array[:n][order]
        else:
            array[:, :n] = array[:, :n][:, order]
    new_row = np.empty(n, dtype=np.int64)
    new_row[order] = np.arange(n)
    for g in range(out.gcont.shape[0]):
        listed = out.gcont[g, :out.gn[g]]
        out.gcont[g, :out.gn[g]] = new_row[listed]
    return out, ledger, extras


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", required=True, help="a run's results directory with its checkpoint")
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--pairs", type=int, default=20)
    p.add_argument("--calls", type=int, default=50)
    p.add_argument("--rounds", type=int, default=200)
    args = p.parse_args()
    _, sim, today = from_checkpoint(args.run)
    states = (today, grouped(today))
    s, md = sim.state, sim.mdata
    n = int(s.n_contacts)
    blocks = [block_mix(snap[0].cmodel[:n], FORCE_BLOCK) for snap in states]

    passes: list[list[float]] = [[], []]
    for r in range(args.rounds):
        for i in ((0, 1) if r % 2 == 0 else (1, 0)):
            sim.restore_snapshot(states[i])
            t0 = time.thread_time()
            for _ in range(args.calls):
                sim.kernel.contact_forces(*contact_pass_args(s, md))
            passes[i].append((time.thread_time() - t0) / args.calls / n * 1e9)
    steps: list[list[float]] = [[], []]
    for r in range(args.pairs):
        for i in ((0, 1) if r % 2 == 0 else (1, 0)):
            sim.restore_snapshot(states[i])
            t0 = time.thread_time()
            sim.advance(args.steps)
            steps[i].append((time.thread_time() - t0) / args.steps * 1e6)
    m = machine()
    m["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps({
        "machine": m, "run": args.run, "contacts": n,
        "contacts_by_model_id": np.bincount(s.cmodel[:n]).tolist(),
        "mixed_blocks_today": blocks[0]["mixed_blocks"], "mixed_blocks_grouped": blocks[1]["mixed_blocks"],
        "blocks": blocks[0]["blocks"],
        # kernel_pair's names: "other" is today's order, "this" the grouped one
        "contact_pass_cpu_ns_per_contact": paired(*passes),
        f"whole_step_cpu_us_{args.steps}_steps": paired(*steps),
    }, indent=2))


if __name__ == "__main__":
    main()
