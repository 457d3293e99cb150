"""The validation campaigns: one sweep store per directory ``RESULTS/<name>/results.sqlite``.

A store is read as it is, finished or not: every row (pending, running, done,
failed) is an :class:`Entry`, so a table can say "n of N runs done"; only
``done`` rows carry a summary and a :class:`~grainsim.sweeps.figures.Run`.
Before it is read, each store's write-ahead log is folded into the main file
(:func:`flush_wal`), so the ``results.sqlite`` that gets committed holds every
finished run even while the sweep that writes it goes on.
"""

from __future__ import annotations

import math
import sqlite3
from pathlib import Path
from typing import Iterable

import attrs

from grainsim.sweeps.figures import Run, row_facts
from grainsim.sweeps.spec import canonical_json
from grainsim.sweeps.store import REUSED_COLUMN, Store, json_column, open_store


@attrs.frozen
class WalFlush:
    """What ``PRAGMA wal_checkpoint(TRUNCATE)`` did to one store."""

    path: Path
    wal: bool
    """Whether the store is in WAL mode (a sweep's store is)."""
    busy: bool
    """True when a reader or writer kept the checkpoint from finishing (the main file then
    lacks the last transactions; run the report again)."""
    log_bytes: int
    """Size of the write-ahead log before the flush."""

    def describe(self) -> str:
        if not self.wal:
            return "no write-ahead log"
        if self.busy:
            return "write-ahead log NOT fully flushed (the store was busy: run the report again)"
        return f"write-ahead log flushed ({self.log_bytes / 1024:.0f} kB)"


def flush_wal(path: str | Path) -> WalFlush:
    """Copy the write-ahead log of the results store ``path`` into the store's file and
    truncate the log.

    Safe while a sweep writes the store: the checkpoint waits (up to the store's 30 s busy
    timeout) for the writer's transaction to end, and copies committed transactions only.
    The store is opened as :class:`grainsim.sweeps.store.Store` does (checked first).
    """
    with Store(path) as store:
        return _checkpoint(store)


def _checkpoint(store: Store) -> WalFlush:
    log = Path(f"{store.path}-wal")
    size = log.stat().st_size if log.exists() else 0
    busy, frames, _ = store.conn.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()
    return WalFlush(store.path, frames != -1, bool(busy), size)


@attrs.frozen
class Entry:
    """One row of a campaign store."""

    campaign: str
    point_id: str
    idx: int
    status: str
    params: dict
    """Axis key -> value (the point's place in its sweep)."""
    config: dict
    """The resolved config."""
    facts: dict
    """:func:`grainsim.sweeps.figures.run_facts` of the config."""
    summary: dict | None
    """summary.json of a done run; None otherwise."""
    seconds: float | None
    """What the run cost: its ``cpu_seconds`` where its summary has them, else ``run_seconds``
    (its wall time in its worker, an upper bound when workers shared cores)."""
    cpu_seconds: float | None = None
    """The run's ``cpu_seconds`` alone (None where its summary has none)."""
    reused: bool = False
    """The run was taken from another campaign's store (``grainsim sweep --reuse``): it cost
    this campaign nothing."""

    @property
    def done(self) -> bool:
        return self.status == "done" and self.summary is not None

    @property
    def seed(self):
        return self.config.get("seed")

    @property
    def point(self) -> str:
        """The point this run belongs to: its axis values but the seed."""
        return canonical_json({k: v for k, v in self.params.items() if k != "seed"})

    @property
    def run(self) -> Run:
        if not self.done:
            raise ValueError(f"{self.campaign}: run {self.point_id} is {self.status}, not done")
        return Run(self.facts, self.summary, self.config)


@attrs.frozen
class Campaign:
    name: str
    directory: Path
    entries: tuple[Entry, ...]
    flush: WalFlush

    def counts(self) -> dict[str, int]:
        out = {"done": 0, "running": 0, "pending": 0, "failed": 0}
        for e in self.entries:
            out[e.status] = out.get(e.status, 0) + 1
        return out


def _entry(campaign: str, row: dict, store_path: Path) -> Entry:
    config = json_column(store_path, row, "config")
    done = row["status"] == "done" and row["summary"] is not None
    summary = json_column(store_path, row, "summary") if done else None
    return Entry(
        campaign=campaign, point_id=row["point_id"], idx=row["idx"] if row["idx"] is not None else -1,
        status=row["status"], params=json_column(store_path, row, "params"), config=config,
        facts=row_facts(store_path, row, config), summary=summary,
        seconds=(summary or {}).get("cpu_seconds") or row["run_seconds"],
        cpu_seconds=(summary or {}).get("cpu_seconds"),
        reused=row.get(REUSED_COLUMN) is not None,
    )


def load_campaign(directory: str | Path) -> Campaign:
    """Flush the WAL of ``directory/results.sqlite``, then read all its rows."""
    directory = Path(directory)
    with open_store(directory, must_exist=True) as store:
        flush = _checkpoint(store)
        rows = store.rows()
    return Campaign(directory.name, directory, tuple(_entry(directory.name, r, store.path) for r in rows), flush)


def find_campaigns(results: str | Path) -> tuple[list[Campaign], list[str]]:
    """Every campaign under ``results`` (sorted by name), and a note for each store that
    could not be read (another schema, not SQLite): those are left out, not fatal."""
    results = Path(results)
    campaigns, problems = [], []
    for path in sorted(results.glob("*/results.sqlite")):
        try:
            campaigns.append(load_campaign(path.parent))
        except (ValueError, sqlite3.DatabaseError) as exc:
            problems.append(f"{path.parent.name}: not read ({exc})")
    return campaigns, problems


def entries_of(campaigns: Iterable[Campaign], *prefixes: str) -> list[Entry]:
    """The entries of the campaigns whose name starts with one of ``prefixes``."""
    return [e for c in campaigns if c.name.startswith(prefixes) for e in c.entries]


def same(value, wanted) -> bool:
    """Equality of facts, floats to a relative 1e-9."""
    if isinstance(value, (int, float)) and isinstance(wanted, (int, float)):
        return math.isclose(float(value), float(wanted), rel_tol=1e-9, abs_tol=1e-300)
    return value == wanted


def having(facts: dict, **wanted) -> bool:
    """Whether ``facts`` match: each keyword a value, or a tuple of allowed values."""
    for key, allowed in wanted.items():
        allowed = allowed if isinstance(allowed, tuple) else (allowed,)
        if not any(same(facts.get(key), a) for a in allowed):
            return False
    return True


def select(entries: Iterable[Entry], **wanted) -> list[Entry]:
    return [e for e in entries if having(e.facts, **wanted)]


def done_runs(entries: Iterable[Entry]) -> list[Run]:
    return [e.run for e in entries if e.done]


def runs_done(entries) -> str:
    """'n of N runs done' for a selection of entries."""
    entries = list(entries)
    return f"{sum(e.done for e in entries)} of {len(entries)} runs done"
