"""Jitted geometry of 3D contact pointers, shared by the 3D contact laws (the 3D
counterpart of :mod:`grainsim.pointers`).

``nc`` is the unit vector from grain j to grain i, ``n1``/``n2`` the world-frame
contact pointers of grains i and j (-nc and +nc at formation), ``t1``/``t2`` the
twisting pointers (equal and perpendicular to nc at formation). A turn d theta of
grain i moves n1 and t1 by d theta x n1, d theta x t1, so the torque of an energy U
on grain i is -(n1 x dU/dn1 + t1 x dU/dt1); U depends on the positions through nc
(dnc/dr_i = (1 - nc nc^T) / dist) and the distance only.
"""

import math

from grainsim.jit import jit
from grainsim.vectors3 import combine, cross, dot, perpendicular, scale


@jit(inline="always")
def twist_sides(nc, t1, t2):
    """(S, C) = (nc . (t1 x t2), t1 . t2 - (t1 . nc)(t2 . nc)): sine and cosine of the angle
    about nc from t1 to t2, times the same positive factor."""
    return dot(nc, cross(t1, t2)), dot(t1, t2) - dot(t1, nc) * dot(t2, nc)


@jit(inline="always")
def twist_angle(nc, t1, t2):
    """(phi, S, C): the angle about nc from t1 to t2 in the plane perpendicular to nc,
    phi = atan2(S, C) (:func:`twist_sides`)."""
    s, c = twist_sides(nc, t1, t2)
    return math.atan2(s, c), s, c


SMALL_TWIST = 0.025
"""The largest |S / C| for which :func:`small_twist_angle` holds (tan 1.43 degrees; a 3D steady
law's critical twist must be below it: the JKR's 1 / (16 pi) rad is 1.14 degrees)."""


@jit(inline="always")
def small_twist_angle(nc, t1, t2):
    """(phi, S, C, small): :func:`twist_angle` without libm's atan2, for the vectorised steady
    laws (LLVM vectorises no loop with a libm call): phi = atan(S / C) by its series to x^11,
    ``small`` when C > 0 and |S| <= SMALL_TWIST C. There the series' remainder is below
    x^12 / 13 < 5e-21 of phi, far below a rounding: phi is atan2's to a few ulp (tested);
    elsewhere phi means nothing and ``small`` is False."""
    s, c = twist_sides(nc, t1, t2)
    x = s / c
    x2 = x * x
    phi = x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0 - x2 * (1.0 / 9.0 - x2 * (1.0 / 11.0))))))
    return phi, s, c, abs(s) <= SMALL_TWIST * c


@jit(inline="always")
def twisting_force(ktw, dist, nc, t1, t2, twist):
    """(f, m1, m2): the force on grain i and the torques on i and j of U = 1/2 ktw phi^2, its
    exact gradient: dU = ktw phi (C dS - S dC) / (S^2 + C^2), with ``twist`` = (phi, S, C) of
    these pointers (:func:`twist_angle`; the caller has it already: atan2 is the costliest
    operation of a 3D contact)."""
    phi, s, c = twist
    w = ktw * phi / (s * s + c * c)
    g1 = combine(w * c, cross(t2, nc), -w * s, perpendicular(t2, nc))
    g2 = combine(w * c, cross(nc, t1), -w * s, perpendicular(t1, nc))
    gn = combine(w * c, cross(t1, t2), w * s, combine(dot(t1, nc), t2, dot(t2, nc), t1))
    return scale(-1.0 / dist, perpendicular(gn, nc)), scale(-1.0, cross(t1, g1)), scale(-1.0, cross(t2, g2))


@jit(inline="always")
def sliding_displacement(h1, h2, nc, n1, n2):
    """(v, zeta): v = h1 n1 - h2 n2 and the sliding displacement zeta, its part perpendicular
    to nc. The lever arms h are the radii for a contact on the spheres (JKR), the neck's
    half-lengths for a sintered neck."""
    v = combine(h1, n1, -h2, n2)
    return v, perpendicular(v, nc)


@jit(inline="always")
def sliding_force(ks, h1, h2, dist, nc, n1, n2, v, zeta):
    """(f, m1, m2) of U = 1/2 ks |zeta|^2 (:func:`sliding_displacement`), its exact gradient:
    dU/dn1 = ks h1 zeta, dU/dn2 = -ks h2 zeta, dU/dnc = -ks (v . nc) zeta."""
    m1 = scale(-ks * h1, cross(n1, zeta))
    m2 = scale(ks * h2, cross(n2, zeta))
    return scale(ks * dot(v, nc) / dist, zeta), m1, m2
