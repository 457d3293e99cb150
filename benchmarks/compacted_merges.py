"""What each growth collision of a compacted aggregate does to its product, against first touch.

    python benchmarks/compacted_merges.py [--grains 256] [--velocities 5] [--seeds 3] [--dimensions 3]

Replays :func:`grainsim.generators.compacted.compacted` merge by merge (the same first clusters,
the same completion rule, the same random stream per draw) and, beside every DEM product, joins
the same two clusters at first touch in the first draw of that merge
(:func:`grainsim.generators.merge.first_touch_merge`: the same turns and impact parameter, V -> 0).
The ratio Rg(DEM product) / Rg(first-touch product) is what the collision did to the structure
(< 1: compaction, > 1: stretching), free of the draw. Prints JSON: per level the mean Rg / R of
both products and of their ratio, and the mean contacts per grain of both; over the merges whose
product holds 16 grains or more, the ratio by the draw's grazing (|2u - 1|, 0 through the middle
of the impact range, 1 at its edge, :func:`grainsim.generators.merge._geometry`); and each
aggregate's last merge (its Rg is that merge's).
"""

from __future__ import annotations

import argparse
import json
import statistics

from common import machine

from grainsim.aggregates.statistics import gyration_radius
from grainsim.generators.compacted import CompactedParams, _NoProgress, first_clusters, merge_setup
from grainsim.generators.merge import first_touch_merge, merge, try_stream
from grainsim.material import Material

RADIUS = 0.1e-6
GRAZING_BINS = ((0.0, 0.4), (0.4, 0.7), (0.7, 0.9), (0.9, 1.0))
SMALLEST = 16


def replay(grains: int, velocity: float, seed: int, dimensions: int) -> list[dict]:
    """One row per merge of the aggregate compacted(grains, velocity, seed=seed) would make."""
    params = CompactedParams(grains=grains, growth_velocity=velocity, seed=seed)
    setup = merge_setup(params, RADIUS, Material(), seed, dimensions)
    clusters, level, rows = first_clusters(grains, 2, setup, dimensions), 1, []
    while len(clusters) > 1:
        level += 1
        made = []
        for index, (a, b) in enumerate(zip(clusters[0::2], clusters[1::2])):
            product, facts = merge(a, b, setup, level, index, _NoProgress())
            touched, _ = first_touch_merge(a, b, setup, try_stream(seed, level, index, 0))
            made.append(product)
            rows.append({
                "seed": seed, "level": level, "grains": product.n_grains, "rule": facts["rule"],
                "grazing": facts["grazing"], "rg_parts": [gyration_radius(c) / RADIUS for c in (a, b)],
                "rg_dem": gyration_radius(product) / RADIUS, "rg_first_touch": gyration_radius(touched) / RADIUS,
                "z_dem": 2.0 * len(product.contacts) / product.n_grains,
                "z_first_touch": 2.0 * len(touched.contacts) / touched.n_grains,
            })
        clusters = made
    return rows


def summary(rows: list[dict]) -> dict:
    def mean(key, chosen):
        return statistics.fmean(row[key] for row in chosen)

    for row in rows:
        row["ratio"] = row["rg_dem"] / row["rg_first_touch"]
    levels = []
    for level in sorted({row["level"] for row in rows}):
        chosen = [row for row in rows if row["level"] == level]
        levels.append({"level": level, "grains": chosen[0]["grains"], "merges": len(chosen),
                       **{key: mean(key, chosen) for key in ("rg_dem", "rg_first_touch", "ratio", "z_dem",
                                                             "z_first_touch")}})
    large = [row for row in rows if row["grains"] >= SMALLEST]
    by_grazing = []
    for low, high in GRAZING_BINS:
        chosen = [row for row in large if low <= row["grazing"] < high or (high == 1.0 and row["grazing"] == 1.0)]
        if chosen:
            by_grazing.append({"grazing": [low, high], "merges": len(chosen), "ratio": mean("ratio", chosen),
                               "ratio_median": statistics.median(row["ratio"] for row in chosen)})
    top = max(row["grains"] for row in rows)
    last = [{key: row[key] for key in ("seed", "grazing", "rg_parts", "rg_dem", "rg_first_touch", "z_dem")}
            for row in rows if row["grains"] == top]
    return {"levels": levels, "by_grazing": by_grazing, "last_merges": last}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=256)
    parser.add_argument("--velocities", type=float, nargs="+", default=[5.0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--dimensions", type=int, nargs="+", default=[3], choices=[2, 3])
    args = parser.parse_args()
    results = []
    for dimensions in args.dimensions:
        for velocity in args.velocities:
            rows = [row for seed in range(1, args.seeds + 1) for row in replay(args.grains, velocity, seed, dimensions)]
            results.append({"dimensions": dimensions, "growth_velocity": velocity, **summary(rows)})
    print(json.dumps({"machine": machine(), "grains": args.grains, "seeds": args.seeds, "results": results}, indent=1))


if __name__ == "__main__":
    main()
