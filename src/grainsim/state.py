"""The arrays a simulation advances: grains, contacts, neighbour list."""

from __future__ import annotations

import attrs
import numpy as np

from grainsim.kernel.clock import LAST

INERTIA_FACTORS = {"sphere": 0.4, "disk": 0.5}
"""I / (m R^2) of a grain by its shape: a sphere (SPEC section 1, the default) or a disk
(the moment a 2D grain would have; config ``grains.inertia``)."""

SPHERE = INERTIA_FACTORS["sphere"]

SCRATCH = ("cgeom", "csteady", "clock")
"""Fields whose contents never outlive a step (``clock``: profiling kernels only): a resumed
run takes fresh ones, whatever rows the checkpoint's build gave them (grainsim.checkpoint)."""

SHARED = ("radius", "mass", "inertia", "inv_mass", "inv_inertia", "cells")
"""Fields a snapshot shares with the state instead of copying them (104 bytes per grain): the
grains' sizes, which nothing writes after a state is made, and the neighbour search's hash
table, which every build rewrites in full before it reads it (grainsim.kernel.neighbours)."""


def spin_squares(omega: np.ndarray) -> np.ndarray:
    """|omega|^2 per grain from (N,) 2D or (N, 3) 3D angular velocities."""
    return omega**2 if omega.ndim == 1 else np.sum(omega**2, axis=1)


def _copied(name: str, array: np.ndarray) -> np.ndarray:
    return array if name in SHARED else array.copy()


CONTACT_AXIS = {"ci": 0, "cj": 0, "cmodel": 0, "cptr": 0, "cpend": 0, "cstate": 1}
"""The contact arrays and the axis along which each holds the contacts."""

FORCE_BLOCK = 8 * 63
"""Contacts per block of the force passes (see grainsim.kernel.template.contact_forces):
its scratch rows fit the L1/L2 caches and sit 4032 bytes apart, not 4096."""

GEOMETRY_ROWS = 10
"""Rows of ``cgeom``: dist, ncx, ncy, n1x, n1y, n2x, n2y, ri, rj, and a row that scenes with
several contact models use as int64 scratch: the columns of one model's contacts
(grainsim.kernel.template.model_columns)."""

STEADY_ROWS = 11
"""Rows of ``csteady``: fn, ft, m1, m2, handled (0.0: no, 1.0: yes, 2.0: yes, with a spring
cut), the steady slot's value, the energy the cut dissipated, the world pointers n1, n2
after the cut."""


UNIT_QUATERNION = 1e-9
"""How far from 1 the squared length of a 3D state's quaternion read back from a file may be:
grainsim keeps them within a few roundings (1e-16)."""


