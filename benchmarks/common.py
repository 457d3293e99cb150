"""Helpers shared by the benchmarks: build the standard collision, time steps."""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np

import grainsim
from grainsim.api import prepare


def standard_config(sintered: bool, grains: int = 1024, velocity: float = 10.0, overrides=(), dimensions: int = 2):
    """The source's head-on collision of two BCCA aggregates (JKR, or beta = 0.7 necks); with
    ``dimensions=3`` the same in space (the scene of configs/3d/bcca_nonsintered.yaml)."""
    collision = {"velocity": velocity, "aggregates": [{"generator": "bcca", "grains": grains}]}
    if dimensions != 2:
        collision["dimensions"] = dimensions
    data = {
        "seed": 1,
        "scene": "collision",
        "collision": collision,
        "contacts": {"touch": "jkr", "models": {"jkr": {"xi_c": 2e-10}}},
    }
    if sintered:
        data["sinter"] = {"beta": 0.7}
    return grainsim.load_config(data, overrides=list(overrides))


def time_steps(sim, steps: int, repeats: int) -> list[float]:
    """Wall seconds per step of ``repeats`` consecutive chunks of ``steps`` steps."""
    sim.advance(10)  # compile / load the kernel outside the timing
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.advance(steps)
        out.append((time.perf_counter() - t0) / steps)
    return out


def contact_pass_args(s, mdata) -> tuple:
    """The arguments of the 2D kernel's ``contact_forces`` on state ``s``, in its order: the
    benchmarks that call the contact pass by hand take them from here, so that a change of its
    signature is made once."""
    return (s.pos, s.rot, s.frc, s.trq, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cpend, s.cgeom,
            s.csteady, s.gcont, s.gn, s.nli, s.nlj, s.counts, s.clock, mdata)


def from_checkpoint(directory, profile: bool = False):
    """(config, sim, snapshot): the scene of a run's results directory (``config.resolved.yaml``)
    with the state of its ``checkpoint.npz`` restored, and that state as a snapshot."""
    from pathlib import Path

    from grainsim import checkpoint
    from grainsim.config import load_config

    config = load_config(Path(directory) / "config.resolved.yaml")
    saved = checkpoint.read(Path(directory) / "checkpoint.npz", config.digest())
    sim, _ = prepare(config, profile=profile)
    record = saved.record(sim)
    snapshot = (record.state, record.ledger, record.extras)
    sim.restore_snapshot(snapshot)
    return config, sim, snapshot


def skip_to_contact(sim, gap_steps: int | None = None):
    """Advance until the two aggregates touch (first inter-aggregate contact), so the
    timed steps include a collision rather than free flight."""
    groups = sim.scene.groups
    while True:
        pairs = sim.state.pairs()
        if np.any(groups[pairs[:, 0]] != groups[pairs[:, 1]]):
            return
        sim.advance(gap_steps or 500)


def machine() -> dict:
    """What the numbers were measured on (and how loaded the machine was when asked)."""
    import numba

    return {
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "cpu": platform.processor() or platform.machine(),
        "cores_used": 1,
        "load_average": [round(x, 2) for x in os.getloadavg()],
    }


def profile_totals(clock) -> dict:
    """A profiling kernel's ``State.clock`` (grainsim.kernel.clock) as named totals: each
    phase's share of the cycles spent stepping, and the counts (per step where it says so)."""
    # Imported here: benchmarks/versions.py runs this module under trees without profiling kernels.
    from grainsim.kernel.clock import COUNTS, PHASES

    cycles = dict(zip(PHASES, clock[: len(PHASES)].astype(float)))
    cycles.pop("outside")
    counts = dict(zip(COUNTS, (int(c) for c in clock[len(PHASES) : len(PHASES) + len(COUNTS)])))
    steps = max(1, counts["steps"])
    total = sum(cycles.values()) or 1.0
    return {
        "phase_share": {name: c / total for name, c in cycles.items()},
        **lane_shares(clock, total),
        "steps": counts["steps"],
        "contact_steps": counts["contact_steps"],
        "rebuilds_per_1000_steps": 1000.0 * counts["rebuilds"] / steps,
        "steady_cuts_per_step": counts["steady_cuts"] / steps,
        "full_law_contacts_per_step": counts["full_law_contacts"] / steps,
        "listed_per_step": counts.get("listed", 0) / steps,
        "deferred_additions_per_step": counts.get("deferred_additions", 0) / steps,
    }


def lane_shares(clock, total: float) -> dict:
    """The busy cycles of each timed lane of the multi-threaded contact pass as a share of ``total``
    (nothing for a tree whose clock has no lane slots, or a kernel that booked none)."""
    from grainsim.kernel import clock as phases

    first = getattr(phases, "LANE_BUSY", None)
    if first is None or not clock[first : first + phases.LANE_CLOCKS].any():
        return {}
    return {"lane_busy_share": [float(c) / total for c in clock[first : first + phases.LANE_CLOCKS] if c]}


def median(values):
    return statistics.median(values)




def print_scenes(doc: str, measure, steps: int = 2000) -> None:
    """Parse the size arguments, run ``measure(sintered, grains, steps, repeats)`` per
    ``--scenes`` entry and print the results as JSON."""
    a = size_arguments(doc, steps=steps)
    out = {"machine": machine()}
    for scene in a.scenes.split(","):
        out[scene] = measure(scene == "sintered", a.grains, a.steps, a.repeats)
    print(json.dumps(out, indent=2))


def chunk_parser(doc: str, steps: int = 2000, repeats: int = 5) -> argparse.ArgumentParser:
    """A parser with --steps (per timed chunk) and --repeats (chunks timed)."""
    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=steps)
    p.add_argument("--repeats", type=int, default=repeats)
    return p


def size_arguments(doc: str, grains: int = 1024, steps: int = 2000, repeats: int = 5):
    """--grains (per aggregate), --steps (per timed chunk), --repeats."""
    p = chunk_parser(doc, steps, repeats)
    p.add_argument("--grains", type=int, default=grains)
    p.add_argument("--scenes", default="jkr,sintered", help="comma-separated subset of jkr,sintered")
    return p.parse_args()
