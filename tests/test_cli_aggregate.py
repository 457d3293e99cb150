"""``grainsim aggregate``: make, info, plot, set, and their errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grainsim import cli
from grainsim.aggregates import load_aggregate
from grainsim.aggregates.commands import QUICK_COMPACTED, QUICK_GRAINS, SET_BCCA_SEEDS, set_plan
from grainsim.generators import compacted as cmod
from grainsim.testing import approx

INFO_KEYS = {"grains", "mean_contacts_per_grain", "gyration_radius_R", "fractal_dimension"}


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    """Compacted aggregates go to a cache of the test's own."""
    root = tmp_path / "cache"
    root.mkdir()
    monkeypatch.setattr(cmod, "aggregate_cache", lambda: root)
    return root


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def info_json(capsys, path):
    code, out, _ = run(capsys, "aggregate", "info", str(path), "--json")
    assert code == 0
    return json.loads(out)


@pytest.mark.parametrize("generator, grains", [("bcca", 64), ("bpca", 50)])
def test_make_ballistic_writes_an_aggregate_file(tmp_path, capsys, generator, grains):
    out = tmp_path / f"{generator}.npz"
    code, _, err = run(capsys, "aggregate", "make", generator, "--grains", str(grains), "--seed", "3", "--out", str(out))
    assert code == 0 and out.exists()
    assert str(out) in err.replace("\n", "")  # rich wraps a long path at the terminal's width
    agg = load_aggregate(out)
    assert agg.n_grains == grains
    assert agg.provenance["generator"] == generator and agg.provenance["seed"] == 3
    # JKR rest distance by default; 2R for sintered necks.
    lengths = np.linalg.norm(agg.positions[agg.contacts[:, 0]] - agg.positions[agg.contacts[:, 1]], axis=1)
    assert np.all(lengths < 2 * agg.radii[0] * (1 - 1e-3))


def test_make_bcca_for_sintered_necks_puts_contacts_at_2r(tmp_path, capsys):
    out = tmp_path / "neck.npz"
    assert run(capsys, "aggregate", "make", "bcca", "--grains", "16", "--model", "sinter", "--out", str(out))[0] == 0
    agg = load_aggregate(out)
    lengths = np.linalg.norm(agg.positions[agg.contacts[:, 0]] - agg.positions[agg.contacts[:, 1]], axis=1)
    assert np.allclose(lengths, 2 * agg.radii[0], rtol=1e-9)


def test_make_compacted_uses_the_cache(tmp_path, capsys, cache):
    out = tmp_path / "c.npz"
    argv = ["aggregate", "make", "compacted", "--growth-velocity", "3", "--grains", "8", "--seed", "2", "--out", str(out)]
    code, _, err = run(capsys, *argv)
    assert code == 0 and out.exists()
    assert "level 2" in err  # the progress bars, one per level
    assert len(list(cache.glob("compacted-*.npz"))) == 1
    code, _, err = run(capsys, *argv, "--quiet")
    assert code == 0 and "from the cache" in err
    agg = load_aggregate(out)
    assert agg.provenance["generator"] == "compacted"
    assert agg.provenance["parameters"]["growth_velocity"] == 3.0
    assert agg.provenance["parameters"]["xi_c"] == 2e-10


def test_info_shows_the_completion_rule_of_a_compacted_aggregate(tmp_path, capsys):
    # 8 grains at 20 m/s: the 2 + 2 merges come apart and the rule fires.
    out = tmp_path / "c.npz"
    argv = ["aggregate", "make", "compacted", "--growth-velocity", "20", "--grains", "8", "--quiet", "--out", str(out)]
    assert run(capsys, *argv)[0] == 0
    data = info_json(capsys, out)
    assert data["grains"] == 8 and data["lost_grains"] == 0
    assert [level["level"] for level in data["levels"]] == [2, 3]
    for level in data["levels"]:
        assert sum(level["rules"].values()) == level["merges"]
    assert data["rules"] == {rule: sum(level["rules"][rule] for level in data["levels"]) for rule in data["rules"]}
    assert data["collisions"] > 3  # 3 merges, at least one retried
    assert data["growth_energy_ratio"] > data["effective_growth_energy_ratio"] > 0
    code, text, _ = run(capsys, "aggregate", "info", str(out))
    assert code == 0 and "merges per level" in text and "first_touch" in text


def test_make_compacted_largest_fallback_loses_grains(tmp_path, capsys):
    out = tmp_path / "c.npz"
    argv = ["aggregate", "make", "compacted", "--growth-velocity", "20", "--grains", "8", "--retries", "0",
            "--fallback", "largest", "--quiet", "--out", str(out)]
    assert run(capsys, *argv)[0] == 0
    data = info_json(capsys, out)
    assert data["grains"] < 8 and data["lost_grains"] == 8 - data["grains"]
    assert data["rules"]["largest"] > 0 and data["collisions"] == 3


def test_info_json_has_the_documented_keys(tmp_path, capsys):
    out = tmp_path / "a.npz"
    run(capsys, "aggregate", "make", "bcca", "--grains", "256", "--out", str(out))
    data = info_json(capsys, out)
    assert INFO_KEYS <= set(data)
    assert data["grains"] == 256
    assert data["mean_contacts_per_grain"] == approx(2 * 255 / 256)
    assert 10 < data["gyration_radius_R"] < 60
    assert data["fractal_dimension"] is None or 1.2 < data["fractal_dimension"] < 1.8
    assert data["generator"] == "bcca"


def test_info_table_names_every_key(tmp_path, capsys):
    out = tmp_path / "a.npz"
    run(capsys, "aggregate", "make", "bcca", "--grains", "32", "--out", str(out))
    code, text, _ = run(capsys, "aggregate", "info", str(out))
    assert code == 0
    for key in INFO_KEYS:
        assert key in text


