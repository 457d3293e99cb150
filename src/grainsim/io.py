"""Result files, written atomically: a crash never leaves a half-written one."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from grainsim.errors import OutputError, path_problem


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp creates files readable by the owner only; output files should get
# the permissions an ordinary open() would give them. The umask is read once,
# at import, because reading it means briefly changing it.
_NEW_FILE_MODE = 0o666 & ~_read_umask()


PARTIAL_SUFFIX = ".part"
"""How :func:`atomic_output` names its temporary files: ``.NAME.<random>`` plus this."""


def is_partial(name: str) -> bool:
    """Whether a file name is one of :func:`atomic_output`'s temporary files (a killed writer's leftover)."""
    return name.startswith(".") and name.endswith(PARTIAL_SUFFIX) and name.count(".") >= 3


def check_output_path(path: str | os.PathLike) -> None:
    """Refuse up front a file path that :func:`atomic_output` could not write (a directory, a file
    where a folder of the path should be, a folder that cannot be written), before the work whose
    result it is to hold."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise OutputError(f"{path}: is a directory; expected a file path to write")
    folder = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(folder):
        folder = os.path.dirname(folder)
    if not os.path.isdir(folder):
        raise OutputError(f"{path}: {folder} is not a directory; expected a file path in a writable directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: cannot write in {folder}; expected a file path in a writable directory")


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """Open a temporary file next to ``path`` for binary writing; on a clean exit
    it replaces ``path`` (os.replace is atomic within one file system), on an
    exception it is removed and ``path`` is left as it was."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    check_output_path(path)
    try:
        os.makedirs(directory, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=directory, prefix=f".{os.path.basename(path)}.", suffix=PARTIAL_SUFFIX)
    except OSError as exc:
        raise OutputError(path_problem(path, exc, "a file path in a writable directory")) from None
    try:
        with os.fdopen(handle, "wb") as stream:
            os.chmod(temporary, _NEW_FILE_MODE)
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(temporary)
        raise


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path) as stream:
        stream.write(text.encode())
    return Path(path)


def write_json(path: str | Path, data) -> Path:
    """JSON with sorted keys, written atomically."""
    return atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")
