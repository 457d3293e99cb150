"""The benchmark scripts that call the kernel's functions one by one still call them right.

benchmarks/phases.py and benchmarks/choices.py hand the compiled kernel's passes their
arguments by hand, so a pass that gains an argument breaks them without any other test
noticing (both once did, when the profiling clock was added). Each is run here on a 2 x 16
grain collision for a few calls: nothing is timed, only that every phase runs and reports a
time for the scene's contacts.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import choices  # noqa: E402
import phases  # noqa: E402


@pytest.mark.parametrize("sintered", [False, True], ids=["jkr", "sintered"])
def test_phases_runs_every_phase(sintered):
    result = phases.measure(sintered, grains=16, steps=10, repeats=1)
    assert result["contacts"] > 0
    for name in ("grain_pass", "neighbour_rebuild", "formation_pass", "contact_forces", "full_step"):
        assert result[name + "_us"] > 0, name


def test_choices_times_the_default():
    """The default variant only: the others compile kernels of their own, which cost more
    than the call this checks."""
    timed = choices.Timed(False, 16, [])
    timed.sample(10)
    assert timed.samples["contact_forces_us"][0] > 0 and timed.samples["full_step_us"][0] > 0
