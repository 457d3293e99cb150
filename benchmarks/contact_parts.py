"""The 2D contact pass's parts timed alone, and the probes of what makes them slow.

    python benchmarks/contact_parts.py [--grains 1024] [--after 300] [--calls 20] [--rounds 300]

The standard JKR collision (``common.standard_config``) ``--after`` steps after
the aggregates touch. Every case is a jitted loop over the contact pass's blocks
calling the kernel's own functions on the live state; per round each case runs
``--calls`` times, the cases in turn, and the JSON gives per case the median and
quartiles over the rounds of CPU nanoseconds per contact (thread time) and the
median of its per-round ratio to the whole pass (the host's speed moves by up to
1.7x within seconds, the ratios much less):

* ``contact_forces``: the kernel's whole pass; ``steady_block``: geometry and laws;
  ``geometry``: a gather loop calling ``contact_geometry`` per contact (the gathers with
  the distance's square root and division in them, as ``steady_block`` had them); ``sums``: ``steady_sum`` over
  the blocks as the pass leaves them (the branches on ``handled``, the
  scatters); ``sums_scatters_only``: ``add_to_grains`` alone on the same columns.
* Store-to-load chains (consecutive contacts sharing a grain add to it through
  memory): ``scatter_*`` adds precomputed forces onto the grains in the contacts'
  order (``real``), shuffled, and sorted by grain i; ``scatter_unchained_*`` does the
  same loads and arithmetic but stores into per-contact rows, so no addition waits
  for the one before. The gathers' order: ``geometry_shuffled``, ``geometry_sorted_i``
  with the contacts' grain pairs permuted alike.
* With ``--series S``: for S seconds, 40 whole passes, then three 1-2 ms loops (twelve
  independent floating-point add chains: FP throughput; one chain: the clock, at Zen
  3's 3-cycle add latency; an L1-resident load-add-store loop), in turns; prints their
  spread and how the slow rounds of the pass go with each.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numba
import numpy as np

from common import contact_pass_args, machine, prepare, skip_to_contact, standard_config

nj = numba.njit(error_model="numpy", _nrt=False)


def cases_for(kern, s, md):
    n = s.n_contacts
    block = s.cgeom.shape[1]
    blocks = (n + block - 1) // block
    whole, steady_block, steady_sum = kern.contact_forces, kern.steady_block, kern.steady_sum
    geometry, add = kern.contact_geometry, kern.add_to_grains
    G, S = kern.G_NCX, kern

    @nj
    def pass_whole(calls, pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn,
                   nli, nlj, counts, clock, mdata):
        for _ in range(calls):
            whole(pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj,
                  counts, clock, mdata)

    @nj
    def pass_steady(calls, n, pos, rot, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, mdata):
        for _ in range(calls):
            for start in range(0, n, block):
                steady_block(pos, rot, radius, ci, cj, cmodel, cptr, cstate, cgeom, csteady, start,
                             min(n, start + block), mdata)

    @nj
    def pass_geometry(calls, n, pos, rot, radius, ci, cj, cptr, cgeom):
        for _ in range(calls):
            for start in range(0, n, block):
                for k in range(start, min(n, start + block)):
                    gi, gj = np.uint64(ci[k]), np.uint64(cj[k])
                    b = k - start
                    out = geometry(pos, rot, cptr, k, gi, gj)
                    for r in range(7):
                        cgeom[r, b] = out[r]
                    cgeom[7, b] = radius[gi]
                    cgeom[8, b] = radius[gj]

    @nj
    def pass_sums(calls, n, rot, frc, trq, ci, cj, cmodel, cptr, cpend, geoms, steadys, clock, mdata):
        for _ in range(calls):
            frc[:, :] = 0.0
            trq[:] = 0.0
            pending = np.int64(0)
            for start in range(0, n, block):
                cg, cs = geoms[start // block], steadys[start // block]
                for b in range(min(n, start + block) - start):
                    pending = steady_sum(rot, frc, trq, ci, cj, cmodel, cptr, cpend, cg, cs,
                                         np.uint64(start + b), b, pending, clock, mdata)

    @nj
    def pass_scatters(calls, n, frc, trq, ci, cj, geoms, steadys):
        for _ in range(calls):
            frc[:, :] = 0.0
            trq[:] = 0.0
            for start in range(0, n, block):
                cg, cs = geoms[start // block], steadys[start // block]
                for b in range(min(n, start + block) - start):
                    k = np.uint64(start + b)
                    add(frc, trq, np.uint64(ci[k]), np.uint64(cj[k]), cs[S.S_FN, b], cs[S.S_FT, b], cs[S.S_M1, b],
                        cs[S.S_M2, b], cg[G, b], cg[G + 1, b])

    @nj
    def scatter(calls, n, frc, trq, ci, cj, f):
        for _ in range(calls):
            frc[:, :] = 0.0
            trq[:] = 0.0
            for k in range(n):
                add(frc, trq, np.uint64(ci[k]), np.uint64(cj[k]), f[k, 0], f[k, 1], f[k, 2], f[k, 3], f[k, 4], f[k, 5])

    @nj
    def scatter_unchained(calls, n, frc, trq, ci, cj, f, out):
        for _ in range(calls):
            for k in range(n):
                gi, gj = np.uint64(ci[k]), np.uint64(cj[k])
                fx = f[k, 0] * f[k, 4] - f[k, 1] * f[k, 5]
                fy = f[k, 0] * f[k, 5] + f[k, 1] * f[k, 4]
                out[k, 0] = frc[gi, 0] + fx
                out[k, 1] = frc[gi, 1] + fy
                out[k, 2] = frc[gj, 0] - fx
                out[k, 3] = frc[gj, 1] - fy
                out[k, 4] = trq[gi] + f[k, 2]
                out[k, 5] = trq[gj] + f[k, 3]

    # The blocks' scratch as one pass leaves them, block by block.
    geoms = np.zeros((blocks,) + s.cgeom.shape)
    steadys = np.zeros((blocks,) + s.csteady.shape)
    for i in range(blocks):
        start = i * block
        steady_block(s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cgeom, s.csteady, start,
                     min(n, start + block), md)
        geoms[i], steadys[i] = s.cgeom, s.csteady

    def column(a, row):
        return np.concatenate([a[i, row, : min(n, (i + 1) * block) - i * block] for i in range(blocks)])

    forces = np.stack([column(steadys, r) for r in (S.S_FN, S.S_FT, S.S_M1, S.S_M2)]
                      + [column(geoms, G), column(geoms, G + 1)], axis=1)
    handled = column(steadys, S.HANDLED)
    ci, cj = s.ci[:n].copy(), s.cj[:n].copy()
    orders = {"real": np.arange(n), "shuffled": np.random.default_rng(1).permutation(n),
              "sorted_i": np.lexsort((cj, ci))}
    out = np.zeros((n, 6))
    cases = {
        "contact_forces": (pass_whole, contact_pass_args(s, md)),
        "steady_block": (pass_steady, (n, s.pos, s.rot, s.radius, s.ci, s.cj, s.cmodel, s.cptr, s.cstate, s.cgeom,
                                       s.csteady, md)),
        "sums": (pass_sums, (n, s.rot, s.frc, s.trq, s.ci, s.cj, s.cmodel, s.cptr, s.cpend, geoms, steadys,
                             s.clock, md)),
        "sums_scatters_only": (pass_scatters, (n, s.frc, s.trq, s.ci, s.cj, geoms, steadys)),
    }
    for name, o in orders.items():
        pi, pj = s.ci.copy(), s.cj.copy()
        pi[:n], pj[:n] = ci[o], cj[o]
        suffix = "" if name == "real" else "_" + name
        cases["geometry" + suffix] = (pass_geometry, (n, s.pos, s.rot, s.radius, pi, pj, s.cptr, s.cgeom))
        f = forces[o].copy()
        cases["scatter_" + name] = (scatter, (n, s.frc, s.trq, ci[o].copy(), cj[o].copy(), f))
        cases["scatter_unchained_" + name] = (scatter_unchained, (n, s.frc, s.trq, ci[o].copy(), cj[o].copy(), f, out))
    shared = np.mean((ci[1:] == ci[:-1]) | (ci[1:] == cj[:-1]) | (cj[1:] == ci[:-1]) | (cj[1:] == cj[:-1]))
    facts = {"contacts": n, "blocks": blocks, "unhandled": int((handled == 0.0).sum()),
             "spring_cuts": int((handled == S.CUT).sum()),
             "consecutive_contacts_sharing_a_grain": round(float(shared), 3),
             "consecutive_contacts_sharing_grain_i": round(float(np.mean(ci[1:] == ci[:-1])), 3)}
    return cases, facts


@numba.njit(cache=True)
def fp_wide(n, y):
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = a10 = a11 = 0.0
    for _ in range(n):
        a0 += y; a1 += y; a2 += y; a3 += y; a4 += y; a5 += y  # noqa: E702
        a6 += y; a7 += y; a8 += y; a9 += y; a10 += y; a11 += y  # noqa: E702
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9 + a10 + a11


@numba.njit(cache=True)
def fp_chain(n, y):
    x = 0.0
    for _ in range(n):
        x += y
    return x


@numba.njit(cache=True)
def load_store(calls, a, b):
    for _ in range(calls):
        for i in range(a.shape[0]):
            b[i] = a[i] + b[i]


def series(whole, seconds: float, n: int) -> dict:
    a, b = np.ones(1024), np.zeros(1024)
    fp_wide(10, 1e-9), fp_chain(10, 1e-9), load_store(1, a, b)
    rows = []
    end = time.time() + seconds
    while time.time() < end:
        t0 = time.thread_time()
        whole()
        t1 = time.thread_time()
        fp_wide(500_000, 1e-9)
        t2 = time.thread_time()
        fp_chain(500_000, 1e-9)
        t3 = time.thread_time()
        load_store(500, a, b)
        t4 = time.thread_time()
        rows.append(((t1 - t0) / 40 / n * 1e9, 6e6 / (t2 - t1) / 1e9, 1.5e6 / (t3 - t2) / 1e9, 512_000 / (t4 - t3) / 1e9))
    cpt, *others = np.array(rows).T
    slow = cpt > 1.25 * np.percentile(cpt, 10)
    out = {"samples": len(rows), "slow_rounds (pass > 1.25x its 10th percentile)": int(slow.sum())}
    names = ("contact_pass_ns_per_contact", "fp_adds_per_ns", "clock_ghz_from_add_latency", "l1_elements_per_ns")
    for name, v in zip(names, (cpt, *others)):
        out[name] = {"p10": round(float(np.percentile(v, 10)), 2), "median": round(float(np.median(v)), 2),
                     "p90": round(float(np.percentile(v, 90)), 2)}
        if name != names[0]:
            out[name].update(slow_rounds=round(float(np.median(v[slow])), 2) if slow.any() else None,
                             other_rounds=round(float(np.median(v[~slow])), 2),
                             correlation_with_pass=round(float(np.corrcoef(cpt, v)[0, 1]), 2))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grains", type=int, default=1024, help="grains per aggregate")
    p.add_argument("--after", type=int, default=300, help="steps after the aggregates touch")
    p.add_argument("--calls", type=int, default=20, help="calls per case and round")
    p.add_argument("--rounds", type=int, default=300)
    p.add_argument("--series", type=float, default=0.0, help="seconds of the time series (0: none)")
    args = p.parse_args()
    sim, _ = prepare(standard_config(False, args.grains))
    skip_to_contact(sim)
    sim.advance(args.after)
    s = sim.state
    cases, facts = cases_for(sim.kernel, s, sim.mdata)
    n = s.n_contacts
    for f, a in cases.values():
        f(1, *a)
    times = {name: [] for name in cases}
    for _ in range(args.rounds):
        for name, (f, a) in cases.items():
            t0 = time.thread_time()
            f(args.calls, *a)
            times[name].append((time.thread_time() - t0) / args.calls / n * 1e9)
    ref = np.array(times["contact_forces"])
    result = {"machine": machine(), "state": facts, "calls": args.calls, "rounds": args.rounds, "cpu_ns_per_contact": {}}
    for name, v in times.items():
        v = np.array(v)
        result["cpu_ns_per_contact"][name] = {
            "median": round(float(np.median(v)), 2),
            "quartiles": [round(float(np.percentile(v, q)), 2) for q in (25, 75)],
            "ratio_to_contact_forces": round(float(np.median(v / ref)), 3)}
    if args.series:
        whole, a = cases["contact_forces"]
        result["series"] = series(lambda: whole(40, *a), args.series, n)
    result["machine"]["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
