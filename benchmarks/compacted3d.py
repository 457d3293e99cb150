"""Collision-compacted aggregates in 2D and 3D: structure beside the BCCA of the same hierarchy.

    python benchmarks/compacted3d.py [--grains 256] [--velocities 1 5] [--seeds 3] [--dimensions 2 3]

For each growth velocity Vg and each of --dimensions, the mean over seeds 1 .. --seeds (with
its standard error and the per-seed values) of the aggregate's contacts per grain, Rg / R and
fractal dimension from its own hierarchy (:func:`grainsim.aggregates.hierarchical_fractal_dimension`
over the clusters of 8 grains and more: a compacted aggregate keeps BCCA's grain order) and of
its CPU seconds, made without the cache; beside them the same for BCCA (first-touch merges,
Vg -> 0) of the same size. A first, untimed, 4-grain
aggregate in each dimension compiles (or loads) the kernels. Prints JSON with the machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from common import machine

from grainsim.aggregates import bcca, hierarchical_fractal_dimension, info
from grainsim.generators.compacted import compacted
from grainsim.material import Material

RADIUS = 0.1e-6
KEYS = ("mean_contacts_per_grain", "gyration_radius_R", "fractal_dimension")
SMALLEST_CLUSTER = 8


def means(aggregates, seconds) -> dict:
    """Mean over the aggregates of each of KEYS, its standard error and the per-seed values
    (one aggregate's Rg is dominated by its last merge: the spread decides what a mean shows)."""
    rows = [{**info(agg), "fractal_dimension": hierarchical_fractal_dimension(agg, SMALLEST_CLUSTER)}
            for agg in aggregates]
    out = {}
    for key in KEYS:
        values = [row[key] for row in rows]
        out[key] = statistics.fmean(values)
        out[f"{key}_standard_error"] = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else None
        out[f"{key}_per_seed"] = values
    out["cpu_seconds"] = statistics.fmean(seconds)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=256)
    parser.add_argument("--velocities", type=float, nargs="+", default=[1.0, 5.0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--dimensions", type=int, nargs="+", default=[2, 3], choices=[2, 3])
    args = parser.parse_args()
    material = Material()
    seeds = range(1, args.seeds + 1)
    results = []
    for dimensions in args.dimensions:
        compacted(4, 1.0, RADIUS, material, seed=0, dimensions=dimensions)
        rest = 2 * RADIUS - 1.02e-9
        results.append({"dimensions": dimensions, "generator": "bcca",
                        **means([bcca(args.grains, RADIUS, rest, s, dimensions=dimensions) for s in seeds], [0.0])})
        for velocity in args.velocities:
            made, seconds = [], []
            for seed in seeds:
                t0 = time.process_time()
                made.append(compacted(args.grains, velocity, RADIUS, material, seed=seed, dimensions=dimensions))
                seconds.append(time.process_time() - t0)
            rules = {rule: sum(agg.provenance["rules"][rule] for agg in made) for rule in made[0].provenance["rules"]}
            results.append({"dimensions": dimensions, "generator": "compacted", "growth_velocity": velocity,
                            **means(made, seconds), "rules": rules})
    print(json.dumps({"machine": machine(), "grains": args.grains, "seeds": args.seeds, "results": results},
                     indent=1))


if __name__ == "__main__":
    main()
