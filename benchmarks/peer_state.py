"""grainsim's states for ``peer_lammps.py``: the moments of a whole collision at which its
``--windows`` start, the states saved there (so a rerun does not simulate the collision
again), and their export to a LAMMPS data file.

All windows of one (scene, velocity) come from one grainsim run of the standard
collision from t = 0 (``common.standard_config``):

``contact``
    the first inter-aggregate contact, looked for every :data:`CONTACT_CHUNK` steps
    (the step the default ``peer_lammps.py`` window starts at).
``compression``
    maximum compression: the aggregates have stopped approaching. From the contact on, the
    speed at which the centres of mass of the grains that started in aggregate 0 and in 1
    approach each other (their relative velocity along the line joining them) is sampled
    every :data:`COMPRESSION_SAMPLE_TN` T_n; the window starts at the first sample at which
    it is below :data:`COMPRESSION_SPEED_FRACTION` of its value at the contact (or
    negative: they part again). A first minimum of the centres' distance would not do: at
    3.2 m/s the merged aggregates keep creeping together for thousands of T_n. If the
    speed is still above that at the late moment, the window starts there
    (``"compression_found": false``).
``late``
    :data:`LATE_TN` T_n after the contact.

States are cached as grainsim checkpoints (:mod:`grainsim.checkpoint`, verified on
reading: a file of another config or grainsim version is ignored and simulated again).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from grainsim import checkpoint
from grainsim.errors import ResumeError

WINDOWS = ("contact", "compression", "late")
CONTACT_CHUNK = 100
"""Granularity (steps) of the search for the first inter-aggregate contact."""
COMPRESSION_SAMPLE_TN = 10.0
"""Sampling interval (T_n) of the aggregates' approach speed after the contact."""
COMPRESSION_SPEED_FRACTION = 0.1
"""Maximum compression: the approach speed has fallen below this fraction of its value at the
contact (99 % of the kinetic energy of the centres' relative motion gone)."""
LATE_TN = 3000.0
"""Start of the late window, T_n after the contact."""
FACTS = "peer_window"
"""Name under which a cached state keeps its window's facts (the checkpoint's observer slot)."""


def touching(sim) -> bool:
    """Whether a live contact joins grains of the two aggregates."""
    pairs = sim.state.pairs()
    groups = sim.scene.groups
    return bool(np.any(groups[pairs[:, 0]] != groups[pairs[:, 1]]))


def centres(sim) -> tuple[np.ndarray, float]:
    """(distance (m), approach speed (m/s)) of the mass centres of the grains that started in
    aggregate 0 and in 1; the speed is positive while they come closer."""
    s, groups = sim.state, sim.scene.groups
    pos, vel = [], []
    for g in (0, 1):
        m = s.mass[groups == g]
        pos.append(np.average(s.pos[groups == g], axis=0, weights=m))
        vel.append(np.average(s.vel[groups == g], axis=0, weights=m))
    gap = pos[1] - pos[0]
    distance = float(np.hypot(*gap))
    return distance, -float(np.dot(vel[1] - vel[0], gap)) / distance


def to_contact(sim, chunk: int = CONTACT_CHUNK) -> int:
    """Advance ``sim`` until the aggregates touch; the step reached."""
    while not touching(sim):
        sim.advance(chunk)
    return sim.state.steps


def window_states(sim, unit: float, wanted, late_tn: float = LATE_TN,
                  sample_tn: float = COMPRESSION_SAMPLE_TN) -> dict:
    """Advance ``sim`` (from t = 0, or from its contact state) through the ``wanted`` windows;
    name -> (snapshot, facts), facts holding the start step, T_n after the contact, and the
    aggregates' centre distance and approach speed there. ``unit`` is T_n in seconds."""
    unknown = set(wanted) - set(WINDOWS)
    if unknown:
        raise ValueError(f"unknown windows {sorted(unknown)}; expected some of {', '.join(WINDOWS)}")
    per_tn = unit / sim.dt
    contact = to_contact(sim)

    def facts(window: str, **more) -> dict:
        distance, speed = centres(sim)
        return {"start_step": sim.state.steps, "tn_after_contact": (sim.state.steps - contact) / per_tn,
                "contact_step": contact, "centre_distance_m": distance, "approach_speed_m_s": speed,
                "rule": rule(window, late_tn, sample_tn), **more}

    out = {"contact": (sim.snapshot(), facts("contact"))}
    late_step = contact + round(late_tn * per_tn)
    if "compression" in wanted:
        sample = max(1, round(sample_tn * per_tn))
        limit = COMPRESSION_SPEED_FRACTION * out["contact"][1]["approach_speed_m_s"]
        while centres(sim)[1] >= limit and sim.state.steps + sample <= late_step:
            sim.advance(sample)
        out["compression"] = (sim.snapshot(), facts("compression", compression_found=centres(sim)[1] < limit))
    if "late" in wanted:
        if late_step > sim.state.steps:
            sim.advance(late_step - sim.state.steps)
        out["late"] = (sim.snapshot(), facts("late"))
    return {name: out[name] for name in wanted}


def rule(window: str, late_tn: float = LATE_TN, sample_tn: float = COMPRESSION_SAMPLE_TN) -> dict:
    """The numbers that define ``window``'s start; a saved state made under others is not reused."""
    if window == "contact":
        return {"chunk": CONTACT_CHUNK}
    if window == "late":
        return {"late_tn": late_tn}
    return {"late_tn": late_tn, "sample_tn": sample_tn, "speed_fraction": COMPRESSION_SPEED_FRACTION}


