"""The multi-threaded kernel (``run.threads``, grainsim.kernel.template.contact_forces_lanes):
the same numbers bit for bit as the serial kernel, on one thread or two, with any number of
lanes; small scenes stay on the serial kernel; bad ``run.threads`` values are refused."""

import numba
import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.configtools import ConfigError
from grainsim.simulation import AUTO_THREADS, PARALLEL_CONTACTS, Simulation, threads_for
from grainsim.state import FORCE_BLOCK

TWO = numba.config.NUMBA_NUM_THREADS >= 2
COMPARED = ("pos", "vel", "phi", "rot", "omega", "frc", "trq", "ci", "cj", "cmodel", "cptr", "cstate", "gcont", "gn",
            "nli", "nlj", "counts")


def hard_collision():
    """Two 2 x 512-grain BCCA aggregates at 30 m/s, just after they touch: ~1000 contacts
    (three blocks of the contact pass), spring cuts, breaks and new contacts every chunk."""
    config = grainsim.load_config({
        "seed": 3, "scene": "collision",
        "collision": {"velocity": 30.0, "gap": 0.05, "aggregates": [{"generator": "bcca", "grains": 512}]},
        "contacts": {"touch": "jkr", "models": {"jkr": {"xi_c": 2e-10}}},
    })
    sim, _ = prepare(config)
    groups = sim.scene.groups
    while not np.any(groups[sim.state.pairs()[:, 0]] != groups[sim.state.pairs()[:, 1]]):
        sim.advance(100)
    sim.advance(300)
    return sim


def advanced(start, steps, **options):
    sim = Simulation(start.scene, start.dt, start.skin, **options)
    sim.restore_snapshot(start.snapshot())
    for _ in range(steps // 100):
        sim.advance(100)
    return sim


@pytest.mark.skipif(not TWO, reason="numba runs one thread here")
def test_parallel_kernel_bit_identical_for_1_and_2_threads():
    start = hard_collision()
    assert start.state.n_contacts > 2 * FORCE_BLOCK
    steps = 400
    serial = advanced(start, steps)
    # Lanes 2: several rounds of parallel lanes per step; 1 thread with 3 lanes, 2 threads with 2.
    one = advanced(start, steps, threads=1, parallel_contacts=0, lanes=3)
    two = advanced(start, steps, threads=2, parallel_contacts=0, lanes=2)
    assert serial.parallel_steps == 0 and one.parallel_steps == steps and two.parallel_steps == steps
    books = [sim.ledger.values for sim in (serial, one, two)]
    # The window is a hard one: contacts broke and formed, springs were cut, energy was dissipated.
    assert not np.array_equal(start.state.pairs(), serial.state.pairs())
    assert not np.array_equal(start.ledger.values, books[0])
    for sim in (one, two):
        for name in COMPARED:
            assert np.array_equal(getattr(sim.state, name), getattr(serial.state, name)), name
    assert np.array_equal(books[1], books[0]) and np.array_equal(books[2], books[0])


def test_gather_sums_each_grain_in_ascending_contact_order():
    """The per-grain gather adds a grain's contacts in ascending row order whatever the order
    of its list ``gcont`` (removals leave lists unsorted): the serial kernel's order. Forces
    1e16, 1, -1e16 sum to 0 in that order and to 1 in the reverse one; a contact the steady
    pass left (handled 0) is skipped; a grain that is j subtracts."""
    from grainsim.contact import kernel_models
    from grainsim.kernel.codegen import load_kernel
    from grainsim.scenes import scene_models

    models, touch, _ = scene_models(grainsim.load_config({"scene": "pair"}))
    kernel = load_kernel(kernel_models(models, touch), touch, parallel=True)
    ci = np.array([0, 0, 0, 0, 2])
    gcont = np.array([[3, 2, 0, 1], [0, 0, 0, 0], [4, 0, 0, 0]])
    gn = np.array([4, 1, 1])
    cforce = np.zeros((5, kernel.F_ROWS))
    cforce[:, kernel.F_X] = [1e16, 1.0, -1e16, 5.0, 7.0]
    cforce[:, kernel.F_M1] = [1e16, 1.0, -1e16, 5.0, 7.0]
    cforce[:, kernel.F_M2] = [2.0, 0.0, 0.0, 0.0, 0.0]
    cforce[:, kernel.F_HANDLED] = [1.0, 2.0, 1.0, 0.0, 1.0]
    frc = np.full((3, 2), np.nan)
    trq = np.full(3, np.nan)
    kernel.gather_forces(frc, trq, ci, gcont, gn, cforce)
    assert frc[0, 0] == ((1e16 + 1.0) - 1e16) == 0.0 and trq[0] == 0.0  # in list order: 1.0
    assert frc[1, 0] == -1e16 and trq[1] == 2.0  # grain 1 is j of contact 0: minus F_X, plus F_M2
    assert frc[2, 0] == 7.0 and frc[2, 1] == 0.0


def test_small_scene_with_two_threads_stays_serial(tmp_path):
    config = grainsim.load_config({
        "scene": "collision", "run": {"threads": 2 if TWO else 1, "max_steps": 300, "chunk_steps": 100},
        "collision": {"velocity": 10.0, "gap": 0.05, "aggregates": [{"generator": "bcca", "grains": 64}]},
    })
    threaded = grainsim.run(config).simulation
    assert threaded.state.n_contacts < PARALLEL_CONTACTS
    assert threaded.threads == (2 if TWO else 1) and threaded.parallel_steps == 0 and threaded._parallel is None
    single = grainsim.run(grainsim.load_config(config.to_dict(), overrides=["run.threads=1"])).simulation
    for name in COMPARED:
        assert np.array_equal(getattr(threaded.state, name), getattr(single.state, name)), name


@pytest.mark.parametrize("value", [0, -2, "two", True, 1.5, numba.config.NUMBA_NUM_THREADS + 1])
def test_bad_threads_refused(value):
    with pytest.raises(ConfigError, match=r"run\.threads"):
        grainsim.load_config({"scene": "pair", "run": {"threads": value}})


def test_threads_no_part_of_identity():
    digests = {grainsim.load_config({"scene": "pair", "run": {"threads": t}}).digest() for t in ("auto", 1)}
    assert len(digests) == 1


def test_auto_threads():
    assert threads_for("auto") == AUTO_THREADS == 1  # measured: two threads do not pay yet
    assert threads_for("auto", 1) == 1  # a sweep worker
    assert threads_for(1, 4) == 1