def test_plot_writes_a_png(tmp_path, capsys):
    agg, png = tmp_path / "a.npz", tmp_path / "a.png"
    run(capsys, "aggregate", "make", "bcca", "--grains", "64", "--out", str(agg))
    code, _, _ = run(capsys, "aggregate", "plot", str(agg), "--out", str(png))
    assert code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_quick_set_makes_every_aggregate_and_an_index(tmp_path, capsys, cache):
    out = tmp_path / "set"
    code, _, _ = run(capsys, "aggregate", "set", "--quick", "--quiet", "--out", str(out))
    assert code == 0
    index = json.loads((out / "index.json").read_text())
    entries = index["aggregates"]
    assert index["quick"] is True
    assert len(entries) == len(SET_BCCA_SEEDS) + sum(len(v) for v in QUICK_COMPACTED.values())
    assert [e["name"] for e in entries] == [p["name"] for p in set_plan(quick=True)]
    for entry in entries:
        assert Path(entry["file"]).exists()
        assert INFO_KEYS <= set(entry["info"])
        assert load_aggregate(entry["file"]).n_grains == entry["info"]["grains"]
    bccas = [e for e in entries if e["generator"] == "bcca"]
    assert [e["parameters"]["seed"] for e in bccas] == list(SET_BCCA_SEEDS)
    assert all(e["info"]["grains"] == QUICK_GRAINS for e in bccas)
    # A second run takes every compacted aggregate from the cache.
    assert run(capsys, "aggregate", "set", "--quick", "--quiet", "--out", str(out))[0] == 0
    again = json.loads((out / "index.json").read_text())["aggregates"]
    assert all(e["cached"] for e in again if e["generator"] == "compacted")


def test_full_set_plan_is_the_source_set():
    plan = set_plan(quick=False)
    bccas = [p for p in plan if p["generator"] == "bcca"]
    assert [(p["grains"], p["seed"]) for p in bccas] == [(1024, s) for s in (1, 2, 3, 4, 5)]
    vg = {xi: sorted(p["growth_velocity"] for p in plan if p["generator"] == "compacted" and p["xi_c"] == xi)
          for xi in (2e-10, 30e-10)}
    assert vg == {2e-10: [1, 2, 3, 4, 5, 7.5, 10, 15, 20], 30e-10: [1, 3, 5, 10, 15, 20]}
    assert all(p["grains"] == 1024 for p in plan)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["aggregate", "make", "bcca", "--grains", "100", "--out", "{tmp}/x.npz"], "power of two"),
        (["aggregate", "make", "compacted", "--growth-velocity", "1", "--grains", "12", "--out", "{tmp}/x.npz"],
         "power of two"),
        (["aggregate", "make", "compacted", "--growth-velocity", "-1", "--out", "{tmp}/x.npz"], "--growth-velocity must be a positive number"),
        (["aggregate", "make", "bcca", "--model", "nosuch", "--out", "{tmp}/x.npz"], "unknown contact model"),
        (["aggregate", "make", "bcca", "--radius", "0", "--out", "{tmp}/x.npz"], "--radius"),
        (["aggregate", "info", "{tmp}/missing.npz"], "missing.npz: no such file; expected an aggregate file"),
        (["aggregate", "plot", "{tmp}/missing.npz", "--out", "{tmp}/x.png"], "missing.npz: no such file"),
        (["aggregate", "info", "{tmp}/bad.npz"], "bad.npz: not an .npz archive"),
    ],
)
def test_bad_input_exits_2_with_a_one_line_message(tmp_path, capsys, argv, message):
    (tmp_path / "bad.npz").write_bytes(b"garbage")
    code, out, err = run(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert code == 2
    # One message; rich may wrap it at the console width, so compare it unwrapped.
    assert message in " ".join(err.split())
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert err.split(":")[0] in ("error", "usage error", "input error", "output error")
    assert not (tmp_path / "x.npz").exists()


def test_the_installed_command_exits_2_on_a_missing_file(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "grainsim.cli", "aggregate", "info", str(tmp_path / "missing.npz")],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 2
    assert "missing.npz: no such file" in " ".join(result.stderr.split())


@pytest.mark.parametrize("generator", ["bcca", "bpca"])
def test_make_info_plot_in_3d(tmp_path, capsys, generator):
    out = tmp_path / f"{generator}3.npz"
    code, _, _ = run(capsys, "aggregate", "make", generator, "--grains", "64", "--seed", "2", "--dimensions", "3",
                     "--out", str(out))
    assert code == 0
    agg = load_aggregate(out)
    assert agg.dimensions == 3 and agg.n_grains == 64
    summary = info_json(capsys, out)
    assert summary["dimensions"] == 3 and summary["grains"] == 64
    assert 1.0 < summary["growth_fractal_dimension"] < 3.5
    png = tmp_path / f"{generator}3.png"
    code, _, _ = run(capsys, "aggregate", "plot", str(out), "--out", str(png))
    assert code == 0 and png.read_bytes().startswith(b"\x89PNG")


def test_make_compacted_in_3d(tmp_path, capsys):
    """One 2 + 2 growth collision of spheres in the 3D kernel, through the command."""
    out = tmp_path / "c.npz"
    code, _, _ = run(capsys, "aggregate", "make", "compacted", "--growth-velocity", "1", "--grains", "4",
                     "--dimensions", "3", "--no-cache", "--quiet", "--out", str(out))
    assert code == 0
    agg = load_aggregate(out)
    assert agg.dimensions == 3 and agg.n_grains == 4 and agg.provenance["parameters"]["dimensions"] == 3
