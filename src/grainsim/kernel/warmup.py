"""Compile part of a new kernel in a helper process, on another core.

With empty caches a run's start is mostly numba compiling the kernel, one
function after the other. When a scene's kernel is new, :func:`start`
launches ``python -m grainsim.kernel.warmup`` with the scene's models: on a
two-grain scene it compiles the functions a run reaches last (the callees
of the contact passes, the energy books, the grain passes) into the shared
disk cache, while the run builds its grains and compiles the rest; the run
then loads those functions from the cache. Nothing
waits for the helper: whichever process reaches a function first compiles
it (numba writes its cache files atomically). Off on one core, or with
``GRAINSIM_NO_WARMUP=1``.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import numpy as np

from grainsim.contact import kernel_models
from grainsim.kernel.codegen import kernel_path, load_kernel
from grainsim.ledger import Ledger
from grainsim.simulation import Scene, model_data
from grainsim.state import State


def start(models, touch: int, material, radius: float) -> subprocess.Popen | None:
    """Launch the helper for this kernel unless one was launched before (or cannot help).

    The marker is created before the launch, exclusively: runs that start
    together (a sweep's workers) launch one helper between them.
    """
    if (os.cpu_count() or 1) < 2 or os.environ.get("GRAINSIM_NO_WARMUP"):
        return None
    try:
        kernel_path(kernel_models(models, touch), touch).with_suffix(".warm").open("x").close()
    except FileExistsError:
        return None
    helper = subprocess.Popen(
        [sys.executable, "-m", "grainsim.kernel.warmup"],
        stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    helper.stdin.write(pickle.dumps((models, touch, material, radius)))
    helper.stdin.close()
    return helper


def compile_after_contacts(models, touch: int, material, radius: float) -> None:
    """Call, on a two-grain scene, the kernel functions a run reaches last when it compiles:
    the callees of the contact passes, the energy books, the grain passes.

    The argument types are those the run passes (int64 contact numbers, but
    uint64 in ``store_pointers``, which the sums reach with the steady pass's
    unsigned ones; uint64 grain indices, float64 scalars, C-contiguous arrays),
    or the run would find no cache entry for its signatures.
    """
    scene = Scene(
        material=material, models=models, touch=touch, pos=np.array([[0.0, 0.0], [4.0 * radius, 0.0]]),
        vel=np.zeros((2, 2)), radius=np.full(2, radius), mass=np.ones(2),
    )
    records = kernel_models(models, touch)
    kernel = load_kernel(records, touch)
    mdata, _ = model_data(scene, Ledger(records))
    s = State.empty(scene.pos, scene.vel, scene.phi, scene.omega, scene.radius, scene.mass,
                    max(len(m.slots) for m in records))
    k, g = np.int64(0), np.uint64(0)
    kernel.steady_forces(mdata, s.cmodel, s.cstate, s.cgeom, s.csteady, k, k, k)
    kernel.contact_geometry(s.pos, s.rot, s.cptr, k, g, g)
    kernel.add_to_grains(s.frc, s.trq, g, g, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    kernel.turn_pointers(s.cptr, k, 0.0, 0.0)
    kernel.store_pointers(s.rot, s.cptr, g, g, g, 1.0, 0.0, 1.0, 0.0)
    kernel.steady_book(mdata, k, 0.0)
    kernel.full_laws(s.pos, s.rot, s.frc, s.trq, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cpend, s.gcont,
                     s.gn, s.nli, s.nlj, s.counts, s.clock, mdata, k)
    kernel.remove_contact(k, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.gcont, s.gn, s.counts)
    kernel.elastic_energies(s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.counts, mdata)
    posf, velf, frcf, rotf, reff = (a.reshape(-1) for a in (s.pos, s.vel, s.frc, s.rot, s.posref))
    grains = (posf, velf, frcf, s.phi, rotf, s.omega, s.trq, s.inv_mass, s.inv_inertia, reff)
    kernel.kick_drift(1e-12, 1.0, *grains)
    kernel.kick_kick_drift(1e-12, 1.0, *grains)
    kernel.kick(1e-12, velf, frcf, s.omega, s.trq, s.inv_mass, s.inv_inertia)
    kernel.turn_fast(1e-12, rotf, s.omega)


def main() -> None:
    models, touch, material, radius = pickle.loads(sys.stdin.buffer.read())
    compile_after_contacts(models, touch, material, radius)


if __name__ == "__main__":
    main()