def state_path(cache: Path, tag: str, window: str) -> Path:
    return Path(cache) / f"{tag}_{window}.npz"


def save_state(path: Path, sim, config, snapshot, facts: dict) -> None:
    """Write a window's ``snapshot`` (``Simulation.snapshot``) and facts as a checkpoint of ``config``."""
    state, ledger, extras = snapshot
    record = checkpoint.RunRecord(
        state=state, ledger=ledger, extras=extras, reference_energy=float(sim.ledger.reference_energy),
        initial_kinetic=float(sim.ledger.initial_kinetic), energy_scale=1.0, wall_seconds=0.0,
        phase_seconds={}, observers={FACTS: facts},
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    checkpoint.write(path, record, config.digest())


def load_state(path: Path, sim, config, window_rule: dict):
    """(snapshot, facts) saved by :func:`save_state` for ``config``, or None when the file is
    missing, not a verified checkpoint of this config and grainsim version, or made under
    another ``window_rule`` (:func:`rule`)."""
    if not Path(path).exists():
        return None
    try:
        record = checkpoint.read(path, config.digest()).record(sim)
    except ResumeError:
        return None
    if FACTS not in record.observers or record.observers[FACTS].get("rule") != window_rule:
        return None
    return (record.state, record.ledger, record.extras), record.observers[FACTS]


def cached_window_states(sim, config, unit: float, wanted, cache: Path, tag: str, **window_args) -> dict:
    """:func:`window_states` for ``sim`` at t = 0, read from ``cache`` (``tag`` names the case in
    the file names) where saved there for ``config``; the others are simulated, from the saved
    contact state if there is one, and saved."""
    saved = {w: load_state(state_path(cache, tag, w), sim, config, rule(w, **window_args))
             for w in {*wanted, "contact"}}
    missing = [w for w in WINDOWS if w in wanted and saved[w] is None]
    if missing:
        if saved["contact"] is not None:
            sim.restore_snapshot(saved["contact"][0])
        else:
            missing = ["contact", *(w for w in missing if w != "contact")]
        for w, (snap, facts) in window_states(sim, unit, missing, **window_args).items():
            save_state(state_path(cache, tag, w), sim, config, snap, facts)
            saved[w] = (snap, dict(facts, cached=False))
    return {w: (saved[w][0], {"cached": True, **saved[w][1]}) for w in wanted}


def g(value) -> str:
    """A float written so LAMMPS reads back the same double."""
    return f"{float(value):.17g}"


def neck_pairs(sim) -> np.ndarray:
    """(M, 2) grain indices of the intact sintered necks (every contact at t = 0 of a sintered scene)."""
    s = sim.state
    if "sinter" not in [m.name for m in sim.models]:
        return s.pairs()[:0]
    sid = sim.scene.model_id("sinter")
    neck = sim.contact_models() == sid
    radii = s.cstate[sim.models[sid].slots.index("a"), : s.n_contacts][neck]
    if radii.size and np.ptp(radii) != 0.0:
        raise ValueError("necks of different radii: the one LAMMPS bond type cannot hold them")
    return s.pairs()[neck]


def write_data(path: Path, sim, sintered: bool) -> None:
    """LAMMPS data file of the grainsim simulation's grains as they are now (positions,
    velocities, spins, radii, masses) and, if sintered, its intact necks as bonds; a 2D
    scene in the plane z = 0, spinning about z."""
    s, scene = sim.state, sim.scene
    n = s.n_grains
    span = np.abs(s.pos).max() + 4.0 * s.radius.max()
    r_max = float(s.radius.max())
    pos, vel = (np.pad(a, ((0, 0), (0, 3 - a.shape[1]))) for a in (s.pos, s.vel))
    spin = s.omega if s.omega.ndim == 2 else np.pad(s.omega[:, None], ((0, 0), (2, 0)))
    z_lim = span if sim.dimensions == 3 else r_max
    pairs = neck_pairs(sim) if sintered else np.zeros((0, 2), dtype=np.int64)
    lines = ["grainsim scene (benchmarks/peer_lammps.py)", "", f"{n} atoms", "1 atom types"]
    if sintered:
        lines += [f"{len(pairs)} bonds", "1 bond types", "6 extra bond per atom", "60 extra special per atom"]
    lines += [
        "",
        f"{g(-span)} {g(span)} xlo xhi",
        f"{g(-span)} {g(span)} ylo yhi",
        f"{g(-z_lim)} {g(z_lim)} zlo zhi",
        "",
        "Atoms # " + ("bpm/sphere" if sintered else "sphere"),
        "",
    ]
    for i in range(n):
        d = 2.0 * s.radius[i]
        rho = s.mass[i] / (4.0 / 3.0 * math.pi * s.radius[i] ** 3)  # mass is set exactly again after read_data
        molecule = f" {scene.groups[i] + 1}" if sintered else ""
        lines.append(f"{i + 1}{molecule} 1 {g(d)} {g(rho)} " + " ".join(g(x) for x in pos[i]))
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(f"{i + 1} " + " ".join(g(x) for x in (*vel[i], *spin[i])))
    if sintered:
        lines += ["", "Bonds", ""]
        for k, (i, j) in enumerate(pairs):
            lines.append(f"{k + 1} 1 {i + 1} {j + 1}")
    path.write_text("\n".join(lines) + "\n")
