"""``grainsim sweep status DIR``: where a sweep stands, from its results store and run directories.

Reads only (the store opened read-only, so a sweep may be writing it meanwhile): the rows by
status; for each running point, when it started, its attempts, and how far its last checkpoint
got (the run directory's ``checkpoint.npz``, else the copy the store carries, ``--checkpoint-every``),
in the config's time unit against its ``max_time``; the median wall and CPU time of the finished
runs, and what the runs still to do would take at the CPU median, one core each.
"""

from __future__ import annotations

import io
import json
import statistics
import time
import zipfile
from pathlib import Path

import attrs
import numpy as np

from grainsim.npzfile import quiet_parse
from grainsim.sweeps.store import json_column, open_store

HEADER_BYTES = 1 << 28
"""The largest checkpoint header read (it holds the observers' states: 5.6 MB at 16 000 T_n of a
full-size collision)."""


@attrs.frozen
class Running:
    """A point a worker has in hand."""

    point_id: str
    label: str
    attempts: int
    started_at: float | None
    checkpoint_written: float | None = None
    """When its last checkpoint was written (Unix time), None without one."""
    reached: float | None = None
    """The simulated time of that checkpoint, in time units (T_n)."""
    max_time: float | None = None


@attrs.frozen
class SweepStatus:
    """Where the sweep of one results directory stands (:func:`sweep_status`)."""

    directory: Path
    name: str | None
    counts: dict
    running: tuple
    wall_median: float | None
    """Median wall seconds of the finished runs."""
    cpu_median: float | None
    """Median CPU seconds of the finished runs that kept it (``cpu_seconds`` of their summary)."""
    cpu_runs: int

    @property
    def to_go(self) -> int:
        """Runs not finished yet: pending and running (failed ones wait for ``--retry-failed``)."""
        return self.counts.get("pending", 0) + self.counts.get("running", 0)


def _checkpoint_steps(data: bytes | Path) -> int | None:
    """The ``steps`` of a checkpoint's header (grainsim.checkpoint), reading that member only;
    None for anything that is not a readable checkpoint. numpy parses a member's header with
    Python's tokenizer and ast, which raise many kinds of error on damaged bytes (see
    grainsim.npzfile): any of them means no time to show."""
    try:
        with zipfile.ZipFile(io.BytesIO(data) if isinstance(data, bytes) else data) as archive:
            member = archive.getinfo("header.npy")
            if member.file_size > HEADER_BYTES:
                return None
            with archive.open(member) as stream, quiet_parse():
                header = np.lib.format.read_array(stream, allow_pickle=False)
        steps = json.loads(str(header)).get("steps")
    except Exception:
        return None
    return steps if isinstance(steps, int) and steps >= 0 else None


def _time_per_step(config: dict) -> tuple[float, float] | None:
    """(dt in time units, max_time) of a stored resolved config, as ``grainsim.api.prepare`` sets
    them; None when this grainsim cannot load it."""
    from grainsim.api import time_step
    from grainsim.config import load_config
    from grainsim.errors import UserError
    from grainsim.scenes import scene_models
    from grainsim.timestep import time_unit

    try:
        cfg = load_config(config)
    except (UserError, ValueError, TypeError):
        return None
    dt = time_step(cfg, scene_models(cfg)[0])[0]
    return dt / time_unit(cfg.material, cfg.grains.radius), cfg.run.max_time


def _running(store, directory: Path, row: dict) -> Running:
    point_id = row["point_id"]
    base = Running(point_id, row["label"] or point_id, row["attempts"] or 0, row["started_at"])
    local = directory / "runs" / point_id / "checkpoint.npz"
    if local.is_file():
        steps, written = _checkpoint_steps(local), local.stat().st_mtime
    else:
        written = store.carried_checkpoint_written(point_id)
        data = store.carried_checkpoint(point_id) if written is not None else None
        if data is None:
            return base
        steps = _checkpoint_steps(data)
    timing = _time_per_step(json_column(store.path, row, "config")) if steps is not None else None
    if timing is None:
        return attrs.evolve(base, checkpoint_written=written)
    dt, max_time = timing
    return attrs.evolve(base, checkpoint_written=written, reached=steps * dt, max_time=max_time)


def results_directories(directory: str | Path) -> list[Path]:
    """``directory`` if it holds a results store, else its subdirectories that do (so that
    ``validation`` names every campaign), else ``directory`` (whose status then says it has none)."""
    directory = Path(directory)
    if (directory / "results.sqlite").is_file():
        return [directory]
    inside = sorted(p.parent for p in directory.glob("*/results.sqlite"))
    return inside or [directory]


def sweep_status(directory: str | Path) -> SweepStatus:
    """Where the sweep whose results are in ``directory`` stands."""
    directory = Path(directory)
    with open_store(directory, read_only=True) as store:
        counts = store.counts()
        running = tuple(_running(store, directory, row) for row in store.rows("running"))
        done = store.rows("done")
        name = store.meta("name")
        walls = [row["run_seconds"] for row in done if isinstance(row["run_seconds"], (int, float))]
        cpus = []
        for row in done:
            summary = json.loads(row["summary"]) if row["summary"] else {}
            cpu = summary.get("cpu_seconds") if isinstance(summary, dict) else None
            if isinstance(cpu, (int, float)):
                cpus.append(cpu)
    return SweepStatus(
        directory=directory, name=name, counts=counts, running=running,
        wall_median=statistics.median(walls) if walls else None,
        cpu_median=statistics.median(cpus) if cpus else None, cpu_runs=len(cpus),
    )


def _clock(t: float | None) -> str:
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(t)) if t else "-"


def format_status(status: SweepStatus) -> str:
    """The status as lines of text."""
    c = status.counts
    total = sum(c.values())
    lines = [f"{status.directory} ({f'sweep {status.name}, ' if status.name else ''}{total} points): "
             f"{c.get('done', 0)} done, {c.get('running', 0)} running, {c.get('pending', 0)} pending, "
             f"{c.get('failed', 0)} failed"]
    for r in status.running:
        where = "no checkpoint"
        if r.checkpoint_written is not None:
            where = f"checkpoint written {_clock(r.checkpoint_written)}"
            if r.reached is not None:
                where += f" at {r.reached:,.0f} of {r.max_time:,.0f} T_n ({100 * r.reached / r.max_time:.0f} %)"
        lines.append(f"  running {r.point_id} {r.label}: started {_clock(r.started_at)}, attempt {r.attempts}, {where}")
    if status.wall_median is not None:
        line = f"finished runs: median {status.wall_median / 60:.1f} min of wall time"
        if status.cpu_median is not None:
            line += f", {status.cpu_median / 60:.1f} min of CPU ({status.cpu_runs} runs kept it)"
        lines.append(line)
    if status.to_go and (status.cpu_median or status.wall_median):
        per_run, kind = (status.cpu_median, "CPU") if status.cpu_median else (status.wall_median, "wall")
        lines.append(f"to go: {status.to_go} runs, about {status.to_go * per_run / 3600:.1f} core-hours at the "
                     f"median {kind} time (one core a run; the running ones counted whole)")
    return "\n".join(lines)
