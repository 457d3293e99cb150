"""Two (or more) source trees of grainsim on the same whole collisions, in one run.

    python benchmarks/versions.py --tree main=DIR --tree branch=DIR2
        [--cases jkr:3.2,jkr:10,jkr:30,jkr:50,sintered:10,sintered:30] [--window 3000] [--chunk 5000]
        [--states DIR --cases jkr:50:compression,...]

Each tree (a checkout of a grainsim version, e.g. ``git archive main | tar -x
-C DIR``) runs in its own subprocess with ``DIR/src`` and ``DIR/plugins``
first on the path (the worker checks that it imported them), under the same
Python and packages. Every worker builds every case (the standard collision
of ``common.standard_config``, seed 1: ``jkr`` non-sintered, ``sintered``
beta 0.7, ``jkr3d`` and ``sintered3d`` the two in 3D, at the velocity given in m/s), advances it to the first contact
between the aggregates (untimed) and then through a window of ``--window``
time units of the tree (T_n in current trees) in chunks of ``--chunk`` steps.
A case ``scene:velocity:start`` starts instead from the state saved at the start
of that window of the collision (``peer_state.py``: ``contact``, ``compression``,
``late``) in ``--states`` (what ``peer_lammps.py --windows`` saved), so that a
window late in a collision is measured without simulating up to it.
The parent sends one chunk of one case to each tree in turn (the order of
the trees alternating), so that the trees meet the machine's load alike.

Timed: CPU seconds (process time) per chunk. Contact-steps per chunk: the
mean of the contact counts at the chunk's two ends times its steps (the
ordinary kernels count nothing, so every tree is measured alike). Per case
and tree: microseconds per step and nanoseconds per contact-step over the
whole window, the mean contacts, the cost per contact-step relative to the
tree's first case, and for every tree after the first its ratio to the first
tree; and, for trees that give the same numbers bit for bit (same chunks, same work), the
quartiles of the per-chunk time ratios to the first tree (``paired_chunks``), the sound
comparison on a loaded machine. Likewise ``relative_to_first_case_paired``: the quartiles,
over the turns, of a chunk's cost per contact-step over that of the first case's chunk of
the same turn (run moments apart, so under much the same load). Prints JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def worker(tree: Path) -> None:
    """Serve build/advance requests (JSON lines on stdin) with the grainsim of ``tree``."""
    import math

    import grainsim

    if not Path(grainsim.__file__).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"imported grainsim from {grainsim.__file__}, not from {tree}")
    sys.path.insert(0, str(HERE))
    from common import skip_to_contact, standard_config

    from grainsim.api import prepare
    from grainsim.timestep import time_unit

    sims = {}
    for line in sys.stdin:
        request = json.loads(line)
        if request["op"] == "build":
            scene, velocity, window = request["case"]
            config = standard_config(scene.startswith("sintered"), 1024, velocity,
                                     dimensions=3 if scene.endswith("3d") else 2)
            sim, _ = prepare(config)
            if window:
                from peer_state import load_state, rule, state_path

                saved = load_state(state_path(Path(request["states"]), f"{scene}_v{velocity:g}_n1024", window),
                                   sim, config, rule(window))
                if saved is None:
                    raise SystemExit(f"no saved {window} state of {scene} at {velocity:g} m/s in {request['states']}")
                sim.advance(1)  # compiles or loads the kernel, outside the timings
                sim.restore_snapshot(saved[0])
            else:
                skip_to_contact(sim, 100)
            start = sim.state.steps
            steps = math.ceil(request["window"] * time_unit(config.material, config.grains.radius) / sim.dt)
            sims[request["id"]] = sim
            reply = {"steps": steps, "start_step": start, "dt_s": sim.dt, "contacts": sim.state.n_contacts}
        else:
            sim = sims[request["id"]]
            before = sim.state.n_contacts
            t0 = time.process_time()
            sim.advance(request["n"])
            seconds = time.process_time() - t0
            reply = {"seconds": seconds, "contact_steps": 0.5 * (before + sim.state.n_contacts) * request["n"],
                     "contacts": sim.state.n_contacts}
        print(json.dumps(reply), flush=True)


class Tree:
    def __init__(self, name: str, path: Path):
        self.name = name
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(path / "src"), str(path / "plugins")]))
        self.process = subprocess.Popen(
            [sys.executable, __file__, "--worker", str(path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            text=True, env=env,
        )

    def ask(self, **request) -> dict:
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit(f"tree {self.name}: worker failed")
        return json.loads(line)

    def close(self):
        self.process.stdin.close()
        self.process.wait()


def compare(trees: list[Tree], cases: list[tuple[str, float, str]], window: float, chunk: int, states=None) -> dict:
    built = {t.name: [t.ask(op="build", id=i, case=case, window=window, states=states) for i, case in enumerate(cases)]
             for t in trees}
    done = {(t.name, i): 0 for t in trees for i in range(len(cases))}
    chunks = {key: [] for key in done}
    turn = 0
    while any(done[t.name, i] < built[t.name][i]["steps"] for t in trees for i in range(len(cases))):
        for i in range(len(cases)):
            order = trees if turn % 2 == 0 else trees[::-1]
            for t in order:
                n = min(chunk, built[t.name][i]["steps"] - done[t.name, i])
                if n > 0:
                    chunks[t.name, i].append({**t.ask(op="advance", id=i, n=n), "n": n})
                    done[t.name, i] += n
        turn += 1
    out = {}
    for i, (scene, velocity, start) in enumerate(cases):
        row = {}
        for t in trees:
            c = chunks[t.name, i]
            seconds = sum(x["seconds"] for x in c)
            steps = sum(x["n"] for x in c)
            contact_steps = sum(x["contact_steps"] for x in c)
            row[t.name] = {
                **built[t.name][i], "us_per_step": seconds * 1e6 / steps,
                "ns_per_contact_step": seconds * 1e9 / contact_steps, "mean_contacts": contact_steps / steps,
                "median_chunk_ns_per_contact_step": statistics.median(
                    x["seconds"] * 1e9 / x["contact_steps"] for x in c),
            }
        first = trees[0].name
        for t in trees[1:]:
            paired = sorted(x["seconds"] / y["seconds"] for x, y in zip(chunks[t.name, i], chunks[first, i]))
            row[f"{t.name}/{first}"] = {
                **{key: row[t.name][key] / row[first][key] for key in ("us_per_step", "ns_per_contact_step")},
                "paired_chunks": paired_quartiles(paired),
            }
        out[f"{scene}:{velocity:g}" + (f":{start}" if start else "")] = row
    for t in trees:
        base = out[next(iter(out))][t.name]["ns_per_contact_step"]
        for i, row in enumerate(out.values()):
            row[t.name]["relative_to_first_case"] = row[t.name]["ns_per_contact_step"] / base
            row[t.name]["relative_to_first_case_paired"] = paired_quartiles(sorted(
                (x["seconds"] / x["contact_steps"]) / (y["seconds"] / y["contact_steps"])
                for x, y in zip(chunks[t.name, i], chunks[t.name, 0])))
    return out


def paired_quartiles(ratios: list[float]) -> dict:
    """Quartiles of sorted ratios of paired chunks. Two trees that give the same numbers bit for
    bit do the same work chunk for chunk, so each ratio of their times compares like with like,
    and the median is not moved by the cost changing along the window, nor by the few chunks
    the machine's load slowed (the window totals are)."""
    n = len(ratios)
    return {"q1": ratios[n // 4], "median": statistics.median(ratios), "q3": ratios[(3 * n) // 4], "chunks": n}


def case(text: str) -> tuple[str, float, str]:
    """``scene:velocity[:start]`` as (scene, m/s, start window or "")."""
    scene, velocity, *start = text.split(":")
    return scene, float(velocity), start[0] if start else ""


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tree", action="append", required=True, help="NAME=DIR, a grainsim source tree (repeat)")
    p.add_argument("--cases", default="jkr:3.2,jkr:10,jkr:30,jkr:50,sintered:10,sintered:30",
                   help="scene:velocity[:start] (scene jkr, sintered, jkr3d or sintered3d, m/s; start one of peer_state's "
                        "windows, read from --states), comma-separated")
    p.add_argument("--window", type=float, default=3000.0, help="time units after the first contact (or the start)")
    p.add_argument("--states", type=Path, default=None,
                   help="saved window states (peer_lammps.py --states), for cases with a start")
    p.add_argument("--chunk", type=int, default=5000, help="steps per turn")
    a = p.parse_args()
    cases = [case(c) for c in a.cases.split(",")]
    if a.states is None and any(start for _, _, start in cases):
        p.error("cases with a start (scene:velocity:start) need --states")
    trees = []
    for spec in a.tree:
        name, _, path = spec.partition("=")
        trees.append(Tree(name, Path(path)))
    sys.path.insert(0, str(HERE))
    from common import machine  # the parent's own grainsim, for the machine's description only

    t0 = time.time()
    out = {"machine": machine(), "window": a.window, "chunk": a.chunk,
           "cases": compare(trees, cases, a.window, a.chunk, a.states and str(a.states.resolve()))}
    out["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    out["wall_seconds"] = time.time() - t0
    for t in trees:
        t.close()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        worker(Path(sys.argv[2]))
    else:
        main()
