"""JKR non-sintered contact: the jitted force law (SPEC section 2).

Normal adhesion after Johnson, Kendall & Roberts as used by Dominik & Tielens
(1997) and Wada et al. (2007); rolling and sliding springs on the contact
pointers, cut at their critical displacements. Every force and torque is the
exact derivative of the stored energy

    U = U_N(a) - U_N(a0) + 1/2 k_r |xi|^2 + 1/2 k_t |zeta|^2,

so that without a spring cut or a contact change the total energy is conserved
to the order of the integrator.

2D geometry: the pointers n1, n2 are unit vectors; measured from -nc and +nc
they have angles a1 and a2. Then

    xi    = R* (n1 + n2),          |xi| = 2 R* |sin((a1 - a2)/2)|
    s     = zeta . t = R1 n1.t - R2 n2.t = -(R1 sin a1 + R2 sin a2)
    n1 x n2 = sin(a1 - a2)

with t = z x nc. A spring cut solves these closed forms for new angles, so the
cut displacement lands on its critical value exactly: a rolling cut keeps s,
a sliding cut keeps a1 - a2 (hence xi).

A cut books k_r xi_c (|xi| - xi_c) (and k_t u_c (|s| - u_c)), the work of the
constant force the cut spring exerts, as SPEC writes it, rather than the
drop 1/2 k (|xi|^2 - xi_c^2) of stored energy: velocity Verlet evaluates the
force after the cut, so the kinetic energy loses exactly the former and the
books close to O(dt^2); booking the latter leaves an O(dt) error.

Snap-in (parameter ``snap_in``). A contact forms at delta_f >= 0 on the
stable branch, holding U_N(delta_f) - U_N(delta_0) (0.607 F_c delta_c at
delta_f = 0) above equilibrium; ``form`` books it, negative, to
``contact_formation``. With ``motion`` (default) that energy stays in the
contact and becomes motion. With ``dissipated`` the contact is born in its
equilibrium state instead: slot OFFSET = delta_f - delta_0, the normal law
sees delta - OFFSET for the contact's life (zero force and zero stored
energy at formation, equilibrium and break shifted by OFFSET, pull-off force
and E_break unchanged relative to equilibrium), and the same energy is
booked, positive, to ``snap_in``. The ``*_dissipated`` functions are the
laws with the offset; the kernel compiles them only for that choice (see
:func:`grainsim_jkr.model.snap_in_functions`), so ``motion`` reads no
offset.
"""

from __future__ import annotations

import math

import numpy as np

from grainsim.jit import jit
from grainsim.pointers import pointer_angles, rotate, sliding_force, turn_angle, wrap

# Parameter vector (see model.pack). P_DAMPING, P_DT, P_HYSTERESIS, P_HYST_Q: read only by the
# laws of grainsim_jkr.losses (normal damping, adhesion hysteresis); P_DT is written by the simulation.
# P_ADHESION: the scene's adhesion scale (grainsim.simulation.Scene.adhesion_scale), 1 but where
# contacts see other radii than the grains' own.
(P_E_STAR, P_GAMMA, P_G, P_NU, P_XI_C, P_KT_FACTOR, P_SNAP_DISSIPATED, P_DAMPING, P_DT, P_HYSTERESIS, P_HYST_Q,
 P_ADHESION) = range(12)
N_PARAMS = 12

# Per-contact state slots (see model.SLOTS).
Y, A0, FC, D0, DC, KR, KT, UTC, RSTAR_ADH, INV_D0, RSTAR, OFFSET, COS_D, SIN_D, INV_H = range(15)
N_SLOTS = INV_H + 1

# Ledger entries (see model.LEDGER).
L_ROLL, L_SLIDE, L_BREAK, L_FORM, L_SNAP, L_BROKEN, L_FORMED, L_DAMPING, L_HYSTERESIS = range(9)
N_LEDGER = 9

# Elastic modes.
E_NORMAL, E_ROLLING, E_SLIDING = range(3)

Y_CRIT = 6.0 ** (-1.0 / 3.0)
"""sqrt(a/a0) at the break point, where d(delta)/da = 0."""

DC_OVER_D0 = 1.5 * 6.0 ** (-1.0 / 3.0)
"""delta_c / delta_0 = 3 / (2 6^(1/3)) = 0.8255, the same for every contact (see set_constants)."""

