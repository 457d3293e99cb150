"""Simulation: one scene, its specialised kernel, its state and its ledger."""

from __future__ import annotations

import os
import sys

import attrs
import numba
import numpy as np

from grainsim.contact import kernel_models
from grainsim.errors import InputError, SimulationError
from grainsim.kernel import status as st
from grainsim.kernel.codegen import load_kernel
from grainsim.ledger import Ledger
from grainsim.restart import RestartCopy
from grainsim.state import FORCE_BLOCK, GEOMETRY_ROWS, SPHERE, STEADY_ROWS, State

PARALLEL_CONTACTS = 8192
"""Contacts from which a simulation on several threads runs a chunk with the multi-threaded
kernel (below, the serial one: the same numbers, see grainsim.kernel.template). Entering a
parallel region costs ~2 us and a step enters two of them (grain pass, laws and sums;
docs/performance.md, "One run on all cores"); at 8192 contacts the work the threads share is
~100 us a step."""

AUTO_THREADS = 1
"""What ``run.threads: auto`` gives a single run: one thread. On free cores two threads now pay
(docs/performance.md "One run on all cores": 2 x 16384 BCCA, 32 769 contacts, campaigns
paused: 1.62-1.65x the serial kernel in three runs), but not the issue's 1.7x, and with
another job on the two cores they lose (0.82-0.86x at load 7-10: each parallel region waits
for the thread the other job holds), which is this machine's usual state. Raise it to the
cores' number when the 1.7x is met; ``run.threads: 2`` runs them meanwhile (the same numbers)."""


OMP_WAIT_POLICY = "passive"
"""OpenMP's wait policy for the multi-threaded kernel unless the environment sets one (OpenMP reads
it when numba first starts its threads; set before). Measured at 2 x 16384 grains at load
average 12 (docs/performance.md, "One run on all cores"), two threads against one: 0.81x with
``passive`` (idle threads sleep), 0.17-0.23x with OpenMP's default (they spin, and take the CPU
from the working ones when other jobs share the cores); one thread 0.96x and 0.95x of the
serial kernel. numba's ``workqueue`` layer gave 2.1x and 0.68x on two threads in two runs and
0.63-0.76x on one (each region hands the work to a sleeping thread). With GNU OpenMP,
:data:`SPIN_COUNT` decides how long an idle thread spins first."""


SPIN_COUNT = 3000
"""How long an idle thread of the multi-threaded kernel spins before it sleeps (GNU OpenMP's
``GOMP_SPINCOUNT``, numba's OpenMP layer on Linux), set with :data:`OMP_WAIT_POLICY` unless the
environment sets either. Each spin is a poll and a ``pause``: about 0.2 ms for 3000 on the Intel
host by Intel's ~140 cycles for Skylake's ``pause`` (not measured there); on the AMD EPYC (Zen 3)
host a spin takes 24-30 ns, so 3000 spin 73-91 us and 0.2 ms is ~6600 (measured,
``benchmarks/omp_wait.py``; docs/performance.md). A step enters two parallel regions with less
than that between them (17-71 us there), so a thread that waits on free cores is caught
spinning, while one that waits longer (between chunks, on a loaded machine) sleeps as with
``passive``. A sleeping thread costs each region its wake-up: measured on free cores, on the Intel
host two threads 1.65x the serial kernel with 3000, 1.01x with 0 (``passive``), 0.60x with 30000
(one run, disturbed); on the AMD host a region entered 3-5 us after a shorter gap than the
spin, 10-30 us after a longer one, and with other jobs on the cores spinning made entries
slower (3000: ~200 us, 0: 15 us); in turns in one quiet window there, two threads 1.39-1.63x
the serial kernel with 3000 and 1.07-1.47x with 6600 (docs/performance.md)."""


def omp_environment() -> None:
    """Set OpenMP's wait policy and spin count for the multi-threaded kernel (before numba starts
    its threads), unless the environment chose either."""
    if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
        os.environ["GOMP_SPINCOUNT"] = str(SPIN_COUNT)
    os.environ.setdefault("OMP_WAIT_POLICY", OMP_WAIT_POLICY)


