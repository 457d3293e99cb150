"""Snapshot PNGs (a row of panels over time, like the source's Fig. 7) and OVITO trajectories.

Both work in 2D and 3D scenes: a 3D snapshot panel is the projection onto the
x-y plane seen from +z, shaded by depth (:mod:`grainsim.analysis.snapshots`);
a 3D trajectory frame carries z, the orientation quaternions and the angular
velocities in columns OVITO maps to its own properties (docs/outputs.md).
"""

from __future__ import annotations

import math
import os

import attrs
import numpy as np

from grainsim.observers import Observer, checked
from grainsim.observers.fragments import labels_of
from grainsim.validators import FieldError, file_name, ordered_times, positive


def broken_sites(sim) -> list:
    """(grain, world angle) of every broken-neck site, if the rough model keeps them (2D: a
    site is an angle in the plane; a 3D panel marks none)."""
    names = [m.name for m in sim.models]
    if "rough" not in names or sim.dimensions == 3:
        return []
    sites, nsites = sim.extras[names.index("rough")]
    phi = sim.state.phi
    return [(g, float(sites[g, m, 0] + phi[g])) for g in np.flatnonzero(nsites) for m in range(nsites[g])]


def frame_of(sim, context) -> dict:
    """What a snapshot panel shows of the current state."""
    kinds = np.array([m.name for m in sim.models])
    return {
        "positions": sim.state.pos.copy(),
        "radii": sim.state.radius.copy(),
        "pairs": sim.state.pairs(),
        "pair_kinds": kinds[sim.contact_models()],
        "broken_sites": broken_sites(sim),
        "time_label": f"t = {sim.time / context.time_unit:.0f} $T_n$",
    }


@attrs.frozen
class SnapshotParams:
    """When to draw the state."""

    times: list[float] = attrs.field(factory=lambda: [0.0, 500.0, 2000.0], validator=ordered_times)
    """Times (T_n) of the panels; the final state is always the last panel (in place of a
    requested time that reads the same, such as the run's end)."""
    file: str = attrs.field(default="snapshots.png", validator=file_name)

    def check_config(self, config) -> None:
        """Every time lies inside the run."""
        late = [t for t in self.times if t > config.run.max_time]
        if late:
            raise FieldError("times", f"after the end of the run (run.max_time = {config.run.max_time:g}): "
                                      + ", ".join(f"{t:g}" for t in late))


class SnapshotObserver(Observer):
    """Collects frames at the requested times and writes one PNG at the end."""

    name = "snapshots"

    def __init__(self, params: SnapshotParams, context):
        super().__init__(params, context)
        self.frames = []
        self.steps = []

    def next_due(self, step):
        later = [s for s in self.steps if s > step]
        return min(later) if later else None

    def observe(self, sim, context):
        self.frames.append(frame_of(sim, context))

    def start(self, sim, context):
        self.steps = sorted({int(round(t * context.time_unit / sim.dt)) for t in self.params.times})
        if 0 in self.steps:
            self.frames.append(frame_of(sim, context))

    def state(self) -> dict:
        return {"frames": self.frames}

    def restore(self, state, sim, context) -> None:
        frames = checked(state, frames=list)["frames"]
        for frame in frames:
            _check_frame(frame, sim.state.n_grains, sim.dimensions)
        self.frames = [dict(f, broken_sites=[tuple(site) for site in f["broken_sites"]]) for f in frames]

    def finish(self, sim, context) -> dict:
        from grainsim.analysis import plot_snapshots

        final = frame_of(sim, context)
        # A time requested at the run's end (drawn a step or so before it) and the final state
        # would be two panels of one label: the final state takes the panel.
        if self.frames and self.frames[-1]["time_label"] == final["time_label"]:
            self.frames.pop()
        self.frames.append(final)
        if context.out is None:
            return {}
        path = context.out / self.params.file
        plot_snapshots(self.frames, path, length_unit=sim.scene.reference_radius)
        return {"snapshots_png": os.fspath(path)}


@attrs.frozen
class TrajectoryParams:
    """Trajectory output in extended XYZ (OVITO, ASE read it)."""

    interval: float = attrs.field(default=50.0, validator=positive)
    """Time between frames (T_n)."""
    file: str = attrs.field(default="trajectory.extxyz", validator=file_name)


