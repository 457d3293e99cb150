"""Named bad inputs against the command line (issue 13), one test per input.

Each is refused with exit status 2 (1 for a run that fails), one line on
stderr that names what is wrong, no traceback, within 5 s. (A run that fails,
exit status 1 with where its last good state was saved, is
tests/test_guards.py's.) Most cases call
``grainsim.cli.main`` in-process: it is the one place where the installed
command catches errors, so the result is the same as in a subprocess without
paying for the imports each time. ``test_refused_in_a_subprocess`` runs a
sample of them as the installed command, to show that nothing but the message
reaches stderr and that the refusal is quick; it bounds the child's CPU time,
since its wall time depends on how busy the machine is.

Classes, as the issue lists them: code execution (pickles in any form, YAML
tags), damaged or foreign checkpoints, unbounded parsing, values out of
range, missing or unusable files and output directories.
"""

import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from damage import (PAIR, checkpointed_run, evil_npz, evil_pickle, flip_byte, read_members, rewrite_checkpoint,
                    truncate)
from grainsim.cli import main
from grainsim.outdir import locked

MARKER = "code_ran"
"""The file a crafted pickle would create if it were ever loaded."""


def write(tmp: Path, name: str, content) -> str:
    path = tmp / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return str(path)


def config(tmp: Path, data: dict | str, name: str = "c.yaml") -> str:
    return write(tmp, name, data if isinstance(data, str) else yaml.safe_dump(data))


def pair(**blocks) -> dict:
    """The small pair scene with some blocks replaced."""
    return {**PAIR, **blocks}


def alias_bomb(levels: int = 9) -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels + 1)]
    return "\n".join(lines) + "\nscene: pair\n"


