"""The sensitivity table: how much each modelling choice moves the outcome (issue 12, part 5).

A sensitivity campaign (any store named ``sensitivity*``; several are pooled)
runs a few *cases* (beta, Vc) at several seeds, each with the default model
and with one choice changed at a time. No naming convention is needed: for a
case and seed, the *default point* is the one whose resolved config differs
from the others' in the fewest keys in total (the centre of the star of
one-change points; ties: the first in the sweep), and each other point's
*choice* is the set of config keys in which it differs from that default,
read from the resolved configs stored with the rows. Per (case, choice) the
table gives how many of the seeds where both runs are done the choice moved to
another outcome class, and the mean change over those seeds of the sticking
efficiency and of each energy channel, with its standard deviation.
"""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from functools import lru_cache
from typing import Any

from grainsim.sweeps.figures import ENERGY_CHANNELS
from grainsim.validation.campaigns import Entry, runs_done
from grainsim.validation.markdown import table
from grainsim.validation.spread import Spread, spread_text

SHORT = {
    "rolling_friction": "roll", "sliding_friction": "slide", "break_nonsintered": "break JKR",
    "break_sintered_rolling": "neck roll", "break_sintered_sliding": "neck slide",
    "break_sintered_stretching": "neck stretch", "elastic": "elastic", "kinetic": "kinetic",
    "contact_formation": "formation", "snap_in": "snap-in", "normal_damping": "damping",
    "adhesion_hysteresis": "hysteresis", "twisting_friction": "twist", "break_sintered_twisting": "neck twist",
}
IGNORED = ("seed",)
"""Keys that tell runs of one point apart rather than choices."""


def flat(data: Any, prefix: str = "") -> dict[str, Any]:
    """Dotted key -> leaf value of nested mappings and lists (lists by index)."""
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = ((str(i), v) for i, v in enumerate(data))
    else:
        return {prefix[:-1]: data}
    out: dict[str, Any] = {}
    for key, value in items:
        if isinstance(value, (dict, list)) and value:
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


@lru_cache(maxsize=None)
def _resolved_now(config_json: str) -> dict[str, Any] | None:
    """A stored resolved config as this grainsim resolves it (every option's default filled in,
    those added since it was stored too), flat; None when it no longer loads."""
    from grainsim.config import load_config
    from grainsim.configtools import unstructure
    from grainsim.errors import UserError

    try:
        return flat(unstructure(load_config(json.loads(config_json))))
    except (UserError, ValueError, TypeError):
        return None


def differences(a: dict, b: dict) -> dict[str, tuple]:
    """Config key -> (value in a, value in b) for every key where the resolved configs differ.

    A config stored before an option existed lacks its key: where one of the two has keys the
    other lacks, both are resolved again by this grainsim (which fills in the defaults), unless
    one no longer loads."""
    fa, fb = flat(a), flat(b)
    if set(fa) != set(fb):
        again = [_resolved_now(json.dumps(c, sort_keys=True)) for c in (a, b)]
        if None not in again:
            fa, fb = again
    return {k: (fa.get(k), fb.get(k)) for k in sorted(set(fa) | set(fb))
            if k.split(".")[0] not in IGNORED and fa.get(k) != fb.get(k)}


def default_point(group: list[Entry]) -> Entry:
    """The point of ``group`` (one case and seed) that differs from the others in the fewest keys."""
    def distance(e: Entry) -> int:
        return sum(len(differences(e.config, other.config)) for other in group if other is not e)

    return min(group, key=lambda e: (distance(e), e.campaign, e.idx))


def _value(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def choice_label(diff: dict[str, tuple]) -> str:
    return "; ".join(f"{k}: {_value(a)} -> {_value(b)}" for k, (a, b) in diff.items())


def _channels(summary: dict) -> dict[str, float | None]:
    fractions = summary.get("energy_fractions") or {}
    out = {"sticking_efficiency": summary.get("sticking_efficiency")}
    out.update({ch: fractions.get(ch) for ch, _ in ENERGY_CHANNELS})
    return out


def outcome_counts(outcomes: list[str]) -> str:
    """``sticking 4, bouncing 1``: the outcome classes of the finished runs, commonest first."""
    return ", ".join(f"{name} {n}" for name, n in Counter(outcomes).most_common()) or "-"


def outcome_changes(pairs: list[tuple[str, str]]) -> str:
    """How many seeds a choice moved to another outcome class: ``2 of 3: sticking -> bouncing 2``.

    A collision amplifies rounding, so one changed seed says little; what repeats across seeds does."""
    moved = Counter((a, b) for a, b in pairs if a != b)
    if not moved:
        return f"none of {len(pairs)}" if pairs else "-"
    return f"{sum(moved.values())} of {len(pairs)}: " + ", ".join(f"{a} -> {b} {n}" for (a, b), n in moved.most_common())


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95 % by default) of a proportion k / n: sound at k = 0 or n."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def pooled_outcomes(label: str, runs: list[Entry]) -> str:
    """One line: the outcome classes of ``runs`` pooled, each with its share and Wilson interval."""
    counts = Counter(e.summary.get("outcome", "?") for e in runs)
    n = sum(counts.values())
    shares = ", ".join(f"{name} {k} ({k / n:.2f}, 95 % {lo:.2f}-{hi:.2f})"
                       for name, k in counts.most_common() for lo, hi in [wilson(k, n)])
    return f"* {label}: {n} runs: {shares}"


