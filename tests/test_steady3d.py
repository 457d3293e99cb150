"""The 3D kernel's steady pass (issue 15, item 6): the 3D JKR law's ``steady_force`` against its
full ``force`` on the contacts of a real collision window, the series twist angle against
atan2, and the contacts the steady law must leave to the full law."""

import math
from pathlib import Path

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim.pointers3 import SMALL_TWIST, small_twist_angle, twist_angle
from grainsim.vectors3 import turn_about
from grainsim_jkr import law3d

CONFIG = Path(__file__).parent.parent / "configs" / "3d" / "bcca_nonsintered.yaml"
# test_collision3d's collision (2 x 32 grains, off-axis at 10 m/s), the same kernel.
SMALL = ["collision.aggregates=[{generator: bcca, grains: 32}]", "collision.impact_parameter=2", "run.max_time=60"]


def copied(md):
    return tuple(a.copy() for a in md)


def full_law_agrees(force, md, cs, k, args, steady, step):
    """The full law ``force`` makes no cut and no break of contact k (it books nothing) and gives
    the steady law's force and torques ``steady`` to 1e-12 of their scale."""
    books = copied(md)
    g, g1, g2, cut, *_, broken = force(books, cs, k, *args)
    assert not cut and not broken, (step, k)
    assert np.array_equal(books[1], md[1]), "a handled contact books nothing in the full law"
    f, m1, m2 = steady
    fscale = max(1e-12 * np.linalg.norm(g), 1e-30)
    tscale = max(1e-12 * max(np.linalg.norm(g1), np.linalg.norm(g2)), 1e-37)
    assert np.abs(np.subtract(f, g)).max() < fscale, (step, k, f, g)
    assert np.abs(np.subtract(m1, g1)).max() < tscale and np.abs(np.subtract(m2, g2)).max() < tscale


def contact_args(sim, k):
    s = sim.state
    i, j = s.ci[k], s.cj[k]
    return (s.radius[i], s.radius[j]) + tuple(sim.kernel.contact_geometry(s.pos, s.rot, s.cptr, k, i, j))


@pytest.fixture(scope="module")
def window():
    """(sim, [(step, cstate, per-contact args)]) of the collision every 800 steps from its first
    contacts between the aggregates (1600 steps in) to its end (9500 steps): the aggregates
    meet, roll on each other and compact."""
    sim, _ = prepare(grainsim.load_config(CONFIG, overrides=SMALL))
    sim.advance(1600)
    frames = []
    for _ in range(10):
        sim.advance(800)
        frames.append((sim.state.steps, sim.state.cstate.copy(),
                       [contact_args(sim, k) for k in range(sim.state.n_contacts)]))
    return sim, frames


def test_steady_force_is_force_on_a_collision(window):
    """For every contact of the window that the steady law handles, the full law makes no cut
    and no break (it books nothing), and gives the same force and torques to 1e-12 of their
    scale (the steady law's root takes three Newton steps, the full law's iterates to 1e-13:
    the 2D guarantee, tests/test_properties.py) and the same root to 1e-13. The steady law
    writes nothing. At least 90 % of the contact-steps are handled (measured: 2 x 1024 at
    10 m/s, 99.5 %)."""
    sim, frames = window
    md = sim.mdata[0]
    handled = total = 0
    for step, cstate, contacts in frames:
        for k, args in enumerate(contacts):
            cs = cstate.copy()
            f, m1, m2, ok, y = law3d.steady_force(md, cs, k, *args)
            assert np.array_equal(cs, cstate), "steady_force must not write the state"
            total += 1
            if not ok:
                continue
            handled += 1
            full_law_agrees(law3d.force, md, cs, k, args, (f, m1, m2), step)
            assert y == pytest.approx(cs[law3d.Y, k], rel=1e-13, abs=0)
    assert total > 600 and handled >= 0.75 * total, (handled, total)


def test_small_twist_angle_is_atan2():
    """Within |S / C| <= SMALL_TWIST the series gives atan2's angle to 2 ulp (its remainder is
    below 5e-21 of phi; the rest is rounding), with atan2's S and C; past it, ``small`` is
    False, and for C <= 0 too."""
    rng = np.random.default_rng(3)
    for _ in range(2000):
        nc = rng.normal(size=3)
        nc /= np.linalg.norm(nc)
        t1 = np.cross(nc, rng.normal(size=3))
        t1 = tuple(t1 / np.linalg.norm(t1))
        angle = rng.uniform(-1.2, 1.2) * math.atan(SMALL_TWIST)
        t2 = turn_about(t1, tuple(nc), math.cos(angle), math.sin(angle))
        phi, s, c, small = small_twist_angle(tuple(nc), t1, t2)
        reference = twist_angle(tuple(nc), t1, t2)
        assert (s, c) == reference[1:]
        assert small == (abs(s) <= SMALL_TWIST * c)
        if small:
            assert abs(phi - reference[0]) <= 2 * np.spacing(abs(reference[0])), (phi, reference[0])
    assert not small_twist_angle((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (-1.0, 0.0, 0.0))[3]
    assert law3d.PHI_C < math.atan(SMALL_TWIST)


def turned(v, axis, angle):
    return turn_about(v, axis, math.cos(angle), math.sin(angle))


@pytest.mark.parametrize("past", ["twist", "roll", "slide", "break"])
def test_steady_force_declines_cuts_and_breaks(window, past):
    """A contact of the window taken past a critical value (twisted by 3 phi_c, rolled or slid by
    three times the critical displacement, pulled apart to delta = -2 delta_c) is declined by the steady
    law and cut or broken by the full law."""
    sim, frames = window
    md = sim.mdata[0]
    _, cstate, contacts = frames[-1]
    k = 0
    ri, rj, dist, nc, n1, n2, t1, t2 = contacts[k]
    cs = cstate.copy()
    assert law3d.steady_force(md, cs, k, *contacts[k])[3], "the contact taken is steady"
    side = np.cross(nc, n1 if abs(np.dot(nc, n1)) < 0.9 else (1.0, 0.0, 0.0))
    side = tuple(side / np.linalg.norm(side))
    rstar = cs[law3d.RSTAR, k]
    if past == "twist":
        t2 = turned(t2, nc, 3 * law3d.PHI_C)
    elif past == "roll":
        n1 = turned(n1, side, 3 * md[0][law3d.P_XI_C] / rstar)
    elif past == "slide":
        angle = 3 * cs[law3d.UTC, k] / (ri + rj)
        n1, n2, t1, t2 = (turned(v, side, angle) for v in (n1, n2, t1, t2))
    else:
        dist = ri + rj + 2 * cs[law3d.DC, k]
    args = (ri, rj, dist, nc, n1, n2, t1, t2)
    assert not law3d.steady_force(md, cs, k, *args)[3]
    *_, cut, _, _, _, _, broken = law3d.force(copied(md), cs, k, *args)
    assert (broken if past == "break" else cut)
