"""Blocks of the steady pass with many rolling contacts (grainsim.kernel.template.steady_forces).

A JKR block in which more than 1 / ROLLING of the contacts roll past xi_c runs
``steady_force`` alone over it, one with fewer runs ``steady_plain`` and then
``steady_force`` on the contacts it declined (over their columns when they are
fewer than 1 / MINORITY of the block). Whichever path a block takes, every
contact's results must be those of the scalar laws: ``steady_force`` called on
that contact alone, bit for bit (no FMA contraction, no libm call: the
vectorised and the scalar code round alike), and the full ``force``, which
cuts with the angle form, to 1e-12 of their scale.
"""

import math

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.kernel.template import (
    CUT, G_DIST, G_N1X, G_N2Y, G_NCX, G_NCY, G_RI, G_RJ, HANDLED, MINORITY, ROLLING, S_FN, S_FT, S_LOSS, S_M1, S_M2,
    S_N1X, S_N1Y, S_N2X, S_N2Y, S_VALUE,
)
from grainsim.pointers import rotate
from grainsim_jkr import law
from steady_state import steady_written


@pytest.fixture(scope="module")
def touching():
    """Two 2 x 32-grain BCCA aggregates at 10 m/s a while after they touch: ~70 contacts, one block."""
    config = grainsim.load_config({
        "seed": 2, "scene": "collision",
        "collision": {"velocity": 10.0, "gap": 0.05, "aggregates": [{"generator": "bcca", "grains": 32}]},
        "contacts": {"touch": "jkr", "models": {"jkr": {"xi_c": 2e-10}}},
    })
    sim, _ = prepare(config)
    sim.advance(3000)
    return sim


def rolled_by(sim, contacts, turn):
    """Pointers with the contacts' springs relaxed (n1 = -nc, n2 = nc: xi = 0, s = 0), then those
    of ``contacts`` turned in opposite senses (n1 by +turn, n2 by -turn): their grains rolled on
    each other by 2 turn rad, |xi| = 2 R* sin(turn), without sliding (BCCA grains: equal radii)."""
    s = sim.state
    cptr = s.cptr.copy()
    for k in range(s.n_contacts):
        i, j = s.ci[k], s.cj[k]
        ncx, ncy = (s.pos[i] - s.pos[j]) / np.hypot(*(s.pos[i] - s.pos[j]))
        for g, x, y, at in ((i, -ncx, -ncy, 0), (j, ncx, ncy, 2)):
            c, sn = s.rot[g]
            cptr[k, at], cptr[k, at + 1] = c * x + sn * y, -sn * x + c * y
    for k in contacts:
        cptr[k, 0], cptr[k, 1] = rotate(cptr[k, 0], cptr[k, 1], turn)
        cptr[k, 2], cptr[k, 3] = rotate(cptr[k, 2], cptr[k, 3], -turn)
    return cptr


def block(sim, cptr, n):
    """The kernel's steady pass over contacts 0..n-1 with pointers ``cptr``: (geometry, results)."""
    s = sim.state
    cgeom, csteady = np.zeros_like(s.cgeom), np.zeros_like(s.csteady)
    cstate = s.cstate.copy()
    sim.kernel.steady_block(s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, cptr, cstate, cgeom, csteady,
                            np.int64(0), np.int64(n), sim.mdata)
    assert np.array_equal(cstate, steady_written(sim, s.cstate, csteady, 0, n)), "only the steady slots"
    return cgeom, csteady


def geometry(cgeom, b):
    return (cgeom[G_RI, b], cgeom[G_RJ, b], cgeom[G_DIST, b], cgeom[G_NCX, b], cgeom[G_NCY, b],
            *cgeom[G_N1X: G_N2Y + 1, b])


@pytest.mark.parametrize("share", [0.0, 0.5 / ROLLING, 2.0 / ROLLING, 0.5, 1.0])
def test_rolling_blocks_give_the_scalar_laws(touching, share):
    """A share of a block's contacts made to roll past xi_c (half of 1 / ROLLING: the columns
    path; twice that and more: steady_force alone; 0.5 and 1.0 above 1 / MINORITY as well)."""
    sim = touching
    n = sim.state.n_contacts
    assert n >= 40, n
    md = sim.mdata[0]
    xi_c = md[0][law.P_XI_C]
    rstar = sim.state.cstate[law.RSTAR, :n]
    chosen = np.arange(n)[: max(1, round(share * n)) if share else 0]
    # |xi| = 3 xi_c or more: well past the cut.
    cptr = rolled_by(sim, chosen, 1.5 * xi_c / rstar.min())
    cgeom, steady = block(sim, cptr, n)
    cs = sim.state.cstate
    due = [law.steady_cut_due(md, cs, k, *geometry(cgeom, k)) for k in range(n)]
    assert [k for k in range(n) if due[k]] == list(chosen)
    if share * ROLLING < 1.0:
        assert ROLLING * sum(due) < n and MINORITY * sum(due) < n, "the share must take the columns path"
    else:
        assert ROLLING * sum(due) > n, "the share must take steady_force alone"
    cuts = 0
    for k in range(n):
        g = geometry(cgeom, k)
        fn, ft, m1, m2, handled, value, rolls, n1x, n1y, n2x, n2y, loss = law.steady_force(md, cs, k, *g)
        assert handled, k  # this scene's contacts neither break nor slide
        assert steady[HANDLED, k] == (CUT if rolls else 1.0), k
        assert tuple(steady[[S_FN, S_FT, S_M1, S_M2, S_VALUE], k]) == (fn, ft, m1, m2, value), k
        if rolls:
            cuts += 1
            assert tuple(steady[[S_N1X, S_N1Y, S_N2X, S_N2Y, S_LOSS], k]) == (n1x, n1y, n2x, n2y, loss), k
        # The full law on copies of the state and the books (it writes both).
        books = np.zeros_like(md[1])
        f = law.force((md[0], books, md[2].copy()), cs.copy(), k, *g)
        assert not f[6], k
        ncx, ncy = g[3], g[4]
        fx, fy = fn * ncx - ft * ncy, fn * ncy + ft * ncx
        # Both solve the root to 1e-13 y: fn = 4 F_c (y^6 - y^3) then differs by up to ~1.2e-12 F_c
        # near y = 1, hence the floor 1e-11 F_c (and 1e-11 F_c R for the torques).
        floor = 1e-11 * cs[law.FC, k]
        scale = max(1e-12 * math.hypot(f[0], f[1]), floor)
        assert abs(fx - (f[0] * ncx - f[1] * ncy)) < scale and abs(fy - (f[0] * ncy + f[1] * ncx)) < scale, k
        tscale = max(1e-12 * max(abs(f[2]), abs(f[3])), floor * g[0])
        assert abs(m1 - f[2]) < tscale and abs(m2 - f[3]) < tscale, k
        for (x, y), dth, (gx, gy) in (((n1x, n1y), f[4], g[5:7]), ((n2x, n2y), f[5], g[7:9])):
            assert abs(x - (math.cos(dth) * gx - math.sin(dth) * gy)) < 1e-12, k
            assert abs(y - (math.sin(dth) * gx + math.cos(dth) * gy)) < 1e-12, k
        assert loss == pytest.approx(books[law.L_ROLL], rel=1e-12, abs=0.0), k
    assert cuts == len(chosen)
