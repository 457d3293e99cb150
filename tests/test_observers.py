"""Observers end to end on a small collision: files written, keys present, costs nothing when off."""

import json

import numpy as np
from matplotlib.image import imread

import grainsim
from grainsim.kernel.codegen import kernel_source

BASE = {
    "seed": 2,
    "scene": "collision",
    "collision": {"velocity": 40.0, "aggregates": [{"generator": "bcca", "grains": 32}]},
    "sinter": {"beta": 0.5},
    "contacts": {"models": {"rough": {}}},
    "run": {"max_time": 95},
}


def test_pictures_and_trajectory(tmp_path):
    config = grainsim.load_config({**BASE, "observers": {
        "snapshots": {"times": [0, 32]}, "trajectory": {"interval": 3}, "necks": {}, "fragments": {}}})
    result = grainsim.run(config, out=tmp_path)
    image = imread(tmp_path / "snapshots.png")
    assert image.shape[0] > 100 and image.shape[1] > 3 * image.shape[0] / 2  # a row of three panels
    assert len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 10
    lines = (tmp_path / "trajectory.extxyz").read_text().splitlines()
    n = result.summary["grains"]
    frames = [i for i, line in enumerate(lines) if line.strip() == str(n)]
    assert len(frames) >= 2 and all(lines[i + 1].startswith("Properties=species:S:1:pos:R:3") for i in frames)
    last = lines[frames[-1] + 2 : frames[-1] + 2 + n]
    fragment_ids = {int(row.split()[-2]) for row in last}
    assert len(fragment_ids) == result.summary["fragments"]
    assert not (tmp_path / "trajectory.extxyz.part").exists()


def test_summary_has_the_documented_keys(tmp_path):
    config = grainsim.load_config({**BASE, "observers": ["energy", "fragments", "outcome", "necks", "contacts"]})
    grainsim.run(config, out=tmp_path)
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("outcome", "collided", "sticking_efficiency", "gyration_radius_R", "fragment_mass_fraction", "energy_fractions",
                "energy_balance_error", "broken_necks", "mean_contacts_per_grain", "steps", "dt_s", "time_unit_s",
                "simulated_time_s", "wall_seconds"):
        assert key in s, key
    for channel in ("rolling_friction", "sliding_friction", "break_nonsintered", "break_sintered_rolling",
                    "break_sintered_sliding", "break_sintered_stretching", "elastic", "kinetic"):
        assert channel in s["energy_fractions"], channel
    assert set(s["broken_necks"]) == {"rolling", "sliding", "stretching"}
    assert sum(s["broken_necks"].values()) > 0, "at 40 m/s beta = 0.5 necks break"
    total = sum(v for k, v in s["energy_fractions"].items() if k != "kinetic_rotational")
    assert abs(total - 1) <= s["energy_balance_error"] + 1e-9


def test_a_miss_is_told_from_a_collision():
    """Aggregates offset past each other form no contact: ``collided`` is false, though the
    outcome rule (SPEC section 6) reads two receding pieces as a bounce; head-on they touch."""
    def summary(offset):
        config = grainsim.load_config({**BASE, "sinter": None, "contacts": {},
                                       "collision": {**BASE["collision"], "impact_parameter": offset},
                                       "observers": {"outcome": {"interval": 5}}})
        return grainsim.run(config).summary

    missed, head_on = summary(200.0), summary(0.0)
    assert missed["collided"] is False and missed["outcome"] == "bouncing"
    assert head_on["collided"] is True


def test_what_is_not_named_is_not_compiled():
    """No sinter block, no rough model: the kernel imports neither."""
    config = grainsim.load_config({**BASE, "sinter": None, "contacts": {}})
    from grainsim.scenes import scene_models

    models, touch, _ = scene_models(config)
    source = kernel_source([m for m, _ in models], touch)
    assert "grainsim_jkr" in source
    assert "grainsim_sinter" not in source and "grainsim_rough" not in source


def test_connected_means_one_fragment_holds_most_of_both_aggregates():
    """A bounce that swapped a grain is no connection; a merged pair is, with debris off."""
    from types import SimpleNamespace

    from grainsim.observers.fragments import connected

    groups = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    sim = SimpleNamespace(state=SimpleNamespace(mass=np.ones(8)), scene=SimpleNamespace(groups=groups))
    swapped = np.array([0, 0, 0, 1, 1, 1, 1, 0])  # each piece holds one grain of the other aggregate
    merged = np.array([0, 0, 0, 0, 0, 0, 0, 1])  # one grain came off
    assert not connected(sim, swapped)
    assert connected(sim, merged)
    assert not connected(sim, np.array([0, 0, 0, 0, 1, 1, 1, 1]))


def test_a_snapshot_at_the_run_s_end_is_one_panel():
    """A requested time at max_time and the final state are the same frame: one panel, not two
    (times [0, 95] of a 95 T_n run: two panels)."""
    from grainsim.api import Run

    config = grainsim.load_config({**BASE, "observers": {"snapshots": {"times": [0, 95]}}})
    run = Run(config, None)
    run.loop(progress=False, checkpoint_steps=None)
    snapshots = next(o for o in run.observers if o.name == "snapshots")
    snapshots.finish(run.sim, run.context)
    assert [f["time_label"] for f in snapshots.frames] == ["t = 0 $T_n$", "t = 95 $T_n$"]
