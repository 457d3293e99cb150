"""``grainsim sweep --reuse DIR``: runs another store holds done are taken, not run again
(a back end that runs nothing)."""

import hashlib
import json

import pytest

from sweep_helpers import FakeBackend, fake_summary, write_sweep
from grainsim import cli
from grainsim.errors import InputError, UsageError
from grainsim.sweeps.driver import run_dir, run_sweep
from grainsim.sweeps.spec import load_sweep
from grainsim.sweeps.store import open_store


def sweep(tmp_path, name, betas):
    return load_sweep(write_sweep(tmp_path, name, axes={"sinter.beta": betas, "seed": [1, 2]}))


def run(spec, out, behaviour=fake_summary, capacity=2, **kwargs):
    backend = FakeBackend(behaviour, capacity)
    return run_sweep(spec, out, lambda: backend, progress=False, **kwargs), backend


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def other(tmp_path):
    """A finished sweep of beta 0.3, 0.5, 0.7 x seeds 1, 2; its runs' summaries say where they ran."""

    def ran_there(task):
        result = fake_summary(task)
        result["summary"]["ran_in"] = "other"
        result.update(host="there", seconds=42.0, started=10.0, finished=52.0)
        return result

    out = tmp_path / "other"
    spec = sweep(tmp_path, "other", [0.3, 0.5, 0.7])
    run(spec, out, ran_there)
    return out


def test_shared_points_are_taken_from_the_other_store(tmp_path, other):
    spec = sweep(tmp_path, "mine", [0.5, 0.7, 0.8])   # shares 4 of its 6 points with the other sweep
    shared = {p.point_id for p in spec.points if p.params["sinter.beta"] != 0.8}
    taken = next(iter(shared))
    run_dir(other, taken).mkdir(parents=True)          # the other sweep's run directory goes along,
    (run_dir(other, taken) / "summary.json").write_text("{}")
    (run_dir(other, taken) / "checkpoint.npz").write_bytes(b"of a life there")  # but not its life there,
    secret = tmp_path / "secret"
    secret.write_text("a file of the machine")
    (run_dir(other, taken) / "energy.csv").symlink_to(secret)                   # nor a link out of it
    before = digest(other / "results.sqlite")
    out = tmp_path / "mine_out"
    report, backend = run(spec, out, reuse=[other])
    assert (report.reused, report.done) == (4, 2)
    assert shared.isdisjoint(backend.submitted) and len(backend.submitted) == 2
    assert digest(other / "results.sqlite") == before  # read only
    with open_store(out) as store:
        rows = {r["point_id"]: r for r in store.rows()}
        for point_id, row in rows.items():
            assert row["status"] == "done"
            summary = json.loads(row["summary"])
            if point_id in shared:
                assert summary["ran_in"] == "other" and row["ran_in"] == "other"
                assert (row["host"], row["run_seconds"], row["started_at"], row["finished_at"]) == ("there", 42.0, 10.0, 52.0)
                assert row["reused_from"] == "../other"    # relative: a committed store names no machine's path
                assert [a["status"] for a in store.attempts(point_id)] == ["adopted"]
            else:
                assert "ran_in" not in summary and row["reused_from"] is None
                assert [a["status"] for a in store.attempts(point_id)] == ["done"]
    assert (run_dir(out, taken) / "summary.json").read_text() == "{}"
    assert not (run_dir(out, taken) / "checkpoint.npz").exists()
    assert not (run_dir(out, taken) / "energy.csv").exists() and not (run_dir(out, taken) / "energy.csv").is_symlink()
    # resumed: everything is done, nothing taken or run again
    report, backend = run(spec, out, reuse=[other])
    assert (report.skipped_done, report.reused, backend.submitted) == (6, 0, [])


def test_a_run_the_other_sweep_finishes_meanwhile_is_taken_when_its_turn_comes(tmp_path):
    mine = sweep(tmp_path, "mine", [0.3])
    first, second = mine.points
    other = tmp_path / "other"
    theirs = sweep(tmp_path, "other", [0.3, 0.5])
    with open_store(other) as store:
        store.register(theirs.points, theirs.axis_keys)

    def finish_the_second_there(task):
        with open_store(other) as store:    # the other sweep, running beside this one
            store.start(second.point_id)
            store.finish(second.point_id, fake_summary({"config": second.config}))
        return fake_summary(task)

    report, backend = run(mine, tmp_path / "out", finish_the_second_there, capacity=1, reuse=[other])
    assert backend.submitted == [first.point_id]
    assert (report.done, report.reused) == (1, 1)


def test_a_row_of_another_config_under_the_id_is_not_taken(tmp_path, other):
    """A store may come from elsewhere: a row whose config is not the point's is not its run."""
    spec = sweep(tmp_path, "mine", [0.3])
    victim = spec.points[0].point_id
    with open_store(other) as store:
        store.conn.execute("UPDATE runs SET config = ? WHERE point_id = ?", (json.dumps({"seed": 99}), victim))
    report, backend = run(spec, tmp_path / "out", reuse=[other])
    assert report.reused == 1 and backend.submitted == [victim]


def test_reuse_errors(tmp_path, other, capsys):
    spec = sweep(tmp_path, "mine", [0.3])
    with pytest.raises(InputError, match=r"--reuse .*nothing: no sweep results"):
        run(spec, tmp_path / "out", reuse=[tmp_path / "nothing"])
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "results.sqlite").write_text("not a database")
    with pytest.raises(InputError, match=r"--reuse .*junk: .*results store"):
        run(spec, tmp_path / "out", reuse=[tmp_path / "junk"])
    with pytest.raises(UsageError, match="the sweep's own results directory"):
        run(spec, other, reuse=[other])
    assert cli.main(["sweep", str(spec.path), "--out", str(tmp_path / "o"), "--reuse", str(tmp_path / "nothing")]) == 2
    assert "--reuse" in capsys.readouterr().err
    assert cli.main(["sweep", "export", str(other), "--csv", str(tmp_path / "x.csv"), "--reuse", str(other)]) == 2


def test_a_row_written_before_an_option_existed_is_the_run_at_its_default(tmp_path, other):
    """The campaigns' stores hold configs registered by earlier versions, without the options added
    since (at their defaults those do not change a point's id, ``configtools.added_option``)."""
    spec = sweep(tmp_path, "mine", [0.3])
    with open_store(other) as store:
        for row in store.rows():
            config = json.loads(row["config"])
            del config["run"]["threads"], config["contacts"]["models"]["jkr"]["damping_time"]
            store.conn.execute("UPDATE runs SET config = ? WHERE point_id = ?", (json.dumps(config), row["point_id"]))
    report, backend = run(spec, tmp_path / "out", reuse=[other])
    assert report.reused == 2 and backend.submitted == []


@pytest.mark.parametrize("column, text", [("summary", "[1, 2]"), ("summary", "not json"), ("config", "{")])
def test_a_row_grainsim_did_not_write_is_not_taken(tmp_path, other, column, text):
    spec = sweep(tmp_path, "mine", [0.3])
    victim = spec.points[0].point_id
    with open_store(other) as store:
        store.conn.execute(f"UPDATE runs SET {column} = ? WHERE point_id = ?", (text, victim))
    report, backend = run(spec, tmp_path / "out", reuse=[other])
    assert report.reused == 1 and backend.submitted == [victim]
