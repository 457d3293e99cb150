"""``grainsim validation report`` on synthetic campaign stores whose numbers are known by hand
(validation_helpers.bcca_summary): the tables, the decisions, progress of an unfinished
campaign, the generated sections around prose, the figures."""

import pytest

from validation_helpers import RUN_SECONDS, make_bcca, make_sensitivity
from grainsim import cli
from grainsim.validation import markdown, statements
from grainsim.validation.campaigns import find_campaigns

PNG = b"\x89PNG\r\n\x1a\n"
PROSE_TOP = "# Validation\n\nHand-written introduction that must survive.\n\n"
PROSE_MID = "\n\nProse between two sections, kept as it is.\n\n"


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """The report of a BCCA campaign (29 of 30 runs done) and a sensitivity campaign, run once
    through the command line into a doc that has prose around its sections."""
    root = tmp_path_factory.mktemp("validation")
    results = root / "validation"
    make_bcca(results)
    make_sensitivity(results)
    doc = root / "docs" / "validation.md"
    doc.parent.mkdir()
    names = ["progress", "figures", "criteria", "statements", "power_law", "stop_rule", "sensitivity", "compute"]
    body = PROSE_TOP + PROSE_MID.join(f"{markdown.start_marker(n)}\nold {n}\n{markdown.END}" for n in names) + "\n\nThe end.\n"
    doc.write_text(body)
    stale = root / "docs" / "figures" / "validation" / "fig06_contacts_vs_vg.png"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(PNG)
    argv = ["validation", "report", "--results", str(results), "--doc", str(doc), "--figures", str(stale.parent),
            "--aggregates", str(root / "no_aggregates")]
    assert cli.main(argv) == 0
    return {"root": root, "results": results, "doc": doc, "text": doc.read_text(), "figures": stale.parent, "argv": argv}


def section(text: str, name: str) -> str:
    start = text.index(markdown.start_marker(name)) + len(markdown.start_marker(name))
    return text[start:text.index(markdown.END, start)]


def rows_of(text: str, name: str) -> dict[str, list[str]]:
    """Table rows of a section, by their first cell."""
    out = {}
    for line in section(text, name).splitlines():
        if line.startswith("| ") and not line.startswith("| ---"):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            out.setdefault(cells[0], []).append(cells[1:])
    return out


def test_prose_survives_and_regeneration_is_stable(done, capsys):
    text = done["text"]
    assert text.startswith(PROSE_TOP) and text.endswith("The end.\n")
    assert text.count(PROSE_MID.strip()) == 7
    assert "old " not in text
    assert cli.main(done["argv"]) == 0       # again: the same document
    assert done["doc"].read_text() == text


def test_comparison_numbers_and_decisions(done):
    rows = {source: cells for source, (cells, *_) in rows_of(done["text"], "statements").items()}
    perfect = rows["Non-sintered BCCA aggregates stick perfectly at Vc = 10 m/s"]
    assert perfect[0] == "sticking 3/3; SE 1.000 +- 0.000 (3 of 3 runs done)" and perfect[1] == "**agree**"
    # seeds 1-3 at 0.96, 0.97, 0.98: mean 0.97, sample std 0.01
    assert rows["at 30 m/s the sticking efficiency is close to unity"][:2] == ["SE 0.970 +- 0.010 (3 of 3 runs done)", "**agree**"]
    assert rows["bounce at 10 m/s"][1] == "**agree**"
    disrupted = rows["are substantially disrupted from 15 m/s"]
    assert "50 m/s: FMF 0.900 +- 0.000 (2 of 3 runs done)" in disrupted[0] and disrupted[1] == "**agree**"
    assert rows["and rupture totally at 30 m/s"][1] == "**agree**"
    # crossings of 0.5: non-sintered between 50 (0.8) and 100 (0.3): 50 * 2^0.6 = 75.8 m/s, beyond 1.5 x 50
    critical = next(v for k, v in rows.items() if k.startswith("Hence the critical velocity"))
    assert critical[0].startswith("non-sintered 75.8 m/s, beta 0.7 11.7 m/s") and critical[1] == "**disagree**"
    compacted = [v for k, v in rows.items() if "ompacted" in k or k == "beta = 0.7 ones bounce"]
    assert len(compacted) == 3 and all(v[1] == "**not yet run**" for v in compacted)
    assert "10 agree, 1 disagree, 3 not yet run." in section(done["text"], "statements")
    for name in statements.CRITERIA:                        # every criterion is written into the doc
        assert f"* **{name}**:" in section(done["text"], "criteria")


