"""Campaign throughput: runs per hour of a fixed sample of the Fig. 8 campaign, trees side by side.

    python benchmarks/campaign.py --tree main=DIR [--tree branch=DIR2 ...]
        [--base NAME=FILE] [--stop-rule NAME=RULE] [--sample 4] [--max-time T] [--workers N]
        [--campaign configs/validation/bcca.yaml ...]

A fixed sample of the source's Fig. 8 campaign (the first ``--sample``
points of ``SAMPLE``: full size, each tree's own
``configs/validation/bcca_base.yaml`` with the outcome observer at its
defaults, so the default stop rule; a tree from before that file, and before
the time unit T_n, takes ``--base NAME=benchmarks/campaign_base_tc.yaml``,
its standard experiment at the same run length in t_c; ``--stop-rule
NAME=RULE`` runs tree NAME with another stop rule (``observers.outcome.stop``:
``heuristic``, the rule trees before 0c248e8 had, prices the kernels alone
against such a tree); ``--max-time``
shortens every run for a quick look, and the output then says
``"shortened": true``) runs through
each tree's ``grainsim sweep`` with ``--workers`` processes (default: the
sweep command's, one per core), in batches of ``--workers`` points, each
batch run by every tree in turn (the order alternating), so the trees meet
the machine's load alike. A tree is a grainsim source tree (``git archive
REV | tar -x -C DIR``), imported with ``DIR/src`` and ``DIR/plugins`` first
on the path, under this Python and its packages.

Prints JSON: per tree the wall seconds of each batch, runs per hour, its
ratio to the first tree, the microseconds per step of each sample run (its
wall time in its worker over its steps, which rule stopped it and when), the
runs per hour a tree would have had with the heuristic stop rule (each run's
time cut at the moment its outcome observer says that rule would have
stopped it, for trees that record it), and the projected wall time of each
``--campaign`` sweep file (default: the validation campaigns) on this
machine with ``--workers`` workers: every point of the sweep costs its own
number of steps (``max_time`` over its time step) at the sample's median
microseconds per step for its contact models. The validation report's
"Compute" section projects the same campaigns from their own finished runs.
"""

from __future__ import annotations

import argparse
import json
import os
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import closing
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

SAMPLE = [  # (beta, Vc m/s), seed 1: the families and velocity range of Fig. 8, spread first
    (0.123, 20.0), (0.7, 5.0), (0.2, 50.0), (0.123, 2.0),
    (0.7, 70.0), (0.2, 3.2), (0.123, 100.0), (0.7, 20.0),
]
"""The fixed sample: the first ``--sample`` points of this list."""

CAMPAIGNS = ["configs/validation/bcca.yaml", "configs/validation/compacted.yaml",
             "configs/sweeps/sensitivity.yaml", "configs/sweeps/damping.yaml"]


def run_facts(config) -> dict:
    """Contact models and number of steps of one config of this tree (its time step as a run would choose it)."""
    from grainsim.api import max_steps
    from grainsim.scenes import scene_models
    from grainsim.timestep import choose_time_step, time_unit

    models, _, _ = scene_models(config)
    radius = config.grains.radius
    mass = config.material.grain_mass(radius)
    dt = config.run.dt
    if dt is None:
        dt, _, _ = choose_time_step(models, config.material, radius, mass,
                                    config.grains.moment_of_inertia(mass), config.run.dt_factor)
    return {"models": "+".join(sorted(model.name for model, _ in models)),
            "steps": max_steps(config, dt, time_unit(config.material, radius))}


