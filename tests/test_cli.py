"""The command line: exit codes, messages, files written."""

import json
import subprocess
import sys


from grainsim.cli import main
from grainsim.testing import approx


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "grainsim.cli", *args], capture_output=True, text=True)


def test_bad_config_exits_2_without_traceback(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("scene: pair\ncontacts: {touch: jrk}\n")
    done = run_cli("run", str(path), "--quiet")
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "did you mean 'jkr'" in done.stderr and "bad.yaml" in done.stderr


def test_missing_file_exits_2(tmp_path):
    done = run_cli("run", str(tmp_path / "nope.yaml"), "--quiet")
    assert done.returncode == 2 and "cannot read" in done.stderr and "Traceback" not in done.stderr


def test_run_writes_summary_and_resolved_config(tmp_path):
    config = tmp_path / "pair.yaml"
    config.write_text("scene: pair\npair: {velocity: 0.5}\nrun: {max_time: 8}\nobservers: [energy]\n")
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet", "--set", "pair.velocity=0.7"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("steps", "dt_s", "time_unit_s", "simulated_time_s", "wall_seconds", "energy_balance_error",
                "energy_fractions", "mean_contacts_per_grain"):
        assert key in summary
    assert summary["simulated_time_tn"] == approx(8, rel=0.01) and summary["time_unit"] == "T_n"
    resolved = (out / "config.resolved.yaml").read_text()
    assert "velocity: 0.7" in resolved and "dt_factor: 0.02" in resolved
    assert (out / "energy.csv").read_text().startswith("step,")


def test_an_outcome_cut_short_by_max_steps_is_printed_as_not_final(tmp_path, capsys):
    config = tmp_path / "pair.yaml"
    config.write_text("scene: pair\npair: {velocity: 0.5}\nrun: {max_time: 8, max_steps: 5}\nobservers: [outcome]\n")
    assert main(["run", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert "(not final: the run ended at 0 of 8 T_n, stopped by max_steps)" in " ".join(capsys.readouterr().err.split())


def test_constants_json_has_documented_keys():
    done = run_cli("constants", "--json", "--beta", "0.7")
    assert done.returncode == 0
    values = json.loads(done.stdout)
    for key in ("a0", "F_c", "delta_0", "delta_c", "E_break", "k_n", "k_r", "k_t", "u_t_c", "E_roll", "t_c"):
        assert key in values
    for key in ("k_ss", "k_st", "k_sr", "u_ss_c", "u_st_c", "theta_c", "E_sint", "neck_volume_fraction", "shrinkage"):
        assert key in values
    assert values["shrinkage"] == approx(0.09, rel=1e-6)


def test_plugins_lists_every_kind():
    done = run_cli("plugins")
    assert done.returncode == 0
    for name in ("jkr", "sinter", "rough", "bcca", "energy", "outcome"):
        assert name in done.stdout
