"""What a modelling choice costs: the contact pass and the full step, per variant.

    python benchmarks/choices.py [--grains 1024] [--steps 1000] [--repeats 15]

For the standard JKR and sintered collisions (timed after the aggregates
touch), each variant below is prepared from the same config with one choice
flipped; the variants are timed in turns (round robin over ``--repeats``, so
that drifts of a shared machine hit all alike) and the medians are printed
as JSON with their ratios to the default:

* ``contact_forces``: one call of the contact pass (every contact's law,
  summed on the grains), microseconds per call over ``--steps`` calls;
* ``full_step``: ``run_chunk`` over ``--steps`` steps from the same state,
  per step.

Variants: ``snap_in: dissipated`` (the JKR laws with the normal offset: one
more state row read per contact, one fewer for the break test), and in the
sintered scene ``shear_lever: radius`` (the neck laws with the radii as
levers: one division fewer); in the JKR scene ``damping_time`` and
``adhesion_hysteresis`` (the laws of grainsim_jkr.losses: every contact takes
the full law; the damped variant's time step is shorter, which this per-step
timing does not count). Both are compiled only when chosen; the
defaults' steady loops compile to the instructions they had before the
choices existed.
"""

from __future__ import annotations

import json
import time

from common import contact_pass_args, machine, median, size_arguments, skip_to_contact, standard_config
from grainsim.api import prepare

VARIANTS = {
    "jkr": {
        "default": [],
        "snap_in dissipated": ["contacts.models.jkr.snap_in=dissipated"],
        "damping_time 5e-12": ["contacts.models.jkr.damping_time=5e-12"],
        "adhesion_hysteresis 0.5": ["contacts.models.jkr.adhesion_hysteresis=0.5"],
    },
    "sintered": {
        "default": [],
        "snap_in dissipated": ["contacts.models.jkr.snap_in=dissipated"],
        "shear_lever radius": ["sinter.shear_lever=radius"],
    },
}


class Timed:
    """One variant's simulation, at the first touch of the aggregates, and its two timings."""

    def __init__(self, sintered: bool, grains: int, overrides: list[str]):
        self.sim, _ = prepare(standard_config(sintered, grains, overrides=overrides))
        skip_to_contact(self.sim)
        self.sim.advance(10)
        self.saved = self.sim.snapshot()
        self.samples = {"contact_forces_us": [], "full_step_us": []}

    def contact_pass(self):
        return self.sim.kernel.contact_forces(*contact_pass_args(self.sim.state, self.sim.mdata))

    def sample(self, steps: int) -> None:
        self.sim.restore_snapshot(self.saved)
        self.contact_pass()
        t0 = time.perf_counter()
        for _ in range(steps):
            self.contact_pass()
        self.samples["contact_forces_us"].append((time.perf_counter() - t0) / steps * 1e6)
        self.sim.restore_snapshot(self.saved)
        t0 = time.perf_counter()
        self.sim.advance(steps)
        self.samples["full_step_us"].append((time.perf_counter() - t0) / steps * 1e6)


def measure(scene: str, grains: int, steps: int, repeats: int) -> dict:
    timed = {name: Timed(scene == "sintered", grains, sets) for name, sets in VARIANTS[scene].items()}
    for _ in range(repeats):
        for variant in timed.values():
            variant.sample(steps)
    out = {"grains": 2 * grains, "contacts": timed["default"].sim.state.n_contacts}
    base = {key: median(values) for key, values in timed["default"].samples.items()}
    for name, variant in timed.items():
        medians = {key: median(values) for key, values in variant.samples.items()}
        out[name] = {**medians, **{f"ratio_{key}": medians[key] / base[key] for key in medians}}
    return out


def main():
    a = size_arguments(__doc__, steps=1000, repeats=15)
    out = {"machine": machine()}
    for scene in a.scenes.split(","):
        out[scene] = measure(scene, a.grains, a.steps, a.repeats)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
