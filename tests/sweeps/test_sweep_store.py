"""The results store and the resume rules, with a back end that runs nothing (no simulation)."""

import csv
import json
import os

import pytest

from sweep_helpers import FakeBackend, fake_summary, write_sweep
from grainsim import cli
from grainsim.sweeps import driver
from grainsim.sweeps.driver import MAX_LOST, CheckpointCarrier, LostRun, run_dir, run_sweep
from grainsim.sweeps.export import export_csv
from grainsim.sweeps.spec import load_sweep
from grainsim.sweeps.store import flatten, open_store


@pytest.fixture
def spec(tmp_path):
    return load_sweep(write_sweep(tmp_path, axes={"sinter.beta": [0.3, 0.5, 0.7], "seed": [1, 2]}))


def run(spec, out, behaviour, **kwargs):
    backend = FakeBackend(behaviour)
    report = run_sweep(spec, out, lambda: backend, progress=False, **kwargs)
    return report, backend


def test_rows_columns_and_resume(tmp_path, spec):
    out = tmp_path / "out"
    report, backend = run(spec, out, fake_summary)
    assert (report.done, report.failed, report.skipped_done) == (6, 0, 0)
    with open_store(out) as store:
        rows = store.rows()
        assert [r["status"] for r in rows] == ["done"] * 6
        assert {r["sinter.beta"] for r in rows} == {0.3, 0.5, 0.7}   # axis columns
        assert rows[0]["sticking_efficiency"] == rows[0]["sinter.beta"]  # summary columns
        assert rows[0]["energy_fractions.kinetic"] == 0.5
        assert "fragment_grains" not in store.columns()  # lists stay in the JSON only
        assert json.loads(rows[0]["summary"])["fragment_grains"] == [1, 2]
        assert json.loads(rows[0]["params"]) == {"sinter.beta": 0.3, "seed": 1}
        assert all(r["attempts"] == 1 for r in rows)
        assert [a["status"] for a in store.attempts()] == ["done"] * 6
        assert store.conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    # a second run skips every done point and starts nothing
    report, backend = run(spec, out, fake_summary)
    assert report.skipped_done == 6 and backend.submitted == []


def test_failed_runs_are_retried_only_on_request(tmp_path, spec):
    out = tmp_path / "out"

    def half_fail(task):
        if task["config"]["sinter"]["beta"] == 0.5:
            return {"error": "RuntimeError: boom\ntraceback", "host": "h", "pid": 2, "seconds": 0.5}
        return fake_summary(task)

    report, _ = run(spec, out, half_fail)
    assert (report.done, report.failed) == (4, 2) and not report.ok
    assert report.failures[0][1] == "RuntimeError: boom"
    with open_store(out) as store:
        failed = store.rows("failed")
        assert len(failed) == 2 and failed[0]["error"].startswith("RuntimeError: boom")
    report, backend = run(spec, out, fake_summary)
    assert backend.submitted == [] and report.skipped_failed == 2 and not report.ok
    report, backend = run(spec, out, fake_summary, retry_failed=True)
    assert len(backend.submitted) == 2 and report.done == 2 and report.ok
    with open_store(out) as store:
        assert store.counts()["done"] == 6
        retried = [r for r in store.rows() if r["attempts"] == 2]
        assert len(retried) == 2 and all(r["error"] is None for r in retried)


def test_stale_running_rows_are_released_or_adopted(tmp_path, spec):
    out = tmp_path / "out"
    with open_store(out) as store:   # what a sweep killed while two runs were in hand leaves behind
        store.register(spec.points, spec.axis_keys)
        a, b = spec.points[0].point_id, spec.points[1].point_id
        store.start(a)
        store.start(b)
    # b had finished (its summary.json is there) but was not committed
    run_dir(out, b).mkdir(parents=True)
    (run_dir(out, b) / "summary.json").write_text(json.dumps({"sticking_efficiency": 0.25, "wall_seconds": 3.0}))
    report, backend = run(spec, out, fake_summary)
    assert report.adopted == 1 and report.done == 5
    assert b not in backend.submitted and a in backend.submitted
    with open_store(out) as store:
        assert [x["status"] for x in store.attempts(a)] == ["interrupted", "done"]
        assert [x["status"] for x in store.attempts(b)] == ["adopted"]
        row = next(r for r in store.rows() if r["point_id"] == b)
        assert row["status"] == "done" and row["sticking_efficiency"] == 0.25 and row["attempts"] == 1


