"""Reading ``.npz`` archives that may come from elsewhere: plain arrays only, sizes checked first.

:func:`read_npz` is how grainsim reads every archive back (aggregate files,
checkpoints). Before any array is allocated it checks that the file is a
zip archive of ``.npy`` members, that no member holds Python objects (those
are pickles: loading them could run code, so they are refused, never
loaded), that each member's header declares exactly the bytes the member
holds, and that the whole fits in the memory at hand. Arrays are then read
with ``allow_pickle=False``; zip's CRC catches a flipped byte. Every refusal
is a :class:`grainsim.errors.InputError` naming the file and what was
expected.
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
import warnings
import zipfile
import zlib

import numpy as np
from numpy.lib import format as npy

from grainsim.errors import InputError

MAX_MEMBERS = 4096
"""Most arrays in one archive (a checkpoint holds about 40)."""

# What zipfile and zlib raise on a truncated or damaged archive.
_DAMAGED = (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error, NotImplementedError)
# numpy parses a member's header with Python's tokenizer and ast, and its dtype with np.dtype:
# on damaged bytes they raise SyntaxError, tokenize.TokenError, TypeError, ... Reading a member
# therefore treats any Exception as damage (the fuzz tests found these one by one).
_DAMAGED_MEMBER = Exception


def _open(path: str, what: str) -> zipfile.ZipFile:
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file; expected {what}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror}); expected {what}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{path}: is a directory; expected {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path}: is not a regular file; expected {what}")
    try:
        return zipfile.ZipFile(path)
    except PermissionError as exc:
        raise InputError(f"{path}: cannot read it ({exc.strerror}); expected {what}") from None
    except _DAMAGED as exc:
        raise InputError(f"{path}: not an .npz archive ({exc}); expected {what}") from None


@contextlib.contextmanager
def quiet_parse():
    """A context in which numpy's parse of a damaged member header stays silent: the tokenizer
    warns about escape sequences in the bytes (DeprecationWarning, SyntaxWarning) before the
    parse fails, which would print Python warnings about a user's file."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", SyntaxWarning)
        yield


def _header(archive: zipfile.ZipFile, info: zipfile.ZipInfo):
    """(shape, dtype, header length) of a member, read without touching its data."""
    with archive.open(info) as stream, quiet_parse():
        version = npy.read_magic(stream)
        if version == (1, 0):
            shape, _, dtype = npy.read_array_header_1_0(stream)
        elif version in ((2, 0), (3, 0)):
            shape, _, dtype = npy.read_array_header_2_0(stream)
        else:
            raise ValueError(f"unknown .npy version {version}")
        return shape, dtype, stream.tell()


def member_shapes(path: str | os.PathLike, what: str) -> dict[str, tuple[tuple, np.dtype]]:
    """Name -> (shape, dtype) of every member, checked as :func:`read_npz` checks them, no data read."""
    path = os.fspath(path)
    with _open(path, what) as archive:
        return {name: (shape, dtype) for name, (shape, dtype, _) in _checked_members(archive, path, what, None).items()}


def _checked_members(archive, path: str, what: str, max_bytes: int | None) -> dict:
    infos = archive.infolist()
    if len(infos) > MAX_MEMBERS:
        raise InputError(f"{path}: {len(infos)} members, more than the {MAX_MEMBERS} of any grainsim file; expected {what}")
    members, total = {}, 0
    for info in infos:
        if not info.filename.endswith(".npy") or "/" in info.filename:
            raise InputError(f"{path}: member {info.filename!r} is not a .npy array; expected {what}")
        name = info.filename[: -len(".npy")]
        try:
            shape, dtype, header_bytes = _header(archive, info)
        except _DAMAGED_MEMBER as exc:
            raise InputError(f"{path}: member {name!r} is not a readable .npy array ({exc}); expected {what}") from None
        if dtype.hasobject:
            raise InputError(
                f"{path}: member {name!r} holds Python objects (a pickle), which grainsim never loads; expected {what}"
            )
        size = math.prod(shape) * dtype.itemsize
        if size != info.file_size - header_bytes:
            raise InputError(
                f"{path}: member {name!r} declares {size} bytes of data but holds {info.file_size - header_bytes} "
                f"(truncated or damaged); expected {what}"
            )
        total += size
        members[name] = (shape, dtype, header_bytes)
    if max_bytes is not None and total > max_bytes:
        raise InputError(f"{path}: its arrays need {total / 1e9:.3g} GB, more than the {max_bytes / 1e9:.3g} GB "
                         f"of memory available; expected {what}")
    return members


def read_npz(path: str | os.PathLike, what: str, max_bytes: int | None = None) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` archive (see the module docstring); ``what`` says what the file
    should be, for the messages; ``max_bytes`` caps the memory the arrays may take."""
    from grainsim.memory import available_memory

    path = os.fspath(path)
    limit = available_memory() if max_bytes is None else max_bytes
    with _open(path, what) as archive:
        members = _checked_members(archive, path, what, limit)
        out = {}
        for name in members:
            try:
                with archive.open(name + ".npy") as stream:
                    out[name] = npy.read_array(stream, allow_pickle=False)
            except _DAMAGED_MEMBER as exc:
                raise InputError(f"{path}: member {name!r} is damaged ({exc}); expected {what}") from None
        return out
