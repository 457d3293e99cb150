"""The resumable sweep loop, shared by the local pool and the Dask back end.

Resume rules (docs/sweeps.md):

* a point whose row is ``done`` is skipped;
* a ``failed`` point is run again only with ``retry_failed``;
* a point left ``running`` (its sweep was killed) was never committed as
  finished: its attempt is marked ``interrupted`` and the point runs again,
  unless its run directory holds a ``summary.json`` (the run finished but the
  sweep died before committing it): then that result is *adopted*, not
  recomputed. The same holds for a run lost with its worker process.

With checkpoints (local workers) the loop copies each running run's
``checkpoint.npz`` into the store whenever the file changes, and writes it
back into a run directory that has none before the run starts again: a
store copied without its run directories resumes them all the same.

Only this loop writes the store; each event is its own transaction. At most
``backend.capacity()`` runs are handed out at a time, so a row marked
``running`` is one that a worker really has.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections import deque
from pathlib import Path
from typing import Protocol

import attrs

from grainsim.checkpoint import CHECKPOINT
from grainsim.io import atomic_write_text, atomic_output
from grainsim.outdir import RESOLVED, ensure_directory, locked
from grainsim.sweeps.spec import SweepSpec
from grainsim.sweeps.store import CARRIED_BYTES, Store, hostname, open_store
from grainsim.sweeps.worker import START_LOG

MAX_LOST = 3
"""A point whose worker process died this many times (in one sweep) is marked failed."""
POLL_SECONDS = 0.1
CARRY_SECONDS = 5.0
"""How often the loop looks for new checkpoints of its running runs (a stat per run)."""


class LostRun(Exception):
    """The process that had a run died (or the cluster dropped it); the run may be retried."""


class Backend(Protocol):
    name: str

    def capacity(self) -> int: ...

    def submit(self, task: dict): ...

    def done(self, handle) -> bool: ...

    def outcome(self, handle) -> dict:
        """The worker's result dict; raises LostRun when the run was lost with its process."""

    def recover(self) -> None:
        """Called after lost runs (the local pool restarts its processes)."""

    def close(self, cancel: bool = False) -> None: ...


@attrs.define
class SweepReport:
    total: int = 0
    skipped_done: int = 0
    skipped_failed: int = 0
    adopted: int = 0
    reused: int = 0
    """Runs taken from other stores (``--reuse``)."""
    done: int = 0
    failed: int = 0
    lost: int = 0
    seconds: float = 0.0
    failures: list = attrs.field(factory=list)
    """(label, first line of the error) of the runs that failed in this sweep."""

    @property
    def ok(self) -> bool:
        return self.failed == 0 and self.skipped_failed == 0


def run_dir(out: Path, point_id: str) -> Path:
    return Path(out) / "runs" / point_id


def sweep_lock(out: Path):
    """One sweep at a time per results directory (released by the OS even on kill -9; see grainsim.outdir)."""
    return locked(ensure_directory(out, "a sweep results directory"), ".sweep.lock", "sweep")


def adopt(store: Store, out: Path, point_id: str) -> bool:
    """Commit a finished but uncommitted run from its directory's summary.json."""
    path = run_dir(out, point_id) / "summary.json"
    if not path.is_file():
        return False
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError, RecursionError):
        return False
    if not isinstance(summary, dict):
        return False
    finished = path.stat().st_mtime
    store.finish(
        point_id,
        {"summary": summary, "finished": finished, "seconds": summary.get("wall_seconds"), "host": hostname()},
        adopted=True,
    )
    return True


def _write_files(out: Path, point_id: str, files: dict) -> None:
    """Files a remote worker sent back; summary.json last (its presence means the run is complete)."""
    directory = run_dir(out, point_id)
    directory.mkdir(parents=True, exist_ok=True)
    for name in sorted(files, key=lambda n: n == "summary.json"):
        target = directory / name
        if name == START_LOG:
            with open(target, "ab") as log:
                log.write(files[name])
            continue
        with atomic_output(target) as stream:
            stream.write(files[name])


class CheckpointCarrier:
    """The store's copies of its running runs' checkpoints (see the module docstring)."""

    def __init__(self, store: Store, out: Path):
        self.store, self.out = store, out
        self.copied: dict[str, int] = {}
        self.next_look = 0.0

    def restore(self, point) -> None:
        """Put the store's copy into the run directory of ``point`` if it has no checkpoint."""
        directory = run_dir(self.out, point.point_id)
        if (directory / CHECKPOINT).exists():
            return
        data = self.store.carried_checkpoint(point.point_id)
        if data is None:
            return
        from grainsim.config import load_config

        directory.mkdir(parents=True, exist_ok=True)
        atomic_write_text(directory / RESOLVED, load_config(point.config).to_yaml())
        with atomic_output(directory / CHECKPOINT) as stream:
            stream.write(data)

    def look(self, point_ids) -> None:
        """Copy the checkpoints written since the last look (at most every CARRY_SECONDS)."""
        now = time.monotonic()
        if now < self.next_look:
            return
        self.next_look = now + CARRY_SECONDS
        for point_id in point_ids:
            path = run_dir(self.out, point_id) / CHECKPOINT
            try:
                stat = path.stat()
                if self.copied.get(point_id) == stat.st_mtime_ns or stat.st_size > CARRIED_BYTES:
                    continue
                # Checkpoints are replaced by a rename: an open file is one whole checkpoint.
                data = path.read_bytes()
            except OSError:
                continue
            self.store.keep_checkpoint(point_id, stat.st_mtime, data)
            self.copied[point_id] = stat.st_mtime_ns


def _first_line(text: str) -> str:
    return (text or "").strip().splitlines()[0] if text and text.strip() else ""


