"""The DEM kernel template: velocity Verlet over jitted chunks of steps.

This module is valid Python but is never run as it stands: for each scene,
:mod:`grainsim.kernel.codegen` copies it with the blocks between
``# <generated:NAME>`` markers replaced by direct calls to the jitted
functions of the contact models the scene names (and nothing else), writes it
to the kernel cache and imports it. numba then caches the compiled module
on disk, so a scene's kernel is compiled once per combination of models.

Arrays (see :class:`grainsim.state.State`): grains ``pos, vel, frc (N, 2)``,
``phi, omega, trq, radius, mass, inertia (N,)``; contacts ``ci, cj, cmodel
(C,)``, ``cptr (C, 4)`` body-frame pointers (n1x, n1y, n2x, n2y), ``cstate (S, C)``
slot-major; scratch of the force passes ``cpend (C,)``, ``cgeom (10, B)``,
``csteady (11, B)`` (B contacts per block); per-grain contact lists ``gcont (N, MAXC)``, ``gn (N,)``; neighbour list ``nli,
nlj (L,)`` and ``posref (N, 2)``; ``counts`` = [contacts, pairs, steps];
``mdata`` one data tuple per model, ``(params, ledger, elastic, *extra)``.

The multi-threaded variant (``codegen.kernel_source(..., parallel=True)``)
is this module with the functions whose decorator line carries a
``<parallel...>`` comment compiled with ``parallel=True`` (their ``prange``
loops split over threads; in the serial kernel ``prange`` is ``range``; see
``codegen.PARALLEL``) and :func:`contact_forces_lanes` as the contact pass;
``cgeom`` and ``csteady`` are then ``(L, rows, B)``, one scratch block per
lane. Both variants give the same numbers bit for bit (see
:func:`contact_forces_lanes`).
"""

import math

import numpy as np
from numba import prange

from grainsim.jit import jit

from grainsim.kernel.atomic import take_next
from grainsim.kernel.clock import (
    C_CONTACT_STEPS, C_DEFERRED, C_FULL_LAW, C_LISTED, C_REBUILDS, C_STEADY_CUTS, C_STEPS, LANE_BUSY, LANE_CLOCKS,
    P_DEFERRED, P_FORMATION, P_FULL_LAW, P_GRAINS, P_NEIGHBOURS, P_OUTSIDE, P_OWNERS, P_STEADY, P_SUMS,
)
from grainsim.kernel.neighbours import build_pairs, in_contact
from grainsim.pointers import rotate
from grainsim.state import FORCE_BLOCK
from grainsim.kernel.status import CONTACTS_FULL, GRAIN_CONTACTS_FULL, NON_FINITE, OK, PAIRS_FULL

# <generated:imports>
# </generated:imports>

N_CONTACTS, N_PAIRS, N_STEPS = 0, 1, 2

# Integers passed to jitted calls are typed int64, never literals: numba
# compiles a callee once more for each literal argument type it sees
# (measured: 10 of 58 kernel functions compiled twice, about 2 s of a cold start).
NO_TAG = np.int64(0)

# Rows of the force loop's scratch arrays (see grainsim.state.GEOMETRY_ROWS, STEADY_ROWS).
G_DIST, G_NCX, G_NCY, G_N1X, G_N1Y, G_N2X, G_N2Y, G_RI, G_RJ, G_COLUMNS = range(10)
S_FN, S_FT, S_M1, S_M2, HANDLED, S_VALUE, S_LOSS, S_N1X, S_N1Y, S_N2X, S_N2Y = range(11)
CUT = 2.0  # csteady[HANDLED]: handled, with a spring cut


@jit(inline="always")
def tick(clock, phase):
    """Profiling kernels: book the cycles since the previous tick to ``phase``
    (see grainsim.kernel.clock); empty otherwise."""
    # <generated:tick>
    pass
    # </generated:tick>


@jit(inline="always")
def count(clock, what, n):
    """Profiling kernels: add n to the counter ``what``; empty otherwise."""
    # <generated:count>
    pass
    # </generated:count>


@jit(inline="always")
def stamp():
    """Profiling kernels: the cycle counter now; 0 otherwise."""
    # <generated:stamp>
    return 0
    # </generated:stamp>


@jit(inline="always")
def lane_clock(clock, lane, since):
    """Profiling kernels: book the cycles since ``since`` (a :func:`stamp`) to lane ``lane``'s
    busy clock (the first LANE_CLOCKS lanes; each lane writes its own slot only); empty otherwise."""
    if lane < LANE_CLOCKS:
        count(clock, LANE_BUSY + lane, stamp() - since)


@jit
def model_init(mdata, mid, cs, k, ri, rj, dist, tag):
    """Dispatch: initialise contact k of model ``mid``."""
    # <generated:init>
    pass
    # </generated:init>


