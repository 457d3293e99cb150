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
import kernel_asm  # noqa: E402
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


def test_kernel_asm_finds_a_vectorised_loop_and_its_spills():
    """``kernel_asm.py --loops`` on a made-up loop: a block that jumps back to its own label,
    with a spill (a store to a stack slot), a reload and a division; the scalar loop after it
    has too few vector instructions to count."""
    body = ["\tvmulpd\t%ymm1, %ymm2, %ymm3 # a comment"] * (kernel_asm.VECTOR_LOOP - 3) + [
        "\tvmovupd\t%ymm3, 64(%rsp)", "\tvmovupd\t96(%rsp), %ymm4", "\tvdivpd\t%ymm4, %ymm3, %ymm5",
        "\taddq\t$4, %rcx", "\tcmpq\t%rcx, %r13", "\tjne\t.LBB3_7",
    ]
    scalar = [".LBB3_9:", "\tvmulsd\t%xmm1, %xmm2, %xmm3", "\tjne\t.LBB3_9"]
    asm = "\n".join(["\t.p2align\t4", ".LBB3_7:", *body, *scalar])
    (loop,) = kernel_asm.vector_loops(asm, None)
    assert loop == {"instructions": len(body), "vector": kernel_asm.VECTOR_LOOP, "stack_loads": 1, "stack_stores": 1,
                    "div_sqrt": 1}
