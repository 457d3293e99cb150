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
import grouped_order  # noqa: E402
import kernel_asm  # noqa: E402
import numpy as np  # noqa: E402
import phases  # noqa: E402
import run_phases  # noqa: E402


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


def test_run_phases_profiles_a_checkpointed_run(tmp_path):
    """``run_phases.py`` on a run's checkpoint: the state it profiles is the checkpoint's, and
    the run directory is left as it was."""
    import grainsim

    config = {"seed": 2, "scene": "collision", "run": {"max_time": 20.0},
              "collision": {"velocity": 30.0, "gap": 0.5, "aggregates": [{"generator": "bcca", "grains": 16}]}}
    grainsim.run(config, tmp_path / "run", checkpoint_every=10.0)
    before = sorted((f.name, f.stat().st_mtime_ns) for f in (tmp_path / "run").iterdir())
    result = run_phases.profile_run(tmp_path / "run", steps=20, repeats=1, block=504)
    assert sorted((f.name, f.stat().st_mtime_ns) for f in (tmp_path / "run").iterdir()) == before
    assert result["time_tn"] > 9.0   # the checkpoint's state, not the run's start
    assert result["steps"] == 20 and result["cpu_us_per_step"] > 0
    assert result["contacts_by_model"] == {"jkr": round(result["mean_contacts"])} and result["mixed_blocks"] == 0


def test_block_mix_counts_blocks_where_two_models_hold_a_quarter():
    models = np.array([0] * 8 + [0, 1] * 4 + [0] * 7 + [1])   # blocks of 8: pure, half and half, 1 of 8
    assert run_phases.block_mix(models, 8) == {"contacts_by_model": {"0": 19, "1": 5}, "blocks": 3, "mixed_blocks": 1}


def test_grouped_order_permutes_the_contacts_and_keeps_their_forces(tmp_path):
    """A sintered collision whose broken necks became JKR contacts: the grouped state holds the
    same contacts (pairs, models, slots) sorted by model, every grain's list names its own
    contacts, and one contact pass gives the same forces to rounding (the sums' order changed)."""
    import grainsim
    from common import contact_pass_args, from_checkpoint

    config = {"seed": 2, "scene": "collision", "sinter": {"beta": 0.5}, "run": {"max_time": 40.0},
              "collision": {"velocity": 40.0, "gap": 0.5, "aggregates": [{"generator": "bcca", "grains": 32}]}}
    grainsim.run(config, tmp_path / "run", checkpoint_every=30.0)
    _, sim, today = from_checkpoint(tmp_path / "run")
    state, ledger, extras = grouped_order.grouped(today)
    n, s0 = state.n_contacts, today[0]
    assert len(set(s0.cmodel[:n].tolist())) == 2, "the scene should mix necks and JKR contacts"
    assert np.all(np.diff(state.cmodel[:n]) >= 0)
    key = lambda s: sorted(zip(s.ci[:n], s.cj[:n], s.cmodel[:n], map(tuple, s.cstate[:, :n].T)))  # noqa: E731
    assert key(state) == key(s0)
    for g in range(state.gcont.shape[0]):
        for k in state.gcont[g, :state.gn[g]]:
            assert g in (state.ci[k], state.cj[k])
    forces = []
    for snapshot in (today, (state, ledger, extras)):
        sim.restore_snapshot(snapshot)
        sim.kernel.contact_forces(*contact_pass_args(sim.state, sim.mdata))
        forces.append((sim.state.frc.copy(), sim.state.trq.copy()))
    scale = np.abs(forces[0][0]).max()
    assert np.allclose(forces[0][0], forces[1][0], rtol=0, atol=1e-12 * scale)
    assert np.allclose(forces[0][1], forces[1][1], rtol=0, atol=1e-12 * np.abs(forces[0][1]).max())