@jit(inline="always")
def model_force(mdata, mid, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """Dispatch: force and torques of contact k of model ``mid``."""
    # <generated:force>
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    # </generated:force>


@jit
def steady_book(mdata, mid, loss):
    """Dispatch: book the energy a steady spring cut of model ``mid`` dissipated."""
    # <generated:steady_book>
    pass
    # </generated:steady_book>


MINORITY = 4
"""A model with fewer than 1 / MINORITY of a block's contacts, or a ``steady_plain`` law that
declined fewer than that, gets a loop over those contacts' columns only (see :func:`steady_forces`)."""

ROLLING = 16
"""A block in which more than 1 / ROLLING of the contacts are due a spring cut (their model's
``steady_cut_due``) runs ``steady_force`` alone over them rather than ``steady_plain`` then
``steady_force`` (see :func:`steady_forces`)."""


@jit
def model_columns(cmodel, start, stop, mid, columns, handled, declined):
    """The columns k - start of the contacts start..stop-1 of model ``mid`` (with ``declined``:
    those of them whose ``handled`` is 0) into ``columns``, in order; returns how many, or
    stops once they are not a minority (1 / MINORITY)."""
    enough = (stop - start + MINORITY - 1) // MINORITY
    n = np.int64(0)
    for b in range(stop - start):
        columns[n] = b
        n += (cmodel[np.uint64(start + b)] == mid) & ((not declined) | (handled[b] == 0.0))
        if n >= enough:
            break
    return n


@jit
def steady_forces(mdata, cmodel, cstate, cgeom, csteady, start, stop, present):
    """The steady force of contacts start..stop-1 into ``csteady`` (column k - start):
    one loop per model present in the block (bit m of ``present``), which LLVM vectorises.

    With several models, a model's loop runs over every contact of the block,
    masked (vectorised: it costs the whole block whatever the model's share),
    unless the model holds fewer than 1 / MINORITY of them: then it runs over
    their columns only (listed in the int64 view of ``cgeom``'s last row; not
    vectorised). Either way each contact's numbers are the same. A sintered
    collision is the case: the JKR contacts that form after necks break are 1-2
    % of the contacts, yet sit in nearly every block (measured: 2 x 1024,
    beta 0.7, 30 m/s, 10-44 of 2040 contacts, in 4-5 of the 5 blocks).

    A model with a ``steady_plain`` law (grainsim.contact) runs it in its loop
    and ``steady_force`` after it on the contacts it declined, the same way:
    over their columns when they are a minority, else over the block. The JKR
    law's rolling cut is so taken off the common path (a gentle collision has
    a few rolling contacts per step, a hard one up to 16 %). A model that names
    ``steady_cut_due`` too first counts the block's contacts due a cut (a cheap
    vectorised pass); when they are more than 1 / ROLLING of the block, it runs
    ``steady_force`` alone over the block, one pass instead of two (at maximum
    compression 17-19 % of a hard collision's contacts roll past xi_c at every
    step). ``steady_force`` gives ``steady_plain``'s numbers for every contact
    ``steady_plain`` handles, so the choice changes no number.

    A contact whose model has no steady force, or whose steady force cannot
    tell, is left with handled = 0.
    """
    csteady[HANDLED, : stop - start] = 0.0
    steady = csteady.reshape(csteady.size)
    # <generated:steady_loops>
    # </generated:steady_loops>


@jit
def model_energy(mdata, mid, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y):
    """Dispatch: add the elastic energy of contact k into its model's buffer."""
    # <generated:energy>
    pass
    # </generated:energy>


@jit
def new_contact_model(mdata, i, j, ai, aj):
    """The transition rule for a new contact: (model id, tag).

    Claiming models (e.g. the rough neck on broken-neck sites) are asked in
    order; the scene's touch model takes the contact otherwise.
    """
    # <generated:claim>
    return 0, 0
    # </generated:claim>


@jit
def on_break(mdata, mid, cs, k, i, j, ri, rj, bi, bj):
    """Tell the listening models that contact k (model ``mid``) broke."""
    # <generated:on_break>
    pass
    # </generated:on_break>


@jit
def to_body(rot, g, x, y):
    """The world-frame vector (x, y) in grain g's body frame (a rotation by -phi)."""
    c, s = rot[g, 0], rot[g, 1]
    return c * x + s * y, -s * x + c * y


@jit
def body_pointers(rot, i, j, ncx, ncy):
    """Body-frame pointers of a new contact: -nc on grain i, +nc on grain j."""
    b1x, b1y = to_body(rot, i, -ncx, -ncy)
    b2x, b2y = to_body(rot, j, ncx, ncy)
    return b1x, b1y, b2x, b2y


@jit
def add_contact(i, j, mid, tag, b1x, b1y, b2x, b2y, dist, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open a contact of model ``mid`` between i and j with the given body-frame pointers."""
    k = counts[N_CONTACTS]
    if k >= ci.shape[0]:
        return CONTACTS_FULL
    if gn[i] >= gcont.shape[1] or gn[j] >= gcont.shape[1]:
        return GRAIN_CONTACTS_FULL
    ci[k] = i
    cj[k] = j
    cptr[k, 0] = b1x
    cptr[k, 1] = b1y
    cptr[k, 2] = b2x
    cptr[k, 3] = b2y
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


@jit
def _forget(gcont, gn, g, k):
    """Remove contact k from grain g's list."""
    for m in range(gn[g]):
        if gcont[g, m] == k:
            gn[g] -= 1
            gcont[g, m] = gcont[g, gn[g]]
            return


@jit
def _renumber(gcont, gn, g, old, new):
    for m in range(gn[g]):
        if gcont[g, m] == old:
            gcont[g, m] = new
            return


@jit
def remove_contact(k, ci, cj, cmodel, cptr, cstate, gcont, gn, counts):
    """Delete contact k; the last contact moves into its row."""
    _forget(gcont, gn, ci[k], k)
    _forget(gcont, gn, cj[k], k)
    last = counts[N_CONTACTS] - 1
    if k != last:
        ci[k] = ci[last]
        cj[k] = cj[last]
        cmodel[k] = cmodel[last]
        for c in range(cptr.shape[1]):
            cptr[k, c] = cptr[last, c]
        for c in range(cstate.shape[0]):
            cstate[c, k] = cstate[c, last]
        _renumber(gcont, gn, ci[k], last, k)
        _renumber(gcont, gn, cj[k], last, k)
    counts[N_CONTACTS] = last


@jit(inline="always")
def list_pair_again(i, j, nli, nlj, counts):
    """List the pair of a contact that broke: it may touch again before the next rebuild."""
    q = counts[N_PAIRS]
    if q >= nli.shape[0]:
        return PAIRS_FULL
    nli[q] = i
    nlj[q] = j
    counts[N_PAIRS] = q + 1
    return OK


@jit(inline="always")
def touching(pos, radius, i, j):
    """Whether grains i and j touch (delta >= 0): (touch, dx, dy, d2)."""
    dx = pos[i, 0] - pos[j, 0]
    dy = pos[i, 1] - pos[j, 1]
    rsum = radius[i] + radius[j]
    d2 = dx * dx + dy * dy
    return d2 <= rsum * rsum, dx, dy, d2


@jit(inline="always")
def open_touching(i, j, dx, dy, d2, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open a contact between the touching grains i and j unless they have one."""
    if in_contact(gcont, gn, ci, cj, i, j):
        return OK
    dist = math.sqrt(d2)
    b1x, b1y, b2x, b2y = body_pointers(rot, i, j, dx / dist, dy / dist)
    mid, tag = new_contact_model(mdata, i, j, math.atan2(b1y, b1x), math.atan2(b2y, b2x))
    return add_contact(
        i, j, mid, tag, b1x, b1y, b2x, b2y, dist, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata
    )


@jit
def form_contacts(pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata):
    """Open a contact for every listed pair that touches (delta >= 0)."""
    for p in range(counts[N_PAIRS]):
        i = nli[p]
        j = nlj[p]
        touch, dx, dy, d2 = touching(pos, radius, i, j)
        if touch:
            status = open_touching(i, j, dx, dy, d2, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata)
            if status != OK:
                return status
    return OK


@jit(inline="always")
def lane_start(n, lanes, lane):
    """First of the items 0..n-1 that lane ``lane`` of ``lanes`` takes (contiguous, balanced)."""
    return (n * lane) // lanes


@jit
def open_contacts(pairs, mids, pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata):
    """Open the initial contacts of a scene, each with its given model."""
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        dx = pos[i, 0] - pos[j, 0]
        dy = pos[i, 1] - pos[j, 1]
        dist = math.sqrt(dx * dx + dy * dy)
        b1x, b1y, b2x, b2y = body_pointers(rot, i, j, dx / dist, dy / dist)
        status = add_contact(
            i, j, mids[p], NO_TAG, b1x, b1y, b2x, b2y, dist, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, counts, mdata
        )
        if status != OK:
            return status
    return OK


@jit
def compute_forces(
    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref, cells,
    counts, clock, skin, mdata, rebuild,
    # <generated:lane_work>
    # </generated:lane_work>
):
    """Forces and torques at the current positions; opens and closes contacts.

    ``rebuild``: the neighbour list is stale (a grain moved more than skin / 2). The
    multi-threaded kernel takes two arrays more, ``cforce`` (contact capacity, F_ROWS)
    and ``lwork`` (int64, L + grains + 1): see :func:`contact_forces_lanes`.
    """
    if rebuild:
        npairs = build_pairs(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, cells)
        if npairs < 0:
            return PAIRS_FULL
        counts[N_PAIRS] = npairs
        tick(clock, P_NEIGHBOURS)
        count(clock, C_REBUILDS, 1)
    status = form_contacts(pos, rot, radius, ci, cj, cmodel, cptr, cstate, gcont, gn, nli, nlj, counts, mdata)
    tick(clock, P_FORMATION)
    if status != OK:
        return status
    # <generated:contact_pass>
    return contact_forces(
        pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, counts,
        clock, mdata,
    )
    # </generated:contact_pass>


@jit
def contact_forces(
    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, counts, clock,
    mdata,
):
    """Every contact's force and torques, summed on the grains; removes the contacts that break.

    Per block of contacts: their geometry into ``cgeom`` (gathers from the
    grain arrays); the laws' steady forces into ``csteady`` (vectorised:
    contiguous rows in, contiguous rows out); the sums onto the grains
    (scatters), listing in ``cpend`` the contacts the steady pass did not
    handle. Then the full ``force`` for those (spring cuts, breaks).
    Measured for 2046 JKR contacts: 12.9 ns per contact, against 16.5 for one
    loop calling ``force``.
    """
    n = counts[N_CONTACTS]
    block = cgeom.shape[1]
    frc[:, :] = 0.0
    trq[:] = 0.0
    pending = np.int64(0)
    # In blocks, so that the scratch rows stay in the L1/L2 caches however many contacts there are.
    for start in range(0, n, block):
        stop = min(n, start + block)
        steady_block(pos, rot, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, start, stop, mdata)
        tick(clock, P_STEADY)
        for b in range(stop - start):
            k = np.uint64(start + b)
            pending = steady_sum(rot, frc, trq, ci, cj, cmodel, cptr, cpend, cgeom, csteady, k, b, pending, clock,
                                 mdata)
        tick(clock, P_SUMS)
    return full_laws(
        pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, gcont, gn, nli, nlj, counts, clock, mdata,
        pending,
    )


@jit
def contact_forces_lanes(
    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, counts, clock,
    mdata, cforce, lwork,
):
    """:func:`contact_forces` of the multi-threaded kernel, in one parallel region per step.

    0. The grain pass before it zeroed the forces and torques, in its lanes (:func:`zero_forces`).
    1. Serially, what decides the grains' owners: each grain's lowest contact row, or a lower
       one, in ``lwork[L:-2]`` (:func:`lower_rows`; ``lwork[-2]``: how many rows that accounts
       for, ``lwork[-1]``: the next lane to take, :func:`steady_lanes`).
    2. :func:`steady_lanes`: the contacts in L lanes of contiguous blocks (L = ``cgeom.shape[0]``,
       one scratch block each): every contact's geometry and steady law, and its sums onto
       the grains that the lane owns (those whose lowest contact row lies in the lane), as
       :func:`contact_forces` makes them; the additions onto the other grains (the few at a
       lane boundary) are deferred, with the contacts the steady pass cut or left.
    3. Serially, the deferred contacts in lane order and contact order: the steady cuts'
       energy into the books, the contacts the steady pass left into ``cpend``, the deferred
       additions onto the grains.

    Then the full law of the pending contacts, serially as there (they may break, which moves
    rows). A grain's owner adds its contacts first and in ascending row order, which puts its
    lowest ones first; the later lanes' additions follow in lane order and row order: every
    addition to a grain's force and torque and to the energy books happens in the serial
    kernel's order whatever the number of threads and lanes, so the results do not depend on
    them, bit for bit, and there are no atomics.
    """
    n = counts[N_CONTACTS]
    lanes = cgeom.shape[0]
    lowest = lwork[lanes:-2]
    lower_rows(ci, cj, lowest, lwork[-2], n)
    tick(clock, P_OWNERS)
    steady_lanes(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, lowest, n, clock, mdata,
                 cforce, cpend, lwork)
    tick(clock, P_STEADY)
    pending = np.int64(0)
    blocks = (n + FORCE_BLOCK - 1) // FORCE_BLOCK
    for lane in range(lanes):
        lo = lane_start(blocks, lanes, lane) * FORCE_BLOCK
        count(clock, C_LISTED, lwork[lane])
        # In place: the pending rows so far are no more than the contacts before lo.
        for q in range(lo, lo + lwork[lane]):
            k = cpend[q]
            handled = cforce[k, F_HANDLED]
            if handled == 0.0:
                cpend[pending] = k
                pending += 1
                continue
            if handled == CUT:
                steady_book(mdata, cmodel[k], cforce[k, F_LOSS])
                count(clock, C_STEADY_CUTS, 1)
            defer = cforce[k, F_DEFER]
            if defer == DEFER_I or defer == DEFER_I + DEFER_J:
                add_to_grain(frc, trq, np.uint64(ci[k]), cforce[k, F_X], cforce[k, F_Y], cforce[k, F_M1])
                count(clock, C_DEFERRED, 1)
            if defer >= DEFER_J:
                add_to_grain(frc, trq, np.uint64(cj[k]), -cforce[k, F_X], -cforce[k, F_Y], cforce[k, F_M2])
                count(clock, C_DEFERRED, 1)
    tick(clock, P_DEFERRED)
    status = full_laws(
        pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, gcont, gn, nli, nlj, counts, clock, mdata,
        pending,
    )
    # A break moved the last contact into the broken one's row (a pending one): its grains
    # may now have a lower row. The rows opened by the next step's formation follow.
    for p in range(pending):
        k = cpend[p]
        if k < counts[N_CONTACTS]:
            lower_rows(ci, cj, lowest, k, k + 1)
    lwork[-2] = counts[N_CONTACTS]
    return status


@jit(inline="always")
def lower_rows(ci, cj, lowest, known, n):
    """Keep ``lowest[g]`` at or below grain g's lowest contact row, for rows ``known``..n-1
    (``known`` < 0: every row, from scratch). A grain some later lane has a contact of is
    owned by an earlier one when ``lowest`` lies before that lane's first row. A number
    below the true lowest row only defers a lane's additions onto a grain that no earlier
    lane adds to: the serial pass adds them in the same order, the same numbers. One above
    would lose the order, and cannot arise: rows change only when contacts open (at the end
    of the table: these rows ``known``.., the contacts formed since the last step) and when
    one breaks (the last contact moves into its row). So the table is walked once per chunk
    (``Simulation`` sets ``known`` = -1 before each: the state may have been restored), not
    once per step (measured with the forces' zeroing: 250 us a step, serial, at 2 x 16384
    grains, load 8)."""
    if known < 0:
        # Down the rows: the last row written for a grain is its lowest. A grain without
        # contacts keeps a stale number that no contact reads until it gets one (a lower one).
        for k in range(n - 1, -1, -1):
            lowest[ci[k]] = k
            lowest[cj[k]] = k
        return
    for k in range(known, n):
        lowest[ci[k]] = min(lowest[ci[k]], k)
        lowest[cj[k]] = min(lowest[cj[k]], k)


# Columns of the multi-threaded contact pass's rows for the contacts it defers (cforce): the
# force on grain i (world frame), the torques on grains i and j, csteady's HANDLED and S_LOSS,
# and which grains' additions were deferred: the sum of DEFER_I (grain i's) and DEFER_J (grain
# j's), 0.0 for a contact listed only for its cut or for the full law.
F_X, F_Y, F_M1, F_M2, F_HANDLED, F_LOSS, F_DEFER = range(7)
F_ROWS = 8  # 64 bytes a contact: one cache line
DEFER_I, DEFER_J = 1.0, 2.0


@jit(inline="always")
def add_to_grain(frc, trq, g, fx, fy, m):
    """Add a force (world frame) and a torque to grain g (one side of :func:`add_to_grains`)."""
    frc[g, 0] += fx
    frc[g, 1] += fy
    trq[g] += m


@jit  # <parallel>
def steady_lanes(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, lowest, n, clock, mdata,
                 cforce, cpend, lwork):
    """:func:`steady_block` of every block of contacts, in L lanes of contiguous blocks, each
    run by the next thread free: lane l takes blocks ``lane_start(blocks, L, l)`` on in scratch
    block l, adds each contact's results onto the grains it owns (see
    :func:`contact_forces_lanes`) and lists, in order, in ``cpend`` from its first contact on
    (their number in ``lwork[l]``), the contacts with an addition onto another lane's grain, or
    that the steady pass left or cut, each with its row of ``cforce``.

    Each lane writes only its own scratch, its own contacts' rows of ``cstate``, ``cptr``,
    ``cforce`` and ``cpend``, and its own grains' ``frc`` and ``trq``: no two threads write
    the same memory, and what a lane computes does not depend on which thread runs it. A
    parallel loop cannot take tuples of arrays (numba 0.68), so the laws get the tuples
    ``(params,)`` made inside it: a steady force reads only its parameters.
    """
    lanes = cgeom.shape[0]
    blocks = (n + FORCE_BLOCK - 1) // FORCE_BLOCK
    ahead = lwork.shape[0] - 1
    lwork[ahead] = 0
    # <generated:lane_params>
    # </generated:lane_params>
    # One worker per thread (grain_lanes: NUMBA_NUM_THREADS), each taking the next lane not
    # yet taken until none is left. numba's own schedule gives each thread a fixed contiguous
    # share of a prange's iterations, with or without parallel_chunksize (measured: OpenMP's
    # static schedule), so with more lanes than threads a thread held up made the region wait.
    for worker in prange(grain_lanes()):
        # <generated:lane_mdata>
        params = mdata
        # </generated:lane_mdata>
        lane = take_next(lwork, ahead)
        while lane < lanes:
            since = stamp()
            first = lane_start(blocks, lanes, lane) * FORCE_BLOCK
            lwork[lane] = steady_lane(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cgeom[lane],
                                      csteady[lane], lowest, first,
                                      min(n, lane_start(blocks, lanes, lane + 1) * FORCE_BLOCK), params, cforce, cpend)
            lane_clock(clock, lane, since)
            lane = take_next(lwork, ahead)


@jit
def steady_lane(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, geom, steady, lowest, first, end, mdata,
                cforce, cpend):
    """One lane of :func:`steady_lanes`: contacts first..end-1, in blocks of scratch ``geom`` and
    ``steady``; returns how many it listed. A function of its own, not the parallel loop's
    body: there LLVM gets the arrays through the loop's argument block, here as a serial
    function gets them (measured on one thread, 2 x 16384 grains: the body inlined cost
    1.04-1.10x the serial kernel's laws and sums)."""
    listed = np.int64(0)
    for start in range(first, end, FORCE_BLOCK):
        stop = min(end, start + FORCE_BLOCK)
        steady_block(pos, rot, radius, ci, cj, cmodel, cptr, cstate, geom, steady, start, stop, mdata)
        for k in range(start, stop):
            b = k - start
            handled = steady[HANDLED, b]
            if handled == CUT:
                cut_pointers(rot, ci, cj, cptr, steady, k, b)
            if handled == 0.0:
                cforce[k, F_HANDLED] = 0.0
                cpend[first + listed] = k
                listed += 1
                continue
            gi = np.uint64(ci[k])
            gj = np.uint64(cj[k])
            # An earlier lane owns the grain when its lowest row lies before this lane's first
            # (one load per grain; a search of the grain's contact list cost lanes after the
            # first ~30 % more than the first, measured on one thread, 2 x 16384 grains).
            defer = DEFER_I * (lowest[gi] < first) + DEFER_J * (lowest[gj] < first)
            fx, fy = world_force(steady[S_FN, b], steady[S_FT, b], geom[G_NCX, b], geom[G_NCY, b])
            if defer == 0.0 or defer == DEFER_J:
                add_to_grain(frc, trq, gi, fx, fy, steady[S_M1, b])
            if defer < DEFER_J:
                add_to_grain(frc, trq, gj, -fx, -fy, steady[S_M2, b])
            if defer != 0.0 or handled != 1.0:
                cforce[k, F_X] = fx
                cforce[k, F_Y] = fy
                cforce[k, F_M1] = steady[S_M1, b]
                cforce[k, F_M2] = steady[S_M2, b]
                cforce[k, F_HANDLED] = handled
                cforce[k, F_LOSS] = steady[S_LOSS, b]
                cforce[k, F_DEFER] = defer
                cpend[first + listed] = k
                listed += 1
    return listed


@jit(inline="always")
def steady_block(pos, rot, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, start, stop, mdata):
    """Contacts start..stop-1: their geometry into ``cgeom`` (gathers from the grain
    arrays), their steady forces into ``csteady``."""
    present = np.int64(0)
    # Flat views: a row of a 2D array is found by a multiplication by its run-time row
    # length, of the flat view by a constant (a shift).
    posf = pos.reshape(pos.size)
    rotf = rot.reshape(rot.size)
    cptrf = cptr.reshape(cptr.size)
    for b in range(stop - start):
        # Unsigned contact and grain indices: numba then emits no negative-index
        # wraparound per access (measured: -7 % per contact for the grains' on the Intel
        # host; the contacts' a further 0.92x of the contact pass on the AMD one).
        k = np.uint64(start + b)
        gi = np.uint64(ci[k])
        gj = np.uint64(cj[k])
        # The centre offset, made the unit vector nc by the loop below.
        cgeom[G_NCX, b], cgeom[G_NCY, b] = centre_offset(posf, gi, gj)
        n1x, n1y, n2x, n2y = world_pointers(rotf, cptrf, k, gi, gj)
        cgeom[G_N1X, b] = n1x
        cgeom[G_N1Y, b] = n1y
        cgeom[G_N2X, b] = n2x
        cgeom[G_N2Y, b] = n2y
        cgeom[G_RI, b] = radius[gi]
        cgeom[G_RJ, b] = radius[gj]
        present |= 1 << cmodel[k]
    # The square root and the division in a loop of their own, over the flat view at constant
    # row offsets, which LLVM vectorises (measured on the AMD host: 0.93x of this function
    # against contact_geometry in the gather loop; the same operations, so the same bits).
    geom = cgeom.reshape(cgeom.size)
    for b in range(stop - start):
        dist, ncx, ncy = distance(geom[G_NCX * FORCE_BLOCK + b], geom[G_NCY * FORCE_BLOCK + b])
        geom[G_DIST * FORCE_BLOCK + b] = dist
        geom[G_NCX * FORCE_BLOCK + b] = ncx
        geom[G_NCY * FORCE_BLOCK + b] = ncy
    steady_forces(mdata, cmodel, cstate, cgeom, csteady, start, stop, present)


@jit(inline="always")
def cut_pointers(rot, ci, cj, cptr, csteady, k, b):
    """Contact k (column b of its block), after a spring cut of the steady pass: its new
    pointers (the steady pass stored its new steady slot). Writes contact k's rows only."""
    store_pointers(rot, cptr, k, np.uint64(ci[k]), np.uint64(cj[k]), csteady[S_N1X, b],
                   csteady[S_N1Y, b], csteady[S_N2X, b], csteady[S_N2Y, b])


@jit(inline="always")
def steady_sum(rot, frc, trq, ci, cj, cmodel, cptr, cpend, cgeom, csteady, k, b, pending, clock, mdata):
    """Contact k (column b of its block): when the steady pass handled it, its steady force and
    torques onto its grains and, after a spring cut, its new pointers (:func:`cut_pointers`)
    and the energy the cut dissipated into the books; else its row into ``cpend``. Returns the
    new number of pending contacts.

    ``handled`` is read and tested once, before any store: with the contact's stores made in a
    function called apart before this, LLVM loaded and tested it again after those stores
    (which it cannot tell from ``csteady``'s), and kept more of the arrays on the stack
    (measured on the AMD host: 0.93x of the contact pass, with the same stores in the same
    order)."""
    handled = csteady[HANDLED, b]
    if handled == 0.0:
        cpend[pending] = k
        return pending + 1
    if handled == CUT:
        cut_pointers(rot, ci, cj, cptr, csteady, k, b)
        steady_book(mdata, cmodel[k], csteady[S_LOSS, b])
        count(clock, C_STEADY_CUTS, 1)
    add_to_grains(
        frc, trq, np.uint64(ci[k]), np.uint64(cj[k]), csteady[S_FN, b], csteady[S_FT, b], csteady[S_M1, b],
        csteady[S_M2, b], cgeom[G_NCX, b], cgeom[G_NCY, b],
    )
    return pending


@jit
def full_laws(
    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, gcont, gn, nli, nlj, counts, clock, mdata,
    pending,
):
    """The full ``force`` of the ``pending`` contacts listed in ``cpend`` (spring cuts,
    breaks: a broken contact is removed and its pair listed again), summed onto the grains."""
    count(clock, C_CONTACT_STEPS, counts[N_CONTACTS])
    count(clock, C_FULL_LAW, pending)
    # Descending rows: removing a contact moves the last one into its row,
    # and the last one is never still pending.
    for p in range(pending - 1, -1, -1):
        k = cpend[p]
        i = ci[k]
        j = cj[k]
        gi = np.uint64(i)
        gj = np.uint64(j)
        dist, ncx, ncy, n1x, n1y, n2x, n2y = contact_geometry(pos, rot, cptr, k, gi, gj)
        fn, ft, m1, m2, dth1, dth2, broken = model_force(
            mdata, cmodel[k], cstate, k, radius[gi], radius[gj], dist, ncx, ncy, n1x, n1y, n2x, n2y
        )
        if broken:
            on_break(mdata, cmodel[k], cstate, k, i, j, radius[i], radius[j],
                     math.atan2(cptr[k, 1], cptr[k, 0]), math.atan2(cptr[k, 3], cptr[k, 2]))
            remove_contact(k, ci, cj, cmodel, cptr, cstate, gcont, gn, counts)
            status = list_pair_again(i, j, nli, nlj, counts)
            if status != OK:
                return status
            continue
        if dth1 != 0.0 or dth2 != 0.0:
            turn_pointers(cptr, k, dth1, dth2)
        add_to_grains(frc, trq, gi, gj, fn, ft, m1, m2, ncx, ncy)
    tick(clock, P_FULL_LAW)
    return OK


@jit
def contact_geometry(pos, rot, cptr, k, gi, gj):
    """Centre distance, unit vector nc from grain j to i, and the world-frame pointers of contact k."""
    dx, dy = centre_offset(pos.reshape(pos.size), gi, gj)
    return distance(dx, dy) + world_pointers(rot.reshape(rot.size), cptr.reshape(cptr.size), k, gi, gj)


@jit(inline="always")
def centre_offset(posf, gi, gj):
    """The vector from grain gj's centre to grain gi's (``posf``: the flat (2N,) view)."""
    xi, yi = pair_at(posf, gi)
    xj, yj = pair_at(posf, gj)
    return xi - xj, yi - yj


@jit(inline="always")
def pair_at(flat, g):
    """Row g (unsigned) of a flat view of an (N, 2) array. The offsets are unsigned too: an
    integer literal would make them signed, and numba would wrap them around again."""
    at = np.uint64(2) * np.uint64(g)
    return flat[at], flat[at + np.uint64(1)]


@jit(inline="always")
def distance(dx, dy):
    """The length of (dx, dy) and the unit vector along it."""
    dist = math.sqrt(dx * dx + dy * dy)
    inv = 1.0 / dist
    return dist, dx * inv, dy * inv


@jit(inline="always")
def world_pointers(rotf, cptrf, k, gi, gj):
    """Contact k's pointers n1 (on grain gi) and n2 (on gj) in the world frame (``rotf``,
    ``cptrf``: the flat views of ``rot`` and ``cptr``)."""
    c1, s1 = pair_at(rotf, gi)
    c2, s2 = pair_at(rotf, gj)
    b1x, b1y = pair_at(cptrf, np.uint64(2) * np.uint64(k))
    b2x, b2y = pair_at(cptrf, np.uint64(2) * np.uint64(k) + np.uint64(1))
    return c1 * b1x - s1 * b1y, s1 * b1x + c1 * b1y, c2 * b2x - s2 * b2y, s2 * b2x + c2 * b2y


@jit
def add_to_grains(frc, trq, gi, gj, fn, ft, m1, m2, ncx, ncy):
    """Add a contact's force (fn along nc, ft along t = z x nc) and torques to grains i and j."""
    fx, fy = world_force(fn, ft, ncx, ncy)
    frc[gi, 0] += fx
    frc[gi, 1] += fy
    frc[gj, 0] -= fx
    frc[gj, 1] -= fy
    trq[gi] += m1
    trq[gj] += m2


@jit(inline="always")
def world_force(fn, ft, ncx, ncy):
    """A contact's force on grain i in the world frame: fn along nc, ft along t = z x nc."""
    return fn * ncx - ft * ncy, fn * ncy + ft * ncx


@jit
def store_pointers(rot, cptr, k, gi, gj, n1x, n1y, n2x, n2y):
    """Contact k's body-frame pointers from its world-frame ones n1 (on grain gi), n2 (on gj)."""
    cptr[k, 0], cptr[k, 1] = to_body(rot, gi, n1x, n1y)
    cptr[k, 2], cptr[k, 3] = to_body(rot, gj, n2x, n2y)


@jit
def turn_pointers(cptr, k, dth1, dth2):
    """Turn contact k's body-frame pointers by the angles a spring cut asked for.

    2D rotations commute: a world rotation is the same body rotation.
    """
    cptr[k, 0], cptr[k, 1] = rotate(cptr[k, 0], cptr[k, 1], dth1)
    cptr[k, 2], cptr[k, 3] = rotate(cptr[k, 2], cptr[k, 3], dth2)


@jit  # <calls parallel counts>
def run_chunk(
    nsteps, dt, skin, pos, vel, frc, phi, rot, omega, trq, radius, inv_mass, inv_inertia,
    ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref, cells, counts, clock, mdata,
    # <generated:lane_work>
    # </generated:lane_work>
):
    """Advance ``nsteps`` velocity-Verlet steps; returns (status, steps done).

    A status other than OK leaves the arrays mid-step: the caller restores the
    chunk's starting state, enlarges what overflowed and runs the chunk again.
    """
    if nsteps <= 0:
        return OK, 0
    stale = 0.25 * skin * skin
    # Flat views of the (N, 2) arrays: with a constant stride LLVM vectorises
    # the grain passes (measured: 12.7 -> 10 us per pass for 2048 grains).
    posf = pos.reshape(pos.size)
    velf = vel.reshape(vel.size)
    frcf = frc.reshape(frc.size)
    rotf = rot.reshape(rot.size)
    reff = posref.reshape(posref.size)
    tick(clock, P_OUTSIDE)
    far = kick_drift(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff)
    tick(clock, P_GRAINS)
    for step in range(nsteps):
        status = compute_forces(
            pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj, posref,
            cells, counts, clock, skin, mdata, far > 0,
            # <generated:lane_work>
            # </generated:lane_work>
        )
        if status != OK:
            return status, step
        counts[N_STEPS] += 1
        count(clock, C_STEPS, 1)
        if step + 1 < nsteps:
            # One pass over the grains ends this step and starts the next:
            # the same operations in the same order as two passes.
            bad, far = kick_kick_drift(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff)
        else:
            bad = kick(dt, velf, frcf, omega, trq, inv_mass, inv_inertia)
        tick(clock, P_GRAINS)
        if bad:
            return NON_FINITE, step + 1
    return OK, nsteps


@jit
def impulse(i, dt, frcf, trq, inv_mass, inv_inertia):
    """Half a step's change of grain i's velocities under its current force and torque."""
    half = 0.5 * dt
    return half * inv_mass[i] * frcf[2 * i], half * inv_mass[i] * frcf[2 * i + 1], half * inv_inertia[i] * trq[i]


@jit
def kicked(i, dt, velf, frcf, omega, trq, inv_mass, inv_inertia):
    """Grain i's velocities after a half kick, and the kick: (vx, vy, w, ax, ay, aw)."""
    ax, ay, aw = impulse(i, dt, frcf, trq, inv_mass, inv_inertia)
    return velf[2 * i] + ax, velf[2 * i + 1] + ay, omega[i] + aw, ax, ay, aw


@jit
def non_finite(vx, vy, w):
    """1 if one of the velocities is nan or inf, else 0 (a sum of these counts them)."""
    return (vx + vy + w) * 0.0 != 0.0


@jit
def drift(i, dt, stale, vx, vy, w, posf, velf, phi, rotf, omega, reff):
    """Grain i takes the velocities (vx, vy, w), moves and turns by one step.

    Returns (moved farther than sqrt(stale) since the last list build,
    turned too fast for the series). Rotation: (cos phi, sin phi) turned by
    a = w dt with the Taylor series of sin a and cos a, whose error at
    |a| < 1e-3 is below a^5/5! ~ 1e-17 rad, then pulled back to unit length
    (a Newton step for 1/sqrt) so rounding cannot accumulate. A faster turn
    leaves rot alone and is reported, for :func:`turn_fast`: written so,
    the pass has no branch and no call, and is vectorised.
    """
    velf[2 * i] = vx
    velf[2 * i + 1] = vy
    omega[i] = w
    x = posf[2 * i] + dt * vx
    y = posf[2 * i + 1] + dt * vy
    posf[2 * i] = x
    posf[2 * i + 1] = y
    a = dt * w
    phi[i] += a
    a2 = a * a
    small = a2 < 1e-6
    sa = a * (1.0 - a2 * (1.0 / 6.0))
    ca = 1.0 - a2 * 0.5 * (1.0 - a2 * (1.0 / 12.0))
    c0 = rotf[2 * i]
    s0 = rotf[2 * i + 1]
    c = c0 * ca - s0 * sa
    s = s0 * ca + c0 * sa
    fix = 1.5 - 0.5 * (c * c + s * s)
    rotf[2 * i] = c * fix if small else c0
    rotf[2 * i + 1] = s * fix if small else s0
    dx = x - reff[2 * i]
    dy = y - reff[2 * i + 1]
    return dx * dx + dy * dy > stale, not small


@jit  # <parallel>
def turn_fast(dt, rotf, omega):
    """Turn by sin and cos the grains :func:`drift` left alone (|omega dt| >= 1e-3)."""
    for i in prange(omega.shape[0]):
        a = dt * omega[i]
        if a * a >= 1e-6:
            c0 = rotf[2 * i]
            s0 = rotf[2 * i + 1]
            ca, sa = math.cos(a), math.sin(a)
            rotf[2 * i] = c0 * ca - s0 * sa
            rotf[2 * i + 1] = s0 * ca + c0 * sa


@jit(inline="always")
def grain_lanes():
    """How many lanes the grain passes split the grains into: one in the serial kernel, in the
    multi-threaded one numba's thread count (``NUMBA_NUM_THREADS``; a run on fewer threads
    runs several lanes per thread). Each grain is independent: any split gives the same numbers."""
    # <generated:grain_lanes>
    return 1
    # </generated:grain_lanes>


@jit(inline="always")
def lane_grains(n, lanes, lane, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff):
    """The grains lane ``lane`` of ``lanes`` moves, as views of the grain arrays (flat (2N,) ones
    included). A grain pass runs its plain loop over them from index 0: a loop over an offset
    range, or a ``prange`` over the grains, keeps numba's negative-index checks, which stop
    LLVM vectorising it (measured: 2.2x the serial pass's time on one thread)."""
    lo = lane_start(n, lanes, lane)
    hi = lane_start(n, lanes, lane + 1)
    return (posf[2 * lo: 2 * hi], velf[2 * lo: 2 * hi], frcf[2 * lo: 2 * hi], phi[lo:hi], rotf[2 * lo: 2 * hi],
            omega[lo:hi], trq[lo:hi], inv_mass[lo:hi], inv_inertia[lo:hi], reff[2 * lo: 2 * hi])


@jit
def zero_forces(frcf, trq):
    """Zero these grains' forces and torques: the multi-threaded kernel's grain passes do it in
    their lanes once the kick has read them, for the contact pass that follows (serially, it
    cost 40-100 us a step at 2 x 16384 grains)."""
    for i in range(trq.shape[0]):
        frcf[2 * i] = 0.0
        frcf[2 * i + 1] = 0.0
        trq[i] = 0.0


@jit
def kick_drift_grains(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff):
    """:func:`kick_drift` of the grains of these arrays, without the fast turns: (far, fast)."""
    far = 0
    fast = 0
    for i in range(omega.shape[0]):
        vx, vy, w, _, _, _ = kicked(i, dt, velf, frcf, omega, trq, inv_mass, inv_inertia)
        moved, turned = drift(i, dt, stale, vx, vy, w, posf, velf, phi, rotf, omega, reff)
        far += moved
        fast += turned
    return far, fast


@jit  # <parallel counts>
def kick_drift(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff):
    """First half of a step: half kick, drift and turn of every grain (flat (2N,) views), in
    lanes of contiguous grains (:func:`lane_grains`).

    Returns how many grains moved farther than sqrt(stale) since the neighbour list was built.
    """
    lanes = grain_lanes()
    far = 0
    fast = 0
    for lane in prange(lanes):
        p, v, f, ph, r, o, t, im, ii, rf = lane_grains(omega.shape[0], lanes, lane, posf, velf, frcf, phi, rotf, omega,
                                                       trq, inv_mass, inv_inertia, reff)
        moved, turned = kick_drift_grains(dt, stale, p, v, f, ph, r, o, t, im, ii, rf)
        far += moved
        fast += turned
        # <generated:lane_zero>
        pass
        # </generated:lane_zero>
    if fast:
        turn_fast(dt, rotf, omega)
    return far


@jit
def kick_grains(dt, velf, frcf, omega, trq, inv_mass, inv_inertia):
    """:func:`kick` of the grains of these arrays."""
    bad = 0
    for i in range(omega.shape[0]):
        vx, vy, w, _, _, _ = kicked(i, dt, velf, frcf, omega, trq, inv_mass, inv_inertia)
        velf[2 * i] = vx
        velf[2 * i + 1] = vy
        omega[i] = w
        bad += non_finite(vx, vy, w)
    return bad


@jit  # <parallel counts>
def kick(dt, velf, frcf, omega, trq, inv_mass, inv_inertia):
    """Second half kick of every grain, in lanes (:func:`lane_grains`); returns how many have a
    velocity that is not finite."""
    lanes = grain_lanes()
    bad = 0
    for lane in prange(lanes):
        lo = lane_start(omega.shape[0], lanes, lane)
        hi = lane_start(omega.shape[0], lanes, lane + 1)
        bad += kick_grains(dt, velf[2 * lo: 2 * hi], frcf[2 * lo: 2 * hi], omega[lo:hi], trq[lo:hi],
                           inv_mass[lo:hi], inv_inertia[lo:hi])
    return bad


@jit
def kick_kick_drift_grains(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff):
    """:func:`kick_kick_drift` of the grains of these arrays, without the fast turns: (bad, far, fast)."""
    bad = 0
    far = 0
    fast = 0
    for i in range(omega.shape[0]):
        vx, vy, w, ax, ay, aw = kicked(i, dt, velf, frcf, omega, trq, inv_mass, inv_inertia)
        bad += non_finite(vx, vy, w)
        moved, turned = drift(i, dt, stale, vx + ax, vy + ay, w + aw, posf, velf, phi, rotf, omega, reff)
        far += moved
        fast += turned
    return bad, far, fast


@jit  # <parallel counts>
def kick_kick_drift(dt, stale, posf, velf, frcf, phi, rotf, omega, trq, inv_mass, inv_inertia, reff):
    """:func:`kick` of one step and :func:`kick_drift` of the next in one pass, in lanes
    (:func:`lane_grains`): (bad, far)."""
    lanes = grain_lanes()
    bad = 0
    far = 0
    fast = 0
    for lane in prange(lanes):
        p, v, f, ph, r, o, t, im, ii, rf = lane_grains(omega.shape[0], lanes, lane, posf, velf, frcf, phi, rotf, omega,
                                                       trq, inv_mass, inv_inertia, reff)
        wrong, moved, turned = kick_kick_drift_grains(dt, stale, p, v, f, ph, r, o, t, im, ii, rf)
        bad += wrong
        far += moved
        fast += turned
        # <generated:lane_zero>
        pass
        # </generated:lane_zero>
    if fast:
        turn_fast(dt, rotf, omega)
    return bad, far


@jit
def elastic_energies(pos, rot, radius, ci, cj, cmodel, cptr, cstate, counts, mdata):
    """Stored elastic energy of every contact, added by mode into each model's buffer."""
    for k in range(counts[N_CONTACTS]):
        gi = np.uint64(ci[k])
        gj = np.uint64(cj[k])
        dist, ncx, ncy, n1x, n1y, n2x, n2y = contact_geometry(pos, rot, cptr, k, gi, gj)
        model_energy(mdata, cmodel[k], cstate, k, radius[gi], radius[gj], dist, ncx, ncy, n1x, n1y, n2x, n2y)
