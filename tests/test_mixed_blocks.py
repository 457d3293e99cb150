"""Scenes with several contact models: in a block of the steady pass, a model holding fewer
than 1 / MINORITY of the contacts runs over their columns only, a model holding more over
the whole block, masked (grainsim.kernel.template.steady_forces). Either way every contact's
steady numbers are the same, bit for bit."""

import numpy as np

import grainsim
from grainsim.api import prepare
from grainsim.kernel.template import CUT, HANDLED, MINORITY, S_LOSS
from steady_state import steady_written


def sintered_touching():
    """Two 2 x 64-grain beta 0.7 aggregates just after they touch: necks, and the first JKR
    contacts between the aggregates (a few of the ~130 contacts, all in one block)."""
    config = grainsim.load_config({
        "seed": 1, "scene": "collision", "sinter": {"beta": 0.7},
        "collision": {"velocity": 30.0, "gap": 0.05, "aggregates": [{"generator": "bcca", "grains": 64}]},
        "contacts": {"touch": "jkr", "models": {"jkr": {"xi_c": 2e-10}}},
    })
    sim, _ = prepare(config)
    jkr = [m.name for m in sim.models].index("jkr")
    while np.count_nonzero(sim.state.cmodel[: sim.state.n_contacts] == jkr) < 2:
        sim.advance(100)
    return sim, jkr


def steady(sim, start, stop):
    """The steady pass's results for contacts start..stop-1, on a copy of the state (it writes
    the new steady slots, which a second pass would read)."""
    s = sim.state
    cgeom, csteady = np.zeros_like(s.cgeom), np.zeros_like(s.csteady)
    cstate = s.cstate.copy()
    sim.kernel.steady_block(s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, s.cptr, cstate, cgeom, csteady,
                            np.int64(start), np.int64(stop), sim.mdata)
    assert np.array_equal(cstate, steady_written(sim, s.cstate, csteady, start, stop)), "only the steady slots"
    return csteady


def test_minority_columns_give_the_masked_numbers():
    sim, jkr = sintered_touching()
    n = sim.state.n_contacts
    models = sim.state.cmodel[:n]
    few = np.count_nonzero(models == jkr)
    assert 0 < few * MINORITY < n, "the JKR contacts must be a minority of the block"
    block = steady(sim, 0, n)
    assert np.all(block[HANDLED, :n][models == jkr] != 0.0), "the JKR contacts must take the steady path"
    for k in range(n):
        # One contact alone is its model's whole block: the masked loop. The rows of a cut
        # (S_LOSS on) hold something only after one: steady_plain leaves them alone.
        alone = steady(sim, k, k + 1)[:, 0]
        rows = slice(None) if block[HANDLED, k] == CUT else slice(S_LOSS)
        assert alone[HANDLED] == block[HANDLED, k], (k, models[k])
        assert np.array_equal(alone[rows], block[rows, k]), (k, models[k])
