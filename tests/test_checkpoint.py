"""Checkpoint and resume: a run killed with SIGKILL and resumed ends bit-identical."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

import grainsim
from grainsim.api import resume

CONFIG = {
    "seed": 3,
    "scene": "collision",
    "collision": {"velocity": 20.0, "aggregates": [{"generator": "bcca", "grains": 64}]},
    "sinter": {"beta": 0.5},
    "run": {"max_time": 475, "chunk_steps": 500},
    "observers": {"energy": {"interval": 1.5}, "fragments": {}, "outcome": {"stop": "never"}, "trajectory": {"interval": 6}},
}
TIMING = {"wall_seconds", "startup_seconds", "wall_seconds_by_phase", "trajectory_file", "snapshots_png"}


def final(out):
    summary = json.loads((out / "summary.json").read_text())
    state = np.load(out / "final_state.npz")
    return {k: v for k, v in summary.items() if k not in TIMING}, {k: state[k] for k in state.files}


def test_resume_after_sigkill_is_bit_identical(tmp_path):
    reference = tmp_path / "reference"
    grainsim.run(grainsim.load_config(CONFIG), out=reference)

    killed = tmp_path / "killed"
    config_file = tmp_path / "c.yaml"
    config_file.write_text(yaml.safe_dump(CONFIG))
    proc = subprocess.Popen(
        [sys.executable, "-m", "grainsim.cli", "run", str(config_file), "--out", str(killed), "--quiet",
         "--checkpoint-every", "32"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    while not (killed / "checkpoint.npz").exists():
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    time.sleep(0.05)  # past the checkpoint, between two of them
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (killed / "summary.json").exists(), "the run finished before it was killed: make it longer"

    resume(killed)
    ref_summary, ref_state = final(reference)
    got_summary, got_state = final(killed)
    assert got_summary == ref_summary
    for name, array in ref_state.items():
        assert np.array_equal(array, got_state[name]), name
    # The trajectory has each frame once, as the uninterrupted run wrote it.
    assert (killed / "trajectory.extxyz").read_text() == (reference / "trajectory.extxyz").read_text()


def test_resume_without_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="no checkpoint.npz"):
        resume(tmp_path)
