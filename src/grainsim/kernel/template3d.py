"""The 3D kernel template: velocity Verlet of spheres with orientation quaternions.

Generated per scene like :mod:`grainsim.kernel.template` (the same
``# <generated:NAME>`` blocks for the model calls, by
:func:`grainsim.kernel.codegen.kernel_source` with ``dimensions=3``), so a 3D
scene compiles this module and never the 2D one, and no function of either
tests the dimension at run time.

Arrays (see :class:`grainsim.state.State`): ``pos, vel, frc (N, 3)``, ``rot
(N, 4)`` unit quaternions (w, x, y, z) from body to world frame, ``omega, trq
(N, 3)`` (world frame); ``cptr (C, 12)``: the body-frame contact pointers n1
(on grain i), n2 (on grain j) and twisting pointers t1, t2; the rest as in 2D.

One step: half kick, drift (positions by v dt, orientations by the exact
rotation omega dt, renormalised: :func:`grainsim.vectors3.step_quaternion`),
forces, half kick. The contact pass is one loop calling each contact's
``force``: the 2D kernel's vectorised steady pass, its multi-threaded and
profiling variants have no 3D counterpart yet.
"""

import math

import numpy as np

from grainsim.jit import jit
from grainsim.kernel.neighbours import build_pairs3, in_contact
from grainsim.kernel.status import CONTACTS_FULL, GRAIN_CONTACTS_FULL, NON_FINITE, OK, PAIRS_FULL
from grainsim.kernel.template import remove_contact
from grainsim.vectors3 import dot, norm, perpendicular, rotated, rotated_back, scale, step_quaternion

# <generated:imports>
# </generated:imports>

N_CONTACTS, N_PAIRS, N_STEPS = 0, 1, 2
NO_TAG = np.int64(0)


@jit
def model_init(mdata, mid, cs, k, ri, rj, dist, tag):
    """Dispatch: initialise contact k of model ``mid``."""
    # <generated:init>
    pass
    # </generated:init>


