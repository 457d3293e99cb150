"""Snapshots and trajectories of 3D scenes (issue 15, item 5): the depth-shaded projection and the
extended XYZ frames with z, OVITO's orientation columns and the angular velocities."""

import numpy as np
import pytest

from grainsim import api
from grainsim.analysis import plot_snapshots
from grainsim.config import load_config

R = 0.1e-6

PAIR_3D = {
    "scene": "pair", "pair": {"dimensions": 3, "velocity": 3.0, "offset": 0.5, "bonded": False, "separation": 2.1,
                              "spin": 1e8},
    "run": {"max_time": 10, "chunk_steps": 50},
    "observers": {"fragments": {}, "snapshots": {"times": [0.0, 5.0]}, "trajectory": {"interval": 2.5}},
}


def read_extxyz(path):
    """The frames of an extended XYZ file: (column spec, comment line, rows of fields) each."""
    lines = path.read_text().splitlines()
    frames, at = [], 0
    while at < len(lines):
        n = int(lines[at])
        comment = lines[at + 1]
        spec = comment.split()[0].removeprefix("Properties=")
        frames.append((spec, comment, [line.split() for line in lines[at + 2:at + 2 + n]]))
        at += 2 + n
    return frames


def columns(spec, rows):
    """{name: (N, width) array} from an extended XYZ Properties spec and its rows."""
    fields, out, start = spec.split(":"), {}, 0
    for name, kind, width in zip(fields[0::3], fields[1::3], fields[2::3]):
        width = int(width)
        block = [row[start:start + width] for row in rows]
        out[name] = np.array(block, dtype={"R": float, "I": int, "S": str}[kind])
        start += width
    return out


@pytest.fixture(scope="module")
def run_3d(tmp_path_factory):
    out = tmp_path_factory.mktemp("pair3d") / "out"
    result = api.run(load_config(PAIR_3D), out)
    with np.load(out / "final_state.npz") as state:
        final = {k: state[k] for k in state.files}
    return out, result.summary, final


def test_a_3d_run_writes_its_snapshots_and_trajectory(run_3d):
    out, summary, _ = run_3d
    assert summary["dimensions"] == 3
    png = out / "snapshots.png"
    assert summary["snapshots_png"].endswith("snapshots.png") and png.read_bytes().startswith(b"\x89PNG")
    assert png.stat().st_size > 10_000
    assert summary["trajectory_file"].endswith("trajectory.extxyz")


def test_trajectory_frames_round_trip_the_3d_state(run_3d):
    """The last frame (written at the end) is the final state: positions and quaternions to 1e-12
    relative, velocities and spins to their 8 digits, OVITO's component order X Y Z W."""
    out, summary, final = run_3d
    frames = read_extxyz(out / "trajectory.extxyz")
    # Frames at 2.5, 5, 7.5 and 10 T_n, and the final state once more at the end.
    assert len(frames) == 5
    spec, comment, rows = frames[-1]
    assert spec == "species:S:1:pos:R:3:velo:R:3:radius:R:1:orientation:R:4:omega:R:3:fragment:I:1:contacts:I:1"
    assert 'length_unit="R=1e-07 m"' in comment and len(rows) == 2 and all(len(row) == 17 for row in rows)
    got = columns(spec, rows)
    np.testing.assert_allclose(got["pos"] * R, final["positions"], rtol=1e-12, atol=1e-12 * R)
    quaternion = final["orientations"]  # (w, x, y, z)
    np.testing.assert_allclose(got["orientation"], quaternion[:, [1, 2, 3, 0]], rtol=1e-12, atol=1e-13)
    assert not np.allclose(quaternion[:, 1:], 0.0)  # the spun grain turned: the columns carry something
    np.testing.assert_allclose(got["velo"], final["velocities"], rtol=1e-7)
    np.testing.assert_allclose(got["omega"], final["angular_velocities"], rtol=1e-7, atol=1.0)
    np.testing.assert_allclose(got["radius"][:, 0] * R, final["radii"], rtol=1e-12)
    assert got["fragment"][:, 0].tolist() == [0, 0] and got["contacts"][:, 0].tolist() == [1, 1]


def three_d_frame(z):
    """Three overlapping grains along x at heights z (their projections cover each other)."""
    positions = np.column_stack([[0.0, 1.2 * R, 2.4 * R], np.zeros(3), np.asarray(z, dtype=float) * R])
    return {"positions": positions, "radii": np.full(3, R), "pairs": np.array([[0, 1]]),
            "pair_kinds": np.array(["jkr"]), "broken_sites": [], "time_label": "t = 0 $T_n$"}


def test_3d_snapshots_are_shaded_by_depth(tmp_path):
    """Frames whose grains differ in z only give different pictures (order and shade follow z);
    the same positions give the same picture."""
    paths = [tmp_path / f"{name}.png" for name in ("a", "b", "c")]
    plot_snapshots([three_d_frame([0.0, 1.0, 2.0])], paths[0])
    plot_snapshots([three_d_frame([2.0, 1.0, 0.0])], paths[1])
    plot_snapshots([three_d_frame([0.0, 1.0, 2.0])], paths[2])
    a, b, c = (path.read_bytes() for path in paths)
    assert a == c and a != b


def test_3d_frames_have_no_broken_sites(tmp_path):
    frame = dict(three_d_frame([0.0, 1.0, 2.0]), broken_sites=[(0, 0.5)])
    with pytest.raises(ValueError, match="broken neck sites"):
        plot_snapshots([frame], tmp_path / "x.png")


def test_a_resumed_3d_run_draws_the_same_snapshots(tmp_path):
    """The 3D snapshot frames go through a checkpoint: the run resumed from its last one draws
    the same PNG. (The trajectory is left out: a finished run has renamed its .part file, which
    a resume continues.)"""
    out = tmp_path / "out"
    config = dict(PAIR_3D, observers={"snapshots": {"times": [0.0, 2.0, 8.0]}})
    api.run(load_config(config), out, checkpoint_every=2.5)
    png = (out / "snapshots.png").read_bytes()
    api.resume(out)
    assert (out / "snapshots.png").read_bytes() == png