def sample_sweep(base: Path, points: list[tuple[float, float]], max_time: float | None, stop_rule: str | None,
                 where: Path) -> Path:
    """A sweep file of ``points`` on a tree's BCCA base config, outcome observer at its defaults
    (its stop rule ``stop_rule`` if given)."""
    import yaml

    settings = {"observers.outcome": {} if stop_rule is None else {"stop": stop_rule}}
    if max_time is not None:
        settings["run.max_time"] = max_time
    sweep = {
        "name": "campaign_sample", "base": str(base.resolve()),
        "mode": "product", "set": settings,
        "axes": {"seed, sinter.beta, collision.velocity": [[1, *p] for p in points]},
    }
    path = where / "sweep.yaml"
    path.write_text(yaml.safe_dump(sweep))
    return path


def finished_runs(store: Path) -> list[dict]:
    """The finished runs of a sweep store, read as plain SQL so that any tree's store schema reads."""
    with closing(sqlite3.connect(f"file:{store}?mode=ro", uri=True)) as conn:
        rows = conn.execute("SELECT params, run_seconds, summary FROM runs WHERE status = 'done'").fetchall()
    runs = []
    for params, seconds, summary in rows:
        s = json.loads(summary)
        run = {"params": json.loads(params), "models": "+".join(sorted(s["contact_models"])), "steps": s["steps"],
               "run_seconds": seconds, "us_per_step": seconds * 1e6 / s["steps"], "stopped_by": s.get("stopped_by"),
               "simulated_time_s": s["simulated_time_s"]}
        if "heuristic_stop_time_tn" in s:  # None: that rule never fired, the run would have gone on as it did
            stop = s["heuristic_stop_time_tn"]
            run["heuristic_time_fraction"] = 1.0 if stop is None else min(1.0, stop / s["simulated_time_tn"])
        runs.append(run)
    return runs


def run_batch(tree: Path, base: Path, stop_rule, points, max_time, workers: int, where: Path) -> tuple[float, list[dict]]:
    """Wall seconds for the tree's ``grainsim sweep`` to run ``points``, and its finished runs."""
    where.mkdir(parents=True)
    sweep = sample_sweep(base, points, max_time, stop_rule, where)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tree / "src"), str(tree / "plugins")]))
    command = [sys.executable, "-c", "import sys; from grainsim.cli import main; sys.exit(main())",
               "sweep", str(sweep), "--out", str(where / "out"), "--workers", str(workers), "--quiet"]
    t0 = time.perf_counter()
    subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, finished_runs(where / "out" / "results.sqlite")


def name(path: Path) -> str:
    return str(path.resolve().relative_to(ROOT)) if path.resolve().is_relative_to(ROOT) else str(path)


def projection(campaign: Path, runs: list[dict], workers: int) -> dict:
    """Wall hours for ``workers`` workers to run every point of a sweep at the sample's cost per step."""
    from grainsim.config import load_config
    from grainsim.sweeps.spec import load_sweep

    cost = {}
    for r in runs:
        cost.setdefault(r["models"], []).append(r["us_per_step"])
    cost = {models: statistics.median(v) for models, v in cost.items()}
    seconds, steps = 0.0, 0
    for p in load_sweep(campaign).points:
        facts = run_facts(load_config(p.config))
        if facts["models"] not in cost:
            return {"campaign": name(campaign), "unpriced": f"the sample has no run with {facts['models']}"}
        seconds += cost[facts["models"]] * 1e-6 * facts["steps"]
        steps += facts["steps"]
    return {"campaign": name(campaign), "steps": steps, "run_hours": seconds / 3600,
            "wall_hours": seconds / 3600 / workers}


def heuristic_runs_per_hour(walls: list[float], runs: list[dict]) -> float | None:
    """Runs per hour had each run stopped where the heuristic rule would have stopped it.

    The batches' wall time shrinks by the run time the cut saves, over the workers that ran
    side by side; None when a run does not record the heuristic rule's verdict."""
    if not runs or any("heuristic_time_fraction" not in r for r in runs):
        return None
    saved = sum(r["run_seconds"] * (1.0 - r["heuristic_time_fraction"]) for r in runs)
    busy = sum(r["run_seconds"] for r in runs)
    return len(runs) / (sum(walls) * (1.0 - saved / busy) / 3600)


