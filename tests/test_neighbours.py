"""The neighbour-list builds list the same pairs in the same order as the plain rule.

The order matters, not only the set: contacts that form in the same step take
their rows in list order, and the rows fix the order of the force sums, so a
build that found the same pairs in another order would change a run's bits.
The reference below is the rule written out in Python: grains in ascending
order; for each, the cells of the grid (edge 2 r_max + skin) around its own in
scan order (x offset, then y, then z, each -1, 0, 1); in each cell the grains
of higher index in descending order; a pair listed when closer than
r_i + r_j + skin and not a contact. Scenes: clusters scattered over a box far
larger than the hash table (so buckets mix cells, as when fragments fly apart),
with contacts among the close pairs, and a hash table of the fewest buckets allowed
(2 N rounded up: most of them hold grains of several cells).
"""

import itertools
import math

import numpy as np
import pytest

from grainsim.kernel.neighbours import build_pairs, build_pairs3

R = 1e-7


def reference(pos, radius, skin, contacts):
    """The pairs the rule lists, in its order."""
    n, dim = pos.shape
    h = 2.0 * radius.max() + skin
    cell = [tuple(int(math.floor(x / h)) for x in p) for p in pos]
    out = []
    for i in range(n):
        for offset in itertools.product((-1, 0, 1), repeat=dim):
            target = tuple(c + o for c, o in zip(cell[i], offset))
            for j in range(n - 1, i, -1):
                if cell[j] != target or (i, j) in contacts or (j, i) in contacts:
                    continue
                d2 = 0.0
                for a in range(dim):
                    d = pos[i, a] - pos[j, a]
                    d2 = d2 + d * d
                reach = radius[i] + radius[j] + skin
                if d2 < reach * reach:
                    out.append((i, j))
    return out


def scene(seed, dim, n=240):
    """Grains in clusters of touching neighbours scattered over a box of 400 R, some pairs
    made contacts: positions, radii, skin, and the contact tables the builds read."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-200 * R, 200 * R, (n // 12, dim))
    pos = centres[rng.integers(0, len(centres), n)] + rng.uniform(-4 * R, 4 * R, (n, dim))
    radius = rng.uniform(0.8 * R, 1.2 * R, n)
    skin = 0.2 * R
    dist = np.linalg.norm(pos[:, None] - pos[None], axis=2)
    close = np.argwhere(np.triu(dist < radius[:, None] + radius[None] + skin, 1))
    chosen = close[rng.random(len(close)) < 0.4]
    gcont = np.zeros((n, 1 + len(chosen)), dtype=np.int64)
    gn = np.zeros(n, dtype=np.int64)
    # The contact rows name grain i or j either way round, as the kernel's do.
    flip = rng.random(len(chosen)) < 0.5
    ci = np.where(flip, chosen[:, 1], chosen[:, 0]).astype(np.int64)
    cj = np.where(flip, chosen[:, 0], chosen[:, 1]).astype(np.int64)
    for k, (i, j) in enumerate(zip(ci, cj)):
        for g in (i, j):
            gcont[g, gn[g]] = k
            gn[g] += 1
    return pos, radius, skin, gcont, gn, np.append(ci, 0), np.append(cj, 0), {tuple(p) for p in chosen}


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("buckets", [512, 8192])
def test_build_lists_the_rule_s_pairs_in_its_order(seed, dim, buckets):
    pos, radius, skin, gcont, gn, ci, cj, contacts = scene(seed, dim)
    n = len(radius)
    expected = reference(pos, radius, skin, contacts)
    assert len(expected) > 30 and len(contacts) > 30  # the scene holds both kinds of close pairs
    nli, nlj = np.zeros(20 * n, dtype=np.int64), np.zeros(20 * n, dtype=np.int64)
    posref = np.zeros_like(pos)
    build, rows = (build_pairs, 4) if dim == 2 else (build_pairs3, 5)
    count = build(pos, radius, skin, gcont, gn, ci, cj, nli, nlj, posref, np.zeros((rows, buckets), dtype=np.int64))
    assert list(zip(nli[:count].tolist(), nlj[:count].tolist())) == expected
    assert np.array_equal(posref, pos)
    # A list one pair too short: the build says so rather than writing past it.
    short = len(expected) - 1
    nli[:], nlj[:] = -7, -7
    assert build(pos, radius, skin, gcont, gn, ci, cj, nli[:short], nlj[:short], posref,
                 np.zeros((rows, buckets), dtype=np.int64)) == -1
    assert np.all(nli[short:] == -7) and np.all(nlj[short:] == -7)