@jit(inline="always")
def model_force(mdata, mid, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Dispatch: force and torques of contact k of model ``mid`` (grainsim.contact, "In 3D")."""
    # <generated:force>
    zero = (0.0, 0.0, 0.0)
    return zero, zero, zero, 0, n1, n2, t1, t2, 0
    # </generated:force>


@jit
def model_energy(mdata, mid, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Dispatch: add the elastic energy of contact k into its model's buffer."""
    # <generated:energy>
    pass
    # </generated:energy>


@jit
def new_contact_model(mdata, i, j, ai, aj):
    """The transition rule for a new contact: (model id, tag); in 3D the touch model's."""
    # <generated:claim>
    return 0, 0
    # </generated:claim>


@jit(inline="always")
def quaternion(rot, g):
    return rot[g, 0], rot[g, 1], rot[g, 2], rot[g, 3]


@jit(inline="always")
def vector(a, k, c):
    """Columns c, c+1, c+2 of row k of ``a``."""
    return a[k, c], a[k, c + 1], a[k, c + 2]


@jit(inline="always")
def store(a, k, c, v):
    a[k, c] = v[0]
    a[k, c + 1] = v[1]
    a[k, c + 2] = v[2]


@jit
def twist_reference(nc):
    """A unit vector perpendicular to ``nc`` made from the vector alone: the part of the x axis
    perpendicular to it, or of the y axis when nc is within 60 degrees of x. Applied in grain
    i's body frame (:func:`add_contact`), so the choice turns with the scene: a rotated scene
    runs the rotated motion."""
    t = perpendicular((1.0, 0.0, 0.0), nc)
    if dot(t, t) < 0.25:
        t = perpendicular((0.0, 1.0, 0.0), nc)
    return scale(1.0 / norm(t), t)


@jit
def add_contact(i, j, mid, tag, nc, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open a contact of model ``mid`` between i and j: pointers -nc on i, +nc on j, the
    twisting pointers both on :func:`twist_reference` of i's pointer (in the body frames)."""
    k = counts[N_CONTACTS]
    if k >= ci.shape[0]:
        return CONTACTS_FULL
    if gn[i] >= gcont.shape[1] or gn[j] >= gcont.shape[1]:
        return GRAIN_CONTACTS_FULL
    ci[k] = i
    cj[k] = j
    qi = quaternion(rot, i)
    qj = quaternion(rot, j)
    body = rotated_back(qi, scale(-1.0, nc))
    t = twist_reference(body)
    store(cptr, k, 0, body)
    store(cptr, k, 3, rotated_back(qj, nc))
    store(cptr, k, 6, t)
    store(cptr, k, 9, rotated_back(qj, rotated(qi, t)))
    cmodel[k] = mid
    for s in range(cstate.shape[0]):
        cstate[s, k] = 0.0
    model_init(mdata, mid, cstate, k, radius[i], radius[j], dist, tag)
    gcont[i, gn[i]] = k
    gn[i] += 1
    gcont[j, gn[j]] = k
    gn[j] += 1
    counts[N_CONTACTS] = k + 1
    return OK


@jit(inline="always")
def separation(pos, i, j):
    """(distance, unit vector from j to i); ``norm`` and ``scale`` written out (inlined, as the
    pointer turns of grainsim.vectors3: the same bits)."""
    dx = pos[i, 0] - pos[j, 0]
    dy = pos[i, 1] - pos[j, 1]
    dz = pos[i, 2] - pos[j, 2]
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    inv = 1.0 / dist
    return dist, (inv * dx, inv * dy, inv * dz)


@jit
def form_contacts(pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata):
    """Open a contact for every listed pair that touches (delta >= 0)."""
    for p in range(counts[N_PAIRS]):
        i = nli[p]
        j = nlj[p]
        dx = pos[i, 0] - pos[j, 0]
        dy = pos[i, 1] - pos[j, 1]
        dz = pos[i, 2] - pos[j, 2]
        rsum = radius[i] + radius[j]
        if dx * dx + dy * dy + dz * dz <= rsum * rsum and not in_contact(gcont, gn, ci, cj, i, j):
            dist, nc = separation(pos, i, j)
            mid, tag = new_contact_model(mdata, i, j, 0.0, 0.0)
            status = add_contact(i, j, mid, tag, nc, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn,
                                 counts, mdata)
            if status != OK:
                return status
    return OK


@jit
def open_contacts(pairs, mids, pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open the initial contacts of a scene, each with its given model."""
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        dist, nc = separation(pos, i, j)
        status = add_contact(i, j, mids[p], NO_TAG, nc, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn,
                             counts, mdata)
        if status != OK:
            return status
    return OK


@jit(inline="always")
def contact_geometry(pos, rot, cptr, k, i, j):
    """(dist, nc, n1, n2, t1, t2) of contact k, the pointers in the world frame."""
    dist, nc = separation(pos, i, j)
    qi = quaternion(rot, i)
    qj = quaternion(rot, j)
    return (dist, nc, rotated(qi, vector(cptr, k, 0)), rotated(qj, vector(cptr, k, 3)),
            rotated(qi, vector(cptr, k, 6)), rotated(qj, vector(cptr, k, 9)))


@jit
def compute_forces(
    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref, cells,
    counts, clock, skin, mdata, rebuild,
):
    """Forces and torques at the current positions; opens and closes contacts (the 2D
    kernel's signature: ``cpend``, ``cgeom``, ``csteady`` and ``clock`` are unused here)."""
    if rebuild:
        npairs = build_pairs3(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, cells)
        if npairs < 0:
            return PAIRS_FULL
        counts[N_PAIRS] = npairs
    status = form_contacts(pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata)
    if status != OK:
        return status
    frc[:, :] = 0.0
    trq[:, :] = 0.0
    # Descending rows: removing a contact moves the last one, already done, into its row.
    for k in range(counts[N_CONTACTS] - 1, -1, -1):
        i = ci[k]
        j = cj[k]
        dist, nc, n1, n2, t1, t2 = contact_geometry(pos, rot, cptr, k, i, j)
        f, m1, m2, cut, n1, n2, t1, t2, broken = model_force(
            mdata, cmodel[k], cstate, k, radius[i], radius[j], dist, nc, n1, n2, t1, t2
        )
        if broken:
            remove_contact(k, ci, cj, cmodel, cptr, cstate, gcont, gn, counts)
            q = counts[N_PAIRS]
            if q >= nli.shape[0]:
                return PAIRS_FULL
            nli[q] = i
            nlj[q] = j
            counts[N_PAIRS] = q + 1
            continue
        if cut:
            qi = quaternion(rot, i)
            qj = quaternion(rot, j)
            store(cptr, k, 0, rotated_back(qi, n1))
            store(cptr, k, 3, rotated_back(qj, n2))
            store(cptr, k, 6, rotated_back(qi, t1))
            store(cptr, k, 9, rotated_back(qj, t2))
        for d in range(3):
            frc[i, d] += f[d]
            frc[j, d] -= f[d]
            trq[i, d] += m1[d]
            trq[j, d] += m2[d]
    return OK


@jit
def kick(dt, vel, frc, omega, trq, inv_mass, inv_inertia):
    """Half kick of every grain; returns how many have a velocity that is not finite."""
    bad = 0
    half = 0.5 * dt
    for i in range(vel.shape[0]):
        total = 0.0
        for d in range(3):
            vel[i, d] += half * inv_mass[i] * frc[i, d]
            omega[i, d] += half * inv_inertia[i] * trq[i, d]
            total += vel[i, d] + omega[i, d]
        bad += total * 0.0 != 0.0
    return bad


@jit
def drift(dt, stale, pos, rot, vel, omega, posref):
    """Every grain moves by v dt and turns by omega dt; returns how many moved farther than
    sqrt(stale) since the neighbour list was built."""
    far = 0
    for i in range(pos.shape[0]):
        moved = 0.0
        for d in range(3):
            pos[i, d] += dt * vel[i, d]
            moved += (pos[i, d] - posref[i, d]) ** 2
        q = step_quaternion(quaternion(rot, i), (omega[i, 0], omega[i, 1], omega[i, 2]), dt)
        for c in range(4):
            rot[i, c] = q[c]
        far += moved > stale
    return far


@jit
def run_chunk(
    nsteps, dt, skin, pos, vel, frc, phi, rot, omega, trq, radius, inv_mass, inv_inertia,
    ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref, cells, counts, clock, mdata,
):
    """Advance ``nsteps`` velocity-Verlet steps; returns (status, steps done). The 2D kernel's
    signature (``phi`` unused); a status other than OK as there."""
    if nsteps <= 0:
        return OK, 0
    stale = 0.25 * skin * skin
    for step in range(nsteps):
        kick(dt, vel, frc, omega, trq, inv_mass, inv_inertia)
        far = drift(dt, stale, pos, rot, vel, omega, posref)
        status = compute_forces(
            pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref,
            cells, counts, clock, skin, mdata, far > 0,
        )
        if status != OK:
            return status, step
        counts[N_STEPS] += 1
        if kick(dt, vel, frc, omega, trq, inv_mass, inv_inertia):
            return NON_FINITE, step + 1
    return OK, nsteps


@jit
def elastic_energies(pos, rot, radius, ci, cj, cmodel, cptr, cstate, counts, mdata):
    """Stored elastic energy of every contact, added by mode into each model's buffer."""
    for k in range(counts[N_CONTACTS]):
        i = ci[k]
        j = cj[k]
        dist, nc, n1, n2, t1, t2 = contact_geometry(pos, rot, cptr, k, i, j)
        model_energy(mdata, cmodel[k], cstate, k, radius[i], radius[j], dist, nc, n1, n2, t1, t2)
