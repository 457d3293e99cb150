"""``sinter.recontact``: where grains shrunk by sintering touch (docs/physics.md, "Grain shrinkage").

Two free grains of a sintered scene (beta = 0.7: R' = 0.91 R0 with the source's shrinkage) at
rest, their centres 2 R0 (1 - 1e-4) apart, between 2 R' and 2 R0. With ``shrunk`` they do not
touch; with ``original`` they touch at once, in a JKR contact whose overlap is measured from
2 R0 while its adhesion (F_c = 3 pi gamma R'*, R'* = R'/2) and the grains' moments of inertia
((2/5) m R'^2) stay those of the shrunk grains: only the distance changes. The stop rule's
break energy is then that of R' (the weaker contact), not of R0.
"""

import math

import numpy as np
import pytest

import grainsim
from grainsim.analysis.stoprule import bounds_of
from grainsim.api import prepare
from grainsim.testing import approx
from grainsim_jkr.law import FC
from grainsim_jkr.model import JKRParams, energy_bounds

R0 = 0.1e-6
SEPARATION = 2.0 * (1.0 - 1e-4)
"""Centre distance in R0."""


def free_pair(recontact, dimensions):
    config = grainsim.load_config({
        "scene": "pair", "pair": {"bonded": False, "separation": SEPARATION, "dimensions": dimensions},
        "sinter": {"beta": 0.7, "recontact": recontact},
    })
    sim, _ = prepare(config)
    sim.advance(1)
    return sim, config


@pytest.mark.parametrize("dimensions", [2, 3])
def test_original_touches_at_the_original_radii_with_the_shrunk_grains_adhesion_and_inertia(dimensions):
    shrunk, config = free_pair("shrunk", dimensions)
    r_shrunk = shrunk.state.radius[0]
    assert r_shrunk == approx(0.91 * R0, rel=1e-3)
    assert shrunk.state.n_contacts == 0

    sim, _ = free_pair("original", dimensions)
    np.testing.assert_array_equal(sim.state.radius, [R0, R0])
    assert sim.state.n_contacts == 1
    gamma = config.material.gamma
    assert sim.state.cstate[FC, 0] == approx(3.0 * math.pi * gamma * r_shrunk / 2.0, rel=1e-12)
    np.testing.assert_allclose(sim.state.inertia, shrunk.state.inertia, rtol=1e-15)
    np.testing.assert_allclose(sim.state.inertia, 0.4 * sim.state.mass * r_shrunk**2, rtol=1e-15)


def test_the_stop_rule_takes_the_break_energy_of_the_shrunk_adhesion():
    sim, config = free_pair("original", 2)
    scene = sim.scene
    bounds = bounds_of(scene.models, config.material, scene.law_radii, scene.reference_radius, scene.touch)
    weakest, _ = energy_bounds(JKRParams(), config.material, scene.body_radius[0])
    at_r0, _ = energy_bounds(JKRParams(), config.material, R0)
    assert weakest < at_r0
    assert bounds.break_energy[scene.touch] == approx(weakest, rel=1e-15)


def test_shrunk_is_the_default_and_leaves_the_scene_as_it_was():
    config = grainsim.load_config({"scene": "pair", "pair": {"bonded": False}, "sinter": {"beta": 0.7}})
    assert config.sinter.recontact == "shrunk"
    sim, _ = prepare(config)
    assert sim.scene.body_radius is None and sim.scene.adhesion_scale == 1.0
