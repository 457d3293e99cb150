"""configs/sweeps/smoke.yaml end to end: run it on two local workers, export it, draw its figures."""

import csv
import subprocess
import time
from pathlib import Path

import pytest

from sweep_helpers import SMOKE, grainsim_command, read_db
from grainsim import cli

# One worker runs the timed sweep tests one after the other (conftest.py, at the top of the repository).
pytestmark = [pytest.mark.usefixtures("sweep_kernel"), pytest.mark.xdist_group("sweep subprocesses")]


def test_smoke_sweep_end_to_end(tmp_path, capsys):
    out = tmp_path / "smoke"
    t0 = time.perf_counter()
    result = subprocess.run(grainsim_command("sweep", SMOKE, "--out", out, "--workers", 2), capture_output=True, text=True,
                            timeout=300)
    seconds = time.perf_counter() - t0
    assert result.returncode == 0, result.stderr
    assert seconds < 120, f"the smoke sweep took {seconds:.0f} s"   # docs/sweeps.md promises under two minutes
    assert "8 runs done, 0 failed" in result.stderr
    rows = read_db(out, "SELECT * FROM runs")
    assert len(rows) == 8 and {r["status"] for r in rows} == {"done"}
    for row in rows:
        assert 0 < row["sticking_efficiency"] <= 1
        assert row["outcome"] in ("sticking", "bouncing", "fragmentation")
        assert row["grains"] == 32 and row["simulated_time_tn"] <= 150 + 1
        assert (out / "runs" / row["point_id"] / "summary.json").is_file()
        assert row["run_seconds"] > 0
    assert (out / "sweep.yaml").read_text() == SMOKE.read_text()
    meta = {r["key"]: r["value"] for r in read_db(out, "SELECT * FROM meta")}
    for key in ("sweep_file", "base"):  # relative to the results directory: a committed store names no machine path
        assert not Path(meta[key]).is_absolute() and (out / meta[key]).is_file(), meta
    assert (out / meta["sweep_file"]).resolve() == SMOKE.resolve()
    csv_path = tmp_path / "smoke.csv"
    assert cli.main(["sweep", "export", str(out), "--csv", str(csv_path)]) == 0
    assert len(list(csv.DictReader(csv_path.open()))) == 8
    for name in ("sticking_vs_vc", "sticking_vs_beta", "energy_vs_beta", "ek_sint", "criterion"):
        png = tmp_path / f"{name}.png"
        assert cli.main(["plot", str(out), "--figure", name, "--out", str(png)]) == 0, capsys.readouterr().err
        assert png.stat().st_size > 10_000