def threads_for(setting, auto: int | None = None) -> int:
    """The threads a run takes for ``run.threads = setting``: the number given, or for
    ``auto``, ``auto`` (a sweep worker: 1), by default :data:`AUTO_THREADS`."""
    if setting == "auto":
        return auto or AUTO_THREADS
    return int(setting)


LANES_PER_THREAD = 1
"""Lanes of the multi-threaded kernel's contact pass per thread: each lane a contiguous share of
the contacts, taken by the threads as they come free (grainsim.kernel.template.steady_lanes;
the grain passes take ``NUMBA_NUM_THREADS`` lanes, grainsim.kernel.template.grain_lanes).
Measured in one quiet window, 2 x 16384 grains: 2, 4 and 8 lanes on two threads 1.64x, 1.66x
and 1.65x the serial kernel (docs/performance.md): more lanes buy nothing there."""


@attrs.define(eq=False)
class Scene:
    """Grains, their initial contacts and the contact models in play.

    ``models`` lists (ContactModel, params) pairs; a model's position is its
    id in the kernel. ``touch`` is the id of the model new contacts get
    (unless a claiming model takes them); ``pair_models`` the model id of each
    initial contact in ``pairs``.
    """

    material: object
    models: list
    touch: int
    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    phi: np.ndarray = None
    omega: np.ndarray = None
    pairs: np.ndarray = attrs.field(factory=lambda: np.zeros((0, 2), dtype=np.int64))
    pair_models: np.ndarray = attrs.field(factory=lambda: np.zeros(0, dtype=np.int64))
    reference_radius: float = None
    """The radius R the scene's lengths are quoted in (defaults to the mean radius)."""
    groups: np.ndarray = None
    """Which input aggregate each grain came from (0 for all when there is one)."""
    inertia_factor: float = SPHERE
    """I / (m r^2) of every grain (:data:`grainsim.state.INERTIA_FACTORS`)."""
    body_radius: np.ndarray = None
    """The grains' own radii where contacts see others (``radius``): the shrunk R' of a sintered
    scene with ``sinter.recontact: original``, whose contacts meet at the original radii. The
    moments of inertia and the adhesion of new contacts (:attr:`adhesion_scale`) take these;
    None: ``radius``."""

    @property
    def law_radii(self) -> np.ndarray:
        """Every radius a contact law takes constants from: ``radius`` and :attr:`body_radius`."""
        return self.radius if self.body_radius is None else np.concatenate([self.radius, self.body_radius])

    @property
    def adhesion_scale(self) -> float:
        """R*_adh / R*: the adhesive radius of a new contact over the reduced radius of the radii
        contacts see, the same for every grain (1 unless :attr:`body_radius` is given)."""
        if self.body_radius is None:
            return 1.0
        ratios = np.asarray(self.body_radius) / np.asarray(self.radius)
        if np.ptp(ratios) > 1e-12 * ratios.max():
            raise ValueError("body_radius must be the same multiple of radius for every grain")
        return float(ratios[0])

    def __attrs_post_init__(self):
        n = len(self.radius)
        if self.dimensions == 3:
            # The 3D records of the models (ValueError for a model without a 3D law).
            self.models = [(model.in_dimensions(3), params) for model, params in self.models]
            identity = np.zeros((n, 4))
            identity[:, 0] = 1.0
            self.phi = identity if self.phi is None else self.phi
            self.omega = np.zeros((n, 3)) if self.omega is None else self.omega
        self.phi = np.zeros(n) if self.phi is None else self.phi
        self.omega = np.zeros(n) if self.omega is None else self.omega
        self.groups = np.zeros(n, dtype=np.int64) if self.groups is None else self.groups
        self.reference_radius = float(np.mean(self.radius)) if self.reference_radius is None else self.reference_radius

    @property
    def dimensions(self) -> int:
        """2 or 3, the columns of ``pos``. In 3D ``phi`` holds (N, 4) orientation quaternions
        (w, x, y, z; default: all the identity), ``omega`` (N, 3) angular velocities, and the
        models are their 3D records (:meth:`grainsim.contact.ContactModel.in_dimensions`)."""
        return int(np.shape(self.pos)[1])

    def check_overlaps(self, max_overlap: float) -> None:
        """Refuse grains that overlap by more than ``max_overlap`` (m) in the input.

        A deep overlap would start the run with a huge repulsion: an explosion,
        not a collision. The error names the worst pair.
        """
        from scipy.spatial import cKDTree

        pairs = cKDTree(self.pos).query_pairs(2.0 * float(np.max(self.radius)), output_type="ndarray")
        if len(pairs) == 0:
            return
        dist = np.linalg.norm(self.pos[pairs[:, 0]] - self.pos[pairs[:, 1]], axis=1)
        overlap = self.radius[pairs[:, 0]] + self.radius[pairs[:, 1]] - dist
        worst = int(np.argmax(overlap))
        if overlap[worst] > max_overlap:
            i, j = pairs[worst]
            raise InputError(
                f"grains {i} and {j} overlap by {overlap[worst] / self.reference_radius:.3g} R in the input "
                f"(more than run.max_overlap = {max_overlap / self.reference_radius:.3g} R; "
                f"{int(np.sum(overlap > max_overlap))} pairs in all)"
            )

    def model_id(self, name: str) -> int:
        """Kernel id of the model called ``name``."""
        return [m.name for m, _ in self.models].index(name)


