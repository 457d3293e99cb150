"""The comparison table: each statement of SPEC section 8, grainsim's number, and a decision.

Decisions follow fixed criteria, written here and in docs/validation.md
(:data:`CRITERIA`); they were set before any full-size run was looked at and
are never adjusted to a result. A statement is judged on the finished runs of
its points: "agree" or "disagree" as the criterion says, "not yet run" when
none of its points has a finished run (or, for a critical velocity, when the
finished points do not yet bracket it). The number column says how many of a
point's runs are done, so a verdict on an unfinished point shows as such.
"""

from __future__ import annotations

import math
from typing import Callable

import attrs

from grainsim.observers.necks import MODES
from grainsim.sweeps.figures import necks_per_initial_neck
from grainsim.validation.campaigns import Entry, runs_done, select
from grainsim.validation.figureset import BETA0, XI2
from grainsim.validation.markdown import table
from grainsim.validation.spread import Spread, spread_text

AGREE, DISAGREE, NOT_RUN = "agree", "disagree", "not yet run"

PERFECT = 0.99
"""'Stick perfectly': every run ends sticking with a sticking efficiency of at least this."""
NEAR_UNITY = 0.9
"""'Close to unity': a mean sticking efficiency of at least this."""
GROWTH = 0.5
"""'Grow': a mean sticking efficiency above this (the source's own definition)."""
DISRUPTED = 0.2
"""'Substantially disrupted': a mean fragment mass fraction of at least this."""
RUPTURED_FMF, RUPTURED_SE = 0.5, 0.5
"""'Rupture totally': a mean fragment mass fraction of at least 0.5 and a mean sticking
efficiency below 0.5 (most of the mass in fragments lighter than a quarter of the total,
no fragment keeping half of it)."""
ABOUT = 1.5
"""'About V': within a factor 1.5 of V."""
ROLLING_CUT = 0.5
"""'Rolling cannot proceed': the rolling-friction share at beta 0.7 below this times the
non-sintered one at the same Vc."""
FEW_NECKS = 0.1
"""'Only few necks break': fewer than this many necks broken (all modes) per initial neck."""
MUCH_KINETIC = 1.0 / 3.0
"""'Much of the kinetic energy remains': a mean remaining kinetic fraction of at least a third,
and more than the non-sintered aggregates keep."""

CRITERIA = {
    "stick perfectly": f"every finished run ends `sticking` with sticking efficiency >= {PERFECT}",
    "close to unity": f"mean sticking efficiency >= {NEAR_UNITY}",
    "grow": f"mean sticking efficiency > {GROWTH}",
    "stick / bounce": "more than half of the finished runs end `sticking` / `bouncing` (outcome class at the end of the run)",
    "substantially disrupted": f"mean fragment mass fraction >= {DISRUPTED} at every Vc from 15 m/s up that has runs",
    "rupture totally": f"mean fragment mass fraction >= {RUPTURED_FMF} and mean sticking efficiency < {RUPTURED_SE}",
    "critical velocity for growth": (
        f"the Vc at which the mean sticking efficiency first falls below {GROWTH} going up in Vc, interpolated "
        f"linearly in log Vc between the two points around it; 'about V' = within a factor {ABOUT} of V. When every "
        "finished point lies on one side, the finished points bound it, and the bound decides only if it already "
        "excludes the factor-1.5 band"
    ),
    "bounce over a range rather than grow": (
        "the majority outcome is `bouncing` at two or more Vc, and `sticking` at no Vc above the lowest bouncing one;"
        " undecided while fewer than two Vc bounce, none sticks above a bouncing one, and the Vc with no finished"
        " run yet could still make two"
    ),
    "rolling cannot proceed": f"rolling-friction share at beta 0.7 < {ROLLING_CUT} x the non-sintered share (same Vc)",
    "few necks break": f"necks broken in all modes per initial neck < {FEW_NECKS}",
    "much kinetic energy remains": (
        f"mean remaining kinetic fraction >= {MUCH_KINETIC:.2f} and above the non-sintered aggregates' at the same Vc"
    ),
}


@attrs.frozen
class Verdict:
    number: str
    decision: str


@attrs.frozen
class Statement:
    source: str
    """The source's words (SPEC section 8)."""
    criterion: str
    """A key of :data:`CRITERIA`."""
    judge: Callable[[list[Entry]], Verdict]


# --------------------------------------------------------------------------- reading points


