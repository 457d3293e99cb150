"""Rough neck in 3D: the 3D JKR contact on the scar caps of broken sintered necks.

As in 2D (:mod:`grainsim_rough.law`), only what differs from the JKR law is
here; force and energy are ``grainsim_jkr.law3d``'s own functions. A scar on a
sphere is a spherical cap: its centre, a body-frame unit vector (the broken
contact's pointer on that grain), and its angular half-width (the 2D scar's
asin(a / R0), from the breaking model's ``site_halfwidth``).

* ``on_break`` records a cap on both grains of a broken contact (any model
  with ``site_halfwidth``), centred on the contact pointers n1 (on i) and n2
  (on j) in their grains' body frames;
* ``claim`` tags a new contact whose contact point lies in a cap: the angle
  between the point's body-frame direction u and the cap centre c is at most
  the half-width (the 2D rule |wrap(a - c)| <= half-width, the angle on the
  circle, is the great-circle angle on the sphere), 1 rough on grain i, 2 on
  grain j, 3 on both;
* ``init`` opens a 3D JKR contact (``grainsim_jkr.law3d.form``) with the 2D
  law's adhesive reduced radius (:func:`grainsim_rough.law.adhesive_rstar`).

The angle is atan2(|u x c|, u . c): exact at every angle (acos loses half the
digits near 0 and pi) and blind to the vectors' lengths, so a centre a few
ulp off unit length changes nothing.

What uses R_rough and what the true radii is as in 2D, with the 3D law's
k_tw = (16/3) G a0^3 from the rough a0 like k_t and u_t_c.

Data tuple: ``(params, ledger, elastic, caps, ncaps)``: params and ledger as in
2D except that the 3D JKR law's ``twisting_friction`` comes right after the
JKR entries (its functions write it there), before the two site counts; caps
(N, max_sites, 4) holds (centre x, y, z, half-width) per grain and ncaps (N,)
how many.
"""

from __future__ import annotations

import math

from grainsim.jit import jit
from grainsim.vectors3 import cross, dot, norm
from grainsim_jkr.law3d import L_TWIST, form
from grainsim_rough.law import adhesive_rstar, tag_of, take_row

L_SITES, L_SITES_DROPPED = L_TWIST + 1, L_TWIST + 2

C_HALFWIDTH = 3
"""Column of the half-width in a cap row (the centre takes columns 0-2)."""
CAP_COLUMNS = 4


@jit
def cap_angle(caps, g, m, u):
    """The angle (rad) between the body-frame direction u on grain g and the centre of its cap m."""
    c = (caps[g, m, 0], caps[g, m, 1], caps[g, m, 2])
    return math.atan2(norm(cross(u, c)), dot(u, c))


@jit
def on_cap(caps, ncaps, g, u):
    """Whether the body-frame direction u on grain g lies within one of its caps."""
    for m in range(ncaps[g]):
        if cap_angle(caps, g, m, u) <= caps[g, m, C_HALFWIDTH]:
            return True
    return False


@jit
def claim(md, i, j, ui, uj):
    """Tag of a new contact between i and j with contact-point directions ui, uj (body frames):
    0 none, 1 rough on i, 2 on j, 3 on both."""
    return tag_of(on_cap(md[3], md[4], i, ui), on_cap(md[3], md[4], j, uj))


@jit
def add_cap(md, g, u, halfwidth):
    """Record one cap on grain g centred on the body-frame unit vector u; a full list drops it
    and counts the drop."""
    n = take_row(md, g, L_SITES, L_SITES_DROPPED)
    if n >= 0:
        for d in range(3):
            md[3][g, n, d] = u[d]
        md[3][g, n, C_HALFWIDTH] = halfwidth


@jit
def on_break(md, i, j, ui, uj, hw):
    """A contact between i and j left scars of half-width hw centred on the body-frame pointers
    ui (on i) and uj (on j)."""
    add_cap(md, i, ui, hw)
    add_cap(md, j, uj, hw)


@jit
def init(md, cs, k, ri, rj, dist, tag):
    """A new 3D JKR contact whose adhesion sees the curvature f r on its rough side(s)."""
    form(md, cs, k, ri, rj, dist, adhesive_rstar(md[0], ri, rj, tag))
