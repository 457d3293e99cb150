"""The compute section: measured cost of the campaigns and what is left (issue 12, part 3).

Costs come from a run's ``cpu_seconds`` (summary.json; the CPU time of all its
lives), or for runs whose summary has none (written before it was kept, or resumed
from such a checkpoint) from ``run_seconds``, its wall time in its worker: each
worker is one single-threaded run, so that is its cost in core-seconds when the
workers have a core each, and an upper bound when more workers than cores share
them.
Runs of one *point type* (campaign, aggregate generator, beta: beta sets the
time step, hence the number of steps) cost about the same; a type's median
prices its unfinished runs, and a type with no finished run yet is priced at
its campaign's median (marked ``~``), or not at all if the campaign has none.
Unfinished means pending or running (a running run counts whole); failed runs
are not counted (``--retry-failed`` runs them again). A point that several
campaigns share (the sensitivity study's defaults are BCCA runs) runs once, as
``grainsim sweep --reuse`` makes it: an unfinished run is not to go where
another store has that point done, or lists it unfinished before (campaigns in
name order), and a run taken from another store (``reused_from``) cost its
campaign nothing and prices nothing (its own store has it).
"""

from __future__ import annotations

import statistics
from collections import defaultdict

from grainsim.validation.campaigns import Campaign, Entry, runs_done
from grainsim.validation.markdown import table

WORKERS = 2
"""Worker processes of the projection: this machine's two cores."""


def point_type(e: Entry) -> tuple:
    return (e.campaign, e.facts["generator"], e.facts["beta"])


class Prices:
    """Median seconds per point type and per campaign, from the finished runs (``cpu``: from
    the runs whose CPU time was kept, and by it)."""

    def __init__(self, entries: list[Entry], cpu: bool = False):
        by_type, by_campaign = defaultdict(list), defaultdict(list)
        for e in entries:
            seconds = e.cpu_seconds if cpu else e.seconds
            if e.done and seconds is not None and not e.reused:
                by_type[point_type(e)].append(seconds)
                by_campaign[e.campaign].append(seconds)
        self.counts = {k: len(v) for k, v in by_type.items()}
        self.type = {k: statistics.median(v) for k, v in by_type.items()}
        self.campaign = {k: statistics.median(v) for k, v in by_campaign.items()}

    def of(self, e: Entry) -> tuple[float | None, bool]:
        """(seconds, measured for its type) of a run: its own time when done."""
        if e.done and e.seconds is not None and not e.reused:
            return e.seconds, True
        if point_type(e) in self.type:
            return self.type[point_type(e)], True
        return self.campaign.get(e.campaign), False


def _unfinished(e: Entry) -> bool:
    return e.status in ("pending", "running")


def _to_go(e: Entry, elsewhere) -> bool:
    """Unfinished, and run by its own campaign (``elsewhere``: :func:`runs_elsewhere`)."""
    return _unfinished(e) and (e.campaign, e.point_id) not in elsewhere


def _type_order(key: tuple) -> tuple:
    return key[0], str(key[1]), key[2] or 0.0


def runs_elsewhere(entries: list[Entry]) -> set[tuple[str, str]]:
    """(campaign, point id) of the unfinished runs another campaign's store runs instead
    (done there, or unfinished there and listed first)."""
    done = {e.point_id for e in entries if e.done}
    first: dict[str, str] = {}
    elsewhere = set()
    for e in entries:
        if not _unfinished(e):
            continue
        owner = first.setdefault(e.point_id, e.campaign)
        if e.point_id in done or owner != e.campaign:
            elsewhere.add((e.campaign, e.point_id))
    return elsewhere


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.2f}"


def cost(entries: list[Entry], prices: Prices, elsewhere=frozenset()) -> tuple[float, float, int]:
    """(core-seconds spent, core-seconds to go, unfinished runs that could not be priced);
    ``elsewhere``: :func:`runs_elsewhere`, not to go."""
    spent = sum(e.seconds or 0.0 for e in entries if e.done and not e.reused)
    to_go, unpriced = 0.0, 0
    for e in entries:
        if _to_go(e, elsewhere):
            seconds, _ = prices.of(e)
            if seconds is None:
                unpriced += 1
            else:
                to_go += seconds
    return spent, to_go, unpriced


