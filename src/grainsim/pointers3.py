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
def twisting_force(ktw, dist, nc, t1, t2, phi):
    """(f, m1, m2): the force on grain i and the torques on i and j of U = 1/2 ktw phi^2, its
    exact gradient, with ``phi`` these pointers' angle (:func:`twist_angle`; the caller has it
    already: atan2 is the costliest operation of a 3D contact).

    In closed form: with a, b the parts of t1, t2 perpendicular to nc, alpha = t1 . nc,
    beta = t2 . nc, A = |a|^2 = |t1|^2 - alpha^2 and B likewise,

        m1 = ktw phi ((1 + alpha^2 / A) nc - (alpha / A) t1),
        m2 = -ktw phi ((1 + beta^2 / B) nc - (beta / B) t2),
        f = ktw phi ((beta / B) nc x t2 - (alpha / A) nc x t1) / dist.

    From dU = ktw phi (C dS - S dC) / (S^2 + C^2) (S, C of :func:`twist_sides`): the torque on
    i, -t1 x dU/dt1, is ktw phi nc - w alpha (C b - S nc x b), w = ktw phi / (S^2 + C^2), and
    C b - S nc x b is b turned back by phi about nc, times |a| |b|: B a; S^2 + C^2 = A B. So
    m1 = ktw phi (nc - (alpha / A) a), likewise m2, and f = nc x (m1 + m2) / dist (no torque
    about nc is left over, and the angular momentum is kept). 56 products and one division
    against the chain rule's 97 and two (dS, dC by components), and everything but the last
    products by ktw phi runs beside the angle's series and division, which it does not wait on."""
    alpha = dot(t1, nc)
    beta = dot(t2, nc)
    a2 = dot(t1, t1) - alpha * alpha
    b2 = dot(t2, t2) - beta * beta
    inv = 1.0 / (a2 * b2)
    ua = alpha * b2 * inv
    ub = beta * a2 * inv
    e1 = combine(1.0 + ua * alpha, nc, -ua, t1)
    e2 = combine(ub, t2, -(1.0 + ub * beta), nc)
    ef = combine(ub, cross(nc, t2), -ua, cross(nc, t1))
    k = ktw * phi
    return scale(k * (1.0 / dist), ef), scale(k, e1), scale(k, e2)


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
    dU/dn1 = ks h1 zeta, dU/dn2 = -ks h2 zeta, dU/dnc = -ks (v . nc) zeta. Times 1 / dist
    rather than over dist: the kernel's geometry has that division already (LLVM keeps one)."""
    m1 = scale(-ks * h1, cross(n1, zeta))
    m2 = scale(ks * h2, cross(n2, zeta))
    return scale(ks * dot(v, nc) * (1.0 / dist), zeta), m1, m2