def _bcca(entries, **where) -> list[Entry]:
    return select([e for e in entries if e.campaign.startswith("bcca")], xi_c=XI2, **where)


def _compacted(entries, **where) -> list[Entry]:
    return select([e for e in entries if e.campaign.startswith("compacted")],
                  xi_c=XI2, growth_xi_c=XI2, vg=3.0, **where)


def _summaries(sel: list[Entry]) -> list[dict]:
    return [e.summary for e in sel if e.done]


def _mean(sel, key: str) -> Spread | None:
    return Spread.of(s.get(key) for s in _summaries(sel))


def _energy(sel, channel: str) -> Spread | None:
    return Spread.of((s.get("energy_fractions") or {}).get(channel) for s in _summaries(sel))


def _count(sel, outcome: str) -> int:
    return sum(s.get("outcome") == outcome for s in _summaries(sel))


def _by_velocity(sel: list[Entry]) -> list[tuple[float, list[Entry]]]:
    out: dict[float, list[Entry]] = {}
    for e in sel:
        out.setdefault(e.facts["velocity"], []).append(e)
    return sorted(out.items())


def _se_text(sel) -> str:
    return f"SE {spread_text(_mean(sel, 'sticking_efficiency'))} ({runs_done(sel)})"


def _decision(ok: bool | None) -> str:
    return NOT_RUN if ok is None else (AGREE if ok else DISAGREE)


def _majority(sel, outcome: str) -> bool | None:
    n = len(_summaries(sel))
    return None if n == 0 else _count(sel, outcome) > n / 2


def _classes_text(sel) -> str:
    n = len(_summaries(sel))
    counts = {o: _count(sel, o) for o in ("sticking", "bouncing", "fragmentation")}
    return ", ".join(f"{k} {v}/{n}" for k, v in counts.items() if v) or "-"


# --------------------------------------------------------------------------- judges


def stick_perfectly(sel) -> Verdict:
    runs = _summaries(sel)
    ok = None if not runs else all(s.get("outcome") == "sticking" and s.get("sticking_efficiency", 0) >= PERFECT
                                   for s in runs)
    return Verdict(f"{_classes_text(sel)}; {_se_text(sel)}", _decision(ok))


def mean_se_at_least(threshold: float, strict: bool = False):
    def judge(sel) -> Verdict:
        se = _mean(sel, "sticking_efficiency")
        ok = None if se is None else (se.mean > threshold if strict else se.mean >= threshold)
        return Verdict(_se_text(sel), _decision(ok))

    return judge


def majority_at_each(outcome: str):
    """The majority of runs end ``outcome`` at every Vc of the selection that has runs."""
    def judge(sel) -> Verdict:
        parts, oks = [], []
        for v, point in _by_velocity(sel):
            ok = _majority(point, outcome)
            if ok is not None:
                oks.append(ok)
            parts.append(f"{v:g} m/s: {_classes_text(point)}, {_se_text(point)}")
        return Verdict("; ".join(parts), _decision(all(oks) if oks else None))

    return judge


def disrupted(sel) -> Verdict:
    parts, oks = [], []
    for v, point in _by_velocity(sel):
        fmf = _mean(point, "fragment_mass_fraction")
        if fmf is not None:
            oks.append(fmf.mean >= DISRUPTED)
        parts.append(f"{v:g} m/s: FMF {spread_text(fmf)} ({runs_done(point)})")
    return Verdict("; ".join(parts), _decision(all(oks) if oks else None))


def ruptured(sel) -> Verdict:
    fmf, se = _mean(sel, "fragment_mass_fraction"), _mean(sel, "sticking_efficiency")
    ok = None if fmf is None or se is None else (fmf.mean >= RUPTURED_FMF and se.mean < RUPTURED_SE)
    return Verdict(f"FMF {spread_text(fmf)}, {_se_text(sel)}", _decision(ok))


@attrs.frozen
class Crossing:
    """Where the mean sticking efficiency crosses 0.5: ``value`` (m/s), or only a bound:
    above ``above`` (every point still grows) or below ``below`` (none does)."""

    value: float | None = None
    above: float | None = None
    below: float | None = None

    def text(self) -> str:
        if self.value is not None:
            return f"{self.value:.3g} m/s"
        if self.above is not None:
            return f"> {self.above:g} m/s"
        return f"< {self.below:g} m/s" if self.below is not None else "no runs"

    def near(self, target: float) -> bool | None:
        """Within a factor :data:`ABOUT` of ``target``; None when the bound does not decide."""
        if self.value is not None:
            return target / ABOUT <= self.value <= target * ABOUT
        if self.above is not None and self.above > target * ABOUT:
            return False
        if self.below is not None and self.below < target / ABOUT:
            return False
        return None


