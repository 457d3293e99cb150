"""JKR non-sintered contact in 3D: the jitted force law (docs/physics.md, "3D").

The contact-pointer formalism of Dominik & Tielens (1997) and Wada et al.
(2007): each grain keeps body-frame unit pointers, n1 on grain i and n2 on
grain j (-nc and +nc at formation), and the twisting pointers t1, t2 (one
unit vector perpendicular to nc at formation, on both grains). With
R* = ri rj / (ri + rj) and v = ri n1 - rj n2 the stored energy is

    U = U_N(a) - U_N(a0) + 1/2 k_r |xi|^2 + 1/2 k_s |zeta|^2 + 1/2 k_tw phi^2,
    xi   = R* (n1 + n2)                                    (rolling)
    zeta = v - (v . nc) nc                                 (sliding)
    phi  = atan2(nc . (t1 x t2), t1 . t2 - (t1 . nc)(t2 . nc))   (twisting)

phi is the angle about nc from t1 to t2 in the plane perpendicular to nc. The
normal law and k_r, k_s, u_s_c are the 2D law's (grainsim_jkr.law, the same
slots and parameters); k_tw = (16/3) G a0^3 and phi_c = 1/(16 pi) are
Dominik & Tielens' twisting constants, as Wada et al. (2007) use them.
Every force and torque is minus the gradient of U: a turn of grain i by
d theta moves n1 and t1 by d theta x n1, d theta x t1, so its torque is
-(n1 x dU/dn1 + t1 x dU/dt1); U depends on the positions through nc and the
distance only. U does not change when everything turns together, so the
angular momentum is conserved.

Spring cuts, each landing its displacement on its critical value exactly:

* rolling, |xi| > xi_c: n1, n2 turned in their own plane, symmetrically about
  their bisector, to |n1 + n2| = xi_c / R* (closed form, no trigonometry),
  then both turned together by the smallest rotation that gives zeta back its
  value (a common turn keeps |xi|): the cut changes xi only;
* sliding, |zeta| > u_s_c: n1, n2 turned together (|xi| kept) by the
  smallest rotation that takes v to (u_s_c / |zeta|) zeta + A nc, |A| fixed by |v|;
* twisting, |phi| > phi_c: t1 turned about nc by |phi| - phi_c towards t2.

Each books the work of the constant force or torque of its cut spring,
k xi_c (|xi| - xi_c) and alike, as the 2D law does (grainsim_jkr.law).

``snap_in: dissipated`` is the 2D law's (grainsim_jkr.law, "Snap-in"): ``form``
books the released energy to ``snap_in`` as well and keeps delta_f - delta_0 in
the slot OFFSET; ``force_dissipated`` and ``energy_dissipated`` see the normal
law at delta - OFFSET. The kernel compiles them, and the slot, only for that
choice (grainsim_jkr.model.law3d_functions).
"""

from __future__ import annotations

import math

from grainsim.jit import jit
from grainsim.pointers3 import (
    sliding_displacement, sliding_force, small_twist_angle, twist_angle, twisting_force,
)
from grainsim.vectors3 import add, combine, cross, dot, norm, perpendicular, scale, sub, turn_about, turn_towards
from grainsim_jkr.law import (
    DC, E_BREAK_COEFF, FC, INV_D0, KR, KT, L_BREAK, L_BROKEN, L_ROLL, L_SLIDE, N_LEDGER, P_ADHESION, P_G, P_XI_C, RSTAR,
    UTC,
    A0, Y, Y_CRIT, born, contact_root, newton_step, normal_energy, normal_force, set_constants,
)

KTW = RSTAR + 1
"""Slot of the twisting stiffness k_tw (after the 2D law's slots up to ``rstar``)."""
N_SLOTS = KTW + 1
OFFSET = N_SLOTS
"""Slot of delta_form - delta_0 of a contact born in equilibrium (``snap_in: dissipated``): compiled
only for that choice (grainsim_jkr.model.law3d_slots), after the slots every 3D JKR contact has."""

L_TWIST = N_LEDGER
"""Ledger entry ``twisting_friction``, after the 2D law's entries."""

E_NORMAL, E_ROLLING, E_SLIDING, E_TWISTING = range(4)

TWIST_FACTOR = 16.0 / 3.0
"""k_tw = TWIST_FACTOR G a0^3 (Dominik & Tielens 1997; Wada et al. 2007)."""

PHI_C = 1.0 / (16.0 * math.pi)
"""Critical twisting angle (rad), Dominik & Tielens (1997), as Wada et al. (2007)."""

ZERO = (0.0, 0.0, 0.0)


