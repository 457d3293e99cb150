"""The results store of a sweep: SQLite at OUT/results.sqlite (schema in docs/sweeps.md).

Only the sweep's parent process writes it, one transaction per event (a
run submitted, a run finished or failed), in WAL mode with synchronous=FULL:
a ``kill -9`` at any moment leaves every committed row intact, and a row is
committed before the parent looks at the next result.

Tables
------
``meta``      key/value: schema version (2: times in T_n), sweep name and file, axis keys.
``runs``      one row per point: fixed columns (below), one column per axis
              key (named by the dotted key, e.g. ``"sinter.beta"``) and one
              per scalar summary field (flattened with dots, e.g.
              ``"energy_fractions.rolling_friction"``), added as they appear;
              ``reused_from`` for a run taken from another store (``--reuse``).
``attempts``  one row per start of a run: when, where, how it ended.
``checkpoints`` the last checkpoint of each run in progress (``--checkpoint-every``),
              zlib-compressed, gone once the run ends: a store copied to another
              machine (or committed, as the validation campaigns are) resumes its
              runs in progress from there, without their run directories.

A store is data: it is opened with ``trusted_schema`` off, and an existing
file must pass SQLite's ``quick_check`` and hold grainsim's tables and no
triggers or views (which could make reads do something else); otherwise it
is refused with an :class:`grainsim.errors.InputError` naming it. JSON
columns are decoded by :func:`json_column`, which names the store and the
row when one is not what grainsim wrote.
"""

from __future__ import annotations

import json
import socket
import sqlite3
import time
import zlib
from pathlib import Path
from typing import Any, Iterable

from grainsim.errors import InputError

SCHEMA_VERSION = 2
"""2: times in T_n (``meta.time_unit``); stores of schema 1 hold times in t_c and are refused."""
STATUSES = ("pending", "running", "done", "failed")
ATTEMPT_STATUSES = ("running", "done", "failed", "interrupted", "adopted")

FIXED_COLUMNS = (
    "point_id", "idx", "label", "params", "config", "status", "attempts", "started_at", "finished_at",
    "run_seconds", "host", "error", "summary",
)

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS runs (
    point_id    TEXT PRIMARY KEY,
    idx         INTEGER,
    label       TEXT,
    params      TEXT NOT NULL,
    config      TEXT NOT NULL,
    status      TEXT NOT NULL DEFAULT 'pending' CHECK (status IN ('pending', 'running', 'done', 'failed')),
    attempts    INTEGER NOT NULL DEFAULT 0,
    started_at  REAL,
    finished_at REAL,
    run_seconds REAL,
    host        TEXT,
    error       TEXT,
    summary     TEXT
);
CREATE TABLE IF NOT EXISTS attempts (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    point_id    TEXT NOT NULL REFERENCES runs(point_id),
    attempt     INTEGER NOT NULL,
    started_at  REAL NOT NULL,
    finished_at REAL,
    status      TEXT NOT NULL CHECK (status IN ('running', 'done', 'failed', 'interrupted', 'adopted')),
    host        TEXT,
    pid         INTEGER,
    error       TEXT
);
CREATE INDEX IF NOT EXISTS attempts_point ON attempts(point_id);
CREATE TABLE IF NOT EXISTS checkpoints (
    point_id    TEXT PRIMARY KEY REFERENCES runs(point_id),
    written     REAL NOT NULL,
    data        BLOB NOT NULL
);
"""

REUSED_COLUMN = "reused_from"
"""The column of a run taken from another store (``grainsim sweep --reuse``): that store's
directory, relative to this store's."""

CARRIED_BYTES = 32 * 2**20
"""The largest checkpoint file a store carries, and the most a carried copy may expand to: a
BCCA collision of ~2 x 23 000 grains (a checkpoint of 2 x 1024 grains is 1.5 MB, 0.4 MB
compressed). A larger one stays in its run directory only: a store is committed and copied."""


def quote(name: str) -> str:
    """An SQL identifier for any column name (dots and all)."""
    return '"' + name.replace('"', '""') + '"'


def flatten(summary: dict, prefix: str = "") -> dict[str, Any]:
    """Scalar fields of a (nested) summary, keys joined with dots; lists are left out."""
    out: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        elif value is None or isinstance(value, (bool, int, float, str)):
            out[name] = value
    return out


def _cell(value: Any) -> Any:
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, sort_keys=True)
    return value