def critical_velocity(sel: list[Entry]) -> Crossing:
    """The first downward crossing of :data:`GROWTH` by the mean sticking efficiency against Vc,
    interpolated in log Vc."""
    points = [(v, _mean(p, "sticking_efficiency")) for v, p in _by_velocity(sel)]
    points = [(v, s.mean) for v, s in points if s is not None]
    if not points:
        return Crossing()
    if points[0][1] < GROWTH:
        return Crossing(below=points[0][0])
    for (v1, s1), (v2, s2) in zip(points, points[1:]):
        if s1 >= GROWTH > s2:
            f = (s1 - GROWTH) / (s1 - s2)
            return Crossing(value=math.exp(math.log(v1) + f * (math.log(v2) - math.log(v1))))
    return Crossing(above=points[-1][0])


def critical_velocities(sel) -> Verdict:
    found = {beta: critical_velocity(select(sel, beta=beta)) for beta in (BETA0, 0.2, 0.7)}
    near = [found[BETA0].near(50.0), found[0.7].near(20.0)]
    if False in near:
        decision = DISAGREE
    elif None in near:
        decision = NOT_RUN
    else:
        decision = AGREE
    number = (f"non-sintered {found[BETA0].text()}, beta 0.7 {found[0.7].text()} "
              f"(beta 0.2: {found[0.2].text()}; {runs_done(select(sel, beta=(BETA0, 0.7)))} at these two betas)")
    return Verdict(number, decision)


def bounce_over_range(sel) -> Verdict:
    classes, unrun = [], 0
    for v, point in _by_velocity(sel):
        if _summaries(point):
            winner = max(("sticking", "bouncing", "fragmentation"), key=lambda o: _count(point, o))
            classes.append((v, winner))
        else:
            unrun += 1
    bouncing = [v for v, c in classes if c == "bouncing"]
    if not classes:
        return Verdict(runs_done(sel), NOT_RUN)
    grows_above = bool(bouncing) and any(c == "sticking" and v > min(bouncing) for v, c in classes)
    if grows_above:
        ok = False
    elif len(bouncing) >= 2:
        ok = True
    else:
        ok = None if len(bouncing) + unrun >= 2 else False  # the unrun Vc could still make a range
    number = ", ".join(f"{v:g}: {c}" for v, c in classes)
    return Verdict(f"majority outcome by Vc (m/s): {number} ({runs_done(sel)})", _decision(ok))


def _pair(sel):
    """(beta 0.7, non-sintered) of a selection."""
    return select(sel, beta=0.7), select(sel, beta=BETA0)


def rolling_suppressed(sel) -> Verdict:
    sintered, loose = (_energy(part, "rolling_friction") for part in _pair(sel))
    ok = None if sintered is None or loose is None else sintered.mean < ROLLING_CUT * loose.mean
    number = (f"rolling friction: beta 0.7 {spread_text(sintered)}, non-sintered {spread_text(loose)} "
              f"({runs_done(sel)})")
    return Verdict(number, _decision(ok))


def few_necks(sel) -> Verdict:
    per_mode = [[necks_per_initial_neck(e.run, m) for m in MODES] for e in sel if e.done]
    total = Spread.of(sum(values) for values in per_mode if None not in values)
    ok = None if total is None else total.mean < FEW_NECKS
    return Verdict(f"necks broken per initial neck: {spread_text(total)} ({runs_done(sel)})", _decision(ok))


def kinetic_remains(sel) -> Verdict:
    sintered, loose = (_energy(part, "kinetic") for part in _pair(sel))
    ok = None if sintered is None or loose is None else (sintered.mean >= MUCH_KINETIC and sintered.mean > loose.mean)
    number = (f"kinetic fraction left: beta 0.7 {spread_text(sintered)}, non-sintered {spread_text(loose)} "
              f"({runs_done(sel)})")
    return Verdict(number, _decision(ok))


def on(pick: Callable[[list[Entry]], list[Entry]], judge: Callable[[list[Entry]], Verdict]):
    """A judge of the entries ``pick`` selects ("not yet run" when it selects none)."""
    def judged(entries) -> Verdict:
        sel = pick(entries)
        return judge(sel) if sel else Verdict("no such runs in the campaigns yet", NOT_RUN)

    return judged


