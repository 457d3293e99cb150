"""Helpers for tests of grainsim and of its plugins."""

import numpy as np
import pytest


def approx(expected, rel=None, abs=None):
    """``pytest.approx`` without its default absolute tolerance of 1e-12.

    In SI units energies (~1e-15 J), lengths (~1e-9 m) and stiffnesses such as
    k_sr (~1e-12 N m) are below 1e-12, so plain ``pytest.approx(x, rel=...)``
    accepts almost any value for them. Here the default is a relative
    tolerance of 1e-6 and no absolute one; give ``abs`` where a floor is meant
    (with ``abs`` alone, as in pytest, only the absolute tolerance counts).
    """
    if abs is None:
        return pytest.approx(expected, rel=1e-6 if rel is None else rel, abs=0.0)
    return pytest.approx(expected, rel=rel, abs=abs)


def momenta(state):
    """Linear momentum ((2,) or (3,)) and angular momentum about the origin, spins included, of a
    :class:`grainsim.state.State`: a float (its z component) in 2D, a (3,) vector in 3D."""
    p = (state.mass[:, None] * state.vel).sum(axis=0)
    if state.pos.shape[1] == 2:
        orbital = state.mass * (state.pos[:, 0] * state.vel[:, 1] - state.pos[:, 1] * state.vel[:, 0])
        return p, float(np.sum(orbital) + np.sum(state.inertia * state.omega))
    orbital = state.mass[:, None] * np.cross(state.pos, state.vel)
    return p, orbital.sum(axis=0) + (state.inertia[:, None] * state.omega).sum(axis=0)


def rotation_matrix(axis, angle):
    """The 3 x 3 matrix of the turn by ``angle`` (rad) about ``axis`` (any length; Rodrigues)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def floats(v) -> tuple:
    """A vector as the tuple of Python floats the jitted 3D laws take."""
    return tuple(float(x) for x in v)


def run_with_momenta(config):
    """(p0, l0, pscale, lscale, result): the linear and angular momentum of the config's initial
    state (:func:`momenta`), their scales (sum of m |v| and of m |r| |v|), and the result of
    running the config, for conservation checks of a whole run."""
    import grainsim
    from grainsim.api import prepare

    sim, _ = prepare(config)
    s = sim.state
    p0, l0 = momenta(s)
    pscale = float(np.sum(s.mass * np.linalg.norm(s.vel, axis=1)))
    lscale = float(np.sum(s.mass * np.linalg.norm(s.pos, axis=1) * np.linalg.norm(s.vel, axis=1)))
    return p0, l0, pscale, lscale, grainsim.run(config)


def minus_gradients(pair, h: float, a: float):
    """(force on grain i, torque on i, torque on j) as central differences of ``pair.energy()``
    with steps ``h`` (m) in the position ``pair.x[0]`` and ``a`` (rad) in the turns of the
    rotation matrices ``pair.rot[0]``, ``pair.rot[1]`` about the world axes, for checks that a
    3D law's force and torques are minus the gradient of its energy; ``pair`` is left as it was."""
    eye = np.eye(3)
    x0, rot0 = pair.x[0], list(pair.rot)

    def energy(g, d, step):
        # Grain i moved along axis d (g None), or grain g turned about it.
        if g is None:
            pair.x[0] = x0 + step * eye[d]
        else:
            pair.rot[g] = rotation_matrix(eye[d], step) @ rot0[g]
        value = pair.energy()
        pair.x[0], pair.rot[:] = x0, rot0
        return value

    def minus(g, step):
        return -np.array([(energy(g, d, step) - energy(g, d, -step)) / (2 * step) for d in range(3)])

    return minus(None, h), minus(0, a), minus(1, a)


def assert_minus_gradient(pair, h: float, tolerance: float, a: float = 1e-6):
    """Assert that ``pair.force()`` (an uncut, unbroken 3D contact) gives the force and torques of
    :func:`minus_gradients` with steps ``h`` and ``a``, to ``tolerance`` of the largest component."""
    f, m1, m2, cut, *_, broken = pair.force()
    assert not cut and not broken
    force, torque1, torque2 = minus_gradients(pair, h, a)
    for exact, difference in ((f, force), (m1, torque1), (m2, torque2)):
        assert np.allclose(difference, exact, rtol=0, atol=tolerance * np.abs(exact).max())


def npy_member_with_bad_escape() -> bytes:
    """An .npy member whose header text holds an invalid escape sequence, its length right so
    that numpy parses it: Python's parser warns about the escape (DeprecationWarning;
    SyntaxWarning from Python 3.12) before numpy's parse fails on the dtype. For the tests that
    a damaged archive is refused without Python warnings."""
    text = "{'descr': '<U\\o', 'fortran_order': False, 'shape': (), }"
    text += " " * (127 - 10 - len(text)) + "\n"
    return b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text.encode()
