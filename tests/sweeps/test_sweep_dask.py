"""``grainsim sweep --scheduler``: a small sweep through a Dask scheduler and two worker processes on 127.0.0.1."""

import json
import os
import subprocess

import pytest

from sweep_helpers import grainsim_command, read_db, smoke_like, start_lines

distributed = pytest.importorskip("distributed")

# One worker runs the timed sweep tests one after the other (conftest.py, at the top of the repository).
pytestmark = [pytest.mark.usefixtures("sweep_kernel"), pytest.mark.xdist_group("sweep subprocesses")]


@pytest.fixture
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
        scheduler_port=0, silence_logs=40,
    ) as local:
        yield local


def test_sweep_on_a_dask_cluster(tmp_path, cluster):
    sweep = smoke_like(tmp_path, axes={"sinter.beta": [0.7], "collision.velocity": [5.0, 50.0], "seed": [1, 2]},
                       grains=16, max_time=80)
    out = tmp_path / "out"
    address = cluster.scheduler_address
    assert address.startswith("tcp://127.0.0.1:")
    cmd = grainsim_command("sweep", sweep, "--scheduler", address, "--out", out, "--quiet")
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert first.returncode == 0, first.stderr
    assert "on Dask scheduler" in first.stderr
    rows = read_db(out, "SELECT * FROM runs")
    assert len(rows) == 4 and {r["status"] for r in rows} == {"done"}
    with distributed.Client(cluster) as client:
        worker_pids = set(client.run(os.getpid).values())
    assert len(worker_pids) == 2
    pids = set()
    for row in rows:
        directory = out / "runs" / row["point_id"]
        summary = json.loads((directory / "summary.json").read_text())   # files came back from the workers
        assert summary["sticking_efficiency"] == row["sticking_efficiency"]
        assert (directory / "config.resolved.yaml").is_file()
        (line,) = start_lines(out, row["point_id"])
        pids.add(line["pid"])
        assert row["attempts"] == 1
    assert pids <= worker_pids  # ran in the Dask workers, not in the sweep's process
    # resume through the cluster: nothing left to do
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert "0 runs done" in again.stderr and "4 skipped" in again.stderr


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    sweep = smoke_like(tmp_path, axes={"seed": [1]}, grains=16, max_time=16)
    # a port nobody listens on
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    cmd = grainsim_command("sweep", sweep, "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", 2, "--out", tmp_path / "o", "--quiet")
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "cannot reach the Dask scheduler" in result.stderr