def padded_capacity(n: int) -> int:
    """A contact capacity of at least n that is 8 times an odd number.

    The slot-major tables then have rows 64 x odd bytes apart, never a
    multiple of 4 KB: rows a multiple of 4 KB apart share the L1 cache's
    sets, and the force loop's 26 row streams evicted each other (measured:
    4.4 against 6.6 ns per contact for the steady JKR pass at 8192 contacts).
    """
    return 8 * (2 * ((max(n, 1) + 15) // 16) + 1)


@attrs.define(eq=False)
class State:
    """Everything the kernel reads and writes, as contiguous numpy arrays.

    Contacts occupy rows ``0 .. n_contacts - 1`` of the contact arrays; the
    rest is spare capacity. ``counts`` holds [contacts, listed pairs, steps].
    """

    pos: np.ndarray
    """(N, D) grain centres, D = 2 or 3 (the scene's ``dimensions``); ``vel``, ``frc`` alike."""
    vel: np.ndarray
    frc: np.ndarray
    phi: np.ndarray
    """2D: the grains' angles; 3D: zeros, unused (the orientation is ``rot``)."""
    rot: np.ndarray
    """2D: (cos phi, sin phi) per grain, turned with phi at every step (see kernel.template.drift);
    3D: the unit quaternion (w, x, y, z) turning body-frame vectors into world-frame ones."""
    omega: np.ndarray
    """2D: (N,) angular velocities; 3D: (N, 3), world frame. ``trq`` alike."""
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
    """Body-frame contact pointers: 2D (C, 4) n1, n2; 3D (C, 12) n1, n2, t1, t2 (twisting pointers)."""
    cstate: np.ndarray
    """Contact state, slot-major (slots, capacity): ``cstate[slot, k]``."""
    cpend: np.ndarray
    """Scratch of the force loop: the contacts its steady pass left to the full law."""
    cgeom: np.ndarray
    """Scratch of the force loop: a block of contacts' geometry (see GEOMETRY_ROWS)."""
    csteady: np.ndarray
    """Scratch of the force loop: a block of contacts' steady-force results (see STEADY_ROWS)."""
    gcont: np.ndarray
    gn: np.ndarray
    nli: np.ndarray
    nlj: np.ndarray
    posref: np.ndarray
    cells: np.ndarray
    """Scratch of the neighbour search: (4, M) int64, M >= 2 N a power of two."""
    counts: np.ndarray
    clock: np.ndarray = attrs.field(factory=lambda: np.zeros(LAST + 1, dtype=np.int64))
    """Cycles per phase, written by profiling kernels only (see grainsim.kernel.clock)."""

    @classmethod
    def empty(cls, pos, vel, phi, omega, radius, mass, n_slots, contact_capacity=None, grain_contacts=8,
              inertia_factor=SPHERE, pair_capacity=None, dimensions=2, inertia_radius=None):
        """A state for grains with no contact yet; capacities grow on demand (defaults:
        4 contacts and 8 listed pairs per grain).

        Moments of inertia: ``inertia_factor`` m r^2 with r the grains' radii as given
        (the shrunk R' in a sintered scene), or ``inertia_radius`` where contacts see other
        radii; see :data:`INERTIA_FACTORS`. In 3D (``dimensions``
        3) ``phi`` are (N, 4) orientation quaternions (w, x, y, z), normalised here, and
        ``omega`` (N, 3) angular velocities.
        """
        if dimensions == 3:
            return cls._empty3(pos, vel, phi, omega, radius, mass, n_slots, contact_capacity, grain_contacts,
                               inertia_factor, pair_capacity, inertia_radius)
        n = len(radius)
        cap = padded_capacity(contact_capacity or 4 * n)
        posref = np.full((n, 2), np.inf)  # forces a neighbour-list build at the first step
        mass = np.array(mass, dtype=np.float64).reshape(n)
        inertia = inertia_factor * mass * np.asarray(radius if inertia_radius is None else inertia_radius,
                                                      dtype=np.float64) ** 2
        return cls(
            pos=np.array(pos, dtype=np.float64, order="C").reshape(n, 2),
            vel=np.array(vel, dtype=np.float64, order="C").reshape(n, 2),
            frc=np.zeros((n, 2)),
            phi=np.array(phi, dtype=np.float64, order="C").reshape(n),
            rot=np.stack([np.cos(phi), np.sin(phi)], axis=1).reshape(n, 2),
            omega=np.array(omega, dtype=np.float64, order="C").reshape(n),
            trq=np.zeros(n),
            radius=np.array(radius, dtype=np.float64, order="C").reshape(n),
            mass=mass,
            inertia=inertia,
            inv_mass=1.0 / mass,
            inv_inertia=1.0 / inertia,
            ci=np.zeros(cap, dtype=np.int64),
            cj=np.zeros(cap, dtype=np.int64),
            cmodel=np.zeros(cap, dtype=np.int64),
            cptr=np.zeros((cap, 4)),
            cstate=np.zeros((max(1, n_slots), cap)),
            cpend=np.zeros(cap, dtype=np.int64),
            cgeom=np.zeros((GEOMETRY_ROWS, FORCE_BLOCK)),
            csteady=np.zeros((STEADY_ROWS, FORCE_BLOCK)),
            gcont=np.zeros((n, grain_contacts), dtype=np.int64),
            gn=np.zeros(n, dtype=np.int64),
            nli=np.zeros(pair_capacity or max(64, 8 * n), dtype=np.int64),
            nlj=np.zeros(pair_capacity or max(64, 8 * n), dtype=np.int64),
            posref=posref,
            cells=np.zeros((4, 1 << max(1, 2 * n - 1).bit_length()), dtype=np.int64),
            counts=np.zeros(3, dtype=np.int64),
        )

    @classmethod
    def _empty3(cls, pos, vel, quat, omega, radius, mass, n_slots, contact_capacity, grain_contacts,
                inertia_factor, pair_capacity, inertia_radius):
        """:meth:`empty` in 3D: the same arrays with three columns, quaternions in ``rot``."""
        n = len(radius)
        state = cls.empty(np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n), np.zeros(n), radius, mass, n_slots,
                          contact_capacity, grain_contacts, inertia_factor, pair_capacity,
                          inertia_radius=inertia_radius)
        quat = np.array(quat, dtype=np.float64, order="C").reshape(n, 4)
        state.pos = np.array(pos, dtype=np.float64, order="C").reshape(n, 3)
        state.vel = np.array(vel, dtype=np.float64, order="C").reshape(n, 3)
        state.frc = np.zeros((n, 3))
        state.rot = quat / np.linalg.norm(quat, axis=1)[:, None]
        state.omega = np.array(omega, dtype=np.float64, order="C").reshape(n, 3)
        state.trq = np.zeros((n, 3))
        state.posref = np.full((n, 3), np.inf)
        state.cptr = np.zeros((len(state.ci), 12))
        state.cells = np.zeros((5, state.cells.shape[1]), dtype=np.int64)
        return state

    @property
    def dimensions(self) -> int:
        """2 or 3: the columns of ``pos``."""
        return self.pos.shape[1]

    def spin_squares(self) -> np.ndarray:
        """Per grain |omega|^2 ((rad/s)^2), in 2D and 3D."""
        return spin_squares(self.omega)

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
        """A copy (:meth:`grainsim.simulation.Simulation.snapshot`): every array the kernel reads
        copied, the grains' sizes and the hash table's scratch (:data:`SHARED`) shared."""
        return State(**{f.name: _copied(f.name, getattr(self, f.name)) for f in attrs.fields(State)})

    def restore(self, other: "State") -> None:
        """Take over the arrays of ``other`` (a snapshot)."""
        for f in attrs.fields(State):
            setattr(self, f.name, _copied(f.name, getattr(other, f.name)))

    def problems(self, n_models: int, n_slots: int, dimensions: int = 2) -> list[str]:
        """What makes this state unsafe for the kernel, which does not check bounds: arrays of the
        wrong shape or type, indices out of range, non-finite grains; [] when there is nothing.
        Used on states read back from a file (:mod:`grainsim.checkpoint`), for a scene of
        ``dimensions``."""
        n, cap = self.n_grains, len(self.ci)
        lists, width = len(self.nli), self.gcont.shape[1] if self.gcont.ndim == 2 else 0
        expected = {
            **dict.fromkeys(("pos", "vel", "frc", "rot", "posref"), (n, 2)),
            **dict.fromkeys(("phi", "omega", "trq", "radius", "mass", "inertia", "inv_mass", "inv_inertia", "gn"), (n,)),
            **dict.fromkeys(("ci", "cj", "cmodel", "cpend"), (cap,)),
            "cptr": (cap, 4), "cstate": (n_slots, cap), "cgeom": (GEOMETRY_ROWS, FORCE_BLOCK),
            "csteady": (STEADY_ROWS, FORCE_BLOCK), "gcont": (n, width), "nli": (lists,), "nlj": (lists,),
            "counts": (3,), "cells": (4, self.cells.shape[-1]),
        }
        if dimensions == 3:
            expected.update({**dict.fromkeys(("pos", "vel", "frc", "posref", "omega", "trq"), (n, 3)),
                             "rot": (n, 4), "cptr": (cap, 12), "cells": (5, self.cells.shape[-1])})
        integer = {"ci", "cj", "cmodel", "cpend", "gcont", "gn", "nli", "nlj", "cells", "counts"}
        out = []
        for name, shape in expected.items():
            array = getattr(self, name)
            dtype = np.int64 if name in integer else np.float64
            if not isinstance(array, np.ndarray) or array.dtype != dtype or array.shape != shape:
                got = f"{array.dtype} {array.shape}" if isinstance(array, np.ndarray) else type(array).__name__
                out.append(f"{name} must be {np.dtype(dtype)} of shape {shape}, got {got}")
        if out:
            return out
        cells = self.cells.shape[1]
        if cells < 2 * n or cells & (cells - 1) or width < 1 or lists < 1 or n < 1:
            out.append(f"capacities out of range (cells {cells}, contacts per grain {width}, pair list {lists})")
        contacts, pairs, steps = (int(v) for v in self.counts)
        if not (0 <= contacts <= cap and 0 <= pairs <= lists and steps >= 0):
            return out + [f"counts {self.counts.tolist()} do not fit capacities {cap} (contacts), {lists} (pairs)"]
        checks = {
            "contact grains (ci, cj)": (np.concatenate([self.ci[:contacts], self.cj[:contacts]]), n),
            "contact models (cmodel)": (self.cmodel[:contacts], n_models),
            "contacts per grain (gn)": (self.gn, width + 1),
            "listed pairs (nli, nlj)": (np.concatenate([self.nli[:pairs], self.nlj[:pairs]]), n),
            "pending contacts (cpend)": (self.cpend, cap),
        }
        if not out and np.all((self.gn >= 0) & (self.gn <= width)):
            listed = self.gcont[np.arange(width)[None, :] < self.gn[:, None]]
            checks["per-grain contact lists (gcont)"] = (listed, contacts)
        for what, (values, bound) in checks.items():
            if values.size and (values.min() < 0 or values.max() >= bound):
                out.append(f"{what} out of range 0..{bound - 1}")
        moving = np.concatenate([a.ravel() for a in (self.pos, self.vel, self.phi, self.omega, self.rot)])
        if not np.all(np.isfinite(moving)):
            out.append("non-finite grain positions, velocities or angles")
        elif dimensions == 3 and not np.all(np.abs(np.sum(self.rot * self.rot, axis=1) - 1.0) <= UNIT_QUATERNION):
            # The grain pass renormalises by one Newton step (vectors3.turned), which is exact only
            # for quaternions unit to rounding, as grainsim writes them.
            out.append(f"orientation quaternions (rot) not of unit length (to {UNIT_QUATERNION:g})")
        sizes = np.concatenate([self.radius, self.mass, self.inertia])
        if not np.all(np.isfinite(sizes) & (sizes > 0)):
            out.append("grain radii, masses or inertias not finite and positive")
        return out

    def grow(self, what: str) -> None:
        """Double the capacity named by a kernel status (see kernel.status)."""
        if what == "contacts":
            cap = padded_capacity(2 * len(self.ci))
            for name, axis in CONTACT_AXIS.items():
                old = getattr(self, name)
                shape = list(old.shape)
                shape[axis] = cap
                new = np.zeros(shape, dtype=old.dtype)
                new[(slice(None),) * axis + (slice(0, old.shape[axis]),)] = old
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
