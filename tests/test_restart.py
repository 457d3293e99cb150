"""The state a chunk restarts from (grainsim.restart): kept once, in a reused buffer or a file,
and enough to rerun an overflowing chunk bit-identically and to report a failed one."""

import tracemalloc

import attrs
import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.errors import SimulationError
from grainsim.simulation import State as SimState

WHERE = {"memory": None, "file": 0}
"""spill_bytes of each way of keeping the copy (None: the default, which keeps these small
scenes in memory; 0: every copy goes to the file)."""

COLLISION = {
    "scene": "collision", "sinter": {"beta": 0.5},
    "collision": {"velocity": 40.0, "aggregates": [{"generator": "bcca", "grains": 32}]},
}


def _kept_in(sim, where):
    if WHERE[where] is not None:
        sim.restart.spill_bytes = WHERE[where]


def _live(state):
    """What a run's future depends on: the grains and the live contact rows."""
    m = state.n_contacts
    return [state.pos, state.vel, state.omega, state.phi, state.frc, state.trq, state.ci[:m], state.cj[:m],
            state.cptr[:m], state.cstate[:, :m], state.gn, state.counts]


def _same(a, b):
    return all(np.array_equal(x, y) for x, y in zip(_live(a), _live(b), strict=True))


@pytest.mark.parametrize("where", WHERE)
def test_overflowing_chunks_rerun_bit_identically(monkeypatch, where):
    """Tables of one entry overflow in the set-up and in the chunks: every time the chunk goes
    back to its start, grows the table and runs again; the run ends as one that never did."""
    config = grainsim.load_config(COLLISION)
    reference = prepare(config)[0]
    reference.advance(3000)

    empty = SimState.empty.__func__

    def tiny(cls, *args, **kwargs):
        return empty(cls, *args, **{**kwargs, "contact_capacity": 1, "grain_contacts": 1, "pair_capacity": 1})

    monkeypatch.setattr(SimState, "empty", classmethod(tiny))
    monkeypatch.setattr("grainsim.restart.SPILL_BYTES", 0 if where == "file" else 16 * 2**20)
    sim = prepare(config)[0]
    for _ in range(3):
        sim.advance(1000)
    assert sim.restart.spilled == (where == "file")
    assert len(sim.state.ci) > 24 and sim.state.gcont.shape[1] > 1  # it did grow
    assert sim.state.n_contacts == reference.state.n_contacts
    assert _same(sim.state, reference.state)


@pytest.mark.parametrize("where", WHERE)
def test_a_failed_chunk_is_reported_with_the_state_before_it(where):
    """A chunk that ends in non-finite velocities raises with a copy of the state it started
    from, and leaves the simulation there: the copy is that start, not the wreck."""
    sim = prepare(grainsim.load_config({"scene": "pair"}))[0]
    _kept_in(sim, where)
    sim.advance(50)
    # An infinite force: the chunk's first kick makes grain 0's velocity infinite.
    sim.state.frc[0, 0] = np.inf
    before = sim.snapshot()
    with pytest.raises(SimulationError, match="non-finite velocity at step 51") as failed:
        sim.advance(50)
    state, values, _ = failed.value.snapshot
    assert state.steps == 50 and state.n_contacts == 1
    assert _same(state, before[0]) and np.array_equal(values, before[1])
    assert _same(sim.state, before[0])
    sim.state.frc[0, 0] = 0.0  # and it can go on from there
    sim.advance(10)
    assert np.isfinite(sim.state.vel).all()


@pytest.mark.parametrize("where", WHERE)
def test_the_restart_copy_is_not_made_again_at_every_chunk(where):
    """Chunks after the first allocate (almost) nothing: the copy goes into the buffer made
    once, or into the file. Before, every chunk copied the whole state (~0.5 KB per grain)."""
    config = grainsim.load_config({**COLLISION, "collision": {"velocity": 10.0,
                                                               "aggregates": [{"generator": "bcca", "grains": 256}]}})
    sim = prepare(config)[0]
    _kept_in(sim, where)
    sim.advance(10)
    made = sim.restart.allocations
    state_bytes = sum(getattr(sim.state, f.name).nbytes for f in attrs.fields(SimState))
    tracemalloc.start()
    try:
        for _ in range(5):
            sim.advance(20)
        extra = tracemalloc.get_traced_memory()[1] - tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert sim.restart.allocations == made
    assert sim.restart.spilled == (where == "file")
    assert extra < 0.05 * state_bytes, f"a chunk allocated {extra} bytes over a state of {state_bytes}"