@pytest.mark.parametrize("text", ["[1, 2]", "[" * 100000 + "]" * 100000, "not json"])
def test_a_summary_that_is_no_json_object_is_not_adopted(tmp_path, spec, text):
    """A run directory's summary.json may come from elsewhere: anything but a JSON object runs again."""
    out = tmp_path / "out"
    point = spec.points[0].point_id
    run_dir(out, point).mkdir(parents=True)
    (run_dir(out, point) / "summary.json").write_text(text)
    report, backend = run(spec, out, fake_summary)
    assert report.adopted == 0 and point in backend.submitted


def test_checkpoints_are_carried_by_the_store(tmp_path, spec, monkeypatch):
    """The store copies a running run's checkpoint when it changes and drops the copy when the run ends."""
    out = tmp_path / "out"
    point = spec.points[0].point_id
    path = run_dir(out, point) / "checkpoint.npz"
    path.parent.mkdir(parents=True)
    monkeypatch.setattr(driver, "CARRY_SECONDS", 0.0)
    with open_store(out) as store:
        store.register(spec.points, spec.axis_keys)
        store.start(point)
        carrier = CheckpointCarrier(store, out)
        carrier.look([point])                    # no file yet: nothing
        assert store.carried_checkpoint(point) is None
        path.write_bytes(b"first" * 1000)
        carrier.look([point])
        assert store.carried_checkpoint(point) == b"first" * 1000
        store.conn.execute("UPDATE checkpoints SET written = -1")
        carrier.look([point])                    # unchanged file: not copied again
        assert store.conn.execute("SELECT written FROM checkpoints").fetchone()[0] == -1
        path.write_bytes(b"second")
        os.utime(path, ns=(1, 10**18))
        carrier.look([point])
        assert store.carried_checkpoint(point) == b"second"
        monkeypatch.setattr(driver, "CARRIED_BYTES", 5)  # too large to carry: the last copy stays
        path.write_bytes(b"third!")
        os.utime(path, ns=(1, 2 * 10**18))
        carrier.look([point])
        assert store.carried_checkpoint(point) == b"second"
        store.finish(point, fake_summary({"config": spec.points[0].config}))
        assert store.carried_checkpoint(point) is None
        assert store.conn.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0] == 0


def test_a_carried_checkpoint_goes_back_into_a_lost_run_directory(tmp_path, spec):
    """A store without its run directories (copied, committed) puts each run's checkpoint back before
    the run starts again; a copy that is no zlib data, or expands past the cap, is not used."""
    import zlib

    from grainsim.config import load_config
    from grainsim.sweeps.store import CARRIED_BYTES

    out = tmp_path / "out"
    a, b, c = (p.point_id for p in spec.points[:3])
    with open_store(out) as store:
        store.register(spec.points, spec.axis_keys)
        for point in (a, b, c):
            store.start(point)
        store.keep_checkpoint(a, 1.0, b"a checkpoint")
        store.conn.execute("INSERT INTO checkpoints VALUES (?, 1.0, ?)", (b, b"not zlib"))
        store.conn.execute("INSERT INTO checkpoints VALUES (?, 1.0, ?)", (c, zlib.compress(bytes(CARRIED_BYTES + 1))))
        assert store.carried_checkpoint(b) is None and store.carried_checkpoint(c) is None
    seen = {}

    def behaviour(task):
        directory = run_dir(out, task["point_id"])
        checkpoint = directory / "checkpoint.npz"
        seen[task["point_id"]] = checkpoint.read_bytes() if checkpoint.is_file() else None
        if checkpoint.is_file():
            resolved = load_config(directory / "config.resolved.yaml")
            assert resolved.digest() == load_config(task["config"]).digest()
        return fake_summary(task)

    report, _ = run(spec, out, behaviour, checkpoint_every=100.0)
    assert report.done == 6
    assert seen[a] == b"a checkpoint" and seen[b] is None and seen[c] is None
    assert all(seen[p.point_id] is None for p in spec.points[3:])
    with open_store(out) as store:
        assert store.conn.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0] == 0


