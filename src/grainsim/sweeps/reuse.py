"""Runs taken from other sweeps' results stores instead of being run again (``grainsim sweep --reuse DIR``).

A point's id is the hash of its resolved config (docs/sweeps.md, "Point ids"), so a run that
another store holds as done under the same id, with the same config, is this point's run: two
campaigns that share points (the sensitivity study's default points are runs of the BCCA
campaign) run each of them once. The other store is opened read-only and may be written by its
own sweep meanwhile; it is looked at again before each run is handed out, so a point it
finishes during this sweep is taken too. A taken run keeps its summary, times and host, its
attempt is ``adopted`` and its row's ``reused_from`` names the other store's directory
(relative to this one's); its run directory is copied along when the other store has one.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from grainsim.config import load_config
from grainsim.errors import ConfigError, InputError, UsageError
from grainsim.sweeps.driver import run_dir
from grainsim.sweeps.store import Store, json_column, open_store

LEFT_BEHIND = ("checkpoint.npz", ".grainsim.lock")
"""Files of a run directory that belong to the run's life there, not to its result."""


class ReuseSources:
    """The results stores of ``directories``, read-only, to take finished runs from."""

    def __init__(self, out: Path, directories):
        self.out = Path(out)
        self.sources: list[tuple[Path, Store]] = []
        try:
            for directory in map(Path, directories):
                if directory.resolve() == self.out.resolve():
                    raise UsageError(f"--reuse {directory}: is the sweep's own results directory")
                try:
                    self.sources.append((directory, open_store(directory, read_only=True)))
                except InputError as exc:
                    raise InputError(f"--reuse {directory}: {exc}") from None
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        for _, store in self.sources:
            store.close()
        self.sources = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def take(self, store: Store, point) -> bool:
        """Commit ``point`` into ``store`` from the first source that holds its run done; False if none does."""
        wanted = None
        for directory, source in self.sources:
            row = source.done_row(point.point_id)
            if row is None:
                continue
            wanted = wanted or load_config(point.config).digest()
            summary = _result(source.path, row, wanted)
            if summary is None:
                continue
            _copy_run_directory(directory, self.out, point.point_id)
            store.finish(
                point.point_id,
                {"summary": summary, "started": row["started_at"], "finished": row["finished_at"],
                 "seconds": row["run_seconds"], "host": row["host"]},
                adopted=True,
                reused_from=os.path.relpath(directory.resolve(), self.out.resolve()),
            )
            return True
        return False


def _result(store_path: Path, row: dict, digest: str) -> dict | None:
    """The summary of a row that ran the config of ``digest``, else None: a row under the point's
    id with another config, or with JSON grainsim did not write, is a store edited by hand, not
    this run. The row's config is loaded by this grainsim, so a row written before an option
    existed (holding no value for it) is the run at its default (``added_option``)."""
    try:
        if load_config(json_column(store_path, row, "config")).digest() != digest:
            return None
        return json_column(store_path, row, "summary")
    except (ConfigError, InputError):
        return None


def _copy_run_directory(source: Path, out: Path, point_id: str) -> None:
    """The other store's run directory, its files only: a symbolic link (which could name any
    file of the machine) is not followed, and neither are ``LEFT_BEHIND``."""
    origin = run_dir(source, point_id)
    if origin.is_dir() and not origin.is_symlink():
        shutil.copytree(origin, run_dir(out, point_id), dirs_exist_ok=True, ignore=_left_behind)


def _left_behind(directory, names) -> list[str]:
    return [name for name in names if name in LEFT_BEHIND or os.path.islink(os.path.join(directory, name))]