def sensitivity_table(entries: list[Entry]) -> str:
    """The sensitivity table (Markdown) of the ``sensitivity*`` campaigns among ``entries``."""
    unique: dict[str, Entry] = {}
    for e in (e for e in entries if e.campaign.startswith("sensitivity")):
        if e.point_id not in unique or (e.done and not unique[e.point_id].done):
            unique[e.point_id] = e
    if not unique:
        return "No sensitivity campaign yet (a store named `sensitivity*` under the results directory)."
    groups: dict[tuple, list[Entry]] = defaultdict(list)
    for e in unique.values():
        groups[(e.facts["beta"], e.facts["velocity"], e.facts["xi_c"], e.seed)].append(e)
    # (case, choice) -> (default, point) per seed where both are done; and the default's runs
    done_pairs: dict[tuple, list[tuple[Entry, Entry]]] = defaultdict(list)
    seeds: dict[tuple, list[Entry]] = defaultdict(list)
    defaults: dict[tuple, list[Entry]] = defaultdict(list)
    full_length: dict[tuple, list[Entry]] = defaultdict(list)  # the finished runs as long as their default
    for (beta, velocity, xi_c, _), group in groups.items():
        case = (beta, velocity, xi_c)
        base = default_point(group)
        defaults[case].append(base)
        full_length[case] += [e for e in group
                              if e.done and e.config["run"]["max_time"] == base.config["run"]["max_time"]]
        for e in group:
            if e is base:
                continue
            key = (case, choice_label(differences(base.config, e.config)))
            seeds[key].append(e)
            if e.done and base.done:
                done_pairs[key].append((base, e))
    # a column per channel that some run books (a 2D study has no twisting)
    booked = {ch for e in unique.values() if e.done for ch in e.summary.get("energy_fractions") or {}}
    names = ["sticking_efficiency"] + [ch for ch, _ in ENERGY_CHANNELS if ch in booked]
    rows, pooled = [], []
    for case in sorted(defaults, key=lambda c: tuple(x or 0.0 for x in c)):
        beta, velocity, xi_c = case
        label = f"beta {beta:g}, {velocity:g} m/s" + ("" if xi_c is None else f", xi_c {xi_c * 1e10:g} A")
        if full_length[case]:
            pooled.append(pooled_outcomes(label, full_length[case]))
        runs = [e for e in defaults[case] if e.done]
        absolute = [Spread.of(_channels(e.summary)[n] for e in runs) for n in names]
        rows.append([label, "default (absolute values)", runs_done(defaults[case]),
                     outcome_counts([e.summary.get("outcome", "?") for e in runs])]
                    + [spread_text(s) for s in absolute])
        for key in sorted(k for k in seeds if k[0] == case):
            pairs = [(_channels(a.summary), _channels(b.summary)) for a, b in done_pairs[key]]
            changes = [Spread.of(None if b[n] is None or a[n] is None else b[n] - a[n] for a, b in pairs)
                       for n in names]
            moves = [(a.summary.get("outcome", "?"), b.summary.get("outcome", "?")) for a, b in done_pairs[key]]
            rows.append([label, key[1], f"{len(pairs)} of {len(seeds[key])} seeds", outcome_changes(moves)]
                        + [spread_text(s, signed=True) for s in changes])
    headers = ["case", "choice (default -> changed)", "runs", "outcomes (changed: seeds moved to another class)",
               "SE"] + [SHORT[n] for n in names[1:]]
    body = table(headers, rows, "llll" + "r" * len(names))
    if not pooled:
        return body
    return (body + "\n\nThe outcome classes pooled over the default and every changed run of full length of each"
            " case (a one-choice change perturbs a trajectory as a new seed would, so where no choice"
            " matters these are samples of one distribution; a choice that matters shows in its row):\n\n"
            + "\n".join(pooled))