def test_critical_velocity_bounds():
    crossing = statements.Crossing
    assert crossing(value=25.0).near(20.0) and not crossing(value=31.0).near(20.0)
    assert crossing(above=100.0).near(50.0) is False       # still growing beyond 1.5 x 50
    assert crossing(above=50.0).near(50.0) is None         # could still cross near 50
    assert crossing(below=10.0).near(20.0) is False and crossing(below=15.0).near(20.0) is None
    assert crossing().near(20.0) is None


def test_unfinished_campaign_says_n_of_N(done):
    progress = section(done["text"], "progress")
    assert "**bcca**: 29 of 30 runs done" in progress
    assert "9 complete, 0 with no finished run" in progress
    assert "* collision.velocity=50, sinter.beta=0.7: 2 of 3 runs done" in progress
    assert "**sensitivity_demo**: 12 of 12 runs done" in progress
    figures = section(done["text"], "figures")
    assert "**Fig. 8**: " in figures and "29 of 30 runs done" in figures


def test_stop_rule_table(done):
    text = section(done["text"], "stop_rule")
    # 29 runs of 100 s: the heuristic fires at 5000 of 20 000 T_n in all (75 s saved each, 0.60 h), wrongly once;
    # the proof at 2000 T_n in the three runs at 100 m/s, beta 0.7 (90 s each)
    assert text.strip().startswith(
        "29 runs to max_time (0.81 h of wall time); proof: would have stopped 3 early, 0 of them wrong, saving 0.07 h, 9 %; "
        "heuristic: would have stopped 29 early, 1 of them wrong, saving 0.60 h, 75 %."
    )
    rows = rows_of(done["text"], "stop_rule")["0.7"]
    wrong = [r for r in rows if r[:3] == ["10", "2", "1"]][0]
    assert wrong[3:] == ["bouncing, 0.550", "never", "-", "0", "5000: sticking, 1.000", "**no**", "75"]
    proven = [r for r in rows if r[0] == "100"]
    assert len(proven) == 3 and all(r[4:7] == ["2000: fragmentation, 0.050", "yes", "90"] for r in proven)


def test_sensitivity_table(done):
    rows = rows_of(done["text"], "sensitivity")["beta 0.7, 10 m/s, xi_c 2 A"]
    by_choice = {r[0]: r for r in rows}
    assert by_choice["default (absolute values)"][1:5] == ["2 of 2 runs done", "bouncing 2", "0.600 +- 0.000",
                                                           "0.300 +- 0.000"]
    # 'geometric' adds 0.1 x seed (seeds 1, 2: +0.15 +- 0.0707, seed 2 past 0.75: sticking) and 0.02 of rolling friction
    geometric = by_choice["sinter.shrinkage_law: source -> geometric"]
    assert geometric[1:5] == ["2 of 2 seeds", "1 of 2: bouncing -> sticking 1", "+0.150 +- 0.071", "+0.020 +- 0.000"]
    assert by_choice["run.dt_factor: 0.02 -> 0.01"][2:4] == ["none of 2", "-0.050 +- 0.000"]
    assert len(rows) == 3
    # pooled: both defaults, 'geometric' (SE 0.7 bounces, 0.8 sticks) and dt 0.01 at both seeds
    assert ("* beta 0.7, 10 m/s, xi_c 2 A: 6 runs: bouncing 5 (0.83, 95 % 0.44-0.97), sticking 1 (0.17, 95 % 0.03-0.56)"
            in section(done["text"], "sensitivity"))