U_COEFF = 4.0 * 6.0 ** (1.0 / 3.0)
"""U_N = F_c delta_c U_COEFF [(4/5) x^5 - (4/3) x^(7/2) + (1/3) x^2], x = a/a0."""


@jit
def jkr_shape(y):
    """(4/5) x^5 - (4/3) x^(7/2) + (1/3) x^2 with x = y^2, the shape of U_N."""
    y2 = y * y
    y4 = y2 * y2
    return 0.8 * y4 * y4 * y2 - (4.0 / 3.0) * y4 * y2 * y + y4 / 3.0


E_BREAK_COEFF = U_COEFF * (
    (0.8 * 6.0 ** (-10.0 / 3.0) - (4.0 / 3.0) * 6.0 ** (-7.0 / 3.0) + 6.0 ** (-4.0 / 3.0) / 3.0) + 0.2
)
"""E_break / (F_c delta_c) = U_N(x_c) - U_N(1) = 1.5426 (x_c = 6^(-2/3))."""

FORM_COEFF = U_COEFF * (jkr_shape.py_func((2.0 / 3.0) ** (1.0 / 3.0)) + 0.2)
"""(U_N(x_f) - U_N(1)) / (F_c delta_c) = 0.607: the energy above equilibrium a contact holds
when it forms at delta = 0, where x_f^(3/2) = 2/3 (SPEC section 5's 0.61)."""


@jit
def normal_energy(fc, dc, y):
    """Stored normal energy U_N(x) - U_N(1), zero at equilibrium (x = a/a0 = 1)."""
    return fc * dc * U_COEFF * (jkr_shape(y) + 0.2)


@jit
def contact_root(d, y):
    """sqrt(a/a0) on the stable branch, from delta/delta_0 = 3 y^4 - 2 y.

    Newton from the warm start ``y``. The residual is convex, so from the right
    of the root Newton descends monotonically; a start left of it is thrown
    to the right in one step. Valid for d >= -1.5 6^(-1/3) (the break point).
    Newton converges quadratically: after a step h the error is about
    g''/(2 g') h^2 = 18 y^2 h^2 / g', so the loop stops once that is below
    1e-13 y; from the previous step's root that takes one step for 90 % of
    the contacts of a collision, two for 9 %, three for 1 % (g' -> 0 at the
    break point, where the test asks for smaller steps).
    """
    if y <= Y_CRIT * (1.0 + 1e-9):
        y = 1.0 + max(d, 0.0)
    for _ in range(60):
        y, converged = newton_step(d, y)
        if y < Y_CRIT:
            y = Y_CRIT * (1.0 + 1e-9)
        elif converged:
            break
    return y


@jit
def newton_step(d, y):
    """One Newton step for 3 y^4 - 2 y = d from y: (new y, converged to 1e-13 y).

    1/g' is taken before the residual: the division then depends on the
    warm start only, not on d, and runs while d is computed (measured: -0.3
    ns per contact).
    """
    y3 = y * y * y
    gp = 12.0 * y3 - 2.0
    inv_gp = 1.0 / gp
    step = (3.0 * y3 * y - 2.0 * y - d) * inv_gp
    y -= step
    return y, 18.0 * y * step * step <= 1e-13 * gp


@jit
def set_constants(cs, k, p, rstar):
    """Derived JKR quantities of contact k for an adhesive reduced radius rstar."""
    e_star = p[P_E_STAR]
    gamma = p[P_GAMMA]
    a0 = (9.0 * math.pi * gamma * rstar * rstar / e_star) ** (1.0 / 3.0)
    fc = 3.0 * math.pi * gamma * rstar
    cs[A0, k] = a0
    cs[FC, k] = fc
    cs[D0, k] = a0 * a0 / (3.0 * rstar)
    cs[DC, k] = a0 * a0 / (2.0 * 6.0 ** (1.0 / 3.0) * rstar)
    cs[KR, k] = 4.0 * fc / rstar
    cs[KT, k] = p[P_KT_FACTOR] * 8.0 * p[P_G] * a0 / (2.0 - p[P_NU])
    cs[UTC, k] = (2.0 - p[P_NU]) * a0 / (16.0 * math.pi)
    cs[RSTAR_ADH, k] = rstar
    cs[INV_D0, k] = 3.0 * rstar / (a0 * a0)


