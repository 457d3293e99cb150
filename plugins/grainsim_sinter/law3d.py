"""Sintered neck in 3D: the jitted force law (docs/physics.md, "Sintered neck in 3D").

The 2D neck (grainsim_sinter.law) in space: an elastic disk of radius a = beta R0
and thickness d with four linear springs. With ``nc`` from grain j to grain i,
``n1``/``n2`` the contact pointers of grains i and j (-nc and +nc when the neck is
made) and ``t1``/``t2`` the twisting pointers (grainsim.contact, "In 3D"), its
stored energy is

    U = 1/2 k_ss u^2 + 1/2 k_st |zeta|^2 + 1/2 k_sr |theta|^2 + 1/2 k_tw phi^2

    stretching  u = dist - L0
    shear       zeta = v - (v . nc) nc,  v = h1 n1 - h2 n2        (two directions)
    bending     theta = theta_b e, theta_b = atan2(|n2 x n1|, -n1 . n2), e = (n2 x n1) / |n2 x n1|
                                                                 (two axes)
    twisting    phi = angle about nc from t1 to t2 (grainsim.pointers3.twist_angle)

k_ss, k_st, k_sr, L0 and the lever arms h1, h2 (``shear_lever``) are the 2D
neck's; k_tw = G J / d with the disk's polar moment J = pi a^4 / 2 and the
thickness d of the 2D springs, i.e. k_tw = pi a^4 G / (2 d) = k_st a^2 / 2 (set in
:func:`init` from k_st). theta is the rotation vector that takes n1 to -n2: the
2D angle theta z in the plane. Every force and torque is minus the gradient of U
(grainsim.pointers3 for shear and twist; bending: a turn of grain i about e by
d alpha takes n1 towards -n2, d theta_b = -d alpha, so m1 = +k_sr theta and
m2 = -k_sr theta, as in 2D). U depends only on the distance, dot products of the
pointers and nc, so it does not change under a common rotation (angular momentum
conserved).

A neck is elastic: no spring is cut. It breaks at once when the first mode's
energy (of the 2-vectors zeta and theta by their length) reaches pi a^2 gamma;
the mode with the largest energy is taken to have reached it first (ties as in
2D: bending, shear, stretching, then twisting). Its whole stored energy (all four
modes) is booked to that mode's channel and the mode's count goes up by one;
the call returns broken = 1 and no force.
"""

from __future__ import annotations

import math

from grainsim.jit import jit
from grainsim.pointers import small_angle
from grainsim.pointers3 import sliding_displacement, sliding_force, small_twist_angle, twist_angle, twisting_force
from grainsim.vectors3 import add, combine, cross, dot, norm, scale, sub
from grainsim_sinter import law
from grainsim_sinter.law import A, E_ROLLING, E_SLIDING, E_STRETCHING, ENECK, KSR, KSS, KST, L0, levers

KTW = ENECK + 1
"""Slot of the torsion spring k_tw, after the 2D neck's slots."""
N_SLOTS = KTW + 1

L_BREAK_TWIST, L_N_TWIST = law.L_N_STRETCH + 1, law.L_N_STRETCH + 2
"""Ledger entries ``break_sintered_twisting`` and ``necks_broken_twisting``, after the 2D ones."""

E_TWISTING = E_ROLLING + 1

ZERO = (0.0, 0.0, 0.0)


@jit
def init(md, cs, k, ri, rj, dist, tag):
    """The 2D neck's :func:`grainsim_sinter.law.init`, and k_tw = k_st a^2 / 2 = pi a^4 G / (2 d)."""
    law.init(md, cs, k, ri, rj, dist, tag)
    a = cs[A, k]
    cs[KTW, k] = 0.5 * a * a * cs[KST, k]


@jit(inline="always")
def bend_vector(n1, n2):
    """(theta_b, theta): the bending angle from n1 to -n2 in [0, pi] and the rotation vector
    theta_b e, e = (n2 x n1) / |n2 x n1| (the zero vector when n1 = -n2)."""
    axis = cross(n2, n1)
    s = norm(axis)
    theta = math.atan2(s, -dot(n1, n2))
    return theta, scale(theta / s if s > 0.0 else 1.0, axis)


@jit(inline="always")
def displacements(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever):
    """(u, v, zeta, theta_b, theta, twist) of neck k (module docstring), twist = (phi, S, C)
    (grainsim.pointers3.twist_angle)."""
    h1, h2 = levers(cs, k, ri, rj, radius_lever)
    v, zeta = sliding_displacement(h1, h2, nc, n1, n2)
    theta_b, theta = bend_vector(n1, n2)
    return dist - cs[L0, k], v, zeta, theta_b, theta, twist_angle(nc, t1, t2)


@jit(inline="always")
def mode_energies(cs, k, u, zeta, theta_b, phi):
    """(stretching, shear, bending, twisting) energies of neck k."""
    return (0.5 * cs[KSS, k] * u * u, 0.5 * cs[KST, k] * dot(zeta, zeta), 0.5 * cs[KSR, k] * theta_b * theta_b,
            0.5 * cs[KTW, k] * phi * phi)