def test_wilson_interval():
    from grainsim.validation.sensitivity import wilson

    lo, hi = wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)   # the textbook 0 of 10
    assert wilson(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)


def test_compute_table(done):
    rows = rows_of(done["text"], "compute")
    bcca = {r[1]: r for r in rows["bcca"] if len(r) == 7}
    # median 100 s: 1.7 min, 2 x 3600 / 100 = 72 runs per hour on 2 workers; one run of beta 0.7 left
    assert bcca["0.7"] == ["bcca", "0.7", "14 of 15", "1.7", "72.0", "1", "0.01"]
    assert f"{RUN_SECONDS * 29 / 3600:.2f}" in "".join(r[2] for r in rows["bcca"] if len(r) == 5)
    assert "Projected time to finish every campaign on 2 workers: 0.01 h." in section(done["text"], "compute")
    # No compacted store: its figures' runs are in no campaign; Fig. 6 reads aggregate files, no runs.
    assert rows["Fig. 17: fig17_criterion_compacted.png"] == [["no campaign has its runs", "-", "-"]]
    assert not any(label.startswith("Fig. 6") for label in rows)


def test_power_law_fits(done):
    rows = rows_of(done["text"], "power_law")
    assert rows["rolling"][0] == ["0.500 +- 0.000", "0.001", "14", "0"]
    assert rows["sliding"][0] == ["1.000 +- 0.000", "0.0001", "14", "0"]
    assert rows["stretching"][0] == ["-", "-", "0", "14"]


def test_figures_written_and_missing_ones_noted(done):
    figures = done["figures"]
    drawn = sorted(p.name for p in figures.glob("*.png"))
    assert "fig08_sticking_vs_vc.png" in drawn and "fig15_necks_vs_ek_sint.png" in drawn and len(drawn) == 9
    assert all(p.read_bytes().startswith(PNG) and p.stat().st_size > 10_000 for p in figures.glob("*.png"))
    assert not (figures / "fig06_contacts_vs_vg.png").exists()      # stale: no compacted store any more
    text = section(done["text"], "figures")
    assert "![Fig. 8: sticking_vs_vc](figures/validation/fig08_sticking_vs_vc.png)" in text
    assert "Not drawn: no campaign store named compacted* holds its points." in text
    assert "Fig. 6 (left)" in text and "Not drawn: no compacted aggregate files in" in text


def test_fig6_is_drawn_from_the_aggregate_set(tmp_path):
    """Fig. 6 reads the committed compacted aggregates, not campaign runs: three files of the
    set (two xi_c) make both panels, and the caption counts them."""
    import shutil
    from pathlib import Path

    from grainsim.validation.figureset import aggregate_set_runs

    source = Path(__file__).parents[2] / "data" / "aggregates" / "compacted"
    files = ["compacted_N1024_xi2A_vg1.npz", "compacted_N1024_xi2A_vg3.npz", "compacted_N1024_xi30A_vg3.npz"]
    aggregates = tmp_path / "set"
    aggregates.mkdir()
    for name in files:
        shutil.copy(source / name, aggregates / name)
    runs = aggregate_set_runs(aggregates)
    assert sorted((r.facts["growth_xi_c"], r.facts["vg"]) for r in runs) == [(2e-10, 1.0), (2e-10, 3.0), (3e-9, 3.0)]
    # the README table of the set: 2.242 and 2.764 contacts per grain at xi_c = 2 A, Vg = 1 and 3
    by_vg = {r.facts["vg"]: r.summary["initial_mean_contacts_per_grain"] for r in runs if r.facts["growth_xi_c"] == 2e-10}
    assert round(by_vg[1.0], 3) == 2.242 and round(by_vg[3.0], 3) == 2.764
    doc = tmp_path / "v.md"
    assert cli.main(["validation", "report", "--results", str(tmp_path / "none"), "--doc", str(doc),
                     "--figures", str(tmp_path / "fig"), "--aggregates", str(aggregates)]) == 0
    for name in ("fig06_contacts_vs_vg.png", "fig06_contacts_vs_ekroll.png"):
        assert (tmp_path / "fig" / name).read_bytes().startswith(PNG)
    assert "from 3 aggregate files in" in section(doc.read_text(), "figures")