class Store:
    """The SQLite results store of one sweep directory."""

    def __init__(self, path: str | Path, read_only: bool = False):
        """Open (or create) the store at ``path``; ``read_only`` opens an existing one for reading
        only, as another sweep's store that may be written meanwhile (``--reuse``)."""
        self.path = Path(path)
        if not read_only:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        existed = self.path.exists()
        if existed and not self.path.is_file():
            raise InputError(f"{self.path}: is not a file; expected a results store")
        if read_only and not existed:
            raise InputError(f"{self.path}: no such file; expected a results store")
        try:
            if read_only:
                self.conn = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True,
                                            isolation_level=None, timeout=30.0)
            else:
                self.conn = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
        except sqlite3.Error as exc:
            raise InputError(f"{self.path}: cannot open it ({exc}); expected a results store") from None
        try:
            self.conn.row_factory = sqlite3.Row
            self.conn.execute("PRAGMA trusted_schema=OFF")
            if existed:
                self._check_existing()
            if not read_only:
                self.conn.execute("PRAGMA journal_mode=WAL")
                self.conn.execute("PRAGMA synchronous=FULL")
                self.conn.executescript(_SCHEMA)
            self._columns = self._table_columns()
            version = self.meta("schema_version")
            if version is None:
                self.set_meta(schema_version=SCHEMA_VERSION)
            elif version == "1":
                raise InputError(
                    f"{self.path}: results store schema 1 holds times in Wada's t_c; this grainsim reads and writes "
                    f"times in T_n (6.31 t_c) and does not mix them: run the sweep again into a new directory"
                )
            elif version != str(SCHEMA_VERSION):
                raise InputError(f"{self.path}: results store schema {version!r}, this grainsim reads {SCHEMA_VERSION}")
        except sqlite3.DatabaseError as exc:
            self.conn.close()
            raise InputError(f"{self.path}: not a grainsim results store ({exc})") from None
        except InputError:
            self.conn.close()
            raise

    def _check_existing(self) -> None:
        """Refuse a file grainsim did not write (see the module docstring)."""
        check = self.conn.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            raise InputError(f"{self.path}: the results store is damaged (SQLite quick_check: {check})")
        kinds = {row["name"]: row["type"] for row in self.conn.execute("SELECT name, type FROM sqlite_master")}
        extra = sorted(name for name, kind in kinds.items() if kind in ("trigger", "view"))
        if extra:
            raise InputError(f"{self.path}: holds triggers or views ({', '.join(extra)}), which grainsim never writes; "
                             "expected a results store written by grainsim sweep")
        if kinds and not {"meta", "runs", "attempts"} <= set(kinds):
            raise InputError(f"{self.path}: holds tables {sorted(kinds)}; expected a results store written by grainsim sweep")

    # -------------------------------------------------------------- plumbing

    def close(self) -> None:
        self.conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def _table_columns(self) -> set[str]:
        return {row["name"] for row in self.conn.execute("PRAGMA table_info(runs)")}

    def _transaction(self):
        store = self

        class _Tx:
            def __enter__(self):
                store.conn.execute("BEGIN IMMEDIATE")
                return store.conn

            def __exit__(self, kind, exc, tb):
                if kind is None:
                    store.conn.execute("COMMIT")
                else:
                    store.conn.execute("ROLLBACK")
                    store._columns = store._table_columns()
                return False

        return _Tx()

    def _ensure_columns(self, names: Iterable[str]) -> None:
        for name in names:
            if name not in self._columns:
                self.conn.execute(f"ALTER TABLE runs ADD COLUMN {quote(name)}")
                self._columns.add(name)

    def meta(self, key: str) -> str | None:
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else row["value"]

    def set_meta(self, **values) -> None:
        with self._transaction() as conn:
            for key, value in values.items():
                conn.execute("INSERT OR REPLACE INTO meta(key, value) VALUES (?, ?)", (key, _cell(value)))

    # -------------------------------------------------------------- points

    def register(self, points, axis_keys: list[str]) -> None:
        """Insert the sweep's points (pending) if new; refresh index, label and axis columns."""
        with self._transaction() as conn:
            self._ensure_columns(axis_keys)
            for p in points:
                conn.execute(
                    "INSERT OR IGNORE INTO runs(point_id, idx, label, params, config, status) VALUES (?, ?, ?, ?, ?, 'pending')",
                    (p.point_id, p.index, p.label, json.dumps(p.params, sort_keys=True), json.dumps(p.config, sort_keys=True)),
                )
                columns = {k: _cell(p.params.get(k)) for k in axis_keys if k in p.params}
                sets = ", ".join(f"{quote(k)} = ?" for k in columns)
                conn.execute(
                    f"UPDATE runs SET idx = ?, label = ?, params = ?{', ' + sets if sets else ''} WHERE point_id = ?",
                    (p.index, p.label, json.dumps(p.params, sort_keys=True), *columns.values(), p.point_id),
                )

    def status(self, point_id: str) -> str | None:
        row = self.conn.execute("SELECT status FROM runs WHERE point_id = ?", (point_id,)).fetchone()
        return None if row is None else row["status"]

    def statuses(self) -> dict[str, str]:
        return {row["point_id"]: row["status"] for row in self.conn.execute("SELECT point_id, status FROM runs")}

    def stale_running(self) -> list[str]:
        """Points left 'running' by a sweep that did not end (killed): nobody runs them now."""
        return [row["point_id"] for row in self.conn.execute("SELECT point_id FROM runs WHERE status = 'running'")]

    def release(self, point_id: str, note: str) -> None:
        """A run that will not finish (its sweep or worker died): back to pending, attempt interrupted."""
        now = time.time()
        with self._transaction() as conn:
            conn.execute(
                "UPDATE attempts SET status = 'interrupted', finished_at = ?, error = ? "
                "WHERE point_id = ? AND status = 'running'",
                (now, note, point_id),
            )
            conn.execute("UPDATE runs SET status = 'pending' WHERE point_id = ? AND status = 'running'", (point_id,))

    def start(self, point_id: str, host: str | None = None) -> None:
        """The parent hands the run to a worker: status running, a new attempt row."""
        now = time.time()
        with self._transaction() as conn:
            (attempt,) = conn.execute("SELECT attempts FROM runs WHERE point_id = ?", (point_id,)).fetchone()
            conn.execute(
                "UPDATE runs SET status = 'running', attempts = ?, started_at = ?, error = NULL WHERE point_id = ?",
                (attempt + 1, now, point_id),
            )
            conn.execute(
                "INSERT INTO attempts(point_id, attempt, started_at, status, host) VALUES (?, ?, ?, 'running', ?)",
                (point_id, attempt + 1, now, host),
            )

    def finish(self, point_id: str, outcome: dict, adopted: bool = False, reused_from: str | None = None) -> None:
        """Commit a finished run: summary, its columns, times; the attempt done (or adopted).

        ``reused_from`` (with ``adopted``): the run is another store's, whose directory this
        names (column ``reused_from``)."""
        summary = outcome["summary"]
        flat = flatten(summary)
        reserved = set(FIXED_COLUMNS) | {REUSED_COLUMN}
        axis = set(json.loads(self.conn.execute("SELECT params FROM runs WHERE point_id = ?", (point_id,)).fetchone()[0]))
        columns = {}
        for key, value in flat.items():
            if key in axis:
                continue  # the axis column holds the value the point set
            columns[f"summary.{key}" if key in reserved else key] = value
        if reused_from is not None:
            columns[REUSED_COLUMN] = reused_from
        now = time.time()
        with self._transaction() as conn:
            self._ensure_columns(columns)
            if adopted:
                (attempt,) = conn.execute("SELECT attempts FROM runs WHERE point_id = ?", (point_id,)).fetchone()
                updated = conn.execute(
                    "UPDATE attempts SET status = 'adopted', finished_at = ?, pid = ?, host = ? "
                    "WHERE id = (SELECT MAX(id) FROM attempts WHERE point_id = ?)",
                    (outcome.get("finished", now), outcome.get("pid"), outcome.get("host"), point_id),
                ).rowcount
                if not updated:
                    conn.execute(
                        "INSERT INTO attempts(point_id, attempt, started_at, finished_at, status, host, pid) "
                        "VALUES (?, ?, ?, ?, 'adopted', ?, ?)",
                        (point_id, attempt + 1, outcome.get("started", now), outcome.get("finished", now),
                         outcome.get("host"), outcome.get("pid")),
                    )
                    conn.execute("UPDATE runs SET attempts = attempts + 1 WHERE point_id = ?", (point_id,))
            else:
                conn.execute(
                    "UPDATE attempts SET status = 'done', finished_at = ?, pid = ?, host = ? "
                    "WHERE id = (SELECT MAX(id) FROM attempts WHERE point_id = ? AND status = 'running')",
                    (outcome.get("finished", now), outcome.get("pid"), outcome.get("host"), point_id),
                )
            sets = ", ".join(f"{quote(k)} = ?" for k in columns)
            conn.execute(
                "UPDATE runs SET status = 'done', error = NULL, finished_at = ?, run_seconds = ?, host = ?, "
                f"started_at = COALESCE(?, started_at), summary = ?{', ' + sets if sets else ''} WHERE point_id = ?",
                (
                    outcome.get("finished", now), outcome.get("seconds"), outcome.get("host"),
                    outcome.get("started"), json.dumps(summary, sort_keys=True), *columns.values(), point_id,
                ),
            )
            conn.execute("DELETE FROM checkpoints WHERE point_id = ?", (point_id,))

    def fail(self, point_id: str, error: str, outcome: dict | None = None) -> None:
        outcome = outcome or {}
        now = time.time()
        with self._transaction() as conn:
            conn.execute(
                "UPDATE attempts SET status = 'failed', finished_at = ?, error = ?, pid = ?, host = COALESCE(?, host) "
                "WHERE id = (SELECT MAX(id) FROM attempts WHERE point_id = ? AND status = 'running')",
                (now, error, outcome.get("pid"), outcome.get("host"), point_id),
            )
            conn.execute(
                "UPDATE runs SET status = 'failed', error = ?, finished_at = ?, run_seconds = ?, host = ? WHERE point_id = ?",
                (error, now, outcome.get("seconds"), outcome.get("host"), point_id),
            )
            conn.execute("DELETE FROM checkpoints WHERE point_id = ?", (point_id,))

    # -------------------------------------------------------------- checkpoints carried

    def keep_checkpoint(self, point_id: str, written: float, data: bytes) -> None:
        """Hold a copy of a running run's checkpoint file (its bytes and modification time),
        in place of the one before."""
        with self._transaction() as conn:
            conn.execute(
                "INSERT OR REPLACE INTO checkpoints(point_id, written, data) VALUES (?, ?, ?)",
                (point_id, written, zlib.compress(data, 6)),
            )

    def carried_checkpoint_written(self, point_id: str) -> float | None:
        """When the checkpoint the store holds for ``point_id`` was written (Unix time), or None."""
        row = self.conn.execute("SELECT written FROM checkpoints WHERE point_id = ?", (point_id,)).fetchone()
        return None if row is None or not isinstance(row["written"], (int, float)) else float(row["written"])

    def carried_checkpoint(self, point_id: str) -> bytes | None:
        """The checkpoint file the store holds for ``point_id``, or None (none, or a copy that
        is not what :meth:`keep_checkpoint` wrote: the run then starts again, as from a damaged
        file in its directory)."""
        row = self.conn.execute("SELECT data FROM checkpoints WHERE point_id = ?", (point_id,)).fetchone()
        if row is None or not isinstance(row["data"], bytes):
            return None
        inflate = zlib.decompressobj()
        try:
            data = inflate.decompress(row["data"], CARRIED_BYTES)
        except zlib.error:
            return None
        return None if inflate.unconsumed_tail or not inflate.eof else data

    # -------------------------------------------------------------- reading

    def done_row(self, point_id: str) -> dict | None:
        """The row of ``point_id`` if its run is done, else None."""
        row = self.conn.execute("SELECT * FROM runs WHERE point_id = ? AND status = 'done'", (point_id,)).fetchone()
        return None if row is None else dict(row)

    def rows(self, status: str | None = None) -> list[dict]:
        query = "SELECT * FROM runs" + (" WHERE status = ?" if status else "") + " ORDER BY idx, point_id"
        return [dict(row) for row in self.conn.execute(query, (status,) if status else ())]

    def attempts(self, point_id: str | None = None) -> list[dict]:
        query = "SELECT * FROM attempts" + (" WHERE point_id = ?" if point_id else "") + " ORDER BY id"
        return [dict(row) for row in self.conn.execute(query, (point_id,) if point_id else ())]

    def columns(self) -> list[str]:
        return [row["name"] for row in self.conn.execute("PRAGMA table_info(runs)")]

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(STATUSES, 0)
        for row in self.conn.execute("SELECT status, COUNT(*) AS n FROM runs GROUP BY status"):
            out[row["status"]] = row["n"]
        return out


def open_store(directory: str | Path, must_exist: bool = False, read_only: bool = False) -> Store:
    given = Path(directory)
    if given.is_file():
        # A user who sees results.sqlite passes it: name the folder the commands take.
        hint = f"pass its folder, {given.parent}" if given.name == "results.sqlite" else "expected a sweep's folder"
        raise InputError(f"{directory} is a file: {hint}")
    path = Path(directory) / "results.sqlite"
    if (must_exist or read_only) and not path.is_file():
        raise InputError(f"no sweep results in {directory} (no results.sqlite)")
    return Store(path, read_only=read_only)


def json_column(store_path, row: dict, column: str, kind: type = dict):
    """The JSON in ``row[column]`` decoded, which must be a ``kind``; InputError naming the store and row."""
    try:
        value = json.loads(row[column])
    except (TypeError, ValueError, RecursionError):
        value = None
    if not isinstance(value, kind):
        raise InputError(f"{store_path}: row {row.get('point_id')!r}: column {column!r} is not a JSON {kind.__name__}")
    return value


def hostname() -> str:
    return socket.gethostname()