def model_data(scene: Scene, ledger: Ledger) -> tuple[tuple, list]:
    """The kernel's per-model data tuples ``(params, ledger view, elastic view, *extra)``,
    and the extra arrays of each model."""
    packed = [model.pack(params, scene.material, scene) for model, params in scene.models]
    mdata = tuple((vec, books, elastic, *extra) for (vec, extra), (books, elastic) in zip(packed, ledger.views))
    return mdata, [extra for _, extra in packed]


CONTACT_ROOM = 1.5
"""Initial contact capacity over the larger of the scene's initial contacts and its grains. The
tables double when a chunk overflows them (the chunk reruns, bit-identically): 1.5 leaves room
for a collision of two BCCA trees (N - 1 contacts each) to add half as many again, at 37 % of
the memory of the former 4 per grain (docs/performance.md, "Large collisions")."""
PAIRS_PER_GRAIN = 2
"""Initial capacity of the neighbour list (the pairs within the skin that are not contacts) per
grain; it doubles on overflow like the contact tables."""


class Simulation:
    """Advances a scene with velocity Verlet in jitted chunks of steps.

    ``dt`` is the time step (s), ``skin`` the neighbour-list skin (m). ``threads``:
    how many threads a chunk may use. A chunk that starts with at least
    ``parallel_contacts`` contacts runs the multi-threaded kernel (default:
    :data:`PARALLEL_CONTACTS` with more than one thread, never with one; the tests
    lower it to run that kernel on small scenes, on one thread too). ``lanes``: scratch
    blocks of that kernel's contact pass (default :data:`LANES_PER_THREAD` per thread).
    The results are the same bit for bit whichever kernel, thread and lane counts run a chunk.
    """

    def __init__(self, scene: Scene, dt: float, skin: float, profile: bool = False, threads: int = 1,
                 parallel_contacts: int | None = None, lanes: int | None = None):
        if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
            raise ValueError(
                f"threads must lie in 1..{numba.config.NUMBA_NUM_THREADS} (numba's threads here), got {threads}"
            )
        self.scene = scene
        self.dt = float(dt)
        self.skin = float(skin)
        self.profile = profile
        self.threads = int(threads)
        self.dimensions = scene.dimensions
        if self.dimensions == 3:
            parallel_contacts = sys.maxsize  # no multi-threaded 3D kernel yet
        if parallel_contacts is None:
            parallel_contacts = PARALLEL_CONTACTS if threads > 1 else sys.maxsize
        self.parallel_contacts = int(parallel_contacts)
        self.lanes = lanes or LANES_PER_THREAD * self.threads
        self.parallel_steps = 0
        """Steps run by the multi-threaded kernel."""
        self.models = kernel_models(scene.models, scene.touch)
        self.kernel = load_kernel(self.models, scene.touch, profile, dimensions=self.dimensions)
        self._parallel = None
        self._work = None
        self._table = None
        self.ledger = Ledger(self.models)
        self.restart = RestartCopy()
        """The state the current kernel call started from (grainsim.restart)."""
        n_slots = max(len(model.slots) for model in self.models)
        n_grains = len(scene.radius)
        self.state = State.empty(
            scene.pos, scene.vel, scene.phi, scene.omega, scene.radius, scene.mass, n_slots,
            inertia_factor=scene.inertia_factor, inertia_radius=scene.body_radius,
            pair_capacity=max(64, PAIRS_PER_GRAIN * n_grains),
            contact_capacity=int(CONTACT_ROOM * max(len(scene.pairs), n_grains)), dimensions=self.dimensions,
        )
        self.mdata, self.extras = model_data(scene, self.ledger)
        for model, data in zip(self.models, self.mdata):
            if model.time_step_param is not None:
                data[0][model.time_step_param] = self.dt
        pairs = np.ascontiguousarray(scene.pairs, dtype=np.int64).reshape(-1, 2)
        mids = np.ascontiguousarray(scene.pair_models, dtype=np.int64)
        self._retrying(
            lambda s: self.kernel.open_contacts(
                pairs, mids, s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.gcont, s.gn,
                s.counts, self.mdata,
            )
        )
        self._retrying(
            lambda s: self.kernel.compute_forces(
                s.pos, s.rot, s.frc, s.trq, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cpend, s.cgeom,
                s.csteady, s.gcont, s.gn, s.nli, s.nlj, s.posref, s.cells, s.counts, s.clock, self.skin, self.mdata, True,
                *self._contact_table(s),
            )
        )
        self.ledger.start(self.state, self.kernel, self.mdata)

    def snapshot(self, copy: bool = True):
        """Everything the run needs to continue: state, ledger, model arrays. A copy; with
        ``copy=False`` the simulation's own arrays, for a caller that only reads them before
        the next chunk (a checkpoint being written)."""
        extras = [a for extra in self.extras for a in extra]
        if not copy:
            return self.state, self.ledger.values, extras
        return self.state.copy(), self.ledger.values.copy(), [a.copy() for a in extras]

    def restore_snapshot(self, snapshot) -> None:
        """Continue from a :meth:`snapshot` (bit-identical to never having stopped)."""
        state, values, extras = snapshot
        self.state.restore(state)
        # In place: the kernel's data tuples hold views of these arrays.
        np.copyto(self.ledger.values, values)
        for array, saved in zip((a for extra in self.extras for a in extra), extras):
            np.copyto(array, saved)

    def _retrying(self, call):
        """Run a kernel call; when it overflows a table, go back to where it started, enlarge
        the table and start over; when it fails, go back and raise with a copy of that start.
        Where it started is kept in the reused :class:`grainsim.restart.RestartCopy`."""
        live = self.snapshot(copy=False)
        self.restart.save(*live)
        while True:
            result = call(self.state)
            code = result[0] if isinstance(result, tuple) else result
            if code in st.GROWABLE:
                self.restart.restore(*live)
                self.state.grow(st.GROWABLE[code])
                live = self.snapshot(copy=False)
                self.restart.save(*live)
                continue
            if code == st.NON_FINITE:
                message = self._describe_non_finite()
                self.restart.restore(*live)
                raise SimulationError(message, self.snapshot())
            return result

    def _describe_non_finite(self) -> str:
        s = self.state
        spin = np.isfinite(s.omega) if s.omega.ndim == 1 else np.isfinite(s.omega).all(axis=1)
        bad = ~np.isfinite(s.vel).all(axis=1) | ~spin | ~np.isfinite(s.pos).all(axis=1)
        grain = int(np.flatnonzero(bad)[0]) if bad.any() else 0
        return (
            f"non-finite velocity at step {s.steps}, {self.describe_grain(grain)}; the time step {self.dt:.3g} s "
            "may be too large for the stiffest spring, or the input overlaps"
        )

    def describe_grain(self, grain: int) -> str:
        """'grain G (contact K (model, with grain H), ...)' for error messages."""
        s = self.state
        names = [m.name for m in self.models]
        contacts = [
            f"contact {k} ({names[s.cmodel[k]]}, with grain {s.cj[k] if s.ci[k] == grain else s.ci[k]})"
            for k in s.gcont[grain, : s.gn[grain]]
        ]
        return f"grain {grain} ({', '.join(contacts) or 'no contact'})"

    def advance(self, nsteps: int) -> None:
        """Run ``nsteps`` time steps (one jitted chunk)."""
        parallel = self.state.n_contacts >= self.parallel_contacts
        if parallel:
            kernel, cgeom, csteady = self._parallel_kernel()
            numba.set_num_threads(self.threads)

        def chunk(s):
            k, g, sd = (kernel, cgeom, csteady) if parallel else (self.kernel, s.cgeom, s.csteady)
            return k.run_chunk(
                int(nsteps), self.dt, self.skin, s.pos, s.vel, s.frc, s.phi, s.rot, s.omega, s.trq, s.radius,
                s.inv_mass, s.inv_inertia, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cpend, g, sd, s.gcont,
                s.gn, s.nli, s.nlj, s.posref, s.cells, s.counts, s.clock, self.mdata,
                *(self._lane_work(s) if parallel else self._contact_table(s)),
            )

        self._retrying(chunk)
        if parallel:
            self.parallel_steps += int(nsteps)

    def _parallel_kernel(self):
        """The multi-threaded kernel and its scratch (one block per lane), made at first use."""
        if self._parallel is None:
            omp_environment()
            self._parallel = (
                load_kernel(self.models, self.scene.touch, self.profile, parallel=True),
                np.zeros((self.lanes, GEOMETRY_ROWS, FORCE_BLOCK)),
                np.zeros((self.lanes, STEADY_ROWS, FORCE_BLOCK)),
            )
        return self._parallel

    def _contact_table(self, s) -> tuple:
        """The 3D kernel's contact table (grainsim.kernel.template3d.body_table), sized to the
        state's contact capacity, kept between chunks (the kernel fills it at each call); () in 2D."""
        if self.dimensions != 3:
            return ()
        if self._table is None or self._table.shape[1] != s.ci.shape[0]:
            self._table = np.zeros((self.kernel.B_ROWS, s.ci.shape[0]))
        return (self._table,)

    def _lane_work(self, s):
        """The multi-threaded kernel's per-contact results (``cforce``) and per-lane lists
        (``lwork``: the lanes' counts, each grain's lowest contact row, and how many rows that
        accounts for), sized to the state's capacities (which grow), kept between chunks. The
        rows are found again at each chunk's first step (-1): the state may have been restored."""
        rows = self._parallel[0].F_ROWS
        work = self._work
        if work is None or work[0].shape[0] != s.ci.shape[0] or work[1].shape[0] != self.lanes + s.n_grains + 2:
            work = self._work = (np.zeros((s.ci.shape[0], rows)), np.zeros(self.lanes + s.n_grains + 2, np.int64))
        work[1][-2] = -1
        return work

    @property
    def time(self) -> float:
        """Simulated time since the start (s)."""
        return self.state.steps * self.dt

    def books(self) -> dict:
        """The energy account now (see :meth:`grainsim.ledger.Ledger.books`)."""
        books = self.ledger.books(self.state, self.kernel, self.mdata)
        books["balance_error"] = self.ledger.balance_error(books)
        return books

    def contact_models(self) -> np.ndarray:
        """Model id of each live contact."""
        return self.state.cmodel[: self.state.n_contacts].copy()
