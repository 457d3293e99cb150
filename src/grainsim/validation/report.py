"""``grainsim validation report``: every figure and table of docs/validation.md from the stores.

Order: flush and read every store under the results directory
(:mod:`.campaigns`), draw the figures (:mod:`.figureset`), build the tables
(:mod:`.statements`, :mod:`.stoptable`, :mod:`.sensitivity`, :mod:`.compute`,
:mod:`.progress`), and rewrite the generated sections of the document
(:mod:`.markdown`), leaving its prose alone. Nothing here fails because a
campaign is unfinished or missing: every section shows what exists.
"""

from __future__ import annotations

from pathlib import Path

import attrs

from grainsim.io import atomic_write_text
from grainsim.sweeps.figures import neck_fits
from grainsim.validation.campaigns import Campaign, done_runs, find_campaigns
from grainsim.validation.compute import compute_markdown
from grainsim.validation.figureset import AGGREGATE_SET, FigureResult, draw_all, figures_markdown
from grainsim.validation.markdown import replace_sections, skeleton, start_marker, table
from grainsim.validation.progress import campaign_line, progress_markdown
from grainsim.validation.sensitivity import sensitivity_table
from grainsim.validation.statements import comparison, criteria_markdown
from grainsim.validation.stoptable import stop_rule_table
from grainsim.validation.threed import FIGURES_3D, dimensions_table, energy_table

SECTIONS = {
    "Progress": "progress",
    "Figures": "figures",
    "Agreement criteria": "criteria",
    "Comparison with the source": "statements",
    "Broken necks: power-law fits": "power_law",
    "Stop rule": "stop_rule",
    "Sensitivity": "sensitivity",
    "Compute": "compute",
}
"""Heading of a new document -> name of its generated section."""
NECK_FIT_FIGURE = "fig15_necks_vs_ek_sint.png"


@attrs.frozen
class Report:
    doc: Path
    campaigns: list[Campaign]
    problems: list[str]
    figures: list[FigureResult]
    tally: dict[str, int]
    stop_summary: str
    doc_3d: Path | None = None
    """docs/3d.md when its 2D-beside-3D table was rewritten too."""
    campaigns_3d: tuple[Campaign, ...] = ()
    figures_3d: tuple[FigureResult, ...] = ()

    def lines(self) -> list[str]:
        """What the command prints."""
        everything = [*self.campaigns, *self.campaigns_3d]
        out = [campaign_line(c, flush=True).replace("**", "") for c in everything] or ["no campaign stores found"]
        out += self.problems
        for label, figures in (("figures", self.figures), ("3D figures", self.figures_3d)):
            if not figures:
                continue
            drawn = [f for f in figures if f.drawn]
            out.append(f"{label}: {len(drawn)} of {len(figures)} drawn" + (f" into {drawn[0].path.parent}" if drawn else ""))
            out += [f"  {f.job.filename} not drawn: {f.note}" for f in figures if not f.drawn]
        out.append("statements: " + ", ".join(f"{n} {k}" for k, n in self.tally.items()))
        out.append(f"stop rule: {self.stop_summary}")
        out.append(f"written: {self.doc}" + (f", {self.doc_3d}" if self.doc_3d else ""))
        return out


def power_law_markdown(result: FigureResult | None) -> str:
    fits = neck_fits(done_runs(result.entries) if result else [])
    sintered = max((fit.points + fit.left_out for fit in fits.values()), default=0)
    if not any(fit.ok for fit in fits.values()):
        return f"No fit yet: {sintered} finished sintered runs, too few with broken necks."
    rows = [[mode, fit.exponent_text(3) if fit.ok else "-", f"{fit.prefactor:.3g}" if fit.ok else "-",
             fit.points, fit.left_out] for mode, fit in fits.items()]
    return (f"Fits of (necks broken in a mode) / (initial necks) = A (E_k / E_sint)^p, least squares in log-log over "
            f"the {sintered} finished sintered runs of Fig. 15 (each run a point; +- the standard error of p).\n\n"
            + table(["mode", "exponent p", "prefactor A", "runs in the fit", "runs with none broken (left out)"],
                    rows, "lrrrr"))


def report(results: str | Path = "validation", doc: str | Path = "docs/validation.md",
           figures: str | Path = "docs/figures/validation", aggregates: str | Path = AGGREGATE_SET,
           results_3d: str | Path = "validation3d", doc_3d: str | Path | None = None,
           figures_3d: str | Path | None = None) -> Report:
    """Regenerate every figure and table of ``doc`` from the campaign stores under ``results``
    (and Fig. 6 from the compacted aggregate files in ``aggregates``); with ``doc_3d`` (the
    command gives docs/3d.md), also that document's tables and figures of the source's main
    cases in 3D (the stores under ``results_3d``) beside 2D, the figures into ``figures_3d``
    (default: ``3d`` beside ``figures``)."""
    doc = Path(doc)
    doc_3d = None if doc_3d is None else Path(doc_3d)
    if doc_3d is not None and not doc_3d.exists():
        raise ValueError(f"{doc_3d}: no such document (its section {start_marker('dimensions')} "
                         "takes the table of 3D beside 2D)")
    campaigns, problems = find_campaigns(results)
    entries = [e for c in campaigns for e in c.entries]
    drawn = draw_all(campaigns, figures, aggregates=aggregates)
    statements, tally = comparison(entries)
    stop_summary, stop_table = stop_rule_table(entries)
    necks = next((f for f in drawn if f.job.filename == NECK_FIT_FIGURE), None)
    sections = {
        "progress": progress_markdown(campaigns, problems),
        "figures": figures_markdown(drawn, doc),
        "criteria": criteria_markdown(),
        "statements": statements,
        "power_law": power_law_markdown(necks),
        "stop_rule": f"{stop_summary}\n\n{stop_table}",
        "sensitivity": sensitivity_table(entries),
        # Fig. 6 reads the aggregate set: it costs no collision run.
        "compute": compute_markdown(campaigns, [(f"{f.job.source}: {f.job.filename}", list(f.entries))
                                                for f in drawn if not f.job.aggregate_set]),
    }
    text = doc.read_text() if doc.exists() else skeleton("Validation against the source study", SECTIONS)
    atomic_write_text(doc, replace_sections(text, sections, doc))
    campaigns_3d, drawn_3d = [], []
    if doc_3d is not None:
        campaigns_3d, problems_3d = find_campaigns(results_3d)
        problems += [f"{results_3d}: {p}" for p in problems_3d]
        entries_3d = [e for c in campaigns_3d for e in c.entries]
        drawn_3d = draw_all([*campaigns, *campaigns_3d], figures_3d or Path(figures).parent / "3d", jobs=FIGURES_3D)
        bodies = {"dimensions": dimensions_table(entries, entries_3d),
                  "dimensions_energy": energy_table(entries, entries_3d),
                  "dimensions_figures": figures_markdown(drawn_3d, doc_3d)}
        atomic_write_text(doc_3d, replace_sections(doc_3d.read_text(), bodies, doc_3d))
    return Report(doc, campaigns, problems, drawn, tally, stop_summary, doc_3d, tuple(campaigns_3d), tuple(drawn_3d))