@jit
def form(md, cs, k, ri, rj, dist, rstar_adh):
    """Start contact k with adhesive radius rstar_adh; book the energy its formation releases.

    ``snap_in: dissipated`` (module docstring): born in equilibrium, the
    released energy booked to ``snap_in`` as well.
    """
    set_constants(cs, k, md[0], rstar_adh)
    cs[RSTAR, k] = ri * rj / (ri + rj)
    cs[COS_D, k], cs[SIN_D, k], cs[INV_H, k] = cut_constants(ri, rj, cs[RSTAR, k], md[0][P_XI_C])
    born(md, cs, k, ri + rj - dist, OFFSET)


@jit(inline="always")
def born(md, cs, k, delta, offset_slot):
    """The normal state of contact k formed at overlap delta, and its books: the released
    energy to ``contact_formation`` (negative); with ``snap_in: dissipated`` (module docstring)
    born in equilibrium, delta - delta_0 kept in ``offset_slot`` and the energy booked to
    ``snap_in`` as well. Shared with the 3D law, whose offset slot is another."""
    y = contact_root(delta * cs[INV_D0, k], 0.0)
    released = normal_energy(cs[FC, k], cs[DC, k], y)
    led = md[1]
    led[L_FORM] -= released
    if md[0][P_SNAP_DISSIPATED] != 0.0:
        cs[offset_slot, k] = delta - cs[D0, k]
        cs[Y, k] = 1.0
        led[L_SNAP] += released
    else:
        cs[Y, k] = y
    led[L_FORMED] += 1.0


@jit
def init(md, cs, k, ri, rj, dist, tag):
    """A new JKR contact between grains of radii ri, rj (their adhesion scaled by P_ADHESION)."""
    form(md, cs, k, ri, rj, dist, md[0][P_ADHESION] * (ri * rj / (ri + rj)))


@jit
def nearest_root(base, phase, current):
    """The solution of sin(x + phase) = sin(base) closest to ``current``."""
    first = wrap(base - phase - current)
    second = wrap(math.pi - base - phase - current)
    return current + (first if abs(first) <= abs(second) else second)


@jit
def cut_constants(r1, r2, rstar, xi_c):
    """(cos D, |sin D|, 1/h) of a contact's rolling cut (see :func:`rolling_cut`)."""
    half = 0.5 * xi_c / rstar  # sin(D / 2)
    cos_d = 1.0 - 2.0 * half * half
    sin_d = 2.0 * half * math.sqrt(1.0 - half * half)
    p = r1 * cos_d + r2
    q = r1 * sin_d
    return cos_d, sin_d, 1.0 / math.sqrt(p * p + q * q)


@jit(inline="always")
def rolling_cut(r1, r2, cos_d, sin_d, inv_h, ncx, ncy, n1x, n1y, n2x, n2y):
    """World pointers (n1, n2) after a rolling cut: |xi| = xi_c exactly, s unchanged.

    In complex numbers, e1 = n1 / (-nc) = exp(i a1) and e2 = n2 / nc = exp(i a2).
    The cut sets a1 - a2 = D, |D| = 2 asin(xi_c / 2R*) with the sign of
    a1 - a2, and keeps S = R1 sin a1 + R2 sin a2: with e1 = e2 exp(iD),
    S = Im(e2 (p + i q)), p + i q = R1 exp(iD) + R2, so w = e2 (p + i q) / h
    (h = |p + i q|) has Im w = S / h, and of its two unit solutions the one
    nearer the current w (the same sign of Re w) is the smallest turn.
    cos D, |sin D| and 1/h are the contact's constants (:func:`cut_constants`).
    One square root, no libm call and no branch: the steady pass takes it,
    vectorised. The angle form of the same cut (Wada et al.'s correction
    solved exactly) needs asin, atan2 and sin.
    """
    e1x = -(n1x * ncx + n1y * ncy)
    e1y = n1x * ncy - n1y * ncx
    e2x = n2x * ncx + n2y * ncy
    e2y = n2y * ncx - n2x * ncy
    sin_d = math.copysign(sin_d, e1y * e2x - e1x * e2y)
    p = r1 * cos_d + r2
    q = r1 * sin_d
    wi = min(1.0, max(-1.0, (r1 * e1y + r2 * e2y) * inv_h))
    wr = math.copysign(math.sqrt(1.0 - wi * wi), e2x * p - e2y * q)
    f2x = (wr * p + wi * q) * inv_h
    f2y = (wi * p - wr * q) * inv_h
    f1x = f2x * cos_d - f2y * sin_d
    f1y = f2x * sin_d + f2y * cos_d
    return -(f1x * ncx - f1y * ncy), -(f1x * ncy + f1y * ncx), f2x * ncx - f2y * ncy, f2x * ncy + f2y * ncx


