"""2D results are bit for bit those of the commit before the 3D work (issue 15's promise).

The digests below were computed on that commit (cac3a7a) by this file's own
functions: the generated 2D kernel source of two scenes (a JKR pair; a sintered
collision with the rough contact: every 2D model, the on-break and claim
blocks), and the final state and books of three short runs. A change to the 2D
kernel, its laws, the scenes' placement or the ledger that moves one bit fails
here. Regenerate them only for a change that is meant to alter 2D numbers.

The kernel-source digests were re-derived for issue 14 item 4 (the multi-threaded
kernel's new passes and the generated call blocks of ``compute_forces`` changed the
template's text), again when the re-listing of a broken contact's pair became a helper
shared with the 3D template, and again when the grain passes became loops over lanes of
views (the serial kernel one lane: the same operations in the same order) and the
multi-threaded contact pass scattered per lane, and again when a block of the steady pass
with many contacts due a rolling cut came to run ``steady_force`` alone (``ROLLING``), and
again when the grain lanes' loops became ordinary jitted functions (no longer inlined) and
the multi-threaded kernel's owners, clocks and zeroing were added (the serial kernel: the
same operations in the same order), and again when the multi-threaded kernel's lanes came to
be taken from a counter (the serial kernel: its import line and docstrings only), and again
when the steady pass came to index contacts unsigned and to take the distances in a loop of
their own, and the sums to test ``handled`` once (the same operations in the same order), and
again when the steady pass's gathers came to index flat views of ``pos``, ``rot`` and ``cptr``
(the same loads), and the steady loops to store the new steady slot, which the sums stored
(the same stores); the run digests were kept: the serial kernel's numbers did not move (checked on the AMD EPYC host,
``znver3``, which RUNS_CPUS names).
"""

import hashlib

import llvmlite.binding
import numpy as np
import pytest

from grainsim.config import load_config
from grainsim.contact import kernel_models
from grainsim.kernel.codegen import kernel_source
from grainsim.scenes import SCENES, scene_models
from grainsim.simulation import Simulation

CONFIGS = {
    "pair": {"scene": "pair", "pair": {"velocity": 5.0, "offset": 0.3, "bonded": False, "separation": 2.05}},
    "collision": {
        "scene": "collision", "collision": {"velocity": 20.0, "aggregates": [{"generator": "bcca", "grains": 16}]},
        "sinter": {"beta": 0.5}, "contacts": {"models": {"rough": {}}},
    },
}

KERNELS = {"pair": "c121e187ff0526ce562f7ad5389abe20", "collision": "7e6d46603b174577b33f85d8ed9cf18a"}
RUNS = {
    "hexagon": "8d24db5e0601277dc5d7d267298a4dda",
    "pair": "c1fbb0c126c69042e0044b94f19be9df",
    "collision": "9ef4d4017a5111948c1ad6f100cc28bb",
}
RUNS_CPUS = ("skylake-avx512", "znver3")
"""The CPUs the run digests were made on: numba compiles for the host, and another instruction
set may round differently (a kernel source digest holds everywhere, a run digest only where it
was checked). Made on skylake-avx512; on znver3 (AMD Zen 3: AVX2 and FMA, no AVX-512) cac3a7a
and 9cafd67 both give these same three digests."""


def digest(sim) -> str:
    """SHA-256 (first 32 hex digits) of the grains, the contacts' pointers and state, and the books."""
    s = sim.state
    h = hashlib.sha256()
    for a in (s.pos, s.vel, s.omega, s.rot, s.phi, s.cptr[: s.n_contacts], s.cstate[:, : s.n_contacts],
              sim.ledger.values):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:32]


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_2d_kernel_source_unchanged(name):
    config = load_config(CONFIGS[name])
    models, touch, _ = scene_models(config)
    source = kernel_source(kernel_models(models, touch), touch)
    assert hashlib.sha256(source.encode()).hexdigest()[:32] == KERNELS[name]


@pytest.mark.parametrize("name", sorted(RUNS))
def test_2d_runs_unchanged(name, hexagon):
    """3000 steps of seven grains with cuts and breaks (the conservation tests' hexagon), 2000 of
    a pair that collides off-centre, 2000 of a sintered 2 x 16 BCCA collision with rough contacts."""
    cpu = llvmlite.binding.get_host_cpu_name()
    if cpu not in RUNS_CPUS:
        pytest.skip(f"the run digests were checked on {', '.join(RUNS_CPUS)}, not on this {cpu}")
    if name == "hexagon":
        sim = Simulation(hexagon(speed=3.0, spin=3e8, seed=3), 2e-12, 0.2e-7)
        sim.advance(3000)
    else:
        sim = Simulation(SCENES[CONFIGS[name]["scene"]].build(load_config(CONFIGS[name])), 1e-12, 0.2e-7)
        sim.advance(2000)
    assert digest(sim) == RUNS[name]
