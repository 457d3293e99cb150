"""The store side of the report: the WAL flush that makes a committed results.sqlite complete,
the default point of a sensitivity case, and the power-law fit."""

import json
import shutil
import sqlite3

import numpy as np
import pytest

from validation_helpers import bcca_summary, key_of, make_campaign
from grainsim.sweeps.fits import power_law_fit
from grainsim.validation.campaigns import flush_wal, load_campaign
from grainsim.validation.sensitivity import default_point, differences


def done_rows(path) -> int:
    conn = sqlite3.connect(path)
    try:
        return conn.execute("SELECT COUNT(*) FROM runs WHERE status = 'done'").fetchone()[0]
    except sqlite3.OperationalError:
        return 0   # not even the table: it is still in the log
    finally:
        conn.close()


def test_wal_flush_makes_the_main_file_complete_while_the_sweep_writes(tmp_path):
    """A sweep's store keeps its recent transactions in results.sqlite-wal; a copy of the main
    file alone (what git would commit) misses them until the log is flushed, and the sweep
    goes on writing after a flush."""
    axes = {"sinter.beta": [0.7], "collision.velocity": [10.0, 30.0], "seed": [1, 2]}
    out, store = make_campaign(tmp_path / "validation", "bcca", axes, bcca_summary,
                               pending=lambda c: key_of(c) == (0.7, 30.0, 2), keep_open=True)
    try:
        main, wal = out / "results.sqlite", out / "results.sqlite-wal"
        assert wal.stat().st_size > 0
        shutil.copy(main, tmp_path / "before.sqlite")
        assert done_rows(tmp_path / "before.sqlite") == 0

        size = wal.stat().st_size
        flushed = flush_wal(main)
        assert flushed.wal and not flushed.busy and flushed.log_bytes == size
        assert wal.stat().st_size == 0
        shutil.copy(main, tmp_path / "after.sqlite")
        assert done_rows(tmp_path / "after.sqlite") == 3

        last = next(r for r in store.rows() if r["status"] == "pending")    # the sweep carries on
        store.start(last["point_id"])
        store.finish(last["point_id"], {"summary": bcca_summary(json.loads(last["config"])), "seconds": 5.0})
        campaign = load_campaign(out)
        assert campaign.counts()["done"] == 4 and not campaign.flush.busy
    finally:
        store.close()


def test_load_campaign_reads_every_status(tmp_path):
    axes = {"sinter.beta": [0.7], "collision.velocity": [10.0, 30.0], "seed": [1, 2]}
    out = make_campaign(tmp_path / "validation", "bcca", axes, bcca_summary, pending=lambda c: c["seed"] == 2)
    campaign = load_campaign(out)
    assert campaign.counts() == {"done": 2, "running": 0, "pending": 2, "failed": 0}
    done = [e for e in campaign.entries if e.done]
    assert all(e.summary["outcome"] and e.seconds == 100.0 and e.facts["beta"] == 0.7 for e in done)
    assert all(e.summary is None for e in campaign.entries if not e.done)
    assert len({e.point for e in campaign.entries}) == 2            # seeds share a point


def _entry(config, idx, campaign="sensitivity"):
    from grainsim.validation.campaigns import Entry

    return Entry(campaign, f"p{idx}", idx, "done", {}, config, {}, {}, 1.0)


def test_default_point_is_the_centre_of_the_one_change_star():
    base = {"seed": 1, "run": {"dt_factor": 0.02}, "sinter": {"shrinkage_law": "source", "beta": 0.7}}
    geometric = {**base, "sinter": {"shrinkage_law": "geometric", "beta": 0.7}}
    fine = {**base, "run": {"dt_factor": 0.01}}
    finer = {**base, "run": {"dt_factor": 0.005}}
    group = [_entry(geometric, 0), _entry(fine, 1), _entry(base, 2), _entry(finer, 3)]
    assert default_point(group).config is base
    assert differences(base, geometric) == {"sinter.shrinkage_law": ("source", "geometric")}
    assert differences({**base, "seed": 2}, base) == {}                # seeds tell runs apart, not choices
    assert default_point([_entry(fine, 4), _entry(base, 5)]).config is fine   # a tie: the first in the sweep


def test_a_choice_a_stored_config_lacks_counts_at_its_default():
    """Rows registered before ``sinter.recontact`` existed have no such key: against a row that
    sets it, the choice reads 'shrunk -> original', not 'None -> original'; a config without a
    ``sinter`` block gains no sinter key."""
    before = {"seed": 1, "sinter": {"shrinkage_law": "source", "beta": 0.7}}
    after = {"seed": 1, "sinter": {"shrinkage_law": "source", "beta": 0.7, "recontact": "original"}}
    assert differences(before, after) == {"sinter.recontact": ("shrunk", "original")}
    assert differences(before, {**before, "sinter": {**before["sinter"], "recontact": "shrunk"}}) == {}
    assert differences({"seed": 1, "sinter": None}, {"seed": 2, "sinter": None}) == {}


def test_power_law_fit():
    x = np.array([1.0, 3.0, 10.0, 30.0, 100.0])
    fit = power_law_fit(x, 2e-3 * x**0.7)
    assert fit.exponent == pytest.approx(0.7) and fit.prefactor == pytest.approx(2e-3)
    assert fit.exponent_std == pytest.approx(0.0, abs=1e-12) and fit.points == 5 and fit.left_out == 0
    # multiplicative noise e^(+-0.1) alternating: the slope's standard error is that of a line fit in log-log
    noise = np.exp(0.1 * np.array([1, -1, 1, -1, 1]))
    noisy = power_law_fit(np.append(x, 5.0), np.append(2e-3 * x**0.7 * noise, 0.0))
    lx, ly = np.log(x), np.log(2e-3 * x**0.7 * noise)
    slope, intercept = np.polyfit(lx, ly, 1)
    residual = ly - slope * lx - intercept
    std = np.sqrt(residual @ residual / 3 / np.sum((lx - lx.mean()) ** 2))
    assert noisy.exponent == pytest.approx(slope) and noisy.exponent_std == pytest.approx(std) and std > 0.01
    assert noisy.left_out == 1 and noisy.points == 5                  # the zero cannot enter a log-log fit
    none = power_law_fit([1.0, 2.0], [0.0, 0.0])
    assert not none.ok and none.left_out == 2 and none.describe() == "no fit"