def deep_block(levels: int) -> str:
    return "scene: pair\n" + "".join("  " * i + "a:\n" for i in range(levels)) + "  " * levels + "a: 1\n"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A finished pair run with checkpoints; cases copy it and damage the copy."""
    out = tmp_path_factory.mktemp("checkpointed") / "run"
    checkpointed_run(out)
    return out


def resume_case(damage):
    """A case that damages a copy of the checkpointed run, then resumes it."""

    def setup(tmp, run_dir):
        copy = tmp / "run"
        shutil.copytree(run_dir, copy)
        damage(copy, tmp)
        return ["run", "--resume", str(copy), "--quiet"]

    return setup


def set_state(name, change):
    def arrays(members):
        members[f"state.{name}"] = change(members[f"state.{name}"].copy())
        return members

    return lambda d, tmp: rewrite_checkpoint(d / "checkpoint.npz", arrays=arrays)


def set_header(key, value):
    return lambda d, tmp: rewrite_checkpoint(d / "checkpoint.npz", header=lambda h: {**h, key: value})


def store_with(tmp: Path, sql: str) -> str:
    out = tmp / "sweep"
    out.mkdir()
    with sqlite3.connect(out / "results.sqlite") as conn:
        conn.executescript(sql)
    return str(out)


def sweep_file(tmp: Path, text: str) -> str:
    config(tmp, PAIR, "base.yaml")
    return write(tmp, "s.yaml", "base: base.yaml\n" + text)


def run_with(*flags, data=PAIR):
    """A case: ``grainsim run`` of ``data`` (a config) with ``flags``."""
    return lambda tmp, _: ["run", config(tmp, data), *flags]


def one_aggregate(**spec) -> dict:
    return {"collision": {"aggregates": [spec]}}


def ci_out_of_range(ci):
    ci[0] = 10**6
    return ci


# name: (setup(tmp, run_dir) -> argv, exit status, what the message must say)
CASES = {
    # -- code execution: nothing that could hold a pickle is ever unpickled, no YAML tag constructs objects
    "checkpoint that is a pickle": (
        resume_case(lambda d, tmp: (d / "checkpoint.npz").write_bytes(evil_pickle(tmp / MARKER))),
        2, r"checkpoint.npz: not an .npz archive"),
    "old pickle checkpoint (checkpoint.pkl)": (
        resume_case(lambda d, tmp: ((d / "checkpoint.npz").unlink(), (d / "checkpoint.pkl").write_bytes(
            evil_pickle(tmp / MARKER)))),
        2, r"checkpoint.pkl: a checkpoint of an older grainsim .* pickles are never loaded"),
    "checkpoint member holding a pickled object": (
        resume_case(lambda d, tmp: evil_npz(d / "checkpoint.npz", tmp / MARKER)),
        2, r"member 'header' holds Python objects \(a pickle\), which grainsim never loads"),
    "aggregate file member holding a pickled object": (
        lambda tmp, _: (evil_npz(tmp / "a.npz", tmp / MARKER), ["aggregate", "info", str(tmp / "a.npz")])[1],
        2, r"a.npz: member 'header' holds Python objects"),
    "YAML python tag in a config": (
        lambda tmp, _: ["run", config(tmp, f"scene: pair\npair: !!python/object/apply:os.system ['touch {tmp / MARKER}']\n"),
                        "--quiet", "--out", str(tmp / "o")],
        2, r"c.yaml:2:7: pair: the tag tag:yaml.org,2002:python/object/apply:os.system is not accepted"),
    "YAML python tag in a --set value": (
        run_with("--set", "pair.velocity=!!python/name:os.system", "--quiet"),
        2, r"--set pair.velocity: pair.velocity: expected a number, got '!!python/name:os.system'"),
    # -- damaged, foreign or mismatched checkpoints
    "truncated checkpoint": (resume_case(lambda d, tmp: truncate(d / "checkpoint.npz", 0.5)), 2,
                             r"checkpoint.npz: (not an .npz archive|member .* is damaged)"),
    "checkpoint with a flipped byte": (resume_case(lambda d, tmp: flip_byte(d / "checkpoint.npz", 3000)), 2,
                                       r"checkpoint.npz: .*(damaged|checksum|not an .npz)"),
    "foreign npz as checkpoint": (
        resume_case(lambda d, tmp: np.savez(d / "checkpoint.npz", x=np.arange(3))), 2,
        r"checkpoint.npz: no checkpoint header; expected a grainsim checkpoint \(format 3"),
    "checkpoint of another config": (
        resume_case(lambda d, tmp: (d / "config.resolved.yaml").write_text(
            (d / "config.resolved.yaml").read_text().replace("seed: 0", "seed: 5"))),
        2, r"written by a run of another config than this directory's config.resolved.yaml"),
    "checkpoint of format 2": (resume_case(set_header("format_version", 2)), 2,
                               r"checkpoint format 2, this grainsim \(.*\) reads format 3"),
    "checkpoint in the old time unit": (resume_case(set_header("time_unit", "t_c")), 2,
                                        r"times in 't_c', this grainsim's unit is T_n"),
    "checkpoint of another grainsim version": (resume_case(set_header("grainsim_version", "0.0.1")), 2,
                                               r"written by grainsim '0.0.1'; resume it with that version"),
    "crafted checkpoint: contact index out of range": (resume_case(set_state("ci", ci_out_of_range)), 2,
                                                       r"the state cannot be used: contact grains \(ci, cj\) out of range"),
    "crafted checkpoint: array of another shape": (
        resume_case(set_state("pos", lambda pos: np.zeros((5, 2)))), 2, r"the state cannot be used: .*pos"),
    "crafted checkpoint: observer state": (
        resume_case(lambda d, tmp: rewrite_checkpoint(
            d / "checkpoint.npz", header=lambda h: {**h, "observers": {**h["observers"], "energy": {"rows": 7}}})),
        2, r"the state of observer 'energy' cannot be restored: rows must be list"),
    "resume without a checkpoint": (
        resume_case(lambda d, tmp: (d / "checkpoint.npz").unlink()), 2, r"no checkpoint.npz \(run with --checkpoint-every\)"),
    "resume of a missing directory": (lambda tmp, _: ["run", "--resume", str(tmp / "nothing")], 2,
                                      r"nothing: no such run directory"),
    "resume with --set": (lambda tmp, _: ["run", "--resume", str(tmp), "--set", "seed=1"], 2,
                          r"usage error: --resume DIR continues the run in DIR with its own config; it takes no --set"),
    # -- unbounded parsing
    "YAML alias bomb": (lambda tmp, _: ["run", config(tmp, alias_bomb()), "--quiet"], 2,
                        r"more than 20000 values once aliases are expanded"),
    "20 000 nested brackets": (lambda tmp, _: ["run", config(tmp, "x: " + "[" * 20000 + "]" * 20000), "--quiet"], 2,
                               r"c.yaml:1:\d+: .*(nesting depth|nested deeper)"),
    "deeply nested mappings": (lambda tmp, _: ["run", config(tmp, deep_block(40)), "--quiet"], 2,
                               r"nested deeper than 32 levels"),
    "30 MB config": (lambda tmp, _: ["run", config(tmp, "scene: pair\n" + "# padding\n" * 3_000_000), "--quiet"], 2,
                     r"30000012 bytes, more than the 1000000 bytes grainsim reads"),
    "duplicate key": (lambda tmp, _: ["run", config(tmp, "scene: pair\npair:\n  velocity: 1\n  velocity: 2\n"), "--quiet"],
                      2, r"c.yaml:4:3: pair.velocity: appears twice \(lines 3 and 4\)"),
    "empty config": (lambda tmp, _: ["run", config(tmp, ""), "--quiet"], 2, r"c.yaml:1:1: .*the file is empty"),
    "config of comments only": (lambda tmp, _: ["run", config(tmp, "# nothing\n"), "--quiet"], 2, r"the file is empty"),
    "config that is a list": (lambda tmp, _: ["run", config(tmp, "- scene\n- pair\n"), "--quiet"], 2,
                              r"the document is a list; expected a mapping"),
    "config that is one value": (lambda tmp, _: ["run", config(tmp, "pair\n"), "--quiet"], 2,
                                 r"the document is a single value \('pair'\)"),
    "two YAML documents": (lambda tmp, _: ["run", config(tmp, "scene: pair\n---\nseed: 1\n"), "--quiet"], 2,
                           r"c.yaml:2:1: .*not valid YAML: but found another document"),
    "YAML syntax error": (lambda tmp, _: ["run", config(tmp, "scene: [pair\n"), "--quiet"], 2, r"c.yaml:2:1: .*not valid YAML"),
    "--set value nested 20 000 deep": (
        run_with("--set", "pair.velocity=" + "[" * 20000 + "]" * 20000, "--quiet"),
        2, r"--set pair.velocity: pair.velocity: expected a number, got '\[\[\[.*\(40002 characters\)"),
    "--set with an empty key part": (run_with("--set", "run..dt=1", "--quiet"), 2,
                                     r"'run..dt' is not a dotted key \(an empty part\)"),
    "--set below a value": (run_with("--set", "run.max_time.x=1", "--quiet"), 2,
                            r"cannot set a key below run.max_time, which is not a mapping"),
    "sweep file with duplicate keys": (lambda tmp, _: ["sweep", sweep_file(tmp, "mode: zip\nmode: zip\n")], 2,
                                       r"s.yaml:3:1: mode: appears twice"),
    "sweep file with an alias bomb": (lambda tmp, _: ["sweep", sweep_file(tmp, alias_bomb().replace("scene: pair\n", ""))],
                                      2, r"more than 20000 values"),
    "sweep of 10^8 points": (
        lambda tmp, _: ["sweep", sweep_file(tmp, "axes:\n" + "".join(
            f"  pair.{k}: {list(range(1, 101))}\n" for k in ("velocity", "spin", "radius_ratio", "offset")))],
        2, r"the axes make 100000000 points, more than the 20000"),
    # -- values out of range
    "negative run.dt": (run_with("--set", "run.dt=-1e-12", "--quiet"), 2,
                        r"run.dt: dt must be a finite number > 0, got -1e-12"),
    "negative snapshot time": (run_with(data=pair(observers={"snapshots": {"times": [-1]}})), 2,
                               r"observers.snapshots.times: times must be finite times >= 0"),
    "snapshot times out of order": (run_with(data=pair(observers={"snapshots": {"times": [5, 1]}})),
                                    2, r"times must be in increasing order"),
    "snapshot time after the run": (run_with(data=pair(observers={"snapshots": {"times": [0, 50]}})),
                                    2, r"observers.snapshots.times: after the end of the run \(run.max_time = 40\): 50"),
    "BCCA of 2^40 grains": (
        run_with(data=one_aggregate(generator="bcca", grains=2**40)),
        2, r"collision: the scene is too large to run here: 2199023255552 grains would need about .* PB of memory"),
    "time step above the stability limit": (
        run_with("--set", "run.dt=1e-9", "--quiet"), 2,
        r"run.dt: a time step of 1e-09 s is at or above the stability limit T/pi"),
    "time-step factor above the stability limit": (
        run_with("--set", "run.dt_factor=0.5", "--quiet"), 2,
        r"run.dt_factor: a time step of .* is at or above the stability limit"),
    "NaN": (run_with("--set", "pair.velocity=.nan"), 2,
            r"pair.velocity: expected a finite number, got nan"),
    "infinity written out": (run_with("--set", "run.max_time=1e999"), 2,
                             r"run.max_time: expected a finite number"),
    "integer beyond 64 bits": (run_with("--set", "run.chunk_steps=" + "9" * 30), 2,
                               r"run.chunk_steps: expected an integer of at most 63 bits"),
    "zero steps per chunk": (run_with("--set", "run.chunk_steps=0"), 2,
                             r"chunk_steps must be a finite number > 0"),
    "negative seed": (run_with("--set", "seed=-1"), 2,
                      r"seed: seed must be an integer in 0 .. 2\^63 - 1"),
    "generator seed beyond 63 bits": (
        run_with(data=one_aggregate(generator="bcca", grains=16, seed=2**64)),
        2, r"collision.aggregates.0.seed: expected an integer of at most 63 bits"),
    "fraction above 1": (run_with(data=pair(contacts={"models": {"rough": {"f": 1.5}}})), 2,
                         r"contacts.models.rough.f: f must lie in \(0, 1\]"),
    "tolerance above 1": (run_with("--set", "observers.outcome.approach_tolerance=2"),
                          2, r"approach_tolerance must lie in \(0, 1\]"),
    "energy guard below 1": (run_with("--set", "run.energy_guard=0.5"), 2,
                             r"energy_guard must be a finite number > 1"),
    "offset beyond the separation": (run_with(data=pair(pair={"separation": 2.0, "offset": 3.0})),
                                     2, r"pair: offset \(3 R\) must not exceed separation \(2 R\)"),
    "gap of 10^300 R": (run_with(data={"collision": {"gap": 1e300}}), 2,
                        r"collision.gap: gap must be at most 1e\+06"),
    "rough site table of 10^6 per grain": (
        run_with(data=pair(contacts={"models": {"rough": {"max_sites": 10**6}}})), 2,
        r"max_sites must be an integer in 1..64"),
    "unstable generator time step": (
        run_with(data=one_aggregate(generator="compacted", grains=16, dt_factor=1.0)),
        2, r"collision.aggregates.0.dt_factor: dt_factor must lie in \(0, 1/pi"),
    "observer named twice": (run_with(data=pair(observers=["energy", "energy"])), 2,
                             r"observers.1: observer 'energy' is named twice"),
    "checkpoint interval below zero": (run_with("--checkpoint-every", "-5"), 2,
                                       r"--checkpoint-every must be a time above 0"),
    "checkpoint interval NaN": (run_with("--checkpoint-every", "nan"), 2,
                                r"--checkpoint-every must be a time above 0 .* got nan"),
    "aggregate of 2^40 grains on the command line": (
        lambda tmp, _: ["aggregate", "make", "bcca", "--grains", str(2**40), "--out", str(tmp / "a.npz")], 2,
        r"--grains 1099511627776: 1099511627776 grains would need about"),
    "constants of a grain of radius 0": (lambda tmp, _: ["constants", "--radius", "0"], 2,
                                         r"usage error: --radius must be a positive number \(m\), got 0.0"),
    "criterion for grains of radius 0": (
        lambda tmp, _: ["criterion", "--beta", "0.7", "--velocity", "10", "--chain-grains", "10", "--radius", "0"], 2,
        r"usage error: --radius must be a positive number"),
    "observer file outside the results": (
        run_with(data=pair(observers={"snapshots": {"file": "../../x.png", "times": [0]}})), 2,
        r"observers.snapshots.file: file must be a plain file name"),
    "rich markup in a message": (lambda tmp, _: ["run", config(tmp, "scene: pair\n'[/x]': 1\n")], 2,
                                 r"\[/x\]: unknown key"),
    # -- files
    "aggregate file that does not exist": (
        run_with(data=one_aggregate(generator="file", path="nowhere.npz")),
        2, r"collision.aggregates.0.path: nowhere.npz: no such file; expected an aggregate file"),
    "aggregate file that is not one": (
        lambda tmp, _: ["run", config(tmp, {"collision": {"aggregates": [{"generator": "file",
                                                                          "path": write(tmp, "a.npz", b"garbage")}]}})],
        2, r"collision.aggregates.0.path: .*a.npz: not an .npz archive"),
    "aggregate file that is a directory": (
        lambda tmp, _: ["run", config(tmp, one_aggregate(generator="file", path=str(tmp)))],
        2, r"collision.aggregates.0.path: .*: is a directory; expected an aggregate file"),
    "truncated aggregate file": (
        lambda tmp, run: (truncate(Path(shutil.copy(run / "final_state.npz", tmp / "a.npz")), 0.6),
                          ["aggregate", "info", str(tmp / "a.npz")])[1],
        2, r"a.npz: (not an .npz archive|member .* is damaged)"),
    "--out naming an existing file": (lambda tmp, _: ["run", config(tmp, PAIR), "--out", write(tmp, "f", "x")], 2,
                                      r"output error: .*f: exists and is not a directory; expected a results directory"),
    "--out below a file": (lambda tmp, _: ["run", config(tmp, PAIR), "--out", write(tmp, "f", "x") + "/sub"], 2,
                           r"output error: .*f/sub: Not a directory; expected a results directory"),
    "aggregate --out in a missing place below a file": (
        lambda tmp, _: ["aggregate", "make", "bcca", "--grains", "4", "--out", write(tmp, "f", "x") + "/a.npz"], 2,
        r"output error: .*f/a.npz: .*expected a file path in a writable directory"),
    "sweep file that is not UTF-8": (
        lambda tmp, _: (config(tmp, PAIR, "base.yaml"), ["sweep", write(tmp, "s.yaml", b"base: base.yaml\nname: caf\xe9\n")])[1],
        2, r"s.yaml:2:10: .*not UTF-8 text \(byte 0xe9 is not UTF-8\)"),
    "config that is not UTF-8": (lambda tmp, _: ["run", write(tmp, "c.yaml", b"scene: pair\n# \xff\n")], 2,
                                 r"c.yaml:2:3: .*not UTF-8 text"),
    "config that is a directory": (lambda tmp, _: ["run", str(tmp)], 2, r"is a directory; expected a grainsim config"),
    "config that does not exist": (lambda tmp, _: ["run", str(tmp / "none.yaml")], 2, r"none.yaml: .*cannot read the file"),
    "results store that is not SQLite": (
        lambda tmp, _: (write(tmp, "results.sqlite", b"garbage" * 100), ["sweep", "export", str(tmp), "--csv",
                                                                         str(tmp / "x.csv")])[1],
        2, r"results.sqlite: (not a grainsim results store|the results store is damaged)"),
    "results store with a trigger": (
        lambda tmp, _: ["sweep", "export", store_with(tmp, "CREATE TABLE runs(x); CREATE TRIGGER t AFTER INSERT ON runs "
                                                           "BEGIN DELETE FROM runs; END;"), "--csv", str(tmp / "x.csv")],
        2, r"holds triggers or views \(t\), which grainsim never writes"),
    "results store of another program": (
        lambda tmp, _: ["sweep", "export", store_with(tmp, "CREATE TABLE songs(title);"), "--csv", str(tmp / "x.csv")],
        2, r"holds tables \['songs'\]; expected a results store written by grainsim sweep"),
    # -- output directories
    "results directory of another config": (
        lambda tmp, run: ["run", config(tmp, pair(seed=7)), "--out", str(shutil.copytree(run, tmp / "run")), "--quiet"],
        2, r"run: holds the results of another config \(seed: 0 there, 7 now\); .* --overwrite"),
    "results directory with files of something else": (
        lambda tmp, _: (write(tmp, "notes.txt", "mine"), ["run", config(tmp, PAIR, "../c.yaml"), "--out", str(tmp)])[1],
        2, r"holds files that are not grainsim results \(notes.txt\)"),
}


def _run_main(capsys, argv):
    # CPU time, not wall time: refused before any compile or simulation, whatever else runs on the
    # cores (a wall-time bound failed at 8.6 s with two test workers and a campaign sharing them)
    t0 = time.process_time()
    code = main(argv)
    return code, capsys.readouterr().err, time.process_time() - t0


@pytest.mark.parametrize("name", list(CASES))
def test_refused_cleanly(name, tmp_path, run_dir, capsys):
    setup, status, expected = CASES[name]
    (tmp_path / "w").mkdir()
    work = tmp_path / "w"
    argv = setup(work, run_dir)
    capsys.readouterr()
    code, err, seconds = _run_main(capsys, argv)
    lines = err.strip().splitlines()
    assert code == status, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert re.search(expected, lines[0]), lines[0]
    assert seconds < 5.0, f"{seconds:.1f} s of CPU"
    assert not (work / MARKER).exists(), "a crafted file ran code"


def test_locked_results_directory_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    with locked(out):
        code, err, _ = _run_main(capsys, ["run", config(tmp_path, PAIR), "--out", str(out), "--quiet"])
    assert code == 2 and "another run is running on" in err and f"pid {os.getpid()}" in err


def test_overwrite_replaces_another_configs_results(tmp_path, run_dir, capsys):
    out = Path(shutil.copytree(run_dir, tmp_path / "run"))
    (out / "energy.csv").write_text("stale\n")
    path = config(tmp_path, pair(seed=7, observers={}))
    assert main(["run", path, "--out", str(out), "--overwrite", "--quiet"]) == 0
    assert "seed: 7" in (out / "config.resolved.yaml").read_text()
    assert not (out / "energy.csv").exists() and not (out / "checkpoint.npz").exists()


def test_rerun_of_the_same_config_replaces_its_results(tmp_path, run_dir):
    out = Path(shutil.copytree(run_dir, tmp_path / "run"))
    assert main(["run", config(tmp_path, PAIR), "--out", str(out), "--quiet"]) == 0
    assert not (out / "checkpoint.npz").exists(), "a checkpoint of the earlier life would be resumed"
    assert json.loads((out / "summary.json").read_text())["steps"] > 0


def test_a_bug_is_one_line_and_the_traceback_on_request(tmp_path, capsys, monkeypatch):
    import grainsim.config

    def broken(*args, **kwargs):
        raise TypeError("something grainsim did wrong")

    monkeypatch.setattr(grainsim.config, "load_config", broken)
    code, err, _ = _run_main(capsys, ["run", config(tmp_path, PAIR)])
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert "internal error: TypeError: something grainsim did wrong (a bug in grainsim" in err
    monkeypatch.setenv("GRAINSIM_DEBUG", "1")
    code, err, _ = _run_main(capsys, ["run", config(tmp_path, PAIR)])
    assert code == 1 and "Traceback" in err and "internal error" in err


def run_command(argv, tmp: Path, timeout: float = 120.0):
    """(exit status, stdout, stderr, CPU seconds) of ``grainsim ARGV`` as a subprocess. The CPU time
    is this child's alone (os.wait4), not that of other children of the test process."""
    out, err = open(tmp / "stdout", "w+"), open(tmp / "stderr", "w+")
    proc = subprocess.Popen([sys.executable, "-m", "grainsim.cli", *argv], stdout=out, stderr=err,
                            env={**os.environ, "GRAINSIM_DEBUG": ""})
    timer = threading.Timer(timeout, proc.kill)
    timer.start()
    try:
        _, status, usage = os.wait4(proc.pid, 0)
    finally:
        timer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    out.seek(0)
    err.seek(0)
    return proc.returncode, out.read(), err.read(), usage.ru_utime + usage.ru_stime