class TrajectoryObserver(Observer):
    """Appends a frame every ``interval`` T_n; positions in units of R.

    Frames go to ``FILE.part`` as they are made, so a crash keeps them; the
    finished file is renamed into place at the end.
    """

    name = "trajectory"

    def __init__(self, params: TrajectoryParams, context):
        super().__init__(params, context)
        self.path = context.out / params.file if context.out is not None else None
        self.handle = None

    def state(self) -> dict:
        # A checkpoint keeps how far the file got, not the open handle.
        return {"written": self.handle.tell() if self.handle is not None else 0}

    def restore(self, state, sim, context) -> None:
        written = checked(state, written=int)["written"]
        if self.path is None or not written:
            return
        part = f"{self.path}.part"
        size = os.path.getsize(part) if os.path.isfile(part) else -1
        if not 0 < written <= size:
            raise ValueError(f"{part} holds {max(size, 0)} bytes, the checkpoint counts {written}")
        # Frames written after the checkpoint are dropped: they will be made again.
        self.handle = open(part, "r+")
        self.handle.truncate(written)
        self.handle.seek(written)

    def start(self, sim, context):
        self.every = self.steps_of(self.params.interval, sim, context)

    def observe(self, sim, context):
        if self.path is None:
            return
        if self.handle is None:
            self.handle = open(f"{self.path}.part", "w")
        s = sim.state
        unit = sim.scene.reference_radius
        labels = labels_of(sim)
        contacts = np.bincount(s.pairs().ravel(), minlength=s.n_grains)
        columns, grain_line = (TRAJECTORY_COLUMNS_3D, _grain_line3) if sim.dimensions == 3 else \
            (TRAJECTORY_COLUMNS_2D, _grain_line2)
        lines = [
            str(s.n_grains),
            f'Properties={columns} '
            f'Time={sim.time / context.time_unit:.6g} time_unit="T_n" length_unit="R={unit:g} m" pbc="F F F"',
        ]
        lines.extend(grain_line(s, i, unit, labels[i], contacts[i]) for i in range(s.n_grains))
        self.handle.write("\n".join(lines) + "\n")
        self.handle.flush()

    def finish(self, sim, context) -> dict:
        if self.path is None:
            return {}
        self.observe(sim, context)
        self.handle.close()
        os.replace(f"{self.path}.part", self.path)
        return {"trajectory_file": os.fspath(self.path)}


TRAJECTORY_COLUMNS_2D = "species:S:1:pos:R:3:velo:R:3:radius:R:1:phi:R:1:fragment:I:1:contacts:I:1"
"""The extended-XYZ ``Properties`` of a 2D frame (z and the velocity's z written as 0)."""
TRAJECTORY_COLUMNS_3D = (
    "species:S:1:pos:R:3:velo:R:3:radius:R:1:orientation:R:4:omega:R:3:fragment:I:1:contacts:I:1"
)
"""The extended-XYZ ``Properties`` of a 3D frame: OVITO maps ``orientation`` (4 columns) to its
Orientation property, components X, Y, Z, W, and ``omega`` to Angular Velocity."""


def _grain_line2(s, i, unit, label, contacts) -> str:
    return (f"I {s.pos[i, 0] / unit:.6f} {s.pos[i, 1] / unit:.6f} 0 {s.vel[i, 0]:.6g} {s.vel[i, 1]:.6g} 0 "
            f"{s.radius[i] / unit:.6f} {math.remainder(s.phi[i], 2 * math.pi):.6f} {label} {contacts}")


def _grain_line3(s, i, unit, label, contacts) -> str:
    # 14 significant digits keep positions and quaternions to 1e-13 relative (a 3D picture needs
    # the orientation, and a reader re-computing contacts needs the centres); the quaternion
    # (w, x, y, z) of the state goes out in OVITO's order x, y, z, w.
    x, y, z = s.pos[i] / unit
    w, qx, qy, qz = s.rot[i]
    vx, vy, vz = s.vel[i]
    ox, oy, oz = s.omega[i]
    return (f"I {x:.14g} {y:.14g} {z:.14g} {vx:.8g} {vy:.8g} {vz:.8g} {s.radius[i] / unit:.14g} "
            f"{qx:.14g} {qy:.14g} {qz:.14g} {w:.14g} {ox:.8g} {oy:.8g} {oz:.8g} {label} {contacts}")


def _check_frame(frame, n: int, dimensions: int = 2) -> None:
    """A snapshot frame read back from a checkpoint: what plot_snapshots indexes is in range."""
    checked(frame, positions=np.ndarray, radii=np.ndarray, pairs=np.ndarray, pair_kinds=np.ndarray,
            broken_sites=list, time_label=str)
    pairs = frame["pairs"]
    if frame["positions"].shape != (n, dimensions) or frame["radii"].shape != (n,) or frame["positions"].dtype.kind != "f":
        raise ValueError(f"a frame must hold {n} grain positions and radii")
    if pairs.dtype.kind not in "iu" or pairs.ndim != 2 or pairs.shape[1] != 2 or (pairs.size and pairs.max() >= n) \
            or (pairs.size and pairs.min() < 0) or frame["pair_kinds"].shape != (len(pairs),):
        raise ValueError("a frame's contacts must be pairs of its grains, one kind each")
    for site in frame["broken_sites"]:
        if not (isinstance(site, list) and len(site) == 2 and isinstance(site[0], int) and 0 <= site[0] < n
                and isinstance(site[1], (int, float))):
            raise ValueError("a frame's broken sites must be [grain, angle] pairs")
