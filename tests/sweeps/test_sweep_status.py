"""``grainsim sweep status DIR``: counts, the running points' checkpoints against max_time, the
finished runs' medians and what is left (no simulation: a store filled by hand)."""

import io
import json
import subprocess
import time

import numpy as np
import pytest

from sweep_helpers import grainsim_command, write_sweep
from grainsim.sweeps.spec import load_sweep
from grainsim.sweeps.status import format_status, sweep_status
from grainsim.sweeps.store import open_store
from grainsim.timestep import time_unit


def checkpoint_bytes(steps: int) -> bytes:
    """An archive with a checkpoint's header member (the only one status reads)."""
    stream = io.BytesIO()
    np.savez(stream, header=np.array(json.dumps({"format": "grainsim checkpoint", "steps": steps})))
    return stream.getvalue()


@pytest.fixture
def store_dir(tmp_path):
    """Six points (beta 0.3, 0.5, 0.7 x seeds 1, 2): two done (600 and 1200 s of wall time, 100 and
    300 s of CPU), one running with a checkpoint in its run directory, one running whose
    checkpoint only the store carries, one failed, one pending."""
    spec = load_sweep(write_sweep(tmp_path, axes={"sinter.beta": [0.3, 0.5, 0.7], "seed": [1, 2]}))
    out = tmp_path / "out"
    ids = [p.point_id for p in spec.points]
    with open_store(out) as store:
        store.set_meta(name=spec.name)
        store.register(spec.points, spec.axis_keys)
        for k, (wall, cpu) in enumerate([(600.0, 100.0), (1200.0, 300.0)]):
            store.start(ids[k])
            store.finish(ids[k], {"summary": {"cpu_seconds": cpu}, "host": "h", "pid": 1, "started": 0.0,
                                  "finished": wall, "seconds": wall})
        for k in (2, 3):
            store.start(ids[k])
        (out / "runs" / ids[2]).mkdir(parents=True)
        (out / "runs" / ids[2] / "checkpoint.npz").write_bytes(checkpoint_bytes(1000))
        store.keep_checkpoint(ids[3], time.time(), checkpoint_bytes(3000))
        store.start(ids[4])
        store.fail(ids[4], "boom")
    return out, spec, ids


def test_status_counts_progress_and_what_is_left(store_dir):
    out, spec, ids = store_dir
    status = sweep_status(out)
    assert status.counts == {"done": 2, "running": 2, "pending": 1, "failed": 1}
    assert status.name == spec.name and status.to_go == 3
    assert status.wall_median == 900.0 and status.cpu_median == 200.0 and status.cpu_runs == 2
    running = {r.point_id: r for r in status.running}
    assert set(running) == {ids[2], ids[3]}
    # the simulated time of a checkpoint: its steps times the config's dt, in T_n
    from grainsim.api import prepare
    from grainsim.config import load_config

    config = load_config(spec.points[2].config)
    dt = prepare(config)[1]["dt_s"] / time_unit(config.material, config.grains.radius)
    assert running[ids[2]].reached == pytest.approx(1000 * dt, rel=1e-12)
    assert running[ids[3]].reached == pytest.approx(3000 * dt, rel=1e-12)   # the store's copy
    assert running[ids[2]].max_time == config.run.max_time
    text = format_status(status)
    assert "2 done, 2 running, 1 pending, 1 failed" in text
    assert f"at {3000 * dt:,.0f} of {config.run.max_time:,.0f} T_n" in text
    assert "about 0.2 core-hours at the median CPU time" in text    # 3 runs x 200 s


def test_a_damaged_checkpoint_is_reported_not_raised(store_dir):
    out, _, ids = store_dir
    (out / "runs" / ids[2] / "checkpoint.npz").write_bytes(b"not a zip")
    running = {r.point_id: r for r in sweep_status(out).running}
    assert running[ids[2]].reached is None and running[ids[2]].checkpoint_written is not None


def test_the_command(store_dir, tmp_path):
    out, _, _ = store_dir
    done = subprocess.run(grainsim_command("sweep", "status", out), capture_output=True, text=True)
    assert done.returncode == 0 and "2 done, 2 running" in done.stdout
    # a directory of results directories: each of them
    parent = subprocess.run(grainsim_command("sweep", "status", out.parent), capture_output=True, text=True)
    assert parent.returncode == 0 and parent.stdout.startswith(f"{out} (")
    missing = subprocess.run(grainsim_command("sweep", "status", tmp_path / "nowhere"), capture_output=True, text=True)
    assert missing.returncode == 2 and "no sweep results in" in missing.stderr
    store_file = subprocess.run(grainsim_command("sweep", "status", out / "results.sqlite"), capture_output=True, text=True)
    assert store_file.returncode == 2 and f"is a file: pass its folder, {out}" in store_file.stderr
    wrong = subprocess.run(grainsim_command("sweep", "status", out, "--workers", "2"), capture_output=True, text=True)
    assert wrong.returncode == 2 and "takes results directories only, not --workers" in wrong.stderr


def test_a_checkpoint_header_with_a_bad_escape_reads_as_no_time_and_warns_nothing():
    import warnings
    import zipfile

    from grainsim.sweeps.status import _checkpoint_steps
    from grainsim.testing import npy_member_with_bad_escape

    stream = io.BytesIO()
    with zipfile.ZipFile(stream, "w") as archive:
        archive.writestr("header.npy", npy_member_with_bad_escape())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert _checkpoint_steps(stream.getvalue()) is None
    assert not caught, [str(w.message) for w in caught]


def test_the_committed_campaign_stores_read():
    """The validation campaigns' committed stores (every one under validation/): statuses that
    add up to the points, medians of the finished runs; their running points have no checkpoint
    there (neither the run directories nor the carried copies are committed)."""
    from sweep_helpers import REPO
    from grainsim.sweeps.status import results_directories

    directories = results_directories(REPO / "validation")
    assert {d.name for d in directories} >= {"bcca", "compacted", "sensitivity"}
    for directory in directories:
        status = sweep_status(directory)
        assert sum(status.counts.values()) > 0 and status.counts["done"] > 0
        assert status.wall_median > 0
        assert all(running.checkpoint_written is None for running in status.running)
        assert format_status(status).startswith(f"{directory} (")
