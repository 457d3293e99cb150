"""The 3D sintered neck's ``steady_force`` (the 3D kernel's steady pass) against its full
``force``, on every neck of a small 3D sintered collision, and the necks it must leave to the
full law (bent, twisted or stretched past a series' range or the break)."""

import math
from pathlib import Path

import numpy as np
import pytest

import grainsim
from grainsim.api import prepare
from grainsim_sinter import law, law3d
from test_steady3d import contact_args, copied, full_law_agrees, turned

CONFIG = Path(__file__).parent.parent / "configs" / "3d" / "bcca_beta07.yaml"
SMALL = ["collision.aggregates=[{generator: bcca, grains: 32}]", "collision.impact_parameter=2", "run.max_time=60"]


@pytest.fixture(scope="module")
def window():
    """(sim, neck model id, [(step, cstate, {k: args} of the necks)]) every 600 steps of the
    collision's first 6000 steps: the aggregates meet at about step 1600 and the necks load."""
    sim, _ = prepare(grainsim.load_config(CONFIG, overrides=SMALL))
    neck = [m.name for m in sim.models].index("sinter")
    frames = []
    for _ in range(10):
        sim.advance(600)
        s = sim.state
        necks = {k: contact_args(sim, k) for k in range(s.n_contacts) if s.cmodel[k] == neck}
        frames.append((s.steps, s.cstate.copy(), necks))
    return sim, neck, frames


@pytest.mark.parametrize("lever", ["mid_plane", "radius"])
def test_steady_force_is_force_on_a_collision(window, lever):
    """For every neck of the window the steady law handles, the full law does not break it (it
    books nothing) and gives the same force and torques to 1e-12 of their scale (the series
    angles are atan2's to a few ulp); the steady law writes nothing. At least 90 % of the
    neck-steps are handled."""
    sim, neck, frames = window
    md = sim.mdata[neck]
    steady, full = ((law3d.steady_force, law3d.force) if lever == "mid_plane"
                    else (law3d.steady_force_radius, law3d.force_radius))
    handled = total = 0
    for step, cstate, necks in frames:
        for k, args in necks.items():
            cs = cstate.copy()
            f, m1, m2, ok, value = steady(md, cs, k, *args)
            assert np.array_equal(cs, cstate), "steady_force must not write the state"
            assert value == 0.0
            total += 1
            if not ok:
                continue
            handled += 1
            full_law_agrees(full, md, cs, k, args, (f, m1, m2), step)
    assert total > 300 and handled >= 0.9 * total, (handled, total)


@pytest.mark.parametrize("past", ["bend", "bend_series", "twist_series", "stretch"])
def test_steady_force_declines_breaks_and_large_angles(window, past):
    """A neck of the window bent or stretched past its break (twice theta_c; the stretch at which
    its energy is twice the break energy), bent past the half-angle series (0.15 rad) or twisted
    past the twist series (0.05 rad) is declined by the steady law; the full law breaks the first
    two (the series' cases need not break: the full law then gives the force)."""
    sim, neck, frames = window
    md = sim.mdata[neck]
    _, cstate, necks = frames[-1]
    k, args = next(iter(necks.items()))
    ri, rj, dist, nc, n1, n2, t1, t2 = args
    cs = cstate.copy()
    assert law3d.steady_force(md, cs, k, *args)[3], "the neck taken is steady"
    side = np.cross(nc, n1 if abs(np.dot(nc, n1)) < 0.9 else (1.0, 0.0, 0.0))
    side = tuple(side / np.linalg.norm(side))
    theta_c = math.sqrt(2.0 * cs[law.ENECK, k] / cs[law.KSR, k])
    if past == "bend":
        n1 = turned(n1, side, 2.0 * theta_c)
    elif past == "bend_series":
        n1 = turned(n1, side, 0.15)
    elif past == "twist_series":
        t2 = turned(t2, nc, 0.05)
    else:
        dist = cs[law.L0, k] + 2.0 * math.sqrt(cs[law.ENECK, k] / cs[law.KSS, k])
    args = (ri, rj, dist, nc, n1, n2, t1, t2)
    assert not law3d.steady_force(md, cs, k, *args)[3]
    broken = law3d.force(copied(md), cs, k, *args)[-1]
    assert broken or past.endswith("series")
