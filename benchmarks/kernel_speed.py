"""Grain-steps per second of the standard 2 x 1024 BCCA collision, one core.

    python benchmarks/kernel_speed.py [--grains 1024] [--steps 2000] [--repeats 5]

Prints JSON: per scene (JKR, sintered beta = 0.7) the median time per step
over the repeats, grain-steps per second, and the ratio to the LAMMPS
reference of the issue (360 us per step for the JKR scene on these machines).
Timing starts at the first contact between the two aggregates.
"""

from __future__ import annotations


from common import median, prepare, print_scenes, skip_to_contact, standard_config, time_steps

LAMMPS_US_PER_STEP = 360.0


def measure(sintered: bool, grains: int, steps: int, repeats: int) -> dict:
    sim, _ = prepare(standard_config(sintered, grains))
    skip_to_contact(sim)
    per_step = time_steps(sim, steps, repeats)
    n = sim.state.n_grains
    us = median(per_step) * 1e6
    return {
        "grains": n,
        "contacts": sim.state.n_contacts,
        "dt_s": sim.dt,
        "us_per_step_median": us,
        "us_per_step_all": [p * 1e6 for p in per_step],
        "grain_steps_per_s": n / (us * 1e-6),
        "speedup_vs_lammps_jkr": LAMMPS_US_PER_STEP * (n / 2048) / us,
    }


def main():
    print_scenes(__doc__, measure)


if __name__ == "__main__":
    main()
