"""The state a chunk starts from, kept so that a chunk that fails can be rerun or reported.

A chunk that overflows a table (:data:`grainsim.kernel.status.GROWABLE`) leaves the arrays
mid-step: the simulation puts back the chunk's starting state, grows the table and runs the
chunk again, bit-identically; a chunk that fails its guards is reported with the state before
it. :class:`RestartCopy` keeps that starting state at what it costs to hold, not at the size
of the whole state (docs/performance.md, "Large collisions"):

* only what a chunk can change: not the grains' sizes nor the neighbour search's hash table
  (:data:`grainsim.state.SHARED`), nor the force passes' per-step scratch (``cgeom``,
  ``csteady``); of the contact tables and the neighbour list only the live rows (a chunk
  writes a row past the live ones before it reads it);
* in one buffer made once and reused by every chunk (made again only when the copy outgrows
  it), or, for a copy larger than ``spill_bytes``, in an unlinked temporary file: the state
  of a large scene is then held once in memory, not twice.
"""

from __future__ import annotations

import tempfile

import attrs
import numpy as np

from grainsim.kernel.template import N_CONTACTS, N_PAIRS
from grainsim.state import CONTACT_AXIS, SHARED, State

SPILL_BYTES = 16 * 2**20
"""Copies larger than this go to a temporary file (from ~2 x 23 000 grains of a BCCA collision,
~360 bytes per grain). Writing it costs 0.1 % of a chunk of 1000 steps at 2 x 131 072 grains
(docs/performance.md, "Large collisions"); below it the copy stays in memory."""

NOT_KEPT = set(SHARED) | {"cgeom", "csteady"}
"""State fields a chunk never needs back: constant, or rewritten before they are read."""

PAIR_ARRAYS = ("nli", "nlj")
HEADROOM = 1.25
"""The in-memory buffer's room over the copy it is made for, so that a collision whose contacts
grow does not make it again at every chunk."""


def _bytes(array: np.ndarray) -> np.ndarray:
    """A flat uint8 view of a C-contiguous array (writing it writes the array)."""
    return array.reshape(-1).view(np.uint8)


def _saved_bytes(array: np.ndarray) -> np.ndarray:
    """The bytes of an array in C order: a view when it is C-contiguous, else a copy (a state
    made from Fortran-ordered input keeps that order)."""
    return _bytes(np.ascontiguousarray(array))


def _pieces(state: State, ledger_values: np.ndarray, extras: list) -> list[np.ndarray]:
    """Views of everything a chunk may change, ``counts`` first (it sizes the rest)."""
    contacts, pairs = int(state.counts[N_CONTACTS]), int(state.counts[N_PAIRS])
    out = [state.counts]
    for field in attrs.fields(State):
        name = field.name
        if name in NOT_KEPT or name == "counts":
            continue
        array = getattr(state, name)
        if name in PAIR_ARRAYS:
            out.append(array[:pairs])
        elif CONTACT_AXIS.get(name) == 0:
            out.append(array[:contacts])
        elif CONTACT_AXIS.get(name) == 1:
            out += [row[:contacts] for row in array]
        else:
            out.append(array)
    return out + [ledger_values] + list(extras)


class RestartCopy:
    """One simulation's restart copy: :meth:`save` at a chunk's start, :meth:`restore` after
    it failed. ``allocations`` counts the in-memory buffers made, ``spilled`` says whether the
    last copy went to the file."""

    def __init__(self, spill_bytes: int | None = None):
        self.spill_bytes = SPILL_BYTES if spill_bytes is None else int(spill_bytes)
        self._buffer = None
        self._file = None
        self._size = 0
        self._offset = 0
        self.allocations = 0
        self.spilled = False

    def save(self, state: State, ledger_values: np.ndarray, extras: list) -> None:
        """Keep what a chunk starting now may change."""
        pieces = [_saved_bytes(p) for p in _pieces(state, ledger_values, extras)]
        self._size = sum(p.size for p in pieces)
        self.spilled = self._size > self.spill_bytes
        if self.spilled:
            self._buffer = None
            if self._file is None:
                self._file = tempfile.TemporaryFile(prefix="grainsim-restart-")
            self._file.seek(0)
            for piece in pieces:
                self._file.write(piece.data)
            self._file.flush()
            return
        if self._buffer is None or self._buffer.size < self._size:
            self._buffer = np.empty(int(HEADROOM * self._size) + 4096, dtype=np.uint8)
            self.allocations += 1
        offset = 0
        for piece in pieces:
            self._buffer[offset: offset + piece.size] = piece
            offset += piece.size

    def restore(self, state: State, ledger_values: np.ndarray, extras: list) -> None:
        """Put the saved values back into ``state`` (same capacities as when saved; the
        ledger's values and the models' extra arrays in place: the kernel holds views of them)."""
        self._offset = 0
        if self.spilled:
            self._file.seek(0)
        self._read(state.counts)
        for piece in _pieces(state, ledger_values, extras)[1:]:
            self._read(piece)

    def _read(self, array: np.ndarray) -> None:
        """Fill ``array`` with the next saved bytes."""
        contiguous = array.flags.c_contiguous
        piece = _bytes(array) if contiguous else np.empty(array.nbytes, dtype=np.uint8)
        if self.spilled:
            if self._file.readinto(piece) != piece.size:
                raise OSError(f"the restart copy in {self._file.name} was cut short")
        else:
            piece[:] = self._buffer[self._offset: self._offset + piece.size]
        self._offset += piece.size
        if not contiguous:
            array[...] = piece.view(array.dtype).reshape(array.shape)

    def close(self) -> None:
        """Let go of the buffer and the file."""
        self._buffer = None
        if self._file is not None:
            self._file.close()
            self._file = None

