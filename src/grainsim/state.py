"""The arrays a simulation advances: grains, contacts, neighbour list."""

from __future__ import annotations

import attrs
import numpy as np

CONTACT_ARRAYS = ("ci", "cj", "cmodel", "cptr", "cstate")


@attrs.define(eq=False)
class State:
    """Everything the kernel reads and writes, as contiguous numpy arrays.

    Contacts occupy rows ``0 .. n_contacts - 1`` of the contact arrays; the
    rest is spare capacity. ``counts`` holds [contacts, listed pairs, steps].
    """

    pos: np.ndarray
    vel: np.ndarray
    frc: np.ndarray
    phi: np.ndarray
    rot: np.ndarray
    """(cos phi, sin phi) per grain, turned with phi at every step (see kernel.template.drift)."""
    omega: np.ndarray
    trq: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    inv_mass: np.ndarray
    inv_inertia: np.ndarray
    ci: np.ndarray
    cj: np.ndarray
    cmodel: np.ndarray
    cptr: np.ndarray
    cstate: np.ndarray
    gcont: np.ndarray
    gn: np.ndarray
    nli: np.ndarray
    nlj: np.ndarray
    posref: np.ndarray
    cells: np.ndarray
    """Scratch of the neighbour search: (4, M) int64, M >= 2 N a power of two."""
    counts: np.ndarray

    @classmethod
    def empty(cls, pos, vel, phi, omega, radius, mass, n_slots, contact_capacity=None, grain_contacts=8):
        """A state for grains with no contact yet; capacities grow on demand."""
        n = len(radius)
        cap = contact_capacity or max(16, 4 * n)
        posref = np.full((n, 2), np.inf)  # forces a neighbour-list build at the first step
        mass = np.array(mass, dtype=np.float64).reshape(n)
        inertia = 0.4 * mass * np.asarray(radius, dtype=np.float64) ** 2
        return cls(
            pos=np.array(pos, dtype=np.float64).reshape(n, 2),
            vel=np.array(vel, dtype=np.float64).reshape(n, 2),
            frc=np.zeros((n, 2)),
            phi=np.array(phi, dtype=np.float64).reshape(n),
            rot=np.stack([np.cos(phi), np.sin(phi)], axis=1).reshape(n, 2),
            omega=np.array(omega, dtype=np.float64).reshape(n),
            trq=np.zeros(n),
            radius=np.array(radius, dtype=np.float64).reshape(n),
            mass=mass,
            inertia=inertia,
            inv_mass=1.0 / mass,
            inv_inertia=1.0 / inertia,
            ci=np.zeros(cap, dtype=np.int64),
            cj=np.zeros(cap, dtype=np.int64),
            cmodel=np.zeros(cap, dtype=np.int64),
            cptr=np.zeros((cap, 4)),
            cstate=np.zeros((cap, max(1, n_slots))),
            gcont=np.zeros((n, grain_contacts), dtype=np.int64),
            gn=np.zeros(n, dtype=np.int64),
            nli=np.zeros(max(64, 8 * n), dtype=np.int64),
            nlj=np.zeros(max(64, 8 * n), dtype=np.int64),
            posref=posref,
            cells=np.zeros((4, 1 << max(1, 2 * n - 1).bit_length()), dtype=np.int64),
            counts=np.zeros(3, dtype=np.int64),
        )

    @property
    def n_grains(self) -> int:
        return len(self.radius)

    @property
    def n_contacts(self) -> int:
        return int(self.counts[0])

    @property
    def steps(self) -> int:
        return int(self.counts[2])

    def pairs(self) -> np.ndarray:
        """(M, 2) grain indices of the live contacts."""
        m = self.n_contacts
        return np.stack([self.ci[:m], self.cj[:m]], axis=1)

    def copy(self) -> "State":
        """A deep copy (the snapshot a chunk is rerun from)."""
        return State(**{f.name: getattr(self, f.name).copy() for f in attrs.fields(State)})

    def restore(self, other: "State") -> None:
        """Take over the arrays of ``other`` (a snapshot)."""
        for f in attrs.fields(State):
            setattr(self, f.name, getattr(other, f.name).copy())

    def grow(self, what: str) -> None:
        """Double the capacity named by a kernel status (see kernel.status)."""
        if what == "contacts":
            cap = 2 * len(self.ci)
            for name in CONTACT_ARRAYS:
                old = getattr(self, name)
                new = np.zeros((cap,) + old.shape[1:], dtype=old.dtype)
                new[: len(old)] = old
                setattr(self, name, new)
        elif what == "grain_contacts":
            new = np.zeros((self.n_grains, 2 * self.gcont.shape[1]), dtype=np.int64)
            new[:, : self.gcont.shape[1]] = self.gcont
            self.gcont = new
        elif what == "pairs":
            cap = 2 * len(self.nli)
            for name in ("nli", "nlj"):
                new = np.zeros(cap, dtype=np.int64)
                new[: len(getattr(self, name))] = getattr(self, name)
                setattr(self, name, new)
        else:
            raise ValueError(f"unknown capacity {what!r}")