def compute_markdown(campaigns: list[Campaign], figures: list[tuple[str, list[Entry]]]) -> str:
    """Per point type, per campaign and per figure (``figures``: label and the runs it uses)."""
    entries = [e for c in campaigns for e in c.entries]
    if not entries:
        return "No campaign results yet."
    prices = Prices(entries)
    elsewhere = runs_elsewhere(entries)
    types: dict[tuple, list[Entry]] = defaultdict(list)
    for e in entries:
        types[point_type(e)].append(e)
    type_rows = []
    for key in sorted(types, key=_type_order):
        group = types[key]
        median = prices.type.get(key)
        left = sum(_to_go(e, elsewhere) for e in group)
        _, to_go, _ = cost(group, prices, elsewhere)
        mark = "" if median is not None else "~"
        price = median if median is not None else prices.campaign.get(key[0])
        type_rows.append([
            key[0], key[1], "-" if key[2] is None else f"{key[2]:g}", runs_done(group).replace(" runs done", ""),
            "-" if price is None else f"{mark}{price / 60:.1f}",
            "-" if price is None else f"{mark}{WORKERS * 3600 / price:.1f}",
            left, "-" if price is None and left else f"{mark}{to_go / WORKERS / 3600:.2f}",
        ])
    campaign_rows, total_go, total_unpriced = [], 0.0, 0
    for c in campaigns:
        spent, to_go, unpriced = cost(list(c.entries), prices, elsewhere)
        total_go += to_go
        total_unpriced += unpriced
        counts = c.counts()
        campaign_rows.append([c.name, runs_done(c.entries), counts.get("failed", 0), _hours(spent), _hours(to_go),
                              _hours(to_go / WORKERS) + (f" (+{unpriced} runs unpriced)" if unpriced else "")])
    figure_rows = []
    for label, used in figures:
        if not used:
            figure_rows.append([label, "no campaign has its runs", "-", "-"])
            continue
        spent, to_go, unpriced = cost(used, prices, elsewhere)
        figure_rows.append([label, runs_done(used), _hours(spent), _hours(spent + to_go)
                            + (f" (+{unpriced} unpriced)" if unpriced else "")])
    remaining = (f"Projected time to finish every campaign on {WORKERS} workers: {_hours(total_go / WORKERS)} h"
                 + (f", plus {total_unpriced} runs of campaigns with no finished run to price them" if total_unpriced else "")
                 + ".")
    return "\n\n".join([
        remaining,
        _cpu_projection(entries, elsewhere),
        table(["campaign", "aggregates", "beta", "runs done", "median run (min)", f"runs per hour on {WORKERS} workers",
               "runs to go", f"hours to go on {WORKERS} workers"], type_rows, "lllrrrrr"),
        table(["campaign", "runs", "failed", "core-hours spent", "core-hours to go", f"hours to go on {WORKERS} workers"],
              campaign_rows, "llrrrr"),
        "Core-hours per figure (a run that several figures use counts in each):",
        table(["figure", "runs", "core-hours spent", "core-hours in all"], figure_rows, "llrr"),
    ])


def _cpu_projection(entries: list[Entry], elsewhere) -> str:
    """The same projection at the CPU time of the runs that kept it: what two cores given to the
    campaigns alone would take (the wall times of shared cores are up to several times more)."""
    prices = Prices(entries, cpu=True)
    if not prices.type:
        return "No finished run has its CPU time yet."
    overall = statistics.median(prices.type.values())
    to_go = sum(prices.of(e)[0] or overall for e in entries if _to_go(e, elsewhere))
    types = ", ".join(f"{c} {g} {'-' if b is None else f'{b:g}'}: {prices.type[(c, g, b)] / 60:.1f} min "
                      f"({prices.counts[(c, g, b)]} runs)" for c, g, b in sorted(prices.type, key=_type_order))
    return (f"At the CPU time of the runs that kept it (median per point type: {types}; a type without one at its "
            f"campaign's, or at all these runs' median), every campaign would take {_hours(to_go / WORKERS)} h on "
            f"{WORKERS} cores given to the campaigns alone.")