def test_missing_section_is_an_error(tmp_path):
    doc = tmp_path / "v.md"
    with pytest.raises(ValueError, match=r"v.md has no section <!-- generated: statements -->"):
        markdown.replace_sections("prose\n", {"statements": "x"}, doc)
    with pytest.raises(ValueError, match="has no <!-- end --> before the next section"):
        markdown.replace_sections(f"{markdown.start_marker('a')}\n{markdown.start_marker('b')}\n{markdown.END}\n",
                                  {"a": "x"}, doc)
    text = f"top\n{markdown.start_marker('a')}\nold\n{markdown.END}\nbottom\n"
    assert markdown.replace_sections(text, {"a": "new\n"}) == f"top\n{markdown.start_marker('a')}\nnew\n{markdown.END}\nbottom\n"


def test_no_results_yet(tmp_path, capsys):
    """No store at all: every section says so, nothing fails, a new doc gets every section."""
    doc = tmp_path / "validation.md"
    assert cli.main(["validation", "report", "--results", str(tmp_path / "none"), "--doc", str(doc),
                     "--figures", str(tmp_path / "fig")]) == 0
    text = doc.read_text()
    assert "No campaign results yet." in section(text, "progress")
    assert "0 agree, 0 disagree, 14 not yet run." in text
    assert "No sensitivity campaign yet" in text
    assert "no campaign stores found" in capsys.readouterr().out


def test_stores_are_read_once_flushed(done):
    campaigns, problems = find_campaigns(done["results"])
    assert [c.name for c in campaigns] == ["bcca", "sensitivity_demo"] and not problems
    assert all(not c.flush.busy for c in campaigns)


def test_committed_doc_and_figure_list():
    """docs/validation.md keeps a section for everything the report writes; each figure job
    names a figure of grainsim plot (documented in docs/sweeps.md) and a file of its own."""
    from validation_helpers import REPO
    from grainsim.sweeps.figures import FIGURES
    from grainsim.validation.figureset import JOBS
    from grainsim.validation.report import SECTIONS

    doc = REPO / "docs" / "validation.md"
    markdown.replace_sections(doc.read_text(), {name: "x" for name in SECTIONS.values()}, doc)
    assert len({job.filename for job in JOBS}) == len(JOBS)
    assert {job.figure for job in JOBS} <= set(FIGURES)
    sweeps_doc = (REPO / "docs" / "sweeps.md").read_text()
    assert all(f"`{name}`" in sweeps_doc for name in FIGURES)


def _compacted_runs(outcomes: dict) -> list:
    """Entries of one run per Vc: ``outcomes`` maps Vc to its outcome, or None for a pending run."""
    from grainsim.validation.campaigns import Entry

    return [Entry("compacted", f"p{v}", i, "pending" if o is None else "done", {"collision.velocity": v}, {},
                  {"velocity": v}, None if o is None else {"outcome": o}, None)
            for i, (v, o) in enumerate(outcomes.items())]


@pytest.mark.parametrize("outcomes, decision", [
    ({3.0: "bouncing", 5.0: None, 10.0: None}, statements.NOT_RUN),       # one bounce, two Vc still to run
    ({3.0: "bouncing", 5.0: "bouncing", 10.0: None}, statements.AGREE),   # a range already
    ({3.0: "bouncing", 5.0: "sticking", 10.0: None}, statements.DISAGREE),  # grows above a bounce
    ({3.0: "bouncing", 5.0: "fragmentation", 10.0: "fragmentation"}, statements.DISAGREE),  # all run, one bounce
    ({3.0: "sticking", 5.0: "fragmentation", 10.0: None}, statements.DISAGREE),  # one Vc left: no range of two
])
def test_bounce_over_a_range_waits_for_the_velocities_that_could_make_one(outcomes, decision):
    assert statements.bounce_over_range(_compacted_runs(outcomes)).decision == decision
