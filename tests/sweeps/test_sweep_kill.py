"""kill -9 of the sweep, or of one of its workers, loses no finished run and recomputes none."""

import contextlib
import json
import os
import shutil
import signal
import subprocess
import time

import psutil
import pytest

from sweep_helpers import grainsim_command, read_db, smoke_like, start_lines, wait_for

# 6 runs of ~1 s each (16 grains, 800 T_n, no outcome stop) on 2 workers
AXES = {"sinter.beta": [0.5, 0.7], "seed": [1, 2, 3]}
SHORTEN = {"grains": 16, "max_time": 800, "drop_observers": ["snapshots", "outcome"]}
N = 6

# One worker runs the timed sweep tests one after the other (conftest.py, at the top of the repository).
pytestmark = [pytest.mark.usefixtures("sweep_kernel"), pytest.mark.xdist_group("sweep subprocesses")]


def _alive(pids):
    out = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                out.append(pid)
        except psutil.NoSuchProcess:
            pass
    return out


def _final_checks(out, n_points):
    rows = read_db(out, "SELECT * FROM runs")
    assert len(rows) == n_points
    assert {r["status"] for r in rows} == {"done"}
    for row in rows:
        attempts = read_db(out, "SELECT * FROM attempts WHERE point_id = ? ORDER BY id", (row["point_id"],))
        finished = [a for a in attempts if a["status"] in ("done", "adopted")]
        assert len(finished) == 1, (row["label"], attempts)
        assert all(a["status"] == "interrupted" for a in attempts if a not in finished), attempts
        assert row["attempts"] == len(attempts)
        assert (out / "runs" / row["point_id"] / "summary.json").is_file()
    return rows


def test_kill_9_of_the_sweep_then_resume(tmp_path, popen_group):
    sweep = smoke_like(tmp_path, axes=AXES, **SHORTEN)
    out = tmp_path / "out"
    cmd = grainsim_command("sweep", sweep, "--out", out, "--workers", 2, "--quiet")
    log = open(tmp_path / "first.log", "w")
    proc = popen_group(cmd, stdout=log, stderr=subprocess.STDOUT)
    wait_for(lambda: len(read_db(out, "SELECT point_id FROM runs WHERE status = 'done'")) >= 2 or proc.poll() is not None,
             180, "two finished runs")
    children = [p.pid for p in psutil.Process(proc.pid).children(recursive=True)]
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL, (tmp_path / "first.log").read_text()
    killed_at = time.time()
    done_before = {r["point_id"]: r for r in read_db(out, "SELECT * FROM runs WHERE status = 'done'")}
    assert 2 <= len(done_before) < N, "the sweep finished before it was killed: make the runs longer"
    # the workers notice that their sweep is gone and exit (they must not race the resumed sweep)
    assert children
    wait_for(lambda: not _alive(children), 20, f"the orphaned workers {children} to exit")

    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert rerun.returncode == 0, rerun.stderr
    rows = {r["point_id"]: r for r in _final_checks(out, N)}
    for point_id, before in done_before.items():
        after = rows[point_id]
        # committed before the kill: untouched, started once, never again after the kill
        assert after["finished_at"] == before["finished_at"]
        assert after["started_at"] == before["started_at"] < killed_at
        assert after["attempts"] == 1
        assert len(start_lines(out, point_id)) == 1
        assert read_db(out, "SELECT status FROM attempts WHERE point_id = ?", (point_id,)) == [{"status": "done"}]
    # the rest ran in the resumed sweep (or were adopted from their directories), each once to completion
    for point_id in set(rows) - set(done_before):
        attempts = read_db(out, "SELECT * FROM attempts WHERE point_id = ? ORDER BY id", (point_id,))
        final = attempts[-1]
        assert final["status"] == "adopted" or final["started_at"] > killed_at, attempts
    assert f"{N} skipped" not in rerun.stderr

    # a third time: nothing left to do, nothing recomputed
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert "0 runs done" in again.stderr and f"{N} skipped" in again.stderr
    assert {r["point_id"]: r["finished_at"] for r in read_db(out, "SELECT * FROM runs")} == {
        k: v["finished_at"] for k, v in rows.items()
    }


