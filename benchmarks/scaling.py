"""Cost per grain-step from 2 x 256 to 2 x 16384 grains (the collision of two BCCA aggregates).

    python benchmarks/scaling.py [--sizes 256,1024,4096,16384] [--steps 500] [--repeats 3] [--out docs/figures]

For each size and scene (JKR, sintered beta = 0.7): median wall time per
grain-step from the start (the aggregates' own N - 1 contacts each; large
fractal aggregates take too long to meet for a scan over sizes). Prints
JSON; writes scaling.png.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from common import machine, median, prepare, standard_config, time_steps
from grainsim.io import atomic_output


def measure(sintered, grains, steps, repeats):
    sim, _ = prepare(standard_config(sintered, grains))
    per_step = median(time_steps(sim, steps, repeats))
    return {"grains": sim.state.n_grains, "us_per_step": per_step * 1e6, "ns_per_grain_step": per_step * 1e9 / sim.state.n_grains}


def plot(rows, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.5, 3.8))
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for scene, data in rows.items():
        ax.semilogx([r["grains"] for r in data], [r["ns_per_grain_step"] for r in data], "o-", label=scene)
    ax.set_xlabel("grains in the scene")
    ax.set_ylabel("wall time per grain-step (ns)")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    with atomic_output(path) as stream:
        fig.savefig(stream, format="png", dpi=150)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", default="256,1024,4096,16384", help="grains per aggregate")
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "docs" / "figures"),
                   help="folder of scaling.png (default: the project's docs/figures)")
    a = p.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    rows = {scene: [measure(scene == "sintered beta=0.7", n, a.steps, a.repeats) for n in sizes]
            for scene in ("jkr", "sintered beta=0.7")}
    print(json.dumps({"machine": machine(), "rows": rows}, indent=2))
    plot(rows, Path(a.out) / "scaling.png")


if __name__ == "__main__":
    main()