def test_a_store_that_cannot_be_read_is_noted_not_fatal(tmp_path):
    from grainsim.validation.campaigns import find_campaigns

    axes = {"sinter.beta": [0.7], "collision.velocity": [10.0], "seed": [1]}
    make_campaign(tmp_path / "validation", "bcca", axes, bcca_summary)
    (tmp_path / "validation" / "broken").mkdir()
    (tmp_path / "validation" / "broken" / "results.sqlite").write_bytes(b"garbage" * 100)
    campaigns, problems = find_campaigns(tmp_path / "validation")
    assert [c.name for c in campaigns] == ["bcca"]
    assert len(problems) == 1 and problems[0].startswith("broken: not read (") and "results.sqlite" in problems[0]


def test_a_run_costs_its_cpu_time_where_its_summary_has_it(tmp_path):
    # Four workers on two cores: a run's wall time (run_seconds, 100 s here) is up to twice
    # what it computed; the compute section prices a run by its cpu_seconds when kept.
    def summary_of(config):
        summary = bcca_summary(config)
        summary["cpu_seconds"] = {1: 40.0, 2: None}.get(config["seed"])
        return summary

    out = make_campaign(tmp_path / "validation", "bcca_cost", {"seed": [1, 2, 3], "sinter.beta": [0.7],
                                                             "collision.velocity": [10.0]}, summary_of)
    seconds = {e.seed: e.seconds for e in load_campaign(out).entries}
    assert seconds == {1: 40.0, 2: 100.0, 3: 100.0}


def test_a_point_two_campaigns_share_is_priced_once(tmp_path):
    """The sensitivity study's defaults are BCCA runs (same ids; ``grainsim sweep --reuse``): a run
    taken from another store cost nothing, and one that another store has done, or lists
    unfinished first, is not to go."""
    from grainsim.sweeps.store import open_store
    from grainsim.validation.campaigns import find_campaigns
    from grainsim.validation.compute import Prices, cost, runs_elsewhere

    results = tmp_path / "validation"
    shared = {"sinter.beta": [0.7], "collision.velocity": [10.0], "seed": [1, 2, 3]}
    make_campaign(results, "bcca", shared, bcca_summary, pending=lambda c: c["seed"] == 3)
    axes = dict(shared, **{"collision.velocity": [10.0, 30.0]})
    out = make_campaign(results, "sensitivity", axes, bcca_summary,
                        pending=lambda c: c["collision"]["velocity"] == 10.0 or c["seed"] == 3)
    with open_store(out) as store:
        reused = next(r for r in store.rows() if r["seed"] == 1 and r["collision.velocity"] == 10.0)
        store.finish(reused["point_id"], {"summary": bcca_summary(json.loads(reused["config"])), "seconds": 1e6},
                     adopted=True, reused_from="../bcca")
    campaigns, _ = find_campaigns(results)
    entries = [e for c in campaigns for e in c.entries]
    bcca, sensitivity = ([e for e in entries if e.campaign == name] for name in ("bcca", "sensitivity"))
    by_key = {(e.config["collision"]["velocity"], e.seed): e for e in sensitivity}
    assert runs_elsewhere(entries) == {("sensitivity", by_key[10.0, 2].point_id), ("sensitivity", by_key[10.0, 3].point_id)}
    prices = Prices(entries)
    assert prices.type == {("bcca", "bcca", 0.7): 100.0, ("sensitivity", "bcca", 0.7): 100.0}  # not the 1e6 s
    elsewhere = runs_elsewhere(entries)
    # sensitivity: 30 m/s seeds 1, 2 done (200 s), the reused run costs nothing; to go: 30 m/s seed 3 only
    assert cost(sensitivity, prices, elsewhere) == (200.0, 100.0, 0)
    assert cost(bcca, prices, elsewhere) == (200.0, 100.0, 0)   # its seed 3 runs there


def test_the_projection_at_cpu_times(tmp_path):
    """Beside the projection at each run's cost (CPU time where kept, else wall time), the same at
    the CPU times alone: what two cores given to the campaigns would take."""
    from grainsim.validation.campaigns import find_campaigns
    from grainsim.validation.compute import compute_markdown

    def summary_of(config):
        summary = bcca_summary(config)
        summary["cpu_seconds"] = {1: 3600.0, 2: 7200.0}.get(config["seed"])
        return summary

    axes = {"seed": [1, 2, 3, 4, 5], "sinter.beta": [0.7], "collision.velocity": [10.0]}
    make_campaign(tmp_path / "validation", "bcca", axes, summary_of, pending=lambda c: c["seed"] > 3)
    campaigns, _ = find_campaigns(tmp_path / "validation")
    text = compute_markdown(campaigns, [])
    # costs 3600, 7200 and (wall) 100 s: median 3600, two runs to go on two workers: 1 h
    assert "Projected time to finish every campaign on 2 workers: 1.00 h." in text
    # CPU times 3600 and 7200: median 5400 s = 90 min
    assert "bcca bcca 0.7: 90.0 min (2 runs)" in text and "would take 1.50 h on 2 cores" in text
