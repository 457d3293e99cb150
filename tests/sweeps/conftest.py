"""Fixtures of the sweep tests (helpers are in sweep_helpers.py)."""

import os
import signal
import subprocess

import pytest

import grainsim
from grainsim.sweeps.spec import load_sweep
from sweep_helpers import smoke_like


@pytest.fixture
def popen_group():
    """Start subprocesses in their own session; whatever of them is left is killed at the end."""
    started = []

    def start(cmd, **kwargs):
        proc = subprocess.Popen(cmd, start_new_session=True, **kwargs)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        proc.wait(timeout=10)


@pytest.fixture(scope="session")
def sweep_kernel(tmp_path_factory):
    """The kernel of the smoke-like sweeps (``[jkr, sinter]``: their base is the sintered
    configs/bcca_beta07.yaml) compiled into the disk cache in this process, once, before a test
    starts sweep subprocesses. With a cold cache every worker of a sweep would otherwise compile
    it at the same time (the CPU twice over), and the timed tests (the smoke sweep's two minutes,
    the kill tests' run lengths) would time the compiler."""
    point = load_sweep(smoke_like(tmp_path_factory.mktemp("sweep_kernel"), axes={"seed": [1]}, max_time=5)).points[0]
    grainsim.run(grainsim.load_config(point.config))
