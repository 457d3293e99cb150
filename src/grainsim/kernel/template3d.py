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
forces, half kick; as in 2D, a step's last kick and the next step's first kick
and drift are one pass (:func:`kick_drift`, on flat views of the arrays, in
loops LLVM vectorises). The contact pass (:func:`contact_forces_steady`) is the 2D
kernel's design: per block of contacts their geometry into a scratch (what changes at every
step; the pointers and radii the loop reads in place from the contact table, :func:`body_table`), the
models' ``steady_force`` over the block (a loop LLVM vectorises), the sums onto
the grains, and the full ``force`` for the contacts the steady pass left
(spring cuts, breaks). A scene whose models have no 3D steady law gets
:func:`contact_forces_plain`, one loop calling each contact's ``force`` (the
kernel before the steady pass, the same numbers). The 2D kernel's
multi-threaded and profiling variants have no 3D counterpart yet. As in 2D, a new contact goes to
the first claiming model that claims it, given the body-frame unit vectors of
the contact point on both grains, and a broken contact's body-frame pointers go
to the listening models before it is removed (``new_contact_model``,
``on_break``: generated only for a scene with such models).
"""

import math

import numpy as np

from grainsim.jit import jit
from grainsim.kernel.neighbours import build_pairs3, in_contact
from grainsim.kernel.status import CONTACTS_FULL, GRAIN_CONTACTS_FULL, NON_FINITE, OK, PAIRS_FULL
from grainsim.kernel.template import MINORITY, list_pair_again, model_columns, remove_contact
from grainsim.state import FORCE_BLOCK, GEOMETRY_ROWS, STEADY_ROWS
from grainsim.vectors3 import (
    dot, norm, perpendicular, rotated, rotated_back, scale, small_turn, step_quaternion, turned,
)

# <generated:imports>
# </generated:imports>

N_CONTACTS, N_PAIRS, N_STEPS = 0, 1, 2
NO_TAG = np.int64(0)

# Rows of the steady pass's scratch, in the flat views of the state's cgeom and csteady (sized for
# the 2D kernel's rows; grainsim.state): a block's gathered inputs (the centres' offset, both
# quaternions), then its steady results.
G_D, G_QI, G_QJ = 0, 3, 7
G_ROWS = 11
# Rows of a chunk's contact table (body_table): what the steady loops read in place, contiguous
# by contact, instead of copying it into the block: the body-frame pointers and the radii.
B_PTR, B_RI, B_RJ = 0, 12, 13
B_ROWS = 14
S_F, S_M1, S_M2, S_HANDLED, S_VALUE = 0, 3, 6, 9, 10
S_ROWS = 11
BLOCK = 64
"""Contacts per block of the steady pass, a multiple of 8 (the vector width): a block's 11 + 12
rows (12 KB; 25 + 12 before the contact table) stay in the level-1 cache between the gathers, the steady loops and the sums (at
200 they were 59 KB; measured on the 2 x 1024 3D scene, the sums 24 -> 15 ns per contact)."""
if BLOCK * G_ROWS > FORCE_BLOCK * GEOMETRY_ROWS or BLOCK * (S_ROWS + 1) > FORCE_BLOCK * STEADY_ROWS:
    # (and a row of columns after the results: steady_forces)
    raise ImportError("the 3D steady pass's rows do not fit the state's cgeom and csteady scratch")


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
def steady_slot(mid):
    """Dispatch: the state slot model ``mid``'s steady force updates (-1: none)."""
    # <generated:steady_slot>
    return -1
    # </generated:steady_slot>


@jit
def steady_forces(mdata, cmodel, cstate, geom, table, steady, start, stop, present):
    """The steady force of contacts start..stop-1 into the flat ``steady`` (column k - start),
    from their gathered inputs in the flat ``geom`` and their columns of the contact ``table``
    (:func:`body_table`): one loop per model with a steady law present in the
    block (bit m of ``present``), vectorised by LLVM; when the scene has several models, masked
    by the model, or over the columns of its contacts only when they are fewer than 1 / MINORITY
    of the block (listed in the int64 view of the row after the results), as in 2D. A contact
    whose model has no steady law, or whose law cannot tell, keeps handled = 0."""
    steady[S_HANDLED * BLOCK : S_HANDLED * BLOCK + stop - start] = 0.0
    # <generated:steady_loops>
    pass
    # </generated:steady_loops>


