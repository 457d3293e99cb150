"""Every file in configs/ loads, and runs in a shortened form with physical checks.

Shortened: aggregates of 16 grains, 65 T_n. The full runs are measured, not
tested (docs/performance.md).
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

import grainsim

ROOT = Path(__file__).parent.parent / "configs"
CONFIGS = sorted(ROOT.glob("*.yaml")) + sorted((ROOT / "3d").glob("*.yaml"))


def shortened(path):
    data = yaml.safe_load(path.read_text())
    if data.get("scene", "collision") == "collision":
        for spec in data["collision"]["aggregates"]:
            spec["grains"] = 16
    data.setdefault("run", {})["max_time"] = 65
    data["observers"] = {**(data.get("observers") or {}), "energy": {"interval": 1}}
    data["observers"].pop("snapshots", None)
    return data


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_config_loads_as_written(path):
    config = grainsim.load_config(path)
    assert config.source == str(path)


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_config_runs_shortened(path, tmp_path):
    config = grainsim.load_config(shortened(path))
    result = grainsim.run(config, out=tmp_path)
    s = result.summary
    state = result.simulation.state
    assert np.all(np.isfinite(state.pos)) and np.all(np.isfinite(state.vel))
    assert state.n_grains == s["grains"]
    # Books close: within the integrator's error, which contact events make first order in dt.
    assert s["energy_balance_error"] < 2e-2
    fractions = s["energy_fractions"]
    total = sum(v for k, v in fractions.items() if k != "kinetic_rotational")
    assert abs(total - 1.0) <= s["energy_balance_error"] + 1e-9
    if "outcome" in s:
        assert s["outcome"] in ("sticking", "bouncing", "fragmentation")
    assert (tmp_path / "summary.json").exists() and (tmp_path / "config.resolved.yaml").exists()


def test_run_takes_what_load_config_takes(tmp_path):
    """``grainsim.run`` of a mapping or a YAML path loads and validates it first: a bad one is a
    ConfigError naming the key, not an AttributeError from inside the run."""
    from grainsim.errors import ConfigError, OutputError

    data = shortened(ROOT / "pair_jkr.yaml")
    data["run"]["max_time"] = 5
    mapping = grainsim.run(data, out=tmp_path / "a")
    path = tmp_path / "pair.yaml"
    path.write_text(yaml.safe_dump(data))
    from_file = grainsim.run(path)
    assert mapping.summary["steps"] == from_file.summary["steps"] > 0
    data["run"]["max_time"] = -1
    with pytest.raises(ConfigError, match="max_time"):
        grainsim.run(data)
    data["run"]["max_time"] = 6
    with pytest.raises(OutputError):
        grainsim.run(data, out=tmp_path / "a")               # holds another config's results
    assert grainsim.run(data, out=tmp_path / "a", overwrite=True).summary["steps"] > mapping.summary["steps"]
