"""benchmarks/peer_lammps.py's 3D scene without LAMMPS: its data file and its input.

A 2 x 16-grain 3D BCCA collision (the benchmark's jkr3d scene, small); nothing is run in LAMMPS
and nothing is timed.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from common import standard_config  # noqa: E402

_environment = dict(os.environ)
from peer_lammps import SCENES, lammps_coefficients, lammps_input, pair_coeff_line, scene_name  # noqa: E402

# peer_lammps sets OMP_NUM_THREADS and NUMBA_NUM_THREADS for its own process; not for the test session's
os.environ.clear()
os.environ.update(_environment)
from peer_state import write_data  # noqa: E402
from test_peer_state import read_data  # noqa: E402

from grainsim.api import prepare  # noqa: E402


@pytest.fixture(scope="module")
def sim3d():
    sim, _ = prepare(standard_config(False, 16, dimensions=3))
    assert sim.dimensions == 3
    rng = np.random.default_rng(3)
    sim.state.omega[:] = rng.normal(0.0, 1e5, sim.state.omega.shape)  # three spin components to carry over
    return sim


def test_data_file_holds_the_3d_grains_with_their_three_spin_components(sim3d, tmp_path):
    s = sim3d.state
    path = tmp_path / "data.jkr3d"
    write_data(path, sim3d, sintered=False)
    data = read_data(path)
    atoms, vel = np.array(data["Atoms"]), np.array(data["Velocities"])
    assert np.array_equal(atoms[:, 4:7], s.pos) and np.array_equal(atoms[:, 2], 2.0 * s.radius)
    assert np.array_equal(vel[:, 1:4], s.vel) and np.array_equal(vel[:, 4:7], s.omega)
    # the box holds the grains in z too (2D: a slab of one radius about z = 0)
    zlo, zhi = (float(v) for v in next(line for line in data["header"] if line.endswith("zlo zhi")).split()[:2])
    assert zlo < s.pos[:, 2].min() - s.radius.max() and zhi > s.pos[:, 2].max() + s.radius.max()


def test_3d_input_adds_marshall_twisting_and_drops_enforce2d(sim3d, tmp_path):
    coeffs = lammps_coefficients(sim3d)
    text = lammps_input(sim3d, tmp_path / "data.jkr3d", False, coeffs)
    lines = text.splitlines()
    assert "dimension 3" in lines and "boundary s s s" in lines
    assert not any("enforce2d" in line for line in lines)
    assert pair_coeff_line(coeffs).endswith(" twisting marshall")
    # LAMMPS's Marshall cap at the rest contact is grainsim's critical twisting torque k_tw phi_c:
    # 2/3 mu_s a0 2 F_c = 2/3 k_t u_t_c a0 = G a0^3 / (3 pi) with Wada's u_t_c = (2 - nu) a0 / (16 pi)
    t = coeffs["twisting"]
    assert t["critical_torque_at_rest_lammps"] == pytest.approx(t["critical_torque_grainsim"], rel=1e-12)


def test_2d_scenes_keep_their_input():
    sim, _ = prepare(standard_config(False, 16))
    coeffs = lammps_coefficients(sim)
    text = lammps_input(sim, Path("data.jkr"), False, coeffs)
    assert "dimension 2" in text and "boundary s s p" in text and "fix twod all enforce2d" in text
    assert "twisting" not in pair_coeff_line(coeffs)
    assert {name: scene_name(sintered, dims) for name, (_, sintered, dims) in SCENES.items()} == {
        name: name for name in SCENES}
