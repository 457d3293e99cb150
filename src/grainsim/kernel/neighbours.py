"""Verlet neighbour list built from a hashed cell grid, O(N), jitted.

The list holds the pairs that may *form* a contact before the next rebuild:
pairs closer than r_i + r_j + skin that are not in contact already. Existing
contacts live in the contact table and never depend on this list, so a
contact stretched far past the list's reach (a JKR contact near -delta_c, a
sintered neck) is never lost at a rebuild: the failure LAMMPS had with JKR
(its issues #4060, #4685). A contact that breaks puts its pair back on the
list, so it can re-form before the next rebuild.

The grid is a hash table of cells (size 2 N rounded up to a power of two),
so its memory stays O(N) however far fragments fly apart.
"""

from __future__ import annotations

import math

from grainsim.jit import jit

@jit
def in_contact(gcont, gn, ci, cj, i, j):
    """Whether grains i and j share a contact (scans i's few contacts)."""
    for m in range(gn[i]):
        k = gcont[i, m]
        if ci[k] == j or cj[k] == j:
            return True
    return False


@jit
def _cell_hash(cx, cy, mask):
    return ((cx * 73856093) ^ (cy * 19349663)) & mask


@jit
def cell_size(radius, skin):
    """Edge of the grid's cells: 2 r_max + skin, so every candidate pair sits in neighbouring cells."""
    rmax = 0.0
    for i in range(radius.shape[0]):
        rmax = max(rmax, radius[i])
    return 2.0 * rmax + skin


@jit(inline="always")
def mark_partners(gcont, gn, ci, cj, i, partner):
    """Mark i's contact partners j with partner[j] = i: a pair test then knows whether j is one
    with a load, not a scan of i's contacts (whose end and result mispredict)."""
    for m in range(gn[i]):
        k = gcont[i, m]
        partner[ci[k] + cj[k] - i] = i


@jit(inline="always")
def offer_pair(i, j, d2, keep, radius, skin, partner, nli, nlj, npairs):
    """Pair (i, j) at squared distance d2 appended when ``keep`` (the cell test) holds, it is
    within reach and j is not a contact partner of i (:func:`mark_partners`): the new count.

    Without a branch: the pair is written at ``npairs`` in any case (a later one overwrites it
    unless counted), which the list's capacity bounds. A count past the capacity means the list
    is full; the caller returns -1."""
    reach = radius[i] + radius[j] + skin
    if npairs < nli.shape[0]:
        nli[npairs] = i
        nlj[npairs] = j
    return npairs + (keep & (d2 < reach * reach) & (partner[j] != i))


@jit
def build_pairs(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, cells):
    """Fill nli/nlj with the candidate pairs; returns their number, -1 on overflow.

    ``cells`` is scratch space, (4, M) int64 with M >= 2 N a power of two:
    the hash table's heads, each grain's next grain in its bucket (from column
    N on, the marks of :func:`mark_partners`), and its cell coordinates.

    The order is part of the result (contacts that form in one step take their
    rows in it): grains i ascending; the 9 cells around i's, x offset then y; in
    each, the grains j > i in descending order (tests/test_neighbours.py).
    """
    n = pos.shape[0]
    h = cell_size(radius, skin)
    mask = cells.shape[1] - 1
    head = cells[0]
    nxt = cells[1]
    cx = cells[2]
    cy = cells[3]
    head[:] = -1
    for i in range(n):
        cx[i] = int(math.floor(pos[i, 0] / h))
        cy[i] = int(math.floor(pos[i, 1] / h))
        b = _cell_hash(cx[i], cy[i], mask)
        nxt[i] = head[b]
        head[b] = i
        posref[i, 0] = pos[i, 0]
        posref[i, 1] = pos[i, 1]
    partner = cells[1, n:]
    partner[:n] = -1
    npairs = 0
    for i in range(n):
        mark_partners(gcont, gn, ci, cj, i, partner)
        for ox in range(-1, 2):
            for oy in range(-1, 2):
                tx = cx[i] + ox
                ty = cy[i] + oy
                j = head[_cell_hash(tx, ty, mask)]
                # A bucket lists its grains in descending order: past j <= i it has no more pairs.
                while j > i:
                    dx = pos[i, 0] - pos[j, 0]
                    dy = pos[i, 1] - pos[j, 1]
                    # Buckets can mix cells: keep only grains of the cell visited.
                    npairs = offer_pair(i, j, dx * dx + dy * dy, (cx[j] == tx) & (cy[j] == ty), radius, skin, partner,
                                        nli, nlj, npairs)
                    j = nxt[j]
        if npairs > nli.shape[0]:
            return -1
    return npairs


@jit
def _cell_hash3(cx, cy, cz, mask):
    return ((cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791)) & mask


@jit
def build_pairs3(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, cells):
    """:func:`build_pairs` in 3D: ``pos`` (N, 3), ``cells`` (5, M) (heads, next grains,
    cell coordinates x, y, z), the 27 cells around each grain's."""
    n = pos.shape[0]
    h = cell_size(radius, skin)
    mask = cells.shape[1] - 1
    head, nxt, cx, cy, cz = cells[0], cells[1], cells[2], cells[3], cells[4]
    head[:] = -1
    for i in range(n):
        cx[i] = int(math.floor(pos[i, 0] / h))
        cy[i] = int(math.floor(pos[i, 1] / h))
        cz[i] = int(math.floor(pos[i, 2] / h))
        b = _cell_hash3(cx[i], cy[i], cz[i], mask)
        nxt[i] = head[b]
        head[b] = i
        for d in range(3):
            posref[i, d] = pos[i, d]
    partner = cells[1, n:]
    partner[:n] = -1
    npairs = 0
    for i in range(n):
        mark_partners(gcont, gn, ci, cj, i, partner)
        for o in range(27):
            tx = cx[i] + o // 9 - 1
            ty = cy[i] + (o // 3) % 3 - 1
            tz = cz[i] + o % 3 - 1
            j = head[_cell_hash3(tx, ty, tz, mask)]
            while j > i:
                d2 = (pos[i, 0] - pos[j, 0]) ** 2 + (pos[i, 1] - pos[j, 1]) ** 2 + (pos[i, 2] - pos[j, 2]) ** 2
                npairs = offer_pair(i, j, d2, (cx[j] == tx) & (cy[j] == ty) & (cz[j] == tz), radius, skin, partner,
                                    nli, nlj, npairs)
                j = nxt[j]
        if npairs > nli.shape[0]:
            return -1
    return npairs
