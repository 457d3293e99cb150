"""Start-up of `grainsim run`: cold (compiling everything) and with the caches warm.

    python benchmarks/startup.py [--config configs/bcca_beta07.yaml] [--repeats 3]

Runs the config for one step in a fresh process, the whole command timed
(imports, config, scene, kernel compilation or cache load, one step, result
files), and the time to the first step: the whole command less what the run
did after its start (summary.json's wall_seconds - startup_seconds). Cold: empty numba and
kernel caches (NUMBA_CACHE_DIR and GRAINSIM_CACHE_DIR in a new temporary
folder); warm: the same caches again. Prints JSON with the medians.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine


def one_run(config: str, env: dict, out: Path) -> tuple[float, float]:
    """(whole command, to the first step) in seconds: the second leaves out what the
    run did after its start (the step, observers, result files; from summary.json)."""
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "grainsim.cli", "run", config, "--quiet", "--out", str(out), "--set", "run.max_steps=1"],
        env=env, check=True, capture_output=True,
    )
    whole = time.perf_counter() - t0
    summary = json.loads((out / "summary.json").read_text())
    return whole, whole - (summary["wall_seconds"] - summary["startup_seconds"])


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--config", default="configs/bcca_beta07.yaml")
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    cold, warm = [], []
    for _ in range(a.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "NUMBA_CACHE_DIR": f"{tmp}/numba", "GRAINSIM_CACHE_DIR": f"{tmp}/grainsim"}
            cold.append(one_run(a.config, env, Path(tmp) / "out"))
            warm.append(one_run(a.config, env, Path(tmp) / "out"))
    out = {"machine": machine(), "config": a.config}
    for name, runs in (("cold", cold), ("warm", warm)):
        out[f"{name}_whole_command_s_median"] = statistics.median(whole for whole, _ in runs)
        out[f"{name}_to_first_step_s_median"] = statistics.median(first for _, first in runs)
        out[f"{name}_runs"] = [{"whole_command_s": whole, "to_first_step_s": first} for whole, first in runs]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