@jit
def form(md, cs, k, ri, rj, dist, rstar_adh):
    """Start contact k with adhesive reduced radius rstar_adh (the 2D law's constants from it,
    k_tw from its a0; the pointer geometry keeps the true R*); books the energy its formation
    releases. The 3D counterpart of ``grainsim_jkr.law.form``, which the rough contact calls too."""
    p = md[0]
    set_constants(cs, k, p, rstar_adh)
    cs[RSTAR, k] = ri * rj / (ri + rj)
    a0 = cs[A0, k]
    cs[KTW, k] = TWIST_FACTOR * p[P_G] * a0 * a0 * a0
    born(md, cs, k, ri + rj - dist, OFFSET)


@jit
def init(md, cs, k, ri, rj, dist, tag):
    """A new 3D JKR contact: the 2D law's constants, k_tw; books the energy its formation releases."""
    form(md, cs, k, ri, rj, dist, md[0][P_ADHESION] * (ri * rj / (ri + rj)))


@jit(inline="always")
def displacements(rstar, ri, rj, nc, n1, n2, t1, t2):
    """(xi, v, zeta, twist) of the module docstring, twist = (phi, S, C)
    (grainsim.pointers3.twist_angle)."""
    xi = scale(rstar, add(n1, n2))
    v, zeta = sliding_displacement(ri, rj, nc, n1, n2)
    return xi, v, zeta, twist_angle(nc, t1, t2)


@jit
def spring_energies(cs, k, ri, rj, nc, n1, n2, t1, t2):
    """(rolling, sliding, twisting) stored energies of contact k."""
    xi, _, zeta, twist = displacements(cs[RSTAR, k], ri, rj, nc, n1, n2, t1, t2)
    phi = twist[0]
    return 0.5 * cs[KR, k] * dot(xi, xi), 0.5 * cs[KT, k] * dot(zeta, zeta), 0.5 * cs[KTW, k] * phi * phi


@jit
def rolling_cut(rstar, xi_c, ri, rj, nc, n1, n2):
    """The pointers after a rolling cut: |xi| = xi_c, zeta unchanged (module docstring)."""
    zeta = perpendicular(combine(ri, n1, -rj, n2), nc)
    m = add(n1, n2)
    p = sub(n1, n2)
    b = scale(1.0 / norm(m), m)
    c = scale(1.0 / norm(p), p)
    h = 0.5 * xi_c / rstar
    g = math.sqrt(1.0 - h * h)
    n1 = combine(h, b, g, c)
    n2 = combine(h, b, -g, c)
    return common_turn(ri, rj, nc, n1, n2, zeta)


@jit
def common_turn(ri, rj, nc, n1, n2, zeta):
    """n1, n2 turned together by the smallest rotation that gives them the sliding displacement
    ``zeta`` (perpendicular to nc), keeping v . nc's sign."""
    v = combine(ri, n1, -rj, n2)
    along = math.copysign(math.sqrt(max(dot(v, v) - dot(zeta, zeta), 0.0)), dot(v, nc))
    target = combine(1.0, zeta, along, nc)
    return turn_towards(n1, v, target), turn_towards(n2, v, target)


@jit(inline="always")
def spring_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, v, zeta, phi):
    """(f, m1, m2): the force on grain i and the torques of the rolling, sliding and twisting
    springs, minus the gradient of their energy (module docstring); v, zeta and the twist
    angle phi are these pointers' (:func:`displacements`)."""
    rstar = cs[RSTAR, k]
    kr = cs[KR, k] * rstar * rstar
    roll = scale(kr, cross(n1, n2))
    f, m1, m2 = sliding_force(cs[KT, k], ri, rj, dist, nc, n1, n2, v, zeta)
    ft, mt1, mt2 = twisting_force(cs[KTW, k], dist, nc, t1, t2, phi)
    return add(f, ft), add(sub(m1, roll), mt1), add(add(m2, roll), mt2)


@jit
def force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Force and torques of contact k (grainsim.contact, "In 3D"); cuts the springs past
    their critical values and breaks the contact past -delta_c."""
    return force_at(md, cs, k, ri + rj - dist, ri, rj, dist, nc, n1, n2, t1, t2)


@jit
def force_dissipated(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`force` of a contact born in equilibrium (``snap_in: dissipated``)."""
    return force_at(md, cs, k, ri + rj - dist - cs[OFFSET, k], ri, rj, dist, nc, n1, n2, t1, t2)