@jit(inline="always")
def rolled(cs, k, xi_c, ri, rj, xi2, ncx, ncy, n1x, n1y, n2x, n2y):
    """(rolls, n1x, n1y, n2x, n2y, loss): the pointers after the rolling cut when
    |xi| > xi_c (else as they are) and the energy the cut dissipates,
    k_r xi_c (|xi| - xi_c). Selects, not branches: vectorised in the steady pass."""
    m1x, m1y, m2x, m2y = rolling_cut(ri, rj, cs[COS_D, k], cs[SIN_D, k], cs[INV_H, k], ncx, ncy, n1x, n1y, n2x, n2y)
    rolls = xi2 > xi_c * xi_c
    loss = cs[KR, k] * xi_c * (math.sqrt(xi2) - xi_c)
    return (
        rolls, m1x if rolls else n1x, m1y if rolls else n1y, m2x if rolls else n2x, m2y if rolls else n2y,
        loss if rolls else 0.0,
    )


@jit
def sliding_cut(a1, a2, r1, r2, s_target):
    """Common pointer rotation that puts s at s_target exactly and keeps a1 - a2."""
    p = r1 * math.cos(a1) + r2 * math.cos(a2)
    q = r1 * math.sin(a1) + r2 * math.sin(a2)
    h = math.hypot(p, q)
    c = nearest_root(math.asin(min(1.0, max(-1.0, -s_target / h))), math.atan2(q, p), 0.0)
    return c


@jit
def rolling_sliding(rstar, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y):
    """(|xi|^2, s): squared rolling displacement and signed sliding displacement."""
    sx = n1x + n2x
    sy = n1y + n2y
    xi2 = rstar * rstar * (sx * sx + sy * sy)
    s = ri * (-n1x * ncy + n1y * ncx) - rj * (-n2x * ncy + n2y * ncx)
    return xi2, s