def test_kill_9_of_a_worker(tmp_path, popen_group):
    sweep = smoke_like(tmp_path, axes=AXES, **SHORTEN)
    out = tmp_path / "out"
    cmd = grainsim_command("sweep", sweep, "--out", out, "--workers", 2, "--quiet")
    proc = popen_group(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def running_worker():
        # a run finished, a worker has one in hand, and enough are left that the sweep goes on after the kill
        if len(read_db(out, "SELECT point_id FROM runs WHERE status = 'done'")) < 1:
            return None
        if len(read_db(out, "SELECT point_id FROM runs WHERE status = 'pending'")) < 2:
            return None
        for row in read_db(out, "SELECT point_id FROM runs WHERE status = 'running'"):
            lines = start_lines(out, row["point_id"])
            if lines and _alive([lines[-1]["pid"]]):
                return row["point_id"], lines[-1]["pid"]
        return None

    _, pid = wait_for(running_worker, 180, "a worker with a run in hand")
    done_before = {r["point_id"]: r["finished_at"] for r in read_db(out, "SELECT * FROM runs WHERE status = 'done'")}
    os.kill(pid, signal.SIGKILL)
    assert proc.poll() is None, "the sweep ended before the worker was killed"
    output, _ = proc.communicate(timeout=240)
    assert proc.returncode == 0, output
    rows = {r["point_id"]: r for r in _final_checks(out, N)}
    # the pool broke: the runs it had in hand were handed out again (or adopted, had they just finished)
    attempts = read_db(out, "SELECT * FROM attempts ORDER BY id")
    assert any(a["status"] in ("interrupted", "adopted") for a in attempts), (attempts, output)
    assert "lost with its worker" in " ".join(a["error"] or "" for a in attempts) or any(
        a["status"] == "adopted" for a in attempts
    )
    for done_id, finished_at in done_before.items():
        assert rows[done_id]["finished_at"] == finished_at
        assert rows[done_id]["attempts"] == 1
        assert len(start_lines(out, done_id)) == 1


@pytest.mark.parametrize("lose_run_directories", [False, True], ids=["run directory kept", "store alone"])
def test_kill_9_mid_run_with_checkpoints_resumes_bit_identically(tmp_path, popen_group, lose_run_directories):
    """--checkpoint-every: a run in progress when its sweep is killed continues from its last checkpoint,
    from its run directory or, when only the results store is left (copied to another machine,
    committed), from the store's copy of it."""
    import grainsim
    from grainsim.api import run
    from grainsim.sweeps.spec import load_sweep

    sweep = smoke_like(tmp_path, axes={"seed": [1]}, grains=32, max_time=8000, drop_observers=["snapshots", "outcome"])
    out = tmp_path / "out"
    cmd = grainsim_command("sweep", sweep, "--out", out, "--workers", 1, "--quiet", "--checkpoint-every", 100)
    proc = popen_group(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    (point,) = load_sweep(sweep).points
    directory = out / "runs" / point.point_id
    wait_for(lambda: (directory / "checkpoint.npz").is_file() or proc.poll() is not None, 180, "a checkpoint")
    if lose_run_directories:
        wait_for(lambda: read_db(out, "SELECT point_id FROM checkpoints") or proc.poll() is not None, 60,
                 "the store's copy of the checkpoint")
    children = [p.pid for p in psutil.Process(proc.pid).children(recursive=True)]
    os.kill(proc.pid, signal.SIGKILL)
    for pid in children:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert not (directory / "summary.json").exists(), "the run finished before the kill: make it longer"
    wait_for(lambda: not _alive(children), 20, "the killed workers to go")
    if lose_run_directories:
        shutil.rmtree(out / "runs")

    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert rerun.returncode == 0, rerun.stderr
    (row,) = _final_checks(out, 1)
    assert len(start_lines(out, point.point_id)) == (1 if lose_run_directories else 2)
    resumed = json.loads((directory / "summary.json").read_text())
    # The second life started from the checkpoint, not from t = 0 (the wall times cannot tell: on a
    # loaded machine the second attempt's imports outweigh the first life's steps).
    assert resumed["resumed_from_tn"] is not None and 0 < resumed["resumed_from_tn"] < resumed["simulated_time_tn"]
    whole = run(grainsim.load_config(point.config), out=tmp_path / "whole").summary
    assert whole["resumed_from_tn"] is None
    for key in ("steps", "simulated_time_tn", "contacts", "energy_J", "events"):
        assert resumed[key] == whole[key], key