@jit(inline="always")
def force_at(md, cs, k, delta, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`force` with the normal law at overlap ``delta``."""
    led = md[1]
    fc = cs[FC, k]
    dc = cs[DC, k]
    if delta < -dc:
        er, es, et = spring_energies(cs, k, ri, rj, nc, n1, n2, t1, t2)
        led[L_BREAK] += E_BREAK_COEFF * fc * dc + er + es + et
        led[L_BROKEN] += 1.0
        return ZERO, ZERO, ZERO, 0, n1, n2, t1, t2, 1
    fn = normal_force(cs, k, delta)
    rstar = cs[RSTAR, k]
    xi_c = md[0][P_XI_C]
    u_c = cs[UTC, k]
    cut = 0
    # The displacements once, computed again after a cut only for the pointers it turned.
    xi, v, zeta, twist = displacements(rstar, ri, rj, nc, n1, n2, t1, t2)
    rolling = norm(xi)
    if rolling > xi_c:
        n1, n2 = rolling_cut(rstar, xi_c, ri, rj, nc, n1, n2)
        led[L_ROLL] += cs[KR, k] * xi_c * (rolling - xi_c)
        cut = 1
    sliding = norm(zeta)
    if sliding > u_c:
        n1, n2 = common_turn(ri, rj, nc, n1, n2, scale(u_c / sliding, zeta))
        led[L_SLIDE] += cs[KT, k] * u_c * (sliding - u_c)
        cut = 1
    if cut:
        v, zeta = sliding_displacement(ri, rj, nc, n1, n2)
    phi = twist[0]
    if abs(phi) > PHI_C:
        turn = phi - math.copysign(PHI_C, phi)
        t1 = turn_about(t1, nc, math.cos(turn), math.sin(turn))
        led[L_TWIST] += cs[KTW, k] * PHI_C * (abs(phi) - PHI_C)
        cut = 1
        phi = twist_angle(nc, t1, t2)[0]
    f, m1, m2 = spring_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, v, zeta, phi)
    return combine(1.0, f, fn, nc), m1, m2, cut, n1, n2, t1, t2, 0


@jit(inline="always")
def steady_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`force` of a contact that neither breaks nor has a spring cut this step
    (grainsim.contact, "In 3D"): (f, m1, m2, handled, y), y the new root (slot Y).

    As the 2D law's ``steady_force``: the root by three Newton steps from the previous one
    (:func:`force` iterates to convergence: the forces agree to 1e-12, not bit for bit), every
    test folded into ``handled`` (no branch, loop or call: the kernel vectorises it), and
    handled = False for a break, a cut of any spring or a root not converged. The twist angle
    is the series of :func:`grainsim.pointers3.small_twist_angle` (atan2's to a few ulp):
    past its range the contact is twisted past phi_c and declined anyway."""
    delta = ri + rj - dist
    d = delta * cs[INV_D0, k]
    y0 = cs[Y, k]
    y1, _ = newton_step(d, y0)
    y2, _ = newton_step(d, y1)
    y, converged = newton_step(d, y2)
    xi = scale(cs[RSTAR, k], add(n1, n2))
    v, zeta = sliding_displacement(ri, rj, nc, n1, n2)
    phi, _, _, small = small_twist_angle(nc, t1, t2)
    # The springs' tests on the squares, as in 2D: no square roots in the vectorised loop.
    xi_c = md[0][P_XI_C]
    u_c = cs[UTC, k]
    handled = (
        (delta >= -cs[DC, k]) & converged
        & (y0 > Y_CRIT * (1.0 + 1e-9)) & (y1 >= Y_CRIT) & (y2 >= Y_CRIT) & (y >= Y_CRIT)
        & (dot(xi, xi) <= xi_c * xi_c) & (dot(zeta, zeta) <= u_c * u_c) & small & (abs(phi) <= PHI_C)
    )
    y3 = y * y * y
    fn = 4.0 * cs[FC, k] * (y3 * y3 - y3)
    f, m1, m2 = spring_forces(cs, k, ri, rj, dist, nc, n1, n2, t1, t2, v, zeta, phi)
    return combine(1.0, f, fn, nc), m1, m2, handled, y


@jit
def energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Add the stored normal, rolling, sliding and twisting energies of contact k into md[2]."""
    energy_at(md, cs, k, ri + rj - dist, ri, rj, nc, n1, n2, t1, t2)


@jit
def energy_dissipated(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """:func:`energy` of a contact born in equilibrium (``snap_in: dissipated``)."""
    energy_at(md, cs, k, ri + rj - dist - cs[OFFSET, k], ri, rj, nc, n1, n2, t1, t2)


@jit(inline="always")
def energy_at(md, cs, k, delta, ri, rj, nc, n1, n2, t1, t2):
    """:func:`energy` with the normal law at overlap ``delta``."""
    out = md[2]
    y = contact_root(delta * cs[INV_D0, k], cs[Y, k])
    out[E_NORMAL] += normal_energy(cs[FC, k], cs[DC, k], y)
    er, es, et = spring_energies(cs, k, ri, rj, nc, n1, n2, t1, t2)
    out[E_ROLLING] += er
    out[E_SLIDING] += es
    out[E_TWISTING] += et
