"""The tables and figures of docs/3d.md: the source's main cases in 3D beside 2D (issue 15, item 7),
their outcomes, how much each collision rebuilt the aggregates, and their energy partition.

Read from two sets of campaign stores: the 2D BCCA campaign (``validation/bcca``) and the 3D
one (``validation3d/bcca3d``), which live apart so that no 2D figure pools a 3D run. Each
case is a (beta, Vc) of BCCA aggregates at xi_c = 2 A, read from the stores whose name starts
with ``bcca`` (the campaigns at the default modelling choices; the sensitivity study's are
not counted), a row per dimension (a run of the other dimension is never counted). The
figures read both sets at once, told apart by the runs' fact ``dimensions``.
"""

from __future__ import annotations

from grainsim.observers.necks import MODES, MODES_3D
from grainsim.sweeps.figures import necks_per_initial_neck
from grainsim.validation.campaigns import Entry, runs_done, select
from grainsim.validation.figureset import BETA0, XI2, FigureJob
from grainsim.validation.markdown import table
from grainsim.validation.sensitivity import outcome_counts
from grainsim.validation.spread import Spread, spread_text

CASES = ((BETA0, 10.0), (BETA0, 30.0), (BETA0, 3.2), (0.7, 3.2), (0.7, 10.0), (0.7, 30.0))
"""(beta, Vc in m/s) of configs/sweeps/bcca3d.yaml, in the order of the table."""
_CASES_WHERE = {"beta": tuple(sorted({b for b, _ in CASES})), "velocity": tuple(sorted({v for _, v in CASES})),
                "xi_c": XI2, "generator": "bcca"}
FIGURES_3D: tuple[FigureJob, ...] = (
    FigureJob("fragments_2d_3d.png", "fragments_vs_vc", "3D beside 2D",
              "sticking efficiency and fragment mass fraction against Vc, non-sintered and beta = 0.7 BCCA, "
              "2 x 1024 grains, xi_c = 2 A, a line per beta and dimensions", ("bcca",), _CASES_WHERE),
    *(FigureJob(f"energy_2d_3d_{velocity:g}ms.png", "energy_vs_beta", "3D beside 2D",
                f"energy partition at Vc = {velocity:g} m/s (fractions of the initial kinetic energy), a panel per "
                "dimensions", ("bcca",), {**_CASES_WHERE, "velocity": velocity})
      for velocity in (10.0, 30.0)),
)
"""The figures of docs/3d.md, drawn from the 2D and the 3D stores together: the runs' fact
``dimensions`` keeps them apart."""
HEADERS = ["case", "Vc (m/s)", "dimensions", "runs", "sticking efficiency", "outcomes",
           "fragment mass fraction", "fragments", "contacts formed, broken per grain",
           "necks broken per initial neck, by mode"]


def _case(entries: list[Entry], beta: float, velocity: float, dimensions: int) -> list[Entry]:
    return select([e for e in entries if e.campaign.startswith("bcca")], xi_c=XI2, beta=beta,
                  velocity=velocity, dimensions=dimensions, generator="bcca")


def _case_label(beta: float) -> str:
    return "non-sintered" if beta == BETA0 else f"beta {beta:g}"


def _outcomes(sel: list[Entry]) -> str:
    return outcome_counts([e.summary.get("outcome", "?") for e in sel if e.done])


def _necks(sel: list[Entry], modes: tuple[str, ...]) -> str:
    runs = [e.run for e in sel if e.done]
    parts = []
    for mode in modes:
        spread = Spread.of(necks_per_initial_neck(r, mode) for r in runs)
        if spread is not None:
            parts.append(f"{mode} {spread.text(4)}")
    return "; ".join(parts) or "-"


def _per_grain(summary: dict, event: str) -> float | None:
    count = (summary.get("events") or {}).get(event)
    return None if count is None or not summary.get("grains") else count / summary["grains"]


def _contact_events(done: list[dict]) -> str:
    """Contacts formed and broken over the run, per grain: how much the collision rebuilt."""
    formed, broken = (Spread.of(_per_grain(s, e) for s in done) for e in ("contacts_formed", "contacts_broken"))
    return "-" if formed is None or broken is None else f"{formed.text(3)}; {broken.text(3)}"


def _row(sel: list[Entry], beta: float, velocity: float, dimensions: int) -> list:
    done = [e.summary for e in sel if e.done]
    label = _case_label(beta)
    modes = MODES_3D if dimensions == 3 else MODES
    return [label, f"{velocity:g}", f"{dimensions}D", runs_done(sel),
            spread_text(Spread.of(s.get("sticking_efficiency") for s in done)), _outcomes(sel),
            spread_text(Spread.of(s.get("fragment_mass_fraction") for s in done)),
            spread_text(Spread.of(s.get("fragments") for s in done), 1), _contact_events(done),
            _necks(sel, modes) if beta != BETA0 else "(no necks)"]


ENERGY_COLUMNS = (
    ("rolling", ("rolling_friction",)), ("sliding", ("sliding_friction",)), ("twisting", ("twisting_friction",)),
    ("JKR breaks", ("break_nonsintered",)),
    ("neck breaks", ("break_sintered_rolling", "break_sintered_sliding", "break_sintered_stretching",
                     "break_sintered_twisting")),
    ("contact formation", ("contact_formation",)), ("elastic left", ("elastic",)), ("kinetic left", ("kinetic",)),
)
"""(column, the summary's ``energy_fractions`` summed into it): the channels that carry the energy in
these cases; a column none of whose channels a run has (twisting in 2D) reads -."""


def _energy(summary: dict, channels: tuple[str, ...]) -> float | None:
    fractions = summary.get("energy_fractions") or {}
    present = [fractions[c] for c in channels if fractions.get(c) is not None]
    return sum(present) if present else None


def energy_table(entries_2d: list[Entry], entries_3d: list[Entry]) -> str:
    """Markdown: per case of :data:`CASES` and dimension, the mean +- standard deviation over the
    finished seeds of the energy channels (fractions of the initial kinetic energy)."""
    rows = []
    for beta, velocity in CASES:
        for dimensions, entries in ((2, entries_2d), (3, entries_3d)):
            sel = _case(entries, beta, velocity, dimensions)
            done = [e.summary for e in sel if e.done]
            label = _case_label(beta)
            rows.append([label, f"{velocity:g}", f"{dimensions}D", runs_done(sel)]
                        + [spread_text(Spread.of(_energy(s, channels) for s in done)) for _, channels in ENERGY_COLUMNS])
    return table(["case", "Vc (m/s)", "dimensions", "runs"] + [name for name, _ in ENERGY_COLUMNS], rows,
                 "lrlr" + "r" * len(ENERGY_COLUMNS))


def dimensions_table(entries_2d: list[Entry], entries_3d: list[Entry]) -> str:
    """Markdown: per case of :data:`CASES`, a 2D row and a 3D row (mean +- standard deviation over
    the finished seeds, as the source gives its error bars)."""
    rows = []
    for beta, velocity in CASES:
        rows.append(_row(_case(entries_2d, beta, velocity, 2), beta, velocity, 2))
        rows.append(_row(_case(entries_3d, beta, velocity, 3), beta, velocity, 3))
    return table(HEADERS, rows, "lrlrllllll")