@jit(inline="always")
def column(geom, table, k, b):
    """(ri, rj, dist, nc, n1, n2, t1, t2), a law's arguments, for contact k from the gathered
    inputs in column b of the flat ``geom`` (:func:`gather`) and column k of the contact ``table``:
    :func:`contact_geometry`'s operations, so its bits, computed in the vectorised loop."""
    dist, nc = direction(rows(geom, G_D, b))
    qi = (geom[G_QI * BLOCK + b], geom[(G_QI + 1) * BLOCK + b], geom[(G_QI + 2) * BLOCK + b],
          geom[(G_QI + 3) * BLOCK + b])
    qj = (geom[G_QJ * BLOCK + b], geom[(G_QJ + 1) * BLOCK + b], geom[(G_QJ + 2) * BLOCK + b],
          geom[(G_QJ + 3) * BLOCK + b])
    return (table[B_RI, k], table[B_RJ, k], dist, nc, rotated(qi, table_rows(table, B_PTR, k)),
            rotated(qj, table_rows(table, B_PTR + 3, k)), rotated(qi, table_rows(table, B_PTR + 6, k)),
            rotated(qj, table_rows(table, B_PTR + 9, k)))


@jit(inline="always")
def table_rows(table, row, k):
    return table[row, k], table[row + 1, k], table[row + 2, k]


@jit(inline="always")
def gather(pos, rot, ci, cj, cmodel, geom, start, stop):
    """The inputs of the contacts start..stop-1 that change at every step into the columns of the
    flat ``geom`` (copies: the arithmetic runs in the vectorised loop, :func:`column`); returns
    the bit mask of the models present."""
    present = np.int64(0)
    for k in range(start, stop):
        # Unsigned indices: no negative-index wraparound per access.
        gi = np.uint64(ci[k])
        gj = np.uint64(cj[k])
        b = k - start
        for d in range(3):
            geom[(G_D + d) * BLOCK + b] = pos[gi, d] - pos[gj, d]
        for c in range(4):
            geom[(G_QI + c) * BLOCK + b] = rot[gi, c]
            geom[(G_QJ + c) * BLOCK + b] = rot[gj, c]
        present |= 1 << cmodel[k]
    return present


@jit
def body_table(table, radius, ci, cj, cptr, counts):
    """Fill the contact table (B_ROWS, capacity), a scratch the simulation owns, rows by
    contact: each contact's body-frame pointers and its grains' radii, which change only when
    the contact forms, has a spring cut or moves row (:func:`set_table`), so the steady loops
    read them in place instead of copying them into every block at every step."""
    for k in range(counts[N_CONTACTS]):
        set_table(table, radius, ci, cj, cptr, k)


@jit(inline="always")
def set_table(table, radius, ci, cj, cptr, k):
    """Contact k's column of the contact table, from its row of the state."""
    for c in range(12):
        table[B_PTR + c, k] = cptr[k, c]
    table[B_RI, k] = radius[ci[k]]
    table[B_RJ, k] = radius[cj[k]]


@jit(inline="always")
def rows(a, row, b):
    """Column b of rows row..row+2 of the flat block ``a``."""
    return a[row * BLOCK + b], a[(row + 1) * BLOCK + b], a[(row + 2) * BLOCK + b]


@jit(inline="always")
def put(a, row, b, v):
    a[row * BLOCK + b] = v[0]
    a[(row + 1) * BLOCK + b] = v[1]
    a[(row + 2) * BLOCK + b] = v[2]


@jit(inline="always")
def put_steady(steady, b, f, m1, m2, handled, value):
    """A steady law's results into column b of the flat ``steady`` (at constant row offsets:
    LLVM then sees that the rows do not overlap)."""
    put(steady, S_F, b, f)
    put(steady, S_M1, b, m1)
    put(steady, S_M2, b, m2)
    steady[S_HANDLED * BLOCK + b] = 1.0 if handled else 0.0
    steady[S_VALUE * BLOCK + b] = value


@jit
def model_energy(mdata, mid, cs, k, ri, rj, dist, nc, n1, n2, t1, t2):
    """Dispatch: add the elastic energy of contact k into its model's buffer."""
    # <generated:energy>
    pass
    # </generated:energy>


@jit
def new_contact_model(mdata, i, j, ui, uj):
    """The transition rule for a new contact: (model id, tag). As in 2D, the claiming models
    are asked in order, here with the body-frame unit vectors ui, uj of the contact point on
    grains i and j; the scene's touch model takes the contact otherwise."""
    # <generated:claim>
    return 0, 0
    # </generated:claim>


