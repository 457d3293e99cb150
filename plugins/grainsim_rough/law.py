"""Rough neck: a JKR contact on the scar of a broken sintered neck (SPEC section 4).

A broken neck leaves a rough patch on each grain; a new non-sintered contact
whose contact point lies on such a patch adheres through the local asperity
curvature R_rough = f R instead of the grain radius R. This module provides
only the parts that differ from the JKR law:

* ``on_break`` records a site (body-frame angle, half-width asin(a/R0)) on
  both grains of a broken neck (any model with ``site_halfwidth``);
* ``claim`` tags a new contact whose contact-point body angle lies within a
  site's half-width: 1 rough on grain i, 2 on grain j, 3 on both;
* ``init`` opens a JKR contact (``grainsim_jkr.law.form``) with the adhesive
  reduced radius R1' R2' / (R1' + R2'), R' = f r on a rough side, r otherwise.

Force and energy are the JKR functions themselves (the model record points at
``grainsim_jkr.law:force`` and ``:energy``). What uses R_rough and what the
true radii:

* R_rough (through the per-contact slots that ``form`` fills): the adhesion
  and every constant derived from it, a0, F_c, delta_0, delta_c, k_r
  (= 4 F_c / R*_rough = 12 pi gamma, in fact independent of R*), k_t (from
  a0) and u_t_c (from a0);
* the true radii (the kernel's ri, rj): the overlap delta = ri + rj - dist,
  the pointer geometry (rolling displacement xi = R* (n1 + n2) with the true
  R*, the sliding displacement s = ri n1.t - rj n2.t, their torque arms) and
  xi_c, which is a parameter and does not scale.

So F_c = 3 pi gamma f R* with both sides rough (R* = R/2 for equal grains),
3 pi gamma R f/(1 + f) with one.

The 3D law (caps instead of angles) is :mod:`grainsim_rough.law3d`.

Data tuple: ``(params, ledger, elastic, sites, nsites)``: params the JKR
vector (grainsim_jkr.law.params_vector) followed by f and max_sites; ledger
the JKR entries followed by two counts of this model; sites (N, max_sites, 2)
holds (body-frame angle, half-width) per grain and nsites (N,) how many.
"""

from __future__ import annotations

import numpy as np

from grainsim.jit import jit

from grainsim.pointers import wrap
from grainsim_jkr.law import N_LEDGER as N_JKR_LEDGER
from grainsim_jkr.law import N_PARAMS as N_JKR_PARAMS
from grainsim_jkr.law import P_ADHESION, form

P_F, P_MAX_SITES = N_JKR_PARAMS, N_JKR_PARAMS + 1

L_SITES, L_SITES_DROPPED = N_JKR_LEDGER, N_JKR_LEDGER + 1

S_ANGLE, S_HALFWIDTH = 0, 1

ROUGH_I, ROUGH_J = 1, 2


@jit
def on_site(sites, nsites, g, angle):
    """Whether the body-frame ``angle`` on grain g lies within a recorded site's half-width."""
    for m in range(nsites[g]):
        if abs(wrap(angle - sites[g, m, S_ANGLE])) <= sites[g, m, S_HALFWIDTH]:
            return True
    return False


@jit
def tag_of(rough_i, rough_j):
    """The claim's tag for a contact point on a site of grain i and/or of grain j."""
    return (ROUGH_I if rough_i else 0) + (ROUGH_J if rough_j else 0)


@jit
def claim(md, i, j, ai, aj):
    """Tag of a new contact between i and j: 0 none, 1 rough on i, 2 on j, 3 on both."""
    return tag_of(on_site(md[3], md[4], i, ai), on_site(md[3], md[4], j, aj))


@jit
def take_row(md, g, l_sites, l_dropped):
    """The row for a new site on grain g, counted in ledger entry ``l_sites``; -1 when grain g's
    list is full (the drop counted in ``l_dropped``). Shared with the 3D law, whose ledger
    holds the counts at other indices."""
    nsites = md[4]
    led = md[1]
    n = nsites[g]
    if n >= md[3].shape[1]:
        led[l_dropped] += 1.0
        return -1
    nsites[g] = n + 1
    led[l_sites] += 1.0
    return n


@jit
def add_site(md, g, angle, halfwidth):
    """Record one site on grain g; a full list drops it and counts the drop."""
    n = take_row(md, g, L_SITES, L_SITES_DROPPED)
    if n >= 0:
        md[3][g, n, S_ANGLE] = wrap(angle)
        md[3][g, n, S_HALFWIDTH] = halfwidth


@jit
def on_break(md, i, j, bi, bj, hw):
    """A contact between i and j left a scar of half-width hw at body angles bi, bj."""
    add_site(md, i, bi, hw)
    add_site(md, j, bj, hw)


@jit
def adhesive_rstar(p, ri, rj, tag):
    """R1' R2' / (R1' + R2') with R' = f r on the rough side(s) named by ``tag``, scaled by the
    scene's adhesion scale (``p`` the parameter vector: f and P_ADHESION)."""
    f = p[P_F]
    r1 = f * ri if tag & ROUGH_I else ri
    r2 = f * rj if tag & ROUGH_J else rj
    return p[P_ADHESION] * (r1 * r2 / (r1 + r2))


@jit
def init(md, cs, k, ri, rj, dist, tag):
    """A new JKR contact whose adhesion sees the curvature f r on its rough side(s)."""
    form(md, cs, k, ri, rj, dist, adhesive_rstar(md[0], ri, rj, tag))


def params_vector(jkr_vector: np.ndarray, f: float, max_sites: int) -> np.ndarray:
    """The JKR parameter vector (:func:`grainsim_jkr.law.params_vector`) with f and max_sites appended."""
    return np.concatenate([jkr_vector, [f, float(max_sites)]])