STATEMENTS: tuple[Statement, ...] = (
    Statement("Non-sintered BCCA aggregates stick perfectly at Vc = 10 m/s", "stick perfectly",
              on(lambda es: _bcca(es, beta=BETA0, velocity=10.0), stick_perfectly)),
    Statement("at 30 m/s the sticking efficiency is close to unity", "close to unity",
              on(lambda es: _bcca(es, beta=BETA0, velocity=30.0), mean_se_at_least(NEAR_UNITY))),
    Statement("they still grow (sticking efficiency above 0.5) at 50 m/s, in line with Wada et al. (2007, 2009)",
              "grow", on(lambda es: _bcca(es, beta=BETA0, velocity=50.0), mean_se_at_least(GROWTH, strict=True))),
    Statement("BCCA aggregates sintered to beta = 0.7 stick at Vc = 3.2 m/s and below", "stick / bounce",
              on(lambda es: [e for e in _bcca(es, beta=0.7) if e.facts["velocity"] <= 3.2],
                 majority_at_each("sticking"))),
    Statement("bounce at 10 m/s", "stick / bounce",
              on(lambda es: _bcca(es, beta=0.7, velocity=10.0), majority_at_each("bouncing"))),
    Statement("are substantially disrupted from 15 m/s", "substantially disrupted",
              on(lambda es: [e for e in _bcca(es, beta=0.7) if e.facts["velocity"] >= 15.0], disrupted)),
    Statement("and rupture totally at 30 m/s", "rupture totally",
              on(lambda es: _bcca(es, beta=0.7, velocity=30.0), ruptured)),
    Statement("Hence the critical velocity for growth of porous (BCCA) aggregates falls from about 50 m/s without "
              "sintering to about 20 m/s with sintering", "critical velocity for growth",
              on(lambda es: _bcca(es, beta=(BETA0, 0.2, 0.7)), critical_velocities)),
    Statement("Compacted aggregates (Vg = 3 m/s) colliding at Vc = 3 m/s: non-sintered ones stick", "stick / bounce",
              on(lambda es: _compacted(es, beta=BETA0, velocity=3.0), majority_at_each("sticking"))),
    Statement("beta = 0.7 ones bounce", "stick / bounce",
              on(lambda es: _compacted(es, beta=0.7, velocity=3.0), majority_at_each("bouncing"))),
    Statement("sintered compacted aggregates bounce over a range of velocities rather than grow "
              "(judged at beta = 0.7, Vg = 3 m/s)", "bounce over a range rather than grow",
              on(lambda es: _compacted(es, beta=0.7), bounce_over_range)),
    Statement("Why: sintering makes necks elastic and strong, so rolling, which dissipates energy in non-sintered "
              "aggregates, cannot proceed (judged at 10 m/s)", "rolling cannot proceed",
              on(lambda es: _bcca(es, beta=(0.7, BETA0), velocity=10.0), rolling_suppressed)),
    Statement("only the few necks where stress concentrates break (beta = 0.7, 10 m/s)", "few necks break",
              on(lambda es: _bcca(es, beta=0.7, velocity=10.0), few_necks)),
    Statement("so much of the initial kinetic energy remains after the collision (beta = 0.7 against non-sintered, "
              "10 m/s)", "much kinetic energy remains",
              on(lambda es: _bcca(es, beta=(0.7, BETA0), velocity=10.0), kinetic_remains)),
)


def comparison(entries: list[Entry]) -> tuple[str, dict[str, int]]:
    """The comparison table (Markdown) and how many statements got each decision."""
    rows, tally = [], {AGREE: 0, DISAGREE: 0, NOT_RUN: 0}
    for s in STATEMENTS:
        verdict = s.judge(entries)
        tally[verdict.decision] += 1
        rows.append([s.source, verdict.number, f"**{verdict.decision}**", s.criterion])
    text = table(["the source (SPEC section 8)", "grainsim (mean +- std over the seeds)", "decision", "criterion"], rows)
    summary = f"{tally[AGREE]} agree, {tally[DISAGREE]} disagree, {tally[NOT_RUN]} not yet run."
    return f"{text}\n\n{summary}", tally


def criteria_markdown() -> str:
    """The criteria as a Markdown list (written into the doc next to the table)."""
    return "\n".join(f"* **{name}**: {rule}." for name, rule in CRITERIA.items())
