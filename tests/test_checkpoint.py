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
from damage import checkpointed_run, read_members, rewrite_checkpoint
from grainsim.api import resume
from grainsim.errors import ResumeError

CONFIG = {
    "seed": 3,
    "scene": "collision",
    "collision": {"velocity": 20.0, "aggregates": [{"generator": "bcca", "grains": 64}]},
    "sinter": {"beta": 0.5},
    "run": {"max_time": 475, "chunk_steps": 500},
    "observers": {"energy": {"interval": 1.5}, "fragments": {}, "outcome": {"stop": "never"}, "trajectory": {"interval": 6}},
}
TIMING = {"wall_seconds", "cpu_seconds", "startup_seconds", "wall_seconds_by_phase", "trajectory_file", "snapshots_png",
          "resumed_from_tn"}
"""Keys of summary.json that say how a run went, not what it computed (the rest must be equal)."""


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
    resumed_at = json.loads((killed / "summary.json").read_text())["resumed_from_tn"]
    assert json.loads((reference / "summary.json").read_text())["resumed_from_tn"] is None
    assert 0 < resumed_at < got_summary["simulated_time_tn"]
    for name, array in ref_state.items():
        assert np.array_equal(array, got_state[name]), name
    # The trajectory has each frame once, as the uninterrupted run wrote it.
    assert (killed / "trajectory.extxyz").read_text() == (reference / "trajectory.extxyz").read_text()


def test_resume_without_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="no checkpoint.npz"):
        resume(tmp_path)


def as_written_before_rolling_slots(members):
    """A checkpoint as grainsim 0.1.0 wrote it before the JKR law kept its rolling cut's
    constants (three slots fewer) and the kernel its phase clock: no ``state.clock``, six
    rows of ``csteady``."""
    members = dict(members)
    del members["state.clock"]
    members["state.csteady"] = members["state.csteady"][:6].copy()
    return members


def final_arrays(out):
    with np.load(out / "final_state.npz") as state:
        return {k: state[k] for k in state.files}


def test_checkpoint_with_other_scratch_rows_resumes_bit_identically(tmp_path):
    # Scratch arrays (grainsim.state.SCRATCH) are taken fresh, so their layout may differ.
    path = checkpointed_run(tmp_path / "run")
    reference = final_arrays(tmp_path / "run")
    rewrite_checkpoint(path, arrays=as_written_before_rolling_slots)
    resume(tmp_path / "run")
    for name, array in reference.items():
        assert np.array_equal(array, final_arrays(tmp_path / "run")[name]), name


def test_checkpoint_with_other_contact_slots_is_refused_clearly(tmp_path):
    path = checkpointed_run(tmp_path / "run")

    def fewer_slots(members):
        members = as_written_before_rolling_slots(members)
        members["state.cstate"] = members["state.cstate"][:12].copy()
        return members

    rewrite_checkpoint(path, arrays=fewer_slots)
    with pytest.raises(ResumeError, match=r"its contacts keep 12 values each \(state.cstate\), this grainsim's contact "
                       r"models keep 15: written by a build of grainsim .* with other contact laws; resume it with "
                       r"that build or rerun the config"):
        resume(tmp_path / "run")


def test_a_run_names_the_code_of_each_of_its_lives(tmp_path, monkeypatch):
    # A campaign's run may be resumed by another build: its summary says which code computed it.
    import grainsim.api
    from grainsim.jit import source_fingerprint

    path = checkpointed_run(tmp_path / "run")

    def lives():
        return json.loads((tmp_path / "run" / "summary.json").read_text())["source_fingerprints"]

    assert lives() == [source_fingerprint()]
    resume(tmp_path / "run")
    assert lives() == [source_fingerprint()], "the same code twice is one entry"
    monkeypatch.setattr(grainsim.api, "source_fingerprint", lambda: "another build")
    resume(tmp_path / "run")
    assert lives() == [source_fingerprint(), "another build"]

    def written_before_fingerprints(header):
        del header["run"]["source_fingerprints"]
        return header

    rewrite_checkpoint(path, header=written_before_fingerprints)
    resume(tmp_path / "run")
    assert lives() == ["unknown", "another build"]
    rewrite_checkpoint(path, header=lambda h: {**h, "run": {**h["run"], "source_fingerprints": "abc"}})
    with pytest.raises(ResumeError, match="source_fingerprints"):
        resume(tmp_path / "run")


def test_cpu_seconds_add_up_over_lives_and_are_unknown_after_a_life_that_did_not_count(tmp_path):
    # What a campaign run costs is its CPU time: with more workers than cores its wall time
    # is longer. A resumed run adds its lives' CPU times; a checkpoint of a version that kept
    # none makes the total unknown (null), never a silent undercount.
    path = checkpointed_run(tmp_path / "run")

    def summary():
        return json.loads((tmp_path / "run" / "summary.json").read_text())

    first = summary()
    assert 0.0 < first["cpu_seconds"]
    resume(tmp_path / "run")
    again = summary()
    saved = read_members(path)[0]["run"]["cpu_seconds"]
    assert 0.0 < saved <= first["cpu_seconds"]
    assert again["cpu_seconds"] > saved, "the second life's CPU time is added to the first's"

    def written_before_cpu_seconds(header):
        del header["run"]["cpu_seconds"]
        return header

    rewrite_checkpoint(path, header=written_before_cpu_seconds)
    resume(tmp_path / "run")
    assert summary()["cpu_seconds"] is None

    def negative(header):
        header["run"]["cpu_seconds"] = -1.0
        return header

    rewrite_checkpoint(path, header=negative)
    with pytest.raises(ResumeError, match="cpu_seconds"):
        resume(tmp_path / "run")