class _Display:
    """The rich progress display: done, failed, running, ETA."""

    def __init__(self, enabled: bool, total: int, name: str, console=None):
        self.enabled = enabled and total > 0
        self.progress = None
        if self.enabled:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.progress = Progress(
                TextColumn(f"[bold]{name}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("[green]done {task.fields[done]}[/] [red]failed {task.fields[failed]}[/] "
                           "[yellow]running {task.fields[running]}[/]"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=console or Console(stderr=True),
            )
            self.task = self.progress.add_task(name, total=total, done=0, failed=0, running=0)

    def __enter__(self):
        if self.progress is not None:
            self.progress.__enter__()
        return self

    def update(self, done: int, failed: int, running: int) -> None:
        if self.progress is not None:
            self.progress.update(self.task, completed=done + failed, done=done, failed=failed, running=running)

    def __exit__(self, *exc):
        if self.progress is not None:
            self.progress.__exit__(*exc)
        return False


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    make_backend,
    retry_failed: bool = False,
    progress: bool = True,
    console=None,
    checkpoint_every: float | None = None,
    reuse=(),
) -> SweepReport:
    """Run every point of ``spec`` that is not done yet; results in ``out``.

    ``make_backend()`` returns a :class:`Backend`; it is called only when
    something is left to run. ``reuse``: results directories of other sweeps
    whose finished runs of this sweep's points are taken instead of run again
    (:mod:`grainsim.sweeps.reuse`). Returns a :class:`SweepReport`.
    """
    t0 = time.perf_counter()
    out = Path(out)
    report = SweepReport(total=len(spec.points))
    with sweep_lock(out), open_store(out) as store, _reuse_sources(out, reuse) as sources:
        # Relative to the results directory: a committed store names no path of the machine it ran on.
        store.set_meta(
            name=spec.name, sweep_file=os.path.relpath(spec.path.resolve(), out.resolve()),
            base=os.path.relpath(spec.base, out.resolve()), mode=spec.mode, axis_keys=spec.axis_keys,
        )
        atomic_write_text(out / "sweep.yaml", spec.path.read_text())
        store.register(spec.points, spec.axis_keys)
        for point_id in store.stale_running():
            if adopt(store, out, point_id):
                report.adopted += 1
            else:
                store.release(point_id, "the sweep that ran it ended before it finished")
        statuses = store.statuses()
        todo = []
        for p in spec.points:
            state = statuses[p.point_id]
            if state == "done":
                report.skipped_done += 1
            elif state == "failed" and not retry_failed:
                report.skipped_failed += 1
            elif adopt(store, out, p.point_id):
                report.adopted += 1
            elif sources is not None and sources.take(store, p):
                report.reused += 1
            else:
                todo.append(p)
        if todo:
            _loop(store, out, todo, make_backend, report, progress, console, spec.name, checkpoint_every, sources)
    report.seconds = time.perf_counter() - t0
    return report


def _reuse_sources(out: Path, directories):
    if not directories:
        return contextlib.nullcontext()
    from grainsim.sweeps.reuse import ReuseSources

    return ReuseSources(out, directories)


def _loop(store, out, todo, make_backend, report, progress, console, name, checkpoint_every=None, sources=None) -> None:
    queue = deque(todo)
    inflight: dict = {}
    lost_count: dict[str, int] = {}
    backend = make_backend()
    local = backend.name == "local"
    host = hostname() if local else None
    carrier = CheckpointCarrier(store, out) if local and checkpoint_every is not None else None
    try:
        with _Display(progress, len(todo), name, console) as display:
            while queue or inflight:
                while queue and len(inflight) < backend.capacity():
                    point = queue.popleft()
                    if sources is not None and sources.take(store, point):
                        report.reused += 1  # finished meanwhile by the other store's sweep
                        continue
                    if carrier is not None:
                        carrier.restore(point)
                    store.start(point.point_id, host)
                    task = {"point_id": point.point_id, "config": point.config}
                    if local:
                        task["out"] = str(run_dir(out, point.point_id))
                        task["checkpoint_every"] = checkpoint_every
                    else:
                        task["return_files"] = True
                    inflight[backend.submit(task)] = point
                display.update(report.done, report.failed, len(inflight))
                finished = [h for h in inflight if backend.done(h)]
                if not finished:
                    if carrier is not None:
                        carrier.look([point.point_id for point in inflight.values()])
                    time.sleep(POLL_SECONDS)
                    continue
                lost_any = False
                for handle in finished:
                    point = inflight.pop(handle)
                    try:
                        result = backend.outcome(handle)
                    except LostRun as exc:
                        lost_any = True
                        report.lost += 1
                        if adopt(store, out, point.point_id):
                            report.adopted += 1
                            continue
                        lost_count[point.point_id] = lost_count.get(point.point_id, 0) + 1
                        if lost_count[point.point_id] >= MAX_LOST:
                            message = f"the worker process died {MAX_LOST} times while running it: {exc}"
                            store.fail(point.point_id, message)
                            report.failed += 1
                            report.failures.append((point.label, message))
                        else:
                            store.release(point.point_id, f"lost with its worker: {exc}")
                            queue.appendleft(point)
                        continue
                    if "error" in result:
                        store.fail(point.point_id, result["error"], result)
                        report.failed += 1
                        report.failures.append((point.label, _first_line(result["error"])))
                    else:
                        if result.get("files"):
                            _write_files(out, point.point_id, result["files"])
                        store.finish(point.point_id, result)
                        report.done += 1
                if lost_any:
                    backend.recover()
                display.update(report.done, report.failed, len(inflight))
    except BaseException:
        for point in inflight.values():
            store.release(point.point_id, "the sweep was interrupted")
        backend.close(cancel=True)
        raise
    backend.close()