@jit
def on_break(mdata, mid, cs, k, i, j, ri, rj, ui, uj):
    """Tell the listening models that contact k (model ``mid``) broke, with its body-frame
    pointers ui (on i) and uj (on j): the centres of the scars it leaves."""
    # <generated:on_break>
    pass
    # </generated:on_break>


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
def body_pointers(rot, i, j, nc):
    """The body-frame directions of the contact point on grains i and j: -nc and +nc seen from
    their frames (the new contact's pointers, and what the claiming models are asked about)."""
    return rotated_back(quaternion(rot, i), scale(-1.0, nc)), rotated_back(quaternion(rot, j), nc)


@jit
def add_contact(i, j, mid, tag, ui, uj, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open a contact of model ``mid`` between i and j with the :func:`body_pointers` ui, uj, the
    twisting pointers both on :func:`twist_reference` of ui (in the body frames)."""
    k = counts[N_CONTACTS]
    if k >= ci.shape[0]:
        return CONTACTS_FULL
    if gn[i] >= gcont.shape[1] or gn[j] >= gcont.shape[1]:
        return GRAIN_CONTACTS_FULL
    ci[k] = i
    cj[k] = j
    t = twist_reference(ui)
    store(cptr, k, 0, ui)
    store(cptr, k, 3, uj)
    store(cptr, k, 6, t)
    store(cptr, k, 9, rotated_back(quaternion(rot, j), rotated(quaternion(rot, i), t)))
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
    """(distance, unit vector from j to i)."""
    return direction((pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1], pos[i, 2] - pos[j, 2]))


@jit(inline="always")
def direction(d):
    """(|d|, d / |d|); ``norm`` and ``scale`` written out (inlined, as the pointer turns of
    grainsim.vectors3: the same bits)."""
    dx, dy, dz = d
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
            ui, uj = body_pointers(rot, i, j, nc)
            mid, tag = new_contact_model(mdata, i, j, ui, uj)
            status = add_contact(i, j, mid, tag, ui, uj, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn,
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
        ui, uj = body_pointers(rot, i, j, nc)
        status = add_contact(i, j, mids[p], NO_TAG, ui, uj, dist, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn,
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
    counts, clock, skin, mdata, rebuild, table,
):
    """Forces and torques at the current positions; opens and closes contacts (the 2D
    kernel's signature, ``clock`` unused here, and the contact ``table``: :func:`body_table`)."""
    body_table(table, radius, ci, cj, cptr, counts)
    return forces(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj,
                  posref, cells, counts, skin, mdata, rebuild, table)


@jit
def forces(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref,
           cells, counts, skin, mdata, rebuild, table):
    """:func:`compute_forces` on a filled contact ``table``, kept up to date."""
    if rebuild:
        npairs = build_pairs3(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, cells)
        if npairs < 0:
            return PAIRS_FULL
        counts[N_PAIRS] = npairs
    formed = counts[N_CONTACTS]
    status = form_contacts(pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata)
    if status != OK:
        return status
    for k in range(formed, counts[N_CONTACTS]):
        set_table(table, radius, ci, cj, cptr, k)
    frc[:, :] = 0.0
    trq[:, :] = 0.0
    # <generated:contact_pass>
    contact_pass = contact_forces_plain
    # </generated:contact_pass>
    return contact_pass(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn,
                        nli, nlj, counts, mdata, table)


@jit
def contact_forces_plain(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn,
                         nli, nlj, counts, mdata, table):
    """Every contact's full ``force`` in one loop, summed onto the grains (scratch unused)."""
    # Descending rows: removing a contact moves the last one, already done, into its row.
    for k in range(counts[N_CONTACTS] - 1, -1, -1):
        status = full_law(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata,
                          table, k)
        if status != OK:
            return status
    return OK


@jit
def contact_forces_steady(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn,
                          nli, nlj, counts, mdata, table):
    """Every contact's force and torques, summed onto the grains, as the 2D kernel's
    ``contact_forces``: per block of contacts their geometry into the flat view of ``cgeom``
    (gathers), the laws' steady forces into that of ``csteady`` (:func:`steady_forces`,
    vectorised), the sums onto the grains in contact order (scatters), listing in ``cpend``
    the contacts the steady pass left; then their full ``force`` in descending order."""
    n = counts[N_CONTACTS]
    geom = cgeom.reshape(cgeom.size)
    steady = csteady.reshape(csteady.size)
    pending = np.int64(0)
    for start in range(0, n, BLOCK):
        stop = min(n, start + BLOCK)
        present = gather(pos, rot, ci, cj, cmodel, geom, start, stop)
        steady_forces(mdata, cmodel, cstate, geom, table, steady, start, stop, present)
        for k in range(start, stop):
            b = k - start
            if steady[S_HANDLED * BLOCK + b] == 0.0:
                cpend[pending] = k
                pending += 1
                continue
            slot = steady_slot(cmodel[k])
            if slot >= 0:
                cstate[slot, k] = steady[S_VALUE * BLOCK + b]
            add_to_grains(frc, trq, np.uint64(ci[k]), np.uint64(cj[k]), rows(steady, S_F, b), rows(steady, S_M1, b),
                          rows(steady, S_M2, b))
    # Descending rows: removing a contact moves the last one into its row, and the last one is
    # never still pending.
    for p in range(pending - 1, -1, -1):
        status = full_law(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata,
                          table, cpend[p])
        if status != OK:
            return status
    return OK


@jit(inline="always")
def add_to_grains(frc, trq, i, j, f, m1, m2):
    """A contact's force (+f on i, -f on j) and torques onto its grains."""
    for d in range(3):
        frc[i, d] += f[d]
        frc[j, d] -= f[d]
        trq[i, d] += m1[d]
        trq[j, d] += m2[d]


@jit(inline="always")
def full_law(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata, table, k):
    """Contact k's full ``force``, summed onto its grains; a spring cut stores the pointers
    after it, a break removes the contact (the last one moves into row k) and lists its pair
    again; the contact ``table`` follows both."""
    i = ci[k]
    j = cj[k]
    dist, nc, n1, n2, t1, t2 = contact_geometry(pos, rot, cptr, k, i, j)
    f, m1, m2, cut, n1, n2, t1, t2, broken = model_force(
        mdata, cmodel[k], cstate, k, radius[i], radius[j], dist, nc, n1, n2, t1, t2
    )
    if broken:
        on_break(mdata, cmodel[k], cstate, k, i, j, radius[i], radius[j], vector(cptr, k, 0), vector(cptr, k, 3))
        remove_contact(k, ci, cj, cmodel, cptr, cstate, gcont, gn, counts)
        if k < counts[N_CONTACTS]:
            set_table(table, radius, ci, cj, cptr, k)
        return list_pair_again(i, j, nli, nlj, counts)
    if cut:
        qi = quaternion(rot, i)
        qj = quaternion(rot, j)
        store(cptr, k, 0, rotated_back(qi, n1))
        store(cptr, k, 3, rotated_back(qj, n2))
        store(cptr, k, 6, rotated_back(qi, t1))
        store(cptr, k, 9, rotated_back(qj, t2))
        set_table(table, radius, ci, cj, cptr, k)
    add_to_grains(frc, trq, i, j, f, m1, m2)
    return OK


@jit(inline="always")
def kicks(dt, velf, frcf, omegaf, trqf, inv_mass, inv_inertia, twice):
    """Half kicks of every grain (flat (3N,) views), two in a row with ``twice`` (a step's last
    and the next one's first, under the same forces: the same operations as one after the
    other); returns how many grains have a velocity that is not finite after the first."""
    half = 0.5 * dt
    bad = 0
    for i in range(inv_mass.size):
        hm = half * inv_mass[i]
        hi = half * inv_inertia[i]
        dv = (hm * frcf[3 * i], hm * frcf[3 * i + 1], hm * frcf[3 * i + 2])
        dw = (hi * trqf[3 * i], hi * trqf[3 * i + 1], hi * trqf[3 * i + 2])
        v = (velf[3 * i] + dv[0], velf[3 * i + 1] + dv[1], velf[3 * i + 2] + dv[2])
        w = (omegaf[3 * i] + dw[0], omegaf[3 * i + 1] + dw[1], omegaf[3 * i + 2] + dw[2])
        bad += (v[0] + v[1] + v[2] + w[0] + w[1] + w[2]) * 0.0 != 0.0
        if twice:
            v = (v[0] + dv[0], v[1] + dv[1], v[2] + dv[2])
            w = (w[0] + dw[0], w[1] + dw[1], w[2] + dw[2])
        store3(velf, i, v)
        store3(omegaf, i, w)
    return bad


@jit(inline="always")
def store3(af, i, v):
    """v into grain i's row of the flat (3N,) view ``af``."""
    af[3 * i] = v[0]
    af[3 * i + 1] = v[1]
    af[3 * i + 2] = v[2]


@jit(inline="always")
def moves(dt, stale, posf, velf, reff):
    """Every grain moves by v dt (flat views); returns how many moved farther than sqrt(stale)
    since the neighbour list was built."""
    far = 0
    for i in range(posf.size // 3):
        x = posf[3 * i] + dt * velf[3 * i]
        y = posf[3 * i + 1] + dt * velf[3 * i + 1]
        z = posf[3 * i + 2] + dt * velf[3 * i + 2]
        store3(posf, i, (x, y, z))
        dx = x - reff[3 * i]
        dy = y - reff[3 * i + 1]
        dz = z - reff[3 * i + 2]
        far += dx * dx + dy * dy + dz * dz > stale
    return far


@jit(inline="always")
def turns(dt, rotf, omegaf):
    """Every grain turns by omega dt (flat views): those turning by less than 2e-3 rad per step
    (nearly all) by :func:`grainsim.vectors3.small_turn`'s series, the turn blended in rather
    than chosen (1 q + 0 r0 is q, 0 q + 1 r0 is r0 for a finite q), so the loop has no branch
    and no libm call and LLVM vectorises it; the others after it by
    :func:`grainsim.vectors3.step_quaternion`. The same numbers as step_quaternion for every grain."""
    fast = 0
    for i in range(omegaf.size // 3):
        w = (omegaf[3 * i], omegaf[3 * i + 1], omegaf[3 * i + 2])
        c, sw, small = small_turn(w, dt)
        r0 = (rotf[4 * i], rotf[4 * i + 1], rotf[4 * i + 2], rotf[4 * i + 3])
        q = turned(r0, w, c, sw)
        on = np.float64(small)
        off = 1.0 - on
        rotf[4 * i] = on * q[0] + off * r0[0]
        rotf[4 * i + 1] = on * q[1] + off * r0[1]
        rotf[4 * i + 2] = on * q[2] + off * r0[2]
        rotf[4 * i + 3] = on * q[3] + off * r0[3]
        fast += not small
    if fast:
        for i in range(omegaf.size // 3):
            w = (omegaf[3 * i], omegaf[3 * i + 1], omegaf[3 * i + 2])
            if not small_turn(w, dt)[2]:
                q = step_quaternion((rotf[4 * i], rotf[4 * i + 1], rotf[4 * i + 2], rotf[4 * i + 3]), w, dt)
                for m in range(4):
                    rotf[4 * i + m] = q[m]


@jit
def kick_drift(dt, stale, posf, velf, frcf, rotf, omegaf, trqf, inv_mass, inv_inertia, reff, twice):
    """The grain passes between two force passes (flat views): the half kick (two with ``twice``:
    the end of a step and the start of the next), the drift and the turn of every grain. Returns
    (how many grains have a velocity that is not finite after the first kick, how many moved
    farther than sqrt(stale) since the neighbour list was built). Three loops rather than one:
    each touches few arrays, and LLVM vectorises them."""
    bad = kicks(dt, velf, frcf, omegaf, trqf, inv_mass, inv_inertia, twice)
    far = moves(dt, stale, posf, velf, reff)
    turns(dt, rotf, omegaf)
    return bad, far


@jit
def kick(dt, velf, frcf, omegaf, trqf, inv_mass, inv_inertia):
    """The last half kick of a chunk (flat views); returns how many grains have a velocity that
    is not finite."""
    return kicks(dt, velf, frcf, omegaf, trqf, inv_mass, inv_inertia, False)


@jit
def run_chunk(
    nsteps, dt, skin, pos, vel, frc, phi, rot, omega, trq, radius, inv_mass, inv_inertia,
    ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref, cells, counts, clock, mdata, table,
):
    """Advance ``nsteps`` velocity-Verlet steps; returns (status, steps done). The 2D kernel's
    signature (``phi`` unused) and the contact ``table`` (:func:`body_table`); a status other
    than OK as there."""
    if nsteps <= 0:
        return OK, 0
    stale = 0.25 * skin * skin
    # Flat views: with constant strides LLVM vectorises the grain passes.
    grains = (pos.reshape(pos.size), vel.reshape(vel.size), frc.reshape(frc.size), rot.reshape(rot.size),
              omega.reshape(omega.size), trq.reshape(trq.size), inv_mass, inv_inertia, posref.reshape(posref.size))
    body_table(table, radius, ci, cj, cptr, counts)
    _, far = kick_drift(dt, stale, *grains, False)
    for step in range(nsteps):
        status = forces(
            pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref,
            cells, counts, skin, mdata, far > 0, table,
        )
        if status != OK:
            return status, step
        counts[N_STEPS] += 1
        if step + 1 < nsteps:
            # One pass over the grains ends this step and starts the next.
            bad, far = kick_drift(dt, stale, *grains, True)
        else:
            bad = kick(dt, grains[1], grains[2], grains[4], grains[5], inv_mass, inv_inertia)
        if bad:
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