def compare(trees: list[tuple[str, Path, Path, str | None]], points, max_time, workers: int,
            campaigns: list[Path]) -> dict:
    batches = [points[i: i + workers] for i in range(0, len(points), workers)]
    walls = {name: [] for name, *_ in trees}
    runs = {name: [] for name, *_ in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for k, batch in enumerate(batches):
            for name, path, base, stop_rule in trees if k % 2 == 0 else trees[::-1]:
                wall, done = run_batch(path, base, stop_rule, batch, max_time, workers, Path(tmp) / f"{name}_{k}")
                walls[name].append(wall)
                runs[name].extend(done)
    per_hour = {name: len(points) / (sum(w) / 3600) for name, w in walls.items()}
    first = trees[0][0]
    return {
        "sample": points, "workers": workers, "shortened": max_time is not None,
        "max_time": max_time if max_time is not None else "each tree's (the source's run length)",
        "wall_seconds_per_batch": walls, "runs_per_hour": per_hour,
        "stop_rules": {name: stop_rule or "the tree's default" for name, _, _, stop_rule in trees},
        "ratio_to_first": {name: per_hour[name] / per_hour[first] for name, *_ in trees[1:]},
        "runs_per_hour_heuristic_stop": {name: heuristic_runs_per_hour(walls[name], runs[name]) for name, *_ in trees},
        "runs": runs,
        "projected": {name: [projection(c, runs[name], workers) for c in campaigns] for name, *_ in trees},
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tree", action="append", required=True, help="NAME=DIR, a grainsim source tree (repeat)")
    p.add_argument("--base", action="append", default=[], metavar="NAME=FILE",
                   help="the base config of tree NAME (default: its configs/validation/bcca_base.yaml)")
    p.add_argument("--stop-rule", action="append", default=[], metavar="NAME=RULE",
                   help="tree NAME's outcome observer stops by RULE (default: the tree's default rule)")
    p.add_argument("--sample", type=int, default=4, choices=range(1, len(SAMPLE) + 1), metavar="N",
                   help=f"points of the fixed sample (1-{len(SAMPLE)}, default 4)")
    p.add_argument("--max-time", type=float, help="shorten every run to this many time units (a quick look)")
    p.add_argument("--workers", type=int, default=os.cpu_count(), help="sweep workers (default: one per core)")
    p.add_argument("--campaign", action="append", help="a sweep file to project (repeat; default: the validation"
                   " campaigns)")
    a = p.parse_args()

    def named(specs: list[str], option: str) -> dict[str, str]:
        if bad := [spec for spec in specs if "=" not in spec]:
            p.error(f"{option} takes NAME=VALUE, got {', '.join(bad)}")
        return dict(spec.split("=", 1) for spec in specs)

    bases, stop_rules = named(a.base, "--base"), named(a.stop_rule, "--stop-rule")
    trees = []
    for tree_name, path in named(a.tree, "--tree").items():
        base = Path(bases.pop(tree_name, Path(path) / "configs/validation/bcca_base.yaml"))
        if not base.is_file():
            p.error(f"tree {tree_name}: no base config {base}; a tree from before configs/validation takes"
                    f" --base {tree_name}=benchmarks/campaign_base_tc.yaml")
        trees.append((tree_name, Path(path), base, stop_rules.pop(tree_name, None)))
    if bases or stop_rules:
        p.error(f"--base or --stop-rule names no --tree: {', '.join([*bases, *stop_rules])}")
    campaigns = [Path(c) for c in a.campaign] if a.campaign else [ROOT / c for c in CAMPAIGNS]
    sys.path.insert(0, str(HERE))
    from common import machine

    t0 = time.time()
    out = {"machine": {**machine(), "cores_used": a.workers}}
    out.update(compare(trees, SAMPLE[: a.sample], a.max_time, a.workers, campaigns))
    out["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    out["wall_seconds"] = time.time() - t0
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