def test_lost_runs_are_handed_out_again_then_failed(tmp_path, spec):
    out = tmp_path / "out"
    victim = spec.points[2].point_id
    lost = {"n": 0}

    def lose_once(task):
        if task["point_id"] == spec.points[0].point_id and lost["n"] == 0:
            lost["n"] += 1
            return LostRun("worker died")
        if task["point_id"] == victim:
            return LostRun("worker died again")
        return fake_summary(task)

    report, backend = run(spec, out, lose_once)
    assert backend.recovered >= MAX_LOST
    assert backend.submitted.count(spec.points[0].point_id) == 2
    assert backend.submitted.count(victim) == MAX_LOST
    assert (report.done, report.failed) == (5, 1)
    with open_store(out) as store:
        assert [x["status"] for x in store.attempts(spec.points[0].point_id)] == ["interrupted", "done"]
        assert [x["status"] for x in store.attempts(victim)] == ["interrupted"] * (MAX_LOST - 1) + ["failed"]
        assert "died" in store.rows("failed")[0]["error"]


def test_one_sweep_at_a_time(tmp_path, spec):
    out = tmp_path / "out"

    def nested(task):
        with pytest.raises(ValueError, match="another sweep is running"):
            run_sweep(spec, out, lambda: FakeBackend(fake_summary), progress=False)
        return fake_summary(task)

    report, _ = run(spec, out, nested)
    assert report.done == 6


def test_flatten():
    assert flatten({"a": 1, "b": {"c": 2.0, "d": {"e": "x"}}, "l": [1], "n": None}) == {"a": 1, "b.c": 2.0, "b.d.e": "x", "n": None}


def test_export_csv(tmp_path, spec, capsys):
    out = tmp_path / "out"
    run(spec, out, fake_summary)
    path = tmp_path / "r.csv"
    assert cli.main(["sweep", "export", str(out), "--csv", str(path)]) == 0
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 6
    assert list(rows[0])[:3] == ["point_id", "idx", "label"]
    assert {"sinter.beta", "seed", "sticking_efficiency", "energy_fractions.kinetic"} <= set(rows[0])
    assert "summary" not in rows[0] and "config" not in rows[0]
    assert sorted(float(r["sinter.beta"]) for r in rows) == [0.3, 0.3, 0.5, 0.5, 0.7, 0.7]
    assert export_csv(out, tmp_path / "f.csv", status="failed") == 0
    assert cli.main(["sweep", "export", str(tmp_path / "nothing"), "--csv", str(path)]) == 2


def test_cli_errors_exit_2(tmp_path, capsys):
    bad = write_sweep(tmp_path, axes={"sinter.beta": [2.0]})
    assert cli.main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "point 0" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()   # nothing ran, nothing written
    assert cli.main(["sweep", str(tmp_path / "missing.yaml")]) == 2
    assert cli.main(["sweep", str(bad), "extra"]) == 2
    assert cli.main(["sweep", "export", str(tmp_path)]) == 2                 # no --csv
    assert cli.main(["sweep", "export", str(tmp_path), "--csv", "x.csv", "--workers", "2"]) == 2
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_:
        cli.main(["sweep", "--help"])
    assert exit_.value.code == 0
    assert "grainsim sweep export DIR --csv FILE" in capsys.readouterr().out