@jit
def tangential_energy(cs, k, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y):
    """1/2 k_r |xi|^2 + 1/2 k_t s^2 of contact k."""
    xi2, s = rolling_sliding(cs[RSTAR, k], ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    return 0.5 * cs[KR, k] * xi2 + 0.5 * cs[KT, k] * s * s


@jit
def normal_force(cs, k, delta):
    """JKR normal force of contact k at overlap delta; updates its root sqrt(a/a0)."""
    y = contact_root(delta * cs[INV_D0, k], cs[Y, k])
    cs[Y, k] = y
    y3 = y * y * y
    return 4.0 * cs[FC, k] * (y3 * y3 - y3)


@jit
def spring_torques(cs, k, s, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """(ft, m1, m2) of the sliding spring at s and the rolling spring at the pointers n1, n2."""
    ft, m1, m2 = sliding_force(cs[KT, k], s, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
    # Rolling: U_r = 1/2 k_r R*^2 |n1 + n2|^2 depends on the angles only.
    rstar = cs[RSTAR, k]
    roll = cs[KR, k] * rstar * rstar * (n1x * n2y - n1y * n2x)
    return ft, m1 - roll, m2 + roll


@jit(inline="always")
def steady_force(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`force` of a contact that neither breaks nor slides past u_t_c this step.

    Returns (fn, ft, m1, m2, handled, y, rolls, n1x, n1y, n2x, n2y, loss):
    y the new root (slot Y); rolls whether the rolling spring was cut, the
    pointers after the cut and the energy it dissipated (see :func:`rolled`).
    Three Newton steps from the previous root: two suffice while the
    overlap changes slowly (99 % of the contacts just after the aggregates
    touch at 10 m/s, see :func:`contact_root`), not in the hot fragments of
    a hard collision, where it changes by ~0.5 % of delta_0 per step (2 x
    1024 BCCA at 30 m/s, late: half the contacts need a third step, none a
    fourth). Every test folds into
    ``handled``, so there is no branch, loop or call and the kernel
    vectorises it. handled = False for a break, a sliding cut or a root not
    converged: the kernel then calls :func:`force`. The rolling cut is
    here because in a hard collision it is common: at 30 m/s up to 5 % of
    the contacts roll past xi_c at every step.
    """
    return steady_law(md, cs, k, ri + rj - dist, False, True, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)


@jit(inline="always")
def steady_plain(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`steady_force` of a contact that needs no spring cut either: a contact rolling
    past xi_c is declined (handled = False), the kernel then gives it to :func:`steady_force`.
    For every contact it handles, the same numbers bit for bit. The common path of the
    steady pass: without the rolling cut's arithmetic (measured: 2 x 1024 BCCA at 3.2 m/s,
    where 6 of 2066 contacts roll past xi_c per step, the cut in the steady pass cost
    13 % per contact-step, docs/performance.md)."""
    return steady_law(md, cs, k, ri + rj - dist, False, False, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)


@jit(inline="always")
def steady_cut_due(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """Whether contact k rolls past xi_c, so that :func:`steady_plain` (and its
    ``dissipated`` twin: the test does not read the normal offset) declines it for the
    rolling cut: the test of :func:`steady_law`, without the rest of the law. The kernel
    counts it over a block to choose the block's path (grainsim.kernel.template.steady_forces)."""
    xi_c = md[0][P_XI_C]
    xi2, _ = rolling_sliding(cs[RSTAR, k], ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    return xi2 > xi_c * xi_c


@jit(inline="always")
def steady_plain_dissipated(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`steady_plain` of a contact born in equilibrium (``snap_in: dissipated``)."""
    return steady_law(md, cs, k, ri + rj - dist - cs[OFFSET, k], True, False, ri, rj, dist, ncx, ncy, n1x, n1y, n2x,
                      n2y)


@jit(inline="always")
def steady_force_dissipated(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`steady_force` of a contact born in equilibrium (``snap_in: dissipated``).

    The break test is made on delta / delta_0, a hair on the safe side (1e-9): reading the
    slot DC as well as OFFSET is one row stream too many, and LLVM no longer vectorises the
    loop (measured: 1.3x slower contact pass). A contact that close to its break goes to
    :func:`force`, which tests delta < -delta_c exactly.
    """
    return steady_law(md, cs, k, ri + rj - dist - cs[OFFSET, k], True, True, ri, rj, dist, ncx, ncy, n1x, n1y, n2x,
                      n2y)


@jit(inline="always")
def steady_law(md, cs, k, delta, relative_break, cuts, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`steady_force` with the normal law at overlap ``delta``. The break test is
    delta >= -delta_c, or with ``relative_break`` (a constant of the caller) the test on
    delta / delta_0 of :func:`steady_force_dissipated`. Without ``cuts`` (a constant of the
    caller) a rolling contact is declined instead of cut (:func:`steady_plain`)."""
    d = delta * cs[INV_D0, k]
    y0 = cs[Y, k]
    y1, _ = newton_step(d, y0)
    y2, _ = newton_step(d, y1)
    y, converged = newton_step(d, y2)
    xi_c = md[0][P_XI_C]
    rstar = cs[RSTAR, k]
    xi2, _ = rolling_sliding(rstar, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    if cuts:
        rolls, n1x, n1y, n2x, n2y, loss = rolled(cs, k, xi_c, ri, rj, xi2, ncx, ncy, n1x, n1y, n2x, n2y)
    else:
        rolls, loss = False, 0.0
    _, s = rolling_sliding(rstar, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    handled = (
        (cuts or xi2 <= xi_c * xi_c)
        & ((d >= -DC_OVER_D0 * (1.0 - 1e-9)) if relative_break else (delta >= -cs[DC, k]))
        & (abs(s) <= cs[UTC, k]) & converged
        & (y0 > Y_CRIT * (1.0 + 1e-9)) & (y1 >= Y_CRIT) & (y2 >= Y_CRIT) & (y >= Y_CRIT)
    )
    y3 = y * y * y
    fn = 4.0 * cs[FC, k] * (y3 * y3 - y3)
    ft, m1, m2 = spring_torques(cs, k, s, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
    return fn, ft, m1, m2, handled, y, rolls, n1x, n1y, n2x, n2y, loss


@jit(inline="always")
def force(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """Force and torques of contact k; cuts the springs past their critical values."""
    return force_law(md, cs, k, ri + rj - dist, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)


@jit(inline="always")
def force_dissipated(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`force` of a contact born in equilibrium (``snap_in: dissipated``)."""
    return force_law(md, cs, k, ri + rj - dist - cs[OFFSET, k], ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)


@jit(inline="always")
def force_law(md, cs, k, delta, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`force` with the normal law at overlap ``delta``."""
    led = md[1]
    fc = cs[FC, k]
    dc = cs[DC, k]
    if delta < -dc:
        # The rolling and sliding springs' stored energy goes with the contact.
        led[L_BREAK] += E_BREAK_COEFF * fc * dc + tangential_energy(cs, k, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
        led[L_BROKEN] += 1.0
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1
    fn = normal_force(cs, k, delta)
    ft, m1, m2, dth1, dth2 = spring_law(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
    return fn, ft, m1, m2, dth1, dth2, 0


@jit(inline="always")
def spring_law(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """(ft, m1, m2, dth1, dth2) of the rolling and sliding springs of contact k, cut past their
    critical values (the cuts booked in md[1])."""
    led = md[1]
    rstar = cs[RSTAR, k]
    xi_c = md[0][P_XI_C]
    u_c = cs[UTC, k]
    dth1 = 0.0
    dth2 = 0.0
    xi2, s = rolling_sliding(rstar, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    if xi2 > xi_c * xi_c:
        _, m1x, m1y, m2x, m2y, loss = rolled(cs, k, xi_c, ri, rj, xi2, ncx, ncy, n1x, n1y, n2x, n2y)
        dth1 = turn_angle(n1x, n1y, m1x, m1y)
        dth2 = turn_angle(n2x, n2y, m2x, m2y)
        led[L_ROLL] += loss
        n1x, n1y, n2x, n2y = m1x, m1y, m2x, m2y
        _, s = rolling_sliding(rstar, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    if abs(s) > u_c:
        a1, a2 = pointer_angles(ncx, ncy, n1x, n1y, n2x, n2y)
        s_new = math.copysign(u_c, s)
        c = sliding_cut(a1, a2, ri, rj, s_new)
        led[L_SLIDE] += cs[KT, k] * u_c * (abs(s) - u_c)
        dth1 += c
        dth2 += c
        s = s_new
        n1x, n1y = rotate(n1x, n1y, c)
        n2x, n2y = rotate(n2x, n2y, c)
    ft, m1, m2 = spring_torques(cs, k, s, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
    return ft, m1, m2, dth1, dth2


@jit
def energy(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """Add the stored normal, rolling and sliding energies of contact k into md[2]."""
    energy_law(md, cs, k, ri + rj - dist, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)


@jit
def energy_dissipated(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`energy` of a contact born in equilibrium (``snap_in: dissipated``)."""
    energy_law(md, cs, k, ri + rj - dist - cs[OFFSET, k], ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)


@jit
def energy_law(md, cs, k, delta, ri, rj, ncx, ncy, n1x, n1y, n2x, n2y):
    """:func:`energy` with the normal law at overlap ``delta``."""
    out = md[2]
    y = contact_root(delta * cs[INV_D0, k], cs[Y, k])
    out[E_NORMAL] += normal_energy(cs[FC, k], cs[DC, k], y)
    xi2, s = rolling_sliding(cs[RSTAR, k], ri, rj, ncx, ncy, n1x, n1y, n2x, n2y)
    out[E_ROLLING] += 0.5 * cs[KR, k] * xi2
    out[E_SLIDING] += 0.5 * cs[KT, k] * s * s


def params_vector(
    material, xi_c: float, kt_factor: float, snap_dissipated: bool, damping_time: float = 0.0, hysteresis: float = 0.0,
    adhesion: float = 1.0,
) -> np.ndarray:
    """The float64 parameter vector the jitted functions read (P_DT is left for the simulation:
    :attr:`grainsim.contact.ContactModel.time_step_param`). The damping coefficient is
    2 T_vis E* / (nu_1 nu_2) (grainsim_jkr.losses)."""
    vec = np.zeros(N_PARAMS)
    vec[P_ADHESION] = adhesion
    vec[P_DAMPING] = 2.0 * damping_time * material.E_star / material.nu**2 if damping_time > 0.0 else 0.0
    vec[P_HYSTERESIS] = hysteresis
    vec[P_HYST_Q] = (1.0 + hysteresis) ** (1.0 / 3.0)
    vec[P_E_STAR] = material.E_star
    vec[P_GAMMA] = material.gamma
    vec[P_G] = material.G
    vec[P_NU] = material.nu
    vec[P_XI_C] = xi_c
    vec[P_KT_FACTOR] = kt_factor
    vec[P_SNAP_DISSIPATED] = 1.0 if snap_dissipated else 0.0
    return vec