@jit
def book_break(led, e_ss, e_st, e_sr, e_tw):
    """Book a break: the whole stored energy to the channel of the mode with the largest energy."""
    total = e_ss + e_st + e_sr + e_tw
    if e_sr >= e_ss and e_sr >= e_st and e_sr >= e_tw:
        led[law.L_BREAK_ROLL] += total
        led[law.L_N_ROLL] += 1.0
    elif e_st >= e_ss and e_st >= e_tw:
        led[law.L_BREAK_SLIDE] += total
        led[law.L_N_SLIDE] += 1.0
    elif e_ss >= e_tw:
        led[law.L_BREAK_STRETCH] += total
        led[law.L_N_STRETCH] += 1.0
    else:
        led[L_BREAK_TWIST] += total
        led[L_N_TWIST] += 1.0


@jit
def force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Force and torques of neck k (grainsim.contact, "In 3D"), or its break (broken = 1)."""
    return neck_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, False)


@jit
def force_radius(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`force` with the grains' radii as shear levers (``shear_lever: radius``)."""
    return neck_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, True)


@jit
def neck_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever):
    """:func:`force` for either lever (grainsim_sinter.law.levers)."""
    u, v, zeta, theta_b, theta, twist = displacements(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever)
    e_ss, e_st, e_sr, e_tw = mode_energies(cs, k, u, zeta, theta_b, twist[0])
    e_neck = cs[ENECK, k]
    if e_ss >= e_neck or e_st >= e_neck or e_sr >= e_neck or e_tw >= e_neck:
        book_break(md[1], e_ss, e_st, e_sr, e_tw)
        return ZERO, ZERO, ZERO, 0, n1, n2, t1, t2, 1
    f, m1, m2 = neck_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, u, v, zeta, theta, twist[0], radius_lever)
    return f, m1, m2, 0, n1, n2, t1, t2, 0


@jit(inline="always")
def neck_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, u, v, zeta, theta, phi, radius_lever):
    """(f, m1, m2) of neck k from its displacements (:func:`displacements`)."""
    h1, h2 = levers(cs, k, ri, rj, radius_lever)
    f, m1, m2 = sliding_force(cs[KST, k], h1, h2, dist, nc, n1, n2, v, zeta)
    ft, mt1, mt2 = twisting_force(cs[KTW, k], dist, nc, t1, t2, phi)
    bend = scale(cs[KSR, k], theta)
    f = combine(1.0, add(f, ft), -cs[KSS, k] * u, nc)
    return f, add(add(m1, mt1), bend), sub(add(m2, mt2), bend)


@jit(inline="always")
def steady_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`force` of a neck that does not break this step (grainsim.contact, "In 3D"):
    (f, m1, m2, handled, 0.0).

    As the 2D neck's ``steady_force``: no branch, loop or libm call (the kernel vectorises
    it), the bending angle by the 2D half-angle series (:func:`grainsim.pointers.small_angle`
    of tan(theta_b / 2) = |n2 x n1| / (1 - n1 . n2), valid to theta_b = 0.1 rad) and the
    twist angle by :func:`grainsim.pointers3.small_twist_angle` (atan2's to a few ulp where
    valid); handled = False for a neck that breaks or bends or twists past either series."""
    return steady_neck(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, False)


@jit(inline="always")
def steady_force_radius(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`steady_force` with the grains' radii as shear levers (``shear_lever: radius``)."""
    return steady_neck(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, True)


@jit(inline="always")
def steady_neck(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever):
    """:func:`steady_force` for either lever (grainsim_sinter.law.levers)."""
    axis = cross(n2, n1)
    s = norm(axis)
    half = s / (1.0 - dot(n1, n2))
    theta_b = small_angle(half)
    theta = scale(theta_b / s if s > 0.0 else 1.0, axis)
    h1, h2 = levers(cs, k, ri, rj, radius_lever)
    v, zeta = sliding_displacement(h1, h2, nc, n1, n2)
    phi, _, _, small = small_twist_angle(nc, t1, t2)
    u = dist - cs[L0, k]
    e_ss, e_st, e_sr, e_tw = mode_energies(cs, k, u, zeta, theta_b, phi)
    e_neck = cs[ENECK, k]
    handled = (half <= 0.05) & small & (e_ss < e_neck) & (e_st < e_neck) & (e_sr < e_neck) & (e_tw < e_neck)
    f, m1, m2 = neck_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, u, v, zeta, theta, phi, radius_lever)
    return f, m1, m2, handled, 0.0


@jit
def energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Add the stored stretching, shear, bending and twisting energies of neck k into md[2]."""
    neck_energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, False)


@jit
def energy_radius(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`energy` with the grains' radii as shear levers (``shear_lever: radius``)."""
    neck_energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, True)


@jit
def neck_energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever):
    """:func:`energy` for either lever."""
    u, _, zeta, theta_b, _, twist = displacements(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, radius_lever)
    e_ss, e_st, e_sr, e_tw = mode_energies(cs, k, u, zeta, theta_b, twist[0])
    out = md[2]
    out[E_STRETCHING] += e_ss
    out[E_SLIDING] += e_st
    out[E_ROLLING] += e_sr
    out[E_TWISTING] += e_tw
