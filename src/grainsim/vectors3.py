"""Jitted 3-vector and quaternion arithmetic on tuples of floats, for the 3D kernel and laws.

Vectors are ``(x, y, z)`` tuples, quaternions ``(w, x, y, z)``: numba keeps
them in registers. The small helpers of the laws' hot path are ``inline="always"``
(numba inlines them in its own IR): as out-of-line calls, the tuple passing cost
more than their arithmetic (docs/performance.md, "The 3D collision against
LAMMPS"). The spring cuts' turns (:func:`turn_about`, :func:`turn_towards`) run
rarely and stay calls.
"""

import math

from grainsim.jit import jit


@jit(inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit(inline="always")
def cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@jit(inline="always")
def add(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@jit(inline="always")
def sub(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@jit(inline="always")
def scale(c, a):
    return c * a[0], c * a[1], c * a[2]


@jit(inline="always")
def combine(ca, a, cb, b):
    """ca a + cb b."""
    return ca * a[0] + cb * b[0], ca * a[1] + cb * b[1], ca * a[2] + cb * b[2]


@jit(inline="always")
def norm(a):
    return math.sqrt(dot(a, a))


@jit
def unit(a):
    """a / |a|."""
    return scale(1.0 / norm(a), a)


@jit(inline="always")
def perpendicular(a, n):
    """The part of a perpendicular to the unit vector n."""
    return combine(1.0, a, -dot(a, n), n)


# The kernel's helpers below are written out by components and inlined: numba does not inline
# calls between jitted functions, and the tuple helpers' calls cost more than their arithmetic
# (the four pointer turns of a contact: 74 -> 30 ns). Same operations in the same order as
# the helpers' forms in the comments, so the same bits.


@jit(inline="always")
def rotated(q, v):
    """v turned by the unit quaternion q = (w, u): v + w t + u x t with t = 2 u x v."""
    w, ux, uy, uz = q
    vx, vy, vz = v
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    return (vx + w * tx + (uy * tz - uz * ty), vy + w * ty + (uz * tx - ux * tz), vz + w * tz + (ux * ty - uy * tx))


@jit(inline="always")
def rotated_back(q, v):
    """v turned by the inverse of the unit quaternion q."""
    return rotated((q[0], -q[1], -q[2], -q[3]), v)


@jit
def turn_about(v, axis, c, s):
    """v turned about the unit ``axis`` by the angle whose cosine and sine are c, s (Rodrigues)."""
    return add(add(scale(c, v), scale(s, cross(axis, v))), scale((1.0 - c) * dot(axis, v), axis))


@jit
def turn_towards(v, a, b):
    """v turned by the smallest rotation that takes the direction of a to that of b
    (a and b of equal length, not opposite); a itself when v = a."""
    axis = cross(a, b)
    s = norm(axis)
    if s == 0.0:
        return v
    c = dot(a, b) / norm(a) / norm(b)
    return turn_about(v, scale(1.0 / s, axis), c, s / (norm(a) * norm(b)))


@jit(inline="always")
def step_quaternion(q, w, dt):
    """q turned by the rotation omega dt (world frame, exact: the axis-angle quaternion
    (cos(a/2), sin(a/2) w/|w|) of a = |w| dt times q), then renormalised.

    Below a/2 = 1e-3 the series of cos and sin/x to the fourth order (error below
    (a/2)^6/6! ~ 1e-21; :func:`small_turn`); above it cos and sin. Spheres have an
    isotropic inertia, so omega is constant between kicks and this turn is the exact
    free rotation.
    """
    c, sw, small = small_turn(w, dt)
    if not small:
        h = 0.5 * dt
        wn = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        c = math.cos(h * wn)
        sw = math.sin(h * wn) / wn
    return turned(q, w, c, sw)


@jit(inline="always")
def small_turn(w, dt):
    """(cos(a/2), sin(a/2) / |w|, small) of the turn a = |w| dt by their series (no libm call:
    a loop of them vectorises), valid when ``small``: a/2 < 1e-3 (:func:`step_quaternion`)."""
    h = 0.5 * dt
    w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]  # dot(w, w)
    a2 = h * h * w2
    c = 1.0 - 0.5 * a2 * (1.0 - a2 * (1.0 / 12.0))
    sw = h * (1.0 - a2 * (1.0 / 6.0) * (1.0 - a2 * 0.05))
    return c, sw, a2 < 1e-6


@jit(inline="always")
def turned(q, w, c, sw):
    """The unit quaternion (c, sw w) times q, renormalised.

    Both factors are unit to a few roundings (the state's quaternions are normalised when it is
    made, and every step renormalises them), so the product's squared norm is 1 + e with e of
    order 1e-16, and 1 / sqrt(1 + e) = 1 - e / 2 + 3 e^2 / 8 - ...: the first two terms (one
    Newton step of 1 / sqrt from 1) are it to 1e-32, and spare the grain pass's loop a square
    root and a division behind each other (its longest chain)."""
    dw, dx, dy, dz = c, sw * w[0], sw * w[1], sw * w[2]
    qw, qx, qy, qz = q
    nw = dw * qw - dx * qx - dy * qy - dz * qz
    nx = dw * qx + dx * qw + dy * qz - dz * qy
    ny = dw * qy - dx * qz + dy * qw + dz * qx
    nz = dw * qz + dx * qy - dy * qx + dz * qw
    inv = 1.5 - 0.5 * (nw * nw + nx * nx + ny * ny + nz * nz)
    return nw * inv, nx * inv, ny * inv, nz * inv
