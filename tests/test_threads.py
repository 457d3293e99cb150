"""The multi-threaded kernel (``run.threads``, grainsim.kernel.template.contact_forces_lanes):
the same numbers bit for bit as the serial kernel, on one thread or two, with any number of
lanes, grains at the lanes' boundaries included; small scenes stay on the serial kernel; bad
``run.threads`` values are refused."""

import os

import numba
import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.configtools import ConfigError
from grainsim.kernel.atomic import take_next
from grainsim.simulation import (
    AUTO_THREADS, OMP_WAIT_POLICY, PARALLEL_CONTACTS, SPIN_COUNT, Simulation, threads_for,
)
from grainsim.state import FORCE_BLOCK

TWO = numba.config.NUMBA_NUM_THREADS >= 2
WAIT_POLICY_GIVEN = os.environ.get("OMP_WAIT_POLICY")
SPIN_COUNT_GIVEN = os.environ.get("GOMP_SPINCOUNT")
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


def boundary_grains(state, lanes):
    """How many grains have contacts in more than one of ``lanes`` lanes of the contact pass."""
    blocks = -(-state.n_contacts // FORCE_BLOCK)
    firsts = [(blocks * lane // lanes) * FORCE_BLOCK for lane in range(1, lanes)]
    width = state.gcont.shape[1]
    listed = np.where(np.arange(width)[None, :] < state.gn[:, None], state.gcont, -1)
    lane = np.searchsorted(firsts, listed, side="right")
    spread = [len(set(lane[g][listed[g] >= 0])) for g in range(state.n_grains)]
    return sum(n > 1 for n in spread)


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
    # Grains with contacts in two lanes: their additions from the later lane are deferred.
    for lanes in (2, 3, 5):
        assert boundary_grains(start.state, lanes) > 0
    steps = 400
    serial = advanced(start, steps)
    # 1 thread with 3 lanes, 2 threads with 2, and with 5 (handed to the threads as they come free).
    one = advanced(start, steps, threads=1, parallel_contacts=0, lanes=3)
    two = advanced(start, steps, threads=2, parallel_contacts=0, lanes=2)
    five = advanced(start, steps, threads=2, parallel_contacts=0, lanes=5)
    assert serial.parallel_steps == 0 and one.parallel_steps == two.parallel_steps == five.parallel_steps == steps
    books = [sim.ledger.values for sim in (serial, one, two, five)]
    # The window is a hard one: contacts broke and formed, springs were cut, energy was dissipated.
    assert not np.array_equal(start.state.pairs(), serial.state.pairs())
    assert not np.array_equal(start.ledger.values, books[0])
    for sim in (one, two, five):
        for name in COMPARED:
            assert np.array_equal(getattr(sim.state, name), getattr(serial.state, name)), name
    assert all(np.array_equal(b, books[0]) for b in books[1:])
    # What decides the owners, kept up through the breaks and the new contacts of the chunks'
    # steps: never above a grain's lowest contact row (one above would let two lanes add onto
    # the grain at once), and mostly at it.
    for sim in (one, two, five):
        lowest = sim._work[1][sim.lanes:-2]
        assert sim._work[1][-2] == sim.state.n_contacts
        for g in np.flatnonzero(sim.state.gn):
            assert lowest[g] <= sim.state.gcont[g, : sim.state.gn[g]].min(), g
        exact = [lowest[g] == sim.state.gcont[g, : sim.state.gn[g]].min() for g in np.flatnonzero(sim.state.gn)]
        assert np.mean(exact) > 0.99
    # Set before numba's threads start, unless the environment chose one.
    assert os.environ["OMP_WAIT_POLICY"] == (WAIT_POLICY_GIVEN or OMP_WAIT_POLICY)
    if not (WAIT_POLICY_GIVEN or SPIN_COUNT_GIVEN):
        assert os.environ["GOMP_SPINCOUNT"] == str(SPIN_COUNT)


@numba.njit(parallel=True)
def _take_all(counter, hits):
    for _ in numba.prange(numba.config.NUMBA_NUM_THREADS):
        n = take_next(counter, 1)
        while n < hits.shape[0]:
            hits[n] += 1  # only the thread that took n writes it
            n = take_next(counter, 1)


@pytest.mark.skipif(not TWO, reason="numba runs one thread here")
def test_take_next_hands_out_each_number_once():
    """The multi-threaded contact pass's lanes are taken from this counter: a number taken twice
    would sum a lane's forces twice, one never taken would lose them. (That two threads never
    get the same number is LLVM's ``atomicrmw``; a plain load and store passed this test too in
    20 runs of 200 000 numbers: it checks the element, the old value returned, the step.)"""
    numba.set_num_threads(2)
    for _ in range(20):
        counter = np.array([7, 0, 7], np.int64)  # its neighbours must not move
        hits = np.zeros(5000, np.int64)
        _take_all(counter, hits)
        assert np.all(hits == 1)
        assert counter[1] == hits.shape[0] + numba.config.NUMBA_NUM_THREADS and counter[0] == counter[2] == 7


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
    assert threads_for("auto") == AUTO_THREADS == 1  # measured: 1.6x on free cores, 0.8x on loaded ones
    assert threads_for("auto", 1) == 1  # a sweep worker
    assert threads_for(1, 4) == 1
