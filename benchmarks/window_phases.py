"""Where the step's time goes in the windows of whole collisions, from their saved states.

    python benchmarks/window_phases.py --states DIR [--cases jkr:3.2:contact,jkr:50:compression]
        [--steps 3000] [--skins 0.2,0.4] [--repeats 3]

Each case ``scene:velocity:window`` starts from the grainsim state that
``peer_lammps.py --windows`` saved at that window's start (``peer_state.py``;
``--states`` is its cache) and runs ``--steps`` steps with the profiling kernel
(``grainsim.kernel.clock``) with each neighbour-list skin of ``--skins`` (in R;
the saved state was made at the default 0.2 R, so the other skins start from the
same state), ``--repeats`` times, the skins taking turns. Prints JSON per case
and skin: CPU ns per contact-step (median of the repeats; of the profiling
kernel, which is slower than the timed one), each phase's cycles per contact-step, the median
of the repeats (a phase's cycles count the time the process waited too, so on a loaded machine
a single run's are noisy), and from the last repeat each phase's cycles per
contact-step and share (``common.profile_totals``), neighbour builds per 1000
steps and cycles per build, listed pairs at the end, spring cuts of the steady
pass and contacts given to the full law per step, and the contact table's
memory order: the mean index distance of a contact's two grains, and the
fraction of consecutive contact rows whose grain i is more than
:data:`FAR` rows away (gathers from far apart).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from common import machine, profile_totals, standard_config
from peer_state import load_state, rule, state_path

from grainsim.api import prepare
from grainsim.kernel.clock import C_REBUILDS, P_NEIGHBOURS, PHASES, restart

FAR = 64
"""Grain rows (of 16 bytes of ``pos``: 16 cache lines) beyond which a gather counts as far."""


def memory_order(state) -> dict:
    """How far apart in memory the contacts' grains are (see the module's docstring)."""
    n = state.n_contacts
    ci, cj = state.ci[:n], state.cj[:n]
    return {"mean_grain_index_distance": float(np.mean(np.abs(ci - cj))),
            "far_consecutive_rows": float(np.mean(np.abs(np.diff(ci)) > FAR))}


def profile_case(states: Path, scene: str, velocity: float, window: str, steps: int, skins, repeats: int) -> dict:
    """skin -> the window's profile (module docstring): CPU ns per contact-step the median of
    ``repeats`` runs of ``steps`` steps from the saved state, the skins taking turns; the
    cycles and counts those of the last run."""
    config = standard_config(scene == "sintered", 1024, velocity)
    sims = {}
    for skin in skins:
        sim, _ = prepare(standard_config(scene == "sintered", 1024, velocity, overrides=[f"run.skin={skin}"]),
                         profile=True)
        saved = load_state(state_path(states, f"{scene}_v{velocity:g}_n1024", window), sim, config, rule(window))
        if saved is None:
            raise SystemExit(f"no saved {window} state of {scene} at {velocity:g} m/s in {states}")
        sim.advance(1)  # compiles or loads the profiling kernel
        sims[skin] = sim
    ns = {skin: [] for skin in skins}
    phases = {skin: [] for skin in skins}
    for _ in range(repeats):
        for skin, sim in sims.items():
            sim.restore_snapshot(saved[0])
            restart(sim.state.clock)
            c0 = time.process_time()
            sim.advance(steps)
            ns[skin].append((time.process_time() - c0) * 1e9 / max(1, profile_totals(sim.state.clock)["contact_steps"]))
            phases[skin].append(window_profile(sim)["cycles_per_contact_step"])
    return {f"skin {skin}": {**window_profile(sim), "cpu_ns_per_contact_step": statistics.median(ns[skin]),
                             "cpu_ns_per_contact_step_runs": ns[skin],
                             "median_cycles_per_contact_step": {p: statistics.median(run[p] for run in phases[skin])
                                                                for p in phases[skin][0]}}
            for skin, sim in sims.items()}


def window_profile(sim) -> dict:
    """The profiling kernel's totals since its clock was restarted, with the listed pairs and the
    contacts' memory order now."""
    clock = sim.state.clock
    row = profile_totals(clock)
    contact_steps = max(1, row["contact_steps"])
    cycles = clock[: len(PHASES)].astype(float)
    return {
        **row,
        "mean_contacts": contact_steps / max(1, row["steps"]),
        "cycles_per_contact_step": {p: cycles[k] / contact_steps for k, p in enumerate(PHASES) if p != "outside"},
        "cycles_per_build": cycles[P_NEIGHBOURS] / max(1, clock[C_REBUILDS]),
        "listed_pairs": int(sim.state.counts[1]),
        **memory_order(sim.state),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--states", type=Path, required=True, help="peer_lammps.py's cache of window states")
    p.add_argument("--cases", default="jkr:3.2:contact,jkr:3.2:compression,jkr:50:contact,jkr:50:compression",
                   help="scene:velocity:window, comma-separated (scene jkr or sintered, m/s)")
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--skins", default="0.2", help="neighbour-list skins in R, comma-separated")
    p.add_argument("--repeats", type=int, default=3, help="runs of each case and skin, in turns")
    a = p.parse_args()
    out = {"machine": machine(), "steps": a.steps}
    for case in a.cases.split(","):
        scene, velocity, window = case.split(":")
        skins = [float(x) for x in a.skins.split(",")]
        for name, row in profile_case(a.states, scene, float(velocity), window, a.steps, skins, a.repeats).items():
            out[f"{case} {name}"] = row
        print(f"{case} done", file=sys.stderr, flush=True)
    out["load_average_end"] = machine()["load_average"]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
