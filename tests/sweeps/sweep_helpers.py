"""Helpers of the sweep tests: sweep files in tmp_path, the CLI in a subprocess, the store read-only,
a back end that runs nothing.

(A module of its own name, not conftest: ``from conftest import`` could pick up another conftest.)
"""

import json
import sqlite3
import sys
import time
from pathlib import Path

import yaml

from grainsim.sweeps.driver import LostRun

REPO = Path(__file__).resolve().parents[2]
CONFIGS = REPO / "configs"
SMOKE = CONFIGS / "sweeps" / "smoke.yaml"


def write_sweep(directory: Path, name: str = "t", base: str | Path = CONFIGS / "bcca_beta07.yaml", **body) -> Path:
    """A sweep file in ``directory`` (base by absolute path unless given relative)."""
    data = {"name": name, "base": str(base), **body}
    path = Path(directory) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def smoke_like(directory: Path, name="t", axes=None, **shorten) -> Path:
    """The smoke sweep (configs/sweeps/smoke.yaml), with other axes or shorten values."""
    smoke = yaml.safe_load(SMOKE.read_text())
    short = dict(smoke["shorten"], **shorten)
    return write_sweep(directory, name, base=CONFIGS / "bcca_beta07.yaml", mode=smoke.get("mode", "product"),
                       axes=axes or smoke["axes"], shorten=short)


def grainsim_command(*args) -> list[str]:
    return [sys.executable, "-m", "grainsim.cli", *map(str, args)]


def read_db(out: Path, query: str, params=()) -> list[dict]:
    """Rows of a query on OUT/results.sqlite, read-only (works while a sweep writes it)."""
    path = Path(out) / "results.sqlite"
    if not path.exists():
        return []
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=10)
    conn.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in conn.execute(query, params)]
    except sqlite3.OperationalError:
        return []  # schema not there yet
    finally:
        conn.close()


def wait_for(condition, timeout: float, what: str, interval: float = 0.1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")


def start_lines(out: Path, point_id: str) -> list[dict]:
    log = Path(out) / "runs" / point_id / "starts.log"
    return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []


class Handle:
    def __init__(self, task, result=None, lost=None):
        self.task, self.result, self.lost = task, result, lost


class FakeBackend:
    """Runs ``behaviour(task) -> result dict | LostRun`` synchronously; records what it was given."""

    name = "local"

    def __init__(self, behaviour, capacity=2):
        self.behaviour, self._capacity = behaviour, capacity
        self.submitted, self.recovered, self.closed = [], 0, False

    def capacity(self):
        return self._capacity

    def submit(self, task):
        self.submitted.append(task["point_id"])
        outcome = self.behaviour(task)
        return Handle(task, lost=outcome) if isinstance(outcome, LostRun) else Handle(task, result=outcome)

    def done(self, handle):
        return True

    def outcome(self, handle):
        if handle.lost is not None:
            raise handle.lost
        return handle.result

    def recover(self):
        self.recovered += 1

    def close(self, cancel=False):
        self.closed = True


def fake_summary(task):
    beta = task["config"]["sinter"]["beta"]
    return {
        "summary": {"sticking_efficiency": beta, "outcome": "sticking", "energy_fractions": {"kinetic": 0.5},
                    "fragment_grains": [1, 2], "seed": task["config"]["seed"], "wall_seconds": 0.1},
        "host": "h", "pid": 1, "started": 1.0, "finished": 2.0, "seconds": 1.0,
    }