SUBPROCESS_CASES = ["checkpoint that is a pickle", "YAML alias bomb", "BCCA of 2^40 grains", "--out naming an existing file",
                    "sweep file that is not UTF-8", "truncated checkpoint"]


@pytest.mark.parametrize("name", SUBPROCESS_CASES)
def test_refused_in_a_subprocess(name, tmp_path, run_dir):
    setup, status, expected = CASES[name]
    work = tmp_path / "w"
    work.mkdir()
    argv = setup(work, run_dir)
    returncode, stdout, stderr, cpu = run_command(argv, tmp_path)
    assert returncode == status, stderr
    assert len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr, stderr
    assert stdout == ""
    assert cpu < 5.0, f"{cpu:.1f} s of CPU"
    assert not (work / MARKER).exists()


def test_checkpoint_members_are_what_the_format_says(run_dir):
    """docs/outputs.md: the header lists every array with its checksum; no member is an object array."""
    header, arrays = read_members(run_dir / "checkpoint.npz")
    assert header["format"] == "grainsim checkpoint" and header["format_version"] == 3 and header["time_unit"] == "T_n"
    assert set(header["arrays"]) == set(arrays)
    assert all(a.dtype.kind != "O" for a in arrays.values())
    assert {"state.pos", "state.ci", "ledger"} <= set(arrays) and set(header["observers"]) == {"energy", "outcome"}
